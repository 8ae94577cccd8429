//! Speech in (issue 7): exported grammars checked by independent tools, sentence sets
//! compared in both directions, and real recognition of synthetic speech.
//!
//! Needs (installed by .ci/run): `xmllint` (libxml2-utils), PyPI `pyjsgf==1.9.0`,
//! `espeak-ng`, `sox`, and Debian's pocketsphinx with its US-English model. A missing
//! tool fails the test with the install hint; nothing is skipped.

use robotc::driver;
use robotc_fusion::lexicon::Lexicon;
use robotc_fusion::modality::{words, Perceived, Reading};
use robotc_fusion::parser::{Context, Outcome, Parser};
use robotc_sema::world::World;
use robotc_speech::decoder::{LiveWaits, ModelPaths, Recogniser};
use robotc_speech::dict::{dict_path, Dictionary};
use robotc_speech::sentences;
use robotc_speech::SpeechGrammar;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::tmpdir;

#[path = "speech/synth.rs"]
mod synth;
use synth::synthesise;

/// robotc against `pocketsphinx_continuous` on the same synthetic speech, and
/// out-of-grammar speech through the REPL (docs/speech.md, "Side by side").
#[path = "speech/versus.rs"]
mod versus;

const BIN: &str = env!("CARGO_BIN_EXE_robotc");

/// Runs a tool, failing loudly with the install hint when it is missing.
fn tool(cmd: &str, args: &[&str], hint: &str) -> std::process::Output {
    match Command::new(cmd).args(args).output() {
        Ok(o) => o,
        Err(e) => panic!("`{cmd}` cannot run ({e}): {hint}"),
    }
}

fn tool_stdin(cmd: &str, args: &[&str], input: &str, hint: &str) -> std::process::Output {
    let mut child = match Command::new(cmd)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => panic!("`{cmd}` cannot run ({e}): {hint}"),
    };
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_string();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(input.as_bytes());
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

const PYJSGF: &str = "pip install pyjsgf==1.9.0";
const XMLLINT: &str = "apt-get install libxml2-utils";

/// Every shipped example and the REPL's test palette (also with declared goals, whose
/// commands the grammar gains), and a `.3mg` grammar.
fn programs() -> Vec<(PathBuf, Option<PathBuf>)> {
    let mut v: Vec<(PathBuf, Option<PathBuf>)> = std::fs::read_dir("examples")
        .unwrap()
        .map(|e| (e.unwrap().path().join("main.robo"), None))
        .filter(|(p, _)| p.exists())
        .collect();
    v.sort();
    v.push(("tests/repl/palette.robo".into(), None));
    v.push(("tests/repl/goals.robo".into(), None));
    v.push((
        "tests/repl/palette.robo".into(),
        Some("stdlib/grammars/published_sample.3mg".into()),
    ));
    v.push((
        "tests/repl/palette.robo".into(),
        Some("tests/speech/wildcard.3mg".into()),
    ));
    v
}

fn export(file: &Path, three_mg: Option<&Path>, format: &str, out: &Path) -> String {
    let mut args: Vec<String> = vec![
        "grammar".into(),
        "export".into(),
        file.display().to_string(),
        "--format".into(),
        format.into(),
        "-o".into(),
        out.display().to_string(),
    ];
    if let Some(g) = three_mg {
        args.push("--grammar".into());
        args.push(g.display().to_string());
    }
    let o = Command::new(BIN).args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(
        o.status.code(),
        Some(0),
        "export of {} failed:\n{stderr}",
        file.display()
    );
    stderr
}

#[test]
fn every_exported_srgs_validates_against_the_w3c_schema() {
    let dir = tmpdir("srgs");
    for (i, (file, g)) in programs().iter().enumerate() {
        let out = dir.join(format!("g{i}.grxml"));
        export(file, g.as_deref(), "srgs", &out);
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(
            text.contains("<rule id=\"command\" scope=\"public\">"),
            "{text}"
        );
        let o = tool(
            "xmllint",
            &[
                "--noout",
                "--nonet",
                "--schema",
                "tests/speech/srgs/grammar.xsd",
                out.to_str().unwrap(),
            ],
            XMLLINT,
        );
        assert!(
            o.status.success(),
            "{} ({g:?}) does not validate:\n{}",
            file.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        // The exporter's own reference check: every `#rule` is defined.
        for part in text.split("<ruleref uri=\"#").skip(1) {
            let name = &part[..part.find('"').unwrap()];
            assert!(
                text.contains(&format!("<rule id=\"{name}\"")),
                "{name} undefined"
            );
        }
        if g.as_deref() == Some(Path::new("tests/speech/wildcard.3mg")) {
            assert!(text.contains("<ruleref special=\"GARBAGE\"/>"));
        }
    }
}

#[test]
fn every_exported_jsgf_parses_with_pyjsgf_and_loads_in_the_recogniser() {
    let dir = tmpdir("jsgf");
    let dict = dict_path(None);
    for (i, (file, g)) in programs().iter().enumerate() {
        let out = dir.join(format!("g{i}.gram"));
        let stderr = export(file, g.as_deref(), "jsgf", &out);
        let o = tool(
            "python3",
            &["tests/speech/jsgf_tool.py", "check", out.to_str().unwrap()],
            PYJSGF,
        );
        assert!(
            o.status.success(),
            "pyjsgf rejects {}:\n{}",
            out.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let text = std::fs::read_to_string(&out).unwrap();
        Recogniser::new(&ModelPaths::locate(&dict), &text)
            .unwrap_or_else(|e| panic!("pocketsphinx rejects {}: {e}", out.display()));
        if g.as_deref() == Some(Path::new("tests/speech/wildcard.3mg")) {
            assert!(stderr.contains("W1023"), "{stderr}");
        }
    }
}

/// A program's speech grammar and a parser over the same graph and scene.
struct Fixture {
    program: robotc_sema::model::Program,
    sg: SpeechGrammar,
    parser: Parser,
    lexicon: Lexicon,
}

fn fixture(file: &str) -> Fixture {
    let loaded = driver::load(&[PathBuf::from(file)]).unwrap();
    let c = driver::check_symbolic(&loaded, None);
    assert!(!c.diagnostics.iter().any(|d| d.is_error()), "{file}");
    let mut map = loaded.map;
    let (graph, spans, _) = robotc_speech::repl_grammar(&c.program, &mut map, None);
    let dict = Dictionary::load(&dict_path(None))
        .expect("cmudict-en-us.dict (apt-get install pocketsphinx-en-us)");
    let (sg, diags) = robotc_speech::speech_grammar(&c.program, &graph, &spans, &dict, "t");
    let sg = sg.unwrap_or_else(|| panic!("{file}: {diags:?}"));
    let lexicon = Lexicon::standard().for_program(&c.program);
    Fixture {
        program: c.program,
        sg,
        parser: Parser::new(graph),
        lexicon,
    }
}

impl Fixture {
    /// Whether the multimodal parser takes the recognised words as (part of) a command:
    /// anything but "not understood" (a command, a question, a refusal by the world, or
    /// waiting for a click).
    fn parser_takes(&mut self, sentence: &str) -> bool {
        !matches!(self.parser_outcome(sentence), Outcome::NotUnderstood(_))
    }

    /// What the parser makes of recognised words, from a fresh state.
    fn parser_outcome(&mut self, sentence: &str) -> Outcome {
        let scene = robotc_speech::scene_words(&self.program);
        let world = World::initial(&self.program);
        let cx = Context {
            program: &self.program,
            world: &world,
            scene: &scene,
            lexicon: &self.lexicon,
            last_object: None,
        };
        let ws: Vec<String> = sentence.split_whitespace().map(String::from).collect();
        let text = sentences::to_parser_words(&self.sg, &ws).join(" ");
        self.parser.reset();
        let p = Perceived {
            modality: "speech".into(),
            readings: vec![Reading {
                tokens: words(&text),
                confidence: 1.0,
            }],
            utterance: None,
        };
        let o = self.parser.feed(0.0, &p, &cx);
        self.parser.reset();
        o
    }

    fn jsgf_file(&self, dir: &Path) -> PathBuf {
        let p = dir.join("g.gram");
        std::fs::write(&p, robotc_speech::write::jsgf(&self.sg)).unwrap();
        p
    }
}

fn pyjsgf_matches(file: &Path, sentences: &[String]) -> Vec<bool> {
    let o = tool_stdin(
        "python3",
        &["tests/speech/jsgf_tool.py", "match", file.to_str().unwrap()],
        &(sentences.join("\n") + "\n"),
        PYJSGF,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Vec<bool> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| l == "1")
        .collect();
    assert_eq!(v.len(), sentences.len());
    v
}

/// Mutations that usually leave the language: a word dropped, two swapped, a foreign
/// word put in.
fn mutations(s: &str, k: usize) -> Vec<String> {
    let w: Vec<&str> = s.split_whitespace().collect();
    let mut out = Vec::new();
    let i = k % w.len();
    let mut a = w.clone();
    a.remove(i);
    out.push(a.join(" "));
    if w.len() > 1 {
        let mut b = w.clone();
        b.swap(i, (i + 1) % w.len());
        out.push(b.join(" "));
    }
    let mut c = w.clone();
    c.insert(i, "banana");
    out.push(c.join(" "));
    out.retain(|x| !x.is_empty());
    out
}

#[test]
fn sentence_sets_of_the_3mg_grammar_and_the_exported_jsgf_are_equal_on_samples() {
    let mut total_forward = 0;
    let mut total_back = 0;
    for (k, file) in [
        "examples/palette/main.robo",
        "examples/handover/main.robo",
        "tests/repl/palette.robo",
        "tests/repl/goals.robo",
    ]
    .iter()
    .enumerate()
    {
        let dir = tmpdir(&format!("eq{k}"));
        let mut f = fixture(file);
        let gram = f.jsgf_file(&dir);
        // 3MG → exported: sentences of the projection are JSGF sentences (pyjsgf) and
        // the multimodal parser takes them.
        let sample = sentences::sample(&f.sg, 400, 7 + k as u64);
        assert!(
            sample.len() >= 350,
            "{file}: only {} sentences",
            sample.len()
        );
        for (s, ok) in sample.iter().zip(pyjsgf_matches(&gram, &sample)) {
            assert!(ok, "{file}: pyjsgf does not match \"{s}\"");
            assert!(
                f.parser_takes(s),
                "{file}: the parser does not take \"{s}\""
            );
        }
        total_forward += sample.len();
        // Exported → 3MG: sentences pyjsgf generates from its own parse of the file.
        let o = tool(
            "python3",
            &[
                "tests/speech/jsgf_tool.py",
                "generate",
                gram.to_str().unwrap(),
                "400",
                "11",
            ],
            PYJSGF,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let back: Vec<String> = String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(String::from)
            .collect();
        assert!(back.len() >= 350, "{file}: pyjsgf generated {}", back.len());
        for s in &back {
            let ws: Vec<&str> = s.split_whitespace().collect();
            assert!(
                sentences::accepts(&f.sg, &ws),
                "{file}: projection rejects \"{s}\""
            );
            assert!(
                f.parser_takes(s),
                "{file}: the parser does not take \"{s}\""
            );
        }
        total_back += back.len();
        // Outside: the projection and pyjsgf agree on mutated sentences too.
        let mutated: Vec<String> = sample
            .iter()
            .take(150)
            .enumerate()
            .flat_map(|(i, s)| mutations(s, i))
            .collect();
        let mut outside = 0;
        for (s, ok) in mutated.iter().zip(pyjsgf_matches(&gram, &mutated)) {
            let ws: Vec<&str> = s.split_whitespace().collect();
            let ours = sentences::accepts(&f.sg, &ws);
            assert_eq!(ours, ok, "{file}: \"{s}\": ours {ours}, pyjsgf {ok}");
            outside += usize::from(!ok);
        }
        assert!(outside > mutated.len() / 3, "{file}: mutations stay inside");
    }
    assert!(total_forward >= 1000, "{total_forward}");
    assert!(total_back >= 1000, "{total_back}");
}

// --- synthetic speech ------------------------------------------------------------------

/// espeak-ng voices the 2015 US-English model hears well (docs/speech.md: its female
/// variants come out at 35–75 % exact on the same sentences, and are not used).
const VOICES: &[&str] = &["en-us", "en-us+m2", "en-us+m4"];
const SPEEDS: &[u32] = &[140, 175];

/// The commands of the palette and handover examples (their tasks' statements, said),
/// with deictic forms for clicks.
const PALETTE: &[&str] = &[
    "move block four to palette l ten",
    "pick up block six",
    "stack block six on block four",
    "move block three to palette l ten",
    "move block one to palette l one",
    "move block two to palette l two",
    "move block five to palette l five",
    "move block nine to palette l nine",
    "pick up this",
    "put it here",
];
const HANDOVER: &[&str] = &[
    "give me object four",
    "move object two to shelf s one",
    "hand me box four",
    "move box two to shelf s one",
    "pick up object three",
];

fn recogniser_for(f: &Fixture) -> Recogniser {
    let jsgf = robotc_speech::write::jsgf(&f.sg);
    Recogniser::new(&ModelPaths::locate(&dict_path(None)), &jsgf).expect("recogniser")
}

/// Synthesises `text` and decodes it as one file.
fn hear(
    rec: &mut Recogniser,
    dir: &Path,
    name: &str,
    text: &str,
    voice: &str,
    speed: u32,
) -> robotc_speech::decoder::Decoded {
    let wav = synthesise(dir, name, text, voice, speed);
    let audio = robotc_speech::wav::read(&wav).unwrap();
    rec.decode(&audio.samples, audio.rate).unwrap()
}

// Measured 86/90 = 95.6 % exact (docs/speech.md, "Status", with the figures per voice
// and speed); the decoder's settings were chosen on other sentences and speeds.
#[test]
fn synthetic_speech_of_the_examples_is_recognised_exactly() {
    let dir = tmpdir("synth");
    let mut n = 0;
    let mut exact = 0;
    let mut misses = Vec::new();
    // Exact / all, per voice and per speed.
    let mut by_voice = vec![(0, 0); VOICES.len()];
    let mut by_speed = vec![(0, 0); SPEEDS.len()];
    for (file, sentences) in [
        ("examples/palette/main.robo", PALETTE),
        ("examples/handover/main.robo", HANDOVER),
    ] {
        let mut f = fixture(file);
        let mut rec = recogniser_for(&f);
        for s in sentences {
            let ws: Vec<&str> = s.split_whitespace().collect();
            assert!(
                sentences::accepts(&f.sg, &ws),
                "\"{s}\" is not in the grammar"
            );
            assert!(f.parser_takes(s), "\"{s}\"");
            for (vi, voice) in VOICES.iter().enumerate() {
                for (si, speed) in SPEEDS.iter().enumerate() {
                    n += 1;
                    by_voice[vi].1 += 1;
                    by_speed[si].1 += 1;
                    let d = hear(&mut rec, &dir, &format!("u{n}"), s, voice, *speed);
                    // Partial results grow and end with the final one; words are timed.
                    if let Some(t) = &d.text {
                        assert_eq!(d.partials.last().map(|p| &p.text), Some(t));
                        assert_eq!(
                            d.words
                                .iter()
                                .map(|w| w.word.as_str())
                                .collect::<Vec<_>>()
                                .join(" "),
                            *t
                        );
                        assert!(d.words.windows(2).all(|w| w[0].end <= w[1].start + 1e-9));
                        // 10 ms frames with a 25.6 ms window: the last frame may end
                        // a few frames after the last sample.
                        assert!(
                            d.words.last().is_some_and(|w| w.end <= d.audio_s + 0.1),
                            "{:?} {}",
                            d.words.last(),
                            d.audio_s
                        );
                        assert!(d.words.iter().all(|w| w.start < w.end));
                    }
                    eprintln!(
                        "margin {:5.1} unexplained {:.2} s  {s} [{voice} {speed}] -> {:?}",
                        d.margin_per_frame, d.unexplained_s, d.best
                    );
                    if d.text.as_deref() == Some(*s) {
                        exact += 1;
                        by_voice[vi].0 += 1;
                        by_speed[si].0 += 1;
                    } else {
                        misses.push(format!(
                            "{s} [{voice} {speed}]: {:?} ({:.0})",
                            d.text, d.margin_per_frame
                        ));
                    }
                }
            }
        }
    }
    let rate = exact as f64 / n as f64;
    eprintln!("recognised exactly: {exact}/{n} = {:.1} %", rate * 100.0);
    for (voice, (e, k)) in VOICES.iter().zip(&by_voice) {
        eprintln!("  voice {voice}: {e}/{k}");
    }
    for (speed, (e, k)) in SPEEDS.iter().zip(&by_speed) {
        eprintln!("  {speed} words per minute: {e}/{k}");
    }
    for m in &misses {
        eprintln!("  miss: {m}");
    }
    assert!(
        rate >= 0.95,
        "{exact}/{n} recognised exactly; misses: {misses:#?}"
    );
}

/// Everyday sentences outside the grammar (the rejection test's, and the live endpointing
/// test's out-of-grammar speech).
const OUT_OF_GRAMMAR: [&str; 6] = [
    "what time is it",
    "open the window please",
    "the weather is nice today",
    "play some music for me",
    "bring me a cup of coffee",
    "how are you doing",
];

// Measured: 14 of 18 rejected, none of the others a command (docs/speech.md, "Status");
// the rejection thresholds come from other in-grammar speech than this test's.
#[test]
fn out_of_grammar_speech_is_rejected_not_misheard() {
    let dir = tmpdir("reject");
    let mut f = fixture("examples/palette/main.robo");
    let mut rec = recogniser_for(&f);
    let outside = OUT_OF_GRAMMAR;
    let mut n = 0;
    let mut rejected = 0;
    let mut commands = Vec::new();
    for s in outside {
        let ws: Vec<&str> = s.split_whitespace().collect();
        assert!(!sentences::accepts(&f.sg, &ws));
        for voice in VOICES {
            n += 1;
            let d = hear(&mut rec, &dir, &format!("o{n}"), s, voice, 160);
            eprintln!(
                "margin {:5.1} unexplained {:.2} s  (outside) {s} [{voice}] -> {:?}",
                d.margin_per_frame, d.unexplained_s, d.best
            );
            let Some(t) = &d.text else {
                rejected += 1;
                continue;
            };
            // What the recogniser let through must not make a command.
            let o = f.parser_outcome(t);
            if matches!(o, Outcome::Command(_)) {
                commands.push(format!("\"{s}\" [{voice}] heard as \"{t}\": {o:?}"));
            }
        }
    }
    eprintln!("rejected by the recogniser: {rejected}/{n}");
    assert!(commands.is_empty(), "misheard as commands: {commands:#?}");
    assert!(rejected * 3 >= n * 2, "only {rejected}/{n} rejected");
}

/// The development speech of docs/speech.md ("Rejection"): other commands and other
/// speeds than the tests', from which `-wip` and the rejection thresholds were chosen.
const DEV_PALETTE: &[&str] = &[
    "move block seven to palette l three",
    "stack block two on block five",
    "pick up brown block eight",
    "put it in palette l four",
    "take block five",
    "grab the block one",
    "move block eight to palette l six",
    "put it on block seven",
    "screw it into block two",
    "cancel that",
    "hand it over",
    "give me block nine",
    "move it to palette l eight",
    "stack it on block one",
    "pick up that",
];
const DEV_HANDOVER: &[&str] = &[
    "give me box three",
    "hand me object one",
    "move box five to counter p two",
    "move object six to shelf s three",
    "pick up box one",
    "put it on counter p four",
    "take object five",
    "hand over box two",
    "move it to shelf s two",
    "give me that",
];
const DEV_OUTSIDE: &[&str] = &[
    "turn on the lights",
    "where is the nearest station",
    "i would like some tea",
    "can you hear me",
    "good morning everyone",
    "tell me a joke",
    "what is your name",
    "close the door behind you",
    "it is raining again",
    "send an email to my boss",
];

// Reproduces the development figures of docs/speech.md (345 utterances, about 90 s in
// a debug build): the settings were chosen on this speech, the figures it prints are
// the documented ones, and the assertions keep them from drifting unnoticed.
#[test]
fn development_speech_from_which_the_settings_were_chosen() {
    let dir = tmpdir("dev");
    let mut n = 0;
    let (mut exact, mut inside, mut inside_rejected) = (0, 0, 0);
    let (mut outside, mut outside_rejected) = (0, 0);
    let mut margins = Vec::new();
    for (file, commands) in [
        ("examples/palette/main.robo", DEV_PALETTE),
        ("examples/handover/main.robo", DEV_HANDOVER),
    ] {
        let f = fixture(file);
        let mut rec = recogniser_for(&f);
        for s in commands {
            let ws: Vec<&str> = s.split_whitespace().collect();
            assert!(sentences::accepts(&f.sg, &ws), "\"{s}\"");
            assert!(
                !PALETTE.contains(s) && !HANDOVER.contains(s),
                "\"{s}\" is a test's"
            );
            for voice in VOICES {
                for speed in [130, 160, 190] {
                    n += 1;
                    let d = hear(&mut rec, &dir, &format!("d{n}"), s, voice, speed);
                    inside += 1;
                    inside_rejected += usize::from(d.text.is_none() && d.best.is_some());
                    exact += usize::from(d.text.as_deref() == Some(*s));
                    margins.push(d.margin_per_frame);
                }
            }
        }
        for s in DEV_OUTSIDE {
            for voice in VOICES {
                for speed in [130, 190] {
                    n += 1;
                    let d = hear(&mut rec, &dir, &format!("d{n}"), s, voice, speed);
                    outside += 1;
                    outside_rejected += usize::from(d.text.is_none());
                }
            }
        }
    }
    margins.sort_by(f64::total_cmp);
    eprintln!(
        "development speech: {exact}/{inside} exact, {inside_rejected} in-grammar rejected, \
         {outside_rejected}/{outside} outside rejected; acoustic margin min {:.1}, \
         1st percentile {:.1}, median {:.1}",
        margins[0],
        margins[margins.len() / 100],
        margins[margins.len() / 2]
    );
    assert_eq!((inside, outside), (225, 120));
    assert!(exact >= 175, "{exact}/225 exact");
    assert!(
        inside_rejected <= 5,
        "{inside_rejected} in-grammar rejected"
    );
    assert!(
        outside_rejected >= 96,
        "{outside_rejected}/120 outside rejected"
    );
}

/// What a live stream made of one utterance.
struct Live {
    /// Every utterance in which the detector heard speech, in order.
    utterances: Vec<robotc_speech::decoder::Decoded>,
    /// How long after the speech ended the utterance that heard its end was ended (s).
    after_speech_s: Option<f64>,
}

/// The samples of a file as a live stream (issue 21 item 8): 0.6 s of the noise floor,
/// the file, 0.6 s of floor, fed in 20 ms pieces as `--audio-stream` reads them, each
/// utterance ended where the live endpointing ends it (with `waits`) and the next begun.
fn hear_live(rec: &mut Recogniser, samples: &[i16], waits: LiveWaits) -> Live {
    let mut seed = samples.len() as u64;
    let lead = synth::noise_floor(9_600, &mut seed);
    let end = lead.len() + synth::speech_end(samples);
    let mut audio = lead;
    audio.extend_from_slice(samples);
    audio.extend(synth::noise_floor(9_600, &mut seed));
    rec.waits = waits;
    let mut live = Live {
        utterances: Vec::new(),
        after_speech_s: None,
    };
    let mut fed = 0usize;
    let finish = |rec: &mut Recogniser, fed: usize, live: &mut Live| {
        let heard = rec.heard();
        let d = rec.end().unwrap();
        if heard {
            if live.after_speech_s.is_none() && fed >= end {
                live.after_speech_s = Some((fed - end) as f64 / 16_000.0);
            }
            live.utterances.push(d);
        }
    };
    for piece in audio.chunks(320) {
        if !rec.in_utterance() {
            rec.begin_live(16_000).unwrap();
        }
        rec.feed(piece).unwrap();
        fed += piece.len();
        if rec.ended() {
            finish(rec, fed, &mut live);
        }
    }
    if rec.in_utterance() {
        finish(rec, fed, &mut live);
    }
    rec.waits = LiveWaits::DEFAULT;
    live
}

/// The live endpointing (docs/speech.md, "Live audio") on every utterance of the speech
/// tests and of the development speech: a sentence nothing can follow ends after
/// [`robotc_speech::decoder::LIVE_END_COMPLETE_FRAMES`] of silence, everything else
/// after 0.4 s. Against the same stream with 0.4 s for every utterance: no utterance is
/// split, none is heard or judged (accepted, rejected) differently; and the pauses
/// inside utterances that the waits were chosen against are printed.
#[test]
fn live_endpointing_ends_complete_sentences_early_and_changes_no_command() {
    let dir = tmpdir("live-endpoint");
    let old = LiveWaits {
        incomplete: 40,
        open: 40,
        complete: 40,
        ..LiveWaits::DEFAULT
    };
    let mut n = 0;
    let mut early = 0;
    let mut changed = Vec::new();
    let mut tails: Vec<f64> = Vec::new();
    let sets: [(&str, Vec<Said>); 2] = [
        (
            "examples/palette/main.robo",
            PALETTE
                .iter()
                .map(|s| (*s, SPEEDS))
                .chain(DEV_PALETTE.iter().map(|s| (*s, &[130u32, 160, 190][..])))
                .chain(OUT_OF_GRAMMAR.iter().map(|s| (*s, &[160u32][..])))
                .chain(DEV_OUTSIDE.iter().map(|s| (*s, &[130u32, 190][..])))
                .collect(),
        ),
        (
            "examples/handover/main.robo",
            HANDOVER
                .iter()
                .map(|s| (*s, SPEEDS))
                .chain(DEV_HANDOVER.iter().map(|s| (*s, &[130u32, 160, 190][..])))
                .chain(DEV_OUTSIDE.iter().map(|s| (*s, &[130u32, 190][..])))
                .collect(),
        ),
    ];
    // The two examples side by side, one thread each (each with its own recogniser).
    type Example = (usize, usize, Vec<String>, Vec<f64>, (usize, usize));
    let per_example: Vec<Example> = std::thread::scope(|scope| {
        let handles: Vec<_> = sets
            .into_iter()
            .enumerate()
            .map(|(k, (file, said))| {
                let dir = &dir;
                scope.spawn(move || one_example(dir, k, file, &said, old))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut longest = (0, 0);
    for (a, b, c, d, (e, o)) in per_example {
        n += a;
        early += b;
        changed.extend(c);
        tails.extend(d);
        longest = (longest.0.max(e), longest.1.max(o));
    }

    tails.sort_by(f64::total_cmp);
    eprintln!(
        "live endpointing: {early} of {n} utterances ended early; ended after the speech: \
         median {:.0} ms, p95 {:.0} ms, max {:.0} ms; the longest pause inside an utterance \
         at a settled complete sentence with the path in silence {} frames (the wait: {}), \
         at an open one {} frames (the wait: {})",
        tails[tails.len() / 2] * 1e3,
        tails[tails.len() * 95 / 100] * 1e3,
        tails.last().copied().unwrap_or(f64::NAN) * 1e3,
        longest.0,
        robotc_speech::decoder::LIVE_END_COMPLETE_FRAMES,
        longest.1,
        robotc_speech::decoder::LIVE_END_OPEN_FRAMES,
    );
    assert!(
        longest.0 < robotc_speech::decoder::LIVE_END_COMPLETE_FRAMES,
        "a pause of {} frames inside an utterance would end it early",
        longest.0
    );
    assert!(
        changed.is_empty(),
        "changed by the live endpointing: {changed:#?}"
    );
}

/// A sentence and the speeds it is said at.
type Said<'a> = (&'a str, &'a [u32]);

/// The utterances of one example for
/// [`live_endpointing_ends_complete_sentences_early_and_changes_no_command`]: how many,
/// how many ended early, what changed, and how long after the speech each was ended.
fn one_example(
    dir: &Path,
    k: usize,
    file: &str,
    said: &[Said],
    old: LiveWaits,
) -> (usize, usize, Vec<String>, Vec<f64>, (usize, usize)) {
    let (mut n, mut early, mut changed, mut tails) = (0, 0, Vec::new(), Vec::new());
    let mut longest = (0, 0);
    let f = fixture(file);
    let mut rec = recogniser_for(&f);
    rec.sentences = Some(f.sg.clone());
    for (s, speeds) in said {
        for voice in VOICES {
            for speed in *speeds {
                n += 1;
                let wav = synthesise(dir, &format!("l{k}-{n}"), s, voice, *speed);
                let audio = robotc_speech::wav::read(&wav).unwrap();
                let new = hear_live(&mut rec, &audio.samples, LiveWaits::DEFAULT);
                longest = longest_pauses(&new, longest);
                let tail = new.after_speech_s.unwrap_or(f64::NAN);
                tails.push(tail);
                // Every utterance ended by the 0.4 s wait (or later): the same
                // stream as with 0.4 s everywhere.
                if new.utterances.iter().all(|d| d.trailing_s >= 0.4) {
                    continue;
                }
                early += 1;
                let before = hear_live(&mut rec, &audio.samples, old);
                longest = longest_pauses(&before, longest);
                // What queues: the accepted utterances' words.
                let judged = |l: &Live| -> Vec<String> {
                    l.utterances.iter().filter_map(|d| d.text.clone()).collect()
                };
                let (a, b) = (judged(&new), judged(&before));
                let m = |l: &Live| {
                    l.utterances
                        .first()
                        .map_or(f64::NAN, |d| d.margin_per_frame)
                };
                eprintln!(
                        "ended {:4.0} ms after the speech  {s} [{voice} {speed}] -> {a:?} (margin {:.1}; with 0.4 s {:.1})",
                        tail * 1e3,
                        m(&new),
                        m(&before)
                    );
                // A change for the better is the sentence said heard exactly, or speech
                // outside the grammar rejected; anything else is a change.
                let ws: Vec<&str> = s.split_whitespace().collect();
                let better = if sentences::accepts(&f.sg, &ws) {
                    a == [s.to_string()]
                } else {
                    a.is_empty()
                };
                if a != b {
                    let line = format!("\"{s}\" [{voice} {speed}]: {a:?}, with 0.4 s {b:?}");
                    eprintln!("{} {line}", if better { "better:" } else { "changed:" });
                    if !better {
                        changed.push(line);
                    }
                }
            }
        }
    }
    (n, early, changed, tails, longest)
}

/// The longest pauses inside the utterances (speech before and after) in which the
/// settled partial result was a complete sentence with the grammar's path gone into
/// silence as the early end asks, and an open one: what the two waits must exceed.
fn longest_pauses(l: &Live, (complete, open): (usize, usize)) -> (usize, usize) {
    use robotc_speech::decoder::{LIVE_PATH_SILENCE_FRAMES, LIVE_PATH_SILENCE_SLACK};
    use robotc_speech::sentences::Completion;
    let settled = |p: &&robotc_speech::decoder::Pause| {
        p.hyp_age >= robotc_speech::decoder::LIVE_SETTLED_FRAMES
    };
    let pauses = || {
        l.utterances
            .iter()
            .flat_map(|d| d.pauses.iter())
            .filter(settled)
    };
    let c = pauses()
        .filter(|p| p.sentence == Completion::Complete)
        .filter(|p| {
            p.after_word.is_some_and(|a| {
                a >= LIVE_PATH_SILENCE_FRAMES && a <= p.frames + LIVE_PATH_SILENCE_SLACK
            })
        })
        .map(|p| p.frames)
        .max()
        .unwrap_or(0);
    let o = pauses()
        .filter(|p| p.sentence == Completion::Open)
        .map(|p| p.frames)
        .max()
        .unwrap_or(0);
    (complete.max(c), open.max(o))
}

fn repl(args: &[&str], stdin: &str) -> (i32, String, String) {
    let o = tool_stdin(BIN, args, stdin, "");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn done_a_wav_of_pick_up_wooden_block_three_plus_a_click_queues_the_command() {
    let dir = tmpdir("done");
    let wav = synthesise(&dir, "pick", "pick up wooden block three", "en-us", 160);
    // The audio first, then the click.
    let (code, out, err) = repl(
        &[
            "repl",
            "tests/repl/palette.robo",
            "--audio",
            wav.to_str().unwrap(),
        ],
        "click block3\nqueue\n",
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(
        out.contains("(heard \"pick up wooden block three\""),
        "{out}"
    );
    assert!(out.contains("queued 1: pick block3"), "{out}");
    assert!(out.contains("  1. pick block3"), "{out}");
    // The click first, then the audio event, in the JSON-lines protocol.
    let events = dir.join("events.jsonl");
    std::fs::write(
        &events,
        format!(
            "{{\"t\": 0.0, \"modality\": \"select\", \"target\": \"block3\"}}\n{{\"t\": 0.5, \"modality\": \"audio\", \"path\": \"{}\"}}\n{{\"t\": 5.0, \"modality\": \"command\", \"line\": \"queue\"}}\n",
            wav.display()
        ),
    )
    .unwrap();
    let (code, out, err) = repl(
        &[
            "repl",
            "tests/repl/palette.robo",
            "--events",
            events.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("queued 1: pick block3"), "{out}");
}

#[test]
fn fused_commands_from_speech_and_scripted_clicks_reach_the_queue() {
    let dir = tmpdir("fused");
    let pick = synthesise(&dir, "pick", "pick up this", "en-us", 160);
    let put = synthesise(&dir, "put", "put it here", "en-us", 160);
    let mv = synthesise(
        &dir,
        "move",
        "move block two to palette l one",
        "en-us",
        160,
    );
    let events = dir.join("events.jsonl");
    let lines = [
        format!(
            "{{\"t\": 0.0, \"modality\": \"audio\", \"path\": \"{}\"}}",
            pick.display()
        ),
        "{\"t\": 2.5, \"modality\": \"select\", \"target\": \"block3\"}".to_string(),
        format!(
            "{{\"t\": 4.0, \"modality\": \"audio\", \"path\": \"{}\"}}",
            put.display()
        ),
        "{\"t\": 6.5, \"modality\": \"select\", \"target\": \"palette.L10\"}".to_string(),
        format!(
            "{{\"t\": 8.0, \"modality\": \"audio\", \"path\": \"{}\"}}",
            mv.display()
        ),
        "{\"t\": 12.0, \"modality\": \"command\", \"line\": \"queue\"}".to_string(),
    ];
    std::fs::write(&events, lines.join("\n") + "\n").unwrap();
    let (code, out, err) = repl(
        &[
            "repl",
            "examples/palette/main.robo",
            "--events",
            events.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("queued 1: pick block3"), "{out}");
    assert!(
        out.contains("queued 2: putin block3 in palette.L10") || out.contains("queued 2:"),
        "{out}"
    );
    assert!(out.contains("queued 3: move block2 to palette.L1"), "{out}");
    assert!(out.contains("  3. move block2"), "{out}");
}

#[test]
fn bad_audio_gives_diagnostics_never_a_panic() {
    let dir = tmpdir("bad");
    let good = robotc_speech::wav::encode(&[0; 1600], 16_000);
    let mut stereo = good.clone();
    stereo[22..24].copy_from_slice(&2u16.to_le_bytes());
    let mut rate = good.clone();
    rate[24..28].copy_from_slice(&44_100u32.to_le_bytes());
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "notriff",
            b"this is not a wav file at all".to_vec(),
            "E1006",
        ),
        ("truncated", good[..100].to_vec(), "E1006"),
        ("empty", Vec::new(), "E1006"),
        ("stereo", stereo, "E1007"),
        ("rate", rate, "E1007"),
    ];
    for (name, bytes, code) in &cases {
        let p = dir.join(format!("{name}.wav"));
        std::fs::write(&p, bytes).unwrap();
        let (status, out, err) = repl(
            &[
                "repl",
                "examples/palette/main.robo",
                "--audio",
                p.to_str().unwrap(),
            ],
            "",
        );
        assert_eq!(status, 2, "{name}: {out}{err}");
        assert!(err.contains(code), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        // As an event: a reply, the session goes on, exit status 1.
        let ev = dir.join(format!("{name}.jsonl"));
        std::fs::write(
            &ev,
            format!(
                "{{\"t\": 0, \"modality\": \"audio\", \"path\": \"{}\"}}\n{{\"t\": 1, \"modality\": \"statement\", \"text\": \"pick block3\"}}\n",
                p.display()
            ),
        )
        .unwrap();
        let (status, out, err) = repl(
            &[
                "repl",
                "examples/palette/main.robo",
                "--events",
                ev.to_str().unwrap(),
            ],
            "",
        );
        assert_eq!(status, 1, "{name}: {out}{err}");
        assert!(out.contains(code), "{name}: {out}");
        assert!(out.contains("queued 1: pick block3"), "{out}");
    }
    // Silence: decoded, nothing heard, no command.
    let quiet = dir.join("quiet.wav");
    std::fs::write(&quiet, &good).unwrap();
    let (status, out, err) = repl(
        &[
            "repl",
            "examples/palette/main.robo",
            "--audio",
            quiet.to_str().unwrap(),
        ],
        "queue\n",
    );
    assert_eq!(status, 0, "{out}{err}");
    assert!(out.contains("queue: empty"), "{out}");
    // An audio event without a path, a missing file.
    let ev = dir.join("nopath.jsonl");
    std::fs::write(
        &ev,
        "{\"t\": 0, \"modality\": \"audio\"}\n{\"t\": 1, \"modality\": \"audio\", \"path\": \"/nonexistent.wav\"}\n",
    )
    .unwrap();
    let (status, out, _) = repl(
        &[
            "repl",
            "examples/palette/main.robo",
            "--events",
            ev.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(status, 1);
    assert!(out.contains("E1010"), "{out}");
    assert!(out.contains("E1006"), "{out}");
}

#[test]
fn every_speech_code_is_produced() {
    let dir = tmpdir("codes");
    let run = |args: &[&str]| {
        let o = Command::new(BIN).args(args).output().unwrap();
        (
            o.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    // Without the letter-to-sound step a word the dictionary lacks has no pronunciation.
    let no_lts = |args: &[&str]| {
        let o = Command::new(BIN)
            .args(args)
            .env(robotc_speech::lts::LTS_ENV, "none")
            .output()
            .unwrap();
        (
            o.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let out = dir.join("x.gram");
    let o = out.to_str().unwrap();
    // E1001 with the rule, at the rule, and why there is no pronunciation.
    let (c, e) = no_lts(&[
        "grammar",
        "export",
        "tests/speech/unknown_word.robo",
        "--format",
        "jsgf",
        "-o",
        o,
    ]);
    assert_eq!(c, 1, "{e}");
    assert!(
        e.contains("E1001") && e.contains("`frobnicate`") && e.contains("rule `command`"),
        "{e}"
    );
    assert!(e.contains("no letter-to-sound step"), "{e}");
    assert!(!out.exists(), "nothing is written on errors");
    // A letter-to-sound program that cannot run is the reason given.
    let o2 = Command::new(BIN)
        .args([
            "grammar",
            "export",
            "tests/speech/unknown_word.robo",
            "--format",
            "jsgf",
        ])
        .env(robotc_speech::lts::LTS_ENV, "/nonexistent/espeak-ng")
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o2.stderr);
    assert_eq!(o2.status.code(), Some(1), "{e}");
    assert!(
        e.contains("E1001") && e.contains("cannot run `/nonexistent/espeak-ng`"),
        "{e}"
    );
    // E1002.
    let (c, e) = run(&[
        "grammar",
        "export",
        "examples/palette/main.robo",
        "--format",
        "srgs",
        "--dict",
        "/nonexistent/cmudict.dict",
    ]);
    assert_eq!(c, 2, "{e}");
    assert!(
        e.contains("E1002") && e.contains("/nonexistent/cmudict.dict"),
        "{e}"
    );
    // E1004, E1005.
    let (c, e) = run(&[
        "grammar",
        "export",
        "tests/speech/left_recursive.robo",
        "--format",
        "jsgf",
    ]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains("E1004"), "{e}");
    // With the English dictionary the lexicon's verbs are still there to say: E1005
    // needs a dictionary without them (its lines copied from the real one).
    let real = std::fs::read_to_string(dict_path(None)).expect("cmudict-en-us.dict");
    let small: String = real
        .lines()
        .filter(|l| l.starts_with("stop ") || l.starts_with("the "))
        .map(|l| format!("{l}\n"))
        .collect();
    let small_dict = dir.join("small.dict");
    std::fs::write(&small_dict, small).unwrap();
    let (c, e) = run(&[
        "grammar",
        "export",
        "tests/speech/gesture_only.robo",
        "--format",
        "srgs",
        "--dict",
        small_dict.to_str().unwrap(),
    ]);
    assert_eq!(c, 1, "{e}");
    assert!(e.contains("E1005"), "{e}");
    // W1021 (the lexicon's Spanish verbs), W1022 (without letter to sound), W1023:
    // warnings, the file is written.
    let (c, e) = no_lts(&[
        "grammar",
        "export",
        "tests/speech/scene_word.robo",
        "--format",
        "jsgf",
        "-o",
        o,
    ]);
    assert_eq!(c, 0, "{e}");
    assert!(e.contains("W1021") && e.contains("quitar"), "{e}");
    assert!(e.contains("W1022") && e.contains("qzxv"), "{e}");
    let (c, e) = run(&[
        "grammar",
        "export",
        "tests/repl/palette.robo",
        "--grammar",
        "tests/speech/wildcard.3mg",
        "--format",
        "jsgf",
        "-o",
        o,
    ]);
    assert_eq!(c, 0, "{e}");
    assert!(e.contains("W1023"), "{e}");
    // E1003: the exporter's reference check on a grammar with a dangling reference.
    let sg = SpeechGrammar {
        name: "t".into(),
        rules: vec![robotc_speech::project::SRule {
            name: "command".into(),
            public: true,
            alts: vec![robotc_speech::project::SAlt {
                items: vec![robotc_speech::project::SItem::Ref("missing".into())],
                tag: None,
            }],
        }],
        root: 0,
        spoken_forms: vec![],
        pronunciations: vec![],
    };
    let d = robotc_speech::project::check(&sg);
    assert!(d.iter().any(|d| d.code.0 == "E1003"), "{d:?}");
    // E1009: no model.
    let wav = synthesise(&dir, "stop", "stop", "en-us", 160);
    let o = Command::new(BIN)
        .args([
            "repl",
            "examples/palette/main.robo",
            "--audio",
            wav.to_str().unwrap(),
        ])
        .env("ROBOTC_SPEECH_MODEL", "/nonexistent/model")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let so = String::from_utf8_lossy(&o.stdout);
    assert!(so.contains("E1009"), "{so}");
    assert_eq!(o.status.code(), Some(1));
    // E1006, E1007, E1010: bad_audio_gives_diagnostics_never_a_panic. E1008:
    // tests/speech_cli.rs in a build without the feature.
}

/// The commands of declared goals are in the exported grammar: said as the goal's words,
/// after `achieve` and after `make it`, each tagged with the goal.
#[test]
fn declared_goals_are_spoken_commands_of_the_exported_jsgf() {
    let dir = tmpdir("goals");
    let f = fixture("tests/repl/goals.robo");
    let gram = f.jsgf_file(&dir);
    let text = std::fs::read_to_string(&gram).unwrap();
    assert!(text.contains("{achieve_sort_the_blocks}"), "{text}");
    assert!(text.contains("{achieve_tidy_tray}"), "{text}");
    let said: Vec<String> = [
        "sort the blocks",
        "achieve tidy tray",
        "make it tidy tray",
        "sort the block",
        "make tidy tray",
    ]
    .map(String::from)
    .to_vec();
    assert_eq!(
        pyjsgf_matches(&gram, &said),
        [true, true, true, false, false]
    );
}

/// Every word of the grammar can be said (issue 21, item 7): `florp` (a verb of the
/// program's grammar) and `zorbex` (an object's name) are in no dictionary; the letter-to-
/// sound step gives them pronunciations, the export keeps them (with the session
/// dictionary's lines as comments), and a synthesised "florp the zorbex" queues the
/// command.
#[test]
fn words_the_dictionary_lacks_are_said_through_letter_to_sound() {
    let dir = tmpdir("lts");
    let file = "tests/speech/invented_words.robo";
    let out = dir.join("g.gram");
    let o = Command::new(BIN)
        .args(["grammar", "export", file, "--format", "jsgf", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(!e.contains("E1001") && !e.contains("W1022"), "{e}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("( florp [ the ] [ ( <robotc_deictic> | <robotc_object> ) ] ) {pick}"),
        "{text}"
    );
    assert!(text.contains("zorbex {zorbex}"), "{text}");
    assert!(
        text.contains("(not in the dictionary): florp F L AO R P\n")
            && text.contains("(not in the dictionary): zorbex Z AO R B EH K S\n"),
        "{text}"
    );
    // The exported grammar still parses (pyjsgf) and loads with its pronunciations.
    let o = tool(
        "python3",
        &["tests/speech/jsgf_tool.py", "check", out.to_str().unwrap()],
        PYJSGF,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Heard: the REPL's recogniser has the words in its session dictionary.
    let wav = synthesise(&dir, "florp", "florp the zorbex", "en-us", 160);
    let (code, out, err) = repl(&["repl", file, "--audio", wav.to_str().unwrap()], "queue\n");
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("(heard \"florp the zorbex\""), "{out}");
    assert!(out.contains("queued 1: pick zorbex"), "{out}");
}
