//! The user's own law (#29, in progress): a torque written as text in the law language
//! ([`crate::expr`]), compiled once, evaluated over the number type as the built-in laws are
//! (`f64` in the scalar engine, lane groups in the batch engine), with no name lookup at
//! run time.
//!
//! The text reads `t`; `q`, `dq`; the reference `qr`, `dqr`, `ddqr`; `e = q − qr`,
//! `de = dq − dqr`; `M`, `C` (the matrix `C(q, q̇)`), `g`, `h = C·dq + g`; `B` (the model's
//! viscous friction, one value a joint); `tau_max` (the motor limits); `n` (joints); and the
//! declared parameters (a scalar, or one value a joint). Its value is the torque, one entry
//! a joint.
//!
//! A Lyapunov candidate `V` may be written too; its `V̇` along the actual closed loop is
//! computed by forward-mode differentiation through the same program ([`Program::eval_dual`]):
//! each input enters with its time derivative (`q̇`, `q̈`, `Ṁ`, the reference's rates, 1 for
//! `t`). `V` may not read `C`, `g` or `h`, whose rates are not computed, and `ddqr` enters
//! with rate 0 (exact for set points and ramps).
//!
//! Not yet in the registry: the scenario's `kind = "custom"` and the app's editor come next.

use std::sync::Arc;

use super::{Build, ControlInput, ControlLaw, LawInput, LawSpec, Lyapunov};
use crate::error::ConfigError;
use crate::expr::{Dual, ExprError, Program, Shape, Symbols};
use crate::linalg::Vector;
use crate::params::{DefaultRule as D, ParamSpec, ParamValue, Range, Shape as Kind};
use crate::real::Real;

const PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "tau",
        "",
        Kind::Text,
        Range::closed(0.0, 0.0),
        D::Unset,
        "the torque, one entry a joint, in the law language (e.g. \"-kp*e - kv*de + g\"); \
         parameters declared under [controller.param.NAME] (value, min, max, unit)",
    ),
    ParamSpec::new(
        "v",
        "",
        Kind::Text,
        Range::closed(0.0, 0.0),
        D::Unset,
        "optional Lyapunov candidate V, a scalar (e.g. \"0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)\"); \
         its dV/dt along the run is computed by forward-mode differentiation",
    ),
];

/// A law written as text in the registry.
pub(super) const SPEC: LawSpec = LawSpec {
    key: "custom",
    label: "Your own law (written as text)",
    params: PARAMS,
    surface_slope: None,
    alternatives: None,
};

/// A law written as text to start from: PD + gravity with its energy function (what the
/// app switches to when "your own law" is picked).
pub fn custom_starter() -> super::ControllerConfig {
    let param = |value: f64, max: f64, unit: &str| super::UserParam {
        value: ParamValue::Number(value),
        min: Some(0.0),
        max: Some(max),
        unit: Some(unit.to_string()),
    };
    let mut c = super::ControllerConfig::new(super::ControllerKind::Custom)
        .with("tau", "-kp*e - kv*de + g")
        .with("v", "0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)");
    c.param.insert("kp".into(), param(10.0, 1000.0, "N·m/rad"));
    c.param.insert("kv".into(), param(2.0, 100.0, "N·m·s/rad"));
    c
}

/// `controller.KEY`'s error for a text's error.
fn text_error(key: &str, e: ExprError) -> ConfigError {
    ConfigError::Invalid {
        key: format!("controller.{key}"),
        message: e.to_string(),
    }
}

impl<const N: usize> CustomLaw<N> {
    pub(super) fn build(b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
        let n = b.joints;
        let tau = b.reader.text("tau")?.ok_or_else(|| ConfigError::Invalid {
            key: "controller.tau".into(),
            message: "kind = \"custom\" needs its torque as text: tau = \"-kp*e - kv*de + g\" \
                      (one entry a joint)"
                .into(),
        })?;
        let mut params = Vec::new();
        for (name, p) in b.declared {
            let key = format!("controller.param.{name}");
            let invalid = |message: String| ConfigError::Invalid {
                key: key.clone(),
                message,
            };
            let values = match &p.value {
                ParamValue::Number(v) => vec![*v],
                ParamValue::List(v) if v.len() == 1 || v.len() == n => v.clone(),
                ParamValue::List(v) => {
                    return Err(invalid(format!(
                        "{} values: give one, or one a joint ({n})",
                        v.len()
                    )))
                }
                _ => return Err(invalid("value is a number or a list of numbers".into())),
            };
            let (lo, hi) = (
                p.min.unwrap_or(f64::NEG_INFINITY),
                p.max.unwrap_or(f64::INFINITY),
            );
            if lo > hi {
                return Err(invalid(format!("min = {lo} is above max = {hi}")));
            }
            if let Some(v) = values
                .iter()
                .find(|v| !v.is_finite() || **v < lo || **v > hi)
            {
                return Err(invalid(format!("{v} is outside [{lo}, {hi}]")));
            }
            params.push((name.clone(), values));
        }
        let limits: Vec<f64> = b.torque_limits.iter().take(n).copied().collect();
        let law = Self::new(tau, &params, n, &limits).map_err(|e| text_error("tau", e))?;
        match b.reader.text("v")? {
            Some(v) => law.with_lyapunov(v).map_err(|e| text_error("v", e)),
            None => Ok(law),
        }
    }
}

/// Where the inputs a compiled text reads live in its scratch space (`None`: not read, not
/// written).
#[derive(Clone, Debug, PartialEq)]
struct Layout {
    t: Option<usize>,
    n: Option<usize>,
    q: Option<usize>,
    dq: Option<usize>,
    qr: Option<usize>,
    dqr: Option<usize>,
    ddqr: Option<usize>,
    e: Option<usize>,
    de: Option<usize>,
    m: Option<usize>,
    c: Option<usize>,
    g: Option<usize>,
    h: Option<usize>,
    b: Option<usize>,
    tau_max: Option<usize>,
}

/// A torque law written by the user.
#[derive(Clone, Debug, PartialEq)]
pub struct CustomLaw<const N: usize> {
    tau: Arc<Program>,
    layout: Layout,
    /// `V` and where its inputs live.
    lyapunov: Option<(Arc<Program>, Layout)>,
    /// The parameters as declared (name, values).
    declared: Vec<(String, Vec<f64>)>,
    /// Each read parameter's value by slot (a list's entries one a slot).
    params: Vec<(usize, f64)>,
    joints: usize,
    tau_max: Vec<f64>,
}

/// The names a law's text reads for an arm of `n` joints, and its parameters.
fn symbols(n: usize, params: &[(String, Vec<f64>)]) -> Symbols {
    let (s, v, m) = (Shape::Scalar, Shape::Vector(n), Shape::Matrix(n));
    let mut out = Symbols::new()
        .with("t", s)
        .with("n", s)
        .with("q", v)
        .with("dq", v)
        .with("qr", v)
        .with("dqr", v)
        .with("ddqr", v)
        .with("e", v)
        .with("de", v)
        .with("M", m)
        .with("C", m)
        .with("g", v)
        .with("h", v)
        .with("B", v)
        .with("tau_max", v);
    for (name, values) in params {
        out = out.with(name, if values.len() == 1 { s } else { v });
    }
    out
}

fn whole_text_error(message: String) -> ExprError {
    ExprError {
        line: 1,
        column: 1,
        message,
    }
}

impl<const N: usize> CustomLaw<N> {
    /// Compiles `tau` for an arm of `joints ≤ N` joints with motor limits `tau_max` and the
    /// parameters `params` (name, one value or one a joint).
    ///
    /// # Errors
    /// The text's error (line, column, what is wrong), a parameter of the wrong length, or a
    /// value that is not one torque a joint.
    pub fn new(
        tau: &str,
        params: &[(String, Vec<f64>)],
        joints: usize,
        tau_max: &[f64],
    ) -> Result<Self, ExprError> {
        assert!(
            joints <= N && tau_max.len() == joints,
            "an arm of {joints} joints"
        );
        for (name, values) in params {
            if values.len() != 1 && values.len() != joints {
                return Err(whole_text_error(format!(
                    "parameter `{name}` has {} values: give one, or one a joint ({joints})",
                    values.len()
                )));
            }
        }
        let program = Program::compile(tau, &symbols(joints, params))?;
        if program.shape() != Shape::Vector(joints) {
            return Err(whole_text_error(format!(
                "the torque is one value a joint, a {joints}-vector; this text gives {}",
                match program.shape() {
                    Shape::Scalar => "a scalar (write it per joint, e.g. `[x, x]`)".to_string(),
                    Shape::Vector(k) => format!("a {k}-vector"),
                    Shape::Matrix(k) => format!("a {k}×{k} matrix"),
                }
            )));
        }
        let layout = layout_of(&program);
        let declared = params.to_vec();
        let params = params
            .iter()
            .filter_map(|(name, values)| Some((program.input(name)?, values)))
            .flat_map(|(at, values)| values.iter().enumerate().map(move |(k, v)| (at + k, *v)))
            .collect();
        Ok(Self {
            tau: Arc::new(program),
            layout,
            lyapunov: None,
            declared,
            params,
            joints,
            tau_max: tau_max.to_vec(),
        })
    }

    /// The same law with the Lyapunov candidate `v` (a scalar text).
    ///
    /// # Errors
    /// The text's error, a value that is not a scalar, or a read of `C`, `g` or `h`.
    pub fn with_lyapunov(mut self, v: &str) -> Result<Self, ExprError> {
        let program = Program::compile(v, &symbols(self.joints, &self.declared))?;
        if program.shape() != Shape::Scalar {
            return Err(whole_text_error(
                "V is one number (a scalar): this text gives a vector or a matrix".into(),
            ));
        }
        if let Some(name) = ["C", "g", "h"].into_iter().find(|n| program.reads(n)) {
            return Err(whole_text_error(format!(
                "V reads `{name}`: V may read t, q, dq, qr, dqr, ddqr, e, de, M, tau_max, n and \
                 the parameters (the rates of C, g and h along the run are not computed)"
            )));
        }
        let layout = layout_of(&program);
        self.lyapunov = Some((Arc::new(program), layout));
        Ok(self)
    }

    /// The inputs of `V` at `x`, each with its time derivative along the closed loop of
    /// acceleration `ddq`.
    fn write_duals(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>, l: &Layout, s: &mut [Dual]) {
        let n = self.joints;
        let r = x.reference;
        put(s, l.t, 1, |_| Dual::new(x.t_s, 1.0));
        put(s, l.n, 1, |_| Dual::new(n as f64, 0.0));
        put(s, l.q, n, |i| Dual::new(x.q[i], x.dq[i]));
        put(s, l.dq, n, |i| Dual::new(x.dq[i], ddq[i]));
        put(s, l.qr, n, |i| Dual::new(r.q[i], r.dq[i]));
        put(s, l.dqr, n, |i| Dual::new(r.dq[i], r.ddq[i]));
        put(s, l.ddqr, n, |i| Dual::new(r.ddq[i], 0.0));
        put(s, l.e, n, |i| Dual::new(x.q[i] - r.q[i], x.dq[i] - r.dq[i]));
        put(s, l.de, n, |i| {
            Dual::new(x.dq[i] - r.dq[i], ddq[i] - r.ddq[i])
        });
        put(s, l.tau_max, n, |i| Dual::new(self.tau_max[i], 0.0));
        put(s, l.b, n, |i| {
            Dual::new(x.friction.map_or(0.0, |b| b[i]), 0.0)
        });
        if l.m.is_some() {
            let mdot = x.inertia_rate();
            put(s, l.m, n * n, |k| {
                let (col, row) = (k / n, k % n);
                Dual::new(x.dynamics.inertia[(row, col)], mdot[(row, col)])
            });
        }
        for (name, values) in &self.declared {
            if let Some(at) = self.lyapunov.as_ref().and_then(|(p, _)| p.input(name)) {
                for (k, v) in values.iter().enumerate() {
                    s[at + k] = Dual::new(*v, 0.0);
                }
            }
        }
    }
}

/// Where the standard inputs `program` reads live in its scratch space.
fn layout_of(program: &Program) -> Layout {
    let at = |name: &str| {
        program
            .reads(name)
            .then(|| program.input(name).expect("an input of the symbols"))
    };
    Layout {
        t: at("t"),
        n: at("n"),
        q: at("q"),
        dq: at("dq"),
        qr: at("qr"),
        dqr: at("dqr"),
        ddqr: at("ddqr"),
        e: at("e"),
        de: at("de"),
        m: at("M"),
        c: at("C"),
        g: at("g"),
        h: at("h"),
        b: at("B"),
        tau_max: at("tau_max"),
    }
}

/// Writes `n` values `f(i)` from slot `at`, when the text reads them.
#[inline(always)]
fn put<T: Copy>(s: &mut [T], at: Option<usize>, n: usize, f: impl Fn(usize) -> T) {
    if let Some(at) = at {
        for (i, slot) in s[at..at + n].iter_mut().enumerate() {
            *slot = f(i);
        }
    }
}

impl<const N: usize> CustomLaw<N> {
    /// Writes the inputs the torque text reads at `x` into `s`.
    #[inline]
    fn write_inputs<T: Real>(&self, x: &LawInput<'_, T, N>, s: &mut [T]) {
        let (l, n) = (&self.layout, self.joints);
        put(s, l.t, 1, |_| T::splat(x.t_s));
        put(s, l.n, 1, |_| T::splat(n as f64));
        // h = C·dq + g over the arm's joints, in the order of `real::mat_vec`.
        put(s, l.h, n, |r| {
            let mut y = x.coriolis[0][r] * x.dq[0];
            for c in 1..n {
                y = y + x.coriolis[c][r] * x.dq[c];
            }
            y + x.gravity[r]
        });
        put(s, l.q, n, |i| x.q[i]);
        put(s, l.dq, n, |i| x.dq[i]);
        put(s, l.qr, n, |i| x.rq[i]);
        put(s, l.dqr, n, |i| x.rdq[i]);
        put(s, l.ddqr, n, |i| x.rddq[i]);
        put(s, l.e, n, |i| x.q[i] - x.rq[i]);
        put(s, l.de, n, |i| x.dq[i] - x.rdq[i]);
        put(s, l.g, n, |i| x.gravity[i]);
        put(s, l.tau_max, n, |i| T::splat(self.tau_max[i]));
        put(s, l.b, n, |i| x.friction.map_or(T::zero(), |b| b[i]));
        // Column-major, the arm's n × n block.
        for (at, m) in [(l.m, x.inertia), (l.c, x.coriolis)] {
            if let Some(at) = at {
                for (c, col) in m.iter().take(n).enumerate() {
                    s[at + c * n..at + c * n + n].copy_from_slice(&col[..n]);
                }
            }
        }
        for &(at, v) in &self.params {
            s[at] = T::splat(v);
        }
    }
}

impl<const N: usize> ControlLaw<N> for CustomLaw<N> {
    /// Where the torque text names `C` or `h = C q̇ + g`.
    fn reads_coriolis(&self) -> bool {
        self.layout.c.is_some() || self.layout.h.is_some()
    }

    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        T::with_scratch(self.tau.slots(), |s| {
            self.write_inputs(x, s);
            let tau = self.tau.eval(s);
            let mut out = [T::zero(); N];
            // Entry by entry: a slice copy of a few numbers is a call to memcpy.
            for (o, t) in out.iter_mut().zip(tau) {
                *o = *t;
            }
            out
        })
    }

    fn explain_fault(&self, x: &ControlInput<'_, N>) -> Option<String> {
        let input = x.law();
        let mut s = vec![0.0; self.tau.slots()];
        self.write_inputs(&input, &mut s);
        self.tau.first_non_finite(&mut s)
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        let (program, layout) = self.lyapunov.as_ref()?;
        let mut s = vec![Dual::new(0.0, 0.0); program.slots()];
        self.write_duals(x, ddq, layout, &mut s);
        let v = program.eval_dual(&mut s)[0];
        Some(Lyapunov { v: v.v, vdot: v.d })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::lanes::{F, LANES};
    use crate::control::{ComputedTorque, PdGravity, Sliding, Switch};
    use crate::fmath;
    use crate::real::Jm;

    /// Inputs of a 3-joint arm, different on each of 8 lanes, and lane `l` alone as `f64`.
    struct Inputs {
        lanes: [[F; 3]; 10],
        m: Jm<F, 3>,
        c: Jm<F, 3>,
    }

    fn inputs(seed: f64) -> Inputs {
        let v = |k: usize, l: usize| fmath::sin(seed + 1.3 * k as f64 + 0.7 * l as f64) * 2.0;
        let lanes = core::array::from_fn(|k| {
            core::array::from_fn(|i| F(core::array::from_fn(|l| v(3 * k + i, l))))
        });
        // M symmetric positive definite: diagonal dominant.
        let m = core::array::from_fn(|c| {
            core::array::from_fn(|r| {
                F(core::array::from_fn(|l| {
                    if r == c {
                        3.0 + v(40 + r, l).abs()
                    } else {
                        0.3 * v(50 + r + c, l)
                    }
                }))
            })
        });
        let c = core::array::from_fn(|c| {
            core::array::from_fn(|r| F(core::array::from_fn(|l| v(60 + 3 * c + r, l))))
        });
        Inputs { lanes, m, c }
    }

    fn input<'a, T: Real>(
        x: &'a [[T; 3]; 10],
        m: &'a Jm<T, 3>,
        c: &'a Jm<T, 3>,
    ) -> LawInput<'a, T, 3> {
        LawInput {
            t_s: 0.5,
            q: &x[0],
            dq: &x[1],
            rq: &x[2],
            rdq: &x[3],
            rddq: &x[4],
            z: &x[5],
            inertia: m,
            coriolis: c,
            gravity: &x[6],
            friction: None,
        }
    }

    fn lane<const K: usize>(a: &[F; K], l: usize) -> [f64; K] {
        core::array::from_fn(|i| a[i].0[l])
    }

    /// `law` and `text` give the same torque bit for bit, in `f64` and on lanes.
    fn same<L: ControlLaw<3>>(law: &L, text: &str, params: &[(&str, &[f64])]) {
        let params: Vec<(String, Vec<f64>)> = params
            .iter()
            .map(|(n, v)| (n.to_string(), v.to_vec()))
            .collect();
        let custom = CustomLaw::<3>::new(text, &params, 3, &[10.0, 10.0, 10.0])
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        for seed in [0.1, 0.9, 2.3] {
            let Inputs { lanes: xs, m, c } = inputs(seed);
            let on_lanes = custom.torque(&input(&xs, &m, &c));
            assert_eq!(on_lanes, law.torque(&input(&xs, &m, &c)), "{text}: lanes");
            for l in 0..LANES {
                let x: [[f64; 3]; 10] = core::array::from_fn(|k| lane(&xs[k], l));
                let (ml, cl) = (
                    core::array::from_fn(|k| lane(&m[k], l)),
                    core::array::from_fn(|k| lane(&c[k], l)),
                );
                let want = law.torque(&input(&x, &ml, &cl));
                let got = custom.torque(&input(&x, &ml, &cl));
                assert_eq!(
                    got.map(f64::to_bits),
                    want.map(f64::to_bits),
                    "{text}, lane {l}"
                );
                assert_eq!(got, lane(&on_lanes, l), "{text}: lane {l} against f64");
            }
        }
    }

    #[test]
    fn built_in_laws_written_as_text_give_their_torque_bit_for_bit() {
        let (kp, kv) = ([10.0, 5.0, 2.5], [2.0, 1.0, 0.5]);
        same(
            &PdGravity {
                kp: Vector::<3>::from(kp),
                kv: Vector::<3>::from(kv),
            },
            "-kp*e - kv*de + g",
            &[("kp", &kp), ("kv", &kv)],
        );
        same(
            &ComputedTorque {
                kp: Vector::<3>::from(kp),
                kv: Vector::<3>::from(kv),
            },
            "M*(ddqr - kv*de - kp*e) + C*dq + g",
            &[("kp", &kp), ("kv", &kv)],
        );
        let (lambda, k) = ([1.0, 2.0, 0.5], [3.0, 1.5, 4.0]);
        same(
            &Sliding {
                lambda: Vector::<3>::from(lambda),
                k: Vector::<3>::from(k),
                switch: Switch::Sat { phi: 0.05 },
            },
            "let s = lambda*e + de  # the surface (33)\nM*(ddqr - lambda*de - k*sat(s, phi)) + g + C*dq",
            &[("lambda", &lambda), ("k", &k), ("phi", &[0.05])],
        );
    }

    #[test]
    fn v_dot_of_the_energy_function_is_minus_the_damping_along_pd() {
        use crate::linalg::solve_spd;
        use crate::reference::ReferenceSample;
        use crate::robot::{Planar2, Robot};
        let robot = Planar2::default();
        let params = vec![
            ("kp".to_string(), vec![10.0, 5.0]),
            ("kv".to_string(), vec![2.0]),
        ];
        let law = CustomLaw::<2>::new("-kp*e - kv*de + g", &params, 2, &[100.0, 100.0])
            .and_then(|l| l.with_lyapunov("0.5*dot(dq, M*dq) + 0.5*dot(e, kp*e)"))
            .expect("compiles");
        let mut reference = ReferenceSample::<2>::zeros();
        reference.q = Vector::<2>::new(0.5, 0.2);
        for (q, dq) in [([0.3, -0.5], [1.2, -0.7]), ([-2.0, 1.0], [-0.3, 2.5])] {
            let (q, dq) = (Vector::<2>::from(q), Vector::<2>::from(dq));
            let z = Vector::<2>::zeros();
            let dynamics = robot.dynamics(&q, &dq);
            let x = ControlInput {
                t_s: 1.0,
                q: &q,
                dq: &dq,
                reference: &reference,
                z: &z,
                dynamics: &dynamics,
                friction: None,
                mdot: None,
            };
            let tau = x.torque(&law);
            let rhs = tau - dynamics.coriolis * dq - dynamics.gravity;
            let ddq = solve_spd(&dynamics.inertia, &rhs).expect("solves");
            let l = law.lyapunov(&x, &ddq).expect("V");
            let want = -2.0 * dq.dot(&dq);
            assert!(
                (l.vdot - want).abs() < 1e-9 * want.abs(),
                "{} against {want}",
                l.vdot
            );
            let e = q - reference.q;
            let v = 0.5 * dq.dot(&(dynamics.inertia * dq))
                + 0.5 * (10.0 * e[0] * e[0] + 5.0 * e[1] * e[1]);
            assert!((l.v - v).abs() < 1e-12, "{} against {v}", l.v);
        }
        let base =
            CustomLaw::<2>::new("-kp*e - kv*de + g", &params, 2, &[1.0, 1.0]).expect("compiles");
        for (text, words) in [
            ("dot(g, e)", "V reads `g`"),
            ("dq", "V is one number"),
            ("kpp", "did you mean `kp`?"),
        ] {
            let e = base
                .clone()
                .with_lyapunov(text)
                .expect_err(text)
                .to_string();
            assert!(e.contains(words), "{text}: {e}");
        }
    }

    #[test]
    fn what_the_text_reads_and_gives_is_checked() {
        let err = |text: &str, params: &[(String, Vec<f64>)]| {
            CustomLaw::<3>::new(text, params, 2, &[1.0, 1.0])
                .expect_err(text)
                .to_string()
        };
        assert!(err("kp", &[]).contains("unknown name `kp`"));
        assert!(err("1.5", &[]).contains("this text gives a scalar"));
        assert!(err("M", &[]).contains("a 2×2 matrix"));
        assert!(err("[1, 2, 3]", &[]).contains("a 3-vector"));
        let three = vec![("kp".to_string(), vec![1.0, 2.0, 3.0])];
        assert!(err("kp*e", &three).contains("parameter `kp` has 3 values"));
        let law = CustomLaw::<3>::new("h - C*dq + 0*tau_max + t*[0, 0] + n", &[], 2, &[1.0, 1.0])
            .expect("compiles");
        let Inputs { lanes: xs, m, c } = inputs(0.4);
        let x: [[f64; 3]; 10] = core::array::from_fn(|k| lane(&xs[k], 0));
        let (ml, cl): (Jm<f64, 3>, Jm<f64, 3>) = (
            core::array::from_fn(|k| lane(&m[k], 0)),
            core::array::from_fn(|k| lane(&c[k], 0)),
        );
        let tau = law.torque(&input(&x, &ml, &cl));
        // The arm has 2 joints: the third coordinate is at rest, no torque there.
        assert_eq!(tau[2], 0.0);
        for i in 0..2 {
            assert!((tau[i] - (x[6][i] + 2.0)).abs() < 1e-12, "{tau:?}");
        }
    }
}
