//! Speech parts that run in every build (no recogniser, no external tools): a build
//! without the `speech` feature says so for audio input (E1008), a missing dictionary is
//! E1002, and a bad WAV file never panics.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_robotc");

fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The process may exit before reading (a usage error): a closed pipe is fine.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    let o = child.wait_with_output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn a_missing_dictionary_is_e1002_with_the_path_and_the_install_hint() {
    let (code, out, err) = run(
        &[
            "grammar",
            "export",
            "examples/palette/main.robo",
            "--format",
            "jsgf",
            "--dict",
            "/nonexistent/cmudict-en-us.dict",
        ],
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(err.contains("error[E1002]"), "{err}");
    assert!(err.contains("/nonexistent/cmudict-en-us.dict"), "{err}");
    assert!(err.contains("pocketsphinx-en-us"), "{err}");
}

#[test]
fn grammar_export_usage_errors() {
    let (code, _, err) = run(&["grammar", "export", "examples/palette/main.robo"], "");
    assert_eq!(code, 2, "--format is required: {err}");
    let (code, _, err) = run(
        &["grammar", "export", "/nonexistent.robo", "--format", "srgs"],
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot read"), "{err}");
}

#[cfg(not(feature = "speech"))]
#[test]
fn without_the_speech_feature_audio_input_is_e1008_not_a_panic() {
    let dir = common::tmpdir("cli");
    let wav = dir.join("a.wav");
    std::fs::write(&wav, robotc_speech::wav::encode(&[0; 1600], 16_000)).unwrap();
    let (code, out, err) = run(
        &[
            "repl",
            "examples/palette/main.robo",
            "--audio",
            wav.to_str().unwrap(),
        ],
        "queue\n",
    );
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("error[E1008]"), "{err}");
    assert!(err.contains("--features speech"), "{err}");
    assert!(!err.contains("panicked"));
    // An audio event or line: the reply, the session goes on, exit status 1.
    let ev = dir.join("e.jsonl");
    std::fs::write(
        &ev,
        format!(
            "{{\"t\": 0, \"modality\": \"audio\", \"path\": \"{}\"}}\n{{\"t\": 1, \"modality\": \"statement\", \"text\": \"pick block3\"}}\n",
            wav.display()
        ),
    )
    .unwrap();
    let (code, out, err) = run(
        &[
            "repl",
            "examples/palette/main.robo",
            "--events",
            ev.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("error[E1008]"), "{out}");
    assert!(out.contains("queued 1: pick block3"), "{out}");
    let (code, out, _) = run(
        &["repl", "examples/palette/main.robo"],
        &format!("audio {}\nqueue\n", wav.display()),
    );
    assert_eq!(code, 1);
    assert!(
        out.contains("error[E1008]") && out.contains("queue: empty"),
        "{out}"
    );
}

/// Live audio in a build without the recogniser: `--audio-stream` is E1008 before the
/// session; a stream of `pcm` chunks is one E1008 reply (not one per chunk) and the
/// session goes on; a malformed chunk is still E1116.
#[cfg(not(feature = "speech"))]
#[test]
fn without_the_speech_feature_live_audio_is_e1008_once() {
    let (code, _, err) = run(
        &["repl", "examples/palette/main.robo", "--audio-stream", "-"],
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("error[E1008]"), "{err}");
    let dir = common::tmpdir("cli-live");
    let ev = dir.join("live.jsonl");
    let mut lines: Vec<String> = (0..20)
        .map(|k| {
            format!(
                "{{\"t\": {}, \"modality\": \"audio\", \"pcm\": \"AAABAP7/\"}}",
                k as f64 * 0.02
            )
        })
        .collect();
    lines.push(r#"{"t": 0.5, "modality": "audio", "pcm": "AAAB"}"#.into());
    lines.push(r#"{"t": 0.6, "modality": "audio", "end": true}"#.into());
    lines.push(r#"{"t": 1, "modality": "statement", "text": "pick block3"}"#.into());
    std::fs::write(&ev, lines.join("\n") + "\n").unwrap();
    let (code, out, err) = run(
        &[
            "repl",
            "examples/palette/main.robo",
            "--events",
            ev.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 1, "{out}{err}");
    assert_eq!(out.matches("error[E1008]").count(), 1, "{out}");
    assert!(out.contains("error[E1116]"), "{out}");
    assert!(out.contains("queued 1: pick block3"), "{out}");
    assert!(!err.contains("panicked"), "{err}");
}
