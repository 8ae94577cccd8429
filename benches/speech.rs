//! Speech benchmark (docs/performance.md, "Speech"): decode time per second of audio,
//! and the latency from the end of the audio to the verified command in the queue.
//!
//! `cargo bench --features speech --bench speech`. Synthesises its utterances with
//! espeak-ng and sox (padded with a faint noise floor, as the tests do), decodes each
//! in 0.1 s chunks as a live stream would come, and feeds the partial results to a REPL
//! session while the audio runs. Measured: the wall time of decoding (both decoders:
//! grammar and phone loop) divided by the audio's duration; and from the last chunk to
//! the `queued` reply: ending the utterance, the final result, parsing, fusing and
//! symbolic plus geometric verification of the command. Single-threaded: one core.

use robotc::driver;
use robotc_fusion::session::{Input, Session};
use robotc_speech::decoder::{ModelPaths, Recogniser};
use robotc_speech::dict::{dict_path, Dictionary};
use std::path::PathBuf;
use std::time::Instant;

#[path = "../tests/speech/synth.rs"]
mod synth;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn main() {
    let dir = std::env::temp_dir().join(format!("robotc-speech-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = PathBuf::from("examples/palette/main.robo");
    let loaded = driver::load(std::slice::from_ref(&file)).unwrap();
    let c = driver::check_symbolic(&loaded, None);
    let mut map = driver::load(std::slice::from_ref(&file)).unwrap().map;
    let (graph, spans, _) = robotc_speech::repl_grammar(&c.program, &mut map, None);
    let dict =
        Dictionary::load(&dict_path(None)).expect("cmudict (apt-get install pocketsphinx-en-us)");
    let (sg, _) = robotc_speech::speech_grammar(&c.program, &graph, &spans, &dict, "bench");
    let sg = sg.expect("speech grammar");
    let jsgf = robotc_speech::write::jsgf(&sg);
    let t = Instant::now();
    let mut rec = Recogniser::new(&ModelPaths::locate(&dict.path), &jsgf).expect("recogniser");
    let load_s = t.elapsed().as_secs_f64();
    let mut session = Session::new(c.program.clone(), loaded.map, None).expect("session");

    // What is said, and the statement it must queue.
    const DIGITS: [&str; 10] = [
        "", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
    ];
    let sentences: Vec<(String, String)> = (1..=9)
        .map(|n| {
            (
                format!("pick up block {}", DIGITS[n]),
                format!("pick block{n}"),
            )
        })
        .chain([1, 2, 3, 5, 6, 7, 8, 9].into_iter().map(|n| {
            (
                format!("move block {} to palette l ten", DIGITS[n]),
                format!("move block{n} to palette.L10"),
            )
        }))
        .collect();
    let voices = ["en-us", "en-us+m2", "en-us+m4"];
    let mut per_second = Vec::new();
    let mut latency_ms = Vec::new();
    let mut end_ms = Vec::new();
    let mut fused_ms = Vec::new();
    let mut audio_total = 0.0;
    let mut queued = 0;
    let mut wrong = 0;
    let mut n = 0;
    let mut session_t = 0.0;
    for round in 0..2 {
        for (k, (s, expected)) in sentences.iter().enumerate() {
            let voice = voices[(k + round) % voices.len()];
            n += 1;
            let wav = synth::synthesise(&dir, &format!("b{n}"), s, voice, 160);
            let audio = robotc_speech::wav::read(&wav).unwrap();
            audio_total += audio.seconds();
            let id = format!("bench-{n}");
            let t0 = session_t;
            // Streaming: chunks as they come; partial results go to the session.
            let mut decode_s = 0.0;
            let t = Instant::now();
            rec.begin(audio.rate).unwrap();
            decode_s += t.elapsed().as_secs_f64();
            let chunks: Vec<&[i16]> = audio.samples.chunks(1600).collect();
            for chunk in &chunks {
                let t = Instant::now();
                let p = rec.feed(chunk).unwrap();
                decode_s += t.elapsed().as_secs_f64();
                if let Some(p) = p {
                    let text = robotc_speech::sentences::to_parser_words(
                        &sg,
                        &p.text
                            .split_whitespace()
                            .map(String::from)
                            .collect::<Vec<_>>(),
                    )
                    .join(" ");
                    let ev = serde_json::json!({"t": t0 + p.t, "modality": "speech", "text": text, "utterance": id, "final": false});
                    session.input(t0 + p.t, Input::Event(ev));
                }
            }
            // The audio has ended: from here to the verified command.
            let t_end = Instant::now();
            let d = rec.end().unwrap();
            let e_ms = t_end.elapsed().as_secs_f64() * 1e3;
            decode_s += e_ms / 1e3;
            per_second.push(decode_s / audio.seconds());
            let Some(text) = &d.text else {
                eprintln!("rejected: {s} ({voice})");
                continue;
            };
            let events = robotc_speech::events::speech_events(&sg, &d, t0, &id);
            let t_fuse = Instant::now();
            let mut lines = Vec::new();
            if let Some(last) = events.last() {
                lines = robotc_fusion::reply::lines(
                    &session.input(t0 + d.audio_s, Input::Event(last.clone())),
                );
            }
            let f_ms = t_fuse.elapsed().as_secs_f64() * 1e3;
            let total = t_end.elapsed().as_secs_f64() * 1e3;
            if let Some(q) = lines.iter().find(|l| l.starts_with("queued")) {
                queued += 1;
                if *q != format!("queued 1: {expected}") {
                    wrong += 1;
                    eprintln!("wrong command: {s} ({voice}) queued {q:?}");
                }
                latency_ms.push(total);
                end_ms.push(e_ms);
                fused_ms.push(f_ms);
                session.input(t0 + d.audio_s + 0.1, Input::Line("undo".into()));
            } else {
                eprintln!("not queued: {s} heard as {text}: {lines:?}");
            }
            session_t += d.audio_s + 20.0;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "speech benchmark: {n} utterances, {audio_total:.1} s of audio, {queued} verified commands ({wrong} not the one said)"
    );
    println!(
        "  model and grammar load              {:.0} ms (once)",
        load_s * 1e3
    );
    println!(
        "  decode time per second of audio     {:.1} ms median ({:.3} x real time)",
        median(&mut per_second.clone()) * 1e3,
        median(&mut per_second)
    );
    println!(
        "  audio end -> verified command       {:.1} ms median (goal 100 ms; max {:.1} ms)",
        median(&mut latency_ms.clone()),
        latency_ms.iter().cloned().fold(0.0, f64::max)
    );
    println!(
        "    of which: end of utterance       {:.1} ms median",
        median(&mut end_ms)
    );
    println!(
        "    parse, fuse, verify, queue       {:.1} ms median",
        median(&mut fused_ms)
    );
}
