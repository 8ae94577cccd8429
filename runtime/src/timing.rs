//! The time model: how long each motion primitive takes. The one source of cycle times —
//! the simulator (`robotc run`) times every motion with these functions, the scene view's
//! timeline (`robotc preview`, `robotc serve`) spreads its frames with them, and
//! `robotc check` reports the simulator's cycle time — so the three agree (docs/runtime.md,
//! "Time model"). The speeds and accelerations they use are in [`crate::process`] and the
//! robot model's joint limits; changing a figure there changes every cycle time at once.

use crate::process;
use crate::profile::Trapezoid;
use robotc_geometry::contact;
use robotc_geometry::pose::Pose;
use robotc_geometry::speeds::{self, CartesianSettings, JointSettings};
use robotc_geometry::RobotModel;

/// A joint move from `from` to `to`: every joint follows the slowest joint's trapezoid
/// (its velocity and acceleration limits), the motion the controllers make for a
/// synchronised PTP move.
pub fn joint_move_s(
    model: &RobotModel,
    from: &[f64],
    to: &[f64],
    settings: JointSettings,
) -> Result<f64, robotc_geometry::KinError> {
    robotc_geometry::joint_move_duration_with(model, from, to, settings)
}

/// The timing of a linear move along a sampled joint path.
pub struct LinearTiming {
    /// How long the move takes (s).
    pub duration_s: f64,
    /// The TCP's path length (m), by forward kinematics at every sample.
    pub length_m: f64,
    /// The TCP's reorientation from the first sample to the last (rad).
    pub angle_rad: f64,
    /// The TCP at the last sample.
    pub end: Pose,
    /// The Cartesian profile (length at the move's speed) and the reorientation profile;
    /// the move takes the longer of the two, and no joint faster than its limit.
    pub cart: Trapezoid,
    pub rot: Trapezoid,
}

/// A linear move along `samples` (joint vectors, first to last) with `settings`; `tcp_at`
/// gives the TCP of sample `i`. The duration is the longest of the Cartesian profile
/// (path length at the settings' speed and acceleration), the reorientation profile
/// ([`speeds::ANGULAR_SPEED`], [`speeds::ANGULAR_ACCEL`]) and the joints' own speed
/// limits summed over the samples.
pub fn linear_move(
    model: &RobotModel,
    samples: &[Vec<f64>],
    settings: CartesianSettings,
    tcp_at: &dyn Fn(usize) -> Pose,
) -> LinearTiming {
    let start = if samples.is_empty() {
        Pose::identity()
    } else {
        tcp_at(0)
    };
    let mut len = 0.0;
    let mut prev = start;
    for i in 1..samples.len() {
        let cur = tcp_at(i);
        len += (cur.translation.vector - prev.translation.vector).norm();
        prev = cur;
    }
    let angle = robotc_geometry::pose::angle_between(&start.rotation, &prev.rotation);
    let cart = Trapezoid::new(len, settings.speed_m_s, settings.accel_m_s2);
    let rot = Trapezoid::new(angle, speeds::ANGULAR_SPEED, speeds::ANGULAR_ACCEL);
    let joint_min: f64 = samples
        .windows(2)
        .map(|w| {
            model
                .joints
                .iter()
                .zip(w[0].iter().zip(&w[1]))
                .map(|(j, (a, b))| (b - a).abs() / j.limits.velocity.max(1e-9))
                .fold(0.0, f64::max)
        })
        .sum();
    LinearTiming {
        duration_s: cart.duration().max(rot.duration()).max(joint_min),
        length_m: len,
        angle_rad: angle,
        end: prev,
        cart,
        rot,
    }
}

/// The speed and acceleration of a linear move: the motion's own, else the robot's
/// defaults, else the built-in ones (geometry's `speeds`, the rule the printers use).
pub fn linear_settings(
    move_speed: Option<f64>,
    move_accel: Option<f64>,
    robot_speed: Option<f64>,
    robot_accel: Option<f64>,
) -> CartesianSettings {
    CartesianSettings::resolve(move_speed, move_accel, robot_speed, robot_accel)
}

/// The time a guarded move takes in an accurate cell (s): sent
/// [`contact::GUARD_OVERSHOOT_M`] past its nominal contact, `to_contact_m` away, it stops
/// at the first guard cycle at which the contact's reading changed by more than the
/// threshold (robotc_geometry::contact; the simulator's contact model, docs/runtime.md
/// "Contact").
pub fn guarded_move_s(to_contact_m: f64, settings: CartesianSettings, threshold_n: f64) -> f64 {
    let total = to_contact_m + contact::GUARD_OVERSHOOT_M;
    let shape = Trapezoid::new(total, settings.speed_m_s, settings.accel_m_s2);
    let d = shape.duration();
    let mut n = 0.0;
    while n * contact::GUARD_CYCLE_S < d {
        let t = n * contact::GUARD_CYCLE_S;
        let s = total * shape.fraction_at(t);
        let f = process::force_reading(process::contact_force(threshold_n, to_contact_m - s));
        if contact::guard_trips(f, threshold_n) {
            return t;
        }
        n += 1.0;
    }
    d
}

/// Opening (`close` false) or closing the gripper, as long as the emitted programs take
/// (docs/targets/io.md): the stroke, [`process::GRIPPER_S`], when something reports its
/// end — the sensor for that direction (`open_sensor`; `object_detected` for a close), or
/// jaws driven by functions that wait for the stroke (a gripper with an `activate` role,
/// the Hand-E's URCap) — else the settle time every program gives a stroke it cannot see
/// end ([`speeds::GRIPPER_SETTLE_S`]). The tool's signals are the cell's when its tool
/// block declares any, else the tool model's.
pub fn gripper_s(tool: Option<&robotc_sema::model::ToolDef>, close: bool) -> f64 {
    let Some(t) = tool else {
        return process::GRIPPER_S;
    };
    let roles = tool_roles(t);
    let has = |r: &str| roles.iter().any(|x| x == r);
    if !has_jaws(t) {
        // Passive jaws (the screwdriver's spring nosepiece): nothing to switch or wait for.
        return 0.0;
    }
    let sensed = has("activate")
        || has(if close {
            "object_detected"
        } else {
            "open_sensor"
        });
    if sensed {
        process::GRIPPER_S
    } else {
        speeds::GRIPPER_SETTLE_S
    }
}

/// Whether the tool's jaws are driven (a `grip`, `close`/`open` or `activate` role); a tool
/// without is a passive holder (the screwdriver's spring nosepiece): what is pressed into it
/// at its grasp is held, and a program has nothing to switch.
pub fn has_jaws(t: &robotc_sema::model::ToolDef) -> bool {
    tool_roles(t)
        .iter()
        .any(|r| matches!(r.as_str(), "grip" | "close" | "open" | "activate"))
}

/// Turning the spindle by `turned_rad` (s), at [`process::SPINDLE_SPEED`].
pub fn rotate_s(turned_rad: f64) -> f64 {
    turned_rad.abs() / process::SPINDLE_SPEED
}

/// The tool's signal roles: the cell's when its tool block declares any, else the tool
/// model's.
pub(crate) fn tool_roles(t: &robotc_sema::model::ToolDef) -> Vec<String> {
    if t.signals.is_empty() {
        robotc_geometry::ToolModel::shipped(&t.model)
            .map(|m| m.info.io.into_keys().collect())
            .unwrap_or_default()
    } else {
        t.signals.iter().map(|s| s.name.clone()).collect()
    }
}

/// The activation at the program's start of a gripper that needs one (an `activate` role,
/// the Hand-E: `rq_activate_and_wait` opens the jaws fully and closes them again, two
/// strokes), s; 0 for any other tool. Every program that drives such a gripper starts with
/// it (docs/targets/io.md), and so does the simulated run.
pub fn activation_s(tool: Option<&robotc_sema::model::ToolDef>) -> f64 {
    match tool {
        Some(t) if tool_roles(t).iter().any(|r| r == "activate") => 2.0 * process::GRIPPER_S,
        _ => 0.0,
    }
}

/// A `wait` of `duration_s` (s); a non-finite or negative wait is none.
pub fn wait_s(duration_s: f64) -> f64 {
    if duration_s.is_finite() {
        duration_s.max(0.0)
    } else {
        0.0
    }
}

/// A force wait with threshold `threshold_n` and `timeout_s`, for an operator who pulls
/// with `force_n` after `delay_s`: the delay when the pull is strong enough in time, else
/// the whole timeout. The nominal operator is [`process::OPERATOR_DELAY_S`] and
/// [`process::OPERATOR_FORCE_N`].
pub fn wait_force_s(threshold_n: f64, timeout_s: f64, delay_s: f64, force_n: f64) -> f64 {
    let timeout = if timeout_s.is_finite() {
        timeout_s.max(0.0)
    } else {
        3600.0
    };
    if force_n >= threshold_n && delay_s <= timeout {
        delay_s
    } else {
        timeout
    }
}
