#!/usr/bin/env bash
# Bit-for-bit determinism, native against wasm: runs every scenario preset to its end with the
# `preset_digest` example of brazo-sim, built natively and for wasm32-wasip1 (run under Node's
# WASI), and requires the two outputs — the final state's and every metric's f64 bits — to be
# identical. Fails on the first differing preset, saying how many of the N differ and by how
# many ULP the first differing value is off. Needs the wasm32-wasip1 target (scripts/setup.sh)
# and Node >= 20. Outputs are kept in target/determinism/.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! rustup target list --installed | grep -qx wasm32-wasip1; then
  echo "check_determinism: the wasm32-wasip1 target is missing (bash scripts/setup.sh installs it)" >&2
  exit 1
fi
if ! command -v node >/dev/null; then
  echo "check_determinism: node (>= 20, for node:wasi) is missing" >&2
  exit 1
fi

target_dir="${CARGO_TARGET_DIR:-target}"
out="$target_dir/determinism"
mkdir -p "$out"
start=$SECONDS
# The dev profile, where brazo-sim is at opt-level 3 (Cargo.toml). Natively that is the build
# `cargo test --workspace` has just made (the test command runs this check after it: the same
# packages, so the same features and the same artifacts), so only the wasm build costs time:
# about 230 s here, where the two release builds took 645 s of CI. The bits do not depend on
# the opt-level or the profile: Rust never reassociates or contracts floating-point arithmetic.
cargo build --quiet --workspace --example preset_digest
cargo build --quiet -p brazo-sim --example preset_digest --target wasm32-wasip1
built=$SECONDS

"$target_dir/debug/examples/preset_digest" >"$out/native.txt" 2>"$out/native.log" || {
  echo "check_determinism: the native run failed:" >&2
  tail -5 "$out/native.log" >&2
  exit 1
}
native_s=$((SECONDS - built))

# Node's WASI (preview1): the example needs no files, only its environment
# (BRAZO_DIGEST_MAX_STEPS, when set).
wasi_run='
import { readFile } from "node:fs/promises";
import { WASI } from "node:wasi";
const wasm = process.argv[1];
const wasi = new WASI({ version: "preview1", args: [wasm], env: process.env, preopens: {}, returnOnExit: true });
const module = await WebAssembly.compile(await readFile(wasm));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
process.exitCode = wasi.start(instance);
'
wasm_start=$SECONDS
node --no-warnings --input-type=module -e "$wasi_run" \
  "$target_dir/wasm32-wasip1/debug/examples/preset_digest.wasm" >"$out/wasm32-wasip1.txt" 2>"$out/wasm32-wasip1.log" || {
  echo "check_determinism: the wasm32-wasip1 run failed:" >&2
  tail -5 "$out/wasm32-wasip1.log" >&2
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
  console.error(`check_determinism: native ran ${a.length} presets, wasm32-wasip1 ${b.length}`);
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
      first = `${ta[0]}: ${ka}[joint ${j + 1}] native ${xa[j]} (${value(ba)}) vs wasm32-wasip1 ${xb[j]} (${value(bb)}): ${ulp} ULP`;
    } else {
      first = `${ta[0]}: "${ta[t] ?? ""}" native vs "${tb[t] ?? ""}" wasm32-wasip1`;
    }
    break;
  }
}
if (differ > 0) {
  console.error(`check_determinism: ${differ} of ${a.length} presets differ between native and wasm32-wasip1`);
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
console.log(`check_determinism: all ${a.length} presets ran to their end, bit-identical native and wasm32-wasip1`);
'
node -e "$compare" "$out/native.txt" "$out/wasm32-wasip1.txt" || {
  echo "check_determinism: outputs in $out/ (native.txt, wasm32-wasip1.txt)" >&2
  exit 1
}
echo "check_determinism: build $((built - start)) s, native run ${native_s} s, wasm32-wasip1 run ${wasm_s} s"
