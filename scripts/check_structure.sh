#!/usr/bin/env bash
# Structure check (issue #28): the longest files and functions of crates/*/src and the import
# cycles between each crate's top-level modules; fails on a function over 120 lines, a file over
# 900 lines (inline #[cfg(test)] modules aside) or a cycle, unless it is a known debt listed in
# scripts/structure_debts.txt that has not grown. A listed debt that is paid (gone or smaller)
# fails too, so the list only shrinks.
#
#   bash scripts/check_structure.sh [ROOT]                 check (ROOT: a checkout, default this repo)
#   bash scripts/check_structure.sh --write-debts [ROOT]   rewrite ROOT/scripts/structure_debts.txt
#                                                          from the current state (maintainers)
#
# No cargo: scripts/check_structure.py reads the sources (Python 3.8+, standard library only);
# its docstring describes the parsing and the ratchet in full.
set -euo pipefail
exec python3 "$(dirname "$0")/check_structure.py" "$@"
