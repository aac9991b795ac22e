//! `F`: [`LANES`] `f64` values operated on together (one trajectory per lane), and the
//! sine and cosine of all lanes at once **bit for bit equal to [`crate::fmath`]** (the `libm`
//! crate's musl algorithm, written without branches).
//!
//! Every operation is a plain loop over a fixed-size array marked `#[inline(always)]`:
//! inside the engine's `#[target_feature]` functions LLVM turns each into one or two
//! AVX-512 (or AVX2) instructions, and elsewhere into SSE2 or wasm code. Rust never fuses
//! `a * b + c`, so every lane performs exactly the IEEE operations the scalar code performs,
//! in the same order, and gets the same bits. The transcendental functions other than
//! `sin`/`cos` (`cosh`, `tanh`, `atan`, `exp`, `ln_1p`) are evaluated per lane by
//! [`crate::fmath`] ([`F::map`]): exact, not vectorised.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// Trajectories per lane group: 8 `f64`, one AVX-512 register (two AVX2 ones).
pub const LANES: usize = 8;

/// One `f64` per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct F(pub [f64; LANES]);

/// A per-lane condition: all bits set (true) or clear (false).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct Mask(pub [u64; LANES]);

macro_rules! binary {
    ($trait:ident, $fn:ident, $op:tt) => {
        impl $trait for F {
            type Output = F;
            #[inline(always)]
            fn $fn(self, rhs: F) -> F {
                let mut out = [0.0; LANES];
                for i in 0..LANES {
                    out[i] = self.0[i] $op rhs.0[i];
                }
                F(out)
            }
        }
    };
}
binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

impl core::ops::AddAssign for F {
    #[inline(always)]
    fn add_assign(&mut self, rhs: F) {
        *self = *self + rhs;
    }
}

impl core::ops::SubAssign for F {
    #[inline(always)]
    fn sub_assign(&mut self, rhs: F) {
        *self = *self - rhs;
    }
}

/// The tree algorithms ([`brazo_rbd`]) run on lanes through this: every operation the `f64`
/// one lane by lane, `sin_cos` [`sin_cos`] (musl's `sincos`, bit for bit).
impl brazo_rbd::Real for F {
    #[inline(always)]
    fn cst(x: f64) -> Self {
        F::splat(x)
    }
    /// The first lane's value.
    #[inline(always)]
    fn value(self) -> f64 {
        self.0[0]
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = -self.0[i];
        }
        F(out)
    }
}

macro_rules! compare {
    ($fn:ident, $op:tt) => {
        #[doc = concat!("Per-lane `self ", stringify!($op), " rhs`.")]
        #[inline(always)]
        pub fn $fn(self, rhs: F) -> Mask {
            let mut out = [0_u64; LANES];
            for i in 0..LANES {
                out[i] = if self.0[i] $op rhs.0[i] { u64::MAX } else { 0 };
            }
            Mask(out)
        }
    };
}

impl F {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> F {
        F([v; LANES])
    }

    /// Every lane zero.
    #[inline(always)]
    pub fn zero() -> F {
        F([0.0; LANES])
    }

    /// `f` of every lane, one call per lane (for functions not vectorised here).
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = f(self.0[i]);
        }
        F(out)
    }

    /// `self · a + b` rounded once, as `f64::mul_add`: one fused instruction where the
    /// function is compiled with FMA (AVX2, AVX-512), a call elsewhere (x86-64's baseline:
    /// glibc's `fma`; wasm: compiler-builtins' port of musl's), correctly rounded either
    /// way, so the same bits on every target (`tests/batch.rs` checks the baseline against
    /// AVX). For [`super::Numerics::Fast`] only: the scalar engine and the exact lanes do
    /// not fuse (`src/fmath.rs`), and fused code is slow where the hardware lacks FMA.
    #[inline(always)]
    #[allow(clippy::disallowed_methods)]
    pub fn mul_add(self, a: F, b: F) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = self.0[i].mul_add(a.0[i], b.0[i]);
        }
        F(out)
    }

    /// `|x|` (clears the sign bit, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = self.0[i].abs();
        }
        F(out)
    }

    /// Correctly rounded square root, as `f64::sqrt`.
    #[inline(always)]
    pub fn sqrt(self) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = self.0[i].sqrt();
        }
        F(out)
    }

    /// `f64::clamp` per lane (NaN stays NaN).
    #[inline(always)]
    pub fn clamp(self, lo: F, hi: F) -> F {
        let x = Mask::select(self.lt(lo), lo, self);
        Mask::select(x.gt(hi), hi, x)
    }

    compare!(lt, <);
    compare!(gt, >);
    compare!(le, <=);
    compare!(eq, ==);

    /// Per-lane "finite" (not NaN, not ±∞): `x − x == 0`, which holds exactly for finite
    /// `x` (∞ − ∞ and NaN − NaN are NaN). Two vector instructions: written as
    /// `f64::is_finite` (or `|x| < ∞`), LLVM turns the test, and its conjunction with a
    /// comparison, into a floating-point class test that it then computes lane by lane
    /// in integer code (about 30 instructions a lane, measured in the solve's `det` test).
    #[inline(always)]
    #[allow(clippy::eq_op)] // x − x is the test: it is not 0 for ∞ and NaN.
    pub fn is_finite(self) -> Mask {
        (self - self).eq(F::zero())
    }

    /// The bits of every lane.
    #[inline(always)]
    pub fn to_bits(self) -> [u64; LANES] {
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = self.0[i].to_bits();
        }
        out
    }

    /// Lanes from their bits.
    #[inline(always)]
    pub fn from_bits(bits: [u64; LANES]) -> F {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = f64::from_bits(bits[i]);
        }
        F(out)
    }
}

impl Mask {
    /// Every lane `on`.
    #[inline(always)]
    pub fn splat(on: bool) -> Mask {
        Mask([if on { u64::MAX } else { 0 }; LANES])
    }

    /// `a` where the mask is set, `b` elsewhere.
    #[inline(always)]
    pub fn select(self, a: F, b: F) -> F {
        let (a, b) = (a.to_bits(), b.to_bits());
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = (a[i] & self.0[i]) | (b[i] & !self.0[i]);
        }
        F::from_bits(out)
    }

    /// Per-lane and.
    #[inline(always)]
    pub fn and(self, o: Mask) -> Mask {
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = self.0[i] & o.0[i];
        }
        Mask(out)
    }

    /// Per-lane or.
    #[inline(always)]
    pub fn or(self, o: Mask) -> Mask {
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = self.0[i] | o.0[i];
        }
        Mask(out)
    }

    /// Per-lane negation.
    #[inline(always)]
    pub fn invert(self) -> Mask {
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = !self.0[i];
        }
        Mask(out)
    }

    /// Whether any lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        let mut acc = 0_u64;
        for i in 0..LANES {
            acc |= self.0[i];
        }
        acc != 0
    }

    /// Whether lane `i` is set.
    #[inline(always)]
    pub fn get(self, i: usize) -> bool {
        self.0[i] != 0
    }
}

impl crate::real::Cond for Mask {
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        Mask::and(self, other)
    }

    #[inline(always)]
    fn or(self, other: Self) -> Self {
        Mask::or(self, other)
    }
}

/// The laws run on lanes through this ([`crate::real`]): every operation is the `f64` one,
/// lane by lane.
impl crate::real::Real for F {
    type Cond = Mask;

    crate::real::scratch_of!(F, F::zero());

    #[inline(always)]
    fn splat(v: f64) -> Self {
        F::splat(v)
    }

    #[inline(always)]
    fn zero() -> Self {
        F::zero()
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        F::map(self, f)
    }

    #[inline(always)]
    fn map2(self, f: impl Fn(f64) -> (f64, f64)) -> (Self, Self) {
        let (mut a, mut b) = ([0.0; LANES], [0.0; LANES]);
        for i in 0..LANES {
            (a[i], b[i]) = f(self.0[i]);
        }
        (F(a), F(b))
    }

    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = [0.0; LANES];
        for i in 0..LANES {
            out[i] = f(self.0[i], other.0[i]);
        }
        F(out)
    }

    #[inline(always)]
    fn abs(self) -> Self {
        F::abs(self)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        F::sqrt(self)
    }

    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        F::clamp(self, lo, hi)
    }

    #[inline(always)]
    fn lt(self, other: Self) -> Mask {
        F::lt(self, other)
    }

    #[inline(always)]
    fn gt(self, other: Self) -> Mask {
        F::gt(self, other)
    }

    #[inline(always)]
    fn le(self, other: Self) -> Mask {
        F::le(self, other)
    }

    #[inline(always)]
    fn ge(self, other: Self) -> Mask {
        F::le(other, self)
    }

    #[inline(always)]
    fn select(c: Mask, a: Self, b: Self) -> Self {
        c.select(a, b)
    }
}

// musl's constants (libm 0.2: k_sin.rs, k_cos.rs, rem_pio2.rs), with musl's digits.
#[allow(clippy::excessive_precision)]
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
#[allow(clippy::excessive_precision)]
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
#[allow(clippy::excessive_precision)]
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
#[allow(clippy::excessive_precision)]
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
#[allow(clippy::excessive_precision)]
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
#[allow(clippy::excessive_precision)]
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
#[allow(clippy::excessive_precision)]
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
#[allow(clippy::excessive_precision)]
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
#[allow(clippy::excessive_precision)]
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
#[allow(clippy::excessive_precision)]
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
#[allow(clippy::excessive_precision)]
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
#[allow(clippy::excessive_precision)]
const C6: f64 = -1.135_964_755_778_819_482_65e-11;
const TO_INT: f64 = 1.5 / f64::EPSILON;
/// musl's `invpio2` (0x3FE45F306DC9C883) is the correctly rounded 2/π.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
#[allow(clippy::excessive_precision)]
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
#[allow(clippy::excessive_precision)]
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
#[allow(clippy::excessive_precision)]
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
#[allow(clippy::excessive_precision)]
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
#[allow(clippy::excessive_precision)]
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
#[allow(clippy::excessive_precision)]
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;

/// musl's `__sin(x, y, iy)` for both `iy`: `(iy = 0, iy = 1)` (they share the polynomial).
#[inline(always)]
fn k_sin(x: F, y: F) -> (F, F) {
    let z = x * x;
    let w = z * z;
    let r = F::splat(S2)
        + z * (F::splat(S3) + z * F::splat(S4))
        + z * w * (F::splat(S5) + z * F::splat(S6));
    let v = z * x;
    let iy0 = x + v * (F::splat(S1) + z * r);
    let iy1 = x - ((z * (F::splat(0.5) * y - v * r) - y) - v * F::splat(S1));
    (iy0, iy1)
}

/// musl's `__cos(x, y)`.
#[inline(always)]
fn k_cos(x: F, y: F) -> F {
    let z = x * x;
    cos_from(z, z * cos_poly(z) - x * y)
}

/// `__cos`'s polynomial `r` of `z = x²`.
#[inline(always)]
fn cos_poly(z: F) -> F {
    let w = z * z;
    z * (F::splat(C1) + z * (F::splat(C2) + z * F::splat(C3)))
        + w * w * (F::splat(C4) + z * (F::splat(C5) + z * F::splat(C6)))
}

/// `__cos`'s last steps, from `z = x²` and its correction `z·r − x·y`.
#[inline(always)]
fn cos_from(z: F, correction: F) -> F {
    let hz = F::splat(0.5) * z;
    let w = F::splat(1.0) - hz;
    w + (((F::splat(1.0) - w) - hz) + correction)
}

/// `(sin, cos)` of `x = n·π/2 + y` from `(sin y, cos y)` and the low bits of
/// `n + 1.5·2^52` (n & 3, exact for |n| < 2^51, two's complement).
#[inline(always)]
fn quadrant(qbits: &[u64; LANES], s: F, c: F) -> (F, F) {
    let odd = test(qbits, |b| b & 1 != 0);
    let upper = test(qbits, |b| b & 2 != 0);
    // n&3: 0 → (s, c), 1 → (c, −s), 2 → (−s, −c), 3 → (−c, s).
    let sin_r = odd.select(c, s);
    let cos_r = odd.select(-s, c);
    (upper.select(-sin_r, sin_r), upper.select(-cos_r, cos_r))
}

/// The scalar function's `(sin, cos)` on the lanes beyond `2^20 π/2` (and ±∞, NaN), where
/// the lane reductions do not hold.
#[inline(always)]
fn scalar_where_large(x: F, (mut sin_out, mut cos_out): (F, F)) -> (F, F) {
    let large = word_le(x.abs(), 0x4139_21fa).invert();
    if large.any() {
        for i in 0..LANES {
            if large.get(i) {
                let (s, c) = crate::fmath::sin_cos(x.0[i]);
                sin_out.0[i] = s;
                cos_out.0[i] = c;
            }
        }
    }
    (sin_out, cos_out)
}

/// One refinement round of musl's `rem_pio2` "medium" case, applied where `m` is set.
#[inline(always)]
fn refine(m: Mask, f_n: F, r: F, w: F, y0: F, p: f64, pt: f64) -> (F, F, F) {
    let t = r;
    let w2 = f_n * F::splat(p);
    let r2 = t - w2;
    let w2 = f_n * F::splat(pt) - ((t - r2) - w2);
    let y2 = r2 - w2;
    (m.select(r2, r), m.select(w2, w), m.select(y2, y0))
}

/// Exponent distance `ex − ey > k` per lane, in floating point: `|y0| · 2^k` below `2^ex`
/// (`scale = 2^k`; exact, the scaling is a power of two).
#[inline(always)]
fn cancelled(pow2_ex: F, y0: F, scale: f64) -> Mask {
    (y0.abs() * F::splat(scale)).lt(pow2_ex)
}

/// Per-lane `f(word)` as a mask.
#[inline(always)]
fn test(words: &[u64; LANES], f: impl Fn(u64) -> bool) -> Mask {
    let mut out = [0_u64; LANES];
    for i in 0..LANES {
        out[i] = if f(words[i]) { u64::MAX } else { 0 };
    }
    Mask(out)
}

/// `|x|`'s high word is at most `word`.
#[inline(always)]
fn word_le(ax: F, word: u64) -> Mask {
    ax.lt(F::splat(f64::from_bits((word + 1) << 32)))
}

/// `|x|`'s high word is `word`.
#[inline(always)]
fn word_eq(ax: F, word: u64) -> Mask {
    F::splat(f64::from_bits(word << 32))
        .le(ax)
        .and(word_le(ax, word))
}

/// `(sin x, cos x)` of every lane, bit for bit [`crate::fmath::sin_cos`].
///
/// musl reduces `|x| ≤ 9π/4` by fixed multiples of `π/2` (one round) and larger arguments
/// below `2^20 π/2` by `rint(2x/π)` with up to three rounds; both are reproduced per lane
/// with selects (no branch depends on one lane). Lanes beyond `2^20 π/2` (≈ 1.6e6 rad,
/// reached only by a diverging run), infinities and NaN take the scalar function.
#[inline(always)]
pub fn sin_cos(x: F) -> (F, F) {
    // musl's case split on the high word of |x|, as comparisons of |x| (NaN compares
    // false everywhere and ends in the scalar fallback).
    let ax = x.abs();
    let one = F::splat(1.0);
    let zero = F::zero();
    let small = word_le(ax, 0x3fe9_21fb);
    let le_5pi4 = word_le(ax, 0x400f_6a7a);
    let le_9pi4 = word_le(ax, 0x401c_463b);
    // (hw & 0xfffff) == 0x921fb with π/4 < |x| ≤ 5π/4: hw is 0x3ff921fb or 0x400921fb.
    let near_1_2 = word_eq(ax, 0x3ff9_21fb).or(word_eq(ax, 0x4009_21fb));
    let near_3_4 = word_eq(ax, 0x4012_d97c).or(word_eq(ax, 0x4019_21fb));
    let medium = small.invert().and(
        le_5pi4
            .and(near_1_2)
            .or(le_5pi4.invert().and(le_9pi4).and(near_3_4))
            .or(le_9pi4.invert()),
    );
    // The fixed n of |x| ≤ 9π/4: 1 to 4, with the sign of x (0 for |x| ≤ π/4, which musl
    // does not reduce: y0 = x, y1 = 0 then).
    let n_abs = small.select(zero, one)
        + word_le(ax, 0x4002_d97c).select(zero, one)
        + le_5pi4.select(zero, one)
        + word_le(ax, 0x4015_fdbc).select(zero, one);
    let n_fixed = {
        let (nb, xb) = (n_abs.to_bits(), x.to_bits());
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = nb[i] | (xb[i] & 0x8000_0000_0000_0000);
        }
        F::from_bits(out)
    };
    let pow2_ex = {
        let xb = x.to_bits();
        let mut out = [0_u64; LANES];
        for i in 0..LANES {
            out[i] = xb[i] & 0x7ff0_0000_0000_0000;
        }
        F::from_bits(out)
    };
    // Medium: rint(x / (π/2)) by the 1.5·2^52 trick.
    let tmp = x * F::splat(INV_PIO2) + F::splat(TO_INT);
    let f_med = tmp - F::splat(TO_INT);
    let f_n = medium.select(f_med, n_fixed);
    let r = x - f_n * F::splat(PIO2_1);
    let w = f_n * F::splat(PIO2_1T);
    let y0 = r - w;
    let round2 = medium.and(cancelled(pow2_ex, y0, 65_536.0));
    let (r, w, y0) = if round2.any() {
        let (r, w, y0) = refine(round2, f_n, r, w, y0, PIO2_2, PIO2_2T);
        let round3 = round2.and(cancelled(pow2_ex, y0, 562_949_953_421_312.0));
        if round3.any() {
            refine(round3, f_n, r, w, y0, PIO2_3, PIO2_3T)
        } else {
            (r, w, y0)
        }
    } else {
        (r, w, y0)
    };
    let y1 = (r - y0) - w;
    // |x| ≤ π/4 (n = 0, y0 = x, y1 = 0): musl's cosine is the same `__cos(x, 0)`, its sine
    // the `iy = 0` form.
    let (s_small, s_reduced) = k_sin(y0, y1);
    let s = small.select(s_small, s_reduced);
    let c = k_cos(y0, y1);
    let (sin_r, cos_r) = quadrant(&(f_n + F::splat(TO_INT)).to_bits(), s, c);
    // |x| < 2^-27·√2 gives (x, 1).
    let tiny = ax.lt(F::splat(f64::from_bits(0x3e46_a09e_u64 << 32)));
    scalar_where_large(x, (tiny.select(x, sin_r), tiny.select(one, cos_r)))
}

/// `(sin x, cos x)` of every lane within about one ulp, **not** bit for bit `fmath`: the
/// fast numerics of [`crate::batch::Numerics::Fast`]. One reduction for every lane, by
/// `n = rint(2x/π)` against musl's three-part `π/2` (its first two parts have 33
/// significant bits, so `n·p` is exact for `|n| < 2^20`), then musl's kernel polynomials
/// on the reduced argument without its tail, in Horner's form with fused multiply-adds.
/// Fused operations round once on every target ([`F::mul_add`]), so every instruction set
/// and wasm give the same bits (the baseline and wasm slowly, by a library call). Lanes
/// beyond `2^20 π/2`, infinities and NaN take the scalar function, as in [`sin_cos`].
#[inline(always)]
pub fn sin_cos_fast(x: F) -> (F, F) {
    let sp = F::splat;
    let tmp = x.mul_add(sp(INV_PIO2), sp(TO_INT));
    let f_n = tmp - sp(TO_INT);
    let m_n = -f_n;
    let r = m_n.mul_add(sp(PIO2_1), x);
    let r = m_n.mul_add(sp(PIO2_2), r);
    let r = m_n.mul_add(sp(PIO2_3), r);
    let z = r * r;
    // sin r = r + r z (S1 + z (S2 + … + z S6)).
    let ps = z.mul_add(sp(S6), sp(S5));
    let ps = z.mul_add(ps, sp(S4));
    let ps = z.mul_add(ps, sp(S3));
    let ps = z.mul_add(ps, sp(S2));
    let ps = z.mul_add(ps, sp(S1));
    let s = (r * z).mul_add(ps, r);
    // cos r = w + (((1 − w) − z/2) + z² (C1 + z (C2 + … + z C6))), w = 1 − z/2: musl's
    // `__cos` with the rounding error of w carried.
    let pc = z.mul_add(sp(C6), sp(C5));
    let pc = z.mul_add(pc, sp(C4));
    let pc = z.mul_add(pc, sp(C3));
    let pc = z.mul_add(pc, sp(C2));
    let pc = z.mul_add(pc, sp(C1));
    let hz = sp(0.5) * z;
    let w = sp(1.0) - hz;
    let c = w + (z * z).mul_add(pc, (sp(1.0) - w) - hz);
    scalar_where_large(x, quadrant(&tmp.to_bits(), s, c))
}

/// The largest increment (rad) [`rotate`] takes: there the Taylor series of
/// [`sin_cosm1_small`] end below 3·10⁻¹⁹ (`d¹¹/11!` and `d¹⁰/10!`), under a thousandth of
/// an ulp of the results.
pub const SMALL_ANGLE: f64 = 0.0625;

/// `(sin d, cos d − 1)` for `|d| ≤` [`SMALL_ANGLE`]: their Taylor series to `d⁹` and `d⁸`,
/// in Horner's form with fused multiply-adds (for [`super::Numerics::Fast`] only). Nine
/// fused operations and three products, where [`sin_cos_fast`] takes about fifty.
#[inline(always)]
pub fn sin_cosm1_small(d: F) -> (F, F) {
    let sp = F::splat;
    let z = d * d;
    // sin d = d + d z (−1/3! + z (1/5! − z (1/7! − z/9!))).
    let ps = z.mul_add(sp(1.0 / 362_880.0), sp(-1.0 / 5_040.0));
    let ps = z.mul_add(ps, sp(1.0 / 120.0));
    let ps = z.mul_add(ps, sp(-1.0 / 6.0));
    let s = (d * z).mul_add(ps, d);
    // cos d − 1 = z (−1/2! + z (1/4! − z (1/6! − z/8!))).
    let pc = z.mul_add(sp(1.0 / 40_320.0), sp(-1.0 / 720.0));
    let pc = z.mul_add(pc, sp(1.0 / 24.0));
    let pc = z.mul_add(pc, sp(-0.5));
    (s, z * pc)
}

/// `(sin(a + d), cos(a + d))` from `(sin a, cos a)` and a small `d` (`|d| ≤`
/// [`SMALL_ANGLE`]) by the addition formulas, each written as `sin a` (or `cos a`) plus a
/// correction below `|d|`, so that the sum rounds once at the result's scale: within an
/// ulp of the values [`sin_cos_fast`] gives for `a + d`, at a fifth of its cost. For
/// [`super::Numerics::Fast`] only: how an RK4 stage's angles come from the step's start.
#[inline(always)]
pub fn rotate((s, c): (F, F), d: F) -> (F, F) {
    let (sd, cm1) = sin_cosm1_small(d);
    (s + c.mul_add(sd, s * cm1), c + c.mul_add(cm1, -(s * sd)))
}

/// `sin x` of every lane, bit for bit [`crate::fmath::sin`].
#[inline(always)]
pub fn sin(x: F) -> F {
    sin_cos(x).0
}
