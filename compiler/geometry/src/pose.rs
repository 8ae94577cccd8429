//! The one pose-math module of the project.
//!
//! A [`Pose`] is an nalgebra [`Isometry3<f64>`]: a unit quaternion and a translation, in
//! **metres and radians**. Every other unit (millimetres, degrees, a vendor's Euler angles,
//! a rotation vector) exists only at the edges, and the conversions live here so that each
//! vendor printer and each parser converts the same way.
//!
//! Conventions used by the helpers:
//!
//! * quaternions cross this API as `[w, x, y, z]` (scalar first, the ABB and KUKA order; URDF
//!   and ROS use `[x, y, z, w]`, which is why the order is in every function name);
//! * [`quaternion_wxyz`] returns the *canonical* sign, `w ≥ 0`, so the same rotation always
//!   prints the same four numbers;
//! * roll/pitch/yaw are **fixed-axis** X, then Y, then Z (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`),
//!   the URDF convention;
//! * KUKA A, B, C are **intrinsic Z, Y', X''** (`R = Rz(A)·Ry(B)·Rx(C)`), which is the same
//!   matrix as roll = C, pitch = B, yaw = A;
//! * a rotation vector is axis × angle with the angle in `[0, π]` (the URScript form).

use nalgebra::{Isometry3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::fmt;

/// A rigid transform in metres and radians: "the pose of frame B expressed in frame A".
///
/// Composition reads left to right along the frame chain: `base_T_tool = base_T_flange *
/// flange_T_tool`.
pub type Pose = Isometry3<f64>;

/// Why a pose could not be built from numbers given by a user.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseError {
    /// One of the numbers is NaN or infinite.
    NonFinite,
    /// The quaternion's norm is too far from 1 to be a typo-free unit quaternion.
    NotUnitQuaternion {
        /// The norm that was given.
        norm: f64,
    },
}

impl fmt::Display for PoseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PoseError::NonFinite => write!(f, "a pose component is not a finite number"),
            PoseError::NotUnitQuaternion { norm } => write!(
                f,
                "the quaternion has norm {norm:.6}; a rotation needs a unit quaternion (norm 1)"
            ),
        }
    }
}

impl std::error::Error for PoseError {}

/// How far a user's quaternion norm may be from 1 before it is rejected rather than
/// normalised. Printed quaternions with 4–6 decimals are within 1e-4 of unit norm; anything
/// further off is more likely a wrong number than rounding.
pub const UNIT_QUATERNION_TOLERANCE: f64 = 1e-3;

/// Builds a pose from a position (m) and a quaternion `[w, x, y, z]`.
///
/// The quaternion is normalised if its norm is within [`UNIT_QUATERNION_TOLERANCE`] of 1 and
/// rejected otherwise.
pub fn from_xyz_quat_wxyz(xyz: [f64; 3], wxyz: [f64; 4]) -> Result<Pose, PoseError> {
    if xyz.iter().chain(wxyz.iter()).any(|v| !v.is_finite()) {
        return Err(PoseError::NonFinite);
    }
    let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let norm = q.norm();
    if (norm - 1.0).abs() > UNIT_QUATERNION_TOLERANCE {
        return Err(PoseError::NotUnitQuaternion { norm });
    }
    Ok(Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// Builds a pose from a position (m) and fixed-axis roll, pitch, yaw (rad): the URDF
/// `<origin xyz rpy>` convention, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    // No rotation (every angle +0.0, as most declared frames and shape centres are): the
    // identity, bit for bit what the Euler construction gives for it, without its six
    // sines and cosines (per object and per world in a large cell).
    let rotation = if rpy.iter().all(|a| a.to_bits() == 0) {
        UnitQuaternion::identity()
    } else {
        rotation_from_rpy(rpy)
    };
    Pose::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation)
}

/// Builds a pose from a position (m) and KUKA A, B, C (rad): `R = Rz(A)·Ry(B)·Rx(C)`.
pub fn from_xyz_abc(xyz: [f64; 3], abc: [f64; 3]) -> Pose {
    from_xyz_rpy(xyz, [abc[2], abc[1], abc[0]])
}

/// Builds a pose from a position (m) and a rotation vector (axis × angle, rad), the
/// URScript `p[x, y, z, rx, ry, rz]` form.
pub fn from_xyz_rotation_vector(xyz: [f64; 3], rv: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        rotation_from_vector(rv),
    )
}

// The rotations built from angles, and the angles measured between rotations, with the
// `libm` crate's sines and cosines (as nalgebra's constructors compute them, term for
// term, which take the platform's): the same bits on every machine, so that a check,
// a plan and the code it emits are the same everywhere.

/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (nalgebra's `from_euler_angles`).
pub fn rotation_from_rpy(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    let (sr, cr) = libm::sincos(rpy[0] * 0.5);
    let (sp, cp) = libm::sincos(rpy[1] * 0.5);
    let (sy, cy) = libm::sincos(rpy[2] * 0.5);
    UnitQuaternion::new_unchecked(Quaternion::new(
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ))
}

/// The rotation by `angle` (rad) about the unit `axis` (nalgebra's `from_axis_angle`).
pub fn rotation_about(axis: &nalgebra::Unit<Vector3<f64>>, angle: f64) -> UnitQuaternion<f64> {
    let (s, c) = libm::sincos(angle / 2.0);
    UnitQuaternion::new_unchecked(Quaternion::from_parts(c, axis.as_ref() * s))
}

/// The rotation of a rotation vector (axis × angle; nalgebra's `from_scaled_axis`: the
/// identity below `f64::EPSILON` of half the angle).
pub fn rotation_from_vector(rv: [f64; 3]) -> UnitQuaternion<f64> {
    let v = Vector3::new(rv[0], rv[1], rv[2]) / 2.0;
    let nn = v.norm_squared();
    if nn <= f64::EPSILON * f64::EPSILON {
        return UnitQuaternion::identity();
    }
    let n = nn.sqrt();
    let (s, c) = libm::sincos(n);
    UnitQuaternion::new_unchecked(Quaternion::from_parts(c, v * (s / n)))
}

/// The angle (rad, in `[0, π]`) of the rotation from `a` to `b` (nalgebra's `angle_to`).
pub fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let d = b / a;
    libm::atan2(d.quaternion().imag().norm(), d.quaternion().scalar().abs()) * 2.0
}

/// The rotation a fraction `t` of the way from `a` to `b` along the shorter arc, at constant
/// angular speed (nalgebra's `try_slerp`); `None` when the arc's sine is below `epsilon`
/// (nalgebra's rule; with an `epsilon` below 1e-8 it does not happen in `f64`, where the
/// quaternions' dot product is 1, returning `a`, or at most 1 − 1.1e-16).
pub fn slerp(
    a: &UnitQuaternion<f64>,
    b: &UnitQuaternion<f64>,
    t: f64,
    epsilon: f64,
) -> Option<UnitQuaternion<f64>> {
    let (qa, mut qb) = (a.coords, b.coords);
    if qa.dot(&qb) < 0.0 {
        qb = -qb;
    }
    let c = qa.dot(&qb);
    if c >= 1.0 {
        return Some(*a);
    }
    let half = libm::acos(c);
    let s = (1.0 - c * c).sqrt();
    if s <= epsilon {
        return None;
    }
    let ta = libm::sin((1.0 - t) * half) / s;
    let tb = libm::sin(t * half) / s;
    let mut r = qa.scale(ta);
    r.axpy(tb, &qb, 1.0);
    Some(UnitQuaternion::new_unchecked(Quaternion::from(r)))
}

/// Below this magnitude a component of a unit quaternion is rounding noise for the choice of
/// its canonical sign. Closed-form and numeric solutions, and the products of the
/// frame chain, carry errors of a few 1e-16 per component; a `w` of ±1e-17 is a half turn
/// whose sign the last bits of a computation decide. 1e-12 is far above that noise and far
/// below anything that prints (the IR prints 4 decimals, the RAPID backend 6–9), and either
/// sign is the same rotation, so the choice changes no pose, only which of the two equal
/// quadruples is written.
pub const QUATERNION_SIGN_EPSILON: f64 = 1e-12;

/// The rotation as a quaternion `[w, x, y, z]` with the canonical sign: `w > 0`, or, for a
/// half turn (`|w|` below [`QUATERNION_SIGN_EPSILON`], rounding noise), the first of
/// `x, y, z` whose magnitude is above it positive. So the same rotation prints the same
/// four numbers whatever the last bits of the computation that produced it.
pub fn quaternion_wxyz(rotation: &UnitQuaternion<f64>) -> [f64; 4] {
    let q = rotation.quaternion();
    let mut out = [q.w, q.i, q.j, q.k];
    let sign_by = out
        .iter()
        .copied()
        .find(|v| v.abs() > QUATERNION_SIGN_EPSILON)
        // Unreachable for a unit quaternion (some component is ≥ 0.5); keep the sign as is.
        .unwrap_or(1.0);
    if sign_by < 0.0 {
        for v in &mut out {
            *v = -*v;
        }
    }
    out
}

/// Below this |w| a unit quaternion is a half turn up to rounding (the rotation vector's
/// axis sign; see [`rotation_vector`]).
const HALF_TURN_W: f64 = 1e-15;

/// The rotation as a rotation vector (axis × angle) with the angle in `[0, π]`.
///
/// Computed from the quaternion as `2·atan2(|v|, w)`, which keeps full precision near a half
/// turn (where formulas through `acos((trace − 1) / 2)` lose half their digits). At exactly
/// π the two vectors `±axis·π` are the same rotation; the one whose first non-zero component
/// is positive is returned, so output is deterministic.
pub fn rotation_vector(rotation: &UnitQuaternion<f64>) -> [f64; 3] {
    // The sign with `w ≥ 0` (not the canonical sign above, which may make a `w` of −1e-17
    // negative): the angle below is `2·atan2(|v|, w)` and needs `v` to go with `w ≥ 0`.
    let q = rotation.quaternion();
    let (w, mut v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s < 1e-300 {
        return [0.0, 0.0, 0.0];
    }
    // Within rounding of a half turn (a `w` of 1e-16 is what cos(π/2) evaluates to), both
    // signs of the axis describe the rotation to 1e-15 rad: pick the one whose first
    // non-zero component is positive, so ±axis·π print the same.
    if w.abs() <= HALF_TURN_W {
        let first = [v.x, v.y, v.z]
            .into_iter()
            .find(|c| *c != 0.0)
            .unwrap_or(1.0);
        if first < 0.0 {
            v = -v;
        }
    }
    let angle = 2.0 * libm::atan2(s, w.abs());
    // For tiny angles angle/s → 2 smoothly; the division is exact enough because s > 0.
    let rv = v * (angle / s);
    [rv.x, rv.y, rv.z]
}

/// KUKA A, B, C (rad) of a rotation: `R = Rz(A)·Ry(B)·Rx(C)`, with `B ∈ [−π/2, π/2]`.
///
/// At gimbal lock (`B = ±π/2`) only `A ∓ C` is defined; C is then reported as 0.
pub fn abc(rotation: &UnitQuaternion<f64>) -> [f64; 3] {
    let m = rotation.to_rotation_matrix();
    let r = m.matrix();
    let sb = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let b = libm::asin(sb);
    // Below this the roll and yaw axes coincide to within double precision.
    if (1.0 - sb.abs()) < 1e-12 {
        let a = if sb > 0.0 {
            libm::atan2(r[(1, 2)], r[(0, 2)])
        } else {
            libm::atan2(-r[(1, 2)], -r[(0, 2)])
        };
        return [a, b, 0.0];
    }
    let a = libm::atan2(r[(1, 0)], r[(0, 0)]);
    let c = libm::atan2(r[(2, 1)], r[(2, 2)]);
    [a, b, c]
}

/// Fixed-axis roll, pitch, yaw (rad) of a rotation (the URDF convention).
pub fn rpy(rotation: &UnitQuaternion<f64>) -> [f64; 3] {
    let [a, b, c] = abc(rotation);
    [c, b, a]
}

/// Position in millimetres, the unit every vendor language prints.
pub fn position_mm(pose: &Pose) -> [f64; 3] {
    let t = pose.translation.vector * 1000.0;
    [t.x, t.y, t.z]
}

/// The pose a fraction `t ∈ [0, 1]` of the way from `a` to `b`: linear in position, slerp in
/// orientation (the shortest rotation, constant angular speed), which is what a controller's
/// linear move does.
pub fn interpolate(a: &Pose, b: &Pose, t: f64) -> Pose {
    let p = a.translation.vector.lerp(&b.translation.vector, t);
    // `slerp` picks the shorter of the two quaternion arcs. Should it find no arc (see
    // `slerp`), turn about the x axis of `a`, as good as any other choice.
    let r = slerp(&a.rotation, &b.rotation, t, 1e-12).unwrap_or_else(|| {
        let half_turn = rotation_about(&Vector3::x_axis(), std::f64::consts::PI * t);
        a.rotation * half_turn
    });
    Pose::from_parts(Translation3::from(p), r)
}

/// Distance between two poses: (translation in m, rotation angle in rad).
pub fn distance(a: &Pose, b: &Pose) -> (f64, f64) {
    let dp = (b.translation.vector - a.translation.vector).norm();
    let da = angle_between(&a.rotation, &b.rotation);
    (dp, da)
}

/// The rotation error `target ⊖ current` as a rotation vector in the base frame, the
/// orientation part of a Cartesian error used by the IK solvers.
pub(crate) fn orientation_error(
    target: &UnitQuaternion<f64>,
    current: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    let delta = target * current.inverse();
    let rv = rotation_vector(&delta);
    Vector3::new(rv[0], rv[1], rv[2])
}

/// A rotation given as a 3×3 matrix (row-major), re-orthonormalised.
pub fn from_matrix(rows: [[f64; 3]; 3]) -> UnitQuaternion<f64> {
    let m = nalgebra::Matrix3::from_fn(|i, j| rows[i][j]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn same_rotation(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, tol: f64) -> bool {
        a.angle_to(b) < tol
    }

    #[test]
    fn no_rotation_is_the_euler_construction_bit_for_bit() {
        let euler = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.0);
        let fast = from_xyz_rpy([1.0, 2.0, 3.0], [0.0; 3]).rotation;
        let bits = |q: &UnitQuaternion<f64>| q.coords.map(f64::to_bits);
        assert_eq!(bits(&fast), bits(&euler));
        // A negative zero is not the fast case: its sine keeps the sign.
        let negative = from_xyz_rpy([0.0; 3], [-0.0, 0.0, 0.0]).rotation;
        let want = UnitQuaternion::from_euler_angles(-0.0, 0.0, 0.0);
        assert_eq!(bits(&negative), bits(&want));
    }

    #[test]
    fn quaternion_sign_is_canonical() {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(-0.5, -0.5, 0.5, 0.5));
        assert_eq!(quaternion_wxyz(&q), [0.5, 0.5, -0.5, -0.5]);
        let half = UnitQuaternion::from_quaternion(Quaternion::new(0.0, 0.0, -1.0, 0.0));
        assert_eq!(quaternion_wxyz(&half), [0.0, 0.0, 1.0, 0.0]);
    }

    #[test]
    fn quaternion_sign_ignores_rounding_noise() {
        // A half turn about x whose `w` is rounding noise of either sign, as products of the
        // frame chain leave it: the same four numbers come out (the IR must not depend on
        // the last bits of the IK).
        for w in [0.0, -0.0, 1e-17, -1e-17, 6e-17, -6e-17, 1e-13, -1e-13] {
            for s in [1.0, -1.0] {
                let q = Quaternion::new(s * w, -s, 0.0, 0.0);
                let got = quaternion_wxyz(&UnitQuaternion::new_unchecked(q));
                assert!(
                    got[1] == 1.0 && got[2] == 0.0 && got[3] == 0.0,
                    "w {w} s {s}: {got:?}"
                );
                assert!(got[0].abs() <= 1e-13);
            }
        }
        // Noise in the leading imaginary part is skipped too: the sign follows y.
        for x in [1e-17, -1e-17] {
            for s in [1.0, -1.0] {
                let q = Quaternion::new(s * -1e-17, s * x, s * -0.6, s * 0.8);
                let got = quaternion_wxyz(&UnitQuaternion::new_unchecked(q));
                assert_eq!([got[2], got[3]], [0.6, -0.8], "x {x} s {s}");
            }
        }
        // Above the noise, `w` decides as before.
        let q = UnitQuaternion::new_unchecked(Quaternion::new(-1e-9, -1.0, 0.0, 0.0));
        assert_eq!(quaternion_wxyz(&q), [1e-9, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn quaternion_input_is_checked() {
        assert!(from_xyz_quat_wxyz([0.0; 3], [1.0, 0.0, 0.0, 0.0]).is_ok());
        assert_eq!(
            from_xyz_quat_wxyz([0.0; 3], [2.0, 0.0, 0.0, 0.0]),
            Err(PoseError::NotUnitQuaternion { norm: 2.0 })
        );
        assert_eq!(
            from_xyz_quat_wxyz([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]),
            Err(PoseError::NonFinite)
        );
    }

    #[test]
    fn rotation_vector_round_trips_near_half_turn() {
        let axes = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
            Vector3::new(0.3, -0.4, 0.866),
            Vector3::new(-0.6, 0.0, -0.8),
        ];
        for axis in axes {
            let axis = nalgebra::Unit::new_normalize(axis);
            for delta in [0.0, 1e-12, 1e-9, 1e-6, 1e-3, -1e-12, -1e-9, -1e-6, -1e-3] {
                let angle = PI + delta;
                let r = UnitQuaternion::from_axis_angle(&axis, angle);
                let rv = rotation_vector(&r);
                let n = Vector3::from(rv).norm();
                assert!(n <= PI + 1e-15, "angle {n} outside [0, π]");
                let back = UnitQuaternion::from_scaled_axis(Vector3::from(rv));
                assert!(
                    same_rotation(&r, &back, 1e-12),
                    "axis {axis:?} delta {delta}"
                );
                // Near π the vector is ±axis·angle; its direction must match the axis line.
                let dir = Vector3::from(rv) / n;
                assert!(dir.dot(&axis).abs() > 1.0 - 1e-9);
            }
        }
    }

    #[test]
    fn rotation_vector_at_exact_half_turn_is_deterministic() {
        let a = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI);
        let b = UnitQuaternion::from_axis_angle(&-Vector3::y_axis(), PI);
        assert_eq!(rotation_vector(&a), rotation_vector(&b));
        let rv = rotation_vector(&a);
        assert!((rv[1] - PI).abs() < 1e-15 && rv[0] == 0.0 && rv[2] == 0.0);
    }

    #[test]
    fn rotation_vector_small_angles() {
        let r = UnitQuaternion::from_scaled_axis(Vector3::new(1e-10, -2e-10, 3e-10));
        let rv = rotation_vector(&r);
        assert!((rv[0] - 1e-10).abs() < 1e-24 && (rv[2] - 3e-10).abs() < 1e-24);
        assert_eq!(rotation_vector(&UnitQuaternion::identity()), [0.0; 3]);
    }

    #[test]
    fn abc_matches_kuka_definition() {
        let (a, b, c) = (0.3, -0.7, 2.1);
        let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), b)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), c);
        let got = abc(&r);
        assert!(
            (got[0] - a).abs() < 1e-12 && (got[1] - b).abs() < 1e-12 && (got[2] - c).abs() < 1e-12
        );
        let pose = from_xyz_abc([0.0; 3], got);
        assert!(same_rotation(&pose.rotation, &r, 1e-12));
    }

    #[test]
    fn abc_at_gimbal_lock_reproduces_rotation() {
        for b in [PI / 2.0, -PI / 2.0] {
            let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4)
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), b)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -0.9);
            let got = abc(&r);
            assert_eq!(got[2], 0.0);
            assert!(same_rotation(
                &from_xyz_abc([0.0; 3], got).rotation,
                &r,
                1e-7
            ));
        }
    }

    #[test]
    fn rpy_is_fixed_axis_xyz() {
        let p = from_xyz_rpy([1.0, 2.0, 3.0], [0.1, 0.2, 0.3]);
        let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.2)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.1);
        assert!(same_rotation(&p.rotation, &expected, 1e-14));
        let back = rpy(&p.rotation);
        assert!((back[0] - 0.1).abs() < 1e-12 && (back[2] - 0.3).abs() < 1e-12);
        assert_eq!(position_mm(&p), [1000.0, 2000.0, 3000.0]);
    }

    /// The libm constructions agree with nalgebra's (which take the platform's sines) to
    /// rounding, and the slerp has no arc between opposite rotations.
    #[test]
    fn libm_rotations_are_nalgebras() {
        let mut rng = crate::rng::SplitMix64::new(9);
        for _ in 0..2_000 {
            let rpy = [
                rng.range(-7.0, 7.0),
                rng.range(-7.0, 7.0),
                rng.range(-7.0, 7.0),
            ];
            let a = rotation_from_rpy(rpy);
            let b = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
            assert!((a.coords - b.coords).norm() < 1e-15, "{rpy:?}");
            let rv = [
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            ];
            let c = rotation_from_vector(rv);
            let d = UnitQuaternion::from_scaled_axis(Vector3::from(rv));
            assert!((c.coords - d.coords).norm() < 1e-15, "{rv:?}");
            assert!((angle_between(&a, &c) - a.angle_to(&c)).abs() < 1e-12);
            let t = rng.range(0.0, 1.0);
            if let (Some(x), Some(y)) = (slerp(&a, &c, t, 1e-12), a.try_slerp(&c, t, 1e-12)) {
                assert!((x.coords - y.coords).norm() < 1e-14, "{t}");
            }
            let axis = nalgebra::Unit::new_normalize(Vector3::new(rv[0], rv[1], rv[2] + 0.1));
            let e = rotation_about(&axis, rpy[0]);
            let f = UnitQuaternion::from_axis_angle(&axis, rpy[0]);
            assert!((e.coords - f.coords).norm() < 1e-15);
        }
        assert_eq!(rotation_from_vector([0.0; 3]), UnitQuaternion::identity());
        // Half a turn apart: the arc is the half turn's, half way a quarter turn.
        let x = UnitQuaternion::identity();
        let y = rotation_about(&Vector3::y_axis(), std::f64::consts::PI);
        let mid = slerp(&x, &y, 0.5, 1e-12).unwrap();
        assert!((angle_between(&x, &mid) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(angle_between(&mid, &rotation_about(&Vector3::y_axis(), 1.0)) < 0.6);
    }

    #[test]
    fn interpolation_is_linear_and_slerp() {
        let a = from_xyz_rpy([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let b = from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
        let m = interpolate(&a, &b, 0.25);
        assert!((m.translation.x - 0.25).abs() < 1e-15);
        assert!((m.rotation.angle() - 0.25).abs() < 1e-12);
        let (dp, da) = distance(&a, &b);
        assert!((dp - 1.0).abs() < 1e-15 && (da - 1.0).abs() < 1e-12);
        // Antipodal orientations still interpolate to a valid rotation.
        let c = from_xyz_rpy([0.0; 3], [PI, 0.0, 0.0]);
        let mid = interpolate(&a, &c, 0.5);
        assert!((mid.rotation.angle() - PI / 2.0).abs() < 1e-9);
    }
}
