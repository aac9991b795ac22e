/* The hand-written C loop `brazo run` is measured against (scripts/bench_run.sh): seed 000's
 * arm (L1 = 0.1, L2 = 0.15, M1 = 0.05, M2 = 0.03, g = 9.81) under Lyapunov law (23) with
 * alpha = 0.3, a ramp reference of 0.2 rad/s on both joints, RK4 with the law in every stage,
 * from q = (30, -60) degrees at rest. Closed form, scalars only, no metrics.
 * Usage: law23_loop STEPS H   (prints the final q1, and steps/s on stderr). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "arm.h"

#define ALPHA 0.3

static void accel(double t, const double q[2], const double w[2], double a[2]) {
    double s2 = sin(q[1]), c2 = cos(q[1]), s1 = sin(q[0]), s12 = sin(q[0] + q[1]);
    double d4 = M2 * L2 * L2;
    double d2 = d4 + M2 * L1 * L2 * c2;
    double d1 = (M1 + M2) * L1 * L1 + d4 + 2.0 * M2 * L1 * L2 * c2;
    double h = M2 * L1 * L2 * s2;
    double c11 = -h * w[1], c12 = -h * (w[0] + w[1]), c21 = h * w[0];
    double g2 = -M2 * G * L2 * s12;
    double g1 = -(M1 + M2) * G * L1 * s1 + g2;
    double cw0 = c11 * w[0] + c12 * w[1], cw1 = c21 * w[0];
    double qd = RATE * t;
    double e0 = q[0] - qd, e1 = q[1] - qd, de0 = w[0] - RATE, de1 = w[1] - RATE;
    double tau0 = c11 * RATE + c12 * RATE + g1 - 2.0 * ALPHA * e0 - de0;
    double tau1 = c21 * RATE + g2 - 2.0 * ALPHA * e1 - de1;
    double r0 = tau0 - cw0 - g1, r1 = tau1 - cw1 - g2;
    double det = d1 * d4 - d2 * d2;
    a[0] = (d4 * r0 - d2 * r1) / det;
    a[1] = (d1 * r1 - d2 * r0) / det;
}

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 1000000;
    double hs = argc > 2 ? atof(argv[2]) : 1e-4;
    double q[2] = {30.0 * M_PI / 180.0, -60.0 * M_PI / 180.0}, w[2] = {0.0, 0.0};
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long k = 0; k < steps; k++) {
        double t = k * hs, a1[2], a2[2], a3[2], a4[2];
        double q2[2], w2[2], q3[2], w3[2], q4[2], w4[2];
        accel(t, q, w, a1);
        for (int i = 0; i < 2; i++) { q2[i] = q[i] + 0.5 * hs * w[i]; w2[i] = w[i] + 0.5 * hs * a1[i]; }
        accel(t + 0.5 * hs, q2, w2, a2);
        for (int i = 0; i < 2; i++) { q3[i] = q[i] + 0.5 * hs * w2[i]; w3[i] = w[i] + 0.5 * hs * a2[i]; }
        accel(t + 0.5 * hs, q3, w3, a3);
        for (int i = 0; i < 2; i++) { q4[i] = q[i] + hs * w3[i]; w4[i] = w[i] + hs * a3[i]; }
        accel(t + hs, q4, w4, a4);
        for (int i = 0; i < 2; i++) {
            q[i] += hs / 6.0 * (w[i] + 2.0 * w2[i] + 2.0 * w3[i] + w4[i]);
            w[i] += hs / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double secs = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    printf("%.17g\n", q[0]);
    fprintf(stderr, "%.0f\n", steps / secs);
    return 0;
}
