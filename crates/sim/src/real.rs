//! The number type the control laws are written over, once: `f64` for the scalar engine
//! ([`crate::Simulation`]) and a lane group of the batch engine (`batch::lanes::F`, eight
//! trajectories at once), so that both run the same law code — the same IEEE operations in
//! the same order, hence the same bits on every lane.
//!
//! Joint quantities are arrays `[T; N]`; joint-space matrices [`Jm`] are column-major, as
//! nalgebra stores them, so the scalar engine lends its `Vector`/`Matrix` storage to a law
//! without a copy. The products here repeat nalgebra's order of operations
//! (`(A x)_r = (A_r0 x_0 + A_r1 x_1) + A_r2 x_2 + …`), so a law written with them gives the
//! bits it gave through nalgebra.

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::linalg::{Matrix, Vector};

/// A per-element condition of a [`Real`] (`bool` for `f64`, a lane mask for a lane group).
pub trait Cond: Copy {
    /// Both.
    fn and(self, other: Self) -> Self;
    /// Either.
    fn or(self, other: Self) -> Self;
}

/// The elementwise functions of one argument the laws call by name ([`Real::fun`]), so that
/// a number type that records a law rather than computing it (the GPU's tracer,
/// [`crate::wgsl`]) knows which function it is; `f64` and the lanes evaluate [`Fun::eval`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fun {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Ln1p,
    Log10,
}

impl Fun {
    /// The function at `x` ([`crate::fmath`]).
    #[inline(always)]
    pub fn eval(self, x: f64) -> f64 {
        use crate::fmath;
        match self {
            Self::Sin => fmath::sin(x),
            Self::Cos => fmath::cos(x),
            Self::Tan => fmath::tan(x),
            Self::Asin => fmath::asin(x),
            Self::Acos => fmath::acos(x),
            Self::Atan => fmath::atan(x),
            Self::Sinh => fmath::sinh(x),
            Self::Cosh => fmath::cosh(x),
            Self::Tanh => fmath::tanh(x),
            Self::Exp => fmath::exp(x),
            Self::Ln => fmath::ln(x),
            Self::Ln1p => fmath::ln_1p(x),
            Self::Log10 => fmath::log10(x),
        }
    }
}

/// The elementwise functions of two arguments the laws call by name ([`Real::fun2`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fun2 {
    Pow,
    Atan2,
    Min,
    Max,
}

impl Fun2 {
    /// The function at `(a, b)` ([`crate::fmath`]; `f64::min`, `f64::max`).
    #[inline(always)]
    pub fn eval(self, a: f64, b: f64) -> f64 {
        use crate::fmath;
        match self {
            Self::Pow => fmath::powf(a, b),
            Self::Atan2 => fmath::atan2(a, b),
            Self::Min => f64::min(a, b),
            Self::Max => f64::max(a, b),
        }
    }
}

/// A number the laws compute with: `f64`, or several `f64` lanes at once.
///
/// Every operation is the `f64` one applied element by element: a lane of a lane group
/// holds exactly what `f64` code gives for that lane's inputs.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison.
    type Cond: Cond;

    /// `v` in every element.
    fn splat(v: f64) -> Self;

    /// `f` of every element (the transcendental functions of [`crate::fmath`]).
    fn map(self, f: impl Fn(f64) -> f64) -> Self;

    /// `f` of every element, for a function with two results (`sinh_cosh`).
    fn map2(self, f: impl Fn(f64) -> (f64, f64)) -> (Self, Self);

    /// `f` of every pair of elements (`powf`, `atan2`).
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self;

    /// `|x|` (`f64::abs`).
    fn abs(self) -> Self;

    /// Correctly rounded square root (`f64::sqrt`).
    fn sqrt(self) -> Self;

    /// `f64::clamp` (NaN stays NaN).
    fn clamp(self, lo: Self, hi: Self) -> Self;

    /// `self < other`.
    fn lt(self, other: Self) -> Self::Cond;

    /// `self > other`.
    fn gt(self, other: Self) -> Self::Cond;

    /// `self <= other`.
    fn le(self, other: Self) -> Self::Cond;

    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Cond;

    /// `a` where `c` holds, `b` elsewhere.
    fn select(c: Self::Cond, a: Self, b: Self) -> Self;

    /// Runs `f` on a scratch buffer of `len` numbers of this type, one kept per thread and
    /// type (so an evaluation of a user's law allocates nothing once warm).
    fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [Self]) -> R) -> R;

    /// The named function `f` of every element ([`Fun::eval`]).
    #[inline(always)]
    fn fun(self, f: Fun) -> Self {
        self.map(move |x| f.eval(x))
    }
    /// The named function `f` of every pair of elements ([`Fun2::eval`]).
    #[inline(always)]
    fn fun2(self, other: Self, f: Fun2) -> Self {
        self.zip_map(other, move |a, b| f.eval(a, b))
    }
    /// `(sinh x, cosh x)` of every element ([`crate::fmath::sinh_cosh`]).
    #[inline(always)]
    fn sinh_cosh(self) -> (Self, Self) {
        self.map2(crate::fmath::sinh_cosh)
    }
    /// Zero.
    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }

    /// `sign(x)` with `sign(0) = 0` (and 0 for NaN).
    #[inline(always)]
    fn sign(self) -> Self {
        let zero = Self::zero();
        Self::select(
            self.gt(zero),
            Self::splat(1.0),
            Self::select(self.lt(zero), Self::splat(-1.0), zero),
        )
    }
}

impl Cond for bool {
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        self && other
    }

    #[inline(always)]
    fn or(self, other: Self) -> Self {
        self || other
    }
}

/// [`Real::with_scratch`] for a type with a thread-local `Vec` of its own, borrowed while `f`
/// runs; a nested call (the buffer in use) gets a fresh one instead of a borrow panic.
macro_rules! scratch_of {
    ($t:ty, $zero:expr) => {
        fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [Self]) -> R) -> R {
            thread_local! {
                static SCRATCH: core::cell::RefCell<Vec<$t>> = const { core::cell::RefCell::new(Vec::new()) };
            }
            SCRATCH.with(|s| match s.try_borrow_mut() {
                Ok(mut buf) => {
                    if buf.len() < len {
                        buf.resize(len, $zero);
                    }
                    f(&mut buf[..len])
                }
                Err(_) => f(&mut vec![$zero; len]),
            })
        }
    };
}
pub(crate) use scratch_of;

impl Real for f64 {
    type Cond = bool;

    scratch_of!(f64, 0.0);

    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }

    #[inline(always)]
    fn map2(self, f: impl Fn(f64) -> (f64, f64)) -> (Self, Self) {
        f(self)
    }

    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }

    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }

    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        f64::clamp(self, lo, hi)
    }

    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }

    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }

    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }

    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }

    #[inline(always)]
    fn select(c: bool, a: Self, b: Self) -> Self {
        if c {
            a
        } else {
            b
        }
    }
}

/// An `N × N` joint-space matrix, column-major (`m[c][r]`, nalgebra's storage).
pub type Jm<T, const N: usize> = [[T; N]; N];

/// `[f(0), …, f(N − 1)]`. Not `core::array::from_fn`, whose iterator adapters are not
/// `#[inline(always)]`: inside the batch engine's `#[target_feature]` functions they stay
/// calls (a function without the features cannot inline a closure that has them), each
/// copying its arrays through memory. This loop inlines into its caller, and so does `f`.
#[inline(always)]
pub fn each<T: Real, const N: usize>(mut f: impl FnMut(usize) -> T) -> [T; N] {
    let mut out = [T::zero(); N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

/// `a + b`.
#[inline(always)]
pub fn add<T: Real, const N: usize>(a: &[T; N], b: &[T; N]) -> [T; N] {
    each(|i| a[i] + b[i])
}

/// `a − b`.
#[inline(always)]
pub fn sub<T: Real, const N: usize>(a: &[T; N], b: &[T; N]) -> [T; N] {
    each(|i| a[i] - b[i])
}

/// `a ∘ b`, element by element.
#[inline(always)]
pub fn mul<T: Real, const N: usize>(a: &[T; N], b: &[T; N]) -> [T; N] {
    each(|i| a[i] * b[i])
}

/// `diag(k) a`, with `k` the same for every lane.
#[inline(always)]
pub fn diag<T: Real, const N: usize>(k: &Vector<N>, a: &[T; N]) -> [T; N] {
    let k = arr(k);
    each(|i| T::splat(k[i]) * a[i])
}

/// `k a`.
#[inline(always)]
pub fn scale<T: Real, const N: usize>(k: f64, a: &[T; N]) -> [T; N] {
    each(|i| T::splat(k) * a[i])
}

/// `A x` for a column-major `A`, in nalgebra's order.
#[inline(always)]
pub fn mat_vec<T: Real, const N: usize>(a: &Jm<T, N>, x: &[T; N]) -> [T; N] {
    each(|r| {
        let mut y = a[0][r] * x[0];
        for c in 1..N {
            y = y + a[c][r] * x[c];
        }
        y
    })
}

/// `A x` for a gain matrix `A` the same for every lane, in nalgebra's order.
#[inline(always)]
pub fn gain_vec<T: Real, const N: usize>(a: &Matrix<N>, x: &[T; N]) -> [T; N] {
    each(|r| {
        let mut y = T::splat(a[(r, 0)]) * x[0];
        for c in 1..N {
            y = y + T::splat(a[(r, c)]) * x[c];
        }
        y
    })
}

/// `v` on every lane.
#[inline(always)]
pub fn splat<T: Real, const N: usize>(v: &Vector<N>) -> [T; N] {
    each(|i| T::splat(v[i]))
}

/// The storage of a vector, as the laws read it (no copy).
#[inline(always)]
pub fn arr<const N: usize>(v: &Vector<N>) -> &[f64; N] {
    &v.data.0[0]
}

/// The column-major storage of a matrix, as the laws read it (no copy).
#[inline(always)]
pub fn cols<const N: usize>(m: &Matrix<N>) -> &Jm<f64, N> {
    &m.data.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn products_match<const N: usize>() {
        use crate::fmath::{cos, sin};
        let m = Matrix::<N>::from_fn(|r, c| 0.1 + sin(r as f64 * 1.7 - c as f64 * 0.3));
        let x = Vector::<N>::from_fn(|i, _| cos(i as f64 + 0.37) * 3.1);
        let ours = Vector::<N>::from(mat_vec(cols(&m), arr(&x)));
        let gain = Vector::<N>::from(gain_vec(&m, arr(&x)));
        let theirs = m * x;
        for i in 0..N {
            assert_eq!(ours[i].to_bits(), theirs[i].to_bits(), "N = {N}, row {i}");
            assert_eq!(gain[i].to_bits(), theirs[i].to_bits(), "N = {N}, row {i}");
        }
    }

    #[test]
    fn products_are_nalgebras_bit_for_bit() {
        products_match::<2>();
        products_match::<3>();
        products_match::<7>();
        products_match::<12>();
    }

    #[test]
    fn sign_is_zero_at_zero_and_nan() {
        assert_eq!(2.5_f64.sign(), 1.0);
        assert_eq!((-0.1_f64).sign(), -1.0);
        assert_eq!(0.0_f64.sign().to_bits(), 0.0_f64.to_bits());
        assert_eq!(f64::NAN.sign(), 0.0);
    }
}
