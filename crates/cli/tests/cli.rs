//! The `brazo` binary: the CSV contract, the tables, the sweep and the error paths.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] fns unwrap too

use std::path::PathBuf;
use std::process::Command;

fn brazo() -> Command {
    Command::new(env!("CARGO_BIN_EXE_brazo"))
}

fn assets(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenarios")
        .join(name)
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// `brazo run` of law (19) (`seed000_table45_ctrl19`) at step `step_s` with `--csv`: the
/// output and the CSV's path.
fn run_ctrl19_at(step_s: &str, name: &str) -> (std::process::Output, PathBuf) {
    let scen = tmp(&format!("{name}.toml"));
    let text = std::fs::read_to_string(assets("seed000_table45_ctrl19.toml"))
        .unwrap()
        .replace("step_s = 1e-4", &format!("step_s = {step_s}"));
    std::fs::write(&scen, text).unwrap();
    let csv = tmp(&format!("{name}.csv"));
    let o = brazo()
        .arg("run")
        .arg(&scen)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    (o, csv)
}

fn short_scenario(name: &str, duration_s: f64) -> PathBuf {
    let text = std::fs::read_to_string(assets(name)).unwrap();
    let text = text
        .lines()
        .map(|l| {
            if l.starts_with("duration_s") {
                format!("duration_s = {duration_s}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let p = tmp(&format!("short_{name}"));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn run_writes_the_documented_csv() {
    let scen = short_scenario("seed000_table45_sliding.toml", 0.1);
    let out = tmp("run.csv");
    let o = brazo()
        .args(["run"])
        .arg(&scen)
        .arg("--csv")
        .arg(&out)
        .args(["--every", "10"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("effort_Nm2s")
            && stdout
                .lines()
                .filter(|l| l.trim_start().starts_with('1') || l.trim_start().starts_with('2'))
                .count()
                >= 2,
        "{stdout}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q1,q2,dq1,dq2,qref1,qref2,tau_cmd1,tau_cmd2,tau1,tau2,V,Vdot"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // 1000 steps of 0.1 ms, a row every 10 steps, t = 0 and the final state included.
    assert_eq!(rows.len(), 101);
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[100][0] - 0.1).abs() < 1e-12);
    assert!((rows[0][1] - 30f64.to_radians()).abs() < 1e-12, "radians");
    for r in &rows {
        assert_eq!(r.len(), 13);
        // V = ½ SᵀS ≥ 0 for the sliding law.
        assert!(r[11] >= 0.0);
    }
}

/// An arm read from URDF beside the scenario (the bundled UR5's text, copied): `brazo run`
/// reads the file relative to the scenario, and the CSV has one column group a joint (six).
#[test]
fn run_reads_a_urdf_file_beside_the_scenario() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("urdf_beside");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("arm.urdf"), brazo_rbd::bundled("ur5").unwrap()).unwrap();
    let text = std::fs::read_to_string(assets("urdf_ur5_pd_gravity.toml"))
        .unwrap()
        .replace("urdf = \"ur5\"", "urdf = \"arm.urdf\"")
        .replace("duration_s = 3.0", "duration_s = 0.05");
    std::fs::write(dir.join("scenario.toml"), text).unwrap();
    let out = dir.join("run.csv");
    let o = brazo()
        .current_dir(std::env::temp_dir())
        .arg("run")
        .arg(dir.join("scenario.toml"))
        .arg("--csv")
        .arg(&out)
        .args(["--every", "10"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 5 * 6 + 2, "{header:?}");
    assert_eq!(header[6], "q6");
    assert_eq!(csv.lines().count(), 1 + 11);
}

#[test]
fn csv_is_reproducible_byte_for_byte() {
    let scen = short_scenario("seed003_table2_tau_a.toml", 0.2);
    let (a, b) = (tmp("a.csv"), tmp("b.csv"));
    for p in [&a, &b] {
        assert!(brazo()
            .arg("run")
            .arg(&scen)
            .arg("--csv")
            .arg(p)
            .output()
            .unwrap()
            .status
            .success());
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn tables_prints_every_table_with_verdicts() {
    let o = brazo().arg("tables").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    for t in [
        "Seed 000 Table 1",
        "Seed 000 Table 2",
        "Seed 000 Table 3",
        "Seed 000 Table 4",
        "Seed 000 Table 5",
        "Seed 003 L2 norm (31)",
    ] {
        assert!(s.contains(&format!("== {t} ==")), "missing {t}");
    }
    // Table 1: 9 runs x 2 joints x (integral, held-torque model); Table 2: 4 x 4; Table 3:
    // 4 x 6 (reaching, settling to 0.05 rad and to 0.05 deg); Table 4: 12 (with the model);
    // Table 5: 6; L2: 7;
    // rule (30): 4 x 3.
    let cells = s
        .lines()
        .filter(|l| {
            ["agrees", "close", "differs", "Brazo only"]
                .iter()
                .any(|v| l.ends_with(v))
        })
        .count();
    assert_eq!(cells, 36 + 16 + 24 + 12 + 6 + 7 + 12, "{s}");
    assert!(s.contains("Findings:"));
    assert!(s.contains("Seed 003 rule (30), delta = 0.85 omega"));
}

/// The README's findings are what `brazo tables` computes now (from runs), and docs/seeds.md's
/// errata block is the hand-kept `seeds::ERRATA` as `brazo tables --errata` prints it: this
/// keeps the files current; it checks no erratum against the seeds.
#[test]
fn readme_findings_and_errata_match_brazo_tables() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for (file, flag) in [("README.md", "--findings"), ("docs/seeds.md", "--errata")] {
        let o = brazo().args(["tables", flag]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let want = String::from_utf8(o.stdout).unwrap();
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        let begin = format!("<!-- brazo tables {flag}: begin -->\n");
        let end = format!("<!-- brazo tables {flag}: end -->");
        let start = text
            .find(&begin)
            .unwrap_or_else(|| panic!("{file}: no {begin}"))
            + begin.len();
        let stop = text[start..]
            .find(&end)
            .unwrap_or_else(|| panic!("{file}: no {end}"))
            + start;
        assert!(
            text[start..stop] == want,
            "{file} is out of date: regenerate the block with `brazo tables {flag}` \
             (scripts/update_findings.sh)\n--- {file} ---\n{}\n--- brazo tables {flag} ---\n{want}",
            &text[start..stop]
        );
    }
}

#[test]
fn sweep_maps_the_grid() {
    let scen = short_scenario("seed000_ic_sweep_ctrl23.toml", 0.5);
    let out = tmp("sweep.csv");
    let o = brazo()
        .arg("sweep")
        .arg(&scen)
        .args(["--grid", "3", "--threads", "2", "--csv"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "q1_0,q2_0,settled,settling_s,cell,grid");
    assert_eq!(lines.len(), 10);
    assert_eq!(
        lines[1].split(',').take(2).collect::<Vec<_>>(),
        ["-180", "-180"]
    );
    // The centre (0, 0) starts on the reference: it settles at once.
    assert!(lines[5].starts_with("0,0,true,"), "{}", lines[5]);
    assert!(lines[5].ends_with(",4,3"), "{}", lines[5]);
}

/// `brazo merge FILES --csv OUT` (it must succeed): the merged CSV's text.
fn merged(files: &[PathBuf], out: &std::path::Path) -> String {
    let o = brazo()
        .arg("merge")
        .args(files)
        .arg("--csv")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

/// `brazo sweep --grid N [--joints I,J] [--engine E]` of `scen`: the CSV's text (the run must succeed).
fn sweep_csv(scen: &std::path::Path, name: &str, args: &[&str]) -> String {
    let out = tmp(&format!("{name}.csv"));
    let o = brazo()
        .arg("sweep")
        .arg(scen)
        .args(args)
        .arg("--csv")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read_to_string(&out).unwrap()
}

/// `--joints I,J` maps any two joints (here of seed 003's three-joint arm and of the UR5 read
/// from URDF), the others starting where the scenario starts them: its columns name the
/// joints, `--joints 1,2` is the default map byte for byte, `--joints 3,1` is `--joints 1,3`
/// transposed, the batch engine gives the scalar engine's bytes, shards of it merge (and do
/// not merge with another pair's), and a joint the arm lacks is refused by name.
#[test]
fn sweep_maps_any_two_joints() {
    let scen = short_scenario("seed003_table2_tau_b.toml", 4.0);
    let grid = ["--grid", "5", "--threads", "2"];
    let plain = sweep_csv(&scen, "joints_default", &grid);
    let one_two = sweep_csv(
        &scen,
        "joints_12",
        &[&grid[..], &["--joints", "1,2"]].concat(),
    );
    assert_eq!(plain, one_two, "--joints 1,2 is the default map");
    let a = sweep_csv(
        &scen,
        "joints_13",
        &[&grid[..], &["--joints", "1,3"]].concat(),
    );
    let b = sweep_csv(
        &scen,
        "joints_31",
        &[&grid[..], &["--joints", "3,1"]].concat(),
    );
    assert!(
        a.starts_with("q1_0,q3_0,settled,settling_s,cell,grid\n"),
        "{a}"
    );
    assert!(b.starts_with("q3_0,q1_0,"), "{b}");
    assert_ne!(
        a, plain,
        "moving joint 3 instead of joint 2 changes the map"
    );
    let rows = |t: &str| -> Vec<Vec<String>> {
        t.lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (ra, rb) = (rows(&a), rows(&b));
    let settled = ra.iter().filter(|r| r[2] == "true").count();
    assert!(
        0 < settled && settled < 25,
        "a map with both outcomes: {settled} of 25 settled"
    );
    for i in 0..5 {
        for j in 0..5 {
            let (x, y) = (&ra[i * 5 + j], &rb[j * 5 + i]);
            assert_eq!((&x[0], &x[1]), (&y[1], &y[0]), "cell ({i}, {j})");
            assert_eq!(&x[2..4], &y[2..4], "cell ({i}, {j}): the same run");
        }
    }
    for engine in ["batch", "scalar"] {
        let e = sweep_csv(
            &scen,
            &format!("joints_13_{engine}"),
            &[&grid[..], &["--joints", "1,3", "--engine", engine]].concat(),
        );
        assert_eq!(e, a, "--engine {engine}");
    }
    // Shards of the map of joints 1 and 3 merge to it; with a shard of joints 1 and 2 they do not.
    let dir = tmp("joint_shards");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for i in 0..2 {
        let f = dir.join(format!("s{i}.csv"));
        let text = sweep_csv(
            &scen,
            &format!("joints_13_shard{i}"),
            &[
                &grid[..],
                &["--joints", "1,3", "--shard", &format!("{i}/2")],
            ]
            .concat(),
        );
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    assert_eq!(merged(&files, &dir.join("merged.csv")), a);
    let other = dir.join("other.csv");
    let text = sweep_csv(
        &scen,
        "joints_12_shard1",
        &[&grid[..], &["--shard", "1/2"]].concat(),
    );
    std::fs::write(&other, text).unwrap();
    let o = brazo()
        .arg("merge")
        .arg(&files[0])
        .arg(&other)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("shards of different sweeps"),
        "{err}"
    );
    // Refusals: a joint the arm lacks, the same joint twice, not two numbers.
    for (joints, says) in [
        ("1,4", "joint 4 is not one of this arm's joints 1 to 3"),
        ("2,2", "two different joints"),
        ("0,1", "numbered from 1"),
        ("1", "expected I,J"),
    ] {
        let o = brazo()
            .arg("sweep")
            .arg(&scen)
            .args(["--grid", "2", "--joints", joints])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(says),
            "--joints {joints}: {err}"
        );
    }
    // An arm read from URDF: the UR5's shoulder and elbow (joints 2 and 3).
    let ur5 = short_scenario("urdf_ur5_pd_gravity.toml", 0.05);
    let m = sweep_csv(&ur5, "joints_ur5", &["--grid", "2", "--joints", "2,3"]);
    assert!(m.starts_with("q2_0,q3_0,"), "{m}");
    assert_eq!(m.lines().count(), 5, "{m}");
}

/// `--engine batch` and `--engine scalar` write the same map byte for byte, for a law with
/// sampled sign switching too; `--engine batch` names what it cannot run.
#[test]
fn the_batch_engine_maps_what_the_scalar_one_maps() {
    for (name, secs) in [
        ("seed000_ic_sweep_ctrl23.toml", 1.0),
        ("seed000_table2_sliding_k3.toml", 0.6),
        ("seed003_table2_tau_b.toml", 0.4),
        // An arm read from URDF: the batch engine's tree lanes (`auto` takes the scalar one).
        ("urdf_ur5_pd_gravity.toml", 0.2),
    ] {
        let scen = short_scenario(name, secs);
        let mut maps = Vec::new();
        for engine in ["batch", "scalar"] {
            let out = tmp(&format!("engine_{engine}_{name}.csv"));
            let o = brazo()
                .arg("sweep")
                .arg(&scen)
                .args(["--grid", "7", "--engine", engine, "--csv"])
                .arg(&out)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr).to_string();
            assert!(o.status.success(), "{err}");
            assert!(err.contains(&format!("{engine} engine")), "{err}");
            maps.push(std::fs::read(&out).unwrap());
        }
        assert_eq!(maps[0], maps[1], "{name}: the engines' maps differ");
    }
    let text = std::fs::read_to_string(assets("seed000_ic_sweep_ctrl23.toml"))
        .unwrap()
        .replace("kind = \"rk4\"", "kind = \"dopri5\"");
    let p = tmp("dopri_sweep.toml");
    std::fs::write(&p, text).unwrap();
    let o = brazo()
        .arg("sweep")
        .arg(&p)
        .args(["--grid", "2", "--engine", "batch"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("Dormand-Prince"), "{err}");
    let o = brazo()
        .arg("sweep")
        .arg(short_scenario("urdf_ur5_pd_gravity.toml", 0.05))
        .args(["--grid", "2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("scalar engine (an arm on the tree algorithms: its lanes are no faster)"),
        "{err}"
    );
}

/// `--engine gpu` draws the CPU's map by class on the adapter it finds (lavapipe here) and
/// names it; it refuses, saying why, a scenario with no GPU form and `--numerics fast`;
/// `--engine cpu` is the batch engine's map byte for byte.
#[test]
fn the_gpu_engine_maps_the_cpus_classes_and_says_what_it_cannot_run() {
    let scen = short_scenario("seed000_ic_sweep_ctrl23.toml", 1.0);
    let mut maps: Vec<String> = ["cpu", "batch"]
        .iter()
        .map(|e| {
            sweep_csv(
                &scen,
                &format!("engine_{e}_ctrl23"),
                &["--grid", "7", "--engine", e],
            )
        })
        .collect();
    let out = tmp("engine_gpu_ctrl23.csv");
    let o = brazo()
        .arg("sweep")
        .arg(&scen)
        .args(["--grid", "7", "--engine", "gpu", "--csv"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "gpu: {err}");
    assert!(
        err.contains("on the GPU (GPU, ") && err.contains("f32"),
        "{err}"
    );
    maps.push(std::fs::read_to_string(&out).unwrap());
    assert_eq!(
        maps[0], maps[1],
        "--engine cpu is not the batch engine's map"
    );
    let settled = |csv: &str| -> Vec<String> {
        csv.lines()
            .skip(1)
            .map(|l| l.split(',').nth(2).unwrap().to_string())
            .collect()
    };
    assert_eq!(
        settled(&maps[0]),
        settled(&maps[2]),
        "the GPU's classes differ"
    );
    // A [plant] unlike the model has a GPU form; a [disturbance] has none yet.
    let o = brazo()
        .args([
            "sweep",
            "seed003_pid_payload",
            "--grid",
            "2",
            "--engine",
            "gpu",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let disturbed = tmp("disturbed.toml");
    std::fs::write(
        &disturbed,
        std::fs::read_to_string(assets("seed003_pid_payload.toml")).unwrap()
            + "\n[disturbance]\nkind = \"step\"\namplitude_nm = [1.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let disturbed = disturbed.to_string_lossy().into_owned();
    for (args, why) in [
        (vec![disturbed.as_str()], "[disturbance]"),
        (
            vec!["feeding_circle", "--numerics", "fast"],
            "--numerics fast",
        ),
    ] {
        let o = brazo()
            .arg("sweep")
            .args(&args)
            .args(["--grid", "2", "--engine", "gpu"])
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{args:?}: {err}");
    }
}

/// `--numerics fast` (the batch engine's fast sines and cosines) draws the same map as the exact
/// one here, says so on stderr, and is refused with `--engine scalar`.
#[test]
fn the_fast_numerics_draws_the_same_map_and_needs_the_batch_engine() {
    let scen = short_scenario("seed000_ic_sweep_ctrl23.toml", 1.0);
    let mut maps = Vec::new();
    for numerics in ["exact", "fast"] {
        let out = tmp(&format!("trig_{numerics}.csv"));
        let o = brazo()
            .arg("sweep")
            .arg(&scen)
            .args([
                "--grid",
                "9",
                "--engine",
                "batch",
                "--numerics",
                numerics,
                "--csv",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{err}");
        assert_eq!(err.contains("fast numerics"), numerics == "fast", "{err}");
        maps.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(maps[0], maps[1], "--numerics fast changed the map");
    let o = brazo()
        .arg("sweep")
        .arg(&scen)
        .args(["--grid", "2", "--engine", "scalar", "--numerics", "fast"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--numerics fast is the batch engine's"),
        "{err}"
    );
}

/// `--shard I/S`: the shards' CSVs concatenated (header once) are the unsharded map byte for
/// byte; `brazo merge` joins them in any order and refuses gaps, overlaps and mixed grids.
#[test]
fn sharded_sweeps_concatenate_to_the_whole_map_and_merge_checks_them() {
    let dir = tmp("shards");
    std::fs::create_dir_all(&dir).unwrap();
    let scen = short_scenario("seed000_ic_sweep_ctrl23.toml", 0.2);
    let sweep = |extra: &[&str], out: &std::path::Path| {
        let o = brazo()
            .arg("sweep")
            .arg(&scen)
            .args(["--grid", "4", "--threads", "1"])
            .args(extra)
            .arg("--csv")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let whole = dir.join("whole.csv");
    sweep(&[], &whole);
    let whole_text = std::fs::read_to_string(&whole).unwrap();
    // 16 cells in 3 shards (5, 5, 6) and in 20 shards (some empty).
    for count in [3, 20] {
        let mut joined = String::new();
        let mut files = Vec::new();
        for i in 0..count {
            let f = dir.join(format!("s{count}_{i}.csv"));
            sweep(&["--shard", &format!("{i}/{count}")], &f);
            let text = std::fs::read_to_string(&f).unwrap();
            let mut lines = text.lines();
            let header = lines.next().unwrap();
            if joined.is_empty() {
                joined.push_str(header);
                joined.push('\n');
            }
            for l in lines {
                joined.push_str(l);
                joined.push('\n');
            }
            files.push(f);
        }
        assert_eq!(joined, whole_text, "{count} shards concatenated");
        // Merged in reverse order: the same bytes.
        files.reverse();
        let out = dir.join(format!("merged{count}.csv"));
        assert_eq!(merged(&files, &out), whole_text);
    }
    let merge_err = |files: &[std::path::PathBuf]| {
        let o = brazo().arg("merge").args(files).output().unwrap();
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    // A missing shard: the gap is named by its cells.
    let e = merge_err(&[dir.join("s3_0.csv"), dir.join("s3_2.csv")]);
    assert!(e.contains("cells missing") && e.contains("5-9"), "{e}");
    // The same shard twice: an overlap, with both files.
    let e = merge_err(&[
        dir.join("s3_0.csv"),
        dir.join("s3_1.csv"),
        dir.join("s3_1.csv"),
        dir.join("s3_2.csv"),
    ]);
    assert!(e.contains("appear twice") && e.contains("s3_1.csv"), "{e}");
    // Another grid, and a file that is not a sweep.
    let other = dir.join("grid3.csv");
    let o = brazo()
        .arg("sweep")
        .arg(&scen)
        .args(["--grid", "3", "--threads", "1", "--csv"])
        .arg(&other)
        .output()
        .unwrap();
    assert!(o.status.success());
    let e = merge_err(&[dir.join("s3_0.csv"), other]);
    assert!(e.contains("different sweeps"), "{e}");
    let not_sweep = dir.join("not_sweep.csv");
    std::fs::write(&not_sweep, "a,b\n1,2\n").unwrap();
    let e = merge_err(&[not_sweep]);
    assert!(e.contains("not a `brazo sweep` CSV"), "{e}");
    // Bad shards are refused before anything runs.
    for bad in ["3/3", "0/0", "a/b", "1", "2/1"] {
        let o = brazo()
            .arg("sweep")
            .arg(&scen)
            .args(["--grid", "4", "--shard", bad])
            .output()
            .unwrap();
        assert!(!o.status.success(), "--shard {bad} was accepted");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("--shard"), "{e}");
    }
}

#[test]
fn errors_exit_nonzero_with_one_clear_line() {
    let o = brazo()
        .args(["run", "/nonexistent/x.toml"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.starts_with("error: /nonexistent/x.toml: no such file, and no preset"),
        "{e}"
    );
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");

    let bad = tmp("bad.toml");
    std::fs::write(
        &bad,
        "duration_s = 1.0\n[robot]\nmodel = \"planar2\"\nmass = 3\n[reference]\nkind = \"setpoint\"\n\
         [controller]\nkind = \"pd_gravity\"\n",
    )
    .unwrap();
    let o = brazo().arg("run").arg(&bad).output().unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("line 4, column 1") && e.contains("mass"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");

    // A diverging run: exit 1, the error says when and what to change, CSV rows are kept.
    let (o, csv) = run_ctrl19_at("1e-3", "div");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("diverged at t =") && e.contains("RK4 needs step_s <"),
        "{e}"
    );
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 2);
}

#[test]
fn presets_can_be_named_without_a_path() {
    let o = brazo()
        .args(["run", "seed000_table45_ctrl23"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A file the user names is read as that file: a directory or a non-UTF-8 file is an error,
/// never the embedded preset of the same name.
#[test]
fn named_files_are_never_replaced_by_presets() {
    let dir = tmp("seed000_table45_ctrl23.toml");
    std::fs::create_dir_all(&dir).unwrap();
    let o = brazo().arg("run").arg(&dir).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("cannot read"), "{e}");
    let bin = tmp("feeding_circle.toml");
    std::fs::write(&bin, [0xff_u8, 0xfe, 0x00]).unwrap();
    let o = brazo().arg("run").arg(&bin).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("UTF-8"), "{e}");
    // A relative path with a directory part that does not exist is not a preset either.
    let o = brazo()
        .args(["run", "no/seed000_table45_ctrl23"])
        .output()
        .unwrap();
    assert!(!o.status.success());
}

/// `brazo tables | head -1`: the closed pipe ends the program quietly (exit 0, no panic).
#[test]
fn closed_pipe_ends_quietly() {
    use std::io::BufRead as _;
    let mut child = brazo()
        .arg("tables")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut first = String::new();
    std::io::BufReader::new(stdout)
        .read_line(&mut first)
        .unwrap();
    // The reader is dropped here: the pipe closes after one line.
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

/// `brazo params` lists every declared key with its unit, range and default; every key used by
/// a preset is among them.
#[test]
fn params_lists_every_declared_key() {
    let o = brazo().arg("params").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for want in [
        "controller (sliding)",
        "lambda",
        "rad/s²",
        "reference (tip_circle)",
        "period_s",
        "[0.05, 10000] s",
        "q_rad | q_deg",
        "0.85·√τmax/2 (rule 30)",
    ] {
        assert!(text.contains(want), "{want:?} missing from\n{text}");
    }
    for (_, preset) in brazo_sim::presets::PRESETS {
        for line in preset.lines() {
            let Some((key, _)) = line.split_once('=') else {
                continue;
            };
            let key = key.trim();
            if ["name", "description", "kind", "model"].contains(&key) {
                continue;
            }
            assert!(text.contains(key), "preset key {key} is not declared");
        }
    }
}

/// The CSV is written by a thread of its own: when the run diverges, every row before the
/// failing step is in the file (here more than one of its 256-row batches), in order.
#[test]
fn a_diverging_run_keeps_every_row_before_the_failure() {
    let (o, csv) = run_ctrl19_at("5.8e-4", "div_late");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    let step: usize = e
        .split("(step ")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no failing step in {e}"));
    assert!(step > 600, "the run should fail late: {e}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let times: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    // One row per step before the failing one: steps 0 … step − 1.
    assert_eq!(times.len(), step, "{e}");
    for (k, t) in times.iter().enumerate() {
        assert!((t - k as f64 * 5.8e-4).abs() < 1e-12, "row {k}: t = {t}");
    }
}

/// A CSV that cannot be written ends the run with the writer's error (not a hang, not a
/// silent success).
#[cfg(target_os = "linux")]
#[test]
fn a_csv_that_cannot_be_written_is_an_error() {
    let o = brazo()
        .args(["run", "seed000_table45_ctrl23", "--csv", "/dev/full"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("No space left on device"), "{e}");
}

fn dynamics(args: &[&str]) -> std::process::Output {
    brazo().arg("dynamics").args(args).output().unwrap()
}

fn json(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:e}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// `brazo dynamics`: the JSON contract, and physics through it: under `τ = g` the arm at rest
/// does not accelerate, under `τ = bias + M eₖ` it accelerates by `eₖ`.
#[test]
fn dynamics_prints_m_bias_g_and_aba_as_json() {
    let q = "0.3,-1.1,0.8,0.2,-0.5,1.4";
    let out = json(&dynamics(&[
        "ur5",
        "--q",
        q,
        "--dq",
        "0.5,0.1,-0.3,1.0,0.2,-0.7",
    ]));
    let joints: Vec<&str> = out["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    assert_eq!(joints[0], "shoulder_pan_joint");
    assert_eq!(joints.len(), 6);
    let m: Vec<Vec<f64>> = out["m"].as_array().unwrap().iter().map(floats).collect();
    for r in 0..6 {
        assert!(m[r][r] > 0.0);
        for c in 0..6 {
            assert_eq!(m[r][c], m[c][r], "M symmetric");
        }
    }
    let g = floats(&out["g"]);
    let rest = json(&dynamics(&["ur5", "--q", q, "--tau", &list(&g)]));
    assert!(
        floats(&rest["ddq"]).iter().all(|a| a.abs() < 1e-9),
        "{rest}"
    );
    let bias = floats(&out["bias"]);
    let tau: Vec<f64> = (0..6).map(|r| bias[r] + m[r][2]).collect();
    let dq = "0.5,0.1,-0.3,1.0,0.2,-0.7";
    let pushed = floats(
        &json(&dynamics(&[
            "ur5",
            "--q",
            q,
            "--dq",
            dq,
            "--tau",
            &list(&tau),
        ]))["ddq"],
    );
    for (k, a) in pushed.iter().enumerate() {
        let want = if k == 2 { 1.0 } else { 0.0 };
        assert!((a - want).abs() < 1e-9, "ddq {pushed:?}");
    }
    // A file by path; a bundled Panda locks its fingers (7 joints).
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots/double_pendulum.urdf");
    let pendulum = json(&dynamics(&[path.to_str().unwrap()]));
    assert_eq!(pendulum["joints"].as_array().unwrap().len(), 2);
    assert_eq!(
        json(&dynamics(&["panda"]))["joints"]
            .as_array()
            .unwrap()
            .len(),
        7
    );
}

#[test]
fn dynamics_refuses_bad_input_clearly() {
    let err = |o: std::process::Output| {
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = err(dynamics(&["ur5", "--q", "1,2,3"]));
    assert!(
        e.contains("--q has 3 values") && e.contains("6 joints") && e.contains("wrist_3_joint"),
        "{e}"
    );
    let e = err(dynamics(&["nowhere_arm"]));
    assert!(e.contains("no bundled arm") && e.contains("ur5"), "{e}");
    let broken = tmp("broken.urdf");
    std::fs::write(&broken, "<robot name=\"x\">\n<link name=\"a\">\n</robot>\n").unwrap();
    let e = err(dynamics(&[broken.to_str().unwrap()]));
    assert!(e.contains("line 3") && e.contains("not XML"), "{e}");
    let e = err(dynamics(&["panda", "--lock", "panda_finger_joint1"]));
    assert!(e.contains("NAME=VALUE"), "{e}");
    let e = err(dynamics(&["panda", "--lock", "panda_finger_joint1=0.01"]));
    assert!(
        e.contains("panda_finger_joint2") && e.contains("mimic"),
        "{e}"
    );
}
