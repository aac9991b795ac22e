#!/usr/bin/env bash
# Frame time and memory against run length, under Xvfb (CPU rasteriser: lavapipe/llvmpipe).
#
# For each simulated length T (1 min, 10 min, 1 h of the default preset, continued past its
# duration) the app first simulates and records T seconds, then draws FRAMES frames at x1000;
# it prints the frame interval p50/p95/max, the points it holds and the peak RSS.
# Then the issue's own measurement: FRAMES_LIVE frames at x1000 from t = 0, wall time and RSS.
#
# BASELINE_BIN=path/to/older/brazo-app adds that binary's live run, measured the same way in the
# same run (an older build has no --prerun-s/--stats: only wall time and RSS are compared).
# Last, frame time while the region-of-attraction map computes (--roa) against the same window
# idle, same run: p50/p95 of each and their ratios. ONLY=map runs that section alone; BIN=… a
# build other than the release one (e.g. target/debug/brazo-app, for a quick look).
# Not part of the test command (it takes minutes); run by hand: bash scripts/bench_frames.sh
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
FRAMES="${FRAMES:-60}"
FRAMES_LIVE="${FRAMES_LIVE:-100 400}"
LENGTHS="${LENGTHS:-60 600 3600}"
if [ -z "${BIN:-}" ]; then
  cargo build --release -p brazo-app
fi
BIN="${BIN:-$ROOT/target/release/brazo-app}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"
OUT="$(mktemp -d)"

xrun() {
  timeout 900 xvfb-run -a -s "-screen 0 1280x800x24" /usr/bin/time -f "rss_kb %M wall_s %e" "$@"
}

map_frames() {
  local frames="${MAP_FRAMES:-200}"
  echo "== frame interval while the map computes (seed000_ic_sweep_ctrl23, $frames frames) =="
  local p50=() p95=()
  for mode in idle map; do
    local flag=""
    [ "$mode" = map ] && flag="--roa"
    # shellcheck disable=SC2086
    xrun "$BIN" --scenario seed000_ic_sweep_ctrl23 $flag --stats --frames "$frames" \
      --save-scenario "$OUT/m.toml" 2> "$OUT/log" || { cat "$OUT/log"; exit 1; }
    local stats
    stats=$(grep '^stats:' "$OUT/log" | sed 's/^stats: //')
    echo "$mode: $stats"
    p50+=("$(grep -o 'p50 [0-9.]*' <<<"$stats" | awk '{print $2}')")
    p95+=("$(grep -o 'p95 [0-9.]*' <<<"$stats" | awk '{print $2}')")
  done
  awk -v a="${p50[0]}" -v b="${p50[1]}" -v c="${p95[0]}" -v d="${p95[1]}" \
    'BEGIN { printf "map / idle: p50 %.2fx, p95 %.2fx\n", b / a, d / c }'
}
if [ "${ONLY:-}" = map ]; then
  map_frames
  exit 0
fi

echo "== frame cost after T simulated seconds (feeding_circle, x1000, $FRAMES frames) =="
for T in $LENGTHS; do
  xrun "$BIN" --scenario feeding_circle --speed 1000 --at-end continue --prerun-s "$T" \
    --stats --frames "$FRAMES" --save-scenario "$OUT/s.toml" 2> "$OUT/log" || { cat "$OUT/log"; exit 1; }
  stats=$(grep '^stats:' "$OUT/log" | sed 's/^stats: //')
  rss=$(grep -o 'rss_kb [0-9]*' "$OUT/log" | awk '{printf "%.0f", $2/1024}')
  echo "T = ${T} s: $stats rss_MB $rss"
done

live() {
  local label="$1"; shift
  for N in $FRAMES_LIVE; do
    xrun "$@" --speed 1000 --frames "$N" --screenshot "$OUT/shot.png" 2> "$OUT/log" || { cat "$OUT/log"; exit 1; }
    local wall rss
    wall=$(grep -o 'wall_s [0-9.]*' "$OUT/log" | awk '{print $2}')
    rss=$(grep -o 'rss_kb [0-9]*' "$OUT/log" | awk '{printf "%.0f", $2/1024}')
    echo "$label: $N frames at x1000 from t = 0: wall ${wall} s, rss ${rss} MB"
  done
}
echo "== live at x1000 from t = 0 (the issue's measurement) =="
live "this build" "$BIN" --at-end continue
if [ -n "${BASELINE_BIN:-}" ]; then
  live "baseline $(basename "$(dirname "$(dirname "$BASELINE_BIN")")")" "$BASELINE_BIN"
fi
map_frames
