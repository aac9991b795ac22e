#!/usr/bin/env bash
# Regenerates the computed blocks of README.md (`brazo tables --findings`) and docs/seeds.md
# (`brazo tables --errata`) between their markers; the CLI test
# `readme_findings_and_errata_match_brazo_tables` fails when they are out of date.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p brazo-cli
BRAZO=${CARGO_TARGET_DIR:-target}/release/brazo
for pair in "README.md --findings" "docs/seeds.md --errata"; do
  set -- $pair
  file=$1 flag=$2
  block=$(mktemp)
  "$BRAZO" tables "$flag" > "$block"
  python3 - "$file" "$flag" "$block" <<'PY'
import sys
path, flag, block = sys.argv[1], sys.argv[2], open(sys.argv[3]).read()
text = open(path).read()
begin = f"<!-- brazo tables {flag}: begin -->\n"
end = f"<!-- brazo tables {flag}: end -->"
i = text.index(begin) + len(begin)
j = text.index(end, i)
open(path, "w").write(text[:i] + block + text[j:])
PY
  rm -f "$block"
  echo "updated $file"
done
