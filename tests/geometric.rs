//! Geometric verification: programs moved out of reach, into a collision or over the
//! payload fail `check` at the user's statement; accepted programs carry their joint
//! solutions in the IR.

fn palette_with(edit: impl Fn(String) -> String) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/palette/main.robo");
    edit(std::fs::read_to_string(path).unwrap())
}

fn check(text: &str) -> robotc_sema::Compilation {
    let loaded = robotc::driver::load_str("main.robo", text);
    robotc::driver::check(&loaded, None)
}

fn codes(c: &robotc_sema::Compilation) -> Vec<&'static str> {
    c.diagnostics.iter().map(|d| d.code.0).collect()
}

fn line_of(text: &str, c: &robotc_sema::Compilation) -> usize {
    let span = c.diagnostics[0]
        .primary_span()
        .expect("a located diagnostic");
    text[..span.start as usize].lines().count()
}

#[test]
fn a_slot_moved_out_of_reach_is_rejected_with_the_distance() {
    let text =
        palette_with(|s| s.replace("slot L10 at [0, 260, 10] mm", "slot L10 at [0, 700, 10] mm"));
    let c = check(&text);
    // One error per task that moves to L10 (warmup, sort, and main through sort).
    assert!(
        !c.diagnostics.is_empty() && codes(&c).iter().all(|c| *c == "E0701"),
        "{:#?}",
        c.diagnostics
    );
    let d = &c.diagnostics[0];
    assert!(
        d.message.contains("out of reach for arm (abb_irb140)"),
        "{}",
        d.message
    );
    assert!(d.message.contains("the reach is"), "{}", d.message);
    assert!(
        d.help.as_deref().unwrap_or("").contains("closer"),
        "{:?}",
        d.help
    );
    // Reported at the user's statement (the first move to L10), not inside the stdlib.
    let line = text.lines().nth(line_of(&text, &c) - 1).unwrap();
    assert!(line.contains("to palette.L10"), "{line}");
}

#[test]
fn an_obstacle_in_the_path_is_a_collision() {
    // A tall post between the grid and L10.
    let text = palette_with(|s| {
        s.replace(
            "    // A scrambled start",
            "    object post: misc on palette at [0, 190, 10] mm { size [300, 40, 400] mm }\n    // A scrambled start",
        )
    });
    let c = check(&text);
    assert!(
        !c.diagnostics.is_empty() && codes(&c).iter().all(|c| *c == "E0705"),
        "{:#?}",
        c.diagnostics
    );
    assert!(
        c.diagnostics[0].message.contains("hits post"),
        "{}",
        c.diagnostics[0].message
    );
    assert!(
        c.diagnostics[0].message.contains('%'),
        "{}",
        c.diagnostics[0].message
    );
}

#[test]
fn a_part_heavier_than_the_payload_is_rejected() {
    let text = palette_with(|s| s.replace("mass 60 g", "mass 5.5 kg"));
    let c = check(&text);
    assert!(
        !c.diagnostics.is_empty() && codes(&c).iter().all(|c| *c == "E0706"),
        "{:#?}",
        c.diagnostics
    );
    let m = &c.diagnostics[0].message;
    assert!(m.contains("rated payload is 6.00 kg"), "{m}");
    assert!(m.contains("5.50 kg"), "{m}");
}

#[test]
fn an_unreachable_region_has_no_placement() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/regions/main.robo");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "region goal on table at [0, 0, 200] mm",
        "region goal on table at [0, 0, 1500] mm",
    );
    let c = check(&text);
    assert!(
        !c.diagnostics.is_empty() && codes(&c).iter().all(|c| *c == "E0707"),
        "{:#?}",
        c.diagnostics
    );
}

#[test]
fn every_targeted_motion_of_every_example_has_a_verified_solution() {
    for ex in [
        "palette",
        "regions",
        "die_assembly",
        "handover",
        "screw_nut",
    ] {
        let path = format!("{}/examples/{ex}/main.robo", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        let c = check(&text);
        assert!(c.diagnostics.is_empty(), "{ex}: {:#?}", c.diagnostics);
        let model_name = &c.program.robots[0].model;
        let model = robotc_geometry::RobotModel::shipped(model_name).unwrap();
        for t in &c.ir.tasks {
            for s in &t.steps {
                for m in &s.motions {
                    let needs = matches!(
                        m.motion,
                        robotc_sema::ir::Motion::Approach { .. }
                            | robotc_sema::ir::Motion::MoveJoint { .. }
                            | robotc_sema::ir::Motion::MoveLinear { .. }
                            | robotc_sema::ir::Motion::GuardedMove { .. }
                            | robotc_sema::ir::Motion::Retract { .. }
                            // A thread feed is a verified linear move too.
                            | robotc_sema::ir::Motion::Rotate { feed: Some(_), .. }
                    );
                    assert_eq!(
                        m.solution.is_some(),
                        needs,
                        "{ex} {}: {:?}",
                        t.name,
                        m.motion
                    );
                    if let Some(sol) = &m.solution {
                        // Independent re-check: forward kinematics of the stored joints gives
                        // the stored flange pose.
                        assert!(model.within_limits(&sol.joints_rad, 1e-9));
                        let fk = model.fk(&sol.joints_rad).unwrap();
                        let p = sol.flange_in_base.position_m;
                        let d = (fk.translation.vector - nalgebra::Vector3::new(p[0], p[1], p[2]))
                            .norm();
                        assert!(d < 1e-5, "{ex}: FK differs by {d} m");
                    }
                }
            }
        }
    }
}

#[test]
fn retargeting_verifies_the_palette_for_the_other_robots() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/palette/main.robo");
    let text = std::fs::read_to_string(path).unwrap();
    let loaded = robotc::driver::load_str("main.robo", &text);
    for robot in ["ur5e", "kuka_iiwa14"] {
        let c = robotc::driver::check_for_robot(&loaded, Some("sort"), Some(robot));
        assert!(c.diagnostics.is_empty(), "{robot}: {:#?}", c.diagnostics);
        let sol = c.ir.tasks[0].steps[0]
            .motions
            .iter()
            .find_map(|m| m.solution.as_ref())
            .unwrap();
        let dof = if robot == "kuka_iiwa14" { 7 } else { 6 };
        assert_eq!(sol.joints_rad.len(), dof);
    }
}

/// A robot stands on the floor, upright, or on a face of a declared object, its z axis out
/// of that face (a pedestal's top, a beam's underside, a wall); anywhere else it is held by
/// something the cell does not model (E0751).
#[test]
fn a_robot_stands_on_the_floor_or_on_a_declared_face() {
    let cell = |robot: &str, objects: &str| {
        format!(
            "cell c {{\n    robot arm: ur5e at {robot} {{\n        tool hand: robotiq_hand_e\n    }}\n    object bench1: bench at [450, 0, 0] mm {{\n        size [400, 600, 200] mm\n        slot a at [0, -100, 200] mm\n        slot b at [0, 100, 200] mm\n    }}\n    kind block: part {{ size [40, 40, 40] mm; mass 60 g }}\n    object block1: block in bench1.a\n{objects}}}\n\ntask shift {{\n    move block1 to bench1.b\n}}\n"
        )
    };
    let pedestal = "    object pedestal: bench at [0, 0, 0] mm { size [200, 200, 200] mm }\n";
    let beam = "    object beam: misc at [0, 0, 1200] mm { size [300, 300, 100] mm }\n";
    let wall = "    object wall: misc at [-150, 0, 0] mm { size [100, 800, 1200] mm }\n";
    let on = |robot: &str, objects: &str| {
        let text = cell(robot, objects);
        codes(&check(&text)).contains(&"E0751")
    };
    // Supported.
    assert!(!on("[0, 0, 0] mm", ""), "on the floor");
    assert!(!on("[0, 0, 200] mm", pedestal), "on a pedestal");
    assert!(
        !on("[50, -40, 200] mm", pedestal),
        "off centre on the pedestal's top"
    );
    assert!(
        !on("[0, 0, 1200] mm rot [180, 0, 0] deg", beam),
        "under a beam"
    );
    assert!(
        !on("[-100, 0, 600] mm rot [0, 90, 0] deg", wall),
        "on a wall"
    );
    // Held by nothing the cell declares.
    assert!(on("[0, 0, 200] mm", ""), "in mid-air");
    assert!(on("[0, 0, 205] mm", pedestal), "5 mm above the pedestal");
    assert!(on("[0, 300, 200] mm", pedestal), "beside the pedestal");
    assert!(on("[0, 0, -50] mm", ""), "below the floor");
    assert!(
        on("[0, 0, 0] mm rot [180, 0, 0] deg", ""),
        "upside down on the floor"
    );
    assert!(on("[0, 0, 1200] mm", beam), "upright on a beam's underside");
    assert!(on("[-100, 0, 600] mm", wall), "upright against a wall");
    // The diagnostic names the robot and the height, at the robot's declaration.
    let text = cell("[0, 0, 200] mm", "");
    let c = check(&text);
    let d = c.diagnostics.iter().find(|d| d.code.0 == "E0751").unwrap();
    assert!(
        d.message.contains("robot `arm` (ur5e)") && d.message.contains("200 mm above the floor"),
        "{}",
        d.message
    );
    assert_eq!(line_of(&text, &c), 2);
}
