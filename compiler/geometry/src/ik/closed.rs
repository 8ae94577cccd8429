//! Closed-form IK: every geometric branch, then limits, representatives and an FK re-check.

use super::{wrap, IkOptions, IkOutcome, JointSolution, Unreachable};
use crate::kinematics::{mul3, mul3v, Frame};
use crate::model::{pose_from, RobotModel, SolverSpec};
use crate::pose::Pose;
use nalgebra::{Matrix3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// Below this |sin θ5| the wrist is treated as singular: the two wrist axes that θ5
/// separates line up, only their sum (or difference) is determined, and the seed decides.
const WRIST_SINGULAR: f64 = 1e-10;

type Branch = [f64; 6];

pub(super) fn solve(
    model: &RobotModel,
    spec: &SolverSpec,
    target: &Pose,
    opts: &IkOptions,
) -> IkOutcome {
    let seed = model.seed_of(opts);
    // The target in matrix form, once: the branches and every FK re-check use it.
    let frame = Frame::from_pose(target);
    let branches = match spec {
        SolverSpec::Ur {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
        } => ur_branches([*d1, *a2, *a3, *d4, *d5, *d6], &frame, &seed),
        SolverSpec::SphericalWrist {
            a1,
            a2,
            b,
            c1,
            c2,
            c3,
            c4,
            offsets_rad,
        } => sw_branches(
            &SwParams {
                a1: *a1,
                a2: *a2,
                b: *b,
                c1: *c1,
                c2: *c2,
                c3: *c3,
                c4: *c4,
                offsets: *offsets_rad,
            },
            &frame,
            &seed,
        ),
        SolverSpec::Numeric => return model.ik_numeric(target, opts),
    };
    let branches = match branches {
        Ok(b) => b,
        Err(reason) => return IkOutcome::Unreachable { reason },
    };

    let mut solutions: Vec<JointSolution> = Vec::with_capacity(8);
    // The branch that misses the limits least, for the proof when nothing is in limits.
    let mut best_miss: Option<(f64, usize, f64)> = None;
    let mut geometric = 0usize;
    let mut shared = crate::kinematics::SharedFk::new();
    // The flags' per-target quantities, once per query.
    let flags = super::config::FlagContext::new(model, target);
    for b in branches.as_slice() {
        let principal: Branch = b.map(wrap);
        // Per joint, the in-limit representative nearest the seed (no allocation: this is
        // the hot path of path checking).
        let mut first = [0.0; 6];
        let mut miss: Option<(f64, usize, f64)> = None;
        let mut total_miss = 0.0;
        for (i, j) in model.joints.iter().enumerate() {
            match nearest_representative(principal[i], j.limits.lower, j.limits.upper, seed[i]) {
                Some(v) => first[i] = v,
                None => {
                    // The representative nearest the allowed interval, and how far out it is.
                    let (needed, out) =
                        nearest_to_interval(principal[i], j.limits.lower, j.limits.upper);
                    total_miss += out;
                    if miss.is_none_or(|(o, _, _)| out > o) {
                        miss = Some((out, i, needed));
                    }
                }
            }
        }
        geometric += 1;
        if let Some((_, joint, needed)) = miss {
            if best_miss.is_none_or(|(t, _, _)| total_miss < t) {
                best_miss = Some((total_miss, joint, needed));
            }
            continue;
        }
        // Re-check the branch once with the URDF chain (representatives share the FK; so
        // do the leading joints of consecutive branches).
        let first = if model.verify_frame_shared(&first, &frame, opts, &mut shared) {
            first.to_vec()
        } else {
            // Rounding near a singularity can leave a closed-form branch slightly off: polish
            // it numerically from where it is; drop it if that fails.
            let first = first.to_vec();
            let polish = IkOptions {
                seed: Some(first.clone()),
                max_attempts: 1,
                max_iterations: 20,
                null_space_gain: 0.0,
                ..opts.clone()
            };
            match model.ik_numeric(target, &polish) {
                IkOutcome::Solved { solutions } if solutions[0].travel_from(&first) < 1e-3 => {
                    solutions[0].joints.clone()
                }
                _ => continue,
            }
        };
        if opts.all_turns {
            for q in super::turn_variants(model, &first) {
                push_unique(model, &flags, &mut solutions, q);
            }
        } else {
            push_unique(model, &flags, &mut solutions, first);
        }
    }

    if solutions.is_empty() {
        if let Some((_, joint, needed)) = best_miss {
            let j = &model.joints[joint];
            return IkOutcome::Unreachable {
                reason: Unreachable::JointLimit {
                    joint: joint + 1,
                    joint_name: j.name.clone(),
                    needed_rad: needed,
                    lower_rad: j.limits.lower,
                    upper_rad: j.limits.upper,
                    branches: geometric,
                },
            };
        }
        // Geometry said reachable but no branch survived the FK re-check: a numeric failure,
        // not a proof.
        return IkOutcome::NoSolutionFound {
            attempts: geometric as u32,
            iterations: 0,
            best_position_error_m: f64::NAN,
            best_orientation_error_rad: f64::NAN,
            timed_out: false,
        };
    }
    // Nearest the seed first: each solution's travel computed once (the same sum as
    // `travel_from`), then a stable sort on it.
    let mut keyed: Vec<(f64, JointSolution)> = solutions
        .into_iter()
        .map(|s| (s.travel_from(&seed), s))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    IkOutcome::Solved {
        solutions: keyed.into_iter().map(|(_, s)| s).collect(),
    }
}

fn push_unique(
    model: &RobotModel,
    flags: &super::config::FlagContext,
    out: &mut Vec<JointSolution>,
    q: Vec<f64>,
) {
    // Branches coincide at singular configurations (θ3 = 0, θ5 = 0, …): keep one.
    if out
        .iter()
        .any(|s| s.joints.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9))
    {
        return;
    }
    // The solution's flange is the target (just verified), so the flags need no FK.
    let config = flags.flags(model, &q);
    out.push(JointSolution { joints: q, config });
}

/// Of `v + 2πk` within `[lo, hi]`, the one nearest `to`; ties (a seed exactly between two
/// representatives) go to the smaller magnitude. `None` if no representative is in limits.
fn nearest_representative(v: f64, lo: f64, hi: f64, to: f64) -> Option<f64> {
    use std::f64::consts::TAU;
    let k_lo = if lo.is_finite() {
        ceil((lo - v) / TAU)
    } else {
        f64::NEG_INFINITY
    };
    let k_hi = if hi.is_finite() {
        floor((hi - v) / TAU)
    } else {
        f64::INFINITY
    };
    // NaN (a non-finite branch value) is out too: `clamp` below must not see it.
    if k_lo > k_hi || k_lo.is_nan() || k_hi.is_nan() {
        return None;
    }
    let ideal = (to - v) / TAU;
    let mut best: Option<f64> = None;
    for k in [floor(ideal), ceil(ideal)] {
        let x = v + k.clamp(k_lo, k_hi) * TAU;
        // Rounding of v + kτ can step just outside a limit; such a representative is out.
        if x < lo || x > hi {
            continue;
        }
        let better = match best {
            None => true,
            Some(b) => {
                let (db, dx) = ((b - to).abs(), (x - to).abs());
                dx < db || (dx == db && x.abs() < b.abs())
            }
        };
        if better {
            best = Some(x);
        }
    }
    best.or_else(|| {
        // Both candidates rounded outside: fall back to the exhaustive list.
        super::representatives(v, lo, hi, true)
            .into_iter()
            .min_by(|a, b| (a - to).abs().total_cmp(&(b - to).abs()))
    })
}

/// `x.floor()` without the library call (the default x86-64 target has no rounding
/// instruction, and the representatives take four roundings per joint and branch): the
/// truncation through `i64` is exact below 2⁵² in magnitude, where every `f64` with a
/// fraction lies; larger values, infinities and NaN are returned as `floor` returns them
/// (unchanged). Equal to `x.floor()` for every input except that `−0.0` gives `+0.0`, the
/// same integer.
#[inline]
fn floor(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        if t > x {
            t - 1.0
        } else {
            t
        }
    } else {
        x
    }
}

/// `x.ceil()` as [`floor`] does it (`−floor(−x)`; `+0.0` for `(−1, 0]`).
#[inline]
fn ceil(x: f64) -> f64 {
    -floor(-x) + 0.0
}

/// Of the representatives `v + 2πk`, the one nearest `[lo, hi]`, and its distance outside.
fn nearest_to_interval(v: f64, lo: f64, hi: f64) -> (f64, f64) {
    let mut best = (v, f64::INFINITY);
    for k in -3..=3 {
        let x = v + k as f64 * std::f64::consts::TAU;
        let out = if x < lo {
            lo - x
        } else if x > hi {
            x - hi
        } else {
            0.0
        };
        if out < best.1 || (out == best.1 && x.abs() < best.0.abs()) {
            best = (x, out);
        }
    }
    best
}

/// A standard DH transform `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> Pose {
    let (s, c) = theta.sin_cos();
    pose_from(
        Vector3::new(a * c, a * s, d),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
    )
}

/// The forward kinematics of a closed-form solver's own parametrisation, used to check at
/// load time that its parameters describe the same robot as the URDF.
pub(crate) fn closed_form_fk(spec: &SolverSpec, q: &[f64]) -> Option<Pose> {
    match spec {
        SolverSpec::Ur {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
        } => {
            let (d, a, al) = ur_dh([*d1, *a2, *a3, *d4, *d5, *d6]);
            let mut t = Pose::identity();
            for i in 0..6 {
                t *= dh(q[i], d[i], a[i], al[i]);
            }
            Some(t)
        }
        SolverSpec::SphericalWrist {
            a1,
            a2,
            b,
            c1,
            c2,
            c3,
            c4,
            offsets_rad,
        } => {
            let p = SwParams {
                a1: *a1,
                a2: *a2,
                b: *b,
                c1: *c1,
                c2: *c2,
                c3: *c3,
                c4: *c4,
                offsets: *offsets_rad,
            };
            if !(p.c2 > 0.0 && p.c3.hypot(p.a2) > 0.0) {
                return None;
            }
            let t: Vec<f64> = (0..6).map(|i| q[i] + p.offsets[i]).collect();
            Some(p.fk(&t))
        }
        SolverSpec::Numeric => None,
    }
}

fn ur_dh(p: [f64; 6]) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let [d1, a2, a3, d4, d5, d6] = p;
    (
        [d1, 0.0, 0.0, d4, d5, d6],
        [0.0, a2, a3, 0.0, 0.0, 0.0],
        [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0],
    )
}

/// All geometric branches of the UR geometry (up to 8), or a proof that none exists.
///
/// The derivation follows the structure of the arm: the wrist-1 point lies `d6` behind the
/// flange along its z axis, joint 1 must turn the arm plane so that this point sits at the
/// lateral offset `d4`; then θ5 and θ6 follow from the orientation, and joints 2–4 are a
/// planar two-link problem.
///
/// Written in scalar trigonometry and 3×3 products (the DH rotations have `α = 0, ±90°`,
/// whose sines and cosines are exact), with `R₁ᵀ·R` shared by both wrist branches and
/// θ4 = θ234 − θ2 − θ3 from the rotation about the parallel axes 2–4.
fn ur_branches(p: [f64; 6], t: &Frame, seed: &[f64]) -> Result<Branches, Unreachable> {
    let [d1, a2, a3, d4, d5, d6] = p;
    let m = &t.r;
    let pos = t.p;
    let z6 = m.column(2).into_owned();
    let p05 = pos - z6 * d6;
    let rxy = p05.x.hypot(p05.y);
    if rxy < d4.abs() {
        return Err(Unreachable::TooClose {
            measured_from: "the axis of joint 1 (wrist point)".to_string(),
            distance_m: rxy,
            min_m: d4.abs(),
        });
    }
    let phi = p05.y.atan2(p05.x);
    let psi = (d4 / rxy).clamp(-1.0, 1.0).acos();
    let mut out = Branches::new();
    let mut nearest_span = f64::INFINITY;
    let mut farthest_span: f64 = 0.0;
    let p0 = Vector3::new(pos.x, pos.y, pos.z - d1);
    for s1 in [1.0, -1.0] {
        let t1 = phi + s1 * psi + FRAC_PI_2;
        let (sn1, cs1) = t1.sin_cos();
        // R₁ = Rz(θ1)·Rx(90°); its transpose takes the target into frame 1.
        let r1t = Matrix3::new(cs1, sn1, 0.0, 0.0, 0.0, 1.0, sn1, -cs1, 0.0);
        let m1 = mul3(&r1t, m);
        let v1 = mul3v(&r1t, &p0);
        let c5 = (z6.x * sn1 - z6.y * cs1).clamp(-1.0, 1.0);
        let acos5 = c5.acos();
        for s5 in [1.0, -1.0] {
            let t5 = s5 * acos5;
            let (sn5, cs5) = t5.sin_cos();
            let t6 = if sn5.abs() < WRIST_SINGULAR {
                // Axes 4 and 6 are parallel: keep joint 6 where the seed has it.
                seed[5]
            } else {
                // x and y axes of the base expressed in frame 6 are the rows of R.
                let (x0y, y0y) = (m[(0, 1)], m[(1, 1)]);
                let (x0x, y0x) = (m[(0, 0)], m[(1, 0)]);
                ((-x0y * sn1 + y0y * cs1) / sn5).atan2((x0x * sn1 - y0x * cs1) / sn5)
            };
            let (sn6, cs6) = t6.sin_cos();
            // R₄₆ = Rz(θ5)·Rx(−90°)·Rz(θ6), transposed; p₄₆ = (0, 0, d5) + d6·(R₅ z).
            let r46t = Matrix3::new(
                cs5 * cs6,
                sn5 * cs6,
                -sn6,
                -cs5 * sn6,
                -sn5 * sn6,
                -cs6,
                -sn5,
                cs5,
                0.0,
            );
            let p46 = Vector3::new(-d6 * sn5, d6 * cs5, d5);
            let r14 = mul3(&m1, &r46t);
            let p14 = v1 - mul3v(&r14, &p46);
            let p13 = p14 - r14.column(1) * d4;
            let t234 = r14[(1, 0)].atan2(r14[(0, 0)]);
            let span = p13.x.hypot(p13.y);
            nearest_span = nearest_span.min(span);
            farthest_span = farthest_span.max(span);
            let c3 = (span * span - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
            if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&c3) {
                continue;
            }
            let acos3 = c3.clamp(-1.0, 1.0).acos();
            for s3 in [1.0, -1.0] {
                let t3 = s3 * acos3;
                let (sn3, cs3) = t3.sin_cos();
                let t2 = p13.y.atan2(p13.x) - (a3 * sn3).atan2(a2 + a3 * cs3);
                out.push([t1, t2, t3, t234 - t2 - t3, t5, t6]);
            }
        }
    }
    if out.is_empty() {
        let max = a2.abs() + a3.abs();
        let min = (a2.abs() - a3.abs()).abs();
        return Err(if nearest_span > max {
            Unreachable::OutOfReach {
                measured_from: "the axis of joint 2 (to the axis of joint 4)".to_string(),
                distance_m: nearest_span,
                reach_m: max,
            }
        } else {
            Unreachable::TooClose {
                measured_from: "the axis of joint 2 (to the axis of joint 4)".to_string(),
                distance_m: farthest_span,
                min_m: min,
            }
        });
    }
    Ok(out)
}

/// Up to 8 branches, without allocation.
struct Branches {
    q: [Branch; 8],
    n: usize,
}

impl Branches {
    fn new() -> Branches {
        Branches {
            q: [[0.0; 6]; 8],
            n: 0,
        }
    }

    fn push(&mut self, b: Branch) {
        if self.n < 8 {
            self.q[self.n] = b;
            self.n += 1;
        }
    }

    fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn as_slice(&self) -> &[Branch] {
        &self.q[..self.n]
    }
}

/// Parameters of an ortho-parallel arm with a spherical wrist. The solver's zero has the
/// lower and upper arm straight up; joints 2, 3 and 5 turn about y (positive tips the arm
/// toward +x), joints 1, 4 and 6 about z.
struct SwParams {
    a1: f64,
    a2: f64,
    b: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    c4: f64,
    offsets: [f64; 6],
}

fn ry(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}

fn rz(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

impl SwParams {
    /// Forward kinematics in the solver's angles.
    fn fk(&self, t: &[f64]) -> Pose {
        let t23 = t[1] + t[2];
        let r = self.a1 + self.c2 * t[1].sin() + self.a2 * t23.cos() + self.c3 * t23.sin();
        let z = self.c1 + self.c2 * t[1].cos() - self.a2 * t23.sin() + self.c3 * t23.cos();
        let rot = rz(t[0]) * ry(t23) * rz(t[3]) * ry(t[4]) * rz(t[5]);
        let wrist = rz(t[0]) * Vector3::new(r, self.b, z);
        let flange = wrist + rot * Vector3::new(0.0, 0.0, self.c4);
        Pose::from_parts(Translation3::from(flange), rot)
    }
}

/// All geometric branches of an ortho-parallel arm with a spherical wrist (up to 8), in the
/// vendor's angles, or a proof that none exists. Scalar trigonometry and 3×3 products: the
/// wrist's ZYZ angles come from `R₀₃ᵀ·R`, `R₀₃ = Rz(θ1)·Ry(θ2+θ3)`.
fn sw_branches(p: &SwParams, t: &Frame, seed: &[f64]) -> Result<Branches, Unreachable> {
    let rot = &t.r;
    let c = t.p - rot.column(2) * p.c4;
    let rho2 = c.x * c.x + c.y * c.y - p.b * p.b;
    if rho2 < 0.0 {
        return Err(Unreachable::TooClose {
            measured_from: "the axis of joint 1 (wrist centre)".to_string(),
            distance_m: c.x.hypot(c.y),
            min_m: p.b.abs(),
        });
    }
    let rho = rho2.sqrt();
    let k = p.a2.hypot(p.c3);
    let psi = p.a2.atan2(p.c3);
    let zz = c.z - p.c1;
    let (smax, smin) = (p.c2 + k, (p.c2 - k).abs());
    let mut out = Branches::new();
    let mut spans = [f64::NAN; 2];
    let azimuth = c.y.atan2(c.x);
    for (ri, r) in [rho, -rho].into_iter().enumerate() {
        let t1 = azimuth - p.b.atan2(r);
        let (sn1, cs1) = t1.sin_cos();
        let rr = r - p.a1;
        let s2 = rr * rr + zz * zz;
        spans[ri] = s2.sqrt();
        let cos3 = (s2 - p.c2 * p.c2 - k * k) / (2.0 * p.c2 * k);
        if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&cos3) {
            continue;
        }
        let acos3 = cos3.clamp(-1.0, 1.0).acos();
        for s3 in [1.0, -1.0] {
            let t3 = s3 * acos3 - psi;
            let (sn3, cs3) = t3.sin_cos();
            let wx = p.a2 * cs3 + p.c3 * sn3;
            let wz = p.c2 - p.a2 * sn3 + p.c3 * cs3;
            let t2 = rr.atan2(zz) - wx.atan2(wz);
            // Wrist: R = Rz(θ1)·Ry(θ2+θ3)·[Rz(θ4)·Ry(θ5)·Rz(θ6)]; the bracket is ZYZ Euler.
            let (sa, ca) = (t2 + t3).sin_cos();
            // R₀₃ᵀ = Ry(θ2+θ3)ᵀ·Rz(θ1)ᵀ.
            let r03t = Matrix3::new(
                ca * cs1,
                ca * sn1,
                -sa,
                -sn1,
                cs1,
                0.0,
                sa * cs1,
                sa * sn1,
                ca,
            );
            let m = mul3(&r03t, rot);
            let sb = m[(0, 2)].hypot(m[(1, 2)]);
            let seed_t4 = seed[3] + p.offsets[3];
            let seed_t6 = seed[5] + p.offsets[5];
            if sb < WRIST_SINGULAR {
                let (t4, t5, t6) = if m[(2, 2)] > 0.0 {
                    // θ5 = 0: only θ4 + θ6 is determined.
                    let sum = m[(1, 0)].atan2(m[(0, 0)]);
                    (seed_t4, 0.0, sum - seed_t4)
                } else {
                    // θ5 = π: only θ4 − θ6 is determined.
                    let diff = (-m[(0, 1)]).atan2(m[(1, 1)]);
                    (diff + seed_t6, PI, seed_t6)
                };
                out.push(to_vendor(p, [t1, t2, t3, t4, t5, t6]));
                continue;
            }
            let t5 = sb.atan2(m[(2, 2)]);
            let t4 = m[(1, 2)].atan2(m[(0, 2)]);
            let t6 = m[(2, 1)].atan2(-m[(2, 0)]);
            out.push(to_vendor(p, [t1, t2, t3, t4, t5, t6]));
            out.push(to_vendor(p, [t1, t2, t3, t4 + PI, -t5, t6 + PI]));
        }
    }
    if out.is_empty() {
        let nearest = spans.iter().copied().fold(f64::INFINITY, f64::min);
        let farthest = spans.iter().copied().fold(0.0, f64::max);
        return Err(if nearest > smax {
            Unreachable::OutOfReach {
                measured_from: "the axis of joint 2 (wrist centre)".to_string(),
                distance_m: nearest,
                reach_m: smax,
            }
        } else {
            Unreachable::TooClose {
                measured_from: "the axis of joint 2 (wrist centre)".to_string(),
                distance_m: farthest,
                min_m: smin,
            }
        });
    }
    Ok(out)
}

fn to_vendor(p: &SwParams, t: Branch) -> Branch {
    let mut v = t;
    for i in 0..6 {
        v[i] = t[i] - p.offsets[i];
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_and_ceil_match_the_library() {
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
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let random: Vec<f64> = (0..100_000).map(|_| rng.range(-1e6, 1e6)).collect();
        let small: Vec<f64> = (0..100_000).map(|_| rng.range(-3.0, 3.0)).collect();
        for x in special.into_iter().chain(random).chain(small) {
            assert_eq!(floor(x), x.floor(), "floor {x}");
            assert_eq!(ceil(x), x.ceil(), "ceil {x}");
        }
        assert!(floor(f64::NAN).is_nan() && ceil(f64::NAN).is_nan());
        assert_eq!(nearest_representative(f64::NAN, -3.0, 3.0, 0.0), None);
    }
}
