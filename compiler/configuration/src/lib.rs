//! The vendor configuration flags of a joint solution — UR branches, ABB `confdata`, KUKA
//! LBR status, turn and E1 — as data. `robotc-geometry` computes them (`ik::config`); the
//! IR (`robotc-sema`) records them on every verified motion, and the code generators print
//! them. Keeping the type here lets sema record them without the kinematics (nor parry3d
//! and urdf-rs) as a dependency.

use serde::{Deserialize, Serialize};

/// UR shoulder branch: which of the two joint-1 solutions, i.e. on which side of the
/// wrist point the arm plane passes. `Lefty` is the branch the arm is in at all-zero joints
/// (θ1 − atan2(p_wrist) − 90° in [0°, 180°]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UrShoulder {
    /// The branch of the all-zero configuration.
    Lefty,
    /// The other joint-1 branch.
    Righty,
}

/// UR elbow: `Up` when the elbow is above the line from the shoulder to the wrist-1 axis
/// in the Lefty shoulder branch (sin θ3 > 0 there); mirrored for Righty.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UrElbow {
    /// Elbow up.
    Up,
    /// Elbow down.
    Down,
}

/// UR wrist: the sign of sin θ5, the two joint-5 branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UrWrist {
    /// sin θ5 ≥ 0.
    Positive,
    /// sin θ5 < 0.
    Negative,
}

/// The configuration flags of a solution, in the vocabulary of the robot's controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Configuration {
    /// Universal Robots (informational: URScript moves to joint values).
    Ur {
        /// Shoulder branch.
        shoulder: UrShoulder,
        /// Elbow branch.
        elbow: UrElbow,
        /// Wrist branch.
        wrist: UrWrist,
    },
    /// ABB `confdata [cf1, cf4, cf6, cfx]`.
    Abb {
        /// Quarter revolution of axis 1 (`floor(θ1 / 90°)`).
        cf1: i32,
        /// Quarter revolution of axis 4.
        cf4: i32,
        /// Quarter revolution of axis 6.
        cf6: i32,
        /// Arm configuration 0..7: +4 wrist centre behind axis 1, +2 wrist centre behind the
        /// lower arm, +1 axis 5 negative (the RAPID manual's table for serial robots).
        cfx: i32,
    },
    /// KUKA LBR (Sunrise): status, turn and the redundancy angle E1.
    KukaLbr {
        /// Bit 0: A2 < 0, bit 1: A4 < 0, bit 2: A6 < 0.
        status: u8,
        /// Bit i set when axis i+1 is negative.
        turn: u8,
        /// E1, the LBR's redundancy parameter: the angle of A3 (rad).
        e1_rad: f64,
    },
    /// Any other robot: bit i set when joint i+1 is negative.
    Generic {
        /// Sign bits.
        turn: u32,
    },
}
