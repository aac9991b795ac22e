//! The app's one background-job engine: work split into tasks and computed off the frame —
//! natively by worker threads (one per core but the UI's, each task whole); in the browser by
//! Web Workers ([`crate::workers`], each task whole, sent as a message) where the work can be
//! sent ([`Work::remote`]), else by time slices of the frame (each task resumable, a slice at
//! most its budget) — and cancelled when dropped. The scan and the Seeds window's tables ([`crate::scan::Job`]) and the
//! region-of-attraction map ([`crate::roa`]) run on it; each says what a task is ([`Work`]) and
//! keeps its results in its own shared state.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use web_time::{Duration, Instant};

use crate::workers::{
    broken as remote_broken, forget as remote_forget, new_job as remote_job, send as remote_send,
    take as remote_take, Answer, Remote,
};

/// Work split into tasks `0..tasks()`, each storing its own result.
pub trait Work: Send + Sync + 'static {
    /// A task in progress on the frame's thread (the browser's time slices).
    type Partial;
    /// The number of tasks.
    fn tasks(&self) -> usize;
    /// Task `t`, whole, on a worker thread; `false` when it stopped on `cancel` (nothing
    /// stored).
    fn run(&self, t: usize, cancel: &AtomicBool) -> bool;
    /// Task `t` begun on the frame's thread: its state, or `None` when it ended at once (a
    /// run that could not be built, its failure stored).
    fn begin(&self, t: usize) -> Option<Self::Partial>;
    /// Advances a begun task until `deadline` (or `cancel`): `true` when it ended, its
    /// result stored.
    fn advance(&self, task: &mut Self::Partial, deadline: Instant, cancel: &AtomicBool) -> bool;
    /// Task `t` as a message for a Web Worker, which answers with [`crate::tasks::worker_task`]'s numbers
    /// (`None`: this work runs on the page's thread).
    fn remote(&self, _t: usize) -> Option<Remote> {
        None
    }
    /// A Web Worker's answer to task `t`: stores it; `Err` when it does not read (the task is
    /// then computed on the page's thread).
    ///
    /// # Errors
    /// Numbers that are not an answer to task `t`.
    fn accept(&self, _t: usize, _answer: &Answer) -> Result<(), String> {
        Err("this work takes no answers".into())
    }
}

/// Where a job's tasks are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunsOn {
    /// Native worker threads.
    Threads,
    /// This many Web Workers.
    WebWorkers(usize),
    /// The frame's time slices.
    Slices,
}

/// A [`Work`] being computed.
pub struct Jobs<W: Work> {
    /// The work and its results.
    pub work: Arc<W>,
    cancel: Arc<AtomicBool>,
    /// Worker threads compute it (natively); otherwise [`Self::poll`]'s time slices do.
    threaded: bool,
    /// Where each task stands, and the one in progress on the page's thread.
    state: Vec<TaskState>,
    current: Option<W::Partial>,
    /// Handed to Web Workers: the pool's job number, the next task to send, the tasks out.
    remote: Option<RemoteState>,
    /// Why the Web Workers stopped, if they did.
    pub remote_failure: Option<String>,
    /// When it started.
    pub started: Instant,
}

impl<W: Work> Jobs<W> {
    /// Starts `work`: on worker threads named `name` where threads can be started, else by
    /// the time slices of [`Self::poll`].
    pub fn start(work: W, name: &str) -> Self {
        let work = Arc::new(work);
        let cancel = Arc::new(AtomicBool::new(false));
        let threaded = spawn(name, &work, &cancel);
        let sendable = (0..work.tasks()).any(|t| work.remote(t).is_some());
        let remote = if threaded || !sendable {
            None
        } else {
            remote_job().map(|(job, workers)| RemoteState {
                job,
                workers,
                next: 0,
            })
        };
        let tasks = work.tasks();
        Self {
            work,
            cancel,
            threaded,
            state: vec![TaskState::Todo; if threaded { 0 } else { tasks }],
            current: None,
            remote,
            remote_failure: None,
            started: Instant::now(),
        }
    }

    /// Where the tasks are computed.
    pub fn runs_on(&self) -> RunsOn {
        match (&self.remote, self.threaded) {
            (_, true) => RunsOn::Threads,
            (Some(r), false) => RunsOn::WebWorkers(r.workers),
            (None, false) => RunsOn::Slices,
        }
    }

    /// Web Workers: takes their answers and hands out tasks while a worker is idle (a task
    /// that cannot be sent is left to the page's thread). When the pool fails, the tasks not
    /// answered go to the time slices.
    fn poll_remote(&mut self) {
        let Some(r) = &mut self.remote else { return };
        let mut failure = None;
        for reply in remote_take(r.job) {
            let stored = reply
                .result
                .and_then(|answer| self.work.accept(reply.task, &answer));
            match stored {
                Ok(()) => self.state[reply.task] = TaskState::Done,
                Err(e) => failure = Some(e),
            }
        }
        if failure.is_none() {
            failure = remote_broken();
        }
        // Every task that can be sent is queued for the pool at once: idle workers take the
        // next as they answer, between the page's frames.
        while failure.is_none() && r.next < self.state.len() {
            let t = r.next;
            if self.state[t] == TaskState::Todo {
                match self.work.remote(t) {
                    Some(message) => {
                        if !remote_send(r.job, t, &message) {
                            failure =
                                Some(remote_broken().unwrap_or_else(|| "no Web Worker".into()));
                            break;
                        }
                        self.state[t] = TaskState::Sent;
                    }
                    None => self.state[t] = TaskState::Local,
                }
            }
            r.next += 1;
        }
        if let Some(why) = failure {
            log::warn!("the Web Workers stopped ({why}): the page's thread computes the rest");
            remote_forget(r.job);
            for s in &mut self.state {
                if *s == TaskState::Sent {
                    *s = TaskState::Todo;
                }
            }
            self.remote_failure = Some(why);
            self.remote = None;
        }
    }

    /// The next task for the page's thread: one left to it, or (without Web Workers) any not
    /// begun.
    fn next_local(&self) -> Option<usize> {
        let remote = self.remote.is_some();
        self.state
            .iter()
            .position(|&s| s == TaskState::Local || (!remote && s == TaskState::Todo))
    }

    /// Called every frame: without worker threads, computes for at most `budget` (the task
    /// in hand may run over by its last chunk of steps).
    pub fn poll(&mut self, budget: Duration) {
        if self.threaded || self.cancel.load(Ordering::Relaxed) {
            return;
        }
        self.poll_remote();
        let deadline = Instant::now() + budget;
        while Instant::now() < deadline {
            match &mut self.current {
                Some(task) => {
                    if self.work.advance(task, deadline, &self.cancel) {
                        self.current = None;
                    }
                }
                None => {
                    let Some(t) = self.next_local() else { return };
                    self.state[t] = TaskState::Done;
                    self.current = self.work.begin(t);
                }
            }
        }
    }

    /// Stops the work (the workers end at their next check).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

impl<W: Work> Drop for Jobs<W> {
    fn drop(&mut self) {
        self.cancel();
        if let Some(r) = &self.remote {
            remote_forget(r.job);
        }
    }
}

/// Where a task stands (without worker threads).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TaskState {
    /// Not begun.
    Todo,
    /// For the page's thread (it could not be sent).
    Local,
    /// With a Web Worker.
    Sent,
    /// Answered, or begun on the page's thread.
    Done,
}

/// A job handed to Web Workers.
struct RemoteState {
    job: u64,
    workers: usize,
    /// The next task to look at for sending.
    next: usize,
}

/// Natively: worker threads — one per core but the UI's, at most one a task — that take the
/// tasks in order until they are done, `cancel` is set or a task stops on it. `false`: no
/// thread could be started (the time slices do the work instead); where only some could, they
/// take every task between them.
#[cfg(not(target_arch = "wasm32"))]
fn spawn<W: Work>(name: &str, work: &Arc<W>, cancel: &Arc<AtomicBool>) -> bool {
    let tasks = work.tasks();
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get().saturating_sub(1))
        .clamp(1, tasks.max(1));
    let next = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let mut started = 0;
    for _ in 0..workers {
        let (next, cancel, work) = (next.clone(), cancel.clone(), work.clone());
        let spawned = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || loop {
                let t = next.fetch_add(1, Ordering::Relaxed);
                if t >= tasks || cancel.load(Ordering::Relaxed) || !work.run(t, &cancel) {
                    break;
                }
            });
        if spawned.is_err() {
            break;
        }
        started += 1;
    }
    started > 0
}

/// The browser has no threads (the page's own; Web Workers take tasks as messages instead).
#[cfg(target_arch = "wasm32")]
fn spawn<W: Work>(_name: &str, _work: &Arc<W>, _cancel: &Arc<AtomicBool>) -> bool {
    false
}

/// The time slice of a frame that came `frame_dt_s` after the previous one: 30 % of it,
/// 2–100 ms (with the simulation's half, a frame stays under twice what drawing alone costs).
pub fn slice_budget(frame_dt_s: f64) -> Duration {
    let s = if frame_dt_s.is_finite() {
        0.3 * frame_dt_s
    } else {
        0.0
    };
    Duration::from_secs_f64(s.clamp(0.002, 0.1))
}
