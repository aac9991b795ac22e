//! The cells: every cell of seed 000's Tables 1–5 and of seed 003's L2 comparison (31) and
//! rule (30), one function a table, each the seed's printed values beside the run that gives
//! Brazo's.

use super::*;

const EFFORT_COLUMNS: [&str; 2] = ["E_tau1 (Nm)^2", "E_tau2 (Nm)^2"];

/// Every cell of the seeds' tables, and the columns Brazo adds to explain them.
pub fn specs() -> Vec<CellSpec> {
    let mut v = Vec::new();
    table1_cells(&mut v);
    table2_cells(&mut v);
    table3_cells(&mut v);
    tables45_cells(&mut v);
    l2_cells(&mut v);
    rule30_cells(&mut v);
    v
}

/// Table 1: efforts of (19), (21), (23) for alpha = 0.29, 2.9, 29 from [-180, 180] deg.
fn table1_cells(v: &mut Vec<CellSpec>) {
    let t1: [(&str, &str, [[&str; 2]; 3]); 3] = [
        (
            "19",
            "(19)",
            [["1.6e4", "1.6e4"], ["1.8e6", "1.8e6"], ["1.9e8", "2.0e8"]],
        ),
        (
            "21",
            "(21)",
            [["72.1", "20.3"], ["547.8", "513.0"], ["5.5e4", "5.6e4"]],
        ),
        (
            "23",
            "(23)",
            [["119.2", "46.8"], ["3.4e3", "3.5e3"], ["3.8e5", "3.9e5"]],
        ),
    ];
    let t1_presets: [[&str; 3]; 3] = [
        [
            "seed000_table1_ctrl19_alpha0_29",
            "seed000_table1_ctrl19_alpha2_9",
            "seed000_table1_ctrl19_alpha29",
        ],
        [
            "seed000_table1_ctrl21_alpha0_29",
            "seed000_table1_ctrl21_alpha2_9",
            "seed000_table1_ctrl21_alpha29",
        ],
        [
            "seed000_table1_ctrl23_alpha0_29",
            "seed000_table1_ctrl23_alpha2_9",
            "seed000_table1_ctrl23_alpha29",
        ],
    ];
    for (l, (_, label, rows)) in t1.iter().enumerate() {
        for (k, alpha) in ["0.29", "2.9", "29"].iter().enumerate() {
            let preset = t1_presets[l][k];
            let row = format!("{label}, alpha = {alpha}");
            for j in 0..2 {
                v.push(spec(
                    T1,
                    row.clone(),
                    EFFORT_COLUMNS[j],
                    Run::plain(preset),
                    Quantity::Effort(j),
                    Some(rows[k][j]),
                ));
                v.push(spec(
                    T1,
                    row.clone(),
                    format!("{} as T tau{}(0)^2", EFFORT_COLUMNS[j], j + 1),
                    Run::plain(preset),
                    Quantity::HeldStartEffort {
                        joint: j,
                        horizon_s: TABLE1_HORIZON_S,
                    },
                    Some(rows[k][j]),
                ));
            }
        }
    }
}

/// Table 2: k sweep from [-180, 180] deg.
fn table2_cells(v: &mut Vec<CellSpec>) {
    for (k, preset, e1, e2, r1, r2) in [
        (1, "seed000_table2_sliding_k1", "6.5", "1.8", "2.9", "3.2"),
        (3, "seed000_table2_sliding_k3", "9.7", "2.4", "0.9", "1.1"),
        (
            10,
            "seed000_table2_sliding_k10",
            "24.4",
            "14.6",
            "0.3",
            "0.3",
        ),
        (
            50,
            "seed000_table2_sliding_k50",
            "548.1",
            "188.0",
            "0.07",
            "0.06",
        ),
    ] {
        let row = format!("k = {k}");
        let run = Run::plain(preset);
        v.push(spec(
            T2,
            &*row,
            EFFORT_COLUMNS[0],
            run.clone(),
            Quantity::Effort(0),
            Some(e1),
        ));
        v.push(spec(
            T2,
            &*row,
            EFFORT_COLUMNS[1],
            run.clone(),
            Quantity::Effort(1),
            Some(e2),
        ));
        v.push(spec(
            T2,
            &*row,
            "t_r1 (s)",
            run.clone(),
            Quantity::Reaching(0),
            Some(r1),
        ));
        v.push(spec(
            T2,
            &*row,
            "t_r2 (s)",
            run,
            Quantity::Reaching(1),
            Some(r2),
        ));
    }
}

/// Table 3: lambda sweep; settling to 0.05 rad (what matches) and to the caption's 0.05 deg.
fn table3_cells(v: &mut Vec<CellSpec>) {
    for (lam, preset, r1, r2, t1, t2) in [
        (
            "0.1",
            "seed000_table3_sliding_lambda0_1",
            "0.5",
            "0.2",
            "-",
            "-",
        ),
        (
            "0.5",
            "seed000_table3_sliding_lambda0_5",
            "1.8",
            "1.3",
            "9.3",
            "8.9",
        ),
        (
            "1",
            "seed000_table3_sliding_lambda1",
            "3.2",
            "2.9",
            "6.2",
            "5.9",
        ),
        (
            "1.5",
            "seed000_table3_sliding_lambda1_5",
            "4.8",
            "4.5",
            "6.3",
            "6.0",
        ),
    ] {
        let row = format!("lambda = {lam}");
        let run = Run::plain(preset);
        let deg = Run::with(preset, "metrics.settle_threshold_rad", CAPTION_005_DEG_RAD);
        v.push(spec(
            T3,
            &*row,
            "t_r1 (s)",
            run.clone(),
            Quantity::Reaching(0),
            Some(r1),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_r2 (s)",
            run.clone(),
            Quantity::Reaching(1),
            Some(r2),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_1 (s), 0.05 rad",
            run.clone(),
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_2 (s), 0.05 rad",
            run,
            Quantity::Settling(1),
            Some(t2),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_1 (s), 0.05 deg",
            deg.clone(),
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(spec(
            T3,
            &*row,
            "t_2 (s), 0.05 deg",
            deg,
            Quantity::Settling(1),
            Some(t2),
        ));
    }
}

/// Tables 4 and 5: from [30, -60] deg.
fn tables45_cells(v: &mut Vec<CellSpec>) {
    let t45 = [
        (
            "seed000_table45_ctrl19",
            "(19)",
            "86.3",
            "18.2",
            "10.9",
            "12.7",
        ),
        (
            "seed000_table45_ctrl23",
            "(23)",
            "75.4",
            "17.9",
            "5.6",
            "6.9",
        ),
        (
            "seed000_table45_sliding",
            "sliding (49)",
            "26.4",
            "6.0",
            "3.04",
            "4.7",
        ),
    ];
    for (preset, label, e1, e2, _, _) in t45 {
        let run = Run::plain(preset);
        for (j, e) in [e1, e2].into_iter().enumerate() {
            v.push(spec(
                T4,
                label,
                EFFORT_COLUMNS[j],
                run.clone(),
                Quantity::Effort(j),
                Some(e),
            ));
            v.push(spec(
                T4,
                label,
                format!("{} as T tau{}(0)^2", EFFORT_COLUMNS[j], j + 1),
                run.clone(),
                Quantity::HeldStartEffort {
                    joint: j,
                    horizon_s: TABLE45_HORIZON_S,
                },
                Some(e),
            ));
        }
    }
    for (preset, label, _, _, t1, t2) in t45 {
        let run = Run::plain(preset);
        v.push(spec(
            T5,
            label,
            "t_1 (s)",
            run.clone(),
            Quantity::Settling(0),
            Some(t1),
        ));
        v.push(spec(
            T5,
            label,
            "t_2 (s)",
            run,
            Quantity::Settling(1),
            Some(t2),
        ));
    }
}

/// Seed 003: L2 norms, `T_e` = 10 s; Brazo adds the PD linearised from `tau_so`.
fn l2_cells(v: &mut Vec<CellSpec>) {
    for (preset, label, l2) in [
        ("seed003_pd", "PD (preset gains)", Some("31.451")),
        ("seed003_pd_linearised_so", "PD (linearised tau_so)", None),
        ("seed003_table2_tau_so", "tau_so", Some("30.014")),
        ("seed003_table2_tau_b", "tau_b", Some("28.860")),
        ("seed003_table2_tau_a", "tau_a", Some("25.460")),
        ("seed003_table2_tau_c", "tau_c", Some("25.236")),
        ("seed003_table2_tau_sub", "tau_sub", Some("21.076")),
    ] {
        v.push(spec(
            L2,
            label,
            "L2[q~] (deg)",
            Run::plain(preset),
            Quantity::L2Deg,
            l2,
        ));
    }
}

/// Seed 003 section V.A: delta = 0.85 omega keeps the motors at 80-85 % of their capacity.
fn rule30_cells(v: &mut Vec<CellSpec>) {
    for (preset, label) in [
        ("seed003_rule30_delta085_so_sub", "so/sub functions"),
        ("seed003_rule30_delta085_a", "tau_a functions"),
        ("seed003_rule30_delta085_b", "tau_b functions"),
        ("seed003_rule30_delta085_c", "tau_c functions"),
    ] {
        for j in 0..3 {
            v.push(spec(
                RULE30,
                label,
                format!("peak |tau{}| (% of limit)", j + 1),
                Run::plain(preset),
                Quantity::PeakCommandPct(j),
                Some("80 to 85"),
            ));
        }
    }
}
