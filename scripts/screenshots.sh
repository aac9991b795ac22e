#!/usr/bin/env bash
# Regenerates the screenshots of README.md and docs/guide.md: every image is drawn by the app
# itself (`brazo-app --frames N --screenshot`) in a virtual X server, none by hand.
# Usage: bash scripts/screenshots.sh [OUT_DIR]   (default docs/img). Takes a few minutes.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
OUT="${1:-$ROOT/docs/img}"
mkdir -p "$OUT"
# The debug build (dependencies optimised, see Cargo.toml) shares the test build.
cargo build -p brazo-app
BIN="${CARGO_TARGET_DIR:-$ROOT/target}/debug/brazo-app"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"

# name, window size, then the app's arguments.
shot() {
  local name="$1" size="$2"
  shift 2
  echo "docs/img/$name.png: brazo-app $* --size $size"
  timeout 300 xvfb-run -a -s "-screen 0 2600x1500x24" \
    "$BIN" --size "$size" "$@" --screenshot "$OUT/$name.png"
}

# The default preset: the spoon tip on its circle, sliding mode with tanh.
shot main 1280x800 --scenario feeding_circle --prerun-s 6 --frames 30
# Sliding mode (49) with sign(): chattering on the phase plane and in the torque spectrum.
shot chattering 1280x800 --scenario seed000_table45_sliding --prerun-s 8 --frames 30
# The switch trade-off: sign, sat, tanh, a faster sample and super-twisting under the same hold.
shot super_twisting 1280x800 --compare compare_seed000_sliding_switch --speed 1 --frames 200
# PD + gravity against PID + gravity under a payload the model does not know (seed 003's arm).
shot pid 1280x800 --compare compare_seed003_pd_pid_payload --speed 3 --frames 200
# Compare mode: the four laws of Tables 4-5 from the same start.
shot compare 1280x800 --compare compare_seed000_tables45_laws --speed 3 --frames 80
# The Seeds window on Table 5: the seed's cells beside Brazo's, with verdicts.
shot seeds 1280x800 --seeds "Table 5" --frames 80
# Seed 003's 3-DOF arm in 3-D, and its Figures 1-2 panel with the same parameters.
shot arm3d 1280x800 --scenario seed003_table2_tau_so --prerun-s 2 --frames 30
shot figures 1280x800 --scenario seed003_table2_tau_a --figures --frames 30
# The user's own law: PD + gravity typed as text, its energy function V and V̇ computed.
shot law_editor 1280x800 --scenario custom_pd_gravity --law-editor --prerun-s 3 --frames 30
# Arms read from URDF: the UR5 under PD + gravity, the Panda under computed torque (their
# browser twins, docs/img/*_browser.png, are tests/browser/e2e.mjs's screenshots).
shot ur5 1280x800 --scenario urdf_ur5_pd_gravity --prerun-s 1 --frames 30
shot panda 1280x800 --scenario urdf_panda_computed_torque --prerun-s 1 --frames 30
# The Panda compared under computed torque and PD + gravity, with and without a payload.
shot panda_compare 1280x800 --compare compare_urdf_panda_payload --speed 1 --frames 120
# The SO-101 drawn with its STL meshes, opened from example-robot-data's tree (PyPI, not
# bundled): fetched into target/ when not there; the view's part of the window kept.
ERD="$ROOT/target/example-robot-data"
if [ ! -d "$ERD/cmeel.prefix" ]; then
  mkdir -p "$ERD"
  pip download example-robot-data==6.0.0 --no-deps -d "$ERD" -q
  unzip -q -o "$ERD"/example_robot_data-*.whl -d "$ERD"
fi
shot so101_meshes_window 1500x950 --no-restore --frames 90 \
  --scenario "$ERD/cmeel.prefix/share/example-robot-data/robots/so_arm_description/urdf/so101.urdf"
convert "$OUT/so101_meshes_window.png" -crop 560x470+362+0 +repage "$OUT/so101_meshes.png"
rm "$OUT/so101_meshes_window.png"
# A phone held upright: the views first, the controls behind the bar.
shot phone 390x844 --scenario feeding_circle --prerun-s 6 --frames 30
echo "screenshots written to $OUT"
