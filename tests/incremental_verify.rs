//! Incremental verification: the memo of verified steps (`robotc_verify::memo`) verifies
//! again only the steps whose inputs changed, and gives what a check from scratch gives.

use robotc_diagnostics::Diagnostic;
use robotc_sema::ir::Ir;
use robotc_verify::memo::{Hooks, StepMemo};

#[path = "shuffle/program.rs"]
mod shuffle;
use shuffle::program;

/// The symbolic check of `text` (no errors) and its IR, ready for geometric verification.
fn lowered(text: &str) -> (robotc::driver::Loaded, robotc_sema::Compilation) {
    let loaded = robotc::driver::load_str("shuffle.robo", text);
    let c = robotc::driver::check_symbolic(&loaded, None);
    let errors: Vec<&Diagnostic> = c.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    (loaded, c)
}

/// Verified with the memo: the diagnostics and the IR (solutions written).
fn with_memo(text: &str, memo: &StepMemo) -> (Vec<Diagnostic>, Ir) {
    let (loaded, mut c) = lowered(text);
    let hooks = Hooks {
        memo: Some(memo),
        cancel: None,
    };
    let d = robotc_verify::verify_with(&c.program, &loaded.map, &mut c.ir, None, hooks)
        .expect("not cancelled");
    (d, c.ir)
}

/// Verified from scratch.
fn scratch(text: &str) -> (Vec<Diagnostic>, Ir) {
    let (loaded, mut c) = lowered(text);
    let d = robotc_verify::verify(&c.program, &loaded.map, &mut c.ir, None);
    (d, c.ir)
}

fn same(a: &(Vec<Diagnostic>, Ir), b: &(Vec<Diagnostic>, Ir)) {
    assert_eq!(a.0, b.0, "diagnostics");
    let (ja, jb) = (
        serde_json::to_value(&a.1).unwrap(),
        serde_json::to_value(&b.1).unwrap(),
    );
    assert!(ja == jb, "the verified IR (solutions) differs");
}

const MOVES: usize = 24;

#[test]
fn an_edit_near_the_end_verifies_only_the_steps_after_it() {
    let memo = StepMemo::new();
    let text = program(MOVES, |_, l, _, _| l);
    let first = with_memo(&text, &memo);
    assert!(first.0.is_empty(), "{:?}", first.0);
    assert_eq!(memo.verified(), MOVES, "every step verified once");
    same(&first, &scratch(&text));

    // The same text again (a save without a change): nothing is verified.
    let again = with_memo(&text, &memo);
    assert_eq!(memo.verified(), MOVES);
    same(&again, &first);

    // The last line edited: only its step is verified.
    let edited = program(MOVES, |k, l, _, _| {
        if k + 1 == MOVES {
            l.replace("move", "move  ").replace(
                &format!("block{}", k % 9 + 1),
                &format!("block{}", (k + 1) % 9 + 1),
            )
        } else {
            l
        }
    });
    let before = memo.verified();
    let r = with_memo(&edited, &memo);
    assert_eq!(memo.verified() - before, 1, "only the edited step");
    same(&r, &scratch(&edited));

    // A comment inserted near the start shifts every span after it: no step's inputs
    // change, nothing is verified, and the diagnostics' places are the new text's.
    let shifted = program(MOVES, |k, l, _, _| {
        if k == 2 {
            format!("    // a comment\n{l}")
        } else {
            l
        }
    });
    let before = memo.verified();
    let r = with_memo(&shifted, &memo);
    assert_eq!(memo.verified() - before, 0);
    same(&r, &scratch(&shifted));
}

#[test]
fn an_edit_in_the_middle_verifies_the_steps_whose_state_changed() {
    let memo = StepMemo::new();
    with_memo(&program(MOVES, |_, l, _, _| l), &memo);
    // Block 1 is moved to the free slot and back before step 13: the two new steps are
    // verified, and step 13, which starts from another state (the robot stands over
    // block 1's slot). Block 1 is back bit for bit where it was (its release is recorded
    // at the pose the place asked for), and step 13 ends where it ended before, so the
    // steps after it start from the states they were verified from and are not verified
    // again.
    let k0 = 12;
    let edited = program(MOVES, |k, l, free, slot_of| {
        if k == k0 {
            format!(
                "    move block1 to palette.L{free}\n    move block1 to palette.L{}\n{l}",
                slot_of[0]
            )
        } else {
            l
        }
    });
    let before = memo.verified();
    let r = with_memo(&edited, &memo);
    let verified = memo.verified() - before;
    assert_eq!(verified, 3, "the detour and the step after it");
    same(&r, &scratch(&edited));
}

#[test]
fn a_failing_step_gives_the_diagnostic_of_a_check_from_scratch() {
    let memo = StepMemo::new();
    with_memo(&program(MOVES, |_, l, _, _| l), &memo);
    // The last block goes to the far shelf, out of reach: that step cannot be executed;
    // its diagnostic is the same with a warm memo as from scratch, and the steps before
    // it are not verified again.
    let far = program(MOVES, |k, l, _, _| {
        if k + 1 == MOVES {
            format!("    move block{} to far.S1", k % 9 + 1)
        } else {
            l
        }
    });
    let before = memo.verified();
    let r = with_memo(&far, &memo);
    assert_eq!(memo.verified() - before, 1);
    assert!(r.0.iter().any(|d| d.is_error()), "{:?}", r.0);
    same(&r, &scratch(&far));
}
