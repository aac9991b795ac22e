//! The four views: arm, phase plane, Lyapunov, joints.

pub mod arm;
pub mod joints;
pub mod lyapunov;
pub mod phase;

use brazo_render::Rgba;

use crate::gpu::TraceSpec;
use crate::runner::Runner;
use crate::series::{SeriesKey, SeriesStore};

/// Run colours of compare mode (linear RGBA), one per run, told apart on dark and light.
pub const RUN_COLORS: [Rgba; 8] = [
    [1.0, 0.72, 0.0, 1.0],
    [0.017, 0.456, 0.896, 1.0],
    [0.9, 0.08, 0.08, 1.0],
    [0.05, 0.6, 0.08, 1.0],
    [0.6, 0.2, 0.95, 1.0],
    [0.0, 0.75, 0.75, 1.0],
    [0.95, 0.35, 0.7, 1.0],
    [0.55, 0.55, 0.55, 1.0],
];

/// Colour of run number `i` (compare mode).
pub fn run_color(i: usize) -> Rgba {
    RUN_COLORS[i % RUN_COLORS.len()]
}

/// Another run drawn over the views (compare mode).
pub struct Overlay<'a> {
    pub runner: &'a Runner,
    pub color: Rgba,
    pub label: &'a str,
}

/// What the views draw: the selected run (whose gains the side panel edits) and, in compare
/// mode, its colour and label and the other runs.
pub struct Runs<'a> {
    pub main: &'a Runner,
    /// `(colour, label)` of the selected run in compare mode; `None` for a single run.
    pub compare: Option<(Rgba, &'a str)>,
    pub others: Vec<Overlay<'a>>,
}

impl<'a> Runs<'a> {
    /// A single run.
    pub fn single(main: &'a Runner) -> Self {
        Self {
            main,
            compare: None,
            others: Vec::new(),
        }
    }

    /// Whether several runs are shown.
    pub fn comparing(&self) -> bool {
        self.compare.is_some()
    }

    /// The selected run's colour for curve `default` (its run colour when comparing).
    pub fn main_color(&self, default: Rgba) -> Rgba {
        self.compare.map_or(default, |(c, _)| c)
    }

    /// Curves `keys` of every other run, in its colour.
    pub fn other_traces(&self, keys: &[SeriesKey], width_px: f32) -> Vec<TraceSpec> {
        self.others
            .iter()
            .flat_map(|o| {
                keys.iter().map(move |k| TraceSpec {
                    key: *k,
                    color: o.color,
                    width_px,
                    source: Some(o.runner.series.clone()),
                })
            })
            .collect()
    }

    /// Bounds of curves `keys` over every run.
    pub fn bounds(&self, keys: &[SeriesKey]) -> Option<([f64; 2], [f64; 2])> {
        std::iter::once(self.main)
            .chain(self.others.iter().map(|o| o.runner))
            .filter_map(|r| crate::plot::union_bounds(&r.series.lock(), keys))
            .reduce(|a, b| {
                (
                    [a.0[0].min(b.0[0]), a.0[1].max(b.0[1])],
                    [a.1[0].min(b.1[0]), a.1[1].max(b.1[1])],
                )
            })
    }

    /// Time bounds over every run.
    pub fn time_bounds(&self) -> [f64; 2] {
        std::iter::once(self.main)
            .chain(self.others.iter().map(|o| o.runner))
            .map(|r| time_bounds(&r.series.lock()))
            .fold([0.0, 1.0], |a, b| [0.0, a[1].max(b[1])])
    }

    /// Each run's `V̇ > 0` intervals in its colour, the selected run first (one row each
    /// of [`crate::plot::PlotSpec::band_rows`]).
    pub fn vdot_positive_rows(&self) -> Vec<(Rgba, Vec<[f64; 2]>)> {
        let main = self.main_color(crate::plot::BAND_COLOR);
        std::iter::once((main, self.main))
            .chain(self.others.iter().map(|o| (o.color, o.runner)))
            .map(|(c, r)| (c, r.series.lock().vdot_positive.clone()))
            .collect()
    }

    /// The legend of compare mode: one entry per run.
    pub fn run_legend(&self) -> Vec<(String, Rgba)> {
        let mut v = Vec::new();
        if let Some((c, l)) = self.compare {
            v.push((l.to_string(), c));
        }
        v.extend(self.others.iter().map(|o| (o.label.to_string(), o.color)));
        v
    }
}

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
