#!/usr/bin/env bash
# Bit-for-bit determinism, native against the browser: runs every scenario preset to its end
# natively (the `preset_digest` example of brazo-sim) and in headless Chromium by the web build
# (web/dist's wasm, `WebHandle::preset_digest`, tests/browser/digest.mjs), and requires the two
# outputs — the final state's and every metric's f64 bits — to be identical, and the native one
# to equal the committed tests/golden/preset_digest.txt. Fails on the first differing preset,
# saying how many of the N differ and by how many ULP the first differing value is off. Builds
# web/dist when it is missing (web/build.sh; the test command builds it first). Needs Chromium
# and playwright-core (scripts/setup.sh). Outputs are kept in target/determinism/.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ -n "${BRAZO_DIGEST_MAX_STEPS:-}" ]; then
  echo "check_determinism: runs every preset to its end; unset BRAZO_DIGEST_MAX_STEPS (the example alone takes it)" >&2
  exit 1
fi
if ! command -v node >/dev/null; then
  echo "check_determinism: node (>= 20) is missing" >&2
  exit 1
fi
if [ ! -d tests/browser/node_modules/playwright-core ]; then
  echo "check_determinism: playwright-core is missing (bash scripts/setup.sh installs it)" >&2
  exit 1
fi

target_dir="${CARGO_TARGET_DIR:-target}"
out="$target_dir/determinism"
mkdir -p "$out"
start=$SECONDS
# The dev profile, where brazo-sim is at opt-level 3 (Cargo.toml): the build `cargo test
# --workspace` has just made (the same packages, so the same features and artifacts). The
# browser's side is the web build itself (wasm-release), what users run: no wasm build of its
# own. The bits do not depend on the opt-level or the profile: Rust never reassociates or
# contracts floating-point arithmetic.
cargo build --quiet --workspace --example preset_digest
if [ ! -f web/dist/index.html ] || [ ! -f web/dist/brazo_app_bg.wasm ]; then
  web/build.sh
fi
built=$SECONDS

"$target_dir/debug/examples/preset_digest" >"$out/native.txt" 2>"$out/native.log" || {
  echo "check_determinism: the native run failed:" >&2
  tail -5 "$out/native.log" >&2
  exit 1
}
native_s=$((SECONDS - built))

wasm_start=$SECONDS
node tests/browser/digest.mjs web/dist >"$out/browser.txt" 2>"$out/browser.log" || {
  echo "check_determinism: the browser run failed:" >&2
  tail -5 "$out/browser.log" >&2
  exit 1
}
wasm_s=$((SECONDS - wasm_start))

# The native bits against the committed ones (tests/golden/preset_digest.txt): a refactor
# must leave every preset's final state and metrics as they were, bit for bit. A deliberate
# change (a new preset, a corrected formula) is re-blessed with BLESS=1 and shows in the diff.
golden=tests/golden/preset_digest.txt
grep -v '^digest ' "$out/native.txt" >"$out/native.lines"
if [ "${BLESS:-0}" = 1 ]; then
  mkdir -p "$(dirname "$golden")"
  cp "$out/native.lines" "$golden"
  echo "check_determinism: blessed $golden ($(wc -l <"$golden") presets)"
elif [ ! -f "$golden" ]; then
  echo "check_determinism: $golden is missing (BLESS=1 writes it)" >&2
  exit 1
elif ! cmp -s "$golden" "$out/native.lines"; then
  python3 - "$golden" "$out/native.lines" >&2 <<'PY'
import sys
read = lambda f: {l.split(" ", 1)[0]: l for l in open(f).read().splitlines()}
want, got = read(sys.argv[1]), read(sys.argv[2])
print(f"check_determinism: the native bits differ from {sys.argv[1]}:")
for name in sorted(set(want) | set(got)):
    if name not in got:
        print(f"  {name}: no longer run")
    elif name not in want:
        print(f"  {name}: new, not in the golden file")
    elif want[name] != got[name]:
        a, b = want[name].split(" "), got[name].split(" ")
        first = next((x for x, y in zip(a, b) if x != y), "length")
        print(f"  {name}: differs, first at {first.split('=')[0]}")
print("(a deliberate change: BLESS=1 bash scripts/check_determinism.sh, and say why in the commit)")
PY
  exit 1
else
  echo "check_determinism: all $(wc -l <"$golden") presets bit-identical to $golden"
fi

# Compare line by line: `<preset> key=hex,hex,... ...`, last line `digest ...`.
compare='
const fs = require("node:fs");
const [nativeFile, wasmFile] = process.argv.slice(1);
const read = (f) => fs.readFileSync(f, "utf8").trimEnd().split("\n").filter((l) => !l.startsWith("digest "));
const a = read(nativeFile), b = read(wasmFile);
if (a.length !== b.length) {
  console.error(`check_determinism: native ran ${a.length} presets, browser ${b.length}`);
  process.exit(1);
}
const key = (bits) => (bits >> 63n ? -(bits & ((1n << 63n) - 1n)) : bits);
const value = (bits) => new DataView(new BigUint64Array([bits]).buffer).getFloat64(0, true);
let differ = 0, first = null;
for (let i = 0; i < a.length; i++) {
  if (a[i] === b[i]) continue;
  differ++;
  if (first) continue;
  const ta = a[i].split(" "), tb = b[i].split(" ");
  first = `${ta[0]}: the lines differ`;
  for (let t = 1; t < Math.max(ta.length, tb.length); t++) {
    if (ta[t] === tb[t]) continue;
    const [ka, va = ""] = (ta[t] ?? "").split("="), [, vb = ""] = (tb[t] ?? "").split("=");
    const xa = va.split(","), xb = vb.split(",");
    const j = xa.findIndex((x, n) => x !== xb[n]);
    if (/^[0-9a-f]{16}$/.test(xa[j]) && /^[0-9a-f]{16}$/.test(xb[j] ?? "")) {
      const ba = BigInt("0x" + xa[j]), bb = BigInt("0x" + xb[j]);
      let ulp = key(ba) - key(bb);
      if (ulp < 0n) ulp = -ulp;
      first = `${ta[0]}: ${ka}[joint ${j + 1}] native ${xa[j]} (${value(ba)}) vs browser ${xb[j]} (${value(bb)}): ${ulp} ULP`;
    } else {
      first = `${ta[0]}: "${ta[t] ?? ""}" native vs "${tb[t] ?? ""}" browser`;
    }
    break;
  }
}
if (differ > 0) {
  console.error(`check_determinism: ${differ} of ${a.length} presets differ between native and browser`);
  console.error(`first: ${first}`);
  process.exit(1);
}
// A preset that fails the same way on both targets is not a determinism result: every preset
// must load and run to its end.
const failed = a.filter((l) => / (load-error|sim-error) /.test(l));
if (failed.length > 0) {
  console.error(`check_determinism: ${failed.length} of ${a.length} presets failed (on both targets):`);
  for (const l of failed) console.error(`  ${l}`);
  process.exit(1);
}
console.log(`check_determinism: all ${a.length} presets ran to their end, bit-identical native and browser`);
'
node -e "$compare" "$out/native.txt" "$out/browser.txt" || {
  echo "check_determinism: outputs in $out/ (native.txt, browser.txt)" >&2
  exit 1
}
echo "check_determinism: build $((built - start)) s, native run ${native_s} s, browser run ${wasm_s} s"
