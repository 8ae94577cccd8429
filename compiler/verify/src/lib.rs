//! Geometric verification: the pass after symbolic verification.
//!
//! For every motion of every step it computes the TCP target in the cell, solves inverse
//! kinematics from the previous joint state (least joint travel), checks linear moves
//! sample by sample (at most 1 mm and 0.5° apart: no branch flip, no singularity) and joint
//! moves by interpolation, checks every sample for collisions of links, tool and held
//! object against the cell and the robot itself, checks the payload when an object is
//! attached, and resolves goal-region placements by sampling. The chosen solutions are
//! written into the IR. Failures are diagnostics at the user's statement.
//!
//! Architecture invariant: the pass reads the symbolic IR and writes only the `solution`
//! and `region_choice` fields; it never changes steps or world states.

mod catalog;
/// Step-by-step verification from a saved state (the REPL verifies each new command only).
pub mod incremental;
pub mod scene;

use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_geometry::ik::{IkOptions, IkOutcome, Unreachable};
use robotc_geometry::path::{LinearMoveFailure, LinearMoveOptions};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::{CollisionWorld, PartId, RobotModel, ToolModel};
use robotc_sema::ir::{Ir, Motion, PoseRecord, Solution, Step, Target, TaskIr, Value};
use robotc_sema::model::Program;
use scene::Scene;
use std::rc::Rc;

pub use catalog::ShippedCatalog;
pub use scene::pose_record;

/// Verifies every task of `ir` for the cell's robot (or `robot_override`).
pub fn verify(p: &Program, ir: &mut Ir, robot_override: Option<&str>) -> Vec<Diagnostic> {
    verify_with_scenes(p, ir, robot_override).0
}

/// As [`verify`], also returning, for each task that verified to its end, every object's
/// pose in the cell after its last step (the prediction the runtime's tests compare with).
pub fn verify_with_scenes(
    p: &Program,
    ir: &mut Ir,
    robot_override: Option<&str>,
) -> (Vec<Diagnostic>, Vec<Option<Vec<PoseRecord>>>) {
    let mut diags = Vec::new();
    let mut scenes = Vec::new();
    if ir.tasks.is_empty() {
        return (diags, scenes);
    }
    let Some(robot) = p.robots.first() else {
        let span = ir.tasks[0].span;
        diags.push(
            Diagnostic::error(
                codes::NO_ROBOT,
                "the cell has no robot to verify the tasks with",
                span,
            )
            .with_help(
                "declare one in the cell: `robot arm: abb_irb140 at [0, 0, 0] mm { tool ... }`",
            ),
        );
        return (diags, scenes);
    };
    if p.robots.len() > 1 && robot_override.is_none() {
        diags.push(
            Diagnostic::error(
                codes::NO_ROBOT,
                "the cell has several robots; tasks are verified for one",
                p.robots[1].span,
            )
            .with_help("remove the others, or choose one with `--robot`"),
        );
        return (diags, scenes);
    }
    let (model, tool) = match robot_models(robot, robot_override) {
        Ok(m) => m,
        Err(e) => {
            diags.push(Diagnostic::error(codes::NO_ROBOT, e, robot.model_span));
            return (diags, scenes);
        }
    };
    for task in &mut ir.tasks {
        let mut v = TaskVerifier::new(p, &model, tool.as_ref(), robot);
        let complete = v.task(task, &mut diags);
        scenes.push(complete.then(|| v.scene.poses().iter().map(pose_record).collect()));
    }
    (diags, scenes)
}

/// The models a cell robot is verified and simulated with: its robot model (or
/// `robot_override`, `--robot`) and its tool's shipped model, if the tool has one. The one
/// loader, for the verifier, the simulator, the REPL and the scene view; `Err` says why the
/// robot model cannot be loaded.
pub fn robot_models(
    robot: &robotc_sema::model::Robot,
    robot_override: Option<&str>,
) -> Result<(RobotModel, Option<ToolModel>), String> {
    let name = robot_override.unwrap_or(&robot.model);
    let model = RobotModel::shipped(name)
        .map_err(|e| format!("robot model `{name}` cannot be loaded: {e}"))?;
    let tool = robot
        .tool
        .as_ref()
        .and_then(|t| ToolModel::shipped(&t.model).ok());
    Ok((model, tool))
}

struct TaskVerifier<'a> {
    p: &'a Program,
    model: &'a RobotModel,
    tool: Option<&'a ToolModel>,
    robot_name: String,
    /// Robot base in the cell frame.
    base: Pose,
    /// TCP in the flange frame.
    tcp: Pose,
    tool_mass: f64,
    q: Vec<f64>,
    scene: Scene,
    /// The held object and its pose in the TCP frame.
    held: Option<(usize, Pose)>,
    /// The last collision world built, with what it was built from: the motions of a
    /// step (and consecutive steps) mostly see the same obstacles at the same poses, so
    /// the world (shapes, obstacle tree) is built once per scene state and reused.
    world_cache: std::cell::RefCell<Option<CachedWorld<'a>>>,
}

/// A collision world and everything it is a function of besides the verifier's constants
/// (program, model, tool, base): the obstacles with their poses and the involved objects.
struct CachedWorld<'m> {
    objects: Vec<(usize, Pose)>,
    involved: Vec<usize>,
    world: Rc<StepWorld<'m>>,
}

/// A step's collision world and its ignored pairs.
type StepWorld<'m> = (CollisionWorld<'m>, Vec<(PartId, PartId)>);

/// A failure of one motion, turned into a diagnostic by the caller.
struct Failure {
    code: robotc_diagnostics::Code,
    message: String,
    help: Option<String>,
    note: Option<String>,
}

impl<'a> TaskVerifier<'a> {
    fn new(
        p: &'a Program,
        model: &'a RobotModel,
        tool: Option<&'a ToolModel>,
        robot: &robotc_sema::model::Robot,
    ) -> Self {
        let base = pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy);
        let (tcp, tool_mass) = match &robot.tool {
            Some(t) => (pose::from_xyz_rpy(t.tcp.xyz, t.tcp.rpy), t.mass),
            None => (Pose::identity(), 0.0),
        };
        TaskVerifier {
            p,
            model,
            tool,
            robot_name: format!("{} ({})", robot.name, model.name()),
            base,
            tcp,
            tool_mass,
            q: model.home(),
            scene: Scene::new(p),
            held: None,
            world_cache: std::cell::RefCell::new(None),
        }
    }

    /// Verifies one task; `false` when a step failed (the task stops there).
    fn task(&mut self, task: &mut TaskIr, diags: &mut Vec<Diagnostic>) -> bool {
        self.scene.reset(self.p, &task.initial);
        for step in &mut task.steps {
            if let Err(f) = self.step(step) {
                let what = &step.skill;
                let d = Diagnostic::error(f.code, f.message, step.span)
                    .with_primary_message(format!(
                        "this `{what}` cannot be executed by {}",
                        self.robot_name
                    ))
                    .with_help_opt(f.help);
                let d = match f.note {
                    Some(n) => d.with_note(n),
                    None => d,
                };
                // A task run from another task fails at the same statement: say it once.
                if !diags.contains(&d) {
                    diags.push(d);
                }
                // Later steps start from a state the robot never reached: stop this task.
                return false;
            }
        }
        true
    }

    fn tcp_now(&self) -> Pose {
        self.base * self.model.fk(&self.q).unwrap_or_else(|_| Pose::identity()) * self.tcp
    }

    fn step(&mut self, step: &mut Step) -> Result<(), Failure> {
        let involved = involved_objects(self.p, step);
        let region_pose = match step.motions.iter().find_map(|m| match m.motion.target() {
            Some(Target::Place {
                object,
                location: Value::Region(r),
            }) => Some((*object, *r)),
            _ => None,
        }) {
            Some((o, r)) => {
                let chosen = self.choose_region_pose(o, r, step)?;
                step.region_choice = Some(pose_record(&chosen));
                Some(chosen)
            }
            None => None,
        };
        for node in &mut step.motions {
            let describe = match node.motion.target() {
                Some(t) => user_target(self.p, t),
                None => "the retract point".to_string(),
            };
            let motion_text = robotc_sema::print::motion(self.p, &node.motion);
            let skill_name = node.skill.clone();
            let sol = (|| -> Result<Option<Solution>, Failure> {
                Ok(match &node.motion {
                    Motion::Approach { target, distance_m } => {
                        let t = self.target(target, region_pose)?
                            * pose::from_xyz_rpy([0.0, 0.0, -distance_m], [0.0; 3]);
                        Some(self.joint_move(&t, &describe, &involved)?)
                    }
                    Motion::MoveJoint { target, .. } => {
                        let t = self.target(target, region_pose)?;
                        Some(self.joint_move(&t, &describe, &involved)?)
                    }
                    Motion::MoveLinear { target, .. } | Motion::GuardedMove { target, .. } => {
                        let t = self.target(target, region_pose)?;
                        Some(self.linear_move(&t, &describe, &involved)?)
                    }
                    Motion::Retract { distance_m } => {
                        let t =
                            self.tcp_now() * pose::from_xyz_rpy([0.0, 0.0, -distance_m], [0.0; 3]);
                        Some(self.linear_move(&t, &describe, &involved)?)
                    }
                    Motion::Attach { object } => {
                        let m = self.p.objects[*object].mass();
                        let rated = self.model.info.rated_payload_kg;
                        if self.tool_mass + m > rated + 1e-9 {
                            return Err(Failure {
                            code: codes::PAYLOAD,
                            message: format!(
                                "{} would carry {:.2} kg (tool {:.2} kg + {} {:.2} kg), its rated payload is {:.2} kg",
                                self.robot_name,
                                self.tool_mass + m,
                                self.tool_mass,
                                self.p.objects[*object].name,
                                m,
                                rated
                            ),
                            help: Some("use a lighter tool, a robot with a larger payload, or split the load".into()), note: None,
                        });
                        }
                        let rel = self.tcp_now().inverse() * self.scene.pose(*object);
                        self.held = Some((*object, rel));
                        self.scene.hold(*object);
                        None
                    }
                    Motion::Detach { object } => {
                        if let Some((o, rel)) = self.held.take() {
                            let at = self.tcp_now() * rel;
                            self.scene.release(o, at);
                        } else {
                            self.scene.release(*object, self.scene.pose(*object));
                        }
                        None
                    }
                    Motion::Open
                    | Motion::Close
                    | Motion::Wait { .. }
                    | Motion::WaitForce { .. }
                    | Motion::Rotate { .. } => None,
                })
            })();
            let sol = sol.map_err(|mut f| {
                f.note = Some(format!("while `{motion_text}` of `{skill_name}`"));
                f
            })?;
            node.solution = sol.map(Box::new);
        }
        for (o, l) in step.post.loc.iter().enumerate() {
            self.scene.set_loc(o, *l);
        }
        Ok(())
    }

    /// The TCP pose (cell frame) a target asks for.
    fn target(&self, t: &Target, region_pose: Option<Pose>) -> Result<Pose, Failure> {
        Ok(target_pose(
            self.p,
            &self.scene,
            self.held,
            &|| self.tcp_now(),
            t,
            region_pose,
        ))
    }

    /// IK seeded at the current joints. The numeric solver is bounded by its attempts and
    /// iterations, not by wall-clock time, so verification gives the same answer on a busy
    /// machine as on an idle one (and the backends the same bytes).
    fn ik_options(&self) -> IkOptions {
        IkOptions {
            time_limit: std::time::Duration::from_secs(3600),
            ..IkOptions::seeded(&self.q)
        }
    }

    fn flange_in_base(&self, tcp_world: &Pose) -> Pose {
        self.base.inverse() * tcp_world * self.tcp.inverse()
    }

    /// The collision world of the current scene state: the cached one when the obstacles,
    /// their poses and the involved objects are exactly those it was built from.
    fn world(&self, involved: &[usize]) -> Rc<StepWorld<'a>> {
        let objects = self.scene.obstacles(self.p, self.held.map(|h| h.0));
        if let Some(c) = self.world_cache.borrow().as_ref() {
            if c.objects == objects && c.involved == involved {
                return c.world.clone();
            }
        }
        let world = Rc::new(cell_collision_world(
            self.p, self.model, self.tool, &self.base, &objects, involved,
        ));
        *self.world_cache.borrow_mut() = Some(CachedWorld {
            objects,
            involved: involved.to_vec(),
            world: world.clone(),
        });
        world
    }

    fn held_shape(&self) -> Option<robotc_geometry::Attached> {
        let (o, rel) = self.held?;
        held_attached(self.p, o, &self.tcp, &rel)
    }

    fn ik_fail(&self, outcome: &IkOutcome, describe: &str) -> Failure {
        match outcome {
            IkOutcome::Unreachable { reason } => unreachable_failure(reason, describe, &self.robot_name),
            _ => Failure {
                code: codes::NO_IK_SOLUTION,
                message: format!("no joint solution found for {describe} on {} (the numeric solver did not converge)", self.robot_name),
                help: Some("move the target toward the middle of the workspace or use another grasp".into()), note: None,
            },
        }
    }

    fn joint_move(
        &mut self,
        tcp_world: &Pose,
        describe: &str,
        involved: &[usize],
    ) -> Result<Solution, Failure> {
        let flange = self.flange_in_base(tcp_world);
        let outcome = self.model.ik(&flange, &self.ik_options());
        let IkOutcome::Solved { solutions } = &outcome else {
            return Err(self.ik_fail(&outcome, describe));
        };
        let step_world = self.world(involved);
        let (world, ignore) = (&step_world.0, &step_world.1);
        let held = self.held_shape();
        let mut last_err = None;
        // Nearest first; the first collision-free joint path wins.
        for s in solutions.iter().take(8) {
            let path = match robotc_geometry::interpolate_joint_move(
                self.model,
                &self.q,
                &s.joints,
                1f64.to_radians(),
            ) {
                Ok(p) => p,
                Err(e) => {
                    last_err = Some(Failure {
                        code: codes::NO_IK_SOLUTION,
                        message: e.to_string(),
                        help: None,
                        note: None,
                    });
                    continue;
                }
            };
            match world.first_collision_along(&path.samples, held.as_ref(), ignore) {
                Ok(None) => {
                    self.q = s.joints.clone();
                    return Ok(Solution {
                        tcp_world: pose_record(tcp_world),
                        flange_in_base: pose_record(&flange),
                        joints_rad: s.joints.clone(),
                        config: s.config.clone(),
                        samples_checked: path.samples.len(),
                    });
                }
                Ok(Some(hit)) => {
                    let pct = path.fractions[hit.index] * 100.0;
                    last_err = Some(Failure {
                        code: codes::COLLISION,
                        message: format!(
                            "the {} hits {} at {pct:.0} % of the move to {describe}",
                            hit.contact.a_name, hit.contact.b_name
                        ),
                        help: Some(
                            "move the obstacle, or change the order so the path is clear".into(),
                        ),
                        note: None,
                    });
                }
                Err(e) => {
                    last_err = Some(Failure {
                        code: codes::NO_IK_SOLUTION,
                        message: e.to_string(),
                        help: None,
                        note: None,
                    })
                }
            }
        }
        Err(last_err.unwrap_or_else(|| self.ik_fail(&outcome, describe)))
    }

    fn linear_move(
        &mut self,
        tcp_world: &Pose,
        describe: &str,
        involved: &[usize],
    ) -> Result<Solution, Failure> {
        let target_base = self.base.inverse() * tcp_world;
        let opts = LinearMoveOptions {
            tcp: self.tcp,
            ..LinearMoveOptions::default()
        };
        let step_world = self.world(involved);
        let (world, ignore) = (&step_world.0, &step_world.1);
        let held = self.held_shape();
        match robotc_geometry::check_linear_move_collision_free(
            world,
            &self.q,
            &target_base,
            &opts,
            held.as_ref(),
            ignore,
        ) {
            Ok(path) => {
                let end = path
                    .samples
                    .last()
                    .cloned()
                    .unwrap_or_else(|| self.q.clone());
                self.q = end.clone();
                Ok(Solution {
                    tcp_world: pose_record(tcp_world),
                    flange_in_base: pose_record(&self.flange_in_base(tcp_world)),
                    config: self.model.configuration(&end),
                    joints_rad: end,
                    samples_checked: path.samples.len(),
                })
            }
            Err(e) => {
                let pct = e.fraction * 100.0;
                Err(match e.failure {
                    LinearMoveFailure::Unreachable { reason } => {
                        let mut f = unreachable_failure(&reason, describe, &self.robot_name);
                        f.message = format!("{} (at {pct:.0} % of the move)", f.message);
                        f
                    }
                    LinearMoveFailure::Collision { contact } => Failure {
                        code: codes::COLLISION,
                        message: format!("the {} hits {} at {pct:.0} % of the move to {describe}", contact.a_name, contact.b_name),
                        help: Some("move the obstacle, or change the order so the path is clear".into()), note: None,
                    },
                    LinearMoveFailure::NoSolutionFound => Failure {
                        code: codes::NO_IK_SOLUTION,
                        message: format!("no joint solution found at {pct:.0} % of the move to {describe} on {}", self.robot_name),
                        help: None, note: None,
                    },
                    other => Failure {
                        code: codes::PATH_BLOCKED,
                        message: format!("the move to {describe} cannot be followed by {}: {}", self.robot_name, robotc_geometry::LinearMoveError { fraction: e.fraction, failure: other }),
                        help: Some("approach from another direction, or move the target away from the robot's base axis".into()), note: None,
                    },
                })
            }
        }
    }

    /// Seed 001: sample the region's positions and free rotations, preferring samples that
    /// succeeded before; the first whose place and approach poses are reachable wins.
    fn choose_region_pose(&mut self, o: usize, r: usize, step: &Step) -> Result<Pose, Failure> {
        let candidates = self.scene.region_candidates(self.p, r, o);
        let mut reasons: Vec<String> = Vec::new();
        for c in &candidates {
            if let Some(other) = self.scene.overlapping_in_region(self.p, r, o, c) {
                reasons.push(format!("{} is already there", self.p.objects[other].name));
                continue;
            }
            let rel = match self.held {
                Some((h, rel)) if h == o => rel,
                _ => {
                    let g = self.p.objects[o].props.grasps.first();
                    g.map(|g| pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy))
                        .unwrap_or_else(Pose::identity)
                        .inverse()
                }
            };
            let tcp = c * rel.inverse();
            let flange = self.flange_in_base(&tcp);
            match self.model.ik(&flange, &self.ik_options()) {
                IkOutcome::Solved { .. } => {
                    let above = self
                        .flange_in_base(&(pose::from_xyz_rpy([0.0, 0.0, 0.05], [0.0; 3]) * tcp));
                    if matches!(
                        self.model.ik(&above, &self.ik_options()),
                        IkOutcome::Solved { .. }
                    ) {
                        return Ok(*c);
                    }
                    reasons.push("its approach is out of reach".into());
                }
                other => reasons.push(self.ik_fail(&other, "place").message),
            }
        }
        let region = &self.p.regions[r];
        let mut f = Failure {
            code: codes::NO_PLACEMENT,
            message: format!(
                "no pose in region `{}` can be reached by {} for `{}` ({} samples tried)",
                region.name,
                self.robot_name,
                step.skill,
                candidates.len()
            ),
            help: Some("move the region closer to the robot or enlarge it".into()),
            note: None,
        };
        if let Some(first) = reasons.first() {
            f.message.push_str(&format!("; e.g. {first}"));
        }
        Err(f)
    }
}

/// The collision world of a step: the robot with its tool, and every object that can be hit
/// (`objects`: object and its pose in the cell). Intended contacts are ignored pairs: tool
/// and held part against the objects the step touches (`involved`), and the robot's base
/// against what it stands on. Shared by the verifier and the runtime's path monitor, so
/// both test the same pairs.
pub fn cell_collision_world<'m>(
    p: &Program,
    model: &'m RobotModel,
    tool: Option<&ToolModel>,
    base: &Pose,
    objects: &[(usize, Pose)],
    involved: &[usize],
) -> (CollisionWorld<'m>, Vec<(PartId, PartId)>) {
    let mut w = CollisionWorld::new(model);
    if let Some(t) = tool {
        w.set_tool(&t.attached("tool"));
    }
    let mut ignore = Vec::new();
    for (o, at) in objects {
        let Some((prim, centre)) = scene::shape_of(&p.objects[*o]) else {
            continue;
        };
        let Ok(idx) = w.add_obstacle(&p.objects[*o].name, prim, base.inverse() * at * centre)
        else {
            continue;
        };
        if involved.contains(o) {
            // The contacts a skill intends: fingers and the grasped part, the part and
            // its support at release.
            ignore.push((PartId::Tool, PartId::Obstacle(idx)));
            ignore.push((PartId::Held, PartId::Obstacle(idx)));
        }
        if scene::supports_robot(p, *o, at, base) {
            ignore.push((PartId::Link(0), PartId::Obstacle(idx)));
        }
    }
    (w, ignore)
}

/// The collision shape of a held object `o`, at `rel` in the TCP frame (`tcp`: the TCP in
/// the flange frame).
pub fn held_attached(
    p: &Program,
    o: usize,
    tcp: &Pose,
    rel: &Pose,
) -> Option<robotc_geometry::Attached> {
    let (prim, centre) = scene::shape_of(&p.objects[o])?;
    Some(robotc_geometry::Attached {
        name: p.objects[o].name.clone(),
        shapes: vec![robotc_geometry::collision::LinkShape {
            name: p.objects[o].name.clone(),
            primitive: prim,
            pose: tcp * rel * centre,
        }],
    })
}

/// A target as the user thinks of it: the object or place, not the skill's waypoint.
fn user_target(p: &Program, t: &Target) -> String {
    match t {
        Target::Grasp { object, .. } => p.objects[*object].name.clone(),
        Target::Place { location, .. } => robotc_sema::print::value(p, location),
        Target::Above { target, height_m } => format!(
            "the point {:.0} mm above {}",
            height_m * 1000.0,
            user_target(p, target)
        ),
        Target::Hand { operator } => format!("the hand of {}", p.objects[*operator].name),
        Target::Here => "the current position".into(),
    }
}

/// Objects a step touches on purpose: its object arguments, the owners of its slot
/// arguments, and what they stand on.
pub fn involved_objects(p: &Program, step: &Step) -> Vec<usize> {
    let mut out = Vec::new();
    for a in &step.args {
        match a {
            Value::Object(o) => out.push(*o),
            Value::Slot(s) => out.push(p.slots[*s].owner),
            Value::Region(r) => match p.regions[*r].parent {
                robotc_sema::model::Parent::Object(x) => out.push(x),
                robotc_sema::model::Parent::Slot(s) => out.push(p.slots[s].owner),
                robotc_sema::model::Parent::World => {}
            },
            _ => {}
        }
    }
    let direct = out.clone();
    for o in direct {
        for w in [&step.pre, &step.post] {
            match w.loc.get(o) {
                Some(robotc_sema::world::Loc::Slot(s)) => out.push(p.slots[*s].owner),
                Some(robotc_sema::world::Loc::On(x)) => out.push(*x),
                _ => {}
            }
        }
        // Objects standing on a touched object are touched too (a stack moves together).
        for (i, l) in step.pre.loc.iter().enumerate() {
            if matches!(l, robotc_sema::world::Loc::Slot(s) if p.slots[*s].owner == o)
                || *l == robotc_sema::world::Loc::On(o)
            {
                out.push(i);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

fn unreachable_failure(reason: &Unreachable, describe: &str, robot: &str) -> Failure {
    match reason {
        Unreachable::OutOfReach { measured_from, distance_m, reach_m } => Failure {
            code: codes::OUT_OF_REACH,
            message: format!(
                "{describe} is out of reach for {robot}: {:.0} mm from {measured_from}, the reach is {:.0} mm",
                distance_m * 1000.0,
                reach_m * 1000.0
            ),
            help: Some(format!("move it at least {:.0} mm closer to the robot", (distance_m - reach_m) * 1000.0 + 1.0)), note: None,
        },
        Unreachable::TooClose { measured_from, distance_m, min_m } => Failure {
            code: codes::OUT_OF_REACH,
            message: format!(
                "{describe} is too close for {robot}: {:.0} mm from {measured_from}, the arm folds to {:.0} mm at best",
                distance_m * 1000.0,
                min_m * 1000.0
            ),
            help: Some("move it farther from the robot's base".into()), note: None,
        },
        Unreachable::JointLimit { joint, needed_rad, lower_rad, upper_rad, .. } => Failure {
            code: codes::JOINT_LIMIT,
            message: format!(
                "{describe} cannot be reached by {robot}: joint {joint} would need {:.0}°, its limit is {}",
                needed_rad.to_degrees(),
                robotc_geometry::ik::format_limits(*lower_rad, *upper_rad)
            ),
            help: Some("rotate the object, or give its kind another grasp".into()), note: None,
        },
    }
}

/// For callers that only need to know whether a pose record is a real pose.
pub fn is_valid(p: &PoseRecord) -> bool {
    p.position_m
        .iter()
        .chain(&p.quaternion_wxyz)
        .all(|v| v.is_finite())
}

/// The TCP pose (cell frame) a target asks for in `scene`: a grasp on the object's frame,
/// a place with the held object's pose in the TCP frame (`held`; else its first grasp),
/// a height above another target, the operator's hand from above, or `here` (the current
/// TCP, asked only then). `region_pose` is the object's pose in a goal region when the location is one.
/// The one composition of targets, used by the verifier and the scene view.
pub fn target_pose(
    p: &Program,
    scene: &Scene,
    held: Option<(usize, Pose)>,
    tcp_now: &dyn Fn() -> Pose,
    t: &Target,
    region_pose: Option<Pose>,
) -> Pose {
    match t {
        Target::Grasp { object, grasp } => {
            let g = p.objects[*object]
                .props
                .grasps
                .iter()
                .find(|g| *g.name == **grasp)
                .map(|g| pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy))
                .unwrap_or_else(Pose::identity);
            scene.pose(*object) * g
        }
        Target::Place { object, location } => {
            let obj_at = match location {
                Value::Region(_) => region_pose.unwrap_or_else(Pose::identity),
                other => scene.location_pose(p, other),
            };
            let rel = match held {
                Some((o, rel)) if o == *object => rel,
                _ => {
                    let g = p.objects[*object].props.grasps.first();
                    g.map(|g| pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy))
                        .unwrap_or_else(Pose::identity)
                        .inverse()
                }
            };
            obj_at * rel.inverse()
        }
        Target::Above { target, height_m } => {
            pose::from_xyz_rpy([0.0, 0.0, *height_m], [0.0; 3])
                * target_pose(p, scene, held, tcp_now, target, region_pose)
        }
        Target::Hand { operator } => {
            let at = scene.pose(*operator);
            pose::from_xyz_rpy(
                [at.translation.x, at.translation.y, at.translation.z],
                [std::f64::consts::PI, 0.0, 0.0],
            )
        }
        Target::Here => tcp_now(),
    }
}
