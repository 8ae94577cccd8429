//! Forward kinematics, the geometric Jacobian and Yoshikawa's manipulability of any serial
//! chain read from URDF.
//!
//! One implementation: the chain folded once at load ([`FoldedChain`]) computes every flange
//! and body frame — the IK re-checks, the numeric solver's Jacobian, the path checks, the
//! collision queries and the poses the IR records. Its trigonometry is the `libm` crate's
//! (portable, the same bits on every platform), and no fused multiply-add is used.

use crate::pose::Pose;
use crate::robot_model::{JointKind, RobotModel};
use nalgebra::{Matrix3, Matrix6, Matrix6xX, Rotation3, Translation3, UnitQuaternion, Vector3};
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

/// A rigid transform as a rotation matrix and a translation: the form forward kinematics is
/// computed in, because composing it is plain 3×3 and 3-vector arithmetic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation.
    pub p: Vector3<f64>,
}

impl Frame {
    pub(crate) const IDENTITY: Frame = Frame {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        p: Vector3::new(0.0, 0.0, 0.0),
    };

    pub(crate) fn from_pose(pose: &Pose) -> Frame {
        Frame {
            r: *pose.rotation.to_rotation_matrix().matrix(),
            p: pose.translation.vector,
        }
    }

    /// The same transform as a [`Pose`] (the rotation as a unit quaternion).
    pub(crate) fn to_pose(self) -> Pose {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r));
        Pose::from_parts(Translation3::from(self.p), q)
    }

    /// `self · other`.
    #[inline]
    pub(crate) fn then(&self, other: &Frame) -> Frame {
        Frame {
            r: mul3(&self.r, &other.r),
            p: self.p + mul3v(&self.r, &other.p),
        }
    }

    /// The inverse transform.
    #[inline]
    pub(crate) fn inverse(&self) -> Frame {
        let rt = self.r.transpose();
        Frame {
            r: rt,
            p: -mul3v(&rt, &self.p),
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
        let da = libm::atan2(vee.norm(), m.trace() - 1.0);
        (dp, da)
    }

    /// Whether `other` is within `dp` metres and `da` radians of `self`
    /// (by [`Frame::distance`]).
    #[inline]
    pub(crate) fn within(&self, other: &Frame, dp: f64, da: f64) -> bool {
        let (p, a) = self.distance(other);
        p <= dp && a <= da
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
    pub(crate) fn new(
        joints_in: &[crate::robot_model::Joint],
        flange_offset: &Pose,
    ) -> FoldedChain {
        let joints = joints_in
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
    /// The joint's rotation (origin rotation times the motion) at `v`.
    #[inline]
    fn local(&self, v: f64) -> Matrix3<f64> {
        if self.prismatic {
            return self.a;
        }
        // From the half angle: 1 − cos θ = 2·sin²(θ/2) keeps full relative precision for
        // small angles.
        let (sh, ch) = libm::sincos(0.5 * v);
        let s = 2.0 * sh * ch;
        let omc = 2.0 * sh * sh;
        self.a + self.b * s + self.c * omc
    }

    /// Moves `t` (the parent body's frame) through this joint at `v` to the child body's
    /// frame; returns the joint frame before the motion (where its axis sits).
    #[inline]
    fn advance(&self, t: &mut Frame, v: f64) -> Vector3<f64> {
        t.p += mul3v(&t.r, &self.p);
        let at = t.p;
        let r = mul3(&t.r, &self.local(v));
        if self.prismatic {
            t.p += mul3v(&r, &(self.axis * v));
        }
        t.r = r;
        at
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
    /// Flange frame by forward kinematics of the folded chain (`q` must have `dof()`
    /// values).
    #[inline]
    pub(crate) fn fk_frame(&self, q: &[f64]) -> Frame {
        let mut t = Frame::IDENTITY;
        for (j, &v) in self.folded.joints.iter().zip(q) {
            j.advance(&mut t, v);
        }
        t.then(&self.folded.flange)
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
        self.fk_frame(q).to_pose()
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
        let mut t = Frame::IDENTITY;
        out.push(Pose::identity());
        for (j, &v) in self.folded.joints.iter().zip(q) {
            j.advance(&mut t, v);
            out.push(t.to_pose());
        }
        out.push(t.then(&self.folded.flange).to_pose());
    }

    /// The geometric Jacobian at `q`: 6 × n, rows `[v; ω]` of the flange origin in the base
    /// frame (m/s and rad/s per rad/s of joint speed).
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinError> {
        self.check_joints(q)?;
        let mut j = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut j);
        Ok(j)
    }

    /// Fills `jac` (6 × n) and returns the flange frame (the frame [`RobotModel::fk_frame`]
    /// gives, bit for bit), with one pass over the folded chain.
    pub(crate) fn jacobian_into(&self, q: &[f64], jac: &mut Matrix6xX<f64>) -> Frame {
        self.jacobian_pass(q, jac, None)
    }

    /// [`RobotModel::jacobian_into`] that also appends the body poses
    /// [`RobotModel::body_poses_into`] gives (`dof() + 2` of them, bit for bit) to `bodies`,
    /// from the same pass over the chain.
    pub(crate) fn jacobian_and_bodies_into(
        &self,
        q: &[f64],
        jac: &mut Matrix6xX<f64>,
        bodies: &mut Vec<Pose>,
    ) -> Frame {
        self.jacobian_pass(q, jac, Some(bodies))
    }

    #[inline(always)]
    fn jacobian_pass(
        &self,
        q: &[f64],
        jac: &mut Matrix6xX<f64>,
        mut bodies: Option<&mut Vec<Pose>>,
    ) -> Frame {
        let mut t = Frame::IDENTITY;
        if let Some(out) = bodies.as_deref_mut() {
            out.push(Pose::identity());
        }
        // First pass: store each joint's axis point and direction in the Jacobian's columns
        // (they are overwritten in the second pass, once the flange position is known).
        for (i, (j, &v)) in self.folded.joints.iter().zip(q).enumerate() {
            let r_before = mul3(&t.r, &j.a);
            let at = j.advance(&mut t, v);
            if let Some(out) = bodies.as_deref_mut() {
                out.push(t.to_pose());
            }
            // The axis is fixed by the joint's own motion: R_o·axis = R_o·R(θ)·axis.
            let a = mul3v(&r_before, &j.axis);
            jac[(0, i)] = at.x;
            jac[(1, i)] = at.y;
            jac[(2, i)] = at.z;
            jac[(3, i)] = a.x;
            jac[(4, i)] = a.y;
            jac[(5, i)] = a.z;
        }
        let flange = t.then(&self.folded.flange);
        if let Some(out) = bodies {
            out.push(flange.to_pose());
        }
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
    jjt(j).determinant().max(0.0).sqrt()
}

/// `J·Jᵀ` of a 6 × n Jacobian, summed over its columns into a fixed 6 × 6 (no dynamic
/// product, no allocation; symmetric, so only the upper triangle is summed).
pub(crate) fn jjt(j: &Matrix6xX<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for col in j.column_iter() {
        for r in 0..6 {
            for c in r..6 {
                m[(r, c)] += col[r] * col[c];
            }
        }
    }
    for r in 0..6 {
        for c in 0..r {
            m[(r, c)] = m[(c, r)];
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use crate::pose;
    use crate::robot_model::RobotModel;

    /// The linear-move check takes each sample's body poses from its Jacobian's pass and
    /// the collision queries use them as theirs: they must be `body_poses`' bit for bit, and
    /// the Jacobian and flange the same as without them.
    #[test]
    fn the_jacobian_pass_gives_the_body_poses_bit_for_bit() {
        for name in crate::robot_model::shipped_robot_names() {
            let m = RobotModel::shipped(name).unwrap();
            let mut rng = crate::rng::SplitMix64::new(7);
            let mut jac = nalgebra::Matrix6xX::zeros(m.dof());
            let mut jac2 = nalgebra::Matrix6xX::zeros(m.dof());
            let mut bodies = vec![pose::Pose::identity()];
            for _ in 0..500 {
                let q: Vec<f64> = (0..m.dof()).map(|_| rng.range(-7.0, 7.0)).collect();
                bodies.truncate(1);
                let flange = m.jacobian_and_bodies_into(&q, &mut jac, &mut bodies);
                assert_eq!(flange, m.jacobian_into(&q, &mut jac2), "{name}");
                assert_eq!(flange.to_pose(), m.fk(&q).unwrap(), "{name}");
                assert_eq!(jac, jac2, "{name}");
                // Appended after what the vector held.
                assert_eq!(bodies[0], pose::Pose::identity());
                assert_eq!(bodies[1..], m.body_poses(&q).unwrap()[..], "{name}");
            }
        }
    }

    /// The folded chain against the URDF's own composition (origin, then the joint's
    /// rotation about its axis), written here with nalgebra's quaternions.
    #[test]
    fn the_folded_chain_is_the_urdf_chain() {
        for name in crate::robot_model::shipped_robot_names() {
            let m = RobotModel::shipped(name).unwrap();
            let mut rng = crate::rng::SplitMix64::new(31);
            for _ in 0..2_000 {
                let q: Vec<f64> = (0..m.dof()).map(|_| rng.range(-7.0, 7.0)).collect();
                let mut t = pose::Pose::identity();
                for (j, &v) in m.joints.iter().zip(&q) {
                    t *= j.origin;
                    t.rotation *= nalgebra::UnitQuaternion::from_axis_angle(&j.axis, v);
                }
                t *= m.flange_offset;
                let (dp, da) = pose::distance(&t, &m.fk(&q).unwrap());
                assert!(dp < 1e-13 && da < 1e-13, "{name}: {dp:e} {da:e}");
            }
        }
    }
}
