//! Running a compiled program: one operation at a time on the scratch slots, over any
//! [`Real`] (the same `f64` operations, in the same order, on every lane), or over dual
//! numbers ([`Dual`]: a value and its derivative along one direction, forward mode), which
//! give a Lyapunov function's `V̇` through the same program.

use core::ops::{Add, Div, Mul, Neg, Sub};

use super::{Bin, Op, Un};
use crate::fmath;
use crate::real::{Fun, Fun2, Real};

/// What a program computes with: a [`Real`], or a [`Dual`].
pub(super) trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    fn constant(v: f64) -> Self;
    fn un(f: Un, x: Self) -> Self;
    fn bin(f: Bin, a: Self, b: Self) -> Self;
    /// `f64::clamp`'s choice (`lo` below it, `hi` above, NaN kept), without its panic for
    /// `lo > hi`.
    fn clamp3(x: Self, lo: Self, hi: Self) -> Self;
}

impl<T: Real> Num for T {
    #[inline]
    fn constant(v: f64) -> Self {
        T::splat(v)
    }

    #[inline]
    fn un(f: Un, x: T) -> T {
        match f {
            Un::Neg => -x,
            Un::Sin => x.fun(Fun::Sin),
            Un::Cos => x.fun(Fun::Cos),
            Un::Tan => x.fun(Fun::Tan),
            Un::Asin => x.fun(Fun::Asin),
            Un::Acos => x.fun(Fun::Acos),
            Un::Atan => x.fun(Fun::Atan),
            Un::Sinh => x.fun(Fun::Sinh),
            Un::Cosh => x.fun(Fun::Cosh),
            Un::Tanh => x.fun(Fun::Tanh),
            Un::Exp => x.fun(Fun::Exp),
            Un::Ln => x.fun(Fun::Ln),
            Un::Log10 => x.fun(Fun::Log10),
            Un::Sqrt => x.sqrt(),
            Un::Abs => x.abs(),
            Un::Sign => x.sign(),
        }
    }

    #[inline]
    fn bin(f: Bin, a: T, b: T) -> T {
        match f {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Pow => a.fun2(b, Fun2::Pow),
            Bin::Atan2 => a.fun2(b, Fun2::Atan2),
            Bin::Min => a.fun2(b, Fun2::Min),
            Bin::Max => a.fun2(b, Fun2::Max),
            Bin::Sat => (a / b).clamp(T::splat(-1.0), T::splat(1.0)),
        }
    }

    #[inline]
    fn clamp3(x: T, lo: T, hi: T) -> T {
        T::select(x.lt(lo), lo, T::select(x.gt(hi), hi, x))
    }
}

/// A value and its derivative along one direction (`d/dt` along the closed loop, for `V̇`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    /// The value.
    pub v: f64,
    /// Its derivative.
    pub d: f64,
}

impl Dual {
    /// A value with derivative `d`.
    pub fn new(v: f64, d: f64) -> Self {
        Self { v, d }
    }

    /// `f(v)` with derivative `f'(v) · d`; no derivative where `d` is 0 (so that a function
    /// singular where its argument does not move, `sqrt` at 0, gives 0, not NaN).
    fn chain(self, v: f64, slope: impl FnOnce() -> f64) -> Self {
        Self {
            v,
            d: if self.d == 0.0 { 0.0 } else { slope() * self.d },
        }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

impl Num for Dual {
    fn constant(v: f64) -> Self {
        Dual::new(v, 0.0)
    }

    fn un(f: Un, x: Dual) -> Dual {
        let v = x.v;
        match f {
            Un::Neg => -x,
            Un::Sin => x.chain(fmath::sin(v), || fmath::cos(v)),
            Un::Cos => x.chain(fmath::cos(v), || -fmath::sin(v)),
            Un::Tan => {
                let t = fmath::tan(v);
                x.chain(t, || 1.0 + t * t)
            }
            Un::Asin => x.chain(fmath::asin(v), || 1.0 / (1.0 - v * v).sqrt()),
            Un::Acos => x.chain(fmath::acos(v), || -1.0 / (1.0 - v * v).sqrt()),
            Un::Atan => x.chain(fmath::atan(v), || 1.0 / (1.0 + v * v)),
            Un::Sinh => x.chain(fmath::sinh(v), || fmath::cosh(v)),
            Un::Cosh => x.chain(fmath::cosh(v), || fmath::sinh(v)),
            Un::Tanh => {
                let t = fmath::tanh(v);
                x.chain(t, || 1.0 - t * t)
            }
            Un::Exp => {
                let e = fmath::exp(v);
                x.chain(e, || e)
            }
            Un::Ln => x.chain(fmath::ln(v), || 1.0 / v),
            Un::Log10 => x.chain(fmath::log10(v), || 1.0 / (v * std::f64::consts::LN_10)),
            Un::Sqrt => {
                let r = v.sqrt();
                x.chain(r, || 0.5 / r)
            }
            Un::Abs => x.chain(v.abs(), || v.sign()),
            Un::Sign => Dual::new(v.sign(), 0.0),
        }
    }

    fn bin(f: Bin, a: Dual, b: Dual) -> Dual {
        match f {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Pow => {
                let p = fmath::powf(a.v, b.v);
                let mut d = 0.0;
                if a.d != 0.0 {
                    d += b.v * fmath::powf(a.v, b.v - 1.0) * a.d;
                }
                if b.d != 0.0 {
                    d += p * fmath::ln(a.v) * b.d;
                }
                Dual::new(p, d)
            }
            Bin::Atan2 => Dual::new(
                fmath::atan2(a.v, b.v),
                (b.v * a.d - a.v * b.d) / (a.v * a.v + b.v * b.v),
            ),
            Bin::Min => {
                if b.v.is_nan() || a.v <= b.v {
                    a
                } else {
                    b
                }
            }
            Bin::Max => {
                if b.v.is_nan() || a.v >= b.v {
                    a
                } else {
                    b
                }
            }
            Bin::Sat => {
                let q = a / b;
                Self::clamp3(q, Dual::constant(-1.0), Dual::constant(1.0))
            }
        }
    }

    fn clamp3(x: Dual, lo: Dual, hi: Dual) -> Dual {
        if x.v < lo.v {
            lo
        } else if x.v > hi.v {
            hi
        } else {
            x
        }
    }
}

#[inline(always)]
pub(super) fn run<T: Num>(op: &Op, s: &mut [T]) {
    match *op {
        Op::Const { dst, value } => s[dst] = T::constant(value),
        Op::Copy { src, dst, len } => s.copy_within(src..src + len, dst),
        Op::Un { f, src, dst, len } => {
            for k in 0..len {
                s[dst + k] = T::un(f, s[src + k]);
            }
        }
        Op::Bin { f, a, b, dst, len } => {
            // The four arithmetic operators get a loop each (no choice per entry).
            macro_rules! each {
                (|$x:ident, $y:ident| $e:expr) => {
                    for k in 0..len {
                        let ($x, $y) = (s[a.at + k * a.step], s[b.at + k * b.step]);
                        s[dst + k] = $e;
                    }
                };
            }
            match f {
                Bin::Add => each!(|x, y| x + y),
                Bin::Sub => each!(|x, y| x - y),
                Bin::Mul => each!(|x, y| x * y),
                Bin::Div => each!(|x, y| x / y),
                _ => each!(|x, y| T::bin(f, x, y)),
            }
        }
        Op::Clamp {
            x,
            lo,
            hi,
            dst,
            len,
        } => {
            for k in 0..len {
                let (v, l, h) = (
                    s[x.at + k * x.step],
                    s[lo.at + k * lo.step],
                    s[hi.at + k * hi.step],
                );
                // max(lo, min(v, hi)) with f64::clamp's order, and no panic for lo > hi.
                s[dst + k] = T::clamp3(v, l, h);
            }
        }
        Op::MatVec { m, v, dst, n } => {
            for r in 0..n {
                let mut y = s[m + r] * s[v];
                for c in 1..n {
                    y = y + s[m + c * n + r] * s[v + c];
                }
                s[dst + r] = y;
            }
        }
        Op::MatMat { a, b, dst, n } => {
            for c in 0..n {
                for r in 0..n {
                    let mut y = s[a + r] * s[b + c * n];
                    for k in 1..n {
                        y = y + s[a + k * n + r] * s[b + c * n + k];
                    }
                    s[dst + c * n + r] = y;
                }
            }
        }
        Op::Transpose { src, dst, n } => {
            for c in 0..n {
                for r in 0..n {
                    s[dst + c * n + r] = s[src + r * n + c];
                }
            }
        }
        Op::Inverse { src, dst, n } => inverse(s, src, dst, n),
        Op::Dot { a, b, dst, n } => {
            let mut y = s[a] * s[b];
            for k in 1..n {
                y = y + s[a + k] * s[b + k];
            }
            s[dst] = y;
        }
    }
}

/// `A⁻¹` by Gauss–Jordan elimination without pivoting (column-major), which is stable for
/// the symmetric positive definite matrices a law inverts (`M`); a singular matrix gives
/// infinities or NaN, which the simulation reports as a non-finite torque.
fn inverse<T: Num>(s: &mut [T], src: usize, dst: usize, n: usize) {
    let mut a: Vec<T> = s[src..src + n * n].to_vec();
    let mut inv = vec![T::constant(0.0); n * n];
    for k in 0..n {
        inv[k * n + k] = T::constant(1.0);
    }
    for p in 0..n {
        let pivot = a[p * n + p];
        for c in 0..n {
            a[c * n + p] = a[c * n + p] / pivot;
            inv[c * n + p] = inv[c * n + p] / pivot;
        }
        for r in 0..n {
            if r == p {
                continue;
            }
            let f = a[p * n + r];
            for c in 0..n {
                a[c * n + r] = a[c * n + r] - f * a[c * n + p];
                inv[c * n + r] = inv[c * n + r] - f * inv[c * n + p];
            }
        }
    }
    s[dst..dst + n * n].copy_from_slice(&inv);
}
