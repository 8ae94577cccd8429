//! The URScript backend (Universal Robots e-Series).
//!
//! Prints a [`Plan`] as one `def NAME(): … end` program. Two files come out:
//!
//! * `NAME.script`, a **PolyScope script file**: insert it into a PolyScope program with a
//!   Script node ("File"). The file holds the program `def` followed by one call of it, the
//!   only statement outside the `def`. The header comments come first.
//! * `NAME.socket.script`, a **socket program** for the controller's secondary interface
//!   (port 30002): the same `def` with the header comments inside it, no call of its own
//!   `def` (the controller runs a received `def` itself) and a final newline. It is left out
//!   when the tool is driven by URCap script functions, because those exist only in
//!   PolyScope programs whose installation has the URCap.
//!
//! Units: poses `p[x, y, z, rx, ry, rz]` in metres with a rotation vector (axis × angle,
//! radians), joint vectors in radians, speeds in m/s or rad/s. Every number is printed with
//! six decimals (1 µm, 1 µrad) and never as `-0`. Joint moves go to the joint solution the
//! verifier chose (`movej(q, …)`), linear moves to the TCP pose in the robot base frame
//! (`movel(p[…], …)`). Nothing blends: every move stops at its target (`r = 0`, the default).
//! Speeds are the simulator's (`robotc_geometry::speeds`): `movel` and the guarded move
//! take the move's TCP speed and acceleration (its own, else the robot's, else the
//! defaults); `movej` takes the leading joint's velocity and acceleration limit, scaled by
//! the move's `speed`/`accel`, which is what `movej`'s `v` and `a` mean.
//!
//! Architecture invariant: every user string reaching the output goes through
//! [`comment_text`] (comments) or [`string_literal`] (literals), and every identifier
//! through [`Names`]; nothing else writes user text.

mod builtins;

use crate::{
    capability_error, OpKind, OutputFile, Payload, Plan, ReactionMotion, Target, ToolData,
};
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::speeds;
use std::collections::BTreeSet;
use std::fmt::Write as _;

pub use builtins::BUILTIN_FUNCTIONS;

/// Deceleration when a guarded move stops on contact, m/s².
pub const CONTACT_STOP_DECELERATION: f64 = 1.5;
/// Time a gripper driven by plain digital outputs without a sensor for the move gets to
/// open or close, and how long a sensor may take to confirm (s): the one I/O model's. The
/// Hand-E's URCap functions wait for the motion themselves.
pub use crate::io::{GRIPPER_SETTLE_S, GRIPPER_TIMEOUT_S};

/// URScript keywords. Identifiers are compared with these case-insensitively, so no name
/// can differ from a keyword by case alone.
pub const KEYWORDS: &[&str] = &[
    "and",
    "break",
    "continue",
    "def",
    "elif",
    "else",
    "end",
    "False",
    "for",
    "global",
    "halt",
    "if",
    "in",
    "join",
    "kill",
    "local",
    "not",
    "or",
    "pass",
    "return",
    "run",
    "struct",
    "thread",
    "True",
    "while",
    "xor",
    "enter_critical",
    "exit_critical",
    "pi",
];

/// Tools whose gripper functions are installed by a URCap, and the URCap's name.
/// Prefix of every name the backend itself introduces; user-derived names never get it.
const OWN_PREFIX: &str = "rc_";

/// Generates the program files of a plan, or the capability errors (E0901) of the
/// operations URScript cannot express with this cell's tool.
pub fn generate(plan: &Plan) -> Result<Vec<OutputFile>, Vec<Diagnostic>> {
    let io = ToolIo::of(plan.tool.as_ref());
    let mut errors = Vec::new();
    let mut uses = Uses::default();
    for (ti, task) in plan.tasks.iter().enumerate() {
        for (oi, op) in task.ops.iter().enumerate() {
            let why = match &op.kind {
                OpKind::GripperOpen | OpKind::GripperClose => io.gripper_problem(),
                OpKind::Rotate { angle_rad, .. } => io.spindle_problem(*angle_rad < 0.0),
                OpKind::CellOutput { signal, .. }
                | OpKind::CellPulse { signal, .. }
                | OpKind::CellWait { signal, .. }
                | OpKind::IfInput { signal, .. }
                | OpKind::WhileInput { signal, .. } => cell_signal_problem(signal),
                _ => None,
            };
            if let Some(why) = why {
                let mut d = capability_error(plan, ti, oi, Target::UrScript, &why);
                if matches!(
                    op.kind,
                    OpKind::CellOutput { .. }
                        | OpKind::CellPulse { .. }
                        | OpKind::CellWait { .. }
                        | OpKind::IfInput { .. }
                        | OpKind::WhileInput { .. }
                ) {
                    // The signal exists; the controller has no such channel.
                    d.code = codes::SIGNAL_NOT_ADDRESSABLE;
                    d = d.with_help("wire it to the control box's standard digital I/O 0..7 and declare that number");
                }
                errors.push(d);
            }
            match &op.kind {
                OpKind::GuardedMove { .. } => uses.guarded = true,
                OpKind::WaitForce { .. } => uses.wait_force = true,
                OpKind::Rotate {
                    angle_rad, feed_m, ..
                } => {
                    uses.spindle = true;
                    uses.reverse |= *angle_rad < 0.0;
                    match feed_m {
                        Some(f) if !uses.feeds.contains(&(*f, *angle_rad)) => {
                            uses.feeds.push((*f, *angle_rad))
                        }
                        Some(_) => {}
                        None => uses.unfed = true,
                    }
                }
                OpKind::GripperOpen | OpKind::GripperClose => uses.gripper = true,
                OpKind::CellWait {
                    timeout_s: Some(_), ..
                } => uses.cell_wait = true,
                _ => {}
            }
        }
    }
    for task in &plan.tasks {
        for r in &task.reactions {
            uses.reactions = true;
            for (m, describe) in &r.motions {
                let why = match m {
                    ReactionMotion::Open | ReactionMotion::Close => {
                        uses.gripper = true;
                        io.gripper_problem()
                    }
                    ReactionMotion::Rotate {
                        angle_rad, feed_m, ..
                    } => {
                        uses.spindle = true;
                        uses.unfed = true;
                        uses.reverse |= *angle_rad < 0.0;
                        io.spindle_problem(*angle_rad < 0.0)
                            .or_else(|| feed_m.map(|_| crate::FEED_NOT_EMITTED.to_string()))
                    }
                    _ => None,
                };
                if let Some(why) = why {
                    errors.push(
                        Diagnostic::error(
                            codes::CAPABILITY,
                            format!(
                                "urscript cannot express `{describe}` in the failure reaction of {}: {why}",
                                r.call
                            ),
                            r.span,
                        )
                        .with_primary_message("not expressible in urscript"),
                    );
                }
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    let mut names = Names::default();
    let program = names.fresh(if plan.cell.is_empty() {
        "robotc_program"
    } else {
        &plan.cell
    });
    let task_fns: Vec<String> = plan.tasks.iter().map(|t| names.fresh(&t.name)).collect();
    // The task `main` runs: the plan's main task, else the first one.
    let main_idx = plan
        .main_task
        .as_ref()
        .and_then(|m| plan.tasks.iter().position(|t| &t.name == m))
        .unwrap_or(0);

    let body = program_body(plan, &io, &uses, &task_fns, main_idx);
    let header = header_lines(plan, &io, &uses, main_idx);

    let mut script = String::new();
    for h in &header.common {
        let _ = writeln!(script, "# {h}");
    }
    for h in &header.polyscope {
        let _ = writeln!(script, "# {h}");
    }
    let _ = writeln!(script, "def {program}():");
    script.push_str(&body);
    script.push_str("end\n");
    let _ = writeln!(script, "{program}()");

    let mut files = vec![OutputFile {
        name: format!("{program}.script"),
        contents: script,
    }];
    if io.urcap.is_none() {
        let mut socket = String::new();
        let _ = writeln!(socket, "def {program}():");
        for h in &header.common {
            let _ = writeln!(socket, "  # {h}");
        }
        for h in &header.socket {
            let _ = writeln!(socket, "  # {h}");
        }
        socket.push_str(&body);
        socket.push_str("end\n");
        files.push(OutputFile {
            name: format!("{program}.socket.script"),
            contents: socket,
        });
    }
    Ok(files)
}

/// Which helpers the program needs.
#[derive(Default)]
struct Uses {
    guarded: bool,
    wait_force: bool,
    spindle: bool,
    reverse: bool,
    gripper: bool,
    /// A task has a failure reaction: the safe stop runs it.
    reactions: bool,
    /// A task waits for a cell input with a timeout.
    cell_wait: bool,
    /// The thread feeds of the tasks' screwings, each once: (feed m, angle rad); the
    /// thread of the Nth is `rc_feed_N`.
    feeds: Vec<(f64, f64)>,
    /// A screwing without a feed (`rc_tighten`, `rc_loosen`).
    unfed: bool,
}

struct Header {
    common: Vec<String>,
    polyscope: Vec<String>,
    socket: Vec<String>,
}

fn header_lines(plan: &Plan, io: &ToolIo, uses: &Uses, main_idx: usize) -> Header {
    let mut common = vec![
        format!(
            "robotc {} URScript program for a Universal Robots e-Series controller",
            comment_text(&plan.robotc_version)
        ),
        format!(
            "robot: {} ({})",
            comment_text(&plan.robot_name),
            comment_text(&plan.robot_model)
        ),
        match &plan.tool {
            Some(t) => format!(
                "tool: {} ({})",
                comment_text(&t.name),
                comment_text(&t.model)
            ),
            None => "tool: none (TCP at the flange)".to_string(),
        },
        format!("cell: {}", comment_text(&plan.cell)),
        format!("source: {}", comment_text(&plan.source_file)),
        match plan.tasks.get(main_idx) {
            Some(t) => format!("runs task: {}", comment_text(&t.name)),
            None => "runs task: none (the program has no tasks)".to_string(),
        },
        "units: metres, radians, rotation vectors (axis x angle); poses in the robot base frame"
            .to_string(),
        "motions do not blend: every move stops at its target".to_string(),
    ];
    if let Some(urcap) = io.urcap {
        common.push(format!(
            "requires the {urcap} installed: it defines the gripper functions called here"
        ));
    }
    if uses.gripper || uses.spindle {
        if let Some(bank) = io.bank {
            common.push(match bank {
                Bank::Tool => "tool signals: the tool connector's digital I/O (0..1)".to_string(),
                Bank::Standard => "tool signals: the control box's standard digital I/O (0..7); \
                                   the tool connector has only two outputs and two inputs"
                    .to_string(),
            });
        }
    }
    if !plan.cell_signals.is_empty() {
        let names: Vec<String> = plan
            .cell_signals
            .iter()
            .map(|s| {
                format!(
                    "{} = standard digital {} {}",
                    comment_text(&s.name),
                    if s.output { "out" } else { "in" },
                    s.index
                )
            })
            .collect();
        common.push(format!("cell signals: {}", names.join(", ")));
    }
    if uses.guarded || uses.wait_force {
        common.push(
            "force: get_tcp_force() of the e-Series built-in force/torque sensor, base frame"
                .to_string(),
        );
    }
    Header {
        common,
        polyscope: vec![
            "output mode: PolyScope script file; insert it with a Script node (File).".to_string(),
            "The file defines the program and calls it on its last line.".to_string(),
        ],
        socket: vec![
            "output mode: socket program for port 30002 (secondary interface); the".to_string(),
            "controller runs this def itself, so the file does not call it.".to_string(),
        ],
    }
}

fn program_body(
    plan: &Plan,
    io: &ToolIo,
    uses: &Uses,
    task_fns: &[String],
    main_idx: usize,
) -> String {
    let mut out = String::new();
    let tcp = plan
        .tool
        .as_ref()
        .map(|t| t.tcp)
        .unwrap_or_else(Pose::identity);
    let payload = Payload::new(plan.tool.as_ref());
    line(
        &mut out,
        1,
        "# The tool: TCP in the flange frame, and the payload of the tool alone.",
    );
    line(&mut out, 1, &format!("set_tcp({})", pose_literal(&tcp)));
    line(&mut out, 1, &payload_call(&payload, &tcp));

    // One reaction function for each step's reaction and payload it can start from
    // (a detach in the reaction sets the payload of what is held then, less the object).
    // Each (task, reaction, payload key) and the function it calls, 1-based; one function
    // for each distinct body.
    let mut variants: Vec<(usize, usize, String, usize)> = Vec::new();
    let mut bodies: Vec<(String, String)> = Vec::new();
    for (ti, task) in plan.tasks.iter().enumerate() {
        let mut payload = Payload::new(plan.tool.as_ref());
        for op in &task.ops {
            if let Some(r) = op.reaction {
                let key = payload_call(&payload, &tcp);
                if !variants.iter().any(|v| v.0 == ti && v.1 == r && v.2 == key) {
                    let mut body = String::new();
                    let mut printer = TaskPrinter {
                        out: &mut body,
                        io,
                        payload: payload.clone(),
                        tcp,
                        grasp: None,
                        withdrawal: [0.0, 0.0, -1.0],
                        loops: 0,
                        feeds: &uses.feeds,
                    };
                    printer.reaction(&task.reactions[r], &op.source);
                    let header = format!(
                        "# failure reaction of {}  ({})",
                        comment_text(&task.reactions[r].call),
                        comment_text(&op.source)
                    );
                    let k = match bodies.iter().position(|b| b.1 == body) {
                        Some(k) => k + 1,
                        None => {
                            bodies.push((header, body));
                            bodies.len()
                        }
                    };
                    variants.push((ti, r, key, k));
                }
            }
            match &op.kind {
                OpKind::Attach {
                    object,
                    mass_kg,
                    load,
                } => payload
                    .attached
                    .push((object.clone(), *mass_kg, load.clone())),
                OpKind::Detach { object } => payload.attached.retain(|(o, _, _)| o != object),
                _ => {}
            }
        }
    }
    let mut reaction_fns = String::new();
    for (k, (header, body)) in bodies.iter().enumerate() {
        reaction_fns.push('\n');
        line(&mut reaction_fns, 1, header);
        line(&mut reaction_fns, 1, &format!("def rc_react_{}():", k + 1));
        reaction_fns.push_str(body);
        line(&mut reaction_fns, 1, "end");
    }
    if needs_safe_stop(uses, io) {
        safe_stop_helper(&mut out, bodies.len());
    }
    if uses.guarded {
        guarded_helper(&mut out);
    }
    if uses.wait_force {
        wait_force_helper(&mut out);
    }
    if uses.spindle {
        spindle_helper(&mut out, io, uses.reverse, uses.unfed);
        feed_helpers(&mut out, io, &uses.feeds);
    }
    if uses.cell_wait {
        cell_wait_helper(&mut out);
    }
    if uses.gripper && (io.input("open_sensor").is_some() || io.input("object_detected").is_some())
    {
        wait_input_helper(&mut out, io);
    }
    if uses.gripper {
        if let Some(activate) = io.urcap_fn("activate") {
            out.push('\n');
            line(
                &mut out,
                1,
                "# The gripper is activated once, before the first command (its URCap's rule).",
            );
            line(&mut out, 1, &format!("{activate}()"));
        }
    }

    for (task, fname) in plan.tasks.iter().zip(task_fns) {
        out.push('\n');
        line(&mut out, 1, &format!("# task {}", comment_text(&task.name)));
        line(&mut out, 1, &format!("def {fname}():"));
        let mut printer = TaskPrinter {
            out: &mut out,
            io,
            payload: Payload::new(plan.tool.as_ref()),
            tcp,
            grasp: None,
            withdrawal: [0.0, 0.0, -1.0],
            loops: 0,
            feeds: &uses.feeds,
        };
        let holds = crate::io::checks_hold(&task.ops);
        let ti = plan
            .tasks
            .iter()
            .position(|t| std::ptr::eq(t, task))
            .unwrap_or(0);
        let mut active = 0;
        let mut arms = crate::Arms::new();
        for (i, op) in task.ops.iter().enumerate() {
            // The second arm of a test starts with the payload at the test.
            arms.track(&op.kind, &mut printer.payload, |end, _| end.clone());
            let variant = op.reaction.map_or(0, |r| {
                let key = payload_call(&printer.payload, &tcp);
                variants
                    .iter()
                    .find(|v| v.0 == ti && v.1 == r && v.2 == key)
                    .map_or(0, |v| v.3)
            });
            if variant != active {
                printer.emit(&format!("global rc_reaction = {variant}"));
                active = variant;
            }
            printer.grasp = crate::io::close_grasps(&task.ops, i)
                .is_some()
                .then(|| op.source.clone());
            // Only a force wait reads it (looked up for every op, a long program's
            // printing was quadratic: each lookup scans back to the last guarded move).
            if matches!(op.kind, OpKind::WaitForce { .. }) {
                printer.withdrawal = crate::withdrawal_direction(&task.ops, i);
            }
            printer.op(op);
            if holds[i] {
                printer.held_check(&op.source);
            }
        }
        if active != 0 {
            printer.emit("global rc_reaction = 0");
        }
        if task.ops.is_empty() {
            line(&mut out, 2, "sync()");
        }
        line(&mut out, 1, "end");
        let start = out.rfind("\n  def ").map_or(0, |i| i + 1);
        let nested = crate::nest(&out[start..], "  ");
        out.truncate(start);
        out.push_str(&nested);
    }
    out.push_str(&reaction_fns);
    out.push('\n');
    match task_fns.get(main_idx) {
        Some(f) => line(&mut out, 1, &format!("{f}()")),
        None => line(&mut out, 1, "sync()"),
    }
    out
}

fn line(out: &mut String, depth: usize, text: &str) {
    for _ in 0..depth {
        out.push_str("  ");
    }
    out.push_str(text);
    out.push('\n');
}

/// Whether the program has a failure that ends in a safe stop: a handover that times out,
/// a gripper sensor that does not report, a missed grasp.
fn needs_safe_stop(uses: &Uses, io: &ToolIo) -> bool {
    uses.wait_force
        || uses.spindle
        || uses.reactions
        || uses.cell_wait
        || (uses.gripper
            && (io.input("open_sensor").is_some()
                || io.input("object_detected").is_some()
                || io.input("closed_sensor").is_some()
                || io.urcap_fn("object_detected").is_some()))
}

fn safe_stop_helper(out: &mut String, reactions: usize) {
    if reactions == 0 {
        out.push_str(
            "
  # Safe stop, the simulator's (docs/runtime.md): shows `message` and stops the program
  # where the robot is; a held part stays in the gripper. The controller cannot check a
  # path away from here against the cell, so the program does not move on its own.
  def rc_safe_stop(message):
    popup(message, title=\"robotc\", error=True)
    halt
  end
",
        );
        return;
    }
    out.push_str(
        "
  # Safe stop, the simulator's (docs/runtime.md): shows `message`, runs the failure
  # reaction of the step that failed (`rc_reaction`, 0 for none; the skill's `on failure`
  # lines, docs/language.md) and stops the program. A failure inside the reaction stops it
  # where the robot is: the reaction is cleared before it runs. Without a reaction the
  # robot stops where it is; a held part stays in the gripper.
  global rc_reaction = 0
  def rc_safe_stop(message):
    popup(message, title=\"robotc\", error=True)
    rc_run = rc_reaction
    global rc_reaction = 0
",
    );
    for k in 1..=reactions {
        let kw = if k == 1 { "if" } else { "elif" };
        let _ = writeln!(out, "    {kw} rc_run == {k}:\n      rc_react_{k}()");
    }
    out.push_str("    end\n    halt\n  end\n");
}

fn guarded_helper(out: &mut String) {
    let text = format!(
        "
  # Guarded linear move: runs movel to `target` (past the nominal contact) at `speed` (m/s)
  # and `accel` (m/s^2) in a thread, and stops at the first cycle at which the force along
  # the direction of travel `dir` (a unit vector in the base frame) changed by more than
  # `limit` (N) since the start: the sensor is zeroed first, while the robot stands still.
  # Reaching `target` without that is no contact, and the program goes on.
  global rc_guard_target = p[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  global rc_guard_speed = 0.0
  global rc_guard_accel = 0.0
  global rc_guard_moving = False
  thread rc_guard_motion():
    movel(rc_guard_target, a=rc_guard_accel, v=rc_guard_speed)
    global rc_guard_moving = False
  end
  def rc_guarded_movel(target, speed, accel, limit, dir):
    zero_ftsensor()
    global rc_guard_target = target
    global rc_guard_speed = speed
    global rc_guard_accel = accel
    global rc_guard_moving = True
    rc_motion = run rc_guard_motion()
    while rc_guard_moving:
      rc_f = get_tcp_force()
      if norm(rc_f[0] * dir[0] + rc_f[1] * dir[1] + rc_f[2] * dir[2]) > limit:
        kill rc_motion
        stopl({stop})
        global rc_guard_moving = False
      else:
        sync()
      end
    end
  end
",
        stop = num(CONTACT_STOP_DECELERATION),
    );
    out.push_str(&text);
}

fn wait_force_helper(out: &mut String) {
    out.push_str(
        "
  # Handover release: waits for a pull on the held object of at least `limit` (N) along
  # `dir`, the withdrawal direction (the guarded descent's direction of travel, a unit
  # vector in the base frame), measured against the force right after the contact stop:
  # a hand that only touches changes nothing, and a hand withdrawn only takes its press
  # away, which is not counted. The sensor is not zeroed, since the hand may still press.
  # A pull along `dir` already at the stop (the sensor was zeroed before the descent, so
  # that is the operator who grabbed early and stopped it) counts as it is.
  # After `timeout` (s) without a pull the program stops with `message`; the gripper stays
  # closed.
  def rc_wait_pull(dir, limit, timeout, message):
    rc_f = get_tcp_force()
    rc_base = rc_f[0] * dir[0] + rc_f[1] * dir[1] + rc_f[2] * dir[2]
    rc_press = 0.0
    rc_pull = 0.0
    if rc_base < 0.0:
      rc_press = -rc_base
    else:
      rc_pull = rc_base
    end
    rc_waited = 0.0
    while rc_pull < limit:
      if rc_waited >= timeout:
        rc_safe_stop(message)
      end
      sync()
      rc_waited = rc_waited + get_steptime()
      rc_f = get_tcp_force()
      rc_pull = rc_f[0] * dir[0] + rc_f[1] * dir[1] + rc_f[2] * dir[2] - rc_base - rc_press
    end
  end
",
    );
}

/// Why a cell signal cannot be addressed on the UR controller: the cell's own I/O is the
/// control box's standard digital I/O, 0 to 7.
fn cell_signal_problem(s: &robotc_sema::model::CellSignal) -> Option<String> {
    (s.index > 7).then(|| {
        format!(
            "the cell's `{}` is {}, beyond the control box's standard digital I/O (0..7)",
            s.name,
            s.declared()
        )
    })
}

fn cell_wait_helper(out: &mut String) {
    poll_helper(
        out,
        "Cell input: waits until standard digital input `n` is `want`, at most `timeout` (s);\n  # then the program stops with `message`.",
        "rc_wait_cell(n, want, timeout, message)",
        "get_standard_digital_in(n) != want",
    );
}

fn wait_input_helper(out: &mut String, io: &ToolIo) {
    poll_helper(
        out,
        "Gripper sensor: waits until digital input `n` is on, at most `timeout` (s); then the\n  # program stops with `message`.",
        "rc_wait_input(n, timeout, message)",
        &format!("not {}(n)", io.get_fn()),
    );
}

/// A helper that polls an input once per controller cycle while `waiting` holds, and stops
/// the program with its `message` once it has waited `timeout` (s).
fn poll_helper(out: &mut String, comment: &str, signature: &str, waiting: &str) {
    let _ = write!(
        out,
        "
  # {comment}
  def {signature}:
    rc_waited = 0.0
    while {waiting}:
      if rc_waited >= timeout:
        rc_safe_stop(message)
      end
      sync()
      rc_waited = rc_waited + get_steptime()
    end
  end
"
    );
}

/// `rc_comply`, and the tightening and loosening without a feed when `unfed`.
fn spindle_helper(out: &mut String, io: &ToolIo, reverse: bool, unfed: bool) {
    if io.output("start").is_none() || io.input("torque_reached").is_none() {
        return;
    }
    // The screwing compliance of every target (robotc_geometry::speeds): force mode in the
    // tool frame (type 2: the frame as given), compliant along its z axis only.
    let _ = write!(
        out,
        "
  # Screwing compliance: force mode in the tool frame, compliant along its z axis only,
  # pressing the bit into the screw with {press_c} N and following the screw along the
  # axis at up to {axial_c} m/s; across the axis and about every axis the TCP holds its
  # pose within {dev_c} m and {devr_c} rad. Every way out of a screwing ends it
  # (end_force_mode()) before anything else moves the arm.
  def rc_comply():
    force_mode(get_actual_tcp_pose(), [0, 0, 1, 0, 0, 0], [0.0, 0.0, {press}, 0.0, 0.0, 0.0], 2, [{dev}, {dev}, {axial}, {devr}, {devr}, {devr}])
  end
",
        press = num(speeds::SCREW_PRESS_N),
        press_c = short_num(speeds::SCREW_PRESS_N),
        axial_c = short_num(speeds::SCREW_AXIAL_SPEED_LIMIT),
        dev_c = short_num(speeds::SCREW_HOLD_DEVIATION_M),
        devr_c = short_num(speeds::SCREW_HOLD_DEVIATION_RAD),
        axial = num(speeds::SCREW_AXIAL_SPEED_LIMIT),
        dev = num(speeds::SCREW_HOLD_DEVIATION_M),
        devr = num(speeds::SCREW_HOLD_DEVIATION_RAD),
    );
    if !unfed {
        return;
    }
    tighten_routine(
        out,
        io,
        "Tightening: compliant along the tool axis (rc_comply), runs the tool's spindle forwards
  # until the tool reports the set torque on its input, at most `timeout` (s); then the
  # program stops with `message`. The torque sooner than `least` (s), before the screw
  # reached its seating, is a jam: the program stops with `jammed`. The tightening torque
  # is set on the tool itself.",
        false,
    );
    if reverse {
        loosen_routine(
            out,
            io,
            "Loosening: compliant along the tool axis (rc_comply), runs the tool's spindle backwards
  # for `duration` (s), the turn at the spindle speed. The tool reporting its set torque
  # meanwhile means the screw is stuck: the spindle stops and the program stops with
  # `message`.",
            false,
        );
    }
}

/// `rc_tighten` after `comment`, or with `fed` `rc_tighten_fed`: the same under the
/// compliance and the thread feed `feeder` the caller started, the feed killed wherever
/// the spindle stops. Nothing without the tool's start output and torque input.
fn tighten_routine(out: &mut String, io: &ToolIo, comment: &str, fed: bool) {
    let (Some(start), Some(done)) = (io.output("start"), io.input("torque_reached")) else {
        return;
    };
    let (set, get) = (io.set_fn(), io.get_fn());
    let (name, feeder, comply) = spindle_variant("rc_tighten", fed);
    let kill = |indent: &str| kill_feeder(indent, fed);
    let _ = write!(
        out,
        "
  # {comment}
  def {name}(least, timeout, message, jammed{feeder}):
{comply}    {set}({start}, True)
    rc_waited = 0.0
    while not {get}({done}):
      if rc_waited >= timeout:
        {set}({start}, False)
{k6}        end_force_mode()
        rc_safe_stop(message)
      end
      sync()
      rc_waited = rc_waited + get_steptime()
    end
    {set}({start}, False)
{k4}    end_force_mode()
    if rc_waited < least:
      rc_safe_stop(jammed)
    end
  end
",
        k6 = kill("        "),
        k4 = kill("    "),
    );
}

/// `rc_loosen` after `comment`, or with `fed` `rc_loosen_fed` (as [`tighten_routine`]).
/// Nothing without the tool's start and reverse outputs and torque input.
fn loosen_routine(out: &mut String, io: &ToolIo, comment: &str, fed: bool) {
    let (Some(start), Some(done), Some(rev)) = (
        io.output("start"),
        io.input("torque_reached"),
        io.output("reverse"),
    ) else {
        return;
    };
    let (set, get) = (io.set_fn(), io.get_fn());
    let (name, feeder, comply) = spindle_variant("rc_loosen", fed);
    let kill = |indent: &str| kill_feeder(indent, fed);
    let _ = write!(
        out,
        "
  # {comment}
  def {name}(duration, message{feeder}):
{comply}    {set}({rev}, True)
    {set}({start}, True)
    rc_waited = 0.0
    while rc_waited < duration:
      if {get}({done}):
        {set}({start}, False)
        {set}({rev}, False)
{k6}        end_force_mode()
        rc_safe_stop(message)
      end
      sync()
      rc_waited = rc_waited + get_steptime()
    end
    {set}({start}, False)
    {set}({rev}, False)
{k4}    end_force_mode()
  end
",
        k6 = kill("        "),
        k4 = kill("    "),
    );
}

/// A spindle routine's name, its feed parameter and its first line: the unfed one switches
/// the compliance on itself (`rc_comply()`), the fed one runs under the caller's.
fn spindle_variant(name: &str, fed: bool) -> (String, &'static str, &'static str) {
    if fed {
        (format!("{name}_fed"), ", feeder", "")
    } else {
        (name.to_string(), "", "    rc_comply()\n")
    }
}

/// The line that kills the feed's thread, at `indent`, in a fed routine.
fn kill_feeder(indent: &str, fed: bool) -> String {
    if fed {
        format!("{indent}kill feeder\n")
    } else {
        String::new()
    }
}

/// The thread feeds (docs/targets/urscript.md, "Screwing"): one thread per fed screwing,
/// a `movel` along the tool's z axis by the feed at the feed's speed over the turn at the
/// spindle speed, which runs under the screwing's force mode (UR: the program still moves
/// the arm along a compliant axis, the force control keeps the press); and the tightening
/// and loosening that kill it wherever the spindle stops.
fn feed_helpers(out: &mut String, io: &ToolIo, feeds: &[(f64, f64)]) {
    if feeds.is_empty() {
        return;
    }
    for (i, (feed, angle)) in feeds.iter().enumerate() {
        let turn = angle.abs() / speeds::SPINDLE_SPEED;
        let _ = write!(
            out,
            "
  # Thread feed {n}: the TCP {mm} mm along the tool axis in the turn's {turn_c} s.
  thread rc_feed_{n}():
    movel(pose_trans(get_actual_tcp_pose(), p[0, 0, {feed}, 0, 0, 0]), a={a}, v={v})
  end
",
            n = i + 1,
            mm = short_num(feed * 1000.0),
            turn_c = short_num(turn),
            feed = num(*feed),
            a = num(speeds::DEFAULT_LINEAR_ACCEL),
            v = num(feed.abs() / turn),
        );
    }
    if feeds.iter().any(|(_, a)| *a >= 0.0) {
        tighten_routine(
            out,
            io,
            "Tightening with a thread feed: rc_tighten, under the compliance the caller switched on
  # with the feed's thread `feeder` running; the feed stops (kill) wherever the spindle
  # stops.",
            true,
        );
    }
    if feeds.iter().any(|(_, a)| *a < 0.0) {
        loosen_routine(
            out,
            io,
            "Loosening with a thread feed: rc_loosen, under the compliance the caller switched on
  # with the feed's thread `feeder` running; the feed stops (kill) wherever the spindle
  # stops.",
            true,
        );
    }
}

struct TaskPrinter<'a> {
    out: &'a mut String,
    io: &'a ToolIo,
    /// The source line of the op being printed when it is a close that grasps.
    grasp: Option<String>,
    payload: Payload,
    tcp: Pose,
    /// The withdrawal direction of a force wait at the op being printed
    /// ([`crate::withdrawal_direction`]).
    withdrawal: [f64; 3],
    /// How deep the bounded `while` loops around the op are (each level its counter).
    loops: usize,
    /// The thread feeds of the program ([`feed_helpers`]): the Nth is `rc_feed_N`.
    feeds: &'a [(f64, f64)],
}

impl TaskPrinter<'_> {
    fn emit(&mut self, text: &str) {
        line(self.out, 2, text);
    }

    fn op(&mut self, op: &crate::Op) {
        if matches!(op.kind, OpKind::Else | OpKind::EndIf | OpKind::EndWhile) {
            if matches!(op.kind, OpKind::EndWhile) {
                self.loops = self.loops.saturating_sub(1);
            }
            self.emit(match op.kind {
                OpKind::Else => "\u{2}else:",
                _ => "\u{3}end",
            });
            return;
        }
        let skill = if op.skill.is_empty() {
            String::new()
        } else {
            format!(" [{}]", comment_text(&op.skill))
        };
        self.emit(&format!(
            "# {}{}  ({})",
            comment_text(&op.describe),
            skill,
            comment_text(&op.source)
        ));
        match &op.kind {
            OpKind::MoveJoint {
                joints_rad, speed, ..
            } => {
                // `v` and `a` of movej are the leading joint's: the simulator's profile.
                self.emit(&format!(
                    "movej({}, a={}, v={})",
                    joint_literal(joints_rad),
                    num(speed.profile.accel_rad_s2),
                    num(speed.profile.velocity_rad_s)
                ));
            }
            OpKind::MoveLinear {
                tcp_in_base, speed, ..
            } => {
                self.emit(&format!(
                    "movel({}, a={}, v={})",
                    pose_literal(tcp_in_base),
                    num(speed.accel_m_s2),
                    num(speed.speed_m_s)
                ));
            }
            OpKind::GuardedMove {
                tcp_in_base,
                force_n,
                speed,
                commanded_in_base,
                direction: dir,
                ..
            } => {
                self.emit(&format!(
                    "# to {} mm past the nominal contact {}",
                    short_num(robotc_geometry::contact::GUARD_OVERSHOOT_M * 1000.0),
                    pose_literal(tcp_in_base)
                ));
                self.emit(&format!(
                    "rc_guarded_movel({}, {}, {}, {}, [{}, {}, {}])",
                    pose_literal(commanded_in_base),
                    num(speed.speed_m_s),
                    num(speed.accel_m_s2),
                    num(*force_n),
                    num(dir[0]),
                    num(dir[1]),
                    num(dir[2])
                ));
            }
            OpKind::WaitForce { force_n, timeout_s } => {
                let msg = format!(
                    "robotc: no pull above {} N within {} s at {}; the object was not released",
                    short_num(*force_n),
                    short_num(*timeout_s),
                    op.source
                );
                let dir = self.withdrawal;
                self.emit(&format!(
                    "rc_wait_pull([{}, {}, {}], {}, {}, {})",
                    num(dir[0]),
                    num(dir[1]),
                    num(dir[2]),
                    num(*force_n),
                    num(*timeout_s),
                    string_literal(&msg)
                ));
            }
            OpKind::Rotate {
                angle_rad,
                torque_nm,
                feed_m,
            } => {
                // The screwing rule of every target (robotc_geometry::speeds).
                self.emit(&format!(
                    "# the tool's torque setting must be {} Nm",
                    short_num(*torque_nm)
                ));
                // The thread feed: its thread runs under the force mode, started before
                // the spindle, killed when the spindle stops.
                let fed = feed_m.map(|f| {
                    let n = self
                        .feeds
                        .iter()
                        .position(|x| *x == (f, *angle_rad))
                        .map_or(0, |i| i + 1);
                    self.emit(&format!(
                        "# the thread feeds the TCP {} mm along the tool axis in the turn (rc_feed_{n})",
                        short_num(f * 1000.0),
                    ));
                    self.emit("rc_comply()");
                    self.emit(&format!("rc_feeder = run rc_feed_{n}()"));
                });
                let (suffix, feeder) = match fed {
                    Some(()) => ("_fed", ", rc_feeder"),
                    None => ("", ""),
                };
                if *angle_rad < 0.0 {
                    let msg = format!(
                        "robotc: the loosening at {} met the torque setting: the screw is stuck",
                        op.source
                    );
                    self.emit(&format!(
                        "rc_loosen{suffix}({}, {}{feeder})",
                        num(speeds::loosen_s(*angle_rad)),
                        string_literal(&msg)
                    ));
                } else {
                    let msg = format!(
                        "robotc: the screwing at {} did not reach its torque in time",
                        op.source
                    );
                    let jam = format!(
                        "robotc: the screwing at {} reached its torque before the screw seated: it jammed",
                        op.source
                    );
                    self.emit(&format!(
                        "rc_tighten{suffix}({}, {}, {}, {}{feeder})",
                        num(speeds::tighten_min_s(*angle_rad)),
                        num(speeds::tighten_timeout_s(*angle_rad)),
                        string_literal(&msg),
                        string_literal(&jam)
                    ));
                }
            }
            OpKind::GripperOpen => self.gripper(false, None),
            OpKind::GripperClose => {
                let grasp = self.grasp.take();
                self.gripper(true, grasp.as_deref())
            }
            OpKind::Attach {
                object,
                mass_kg,
                load,
            } => {
                self.payload
                    .attached
                    .push((object.clone(), *mass_kg, load.clone()));
                let call = payload_call(&self.payload, &self.tcp);
                self.emit(&call);
            }
            OpKind::Detach { object } => {
                if let Some(i) = self
                    .payload
                    .attached
                    .iter()
                    .position(|(o, _, _)| o == object)
                {
                    self.payload.attached.remove(i);
                }
                let call = payload_call(&self.payload, &self.tcp);
                self.emit(&call);
            }
            OpKind::Wait { duration_s } => self.emit(&format!("sleep({})", num(*duration_s))),
            OpKind::WhileInput { signal, on, max } => {
                self.loops += 1;
                let c = format!("rc_iteration{}", self.loops);
                self.emit(&format!("{c} = 0"));
                self.emit(&format!(
                    "{}while {}get_standard_digital_in({}) and {c} < {max}:",
                    crate::NEST_OPEN,
                    if *on { "" } else { "not " },
                    signal.index
                ));
                self.emit(&format!("{c} = {c} + 1"));
            }
            OpKind::EndWhile => {}
            OpKind::IfInput { signal, on, .. } => self.emit(&format!(
                "{}if {}get_standard_digital_in({}):",
                crate::NEST_OPEN,
                if *on { "" } else { "not " },
                signal.index
            )),
            // Written above, without a comment.
            OpKind::Else | OpKind::EndIf => {}
            OpKind::CellOutput { signal, on } => self.emit(&format!(
                "set_standard_digital_out({}, {})",
                signal.index,
                if *on { "True" } else { "False" }
            )),
            OpKind::CellPulse { signal, duration_s } => {
                self.emit(&format!("set_standard_digital_out({}, True)", signal.index));
                self.emit(&format!("sleep({})", num(*duration_s)));
                self.emit(&format!(
                    "set_standard_digital_out({}, False)",
                    signal.index
                ));
            }
            OpKind::CellWait {
                signal,
                on,
                timeout_s,
            } => {
                let want = if *on { "True" } else { "False" };
                match timeout_s {
                    Some(t) => {
                        let msg = format!(
                            "robotc: input timeout: {} was not {} within {} s at {}",
                            signal.name,
                            if *on { "on" } else { "off" },
                            short_num(*t),
                            op.source
                        );
                        self.emit(&format!(
                            "rc_wait_cell({}, {want}, {}, {})",
                            signal.index,
                            num(*t),
                            string_literal(&msg)
                        ));
                    }
                    None => {
                        self.emit(&format!(
                            "while {}get_standard_digital_in({}):",
                            if *on { "not " } else { "" },
                            signal.index
                        ));
                        line(self.out, 3, "sync()");
                        self.emit("end");
                    }
                }
            }
        }
    }

    /// The body of a failure reaction's function `rc_react_K`: its motions in order from where
    /// the robot is (the simulator's `react`), with the payload of what is held when the
    /// step it answers starts from `self.payload`. A retract backs off along the tool axis
    /// from the actual TCP pose. Gripper and grasp checks are those of the same motions
    /// in a task; a failure among them stops the program (the safe stop has cleared the
    /// reaction).
    fn reaction(&mut self, r: &crate::ReactionPlan, source: &str) {
        for (m, describe) in &r.motions {
            if let Some(op) = r.op(m, describe, source) {
                self.op(&op);
            } else if let ReactionMotion::Retract { distance_m, speed } = m {
                self.emit(&format!(
                    "# {} [{}]  ({})",
                    comment_text(describe),
                    comment_text(&r.skill),
                    comment_text(source)
                ));
                self.emit(&format!(
                    "movel(pose_trans(get_actual_tcp_pose(), p[0, 0, {}, 0, 0, 0]), a={}, v={})",
                    num(-distance_m),
                    num(speed.accel_m_s2),
                    num(speed.speed_m_s)
                ));
            }
        }
    }

    /// After a move while a part is held (docs/targets/io.md): the grasp sensor must
    /// still see it, else the program stops as a lost grasp with the step's source line.
    /// Without a grasp sensor nothing can be checked.
    fn held_check(&mut self, at: &str) {
        let lost = string_literal(&format!(
            "robotc: lost grasp: the part is no longer in the jaws after the move at {at}"
        ));
        let get = self.io.get_fn();
        let test = if let Some(f) = self.io.urcap_fn("object_detected") {
            format!("not {f}()")
        } else if let Some(n) = self.io.input("object_detected") {
            format!("not {get}({n})")
        } else if let Some(n) = self.io.input("closed_sensor") {
            format!("{get}({n})")
        } else {
            return;
        };
        self.emit(&format!("if {test}:"));
        self.emit(&format!("  rc_safe_stop({lost})"));
        self.emit("end");
    }

    /// A gripper command and what follows it (docs/targets/io.md): the jaws driven, then
    /// an open waits for `open_sensor` within the gripper timeout; a grasp (`grasp`: the
    /// close's source line) checks `object_detected` (the URCap's, or the input within the
    /// timeout) or, after the settle time, `closed_sensor`, and stops the program as a
    /// missed grasp.
    fn gripper(&mut self, close: bool, grasp: Option<&str>) {
        let settle = format!("sleep({})", num(GRIPPER_SETTLE_S));
        let missed = |at: &str| {
            string_literal(&format!(
                "robotc: missed grasp: nothing in the jaws after the close at {at}"
            ))
        };
        match &self.io.gripper {
            Some(Gripper::Urcap { open, close: c }) => {
                let f = if close { c } else { open };
                self.emit(&format!("{f}()"));
                if let (Some(at), Some(detected)) = (grasp, self.io.urcap_fn("object_detected")) {
                    let detected = detected.to_string();
                    self.emit(&format!("if not {detected}():"));
                    self.emit(&format!("  rc_safe_stop({})", missed(at)));
                    self.emit("end");
                }
                return;
            }
            Some(Gripper::Double { open, close: c }) => {
                let set = self.io.set_fn();
                let (off, on) = if close { (open, c) } else { (c, open) };
                self.emit(&format!("{set}({off}, False)"));
                self.emit(&format!("{set}({on}, True)"));
            }
            Some(Gripper::Single { grip }) => {
                let set = self.io.set_fn();
                let b = if close { "True" } else { "False" };
                self.emit(&format!("{set}({grip}, {b})"));
            }
            // Excluded by the capability check in `generate`.
            None => return,
        }
        let get = self.io.get_fn();
        let timeout = num(GRIPPER_TIMEOUT_S);
        match (close, grasp) {
            (false, _) => match self.io.input("open_sensor") {
                Some(n) => self.emit(&format!(
                    "rc_wait_input({n}, {timeout}, {})",
                    string_literal("robotc: the gripper did not open")
                )),
                None => self.emit(&settle),
            },
            (true, Some(at)) => {
                if let Some(n) = self.io.input("object_detected") {
                    self.emit(&format!("rc_wait_input({n}, {timeout}, {})", missed(at)));
                } else if let Some(n) = self.io.input("closed_sensor") {
                    self.emit(&settle);
                    self.emit(&format!("if {get}({n}):"));
                    self.emit(&format!("  rc_safe_stop({})", missed(at)));
                    self.emit("end");
                } else {
                    self.emit(&settle);
                }
            }
            (true, None) => self.emit(&settle),
        }
    }
}

/// `set_target_payload` for the tool and the held objects, with `tcp` the TCP in the
/// flange frame ([`Payload::combined`]). The inertia is given as the tensor's elements
/// `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`, origin at the combined centre of gravity, axes along
/// the flange's.
fn payload_call(payload: &Payload, tcp: &Pose) -> String {
    let (m, cog, inertia) = payload.combined(tcp);
    format!(
        "set_target_payload({}, [{}, {}, {}], [{}, {}, {}, {}, {}, {}])",
        num(m),
        num(cog[0]),
        num(cog[1]),
        num(cog[2]),
        inertia_num(inertia[(0, 0)]),
        inertia_num(inertia[(1, 1)]),
        inertia_num(inertia[(2, 2)]),
        inertia_num(inertia[(0, 1)]),
        inertia_num(inertia[(0, 2)]),
        inertia_num(inertia[(1, 2)])
    )
}

#[derive(Copy, Clone, Debug, PartialEq)]
enum Bank {
    /// The tool connector: digital outputs and inputs 0 and 1.
    Tool,
    /// The control box's standard digital I/O 0..7.
    Standard,
}

enum Gripper {
    Urcap {
        open: String,
        close: String,
    },
    /// Two outputs, one per direction.
    Double {
        open: u32,
        close: u32,
    },
    /// One output: on closes, off opens.
    Single {
        grip: u32,
    },
}

/// The tool's I/O as URScript reaches it.
struct ToolIo {
    outputs: Vec<(String, u32)>,
    inputs: Vec<(String, u32)>,
    bank: Option<Bank>,
    urcap: Option<&'static str>,
    gripper: Option<Gripper>,
    /// Why the numbered signals cannot be reached, if they cannot.
    bank_problem: Option<String>,
    /// The URCap functions by role (`activate`, `object_detected`, …).
    urcap_fns: Vec<(String, String)>,
}

impl ToolIo {
    /// The tool's signals as URScript reaches them (the one I/O model, [`crate::io`]).
    fn of(tool: Option<&ToolData>) -> ToolIo {
        let mut io = ToolIo {
            outputs: Vec::new(),
            inputs: Vec::new(),
            bank: None,
            urcap: None,
            gripper: None,
            bank_problem: None,
            urcap_fns: Vec::new(),
        };
        let Some(tool) = tool else {
            return io;
        };
        let (resolved, problems) = crate::io::resolve(tool, Target::UrScript);
        if let Some(p) = problems.first() {
            io.bank_problem = Some(p.message.clone());
            return io;
        }
        for s in &resolved.signals {
            let role = s.role.name().to_string();
            match &s.address {
                crate::io::Address::Ur { bank, index } => {
                    io.bank = Some(match bank {
                        crate::io::UrBank::Tool => Bank::Tool,
                        crate::io::UrBank::Standard => Bank::Standard,
                    });
                    match s.role.direction() {
                        crate::io::Direction::Output => io.outputs.push((role, *index)),
                        crate::io::Direction::Input => io.inputs.push((role, *index)),
                    }
                }
                crate::io::Address::UrCap { function } => {
                    io.urcap = crate::io::urcap_of(&tool.model);
                    io.urcap_fns.push((role, function.clone()));
                }
                _ => {}
            }
        }
        io.gripper = match resolved.jaws() {
            Some(crate::io::Jaws::UrCap { close, open, .. }) => {
                let f = |r: &crate::io::Resolved| match &r.address {
                    crate::io::Address::UrCap { function } => function.clone(),
                    _ => String::new(),
                };
                Some(Gripper::Urcap {
                    open: f(&open),
                    close: f(&close),
                })
            }
            Some(crate::io::Jaws::Double { .. }) => match (io.output("open"), io.output("close")) {
                (Some(open), Some(close)) => Some(Gripper::Double { open, close }),
                _ => None,
            },
            Some(crate::io::Jaws::Single { .. }) => {
                io.output("grip").map(|grip| Gripper::Single { grip })
            }
            None => None,
        };
        io
    }

    /// The URCap function serving `role`, if the tool is driven by one.
    fn urcap_fn(&self, role: &str) -> Option<&str> {
        self.urcap_fns
            .iter()
            .find(|(r, _)| r == role)
            .map(|(_, f)| f.as_str())
    }

    fn output(&self, role: &str) -> Option<u32> {
        self.outputs
            .iter()
            .find(|(r, _)| r == role)
            .map(|(_, n)| *n)
    }

    fn input(&self, role: &str) -> Option<u32> {
        self.inputs.iter().find(|(r, _)| r == role).map(|(_, n)| *n)
    }

    fn set_fn(&self) -> &'static str {
        match self.bank {
            Some(Bank::Standard) => "set_standard_digital_out",
            _ => "set_tool_digital_out",
        }
    }

    fn get_fn(&self) -> &'static str {
        match self.bank {
            Some(Bank::Standard) => "get_standard_digital_in",
            _ => "get_tool_digital_in",
        }
    }

    fn gripper_problem(&self) -> Option<String> {
        if self.gripper.is_some() {
            return None;
        }
        if let Some(p) = &self.bank_problem {
            return Some(p.clone());
        }
        Some(
            "the tool has no gripper signals URScript can drive: give it numbered digital \
             outputs (`signal close: do 0`, `signal open: do 1`, or one `signal grip: do N`) \
             or use a tool with a URCap (robotiq_hand_e)"
                .to_string(),
        )
    }

    fn spindle_problem(&self, reverse: bool) -> Option<String> {
        if let Some(p) = &self.bank_problem {
            return Some(p.clone());
        }
        let mut missing = Vec::new();
        if self.output("start").is_none() {
            missing.push("a `start` digital output");
        }
        if reverse && self.output("reverse").is_none() {
            missing.push("a `reverse` digital output (for a negative angle)");
        }
        if self.input("torque_reached").is_none() {
            missing.push("a `torque_reached` digital input");
        }
        if missing.is_empty() {
            None
        } else {
            Some(format!(
                "turning the tool needs a spindle driven by digital I/O, and the tool lacks {}",
                missing.join(", ")
            ))
        }
    }
}

/// True if `name` is a URScript keyword or built-in function (case-insensitive).
pub fn is_reserved(name: &str) -> bool {
    KEYWORDS
        .iter()
        .chain(BUILTIN_FUNCTIONS)
        .any(|k| k.eq_ignore_ascii_case(name))
}

/// Identifiers derived from user names: `[A-Za-z_][A-Za-z0-9_]*`, never a keyword or a
/// built-in function, never starting with the backend's own `rc_` (such a name gets `t_`
/// in front, as does one starting with a digit), and unique in the program.
#[derive(Default)]
pub struct Names {
    taken: BTreeSet<String>,
}

impl Names {
    pub fn fresh(&mut self, user: &str) -> String {
        let mut base: String = user
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        if base.is_empty()
            || base.starts_with(|c: char| c.is_ascii_digit())
            || base.to_ascii_lowercase().starts_with(OWN_PREFIX)
        {
            base.insert_str(0, "t_");
        }
        if is_reserved(&base) {
            base.push_str("_task");
        }
        let mut name = base.clone();
        let mut k = 2;
        while self.taken.contains(&name.to_ascii_lowercase()) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.taken.insert(name.to_ascii_lowercase());
        name
    }
}

/// User text for a `#` comment: one line of printable ASCII (a comment ends at the line
/// break, so CR, LF and every other control character become a space; other non-ASCII
/// characters become `?`, since not every controller reads UTF-8).
pub fn comment_text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            ' '..='~' => c,
            c if c.is_control() || c == '\u{2028}' || c == '\u{2029}' => ' ',
            _ => '?',
        })
        .collect()
}

/// User text as a URScript string literal, quotes included. The script manual documents
/// no escape sequences, so rather than escaping, a `"` becomes `'` and a `\` becomes `/`;
/// control characters become spaces and non-ASCII `?`. No user text can end the literal.
pub fn string_literal(s: &str) -> String {
    let body: String = comment_text(s)
        .chars()
        .map(|c| match c {
            '"' => '\'',
            '\\' => '/',
            c => c,
        })
        .collect();
    format!("\"{body}\"")
}

/// A number with six decimals, never `-0.000000`.
pub fn num(v: f64) -> String {
    num_places(v, 6)
}

/// Moments of inertia in kg·m²: nine decimals (a 60 g, 40 mm block has 1.6e-5).
fn inertia_num(v: f64) -> String {
    num_places(v, 9)
}

/// A number with `places` decimals, never negative zero.
fn num_places(v: f64, places: usize) -> String {
    debug_assert!(
        v.is_finite(),
        "non-finite number reached the URScript printer"
    );
    let s = format!("{v:.places$}");
    if s.trim_start_matches('-')
        .bytes()
        .all(|b| b == b'0' || b == b'.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// A number for a message: as short as it can be without losing what the user wrote.
fn short_num(v: f64) -> String {
    let s = num(v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// `[q1, …, q6]` in radians.
pub fn joint_literal(q: &[f64]) -> String {
    let parts: Vec<String> = q.iter().map(|v| num(*v)).collect();
    format!("[{}]", parts.join(", "))
}

/// Within this of a half turn (rad), `±axis·angle` are the same rotation to far below the
/// printed resolution (1e-6), so the sign is chosen by convention rather than by rounding.
const NEAR_HALF_TURN: f64 = 1e-9;

/// The rotation vector URScript gets: [`pose::rotation_vector`], and within
/// [`NEAR_HALF_TURN`] of 180° the sign whose first clearly non-zero axis component is
/// positive. (The pose module decides the sign only at an exact half turn; a quaternion
/// a hair past it, from rounding elsewhere, would otherwise print `-π` where a hair before
/// it prints `+π`.)
pub fn rotation_vector(q: &nalgebra::UnitQuaternion<f64>) -> [f64; 3] {
    let rv = pose::rotation_vector(q);
    let angle = (rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2]).sqrt();
    if std::f64::consts::PI - angle < NEAR_HALF_TURN {
        let first = rv
            .iter()
            .map(|c| c / angle)
            .find(|c| c.abs() > NEAR_HALF_TURN)
            .unwrap_or(1.0);
        if first < 0.0 {
            return rv.map(|c| -c);
        }
    }
    rv
}

/// `p[x, y, z, rx, ry, rz]`: metres and a rotation vector with the angle in `[0, π]`
/// (at exactly a half turn, the sign whose first non-zero component is positive).
pub fn pose_literal(p: &Pose) -> String {
    let t = p.translation.vector;
    let rv = rotation_vector(&p.rotation);
    format!(
        "p[{}, {}, {}, {}, {}, {}]",
        num(t.x),
        num(t.y),
        num(t.z),
        num(rv[0]),
        num(rv[1]),
        num(rv[2])
    )
}
