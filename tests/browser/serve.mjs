// What the browser scripts share: web/dist served on a free local port and headless Chromium
// (Debian's, WebGL2 by SwiftShader) with a throwaway profile.
import { chromium } from "playwright-core";
import { spawn } from "node:child_process";
import { mkdtempSync } from "node:fs";
import { createServer } from "node:net";
import { tmpdir } from "node:os";
import path from "node:path";

export function freePort() {
  return new Promise((resolve, reject) => {
    const srv = createServer();
    srv.listen(0, "127.0.0.1", () => {
      const { port } = srv.address();
      srv.close(() => resolve(port));
    });
    srv.on("error", reject);
  });
}

export async function waitForServer(url, ms) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    try {
      const r = await fetch(url);
      if (r.ok) return;
    } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`server at ${url} did not start`);
}

/// `dist` over HTTP on a free port: `{ url, server }` (kill the server when done).
export async function serve(dist) {
  const port = await freePort();
  const server = spawn("python3", ["-m", "http.server", String(port), "--bind", "127.0.0.1", "--directory", dist],
    { stdio: "ignore" });
  const url = `http://127.0.0.1:${port}/`;
  try {
    await waitForServer(url, 10000);
  } catch (e) {
    server.kill();
    throw e;
  }
  return { url, server };
}

/// Headless Chromium at `viewport`, with a fresh profile named after `name`.
export function launch(name, viewport, extraArgs = []) {
  return chromium.launchPersistentContext(mkdtempSync(path.join(tmpdir(), `${name}-`)), {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    viewport,
    args: ["--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", ...extraArgs],
  });
}

/// The page's frame intervals (ms, requestAnimationFrame) over `ms`, sorted.
export function frameIntervals(page, ms) {
  return page.evaluate((ms) => new Promise((done) => {
    const t = [];
    const tick = (now) => {
      t.push(now);
      if (now - t[0] < ms) requestAnimationFrame(tick);
      else done(t.slice(1).map((v, i) => v - t[i]).sort((a, b) => a - b));
    };
    requestAnimationFrame(tick);
  }), ms);
}

/// The `p` quantile of sorted values (NaN for none).
export const pct = (v, p) => v.length ? v[Math.min(v.length - 1, Math.round((v.length - 1) * p))] : NaN;
