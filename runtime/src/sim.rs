//! The simulator: executes a task's verified motions against the robot model, the scene
//! graph and the process physics, and checks each skill's conditions against what it
//! finds.
//!
//! The targets are the verified ones (the same poses and joint solutions the backends
//! print); what happens at them is the simulator's: the fingers close on whatever is at
//! the grasp, a released part rests where it is, a force rises where there is contact.
//! Every path is checked again against the simulator's own scene before the robot moves
//! (the same sampling and the same collision pairs as the verifier), so an obstacle that
//! appears stops the robot before the hit, and a verified program never fails here.

use crate::checks::{segments, Segment};
use crate::faults::{FaultKind, Faults};
use crate::process::{self, Rotation};
use crate::profile::{stretched_fraction, Trapezoid};
use crate::scene_graph::{Frame, Obstacle, SceneGraph};
use crate::timing;
use crate::trace::{Event, Observer, SourceLoc, TcpPose, TraceRecord};
use robotc_cell::RobotError;
use robotc_geometry::contact;
use robotc_geometry::path::LinearMoveOptions;
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::speeds::{self, CartesianSettings, JointSettings};
use robotc_geometry::{
    CollisionWorld, JointPath, Obstacles, PartId, Primitive, RobotModel, ToolModel,
};
use robotc_sema::conditions::{apply, eval, show_cond};
use robotc_sema::ir::{Motion, MotionNode, Step, Target, TaskIr, Value};
use robotc_sema::model::{CondExpr, Pred, Program};
use robotc_sema::world::{FactEntry, Loc, World};

pub mod controller;

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunReport {
    /// The progress lines, as they were given to the observer.
    pub lines: Vec<String>,
    /// Steps completed.
    pub steps: usize,
    /// Gripper closings.
    pub gripper_cycles: usize,
    /// `Some(reason)` when the run stopped (exit status 1).
    pub stopped: Option<String>,
    /// The index in the task's steps of the step the run stopped in (`None` when it did
    /// not stop, or stopped before its first step).
    pub stopped_step: Option<usize>,
    /// Simulated time from the first motion to the end (or to the stop), s.
    pub cycle_time_s: f64,
    /// Length of the TCP's path (m), from forward kinematics along every motion.
    pub path_length_m: f64,
    /// Each injected fault that took effect, in words.
    pub faults_seen: Vec<String>,
    /// Faults of the file that never applied (their step was not reached, or it has
    /// nothing they could act on).
    pub faults_unused: Vec<String>,
    /// Failures the simulator saw in its world but the controller cannot sense with the
    /// sensors the cell declares, in order: the run carried on as the controller would.
    /// Each says where, what, and which sensor declaration would catch it.
    pub unnoticed: Vec<String>,
}

/// The end of a run: the report, the world the conditions saw last, and the scene graph.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub report: RunReport,
    pub world: World,
    pub scene: SceneGraph,
}

/// Everything a run needs.
pub struct Setup<'a> {
    pub program: &'a Program,
    pub task: &'a TaskIr,
    /// Another robot model than the cell's (`--robot`); the IR must be verified for it.
    pub robot: Option<&'a str>,
    pub faults: &'a Faults,
    /// When the cell's digital inputs change (`--inputs`; [`crate::Inputs::NONE`]: never).
    pub inputs: &'a crate::Inputs,
    /// The source location of a step (the user's statement).
    pub locate: &'a dyn Fn(&Step) -> SourceLoc,
}

/// Why a step ended early.
struct Stop {
    message: String,
    /// A protective stop (the path would hit something): every controller halts the
    /// program there, so no failure reaction runs.
    protective: bool,
}

impl Stop {
    fn new(message: impl Into<String>) -> Self {
        Stop {
            message: message.into(),
            protective: false,
        }
    }

    /// The robot stopped before a collision (docs/language.md, "Failure reactions").
    fn protective(message: impl Into<String>) -> Self {
        Stop {
            message: message.into(),
            protective: true,
        }
    }
}

/// Per-step state of the handover operator.
#[derive(Default)]
struct OperatorState {
    /// The operator holds the object and pulls with this force (N).
    pulling: Option<f64>,
}

struct Machine<'a> {
    p: &'a Program,
    model: RobotModel,
    tool: Option<ToolModel>,
    /// Robot base in the cell, TCP in the flange frame.
    base: Pose,
    tcp: Pose,
    /// The robot's default TCP speed and acceleration of linear moves (m/s, m/s²).
    robot_speed: Option<f64>,
    robot_accel: Option<f64>,
    q: Vec<f64>,
    t: f64,
    scene: SceneGraph,
    gripper_closed: bool,
    attached: Option<usize>,
    facts: Vec<FactEntry>,
    force_n: f64,
    torque_nm: f64,
    path_length_m: f64,
    gripper_cycles: usize,
    faults: &'a Faults,
    /// The input schedule, and the cell's outputs as the program set them.
    inputs: &'a crate::Inputs,
    cell_outputs: Vec<bool>,
    fault_used: Vec<bool>,
    faults_seen: Vec<String>,
    obs: &'a mut dyn Observer,
    lines: Vec<String>,
    // The step being executed.
    step_no: usize,
    skill: String,
    loc: SourceLoc,
    involved: Vec<usize>,
    operator: OperatorState,
    /// How far past its nominal contact the last guarded move pressed (cell frame), until
    /// the next motion: a part released there rests at the contact.
    pressed: Option<nalgebra::Vector3<f64>>,
    /// How far the last spindle run's thread feed took the TCP (cell frame), until the
    /// next motion: a screw released there is at its location, that far into the thread.
    fed: Option<nalgebra::Vector3<f64>>,
    /// While a thread feed runs: what the screw is threaded into, the feed's one intended
    /// contact (`robotc_cell::feed_collision_world`).
    feeding: Option<Vec<usize>>,
    /// The last place or hand target of the step: where a released part should land.
    place_target: Option<Target>,
    attached_in_step: bool,
    slip_done: bool,
    /// The step's last linear move proven clear, as the verifier keeps it: a linear move
    /// straight back along it takes its joint curve reversed
    /// (`check_linear_move_collision_free_after`). Cleared when a step begins.
    last_linear: std::cell::RefCell<robotc_geometry::LastLinear>,
    /// The skill calls of the step under way, outermost first (for its failure reaction).
    active: Vec<(robotc_sema::model::SkillId, Vec<Value>)>,
    /// A failure reaction is running: injected faults no longer apply (they hit the
    /// program's own motions).
    reacting: bool,
    /// What was physically wrong with the declared cell (the verifier reported it): the
    /// world after each skill is held to everything else.
    physics_before: std::collections::HashSet<(robotc_diagnostics::Code, Vec<usize>)>,
    /// The tool's sensor that tells whether a part is between the jaws, if the cell has
    /// one (docs/targets/io.md): the grasp checks every target's program makes.
    grasp_sensor: Option<GraspSensor>,
    /// `robotc run` itself (not the controller of the target interpreters): it makes the
    /// program's grasp checks and watches its world for what no sensor sees.
    simulating: bool,
    /// A part the program believes it holds is not in the jaws, unseen by any sensor.
    grasp_lost: bool,
    unnoticed: Vec<String>,
    /// The obstacles of the last collision world, brought to the scene of the next one
    /// (only the objects that moved, came or went are built again).
    kept_obstacles: std::cell::RefCell<std::sync::Arc<Obstacles>>,
    /// The objects and poses the kept obstacles were last brought to, with the scene
    /// revision they are those of (none while one of them follows the TCP), and the
    /// contacts a world allowed at that revision for the involved objects and the feed.
    placed: std::cell::RefCell<Option<(Option<u64>, PlacedObjects)>>,
    contacts: std::cell::RefCell<Option<AllowedContacts>>,
    /// The objects' solids of the last physics check, for the next.
    kept_bodies: std::cell::RefCell<robotc_cell::physics::Bodies>,
}

/// The obstacle objects of a scene and their poses in the cell.
type PlacedObjects = std::rc::Rc<[(usize, Pose)]>;

/// The contacts a collision world allowed: at a scene revision, for the involved objects
/// and the feed's partners.
struct AllowedContacts {
    revision: u64,
    involved: Vec<usize>,
    feeding: Option<Vec<usize>>,
    ignore: Vec<(PartId, PartId)>,
}

/// A sensor of the tool that tells whether a part is between the jaws.
#[derive(Clone, Copy, Debug, PartialEq)]
enum GraspSensor {
    /// `object_detected`: an input the program waits on (`urcap: false`, up to the
    /// gripper timeout) or the URCap's function it reads at once (the Hand-E).
    ObjectDetected { urcap: bool },
    /// `closed_sensor`: the jaws at their closed end, so nothing between them.
    ClosedSensor,
}

impl GraspSensor {
    fn of(tool: Option<&robotc_sema::model::ToolDef>) -> Option<GraspSensor> {
        let roles = timing::tool_roles(tool?);
        let has = |r: &str| roles.iter().any(|x| x == r);
        if has("object_detected") {
            Some(GraspSensor::ObjectDetected {
                urcap: has("activate"),
            })
        } else if has("closed_sensor") {
            Some(GraspSensor::ClosedSensor)
        } else {
            None
        }
    }

    fn describe(self) -> &'static str {
        match self {
            GraspSensor::ObjectDetected { .. } => "the gripper's object detection is off",
            GraspSensor::ClosedSensor => "the closed sensor is on",
        }
    }
}

/// Which sensor declaration would have caught a lost or missed grasp.
const GRASP_SENSOR_HELP: &str = "a grasp sensor would catch it: declare `signal closed_sensor: di N` (or `signal object_detected: di N`) in the tool block, and every target's program checks the grasp after the close and after every move while it holds a part";

/// The machine in the cell's initial state, ready for the first step.
fn machine<'a>(setup: &Setup<'a>, obs: &'a mut dyn Observer) -> Result<Machine<'a>, RobotError> {
    let p = setup.program;
    let robot = match (p.robots.first(), p.robots.len()) {
        (None, _) => return Err(RobotError::NoRobot),
        (Some(_), n) if n > 1 && setup.robot.is_none() => {
            return Err(RobotError::SeveralRobots {
                span: p.robots[1].span,
            })
        }
        (Some(r), _) => r,
    };
    let (model, tool) = robotc_cell::robot_models(robot, setup.robot)?;
    let tcp = robot
        .tool
        .as_ref()
        .map(|t| pose::from_xyz_rpy(t.tcp.xyz, t.tcp.rpy))
        .unwrap_or_else(Pose::identity);
    let base = pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy);
    let q = model.home();
    let start_tcp = base * model.fk(&q).unwrap_or_else(|_| Pose::identity()) * tcp;
    let mut m = Machine {
        p,
        base,
        tcp,
        robot_speed: robot.speed,
        robot_accel: robot.accel,
        q,
        t: 0.0,
        scene: SceneGraph::new(p, start_tcp),
        gripper_closed: false,
        attached: None,
        facts: setup.task.initial.facts.clone(),
        force_n: 0.0,
        torque_nm: 0.0,
        path_length_m: 0.0,
        gripper_cycles: 0,
        faults: setup.faults,
        inputs: setup.inputs,
        cell_outputs: vec![false; p.signals.len()],
        fault_used: vec![false; setup.faults.faults.len()],
        faults_seen: Vec::new(),
        obs,
        lines: Vec::new(),
        step_no: 0,
        skill: String::new(),
        loc: SourceLoc {
            file: String::new(),
            line: 0,
        },
        involved: Vec::new(),
        operator: OperatorState::default(),
        pressed: None,
        fed: None,
        feeding: None,
        place_target: None,
        attached_in_step: false,
        slip_done: false,
        last_linear: Default::default(),
        active: Vec::new(),
        reacting: false,
        physics_before: Default::default(),
        grasp_sensor: GraspSensor::of(robot.tool.as_ref()),
        simulating: false,
        grasp_lost: false,
        unnoticed: Vec::new(),
        kept_obstacles: Default::default(),
        placed: Default::default(),
        contacts: Default::default(),
        kept_bodies: Default::default(),
        model,
        tool,
    };
    m.physics_before = m.physics().iter().map(|v| v.key()).collect();
    Ok(m)
}

/// Runs a task from the cell's initial state. `Err` only when the run cannot start (no
/// robot, a model that does not load); everything that happens during the run is in the
/// report.
pub fn simulate(setup: &Setup, obs: &mut dyn Observer) -> Result<Outcome, RobotError> {
    simulate_from(setup, None, obs).map(|(o, _)| o)
}

/// Where a run left the machine — joints, clock, scene graph (world, held object),
/// gripper, process facts, force, the counters and the step numbering — so that a later
/// run continues from it instead of replaying what ran before (the REPL's `execute`).
/// Continuing a run that ended normally with more steps gives the state, the report's
/// totals and the lines that running all the steps as one task gives.
#[derive(Clone, Debug)]
pub struct Resume {
    q: Vec<f64>,
    t: f64,
    scene: SceneGraph,
    gripper_closed: bool,
    attached: Option<usize>,
    facts: Vec<FactEntry>,
    force_n: f64,
    torque_nm: f64,
    path_length_m: f64,
    gripper_cycles: usize,
    pressed: Option<nalgebra::Vector3<f64>>,
    physics_before: std::collections::HashSet<(robotc_diagnostics::Code, Vec<usize>)>,
    fault_used: Vec<bool>,
    /// The program believes it holds a part that is not in the jaws (no sensor saw it go).
    grasp_lost: bool,
    /// Steps begun so far (the next step's number is one more).
    step_no: usize,
    /// Steps completed so far.
    steps: usize,
}

impl Resume {
    /// The joint values the robot is at (rad).
    pub fn joints(&self) -> &[f64] {
        &self.q
    }

    /// The simulated time so far (s).
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// The scene graph as the run left it.
    pub fn scene(&self) -> &SceneGraph {
        &self.scene
    }

    /// The process facts established so far.
    pub fn facts(&self) -> &[FactEntry] {
        &self.facts
    }

    /// Whether the gripper is closed.
    pub fn gripper_closed(&self) -> bool {
        self.gripper_closed
    }

    /// The steps begun so far.
    pub fn steps_begun(&self) -> usize {
        self.step_no
    }
}

/// Runs `setup.task` from where `from` left the machine (from the cell's initial state,
/// with the gripper's activation, when `None`), and says where this run leaves it. The
/// report's counters and times are totals since the first run; its lines are this run's.
/// After a stopped run the machine continues from where the safe stop left it.
pub fn simulate_from(
    setup: &Setup,
    from: Option<&Resume>,
    obs: &mut dyn Observer,
) -> Result<(Outcome, Resume), RobotError> {
    let p = setup.program;
    let mut m = machine(setup, obs)?;
    m.simulating = true;
    let mut steps = 0;
    let mut first_no = 0;
    match from {
        Some(r) => {
            m.restore(r);
            steps = r.steps;
            first_no = r.step_no;
        }
        None => {
            // A gripper that needs it is activated first, as every program does.
            let activation = timing::activation_s(p.robots.first().and_then(|r| r.tool.as_ref()));
            if activation > 0.0 {
                m.dwell(activation);
            }
        }
    }
    let mut stopped = None;
    let mut stopped_step = None;
    // The readings of the task's branches so far: a branch's input is read when the first
    // step it guards comes up (where its `if` or `while` test stands), and the steps of
    // the other reading are skipped.
    let mut reads: Vec<robotc_sema::ir::Test> = Vec::new();
    for (k, step) in setup.task.steps.iter().enumerate() {
        let runs = loop {
            match robotc_sema::ir::next_test(step, &reads) {
                Ok(runs) => break runs,
                Err(branch) => {
                    let Some(b) = setup.task.branches.get(branch as usize) else {
                        break false;
                    };
                    let on = m.inputs.value_at(b.signal, m.t);
                    m.say(format!(
                        "read {} = {}  ({})",
                        p.signals[b.signal].name,
                        if on { "on" } else { "off" },
                        robotc_sema::print::branch(p, b)
                    ));
                    reads.push(robotc_sema::ir::Test { branch, reads: on });
                }
            }
        };
        if !runs {
            continue;
        }
        let i = first_no + k;
        m.begin_step(i + 1, step, (setup.locate)(step));
        m.say(format!(
            "step {} {}  @ {}",
            i + 1,
            robotc_sema::print::step_call(p, step),
            m.loc
        ));
        let result = m.apply_step_faults(step).and_then(|_| m.run_step(step));
        match result {
            Ok(()) => steps += 1,
            Err(stop) => {
                let reason = format!(
                    "step {} {} at {}: {}",
                    i + 1,
                    robotc_sema::print::step_call(p, step),
                    m.loc,
                    stop.message
                );
                m.say(format!("  stopped: {}", stop.message));
                m.record(vec![Event::Failure {
                    message: stop.message.clone(),
                }]);
                // The innermost failing skill call with an `on failure` reaction runs it;
                // without one, the safe stop.
                // A protective stop halts the program on every controller: no reaction.
                let reaction = m.active.iter().rev().find_map(|(sid, args)| {
                    step.reactions
                        .iter()
                        .find(|r| r.skill == p.skills[*sid].name && &r.args == args)
                        .filter(|_| !stop.protective)
                });
                match reaction {
                    Some(r) => m.react(step, r),
                    None => m.safe_stop(),
                }
                stopped = Some(reason);
                stopped_step = Some(k);
                break;
            }
        }
    }
    let faults_unused = setup
        .faults
        .faults
        .iter()
        .zip(&m.fault_used)
        .filter(|(_, used)| !**used)
        .map(|(f, _)| {
            let at = f
                .at_step
                .map(|s| format!(" at step {s}"))
                .unwrap_or_default();
            format!("line {}: {}{at} did not apply", f.line, f.kind.name())
        })
        .collect();
    let world = m.world();
    let report = RunReport {
        lines: std::mem::take(&mut m.lines),
        steps,
        gripper_cycles: m.gripper_cycles,
        stopped,
        stopped_step,
        cycle_time_s: m.t,
        path_length_m: m.path_length_m,
        faults_seen: std::mem::take(&mut m.faults_seen),
        faults_unused,
        unnoticed: std::mem::take(&mut m.unnoticed),
    };
    let resume = Resume {
        q: m.q.clone(),
        t: m.t,
        scene: m.scene.clone(),
        gripper_closed: m.gripper_closed,
        attached: m.attached,
        facts: m.facts.clone(),
        force_n: m.force_n,
        torque_nm: m.torque_nm,
        path_length_m: m.path_length_m,
        gripper_cycles: m.gripper_cycles,
        pressed: m.pressed,
        physics_before: m.physics_before.clone(),
        fault_used: m.fault_used.clone(),
        grasp_lost: m.grasp_lost,
        step_no: m.step_no,
        steps,
    };
    Ok((
        Outcome {
            report,
            world,
            scene: m.scene,
        },
        resume,
    ))
}

pub(crate) use robotc_cell::poses::pose_of_record as pose_of;

/// Applies the process facts of an `ensures` (fastened, aligned, user facts): the
/// simulator establishes them when the skill's motions ran to their end. Locations and
/// holding are not applied: they are the scene graph's and are only checked.
fn apply_facts(p: &Program, w: &mut World, c: &CondExpr, args: &[Value], negated: bool) {
    match c {
        CondExpr::And(l) => l.iter().for_each(|c| apply_facts(p, w, c, args, negated)),
        CondExpr::Not(inner) => apply_facts(p, w, inner, args, !negated),
        CondExpr::Pred(Pred::Fastened(..) | Pred::Aligned(..) | Pred::User(..), span) => {
            apply(p, w, c, args, *span, negated)
        }
        _ => {}
    }
}

/// The object of a target that a guarded move touches, if the target has one.
fn touched(t: &Target) -> Option<usize> {
    match t {
        Target::Grasp { object, .. } => Some(*object),
        Target::Place { location, .. } => match location {
            Value::Object(o) => Some(*o),
            _ => None,
        },
        Target::Above { target, .. } => touched(target),
        Target::Hand { operator } => Some(*operator),
        Target::Here | Target::Pose { .. } => None,
    }
}

/// A guarded move's contact as the simulator models it: what it touches pushes back with
/// [`process::CONTACT_STIFFNESS`] from `threshold / stiffness` before the nominal contact
/// on (so the force reaches the threshold there and goes on rising past it), unless a
/// fault took it away; an operator who grabs early pulls once the TCP is that close.
pub(crate) struct Guard {
    /// What the move goes to (the operator's hand starts the operator's pull).
    pub target: Target,
    pub threshold: f64,
    /// The nominal contact (the verified target) in the cell.
    pub contact: Pose,
    /// The direction of travel toward it (unit, cell frame).
    pub dir: nalgebra::Vector3<f64>,
    pub present: bool,
    /// An early pull at this step: (fault index, distance before the contact, force).
    pub early: Option<(usize, f64, f64)>,
}

impl Guard {
    /// How far the nominal contact still is ahead of `p` along the travel (m; negative
    /// past it).
    pub fn ahead(&self, p: &Pose) -> f64 {
        (self.contact.translation.vector - p.translation.vector).dot(&self.dir)
    }

    /// What the force sensor reads along the direction of travel at `p` (N).
    pub fn reading(&self, p: &Pose) -> f64 {
        process::force_reading(self.force_along(p))
    }

    /// The force on the TCP along the direction of travel at `p` (N): negative where the
    /// contact pushes back, positive where the operator pulls.
    pub fn force_along(&self, p: &Pose) -> f64 {
        let ahead = self.ahead(p);
        if let Some((_, before, force)) = self.early {
            if ahead <= before + 1e-9 {
                return force;
            }
        }
        if self.present {
            -process::contact_force(self.threshold, ahead)
        } else {
            0.0
        }
    }
}

impl Machine<'_> {
    /// Puts the machine where an earlier run left it.
    fn restore(&mut self, r: &Resume) {
        self.q = r.q.clone();
        self.t = r.t;
        self.scene = r.scene.clone();
        self.gripper_closed = r.gripper_closed;
        self.attached = r.attached;
        self.facts = r.facts.clone();
        self.force_n = r.force_n;
        self.torque_nm = r.torque_nm;
        self.path_length_m = r.path_length_m;
        self.gripper_cycles = r.gripper_cycles;
        self.pressed = r.pressed;
        self.physics_before = r.physics_before.clone();
        if r.fault_used.len() == self.fault_used.len() {
            self.fault_used = r.fault_used.clone();
        }
        self.grasp_lost = r.grasp_lost;
        self.step_no = r.step_no;
    }

    fn tcp_world(&self) -> Pose {
        self.tcp_at(&self.q)
    }

    fn tcp_at(&self, q: &[f64]) -> Pose {
        self.base * self.model.fk(q).unwrap_or_else(|_| Pose::identity()) * self.tcp
    }

    /// [`Machine::tcp_at`] of sample `i` of `path`, from the flange pose its check kept.
    fn tcp_of(&self, path: &JointPath, i: usize) -> Pose {
        self.base * path.flange(&self.model, i).unwrap_or_else(Pose::identity) * self.tcp
    }

    fn name(&self, o: usize) -> String {
        self.p.objects[o].name.clone()
    }

    /// The world the conditions are evaluated against, read off the scene graph.
    /// The physical violations of the simulated world (poses from the scene graph; what
    /// was removed counts as gone).
    fn physics(&self) -> Vec<robotc_cell::physics::Violation> {
        let n = self.p.objects.len();
        let poses: Vec<Pose> = (0..n).map(|o| self.scene.pose(self.p, o)).collect();
        let loc: Vec<Loc> = (0..n)
            .map(|o| {
                if self.scene.absent(o) {
                    Loc::Absent
                } else if self.scene.removed(o) {
                    Loc::Handed(None)
                } else {
                    self.scene.loc(o)
                }
            })
            .collect();
        robotc_cell::physics::check_kept(
            self.p,
            &robotc_cell::physics::State {
                poses: &poses,
                loc: &loc,
                facts: &self.facts,
            },
            &mut self.kept_bodies.borrow_mut(),
        )
    }

    fn world(&self) -> World {
        let n = self.p.objects.len();
        World {
            holding: self.scene.in_gripper(),
            holding_since: None,
            loc: (0..n).map(|o| self.scene.loc(o)).collect(),
            since: vec![None; n],
            facts: self.facts.clone(),
        }
    }

    fn say(&mut self, text: String) {
        let line = format!("[{:>8.2} s] {text}", self.t);
        self.obs.line(&line);
        self.lines.push(line);
    }

    fn record(&mut self, events: Vec<Event>) {
        if self.obs.wants_time() {
            self.obs.time(self.t);
        }
        if !self.obs.wants_trace() {
            return;
        }
        let rec = self.snapshot(&self.q.clone(), events);
        self.obs.trace(&rec);
    }

    fn snapshot(&self, q: &[f64], events: Vec<Event>) -> TraceRecord {
        let tcp = self.tcp_at(q);
        TraceRecord {
            t_s: self.t,
            step: self.step_no,
            skill: self.skill.clone(),
            span: self.loc.clone(),
            joints_rad: q.to_vec(),
            tcp: TcpPose {
                position_mm: pose::position_mm(&tcp),
                quaternion_wxyz: pose::quaternion_wxyz(&tcp.rotation),
            },
            gripper: if self.gripper_closed {
                "closed"
            } else {
                "open"
            },
            holding: self.scene.in_gripper().map(|o| self.name(o)),
            force_n: self.force_n,
            torque_nm: self.torque_nm,
            events,
        }
    }

    fn begin_step(&mut self, n: usize, step: &Step, loc: SourceLoc) {
        self.step_no = n;
        self.skill = step.skill.to_string();
        self.loc = loc;
        self.involved = robotc_cell::involved_objects(self.p, step);
        self.operator = OperatorState::default();
        self.place_target = None;
        self.attached_in_step = false;
        self.slip_done = false;
        self.last_linear.borrow_mut().clear();
    }

    fn fault_seen(&mut self, index: usize, message: String) {
        self.fault_used[index] = true;
        let kind = self.faults.faults[index].kind.name();
        self.say(format!("  fault {kind}: {message}"));
        self.faults_seen
            .push(format!("step {}: {kind}: {message}", self.step_no));
        self.record(vec![Event::Fault {
            fault: kind.to_string(),
            message,
        }]);
    }

    /// The faults that act before a step: an object taken away, an obstacle appearing.
    fn apply_step_faults(&mut self, step: &Step) -> Result<(), Stop> {
        let faults = self.faults;
        for (index, f) in faults.faults.iter().enumerate() {
            if f.at_step != Some(self.step_no) {
                continue;
            }
            match &f.kind {
                FaultKind::ObjectRemoved { object } => {
                    let o = object.or_else(|| {
                        step.args.iter().find_map(|a| match a {
                            Value::Object(o) => Some(*o),
                            _ => None,
                        })
                    });
                    let Some(o) = o else { continue };
                    if self.scene.removed(o) || self.scene.parent(o) == Frame::Gripper {
                        continue;
                    }
                    let was = self.world().describe_loc(self.p, o);
                    self.scene.remove(o);
                    self.fault_seen(index, format!("{} was taken away ({was})", self.name(o)));
                }
                FaultKind::Obstacle { size_m, at_m } => {
                    let centre = match at_m {
                        Some(c) => pose::from_xyz_rpy(*c, [0.0; 3]),
                        None => self.midway_of_first_move(step),
                    };
                    let name = format!("obstacle {}", self.scene.obstacles.len() + 1);
                    let c = pose::position_mm(&centre);
                    self.scene.obstacles.push(Obstacle {
                        name: name.clone(),
                        half_extents: size_m.map(|s| s / 2.0),
                        centre,
                    });
                    self.fault_seen(
                        index,
                        format!(
                            "a {:.0} × {:.0} × {:.0} mm box ({name}) appeared at [{:.0}, {:.0}, {:.0}] mm",
                            size_m[0] * 1000.0,
                            size_m[1] * 1000.0,
                            size_m[2] * 1000.0,
                            c[0],
                            c[1],
                            c[2]
                        ),
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The TCP halfway through the step's first move (where an obstacle without a
    /// position is put).
    fn midway_of_first_move(&self, step: &Step) -> Pose {
        for node in &step.motions {
            let Some(sol) = &node.solution else { continue };
            return match node.motion {
                Motion::Approach { .. } | Motion::MoveJoint { .. } => {
                    let mid: Vec<f64> = self
                        .q
                        .iter()
                        .zip(&sol.joints_rad)
                        .map(|(a, b)| (a + b) / 2.0)
                        .collect();
                    self.tcp_at(&mid)
                }
                _ => pose::interpolate(&self.tcp_world(), &pose_of(&sol.tcp_world), 0.5),
            };
        }
        self.tcp_world()
    }

    fn run_step(&mut self, step: &Step) -> Result<(), Stop> {
        let p = self.p;
        self.active.clear();
        for seg in segments(p, step) {
            match seg {
                Segment::Enter { skill, args } => {
                    let w = self.world();
                    if let Some(c) = p.skills[skill]
                        .requires
                        .iter()
                        .find(|c| !eval(p, &w, c, &args))
                    {
                        let what = self.explain(c, &args, &w);
                        let msg = format!(
                            "`{}` requires {} but it does not hold{what}",
                            p.skills[skill].name,
                            show_cond(p, c, &args)
                        );
                        // The controller checks no condition: it carries on.
                        self.unnoticed(msg);
                    }
                    self.record(vec![Event::StepStart {
                        skill: p.skills[skill].name.clone(),
                    }]);
                    self.active.push((skill, args));
                }
                Segment::Motion(k) => {
                    self.motion(step, k)?;
                }
                Segment::Exit { skill, args } => {
                    let mut w = self.world();
                    for c in &p.skills[skill].ensures {
                        apply_facts(p, &mut w, c, &args, false);
                    }
                    self.facts = w.facts.clone();
                    if let Some(c) = p.skills[skill]
                        .ensures
                        .iter()
                        .find(|c| !eval(p, &w, c, &args))
                    {
                        let what = self.explain(c, &args, &w);
                        self.unnoticed(format!(
                            "`{}` ensures {} but after it that does not hold{what}",
                            p.skills[skill].name,
                            show_cond(p, c, &args)
                        ));
                    }
                    // The simulated world after the skill must be one that can exist,
                    // checked by the verifier's own checker.
                    if let Some(v) = self
                        .physics()
                        .into_iter()
                        .find(|v| !self.physics_before.contains(&v.key()))
                    {
                        let msg = format!(
                            "after `{}` the world cannot exist ({}): {}",
                            p.skills[skill].name,
                            v.code(),
                            v.message(p)
                        );
                        self.unnoticed(msg);
                    }
                    self.record(vec![Event::StepEnd {
                        skill: p.skills[skill].name.clone(),
                    }]);
                    self.active.pop();
                }
            }
        }
        Ok(())
    }

    /// Where the objects a condition names actually are, for its message.
    fn explain(&self, _c: &CondExpr, args: &[Value], w: &World) -> String {
        let mut parts = Vec::new();
        if let Some(h) = w.holding {
            parts.push(format!("the gripper holds {}", self.name(h)));
        } else if args.iter().any(|a| matches!(a, Value::Object(_))) {
            parts.push("the gripper holds nothing".into());
        }
        for a in args {
            if let Value::Object(o) = a {
                if self.p.objects[*o].human {
                    continue;
                }
                if self.scene.removed(*o) {
                    parts.push(format!("{} is gone", self.name(*o)));
                } else if w.holding != Some(*o) {
                    parts.push(format!(
                        "{} is {}",
                        self.name(*o),
                        w.describe_loc(self.p, *o)
                    ));
                }
            }
        }
        if parts.is_empty() {
            String::new()
        } else {
            format!(": {}", parts.join(", "))
        }
    }

    /// A failure the simulator sees in its world that the controller cannot sense: the
    /// run carries on, as the controller would, and the report says so (once per message),
    /// with the sensor declaration that would catch it.
    fn unnoticed(&mut self, what: String) {
        let help = if self.grasp_lost {
            GRASP_SENSOR_HELP
        } else {
            "no sensor the cell declares can see it"
        };
        let msg = format!(
            "step {} {} at {}: {what}; the controller cannot notice this and carries on ({help})",
            self.step_no, self.skill, self.loc
        );
        if self.unnoticed.iter().any(|u| u == &msg) {
            return;
        }
        self.say(format!("  unnoticed: {what}"));
        self.record(vec![Event::Unnoticed {
            message: what.clone(),
        }]);
        self.unnoticed.push(msg);
    }

    /// The grasp check every target's program makes after a move while it holds a part
    /// (docs/targets/io.md): a part that is no longer in the jaws stops the run where the
    /// tool has a grasp sensor; without one nothing sees it.
    fn check_grasp_held(&mut self, text: &str) -> Result<(), Stop> {
        let Some(o) = self.attached else {
            return Ok(());
        };
        if !self.simulating || self.reacting || self.scene.in_gripper() == Some(o) {
            return Ok(());
        }
        match self.grasp_sensor {
            Some(s) => Err(Stop::new(format!(
                "lost grasp: {} is no longer in the jaws after `{text}` ({})",
                self.name(o),
                s.describe()
            ))),
            None => {
                if !self.grasp_lost {
                    self.grasp_lost = true;
                    let what = format!("{} is no longer in the jaws after `{text}`", self.name(o));
                    self.unnoticed(what);
                }
                Ok(())
            }
        }
    }

    fn motion(&mut self, step: &Step, k: usize) -> Result<(), Stop> {
        self.run_node(step, &step.motions[k], k)
    }

    /// Makes one motion of `step` (`k`: its index there, or past the end for a reaction's).
    fn run_node(&mut self, step: &Step, node: &MotionNode, k: usize) -> Result<(), Stop> {
        let text = robotc_sema::print::motion(self.p, &node.motion);
        let need = |what: &str| -> Result<&robotc_sema::ir::Solution, Stop> {
            node.solution.as_deref().ok_or_else(|| {
                Stop::new(format!(
                    "`{what}` has no verified joint solution (run `robotc check` and fix its errors first)"
                ))
            })
        };
        match &node.motion {
            Motion::Approach { target, .. } => {
                let sol = need(&text)?;
                self.note_target(target);
                self.planned_vias(sol, JointSettings::FULL, k, &text)?;
                self.joint_move(&sol.joints_rad.clone(), JointSettings::FULL, k, &text)?;
            }
            Motion::MoveJoint {
                target,
                speed_m_s,
                accel_m_s2,
            } => {
                let sol = need(&text)?;
                self.note_target(target);
                let settings = JointSettings::resolve(&self.model, *speed_m_s, *accel_m_s2);
                self.planned_vias(sol, settings, k, &text)?;
                self.joint_move(&sol.joints_rad.clone(), settings, k, &text)?;
            }
            Motion::MoveLinear {
                target,
                speed_m_s,
                accel_m_s2,
            } => {
                let sol = need(&text)?;
                self.note_target(target);
                let settings = self.cartesian(*speed_m_s, *accel_m_s2);
                self.linear_move(&pose_of(&sol.tcp_world), settings, k, &text)?;
            }
            Motion::GuardedMove {
                target,
                force_n,
                speed_m_s,
                accel_m_s2,
            } => {
                let sol = need(&text)?;
                self.note_target(target);
                let settings = self.cartesian(*speed_m_s, *accel_m_s2);
                let guard = self.guard(target, *force_n, &pose_of(&sol.tcp_world));
                self.guarded_move(guard, settings, k, &text)?;
            }
            Motion::Retract { distance_m } => {
                // To the verified target (what every target's program is sent to), else
                // back along the tool axis from here.
                let to = match node.solution.as_deref() {
                    Some(sol) => pose_of(&sol.tcp_world),
                    None => {
                        self.tcp_world() * pose::from_xyz_rpy([0.0, 0.0, -distance_m], [0.0; 3])
                    }
                };
                let settings = self.cartesian(None, None);
                self.linear_move(&to, settings, k, &text)?;
            }
            Motion::Open => self.open(),
            Motion::Close => self.close()?,
            Motion::Attach { object } => self.attach(*object)?,
            Motion::Detach { object } => {
                if self.attached == Some(*object) {
                    self.attached = None;
                }
                self.record(vec![Event::Detach {
                    object: self.name(*object),
                }]);
            }
            Motion::WaitForce { force_n, timeout_s } => {
                self.wait_force(step, *force_n, *timeout_s)?
            }
            Motion::Rotate {
                angle_rad,
                torque_nm,
                feed,
            } => {
                let feed = feed.as_ref().map(|f| {
                    (
                        f.distance_m,
                        robotc_cell::thread_partners(self.p, step, f.object),
                    )
                });
                self.rotate(*angle_rad, *torque_nm, feed, k, &text)?
            }
            Motion::Wait { duration_s } => self.dwell(timing::wait_s(*duration_s)),
            Motion::SetSignal { signal, on } => self.set_cell_output(*signal, *on),
            Motion::PulseSignal { signal, duration_s } => {
                self.set_cell_output(*signal, true);
                self.dwell(timing::wait_s(*duration_s));
                self.set_cell_output(*signal, false);
            }
            Motion::WaitSignal {
                signal,
                on,
                timeout_s,
            } => self.wait_signal(*signal, *on, *timeout_s, &text)?,
        }
        let moved = matches!(
            node.motion,
            Motion::Approach { .. }
                | Motion::MoveJoint { .. }
                | Motion::MoveLinear { .. }
                | Motion::GuardedMove { .. }
                | Motion::Retract { .. }
        );
        self.record(vec![Event::MotionEnd {
            motion: text.clone(),
        }]);
        if moved {
            self.check_grasp_held(&text)?;
        }
        Ok(())
    }

    /// A linear move's TCP speed and acceleration: its own, else the robot's defaults.
    fn cartesian(&self, speed: Option<f64>, accel: Option<f64>) -> CartesianSettings {
        CartesianSettings::resolve(speed, accel, self.robot_speed, self.robot_accel)
    }

    fn note_target(&mut self, t: &Target) {
        let mut cur = t;
        while let Target::Above { target, .. } = cur {
            cur = target;
        }
        if matches!(cur, Target::Place { .. } | Target::Hand { .. }) {
            self.place_target = Some(cur.clone());
        }
    }

    /// Sets one of the cell's digital outputs.
    pub(crate) fn set_cell_output(&mut self, signal: usize, on: bool) {
        self.cell_outputs[signal] = on;
        self.record(vec![Event::Output {
            signal: self.p.signals[signal].name.clone(),
            on,
        }]);
    }

    /// Waits until the cell's input `signal` is `on` (or off), as the input schedule says:
    /// at most `timeout` when given; a wait the schedule never ends stops the run.
    fn wait_signal(
        &mut self,
        signal: usize,
        on: bool,
        timeout: Option<f64>,
        text: &str,
    ) -> Result<(), Stop> {
        let sig = &self.p.signals[signal];
        let state = if on { "on" } else { "off" };
        match (self.inputs.first_time(signal, on, self.t), timeout) {
            (Some(at), Some(limit)) if at - self.t > limit + 1e-12 => {
                self.dwell(limit);
                Err(Stop::new(format!(
                    "`{text}` timed out: `{}` ({}) was not {state} within {} s",
                    sig.name,
                    sig.declared(),
                    robotc_sema::print::fmt_num(limit)
                )))
            }
            (Some(at), _) => {
                self.dwell(at - self.t);
                self.record(vec![Event::Input {
                    signal: sig.name.clone(),
                    on,
                }]);
                if on {
                    self.arrive(signal)?;
                }
                Ok(())
            }
            (None, Some(limit)) => {
                self.dwell(limit);
                Err(Stop::new(format!(
                    "`{text}` timed out: `{}` ({}) was not {state} within {} s",
                    sig.name,
                    sig.declared(),
                    robotc_sema::print::fmt_num(limit)
                )))
            }
            (None, None) => Err(Stop::new(format!(
                "`{text}` would wait forever: the input schedule never turns `{}` ({}) {state} after {} s{}",
                sig.name,
                sig.declared(),
                robotc_sema::print::fmt_num(self.t),
                if self.inputs.last_change() > 0.0 {
                    String::new()
                } else {
                    " (give the run an input schedule: `robotc run --inputs FILE.jsonl`)".to_string()
                }
            ))),
        }
    }

    /// A `wait for SIGNAL` completed: when a kind arrives on the signal (`arrives at
    /// belt.P1 when part_present`), its next part, the lowest-numbered one not arrived
    /// yet, is now in the arrival's slot. The simulator finds the slot from its own
    /// scene: a part still there stops the run (verification refuses that program, E1227).
    pub(crate) fn arrive(&mut self, signal: usize) -> Result<(), Stop> {
        let p = self.p;
        let Some(a) = p.arrivals.iter().find(|a| a.signal == signal) else {
            return Ok(());
        };
        let slot = p.slot_path(a.slot);
        if let Some(there) = (0..p.objects.len())
            .find(|&o| !self.scene.removed(o) && self.scene.parent(o) == Frame::Slot(a.slot))
        {
            return Err(Stop::new(format!(
                "a `{}` arrives at {slot}, but {} is still there",
                p.kinds[a.kind].name,
                self.name(there)
            )));
        }
        let Some(next) = a.instances.clone().find(|&o| self.scene.absent(o)) else {
            return Err(Stop::new(format!(
                "more `{}` parts arrive at {slot} than verification counted ({})",
                p.kinds[a.kind].name,
                a.instances.len()
            )));
        };
        self.scene.arrive(next);
        self.say(format!("  {} arrives at {slot}", self.name(next)));
        // Where the robot stands now, the part must have room (the belt would push it
        // into the jaws or the arm): verification refuses that program too (E0705).
        let contact = {
            let (world, ignore) = self.collision_world();
            let held = self.held_shape();
            world
                .first_collision(&self.q, held.as_ref(), &ignore)
                .ok()
                .flatten()
        };
        let is_next = |id: PartId| matches!(id, PartId::Obstacle(i) if i == next);
        if let Some(c) = contact.filter(|c| is_next(c.a) || is_next(c.b)) {
            let robot = if is_next(c.b) { c.a_name } else { c.b_name };
            return Err(Stop::new(format!(
                "{} arrives at {slot} inside the {robot}",
                self.name(next)
            )));
        }
        Ok(())
    }

    /// Time passes with the arm still (gripper, waits).
    fn dwell(&mut self, d: f64) {
        if self.obs.wants_trace() || self.obs.wants_time() {
            let period = self.obs.sample_period_s().max(1e-3);
            let t0 = self.t;
            let mut k = 1.0;
            while k * period < d {
                self.t = t0 + k * period;
                self.record(Vec::new());
                k += 1.0;
            }
            self.t = t0;
        }
        self.t += d;
    }

    fn collision_world(&self) -> (CollisionWorld<'_>, Vec<(PartId, PartId)>) {
        let mut kept = self.kept_obstacles.borrow_mut();
        // The worlds of earlier moves are gone, so the set is updated in place.
        let set = std::sync::Arc::make_mut(&mut kept);
        // The object slots hold the objects of the scene they were last brought to: at
        // the same revision (and no object following the TCP) they are those of this one.
        let revision = self.scene.revision();
        let last = self.placed.borrow().clone();
        let (objects, kept_revision) = match last {
            Some((Some(r), objects)) if r == revision => (objects, Some(r)),
            last => {
                let objects: PlacedObjects = self.scene.obstacle_objects(self.p).into();
                let last = last.as_ref().map(|(_, o)| &o[..]);
                robotc_cell::place_obstacles_since(self.p, &self.base, set, &objects, last);
                let follows = objects
                    .iter()
                    .any(|(o, _)| self.scene.follows_tcp(self.p, *o));
                let r = (!follows).then_some(revision);
                *self.placed.borrow_mut() = Some((r, objects.clone()));
                (objects, r)
            }
        };
        // The fault obstacles, in the slots after the objects'.
        let n = self.p.objects.len();
        set.truncate(n + self.scene.obstacles.len());
        for (k, ob) in self.scene.obstacles.iter().enumerate() {
            let half_extents = ob.half_extents;
            // No key (`u64::MAX`): built again each time (there are few).
            let _ = set.place(
                n + k,
                u64::MAX,
                &ob.name,
                || Primitive::Box { half_extents },
                self.base.inverse() * ob.centre,
            );
        }
        let touch = match &self.feeding {
            Some(partners) => robotc_cell::Touch::Feed(partners),
            None => robotc_cell::Touch::Step(&self.involved),
        };
        let kept_contacts = self.contacts.borrow().as_ref().and_then(|c| {
            (Some(c.revision) == kept_revision
                && c.involved == self.involved
                && c.feeding == self.feeding)
                .then(|| c.ignore.clone())
        });
        let ignore = match kept_contacts {
            Some(ignore) => ignore,
            None => {
                let ignore =
                    robotc_cell::intended_contacts(self.p, &self.base, set, &objects, touch);
                *self.contacts.borrow_mut() = kept_revision.map(|revision| AllowedContacts {
                    revision,
                    involved: self.involved.clone(),
                    feeding: self.feeding.clone(),
                    ignore: ignore.clone(),
                });
                ignore
            }
        };
        let w = robotc_cell::kept_collision_world(&self.model, self.tool.as_ref(), kept.clone());
        (w, ignore)
    }

    fn held_shape(&self) -> Option<robotc_geometry::Attached> {
        let o = self.scene.in_gripper()?;
        robotc_cell::held_attached(self.p, o, &self.tcp, &self.scene.local(o))
    }

    /// A slip armed for motion `k` of this step (`None`: no motion of the step): the part
    /// falls halfway through it.
    fn slip_armed(&self, k: Option<usize>) -> Option<usize> {
        if self.slip_done || self.reacting || self.scene.in_gripper().is_none() {
            return None;
        }
        self.faults.faults.iter().position(|f| {
            f.at_step == Some(self.step_no)
                && match f.kind {
                    FaultKind::GraspSlip { motion: Some(m) } => k.map(|k| k + 1) == Some(m),
                    FaultKind::GraspSlip { motion: None } => k.is_some() && self.attached_in_step,
                    _ => false,
                }
        })
    }

    /// The via configurations of a planned motion, each a joint move with an exact stop
    /// (as every target emits them), checked like any joint move.
    fn planned_vias(
        &mut self,
        sol: &robotc_sema::ir::Solution,
        settings: JointSettings,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        for via in sol.planned.iter().flat_map(|p| &p.vias_rad) {
            self.joint_move(via, settings, k, text)?;
            // The arm stops at a via (an exact stop on every target): a motion end of
            // its own, named as the emitted programs mark it.
            self.record(vec![Event::MotionEnd {
                motion: format!("{text} (planned via point)"),
            }]);
        }
        Ok(())
    }

    fn joint_move(
        &mut self,
        to: &[f64],
        settings: JointSettings,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        if let Some((j, v)) = self.model.first_limit_violation(to, 1e-9) {
            return Err(Stop::new(format!(
                "`{text}` needs joint {} at {:.1}°, outside its limits",
                j + 1,
                v.to_degrees()
            )));
        }
        let path =
            robotc_geometry::interpolate_joint_move(&self.model, &self.q, to, 1f64.to_radians())
                .map_err(|e| Stop::new(format!("`{text}` cannot be executed: {e}")))?;
        {
            let (world, ignore) = self.collision_world();
            let held = self.held_shape();
            match world.first_collision_along(&path.samples, held.as_ref(), &ignore) {
                Ok(None) => {}
                Ok(Some(hit)) => {
                    return Err(Stop::protective(format!(
                        "the path check of `{text}` found that the {} would hit {} at {:.0} % of the move; the robot stopped before it",
                        hit.contact.a_name,
                        hit.contact.b_name,
                        hit.fraction * 100.0
                    )))
                }
                Err(e) => return Err(Stop::new(format!("`{text}` cannot be checked: {e}"))),
            }
        }
        let duration =
            robotc_geometry::joint_move_duration_with(&self.model, &self.q, to, settings)
                .map_err(|e| Stop::new(format!("`{text}` cannot be timed: {e}")))?;
        // The synchronised profile: every joint follows the leading one's trapezoid.
        let lead = speeds::joint_profile(&self.model, &self.q, to, settings);
        let profile = Trapezoid::new(
            to.get(lead.lead)
                .zip(self.q.get(lead.lead))
                .map_or(0.0, |(b, a)| b - a),
            lead.velocity_rad_s,
            lead.accel_rad_s2,
        );
        let nominal = profile.duration();
        self.force_n = 0.0;
        self.follow(
            &path,
            None,
            duration,
            &|t| stretched_fraction(&profile, nominal, duration, t),
            Some(k),
            None,
        );
        Ok(())
    }

    /// What a guarded move from the TCP now toward the nominal contact `contact` (world)
    /// touches: the object of `target` unless a fault took it away, and an operator who
    /// grabs early at this step.
    fn guard(&self, target: &Target, threshold: f64, contact: &Pose) -> Guard {
        let present = touched(target).is_none_or(|o| !self.scene.removed(o))
            && !(matches!(target, Target::Hand { .. }) && self.operator_absent());
        Guard {
            target: target.clone(),
            threshold,
            contact: *contact,
            dir: contact::travel_direction(&self.tcp_world(), contact),
            present,
            early: self
                .early_pull()
                .filter(|(_, _, force)| *force >= threshold),
        }
    }

    /// The simulator's own guarded move: sent [`contact::GUARD_OVERSHOOT_M`] past the
    /// nominal contact, it stops at the first reading of the guard cycle at which the
    /// force along the travel changed by more than the threshold since the start
    /// (robotc_geometry::contact, the rule every target's program follows).
    fn guarded_move(
        &mut self,
        guard: Guard,
        settings: CartesianSettings,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        let start = self.tcp_world();
        let to = contact::overshoot_target(&start, &guard.contact);
        // The whole way to the overshoot must be reachable; only the part travelled is
        // checked for collisions (by `linear_segment`), as a controller meets them.
        let opts = LinearMoveOptions {
            tcp: self.tcp,
            ..LinearMoveOptions::default()
        };
        let path = robotc_geometry::check_linear_move(
            &self.model,
            &self.q,
            &(self.base.inverse() * to),
            &opts,
        )
        .map_err(|e| Stop::new(format!("`{text}` cannot be executed: {e}")))?;
        let timed = timing::linear_move(&self.model, &path.samples, settings, &|i| {
            self.tcp_of(&path, i)
        });
        let (cart, rot) = (timed.cart, timed.rot);
        let shape = if cart.duration() > 0.0 { cart } else { rot };
        let (nominal, duration) = (shape.duration(), timed.duration_s);
        let at = |t: f64| stretched_fraction(&shape, nominal, duration, t);
        let f0 = guard.reading(&start);
        let mut n = 0.0;
        while n * contact::GUARD_CYCLE_S < duration {
            let p = pose::interpolate(&start, &to, at(n * contact::GUARD_CYCLE_S));
            if contact::guard_trips(guard.reading(&p) - f0, guard.threshold) {
                let stop_t = n * contact::GUARD_CYCLE_S;
                let f_stop = at(stop_t);
                let end = pose::interpolate(&start, &to, f_stop);
                let fraction = move |t: f64| (at(t) / f_stop.max(1e-12)).min(1.0);
                return self.linear_segment(
                    &end,
                    settings,
                    Some(&guard),
                    Some((stop_t, &fraction)),
                    k,
                    text,
                );
            }
            n += 1.0;
        }
        self.linear_segment(&to, settings, Some(&guard), None, k, text)
    }

    /// The straight-line path to `to` (world), checked for collisions.
    fn plan_linear(&self, to: &Pose, text: &str) -> Result<JointPath, Stop> {
        let opts = LinearMoveOptions {
            tcp: self.tcp,
            ..LinearMoveOptions::default()
        };
        let target_base = self.base.inverse() * to;
        let path = {
            let (world, ignore) = self.collision_world();
            let held = self.held_shape();
            robotc_geometry::check_linear_move_collision_free_after(
                &world,
                &self.q,
                &target_base,
                &opts,
                held.as_ref(),
                &ignore,
                &mut self.last_linear.borrow_mut(),
            )
        };
        path.map_err(|e| match &e.failure {
            robotc_geometry::LinearMoveFailure::Collision { contact } => Stop::protective(format!(
                "the path check of `{text}` found that the {} would hit {} at {:.0} % of the move; the robot stopped before it",
                contact.a_name, contact.b_name, e.fraction * 100.0
            )),
            _ => Stop::new(format!("`{text}` cannot be executed: {e}")),
        })
    }

    fn linear_move(
        &mut self,
        to: &Pose,
        settings: CartesianSettings,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        self.linear_segment(to, settings, None, None, k, text)
    }

    /// A straight-line move to `to` (world). With a guard, the contact model gives the
    /// force along the way and at the end, and the events say whether the guard tripped
    /// there. `timed`: the duration and progress of a move cut short by its guard (else
    /// the time model's for the whole path).
    fn linear_segment(
        &mut self,
        to: &Pose,
        settings: CartesianSettings,
        guard: Option<&Guard>,
        timed: Option<(f64, &dyn Fn(f64) -> f64)>,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        let path = self.plan_linear(to, text)?;
        let start = self.tcp_world();
        let mut events = Vec::new();
        // Lines about the move are said when it ends, at the time they happen.
        let mut said = Vec::new();
        let mut end_force = 0.0;
        if let Some(g) = guard {
            let f_end = g.force_along(to);
            let tripped = contact::guard_trips(g.reading(to) - g.reading(&start), g.threshold);
            end_force = -f_end;
            match g.early {
                Some((index, before, force)) if g.ahead(to) <= before + 1e-9 => {
                    // The operator grabs the object while the robot still descends: the
                    // guard sees the pull.
                    self.operator.pulling = Some(force);
                    self.fault_used[index] = true;
                    let msg = format!(
                        "the operator pulled with {force:.1} N while the robot was {:.0} mm above the hand: the guarded move stopped there",
                        before * 1000.0
                    );
                    said.push(format!("  fault operator_pulls_early: {msg}"));
                    self.faults_seen.push(format!(
                        "step {}: operator_pulls_early: {msg}",
                        self.step_no
                    ));
                    events.push(Event::Fault {
                        fault: "operator_pulls_early".into(),
                        message: msg,
                    });
                    events.push(Event::OperatorPull { force_n: force });
                    if tripped {
                        events.push(Event::ForceReached {
                            force_n: force,
                            threshold_n: g.threshold,
                        });
                    }
                }
                _ if tripped => {
                    events.push(Event::Contact { force_n: end_force });
                    events.push(Event::ForceReached {
                        force_n: end_force,
                        threshold_n: g.threshold,
                    });
                }
                _ => {
                    said.push(format!(
                        "  `{text}` reached its end {:.0} mm past the nominal contact without feeling {:.1} N",
                        -g.ahead(to) * 1000.0,
                        g.threshold
                    ));
                    events.push(Event::NoContact {
                        threshold_n: g.threshold,
                    });
                }
            }
        }
        // Path length, rotation and duration: the time model's (runtime/src/timing.rs).
        let whole = timing::linear_move(&self.model, &path.samples, settings, &|i| {
            self.tcp_of(&path, i)
        });
        let (cart, rot) = (whole.cart, whole.rot);
        let nominal = cart.duration();
        let shape = if nominal > 0.0 { cart } else { rot };
        let shape_nominal = shape.duration();
        let full = whole.duration_s;
        let duration = timed.map(|(d, _)| d).unwrap_or(full);
        let force_of = |f: f64| -> f64 {
            guard
                .map(|g| -g.force_along(&pose::interpolate(&start, to, f)))
                .unwrap_or(0.0)
        };
        let progress = |t: f64| match timed {
            Some((_, fr)) => fr(t),
            None => stretched_fraction(&shape, shape_nominal, full, t),
        };
        // The timing summed the TCP path's length already: the same sum, not computed again.
        let length = Some(whole.length_m);
        self.follow(&path, length, duration, &progress, Some(k), Some(&force_of));
        self.pressed = guard
            .filter(|g| end_force > 0.0 && g.ahead(to) < 0.0)
            .map(|g| g.dir * -g.ahead(to));
        for line in said {
            self.say(line);
        }
        self.force_n = end_force;
        if !events.is_empty() {
            self.record(events);
        }
        Ok(())
    }

    fn operator_absent(&self) -> bool {
        self.faults
            .faults
            .iter()
            .any(|f| f.at_step == Some(self.step_no) && f.kind == FaultKind::OperatorAbsent)
    }

    /// An early pull at this step: (fault index, distance before the hand, force).
    fn early_pull(&self) -> Option<(usize, f64, f64)> {
        let (_, force) = self.faults.operator_for(self.step_no);
        self.faults
            .faults
            .iter()
            .enumerate()
            .find_map(|(i, f)| match f.kind {
                FaultKind::OperatorPullsEarly { before_m } if f.at_step == Some(self.step_no) => {
                    Some((i, before_m, force))
                }
                _ => None,
            })
    }

    /// The TCP's path length along a sampled path (from the flange poses its check kept,
    /// else forward kinematics at every sample).
    fn path_length(&self, path: &JointPath) -> f64 {
        let mut len = 0.0;
        let mut prev = self.tcp_of(path, 0);
        for i in 1..path.samples.len() {
            let cur = self.tcp_of(path, i);
            len += (cur.translation.vector - prev.translation.vector).norm();
            prev = cur;
        }
        len
    }

    /// Moves along a checked path in `duration` seconds, `fraction(t)` giving the progress;
    /// records trace samples, adds the TCP path length (`length` when the caller has summed
    /// it already, by [`Machine::path_length`]'s sum), and lets an armed slip happen halfway.
    fn follow(
        &mut self,
        path: &JointPath,
        length: Option<f64>,
        duration: f64,
        fraction: &dyn Fn(f64) -> f64,
        k: Option<usize>,
        force: Option<&dyn Fn(f64) -> f64>,
    ) {
        self.pressed = None;
        self.fed = None;
        self.path_length_m += length.unwrap_or_else(|| self.path_length(path));
        // A screw in its thread cannot slip out of the jaws: a slip falls in the motion
        // after the feed.
        let slip = if self.feeding.is_some() {
            None
        } else {
            self.slip_armed(k)
        };
        let t0 = self.t;
        let sampling = self.obs.wants_trace() || self.obs.wants_time();
        let mut slip_pending = slip;
        if sampling {
            let period = self.obs.sample_period_s().max(1e-3);
            let mut i = 1.0;
            while i * period < duration {
                let tt = i * period;
                let f = fraction(tt);
                if let Some(index) = slip_pending {
                    if f >= 0.5 {
                        self.q = joints_at(path, 0.5);
                        self.scene.tcp = self.tcp_world();
                        self.slip(index);
                        slip_pending = None;
                    }
                }
                self.q = joints_at(path, f);
                self.scene.tcp = self.tcp_world();
                self.force_n = force.map(|g| g(f)).unwrap_or(0.0);
                self.t = t0 + tt;
                self.record(Vec::new());
                i += 1.0;
            }
        }
        if let Some(index) = slip_pending {
            self.t = t0 + duration / 2.0;
            self.q = joints_at(path, 0.5);
            self.scene.tcp = self.tcp_world();
            self.slip(index);
        }
        self.q = path
            .samples
            .last()
            .cloned()
            .unwrap_or_else(|| self.q.clone());
        self.scene.tcp = self.tcp_world();
        self.t = t0 + duration;
    }

    /// The held part slips out and falls.
    fn slip(&mut self, index: usize) {
        let Some(o) = self.scene.in_gripper() else {
            return;
        };
        self.slip_done = true;
        let at = self.scene.pose(self.p, o);
        let (frame, rest) = self.scene.landing_below(self.p, o, &at);
        self.scene.place(self.p, o, frame, &rest);
        let onto = self.frame_name(frame);
        let drop = (at.translation.z - rest.translation.z) * 1000.0;
        self.fault_seen(
            index,
            format!(
                "{} slipped out of the gripper and fell {drop:.0} mm onto {onto}",
                self.name(o)
            ),
        );
        self.record(vec![Event::Dropped {
            object: self.name(o),
            parent: onto,
        }]);
    }

    fn frame_name(&self, f: Frame) -> String {
        crate::world_out::frame_name(self.p, f)
    }

    /// The time the program gives a gripper stroke (`runtime::timing::gripper_s`).
    fn gripper_time(&self, close: bool) -> f64 {
        timing::gripper_s(self.p.robots.first().and_then(|r| r.tool.as_ref()), close)
    }

    /// The jaws close on what is at the fingers (nothing, with a missed-grasp fault); the
    /// grasp check that follows is the attach's.
    fn close(&mut self) -> Result<(), Stop> {
        self.dwell(self.gripper_time(true));
        self.gripper_closed = true;
        self.gripper_cycles += 1;
        let missed = (!self.reacting)
            .then(|| {
                self.faults.faults.iter().position(|f| {
                    f.at_step == Some(self.step_no) && f.kind == FaultKind::MissedGrasp
                })
            })
            .flatten()
            .filter(|&i| !self.fault_used[i]);
        let part = self.part_at_fingers().filter(|_| missed.is_none());
        if let (Some(i), Some(o)) = (missed, self.part_at_fingers()) {
            self.fault_seen(
                i,
                format!(
                    "the jaws closed on nothing: {} was pushed aside",
                    self.name(o)
                ),
            );
        }
        if let Some(o) = part {
            let at = self.scene.pose(self.p, o);
            self.scene.place(self.p, o, Frame::Gripper, &at);
            // A slip armed for the first motion after the grasp falls in it.
            self.attached_in_step = true;
        }
        self.record(vec![Event::Gripper {
            state: "closed".into(),
            part: part.map(|o| self.name(o)),
        }]);
        Ok(())
    }

    /// The object whose grasp (any of its kind's, or its own frame) is where the TCP is.
    fn part_at_fingers(&self) -> Option<usize> {
        let tcp = self.tcp_world();
        (0..self.p.objects.len()).find(|&o| {
            let obj = &self.p.objects[o];
            if obj.human || self.scene.removed(o) || self.scene.parent(o) == Frame::Gripper {
                return false;
            }
            let at = self.scene.pose(self.p, o);
            let near = |g: Pose| {
                let (d, a) = pose::distance(&(at * g), &tcp);
                d <= process::GRASP_TOL_M && a <= process::GRASP_TOL_RAD
            };
            near(Pose::identity())
                || obj
                    .props
                    .grasps
                    .iter()
                    .any(|g| near(pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy)))
        })
    }

    /// The grasp that follows a close (docs/targets/io.md): with a grasp sensor, an empty
    /// gripper is a missed grasp and stops the run at the step's line, as every target's
    /// program does; without one nothing sees it and the run carries on believing it
    /// holds the part.
    fn attach(&mut self, o: usize) -> Result<(), Stop> {
        if !self.gripper_closed {
            return Err(Stop::new(format!(
                "attach {} with an open gripper",
                self.name(o)
            )));
        }
        let wrong = match self.scene.in_gripper() {
            Some(x) if x == o => None,
            Some(x) => Some(format!(
                "the gripper closed on {}, not on {}",
                self.name(x),
                self.name(o)
            )),
            None => Some(format!(
                "the gripper closed on nothing: {} is not at its grasp",
                self.name(o)
            )),
        };
        if let Some(what) = wrong {
            let empty = self.scene.in_gripper().is_none();
            match self.grasp_sensor {
                Some(s) if empty && self.simulating => {
                    if s == (GraspSensor::ObjectDetected { urcap: false }) {
                        // The program waits the gripper timeout for the input.
                        self.dwell(speeds::GRIPPER_TIMEOUT_S);
                    }
                    return Err(Stop::new(format!(
                        "missed grasp: nothing in the jaws after the close ({}): {what}",
                        s.describe()
                    )));
                }
                _ if self.simulating => {
                    self.grasp_lost = true;
                    self.unnoticed(what);
                }
                _ => {}
            }
        }
        self.attached = Some(o);
        self.attached_in_step = true;
        self.record(vec![Event::Attach {
            object: self.name(o),
        }]);
        Ok(())
    }

    fn open(&mut self) {
        self.dwell(self.gripper_time(false));
        self.gripper_closed = false;
        let mut events = vec![Event::Gripper {
            state: "open".into(),
            part: None,
        }];
        if let Some(o) = self.scene.in_gripper() {
            let mut at = self.scene.pose(self.p, o);
            // Pressed against what the guarded move touched, the part is at the contact.
            if let Some(p) = self.pressed {
                at.translation.vector -= p;
            }
            // A screw the thread fed in is at its location, that far into the thread.
            let fed = self.fed.unwrap_or_default();
            at.translation.vector -= fed;
            let (frame, mut rest, fell) = self.resting_place(o, &at);
            if !fell {
                rest.translation.vector += fed;
                // Recorded where the place asked for within rounding, as the verifier
                // records it (`poses::released_pose`; not in a goal region, whose pose
                // the verifier chose).
                let asked = match frame {
                    Frame::Slot(_) => Some(self.scene.frame_pose(self.p, frame)),
                    Frame::Object(x) => Some(
                        self.scene.pose(self.p, x) * robotc_cell::poses::top_in_owner(self.p, x),
                    ),
                    _ => None,
                };
                rest = robotc_cell::poses::released_pose(rest, asked);
            }
            self.scene.place(self.p, o, frame, &rest);
            let parent = self.frame_name(frame);
            if fell {
                self.say(format!(
                    "  {} was released away from its target and fell onto {parent}",
                    self.name(o)
                ));
                events.push(Event::Dropped {
                    object: self.name(o),
                    parent,
                });
            } else {
                events.push(Event::Released {
                    object: self.name(o),
                    parent,
                });
            }
        }
        self.record(events);
    }

    /// Where a released part comes to rest: in the operator's hand if the operator holds
    /// it, at the step's place target if it is there, else wherever it falls.
    fn resting_place(&self, o: usize, at: &Pose) -> (Frame, Pose, bool) {
        match &self.place_target {
            Some(Target::Hand { operator })
                if self.operator.pulling.is_some()
                    || (!self.operator_absent() && !self.scene.removed(*operator)) =>
            {
                return (Frame::Hand(*operator), *at, false);
            }
            Some(Target::Place { location, .. }) => {
                let frame = match location {
                    Value::Slot(s) => Some(Frame::Slot(*s)),
                    Value::Object(x) => Some(match self.p.slot_named(*x, "top") {
                        Some(s) => Frame::Slot(s),
                        None => Frame::Object(*x),
                    }),
                    Value::Region(r) => Some(Frame::Region(*r)),
                    Value::Quantity(..) => None,
                };
                if let Some(f) = frame {
                    if self.at_location(f, location, at) {
                        return (f, *at, false);
                    }
                }
            }
            _ => {}
        }
        let (f, rest) = self.scene.landing_below(self.p, o, at);
        (f, rest, true)
    }

    /// Whether a part at `at` is at a location: within [`process::PLACE_TOL_M`] of a slot
    /// or an object's top, inside a region's box.
    fn at_location(&self, f: Frame, location: &Value, at: &Pose) -> bool {
        let p = self.p;
        let expected = match (f, location) {
            (Frame::Object(x), _) => self.scene.pose(p, x) * robotc_cell::poses::top_in_owner(p, x),
            (Frame::Region(r), _) => {
                let region = &p.regions[r];
                let centre =
                    self.scene.frame_pose(p, f) * robotc_cell::poses::region_in_parent(region);
                let local =
                    centre.inverse_transform_point(&nalgebra::Point3::from(at.translation.vector));
                let tol = process::PLACE_TOL_M;
                return (0..3).all(|i| local[i].abs() <= region.extent[i] / 2.0 + tol);
            }
            _ => self.scene.frame_pose(p, f),
        };
        (at.translation.vector - expected.translation.vector).norm() <= process::PLACE_TOL_M
    }

    fn wait_force(&mut self, step: &Step, threshold: f64, timeout: f64) -> Result<(), Stop> {
        let timeout = if timeout.is_finite() {
            timeout.max(0.0)
        } else {
            3600.0
        };
        if let Some(f) = self.operator.pulling {
            if f >= threshold {
                return Ok(());
            }
        }
        let held = self
            .scene
            .in_gripper()
            .map(|o| self.name(o))
            .unwrap_or_else(|| "the object".into());
        let human = step.args.iter().find_map(|a| match a {
            Value::Object(h) if self.p.objects[*h].human => Some(*h),
            _ => None,
        });
        let Some(h) = human else {
            self.dwell(timeout);
            return Err(Stop::new(format!(
                "no force of {threshold:.1} N within {timeout:.1} s (nobody to pull: the step has no operator)"
            )));
        };
        if let Some(index) =
            self.faults.faults.iter().position(|f| {
                f.at_step == Some(self.step_no) && f.kind == FaultKind::OperatorAbsent
            })
        {
            self.fault_seen(index, format!("{} does not take {held}", self.name(h)));
            self.dwell(timeout);
            return Err(Stop::new(format!(
                "the handover timed out: {} did not take {held} within {timeout:.1} s",
                self.name(h)
            )));
        }
        // The force along the withdrawal direction right after the contact stop: the hand's
        // press against the descent (the simulator's `force_n` is positive when pressing).
        let press = self.force_n.max(0.0);
        let baseline = -press;
        let hand_fault = self.faults.faults.iter().enumerate().find_map(|(i, f)| {
            (f.at_step == Some(self.step_no)
                && matches!(
                    f.kind,
                    FaultKind::TouchWithoutPull | FaultKind::HandWithdrawn
                ))
            .then_some((i, f.kind.clone()))
        });
        if let Some((index, kind)) = hand_fault {
            let (force_w, what) = match kind {
                FaultKind::TouchWithoutPull => (baseline, "touches the object but does not pull"),
                _ => (0.0, "withdraws the hand without taking the object"),
            };
            let pull = process::handover_pull(force_w, baseline);
            self.fault_seen(index, format!("{} {what}", self.name(h)));
            self.force_n = -force_w;
            self.dwell(timeout);
            return Err(Stop::new(format!(
                "the handover timed out after {timeout:.1} s: {} {what}; the pull along the withdrawal direction stayed at {pull:.1} N (relative to the {press:.1} N after the contact stop), below the {threshold:.1} N threshold",
                self.name(h)
            )));
        }
        let (delay, force) = self.faults.operator_for(self.step_no);
        self.mark_operator_settings_used();
        // The operator's pull replaces the hand's press.
        let pull = process::handover_pull(force, baseline);
        if pull >= threshold && delay <= timeout {
            self.dwell(delay);
            self.operator.pulling = Some(force);
            self.force_n = -force;
            self.record(vec![Event::OperatorPull { force_n: force }]);
            Ok(())
        } else {
            self.dwell(timeout);
            let why = if pull < threshold {
                format!("pulled with {pull:.1} N, below the {threshold:.1} N threshold")
            } else {
                format!("would pull only after {delay:.1} s")
            };
            Err(Stop::new(format!(
                "the handover timed out after {timeout:.1} s: {} {why}",
                self.name(h)
            )))
        }
    }

    fn mark_operator_settings_used(&mut self) {
        for (i, f) in self.faults.faults.iter().enumerate() {
            if matches!(f.kind, FaultKind::Operator { .. })
                && (f.at_step.is_none() || f.at_step == Some(self.step_no))
            {
                self.fault_used[i] = true;
            }
        }
    }

    /// A spindle run: the turn (the screw's torque, a jam fault) and, for a screw with a
    /// pitch, its thread feed `(distance, what the screw is threaded into)`: the TCP
    /// advances along the tool axis from where it is by the feed of the angle turned (all
    /// of it unless the screw jammed), as every program's relative move does, in the turn's
    /// time, checked like a linear move in the feed's collision world. The press of the
    /// guarded move before it stays (the thread carries the screw, not the contact).
    pub(crate) fn rotate(
        &mut self,
        angle: f64,
        limit: f64,
        feed: Option<(f64, Vec<usize>)>,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        let jam = self
            .faults
            .faults
            .iter()
            .enumerate()
            .find_map(|(i, f)| match f.kind {
                FaultKind::ScrewJam { at_rad }
                    if f.at_step == Some(self.step_no) && !self.reacting =>
                {
                    Some((i, at_rad.unwrap_or(angle.abs() / 3.0)))
                }
                _ => None,
            });
        let r: Rotation = process::rotate(angle, limit, jam.map(|j| j.1));
        let duration = timing::rotate_s(r.turned_rad);
        let t_end = self.t + duration;
        if let Some((distance, partners)) = feed {
            let turned = if angle != 0.0 {
                r.turned_rad / angle
            } else {
                1.0
            };
            let to = self.tcp_world() * pose::from_xyz_rpy([0.0, 0.0, distance * turned], [0.0; 3]);
            let uniform = |t: f64| {
                if duration > 0.0 {
                    (t / duration).min(1.0)
                } else {
                    1.0
                }
            };
            self.feed_segment(&to, partners, duration, &uniform, k, text)?;
        } else if self.obs.wants_trace() || self.obs.wants_time() {
            let period = self.obs.sample_period_s().max(1e-3);
            let t0 = self.t;
            let mut i = 1.0;
            while i * period < duration {
                let done = r.turned_rad.signum() * process::SPINDLE_SPEED * i * period;
                self.torque_nm = process::screw_torque(done, angle, limit);
                self.t = t0 + i * period;
                self.record(Vec::new());
                i += 1.0;
            }
            self.t = t0;
        }
        self.t = t_end;
        self.torque_nm = r.torque_nm;
        self.record(vec![Event::Rotation {
            angle_deg: r.turned_rad.to_degrees(),
            torque_nm: r.torque_nm,
            jammed: r.jammed,
        }]);
        if let (true, Some((index, _))) = (r.jammed, jam) {
            let msg = format!(
                "the torque reached its limit of {limit:.2} N·m after {:.0}° of {:.0}°",
                r.turned_rad.abs().to_degrees(),
                angle.abs().to_degrees()
            );
            self.fault_seen(index, msg.clone());
            // The jam rule every program follows (robotc_geometry::speeds::tighten_min_s):
            // the torque signal before the seating window is a jam; within it, it is where
            // a seated screw gives it, and no program can tell.
            let seen = angle < 0.0 || r.turned_rad.abs() + 1e-9 < angle.abs() - process::SEAT_ANGLE;
            if seen {
                return Err(Stop::new(format!(
                    "screw jam: {msg}; the part is not seated, so the robot stops where it is with the part in the gripper"
                )));
            }
            if self.simulating {
                self.unnoticed(format!(
                    "screw jam within the seating window: {msg}, where a seated screw reaches it"
                ));
            }
        }
        self.torque_nm = 0.0;
        Ok(())
    }

    /// A thread feed to `to` (cell frame) taking `duration` with the progress `fraction`:
    /// a linear segment in the feed's collision world (`partners`: what the screw is
    /// threaded into). The press of the guarded move before it stays, and how far the feed
    /// took the TCP is kept for where a released screw rests.
    pub(crate) fn feed_segment(
        &mut self,
        to: &Pose,
        partners: Vec<usize>,
        duration: f64,
        fraction: &dyn Fn(f64) -> f64,
        k: usize,
        text: &str,
    ) -> Result<(), Stop> {
        let from = self.tcp_world();
        let pressed = self.pressed;
        let settings = self.cartesian(None, None);
        self.feeding = Some(partners);
        let fed = self.linear_segment(to, settings, None, Some((duration, fraction)), k, text);
        self.feeding = None;
        fed?;
        self.pressed = pressed;
        self.fed = Some(self.tcp_world().translation.vector - from.translation.vector);
        Ok(())
    }

    /// Runs a skill's `on failure` reaction from where the robot stopped: each motion is
    /// checked before it is made (reach, limits, collisions) like every motion; one that
    /// cannot be made ends the reaction there. The program stops after it either way.
    fn react(&mut self, step: &Step, r: &robotc_sema::ir::Reaction) {
        let args: Vec<String> = r
            .args
            .iter()
            .map(|a| robotc_sema::print::value(self.p, a))
            .collect();
        self.say(format!("  reaction of {}({}):", r.skill, args.join(", ")));
        self.record(vec![Event::Reaction {
            skill: r.skill.clone(),
        }]);
        self.reacting = true;
        let mut outcome = Ok(());
        for node in &r.motions {
            // The language admits only target-free motions here; one that needs a verified
            // solution would end the reaction with that reason.
            match self.run_node(step, node, step.motions.len()) {
                Ok(()) => self.say(format!(
                    "    {}",
                    robotc_sema::print::motion(self.p, &node.motion)
                )),
                Err(e) => {
                    outcome = Err(e.message);
                    break;
                }
            }
        }
        self.reacting = false;
        let msg = match outcome {
            Ok(()) => format!("the reaction of `{}` ran; the robot stopped", r.skill),
            Err(e) => format!(
                "the reaction of `{}` stopped: {e}; the robot stopped where it is",
                r.skill
            ),
        };
        self.say(format!("  {msg}"));
        self.record(vec![Event::SafeStop { message: msg }]);
    }

    /// Stops the robot where it is, as every target's program does on a failure it
    /// detects and as a controller does on a protective stop: no program can check a path
    /// away from there against the cell. The gripper stays as it is (a held part is not
    /// dropped).
    fn safe_stop(&mut self) {
        let msg = "the robot stopped where it is".to_string();
        self.say(format!("  safe stop: {msg}"));
        self.record(vec![Event::SafeStop { message: msg }]);
    }
}

/// The joints a fraction `f` of the way along a sampled path (linear between samples).
fn joints_at(path: &JointPath, f: f64) -> Vec<f64> {
    let n = path.samples.len();
    if n == 1 || f <= 0.0 {
        return path.samples[0].clone();
    }
    if f >= 1.0 {
        return path.samples[n - 1].clone();
    }
    let i = path.fractions.partition_point(|x| *x <= f).clamp(1, n - 1);
    let (f0, f1) = (path.fractions[i - 1], path.fractions[i]);
    let s = if f1 > f0 { (f - f0) / (f1 - f0) } else { 1.0 };
    path.samples[i - 1]
        .iter()
        .zip(&path.samples[i])
        .map(|(a, b)| a + (b - a) * s)
        .collect()
}
