//! The verifier's side of planning: a joint move whose every direct path collides gets a
//! planned path around the obstacle, checked at 1° / 1 mm, recorded as `planned` in the
//! IR; when none is found within the cell's budget, E0760 says what blocks the direct
//! path and how long planning searched.

use super::{path_cost, plan, Planned, Problem, DEFAULT_BUDGET, SEED};
use crate::{pose_record, Failure, TaskVerifier};
use robotc_diagnostics::registry as codes;
use robotc_geometry::{JointSolution, PartId, PathContact, Pose};
use robotc_sema::ir::{PlannedPath, Solution};

impl TaskVerifier<'_> {
    /// A planned joint move to one of `solutions` (the IK branches, nearest first) whose
    /// direct moves collide (`hit`: what the nearest one hits).
    ///
    /// With `alternative` (the time of a collision-free direct move to a farther branch),
    /// a planned path is returned only when it is quicker, and `None` otherwise: the
    /// caller then takes the direct move. Without it, every direct move collides: the
    /// result is the quickest planned path, or E0760 when none is found within the
    /// budget, and `None` only when there is nothing to plan to (the start or every goal
    /// configuration itself collides, which the caller reports as the collision it is).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn plan_joint_move(
        &mut self,
        flange: &Pose,
        tcp_world: &Pose,
        solutions: &[JointSolution],
        alternative: Option<f64>,
        hit: &PathContact,
        describe: &str,
        involved: &[usize],
    ) -> Option<Result<Solution, Failure>> {
        let step_world = self.world(involved);
        let (world, ignore) = (&step_world.0, &step_world.1);
        let held = self.held_shape();
        let free = |q: &[f64]| matches!(world.first_collision(q, held.as_ref(), ignore), Ok(None));
        if !free(&self.q) {
            return None;
        }
        let goals: Vec<&JointSolution> = solutions
            .iter()
            .take(8)
            .filter(|s| free(&s.joints))
            .collect();
        if goals.is_empty() {
            return None;
        }
        let problem = Problem {
            world,
            held: held.as_ref(),
            ignore,
            tcp: self.tcp,
        };
        let budget = self.p.planning_budget.unwrap_or(DEFAULT_BUDGET);
        let start = self.q.clone();
        let goal_joints: Vec<Vec<f64>> = goals.iter().map(|s| s.joints.to_vec()).collect();
        let direct = format!(
            "the {} hits {} at {:.0} % of the direct move",
            hit.contact.a_name,
            hit.contact.b_name,
            hit.fraction * 100.0
        );
        let avoids = match hit.contact.b {
            PartId::Obstacle(_) => hit.contact.b_name.clone(),
            _ => format!("the robot's {}", hit.contact.b_name),
        };
        // The quickest planned path so far: (time, path, goal).
        let mut best: Option<(f64, Planned, usize)> = None;
        if alternative.is_none() {
            // One search toward every goal at once finds a path if any is found within
            // the budget.
            let started = std::time::Instant::now();
            match plan(&problem, &start, &goal_joints, budget, SEED) {
                Ok(p) => {
                    let g = p.goal;
                    best = Some((path_cost(self.model, &p.path), p, g));
                }
                Err(e) => {
                    let ms = started.elapsed().as_secs_f64() * 1e3;
                    return Some(Err(Failure {
                        code: codes::NO_PATH_PLANNED,
                        message: format!(
                            "no collision-free path to {describe}: {direct}, and planning gave up after {} sample{} ({ms:.0} ms)",
                            e.samples,
                            if e.samples == 1 { "" } else { "s" }
                        ),
                        help: Some(format!(
                            "move {avoids} or the target, or raise the cell's budget (`planning budget {}`)",
                            budget.saturating_mul(4)
                        )),
                        notes: vec![format!(
                            "planned toward {} joint solution{} of {describe}",
                            goal_joints.len(),
                            if goal_joints.len() == 1 { "" } else { "s" }
                        )],
                    }));
                }
            }
        }
        // Then each goal on its own, when even its direct time would beat the quickest
        // path so far (a planned path never takes less than the direct move to the same
        // goal): the cheapest path wins, ties by the solutions' order.
        for (gi, g) in goal_joints.iter().enumerate() {
            let limit = match (&best, alternative) {
                (Some((c, _, _)), Some(a)) => c.min(a),
                (Some((c, _, _)), None) => *c,
                (None, Some(a)) => a,
                (None, None) => f64::INFINITY,
            };
            if best.as_ref().is_some_and(|b| b.2 == gi)
                || path_cost(self.model, &[start.clone(), g.clone()]) >= limit
            {
                continue;
            }
            if let Ok(p) = plan(&problem, &start, std::slice::from_ref(g), budget, SEED) {
                let c = path_cost(self.model, &p.path);
                if c < limit {
                    best = Some((c, p, gi));
                }
            }
        }
        let (_, planned, gi) = best?;
        let checked = planned.checked;
        let goal = goals[gi];
        let n = planned.path.len();
        self.q = goal.joints.to_vec();
        Some(Ok(Solution {
            tcp_world: pose_record(tcp_world),
            flange_in_base: pose_record(flange),
            joints_rad: goal.joints.to_vec(),
            config: goal.config.clone(),
            samples_checked: checked,
            planned: Some(PlannedPath {
                vias_rad: planned.path[1..n - 1].to_vec(),
                avoids,
                direct_contact: direct,
                samples: planned.samples,
            }),
        }))
    }
}
