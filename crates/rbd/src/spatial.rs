//! 3-vectors, 3 × 3 matrices and Featherstone's spatial vectors, all in **world coordinates**
//! about the world origin: a motion `(ω, v)` (angular velocity, velocity of the body point at
//! the origin), a force `(n, f)` (moment about the origin, force), a rigid-body inertia
//! `(m, h = m c, I_O)` (mass, first moment, rotational inertia about the origin).
//!
//! In world coordinates the tree algorithms need no coordinate transforms between bodies:
//! a subtree's inertia is the sum of its bodies', a parent's force the sum of its children's.

use crate::real::Real;

/// A 3-vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T>(pub [T; 3]);

/// A 3 × 3 matrix, row-major.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M3<T>(pub [[T; 3]; 3]);

impl<T: Real> V3<T> {
    /// The zero vector.
    #[inline(always)]
    pub fn zero() -> Self {
        Self([T::cst(0.0); 3])
    }
    /// A constant vector.
    #[inline(always)]
    pub fn cst(v: [f64; 3]) -> Self {
        Self([T::cst(v[0]), T::cst(v[1]), T::cst(v[2])])
    }
    /// `self + o`.
    #[inline(always)]
    pub fn plus(self, o: Self) -> Self {
        Self([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    /// `self − o`.
    #[inline(always)]
    pub fn minus(self, o: Self) -> Self {
        Self([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    /// `k · self`.
    #[inline(always)]
    pub fn times(self, k: T) -> Self {
        Self([k * self.0[0], k * self.0[1], k * self.0[2]])
    }
    /// `self · o`.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    /// `self × o`.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        let [a0, a1, a2] = self.0;
        let [b0, b1, b2] = o.0;
        Self([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    }
    /// The values (derivatives dropped).
    #[inline(always)]
    pub fn value(self) -> [f64; 3] {
        [self.0[0].value(), self.0[1].value(), self.0[2].value()]
    }
}

impl<T: Real> M3<T> {
    /// The identity.
    #[inline(always)]
    pub fn identity() -> Self {
        let (o, z) = (T::cst(1.0), T::cst(0.0));
        Self([[o, z, z], [z, o, z], [z, z, o]])
    }
    /// A constant matrix.
    #[inline(always)]
    pub fn cst(m: [[f64; 3]; 3]) -> Self {
        Self::from_fn(|r, c| T::cst(m[r][c]))
    }
    /// The matrix of entries `f(row, column)`, written out: `[_; 3]::map` and
    /// `std::array::from_fn` were left as calls in the tree algorithms' loops (callgrind: a
    /// third of CRBA's instructions), where nine literal entries inline.
    #[inline(always)]
    fn from_fn(f: impl Fn(usize, usize) -> T) -> Self {
        Self([
            [f(0, 0), f(0, 1), f(0, 2)],
            [f(1, 0), f(1, 1), f(1, 2)],
            [f(2, 0), f(2, 1), f(2, 2)],
        ])
    }
    /// `self x`.
    #[inline(always)]
    pub fn apply(&self, x: V3<T>) -> V3<T> {
        let row = |r: usize| self.0[r][0] * x.0[0] + self.0[r][1] * x.0[1] + self.0[r][2] * x.0[2];
        V3([row(0), row(1), row(2)])
    }
    /// `self o`.
    #[inline(always)]
    pub fn times(&self, o: &Self) -> Self {
        Self::from_fn(|r, c| {
            self.0[r][0] * o.0[0][c] + self.0[r][1] * o.0[1][c] + self.0[r][2] * o.0[2][c]
        })
    }
    /// `selfᵀ`.
    #[inline(always)]
    pub fn transpose(&self) -> Self {
        Self::from_fn(|r, c| self.0[c][r])
    }
    /// `self + o`.
    #[inline(always)]
    pub fn plus(&self, o: &Self) -> Self {
        Self::from_fn(|r, c| self.0[r][c] + o.0[r][c])
    }
    /// The rotation by `angle` about the unit `axis` (Rodrigues' formula,
    /// `I + sin θ [a]× + (1 − cos θ) [a]×²`).
    #[inline(always)]
    pub fn rotation(axis: [f64; 3], angle: T) -> Self {
        let (s, c) = angle.sin_cos();
        let k = T::cst(1.0) - c;
        let [x, y, z] = axis;
        Self([
            [
                c + k.scale(x * x),
                k.scale(x * y) - s.scale(z),
                k.scale(x * z) + s.scale(y),
            ],
            [
                k.scale(y * x) + s.scale(z),
                c + k.scale(y * y),
                k.scale(y * z) - s.scale(x),
            ],
            [
                k.scale(z * x) - s.scale(y),
                k.scale(z * y) + s.scale(x),
                c + k.scale(z * z),
            ],
        ])
    }
}

/// A spatial motion vector `(ω, v)` (world coordinates, about the origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T> {
    /// Angular part.
    pub w: V3<T>,
    /// Linear part: the velocity of the body point at the world origin.
    pub v: V3<T>,
}

/// A spatial force `(n, f)` (world coordinates, moment about the origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T> {
    /// Moment about the world origin.
    pub n: V3<T>,
    /// Force.
    pub f: V3<T>,
}

impl<T: Real> Motion<T> {
    /// Zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            w: V3::zero(),
            v: V3::zero(),
        }
    }
    /// `self + o`.
    #[inline(always)]
    pub fn plus(self, o: Self) -> Self {
        Self {
            w: self.w.plus(o.w),
            v: self.v.plus(o.v),
        }
    }
    /// `k · self`.
    #[inline(always)]
    pub fn times(self, k: T) -> Self {
        Self {
            w: self.w.times(k),
            v: self.v.times(k),
        }
    }
    /// The motion cross product `self ×m o` (`Ṡ = v × S` for a vector fixed in a body).
    #[inline(always)]
    pub fn cross_motion(self, o: Self) -> Self {
        Self {
            w: self.w.cross(o.w),
            v: self.w.cross(o.v).plus(self.v.cross(o.w)),
        }
    }
    /// The force cross product `self ×f f`.
    #[inline(always)]
    pub fn cross_force(self, f: Force<T>) -> Force<T> {
        Force {
            n: self.w.cross(f.n).plus(self.v.cross(f.f)),
            f: self.w.cross(f.f),
        }
    }
    /// The power `f · self`.
    #[inline(always)]
    pub fn dot(self, f: &Force<T>) -> T {
        self.w.dot(f.n) + self.v.dot(f.f)
    }
}

impl<T: Real> Force<T> {
    /// Zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            n: V3::zero(),
            f: V3::zero(),
        }
    }
    /// `self + o`.
    #[inline(always)]
    pub fn plus(self, o: Self) -> Self {
        Self {
            n: self.n.plus(o.n),
            f: self.f.plus(o.f),
        }
    }
}

/// A rigid body's (or a subtree's) spatial inertia in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<T> {
    /// Mass.
    pub m: T,
    /// First moment `m c` (c: the centre of mass).
    pub h: V3<T>,
    /// Rotational inertia about the world origin.
    pub i: M3<T>,
}

impl<T: Real> Inertia<T> {
    /// No inertia.
    #[inline(always)]
    pub fn zero() -> Self {
        let z = T::cst(0.0);
        Self {
            m: z,
            h: V3::zero(),
            i: M3([[z; 3]; 3]),
        }
    }
    /// A body of mass `m` with its centre of mass at `c` and rotational inertia `ic` about
    /// it (world axes): `I_O = I_c + m (|c|² 1 − c cᵀ)`.
    #[inline(always)]
    pub fn from_com(m: T, c: V3<T>, ic: &M3<T>) -> Self {
        let cc = c.dot(c);
        let mut i = *ic;
        for r in 0..3 {
            for k in 0..3 {
                let d = if r == k { cc } else { T::cst(0.0) };
                i.0[r][k] += m * (d - c.0[r] * c.0[k]);
            }
        }
        Self {
            m,
            h: c.times(m),
            i,
        }
    }
    /// `self + o`.
    #[inline(always)]
    pub fn plus(&self, o: &Self) -> Self {
        Self {
            m: self.m + o.m,
            h: self.h.plus(o.h),
            i: self.i.plus(&o.i),
        }
    }
    /// The momentum `I x`: `(I_O ω + h × v, m v − h × ω)`.
    #[inline(always)]
    pub fn apply(&self, x: Motion<T>) -> Force<T> {
        Force {
            n: self.i.apply(x.w).plus(self.h.cross(x.v)),
            f: x.v.times(self.m).minus(self.h.cross(x.w)),
        }
    }
    /// The 6 × 6 matrix, acting on `[ω; v]` and giving `[n; f]`.
    pub fn matrix(&self) -> [[T; 6]; 6] {
        let z = T::cst(0.0);
        let mut out = [[z; 6]; 6];
        let [hx, hy, hz] = self.h.0;
        // [h]× (the moment of v) and −[h]× (the force of ω).
        let hc = [[z, -hz, hy], [hz, z, -hx], [-hy, hx, z]];
        for r in 0..3 {
            for c in 0..3 {
                out[r][c] = self.i.0[r][c];
                out[r][c + 3] = hc[r][c];
                out[r + 3][c] = -hc[r][c];
            }
            out[r + 3][r + 3] = self.m;
        }
        out
    }
}
