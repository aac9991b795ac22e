//! The findings: what each table's cells show, one function a table, with the numbers
//! computed from the cells.

use super::*;

/// What the cells show, table by table, with the numbers computed from them.
pub fn findings(cells: &[CellResult]) -> Vec<Finding> {
    let mut out = Vec::new();
    table1_finding(cells, &mut out);
    table2_finding(cells, &mut out);
    table3_finding(cells, &mut out);
    table4_finding(cells, &mut out);
    table5_finding(cells, &mut out);
    l2_finding(cells, &mut out);
    rule30_finding(cells, &mut out);
    out
}

/// Table 1: the integral does not match; T·τ(0)² explains the seed's numbers.
fn table1_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);
    let integral = ratios(of(T1).filter(|c| matches!(c.spec.quantity, Quantity::Effort(_))));
    let held = |law: &str, alphas: &[&str]| {
        ratios(of(T1).filter(|c| {
            matches!(c.spec.quantity, Quantity::HeldStartEffort { .. })
                && c.spec.row.starts_with(law)
                && alphas
                    .iter()
                    .any(|a| c.spec.row.ends_with(&format!("= {a}")))
        }))
    };
    let fits = [
        held("(19)", &["0.29", "2.9", "29"]),
        held("(21)", &["2.9", "29"]),
        held("(23)", &["2.9", "29"]),
    ]
    .concat();
    let misfit21 = held("(21)", &["0.29"]);
    let misfit23 = held("(23)", &["0.29"]);
    out.push(Finding {
        topic: T1,
        text: format!(
            "Brazo's effort integral over the seed's {T} s differs from the printed efforts by factors of \
             {} (seed/Brazo), which vary by orders of magnitude between cells: no units or time-step factor. \
             The printed numbers follow T·τ(0)², the effort of a torque held at its initial value for T = {T} s: \
             seed/(T·τ(0)²) = {} for (19) at every alpha and for (21), (23) at alpha = 2.9 and 29. At alpha = 0.29 \
             that model gives {} for (21) and {} for (23): nothing found explains those two rows.",
            range_of(&integral),
            range_of(&fits),
            range_of(&misfit21),
            range_of(&misfit23),
            T = num(TABLE1_HORIZON_S),
        ),
    });
}

/// Table 2: reaching times follow |S(0)|/k; which rows have their columns swapped.
fn table2_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let mut swapped = Vec::new();
    let mut in_order = Vec::new();
    let mut ties = Vec::new();
    for k in ["1", "3", "10", "50"] {
        let row = format!("k = {k}");
        let (Some(a), Some(b)) = (
            find(cells, T2, &row, "t_r1 (s)"),
            find(cells, T2, &row, "t_r2 (s)"),
        ) else {
            continue;
        };
        let (Some(s1), Some(s2), Some(o1), Some(o2)) =
            (a.seed_value(), b.seed_value(), a.ours, b.ours)
        else {
            continue;
        };
        if s1 == s2 {
            ties.push(format!(
                "k = {k} ({}, {} against Brazo's {}, {})",
                num(s1),
                num(s2),
                num(o1),
                num(o2)
            ));
        } else if (s1 < s2) != (o1 < o2) {
            swapped.push(format!(
                "k = {k} ({}, {} against Brazo's {}, {})",
                num(s1),
                num(s2),
                num(o1),
                num(o2)
            ));
        } else {
            in_order.push(format!(
                "k = {k} ({}, {} against {}, {})",
                num(s1),
                num(s2),
                num(o1),
                num(o2)
            ));
        }
    }
    out.push(Finding {
        topic: T2,
        text: format!(
            "Reaching times follow t_r = |S(0)|/k (36) with |S(0)| = |lambda e(0) + de(0)| = ({}, {}) for \
             e(0) = (-pi, pi), de(0) = -0.2, lambda = 1. The seed's two reaching columns are swapped for {}; in \
             order for {}; tied for {}. The efforts are not reproducible (see Table 1).",
            num(PI + 0.2),
            num(PI - 0.2),
            list_or_none(&swapped),
            list_or_none(&in_order),
            list_or_none(&ties),
        ),
    });
}

/// Table 3: 0.05 rad matches; the caption's 0.05 deg gives longer times.
fn table3_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);
    let t3 = |suffix: &str| {
        ratios(of(T3).filter(move |c| c.spec.column.ends_with(suffix) && c.ours.is_some()))
            .iter()
            .map(|r| 1.0 / r)
            .collect::<Vec<_>>()
    };
    let rad = t3("0.05 rad");
    let deg = t3("0.05 deg");
    let l01 = find(cells, T3, "lambda = 0.1", "t_r2 (s)").and_then(|c| c.ours);
    out.push(Finding {
        topic: T3,
        text: format!(
            "Settling to 0.05 rad gives Brazo/seed = {} of the printed t_1, t_2; settling to the caption's 0.05° \
             ({} rad) gives {}: the times are longer, and the seed's threshold is 0.05 rad, not degrees. \
             For lambda = 0.1 the seed's t_r2 = 0.2 s is not what its reaching law gives: |S2(0)| = 0.1 pi - 0.2 \
             = {}, so t_r2 = {} s (Brazo {}).",
            range_of(&rad),
            num(CAPTION_005_DEG_RAD),
            range_of(&deg),
            num(0.1 * PI - 0.2),
            num(0.1 * PI - 0.2),
            l01.map_or("-".into(), num),
        ),
    });
}

/// Table 4.
fn table4_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);
    let t4 = ratios(of(T4).filter(|c| matches!(c.spec.quantity, Quantity::Effort(_))));
    let t4_held =
        ratios(of(T4).filter(|c| matches!(c.spec.quantity, Quantity::HeldStartEffort { .. })));
    // The rms torque the printed efforts imply over the run, and the least acceleration it
    // would give the seed-000 arm (|q''| >= (|tau| - |g|max) / lambda_max(M)).
    let implied: Vec<f64> = of(T4)
        .filter(|c| matches!(c.spec.quantity, Quantity::Effort(_)))
        .filter_map(|c| Some((c.seed_value()? / TABLE45_HORIZON_S).sqrt()))
        .collect();
    let lambda_max = planar2_lambda_max();
    let g_max = planar2_gravity_max();
    let accel: Vec<f64> = implied.iter().map(|t| (t - g_max) / lambda_max).collect();
    out.push(Finding {
        topic: T4,
        text: format!(
            "The efforts differ by seed/Brazo = {}, and the held-torque model of Table 1 does not explain them \
             either: seed/(T·τ(0)²) = {} with T = {} s. They imply rms torques of {} N m over the run, which \
             beyond the largest gravity torque ({} N m) would accelerate this arm (λ_max(M) = {} kg m^2) at \
             {} rad/s^2 or more: they cannot come from the stated model. The caption names controllers 1, 2 and \
             sliding; the columns are 1, 3 and sliding.",
            range_of(&t4),
            range_of(&t4_held),
            num(TABLE45_HORIZON_S),
            range_of(&implied),
            num(g_max),
            num(lambda_max),
            range_of(&accel),
        ),
    });
}

/// Table 5: verdicts with the differences.
fn table5_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);
    let lyapunov_worst = of(T5)
        .filter(|c| !c.spec.row.starts_with("sliding"))
        .filter_map(CellResult::diff_pct)
        .fold(0.0_f64, |m, d| m.max(d.abs()));
    let mut parts = Vec::new();
    for c in of(T5) {
        if let (Some(o), Some(s), Some(d)) = (c.ours, c.seed_value(), c.diff_pct()) {
            parts.push(format!(
                "{} {} {} against {} ({:+.0} %, {})",
                c.spec.row,
                c.spec.column.trim_end_matches(" (s)"),
                num(o),
                num(s),
                d,
                c.verdict.as_str()
            ));
        }
    }
    out.push(Finding {
        topic: T5,
        text: format!(
            "Settling to 0.02 rad from (30, -60) deg: {}. The Lyapunov laws are within {:.0} % of the seed; the \
             sliding law's t_1 is a real difference, which Brazo does not explain (its t_2 agrees).",
            parts.join("; "),
            lyapunov_worst
        ),
    });
}

/// Seed 003: the ranking.
fn l2_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);
    let mut l2: Vec<(&str, f64)> = of(L2)
        .filter_map(|c| Some((c.spec.row.as_str(), c.ours?)))
        .collect();
    l2.sort_by(|a, b| a.1.total_cmp(&b.1));
    let pd = l2
        .iter()
        .find(|(n, _)| n.starts_with("PD (preset"))
        .map(|p| p.1);
    let pd_lin = l2
        .iter()
        .find(|(n, _)| n.starts_with("PD (linearised"))
        .map(|p| p.1);
    let bounded: Vec<&(&str, f64)> = l2.iter().filter(|(n, _)| !n.starts_with("PD")).collect();
    let behind = |p: Option<f64>| p.map_or(0, |p| bounded.iter().filter(|(_, v)| *v > p).count());
    let ranking: Vec<String> = l2.iter().map(|(n, v)| format!("{n} {}", num(*v))).collect();
    let (kp, kv) = pd_gains("seed003_pd");
    let (kp_lin, kv_lin) = pd_gains("seed003_pd_linearised_so");
    out.push(Finding {
        topic: L2,
        text: format!(
            "On the surrogate arm the seed's ranking (every bounded case beats PD, tau_sub best) is not \
             reproduced. Brazo's L2 (deg): {}. The preset's PD (kp = {kp} N m/rad, kv = {kv} N m s/rad, \
             hand-tuned within the Table I limits because the seed does not give its gains) is ahead of {} of \
             the {} bounded cases. The PD linearised from tau_so (kp = kp_hat psi = {kp_lin}, kv = kv_hat psi = \
             {kv_lin}) is ahead of {} of them{}. The L2 values themselves cannot match: the BUAP arm's \
             identified parameters are not public.",
            ranking.join(", "),
            behind(pd),
            bounded.len(),
            behind(pd_lin),
            match (behind(pd_lin), bounded.first()) {
                (0, Some((best, _))) => format!(
                    ": against that baseline every bounded case wins, as the seed says, but the best is {best}{}",
                    if *best == "tau_sub" { ", as the seed says" } else { ", not tau_sub" }
                ),
                _ => String::new(),
            },
        ),
    });
}

/// Rule (30) at delta = 0.85 omega.
fn rule30_finding(cells: &[CellResult], out: &mut Vec<Finding>) {
    let of = |t: &'static str| cells.iter().filter(move |c| c.spec.table == t);
    let pct: Vec<f64> = of(RULE30).filter_map(|c| c.ours).collect();
    let inside = of(RULE30).filter(|c| c.verdict == Verdict::Agrees).count();
    let over: Vec<String> = of(RULE30)
        .filter(|c| c.ours.is_some_and(|p| p > 100.0))
        .map(|c| {
            format!(
                "{} joint {}",
                c.spec.row,
                c.spec
                    .column
                    .chars()
                    .find(char::is_ascii_digit)
                    .unwrap_or('?')
            )
        })
        .collect();
    out.push(Finding {
        topic: RULE30,
        text: format!(
            "With delta = 0.85 omega the peak commanded torques reach {} % of the Table I limits \
             ({} of {} joint-cases inside the seed's 80-85 %; above the limit, so saturated: {}). The promise \
             depends on the error to be corrected (here q_d = (45, 45, 90) deg) and on the gain functions, \
             which rule (30) does not see.",
            range_of(&pct),
            inside,
            pct.len(),
            list_or_none(&over),
        ),
    });
}
