//! Two `f64` lanes computed together: the closed-form IK evaluates the two branches of a
//! pair (an elbow pair, a wrist pair) through the same formulas, so it computes them in one
//! register.
//!
//! On x86-64 the lanes are an SSE2 `__m128d` (SSE2 is part of the x86-64 baseline, so no
//! target feature is needed); elsewhere they are a plain `[f64; 2]`. Packed addition,
//! subtraction, multiplication, division and square root are IEEE-exact per lane, and no
//! fused multiply-add is used, so each lane carries exactly the bits the scalar code gives
//! for the same operations in the same order: code written on [`F64x2`] is the scalar code
//! run twice. The tests hold every packed kernel to its scalar twin bit for bit; building
//! with `RUSTFLAGS="--cfg robotc_portable_lanes"` runs them on the `[f64; 2]` path here.

use std::ops::{Add, Div, Mul, Neg, Sub};

#[cfg(all(target_arch = "x86_64", not(robotc_portable_lanes)))]
mod imp {
    use std::arch::x86_64::*;

    /// Two `f64` lanes (lane 0, lane 1).
    #[derive(Clone, Copy)]
    pub(crate) struct F64x2(pub(super) __m128d);

    /// Per lane, a comparison's outcome (all bits set or clear).
    #[derive(Clone, Copy)]
    pub(crate) struct Mask2(pub(super) __m128d);

    // SAFETY (every `unsafe` block below): SSE2 is enabled on every x86-64 target, so the
    // intrinsics are always available; none of them touches memory except through the
    // arrays passed by reference.
    impl F64x2 {
        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> F64x2 {
            F64x2(unsafe { _mm_set_pd(b, a) })
        }

        #[inline(always)]
        pub(crate) fn splat(v: f64) -> F64x2 {
            F64x2(unsafe { _mm_set1_pd(v) })
        }

        #[inline(always)]
        pub(crate) fn to_array(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }

        #[inline(always)]
        pub(crate) fn add(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_add_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn sub(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_sub_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn mul(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_mul_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn div(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_div_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn sqrt(self) -> F64x2 {
            F64x2(unsafe { _mm_sqrt_pd(self.0) })
        }

        /// The sign bit flipped (`-x` of the scalar code).
        #[inline(always)]
        pub(crate) fn neg(self) -> F64x2 {
            F64x2(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }

        /// The sign bit cleared (`x.abs()`).
        #[inline(always)]
        pub(crate) fn abs(self) -> F64x2 {
            F64x2(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }

        /// The magnitude of `self` with the sign of `sign` (`x.copysign(sign)`).
        #[inline(always)]
        pub(crate) fn copysign(self, sign: F64x2) -> F64x2 {
            unsafe {
                let m = _mm_set1_pd(-0.0);
                F64x2(_mm_or_pd(_mm_andnot_pd(m, self.0), _mm_and_pd(m, sign.0)))
            }
        }

        /// The sign bit of `sign` flipped into `self` (`if sign < 0 { -x } else { x }`, by
        /// the sign bit, so also for `-0.0`).
        #[inline(always)]
        pub(crate) fn flip_sign_of(self, sign: F64x2) -> F64x2 {
            unsafe { F64x2(_mm_xor_pd(self.0, _mm_and_pd(_mm_set1_pd(-0.0), sign.0))) }
        }

        #[inline(always)]
        pub(crate) fn lt(self, o: F64x2) -> Mask2 {
            Mask2(unsafe { _mm_cmplt_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn le(self, o: F64x2) -> Mask2 {
            Mask2(unsafe { _mm_cmple_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn eq(self, o: F64x2) -> Mask2 {
            Mask2(unsafe { _mm_cmpeq_pd(self.0, o.0) })
        }

        /// Per lane, whether bit 0 of the lane's bit pattern is set.
        #[inline(always)]
        pub(crate) fn bit0(self) -> Mask2 {
            unsafe {
                let one = _mm_set_epi64x(1, 1);
                let b = _mm_and_si128(_mm_castpd_si128(self.0), one);
                // Dword 0 of each lane compares bit 0; dword 1 compares 0 with 0. Copy
                // dword 0 over the lane.
                let e = _mm_cmpeq_epi32(b, one);
                Mask2(_mm_castsi128_pd(_mm_shuffle_epi32::<0b10_10_00_00>(e)))
            }
        }

        /// Per lane, `-0.0` where bit 1 of the lane's bit pattern is set, else `+0.0`
        /// (a sign to [`F64x2::flip_sign_of`] with).
        #[inline(always)]
        pub(crate) fn bit1_as_sign(self) -> F64x2 {
            unsafe {
                let s = _mm_slli_epi64::<62>(_mm_castpd_si128(self.0));
                F64x2(_mm_and_pd(_mm_castsi128_pd(s), _mm_set1_pd(-0.0)))
            }
        }
    }

    impl Mask2 {
        /// Per lane, `if self { a } else { b }`.
        #[inline(always)]
        pub(crate) fn select(self, a: F64x2, b: F64x2) -> F64x2 {
            unsafe {
                F64x2(_mm_or_pd(
                    _mm_and_pd(self.0, a.0),
                    _mm_andnot_pd(self.0, b.0),
                ))
            }
        }

        #[inline(always)]
        pub(crate) fn and(self, o: Mask2) -> Mask2 {
            Mask2(unsafe { _mm_and_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(crate) fn or(self, o: Mask2) -> Mask2 {
            Mask2(unsafe { _mm_or_pd(self.0, o.0) })
        }

        /// `!self & o`.
        #[inline(always)]
        pub(crate) fn and_not(self, o: Mask2) -> Mask2 {
            Mask2(unsafe { _mm_andnot_pd(self.0, o.0) })
        }

        /// Bit `i` set when lane `i` is true.
        #[inline(always)]
        pub(crate) fn bits(self) -> u32 {
            unsafe { _mm_movemask_pd(self.0) as u32 }
        }
    }
}

#[cfg(any(not(target_arch = "x86_64"), robotc_portable_lanes))]
mod imp {
    /// Two `f64` lanes (lane 0, lane 1).
    #[derive(Clone, Copy)]
    pub(crate) struct F64x2(pub(super) [f64; 2]);

    /// Per lane, a comparison's outcome.
    #[derive(Clone, Copy)]
    pub(crate) struct Mask2(pub(super) [bool; 2]);

    impl F64x2 {
        #[inline(always)]
        fn map(self, f: impl Fn(f64) -> f64) -> F64x2 {
            F64x2([f(self.0[0]), f(self.0[1])])
        }

        #[inline(always)]
        fn zip(self, o: F64x2, f: impl Fn(f64, f64) -> f64) -> F64x2 {
            F64x2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }

        #[inline(always)]
        fn cmp(self, o: F64x2, f: impl Fn(f64, f64) -> bool) -> Mask2 {
            Mask2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }

        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> F64x2 {
            F64x2([a, b])
        }

        #[inline(always)]
        pub(crate) fn splat(v: f64) -> F64x2 {
            F64x2([v, v])
        }

        #[inline(always)]
        pub(crate) fn to_array(self) -> [f64; 2] {
            self.0
        }

        #[inline(always)]
        pub(crate) fn add(self, o: F64x2) -> F64x2 {
            self.zip(o, |a, b| a + b)
        }

        #[inline(always)]
        pub(crate) fn sub(self, o: F64x2) -> F64x2 {
            self.zip(o, |a, b| a - b)
        }

        #[inline(always)]
        pub(crate) fn mul(self, o: F64x2) -> F64x2 {
            self.zip(o, |a, b| a * b)
        }

        #[inline(always)]
        pub(crate) fn div(self, o: F64x2) -> F64x2 {
            self.zip(o, |a, b| a / b)
        }

        #[inline(always)]
        pub(crate) fn sqrt(self) -> F64x2 {
            self.map(f64::sqrt)
        }

        #[inline(always)]
        pub(crate) fn neg(self) -> F64x2 {
            self.map(|a| -a)
        }

        #[inline(always)]
        pub(crate) fn abs(self) -> F64x2 {
            self.map(f64::abs)
        }

        #[inline(always)]
        pub(crate) fn copysign(self, sign: F64x2) -> F64x2 {
            self.zip(sign, f64::copysign)
        }

        #[inline(always)]
        pub(crate) fn flip_sign_of(self, sign: F64x2) -> F64x2 {
            self.zip(sign, |a, s| if s.is_sign_negative() { -a } else { a })
        }

        #[inline(always)]
        pub(crate) fn lt(self, o: F64x2) -> Mask2 {
            self.cmp(o, |a, b| a < b)
        }

        #[inline(always)]
        pub(crate) fn le(self, o: F64x2) -> Mask2 {
            self.cmp(o, |a, b| a <= b)
        }

        #[inline(always)]
        pub(crate) fn eq(self, o: F64x2) -> Mask2 {
            self.cmp(o, |a, b| a == b)
        }

        #[inline(always)]
        pub(crate) fn bit0(self) -> Mask2 {
            Mask2([self.0[0].to_bits() & 1 != 0, self.0[1].to_bits() & 1 != 0])
        }

        #[inline(always)]
        pub(crate) fn bit1_as_sign(self) -> F64x2 {
            self.map(|a| if a.to_bits() & 2 != 0 { -0.0 } else { 0.0 })
        }
    }

    impl Mask2 {
        #[inline(always)]
        pub(crate) fn select(self, a: F64x2, b: F64x2) -> F64x2 {
            F64x2([
                if self.0[0] { a.0[0] } else { b.0[0] },
                if self.0[1] { a.0[1] } else { b.0[1] },
            ])
        }

        #[inline(always)]
        pub(crate) fn and(self, o: Mask2) -> Mask2 {
            Mask2([self.0[0] && o.0[0], self.0[1] && o.0[1]])
        }

        #[inline(always)]
        pub(crate) fn or(self, o: Mask2) -> Mask2 {
            Mask2([self.0[0] || o.0[0], self.0[1] || o.0[1]])
        }

        /// `!self & o`.
        #[inline(always)]
        pub(crate) fn and_not(self, o: Mask2) -> Mask2 {
            Mask2([!self.0[0] && o.0[0], !self.0[1] && o.0[1]])
        }

        #[inline(always)]
        pub(crate) fn bits(self) -> u32 {
            self.0[0] as u32 | (self.0[1] as u32) << 1
        }
    }
}

pub(crate) use imp::{F64x2, Mask2};

/// What the polynomial kernels of [`crate::trig`] are written on: `f64` (the scalar code)
/// or [`F64x2`] (two lanes), with the constants on the right of each operation. One
/// source for both, so the lanes compute the scalar expression tree exactly.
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

impl Real for F64x2 {
    #[inline(always)]
    fn splat(v: f64) -> F64x2 {
        F64x2::splat(v)
    }
}

impl F64x2 {
    /// Lane `i` (0 or 1).
    #[inline(always)]
    pub(crate) fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }

    /// `f` applied to each lane (the scalar fallback of a packed kernel).
    #[inline(always)]
    pub(crate) fn each(self, f: impl Fn(f64) -> f64) -> F64x2 {
        let [a, b] = self.to_array();
        F64x2::new(f(a), f(b))
    }

    #[inline(always)]
    pub(crate) fn gt(self, o: F64x2) -> Mask2 {
        o.lt(self)
    }

    #[inline(always)]
    pub(crate) fn ge(self, o: F64x2) -> Mask2 {
        o.le(self)
    }
}

impl Mask2 {
    /// Whether both lanes are true.
    #[inline(always)]
    pub(crate) fn all(self) -> bool {
        self.bits() == 0b11
    }

    /// Whether either lane is true.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        self.bits() != 0
    }

    /// Lane `i` (0 or 1).
    #[inline(always)]
    pub(crate) fn lane(self, i: usize) -> bool {
        self.bits() & (1 << i) != 0
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident) => {
        impl $tr for F64x2 {
            type Output = F64x2;
            #[inline(always)]
            fn $f(self, o: F64x2) -> F64x2 {
                F64x2::$f(self, o)
            }
        }
        impl $tr<f64> for F64x2 {
            type Output = F64x2;
            #[inline(always)]
            fn $f(self, o: f64) -> F64x2 {
                F64x2::$f(self, F64x2::splat(o))
            }
        }
        impl $tr<F64x2> for f64 {
            type Output = F64x2;
            #[inline(always)]
            fn $f(self, o: F64x2) -> F64x2 {
                F64x2::$f(F64x2::splat(self), o)
            }
        }
    };
}
binary!(Add, add);
binary!(Sub, sub);
binary!(Mul, mul);
binary!(Div, div);

impl Neg for F64x2 {
    type Output = F64x2;
    #[inline(always)]
    fn neg(self) -> F64x2 {
        F64x2::neg(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Per lane, every operation gives the scalar operation's bits, on ordinary values and
    /// on the special ones (signed zeros, infinities, NaN, subnormals).
    #[test]
    fn each_lane_is_the_scalar_operation() {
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
        let same = |p: F64x2, want: [f64; 2], what: &str| {
            let got = p.to_array();
            for i in 0..2 {
                assert!(
                    got[i].to_bits() == want[i].to_bits() || (got[i].is_nan() && want[i].is_nan()),
                    "{what} lane {i}: {} vs {}",
                    got[i],
                    want[i]
                );
            }
        };
        for w in values.windows(4) {
            let (a, b, c, d) = (w[0], w[1], w[2], w[3]);
            let (x, y) = (F64x2::new(a, b), F64x2::new(c, d));
            same(x + y, [a + c, b + d], "add");
            same(x - y, [a - c, b - d], "sub");
            same(x * y, [a * c, b * d], "mul");
            same(x / y, [a / c, b / d], "div");
            same(x.sqrt(), [a.sqrt(), b.sqrt()], "sqrt");
            same(-x, [-a, -b], "neg");
            same(x.abs(), [a.abs(), b.abs()], "abs");
            same(x.copysign(y), [a.copysign(c), b.copysign(d)], "copysign");
            let flip = |v: f64, s: f64| if s.is_sign_negative() { -v } else { v };
            same(x.flip_sign_of(y), [flip(a, c), flip(b, d)], "flip");
            assert_eq!(x.lt(y).bits(), (a < c) as u32 | ((b < d) as u32) << 1);
            assert_eq!(x.le(y).bits(), (a <= c) as u32 | ((b <= d) as u32) << 1);
            assert_eq!(x.eq(y).bits(), (a == c) as u32 | ((b == d) as u32) << 1);
            assert_eq!(x.gt(y).bits(), (a > c) as u32 | ((b > d) as u32) << 1);
            assert_eq!(x.ge(y).bits(), (a >= c) as u32 | ((b >= d) as u32) << 1);
            let m = x.lt(y);
            same(
                m.select(x, y),
                [if a < c { a } else { c }, if b < d { b } else { d }],
                "select",
            );
            let bit = |v: f64, k: u32| v.to_bits() & (1 << k) != 0;
            assert_eq!(x.bit0().bits(), bit(a, 0) as u32 | (bit(b, 0) as u32) << 1);
            let s1 = |v: f64| if bit(v, 1) { -0.0 } else { 0.0 };
            same(x.bit1_as_sign(), [s1(a), s1(b)], "bit1");
        }
    }
}
