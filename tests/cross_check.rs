//! The simulator's cross-check of `check` and `build` (E0770): the task `run` would run is
//! simulated without faults after verification, and a run that stops, or sees a failure
//! the controller would not notice, refuses the program at the step where it differs.

use robotc::driver;
use std::process::Command;

fn palette() -> driver::Loaded {
    driver::load(&["examples/palette/main.robo".into()]).expect("the palette example loads")
}

#[test]
fn a_verified_program_passes_and_its_run_gives_the_cycle_time() {
    let loaded = palette();
    let mut c = driver::check_for_robot(&loaded, None, None);
    assert!(!c.diagnostics.iter().any(|d| d.is_error()));
    let runs = driver::cross_check(&mut c, &loaded.map, None, None).expect("main is simulated");
    assert_eq!(
        (runs.paths.len(), runs.more),
        (1, false),
        "main has no branches"
    );
    let run = &runs.paths[0].report;
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    assert!(run.unnoticed.is_empty(), "{:?}", run.unnoticed);
    assert!(run.cycle_time_s > 1.0, "{}", run.cycle_time_s);
    assert!(!c.diagnostics.iter().any(|d| d.code.0 == "E0770"));
}

/// The palette lifted by 60 mm after verification: the world the simulator runs in is not
/// the one verification proved the plan in, as when verification and the simulator compose
/// a pose differently. The cross-check must see it and name a step of the task.
#[test]
fn a_run_that_contradicts_verification_is_e0770_at_the_step() {
    let loaded = palette();
    let (c, runs) = lifted(&loaded, "palette");
    let run = &runs.paths[0].report;
    assert!(run.stopped.is_some() || !run.unnoticed.is_empty());
    let d = c
        .diagnostics
        .iter()
        .find(|d| d.code.0 == "E0770")
        .expect("E0770");
    assert!(d.is_error());
    assert!(d.message.contains("task `main`"), "{}", d.message);
    let main = c.ir.tasks.iter().find(|t| t.name == "main").unwrap();
    let at = d.primary_span().expect("the diagnostic has a place");
    assert!(
        at == main.span || main.steps.iter().any(|s| s.span == at),
        "{at:?}"
    );
}

#[test]
fn check_exits_0_on_the_examples_with_their_cycle_time() {
    let out = Command::new(env!("CARGO_BIN_EXE_robotc"))
        .args(["check", "examples/palette/main.robo"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("cycle time"), "{stdout}");
    assert!(!stdout.contains("simulator stops"), "{stdout}");
}

/// A task that branches is simulated on every path: the bin lifted after verification
/// stops only the paths that put the block into it, and E0770 names the path.
#[test]
fn a_run_that_contradicts_verification_on_one_path_names_the_path() {
    let loaded = driver::load(&["tests/branches/irb140.robo".into()]).expect("readable");
    let (c, runs) = lifted(&loaded, "bin");
    // The paths that read part_good on at line 27 come first and pass.
    let (last, before) = runs.paths.split_last().expect("paths");
    assert!(!before.is_empty());
    assert!(before
        .iter()
        .all(|r| r.report.stopped.is_none() && r.report.unnoticed.is_empty()));
    assert!(last.report.stopped.is_some() || !last.report.unnoticed.is_empty());
    let d = c
        .diagnostics
        .iter()
        .find(|d| d.code.0 == "E0770")
        .expect("E0770");
    assert!(
        d.notes
            .iter()
            .any(|n| n.starts_with("on the path when part_good is false at line 27")),
        "{:?}",
        d.notes
    );
}

/// `check` and `build` hold the verified-move memo (`robotc_geometry::path::memo`) over
/// verification and the cross-check: the simulator's linear moves and joint paths with
/// the verifier's exact inputs are answered from it. On every example the memo answers
/// most of the simulator's queries and changes nothing: the same diagnostics, the same
/// cycle times as computing every query again.
#[test]
fn the_cross_check_with_the_memo_is_the_cross_check_without_it() {
    for dir in std::fs::read_dir("examples").unwrap() {
        let file = dir.unwrap().path().join("main.robo");
        let loaded = driver::load(std::slice::from_ref(&file)).unwrap();
        let run = |memo: bool| {
            let m = memo.then(robotc_geometry::path::memo::PathMemo::open);
            let mut c = driver::check_for_robot(&loaded, None, None);
            let verified = m.as_ref().map_or((0, 0), |m| (m.hits(), m.asked()));
            let runs = driver::cross_check(&mut c, &loaded.map, None, None);
            if let Some(m) = &m {
                // The palette's simulated world is the verified one bit for bit (its parts
                // are released where their places asked, by both): every query of the
                // simulator is answered by the verifier's.
                let (hits, asked) = (m.hits() - verified.0, m.asked() - verified.1);
                if file.ends_with("palette/main.robo") {
                    assert!(
                        asked > 0 && hits == asked,
                        "palette: {hits} of {asked} answered"
                    );
                }
            }
            let times: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.paths.iter().map(|p| p.report.cycle_time_s))
                .collect();
            let diags: Vec<String> = c
                .diagnostics
                .iter()
                .map(|d| format!("{} {}", d.code.0, d.message))
                .collect();
            let ir = format!("{:?}", c.ir.tasks);
            (diags, times, ir, m.map_or(0, |m| m.hits()))
        };
        let (plain, with) = (run(false), run(true));
        assert_eq!(with.0, plain.0, "{}: diagnostics", file.display());
        assert_eq!(with.1, plain.1, "{}: cycle times", file.display());
        assert_eq!(with.2, plain.2, "{}: the IR", file.display());
        if !with.1.is_empty() {
            assert!(with.3 > 0, "{}: the memo answered nothing", file.display());
        }
    }
}

/// With the memo open, a simulated world that differs from the verified one (the palette
/// lifted by 60 mm) is still E0770: its queries have other digests and are computed.
#[test]
fn the_memo_does_not_hide_a_contradiction() {
    let loaded = palette();
    let _memo = robotc_geometry::path::memo::PathMemo::open();
    let (c, _) = lifted(&loaded, "palette");
    assert!(c.diagnostics.iter().any(|d| d.code.0 == "E0770"));
}

/// The program verified, then its object `name` lifted by 60 mm and the task simulated:
/// the compilation with the cross-check's diagnostics, and its runs.
fn lifted(
    loaded: &driver::Loaded,
    name: &str,
) -> (robotc_sema::Compilation, driver::SimulatedRuns) {
    let mut c = driver::check_for_robot(loaded, None, None);
    assert!(!c.diagnostics.iter().any(|d| d.is_error()));
    let object = c
        .program
        .objects
        .iter_mut()
        .find(|o| o.name == name)
        .unwrap_or_else(|| panic!("the program has a `{name}`"));
    object.offset.xyz[2] += 0.06;
    let runs = driver::cross_check(&mut c, &loaded.map, None, None).expect("main is simulated");
    (c, runs)
}
