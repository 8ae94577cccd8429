//! The process physics the simulator needs beyond kinematics: timing constants, contact
//! forces during guarded moves, the operator of a handover, and the torque of a screw as it
//! seats. Every constant is documented in docs/runtime.md.

use std::f64::consts::PI;

/// Time to open or close the gripper (s).
pub const GRIPPER_S: f64 = 0.3;
/// The speeds and accelerations of moves are the ones every code generator emits:
/// `robotc_geometry::speeds` (the TCP speed and acceleration when neither the motion nor
/// the robot gives one, and the reorientation limits).
pub use robotc_geometry::speeds::{
    ANGULAR_ACCEL, ANGULAR_SPEED, DEFAULT_LINEAR_ACCEL, DEFAULT_LINEAR_SPEED,
};
/// Contact stiffness of what a guarded move touches (N/m): 2 N per mm.
pub const CONTACT_STIFFNESS: f64 = 2000.0;
/// The simulated operator pulls with this force this long after the object reached the
/// hand (the handover; the skill's threshold is 5 N).
pub const OPERATOR_DELAY_S: f64 = 1.5;
pub const OPERATOR_FORCE_N: f64 = 8.0;
/// The last part of a screw's travel over which its head seats and the torque rises.
pub use robotc_geometry::speeds::SEAT_ANGLE;
/// Spindle speed of screwing (rad/s): half a turn per second, the screwing rule of every
/// target (`robotc_geometry::speeds::SPINDLE_SPEED`).
pub use robotc_geometry::speeds::SPINDLE_SPEED;
/// Run-down torque, as a fraction of the limit, before the head touches.
pub const RUN_TORQUE: f64 = 0.1;
/// Loosening: the breakaway torque (fraction of the limit) over the first 30°.
pub const BREAKAWAY_TORQUE: f64 = 0.6;
pub const BREAKAWAY_ANGLE: f64 = PI / 6.0;
/// How close the TCP must be to a grasp for the fingers to close on the part.
pub const GRASP_TOL_M: f64 = 0.001;
pub const GRASP_TOL_RAD: f64 = 1.0 * PI / 180.0;
/// How close a released part must be to its target to count as placed there.
pub const PLACE_TOL_M: f64 = 0.002;

/// The force (N) a guarded move feels at `remaining` metres before its nominal contact
/// (negative: past it), when the contact is set so that the threshold is reached exactly
/// at the nominal contact: the surface is `threshold / stiffness` before it, and the force
/// rises linearly from there, past the nominal contact too.
pub fn contact_force(threshold_n: f64, remaining_m: f64) -> f64 {
    let engage = threshold_n / CONTACT_STIFFNESS;
    (CONTACT_STIFFNESS * (engage - remaining_m)).max(0.0)
}

/// The resolution of the simulated force sensor (N): a reading is the force truncated
/// toward zero to it, on every axis.
pub const FORCE_RESOLUTION_N: f64 = 0.01;

/// A force sensor's reading of the force `f` (N): [`FORCE_RESOLUTION_N`] steps, toward zero.
pub fn force_reading(f: f64) -> f64 {
    (f / FORCE_RESOLUTION_N).trunc() * FORCE_RESOLUTION_N
}

/// The handover's release rule, the same on every target (docs/runtime.md, "Contact"):
/// the pull (N) on the held object along the withdrawal direction — the guarded descent's
/// direction of travel, the way the operator takes the object away — measured relative to
/// the force right after the contact stop. `force_w` and `baseline_w` are the force on the
/// TCP along that direction now and right after the stop (a hand pressing against the
/// descent gives a negative baseline). A hand that only touches changes nothing; a hand
/// withdrawn only takes its press away, which is not counted as a pull. The object is
/// released when the pull reaches the skill's threshold. (A hand that pressed harder would
/// give a negative value; it is reported as no pull, 0 N.)
pub fn handover_pull(force_w: f64, baseline_w: f64) -> f64 {
    let press = (-baseline_w).max(0.0);
    (force_w - baseline_w - press).max(0.0)
}

/// The end of a spindle rotation.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotation {
    /// Angle turned (rad, signed like the command).
    pub turned_rad: f64,
    /// Torque at the end (N·m).
    pub torque_nm: f64,
    /// The torque limit was reached before the commanded angle.
    pub jammed: bool,
}

/// The torque (N·m) after turning `done` of a commanded `total` (signed; positive
/// tightens): tightening runs at a low torque until the head seats over the last
/// [`SEAT_ANGLE`] and then rises linearly to the limit at the commanded angle; loosening
/// needs the breakaway torque first and then runs free.
pub fn screw_torque(done: f64, total: f64, limit: f64) -> f64 {
    let (d, t) = (done.abs(), total.abs());
    if total >= 0.0 {
        let seat_start = (t - SEAT_ANGLE).max(0.0);
        if d <= seat_start {
            RUN_TORQUE * limit
        } else {
            let f = ((d - seat_start) / (t - seat_start).max(1e-12)).min(1.0);
            limit * (RUN_TORQUE + (1.0 - RUN_TORQUE) * f)
        }
    } else if d <= BREAKAWAY_ANGLE {
        BREAKAWAY_TORQUE * limit
    } else {
        RUN_TORQUE * limit
    }
}

/// Runs a rotation of `total` rad with a torque limit; a jam at `jam_at` (rad of travel)
/// makes the torque jump to the limit there. Reaching the limit ends the rotation.
pub fn rotate(total: f64, limit: f64, jam_at: Option<f64>) -> Rotation {
    let sign = if total < 0.0 { -1.0 } else { 1.0 };
    match jam_at {
        Some(j) if j.abs() < total.abs() => Rotation {
            turned_rad: sign * j.abs(),
            torque_nm: limit,
            jammed: true,
        },
        _ => Rotation {
            turned_rad: total,
            torque_nm: screw_torque(total, total, limit),
            jammed: false,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_guarded_force_reaches_the_threshold_exactly_at_the_target() {
        assert_eq!(contact_force(5.0, 0.0), 5.0);
        assert_eq!(contact_force(5.0, 0.01), 0.0);
        // Half-way through the 2.5 mm of compression.
        assert!((contact_force(5.0, 0.00125) - 2.5).abs() < 1e-9);
        // Past the nominal contact the surface goes on pushing back.
        assert!((contact_force(5.0, -0.001) - 7.0).abs() < 1e-9);
    }

    #[test]
    fn the_handover_counts_a_pull_but_neither_a_touch_nor_a_withdrawn_hand() {
        // After the contact stop the hand presses with 5 N against the descent.
        let baseline = -5.0;
        assert_eq!(handover_pull(-5.0, baseline), 0.0, "a touch");
        assert_eq!(handover_pull(0.0, baseline), 0.0, "the hand withdrawn");
        assert_eq!(handover_pull(8.0, baseline), 8.0, "a pull of 8 N");
        // Without a press, the pull is the change itself.
        assert_eq!(handover_pull(6.0, 0.0), 6.0);
    }

    #[test]
    fn the_torque_rises_as_the_screw_seats() {
        let total = 3.0 * 2.0 * PI;
        assert!((screw_torque(0.5, total, 2.0) - 0.2).abs() < 1e-12);
        let mid = screw_torque(total - SEAT_ANGLE / 2.0, total, 2.0);
        assert!(mid > 0.2 && mid < 2.0, "{mid}");
        assert!((screw_torque(total, total, 2.0) - 2.0).abs() < 1e-12);
        let r = rotate(total, 2.0, None);
        assert!(!r.jammed && (r.torque_nm - 2.0).abs() < 1e-12);
        let j = rotate(total, 2.0, Some(1.0));
        assert!(j.jammed && j.turned_rad == 1.0 && j.torque_nm == 2.0);
        let l = rotate(-total, 3.0, Some(0.2));
        assert!(l.jammed && l.turned_rad == -0.2);
        assert!((screw_torque(-0.1, -total, 3.0) - 1.8).abs() < 1e-12);
    }
}
