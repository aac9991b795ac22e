#!/usr/bin/env bash
# Installs everything Brazo's build and tests need on a fresh Debian machine (idempotent):
# Mesa software GPU drivers (offscreen wgpu tests), Xvfb (native window test), Chromium +
# playwright-core (browser and determinism checks), the wasm32 target (the web build) and
# wasm-bindgen-cli 0.2.130. (scripts/bench_wasm.sh adds wasm32-wasip1 itself.)
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
for pkg in mesa-vulkan-drivers libvulkan1 libgl1-mesa-dri libegl1 libxkbcommon-x11-0 xvfb xauth chromium imagemagick; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: apt-get install ${need_apt[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi

if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen 0.2.130" ]; then
  # Without --locked: a locked dependency of the CLI is missing from the registry index.
  cargo install wasm-bindgen-cli --version 0.2.130
fi

if [ -f tests/browser/package.json ] && [ ! -d tests/browser/node_modules/playwright-core ]; then
  (cd tests/browser && npm install --no-audit --no-fund --silent)
fi
echo "setup: done"
