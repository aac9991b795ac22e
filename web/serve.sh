#!/usr/bin/env bash
# Serves web/dist on http://127.0.0.1:PORT (default 8080).
set -euo pipefail
PORT="${1:-8080}"
DIST="$(cd "$(dirname "$0")" && pwd)/dist"
if [ ! -f "$DIST/index.html" ]; then
  echo "no $DIST/index.html: run web/build.sh first" >&2
  exit 1
fi
echo "serving $DIST on http://127.0.0.1:$PORT/"
exec python3 -m http.server "$PORT" --bind 127.0.0.1 --directory "$DIST"
