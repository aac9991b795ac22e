//! `brazo compare` and `brazo scan`: the CSV contract, agreement with `brazo run`, the
//! physics of the trade-offs they measure, and the error paths.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn brazo() -> Command {
    Command::new(env!("CARGO_BIN_EXE_brazo"))
}

/// A file in this test's own folder (tests run in parallel: no two share a file).
fn tmp(test: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("compare_scan")
        .join(test);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A preset with a shorter duration, written next to the comparison files of a test.
fn short(test: &str, preset: &str, duration_s: f64) -> PathBuf {
    let text = brazo_sim::presets::preset(preset).unwrap();
    let text: String = text
        .lines()
        .map(|l| {
            if l.starts_with("duration_s") {
                format!("duration_s = {duration_s}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let p = tmp(test, &format!("{preset}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn csv_rows(path: &PathBuf) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let mut out = vec![header];
    for rec in r.records() {
        out.push(rec.unwrap().iter().map(String::from).collect());
    }
    out
}

fn col(rows: &[Vec<String>], name: &str) -> usize {
    rows[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// A comparison file of one run labelled `label`: the scenario file `scenario` inline under
/// `[compare.run.scenario]`, its `duration_s` set to `duration` (TOML text).
fn inline_run(label: &str, scenario: &PathBuf, duration: &str) -> String {
    let mut out =
        format!("[compare]\n[[compare.run]]\nlabel = \"{label}\"\n[compare.run.scenario]\n");
    for line in std::fs::read_to_string(scenario).unwrap().lines() {
        if let Some(table) = line.strip_prefix('[') {
            out.push_str(&format!("[compare.run.scenario.{table}\n"));
        } else if line.starts_with("duration_s") {
            out.push_str(&format!("duration_s = {duration}\n"));
        } else {
            out.push_str(&format!("{line}\n"));
        }
    }
    out
}

/// Writes `text` to a file of test `test`; its path as an argument.
fn write_case(test: &str, name: &str, text: &str) -> String {
    let p = tmp(test, name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// `brazo compare FILE --csv OUT` must succeed; returns the CSV's rows (header first).
fn compare_csv(file: &PathBuf, out: &PathBuf) -> Vec<Vec<String>> {
    let o = brazo()
        .arg("compare")
        .arg(file)
        .arg("--csv")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    csv_rows(out)
}

/// `brazo scan BASE ARGS... --csv OUT` must succeed; returns the CSV's rows (header first).
fn scan_csv(base: &PathBuf, args: &[&str], out: &PathBuf) -> Vec<Vec<String>> {
    let o = brazo()
        .arg("scan")
        .arg(base)
        .args(args)
        .arg("--csv")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    csv_rows(out)
}

const METRICS: &str = "effort_nm2_s,reach_s,settle_s,l2_rad,peak_tau_nm,saturated_pct,\
                       s_sign_changes_per_s,tau_variation_nm_per_s,vdot_positive_s,final_error_rad,status";

#[test]
fn compare_writes_one_row_per_run_and_joint_with_the_documented_columns() {
    let t = "compare_writes_one_row_per_run_and_joint_with_the_documented_columns";
    short(t, "seed000_table45_ctrl19", 2.0);
    short(t, "seed000_table45_sliding", 2.0);
    let file = tmp(t, "laws.toml");
    std::fs::write(
        &file,
        "[compare]\ntitle = \"two laws\"\n\
         [[compare.run]]\nlabel = \"(19)\"\nscenario = \"seed000_table45_ctrl19.toml\"\n\
         [[compare.run]]\nlabel = \"sliding\"\nscenario = \"seed000_table45_sliding.toml\"\n\
         [[compare.run]]\nlabel = \"sliding, k = 3\"\nscenario = \"seed000_table45_sliding.toml\"\nset = { \"controller.k\" = 3.0 }\n",
    )
    .unwrap();
    let out = tmp(t, "laws.csv");
    let rows = compare_csv(&file, &out);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        format!("scenario,joint,{METRICS}")
    );
    assert_eq!(rows.len(), 1 + 3 * 2);
    let labels: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(
        labels,
        [
            "(19)",
            "(19)",
            "sliding",
            "sliding",
            "sliding, k = 3",
            "sliding, k = 3"
        ]
    );
    let reach = col(&rows, "reach_s");
    assert!(rows[1][reach].is_empty(), "law (19) has no sliding surface");
    let r1: f64 = rows[3][reach].parse().unwrap();
    let r3: f64 = rows[5][reach].parse().unwrap();
    // eq. (36): t_r = |S(0)| / k.
    assert!(
        (r1 / r3 - 3.0).abs() < 0.05,
        "reaching times {r1} and {r3} for k = 1, 3"
    );
    assert!(rows[1..].iter().all(|r| r[col(&rows, "status")] == "ok"));
    // The same scenario given as a file gives the same numbers.
    let alone = tmp(t, "alone.csv");
    let a = compare_csv(&tmp(t, "seed000_table45_sliding.toml"), &alone);
    assert_eq!(a[1][1..], rows[3][1..]);
    assert!(
        a[1][0].starts_with("Seed 000"),
        "labelled by its name: {}",
        a[1][0]
    );
}

#[test]
fn compare_keeps_a_diverging_run_and_says_why() {
    let t = "compare_keeps_a_diverging_run_and_says_why";
    short(t, "seed000_table45_ctrl19", 1.0);
    let file = tmp(t, "diverge.toml");
    std::fs::write(
        &file,
        "[compare]\nbase = \"seed000_table45_ctrl19.toml\"\nvary = \"integrator.step_s\"\nvalues = [1e-4, 1e-3]\n",
    )
    .unwrap();
    let out = tmp(t, "diverge.csv");
    let rows = compare_csv(&file, &out);
    let status = col(&rows, "status");
    assert_eq!(rows[1][status], "ok");
    assert!(rows[3][status].contains("diverged"), "{}", rows[3][status]);
    assert!(
        rows[3][0].contains("integrator.step_s = 0.001"),
        "{}",
        rows[3][0]
    );
}

#[test]
fn every_compare_preset_loads() {
    for (name, text) in brazo_sim::presets::COMPARE_PRESETS {
        let c = brazo_sim::compare::comparison_from_presets(text)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            (2..=8).contains(&c.runs.len()),
            "{name}: {} runs",
            c.runs.len()
        );
        for r in &c.runs {
            brazo_sim::Session::new(&r.scenario)
                .unwrap_or_else(|e| panic!("{name}/{}: {e}", r.label));
        }
    }
}

/// A comparison saved as one file (every run's scenario inline, as the app's Save writes in
/// compare mode) reads back to the same runs, and `brazo compare` measures the same.
#[test]
fn a_saved_comparison_reads_back_to_the_same_runs() {
    let t = "a_saved_comparison_reads_back_to_the_same_runs";
    let no_files = |n: &str| -> Result<String, brazo_sim::ConfigError> {
        Err(brazo_sim::ConfigError::Invalid {
            key: "scenario".into(),
            message: format!("a saved comparison names no other file ({n})"),
        })
    };
    for (name, text) in brazo_sim::presets::COMPARE_PRESETS {
        let c = brazo_sim::compare::comparison_from_presets(text)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let saved = c.to_toml_string().unwrap();
        assert!(brazo_sim::compare::is_comparison(&saved), "{name}");
        let back = brazo_sim::compare::parse_comparison(&saved, &no_files)
            .unwrap_or_else(|e| panic!("{name}: {e}\n{saved}"));
        assert_eq!(back, c, "{name}");
    }
    // The same metrics from the saved file as from the original (short runs, files beside).
    let a = short(t, "seed000_table45_ctrl19", 0.2);
    let b = short(t, "seed000_table45_sliding", 0.2);
    let original = tmp(t, "original.toml");
    std::fs::write(
        &original,
        format!(
            "[compare]\ntitle = \"two laws\"\n[[compare.run]]\nlabel = \"(19)\"\nscenario = \"{}\"\n\
             [[compare.run]]\nlabel = \"sliding, k = 2\"\nscenario = \"{}\"\nset = {{ \"controller.k\" = 2.0 }}\n",
            a.display(),
            b.display()
        ),
    )
    .unwrap();
    let c = brazo_sim::compare::comparison_from_files(std::slice::from_ref(&original)).unwrap();
    let saved = tmp(t, "saved.toml");
    std::fs::write(&saved, c.to_toml_string().unwrap()).unwrap();
    let from_original = compare_csv(&original, &tmp(t, "original.csv"));
    let from_saved = compare_csv(&saved, &tmp(t, "saved.csv"));
    assert_eq!(from_original.len(), 5, "header and 2 runs × 2 joints");
    assert_eq!(from_saved, from_original);
}

/// Seed 000's conclusion, measured: a boundary layer `φ` removes chattering and costs a
/// steady error that grows with `φ`.
#[test]
fn scan_of_phi_measures_the_boundary_layer_trade_off() {
    let t = "scan_of_phi_measures_the_boundary_layer_trade_off";
    let base = short(t, "seed000_sliding_sat", 6.0);
    let out = tmp(t, "phi.csv");
    let rows = scan_csv(
        &base,
        &["--param", "controller.phi", "--values", "0.01,0.1,0.5"],
        &out,
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        format!("value,joint,{METRICS}")
    );
    assert_eq!(rows.len(), 1 + 3 * 2);
    assert_eq!(rows[1][0], "0.01");
    assert_eq!(rows[5][0], "0.5");
    let e = col(&rows, "final_error_rad");
    let err = |r: usize| rows[r][e].parse::<f64>().unwrap();
    assert!(
        err(1) < err(3) && err(3) < err(5),
        "steady error grows with phi"
    );
    // Against sign(S) with the same 1 ms hold: the boundary layer removes the chattering.
    let sign = short(t, "seed000_table45_sliding", 6.0);
    let sign_out = tmp(t, "sign.csv");
    let s = scan_csv(
        &sign,
        &["--param", "control.period_s", "--range", "1e-3:1e-3:1"],
        &sign_out,
    );
    let tv = |rows: &[Vec<String>], r: usize| -> f64 {
        rows[r][col(rows, "tau_variation_nm_per_s")]
            .parse()
            .unwrap()
    };
    assert!(
        tv(&s, 1) > 20.0 * tv(&rows, 1),
        "sign: {} N m/s, sat phi = 0.01: {} N m/s",
        tv(&s, 1),
        tv(&rows, 1)
    );
}

#[test]
fn scan_of_the_sample_period_shows_chattering_slowing_with_it() {
    let t = "scan_of_the_sample_period_shows_chattering_slowing_with_it";
    let base = short(t, "seed000_table45_sliding", 3.0);
    let out = tmp(t, "ts.csv");
    let rows = scan_csv(
        &base,
        &["--param", "control.period_s", "--range", "0.0005:0.002:4"],
        &out,
    );
    let values: Vec<&str> = rows[1..].iter().step_by(2).map(|r| r[0].as_str()).collect();
    assert_eq!(values, ["0.0005", "0.001", "0.0015", "0.002"]);
    let flips = col(&rows, "s_sign_changes_per_s");
    let f: Vec<f64> = rows[1..]
        .iter()
        .step_by(2)
        .map(|r| r[flips].parse().unwrap())
        .collect();
    // Under a zero-order hold, sign(S) flips about once per sample after reaching.
    for w in f.windows(2) {
        assert!(
            w[1] < w[0],
            "S flips per second must fall as Ts grows: {f:?}"
        );
    }
    let err = col(&rows, "final_error_rad");
    let e_fast: f64 = rows[1][err].parse().unwrap();
    let e_slow: f64 = rows[7][err].parse().unwrap();
    assert!(
        e_slow > e_fast,
        "a slower sample period leaves a larger error"
    );
}

#[test]
fn scan_and_compare_errors_are_clear() {
    let t = "scan_and_compare_errors_are_clear";
    let base = short(t, "seed000_table45_sliding", 0.1);
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "scan".into(),
                base.display().to_string(),
                "--param".into(),
                "controller.kk".into(),
                "--values".into(),
                "1".into(),
            ],
            "controller.kk",
        ),
        (
            vec![
                "scan".into(),
                base.display().to_string(),
                "--param".into(),
                "control.period_s".into(),
                "--values".into(),
                "1.5e-4".into(),
            ],
            "whole multiple",
        ),
        (
            vec![
                "scan".into(),
                base.display().to_string(),
                "--param".into(),
                "controller.k".into(),
                "--range".into(),
                "0:1".into(),
            ],
            "LO:HI:N",
        ),
        (
            vec![
                "scan".into(),
                base.display().to_string(),
                "--param".into(),
                "controller.k".into(),
            ],
            "--values",
        ),
        (
            vec![
                "scan".into(),
                base.display().to_string(),
                "--param".into(),
                "controller.k".into(),
                "--values".into(),
                "-1".into(),
            ],
            "controller.k",
        ),
        (
            vec!["compare".into(), "no_such_comparison".into()],
            "no such file",
        ),
        (
            vec![
                "compare".into(),
                write_case(
                    t,
                    "scenario_number.toml",
                    "[compare]\n[[compare.run]]\nscenario = 3\n",
                ),
            ],
            "compare.run[0].scenario",
        ),
        (
            vec![
                "compare".into(),
                write_case(t, "inline_bad.toml", &inline_run("mine", &base, "-1.0")),
            ],
            "run \"mine\"`: `duration_s` = -1",
        ),
    ];
    for (args, needle) in cases {
        let o = brazo().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let bad = tmp(t, "bad_compare.toml");
    std::fs::write(&bad, "[compare]\nbase = \"seed000_table45_sliding\"\nvary = \"controller.lambda\"\nvalues = [1.0, -2.0]\n").unwrap();
    let o = brazo().arg("compare").arg(&bad).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("controller.lambda") && err.contains("-2"),
        "{err}"
    );
}

/// A parameter a law written as text declares is a scan key (`controller.param.kp`): the scan
/// of PD + gravity typed as text is the built-in's scan of `controller.kp`, row for row; an
/// undeclared name and a value outside the declared range are refused by name.
#[test]
fn a_declared_parameter_of_a_law_written_as_text_is_a_scan_key() {
    let t = "a_declared_parameter_of_a_law_written_as_text_is_a_scan_key";
    let custom = short(t, "custom_pd_gravity", 2.0);
    let built_in = short(t, "seed003_pd", 2.0);
    let values = ["--values", "5,20,80"];
    let a = scan_csv(
        &custom,
        &[&["--param", "controller.param.kp"][..], &values[..]].concat(),
        &tmp(t, "custom.csv"),
    );
    let b = scan_csv(
        &built_in,
        &[&["--param", "controller.kp"][..], &values[..]].concat(),
        &tmp(t, "built_in.csv"),
    );
    assert_eq!(a.len(), 1 + 3 * 3, "{a:?}");
    assert_eq!(a, b);
    // The gain matters: the three runs differ.
    let settle = col(&a, "l2_rad");
    assert_ne!(a[1][settle], a[7][settle]);
    for (param, words) in [
        (
            "controller.param.nope",
            "declares no `nope`; it declares kp, kv",
        ),
        ("controller.param.kv", "as declared"),
    ] {
        let o = brazo()
            .arg("scan")
            .arg(&custom)
            .args(["--param", param, "--values", "1,500"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(words), "{param}: {err}");
    }
}
