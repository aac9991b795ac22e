//! Every WGSL file under `src/shaders` parses, validates, and translates to GLSL ES 3.0 (WebGL2).
// Test helpers: a failed unwrap is a failed test (clippy.toml only exempts #[test] fns).
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

fn shader_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/shaders");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .wgsl files in {}", dir.display());
    files
}

fn validate(path: &PathBuf) -> (naga::Module, naga::valid::ModuleInfo) {
    let source = std::fs::read_to_string(path).unwrap();
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    (module, info)
}

#[test]
fn every_shader_validates() {
    for path in shader_files() {
        validate(&path);
    }
}

#[test]
fn every_shader_translates_to_glsl_es_300() {
    for path in shader_files() {
        let (module, info) = validate(&path);
        assert!(
            !module.entry_points.is_empty(),
            "{}: no entry points",
            path.display()
        );
        for ep in &module.entry_points {
            let options = naga::back::glsl::Options {
                version: naga::back::glsl::Version::new_gles(300),
                ..naga::back::glsl::Options::default()
            };
            let pipeline_options = naga::back::glsl::PipelineOptions {
                shader_stage: ep.stage,
                entry_point: ep.name.clone(),
                multiview: None,
            };
            let mut out = String::new();
            let mut writer = naga::back::glsl::Writer::new(
                &mut out,
                &module,
                &info,
                &options,
                &pipeline_options,
                naga::proc::BoundsCheckPolicies::default(),
            )
            .unwrap_or_else(|e| panic!("{} {}: {e:?}", path.display(), ep.name));
            writer
                .write()
                .unwrap_or_else(|e| panic!("{} {}: {e:?}", path.display(), ep.name));
            assert!(
                out.contains("#version 300 es"),
                "{} {}",
                path.display(),
                ep.name
            );
        }
    }
}
