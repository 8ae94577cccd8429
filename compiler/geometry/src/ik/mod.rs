//! Inverse kinematics: one closed-form solver per kinematic family, parameterised by the
//! model — the UR family (`ur.rs`: 6R with an offset wrist, 8 branches), ortho-parallel arms
//! with a spherical wrist (`opw.rs`: the ABB arms, 8 branches) and the 7R S-R-S arms of the
//! KUKA LBR (`srs.rs`: 8 branches at a given arm angle) — sharing the limits,
//! representatives, re-check and flags of `closed.rs`; and a numeric solver for any other
//! chain (`numeric.rs`).
//!
//! Architecture invariants:
//! * every returned solution is within the joint limits and has been re-checked against the
//!   target by forward kinematics at its returned joint values: a closed-form one by its
//!   family's (`Family::flange`, which the loader holds to the URDF chain's,
//!   `RobotModel::check_solver`), a numeric one by the URDF chain's;
//! * [`IkOutcome::Unreachable`] is returned only with a proof (the target is beyond a proven
//!   reach bound, or every closed-form branch violates a joint limit);
//!   a numeric failure is [`IkOutcome::NoSolutionFound`], said as such.

mod closed;
mod config;
mod numeric;
mod opw;
mod srs;
mod ur;

pub(crate) use closed::closed_form_fk;
pub use config::{Configuration, UrElbow, UrShoulder, UrWrist, FLAG_SNAP};

use crate::kinematics::Frame;
use crate::pose::Pose;
use crate::robot_model::{RobotModel, SolverSpec};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Duration;

/// The joint values of a solution: inline up to eight joints (every shipped arm), so an IK
/// query does not allocate per solution; longer chains spill to the heap. Reads as a slice;
/// serialises as a sequence, like a `Vec`.
pub type JointValues = smallvec::SmallVec<[f64; 8]>;

/// One joint-space solution of an IK query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointSolution {
    /// Joint values (rad, or m for prismatic joints), within limits.
    pub joints: JointValues,
    /// The vendor configuration flags of this solution.
    pub config: Configuration,
    /// For a 7R S-R-S arm solved in closed form (the KUKA LBR): the arm angle ψ (rad) of the
    /// solution, the rotation of the elbow about the shoulder–wrist line from the reference
    /// plane (joint 3 at zero); `None` for other robots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm_angle_rad: Option<f64>,
    /// For a closed-form solution: the key of the geometric branch it came from (the
    /// family's sign choices, see [`IkOptions::branch_key`]); `None` for numeric ones.
    #[serde(skip)]
    pub branch_key: Option<u8>,
}

impl JointSolution {
    /// Joint travel from `from`: the sum of absolute joint differences (rad).
    pub fn travel_from(&self, from: &[f64]) -> f64 {
        self.joints
            .iter()
            .zip(from)
            .map(|(a, b)| (a - b).abs())
            .sum()
    }
}

/// Why no configuration can reach a target — each variant is a proof, not a guess.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Unreachable {
    /// The target is farther from a fixed point of the arm than the arm can stretch.
    OutOfReach {
        /// What the distance is measured from ("the axis of joint 2").
        measured_from: String,
        /// The target's (or wrist centre's) distance (m).
        distance_m: f64,
        /// The most the arm reaches from there (m).
        reach_m: f64,
    },
    /// The target is closer to a fixed point of the arm than the arm can fold.
    TooClose {
        /// What the distance is measured from.
        measured_from: String,
        /// The distance (m).
        distance_m: f64,
        /// The least distance the arm can reach (m).
        min_m: f64,
    },
    /// Every geometric solution needs a joint outside its limits; reported for the branch
    /// that misses least.
    JointLimit {
        /// Joint number, 1-based as on the pendant.
        joint: usize,
        /// URDF joint name.
        joint_name: String,
        /// The value that joint would need (rad).
        needed_rad: f64,
        /// Its lower limit (rad).
        lower_rad: f64,
        /// Its upper limit (rad).
        upper_rad: f64,
        /// How many geometric solutions were tried.
        branches: usize,
    },
}

impl fmt::Display for Unreachable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unreachable::OutOfReach {
                measured_from,
                distance_m,
                reach_m,
            } => write!(
                f,
                "{:.0} mm from {measured_from}, the reach is {:.0} mm",
                distance_m * 1000.0,
                reach_m * 1000.0
            ),
            Unreachable::TooClose {
                measured_from,
                distance_m,
                min_m,
            } => write!(
                f,
                "{:.0} mm from {measured_from}, the arm cannot fold closer than {:.0} mm",
                distance_m * 1000.0,
                min_m * 1000.0
            ),
            Unreachable::JointLimit {
                joint,
                needed_rad,
                lower_rad,
                upper_rad,
                branches,
                ..
            } => {
                write!(
                    f,
                    "joint {joint} would need {:.0}°, its limit is {}",
                    needed_rad.to_degrees(),
                    format_limits(*lower_rad, *upper_rad)
                )?;
                if *branches > 1 {
                    write!(f, " (the closest of {branches} arm configurations)")?;
                }
                Ok(())
            }
        }
    }
}

/// "±120°" for symmetric limits, "−90°..110°" otherwise.
pub fn format_limits(lower: f64, upper: f64) -> String {
    let (lo, hi) = (lower.to_degrees(), upper.to_degrees());
    if (lo + hi).abs() < 1e-6 {
        format!("±{:.0}°", hi)
    } else {
        format!("{:.0}°..{:.0}°", lo, hi)
    }
}

/// The answer to an IK query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum IkOutcome {
    /// At least one solution; sorted by joint travel from the seed (nearest first).
    Solved {
        /// The solutions.
        solutions: Vec<JointSolution>,
    },
    /// Proven unreachable.
    Unreachable {
        /// The proof.
        reason: Unreachable,
    },
    /// The numeric solver did not converge; the target may still be reachable.
    NoSolutionFound {
        /// Starts tried (seed plus random restarts).
        attempts: u32,
        /// Iterations spent in total.
        iterations: u32,
        /// Smallest position error reached (m).
        best_position_error_m: f64,
        /// Orientation error at that point (rad).
        best_orientation_error_rad: f64,
        /// Whether the time cap ended the search.
        timed_out: bool,
    },
}

impl IkOutcome {
    /// The solutions, empty unless solved.
    pub fn solutions(&self) -> &[JointSolution] {
        match self {
            IkOutcome::Solved { solutions } => solutions,
            _ => &[],
        }
    }

    /// The solution nearest the seed, if solved.
    pub fn best(&self) -> Option<&JointSolution> {
        self.solutions().first()
    }
}

/// Options of an IK query.
#[derive(Debug, Clone)]
pub struct IkOptions {
    /// Preferred configuration (rad): closed-form representatives and the numeric start and
    /// null-space preference are chosen near it. `None` uses the model's home.
    pub seed: Option<Vec<f64>>,
    /// Accepted position error (m).
    pub position_tolerance_m: f64,
    /// Accepted orientation error (rad).
    pub orientation_tolerance_rad: f64,
    /// Numeric solver: iterations per start.
    pub max_iterations: u32,
    /// Numeric solver: starts (the seed, then random restarts).
    pub max_attempts: u32,
    /// Numeric solver: wall-clock cap for one query.
    pub time_limit: Duration,
    /// Numeric solver: seed of the deterministic restart generator.
    pub rng_seed: u64,
    /// Numeric solver: gain of the null-space pull toward the seed (redundant arms).
    pub null_space_gain: f64,
    /// Closed-form solvers: return every in-limit 2π representative of each branch instead
    /// of the one nearest the seed.
    pub all_turns: bool,
    /// S-R-S arms (the KUKA LBR): the arm angle ψ (rad) to solve at. `None` takes the seed's
    /// arm angle, and if no solution there is within limits, the nearest arm angles on a
    /// 2° grid either side of it.
    pub arm_angle: Option<f64>,
    /// Closed-form solvers: only the solutions in this configuration's arm branch
    /// ([`crate::path::same_branch`]); the others are not re-checked by the forward
    /// kinematics. What a linear move tracks: it keeps its start's branch. `None`: all.
    pub branch: Option<Configuration>,
    /// Closed-form solvers: only the geometric branch with this key (a solution's
    /// [`JointSolution::branch_key`]), the others not even computed. What a linear move
    /// tracks from one sample to the next: the branch its previous sample came from. A hint,
    /// not a filter with a proof: the answer may lack solutions of other branches, and a
    /// failure is always `NoSolutionFound`, never `Unreachable`. `None`: all.
    pub branch_key: Option<u8>,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            seed: None,
            position_tolerance_m: 1e-7,
            orientation_tolerance_rad: 1e-7,
            max_iterations: 100,
            max_attempts: 40,
            // A safety net, not a budget: the attempts and iterations bound the search, so
            // the answer does not depend on how busy the machine is (verification and code
            // generation must give the same result every time).
            time_limit: Duration::from_secs(10),
            rng_seed: 0x5eed_2024,
            null_space_gain: 0.1,
            all_turns: false,
            arm_angle: None,
            branch: None,
            branch_key: None,
        }
    }
}

impl IkOptions {
    /// Default options with a seed.
    pub fn seeded(seed: &[f64]) -> Self {
        IkOptions {
            seed: Some(seed.to_vec()),
            ..IkOptions::default()
        }
    }
}

impl RobotModel {
    /// Solves IK for a flange pose in the base frame with the model's solver: closed form
    /// when the model has one (all branches), numeric otherwise.
    pub fn ik(&self, target: &Pose, opts: &IkOptions) -> IkOutcome {
        let closed = match &self.info.solver {
            SolverSpec::Numeric => return self.ik_numeric(target, opts),
            SolverSpec::Ur { .. } => ur::solve(self, target, opts),
            SolverSpec::Opw { .. } => opw::solve(self, target, opts),
            SolverSpec::Srs { .. } => srs::solve(self, target, opts),
        };
        closed::keyed(opts, closed)
    }

    /// The numeric solver, for any chain (also usable on robots with a closed form).
    pub fn ik_numeric(&self, target: &Pose, opts: &IkOptions) -> IkOutcome {
        numeric::solve(self, target, opts)
    }

    /// The arm angle ψ (rad) of a configuration of an S-R-S arm (see
    /// [`JointSolution::arm_angle_rad`]); `None` for other robots or a wrong joint count.
    pub fn arm_angle(&self, q: &[f64]) -> Option<f64> {
        srs::arm_angle(self, q)
    }

    /// Configuration flags of a joint vector.
    pub fn configuration(&self, q: &[f64]) -> Configuration {
        config::configuration(self, q)
    }

    /// Re-checks a numeric candidate with the URDF forward kinematics: within limits and
    /// within tolerance of the target (the tolerance or 1e-9, whichever is larger, as for
    /// the closed forms' re-check).
    pub(crate) fn verify_frame(&self, q: &[f64], target: &Frame, opts: &IkOptions) -> bool {
        q.len() == self.dof()
            && self.within_limits(q, 1e-12)
            && self.fk_frame(q).within(
                target,
                opts.position_tolerance_m.max(1e-9),
                opts.orientation_tolerance_rad.max(1e-9),
            )
    }

    /// The seed of a query: the given one if it has the right length, else home.
    pub(crate) fn seed_of(&self, opts: &IkOptions) -> Vec<f64> {
        match &opts.seed {
            Some(s) if s.len() == self.dof() && s.iter().all(|v| v.is_finite()) => s.clone(),
            _ => self.home(),
        }
    }

    /// A first proof attempt for any robot: is the target beyond the reach sphere?
    pub(crate) fn reach_check(&self, target: &Pose) -> Option<Unreachable> {
        let (centre, bound) = self.reach_sphere();
        let d = (target.translation.vector - centre).norm();
        (d > bound + 1e-9).then(|| Unreachable::OutOfReach {
            measured_from: if centre.norm() < 1e-12 {
                "the base origin".to_string()
            } else {
                format!("the shoulder point at {:.0} mm height", centre.z * 1000.0)
            },
            distance_m: d,
            reach_m: bound,
        })
    }
}

/// The solution with the least joint travel from `seed`.
pub fn nearest_solution<'a>(
    solutions: &'a [JointSolution],
    seed: &[f64],
) -> Option<&'a JointSolution> {
    solutions
        .iter()
        .min_by(|a, b| a.travel_from(seed).total_cmp(&b.travel_from(seed)))
}

/// All 2π representatives of `q` within the limits (revolute joints only): the
/// Cartesian product over joints, so up to 2⁶ = 64 vectors for a UR with ±360° ranges.
pub fn turn_variants(model: &RobotModel, q: &[f64]) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::with_capacity(q.len())];
    for (j, &v) in model.joints.iter().zip(q) {
        let reps = representatives(
            v,
            j.limits.lower,
            j.limits.upper,
            j.kind == crate::robot_model::JointKind::Revolute,
        );
        let mut next = Vec::with_capacity(out.len() * reps.len());
        for prefix in &out {
            for &r in &reps {
                let mut p = prefix.clone();
                p.push(r);
                next.push(p);
            }
        }
        out = next;
    }
    out
}

/// In-limit values `v + 2πk` (or just `v` for a prismatic joint).
pub(crate) fn representatives(v: f64, lower: f64, upper: f64, revolute: bool) -> Vec<f64> {
    const TAU: f64 = std::f64::consts::TAU;
    if !revolute {
        return if v >= lower && v <= upper {
            vec![v]
        } else {
            vec![]
        };
    }
    let lo = if lower.is_finite() { lower } else { v - TAU };
    let hi = if upper.is_finite() { upper } else { v + TAU };
    let k0 = ((lo - v) / TAU).ceil() as i64;
    let k1 = ((hi - v) / TAU).floor() as i64;
    (k0..=k1.min(k0 + 8))
        .map(|k| v + k as f64 * TAU)
        .filter(|x| *x >= lower && *x <= upper)
        .collect()
}

/// Wraps an angle to (−π, π].
pub(crate) fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        // Already there: `a % τ` would return `a` unchanged.
        return a;
    }
    // Within two turns either side, one or two exact steps of τ: for π ≤ |a| ≤ 2τ,
    // `a ∓ τ` is exact (Sterbenz), and so is the second step, so this is `a − kτ` exactly,
    // the value the remainder below computes (it is exact too), without the library call.
    if a.abs() <= 2.0 * TAU {
        let x = if a > 0.0 { a - TAU } else { a + TAU };
        let x = if x > PI {
            x - TAU
        } else if x <= -PI {
            x + TAU
        } else {
            x
        };
        // An exact multiple of τ: the remainder's zero has the sign of `a`.
        return if x == 0.0 { 0.0f64.copysign(a) } else { x };
    }
    let mut x = a % TAU;
    if x > PI {
        x -= TAU;
    } else if x <= -PI {
        x += TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    #[test]
    fn wrap_steps_equal_the_remainder() {
        use std::f64::consts::{PI, TAU};
        let by_remainder = |a: f64| {
            let mut x = a % TAU;
            if x > PI {
                x -= TAU;
            } else if x <= -PI {
                x += TAU;
            }
            x
        };
        let mut rng = crate::rng::SplitMix64::new(9);
        let edges = [
            PI,
            -PI,
            TAU,
            -TAU,
            3.0 * PI,
            -3.0 * PI,
            2.0 * TAU,
            -2.0 * TAU,
        ];
        let near = edges.iter().flat_map(|&e| {
            [
                e,
                f64::from_bits(e.to_bits() + 1),
                f64::from_bits(e.to_bits() - 1),
            ]
        });
        for a in (0..2_000_000).map(|_| rng.range(-13.0, 13.0)).chain(near) {
            if a > -PI && a <= PI {
                continue;
            }
            assert_eq!(super::wrap(a).to_bits(), by_remainder(a).to_bits(), "{a}");
        }
    }
}
