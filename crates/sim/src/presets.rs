//! The scenario presets of `assets/scenarios/`, embedded so that the CLI, the tests and the
//! browser build (which has no file system) all see the same files.

/// `(file name, TOML text)` of every preset, sorted by name.
pub const PRESETS: &[(&str, &str)] = &[
    (
        "cicese2_computed_torque.toml",
        include_str!("../../../assets/scenarios/cicese2_computed_torque.toml"),
    ),
    (
        "custom_computed_torque.toml",
        include_str!("../../../assets/scenarios/custom_computed_torque.toml"),
    ),
    (
        "custom_ctrl23.toml",
        include_str!("../../../assets/scenarios/custom_ctrl23.toml"),
    ),
    (
        "custom_pd_gravity.toml",
        include_str!("../../../assets/scenarios/custom_pd_gravity.toml"),
    ),
    (
        "custom_sliding_sat.toml",
        include_str!("../../../assets/scenarios/custom_sliding_sat.toml"),
    ),
    (
        "feeding_circle.toml",
        include_str!("../../../assets/scenarios/feeding_circle.toml"),
    ),
    (
        "seed000_ic_sweep_ctrl19.toml",
        include_str!("../../../assets/scenarios/seed000_ic_sweep_ctrl19.toml"),
    ),
    (
        "seed000_ic_sweep_ctrl21.toml",
        include_str!("../../../assets/scenarios/seed000_ic_sweep_ctrl21.toml"),
    ),
    (
        "seed000_ic_sweep_ctrl23.toml",
        include_str!("../../../assets/scenarios/seed000_ic_sweep_ctrl23.toml"),
    ),
    (
        "seed000_ic_sweep_sliding.toml",
        include_str!("../../../assets/scenarios/seed000_ic_sweep_sliding.toml"),
    ),
    (
        "seed000_printed_coriolis_free.toml",
        include_str!("../../../assets/scenarios/seed000_printed_coriolis_free.toml"),
    ),
    (
        "seed000_sliding_sat.toml",
        include_str!("../../../assets/scenarios/seed000_sliding_sat.toml"),
    ),
    (
        "seed000_super_twisting.toml",
        include_str!("../../../assets/scenarios/seed000_super_twisting.toml"),
    ),
    (
        "seed000_table1_ctrl19_alpha0_29.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl19_alpha0_29.toml"),
    ),
    (
        "seed000_table1_ctrl19_alpha29.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl19_alpha29.toml"),
    ),
    (
        "seed000_table1_ctrl19_alpha2_9.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl19_alpha2_9.toml"),
    ),
    (
        "seed000_table1_ctrl21_alpha0_29.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl21_alpha0_29.toml"),
    ),
    (
        "seed000_table1_ctrl21_alpha29.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl21_alpha29.toml"),
    ),
    (
        "seed000_table1_ctrl21_alpha2_9.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl21_alpha2_9.toml"),
    ),
    (
        "seed000_table1_ctrl23_alpha0_29.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl23_alpha0_29.toml"),
    ),
    (
        "seed000_table1_ctrl23_alpha29.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl23_alpha29.toml"),
    ),
    (
        "seed000_table1_ctrl23_alpha2_9.toml",
        include_str!("../../../assets/scenarios/seed000_table1_ctrl23_alpha2_9.toml"),
    ),
    (
        "seed000_table2_sliding_k1.toml",
        include_str!("../../../assets/scenarios/seed000_table2_sliding_k1.toml"),
    ),
    (
        "seed000_table2_sliding_k10.toml",
        include_str!("../../../assets/scenarios/seed000_table2_sliding_k10.toml"),
    ),
    (
        "seed000_table2_sliding_k3.toml",
        include_str!("../../../assets/scenarios/seed000_table2_sliding_k3.toml"),
    ),
    (
        "seed000_table2_sliding_k50.toml",
        include_str!("../../../assets/scenarios/seed000_table2_sliding_k50.toml"),
    ),
    (
        "seed000_table3_sliding_lambda0_1.toml",
        include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda0_1.toml"),
    ),
    (
        "seed000_table3_sliding_lambda0_5.toml",
        include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda0_5.toml"),
    ),
    (
        "seed000_table3_sliding_lambda1.toml",
        include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda1.toml"),
    ),
    (
        "seed000_table3_sliding_lambda1_5.toml",
        include_str!("../../../assets/scenarios/seed000_table3_sliding_lambda1_5.toml"),
    ),
    (
        "seed000_table45_ctrl19.toml",
        include_str!("../../../assets/scenarios/seed000_table45_ctrl19.toml"),
    ),
    (
        "seed000_table45_ctrl21.toml",
        include_str!("../../../assets/scenarios/seed000_table45_ctrl21.toml"),
    ),
    (
        "seed000_table45_ctrl23.toml",
        include_str!("../../../assets/scenarios/seed000_table45_ctrl23.toml"),
    ),
    (
        "seed000_table45_sliding.toml",
        include_str!("../../../assets/scenarios/seed000_table45_sliding.toml"),
    ),
    (
        "seed003_pd.toml",
        include_str!("../../../assets/scenarios/seed003_pd.toml"),
    ),
    (
        "seed003_pd_linearised_so.toml",
        include_str!("../../../assets/scenarios/seed003_pd_linearised_so.toml"),
    ),
    (
        "seed003_pid_payload.toml",
        include_str!("../../../assets/scenarios/seed003_pid_payload.toml"),
    ),
    (
        "seed003_rule30_delta085_a.toml",
        include_str!("../../../assets/scenarios/seed003_rule30_delta085_a.toml"),
    ),
    (
        "seed003_rule30_delta085_b.toml",
        include_str!("../../../assets/scenarios/seed003_rule30_delta085_b.toml"),
    ),
    (
        "seed003_rule30_delta085_c.toml",
        include_str!("../../../assets/scenarios/seed003_rule30_delta085_c.toml"),
    ),
    (
        "seed003_rule30_delta085_so_sub.toml",
        include_str!("../../../assets/scenarios/seed003_rule30_delta085_so_sub.toml"),
    ),
    (
        "seed003_table2_tau_a.toml",
        include_str!("../../../assets/scenarios/seed003_table2_tau_a.toml"),
    ),
    (
        "seed003_table2_tau_b.toml",
        include_str!("../../../assets/scenarios/seed003_table2_tau_b.toml"),
    ),
    (
        "seed003_table2_tau_c.toml",
        include_str!("../../../assets/scenarios/seed003_table2_tau_c.toml"),
    ),
    (
        "seed003_table2_tau_so.toml",
        include_str!("../../../assets/scenarios/seed003_table2_tau_so.toml"),
    ),
    (
        "seed003_table2_tau_sub.toml",
        include_str!("../../../assets/scenarios/seed003_table2_tau_sub.toml"),
    ),
    (
        "urdf_panda_computed_torque.toml",
        include_str!("../../../assets/scenarios/urdf_panda_computed_torque.toml"),
    ),
    (
        "urdf_so101_pd_gravity.toml",
        include_str!("../../../assets/scenarios/urdf_so101_pd_gravity.toml"),
    ),
    (
        "urdf_ur5_bounded_rule30.toml",
        include_str!("../../../assets/scenarios/urdf_ur5_bounded_rule30.toml"),
    ),
    (
        "urdf_ur5_pd_gravity.toml",
        include_str!("../../../assets/scenarios/urdf_ur5_pd_gravity.toml"),
    ),
];

/// `(file name, TOML text)` of every comparison preset (`assets/compare/`, names containing
/// `compare`): the seeds' families of runs, each a [`crate::compare`] file.
pub const COMPARE_PRESETS: &[(&str, &str)] = &[
    (
        "compare_seed000_coriolis_printed.toml",
        include_str!("../../../assets/compare/compare_seed000_coriolis_printed.toml"),
    ),
    (
        "compare_seed000_fig05_ctrl19_initial.toml",
        include_str!("../../../assets/compare/compare_seed000_fig05_ctrl19_initial.toml"),
    ),
    (
        "compare_seed000_fig06_ctrl21_initial.toml",
        include_str!("../../../assets/compare/compare_seed000_fig06_ctrl21_initial.toml"),
    ),
    (
        "compare_seed000_fig07_ctrl23_initial.toml",
        include_str!("../../../assets/compare/compare_seed000_fig07_ctrl23_initial.toml"),
    ),
    (
        "compare_seed000_fig14_ctrl19_alpha.toml",
        include_str!("../../../assets/compare/compare_seed000_fig14_ctrl19_alpha.toml"),
    ),
    (
        "compare_seed000_fig15_ctrl21_alpha.toml",
        include_str!("../../../assets/compare/compare_seed000_fig15_ctrl21_alpha.toml"),
    ),
    (
        "compare_seed000_fig16_ctrl23_alpha.toml",
        include_str!("../../../assets/compare/compare_seed000_fig16_ctrl23_alpha.toml"),
    ),
    (
        "compare_seed000_fig26_sliding_initial.toml",
        include_str!("../../../assets/compare/compare_seed000_fig26_sliding_initial.toml"),
    ),
    (
        "compare_seed000_fig29_sliding_k.toml",
        include_str!("../../../assets/compare/compare_seed000_fig29_sliding_k.toml"),
    ),
    (
        "compare_seed000_fig30_sliding_lambda.toml",
        include_str!("../../../assets/compare/compare_seed000_fig30_sliding_lambda.toml"),
    ),
    (
        "compare_seed000_sliding_switch.toml",
        include_str!("../../../assets/compare/compare_seed000_sliding_switch.toml"),
    ),
    (
        "compare_seed000_tables45_laws.toml",
        include_str!("../../../assets/compare/compare_seed000_tables45_laws.toml"),
    ),
    (
        "compare_seed003_pd_pid_payload.toml",
        include_str!("../../../assets/compare/compare_seed003_pd_pid_payload.toml"),
    ),
    (
        "compare_seed003_rule30_delta085.toml",
        include_str!("../../../assets/compare/compare_seed003_rule30_delta085.toml"),
    ),
    (
        "compare_seed003_table2_vs_pd.toml",
        include_str!("../../../assets/compare/compare_seed003_table2_vs_pd.toml"),
    ),
    (
        "compare_urdf_panda_payload.toml",
        include_str!("../../../assets/compare/compare_urdf_panda_payload.toml"),
    ),
];

/// The text of the preset or comparison preset `name` (with or without `.toml`).
pub fn preset(name: &str) -> Option<&'static str> {
    let file = if name.ends_with(".toml") {
        name.to_string()
    } else {
        format!("{name}.toml")
    };
    PRESETS
        .iter()
        .chain(COMPARE_PRESETS)
        .find(|(n, _)| *n == file)
        .map(|(_, t)| *t)
}

/// Errors of [`read_scenario_source`].
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The path exists but cannot be read as UTF-8 text.
    #[error("cannot read {path}: {reason}")]
    Unreadable {
        /// The path as given.
        path: String,
        /// Why.
        reason: std::io::Error,
    },
    /// Neither a file nor a preset.
    #[error("{path}: no such file, and no preset of that name (presets: {presets})")]
    NotFound {
        /// The argument as given.
        path: String,
        /// The preset names.
        presets: String,
    },
}

/// The TOML text of a scenario named on a command line: a path that exists is always read as
/// a file (its errors — not UTF-8, a directory, no permission — are reported, never replaced
/// by a preset); only an argument that names no existing path and has no directory part is
/// looked up among the presets (with or without `.toml`).
#[cfg(not(target_arch = "wasm32"))]
pub fn read_scenario_source(path: &std::path::Path) -> Result<String, SourceError> {
    let shown = path.display().to_string();
    if path.exists() {
        return std::fs::read_to_string(path).map_err(|reason| SourceError::Unreadable {
            path: shown,
            reason,
        });
    }
    let bare =
        path.components().count() == 1 && path.parent().is_none_or(|p| p.as_os_str().is_empty());
    match path.to_str().filter(|_| bare).and_then(preset) {
        Some(text) => Ok(text.to_string()),
        None => Err(SourceError::NotFound {
            path: shown,
            presets: PRESETS
                .iter()
                .chain(COMPARE_PRESETS)
                .map(|(n, _)| n.trim_end_matches(".toml"))
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}
