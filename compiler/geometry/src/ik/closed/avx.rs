//! The closed-form solver built for CPUs with AVX2: [`solve_avx`] compiles
//! [`super::solve_with`] with AVX2 enabled, its four lanes on [`Avx4`] (one 256-bit
//! register) and its scalar code in the VEX encoding.
//!
//! Soundness: [`Avx4`]'s operations are AVX/AVX2 instructions. The type is private to this
//! module, and the only code that names it is [`solve_avx`], which [`super::solve`] calls
//! only after `is_x86_feature_detected!` said the CPU has AVX2 (and POPCNT, which the build
//! also uses): every `Avx4` value is created, and every
//! one of its operations runs, inside that call.

use super::{solve_with, IkOptions, IkOutcome, Pose, RobotModel, SolverSpec};
use crate::lanes::{LaneMask, Lanes, Real};
use std::arch::x86_64::*;
use std::ops::Neg;

/// [`super::solve_with`] on AVX2: four-lane groups in one register.
///
/// # Safety
/// The CPU must have AVX2 (and AVX) and POPCNT.
#[target_feature(enable = "avx,avx2,popcnt")]
pub(super) unsafe fn solve_avx(
    model: &RobotModel,
    spec: &SolverSpec,
    target: &Pose,
    opts: &IkOptions,
) -> IkOutcome {
    solve_with::<Avx4>(model, spec, target, opts)
}

/// Four `f64` lanes in a `__m256d`. Each operation is the IEEE operation lane by lane (no
/// fused multiply-add), so each lane carries the scalar code's bits.
#[derive(Clone, Copy)]
struct Avx4(__m256d);

/// Per lane of [`Avx4`], a comparison's outcome (all bits set or clear).
#[derive(Clone, Copy)]
struct Mask(__m256d);

// SAFETY (every `unsafe` block below): the intrinsics need AVX (and AVX2 for the integer
// ones); values of these types exist only inside `solve_avx`, which runs only on a CPU with
// AVX2 (module documentation). None of them touches memory.

const SIGN: f64 = -0.0;

impl Real for Avx4 {
    #[inline(always)]
    fn splat(v: f64) -> Avx4 {
        Avx4(unsafe { _mm256_set1_pd(v) })
    }
}

impl Lanes for Avx4 {
    const N: usize = 4;
    type Mask = Mask;
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Avx4 {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        Avx4(unsafe { _mm256_setr_pd(a, b, c, d) })
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        let mut out = [0.0; 4];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out[i]
    }
    #[inline(always)]
    fn store(self, out: &mut [f64; 4]) {
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
    }
    #[inline(always)]
    fn sqrt(self) -> Avx4 {
        Avx4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Avx4 {
        Avx4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(SIGN), self.0) })
    }
    #[inline(always)]
    fn copysign(self, sign: Avx4) -> Avx4 {
        unsafe {
            let m = _mm256_set1_pd(SIGN);
            Avx4(_mm256_or_pd(
                _mm256_andnot_pd(m, self.0),
                _mm256_and_pd(m, sign.0),
            ))
        }
    }
    #[inline(always)]
    fn flip_sign_of(self, sign: Avx4) -> Avx4 {
        unsafe {
            Avx4(_mm256_xor_pd(
                self.0,
                _mm256_and_pd(_mm256_set1_pd(SIGN), sign.0),
            ))
        }
    }
    #[inline(always)]
    fn lt(self, o: Avx4) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn le(self, o: Avx4) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn eq(self, o: Avx4) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn same_bits(self, o: Avx4) -> Mask {
        unsafe {
            let e = _mm256_cmpeq_epi64(_mm256_castpd_si256(self.0), _mm256_castpd_si256(o.0));
            Mask(_mm256_castsi256_pd(e))
        }
    }
    #[inline(always)]
    fn bit0(self) -> Mask {
        unsafe {
            let one = _mm256_set1_epi64x(1);
            let b = _mm256_and_si256(_mm256_castpd_si256(self.0), one);
            Mask(_mm256_castsi256_pd(_mm256_cmpeq_epi64(b, one)))
        }
    }
    #[inline(always)]
    fn interleave(self, o: Avx4) -> (Avx4, Avx4) {
        unsafe {
            // [s₀, o₀, s₂, o₂] and [s₁, o₁, s₃, o₃], then their 128-bit halves regrouped.
            let (lo, hi) = (
                _mm256_unpacklo_pd(self.0, o.0),
                _mm256_unpackhi_pd(self.0, o.0),
            );
            (
                Avx4(_mm256_permute2f128_pd::<0x20>(lo, hi)),
                Avx4(_mm256_permute2f128_pd::<0x31>(lo, hi)),
            )
        }
    }
    #[inline(always)]
    fn bit1_as_sign(self) -> Avx4 {
        unsafe {
            let s = _mm256_slli_epi64::<62>(_mm256_castpd_si256(self.0));
            Avx4(_mm256_and_pd(_mm256_castsi256_pd(s), _mm256_set1_pd(SIGN)))
        }
    }
}

impl LaneMask<Avx4> for Mask {
    #[inline(always)]
    fn select(self, a: Avx4, b: Avx4) -> Avx4 {
        // By the sign bit of each lane's mask, which is all bits set or clear.
        Avx4(unsafe { _mm256_blendv_pd(b.0, a.0, self.0) })
    }
    #[inline(always)]
    fn and(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_and_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn or(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_or_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn and_not(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_andnot_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.bits() == 0b1111
    }
}

crate::lanes::lane_arith!(Avx4:
    Add, add, |a: Avx4, b: Avx4| Avx4(unsafe { _mm256_add_pd(a.0, b.0) });
    Sub, sub, |a: Avx4, b: Avx4| Avx4(unsafe { _mm256_sub_pd(a.0, b.0) });
    Mul, mul, |a: Avx4, b: Avx4| Avx4(unsafe { _mm256_mul_pd(a.0, b.0) });
    Div, div, |a: Avx4, b: Avx4| Avx4(unsafe { _mm256_div_pd(a.0, b.0) });
);

impl Neg for Avx4 {
    type Output = Avx4;
    #[inline(always)]
    fn neg(self) -> Avx4 {
        Avx4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(SIGN)) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The checks the portable lanes pass, on [`Avx4`], in a function built with AVX2 (as
    /// `solve_avx` is).
    #[target_feature(enable = "avx,avx2,popcnt")]
    unsafe fn checks() {
        super::super::tests::check_kernels_on::<Avx4>();
    }

    /// Per lane, every operation of [`Avx4`] and every kernel written on lanes gives the
    /// scalar bits (special values included).
    #[test]
    fn avx_lanes_are_the_scalar_operations() {
        if !super::super::has_avx2() {
            eprintln!("this CPU has no AVX2: the four-lane AVX type is not used here");
            return;
        }
        // SAFETY: the CPU has AVX2 and POPCNT (checked above).
        unsafe { checks() }
    }
}
