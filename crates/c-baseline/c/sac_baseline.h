/*
 * sac_baseline.h — a plain scalar C99 implementation of the DSAC step and of the paper's
 * closed-loop simulation, written the way a C programmer would hand-write it. It is the
 * baseline the Rust benchmarks compare against (benches/, ids step/dsac_c and sim/paper_dsac_c).
 *
 * Same equations, same order of operations and same precomputed coefficients as the Rust crates
 * sac-plant, sac-refmodel, sac-adapt and sac-closed-loop (docs/model.md §1–8), so that both compute
 * the same trajectory (checked in tests/c_baseline.rs). Double precision only; no allocation.
 */
#ifndef SAC_BASELINE_H
#define SAC_BASELINE_H

#include <stdint.h>

/* The DSAC configuration: immutable once initialised. Gain index 0 = K_e, 1 = K_x, 2 = K_u;
 * channel index 0..3 = x, y, x-dot, y-dot. */
typedef struct {
    double l1, l2;            /* link lengths, for Gamma(q) and J(q) */
    double ad[2][2];          /* reference model, one axis: e^{A T} */
    double bd[2][2];          /* reference model, one axis: int_0^T e^{A s} ds B */
    double gamma_p[3][4];     /* proportional rates */
    double pole[3][4];        /* Tustin: (1 - sigma T/2) / (1 + sigma T/2) */
    double gain[3][4];        /* Tustin: gamma_I (T/2) / (1 + sigma T/2) */
} sac_c_dsac;

/* What a DSAC step changes: x_m[n] and, per gain, k_I[n-1] and the regressor u[n-1]. */
typedef struct {
    double x_m[4];
    double k[3][4];
    double u_prev[3][4];
} sac_c_dsac_state;

/* The two-link arm: M11 = a + 2 b cos q2, M12 = d + b cos q2, M22 = d. */
typedef struct {
    double a, b, d;
    double l1, l2;
} sac_c_arm;

/* The square path: corners in visiting order, side velocities, timing. */
typedef struct {
    double corner[4][2];
    double velocity[4][2];
    double side_time, period;
    uint32_t laps;
} sac_c_path;

/* The closed loop: the arm's state at the next step, the controller's state, the last torque. */
typedef struct {
    double q[2], q_dot[2];
    double tau[2];
    sac_c_dsac_state ctrl;
    uint32_t n;
} sac_c_sim;

/* Precomputes the Tustin coefficients from gamma_i, sigma and dt (as sac-adapt does) and copies
 * the rest. ad, bd are row-major 2x2; the 12-element arrays are [gain][channel]. */
void sac_c_dsac_init(sac_c_dsac *c, double l1, double l2, const double ad[4], const double bd[4],
                     const double gamma_p[12], const double gamma_i[12], const double sigma[12],
                     double dt);

/* The initial state for an arm at rest at q: x_m at rest at Gamma(q), integral gains zero. */
void sac_c_dsac_initial_state(const sac_c_dsac *c, sac_c_dsac_state *s, const double q[2]);

/* One DSAC step, in the order of docs/model.md §8.2; writes tau. */
void sac_c_dsac_step(const sac_c_dsac *c, sac_c_dsac_state *s, const double q[2],
                     const double q_dot[2], const double u_m[4], double tau[2]);

/* The arm from masses, lengths, centre-of-mass distances and inertias (index 0 = link 1). */
void sac_c_arm_init(sac_c_arm *arm, const double mass[2], const double length[2],
                    const double com[2], const double inertia[2]);

/* One classic RK4 step of length dt with tau held: (q, q_dot) in, (q_out, q_dot_out) out. */
void sac_c_arm_rk4(const sac_c_arm *arm, const double q[2], const double q_dot[2],
                   const double tau[2], double dt, double q_out[2], double q_dot_out[2]);

/* u_m(t) = [x_d, y_d, x_d-dot, y_d-dot] of the square path at time t. */
void sac_c_path_sample(const sac_c_path *p, double t, double u_m[4]);

/* Puts the arm at rest on the path's first corner (positive elbow if elbow_positive, else
 * negative) and the controller at its initial state. Returns 0, or -1 if the corner is out of
 * reach (the sim is then left unchanged). */
int sac_c_sim_start(sac_c_sim *sim, const sac_c_dsac *c, const sac_c_arm *arm,
                    const sac_c_path *p, int elbow_positive);

/* Runs `steps` closed-loop steps: u_m(nT), DSAC step, RK4 step of the plant with tau held. */
void sac_c_sim_run(sac_c_sim *sim, const sac_c_dsac *c, const sac_c_arm *arm,
                   const sac_c_path *p, double dt, uint32_t steps);

#endif
