//! CPU-side description of one view's frame: small, rebuilt every frame by the app.

use crate::TraceId;

/// Identifies a view (a plot, the arm's workspace, ...); each view keeps its own GPU buffers.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct ViewId(pub u32);

/// Linear RGBA, straight (not premultiplied) alpha, each channel in `0..=1`.
pub type Rgba = [f32; 4];

/// `screen_from_world`: an axis-aligned scale and offset, `px = world * scale + offset`.
///
/// World y points up and pixel y points down, so `scale[1]` is normally negative. Kept in f64 so
/// that large world coordinates (long time axes) keep their precision until the per-draw
/// composition with a trace's origin.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Transform2 {
    pub scale: [f64; 2],
    pub offset: [f64; 2],
}

impl Default for Transform2 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform2 {
    pub const IDENTITY: Self = Self {
        scale: [1.0, 1.0],
        offset: [0.0, 0.0],
    };

    /// Maps the data rectangle `[x[0], x[1]] × [y[0], y[1]]` onto the whole viewport, with
    /// `y[1]` at the top (pixel row 0) and `y[0]` at the bottom.
    pub fn from_data_rect(x: [f64; 2], y: [f64; 2], viewport_px: [f32; 2]) -> Self {
        let w = f64::from(viewport_px[0]);
        let h = f64::from(viewport_px[1]);
        let sx = w / nonzero(x[1] - x[0]);
        let sy = -h / nonzero(y[1] - y[0]);
        Self {
            scale: [sx, sy],
            offset: [-x[0] * sx, h - y[0] * sy],
        }
    }

    /// Like [`Self::from_data_rect`], but with one world unit the same length on both axes: the
    /// rectangle is centred and fits inside the viewport (for the arm's workspace view).
    pub fn from_data_rect_equal_aspect(x: [f64; 2], y: [f64; 2], viewport_px: [f32; 2]) -> Self {
        let w = f64::from(viewport_px[0]);
        let h = f64::from(viewport_px[1]);
        let s = (w / nonzero(x[1] - x[0]).abs()).min(h / nonzero(y[1] - y[0]).abs());
        let cx = 0.5 * (x[0] + x[1]);
        let cy = 0.5 * (y[0] + y[1]);
        Self {
            scale: [s, -s],
            offset: [0.5 * w - cx * s, 0.5 * h + cy * s],
        }
    }

    /// World point to pixels.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            p[0] * self.scale[0] + self.offset[0],
            p[1] * self.scale[1] + self.offset[1],
        ]
    }

    /// Pixels to world point.
    pub fn invert(&self, px: [f64; 2]) -> [f64; 2] {
        [
            (px[0] - self.offset[0]) / nonzero(self.scale[0]),
            (px[1] - self.offset[1]) / nonzero(self.scale[1]),
        ]
    }

    pub(crate) fn apply_f32(&self, p: [f32; 2]) -> [f32; 2] {
        let q = self.apply([f64::from(p[0]), f64::from(p[1])]);
        [q[0] as f32, q[1] as f32]
    }
}

fn nonzero(v: f64) -> f64 {
    if v.abs() < f64::MIN_POSITIVE {
        f64::MIN_POSITIVE.copysign(v)
    } else {
        v
    }
}

/// A length given in pixels or in world units (converted with the x scale).
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Length {
    Px(f32),
    World(f32),
}

impl Length {
    pub(crate) fn to_px(self, screen_from_world: &Transform2) -> f32 {
        match self {
            Self::Px(px) => px,
            Self::World(w) => (f64::from(w) * screen_from_world.scale[0].abs()) as f32,
        }
    }
}

/// An outline drawn inside a shape's edge.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Outline {
    pub color: Rgba,
    pub width_px: f32,
}

/// An immediate-mode polyline (uploaded every frame; use traces for long data).
#[derive(Clone, PartialEq, Debug)]
pub struct Polyline {
    /// World coordinates.
    pub points: Vec<[f32; 2]>,
    pub width_px: f32,
    pub color: Rgba,
    /// Dash length in pixels (gaps are as long); `None` draws a solid line.
    pub dash_px: Option<f32>,
}

/// A filled disc (a joint, the tip, a target).
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Disc {
    /// World coordinates.
    pub centre: [f32; 2],
    pub radius: Length,
    pub fill: Rgba,
    pub outline: Option<Outline>,
}

/// A capsule: the set of points within `radius` of the segment `a`–`b` (a robot link, the spoon).
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Capsule {
    pub a: [f32; 2],
    pub b: [f32; 2],
    pub radius: Length,
    pub color: Rgba,
    pub outline: Option<Outline>,
}

/// World-space grid lines at multiples of `spacing` on each axis.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Grid {
    /// World units between lines on x and y; a non-positive spacing draws no lines on that axis.
    pub spacing: [f64; 2],
    pub color: Rgba,
    pub width_px: f32,
}

/// A vertical line at a world x (e.g. "gain changed here").
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Marker {
    pub x: f64,
    pub color: Rgba,
    pub width_px: f32,
}

/// A shaded vertical interval `[x0, x1]` (e.g. where V̇ > 0): the whole view height, or the
/// rows `y_px` only.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Band {
    pub x0: f64,
    pub x1: f64,
    pub color: Rgba,
    /// Rows `[top, bottom]` in physical px from the view's top edge (one strip per run in a
    /// comparison); `None`: the whole height.
    pub y_px: Option<[f32; 2]>,
}

/// Draw a GPU-resident trace in this view. World x of a sample is `x * x_scale + x_offset`.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct TraceDraw {
    pub id: TraceId,
    pub color: Rgba,
    pub width_px: f32,
    pub x_offset: f64,
    pub x_scale: f64,
}

impl TraceDraw {
    pub fn new(id: TraceId, color: Rgba, width_px: f32) -> Self {
        Self {
            id,
            color,
            width_px,
            x_offset: 0.0,
            x_scale: 1.0,
        }
    }
}

/// One view's frame. Drawing order: bands, grid, markers, traces, polylines, capsules, discs.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Frame {
    /// Width and height of the target area in physical pixels.
    pub viewport_px: [f32; 2],
    pub pixels_per_point: f32,
    pub screen_from_world: Transform2,
    pub polylines: Vec<Polyline>,
    pub discs: Vec<Disc>,
    pub capsules: Vec<Capsule>,
    pub grid: Option<Grid>,
    pub markers: Vec<Marker>,
    pub traces: Vec<TraceDraw>,
    pub bands: Vec<Band>,
}

impl Frame {
    /// An empty frame showing the data rectangle `x × y` over the whole viewport.
    pub fn new(viewport_px: [f32; 2], pixels_per_point: f32, x: [f64; 2], y: [f64; 2]) -> Self {
        Self {
            viewport_px,
            pixels_per_point,
            screen_from_world: Transform2::from_data_rect(x, y, viewport_px),
            ..Self::default()
        }
    }
}
