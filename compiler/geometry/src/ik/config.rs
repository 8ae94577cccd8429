//! Vendor configuration flags of a joint vector. They are computed from the joints alone,
//! so a solution found numerically carries the same flags as the closed-form branch it
//! equals, and a backend never has to guess them.

use crate::pose::Pose;
use crate::robot_model::{ConfigurationKind, RobotModel, SolverSpec};
use std::f64::consts::FRAC_PI_2;

// The flags' types are shared with the IR, which records them on every solution.
pub use robotc_configuration::{Configuration, UrElbow, UrShoulder, UrWrist};

/// Angles (rad) and lengths (m) within this of a flag's boundary are taken to be on it.
///
/// A flag is a step function of a joint value (`floor(θ / 90°)`, the sign of θ or sin θ,
/// which side of a line the wrist centre is on). At the boundary itself the value is
/// usually exact in the source (an axis at 0°, a wrist centre on axis 1), but the solver
/// returns it as ±1e-17 or ±1e-15 depending on the last bits of its arithmetic, and a flag
/// taken from that noise flips between two solvers that agree to the last printed digit.
/// 1e-9 is the accuracy every solution is held to (the FK re-check accepts 1e-9 m and
/// 1e-9 rad), six orders of magnitude above the closed-form solvers' rounding, and far
/// below anything a controller resolves (1e-9 rad is 1 nm at a metre; pendants show
/// 1e-4°). Within it the value is snapped onto the boundary, which then counts as the
/// upper side (`floor` of an exact multiple of 90°, "not negative").
pub const FLAG_SNAP: f64 = 1e-9;

/// `v`, or 0 when it is within [`FLAG_SNAP`] of 0.
fn snap(v: f64) -> f64 {
    if v.abs() < FLAG_SNAP {
        0.0
    } else {
        v
    }
}

/// `floor(a / 90°)`, with `a` within [`FLAG_SNAP`] of a multiple of 90° taken as that
/// multiple. Out-of-range values saturate (`as i32`), never panic.
fn quarter(a: f64) -> i32 {
    // A product, not the quotient: the two differ by a few ulp, so their floors differ only
    // within ~1e-15 rad of a multiple of 90°, where the snap below gives that multiple
    // either way.
    let f = floor(a * std::f64::consts::FRAC_2_PI);
    // The multiple nearest `a` is `f` or `f + 1` (`round` of the quotient, without the
    // second library call): within the snap of one of them, that one.
    if (a - (f + 1.0) * FRAC_PI_2).abs() < FLAG_SNAP {
        (f + 1.0) as i32
    } else {
        f as i32
    }
}

/// `x.floor()` without the library call (the default x86-64 target has no rounding
/// instruction): the same value for every finite `x` below 2⁶³ in magnitude (beyond 2⁵²
/// every double is an integer and the conversion exact); beyond that, and for infinities
/// and NaN, a value that saturates to the same `i32` as `floor` does.
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// Whether `v` is negative beyond the snap: a value within [`FLAG_SNAP`] of 0 is not.
fn negative(v: f64) -> bool {
    v <= -FLAG_SNAP
}

fn neg_bits(q: &[f64]) -> u32 {
    q.iter().enumerate().fold(0, |acc, (i, v)| {
        if negative(*v) && i < 32 {
            acc | (1 << i)
        } else {
            acc
        }
    })
}

pub(super) fn configuration(model: &RobotModel, q: &[f64]) -> Configuration {
    let needs_fk = matches!(
        model.info.configuration,
        ConfigurationKind::Ur | ConfigurationKind::Abb
    );
    let flange = if needs_fk && q.len() == model.dof() {
        model.fk_unchecked(q)
    } else {
        Pose::identity()
    };
    configuration_at(model, q, &flange)
}

/// The flags of `q` whose flange pose `flange` is already known (the IK target).
pub(super) fn configuration_at(model: &RobotModel, q: &[f64], flange: &Pose) -> Configuration {
    FlagContext::new(model, flange).flags(model, q)
}

/// What the flags of every solution of one IK query share: the quantities that depend on
/// the flange pose only (the UR wrist point's azimuth, the ABB wrist centre), computed
/// once per query instead of once per solution. [`FlagContext::flags`] gives exactly what
/// [`configuration_at`] gives (the same operations in the same order).
pub(super) enum FlagContext {
    /// UR: the azimuth of the wrist-1 point.
    Ur { phi: f64 },
    /// ABB: the wrist centre, and the solver's a1, c1 and joint offsets.
    Abb {
        wc: nalgebra::Vector3<f64>,
        a1: f64,
        c1: f64,
        offsets: [f64; 6],
        signs: [f64; 6],
    },
    /// KUKA LBR and generic robots: from the joints alone.
    Joints,
}

impl FlagContext {
    pub(super) fn new(model: &RobotModel, t: &Pose) -> FlagContext {
        match (model.info.configuration, &model.info.solver) {
            (ConfigurationKind::Ur, SolverSpec::Ur { d6, .. }) => {
                let z6 = t.rotation * nalgebra::Vector3::z();
                let p05 = t.translation.vector - z6 * *d6;
                FlagContext::Ur {
                    phi: libm::atan2(p05.y + 0.0, p05.x + 0.0),
                }
            }
            (
                ConfigurationKind::Abb,
                SolverSpec::Opw {
                    a1,
                    c1,
                    c4,
                    offsets_rad,
                    signs,
                    ..
                },
            ) => FlagContext::Abb {
                wc: t.translation.vector - t.rotation * nalgebra::Vector3::new(0.0, 0.0, *c4),
                a1: *a1,
                c1: *c1,
                offsets: *offsets_rad,
                signs: *signs,
            },
            _ => FlagContext::Joints,
        }
    }

    /// [`FlagContext::flags`] of a closed-form solution whose sines and cosines are known:
    /// `trig(i)` is `libm::sincos` of joint `i`'s family angle (the UR's joint value, the
    /// ABB's `signs[i]·q[i] + offsets[i]`), so the same bits as `flags` computes.
    pub(super) fn flags_with(
        &self,
        model: &RobotModel,
        q: &[f64],
        mut trig: impl FnMut(usize) -> (f64, f64),
    ) -> Configuration {
        match self {
            FlagContext::Ur { phi } if q.len() == 6 => ur(*phi, q, trig(2).0, trig(4).0),
            FlagContext::Abb {
                wc,
                a1,
                c1,
                offsets,
                signs,
            } if q.len() == 6 => {
                let t5 = signs[4] * q[4] + offsets[4];
                // Joint 1's flags take the vendor angle; the same bits when it is the
                // family's.
                let s1 = if (signs[0] * q[0] + offsets[0]).to_bits() == q[0].to_bits() {
                    trig(0)
                } else {
                    libm::sincos(q[0])
                };
                abb(wc, q, s1, trig(1), t5, *a1, *c1)
            }
            _ => self.flags(model, q),
        }
    }

    pub(super) fn flags(&self, model: &RobotModel, q: &[f64]) -> Configuration {
        match self {
            FlagContext::Ur { phi } if q.len() == 6 => {
                ur(*phi, q, libm::sin(q[2]), libm::sin(q[4]))
            }
            FlagContext::Abb {
                wc,
                a1,
                c1,
                offsets,
                signs,
            } if q.len() == 6 => {
                let t2 = signs[1] * q[1] + offsets[1];
                let t5 = signs[4] * q[4] + offsets[4];
                abb(wc, q, libm::sincos(q[0]), libm::sincos(t2), t5, *a1, *c1)
            }
            _ => match model.info.configuration {
                ConfigurationKind::KukaLbr if q.len() == 7 => {
                    let bit = |v: f64, b: u8| if negative(v) { 1u8 << b } else { 0 };
                    Configuration::KukaLbr {
                        status: bit(q[1], 0) | bit(q[3], 1) | bit(q[5], 2),
                        turn: neg_bits(q) as u8,
                        e1_rad: q[2],
                    }
                }
                _ => Configuration::Generic { turn: neg_bits(q) },
            },
        }
    }
}

/// UR flags from the joints, `sin θ3` and `sin θ5`.
fn ur(phi: f64, q: &[f64], sin3: f64, sin5: f64) -> Configuration {
    // The shoulder angle of the branch, ±ψ in (−π, π]: ψ = 0 is the wrist point on the
    // shoulder cylinder (both branches meet), ±π the same seen across the wrap.
    let branch = super::wrap(q[0] - phi - FRAC_PI_2);
    // `|` and `&`, not `||` and `&&`: the flags of the branches of a query are as good as
    // random, so branches on them would be mispredicted.
    let lefty = !negative(branch) | ((std::f64::consts::PI + branch) < FLAG_SNAP);
    let shoulder = if lefty {
        UrShoulder::Lefty
    } else {
        UrShoulder::Righty
    };
    // sin θ near 0 means θ near 0 or π, where sin has slope ±1: snapping sin is snapping θ.
    let s3 = snap(sin3);
    let up = (lefty & (s3 > 0.0)) | (!lefty & (s3 < 0.0));
    Configuration::Ur {
        shoulder,
        elbow: if up { UrElbow::Up } else { UrElbow::Down },
        wrist: if snap(sin5) >= 0.0 {
            UrWrist::Positive
        } else {
            UrWrist::Negative
        },
    }
}

/// ABB flags from the joints, the sine and cosine of θ1 and of the solver's θ2, and the
/// solver's θ5.
fn abb(
    wc: &nalgebra::Vector3<f64>,
    q: &[f64],
    (s1, c1a): (f64, f64),
    (st2, ct2): (f64, f64),
    t5: f64,
    a1: f64,
    c1: f64,
) -> Configuration {
    // Wrist centre in the arm plane: r forward along the direction joint 1 faces.
    let r = wc.x * c1a + wc.y * s1;
    // Distances (m) in the arm plane: within FLAG_SNAP (1 nm) of a boundary, the wrist
    // centre is on it (on axis 1, on the lower arm's line), which counts as in front.
    let behind_axis1 = negative(r);
    // Relative to the lower arm (the line through axes 2 and 3): the forward normal of the
    // lower arm, in the (r, z) plane, is (cos θ2, −sin θ2) with θ2 measured from vertical.
    let (rr, zz) = (r - a1, wc.z - c1);
    let behind_lower_arm = negative(rr * ct2 - zz * st2);
    let axis5_negative = negative(t5);
    Configuration::Abb {
        cf1: quarter(q[0]),
        cf4: quarter(q[3]),
        cf6: quarter(q[5]),
        cfx: 4 * behind_axis1 as i32 + 2 * behind_lower_arm as i32 + axis5_negative as i32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_is_the_library_floor() {
        let mut rng = crate::rng::SplitMix64::new(19);
        let specials = [
            0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 4.5e15, -4.5e15, 1e300, -1e300,
        ];
        for x in specials
            .into_iter()
            .chain((0..200_000).map(|_| rng.range(-40.0, 40.0)))
        {
            assert_eq!(floor(x) as i32, x.floor() as i32, "{x}");
            if x.abs() < 9e18 {
                assert_eq!(floor(x), x.floor(), "{x}");
            }
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(floor(x) as i32, x.floor() as i32, "{x}");
        }
    }
    use std::f64::consts::PI;

    fn flags(robot: &str, q: &[f64]) -> Configuration {
        configuration(&RobotModel::shipped(robot).unwrap(), q)
    }

    /// Rounding noise around a flag boundary, the values solvers return for an exact 0.
    const NOISE: [f64; 7] = [0.0, -0.0, 1e-17, -1e-17, 4e-16, -4e-16, -1e-12];

    /// `quarter` against its definition, `round` and `floor` of the quotient, on random
    /// angles and on angles within a few ulp and within the snap of multiples of 90°.
    #[test]
    fn quarter_is_its_definition() {
        let reference = |a: f64| {
            let x = a / FRAC_PI_2;
            let n = x.round();
            if (a - n * FRAC_PI_2).abs() < FLAG_SNAP {
                n as i32
            } else {
                x.floor() as i32
            }
        };
        let mut rng = crate::rng::SplitMix64::new(90);
        for _ in 0..200_000 {
            let a = rng.range(-8.0, 8.0);
            assert_eq!(quarter(a), reference(a), "{a}");
        }
        for m in -5..=5 {
            let base = m as f64 * FRAC_PI_2;
            for d in [
                0.0, 1e-16, -1e-16, 1e-15, -1e-15, 0.9e-9, -0.9e-9, 1.1e-9, -1.1e-9,
            ] {
                let mut a = base + d;
                for _ in 0..4 {
                    assert_eq!(quarter(a), reference(a), "{a}");
                    a = f64::from_bits(a.to_bits() + 1);
                }
            }
        }
    }

    #[test]
    fn quarter_snaps_to_exact_multiples_only() {
        for n in -4..=4 {
            let b = n as f64 * FRAC_PI_2;
            for e in NOISE {
                assert_eq!(quarter(b + e), n, "{n}·90° + {e}");
            }
            // Beyond the snap the floor decides as before.
            assert_eq!(quarter(b - 1e-6), n - 1);
            assert_eq!(quarter(b + 1e-6), n);
        }
        assert_eq!(quarter(f64::NAN), 0);
        assert_eq!(quarter(f64::INFINITY), i32::MAX);
    }

    #[test]
    fn abb_flags_do_not_follow_noise() {
        // The palette's IRB 140 pose with axis 4 at rounding noise (cf4 used to be 0 or −1).
        let base = [0.3, 0.4, -0.2, 0.0, 0.7, FRAC_PI_2];
        let want = flags("abb_irb140", &base);
        assert!(matches!(
            want,
            Configuration::Abb {
                cf1: 0,
                cf4: 0,
                cf6: 1,
                ..
            }
        ));
        for e in NOISE {
            let mut q = base;
            q[3] = e;
            q[5] = FRAC_PI_2 + e;
            assert_eq!(flags("abb_irb140", &q), want, "noise {e}");
        }
        // Axis 5 at noise: not negative.
        let mut q = base;
        q[4] = -1e-17;
        let Configuration::Abb { cfx, .. } = flags("abb_irb140", &q) else {
            panic!()
        };
        assert_eq!(cfx & 1, 0);
        // A real negative angle still counts.
        q[3] = -1e-6;
        q[4] = -1e-6;
        let Configuration::Abb { cf4, cfx, .. } = flags("abb_irb140", &q) else {
            panic!()
        };
        assert_eq!((cf4, cfx & 1), (-1, 1));
    }

    #[test]
    fn kuka_and_generic_bits_do_not_follow_noise() {
        for e in NOISE {
            let q = [e, e, 0.5, e, 0.0, e, e];
            let Configuration::KukaLbr { status, turn, .. } = flags("kuka_iiwa14", &q) else {
                panic!()
            };
            assert_eq!((status, turn), (0, 0), "noise {e}");
        }
        let q = [0.0, -1e-6, 0.5, -1e-6, 0.0, 0.0, -1e-6];
        let Configuration::KukaLbr { status, turn, .. } = flags("kuka_iiwa14", &q) else {
            panic!()
        };
        assert_eq!((status, turn), (0b011, 0b100_1010));
        assert_eq!(neg_bits(&[-1e-17, -1e-3, 1e-17]), 0b10);
    }

    #[test]
    fn ur_flags_do_not_follow_noise() {
        // θ3 and θ5 at 0 and at π (sin θ is rounding noise there: sin π = 1.2e-16).
        for (t3, t5) in [(0.0, 0.0), (PI, PI), (0.0, PI), (PI, 0.0)] {
            let base = [0.2, -1.0, t3, -0.5, t5, 0.3];
            let want = flags("ur5e", &base);
            for e in NOISE {
                let q = [0.2, -1.0, t3 + e, -0.5, t5 + e, 0.3];
                assert_eq!(flags("ur5e", &q), want, "θ3 {t3} θ5 {t5} noise {e}");
            }
        }
    }
}
