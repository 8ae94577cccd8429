//! The REPL over a whole shift: a scripted session of 1 000 commands, each followed by
//! `execute`, on the palette cell of the REPL tests (`tests/repl/palette.robo`: five
//! blocks, ten slots). Command k moves block k mod 5 into the slot that has been free
//! longest, so every command is a real pick-and-place that the session verifies
//! (symbolically and geometrically, from the queue's last state) and the interpreter
//! executes.
//!
//! Measured per command: the reply to the statement (parse, lower, verify, queue) and
//! the whole command (statement, `execute`, the run to its end). The bound (issue 25) is
//! on p99: the last 100 commands within 1.2× of the first 100. Criterion reports the mean
//! time of a whole session; the per-position percentiles over all sessions run are
//! printed after it. Under `cargo test --benches` (no `--bench`) the session is 40
//! commands, run once.

use criterion::Criterion;
use robotc_fusion::session::{Input, Session};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

fn session() -> Session {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/repl/palette.robo");
    let loaded = robotc::driver::load(&[path.into()]).expect("readable");
    let c = robotc::driver::check_symbolic(&loaded, None);
    assert!(!c.diagnostics.iter().any(|d| d.is_error()));
    Session::new(c.program, loaded.map, None).expect("a session")
}

/// The commands: blocks 1..5 start in L1..L5, L6..L10 are free.
fn script(n: usize) -> Vec<String> {
    let mut slot_of: Vec<usize> = (1..=5).collect();
    let mut free: VecDeque<usize> = (6..=10).collect();
    (0..n)
        .map(|k| {
            let b = k % 5;
            let to = free.pop_front().expect("a free slot");
            free.push_back(slot_of[b]);
            slot_of[b] = to;
            format!("move block{} to palette.L{to}", b + 1)
        })
        .collect()
}

/// One session; per command the statement's reply time and the whole command's time.
fn run_session(commands: &[String]) -> Vec<(Duration, Duration)> {
    let mut s = session();
    let mut out = Vec::with_capacity(commands.len());
    for (k, c) in commands.iter().enumerate() {
        // Each command comes 100 s of simulated time after the last: its run has ended.
        let t = k as f64 * 100.0;
        let start = Instant::now();
        let reply = s.input(t, Input::Line(c.clone()));
        let replied = start.elapsed();
        assert!(
            matches!(
                reply.first(),
                Some(robotc_fusion::reply::Reply::Queued { .. })
            ),
            "command {k} `{c}`: {:?}",
            robotc_fusion::reply::lines(&reply)
        );
        let mut done = s.input(t, Input::Line("execute".into()));
        done.extend(s.finish());
        let whole = start.elapsed();
        assert!(
            robotc_fusion::reply::lines(&done)
                .iter()
                .any(|l| l.starts_with("done:")),
            "command {k} `{c}` did not run: {:?}",
            robotc_fusion::reply::lines(&done)
        );
        out.push((replied, whole));
    }
    out
}

fn percentile(mut v: Vec<Duration>, p: f64) -> Duration {
    v.sort();
    v[((v.len() as f64 - 1.0) * p).round() as usize]
}

fn report(sessions: &[Vec<(Duration, Duration)>], n: usize) {
    let window = (n / 10).clamp(1, 100);
    let pick = |range: std::ops::Range<usize>, whole: bool| -> Vec<Duration> {
        sessions
            .iter()
            .flat_map(|s| {
                s[range.clone()]
                    .iter()
                    .map(|(r, w)| if whole { *w } else { *r })
            })
            .collect()
    };
    for (what, whole) in [("statement reply", false), ("command + execute", true)] {
        let first = pick(0..window, whole);
        let last = pick(n - window..n, whole);
        let (f50, f99) = (percentile(first.clone(), 0.5), percentile(first, 0.99));
        let (l50, l99) = (percentile(last.clone(), 0.5), percentile(last, 0.99));
        println!(
            "repl {what}: first {window}: p50 {f50:?} p99 {f99:?}; last {window}: p50 {l50:?} p99 {l99:?}; \
             p99 last/first {:.2} ({} sessions of {n})",
            l99.as_secs_f64() / f99.as_secs_f64(),
            sessions.len()
        );
    }
}

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let n = if quick { 40 } else { 1000 };
    let commands = script(n);
    let mut sessions = Vec::new();
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .configure_from_args();
    c.bench_function(&format!("repl_session_{n}_commands"), |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let start = Instant::now();
                sessions.push(run_session(&commands));
                total += start.elapsed();
            }
            total
        })
    });
    report(&sessions, n);
    c.final_summary();
}
