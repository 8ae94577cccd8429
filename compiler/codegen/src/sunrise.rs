//! The KUKA Sunrise backend: one Java class per program for an LBR iiwa.
//!
//! The class extends `RoboticsAPIApplication`, has the LBR, the cell's tool (a tool
//! template of the Sunrise project, attached to the flange in `initialize()`) and the IO
//! groups the tool's signals live in injected, and runs the main task from `run()`. One
//! private method per task holds its motions:
//!
//! - joint moves go to the verifier's joint solution: `ptp(new JointPosition(a1..a7))` in
//!   radians with `setJointVelocityRel` and `setJointAccelerationRel`, the factors by which
//!   the simulator scales the model's joint limits (1 unless the move gives `speed` or
//!   `accel`; `robotc_geometry::speeds`);
//! - linear moves go to the verified TCP pose: `lin(new Frame(robot.getRootFrame(), x, y, z,
//!   a, b, c))` in millimetres and radians (KUKA A about Z, B about Y, C about X), relative
//!   to the robot's root frame, the frame the plan's `tcp_in_base` is given in, moved by the
//!   tool's default motion frame with `setCartVelocity` in mm/s and `setCartAcceleration`
//!   in mm/s², the move's speed and acceleration as the simulator resolves them;
//! - guarded moves go past the nominal contact and break on a `ForceComponentCondition` on
//!   the force along the direction of travel, relative to the force at the move's start
//!   (`robotc_geometry::contact`); force waits and the screwdriver's torque signal are
//!   waited for with a timeout.
//!
//! What the tool cannot do on Sunrise — no signal for a gripper or screwdriver role, a
//! force threshold the held payload would trip by its weight — is a
//! capability error (E0901), never code that behaves differently. See
//! `docs/targets/sunrise.md`.

mod io;
mod java;

use crate::{capability_error, Op, OpKind, OutputFile, Plan, ReactionMotion, Target, ToolData};
use io::{Direction, Signal};
use java::Names;
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::speeds::{self, CartesianSettings, JointSettings};
use robotc_geometry::Configuration;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

/// How long (ms) a gripper sensor may take to confirm an open or a grasp.
const GRIPPER_TIMEOUT_MS: u64 = (crate::io::GRIPPER_TIMEOUT_S * 1000.0) as u64;
/// How often (ms) a handover reads the external force while it waits for the pull.
const PULL_POLL_MS: u64 = 10;
/// How long (ms) a gripper without an end-position sensor for the move is given.
const GRIPPER_SETTLE_MS: u64 = (crate::io::GRIPPER_SETTLE_S * 1000.0) as u64;
/// Standard gravity (m/s²), to compare a held payload's weight with a force threshold.
const GRAVITY: f64 = 9.806_65;
/// A force condition is refused when the held payload's weight reaches this share of its
/// threshold: Sunrise would read the unmodelled weight as external force.
const PAYLOAD_SHARE_LIMIT: f64 = 0.5;

/// Digits after the point: positions in mm, angles and joints in rad. 1e-4 mm and 1e-7 rad
/// are far below the read-back tolerances (0.01 mm, 0.001° = 1.7e-5 rad).
const MM_DECIMALS: usize = 4;
const RAD_DECIMALS: usize = 7;

/// Simple names the generated file refers to. A derived class or field name never takes
/// one of them, so it can never shadow an import, a `java.lang` type, or a helper's local.
const TYPES_IN_SCOPE: &[&str] = &[
    "AbstractFrame",
    "LBRE1Redundancy",
    "AbstractIO",
    "AbstractIOGroup",
    "Boolean",
    "BooleanIOCondition",
    "CartDOF",
    "CartesianImpedanceControlMode",
    "CoordinateAxis",
    "Controller",
    "Exception",
    "ForceComponentCondition",
    "ForceCondition",
    "Frame",
    "ICondition",
    "IMotion",
    "IMotionContainer",
    "IllegalStateException",
    "Inject",
    "Input",
    "JointPosition",
    "LBR",
    "LIN",
    "Math",
    "Named",
    "Object",
    "ObjectFrame",
    "Override",
    "PTP",
    "RoboticsAPIApplication",
    "String",
    "System",
    "ThreadUtil",
    "TimeUnit",
    "Tool",
    "Vector",
    "Math",
];
/// Fields, parameters and locals of the fixed part of the class, and package roots that a
/// field of that name would obscure.
const FIXED_VALUES: &[&str] = &[
    "robot",
    "target",
    "cartVelocityMmS",
    "cartAccelerationMmS2",
    "forceN",
    "timeoutMs",
    "contact",
    "motion",
    "atStart",
    "travel",
    "mode",
    "pull",
    "dx",
    "dy",
    "dz",
    "base",
    "press",
    "waited",
    "f",
    "input",
    "reason",
    "java",
    "javax",
    "com",
    "application",
];
/// Methods of the class that a task method must not override or overload.
const FIXED_METHODS: &[&str] = &[
    "run",
    "initialize",
    "dispose",
    "getLogger",
    "getObserverManager",
    "getApplicationData",
    "getContext",
    "guardedLin",
    "holdCompliant",
    "feedCompliant",
    "waitForPull",
    "forceAlong",
    "waitForInput",
    "waitForSignal",
    "abort",
    "withRedundancy",
];

/// One operation, resolved against the tool's signals.
enum Action<'p> {
    Ptp {
        joints: &'p [f64],
        tcp: &'p Pose,
        config: &'p Configuration,
        speed: JointSettings,
    },
    Lin {
        tcp: &'p Pose,
        config: &'p Configuration,
        speed: CartesianSettings,
    },
    Guarded {
        tcp: &'p Pose,
        config: &'p Configuration,
        force_n: f64,
        speed: CartesianSettings,
        /// The direction of travel, a unit vector in the robot's root frame.
        direction: [f64; 3],
    },
    WaitForce {
        force_n: f64,
        timeout_s: f64,
        /// The withdrawal direction in the robot's root frame.
        dir: [f64; 3],
    },
    Screw {
        angle_rad: f64,
        torque_nm: f64,
        /// The thread feed along the tool axis (m; negative out of the part).
        feed_m: Option<f64>,
        start: Signal,
        reverse: Option<Signal>,
        done: Signal,
    },
    Grip {
        close: bool,
        on: Option<Signal>,
        off: Option<Signal>,
        open_sensor: Option<Signal>,
        /// A grasp's sensors: the jaws must report an object within the gripper timeout,
        /// or must not be at their closed end after the settle time.
        object_detected: Option<Signal>,
        closed_sensor: Option<Signal>,
    },
    /// A screwdriver holds the screw on its bit: there are no jaws to move.
    NoJaws {
        close: bool,
    },
    /// `load`: the tool's and every held part's mass (kg) and centre of mass (mm, flange
    /// frame) after the attach or the detach ([`crate::Payload`]).
    Attach {
        object: &'p str,
        mass_kg: f64,
        load: (f64, [f64; 3]),
    },
    Detach {
        object: &'p str,
        load: (f64, [f64; 3]),
    },
    Wait {
        duration_s: f64,
    },
    /// A failure reaction's retract: back along the tool axis by `distance_m` from where
    /// the robot is (`linRel` in the moved frame).
    Retract {
        distance_m: f64,
        speed: CartesianSettings,
    },
    /// A cell output on or off; `pulse`: on, then off after it (ms).
    CellSet {
        signal: Signal,
        on: bool,
        pulse_ms: Option<u64>,
    },
    /// Waits until a cell input is `on` (or off), at most `timeout_ms` when given.
    CellWait {
        signal: Signal,
        on: bool,
        timeout_ms: Option<u64>,
        what: &'p str,
    },
    /// A test of a cell input's value here (`if`, a `while`'s test), its other arm and
    /// its end.
    IfInput {
        signal: Signal,
        on: bool,
    },
    Else,
    EndIf,
    /// A bounded `while` whose iterations are alike: at most `max` times while the input
    /// reads `on`, with a counter per level of nesting.
    WhileInput {
        signal: Signal,
        on: bool,
        max: u32,
    },
    EndWhile,
}

/// The IO group and signal of a cell signal (`signal part_present: di 3` →
/// `Cell.PartPresent`), for the io.json file.
pub fn cell_io_signal(s: &robotc_sema::model::CellSignal) -> (String, String) {
    let sig = io::cell_signal(s);
    (sig.group, sig.name)
}

pub fn generate(plan: &Plan) -> Result<Vec<OutputFile>, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let Some(main_task) = plan.main_task.clone() else {
        let span = plan.task_spans.first().copied().unwrap_or_default();
        let d = Diagnostic::error(
            codes::CAPABILITY,
            "sunrise cannot tell which task the application runs: there are several and none is `main`",
            span,
        )
        .with_primary_message("not expressible in sunrise")
        .with_help("add `task main { … }`, or pick one with `--task NAME`");
        return Err(vec![d]);
    };
    let tool_kind = plan
        .tool
        .as_ref()
        .and_then(|t| robotc_geometry::ToolModel::shipped(&t.model).ok())
        .map(|m| m.info.kind.clone());
    let mut resolved: Vec<Vec<Action>> = Vec::new();
    for (ti, task) in plan.tasks.iter().enumerate() {
        let mut actions = Vec::new();
        let mut held_kg = 0.0;
        let mut payload = crate::Payload::new(plan.tool.as_ref());
        let tcp = plan
            .tool
            .as_ref()
            .map(|t| t.tcp)
            .unwrap_or_else(Pose::identity);
        let mut arms = crate::Arms::new();
        for (oi, op) in task.ops.iter().enumerate() {
            // The second arm of a test starts with what was held at the test.
            let mut state = (held_kg, payload.clone());
            arms.track(&op.kind, &mut state, |end, _| end.clone());
            (held_kg, payload) = state;
            let next = task.ops.get(oi + 1).map(|o| &o.kind);
            match resolve(plan, tool_kind.as_deref(), op, next, held_kg) {
                Ok(mut a) => {
                    if let Action::WaitForce { dir, .. } = &mut a {
                        *dir = crate::withdrawal_direction(&task.ops, oi);
                    }
                    match (&op.kind, &mut a) {
                        (
                            OpKind::Attach {
                                object,
                                mass_kg,
                                load: held,
                            },
                            Action::Attach { load, .. },
                        ) => {
                            payload
                                .attached
                                .push((object.clone(), *mass_kg, held.clone()));
                            *load = load_mm(&payload, &tcp);
                        }
                        (OpKind::Detach { object }, Action::Detach { load, .. }) => {
                            if let Some(i) = payload.attached.iter().position(|(o, ..)| o == object)
                            {
                                payload.attached.remove(i);
                            }
                            *load = load_mm(&payload, &tcp);
                        }
                        _ => {}
                    }
                    match &a {
                        Action::Attach { mass_kg, .. } => held_kg += mass_kg,
                        Action::Detach { .. } => held_kg = 0.0,
                        _ => {}
                    }
                    actions.push(a);
                }
                Err(why) => diags.push(capability_error(plan, ti, oi, Target::Sunrise, &why)),
            }
        }
        resolved.push(actions);
        for r in &task.reactions {
            if let Some(why) = reaction_problem(plan, tool_kind.as_deref(), r) {
                diags.push(
                    Diagnostic::error(
                        codes::CAPABILITY,
                        format!(
                            "sunrise cannot express the failure reaction of {}: {why}",
                            r.call
                        ),
                        r.span,
                    )
                    .with_primary_message("not expressible in sunrise"),
                );
            }
        }
    }
    if !diags.is_empty() {
        return Err(diags);
    }

    // Every signal the program touches, by group.
    let mut signals: BTreeMap<String, BTreeSet<(String, Direction)>> = BTreeMap::new();
    for a in resolved.iter().flatten() {
        for s in action_signals(a) {
            signals
                .entry(s.group.clone())
                .or_default()
                .insert((s.name.clone(), s.direction));
        }
    }

    // Names: the class, the fields, the task methods.
    let group_classes: Vec<String> = signals.keys().map(|g| format!("{g}IOGroup")).collect();
    let mut type_names: Vec<&str> = TYPES_IN_SCOPE.to_vec();
    type_names.extend(group_classes.iter().map(String::as_str));
    let mut class_names = Names::new(&type_names);
    let class = class_names.fresh(&java::upper_camel(&plan.cell), "RobotcApplication");
    let mut values = Names::new(FIXED_VALUES);
    let tool_field = plan
        .tool
        .as_ref()
        .map(|t| values.fresh(&java::lower_camel(&t.name), "tool"));
    let io_fields: BTreeMap<String, String> = signals
        .keys()
        .map(|g| {
            (
                g.clone(),
                values.fresh(&format!("{}IO", java::lower_camel(g)), "io"),
            )
        })
        .collect();
    let mut methods = Names::new(FIXED_METHODS);
    let task_methods: Vec<String> = plan
        .tasks
        .iter()
        .map(|t| methods.fresh(&format!("task{}", java::upper_camel(&t.name)), "task"))
        .collect();

    let ctx = Ctx {
        tool_field: tool_field.as_deref(),
        io_fields: &io_fields,
    };
    let mut uses = Uses::default();
    let mut bodies = String::new();
    // The failure reaction methods: (text, name); one per distinct text.
    let mut reactions: Vec<(String, String)> = Vec::new();
    let tcp = plan
        .tool
        .as_ref()
        .map(|t| t.tcp)
        .unwrap_or_else(Pose::identity);
    for ((task, actions), method) in plan.tasks.iter().zip(&resolved).zip(&task_methods) {
        bodies.push('\n');
        let _ = writeln!(bodies, "    // Task {}.", java::comment_text(&task.name));
        let _ = writeln!(bodies, "    private void {method}() {{");
        let holds = crate::io::checks_hold(&task.ops);
        let mut payload = crate::Payload::new(plan.tool.as_ref());
        // The `try` block open: the reaction method its `catch` calls, and its body.
        let mut open: Option<(String, String)> = None;
        let mut arms = crate::Arms::new();
        for ((op, a), held) in task.ops.iter().zip(actions).zip(holds) {
            arms.track(&op.kind, &mut payload, |end, _| end.clone());
            // A step with a reaction runs inside `try`; a new block where the payload the
            // reaction starts from changes (its detach sets the load of what is held then).
            let want = op.reaction.and_then(|r| {
                let text = reaction_text(
                    &ctx,
                    plan,
                    tool_kind.as_deref(),
                    &task.reactions[r],
                    &op.source,
                    &payload,
                    &tcp,
                    &mut uses,
                )?;
                let name = match reactions.iter().find(|(t, _)| *t == text) {
                    Some((_, n)) => n.clone(),
                    None => {
                        let n = methods.fresh(&format!("react{}", reactions.len() + 1), "react");
                        reactions.push((text, n.clone()));
                        n
                    }
                };
                Some(name)
            });
            if open.as_ref().map(|o| &o.0) != want.as_ref() {
                if let Some((name, body)) = open.take() {
                    close_try(&name, &body, &mut bodies);
                }
                open = want.map(|w| (w, String::new()));
            }
            let out = match &mut open {
                Some((_, body)) => body,
                None => &mut bodies,
            };
            print_action(&ctx, op, a, None, &mut uses, out);
            if held {
                held_check(&ctx, plan, op, &mut uses, out);
            }
            match &op.kind {
                OpKind::Attach {
                    object,
                    mass_kg,
                    load,
                } => payload
                    .attached
                    .push((object.clone(), *mass_kg, load.clone())),
                OpKind::Detach { object } => payload.attached.retain(|(o, ..)| o != object),
                _ => {}
            }
        }
        if let Some((name, body)) = open.take() {
            close_try(&name, &body, &mut bodies);
        }
        bodies.push_str("    }\n");
    }
    let mut bodies = crate::nest(&bodies, "    ");
    for (text, name) in &reactions {
        bodies.push('\n');
        bodies.push_str(&text.replacen(
            "private void react()",
            &format!("private void {name}()"),
            1,
        ));
    }
    let run_method = plan
        .tasks
        .iter()
        .position(|t| t.name == main_task)
        .map(|i| task_methods[i].clone())
        .unwrap_or_default();

    let mut out = String::new();
    header(plan, &signals, &mut out);
    imports(&uses, &group_classes, plan.tool.is_some(), &mut out);
    let _ = writeln!(
        out,
        "public class {class} extends RoboticsAPIApplication {{"
    );
    constants(&uses, &mut out);
    out.push_str("    @Inject\n    private LBR robot;\n");
    if let (Some(t), Some(f)) = (&plan.tool, &tool_field) {
        let _ = writeln!(
            out,
            "\n    @Inject\n    @Named({})\n    private Tool {f};",
            java::string_literal(&t.name)
        );
    }
    for (g, f) in &io_fields {
        let _ = writeln!(out, "\n    @Inject\n    private {g}IOGroup {f};");
    }
    out.push_str("\n    @Override\n    public void initialize() {\n");
    if let Some(f) = &tool_field {
        let _ = writeln!(out, "        {f}.attachTo(robot.getFlange());");
        // The tool's own load, the one the simulator and every target use.
        let tcp = plan
            .tool
            .as_ref()
            .map(|t| t.tcp)
            .unwrap_or_else(Pose::identity);
        set_load(
            &ctx,
            load_mm(&crate::Payload::new(plan.tool.as_ref()), &tcp),
            &mut out,
        );
    }
    out.push_str("    }\n");
    let _ = writeln!(
        out,
        "\n    @Override\n    public void run() {{\n        {run_method}();\n    }}"
    );
    out.push_str(&bodies);
    helpers(&ctx, &uses, &mut out);
    out.push_str("}\n");
    Ok(vec![OutputFile {
        name: format!("{class}.java"),
        contents: out,
    }])
}

fn role(tool: &ToolData, r: &str) -> bool {
    io::signal(tool, r, Direction::Output).is_some()
}

/// The IO group and signal a cell's numbered signal for `role` is reached through.
pub(crate) fn io_group_of(tool_name: &str, role: &str) -> (String, String) {
    io::group_of(tool_name, role)
}

/// A tool model's `Group.Signal` name as an IO group and signal, if it is one.
pub(crate) fn io_group_signal(value: &str) -> Option<(String, String)> {
    io::group_signal(value)
}

/// Resolves one op, or says why Sunrise cannot express it.
fn resolve<'p>(
    plan: &'p Plan,
    tool_kind: Option<&str>,
    op: &'p Op,
    next: Option<&OpKind>,
    held_kg: f64,
) -> Result<Action<'p>, String> {
    let seven = |j: &[f64]| {
        if j.len() == 7 && j.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(format!(
                "an LBR iiwa has 7 joints; this joint solution has {} values",
                j.len()
            ))
        }
    };
    let finite_pose = |p: &Pose| {
        let t = p.translation.vector;
        if t.iter().all(|v| v.is_finite()) && p.rotation.coords.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err("the target pose is not a finite number".to_string())
        }
    };
    let payload = |force_n: f64| {
        let weight = held_kg * GRAVITY;
        if weight >= PAYLOAD_SHARE_LIMIT * force_n {
            Err(format!(
                "the held payload weighs {:.1} N, too close to the {} N threshold: Sunrise \
                 would read the weight as contact force (its load data comes from the \
                 project's templates)",
                weight,
                java::double(force_n, 3)
            ))
        } else {
            Ok(())
        }
    };
    // A Cartesian target carries the verified solution's redundancy (E1, status, turn).
    let lbr = |c: &Configuration| match c {
        Configuration::KukaLbr { e1_rad, .. } if e1_rad.is_finite() => Ok(()),
        _ => Err(
            "the verified solution has no LBR redundancy (E1, status, turn) for the \
                  controller to take"
                .to_string(),
        ),
    };
    let tool = plan.tool.as_ref();
    Ok(match &op.kind {
        // A planned path's via points are `ptp` moves like any other: Sunrise motions do
        // not blend unless asked to.
        OpKind::MoveJoint {
            joints_rad,
            tcp_in_base,
            config,
            speed,
            ..
        } => {
            seven(joints_rad)?;
            Action::Ptp {
                joints: joints_rad,
                tcp: tcp_in_base,
                config,
                speed: speed.settings,
            }
        }
        OpKind::MoveLinear {
            joints_rad,
            tcp_in_base,
            config,
            speed,
        } => {
            seven(joints_rad)?;
            finite_pose(tcp_in_base)?;
            lbr(config)?;
            Action::Lin {
                tcp: tcp_in_base,
                config,
                speed: *speed,
            }
        }
        OpKind::GuardedMove {
            joints_rad,
            tcp_in_base,
            config,
            force_n,
            speed,
            commanded_in_base,
            direction,
        } => {
            seven(joints_rad)?;
            finite_pose(tcp_in_base)?;
            finite_pose(commanded_in_base)?;
            lbr(config)?;
            payload(*force_n)?;
            if !direction.iter().all(|v| v.is_finite()) {
                return Err("the guarded move has no finite direction of travel".into());
            }
            Action::Guarded {
                tcp: commanded_in_base,
                config,
                force_n: *force_n,
                speed: *speed,
                direction: *direction,
            }
        }
        OpKind::WaitForce { force_n, timeout_s } => {
            payload(*force_n)?;
            Action::WaitForce {
                force_n: *force_n,
                timeout_s: *timeout_s,
                dir: [0.0, 0.0, -1.0],
            }
        }
        OpKind::Rotate {
            angle_rad,
            torque_nm,
            feed_m,
        } => {
            let Some(tool) = tool else {
                return Err("the robot has no tool to turn".into());
            };
            let start = io::signal(tool, "start", Direction::Output);
            let done = io::signal(tool, "torque_reached", Direction::Input);
            let reverse = io::signal(tool, "reverse", Direction::Output);
            let (Some(start), Some(done)) = (start, done) else {
                return Err(format!(
                    "the tool `{}` ({}) has no `start` and `torque_reached` signals to \
                     drive a screwdriver through a Sunrise IO group",
                    tool.name, tool.model
                ));
            };
            if *angle_rad < 0.0 && reverse.is_none() {
                return Err(format!(
                    "turning backwards needs a `reverse` signal, and the tool `{}` has none",
                    tool.name
                ));
            }
            Action::Screw {
                angle_rad: *angle_rad,
                torque_nm: *torque_nm,
                feed_m: *feed_m,
                start,
                reverse,
                done,
            }
        }
        OpKind::GripperOpen | OpKind::GripperClose => {
            let close = matches!(op.kind, OpKind::GripperClose);
            let Some(tool) = tool else {
                return Err("the robot has no tool to open or close".into());
            };
            let (on_role, off_role) = if close {
                ("close", "open")
            } else {
                ("open", "close")
            };
            let grasp = close && matches!(next, Some(OpKind::Attach { .. }));
            let input = |r: &str| io::signal(tool, r, Direction::Input);
            let open_sensor = if close { None } else { input("open_sensor") };
            let object_detected = if grasp {
                input("object_detected")
            } else {
                None
            };
            let closed_sensor = if grasp && object_detected.is_none() {
                input("closed_sensor")
            } else {
                None
            };
            if role(tool, "close") && role(tool, "open") {
                Action::Grip {
                    close,
                    on: io::signal(tool, on_role, Direction::Output),
                    off: io::signal(tool, off_role, Direction::Output),
                    open_sensor,
                    object_detected,
                    closed_sensor,
                }
            } else if role(tool, "grip") {
                // One output: true closes, false opens.
                let grip = io::signal(tool, "grip", Direction::Output);
                Action::Grip {
                    close,
                    on: if close { grip.clone() } else { None },
                    off: if close { None } else { grip },
                    open_sensor,
                    object_detected,
                    closed_sensor,
                }
            } else if tool_kind == Some("screwdriver") {
                Action::NoJaws { close }
            } else {
                return Err(format!(
                    "the tool `{}` ({}) has no `open`, `close` or `grip` signal",
                    tool.name, tool.model
                ));
            }
        }
        OpKind::Attach {
            object, mass_kg, ..
        } => Action::Attach {
            object,
            mass_kg: *mass_kg,
            load: (0.0, [0.0; 3]),
        },
        OpKind::Detach { object } => Action::Detach {
            object,
            load: (0.0, [0.0; 3]),
        },
        OpKind::Wait { duration_s } => Action::Wait {
            duration_s: *duration_s,
        },
        OpKind::CellOutput { signal, on } => Action::CellSet {
            signal: io::cell_signal(signal),
            on: *on,
            pulse_ms: None,
        },
        OpKind::CellPulse { signal, duration_s } => Action::CellSet {
            signal: io::cell_signal(signal),
            on: true,
            pulse_ms: Some((duration_s * 1000.0).round().max(1.0) as u64),
        },
        OpKind::CellWait {
            signal,
            on,
            timeout_s,
        } => Action::CellWait {
            signal: io::cell_signal(signal),
            on: *on,
            timeout_ms: timeout_s.map(|t| (t * 1000.0).round().max(1.0) as u64),
            what: &signal.name,
        },
        OpKind::IfInput { signal, on, .. } => Action::IfInput {
            signal: io::cell_signal(signal),
            on: *on,
        },
        OpKind::WhileInput { signal, on, max } => Action::WhileInput {
            signal: io::cell_signal(signal),
            on: *on,
            max: *max,
        },
        OpKind::EndWhile => Action::EndWhile,
        OpKind::Else => Action::Else,
        OpKind::EndIf => Action::EndIf,
    })
}

fn action_signals<'a>(a: &'a Action) -> Vec<&'a Signal> {
    match a {
        Action::Screw {
            start,
            reverse,
            done,
            ..
        } => [Some(start), reverse.as_ref(), Some(done)]
            .into_iter()
            .flatten()
            .collect(),
        Action::Grip {
            on,
            off,
            open_sensor,
            object_detected,
            closed_sensor,
            ..
        } => [
            on.as_ref(),
            off.as_ref(),
            open_sensor.as_ref(),
            object_detected.as_ref(),
            closed_sensor.as_ref(),
        ]
        .into_iter()
        .flatten()
        .collect(),
        Action::CellSet { signal, .. }
        | Action::CellWait { signal, .. }
        | Action::IfInput { signal, .. }
        | Action::WhileInput { signal, .. } => vec![signal],
        _ => Vec::new(),
    }
}

struct Ctx<'a> {
    tool_field: Option<&'a str>,
    io_fields: &'a BTreeMap<String, String>,
}

impl Ctx<'_> {
    /// What moves to a Cartesian target: the tool's default motion frame (its TCP).
    fn mover(&self) -> String {
        match self.tool_field {
            Some(t) => t.to_string(),
            None => "robot.getFlange()".to_string(),
        }
    }

    /// The frame force is measured in: the TCP.
    fn tcp_frame(&self) -> String {
        match self.tool_field {
            Some(t) => format!("{t}.getDefaultMotionFrame()"),
            None => "robot.getFlange()".to_string(),
        }
    }

    fn io(&self, s: &Signal) -> &str {
        self.io_fields
            .get(&s.group)
            .map(String::as_str)
            .unwrap_or("io")
    }
}

/// What the printed body needs from the fixed part of the class.
#[derive(Default)]
struct Uses {
    /// Bounded `while` loops printed so far (each has its own counter).
    loops: usize,
    ptp: bool,
    lin: bool,
    lin_rel: bool,
    guarded: bool,
    wait_force: bool,
    wait_input: bool,
    /// A wait for a cell input with a timeout (`waitForSignal`).
    wait_signal: bool,
    /// A wait for a cell input (a `BooleanIOCondition`).
    io_condition: bool,
    abort: bool,
    sleep: bool,
    gripper_timeout: bool,
    gripper_settle: bool,
    /// Screwing's compliance (`holdCompliant`), and how many screwings were printed: each
    /// holds its compliance in its own local (`screwing_1`, …; no field name has `_`).
    screws: usize,
    /// Screwings with a thread feed (`feedCompliant`).
    feeds: usize,
}

fn mm(x: f64) -> String {
    java::double(x * 1000.0, MM_DECIMALS)
}

fn rad(x: f64) -> String {
    java::double(x, RAD_DECIMALS)
}

/// `withRedundancy(new Frame(robot.getRootFrame(), x, y, z, a, b, c), e1, status, turn)`
/// of a TCP pose in the base frame: the frame carries the verified solution's redundancy
/// (`LBRE1Redundancy`), so the controller takes that elbow angle and branch, not its own.
fn frame(tcp: &Pose, config: &Configuration) -> String {
    let t = tcp.translation.vector;
    let [a, b, c] = pose::abc(&tcp.rotation);
    let f = format!(
        "new Frame(robot.getRootFrame(), {}, {}, {}, {}, {}, {})",
        mm(t.x),
        mm(t.y),
        mm(t.z),
        rad(java::fold_angle(a)),
        rad(java::fold_angle(b)),
        rad(java::fold_angle(c))
    );
    match config {
        Configuration::KukaLbr {
            status,
            turn,
            e1_rad,
        } => format!("withRedundancy({f}, {}, {status}, {turn})", rad(*e1_rad)),
        // Excluded by `resolve`: a Cartesian target needs the LBR's redundancy.
        _ => f,
    }
}

/// `new Frame(robot.getRootFrame(), 0, 0, 0, a, b, c)`: a frame at the root whose Z axis is
/// the unit direction `d` (A about Z, then B about the new Y: `Rz(A)·Ry(B)·z = d`), the
/// orientation a guarded move's force along the travel is read in.
fn travel_frame(d: &[f64; 3]) -> String {
    let b = libm::acos(d[2].clamp(-1.0, 1.0));
    let a = if libm::hypot(d[0], d[1]) > 1e-12 {
        libm::atan2(d[1], d[0])
    } else {
        0.0
    };
    format!(
        "new Frame(robot.getRootFrame(), 0.0, 0.0, 0.0, {}, {}, 0.0)",
        rad(java::fold_angle(a)),
        rad(b)
    )
}

fn config_comment(config: &Configuration) -> String {
    match config {
        Configuration::KukaLbr {
            status,
            turn,
            e1_rad,
        } => format!(
            "status {status}, turn {turn}, E1 {} deg",
            java::double(e1_rad.to_degrees(), 2)
        ),
        other => format!("{other:?}"),
    }
}

fn tcp_comment(tcp: &Pose) -> String {
    let t = tcp.translation.vector;
    format!(
        "TCP [{}, {}, {}] mm",
        java::double(t.x * 1000.0, 2),
        java::double(t.y * 1000.0, 2),
        java::double(t.z * 1000.0, 2)
    )
}

/// A TCP speed (mm/s) and acceleration (mm/s²) as Java numbers.
fn cart_mm(speed: &CartesianSettings) -> (String, String) {
    (
        java::double(speed.speed_m_s * 1000.0, 3),
        java::double(speed.accel_m_s2 * 1000.0, 3),
    )
}

/// A step's actions inside `try`, and the `catch` that runs its failure reaction and stops
/// the application with the same failure (a failure inside the reaction stops it there).
fn close_try(reaction: &str, body: &str, out: &mut String) {
    out.push_str("        try {\n");
    for l in body.lines() {
        if l.is_empty() {
            out.push('\n');
        } else {
            let _ = writeln!(out, "    {l}");
        }
    }
    out.push_str("        } catch (IllegalStateException failure) {\n");
    let _ = writeln!(out, "            {reaction}();");
    out.push_str("            throw failure;\n        }\n");
}

/// Why a failure reaction cannot be printed, if it cannot: a tool motion the tool's
/// signals cannot express.
fn reaction_problem(
    plan: &Plan,
    tool_kind: Option<&str>,
    r: &crate::ReactionPlan,
) -> Option<String> {
    r.motions.iter().find_map(|(m, describe)| {
        if matches!(
            m,
            ReactionMotion::Rotate {
                feed_m: Some(_),
                ..
            }
        ) {
            return Some(format!("`{describe}`: {}", crate::FEED_NOT_EMITTED));
        }
        let op = r.op(m, describe, "")?;
        resolve(plan, tool_kind, &op, None, 0.0)
            .err()
            .map(|why| format!("`{describe}`: {why}"))
    })
}

/// A failure reaction method (named `react`, renamed by the caller): the reaction's
/// motions in order from where the robot is, as the simulator makes them, starting with
/// `payload` held (a detach sets the load of what is held then, less the object). A close
/// in a reaction grasps nothing, so its sensors are not read as a grasp. `None` when a
/// motion cannot be printed (reported by [`reaction_problem`]).
#[allow(clippy::too_many_arguments)]
fn reaction_text(
    ctx: &Ctx,
    plan: &Plan,
    tool_kind: Option<&str>,
    r: &crate::ReactionPlan,
    source: &str,
    payload: &crate::Payload,
    tcp: &Pose,
    uses: &mut Uses,
) -> Option<String> {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "    /** Failure reaction of {}  ({}); the application stops after it. */",
        java::comment_text(&r.call),
        java::comment_text(source)
    );
    out.push_str("    private void react() {\n");
    let mut held = payload.clone();
    for (m, describe) in &r.motions {
        let header = format!(
            "{} [{}]  ({})",
            java::comment_text(describe),
            java::comment_text(&r.skill),
            java::comment_text(source)
        );
        let Some(op) = r.op(m, describe, source) else {
            if let ReactionMotion::Retract { distance_m, speed } = m {
                let op = Op {
                    kind: OpKind::Wait { duration_s: 0.0 },
                    source: source.to_string(),
                    describe: describe.clone(),
                    skill: r.skill.clone(),
                    reaction: None,
                };
                let a = Action::Retract {
                    distance_m: *distance_m,
                    speed: *speed,
                };
                print_action(ctx, &op, &a, Some(&header), uses, &mut out);
            }
            continue;
        };
        let mut action = resolve(plan, tool_kind, &op, None, 0.0).ok()?;
        if let (Action::Detach { load, .. }, ReactionMotion::Detach { object }) = (&mut action, m) {
            held.attached.retain(|(o, ..)| o != object);
            *load = load_mm(&held, tcp);
        }
        print_action(ctx, &op, &action, Some(&header), uses, &mut out);
    }
    out.push_str("    }\n");
    Some(out)
}

/// Prints one action under its source marker (`// file:line skill: motion`), or under
/// `header` (a failure reaction's motions, which are no verified motion of a step).
fn print_action(
    ctx: &Ctx,
    op: &Op,
    a: &Action,
    header: Option<&str>,
    uses: &mut Uses,
    out: &mut String,
) {
    const I: &str = "        ";
    match header {
        _ if matches!(a, Action::Else | Action::EndIf | Action::EndWhile) => {}
        // A test is no motion: its comment is no source marker.
        _ if matches!(a, Action::IfInput { .. } | Action::WhileInput { .. }) => {
            let _ = writeln!(
                out,
                "{I}// {} ({})",
                java::comment_text(&op.describe),
                java::comment_text(&op.source)
            );
        }
        Some(h) => {
            let _ = writeln!(out, "{I}// {h}");
        }
        None => {
            let _ = writeln!(
                out,
                "{I}// {} {}: {}",
                java::comment_text(&op.source),
                java::comment_text(&op.skill),
                java::comment_text(&op.describe)
            );
        }
    }
    let at = |what: &str| java::string_literal(&format!("{}: {what}", op.source));
    match a {
        Action::Ptp {
            joints,
            tcp,
            config,
            speed,
        } => {
            uses.ptp = true;
            let _ = writeln!(
                out,
                "{I}// {}; {}",
                tcp_comment(tcp),
                config_comment(config)
            );
            let js: Vec<String> = joints.iter().map(|j| rad(*j)).collect();
            let _ = writeln!(
                out,
                "{I}robot.move(ptp(new JointPosition({}))\n{I}        .setJointVelocityRel({})\n{I}        .setJointAccelerationRel({}));",
                js.join(", "),
                java::double(speed.velocity_rel, 6),
                java::double(speed.accel_rel, 6)
            );
        }
        Action::Lin { tcp, config, speed } => {
            uses.lin = true;
            let _ = writeln!(out, "{I}// {}", config_comment(config));
            let (v, a) = cart_mm(speed);
            let _ = writeln!(
                out,
                "{I}{}.move(lin({})\n{I}        .setCartVelocity({v})\n{I}        .setCartAcceleration({a}));",
                ctx.mover(),
                frame(tcp, config)
            );
        }
        Action::Guarded {
            tcp,
            config,
            force_n,
            speed,
            direction,
        } => {
            uses.lin = true;
            uses.guarded = true;
            let _ = writeln!(
                out,
                "{I}// {}; stops when the force along the travel changed by more than {} N",
                config_comment(config),
                java::double(*force_n, 3)
            );
            let (v, a) = cart_mm(speed);
            let call = format!(
                "guardedLin({},\n{I}        {v}, {a}, {},\n{I}        {})",
                frame(tcp, config),
                java::double(*force_n, 3),
                travel_frame(direction)
            );
            // One rule on every target (docs/targets/sunrise.md, "Contact"): the move goes
            // past the nominal contact, and reaching its end without contact is not an
            // error; the operation that follows decides.
            let _ = writeln!(
                out,
                "{I}// To {} mm past the nominal contact; no contact there is not an error: what follows decides.",
                java::double(robotc_geometry::contact::GUARD_OVERSHOOT_M * 1000.0, 3)
            );
            let _ = writeln!(out, "{I}{call};");
        }
        Action::WaitForce {
            force_n,
            timeout_s,
            dir,
        } => {
            uses.wait_force = true;
            uses.sleep = true;
            uses.abort = true;
            let ms = (timeout_s * 1000.0).round().max(0.0) as u64;
            let _ = writeln!(
                out,
                "{I}// Released on a pull along the withdrawal direction, relative to the force after the contact stop."
            );
            let _ = writeln!(
                out,
                "{I}if (!waitForPull({}, {}, {}, {}, {ms}L)) {{",
                java::double(dir[0], 6),
                java::double(dir[1], 6),
                java::double(dir[2], 6),
                java::double(*force_n, 3)
            );
            let _ = writeln!(
                out,
                "{I}    abort({});",
                at(&format!(
                    "no pull above {} N within {} s",
                    java::double(*force_n, 3),
                    java::double(*timeout_s, 3)
                ))
            );
            let _ = writeln!(out, "{I}}}");
        }
        Action::Screw {
            angle_rad,
            torque_nm,
            feed_m,
            start,
            reverse,
            done,
        } => {
            uses.wait_input = true;
            uses.abort = true;
            let backwards = *angle_rad < 0.0;
            let _ = writeln!(
                out,
                "{I}// The screwdriver's own controller holds the {} Nm setting: {}.{} runs it {},",
                java::double(*torque_nm, 3),
                start.group,
                start.name,
                if backwards { "backwards" } else { "forwards" },
            );
            let _ = writeln!(
                out,
                "{I}// {}.{} ends the turn (at most {} deg in the program; Sunrise does not count them).",
                done.group,
                done.name,
                java::double(angle_rad.abs().to_degrees(), 3)
            );
            // Compliant along the tool axis while the spindle turns (the screwing rule of
            // every target); every way out cancels the hold before anything else moves.
            uses.screws += 1;
            let hold = format!("screwing_{}", uses.screws);
            // The thread feed: the TCP along the tool axis by the pitch times the turns, in
            // the turn's time at the spindle speed, compliant along the axis; the hold is
            // queued after it for the rest of the spindle run.
            let feeding = feed_m.map(|f| {
                uses.feeds += 1;
                uses.lin_rel = true;
                let turn_s = angle_rad.abs() / speeds::SPINDLE_SPEED;
                let name = format!("feeding_{}", uses.screws);
                let _ = writeln!(
                    out,
                    "{I}// The thread feeds the TCP {} mm along the tool axis in the turn's {} s (feedCompliant).",
                    mm(f),
                    java::double(turn_s, 3)
                );
                let _ = writeln!(
                    out,
                    "{I}IMotionContainer {name} = feedCompliant({}, {});",
                    mm(f),
                    java::double(f.abs() * 1000.0 / turn_s, 3)
                );
                name
            });
            let _ = writeln!(
                out,
                "{I}// Compliant along the tool axis while the spindle turns (holdCompliant)."
            );
            let _ = writeln!(out, "{I}IMotionContainer {hold} = holdCompliant();");
            if let Some(r) = reverse {
                let _ = writeln!(out, "{I}{}.set{}({backwards});", ctx.io(r), r.name);
            }
            let _ = writeln!(out, "{I}{}.set{}(true);", ctx.io(start), start.name);
            // The screwing rule of every target (robotc_geometry::speeds): a tightening
            // waits for the torque signal within its timeout; a loosening runs for its turn
            // at the spindle speed, and the torque signal meanwhile is a stuck screw.
            let stop_spindle = |out: &mut String, indent: &str| {
                let _ = writeln!(out, "{indent}{}.set{}(false);", ctx.io(start), start.name);
                if let (true, Some(r)) = (backwards, reverse) {
                    let _ = writeln!(out, "{indent}{}.set{}(false);", ctx.io(r), r.name);
                }
                if let Some(f) = &feeding {
                    let _ = writeln!(out, "{indent}{f}.cancel();");
                }
                let _ = writeln!(out, "{indent}{hold}.cancel();");
            };
            let (ms, fail, why) = if backwards {
                (
                    speeds::loosen_s(*angle_rad),
                    "",
                    format!(
                        "the screwdriver reported {}.{} while loosening: the screw is stuck",
                        done.group, done.name
                    ),
                )
            } else {
                (
                    speeds::tighten_timeout_s(*angle_rad),
                    "!",
                    format!(
                        "the screwdriver did not report {}.{} in time",
                        done.group, done.name
                    ),
                )
            };
            let mut ms = ms;
            if !backwards {
                // The jam rule: the torque signal before the seating window is a jam.
                let min = speeds::tighten_min_s(*angle_rad);
                let _ = writeln!(
                    out,
                    "{I}if (waitForInput({}.getInput({}), {}L)) {{",
                    ctx.io(done),
                    java::string_literal(&done.name),
                    (min * 1000.0).round() as u64
                );
                stop_spindle(out, &format!("{I}    "));
                let jam = format!(
                    "the screwdriver reported {}.{} before the screw seated: it jammed",
                    done.group, done.name
                );
                let _ = writeln!(out, "{I}    abort({});", at(&jam));
                let _ = writeln!(out, "{I}}}");
                ms -= min;
            }
            let _ = writeln!(
                out,
                "{I}if ({fail}waitForInput({}.getInput({}), {}L)) {{",
                ctx.io(done),
                java::string_literal(&done.name),
                (ms * 1000.0).round() as u64
            );
            stop_spindle(out, &format!("{I}    "));
            let _ = writeln!(out, "{I}    abort({});", at(&why));
            let _ = writeln!(out, "{I}}}");
            stop_spindle(out, I);
        }
        Action::Grip {
            close,
            on,
            off,
            open_sensor,
            object_detected,
            closed_sensor,
        } => {
            if let Some(s) = off {
                let _ = writeln!(out, "{I}{}.set{}(false);", ctx.io(s), s.name);
            }
            if let Some(s) = on {
                let _ = writeln!(out, "{I}{}.set{}(true);", ctx.io(s), s.name);
            }
            let missed = at("missed grasp: nothing in the jaws after the close");
            if let Some(s) = object_detected {
                uses.wait_input = true;
                uses.abort = true;
                uses.gripper_timeout = true;
                let _ = writeln!(
                    out,
                    "{I}if (!waitForInput({}.getInput({}), GRIPPER_TIMEOUT_MS)) {{",
                    ctx.io(s),
                    java::string_literal(&s.name)
                );
                let _ = writeln!(out, "{I}    abort({missed});");
                let _ = writeln!(out, "{I}}}");
                return;
            }
            if let Some(s) = closed_sensor {
                uses.sleep = true;
                uses.gripper_settle = true;
                uses.abort = true;
                let _ = writeln!(out, "{I}ThreadUtil.milliSleep(GRIPPER_SETTLE_MS);");
                let _ = writeln!(out, "{I}if ({}.get{}()) {{", ctx.io(s), s.name);
                let _ = writeln!(out, "{I}    abort({missed});");
                let _ = writeln!(out, "{I}}}");
                return;
            }
            match open_sensor {
                Some(s) => {
                    uses.wait_input = true;
                    uses.abort = true;
                    uses.gripper_timeout = true;
                    let _ = writeln!(
                        out,
                        "{I}if (!waitForInput({}.getInput({}), GRIPPER_TIMEOUT_MS)) {{",
                        ctx.io(s),
                        java::string_literal(&s.name)
                    );
                    let _ = writeln!(
                        out,
                        "{I}    abort({});",
                        at(&format!(
                            "the gripper did not report {}.{}",
                            s.group, s.name
                        ))
                    );
                    let _ = writeln!(out, "{I}}}");
                }
                None => {
                    uses.sleep = true;
                    uses.gripper_settle = true;
                    if *close {
                        let _ = writeln!(
                            out,
                            "{I}// Jaws that close on a part stop short of their end position: no sensor to wait for."
                        );
                    }
                    let _ = writeln!(out, "{I}ThreadUtil.milliSleep(GRIPPER_SETTLE_MS);");
                }
            }
        }
        Action::NoJaws { close } => {
            let _ = writeln!(
                out,
                "{I}// Nothing to switch: the screwdriver holds the screw on its bit and has no jaws to {}.",
                if *close { "close" } else { "open" }
            );
        }
        Action::Attach {
            object,
            mass_kg,
            load,
        } => {
            let _ = writeln!(
                out,
                "{I}// Now holding {} ({} kg): the load data is the tool's and the held parts'.",
                java::comment_text(object),
                java::double(*mass_kg, 4)
            );
            set_load(ctx, *load, out);
        }
        Action::Detach { object, load } => {
            let _ = writeln!(
                out,
                "{I}// Released {}: the load data is the tool's and what it still holds.",
                java::comment_text(object)
            );
            set_load(ctx, *load, out);
        }
        Action::Wait { duration_s } => {
            uses.sleep = true;
            let ms = (duration_s * 1000.0).round().max(0.0) as u64;
            let _ = writeln!(out, "{I}ThreadUtil.milliSleep({ms}L);");
        }
        Action::CellSet {
            signal,
            on,
            pulse_ms,
        } => {
            let _ = writeln!(out, "{I}{}.set{}({on});", ctx.io(signal), signal.name);
            if let Some(ms) = pulse_ms {
                uses.sleep = true;
                let _ = writeln!(out, "{I}ThreadUtil.milliSleep({ms}L);");
                let _ = writeln!(out, "{I}{}.set{}(false);", ctx.io(signal), signal.name);
            }
        }
        Action::CellWait {
            signal,
            on,
            timeout_ms,
            what,
        } => {
            uses.io_condition = true;
            let input = format!(
                "{}.getInput({})",
                ctx.io(signal),
                java::string_literal(&signal.name)
            );
            match timeout_ms {
                Some(ms) => {
                    uses.abort = true;
                    uses.wait_signal = true;
                    let why = at(&format!(
                        "input timeout: {what} was not {} within {} s",
                        if *on { "on" } else { "off" },
                        *ms as f64 / 1000.0
                    ));
                    let _ = writeln!(out, "{I}if (!waitForSignal({input}, {on}, {ms}L)) {{");
                    let _ = writeln!(out, "{I}    abort({why});");
                    let _ = writeln!(out, "{I}}}");
                }
                None => {
                    let _ = writeln!(
                        out,
                        "{I}getObserverManager().waitFor(new BooleanIOCondition({input}, {on}));"
                    );
                }
            }
        }
        Action::IfInput { signal, on } => {
            let _ = writeln!(
                out,
                "{I}{}if ({}{}.get{}()) {{",
                crate::NEST_OPEN,
                if *on { "" } else { "!" },
                ctx.io(signal),
                signal.name
            );
        }
        Action::Else => {
            let _ = writeln!(out, "{I}{}}} else {{", crate::NEST_TURN);
        }
        Action::WhileInput { signal, on, max } => {
            // One counter per loop of the class: two loops in one method never share a name.
            uses.loops += 1;
            let c = format!("rcIteration{}", uses.loops);
            let _ = writeln!(out, "{I}int {c} = 0;");
            let _ = writeln!(
                out,
                "{I}{}while ({c} < {max} && {}{}.get{}()) {{",
                crate::NEST_OPEN,
                if *on { "" } else { "!" },
                ctx.io(signal),
                signal.name
            );
            let _ = writeln!(out, "{I}{c} = {c} + 1;");
        }
        Action::EndWhile => {
            let _ = writeln!(out, "{I}{}}}", crate::NEST_CLOSE);
        }
        Action::EndIf => {
            let _ = writeln!(out, "{I}{}}}", crate::NEST_CLOSE);
        }
        Action::Retract { distance_m, speed } => {
            uses.lin_rel = true;
            let (v, a) = cart_mm(speed);
            let _ = writeln!(
                out,
                "{I}{}.move(linRel(0.0, 0.0, {})\n{I}        .setCartVelocity({v})\n{I}        .setCartAcceleration({a}));",
                ctx.mover(),
                mm(-distance_m)
            );
        }
    }
}

/// After a move while a part is held (docs/targets/io.md): the grasp sensor must still see
/// it (`object_detected` on, `closed_sensor` off), else the application aborts as a lost
/// grasp with the step's source line. Without a grasp sensor nothing can be checked.
fn held_check(ctx: &Ctx, plan: &Plan, op: &Op, uses: &mut Uses, out: &mut String) {
    const I: &str = "        ";
    let Some(tool) = plan.tool.as_ref() else {
        return;
    };
    let input = |r: &str| io::signal(tool, r, Direction::Input);
    let (s, lost_when) = match (input("object_detected"), input("closed_sensor")) {
        (Some(s), _) => (s, "!"),
        (None, Some(s)) => (s, ""),
        (None, None) => return,
    };
    if !ctx.io_fields.contains_key(&s.group) {
        return;
    }
    uses.abort = true;
    let _ = writeln!(out, "{I}if ({lost_when}{}.get{}()) {{", ctx.io(&s), s.name);
    let why = format!(
        "{}: lost grasp: the part is no longer in the jaws after the move",
        op.source
    );
    let _ = writeln!(out, "{I}    abort({});", java::string_literal(&why));
    let _ = writeln!(out, "{I}}}");
}

/// The tool's load data: mass (kg) and centre of mass (mm, flange frame), as the
/// controller's load model needs them (the held parts' inertia is not part of Sunrise's
/// `LoadData` setters used here).
fn set_load(ctx: &Ctx, (kg, cog_mm): (f64, [f64; 3]), out: &mut String) {
    const I: &str = "        ";
    let Some(t) = ctx.tool_field else { return };
    let _ = writeln!(
        out,
        "{I}{t}.getLoadData().setMass({});",
        java::double(kg, 4)
    );
    let _ = writeln!(
        out,
        "{I}{t}.getLoadData().setCenterOfMass({}, {}, {});",
        java::double(cog_mm[0], 3),
        java::double(cog_mm[1], 3),
        java::double(cog_mm[2], 3)
    );
}

/// The combined load of `payload` in Sunrise's units: kg and mm.
fn load_mm(payload: &crate::Payload, tcp: &Pose) -> (f64, [f64; 3]) {
    let (kg, cog, _) = payload.combined(tcp);
    (kg, cog.map(|c| c * 1000.0))
}

fn header(
    plan: &Plan,
    signals: &BTreeMap<String, BTreeSet<(String, Direction)>>,
    out: &mut String,
) {
    let c = java::comment_text;
    let _ = writeln!(
        out,
        "// Generated by robotc {} from {}. Do not edit: change the program and build again.",
        c(&plan.robotc_version),
        c(&plan.source_file)
    );
    let _ = writeln!(out, "//");
    let _ = writeln!(out, "// Cell:  {}", c(&plan.cell));
    let _ = writeln!(
        out,
        "// Robot: {} ({})",
        c(&plan.robot_name),
        c(&plan.robot_model)
    );
    match &plan.tool {
        Some(t) => {
            let p = t.tcp.translation.vector;
            let [a, b, cc] = pose::abc(&t.tcp.rotation);
            let _ = writeln!(
                out,
                "// Tool:  {} ({}), {} kg; the Sunrise project needs a tool template named {} whose",
                c(&t.name),
                c(&t.model),
                java::double(t.mass_kg, 3),
                c(&java::string_literal(&t.name))
            );
            let _ = writeln!(
                out,
                "//        default motion frame is the TCP: X {} Y {} Z {} mm, A {} B {} C {} deg",
                java::double(p.x * 1000.0, 3),
                java::double(p.y * 1000.0, 3),
                java::double(p.z * 1000.0, 3),
                java::double(java::fold_angle(a).to_degrees(), 3),
                java::double(java::fold_angle(b).to_degrees(), 3),
                java::double(java::fold_angle(cc).to_degrees(), 3)
            );
            let _ = writeln!(out, "//        from the flange.");
        }
        None => {
            let _ = writeln!(out, "// Tool:  none; Cartesian targets are for the flange.");
        }
    }
    if signals.is_empty() {
        let _ = writeln!(out, "// IO groups: none.");
    } else {
        let _ = writeln!(
            out,
            "// IO groups (boolean signals the project must declare):"
        );
        for (g, sigs) in signals {
            let list = |d: Direction| {
                sigs.iter()
                    .filter(|(_, sd)| *sd == d)
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let (outs, ins) = (list(Direction::Output), list(Direction::Input));
            let mut parts = Vec::new();
            if !outs.is_empty() {
                parts.push(format!("outputs {outs}"));
            }
            if !ins.is_empty() {
                parts.push(format!("inputs {ins}"));
            }
            let _ = writeln!(out, "//   {g}: {}", parts.join("; "));
        }
    }
    let _ = writeln!(out, "//");
    let _ = writeln!(
        out,
        "// Units: Frame x, y, z in mm and A, B, C in rad (A about Z, B about Y, C about X),"
    );
    let _ = writeln!(
        out,
        "// relative to the robot's root frame; joint positions in rad; velocities in mm/s."
    );
    out.push_str("package application;\n\n");
}

fn imports(uses: &Uses, group_classes: &[String], has_tool: bool, out: &mut String) {
    let mut statics = Vec::new();
    if uses.lin {
        statics.push("import static com.kuka.roboticsAPI.motionModel.BasicMotions.lin;");
    }
    if uses.lin_rel {
        statics.push("import static com.kuka.roboticsAPI.motionModel.BasicMotions.linRel;");
    }
    if uses.screws > 0 {
        statics.push("import static com.kuka.roboticsAPI.motionModel.BasicMotions.positionHold;");
    }
    if uses.ptp {
        statics.push("import static com.kuka.roboticsAPI.motionModel.BasicMotions.ptp;");
    }
    for s in &statics {
        let _ = writeln!(out, "{s}");
    }
    if !statics.is_empty() {
        out.push('\n');
    }
    let mut java_imports: Vec<String> = Vec::new();
    if uses.wait_input || uses.wait_signal || uses.screws > 0 {
        java_imports.push("java.util.concurrent.TimeUnit".into());
    }
    for i in &java_imports {
        let _ = writeln!(out, "import {i};");
    }
    if !java_imports.is_empty() {
        out.push('\n');
    }
    out.push_str("import javax.inject.Inject;\n");
    if has_tool {
        out.push_str("import javax.inject.Named;\n");
    }
    out.push('\n');
    let mut kuka: Vec<String> = Vec::new();
    if uses.sleep {
        kuka.push("com.kuka.common.ThreadUtil".into());
    }
    for g in group_classes {
        kuka.push(format!("com.kuka.generated.ioAccess.{g}"));
    }
    kuka.push("com.kuka.roboticsAPI.applicationModel.RoboticsAPIApplication".into());
    if uses.wait_input || uses.io_condition {
        kuka.push("com.kuka.roboticsAPI.conditionModel.BooleanIOCondition".into());
    }
    if uses.guarded {
        kuka.push("com.kuka.roboticsAPI.conditionModel.ForceComponentCondition".into());
        kuka.push("com.kuka.roboticsAPI.conditionModel.ICondition".into());
        kuka.push("com.kuka.roboticsAPI.geometricModel.math.CoordinateAxis".into());
    }
    if uses.wait_force {
        kuka.push("com.kuka.roboticsAPI.geometricModel.math.Vector".into());
    }
    if uses.ptp {
        kuka.push("com.kuka.roboticsAPI.deviceModel.JointPosition".into());
    }
    kuka.push("com.kuka.roboticsAPI.deviceModel.LBR".into());
    if uses.lin {
        kuka.push("com.kuka.roboticsAPI.geometricModel.Frame".into());
        kuka.push("com.kuka.roboticsAPI.deviceModel.LBRE1Redundancy".into());
    }
    if has_tool {
        kuka.push("com.kuka.roboticsAPI.geometricModel.Tool".into());
    }
    if uses.wait_input || uses.wait_signal {
        kuka.push("com.kuka.roboticsAPI.ioModel.Input".into());
    }
    if uses.guarded || uses.screws > 0 {
        kuka.push("com.kuka.roboticsAPI.motionModel.IMotionContainer".into());
    }
    if uses.screws > 0 {
        kuka.push("com.kuka.roboticsAPI.geometricModel.CartDOF".into());
        kuka.push(
            "com.kuka.roboticsAPI.motionModel.controlModeModel.CartesianImpedanceControlMode"
                .into(),
        );
    }
    kuka.sort();
    kuka.dedup();
    for i in &kuka {
        let _ = writeln!(out, "import {i};");
    }
    out.push('\n');
}

fn constants(uses: &Uses, out: &mut String) {
    let mut any = false;
    let mut c = |doc: &str, decl: String| {
        let _ = writeln!(out, "    /** {doc} */\n    private static final {decl};");
        any = true;
    };
    if uses.wait_force {
        c(
            "How often (ms) a handover reads the force while it waits for the pull.",
            format!("long PULL_POLL_MS = {PULL_POLL_MS}L"),
        );
    }
    if uses.gripper_timeout {
        c(
            "How long (ms) a gripper sensor may take to confirm an open or a grasp.",
            format!("long GRIPPER_TIMEOUT_MS = {GRIPPER_TIMEOUT_MS}L"),
        );
    }
    if uses.gripper_settle {
        c(
            "How long (ms) the jaws are given where no sensor reports their position.",
            format!("long GRIPPER_SETTLE_MS = {GRIPPER_SETTLE_MS}L"),
        );
    }
    if any {
        out.push('\n');
    }
}

fn helpers(ctx: &Ctx, uses: &Uses, out: &mut String) {
    if uses.lin {
        out.push_str(
            "
    /**
     * The target with the redundancy of the verified joint solution: the elbow angle E1
     * (rad), status and turn. A motion to it takes that configuration, not one of its own.
     */
    private Frame withRedundancy(Frame target, double e1, int status, int turn) {
        target.setRedundancyInformation(robot, new LBRE1Redundancy(e1, status, turn));
        return target;
    }
",
        );
    }
    if uses.guarded {
        let _ = write!(
            out,
            "
    /**
     * Moves the TCP on a straight line to the target (past the nominal contact) and stops as
     * soon as the external force at the TCP along the direction of travel (the Z axis of
     * travel) changed by more than forceN newtons since the start, either way: a force that
     * was there before the move (a held part's weight, a sensor offset) is no contact. The
     * condition fires when the force component leaves [atStart - forceN, atStart + forceN].
     * Returns whether it stopped on contact.
     */
    private boolean guardedLin(Frame target, double cartVelocityMmS,
            double cartAccelerationMmS2, double forceN, Frame travel) {{
        double atStart = robot.getExternalForceTorque({tcp}, travel).getForce().getZ();
        ICondition contact = new ForceComponentCondition({tcp}, travel, CoordinateAxis.Z,
                atStart - forceN, atStart + forceN);
        IMotionContainer motion = {mover}.move(lin(target)
                .setCartVelocity(cartVelocityMmS)
                .setCartAcceleration(cartAccelerationMmS2)
                .breakWhen(contact));
        return motion.hasFired(contact);
    }}
",
            tcp = ctx.tcp_frame(),
            mover = ctx.mover()
        );
    }
    if uses.screws > 0 {
        let _ = write!(
            out,
            "
    /**
     * Screwing: holds the TCP where it is in a Cartesian impedance mode of the tool's motion
     * frame, soft along its Z axis ({axial} N/m) with a press of {press} N along it, so the
     * arm follows the screw, and stiff across it ({lateral} N/m) and about every axis
     * ({rot} Nm/rad). The arm is compliant until the returned motion is cancelled.
     */
    private IMotionContainer holdCompliant() {{
        CartesianImpedanceControlMode mode = new CartesianImpedanceControlMode();
        mode.parametrize(CartDOF.X, CartDOF.Y).setStiffness({lateral});
        mode.parametrize(CartDOF.Z).setStiffness({axial}).setAdditionalControlForce({press});
        mode.parametrize(CartDOF.A, CartDOF.B, CartDOF.C).setStiffness({rot});
        return {mover}.moveAsync(positionHold(mode, -1, TimeUnit.SECONDS));
    }}
",
            axial = java::double(speeds::SCREW_AXIAL_STIFFNESS, 3),
            lateral = java::double(speeds::SCREW_LATERAL_STIFFNESS, 3),
            rot = java::double(speeds::SCREW_ROTATIONAL_STIFFNESS, 3),
            press = java::double(speeds::SCREW_PRESS_N, 3),
            mover = ctx.mover()
        );
    }
    if uses.feeds > 0 {
        let _ = write!(
            out,
            "
    /**
     * A screwing's thread feed: moves the TCP feedMm along the tool's Z axis (negative: out
     * of the part) at mmPerS in the screwing's impedance mode (as holdCompliant), so the arm
     * advances with the thread and stays compliant along the axis. It ends at the feed's end
     * or when the returned motion is cancelled.
     */
    private IMotionContainer feedCompliant(double feedMm, double mmPerS) {{
        CartesianImpedanceControlMode mode = new CartesianImpedanceControlMode();
        mode.parametrize(CartDOF.X, CartDOF.Y).setStiffness({lateral});
        mode.parametrize(CartDOF.Z).setStiffness({axial}).setAdditionalControlForce({press});
        mode.parametrize(CartDOF.A, CartDOF.B, CartDOF.C).setStiffness({rot});
        return {mover}.moveAsync(linRel(0.0, 0.0, feedMm).setCartVelocity(mmPerS).setMode(mode));
    }}
",
            axial = java::double(speeds::SCREW_AXIAL_STIFFNESS, 3),
            lateral = java::double(speeds::SCREW_LATERAL_STIFFNESS, 3),
            rot = java::double(speeds::SCREW_ROTATIONAL_STIFFNESS, 3),
            press = java::double(speeds::SCREW_PRESS_N, 3),
            mover = ctx.mover()
        );
    }
    if uses.wait_force {
        let _ = write!(
            out,
            "
    /**
     * Handover release: waits until the held object is pulled with at least forceN newtons
     * along the withdrawal direction (dx, dy, dz, a unit vector in the robot's root frame),
     * measured against the force right after the contact stop: a hand that only touches
     * changes nothing, and a hand withdrawn only takes its press away, which is not counted.
     * At most timeoutMs; returns whether the pull came.
     */
    private boolean waitForPull(double dx, double dy, double dz, double forceN, long timeoutMs) {{
        double base = forceAlong(dx, dy, dz);
        double press = Math.max(0.0, -base);
        for (long waited = 0; waited < timeoutMs; waited += PULL_POLL_MS) {{
            if (forceAlong(dx, dy, dz) - base - press >= forceN) {{
                return true;
            }}
            ThreadUtil.milliSleep(PULL_POLL_MS);
        }}
        return false;
    }}

    /** The external force on the TCP along (dx, dy, dz) in the robot's root frame (N). */
    private double forceAlong(double dx, double dy, double dz) {{
        Vector f = robot.getExternalForceTorque({tcp}, robot.getRootFrame()).getForce();
        return f.getX() * dx + f.getY() * dy + f.getZ() * dz;
    }}
",
            tcp = ctx.tcp_frame()
        );
    }
    if uses.wait_input {
        out.push_str(
            "
    /** Waits until a boolean input is true, at most timeoutMs. */
    private boolean waitForInput(Input input, long timeoutMs) {
        return getObserverManager().waitFor(new BooleanIOCondition(input, true), timeoutMs,
                TimeUnit.MILLISECONDS);
    }
",
        );
    }
    if uses.wait_signal {
        out.push_str(
            "
    /** Waits until a boolean input has the value on, at most timeoutMs. */
    private boolean waitForSignal(Input input, boolean on, long timeoutMs) {
        return getObserverManager().waitFor(new BooleanIOCondition(input, on), timeoutMs,
                TimeUnit.MILLISECONDS);
    }
",
        );
    }
    if uses.abort {
        out.push_str(
            "
    /** Stops the application: the robot stays where it is and the log says why. */
    private void abort(String reason) {
        getLogger().error(reason);
        throw new IllegalStateException(reason);
    }
",
        );
    }
}
