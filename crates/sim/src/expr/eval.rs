//! Running a compiled program: one operation at a time on the scratch slots, over any
//! [`Real`] (the same `f64` operations, in the same order, on every lane).

use super::{Bin, Op, Un};
use crate::fmath;
use crate::real::Real;

#[inline]
fn un<T: Real>(f: Un, x: T) -> T {
    match f {
        Un::Neg => -x,
        Un::Sin => x.map(fmath::sin),
        Un::Cos => x.map(fmath::cos),
        Un::Tan => x.map(fmath::tan),
        Un::Asin => x.map(fmath::asin),
        Un::Acos => x.map(fmath::acos),
        Un::Atan => x.map(fmath::atan),
        Un::Sinh => x.map(fmath::sinh),
        Un::Cosh => x.map(fmath::cosh),
        Un::Tanh => x.map(fmath::tanh),
        Un::Exp => x.map(fmath::exp),
        Un::Ln => x.map(fmath::ln),
        Un::Log10 => x.map(fmath::log10),
        Un::Sqrt => x.sqrt(),
        Un::Abs => x.abs(),
        Un::Sign => x.sign(),
    }
}

#[inline]
fn bin<T: Real>(f: Bin, a: T, b: T) -> T {
    match f {
        Bin::Add => a + b,
        Bin::Sub => a - b,
        Bin::Mul => a * b,
        Bin::Div => a / b,
        Bin::Pow => a.zip_map(b, fmath::powf),
        Bin::Atan2 => a.zip_map(b, fmath::atan2),
        Bin::Min => a.zip_map(b, f64::min),
        Bin::Max => a.zip_map(b, f64::max),
        Bin::Sat => (a / b).clamp(T::splat(-1.0), T::splat(1.0)),
    }
}

pub(super) fn run<T: Real>(op: &Op, s: &mut [T]) {
    match *op {
        Op::Const { dst, value } => s[dst] = T::splat(value),
        Op::Copy { src, dst, len } => s.copy_within(src..src + len, dst),
        Op::Un { f, src, dst, len } => {
            for k in 0..len {
                s[dst + k] = un(f, s[src + k]);
            }
        }
        Op::Bin { f, a, b, dst, len } => {
            for k in 0..len {
                s[dst + k] = bin(f, s[a.at + k * a.step], s[b.at + k * b.step]);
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
                s[dst + k] = T::select(v.lt(l), l, T::select(v.gt(h), h, v));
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
fn inverse<T: Real>(s: &mut [T], src: usize, dst: usize, n: usize) {
    let mut a: Vec<T> = s[src..src + n * n].to_vec();
    let mut inv = vec![T::zero(); n * n];
    for k in 0..n {
        inv[k * n + k] = T::splat(1.0);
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
