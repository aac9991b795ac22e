#!/usr/bin/env bash
# Sets up a fresh machine and opens Brazo's native app (extra arguments go to brazo-app,
# e.g. --scenario assets/scenarios/seed000_table45_sliding.toml).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec cargo run --release -p brazo-app -- "$@"
