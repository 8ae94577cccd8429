//! Motion planning end to end (docs/planning.md): a free move blocked by an obstacle is
//! accepted with a planned path that `check` verifies, `ir` prints, every target emits as
//! exact-stop joint moves and `run` follows; the goal choice prefers the cheap planned
//! path to a long direct one; the same program gives the same path and the same code.

use std::path::{Path, PathBuf};

mod common;
use common::robotc;

const WALL: &str = "examples/wall_transfer/main.robo";
const LOW_WALL: &str = "tests/planning/low_wall.robo";

/// The robot of each target that the wall scene is built and run for.
const ROBOTS: &[(&str, &str)] = &[
    ("abb_irb140", "mod"),
    ("ur5e", "script"),
    ("kuka_iiwa14", "java"),
];

fn check_file(path: &str, robot: Option<&str>) -> robotc_sema::Compilation {
    let loaded = robotc::driver::load(&[PathBuf::from(path)]).expect("readable");
    robotc::driver::check_for_robot(&loaded, None, robot)
}

fn check_text(text: &str) -> robotc_sema::Compilation {
    let loaded = robotc::driver::load_str("main.robo", text);
    robotc::driver::check(&loaded, None)
}

/// Every planned motion of the checked program: its motion text and its path.
fn planned(c: &robotc_sema::Compilation) -> Vec<(String, robotc_sema::ir::PlannedPath)> {
    let mut out = Vec::new();
    for t in &c.ir.tasks {
        for st in &t.steps {
            for m in st.motions.iter() {
                if let Some(p) = m.solution.as_ref().and_then(|s| s.planned.clone()) {
                    out.push((robotc_sema::print::motion(&c.program, &m.motion), p));
                }
            }
        }
    }
    out
}

fn fresh_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robotc-planning-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn output_with(d: &Path, ext: &str) -> String {
    let f = std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == ext))
        .unwrap_or_else(|| panic!("no .{ext} in {}", d.display()));
    std::fs::read_to_string(f).unwrap()
}

fn build(path: &str, robot: &str, dir: &Path) -> std::process::Output {
    robotc(&["build", path, "--robot", robot, "-o", dir.to_str().unwrap()])
}

#[test]
fn a_wall_between_pick_and_place_is_planned_over_on_every_robot() {
    for (robot, _) in ROBOTS {
        let c = check_file(WALL, Some(robot));
        assert!(c.diagnostics.is_empty(), "{robot}: {:#?}", c.diagnostics);
        let plans = planned(&c);
        assert!(!plans.is_empty(), "{robot}: nothing planned");
        for (motion, p) in &plans {
            assert_eq!(p.avoids, "wall", "{robot}: {motion}");
            assert!(!p.vias_rad.is_empty(), "{robot}: {motion}");
            assert!(
                p.direct_contact.contains("hits wall"),
                "{robot}: {}",
                p.direct_contact
            );
        }
    }
}

#[test]
fn the_ir_prints_the_planned_motion_and_its_via_points() {
    let out = robotc(&["ir", WALL]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    let at = text
        .find("planned around wall: ")
        .expect("a planned motion");
    let vias = text[at..]
        .lines()
        .skip(1)
        .take_while(|l| l.trim_start().starts_with("via ["))
        .count();
    let c = check_file(WALL, None);
    assert_eq!(vias, planned(&c)[0].1.vias_rad.len(), "{text}");
}

/// Every target emits each via point as an absolute joint move with an exact stop, before
/// the planned motion's own target; the simulator runs the program to its end.
#[test]
fn every_target_emits_the_via_points_and_the_simulator_follows_them() {
    for (robot, ext) in ROBOTS {
        let c = check_file(WALL, Some(robot));
        let vias: Vec<Vec<f64>> = planned(&c)
            .into_iter()
            .flat_map(|(_, p)| p.vias_rad)
            .collect();
        let d = fresh_dir(&format!("wall-{robot}"));
        let out = build(WALL, robot, &d);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{robot}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = output_with(&d, ext);
        let marked = text.matches("(planned via point)").count();
        assert!(
            marked >= vias.len(),
            "{robot}: {marked} via comments for {} vias",
            vias.len()
        );
        match *ext {
            "mod" => {
                let absj_fine = text
                    .lines()
                    .filter(|l| l.trim_start().starts_with("MoveAbsJ") && l.contains(", fine,"))
                    .count();
                assert!(absj_fine >= vias.len(), "{text}");
                // The first via's joint values, in degrees, are declared as a jointtarget.
                let deg = format!("{:.4}", vias[0][0].to_degrees());
                let first = format!("[[{}", deg.trim_end_matches('0').trim_end_matches('.'));
                assert!(text.contains(&first), "{first} not in {text}");
                // The move before the first via stops exactly too.
                let lines: Vec<&str> = text.lines().map(str::trim_start).collect();
                let first_via = (1..lines.len())
                    .find(|&i| {
                        lines[i - 1].contains("(planned via point)")
                            && lines[i].starts_with("MoveAbsJ")
                    })
                    .expect("a via move");
                assert!(lines[first_via].contains(", fine,"), "{}", lines[first_via]);
                let before = lines[..first_via]
                    .iter()
                    .rev()
                    .find(|l| l.starts_with("Move"))
                    .unwrap();
                assert!(before.contains(", fine,"), "{before}");
            }
            "script" => {
                let first = format!("{:.4}", vias[0][0]);
                assert!(
                    text.lines()
                        .any(|l| l.contains("movej([") && l.contains(&first[..first.len() - 1])),
                    "{first} not in a movej: {text}"
                );
            }
            _ => assert!(text.contains("ptp("), "{text}"),
        }
        let out = robotc(&["run", WALL, "--robot", robot]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{robot}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("completed"));
    }
}

#[test]
fn the_same_program_gives_the_same_path_and_the_same_code() {
    let a = check_file(WALL, None);
    let b = check_file(WALL, None);
    assert_eq!(
        serde_json::to_string(&a.ir).unwrap(),
        serde_json::to_string(&b.ir).unwrap()
    );
    for (robot, ext) in ROBOTS {
        let (d1, d2) = (
            fresh_dir(&format!("det1-{robot}")),
            fresh_dir(&format!("det2-{robot}")),
        );
        assert_eq!(build(WALL, robot, &d1).status.code(), Some(0));
        assert_eq!(build(WALL, robot, &d2).status.code(), Some(0));
        assert_eq!(output_with(&d1, ext), output_with(&d2, ext), "{robot}");
    }
}

/// The base turn of the transfer between the two retracts: the planned path's and its
/// goal's first joint against the start's.
fn transfer_base_turn_deg(c: &robotc_sema::Compilation) -> f64 {
    let motions = &c.ir.tasks[0].steps[0].motions;
    let mut q_before: Option<f64> = None;
    for m in motions.iter() {
        let Some(s) = &m.solution else { continue };
        if matches!(m.motion, robotc_sema::ir::Motion::MoveJoint { .. }) {
            let start = q_before.expect("a motion before the transfer");
            let mut turn = 0.0;
            let mut at = start;
            for q in s
                .planned
                .iter()
                .flat_map(|p| &p.vias_rad)
                .map(|v| v[0])
                .chain([s.joints_rad[0]])
            {
                turn += (q - at).abs();
                at = q;
            }
            return turn.to_degrees();
        }
        q_before = Some(s.joints_rad[0]);
    }
    panic!("no transfer move");
}

/// A 280 mm transfer over a low wall. The nearest joint solution's
/// direct move hits the wall; a farther one's is free but turns the base by more than
/// 90° (over the robot's head). The planned path to the near one is quicker and wins.
#[test]
fn the_cheapest_planned_path_beats_a_free_direct_base_turn() {
    let c = check_file(LOW_WALL, None);
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    let turn = transfer_base_turn_deg(&c);
    assert!(turn < 30.0, "base turn {turn:.1}°");
    assert!(!planned(&c).is_empty());
    // With a budget too small to find the way over the wall, the free direct move to the
    // far branch is what is left: the long base turn this test is about.
    let text = std::fs::read_to_string(LOW_WALL).unwrap().replace(
        "cell low_wall_cell {",
        "cell low_wall_cell {\n    planning budget 1",
    );
    let c = check_text(&text);
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    assert!(planned(&c).is_empty());
    let turn = transfer_base_turn_deg(&c);
    assert!(turn > 90.0, "base turn {turn:.1}°");
}

#[test]
fn the_planning_budget_is_a_whole_number_of_samples() {
    let base = std::fs::read_to_string(WALL).unwrap();
    let with = |line: &str| {
        let text = base.replace(
            "cell wall_cell {",
            &format!("cell wall_cell {{\n    {line}"),
        );
        check_text(&text)
            .diagnostics
            .iter()
            .map(|d| d.code.0)
            .collect::<Vec<_>>()
    };
    assert_eq!(with("planning budget 3000"), Vec::<&str>::new());
    assert_eq!(with("planning budget 0"), ["E0307"]);
    assert_eq!(with("planning budget 2.5"), ["E0307"]);
    assert_eq!(with("planning 3000"), ["E0304"]);
    assert_eq!(
        with("planning budget 3000\n    planning budget 10"),
        ["E0202"]
    );
}
