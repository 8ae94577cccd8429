//! Sine, cosine, arc tangent and arc cosine for the kinematics hot paths (the closed-form
//! IK branches, their forward-kinematics re-check, the folded chain of the numeric solver).
//!
//! Why not the standard library: on the default x86-64 target, glibc's `atan2` costs about
//! 170 instructions a call and `sincos` about 90, and one closed-form query of a 6-axis arm
//! makes some 20 arc tangents and 50 sines and cosines. These are about a quarter of
//! that, in plain IEEE arithmetic (no fused multiply-add), so they give the same bits on
//! every x86-64 machine whatever its libm picks at run time. Each is checked against the
//! standard library by a unit test over millions of arguments (below). Arguments the fast
//! paths do not cover (NaN, infinities, huge angles, both atan2 arguments zero) go to the
//! standard library, so the conventions at those points are its conventions.

use crate::lanes::{LaneMask, Lanes, Real};

/// `x.sin_cos()`: the kernels of musl's `__sin`/`__cos` (FreeBSD msun,
/// Sun Microsystems 1993, freely usable) after a Cody–Waite reduction by π/2. Odd in `x`
/// bit for bit: `sin_cos(−x) = (−s, c)` (the closed-form solvers rely on it) — about a
/// quarter of the instructions of glibc's `sincos`, within 2 ulp of 1 (the absolute error
/// is what forward kinematics sees). Beyond `|x| < 2¹⁰` it defers to the standard library.
// The constants are musl's, digit for digit (they round to the intended f64).
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    // π/2 = PIO2_1 + PIO2_1T: PIO2_1 has 33 significant bits, so n·PIO2_1 is exact for
    // |n| < 2²⁰.
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    // One comparison, which NaN fails too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(x.abs() < 1024.0) {
        return x.sin_cos();
    }
    let (n, quadrant) = round_quadrant(x * std::f64::consts::FRAC_2_PI);
    let r = x - n * PIO2_1;
    let w = n * PIO2_1T;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    let (s, c) = if quadrant & 1 == 0 { (s, c) } else { (c, -s) };
    if quadrant & 2 == 0 {
        (s, c)
    } else {
        (-s, -c)
    }
}

/// [`sin_cos`] of every lane of `x` at once ([`Lanes`]): per lane
/// the same bits (the same reduction and kernels on the lanes; the quadrant's swap and signs
/// by masks instead of branches). A lane outside the fast path's range, or a reduction tie,
/// sends all lanes to the scalar code.
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub(crate) fn sin_cos_lanes<L: Lanes>(x: L) -> (L, L) {
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let scalar = |x: L| {
        let mut cos = [0.0; 4];
        let sin = L::from_fn(|i| {
            let (s, c) = sin_cos(x.lane(i));
            cos[i] = c;
            s
        });
        (sin, L::from_fn(|i| cos[i]))
    };
    if !x.abs().lt(L::splat(1024.0)).all() {
        return scalar(x);
    }
    // round_quadrant, lane by lane.
    let t = x * std::f64::consts::FRAC_2_PI;
    let shifted = t + ROUND;
    let n = (shifted - ROUND).copysign(t);
    if (t - n).abs().eq(L::splat(0.5)).any() {
        return scalar(x);
    }
    let r = x - n * PIO2_1;
    let w = n * PIO2_1T;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    // Quadrant bit 0: (c, −s); bit 1: both negated (the sign bit flipped, as `-x` does).
    let odd = shifted.bit0();
    let (s, c) = (odd.select(c, s), odd.select(-s, c));
    let flip = shifted.bit1_as_sign();
    (s.flip_sign_of(flip), c.flip_sign_of(flip))
}

/// `x.floor()` without the library call (the default x86-64 target has no rounding
/// instruction, and the IK's representatives and configuration flags round several times per solution): adding and
/// subtracting 2⁵² rounds `|x| < 2⁵²` to the nearest integer, exactly (the sum's spacing is
/// 1), and one step down gives the floor; larger values, infinities and NaN are returned as
/// `floor` returns them (unchanged). Equal to `x.floor()` for every input except that
/// `−0.0` gives `+0.0`, the same integer.
#[inline]
pub(crate) fn floor(x: f64) -> f64 {
    const TWO52: f64 = 4_503_599_627_370_496.0;
    if x.abs() < TWO52 {
        // ±2⁵² on the side of x (−0.0 takes −2⁵² and gives +0.0).
        let m = TWO52.copysign(x);
        let r = (x + m) - m;
        // One step down where rounding went up, as a select: `r > x` is as often true as
        // not, so a branch on it would be mispredicted half the time. `r − 0.0` is `r`.
        let step = if r > x { 1.0 } else { 0.0 };
        r - step
    } else {
        x
    }
}

/// [`floor`] of every lane at once, lane by lane the same bits (NaN, infinities and
/// magnitudes from 2⁵² on come back unchanged, as there).
#[inline(always)]
pub(crate) fn floor_lanes<L: Lanes>(x: L) -> L {
    const TWO52: f64 = 4_503_599_627_370_496.0;
    let m = L::splat(TWO52).copysign(x);
    let r = (x + m) - m;
    let r = r - r.gt(x).select(L::splat(1.0), L::splat(0.0));
    x.abs().lt(L::splat(TWO52)).select(r, x)
}

/// `x.ceil()` as [`floor`] does it (`−floor(−x)`; `+0.0` for `(−1, 0]`).
#[inline]
pub(crate) fn ceil(x: f64) -> f64 {
    -floor(-x) + 0.0
}

/// `ceil(x)` given `f = floor(x)`: the same value, without a second rounding.
#[inline]
pub(crate) fn ceil_from_floor(x: f64, f: f64) -> f64 {
    if f == x {
        f
    } else {
        f + 1.0
    }
}

/// `t.round()`, bit for bit, without the library call ([`round_quadrant`] below 2⁵¹).
#[inline]
pub(crate) fn round(t: f64) -> f64 {
    if t.abs() < 2_251_799_813_685_248.0 {
        round_quadrant(t).0
    } else {
        t.round()
    }
}

/// `(t.round(), t.round() as i64 & 3)` for |t| < 2⁵¹, bit for bit, without the library's
/// `round` (a call on the default x86-64 target) or the saturating conversion: adding and
/// subtracting 1.5·2⁵² rounds to the nearest integer with ties to even, and the sum's low
/// mantissa bits are that integer modulo 4; a zero takes the sign of `t` and a tie goes away
/// from zero, as `round` does.
#[inline(always)]
fn round_quadrant(t: f64) -> (f64, u64) {
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let shifted = t + ROUND;
    let n = (shifted - ROUND).copysign(t);
    if (t - n).abs() == 0.5 {
        let n = t + 0.5f64.copysign(t);
        return (n, (n + ROUND).to_bits() & 3);
    }
    (n, shifted.to_bits() & 3)
}

/// sin(x + y) for |x| ≤ π/4, y the tail of x (musl `__sin`).
// The constants are musl's, digit for digit (they round to the intended f64).
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn kernel_sin<T: Real>(x: T, y: T) -> T {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let k = T::splat;
    let z = x * x;
    let w = z * z;
    let r = k(S2) + z * (k(S3) + z * S4) + z * w * (k(S5) + z * S6);
    let v = z * x;
    x - ((z * (k(0.5) * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x| ≤ π/4, y the tail of x (musl `__cos`).
// The constants are musl's, digit for digit (they round to the intended f64).
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn kernel_cos<T: Real>(x: T, y: T) -> T {
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let k = T::splat;
    let z = x * x;
    let w = z * z;
    let r = z * (k(C1) + z * (k(C2) + z * C3)) + w * w * (k(C4) + z * (k(C5) + z * C6));
    let hz = k(0.5) * z;
    let w = k(1.0) - hz;
    w + (((k(1.0) - w) - hz) + (z * r - x * y))
}

// atan(u) = u + u·z·P(z), z = u², for |u| ≤ tan(π/8): the coefficients of P (c0 … c10)
// are a Chebyshev fit of (atan(√z) − √z)/(z·√z) on [0, tan²(π/8)] in 50-digit arithmetic
// (mpmath's `chebyfit`, 11 terms; fit error 3.2e-17 on P, 2.3e-18 on atan), rounded to f64.
const ATAN_P: [f64; 11] = [
    -0.3333333333333333,
    0.1999999999999552,
    -0.14285714284666542,
    0.11111111015256361,
    -0.09090904578123903,
    0.07692183190826087,
    -0.06664511447381948,
    0.0585814891280221,
    -0.0508544973794026,
    0.03923165829558719,
    -0.01917688711906226,
];
/// tan(π/8): above it, atan(t) = π/4 + atan((t − 1)/(t + 1)).
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;
/// π/4, π/2 and π as a double and the rounding remainder (value − double).
const PI_4_HI: f64 = std::f64::consts::FRAC_PI_4;
const PI_4_LO: f64 = 3.061_616_997_868_383e-17;
const PI_2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
const PI_HI: f64 = std::f64::consts::PI;
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// `y.atan2(x)`: the angle is reduced to atan(t), t = min/max of |x| and |y| in [0, 1], with
/// one division (t itself below tan(π/8), else (t − 1)/(t + 1) and π/4 added), then the
/// octant is restored with the two-part constants above. Within 2 ulp of the standard
/// library (test below); odd in `y` exactly (`atan2(−y, x) = −atan2(y, x)` bit for bit).
#[inline]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    // NaN fails `<`, so NaN, infinities and magnitudes where `num + den` below could
    // overflow go to the library (two comparisons), as does (±0, ±0).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(ax < 1e300 && ay < 1e300) || (ax == 0.0 && ay == 0.0) {
        return y.atan2(x);
    }
    let swapped = ay > ax;
    let (num, den) = if swapped { (ax, ay) } else { (ay, ax) };
    // a = atan(num / den) in [0, π/4].
    let a = if num > TAN_PI_8 * den {
        let u = (num - den) / (num + den);
        PI_4_HI + (atan_tail(u) + PI_4_LO + u)
    } else {
        let u = num / den;
        atan_tail(u) + u
    };
    let a = if swapped { (PI_2_HI - a) + PI_2_LO } else { a };
    let a = if x < 0.0 { (PI_HI - a) + PI_LO } else { a };
    if y.is_sign_negative() {
        -a
    } else {
        a
    }
}

/// [`atan2`] of every lane's argument pair at once: per lane the same bits (both reductions
/// selected by masks, one division). A lane the fast path does not cover sends all lanes to
/// the scalar code.
#[inline(always)]
pub(crate) fn atan2_lanes<L: Lanes>(y: L, x: L) -> L {
    let (ax, ay) = (x.abs(), y.abs());
    let big = L::splat(1e300);
    let zero = L::splat(0.0);
    let fast = ax.lt(big).and(ay.lt(big));
    let both_zero = ax.eq(zero).and(ay.eq(zero));
    if !fast.all() || both_zero.any() {
        return L::from_fn(|i| atan2(y.lane(i), x.lane(i)));
    }
    let swapped = ay.gt(ax);
    let (num, den) = (swapped.select(ax, ay), swapped.select(ay, ax));
    let reduced = num.gt(den * TAN_PI_8);
    let u = reduced.select(num - den, num) / reduced.select(num + den, den);
    let tail = atan_tail(u);
    let a = reduced.select(L::splat(PI_4_HI) + (tail + PI_4_LO + u), tail + u);
    let a = swapped.select((L::splat(PI_2_HI) - a) + PI_2_LO, a);
    let a = x.lt(zero).select((L::splat(PI_HI) - a) + PI_LO, a);
    a.flip_sign_of(y)
}

/// atan(u) − u for |u| ≤ tan(π/8) (slightly beyond is fine: the fit degrades slowly).
#[inline(always)]
fn atan_tail<T: Real>(u: T) -> T {
    let z = u * u;
    let w = z * z;
    // Written out (no array `map`, which is not always inlined).
    let c = &ATAN_P;
    let k = T::splat;
    let p = [
        k(c[0]),
        k(c[1]),
        k(c[2]),
        k(c[3]),
        k(c[4]),
        k(c[5]),
        k(c[6]),
        k(c[7]),
        k(c[8]),
        k(c[9]),
        k(c[10]),
    ];
    // Even and odd coefficients as two polynomials in z², for instruction-level parallelism.
    let even = p[0] + w * (p[2] + w * (p[4] + w * (p[6] + w * (p[8] + w * p[10]))));
    let odd = z * (p[1] + w * (p[3] + w * (p[5] + w * (p[7] + w * p[9]))));
    u * z * (even + odd)
}

/// `x.acos()` for `x` in [−1, 1] as `atan2(√((1 − x)(1 + x)), x)`: the factored form keeps
/// full relative precision of the sine near ±1, where `1 − x²` would cancel. Within 3 ulp
/// of the standard library (test below). Outside
/// [−1, 1] and for NaN it returns NaN, as the library does.
#[inline]
pub(crate) fn acos(x: f64) -> f64 {
    if !(-1.0..=1.0).contains(&x) {
        return f64::NAN;
    }
    atan2(((1.0 - x) * (1.0 + x)).sqrt(), x)
}

/// [`acos`] of every lane at once, per lane the same bits.
#[inline(always)]
pub(crate) fn acos_lanes<L: Lanes>(x: L) -> L {
    let one = L::splat(1.0);
    let inside = x.ge(-one).and(x.le(one));
    if !inside.all() {
        return x.each(acos);
    }
    atan2_lanes(((one - x) * (one + x)).sqrt(), x)
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::lanes::{F64x4, Lanes};

    fn same_bits(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Arguments for the kernels on lanes: ordinary ones over the solvers' ranges, every
    /// magnitude, the special values, and the points where the fast paths hand over.
    fn lane_arguments(seed: u64, n: usize, range: f64) -> Vec<f64> {
        let mut rng = crate::rng::SplitMix64::new(seed);
        let mut v: Vec<f64> = (0..n).map(|_| rng.range(-range, range)).collect();
        v.extend((0..n / 8).map(|_| rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-300.0, 300.0))));
        v.extend((-40..=40).map(|k| k as f64 * std::f64::consts::FRAC_PI_4));
        v.extend((-8..=8).map(|k| (k as f64 + 0.5) * std::f64::consts::PI));
        v.extend([
            0.0,
            -0.0,
            1.0,
            -1.0,
            1023.999,
            -1024.0,
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::from_bits(1),
        ]);
        v
    }

    #[test]
    fn sin_cos_on_lanes_is_the_scalar_one_bit_for_bit() {
        check_sin_cos_lanes::<F64x4>();
    }

    /// [`super::sin_cos_lanes`] on `L` against [`super::sin_cos`] lane by lane (the AVX
    /// build's four lanes call it too).
    pub(crate) fn check_sin_cos_lanes<L: Lanes>() {
        let v = lane_arguments(51, 2_000_000, 40.0);
        for w in v.windows(L::N) {
            let (s, c) = super::sin_cos_lanes(L::from_fn(|i| w[i]));
            for (i, &x) in w.iter().enumerate() {
                let (s0, c0) = super::sin_cos(x);
                assert!(
                    same_bits(s.lane(i), s0) && same_bits(c.lane(i), c0),
                    "sin_cos_lanes lane {i} of {w:?}"
                );
            }
        }
    }

    #[test]
    fn atan2_and_acos_on_lanes_are_the_scalar_ones_bit_for_bit() {
        check_atan2_acos_lanes::<F64x4>();
    }

    /// [`super::atan2_lanes`] and [`super::acos_lanes`] on `L` against the scalar functions
    /// lane by lane (the AVX build's four lanes call it too).
    pub(crate) fn check_atan2_acos_lanes<L: Lanes>() {
        let y = lane_arguments(52, 1_000_000, 2.0);
        let x = lane_arguments(53, 1_000_000, 2.0);
        for (wy, wx) in y.windows(L::N).zip(x.windows(L::N).rev()) {
            let a = super::atan2_lanes(L::from_fn(|i| wy[i]), L::from_fn(|i| wx[i]));
            // Both argument lists' values, half of them (mostly in [−1, 1]).
            let arg = |i: usize| if i.is_multiple_of(2) { wx[i] } else { wy[i] } * 0.5;
            let c = super::acos_lanes(L::from_fn(arg));
            for i in 0..L::N {
                assert!(
                    same_bits(a.lane(i), super::atan2(wy[i], wx[i])),
                    "atan2_lanes {wy:?} {wx:?}"
                );
                assert!(
                    same_bits(c.lane(i), super::acos(arg(i))),
                    "acos_lanes {}",
                    arg(i)
                );
            }
        }
        // The seams of the reduction, and zeros of either sign in one lane.
        let seams = [
            (1.0, 1.0),
            (super::TAN_PI_8, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (0.0, 0.0),
        ];
        let others = [(0.3, -0.7), (-0.0, 0.0), (1e-310, 1.0)];
        for (ya, xa) in seams {
            for (yb, xb) in others {
                // The seam in lane 0, the other pair in the rest.
                let y = L::from_fn(|i| if i == 0 { ya } else { yb });
                let x = L::from_fn(|i| if i == 0 { xa } else { xb });
                let a = super::atan2_lanes(y, x);
                assert!(same_bits(a.lane(0), super::atan2(ya, xa)), "({ya}, {xa})");
                for i in 1..L::N {
                    assert!(same_bits(a.lane(i), super::atan2(yb, xb)), "({yb}, {xb})");
                }
            }
        }
    }

    #[test]
    fn fast_sin_cos_matches_the_standard_library() {
        let mut worst: f64 = 0.0;
        let n = 2_000_000;
        for i in 0..=n {
            let x = -40.0 + 80.0 * i as f64 / n as f64;
            let (s, c) = super::sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            std::f64::consts::FRAC_PI_4,
            1023.9,
            1e6,
            f64::NAN,
        ] {
            let (s, c) = super::sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 4.5e-16 && (c - c0).abs() <= 4.5e-16
                    || (s0.is_nan() && s.is_nan()),
                "{x}"
            );
        }
        assert!(worst <= 4.5e-16, "worst sin/cos difference {worst:e}");
    }

    #[test]
    fn floor_ceil_and_round_equal_the_library() {
        let mut rng = crate::rng::SplitMix64::new(3);
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            2_251_799_813_685_247.5,
            -2_251_799_813_685_247.5,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let random: Vec<f64> = (0..100_000).map(|_| rng.range(-1e6, 1e6)).collect();
        let small: Vec<f64> = (0..100_000).map(|_| rng.range(-3.0, 3.0)).collect();
        for x in special
            .into_iter()
            .chain(random)
            .chain(small.iter().copied())
        {
            assert_eq!(super::floor(x), x.floor(), "floor {x}");
            assert_eq!(super::round(x).to_bits(), x.round().to_bits(), "round {x}");
            assert_eq!(super::ceil(x), x.ceil(), "ceil {x}");
            let f = super::floor(x);
            assert_eq!(
                super::ceil_from_floor(x, f),
                super::ceil(x),
                "ceil from floor {x}"
            );
        }
        // The floor on lanes, bit for bit, on the same values and NaN, in every lane.
        let all: Vec<f64> = special.into_iter().chain([f64::NAN]).chain(small).collect();
        check_floor_lanes::<F64x4>(&all);
        assert!(super::floor(f64::NAN).is_nan() && super::round(f64::NAN).is_nan());
        assert!(super::ceil(f64::NAN).is_nan());
    }

    /// [`super::floor_lanes`] on `L` against [`super::floor`] lane by lane, on windows of
    /// `values` (the AVX build's four lanes call it too).
    pub(crate) fn check_floor_lanes<L: Lanes>(values: &[f64]) {
        for w in values.windows(L::N) {
            let got = super::floor_lanes(L::from_fn(|i| w[i]));
            for (i, x) in w.iter().enumerate() {
                let (g, want) = (got.lane(i), super::floor(*x));
                assert!(
                    g.to_bits() == want.to_bits() || (g.is_nan() && want.is_nan()),
                    "floor_lanes {x}: {g} vs {want}"
                );
            }
        }
    }

    #[test]
    fn rounding_and_quadrant_equal_the_library_round() {
        let mut rng = crate::rng::SplitMix64::new(6);
        let halves = (-2000..2000).map(|k| k as f64 + 0.5);
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1e-300,
            -1e-300,
            0.49999999999999994,
            -0.49999999999999994,
        ];
        let random = (0..2_000_000).map(|_| rng.range(-700.0, 700.0));
        for t in halves.chain(special).chain(random) {
            let (n, q) = super::round_quadrant(t);
            assert_eq!(n.to_bits(), t.round().to_bits(), "round {t}");
            assert_eq!(q, (t.round() as i64 & 3) as u64, "quadrant {t}");
        }
    }

    #[test]
    fn fast_sin_cos_is_odd_bit_for_bit() {
        let mut rng = crate::rng::SplitMix64::new(5);
        for _ in 0..2_000_000 {
            let x = rng.range(-1100.0, 1100.0);
            let (s, c) = super::sin_cos(x);
            let (sm, cm) = super::sin_cos(-x);
            assert_eq!(
                (sm.to_bits(), cm.to_bits()),
                ((-s).to_bits(), c.to_bits()),
                "{x}"
            );
        }
    }

    /// |a − b| in units in the last place of `b` (the library's value).
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b || (a.is_nan() && b.is_nan()) {
            return 0.0;
        }
        let m = b.abs();
        let ulp = if m == 0.0 {
            f64::from_bits(1)
        } else {
            f64::from_bits(m.to_bits() + 1) - m
        };
        (a - b).abs() / ulp
    }

    #[test]
    fn fast_atan2_is_within_two_ulp_of_the_standard_library() {
        let mut rng = crate::rng::SplitMix64::new(17);
        let mut worst: (f64, f64, f64) = (0.0, 0.0, 0.0);
        let mut check = |y: f64, x: f64| {
            let (a, b) = (super::atan2(y, x), y.atan2(x));
            let d = ulps(a, b);
            assert!(
                d <= 2.0,
                "atan2({y:e}, {x:e}) = {a:e}, library {b:e}: {d} ulp"
            );
            // Odd in y, bit for bit (the UR solver relies on it for the elbow pair).
            assert_eq!(
                super::atan2(-y, x).to_bits(),
                (-a).to_bits(),
                "odd at ({y:e}, {x:e})"
            );
            if d > worst.0 {
                worst = (d, y, x);
            }
        };
        // Uniform in the square, the solvers' usual arguments.
        for _ in 0..2_000_000 {
            check(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        }
        // Magnitudes over the whole exponent range, both signs.
        for _ in 0..1_000_000 {
            let y = rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-300.0, 300.0));
            let x = rng.range(-1.0, 1.0) * 10f64.powf(rng.range(-300.0, 300.0));
            check(y, x);
        }
        // Near the reduction's seams: |y/x| around tan(π/8) and 1, and near the axes.
        for _ in 0..1_000_000 {
            let x = rng.range(0.1, 10.0)
                * if rng.range(-1.0, 1.0) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
            let seam = [super::TAN_PI_8, 1.0, 1.0 / super::TAN_PI_8, 1e-9, 1e9];
            let k = (rng.range(0.0, 5.0) as usize).min(4);
            let y = x.abs() * seam[k] * (1.0 + rng.range(-1e-6, 1e-6));
            check(y, x);
            check(x, y);
        }
        let special = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::from_bits(1),
            1.0,
            -1.0,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for y in special {
            for x in special {
                let (a, b) = (super::atan2(y, x), y.atan2(x));
                assert!(
                    ulps(a, b) <= 2.0,
                    "atan2({y:e}, {x:e}) = {a:e}, library {b:e}"
                );
                assert_eq!(
                    a.is_sign_negative(),
                    b.is_sign_negative(),
                    "sign of atan2({y}, {x})"
                );
            }
        }
        assert!(worst.0 <= 2.0, "worst atan2 {worst:?}");
    }

    #[test]
    fn fast_acos_is_within_three_ulp_of_the_standard_library() {
        let n = 2_000_000;
        let mut worst: f64 = 0.0;
        for i in 0..=n {
            let x = -1.0 + 2.0 * i as f64 / n as f64;
            worst = worst.max(ulps(super::acos(x), x.acos()));
        }
        // Near ±1, where the arc cosine is steep and the factored sine matters.
        for k in 1..=52 {
            let e = 2f64.powi(-k);
            for x in [1.0 - e, -1.0 + e, 1.0 - 3.0 * e, -1.0 + 3.0 * e] {
                worst = worst.max(ulps(super::acos(x), x.acos()));
            }
        }
        for x in [1.0, -1.0, 0.0, -0.0] {
            assert_eq!(super::acos(x), x.acos(), "acos({x})");
        }
        for x in [1.0 + f64::EPSILON, -2.0, f64::INFINITY, f64::NAN] {
            assert!(super::acos(x).is_nan() && x.acos().is_nan(), "acos({x})");
        }
        // One ulp more than atan2: the rounding of the sine √((1 − x)(1 + x)) (the worst
        // case seen, 3 ulp, is one argument near 0.9175 of the 2 million).
        assert!(worst <= 3.0, "worst acos difference {worst} ulp");
    }
}
