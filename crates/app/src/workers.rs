//! The browser's worker pool: Web Workers (`web/worker.js`), each with its own instance of
//! this wasm module, that run the tasks of [`crate::jobs`] the page's thread hands them
//! ([`crate::tasks::worker_task`]), so that the page's own thread only draws. No shared memory:
//! a task goes as a message (what it runs, the scenario's TOML, its numbers) and comes back as
//! numbers.
//!
//! One worker per core but the page's (at least one, at most eight), started on first use: with
//! a worker on every core, the page's frames waited behind them (`scripts/bench_map.sh` on 2
//! cores: p95 frame 6.8 s against 0.8 s idle, for 10 % more cells a second). A
//! worker that fails (its script does not load, its wasm panics) breaks the pool: the tasks it
//! held come back as errors and the jobs compute on the page's thread, as without workers.

#[cfg(target_arch = "wasm32")]
pub use pool::{broken, forget, new_job, send, take};

/// A task as a Web Worker receives it: which of [`crate::tasks::worker_task`]'s functions, the
/// scenario in TOML (its files inside) and the task's numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Remote {
    pub kind: &'static str,
    pub scenario: String,
    pub args: Vec<f64>,
}

/// A Web Worker's answer: numbers, and text where a task has something to say (an error's
/// message).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Answer {
    pub numbers: Vec<f64>,
    pub text: String,
}

/// A worker's answer to task `task` of job `job`.
pub struct Reply {
    pub job: u64,
    pub task: usize,
    pub result: Result<Answer, String>,
}

#[cfg(target_arch = "wasm32")]
mod pool {
    use std::cell::RefCell;
    use std::collections::{HashSet, VecDeque};
    use std::rc::Rc;

    use wasm_bindgen::prelude::*;

    use super::{Answer, Remote, Reply};

    struct Pool {
        workers: Vec<web_sys::Worker>,
        /// The job and task each worker holds.
        busy: Vec<Option<(u64, usize)>>,
        /// Why the pool stopped taking tasks.
        broken: Option<String>,
        inbox: VecDeque<Reply>,
        /// Tasks waiting for an idle worker: handed out as workers answer, without waiting
        /// for the page's next frame.
        queue: VecDeque<(u64, usize, Remote)>,
        /// The jobs whose answers are still wanted.
        live: HashSet<u64>,
        next_job: u64,
    }

    type Shared = Rc<RefCell<Pool>>;

    thread_local! {
        /// The pool, once started (`None` inside: it could not be).
        static POOL: RefCell<Option<Option<Shared>>> = const { RefCell::new(None) };
    }

    /// The pool, started on the first call.
    fn pool() -> Option<Shared> {
        POOL.with(|p| {
            p.borrow_mut()
                .get_or_insert_with(|| match start() {
                    Ok(pool) => Some(pool),
                    Err(e) => {
                        log::warn!("no Web Workers: {e}");
                        None
                    }
                })
                .clone()
        })
    }

    fn js_text(e: &JsValue) -> String {
        e.as_string().unwrap_or_else(|| format!("{e:?}"))
    }

    fn start() -> Result<Shared, String> {
        let cores = web_sys::window()
            .map(|w| w.navigator().hardware_concurrency())
            .unwrap_or(1.0) as usize;
        let count = cores.saturating_sub(1).clamp(1, 8);
        let shared: Shared = Rc::new(RefCell::new(Pool {
            workers: Vec::new(),
            busy: Vec::new(),
            broken: None,
            inbox: VecDeque::new(),
            queue: VecDeque::new(),
            live: HashSet::new(),
            next_job: 1,
        }));
        for w in 0..count {
            let options = web_sys::WorkerOptions::new();
            options.set_type(web_sys::WorkerType::Module);
            let worker = web_sys::Worker::new_with_options("./worker.js", &options)
                .map_err(|e| js_text(&e))?;
            let on_message = {
                let shared = shared.clone();
                Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
                    answered(&shared, w, &e.data());
                })
            };
            worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
            on_message.forget();
            let on_error = {
                let shared = shared.clone();
                Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |e: web_sys::ErrorEvent| {
                    failed(&shared, w, e.message());
                })
            };
            worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
            on_error.forget();
            let mut p = shared.borrow_mut();
            p.workers.push(worker);
            p.busy.push(None);
        }
        Ok(shared)
    }

    fn get(data: &JsValue, key: &str) -> JsValue {
        js_sys::Reflect::get(data, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
    }

    /// Worker `w` answered: its task's numbers, or the error it met.
    fn answered(shared: &Shared, w: usize, data: &JsValue) {
        let mut p = shared.borrow_mut();
        let Some((job, task)) = p.busy.get_mut(w).and_then(Option::take) else {
            return;
        };
        let error = get(data, "error");
        let result = if let Some(e) = error.as_string() {
            // A worker whose wasm panicked cannot be trusted with another task.
            p.broken = Some(format!("a Web Worker failed: {e}"));
            Err(e)
        } else {
            match get(data, "numbers").dyn_into::<js_sys::Float64Array>() {
                Ok(a) => Ok(Answer {
                    numbers: a.to_vec(),
                    text: get(data, "text").as_string().unwrap_or_default(),
                }),
                Err(_) => Err("a Web Worker's answer holds no numbers".into()),
            }
        };
        if p.live.contains(&job) {
            p.inbox.push_back(Reply { job, task, result });
        }
        pump(&mut p);
    }

    /// Worker `w` failed outright (its script did not load, or it threw).
    fn failed(shared: &Shared, w: usize, message: String) {
        let mut p = shared.borrow_mut();
        let why = format!("a Web Worker failed: {message}");
        p.broken = Some(why.clone());
        if let Some((job, task)) = p.busy.get_mut(w).and_then(Option::take) {
            if p.live.contains(&job) {
                p.inbox.push_back(Reply {
                    job,
                    task,
                    result: Err(why),
                });
            }
        }
    }

    /// A new job's number, or `None` where no worker can take it.
    pub fn new_job() -> Option<(u64, usize)> {
        let shared = pool()?;
        let mut p = shared.borrow_mut();
        if p.broken.is_some() || p.workers.is_empty() {
            return None;
        }
        let job = p.next_job;
        p.next_job += 1;
        p.live.insert(job);
        Some((job, p.workers.len()))
    }

    /// The job's answers are no longer wanted (its workers are freed as they answer).
    pub fn forget(job: u64) {
        if let Some(shared) = pool() {
            let mut p = shared.borrow_mut();
            p.live.remove(&job);
            p.inbox.retain(|r| r.job != job);
            p.queue.retain(|q| q.0 != job);
        }
    }

    /// The answers that came for `job`.
    pub fn take(job: u64) -> Vec<Reply> {
        let Some(shared) = pool() else {
            return Vec::new();
        };
        let mut p = shared.borrow_mut();
        let (mine, others): (VecDeque<Reply>, VecDeque<Reply>) =
            p.inbox.drain(..).partition(|r| r.job == job);
        p.inbox = others;
        mine.into()
    }

    /// Whether the pool broke, and why.
    pub fn broken() -> Option<String> {
        pool().and_then(|s| s.borrow().broken.clone())
    }

    /// Queues task `task` of `job` for the next idle worker: `false` when the pool broke.
    pub fn send(job: u64, task: usize, remote: &Remote) -> bool {
        let Some(shared) = pool() else { return false };
        let mut p = shared.borrow_mut();
        if p.broken.is_some() {
            return false;
        }
        p.queue.push_back((job, task, remote.clone()));
        pump(&mut p);
        p.broken.is_none()
    }

    /// Hands queued tasks to the idle workers.
    fn pump(p: &mut Pool) {
        while p.broken.is_none() {
            let Some(w) = p.busy.iter().position(Option::is_none) else {
                return;
            };
            let Some((job, task, remote)) = p.queue.pop_front() else {
                return;
            };
            if !p.live.contains(&job) {
                continue;
            }
            let message = js_sys::Object::new();
            let set = |k: &str, v: &JsValue| {
                // Setting a plain object's property does not fail.
                if js_sys::Reflect::set(&message, &JsValue::from_str(k), v).is_err() {
                    log::warn!("a Web Worker's message has no {k}");
                }
            };
            set("job", &JsValue::from_f64(job as f64));
            set("task", &JsValue::from_f64(task as f64));
            set("kind", &JsValue::from_str(remote.kind));
            set("scenario", &JsValue::from_str(&remote.scenario));
            set(
                "args",
                &js_sys::Float64Array::from(remote.args.as_slice()).into(),
            );
            match p.workers[w].post_message(&message) {
                Ok(()) => p.busy[w] = Some((job, task)),
                Err(e) => {
                    p.broken = Some(format!("a Web Worker took no message: {}", js_text(&e)));
                }
            }
        }
    }
}

// Natively the worker threads compute: no Web Workers.
#[cfg(not(target_arch = "wasm32"))]
pub fn new_job() -> Option<(u64, usize)> {
    None
}
#[cfg(not(target_arch = "wasm32"))]
pub fn forget(_job: u64) {}
#[cfg(not(target_arch = "wasm32"))]
pub fn broken() -> Option<String> {
    None
}
#[cfg(not(target_arch = "wasm32"))]
pub fn send(_job: u64, _task: usize, _remote: &Remote) -> bool {
    false
}
#[cfg(not(target_arch = "wasm32"))]
pub fn take(_job: u64) -> Vec<Reply> {
    Vec::new()
}
