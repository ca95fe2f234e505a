/* The paper's closed loop through the C API, every controller in f64 (60 000 steps) and f32
 * (10 000 steps): the plant and the path come from the library too. Writes, per step, tau (2),
 * y_m (4) and the arm's q, q_dot after the step (4) as raw little-endian numbers to
 * OUT_DIR/c-<controller>-<precision>.bin; `cargo xtask capi` compares them with the Rust run.
 *
 * Then the board's signals, as a firmware uses them: the encoders' counts to angles and the
 * velocity estimator, over the f32 DSAC run's angles with three lost samples (NaN), every
 * estimate to OUT_DIR/c-velocity-f32.bin; and the f32 DSAC loop sensing the arm through them
 * (counts -> angles -> estimate -> step) to OUT_DIR/c-sensed-dsac-f32.bin. */
#include <math.h>
#include <stdint.h>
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

/* ---- the board's signals ---- */

/* What C sees of the structs is what Rust lays out (the Rust tests assert the same sizes). */
_Static_assert(sizeof(SacEncoderF32) == 32, "SacEncoderF32");
_Static_assert(sizeof(SacVelocityEstimatorF32) == 36, "SacVelocityEstimatorF32");
_Static_assert(sizeof(SacEstimatorStateF32) == 64, "SacEstimatorStateF32");

/* The board: 2^20 counts per revolution (a 2048-line encoder in x4 quadrature behind a 128:1
 * gear) and a 20 Hz velocity estimate, sampled every millisecond. */
#define COUNTS_PER_REV (4u * 2048u * 128u)
static SacEncoderF32 encoder;
static SacVelocityEstimatorF32 estimator;
static SacEstimatorStateF32 estimator_state;

static void board_init(float dt) {
    const uint32_t counts_per_rev[2] = {COUNTS_PER_REV, COUNTS_PER_REV};
    const float cutoff_hz[2] = {20.0f, 20.0f};
    must(sac_encoder_f32_init(2, counts_per_rev, &encoder), "encoder init");
    must(sac_estimator_f32_init(2, cutoff_hz, dt, &estimator), "estimator init");
    must(sac_estimator_f32_reset(&estimator_state), "estimator reset");
}

/* The encoders' counters for the arm at q (counted from q = 0): what the hardware would hold. */
static void counters(const float q[2], int32_t counts[2]) {
    for (int i = 0; i < 2; i++) counts[i] = (int32_t)roundf(q[i] / encoder.step[i]);
}

/* The estimator over the f32 DSAC run's angles, NaN where a sample is lost. */
static void run_velocity(void) {
    static _Alignas(SAC_STORAGE_ALIGN) unsigned char storage[SAC_DSAC_F32_STORAGE_BYTES];
    SacArmF32 arm = sac_arm_paper_f32();
    SacDsacParamsF32 p = sac_dsac_f32_params_paper();
    float q[2], q_dot[2] = {0, 0}, u_m[4], tau[2];
    const float dt = p.tracking.dt;
    must(sac_paper_start_f32(q), "start");
    must(sac_dsac_f32_init(storage, sizeof storage, &arm, &p, q), "dsac init");
    board_init(dt);
    FILE *f = open_out("velocity", "f32");
    for (unsigned n = 0; n < 10000; n++) {
        must(sac_paper_command_f32((float)n * dt, u_m), "command");
        must(sac_dsac_f32_step(storage, q, q_dot, u_m, tau, NULL), "dsac step");
        must(sac_paper_plant_step_f32(q, q_dot, tau, dt), "plant");
        int32_t counts[2];
        float angles[2], v[2];
        counters(q, counts);
        must(sac_encoder_f32_angles(&encoder, counts, angles), "angles");
        if (n == 2500 || n == 6000) angles[0] = NAN; /* a failed read */
        if (n == 6000) angles[1] = NAN;
        must(sac_estimator_f32_update(&estimator, &estimator_state, angles, v), "estimate");
        if (!isfinite(v[0]) || !isfinite(v[1])) {
            fprintf(stderr, "velocity: a NaN sample reached the estimate at step %u\n", n);
            exit(1);
        }
        fwrite(v, sizeof v, 1, f);
    }
    fclose(f);
}

/* The f32 DSAC loop sensing the arm through the encoders and the estimator. */
static void run_sensed(void) {
    static _Alignas(SAC_STORAGE_ALIGN) unsigned char storage[SAC_DSAC_F32_STORAGE_BYTES];
    SacArmF32 arm = sac_arm_paper_f32();
    SacDsacParamsF32 p = sac_dsac_f32_params_paper();
    float q[2], q_dot[2] = {0, 0}, u_m[4], tau[2];
    const float dt = p.tracking.dt;
    must(sac_paper_start_f32(q), "start");
    must(sac_dsac_f32_init(storage, sizeof storage, &arm, &p, q), "dsac init");
    board_init(dt);
    FILE *f = open_out("sensed-dsac", "f32");
    for (unsigned n = 0; n < 10000; n++) {
        int32_t counts[2];
        float q_meas[2], q_dot_est[2];
        SacStepInfoF32 info;
        counters(q, counts);
        must(sac_encoder_f32_angles(&encoder, counts, q_meas), "angles");
        must(sac_estimator_f32_update(&estimator, &estimator_state, q_meas, q_dot_est), "estimate");
        must(sac_paper_command_f32((float)n * dt, u_m), "command");
        must(sac_dsac_f32_step(storage, q_meas, q_dot_est, u_m, tau, &info), "dsac step");
        must(sac_paper_plant_step_f32(q, q_dot, tau, dt), "plant");
        float rec[10] = {tau[0], tau[1], info.y_m[0], info.y_m[1], info.y_m[2], info.y_m[3],
                         q[0], q[1], q_dot[0], q_dot[1]};
        fwrite(rec, sizeof rec, 1, f);
    }
    fclose(f);
}

/* Wrong arguments and parameters are statuses, and a failed init leaves nothing usable. */
#define EXPECT(call, want)                                                                   \
    do {                                                                                     \
        SacStatus got_ = (call);                                                             \
        if (got_ != (want)) {                                                                \
            fprintf(stderr, "%s: got %d (%s), want %s\n", #call, (int)got_,                  \
                    sac_status_str(got_), #want);                                            \
            return 1;                                                                        \
        }                                                                                    \
    } while (0)

static int board_statuses(void) {
    const float good[2] = {20.0f, 20.0f}, nyquist[2] = {20.0f, 500.0f}, nan[2] = {20.0f, NAN};
    const uint32_t no_counts[2] = {4096, 0};
    const int32_t counts[2] = {1, 2};
    SacVelocityEstimatorF32 e;
    SacEncoderF32 enc;
    float q[2] = {0.1f, 0.2f}, v[2] = {9.0f, 9.0f};
    EXPECT(sac_estimator_f32_init(2, good, 0.0f, &e), SAC_STATUS_INVALID_ESTIMATOR_DT);
    EXPECT(sac_estimator_f32_init(2, good, -1e-3f, &e), SAC_STATUS_INVALID_ESTIMATOR_DT);
    EXPECT(sac_estimator_f32_init(2, good, INFINITY, &e), SAC_STATUS_INVALID_ESTIMATOR_DT);
    EXPECT(sac_estimator_f32_init(2, nan, 1e-3f, &e), SAC_STATUS_INVALID_CUTOFF_HZ);
    EXPECT(sac_estimator_f32_init(8, good, 1e-3f, &e), SAC_STATUS_INVALID_JOINTS);
    EXPECT(sac_estimator_f32_init_unfiltered(1, 1e-3f, &e), SAC_STATUS_INVALID_JOINTS);
    EXPECT(sac_estimator_f32_init(2, NULL, 1e-3f, &e), SAC_STATUS_NULL_CUTOFF_HZ);
    EXPECT(sac_estimator_f32_init(2, good, 1e-3f, NULL), SAC_STATUS_NULL_ESTIMATOR);
    SacStatus st = sac_estimator_f32_init(2, nyquist, 1e-3f, &e);
    EXPECT(st, SAC_STATUS_INVALID_CUTOFF_HZ);
    /* e is what the failed init left: refused. */
    EXPECT(sac_estimator_f32_update(&e, &estimator_state, q, v), SAC_STATUS_INVALID_JOINTS);
    EXPECT(sac_estimator_f32_update(NULL, &estimator_state, q, v), SAC_STATUS_NULL_ESTIMATOR);
    EXPECT(sac_estimator_f32_update(&estimator, NULL, q, v), SAC_STATUS_NULL_ESTIMATOR_STATE);
    EXPECT(sac_estimator_f32_update(&estimator, &estimator_state, NULL, v), SAC_STATUS_NULL_Q);
    EXPECT(sac_estimator_f32_update(&estimator, &estimator_state, q, NULL),
           SAC_STATUS_NULL_OUTPUT);
    EXPECT(sac_estimator_f32_reset(NULL), SAC_STATUS_NULL_ESTIMATOR_STATE);
    EXPECT(sac_encoder_f32_init(2, no_counts, &enc), SAC_STATUS_INVALID_COUNTS_PER_REV);
    EXPECT(sac_encoder_f32_angles(&enc, counts, q), SAC_STATUS_INVALID_JOINTS);
    EXPECT(sac_encoder_f32_angles(&encoder, NULL, q), SAC_STATUS_NULL_COUNTS);
    EXPECT(sac_encoder_f32_init(2, NULL, &enc), SAC_STATUS_NULL_COUNTS_PER_REV);
    if (v[0] != 9.0f || q[0] != 0.1f) {
        fprintf(stderr, "board: a refused call wrote its output\n");
        return 1;
    }
    printf("host C: %s (%d): \"%s\"\n", "cut-off at Nyquist", (int)st, sac_status_str(st));
    return 0;
}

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
    run_velocity();
    run_sensed();
    if (board_statuses() != 0) return 1;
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
