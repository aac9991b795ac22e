//! The scenario presets of `assets/scenarios/`, embedded so that the CLI, the tests and the
//! browser build (which has no file system) all see the same files.

/// `(file name, TOML text)` of every preset, sorted by name.
pub const PRESETS: &[(&str, &str)] = &[
    ("cicese2_computed_torque.toml", include_str!("../../../assets/scenarios/cicese2_computed_torque.toml")),
    ("feeding_circle.toml", include_str!("../../../assets/scenarios/feeding_circle.toml")),
    ("seed000_ic_sweep_ctrl19.toml", include_str!("../../../assets/scenarios/seed000_ic_sweep_ctrl19.toml")),
    ("seed000_ic_sweep_ctrl21.toml", include_str!("../../../assets/scenarios/seed000_ic_sweep_ctrl21.toml")),
    ("seed000_ic_sweep_ctrl23.toml", include_str!("../../../assets/scenarios/seed000_ic_sweep_ctrl23.toml")),
    ("seed000_ic_sweep_sliding.toml", include_str!("../../../assets/scenarios/seed000_ic_sweep_sliding.toml")),
    ("seed000_table1_ctrl19_alpha0_29.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl19_alpha0_29.toml")),
    ("seed000_table1_ctrl19_alpha29.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl19_alpha29.toml")),
    ("seed000_table1_ctrl19_alpha2_9.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl19_alpha2_9.toml")),
    ("seed000_table1_ctrl21_alpha0_29.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl21_alpha0_29.toml")),
    ("seed000_table1_ctrl21_alpha29.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl21_alpha29.toml")),
    ("seed000_table1_ctrl21_alpha2_9.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl21_alpha2_9.toml")),
    ("seed000_table1_ctrl23_alpha0_29.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl23_alpha0_29.toml")),
    ("seed000_table1_ctrl23_alpha29.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl23_alpha29.toml")),
    ("seed000_table1_ctrl23_alpha2_9.toml", include_str!("../../../assets/scenarios/seed000_table1_ctrl23_alpha2_9.toml")),
    ("seed000_table2_sliding_k1.toml", include_str!("../../../assets/scenarios/seed000_table2_sliding_k1.toml")),
    ("seed000_table2_sliding_k10.toml", include_str!("../../../assets/scenarios/seed000_table2_sliding_k10.toml")),
    ("seed000_table2_sliding_k3.toml", include_str!("../../../assets/scenarios/seed000_table2_sliding_k3.toml")),
    ("seed000_table2_sliding_k50.toml", include_str!("../../../assets/scenarios/seed000_table2_sliding_k50.toml")),
    ("seed000_table3_sliding_lambda0_1.toml", include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda0_1.toml")),
    ("seed000_table3_sliding_lambda0_5.toml", include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda0_5.toml")),
    ("seed000_table3_sliding_lambda1.toml", include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda1.toml")),
    ("seed000_table3_sliding_lambda1_5.toml", include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda1_5.toml")),
    ("seed000_table45_ctrl19.toml", include_str!("../../../assets/scenarios/seed000_table45_ctrl19.toml")),
    ("seed000_table45_ctrl21.toml", include_str!("../../../assets/scenarios/seed000_table45_ctrl21.toml")),
    ("seed000_table45_ctrl23.toml", include_str!("../../../assets/scenarios/seed000_table45_ctrl23.toml")),
    ("seed000_table45_sliding.toml", include_str!("../../../assets/scenarios/seed000_table45_sliding.toml")),
    ("seed003_pd.toml", include_str!("../../../assets/scenarios/seed003_pd.toml")),
    ("seed003_table2_tau_a.toml", include_str!("../../../assets/scenarios/seed003_table2_tau_a.toml")),
    ("seed003_table2_tau_b.toml", include_str!("../../../assets/scenarios/seed003_table2_tau_b.toml")),
    ("seed003_table2_tau_c.toml", include_str!("../../../assets/scenarios/seed003_table2_tau_c.toml")),
    ("seed003_table2_tau_so.toml", include_str!("../../../assets/scenarios/seed003_table2_tau_so.toml")),
    ("seed003_table2_tau_sub.toml", include_str!("../../../assets/scenarios/seed003_table2_tau_sub.toml")),
];

/// The text of the preset `name` (with or without `.toml`).
pub fn preset(name: &str) -> Option<&'static str> {
    let file = if name.ends_with(".toml") { name.to_string() } else { format!("{name}.toml") };
    PRESETS.iter().find(|(n, _)| *n == file).map(|(_, t)| *t)
}
