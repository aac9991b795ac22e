#!/usr/bin/env bash
# Browser end-to-end test: builds web/dist if needed, installs playwright-core, runs
# tests/browser/e2e.mjs against /usr/bin/chromium (apt chromium). Screenshots: target/browser/*.png
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
if [ ! -f web/dist/index.html ] || [ ! -f web/dist/brazo_app_bg.wasm ] || [ "${REBUILD:-0}" = 1 ]; then
  web/build.sh
fi
# The CLI gives the links and the reference rows the browser's run must match.
export BRAZO="${BRAZO:-$ROOT/target/debug/brazo}"
if [ ! -x "$BRAZO" ]; then
  cargo build -p brazo-cli
fi
cd tests/browser
if [ ! -d node_modules/playwright-core ]; then
  npm install --no-audit --no-fund
fi
node e2e.mjs "$ROOT/web/dist"
