/* C firmware for QEMU's mps2-an386 (Cortex-M4F), linked with libsac_capi.a built for
 * thumbv7em-none-eabihf: the paper's closed loop in f32 for each controller, 10 000 steps, as the
 * Rust firmware runs it. Prints over semihosting, one fact a line:
 *
 *   digest dsac_f32 0x<16 hex digits>   FNV-1a 64 of every step's tau (2), y_m (4), q, q_dot (4)
 *   insns_per_step dsac_f32 N           the C call of the step, SysTick under -icount shift=0
 *   digest velocity_f32 0x<16 hex digits>  FNV-1a 64 of every velocity estimate (2) over the
 *                                       DSAC run's encoder angles, NaN at three lost samples
 *   insns_per_step velocity_f32 N       the C call of the estimator's update of two joints
 *   insns_per_call encoder_angles_f32 N the C call turning two counters into angles
 *   result pass | result FAIL
 *
 * and exits through semihosting (QEMU's exit code 0, or 1 on a failure or a fault). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "sac.h"

/* ---- start-up: vector table, .data and .bss, the FPU ---- */
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_top;
int main(void);
void reset_handler(void);
static void fault_handler(void);

__attribute__((section(".vector_table"), used)) static const void *const vectors[16] = {
    &_stack_top, reset_handler, fault_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler, fault_handler,
};

/* ---- semihosting ---- */
static int semihost(int op, const void *arg) {
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
/* Standard output: SYS_OPEN of ":tt" for writing (mode 4), then SYS_WRITE to that handle. */
static int stdout_handle = -1;
static void put(const char *s) {
    if (stdout_handle < 0) {
        const void *open_args[3] = {":tt", (const void *)4, (const void *)3};
        stdout_handle = semihost(0x01, open_args);
    }
    unsigned n = 0;
    while (s[n]) n++;
    const void *write_args[3] = {(const void *)stdout_handle, s, (const void *)n};
    semihost(0x05, write_args);
}
static __attribute__((noreturn)) void exit_with(int ok) {
    /* SYS_EXIT: ADP_Stopped_ApplicationExit (exit code 0) or ADP_Stopped_RunTimeError (1). */
    semihost(0x18, (const void *)(ok ? 0x20026 : 0x20023));
    for (;;) {
    }
}
static void fault_handler(void) {
    put("result FAIL: fault\n");
    exit_with(0);
}

void reset_handler(void) {
    uint32_t *src = &_sidata, *dst = &_sdata;
    while (dst < &_edata) *dst++ = *src++;
    for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
    /* CPACR: full access to CP10 and CP11 (the FPU). */
    *(volatile uint32_t *)0xE000ED88 |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
    exit_with(main() == 0);
}

/* ---- printing ---- */
static char line[96];
static char *cat(char *p, const char *s) {
    while (*s) *p++ = *s++;
    return p;
}
static char *dec(char *p, uint64_t v) {
    char t[24];
    int n = 0;
    do t[n++] = (char)('0' + v % 10); while ((v /= 10) != 0);
    while (n) *p++ = t[--n];
    return p;
}
static char *hex(char *p, uint64_t v) {
    p = cat(p, "0x");
    for (int i = 60; i >= 0; i -= 4) *p++ = "0123456789abcdef"[(v >> i) & 0xF];
    return p;
}
static void fact(const char *key, const char *name, int is_hex, uint64_t v) {
    char *p = cat(cat(cat(line, key), " "), name);
    p = cat(p, " ");
    p = is_hex ? hex(p, v) : dec(p, v);
    *p++ = '\n';
    *p = 0;
    put(line);
}

/* ---- SysTick as an instruction counter (one tick per 40 instructions) ---- */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018)
static inline uint32_t ticks_now(void) { return SYST_CVR; }
static inline uint32_t elapsed(uint32_t t0, uint32_t t1) { return (t0 - t1) & 0x00FFFFFFu; }

/* ---- the closed loop ---- */
#define STEPS 10000u

static uint64_t fnv(uint64_t h, const float *v, unsigned n) {
    for (unsigned i = 0; i < n; i++) {
        uint32_t b;
        memcpy(&b, &v[i], 4);
        for (int k = 0; k < 4; k++) {
            h ^= (b >> (8 * k)) & 0xFF;
            h *= 0x100000001b3ull;
        }
    }
    return h;
}

typedef SacStatus (*init_fn)(void *, size_t, const SacArmF32 *, const void *, const float *);
typedef SacStatus (*step_fn)(void *, const float *, const float *, const float *, float *,
                             SacStepInfoF32 *);

static _Alignas(SAC_STORAGE_ALIGN) unsigned char storage[SAC_FUZZY_F32_STORAGE_BYTES];

static int run(const char *name, init_fn init, step_fn step, const void *params) {
    SacArmF32 arm = sac_arm_paper_f32();
    float q[2], q_dot[2] = {0, 0}, u_m[4], tau[2];
    const float dt = 1e-3f;
    if (sac_paper_start_f32(q) != SAC_STATUS_OK) return 1;
    SacStatus s = init(storage, sizeof storage, &arm, params, q);
    if (s != SAC_STATUS_OK) {
        put(sac_status_str(s));
        return 1;
    }
    uint64_t h = 0xcbf29ce484222325ull, gross = 0, window = 0;
    for (unsigned n = 0; n < STEPS; n++) {
        SacStepInfoF32 info;
        sac_paper_command_f32((float)n * dt, u_m);
        /* The window with the call, and the same window empty (its own cost). */
        uint32_t t0 = ticks_now();
        __asm__ volatile("" ::: "memory");
        s = step(storage, q, q_dot, u_m, tau, &info);
        __asm__ volatile("" ::: "memory");
        uint32_t t1 = ticks_now();
        __asm__ volatile("" ::: "memory");
        uint32_t t2 = ticks_now();
        __asm__ volatile("" ::: "memory");
        uint32_t t3 = ticks_now();
        gross += elapsed(t0, t1);
        window += elapsed(t2, t3);
        if (s != SAC_STATUS_OK) {
            put(sac_status_str(s));
            return 1;
        }
        sac_paper_plant_step_f32(q, q_dot, tau, dt);
        float rec[10] = {tau[0], tau[1], info.y_m[0], info.y_m[1], info.y_m[2], info.y_m[3],
                         q[0], q[1], q_dot[0], q_dot[1]};
        h = fnv(h, rec, 10);
    }
    fact("digest", name, 1, h);
    fact("insns_per_step", name, 0, ((gross - window) * 40 + STEPS / 2) / STEPS);
    return 0;
}

/* ---- the board's signals: counters -> angles -> velocity estimate ---- */
#define COUNTS_PER_REV (4u * 2048u * 128u)

typedef SacStatus (*angles_fn)(const SacEncoderF32 *, const int32_t *, float *);
typedef SacStatus (*update_fn)(const SacVelocityEstimatorF32 *, SacEstimatorStateF32 *,
                               const float *, float *);

/* The estimator over the DSAC run's angles as the encoders report them, a failed read (NaN) at
 * steps 2500 (joint 0) and 6000 (both), the update and the conversion timed like the step. */
static int run_velocity(angles_fn angles, update_fn update) {
    static _Alignas(SAC_STORAGE_ALIGN) unsigned char dsac[SAC_DSAC_F32_STORAGE_BYTES];
    SacArmF32 arm = sac_arm_paper_f32();
    SacDsacParamsF32 p = sac_dsac_f32_params_paper();
    float q[2], q_dot[2] = {0, 0}, u_m[4], tau[2];
    const float dt = 1e-3f;
    const uint32_t counts_per_rev[2] = {COUNTS_PER_REV, COUNTS_PER_REV};
    const float cutoff_hz[2] = {20.0f, 20.0f};
    SacEncoderF32 enc;
    SacVelocityEstimatorF32 est;
    SacEstimatorStateF32 state;
    if (sac_paper_start_f32(q) != SAC_STATUS_OK ||
        sac_dsac_f32_init(dsac, sizeof dsac, &arm, &p, q) != SAC_STATUS_OK ||
        sac_encoder_f32_init(2, counts_per_rev, &enc) != SAC_STATUS_OK ||
        sac_estimator_f32_init(2, cutoff_hz, dt, &est) != SAC_STATUS_OK ||
        sac_estimator_f32_reset(&state) != SAC_STATUS_OK)
        return 1;
    uint64_t h = 0xcbf29ce484222325ull, gross = 0, window = 0, a_gross = 0, a_window = 0;
    for (unsigned n = 0; n < STEPS; n++) {
        sac_paper_command_f32((float)n * dt, u_m);
        if (sac_dsac_f32_step(dsac, q, q_dot, u_m, tau, 0) != SAC_STATUS_OK) return 1;
        sac_paper_plant_step_f32(q, q_dot, tau, dt);
        int32_t counts[2];
        float a[2], v[2];
        for (int i = 0; i < 2; i++) counts[i] = (int32_t)roundf(q[i] / enc.step[i]);
        uint32_t t0 = ticks_now();
        __asm__ volatile("" ::: "memory");
        SacStatus s = angles(&enc, counts, a);
        __asm__ volatile("" ::: "memory");
        uint32_t t1 = ticks_now();
        __asm__ volatile("" ::: "memory");
        uint32_t t2 = ticks_now();
        __asm__ volatile("" ::: "memory");
        uint32_t t3 = ticks_now();
        a_gross += elapsed(t0, t1);
        a_window += elapsed(t2, t3);
        if (s != SAC_STATUS_OK) return 1;
        if (n == 2500 || n == 6000) a[0] = NAN;
        if (n == 6000) a[1] = NAN;
        t0 = ticks_now();
        __asm__ volatile("" ::: "memory");
        s = update(&est, &state, a, v);
        __asm__ volatile("" ::: "memory");
        t1 = ticks_now();
        __asm__ volatile("" ::: "memory");
        t2 = ticks_now();
        __asm__ volatile("" ::: "memory");
        t3 = ticks_now();
        gross += elapsed(t0, t1);
        window += elapsed(t2, t3);
        if (s != SAC_STATUS_OK || v[0] != v[0] || v[1] != v[1]) return 1;
        h = fnv(h, v, 2);
    }
    fact("digest", "velocity_f32", 1, h);
    fact("insns_per_step", "velocity_f32", 0, ((gross - window) * 40 + STEPS / 2) / STEPS);
    fact("insns_per_call", "encoder_angles_f32", 0, ((a_gross - a_window) * 40 + STEPS / 2) / STEPS);
    return 0;
}

int main(void) {
    SYST_RVR = 0x00FFFFFF;
    SYST_CVR = 0;
    SYST_CSR = 5; /* enabled, core clock */
    SacDsacParamsF32 d = sac_dsac_f32_params_paper();
    SacDmsacParamsF32 m = sac_dmsac_f32_params_paper();
    SacFuzzyParamsF32 f = sac_fuzzy_f32_params_paper();
    /* The step is called through these pointers, as a firmware's sample interrupt calls the
     * library: one call per step, nothing inlined into the window. */
    int bad = run("dsac_f32", (init_fn)sac_dsac_f32_init, sac_dsac_f32_step, &d) +
              run("dmsac_f32", (init_fn)sac_dmsac_f32_init, sac_dmsac_f32_step, &m) +
              run("fuzzy_f32", (init_fn)sac_fuzzy_f32_init, sac_fuzzy_f32_step, &f) +
              run_velocity(sac_encoder_f32_angles, sac_estimator_f32_update);
    put(bad ? "result FAIL\n" : "result pass\n");
    return bad;
}
