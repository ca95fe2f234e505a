/* The callback form: kinematics written in C.
 *
 * 1. The paper's two-link arm through callbacks (closed form, glibc's sin and cos) against the
 *    built-in two-link arm, every controller, the paper's closed loop in f64 for 20 s: equal to
 *    round-off (checked here: largest |tau difference| / peak |tau| < 1e-9).
 * 2. A spatial three-joint arm (base joint about z, two about y; P = 3) through callbacks, DSAC
 *    along prescribed joint and command trajectories: tau (3) and y_m (6) of every step go to
 *    OUT_DIR/c-chain3-f64.bin, which `cargo xtask capi` compares with the Rust `ChainTask` run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sac.h"

static void must(SacStatus s, const char *what) {
    if (s != SAC_STATUS_OK) {
        fprintf(stderr, "%s: %s\n", what, sac_status_str(s));
        exit(1);
    }
}

/* Gamma(q) and J(q) (row-major) of a two-link planar arm; `user` points to its two lengths. */
static void two_link(void *user, const double *q, double *p, double *j) {
    const double *l = user;
    double x2 = l[1] * cos(q[0] + q[1]), y2 = l[1] * sin(q[0] + q[1]);
    double x = l[0] * cos(q[0]) + x2, y = l[0] * sin(q[0]) + y2;
    p[0] = x;
    p[1] = y;
    j[0] = -y, j[1] = -y2;
    j[2] = x, j[3] = x2;
}

typedef SacStatus (*init_fn)(void *, size_t, const SacArmF64 *, const void *, const double *);
typedef SacStatus (*step_fn)(void *, const double *, const double *, const double *, double *,
                             SacStepInfoF64 *);

/* The paper's loop for `steps` steps; writes tau into `out` (2 per step). */
static void paper_loop(init_fn init, step_fn step, const SacArmF64 *arm, const void *params,
                       unsigned steps, double *out) {
    static _Alignas(SAC_STORAGE_ALIGN) unsigned char storage[SAC_FUZZY_F64_STORAGE_BYTES];
    double q[2], q_dot[2] = {0, 0}, u_m[4], tau[2];
    must(sac_paper_start_f64(q), "start");
    must(init(storage, sizeof storage, arm, params, q), "init");
    for (unsigned n = 0; n < steps; n++) {
        must(sac_paper_command_f64((double)n * 1e-3, u_m), "command");
        must(step(storage, q, q_dot, u_m, tau, NULL), "step");
        must(sac_paper_plant_step_f64(q, q_dot, tau, 1e-3), "plant");
        out[2 * n] = tau[0];
        out[2 * n + 1] = tau[1];
    }
}

#define STEPS 20000
static double builtin[2 * STEPS], viacb[2 * STEPS];

static int compare_two_link(const char *name, init_fn init, step_fn step, const void *params) {
    SacArmF64 arm = sac_arm_paper_f64();
    paper_loop(init, step, &arm, params, STEPS, builtin);
    double lengths[2] = {arm.lengths[0], arm.lengths[1]};
    SacArmF64 cb = {0};
    cb.kind = SAC_ARM_CALLBACKS;
    cb.joints = 2;
    cb.axes = 2;
    cb.user = lengths;
    cb.position_jacobian = two_link;
    paper_loop(init, step, &cb, params, STEPS, viacb);
    double diff = 0, peak = 0;
    for (unsigned i = 0; i < 2 * STEPS; i++) {
        diff = fmax(diff, fabs(builtin[i] - viacb[i]));
        peak = fmax(peak, fabs(builtin[i]));
    }
    printf("callbacks two_link %s: max |tau diff| %.3e N m of peak %.1f N m (%.2e)\n", name, diff,
           peak, diff / peak);
    return diff / peak < 1e-9 ? 0 : 1;
}

/* The spatial arm of the Rust reference run: base joint about z; a joint about y 0.5 m up;
 * another about y 1.0 m along the link; the tip 0.8 m further. */
static void spatial3(void *user, const double *q, double *p, double *j) {
    (void)user;
    const double h = 0.5, l2 = 1.0, l3 = 0.8;
    double s1 = sin(q[0]), c1 = cos(q[0]), s2 = sin(q[1]), c2 = cos(q[1]);
    double s23 = sin(q[1] + q[2]), c23 = cos(q[1] + q[2]);
    double r = l2 * c2 + l3 * c23, dr2 = -l2 * s2 - l3 * s23, dr3 = -l3 * s23;
    p[0] = c1 * r;
    p[1] = s1 * r;
    p[2] = h - l2 * s2 - l3 * s23;
    j[0] = -s1 * r, j[1] = c1 * dr2, j[2] = c1 * dr3;
    j[3] = c1 * r, j[4] = s1 * dr2, j[5] = s1 * dr3;
    j[6] = 0.0, j[7] = -l2 * c2 - l3 * c23, j[8] = -l3 * c23;
}

static void chain_inputs(unsigned n, double q[3], double q_dot[3], double u_m[6]) {
    double t = (double)n * 1e-3;
    q[0] = 0.3 + 0.05 * t, q[1] = 0.6 - 0.03 * t, q[2] = 0.4 + 0.02 * t;
    q_dot[0] = 0.05, q_dot[1] = -0.03, q_dot[2] = 0.02;
    u_m[0] = 1.0 + 0.02 * t, u_m[1] = 0.3 + 0.01 * t, u_m[2] = 0.8 - 0.01 * t;
    u_m[3] = 0.02, u_m[4] = 0.01, u_m[5] = -0.01;
}

static void chain(const char *dir) {
    static _Alignas(SAC_STORAGE_ALIGN) unsigned char storage[SAC_DSAC_F64_STORAGE_BYTES];
    SacArmF64 arm = {0};
    arm.kind = SAC_ARM_CALLBACKS;
    arm.joints = 3;
    arm.axes = 3;
    arm.position_jacobian = spatial3;
    SacDsacParamsF64 p = sac_dsac_f64_params_paper();
    double q[3], q_dot[3], u_m[6], tau[3];
    chain_inputs(0, q, q_dot, u_m);
    if (sac_dsac_f64_storage_size(&arm) > sizeof storage) exit(1);
    must(sac_dsac_f64_init(storage, sizeof storage, &arm, &p, q), "chain init");
    char path[4096];
    snprintf(path, sizeof path, "%s/c-chain3-f64.bin", dir);
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        exit(1);
    }
    for (unsigned n = 0; n < 5000; n++) {
        SacStepInfoF64 info;
        chain_inputs(n, q, q_dot, u_m);
        must(sac_dsac_f64_step(storage, q, q_dot, u_m, tau, &info), "chain step");
        fwrite(tau, sizeof tau, 1, f);
        fwrite(info.y_m, sizeof(double), 6, f);
    }
    fclose(f);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
        return 2;
    }
    SacDsacParamsF64 d = sac_dsac_f64_params_paper();
    SacDmsacParamsF64 m = sac_dmsac_f64_params_paper();
    SacFuzzyParamsF64 z = sac_fuzzy_f64_params_paper();
    int bad = compare_two_link("dsac", (init_fn)sac_dsac_f64_init, sac_dsac_f64_step, &d) +
              compare_two_link("dmsac", (init_fn)sac_dmsac_f64_init, sac_dmsac_f64_step, &m) +
              compare_two_link("fuzzy", (init_fn)sac_fuzzy_f64_init, sac_fuzzy_f64_step, &z);
    /* A callback arm without its function is refused by name. */
    SacArmF64 none = {0};
    none.kind = SAC_ARM_CALLBACKS, none.joints = 3, none.axes = 3;
    static _Alignas(8) unsigned char s[SAC_DSAC_F64_STORAGE_BYTES];
    double q0[3] = {0, 0, 0};
    if (sac_dsac_f64_init(s, sizeof s, &none, &d, q0) != SAC_STATUS_NULL_ARM_CALLBACK) bad++;
    chain(argv[1]);
    return bad ? 1 : 0;
}
