// sac.hpp: a thin C++17 layer over sac.h. Each controller is an object holding its own storage
// (no heap), built from std::array inputs, stepped with std::array outputs; failures are the C
// API's SacStatus values (no exceptions). Copying and moving are disabled: the object is the
// controller's state, and C++17's guaranteed elision still allows `auto c = sac::Dsac64<>(...)`.
//
//   sac::Dsac64<> dsac(sac_arm_paper_f64(), sac_dsac_f64_params_paper(), q0);
//   if (!dsac) { std::puts(sac_status_str(dsac.status())); return 1; }
//   std::array<double, 2> tau;
//   SacStatus s = dsac.step(q, q_dot, u_m, tau);
//
// The board's signals (f32) are values: sac::Encoder32<N> turns counters into angles,
// sac::VelocityEstimator32<N> holds the estimator's configuration and state (copyable).
//
//   sac::Encoder32<> enc({1u << 20, 1u << 20});
//   sac::VelocityEstimator32<> est({20.0f, 20.0f}, 1e-3f);
//   enc.angles(counts, q); est.update(q, q_dot); dsac32.step(q, q_dot, u_m, tau);
#ifndef SAC_HPP
#define SAC_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "sac.h"

namespace sac {

// The C functions of one controller in one precision.
#define SAC_HPP_KIND(KIND, kind, PREC, prec, real_t, Kind)                                          \
    struct Kind##PREC {                                                                            \
        using real = real_t;                                                                       \
        using params = Sac##Kind##Params##PREC;                                                    \
        using arm = SacArm##PREC;                                                                  \
        using info = SacStepInfo##PREC;                                                            \
        static constexpr std::size_t storage_bytes = SAC_##KIND##_##PREC##_STORAGE_BYTES;          \
        static params paper() noexcept { return sac_##kind##_##prec##_params_paper(); }            \
        static SacStatus init(void *s, std::size_t n, const arm *a, const params *p,               \
                              const real *q0) noexcept {                                           \
            return sac_##kind##_##prec##_init(s, n, a, p, q0);                                     \
        }                                                                                          \
        static SacStatus step(void *s, const real *q, const real *qd, const real *um, real *tau,   \
                              info *i) noexcept {                                                  \
            return sac_##kind##_##prec##_step(s, q, qd, um, tau, i);                               \
        }                                                                                          \
        static SacStatus reset(void *s) noexcept { return sac_##kind##_##prec##_reset_adaptation(s); } \
        static SacStatus reseed(void *s, const real *q, const real *qd) noexcept {                 \
            return sac_##kind##_##prec##_reseed(s, q, qd);                                         \
        }                                                                                          \
    };

namespace kinds {
SAC_HPP_KIND(DSAC, dsac, F32, f32, float, Dsac)
SAC_HPP_KIND(DMSAC, dmsac, F32, f32, float, Dmsac)
SAC_HPP_KIND(FUZZY, fuzzy, F32, f32, float, Fuzzy)
SAC_HPP_KIND(DSAC, dsac, F64, f64, double, Dsac)
SAC_HPP_KIND(DMSAC, dmsac, F64, f64, double, Dmsac)
SAC_HPP_KIND(FUZZY, fuzzy, F64, f64, double, Fuzzy)
}  // namespace kinds
#undef SAC_HPP_KIND

// A controller of kind K (kinds::DsacF64, ...) for an arm of N joints and P task axes (the
// arm given to the constructor must have them).
template <class K, std::size_t N = 2, std::size_t P = 2>
class Controller {
   public:
    using real = typename K::real;
    using Joints = std::array<real, N>;
    using Command = std::array<real, 2 * P>;  // P positions, then P velocities

    // Builds the controller; status() says whether that worked.
    Controller(const typename K::arm &arm, const typename K::params &params,
               const Joints &q0) noexcept {
        status_ = (arm.joints == N && arm.axes == P)
                      ? K::init(storage_.data(), storage_.size(), &arm, &params, q0.data())
                      : (arm.joints == N ? SAC_STATUS_INVALID_ARM_AXES
                                         : SAC_STATUS_INVALID_ARM_JOINTS);
    }
    // The paper's parameters.
    Controller(const typename K::arm &arm, const Joints &q0) noexcept
        : Controller(arm, K::paper(), q0) {}
    ~Controller() { std::memset(storage_.data(), 0, sizeof(unsigned)); }
    Controller(const Controller &) = delete;
    Controller &operator=(const Controller &) = delete;

    SacStatus status() const noexcept { return status_; }
    explicit operator bool() const noexcept { return status_ == SAC_STATUS_OK; }

    // One step: writes tau (and info, when given); a fault status means the step was ignored.
    SacStatus step(const Joints &q, const Joints &q_dot, const Command &u_m, Joints &tau,
                   typename K::info *info = nullptr) noexcept {
        return K::step(storage_.data(), q.data(), q_dot.data(), u_m.data(), tau.data(), info);
    }
    SacStatus reset_adaptation() noexcept { return K::reset(storage_.data()); }
    SacStatus reseed(const Joints &q, const Joints &q_dot) noexcept {
        return K::reseed(storage_.data(), q.data(), q_dot.data());
    }

   private:
    alignas(SAC_STORAGE_ALIGN) std::array<unsigned char, K::storage_bytes> storage_{};
    SacStatus status_ = SAC_STATUS_STORAGE_NOT_INITIALISED;
};

template <std::size_t N = 2, std::size_t P = 2> using Dsac32 = Controller<kinds::DsacF32, N, P>;
template <std::size_t N = 2, std::size_t P = 2> using Dmsac32 = Controller<kinds::DmsacF32, N, P>;
template <std::size_t N = 2, std::size_t P = 2> using Fuzzy32 = Controller<kinds::FuzzyF32, N, P>;
template <std::size_t N = 2, std::size_t P = 2> using Dsac64 = Controller<kinds::DsacF64, N, P>;
template <std::size_t N = 2, std::size_t P = 2> using Dmsac64 = Controller<kinds::DmsacF64, N, P>;
template <std::size_t N = 2, std::size_t P = 2> using Fuzzy64 = Controller<kinds::FuzzyF64, N, P>;

// The encoders of N revolute joints (single precision): counters in, angles out.
template <std::size_t N = 2>
class Encoder32 {
   public:
    using Counts = std::array<std::int32_t, N>;
    using Joints = std::array<float, N>;

    // Encoders of counts_per_rev counts per revolution; status() says whether that worked.
    explicit Encoder32(const std::array<std::uint32_t, N> &counts_per_rev) noexcept
        : status_(sac_encoder_f32_init(static_cast<std::uint32_t>(N), counts_per_rev.data(),
                                       &encoder_)) {}

    SacStatus status() const noexcept { return status_; }
    explicit operator bool() const noexcept { return status_ == SAC_STATUS_OK; }

    // The angles of the counters (counted from q = 0) [rad].
    SacStatus angles(const Counts &counts, Joints &q) const noexcept {
        return sac_encoder_f32_angles(&encoder_, counts.data(), q.data());
    }
    // Each joint's step [rad] and the rest of the C struct.
    const SacEncoderF32 &get() const noexcept { return encoder_; }

   private:
    SacEncoderF32 encoder_{};
    SacStatus status_;
};

// The velocity estimator of N joints (single precision) and its state, at rest when built.
template <std::size_t N = 2>
class VelocityEstimator32 {
   public:
    using Joints = std::array<float, N>;

    // A low-pass of cut-off cutoff_hz[i] [Hz] per joint on the backward difference, sampled
    // every dt [s]; status() says whether that worked.
    VelocityEstimator32(const Joints &cutoff_hz, float dt) noexcept
        : status_(sac_estimator_f32_init(static_cast<std::uint32_t>(N), cutoff_hz.data(), dt,
                                         &estimator_)) {}
    // The plain backward difference.
    explicit VelocityEstimator32(float dt) noexcept
        : status_(sac_estimator_f32_init_unfiltered(static_cast<std::uint32_t>(N), dt,
                                                    &estimator_)) {}

    SacStatus status() const noexcept { return status_; }
    explicit operator bool() const noexcept { return status_ == SAC_STATUS_OK; }

    // One sample: the measured angles in, the velocity estimate out. A NaN or infinite angle
    // is held over (its joint reports its last estimate).
    SacStatus update(const Joints &q, Joints &q_dot) noexcept {
        return sac_estimator_f32_update(&estimator_, &state_, q.data(), q_dot.data());
    }
    // Back at rest, before the first sample.
    SacStatus reset() noexcept { return sac_estimator_f32_reset(&state_); }
    const SacVelocityEstimatorF32 &get() const noexcept { return estimator_; }
    const SacEstimatorStateF32 &state() const noexcept { return state_; }

   private:
    SacVelocityEstimatorF32 estimator_{};
    SacEstimatorStateF32 state_{};  // all zeros: at rest
    SacStatus status_;
};

static_assert(sizeof(SacEncoderF32) == 32 && sizeof(SacVelocityEstimatorF32) == 36 &&
                  sizeof(SacEstimatorStateF32) == 64,
              "the board's structs as the Rust crate lays them out");

}  // namespace sac

#endif  // SAC_HPP
