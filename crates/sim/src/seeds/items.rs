//! The seeds' tables and figures, as the app lists them.

use super::*;

/// What selecting an item loads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// A scenario preset.
    Scenario(&'static str),
    /// A comparison preset (a family of runs).
    Compare(&'static str),
    /// Seed 003's Figures 1-2 panel (functions, not runs).
    Functions,
    /// Nothing to run (a photograph).
    Nothing,
}

/// One table or figure of a seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    /// `"000"` or `"003"`.
    pub seed: &'static str,
    /// "Table 1", "Figures 5, 8, 11", ...
    pub name: &'static str,
    /// What it shows.
    pub title: &'static str,
    pub load: Load,
    /// The cells shown beside it: `(table, row prefix)`.
    pub cells: Option<(&'static str, &'static str)>,
    /// The topic of the findings shown beside it.
    pub finding: Option<&'static str>,
}

const fn item(
    seed: &'static str,
    name: &'static str,
    title: &'static str,
    load: Load,
    cells: Option<(&'static str, &'static str)>,
    finding: Option<&'static str>,
) -> Item {
    Item {
        seed,
        name,
        title,
        load,
        cells,
        finding,
    }
}

/// Every table and figure of both seeds.
pub const ITEMS: &[Item] = &[
    item(
        "000",
        "Figure 1",
        "prototype of a feeding aid (photograph)",
        Load::Nothing,
        None,
        None,
    ),
    item(
        "000",
        "Figure 2",
        "the two-link planar arm",
        Load::Scenario("seed000_table45_ctrl23"),
        None,
        Some(CORIOLIS),
    ),
    item(
        "000",
        "Figure 3",
        "block diagram of laws (19), (21), (23)",
        Load::Scenario("seed000_table45_ctrl19"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 4",
        "the sliding-mode phase plane (e, e')",
        Load::Scenario("seed000_table45_sliding"),
        None,
        Some(REACHING),
    ),
    item(
        "000",
        "Figures 5, 8, 11",
        "law (19) from six initial conditions",
        Load::Compare("compare_seed000_fig05_ctrl19_initial"),
        None,
        None,
    ),
    item(
        "000",
        "Figures 6, 9, 12",
        "law (21) from six initial conditions",
        Load::Compare("compare_seed000_fig06_ctrl21_initial"),
        None,
        Some(LAW21),
    ),
    item(
        "000",
        "Figures 7, 10, 13",
        "law (23) from six initial conditions",
        Load::Compare("compare_seed000_fig07_ctrl23_initial"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 14",
        "law (19), alpha = 0.29, 2.9, 29",
        Load::Compare("compare_seed000_fig14_ctrl19_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 15",
        "law (21), alpha = 0.29, 2.9, 29",
        Load::Compare("compare_seed000_fig15_ctrl21_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 16",
        "law (23), alpha = 0.29, 2.9, 29",
        Load::Compare("compare_seed000_fig16_ctrl23_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Table 1, law (19)",
        "effort against alpha from (-180, 180) deg",
        Load::Compare("compare_seed000_fig14_ctrl19_alpha"),
        Some((T1, "(19)")),
        Some(T1),
    ),
    item(
        "000",
        "Table 1, law (21)",
        "effort against alpha from (-180, 180) deg",
        Load::Compare("compare_seed000_fig15_ctrl21_alpha"),
        Some((T1, "(21)")),
        Some(T1),
    ),
    item(
        "000",
        "Table 1, law (23)",
        "effort against alpha from (-180, 180) deg",
        Load::Compare("compare_seed000_fig16_ctrl23_alpha"),
        Some((T1, "(23)")),
        Some(T1),
    ),
    item(
        "000",
        "Figures 17-19",
        "V and dV/dt of (19), (21), (23) from (-180, 180) deg",
        Load::Compare("compare_seed000_fig14_ctrl19_alpha"),
        None,
        None,
    ),
    item(
        "000",
        "Figures 20-25",
        "torques and spoon-tip paths of (19), (21), (23)",
        Load::Scenario("seed000_table1_ctrl23_alpha0_29"),
        None,
        None,
    ),
    item(
        "000",
        "Figures 26-28, 31-33",
        "sliding law from six initial conditions",
        Load::Compare("compare_seed000_fig26_sliding_initial"),
        None,
        None,
    ),
    item(
        "000",
        "Figure 29, Table 2",
        "sliding law, k = 1, 3, 10, 50",
        Load::Compare("compare_seed000_fig29_sliding_k"),
        Some((T2, "")),
        Some(T2),
    ),
    item(
        "000",
        "Figure 30, Table 3",
        "sliding law, lambda = 0.1, 0.5, 1, 1.5",
        Load::Compare("compare_seed000_fig30_sliding_lambda"),
        Some((T3, "")),
        Some(T3),
    ),
    item(
        "000",
        "Figures 34-36, Tables 4-5",
        "the laws compared from (30, -60) deg",
        Load::Compare("compare_seed000_tables45_laws"),
        Some((T4, "")),
        Some(T4),
    ),
    item(
        "000",
        "Table 5",
        "settling times to 0.02 rad from (30, -60) deg",
        Load::Compare("compare_seed000_tables45_laws"),
        Some((T5, "")),
        Some(T5),
    ),
    item(
        "000",
        "Conclusion",
        "sign against sat and tanh, and faster sampling",
        Load::Compare("compare_seed000_sliding_switch"),
        None,
        None,
    ),
    item(
        "000",
        "Section 2 erratum",
        "the printed Coriolis matrix: the free arm's energy",
        Load::Compare("compare_seed000_coriolis_printed"),
        None,
        Some(CORIOLIS),
    ),
    item(
        "003",
        "Figures 1-2",
        "the bounded function f, the gain shapes (17)-(19), the P/D term (21)",
        Load::Functions,
        None,
        None,
    ),
    item(
        "003",
        "Figure 3",
        "the BUAP direct-drive arm (photograph; Brazo's surrogate)",
        Load::Scenario("seed003_table2_tau_so"),
        None,
        None,
    ),
    item(
        "003",
        "Figure 4, Table II, (31)",
        "the five bounded cases against PD",
        Load::Compare("compare_seed003_table2_vs_pd"),
        Some((L2, "")),
        Some(L2),
    ),
    item(
        "003",
        "Table I, rule (30)",
        "delta = 0.85 omega against the motor limits",
        Load::Compare("compare_seed003_rule30_delta085"),
        Some((RULE30, "")),
        Some(RULE30),
    ),
    item(
        "003",
        "Section IV",
        "the strict Lyapunov function (23) at rest",
        Load::Scenario("seed003_table2_tau_so"),
        None,
        Some(STRICT),
    ),
];
