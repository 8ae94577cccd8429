//! The UR family: six revolute joints with three parallel middle axes and an offset wrist,
//! in the standard DH parameters Universal Robots publishes for every model
//! (`d1, a2, a3, d4, d5, d6`, `α = [π/2, 0, 0, π/2, −π/2, 0]`). Up to 8 branches: two
//! shoulders, two wrists, two elbows.
//!
//! The derivation follows the arm: the wrist-1 point lies `d6` behind the flange along its z
//! axis, and joint 1 must turn the arm plane so that this point sits at the lateral offset
//! `d4`; θ5 and θ6 follow from the orientation, and joints 2–4 are a planar two-link problem
//! in the frame of joint 1.

use super::closed::WRIST_SINGULAR;
use super::closed::{acos_clamped, atan2, solve_branches, wanted, Branch, Branches, Family};
use super::{IkOptions, IkOutcome, Unreachable};
use crate::kinematics::Frame;
use crate::pose::Pose;
use crate::robot_model::{RobotModel, SolverSpec};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// The DH parameters of a UR model (m).
#[derive(Debug, Clone, Copy)]
pub(crate) struct UrParams {
    d1: f64,
    a2: f64,
    a3: f64,
    d4: f64,
    d5: f64,
    d6: f64,
}

impl UrParams {
    pub(crate) fn of(spec: &SolverSpec) -> Option<UrParams> {
        match *spec {
            SolverSpec::Ur {
                d1,
                a2,
                a3,
                d4,
                d5,
                d6,
            } => {
                let p = UrParams {
                    d1,
                    a2,
                    a3,
                    d4,
                    d5,
                    d6,
                };
                let all = [d1, a2, a3, d4, d5, d6];
                (all.iter().all(|v| v.is_finite()) && a2 != 0.0 && a3 != 0.0 && d6 != 0.0)
                    .then_some(p)
            }
            _ => None,
        }
    }

    fn d(&self) -> [f64; 6] {
        [self.d1, 0.0, 0.0, self.d4, self.d5, self.d6]
    }

    fn a(&self) -> [f64; 6] {
        [0.0, self.a2, self.a3, 0.0, 0.0, 0.0]
    }
}

/// The twist of each DH link, as its exact sine (the cosine is 0 where the sine is ±1,
/// and 1 where it is 0).
const SIN_ALPHA: [f64; 6] = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0];

/// The standard DH transform `Rz(θ)·Tz(d)·Tx(a)·Rx(α)` with `α ∈ {0, ±π/2}` given by its
/// sine.
fn dh(theta: f64, d: f64, a: f64, sin_alpha: f64) -> Frame {
    dh_sc(libm::sincos(theta), d, a, sin_alpha)
}

/// [`dh`] from the sine and cosine of θ.
#[inline]
fn dh_sc((s, c): (f64, f64), d: f64, a: f64, sin_alpha: f64) -> Frame {
    let (sa, ca) = (sin_alpha, if sin_alpha == 0.0 { 1.0 } else { 0.0 });
    Frame {
        r: Matrix3::new(c, -s * ca, s * sa, s, c * ca, -c * sa, 0.0, sa, ca),
        p: Vector3::new(a * c, a * s, d),
    }
}

/// Forward kinematics in the DH parameters (the load-time check against the URDF).
pub(crate) fn fk(p: &UrParams, q: &[f64]) -> Option<Frame> {
    if q.len() != 6 {
        return None;
    }
    let (d, a) = (p.d(), p.a());
    let mut t = Frame::IDENTITY;
    for i in 0..6 {
        t = t.then(&dh(q[i], d[i], a[i], SIN_ALPHA[i]));
    }
    Some(t)
}

impl Family for UrParams {
    fn angle(&self, _: usize, v: f64) -> f64 {
        v
    }

    /// [`fk`] from the sines and cosines, with the structure written out: joints 2–4 are
    /// one planar rotation by θ2 + θ3 + θ4, joints 5 and 6 one product.
    fn flange(&self, sc: &[(f64, f64); 7]) -> Frame {
        let [(s1, c1), (s2, c2), (s3, c3), (s4, c4), (s5, c5), (s6, c6)] =
            [sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]];
        let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
        let (s234, c234) = (s23 * c4 + c23 * s4, c23 * c4 - s23 * s4);
        let a1 = dh_sc((s1, c1), self.d1, 0.0, SIN_ALPHA[0]);
        let middle = Frame {
            r: Matrix3::new(c234, 0.0, s234, s234, 0.0, -c234, 0.0, 1.0, 0.0),
            p: Vector3::new(
                self.a2 * c2 + self.a3 * c23,
                self.a2 * s2 + self.a3 * s23,
                self.d4,
            ),
        };
        let wrist = Frame {
            r: Matrix3::new(c5 * c6, -c5 * s6, -s5, s5 * c6, -s5 * s6, c5, -s6, -c6, 0.0),
            p: Vector3::new(-s5 * self.d6, c5 * self.d6, self.d5),
        };
        a1.then(&middle).then(&wrist)
    }
}

pub(super) fn solve(model: &RobotModel, target: &Pose, opts: &IkOptions) -> IkOutcome {
    let Some(p) = UrParams::of(&model.info.solver) else {
        return model.ik_numeric(target, opts);
    };
    solve_branches(&p, model, target, opts, |t, seed, only, out| {
        branches(&p, t, seed, only, out)
    })
}

/// All geometric branches (up to 8), or a proof that none exists; with `only`, the branch
/// of that key alone (and no proof). A branch's key: bit 2 the shoulder (set for the second
/// joint-1 solution), bit 1 the wrist (set for θ5 ≤ 0), bit 0 the elbow (set for θ3 ≤ 0).
pub(super) fn branches(
    p: &UrParams,
    t: &Frame,
    seed: &[f64; 7],
    only: Option<u8>,
    out: &mut Branches,
) -> Result<(), Unreachable> {
    let r = &t.r;
    let z = r.column(2);
    // The wrist-1 point, d6 behind the flange along its z axis.
    let p05 = t.p - z * p.d6;
    let rho = libm::hypot(p05.x, p05.y);
    if rho < p.d4.abs() {
        return Err(Unreachable::TooClose {
            measured_from: "the axis of joint 1 (wrist point)".to_string(),
            distance_m: rho,
            min_m: p.d4.abs(),
        });
    }
    let psi = atan2(p05.y, p05.x);
    let phi = libm::acos(p.d4 / rho);
    // The smallest miss of the planar two-link problem, for the proof.
    let mut nearest: Option<(f64, f64)> = None;
    let (d, a) = (p.d(), p.a());
    for (shoulder, k1) in [(1.0, 0), (-1.0, 4)] {
        if !wanted(only, k1, 4) {
            continue;
        }
        let t1 = psi + shoulder * phi + FRAC_PI_2;
        let sc1 = libm::sincos(t1);
        let (s1, c1) = sc1;
        // cos θ5 = z6 · (sin θ1, −cos θ1, 0), by the lateral offset.
        let c5 = ((t.p.x * s1 - t.p.y * c1 - p.d4) / p.d6).clamp(-1.0, 1.0);
        let t5a = libm::acos(c5);
        let a1 = dh_sc(sc1, d[0], a[0], SIN_ALPHA[0]);
        let a1_t = a1.inverse().then(t);
        for (wrist, k5) in [(1.0, k1), (-1.0, k1 | 2)] {
            if !wanted(only, k5, 6) {
                continue;
            }
            let t5 = wrist * t5a;
            let sc5 = libm::sincos(t5);
            let s5 = sc5.0;
            let t6 = if s5.abs() < WRIST_SINGULAR {
                // Axes 4 and 6 line up: only θ2 + θ3 + θ4 ± θ6 is determined.
                seed[5]
            } else {
                atan2(
                    (-r[(0, 1)] * s1 + r[(1, 1)] * c1) / s5,
                    (r[(0, 0)] * s1 - r[(1, 0)] * c1) / s5,
                )
            };
            // The frame of joint 4 relative to joint 1: A2·A3·A4 = A1⁻¹·T·A6⁻¹·A5⁻¹.
            let sc6 = libm::sincos(t6);
            let a5 = dh_sc(sc5, d[4], a[4], SIN_ALPHA[4]);
            let a6 = dh_sc(sc6, d[5], a[5], SIN_ALPHA[5]);
            let t14 = a1_t.then(&a6.inverse()).then(&a5.inverse());
            let (x, y) = (t14.p.x, t14.p.y);
            let c3 = (x * x + y * y - p.a2 * p.a2 - p.a3 * p.a3) / (2.0 * p.a2 * p.a3);
            let Some(t3a) = acos_clamped(c3, 1e-12) else {
                let dist = libm::hypot(x, y);
                let miss =
                    (dist - (p.a2.abs() + p.a3.abs())).max((p.a2.abs() - p.a3.abs()).abs() - dist);
                if nearest.is_none_or(|(m, _)| miss < m) {
                    nearest = Some((miss, dist));
                }
                continue;
            };
            let t234 = atan2(t14.r[(1, 0)], t14.r[(0, 0)]);
            let towards = atan2(y, x);
            let elbows: &[(f64, u8)] = if t3a == 0.0 || t3a == PI {
                &[(1.0, 0)]
            } else {
                &[(1.0, 0), (-1.0, 1)]
            };
            for &(elbow, k3) in elbows {
                let key = k5 | k3;
                if !wanted(only, key, 7) {
                    continue;
                }
                let t3 = elbow * t3a;
                let sc3 = libm::sincos(t3);
                let (s3, c3) = sc3;
                let t2 = towards - atan2(p.a3 * s3, p.a2 + p.a3 * c3);
                let t4 = t234 - t2 - t3;
                out.push(
                    Branch::new(key, [t1, t2, t3, t4, t5, t6, 0.0])
                        .knows(0, t1, sc1)
                        .knows(2, t3, sc3)
                        .knows(4, t5, sc5)
                        .knows(5, t6, sc6),
                );
            }
        }
    }
    if let (true, Some((_, dist))) = (out.is_empty(), nearest) {
        let (reach, fold) = (p.a2.abs() + p.a3.abs(), (p.a2.abs() - p.a3.abs()).abs());
        let from = "the axis of joint 2 (to the axis of joint 4)".to_string();
        return Err(if dist < fold {
            Unreachable::TooClose {
                measured_from: from,
                distance_m: dist,
                min_m: fold,
            }
        } else {
            Unreachable::OutOfReach {
                measured_from: from,
                distance_m: dist,
                reach_m: reach,
            }
        });
    }
    Ok(())
}
