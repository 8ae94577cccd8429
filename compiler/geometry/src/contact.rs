//! The guarded move's contact rule: one rule for the simulator and every code generator
//! (docs/runtime.md, "Contact"; docs/targets/*.md).
//!
//! * A guarded move's verified target is the **nominal contact**: where the TCP is when
//!   what it touches pushes back with the move's threshold. The controller is sent
//!   [`GUARD_OVERSHOOT_M`] further along the direction of travel ([`overshoot_target`]),
//!   so a contact that comes a little late (a part a little lower than its drawing, a
//!   softer surface) is still found instead of the move ending without it.
//! * The move stops when the **change** of the force along the direction of travel since
//!   the move's start exceeds the threshold ([`guard_trips`]): a force that was there
//!   before the move (a held part's weight, a sensor offset) is not taken for a contact.
//! * The force is read every [`GUARD_CYCLE_S`] from the move's start; the move stops at the
//!   first reading that trips the guard (the braking distance after it is not modelled).
//! * A move that reaches the overshoot target without tripping ends there without contact;
//!   the operation after it decides (a force wait times out, a grasp finds nothing).

use crate::pose::Pose;
use nalgebra::Vector3;

/// How far past the nominal contact a guarded move is sent (m). The simulator's contact
/// (2 N per mm) reaches the standard library's largest threshold, 20 N, after 10 mm.
pub const GUARD_OVERSHOOT_M: f64 = 0.015;

/// How often the guard reads the force (s): the UR controller's 500 Hz cycle, which the
/// emitted programs poll at on every target.
pub const GUARD_CYCLE_S: f64 = 0.002;

/// The unit direction of travel of a guarded move from `from` to its nominal contact
/// `contact`; the tool's z axis at the contact when the move does not translate.
pub fn travel_direction(from: &Pose, contact: &Pose) -> Vector3<f64> {
    let d = contact.translation.vector - from.translation.vector;
    if d.norm() > 1e-9 {
        d / d.norm()
    } else {
        contact.rotation * Vector3::z()
    }
}

/// Where the controller is sent: the nominal contact moved [`GUARD_OVERSHOOT_M`] along the
/// direction of travel from `from`, with the contact's orientation.
pub fn overshoot_target(from: &Pose, contact: &Pose) -> Pose {
    let d = travel_direction(from, contact);
    let mut t = *contact;
    t.translation.vector += d * GUARD_OVERSHOOT_M;
    t
}

/// The change of the force along the direction of travel `dir` (unit) since the move's
/// start (N).
pub fn change_along(
    force_now: &Vector3<f64>,
    force_at_start: &Vector3<f64>,
    dir: &Vector3<f64>,
) -> f64 {
    (force_now - force_at_start).dot(dir)
}

/// Whether the guard trips: the force along the travel changed by more than `threshold_n`
/// (either way: what it touches pushes back, or someone pulls) since the move's start.
pub fn guard_trips(change_along_n: f64, threshold_n: f64) -> bool {
    change_along_n.abs() > threshold_n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose;

    #[test]
    fn the_overshoot_continues_the_approach_past_the_contact() {
        let from = pose::from_xyz_rpy([0.4, 0.0, 0.3], [std::f64::consts::PI, 0.0, 0.0]);
        let contact = pose::from_xyz_rpy([0.4, 0.0, 0.2], [std::f64::consts::PI, 0.0, 0.0]);
        let t = overshoot_target(&from, &contact);
        assert!((t.translation.vector - Vector3::new(0.4, 0.0, 0.185)).norm() < 1e-12);
        assert_eq!(t.rotation, contact.rotation);
        // No translation: along the tool axis (pointing down here).
        let d = travel_direction(&contact, &contact);
        assert!((d - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9);
    }

    #[test]
    fn the_guard_counts_the_change_along_the_travel_only() {
        let down = Vector3::new(0.0, 0.0, -1.0);
        let held = Vector3::new(0.0, 0.0, -3.0);
        let trips = |now: Vector3<f64>| guard_trips(change_along(&now, &held, &down), 5.0);
        // A held part's weight at the start is no contact.
        assert!(!trips(held));
        // 6 N pushing back against the descent, on top of it.
        assert!(trips(Vector3::new(0.0, 0.0, 3.0)));
        // A pull along the descent counts too.
        assert!(trips(Vector3::new(0.0, 0.0, -9.0)));
        // A sideways force does not count.
        assert!(!trips(Vector3::new(9.0, 0.0, -3.0)));
    }
}
