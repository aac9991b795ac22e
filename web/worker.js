// A Web Worker of Brazo's page: its own instance of the app's wasm, running the tasks the
// page's thread hands it (the region-of-attraction map's starts, a scan's runs), so that the page only draws.
// A message: { job, task, kind, scenario (TOML), args (Float64Array) }; the answer:
// { job, task, numbers (Float64Array), text } or { job, task, error }.
import init, { brazo_worker_task } from "./brazo_app.js";

const ready = init();

self.onmessage = async (e) => {
  const { job, task, kind, scenario, args } = e.data;
  try {
    await ready;
    const out = brazo_worker_task(kind, scenario, args);
    self.postMessage({ job, task, numbers: out.numbers, text: out.text }, [out.numbers.buffer]);
  } catch (err) {
    self.postMessage({ job, task, error: String(err && err.message ? err.message : err) });
  }
};
