//! The map's GPU form: a WGSL compute shader that runs what the lane loop runs — RK4,
//! continuous or sampled control, torque saturation, the divergence and singular-inertia
//! checks, the settling metric — one trajectory an invocation, in `f32`.
//!
//! Nothing of a law or an arm is written twice: the stage (the arm's closed-form dynamics
//! of [`super::kernels`], the law's torque and state rate, saturation, the solve for `q̈`)
//! is *traced* over [`crate::wgsl::Sym`] and written out as straight-line WGSL, with the
//! scenario's gains and the arm's parameters as constants. The reference is the same for
//! every trajectory: it is sampled here, in `f64`, at every half step and read by the
//! shader from a buffer (one sample when it is constant).
//!
//! brazo-sim only writes the shader and reads its results ([`GpuKernel`]); `brazo-gpu`
//! runs it with wgpu, so this crate keeps no GPU dependency. The CPU engine stays the
//! reference: the GPU's `f32` trajectories leave it by rounding, and the GPU map is checked
//! against the CPU map by class and settling time (`crates/gpu/tests`), not bit for bit.

use super::kernels::{LaneRobot, LaneTrig};
use super::{AnyEngine, Batch, Engine, LaneFailure, LaneOutcome};
use crate::control::{ControlLaw, LawInput};
use crate::real::{Cond, Fun, Jm, Real};
use crate::wgsl::{literal, Sym, Trace, PRELUDE, TIME_INPUT};

/// The most half-step reference samples a kernel carries (3 × joints `f32` each): 64 MiB
/// for a 3-joint arm; a longer horizon at its step runs on the CPU.
const MAX_REFERENCE_SAMPLES: u64 = 2_000_000;

/// What `brazo-gpu` needs to run a map on the GPU.
#[derive(Clone, Debug)]
pub struct GpuKernel {
    /// The compute shader (entry point `main`, workgroup size [`GpuKernel::WORKGROUP`]).
    pub wgsl: String,
    /// Joints the kernel computes (a tree's [`crate::robot::MAX_JOINTS`], its coordinates
    /// beyond the arm's at rest).
    pub dof: usize,
    /// The arm's joints (what a start and an outcome hold).
    pub joints: usize,
    /// RK4 steps to the scenario's end.
    pub total_steps: u64,
    /// `f32` per trajectory in the state buffer.
    pub stride: usize,
    /// The reference at every half step `k h / 2`: `q_d`, `q̇_d`, `q̈_d` (`3 dof` each); one
    /// sample when the reference is constant.
    pub reference: Vec<f32>,
    /// RK4 step (s).
    pub step_s: f64,
}

impl GpuKernel {
    /// Invocations per workgroup.
    pub const WORKGROUP: u32 = 64;

    /// The state buffer's contents for `starts` (each `(q, q̇)`, `dof` long).
    pub fn initial_state(&self, starts: &[(Vec<f64>, Vec<f64>)]) -> Vec<f32> {
        let n = self.dof;
        let mut out = vec![0.0_f32; self.stride * starts.len()];
        for (lane, (q, dq)) in out.chunks_mut(self.stride).zip(starts) {
            for i in 0..n {
                lane[i] = q.get(i).map_or(0.0, |&v| v as f32);
                lane[n + i] = dq.get(i).map_or(0.0, |&v| v as f32);
                lane[4 * n + i] = -1.0; // no settling time yet
                lane[5 * n + i] = 1.0; // above the threshold
            }
            lane[6 * n] = 1.0; // alive
        }
        out
    }

    /// The trajectories' ends, from the state buffer after the last dispatch.
    pub fn outcomes(&self, state: &[f32]) -> Vec<LaneOutcome> {
        let (n, joints) = (self.dof, self.joints);
        state
            .chunks(self.stride)
            .map(|lane| {
                let code = lane[6 * n + 2] as u32;
                let step = lane[6 * n + 1] as u64;
                let failure = (lane[6 * n] == 0.0).then(|| failure_of(code, step, self.step_s));
                LaneOutcome {
                    q: lane[..joints].iter().map(|&v| f64::from(v)).collect(),
                    dq: lane[n..n + joints].iter().map(|&v| f64::from(v)).collect(),
                    settling_s: lane[4 * n..4 * n + joints]
                        .iter()
                        // The f32's shortest decimal, not its binary expansion in f64:
                        // 4.4829, not 4.4828996658325195.
                        .map(|&t| (t >= 0.0).then(|| t.to_string().parse().unwrap_or(f64::from(t))))
                        .collect(),
                    failure,
                }
            })
            .collect()
    }
}

/// Failure codes: `kind * 16 + joint` (joint from 1; 0 for a singular inertia).
const SINGULAR: u32 = 1;
const TORQUE: u32 = 2;
const ACCELERATION: u32 = 3;
const POSITION: u32 = 4;
const VELOCITY: u32 = 5;

fn failure_of(code: u32, step: u64, h: f64) -> LaneFailure {
    let joint = (code % 16) as usize;
    let quantity = match code / 16 {
        SINGULAR => "singular inertia",
        TORQUE => "torque",
        ACCELERATION => "acceleration",
        POSITION => "position",
        VELOCITY => "velocity",
        _ => "unknown",
    };
    // The state checks are at the step's end, the evaluations at its start.
    let t_s = if code / 16 >= POSITION {
        (step + 1) as f64 * h
    } else {
        step as f64 * h
    };
    LaneFailure {
        t_s,
        step,
        joint: (joint > 0).then_some(joint),
        quantity,
    }
}

impl Batch {
    /// The map's GPU form for this scenario.
    ///
    /// # Errors
    /// What has no GPU form: a law that calls an unnamed function, the fast numerics (the
    /// GPU has its own), a horizon whose reference does not fit the kernel's buffer, a
    /// `[disturbance]`. A `[plant]` that differs from the model has one: its terms are traced
    /// beside the model's.
    pub fn gpu_kernel(&self) -> Result<GpuKernel, String> {
        match &self.inner {
            AnyEngine::Planar2(e) => e.gpu_kernel(),
            AnyEngine::Cicese2(e) => e.gpu_kernel(),
            AnyEngine::Buap3(e) => e.gpu_kernel(),
            AnyEngine::Tree(e) => e.lanes.gpu_kernel(),
        }
    }
}

/// WGSL names of the stage function's inputs: `q`, `dq`, `z`, the reference `r.q`, `r.dq`,
/// `r.ddq`, the held command, and the time.
fn input_name(k: u32, n: u32) -> String {
    if k == TIME_INPUT {
        return "t".into();
    }
    let (group, i) = (k / n, k % n);
    let array = ["q", "dq", "z", "r.q", "r.dq", "r.ddq", "held"][group as usize];
    format!("{array}[{i}]")
}

/// `M x = b` for 2 or 3 joints over the tracer, as [`super::kernels::solve_spd`]'s exact
/// form; the condition holds where `M` is not singular.
fn solve<const N: usize>(m: &Jm<Sym, N>, b: &[Sym; N]) -> ([Sym; N], crate::wgsl::SymCond) {
    let mut x = [Sym::zero(); N];
    if N == 2 {
        let det = m[0][0] * m[1][1] - m[1][0] * m[0][1];
        x[0] = (m[1][1] * b[0] - m[1][0] * b[1]) / det;
        x[1] = (m[0][0] * b[1] - m[0][1] * b[0]) / det;
        // Finite and positive (NaN compares false).
        (
            x,
            det.gt(Sym::zero()).and(det.lt(Sym::splat(f64::INFINITY))),
        )
    } else {
        let (m11, m12, m13) = (m[0][0], m[1][0], m[2][0]);
        let (m21, m22, m23) = (m[0][1], m[1][1], m[2][1]);
        let (m31, m32, m33) = (m[0][2], m[1][2], m[2][2]);
        let a = m22 * m33 - m32 * m23;
        let bm = m21 * m33 - m31 * m23;
        let c = m21 * m32 - m31 * m22;
        let det = m11 * a - m12 * bm + m13 * c;
        let inv = [
            [a, m13 * m32 - m33 * m12, m12 * m23 - m22 * m13],
            [-bm, m11 * m33 - m31 * m13, m13 * m21 - m23 * m11],
            [c, m12 * m31 - m32 * m11, m11 * m22 - m21 * m12],
        ];
        for r in 0..3 {
            x[r] = ((inv[r][0] / det) * b[0] + (inv[r][1] / det) * b[1]) + (inv[r][2] / det) * b[2];
        }
        // Not ±0. (A NaN determinant counts as singular here, where the CPU engine goes on
        // and fails on the acceleration: the same class, diverged.)
        (x, det.lt(Sym::zero()).or(det.gt(Sym::zero())))
    }
}

impl<R: LaneRobot<N>, const N: usize> Engine<R, N> {
    /// The stage over the tracer: `(cmd, q̈, ż, M regular)` at the inputs of [`input_name`];
    /// `held`: the command is the held one (sampled control).
    fn traced_stage(&self, held: bool) -> ([Sym; N], [Sym; N], [Sym; N], crate::wgsl::SymCond) {
        let n = N as u32;
        let group = |g: u32| -> [Sym; N] { core::array::from_fn(|i| Sym::input(g * n + i as u32)) };
        let (q, dq, z) = (group(0), group(1), group(2));
        let (rq, rdq, rddq, held_cmd) = (group(3), group(4), group(5), group(6));
        let trig = LaneTrig {
            sin_cos: |x: Sym| (x.fun(Fun::Sin), x.fun(Fun::Cos)),
            fast: false,
        };
        let angles = trig.angles(&q, &R::READS);
        // One stage function for all four: a tree's lean terms where the law does not read
        // `C` (the CPU takes them in the later three; the first differs by rounding only).
        let lean = R::TREE && !self.controller.reads_coriolis();
        let d = self.robot.lane_dynamics(&q, &dq, &angles, &trig, lean);
        let friction: [Sym; N] = core::array::from_fn(|i| Sym::splat(self.friction[i]));
        let input = LawInput {
            t_s: Sym::TIME,
            q: &q,
            dq: &dq,
            rq: &rq,
            rdq: &rdq,
            rddq: &rddq,
            z: &z,
            inertia: &d.inertia,
            coriolis: &d.coriolis,
            gravity: &d.gravity,
            friction: (!self.frictionless).then_some(&friction),
        };
        let cmd = if held {
            held_cmd
        } else {
            self.controller.torque(&input)
        };
        let dz = if self.stateful {
            self.controller.state_rate(&input)
        } else {
            [Sym::zero(); N]
        };
        let joints = self.robot.joints();
        let tau: [Sym; N] = core::array::from_fn(|i| match &self.limit {
            _ if i >= joints => Sym::zero(),
            None => cmd[i],
            Some(l) => cmd[i].clamp(Sym::splat(-l[i]), Sym::splat(l[i])),
        });
        // The simulated arm's terms: the plant's own where `[plant]` differs from the model
        // (the CPU engine's `Stage::evaluate`).
        let plant = self
            .plant
            .as_ref()
            .map(|p| p.lane_dynamics(&q, &dq, &angles, &trig, false));
        let p = plant.as_ref().unwrap_or(&d);
        let vp = &p.velocity_product;
        let rhs: [Sym; N] =
            core::array::from_fn(|i| ((tau[i] - vp[i]) - p.gravity[i]) - friction[i] * dq[i]);
        let (ddq, regular) = if R::TREE {
            crate::robot::tree_solve(&p.inertia, &rhs, joints)
        } else {
            solve(&p.inertia, &rhs)
        };
        (cmd, ddq, dz, regular)
    }

    /// One traced WGSL function: `stage` (the rates) or `command` (the law's torque only).
    fn stage_fn(&self, name: &str, held: bool, command_only: bool) -> Result<String, String> {
        let trace = Trace::open()?;
        let (cmd, ddq, dz, regular) = self.traced_stage(held);
        let mut outs = Vec::new();
        for i in 0..N {
            outs.push((format!("o.cmd[{i}]"), cmd[i]));
            if !command_only {
                outs.push((format!("o.ddq[{i}]"), ddq[i]));
                outs.push((format!("o.dz[{i}]"), dz[i]));
            }
        }
        let conds = if command_only {
            vec![]
        } else {
            vec![("o.ok".to_string(), regular)]
        };
        let n = N as u32;
        let body = trace.finish(&outs, &conds, &|k| input_name(k, n), "    ")?;
        Ok(format!(
            "fn {name}(q: Joints, dq: Joints, z: Joints, r: Ref, held: Joints, t: f32) -> Rates {{\n    var o: Rates;\n{body}    return o;\n}}\n"
        ))
    }

    fn gpu_kernel(&self) -> Result<GpuKernel, String> {
        if self.disturbance.is_some() {
            return Err(
                "a [disturbance] (its GPU form is not written: the CPU engine runs it)".into(),
            );
        }
        let samples = 2 * self.total_steps + 1;
        if samples > MAX_REFERENCE_SAMPLES {
            return Err(format!(
                "a horizon of {} steps (the GPU's reference buffer holds {})",
                self.total_steps,
                MAX_REFERENCE_SAMPLES / 2
            ));
        }
        let sampled = self.period > 0;
        let stage = self.stage_fn("stage", sampled, false)?;
        let command = if sampled {
            self.stage_fn("command", false, true)?
        } else {
            String::new()
        };
        let (reference, constant) = self.reference_samples(samples);
        let n = N;
        let h = self.step_s;
        let header = format!(
            "const N: u32 = {n}u;\nconst STRIDE: u32 = {stride}u;\nconst TOTAL: u32 = {total}u;\n\
             const H: f32 = {h_lit};\nconst HALF: f32 = {half};\nconst W: f32 = {w};\n\
             const PERIOD: u32 = {period}u;\nconst SETTLE: f32 = {settle};\n\
             const MAX_Q: f32 = {max_q};\nconst MAX_V: f32 = {max_v};\n\
             const REF_CONSTANT: bool = {constant};\nconst STATEFUL: bool = {stateful};\n",
            stride = 6 * n + 3,
            total = self.total_steps,
            h_lit = literal(h),
            half = literal(0.5 * h),
            w = literal(h / 6.0),
            period = self.period,
            settle = literal(self.settle_rad),
            max_q = literal(self.bounds.max_angle_rad),
            max_v = literal(self.bounds.max_speed_rad_s),
            stateful = self.stateful,
        );
        let call_command = if sampled {
            "if (step % PERIOD == 0u) { held = command(q, dq, z, r0, held, t).cmd; }"
        } else {
            ""
        };
        let wgsl = format!(
            "{header}{PRELUDE}{TEMPLATE_TYPES}{stage}{command}{}",
            TEMPLATE_MAIN.replace("/*COMMAND*/", call_command)
        );
        Ok(GpuKernel {
            wgsl,
            dof: N,
            joints: self.robot.joints(),
            total_steps: self.total_steps,
            stride: 6 * N + 3,
            reference,
            step_s: h,
        })
    }

    /// The reference at every half step, and whether it is constant (then one sample).
    fn reference_samples(&self, samples: u64) -> (Vec<f32>, bool) {
        let at = |k: u64| {
            let s = self.reference.sample(k as f64 * 0.5 * self.step_s);
            let mut v = Vec::with_capacity(3 * N);
            v.extend(s.q.iter().map(|&x| x as f32));
            v.extend(s.dq.iter().map(|&x| x as f32));
            v.extend(s.ddq.iter().map(|&x| x as f32));
            v
        };
        let first = at(0);
        let mut all = Vec::with_capacity(samples as usize * 3 * N);
        let mut constant = true;
        for k in 0..samples {
            let s = at(k);
            constant &= s == first;
            all.extend(s);
        }
        if constant {
            (first, true)
        } else {
            (all, false)
        }
    }
}

/// The shader's types and reference access.
const TEMPLATE_TYPES: &str = r"
alias Joints = array<f32, N>;
struct Ref { q: Joints, dq: Joints, ddq: Joints }
struct Rates { cmd: Joints, ddq: Joints, dz: Joints, ok: bool }
struct Params { step0: u32, steps: u32, count: u32, pad: u32 }

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> refs: array<f32>;
@group(0) @binding(2) var<storage, read_write> lanes: array<f32>;

fn ref_at(k: u32) -> Ref {
    let b = select(k, 0u, REF_CONSTANT) * 3u * N;
    var r: Ref;
    for (var i = 0u; i < N; i++) {
        r.q[i] = refs[b + i];
        r.dq[i] = refs[b + N + i];
        r.ddq[i] = refs[b + 2u * N + i];
    }
    return r;
}

fn axpy(x_in: Joints, k_in: Joints, h: f32) -> Joints {
    var x = x_in; var k = k_in;
    var o: Joints;
    for (var i = 0u; i < N; i++) { o[i] = x[i] + k[i] * h; }
    return o;
}
";

/// The lane loop: `params.steps` steps from `params.step0` for every trajectory, its state
/// kept in `lanes` between dispatches.
const TEMPLATE_MAIN: &str = r"
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let lane = gid.x;
    if (lane >= params.count) { return; }
    let base = lane * STRIDE;
    if (lanes[base + 6u * N] == 0.0f) { return; }
    var q: Joints; var dq: Joints; var z: Joints; var held: Joints;
    var cand: Joints; var above: Joints;
    for (var i = 0u; i < N; i++) {
        q[i] = lanes[base + i];
        dq[i] = lanes[base + N + i];
        z[i] = lanes[base + 2u * N + i];
        held[i] = lanes[base + 3u * N + i];
        cand[i] = lanes[base + 4u * N + i];
        above[i] = lanes[base + 5u * N + i];
    }
    let end = min(params.step0 + params.steps, TOTAL);
    var code = 0u;
    var failed_at = 0u;
    for (var step = params.step0; step < end; step++) {
        let t = f32(step) * H;
        var r0 = ref_at(2u * step);
        let rh = ref_at(2u * step + 1u);
        let r1 = ref_at(2u * step + 2u);
        /*COMMAND*/
        var k1 = stage(q, dq, z, r0, held, t);
        if (!k1.ok) { code = 16u; }
        for (var i = 0u; i < N; i++) {
            if (code == 0u && !finite_f32(k1.cmd[i])) { code = 32u + i + 1u; }
            if (code == 0u && !finite_f32(k1.ddq[i])) { code = 48u + i + 1u; }
        }
        let q2 = axpy(q, dq, HALF);
        var dq2 = axpy(dq, k1.ddq, HALF);
        var z2 = z;
        if (STATEFUL) { z2 = axpy(z, k1.dz, HALF); }
        var k2 = stage(q2, dq2, z2, rh, held, t + HALF);
        if (code == 0u && !k2.ok) { code = 16u; }
        let q3 = axpy(q, dq2, HALF);
        var dq3 = axpy(dq, k2.ddq, HALF);
        var z3 = z;
        if (STATEFUL) { z3 = axpy(z, k2.dz, HALF); }
        var k3 = stage(q3, dq3, z3, rh, held, t + HALF);
        if (code == 0u && !k3.ok) { code = 16u; }
        let q4 = axpy(q, dq3, H);
        var dq4 = axpy(dq, k3.ddq, H);
        var z4 = z;
        if (STATEFUL) { z4 = axpy(z, k3.dz, H); }
        var k4 = stage(q4, dq4, z4, r1, held, t + H);
        if (code == 0u && !k4.ok) { code = 16u; }
        var nq: Joints; var nv: Joints; var nz: Joints;
        for (var i = 0u; i < N; i++) {
            nq[i] = q[i] + (dq[i] + (dq2[i] + dq3[i]) * 2.0f + dq4[i]) * W;
            nv[i] = dq[i] + (k1.ddq[i] + (k2.ddq[i] + k3.ddq[i]) * 2.0f + k4.ddq[i]) * W;
            nz[i] = z[i] + (k1.dz[i] + (k2.dz[i] + k3.dz[i]) * 2.0f + k4.dz[i]) * W;
        }
        // The settling metric of the row at t.
        for (var i = 0u; i < N; i++) {
            let over = abs(q[i] - r0.q[i]) > SETTLE;
            if (over) { cand[i] = -1.0f; } else if (above[i] != 0.0f) { cand[i] = t; }
            above[i] = select(0.0f, 1.0f, over);
        }
        for (var i = 0u; i < N; i++) {
            let bad_q = !(finite_f32(nq[i]) && abs(nq[i]) <= MAX_Q);
            let bad_v = !(finite_f32(nv[i]) && abs(nv[i]) <= MAX_V);
            if (code == 0u && bad_q) { code = 64u + i + 1u; }
            if (code == 0u && bad_v) { code = 80u + i + 1u; }
        }
        if (code != 0u) { failed_at = step; break; }
        q = nq; dq = nv;
        if (STATEFUL) { z = nz; }
    }
    if (code == 0u && end == TOTAL && params.step0 < TOTAL) {
        // The final row's metrics.
        var rq = ref_at(2u * TOTAL).q;
        for (var i = 0u; i < N; i++) {
            let over = abs(q[i] - rq[i]) > SETTLE;
            if (over) { cand[i] = -1.0f; } else if (above[i] != 0.0f) { cand[i] = f32(TOTAL) * H; }
            above[i] = select(0.0f, 1.0f, over);
        }
    }
    for (var i = 0u; i < N; i++) {
        lanes[base + i] = q[i];
        lanes[base + N + i] = dq[i];
        lanes[base + 2u * N + i] = z[i];
        lanes[base + 3u * N + i] = held[i];
        lanes[base + 4u * N + i] = cand[i];
        lanes[base + 5u * N + i] = above[i];
    }
    if (code != 0u) {
        lanes[base + 6u * N] = 0.0f;
        lanes[base + 6u * N + 1u] = f32(failed_at);
        lanes[base + 6u * N + 2u] = f32(code);
    }
}
";
