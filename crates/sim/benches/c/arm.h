/* Seed 000's arm and the benches' ramp reference, shared by the C baselines (law23_loop.c,
 * sweep_soa.c); the same constants as crates/sim/benches/common/mod.rs and the preset
 * scenarios the baselines are run against. */
#ifndef BRAZO_BENCH_ARM_H
#define BRAZO_BENCH_ARM_H

#define L1 0.1   /* link 1 length (m) */
#define L2 0.15  /* link 2 length (m) */
#define M1 0.05  /* link 1 mass (kg) */
#define M2 0.03  /* link 2 mass (kg) */
#define G 9.81   /* gravity (m/s^2) */
#define RATE 0.2 /* the ramp reference's rate on both joints (rad/s), from 0 at t = 0 */

#endif
