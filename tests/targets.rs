//! The emitted program does what was verified: every example is built for every target it
//! builds for, the emitted text is run by that target's interpreter (tests/targets/, its
//! own parser, nothing shared with the backends) on the simulator's controller, and the
//! run is compared with `robotc run` of the source — fault-free and with each fault kind
//! the runtime knows: the same outcome, the same motion end poses (0.01 mm, 0.01°), the
//! same gripper, contact and payload events in the same order, the same final world, and
//! the cycle time within 5 %. Combinations that differ today are listed in
//! [`KNOWN_DIVERGENT`] with what differs; the list is checked both ways.
//! docs/targets/interpreters.md describes the interpreters and the controller.

#[path = "targets/interp.rs"]
mod interp;
#[path = "targets/rapid.rs"]
mod rapid;
#[path = "targets/sunrise.rs"]
mod sunrise;
#[path = "targets/urscript.rs"]
mod urscript;

use robotc_codegen::Target;
use robotc_runtime::sim::controller::{Controller, IoEvent};
use robotc_runtime::trace::{Event, Observer, TraceRecord};
use robotc_runtime::{Faults, Setup, SourceLoc};
use robotc_sema::ir::{Step, TaskIr};
use robotc_sema::model::Program;
use std::path::PathBuf;

/// (example, target, fault, what differs). `fault` is a kind of the runtime's faults file
/// or `none`.
const KNOWN_DIVERGENT: &[(&str, &str, &str, &str)] = &[
    ("die_assembly", "urscript", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 unscrew(bolt_d) at examples/die_assembly/main.robo:60: `unscrew` ensures not fasten), the program ran to its end; motion end pose 4 of 4: robotc run [380.00, -290.00, 175.00] mm, the program [385.00, -300.00, 310.00] mm; events from #4: robotc run [\"bolt_d dropped onto bolt_b\"], the program [\"gripper open\", \"bolt_d released onto tray.T1\"]; payloads (kg): robotc run [0.025], the program [0.025, 0.000, 0.025, 0.000, …]; final world: robotc run `bolt_d: bolt_b at [380.00, -150.00, 175.00]`, the program `bolt_d: die.side_d at [380.00, -100.00, 175.00]`; cycle time: robotc run 11.74 s, the program 73.67 s (+527 %)"),
    ("die_assembly", "urscript", "object_removed", "outcome: robotc run stopped at step 1 (step 1 unscrew(bolt_d) at examples/die_assembly/main.robo:60: the gripper closed on nothin), the program ran to its end; motion end pose 3 of 3: robotc run [380.00, -190.00, 175.00] mm, the program [380.00, -240.00, 175.00] mm; events from #4: robotc run [], the program [\"gripper open\", \"gripper open\"]; payloads (kg): robotc run [], the program [0.025, 0.000, 0.025, 0.000, …]; cycle time: robotc run 11.09 s, the program 73.67 s (+564 %)"),
    ("handover", "urscript", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 pick(box4) at examples/handover/main.robo:36: `pick` ensures holding(box4) but afte), the program ran to its end; motion end pose 4 of 4: robotc run [330.00, -60.00, 480.00] mm, the program [300.00, -450.00, 550.00] mm; events from #3: robotc run [\"box4 dropped onto counter\"], the program [\"contact\", \"operator pulls 8.0 N\"]; payloads (kg): robotc run [0.200], the program [0.200, 0.000, 0.200, 0.000]; final world: robotc run `box2: counter.P2 at [450.00, 60.00, 300.00]`, the program `box2: shelf.S1 at [-150.00, 420.00, 400.00]`; cycle time: robotc run 5.24 s, the program 23.47 s (+348 %)"),
    ("handover", "urscript", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); cycle time: robotc run 1.35 s, the program 0.90 s (-33 %)"),
    ("handover", "urscript", "operator_pulls_early", "outcome: robotc run ran to its end, the program stopped at step 2 (robotc: no pull above 5 N within 20 s at examples/handover/main.robo:37; the object was no); motion end pose 6 of 13: robotc run [300.00, -450.00, 450.00] mm, the program [300.00, -450.00, 449.97] mm; events from #5: robotc run [\"gripper open\", \"box4 released onto operator\"], the program []; payloads (kg): robotc run [0.200, 0.000, 0.200, 0.000], the program [0.200]; final world: robotc run `box2: shelf.S1 at [-150.00, 420.00, 400.00]`, the program `box2: counter.P2 at [450.00, 60.00, 300.00]`; cycle time: robotc run 20.11 s, the program 31.88 s (+59 %)"),
    ("palette", "rapid", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: `pick` ensures holding(), the program ran to its end; motion end pose 4 of 4: robotc run [470.00, 20.00, 170.00] mm, the program [550.00, 200.00, 220.00] mm; events from #3: robotc run [\"block3 dropped onto palette\"], the program [\"gripper open\", \"block3 released onto palette.L10\"]; payloads (kg): robotc run [0.060], the program [0.060, 0.000, 0.060, 0.000, …]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: palette.L1 at [470.00, 20.00, 30.00]`; cycle time: robotc run 3.13 s, the program 50.81 s (+1524 %)"),
    ("palette", "rapid", "missed_grasp", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: missed grasp: nothing i), the program stopped at step 2 (protective stop: the path check of `linear to place(block1, palette.L1)` found that the bl); motion end poses: robotc run 3, the program 12 (the same first 3); events from #3: robotc run [], the program [\"gripper open\", \"gripper open\"]; payloads (kg): robotc run [], the program [0.060, 0.000, 0.060]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: gripper at [470.00, 20.00, 80.00]`; cycle time: robotc run 2.68 s, the program 7.98 s (+198 %)"),
    ("palette", "rapid", "object_removed", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: the gripper closed on n), the program ran to its end; motion end poses: robotc run 3, the program 77 (the same first 3); events from #3: robotc run [], the program [\"gripper open\", \"gripper open\"]; payloads (kg): robotc run [], the program [0.060, 0.000, 0.060, 0.000, …]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: palette.L1 at [470.00, 20.00, 30.00]`; cycle time: robotc run 2.68 s, the program 50.81 s (+1795 %)"),
    ("palette", "rapid", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); cycle time: robotc run 0.95 s, the program 0.50 s (-47 %)"),
    ("palette", "sunrise", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: `pick` ensures holding(), the program ran to its end; motion end pose 4 of 4: robotc run [470.00, 20.00, 170.00] mm, the program [550.00, 200.00, 220.00] mm; events from #3: robotc run [\"block3 dropped onto palette\"], the program [\"gripper open\", \"block3 released onto palette.L10\"]; payloads (kg): robotc run [0.060], the program []; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: palette.L1 at [470.00, 20.00, 30.00]`; cycle time: robotc run 4.11 s, the program 61.70 s (+1402 %)"),
    ("palette", "sunrise", "missed_grasp", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: missed grasp: nothing i), the program stopped at step 2 (protective stop: the path check of `linear to place(block1, palette.L1)` found that the bl); motion end poses: robotc run 3, the program 12 (the same first 3); events from #3: robotc run [], the program [\"gripper open\", \"gripper open\"]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: gripper at [470.00, 20.00, 80.00]`; cycle time: robotc run 3.66 s, the program 9.91 s (+171 %)"),
    ("palette", "sunrise", "none", "payloads (kg): robotc run [0.060, 0.000, 0.060, 0.000, …], the program []"),
    ("palette", "sunrise", "object_removed", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: the gripper closed on n), the program ran to its end; motion end poses: robotc run 3, the program 77 (the same first 3); events from #3: robotc run [], the program [\"gripper open\", \"gripper open\"]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: palette.L1 at [470.00, 20.00, 30.00]`; cycle time: robotc run 3.66 s, the program 61.70 s (+1586 %)"),
    ("palette", "sunrise", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); cycle time: robotc run 0.95 s, the program 0.50 s (-47 %)"),
    ("palette", "urscript", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: `pick` ensures holding(), the program ran to its end; motion end pose 4 of 4: robotc run [470.00, 20.00, 170.00] mm, the program [550.00, 200.00, 220.00] mm; events from #3: robotc run [\"block3 dropped onto palette\"], the program [\"gripper open\", \"block3 released onto palette.L10\"]; payloads (kg): robotc run [0.060], the program [0.060, 0.000, 0.060, 0.000, …]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: palette.L1 at [470.00, 20.00, 30.00]`; cycle time: robotc run 5.22 s, the program 70.91 s (+1259 %)"),
    ("palette", "urscript", "missed_grasp", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: missed grasp: nothing i), the program stopped at step 2 (protective stop: the path check of `linear to place(block1, palette.L1)` found that the bl); motion end poses: robotc run 3, the program 12 (the same first 3); events from #3: robotc run [], the program [\"gripper open\", \"gripper open\"]; payloads (kg): robotc run [], the program [0.060, 0.000, 0.060]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: gripper at [470.00, 20.00, 80.00]`; cycle time: robotc run 4.77 s, the program 12.86 s (+169 %)"),
    ("palette", "urscript", "object_removed", "outcome: robotc run stopped at step 1 (step 1 move(block3, palette.L10) at examples/palette/main.robo:53: the gripper closed on n), the program ran to its end; motion end poses: robotc run 3, the program 77 (the same first 3); events from #3: robotc run [], the program [\"gripper open\", \"gripper open\"]; payloads (kg): robotc run [], the program [0.060, 0.000, 0.060, 0.000, …]; final world: robotc run `block1: palette.L2 at [550.00, 20.00, 30.00]`, the program `block1: palette.L1 at [470.00, 20.00, 30.00]`; cycle time: robotc run 4.77 s, the program 70.91 s (+1386 %)"),
    ("palette", "urscript", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); cycle time: robotc run 0.95 s, the program 0.50 s (-47 %)"),
    ("regions", "urscript", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 move(can1, goal) at examples/regions/main.robo:43: `pick` ensures holding(can1) but), the program ran to its end; motion end pose 4 of 4: robotc run [-225.00, 450.00, 560.00] mm, the program [450.00, -0.00, 460.00] mm; events from #3: robotc run [\"can1 dropped onto shelf\"], the program [\"gripper open\", \"can1 released onto goal\"]; payloads (kg): robotc run [0.150], the program [0.150, 0.000, 0.150, 0.000]; final world: robotc run `can1: shelf at [-225.00, 450.00, 250.00]`, the program `can1: goal at [450.00, 0.00, 200.00]`; cycle time: robotc run 5.33 s, the program 19.10 s (+258 %)"),
    ("regions", "urscript", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); cycle time: robotc run 1.35 s, the program 0.90 s (-33 %)"),
    ("screw_nut", "sunrise", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 pick(screw1) at examples/screw_nut/main.robo:48: `pick` ensures holding(screw1) but), the program ran to its end; motion end pose 4 of 4: robotc run [400.00, 150.00, 340.00] mm, the program [450.00, -150.00, 311.00] mm; events from #1: robotc run [\"gripper open\", \"gripper closed on screw1\"], the program [\"contact\", \"spindle stopped\"]; payloads (kg): robotc run [0.015], the program []; final world: robotc run `screw1: screw_tray at [400.00, 150.00, 210.00]`, the program `screw1: screw_tray.hole at [400.00, 150.00, 210.00]`; cycle time: robotc run 3.99 s, the program 16.47 s (+312 %)"),
    ("screw_nut", "sunrise", "none", "events from #1: robotc run [\"gripper open\", \"gripper closed on screw1\"], the program [\"contact\", \"spindle stopped\"]; payloads (kg): robotc run [0.015, 0.000], the program []; final world: robotc run `screw1: nut1 at [450.00, -150.00, 226.00]`, the program `screw1: screw_tray.hole at [400.00, 150.00, 210.00]`; cycle time: robotc run 17.97 s, the program 16.47 s (-8 %)"),
    ("screw_nut", "sunrise", "object_removed", "outcome: robotc run stopped at step 1 (step 1 pick(screw1) at examples/screw_nut/main.robo:48: the gripper closed on nothing: scr), the program ran to its end; motion end poses: robotc run 3, the program 9 (the same first 3); events from #1: robotc run [\"gripper open\", \"gripper closed\"], the program [\"contact\", \"spindle stopped\"]; cycle time: robotc run 3.55 s, the program 16.47 s (+364 %)"),
    ("screw_nut", "sunrise", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); events from #1: robotc run [\"gripper open\"], the program []; cycle time: robotc run 0.95 s, the program 0.00 s (-100 %)"),
    ("screw_nut", "sunrise", "screw_jam", "outcome: robotc run stopped at step 3 (step 3 screw(screw1, nut1) at examples/screw_nut/main.robo:50: screw jam: the torque reach), the program ran to its end; motion end poses: robotc run 8, the program 9 (the same first 8); events from #1: robotc run [\"gripper open\", \"gripper closed on screw1\"], the program [\"contact\", \"spindle stopped (jammed)\"]; payloads (kg): robotc run [0.015], the program []; final world: robotc run `screw1: gripper at [450.00, -150.00, 225.96]`, the program `screw1: screw_tray.hole at [400.00, 150.00, 210.00]`"),
    ("wall_transfer", "rapid", "grasp_slip", "outcome: robotc run stopped at step 1 (step 1 move(block1, table.left) at examples/wall_transfer/main.robo:22: `pick` ensures hol), the program ran to its end; motion end pose 4 of 4: robotc run [550.00, -220.00, 160.00] mm, the program [714.62, -60.47, 287.61] mm; events from #3: robotc run [\"block1 dropped onto table\"], the program [\"gripper open\", \"block1 released onto table.left\"]; payloads (kg): robotc run [0.060], the program [0.060, 0.000]; final world: robotc run `block1: table at [550.00, -220.00, 20.00]`, the program `block1: table.left at [550.00, 220.00, 20.00]`; cycle time: robotc run 3.08 s, the program 5.60 s (+82 %)"),
    ("wall_transfer", "rapid", "missed_grasp", "outcome: robotc run stopped at step 1 (step 1 move(block1, table.left) at examples/wall_transfer/main.robo:22: missed grasp: noth), the program ran to its end; motion end poses: robotc run 3, the program 10 (the same first 3); events from #3: robotc run [], the program [\"gripper open\"]; payloads (kg): robotc run [], the program [0.060, 0.000]; cycle time: robotc run 2.64 s, the program 5.60 s (+112 %)"),
    ("wall_transfer", "rapid", "object_removed", "outcome: robotc run stopped at step 1 (step 1 move(block1, table.left) at examples/wall_transfer/main.robo:22: the gripper closed), the program ran to its end; motion end poses: robotc run 3, the program 10 (the same first 3); events from #3: robotc run [], the program [\"gripper open\"]; payloads (kg): robotc run [], the program [0.060, 0.000]; cycle time: robotc run 2.64 s, the program 5.60 s (+112 %)"),
    ("wall_transfer", "rapid", "obstacle", "motion end poses: robotc run 1, the program 0 (the same first 0); cycle time: robotc run 0.95 s, the program 0.50 s (-47 %)"),
];

/// Keeps the records that carry events (no samples inside motions).
#[derive(Default)]
struct Events(Vec<TraceRecord>);

impl Observer for Events {
    fn wants_trace(&self) -> bool {
        true
    }
    fn sample_period_s(&self) -> f64 {
        1e9
    }
    fn trace(&mut self, r: &TraceRecord) {
        self.0.push(r.clone());
    }
}

/// What two runs are compared on.
#[derive(Debug)]
struct Summary {
    /// `None`: ran to its end; else the step (1-based) where it stopped.
    stopped_at: Option<usize>,
    stop_reason: String,
    end_poses: Vec<([f64; 3], [f64; 4])>,
    events: Vec<String>,
    payloads: Vec<f64>,
    world: serde_json::Value,
    cycle_time_s: f64,
}

/// A TCP pose as the trace writes it: mm and a scalar-first quaternion.
type EndPose = ([f64; 3], [f64; 4]);

fn payload_of(p: &Program, name: &str) -> f64 {
    p.object_named(name)
        .map(|o| p.objects[o].mass())
        .unwrap_or(f64::NAN)
}

fn events_of(p: &Program, records: &[TraceRecord]) -> (Vec<EndPose>, Vec<String>, Vec<f64>) {
    let mut poses: Vec<([f64; 3], [f64; 4])> = Vec::new();
    let mut events = Vec::new();
    let mut payloads = Vec::new();
    for r in records {
        for e in &r.events {
            match e {
                // The end of a move (not of a gripper or wait operation).
                Event::MotionEnd { motion }
                    if ["joint", "linear", "approach", "guarded", "retract"]
                        .iter()
                        .any(|m| motion.starts_with(m)) =>
                {
                    let pose = (r.tcp.position_mm, r.tcp.quaternion_wxyz);
                    if poses.last().is_none_or(|l| !same_pose(l, &pose)) {
                        poses.push(pose);
                    }
                }
                Event::Gripper { state, part } => events.push(format!(
                    "gripper {state}{}",
                    part.as_ref()
                        .map(|p| format!(" on {p}"))
                        .unwrap_or_default()
                )),
                Event::Released { object, parent } => {
                    events.push(format!("{object} released onto {parent}"))
                }
                Event::Dropped { object, parent } => {
                    events.push(format!("{object} dropped onto {parent}"))
                }
                Event::ForceReached { .. } | Event::Contact { .. }
                    if events.last().is_none_or(|l| l != "contact") =>
                {
                    events.push("contact".into())
                }
                Event::NoContact { .. } => events.push("no contact".into()),
                Event::OperatorPull { force_n } => {
                    events.push(format!("operator pulls {force_n:.1} N"))
                }
                Event::Rotation { jammed, .. } => events.push(format!(
                    "spindle stopped{}",
                    if *jammed { " (jammed)" } else { "" }
                )),
                Event::Attach { object } => payloads.push(payload_of(p, object)),
                Event::Detach { .. } => payloads.push(0.0),
                _ => {}
            }
        }
    }
    (poses, events, payloads)
}

fn same_pose(a: &([f64; 3], [f64; 4]), b: &([f64; 3], [f64; 4])) -> bool {
    let d = (0..3)
        .map(|i| (a.0[i] - b.0[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let dot: f64 = (0..4).map(|i| a.1[i] * b.1[i]).sum::<f64>().abs().min(1.0);
    let ang = 2.0 * dot.acos();
    d <= 0.01 && ang.to_degrees() <= 0.01
}

/// The world with positions rounded to 0.01 mm and quaternions to 1e-4 (sign fixed).
fn rounded_world(v: &serde_json::Value) -> String {
    let mut out = String::new();
    if let Some(objs) = v["objects"].as_object() {
        for (name, o) in objs {
            let pos: Vec<String> = o["position_mm"]
                .as_array()
                .map(|a| a.iter().map(|x| mm(x.as_f64().unwrap_or(0.0))).collect())
                .unwrap_or_default();
            out.push_str(&format!(
                "{name}: {} at [{}]; ",
                o["parent"].as_str().unwrap_or("?"),
                pos.join(", ")
            ));
        }
    }
    out.push_str(&format!("holding {}", v["holding"]));
    out
}

/// Millimetres to 0.01, without a sign on zero.
fn mm(x: f64) -> String {
    let r = (x * 100.0).round() / 100.0;
    format!("{:.2}", if r == 0.0 { 0.0 } else { r })
}

fn step_of(reason: &str) -> Option<usize> {
    reason
        .strip_prefix("step ")?
        .split(' ')
        .next()?
        .parse()
        .ok()
}

struct Case<'a> {
    program: &'a Program,
    task: &'a TaskIr,
    robot: Option<&'a str>,
    locate: &'a dyn Fn(&Step) -> SourceLoc,
}

fn simulate(c: &Case, faults: &Faults) -> (Summary, robotc_runtime::RunReport) {
    let mut obs = Events::default();
    let setup = Setup {
        program: c.program,
        task: c.task,
        robot: c.robot,
        faults,
        locate: c.locate,
    };
    let o = robotc_runtime::simulate(&setup, &mut obs).expect("the simulator runs");
    let (end_poses, events, payloads) = events_of(c.program, &obs.0);
    let s = Summary {
        stopped_at: o.report.stopped.as_deref().and_then(step_of).or(o
            .report
            .stopped
            .as_ref()
            .map(|_| 0)),
        stop_reason: o.report.stopped.clone().unwrap_or_default(),
        end_poses,
        events,
        payloads,
        world: robotc_runtime::world_json(c.program, &o.scene),
        cycle_time_s: o.report.cycle_time_s,
    };
    (s, o.report)
}

/// Runs an emitted file with its target's interpreter; `Err` is the interpreter's (a
/// construct outside its subset, a marker that names no verified motion).
fn interpret(
    c: &Case,
    faults: &Faults,
    target: Target,
    text: &str,
    manifest: Option<&str>,
    stats: &mut Stats,
) -> Result<Summary, String> {
    let mut obs = Events::default();
    let setup = Setup {
        program: c.program,
        task: c.task,
        robot: c.robot,
        faults,
        locate: c.locate,
    };
    let (exec, stopped_at, outcome, io) = {
        let mut ctl = Controller::new(&setup, &mut obs).map_err(|e| e.to_string())?;
        if let Some(m) = manifest {
            connect_as_the_manifest_says(&mut ctl, m)?;
        }
        let exec = match target {
            Target::Rapid => rapid::run(text, &mut ctl),
            Target::UrScript => urscript::run(text, &mut ctl),
            Target::Sunrise => sunrise::run(text, &mut ctl),
        }?;
        let at = exec.stopped.as_ref().map(|_| ctl.step());
        let io: Vec<IoEvent> = ctl.io_events().to_vec();
        let o = ctl.finish(exec.stopped.as_ref().map(|s| s.0.clone()));
        (exec, at, o, io)
    };
    stats.statements += exec.statements;
    stats.runs += 1;
    let (end_poses, events, _) = events_of(c.program, &obs.0);
    let mut payloads = Vec::new();
    let mut last = 0.0;
    for e in io {
        if let IoEvent::Payload { kg } = e {
            if (kg - last).abs() > 0.0005 {
                payloads.push(kg);
                last = kg;
            }
        }
    }
    Ok(Summary {
        stopped_at,
        stop_reason: exec.stopped.map(|s| s.0).unwrap_or_default(),
        end_poses,
        events,
        payloads,
        world: robotc_runtime::world_json(c.program, &outcome.scene),
        cycle_time_s: outcome.report.cycle_time_s,
    })
}

/// The controller's I/O configured as the build's PROGRAM.io.json tells the integrator:
/// each signal the program names, connected to the cell's signal the manifest says it is
/// (`declared: "cell: signal ROLE: do N"`). Signals of the tool model (no cell line) keep
/// their own names.
fn connect_as_the_manifest_says(ctl: &mut Controller, manifest: &str) -> Result<(), String> {
    let m: serde_json::Value =
        serde_json::from_str(manifest).map_err(|e| format!("PROGRAM.io.json: {e}"))?;
    for s in m["signals"].as_array().into_iter().flatten() {
        let Some(cell) = s["declared"]
            .as_str()
            .and_then(|d| d.strip_prefix("cell: signal "))
            .and_then(|d| d.split(':').next())
        else {
            continue;
        };
        let n = s["number"].as_u64();
        let name = match (s["type"].as_str(), n) {
            (Some("tool_digital_out"), Some(n)) => format!("tool_do{n}"),
            (Some("tool_digital_in"), Some(n)) => format!("tool_di{n}"),
            (Some("standard_digital_out"), Some(n)) => format!("do{n}"),
            (Some("standard_digital_in"), Some(n)) => format!("di{n}"),
            _ => match s["name"].as_str() {
                Some(name) => name.to_string(),
                None => continue,
            },
        };
        ctl.connect(&name, cell.trim()).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// What differs between the simulator's run and the program's, in words.
fn differences(sim: &Summary, prog: &Summary) -> Vec<String> {
    let mut d = Vec::new();
    let outcome = |s: &Summary| match s.stopped_at {
        None => "ran to its end".to_string(),
        Some(n) => format!(
            "stopped at step {n} ({})",
            s.stop_reason.chars().take(90).collect::<String>()
        ),
    };
    if sim.stopped_at != prog.stopped_at {
        d.push(format!(
            "outcome: robotc run {}, the program {}",
            outcome(sim),
            outcome(prog)
        ));
    }
    let n = sim.end_poses.len().min(prog.end_poses.len());
    if let Some(i) = (0..n).find(|&i| !same_pose(&sim.end_poses[i], &prog.end_poses[i])) {
        let f =
            |p: &([f64; 3], [f64; 4])| format!("[{:.2}, {:.2}, {:.2}] mm", p.0[0], p.0[1], p.0[2]);
        d.push(format!(
            "motion end pose {} of {}: robotc run {}, the program {}",
            i + 1,
            sim.end_poses.len(),
            f(&sim.end_poses[i]),
            f(&prog.end_poses[i])
        ));
    } else if sim.end_poses.len() != prog.end_poses.len() {
        d.push(format!(
            "motion end poses: robotc run {}, the program {} (the same first {n})",
            sim.end_poses.len(),
            prog.end_poses.len()
        ));
    }
    if sim.events != prog.events {
        let i = sim
            .events
            .iter()
            .zip(&prog.events)
            .position(|(a, b)| a != b)
            .unwrap_or(sim.events.len().min(prog.events.len()));
        d.push(format!(
            "events from #{}: robotc run {:?}, the program {:?}",
            i + 1,
            sim.events
                .get(i..(i + 2).min(sim.events.len()))
                .unwrap_or(&[]),
            prog.events
                .get(i..(i + 2).min(prog.events.len()))
                .unwrap_or(&[])
        ));
    }
    let same_payloads = sim.payloads.len() == prog.payloads.len()
        && sim
            .payloads
            .iter()
            .zip(&prog.payloads)
            .all(|(a, b)| (a - b).abs() <= 0.0005);
    if !same_payloads {
        let kg = |v: &[f64]| {
            v.iter()
                .take(4)
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        d.push(format!(
            "payloads (kg): robotc run [{}{}], the program [{}{}]",
            kg(&sim.payloads),
            if sim.payloads.len() > 4 { ", …" } else { "" },
            kg(&prog.payloads),
            if prog.payloads.len() > 4 { ", …" } else { "" }
        ));
    }
    let (ws, wp) = (rounded_world(&sim.world), rounded_world(&prog.world));
    if ws != wp {
        let first = ws.split("; ").zip(wp.split("; ")).find(|(a, b)| a != b);
        d.push(match first {
            Some((a, b)) => format!("final world: robotc run `{a}`, the program `{b}`"),
            None => "final world differs".into(),
        });
    }
    let rel = (prog.cycle_time_s - sim.cycle_time_s).abs() / sim.cycle_time_s.max(1e-9);
    if rel > 0.05 {
        d.push(format!(
            "cycle time: robotc run {:.2} s, the program {:.2} s ({:+.0} %)",
            sim.cycle_time_s,
            prog.cycle_time_s,
            (prog.cycle_time_s / sim.cycle_time_s.max(1e-9) - 1.0) * 100.0
        ));
    }
    d
}

#[derive(Default)]
struct Stats {
    files: usize,
    statements: u64,
    runs: usize,
}

fn target_name(t: Target) -> &'static str {
    match t {
        Target::Rapid => "rapid",
        Target::UrScript => "urscript",
        Target::Sunrise => "sunrise",
    }
}

/// The robot a target retargets an example to when the example's robot is another
/// vendor's (the codegen tests' retargets).
fn robot_for(target: Target) -> &'static str {
    match target {
        Target::Rapid => "abb_irb140",
        Target::UrScript => "ur5e",
        Target::Sunrise => "kuka_iiwa14",
    }
}

/// The examples that are also built for another vendor's robot (as the codegen tests do).
const RETARGETS: &[(&str, &str)] = &[
    ("palette", "urscript"),
    ("palette", "sunrise"),
    ("handover", "sunrise"),
];

fn own_model(loaded: &robotc::driver::Loaded) -> String {
    let c = robotc::driver::check_symbolic(loaded, None);
    c.program
        .robots
        .first()
        .map(|r| r.model.clone())
        .unwrap_or_default()
}

/// The faults of the differential runs: for each kind the runtime knows, the first step at
/// which it takes effect in the simulator (kinds that never take effect on an example are
/// left out for it).
fn fault_cases(c: &Case) -> Vec<(String, Faults)> {
    let mut out = vec![("none".to_string(), Faults::default())];
    for kind in robotc_runtime::faults::KINDS.split(", ") {
        // One run with the fault armed at every step: the first step where it took effect
        // is where it first can (the steps before it were reached and it did not apply).
        let lines: Vec<String> = (1..=c.task.steps.len())
            .map(|s| format!("{{\"at_step\": {s}, \"kind\": \"{kind}\"}}"))
            .collect();
        let Ok(all) = Faults::parse(&lines.join("\n"), c.program, c.task) else {
            continue;
        };
        let (_, report) = simulate(c, &all);
        let unused: Vec<usize> = report
            .faults_unused
            .iter()
            .filter_map(|u| u.strip_prefix("line ")?.split(':').next()?.parse().ok())
            .collect();
        let Some(first) = (1..=lines.len()).find(|l| !unused.contains(l)) else {
            continue;
        };
        if let Ok(f) = Faults::parse(&lines[first - 1], c.program, c.task) {
            out.push((kind.to_string(), f));
        }
    }
    out
}

#[test]
fn every_example_on_every_target_does_what_robotc_run_does() {
    let mut stats = Stats::default();
    let mut found: Vec<(String, String, String, String)> = Vec::new();
    let mut agreeing: Vec<(String, String, String)> = Vec::new();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut examples: Vec<String> = std::fs::read_dir(root.join("examples"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("main.robo").exists())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    examples.sort();
    for ex in &examples {
        let path = PathBuf::from("examples").join(ex).join("main.robo");
        let loaded = robotc::driver::load(std::slice::from_ref(&path)).expect("example loads");
        for target in [Target::Rapid, Target::UrScript, Target::Sunrise] {
            let own = own_model(&loaded);
            let retarget = robot_for(target) != own;
            if retarget && !RETARGETS.contains(&(ex.as_str(), target_name(target))) {
                continue;
            }
            let c =
                robotc::driver::check_for_robot(&loaded, None, retarget.then(|| robot_for(target)));
            if c.diagnostics.iter().any(|d| d.is_error()) {
                continue;
            }
            let model = robot_for(target).to_string();
            let plan = robotc_codegen::plan(&c.program, &c.ir.tasks, &loaded.map, &model);
            let Ok(files) = robotc_codegen::generate(target, &plan) else {
                continue;
            };
            let Some(task) =
                c.ir.tasks
                    .iter()
                    .find(|t| t.name == "main")
                    .or(c.ir.tasks.last())
            else {
                continue;
            };
            // The file that runs the task: the program file (not the socket variant).
            let Some(file) = files.iter().find(|f| !f.name.contains(".socket.")) else {
                continue;
            };
            // The integrator's wiring list the build writes next to the program.
            let manifest = robotc_codegen::io::manifest(&plan, target, &file.name);
            stats.files += 1;
            let map = &loaded.map;
            let locate = |s: &Step| SourceLoc {
                file: map
                    .try_get(s.span.file)
                    .map(|f| f.name.clone())
                    .unwrap_or_default(),
                line: map.line_col(s.span).line,
            };
            let robot = retarget.then(|| robot_for(target));
            let case = Case {
                program: &c.program,
                task,
                robot,
                locate: &locate,
            };
            for (fault, faults) in fault_cases(&case) {
                let (sim, _) = simulate(&case, &faults);
                let manifest = manifest.as_ref().map(|f| f.contents.as_str());
                let diffs =
                    match interpret(&case, &faults, target, &file.contents, manifest, &mut stats) {
                        Ok(prog) => differences(&sim, &prog),
                        Err(e) => vec![format!("interpreter: {e}")],
                    };
                let key = (ex.clone(), target_name(target).to_string(), fault.clone());
                if diffs.is_empty() {
                    agreeing.push(key);
                } else {
                    found.push((key.0, key.1, key.2, diffs.join("; ")));
                }
            }
        }
    }
    println!(
        "target interpreters: {} files interpreted, {} statements executed, {} runs",
        stats.files, stats.statements, stats.runs
    );
    let mut problems = Vec::new();
    // `ROBOTC_TARGETS_LIST=1` prints every difference found, listed or not.
    if std::env::var_os("ROBOTC_TARGETS_LIST").is_some() {
        for (ex, t, f, why) in &found {
            println!("    (\"{ex}\", \"{t}\", \"{f}\", {why:?}),");
        }
    }
    for (ex, t, f, why) in &found {
        if !KNOWN_DIVERGENT
            .iter()
            .any(|k| k.0 == ex && k.1 == t && k.2 == f)
        {
            problems.push(format!("    (\"{ex}\", \"{t}\", \"{f}\", {why:?}),"));
        }
    }
    for k in KNOWN_DIVERGENT {
        if agreeing
            .iter()
            .any(|a| a.0 == k.0 && a.1 == k.1 && a.2 == k.2)
        {
            problems.push(format!("now agrees, remove it from KNOWN_DIVERGENT: {k:?}"));
        } else if !found.iter().any(|a| a.0 == k.0 && a.1 == k.1 && a.2 == k.2) {
            problems.push(format!(
                "not a combination that runs, remove it from KNOWN_DIVERGENT: {k:?}"
            ));
        }
    }
    println!(
        "target interpreters: {} combinations agree, {} differ (KNOWN_DIVERGENT lists {})",
        agreeing.len(),
        found.len(),
        KNOWN_DIVERGENT.len()
    );
    assert!(
        problems.is_empty(),
        "differential runs:\n{}",
        problems.join("\n")
    );
}
