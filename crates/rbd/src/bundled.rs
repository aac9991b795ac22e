//! The arms shipped in `assets/robots/` (URDF; their sources and licences are in its README),
//! by name: what `urdf = "ur5"` and `brazo dynamics ur5` read.

/// `(name, URDF text)` of every bundled arm.
pub const BUNDLED: &[(&str, &str)] = &[
    ("ur5", include_str!("../../../assets/robots/ur5.urdf")),
    ("panda", include_str!("../../../assets/robots/panda.urdf")),
    ("so101", include_str!("../../../assets/robots/so101.urdf")),
    (
        "double_pendulum",
        include_str!("../../../assets/robots/double_pendulum.urdf"),
    ),
    // The seeds' three arms, written as URDF here (their closed forms' parameters).
    (
        "planar2",
        include_str!("../../../assets/robots/planar2.urdf"),
    ),
    (
        "cicese2",
        include_str!("../../../assets/robots/cicese2.urdf"),
    ),
    ("buap3", include_str!("../../../assets/robots/buap3.urdf")),
];

/// The URDF text of the bundled arm `name`.
pub fn bundled(name: &str) -> Option<&'static str> {
    BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The joints a bundled arm locks by default, at their value (Panda's fingers, a mimic pair).
pub fn default_lock(name: &str) -> Vec<(String, f64)> {
    match name {
        "panda" => vec![
            ("panda_finger_joint1".into(), 0.0),
            ("panda_finger_joint2".into(), 0.0),
        ],
        _ => Vec::new(),
    }
}
