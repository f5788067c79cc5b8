//! Several candidates per instruction: the [`Simd`] number the bump event's physics is written
//! in, whose every operation acts lane by lane. A scalar (`f64`, `f32`) is the one-lane case,
//! so the CPU reference and the vector backend run the same source; [`Pack`] holds `N` lanes.
//!
//! Branches that can differ between candidates are written as [`Simd::select`] of both sides,
//! each side guarded by `any()` where it is costly, so a scalar still computes only the side it
//! takes. Every lane sees exactly the scalar's operations in the same order (no fused
//! multiply-add, transcendental functions from the same libm lane by lane), so the lanes of a
//! pack give the scalar reference's results bit for bit.
//!
//! `Pack` is plain arrays that LLVM vectorizes; the vector backend compiles the event loop once
//! for AVX2 ([`avx2`], on x86-64) and once for the baseline instruction set and picks one at
//! run time (`backend::vector`).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub, SubAssign};

use super::real::Real;

#[cfg(target_arch = "x86_64")]
pub mod avx2;

/// The result of a lane-wise comparison: one bool per lane.
pub trait Mask:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + BitXor<Output = Self>
    + Not<Output = Self>
{
    fn splat(b: bool) -> Self;
    /// Whether any lane is set.
    fn any(self) -> bool;
    /// Whether every lane is set.
    fn all(self) -> bool;
    fn lane(self, i: usize) -> bool;
    fn set_lane(&mut self, i: usize, b: bool);
}

impl Mask for bool {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        b
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn lane(self, _: usize) -> bool {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _: usize, b: bool) {
        *self = b;
    }
}

/// A number of `LANES` lanes of one float type; see the module's doc. The names carry a
/// `simd_` prefix where `num_traits::Float` has the scalar's.
pub trait Simd:
    Copy
    + Debug
    + Default
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// The float type of each lane.
    type Scalar: Real;
    type Mask: Mask;
    const LANES: usize;

    fn splat(x: Self::Scalar) -> Self;
    /// A model constant (held in f64) in every lane.
    #[inline(always)]
    fn lit(x: f64) -> Self {
        Self::splat(<Self::Scalar as Real>::c(x))
    }
    fn from_fn(f: impl FnMut(usize) -> Self::Scalar) -> Self;
    fn lane(self, i: usize) -> Self::Scalar;
    fn set_lane(&mut self, i: usize, x: Self::Scalar);
    /// `a` in the lanes where `m` is set, `b` elsewhere.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;

    fn simd_lt(self, o: Self) -> Self::Mask;
    fn simd_le(self, o: Self) -> Self::Mask;
    fn simd_gt(self, o: Self) -> Self::Mask;
    fn simd_ge(self, o: Self) -> Self::Mask;
    fn simd_is_finite(self) -> Self::Mask;

    fn simd_abs(self) -> Self;
    fn simd_sqrt(self) -> Self;
    fn simd_sin(self) -> Self;
    fn simd_cos(self) -> Self;
    fn simd_floor(self) -> Self;
    fn simd_ceil(self) -> Self;
    /// Lane-wise `Float::min` / `max` (a NaN lane takes the other operand).
    fn simd_min(self, o: Self) -> Self;
    fn simd_max(self, o: Self) -> Self;
    /// The least / greatest lane (`Float::min` / `max` over the lanes).
    fn reduce_min(self) -> Self::Scalar;
    fn reduce_max(self) -> Self::Scalar;

    /// `simd_min` against an `o` that is a number (never NaN): a NaN lane of `self` takes `o`
    /// either way, and the two may differ only in the sign of a zero against a zero. On AVX
    /// it is one `vminp` (self < o ? self : o), where `simd_min` needs a NaN test of `o` too;
    /// elsewhere it is `simd_min`.
    #[inline(always)]
    fn min_num(self, o: Self) -> Self {
        self.simd_min(o)
    }
    /// `simd_max` against an `o` that is a number; see [`Simd::min_num`].
    #[inline(always)]
    fn max_num(self, o: Self) -> Self {
        self.simd_max(o)
    }
}

/// `branch!(V, m, then, otherwise)`: `then` in the lanes of the pack type `V` where mask `m`
/// is set, `otherwise` elsewhere, evaluating only the sides some lane takes: a scalar computes
/// one, a pack both only where its lanes disagree. (A macro, not a function of closures: a
/// closure LLVM leaves out of line would lose the vector code's target features.)
macro_rules! branch {
    ($v:ty, $m:expr, $then:expr, $otherwise:expr) => {{
        let m = $m;
        if $crate::model::simd::Mask::all(m) {
            $then
        } else if !$crate::model::simd::Mask::any(m) {
            $otherwise
        } else {
            // Lanes that disagree (never on a scalar): rarer than either side, so kept out of
            // the hot path.
            ::std::hint::cold_path();
            <$v as $crate::model::simd::Simd>::select(m, $then, $otherwise)
        }
    }};
}
pub(crate) use branch;

macro_rules! scalar_simd {
    ($t:ty) => {
        impl Simd for $t {
            type Scalar = $t;
            type Mask = bool;
            const LANES: usize = 1;
            #[inline(always)]
            fn splat(x: $t) -> Self {
                x
            }
            #[inline(always)]
            fn from_fn(mut f: impl FnMut(usize) -> $t) -> Self {
                f(0)
            }
            #[inline(always)]
            fn lane(self, _: usize) -> $t {
                self
            }
            #[inline(always)]
            fn set_lane(&mut self, _: usize, x: $t) {
                *self = x;
            }
            #[inline(always)]
            fn select(m: bool, a: Self, b: Self) -> Self {
                if m { a } else { b }
            }
            #[inline(always)]
            fn simd_lt(self, o: Self) -> bool {
                self < o
            }
            #[inline(always)]
            fn simd_le(self, o: Self) -> bool {
                self <= o
            }
            #[inline(always)]
            fn simd_gt(self, o: Self) -> bool {
                self > o
            }
            #[inline(always)]
            fn simd_ge(self, o: Self) -> bool {
                self >= o
            }
            #[inline(always)]
            fn simd_is_finite(self) -> bool {
                self.is_finite()
            }
            #[inline(always)]
            fn simd_abs(self) -> Self {
                self.abs()
            }
            #[inline(always)]
            fn simd_sqrt(self) -> Self {
                self.sqrt()
            }
            #[inline(always)]
            fn simd_sin(self) -> Self {
                self.sin()
            }
            #[inline(always)]
            fn simd_cos(self) -> Self {
                self.cos()
            }
            #[inline(always)]
            fn simd_floor(self) -> Self {
                self.floor()
            }
            #[inline(always)]
            fn simd_ceil(self) -> Self {
                self.ceil()
            }
            #[inline(always)]
            fn simd_min(self, o: Self) -> Self {
                self.min(o)
            }
            #[inline(always)]
            fn simd_max(self, o: Self) -> Self {
                self.max(o)
            }
            #[inline(always)]
            fn reduce_min(self) -> $t {
                self
            }
            #[inline(always)]
            fn reduce_max(self) -> $t {
                self
            }
        }
    };
}

scalar_simd!(f64);
scalar_simd!(f32);

/// The bits of one lane of a [`Pack`]'s mask: all set or all clear, the width of the lane's
/// float, so that a comparison and a select compile to one vector compare and one blend.
pub trait LaneBits:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + BitXor<Output = Self>
    + Not<Output = Self>
{
    const CLEAR: Self;
    const SET: Self;
}

impl LaneBits for u64 {
    const CLEAR: Self = 0;
    const SET: Self = u64::MAX;
}

impl LaneBits for u32 {
    const CLEAR: Self = 0;
    const SET: Self = u32::MAX;
}

/// A float a [`Pack`] holds, with its bits.
pub trait Lane: Real {
    type Bits: LaneBits;
    fn to_lane_bits(self) -> Self::Bits;
    fn from_lane_bits(b: Self::Bits) -> Self;
}

impl Lane for f64 {
    type Bits = u64;
    #[inline(always)]
    fn to_lane_bits(self) -> u64 {
        self.to_bits()
    }
    #[inline(always)]
    fn from_lane_bits(b: u64) -> Self {
        f64::from_bits(b)
    }
}

impl Lane for f32 {
    type Bits = u32;
    #[inline(always)]
    fn to_lane_bits(self) -> u32 {
        self.to_bits()
    }
    #[inline(always)]
    fn from_lane_bits(b: u32) -> Self {
        f32::from_bits(b)
    }
}

/// The mask of a [`Pack`]: `N` lanes of bits `B`, each all set or all clear.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes<B, const N: usize>(pub [B; N]);

macro_rules! mask_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<B: LaneBits, const N: usize> $tr for Lanes<B, N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for i in 0..N {
                    r[i] = r[i] $op o.0[i];
                }
                Lanes(r)
            }
        }
    };
}
mask_op!(BitAnd, bitand, &);
mask_op!(BitOr, bitor, |);
mask_op!(BitXor, bitxor, ^);

impl<B: LaneBits, const N: usize> Not for Lanes<B, N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let mut r = self.0;
        for x in &mut r {
            *x = !*x;
        }
        Lanes(r)
    }
}

impl<B: LaneBits, const N: usize> Mask for Lanes<B, N> {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        Lanes([if b { B::SET } else { B::CLEAR }; N])
    }
    #[inline(always)]
    fn any(self) -> bool {
        let mut r = B::CLEAR;
        for x in self.0 {
            r = r | x;
        }
        r != B::CLEAR
    }
    #[inline(always)]
    fn all(self) -> bool {
        let mut r = B::SET;
        for x in self.0 {
            r = r & x;
        }
        r == B::SET
    }
    #[inline(always)]
    fn lane(self, i: usize) -> bool {
        self.0[i] != B::CLEAR
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, b: bool) {
        self.0[i] = if b { B::SET } else { B::CLEAR };
    }
}

/// `N` lanes of float type `T`, aligned for one 256-bit register at f64 x 4 or f32 x 8.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Pack<T, const N: usize>(pub [T; N]);

/// Four f64 lanes: one AVX2 register.
pub type F64x4 = Pack<f64, 4>;
/// Eight f32 lanes: one AVX2 register.
pub type F32x8 = Pack<f32, 8>;

impl<T: Lane, const N: usize> Default for Pack<T, N> {
    #[inline(always)]
    fn default() -> Self {
        Pack([T::zero(); N])
    }
}

impl<T: Lane, const N: usize> Pack<T, N> {
    #[inline(always)]
    fn map(self, f: impl Fn(T) -> T) -> Self {
        let mut r = self.0;
        for x in &mut r {
            *x = f(*x);
        }
        Pack(r)
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(T, T) -> T) -> Self {
        let mut r = self.0;
        for (x, y) in r.iter_mut().zip(o.0) {
            *x = f(*x, y);
        }
        Pack(r)
    }
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(T, T) -> bool) -> Lanes<T::Bits, N> {
        let mut r = [T::Bits::CLEAR; N];
        for (m, (&a, &b)) in r.iter_mut().zip(self.0.iter().zip(&o.0)) {
            *m = if f(a, b) {
                T::Bits::SET
            } else {
                T::Bits::CLEAR
            };
        }
        Lanes(r)
    }
}

macro_rules! pack_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<T: Lane, const N: usize> $tr for Pack<T, N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
pack_op!(Add, add, +);
pack_op!(Sub, sub, -);
pack_op!(Mul, mul, *);
pack_op!(Div, div, /);

impl<T: Lane, const N: usize> AddAssign for Pack<T, N> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<T: Lane, const N: usize> SubAssign for Pack<T, N> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl<T: Lane, const N: usize> Neg for Pack<T, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

impl<T: Lane, const N: usize> Simd for Pack<T, N> {
    type Scalar = T;
    type Mask = Lanes<T::Bits, N>;
    const LANES: usize = N;
    #[inline(always)]
    fn splat(x: T) -> Self {
        Pack([x; N])
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> T) -> Self {
        Pack(std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> T {
        self.0[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: T) {
        self.0[i] = x;
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        let mut r = b.0;
        for ((x, a), m) in r.iter_mut().zip(a.0).zip(m.0) {
            let (a, b) = (a.to_lane_bits(), x.to_lane_bits());
            *x = T::from_lane_bits((a & m) | (b & !m));
        }
        Pack(r)
    }
    #[inline(always)]
    fn simd_lt(self, o: Self) -> Self::Mask {
        self.test(o, |a, b| a < b)
    }
    #[inline(always)]
    fn simd_le(self, o: Self) -> Self::Mask {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn simd_gt(self, o: Self) -> Self::Mask {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn simd_ge(self, o: Self) -> Self::Mask {
        self.test(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn simd_is_finite(self) -> Self::Mask {
        self.test(self, |a, _| a.is_finite())
    }
    #[inline(always)]
    fn simd_abs(self) -> Self {
        self.map(|x| x.abs())
    }
    #[inline(always)]
    fn simd_sqrt(self) -> Self {
        self.map(|x| x.sqrt())
    }
    #[inline(always)]
    fn simd_sin(self) -> Self {
        self.map(|x| x.sin())
    }
    #[inline(always)]
    fn simd_cos(self) -> Self {
        self.map(|x| x.cos())
    }
    #[inline(always)]
    fn simd_floor(self) -> Self {
        self.map(|x| x.floor())
    }
    #[inline(always)]
    fn simd_ceil(self) -> Self {
        self.map(|x| x.ceil())
    }
    #[inline(always)]
    fn simd_min(self, o: Self) -> Self {
        self.zip(o, |a, b| a.min(b))
    }
    #[inline(always)]
    fn simd_max(self, o: Self) -> Self {
        self.zip(o, |a, b| a.max(b))
    }
    #[inline(always)]
    fn reduce_min(self) -> T {
        let mut r = self.0[0];
        for x in self.0 {
            r = r.min(x);
        }
        r
    }
    #[inline(always)]
    fn reduce_max(self) -> T {
        let mut r = self.0[0];
        for x in self.0 {
            r = r.max(x);
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_operations_act_lane_by_lane_like_the_scalar() {
        let a = Pack([1.5f64, -2.0, f64::NAN, 4.0]);
        let b = Pack([0.5f64, 3.0, 1.0, f64::INFINITY]);
        let lanes = |p: F64x4| p.0;
        for i in 0..4 {
            let (x, y) = (a.0[i], b.0[i]);
            let same = |p: f64, q: f64| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan());
            assert!(same(lanes(a + b)[i], x + y));
            assert!(same(lanes(a - b)[i], x - y));
            assert!(same(lanes(a * b)[i], x * y));
            assert!(same(lanes(a / b)[i], x / y));
            assert!(same(lanes(a.simd_max(b))[i], x.max(y)));
            assert!(same(lanes(a.simd_min(b))[i], x.min(y)));
            assert!(same(lanes(a.simd_sqrt())[i], x.sqrt()));
            assert!(same(lanes(a.simd_sin())[i], x.sin()));
            assert_eq!(a.simd_lt(b).lane(i), x < y);
            assert_eq!(a.simd_ge(b).lane(i), x >= y);
            assert_eq!(a.simd_is_finite().lane(i), x.is_finite());
        }
        let m = a.simd_lt(b);
        assert_eq!(m.0, [0, u64::MAX, 0, u64::MAX]);
        assert!(m.any() && !m.all() && (m | !m).all() && !(m & !m).any());
        assert_eq!(F64x4::select(m, a, b).0[1], -2.0);
        assert_eq!(F64x4::select(m, a, b).0[0], 0.5);
        // A NaN lane is passed over by the reductions, as Float::min and max do.
        assert_eq!(a.reduce_min(), -2.0);
        assert_eq!(a.reduce_max(), 4.0);
    }
}
