//! Physical validity (docs/language.md, *Physical validity*): the tolerance, `fixed`,
//! `on BENCH` without `at`, true shapes in the checks and in collisions, and a property
//! test over random cells: what `check` accepts runs in the simulator, and the simulated
//! world after every task has every object supported and no two overlapping — by the
//! runtime's own assertion and by an independent box-by-box oracle.

use robotc::driver;
use robotc_cell::physics;
use robotc_geometry::rng::SplitMix64;
use robotc_runtime::{simulate, Faults, Quiet, Setup, SourceLoc};
use robotc_sema::model::Program;

fn codes(text: &str) -> Vec<&'static str> {
    let loaded = driver::load_str("physics.robo", text);
    driver::check(&loaded, None)
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code.0)
        .collect()
}

const LAB: &str = "cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
";

fn lab(rest: &str) -> String {
    format!("{LAB}{rest}\n}}\n")
}

#[test]
fn the_tolerance_is_half_a_millimetre_unless_the_cell_says_otherwise() {
    // 1 mm above the top face: hovering by default, resting with a 2 mm tolerance.
    let gap = "    object b: block on table at [0, 0, 21] mm";
    assert_eq!(codes(&lab(gap)), ["E0720"]);
    assert_eq!(
        codes(&lab(&format!("    tolerance 2 mm\n{gap}"))),
        Vec::<&str>::new()
    );
    // 0.4 mm is within the default.
    assert!(codes(&lab("    object b: block on table at [0, 0, 20.4] mm")).is_empty());
    // A tolerance must be a positive length.
    assert_eq!(codes(&lab("    tolerance 0 mm")), ["E0307"]);
}

#[test]
fn on_a_bench_without_at_is_centred_on_its_top_face() {
    let loaded = driver::load_str("physics.robo", &lab("    object b: block on table"));
    let c = driver::check(&loaded, None);
    assert!(
        c.diagnostics.iter().all(|d| !d.is_error()),
        "{:?}",
        c.diagnostics
    );
    let (poses, _) = physics::declared(&c.program);
    let b = c.program.object_named("b").unwrap();
    let t = poses[b].translation.vector;
    assert!((t.x - 0.55).abs() < 1e-12 && t.y.abs() < 1e-12, "{t:?}");
    assert!((t.z - 0.02).abs() < 1e-12, "{t:?}");
}

#[test]
fn fixed_objects_need_no_support_but_still_must_not_overlap() {
    let shelf = "    object shelf: misc at [550, 0, 600] mm { size [300, 200, 20] mm; fixed }";
    assert!(codes(&lab(shelf)).is_empty());
    let unfixed = "    object shelf: misc at [550, 0, 600] mm { size [300, 200, 20] mm }";
    assert_eq!(codes(&lab(unfixed)), ["E0720"]);
    let through = "    object plate: misc at [550, 0, 10] mm { size [100, 100, 20] mm; fixed }";
    assert_eq!(codes(&lab(through)), ["E0725"]);
}

#[test]
fn a_fixed_part_is_never_picked_and_any_passes_over_it() {
    let cell = "    object jig1: block on table at [0, 120, 20] mm { fixed }
    object b: block on table at [0, -120, 20] mm
}
";
    let task = |body: &str| format!("{LAB}{cell}\ntask t {{\n    {body}\n}}\n");
    assert_eq!(codes(&task("pick jig1")), ["E0728"]);
    // Through a user skill that picks, too.
    let via = format!(
        "{LAB}{cell}\nskill lift(o: part) {{\n    requires hand_empty\n    ensures holding(o)\n    pick o\n}}\n\ntask t {{\n    lift jig1\n}}\n"
    );
    assert_eq!(codes(&via), ["E0728"]);
    // `any` takes the loose block, whichever order the candidates come in.
    let loaded = driver::load_str("physics.robo", &task("pick any block"));
    let c = driver::check(&loaded, None);
    assert!(
        c.diagnostics.iter().all(|d| !d.is_error()),
        "{:?}",
        c.diagnostics
    );
    let steps = &c.ir.tasks[0].steps;
    let b = c.program.object_named("b").unwrap();
    assert!(
        steps[0].motions.iter().any(|m| matches!(
            m.motion,
            robotc_sema::ir::Motion::Attach { object } if object == b
        )),
        "{:?}",
        steps[0].motions
    );
}

#[test]
fn a_stable_stack_and_a_bridge_are_accepted() {
    let stack = "    object a: block on table at [0, 0, 20] mm
    object b: block on a at [10, 0, 0] mm
    object c: block on b at [-10, 0, 0] mm";
    assert!(codes(&lab(stack)).is_empty());
    // A plate over two blocks: its centre of mass between them, each block loaded at
    // its contact.
    let bridge = "    object a: block on table at [-60, 0, 20] mm
    object b: block on table at [60, 0, 20] mm
    object plate: misc on a at [60, 0, 0] mm { size [160, 40, 10] mm; mass 200 g }";
    assert!(codes(&lab(bridge)).is_empty());
    // Declared on the table it does not touch, the plate is said to rest on a block: the
    // symbolic checks would take both blocks for clear.
    let on_table = bridge.replace(
        "misc on a at [60, 0, 0] mm",
        "misc on table at [0, 0, 60] mm",
    );
    assert_eq!(codes(&lab(&on_table)), ["E0729"]);
    // Without the second block the plate tips over the first.
    let lone = "    object a: block on table at [-60, 0, 20] mm
    object plate: misc on a at [60, 0, 0] mm { size [160, 40, 10] mm; mass 200 g }";
    assert_eq!(codes(&lab(lone)), ["E0723"]);
}

#[test]
fn cylinders_are_round_in_the_checks() {
    // Two cans whose bounding squares overlap at the corner but whose discs do not.
    let cans = "    kind can: part { shape cylinder; size [60, 60, 110] mm; mass 150 g }
    object c1: can on table at [0, 0, 20] mm
    object c2: can on table at [50, 50, 20] mm";
    assert!(codes(&lab(cans)).is_empty());
    // Nearer, the discs overlap too: 60 - 42.4 = 17.6 mm.
    let near = cans.replace("[50, 50, 20]", "[30, 30, 20]");
    assert_eq!(codes(&lab(&near)), ["E0725"]);
    // A cylinder whose square corner is over the edge but whose disc is not.
    let edge = "    kind can: part { shape cylinder; size [60, 60, 110] mm; mass 150 g }
    object c1: can on table at [225, 375, 20] mm";
    assert!(codes(&lab(edge)).is_empty());
}

/// The regions example's cell with `move any cylinder to goal` then a pick of what was
/// placed: the cylinder in the region stands on the table, and picking it again touches
/// the table only at its bottom face, no collision.
#[test]
fn a_cylinder_placed_in_a_region_is_picked_again_without_a_false_collision() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/regions/main.robo");
    let text = std::fs::read_to_string(path).unwrap();
    let end = text.find("\n// Any cylinder").unwrap();
    let program = format!(
        "{}\ntask again {{\n    move can1 to goal\n    pick can1\n    place can1 at goal\n    move can2 to goal\n}}\n",
        &text[..end]
    );
    let loaded = driver::load_str("again.robo", &program);
    let c = driver::check(&loaded, Some("again"));
    assert!(
        c.diagnostics.iter().all(|d| !d.is_error()),
        "{:#?}",
        c.diagnostics
    );
    let task = &c.ir.tasks[0];
    let outcome = run(&c.program, task);
    assert!(outcome.0.is_none(), "{:?}", outcome.0);
}

fn run(
    p: &Program,
    task: &robotc_sema::ir::TaskIr,
) -> (Option<String>, Vec<robotc_geometry::Pose>) {
    let faults = Faults::default();
    let locate = |_: &robotc_sema::ir::Step| SourceLoc {
        file: String::new(),
        line: 0,
    };
    let o = simulate(
        &Setup {
            program: p,
            task,
            robot: None,
            faults: &faults,
            inputs: robotc_runtime::Inputs::NONE,
            locate: &locate,
        },
        &mut Quiet,
    )
    .expect("the run starts");
    let poses = (0..p.objects.len()).map(|i| o.scene.pose(p, i)).collect();
    (o.report.stopped.clone(), poses)
}

/// The oracle for upright boxes without rotation: intervals per axis.
fn boxes_overlap(a: ([f64; 3], [f64; 3]), b: ([f64; 3], [f64; 3]), tol: f64) -> bool {
    (0..3).all(|k| {
        let lo = a.0[k].max(b.0[k]);
        let hi = a.1[k].min(b.1[k]);
        hi - lo > tol
    })
}

fn extent(p: &Program, o: usize, at: &robotc_geometry::Pose) -> ([f64; 3], [f64; 3]) {
    let s = p.objects[o].size();
    let t = at.translation.vector;
    (
        [t.x - s[0] / 2.0, t.y - s[1] / 2.0, t.z],
        [t.x + s[0] / 2.0, t.y + s[1] / 2.0, t.z + s[2]],
    )
}

/// Random cells: blocks of random sizes at random places on the table (some on others,
/// some at random heights), and a task that moves a random accepted block to a free slot
/// and stacks another on it. What `check` accepts must run to its end in the simulator
/// (which asserts the physical checker after every skill), and its final world must pass
/// an independent oracle: no two boxes' intervals overlap on all three axes, and every
/// box's bottom is on the floor or on the top of a box under it.
#[test]
fn random_accepted_cells_stay_physical_in_the_simulator() {
    let mut rng = SplitMix64::new(0x000b_1ec7);
    let (mut accepted, mut refused) = (0, 0);
    for i in 0..40 {
        let mut cell = String::from(LAB);
        cell.push_str(
            "    object tray: misc on table at [0, 200, 20] mm {\n        size [300, 100, 10] mm\n        slots T grid 1 x 3 pitch 90 mm at [0, 0, 10] mm\n    }\n",
        );
        let n = 2 + (rng.next_u64() % 3) as usize;
        for k in 0..n {
            let size = 30 + rng.next_u64() % 30;
            let x = (rng.next_u64() % 300) as i64 - 150;
            let y = (rng.next_u64() % 300) as i64 - 250;
            // Mostly on the table, sometimes a few millimetres off, sometimes on the block
            // before.
            let placement = match rng.next_u64() % 6 {
                0 if k > 0 => format!("on b{} at [0, 0, {}] mm", k - 1, 0),
                1 => format!("on table at [{x}, {y}, {}] mm", 20 + rng.next_u64() % 4),
                _ => format!("on table at [{x}, {y}, 20] mm"),
            };
            cell.push_str(&format!(
                "    object b{k}: part {placement} {{ size [{size}, {size}, 40] mm; mass 50 g; stackable }}\n"
            ));
        }
        let task = format!(
            "task t {{\n    move b{} to tray.T{}\n}}\n",
            rng.next_u64() % n as u64,
            1 + rng.next_u64() % 3
        );
        let text = format!("{cell}}}\n{task}");
        let loaded = driver::load_str(&format!("random{i}.robo"), &text);
        let c = driver::check(&loaded, None);
        if c.diagnostics.iter().any(|d| d.is_error()) {
            refused += 1;
            continue;
        }
        accepted += 1;
        let p = &c.program;
        let tol = p.tolerance();
        for task in &c.ir.tasks {
            let (stopped, poses) = run(p, task);
            assert!(stopped.is_none(), "{text}\nstopped: {stopped:?}");
            let final_world = task.final_world();
            let present: Vec<usize> = (0..p.objects.len())
                .filter(|&o| p.objects[o].props.size.is_some())
                .collect();
            for (ia, &a) in present.iter().enumerate() {
                let ea = extent(p, a, &poses[a]);
                for &b in &present[ia + 1..] {
                    let eb = extent(p, b, &poses[b]);
                    assert!(
                        !boxes_overlap(ea, eb, tol),
                        "{text}\n{} and {} overlap",
                        p.objects[a].name,
                        p.objects[b].name
                    );
                }
                let on_floor = ea.0[2].abs() <= tol;
                let on_box = present.iter().any(|&b| {
                    let eb = extent(p, b, &poses[b]);
                    b != a
                        && (eb.1[2] - ea.0[2]).abs() <= tol
                        && (0..2).all(|k| ea.0[k].max(eb.0[k]) < ea.1[k].min(eb.1[k]))
                });
                assert!(
                    on_floor || on_box,
                    "{text}\n{} rests on nothing",
                    p.objects[a].name
                );
            }
            let state = physics::State {
                poses: &poses,
                loc: &final_world.loc,
                facts: &final_world.facts,
            };
            assert_eq!(physics::check(p, &state), vec![], "{text}");
        }
    }
    eprintln!("{accepted} random cells accepted and run, {refused} refused");
    assert!(
        accepted >= 5 && refused >= 5,
        "{accepted} accepted, {refused} refused"
    );
}

/// The cell of the kept-check property: a table with a palette of nine slots and a goal
/// region, a fixed jig, `blocks` stackable blocks (every third a can), declared in the
/// slots, on each other and on the table.
fn kept_check_cell(blocks: usize) -> String {
    let mut s = String::from(
        "    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
    }
    region spot on table at [0, 250, 20] mm { size [60, 60, 0] mm }
    object jig: block on table at [-150, 250, 20] mm { fixed }
    kind can: part { shape cylinder; size [40, 40, 60] mm; mass 80 g; stackable }
",
    );
    for k in 0..blocks {
        let kind = if k % 3 == 2 { "can" } else { "block" };
        let place = match k {
            0..=8 => format!("in palette.L{}", k + 1),
            _ if k % 2 == 0 => format!("on b{}", k - 9),
            _ => format!("on table at [{}, 300, 20] mm", 200 - 45 * (k as i64 - 9)),
        };
        s.push_str(&format!("    object b{k}: {kind} {place}\n"));
    }
    lab(&s)
}

/// One random sequence of `steps` states of the cell, each a few objects moved from the
/// last (sometimes many, so the kept check's sweep is used too; sometimes a fastening
/// made or undone, which starts the kept check afresh): onto, into, leaning out from,
/// beside, tilted on or above another object or the floor, held, absent, in a slot or the region. Returns the
/// codes the states violate, after asserting at every state that the kept check reports
/// the violations a fresh check does.
fn kept_check_sequence(p: &Program, seed: u64, steps: usize) -> Result<Vec<&'static str>, String> {
    use robotc_sema::model::{Pred, Term};
    use robotc_sema::world::{FactEntry, Loc, World};
    let mut rng = SplitMix64::new(seed);
    let (mut poses, w) = physics::declared(p);
    let World {
        mut loc, mut facts, ..
    } = w;
    let n = p.objects.len();
    let mut kept = physics::Bodies::default();
    let mut seen = Vec::new();
    for step in 0..steps {
        let pick = |rng: &mut SplitMix64, k: usize| (rng.next_u64() % k as u64) as usize;
        let count = match pick(&mut rng, 10) {
            0 => n,
            1 | 2 => 2 + pick(&mut rng, 3),
            _ => 1,
        };
        for _ in 0..count {
            let o = pick(&mut rng, n);
            let x = pick(&mut rng, n);
            let at = poses[x].translation.vector;
            let size = p.objects[x].size();
            let top = at.z + size[2];
            let noise = [0.0, 0.0, 0.0, 3e-4, -3e-4, 2e-3, -2e-3, -0.01][pick(&mut rng, 8)];
            let tilt = if pick(&mut rng, 8) == 0 { 0.4 } else { 0.0 };
            let yaw = rng.range(-3.2, 3.2);
            let spread = 0.6 * size[0].max(0.02);
            let lean = pick(&mut rng, 6) == 0;
            let yaw = if lean { 0.0 } else { yaw };
            let xyz = match pick(&mut rng, 6) {
                // Leaning out along x, upright: a tower of them tips.
                _ if lean => [at.x + 0.45 * size[0], at.y, top],
                // Beside it, on the floor.
                0 => [
                    at.x + rng.range(-0.1, 0.1),
                    at.y + rng.range(-0.1, 0.1),
                    noise,
                ],
                // Where it is: only its location changes.
                1 => {
                    let t = poses[o].translation.vector;
                    [t.x, t.y, t.z]
                }
                _ => [
                    at.x + rng.range(-spread, spread),
                    at.y + rng.range(-spread, spread),
                    top + noise,
                ],
            };
            poses[o] = robotc_geometry::pose::from_xyz_rpy(xyz, [tilt, 0.0, yaw]);
            loc[o] = match pick(&mut rng, 9) {
                0 => Loc::Held,
                1 => Loc::Absent,
                2 if !p.slots.is_empty() => Loc::Slot(pick(&mut rng, p.slots.len())),
                3 if !p.regions.is_empty() => Loc::Region(pick(&mut rng, p.regions.len())),
                4 => Loc::Fixed,
                _ => Loc::On(x),
            };
        }
        if pick(&mut rng, 12) == 0 {
            let (a, b) = (pick(&mut rng, n), pick(&mut rng, n));
            let fastening = |f: &FactEntry| matches!(f.pred, Pred::Fastened(..));
            if facts.iter().any(fastening) {
                facts.retain(|f| !fastening(f));
            } else {
                facts.push(FactEntry {
                    pred: Pred::Fastened(Term::Object(a), Term::Object(b)),
                    since: None,
                });
            }
        }
        let state = physics::State {
            poses: &poses,
            loc: &loc,
            facts: &facts,
        };
        let fresh = physics::check(p, &state);
        let incremental = physics::check_kept(p, &state, &mut kept);
        if incremental != fresh {
            return Err(format!(
                "seed {seed}, state {step}: kept {incremental:?}\nfresh {fresh:?}"
            ));
        }
        seen.extend(fresh.iter().map(|v| v.code().0));
    }
    seen.sort_unstable();
    seen.dedup();
    Ok(seen)
}

fn kept_check_program(blocks: usize) -> Program {
    driver::check(
        &driver::load_str("kept.robo", &kept_check_cell(blocks)),
        None,
    )
    .program
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 48,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// 48 random cells of 2 to 29 blocks, each through 40 random states: the kept check
    /// (what the verifier and the simulator use from step to step) reports exactly the
    /// violations, amounts and order of a fresh check of the same state.
    #[test]
    fn a_kept_check_reports_what_a_fresh_one_does(
        blocks in 2usize..30,
        seed in proptest::prelude::any::<u64>(),
    ) {
        let p = kept_check_program(blocks);
        let result = kept_check_sequence(&p, seed, 40);
        proptest::prop_assert!(result.is_ok(), "{}", result.unwrap_err());
    }
}

/// The sequences of the property above reach every kind of violation, so it compares
/// more than empty lists.
#[test]
fn kept_check_sequences_reach_every_violation() {
    let mut seen = Vec::new();
    for seed in 0..24 {
        let p = kept_check_program(4 + seed as usize);
        seen.extend(kept_check_sequence(&p, seed, 40).unwrap());
    }
    seen.sort_unstable();
    seen.dedup();
    let want = [
        "E0720", "E0721", "E0722", "E0723", "E0724", "E0725", "E0726", "E0729",
    ];
    assert_eq!(seen, want);
}

/// Whether the robot's base stands on an object: the distance test in front of the exact
/// one never turns a base on it away (random objects' poses, bases near their boxes).
#[test]
fn what_carries_the_robot_is_found_past_the_distance_test() {
    let p = kept_check_program(12);
    let mut rng = SplitMix64::new(25);
    let mut on = 0;
    for _ in 0..200_000 {
        let o = (rng.next_u64() % p.objects.len() as u64) as usize;
        let Some(s) = p.objects[o].props.size else {
            continue;
        };
        let rpy = [
            rng.range(-3.2, 3.2),
            rng.range(-3.2, 3.2),
            rng.range(-3.2, 3.2),
        ];
        let at = robotc_geometry::pose::from_xyz_rpy(
            [
                rng.range(-2.0, 2.0),
                rng.range(-2.0, 2.0),
                rng.range(-1.0, 1.0),
            ],
            rpy,
        );
        // A base within a box around the object's, in its frame.
        let local = nalgebra::Point3::new(
            rng.range(-1.0, 1.0) * (s[0] / 2.0 + 0.06),
            rng.range(-1.0, 1.0) * (s[1] / 2.0 + 0.06),
            rng.range(-0.02, s[2] + 0.06),
        );
        let base = robotc_geometry::pose::from_xyz_rpy((at * local).coords.into(), [0.0; 3]);
        let exact = {
            let l = at.inverse_transform_point(&nalgebra::Point3::from(base.translation.vector));
            l.x.abs() <= s[0] / 2.0 + 0.05
                && l.y.abs() <= s[1] / 2.0 + 0.05
                && l.z >= -0.01
                && l.z <= s[2] + 0.05
        };
        assert_eq!(
            robotc_cell::poses::supports_robot(&p, o, &at, &base),
            exact,
            "{local:?}"
        );
        on += exact as usize;
    }
    assert!(on > 50_000, "{on}");
}

/// A scene graph's revision keys what the simulator keeps between worlds: after random
/// re-parentings, removals, arrivals, moves of the TCP and restores of earlier clones, a
/// revision seen before comes with the same locations and the same poses (of the objects
/// that do not follow the TCP), and every change of a node gives a revision not seen before.
#[test]
fn a_scene_graph_revision_stands_for_its_nodes() {
    use robotc_runtime::scene_graph::{Frame, SceneGraph};
    use std::collections::HashMap;
    let p = kept_check_program(14);
    let n = p.objects.len();
    let mut rng = SplitMix64::new(7);
    let random_pose = |rng: &mut SplitMix64| {
        robotc_geometry::pose::from_xyz_rpy(
            [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(0.0, 1.0),
            ],
            [0.0, 0.0, rng.range(-3.2, 3.2)],
        )
    };
    let mut scene = SceneGraph::new(&p, random_pose(&mut rng));
    let mut snapshots = vec![scene.clone()];
    let mut seen = HashMap::new();
    let (mut repeats, mut changes) = (0, 0);
    for round in 0..2_000 {
        let o = (rng.next_u64() % n as u64) as usize;
        let x = (rng.next_u64() % n as u64) as usize;
        let before = scene.revision();
        let changed = match rng.next_u64() % 8 {
            0 => {
                scene.tcp = random_pose(&mut rng);
                false
            }
            1 => {
                scene.remove(o);
                true
            }
            2 => {
                scene.arrive(o);
                true
            }
            3 => {
                snapshots.push(scene.clone());
                false
            }
            4 => {
                let k = (rng.next_u64() % snapshots.len() as u64) as usize;
                scene = snapshots[k].clone();
                false
            }
            r => {
                let frame = match r {
                    5 => Frame::Object(x),
                    6 => Frame::Slot((rng.next_u64() % p.slots.len() as u64) as usize),
                    _ => Frame::Gripper,
                };
                let at = random_pose(&mut rng);
                scene.place(&p, o, frame, &at)
            }
        };
        if changed {
            assert!(!seen.contains_key(&scene.revision()), "round {round}");
            changes += 1;
        } else if scene.revision() == before {
            repeats += 1;
        }
        let state: Vec<_> = (0..n)
            .map(|o| {
                let pose = (!scene.follows_tcp(&p, o)).then(|| scene.pose(&p, o));
                (scene.loc(o), scene.removed(o), pose)
            })
            .collect();
        let want = seen
            .entry(scene.revision())
            .or_insert_with(|| state.clone());
        assert_eq!(*want, state, "round {round}");
    }
    assert!(repeats > 100 && changes > 500, "{repeats} {changes}");
}

/// An obstacle set brought from scene to scene by `place_obstacles_since` (only the objects
/// at another pose than last time looked at) holds what one placed afresh holds: the same
/// slots, and the robot meets the same first contact at random configurations.
#[test]
fn obstacles_placed_since_the_last_scene_are_those_placed_afresh() {
    let p = kept_check_program(10);
    let (model, tool) = robotc_cell::robot_models(&p.robots[0], None).unwrap();
    let base = robotc_geometry::pose::from_xyz_rpy([0.0, 0.0, 0.0], [0.0, 0.0, 0.3]);
    let (declared, _) = physics::declared(&p);
    let mut rng = SplitMix64::new(11);
    let mut kept = robotc_geometry::Obstacles::new();
    let mut last: Option<Vec<(usize, robotc_geometry::Pose)>> = None;
    let mut poses = declared.clone();
    let mut contacts = 0;
    for round in 0..60 {
        for _ in 0..1 + rng.next_u64() % 4 {
            let o = (rng.next_u64() % p.objects.len() as u64) as usize;
            let t = declared[o].translation.vector;
            poses[o] = robotc_geometry::pose::from_xyz_rpy(
                [
                    t.x - rng.range(0.0, 0.4),
                    t.y + rng.range(-0.2, 0.2),
                    t.z + rng.range(0.0, 0.4),
                ],
                [0.0, 0.0, rng.range(-3.2, 3.2)],
            );
        }
        let objects: Vec<_> = (0..p.objects.len())
            .filter(|_| !rng.next_u64().is_multiple_of(8))
            .map(|o| (o, poses[o]))
            .collect();
        robotc_cell::place_obstacles_since(&p, &base, &mut kept, &objects, last.as_deref());
        let mut fresh = robotc_geometry::Obstacles::new();
        robotc_cell::place_obstacles(&p, &base, &mut fresh, &objects);
        for o in 0..p.objects.len() {
            assert_eq!(
                kept.occupied(o),
                fresh.occupied(o),
                "round {round}, slot {o}"
            );
        }
        let a = robotc_cell::kept_collision_world(&model, tool.as_ref(), kept.clone().into());
        let b = robotc_cell::kept_collision_world(&model, tool.as_ref(), fresh.into());
        for _ in 0..50 {
            let q: Vec<f64> = model
                .joints
                .iter()
                .map(|j| rng.range(j.limits.lower.max(-2.0), j.limits.upper.min(2.0)))
                .collect();
            let (x, y) = (
                a.first_collision(&q, None, &[]),
                b.first_collision(&q, None, &[]),
            );
            contacts += matches!(x, Ok(Some(_))) as usize;
            assert_eq!(format!("{x:?}"), format!("{y:?}"), "round {round}");
        }
        last = Some(objects);
    }
    assert!(contacts > 100, "{contacts}");
}
