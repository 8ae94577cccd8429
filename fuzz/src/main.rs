//! `robotc-fuzz TARGET|all [--seconds N] [--max-executions M] [--seed S] [--out DIR]`:
//! mutates each target's seeds for N seconds (default 60) or M executions, whichever ends
//! first, and writes every input that panicked, took longer than 5 s or grew the process
//! beyond 1 GiB to DIR (default `fuzz/findings`). Exits 1 when something was found, 2 on
//! a usage error.

use robotc_fuzz::{fuzz, Finding, Limits, Target};
use std::time::Duration;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut targets = Vec::new();
    let mut seconds: f64 = 60.0;
    let mut seed = 1u64;
    let mut max_executions = u64::MAX;
    let mut out = robotc_fuzz::repo_root().join("fuzz/findings");
    let mut i = 0;
    while i < args.len() {
        let value = |i: usize| args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--seconds" => {
                seconds = value(i).parse().unwrap_or(-1.0);
                i += 1;
            }
            "--max-executions" => {
                max_executions = value(i).parse().unwrap_or(0);
                i += 1;
            }
            "--seed" => {
                seed = value(i).parse().unwrap_or(1);
                i += 1;
            }
            "--out" => {
                out = value(i).into();
                i += 1;
            }
            "all" => targets.extend(Target::ALL),
            name => match Target::from_name(name) {
                Some(t) => targets.push(t),
                None => {
                    eprintln!("error: unknown fuzz target `{name}` (targets: check, grammar, repl, ide, all)");
                    std::process::exit(2);
                }
            },
        }
        i += 1;
    }
    if targets.is_empty() || !(seconds.is_finite() && seconds >= 0.0) {
        eprintln!(
            "usage: robotc-fuzz TARGET|all [--seconds N] [--max-executions M] [--seed S] [--out DIR]"
        );
        std::process::exit(2);
    }
    // Panics are findings, reported below: the default hook's message would interleave.
    std::panic::set_hook(Box::new(|_| {}));
    let mut found_any = false;
    for t in targets {
        let r = fuzz(
            t,
            Duration::from_secs_f64(seconds),
            max_executions,
            seed,
            Limits::default(),
        );
        println!(
            "fuzz {}: {} executions in {:.1} s, corpus {}, slowest {:.0} ms, {} findings",
            t.name(),
            r.executions,
            r.elapsed.as_secs_f64(),
            r.corpus,
            r.slowest.as_secs_f64() * 1000.0,
            r.found.len()
        );
        for (n, f) in r.found.iter().enumerate() {
            found_any = true;
            let _ = std::fs::create_dir_all(&out);
            let path = out.join(format!("{}-{seed}-{n}", t.name()));
            let _ = std::fs::write(&path, &f.input);
            let what = match &f.finding {
                Finding::Panic(m) => format!("panic: {m}"),
                Finding::Slow(d) => format!("took {:.1} s", d.as_secs_f64()),
                Finding::Memory(b) => format!("resident {} MiB", b >> 20),
            };
            println!("  {}: {what}", path.display());
        }
    }
    std::process::exit(i32::from(found_any));
}
