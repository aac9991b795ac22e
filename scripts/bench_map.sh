#!/usr/bin/env bash
# The region-of-attraction map's speed natively and in headless Chromium, in the same run: the
# default preset's map (exact: every point; GRID points per axis, default 65; HORIZON s a start,
# default 1) computed by `brazo sweep` on every core (the batch engine, release build) and by
# the web app (web/dist, built if missing) in Web Workers, one per core, on the batch engine and
# then on the scalar one; prints each one's
# seconds, cells/s and steps/s (cells × steps a start: what the map asks for; a diverged start
# stops early in both), the browser against native, and the page's frame time p50/p95 idle
# against while the map computes. Both compute the same cells (`brazo sweep`'s, bit for bit).
# The GPU path (`brazo sweep --engine gpu`, on the adapter wgpu finds: lavapipe on a machine
# without a GPU) is timed in the same run, its cells compared with the CPU's by class.
# BROWSER=0 skips the browser. Not part of the test command (minutes); run by hand:
# bash scripts/bench_map.sh
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
GRID="${GRID:-65}"
HORIZON="${HORIZON:-1}"
cargo build --release -p brazo-cli
BROWSER="${BROWSER:-1}"
if [ "$BROWSER" = 1 ] && { [ ! -f web/dist/index.html ] || [ ! -f web/dist/worker.js ] || [ "${REBUILD:-0}" = 1 ]; }; then
  bash web/build.sh
fi
if [ "$BROWSER" = 1 ] && [ ! -d tests/browser/node_modules/playwright-core ]; then
  (cd tests/browser && npm install --no-audit --no-fund)
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
src=assets/scenarios/feeding_circle.toml
sed "s/^duration_s = .*/duration_s = $HORIZON/" "$src" > "$tmp/map.toml"
step_s="$(sed -n 's/^step_s = //p' "$src" | head -1)"
cores="$(nproc)"

start=$(date +%s%N)
target/release/brazo sweep "$tmp/map.toml" --grid "$GRID" --engine batch --threads "$cores" \
  --csv "$tmp/native.csv" > /dev/null
native_s=$(python3 -c "print(($(date +%s%N) - $start) / 1e9)")
start=$(date +%s%N)
gpu_line="$(target/release/brazo sweep "$tmp/map.toml" --grid "$GRID" --engine gpu \
  --csv "$tmp/gpu.csv" 2>&1 >/dev/null | tail -1)" || gpu_line="no GPU path: $gpu_line"
gpu_s=$(python3 -c "print(($(date +%s%N) - $start) / 1e9)")
browser='{}'
if [ "$BROWSER" = 1 ]; then
  browser="$(node tests/browser/bench_map.mjs web/dist "$GRID" "$HORIZON")"
fi

python3 - "$GRID" "$HORIZON" "$step_s" "$cores" "$native_s" "$browser" "$gpu_s" "$gpu_line" "$tmp" <<'PY'
import csv, json, os, sys
grid, horizon, step_s, cores, native_s = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
b = json.loads(sys.argv[6])
gpu_s, gpu_line, tmp = float(sys.argv[7]), sys.argv[8], sys.argv[9]
cells = grid * grid
steps = cells * round(horizon / step_s)
print(f"map: default preset, {grid} x {grid} exact, {horizon} s a start at h = {step_s} s: "
      f"{cells} starts, {steps / 1e6:.0f} M steps; {cores} cores")
print(f"{'':56} {'seconds':>9} {'cells/s':>9} {'M steps/s':>10}")
rows = [(f"native (brazo sweep, {cores} threads)", native_s)]
gpu_csv = os.path.join(tmp, "gpu.csv")
if os.path.exists(gpu_csv):
    adapter = gpu_line.rsplit("(GPU, ", 1)[-1].rstrip(")")
    rows.append((f"native GPU ({adapter})"[:56], gpu_s))
if b:
    rows += [("browser: " + b["engine"].split(";")[0], b["seconds"]),
             ("browser: " + b["scalar_engine"].split(";")[0], b["scalar_seconds"])]
for name, s in rows:
    print(f"{name:56} {s:9.2f} {cells / s:9.0f} {steps / s / 1e6:10.1f}   x{native_s / s:.2f} of native")
def classes(path):
    with open(path) as f:
        return [(r["settled"], r["settling_s"]) for r in csv.DictReader(f)]
if os.path.exists(gpu_csv):
    cpu, gpu = classes(os.path.join(tmp, "native.csv")), classes(gpu_csv)
    same = sum(1 for c, g in zip(cpu, gpu) if c[0] == g[0])
    print(f"GPU cells in the CPU's class: {same} of {len(cpu)}")
else:
    print(gpu_line)
if not b:
    sys.exit(0)
print(f"page frame ms idle: p50 {b['idle_p50']:.1f} p95 {b['idle_p95']:.1f} ({b['idle_frames']} frames); "
      f"while the map computes: p50 {b['busy_p50']:.1f} p95 {b['busy_p95']:.1f} ({b['busy_frames']} frames); "
      f"p95 ratio {b['busy_p95'] / b['idle_p95']:.2f}; the finished map drawn: p50 {b['drawn_p50']:.1f} "
      f"p95 {b['drawn_p95']:.1f} ({b['drawn_frames']} frames): computing / drawn p95 {b['busy_p95'] / b['drawn_p95']:.2f}")
PY
