//! A robot controller on the simulator, for running emitted vendor programs: the target
//! interpreters of tests/targets/ parse a RAPID, URScript or Sunrise file and drive this
//! interface, which moves the same machine `robotc run` moves — the same kinematics,
//! collision checks, scene graph, contact and operator models and injected faults — but
//! with the parameters the emitted program gives (poses, joints, thresholds, timeouts,
//! signals) and the times the vendor's motion semantics give.
//!
//! What the controller takes from the verified task, and only that:
//! * which step is running, from the source markers (`file:line` and the motion's text)
//!   that the backends write before every operation, read like a debugger's line table:
//!   injected faults are per step, and a step's intended contacts are its collision
//!   exceptions;
//! * what a motion's target is in the cell (a grasp, a place, the operator's hand), which
//!   the simulator's physics needs to know what a guarded move touches and where a released
//!   part lands.
//!
//! It never checks a skill's `requires` or `ensures`: a real controller does not, so a
//! fault that the program does not notice leaves its traces in the world and the outcome.
//! docs/targets/interpreters.md describes the interface and its I/O wiring.

use super::{Machine, Outcome, RunReport, Setup};
use crate::process;
use crate::profile::Trapezoid;
use crate::trace::{Event, Observer, SourceLoc};
use robotc_cell::RobotError;
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::speeds;
use robotc_geometry::RobotModel;
use robotc_sema::ir::{Motion, MotionNode, PoseRecord, Solution, Step, Target, TaskIr};
use std::borrow::Cow;

/// Something the program did to the controller's I/O (kept in order for the comparison of
/// I/O events between targets).
#[derive(Clone, Debug, PartialEq)]
pub enum IoEvent {
    /// A digital output was set (`signal` as the wiring names it).
    Output { signal: String, on: bool },
    /// The payload beyond the tool was set (kg).
    Payload { kg: f64 },
}

/// What a physical signal of the cell is connected to.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Wire {
    /// One valve: on closes the jaws, off opens them.
    Valve,
    CloseValve,
    OpenValve,
    OpenSensor,
    ClosedSensor,
    SpindleStart,
    SpindleReverse,
    TorqueReached,
    /// A gripper that must be activated before its jaws move (the Hand-E).
    Activate,
    /// One of the cell's own outputs (`signal conveyor: do 5`): what it drives is outside
    /// the robot, the simulator records its changes.
    CellOutput(usize),
    /// One of the cell's own inputs (`signal part_present: di 3`), as the run's input
    /// schedule has it.
    CellInput(usize),
}

/// The controller. Every motion command returns `Err` when the robot could not make it
/// (a path check failed: the controller stops before a collision or a limit).
pub struct Controller<'a> {
    m: Machine<'a>,
    task: &'a TaskIr,
    locate: &'a dyn Fn(&Step) -> SourceLoc,
    /// Every verified motion as (step, motion) in order; `next` is the first not yet
    /// reached by a marker.
    flat: Vec<(usize, usize)>,
    next: usize,
    at: Option<(usize, usize)>,
    /// When the jaws finish their stroke (s).
    jaws_ready_at: f64,
    /// The operator's pull: (from when, force).
    pull: Option<(f64, f64)>,
    wiring: Vec<(String, Wire)>,
    outputs: Vec<(String, bool)>,
    spindle_torque_at: Option<f64>,
    io: Vec<IoEvent>,
    steps_begun: usize,
    /// Steps begun on the program's path (the others are passed over).
    steps_run: usize,
    /// The `wait for` motion (step, motion) whose arrival was made (see `arrived`).
    arrival_made: Option<(usize, usize)>,
    /// The readings of the task's branches so far (see [`Controller::mark`]).
    reads: Vec<robotc_sema::ir::Test>,
    activated: bool,
    moving: Option<Moving>,
    /// When a withdrawn hand's press goes.
    press_gone_at: Option<f64>,
    /// Running a failure reaction of the marked step: the step, the reaction and the
    /// motion of it under way (markers then name the reaction's motions, in order).
    reaction: Option<(usize, usize, usize)>,
    /// A constant the force sensor adds to every reading (N, robot base frame): an offset
    /// or a preload, which no program may take for a contact.
    sensor_offset: [f64; 3],
    /// The arm compliant along the tool axis (UR force mode, an iiwa impedance mode), with
    /// the press along it (N); `None`: position-controlled, rigid.
    compliant: Option<f64>,
}

/// A linear motion under way.
struct Moving {
    /// Where it started and where it goes (cell frame).
    from: Pose,
    to: Pose,
    profile: Trapezoid,
    duration: f64,
    elapsed: f64,
    /// The contact of a guarded move.
    guard: Option<super::Guard>,
    /// A spindle run's thread feed, made with the arm compliant along the tool axis.
    feed: bool,
}

impl Moving {
    /// How far along its path it is (0 to 1): the profile's shape over its duration.
    fn fraction(&self) -> f64 {
        if self.elapsed >= self.duration || self.duration <= 0.0 {
            return 1.0;
        }
        self.profile
            .fraction_at(self.elapsed * self.profile.duration() / self.duration)
    }

    /// Its progress after `t` seconds as a share of where it ends (`f_end`, its fraction
    /// when it stopped): what the machine's segment to that end is timed by.
    fn progress_to(&self, f_end: f64) -> impl Fn(f64) -> f64 {
        let (profile, duration) = (self.profile, self.duration);
        move |t: f64| {
            let f = if duration > 0.0 {
                profile.fraction_at(t * profile.duration() / duration)
            } else {
                1.0
            };
            (f / f_end.max(1e-12)).min(1.0)
        }
    }
}

/// Why the controller did not do what the program asked.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerError {
    /// The cell cannot be run: no robot, several, or a model that does not load.
    Setup(RobotError),
    /// The run stopped where `robotc run` would: a protective stop, a failed check, a
    /// fault. The text is the reason the simulator reports.
    Stopped(String),
    /// The program asked for what the verified task or the cell's wiring does not have
    /// (a marker naming no verified motion, a signal the cell does not wire, a motion
    /// started while another runs): the controller would refuse it.
    Refused(String),
}

impl std::fmt::Display for ControllerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ControllerError::Setup(e) => e.fmt(f),
            ControllerError::Stopped(s) | ControllerError::Refused(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for ControllerError {}

impl<'a> Controller<'a> {
    /// The robot at home in the cell's initial state, with the setup's faults armed.
    pub fn new(
        setup: &Setup<'a>,
        obs: &'a mut dyn Observer,
    ) -> Result<Controller<'a>, ControllerError> {
        let m = super::machine(setup, obs).map_err(ControllerError::Setup)?;
        let flat = setup
            .task
            .steps
            .iter()
            .enumerate()
            .flat_map(|(s, st)| (0..st.motions.len()).map(move |k| (s, k)))
            .collect();
        let wiring = wiring(setup.program, m.tool.as_ref());
        Ok(Controller {
            m,
            task: setup.task,
            locate: setup.locate,
            flat,
            next: 0,
            at: None,
            jaws_ready_at: 0.0,
            pull: None,
            wiring,
            outputs: Vec::new(),
            spindle_torque_at: None,
            io: Vec::new(),
            steps_begun: 0,
            steps_run: 0,
            arrival_made: None,
            reads: Vec::new(),
            activated: false,
            moving: None,
            press_gone_at: None,
            reaction: None,
            sensor_offset: [0.0; 3],
            compliant: None,
        })
    }

    pub fn model(&self) -> &RobotModel {
        &self.m.model
    }
    /// The robot's base in the cell.
    pub fn base(&self) -> Pose {
        self.m.base
    }
    /// The TCP in the flange frame (the tool the cell mounts).
    pub fn tool_tcp(&self) -> Pose {
        self.m.tcp
    }
    /// The mounted tool's own mass (kg): the cell's figure, else the tool model's.
    pub fn tool_mass_kg(&self) -> f64 {
        self.m
            .p
            .robots
            .first()
            .and_then(|r| r.tool.as_ref())
            .map(|t| t.mass)
            .filter(|m| *m > 0.0)
            .or(self.m.tool.as_ref().map(|t| t.mass_kg))
            .unwrap_or(0.0)
    }
    pub fn joints(&self) -> &[f64] {
        &self.m.q
    }
    /// The TCP in the robot base frame (where a motion under way is now).
    pub fn tcp_in_base(&self) -> Pose {
        self.m.base.inverse() * self.moving_tcp().unwrap_or_else(|| self.m.tcp_world())
    }
    pub fn time_s(&self) -> f64 {
        self.m.t + self.moving.as_ref().map_or(0.0, |m| m.elapsed)
    }
    pub fn io_events(&self) -> &[IoEvent] {
        &self.io
    }
    /// The step under way (1-based), 0 before the first marker.
    pub fn step(&self) -> usize {
        self.at.map(|(s, _)| s + 1).unwrap_or(0)
    }

    /// A source marker: the next operation comes from the verified motion written `text`
    /// at `line` of `file`. Steps the marker passes begin (their faults apply).
    pub fn mark(&mut self, file: &str, line: u32, text: &str) -> Result<(), ControllerError> {
        if self.moving.is_some() {
            return Err(ControllerError::Refused(format!(
                "the marker `{file}:{line}: {text}` comes while a motion runs"
            )));
        }
        // A planned motion's via points carry its text with this suffix: they run before
        // the motion's own target, so they name it without using it up.
        let (text, via) = match text.strip_suffix(" (planned via point)") {
            Some(t) => (t, true),
            None => (text, false),
        };
        // A reaction's motions are written `on failure MOTION`, as in the skill.
        if let Some(motion) = text.strip_prefix("on failure ") {
            if self.mark_reaction(file, line, motion) {
                return Ok(());
            }
            return Err(ControllerError::Refused(format!(
                "the marker `{file}:{line}: {text}` names no next motion of a failure reaction of the step under way"
            )));
        }
        if self.reaction.is_some() {
            return Err(ControllerError::Refused(format!(
                "the marker `{file}:{line}: {text}` comes inside a failure reaction"
            )));
        }
        let p = self.m.p;
        let task = self.task;
        let locate = self.locate;
        // Only the motions of the program's path can come next: a step guarded by a
        // branch not read yet has the input read now, as the simulator reads it when the
        // step comes up (the program's test stands right before the step's first marker,
        // and no time passes between the two). A program that took the other arm names
        // a motion that is not on this path, and is refused.
        let mut found = None;
        for i in 0..self.flat.len() - self.next.min(self.flat.len()) {
            let (s, k) = self.flat[self.next + i];
            if !self.on_path(s) {
                continue;
            }
            let loc = locate(&task.steps[s]);
            if loc.line == line
                && (loc.file == file || loc.file.ends_with(file) || file.ends_with(&loc.file))
                && robotc_sema::print::motion(p, &task.steps[s].motions[k].motion) == text
            {
                found = Some(i);
                break;
            }
        }
        let Some(i) = found else {
            return Err(ControllerError::Refused(format!(
                "the marker `{file}:{line}: {text}` names no motion of task `{}` after the last one run",
                task.name
            )));
        };
        let (s, k) = self.flat[self.next + i];
        self.arrived()?;
        self.next += if via { i } else { i + 1 };
        while self.steps_begun <= s {
            let n = self.steps_begun;
            if self.on_path(n) {
                self.begin(n)?;
            } else {
                self.steps_begun = n + 1;
            }
        }
        self.at = Some((s, k));
        self.passive_jaws(&task.steps[s].motions[k].motion);
        Ok(())
    }

    /// The program went on from the motion under way (its next marker, or its end): a
    /// `wait for SIGNAL` it ran completed if the input is on now, and a part of a kind
    /// arriving on the signal arrives, in the simulator's world model as its own waits
    /// have it (`Sim::arrive`).
    fn arrived(&mut self) -> Result<(), ControllerError> {
        let Some((s, k)) = self.at else {
            return Ok(());
        };
        let Motion::WaitSignal {
            signal, on: true, ..
        } = self.task.steps[s].motions[k].motion
        else {
            return Ok(());
        };
        // Once per wait (the program's end after a marker that made it adds none).
        if self.arrival_made == Some((s, k)) {
            return Ok(());
        }
        self.arrival_made = Some((s, k));
        if !self.m.inputs.value_at(signal, self.m.t) {
            return Ok(());
        }
        self.m
            .arrive(signal)
            .map_err(|e| ControllerError::Stopped(e.message))
    }

    /// Passive jaws (the screwdriver's spring nosepiece) hold what is pressed into them
    /// and let go where the part stays: the program has nothing to switch, so the close
    /// or open happens where the program's marker of it comes.
    fn passive_jaws(&mut self, motion: &Motion) {
        let passive = self
            .m
            .p
            .robots
            .first()
            .and_then(|r| r.tool.as_ref())
            .is_some_and(|t| !crate::timing::has_jaws(t));
        if passive {
            match motion {
                Motion::Close => self.jaws(true),
                Motion::Open => self.jaws(false),
                _ => {}
            }
        }
    }

    /// Whether step `s` is on the path the inputs take, reading each branch it needs
    /// that is not read yet from the input schedule now.
    fn on_path(&mut self, s: usize) -> bool {
        let step = &self.task.steps[s];
        loop {
            match robotc_sema::ir::next_test(step, &self.reads) {
                Ok(runs) => return runs,
                Err(branch) => {
                    let Some(b) = self.task.branches.get(branch as usize) else {
                        return false;
                    };
                    let on = self.m.inputs.value_at(b.signal, self.m.t);
                    self.m.say(format!(
                        "read {} = {}  ({})",
                        self.m.p.signals[b.signal].name,
                        if on { "on" } else { "off" },
                        robotc_sema::print::branch(self.m.p, b)
                    ));
                    self.reads.push(robotc_sema::ir::Test { branch, reads: on });
                }
            }
        }
    }

    fn begin(&mut self, s: usize) -> Result<(), ControllerError> {
        self.steps_run += 1;
        let step = &self.task.steps[s];
        let loc = (self.locate)(step);
        self.m.begin_step(s + 1, step, loc);
        self.m.say(format!(
            "step {} {}  @ {}",
            s + 1,
            robotc_sema::print::step_call(self.m.p, step),
            self.m.loc
        ));
        self.steps_begun = s + 1;
        self.pull = None;
        self.press_gone_at = None;
        self.m
            .apply_step_faults(step)
            .map_err(|e| ControllerError::Stopped(e.message))
    }

    /// A marker of the program's failure reaction: the next motion of an `on failure`
    /// reaction of the step under way (written at that step's line), after the step's
    /// own motions stopped. The simulator runs it as its `react` does: faults no longer
    /// apply.
    fn mark_reaction(&mut self, file: &str, line: u32, text: &str) -> bool {
        let Some((s, _)) = self.at else {
            return false;
        };
        let step = &self.task.steps[s];
        let loc = (self.locate)(step);
        if loc.line != line
            || !(loc.file == file || loc.file.ends_with(file) || file.ends_with(&loc.file))
        {
            return false;
        }
        let p = self.m.p;
        let next = |ri: usize| match self.reaction {
            Some((rs, r, k)) if rs == s && r == ri => k + 1,
            Some(_) => usize::MAX,
            None => 0,
        };
        let found = step.reactions.iter().enumerate().find_map(|(ri, r)| {
            let k = next(ri);
            r.motions
                .get(k)
                .filter(|m| robotc_sema::print::motion(p, &m.motion) == text)
                .map(|_| (ri, k))
        });
        let Some((ri, k)) = found else {
            return false;
        };
        self.reaction = Some((s, ri, k));
        self.m.reacting = true;
        let task = self.task;
        self.passive_jaws(&task.steps[s].reactions[ri].motions[k].motion);
        true
    }

    /// The marked motion: of the verified task, or of the reaction under way (as a step
    /// whose motions are the reaction's).
    fn current(&self, what: &str) -> Result<(Cow<'a, Step>, usize), ControllerError> {
        if let Some((s, r, k)) = self.reaction {
            let step = &self.task.steps[s];
            return Ok((
                Cow::Owned(Step {
                    motions: step.reactions[r].motions.clone().into(),
                    reactions: Vec::new(),
                    ..step.clone()
                }),
                k,
            ));
        }
        let (s, k) = self
            .at
            .ok_or_else(|| ControllerError::Refused(format!("{what} before any source marker")))?;
        Ok((Cow::Borrowed(&self.task.steps[s]), k))
    }

    /// The verified target of the marked motion (what the physics needs to know it touches).
    fn target(&self, step: &Step, k: usize) -> Target {
        match &step.motions[k].motion {
            Motion::Approach { target, .. }
            | Motion::MoveJoint { target, .. }
            | Motion::MoveLinear { target, .. }
            | Motion::GuardedMove { target, .. } => target.clone(),
            _ => Target::Here,
        }
    }

    fn node(
        &self,
        step: &Step,
        k: usize,
        motion: Motion,
        q: &[f64],
        tcp_world: &Pose,
    ) -> MotionNode {
        let flange = self.m.base.inverse() * tcp_world * self.m.tcp.inverse();
        let rec = |p: &Pose| PoseRecord {
            position_m: [p.translation.x, p.translation.y, p.translation.z],
            quaternion_wxyz: pose::quaternion_wxyz(&p.rotation),
        };
        let mut node = step.motions[k].clone();
        node.motion = motion;
        node.solution = Some(Box::new(Solution {
            tcp_world: rec(tcp_world),
            flange_in_base: rec(&flange),
            joints_rad: q.to_vec(),
            config: self.m.model.configuration(q),
            samples_checked: 0,
            planned: None,
        }));
        node
    }

    /// Runs a node and sets the clock to the vendor's duration of the motion.
    fn run(
        &mut self,
        step: &Step,
        k: usize,
        node: MotionNode,
        duration_s: f64,
    ) -> Result<(), ControllerError> {
        let t0 = self.m.t;
        self.m
            .run_node(step, &node, k)
            .map_err(|e| ControllerError::Stopped(e.message))?;
        self.m.t = t0 + duration_s.max(0.0);
        Ok(())
    }

    /// The arm becomes compliant along the tool axis, pressing with `press_n` along it and
    /// holding its pose otherwise (UR `force_mode`, an iiwa `CartesianImpedanceControlMode`
    /// soft along the tool's Z axis): what screwing needs (docs/runtime.md, "Contact").
    pub fn comply_along_tool_z(&mut self, press_n: f64) -> Result<(), ControllerError> {
        if !(press_n.is_finite() && (0.0..=speeds::SCREW_PRESS_MAX_N).contains(&press_n)) {
            return Err(ControllerError::Refused(format!(
                "a press of {press_n} N along the tool axis is outside 0 to {} N",
                speeds::SCREW_PRESS_MAX_N
            )));
        }
        // The compliance may go on under a thread feed (which runs compliant).
        if self.moving.as_ref().is_some_and(|mv| !mv.feed) {
            return Err(ControllerError::Refused(
                "the compliance was switched on while a motion runs".into(),
            ));
        }
        self.compliant = Some(press_n);
        Ok(())
    }

    /// The arm is position-controlled again (`end_force_mode()`, the hold cancelled).
    pub fn hold_rigid(&mut self) {
        self.compliant = None;
    }

    /// Whether the arm is compliant along the tool axis now.
    pub fn compliant_along_tool_z(&self) -> bool {
        self.compliant.is_some()
    }

    /// A motion may start only when none runs.
    fn idle(&self) -> Result<(), ControllerError> {
        match self.moving {
            Some(_) => Err(ControllerError::Refused(
                "a motion was started while another one runs".into(),
            )),
            None => Ok(()),
        }
    }

    /// A motion may not start while the screwing's compliance is on: the program must end
    /// it first (on its failure paths too).
    fn rigid_for(&self, what: &str) -> Result<(), ControllerError> {
        match self.compliant {
            Some(_) => Err(ControllerError::Refused(format!(
                "{what} was commanded while the arm is compliant along the tool axis (the screwing's compliance was not ended)"
            ))),
            None => Ok(()),
        }
    }

    /// A joint move to `q` (rad) taking `duration_s`.
    pub fn move_joint(&mut self, q: &[f64], duration_s: f64) -> Result<(), ControllerError> {
        self.idle()?;
        self.rigid_for("a joint move")?;
        let (step, k) = self.current("a joint move")?;
        let step: &Step = &step;
        let target = self.target(step, k);
        let tcp = self.m.tcp_at(q);
        let node = self.node(
            step,
            k,
            Motion::MoveJoint {
                target,
                speed_m_s: None,
                accel_m_s2: None,
            },
            q,
            &tcp,
        );
        self.run(step, k, node, duration_s)
    }

    /// A straight-line move of the TCP to `to` (robot base frame) taking `duration_s`,
    /// to its end ([`Controller::begin_linear`] with the time spread evenly).
    pub fn move_linear(&mut self, to: &Pose, duration_s: f64) -> Result<(), ControllerError> {
        let d = duration_s.max(0.0);
        self.begin_linear(to, Trapezoid::new(1.0, 1.0 / d.max(1e-9), f64::INFINITY), d)?;
        self.wait(d)
    }

    /// Starts a straight-line move of the TCP to `to` (robot base frame) taking
    /// `duration_s`, its progress shaped by `profile` (the vendor's velocity profile); it
    /// moves while time passes ([`Controller::wait`]) and ends at its target or at
    /// [`Controller::stop_motion`]. Where the verified motion is a guarded move, what it
    /// touches is there (unless a fault took it away): the simulator's contact model gives
    /// the force along the way ([`Controller::tcp_force_base`]), rising over the last
    /// `threshold / stiffness` before the verified nominal contact and on past it; the
    /// program's own condition decides when to stop. A move into the operator's hand
    /// starts the operator's pull after the operator's delay.
    pub fn begin_linear(
        &mut self,
        to: &Pose,
        profile: Trapezoid,
        duration_s: f64,
    ) -> Result<(), ControllerError> {
        self.idle()?;
        self.rigid_for("a linear move")?;
        let (step, k) = self.current("a linear move")?;
        let step: &Step = &step;
        let guard = match &step.motions[k].motion {
            Motion::GuardedMove {
                target, force_n, ..
            } => {
                let contact = step.motions[k]
                    .solution
                    .as_ref()
                    .map(|s| super::pose_of(&s.tcp_world))
                    .ok_or_else(|| {
                        ControllerError::Refused("the guarded move has no verified target".into())
                    })?;
                Some(self.m.guard(target, *force_n, &contact))
            }
            _ => None,
        };
        self.moving = Some(Moving {
            from: self.m.tcp_world(),
            to: self.m.base * to,
            profile,
            duration: duration_s.max(0.0),
            elapsed: 0.0,
            guard,
            feed: false,
        });
        Ok(())
    }

    /// Starts the thread feed of the marked spindle run of a screw with a pitch, with the
    /// arm compliant along the tool axis ([`Controller::comply_along_tool_z`] first): the
    /// TCP moves along its own z axis by `distance_m` (negative: out of the part) in
    /// `duration_s`, its progress shaped by `profile`, while time passes (UR `movel` under
    /// `force_mode`, an iiwa `linRel` with an impedance mode). The feed is checked like a
    /// linear move in the feed's collision world, where the held screw may enter only what
    /// it is threaded into.
    pub fn begin_feed(
        &mut self,
        distance_m: f64,
        profile: Trapezoid,
        duration_s: f64,
    ) -> Result<(), ControllerError> {
        self.idle()?;
        if self.compliant.is_none() {
            return Err(ControllerError::Refused(
                "a thread feed with the arm held rigid along the tool axis: the feed runs compliant along it (UR force mode, an iiwa impedance mode)".into(),
            ));
        }
        let (step, k) = self.current("a thread feed")?;
        if !matches!(step.motions[k].motion, Motion::Rotate { feed: Some(_), .. }) {
            return Err(ControllerError::Refused(
                "a feed along the tool axis outside the spindle run of a screw with a pitch".into(),
            ));
        }
        if !(distance_m.is_finite() && duration_s.is_finite() && duration_s >= 0.0) {
            return Err(ControllerError::Refused(format!(
                "a feed of {distance_m} m in {duration_s} s"
            )));
        }
        let from = self.m.tcp_world();
        self.moving = Some(Moving {
            from,
            to: from * pose::from_xyz_rpy([0.0, 0.0, distance_m], [0.0; 3]),
            profile,
            duration: duration_s,
            elapsed: 0.0,
            guard: None,
            feed: true,
        });
        Ok(())
    }

    /// The controller's clock: the machine's, and the time the motion under way has run.
    fn now(&self) -> f64 {
        self.m.t + self.moving.as_ref().map_or(0.0, |mv| mv.elapsed)
    }

    /// Whether a motion is under way.
    pub fn moving(&self) -> bool {
        self.moving.is_some()
    }

    /// Stops the motion under way where it is now.
    pub fn stop_motion(&mut self) -> Result<(), ControllerError> {
        self.end_motion()
    }

    /// Where the motion under way is now (cell frame).
    fn moving_tcp(&self) -> Option<Pose> {
        let mv = self.moving.as_ref()?;
        Some(robotc_geometry::pose::interpolate(
            &mv.from,
            &mv.to,
            mv.fraction(),
        ))
    }

    /// Ends the motion under way at its current progress: the machine makes the move to
    /// there in the time it took.
    fn end_motion(&mut self) -> Result<(), ControllerError> {
        let Some(mv) = self.moving.take() else {
            return Ok(());
        };
        let (step, k) = self.current("a linear move")?;
        let step: &Step = &step;
        let f_end = mv.fraction();
        let end = robotc_geometry::pose::interpolate(&mv.from, &mv.to, f_end);
        let elapsed = mv.elapsed.min(mv.duration);
        let t0 = self.m.t;
        if mv.feed {
            let text = robotc_sema::print::motion(self.m.p, &step.motions[k].motion);
            let partners = match &step.motions[k].motion {
                Motion::Rotate { feed: Some(f), .. } => {
                    robotc_cell::thread_partners(self.m.p, step, f.object)
                }
                _ => Vec::new(),
            };
            let fraction = mv.progress_to(f_end);
            self.m
                .feed_segment(&end, partners, elapsed, &fraction, k, &text)
                .map_err(|e| ControllerError::Stopped(e.message))?;
            self.m.t = t0 + elapsed;
            return Ok(());
        }
        match &mv.guard {
            Some(guard) => {
                let text = robotc_sema::print::motion(self.m.p, &step.motions[k].motion);
                let settings = self.m.cartesian(None, None);
                let fraction = mv.progress_to(f_end);
                self.m.note_target(&guard.target);
                self.m
                    .linear_segment(
                        &end,
                        settings,
                        Some(guard),
                        Some((elapsed, &fraction)),
                        k,
                        &text,
                    )
                    .map_err(|e| ControllerError::Stopped(e.message))?;
                self.m.t = t0 + elapsed;
                self.m.record(vec![Event::MotionEnd { motion: text }]);
                self.after_guarded(guard.target.clone());
                Ok(())
            }
            None => {
                let target = self.target(step, k);
                let q = self.m.q.clone();
                let node = self.node(
                    step,
                    k,
                    Motion::MoveLinear {
                        target,
                        speed_m_s: None,
                        accel_m_s2: None,
                    },
                    &q,
                    &end,
                );
                self.run(step, k, node, elapsed)
            }
        }
    }

    /// After a guarded move into the operator's hand: the operator's pull begins after the
    /// operator's delay (or already began, when the operator grabbed during the descent).
    fn after_guarded(&mut self, target: Target) {
        if let Some(f) = self.m.operator.pulling {
            // The operator grabbed during the descent.
            self.pull = Some((self.m.t, f));
        } else if let Target::Hand { operator } = target {
            if let Some(index) = self.m.faults.faults.iter().position(|f| {
                f.at_step == Some(self.m.step_no)
                    && f.kind == crate::faults::FaultKind::OperatorAbsent
            }) {
                let held = self
                    .m
                    .scene
                    .in_gripper()
                    .map(|o| self.m.name(o))
                    .unwrap_or_else(|| "the object".into());
                let who = self.m.name(operator);
                self.m
                    .fault_seen(index, format!("{who} does not take {held}"));
            } else if let Some((index, kind)) =
                self.m.faults.faults.iter().enumerate().find_map(|(i, f)| {
                    (f.at_step == Some(self.m.step_no)
                        && matches!(
                            f.kind,
                            crate::faults::FaultKind::TouchWithoutPull
                                | crate::faults::FaultKind::HandWithdrawn
                        ))
                    .then_some((i, f.kind.clone()))
                })
            {
                // The hand touches and stays (the press stays), or is withdrawn after the
                // operator's delay (the press goes); it never pulls.
                let who = self.m.name(operator);
                let what = match kind {
                    crate::faults::FaultKind::TouchWithoutPull => {
                        "touches the object but does not pull"
                    }
                    _ => {
                        let (delay, _) = self.m.faults.operator_for(self.m.step_no);
                        self.press_gone_at = Some(self.m.t + delay);
                        "withdraws the hand without taking the object"
                    }
                };
                self.m.fault_seen(index, format!("{who} {what}"));
            } else {
                let (delay, force) = self.m.faults.operator_for(self.m.step_no);
                self.m.mark_operator_settings_used();
                self.pull = Some((self.m.t + delay, force));
            }
        }
    }

    /// The force along the tool axis now (N, positive pushes on the tool): the contact of
    /// the last guarded move, or the operator's pull once it began.
    pub fn tcp_force_tool_z(&mut self) -> f64 {
        if self.press_gone_at.is_some_and(|t| self.m.t + 1e-12 >= t) {
            self.press_gone_at = None;
            self.m.force_n = 0.0;
        }
        if let Some((from, f)) = self.pull {
            if self.m.t + 1e-12 >= from {
                if self.m.operator.pulling.is_none() {
                    self.m.operator.pulling = Some(f);
                    self.m.force_n = -f;
                    self.m.record(vec![Event::OperatorPull { force_n: f }]);
                } else {
                    self.m.force_n = -f;
                }
            }
        }
        self.m.force_n
    }

    /// The sensor reads `offset_n` (robot base frame) on top of every force from now on:
    /// a preloaded or drifted sensor, which a guarded move must not take for a contact.
    pub fn preload_sensor(&mut self, offset_n: [f64; 3]) {
        self.sensor_offset = offset_n;
    }

    /// The force on the TCP in the robot base frame (N): during a guarded move, the
    /// contact model's at where the TCP is now; plus the sensor's preload.
    pub fn tcp_force_base(&mut self) -> [f64; 3] {
        let o = self.sensor_offset;
        if let (Some(mv), Some(p)) = (self.moving.as_ref(), self.moving_tcp()) {
            if let Some(g) = &mv.guard {
                let f = self.m.base.rotation.inverse() * (g.dir * g.force_along(&p));
                let f = [f.x, f.y, f.z].map(process::force_reading);
                return [f[0] + o[0], f[1] + o[1], f[2] + o[2]];
            }
        }
        let fz = self.tcp_force_tool_z();
        let z =
            self.m.base.rotation.inverse() * (self.m.tcp_world().rotation * nalgebra::Vector3::z());
        [-fz * z.x + o[0], -fz * z.y + o[1], -fz * z.z + o[2]]
    }

    /// Time passes: the motion under way (if any) moves on, and ends when its time is up
    /// (`Err`: it could not be made, a path check stopped it); the arm is still otherwise.
    pub fn wait(&mut self, s: f64) -> Result<(), ControllerError> {
        let mut s = s.max(0.0);
        if let Some(mv) = self.moving.as_mut() {
            let left = mv.duration - mv.elapsed;
            if s + 1e-12 < left {
                mv.elapsed += s;
                return Ok(());
            }
            mv.elapsed = mv.duration;
            s -= left.max(0.0);
            self.end_motion()?;
        }
        self.m.dwell(s);
        Ok(())
    }

    /// The jaws start their stroke; they finish [`process::GRIPPER_S`] later (what is at
    /// the fingers is caught or released).
    pub fn jaws(&mut self, close: bool) {
        if self.wiring.iter().any(|(_, w)| *w == Wire::Activate) && !self.activated {
            // Not activated: the gripper ignores the command.
            return;
        }
        let t0 = self.m.t;
        if close {
            // A close on nothing (the missed-grasp fault) is for the emitted program's own
            // grasp check to find: it reads the sensor, the controller does not stop here.
            let _ = self.m.close();
        } else {
            self.m.open();
        }
        self.m.t = t0;
        self.jaws_ready_at = t0 + process::GRIPPER_S;
    }

    /// Waits until the jaws finished their stroke.
    pub fn wait_jaws(&mut self) {
        let d = self.jaws_ready_at - self.m.t;
        if d > 0.0 {
            self.m.dwell(d);
        }
    }

    pub fn jaws_closed(&self) -> bool {
        self.m.gripper_closed
    }

    /// Whether a part is between the fingers (a gripper's object detection).
    pub fn object_detected(&self) -> bool {
        self.m.gripper_closed && self.m.scene.in_gripper().is_some()
    }

    /// The payload beyond the tool (kg).
    pub fn payload(&mut self, kg: f64) {
        self.io.push(IoEvent::Payload { kg });
    }

    /// Sets a digital output. A signal the cell does not wire is an error (the controller
    /// would refuse to load the program).
    pub fn set_output(&mut self, signal: &str, on: bool) -> Result<(), ControllerError> {
        let wire = self.wire(signal)?;
        self.io.push(IoEvent::Output {
            signal: signal.to_string(),
            on,
        });
        match self.outputs.iter_mut().find(|(s, _)| s == signal) {
            Some(o) => o.1 = on,
            None => self.outputs.push((signal.to_string(), on)),
        }
        match wire {
            Wire::Valve => self.jaws(on),
            Wire::CloseValve if on => self.jaws(true),
            Wire::OpenValve if on => self.jaws(false),
            Wire::SpindleStart if on => self.spindle_start()?,
            Wire::SpindleStart => self.spindle_torque_at = None,
            Wire::Activate if on => {
                self.activated = true;
                // The activation stroke: the jaws open fully and close again.
                self.m.dwell(2.0 * process::GRIPPER_S);
            }
            Wire::CellOutput(k) => self.m.set_cell_output(k, on),
            Wire::CloseValve | Wire::OpenValve | Wire::SpindleReverse | Wire::Activate => {}
            Wire::OpenSensor | Wire::ClosedSensor | Wire::TorqueReached | Wire::CellInput(_) => {
                return Err(ControllerError::Refused(format!(
                    "`{signal}` is an input of the cell, not an output"
                )))
            }
        }
        Ok(())
    }

    /// The integrator's I/O configuration: the program's signal `name` (an IO group's
    /// `Group.Signal`, a UR bank's `tool_do1`) is connected to the cell's signal
    /// `cell_signal` (its channel `do1` or its name `grip`), as PROGRAM.io.json asks.
    pub fn connect(&mut self, name: &str, cell_signal: &str) -> Result<(), ControllerError> {
        let wire = self.wire(cell_signal)?;
        if self.wiring.iter().all(|(s, _)| s != name) {
            self.wiring.push((name.to_string(), wire));
        }
        Ok(())
    }

    /// Reads a digital input.
    pub fn input(&self, signal: &str) -> Result<bool, ControllerError> {
        let settled = self.m.t + 1e-12 >= self.jaws_ready_at;
        Ok(match self.wire(signal)? {
            Wire::OpenSensor => settled && !self.m.gripper_closed,
            // The jaws stop on a part before their closed end position.
            Wire::ClosedSensor => {
                settled && self.m.gripper_closed && self.m.scene.in_gripper().is_none()
            }
            // On the controller's clock: a spindle run goes on while the thread feeds.
            Wire::TorqueReached => self
                .spindle_torque_at
                .is_some_and(|t| self.now() + 1e-12 >= t),
            Wire::CellInput(k) => self.m.inputs.value_at(k, self.m.t),
            _ => {
                return Err(ControllerError::Refused(format!(
                    "`{signal}` is an output of the cell, not an input"
                )))
            }
        })
    }

    fn wire(&self, signal: &str) -> Result<Wire, ControllerError> {
        self.wiring
            .iter()
            .find(|(s, _)| s == signal)
            .map(|(_, w)| *w)
            .ok_or_else(|| {
                let known: Vec<&str> = self.wiring.iter().map(|(s, _)| s.as_str()).collect();
                ControllerError::Refused(format!(
                    "the cell wires no signal `{signal}` (its signals: {})",
                    known.join(", ")
                ))
            })
    }

    /// The spindle starts (forwards or, with the reverse output on, backwards) on the marked
    /// rotation: the screw's thread and the step's jam fault decide what the screwdriver
    /// reports. Tightening, its torque signal comes when the screw seated (or jammed);
    /// loosening, only when the screw is stuck (the breakaway torque above the setting),
    /// after the angle it turned. The turn's effect on the world is made at once; the time
    /// the program spends on it is its own (its waits).
    fn spindle_start(&mut self) -> Result<(), ControllerError> {
        if self.compliant.is_none() {
            return Err(ControllerError::Refused(
                "the spindle turns while the arm is held rigid along the tool axis: screwing needs compliance along it (UR force mode, an iiwa impedance mode; docs/runtime.md, \"Contact\")".into(),
            ));
        }
        let reverse = self
            .outputs
            .iter()
            .any(|(s, on)| *on && self.wire(s).ok() == Some(Wire::SpindleReverse));
        let (step, k) = self.current("a spindle run")?;
        let step: &Step = &step;
        let (angle, limit) = match &step.motions[k].motion {
            // The thread feed of a screw with a pitch is the program's own motion
            // (`begin_feed`), not the spindle's.
            Motion::Rotate {
                angle_rad,
                torque_nm,
                ..
            } => (*angle_rad, *torque_nm),
            _ => {
                return Err(ControllerError::Refused(
                    "the spindle runs outside a rotation of the verified task".into(),
                ))
            }
        };
        let angle = if reverse { -angle.abs() } else { angle.abs() };
        let t0 = self.m.t;
        // A jam is a stop for the simulator; for the controller it is the torque signal.
        let text = robotc_sema::print::motion(self.m.p, &step.motions[k].motion);
        let jammed = self.m.rotate(angle, limit, None, k, &text).is_err();
        let turned_s = self.m.t - t0;
        self.m.t = t0;
        self.spindle_torque_at = (!reverse || jammed).then_some(self.now() + turned_s);
        Ok(())
    }

    /// The program ended (`stopped`: why it stopped early, `None` when it ran to its end).
    pub fn finish(mut self, stopped: Option<String>) -> Outcome {
        // The program's end stops a motion still under way.
        let stopped = match self.end_motion() {
            Ok(()) => stopped,
            Err(e) => stopped.or(Some(e.to_string())),
        };
        let stopped = match (stopped, self.arrived()) {
            (None, Err(e)) => Some(e.to_string()),
            (s, _) => s,
        };
        if let Some(reason) = &stopped {
            self.m.say(format!("  stopped: {reason}"));
            self.m.record(vec![Event::Failure {
                message: reason.clone(),
            }]);
        }
        let stopped_step = stopped.as_ref().and(self.steps_begun.checked_sub(1));
        let steps = match stopped {
            Some(_) => self.steps_run.saturating_sub(1),
            None => self.steps_run,
        };
        let faults_unused = self
            .m
            .faults
            .faults
            .iter()
            .zip(&self.m.fault_used)
            .filter(|(_, used)| !**used)
            .map(|(f, _)| format!("line {}: {} did not apply", f.line, f.kind.name()))
            .collect();
        let world = self.m.world();
        let report = RunReport {
            lines: std::mem::take(&mut self.m.lines),
            steps,
            gripper_cycles: self.m.gripper_cycles,
            stopped,
            stopped_step,
            cycle_time_s: self.m.t,
            path_length_m: self.m.path_length_m,
            faults_seen: std::mem::take(&mut self.m.faults_seen),
            faults_unused,
            unnoticed: Vec::new(),
        };
        Outcome {
            report,
            world,
            scene: self.m.scene,
        }
    }
}

/// The cell's signals: the ones the cell declares on its tool (by channel, `do1`, and by
/// name), and for each role of the tool model the cell does not declare, the tool model's
/// own signal name. A cell signal named `grip` is one valve (on closes, off opens) and
/// takes the place of the `close` and `open` roles.
fn wiring(
    p: &robotc_sema::model::Program,
    tool: Option<&robotc_geometry::ToolModel>,
) -> Vec<(String, Wire)> {
    let role = |r: &str| match r {
        "grip" => Some(Wire::Valve),
        "close" => Some(Wire::CloseValve),
        "open" => Some(Wire::OpenValve),
        "open_sensor" => Some(Wire::OpenSensor),
        "closed_sensor" => Some(Wire::ClosedSensor),
        "start" => Some(Wire::SpindleStart),
        "reverse" => Some(Wire::SpindleReverse),
        "torque_reached" => Some(Wire::TorqueReached),
        "activate" => Some(Wire::Activate),
        _ => None,
    };
    let mut out: Vec<(String, Wire)> = Vec::new();
    // The cell's own signals, by their channel (`do5`, as RAPID and the UR banks name
    // it) and their name.
    for (k, s) in p.signals.iter().enumerate() {
        let w = if s.output {
            Wire::CellOutput(k)
        } else {
            Wire::CellInput(k)
        };
        out.push((
            format!("{}{}", if s.output { "do" } else { "di" }, s.index),
            w,
        ));
        out.push((s.name.clone(), w));
    }
    let declared: Vec<&robotc_sema::model::Signal> = p
        .robots
        .first()
        .and_then(|r| r.tool.as_ref())
        .map(|t| t.signals.iter().collect())
        .unwrap_or_default();
    let mut taken: Vec<Wire> = Vec::new();
    for s in &declared {
        if let Some(w) = role(&s.name) {
            out.push((format!("{}{}", s.direction, s.index), w));
            out.push((s.name.clone(), w));
            taken.push(w);
            if w == Wire::Valve {
                taken.extend([Wire::CloseValve, Wire::OpenValve]);
            }
        }
    }
    if let Some(t) = tool {
        for (r, name) in &t.info.io {
            if let Some(w) = role(r) {
                if !taken.contains(&w) {
                    out.push((name.clone(), w));
                }
            }
        }
    }
    out
}
