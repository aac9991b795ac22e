//! Reading URDF: a robot's links and joints into a [`Model`].
//!
//! Revolute, continuous (a revolute joint without position limits) and prismatic joints
//! become the model's joints, in depth-first order from the root link (children in the file's
//! order); fixed joints, and joints the caller locks at a value, fold their child link into
//! its parent's body (parallel-axis theorem, [`Body::fold`]). A link's `<inertial>` (origin
//! xyz/rpy, mass, inertia) is its body; links without one are massless. Joint origins
//! (`xyz`, `rpy`: `R = Rz(yaw) Ry(pitch) Rx(roll)`) and axes (`xyz`, default `1 0 0`) are read
//! as the URDF specification gives them; `<limit>` gives each joint's effort, position and
//! velocity limits, `<dynamics damping>` its viscous damping. Each link's `<visual>` (box,
//! cylinder, sphere or mesh, its origin and colour) is kept with the body it moves with
//! ([`Visual`]), for the views.
//!
//! Refused with one message naming the line and the link or joint: not XML, not a `<robot>`,
//! a binary file, a joint naming a missing link, a link with two parents, links not connected
//! to the root (a cycle), several roots, a floating or planar joint, an unknown joint type, a
//! mimic joint that is not locked, any number that is not finite, a negative mass, an inertia
//! that is not one (not symmetric, not positive semi-definite, the triangle inequality
//! broken), a zero axis, no movable joint, more than [`crate::MAX_JOINTS`].

use std::collections::HashMap;

use roxmltree::{Document, Node};
use thiserror::Error;

use crate::model::{Body, Joint, JointKind, Model, ModelError, Placement, Tip};
use crate::spatial::M3;

/// What a URDF file could not give.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct UrdfError {
    /// The line (1-based) the problem is on, where one is known.
    pub line: Option<u32>,
    /// What is wrong, naming the link or joint.
    pub message: String,
}

/// How to read a URDF file.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfOptions {
    /// Gravity in the root link's frame (m/s²); URDF's convention is `[0, 0, −9.81]`.
    pub gravity_m_s2: [f64; 3],
    /// Joints held at a value (rad or m) and folded into their parent's body.
    pub lock: Vec<(String, f64)>,
    /// The link whose origin is the tip; `None`: the last link of the longest chain.
    pub tip: Option<String>,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        Self {
            gravity_m_s2: [0.0, 0.0, -9.81],
            lock: Vec::new(),
            tip: None,
        }
    }
}

/// A movable joint's limits from `<limit>` (each `None` where not given).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointLimits {
    /// Effort (N m, or N for a prismatic joint).
    pub effort: Option<f64>,
    /// Lower position limit (rad or m); `None` for a continuous joint.
    pub lower: Option<f64>,
    /// Upper position limit.
    pub upper: Option<f64>,
    /// Velocity limit (rad/s or m/s).
    pub velocity: Option<f64>,
}

/// A link's `<visual>`: what to draw, on which body, where.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The link it belongs to.
    pub link: String,
    /// The model joint whose body carries it (`None`: fixed to the root, the base).
    pub body: Option<usize>,
    /// Its frame in that body's frame (the joint's; the root's for the base).
    pub placement: Placement,
    /// Its geometry.
    pub shape: VisualShape,
    /// `<material><color rgba>` (inline, or a material of the robot named), linear 0–1.
    pub rgba: Option<[f64; 4]>,
}

/// A `<visual>`'s `<geometry>`, in its own frame: URDF's conventions (a box centred, a
/// cylinder along z centred, a mesh in its file's coordinates, scaled).
#[derive(Clone, Debug, PartialEq)]
pub enum VisualShape {
    /// `<box size>`: edge lengths along x, y, z (m).
    Box { size_m: [f64; 3] },
    /// `<cylinder radius length>` (m).
    Cylinder { radius_m: f64, length_m: f64 },
    /// `<sphere radius>` (m).
    Sphere { radius_m: f64 },
    /// `<mesh filename scale>`: drawn from its file when one is given, else not at all.
    Mesh { filename: String, scale: [f64; 3] },
}

/// A robot read from URDF.
#[derive(Clone, Debug, PartialEq)]
pub struct Urdf {
    /// `<robot name>`.
    pub name: String,
    /// The tree, one model joint a movable URDF joint.
    pub model: Model,
    /// The limits of each model joint.
    pub limits: Vec<JointLimits>,
    /// Each model joint's viscous damping, `<dynamics damping>` (N m s/rad, or N s/m for a
    /// prismatic joint; 0 where the file gives none).
    pub damping: Vec<f64>,
    /// Every link's `<visual>`, on the body it moves with.
    pub visuals: Vec<Visual>,
    /// The root link's name.
    pub root: String,
    /// The tip link's name.
    pub tip: String,
}

struct Parsed<'a> {
    doc: &'a Document<'a>,
}

impl Parsed<'_> {
    fn line(&self, n: Node<'_, '_>) -> Option<u32> {
        Some(self.doc.text_pos_at(n.range().start).row)
    }

    fn err(&self, n: Node<'_, '_>, message: String) -> UrdfError {
        UrdfError {
            line: self.line(n),
            message,
        }
    }

    fn numbers<const K: usize>(
        &self,
        n: Node<'_, '_>,
        attr: &str,
        default: Option<[f64; K]>,
        what: &str,
    ) -> Result<[f64; K], UrdfError> {
        let Some(text) = n.attribute(attr) else {
            return default.ok_or_else(|| self.err(n, format!("{what}: `{attr}` is missing")));
        };
        let values: Vec<f64> = text
            .split_whitespace()
            .filter_map(|w| w.parse::<f64>().ok())
            .collect();
        let words = text.split_whitespace().count();
        if values.len() != K || words != K || values.iter().any(|v| !v.is_finite()) {
            let want = if K == 1 {
                "a finite number".to_string()
            } else {
                format!("{K} finite numbers")
            };
            return Err(self.err(n, format!("{what}: {attr}=\"{text}\" is not {want}")));
        }
        let mut out = [0.0; K];
        out.copy_from_slice(&values);
        Ok(out)
    }

    fn origin(&self, parent: Node<'_, '_>, what: &str) -> Result<Placement, UrdfError> {
        match child(parent, "origin") {
            None => Ok(Placement::IDENTITY),
            Some(o) => {
                let xyz = self.numbers::<3>(o, "xyz", Some([0.0; 3]), what)?;
                let rpy = self.numbers::<3>(o, "rpy", Some([0.0; 3]), what)?;
                Ok(Placement::from_xyz_rpy(xyz, rpy))
            }
        }
    }

    fn body(&self, link: Node<'_, '_>, name: &str) -> Result<Body, UrdfError> {
        let Some(inertial) = child(link, "inertial") else {
            return Ok(Body::MASSLESS);
        };
        let what = format!("link `{name}`");
        let at = self.origin(inertial, &what)?;
        let mass_node = child(inertial, "mass")
            .ok_or_else(|| self.err(inertial, format!("{what}: <inertial> has no <mass>")))?;
        let [mass] = self.numbers::<1>(mass_node, "value", None, &what)?;
        if mass < 0.0 {
            return Err(self.err(mass_node, format!("{what}: the mass {mass} kg is negative")));
        }
        let i_node = child(inertial, "inertia")
            .ok_or_else(|| self.err(inertial, format!("{what}: <inertial> has no <inertia>")))?;
        let mut v = [0.0; 6];
        for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
            .iter()
            .enumerate()
        {
            [v[k]] = self.numbers::<1>(i_node, attr, Some([0.0]), &what)?;
        }
        let local = [[v[0], v[1], v[2]], [v[1], v[3], v[4]], [v[2], v[4], v[5]]];
        let r = M3::<f64>(at.rotation);
        let rotated = r.times(&M3(local)).times(&r.transpose()).0;
        let body = Body {
            mass_kg: mass,
            com_m: at.translation,
            inertia_kg_m2: rotated,
        };
        Body {
            inertia_kg_m2: local,
            ..body
        }
        .check()
        .map_err(|why| self.err(i_node, format!("{what}: the inertia {why}")))?;
        Ok(body)
    }
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

/// A joint of the file, before the tree is known.
struct FileJoint<'a, 'i> {
    node: Node<'a, 'i>,
    name: String,
    kind: &'a str,
    parent: String,
    child: String,
}

/// Reads a URDF file's bytes (refusing a binary one) into a model.
///
/// # Errors
/// The first problem, with its line where one is known.
pub fn read_urdf_bytes(bytes: &[u8], options: &UrdfOptions) -> Result<Urdf, UrdfError> {
    let text = std::str::from_utf8(bytes)
        .ok()
        .filter(|t| !t.contains('\0'))
        .ok_or_else(|| UrdfError {
            line: None,
            message: "not a text file (binary data): a URDF file is XML".into(),
        })?;
    read_urdf(text, options)
}

/// The joints of a URDF text that mimic another (`<mimic>`), which a model must lock; empty
/// when the text is not XML (reading it says why).
pub fn mimic_joints(text: &str) -> Vec<String> {
    let Ok(doc) = Document::parse(text) else {
        return Vec::new();
    };
    doc.root_element()
        .children()
        .filter(|n| n.has_tag_name("joint") && child(*n, "mimic").is_some())
        .filter_map(|n| n.attribute("name").map(str::to_string))
        .collect()
}

/// The mesh files a URDF text's links draw (`<visual><geometry><mesh filename>`), each once,
/// in the order the file names them; empty when the text is not XML.
pub fn mesh_files(text: &str) -> Vec<String> {
    let Ok(doc) = Document::parse(text) else {
        return Vec::new();
    };
    let mut out: Vec<String> = Vec::new();
    let meshes = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("link"))
        .flat_map(|l| l.children().filter(|n| n.has_tag_name("visual")))
        .filter_map(|v| child(v, "geometry").and_then(|g| child(g, "mesh")))
        .filter_map(|m| m.attribute("filename"));
    for f in meshes {
        if !out.iter().any(|o| o == f) {
            out.push(f.to_string());
        }
    }
    out
}

/// Reads a URDF text into a model.
///
/// # Errors
/// The first problem, with its line where one is known.
pub fn read_urdf(text: &str, options: &UrdfOptions) -> Result<Urdf, UrdfError> {
    let doc = Document::parse(text).map_err(|e| match e {
        // roxmltree places the end of the text at 1:1: name the last line, where it ends.
        roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => UrdfError {
            line: Some(text.lines().count().max(1) as u32),
            message: format!(
                "not XML: the text ends inside an element (a tag or element not closed: {e})"
            ),
        },
        e => UrdfError {
            line: Some(e.pos().row),
            message: format!("not XML: {e}"),
        },
    })?;
    let p = Parsed { doc: &doc };
    let robot = doc.root_element();
    if !robot.has_tag_name("robot") {
        return Err(p.err(
            robot,
            format!(
                "not a URDF robot: the root element is <{}>",
                robot.tag_name().name()
            ),
        ));
    }
    let name = robot.attribute("name").unwrap_or("").to_string();
    let mut links: Vec<(String, Node<'_, '_>)> = Vec::new();
    let mut link_index: HashMap<String, usize> = HashMap::new();
    for l in robot.children().filter(|c| c.has_tag_name("link")) {
        let n = l
            .attribute("name")
            .ok_or_else(|| p.err(l, "a <link> without a name".into()))?;
        if link_index.insert(n.to_string(), links.len()).is_some() {
            return Err(p.err(l, format!("link `{n}` is defined twice")));
        }
        links.push((n.to_string(), l));
    }
    let mut joints: Vec<FileJoint<'_, '_>> = Vec::new();
    for j in robot.children().filter(|c| c.has_tag_name("joint")) {
        let jn = j
            .attribute("name")
            .ok_or_else(|| p.err(j, "a <joint> without a name".into()))?
            .to_string();
        let kind = j
            .attribute("type")
            .ok_or_else(|| p.err(j, format!("joint `{jn}` has no type")))?;
        let link_of = |tag: &str| -> Result<String, UrdfError> {
            let node =
                child(j, tag).ok_or_else(|| p.err(j, format!("joint `{jn}` has no <{tag}>")))?;
            let l = node
                .attribute("link")
                .ok_or_else(|| p.err(node, format!("joint `{jn}`: <{tag}> names no link")))?;
            if !link_index.contains_key(l) {
                return Err(p.err(
                    node,
                    format!("joint `{jn}` names the missing link `{l}` as its {tag}"),
                ));
            }
            Ok(l.to_string())
        };
        let (parent, child_link) = (link_of("parent")?, link_of("child")?);
        joints.push(FileJoint {
            node: j,
            name: jn,
            kind,
            parent,
            child: child_link,
        });
    }
    // Each link's parent joint, and the root.
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    for (k, j) in joints.iter().enumerate() {
        let c = link_index[&j.child];
        if let Some(other) = parent_of[c] {
            return Err(p.err(
                j.node,
                format!(
                    "link `{}` has two parents (joints `{}` and `{}`)",
                    j.child, joints[other].name, j.name
                ),
            ));
        }
        parent_of[c] = Some(k);
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| parent_of[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] if links.is_empty() => return Err(p.err(robot, "the robot has no link".into())),
        [] => {
            return Err(p.err(
                robot,
                "the joints form a cycle: every link has a parent".into(),
            ))
        }
        [r] => *r,
        [a, b, ..] => {
            return Err(p.err(
                links[*b].1,
                format!(
                    "the links form separate trees: `{}` and `{}` both have no parent",
                    links[*a].0, links[*b].0
                ),
            ))
        }
    };
    build(&p, options, &links, &joints, root, name)
}

/// Where a link sits: the model joint whose body carries it (`None`: the base) and its frame in
/// that body's frame.
#[derive(Clone, Copy)]
struct Seat {
    owner: Option<usize>,
    at: Placement,
    depth: usize,
}

fn motion(kind: JointKind, axis: [f64; 3], value: f64) -> Placement {
    let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let a = axis.map(|x| x / len);
    match kind {
        JointKind::Revolute => Placement {
            rotation: M3::<f64>::rotation(a, value).0,
            translation: [0.0; 3],
        },
        JointKind::Prismatic => Placement::translation(a.map(|x| x * value)),
    }
}

/// The model's joints as the walk finds them.
#[derive(Default)]
struct Built {
    joints: Vec<Joint>,
    limits: Vec<JointLimits>,
    damping: Vec<f64>,
    /// Each model joint's name and line, for [`Model::new`]'s errors.
    lines: Vec<(String, Option<u32>)>,
}

const BASE: Seat = Seat {
    owner: None,
    at: Placement::IDENTITY,
    depth: 0,
};

fn build(
    p: &Parsed<'_>,
    options: &UrdfOptions,
    links: &[(String, Node<'_, '_>)],
    joints: &[FileJoint<'_, '_>],
    root: usize,
    name: String,
) -> Result<Urdf, UrdfError> {
    let index: HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(k, (n, _))| (n.as_str(), k))
        .collect();
    let link = |n: &str| index.get(n).copied().unwrap_or(0);
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (k, j) in joints.iter().enumerate() {
        children[link(&j.parent)].push(k);
    }
    let mut seats: Vec<Option<Seat>> = vec![None; links.len()];
    seats[root] = Some(BASE);
    let mut order = vec![root];
    let mut built = Built::default();
    // Depth-first with an explicit stack: a deep chain of fixed links cannot overflow it.
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(k) = stack.pop() {
        let j = &joints[k];
        let c = link(&j.child);
        let body = p.body(links[c].1, &links[c].0)?;
        let seat = seat_child(
            p,
            options,
            j,
            seats[link(&j.parent)].unwrap_or(BASE),
            body,
            &mut built,
        )?;
        seats[c] = Some(seat);
        order.push(c);
        stack.extend(children[c].iter().rev().copied());
    }
    if let Some(unreached) = (0..links.len()).find(|&l| seats[l].is_none()) {
        let (l, r) = (&links[unreached].0, &links[root].0);
        let message =
            format!("link `{l}` is not connected to the root `{r}`: the joints form a cycle");
        return Err(p.err(links[unreached].1, message));
    }
    if let Some((n, _)) = options
        .lock
        .iter()
        .find(|(n, _)| !joints.iter().any(|j| j.name == *n))
    {
        let message = format!("lock names the joint `{n}`, which the file does not have");
        return Err(UrdfError {
            line: None,
            message,
        });
    }
    if built.joints.is_empty() {
        let message = "the robot has no movable joint (revolute, continuous or prismatic)".into();
        return Err(p.err(links[root].1, message));
    }
    let tip_link = match &options.tip {
        Some(t) => index.get(t.as_str()).copied().ok_or_else(|| UrdfError {
            line: None,
            message: format!("tip names the link `{t}`, which the file does not have"),
        })?,
        // The deepest link, the first of them in depth-first order.
        None => order
            .iter()
            .enumerate()
            .max_by_key(|&(k, &l)| (seats[l].map_or(0, |s| s.depth), std::cmp::Reverse(k)))
            .map_or(root, |(_, &l)| l),
    };
    let seat = seats[tip_link].unwrap_or(BASE);
    let Some(owner) = seat.owner else {
        let message = format!(
            "the tip link `{}` does not move (it is fixed to the base)",
            links[tip_link].0
        );
        return Err(UrdfError {
            line: p.line(links[tip_link].1),
            message,
        });
    };
    let tip = Tip {
        joint: owner,
        point_m: seat.at.translation,
    };
    let Built {
        joints: model_joints,
        limits,
        damping,
        lines,
    } = built;
    let model = Model::new(model_joints, options.gravity_m_s2, tip).map_err(|e| {
        let line = model_error_joint(&e)
            .and_then(|n| lines.iter().find(|(j, _)| j == n).and_then(|(_, l)| *l));
        UrdfError {
            line,
            message: e.to_string(),
        }
    })?;
    let visuals = read_visuals(p, links, &seats)?;
    let (root, tip) = (links[root].0.clone(), links[tip_link].0.clone());
    Ok(Urdf {
        name,
        model,
        limits,
        damping,
        visuals,
        root,
        tip,
    })
}

/// Where joint `j` puts its child link, whose body is `body`: a new model joint (movable), or
/// the parent's body grown by it (fixed, or locked at a value).
fn seat_child(
    p: &Parsed<'_>,
    options: &UrdfOptions,
    j: &FileJoint<'_, '_>,
    parent: Seat,
    body: Body,
    built: &mut Built,
) -> Result<Seat, UrdfError> {
    let what = format!("joint `{}`", j.name);
    let origin = parent.at.then(&p.origin(j.node, &what)?);
    let kind = match j.kind {
        "revolute" | "continuous" => Some(JointKind::Revolute),
        "prismatic" => Some(JointKind::Prismatic),
        "fixed" => None,
        "floating" | "planar" => {
            let message = format!("{what} is {}: Brazo simulates arms fixed to the ground (revolute, continuous, prismatic and fixed joints)", j.kind);
            return Err(p.err(j.node, message));
        }
        other => return Err(p.err(j.node, format!("{what} has the unknown type `{other}`"))),
    };
    let axis = || -> Result<[f64; 3], UrdfError> {
        child(j.node, "axis")
            .map(|a| p.numbers::<3>(a, "xyz", Some([1.0, 0.0, 0.0]), &what))
            .transpose()
            .map(|a| a.unwrap_or([1.0, 0.0, 0.0]))
    };
    let depth = parent.depth + 1;
    let lock = options
        .lock
        .iter()
        .find(|(n, _)| *n == j.name)
        .map(|(_, v)| *v);
    let at = match (kind, lock) {
        (Some(kind), None) => {
            if let Some(m) = child(j.node, "mimic") {
                let of = m.attribute("joint").unwrap_or("?");
                let message = format!("{what} mimics `{of}`: lock it (lock = [\"{}\"]); mimic joints are not simulated", j.name);
                return Err(p.err(m, message));
            }
            built.limits.push(read_limits(p, j, &what)?);
            built.damping.push(read_damping(p, j, &what)?);
            built.lines.push((j.name.clone(), p.line(j.node)));
            let (name, axis) = (j.name.clone(), axis()?);
            built.joints.push(Joint {
                name,
                parent: parent.owner,
                kind,
                origin,
                axis,
                body,
            });
            let owner = Some(built.joints.len() - 1);
            return Ok(Seat {
                owner,
                at: Placement::IDENTITY,
                depth,
            });
        }
        (Some(kind), Some(v)) => {
            let axis = axis()?;
            if axis.iter().all(|x| *x == 0.0) || !v.is_finite() {
                let message = format!("{what}: cannot lock it at {v} about the axis {axis:?}");
                return Err(p.err(j.node, message));
            }
            origin.then(&motion(kind, axis, v))
        }
        (None, _) => origin,
    };
    if let Some(o) = parent.owner {
        let b = &mut built.joints[o].body;
        *b = b.fold(&body, &at);
    }
    Ok(Seat {
        owner: parent.owner,
        at,
        depth,
    })
}

fn model_error_joint(e: &ModelError) -> Option<&str> {
    match e {
        ModelError::Parent { joint, .. }
        | ModelError::Axis { joint, .. }
        | ModelError::NonFinite { joint, .. }
        | ModelError::Mass { joint, .. }
        | ModelError::Inertia { joint, .. }
        | ModelError::Singular { joint } => Some(joint),
        ModelError::JointCount { .. } | ModelError::Tip { .. } => None,
    }
}

/// Every link's visuals, each on its link's seat (the body it moves with, where it sits).
fn read_visuals(
    p: &Parsed<'_>,
    links: &[(String, Node<'_, '_>)],
    seats: &[Option<Seat>],
) -> Result<Vec<Visual>, UrdfError> {
    // The robot's named materials, for a visual that names one.
    let named: HashMap<&str, [f64; 4]> = p
        .doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("material"))
        .filter_map(|m| Some((m.attribute("name")?, color_of(p, m).ok()??)))
        .collect();
    let mut out = Vec::new();
    for ((name, node), seat) in links.iter().zip(seats) {
        let seat = seat.unwrap_or(BASE);
        for v in node.children().filter(|n| n.has_tag_name("visual")) {
            let what = format!("link `{name}`: <visual>");
            let placement = seat.at.then(&p.origin(v, &what)?);
            let geometry = child(v, "geometry")
                .ok_or_else(|| p.err(v, format!("{what} has no <geometry>")))?;
            let shape = visual_shape(p, geometry, &what)?;
            let rgba = match child(v, "material") {
                None => None,
                Some(m) => match color_of(p, m)? {
                    Some(c) => Some(c),
                    None => m.attribute("name").and_then(|n| named.get(n).copied()),
                },
            };
            out.push(Visual {
                link: name.clone(),
                body: seat.owner,
                placement,
                shape,
                rgba,
            });
        }
    }
    Ok(out)
}

/// A `<material>`'s `<color rgba>`, when it has one (each in 0–1).
fn color_of(p: &Parsed<'_>, m: Node<'_, '_>) -> Result<Option<[f64; 4]>, UrdfError> {
    let Some(c) = child(m, "color") else {
        return Ok(None);
    };
    let rgba = p.numbers::<4>(c, "rgba", Some([0.8, 0.8, 0.8, 1.0]), "<color>")?;
    Ok(Some(rgba.map(|x| x.clamp(0.0, 1.0))))
}

/// A `<geometry>`'s one shape; sizes positive.
fn visual_shape(p: &Parsed<'_>, g: Node<'_, '_>, what: &str) -> Result<VisualShape, UrdfError> {
    let Some(s) = g.children().find(|n| n.is_element()) else {
        return Err(p.err(g, format!("{what}: <geometry> is empty")));
    };
    let positive = |v: f64, attr: &str| {
        if v > 0.0 {
            Ok(v)
        } else {
            let message = format!(
                "{what}: <{}> {attr} {v} is not positive",
                s.tag_name().name()
            );
            Err(p.err(s, message))
        }
    };
    Ok(match s.tag_name().name() {
        "box" => {
            let size = p.numbers::<3>(s, "size", None, what)?;
            for v in size {
                positive(v, "size")?;
            }
            VisualShape::Box { size_m: size }
        }
        "cylinder" => VisualShape::Cylinder {
            radius_m: positive(p.numbers::<1>(s, "radius", None, what)?[0], "radius")?,
            length_m: positive(p.numbers::<1>(s, "length", None, what)?[0], "length")?,
        },
        "sphere" => VisualShape::Sphere {
            radius_m: positive(p.numbers::<1>(s, "radius", None, what)?[0], "radius")?,
        },
        "mesh" => VisualShape::Mesh {
            filename: s
                .attribute("filename")
                .ok_or_else(|| p.err(s, format!("{what}: <mesh> has no filename")))?
                .to_string(),
            scale: p.numbers::<3>(s, "scale", Some([1.0; 3]), what)?,
        },
        other => {
            let message =
                format!("{what}: unknown geometry <{other}> (box, cylinder, sphere or mesh)");
            return Err(p.err(s, message));
        }
    })
}

/// `<dynamics damping>`: finite and not negative (a negative damping feeds energy in).
fn read_damping(p: &Parsed<'_>, j: &FileJoint<'_, '_>, what: &str) -> Result<f64, UrdfError> {
    let Some(d) = child(j.node, "dynamics") else {
        return Ok(0.0);
    };
    let [b] = p.numbers::<1>(d, "damping", Some([0.0]), what)?;
    if b < 0.0 {
        return Err(p.err(
            d,
            format!("{what}: damping=\"{b}\" is negative (a damper takes energy out)"),
        ));
    }
    Ok(b)
}

fn read_limits(
    p: &Parsed<'_>,
    j: &FileJoint<'_, '_>,
    what: &str,
) -> Result<JointLimits, UrdfError> {
    let Some(l) = child(j.node, "limit") else {
        return Ok(JointLimits::default());
    };
    let get = |attr: &str| -> Result<Option<f64>, UrdfError> {
        match l.attribute(attr) {
            None => Ok(None),
            Some(_) => p.numbers::<1>(l, attr, None, what).map(|[v]| Some(v)),
        }
    };
    let continuous = j.kind == "continuous";
    Ok(JointLimits {
        effort: get("effort")?,
        lower: if continuous { None } else { get("lower")? },
        upper: if continuous { None } else { get("upper")? },
        velocity: get("velocity")?,
    })
}
