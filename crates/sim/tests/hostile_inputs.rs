//! The corpus of hostile scenarios in `tests/hostile/`: every file must be refused with the
//! error its `# expect:` lines name (key, reason, line and column), never accepted, never a
//! panic, never a "divergence at step 0" that blames the step size.

use std::path::PathBuf;

fn corpus() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/hostile");
    let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{e}"));
            (p.display().to_string(), text)
        })
        .collect();
    files.sort();
    files
}

#[test]
fn every_hostile_scenario_gets_its_error() {
    let files = corpus();
    assert!(files.len() >= 20, "the corpus has {} files", files.len());
    for (path, text) in files {
        let expects: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("# expect: "))
            .collect();
        assert!(!expects.is_empty(), "{path} has no # expect: line");
        let err = match brazo_sim::load(&text) {
            Ok(_) => panic!("{path} was accepted"),
            Err(e) => e.to_string(),
        };
        for want in expects {
            assert!(err.contains(want), "{path}: expected {want:?} in\n{err}");
        }
        assert!(!err.contains("diverged"), "{path}: {err}");
    }
}
