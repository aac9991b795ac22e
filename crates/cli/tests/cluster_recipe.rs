//! The Slurm recipe of `docs/cluster.md`, run as written under a fake Slurm.
//!
//! The scripts are the doc's own blocks, each found by the `<!-- recipe: NAME -->` line before
//! it, with only the sizes made small (see [`SMALL`]): an 8 x 8 map in 4 shards.
//!
//! The fake Slurm: a bash `sbatch` on `PATH` queues each submission (its arguments, its
//! directory, its environment, a copy of its script) in a spool and prints the job id
//! (`--parsable`) or `Submitted batch job ID`. [`Slurm::schedule`] then runs the queue as
//! Slurm would: `#SBATCH` lines read up to the first command, overridden by the command line;
//! `--array=LIST` (`0-15`, `7`, `3,7`, `1-7:2`, `%N` ignored) run as one task per index with
//! `SLURM_ARRAY_JOB_ID`, `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT` (the number of tasks
//! of *that* submission), `SLURM_ARRAY_TASK_MIN`/`MAX`/`STEP`, `SLURM_CPUS_PER_TASK` from
//! `--cpus-per-task`; output to `--output` (`%a`, `%A`, `%j`, `%x`; default `slurm-%j.out` or
//! `slurm-%A_%a.out`), a task failing when the directory of its output does not exist (Slurm
//! does not create it). `--dependency=afterok:ID` runs the job only if every task of `ID`
//! exited 0, else never (as `kill_invalid_depend` would: the job is cancelled);
//! `afterany:ID` runs it once `ID` has ended. Among the jobs that may start, the last
//! submitted starts first, and an array's tasks run from the highest index down, so that a
//! recipe that relied on submission order would fail. Anything else the fake does not model
//! (another option, `?` between dependencies, an unknown job id) fails the test.
//!
//! `brazo` on `PATH` is a wrapper that logs each call and makes the array task named by
//! `FAKE_FAIL_TASK` (in the submitting shell's environment, which Slurm passes on) exit 1, as
//! a node lost mid-run would, then runs the real binary.
#![cfg(unix)]
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

use std::collections::BTreeMap;
use std::os::unix::fs::PermissionsExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The doc's sizes and their small stand-ins, `(recipe, as written, replaced by)`: each text
/// must occur exactly once in its block. Nothing else of the recipe is changed.
const SMALL: &[(&str, &str, &str)] = &[
    ("sweep.sbatch", "--grid 256", "--grid 8"),
    ("sweep.sbatch", "SHARDS=16", "SHARDS=4"),
    (
        "sweep.sbatch",
        "#SBATCH --array=0-15",
        "#SBATCH --array=0-3",
    ),
    ("retry", "--array=7", "--array=2"),
];
/// The small sizes: `--grid`, `SHARDS`, the task that fails.
const GRID: u64 = 8;
const SHARDS: u64 = 4;
const FAILED: u64 = 2;

fn doc() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cluster.md");
    std::fs::read_to_string(&p).unwrap()
}

/// The fenced block after `<!-- recipe: NAME -->` (exactly one such marker), and its fence's
/// language.
fn block(doc: &str, name: &str) -> (String, String) {
    let marker = format!("<!-- recipe: {name} -->");
    let at: Vec<usize> = doc
        .lines()
        .enumerate()
        .filter(|(_, l)| l.trim() == marker)
        .map(|(i, _)| i)
        .collect();
    assert_eq!(at.len(), 1, "docs/cluster.md: {marker} should appear once");
    let mut lines = doc
        .lines()
        .skip(at[0] + 1)
        .skip_while(|l| l.trim().is_empty());
    let fence = lines.next().unwrap_or_default();
    let lang = fence
        .strip_prefix("```")
        .unwrap_or_else(|| panic!("docs/cluster.md: {marker} is not followed by a ``` block"));
    let mut text = String::new();
    for l in lines.by_ref() {
        if l.trim_end() == "```" {
            return (text, lang.trim().to_string());
        }
        text.push_str(l);
        text.push('\n');
    }
    panic!("docs/cluster.md: the block after {marker} is not closed");
}

/// A recipe script as the doc writes it (an `sh` block).
fn script(doc: &str, name: &str) -> String {
    let (text, lang) = block(doc, name);
    assert_eq!(
        lang, "sh",
        "docs/cluster.md: the {name} block should be ```sh"
    );
    text
}

/// The recipe with [`SMALL`]'s replacements made.
fn small(doc: &str, name: &str) -> String {
    let mut text = script(doc, name);
    for &(_, from, to) in SMALL.iter().filter(|(r, _, _)| *r == name) {
        assert_eq!(
            text.matches(from).count(),
            1,
            "docs/cluster.md: `{from}` should occur once in {name}:\n{text}"
        );
        text = text.replace(from, to);
    }
    text
}

/// `#SBATCH` directives of a script: the option words of the lines from the start to the
/// first command, a word from `#` on being a comment.
fn directives(script: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in script.lines().skip(1) {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        if !t.starts_with('#') {
            break;
        }
        if let Some(rest) = t.strip_prefix("#SBATCH") {
            out.extend(
                rest.split_whitespace()
                    .take_while(|w| !w.starts_with('#'))
                    .map(str::to_string),
            );
        }
    }
    out
}

/// `--key=value` or `--flag` into a map; anything the fake does not model fails the test.
fn options(words: &[String], from: &str, into: &mut BTreeMap<String, String>) {
    const KNOWN: [&str; 7] = [
        "array",
        "cpus-per-task",
        "dependency",
        "job-name",
        "output",
        "parsable",
        "time",
    ];
    for w in words {
        let body = w.strip_prefix("--").unwrap_or_else(|| {
            panic!("fake sbatch: {from}: `{w}` is not modelled (use --key=value)")
        });
        let (k, v) = body.split_once('=').unwrap_or((body, ""));
        assert!(
            KNOWN.contains(&k),
            "fake sbatch: {from}: --{k} is not modelled"
        );
        assert!(
            (k == "parsable") == v.is_empty(),
            "fake sbatch: {from}: `{w}`: --{k} needs =VALUE (and --parsable none)"
        );
        into.insert(k.to_string(), v.to_string());
    }
}

/// An `--array` list: its indices, ascending, and the step of a single `A-B:S` range.
fn array_indices(spec: &str) -> (Vec<u64>, u64) {
    let spec = spec.split('%').next().unwrap();
    let mut out = Vec::new();
    let mut step_of_one_range = 1;
    let parts: Vec<&str> = spec.split(',').collect();
    for part in &parts {
        let (range, step) = part.split_once(':').unwrap_or((part, "1"));
        let step: u64 = step.parse().unwrap();
        let (a, b) = range.split_once('-').unwrap_or((range, range));
        let (a, b): (u64, u64) = (a.parse().unwrap(), b.parse().unwrap());
        assert!(a <= b && step >= 1, "fake sbatch: --array={spec}");
        out.extend((a..=b).step_by(step as usize));
        if parts.len() == 1 {
            step_of_one_range = step;
        }
    }
    out.sort_unstable();
    out.dedup();
    (out, step_of_one_range)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dep {
    AfterOk,
    AfterAny,
}

#[derive(Debug, PartialEq, Eq)]
enum State {
    Pending,
    /// Every task ran: `(array index, exit code)` (`-1` for a signal or an output that could
    /// not be opened).
    Ran(Vec<(Option<u64>, i32)>),
    /// Its dependency can never be met: cancelled without running.
    NeverRan,
}

#[derive(Debug)]
struct Job {
    id: u64,
    /// The script as named on the command line (`merge.sbatch`).
    name: String,
    opts: BTreeMap<String, String>,
    deps: Vec<(Dep, u64)>,
    cwd: PathBuf,
    env: Vec<(String, String)>,
    script: PathBuf,
    state: State,
}

impl Job {
    fn succeeded(&self) -> bool {
        matches!(&self.state, State::Ran(t) if t.iter().all(|&(_, c)| c == 0))
    }
    fn tasks(&self) -> &[(Option<u64>, i32)] {
        match &self.state {
            State::Ran(t) => t,
            s => panic!("job {} ({}) did not run: {s:?}", self.id, self.name),
        }
    }
}

/// A temporary directory with a fake Slurm: `work/` (the submitting directory, with
/// `scenario.toml` and the recipe's two scripts), `bin/` (`sbatch`, `brazo`), `spool/`.
struct Slurm {
    root: PathBuf,
    work: PathBuf,
    jobs: BTreeMap<u64, Job>,
}

const FAKE_SBATCH: &str = r#"#!/bin/bash
# Fake sbatch: queues the job for the test's scheduler and prints its id.
set -eu
spool="${FAKE_SLURM_SPOOL:?}"
id=$(cat "$spool/next_id")
echo $((id + 1)) > "$spool/next_id"
job="$spool/queue/$id"
mkdir -p "$job"
parsable=no
script=
for a in "$@"; do
  case "$a" in
    --parsable) parsable=yes ;;
    -*) ;;
    *) if [ -z "$script" ]; then script=$a; fi ;;
  esac
done
if [ -z "$script" ] || [ ! -f "$script" ]; then
  echo "sbatch: error: no batch script (the fake reads none from stdin)" >&2
  exit 1
fi
cp "$script" "$job/script"
printf '%s\0' "$@" > "$job/args"
env -0 > "$job/env"
pwd > "$job/cwd"
if [ "$parsable" = yes ]; then echo "$id"; else echo "Submitted batch job $id"; fi
"#;

const FAKE_BRAZO: &str = r#"#!/bin/bash
# brazo under the fake Slurm: logs the call, fails the array task FAKE_FAIL_TASK.
printf '%s\t%s\n' "${SLURM_ARRAY_TASK_ID:--}" "$*" >> "${FAKE_BRAZO_CALLS:?}"
if [ -n "${FAKE_FAIL_TASK:-}" ] && [ "${SLURM_ARRAY_TASK_ID:-}" = "$FAKE_FAIL_TASK" ]; then
  echo "fake node failure in array task ${SLURM_ARRAY_TASK_ID}" >&2
  exit 1
fi
exec "${FAKE_REAL_BRAZO:?}" "$@"
"#;

fn write_exe(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

impl Slurm {
    /// A fresh cluster in `CARGO_TARGET_TMPDIR/cluster_recipe/NAME`, with the two scripts
    /// and a short scenario in `work/`.
    fn new(name: &str, sweep_sbatch: &str, merge_sbatch: &str) -> Self {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("cluster_recipe")
            .join(name);
        if root.exists() {
            std::fs::remove_dir_all(&root).unwrap();
        }
        let work = root.join("work");
        for d in ["bin", "spool/queue", "work"] {
            std::fs::create_dir_all(root.join(d)).unwrap();
        }
        std::fs::write(root.join("spool/next_id"), "1001\n").unwrap();
        write_exe(&root.join("bin/sbatch"), FAKE_SBATCH);
        write_exe(&root.join("bin/brazo"), FAKE_BRAZO);
        std::fs::write(work.join("sweep.sbatch"), sweep_sbatch).unwrap();
        std::fs::write(work.join("merge.sbatch"), merge_sbatch).unwrap();
        // The sweep preset, 0.2 s long: 16 cells a shard run in a moment.
        let preset = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/scenarios/seed000_ic_sweep_ctrl23.toml");
        let text = std::fs::read_to_string(preset).unwrap();
        assert!(text.contains("\nduration_s = 20.0\n"), "{text}");
        let text = text.replace("\nduration_s = 20.0\n", "\nduration_s = 0.2\n");
        std::fs::write(work.join("scenario.toml"), text).unwrap();
        Self {
            root,
            work,
            jobs: BTreeMap::new(),
        }
    }

    fn calls_log(&self) -> PathBuf {
        self.root.join("brazo_calls.tsv")
    }

    /// `brazo` calls so far: `(SLURM_ARRAY_TASK_ID or "-", arguments)`.
    fn calls(&self) -> Vec<(String, String)> {
        std::fs::read_to_string(self.calls_log())
            .unwrap_or_default()
            .lines()
            .map(|l| {
                let (t, a) = l.split_once('\t').unwrap();
                (t.to_string(), a.to_string())
            })
            .collect()
    }

    /// Runs a recipe's shell lines in `work/` as a user would type them (`bash -euo
    /// pipefail`), with `fail_task` as `FAKE_FAIL_TASK`; returns their stdout.
    fn submit(&self, lines: &str, fail_task: Option<u64>) -> String {
        let path = format!(
            "{}:{}",
            self.root.join("bin").display(),
            std::env::var("PATH").unwrap_or_default()
        );
        let mut c = Command::new("bash");
        c.args(["-e", "-u", "-o", "pipefail", "-c", lines])
            .current_dir(&self.work)
            .env("PATH", path)
            .env("FAKE_SLURM_SPOOL", self.root.join("spool"))
            .env("FAKE_BRAZO_CALLS", self.calls_log())
            .env("FAKE_REAL_BRAZO", env!("CARGO_BIN_EXE_brazo"))
            .env_remove("FAKE_FAIL_TASK");
        if let Some(t) = fail_task {
            c.env("FAKE_FAIL_TASK", t.to_string());
        }
        let o = c.output().unwrap();
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            o.status.success(),
            "the recipe's lines failed:\n{lines}\nstdout:\n{out}\nstderr:\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        out
    }

    /// Reads the submissions queued since the last call.
    fn load_queue(&mut self) {
        let queue = self.root.join("spool/queue");
        let mut ids: Vec<u64> = std::fs::read_dir(&queue)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().parse().unwrap())
            .filter(|id| !self.jobs.contains_key(id))
            .collect();
        ids.sort_unstable();
        for id in ids {
            let dir = queue.join(id.to_string());
            let split0 = |f: &str| -> Vec<String> {
                std::fs::read_to_string(dir.join(f))
                    .unwrap()
                    .split('\0')
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect()
            };
            let args = split0("args");
            let env = split0("env")
                .into_iter()
                .filter_map(|kv| kv.split_once('=').map(|(k, v)| (k.into(), v.into())))
                .collect();
            let cwd = PathBuf::from(
                std::fs::read_to_string(dir.join("cwd"))
                    .unwrap()
                    .trim_end_matches('\n'),
            );
            let at = args.iter().position(|a| !a.starts_with('-')).unwrap();
            assert_eq!(
                at + 1,
                args.len(),
                "fake sbatch: script arguments are not modelled: {args:?}"
            );
            let script = dir.join("script");
            let text = std::fs::read_to_string(&script).unwrap();
            assert!(
                text.starts_with("#!"),
                "sbatch: {}: not a batch script (no #! line)",
                args[at]
            );
            std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
            let mut opts = BTreeMap::new();
            options(
                &directives(&text),
                &format!("#SBATCH in {}", args[at]),
                &mut opts,
            );
            options(&args[..at], "the command line", &mut opts);
            let mut deps = Vec::new();
            if let Some(spec) = opts.get("dependency") {
                assert!(!spec.contains('?'), "fake sbatch: `?` is not modelled");
                for d in spec.split(',') {
                    let (kind, ids) = d
                        .split_once(':')
                        .unwrap_or_else(|| panic!("sbatch: bad --dependency={spec}"));
                    let kind = match kind {
                        "afterok" => Dep::AfterOk,
                        "afterany" => Dep::AfterAny,
                        k => panic!("fake sbatch: dependency type {k} is not modelled"),
                    };
                    for j in ids.split(':') {
                        let j: u64 = j
                            .parse()
                            .unwrap_or_else(|_| panic!("sbatch: bad job id in {spec}"));
                        assert!(
                            self.jobs.contains_key(&j),
                            "sbatch: Job dependency problem: no job {j}"
                        );
                        deps.push((kind, j));
                    }
                }
            }
            self.jobs.insert(
                id,
                Job {
                    id,
                    name: args[at].clone(),
                    opts,
                    deps,
                    cwd,
                    env,
                    script,
                    state: State::Pending,
                },
            );
        }
    }

    /// Runs the queue until no job can start: the jobs that may start, the last submitted
    /// first; a job whose dependency can no longer be met never runs.
    fn schedule(&mut self) {
        self.load_queue();
        loop {
            let ended = |j: &Job| j.state != State::Pending;
            let next = self
                .jobs
                .values()
                .rev()
                .find(|j| {
                    j.state == State::Pending && j.deps.iter().all(|d| ended(&self.jobs[&d.1]))
                })
                .map(|j| j.id);
            let Some(id) = next else { break };
            let met = self.jobs[&id].deps.iter().all(|&(kind, d)| match kind {
                Dep::AfterAny => true,
                Dep::AfterOk => self.jobs[&d].succeeded(),
            });
            let state = if met {
                State::Ran(self.run(&self.jobs[&id]))
            } else {
                State::NeverRan
            };
            self.jobs.get_mut(&id).unwrap().state = state;
        }
        let stuck: Vec<u64> = self
            .jobs
            .values()
            .filter(|j| j.state == State::Pending)
            .map(|j| j.id)
            .collect();
        assert!(stuck.is_empty(), "jobs that can never start: {stuck:?}");
    }

    /// Runs a job's tasks (an array's from the highest index down): the exit codes.
    fn run(&self, job: &Job) -> Vec<(Option<u64>, i32)> {
        let array = job.opts.get("array").map(|a| array_indices(a));
        let tasks: Vec<Option<u64>> = match &array {
            Some((ix, _)) => ix.iter().rev().copied().map(Some).collect(),
            None => vec![None],
        };
        let job_name = job.opts.get("job-name").cloned().unwrap_or_else(|| {
            Path::new(&job.name)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        });
        let mut out = Vec::new();
        for task in tasks {
            let task_job_id = task.map_or(job.id, |t| job.id * 1000 + t);
            let mut env: Vec<(String, String)> = vec![
                ("SLURM_JOB_ID".into(), task_job_id.to_string()),
                ("SLURM_JOB_NAME".into(), job_name.clone()),
                ("SLURM_SUBMIT_DIR".into(), job.cwd.display().to_string()),
            ];
            if let (Some(t), Some((ix, step))) = (task, &array) {
                env.extend([
                    ("SLURM_ARRAY_JOB_ID".into(), job.id.to_string()),
                    ("SLURM_ARRAY_TASK_ID".into(), t.to_string()),
                    ("SLURM_ARRAY_TASK_COUNT".into(), ix.len().to_string()),
                    ("SLURM_ARRAY_TASK_MIN".into(), ix[0].to_string()),
                    ("SLURM_ARRAY_TASK_MAX".into(), ix[ix.len() - 1].to_string()),
                    ("SLURM_ARRAY_TASK_STEP".into(), step.to_string()),
                ]);
            }
            if let Some(c) = job.opts.get("cpus-per-task") {
                env.push(("SLURM_CPUS_PER_TASK".into(), c.clone()));
            }
            let pattern = job.opts.get("output").map_or(
                if task.is_some() {
                    "slurm-%A_%a.out"
                } else {
                    "slurm-%j.out"
                },
                String::as_str,
            );
            let log = job.cwd.join(
                pattern
                    .replace("%A", &job.id.to_string())
                    .replace("%a", &task.map_or("4294967294".into(), |t| t.to_string()))
                    .replace("%j", &task_job_id.to_string())
                    .replace("%x", &job_name),
            );
            // Slurm does not create the output's directory: the task fails.
            let Ok(file) = std::fs::File::create(&log) else {
                out.push((task, -1));
                continue;
            };
            let status = Command::new(&job.script)
                .current_dir(&job.cwd)
                .env_clear()
                .envs(job.env.iter().cloned())
                .envs(env)
                .stdin(Stdio::null())
                .stdout(file.try_clone().unwrap())
                .stderr(file)
                .status()
                .unwrap();
            out.push((task, status.code().unwrap_or(-1)));
        }
        out
    }

    /// The jobs of one script, in submission order.
    fn jobs_of(&self, name: &str) -> Vec<&Job> {
        self.jobs.values().filter(|j| j.name == name).collect()
    }

    /// A job's log (its only task's: `slurm-%j.out` unless `--output`).
    fn log_of(&self, job: &Job) -> String {
        assert!(!job.opts.contains_key("output") && !job.opts.contains_key("array"));
        std::fs::read_to_string(job.cwd.join(format!("slurm-{}.out", job.id))).unwrap()
    }
}

/// The recipe's scripts, checked for what they must say before the sizes are made small.
struct Recipe {
    sweep: String,
    merge: String,
    submit: String,
    retry: String,
}

fn recipe(doc: &str) -> Recipe {
    let sweep = script(doc, "sweep.sbatch");
    // The count is written in the script, and the array matches it.
    let shards: u64 = sweep
        .lines()
        .find_map(|l| l.trim().strip_prefix("SHARDS="))
        .expect("sweep.sbatch sets SHARDS=S")
        .parse()
        .unwrap();
    let opts = {
        let mut m = BTreeMap::new();
        options(&directives(&sweep), "sweep.sbatch", &mut m);
        m
    };
    let (tasks, _) = array_indices(&opts["array"]);
    assert_eq!(
        tasks,
        (0..shards).collect::<Vec<_>>(),
        "sweep.sbatch: #SBATCH --array should be 0-(SHARDS-1)"
    );
    assert!(
        sweep.contains(r#"--shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}""#),
        "sweep.sbatch: the shard should be ${{SLURM_ARRAY_TASK_ID}}/${{SHARDS}}:\n{sweep}"
    );
    // The retry re-runs a task of the array.
    let retry = script(doc, "retry");
    let (again, _) = array_indices(
        retry
            .split_whitespace()
            .find_map(|w| w.strip_prefix("--array="))
            .expect("the retry recipe gives --array="),
    );
    assert!(again.iter().all(|t| *t < shards), "{retry}");
    Recipe {
        sweep: small(doc, "sweep.sbatch"),
        merge: small(doc, "merge.sbatch"),
        submit: small(doc, "submit"),
        retry: small(doc, "retry"),
    }
}

/// The unsharded sweep of `work/scenario.toml`, by the real binary.
fn whole_map(work: &Path) -> Vec<u8> {
    let o = Command::new(env!("CARGO_BIN_EXE_brazo"))
        .args(["sweep", "scenario.toml", "--grid", &GRID.to_string()])
        .args(["--csv", "whole.csv"])
        .current_dir(work)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(work.join("whole.csv")).unwrap()
}

/// The cells of shard `i` of `SHARDS` on the small grid, as the merge writes a gap.
fn gap_of(i: u64, shards: u64, grid: u64) -> String {
    let (a, b) = (i * grid * grid / shards, (i + 1) * grid * grid / shards);
    format!(
        "cells missing from the {grid} x {grid} map: {a}-{} (",
        b - 1
    )
}

#[test]
fn the_slurm_recipe_survives_a_failed_task_and_its_retry_gives_the_whole_map() {
    let doc = doc();
    let r = recipe(&doc);
    let mut slurm = Slurm::new("recipe", &r.sweep, &r.merge);
    let work = slurm.work.clone();

    // (1) Submitted as the doc says, task 2 failing.
    let printed = slurm.submit(&r.submit, Some(FAILED));
    slurm.schedule();
    let sweeps = slurm.jobs_of("sweep.sbatch");
    let merges = slurm.jobs_of("merge.sbatch");
    assert_eq!((sweeps.len(), merges.len()), (1, 1), "{:?}", slurm.jobs);
    assert!(
        printed.contains(&format!("Submitted batch job {}", merges[0].id)),
        "{printed}"
    );
    let mut tasks = sweeps[0].tasks().to_vec();
    tasks.sort_unstable();
    let expected: Vec<(Option<u64>, i32)> = (0..SHARDS)
        .map(|t| (Some(t), if t == FAILED { 1 } else { 0 }))
        .collect();
    assert_eq!(tasks, expected, "the array's tasks and exit codes");
    assert!(work.join("logs/sweep_0.out").exists());
    assert!(!work.join("shards/shard_002.csv").exists());
    // The merge ran although a task failed, refused the map and named its missing cells.
    assert_eq!(
        merges[0].tasks(),
        [(None, 1)],
        "the merge should run and fail"
    );
    let log = slurm.log_of(merges[0]);
    assert!(log.contains(&gap_of(FAILED, SHARDS, GRID)), "{log}");
    assert!(!work.join("map.csv").exists());

    // (2) The doc's retry of that task, then its merge.
    slurm.submit(&r.retry, None);
    slurm.schedule();
    let sweeps = slurm.jobs_of("sweep.sbatch");
    let merges = slurm.jobs_of("merge.sbatch");
    assert_eq!((sweeps.len(), merges.len()), (2, 2));
    assert_eq!(
        sweeps[1].tasks(),
        [(Some(FAILED), 0)],
        "the retry's one task"
    );
    assert_eq!(merges[1].tasks(), [(None, 0)], "the merge after the retry");
    assert!(slurm
        .log_of(merges[1])
        .contains("merged 64 cells of the 8 x 8 map from 4 file(s)"));
    // Every sweep, the retry's included, was shard I of 4 for its task I.
    let calls = slurm.calls();
    let sweeps_run: Vec<&(String, String)> = calls
        .iter()
        .filter(|(_, a)| a.starts_with("sweep "))
        .collect();
    assert_eq!(sweeps_run.len(), SHARDS as usize + 1, "{calls:?}");
    for (task, args) in &sweeps_run {
        assert!(
            args.contains(&format!("--shard {task}/{SHARDS} ")),
            "task {task} ran `brazo {args}`"
        );
    }
    let (task, args) = sweeps_run.last().unwrap();
    assert_eq!(task, &FAILED.to_string(), "the retry ran last");
    assert!(
        args.contains("--shard 2/4 "),
        "the retry ran `brazo {args}`"
    );

    // (3) The merged map is the unsharded sweep's, byte for byte.
    let merged = std::fs::read(work.join("map.csv")).unwrap();
    assert_eq!(
        merged,
        whole_map(&work),
        "map.csv differs from the unsharded sweep"
    );
}

/// The fake would catch the recipe's two old mistakes: the count from
/// `SLURM_ARRAY_TASK_COUNT` (the retry computes `--shard 2/1`, refused, and no map), the merge
/// on `afterok` (after a failed task it never runs, and nothing names the gap).
#[test]
fn the_fake_slurm_catches_the_old_recipe() {
    let doc = doc();
    let r = recipe(&doc);

    let old_count = r
        .sweep
        .replace(r#"/${SHARDS}""#, r#"/${SLURM_ARRAY_TASK_COUNT}""#);
    assert_ne!(old_count, r.sweep);
    let mut slurm = Slurm::new("old_count", &old_count, &r.merge);
    slurm.submit(&r.submit, Some(FAILED));
    slurm.schedule();
    slurm.submit(&r.retry, None);
    slurm.schedule();
    let (task, args) = slurm.calls().last().unwrap().clone();
    assert_eq!(task, FAILED.to_string());
    assert!(
        args.contains("--shard 2/1 "),
        "the retry ran `brazo {args}`"
    );
    // Refused by `--shard`'s check (clap's usage error, exit 2).
    let retried = slurm.jobs_of("sweep.sbatch")[1].tasks().to_vec();
    assert!(
        matches!(retried[..], [(Some(FAILED), code)] if code != 0),
        "{retried:?}"
    );
    assert_eq!(slurm.jobs_of("merge.sbatch")[1].state, State::NeverRan);
    assert!(!slurm.work.join("map.csv").exists());

    let old_dependency = r.submit.replace("afterany:", "afterok:");
    assert_ne!(old_dependency, r.submit);
    let mut slurm = Slurm::new("old_dependency", &r.sweep, &r.merge);
    slurm.submit(&old_dependency, Some(FAILED));
    slurm.schedule();
    assert_eq!(slurm.jobs_of("merge.sbatch")[0].state, State::NeverRan);
    assert!(!slurm.calls().iter().any(|(_, a)| a.starts_with("merge ")));
}

/// The error the doc quotes for a failed task 7 of 16 is what `brazo merge` prints: 15
/// shards of the doc's 256 x 256 grid (the rows' other fields do not matter to the merge).
#[test]
fn the_quoted_gap_error_is_the_merges() {
    let doc = doc();
    let (quoted, lang) = block(&doc, "merge-gap-message");
    assert_eq!(lang, "text");
    let sweep = script(&doc, "sweep.sbatch");
    let grid: u64 = sweep
        .split_whitespace()
        .skip_while(|w| *w != "--grid")
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let shards: u64 = sweep
        .lines()
        .find_map(|l| l.trim().strip_prefix("SHARDS="))
        .unwrap()
        .parse()
        .unwrap();
    let retry = script(&doc, "retry");
    let failed: u64 = retry
        .split_whitespace()
        .find_map(|w| w.strip_prefix("--array="))
        .unwrap()
        .parse()
        .unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cluster_recipe/gap_message");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for i in (0..shards).filter(|i| *i != failed) {
        let mut text = String::from("q1_0,q2_0,settled,settling_s,cell,grid\n");
        for cell in i * grid * grid / shards..(i + 1) * grid * grid / shards {
            text.push_str(&format!("0,0,false,,{cell},{grid}\n"));
        }
        let f = dir.join(format!("shard_{i:03}.csv"));
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    let o = Command::new(env!("CARGO_BIN_EXE_brazo"))
        .arg("merge")
        .args(&files)
        .arg("--csv")
        .arg(dir.join("map.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        !dir.join("map.csv").exists(),
        "a refused merge writes no map"
    );
    assert_eq!(String::from_utf8_lossy(&o.stderr), quoted);
}
