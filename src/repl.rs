//! `robotc repl FILE [--events FILE.jsonl] [--world-out FILE.json]`: the terminal and pipe
//! front end of the session engine (`robotc_fusion::session`). It owns the clock, the
//! terminal and the files; the engine gets every input with its time.
//!
//! Typed or piped lines are timed by the wall clock since the start; `--events` lines by
//! their own `"t"`. While an execution runs, a timer lets the engine advance it in real
//! time, so a `stop` typed (or piped) during it halts the robot where it is.
//!
//! `--audio-stream PATH` reads raw live audio on a thread of its own, which sends each
//! read as it comes (timed by its arrival on the wall clock); the main loop feeds it to
//! the recogniser between the other inputs (`audio.rs`).

use robotc::driver;
use robotc::report::Format;
use robotc::report::Reporter;
use robotc_fusion::reply::Reply;
use robotc_fusion::session::{Input, Session};
use std::io::{BufRead, IsTerminal, Write};
use std::path::Path;
use std::sync::mpsc;
use std::time::{Duration, Instant};

enum Source {
    Line(String),
    /// An event and when its line was read.
    Event(f64, serde_json::Value, Instant),
    Bad(String),
    End,
    /// Live audio (16 kHz mono samples) and when it was read.
    Audio(Instant, Vec<i16>),
    /// The live audio stream ended, or could not be read (why).
    AudioEnd(Instant, Option<String>),
}

/// Reads raw 16-bit little-endian samples from `r` as they come and sends each read (at
/// most 20 ms of audio: the smaller the pieces, the sooner the recogniser hears the
/// speech end) to the main loop. A byte of a sample split between reads waits for the
/// next read.
fn read_audio(mut r: impl std::io::Read, tx: mpsc::Sender<Source>) {
    let mut buf = [0u8; 640];
    let mut odd: Option<u8> = None;
    loop {
        match r.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                let at = Instant::now();
                let mut bytes: Vec<u8> = odd.take().into_iter().collect();
                bytes.extend_from_slice(&buf[..n]);
                if bytes.len() % 2 == 1 {
                    odd = bytes.pop();
                }
                let samples = crate::audio::le_samples(&bytes);
                if tx.send(Source::Audio(at, samples)).is_err() {
                    return;
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => {
                let _ = tx.send(Source::AudioEnd(Instant::now(), Some(e.to_string())));
                return;
            }
        }
    }
    let _ = tx.send(Source::AudioEnd(Instant::now(), None));
}

/// Whether replies answer a command (for `--timings`): queued, rejected, refused, asked.
fn answers_a_command(replies: &[Reply]) -> bool {
    replies.iter().any(|r| {
        matches!(
            r,
            Reply::Queued { .. }
                | Reply::Rejected { .. }
                | Reply::Refused { .. }
                | Reply::Question { .. }
        )
    })
}

/// The lines of `r`, each as text or, when it is not UTF-8, why it cannot be read: one bad
/// line is an error reply and the session goes on (a read error ends the input).
fn text_lines(mut r: impl BufRead) -> impl Iterator<Item = Result<String, String>> {
    let mut n = 0usize;
    std::iter::from_fn(move || {
        let mut buf = Vec::new();
        match r.read_until(b'\n', &mut buf) {
            Ok(0) | Err(_) => None,
            Ok(_) => {
                n += 1;
                if buf.last() == Some(&b'\n') {
                    buf.pop();
                }
                if buf.last() == Some(&b'\r') {
                    buf.pop();
                }
                Some(String::from_utf8(buf).map_err(|e| {
                    format!(
                        "line {n} is not UTF-8 text (an invalid byte at column {}); it was ignored",
                        e.utf8_error().valid_up_to() + 1
                    )
                }))
            }
        }
    })
}

pub fn repl_main(
    file: &Path,
    events: Option<&Path>,
    world_out: Option<&Path>,
    speech: crate::audio::Options,
    timings: bool,
    report: Reporter,
) -> i32 {
    let loaded = match driver::load_or_exit(&[file.to_path_buf()]) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let c = driver::check_symbolic(&loaded, None);
    report.print(&c.diagnostics, &loaded.map);
    if c.diagnostics.iter().any(|d| d.is_error()) {
        return 1;
    }
    // A command's moves are verified when it is queued and simulated when it is executed:
    // the simulator takes the verifier's clear paths from the memo for the whole session
    // (at most `MEMO_BYTES` of paths, then only their verdicts).
    let memo = robotc_geometry::path::memo::PathMemo::open();
    let mut session = match Session::new(c.program, loaded.map, None) {
        Ok(s) => s,
        Err(e) => {
            // The sources went into the session: the error is shown without its place
            // (symbolic checking has already placed an unknown model name).
            let no_sources = robotc_diagnostics::SourceMap::new();
            report.print(&[e.diagnostic()], &no_sources);
            return 1;
        }
    };
    // `--audio-stream -`: standard input is the audio, so lines come only from `--events`.
    let audio_on_stdin = speech.stream.as_deref() == Some(Path::new("-"));
    let interactive = events.is_none() && !audio_on_stdin && std::io::stdin().is_terminal();
    if interactive {
        println!(
            "robotc repl: {} objects, {} skills. `help` lists the commands.",
            session.program.objects.len(),
            session.program.skills.len()
        );
    }
    let (tx, rx) = mpsc::channel::<Source>();
    // The session ends when the lines (or events) have ended and so has the live audio.
    let mut lines_open = true;
    let mut audio_open = false;
    if let Some(path) = speech.stream.clone() {
        audio_open = true;
        let tx = tx.clone();
        std::thread::spawn(move || {
            if path == Path::new("-") {
                read_audio(std::io::stdin().lock(), tx);
            } else {
                // Opening a FIFO waits for its writer: here, not in the session.
                match std::fs::File::open(&path) {
                    Ok(f) => read_audio(f, tx),
                    Err(e) => {
                        let _ = tx.send(Source::AudioEnd(Instant::now(), Some(e.to_string())));
                    }
                }
            }
        });
    }
    // On a terminal the line editor shows the prompt (with the queue length it reads here)
    // and waits for `ack` after each line, so a line's output comes before the next prompt.
    let queue_len = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let (ack_tx, ack_rx) = mpsc::channel::<()>();
    match events {
        Some(path) => {
            let f = match std::fs::File::open(path) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("error: cannot read `{}`: {e}", path.display());
                    return 2;
                }
            };
            std::thread::spawn(move || {
                for (n, line) in text_lines(std::io::BufReader::new(f)).enumerate() {
                    let line = match line {
                        Ok(l) => l.trim().to_string(),
                        Err(e) => {
                            if tx.send(Source::Bad(format!("events {e}"))).is_err() {
                                return;
                            }
                            continue;
                        }
                    };
                    if line.is_empty() || line.starts_with('#') || line.starts_with("//") {
                        continue;
                    }
                    let msg = match serde_json::from_str::<serde_json::Value>(&line) {
                        Ok(v) => match v.get("t").and_then(serde_json::Value::as_f64) {
                            Some(t) if t.is_finite() => Source::Event(t, v, Instant::now()),
                            _ => Source::Bad(format!(
                                "events line {}: needs a numeric \"t\" (seconds)",
                                n + 1
                            )),
                        },
                        Err(e) => Source::Bad(format!("events line {}: not JSON: {e}", n + 1)),
                    };
                    if tx.send(msg).is_err() {
                        return;
                    }
                }
                let _ = tx.send(Source::End);
            });
        }
        None if interactive => {
            let names = session.completions();
            let queued = std::sync::Arc::clone(&queue_len);
            std::thread::spawn(move || line_editor(names, queued, ack_rx, tx));
        }
        None if audio_on_stdin => {
            lines_open = false;
            drop(tx);
        }
        None => {
            std::thread::spawn(move || {
                let stdin = std::io::stdin();
                for line in text_lines(stdin.lock()) {
                    let msg = match line {
                        Ok(l) => Source::Line(l),
                        Err(e) => Source::Bad(e),
                    };
                    if tx.send(msg).is_err() {
                        return;
                    }
                }
                let _ = tx.send(Source::End);
            });
        }
    }
    let mut start = Instant::now();
    let mut out = std::io::stdout().lock();
    // `--audio`: decoded first, from session time 0; the clock then starts at its end.
    let mut speech = crate::audio::Speech::new(speech);
    let print_timing = |out: &mut dyn Write, t: Option<crate::audio::Timing>| {
        if let (true, Some(t)) = (timings, t) {
            let _ = match report.format {
                Format::Human => writeln!(out, "{}", t.text()),
                Format::Json => writeln!(out, "{}", t.to_json()),
            };
            let _ = out.flush();
        }
    };
    if speech.opts.stream.is_some() {
        let replies = speech.prepare(&session);
        print_replies(&mut out, &replies, report.format);
    }
    if let Some(path) = speech.opts.audio.clone() {
        let (replies, end) = speech.audio(&mut session, 0.0, &path);
        print_replies(&mut out, &replies, report.format);
        print_timing(&mut out, speech.take_timing());
        start = Instant::now()
            .checked_sub(Duration::from_secs_f64(end.clamp(0.0, 1e6)))
            .unwrap_or(start);
    }
    let prompt = |s: &Session, _out: &mut dyn Write| {
        if interactive {
            queue_len.store(s.queue_len(), std::sync::atomic::Ordering::SeqCst);
            let _ = ack_tx.send(());
        }
    };
    prompt(&session, &mut out);
    loop {
        let now = start.elapsed().as_secs_f64();
        let msg = match session.next_deadline().filter(|_| events.is_none()) {
            Some(d) => {
                let wait = Duration::from_secs_f64((d - now).clamp(0.0, 3600.0));
                match rx.recv_timeout(wait) {
                    Ok(m) => m,
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        let replies = session.advance(start.elapsed().as_secs_f64());
                        print_replies(&mut out, &replies, report.format);
                        if !session.is_running() {
                            prompt(&session, &mut out);
                        }
                        continue;
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => Source::End,
                }
            }
            None => rx.recv().unwrap_or(Source::End),
        };
        // The time of a typed or scripted input's command; audio inputs keep their own.
        let mut timing = None;
        let mut typed = |session: &mut Session, t: f64, input: Input| {
            let (replies, tm) = crate::audio::Timing::of(session, |s| s.input(t, input));
            if answers_a_command(&replies) {
                timing = Some(tm);
            }
            replies
        };
        let replies = match msg {
            Source::End => {
                lines_open = false;
                if audio_open && !interactive {
                    continue;
                }
                break;
            }
            Source::Bad(e) => vec![Reply::error(e)],
            Source::Event(t, v, arrived) => match speech.event(&mut session, t, &v, arrived) {
                Some(lines) => lines,
                None => typed(&mut session, t, Input::Event(v)),
            },
            Source::Audio(arrived, samples) => {
                let t_end = arrived.saturating_duration_since(start).as_secs_f64();
                let t = t_end - samples.len() as f64 / f64::from(crate::audio::LIVE_RATE);
                speech.live(&mut session, t.max(0.0), &samples, arrived)
            }
            Source::AudioEnd(arrived, why) => {
                audio_open = false;
                let t = arrived.saturating_duration_since(start).as_secs_f64();
                let mut replies = speech.live_end(&mut session, t, arrived);
                if let (Some(why), Some(path)) = (why, speech.opts.stream.as_deref()) {
                    speech.failed = true;
                    replies.push(Reply::diagnostic(
                        &crate::audio::stream_error(path, &why),
                        &robotc_diagnostics::SourceMap::new(),
                    ));
                }
                print_replies(&mut out, &replies, report.format);
                print_timing(&mut out, speech.take_timing());
                if !lines_open {
                    break;
                }
                continue;
            }
            Source::Line(l) => {
                let t = start.elapsed().as_secs_f64();
                let trimmed = l.trim();
                match trimmed.strip_prefix("grammar ") {
                    Some(path) if !session.is_running() => {
                        load_grammar(&mut session, path.trim(), report)
                    }
                    _ => match trimmed.strip_prefix("audio ") {
                        Some(path) if !session.is_running() => {
                            speech.audio(&mut session, t, Path::new(path.trim())).0
                        }
                        _ => typed(&mut session, t, Input::Line(l)),
                    },
                }
            }
        };
        let timing = timing.or_else(|| speech.take_timing());
        print_replies(&mut out, &replies, report.format);
        print_timing(&mut out, timing);
        if session.quit {
            break;
        }
        prompt(&session, &mut out);
    }
    let replies = session.finish();
    print_replies(&mut out, &replies, report.format);
    if interactive {
        println!();
    }
    if std::env::var_os("ROBOTC_MEMO_HITS").is_some() {
        eprintln!("path memo: {} hits", memo.hits());
    }
    if let Some(path) = world_out {
        let text = serde_json::to_string_pretty(&session.world_json()).unwrap_or_default();
        if let Err(e) = std::fs::write(path, text + "\n") {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return 2;
        }
    }
    i32::from(speech.failed)
}

/// Prints the engine's replies: their text (`--format human`), or one JSON object per
/// reply and line (`--format json`; docs/repl.md, *Replies*).
fn print_replies(out: &mut dyn Write, replies: &[Reply], format: Format) {
    for r in replies {
        let _ = match format {
            Format::Human => writeln!(out, "{}", r.text()),
            Format::Json => writeln!(out, "{}", r.to_json()),
        };
    }
    let _ = out.flush();
}

/// `grammar FILE.3mg`: replaces the session's grammar; diagnostics are printed.
fn load_grammar(session: &mut Session, path: &str, report: Reporter) -> Vec<Reply> {
    let text = match std::fs::read(path) {
        Ok(b) => driver::decode(&b).0,
        Err(e) => return vec![Reply::error(format!("cannot read `{path}`: {e}"))],
    };
    let diags = session.load_3mg(path, &text);
    report.print(&diags, &session.map);
    let errors = diags.iter().filter(|d| d.is_error()).count();
    let warnings = diags.len() - errors;
    if errors > 0 {
        vec![Reply::info(format!(
            "grammar {path} not loaded: {errors} error(s), {warnings} warning(s); the previous grammar stays"
        ))]
    } else {
        vec![Reply::info(format!(
            "grammar {path} loaded: {} rules, {warnings} warning(s)",
            session
                .parser
                .graph
                .rules
                .iter()
                .filter(|r| !r.anonymous)
                .count()
        ))]
    }
}

/// Names completed at the cursor: the word under it, by prefix, from `names`.
struct Completion {
    names: Vec<String>,
}

impl rustyline::completion::Completer for Completion {
    type Candidate = String;
    fn complete(
        &self,
        line: &str,
        pos: usize,
        _ctx: &rustyline::Context<'_>,
    ) -> rustyline::Result<(usize, Vec<String>)> {
        Ok(complete_word(&self.names, line, pos))
    }
}
impl rustyline::hint::Hinter for Completion {
    type Hint = String;
}
impl rustyline::highlight::Highlighter for Completion {}
impl rustyline::validate::Validator for Completion {}
impl rustyline::Helper for Completion {}

/// The start of the word that ends at `pos` and the names it is a prefix of (sorted,
/// without repeats). A word is what follows the last space, quote or `|`.
fn complete_word(names: &[String], line: &str, pos: usize) -> (usize, Vec<String>) {
    let pos = pos.min(line.len());
    let pos = (0..=pos)
        .rev()
        .find(|&i| line.is_char_boundary(i))
        .unwrap_or(0);
    let start = line[..pos]
        .rfind(|c: char| c.is_whitespace() || c == '"' || c == '|' || c == '(' || c == ',')
        .map(|i| i + 1)
        .unwrap_or(0);
    let word = &line[start..pos];
    let mut found: Vec<String> = names
        .iter()
        .filter(|n| n.starts_with(word) && n.len() > word.len())
        .cloned()
        .collect();
    found.sort();
    found.dedup();
    (start, found)
}

/// Where the REPL keeps its history: `$ROBOTC_HISTORY`, else `~/.robotc_history`.
fn history_path() -> Option<std::path::PathBuf> {
    match std::env::var_os("ROBOTC_HISTORY") {
        Some(p) if !p.is_empty() => Some(p.into()),
        _ => std::env::var_os("HOME").map(|h| Path::new(&h).join(".robotc_history")),
    }
}

/// The terminal reader: a line editor with history (kept across sessions) and completion
/// of object, slot, skill and task names and of the REPL's commands. It sends each line and
/// waits for the main loop to have handled it before it shows the next prompt.
fn line_editor(
    names: Vec<String>,
    queue_len: std::sync::Arc<std::sync::atomic::AtomicUsize>,
    ack: mpsc::Receiver<()>,
    tx: mpsc::Sender<Source>,
) {
    use rustyline::error::ReadlineError;
    let editor = || -> rustyline::Result<_> {
        let config = rustyline::Config::builder()
            .auto_add_history(false)
            .history_ignore_dups(true)?
            .max_history_size(1000)?
            .build();
        rustyline::Editor::<Completion, rustyline::history::FileHistory>::with_config(config)
    };
    let mut editor = match editor() {
        Ok(e) => e,
        Err(e) => {
            // No line editor on this terminal: read plain lines.
            eprintln!("note: no line editing ({e}); reading plain lines");
            let stdin = std::io::stdin();
            for line in text_lines(stdin.lock()) {
                let msg = match line {
                    Ok(l) => Source::Line(l),
                    Err(e) => Source::Bad(e),
                };
                if tx.send(msg).is_err() || ack.recv().is_err() {
                    return;
                }
            }
            let _ = tx.send(Source::End);
            return;
        }
    };
    editor.set_helper(Some(Completion { names }));
    let history = history_path();
    if let Some(h) = &history {
        let _ = editor.load_history(h);
    }
    // The first prompt waits for the banner.
    if ack.recv().is_err() {
        return;
    }
    loop {
        let prompt = format!(
            "robotc [{}]> ",
            queue_len.load(std::sync::atomic::Ordering::SeqCst)
        );
        match editor.readline(&prompt) {
            Ok(line) => {
                if !line.trim().is_empty() {
                    let _ = editor.add_history_entry(line.as_str());
                    if let Some(h) = &history {
                        let _ = editor.save_history(h);
                    }
                }
                if tx.send(Source::Line(line)).is_err() || ack.recv().is_err() {
                    return;
                }
            }
            // Ctrl-C clears the line, as in a shell.
            Err(ReadlineError::Interrupted) => continue,
            Err(_) => break,
        }
    }
    let _ = tx.send(Source::End);
}

#[cfg(test)]
mod tests {
    use super::complete_word;

    fn names() -> Vec<String> {
        [
            "block1",
            "block2",
            "palette.L1",
            "palette.L10",
            "pick",
            "place",
            "putin",
            "queue",
        ]
        .map(String::from)
        .to_vec()
    }

    #[test]
    fn completes_the_word_under_the_cursor() {
        assert_eq!(
            complete_word(&names(), "pi", 2),
            (0, vec!["pick".to_string()])
        );
        assert_eq!(
            complete_word(&names(), "pick bl", 7),
            (5, vec!["block1".to_string(), "block2".to_string()])
        );
        assert_eq!(
            complete_word(&names(), "move block1 to palette.L1", 25),
            (15, vec!["palette.L10".to_string()])
        );
        assert_eq!(
            complete_word(&names(), "say \"pick up\" | \"pl", 21),
            (17, vec!["place".to_string()])
        );
    }

    #[test]
    fn nothing_to_complete() {
        assert_eq!(complete_word(&names(), "zz", 2), (0, vec![]));
        // A cursor past the end or inside a character is clamped, not a panic.
        assert_eq!(complete_word(&names(), "zü", 2).1, Vec::<String>::new());
        assert_eq!(
            complete_word(&names(), "qu", 99),
            (0, vec!["queue".to_string()])
        );
    }
}
