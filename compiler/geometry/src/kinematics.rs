//! Forward kinematics, the geometric Jacobian and Yoshikawa's manipulability of any serial
//! chain read from URDF.

use crate::model::{JointKind, RobotModel};
use crate::pose::{axis_rotation, Pose};
use nalgebra::{Matrix3, Matrix6, Matrix6xX, Translation3, Vector3};
use std::fmt;

/// Why a kinematic query could not be answered.
#[derive(Debug, Clone, PartialEq)]
pub enum KinError {
    /// The joint vector has the wrong length.
    WrongJointCount {
        /// Joints of the robot.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    NonFinite {
        /// Index of the joint (0-based).
        joint: usize,
    },
}

impl fmt::Display for KinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinError::WrongJointCount { expected, got } => {
                write!(
                    f,
                    "the robot has {expected} joints, {got} values were given"
                )
            }
            KinError::NonFinite { joint } => {
                write!(f, "joint {} is not a finite number", joint + 1)
            }
        }
    }
}

impl std::error::Error for KinError {}

/// A rigid transform as a rotation matrix and a translation: the form the hot paths (IK
/// re-checks, the numeric solver, the Jacobian) compute forward kinematics in, because
/// composing it is plain 3×3 and 3-vector arithmetic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation.
    pub p: Vector3<f64>,
}

impl Frame {
    pub(crate) fn from_pose(pose: &Pose) -> Frame {
        Frame {
            r: *pose.rotation.to_rotation_matrix().matrix(),
            p: pose.translation.vector,
        }
    }

    /// Distance to `other`: (translation in m, rotation angle in rad). The angle is
    /// `atan2(|vee(M − Mᵀ)|, tr M − 1)` of `M = Rᵀ·R_other`, exact to rounding at every
    /// angle (unlike `acos` of the trace, which cannot resolve angles below ~1e-8 rad).
    pub(crate) fn distance(&self, other: &Frame) -> (f64, f64) {
        let dp = (other.p - self.p).norm();
        let m = self.r.transpose() * other.r;
        let vee = Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
        let da = vee.norm().atan2(m.trace() - 1.0);
        (dp, da)
    }
}

/// The partial products of the last query of [`RobotModel::fk_frame_shared`]:
/// `frames[k]` is the frame after joints `1..=k` of `q`, valid for `k ≤ valid`.
pub(crate) struct SharedFk {
    q: [f64; 6],
    frames: [Frame; 7],
    valid: usize,
}

impl SharedFk {
    pub(crate) fn new() -> SharedFk {
        let id = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        SharedFk {
            q: [0.0; 6],
            frames: [id; 7],
            valid: 0,
        }
    }
}

/// One joint of the chain folded for [`RobotModel::fk_frame`]: the joint origin's rotation
/// times the joint rotation is `a + sin θ·b + (1 − cos θ)·c` (Rodrigues' formula with the
/// origin multiplied in: `a = R_o`, `b = R_o·K`, `c = R_o·K²`, `K` the axis' cross-product
/// matrix), the origin's translation is `p`, and a prismatic joint slides along `axis`
/// (its axis in the joint frame).
#[derive(Debug, Clone)]
pub(crate) struct FoldedJoint {
    a: Matrix3<f64>,
    b: Matrix3<f64>,
    c: Matrix3<f64>,
    p: Vector3<f64>,
    axis: Vector3<f64>,
    prismatic: bool,
}

/// The chain folded once at load time (see [`FoldedJoint`]), and the flange offset.
#[derive(Debug, Clone)]
pub(crate) struct FoldedChain {
    joints: Vec<FoldedJoint>,
    flange: Frame,
}

impl FoldedChain {
    pub(crate) fn new(joints: &[crate::model::Joint], flange_offset: &Pose) -> FoldedChain {
        let joints = joints
            .iter()
            .map(|j| {
                let o = Frame::from_pose(&j.origin);
                let k = j.axis.into_inner().cross_matrix();
                FoldedJoint {
                    a: o.r,
                    b: o.r * k,
                    c: o.r * k * k,
                    p: o.p,
                    axis: j.axis.into_inner(),
                    prismatic: j.kind == JointKind::Prismatic,
                }
            })
            .collect();
        FoldedChain {
            joints,
            flange: Frame::from_pose(flange_offset),
        }
    }
}

impl FoldedJoint {
    /// Moves `t` (the parent body's frame) to this joint's frame, then through the joint:
    /// returns the joint frame before the motion (where its axis sits) and updates `t` to
    /// the child body's frame.
    #[inline]
    fn apply(&self, t: &mut Frame, v: f64) -> Frame {
        let at = Frame {
            r: mul3(&t.r, &self.a),
            p: t.p + mul3v(&t.r, &self.p),
        };
        if self.prismatic {
            t.p = at.p + mul3v(&at.r, &(self.axis * v));
            t.r = at.r;
        } else {
            // From the half angle, like the quaternion chain: 1 − cos θ = 2·sin²(θ/2) keeps
            // full relative precision for small angles.
            let (sh, ch) = sin_cos(0.5 * v);
            let s = 2.0 * sh * ch;
            let omc = 2.0 * sh * sh;
            let (a, b, c) = (&self.a, &self.b, &self.c);
            let local = Matrix3::new(
                a.m11 + s * b.m11 + omc * c.m11,
                a.m12 + s * b.m12 + omc * c.m12,
                a.m13 + s * b.m13 + omc * c.m13,
                a.m21 + s * b.m21 + omc * c.m21,
                a.m22 + s * b.m22 + omc * c.m22,
                a.m23 + s * b.m23 + omc * c.m23,
                a.m31 + s * b.m31 + omc * c.m31,
                a.m32 + s * b.m32 + omc * c.m32,
                a.m33 + s * b.m33 + omc * c.m33,
            );
            t.r = mul3(&t.r, &local);
            t.p = at.p;
        }
        at
    }
}

impl FoldedJoint {
    /// [`FoldedJoint::apply`] without the joint frame (what plain forward kinematics needs).
    #[inline]
    fn advance(&self, t: &mut Frame, v: f64) {
        t.p += mul3v(&t.r, &self.p);
        if self.prismatic {
            let r = mul3(&t.r, &self.a);
            t.p += mul3v(&r, &(self.axis * v));
            t.r = r;
        } else {
            let (sh, ch) = sin_cos(0.5 * v);
            let s = 2.0 * sh * ch;
            let omc = 2.0 * sh * sh;
            let (a, b, c) = (&self.a, &self.b, &self.c);
            let local = Matrix3::new(
                a.m11 + s * b.m11 + omc * c.m11,
                a.m12 + s * b.m12 + omc * c.m12,
                a.m13 + s * b.m13 + omc * c.m13,
                a.m21 + s * b.m21 + omc * c.m21,
                a.m22 + s * b.m22 + omc * c.m22,
                a.m23 + s * b.m23 + omc * c.m23,
                a.m31 + s * b.m31 + omc * c.m31,
                a.m32 + s * b.m32 + omc * c.m32,
                a.m33 + s * b.m33 + omc * c.m33,
            );
            t.r = mul3(&t.r, &local);
        }
    }
}

/// `a·b`, written out (nalgebra's generic product does not unroll as well here).
#[inline(always)]
pub(crate) fn mul3(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        a.m11 * b.m11 + a.m12 * b.m21 + a.m13 * b.m31,
        a.m11 * b.m12 + a.m12 * b.m22 + a.m13 * b.m32,
        a.m11 * b.m13 + a.m12 * b.m23 + a.m13 * b.m33,
        a.m21 * b.m11 + a.m22 * b.m21 + a.m23 * b.m31,
        a.m21 * b.m12 + a.m22 * b.m22 + a.m23 * b.m32,
        a.m21 * b.m13 + a.m22 * b.m23 + a.m23 * b.m33,
        a.m31 * b.m11 + a.m32 * b.m21 + a.m33 * b.m31,
        a.m31 * b.m12 + a.m32 * b.m22 + a.m33 * b.m32,
        a.m31 * b.m13 + a.m32 * b.m23 + a.m33 * b.m33,
    )
}

/// `a·v`, written out.
#[inline(always)]
pub(crate) fn mul3v(a: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a.m11 * v.x + a.m12 * v.y + a.m13 * v.z,
        a.m21 * v.x + a.m22 * v.y + a.m23 * v.z,
        a.m31 * v.x + a.m32 * v.y + a.m33 * v.z,
    )
}

impl RobotModel {
    /// Flange frame by forward kinematics of the folded chain: the same URDF chain as
    /// [`RobotModel::fk`], in matrix form (`q` must have `dof()` values).
    #[inline]
    pub(crate) fn fk_frame(&self, q: &[f64]) -> Frame {
        let mut t = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        for (j, &v) in self.folded.joints.iter().zip(q) {
            j.advance(&mut t, v);
        }
        let f = &self.folded.flange;
        Frame {
            r: mul3(&t.r, &f.r),
            p: t.p + mul3v(&t.r, &f.p),
        }
    }

    /// [`RobotModel::fk_frame`] of a 6-joint chain for a sequence of queries that share
    /// leading joint values (the branches of a closed-form solution share joint 1, the two
    /// wrist solutions of a spherical wrist joints 1–3): the partial products of the
    /// longest prefix equal (bit for bit) to the previous query's are reused. Exactly the
    /// same operations on the same inputs as `fk_frame`, so the result is bit-identical.
    pub(crate) fn fk_frame_shared(&self, q: &[f64; 6], cache: &mut SharedFk) -> Frame {
        if self.folded.joints.len() != 6 {
            return self.fk_frame(q);
        }
        let mut l = 0;
        while l < cache.valid && q[l].to_bits() == cache.q[l].to_bits() {
            l += 1;
        }
        let mut t = cache.frames[l];
        for (k, (joint, &v)) in self.folded.joints.iter().zip(q).enumerate().skip(l) {
            joint.advance(&mut t, v);
            cache.frames[k + 1] = t;
            cache.q[k] = v;
        }
        cache.valid = 6;
        let f = &self.folded.flange;
        Frame {
            r: mul3(&t.r, &f.r),
            p: t.p + mul3v(&t.r, &f.p),
        }
    }

    pub(crate) fn check_joints(&self, q: &[f64]) -> Result<(), KinError> {
        if q.len() != self.dof() {
            return Err(KinError::WrongJointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some(joint) = q.iter().position(|v| !v.is_finite()) {
            return Err(KinError::NonFinite { joint });
        }
        Ok(())
    }

    /// Pose of the flange in the base frame.
    pub fn fk(&self, q: &[f64]) -> Result<Pose, KinError> {
        self.check_joints(q)?;
        Ok(self.fk_unchecked(q))
    }

    /// [`RobotModel::fk`] without the length check: `q` must have `dof()` values.
    #[inline]
    pub(crate) fn fk_unchecked(&self, q: &[f64]) -> Pose {
        let mut t = Pose::identity();
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.origin;
            apply_joint(&mut t, j.kind, &j.axis, v);
        }
        t * self.flange_offset
    }

    /// Poses of every body in the base frame: `[base, body moved by joint 1, …]`, then the
    /// flange last (`dof() + 2` poses).
    pub fn body_poses(&self, q: &[f64]) -> Result<Vec<Pose>, KinError> {
        self.check_joints(q)?;
        let mut out = Vec::with_capacity(self.dof() + 2);
        self.body_poses_into(q, &mut out);
        Ok(out)
    }

    pub(crate) fn body_poses_into(&self, q: &[f64], out: &mut Vec<Pose>) {
        out.clear();
        let mut t = Pose::identity();
        out.push(t);
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.origin;
            apply_joint(&mut t, j.kind, &j.axis, v);
            out.push(t);
        }
        out.push(t * self.flange_offset);
    }

    /// The geometric Jacobian at `q`: 6 × n, rows `[v; ω]` of the flange origin in the base
    /// frame (m/s and rad/s per rad/s of joint speed).
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinError> {
        self.check_joints(q)?;
        let mut j = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut j);
        Ok(j)
    }

    /// Fills `jac` (6 × n) and returns the flange frame, with one pass over the folded chain.
    pub(crate) fn jacobian_into(&self, q: &[f64], jac: &mut Matrix6xX<f64>) -> Frame {
        let mut t = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        // First pass: store each joint's axis point and direction in the Jacobian's columns
        // (they are overwritten in the second pass, once the flange position is known).
        for (i, (j, &v)) in self.folded.joints.iter().zip(q).enumerate() {
            let at = j.apply(&mut t, v);
            let a = mul3v(&at.r, &j.axis);
            jac[(0, i)] = at.p.x;
            jac[(1, i)] = at.p.y;
            jac[(2, i)] = at.p.z;
            jac[(3, i)] = a.x;
            jac[(4, i)] = a.y;
            jac[(5, i)] = a.z;
        }
        let f = &self.folded.flange;
        let flange = Frame {
            r: mul3(&t.r, &f.r),
            p: t.p + mul3v(&t.r, &f.p),
        };
        let pe = flange.p;
        for (i, j) in self.folded.joints.iter().enumerate() {
            let p = Vector3::new(jac[(0, i)], jac[(1, i)], jac[(2, i)]);
            let a = Vector3::new(jac[(3, i)], jac[(4, i)], jac[(5, i)]);
            if j.prismatic {
                jac[(0, i)] = a.x;
                jac[(1, i)] = a.y;
                jac[(2, i)] = a.z;
                jac[(3, i)] = 0.0;
                jac[(4, i)] = 0.0;
                jac[(5, i)] = 0.0;
            } else {
                let lin = a.cross(&(pe - p));
                jac[(0, i)] = lin.x;
                jac[(1, i)] = lin.y;
                jac[(2, i)] = lin.z;
            }
        }
        flange
    }

    /// Yoshikawa's manipulability `sqrt(det(J·Jᵀ))` at `q` (0 at a singularity). The rows mix
    /// metres and radians, so the value is only comparable between configurations of the
    /// same robot; each model's metadata gives its own singularity threshold.
    pub fn manipulability(&self, q: &[f64]) -> Result<f64, KinError> {
        let j = self.jacobian(q)?;
        Ok(manipulability_of(&j))
    }
}

/// Yoshikawa's measure of a 6 × n Jacobian.
pub(crate) fn manipulability_of(j: &Matrix6xX<f64>) -> f64 {
    let jjt: Matrix6<f64> = j * j.transpose();
    jjt.determinant().max(0.0).sqrt()
}

#[inline]
fn apply_joint(t: &mut Pose, kind: JointKind, axis: &nalgebra::Unit<Vector3<f64>>, v: f64) {
    match kind {
        JointKind::Revolute => t.rotation *= axis_rotation(axis, v),
        JointKind::Prismatic => *t *= Translation3::from(axis.into_inner() * v),
    }
}

/// `x.sin_cos()` for the folded chain: the kernels of musl's `__sin`/`__cos` (FreeBSD msun,
/// Sun Microsystems 1993, freely usable) after a Cody–Waite reduction by π/2 — about a
/// quarter of the instructions of glibc's `sincos`, within 2 ulp of 1 (the absolute error
/// is what forward kinematics sees). Beyond `|x| < 2¹⁰` it defers to the standard library.
// The constants are musl's, digit for digit (they round to the intended f64).
#[allow(clippy::excessive_precision)]
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    // π/2 = PIO2_1 + PIO2_1T: PIO2_1 has 33 significant bits, so n·PIO2_1 is exact for
    // |n| < 2²⁰.
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    if x.is_nan() || x.abs() >= 1024.0 {
        return x.sin_cos();
    }
    let n = (x * std::f64::consts::FRAC_2_PI).round();
    let r = x - n * PIO2_1;
    let w = n * PIO2_1T;
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin(x + y) for |x| ≤ π/4, y the tail of x (musl `__sin`).
// The constants are musl's, digit for digit (they round to the intended f64).
#[allow(clippy::excessive_precision)]
#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x| ≤ π/4, y the tail of x (musl `__cos`).
// The constants are musl's, digit for digit (they round to the intended f64).
#[allow(clippy::excessive_precision)]
#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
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
}
