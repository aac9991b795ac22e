#!/usr/bin/env bash
# `brazo run` against a hand-written C loop of the same law, side by side in one run:
# seed 000's arm under law (23), RK4 at h = 1e-4, 1,000,000 steps
# (assets/bench/seed000_law23_1M_steps.toml; crates/sim/benches/c/law23_loop.c).
#
#   bash scripts/bench_run.sh [--reps R]
#
# Prints the best of R alternating runs (default 5), in M steps/s, of: the C loop at -O2 and
# at -O3 -march=native; `brazo run` (the metrics table); `brazo run --csv --every 100` (the
# metrics and 10,000 CSV rows with V and V̇); and each one's ratio to the -O2 C loop. Brazo's
# figures are its whole process (parse, build, run, print: a few ms of the ~0.3 s). The final
# q1 of the C loop and of Brazo's CSV are printed too: the same trajectory.
# BRAZO_BASELINE=/path/to/an/older/brazo adds its two rows, measured in the same alternation
# (a before/after of a change).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/machine.sh
source scripts/machine.sh
reps=5
while [ $# -gt 0 ]; do
  case "$1" in
    --reps) reps="$2"; shift ;;
    *) echo "bench_run: unknown argument $1 (use --reps R)" >&2; exit 2 ;;
  esac
  shift
done
command -v gcc >/dev/null || { echo "bench_run: gcc is missing (apt install gcc)" >&2; exit 1; }
target_dir="${CARGO_TARGET_DIR:-target}"
out="$target_dir/bench_run"
mkdir -p "$out"
cargo build --quiet --release -p brazo-cli
brazo="$target_dir/release/brazo"
gcc -O2 -o "$out/c_O2" crates/sim/benches/c/law23_loop.c -lm
gcc -O3 -march=native -o "$out/c_O3" crates/sim/benches/c/law23_loop.c -lm
scenario=assets/bench/seed000_law23_1M_steps.toml
steps=1000000

now() { date +%s.%N; }
best_c_O2=0; best_c_O3=0; best_run=0; best_csv=0; base_run=0; base_csv=0
baseline="${BRAZO_BASELINE:-}"
rate() { awk -v a="$1" -v b="$2" -v n="$steps" 'BEGIN { print n / (b - a) }'; }
better() { awk -v a="$1" -v b="$2" 'BEGIN { print (a > b ? a : b) }'; }
for r in $(seq 1 "$reps"); do
  c=$("$out/c_O2" "$steps" 1e-4 2>&1 >/dev/null); best_c_O2=$(better "$best_c_O2" "$c")
  c=$("$out/c_O3" "$steps" 1e-4 2>&1 >/dev/null); best_c_O3=$(better "$best_c_O3" "$c")
  t0=$(now); "$brazo" run "$scenario" >/dev/null; t1=$(now)
  best_run=$(better "$best_run" "$(rate "$t0" "$t1")")
  t0=$(now); "$brazo" run "$scenario" --csv "$out/rows.csv" --every 100 >/dev/null; t1=$(now)
  best_csv=$(better "$best_csv" "$(rate "$t0" "$t1")")
  if [ -n "$baseline" ]; then
    t0=$(now); "$baseline" run "$scenario" >/dev/null; t1=$(now)
    base_run=$(better "$base_run" "$(rate "$t0" "$t1")")
    t0=$(now); "$baseline" run "$scenario" --csv "$out/base_rows.csv" --every 100 >/dev/null; t1=$(now)
    base_csv=$(better "$base_csv" "$(rate "$t0" "$t1")")
  fi
done
q_c=$("$out/c_O2" "$steps" 1e-4 2>/dev/null)
q_brazo=$(tail -1 "$out/rows.csv" | cut -d, -f2)
echo "== law (23), seed-000 arm, RK4 h = 1e-4, $steps steps (best of $reps, alternating) =="
awk -v o2="$best_c_O2" -v o3="$best_c_O3" -v run="$best_run" -v csv="$best_csv" \
  -v brun="$base_run" -v bcsv="$base_csv" 'BEGIN {
  printf "%-52s %10s %10s\n", "", "M steps/s", "vs C -O2"
  printf "%-52s %10.2f %9.2fx\n", "C loop, gcc -O2", o2 / 1e6, 1
  printf "%-52s %10.2f %9.2fx\n", "C loop, gcc -O3 -march=native", o3 / 1e6, o3 / o2
  printf "%-52s %10.2f %9.2fx\n", "brazo run (metrics)", run / 1e6, run / o2
  printf "%-52s %10.2f %9.2fx\n", "brazo run --csv --every 100 (metrics, V and V̇ rows)", csv / 1e6, csv / o2
  if (brun > 0) {
    printf "%-52s %10.2f %9.2fx\n", "baseline brazo run", brun / 1e6, brun / o2
    printf "%-52s %10.2f %9.2fx\n", "baseline brazo run --csv --every 100", bcsv / 1e6, bcsv / o2
  }
}'
echo "final q1: C loop $q_c, brazo $q_brazo (rad)"
machine_line
