//! Every input a fuzz run once found (`tests/fuzz/TARGET/*`) runs through its target
//! again without a panic and within the time bound, and every seed does too.

use robotc_fuzz::{execute, regressions, Limits, Target};

#[test]
fn every_regression_file_passes_its_target() {
    let mut ran = 0;
    for t in Target::ALL {
        for (path, input) in regressions(t) {
            let (_, finding) = execute(t, &input, Limits::default());
            assert!(finding.is_none(), "{}: {finding:?}", path.display());
            ran += 1;
        }
    }
    assert!(ran > 0, "no regression files under tests/fuzz/");
}

#[test]
fn a_short_run_of_each_target_executes_its_seeds() {
    for t in Target::ALL {
        let r = robotc_fuzz::fuzz(
            t,
            std::time::Duration::from_millis(1),
            u64::MAX,
            7,
            Limits::default(),
        );
        // The seeds run first, whatever the duration: each target has some.
        assert!(r.executions >= 1, "{}", t.name());
        let found: Vec<String> = r.found.iter().map(|f| format!("{:?}", f.finding)).collect();
        assert!(found.is_empty(), "{}: {found:?}", t.name());
    }
}
