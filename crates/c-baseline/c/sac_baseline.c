/* sac_baseline.c — see sac_baseline.h. Plain C99, compiled with -O2 by build.rs. */
#include "sac_baseline.h"

#include <math.h>

void sac_c_dsac_init(sac_c_dsac *c, double l1, double l2, const double ad[4], const double bd[4],
                     const double gamma_p[12], const double gamma_i[12], const double sigma[12],
                     double dt)
{
    double half = dt * 0.5;
    int g, i;
    c->l1 = l1;
    c->l2 = l2;
    c->ad[0][0] = ad[0]; c->ad[0][1] = ad[1]; c->ad[1][0] = ad[2]; c->ad[1][1] = ad[3];
    c->bd[0][0] = bd[0]; c->bd[0][1] = bd[1]; c->bd[1][0] = bd[2]; c->bd[1][1] = bd[3];
    for (g = 0; g < 3; g++) {
        for (i = 0; i < 4; i++) {
            double s = sigma[4 * g + i];
            double den = 1.0 + s * half;
            c->gamma_p[g][i] = gamma_p[4 * g + i];
            c->pole[g][i] = (1.0 - s * half) / den;
            c->gain[g][i] = (gamma_i[4 * g + i] * half) / den;
        }
    }
}

void sac_c_dsac_initial_state(const sac_c_dsac *c, sac_c_dsac_state *s, const double q[2])
{
    int g, i;
    s->x_m[0] = c->l1 * cos(q[0]) + c->l2 * cos(q[0] + q[1]);
    s->x_m[1] = c->l1 * sin(q[0]) + c->l2 * sin(q[0] + q[1]);
    s->x_m[2] = 0.0;
    s->x_m[3] = 0.0;
    for (g = 0; g < 3; g++) {
        for (i = 0; i < 4; i++) {
            s->k[g][i] = 0.0;
            s->u_prev[g][i] = 0.0;
        }
    }
}

void sac_c_dsac_step(const sac_c_dsac *c, sac_c_dsac_state *s, const double q[2],
                     const double q_dot[2], const double u_m[4], double tau[2])
{
    double y[4], e[4], x_m[4], r[3][4], v[4], f[2];
    double s1, c1, s12, c12, x2, y2, px, py;
    int g, i;

    /* Kinematics: Gamma(q), J(q) = [[-py, -y2], [px, x2]], y = [Gamma; J q_dot]. */
    s1 = sin(q[0]);
    c1 = cos(q[0]);
    s12 = sin(q[0] + q[1]);
    c12 = cos(q[0] + q[1]);
    x2 = c->l2 * c12;
    y2 = c->l2 * s12;
    px = c->l1 * c1 + x2;
    py = c->l1 * s1 + y2;
    y[0] = px;
    y[1] = py;
    y[2] = -py * q_dot[0] + -y2 * q_dot[1];
    y[3] = px * q_dot[0] + x2 * q_dot[1];

    /* Error and regressors e_i e_i, e_i x_mi, e_i u_mi. */
    for (i = 0; i < 4; i++) {
        x_m[i] = s->x_m[i];
        e[i] = x_m[i] - y[i];
        r[0][i] = e[i] * e[i];
        r[1][i] = e[i] * x_m[i];
        r[2][i] = e[i] * u_m[i];
    }

    /* Gains: P part gamma_P r, Tustin I part; v_i = k_e e + k_x x_m + k_u u_m. */
    for (i = 0; i < 4; i++) {
        double k[3];
        for (g = 0; g < 3; g++) {
            double ki = c->pole[g][i] * s->k[g][i] + c->gain[g][i] * (r[g][i] + s->u_prev[g][i]);
            s->k[g][i] = ki;
            s->u_prev[g][i] = r[g][i];
            k[g] = c->gamma_p[g][i] * r[g][i] + ki;
        }
        v[i] = k[0] * e[i] + k[1] * x_m[i] + k[2] * u_m[i];
    }

    /* F = W v, tau = J^T F. */
    f[0] = v[0] + v[2];
    f[1] = v[1] + v[3];
    tau[0] = -py * f[0] + px * f[1];
    tau[1] = -y2 * f[0] + x2 * f[1];

    /* Reference model, exact ZOH, the same 2x2 blocks on both axes. */
    for (i = 0; i < 2; i++) {
        double p = x_m[i], vel = x_m[i + 2], pd = u_m[i], vd = u_m[i + 2];
        s->x_m[i] = (c->ad[0][0] * p + c->ad[0][1] * vel) + (c->bd[0][0] * pd + c->bd[0][1] * vd);
        s->x_m[i + 2] =
            (c->ad[1][0] * p + c->ad[1][1] * vel) + (c->bd[1][0] * pd + c->bd[1][1] * vd);
    }
}

void sac_c_arm_init(sac_c_arm *arm, const double mass[2], const double length[2],
                    const double com[2], const double inertia[2])
{
    double m1 = mass[0], m2 = mass[1], l1 = length[0], lc1 = com[0], lc2 = com[1];
    arm->a = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + inertia[0] + inertia[1];
    arm->b = m2 * l1 * lc2;
    arm->d = m2 * lc2 * lc2 + inertia[1];
    arm->l1 = length[0];
    arm->l2 = length[1];
}

/* q-ddot = M(q)^-1 (tau - C(q, q-dot) q-dot), closed-form 2x2 inverse. */
static void acceleration(const sac_c_arm *arm, const double q[2], const double qd[2],
                         const double tau[2], double acc[2])
{
    double s2 = sin(q[1]), c2 = cos(q[1]);
    double m11 = arm->a + 2.0 * arm->b * c2;
    double m12 = arm->d + arm->b * c2;
    double m22 = arm->d;
    double h = arm->b * s2;
    double rx = tau[0] - (-h * qd[1] * qd[0] + -h * (qd[0] + qd[1]) * qd[1]);
    double ry = tau[1] - h * qd[0] * qd[0];
    double det = m11 * m22 - m12 * m12;
    acc[0] = (m22 * rx - m12 * ry) / det;
    acc[1] = (m11 * ry - m12 * rx) / det;
}

void sac_c_arm_rk4(const sac_c_arm *arm, const double q[2], const double q_dot[2],
                   const double tau[2], double dt, double q_out[2], double q_dot_out[2])
{
    double half = 0.5 * dt, sixth = dt / 6.0;
    double k1v[2], k2v[2], k3v[2], k4v[2];
    double q2[2], v2[2], q3[2], v3[2], q4[2], v4[2];
    int i;
    acceleration(arm, q, q_dot, tau, k1v);
    for (i = 0; i < 2; i++) {
        q2[i] = q[i] + q_dot[i] * half;
        v2[i] = q_dot[i] + k1v[i] * half;
    }
    acceleration(arm, q2, v2, tau, k2v);
    for (i = 0; i < 2; i++) {
        q3[i] = q[i] + v2[i] * half;
        v3[i] = q_dot[i] + k2v[i] * half;
    }
    acceleration(arm, q3, v3, tau, k3v);
    for (i = 0; i < 2; i++) {
        q4[i] = q[i] + v3[i] * dt;
        v4[i] = q_dot[i] + k3v[i] * dt;
    }
    acceleration(arm, q4, v4, tau, k4v);
    for (i = 0; i < 2; i++) {
        q_out[i] = q[i] + (q_dot[i] + v2[i] * 2.0 + v3[i] * 2.0 + v4[i]) * sixth;
        q_dot_out[i] = q_dot[i] + (k1v[i] + k2v[i] * 2.0 + k3v[i] * 2.0 + k4v[i]) * sixth;
    }
}

void sac_c_path_sample(const sac_c_path *p, double t, double u_m[4])
{
    double end = p->period * (double)p->laps;
    double lap_time, s, fk;
    unsigned k;
    if (!(t >= 0.0 && t < end)) {
        u_m[0] = p->corner[0][0];
        u_m[1] = p->corner[0][1];
        u_m[2] = 0.0;
        u_m[3] = 0.0;
        return;
    }
    lap_time = t - floor(t / p->period) * p->period;
    fk = floor(lap_time / p->side_time);
    k = fk < 3.0 ? (unsigned)fk : 3u;
    s = lap_time - p->side_time * (double)k;
    u_m[0] = p->corner[k][0] + p->velocity[k][0] * s;
    u_m[1] = p->corner[k][1] + p->velocity[k][1] * s;
    u_m[2] = p->velocity[k][0];
    u_m[3] = p->velocity[k][1];
}

int sac_c_sim_start(sac_c_sim *sim, const sac_c_dsac *c, const sac_c_arm *arm,
                    const sac_c_path *p, int elbow_positive)
{
    double x = p->corner[0][0], y = p->corner[0][1];
    double l1 = arm->l1, l2 = arm->l2;
    double r2 = x * x + y * y;
    double cos_q2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    double q2;
    if (!(fabs(cos_q2) <= 1.0)) {
        return -1;
    }
    q2 = acos(cos_q2);
    if (!elbow_positive) {
        q2 = -q2;
    }
    sim->q[0] = atan2(y, x) - atan2(l2 * sin(q2), l1 + l2 * cos(q2));
    sim->q[1] = q2;
    sim->q_dot[0] = 0.0;
    sim->q_dot[1] = 0.0;
    sim->tau[0] = 0.0;
    sim->tau[1] = 0.0;
    sim->n = 0;
    sac_c_dsac_initial_state(c, &sim->ctrl, sim->q);
    return 0;
}

void sac_c_sim_run(sac_c_sim *sim, const sac_c_dsac *c, const sac_c_arm *arm,
                   const sac_c_path *p, double dt, uint32_t steps)
{
    double u_m[4], q[2], q_dot[2];
    uint32_t i;
    for (i = 0; i < steps; i++) {
        sac_c_path_sample(p, (double)sim->n * dt, u_m);
        sac_c_dsac_step(c, &sim->ctrl, sim->q, sim->q_dot, u_m, sim->tau);
        q[0] = sim->q[0];
        q[1] = sim->q[1];
        q_dot[0] = sim->q_dot[0];
        q_dot[1] = sim->q_dot[1];
        sac_c_arm_rk4(arm, q, q_dot, sim->tau, dt, sim->q, sim->q_dot);
        if (sim->n != UINT32_MAX) {
            sim->n++;
        }
    }
}
