#!/usr/bin/env bash
# Brazo's rigid-body algorithms (brazo-rbd: RNEA, CRBA, ABA) per call on the bundled UR5 and
# Panda (fingers locked: 7 joints) beside Pinocchio's C++ on the same files and states, in the
# same run, and the seed-000 arm's general (tree) path beside its closed form. Not part of CI.
# Then a closed loop: `brazo run assets/bench/panda_pd_gravity_100k_steps.toml` (PD + gravity
# on the 7-joint Panda, RK4, 100,000 steps; the whole process, parse to print) beside a
# Pinocchio RK4 loop of the same law, gains and start (g and ABA a stage), steps/s each and
# the final q1 of both.
#
# Needs network once: Pinocchio from PyPI (`pip install pin`, its headers and libraries) and
# apt's Eigen, into target/bench-pinocchio/. Usage: bash scripts/bench_dynamics.sh [CALLS]
set -euo pipefail
cd "$(dirname "$0")/.."
calls="${1:-200000}"
work=target/bench-pinocchio
mkdir -p "$work"
if [ ! -x "$work/venv/bin/python" ]; then
  python3 -m venv "$work/venv"
  "$work/venv/bin/pip" install -q pin
fi
if [ ! -d /usr/include/eigen3 ]; then
  apt-get install -y -qq libeigen3-dev liburdfdom-headers-dev >/dev/null
fi
P=$(ls -d "$work"/venv/lib/python3*/site-packages/cmeel.prefix)
if [ ! -x "$work/bench_dynamics" ] || [ scripts/bench/bench_dynamics.cpp -nt "$work/bench_dynamics" ]; then
  echo "building Pinocchio's side (about 2 min on one core)…" >&2
  # No -march=native: with it Eigen's alignment differs from the prebuilt library's.
  g++ -O3 -DNDEBUG -std=c++17 -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DBOOST_FUSION_INVOKE_FUNCTION_OBJECT_MAX_ARITY=12 \
    -DPINOCCHIO_WITH_URDFDOM -I"$P/include" -I/usr/include/eigen3 scripts/bench/bench_dynamics.cpp \
    -L"$P/lib" -lpinocchio_default -lpinocchio_parsers -Wl,-rpath,"$(cd "$P/lib" && pwd)" \
    -o "$work/bench_dynamics"
fi
cargo build -q --release -p brazo-sim --example bench_dynamics
cargo build -q --release -p brazo-cli
out="$work/results.txt"
: > "$out"
# Interleaved, twice each: the machine's load moves both sides alike.
for round in 1 2; do
  "$work/bench_dynamics" ur5 assets/robots/ur5.urdf "$calls" | sed 's/^/pinocchio /' >> "$out"
  "$work/bench_dynamics" panda assets/robots/panda.urdf "$calls" panda_finger_joint1 panda_finger_joint2 \
    | sed 's/^/pinocchio /' >> "$out"
  target/release/examples/bench_dynamics --calls "$calls" | sed 's/^/brazo /' >> "$out"
  t0=$(date +%s.%N)
  target/release/brazo run assets/bench/panda_pd_gravity_100k_steps.toml \
    --csv "$work/panda_loop.csv" --every 100000 >/dev/null
  t1=$(date +%s.%N)
  q1=$(tail -1 "$work/panda_loop.csv" | cut -d, -f2)
  awk -v a="$t0" -v b="$t1" -v q="$q1" 'BEGIN { printf "brazo panda rk4_pd_gravity_step %.1f %s\n", (b - a) * 1e9 / 100000, q }' >> "$out"
done
python3 - "$out" <<'PY'
import sys, collections
best = collections.defaultdict(lambda: float("inf"))
sums = {}
for line in open(sys.argv[1]):
    who, arm, algo, ns, s = line.split()
    best[(who, arm, algo)] = min(best[(who, arm, algo)], float(ns))
    sums[(who, arm, algo)] = float(s)
print(f"{'arm':8} {'algorithm':22} {'Brazo ns':>10} {'Pinocchio ns':>13} {'ratio':>7}  same values")
for arm in ["ur5", "panda"]:
    for algo in ["rnea", "crba", "aba", "coriolis"]:
        b, p = best[("brazo", arm, algo)], best[("pinocchio", arm, algo)]
        sb, sp = sums[("brazo", arm, algo)], sums[("pinocchio", arm, algo)]
        same = abs(sb - sp) <= 1e-9 * max(1.0, abs(sp))
        print(f"{arm:8} {algo:22} {b:10.1f} {p:13.1f} {b / p:6.2f}x  {'yes' if same else f'NO ({sb} vs {sp})'}")
b, p = best[("brazo", "panda", "rk4_pd_gravity_step")], best[("pinocchio", "panda", "rk4_pd_gravity_step")]
qb, qp = sums[("brazo", "panda", "rk4_pd_gravity_step")], sums[("pinocchio", "panda", "rk4_pd_gravity_step")]
print(f"{'panda':8} {'RK4 PD+g step':22} {b:10.1f} {p:13.1f} {b / p:6.2f}x  "
      f"{1e9 / b / 1e3:.0f}k against {1e9 / p / 1e3:.0f}k steps/s; final q1 {qb:.12f} / {qp:.12f}")
c, t = best[("brazo", "planar2", "closed_form_m_c_g")], best[("brazo", "planar2", "tree_m_c_g")]
print(f"{'planar2':8} {'M, C, g: tree':22} {t:10.1f} {'':>13} {t / c:6.1f}x the closed form ({c:.1f} ns)")
PY
