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

/// Universal Robots' published UR5e DH table; the flange is frame 6.
pub fn ur5e() -> DhRobot {
    DhRobot {
        rows: vec![
            (0.1625, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0, -0.425, 0.0, 0.0, 1.0),
            (0.0, -0.3922, 0.0, 0.0, 1.0),
            (0.1333, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0997, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.0996, 0.0, 0.0, 0.0, 1.0),
        ],
        tool: I4,
    }
}

/// ABB IRB 140 from d1 352, a1 70, a2 360, d4 380, d6 65 mm, in ABB's joint conventions:
/// DH θ2 = θ2(ABB) − 90°, and tool0 is DH frame 6 turned half a turn about its z.
pub fn irb140() -> DhRobot {
    DhRobot {
        rows: vec![
            (0.352, 0.070, -FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.360, 0.0, -FRAC_PI_2, 1.0),
            (0.0, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.380, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.065, 0.0, 0.0, 0.0, 1.0),
        ],
        tool: rot_z(PI),
    }
}

/// KUKA LBR iiwa 14 R820 from 360 / 420 / 400 / 126 mm; flange = DH frame 7.
pub fn iiwa14() -> DhRobot {
    DhRobot {
        rows: vec![
            (0.36, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.42, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.4, 0.0, -FRAC_PI_2, 0.0, 1.0),
            (0.0, 0.0, FRAC_PI_2, 0.0, 1.0),
            (0.126, 0.0, 0.0, 0.0, 1.0),
        ],
        tool: I4,
    }
}

pub fn reference(name: &str) -> DhRobot {
    match name {
        "ur5e" => ur5e(),
        "abb_irb140" => irb140(),
        "kuka_iiwa14" => iiwa14(),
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
