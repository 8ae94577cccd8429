//! The ortho-parallel family with a spherical wrist (OPW): industrial 6R arms whose axis 1
//! is vertical, axes 2 and 3 parallel and orthogonal to it, and axes 4–6 meeting in the
//! wrist centre (the ABB arms, KUKA KR, Fanuc, …), in the parametrisation of Brandstötter,
//! Angerer and Hofbaur, "An analytical solution of the inverse kinematics problem of
//! industrial serial manipulators with an ortho-parallel basis and a spherical wrist"
//! (2014): shoulder offset `a1`, elbow offset `a2`, lateral offset `b`, the height of axis 2
//! `c1`, the lower arm `c2`, the upper arm to the wrist centre `c3`, and the wrist centre to
//! the flange `c4`. The solver's angles have the arm straight up at zero; vendor joint `i`
//! is `θ_solver = signs[i]·θ_vendor + offsets_rad[i]`. Up to 8 branches: two joint-1
//! branches (facing the wrist centre or reaching over backwards), two elbows, two wrists.

use super::closed::{acos_clamped, atan2, rot_y, rot_z, solve_branches, zyz_angles};
use super::closed::{wanted, Branch, Branches, Family};
use super::{IkOptions, IkOutcome, Unreachable};
use crate::kinematics::{mul3, mul3v, Frame};
use crate::pose::Pose;
use crate::robot_model::{RobotModel, SolverSpec};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The parameters of an OPW arm (m, rad).
#[derive(Debug, Clone, Copy)]
pub(crate) struct OpwParams {
    pub(crate) a1: f64,
    pub(crate) a2: f64,
    pub(crate) b: f64,
    pub(crate) c1: f64,
    pub(crate) c2: f64,
    pub(crate) c3: f64,
    pub(crate) c4: f64,
    pub(crate) offsets: [f64; 6],
    pub(crate) signs: [f64; 6],
}

impl OpwParams {
    pub(crate) fn of(spec: &SolverSpec) -> Option<OpwParams> {
        match *spec {
            SolverSpec::Opw {
                a1,
                a2,
                b,
                c1,
                c2,
                c3,
                c4,
                offsets_rad,
                signs,
            } => {
                let p = OpwParams {
                    a1,
                    a2,
                    b,
                    c1,
                    c2,
                    c3,
                    c4,
                    offsets: offsets_rad,
                    signs,
                };
                let finite = [a1, a2, b, c1, c2, c3, c4]
                    .iter()
                    .chain(&offsets_rad)
                    .all(|v| v.is_finite());
                let signs_ok = signs.iter().all(|s| *s == 1.0 || *s == -1.0);
                (finite && signs_ok && c2 > 0.0 && libm::hypot(c3, a2) > 0.0).then_some(p)
            }
            _ => None,
        }
    }

    /// The solver's angle of vendor joint `i` at `v`.
    pub(crate) fn solver_angle(&self, i: usize, v: f64) -> f64 {
        self.signs[i] * v + self.offsets[i]
    }

    fn vendor_angle(&self, i: usize, t: f64) -> f64 {
        self.signs[i] * (t - self.offsets[i])
    }
}

/// Forward kinematics in the OPW parameters, vendor angles in (the load-time check).
pub(crate) fn fk(p: &OpwParams, q: &[f64]) -> Option<Frame> {
    if q.len() != 6 {
        return None;
    }
    let t: [f64; 6] = std::array::from_fn(|i| p.solver_angle(i, q[i]));
    let t23 = t[1] + t[2];
    let (s2, c2) = libm::sincos(t[1]);
    let (s23, c23) = libm::sincos(t23);
    let r = p.a1 + p.c2 * s2 + p.a2 * c23 + p.c3 * s23;
    let z = p.c1 + p.c2 * c2 - p.a2 * s23 + p.c3 * c23;
    let r01 = rot_z(t[0]);
    let r0c = mul3(&r01, &rot_y(t23));
    let rot = mul3(&r0c, &super::closed::rot_zyz(t[3], t[4], t[5]));
    let wrist = mul3v(&r01, &Vector3::new(r, p.b, z));
    Some(Frame {
        p: wrist + rot.column(2) * p.c4,
        r: rot,
    })
}

impl Family for OpwParams {
    fn angle(&self, i: usize, v: f64) -> f64 {
        self.solver_angle(i, v)
    }

    /// [`fk`] from the sines and cosines of the solver's angles.
    fn flange(&self, sc: &[(f64, f64); 7]) -> Frame {
        let [(s1, c1), (s2, c2), (s3, c3), (s4, c4), (s5, c5), (s6, c6)] =
            [sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]];
        let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
        let r = self.a1 + self.c2 * s2 + self.a2 * c23 + self.c3 * s23;
        let z = self.c1 + self.c2 * c2 - self.a2 * s23 + self.c3 * c23;
        // R = Rz(θ1)·Ry(θ2 + θ3)·Rz(θ4)·Ry(θ5)·Rz(θ6), the wrist's part first.
        let wrist = nalgebra::Matrix3::new(
            c4 * c5 * c6 - s4 * s6,
            -c4 * c5 * s6 - s4 * c6,
            c4 * s5,
            s4 * c5 * c6 + c4 * s6,
            -s4 * c5 * s6 + c4 * c6,
            s4 * s5,
            -s5 * c6,
            s5 * s6,
            c5,
        );
        let arm = arm_rotation((s1, c1), (s23, c23));
        let rot = mul3(&arm, &wrist);
        let centre = Vector3::new(c1 * r - s1 * self.b, s1 * r + c1 * self.b, z);
        Frame {
            p: centre + rot.column(2) * self.c4,
            r: rot,
        }
    }
}

pub(super) fn solve(model: &RobotModel, target: &Pose, opts: &IkOptions) -> IkOutcome {
    let Some(p) = OpwParams::of(&model.info.solver) else {
        return model.ik_numeric(target, opts);
    };
    solve_branches(&p, model, target, opts, |t, seed, only, out| {
        branches(&p, t, seed, only, out)
    })
}

/// All geometric branches (up to 8) in the vendor's angles, or a proof that none exists;
/// with `only`, the branch of that key alone (and no proof). A branch's key: bit 2 joint 1
/// (set when turned half a revolution, reaching over backwards), bit 1 the arm (set for the
/// second elbow solution), bit 0 the wrist (set for the twin with θ5 < 0).
pub(super) fn branches(
    p: &OpwParams,
    t: &Frame,
    seed: &[f64; 7],
    only: Option<u8>,
    out: &mut Branches,
) -> Result<(), Unreachable> {
    // The wrist centre, c4 behind the flange along its z axis.
    let c = t.p - t.r.column(2) * p.c4;
    let rho2 = c.x * c.x + c.y * c.y - p.b * p.b;
    if rho2 < 0.0 {
        return Err(Unreachable::TooClose {
            measured_from: "the axis of joint 1 (wrist centre)".to_string(),
            distance_m: libm::hypot(c.x, c.y),
            min_m: p.b.abs(),
        });
    }
    // The wrist centre in the arm plane: forward of axis 2 and above it, for each joint-1
    // branch (facing it, or turned half a revolution and reaching over backwards).
    let nx1 = rho2.sqrt() - p.a1;
    let tmp1 = atan2(c.y, c.x);
    let tmp2 = atan2(p.b, nx1 + p.a1);
    let height = c.z - p.c1;
    let kappa2 = p.a2 * p.a2 + p.c3 * p.c3;
    let kappa = kappa2.sqrt();
    let psi3 = atan2(p.a2, p.c3);
    let seed_t4 = p.solver_angle(3, seed[3]);
    let mut nearest: Option<(f64, f64)> = None;
    for (t1, forward, k1) in [
        (tmp1 - tmp2, nx1, 0),
        (tmp1 + tmp2 - PI, -(nx1 + 2.0 * p.a1), 4),
    ] {
        if !wanted(only, k1, 4) {
            continue;
        }
        // The distance from axis 2 to the wrist centre, and its direction from vertical.
        let s2 = libm::hypot(forward, height);
        let Some(elbow) = acos_clamped((s2 * s2 + p.c2 * p.c2 - kappa2) / (2.0 * s2 * p.c2), 1e-12)
        else {
            let miss = (s2 - (p.c2 + kappa)).max((p.c2 - kappa).abs() - s2);
            if nearest.is_none_or(|(m, _)| miss < m) {
                nearest = Some((miss, s2));
            }
            continue;
        };
        let lean = atan2(forward, height);
        let inner = acos_clamped(
            (s2 * s2 - p.c2 * p.c2 - kappa2) / (2.0 * p.c2 * kappa),
            1e-12,
        )
        .unwrap_or(if s2 >= p.c2 { 0.0 } else { PI });
        let arms: &[(f64, f64, u8)] = if elbow == 0.0 {
            &[(1.0, 1.0, 0)]
        } else {
            &[(-1.0, 1.0, 0), (1.0, -1.0, 2)]
        };
        let sc1 = libm::sincos(t1);
        let (s1, c1) = sc1;
        for &(e2, e3, k2) in arms {
            if !wanted(only, k1 | k2, 6) {
                continue;
            }
            let t2 = e2 * elbow + lean;
            let t3 = e3 * inner - psi3;
            // The wrist: R_c⁻¹·R = Rz(θ4)·Ry(θ5)·Rz(θ6), R_c = Rz(θ1)·Ry(θ2 + θ3).
            let (s23, c23) = libm::sincos(t2 + t3);
            let rc = arm_rotation((s1, c1), (s23, c23));
            let m = mul3(&rc.transpose(), &t.r);
            let first = out.len();
            for (k, [t4, t5, t6]) in zyz_angles(&m, seed_t4).into_iter().enumerate() {
                let key = k1 | k2 | k as u8;
                if !wanted(only, key, 7) {
                    continue;
                }
                let s = [t1, t2, t3, t4, t5, t6];
                let mut b = [0.0; 7];
                for i in 0..6 {
                    b[i] = p.vendor_angle(i, s[i]);
                }
                // The twin of the first, when that one was computed.
                let twin = (out.len() > first).then_some(first);
                out.push(Branch::new(key, b).knows(0, t1, sc1).twin_of(twin));
            }
        }
    }
    if let (true, Some((_, dist))) = (out.is_empty(), nearest) {
        let from = "the axis of joint 2 (wrist centre)".to_string();
        return Err(if dist < (p.c2 - kappa).abs() {
            Unreachable::TooClose {
                measured_from: from,
                distance_m: dist,
                min_m: (p.c2 - kappa).abs(),
            }
        } else {
            Unreachable::OutOfReach {
                measured_from: from,
                distance_m: dist,
                reach_m: p.c2 + kappa,
            }
        });
    }
    Ok(())
}

/// `Rz(θ1)·Ry(θ2 + θ3)`, the arm's rotation up to the wrist, from the sines and cosines of
/// `θ1` and `θ2 + θ3` (the forward kinematics and the wrist's z-y-z split share it).
#[inline]
fn arm_rotation((s1, c1): (f64, f64), (s23, c23): (f64, f64)) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(
        c1 * c23,
        -s1,
        c1 * s23,
        s1 * c23,
        c1,
        s1 * s23,
        -s23,
        0.0,
        c23,
    )
}
