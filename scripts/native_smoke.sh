#!/usr/bin/env bash
# Native smoke test: opens the app in a virtual X server, renders 60 frames, saves the
# window's image and checks that it is not blank (scripts/png_stats.py counts colours and arm pixels).
# Needs: apt xvfb xauth mesa-vulkan-drivers libvulkan1 libgl1-mesa-dri libegl1 libxkbcommon-x11-0 (python3 checks the PNG)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
OUT="$ROOT/target/native"
mkdir -p "$OUT"
rm -f "$OUT/shot.png"

# The binary as `cargo test --workspace` builds it (same features: no second egui build).
cargo test --workspace --no-run
BIN="$TARGET_DIR/debug/brazo-app"

export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"
start=$(date +%s.%N)
timeout 180 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$BIN" --frames 60 --speed 3 --screenshot "$OUT/shot.png"
end=$(date +%s.%N)
echo "app ran and exited 0 in $(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.1f", b-a}') s"

test -s "$OUT/shot.png" || { echo "FAIL: no screenshot" >&2; exit 1; }
read -r size colours arm trail < <(python3 "$ROOT/scripts/png_stats.py" "$OUT/shot.png" 35,180,243 255,221,0)
echo "screenshot $size: $colours distinct colours, $arm arm-colour pixels, $trail trail-colour pixels"
fail=0
[ "$colours" -gt 100 ] || { echo "FAIL: screenshot looks blank" >&2; fail=1; }
[ "$arm" -gt 200 ] || { echo "FAIL: arm not drawn" >&2; fail=1; }
[ "$trail" -gt 30 ] || { echo "FAIL: tip trail not drawn" >&2; fail=1; }

# --save-scenario: a preset opened by name and saved without edits gives the same run as the
# preset itself (byte-identical CSV from `brazo run`).
BRAZO="$TARGET_DIR/debug/brazo"
rm -f "$OUT/saved.toml"
timeout 180 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$BIN" --scenario seed000_table45_sliding --frames 5 --save-scenario "$OUT/saved.toml"
test -s "$OUT/saved.toml" || { echo "FAIL: --save-scenario wrote nothing" >&2; fail=1; }
"$BRAZO" run seed000_table45_sliding --csv "$OUT/preset.csv" --every 100 > /dev/null
"$BRAZO" run "$OUT/saved.toml" --csv "$OUT/saved.csv" --every 100 > /dev/null
if cmp -s "$OUT/preset.csv" "$OUT/saved.csv"; then
  echo "saved scenario reproduces the preset's run ($(wc -l < "$OUT/saved.csv") CSV rows identical)"
else
  echo "FAIL: the saved scenario runs differently from the preset" >&2; fail=1
fi
# --compare: the runs of a compare preset overlaid, each in its colour (panels/mod.rs RUN_COLORS).
rm -f "$OUT/compare.png"
timeout 180 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$BIN" --compare compare_seed000_tables45_laws --speed 3 --frames 40 --screenshot "$OUT/compare.png"
test -s "$OUT/compare.png" || { echo "FAIL: --compare wrote no screenshot" >&2; fail=1; }
read -r size colours c1 c2 c3 c4 < <(python3 "$ROOT/scripts/png_stats.py" "$OUT/compare.png" \
  255,221,0 35,180,243 243,80,80 63,203,80)
echo "compare screenshot $size: run-colour pixels $c1, $c2, $c3, $c4"
for c in "$c1" "$c2" "$c3" "$c4"; do
  [ "$c" -gt 30 ] || { echo "FAIL: a compared run is not drawn" >&2; fail=1; }
done
# --seeds ITEM: the Seeds window on Table 5 (its cells computed before the shot), and seed
# 003's Figures 1-2 panel.
rm -f "$OUT/seeds.png" "$OUT/figures.png"
timeout 180 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$BIN" --seeds "Table 5" --frames 60 --screenshot "$OUT/seeds.png"
test -s "$OUT/seeds.png" || { echo "FAIL: --seeds wrote no screenshot" >&2; fail=1; }
timeout 180 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$BIN" --scenario seed003_table2_tau_a --figures --frames 30 --screenshot "$OUT/figures.png"
test -s "$OUT/figures.png" || { echo "FAIL: --figures wrote no screenshot" >&2; fail=1; }
# --export-csv: the rows recorded after the frames are the first rows of `brazo run` of the
# same preset, at the recording stride (1 ms = 10 steps of 0.1 ms here), byte for byte.
rm -f "$OUT/export.csv"
timeout 180 xvfb-run -a -s "-screen 0 1280x800x24" \
  "$BIN" --scenario seed000_table45_ctrl23 --frames 20 --export-csv "$OUT/export.csv"
"$BRAZO" run seed000_table45_ctrl23 --csv "$OUT/export_ref.csv" --every 10 > /dev/null
rows=$(wc -l < "$OUT/export.csv")
if [ "$rows" -gt 2 ] && head -n "$rows" "$OUT/export_ref.csv" | cmp -s - "$OUT/export.csv"; then
  echo "--export-csv: $((rows - 1)) rows identical to brazo run --every 10"
else
  echo "FAIL: --export-csv ($rows lines) differs from brazo run's rows" >&2; fail=1
fi
# A narrow window (a phone): the views first, the controls behind the bar.
rm -f "$OUT/phone.png"
timeout 180 xvfb-run -a -s "-screen 0 1280x900x24" \
  "$BIN" --size 390x844 --frames 20 --screenshot "$OUT/phone.png"
test -s "$OUT/phone.png" || { echo "FAIL: --size 390x844 wrote no screenshot" >&2; fail=1; }
# Non-finite or out-of-range flags are refused before any window opens: each under the virtual
# X server (so that a flag wrongly accepted would open the window and run, not fail for want of a
# display), with exit status 2 and its own message. A flag accepted by mistake runs until the
# timeout (no --frames) and fails here.
refusals=0
while IFS='|' read -r bad want; do
  [ -n "$bad" ] || continue
  set +e
  # shellcheck disable=SC2086
  msg=$(timeout 60 xvfb-run -a -s "-screen 0 1280x800x24" "$BIN" $bad 2>&1 >/dev/null)
  rc=$?
  set -e
  if [ "$rc" -ne 2 ]; then
    echo "FAIL: brazo-app $bad exited $rc, not 2 (refused): ${msg:0:200}" >&2; fail=1
  elif ! grep -qF -- "$want" <<<"$msg"; then
    echo "FAIL: brazo-app $bad was refused without saying \"$want\": ${msg:0:200}" >&2; fail=1
  else
    refusals=$((refusals + 1))
  fi
done <<'CASES'
--speed nan|--speed nan: expected a number in [
--speed inf|--speed inf: expected a number in [
--speed 0|--speed 0: expected a number in [
--prerun-s -1|--prerun-s -1: expected seconds in [0, 1e5]
--at-end sometimes|--at-end sometimes: expected pause, continue or loop
--compare|--compare needs at least one file or preset
--compare no_such_comparison|no_such_comparison: no such file, and no preset of that name
--scenario feeding_circle --compare feeding_circle|give one of --scenario, --compare and --link
--seeds Table99|--seeds Table99: no such table or figure
--size 10x10|--size 10x10: expected WxH in points
--size wide|--size wide: expected WxH in points
--export-csv out.csv|--frames goes with --screenshot
--link x --scenario feeding_circle|give one of --scenario, --compare and --link
--frames 5|--frames goes with --screenshot
--no-such-flag|unknown argument --no-such-flag
CASES
echo "refused flags: $refusals of 15, each with exit 2 and its message"
[ "$fail" -eq 0 ] && echo "native smoke: ok ($OUT/shot.png)"
exit "$fail"
