//! The language server's edit loop on a generated 10 000-line program (issue 25): `robotc
//! lsp` over stdio, as an editor drives it.
//!
//! The program is the palette shuffle (nine blocks, ten slots, an IRB 140) with a task of
//! moves filling 10 000 lines, the block of each move drawn from a fixed pseudo-random
//! sequence, so that the steps are different steps (the arrangement and the robot's pose
//! almost never come back); every move verifies. Measured from the `didChange` to the
//! server's `publishDiagnostics` for that version: the first publish is the symbolic
//! diagnostics, the second the geometric ones (incremental: from the document's memo of
//! verified steps). Edits: a move near the end, in the middle and at the start written as
//! `pick` + `place` (the world after it is the same), a detour of block 1 to the free slot
//! and back inserted in the middle (the step after it starts from another state; block 1
//! is back bit for bit where it was, so the later ones do not), and a burst of 60 edits
//! typed faster than the server verifies (each cancels the one before); the server's
//! resident memory (VmRSS, VmHWM) after each. Criterion times the near-end edit to its
//! geometric diagnostics. Under `cargo test --benches` (no `--bench`) the program has 120
//! lines.

use criterion::Criterion;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const URI: &str = "file:///tmp/robotc-lsp-bench/main.robo";

#[path = "../tests/shuffle/program.rs"]
mod shuffle;

/// The shuffle filling `lines` lines.
fn program(lines: usize, edit: impl Fn(usize, String, usize, &[usize]) -> String) -> String {
    let other = shuffle::random_program(0, |_, l, _, _| l).lines().count();
    shuffle::random_program(lines - other, edit)
}

/// Move `at` written as its two skills, `pick` then `place`: other steps, the same
/// world after them, so the steps after it are not verified again.
fn split(k: usize, at: usize, line: String) -> String {
    if k != at {
        return line;
    }
    let (block, slot) = line
        .trim()
        .strip_prefix("move ")
        .and_then(|r| r.split_once(" to "))
        .expect("a move");
    format!("    pick {block}\n    place {block} at {slot}")
}

/// Before move `at`, block 1 goes to the free slot and back: the step after it starts
/// from another state (the robot stands elsewhere); block 1 is back bit for bit where it
/// was, so the later steps do not.
fn detour(k: usize, at: usize, line: String, free: usize, slot_of: &[usize]) -> String {
    if k != at || line.contains("block1 ") {
        return line;
    }
    format!(
        "    move block1 to palette.L{free}\n    move block1 to palette.L{}\n{line}",
        slot_of[0]
    )
}

struct Server {
    child: Child,
    stdin: ChildStdin,
    incoming: mpsc::Receiver<Value>,
    next_id: i64,
}

impl Server {
    fn start() -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_robotc"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start robotc lsp");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, incoming) = mpsc::channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut length = 0;
                loop {
                    let mut line = String::new();
                    if r.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(v) = line.strip_prefix("Content-Length: ") {
                        length = v.parse().unwrap_or(0);
                    }
                }
                let mut body = vec![0; length];
                if r.read_exact(&mut body).is_err() {
                    return;
                }
                let msg: Value = serde_json::from_slice(&body).expect("JSON body");
                if tx.send(msg).is_err() {
                    return;
                }
            }
        });
        let mut s = Server {
            child,
            stdin,
            incoming,
            next_id: 1,
        };
        s.send(json!({ "jsonrpc": "2.0", "id": 0, "method": "initialize",
            "params": { "processId": null, "rootUri": null, "capabilities": {} } }));
        s.until(|m| m["id"] == 0);
        s.notify("initialized", json!({}));
        s
    }

    fn send(&mut self, msg: Value) {
        let body = serde_json::to_string(&msg).unwrap();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    fn until(&mut self, f: impl Fn(&Value) -> bool) -> Value {
        loop {
            let m = self
                .incoming
                .recv_timeout(Duration::from_secs(600))
                .expect("the server answers");
            if f(&m) {
                return m;
            }
        }
    }

    /// Waits for the publishes of `version`: the time of the first (symbolic) and of the
    /// second (geometric), from `since`; the geometric diagnostics; the page faults from
    /// `faults` (a count taken at `since`) to the symbolic publish.
    fn published(
        &mut self,
        version: i64,
        since: Instant,
        faults: u64,
    ) -> (Duration, Duration, Value, u64) {
        let is = |m: &Value| {
            m["method"] == "textDocument/publishDiagnostics" && m["params"]["version"] == version
        };
        self.until(is);
        let symbolic = since.elapsed();
        // (0 when the count could not be read, as when the server has gone.)
        let faults = self.faults().saturating_sub(faults);
        let geo = self.until(is);
        (
            symbolic,
            since.elapsed(),
            geo["params"]["diagnostics"].clone(),
            faults,
        )
    }

    fn open(&mut self, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": URI, "languageId": "robo", "version": 1, "text": text } }),
        );
    }

    fn change(&mut self, version: i64, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": URI, "version": version },
                "contentChanges": [ { "text": text } ] }),
        );
    }

    /// The server's minor page faults so far (fresh memory touched: on this machine each
    /// costs a few microseconds, which is why the first edit after the open is the slowest).
    fn faults(&self) -> u64 {
        let stat =
            std::fs::read_to_string(format!("/proc/{}/stat", self.child.id())).unwrap_or_default();
        // The fields after the command's closing parenthesis; minflt is the eighth.
        stat.rfind(')')
            .and_then(|i| stat[i + 1..].split_whitespace().nth(7)?.parse().ok())
            .unwrap_or(0)
    }

    /// VmRSS and VmHWM of the server (MB).
    fn memory_mb(&self) -> (f64, f64) {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id()))
            .unwrap_or_default();
        let kb = |key: &str| {
            status
                .lines()
                .find_map(|l| l.strip_prefix(key))
                .and_then(|v| v.split_whitespace().next()?.parse::<f64>().ok())
                .unwrap_or(0.0)
        };
        (kb("VmRSS:") / 1024.0, kb("VmHWM:") / 1024.0)
    }

    fn stop(mut self) -> Duration {
        let start = Instant::now();
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": "shutdown" }));
        self.until(|m| m["id"] == id);
        self.notify("exit", Value::Null);
        let _ = self.child.wait();
        start.elapsed()
    }
}

fn main() {
    let quick = !std::env::args().any(|a| a == "--bench");
    let lines = if quick { 120 } else { 10_000 };
    let base = program(lines, |_, l, _, _| l);
    let moves = base.lines().filter(|l| l.contains("move")).count();
    let mut s = Server::start();
    let (t0, f0) = (Instant::now(), s.faults());
    s.open(&base);
    let (sym, geo, d, faults) = s.published(1, t0, f0);
    assert_eq!(d, json!([]), "the program verifies");
    let (rss, hwm) = s.memory_mb();
    println!(
        "lsp open {lines} lines: symbolic {sym:?} ({faults} page faults), geometric {geo:?}; VmRSS {rss:.0} MB, VmHWM {hwm:.0} MB"
    );
    let mut version = 1;
    let mut edit = |s: &mut Server, what: &str, text: &str| {
        version += 1;
        let (t, f) = (Instant::now(), s.faults());
        s.change(version, text);
        let (sym, geo, d, faults) = s.published(version, t, f);
        let (rss, hwm) = s.memory_mb();
        println!(
            "lsp edit {what}: symbolic {sym:?} ({faults} page faults), geometric {geo:?} ({} diagnostics); VmRSS {rss:.0} MB, VmHWM {hwm:.0} MB",
            d.as_array().map_or(0, Vec::len)
        );
        (sym, geo)
    };
    edit(
        &mut s,
        "near the end",
        &program(lines, |k, l, _, _| split(k, moves - 2, l)),
    );
    edit(&mut s, "near the end, back", &base);
    edit(
        &mut s,
        "in the middle",
        &program(lines, |k, l, _, _| split(k, moves / 2, l)),
    );
    edit(&mut s, "in the middle, back", &base);
    edit(
        &mut s,
        "at the first move",
        &program(lines, |k, l, _, _| split(k, 0, l)),
    );
    edit(&mut s, "back", &base);
    let mid = moves / 2 + 1;
    let detoured = program(lines, |k, l, f, slots| detour(k, mid, l, f, slots));
    edit(
        &mut s,
        "in the middle, a detour of block 1 to the free slot and back",
        &detoured,
    );
    edit(&mut s, "back", &base);
    // Sixty edits typed at 50 ms: each cancels the verification before it.
    let (burst, f) = (Instant::now(), s.faults());
    for n in 0..60 {
        version += 1;
        s.change(
            version,
            &program(lines, |k, l, _, _| split(k, moves - 1 - n % 30, l)),
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let (sym, geo, _, _) = s.published(version, burst, f);
    let (rss, hwm) = s.memory_mb();
    println!(
        "lsp 60 quick edits: last symbolic {sym:?}, last geometric {geo:?} after the burst began; VmRSS {rss:.0} MB, VmHWM {hwm:.0} MB"
    );
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .configure_from_args();
    let edited = [
        program(lines, |k, l, _, _| split(k, moves - 3, l)),
        base.clone(),
    ];
    let mut n = 0;
    c.bench_function(
        &format!("lsp_edit_near_end_{lines}_lines_to_geometric"),
        |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    n += 1;
                    version += 1;
                    let (t, f) = (Instant::now(), s.faults());
                    s.change(version, &edited[n % 2]);
                    s.published(version, t, f);
                    total += t.elapsed();
                }
                total
            })
        },
    );
    let exit = s.stop();
    println!("lsp shutdown + exit: {exit:?}");
    c.final_summary();
}
