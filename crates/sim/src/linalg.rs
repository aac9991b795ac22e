//! Fixed-size linear algebra aliases (nalgebra, stack allocated, monomorphised per joint count).

/// A column vector of `N` joint quantities.
pub type Vector<const N: usize> = nalgebra::SVector<f64, N>;
/// An `N × N` joint-space matrix.
pub type Matrix<const N: usize> = nalgebra::SMatrix<f64, N, N>;

/// Solves `M x = b` for a symmetric positive definite `M` (the inertia matrix).
///
/// `x` is finite (not NaN, not ±∞), as [`f64::is_finite`], in two floating-point
/// instructions: `x − x` is 0 exactly for finite `x`. Written as `is_finite` (`|x| < ∞`),
/// alone or beside another comparison of `x`, LLVM makes it a class test that x86 computes
/// in a dozen integer instructions (moved out of the vector registers first).
#[inline(always)]
#[allow(clippy::eq_op)] // x − x is the test: it is NaN for ∞ and NaN.
pub fn finite(x: f64) -> bool {
    x - x == 0.0
}

/// 2×2 and 3×3 use the closed-form inverse (fast path of every RK4 stage); larger sizes
/// use a Cholesky factorisation. Returns `None` when `M` is singular or not finite.
#[inline]
pub fn solve_spd<const N: usize>(m: &Matrix<N>, b: &Vector<N>) -> Option<Vector<N>> {
    if N == 2 {
        // Cramer's rule, the same arithmetic a hand-written loop does.
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        // `det` finite and positive, in two comparisons (NaN fails both).
        if !(det > 0.0 && finite(det)) {
            return None;
        }
        let mut x = Vector::<N>::zeros();
        x[0] = (m[(1, 1)] * b[0] - m[(0, 1)] * b[1]) / det;
        x[1] = (m[(0, 0)] * b[1] - m[(1, 0)] * b[0]) / det;
        Some(x)
    } else if N <= 3 {
        m.try_inverse().map(|inv| inv * b)
    } else {
        m.cholesky().map(|c| c.solve(b))
    }
}

/// `v` in the first coordinates and `fill` beyond its end (an arm's coordinates at rest).
pub fn vector_padded<const N: usize>(v: &[f64], fill: f64) -> Vector<N> {
    Vector::<N>::from_fn(|i, _| v.get(i).copied().unwrap_or(fill))
}

/// `v` in the first coordinates and its last value repeated beyond (`empty` everywhere for
/// an empty `v`): a per-joint parameter or limit read for fewer joints than the capacity.
pub fn vector_extended<const N: usize>(v: &[f64], empty: f64) -> Vector<N> {
    vector_padded(v, v.last().copied().unwrap_or(empty))
}

/// Builds a vector from a slice that must hold exactly `N` values.
pub fn vector_from_slice<const N: usize>(values: &[f64]) -> Option<Vector<N>> {
    (values.len() == N).then(|| Vector::<N>::from_column_slice(values))
}
