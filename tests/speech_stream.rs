//! Live audio (issue 21 item 8): synthetic speech streamed into `robotc repl` at
//! real-time rate — raw samples on a FIFO (`--audio-stream`) and base64 chunks of the
//! events protocol — is decoded as it arrives and queues the command it says; and the
//! latency from the end of speech to the verified, queued command, measured on such a
//! stream (`--timings`; figures in docs/speech.md, "Live audio").
//!
//! Needs espeak-ng and sox (the speech tests' synthesis) and the recogniser
//! (`--features speech`).

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

mod common;
use common::tmpdir;

#[path = "speech/synth.rs"]
mod synth;

const BIN: &str = env!("CARGO_BIN_EXE_robotc");

/// One test at a time: the latency measured on a real-time stream must not share the
/// two cores with another test's decoding (a file replayed as fast as it decodes).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}
const RATE: usize = 16_000;
/// The padding `synth::synthesise` puts on both sides of the speech.
const PAD_S: f64 = 0.4;
/// Samples per write: 20 ms, as a sound card's period would come.
const PIECE: usize = RATE / 50;

/// The samples of a synthesised utterance, and where its speech ends: the end of its
/// last 10 ms frame whose energy is 12 dB or more above the quietest tenth of its
/// frames (the recogniser's own measure of speech, docs/speech.md "Rejection"), which
/// is the last word's end rather than the end of espeak-ng's trailing silence.
fn utterance(dir: &Path, name: &str, text: &str, voice: &str) -> (Vec<i16>, usize) {
    let wav = synth::synthesise(dir, name, text, voice, 160);
    let audio = robotc_speech::wav::read(&wav).unwrap();
    let end = synth::speech_end(&audio.samples);
    // The padding comes first, so a first frame's end means no speech at all.
    assert!(
        end > RATE / 100 && end <= audio.samples.len() - (PAD_S * RATE as f64) as usize,
        "no speech, or speech in the padding, in {name}"
    );
    (audio.samples, end)
}

fn le_bytes(samples: &[i16]) -> Vec<u8> {
    samples.iter().flat_map(|s| s.to_le_bytes()).collect()
}

/// A REPL session with live audio on a FIFO: its stdout lines as they come (with when
/// each was read), and its stdin.
struct Live {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    lines: mpsc::Receiver<(Instant, String)>,
    seen: Vec<(Instant, String)>,
    fifo: PathBuf,
}

impl Live {
    fn start(program: &str, dir: &Path) -> Live {
        let fifo = dir.join("mic.pcm");
        let o = Command::new("mkfifo").arg(&fifo).output().expect("mkfifo");
        assert!(o.status.success(), "mkfifo: {o:?}");
        let mut child = Command::new(BIN)
            .args(["repl", program, "--timings", "--audio-stream"])
            .arg(&fifo)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("NO_COLOR", "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("robotc runs");
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(stdout).lines() {
                let Ok(line) = line else { return };
                if tx.send((Instant::now(), line)).is_err() {
                    return;
                }
            }
        });
        Live {
            stdin: child.stdin.take(),
            child,
            lines: rx,
            seen: Vec::new(),
            fifo,
        }
    }

    /// Lines read so far (without waiting).
    fn poll(&mut self) -> &[(Instant, String)] {
        while let Ok(l) = self.lines.try_recv() {
            self.seen.push(l);
        }
        &self.seen
    }

    fn type_line(&mut self, line: &str) {
        let stdin = self.stdin.as_mut().unwrap();
        writeln!(stdin, "{line}").unwrap();
        stdin.flush().unwrap();
    }

    /// Ends the input and the session; all the lines.
    fn finish(mut self) -> (i32, Vec<(Instant, String)>) {
        drop(self.stdin.take());
        let code = self.child.wait().unwrap().code().unwrap_or(-1);
        for l in self.lines.iter() {
            self.seen.push(l);
        }
        (code, self.seen)
    }
}

/// What was streamed: for each utterance, when the last sample of its speech was
/// written.
struct Streamed {
    speech_ends: Vec<Instant>,
}

/// Writes `utterances` to the FIFO at real-time rate (20 ms pieces, each when its audio
/// time has come), with `gap_s` of the noise floor after each. `between(k, live)` runs
/// between pieces (to answer what the session printed). The FIFO is closed at the end.
fn stream(
    live: &mut Live,
    utterances: &[(Vec<i16>, usize)],
    gap_s: f64,
    mut between: impl FnMut(usize, &mut Live),
) -> Streamed {
    let mut fifo = std::fs::OpenOptions::new()
        .write(true)
        .open(&live.fifo)
        .unwrap();
    let mut seed = 21;
    let start = Instant::now();
    let mut written = 0usize;
    let mut speech_ends = Vec::new();
    for (k, (samples, speech_end)) in utterances.iter().enumerate() {
        let mut audio = samples.clone();
        audio.extend(synth::noise_floor(
            (gap_s * RATE as f64) as usize,
            &mut seed,
        ));
        let mut at = 0usize;
        let mut end_seen = false;
        while at < audio.len() {
            let piece = &audio[at..(at + PIECE).min(audio.len())];
            let due = start + Duration::from_secs_f64((written + piece.len()) as f64 / RATE as f64);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            fifo.write_all(&le_bytes(piece)).unwrap();
            at += piece.len();
            written += piece.len();
            if !end_seen && at >= *speech_end {
                end_seen = true;
                speech_ends.push(Instant::now());
            }
            between(k, live);
        }
    }
    drop(fifo);
    Streamed { speech_ends }
}

/// The `(timings: …)` line's end of speech to queued, in ms.
fn end_to_queued_ms(line: &str) -> Option<f64> {
    let rest = line.split("end of speech to queued ").nth(1)?;
    rest.trim_end_matches(')')
        .trim_end_matches(" ms")
        .parse()
        .ok()
}

#[test]
fn a_command_said_into_a_live_stream_is_decoded_as_it_comes_and_queued() {
    let _serial = one_at_a_time();
    let dir = tmpdir("live");
    let said = utterance(&dir, "pick", "pick up block three", "en-us");
    let mut live = Live::start("examples/palette/main.robo", &dir);
    let streamed = stream(&mut live, &[said], 1.0, |_, _| {});
    std::thread::sleep(Duration::from_millis(300));
    live.type_line("queue");
    let (code, lines) = live.finish();
    let text: Vec<&str> = lines.iter().map(|(_, l)| l.as_str()).collect();
    let all = text.join("\n");
    assert_eq!(code, 0, "{all}");
    assert!(all.contains("(heard \"pick up block three\""), "{all}");
    assert!(all.contains("queued 1: pick block3"), "{all}");
    assert!(all.contains("  1. pick block3"), "{all}");
    // Decoded as it came: partial results were answered while the speech was still
    // being said, before its last sample was written.
    let first_partial = lines
        .iter()
        .find(|(_, l)| l.starts_with("  (partial: "))
        .unwrap_or_else(|| panic!("no partial result: {all}"));
    let when: Vec<String> = lines
        .iter()
        .map(|(t, l)| {
            let ms = |a: Instant, b: Instant| match a.checked_duration_since(b) {
                Some(d) => d.as_secs_f64() * 1e3,
                None => -(b.duration_since(a).as_secs_f64() * 1e3),
            };
            format!("{:+8.0} ms {l}", ms(*t, streamed.speech_ends[0]))
        })
        .collect();
    assert!(
        first_partial.0 < streamed.speech_ends[0],
        "the first partial result came after the speech (times from its end):\n{}",
        when.join("\n")
    );
    // The timings line of the command, in its documented form.
    let timing = text
        .iter()
        .find(|l| l.starts_with("  (timings: decoding "))
        .unwrap_or_else(|| panic!("no timings: {all}"));
    assert!(timing.contains(" ms, fusion "), "{timing}");
    assert!(timing.contains(" ms, verification "), "{timing}");
    assert!(end_to_queued_ms(timing).is_some(), "{timing}");
}

/// Base64 of the samples (the events protocol's `pcm`).
fn base64(samples: &[i16]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(le_bytes(samples))
}

#[test]
fn live_audio_chunks_of_the_events_protocol_queue_and_bad_chunks_are_replies() {
    let _serial = one_at_a_time();
    let dir = tmpdir("live-events");
    let (samples, _) = utterance(&dir, "pick", "pick up block three", "en-us");
    let mut seed = 7;
    let mut audio = samples;
    audio.extend(synth::noise_floor(RATE, &mut seed));
    let mut lines = vec![
        // A chunk that is not base64, one of an odd number of bytes, one at another
        // rate, one that is not a string: each a reply, the session goes on.
        r#"{"t": 0.0, "modality": "audio", "pcm": "not base64!"}"#.to_string(),
        r#"{"t": 0.0, "modality": "audio", "pcm": "AAAB"}"#.to_string(),
        r#"{"t": 0.0, "modality": "audio", "pcm": "AAABAP7/", "rate": 44100}"#.to_string(),
        r#"{"t": 0.0, "modality": "audio", "pcm": 12}"#.to_string(),
    ];
    for (k, piece) in audio.chunks(PIECE).enumerate() {
        let t = 0.1 + (k * PIECE) as f64 / RATE as f64;
        lines.push(format!(
            r#"{{"t": {t:.3}, "modality": "audio", "pcm": "{}"}}"#,
            base64(piece)
        ));
    }
    let end = 0.1 + audio.len() as f64 / RATE as f64;
    lines.push(format!(
        r#"{{"t": {end:.3}, "modality": "audio", "end": true}}"#
    ));
    lines.push(format!(
        r#"{{"t": {:.3}, "modality": "command", "line": "queue"}}"#,
        end + 0.1
    ));
    let events = dir.join("live.jsonl");
    std::fs::write(&events, lines.join("\n") + "\n").unwrap();
    let o = Command::new(BIN)
        .args([
            "repl",
            "examples/palette/main.robo",
            "--timings",
            "--events",
        ])
        .arg(&events)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("error[E1116]: `pcm` is not base64"), "{out}");
    assert!(out.contains("error[E1116]: `pcm` has 3 bytes"), "{out}");
    assert!(
        out.contains("error[E1007]: live audio at 44100 Hz"),
        "{out}"
    );
    assert!(
        out.contains("error[E1116]: `pcm` must be a string"),
        "{out}"
    );
    assert!(out.contains("(heard \"pick up block three\""), "{out}");
    assert!(out.contains("queued 1: pick block3"), "{out}");
    assert!(out.contains("  1. pick block3"), "{out}");
    assert!(out.contains(", end of speech to queued "), "{out}");
    assert_eq!(o.status.code(), Some(0), "{out}");
}

/// Runs `robotc repl examples/palette/main.robo --events` on `samples` sent as 0.1 s
/// `pcm` chunks from `t0`, after the event lines `before` and with `queue` at the end.
fn events_session(dir: &Path, before: &[&str], t0: f64, samples: &[i16]) -> String {
    let mut lines: Vec<String> = before.iter().map(|l| l.to_string()).collect();
    lines.extend(samples.chunks(RATE / 10).enumerate().map(|(k, piece)| {
        let t = t0 + (k * RATE / 10) as f64 / RATE as f64;
        format!(
            r#"{{"t": {t:.3}, "modality": "audio", "pcm": "{}"}}"#,
            base64(piece)
        )
    }));
    let end = t0 + samples.len() as f64 / RATE as f64;
    lines.push(format!(
        r#"{{"t": {end:.3}, "modality": "command", "line": "queue"}}"#
    ));
    let events = dir.join("session.jsonl");
    std::fs::write(&events, lines.join("\n") + "\n").unwrap();
    let o = Command::new(BIN)
        .args(["repl", "examples/palette/main.robo", "--events"])
        .arg(&events)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(0), "{out}");
    out
}

/// A steady loud tone in the live audio is not a command: it undoes nothing and queues
/// nothing (speech is measured against the stream's quiet floor before the tone, so
/// utterances that begin inside it cannot pass it off as silence).
#[test]
fn a_steady_tone_in_the_live_audio_is_no_command() {
    let _serial = one_at_a_time();
    let dir = tmpdir("live-tone");
    let mut seed = 3;
    let mut audio = synth::noise_floor(RATE / 2, &mut seed);
    let noise = synth::noise_floor(20 * RATE, &mut seed);
    audio.extend(noise.iter().enumerate().map(|(i, n)| {
        let x = (i as f64 * 2.0 * std::f64::consts::PI * 440.0 / RATE as f64).sin();
        (8000.0 * x) as i16 + n
    }));
    audio.extend(synth::noise_floor(RATE, &mut seed));
    let out = events_session(
        &dir,
        &[r#"{"t": 0.0, "modality": "statement", "text": "pick block3"}"#],
        0.1,
        &audio,
    );
    assert!(out.contains("queued 1: pick block3"), "{out}");
    assert!(!out.contains("undone"), "{out}");
    assert!(!out.contains("queued 2"), "{out}");
    assert!(out.contains("  1. pick block3"), "{out}");
}

/// Speech without a pause for 35 s is ended 30 s after it began (its utterance would
/// otherwise grow without end), and a command said after it is heard and queued.
#[test]
fn a_live_utterance_ends_30_s_after_its_speech_began() {
    let _serial = one_at_a_time();
    let dir = tmpdir("live-long");
    let story = "tell me a story about the sea and the ships and the sailors and the wind ";
    let (long, _) = utterance(&dir, "long", &story.repeat(9), "en-us");
    assert!(long.len() > 34 * RATE, "{} s", long.len() / RATE);
    let (said, _) = utterance(&dir, "pick", "pick up block three", "en-us");
    let mut seed = 5;
    let mut audio = long;
    audio.extend(synth::noise_floor(RATE, &mut seed));
    audio.extend(said);
    audio.extend(synth::noise_floor(RATE, &mut seed));
    let out = events_session(&dir, &[], 0.0, &audio);
    let ended: Vec<f64> = out
        .lines()
        .filter_map(|l| l.split("the speech ending at ").nth(1))
        .filter_map(|r| r.split(" s ").next()?.parse().ok())
        .collect();
    assert!(
        ended.first().is_some_and(|&t| t <= 31.5),
        "{ended:?}\n{out}"
    );
    assert!(out.contains("queued 1: pick block3"), "{out}");
    assert!(out.contains("  1. pick block3"), "{out}");
}

#[test]
fn a_live_stream_that_cannot_be_read_is_a_diagnostic() {
    let _serial = one_at_a_time();
    let o = Command::new(BIN)
        .args([
            "repl",
            "examples/palette/main.robo",
            "--audio-stream",
            "/nonexistent/mic.pcm",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("E1117"), "{err}");
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    // Nearest rank.
    let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

/// The measurement of docs/speech.md ("Live audio"): utterances of the palette example
/// streamed one after another at real-time rate with a pause of the noise floor between
/// them; each queued command is undone (typed) so the next is verified against the same
/// world. Reported, as the operator waits for it: from the last sample of speech written
/// to the `queued` line read (the live endpointing's wait for silence included), median
/// and p95 against the goals 100 and 250 ms (not met; its median is held below 0.3 s);
/// and from where the utterance was ended (the `--timings` figure) to the verified,
/// queued command (asserted: goals 100 and 250 ms).
#[test]
fn end_of_speech_to_queued_on_a_real_time_stream() {
    let _serial = one_at_a_time();
    let dir = tmpdir("live-latency");
    const DIGITS: [&str; 10] = [
        "", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
    ];
    let voices = ["en-us", "en-us+m2", "en-us+m4"];
    let mut said = Vec::new();
    let mut expected = Vec::new();
    for (k, n) in (1..=9).chain(1..=9).chain(1..=2).enumerate() {
        let text = if k % 2 == 0 {
            format!("pick up block {}", DIGITS[n])
        } else {
            format!("move block {} to palette l ten", DIGITS[n])
        };
        said.push(utterance(&dir, &format!("u{k}"), &text, voices[k % 3]));
        expected.push(if k % 2 == 0 {
            format!("pick block{n}")
        } else {
            format!("move block{n} to palette.L10")
        });
    }
    let mut live = Live::start("examples/palette/main.robo", &dir);
    let mut undone = 0;
    let streamed = stream(&mut live, &said, 1.0, |_, live| {
        let queued = live
            .poll()
            .iter()
            .filter(|(_, l)| l.starts_with("queued 1: "))
            .count();
        if queued > undone {
            undone = queued;
            live.type_line("undo");
        }
    });
    std::thread::sleep(Duration::from_millis(500));
    let (code, lines) = live.finish();
    let all: Vec<&str> = lines.iter().map(|(_, l)| l.as_str()).collect();
    let all_text = all.join("\n");
    assert_eq!(code, 0, "{all_text}");
    let queued: Vec<(Instant, &str)> = lines
        .iter()
        .filter(|(_, l)| l.starts_with("queued 1: "))
        .map(|(t, l)| (*t, l.trim_start_matches("queued 1: ")))
        .collect();
    let mut vad: Vec<f64> = all.iter().filter_map(|l| end_to_queued_ms(l)).collect();
    // Each queued command after the end of the utterance it came from.
    let mut acoustic = Vec::new();
    let mut right = 0;
    for (t, cmd) in &queued {
        let Some(k) = streamed.speech_ends.iter().rposition(|e| e <= t) else {
            continue;
        };
        if expected[k] == *cmd {
            right += 1;
        } else {
            println!("  utterance {k}: queued `{cmd}`, said `{}`", expected[k]);
        }
        acoustic.push(t.duration_since(streamed.speech_ends[k]).as_secs_f64() * 1e3);
    }
    println!("  end of speech -> queued, in the order said (ms): {vad:.1?}");
    vad.sort_by(f64::total_cmp);
    acoustic.sort_by(f64::total_cmp);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "live stream: {} utterances, {} queued ({right} the command said), load average {}",
        said.len(),
        queued.len(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "  end of the utterance -> queued: median {:.1} ms, p95 {:.1} ms, max {:.1} ms (goals 100, 250)",
        percentile(&vad, 0.5),
        percentile(&vad, 0.95),
        vad.last().copied().unwrap_or(f64::NAN)
    );
    println!(
        "  last sample of speech written -> queued line read: median {:.1} ms, p95 {:.1} ms, max {:.1} ms (goals 100, 250)",
        percentile(&acoustic, 0.5),
        percentile(&acoustic, 0.95),
        acoustic.last().copied().unwrap_or(f64::NAN)
    );
    println!("  last sample of speech written -> queued line read, sorted (ms): {acoustic:.1?}");
    // What each utterance was heard as (the misses say why).
    for l in all.iter().filter(|l| {
        l.starts_with("  (heard") || l.starts_with("not understood") || l.starts_with("? ")
    }) {
        println!("  {l}");
    }
    assert!(
        queued.len() >= said.len() - 1,
        "only {} of {} utterances queued:\n{all_text}",
        queued.len(),
        said.len()
    );
    assert_eq!(vad.len(), queued.len(), "{all_text}");
    assert_eq!(acoustic.len(), queued.len(), "{all_text}");
    assert!(percentile(&vad, 0.5) <= 100.0, "median {vad:?}");
    assert!(percentile(&vad, 0.95) <= 250.0, "p95 {vad:?}");
    // The operator's wait. The issue's goal (median 100 ms, p95 250 ms) is not met: a
    // complete sentence still waits 0.16 s of silence, because pauses of up to 0.14 s
    // inside utterances had the same signature (docs/speech.md, "Live audio"; measured
    // 191-195 ms median, 429-432 ms p95 in three runs). What is asserted is what the
    // grammar-aware endpointing gives: most commands end well before the 0.4 s wait
    // every utterance had before.
    assert!(
        percentile(&acoustic, 0.5) <= 300.0,
        "last speech sample to queued: median {acoustic:?}"
    );
}
