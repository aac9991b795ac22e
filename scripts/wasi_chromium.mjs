// Runs a wasm32-wasip1 command in headless Chromium and prints its stdout and stderr, for
// scripts/bench_wasm.sh --chromium: node scripts/wasi_chromium.mjs <tests/browser/package.json>
// <file.wasm> [args...]. A minimal WASI preview1 shim (args, no environment, stdout/stderr,
// clocks from performance.now, random, proc_exit); every other call answers ENOSYS.
import { readFile } from "node:fs/promises";
import { createRequire } from "node:module";
const [pkg, wasm, ...args] = process.argv.slice(2);
const { chromium } = createRequire(pkg)("playwright-core");
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage();
  const b64 = (await readFile(wasm)).toString("base64");
  const res = await page.evaluate(async ({ b64, argv }) => {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const module = await WebAssembly.compile(bytes);
    let mem, out = "", err = "", code = 0;
    const enc = new TextEncoder(), dec = new TextDecoder();
    const argBytes = argv.map((a) => enc.encode(a + "\0"));
    const dv = () => new DataView(mem.buffer);
    class Exit { constructor(c) { this.code = c; } }
    const impl = {
      args_sizes_get(pc, pb) { dv().setUint32(pc, argBytes.length, true); dv().setUint32(pb, argBytes.reduce((s, a) => s + a.length, 0), true); return 0; },
      args_get(pp, pb) { for (const a of argBytes) { dv().setUint32(pp, pb, true); pp += 4; new Uint8Array(mem.buffer).set(a, pb); pb += a.length; } return 0; },
      environ_sizes_get(pc, pb) { dv().setUint32(pc, 0, true); dv().setUint32(pb, 0, true); return 0; },
      environ_get() { return 0; },
      clock_time_get(id, _prec, p) {
        const ns = id === 0 ? BigInt(Date.now()) * 1000000n : BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e6));
        dv().setBigUint64(p, ns, true); return 0;
      },
      clock_res_get(_id, p) { dv().setBigUint64(p, 1000n, true); return 0; },
      random_get(p, n) { crypto.getRandomValues(new Uint8Array(mem.buffer, p, n)); return 0; },
      fd_write(fd, iovs, n, pw) {
        let total = 0, s = "";
        for (let i = 0; i < n; i++) {
          const ptr = dv().getUint32(iovs + 8 * i, true), len = dv().getUint32(iovs + 8 * i + 4, true);
          s += dec.decode(new Uint8Array(mem.buffer, ptr, len)); total += len;
        }
        if (fd === 1) out += s; else if (fd === 2) err += s; else return 8;
        dv().setUint32(pw, total, true); return 0;
      },
      fd_prestat_get() { return 8; },
      proc_exit(c) { throw new Exit(c); },
      sched_yield() { return 0; },
    };
    const wasi = {};
    for (const imp of WebAssembly.Module.imports(module)) {
      if (imp.module === "wasi_snapshot_preview1") wasi[imp.name] = impl[imp.name] ?? (() => 52);
    }
    const inst = await WebAssembly.instantiate(module, { wasi_snapshot_preview1: wasi });
    mem = inst.exports.memory;
    try { inst.exports._start(); } catch (e) { if (e instanceof Exit) code = e.code; else { err += String(e); code = 1; } }
    return { out, err, code };
  }, { b64, argv: [wasm, ...args] });
  process.stdout.write(res.out);
  process.stderr.write(res.err);
  process.exitCode = res.code;
} finally {
  await browser.close();
}
