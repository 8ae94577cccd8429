//! What the cell's tool and robot can do. Every motion primitive must be one the tool and
//! the robot can make (`rotate` needs a spindle, force-guarded moves and force waits need
//! force sensing): facts of the models, not of the path, checked on every step of every
//! task before the geometric walk, so every offending step is reported. The jaws must
//! open wide enough and close far enough for every object the task picks, and their grip
//! must hold its weight ([`hold_problems`]): checked by the walk at each `attach`, with the
//! grasp the robot actually moved to, so an `any` choice that cannot be held is passed
//! over for the next candidate like one that cannot be reached.

use nalgebra::Vector3;
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_geometry::pose;
use robotc_geometry::RobotModel;
use robotc_sema::ir::{Motion, Step, Target, TaskIr};
use robotc_sema::model::{Grasp, Object, Program, Robot};

/// Standard gravity (m/s²): an object's weight is its mass times this.
pub const GRAVITY_M_S2: f64 = 9.806_65;

/// Jaw contacts of a parallel gripper: the grip holds by friction on both jaws.
const JAW_CONTACTS: f64 = 2.0;

/// Widths within this of the stroke's ends count as inside (rounding of mm figures).
const WIDTH_TOLERANCE_M: f64 = 1e-6;

/// Every step of `task` that asks the tool or the robot for what it cannot do, one
/// diagnostic per step and kind, at the user's statement.
pub fn check_task(
    p: &Program,
    model: &RobotModel,
    robot: &Robot,
    task: &TaskIr,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for step in &task.steps {
        check_step(p, model, robot, step, &mut out);
    }
    out
}

fn check_step(
    p: &Program,
    model: &RobotModel,
    robot: &Robot,
    step: &Step,
    out: &mut Vec<Diagnostic>,
) {
    let tool_name = match &robot.tool {
        Some(t) => format!("`{}` ({})", t.name, t.model),
        None => format!("of robot `{}` (none)", robot.name),
    };
    let here = |d: Diagnostic, node: &robotc_sema::ir::MotionNode| {
        d.with_primary_message(format!("this `{}` asks for it", step.skill))
            .with_note(format!(
                "while `{}` of `{}`",
                robotc_sema::print::motion(p, &node.motion),
                node.skill
            ))
    };
    let (mut spindle_said, mut force_said, mut setting_said) = (false, false, false);
    for node in step.motions.iter() {
        // A move's speed and acceleration (literal or a skill's parameter) are positive:
        // a controller rejects zero or less, or would run at its default instead.
        let settings = match &node.motion {
            Motion::MoveJoint {
                speed_m_s,
                accel_m_s2,
                ..
            }
            | Motion::MoveLinear {
                speed_m_s,
                accel_m_s2,
                ..
            }
            | Motion::GuardedMove {
                speed_m_s,
                accel_m_s2,
                ..
            } => [("speed", *speed_m_s), ("acceleration", *accel_m_s2)],
            _ => [("speed", None), ("acceleration", None)],
        };
        for (what, v) in settings {
            if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
                if setting_said {
                    continue;
                }
                setting_said = true;
                let d = Diagnostic::error(
                    codes::OUT_OF_RANGE,
                    format!(
                        "the {what} of `{}` must be positive",
                        robotc_sema::print::motion(p, &node.motion)
                    ),
                    step.span,
                )
                .with_help(format!(
                    "give a positive {what}, or leave it out for the robot's default"
                ));
                out.push(here(d, node));
            }
        }
        match &node.motion {
            Motion::Rotate { .. }
                if !spindle_said && !robot.tool.as_ref().is_some_and(|t| t.spindle) =>
            {
                spindle_said = true;
                let d = Diagnostic::error(
                        codes::NO_SPINDLE,
                        format!(
                            "`{}` needs a spindle, and the tool {tool_name} has none",
                            robotc_sema::print::motion(p, &node.motion)
                        ),
                        step.span,
                    )
                    .with_help(
                        "use a screwdriver or nutrunner tool (e.g. `iiwa_screwdriver`), or say `spindle` in a custom tool that has one",
                    );
                out.push(here(d, node));
            }
            Motion::GuardedMove { .. } | Motion::WaitForce { .. }
                if !force_said && model.info.force_sensing.is_none() =>
            {
                force_said = true;
                let d = Diagnostic::error(
                        codes::NO_FORCE_SENSING,
                        format!(
                            "`{}` needs force sensing, and the {} has none",
                            robotc_sema::print::motion(p, &node.motion),
                            model.info.display_name
                        ),
                        step.span,
                    )
                    .with_help(
                        "run the cell on a robot that senses forces (`--robot ur5e` or `--robot kuka_iiwa14`), or use a skill without force-guarded moves",
                    );
                out.push(here(d, node));
            }
            _ => {}
        }
    }
}

/// The object and grasp name a target moves to, directly or above it.
pub fn grasp_target(t: &Target) -> Option<(usize, &str)> {
    match t {
        Target::Grasp { object, grasp } => Some((*object, grasp.as_str())),
        Target::Above { target, .. } => grasp_target(target),
        _ => None,
    }
}

/// A reason the tool cannot hold an object: code, message, help and notes.
pub struct HoldProblem {
    pub code: robotc_diagnostics::Code,
    pub message: String,
    pub help: String,
    pub notes: Vec<String>,
}

/// Why the cell's tool cannot take object `o` held by grasp `g` (its pose relative to the
/// TCP: `object_in_tcp`) and hold its weight, if it cannot: the width problem first.
pub fn hold_problems(
    p: &Program,
    robot: &Robot,
    o: usize,
    g: Option<&Grasp>,
    object_in_tcp: &pose::Pose,
) -> Vec<HoldProblem> {
    let obj = &p.objects[o];
    let mut out = Vec::new();
    let Some(tool) = &robot.tool else {
        out.push(HoldProblem {
            code: codes::GRASP_OUTSIDE_STROKE,
            message: format!(
                "robot `{}` has no tool to hold `{}` with",
                robot.name, obj.name
            ),
            help: "give the robot a gripper: `tool hand: robotiq_hand_e`".into(),
            notes: Vec::new(),
        });
        return out;
    };
    let tool_name = format!("`{}` ({})", tool.name, tool.model);
    // The jaws close along the TCP's y axis; in the object's frame:
    let axis = object_in_tcp.rotation.inverse() * Vector3::y();
    let width = grasp_width(obj, g, &axis);
    let grasp_name = g.map(|g| g.name.as_str()).unwrap_or("(the object frame)");
    match tool.stroke {
        None => out.push(HoldProblem {
            code: codes::GRASP_OUTSIDE_STROKE,
            message: format!(
                "the tool {tool_name} declares no jaw stroke, so it cannot be shown to hold `{}` ({} wide at grasp `{grasp_name}`)",
                obj.name,
                mm(width)
            ),
            help: "declare the range of its jaws in the tool: `stroke [0, 40] mm`".into(),
            notes: Vec::new(),
        }),
        Some([lo, hi]) if width < lo - WIDTH_TOLERANCE_M || width > hi + WIDTH_TOLERANCE_M => {
            let (how, by) = if width > hi {
                ("wider than", width - hi)
            } else {
                ("narrower than", lo - width)
            };
            out.push(HoldProblem {
                code: codes::GRASP_OUTSIDE_STROKE,
                message: format!(
                    "`{}` is {} wide at grasp `{grasp_name}`, {how} the stroke of {tool_name} ({}–{}) by {}",
                    obj.name,
                    mm(width),
                    trim(lo * 1000.0, 1),
                    mm(hi),
                    mm(by)
                ),
                help: if width > hi {
                    "grasp the object across a narrower side (a grasp with another `rot`), or use a gripper with a longer stroke".into()
                } else {
                    "use a gripper whose jaws close further, or grasp the object across a wider side".into()
                },
                notes: vec![format!(
                    "the jaws close along the tool's y axis; the width is {}",
                    if g.and_then(|g| g.width).is_some() {
                        "the grasp's `width`"
                    } else {
                        "the object's shape measured along it"
                    }
                )],
            });
        }
        Some(_) => {}
    }
    let weight = obj.mass() * GRAVITY_M_S2;
    match tool.grip_force {
        None if weight > 0.0 => out.push(HoldProblem {
            code: codes::GRIP_TOO_WEAK,
            message: format!(
                "the tool {tool_name} declares no grip force, so it cannot be shown to hold `{}` ({} N)",
                obj.name,
                newtons(weight)
            ),
            help: "declare the force its jaws press with in the tool: `grip 140 N`".into(),
            notes: Vec::new(),
        }),
        Some(f) => {
            let holds = JAW_CONTACTS * tool.friction * f;
            if holds < weight {
                let need_mu = weight / (JAW_CONTACTS * f);
                out.push(HoldProblem {
                    code: codes::GRIP_TOO_WEAK,
                    message: format!(
                        "`{}` weighs {} N ({} kg), and the grip of {tool_name} holds {} N: {} N short",
                        obj.name,
                        newtons(weight),
                        trim(obj.mass(), 3),
                        newtons(holds),
                        newtons(weight - holds)
                    ),
                    help: format!(
                        "use a stronger gripper (a grip of at least {} N at friction {}), jaw pads of friction {} or more (`friction` in the tool), or a lighter part",
                        newtons(weight / (JAW_CONTACTS * tool.friction)),
                        trim(tool.friction, 2),
                        trim((need_mu * 100.0).ceil() / 100.0, 2)
                    ),
                    notes: vec![format!(
                        "the jaws hold by friction: 2 jaws × friction {} × grip {} N = {} N",
                        trim(tool.friction, 2),
                        trim(f, 1),
                        newtons(holds)
                    )],
                });
            }
        }
        None => {}
    }
    out
}

/// How wide the jaws must open for `obj` held by `g`: the grasp's declared `width`, else
/// the object's width along the jaws' closing axis `axis` (in the object's frame).
pub fn grasp_width(obj: &Object, g: Option<&Grasp>, axis: &Vector3<f64>) -> f64 {
    if let Some(w) = g.and_then(|g| g.width) {
        return w;
    }
    match robotc_cell::poses::shape_of(obj) {
        Some((prim, centre)) => prim.width_along(&(centre.rotation.inverse() * axis)),
        None => 0.0,
    }
}

fn mm(m: f64) -> String {
    format!("{} mm", trim(m * 1000.0, 1))
}

fn newtons(n: f64) -> String {
    trim(n, 1)
}

/// A number with at most `digits` decimals, trailing zeros dropped.
fn trim(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
