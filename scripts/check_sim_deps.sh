#!/usr/bin/env bash
# The simulation crate must stay headless: fail if brazo-sim depends on a rendering, windowing
# or web crate. Fails too when `cargo tree` itself fails (an unreadable graph proves nothing).
set -euo pipefail
cd "$(dirname "$0")/.."
forbidden='^(wgpu|egui|eframe|winit|web-sys|wasm-bindgen|naga|js-sys)[ -]'
for target in "" wasm32-unknown-unknown; do
  if ! tree=$(cargo tree -p brazo-sim -e normal --prefix none ${target:+--target "$target"}); then
    echo "check_sim_deps: cargo tree -p brazo-sim ${target:+--target $target} failed" >&2
    exit 1
  fi
  crates=$(printf '%s\n' "$tree" | grep -c . || true)
  if [ "$crates" -lt 2 ]; then
    echo "check_sim_deps: cargo tree listed $crates crates for brazo-sim: not a dependency graph" >&2
    exit 1
  fi
  bad=$(printf '%s\n' "$tree" | grep -E "$forbidden" | sort -u || true)
  if [ -n "$bad" ]; then
    echo "brazo-sim depends on rendering/UI crates${target:+ on $target}:"
    echo "$bad"
    exit 1
  fi
  echo "brazo-sim (${target:-host}): $crates crates in its graph, none of them a rendering/UI crate"
done
