//! Checks: the seeds' claims that are not table cells, each computed by its own small runs.

use super::*;

/// The Table II presets of seed 003.
pub const TABLE2_CASES: [(&str, &str); 5] = [
    ("tau_so", "seed003_table2_tau_so"),
    ("tau_sub", "seed003_table2_tau_sub"),
    ("tau_a", "seed003_table2_tau_a"),
    ("tau_b", "seed003_table2_tau_b"),
    ("tau_c", "seed003_table2_tau_c"),
];

fn session_of(sc: &Scenario) -> Result<Session, String> {
    Session::new(sc).map_err(|e| e.to_string())
}

fn set(sc: &Scenario, key: &str, v: toml::Value) -> Result<Scenario, String> {
    set_key(sc, key, v).map_err(|e| format!("{key}: {e}"))
}

/// The bounded-family law of a seed 003 scenario and the controller's model of its arm, with the
/// scenario's `[robot]` overrides (motor limits, friction, gravity) as a run builds them.
pub fn bounded_law(
    sc: &Scenario,
) -> Result<(crate::control::BoundedFamily<3>, crate::robot::Buap3), String> {
    use crate::robot::Robot as _;
    let robot = crate::session::buap3_model(sc).map_err(|e| e.to_string())?;
    let built = sc
        .controller
        .build::<3>(&robot.torque_limits())
        .map_err(|e| e.to_string())?;
    match built.controller {
        crate::control::Controller::BoundedFamily(law) => Ok((law, robot)),
        _ => Err("not a bounded-family scenario".into()),
    }
}

/// `V̇(0)` of seed 003's strict Lyapunov function (23) for one Table II case.
#[derive(Clone, Debug, PartialEq)]
pub struct VdotAtRest {
    pub label: &'static str,
    /// With saturation at ε0 = 0, at ε0 = half the upper end of (29); then without saturation.
    pub vdot: [f64; 4],
    /// The upper end of the interval (29) at the start.
    pub epsilon0_upper: f64,
}

/// `V̇(0)` for every Table II case (see [`VdotAtRest`]).
///
/// # Errors
/// A preset that fails to load.
pub fn strict_vdot_at_rest() -> Result<Vec<VdotAtRest>, String> {
    let mut out = Vec::new();
    for (label, preset) in TABLE2_CASES {
        let base = Run::plain(preset).scenario()?;
        let (law, robot) = bounded_law(&base)?;
        let bound = law.strict_bound(&robot);
        let s0 = session_of(&base)?.sample().map_err(|e| e.to_string())?;
        let qt = crate::linalg::Vector::<3>::from_fn(|i, _| s0.q_ref[i] - s0.q[i]);
        let dq = crate::linalg::Vector::<3>::from_fn(|i, _| s0.dq[i]);
        let eps_max = law.epsilon0_upper(&bound, &qt, &dq);
        let mut vdot = [0.0; 4];
        let mut k = 0;
        for limit in [None, Some(toml::Value::Array(Vec::new()))] {
            for eps in [0.0, 0.5 * eps_max] {
                let mut sc = set(&base, "controller.epsilon0", toml::Value::Float(eps))?;
                if let Some(l) = &limit {
                    sc = set(&sc, "control.torque_limit_nm", l.clone())?;
                }
                vdot[k] = session_of(&sc)?
                    .sample()
                    .map_err(|e| e.to_string())?
                    .vdot
                    .ok_or("no V")?;
                k += 1;
            }
        }
        out.push(VdotAtRest {
            label,
            vdot,
            epsilon0_upper: eps_max,
        });
    }
    Ok(out)
}

/// Seed 003's strict Lyapunov function (23) at rest: `V̇(0)` for every Table II case, with and
/// without saturation, at `ε0 = 0` and at half the upper end of the interval (29) evaluated
/// at the start; and that interval along the `tau_so` run.
///
/// # Errors
/// A preset that fails to load or run.
pub fn strict_lyapunov_at_rest() -> Result<Finding, String> {
    let mut rows = Vec::new();
    let mut min_vdot = f64::INFINITY;
    for case in strict_vdot_at_rest()? {
        min_vdot = case.vdot.iter().copied().fold(min_vdot, f64::min);
        rows.push(format!(
            "{} {} (eps0 interval (0, {}))",
            case.label,
            range_of(&case.vdot),
            num(case.epsilon0_upper)
        ));
    }
    // The interval along the tau_so run.
    let sc = Run::plain("seed003_table2_tau_so").scenario()?;
    let (law, robot) = bounded_law(&sc)?;
    let bound = law.strict_bound(&robot);
    let mut s = session_of(&sc)?;
    let mut along = Vec::new();
    while !s.finished() {
        s.step_many((40 - s.steps() % 40).min(s.steps_left()))
            .map_err(|e| e.to_string())?;
        if s.steps() % 40 == 0 {
            let x = s.sample().map_err(|e| e.to_string())?;
            let qt = crate::linalg::Vector::<3>::from_fn(|i, _| x.q_ref[i] - x.q[i]);
            let dq = crate::linalg::Vector::<3>::from_fn(|i, _| x.dq[i]);
            along.push(law.epsilon0_upper(&bound, &qt, &dq));
        }
    }
    Ok(Finding {
        topic: STRICT,
        text: format!(
            "V is not decreasing at the start: at rest dV/dt(0) = ρ^Tq'' - eps0/(1+|q~|) f(q~)^T K_p f(q~) > 0, \
             because K_p depends on q~ + dq, so ρ = ∂/∂dq ∫ f(σ)^T K_p(σ, dq) dσ does not vanish at dq = 0, and \
             the bound (27) treats ρ^TM^-1K_p f(q~) as if it did. dV/dt(0) (W) with and without saturation, at eps0 = 0 \
             and at half the upper end of (29): {}. Smallest {}. The interval (29) along the tau_so run: upper \
             end {} (constants: rho_l = {}, kappa = {}, mu = {}, k_c = {}, beta = {}).",
            rows.join("; "),
            num(min_vdot),
            range_of(&along),
            num(bound.rho_l),
            num(bound.kappa),
            num(bound.mu),
            num(bound.k_c),
            num(bound.beta),
        ),
    })
}

/// Seed 000's law (21): the printed reading is the gradient reading at `α/2` (bit-identical
/// runs), and both converge, slowly.
///
/// # Errors
/// A preset that fails to load or run.
pub fn printed_21_is_half_rate() -> Result<Finding, String> {
    let printed = Run::plain("seed000_table45_ctrl21").scenario()?;
    let alpha = match printed.controller.params.get("alpha") {
        Some(crate::params::ParamValue::List(v)) => v.clone(),
        Some(crate::params::ParamValue::Number(x)) => vec![*x; 2],
        _ => return Err("seed000_table45_ctrl21 has no alpha list".into()),
    };
    let half = toml::Value::Array(alpha.iter().map(|a| toml::Value::Float(a / 2.0)).collect());
    let gradient = set(
        &set(
            &printed,
            "controller.variant",
            toml::Value::String("gradient".into()),
        )?,
        "controller.alpha",
        half,
    )?;
    let long = |sc: &Scenario| set(sc, "duration_s", toml::Value::Float(60.0));
    let trace = |sc: Scenario| -> Result<(Vec<f64>, Vec<f64>), String> {
        let mut s = session_of(&sc)?;
        // Every 10 s of simulated time.
        let every = (10.0 / s.step_s()).round() as u64;
        let mut at = Vec::new();
        while !s.finished() {
            s.step_many((every - s.steps() % every).min(s.steps_left()))
                .map_err(|e| e.to_string())?;
            if s.steps() % every == 0 {
                let x = s.sample().map_err(|e| e.to_string())?;
                at.push(x.error().iter().fold(0.0_f64, |m, e| m.max(e.abs())));
            }
        }
        Ok((at, s.sample().map_err(|e| e.to_string())?.q))
    };
    let (p_err, p_end) = trace(long(&printed)?)?;
    let (g_err, g_end) = trace(long(&gradient)?)?;
    let same = p_end == g_end;
    let full = set(
        &printed,
        "controller.variant",
        toml::Value::String("gradient".into()),
    )?;
    let (f_err, _) = trace(long(&full)?)?;
    let show = |v: &[f64]| v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ");
    Ok(Finding {
        topic: LAW21,
        text: format!(
            "The printed (21) is the gradient of half the potential (20): the same law as the gradient reading \
             at alpha/2 (final states over 60 s {}). It does not stall, it runs at half the rate: max |e| (rad) \
             from (30, -60) deg every 10 s up to 60 s is {} for the printed law and {} for the gradient law at \
             the same alpha (the arm's inertia is so small that the error follows de/dt = -feedback(e), so half \
             the feedback takes twice the time); both converge slowly because the feedback \
             tanh(e) ln cosh(e) ≈ e³/2 is cubic near 0.",
            if same { "bit-identical" } else { "differ" },
            show(&p_err),
            show(&f_err),
        ),
    })
    .and_then(|f| {
        if g_err == p_err {
            Ok(f)
        } else {
            Err(format!(
                "printed (21) and gradient at alpha/2 differ: {p_err:?} vs {g_err:?}"
            ))
        }
    })
}

/// Seed 000's printed Coriolis matrix: the free arm's energy drift against the derived one.
///
/// # Errors
/// A preset that fails to load or run.
pub fn printed_coriolis_drift() -> Result<Finding, String> {
    let printed = Run::plain("seed000_printed_coriolis_free").scenario()?;
    let derived = set(
        &printed,
        "robot.coriolis",
        toml::Value::String("derived".into()),
    )?;
    let drift = |sc: &Scenario| -> Result<f64, String> {
        let mut s = session_of(sc)?;
        let v0 = s.sample().map_err(|e| e.to_string())?.v.ok_or("no V")?;
        let mut worst = 0.0_f64;
        while !s.finished() {
            s.step_many((10 - s.steps() % 10).min(s.steps_left()))
                .map_err(|e| e.to_string())?;
            if s.steps() % 10 == 0 {
                let v = s.sample().map_err(|e| e.to_string())?.v.ok_or("no V")?;
                worst = worst.max((v - v0).abs() / v0.abs());
            }
        }
        Ok(worst)
    };
    let (p, d) = (drift(&printed)?, drift(&derived)?);
    Ok(Finding {
        topic: CORIOLIS,
        text: format!(
            "The free arm (no torque, no gravity) must keep its energy. Over 10 s its largest relative energy \
             change is {} with the printed C and {} with the derived one (robot.coriolis = \"printed\" | \
             \"derived\"; preset seed000_printed_coriolis_free).",
            num(p),
            num(d)
        ),
    })
}

/// Reaching time under continuous sign control: `S` rests near `k h` without changing sign.
///
/// # Errors
/// A preset that fails to load or run.
pub fn continuous_reaching() -> Result<Finding, String> {
    let base = set(
        &Run::plain("seed000_table2_sliding_k50").scenario()?,
        "control.period_s",
        toml::Value::Float(0.0),
    )?;
    let fixed = set(
        &base,
        "metrics.reach_tolerance",
        toml::Value::Float(crate::scenario::DEFAULT_REACH_TOLERANCE),
    )?;
    let scaled = session_of(&base)?.run_to_end().map_err(|e| e.to_string())?;
    let fixed = session_of(&fixed)?
        .run_to_end()
        .map_err(|e| e.to_string())?;
    let show = |m: &MetricsReport| {
        m.joints
            .iter()
            .map(|j| j.reaching_s.map_or("never".into(), num))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Ok(Finding {
        topic: REACHING,
        text: format!(
            "With sign(S) inside every RK4 stage (no sampling) S comes to rest within about k h of the surface \
             without changing sign. For k = 50, h = 0.1 ms a fixed tolerance of 1e-3 gives t_r = {}; the default \
             tolerance max(1e-3, 2 k h) gives {} s, against |S(0)|/k = {}, {} s.",
            show(&fixed),
            show(&scaled),
            num((PI + 0.2) / 50.0),
            num((PI - 0.2) / 50.0),
        ),
    })
}

/// A check: computes its finding (with its own runs).
pub type Check = fn() -> Result<Finding, String>;

/// Every check, by the topic of its finding (the app computes them one at a time).
pub const CHECKS: &[(&str, Check)] = &[
    (STRICT, strict_lyapunov_at_rest),
    (LAW21, printed_21_is_half_rate),
    (CORIOLIS, printed_coriolis_drift),
    (REACHING, continuous_reaching),
];
