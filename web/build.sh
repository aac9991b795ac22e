#!/usr/bin/env bash
# Builds the web app into web/dist (offline: cargo + wasm-bindgen, no trunk, no wasm-opt).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
# Its own target directory (target/web): cargo locks a target directory while it builds, and the
# web build shares nothing with the native one (another target, another profile, host crates
# included), so it can run beside a native build or test (.ci/run runs it beside the lints).
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}/web"
export CARGO_TARGET_DIR="$TARGET_DIR"
DIST="$ROOT/web/dist"
mkdir -p "$TARGET_DIR"
# One web build at a time (web/dist is rewritten): a second waits for the first, then finds
# cargo's work done.
exec 9>"$TARGET_DIR/.web-build.lock"
flock 9
# Target features of the web build; scripts/bench_wasm.sh builds the simulation with the same.
# simd128 as a target feature of the whole build was measured not to speed up the scalar
# simulation under V8 (TOOLCHAIN.md, 2026-12-15): off. The batch engine enables it for its own
# lane loops (brazo_sim::batch, `isa!(simd128)`: 1.55-1.74x its plain-f64 copy in this build,
# the same bits; Cargo.toml's wasm-release profile says why it has no LTO).
WEB_RUSTFLAGS=""
if [ -n "$WEB_RUSTFLAGS" ]; then
  export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="$WEB_RUSTFLAGS"
fi

if ! rustup target list --installed | grep -q '^wasm32-unknown-unknown$'; then
  rustup target add wasm32-unknown-unknown
fi
if ! wasm-bindgen --version 2>/dev/null | grep -q ' 0\.2\.130'; then
  # Not --locked: a locked dependency of the CLI is missing from the index.
  cargo install wasm-bindgen-cli --version 0.2.130
fi

cargo build -p brazo-app --lib --profile wasm-release --target wasm32-unknown-unknown
WASM="$TARGET_DIR/wasm32-unknown-unknown/wasm-release/brazo_app.wasm"
rm -rf "$DIST"
mkdir -p "$DIST"
wasm-bindgen --target web --no-typescript --remove-name-section \
  --out-dir "$DIST" --out-name brazo_app "$WASM"
cp "$ROOT/web/index.html" "$DIST/index.html"
# The Web Workers that compute the map: each imports brazo_app.js and runs its own instance.
cp "$ROOT/web/worker.js" "$DIST/worker.js"

OUT="$DIST/brazo_app_bg.wasm"
RAW=$(stat -c %s "$OUT")
GZ=$(gzip -9 -c "$OUT" | wc -c)
echo "wasm: $RAW bytes raw, $GZ bytes gzipped"
# The first load's budget: 3 MiB until 2026-12-21 (3,022,782 bytes then), raised by a quarter
# MiB when arms read from URDF came to the browser (the URDF reader, the bundled arms' text and
# the one simulation of every tree arm, 1 to 12 joints: +129 kB, 3,152,101 bytes).
# Raised to 3.5 MiB when the map went to Web Workers: each runs the batch engine (the lanes of
# every arm and law, as natively), which the page's thread alone had no use for (+177 kB,
# 3,447,747 bytes; the workers load the same file, from the cache).
# Raised to 3.75 MiB when arms read from URDF came to WebGPU in the browser: every law and the
# tree algorithms traced at 12 joints for the map's kernel (+145 kB, 3,761,276 bytes).
LIMIT=$((15 * 1024 * 1024 / 4))
if [ "$GZ" -gt "$LIMIT" ]; then
  echo "error: gzipped wasm is over 3.75 MiB ($GZ > $LIMIT)" >&2
  exit 1
fi
