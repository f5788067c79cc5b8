//! The float type the model is generic over (f64 reference, f32 like the GPU kernel) and a small 3-vector.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use super::simd::Simd;

/// A float the dynamic model can run in. f64 is the reference; f32 runs the same code as the
/// WGSL kernel does, so the two can be compared to separate rounding from translation errors.
/// It is also the one-lane [`Simd`] number, so the physics written for lanes runs on it as is.
pub trait Real:
    num_traits::Float
    + Debug
    + Default
    + Send
    + Sync
    + AddAssign
    + SubAssign
    + 'static
    + Simd<Scalar = Self, Mask = bool>
{
    /// Converts a model constant (always held in f64) to this type.
    fn c(x: f64) -> Self;
    fn f64(self) -> f64;
    /// Below this argument sin(x)/x is taken from its five-term series (`dynamics::rotation::sinc`),
    /// whose first dropped term, x^10/11!, is there under 0.03 ulp. In f64, 0.1: over [0, 0.1]
    /// the series and libm's sin(x)/x differ by at most 1.1e-16 relative (one rounding), and a
    /// carrier's rotation stays far below 0.1 rad, so the event needs no sin at all (on SIMD
    /// lanes a sin is one libm call per lane). In f32 it is the kernel's 0.5, which a GPU needs
    /// because its sin has only an absolute error bound.
    const SINC_SERIES_BELOW: f64;
    /// Below this |theta|^2 the rotation-rate factor is taken from its five-term series
    /// (`dynamics::rotation_rate`), which is there more accurate in this type than the closed
    /// form (whose 1 - h cot h cancels); in f32 the kernel's 1.
    const RATE_SERIES_BELOW: f64;
}

impl Real for f64 {
    const SINC_SERIES_BELOW: f64 = 0.1;
    const RATE_SERIES_BELOW: f64 = 1e-2;
    #[inline(always)]
    fn c(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn f64(self) -> f64 {
        self
    }
}

impl Real for f32 {
    const SINC_SERIES_BELOW: f64 = 0.5;
    const RATE_SERIES_BELOW: f64 = 1.0;
    #[inline(always)]
    fn c(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn f64(self) -> f64 {
        self as f64
    }
}

/// A plain 3-vector; the inner loop uses it instead of nalgebra to keep the CPU reference
/// line-by-line comparable with the WGSL kernel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    pub fn from_f64(v: [f64; 3]) -> Self {
        Self::new(T::c(v[0]), T::c(v[1]), T::c(v[2]))
    }
    pub fn to_f64(self) -> [f64; 3] {
        [self.x.f64(), self.y.f64(), self.z.f64()]
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl<T: Simd> V3<T> {
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    #[inline(always)]
    pub fn zero() -> Self {
        let z = T::lit(0.0);
        Self::new(z, z, z)
    }
    /// The same vector in every lane.
    #[inline(always)]
    pub fn splat(v: V3<T::Scalar>) -> Self {
        Self::new(T::splat(v.x), T::splat(v.y), T::splat(v.z))
    }
    /// Puts `v` into lane `i`.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, v: V3<T::Scalar>) {
        self.x.set_lane(i, v.x);
        self.y.set_lane(i, v.y);
        self.z.set_lane(i, v.z);
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    #[inline(always)]
    pub fn norm2(self) -> T {
        self.dot(self)
    }
    #[inline(always)]
    pub fn norm(self) -> T {
        self.norm2().simd_sqrt()
    }
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl<T: Simd> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<T: Simd> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<T: Simd> Neg for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}
impl<T: Simd> Mul<T> for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: T) -> Self {
        self.scale(s)
    }
}
impl<T: Simd> Div<T> for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn div(self, s: T) -> Self {
        Self::new(self.x / s, self.y / s, self.z / s)
    }
}
impl<T: Simd> AddAssign for V3<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// A 3x3 matrix stored by rows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct M3<T> {
    pub r: [V3<T>; 3],
}

impl<T: Real> M3<T> {
    pub fn from_f64(m: [[f64; 3]; 3]) -> Self {
        Self {
            r: [V3::from_f64(m[0]), V3::from_f64(m[1]), V3::from_f64(m[2])],
        }
    }
}

impl<T: Simd> M3<T> {
    /// The same matrix in every lane.
    #[inline(always)]
    pub fn splat(m: &M3<T::Scalar>) -> Self {
        Self {
            r: [V3::splat(m.r[0]), V3::splat(m.r[1]), V3::splat(m.r[2])],
        }
    }
    /// Puts `m` into lane `i`.
    #[inline(always)]
    pub fn set_lane(&mut self, i: usize, m: &M3<T::Scalar>) {
        for (r, &v) in self.r.iter_mut().zip(&m.r) {
            r.set_lane(i, v);
        }
    }
    #[inline(always)]
    pub fn mul_vec(&self, v: V3<T>) -> V3<T> {
        V3::new(self.r[0].dot(v), self.r[1].dot(v), self.r[2].dot(v))
    }
    /// M^T v
    #[inline(always)]
    pub fn tmul_vec(&self, v: V3<T>) -> V3<T> {
        self.r[0] * v.x + self.r[1] * v.y + self.r[2] * v.z
    }
}
