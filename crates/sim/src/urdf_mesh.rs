//! The meshes an arm's URDF visuals name (`<mesh filename="…">`), found and read for drawing
//! (the dynamics never read them). A mesh is looked for, in this order:
//!
//! 1. in the scenario's `[binary_files]` (its bytes, base64) or `[files]` (an ASCII STL's
//!    text), under the name the URDF gives it — how an arm opened in the app, a saved starter
//!    scenario and a link carry their meshes;
//! 2. on disk beside the URDF file, natively: `package://PKG/PATH` is `PATH` under the nearest
//!    directory named `PKG` above the URDF's (a ROS package, or example-robot-data's tree, whose
//!    URDFs name `package://example-robot-data/robots/…`), or under a `PKG` directory beside
//!    one of them; `file://PATH` is `PATH`; any other name is relative to the URDF's directory;
//!    failing those, the file's own name in the URDF's directory, its `meshes/` or `../meshes/`.
//!
//! Brazo draws STL meshes ([`brazo_rbd::read_stl`]); any other format (COLLADA `.dae`, OBJ) is
//! named as not drawn, and the view draws that link as a capsule.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use brazo_rbd::TriMesh;

/// A mesh as found for drawing: its triangles, or why it is not drawn.
pub type MeshFound = Result<Arc<TriMesh>, String>;

/// Largest mesh file read from disk: a binary STL of [`brazo_rbd::MAX_TRIANGLES`].
const MAX_FILE_BYTES: u64 = 84 + 50 * brazo_rbd::MAX_TRIANGLES as u64;

/// Where the meshes of a URDF are looked for: the files a scenario carries, and the URDF's
/// directory on disk (none for a bundled arm or a text the scenario carries).
#[derive(Clone, Debug, Default)]
pub struct MeshPlaces {
    /// `[binary_files]`.
    pub binary: BTreeMap<String, Arc<[u8]>>,
    /// `[files]` (text).
    pub text: BTreeMap<String, String>,
    /// The URDF file's directory.
    pub dir: Option<PathBuf>,
}

/// Finds and reads every mesh the URDF `text` names (see the module's doc), by the name the
/// file gives it.
pub fn load_meshes(text: &str, places: &MeshPlaces) -> BTreeMap<String, MeshFound> {
    brazo_rbd::mesh_files(text)
        .into_iter()
        .map(|name| {
            let found = load_mesh(&name, places);
            (name, found)
        })
        .collect()
}

fn load_mesh(name: &str, places: &MeshPlaces) -> MeshFound {
    let read = |bytes: &[u8], from: &str| {
        brazo_rbd::read_stl(bytes)
            .map(Arc::new)
            .map_err(|e| format!("{from}: {e}"))
    };
    if let Some(bytes) = places.binary.get(name) {
        return read(bytes, name);
    }
    if let Some(text) = places.text.get(name) {
        return read(text.as_bytes(), name);
    }
    if !is_stl(name) {
        let ext = Path::new(name)
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_else(|| "without an extension".into());
        return Err(format!(
            "{name}: a mesh {ext}, which Brazo does not draw (STL only): drawn as a capsule"
        ));
    }
    let Some(dir) = places.dir.as_deref() else {
        return Err(format!(
            "{name}: not carried with the arm (drop the STL files with the URDF, or open the \
             URDF from its directory): drawn as a capsule"
        ));
    };
    let Some(path) = find_on_disk(name, dir) else {
        return Err(format!(
            "{name}: not found beside {} (nor in its meshes/ or ../meshes/): drawn as a capsule",
            dir.display()
        ));
    };
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    if size > MAX_FILE_BYTES {
        return Err(format!(
            "{}: {size} bytes, more than a mesh of {} triangles (decimate it)",
            path.display(),
            brazo_rbd::MAX_TRIANGLES
        ));
    }
    match std::fs::read(&path) {
        Ok(bytes) => read(&bytes, &path.display().to_string()),
        Err(e) => Err(format!("cannot read {}: {e}", path.display())),
    }
}

/// The STL meshes the URDF `text` names, for a scenario to carry in `[binary_files]`: each
/// from the files `given` with the URDF (matched by file name, [`same_file_name`]: a drop of
/// the URDF and its meshes together) or else, where `dir` (the URDF's directory) is given,
/// read from the disk beside it ([`find_on_disk`]); by the name the URDF gives it. What is
/// neither given nor found is left out (the view then says why, [`load_meshes`]).
pub fn gather(
    text: &str,
    given: &[(String, Arc<[u8]>)],
    dir: Option<&Path>,
) -> BTreeMap<String, Arc<[u8]>> {
    let mut out = BTreeMap::new();
    for name in brazo_rbd::mesh_files(text) {
        if !is_stl(name.as_str()) {
            continue;
        }
        if let Some((_, bytes)) = given.iter().find(|(f, _)| same_file_name(&name, f)) {
            out.insert(name, bytes.clone());
            continue;
        }
        let Some(path) = dir.and_then(|d| find_on_disk(&name, d)) else {
            continue;
        };
        let small = std::fs::metadata(&path).is_ok_and(|m| m.len() <= MAX_FILE_BYTES);
        if let Some(bytes) = small.then(|| std::fs::read(&path).ok()).flatten() {
            out.insert(name, Arc::from(bytes));
        }
    }
    out
}

/// Whether a mesh's name is an STL file's (by its extension, in any case).
pub fn is_stl(name: &str) -> bool {
    Path::new(name)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"))
}

/// The file a mesh `name` is on disk, for a URDF in `dir` (see the module's doc).
pub fn find_on_disk(name: &str, dir: &Path) -> Option<PathBuf> {
    let mut candidates = Vec::new();
    let rel = if let Some(rest) = name.strip_prefix("package://") {
        let (pkg, path) = rest.split_once('/').unwrap_or((rest, ""));
        // Up to 12 directories up: a package's URDFs sit a few levels below its root.
        for a in dir.ancestors().take(12) {
            if a.file_name().is_some_and(|f| f == pkg) {
                candidates.push(a.join(path));
            }
            candidates.push(a.join(pkg).join(path));
        }
        path
    } else if let Some(path) = name.strip_prefix("file://") {
        candidates.push(PathBuf::from(path));
        path
    } else {
        candidates.push(dir.join(name));
        name
    };
    if let Some(file) = Path::new(rel).file_name() {
        candidates.push(dir.join(file));
        candidates.push(dir.join("meshes").join(file));
        if let Some(parent) = dir.parent() {
            candidates.push(parent.join("meshes").join(file));
        }
    }
    candidates.into_iter().find(|p| p.is_file())
}

/// The mesh a dropped file of `file_name` is, for a mesh the URDF names `name`: the same file
/// name, in any case (a browser's drop gives names without directories).
pub fn same_file_name(name: &str, file_name: &str) -> bool {
    let base = |s: &str| {
        s.rsplit(['/', '\\'])
            .next()
            .unwrap_or(s)
            .to_ascii_lowercase()
    };
    base(name) == base(file_name)
}

/// `[binary_files]` in a scenario: each file's bytes as standard base64 (RFC 4648 §4).
pub(crate) mod base64_files {
    use std::collections::BTreeMap;
    use std::sync::Arc;

    use base64::Engine as _;
    use serde::{Deserialize, Deserializer, Serializer};

    const B64: base64::engine::GeneralPurpose = base64::engine::general_purpose::STANDARD;

    pub fn serialize<S: Serializer>(
        files: &BTreeMap<String, Arc<[u8]>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_map(files.iter().map(|(k, v)| (k, B64.encode(v))))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<BTreeMap<String, Arc<[u8]>>, D::Error> {
        let text = BTreeMap::<String, String>::deserialize(d)?;
        text.into_iter()
            .map(|(k, v)| {
                let clean: String = v.chars().filter(|c| !c.is_whitespace()).collect();
                B64.decode(clean.as_bytes())
                    .map(|b| (k.clone(), Arc::from(b)))
                    .map_err(|e| {
                        serde::de::Error::custom(format!(
                            "binary_files.\"{k}\" is not base64 (RFC 4648, standard alphabet): {e}"
                        ))
                    })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_names_resolve_under_the_package_directory_above_the_urdf() {
        let root = std::env::temp_dir().join(format!("brazo-mesh-{}", std::process::id()));
        let urdf_dir = root.join("example-robot-data/robots/arm_description/urdf");
        let mesh_dir = root.join("example-robot-data/robots/arm_description/meshes");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        std::fs::create_dir_all(&mesh_dir).unwrap();
        std::fs::write(mesh_dir.join("link1.stl"), b"x").unwrap();
        let name = "package://example-robot-data/robots/arm_description/meshes/link1.stl";
        assert_eq!(
            find_on_disk(name, &urdf_dir),
            Some(root.join("example-robot-data/robots/arm_description/meshes/link1.stl"))
        );
        // A package path that matches nothing falls back on the file's name in ../meshes.
        assert_eq!(
            find_on_disk("package://other/meshes/link1.stl", &urdf_dir),
            Some(mesh_dir.join("link1.stl"))
        );
        assert_eq!(
            find_on_disk("package://other/meshes/link9.stl", &urdf_dir),
            None
        );
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn dropped_files_match_by_their_name_in_any_case() {
        assert!(same_file_name("package://p/meshes/Link1.STL", "link1.stl"));
        assert!(same_file_name("meshes\\base.stl", "base.stl"));
        assert!(!same_file_name("package://p/meshes/link1.stl", "link2.stl"));
        assert!(is_stl("a/B.StL") && !is_stl("a/b.dae") && !is_stl("stl"));
    }
}
