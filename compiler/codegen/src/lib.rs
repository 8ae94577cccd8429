//! Code generation: printers from verified IR to vendor programs.
//!
//! Every backend is one module of the same shape — a function from a [`Plan`] to text —
//! and nothing depends on a backend. The [`Plan`] is the one place that reads the IR: it
//! flattens a task into operations with the poses and joint solutions geometric
//! verification chose, the source location of each, and the cell's tool data. Backends
//! convert units and angle conventions themselves (metres and rotation vectors for UR,
//! millimetres and quaternions for ABB, millimetres and ZYX angles for KUKA), and nowhere
//! else.

pub mod io;
pub mod rapid;
pub mod sunrise;
pub mod urscript;

use robotc_diagnostics::{registry as codes, Diagnostic, SourceMap, Span};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::speeds::{self, CartesianSettings, JointProfile, JointSettings};
use robotc_geometry::Configuration;
use robotc_sema::ir::{BranchKind, Flow, Motion, TaskIr};
use robotc_sema::model::Program;

/// The object and grasp a motion goes to, if it targets a grasp (directly or above it).
fn grasp_of(m: &Motion) -> Option<(usize, &str)> {
    let mut t = m.target()?;
    loop {
        match t {
            robotc_sema::ir::Target::Grasp { object, grasp } => return Some((*object, grasp)),
            robotc_sema::ir::Target::Above { target, .. } => t = target,
            _ => return None,
        }
    }
}

/// A target language.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Target {
    Rapid,
    UrScript,
    Sunrise,
}

impl Target {
    pub fn name(self) -> &'static str {
        match self {
            Target::Rapid => "rapid",
            Target::UrScript => "urscript",
            Target::Sunrise => "sunrise",
        }
    }

    pub fn from_name(s: &str) -> Option<Target> {
        [Target::Rapid, Target::UrScript, Target::Sunrise]
            .into_iter()
            .find(|t| t.name() == s)
    }

    /// The language the controller of the robot `robot_model` of program `p` runs: a
    /// user's URDF robot (the cell's own, or a `--robot` path for it) by its declared
    /// vendor, a shipped model by its metadata.
    pub fn native_for_robot(p: &Program, robot_model: &str) -> Option<Target> {
        let urdf = p
            .robots
            .first()
            .filter(|r| r.model == robot_model || robot_model.ends_with(".urdf"))
            .and_then(|r| r.urdf.as_ref());
        match urdf {
            Some(u) => Some(match u.vendor {
                robotc_sema::model::Vendor::Abb => Target::Rapid,
                robotc_sema::model::Vendor::Ur => Target::UrScript,
                robotc_sema::model::Vendor::KukaLbr => Target::Sunrise,
            }),
            None => Target::native_for(robot_model),
        }
    }

    /// The language a shipped robot model's controller runs.
    pub fn native_for(robot_model: &str) -> Option<Target> {
        let vendor = robotc_geometry::RobotModel::shipped(robot_model)
            .ok()?
            .info
            .vendor;
        match vendor.as_str() {
            "ABB" => Some(Target::Rapid),
            "Universal Robots" => Some(Target::UrScript),
            "KUKA" => Some(Target::Sunrise),
            _ => None,
        }
    }
}

/// One operation of a flattened task. Joint values (`joints_rad`) are the controller's: a
/// user's URDF robot's declared `joint_offsets` and `joint_signs` are applied.
#[derive(Clone, Debug)]
pub enum OpKind {
    /// A joint move to the verified joint solution (TCP pose given for targets that want
    /// it, e.g. RAPID robtargets).
    MoveJoint {
        joints_rad: Vec<f64>,
        tcp_in_base: Pose,
        config: Configuration,
        speed: JointSpeed,
        /// A via configuration of a planned path (docs/planning.md): every target emits
        /// it as an absolute joint move (`MoveAbsJ`, `movej`, `ptp` of joint values) with
        /// an exact stop, and the move before it stops exactly too, since only the
        /// verified segments are known to be free.
        via: bool,
        /// A move to a named joint pose (`pose home: joints [..] deg`): its joints are what
        /// the program means, so RAPID writes it as a `MoveAbsJ` to them (URScript and
        /// Sunrise move to joint values anyway).
        joint_pose: bool,
    },
    /// A straight-line TCP move.
    MoveLinear {
        joints_rad: Vec<f64>,
        tcp_in_base: Pose,
        config: Configuration,
        speed: CartesianSettings,
    },
    /// A linear move toward the nominal contact `tcp_in_base` (the verified target, with
    /// its joints and configuration) that stops when the force along the direction of
    /// travel changed by more than `force_n` since its start; the controller is sent to
    /// `commanded_in_base`, [`robotc_geometry::contact::GUARD_OVERSHOOT_M`] past the
    /// nominal contact (robotc_geometry::contact, the rule of every target).
    GuardedMove {
        joints_rad: Vec<f64>,
        tcp_in_base: Pose,
        config: Configuration,
        force_n: f64,
        speed: CartesianSettings,
        commanded_in_base: Pose,
        /// The direction of travel, a unit vector in the robot base frame.
        direction: [f64; 3],
    },
    /// Sets a digital output of the cell on (`set`) or off (`reset`).
    CellOutput {
        signal: robotc_sema::model::CellSignal,
        on: bool,
    },
    /// A digital output of the cell on for `duration_s`, then off; the program goes on
    /// when it is off again.
    CellPulse {
        signal: robotc_sema::model::CellSignal,
        duration_s: f64,
    },
    /// Waits until a digital input of the cell is `on` (or off); after `timeout_s`, when
    /// given, the program stops with a message.
    CellWait {
        signal: robotc_sema::model::CellSignal,
        on: bool,
        timeout_s: Option<f64>,
    },
    /// Wait until the external force at the TCP exceeds `force_n` (a handover), at most
    /// `timeout_s`.
    WaitForce {
        force_n: f64,
        timeout_s: f64,
    },
    /// Turn the tool by `angle_rad` with a torque limit (screwing). `feed_m`: the thread
    /// feed, the TCP's travel along its own z axis in the spindle's time (negative when
    /// loosening; `None` for a screw without a pitch, which is turned without a feed).
    Rotate {
        angle_rad: f64,
        torque_nm: f64,
        feed_m: Option<f64>,
    },
    GripperOpen,
    GripperClose,
    /// The gripper now carries this mass (kg) in addition to the tool (payload update).
    Attach {
        object: String,
        mass_kg: f64,
        /// Where the object's mass sits in the gripper; `None` when the object has no size.
        load: Option<HeldLoad>,
    },
    Detach {
        object: String,
    },
    Wait {
        duration_s: f64,
    },
    /// The start of a test of a cell input (`if`, or one iteration's test of a `while`):
    /// the ops until the matching [`OpKind::Else`] or [`OpKind::EndIf`] run when the input
    /// reads `on` at this point; the ops after the `Else` run otherwise. Tests nest.
    IfInput {
        signal: robotc_sema::model::CellSignal,
        on: bool,
        /// The test before iteration `.0` of a `while … max .1` (`None` for an `if`).
        iteration: Option<(u32, u32)>,
    },
    Else,
    EndIf,
    /// A `while … max N` whose iterations are all alike (the same ops, the same verified
    /// motions): the ops until the matching [`OpKind::EndWhile`] run while the input reads
    /// `on` when tested, at most `max` times ([`fold_loops`]).
    WhileInput {
        signal: robotc_sema::model::CellSignal,
        on: bool,
        max: u32,
    },
    EndWhile,
}

/// How deep `WhileInput` loops nest in the plan (each level has its own counter).
pub(crate) fn loop_depth(plan: &Plan) -> usize {
    let mut most = 0;
    for t in &plan.tasks {
        let mut d = 0usize;
        for op in &t.ops {
            match op.kind {
                OpKind::WhileInput { .. } => {
                    d += 1;
                    most = most.max(d);
                }
                OpKind::EndWhile => d = d.saturating_sub(1),
                _ => {}
            }
        }
    }
    most
}

/// A `while`'s iterations, printed as nested tests ([`TaskIr::flow`]), as one loop when
/// every iteration is the same code: `IfInput` of iteration 1, its body, `IfInput` of
/// iteration 2 inside it, …, to the bound, with no `Else` (the exits rejoined) and
/// nothing after the inner test in any iteration, each body alike → `WhileInput`, one
/// body, `EndWhile`. A loop whose iterations differ (they move other objects, or from
/// other poses) stays nested, as verified.
fn fold_loops(ops: Vec<Op>, spans: Vec<Span>) -> (Vec<Op>, Vec<Span>) {
    // Without an input test there is no loop to fold: the plan as it is (a copy of every
    // op was a third of `check`'s memory on a long straight program).
    if !ops.iter().any(|o| matches!(o.kind, OpKind::IfInput { .. })) {
        return (ops, spans);
    }
    let mut out = Vec::with_capacity(ops.len());
    let mut out_spans = Vec::with_capacity(spans.len());
    let mut i = 0;
    while i < ops.len() {
        match loop_at(&ops, i) {
            Some((body_end, end, max)) => {
                let OpKind::IfInput { signal, on, .. } = &ops[i].kind else {
                    unreachable!("loop_at starts at a test")
                };
                // `while not tray_full max 3, test 1` → `while not tray_full max 3`.
                let describe = ops[i]
                    .describe
                    .rsplit_once(", test ")
                    .map_or(ops[i].describe.clone(), |(d, _)| d.to_string());
                out.push(Op {
                    kind: OpKind::WhileInput {
                        signal: signal.clone(),
                        on: *on,
                        max,
                    },
                    describe,
                    ..ops[i].clone()
                });
                out_spans.push(spans[i]);
                // The body may hold loops of its own.
                let (body, body_spans) = fold_loops(
                    ops[i + 1..body_end].to_vec(),
                    spans[i + 1..body_end].to_vec(),
                );
                out.extend(body);
                out_spans.extend(body_spans);
                out.push(Op {
                    kind: OpKind::EndWhile,
                    source: String::new(),
                    describe: String::new(),
                    skill: String::new(),
                    reaction: None,
                });
                out_spans.push(spans[end]);
                i = end + 1;
            }
            None => {
                out.push(ops[i].clone());
                out_spans.push(spans[i]);
                i += 1;
            }
        }
    }
    (out, out_spans)
}

/// When `ops[i]` is the first test of a `while` whose iterations are alike: the end of
/// the first body, the index of the outermost `EndIf`, and the bound.
fn loop_at(ops: &[Op], i: usize) -> Option<(usize, usize, u32)> {
    let OpKind::IfInput {
        iteration: Some((1, max)),
        ..
    } = &ops[i].kind
    else {
        return None;
    };
    let test = |op: &Op| match &op.kind {
        OpKind::IfInput {
            signal,
            on,
            iteration: Some((k, m)),
        } => Some((signal.index, *on, *k, *m, op.source.clone())),
        _ => None,
    };
    let (index, on, _, _, source) = test(&ops[i])?;
    let mut bodies: Vec<(usize, usize)> = Vec::new();
    let mut start = i + 1;
    let mut k = 1;
    let inner_end = loop {
        let mut depth = 0usize;
        let mut q = start;
        let next = loop {
            let op = ops.get(q)?;
            match &op.kind {
                OpKind::IfInput { .. }
                    if depth == 0 && test(op) == Some((index, on, k + 1, *max, source.clone())) =>
                {
                    break Some(q);
                }
                OpKind::IfInput { .. } => depth += 1,
                OpKind::Else if depth == 0 => return None,
                OpKind::EndIf if depth == 0 => break None,
                OpKind::EndIf => depth -= 1,
                _ => {}
            }
            q += 1;
        };
        bodies.push((start, next.unwrap_or(q)));
        match next {
            Some(n) => {
                start = n + 1;
                k += 1;
            }
            None => break q,
        }
    };
    if k != *max {
        return None;
    }
    // The inner tests' ends, one per iteration, right after the last body.
    let end = inner_end + k as usize - 1;
    if !(inner_end..=end).all(|j| ops.get(j).is_some_and(|o| matches!(o.kind, OpKind::EndIf))) {
        return None;
    }
    let text = |(a, b): (usize, usize)| {
        ops[a..b]
            .iter()
            .map(|o| {
                format!(
                    "{:?}|{}|{}|{}|{:?}",
                    o.kind, o.source, o.describe, o.skill, o.reaction
                )
            })
            .collect::<Vec<_>>()
    };
    let first = text(bodies[0]);
    bodies
        .iter()
        .all(|b| text(*b) == first)
        .then_some((bodies[0].1, end, *max))
}

/// The marks a printer puts at the start of the lines that open (`IF … THEN`), turn
/// (`ELSE`) and close (`ENDIF`) a test of a cell input ([`OpKind::IfInput`]); [`nest`]
/// replaces them by the indentation of the lines between, so that each printer writes
/// its own lines at its own levels and the nesting is one rule.
pub(crate) const NEST_OPEN: char = '\u{1}';
pub(crate) const NEST_TURN: char = '\u{2}';
pub(crate) const NEST_CLOSE: char = '\u{3}';

/// `text` with the nesting marks removed and every line inside a test indented by
/// `unit` per level.
pub(crate) fn nest(text: &str, unit: &str) -> String {
    if !text.contains([NEST_OPEN, NEST_TURN, NEST_CLOSE]) {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut depth = 0usize;
    for l in text.split_inclusive('\n') {
        let body = l.trim_start();
        let lead = &l[..l.len() - body.len()];
        let (mark, rest) = match body.chars().next() {
            Some(c @ (NEST_OPEN | NEST_TURN | NEST_CLOSE)) => (Some(c), &body[c.len_utf8()..]),
            _ => (None, body),
        };
        if matches!(mark, Some(NEST_TURN | NEST_CLOSE)) {
            depth = depth.saturating_sub(1);
        }
        if !rest.trim().is_empty() {
            for _ in 0..depth {
                out.push_str(unit);
            }
        }
        out.push_str(lead);
        out.push_str(rest);
        if matches!(mark, Some(NEST_OPEN | NEST_TURN)) {
            depth += 1;
        }
    }
    out
}

/// A printer's state along the tests of a task ([`OpKind::IfInput`]): the second arm of
/// a test starts from the state at the test, not from the end of the first arm; after the
/// test the state is `join` of the arms' ends (an arm not written ends as at the test).
pub(crate) struct Arms<T> {
    /// Per open test: the state at the test, and at the end of its first arm.
    open: Vec<(T, Option<T>)>,
}

impl<T: Clone> Arms<T> {
    pub(crate) fn new() -> Self {
        Arms { open: Vec::new() }
    }

    /// Updates `value` at a flow op; other ops leave it.
    pub(crate) fn track(&mut self, kind: &OpKind, value: &mut T, join: impl Fn(&T, &T) -> T) {
        match kind {
            OpKind::IfInput { .. } | OpKind::WhileInput { .. } => {
                self.open.push((value.clone(), None))
            }
            OpKind::EndWhile => {
                // The body runs no time or several: after it, as at the test or as after
                // the body.
                if let Some((at, _)) = self.open.pop() {
                    *value = join(value, &at);
                }
            }
            OpKind::Else => {
                if let Some((at, first)) = self.open.last_mut() {
                    *first = Some(value.clone());
                    *value = at.clone();
                }
            }
            OpKind::EndIf => {
                if let Some((at, first)) = self.open.pop() {
                    *value = join(value, first.as_ref().unwrap_or(&at));
                }
            }
            _ => {}
        }
    }
}

/// How fast a joint move runs (`robotc_geometry::speeds`, the simulator's rule): the
/// scale of the model's joint limits, and the synchronised profile it gives from the
/// previous target of the task (the robot's home at the task's start).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JointSpeed {
    pub settings: JointSettings,
    pub profile: JointProfile,
}

/// A held object's mass distribution relative to the TCP, for the controllers' payload
/// data: the object as a solid of uniform density of its declared shape and size, held by
/// the grasp the plan last moved to for it (else its first grasp).
#[derive(Clone, Debug, PartialEq)]
pub struct HeldLoad {
    /// The object's centre of gravity with its principal axes, in the TCP frame.
    pub centre_in_tcp: Pose,
    /// The principal moments of inertia about the centre of gravity (kg·m²).
    pub moments_kgm2: [f64; 3],
}

impl HeldLoad {
    /// The load of object `o` held with grasp `grasp` (name; `None`: its first grasp, else
    /// the TCP at the object's frame). `None` when the object has no size.
    pub fn of(p: &Program, o: usize, grasp: Option<&str>) -> Option<HeldLoad> {
        let obj = &p.objects[o];
        let (shape, centre) = robotc_cell::poses::shape_of(obj)?;
        let g = match grasp {
            Some(name) => obj.props.grasps.iter().find(|g| g.name == name),
            None => obj.props.grasps.first(),
        };
        // TCP = object · grasp, so the object in the TCP frame is grasp⁻¹.
        let object_in_tcp = g
            .map(|g| pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy))
            .unwrap_or_else(Pose::identity)
            .inverse();
        Some(HeldLoad {
            centre_in_tcp: object_in_tcp * centre * shape.inertia_frame(),
            moments_kgm2: shape.principal_inertia(obj.mass()),
        })
    }

    /// The centre of gravity in the TCP frame (m).
    pub fn cog_in_tcp_m(&self) -> [f64; 3] {
        self.centre_in_tcp.translation.vector.into()
    }

    /// The orientation of the principal axes in the TCP frame, w, x, y, z.
    pub fn axes_in_tcp_wxyz(&self) -> [f64; 4] {
        pose::quaternion_wxyz(&self.centre_in_tcp.rotation)
    }
}

#[derive(Clone, Debug)]
pub struct Op {
    pub kind: OpKind,
    /// `file:line` of the user's statement.
    pub source: String,
    /// The IR text of the motion, for a comment.
    pub describe: String,
    /// The skill the motion belongs to.
    pub skill: String,
    /// The failure reaction that runs when this op fails (an index into the task's
    /// [`TaskPlan::reactions`]): the step's own `on failure` lines.
    pub reaction: Option<usize>,
}

/// The payload the controller must know: the tool plus whatever it holds. Every printer
/// sets it on each attach and detach from here.
#[derive(Clone, Debug)]
pub struct Payload {
    tool_mass: f64,
    tool_cog: [f64; 3],
    /// Each held object: name, mass, and where its mass sits in the gripper.
    pub attached: Vec<(String, f64, Option<HeldLoad>)>,
}

/// One body of the payload in the flange frame: mass, centre of gravity (m) and inertia
/// tensor about that centre along the flange axes (kg·m²).
type Body = (f64, [f64; 3], nalgebra::Matrix3<f64>);

impl Payload {
    pub fn new(tool: Option<&ToolData>) -> Payload {
        Payload {
            tool_mass: tool.map(|t| t.mass_kg).unwrap_or(0.0),
            tool_cog: tool.map(|t| t.cog_m).unwrap_or([0.0; 3]),
            attached: Vec::new(),
        }
    }

    /// The combined mass (kg), centre of gravity (m, flange frame) and inertia about it
    /// (kg·m², parallel axes, along the flange's axes) of the tool (a point mass: its model
    /// gives no inertia) and the held objects, with `tcp` the TCP in the flange frame. An
    /// object with a size is a uniform solid held as the plan grasped it; one without is a
    /// point mass at the TCP.
    pub fn combined(&self, tcp: &Pose) -> (f64, [f64; 3], nalgebra::Matrix3<f64>) {
        let mut bodies: Vec<Body> =
            vec![(self.tool_mass, self.tool_cog, nalgebra::Matrix3::zeros())];
        bodies.extend(self.attached.iter().map(|(_, m, load)| match load {
            Some(l) => {
                // The object's centre and principal axes in the flange frame.
                let c = tcp * l.centre_in_tcp;
                let r = c.rotation.to_rotation_matrix().into_inner();
                let inertia =
                    r * nalgebra::Matrix3::from_diagonal(&l.moments_kgm2.into()) * r.transpose();
                (*m, c.translation.vector.into(), inertia)
            }
            None => {
                let t = tcp.translation.vector;
                (*m, [t.x, t.y, t.z], nalgebra::Matrix3::zeros())
            }
        }));
        let m: f64 = bodies.iter().map(|b| b.0).sum();
        let cog = if m > 0.0 {
            let mut c = [0.0; 3];
            for (bm, at, _) in &bodies {
                for k in 0..3 {
                    c[k] += bm * at[k] / m;
                }
            }
            c
        } else {
            self.tool_cog
        };
        let mut inertia = nalgebra::Matrix3::zeros();
        for (bm, at, own) in &bodies {
            let d = nalgebra::Vector3::new(at[0] - cog[0], at[1] - cog[1], at[2] - cog[2]);
            inertia +=
                own + (nalgebra::Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *bm;
        }
        (m, cog, inertia)
    }
}

/// The cell's tool as the backends need it.
#[derive(Clone, Debug)]
pub struct ToolData {
    pub name: String,
    pub model: String,
    /// TCP in the flange frame.
    pub tcp: Pose,
    pub mass_kg: f64,
    /// Centre of gravity in the flange frame (m).
    pub cog_m: [f64; 3],
    /// The tool's signals by role (`grip`, `close`, `open_sensor`, …): the cell's
    /// (`do1`, `di0`) when its tool block declares any, else the tool model's controller
    /// names. See [`io`].
    pub io: Vec<(String, String)>,
    /// Whether `io` is the cell's declaration (numbered signals) or the tool model's.
    pub io_from_cell: bool,
}

/// A task ready to print.
#[derive(Clone, Debug)]
pub struct TaskPlan {
    pub name: String,
    pub ops: Vec<Op>,
    /// The failure reactions the task's ops name ([`Op::reaction`]).
    pub reactions: Vec<ReactionPlan>,
}

/// A step's `on failure` reaction, as the simulator runs it (docs/language.md, "Failure
/// reactions"): its motions in order from wherever the failure left the robot, then the
/// program stops. The failures of the reaction's own motions stop the program where it
/// is, with no second reaction.
#[derive(Clone, Debug)]
pub struct ReactionPlan {
    /// The skill call it answers, as the source writes it: `careful_screw(screw1, nut1)`.
    pub call: String,
    /// The step's statement, for capability diagnostics.
    pub span: Span,
    /// The skill whose `on failure` lines these are.
    pub skill: String,
    /// Each motion with its text as the skill writes it (`on failure open`): the source
    /// marker of every target, distinct from the step's own motions.
    pub motions: Vec<(ReactionMotion, String)>,
}

/// A motion of a failure reaction: only target-free motions are allowed there (E0507).
#[derive(Clone, Debug, PartialEq)]
pub enum ReactionMotion {
    /// Back along the tool axis by `distance_m` from where the robot is, a linear move at
    /// the robot's default linear speed (the simulator's retract without a verified target).
    Retract {
        distance_m: f64,
        speed: CartesianSettings,
    },
    Rotate {
        angle_rad: f64,
        torque_nm: f64,
        feed_m: Option<f64>,
    },
    Open,
    Close,
    Detach {
        object: String,
    },
    Wait {
        duration_s: f64,
    },
}

impl ReactionPlan {
    /// A tool motion of this reaction as the op a task would print for it, at the step's
    /// `source`; `None` for the retract, which has no verified target (each backend backs
    /// off from where the robot is).
    pub fn op(&self, m: &ReactionMotion, describe: &str, source: &str) -> Option<Op> {
        let kind = match m {
            ReactionMotion::Retract { .. } => return None,
            ReactionMotion::Rotate {
                angle_rad,
                torque_nm,
                feed_m,
            } => OpKind::Rotate {
                angle_rad: *angle_rad,
                torque_nm: *torque_nm,
                feed_m: *feed_m,
            },
            ReactionMotion::Open => OpKind::GripperOpen,
            ReactionMotion::Close => OpKind::GripperClose,
            ReactionMotion::Detach { object } => OpKind::Detach {
                object: object.clone(),
            },
            ReactionMotion::Wait { duration_s } => OpKind::Wait {
                duration_s: *duration_s,
            },
        };
        Some(Op {
            kind,
            source: source.to_string(),
            describe: describe.to_string(),
            skill: self.skill.clone(),
            reaction: None,
        })
    }
}

/// Everything a backend prints from.
#[derive(Clone, Debug)]
pub struct Plan {
    pub cell: String,
    pub robot_name: String,
    pub robot_model: String,
    pub tool: Option<ToolData>,
    /// The robot base in the cell frame.
    pub base_in_cell: Pose,
    /// The program's main source file name.
    pub source_file: String,
    pub tasks: Vec<TaskPlan>,
    /// The task `main` runs (the one named `main`, else the only one).
    pub main_task: Option<String>,
    pub robotc_version: String,
    /// The span of each task's declaration, for capability diagnostics.
    pub task_spans: Vec<Span>,
    /// The span of each op's statement, parallel to `ops`, for capability diagnostics.
    pub op_spans: Vec<Vec<Span>>,
    /// The `on failure` reactions no target can print: those of a composite's inner
    /// skill calls (which reaction runs depends on which inner call failed) and those with
    /// a motion that needs a target pose. The skill and the user's statement.
    pub reactions: Vec<(String, Span)>,
    /// The speed and acceleration of a linear move that states none (the robot's, else the
    /// defaults): the safe stop's retract.
    pub default_linear: CartesianSettings,
    /// The cell's own digital signals (`signal part_present: di 3`), in declaration order.
    pub cell_signals: Vec<robotc_sema::model::CellSignal>,
}

pub use robotc_cell::poses::pose_of_record as pose_of;

/// Builds the plan of the verified IR. `robot_model` is the model verification used.
pub fn plan(p: &Program, tasks: &[TaskIr], map: &SourceMap, robot_model: &str) -> Plan {
    let robot = p.robots.first();
    let base_in_cell = robot
        .map(|r| pose::from_xyz_rpy(r.base.xyz, r.base.rpy))
        .unwrap_or_else(Pose::identity);
    let tool = robot.and_then(|r| r.tool.as_ref()).map(|t| {
        let (io, io_from_cell) = io::tool_signals(t);
        ToolData {
            name: t.name.clone(),
            model: t.model.clone(),
            tcp: pose::from_xyz_rpy(t.tcp.xyz, t.tcp.rpy),
            mass_kg: t.mass,
            cog_m: t.cog,
            io,
            io_from_cell,
        }
    });
    let base_inv = base_in_cell.inverse();
    let model = robot.and_then(|r| {
        let o = (robot_model != r.model).then_some(robot_model);
        robotc_cell::robot_models(r, o).ok().map(|(m, _)| m)
    });
    let cartesian = |speed: Option<f64>, accel: Option<f64>| {
        CartesianSettings::resolve(
            speed,
            accel,
            robot.and_then(|r| r.speed),
            robot.and_then(|r| r.accel),
        )
    };
    // The controller's joint values: a user's URDF robot maps each URDF joint by its
    // declaration (controller = sign · URDF + offset); the shipped models' URDF zeros and
    // directions are their controllers'.
    let mapping = robot
        .filter(|r| r.model == robot_model || robot_model.ends_with(".urdf"))
        .and_then(|r| r.urdf.as_ref())
        .map(|u| (u.joint_offsets_rad.clone(), u.joint_signs.clone()));
    let to_controller = |q: &[f64]| -> Vec<f64> {
        match &mapping {
            None => q.to_vec(),
            Some((offsets, signs)) => q
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let sign = signs
                        .as_ref()
                        .and_then(|s| s.get(i))
                        .copied()
                        .unwrap_or(1.0);
                    let offset = offsets
                        .as_ref()
                        .and_then(|o| o.get(i))
                        .copied()
                        .unwrap_or(0.0);
                    sign * v + offset
                })
                .collect(),
        }
    };
    let mut out = Vec::new();
    let mut op_spans = Vec::new();
    let mut task_spans = Vec::new();
    let mut unprintable = Vec::new();
    for t in tasks {
        let mut ops = Vec::new();
        let mut spans = Vec::new();
        // Where the arm is: the model's home at the start of every task, as in the
        // simulator.
        let mut at_joints: Vec<f64> = model.as_ref().map(|m| m.home()).unwrap_or_default();
        let mut at_tcp: Option<Pose> = None;
        let mut reactions = Vec::new();
        // Where the arm is at each open test, for the other arm (which starts there).
        let mut open: Vec<(Vec<f64>, Option<Pose>)> = Vec::new();
        for flow in t.flow() {
            let st = match flow {
                Flow::Step(i) => &t.steps[i],
                Flow::If { branch, reads } => {
                    let b = &t.branches[branch as usize];
                    open.push((at_joints.clone(), at_tcp));
                    ops.push(Op {
                        kind: OpKind::IfInput {
                            signal: p.signals[b.signal].clone(),
                            on: reads,
                            iteration: match b.kind {
                                BranchKind::While { iteration, max, .. } => Some((iteration, max)),
                                BranchKind::If { .. } => None,
                            },
                        },
                        source: map.location(b.span),
                        describe: robotc_sema::print::branch(p, b),
                        skill: String::new(),
                        reaction: None,
                    });
                    spans.push(b.span);
                    continue;
                }
                Flow::Else | Flow::EndIf => {
                    // The other arm starts where the test was; after the test the arms
                    // are in one state (verification, E1213), the first arm's.
                    if let Some((j, tcp)) = open.last() {
                        if flow == Flow::Else {
                            at_joints.clone_from(j);
                            at_tcp = *tcp;
                        }
                    }
                    if flow == Flow::EndIf {
                        open.pop();
                    }
                    let span = spans.last().copied().unwrap_or(t.span);
                    ops.push(Op {
                        kind: if flow == Flow::Else {
                            OpKind::Else
                        } else {
                            OpKind::EndIf
                        },
                        source: String::new(),
                        describe: String::new(),
                        skill: String::new(),
                        reaction: None,
                    });
                    spans.push(span);
                    continue;
                }
            };
            let first = ops.len();
            let source = map.location(st.span);
            // The grasp each object was last approached with in this step.
            let mut grasped: Vec<(usize, &str)> = Vec::new();
            for m in &st.motions {
                if let Some((o, g)) = grasp_of(&m.motion) {
                    grasped.retain(|(x, _)| *x != o);
                    grasped.push((o, g));
                }
                let describe = robotc_sema::print::motion(p, &m.motion);
                let sol = m.solution.as_ref();
                let at = |s: &robotc_sema::ir::Solution| {
                    (
                        s.joints_rad.clone(),
                        base_inv * pose_of(&s.tcp_world),
                        s.config.clone(),
                    )
                };
                // A planned path's via configurations come first, each its own joint move.
                if let (Some(s), Some(model)) = (sol, &model) {
                    let vias = s.planned.iter().flat_map(|pl| &pl.vias_rad);
                    let settings = match &m.motion {
                        Motion::MoveJoint {
                            speed_m_s,
                            accel_m_s2,
                            ..
                        } => JointSettings::resolve(model, *speed_m_s, *accel_m_s2),
                        _ => JointSettings::FULL,
                    };
                    let tcp_in_flange = tool.as_ref().map_or_else(Pose::identity, |t| t.tcp);
                    for via in vias {
                        let flange = model.fk(via).unwrap_or_else(|_| Pose::identity());
                        ops.push(Op {
                            kind: OpKind::MoveJoint {
                                joints_rad: to_controller(via),
                                tcp_in_base: flange * tcp_in_flange,
                                config: model.configuration(via),
                                speed: JointSpeed {
                                    settings,
                                    profile: speeds::joint_profile(
                                        model, &at_joints, via, settings,
                                    ),
                                },
                                via: true,
                                joint_pose: false,
                            },
                            source: source.clone(),
                            describe: format!("{describe} (planned via point)"),
                            skill: m.skill.to_string(),
                            reaction: None,
                        });
                        spans.push(st.span);
                        at_joints.clone_from(via);
                    }
                }
                let joint_speed = |settings: JointSettings, to: &[f64]| JointSpeed {
                    settings,
                    profile: match &model {
                        Some(model) => speeds::joint_profile(model, &at_joints, to, settings),
                        None => JointProfile {
                            lead: 0,
                            velocity_rad_s: 0.0,
                            accel_rad_s2: 0.0,
                            duration_s: 0.0,
                        },
                    },
                };
                let kind = match (&m.motion, sol) {
                    (Motion::Approach { .. }, Some(s)) => {
                        let (j, tcp, c) = at(s);
                        OpKind::MoveJoint {
                            speed: joint_speed(JointSettings::FULL, &j),
                            joints_rad: j,
                            tcp_in_base: tcp,
                            config: c,
                            via: false,
                            joint_pose: false,
                        }
                    }
                    (
                        Motion::MoveJoint {
                            target,
                            speed_m_s,
                            accel_m_s2,
                        },
                        Some(s),
                    ) => {
                        let (j, tcp, c) = at(s);
                        let settings = match &model {
                            Some(model) => JointSettings::resolve(model, *speed_m_s, *accel_m_s2),
                            None => JointSettings::FULL,
                        };
                        OpKind::MoveJoint {
                            speed: joint_speed(settings, &j),
                            joints_rad: j,
                            tcp_in_base: tcp,
                            config: c,
                            via: false,
                            joint_pose: matches!(
                                target,
                                robotc_sema::ir::Target::Pose { pose }
                                    if matches!(p.poses[*pose].value, robotc_sema::model::PoseValue::Joints(_))
                            ),
                        }
                    }
                    (
                        Motion::MoveLinear {
                            speed_m_s,
                            accel_m_s2,
                            ..
                        },
                        Some(s),
                    ) => {
                        let (j, tcp, c) = at(s);
                        OpKind::MoveLinear {
                            joints_rad: j,
                            tcp_in_base: tcp,
                            config: c,
                            speed: cartesian(*speed_m_s, *accel_m_s2),
                        }
                    }
                    (Motion::Retract { .. }, Some(s)) => {
                        let (j, tcp, c) = at(s);
                        OpKind::MoveLinear {
                            joints_rad: j,
                            tcp_in_base: tcp,
                            config: c,
                            speed: cartesian(None, None),
                        }
                    }
                    (
                        Motion::GuardedMove {
                            force_n,
                            speed_m_s,
                            accel_m_s2,
                            ..
                        },
                        Some(s),
                    ) => {
                        let (j, tcp, c) = at(s);
                        // From the previous target of the task (the tool axis when the
                        // task starts with the guarded move).
                        let from = at_tcp.unwrap_or(tcp);
                        let d = robotc_geometry::contact::travel_direction(&from, &tcp);
                        OpKind::GuardedMove {
                            joints_rad: j,
                            tcp_in_base: tcp,
                            config: c,
                            force_n: *force_n,
                            speed: cartesian(*speed_m_s, *accel_m_s2),
                            commanded_in_base: robotc_geometry::contact::overshoot_target(
                                &from, &tcp,
                            ),
                            direction: [d.x, d.y, d.z],
                        }
                    }
                    (Motion::WaitForce { force_n, timeout_s }, _) => OpKind::WaitForce {
                        force_n: *force_n,
                        timeout_s: *timeout_s,
                    },
                    (
                        Motion::Rotate {
                            angle_rad,
                            torque_nm,
                            feed,
                        },
                        _,
                    ) => OpKind::Rotate {
                        angle_rad: *angle_rad,
                        torque_nm: *torque_nm,
                        feed_m: feed.as_ref().map(|f| f.distance_m),
                    },
                    (Motion::Open, _) => OpKind::GripperOpen,
                    (Motion::Close, _) => OpKind::GripperClose,
                    (Motion::Attach { object }, _) => OpKind::Attach {
                        object: p.objects[*object].name.clone(),
                        mass_kg: p.objects[*object].mass(),
                        load: HeldLoad::of(
                            p,
                            *object,
                            grasped.iter().find(|(o, _)| o == object).map(|(_, g)| *g),
                        ),
                    },
                    (Motion::Detach { object }, _) => OpKind::Detach {
                        object: p.objects[*object].name.clone(),
                    },
                    (Motion::Wait { duration_s }, _) => OpKind::Wait {
                        duration_s: *duration_s,
                    },
                    (Motion::SetSignal { signal, on }, _) => OpKind::CellOutput {
                        signal: p.signals[*signal].clone(),
                        on: *on,
                    },
                    (Motion::PulseSignal { signal, duration_s }, _) => OpKind::CellPulse {
                        signal: p.signals[*signal].clone(),
                        duration_s: *duration_s,
                    },
                    (
                        Motion::WaitSignal {
                            signal,
                            on,
                            timeout_s,
                        },
                        _,
                    ) => OpKind::CellWait {
                        signal: p.signals[*signal].clone(),
                        on: *on,
                        timeout_s: *timeout_s,
                    },
                    // An unverified targeted motion cannot be printed; verification guarantees
                    // this does not happen for programs that passed it.
                    _ => continue,
                };
                if let OpKind::MoveJoint {
                    joints_rad,
                    tcp_in_base,
                    ..
                }
                | OpKind::MoveLinear {
                    joints_rad,
                    tcp_in_base,
                    ..
                }
                | OpKind::GuardedMove {
                    joints_rad,
                    tcp_in_base,
                    ..
                } = &kind
                {
                    at_joints.clone_from(joints_rad);
                    at_tcp = Some(*tcp_in_base);
                }
                if let (
                    OpKind::Rotate {
                        feed_m: Some(_), ..
                    },
                    Some(s),
                ) = (&kind, sol)
                {
                    // A thread feed ends where verification put it.
                    let (j, tcp, _) = at(s);
                    at_joints = j;
                    at_tcp = Some(tcp);
                }
                let mut kind = kind;
                if let OpKind::MoveJoint { joints_rad, .. }
                | OpKind::MoveLinear { joints_rad, .. }
                | OpKind::GuardedMove { joints_rad, .. } = &mut kind
                {
                    *joints_rad = to_controller(joints_rad);
                }
                ops.push(Op {
                    kind,
                    source: source.clone(),
                    describe,
                    skill: m.skill.to_string(),
                    reaction: None,
                });
                spans.push(st.span);
            }
            if !st.reactions.is_empty() {
                match reaction_plan(p, st, cartesian(None, None)) {
                    Some(r) => {
                        for op in &mut ops[first..] {
                            op.reaction = Some(reactions.len());
                        }
                        reactions.push(r);
                    }
                    None => unprintable
                        .extend(st.reactions.iter().map(|r| (r.skill.to_string(), st.span))),
                }
            }
        }
        let (ops, spans) = fold_loops(ops, spans);
        out.push(TaskPlan {
            name: t.name.clone(),
            ops,
            reactions,
        });
        op_spans.push(spans);
        task_spans.push(t.span);
    }
    let main_task = out
        .iter()
        .find(|t| t.name == "main")
        .or(if out.len() == 1 { out.first() } else { None })
        .map(|t| t.name.clone());
    Plan {
        cell: p.cell_name.clone().unwrap_or_default(),
        robot_name: robot.map(|r| r.name.clone()).unwrap_or_default(),
        robot_model: robot_model.to_string(),
        tool,
        base_in_cell,
        source_file: map
            .files()
            .nth(1)
            .map(|(_, f)| f.name.clone())
            .unwrap_or_default(),
        tasks: out,
        main_task,
        robotc_version: env!("CARGO_PKG_VERSION").to_string(),
        task_spans,
        op_spans,
        default_linear: cartesian(None, None),
        reactions: unprintable,
        cell_signals: p.signals.clone(),
    }
}

/// The reaction of a step whose only `on failure` lines are its own skill's (that one
/// runs whichever of the step's motions fails, as the simulator picks the innermost
/// active call with a reaction), its motions lowered; `None` when an inner call has one
/// too or a motion needs a target pose.
fn reaction_plan(
    p: &Program,
    st: &robotc_sema::ir::Step,
    retract_speed: CartesianSettings,
) -> Option<ReactionPlan> {
    let [r] = st.reactions.as_slice() else {
        return None;
    };
    if st.skill != r.skill.as_str() || r.args != st.args {
        return None;
    }
    let motions = r
        .motions
        .iter()
        .map(|m| {
            let motion = match &m.motion {
                Motion::Retract { distance_m } => ReactionMotion::Retract {
                    distance_m: *distance_m,
                    speed: retract_speed,
                },
                Motion::Rotate {
                    angle_rad,
                    torque_nm,
                    feed,
                } => ReactionMotion::Rotate {
                    angle_rad: *angle_rad,
                    torque_nm: *torque_nm,
                    feed_m: feed.as_ref().map(|f| f.distance_m),
                },
                Motion::Open => ReactionMotion::Open,
                Motion::Close => ReactionMotion::Close,
                Motion::Detach { object } => ReactionMotion::Detach {
                    object: p.objects[*object].name.clone(),
                },
                Motion::Wait { duration_s } => ReactionMotion::Wait {
                    duration_s: *duration_s,
                },
                _ => return None,
            };
            Some((
                motion,
                format!("on failure {}", robotc_sema::print::motion(p, &m.motion)),
            ))
        })
        .collect::<Option<Vec<_>>>()?;
    let args: Vec<String> = r
        .args
        .iter()
        .map(|a| robotc_sema::print::value(p, a))
        .collect();
    Some(ReactionPlan {
        call: format!("{}({})", r.skill, args.join(", ")),
        skill: r.skill.clone(),
        span: st.span,
        motions,
    })
}

/// The withdrawal direction of the handover force wait at `ops[index]`: the direction of
/// travel of the last guarded move before it (from the target before that move to its
/// target), else the tool axis at the last target, else the base frame's −z; a unit vector
/// in the robot base frame. The operator takes the object away along it, so the release
/// rule measures the pull along it (docs/runtime.md, "Contact").
pub fn withdrawal_direction(ops: &[Op], index: usize) -> [f64; 3] {
    let target = |k: &OpKind| match k {
        OpKind::MoveJoint { tcp_in_base, .. }
        | OpKind::MoveLinear { tcp_in_base, .. }
        | OpKind::GuardedMove { tcp_in_base, .. } => Some(*tcp_in_base),
        _ => None,
    };
    let before = &ops[..index.min(ops.len())];
    if let Some(g) = before
        .iter()
        .rposition(|o| matches!(o.kind, OpKind::GuardedMove { .. }))
    {
        let to = target(&before[g].kind).unwrap_or_else(Pose::identity);
        if let Some(from) = before[..g].iter().rev().find_map(|o| target(&o.kind)) {
            let d = to.translation.vector - from.translation.vector;
            if d.norm() > 1e-6 {
                let u = d / d.norm();
                return [u.x, u.y, u.z];
            }
        }
    }
    match before.iter().rev().find_map(|o| target(&o.kind)) {
        Some(t) => {
            let z = t.rotation * nalgebra::Vector3::z();
            [z.x, z.y, z.z]
        }
        None => [0.0, 0.0, -1.0],
    }
}

/// One generated file.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFile {
    pub name: String,
    pub contents: String,
}

/// What the build path produced: the target it printed for and the files, the program's
/// own first and its `PROGRAM.io.json` last.
#[derive(Clone, Debug)]
pub struct Build {
    pub target: Target,
    pub files: Vec<OutputFile>,
}

/// Why the build path printed nothing.
#[derive(Clone, Debug)]
pub enum BuildError {
    /// The robot model has no language of its own and no target was given.
    NoTarget { robot_model: String },
    /// Diagnostics: the target does not match the robot (E0902), a signal it cannot
    /// address (E0903–E0906), an operation it cannot express (E0901).
    Diagnostics(Vec<Diagnostic>),
}

/// The one build path: `robotc build`, the REPL's `execute TARGET` and `robotc serve`
/// (through the REPL session) all print through it, so each refuses the same programs
/// with the same diagnostics. `robot_model` is the model verification used; `target`
/// `None` is that robot's own language.
pub fn build(
    p: &Program,
    tasks: &[TaskIr],
    map: &SourceMap,
    robot_model: &str,
    target: Option<Target>,
) -> Result<Build, BuildError> {
    let native = Target::native_for_robot(p, robot_model);
    let target = match target.or(native) {
        Some(t) => t,
        None => {
            return Err(BuildError::NoTarget {
                robot_model: robot_model.to_string(),
            })
        }
    };
    if let Some(n) = native.filter(|n| *n != target) {
        let span = p.robots.first().map(|r| r.model_span).unwrap_or_default();
        return Err(BuildError::Diagnostics(vec![Diagnostic::error(
            codes::TARGET_MISMATCH,
            format!(
                "the {robot_model} controller does not run {}",
                target.name()
            ),
            span,
        )
        .with_primary_message(format!("this robot's language is {}", n.name()))
        .with_help(format!(
            "leave out the target, or retarget with `--robot` (e.g. `--robot {}`)",
            match target {
                Target::Rapid => "abb_irb140",
                Target::UrScript => "ur5e",
                Target::Sunrise => "kuka_iiwa14",
            }
        ))]));
    }
    let wiring = io::check_program(p, target);
    if !wiring.is_empty() {
        return Err(BuildError::Diagnostics(wiring));
    }
    let plan = plan(p, tasks, map, robot_model);
    let mut files = generate(target, &plan).map_err(BuildError::Diagnostics)?;
    if let Some(m) = files
        .first()
        .and_then(|f| io::manifest(&plan, target, &f.name))
    {
        files.push(m);
    }
    Ok(Build { target, files })
}

/// Prints a plan for a target. Errors are capability diagnostics (E0901).
pub fn generate(target: Target, plan: &Plan) -> Result<Vec<OutputFile>, Vec<Diagnostic>> {
    // A failure reaction left out would make the robot behave differently from the
    // simulator: refuse what a target cannot print rather than differ.
    let refused: Vec<Diagnostic> = plan
        .reactions
        .iter()
        .map(|(skill, span)| {
            Diagnostic::error(
                codes::CAPABILITY,
                format!(
                    "{} cannot express the failure reaction of `{skill}`",
                    target.name()
                ),
                *span,
            )
            .with_primary_message(format!("not expressible in {}", target.name()))
            .with_help(REACTION_HELP)
        })
        .collect();
    if !refused.is_empty() {
        return Err(refused);
    }
    if let Some(tool) = &plan.tool {
        let (_, problems) = io::resolve(tool, target);
        if !problems.is_empty() {
            let span = plan.task_spans.first().copied().unwrap_or_default();
            return Err(problems
                .into_iter()
                .map(|p| Diagnostic::error(p.code, p.message, span).with_help(p.help))
                .collect());
        }
    }
    match target {
        Target::Rapid => rapid::generate(plan),
        Target::UrScript => urscript::generate(plan),
        Target::Sunrise => sunrise::generate(plan),
    }
}

/// Why a target refuses a failure reaction, and what the user can do (docs/targets/*.md
/// list the cases): every target runs a skill's own reaction, none an inner call's.
const REACTION_HELP: &str = "the program runs a skill's own reaction; put the `on failure` lines in the skill the task calls (not an inner one), with target-free motions only, or run the program with `robotc run`";

/// A capability error: `target` cannot express an operation of the plan.
/// Why URScript and Sunrise refuse a thread feed in a failure reaction: the reaction's
/// turn starts wherever the failed screwing stopped, unverified, and its feed is not
/// emitted; a program that turned the screw without it would not be the one simulated.
pub(crate) const FEED_NOT_EMITTED: &str = "a thread feed in a failure reaction (a screw with a \
     `pitch` turned from wherever the failed step stopped) is not emitted; turn a screw \
     without a `pitch` there, or leave the turn out of the reaction";

pub fn capability_error(
    plan: &Plan,
    task: usize,
    op: usize,
    target: Target,
    why: &str,
) -> Diagnostic {
    let span = plan
        .op_spans
        .get(task)
        .and_then(|s| s.get(op))
        .copied()
        .unwrap_or_default();
    let describe = plan
        .tasks
        .get(task)
        .and_then(|t| t.ops.get(op))
        .map(|o| o.describe.clone())
        .unwrap_or_default();
    Diagnostic::error(
        codes::CAPABILITY,
        format!("{} cannot express `{describe}`: {why}", target.name()),
        span,
    )
    .with_primary_message(format!("not expressible in {}", target.name()))
}
