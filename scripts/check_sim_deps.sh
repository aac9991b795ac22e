#!/usr/bin/env bash
# The simulation crate must stay headless: fail if brazo-sim depends on a rendering, windowing
# or web crate.
set -euo pipefail
cd "$(dirname "$0")/.."
bad=$(cargo tree -p brazo-sim -e normal --prefix none | grep -E '^(wgpu|egui|eframe|winit|web-sys|wasm-bindgen|naga|js-sys)[ -]' | sort -u || true)
if [ -n "$bad" ]; then
  echo "brazo-sim depends on rendering/UI crates:"; echo "$bad"; exit 1
fi
echo "brazo-sim has no rendering/UI dependency"
