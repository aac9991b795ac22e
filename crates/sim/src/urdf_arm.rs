//! `[robot] model = "urdf"`: an arm read from a URDF file, or one of the arms bundled with
//! Brazo (`assets/robots/`, [`brazo_rbd::BUNDLED`]), run as a kinematic tree ([`TreeArm`]) in
//! the simulation compiled once for every joint count ([`MAX_JOINTS`]).
//!
//! ```toml
//! [robot]
//! model = "urdf"
//! urdf = "ur5"                      # a bundled arm, or a file relative to the scenario file
//! gravity_m_s2 = [0.0, 0.0, -9.81]  # optional: in the root link's frame (URDF's −z)
//! lock = ["panda_finger_joint1"]    # optional: joints held at 0 (folded into their parent)
//! tip = "tool0"                     # optional: the link whose origin is the tip path
//! ```
//!
//! The motor limits are the file's `effort` limits unless `torque_limit_nm` is written (a joint
//! without one, or with `effort = 0`, gets 1e6 N m: no limit in effect); the viscous friction
//! `B` is the file's `<dynamics damping>` (0 where it gives none) unless `friction_nm_s_rad` is
//! written. The file's text is
//! read once, when the scenario is read ([`UrdfSource`]); its parse is kept for the options it
//! was read with.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, OnceLock};

use brazo_rbd::{read_urdf, Urdf, UrdfOptions};

use crate::error::ConfigError;
use crate::params::{DefaultRule as D, ParamSpec, Range, Reader, Shape};
use crate::robot::{TreeArm, MAX_JOINTS};
use crate::urdf_mesh::{MeshFound, MeshPlaces};

/// The file or bundled arm (`[robot] urdf`).
pub const URDF_FILE: ParamSpec = ParamSpec::new(
    "urdf",
    "",
    Shape::Text,
    Range::closed(0.0, 0.0),
    D::Unset,
    "the arm's URDF: a file, relative to the scenario file, or a bundled arm \
     (ur5 | panda | so101 | double_pendulum | planar2 | cicese2 | buap3)",
);

/// Gravity of an arm read from a file.
pub const URDF_GRAVITY: ParamSpec = ParamSpec::new(
    "gravity_m_s2",
    "m/s²",
    Shape::Triple,
    Range::closed(-100.0, 100.0),
    D::Unset,
    "gravity in the URDF's root frame; default [0, 0, -9.81] (URDF's -z)",
);

/// Joints held still.
pub const URDF_LOCK: ParamSpec = ParamSpec::new(
    "lock",
    "",
    Shape::Words,
    Range::closed(0.0, 0.0),
    D::Unset,
    "joints held at 0 and folded into their parent's body (a gripper's fingers); \
     default: none (Panda's two fingers for the bundled panda)",
);

/// The tip link.
pub const URDF_TIP: ParamSpec = ParamSpec::new(
    "tip",
    "",
    Shape::Text,
    Range::closed(0.0, 0.0),
    D::Unset,
    "the link whose origin is the tip path; default the last link of the longest chain",
);

/// The keys of `[robot]` for `model = "urdf"` (besides the friction and motor limits, which
/// [`crate::scenario`] declares for every model).
pub const URDF_KEYS: [ParamSpec; 4] = [URDF_FILE, URDF_GRAVITY, URDF_LOCK, URDF_TIP];

/// The arm read from a text, or why not.
type Parse = Result<Arc<Urdf>, String>;

/// A URDF text as read for a scenario: what `urdf = "…"` named, and the file's text.
#[derive(Debug)]
pub struct UrdfSource {
    /// `[robot] urdf` as written.
    pub name: String,
    /// The file's text.
    pub text: Arc<str>,
    /// The last parse and the options it was read with.
    parsed: Mutex<Option<(UrdfOptions, Parse)>>,
    /// Where its meshes are looked for ([`crate::urdf_mesh`]).
    places: MeshPlaces,
    /// Its meshes, read when first asked for (drawing; a headless run never reads them).
    meshes: OnceLock<BTreeMap<String, MeshFound>>,
}

impl PartialEq for UrdfSource {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.text == other.text
    }
}

impl UrdfSource {
    pub fn new(name: &str, text: Arc<str>) -> Self {
        Self {
            name: name.to_string(),
            text,
            parsed: Mutex::new(None),
            places: MeshPlaces::default(),
            meshes: OnceLock::new(),
        }
    }

    /// The source whose meshes are looked for in `places`.
    pub fn with_mesh_places(mut self, places: MeshPlaces) -> Self {
        self.places = places;
        self.meshes = OnceLock::new();
        self
    }

    /// Where its meshes are looked for.
    pub fn mesh_places(&self) -> &MeshPlaces {
        &self.places
    }

    /// Every mesh the file's visuals name, by the name the file gives it: its triangles, or
    /// why it is not drawn (read on the first call).
    pub fn meshes(&self) -> &BTreeMap<String, MeshFound> {
        self.meshes
            .get_or_init(|| crate::urdf_mesh::load_meshes(&self.text, &self.places))
    }

    /// The mesh the file names `name`, where it was found and read.
    pub fn mesh(&self, name: &str) -> Option<Arc<brazo_rbd::TriMesh>> {
        self.meshes()
            .get(name)
            .and_then(|m| m.as_ref().ok())
            .cloned()
    }

    /// The arm read with `options` (parsed once for the same options).
    fn arm(&self, options: &UrdfOptions) -> Parse {
        let mut cache = match self.parsed.lock() {
            Ok(c) => c,
            Err(poisoned) => poisoned.into_inner(),
        };
        if let Some((o, r)) = cache.as_ref() {
            if o == options {
                return r.clone();
            }
        }
        let r = read_urdf(&self.text, options)
            .map(Arc::new)
            .map_err(|e| e.to_string());
        *cache = Some((options.clone(), r.clone()));
        r
    }
}

pub(crate) fn invalid(key: &str, message: String) -> ConfigError {
    ConfigError::Invalid {
        key: format!("robot.{key}"),
        message,
    }
}

/// Reads the text `urdf = "…"` names: a bundled arm by its name, else a file relative to
/// `base` (the scenario file's directory; the working directory when `None`). Its meshes are
/// looked for beside the file (see [`UrdfSource::with_mesh_places`]).
pub fn read_source(name: &str, base: Option<&std::path::Path>) -> Result<UrdfSource, ConfigError> {
    if let Some(text) = brazo_rbd::bundled(name) {
        return Ok(UrdfSource::new(name, Arc::from(text)));
    }
    let path = match base {
        Some(dir) => dir.join(name),
        None => std::path::PathBuf::from(name),
    };
    let bytes = std::fs::read(&path).map_err(|e| {
        let bundled: Vec<&str> = brazo_rbd::BUNDLED.iter().map(|(n, _)| *n).collect();
        invalid(
            "urdf",
            format!(
                "cannot read {}: {e} (a file relative to the scenario file, or a bundled arm: {})",
                path.display(),
                bundled.join(" | ")
            ),
        )
    })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        invalid(
            "urdf",
            format!("{} is not a text file (URDF is XML)", path.display()),
        )
    })?;
    let places = MeshPlaces {
        dir: path.parent().map(std::path::Path::to_path_buf),
        ..MeshPlaces::default()
    };
    Ok(UrdfSource::new(name, Arc::from(text)).with_mesh_places(places))
}

/// The options `[robot]` gives for reading the file.
fn options(r: &Reader<'_>, name: &str) -> Result<UrdfOptions, ConfigError> {
    let mut o = UrdfOptions::default();
    if let Some(g) = r.triple("gravity_m_s2")? {
        o.gravity_m_s2 = g;
    }
    o.lock = if r.is_set("lock") {
        r.words("lock")?.into_iter().map(|j| (j, 0.0)).collect()
    } else {
        brazo_rbd::default_lock(name)
    };
    o.tip = r.text("tip")?.map(str::to_string);
    Ok(o)
}

/// The arm of `[robot]` (`source` read for it), parsed with its options.
pub fn arm(r: &Reader<'_>, source: Option<&UrdfSource>) -> Result<Arc<Urdf>, ConfigError> {
    let name = r.text("urdf")?.ok_or_else(|| {
        invalid(
            "urdf",
            "model = \"urdf\" needs urdf = \"FILE\" or a bundled arm's name".into(),
        )
    })?;
    let options = options(r, name)?;
    let read;
    let source = match source {
        Some(s) if s.name == name => s,
        // Not read with the scenario (a key changed since): a bundled arm is at hand.
        _ => {
            read = read_source(name, None)?;
            &read
        }
    };
    source
        .arm(&options)
        .map_err(|e| invalid("urdf", format!("{name}: {e}")))
}

/// The number of joints of `[robot]`'s arm; 0 when it cannot be read (the error is
/// [`arm`]'s, which validation reports).
pub fn dof(r: &Reader<'_>, source: Option<&UrdfSource>) -> usize {
    arm(r, source).map(|a| a.model.dof()).unwrap_or(0)
}

/// The tree arm of `[robot]` with its motors: friction and limits as written, else the file's
/// damping and effort limits.
pub fn tree_arm(
    r: &Reader<'_>,
    source: Option<&UrdfSource>,
) -> Result<TreeArm<MAX_JOINTS>, ConfigError> {
    let urdf = arm(r, source)?;
    let n = urdf.model.dof();
    let friction = r
        .per_joint_opt("friction_nm_s_rad", n)?
        .unwrap_or_else(|| urdf.damping.clone());
    let limits = match r.per_joint_opt("torque_limit_nm", n)? {
        Some(l) => l,
        None => urdf
            .limits
            .iter()
            .map(|l| l.effort.filter(|e| *e > 0.0).unwrap_or(1.0e6))
            .collect(),
    };
    // `lower = upper` (often both 0, as for a continuous joint written as revolute) is no limit.
    let range = urdf
        .limits
        .iter()
        .map(|l| match (l.lower, l.upper) {
            (Some(lo), Some(hi)) if lo < hi => Some([lo, hi]),
            _ => None,
        })
        .collect();
    TreeArm::new(urdf.model.clone(), "urdf", &friction, &limits)
        .map(|arm| {
            arm.with_position_limits(range)
                .with_visuals(urdf.visuals.clone())
        })
        .ok_or_else(|| {
            invalid(
                "urdf",
                format!("{n} joints: an arm has at most {MAX_JOINTS}"),
            )
        })
}
