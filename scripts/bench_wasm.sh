#!/usr/bin/env bash
# The simulation natively against the web build: builds brazo-sim's `steps_per_law` example
# natively (release) and for wasm32-wasip1 with the web build's profile (`wasm-release`: "z"
# for everything but the per-package overrides of Cargo.toml; the target features of
# web/build.sh's WEB_RUSTFLAGS) — there as the `brazo-web-bench` crate (crates/web-bench), so
# that it is linked as the web app is: brazo-sim at 3 inside a crate at "z" — runs both (the wasm under Node's WASI) and prints, per law,
# native steps/s, wasm steps/s and their ratio. Each measurement is repeated (native and wasm
# alternating) and the best kept, against noise from other work on the machine. The final
# `q[0]` bits of every run must agree across builds (the same work was done).
#
#   bash scripts/bench_wasm.sh [--all] [--chromium] [--hand] [--reps R] [--steps N]
#   bash scripts/bench_wasm.sh --lanes [PRESET]
#
# --lanes instead measures the batch engine's lanes: brazo-sim's `batch_lanes` example natively
# (AVX-512 / AVX2 against its baseline copy) and as the web build builds it for wasm32-wasip1
# under Node (simd128 against its plain-f64 copy), each copy against its baseline in the same
# run, the outcomes of both copies equal bit for bit.
#
# --hand also runs the steps bench's hand-written loop (the example's --hand) in every build:
# rows hand/<law>, the part of the gap that is the wasm engine's own (V8's code for the same
# scalar loop), not Brazo's structure.
# --chromium also runs every wasm build in headless Chromium (a newer V8 than Node 20's; a
# minimal WASI shim, scripts/wasi_chromium.mjs; needs /usr/bin/chromium and playwright-core in
# tests/browser/node_modules, as for the browser tests).
# --all also builds and measures the variants: "z" everywhere (the web profile without its
# overrides) and the overrides, each with and without simd128. --steps N runs N steps for
# every law (default: the example's per-law counts, ~0.5–1 s natively). Needs Node >= 20.
# Outputs are kept in <target dir>/bench_wasm/.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/machine.sh
source scripts/machine.sh

reps=3
steps=()
lanes=0
lanes_args=()
all=0
chromium=0
hand=0
while [ $# -gt 0 ]; do
  case "$1" in
    --all) all=1 ;;
    --lanes) lanes=1 ;;
    [a-z]*) lanes_args+=("$1") ;;
    --chromium) chromium=1 ;;
    --hand) hand=1 ;;
    --reps) reps="$2"; shift ;;
    --steps) steps=(--steps "$2"); shift ;;
    *) echo "bench_wasm: unknown argument $1 (use --all, --chromium, --hand, --reps R, --steps N)" >&2; exit 2 ;;
  esac
  shift
done

if ! rustup target list --installed | grep -qx wasm32-wasip1; then
  rustup target add wasm32-wasip1
fi
if ! command -v node >/dev/null; then
  echo "bench_wasm: node (>= 20, for node:wasi) is missing" >&2
  exit 1
fi
if [ "$chromium" = 1 ] && [ ! -d tests/browser/node_modules/playwright-core ]; then
  echo "bench_wasm: --chromium needs playwright-core: (cd tests/browser && npm install)" >&2
  exit 1
fi

# The web build's target features, as web/build.sh sets them (one line `WEB_RUSTFLAGS="..."`).
web_line=$(grep -m1 '^WEB_RUSTFLAGS=' web/build.sh || true)
WEB_RUSTFLAGS=""
if [ -n "$web_line" ]; then eval "$web_line"; fi
simd="-C target-feature=+simd128"

target_dir="${CARGO_TARGET_DIR:-target}"
out="$target_dir/bench_wasm"
mkdir -p "$out"

if [ "$lanes" = 1 ]; then
  cargo build --quiet --release -p brazo-sim --example batch_lanes
  RUSTFLAGS="$WEB_RUSTFLAGS" cargo build --quiet --profile wasm-release -p brazo-web-bench \
    --bin batch_lanes_web --target wasm32-wasip1
  echo "== native"
  "$target_dir/release/examples/batch_lanes" "${lanes_args[@]}" --reps "$reps"
  echo "== wasm (web build's profile, Node $(node --version))"
  node --no-warnings --input-type=module -e '
import { readFile } from "node:fs/promises";
import { WASI } from "node:wasi";
const [wasm, ...args] = process.argv.slice(1);
const wasi = new WASI({ version: "preview1", args: [wasm, ...args], env: {}, preopens: {}, returnOnExit: true });
const module = await WebAssembly.compile(await readFile(wasm));
process.exitCode = wasi.start(await WebAssembly.instantiate(module, wasi.getImportObject()));
' "$target_dir/wasm32-wasip1/wasm-release/batch_lanes_web.wasm" "${lanes_args[@]}" --reps "$reps"
  exit 0
fi

# Variants: name|cargo profile|RUSTFLAGS|extra --config. Profiles other than wasm-release are
# defined here (inheriting it), so every variant keeps its own build directory.
z_cfg=()
for p in brazo-sim nalgebra libm; do z_cfg+=("profile.PROFILE.package.$p.opt-level=\"z\""); done
variants=("web|wasm-release|$WEB_RUSTFLAGS|")
if [ "$all" = 1 ]; then
  variants+=("z|bench-wasm-z||z" "z+simd128|bench-wasm-z-simd|$simd|z")
  if [ -n "$WEB_RUSTFLAGS" ]; then
    variants+=("overrides-nosimd|bench-wasm-ovr||")
  else
    variants+=("overrides+simd128|bench-wasm-ovr-simd|$simd|")
  fi
fi

start=$SECONDS
echo "bench_wasm: building native (release)"
cargo build --quiet --release -p brazo-sim --example steps_per_law
cp "$target_dir/release/examples/steps_per_law" "$out/native"
names=()
for v in "${variants[@]}"; do
  IFS='|' read -r name profile flags zflag <<<"$v"
  args=(--profile "$profile")
  if [ "$profile" != wasm-release ]; then
    args+=(--config "profile.$profile.inherits=\"wasm-release\"")
  fi
  if [ "$zflag" = z ]; then
    for c in "${z_cfg[@]}"; do args+=(--config "${c/PROFILE/$profile}"); done
  fi
  echo "bench_wasm: building wasm32-wasip1 '$name' (profile $profile, RUSTFLAGS='$flags'${zflag:+, opt-level z for every package})"
  # The example as crates/web-bench builds it: like the web app, a crate at the profile's
  # opt-level links brazo-sim (with LTO, the last pass would run at the linking crate's level).
  RUSTFLAGS="$flags" cargo build --quiet "${args[@]}" -p brazo-web-bench --bin steps_per_law_web --target wasm32-wasip1
  cp "$target_dir/wasm32-wasip1/$profile/steps_per_law_web.wasm" "$out/$name.wasm"
  names+=("$name")
done
built=$((SECONDS - start))

wasi_run='
import { readFile } from "node:fs/promises";
import { WASI } from "node:wasi";
const [wasm, ...args] = process.argv.slice(1);
const wasi = new WASI({ version: "preview1", args: [wasm, ...args], env: {}, preopens: {}, returnOnExit: true });
const module = await WebAssembly.compile(await readFile(wasm));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
process.exitCode = wasi.start(instance);
'
rm -f "$out"/*.rep*.txt
loops=("|")
if [ "$hand" = 1 ]; then loops+=("--hand|.hand"); fi
for r in $(seq 1 "$reps"); do
  echo "bench_wasm: rep $r/$reps"
  for l in "${loops[@]}"; do
    IFS='|' read -r flag suffix <<<"$l"
    extra=("${steps[@]}")
    if [ -n "$flag" ]; then extra+=("$flag"); fi
    "$out/native" "${extra[@]}" >"$out/native$suffix.rep$r.txt"
    for name in "${names[@]}"; do
      node --no-warnings --input-type=module -e "$wasi_run" "$out/$name.wasm" "${extra[@]}" >"$out/$name$suffix.rep$r.txt"
      if [ "$chromium" = 1 ]; then
        node scripts/wasi_chromium.mjs "$PWD/tests/browser/package.json" "$out/$name.wasm" "${extra[@]}" >"$out/$name@chromium$suffix.rep$r.txt"
      fi
    done
  done
done
results=()
for name in "${names[@]}"; do
  results+=("$name")
  if [ "$chromium" = 1 ]; then results+=("$name@chromium"); fi
done

# Table: best steps/s of the reps per law and build; ratio to native. Lines: law steps_per_s steps bits.
node -e '
const fs = require("node:fs");
const [out, reps, ...names] = process.argv.slice(1);
const builds = ["native", ...names];
const best = {}, bits = {}, laws = [];
let bad = 0;
for (const b of builds) {
  best[b] = {};
  for (let r = 1; r <= Number(reps); r++) {
    const files = [[`${out}/${b}.rep${r}.txt`, ""], [`${out}/${b}.hand.rep${r}.txt`, "hand/"]]
      .filter(([f]) => fs.existsSync(f));
    for (const [file, prefix] of files) for (const line of fs.readFileSync(file, "utf8").trim().split("\n")) {
      const [key0, sps, n, q] = line.split(" ");
      const law = prefix + key0;
      if (!laws.includes(law)) laws.push(law);
      best[b][law] = Math.max(best[b][law] ?? 0, Number(sps));
      const key = `${law} ${n}`;
      if (bits[key] === undefined) bits[key] = q;
      else if (bits[key] !== q) { bad++; console.error(`bench_wasm: ${b} ${law}: final q bits ${q} != ${bits[key]}`); }
    }
  }
}
const pad = (s, w) => String(s).padStart(w);
let head = "law".padEnd(24) + pad("native M/s", 12);
for (const b of names) head += pad(`${b} M/s`, Math.max(12, b.length + 5)) + pad("ratio", 7);
console.log(head);
for (const law of laws) {
  let row = law.padEnd(24) + pad((best.native[law] / 1e6).toFixed(3), 12);
  for (const b of names) {
    row += pad((best[b][law] / 1e6).toFixed(3), Math.max(12, b.length + 5));
    row += pad((best[b][law] / best.native[law]).toFixed(2), 7);
  }
  console.log(row);
}
if (bad) process.exit(1);
 ' "$out" "$reps" "${results[@]}"

echo
echo "build settings: $(rustc --version); node $(node --version) (name@chromium: $( [ "$chromium" = 1 ] && chromium --version 2>/dev/null | head -1 || echo not run))"
machine_line
echo "  native: --release (opt-level 3, thin-local LTO defaults), x86_64"
echo "  web:    --profile wasm-release --target wasm32-wasip1 (opt-level \"z\", no lto, codegen-units 1, panic abort;"
echo "          per-package opt-level 3: $(grep -o 'profile\.wasm-release\.package\.[a-z_-]*' Cargo.toml | sed 's/.*\.//' | paste -sd, -)); RUSTFLAGS='$WEB_RUSTFLAGS'"
[ "$all" = 1 ] && echo "  z: opt-level \"z\" for every package; overrides: as web; +simd128: RUSTFLAGS='$simd'"
echo "  best of $reps runs each, native and wasm alternating; build ${built} s, total $((SECONDS - start)) s"
