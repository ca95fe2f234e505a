// The paper's closed loop through sac.hpp, every controller in f64 (60 000 steps) and f32
// (10 000 steps); writes OUT_DIR/cpp-<controller>-<precision>.bin in the layout of host.c,
// which `cargo xtask capi` compares with the Rust run.
#include <array>
#include <cstdio>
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
              run<sac::Fuzzy32<>, float>(d, "fuzzy", "f32", 10000, 1e-3f);
    // A wrong arm is a status, not an exception.
    sac::Dsac64<3> wrong(sac_arm_paper_f64(), {0.0, 0.0, 0.0});
    ok = ok && wrong.status() == SAC_STATUS_INVALID_ARM_JOINTS;
    return ok ? 0 : 1;
}
