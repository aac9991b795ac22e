//! The number type of the algorithms: `f64`, or a [`Dual`] number that carries one directional
//! derivative through them (forward-mode differentiation, exact to rounding).
//!
//! The dynamics are written once over [`Real`]: with `f64` they give `M`, the bias and `g`;
//! with [`Dual`] the same code gives their derivative along a direction of `q` (`Ṁ` along `q̇`,
//! `∂M/∂qₖ`, `∂(M q̇)/∂qₖ`), which the Christoffel Coriolis matrix is built from.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// What the algorithms need of a number.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + 'static
{
    /// A constant (no derivative).
    fn cst(x: f64) -> Self;
    /// The value (the derivative dropped).
    fn value(self) -> f64;
    /// `(sin x, cos x)`.
    fn sin_cos(self) -> (Self, Self);
    /// `k · self` for a constant `k`.
    #[inline(always)]
    fn scale(self, k: f64) -> Self {
        Self::cst(k) * self
    }
}

impl Real for f64 {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn scale(self, k: f64) -> Self {
        k * self
    }
}

/// `re + du ε` with `ε² = 0`: a value and its derivative along one direction.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Dual {
    /// The value.
    pub re: f64,
    /// Its derivative.
    pub du: f64,
}

impl Dual {
    /// A value with derivative `du`.
    #[inline(always)]
    pub fn new(re: f64, du: f64) -> Self {
        Self { re, du }
    }
}

impl Add for Dual {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.du + o.du)
    }
}

impl Sub for Dual {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.du - o.du)
    }
}

impl Mul for Dual {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(self.re * o.re, self.re * o.du + self.du * o.re)
    }
}

impl Div for Dual {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Self::new(
            self.re / o.re,
            (self.du * o.re - self.re * o.du) / (o.re * o.re),
        )
    }
}

impl Neg for Dual {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.re, -self.du)
    }
}

impl AddAssign for Dual {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl SubAssign for Dual {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl Real for Dual {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        Self::new(x, 0.0)
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.re);
        (Self::new(s, c * self.du), Self::new(c, -s * self.du))
    }
    #[inline(always)]
    fn scale(self, k: f64) -> Self {
        Self::new(k * self.re, k * self.du)
    }
}
