#!/usr/bin/env bash
# Brazo's test command (the README's): sets up a fresh machine, then runs every test —
# the Rust workspace (physics, controllers, CLI, renderer offscreen, egui_kittest), every
# preset bit-identical native and in the browser, the browser end-to-end test in headless Chromium, and the native window smoke test under Xvfb.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/brazo-xdg}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"

cargo test --workspace
# brazo-sim's own unit tests (inside its modules, on private items): its lib has no test
# harness in `cargo test --workspace` (a second opt-level-3 build of the crate each time), so
# they run here, once.
cargo test -p brazo-sim --lib
# The web build, once: the determinism check runs every preset in its wasm, the browser test
# drives the app it holds.
bash web/build.sh
bash scripts/check_determinism.sh
bash scripts/browser_test.sh
bash scripts/native_smoke.sh
echo "all Brazo tests passed"
