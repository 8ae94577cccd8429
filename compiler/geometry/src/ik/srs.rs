//! The 7R S-R-S family (the KUKA LBR iiwa and LBR Med): a spherical shoulder (axes 1–3
//! meeting at the shoulder point), an elbow (axis 4) and a spherical wrist (axes 5–7), in
//! z-y-z-y-z-y-z form: at zero the arm stands straight up, and the solver's angle of joint
//! `i` is `signs[i]·θ_vendor`. Link lengths: base to shoulder `d_bs`, shoulder to elbow
//! `d_se`, elbow to wrist `d_ew`, wrist to flange `d_wf`.
//!
//! The redundancy is the arm angle ψ: the rotation of the shoulder–elbow–wrist plane about
//! the shoulder–wrist line, measured from the reference plane of the same elbow angle with
//! joint 3 at zero (Shimizu et al., "Analytical inverse kinematic computation for 7-DOF
//! redundant manipulators with joint limits and its application to redundancy
//! resolution", 2008). At a given ψ the arm is a 6R problem with 8 branches (two shoulders,
//! two elbows, two wrists) in closed form.

use super::closed::{acos_clamped, atan2, finish, rot_y, rot_z, seed_array, zyz_angles};
use super::closed::{no_proof, wanted, Branch, Branches, Family};
use super::{IkOptions, IkOutcome, Unreachable};
use crate::kinematics::{mul3, mul3v, Frame};
use crate::pose::Pose;
use crate::robot_model::{RobotModel, SolverSpec};
use nalgebra::{Matrix3, Vector3};

/// The parameters of an S-R-S arm (m).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SrsParams {
    d_bs: f64,
    d_se: f64,
    d_ew: f64,
    d_wf: f64,
    signs: [f64; 7],
}

impl SrsParams {
    pub(crate) fn of(spec: &SolverSpec) -> Option<SrsParams> {
        match *spec {
            SolverSpec::Srs {
                d_bs,
                d_se,
                d_ew,
                d_wf,
                signs,
            } => {
                let finite = [d_bs, d_se, d_ew, d_wf].iter().all(|v| v.is_finite());
                let signs_ok = signs.iter().all(|s| *s == 1.0 || *s == -1.0);
                (finite && signs_ok && d_se > 0.0 && d_ew > 0.0).then_some(SrsParams {
                    d_bs,
                    d_se,
                    d_ew,
                    d_wf,
                    signs,
                })
            }
            _ => None,
        }
    }
}

/// The arm angle grid searched when the seed's arm angle has no solution within limits.
const ARM_ANGLE_STEP: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// The shoulder point.
fn shoulder(p: &SrsParams) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, p.d_bs)
}

/// Forward kinematics in the solver's parameters, vendor angles in (the load-time check).
pub(crate) fn fk(p: &SrsParams, q: &[f64]) -> Option<Frame> {
    if q.len() != 7 {
        return None;
    }
    let t: [f64; 7] = std::array::from_fn(|i| p.signs[i] * q[i]);
    let mut r = Matrix3::identity();
    let mut x = shoulder(p);
    let lengths = [0.0, p.d_se, 0.0, p.d_ew, 0.0, p.d_wf, 0.0];
    for i in 0..7 {
        r = mul3(&r, &if i % 2 == 0 { rot_z(t[i]) } else { rot_y(t[i]) });
        // The links run along z after axes 2, 4 and 6 (to the elbow, wrist and flange).
        x += r.column(2) * lengths[i];
    }
    Some(Frame { r, p: x })
}

impl Family for SrsParams {
    fn angle(&self, i: usize, v: f64) -> f64 {
        self.signs[i] * v
    }

    /// [`fk`] from the sines and cosines of the solver's angles.
    fn flange(&self, sc: &[(f64, f64); 7]) -> Frame {
        // A rotation about z or y mixes two columns of the frame: the columns x, y, z.
        let mut col = [Vector3::x(), Vector3::y(), Vector3::z()];
        let mut x = shoulder(self);
        let lengths = [0.0, self.d_se, 0.0, self.d_ew, 0.0, self.d_wf, 0.0];
        for (i, &(s, c)) in sc.iter().enumerate() {
            // R·Rz: x' = c·x + s·y, y' = c·y − s·x; R·Ry: z' = c·z + s·x, x' = c·x − s·z.
            let (a, b) = if i % 2 == 0 { (0, 1) } else { (2, 0) };
            let (u, v) = (col[a], col[b]);
            col[a] = u * c + v * s;
            col[b] = v * c - u * s;
            x += col[2] * lengths[i];
        }
        Frame {
            r: Matrix3::from_columns(&col),
            p: x,
        }
    }
}

/// The shoulder's rotation with joint 3 at zero (the reference plane) that puts the wrist at
/// `v` from the shoulder for the elbow angle `t4`.
fn reference_shoulder(p: &SrsParams, v: &Vector3<f64>, t4: f64) -> Matrix3<f64> {
    let (s4, c4) = libm::sincos(t4);
    let alpha = atan2(p.d_ew * s4, p.d_se + p.d_ew * c4);
    let horizontal = libm::hypot(v.x, v.y);
    let t1 = if horizontal < 1e-12 {
        0.0
    } else {
        atan2(v.y, v.x)
    };
    let t2 = atan2(horizontal, v.z) - alpha;
    mul3(&rot_z(t1), &rot_y(t2))
}

/// The rotation by `psi` about the unit vector `u` (Rodrigues).
fn about(u: &Vector3<f64>, psi: f64) -> Matrix3<f64> {
    let (s, c) = libm::sincos(psi);
    let k = u.cross_matrix();
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// The arm angle of a configuration (vendor angles), see the module docs.
pub(super) fn arm_angle(model: &RobotModel, q: &[f64]) -> Option<f64> {
    let p = SrsParams::of(&model.info.solver)?;
    if q.len() != 7 || q.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let t: [f64; 7] = std::array::from_fn(|i| p.signs[i] * q[i]);
    let r03 = super::closed::rot_zyz(t[0], t[1], t[2]);
    let elbow =
        Vector3::new(0.0, 0.0, p.d_se) + mul3v(&rot_y(t[3]), &Vector3::new(0.0, 0.0, p.d_ew));
    let v = mul3v(&r03, &elbow);
    let u = v.try_normalize(1e-12)?;
    let m = mul3(&r03, &reference_shoulder(&p, &v, t[3]).transpose());
    let vee = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    );
    Some(atan2(u.dot(&vee), m.trace() - 1.0))
}

pub(super) fn solve(model: &RobotModel, target: &Pose, opts: &IkOptions) -> IkOutcome {
    let Some(p) = SrsParams::of(&model.info.solver) else {
        return model.ik_numeric(target, opts);
    };
    let seed = seed_array(model, opts);
    let frame = Frame::from_pose(target);
    let psi0 = opts
        .arm_angle
        .or_else(|| arm_angle(model, &seed[..7]))
        .unwrap_or(0.0);
    // One branch asked for (a linear move's next sample) is asked at the seed's arm angle
    // alone: the caller asks again without the key when that fails.
    let steps: u32 = if opts.arm_angle.is_some() || opts.branch_key.is_some() {
        0
    } else {
        90
    };
    let mut b = Branches::new();
    for k in 0..=2 * steps {
        // ψ0, ψ0 + 2°, ψ0 − 2°, ψ0 + 4°, …
        let n = k.div_ceil(2) as f64;
        let psi = psi0 + if k % 2 == 1 { n } else { -n } * ARM_ANGLE_STEP;
        b.clear();
        if let Err(reason) = branches(&p, &frame, &seed, psi, opts.branch_key, &mut b) {
            return IkOutcome::Unreachable { reason };
        }
        if let out @ IkOutcome::Solved { .. } =
            finish(&p, model, target, &frame, opts, &seed, &b, Some(psi))
        {
            return out;
        }
    }
    // No arm angle tried has a solution within limits: not a proof (the search samples ψ).
    if opts.arm_angle.is_some() || opts.branch_key.is_some() {
        return no_proof();
    }
    model.ik_numeric(target, opts)
}

/// The geometric branches at arm angle `psi` (up to 8) in the vendor's angles, or a proof
/// that the wrist centre is out of the arm's reach (whatever the arm angle); with `only`,
/// the branch of that key alone. A branch's key: bit 2 the elbow (set for θ4 < 0), bit 1 the
/// shoulder (set for its z-y-z twin, θ2 < 0), bit 0 the wrist (set for its twin, θ6 < 0).
pub(super) fn branches(
    p: &SrsParams,
    t: &Frame,
    seed: &[f64; 7],
    psi: f64,
    only: Option<u8>,
    out: &mut Branches,
) -> Result<(), Unreachable> {
    let s = shoulder(p);
    let w = t.p - t.r.column(2) * p.d_wf;
    let v = w - s;
    let l = v.norm();
    let c4 = (l * l - p.d_se * p.d_se - p.d_ew * p.d_ew) / (2.0 * p.d_se * p.d_ew);
    let measured_from = "the shoulder (the intersection of axes 1 and 2)".to_string();
    let Some(t4a) = acos_clamped(c4, 1e-12) else {
        return Err(if c4 > 0.0 {
            Unreachable::OutOfReach {
                measured_from,
                distance_m: l,
                reach_m: p.d_se + p.d_ew,
            }
        } else {
            Unreachable::TooClose {
                measured_from,
                distance_m: l,
                min_m: (p.d_se - p.d_ew).abs(),
            }
        });
    };
    let u = v / l;
    let rot = about(&u, psi);
    let seed_s: [f64; 7] = std::array::from_fn(|i| p.signs[i] * seed[i]);
    let elbows: &[(f64, u8)] = if t4a == 0.0 {
        &[(1.0, 0)]
    } else {
        &[(1.0, 0), (-1.0, 4)]
    };
    for &(e, k4) in elbows {
        if !wanted(only, k4, 4) {
            continue;
        }
        let t4 = e * t4a;
        let r03 = mul3(&rot, &reference_shoulder(p, &v, t4));
        let r04 = mul3(&r03, &rot_y(t4));
        let r47 = mul3(&r04.transpose(), &t.r);
        // Every branch of this elbow is a twin of the first (the same shoulder and wrist
        // rotations), so they share its re-check.
        let first = out.len();
        let wrists = zyz_angles(&r47, seed_s[4]);
        for (ks, [t1, t2, t3]) in zyz_angles(&r03, seed_s[0]).into_iter().enumerate() {
            for (kw, &[t5, t6, t7]) in wrists.iter().enumerate() {
                let key = k4 | (ks as u8) << 1 | kw as u8;
                if !wanted(only, key, 7) {
                    continue;
                }
                let sol = [t1, t2, t3, t4, t5, t6, t7];
                let twin = (out.len() > first).then_some(first);
                out.push(
                    Branch::new(key, std::array::from_fn(|i| p.signs[i] * sol[i])).twin_of(twin),
                );
            }
        }
    }
    Ok(())
}
