//! The four views: arm, phase plane, Lyapunov, joints.

pub mod arm;
pub mod joints;
pub mod lyapunov;
pub mod phase;

use brazo_render::Rgba;

use crate::series::{SeriesKey, SeriesStore};

/// Joint colours (linear RGBA): actual curves.
pub const JOINT_COLORS: [Rgba; 3] = [
    [0.9, 0.08, 0.08, 1.0],
    [0.05, 0.6, 0.08, 1.0],
    [0.15, 0.25, 1.0, 1.0],
];

/// Joint colours for desired / commanded curves (lighter).
pub const JOINT_REF_COLORS: [Rgba; 3] = [
    [1.0, 0.55, 0.45, 0.9],
    [0.5, 0.9, 0.45, 0.9],
    [0.55, 0.65, 1.0, 0.9],
];

/// Colour of a joint's curve.
pub fn joint_color(j: usize) -> Rgba {
    JOINT_COLORS[j % JOINT_COLORS.len()]
}

/// Colour of a joint's desired/commanded curve.
pub fn joint_ref_color(j: usize) -> Rgba {
    JOINT_REF_COLORS[j % JOINT_REF_COLORS.len()]
}

/// Index of the recorded sample at or after time `t_s` (all curves are pushed together).
pub fn sample_index_at(store: &SeriesStore, t_s: f64) -> Option<usize> {
    let s = store.series.get(&SeriesKey::Q(0))?;
    let i = s.points.partition_point(|p| f64::from(p[0]) < t_s);
    (i < s.points.len()).then_some(i)
}

/// Points of curve `key` at the moments a retune took effect (for marks on XY curves).
pub fn retune_points(times_s: &[f64], store: &SeriesStore, key: SeriesKey) -> Vec<[f32; 2]> {
    let Some(series) = store.series.get(&key) else {
        return Vec::new();
    };
    times_s
        .iter()
        .filter_map(|t| sample_index_at(store, *t))
        .filter_map(|i| series.points.get(i).copied())
        .collect()
}

/// Time bounds of a run so far: `[0, max(t, 1 s)]`.
pub fn time_bounds(store: &SeriesStore) -> [f64; 2] {
    let t = store.last(SeriesKey::Q(0)).map_or(0.0, |p| f64::from(p[0]));
    [0.0, t.max(1.0)]
}
