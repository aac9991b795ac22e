//! Controllers, generic over the number of joints `N`, and the one registry of them.
//!
//! **A law is one plug.** Each lives in its own file, which holds everything about it: its
//! [`LawSpec`] (scenario key, label, the declaration of its parameters, what the phase plane
//! and the side panel need), its `build` from the written parameters, and its
//! [`ControlLaw`] implementation (torque, `V` and `V̇`, the sliding surface) with the seed's
//! equation numbers. The [`laws!`] list below is the registry: one line a law generates the
//! scenario's [`ControllerKind`], the built [`Controller`], their dispatch and every
//! per-law table the scenario, the CLI and the app read. Adding a law is its file, its line
//! there, its presets and its docs.
//!
//! Every law returns the commanded torque and, where one is defined, its Lyapunov function
//! `V` and the exact derivative `V̇` along the actual closed loop (evaluated with the plant's
//! acceleration under the applied — possibly saturated — torque, so it is what a finite
//! difference of `V` along the trajectory gives).
//!
//! Error conventions follow the seeds: seed 000 uses `e = θ − θ_d`; seed 003 uses
//! `q̃ = q_d − q`.

mod bounded_family;
mod computed_torque;
mod config;
mod custom;
mod lyapunov_cosh;
mod lyapunov_logcosh;
mod lyapunov_quadratic;
mod pd_gravity;
mod pid_gravity;
mod sliding;
mod super_twisting;
mod text;

pub use bounded_family::{
    bounded_f, bounded_f_derivative, bounded_f_peak, BoundedFamily, GainShape, StrictBound,
    TuningRule,
};
pub use computed_torque::ComputedTorque;
pub use config::{key_spec, Build, BuiltController, ControllerConfig, UserParam};
pub use custom::{custom_starter, CustomLaw};
pub use lyapunov_cosh::LyapunovCosh;
pub use lyapunov_logcosh::{LogCoshVariant, LyapunovLogCosh};
pub use lyapunov_quadratic::LyapunovQuadratic;
pub use pd_gravity::PdGravity;
pub use pid_gravity::PidGravity;
pub use sliding::{Sliding, Switch};
pub use super_twisting::SuperTwisting;
pub use text::LawText;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::linalg::{Matrix, Vector};
use crate::params::ParamSpec;
use crate::real::{add, arr, cols, mat_vec, mul, sub, Jm, Real};
use crate::reference::ReferenceSample;
use crate::robot::Dynamics;

/// What a law's torque and state rate read at one instant, over the number type `T`
/// ([`Real`]: `f64` in the scalar engine, a lane group in the batch engine), so that both
/// engines run the one law code. Matrices are column-major ([`Jm`]).
#[derive(Clone, Copy)]
pub struct LawInput<'a, T, const N: usize> {
    /// Time (s), the same for every lane.
    pub t_s: f64,
    /// Joint positions (rad).
    pub q: &'a [T; N],
    /// Joint velocities (rad/s).
    pub dq: &'a [T; N],
    /// Desired positions `q_d`.
    pub rq: &'a [T; N],
    /// Desired velocities `q̇_d`.
    pub rdq: &'a [T; N],
    /// Desired accelerations `q̈_d`.
    pub rddq: &'a [T; N],
    /// The law's own state `z` ([`ControlLaw::STATEFUL`]; zero for the others).
    pub z: &'a [T; N],
    /// `M(q)`.
    pub inertia: &'a Jm<T, N>,
    /// `C(q, q̇)`.
    pub coriolis: &'a Jm<T, N>,
    /// `g(q)`.
    pub gravity: &'a [T; N],
    /// Diagonal of the model's viscous friction `B`; `None` when the model has none (the
    /// seeds' arms), so that the laws skip its terms.
    pub friction: Option<&'a [T; N]>,
}

impl<T: Real, const N: usize> LawInput<'_, T, N> {
    /// Seed 000's tracking error `e = θ − θ_d`.
    #[inline(always)]
    pub fn error(&self) -> [T; N] {
        sub(self.q, self.rq)
    }

    /// Seed 000's velocity error `ė = θ̇ − θ̇_d`.
    #[inline(always)]
    pub fn error_rate(&self) -> [T; N] {
        sub(self.dq, self.rdq)
    }

    /// Seed 003's position error `q̃ = q_d − q`.
    #[inline(always)]
    pub fn position_error(&self) -> [T; N] {
        sub(self.rq, self.q)
    }

    /// `q̇_d − q̇`.
    #[inline(always)]
    pub fn velocity_error(&self) -> [T; N] {
        sub(self.rdq, self.dq)
    }

    /// `sum + B rate` (`sum` when the model has no friction).
    #[inline(always)]
    pub fn plus_friction(&self, sum: [T; N], rate: &[T; N]) -> [T; N] {
        match self.friction {
            Some(b) => add(&sum, &mul(b, rate)),
            None => sum,
        }
    }

    /// Model feedforward of seed 000's Lyapunov laws: `M q̈_d + C q̇_d + g + B q̇_d`
    /// (the `B q̇_d` term is zero for the seed's frictionless arm; with friction it keeps
    /// the tracking error dynamics of eq. (25) plus a dissipative `−B ė`).
    #[inline(always)]
    pub fn tracking_feedforward(&self) -> [T; N] {
        let a = add(
            &mat_vec(self.inertia, self.rddq),
            &mat_vec(self.coriolis, self.rdq),
        );
        self.plus_friction(add(&a, self.gravity), self.rdq)
    }

    /// `M a + g + C q̇ + B q̇`, in that order: the sliding laws' inverse dynamics.
    #[inline(always)]
    pub fn sliding_dynamics(&self, accel: &[T; N]) -> [T; N] {
        let a = add(&mat_vec(self.inertia, accel), self.gravity);
        self.plus_friction(add(&a, &mat_vec(self.coriolis, self.dq)), self.dq)
    }
}

/// Everything a control law's `V`, `V̇` and sliding surface may read at one instant (the
/// scalar engine's view; the torque reads [`ControlInput::law`]).
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a, const N: usize> {
    /// Time (s).
    pub t_s: f64,
    /// Joint positions (rad).
    pub q: &'a Vector<N>,
    /// Joint velocities (rad/s).
    pub dq: &'a Vector<N>,
    /// Desired trajectory at `t_s`.
    pub reference: &'a ReferenceSample<N>,
    /// The law's own state `z` ([`ControlLaw::STATEFUL`]; zero for the others).
    pub z: &'a Vector<N>,
    /// `M`, `C`, `g` of the model at `(q, q̇)`.
    pub dynamics: &'a Dynamics<N>,
    /// Diagonal of the model's viscous friction `B`; `None` when the model has none (the
    /// seeds' arms), so that the laws skip its terms.
    pub friction: Option<&'a Vector<N>>,
    /// `Ṁ` when `C` is not built from the Christoffel symbols of `M` (the printed seed-000
    /// matrix), so that `Ṁ = C + Cᵀ` does not hold; `None` otherwise.
    pub mdot: Option<Matrix<N>>,
}

impl<'a, const N: usize> ControlInput<'a, N> {
    /// The same instant as the torque reads it (the scalar storage lent, no copy).
    #[inline(always)]
    pub fn law(&self) -> LawInput<'a, f64, N> {
        LawInput {
            t_s: self.t_s,
            q: arr(self.q),
            dq: arr(self.dq),
            rq: arr(&self.reference.q),
            rdq: arr(&self.reference.dq),
            rddq: arr(&self.reference.ddq),
            z: arr(self.z),
            inertia: cols(&self.dynamics.inertia),
            coriolis: cols(&self.dynamics.coriolis),
            gravity: arr(&self.dynamics.gravity),
            friction: self.friction.map(arr),
        }
    }

    /// The law's torque here.
    #[inline(always)]
    pub fn torque<L: ControlLaw<N>>(&self, law: &L) -> Vector<N> {
        Vector::<N>::from(law.torque(&self.law()))
    }

    /// The rate of the law's own state here.
    #[inline(always)]
    pub fn state_rate<L: ControlLaw<N>>(&self, law: &L) -> Vector<N> {
        Vector::<N>::from(law.state_rate(&self.law()))
    }

    /// Seed 000's tracking error `e = θ − θ_d`.
    #[inline]
    pub fn error(&self) -> Vector<N> {
        self.q - self.reference.q
    }

    /// Seed 000's velocity error `ė = θ̇ − θ̇_d`.
    #[inline]
    pub fn error_rate(&self) -> Vector<N> {
        self.dq - self.reference.dq
    }

    /// `Ṁ = C + Cᵀ` (seed 000 eq. (8), seed 003 eq. (3)), exact for Christoffel `C`; the
    /// model's own `Ṁ` where `C` is not one ([`ControlInput::mdot`]).
    #[inline]
    pub fn inertia_rate(&self) -> Matrix<N> {
        match self.mdot {
            Some(m) => m,
            None => self.dynamics.coriolis + self.dynamics.coriolis.transpose(),
        }
    }

    /// Kinetic term of seed 000's Lyapunov functions: `(½ ėᵀ M ė, d/dt of it)` given the
    /// actual acceleration `q̈`.
    #[inline]
    pub fn tracking_kinetic(&self, ddq: &Vector<N>) -> (f64, f64) {
        let de = self.error_rate();
        let dde = ddq - self.reference.ddq;
        let m = &self.dynamics.inertia;
        let v = 0.5 * de.dot(&(m * de));
        let vdot = de.dot(&(m * dde)) + 0.5 * de.dot(&(self.inertia_rate() * de));
        (v, vdot)
    }
}

/// Lyapunov function value and its time derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lyapunov {
    /// `V`.
    pub v: f64,
    /// `V̇` along the actual closed loop.
    pub vdot: f64,
}

/// The interface every control law implements.
pub trait ControlLaw<const N: usize> {
    /// Whether the law has state of its own, `z` (one entry a joint), integrated with the
    /// plant by the same integrator, stage by stage: `ż` = [`ControlLaw::state_rate`]. It
    /// starts at zero, is kept across a retune of the same law and reset by a switch to
    /// another. Under sampled control the command is held between samples while `z` still
    /// integrates continuously (an analogue integrator ahead of the sampler).
    const STATEFUL: bool = false;

    /// Commanded torque `τ` (N m), before saturation, written once over the number type:
    /// the scalar engine computes it in `f64`, the batch engine on lane groups.
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N];

    /// `ż`, the rate of the law's own state at this input ([`ControlLaw::STATEFUL`] laws).
    #[inline(always)]
    fn state_rate<T: Real>(&self, _x: &LawInput<'_, T, N>) -> [T; N] {
        [T::zero(); N]
    }

    /// Whether the torque or the state rate reads `C(q, q̇)` ([`LawInput::coriolis`]): a tree
    /// arm's later integrator stages compute the matrix only for the laws that do (the plant
    /// needs only `C q̇`, by RNEA; the matrix is a third of a 7-joint stage). The stage that
    /// starts a step — the recorded row, which `V̇` reads — has it always. True unless the law
    /// says otherwise.
    #[inline(always)]
    fn reads_coriolis(&self) -> bool {
        true
    }

    /// `V` and `V̇` at this state given the actual joint acceleration `ddq`; `None` when the
    /// law defines no Lyapunov function.
    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov>;

    /// The sliding variable `S` (sliding-mode laws only).
    fn sliding_surface(&self, _x: &ControlInput<'_, N>) -> Option<Vector<N>> {
        None
    }

    /// Why the torque at `x` is not finite, in the law's own terms (a law written as text
    /// names the sub-expression); `None` when it has nothing to add to the joint and time.
    fn explain_fault(&self, x: &ControlInput<'_, N>) -> Option<String> {
        let _ = x;
        None
    }

    /// The law, gains as they are, written in the law language for an arm of `joints`
    /// joints (the app's "edit as text"): the same run; or why it has no text.
    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        let _ = joints;
        Err("this law has no form in the law language".into())
    }
}

/// What the rest of Brazo knows of a law without building it: one constant in the law's
/// file, read by the scenario (keys, validation), `brazo params`, the app's side panel and
/// phase plane, and the docs.
#[derive(Clone, Copy, Debug)]
pub struct LawSpec {
    /// The scenario-file spelling (`[controller] kind = "…"`).
    pub key: &'static str,
    /// A human label with the seed equation.
    pub label: &'static str,
    /// The declaration of its parameters (the keys of `[controller]` besides `kind`).
    pub params: &'static [ParamSpec],
    /// The key of the per-joint slope `Λ` of its sliding surface `S = Λe + ė`, for the laws
    /// that have one: the phase plane draws `S = 0` and zooms onto it.
    pub surface_slope: Option<&'static str>,
    /// Two groups of parameters that exclude each other, the side panel showing one at a time
    /// (the bounded family's gains by rule (30), or given directly).
    pub alternatives: Option<Alternatives>,
}

/// Parameter groups of a law that exclude each other ([`LawSpec::alternatives`]).
#[derive(Clone, Copy, Debug)]
pub struct Alternatives {
    /// The side panel's switch between them, which selects [`Alternatives::other`].
    pub switch_label: &'static str,
    /// The keys used unless one of [`Alternatives::other`] is written.
    pub default: &'static [&'static str],
    /// The keys that replace them.
    pub other: &'static [&'static str],
}

impl Alternatives {
    /// Whether `set` uses the other group (one of its keys is written).
    pub fn other_chosen(&self, set: &crate::params::ParamSet) -> bool {
        self.other.iter().any(|k| set.contains_key(*k))
    }
}

/// The registry: `Kind: Variant(module::Type)` a law. Generates [`ControllerKind`] (the
/// scenario's choice), [`Controller`] (the built law), `dispatch!` (a `match` over the built
/// law whose arms each see the law's own type, so that the loop inlines it) and the build.
/// `$d` is a `$` token, so that this macro can define `dispatch!` with variables of its own.
macro_rules! laws {
    ($d:tt $($kind:ident: $variant:ident($module:ident::$ty:ident),)*) => {
        /// Which law (the scenario's `[controller] kind`); one per line of the registry.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum ControllerKind {
            $(
                #[doc = concat!("See [`", stringify!($ty), "`].")]
                $kind,
            )*
        }

        impl ControllerKind {
            /// Every kind, in display order.
            pub const ALL: [Self; [$(stringify!($kind),)*].len()] = [$(Self::$kind,)*];

            /// The law's declaration.
            pub fn spec(self) -> &'static LawSpec {
                match self {
                    $(Self::$kind => &$module::SPEC,)*
                }
            }
        }

        /// A built controller: one of the laws, chosen at run time. Not boxed: the laws are
        /// read in every stage of the loop, and a law's gains (an `N × N` `α` at most) are
        /// read there, not moved.
        #[derive(Clone, Debug, PartialEq)]
        #[allow(clippy::large_enum_variant)]
        pub enum Controller<const N: usize> {
            $(
                #[doc = concat!("See [`", stringify!($ty), "`].")]
                $variant($ty<N>),
            )*
        }

        impl<const N: usize> Controller<N> {
            /// Which law this is.
            pub fn kind(&self) -> ControllerKind {
                match self {
                    $(Self::$variant(_) => ControllerKind::$kind,)*
                }
            }

            /// Builds the law `kind` from its parameters.
            pub(crate) fn build(kind: ControllerKind, b: &mut Build<'_, N>) -> Result<Self, ConfigError> {
                Ok(match kind {
                    $(ControllerKind::$kind => Self::$variant($ty::build(b)?),)*
                })
            }
        }

        /// `match` over a built [`Controller`], binding the law as its own type in every arm
        /// (`dispatch!(controller, law => law.torque(x))`).
        macro_rules! dispatch {
            ($d controller:expr, $d law:ident => $d e:expr) => {
                match $d controller {
                    $(crate::control::Controller::$variant($d law) => $d e,)*
                }
            };
        }
        pub(crate) use dispatch;
    };
}

laws! {$
    LyapunovCosh: LyapunovCosh(lyapunov_cosh::LyapunovCosh),
    LyapunovLogcosh: LyapunovLogCosh(lyapunov_logcosh::LyapunovLogCosh),
    LyapunovQuadratic: LyapunovQuadratic(lyapunov_quadratic::LyapunovQuadratic),
    Sliding: Sliding(sliding::Sliding),
    BoundedFamily: BoundedFamily(bounded_family::BoundedFamily),
    PdGravity: PdGravity(pd_gravity::PdGravity),
    ComputedTorque: ComputedTorque(computed_torque::ComputedTorque),
    SuperTwisting: SuperTwisting(super_twisting::SuperTwisting),
    PidGravity: PidGravity(pid_gravity::PidGravity),
    Custom: Custom(custom::CustomLaw),
}

impl ControllerKind {
    /// The scenario-file spelling.
    pub fn key(self) -> &'static str {
        self.spec().key
    }

    /// A human label with the seed equation.
    pub fn label(self) -> &'static str {
        self.spec().label
    }

    /// The declaration of this law's parameters (the keys of `[controller]` besides `kind`).
    pub fn params(self) -> &'static [ParamSpec] {
        self.spec().params
    }

    /// The keys of `[controller]` this kind accepts (besides `kind`).
    pub fn keys(self) -> Vec<&'static str> {
        self.params().iter().map(|p| p.key).collect()
    }

    /// The kind whose key is `key`.
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.key() == key)
    }
}

impl Serialize for ControllerKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.key())
    }
}

impl<'de> Deserialize<'de> for ControllerKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let key = String::deserialize(d)?;
        Self::from_key(&key).ok_or_else(|| {
            let keys: Vec<&str> = Self::ALL.iter().map(|k| k.key()).collect();
            serde::de::Error::custom(format!(
                "unknown variant `{key}`, expected one of {}",
                keys.iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
    }
}

impl<const N: usize> Controller<N> {
    /// Whether the law has state of its own ([`ControlLaw::STATEFUL`]).
    pub fn is_stateful(&self) -> bool {
        fn of<const N: usize, L: ControlLaw<N>>(_: &L) -> bool {
            L::STATEFUL
        }
        dispatch!(self, law => of(law))
    }
}

impl<const N: usize> ControlLaw<N> for Controller<N> {
    /// Any of the laws: the state is read and moved whenever the law in it has one.
    const STATEFUL: bool = true;

    #[inline]
    fn torque<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        dispatch!(self, law => law.torque(x))
    }

    #[inline]
    fn state_rate<T: Real>(&self, x: &LawInput<'_, T, N>) -> [T; N] {
        dispatch!(self, law => law.state_rate(x))
    }

    fn lyapunov(&self, x: &ControlInput<'_, N>, ddq: &Vector<N>) -> Option<Lyapunov> {
        dispatch!(self, law => law.lyapunov(x, ddq))
    }

    fn reads_coriolis(&self) -> bool {
        dispatch!(self, law => law.reads_coriolis())
    }

    #[inline]
    fn sliding_surface(&self, x: &ControlInput<'_, N>) -> Option<Vector<N>> {
        dispatch!(self, law => law.sliding_surface(x))
    }

    fn as_text(&self, joints: usize) -> Result<LawText, String> {
        dispatch!(self, law => law.as_text(joints))
    }

    fn explain_fault(&self, x: &ControlInput<'_, N>) -> Option<String> {
        dispatch!(self, law => law.explain_fault(x))
    }
}
