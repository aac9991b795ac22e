/* The hand-written SIMD C loop `brazo sweep` is measured against (scripts/bench_sweep.sh):
 * assets/bench/seed000_sweep_pd_1ms.toml in closed form — seed 000's arm (L1 = 0.1,
 * L2 = 0.15, M1 = 0.05, M2 = 0.03, g = 9.81) under PD + gravity (kp = 0.5, kv = 0.05), a
 * ramp reference of 0.2 rad/s on both joints, RK4 at h = 1 ms with the law in every stage,
 * 10 s, from every start of an N x N grid over (q1, q2) in [-180, 180] degrees at rest.
 *
 * Structure of arrays: LANES trajectories advance together, every statement a loop over the
 * lanes that gcc vectorises (-O3 -march=native -ffast-math: glibc's vector sin and cos,
 * fused multiply-adds, reassociation). Per lane it keeps what the sweep's cells need — the
 * settling time of each joint (|e| below 0.05 rad from then on) and whether the state left
 * the divergence bounds (1e3 rad, 1e5 rad/s) or stopped being finite — so it does the work
 * of `brazo sweep`'s batch engine, not less. Chunks of lanes go to OpenMP threads.
 *
 * Usage: sweep_soa N THREADS   (prints "settled SETTLED of RUNS" on stdout and
 * lane-steps/s on stderr). */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "arm.h"

#define KP 0.5
#define KV 0.05
#define H 1e-3
#define STEPS 10000
#define THRESHOLD 0.05
#define MAX_Q 1e3
#define MAX_V 1e5
#define LANES 8

typedef struct {
    double q0[LANES], q1[LANES], w0[LANES], w1[LANES];
} State;

/* Accelerations of every lane at (q, w) and time t. */
static inline void accel(double t, const State *x, double a0[LANES], double a1[LANES]) {
    const double qd = RATE * t;
    double vs1[LANES], vc1[LANES], vs2[LANES], vc2[LANES];
    /* One loop a function: gcc fuses sin and cos of one argument into sincos, which it
     * does not vectorise. */
#pragma omp simd
    for (int l = 0; l < LANES; l++) vs1[l] = sin(x->q0[l]);
#pragma omp simd
    for (int l = 0; l < LANES; l++) vc1[l] = cos(x->q0[l]);
#pragma omp simd
    for (int l = 0; l < LANES; l++) vs2[l] = sin(x->q1[l]);
#pragma omp simd
    for (int l = 0; l < LANES; l++) vc2[l] = cos(x->q1[l]);
#pragma omp simd
    for (int l = 0; l < LANES; l++) {
        double s1 = vs1[l], c1 = vc1[l], s2 = vs2[l], c2 = vc2[l];
        double s12 = s1 * c2 + c1 * s2;
        double d4 = M2 * L2 * L2;
        double d2 = d4 + M2 * L1 * L2 * c2;
        double d1 = (M1 + M2) * L1 * L1 + d4 + 2.0 * M2 * L1 * L2 * c2;
        double h = M2 * L1 * L2 * s2;
        double w0 = x->w0[l], w1 = x->w1[l];
        double cw0 = -h * w1 * w0 - h * (w0 + w1) * w1, cw1 = h * w0 * w0;
        double g2 = -M2 * G * L2 * s12;
        double g1 = -(M1 + M2) * G * L1 * s1 + g2;
        double tau0 = KP * (qd - x->q0[l]) + KV * (RATE - w0) + g1;
        double tau1 = KP * (qd - x->q1[l]) + KV * (RATE - w1) + g2;
        double r0 = tau0 - cw0 - g1, r1 = tau1 - cw1 - g2;
        double inv = 1.0 / (d1 * d4 - d2 * d2);
        a0[l] = (d4 * r0 - d2 * r1) * inv;
        a1[l] = (d1 * r1 - d2 * r0) * inv;
    }
}

static inline void axpy(const State *x, const double k0[LANES], const double k1[LANES],
                        const double dq0[LANES], const double dq1[LANES], double h, State *out) {
#pragma omp simd
    for (int l = 0; l < LANES; l++) {
        out->q0[l] = x->q0[l] + h * dq0[l];
        out->q1[l] = x->q1[l] + h * dq1[l];
        out->w0[l] = x->w0[l] + h * k0[l];
        out->w1[l] = x->w1[l] + h * k1[l];
    }
}

/* Runs one chunk of LANES starts; returns how many of the first `valid` settled. */
static int chunk(const double *starts0, const double *starts1, int valid) {
    State x, x2, x3, x4;
    double settle0[LANES], settle1[LANES], alive[LANES];
    for (int l = 0; l < LANES; l++) {
        x.q0[l] = starts0[l];
        x.q1[l] = starts1[l];
        x.w0[l] = 0.0;
        x.w1[l] = 0.0;
        settle0[l] = 0.0;
        settle1[l] = 0.0;
        alive[l] = 1.0;
    }
    for (long k = 0; k < STEPS; k++) {
        double t = k * H, a1[LANES], b1[LANES], a2[LANES], b2[LANES], a3[LANES], b3[LANES];
        double a4[LANES], b4[LANES];
        accel(t, &x, a1, b1);
        axpy(&x, a1, b1, x.w0, x.w1, 0.5 * H, &x2);
        accel(t + 0.5 * H, &x2, a2, b2);
        axpy(&x, a2, b2, x2.w0, x2.w1, 0.5 * H, &x3);
        accel(t + 0.5 * H, &x3, a3, b3);
        axpy(&x, a3, b3, x3.w0, x3.w1, H, &x4);
        accel(t + H, &x4, a4, b4);
        const double qd = RATE * t;
        int any_alive = 0;
#pragma omp simd reduction(| : any_alive)
        for (int l = 0; l < LANES; l++) {
            /* Settling of the row at t: the time |e| last came below the threshold. */
            double e0 = fabs(x.q0[l] - qd), e1 = fabs(x.q1[l] - qd);
            settle0[l] = e0 > THRESHOLD ? -1.0 : (settle0[l] < 0.0 ? t : settle0[l]);
            settle1[l] = e1 > THRESHOLD ? -1.0 : (settle1[l] < 0.0 ? t : settle1[l]);
            double nq0 = x.q0[l] + H / 6.0 * (x.w0[l] + 2.0 * (x2.w0[l] + x3.w0[l]) + x4.w0[l]);
            double nq1 = x.q1[l] + H / 6.0 * (x.w1[l] + 2.0 * (x2.w1[l] + x3.w1[l]) + x4.w1[l]);
            double nw0 = x.w0[l] + H / 6.0 * (a1[l] + 2.0 * (a2[l] + a3[l]) + a4[l]);
            double nw1 = x.w1[l] + H / 6.0 * (b1[l] + 2.0 * (b2[l] + b3[l]) + b4[l]);
            /* A lane whose state leaves the bounds (or is NaN) stops where it was. */
            int ok = fabs(nq0) <= MAX_Q && fabs(nq1) <= MAX_Q && fabs(nw0) <= MAX_V &&
                     fabs(nw1) <= MAX_V && alive[l] != 0.0;
            alive[l] = ok ? 1.0 : 0.0;
            x.q0[l] = ok ? nq0 : x.q0[l];
            x.q1[l] = ok ? nq1 : x.q1[l];
            x.w0[l] = ok ? nw0 : x.w0[l];
            x.w1[l] = ok ? nw1 : x.w1[l];
            any_alive |= ok;
        }
        if (!any_alive) break;
    }
    /* The final row's settling (the sweep's `finish`), then the cells that settled. */
    const double qe = RATE * STEPS * H;
    int settled = 0;
    for (int l = 0; l < valid; l++) {
        int s0 = fabs(x.q0[l] - qe) <= THRESHOLD && settle0[l] >= 0.0;
        int s1 = fabs(x.q1[l] - qe) <= THRESHOLD && settle1[l] >= 0.0;
        settled += alive[l] != 0.0 && s0 && s1;
    }
    return settled;
}

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 64;
    int threads = argc > 2 ? atoi(argv[2]) : 1;
    if (n < 2) n = 2;
    long runs = (long)n * n, chunks = (runs + LANES - 1) / LANES;
    double *s0 = malloc(sizeof(double) * chunks * LANES);
    double *s1 = malloc(sizeof(double) * chunks * LANES);
    for (long i = 0; i < chunks * LANES; i++) {
        long c = i < runs ? i : runs - 1; /* short chunks repeat the last start */
        s0[i] = (-180.0 + 360.0 * (double)(c / n) / (n - 1)) * M_PI / 180.0;
        s1[i] = (-180.0 + 360.0 * (double)(c % n) / (n - 1)) * M_PI / 180.0;
    }
    long settled = 0;
    double t0 = omp_get_wtime();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) reduction(+ : settled)
    for (long c = 0; c < chunks; c++) {
        long left = runs - c * LANES;
        int got = chunk(s0 + c * LANES, s1 + c * LANES, left < LANES ? (int)left : LANES);
        settled += got;
    }
    double secs = omp_get_wtime() - t0;
    printf("settled %ld of %ld\n", settled, runs);
    fprintf(stderr, "%.0f\n", (double)runs * STEPS / secs);
    free(s0);
    free(s1);
    return 0;
}
