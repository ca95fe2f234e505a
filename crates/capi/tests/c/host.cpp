// The paper's closed loop through sac.hpp, every controller in f64 (60 000 steps) and f32
// (10 000 steps); writes OUT_DIR/cpp-<controller>-<precision>.bin in the layout of host.c,
// which `cargo xtask capi` compares with the Rust run. Then the velocity estimator over the f32
// DSAC run's encoder angles, NaN at three lost samples (OUT_DIR/cpp-velocity-f32.bin, as host.c).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "sac.hpp"

template <class C, class Real>
static bool run(const char *dir, const char *name, const char *prec, unsigned steps,
                typename C::real dt) {
    std::array<Real, 2> q{}, q_dot{}, tau{};
    std::array<Real, 4> u_m{};
    if constexpr (sizeof(Real) == 8) {
        sac_paper_start_f64(q.data());
    } else {
        sac_paper_start_f32(q.data());
    }
    auto arm = [] {
        if constexpr (sizeof(Real) == 8) return sac_arm_paper_f64();
        else return sac_arm_paper_f32();
    }();
    C c(arm, q);
    if (!c) {
        std::fprintf(stderr, "%s %s: %s\n", name, prec, sac_status_str(c.status()));
        return false;
    }
    std::string path = std::string(dir) + "/cpp-" + name + "-" + prec + ".bin";
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    for (unsigned n = 0; n < steps; n++) {
        Real t = static_cast<Real>(n) * dt;
        if constexpr (sizeof(Real) == 8) {
            SacStepInfoF64 info;
            sac_paper_command_f64(t, u_m.data());
            if (c.step(q, q_dot, u_m, tau, &info) != SAC_STATUS_OK) return false;
            sac_paper_plant_step_f64(q.data(), q_dot.data(), tau.data(), dt);
            std::array<Real, 10> rec{tau[0], tau[1], info.y_m[0], info.y_m[1], info.y_m[2],
                                     info.y_m[3], q[0], q[1], q_dot[0], q_dot[1]};
            std::fwrite(rec.data(), sizeof rec, 1, f);
        } else {
            SacStepInfoF32 info;
            sac_paper_command_f32(t, u_m.data());
            if (c.step(q, q_dot, u_m, tau, &info) != SAC_STATUS_OK) return false;
            sac_paper_plant_step_f32(q.data(), q_dot.data(), tau.data(), dt);
            std::array<Real, 10> rec{tau[0], tau[1], info.y_m[0], info.y_m[1], info.y_m[2],
                                     info.y_m[3], q[0], q[1], q_dot[0], q_dot[1]};
            std::fwrite(rec.data(), sizeof rec, 1, f);
        }
    }
    std::fclose(f);
    return true;
}

// The estimator over the f32 DSAC run's angles through sac::Encoder32 and
// sac::VelocityEstimator32.
static bool run_velocity(const char *dir) {
    const float dt = 1e-3f;
    std::array<float, 2> q{}, q_dot{}, tau{}, angles{}, v{};
    std::array<float, 4> u_m{};
    sac_paper_start_f32(q.data());
    sac::Dsac32<> c(sac_arm_paper_f32(), q);
    sac::Encoder32<> enc({4u * 2048u * 128u, 4u * 2048u * 128u});
    sac::VelocityEstimator32<> est({20.0f, 20.0f}, dt);
    if (!c || !enc || !est) return false;
    std::string path = std::string(dir) + "/cpp-velocity-f32.bin";
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    for (unsigned n = 0; n < 10000; n++) {
        sac_paper_command_f32(static_cast<float>(n) * dt, u_m.data());
        if (c.step(q, q_dot, u_m, tau) != SAC_STATUS_OK) return false;
        sac_paper_plant_step_f32(q.data(), q_dot.data(), tau.data(), dt);
        sac::Encoder32<>::Counts counts;
        for (std::size_t i = 0; i < 2; i++)
            counts[i] = static_cast<std::int32_t>(std::round(q[i] / enc.get().step[i]));
        if (enc.angles(counts, angles) != SAC_STATUS_OK) return false;
        if (n == 2500 || n == 6000) angles[0] = std::numeric_limits<float>::quiet_NaN();
        if (n == 6000) angles[1] = std::numeric_limits<float>::quiet_NaN();
        if (est.update(angles, v) != SAC_STATUS_OK) return false;
        std::fwrite(v.data(), sizeof v, 1, f);
    }
    std::fclose(f);
    // A cut-off at the Nyquist frequency is a status; a copy is an independent estimator.
    sac::VelocityEstimator32<> bad({20.0f, 500.0f}, dt);
    auto copy = est;
    copy.reset();
    return bad.status() == SAC_STATUS_INVALID_CUTOFF_HZ && copy.state().started[0] == 0 &&
           est.state().started[0] == 1 && sac::VelocityEstimator32<>(dt);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
        return 2;
    }
    const char *d = argv[1];
    bool ok = run<sac::Dsac64<>, double>(d, "dsac", "f64", 60000, 1e-3) &&
              run<sac::Dmsac64<>, double>(d, "dmsac", "f64", 60000, 1e-3) &&
              run<sac::Fuzzy64<>, double>(d, "fuzzy", "f64", 60000, 1e-3) &&
              run<sac::Dsac32<>, float>(d, "dsac", "f32", 10000, 1e-3f) &&
              run<sac::Dmsac32<>, float>(d, "dmsac", "f32", 10000, 1e-3f) &&
              run<sac::Fuzzy32<>, float>(d, "fuzzy", "f32", 10000, 1e-3f) && run_velocity(d);
    // A wrong arm is a status, not an exception.
    sac::Dsac64<3> wrong(sac_arm_paper_f64(), {0.0, 0.0, 0.0});
    ok = ok && wrong.status() == SAC_STATUS_INVALID_ARM_JOINTS;
    return ok ? 0 : 1;
}
