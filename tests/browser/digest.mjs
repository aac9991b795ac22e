// The determinism digest computed in headless Chromium by the web build (web/dist): every
// preset run to its end by the page's wasm (WebHandle.preset_digest), one line a preset, as
// the native `preset_digest` example prints them. scripts/check_determinism.sh compares the two.
// Usage: node digest.mjs DIST_DIR > browser.txt ; progress and errors on stderr.
import { existsSync } from "node:fs";
import path from "node:path";

import { launch, serve } from "./serve.mjs";

const dist = path.resolve(process.argv[2] || "web/dist");

async function main() {
  if (!existsSync(path.join(dist, "index.html"))) throw new Error(`no ${dist}/index.html: run web/build.sh`);
  const { url, server } = await serve(dist);
  let context;
  try {
    context = await launch("brazo-digest", { width: 800, height: 600 });
    const page = context.pages()[0] || await context.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(url);
    await page.waitForFunction(() => window.brazo_handle !== undefined && window.brazo_first_frame_ms !== undefined,
      null, { timeout: 120000 });
    // Each preset runs inside one evaluate: the app's own frames wait meanwhile.
    const count = await page.evaluate(() => window.brazo_handle.preset_count());
    if (!(count > 0)) throw new Error(`the page reports ${count} presets`);
    const started = Date.now();
    for (let i = 0; i < count; i++) {
      const t = Date.now();
      const line = await page.evaluate((i) => window.brazo_handle.preset_digest(i), i);
      if (typeof line !== "string") throw new Error(`preset ${i}: no line (${line})`);
      process.stdout.write(line + "\n");
      process.stderr.write(`${line.split(" ", 1)[0]}: ${((Date.now() - t) / 1000).toFixed(2)} s\n`);
    }
    process.stderr.write(`${count} presets in ${((Date.now() - started) / 1000).toFixed(1)} s in Chromium\n`);
    if (errors.length > 0) throw new Error(`page errors: ${errors.join("; ")}`);
  } finally {
    if (context) await context.close();
    server.kill();
  }
}

main().catch((e) => {
  console.error(`digest.mjs: ${e.stack || e}`);
  process.exit(1);
});
