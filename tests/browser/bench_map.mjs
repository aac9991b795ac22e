// The map bench's browser half (scripts/bench_map.sh): the web app's region-of-attraction map
// of its default preset, exact, GRID points per axis, HORIZON s a start, computed in Web
// Workers; prints one JSON line: the seconds from opening the map to its last cell, the engine,
// and the page's frame intervals (ms), p50 and p95: idle (the map closed), while the map
// computes, and with the finished map drawn (the window's own cost, nothing computing).
import path from "node:path";
import { frameIntervals as framesOf, launch, pct, serve } from "./serve.mjs";

const [dist, gridArg, horizonArg] = process.argv.slice(2);
const grid = Number(gridArg || 65);
const horizon = Number(horizonArg || 5);
const level = Math.round(Math.log2(grid - 1));
if (!dist || (1 << level) + 1 !== grid) {
  console.error("usage: node bench_map.mjs DIST [GRID = 2^k + 1] [HORIZON_S]");
  process.exit(2);
}


async function main() {
  const { url, server } = await serve(path.resolve(dist));
  const context = await launch("brazo-bench-map", { width: 1280, height: 800 });
  try {
    const page = context.pages()[0] || await context.newPage();
    await page.goto(url);
    await page.waitForFunction(() => window.brazo_first_frame_ms !== undefined, null, { timeout: 120000 });
    const frameIntervals = (ms) => framesOf(page, ms);
    await page.evaluate(([l, h]) => window.brazo_handle.set_roa_settings(l, h, true), [level, horizon]);
    // The page idle first (the map closed), then while the map computes.
    const idle = await frameIntervals(8000);
    const t0 = Date.now();
    await page.evaluate(() => window.brazo_handle.set_roa_open(true));
    const during = frameIntervals(8000);
    let progress = 0;
    while (progress < 1 && Date.now() - t0 < 900000) {
      await page.waitForTimeout(100);
      progress = await page.evaluate(() => window.brazo_handle.roa_progress());
    }
    const seconds = (Date.now() - t0) / 1000;
    const busy = await during;
    const engine = await page.evaluate(() => window.brazo_handle.roa_engine());
    // The window open on the finished map: what drawing it costs, without computing.
    const drawn = await frameIntervals(8000);
    // The same map on the scalar engine in the workers (the same cells).
    await page.evaluate(() => window.brazo_handle.set_roa_workers_batch(false));
    const t1 = Date.now();
    progress = 1;
    while (progress >= 1 && Date.now() - t1 < 20000) {
      await page.waitForTimeout(50);
      progress = await page.evaluate(() => window.brazo_handle.roa_progress());
    }
    while (progress < 1 && Date.now() - t1 < 900000) {
      await page.waitForTimeout(100);
      progress = await page.evaluate(() => window.brazo_handle.roa_progress());
    }
    const scalarSeconds = (Date.now() - t1) / 1000;
    const scalarEngine = await page.evaluate(() => window.brazo_handle.roa_engine());
    console.log(JSON.stringify({
      seconds, progress, engine, scalar_seconds: scalarSeconds, scalar_engine: scalarEngine,
      idle_p50: pct(idle, 0.5), idle_p95: pct(idle, 0.95), idle_frames: idle.length,
      busy_p50: pct(busy, 0.5), busy_p95: pct(busy, 0.95), busy_frames: busy.length,
      drawn_p50: pct(drawn, 0.5), drawn_p95: pct(drawn, 0.95), drawn_frames: drawn.length,
    }));
  } finally {
    await context.close();
    server.kill();
  }
}

main().catch((e) => { console.error(e); process.exit(1); });
