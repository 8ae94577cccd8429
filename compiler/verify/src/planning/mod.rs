//! Collision-free joint paths for the free motions of a skill (`joint to`, `approach`):
//! when the direct joint move to every goal configuration collides, a path around the
//! obstacle is planned in joint space over the step's own collision world (robot links,
//! tool, held object, cell objects) and verified like any other motion. docs/planning.md
//! argues the choices; this module is the whole planner.
//!
//! * [`plan`] — RRT-Connect from the current joints to the goal configurations (one goal
//!   tree rooted at all of them), then shortcutting ([`rrt`]).
//! * [`check_path`] — the verification of a planned path: every segment sampled so that
//!   no joint moves more than 1° and the TCP no more than 1 mm between samples.
//! * [`path_cost`] — the cost the goal choice compares: joint travel weighted by the
//!   joints' speeds (the time at full speed).
//!
//! Invariant: deterministic. The only randomness is a [`SplitMix64`] seeded with
//! [`SEED`]; the budget counts samples, never time, so a loaded machine plans the same path.

mod rrt;
mod verify;

use robotc_geometry::rng::SplitMix64;
use robotc_geometry::{Attached, CollisionWorld, PartId, PathContact, Pose, RobotModel};

/// The planner's samples per motion when the cell does not say (`planning budget N`).
pub const DEFAULT_BUDGET: usize = 3000;

/// The seed of every plan (the same program, the same path).
pub const SEED: u64 = 0x726f_626f_7463_2d70;

/// The joint step (rad) at which the planner checks its edges: the verifier's joint-move
/// resolution.
const EDGE_STEP_RAD: f64 = std::f64::consts::PI / 180.0;

/// The TCP step (m) of the final check of a planned path.
const TCP_STEP_M: f64 = 0.001;

/// How often a 1° piece is halved at most to bring the TCP step to [`TCP_STEP_M`].
const MAX_HALVINGS: u32 = 8;

/// What a path is planned in: the step's collision world, what the robot holds, the
/// intended contacts, and the TCP in the flange frame (for the 1 mm check).
pub struct Problem<'a, 'm> {
    pub world: &'a CollisionWorld<'m>,
    pub held: Option<&'a Attached>,
    pub ignore: &'a [(PartId, PartId)],
    pub tcp: Pose,
}

/// A planned path.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Start, via configurations, goal (rad).
    pub path: Vec<Vec<f64>>,
    /// Which of the goals it reaches.
    pub goal: usize,
    /// Samples the search drew.
    pub samples: usize,
    /// Configurations collision-checked while planning, shortcutting and checking.
    pub checks: usize,
    /// The samples of its final 1° / 1 mm check ([`check_path`]).
    pub checked: usize,
}

/// No path within the budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Exhausted {
    pub samples: usize,
    pub checks: usize,
    /// Whether the search connected the trees, and every path it shortened from that
    /// failed the final 1° / 1 mm check (else the trees never met within the budget).
    pub connected: bool,
}

/// The joint-space view of a problem the search works in, counting its checks.
pub(crate) struct Space<'p, 'a, 'm> {
    problem: &'p Problem<'a, 'm>,
    model: &'m RobotModel,
    /// 1 / v² per joint: the nearest-neighbour weights (time, squared).
    weights: Vec<f64>,
    /// 1 / v per joint: the cost weights.
    inv_velocity: Vec<f64>,
    checks: usize,
    /// Whether edges are checked at the final check's 1° / 1 mm (else at 1° only).
    fine: bool,
    /// Whether the shortcuts' edges are (they hug obstacles).
    shortcut_fine: bool,
}

impl<'p, 'a, 'm> Space<'p, 'a, 'm> {
    fn new(problem: &'p Problem<'a, 'm>) -> Self {
        let model = problem.world.model();
        let inv_velocity: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                let v = j.limits.velocity;
                if v.is_finite() && v > 0.0 {
                    1.0 / v
                } else {
                    1.0
                }
            })
            .collect();
        Space {
            problem,
            model,
            weights: inv_velocity.iter().map(|w| w * w).collect(),
            inv_velocity,
            checks: 0,
            fine: false,
            shortcut_fine: false,
        }
    }

    fn sample(&self, rng: &mut SplitMix64) -> Vec<f64> {
        self.model.random_joints(rng)
    }

    fn nn_distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.weights)
            .map(|((x, y), w)| (x - y) * (x - y) * w)
            .sum()
    }

    /// The time of a joint move from `a` to `b` at full joint speed, ignoring
    /// acceleration: the length the shortcutting minimises (a norm, so a shortcut never
    /// lengthens the path).
    fn cost_distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.inv_velocity)
            .map(|((x, y), w)| (x - y).abs() * w)
            .fold(0.0, f64::max)
    }

    /// Whether the joint move from `a` (known free) to `b` is free: at 1°, or at the final
    /// check's 1° / 1 mm when `fine` or `always_fine`. The samples are checked in bisection order (the end, the middle,
    /// the quarters, …), so a blocked edge is usually found blocked after a few checks.
    fn edge_free_at(&mut self, a: &[f64], b: &[f64], always_fine: bool) -> bool {
        // The 1° samples first: most blocked edges are blocked there, and they cost no
        // forward kinematics to make.
        let coarse = joint_samples(a, b, EDGE_STEP_RAD);
        if !self.free_in_bisection_order(&coarse) {
            return false;
        }
        if !(self.fine || always_fine) {
            return true;
        }
        // The 1 mm samples in order, each 1° piece refined only where the rooms of the
        // queries do not prove the whole piece clear.
        let found = self.problem.world.first_collision_along_refined(
            &coarse,
            self.problem.held,
            self.problem.ignore,
            &self.problem.tcp,
            TCP_STEP_M,
            MAX_HALVINGS,
        );
        match found {
            Ok(r) => {
                self.checks += r.samples;
                r.contact.is_none()
            }
            Err(_) => false,
        }
    }

    /// Whether `samples[1..]` are all free, checked in bisection order.
    fn free_in_bisection_order(&mut self, samples: &[Vec<f64>]) -> bool {
        let ordered: Vec<Vec<f64>> = bisection_order(samples.len() - 1)
            .into_iter()
            .map(|i| samples[i].clone())
            .collect();
        let hit = self.problem.world.first_collision_along(
            &ordered,
            self.problem.held,
            self.problem.ignore,
        );
        self.checks += match &hit {
            Ok(Some(c)) => c.index + 1,
            _ => ordered.len(),
        };
        matches!(hit, Ok(None))
    }

    /// [`Self::edge_free_at`] at the search's resolution.
    fn edge_free(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.edge_free_at(a, b, false)
    }

    /// Whether shortcuts are checked at the final check's 1° / 1 mm (after a search at
    /// 1° / 1 mm, or when a quicker shortening failed the final check): then a random
    /// shortcut also checks what stays of the two edges it cuts, which is sampled anew from
    /// the cut, at other points than the whole edge was.
    pub(super) fn shortcuts_fine(&self) -> bool {
        self.fine || self.shortcut_fine
    }

    /// [`Self::edge_free_at`] for a shortcut.
    fn edge_free_shortcut(&mut self, a: &[f64], b: &[f64]) -> bool {
        let fine = self.shortcut_fine;
        self.edge_free_at(a, b, fine)
    }
}

/// The indices 1..=n in bisection order: n, then the midpoints of ever finer halves.
fn bisection_order(n: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(n);
    if n == 0 {
        return out;
    }
    out.push(n);
    let mut queue = std::collections::VecDeque::from([(0, n)]);
    while let Some((lo, hi)) = queue.pop_front() {
        if hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            out.push(mid);
            queue.push_back((lo, mid));
            queue.push_back((mid, hi));
        }
    }
    out
}

/// Joint vectors from `a` to `b` (both included), no joint moving more than `step`
/// between two.
fn joint_samples(a: &[f64], b: &[f64], step: f64) -> Vec<Vec<f64>> {
    let span = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let n = ((span / step).ceil() as usize).max(1);
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            a.iter().zip(b).map(|(x, y)| x + (y - x) * t).collect()
        })
        .collect()
}

/// A collision-free path from `start` to one of `goals` within `budget` samples, which
/// passes [`check_path`]. The start and the goals must be collision-free themselves (the
/// caller reports them otherwise); the goals are tried together, as the roots of one tree.
///
/// The search checks its edges at 1° (the verifier's joint-move resolution), and so does
/// the first shortcutting. When the shortened path then fails the final check, the raw
/// path is shortened again with every new edge checked at 1° / 1 mm (a tool corner
/// grazing an obstacle between two 1° samples: shortcuts hug obstacles) and the pieces of
/// every cut edge checked as well (a piece is sampled anew from the cut, so the final
/// check meets points the whole edge's samples stepped over); when that fails too, the
/// search runs again with every edge checked at 1° / 1 mm, and so is its shortcutting.
pub fn plan(
    problem: &Problem,
    start: &[f64],
    goals: &[Vec<f64>],
    budget: usize,
    seed: u64,
) -> Result<Planned, Exhausted> {
    let mut space = Space::new(problem);
    let mut samples = 0;
    let mut connected = false;
    for fine in [false, true] {
        space.fine = fine;
        let mut rng = SplitMix64::new(seed);
        let (found, drawn) = rrt::rrt_connect(&mut space, start, goals, budget, &mut rng);
        samples += drawn;
        let Some(raw) = found else {
            break;
        };
        connected = true;
        // Shortened as the search checked (quick, and enough for most paths); when the
        // result fails the final check, shortened again at 1° / 1 mm, the cut edges'
        // pieces checked too ([`Space::shortcuts_fine`]).
        for fine_shortcuts in [false, true] {
            if fine_shortcuts && fine {
                break;
            }
            space.shortcut_fine = fine_shortcuts;
            let mut shortcut_rng = rng.clone();
            let path = rrt::shortcut(&mut space, raw.clone(), &mut shortcut_rng);
            if let Ok(checked) = check_path(problem, &path) {
                let last = path.last().cloned().unwrap_or_default();
                let goal = goals.iter().position(|g| *g == last).unwrap_or(0);
                return Ok(Planned {
                    path,
                    goal,
                    samples,
                    checks: space.checks + checked,
                    checked,
                });
            }
        }
    }
    Err(Exhausted {
        samples,
        checks: space.checks,
        connected,
    })
}

/// The samples of a path (start first) at which it is checked: every segment sampled so
/// that no joint moves more than 1° and the TCP no more than 1 mm between two.
fn fine_samples(model: &RobotModel, tcp: &Pose, path: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut samples: Vec<Vec<f64>> = vec![path[0].clone()];
    for w in path.windows(2) {
        let coarse = joint_samples(&w[0], &w[1], EDGE_STEP_RAD);
        for pair in coarse.windows(2) {
            refine(model, tcp, &pair[0], &pair[1], 0, &mut samples);
        }
    }
    samples
}

/// The verification of a path (start first): every segment sampled so that no joint moves
/// more than 1° and the TCP no more than 1 mm between two samples, each sample checked for
/// joint limits and collisions. The samples checked, or the first contact with its
/// fraction along the whole path.
pub fn check_path(problem: &Problem, path: &[Vec<f64>]) -> Result<usize, CheckFailure> {
    let model = problem.world.model();
    let samples = fine_samples(model, &problem.tcp, path);
    for (i, q) in samples.iter().enumerate() {
        if let Some((j, v)) = model.first_limit_violation(q, 1e-9) {
            return Err(CheckFailure::Limit {
                joint: j,
                value: v,
                fraction: i as f64 / (samples.len() - 1).max(1) as f64,
            });
        }
    }
    match problem
        .world
        .first_collision_along(&samples, problem.held, problem.ignore)
    {
        Ok(None) => Ok(samples.len()),
        Ok(Some(hit)) => Err(CheckFailure::Collision(hit)),
        Err(e) => Err(CheckFailure::Kinematics(e.to_string())),
    }
}

/// Why a planned path failed its check.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckFailure {
    Collision(PathContact),
    Limit {
        joint: usize,
        value: f64,
        fraction: f64,
    },
    Kinematics(String),
}

/// Appends the samples after `a` up to `b`, halving the segment until the TCP moves at
/// most 1 mm per sample (at most 2⁸ pieces per 1° segment).
fn refine(
    model: &RobotModel,
    tcp: &Pose,
    a: &[f64],
    b: &[f64],
    depth: u32,
    out: &mut Vec<Vec<f64>>,
) {
    let at = |q: &[f64]| model.fk(q).ok().map(|f| (f * tcp).translation.vector);
    refine_between((a, at(a)), (b, at(b)), depth, out, &at);
}

type TcpAt<'a> = dyn Fn(&[f64]) -> Option<nalgebra::Vector3<f64>> + 'a;

fn refine_between(
    a: (&[f64], Option<nalgebra::Vector3<f64>>),
    b: (&[f64], Option<nalgebra::Vector3<f64>>),
    depth: u32,
    out: &mut Vec<Vec<f64>>,
    at: &TcpAt,
) {
    let far = match (a.1, b.1) {
        (Some(x), Some(y)) => (x - y).norm() > TCP_STEP_M,
        _ => false,
    };
    if far && depth < MAX_HALVINGS {
        let mid: Vec<f64> = a.0.iter().zip(b.0).map(|(x, y)| (x + y) / 2.0).collect();
        let pm = at(&mid);
        refine_between(a, (&mid, pm), depth + 1, out, at);
        refine_between((&mid, pm), b, depth + 1, out, at);
    } else {
        out.push(b.0.to_vec());
    }
}

/// The cost of a path (start first): its joint travel weighted by the joints' speeds, the
/// time at full joint speed, segment by segment (`Σ maxᵢ |Δqᵢ| / vᵢ`). Acceleration is left
/// out: it would charge every via point a stop, which blending removes, and a norm keeps
/// the bound the goal choice relies on (no path is cheaper than the direct move to the
/// same goal).
pub fn path_cost(model: &RobotModel, path: &[Vec<f64>]) -> f64 {
    path.windows(2)
        .map(|w| {
            model
                .joints
                .iter()
                .zip(w[0].iter().zip(&w[1]))
                .map(|(j, (a, b))| {
                    let v = j.limits.velocity;
                    let v = if v.is_finite() && v > 0.0 { v } else { 1.0 };
                    (b - a).abs() / v
                })
                .fold(0.0, f64::max)
        })
        .sum()
}

#[cfg(test)]
mod tests;
