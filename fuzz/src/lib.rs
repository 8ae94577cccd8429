//! Fuzzing robotc on the stable toolchain: four targets (the check pipeline with code
//! generation, the `.3mg` loader, the REPL engine's lines and events, the editor features),
//! each a function from bytes to nothing that must neither panic nor take long, and a
//! mutation loop over seed corpora taken from the examples and tests.
//!
//! The loop is not coverage-guided (that needs nightly's sanitizer coverage, which
//! `cargo fuzz` uses): it mutates the seeds and the inputs that were new in size or
//! diagnostics, under `catch_unwind`, with a time watchdog per execution and a memory
//! watchdog on the process's resident size. Every finding is written to a file that
//! becomes a regression test under `tests/fuzz/TARGET/`.

use robotc::driver;
use robotc_fusion::session::{Input, Session};
use robotc_geometry::rng::SplitMix64;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// What a fuzz target exercises.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A program through `check` and, when it checks, `build` for every target.
    Check,
    /// A `.3mg` grammar file through the loader and the grammar checks of a session.
    Grammar,
    /// REPL lines and JSON events (lines starting with `{`) through a session over the
    /// palette example, then run to the end.
    Repl,
    /// A buffer through the editor's analysis, then hover, completion, definition,
    /// references, rename and symbols at offsets spread over it.
    Ide,
}

impl Target {
    pub const ALL: [Target; 4] = [Target::Check, Target::Grammar, Target::Repl, Target::Ide];

    pub fn name(self) -> &'static str {
        match self {
            Target::Check => "check",
            Target::Grammar => "grammar",
            Target::Repl => "repl",
            Target::Ide => "ide",
        }
    }

    pub fn from_name(s: &str) -> Option<Target> {
        Target::ALL.into_iter().find(|t| t.name() == s)
    }
}

/// The repository's root (the fuzz crate's parent).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// Runs one input through a target. Panics are the caller's to catch.
pub fn run_one(target: Target, input: &[u8]) {
    let text = String::from_utf8_lossy(input);
    match target {
        Target::Check => check(&text),
        Target::Grammar => grammar(&text),
        Target::Repl => repl(&text),
        Target::Ide => ide(&text),
    }
}

fn check(text: &str) {
    let loaded = driver::load_str("fuzz.robo", text);
    let c = driver::check(&loaded, None);
    // Every output format renders whatever was found.
    let _ = robotc_diagnostics::render_human(&c.diagnostics, &loaded.map, false);
    let _ = robotc_diagnostics::to_json(&c.diagnostics, &loaded.map);
    if c.diagnostics.iter().any(|d| d.is_error()) {
        return;
    }
    let model = c
        .program
        .robots
        .first()
        .map(|r| r.model.clone())
        .unwrap_or_default();
    for t in [
        robotc_codegen::Target::Rapid,
        robotc_codegen::Target::UrScript,
        robotc_codegen::Target::Sunrise,
    ] {
        let _ = robotc_codegen::build(&c.program, &c.ir.tasks, &loaded.map, &model, Some(t));
    }
}

/// The palette example's text, read once: the program the grammar and REPL targets run
/// over.
fn palette() -> &'static str {
    static P: OnceLock<String> = OnceLock::new();
    P.get_or_init(|| {
        std::fs::read_to_string(repo_root().join("examples/palette/main.robo"))
            .expect("the palette example is readable")
    })
}

/// A fresh session over the palette example (each input starts from the same state).
fn session() -> Session {
    let loaded = driver::load_str("main.robo", palette());
    let c = driver::check_symbolic(&loaded, None);
    assert!(
        !c.diagnostics.iter().any(|d| d.is_error()),
        "the palette example checks"
    );
    Session::new(c.program, loaded.map, None).expect("a session over the palette example")
}

fn grammar(text: &str) {
    let mut s = session();
    let diags = s.load_3mg("fuzz.3mg", text);
    if !diags.iter().any(|d| d.is_error()) {
        // A grammar that loads is used: a few commands through it.
        for line in [
            "say \"move block1 to L10\"",
            "select block2",
            "queue",
            "undo",
        ] {
            let _ = s.input(0.0, Input::Line(line.into()));
        }
        let _ = s.finish();
    }
}

fn repl(text: &str) {
    let mut s = session();
    let mut t = 0.0;
    for line in text.lines().take(200) {
        t += 0.5;
        let input = match serde_json::from_str::<serde_json::Value>(line) {
            Ok(v) if line.trim_start().starts_with('{') => {
                let at = v.get("t").and_then(serde_json::Value::as_f64);
                if let Some(at) = at.filter(|x| x.is_finite() && *x >= 0.0 && *x < 1e6) {
                    t = at;
                }
                Input::Event(v)
            }
            _ => Input::Line(line.to_string()),
        };
        let _ = s.input(t, input);
        let _ = s.advance(t);
        if s.quit {
            return;
        }
    }
    let _ = s.finish();
}

fn ide(text: &str) {
    let loaded = robotc::editor::analyze(None, "fuzz.robo", text);
    let a = &loaded.analysis;
    let _ = a.diagnostics();
    let _ = a.document_symbols();
    // Offsets spread over the buffer, char boundaries or not (the features must cope).
    let n = text.len();
    let step = (n / 16).max(1);
    for offset in (0..=n).step_by(step) {
        let _ = a.hover(offset, None);
        let _ = a.completions(offset, None);
        let _ = a.definition(offset);
        let _ = a.references(offset, true);
        if a.prepare_rename(offset).is_ok() {
            let _ = a.rename(offset, "renamed_x");
        }
    }
}

/// The seed inputs of a target: files from the examples and tests.
pub fn seeds(target: Target) -> Vec<Vec<u8>> {
    let root = repo_root();
    let dirs: &[(&str, &str)] = match target {
        Target::Check | Target::Ide => &[
            ("examples/palette", "robo"),
            ("examples/handover", "robo"),
            ("examples/die_assembly", "robo"),
            ("examples/regions", "robo"),
            ("examples/screw_nut", "robo"),
            ("tests/corpus", "robo"),
        ],
        Target::Grammar => &[
            ("stdlib/grammars", "3mg"),
            ("tests/repl", "3mg"),
            ("tests/speech", "3mg"),
            ("editors/vscode/tests", "3mg"),
        ],
        Target::Repl => &[("tests/repl", "jsonl"), ("tests/fuzz/repl", "txt")],
    };
    let mut out = Vec::new();
    for (dir, ext) in dirs {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        let mut paths: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == *ext))
            .collect();
        paths.sort();
        for p in paths {
            if let Ok(b) = std::fs::read(&p) {
                out.push(b);
            }
        }
    }
    // Regression files of earlier findings are seeds too.
    out.extend(regressions(target).into_iter().map(|(_, b)| b));
    if target == Target::Repl {
        out.push(
            b"move block1 to palette.L10\nexecute\nundo\nqueue\nworld\nexecute urscript\nstop\n"
                .to_vec(),
        );
    }
    if out.is_empty() {
        out.push(Vec::new());
    }
    out
}

/// The regression files of a target: `tests/fuzz/TARGET/*`, each an input that once
/// panicked or took too long.
pub fn regressions(target: Target) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = repo_root().join("tests/fuzz").join(target.name());
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file())
        .collect();
    paths.sort();
    paths
        .into_iter()
        .filter_map(|p| std::fs::read(&p).ok().map(|b| (p, b)))
        .collect()
}

/// Words the mutator inserts: the language's keywords, units and names of the examples.
const DICTIONARY: &[&str] = &[
    "cell",
    "robot",
    "tool",
    "object",
    "kind",
    "region",
    "task",
    "skill",
    "requires",
    "ensures",
    "initially",
    "on failure",
    "grammar",
    "use",
    "any",
    "for",
    "in",
    "on",
    "at",
    "rot",
    "size",
    "mass",
    "slot",
    "slots",
    "grid",
    "pitch",
    "stackable",
    "fixed",
    "grasp",
    "approach",
    "retract",
    "pick",
    "place",
    "putin",
    "stack",
    "move",
    "handover",
    "screw",
    "unscrew",
    "joint to",
    "linear to",
    "guarded to",
    "rotate",
    "wait",
    "attach",
    "detach",
    "open",
    "close",
    "here",
    "speed",
    "accel",
    "force",
    "mm",
    "m",
    "deg",
    "rad",
    "kg",
    "g",
    "N",
    "Nm",
    "s",
    "mm/s",
    "mm/s2",
    "[",
    "]",
    "{",
    "}",
    "(",
    ")",
    ",",
    ";",
    ":",
    ".",
    "\"",
    "\\",
    "//",
    "/*",
    "*/",
    "\n",
    " ",
    "0",
    "-1",
    "1e308",
    "NaN",
    "999999999999",
    "0.5",
    "block1",
    "palette.L1",
    "table",
    "ur5e",
    "abb_irb140",
    "kuka_iiwa14",
    "robotiq_hand_e",
    "pneumatic_gripper",
    "holding(",
    "hand_empty",
    "clear(",
    "fastened(",
    "not ",
    " and ",
    " or ",
    "<object>",
    "<slot>",
    "|",
    "*",
    "+",
    "?",
    "=",
    "->",
    "say ",
    "select ",
    "point ",
    "execute",
    "undo",
    "queue",
    "stop",
    "{\"t\": 1, \"modality\": \"speech\", \"text\": \"move\"}",
    "{\"t\": 2, \"modality\": \"select\", \"target\": \"block3\"}",
    "\u{0}",
    "\u{FEFF}",
    "é",
];

/// One mutation of `input`, with material from `others`.
pub fn mutate(rng: &mut SplitMix64, input: &[u8], others: &[Vec<u8>]) -> Vec<u8> {
    let mut v = input.to_vec();
    let rounds = 1 + (rng.next_u64() % 4) as usize;
    for _ in 0..rounds {
        let len = v.len();
        let at = if len == 0 {
            0
        } else {
            (rng.next_u64() as usize) % (len + 1)
        };
        match rng.next_u64() % 8 {
            // Flip a byte.
            0 if len > 0 => {
                let i = at.min(len - 1);
                v[i] ^= 1 << (rng.next_u64() % 8);
            }
            // Delete a range.
            1 if len > 0 => {
                let n = 1 + (rng.next_u64() as usize) % 16.min(len);
                let end = (at + n).min(len);
                v.drain(at.min(end)..end);
            }
            // Duplicate a range (repetition is where cost grows).
            2 if len > 0 => {
                let n = 1 + (rng.next_u64() as usize) % 64.min(len);
                let start = at.min(len - 1);
                let end = (start + n).min(len);
                let chunk = v[start..end].to_vec();
                let times = 1 + (rng.next_u64() % 8) as usize;
                for _ in 0..times {
                    v.splice(end..end, chunk.iter().copied());
                }
            }
            // Splice a piece of another input.
            3 if !others.is_empty() => {
                let o = &others[(rng.next_u64() as usize) % others.len()];
                if !o.is_empty() {
                    let s = (rng.next_u64() as usize) % o.len();
                    let n = 1 + (rng.next_u64() as usize) % 200;
                    let piece = &o[s..(s + n).min(o.len())];
                    v.splice(at..at, piece.iter().copied());
                }
            }
            // Replace a byte with an interesting one.
            4 if len > 0 => {
                const BYTES: &[u8] = b"\0\n\r\t \"\\{}[]()<>;:,.-+*/#$@'0123456789\xff\xc3";
                let i = at.min(len - 1);
                v[i] = BYTES[(rng.next_u64() as usize) % BYTES.len()];
            }
            // Insert a word of the language.
            _ => {
                let w = DICTIONARY[(rng.next_u64() as usize) % DICTIONARY.len()];
                v.splice(at..at, w.bytes());
            }
        }
    }
    // Inputs stay small enough that one execution is quick: the cost bound is per byte.
    v.truncate(64 * 1024);
    v
}

/// What one input did wrong.
#[derive(Debug)]
pub enum Finding {
    Panic(String),
    Slow(Duration),
    Memory(u64),
}

/// A finding and the input that caused it.
pub struct Found {
    pub finding: Finding,
    pub input: Vec<u8>,
}

/// The figures of a run.
pub struct Report {
    pub target: Target,
    pub executions: u64,
    /// How long the run took.
    pub elapsed: Duration,
    pub corpus: usize,
    pub slowest: Duration,
    pub found: Vec<Found>,
}

/// The limits of one execution.
#[derive(Copy, Clone)]
pub struct Limits {
    /// An execution slower than this is a finding.
    pub time: Duration,
    /// A resident size above this (bytes) after an execution is a finding.
    pub memory: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            time: Duration::from_secs(5),
            memory: 1 << 30,
        }
    }
}

/// The process's resident size in bytes (Linux; 0 elsewhere).
pub fn resident_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<u64>().ok())
        .map_or(0, |pages| pages * 4096)
}

/// Runs one input under the watchdogs.
pub fn execute(target: Target, input: &[u8], limits: Limits) -> (Duration, Option<Finding>) {
    let started = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| run_one(target, input)));
    let took = started.elapsed();
    let finding = match result {
        Err(e) => Some(Finding::Panic(
            e.downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic without a message".into()),
        )),
        Ok(()) if took > limits.time => Some(Finding::Slow(took)),
        Ok(()) => {
            let rss = resident_bytes();
            (rss > limits.memory).then_some(Finding::Memory(rss))
        }
    };
    (took, finding)
}

/// Mutates the target's seeds for `duration` or `max_executions`, whichever ends first,
/// from `seed`. The inputs are a function of the seed alone (the corpus grows by input
/// length, never by timing), so two runs that execute as many inputs run the same ones.
pub fn fuzz(
    target: Target,
    duration: Duration,
    max_executions: u64,
    seed: u64,
    limits: Limits,
) -> Report {
    let mut corpus = seeds(target);
    let mut rng = SplitMix64::new(seed ^ (target as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut report = Report {
        target,
        executions: 0,
        elapsed: Duration::ZERO,
        corpus: corpus.len(),
        slowest: Duration::ZERO,
        found: Vec::new(),
    };
    let started = Instant::now();
    // Every seed first, as it is.
    let mut pending: Vec<Vec<u8>> = corpus.clone();
    let mut seen_lengths = std::collections::HashSet::new();
    // The seeds run whatever the duration (a loaded machine may spend it before the first).
    while report.executions < max_executions
        && (!pending.is_empty() || started.elapsed() < duration)
    {
        let input = match pending.pop() {
            Some(i) => i,
            None => {
                let base = &corpus[(rng.next_u64() as usize) % corpus.len()];
                mutate(&mut rng, base, &corpus)
            }
        };
        let (took, finding) = execute(target, &input, limits);
        report.executions += 1;
        report.slowest = report.slowest.max(took);
        match finding {
            Some(finding) => {
                report.found.push(Found { finding, input });
                if report.found.len() >= 10 {
                    break;
                }
            }
            // A crude novelty measure without coverage: a new length class (by 64 bytes)
            // keeps the input as a base for more mutations. Not timing: that would make
            // the inputs depend on the machine.
            None => {
                let class = input.len() / 64;
                if seen_lengths.insert(class) && corpus.len() < 4096 {
                    corpus.push(input);
                }
            }
        }
    }
    report.corpus = corpus.len();
    report.elapsed = started.elapsed();
    report
}
