#!/usr/bin/env bash
# `brazo sweep` against a hand-written SIMD C loop of the same sweep, side by side in one run:
# assets/bench/seed000_sweep_pd_1ms.toml (seed-000 arm, PD + gravity, RK4 at h = 1 ms, 10 s)
# over a --grid N map (crates/sim/benches/c/sweep_soa.c: 8 trajectories per vector, glibc's
# vector sin/cos, gcc -O3 -march=native -ffast-math, OpenMP threads).
#
#   bash scripts/bench_sweep.sh [--reps R] [--grid N]
#
# Prints the best of R alternating runs (default 5; --grid 32, 1,024 runs × 10,000 steps), in
# M steps/s, on 1 thread and on every core: the C loop, `brazo sweep` (the exact batch engine)
# and `brazo sweep --numerics fast`, each with its ratio to the C loop of the same thread
# count. Brazo's figures are what it prints (the sweep itself, CSV written). Both count the
# settled cells: they must agree. BRAZO_BASELINE=/path/to/an/older/brazo adds its rows.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/machine.sh
source scripts/machine.sh
reps=5
grid=32
while [ $# -gt 0 ]; do
  case "$1" in
    --reps) reps="$2"; shift ;;
    --grid) grid="$2"; shift ;;
    *) echo "bench_sweep: unknown argument $1 (use --reps R, --grid N)" >&2; exit 2 ;;
  esac
  shift
done
command -v gcc >/dev/null || { echo "bench_sweep: gcc is missing (apt install gcc)" >&2; exit 1; }
target_dir="${CARGO_TARGET_DIR:-target}"
out="$target_dir/bench_sweep"
mkdir -p "$out"
cargo build --quiet --release -p brazo-cli
brazo="$target_dir/release/brazo"
gcc -O3 -march=native -mprefer-vector-width=512 -ffast-math -fopenmp \
  -o "$out/sweep_soa" crates/sim/benches/c/sweep_soa.c -lm
scenario=assets/bench/seed000_sweep_pd_1ms.toml
cores=$(nproc)
baseline="${BRAZO_BASELINE:-}"

better() { awk -v a="$1" -v b="$2" 'BEGIN { print (a > b ? a : b) }'; }
# `brazo sweep`'s rate (M steps/s) and settled count, from its summary line.
brazo_rate() { sed -n 's/.* \([0-9.]*\) M steps\/s.*/\1/p' "$1"; }
brazo_settled() { sed -n 's/^\([0-9]*\) of [0-9]* initial conditions settled.*/\1/p' "$1"; }

declare -A best
rows=(c exact fast)
[ -n "$baseline" ] && rows+=(base_exact base_fast)
for threads in 1 "$cores"; do
  for row in "${rows[@]}"; do best[$row,$threads]=0; done
done
c_settled=""; b_settled=""
for r in $(seq 1 "$reps"); do
  for threads in 1 "$cores"; do
    rate=$("$out/sweep_soa" "$grid" "$threads" 2>&1 >"$out/c.txt")
    c_settled=$(awk '{ print $2 }' "$out/c.txt")
    best[c,$threads]=$(better "${best[c,$threads]}" "$(awk -v r="$rate" 'BEGIN { print r / 1e6 }')")
    for numerics in exact fast; do
      "$brazo" sweep "$scenario" --grid "$grid" --threads "$threads" --numerics "$numerics" \
        --csv "$out/map_$numerics.csv" 2>"$out/brazo.txt"
      best[$numerics,$threads]=$(better "${best[$numerics,$threads]}" "$(brazo_rate "$out/brazo.txt")")
      b_settled=$(brazo_settled "$out/brazo.txt")
      if [ -n "$baseline" ]; then
        "$baseline" sweep "$scenario" --grid "$grid" --threads "$threads" --numerics "$numerics" \
          --csv "$out/base_$numerics.csv" 2>"$out/base.txt"
        best[base_$numerics,$threads]=$(better "${best[base_$numerics,$threads]}" "$(brazo_rate "$out/base.txt")")
      fi
    done
  done
done
cmp -s "$out/map_exact.csv" "$out/map_fast.csv" && same=yes || same=no
echo "== --grid $grid sweep, seed-000 arm, PD + gravity, RK4 h = 1 ms, 10 s (best of $reps, alternating) =="
printf "%-50s %14s %10s %14s %10s\n" "" "1 thread" "vs C" "$cores threads" "vs C"
label() {
  case "$1" in
    c) echo "C SIMD loop (gcc -O3 -march=native -ffast-math)" ;;
    exact) echo "brazo sweep (batch engine, exact)" ;;
    fast) echo "brazo sweep --numerics fast" ;;
    base_exact) echo "baseline brazo sweep" ;;
    base_fast) echo "baseline brazo sweep --numerics fast" ;;
  esac
}
for row in "${rows[@]}"; do
  awk -v l="$(label "$row")" -v a="${best[$row,1]}" -v ca="${best[c,1]}" \
    -v b="${best[$row,$cores]}" -v cb="${best[c,$cores]}" 'BEGIN {
    printf "%-50s %14.1f %9.2fx %14.1f %9.2fx\n", l, a, a / ca, b, b / cb }'
done
echo "settled cells: C loop $c_settled, brazo $b_settled; exact and fast maps identical: $same"
echo "$(machine_line); brazo's lanes: $(sed -n 's/.*(batch engine, \(.*\)).*/\1/p' "$out/brazo.txt")"
