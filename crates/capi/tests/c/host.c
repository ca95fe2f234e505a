/* The paper's closed loop through the C API, every controller in f64 (60 000 steps) and f32
 * (10 000 steps): the plant and the path come from the library too. Writes, per step, tau (2),
 * y_m (4) and the arm's q, q_dot after the step (4) as raw little-endian numbers to
 * OUT_DIR/c-<controller>-<precision>.bin; `cargo xtask capi` compares them with the Rust run. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sac.h"

static const char *dir;

static FILE *open_out(const char *name, const char *prec) {
    char path[4096];
    snprintf(path, sizeof path, "%s/c-%s-%s.bin", dir, name, prec);
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        exit(1);
    }
    return f;
}

static void must(SacStatus s, const char *what) {
    if (s != SAC_STATUS_OK) {
        fprintf(stderr, "%s: %s\n", what, sac_status_str(s));
        exit(1);
    }
}

/* One closed loop in precision REAL with controller NAME (functions sac_NAME_PREC_*). */
#define PAPER_RUN(NAME, PREC, REAL, PARAMS, STEPS)                                            \
    static void run_##NAME##_##PREC(void) {                                                  \
        static _Alignas(SAC_STORAGE_ALIGN) unsigned char storage[SAC_##PARAMS##_STORAGE_BYTES]; \
        SacArm##PREC##_t arm = sac_arm_paper_##PREC();                                        \
        REAL q[2], q_dot[2] = {0, 0}, u_m[4], tau[2];                                          \
        must(sac_paper_start_##PREC(q), "start");                                             \
        params_##NAME##_##PREC##_t p = sac_##NAME##_##PREC##_params_paper();                   \
        must(sac_##NAME##_##PREC##_init(storage, sizeof storage, &arm, &p, q), #NAME " init"); \
        FILE *f = open_out(#NAME, #PREC);                                                     \
        REAL dt = p.tracking.dt;                                                              \
        for (unsigned n = 0; n < STEPS; n++) {                                                \
            SacStepInfo##PREC##_t info;                                                       \
            must(sac_paper_command_##PREC((REAL)n * dt, u_m), "command");                     \
            must(sac_##NAME##_##PREC##_step(storage, q, q_dot, u_m, tau, &info), #NAME " step"); \
            must(sac_paper_plant_step_##PREC(q, q_dot, tau, dt), "plant");                    \
            REAL rec[10] = {tau[0], tau[1], info.y_m[0], info.y_m[1], info.y_m[2], info.y_m[3], \
                            q[0], q[1], q_dot[0], q_dot[1]};                                  \
            fwrite(rec, sizeof rec, 1, f);                                                    \
        }                                                                                     \
        fclose(f);                                                                            \
    }

typedef SacArmF64 SacArmf64_t;
typedef SacArmF32 SacArmf32_t;
typedef SacStepInfoF64 SacStepInfof64_t;
typedef SacStepInfoF32 SacStepInfof32_t;
typedef SacDsacParamsF64 params_dsac_f64_t;
typedef SacDmsacParamsF64 params_dmsac_f64_t;
typedef SacFuzzyParamsF64 params_fuzzy_f64_t;
typedef SacDsacParamsF32 params_dsac_f32_t;
typedef SacDmsacParamsF32 params_dmsac_f32_t;
typedef SacFuzzyParamsF32 params_fuzzy_f32_t;

PAPER_RUN(dsac, f64, double, DSAC_F64, 60000)
PAPER_RUN(dmsac, f64, double, DMSAC_F64, 60000)
PAPER_RUN(fuzzy, f64, double, FUZZY_F64, 60000)
PAPER_RUN(dsac, f32, float, DSAC_F32, 10000)
PAPER_RUN(dmsac, f32, float, DMSAC_F32, 10000)
PAPER_RUN(fuzzy, f32, float, FUZZY_F32, 10000)

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
        return 2;
    }
    dir = argv[1];
    run_dsac_f64();
    run_dmsac_f64();
    run_fuzzy_f64();
    run_dsac_f32();
    run_dmsac_f32();
    run_fuzzy_f32();
    /* A wrong argument is a status, never undefined behaviour. */
    double q[2] = {0, 0};
    SacArmF64 arm = sac_arm_paper_f64();
    SacDsacParamsF64 p = sac_dsac_f64_params_paper();
    if (sac_dsac_f64_init(NULL, 0, &arm, &p, q) != SAC_STATUS_NULL_STORAGE) return 1;
    p.gamma_pe[0][1] = -1.0;
    static _Alignas(8) unsigned char s[SAC_DSAC_F64_STORAGE_BYTES];
    SacStatus st = sac_dsac_f64_init(s, sizeof s, &arm, &p, q);
    if (st != SAC_STATUS_INVALID_GAMMA_PE) return 1;
    printf("host C: %s (%d): \"%s\"\n", "gamma_pe < 0", (int)st, sac_status_str(st));
    return 0;
}
