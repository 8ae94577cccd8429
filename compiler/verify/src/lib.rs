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
//! Architecture invariant: the pass writes a motion's `solution`, a step's
//! `region_choice` and `rejected`; the only other change to the IR is replacing the steps
//! of a task from an `any` choice on by sema's own lowering of the task with another
//! candidate forced (`choice`), or from an `achieve` on with a planned step excluded
//! (`achieve`), so every step and world state is still one sema made.

/// The plans of `achieve` filtered geometrically: a planned step that cannot be executed
/// is excluded and the goal planned again.
pub mod achieve;
/// `any KIND` choices resolved by geometric verification.
pub mod choice;
/// Step-by-step verification from a saved state (the REPL verifies each new command only).
pub mod incremental;
/// The per-step memo: a step whose inputs were verified before is not verified again.
pub mod memo;
mod paths;
/// Collision-free joint paths for free motions blocked on the direct path.
pub mod planning;
mod poses;
/// What the tool and the robot can do: stroke, grip, spindle, force sensing.
pub mod tool_check;

use robotc_cell::physics;
use robotc_cell::poses::{self as scene, pose_record, Scene};
use robotc_cell::{
    cell_collision_world, held_attached, intended_contacts, involved_objects, kept_collision_world,
    place_obstacles_since, robot_models, target_pose,
};
use robotc_diagnostics::{registry as codes, Diagnostic, SourceMap};
use robotc_geometry::ik::{IkOptions, IkOutcome, JointSolution, Unreachable};
use robotc_geometry::path::{LinearMoveFailure, LinearMoveOptions};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::{CollisionWorld, PartId, RobotModel, ToolModel};
use robotc_sema::ir::{Ir, Motion, PoseRecord, Solution, Step, Target, TaskIr, Value};
use robotc_sema::model::Program;
use std::rc::Rc;

pub use choice::Lowering;
pub use paths::PathReport;

/// Verifies every task of `ir` for the cell's robot (or `robot_override`). A step whose
/// `any` choice cannot be executed is lowered again with another candidate (the task's
/// later steps with it), so `ir` may come back with other choices than it went in with;
/// `map` is the source map the program was lowered with.
pub fn verify(
    p: &Program,
    map: &SourceMap,
    ir: &mut Ir,
    robot_override: Option<&str>,
) -> Vec<Diagnostic> {
    verify_with_scenes(p, map, ir, robot_override).0
}

/// As [`verify`], also returning, for each task that verified to its end, every object's
/// pose in the cell after its last step (the prediction the runtime's tests compare with).
pub fn verify_with_scenes(
    p: &Program,
    map: &SourceMap,
    ir: &mut Ir,
    robot_override: Option<&str>,
) -> (Vec<Diagnostic>, Vec<Option<Vec<PoseRecord>>>) {
    verify_hooked(p, map, ir, robot_override, memo::Hooks::default())
}

/// As [`verify`], with a memo of verified steps (an unchanged step is taken from it) and
/// a cancel flag; `None` when the run was cancelled (its partial result is dropped).
pub fn verify_with(
    p: &Program,
    map: &SourceMap,
    ir: &mut Ir,
    robot_override: Option<&str>,
    hooks: memo::Hooks,
) -> Option<Vec<Diagnostic>> {
    if let Some(m) = hooks.memo {
        m.begin_run();
    }
    let (diags, _) = verify_hooked(p, map, ir, robot_override, hooks);
    if hooks.cancelled() {
        return None;
    }
    if let Some(m) = hooks.memo {
        m.end_run();
    }
    Some(diags)
}

/// As [`verify`], also returning how the paths of each task were walked (a task without
/// branches has the one path of all its steps, not walked this way: an empty report).
pub fn verify_paths(
    p: &Program,
    map: &SourceMap,
    ir: &mut Ir,
    robot_override: Option<&str>,
) -> (Vec<Diagnostic>, Vec<PathReport>) {
    let mut reports = Vec::new();
    let (d, _) = verify_reporting(
        p,
        map,
        ir,
        robot_override,
        memo::Hooks::default(),
        &mut reports,
    );
    (d, reports)
}

fn verify_hooked(
    p: &Program,
    map: &SourceMap,
    ir: &mut Ir,
    robot_override: Option<&str>,
    hooks: memo::Hooks,
) -> (Vec<Diagnostic>, Vec<Option<Vec<PoseRecord>>>) {
    verify_reporting(p, map, ir, robot_override, hooks, &mut Vec::new())
}

fn verify_reporting(
    p: &Program,
    map: &SourceMap,
    ir: &mut Ir,
    robot_override: Option<&str>,
    hooks: memo::Hooks,
    reports: &mut Vec<PathReport>,
) -> (Vec<Diagnostic>, Vec<Option<Vec<PoseRecord>>>) {
    // The declared cell must be a world that can exist, tasks or not.
    let mut diags = physics::check_cell(p, map);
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
            diags.push(e.diagnostic());
            return (diags, scenes);
        }
    };
    // A robot held by something the cell does not declare (E0751), or standing inside an
    // object (E0750), cannot start any task: say so once, at the declarations, instead of
    // a collision at 0 % of every task's first move.
    let mut declared = Scene::new(p);
    declared.reset(p, &ir.tasks[0].initial);
    if let Some(d) = unsupported_robot(p, &model, robot, &declared)
        .or_else(|| layout_overlap(p, &model, tool.as_ref(), robot, &declared))
    {
        diags.push(d);
        return (diags, vec![None; ir.tasks.len()]);
    }
    // A named pose the arm cannot take is reported once, at its declaration, rather than
    // at every statement that moves to it.
    let pose_diags = poses::check_declared(p, &model, robot, 0);
    if !pose_diags.is_empty() {
        diags.extend(pose_diags);
        return (diags, vec![None; ir.tasks.len()]);
    }
    // Each diagnostic once, with the tasks it was reached through.
    let mut found: Vec<(Diagnostic, Vec<String>)> = Vec::new();
    let run = memo::Run::new(hooks, p, robot_override);
    for task in &mut ir.tasks {
        let mut task_diags = tool_check::check_task(p, &model, robot, task);
        let mut v = TaskVerifier::new(p, &model, tool.as_ref(), robot);
        v.incr = run;
        let lowering = p
            .tasks
            .iter()
            .find(|t| t.name == task.name && t.span == task.span)
            .map(|t| Lowering { map, task: t });
        let mut report = PathReport::default();
        let complete = if task.branches.is_empty() {
            v.task(task, lowering.as_ref(), &mut task_diags)
        } else {
            // Every path is verified; another `any` candidate means lowering the whole
            // task again (the paths split differently), see `paths_with_choices`.
            v.scene.reset(p, &task.initial);
            match v.paths_with_choices(task, map, lowering.as_ref(), &mut report) {
                Ok(()) => true,
                Err(d) => {
                    task_diags.push(d);
                    false
                }
            }
        };
        reports.push(report);
        // A task with branches ends in one state per path: no one prediction.
        let single = task.branches.is_empty();
        scenes
            .push((complete && single).then(|| v.scene.poses().iter().map(pose_record).collect()));
        for d in task_diags {
            match found.iter_mut().find(|(x, _)| *x == d) {
                Some((_, tasks)) => tasks.push(task.name.clone()),
                None => found.push((d, vec![task.name.clone()])),
            }
        }
    }
    diags.extend(found.into_iter().map(|(d, tasks)| match tasks.len() {
        1 => d,
        _ => d.with_note(format!("reached through the tasks {}", name_list(&tasks))),
    }));
    (diags, scenes)
}

/// A robot whose base does not stand on the floor or on a face of a declared object
/// (`poses::robot_stands`) is held by something the cell does not model, which
/// verification cannot keep the arm out of: E0751, at the robot's declaration.
fn unsupported_robot(
    p: &Program,
    model: &RobotModel,
    robot: &robotc_sema::model::Robot,
    scene: &Scene,
) -> Option<Diagnostic> {
    let base = pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy);
    let tol = p.tolerance();
    if scene::robot_stands(p, scene, &base, tol) {
        return None;
    }
    let origin = base.translation.vector;
    let z_mm = origin.z * 1000.0;
    let where_ = if origin.z.abs() > tol {
        format!(
            "its base is {:.0} mm {} the floor and on no face of an object",
            z_mm.abs(),
            if origin.z > 0.0 { "above" } else { "below" }
        )
    } else {
        "its base is on the floor but not upright".to_string()
    };
    let help = if origin.z > tol {
        format!(
            "declare what it stands on, e.g. `object pedestal: bench at [{:.0}, {:.0}, 0] mm {{ size [300, 300, {z_mm:.0}] mm }}`, or put the robot on the floor",
            origin.x * 1000.0,
            origin.y * 1000.0
        )
    } else {
        "put the robot on the floor (z = 0) or on a face of a declared object, its z axis pointing out of that face".to_string()
    };
    Some(
        Diagnostic::error(
            codes::ROBOT_UNSUPPORTED,
            format!(
                "robot `{}` ({}) stands on nothing: {where_}",
                robot.name,
                model.name()
            ),
            robot.span,
        )
        .with_primary_message(format!("robot `{}` is declared here", robot.name))
        .with_help(help),
    )
}

/// The robot at its home pose, in the declared cell: its base or another link inside an
/// object is a layout error (E0750) at the robot's declaration, naming the object.
fn layout_overlap(
    p: &Program,
    model: &RobotModel,
    tool: Option<&ToolModel>,
    robot: &robotc_sema::model::Robot,
    scene: &Scene,
) -> Option<Diagnostic> {
    let base = pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy);
    let objects = scene.obstacles(p, None);
    let (world, ignore) = cell_collision_world(p, model, tool, &base, &objects, &[]);
    let contact = world.first_collision(&model.home(), None, &ignore).ok()??;
    let PartId::Obstacle(_) = contact.b else {
        return None;
    };
    let o = p.object_named(&contact.b_name)?;
    let obj = &p.objects[o];
    let (what, help) = match contact.a {
        PartId::Link(0) => (
            format!(
                "the base of robot `{}` ({}) stands inside `{}`",
                robot.name,
                model.name(),
                obj.name
            ),
            "move the robot or the object so that they do not overlap; a robot standing on an object is placed on its top face",
        ),
        _ => (
            format!(
                "at its home pose, the {} of robot `{}` ({}) is inside `{}`",
                contact.a_name,
                robot.name,
                model.name(),
                obj.name
            ),
            "move the object away from the robot: every task starts from the home pose (docs/language.md, \"The robot's home pose\")",
        ),
    };
    Some(
        Diagnostic::error(codes::LAYOUT_OVERLAP, what, robot.span)
            .with_primary_message(format!("robot `{}` is declared here", robot.name))
            .with_label(obj.span, format!("`{}` is declared here", obj.name))
            .with_help(help),
    )
}

/// `a`, `b` and `c`.
fn name_list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => quoted.join(""),
    }
}

struct TaskVerifier<'a> {
    p: &'a Program,
    robot: &'a robotc_sema::model::Robot,
    /// The object and grasp the last motion to a grasp went to: what `attach` holds by.
    last_grasp: Option<(usize, String)>,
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
    /// The object the step's last linear move took to a place target, and the pose the
    /// place asked for: where its release records it (`poses::released_pose`). Cleared
    /// when a step begins, so it is no state between steps.
    placing: Option<(usize, Pose)>,
    /// The step's last linear move proven clear: a linear move straight back along it
    /// (a retract after the move down to a grasp or a place) takes its joint curve
    /// reversed (`check_linear_move_collision_free_after`). Cleared when a step begins
    /// and when the state is restored, so it is no state between steps.
    last_linear: robotc_geometry::LastLinear,
    /// The last collision world built, with what it was built from: the motions of a
    /// step (and consecutive steps) mostly see the same obstacles at the same poses, so
    /// the world (shapes, obstacle tree) is built once per scene state and reused.
    world_cache: std::cell::RefCell<Option<CachedWorld<'a>>>,
    /// The obstacles of the cached world, brought to the scene of the next one (only the
    /// objects that moved, came or went are built again).
    kept_obstacles: std::cell::RefCell<std::sync::Arc<robotc_geometry::Obstacles>>,
    /// The objects' solids of the last physics check, for the next.
    kept_bodies: std::cell::RefCell<physics::Bodies>,
    /// What worked and what failed for `any` choices so far.
    priorities: choice::Priorities,
    /// The memo of verified steps and the cancel flag of this run.
    incr: memo::Run<'a>,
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
#[derive(Clone)]
struct Failure {
    code: robotc_diagnostics::Code,
    message: String,
    help: Option<String>,
    notes: Vec<String>,
}

impl Failure {
    fn new(code: robotc_diagnostics::Code, message: String, help: Option<String>) -> Self {
        Failure {
            code,
            message,
            help,
            notes: Vec::new(),
        }
    }
}

/// A step that failed, and at which of its motions (how far it got).
struct StepFailure {
    failure: Failure,
    motion: usize,
}

/// The verifier's state between steps: joints, scene, what is held.
#[derive(Clone)]
struct Snapshot {
    q: Vec<f64>,
    scene: Scene,
    held: Option<(usize, Pose)>,
}

/// The object and goal region of a place target into a region (possibly above it).
fn region_place(t: &Target) -> Option<(usize, usize)> {
    match t {
        Target::Place {
            object,
            location: Value::Region(r),
        } => Some((*object, *r)),
        Target::Above { target, .. } => region_place(target),
        _ => None,
    }
}

impl<'a> TaskVerifier<'a> {
    fn new(
        p: &'a Program,
        model: &'a RobotModel,
        tool: Option<&'a ToolModel>,
        robot: &'a robotc_sema::model::Robot,
    ) -> Self {
        let base = pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy);
        let (tcp, tool_mass) = match &robot.tool {
            Some(t) => (pose::from_xyz_rpy(t.tcp.xyz, t.tcp.rpy), t.mass),
            None => (Pose::identity(), 0.0),
        };
        TaskVerifier {
            p,
            robot,
            last_grasp: None,
            model,
            tool,
            robot_name: format!("{} ({})", robot.name, model.name()),
            base,
            tcp,
            tool_mass,
            q: model.home(),
            scene: Scene::new(p),
            held: None,
            placing: None,
            world_cache: std::cell::RefCell::new(None),
            kept_obstacles: Default::default(),
            kept_bodies: Default::default(),
            last_linear: Default::default(),
            priorities: choice::Priorities::default(),
            incr: memo::Run::none(),
        }
    }

    /// Verifies one task; `false` when a step failed (the task stops there: later steps
    /// start from a state the robot never reached).
    fn task(
        &mut self,
        task: &mut TaskIr,
        lowering: Option<&Lowering>,
        diags: &mut Vec<Diagnostic>,
    ) -> bool {
        self.scene.reset(self.p, &task.initial);
        match self.steps(task, lowering) {
            Ok(()) => true,
            Err(d) => {
                diags.push(d);
                false
            }
        }
    }

    fn tcp_now(&self) -> Pose {
        self.tcp_at(&self.q)
    }

    /// The TCP pose (cell frame) at joints `q`.
    fn tcp_at(&self, q: &[f64]) -> Pose {
        self.base * self.model.fk(q).unwrap_or_else(|_| Pose::identity()) * self.tcp
    }

    /// Verifies one step's motions, choosing its goal-region placement if it has one.
    fn step(&mut self, step: &mut Step) -> Result<(), StepFailure> {
        self.placing = None;
        self.last_linear.clear();
        // A set: a cell declared with many overlaps made this lookup quadratic.
        let before: std::collections::HashSet<_> = self
            .physics(&step.pre)
            .iter()
            .map(physics::Violation::key)
            .collect();
        let involved = involved_objects(self.p, step);
        let region = step.motions.iter().enumerate().find_map(|(i, m)| {
            m.motion
                .target()
                .and_then(region_place)
                .map(|(o, r)| (i, o, r))
        });
        match region {
            None => self.motions(step, 0, step.motions.len(), &involved, None)?,
            Some((first, o, r)) => {
                // The motions before the first one to the region do not depend on the
                // placement: they are verified once.
                self.motions(step, 0, first, &involved, None)?;
                let chosen = self.choose_region_pose(step, first, o, r, &involved)?;
                step.region_choice = Some(pose_record(&chosen));
            }
        }
        for (o, l) in step.post.loc.iter().enumerate() {
            self.scene.set_loc(o, *l);
        }
        self.arrivals_clear(step)?;
        // The world after the step must be one that can exist: what the step made wrong
        // (what was wrong before is the declared cell's, reported there).
        let after = self.physics(&step.post);
        let mut new = after.iter().filter(|v| !before.contains(&v.key()));
        if let Some(v) = new.next() {
            let mut f = Failure::new(
                v.code(),
                format!("after this `{}`, {}", step.skill, v.message(self.p)),
                Some(v.help(self.p)),
            );
            for other in new {
                f.notes.push(format!("also: {}", other.message(self.p)));
            }
            return Err(StepFailure {
                failure: f,
                motion: step.motions.len(),
            });
        }
        Ok(())
    }

    /// A part that arrived in this step (a `wait for` of its signal: absent before, in its
    /// slot after) must not appear inside the robot, its tool or what it holds, standing
    /// where the step left them: the real part would be pushed into them by the belt.
    fn arrivals_clear(&self, step: &Step) -> Result<(), StepFailure> {
        use robotc_sema::world::Loc;
        let arrived: Vec<usize> = (0..self.p.objects.len())
            .filter(|&o| step.pre.loc[o] == Loc::Absent && step.post.loc[o] != Loc::Absent)
            .collect();
        if arrived.is_empty() {
            return Ok(());
        }
        let world = self.world(&[]);
        let held = self.held_shape();
        let contact = world
            .0
            .first_collision(&self.q, held.as_ref(), &world.1)
            .ok()
            .flatten();
        let Some(c) = contact else {
            return Ok(());
        };
        let is_arrived = |id: PartId| matches!(id, PartId::Obstacle(i) if arrived.contains(&i));
        if !is_arrived(c.a) && !is_arrived(c.b) {
            // A contact the step did not make (the pose before it was verified).
            return Ok(());
        }
        let (part, robot) = if is_arrived(c.b) {
            (c.b_name, c.a_name)
        } else {
            (c.a_name, c.b_name)
        };
        Err(StepFailure {
            failure: Failure::new(
                codes::COLLISION,
                format!(
                    "after this `{}`, {part} arrives inside {robot}: the robot stands where the part comes",
                    step.skill
                ),
                Some("move the robot away from the arrival slot before waiting for the part (`go home`, or wait before the approach)".into()),
            ),
            motion: step.motions.len(),
        })
    }

    /// The physical violations of the scene's poses with the symbolic world `w`.
    fn physics(&self, w: &robotc_sema::world::World) -> Vec<physics::Violation> {
        let poses = self.scene.poses();
        physics::check_kept(
            self.p,
            &physics::State {
                poses: &poses,
                loc: &w.loc,
                facts: &w.facts,
            },
            &mut self.kept_bodies.borrow_mut(),
        )
    }

    /// Verifies `step.motions[from..to]`, writing their solutions. On failure the failed
    /// motion and the ones after it have no solution.
    fn motions(
        &mut self,
        step: &mut Step,
        from: usize,
        to: usize,
        involved: &[usize],
        region_pose: Option<Pose>,
    ) -> Result<(), StepFailure> {
        for index in from..to {
            let node = &step.motions[index];
            let describe = match node.motion.target() {
                Some(t) => user_target(self.p, t),
                None => "the retract point".to_string(),
            };
            let sol = match &node.motion {
                Motion::Rotate { feed: Some(f), .. } => {
                    let partners = robotc_cell::thread_partners(self.p, step, f.object);
                    self.feed(f, &partners).map(Some)
                }
                m => self.motion(m, &describe, involved, region_pose),
            };
            match sol {
                Ok(sol) => step.motions.make_mut()[index].solution = sol.map(Box::new),
                Err(mut f) => {
                    let node = &step.motions[index];
                    f.notes.push(format!(
                        "while `{}` of `{}`",
                        robotc_sema::print::motion(self.p, &node.motion),
                        node.skill
                    ));
                    for m in &mut step.motions.make_mut()[index..] {
                        m.solution = None;
                    }
                    return Err(StepFailure {
                        failure: f,
                        motion: index,
                    });
                }
            }
        }
        Ok(())
    }

    /// Verifies one motion from the current state and makes it (joints, what is held).
    fn motion(
        &mut self,
        motion: &Motion,
        describe: &str,
        involved: &[usize],
        region_pose: Option<Pose>,
    ) -> Result<Option<Solution>, Failure> {
        if let Some((o, g)) = motion.target().and_then(tool_check::grasp_target) {
            self.last_grasp = Some((o, g.to_string()));
        }
        Ok(match motion {
            Motion::Approach { target, distance_m } => {
                let t = self.target(target, region_pose)?
                    * pose::from_xyz_rpy([0.0, 0.0, -distance_m], [0.0; 3]);
                Some(self.joint_move(&t, describe, involved)?)
            }
            Motion::MoveJoint { target, .. } => match poses::joint_pose(self.p, target) {
                Some(q) => Some(self.joint_move_to_joints(q, describe, involved)?),
                None => {
                    let t = self.target(target, region_pose)?;
                    Some(self.joint_move(&t, describe, involved)?)
                }
            },
            Motion::MoveLinear { target, .. } | Motion::GuardedMove { target, .. } => {
                let t = self.target(target, region_pose)?;
                let sol = self.linear_move(&t, describe, involved)?;
                // Not in a goal region: its pose is a sample this verifier chose, which
                // the simulator does not compute bit for bit.
                self.placing = match target {
                    Target::Place { object, location } if !matches!(location, Value::Region(_)) => {
                        Some((
                            *object,
                            robotc_cell::place_pose(self.p, &self.scene, location, region_pose),
                        ))
                    }
                    _ => None,
                };
                Some(sol)
            }
            Motion::Retract { distance_m } => {
                let t = self.tcp_now() * pose::from_xyz_rpy([0.0, 0.0, -distance_m], [0.0; 3]);
                Some(self.linear_move(&t, describe, involved)?)
            }
            Motion::Attach { object } => {
                let obj = &self.p.objects[*object];
                if obj.fixed() {
                    // Mounted in the cell: it needs no support, and cannot be lifted either.
                    return Err(Failure {
                        code: codes::FIXED_OBJECT,
                        message: format!(
                            "the gripper would lift `{}`, which is declared `fixed` (mounted in the cell)",
                            obj.name
                        ),
                        help: Some(format!(
                            "if `{}` is loose, remove `fixed` so it rests on its support; otherwise pick another object",
                            obj.name
                        )),
                        notes: vec![format!(
                            "`{}` is declared `fixed`: it stays where the cell declares it",
                            obj.name
                        )],
                    });
                }
                let m = obj.mass();
                let rated = self.model.info.rated_payload_kg;
                if self.tool_mass + m > rated + 1e-9 {
                    return Err(Failure::new(
                        codes::PAYLOAD,
                        format!(
                            "{} would carry {:.2} kg (tool {:.2} kg + {} {:.2} kg), its rated payload is {:.2} kg",
                            self.robot_name,
                            self.tool_mass + m,
                            self.tool_mass,
                            self.p.objects[*object].name,
                            m,
                            rated
                        ),
                        Some("use a lighter tool, a robot with a larger payload, or split the load".into()),
                    ));
                }
                let rel = self.tcp_now().inverse() * self.scene.pose(*object);
                let obj = &self.p.objects[*object];
                let grasp = match &self.last_grasp {
                    Some((o, g)) if o == object => obj.props.grasps.iter().find(|x| &x.name == g),
                    _ => obj.props.grasps.first(),
                };
                if let Some(h) = tool_check::hold_problems(self.p, self.robot, *object, grasp, &rel)
                    .into_iter()
                    .next()
                {
                    return Err(Failure {
                        code: h.code,
                        message: h.message,
                        help: Some(h.help),
                        notes: h.notes,
                    });
                }
                self.held = Some((*object, rel));
                self.scene.hold(*object);
                None
            }
            Motion::Detach { object } => {
                if let Some((o, rel)) = self.held.take() {
                    let asked = self
                        .placing
                        .take()
                        .filter(|(p, _)| *p == o)
                        .map(|(_, at)| at);
                    let at = scene::released_pose(self.tcp_now() * rel, asked);
                    self.scene.release(o, at);
                } else {
                    self.scene.release(*object, self.scene.pose(*object));
                }
                None
            }
            Motion::Open
            | Motion::Close
            | Motion::SetSignal { .. }
            | Motion::PulseSignal { .. }
            | Motion::WaitSignal { .. }
            | Motion::Wait { .. }
            | Motion::WaitForce { .. }
            | Motion::Rotate { .. } => None,
        })
    }

    /// Where the robot and the scene are now, to come back to after a rejected try.
    fn save(&self) -> Snapshot {
        Snapshot {
            q: self.q.clone(),
            scene: self.scene.clone(),
            held: self.held,
        }
    }

    fn restore(&mut self, s: &Snapshot) {
        self.q.clone_from(&s.q);
        let learnt = self.scene.take_region_priorities();
        self.scene.clone_from(&s.scene);
        // What was learnt about the region samples stays learnt.
        self.scene.set_region_priorities(learnt);
        self.held = s.held;
        self.last_linear.clear();
    }

    /// The diagnostic of a step that cannot be executed, at the user's statement.
    fn failure_diagnostic(&self, step: &Step, f: Failure) -> Diagnostic {
        let mut d = Diagnostic::error(f.code, f.message, step.span)
            .with_primary_message(format!(
                "this `{}` cannot be executed by {}",
                step.skill, self.robot_name
            ))
            .with_help_opt(f.help);
        for n in f.notes {
            d = d.with_note(n);
        }
        d
    }

    /// The TCP pose (cell frame) a target asks for.
    fn target(&self, t: &Target, region_pose: Option<Pose>) -> Result<Pose, Failure> {
        Ok(target_pose(
            self.p,
            &self.scene,
            self.held,
            &|| self.tcp_now(),
            &|q| self.tcp_at(q),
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
        let mut last = None;
        let cached = self.world_cache.borrow_mut().take();
        if let Some(c) = cached {
            if c.objects == objects && c.involved == involved {
                let world = c.world.clone();
                *self.world_cache.borrow_mut() = Some(c);
                return world;
            }
            // The kept set was last brought to the cached world's objects (it is changed
            // here alone): only the objects that differ from those are looked at. The old
            // world is dropped first, so the kept set is updated in place.
            last = Some(c.objects);
        }
        let mut kept = self.kept_obstacles.borrow_mut();
        let set = std::sync::Arc::make_mut(&mut kept);
        if last.as_ref() != Some(&objects) {
            place_obstacles_since(self.p, &self.base, set, &objects, last.as_deref());
        }
        let ignore = intended_contacts(
            self.p,
            &self.base,
            set,
            &objects,
            robotc_cell::Touch::Step(involved),
        );
        let world = Rc::new((
            kept_collision_world(self.model, self.tool, kept.clone()),
            ignore,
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
                help: Some("move the target toward the middle of the workspace or use another grasp".into()), notes: Vec::new(),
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
        self.joint_move_among(
            &flange,
            tcp_world,
            solutions,
            Some(&outcome),
            describe,
            involved,
        )
    }

    /// A joint move to one of `solutions` of the target `tcp_world` (nearest first; a
    /// path planned around what blocks the direct ones when they all collide); `outcome`
    /// is the IK query they came from, for the failure when none works.
    fn joint_move_among(
        &mut self,
        flange: &Pose,
        tcp_world: &Pose,
        solutions: &[JointSolution],
        outcome: Option<&IkOutcome>,
        describe: &str,
        involved: &[usize],
    ) -> Result<Solution, Failure> {
        let flange = *flange;
        let step_world = self.world(involved);
        let (world, ignore) = (&step_world.0, &step_world.1);
        let held = self.held_shape();
        let mut last_err: Option<Failure> = None;
        // The first obstacle that blocked a nearer solution: when the farther ones then
        // fail on the robot itself, the obstacle is the real cause.
        let mut blocked_by: Option<String> = None;
        let mut self_hit = false;
        // What the nearest direct move hits (an obstacle rather than the robot itself
        // when any does): what a planned path avoids.
        let mut direct_hit: Option<robotc_geometry::PathContact> = None;
        // Nearest first; the first collision-free joint path wins, unless a nearer
        // solution was blocked and a path planned around the obstacle to it is quicker.
        for (index, s) in solutions.iter().take(8).enumerate() {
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
                        notes: Vec::new(),
                    });
                    continue;
                }
            };
            match world.first_collision_along(&path.samples, held.as_ref(), ignore) {
                Ok(None) => {
                    if let (true, Some(hit)) = (index > 0, &direct_hit) {
                        let alternative =
                            planning::path_cost(self.model, &[self.q.clone(), s.joints.to_vec()]);
                        if let Some(Ok(planned)) = self.plan_joint_move(
                            &flange,
                            tcp_world,
                            &solutions[..index],
                            Some(alternative),
                            hit,
                            describe,
                            involved,
                        ) {
                            return Ok(planned);
                        }
                    }
                    self.q = s.joints.to_vec();
                    return Ok(Solution {
                        tcp_world: pose_record(tcp_world),
                        flange_in_base: pose_record(&flange),
                        joints_rad: s.joints.to_vec(),
                        config: s.config.clone(),
                        samples_checked: path.samples.len(),
                        planned: None,
                    });
                }
                Ok(Some(hit)) => {
                    let pct = path.fractions[hit.index] * 100.0;
                    let obstacle = matches!(hit.contact.b, PartId::Obstacle(_));
                    if direct_hit
                        .as_ref()
                        .is_none_or(|d| obstacle && !matches!(d.contact.b, PartId::Obstacle(_)))
                    {
                        direct_hit = Some(hit.clone());
                    }
                    match hit.contact.b {
                        PartId::Obstacle(_) => {
                            blocked_by.get_or_insert_with(|| {
                                format!(
                                    "the {} hits {} at {pct:.0} % of the move",
                                    hit.contact.a_name, hit.contact.b_name
                                )
                            });
                            self_hit = false;
                        }
                        _ => self_hit = true,
                    }
                    last_err = Some(Failure {
                        code: codes::COLLISION,
                        message: format!(
                            "the {} hits {} at {pct:.0} % of the move to {describe}",
                            hit.contact.a_name, hit.contact.b_name
                        ),
                        help: Some(
                            "move the obstacle, or change the order so the path is clear".into(),
                        ),
                        notes: Vec::new(),
                    });
                }
                Err(e) => {
                    last_err = Some(Failure {
                        code: codes::NO_IK_SOLUTION,
                        message: e.to_string(),
                        help: None,
                        notes: Vec::new(),
                    })
                }
            }
        }
        if let Some(hit) = &direct_hit {
            // Every direct move collides: plan a path around what blocks it.
            if let Some(planned) =
                self.plan_joint_move(&flange, tcp_world, solutions, None, hit, describe, involved)
            {
                return planned;
            }
        }
        let mut f = last_err.unwrap_or_else(|| match outcome {
            Some(o) => self.ik_fail(o, describe),
            None => Failure::new(
                codes::NO_IK_SOLUTION,
                format!("no joint path found to {describe}"),
                None,
            ),
        });
        if let (true, Some(obstacle)) = (self_hit, blocked_by) {
            // A self-collision of a detour: name what forced it.
            f.message = format!(
                "{obstacle} to {describe}, and the other joint solutions collide with the robot itself ({})",
                f.message
            );
            f.help = Some(
                "move the obstacle out of the nearest path, or approach the target from another side".into(),
            );
        }
        Err(f)
    }

    fn linear_move(
        &mut self,
        tcp_world: &Pose,
        describe: &str,
        involved: &[usize],
    ) -> Result<Solution, Failure> {
        let step_world = self.world(involved);
        self.linear_move_in(tcp_world, describe, &step_world)
    }

    /// A spindle run's thread feed (docs/runtime.md, "Contact"): a linear move along the
    /// tool axis by the feed, checked like any linear move (reach, joint limits, the
    /// links, tool and held screw at 1 mm) in the feed's own collision world, where the
    /// screw may enter only what it is threaded into (`partners`).
    fn feed(&mut self, f: &robotc_sema::ir::Feed, partners: &[usize]) -> Result<Solution, Failure> {
        let to = self.tcp_now() * pose::from_xyz_rpy([0.0, 0.0, f.distance_m], [0.0; 3]);
        let objects = self.scene.obstacles(self.p, self.held.map(|h| h.0));
        let world = robotc_cell::feed_collision_world(
            self.p, self.model, self.tool, &self.base, &objects, partners,
        );
        let describe = format!(
            "the end of the thread feed of {} ({:.2} mm along the tool axis)",
            self.p.objects[f.object].name,
            f.distance_m * 1000.0
        );
        self.linear_move_in(&to, &describe, &world).map_err(|mut e| {
            if e.code == codes::COLLISION {
                e.help = Some(format!(
                    "the feed is the pitch ({} mm) times the turns: turn less, check the pitch, or give the tool room along its axis",
                    robotc_sema::print::fmt_num(f.pitch_m * 1000.0)
                ));
            }
            e
        })
    }

    fn linear_move_in(
        &mut self,
        tcp_world: &Pose,
        describe: &str,
        step_world: &StepWorld<'a>,
    ) -> Result<Solution, Failure> {
        // The move checked is the one the IR's record makes the simulator and the
        // backends execute: to the record's pose, bit for bit.
        let record = pose_record(tcp_world);
        let tcp_world = &scene::pose_of_record(&record);
        let target_base = self.base.inverse() * tcp_world;
        let opts = LinearMoveOptions {
            tcp: self.tcp,
            ..LinearMoveOptions::default()
        };
        let (world, ignore) = (&step_world.0, &step_world.1);
        let held = self.held_shape();
        match robotc_geometry::check_linear_move_collision_free_after(
            world,
            &self.q,
            &target_base,
            &opts,
            held.as_ref(),
            ignore,
            &mut self.last_linear,
        ) {
            Ok(path) => {
                let end = path
                    .samples
                    .last()
                    .cloned()
                    .unwrap_or_else(|| self.q.clone());
                self.q = end.clone();
                Ok(Solution {
                    tcp_world: record,
                    flange_in_base: pose_record(&self.flange_in_base(tcp_world)),
                    config: self.model.configuration(&end),
                    joints_rad: end,
                    samples_checked: path.samples.len(),
                    planned: None,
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
                        help: Some("move the obstacle, or change the order so the path is clear".into()), notes: Vec::new(),
                    },
                    LinearMoveFailure::NoSolutionFound => Failure {
                        code: codes::NO_IK_SOLUTION,
                        message: format!("no joint solution found at {pct:.0} % of the move to {describe} on {}", self.robot_name),
                        help: None, notes: Vec::new(),
                    },
                    other => Failure {
                        code: codes::PATH_BLOCKED,
                        message: format!("the move to {describe} cannot be followed by {}: {}", self.robot_name, robotc_geometry::LinearMoveError { fraction: e.fraction, failure: other }),
                        help: Some("approach from another direction, or move the target away from the robot's base axis".into()), notes: Vec::new(),
                    },
                })
            }
        }
    }

    /// For the goal regions: samples the region's positions and free rotations in the order of their
    /// priority (raised by each success, lowered by each failure), and verifies the step's motions from `first` on (the ones that depend
    /// on the placement) for each until one works. A sample whose footprint is taken, or
    /// whose place or approach pose has no joint solution, is passed over without moving;
    /// at most [`MAX_REGION_FOLLOWED`] samples are followed through. When none works, the
    /// failure names the nearest misses.
    fn choose_region_pose(
        &mut self,
        step: &mut Step,
        first: usize,
        o: usize,
        r: usize,
        involved: &[usize],
    ) -> Result<Pose, StepFailure> {
        let samples = self.scene.region_candidates(self.p, r);
        let start = self.save();
        let mut misses: Vec<Miss> = Vec::new();
        let mut followed = 0;
        let mut reachable = 0;
        let poses = self.scene.poses();
        let mut fitting = 0;
        let mut least_outside = f64::INFINITY;
        for c in &samples {
            // The whole footprint inside the region, not only the origin.
            let outside =
                physics::footprint_outside_region(self.p, &poses, r, o, &c.pose).unwrap_or(0.0);
            if outside > self.p.tolerance() {
                least_outside = least_outside.min(outside);
                continue;
            }
            fitting += 1;
            let state = physics::State {
                poses: &poses,
                loc: self.scene.locs(),
                facts: &step.pre.facts,
            };
            if let Some((other, _)) = physics::overlap_at(self.p, &state, o, &c.pose) {
                misses.push(Miss {
                    rank: 4,
                    excess: 0.0,
                    text: format!("{} is already there", self.p.objects[other].name),
                    help: None,
                    sample: *c,
                });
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
            let tcp = c.pose * rel.inverse();
            let place = self
                .model
                .ik(&self.flange_in_base(&tcp), &self.ik_options());
            let above = pose::from_xyz_rpy([0.0, 0.0, 0.05], [0.0; 3]) * tcp;
            let (outcome, what) = match place {
                IkOutcome::Solved { .. } => (
                    self.model
                        .ik(&self.flange_in_base(&above), &self.ik_options()),
                    "the point 50 mm above it",
                ),
                other => (other, "the place pose"),
            };
            if !matches!(outcome, IkOutcome::Solved { .. }) {
                self.scene.record_region_sample(r, c, false);
                let (rank, excess) = ik_miss(&outcome);
                let f = self.ik_fail(&outcome, what);
                misses.push(Miss {
                    rank,
                    excess,
                    text: f.message,
                    help: f.help,
                    sample: *c,
                });
                continue;
            }
            reachable += 1;
            if followed == MAX_REGION_FOLLOWED {
                continue;
            }
            followed += 1;
            let end = step.motions.len();
            match self.motions(step, first, end, involved, Some(c.pose)) {
                Ok(()) => {
                    self.scene.record_region_sample(r, c, true);
                    return Ok(c.pose);
                }
                Err(sf) => {
                    misses.push(Miss {
                        rank: 0,
                        // Farther along the step is nearer.
                        excess: -(sf.motion as f64),
                        text: sf.failure.message,
                        help: sf.failure.help,
                        sample: *c,
                    });
                    self.restore(&start);
                    self.scene.record_region_sample(r, c, false);
                }
            }
        }
        if fitting == 0 {
            let region = &self.p.regions[r];
            let obj = &self.p.objects[o];
            return Err(StepFailure {
                failure: Failure::new(
                    codes::REGION_FOOTPRINT,
                    format!(
                        "region `{}` ({:.0} x {:.0} mm) has no place that holds the whole \
                         footprint of `{}`: at its best sample it reaches {:.1} mm beyond",
                        region.name,
                        region.extent[0] * 1000.0,
                        region.extent[1] * 1000.0,
                        obj.name,
                        least_outside * 1000.0
                    ),
                    Some("enlarge the region, or place a smaller object in it".into()),
                ),
                motion: first,
            });
        }
        let robot = &self.robot_name;
        for m in &mut misses {
            m.text = without_robot(&m.text, robot);
        }
        // The best misses: those that got farthest, then the smallest excess; the nearest
        // of each kind (two different failures along the motions). Excesses are compared
        // in steps of FLAG_SNAP (1e-9 m or rad, what every IK solution is held to): samples
        // that miss by the same amount (a yaw about a symmetric tool, say) keep their
        // sampling order instead of being ordered by the IK's rounding noise.
        let snap = robotc_geometry::ik::FLAG_SNAP;
        misses.sort_by(|a, b| {
            let (ea, eb) = ((a.excess / snap).round(), (b.excess / snap).round());
            a.rank.cmp(&b.rank).then(ea.total_cmp(&eb))
        });
        let mut shown: Vec<&Miss> = Vec::new();
        for m in &misses {
            let same_kind = shown.iter().filter(|s| s.rank == m.rank).count();
            let limit = if m.rank == 0 { 2 } else { 1 };
            if same_kind < limit && !shown.iter().any(|s| s.text == m.text) && shown.len() < 3 {
                shown.push(m);
            }
        }

        let region = &self.p.regions[r];
        let tried = match (reachable, followed) {
            (0, _) => format!("{} samples tried, none reachable", samples.len()),
            (n, f) if f < n => format!(
                "{} samples tried, {n} reachable, the first {f} of them followed through",
                samples.len()
            ),
            (n, _) => format!("{} samples tried, {n} reachable", samples.len()),
        };
        let mut message = format!(
            "no pose in region `{}` can be reached by {} for `{}` ({tried})",
            region.name, self.robot_name, step.skill
        );
        if let Some(best) = shown.first() {
            message.push_str(&format!(
                "; nearest miss, at {}: {}",
                best.sample.describe(),
                best.text
            ));
        }
        let help = match shown.first() {
            Some(m) if m.rank == 0 && m.help.is_some() => m.help.clone(),
            Some(m) if m.rank == 2 && m.excess > 0.0 && m.text.contains("out of reach") => {
                Some(format!(
                    "move the region at least {:.0} mm closer to the robot",
                    m.excess * 1000.0 + 1.0
                ))
            }
            _ => Some("move the region closer to the robot or enlarge it".into()),
        };
        let mut f = Failure::new(codes::NO_PLACEMENT, message, help);
        for m in shown.iter().skip(1) {
            f.notes
                .push(format!("also at {}: {}", m.sample.describe(), m.text));
        }
        Err(StepFailure {
            failure: f,
            motion: first,
        })
    }
}

/// A failure's message without " for ROBOT" (and "by", "on"), where a message names the
/// robot once already.
fn without_robot(message: &str, robot: &str) -> String {
    [" for ", " by ", " on "]
        .iter()
        .fold(message.to_string(), |m, w| {
            m.replace(&format!("{w}{robot}"), "")
        })
}

/// At most this many reachable samples of a goal region are followed through the step's
/// motions (collision checks of the whole place) before the region is given up.
const MAX_REGION_FOLLOWED: usize = 48;

/// Why one goal-region sample was not taken. `rank` orders the kinds of miss, nearest
/// first: 0 the step's motions failed from it, 1 a joint limit, 2 out of reach, 3 no
/// solution found, 4 the place is taken; `excess` orders misses of one rank.
struct Miss {
    rank: u8,
    excess: f64,
    text: String,
    help: Option<String>,
    sample: scene::RegionSample,
}

/// The rank and excess of an IK outcome without a solution (see [`Miss`]): how far beyond
/// a joint's limit (rad) or beyond the reach (m) the target is.
fn ik_miss(outcome: &IkOutcome) -> (u8, f64) {
    match outcome {
        IkOutcome::Unreachable {
            reason:
                Unreachable::JointLimit {
                    needed_rad,
                    lower_rad,
                    upper_rad,
                    ..
                },
        } => (
            1,
            (lower_rad - needed_rad)
                .max(needed_rad - upper_rad)
                .max(0.0),
        ),
        IkOutcome::Unreachable {
            reason:
                Unreachable::OutOfReach {
                    distance_m,
                    reach_m,
                    ..
                },
        } => (2, distance_m - reach_m),
        IkOutcome::Unreachable {
            reason: Unreachable::TooClose {
                distance_m, min_m, ..
            },
        } => (2, min_m - distance_m),
        _ => (3, 0.0),
    }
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
        Target::Pose { pose } => format!("the pose `{}`", p.poses[*pose].name),
    }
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
            help: Some(format!("move it at least {:.0} mm closer to the robot", (distance_m - reach_m) * 1000.0 + 1.0)), notes: Vec::new(),
        },
        Unreachable::TooClose { measured_from, distance_m, min_m } => Failure {
            code: codes::OUT_OF_REACH,
            message: format!(
                "{describe} is too close for {robot}: {:.0} mm from {measured_from}, the arm folds to {:.0} mm at best",
                distance_m * 1000.0,
                min_m * 1000.0
            ),
            help: Some("move it farther from the robot's base".into()), notes: Vec::new(),
        },
        Unreachable::JointLimit { joint, needed_rad, lower_rad, upper_rad, .. } => Failure {
            code: codes::JOINT_LIMIT,
            message: format!(
                "{describe} cannot be reached by {robot}: joint {joint} would need {:.0}°, its limit is {}",
                needed_rad.to_degrees(),
                robotc_geometry::ik::format_limits(*lower_rad, *upper_rad)
            ),
            help: Some("rotate the object, or give its kind another grasp".into()), notes: Vec::new(),
        },
    }
}
