//! # brazo-sim
//!
//! The physics and control core of Brazo: rigid-body models of the seeds' robot arms,
//! every controller of the two seed papers, fixed-step and adaptive integrators,
//! continuous or sampled (zero-order hold) control, metrics with the seeds'
//! definitions, and TOML scenarios.
//!
//! Seeds: *000* is the 2-DOF planar feeding arm (Lagrange model, Lyapunov laws
//! (19), (21), (23), sliding mode (49)); *003* is the family of bounded PD
//! regulators with variable gains (8)–(19) and tuning rule (30).
//!
//! This crate depends on no rendering, windowing or web crate.
// `deny`, not `forbid`: the one `unsafe` block calls the batch engine's AVX copies after the
// CPU was checked for them (`batch::run_chunk`).
#![deny(unsafe_code)]

pub mod batch;
pub mod compare;
pub mod control;
pub mod digest;
pub mod error;
pub mod expr;
pub mod fmath;
pub mod integrate;
pub mod linalg;
pub mod link;
pub mod map;
pub mod metrics;
pub mod params;
pub mod perturb;
pub mod presets;
pub mod real;
pub mod record;
pub mod reference;
pub mod robot;
pub mod scenario;
pub mod seeds;
pub mod session;
pub mod simulation;
pub mod spans;
pub mod stiffness;
pub mod sweep;
pub mod trace;
pub mod urdf_arm;
pub mod urdf_mesh;
pub mod wgsl;

pub use error::{ConfigError, SimError};
pub use scenario::Scenario;
pub use session::{csv_header, load, load_in, Loaded, Sample, Session};
