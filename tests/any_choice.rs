//! `any KIND` choices resolved by geometric verification (issue 3, item 7): a candidate
//! that cannot be executed is passed over for one that can, what worked before is tried
//! first, and every consumer of the IR (check, ir, build, run, the REPL) sees the choice.

use robotc::driver;
use robotc_sema::world::Loc;

const FAR_FIRST: &str = "tests/any/far_first.robo";

fn checked(task: &str) -> (driver::Loaded, robotc_sema::Compilation) {
    let loaded = driver::load(&[FAR_FIRST.into()]).expect("readable");
    let c = driver::check(&loaded, Some(task));
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    (loaded, c)
}

fn name(c: &robotc_sema::Compilation, o: usize) -> &str {
    &c.program.objects[o].name
}

#[test]
fn a_first_candidate_out_of_reach_is_passed_over_for_one_that_works() {
    let (_, c) = checked("one");
    let step = &c.ir.tasks[0].steps[0];
    // Lowering's first candidate is far_can; verification chose can1 and says why not
    // far_can.
    let choice = &step.choices[0];
    assert_eq!(name(&c, choice.candidates[0]), "far_can");
    assert_eq!(name(&c, choice.object), "can1");
    assert_eq!(step.args[0], robotc_sema::ir::Value::Object(choice.object));
    assert_eq!(step.rejected.len(), 1, "{:?}", step.rejected);
    assert_eq!(name(&c, step.rejected[0].objects[0]), "far_can");
    assert!(
        step.rejected[0].reason.contains("out of reach")
            && step.rejected[0].reason.contains("reach is 817 mm"),
        "{}",
        step.rejected[0].reason
    );
    // The symbolic world follows the choice: can1 is in the goal region, far_can stays.
    let post = &step.post;
    assert!(matches!(post.loc[choice.object], Loc::Region(_)));
    assert!(matches!(post.loc[choice.candidates[0]], Loc::Slot(_)));
    // And every motion is verified for can1.
    assert!(step
        .motions
        .iter()
        .all(|m| m.motion.target().is_none() || m.solution.is_some()));
}

#[test]
fn check_ir_and_build_agree_on_the_choice() {
    let bin = env!("CARGO_BIN_EXE_robotc");
    let check = std::process::Command::new(bin)
        .args(["check", FAR_FIRST])
        .output()
        .unwrap();
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let ir = std::process::Command::new(bin)
        .args(["ir", FAR_FIRST, "--task", "one"])
        .output()
        .unwrap();
    let ir = String::from_utf8_lossy(&ir.stdout);
    assert!(ir.contains("step 1 move(can1, goal)"), "{ir}");
    assert!(
        ir.contains("    rejected: far_can (far_can is out of reach"),
        "{ir}"
    );
    assert!(ir.contains("    choice: o = can1"), "{ir}");
    let out = std::env::temp_dir().join(format!("robotc-any-build-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let build = std::process::Command::new(bin)
        .args(["build", FAR_FIRST, "--task", "one", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        build.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let script = std::fs::read_to_string(out.join("region_lab.script")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    assert!(script.contains("attach can1"), "{script}");
    assert!(!script.contains("far_can"), "{script}");
}

#[test]
fn what_worked_before_is_tried_first() {
    // Three iterations of one `any` argument. The first tries far_can (lowering's first
    // candidate), which fails, then can1. With the priorities, the later iterations start
    // from what worked — a cylinder from the shelf — instead of far_can again, and instead
    // of can1 again from the tray, where the first iteration put it.
    let (_, c) = checked("three");
    let steps = &c.ir.tasks[0].steps;
    let chosen: Vec<&str> = steps
        .iter()
        .map(|s| name(&c, s.choices[0].object))
        .collect();
    assert_eq!(chosen, ["can1", "can2", "can3"]);
    let rejected: Vec<usize> = steps.iter().map(|s| s.rejected.len()).collect();
    assert_eq!(
        rejected,
        [1, 0, 0],
        "{:#?}",
        steps.iter().map(|s| &s.rejected).collect::<Vec<_>>()
    );
    // Lowering alone would have chosen far_can each time, and can1 (already on the tray)
    // in the second iteration before can2.
    for s in &steps[1..] {
        assert_eq!(name(&c, s.choices[0].candidates[0]), "far_can");
    }
    assert!(steps[1].choices[0]
        .candidates
        .iter()
        .any(|o| name(&c, *o) == "can1"));
}

#[test]
fn the_simulator_runs_the_chosen_candidate() {
    let (loaded, c) = checked("one");
    let task = &c.ir.tasks[0];
    let (report, world) = robotc_runtime::run(&c.program, task, &|s| loaded.map.location(s.span));
    assert!(report.stopped.is_none(), "{:?}", report.stopped);
    let can1 = c.program.object_named("can1").unwrap();
    let far = c.program.object_named("far_can").unwrap();
    assert!(
        matches!(world.loc[can1], Loc::Region(_)),
        "{:?}",
        world.loc[can1]
    );
    assert!(
        matches!(world.loc[far], Loc::Slot(_)),
        "{:?}",
        world.loc[far]
    );
}

#[test]
fn the_repl_queues_the_same_choice() {
    let loaded = driver::load(&[FAR_FIRST.into()]).expect("readable");
    let c = driver::check_symbolic(&loaded, None);
    let mut s = robotc_fusion::session::Session::new(c.program, loaded.map, None).unwrap();
    let out = robotc_fusion::reply::lines(&s.input(
        0.0,
        robotc_fusion::session::Input::Line("move any cylinder to goal".into()),
    ));
    assert_eq!(out[0], "queued 1: move any cylinder to goal", "{out:?}");
    assert!(
        out[1].starts_with("  any cylinder: can1 (passed over: far_can is out of reach"),
        "{out:?}"
    );
    let world = robotc_fusion::reply::lines(
        &s.input(0.1, robotc_fusion::session::Input::Line("world".into())),
    );
    assert!(
        world
            .iter()
            .any(|l| l.contains("can1") && l.contains("goal")),
        "{world:?}"
    );
    assert!(
        !world
            .iter()
            .any(|l| l.contains("far_can") && l.contains("goal")),
        "{world:?}"
    );
}

#[test]
fn a_region_sample_that_collides_is_passed_over_for_another() {
    // A post stands in the middle of the goal region: the centre sample is reachable, but
    // the held can would hit the post there. Another sample of the region is chosen.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/regions/main.robo");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "    object base_plate:",
        "    object post: misc on table at [0, 0, 200] mm { size [40, 40, 60] mm }\n    object base_plate:",
    );
    let loaded = driver::load_str("main.robo", &text);
    let c = driver::check(&loaded, Some("to_region"));
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    for step in &c.ir.tasks[0].steps {
        let r = step.region_choice.as_ref().expect("a placement");
        let [x, y, _] = r.position_m;
        // Not within the post's half width plus the can's radius (20 + 22.5 mm) of the
        // centre.
        assert!((x - 0.45).hypot(y) > 0.0425, "{:?}", r.position_m);
    }
}

const BLOCKED: &str = "tests/any/blocked_neighbour.robo";

#[test]
fn a_later_step_that_fails_after_a_choice_sends_verification_back_to_it() {
    let loaded = driver::load(&[BLOCKED.into()]).expect("readable");
    let c = driver::check(&loaded, Some("both"));
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    let steps = &c.ir.tasks[0].steps;
    // Lowering chose `other`, which works for the step itself; the next step then
    // cannot pick `short`, so the choice went back to `tall`.
    let choice = &steps[0].choices[0];
    assert_eq!(name(&c, choice.candidates[0]), "other");
    assert_eq!(name(&c, choice.object), "tall");
    assert_eq!(steps[0].rejected.len(), 1, "{:?}", steps[0].rejected);
    assert_eq!(name(&c, steps[0].rejected[0].objects[0]), "other");
    let reason = &steps[0].rejected[0].reason;
    assert!(
        reason.starts_with("then line 31 cannot be executed: the tool hits tall"),
        "{reason}"
    );
    for s in steps {
        assert!(s
            .motions
            .iter()
            .all(|m| m.motion.target().is_none() || m.solution.is_some()));
    }
    // The simulator runs what was verified.
    let (report, world) =
        robotc_runtime::run(&c.program, &c.ir.tasks[0], &|s| loaded.map.location(s.span));
    assert!(report.stopped.is_none(), "{:?}", report.stopped);
    let at = |o: &str| world.loc[c.program.object_named(o).unwrap()];
    let slot = |path: &str| {
        let (owner, slot) = path.split_once('.').unwrap();
        let owner = c.program.object_named(owner).unwrap();
        Loc::Slot(c.program.slot_named(owner, slot).unwrap())
    };
    assert_eq!(at("tall"), slot("tray.T1"));
    assert_eq!(at("short"), slot("tray.T2"));
    assert_eq!(at("other"), slot("side.P"));
}

#[test]
fn when_no_earlier_choice_helps_the_first_failure_is_reported() {
    let loaded = driver::load(&[BLOCKED.into()]).expect("readable");
    let c = driver::check(&loaded, Some("stuck"));
    assert_eq!(c.diagnostics.len(), 1, "{:#?}", c.diagnostics);
    let d = &c.diagnostics[0];
    // The failure of the first try (with lowering's choice), not of a later one.
    assert_eq!(d.code.0, "E0705");
    assert!(d.message.starts_with("the tool hits tall"), "{}", d.message);
    assert_eq!(loaded.map.line_col(d.primary_span().unwrap()).line, 37);
    assert!(
        d.notes
            .iter()
            .any(|n| n.starts_with("other `any` choices of the steps before were tried too")),
        "{:?}",
        d.notes
    );
    // The IR is the one the message is about: lowering's choice.
    let step = &c.ir.tasks[0].steps[0];
    assert_eq!(name(&c, step.choices[0].object), "other");
}

#[path = "shuffle/any_moves.rs"]
mod any_workload;

/// The `any` workload on a 4 × 4 palette: lowering's first candidate `block0` is out of
/// reach, so each statement is lowered again with `block1`.
fn plain_any_task(statements: usize) -> String {
    any_workload::any_moves(statements, 4, 40)
}

/// A task of plain skill calls is lowered again from the step whose choice changed on
/// (not from the task's start): the steps verification ends with are exactly those a
/// whole lowering with the same choices forced gives (arguments, worlds before and after),
/// and every statement passed over the out-of-reach first candidate.
#[test]
fn lowering_again_from_the_choice_gives_the_whole_lowering() {
    let loaded = driver::load_str("plain_any.robo", &plain_any_task(12));
    let c = driver::check(&loaded, None);
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    let steps = &c.ir.tasks[0].steps;
    assert_eq!(steps.len(), 12);
    let forced: Vec<_> = steps
        .iter()
        .flat_map(|s| s.choices.iter().map(|ch| (ch.site, ch.object)))
        .collect();
    for s in steps {
        assert_eq!(name(&c, s.choices[0].object), "block1");
    }
    // The first statement tries block0 and rejects it; the later ones may pass it over by
    // the priorities without trying it.
    assert_eq!(name(&c, steps[0].rejected[0].objects[0]), "block0");
    let task = c.program.task_named("shuffle").unwrap();
    let mut lw = robotc_sema::lower::Lowerer::new(&c.program, &loaded.map);
    let whole = lw.task_with_choices(
        &c.program.tasks[task],
        c.ir.tasks[0].initial.clone(),
        &forced,
    );
    assert!(lw.diags.iter().all(|d| !d.is_error()));
    assert_eq!(whole.steps.len(), steps.len());
    for (k, (a, b)) in steps.iter().zip(&whole.steps).enumerate() {
        let key =
            |s: &robotc_sema::ir::Step| serde_json::to_value((&s.args, &*s.pre, &*s.post)).unwrap();
        assert_eq!(a.span, b.span, "step {k}");
        assert_eq!(key(a), key(b), "step {k}");
    }
}

/// A random task on the workload's cell with a third block: `move any block` to fresh
/// slots (lowering's first candidate, `block0`, out of reach, so each is lowered again),
/// moves of a named block, a `for` loop over slots and a called task. `shape` holds one
/// statement kind per entry; `plain` tasks use the first two kinds only.
fn random_any_program(shape: &[u8], plain: bool) -> String {
    let cell = any_workload::any_moves(0, 6, 40);
    let cell = cell
        .replace(
            "    object block1: block in palette.L1\n",
            "    object block1: block in palette.L1\n    object block2: block in palette.L2\n",
        )
        .replace("task shuffle {\n}\n", "");
    // Slots 3.. are fresh, each used once.
    let mut slot = 3;
    let mut fresh = || {
        slot += 1;
        slot - 1
    };
    let mut body = String::new();
    let mut sub = None;
    for &k in shape {
        match if plain { k % 2 } else { k % 4 } {
            0 => body.push_str(&format!("    move any block to palette.L{}\n", fresh())),
            1 => body.push_str(&format!("    move block2 to palette.L{}\n", fresh())),
            2 => {
                let a = fresh();
                let b = fresh();
                body.push_str(&format!(
                    "    for s in palette.L{a}..L{b} {{\n        move any block to s\n    }}\n"
                ));
            }
            _ if sub.is_none() => {
                sub = Some(fresh());
                body.push_str("    sub\n");
            }
            _ => body.push_str(&format!("    move any block to palette.L{}\n", fresh())),
        }
    }
    let mut s = format!("{cell}task shuffle {{\n{body}}}\n");
    if let Some(k) = sub {
        s.push_str(&format!(
            "\ntask sub {{\n    move any block to palette.L{k}\n}}\n"
        ));
    }
    s
}

/// The steps verification ends with are those a whole lowering with the same choices
/// forced gives — for plain tasks, which are lowered again one statement at a time as
/// verification reaches them, and for tasks with loops and called tasks, lowered whole.
fn same_as_the_whole_lowering(text: &str) {
    let loaded = driver::load_str("random_any.robo", text);
    let c = driver::check(&loaded, Some("shuffle"));
    assert!(c.diagnostics.is_empty(), "{text}\n{:#?}", c.diagnostics);
    let ir = &c.ir.tasks[0];
    let forced: Vec<_> = ir
        .steps
        .iter()
        .flat_map(|s| s.choices.iter().map(|ch| (ch.site, ch.object)))
        .collect();
    let task = c.program.task_named("shuffle").unwrap();
    let mut lw = robotc_sema::lower::Lowerer::new(&c.program, &loaded.map);
    let whole = lw.task_with_choices(&c.program.tasks[task], ir.initial.clone(), &forced);
    assert!(lw.diags.iter().all(|d| !d.is_error()), "{text}");
    assert_eq!(whole.steps.len(), ir.steps.len(), "{text}");
    let key = |s: &robotc_sema::ir::Step| {
        serde_json::to_value((&s.args, &s.choices, &*s.pre, &*s.post, &s.skill)).unwrap()
    };
    for (k, (a, b)) in ir.steps.iter().zip(&whole.steps).enumerate() {
        assert_eq!(a.span, b.span, "step {k} of\n{text}");
        assert_eq!(key(a), key(b), "step {k} of\n{text}");
    }
    // Every `any` step passed over block0, which is out of reach.
    for s in &ir.steps {
        for ch in &s.choices {
            assert_ne!(name(&c, ch.object), "block0", "{text}");
        }
    }
    // And lowering again lazily chose what lowering the rest of the task again at each
    // choice chooses, with the same candidates rejected for the same reasons.
    same_as_eager(&loaded, &c, text);
}

/// The check of `text` with every choice lowered again eagerly gives the same IR (as
/// `robotc ir` prints it, and every field of every step, the verified motions included)
/// and the same diagnostics.
fn same_as_eager(loaded: &driver::Loaded, lazy: &robotc_sema::Compilation, text: &str) {
    let eager = robotc_verify::choice::eagerly(|| driver::check(loaded, Some("shuffle")));
    let printed =
        |c: &robotc_sema::Compilation| robotc_sema::print::ir_text(&c.program, &c.ir, &loaded.map);
    assert_eq!(printed(lazy), printed(&eager), "{text}");
    let json = |c: &robotc_sema::Compilation| serde_json::to_string(&c.ir.tasks).unwrap();
    assert!(json(lazy) == json(&eager), "{text}");
    assert_eq!(
        format!("{:?}", lazy.diagnostics),
        format!("{:?}", eager.diagnostics),
        "{text}"
    );
}

#[test]
fn lazy_lowering_again_gives_the_whole_lowering_on_random_tasks() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestRunner};
    let mut runner = TestRunner::new(Config {
        cases: 12,
        failure_persistence: None,
        ..Config::default()
    });
    let shapes = (prop::collection::vec(0u8..4, 1..=7), any::<bool>());
    runner
        .run(&shapes, |(shape, plain)| {
            same_as_the_whole_lowering(&random_any_program(&shape, plain));
            Ok(())
        })
        .unwrap();
}

/// A choice after which a later statement fails symbolically: lowering again lazily meets
/// the failure only when verification reaches that statement, then verification starts
/// over lowering the whole rest of the task at each choice, which rejects such a choice
/// at once. So the message is the one the eager lowering gives: block1 and block2 are
/// rejected for line 29, not line 29's own error after every choice was tried.
#[test]
fn a_later_statement_that_fails_symbolically_after_a_choice_rejects_it() {
    let loaded = driver::load(&["tests/any/later_fails.robo".into()]).expect("readable");
    let c = driver::check(&loaded, None);
    let eager = robotc_verify::choice::eagerly(|| driver::check(&loaded, None));
    assert_eq!(
        robotc_sema::print::ir_text(&c.program, &c.ir, &loaded.map),
        robotc_sema::print::ir_text(&eager.program, &eager.ir, &loaded.map)
    );
    assert_eq!(c.diagnostics, eager.diagnostics);
    assert_eq!(c.diagnostics.len(), 1, "{:#?}", c.diagnostics);
    let d = &c.diagnostics[0];
    assert_eq!(d.code.0, "E0709", "{d:#?}");
    assert!(
        d.message
            .contains("block1, block2: then line 29 fails: `place` requires free(far.P)"),
        "{}",
        d.message
    );
    assert!(d
        .notes
        .iter()
        .any(|n| n == "tried in this order: block0, block1, block2"));
}

/// Every file of tests/any/ and the workload: lowering again lazily and eagerly give the
/// same IR and the same diagnostics.
#[test]
fn lowering_again_lazily_changes_no_outcome_of_the_any_tests() {
    let mut files: Vec<_> = std::fs::read_dir("tests/any")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "robo"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "{files:?}");
    let mut loaded: Vec<driver::Loaded> = files
        .iter()
        .map(|f| driver::load(std::slice::from_ref(f)).expect("readable"))
        .collect();
    loaded.push(driver::load_str("plain_any.robo", &plain_any_task(12)));
    for l in &loaded {
        let lazy = driver::check(l, None);
        let eager = robotc_verify::choice::eagerly(|| driver::check(l, None));
        let printed =
            |c: &robotc_sema::Compilation| robotc_sema::print::ir_text(&c.program, &c.ir, &l.map);
        assert_eq!(printed(&lazy), printed(&eager));
        assert_eq!(lazy.diagnostics, eager.diagnostics);
    }
}
