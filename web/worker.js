// A Web Worker of Brazo's page: its own instance of the app's wasm, running the tasks the
// page's thread hands it (the region-of-attraction map's starts), so that the page only draws.
// A message: { job, task, kind, scenario (TOML), args (Float64Array) }; the answer:
// { job, task, cells (Float64Array) } or { job, task, error }.
import init, { brazo_worker_task } from "./brazo_app.js";

const ready = init();

self.onmessage = async (e) => {
  const { job, task, kind, scenario, args } = e.data;
  try {
    await ready;
    const cells = brazo_worker_task(kind, scenario, args);
    self.postMessage({ job, task, cells }, [cells.buffer]);
  } catch (err) {
    self.postMessage({ job, task, error: String(err && err.message ? err.message : err) });
  }
};
