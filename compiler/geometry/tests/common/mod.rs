//! Independent reference models for the cross-checks: textbook standard-DH chains written
//! from the vendors' published parameters, with no code shared with the crate's URDF path
//! (own matrix products on plain 4×4 arrays, own angle mapping).

#![allow(dead_code)]

use std::f64::consts::{FRAC_PI_2, PI};

pub type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

/// Standard DH: Rz(θ)·Tz(d)·Tx(a)·Rx(α).
fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> M4 {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    [
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn rot_z(theta: f64) -> M4 {
    dh(theta, 0.0, 0.0, 0.0)
}

/// A DH chain: per joint (d, a, α, θ offset, sign), then a fixed tool transform.
pub struct DhRobot {
    pub rows: Vec<(f64, f64, f64, f64, f64)>,
    pub tool: M4,
}

impl DhRobot {
    pub fn fk(&self, q: &[f64]) -> M4 {
        let mut t: M4 = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        for (&(d, a, alpha, off, sign), &v) in self.rows.iter().zip(q) {
            t = mul(&t, &dh(sign * v + off, d, a, alpha));
        }
        mul(&t, &self.tool)
    }
}

const I4: M4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// A Universal Robots DH table as the vendor publishes it (`d1, a2, a3, d4, d5, d6`,
/// α = π/2, 0, 0, π/2, −π/2, 0); the flange is frame 6.
fn ur(d1: f64, a2: f64, a3: f64, d4: f64, d5: f64, d6: f64) -> DhRobot {
    DhRobot {
        rows: vec![
            (d1, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0, a2, 0.0, 0.0, 1.0),
            (0.0, a3, 0.0, 0.0, 1.0),
            (d4, 0.0, FRAC_PI_2, 0.0, 1.0),
            (d5, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (d6, 0.0, 0.0, 0.0, 1.0),
        ],
        tool: I4,
    }
}

/// An ABB arm from its data sheet's dimensions: axis 2 `d1` above the base and `a1`
/// forward of axis 1, lower arm `a2`, axis 4 `a3` above axis 3, upper arm `d4`, wrist
/// centre to flange `d6` (m), in ABB's joint conventions: DH θ2 = θ2(ABB) − 90°, and tool0
/// is DH frame 6 turned half a turn about its z.
fn abb(d1: f64, a1: f64, a2: f64, a3: f64, d4: f64, d6: f64) -> DhRobot {
    DhRobot {
        rows: vec![
            (d1, a1, -FRAC_PI_2, 0.0, 1.0),
            (0.0, a2, 0.0, -FRAC_PI_2, 1.0),
            (0.0, a3, -FRAC_PI_2, 0.0, 1.0),
            (d4, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (d6, 0.0, 0.0, 0.0, 1.0),
        ],
        tool: rot_z(PI),
    }
}

/// A KUKA LBR from its dimension drawing: base to A2, A2 to A4, A4 to A6, A6 to the flange
/// (m); flange = DH frame 7.
fn lbr(d_bs: f64, d_se: f64, d_ew: f64, d_wf: f64) -> DhRobot {
    DhRobot {
        rows: vec![
            (d_bs, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, FRAC_PI_2, 0.0, 1.0),
            (d_se, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (d_ew, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, FRAC_PI_2, 0.0, 1.0),
            (d_wf, 0.0, 0.0, 0.0, 1.0),
        ],
        tool: I4,
    }
}

/// The reference model of a shipped robot, typed from the vendor's published table or
/// dimensions (docs/robots.md names each source).
pub fn reference(name: &str) -> DhRobot {
    match name {
        // Universal Robots, "DH parameters for calculations of kinematics and dynamics".
        "ur3e" => ur(0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921),
        "ur5e" => ur(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
        "ur10e" => ur(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
        "ur16e" => ur(0.1807, -0.4784, -0.36, 0.17415, 0.11985, 0.11655),
        "ur20" => ur(0.2363, -0.862, -0.7287, 0.201, 0.1593, 0.1543),
        "ur30" => ur(0.2363, -0.637, -0.5037, 0.201, 0.1593, 0.1543),
        // ABB product specifications, main dimensions.
        "abb_irb120" => abb(0.29, 0.0, 0.27, 0.07, 0.302, 0.072),
        "abb_irb140" => abb(0.352, 0.07, 0.36, 0.0, 0.38, 0.065),
        "abb_irb1200" => abb(0.399, 0.0, 0.448, 0.042, 0.451, 0.082),
        "abb_irb1600" => abb(0.4865, 0.15, 0.7, 0.0, 0.6, 0.065),
        "abb_irb2600" => abb(0.445, 0.15, 0.7, 0.115, 0.795, 0.085),
        "abb_irb4600" => abb(0.495, 0.175, 0.9, 0.175, 0.96, 0.135),
        // KUKA LBR specifications, dimension drawings.
        "kuka_iiwa7" => lbr(0.34, 0.4, 0.4, 0.126),
        "kuka_iiwa14" => lbr(0.36, 0.42, 0.4, 0.126),
        // The LBR Med models: lbr-stack's chains from KUKA's CAD (docs/robots.md).
        "kuka_med7" => lbr(0.34, 0.4, 0.4, 0.126),
        "kuka_med14" => lbr(0.36, 0.42, 0.4, 0.126),
        other => panic!("no reference model for {other}"),
    }
}

/// Position error (m) and rotation error (rad) between a crate pose and a reference matrix.
pub fn pose_error(p: &robotc_geometry::Pose, m: &M4) -> (f64, f64) {
    let r = p.rotation.to_rotation_matrix();
    let t = p.translation.vector;
    let dp = ((t.x - m[0][3]).powi(2) + (t.y - m[1][3]).powi(2) + (t.z - m[2][3]).powi(2)).sqrt();
    // Angle of R_refᵀ·R from its trace.
    let mut tr = 0.0;
    for i in 0..3 {
        for k in 0..3 {
            tr += m[k][i] * r[(k, i)];
        }
    }
    let c = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0);
    // acos loses precision near 0; use the skew part's norm instead for small angles.
    let mut skew = [0.0; 3];
    let rt = |i: usize, j: usize| (0..3).map(|k| m[k][i] * r[(k, j)]).sum::<f64>();
    skew[0] = rt(2, 1) - rt(1, 2);
    skew[1] = rt(0, 2) - rt(2, 0);
    skew[2] = rt(1, 0) - rt(0, 1);
    let s = (skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2]).sqrt() / 2.0;
    (dp, s.atan2(c))
}

/// How many samples a statistical test uses: `default` in a normal (debug) run, or the
/// value of `ROBOTC_IK_SAMPLES` (the full 10 000-pose runs in release).
pub fn sample_count(default: usize) -> usize {
    std::env::var("ROBOTC_IK_SAMPLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
