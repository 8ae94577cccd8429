//! Four `f64` lanes computed together: the closed-form IK evaluates four of its up to 8
//! branches (a shoulder or joint-1 branch's wrist and elbow pairs) through the same
//! formulas, so it computes them in one register.
//!
//! The kernels (the trigonometry of [`crate::trig`], the re-check's frames, the branch
//! geometry) are written once on the [`Lanes`] trait, which has three implementations:
//! [`F64x4`] here, plain per-lane arithmetic on an array (what a CPU other than x86-64
//! runs); [`Sse4`] here, two SSE2 registers (an x86-64 CPU without AVX2); and the
//! closed-form solver's AVX2 build's own, one 256-bit register (`ik::closed::avx`). Packed addition, subtraction, multiplication,
//! division and square root are IEEE-exact per lane, and no fused multiply-add is used, so
//! each lane carries exactly the bits the scalar code gives for the same operations in the
//! same order: code written on [`Lanes`] is the scalar code run four times. The tests hold
//! every kernel to its scalar twin bit for bit, on each implementation.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the polynomial kernels of [`crate::trig`] are written on: `f64` (the scalar code)
/// or lanes ([`Lanes`]), with the constants on the right of each operation. One source for
/// both, so the lanes compute the scalar expression tree exactly.
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// The constant `v` (in every lane).
    fn splat(v: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
}

/// What the packed kernels (the trigonometry of [`crate::trig`], the forward-kinematics
/// re-check, the closed-form branches) are written on: [`F64x4`] or the AVX2 build's
/// register. Each lane carries the bits of the scalar operation, so a kernel written once
/// on `L: Lanes` is the scalar code run `L::N` times, whatever the implementation.
pub(crate) trait Lanes: Real {
    /// The number of lanes.
    const N: usize;
    /// Per lane, a comparison's outcome.
    type Mask: LaneMask<Self>;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `i` (`i < N`).
    fn lane(self, i: usize) -> f64;
    /// The lanes into `out[..N]` (the rest unchanged).
    fn store(self, out: &mut [f64; 4]);
    fn sqrt(self) -> Self;
    /// The sign bit cleared (`x.abs()`).
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign of `sign` (`x.copysign(sign)`).
    fn copysign(self, sign: Self) -> Self;
    /// The sign bit of `sign` flipped into `self` (`if sign < 0 { -x } else { x }`, by the
    /// sign bit, so also for `-0.0`).
    fn flip_sign_of(self, sign: Self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// Per lane, whether the two bit patterns are the same (`+0.0` and `-0.0` differ, a NaN
    /// is its own).
    fn same_bits(self, o: Self) -> Self::Mask;
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        o.lt(self)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        o.le(self)
    }
    /// Per lane, whether bit 0 of the lane's bit pattern is set.
    fn bit0(self) -> Self::Mask;
    /// Per lane, `-0.0` where bit 1 of the lane's bit pattern is set, else `+0.0`.
    fn bit1_as_sign(self) -> Self;
    /// The lanes of `self` and `o` interleaved, `[s₀, o₀, s₁, o₁, …]`: its first `N` entries
    /// and its last `N`.
    fn interleave(self, o: Self) -> (Self, Self);
    /// `f` applied to each lane (the scalar fallback of a packed kernel).
    #[inline(always)]
    fn each(self, mut f: impl FnMut(f64) -> f64) -> Self {
        Self::from_fn(|i| f(self.lane(i)))
    }
}

/// A [`Lanes`] comparison's outcome, lane by lane.
pub(crate) trait LaneMask<L>: Copy {
    /// Per lane, `if self { a } else { b }`.
    fn select(self, a: L, b: L) -> L;
    fn and(self, o: Self) -> Self;
    fn or(self, o: Self) -> Self;
    /// `!self & o`.
    fn and_not(self, o: Self) -> Self;
    /// Bit `i` set when lane `i` is true.
    fn bits(self) -> u32;
    /// Whether every lane is true.
    fn all(self) -> bool;
    /// Whether some lane is true.
    #[inline(always)]
    fn any(self) -> bool {
        self.bits() != 0
    }
}

const SIGN: u64 = 1 << 63;

/// Four `f64` lanes, written as plain per-lane arithmetic on an aligned array: no
/// intrinsics, so no `unsafe` and no CPU requirement. Compiled inside a function built with
/// AVX (the closed-form solver's `solve_avx`), LLVM's SLP vectorizer turns each operation
/// into one 256-bit instruction; elsewhere into two 128-bit ones (or scalar code). The
/// operations are the IEEE ones lane by lane (no fused multiply-add), so each lane carries
/// the scalar code's bits whatever the compiler picks.
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub(crate) struct F64x4(pub(crate) [f64; 4]);

/// Per lane of [`F64x4`], a comparison's outcome (all bits set or clear, as the packed
/// compare instructions give it, so a select is bitwise).
#[derive(Clone, Copy)]
#[repr(C, align(32))]
pub(crate) struct Mask4([u64; 4]);

impl F64x4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F64x4 {
        let a = self.0;
        F64x4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }

    #[inline(always)]
    fn zip(self, o: F64x4, f: impl Fn(f64, f64) -> f64) -> F64x4 {
        let (a, b) = (self.0, o.0);
        F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }

    #[inline(always)]
    fn bitwise(self, o: F64x4, f: impl Fn(u64, u64) -> u64) -> F64x4 {
        self.zip(o, |a, b| f64::from_bits(f(a.to_bits(), b.to_bits())))
    }

    #[inline(always)]
    fn cmp(self, o: F64x4, f: impl Fn(f64, f64) -> bool) -> Mask4 {
        let (a, b) = (self.0, o.0);
        let m = |x: f64, y: f64| if f(x, y) { u64::MAX } else { 0 };
        Mask4([m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2]), m(a[3], b[3])])
    }
}

impl Real for F64x4 {
    #[inline(always)]
    fn splat(v: f64) -> F64x4 {
        F64x4([v; 4])
    }
}

impl Lanes for F64x4 {
    const N: usize = 4;
    type Mask = Mask4;
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> F64x4 {
        F64x4(std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn store(self, out: &mut [f64; 4]) {
        *out = self.0;
    }
    #[inline(always)]
    fn sqrt(self) -> F64x4 {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> F64x4 {
        self.map(|a| f64::from_bits(a.to_bits() & !SIGN))
    }
    #[inline(always)]
    fn copysign(self, sign: F64x4) -> F64x4 {
        self.bitwise(sign, |a, s| (a & !SIGN) | (s & SIGN))
    }
    #[inline(always)]
    fn flip_sign_of(self, sign: F64x4) -> F64x4 {
        self.bitwise(sign, |a, s| a ^ (s & SIGN))
    }
    #[inline(always)]
    fn lt(self, o: F64x4) -> Mask4 {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: F64x4) -> Mask4 {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, o: F64x4) -> Mask4 {
        self.cmp(o, |a, b| a == b)
    }
    #[inline(always)]
    fn same_bits(self, o: F64x4) -> Mask4 {
        let (a, b) = (self.0, o.0);
        let m = |x: f64, y: f64| {
            if x.to_bits() == y.to_bits() {
                u64::MAX
            } else {
                0
            }
        };
        Mask4([m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2]), m(a[3], b[3])])
    }
    #[inline(always)]
    fn bit0(self) -> Mask4 {
        let a = self.0;
        let m = |x: f64| 0u64.wrapping_sub(x.to_bits() & 1);
        Mask4([m(a[0]), m(a[1]), m(a[2]), m(a[3])])
    }
    #[inline(always)]
    fn bit1_as_sign(self) -> F64x4 {
        self.map(|a| f64::from_bits((a.to_bits() << 62) & SIGN))
    }
    #[inline(always)]
    fn interleave(self, o: F64x4) -> (F64x4, F64x4) {
        let (a, b) = (self.0, o.0);
        (
            F64x4([a[0], b[0], a[1], b[1]]),
            F64x4([a[2], b[2], a[3], b[3]]),
        )
    }
}

impl LaneMask<F64x4> for Mask4 {
    #[inline(always)]
    fn select(self, a: F64x4, b: F64x4) -> F64x4 {
        let m = self.0;
        let (a, b) = (a.0, b.0);
        let s = |i: usize| f64::from_bits((a[i].to_bits() & m[i]) | (b[i].to_bits() & !m[i]));
        F64x4([s(0), s(1), s(2), s(3)])
    }
    #[inline(always)]
    fn and(self, o: Mask4) -> Mask4 {
        let (a, b) = (self.0, o.0);
        Mask4([a[0] & b[0], a[1] & b[1], a[2] & b[2], a[3] & b[3]])
    }
    #[inline(always)]
    fn or(self, o: Mask4) -> Mask4 {
        let (a, b) = (self.0, o.0);
        Mask4([a[0] | b[0], a[1] | b[1], a[2] | b[2], a[3] | b[3]])
    }
    #[inline(always)]
    fn and_not(self, o: Mask4) -> Mask4 {
        let (a, b) = (self.0, o.0);
        Mask4([!a[0] & b[0], !a[1] & b[1], !a[2] & b[2], !a[3] & b[3]])
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        let a = self.0;
        ((a[0] >> 63) | (a[1] >> 63) << 1 | (a[2] >> 63) << 2 | (a[3] >> 63) << 3) as u32
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.bits() == 0b1111
    }
}

/// `Add`, `Sub`, `Mul` and `Div` for a lane type `$ty`, with itself and with `f64` on either
/// side (the constant in every lane), from its lane-by-lane operation `$op(a, b)` (a
/// function or closure of two `$ty`).
macro_rules! lane_arith {
    ($ty:ty: $($tr:ident, $f:ident, $op:expr;)*) => {$(
        impl std::ops::$tr for $ty {
            type Output = $ty;
            #[inline(always)]
            fn $f(self, o: $ty) -> $ty {
                ($op)(self, o)
            }
        }
        impl std::ops::$tr<f64> for $ty {
            type Output = $ty;
            #[inline(always)]
            fn $f(self, o: f64) -> $ty {
                ($op)(self, <$ty as $crate::lanes::Real>::splat(o))
            }
        }
        impl std::ops::$tr<$ty> for f64 {
            type Output = $ty;
            #[inline(always)]
            fn $f(self, o: $ty) -> $ty {
                ($op)(<$ty as $crate::lanes::Real>::splat(self), o)
            }
        }
    )*};
}
pub(crate) use lane_arith;

lane_arith!(F64x4:
    Add, add, |a: F64x4, b: F64x4| a.zip(b, |x, y| x + y);
    Sub, sub, |a: F64x4, b: F64x4| a.zip(b, |x, y| x - y);
    Mul, mul, |a: F64x4, b: F64x4| a.zip(b, |x, y| x * y);
    Div, div, |a: F64x4, b: F64x4| a.zip(b, |x, y| x / y);
);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        self.map(|a| f64::from_bits(a.to_bits() ^ SIGN))
    }
}

/// Four `f64` lanes as two SSE2 registers: the closed-form solver's lanes on an x86-64 CPU
/// without AVX2 (SSE2 is part of the x86-64 baseline, so no target feature and no CPU check
/// is needed). The same IEEE operations lane by lane as [`F64x4`], in two 128-bit halves.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Sse4([std::arch::x86_64::__m128d; 2]);

/// Per lane of [`Sse4`], a comparison's outcome (all bits set or clear).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct SseMask4([std::arch::x86_64::__m128d; 2]);

// SAFETY (every `unsafe` block of `sse`): SSE2 is enabled on every x86-64 target, so the
// intrinsics are always available; none of them touches memory except through the arrays
// passed by reference.
#[cfg(target_arch = "x86_64")]
mod sse {
    use super::{LaneMask, Lanes, Real, Sse4, SseMask4};
    use std::arch::x86_64::*;
    use std::ops::Neg;

    /// `f` on both halves.
    macro_rules! halves {
        ($t:ident, $f:ident, $a:expr) => {
            $t(unsafe { [$f($a[0]), $f($a[1])] })
        };
        ($t:ident, $f:ident, $a:expr, $b:expr) => {
            $t(unsafe { [$f($a[0], $b[0]), $f($a[1], $b[1])] })
        };
    }

    #[inline(always)]
    unsafe fn sign() -> __m128d {
        _mm_set1_pd(-0.0)
    }

    #[inline(always)]
    unsafe fn abs(a: __m128d) -> __m128d {
        _mm_andnot_pd(sign(), a)
    }

    #[inline(always)]
    unsafe fn copysign(a: __m128d, s: __m128d) -> __m128d {
        _mm_or_pd(_mm_andnot_pd(sign(), a), _mm_and_pd(sign(), s))
    }

    #[inline(always)]
    unsafe fn flip(a: __m128d, s: __m128d) -> __m128d {
        _mm_xor_pd(a, _mm_and_pd(sign(), s))
    }

    #[inline(always)]
    unsafe fn neg(a: __m128d) -> __m128d {
        _mm_xor_pd(a, sign())
    }

    /// Per 64-bit lane, whether the bit patterns are equal: SSE2 compares 32-bit halves, so a
    /// lane is equal when both of its halves are.
    #[inline(always)]
    unsafe fn same(a: __m128d, b: __m128d) -> __m128d {
        let e = _mm_cmpeq_epi32(_mm_castpd_si128(a), _mm_castpd_si128(b));
        _mm_castsi128_pd(_mm_and_si128(e, _mm_shuffle_epi32::<0b10_11_00_01>(e)))
    }

    #[inline(always)]
    unsafe fn bit0(a: __m128d) -> __m128d {
        let one = _mm_set_epi64x(1, 1);
        let b = _mm_and_si128(_mm_castpd_si128(a), one);
        // Dword 0 of each lane compares bit 0; dword 1 compares 0 with 0. Copy dword 0 over
        // the lane.
        let e = _mm_cmpeq_epi32(b, one);
        _mm_castsi128_pd(_mm_shuffle_epi32::<0b10_10_00_00>(e))
    }

    #[inline(always)]
    unsafe fn bit1_as_sign(a: __m128d) -> __m128d {
        let s = _mm_slli_epi64::<62>(_mm_castpd_si128(a));
        _mm_and_pd(_mm_castsi128_pd(s), sign())
    }

    #[inline(always)]
    unsafe fn select(m: __m128d, a: __m128d, b: __m128d) -> __m128d {
        _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b))
    }

    impl Real for Sse4 {
        #[inline(always)]
        fn splat(v: f64) -> Sse4 {
            let h = unsafe { _mm_set1_pd(v) };
            Sse4([h, h])
        }
    }

    impl Lanes for Sse4 {
        const N: usize = 4;
        type Mask = SseMask4;
        #[inline(always)]
        fn from_fn(mut f: impl FnMut(usize) -> f64) -> Sse4 {
            let (a, b, c, d) = (f(0), f(1), f(2), f(3));
            Sse4(unsafe { [_mm_set_pd(b, a), _mm_set_pd(d, c)] })
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f64 {
            let mut out = [0.0; 4];
            self.store(&mut out);
            out[i]
        }
        #[inline(always)]
        fn store(self, out: &mut [f64; 4]) {
            let (lo, hi) = out.split_at_mut(2);
            unsafe {
                _mm_storeu_pd(lo.as_mut_ptr(), self.0[0]);
                _mm_storeu_pd(hi.as_mut_ptr(), self.0[1]);
            }
        }
        #[inline(always)]
        fn sqrt(self) -> Sse4 {
            halves!(Sse4, _mm_sqrt_pd, self.0)
        }
        #[inline(always)]
        fn abs(self) -> Sse4 {
            halves!(Sse4, abs, self.0)
        }
        #[inline(always)]
        fn copysign(self, s: Sse4) -> Sse4 {
            halves!(Sse4, copysign, self.0, s.0)
        }
        #[inline(always)]
        fn flip_sign_of(self, s: Sse4) -> Sse4 {
            halves!(Sse4, flip, self.0, s.0)
        }
        #[inline(always)]
        fn lt(self, o: Sse4) -> SseMask4 {
            halves!(SseMask4, _mm_cmplt_pd, self.0, o.0)
        }
        #[inline(always)]
        fn le(self, o: Sse4) -> SseMask4 {
            halves!(SseMask4, _mm_cmple_pd, self.0, o.0)
        }
        #[inline(always)]
        fn eq(self, o: Sse4) -> SseMask4 {
            halves!(SseMask4, _mm_cmpeq_pd, self.0, o.0)
        }
        #[inline(always)]
        fn same_bits(self, o: Sse4) -> SseMask4 {
            halves!(SseMask4, same, self.0, o.0)
        }
        #[inline(always)]
        fn bit0(self) -> SseMask4 {
            halves!(SseMask4, bit0, self.0)
        }
        #[inline(always)]
        fn bit1_as_sign(self) -> Sse4 {
            halves!(Sse4, bit1_as_sign, self.0)
        }
        #[inline(always)]
        fn interleave(self, o: Sse4) -> (Sse4, Sse4) {
            let (a, b) = (self.0, o.0);
            unsafe {
                (
                    Sse4([_mm_unpacklo_pd(a[0], b[0]), _mm_unpackhi_pd(a[0], b[0])]),
                    Sse4([_mm_unpacklo_pd(a[1], b[1]), _mm_unpackhi_pd(a[1], b[1])]),
                )
            }
        }
    }

    impl LaneMask<Sse4> for SseMask4 {
        #[inline(always)]
        fn select(self, a: Sse4, b: Sse4) -> Sse4 {
            let m = self.0;
            Sse4(unsafe { [select(m[0], a.0[0], b.0[0]), select(m[1], a.0[1], b.0[1])] })
        }
        #[inline(always)]
        fn and(self, o: SseMask4) -> SseMask4 {
            halves!(SseMask4, _mm_and_pd, self.0, o.0)
        }
        #[inline(always)]
        fn or(self, o: SseMask4) -> SseMask4 {
            halves!(SseMask4, _mm_or_pd, self.0, o.0)
        }
        #[inline(always)]
        fn and_not(self, o: SseMask4) -> SseMask4 {
            halves!(SseMask4, _mm_andnot_pd, self.0, o.0)
        }
        #[inline(always)]
        fn bits(self) -> u32 {
            unsafe { (_mm_movemask_pd(self.0[0]) | _mm_movemask_pd(self.0[1]) << 2) as u32 }
        }
        #[inline(always)]
        fn all(self) -> bool {
            self.bits() == 0b1111
        }
    }

    super::lane_arith!(Sse4:
        Add, add, |a: Sse4, b: Sse4| halves!(Sse4, _mm_add_pd, a.0, b.0);
        Sub, sub, |a: Sse4, b: Sse4| halves!(Sse4, _mm_sub_pd, a.0, b.0);
        Mul, mul, |a: Sse4, b: Sse4| halves!(Sse4, _mm_mul_pd, a.0, b.0);
        Div, div, |a: Sse4, b: Sse4| halves!(Sse4, _mm_div_pd, a.0, b.0);
    );

    impl Neg for Sse4 {
        type Output = Sse4;
        #[inline(always)]
        fn neg(self) -> Sse4 {
            halves!(Sse4, neg, self.0)
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Per lane, every operation gives the scalar operation's bits, on ordinary values and
    /// on the special ones (signed zeros, infinities, NaN, subnormals).
    #[test]
    fn each_lane_is_the_scalar_operation() {
        check_lanes::<F64x4>();
        #[cfg(target_arch = "x86_64")]
        check_lanes::<Sse4>();
    }

    /// [`each_lane_is_the_scalar_operation`] for one lane type (the AVX build's four lanes
    /// call it too).
    pub(crate) fn check_lanes<L: Lanes>() {
        let mut rng = crate::rng::SplitMix64::new(41);
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::from_bits(1),
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-300,
            -3.5,
        ];
        let mut values: Vec<f64> = special.to_vec();
        values.extend((0..2000).map(|_| rng.range(-10.0, 10.0)));
        values
            .extend((0..2000).map(|_| rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-300.0, 300.0))));
        // Every pair of special values meets in some lane.
        for a in special {
            for b in special {
                values.extend([a, b]);
            }
        }
        let n = L::N;
        let same = |p: L, want: &dyn Fn(f64, f64) -> f64, x: &[f64], y: &[f64], what: &str| {
            for i in 0..n {
                let (got, want) = (p.lane(i), want(x[i], y[i]));
                assert!(
                    got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                    "{what} lane {i} of {n}: {got} vs {want}"
                );
            }
        };
        let mask = |m: L::Mask, want: &dyn Fn(f64, f64) -> bool, x: &[f64], y: &[f64]| {
            let bits: u32 = (0..n).map(|i| u32::from(want(x[i], y[i])) << i).sum();
            assert_eq!(m.bits(), bits, "{x:?} {y:?}");
            assert_eq!(m.all(), bits == (1 << n) - 1);
            assert_eq!(m.any(), bits != 0);
        };
        for w in values.windows(2 * n) {
            let (xs, ys) = w.split_at(n);
            let (x, y) = (L::from_fn(|i| xs[i]), L::from_fn(|i| ys[i]));
            let mut stored = [7.0; 4];
            x.store(&mut stored);
            same(L::from_fn(|i| stored[i]), &|a, _| a, xs, ys, "store");
            same(x + y, &|a, b| a + b, xs, ys, "add");
            same(x - y, &|a, b| a - b, xs, ys, "sub");
            same(x * y, &|a, b| a * b, xs, ys, "mul");
            same(x / y, &|a, b| a / b, xs, ys, "div");
            same(x + 2.5, &|a, _| a + 2.5, xs, ys, "add f64");
            same(x - 1.5, &|a, _| a - 1.5, xs, ys, "sub f64");
            same(x * -3.0, &|a, _| a * -3.0, xs, ys, "mul f64");
            same(x.sqrt(), &|a, _| a.sqrt(), xs, ys, "sqrt");
            same(-x, &|a, _| -a, xs, ys, "neg");
            same(x.abs(), &|a, _| a.abs(), xs, ys, "abs");
            same(x.copysign(y), &f64::copysign, xs, ys, "copysign");
            let flip = |v: f64, s: f64| if s.is_sign_negative() { -v } else { v };
            same(x.flip_sign_of(y), &flip, xs, ys, "flip");
            same(
                x.each(|a| a * 0.5 + 1.0),
                &|a, _| a * 0.5 + 1.0,
                xs,
                ys,
                "each",
            );
            mask(x.lt(y), &|a, b| a < b, xs, ys);
            mask(x.le(y), &|a, b| a <= b, xs, ys);
            mask(x.eq(y), &|a, b| a == b, xs, ys);
            mask(x.same_bits(y), &|a, b| a.to_bits() == b.to_bits(), xs, ys);
            mask(x.same_bits(x), &|_, _| true, xs, ys);
            mask(x.same_bits(-x), &|_, _| false, xs, ys);
            mask(x.gt(y), &|a, b| a > b, xs, ys);
            mask(x.ge(y), &|a, b| a >= b, xs, ys);
            let (lt, le) = (x.lt(y), x.le(y));
            mask(lt.and(le), &|a, b| a < b, xs, ys);
            mask(lt.or(x.eq(y)), &|a, b| a <= b, xs, ys);
            mask(lt.and_not(le), &|a, b| a == b, xs, ys);
            let pick = |a: f64, b: f64| if a < b { a } else { b };
            same(lt.select(x, y), &pick, xs, ys, "select");
            let bit = |v: f64, k: u32| v.to_bits() & (1 << k) != 0;
            mask(x.bit0(), &|a, _| bit(a, 0), xs, ys);
            let s1 = |v: f64, _| if bit(v, 1) { -0.0 } else { 0.0 };
            same(x.bit1_as_sign(), &s1, xs, ys, "bit1");
            let (lo, hi) = x.interleave(y);
            let mixed: Vec<f64> = (0..n).flat_map(|i| [xs[i], ys[i]]).collect();
            same(lo, &|a, _| a, &mixed[..n], ys, "interleave, first half");
            same(hi, &|a, _| a, &mixed[n..], ys, "interleave, second half");
        }
    }
}
