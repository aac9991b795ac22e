//! Brazo's wgpu renderer: plots and the arm's workspace, drawn into any render pass.
//!
//! No egui or winit dependency: [`Renderer::prepare`] and [`Renderer::paint`] fit an
//! `egui_wgpu` paint callback, and [`Renderer::render_to_view`] draws offscreen for tests.
//! Everything runs on the WebGL2 (wgpu GL, downlevel) backend: vertex buffers, instancing and
//! uniform buffers only — no storage buffers, no compute.
//!
//! - Lines: one instance per segment, the points' vertex buffer bound twice (at point `i` and
//!   `i + 1`), a quad expanded in the vertex shader and a distance-to-segment fragment shader
//!   (anti-aliased, round caps and joins).
//! - Discs, capsules, grid lines, markers and bands: the same signed-distance approach.
//! - Traces: GPU-resident, append-only, with a min/max LOD pyramid (see [`trace`]).
//! - The 3-D view ([`Scene3d`], [`Scene3dRenderer`]): an orbit camera, instanced lit cylinders
//!   and spheres, depth-tested screen-width lines, drawn with a depth buffer of its own into any
//!   target, or into a texture that is then copied into a pass with no depth attachment.

/// The maths types of [`OrbitCamera::view_proj`] and friends.
pub use glam;

mod compile;
mod file_mesh;
mod frame;
mod pipeline;
mod renderer;
pub mod scene3d;
mod scene3d_renderer;
pub mod trace;

pub use frame::{
    Band, Capsule, Disc, Frame, Grid, Length, Marker, Outline, Polyline, Rgba, TraceDraw,
    Transform2, ViewId,
};
pub use renderer::Renderer;
pub use scene3d::{
    ArmPose3d, Box3d, Cylinder3d, Grid3d, Mesh3d, OrbitCamera, Path3d, Scene3d, Scene3dStats,
    Sphere3d, Triangles,
};
pub use scene3d_renderer::Scene3dRenderer;
pub use trace::{AppendStats, TraceId, TraceSet, TraceStats, LOD_LEVELS};
