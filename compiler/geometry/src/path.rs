//! Motion checks: a linear (Cartesian) move sampled densely with IK seeded from the previous
//! sample, and a joint move interpolated in joint space.

use crate::ik::{Configuration, IkOptions, IkOutcome, Unreachable};
use crate::kinematics::{manipulability_of, KinError};
use crate::pose::{self, Pose};
use crate::robot_model::{RobotModel, SolverSpec};
use nalgebra::Matrix6xX;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Options of a linear-move check.
#[derive(Debug, Clone)]
pub struct LinearMoveOptions {
    /// Largest TCP translation between samples (m).
    pub max_step_m: f64,
    /// Largest TCP rotation between samples (rad).
    pub max_step_rad: f64,
    /// Below this manipulability the move crosses a singularity; `None` uses the model's.
    pub min_manipulability: Option<f64>,
    /// Largest change of any joint between two samples (rad); more is a branch flip even if
    /// the configuration flags agree.
    pub max_joint_step_rad: f64,
    /// The TCP in the flange frame: the TCP moves on the line, the flange follows.
    pub tcp: Pose,
}

impl Default for LinearMoveOptions {
    fn default() -> Self {
        LinearMoveOptions {
            max_step_m: 0.001,
            max_step_rad: 0.5f64.to_radians(),
            min_manipulability: None,
            max_joint_step_rad: 5f64.to_radians(),
            tcp: Pose::identity(),
        }
    }
}

/// A sampled joint path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointPath {
    /// Joint vectors, first = start, last = end.
    pub samples: Vec<Vec<f64>>,
    /// Fraction along the move of each sample.
    pub fractions: Vec<f64>,
    /// The flange pose (base frame) of each sample where the check computed it on its
    /// way — [`RobotModel::fk`] of the sample, bit for bit — else empty.
    #[serde(skip)]
    pub flanges: Vec<Pose>,
}

impl JointPath {
    /// The flange pose of sample `i`: the one the check kept, or forward kinematics.
    pub fn flange(&self, model: &RobotModel, i: usize) -> Option<Pose> {
        match self.flanges.get(i) {
            Some(f) if self.flanges.len() == self.samples.len() => Some(*f),
            _ => model.fk(self.samples.get(i)?).ok(),
        }
    }
}

/// Why a linear move fails.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LinearMoveFailure {
    /// A sample is proven unreachable.
    Unreachable {
        /// The proof.
        reason: Unreachable,
    },
    /// The numeric solver lost the path.
    NoSolutionFound,
    /// The only solutions continue in another configuration: the controller would flip.
    ConfigurationChange {
        /// Configuration before.
        from: Configuration,
        /// The nearest configuration available after.
        to: Configuration,
    },
    /// A joint would jump between two samples.
    JointJump {
        /// Joint number, 1-based.
        joint: usize,
        /// The jump (rad).
        step_rad: f64,
    },
    /// The arm passes (too close to) a singularity.
    Singularity {
        /// Manipulability at the sample.
        manipulability: f64,
        /// The threshold.
        threshold: f64,
    },
    /// A part of the robot, its tool or the held object hits something.
    Collision {
        /// What hits what.
        contact: crate::collision::Contact,
    },
    /// The start joints are not a valid configuration.
    InvalidStart {
        /// Why.
        message: String,
    },
}

/// A failed linear move and where along it (0..=1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearMoveError {
    /// Fraction of the move where it failed.
    pub fraction: f64,
    /// Why.
    pub failure: LinearMoveFailure,
}

impl fmt::Display for LinearMoveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pct = self.fraction * 100.0;
        match &self.failure {
            LinearMoveFailure::Unreachable { reason } => write!(f, "at {pct:.0} % of the move the target is unreachable: {reason}"),
            LinearMoveFailure::NoSolutionFound => write!(f, "at {pct:.0} % of the move no joint solution was found"),
            LinearMoveFailure::ConfigurationChange { .. } => {
                write!(f, "at {pct:.0} % of the move the arm would have to change its configuration")
            }
            LinearMoveFailure::JointJump { joint, step_rad } => {
                write!(f, "at {pct:.0} % of the move joint {joint} would jump by {:.1}°", step_rad.to_degrees())
            }
            LinearMoveFailure::Singularity { manipulability, threshold } => write!(
                f,
                "at {pct:.0} % of the move the arm passes a singularity (manipulability {manipulability:.2e} < {threshold:.2e})"
            ),
            LinearMoveFailure::Collision { contact } => write!(f, "{contact} at {pct:.0} % of the move"),
            LinearMoveFailure::InvalidStart { message } => write!(f, "the move's start is invalid: {message}"),
        }
    }
}

/// Checks a linear move of the TCP from where the arm is (`start` joints) to `target` (TCP
/// pose in the base frame). Samples are at most `max_step_m` and `max_step_rad` apart; each
/// sample's IK is seeded from the previous one and must keep its configuration, move no
/// joint more than `max_joint_step_rad`, and stay above the manipulability threshold.
pub fn check_linear_move(
    model: &RobotModel,
    start: &[f64],
    target: &Pose,
    opts: &LinearMoveOptions,
) -> Result<JointPath, LinearMoveError> {
    linear_samples(model, start, target, opts, None)
}

/// [`check_linear_move`]; with `bodies`, every sample's body poses
/// ([`RobotModel::body_poses_into`], `dof() + 2` per sample, one sample after the other) are
/// appended to it, from the pass that computes the sample's Jacobian.
fn linear_samples(
    model: &RobotModel,
    start: &[f64],
    target: &Pose,
    opts: &LinearMoveOptions,
    mut bodies: Option<&mut Vec<Pose>>,
) -> Result<JointPath, LinearMoveError> {
    let fail = |fraction: f64, failure| Err(LinearMoveError { fraction, failure });
    if let Err(e) = model.check_joints(start) {
        return fail(
            0.0,
            LinearMoveFailure::InvalidStart {
                message: e.to_string(),
            },
        );
    }
    if let Some((j, v)) = model.first_limit_violation(start, 1e-9) {
        return fail(
            0.0,
            LinearMoveFailure::InvalidStart {
                message: format!(
                    "joint {} is at {:.1}°, outside its limits",
                    j + 1,
                    v.to_degrees()
                ),
            },
        );
    }
    let tcp_inv = opts.tcp.inverse();
    let start_flange = model.fk_unchecked(start);
    let from = start_flange * opts.tcp;
    let (dp, da) = pose::distance(&from, target);
    let steps = ((dp / opts.max_step_m)
        .ceil()
        .max((da / opts.max_step_rad).ceil())
        .max(1.0)) as usize;
    let threshold = opts
        .min_manipulability
        .unwrap_or(model.info.singularity_manipulability);
    let closed = !matches!(model.info.solver, SolverSpec::Numeric);
    let start_config = model.configuration(start);

    let mut samples = Vec::with_capacity(steps + 1);
    let mut fractions = Vec::with_capacity(steps + 1);
    let mut flanges = Vec::with_capacity(steps + 1);
    samples.push(start.to_vec());
    fractions.push(0.0);
    flanges.push(start_flange);
    let mut jac = Matrix6xX::zeros(model.dof());
    let mut ik_opts = IkOptions {
        max_attempts: 1,
        max_iterations: 30,
        seed: Some(start.to_vec()),
        ..IkOptions::default()
    };
    // The closed forms are asked for the start's branch alone (the others would be
    // dropped below); only when that finds nothing is the full answer needed, for the
    // failure's reason. From the second sample on, they are first asked for the geometric
    // branch the previous sample came from, which alone is computed: the continuation of
    // the path. When that finds no solution in the start's configuration (at a branch's
    // edge), every branch of the configuration is asked for, as for the first sample.
    let mut tracked = IkOptions {
        branch: closed.then(|| start_config.clone()),
        ..ik_opts.clone()
    };
    let mut prev = start.to_vec();
    if let Some(out) = bodies.as_deref_mut() {
        let mut first = Vec::with_capacity(model.dof() + 2);
        model.body_poses_into(start, &mut first);
        out.reserve(first.len() * (steps + 1));
        out.extend_from_slice(&first);
    }
    for i in 1..=steps {
        let t = i as f64 / steps as f64;
        let flange = pose::interpolate(&from, target, t) * tcp_inv;
        if let Some(seed) = tracked.seed.as_mut() {
            seed.copy_from_slice(&prev);
        }
        let mut outcome = model.ik(&flange, &tracked);
        if tracked.branch_key.is_some() && !matches!(outcome, IkOutcome::Solved { .. }) {
            tracked.branch_key = None;
            outcome = model.ik(&flange, &tracked);
        }
        if closed && !matches!(outcome, IkOutcome::Solved { .. }) {
            ik_opts.seed.clone_from(&tracked.seed);
            outcome = model.ik(&flange, &ik_opts);
        }
        let next = match outcome {
            IkOutcome::Solved { solutions } => {
                if closed {
                    // Same configuration as the start, least travel from the previous sample.
                    let same = solutions
                        .iter()
                        .filter(|s| same_branch(&s.config, &start_config))
                        .min_by(|a, b| a.travel_from(&prev).total_cmp(&b.travel_from(&prev)));
                    match same {
                        Some(s) => {
                            tracked.branch_key = s.branch_key;
                            s.joints.to_vec()
                        }
                        None => {
                            let to = solutions[0].config.clone();
                            return fail(
                                t,
                                LinearMoveFailure::ConfigurationChange {
                                    from: start_config,
                                    to,
                                },
                            );
                        }
                    }
                } else {
                    solutions[0].joints.to_vec()
                }
            }
            IkOutcome::Unreachable { reason } => {
                return fail(t, LinearMoveFailure::Unreachable { reason })
            }
            IkOutcome::NoSolutionFound { .. } => {
                return fail(t, LinearMoveFailure::NoSolutionFound)
            }
        };
        if let Some((joint, step)) = next
            .iter()
            .zip(&prev)
            .map(|(a, b)| (a - b).abs())
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
        {
            if step > opts.max_joint_step_rad {
                return fail(
                    t,
                    LinearMoveFailure::JointJump {
                        joint: joint + 1,
                        step_rad: step,
                    },
                );
            }
        }
        let flange = match bodies.as_deref_mut() {
            Some(out) => model.jacobian_and_bodies_into(&next, &mut jac, out),
            None => model.jacobian_into(&next, &mut jac),
        };
        let m = manipulability_of(&jac);
        if m < threshold {
            return fail(
                t,
                LinearMoveFailure::Singularity {
                    manipulability: m,
                    threshold,
                },
            );
        }
        if !closed && !same_branch(&model.configuration(&next), &start_config) {
            return fail(
                t,
                LinearMoveFailure::ConfigurationChange {
                    from: start_config,
                    to: model.configuration(&next),
                },
            );
        }
        prev.copy_from_slice(&next);
        samples.push(next);
        fractions.push(t);
        flanges.push(flange.to_pose());
    }
    Ok(JointPath {
        samples,
        fractions,
        flanges,
    })
}

/// Whether two configurations are the same arm branch. The quarter-turn counters of ABB
/// (cf1/cf4/cf6) and KUKA's turn bits change legitimately during a move; the arm
/// configuration (cfx, status, UR shoulder/elbow/wrist) must not.
pub fn same_branch(a: &Configuration, b: &Configuration) -> bool {
    match (a, b) {
        (Configuration::Ur { .. }, Configuration::Ur { .. }) => a == b,
        (Configuration::Abb { cfx: x, .. }, Configuration::Abb { cfx: y, .. }) => x == y,
        (Configuration::KukaLbr { status: x, .. }, Configuration::KukaLbr { status: y, .. }) => {
            x == y
        }
        (Configuration::Generic { .. }, Configuration::Generic { .. }) => true,
        _ => false,
    }
}

/// A joint move from `from` to `to`, sampled so that no joint moves more than
/// `max_step_rad` between samples (the controller's joint interpolation is linear in joint
/// space with synchronised axes, so the samples lie on its path).
pub fn interpolate_joint_move(
    model: &RobotModel,
    from: &[f64],
    to: &[f64],
    max_step_rad: f64,
) -> Result<JointPath, KinError> {
    model.check_joints(from)?;
    model.check_joints(to)?;
    let step = if max_step_rad.is_finite() && max_step_rad > 0.0 {
        max_step_rad
    } else {
        0.5f64.to_radians()
    };
    let span = from
        .iter()
        .zip(to)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let n = ((span / step).ceil() as usize).max(1);
    let mut samples = Vec::with_capacity(n + 1);
    let mut fractions = Vec::with_capacity(n + 1);
    for i in 0..n {
        let t = i as f64 / n as f64;
        samples.push(from.iter().zip(to).map(|(a, b)| a + (b - a) * t).collect());
        fractions.push(t);
    }
    // The move ends at its target, bit for bit (`a + (b - a) · 1` need not be `b`).
    samples.push(to.to_vec());
    fractions.push(1.0);
    Ok(JointPath {
        samples,
        fractions,
        flanges: Vec::new(),
    })
}

/// Duration (s) of a synchronised joint move with trapezoidal velocity profiles at the
/// joints' velocity and acceleration limits: the slowest joint sets the time.
pub fn joint_move_duration(model: &RobotModel, from: &[f64], to: &[f64]) -> Result<f64, KinError> {
    joint_move_duration_with(model, from, to, crate::speeds::JointSettings::FULL)
}

/// [`joint_move_duration`] with the limits scaled by `settings` (a move's `speed` and
/// `accel`, see [`crate::speeds`]).
pub fn joint_move_duration_with(
    model: &RobotModel,
    from: &[f64],
    to: &[f64],
    settings: crate::speeds::JointSettings,
) -> Result<f64, KinError> {
    model.check_joints(from)?;
    model.check_joints(to)?;
    Ok(crate::speeds::joint_profile(model, from, to, settings).duration_s)
}

/// A linear move checked for reachability (as [`check_linear_move`]) and, at every sample,
/// for collisions in `world`; a contact fails the move with its fraction.
pub fn check_linear_move_collision_free(
    world: &crate::collision::CollisionWorld,
    start: &[f64],
    target: &Pose,
    opts: &LinearMoveOptions,
    held: Option<&crate::collision::Attached>,
    ignore: &[(crate::collision::PartId, crate::collision::PartId)],
) -> Result<JointPath, LinearMoveError> {
    linear_move_collision_free(world, start, target, opts, held, ignore, None)
}

/// The last linear move a verifier or a simulator proved clear, kept for its next linear
/// move ([`check_linear_move_collision_free_after`]).
#[derive(Debug, Clone, Default)]
pub struct LastLinear(Option<Box<Traversed>>);

impl LastLinear {
    /// Forgets the kept move (a new step begins, or the state was restored).
    pub fn clear(&mut self) {
        self.0 = None;
    }
}

#[derive(Debug, Clone)]
struct Traversed {
    /// [`RobotModel::digest`] of the arm that moved.
    model: u128,
    opts: LinearMoveOptions,
    /// The TCP pose the move went to (base frame).
    target: Pose,
    path: Followed,
}

#[derive(Debug, Clone)]
enum Followed {
    /// The path, with the samples' body poses (`dof() + 2` each) or none.
    Here(JointPath, Vec<Pose>),
    /// The path is the memo's answer to this key (not copied unless a move back misses
    /// the memo).
    Remembered(u128),
}

/// [`check_linear_move_collision_free`], for a caller that keeps its last proven linear
/// move in `last`. A move straight back along that one — it starts at the joints where
/// that one ended, bit for bit, and goes to within 1e-9 m and 1e-9 rad of where that one
/// began, with the same options and arm — follows the same joint curve backwards: away
/// from singularities the joint path of a line is the one continuation of its start
/// (`same_branch`, no joint jump, above the manipulability threshold, all of which hold
/// backwards as they held forwards). So its samples are that move's, reversed; the end
/// they reach (that move's start) is checked as a sample of a fresh check would be (joint
/// limits, configuration, manipulability), and the collisions are queried again, since
/// what the arm holds and the world may have changed (a retract after a grasp). A
/// reversed path that fails any of these is computed afresh, so failures report what
/// [`check_linear_move_collision_free`] reports. The answer is the path of a line within
/// 1e-9 m of the one asked (the IK's own tolerance), not the bits a fresh check gives.
pub fn check_linear_move_collision_free_after(
    world: &crate::collision::CollisionWorld,
    start: &[f64],
    target: &Pose,
    opts: &LinearMoveOptions,
    held: Option<&crate::collision::Attached>,
    ignore: &[(crate::collision::PartId, crate::collision::PartId)],
    last: &mut LastLinear,
) -> Result<JointPath, LinearMoveError> {
    linear_move_collision_free(world, start, target, opts, held, ignore, Some(last))
}

fn linear_move_collision_free(
    world: &crate::collision::CollisionWorld,
    start: &[f64],
    target: &Pose,
    opts: &LinearMoveOptions,
    held: Option<&crate::collision::Attached>,
    ignore: &[(crate::collision::PartId, crate::collision::PartId)],
    mut last: Option<&mut LastLinear>,
) -> Result<JointPath, LinearMoveError> {
    let model = world.model();
    let back = last.as_deref_mut().and_then(|l| l.0.take());
    let keep = |last: Option<&mut LastLinear>, path: Followed| {
        if let Some(l) = last {
            l.0 = Some(Box::new(Traversed {
                model: model.digest(),
                opts: opts.clone(),
                target: *target,
                path,
            }));
        }
    };
    let key =
        memo::active().then(|| memo::linear_move_key(world, start, target, opts, held, ignore));
    if let Some(path) = key.and_then(memo::get) {
        keep(last, Followed::Remembered(key.unwrap_or_default()));
        return Ok(path);
    }
    if let Some((path, bodies)) = back.and_then(|b| reversed(model, start, target, opts, *b)) {
        if let Ok(None) = world.first_collision_along_posed(&path.samples, &bodies, held, ignore) {
            if let Some(k) = key {
                memo::put(k, &path);
            }
            keep(last, Followed::Here(path.clone(), bodies));
            return Ok(path);
        }
    }
    let mut bodies = Vec::new();
    let path = linear_samples(model, start, target, opts, Some(&mut bodies))?;
    match world.first_collision_along_posed(&path.samples, &bodies, held, ignore) {
        Ok(None) => {
            if let Some(k) = key {
                memo::put(k, &path);
            }
            keep(last, Followed::Here(path.clone(), bodies));
            Ok(path)
        }
        Ok(Some(hit)) => Err(LinearMoveError {
            fraction: path.fractions[hit.index],
            failure: LinearMoveFailure::Collision {
                contact: hit.contact,
            },
        }),
        Err(e) => Err(LinearMoveError {
            fraction: 0.0,
            failure: LinearMoveFailure::InvalidStart {
                message: e.to_string(),
            },
        }),
    }
}

/// `back` reversed, with its body poses, when the move from `start` to `target` goes
/// straight back along it (see [`check_linear_move_collision_free_after`]); else `None`.
fn reversed(
    model: &RobotModel,
    start: &[f64],
    target: &Pose,
    opts: &LinearMoveOptions,
    back: Traversed,
) -> Option<(JointPath, Vec<Pose>)> {
    let bits = |a: f64, b: f64| a.to_bits() == b.to_bits();
    // Every option, bit for bit (destructured: an option added later must be compared).
    let LinearMoveOptions {
        max_step_m,
        max_step_rad,
        min_manipulability,
        max_joint_step_rad,
        tcp,
    } = &back.opts;
    let same_opts = bits(*max_step_m, opts.max_step_m)
        && bits(*max_step_rad, opts.max_step_rad)
        && bits(*max_joint_step_rad, opts.max_joint_step_rad)
        && match (min_manipulability, opts.min_manipulability) {
            (None, None) => true,
            (Some(a), Some(b)) => bits(*a, b),
            _ => false,
        }
        && *tcp == opts.tcp;
    if back.model != model.digest() || !same_opts {
        return None;
    }
    let (path, bodies) = match back.path {
        Followed::Here(path, bodies) => (path, bodies),
        Followed::Remembered(key) => (memo::get(key)?, Vec::new()),
    };
    let n = path.samples.len();
    if n < 2 || path.flanges.len() != n {
        return None;
    }
    let end = &path.samples[n - 1];
    if end.len() != start.len() || end.iter().zip(start).any(|(a, b)| !bits(*a, *b)) {
        return None;
    }
    let near = |a: &Pose, b: &Pose| {
        let (dp, da) = pose::distance(a, b);
        dp <= 1e-9 && da <= 1e-9
    };
    // The line back: from where that move ended (this one's start) to where it began.
    let began = path.flanges[0] * opts.tcp;
    let ended = path.flanges[n - 1] * opts.tcp;
    if !near(&began, target) || !near(&ended, &back.target) {
        return None;
    }
    // Where the reversed path ends, checked as a fresh check checks each sample.
    let first = &path.samples[0];
    let threshold = opts
        .min_manipulability
        .unwrap_or(model.info.singularity_manipulability);
    let mut jac = Matrix6xX::zeros(model.dof());
    model.jacobian_into(first, &mut jac);
    let m = manipulability_of(&jac);
    if !model.within_limits(first, 1e-12)
        || !same_branch(&model.configuration(first), &model.configuration(start))
        || m.is_nan()
        || m < threshold
    {
        return None;
    }
    let per = model.dof() + 2;
    let mut path = path;
    path.samples.reverse();
    path.flanges.reverse();
    let steps = (n - 1) as f64;
    path.fractions = (0..n).map(|i| i as f64 / steps).collect();
    // The body poses reversed where they were kept; none where the memo answered (the
    // collision query then poses the samples itself).
    let mut reversed_bodies = Vec::new();
    if bodies.len() == n * per {
        reversed_bodies.reserve_exact(n * per);
        for one in bodies.chunks(per).rev() {
            reversed_bodies.extend_from_slice(one);
        }
    }
    Some((path, reversed_bodies))
}

/// Verified moves remembered between the verifier and the simulator's cross-check.
///
/// `robotc check` verifies every linear move, then simulates the task, and the simulated
/// controller checks every linear move again: the same IK along the line and the same
/// collision queries, about half of the whole check's time. While a [`PathMemo`] lives, a
/// linear move that [`check_linear_move_collision_free`] proved clear is remembered under a
/// digest of everything its answer depends on — the world ([`CollisionWorld::digest`]: the
/// robot model, the tool, every obstacle's solid, slot and pose), the start joints, the
/// target, the options, the held object's shapes and the allowed contacts — and a second
/// query with the same digest gets the same path back without being computed again. So
/// the simulator's check still fails wherever its state differs in any bit from the
/// verifier's (it then computes its own answer); where they agree, it would have computed
/// the same answer. Only paths proven clear are remembered (a failure's report names
/// the parts, which the digest leaves out), and at most [`memo::MEMO_BYTES`] of joint
/// samples (then no more are added).
///
/// [`CollisionWorld::digest`]: crate::collision::CollisionWorld::digest
pub mod memo {
    use super::{JointPath, LinearMoveOptions};
    use crate::collision::{Attached, CollisionWorld, PartId};
    use crate::digest::Digest;
    use crate::pose::Pose;
    use std::cell::RefCell;
    use std::collections::HashMap;

    /// At most this many bytes of joint samples (of all the remembered paths together,
    /// kept flat: 112 bytes per six-axis sample with its fraction and flange pose) are
    /// kept; the joint
    /// paths proven clear are still kept beyond it (so a longer program's linear moves
    /// are solved again by the simulator, but not collision-checked again).
    pub const MEMO_BYTES: usize = 32 << 20;

    /// At most this many joint paths proven clear are kept (16 bytes each).
    pub const MEMO_CLEAR_PATHS: usize = 1_000_000;

    #[derive(Default)]
    struct State {
        depth: usize,
        paths: HashMap<u128, Kept>,
        clear: std::collections::HashSet<u128>,
        bytes: usize,
        hits: usize,
        asked: usize,
    }

    /// A remembered path, flat: `joints` holds the samples one after the other.
    struct Kept {
        joints: Box<[f64]>,
        fractions: Box<[f64]>,
        flanges: Box<[Pose]>,
    }

    impl Kept {
        fn of(path: &JointPath) -> Kept {
            Kept {
                joints: path.samples.iter().flatten().copied().collect(),
                fractions: path.fractions.clone().into_boxed_slice(),
                flanges: path.flanges.clone().into_boxed_slice(),
            }
        }

        fn path(&self) -> JointPath {
            let dof = self.joints.len() / self.fractions.len().max(1);
            JointPath {
                samples: self
                    .joints
                    .chunks(dof.max(1))
                    .map(<[f64]>::to_vec)
                    .collect(),
                fractions: self.fractions.to_vec(),
                flanges: self.flanges.to_vec(),
            }
        }

        fn bytes(&self) -> usize {
            8 * (self.joints.len() + self.fractions.len())
                + std::mem::size_of::<Pose>() * self.flanges.len()
        }
    }

    thread_local! {
        static MEMO: RefCell<State> = RefCell::default();
    }

    /// While it lives, proven linear moves are remembered on this thread (see the module).
    /// Guards nest: the memo is emptied when the outermost one is dropped.
    pub struct PathMemo {
        // Bound to the thread whose memo it opened.
        _thread: std::marker::PhantomData<*const ()>,
    }

    impl PathMemo {
        /// Opens the memo of this thread (or joins the one open).
        pub fn open() -> PathMemo {
            MEMO.with(|m| m.borrow_mut().depth += 1);
            PathMemo {
                _thread: std::marker::PhantomData,
            }
        }

        /// How many queries the memo has answered so far.
        pub fn hits(&self) -> usize {
            MEMO.with(|m| m.borrow().hits)
        }

        /// How many queries were asked of it so far (answered or not).
        pub fn asked(&self) -> usize {
            MEMO.with(|m| m.borrow().asked)
        }
    }

    impl Drop for PathMemo {
        fn drop(&mut self) {
            MEMO.with(|m| {
                let mut m = m.borrow_mut();
                m.depth -= 1;
                if m.depth == 0 {
                    *m = State::default();
                }
            });
        }
    }

    pub(crate) fn active() -> bool {
        MEMO.with(|m| m.borrow().depth > 0)
    }

    pub(super) fn get(key: u128) -> Option<JointPath> {
        MEMO.with(|m| {
            let mut m = m.borrow_mut();
            let path = m.paths.get(&key).map(Kept::path);
            m.hits += usize::from(path.is_some());
            m.asked += 1;
            path
        })
    }

    pub(super) fn put(key: u128, path: &JointPath) {
        MEMO.with(|m| {
            let mut m = m.borrow_mut();
            let kept = Kept::of(path);
            // A path of no samples is no path (`check_linear_move` always has its start).
            if !kept.fractions.is_empty()
                && kept.joints.len().is_multiple_of(kept.fractions.len())
                && m.bytes + kept.bytes() <= MEMO_BYTES
            {
                m.bytes += kept.bytes();
                m.paths.insert(key, kept);
            }
        })
    }

    /// The digest of a linear move's query: everything its answer depends on.
    pub(super) fn linear_move_key(
        world: &CollisionWorld,
        start: &[f64],
        target: &Pose,
        opts: &LinearMoveOptions,
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> u128 {
        let mut d = Digest::new("linear move");
        d.u128(world.digest())
            .f64s(start)
            .pose(target)
            .f64(opts.max_step_m)
            .f64(opts.max_step_rad)
            .f64(opts.min_manipulability.unwrap_or(f64::NAN))
            .u64(u64::from(opts.min_manipulability.is_some()))
            .f64(opts.max_joint_step_rad)
            .pose(&opts.tcp);
        held_and_ignored(&mut d, held, ignore);
        d.finish()
    }

    /// The digest of a collision query along a joint path: the world, every sample, the
    /// held object's shapes and the allowed contacts.
    pub(crate) fn clear_path_key(
        world: &CollisionWorld,
        path: &[Vec<f64>],
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> u128 {
        let mut d = Digest::new("joint path");
        d.u128(world.digest()).u64(path.len() as u64);
        for q in path {
            d.f64s(q);
        }
        held_and_ignored(&mut d, held, ignore);
        d.finish()
    }

    fn held_and_ignored(d: &mut Digest, held: Option<&Attached>, ignore: &[(PartId, PartId)]) {
        match held {
            Some(h) => d.u64(1).shapes(&h.shapes),
            None => d.u64(0),
        };
        // The allowed contacts as a set: their order does not change an answer.
        let part = |p: &PartId| match *p {
            PartId::Link(i) => (i as u64) << 2,
            PartId::Tool => 1,
            PartId::Held => 2,
            PartId::Obstacle(i) => (i as u64) << 2 | 3,
        };
        let mut pairs: Vec<(u64, u64)> = ignore.iter().map(|(a, b)| (part(a), part(b))).collect();
        pairs.sort_unstable();
        d.u64(pairs.len() as u64);
        for (a, b) in pairs {
            d.u64(a).u64(b);
        }
    }

    /// Whether a path with this key was proven clear.
    pub(crate) fn known_clear(key: u128) -> bool {
        MEMO.with(|m| {
            let mut m = m.borrow_mut();
            let known = m.clear.contains(&key);
            m.hits += usize::from(known);
            m.asked += 1;
            known
        })
    }

    pub(crate) fn put_clear(key: u128) {
        MEMO.with(|m| {
            let mut m = m.borrow_mut();
            if m.clear.len() < MEMO_CLEAR_PATHS {
                m.clear.insert(key);
            }
        })
    }
}
