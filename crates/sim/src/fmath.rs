//! The transcendental functions of the simulation, one portable implementation for every
//! platform (the `libm` crate, a Rust port of musl's libm).
//!
//! IEEE 754 requires `+`, `−`, `×`, `÷` and `sqrt` to be correctly rounded, so they give the
//! same bits everywhere (Rust does not contract `a * b + c` into a fused multiply-add).
//! `sin`, `tanh`, `exp`, `powf`, … are not: `f64::sin` calls whatever the target links
//! (glibc natively, with FMA code paths chosen at run time; wasi-libc on wasm32-wasip1;
//! compiler-builtins' math in the browser), and the results differ in the last bits.
//! Through the closed loop those ULPs became different final states or metrics of every
//! preset between the native and the wasm build. Everything here is plain IEEE arithmetic
//! compiled from the same source, so a scenario gives identical bits on every platform
//! (`scripts/check_determinism.sh` checks native against wasm32-wasip1).
//!
//! The crate's `clippy.toml` disallows the `f64` methods these functions replace. `f64`'s
//! exact or correctly rounded operations (`sqrt`, `abs`, `floor`, `round`, `min`, `max`,
//! `clamp`, and `to_degrees`/`to_radians`, one multiplication each) stay as they are.
//! `mul_add` is not used: it is fused only with hardware FMA or a correctly rounded
//! software fallback, which not every platform has.

/// Sine (rad).
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine (rad).
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)`, the same bits as [`sin`] and [`cos`] separately.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Arc tangent (rad).
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// Four-quadrant arc tangent of `y / x` (rad), as `y.atan2(x)`.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// Arc cosine (rad).
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}

/// Arc sine (rad).
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// Tangent (rad).
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// Hyperbolic sine.
#[inline]
pub fn sinh(x: f64) -> f64 {
    libm::sinh(x)
}

/// Hyperbolic cosine.
#[inline]
pub fn cosh(x: f64) -> f64 {
    libm::cosh(x)
}

/// `(sinh x, cosh x)`, the same bits as [`sinh`] and [`cosh`] separately, for the price of
/// one where the two share their work: for `2^-26 ≤ |x| < ln 2` musl computes both from
/// `t = expm1(|x|)` (`sinh = ±½(2t − t²/(t + 1))`, `cosh = 1 + t²/(2(1 + t))`), so one
/// `expm1` serves both, with musl's own formulas; below `2^-26` they are `(x, 1)`. Elsewhere
/// (`cosh` switches to `exp` at `ln 2`, `sinh` at 1) it calls the two. Law (19) takes both
/// of every error component in every stage, and its errors stay below `ln 2` once it tracks.
#[inline]
pub fn sinh_cosh(x: f64) -> (f64, f64) {
    let w = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    // musl's thresholds on the high word of |x|: ln 2 (cosh's expm1 branch) and 2^-26.
    if w < 0x3fe6_2e42 {
        if w < 0x3ff0_0000 - (26 << 20) {
            return (x, 1.0);
        }
        let t = libm::expm1(x.abs());
        let h = if x.is_sign_negative() { -0.5 } else { 0.5 };
        return (
            h * (2.0 * t - t * t / (t + 1.0)),
            1.0 + t * t / (2.0 * (1.0 + t)),
        );
    }
    (sinh(x), cosh(x))
}

/// Hyperbolic tangent.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// `e^x`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `ln(1 + x)`, accurate near `x = 0`.
#[inline]
pub fn ln_1p(x: f64) -> f64 {
    libm::log1p(x)
}

/// Base-10 logarithm.
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// `x^y`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// `x^n` by repeated squaring, the operations of compiler-builtins' `__powidf2` (what
/// `f64::powi` lowers to, when LLVM does not rewrite it) in plain IEEE arithmetic.
#[inline]
pub fn powi(x: f64, n: i32) -> f64 {
    let mut base = x;
    let mut e = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if e & 1 == 1 {
            r *= base;
        }
        e >>= 1;
        if e == 0 {
            break;
        }
        base *= base;
    }
    if n < 0 {
        1.0 / r
    } else {
        r
    }
}

/// `√(x² + y²)` without undue overflow or underflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}
