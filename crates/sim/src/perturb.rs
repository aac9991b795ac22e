//! The simulated arm against the controller's model: `[plant]`, `[disturbance]` and
//! `[sensor_noise]` (all optional; all-zero or absent sections give exactly the unperturbed
//! run, because no perturbation is built at all).
//!
//! ```toml
//! [plant]                        # the simulated arm vs the controller's model
//! payload_kg = 0.0               # point mass in the spoon (at the tip)
//! mass_error_pct = [0.0, 0.0]    # per link
//! length_error_pct = [0.0, 0.0]  # per link
//! [disturbance]                  # external joint torque
//! kind = "none"                  # none | step | sine | noise
//! amplitude_nm = [0.0, 0.0]
//! start_s = 0.0
//! frequency_hz = 1.0             # sine
//! seed = 1                       # noise
//! [sensor_noise]                 # the controller sees noisy q and q̇
//! q_std_rad = [0.0, 0.0]
//! dq_std_rad_s = [0.0, 0.0]
//! seed = 1
//! ```
//!
//! The plant equation becomes `M̃ q̈ + C̃ q̇ + g̃ + B q̇ = sat(τ) + d(t)` where `M̃, C̃, g̃` are
//! those of the perturbed arm and `d` the disturbance; the controller keeps computing with
//! the nominal model, at the measured state `q + n_q, q̇ + n_q̇` when sensor noise is on.
//! `V` and `V̇` stay the law's functions of the true state (with the model's `M`), so that
//! they show what the mismatch does to the law's own certificate.
//!
//! Noise is Gaussian and reproducible from its seed: value `k` of joint `j` is a pure
//! function of `(seed, stream, k, j)` (a counter-based generator: `SplitMix64` finaliser and
//! Box–Muller), so it does not depend on how many integrator stages ran, on threads or on
//! the platform. The disturbance noise takes a new value every step `h` and holds it
//! through the step's stages; the sensor noise takes a new value at every control update
//! (every step for continuous control, every `Ts` for sampled control).

use crate::error::ConfigError;
use crate::fmath;
use crate::linalg::Vector;
use crate::params::{DefaultContext, DefaultRule as D, ParamSet, ParamSpec, Range, Reader, Shape};

const SEED: ParamSpec = ParamSpec::new(
    "seed",
    "",
    Shape::Scalar,
    Range::closed(0.0, 9.007_199_254_740_992e15),
    D::Value(1.0),
    "seed of the Gaussian noise (a whole number); the same seed gives the same noise everywhere",
)
.whole()
.slider(0.0, 100.0, 1.0);

/// The keys of `[plant]`.
pub const PLANT_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "payload_kg",
        "kg",
        Shape::Scalar,
        Range::closed(0.0, 1.0e4),
        D::Value(0.0),
        "point mass in the spoon (at the tool tip) of the simulated arm; the controller's model does not know it",
    )
    .log()
    .slider(0.0, 10.0, 1.0e-4),
    ParamSpec::new(
        "mass_error_pct",
        "%",
        Shape::PerJoint,
        Range::closed(-90.0, 1000.0),
        D::Value(0.0),
        "error of each link's mass and inertia in the simulated arm against the controller's model",
    )
    .slider(-50.0, 100.0, 0.0),
    ParamSpec::new(
        "length_error_pct",
        "%",
        Shape::PerJoint,
        Range::closed(-90.0, 1000.0),
        D::Value(0.0),
        "error of each link's length (and centre of mass) in the simulated arm against the model",
    )
    .slider(-50.0, 100.0, 0.0),
];

/// Disturbance kinds.
pub const DISTURBANCE_KINDS: &[&str] = &["none", "step", "sine", "noise"];

/// The keys of `[disturbance]`.
pub const DISTURBANCE_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "kind",
        "",
        Shape::Choice(DISTURBANCE_KINDS),
        Range::closed(0.0, 0.0),
        D::Word("none"),
        "external joint torque d(t) added to the plant: none | step | sine | noise",
    ),
    ParamSpec::new(
        "amplitude_nm",
        "N·m",
        Shape::PerJoint,
        Range::closed(-1.0e6, 1.0e6),
        D::Value(0.0),
        "height of the step, amplitude of the sine, or standard deviation of the noise (≥ 0) per joint",
    )
    .log()
    .slider(-100.0, 100.0, 1.0e-6),
    ParamSpec::new(
        "start_s",
        "s",
        Shape::Scalar,
        Range::closed(0.0, 1.0e5),
        D::Value(0.0),
        "the disturbance acts from this time on",
    )
    .slider(0.0, 60.0, 0.0),
    ParamSpec::new(
        "frequency_hz",
        "Hz",
        Shape::Scalar,
        Range::closed(0.0, 1.0e4),
        D::Value(1.0),
        "frequency of the sine disturbance d = A sin(2π f (t − start))",
    )
    .log()
    .slider(0.0, 100.0, 0.01),
    SEED,
];

/// The keys of `[sensor_noise]`.
pub const SENSOR_NOISE_PARAMS: &[ParamSpec] = &[
    ParamSpec::new(
        "q_std_rad",
        "rad",
        Shape::PerJoint,
        Range::closed(0.0, 10.0),
        D::Value(0.0),
        "standard deviation of the noise on the measured joint angles the controller sees",
    )
    .log()
    .slider(0.0, 0.2, 1.0e-6)
    .degrees("q_std_deg", "°"),
    ParamSpec::new(
        "dq_std_rad_s",
        "rad/s",
        Shape::PerJoint,
        Range::closed(0.0, 1.0e3),
        D::Value(0.0),
        "standard deviation of the noise on the measured joint speeds the controller sees",
    )
    .log()
    .slider(0.0, 5.0, 1.0e-6)
    .degrees("dq_std_deg_s", "°/s"),
    SEED,
];

/// How the simulated arm differs from the controller's model.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantChange {
    /// Point mass at the tool tip (kg).
    pub payload_kg: f64,
    /// Per link: simulated mass (and inertia) = model's × this.
    pub mass_scale: Vec<f64>,
    /// Per link: simulated length (and centre-of-mass distance) = model's × this.
    pub length_scale: Vec<f64>,
}

impl PlantChange {
    /// Whether the simulated arm is the model itself.
    pub fn is_identity(&self) -> bool {
        self.payload_kg == 0.0
            && self.mass_scale.iter().all(|s| *s == 1.0)
            && self.length_scale.iter().all(|s| *s == 1.0)
    }
}

/// A link with mass `m`, centre of mass at `lc` from its joint, inertia `i` about its centre
/// of mass, carrying a point mass `payload` at distance `l` (its tip): the combined link's
/// `(m, lc, i)` (parallel-axis theorem).
pub fn link_with_payload(m: f64, lc: f64, i: f64, l: f64, payload: f64) -> (f64, f64, f64) {
    if payload == 0.0 {
        return (m, lc, i);
    }
    let mt = m + payload;
    let lct = (m * lc + payload * l) / mt;
    let (d, dl) = (lc - lct, l - lct);
    let it = i + m * (d * d) + payload * (dl * dl);
    (mt, lct, it)
}

/// A link `(m, i, l, lc)` (mass, inertia about its centre of mass, length, centre-of-mass
/// distance) scaled: mass by `s_m`, lengths by `s_l`, inertia by `s_m·s_l²` (a uniformly
/// scaled body).
pub fn scaled_link(link: [f64; 4], s_m: f64, s_l: f64) -> [f64; 4] {
    let [m, i, l, lc] = link;
    [m * s_m, i * s_m * s_l * s_l, l * s_l, lc * s_l]
}

/// The external joint torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance<const N: usize> {
    /// `d = A` for `t ≥ start`.
    Step {
        /// `A` (N m).
        amplitude: Vector<N>,
        /// Start (s).
        start_s: f64,
    },
    /// `d = A sin(2π f (t − start))` for `t ≥ start`.
    Sine {
        /// `A` (N m).
        amplitude: Vector<N>,
        /// Start (s).
        start_s: f64,
        /// `f` (Hz).
        frequency_hz: f64,
    },
    /// Gaussian, standard deviation `σ` per joint, a new value every step, for `t ≥ start`.
    Noise {
        /// `σ` (N m).
        std: Vector<N>,
        /// Start (s).
        start_s: f64,
        /// Seed.
        seed: u64,
    },
}

impl<const N: usize> Disturbance<N> {
    /// `d(t)` given the held noise value of the current step.
    #[inline]
    pub fn at(&self, t_s: f64, held_noise: &Vector<N>) -> Vector<N> {
        match self {
            Self::Step { amplitude, start_s } => {
                if t_s >= *start_s {
                    *amplitude
                } else {
                    Vector::<N>::zeros()
                }
            }
            Self::Sine {
                amplitude,
                start_s,
                frequency_hz,
            } => {
                if t_s >= *start_s {
                    amplitude
                        * fmath::sin(2.0 * std::f64::consts::PI * frequency_hz * (t_s - start_s))
                } else {
                    Vector::<N>::zeros()
                }
            }
            Self::Noise { start_s, .. } => {
                if t_s >= *start_s {
                    *held_noise
                } else {
                    Vector::<N>::zeros()
                }
            }
        }
    }

    /// The noise value of step `step` (zeros for the other kinds).
    #[inline]
    pub fn noise(&self, step: u64) -> Vector<N> {
        match self {
            Self::Noise { std, seed, .. } => {
                Vector::<N>::from_fn(|j, _| std[j] * gaussian(*seed, STREAM_TORQUE, step, j))
            }
            _ => Vector::<N>::zeros(),
        }
    }
}

/// Measurement noise on what the controller sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise<const N: usize> {
    /// `σ` of the angle noise (rad).
    pub q_std: Vector<N>,
    /// `σ` of the speed noise (rad/s).
    pub dq_std: Vector<N>,
    /// Seed.
    pub seed: u64,
}

impl<const N: usize> SensorNoise<N> {
    /// The offsets `(n_q, n_q̇)` of control update `k`.
    #[inline]
    pub fn offsets(&self, k: u64) -> (Vector<N>, Vector<N>) {
        (
            Vector::<N>::from_fn(|j, _| self.q_std[j] * gaussian(self.seed, STREAM_Q, k, j)),
            Vector::<N>::from_fn(|j, _| self.dq_std[j] * gaussian(self.seed, STREAM_DQ, k, j)),
        )
    }
}

/// The counter-based noise's stream of the disturbance torque ([`gaussian`]'s `stream`).
pub const STREAM_TORQUE: u64 = 1;
/// The stream of the angle measurement noise.
pub const STREAM_Q: u64 = 2;
/// The stream of the speed measurement noise.
pub const STREAM_DQ: u64 = 3;

/// `SplitMix64`'s finaliser: a bijective mix of 64 bits.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1) from 53 bits.
#[inline]
fn unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// Standard normal value number `index` of `(seed, stream, joint)`: a pure function of its
/// arguments (Box–Muller on two counter-based uniforms).
pub fn gaussian(seed: u64, stream: u64, index: u64, joint: usize) -> f64 {
    let key = mix(seed ^ mix(stream.wrapping_add(0x9e37_79b9_7f4a_7c15)))
        ^ mix((joint as u64).wrapping_add(0x632b_e59b_d9b4_e019));
    let a = mix(key ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let b = mix(a ^ 0xd1b5_4a32_d192_ed03);
    let (u1, u2) = (unit(a), unit(b));
    (-2.0 * fmath::ln(u1)).sqrt() * fmath::cos(2.0 * std::f64::consts::PI * u2)
}

fn whole_seed(r: &Reader<'_>) -> Result<u64, ConfigError> {
    // The declaration checks that it is whole and in range.
    Ok(r.scalar("seed")? as u64)
}

/// A reader of `[plant]`.
pub fn plant_reader<'a>(set: &'a ParamSet, context: &'a DefaultContext) -> Reader<'a> {
    Reader {
        section: "plant",
        specs: PLANT_PARAMS,
        set,
        context,
    }
}

/// A reader of `[disturbance]`.
pub fn disturbance_reader<'a>(set: &'a ParamSet, context: &'a DefaultContext) -> Reader<'a> {
    Reader {
        section: "disturbance",
        specs: DISTURBANCE_PARAMS,
        set,
        context,
    }
}

/// A reader of `[sensor_noise]`.
pub fn sensor_noise_reader<'a>(set: &'a ParamSet, context: &'a DefaultContext) -> Reader<'a> {
    Reader {
        section: "sensor_noise",
        specs: SENSOR_NOISE_PARAMS,
        set,
        context,
    }
}

/// `[plant]` for `n` links; `None` when the simulated arm is the model.
pub fn plant_change(set: &ParamSet, n: usize) -> Result<Option<PlantChange>, ConfigError> {
    let ctx = DefaultContext::default();
    let r = plant_reader(set, &ctx);
    r.check_all("[plant]", n)?;
    let scale = |key: &str| -> Result<Vec<f64>, ConfigError> {
        Ok(r.per_joint(key, n)?
            .iter()
            .map(|p| 1.0 + p / 100.0)
            .collect())
    };
    let change = PlantChange {
        payload_kg: r.scalar("payload_kg")?,
        mass_scale: scale("mass_error_pct")?,
        length_scale: scale("length_error_pct")?,
    };
    Ok((!change.is_identity()).then_some(change))
}

fn vector<const N: usize>(v: &[f64]) -> Vector<N> {
    Vector::<N>::from_fn(|i, _| v.get(i).copied().unwrap_or(0.0))
}

/// `[disturbance]` for an arm of `n ≤ N` joints (none beyond them); `None` for kind `"none"`
/// or a zero amplitude.
pub fn disturbance<const N: usize>(
    set: &ParamSet,
    n: usize,
) -> Result<Option<Disturbance<N>>, ConfigError> {
    let ctx = DefaultContext::default();
    let r = disturbance_reader(set, &ctx);
    r.check_all("[disturbance]", n)?;
    let amplitude = vector::<N>(&r.per_joint("amplitude_nm", n)?);
    let start_s = r.scalar("start_s")?;
    let seed = whole_seed(&r)?;
    let frequency_hz = r.scalar("frequency_hz")?;
    let kind = r.word("kind")?;
    if amplitude.iter().all(|a| *a == 0.0) {
        return Ok(None);
    }
    Ok(match kind {
        "step" => Some(Disturbance::Step { amplitude, start_s }),
        "sine" => Some(Disturbance::Sine {
            amplitude,
            start_s,
            frequency_hz,
        }),
        "noise" => {
            if let Some(j) = amplitude.iter().position(|a| *a < 0.0) {
                return Err(ConfigError::out_of_range(
                    &format!("disturbance.amplitude_nm[{j}]"),
                    amplitude[j],
                    "a standard deviation ≥ 0 N·m for kind = \"noise\"",
                ));
            }
            Some(Disturbance::Noise {
                std: amplitude,
                start_s,
                seed,
            })
        }
        _ => None,
    })
}

/// `[sensor_noise]` for an arm of `n ≤ N` joints (none beyond them); `None` when every
/// standard deviation is zero.
pub fn sensor_noise<const N: usize>(
    set: &ParamSet,
    n: usize,
) -> Result<Option<SensorNoise<N>>, ConfigError> {
    let ctx = DefaultContext::default();
    let r = sensor_noise_reader(set, &ctx);
    r.check_all("[sensor_noise]", n)?;
    let noise = SensorNoise {
        q_std: vector::<N>(&r.per_joint("q_std_rad", n)?),
        dq_std: vector::<N>(&r.per_joint("dq_std_rad_s", n)?),
        seed: whole_seed(&r)?,
    };
    let silent = noise
        .q_std
        .iter()
        .chain(noise.dq_std.iter())
        .all(|s| *s == 0.0);
    Ok((!silent).then_some(noise))
}
