//! The AVX2 packs: [`Simd`] on one 256-bit register, f64 x 4 (`F64x4Avx`) and f32 x 8
//! (`F32x8Avx`), by `core::arch` intrinsics, so nothing depends on what LLVM's vectorizer
//! makes of an array, and the one way to run them: [`Avx2Lanes::simulate_avx2`], which takes
//! an [`Avx2`], the proof that this CPU has AVX2 and FMA that only [`Avx2::detect`] makes.
//!
//! The pack types are private to this module, and the only code that makes or uses one is
//! `simulate_in_avx2`, compiled with `#[target_feature(enable = "avx2,fma")]` and entered only
//! with an [`Avx2`]. That is the invariant every `unsafe` block below relies on: their methods
//! execute AVX instructions, which are then supported. Every method is `#[inline(always)]`, so
//! it is inlined there and its intrinsics inline too.
//!
//! Lane by lane each operation is the scalar's: IEEE add, subtract, multiply, divide and square
//! root are correctly rounded either way; `simd_min`/`simd_max` pass a NaN lane over like
//! `f64::min`/`max`; sin and cos call the same libm per lane.

use std::arch::x86_64::*;
use std::ops::{Add, AddAssign, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub, SubAssign};

use super::{Mask, Simd};
use crate::model::lanes::{Job, simulate_lanes};
use crate::model::outcome::Outcome;
use crate::model::real::Real;

/// Proof that this CPU executes AVX2 and FMA instructions: only [`Avx2::detect`] makes one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Avx2(());

impl Avx2 {
    /// `Some` where this CPU has AVX2 and FMA.
    pub fn detect() -> Option<Self> {
        let has = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma");
        has.then_some(Avx2(()))
    }
}

/// A float type with an AVX2 pack: f64 x 4, f32 x 8.
pub trait Avx2Lanes: Real {
    /// Lanes of its pack.
    const AVX2_LANES: usize;

    /// [`simulate_lanes`] on its pack, compiled for AVX2 and FMA.
    fn simulate_avx2(
        avx2: Avx2,
        jobs: &[Job<'_, Self>],
        finished: &mut dyn FnMut(usize, Outcome),
    ) -> u64;
}

impl Avx2Lanes for f64 {
    const AVX2_LANES: usize = <F64x4Avx as Simd>::LANES;
    fn simulate_avx2(
        avx2: Avx2,
        jobs: &[Job<'_, f64>],
        finished: &mut dyn FnMut(usize, Outcome),
    ) -> u64 {
        simulate::<F64x4Avx>(avx2, jobs, finished)
    }
}

impl Avx2Lanes for f32 {
    const AVX2_LANES: usize = <F32x8Avx as Simd>::LANES;
    fn simulate_avx2(
        avx2: Avx2,
        jobs: &[Job<'_, f32>],
        finished: &mut dyn FnMut(usize, Outcome),
    ) -> u64 {
        simulate::<F32x8Avx>(avx2, jobs, finished)
    }
}

/// [`simulate_lanes`] on pack `V`, given the proof that the CPU has AVX2 and FMA.
fn simulate<V: Simd>(
    _: Avx2,
    jobs: &[Job<'_, V::Scalar>],
    finished: &mut dyn FnMut(usize, Outcome),
) -> u64 {
    // SAFETY: the target features of `simulate_in_avx2` are AVX2 and FMA, which this CPU has:
    // an `Avx2` exists only where `Avx2::detect` found both.
    unsafe { simulate_in_avx2::<V>(jobs, finished) }
}

/// The event loop compiled for AVX2 and FMA, with everything it calls inlined into it. Rust
/// never fuses a multiply and an add by itself, so the results stay the scalar's.
#[target_feature(enable = "avx2,fma")]
fn simulate_in_avx2<V: Simd>(
    jobs: &[Job<'_, V::Scalar>],
    finished: &mut dyn FnMut(usize, Outcome),
) -> u64 {
    simulate_lanes::<V>(jobs, finished)
}

macro_rules! avx_pack {
    (
        $pack:ident, $mask:ident, $t:ty, $n:literal, $reg:ty, $sfx:ident,
        $movemask:ident, $cast_from_bits:ident
    ) => {
        /// A comparison result: every bit of a lane set or clear.
        #[derive(Clone, Copy, Debug)]
        #[repr(transparent)]
        struct $mask($reg);

        /// One 256-bit register of lanes; see the module's doc.
        #[derive(Clone, Copy, Debug)]
        #[repr(transparent)]
        struct $pack($reg);

        impl $mask {
            #[inline(always)]
            fn bits(self) -> i32 {
                // SAFETY: vmovmskp needs AVX, which the CPU has where a mask exists (module
                // doc).
                unsafe { $movemask(self.0) }
            }
        }

        impl BitAnd for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, o: Self) -> Self {
                // SAFETY: vandp needs AVX, which the CPU has where a mask exists (module doc).
                unsafe { $mask(avx_pack!(@op and, $sfx)(self.0, o.0)) }
            }
        }
        impl BitOr for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, o: Self) -> Self {
                // SAFETY: vorp needs AVX, which the CPU has where a mask exists (module doc).
                unsafe { $mask(avx_pack!(@op or, $sfx)(self.0, o.0)) }
            }
        }
        impl BitXor for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitxor(self, o: Self) -> Self {
                // SAFETY: vxorp needs AVX, which the CPU has where a mask exists (module doc).
                unsafe { $mask(avx_pack!(@op xor, $sfx)(self.0, o.0)) }
            }
        }
        impl Not for $mask {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                self ^ <$mask as Mask>::splat(true)
            }
        }

        impl Mask for $mask {
            #[inline(always)]
            fn splat(b: bool) -> Self {
                let bits = if b { u64::MAX } else { 0 };
                // SAFETY: the broadcast and the cast need AVX, which the CPU has where this runs:
                // only inside `simulate_in_avx2` (module doc).
                unsafe { $mask($cast_from_bits(_mm256_set1_epi64x(bits as i64))) }
            }
            #[inline(always)]
            fn any(self) -> bool {
                self.bits() != 0
            }
            #[inline(always)]
            fn all(self) -> bool {
                self.bits() == (1 << $n) - 1
            }
            #[inline(always)]
            fn lane(self, i: usize) -> bool {
                self.bits() & (1 << i) != 0
            }
            #[inline(always)]
            fn set_lane(&mut self, i: usize, b: bool) {
                let mut lanes = [0 as $t; $n];
                // SAFETY: vmovup needs AVX, which the CPU has where a mask exists (module doc);
                // it writes one register, 32 bytes, to `lanes`, an array of that size.
                unsafe { avx_pack!(@op storeu, $sfx)(lanes.as_mut_ptr(), self.0) };
                lanes[i] = if b { <$t>::from_bits(!0) } else { 0.0 };
                // SAFETY: vmovup needs AVX, as above; it reads 32 bytes from `lanes`, an array
                // of that size.
                unsafe { self.0 = avx_pack!(@op loadu, $sfx)(lanes.as_ptr()) };
            }
        }

        impl $pack {
            #[inline(always)]
            fn to_array(self) -> [$t; $n] {
                let mut lanes = [0 as $t; $n];
                // SAFETY: vmovup needs AVX, which the CPU has where a pack exists (module doc);
                // it writes one register, 32 bytes, to `lanes`, an array of that size.
                unsafe { avx_pack!(@op storeu, $sfx)(lanes.as_mut_ptr(), self.0) };
                lanes
            }
            #[inline(always)]
            fn from_array(lanes: [$t; $n]) -> Self {
                // SAFETY: vmovup needs AVX, which the CPU has where this runs: only inside
                // `simulate_in_avx2` (module doc); it reads 32 bytes from `lanes`, an array of
                // that size.
                unsafe { $pack(avx_pack!(@op loadu, $sfx)(lanes.as_ptr())) }
            }
            #[inline(always)]
            fn map(self, f: impl Fn($t) -> $t) -> Self {
                let mut lanes = self.to_array();
                for x in &mut lanes {
                    *x = f(*x);
                }
                Self::from_array(lanes)
            }
            #[inline(always)]
            fn cmp<const P: i32>(self, o: Self) -> $mask {
                // SAFETY: vcmpp needs AVX, which the CPU has where a pack exists (module doc); P is
                // one of the `_CMP_*` predicates, all valid for it.
                unsafe { $mask(avx_pack!(@cmp $sfx)(self.0, o.0)) }
            }
            #[inline(always)]
            fn is_nan(self) -> $mask {
                self.cmp::<_CMP_UNORD_Q>(self)
            }
        }

        impl Default for $pack {
            #[inline(always)]
            fn default() -> Self {
                <$pack as Simd>::splat(0.0)
            }
        }

        impl Add for $pack {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                // SAFETY: vaddp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op add, $sfx)(self.0, o.0)) }
            }
        }
        impl Sub for $pack {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                // SAFETY: vsubp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op sub, $sfx)(self.0, o.0)) }
            }
        }
        impl Mul for $pack {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                // SAFETY: vmulp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op mul, $sfx)(self.0, o.0)) }
            }
        }
        impl Div for $pack {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                // SAFETY: vdivp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op div, $sfx)(self.0, o.0)) }
            }
        }
        impl Neg for $pack {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                // SAFETY: vxorp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op xor, $sfx)(self.0, <$pack as Simd>::splat(-0.0).0)) }
            }
        }
        impl AddAssign for $pack {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl SubAssign for $pack {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }

        impl Simd for $pack {
            type Scalar = $t;
            type Mask = $mask;
            const LANES: usize = $n;
            #[inline(always)]
            fn splat(x: $t) -> Self {
                // SAFETY: the broadcast needs AVX, which the CPU has where this runs: only inside
                // `simulate_in_avx2` (module doc).
                unsafe { $pack(avx_pack!(@op set1, $sfx)(x)) }
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> $t) -> Self {
                Self::from_array(std::array::from_fn(f))
            }
            #[inline(always)]
            fn lane(self, i: usize) -> $t {
                self.to_array()[i]
            }
            #[inline(always)]
            fn set_lane(&mut self, i: usize, x: $t) {
                let mut lanes = self.to_array();
                lanes[i] = x;
                *self = Self::from_array(lanes);
            }
            #[inline(always)]
            fn select(m: $mask, a: Self, b: Self) -> Self {
                // SAFETY: vblendvp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op blendv, $sfx)(b.0, a.0, m.0)) }
            }
            #[inline(always)]
            fn simd_lt(self, o: Self) -> $mask {
                self.cmp::<_CMP_LT_OQ>(o)
            }
            #[inline(always)]
            fn simd_le(self, o: Self) -> $mask {
                self.cmp::<_CMP_LE_OQ>(o)
            }
            #[inline(always)]
            fn simd_gt(self, o: Self) -> $mask {
                self.cmp::<_CMP_GT_OQ>(o)
            }
            #[inline(always)]
            fn simd_ge(self, o: Self) -> $mask {
                self.cmp::<_CMP_GE_OQ>(o)
            }
            #[inline(always)]
            fn simd_is_finite(self) -> $mask {
                self.simd_abs().simd_lt(Self::splat(<$t>::INFINITY))
            }
            #[inline(always)]
            fn simd_abs(self) -> Self {
                // SAFETY: vandnp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op andnot, $sfx)(Self::splat(-0.0).0, self.0)) }
            }
            #[inline(always)]
            fn simd_sqrt(self) -> Self {
                // SAFETY: vsqrtp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op sqrt, $sfx)(self.0)) }
            }
            #[inline(always)]
            fn simd_sin(self) -> Self {
                self.map(<$t>::sin)
            }
            #[inline(always)]
            fn simd_cos(self) -> Self {
                self.map(<$t>::cos)
            }
            #[inline(always)]
            fn simd_floor(self) -> Self {
                // SAFETY: vroundp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op floor, $sfx)(self.0)) }
            }
            #[inline(always)]
            fn simd_ceil(self) -> Self {
                // SAFETY: vroundp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op ceil, $sfx)(self.0)) }
            }
            #[inline(always)]
            fn simd_min(self, o: Self) -> Self {
                // vminp gives its second operand where either is NaN; f64::min the other one.
                // SAFETY: vminp needs AVX, which the CPU has where a pack exists (module doc).
                let m = unsafe { $pack(avx_pack!(@op min, $sfx)(self.0, o.0)) };
                Self::select(o.is_nan(), self, m)
            }
            #[inline(always)]
            fn simd_max(self, o: Self) -> Self {
                // SAFETY: vmaxp needs AVX, which the CPU has where a pack exists (module doc).
                let m = unsafe { $pack(avx_pack!(@op max, $sfx)(self.0, o.0)) };
                Self::select(o.is_nan(), self, m)
            }
            #[inline(always)]
            fn min_num(self, o: Self) -> Self {
                // vminp: self < o ? self : o, lane by lane.
                // SAFETY: vminp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op min, $sfx)(self.0, o.0)) }
            }
            #[inline(always)]
            fn max_num(self, o: Self) -> Self {
                // SAFETY: vmaxp needs AVX, which the CPU has where a pack exists (module doc).
                unsafe { $pack(avx_pack!(@op max, $sfx)(self.0, o.0)) }
            }
            #[inline(always)]
            fn reduce_min(self) -> $t {
                let lanes = self.to_array();
                lanes.iter().fold(lanes[0], |a, &b| a.min(b))
            }
            #[inline(always)]
            fn reduce_max(self) -> $t {
                let lanes = self.to_array();
                lanes.iter().fold(lanes[0], |a, &b| a.max(b))
            }
        }
    };
    (@op $name:ident, pd) => { paste_pd!($name) };
    (@op $name:ident, ps) => { paste_ps!($name) };
    (@cmp pd) => { _mm256_cmp_pd::<P> };
    (@cmp ps) => { _mm256_cmp_ps::<P> };
}

macro_rules! paste_pd {
    (and) => {
        _mm256_and_pd
    };
    (or) => {
        _mm256_or_pd
    };
    (xor) => {
        _mm256_xor_pd
    };
    (andnot) => {
        _mm256_andnot_pd
    };
    (add) => {
        _mm256_add_pd
    };
    (sub) => {
        _mm256_sub_pd
    };
    (mul) => {
        _mm256_mul_pd
    };
    (div) => {
        _mm256_div_pd
    };
    (sqrt) => {
        _mm256_sqrt_pd
    };
    (min) => {
        _mm256_min_pd
    };
    (max) => {
        _mm256_max_pd
    };
    (floor) => {
        _mm256_floor_pd
    };
    (ceil) => {
        _mm256_ceil_pd
    };
    (blendv) => {
        _mm256_blendv_pd
    };
    (set1) => {
        _mm256_set1_pd
    };
    (loadu) => {
        _mm256_loadu_pd
    };
    (storeu) => {
        _mm256_storeu_pd
    };
}

macro_rules! paste_ps {
    (and) => {
        _mm256_and_ps
    };
    (or) => {
        _mm256_or_ps
    };
    (xor) => {
        _mm256_xor_ps
    };
    (andnot) => {
        _mm256_andnot_ps
    };
    (add) => {
        _mm256_add_ps
    };
    (sub) => {
        _mm256_sub_ps
    };
    (mul) => {
        _mm256_mul_ps
    };
    (div) => {
        _mm256_div_ps
    };
    (sqrt) => {
        _mm256_sqrt_ps
    };
    (min) => {
        _mm256_min_ps
    };
    (max) => {
        _mm256_max_ps
    };
    (floor) => {
        _mm256_floor_ps
    };
    (ceil) => {
        _mm256_ceil_ps
    };
    (blendv) => {
        _mm256_blendv_ps
    };
    (set1) => {
        _mm256_set1_ps
    };
    (loadu) => {
        _mm256_loadu_ps
    };
    (storeu) => {
        _mm256_storeu_ps
    };
}

avx_pack!(
    F64x4Avx,
    M64x4Avx,
    f64,
    4,
    __m256d,
    pd,
    _mm256_movemask_pd,
    _mm256_castsi256_pd
);
avx_pack!(
    F32x8Avx,
    M32x8Avx,
    f32,
    8,
    __m256,
    ps,
    _mm256_movemask_ps,
    _mm256_castsi256_ps
);
