//! Speech at least as good as the recogniser alone (issue 21, item 7), measured side by
//! side in one run: a test set synthesised here — every command form of the standard
//! grammar (of the palette example, and of two more for the forms it refuses), said by three espeak-ng voices at two rates on two
//! noise floors — goes (a) through robotc's whole path (`robotc repl CELL --events`, the
//! audio events with the clicks the deictic forms need) and (b) through
//! `pocketsphinx_continuous -infile FILE -jsgf EXPORTED.gram` with the same acoustic
//! model and dictionary and its default settings. robotc's share of correctly queued
//! commands must be at least pocketsphinx's share of exactly decoded sentences; the
//! figures are printed per voice, rate and floor (docs/speech.md, "Side by side").
//!
//! Out-of-grammar speech, through the same path and conditions, queues nothing in at
//! least 98 % of utterances.
//!
//! Needs espeak-ng, sox, pocketsphinx and pocketsphinx-en-us (installed by .ci/run). A
//! module of tests/speech.rs, so that CI's speech run has it (`cargo test --features
//! speech --test speech versus -- --nocapture` runs these two alone).

use robotc::driver;
use robotc_fusion::reply;
use robotc_fusion::session::{Input, Session};
use robotc_fusion::term::Entity;
use robotc_speech::dict::{dict_path, Dictionary};
use robotc_speech::project::{SItem, SpeechGrammar, DEICTIC_RULE};
use robotc_speech::sentences;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::common::tmpdir;
use super::synth;

const BIN: &str = env!("CARGO_BIN_EXE_robotc");
const PS: &str = "apt-get install pocketsphinx pocketsphinx-en-us";

const VOICES: &[&str] = &["en-us", "en-us+m2", "en-us+m4"];
const RATES: &[u32] = &[140, 175];
const FLOORS: &[(&str, f64)] = &[("faint", synth::FAINT_FLOOR), ("loud", synth::LOUD_FLOOR)];

/// An example cell and the things its forms' slots are filled with.
struct Cell {
    file: &'static str,
    objects: &'static [&'static str],
    places: &'static [&'static str],
    /// Typed first when a form speaks of what the gripper holds, undoes or runs.
    held: &'static str,
    /// Typed first when a form speaks of what the last command acted on.
    last: &'static str,
}

/// The palette example, and for the forms it does not take (handing over: it has no
/// operator; removing: its blocks have no bolts) the handover and die assembly examples.
/// A form is said on the first cell that takes it, and nowhere else.
const CELLS: &[Cell] = &[
    Cell {
        file: "examples/palette/main.robo",
        objects: &["block3", "block4"],
        places: &["palette.L10"],
        held: "pick block5",
        last: "move block5 to palette.L10",
    },
    Cell {
        file: "examples/handover/main.robo",
        objects: &["box3", "box2"],
        places: &["shelf.S2"],
        held: "pick box5",
        last: "move box5 to shelf.S2",
    },
    Cell {
        file: "examples/die_assembly/main.robo",
        objects: &["bolt_b", "bolt_d", "die"],
        places: &["tray.T1"],
        held: "pick bolt_b",
        last: "move bolt_b to tray.T1",
    },
];

/// One piece of a command form of the speech projection.
#[derive(Clone, Debug)]
enum Piece {
    Word(String),
    /// An optional word (`[ the ]`, `[ to ]`).
    Optional(String),
    /// An input slot: the scene rule (`robotc_object`, `robotc_place`, `robotc_thing`)
    /// whose description, or a deictic word and a click, fills it.
    Slot(String),
}

/// A command form: one path through a command alternative, every group of words at one
/// of its alternatives (each alternative of each group is its own form), with the
/// alternative's tag (what it does).
#[derive(Clone, Debug)]
struct Form {
    pieces: Vec<Piece>,
    tag: String,
}

fn rule_index(sg: &SpeechGrammar, name: &str) -> usize {
    sg.rules
        .iter()
        .position(|r| r.name == name)
        .unwrap_or_else(|| panic!("rule {name}"))
}

fn is_scene_rule(name: &str) -> bool {
    name.starts_with("robotc_")
}

/// The optional slot the projection writes for an input: `[ ( <robotc_deictic> |
/// <robotc_ROLE> ) ]`.
fn slot_of(items: &[SItem]) -> Option<String> {
    let [SItem::OneOf(alts)] = items else {
        return None;
    };
    let refs: Vec<&str> = alts
        .iter()
        .filter_map(|a| match a.items.as_slice() {
            [SItem::Ref(r)] => Some(r.as_str()),
            _ => None,
        })
        .collect();
    match refs.as_slice() {
        [d, role] if *d == DEICTIC_RULE && is_scene_rule(role) => Some(role.to_string()),
        _ => None,
    }
}

/// Every form of a sequence of items: the product of its groups' alternatives.
fn expand(sg: &SpeechGrammar, items: &[SItem], tag: &str, depth: usize) -> Vec<Form> {
    assert!(depth < 16, "the grammar nests deeper than a command can");
    let mut acc = vec![Form {
        pieces: Vec::new(),
        tag: tag.to_string(),
    }];
    for it in items {
        let options: Vec<Form> = match it {
            SItem::Word(w) => vec![Form {
                pieces: vec![Piece::Word(w.clone())],
                tag: String::new(),
            }],
            SItem::Optional(v) => {
                if let Some(role) = slot_of(v) {
                    vec![Form {
                        pieces: vec![Piece::Slot(role)],
                        tag: String::new(),
                    }]
                } else if let [SItem::Word(w)] = v.as_slice() {
                    vec![Form {
                        pieces: vec![Piece::Optional(w.clone())],
                        tag: String::new(),
                    }]
                } else {
                    panic!("an optional part the forms do not know: {v:?}")
                }
            }
            SItem::OneOf(alts) => alts
                .iter()
                .flat_map(|a| expand(sg, &a.items, a.tag.as_deref().unwrap_or(""), depth + 1))
                .collect(),
            SItem::Ref(r) if !is_scene_rule(r) => {
                let rule = &sg.rules[rule_index(sg, r)];
                rule.alts
                    .iter()
                    .flat_map(|a| expand(sg, &a.items, a.tag.as_deref().unwrap_or(""), depth + 1))
                    .collect()
            }
            SItem::Ref(r) => vec![Form {
                pieces: vec![Piece::Slot(r.clone())],
                tag: String::new(),
            }],
            SItem::Garbage => panic!("the standard grammar has no wildcard"),
        };
        let mut next = Vec::new();
        for f in &acc {
            for o in &options {
                let mut g = f.clone();
                g.pieces.extend(o.pieces.iter().cloned());
                if g.tag.is_empty() {
                    g.tag = o.tag.clone();
                }
                next.push(g);
            }
        }
        acc = next;
    }
    acc
}

/// The shortest description the scene rule gives `name` (its tag), optional words left
/// out: `block3` is "block three", `palette.L10` "palette l ten".
fn description(sg: &SpeechGrammar, rule: &str, name: &str) -> Option<Vec<String>> {
    let tag = name.replace('.', "_");
    sg.rules[rule_index(sg, rule)]
        .alts
        .iter()
        .filter(|a| a.tag.as_deref() == Some(tag.as_str()))
        .map(|a| {
            a.items
                .iter()
                .filter_map(|i| match i {
                    SItem::Word(w) => Some(w.clone()),
                    _ => None,
                })
                .collect::<Vec<_>>()
        })
        .min_by_key(|w| w.len())
}

const DEICTIC_WORDS: &[&str] = &["this", "that", "here", "there"];

/// A form said: its words, and the inputs (REPL lines) its slots need.
#[derive(Clone, Debug)]
struct Sentence {
    words: Vec<String>,
    inputs: Vec<Pointing>,
    prefix: Option<&'static str>,
    tag: String,
    /// Which of [`CELLS`] it is said in.
    cell: usize,
}

impl Sentence {
    /// A run of the queue changes the world for good (an undo does not take it back):
    /// such a trial has a session of its own.
    fn alone(&self) -> bool {
        self.tag == "execute"
    }
}

/// A click or a point, as a REPL line and as an event.
#[derive(Clone, Debug)]
struct Pointing {
    line: String,
    event: String,
}

fn click(name: &str) -> Pointing {
    Pointing {
        line: format!("click {name}"),
        event: format!("\"modality\": \"select\", \"target\": \"{name}\""),
    }
}

/// A point at `name`: 5 mm above an object's top, at a slot's point (mm).
fn point(s: &mut Session, name: &str) -> Pointing {
    let scene = s.scene();
    let e = scene.by_name(name).expect("in the scene");
    let x = scene.entry(e).unwrap();
    let mut p = x.position;
    if matches!(e, Entity::Object(_)) {
        p[2] += x.half[2] + 0.005;
    }
    let [x, y, z] = p.map(|v| v * 1000.0);
    Pointing {
        line: format!("point {x:.1} {y:.1} {z:.1}"),
        event: format!("\"modality\": \"point\", \"x\": {x:.1}, \"y\": {y:.1}, \"z\": {z:.1}"),
    }
}

/// How a form's slots are filled: said (a description; after a deictic word of the
/// grammar, a click), a deictic word and a click, or a deictic word and a point.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Fill {
    Spoken,
    DeicticClick,
    DeicticPoint,
}

fn realise(
    sg: &SpeechGrammar,
    s: &mut Session,
    cell: usize,
    form: &Form,
    fill: Fill,
    skip: usize,
) -> Option<Sentence> {
    let c = &CELLS[cell];
    let mut words: Vec<String> = Vec::new();
    let mut inputs = Vec::new();
    // The objects from the `skip`th on, round the list.
    let n = c.objects.len();
    let rotated: Vec<&str> = c
        .objects
        .iter()
        .cycle()
        .skip(skip)
        .take(n)
        .copied()
        .collect();
    let (mut objects, mut places) = (rotated.iter(), c.places.iter());
    let mut deictics = ["this", "that"].iter();
    for (i, p) in form.pieces.iter().enumerate() {
        match p {
            Piece::Word(w) => words.push(w.clone()),
            // `the` is said where the grammar allows it, `to` before a place said.
            Piece::Optional(w) => {
                let before_slot = form.pieces[i + 1..]
                    .iter()
                    .find(|q| !matches!(q, Piece::Optional(_)))
                    .is_some_and(|q| matches!(q, Piece::Slot(_)));
                if w == "the" && before_slot && fill == Fill::Spoken || w == "to" && before_slot {
                    words.push(w.clone());
                }
            }
            Piece::Slot(rule) => {
                let name = if rule == "robotc_place" {
                    *places.next()?
                } else {
                    *objects.next()?
                };
                let after_deictic = words
                    .last()
                    .is_some_and(|w| DEICTIC_WORDS.contains(&w.as_str()));
                let input = |s: &mut Session| match fill {
                    Fill::DeicticPoint => point(s, name),
                    _ => click(name),
                };
                if after_deictic {
                    inputs.push(input(s));
                } else if fill == Fill::Spoken {
                    words.extend(description(sg, rule, name)?);
                } else {
                    let d = if rule == "robotc_place" {
                        "here"
                    } else {
                        deictics.next()?
                    };
                    words.push(d.to_string());
                    inputs.push(input(s));
                }
            }
        }
    }
    let prefix = if form.tag.starts_with("holding_") || form.tag == "undo" || form.tag == "execute"
    {
        Some(c.held)
    } else if form.tag.starts_with("last_") {
        Some(c.last)
    } else {
        None
    };
    Some(Sentence {
        words,
        inputs,
        prefix,
        tag: form.tag.clone(),
        cell,
    })
}

/// The replies that say what a trial did (not the echo of what was heard, nor what a
/// partial result prepared): queued, undone, stopped, executed, rejected, refused,
/// asked, not understood.
fn decisive(line: &str) -> bool {
    [
        "queued",
        "undone",
        "stopped",
        "executing",
        "nothing to",
        "rejected",
        "refused",
        "? ",
        "not understood",
    ]
    .iter()
    .any(|k| line.starts_with(k))
}

/// What a trial does: its decisive replies and the queue after it.
#[derive(Clone, Debug, PartialEq)]
struct Outcome {
    said: Vec<String>,
    queue: Vec<String>,
}

/// Whether a reply changed something (queued, undid, stopped or ran).
fn acts(line: &str) -> bool {
    ["queued", "undone", "stopped", "executing"]
        .iter()
        .any(|k| line.starts_with(k))
}

impl Outcome {
    /// Whether the trial's utterance changed anything: a reply that acts, other than
    /// the prefix's own (`queued 1: pick block5`, always the first).
    fn acted(&self, prefix: Option<&str>) -> bool {
        let skip = usize::from(prefix.is_some());
        self.said.iter().skip(skip).any(|l| acts(l))
    }
}

/// Seconds between trials (past the fusion window: nothing carries over).
const TRIAL_S: f64 = 100.0;
/// The delimiter after each trial: its reply marks the trial's end in the REPL's output.
const MARK: &str = "window 10";

/// The session's own answer to the typed sentence: what the sentence means.
fn typed(s: &mut Session, t0: f64, sent: &Sentence, sg: &SpeechGrammar) -> Outcome {
    let mut said = Vec::new();
    let feed = |s: &mut Session, t: f64, line: String, said: &mut Vec<String>| {
        for r in reply::lines(&s.input(t, Input::Line(line))) {
            if decisive(&r) {
                said.push(r);
            }
        }
    };
    // The prefix's own reply (`queued 1: pick block5`) is part of the trial in the REPL's
    // output too.
    if let Some(p) = sent.prefix {
        feed(s, t0, p.to_string(), &mut said);
    }
    let words = sentences::to_parser_words(sg, &sent.words).join(" ");
    feed(s, t0 + 3.0, format!("say {words}"), &mut said);
    for (k, i) in sent.inputs.iter().enumerate() {
        feed(s, t0 + 3.5 + k as f64 * 0.5, i.line.clone(), &mut said);
    }
    let queue = s.queue_texts();
    for _ in 0..4 {
        s.input(t0 + 30.0, Input::Line("undo".into()));
    }
    Outcome { said, queue }
}

fn session(cell: usize) -> Session {
    let loaded = driver::load(&[PathBuf::from(CELLS[cell].file)]).unwrap();
    let c = driver::check_symbolic(&loaded, None);
    Session::new(c.program, loaded.map, None).expect("a session")
}

fn speech_grammar(cell: usize) -> SpeechGrammar {
    let loaded = driver::load(&[PathBuf::from(CELLS[cell].file)]).unwrap();
    let c = driver::check_symbolic(&loaded, None);
    let mut map = loaded.map;
    let (graph, spans, _) = robotc_speech::repl_grammar(&c.program, &mut map, None);
    let dict = Dictionary::load(&dict_path(None))
        .expect("cmudict-en-us.dict (apt-get install pocketsphinx-en-us)");
    let (sg, diags) = robotc_speech::speech_grammar(&c.program, &graph, &spans, &dict, "cell");
    sg.unwrap_or_else(|| panic!("{diags:?}"))
}

/// A form's shape, the same in every cell (its words and slots, not their fill).
fn shape(f: &Form) -> String {
    format!("{:?} {}", f.pieces, f.tag)
}

/// One sentence per command form: on the first cell that takes it, the first fill the
/// session takes as a command that does something (queues, undoes, stops or runs) and
/// asks nothing, and what it means. The forms no cell takes are returned apart.
fn test_set(sgs: &[SpeechGrammar]) -> (Vec<(Sentence, Outcome)>, Vec<String>) {
    let mut out: Vec<(Sentence, Outcome)> = Vec::new();
    let mut left: Vec<Form> = Vec::new();
    for (cell, sg) in sgs.iter().enumerate() {
        let mut s = session(cell);
        let root = &sg.rules[sg.root];
        let forms: Vec<Form> = root
            .alts
            .iter()
            .flat_map(|a| expand(sg, &a.items, a.tag.as_deref().unwrap_or(""), 0))
            .collect();
        let mut t = 0.0;
        let mut still = Vec::new();
        for (k, form) in forms.iter().enumerate() {
            // The first cell tries every form, the others what is left.
            if cell > 0 && !left.iter().any(|f| shape(f) == shape(form)) {
                continue;
            }
            // Alternate which fill is tried first, so that both kinds are in the set.
            let fills = if k % 2 == 0 {
                [Fill::Spoken, Fill::DeicticClick, Fill::DeicticPoint]
            } else {
                [Fill::DeicticClick, Fill::Spoken, Fill::DeicticPoint]
            };
            let mut found = None;
            // Each fill with the cell's objects in their order first, then starting
            // from the next object (a form about burrs needs the part that has them).
            let tries = (0..CELLS[cell].objects.len()).flat_map(|k| fills.map(|f| (k, f)));
            for (skip, fill) in tries {
                let Some(sent) = realise(sg, &mut s, cell, form, fill, skip) else {
                    continue;
                };
                let ws: Vec<&str> = sent.words.iter().map(String::as_str).collect();
                assert!(
                    sentences::accepts(sg, &ws),
                    "\"{}\" is not a sentence of the projection",
                    sent.words.join(" ")
                );
                t += TRIAL_S;
                let o = if sent.alone() {
                    typed(&mut session(cell), TRIAL_S, &sent, sg)
                } else {
                    typed(&mut s, t, &sent, sg)
                };
                let asks = o.said.iter().any(|l| l.starts_with("? "));
                if o.acted(sent.prefix) && !asks {
                    found = Some((sent, o));
                    break;
                }
            }
            match found {
                // Forms of the same words (the same sentence with another tag) are one.
                Some((sent, o)) => {
                    if !out
                        .iter()
                        .any(|(x, _)| x.cell == cell && x.words == sent.words)
                    {
                        out.push((sent, o))
                    }
                }
                None => still.push(form.clone()),
            }
        }
        left = still;
    }
    (out, left.iter().map(|f| format!("{f:?}")).collect())
}

/// A condition of the test set: voice, rate, floor.
#[derive(Clone, Debug)]
struct Condition {
    voice: &'static str,
    rate: u32,
    floor: (&'static str, f64),
}

fn conditions() -> Vec<Condition> {
    let mut v = Vec::new();
    for &voice in VOICES {
        for &rate in RATES {
            for &floor in FLOORS {
                v.push(Condition { voice, rate, floor });
            }
        }
    }
    v
}

/// An utterance of the run: its sentence (if in-grammar), its file, its condition.
struct Utterance {
    cond: usize,
    wav: PathBuf,
    seconds: f64,
    trial: Trial,
}

impl Utterance {
    /// `text` synthesised in condition `cond` as `dir/name.wav`.
    fn synthesised(dir: &Path, name: &str, text: &str, cond: usize, trial: Trial) -> Utterance {
        let c = &conditions()[cond];
        let wav = synth::synthesise_on(dir, name, text, c.voice, c.rate, c.floor.1);
        let seconds = robotc_speech::wav::read(&wav).unwrap().seconds();
        Utterance {
            cond,
            wav,
            seconds,
            trial,
        }
    }
}

enum Trial {
    Command(Sentence, Outcome),
    Outside(String),
}

/// The events of one condition's trials for `robotc repl --events`: the prefix, the
/// audio, the inputs, then the delimiter and undos.
fn events(utts: &[&Utterance]) -> String {
    let mut out = String::new();
    for (k, u) in utts.iter().enumerate() {
        let t0 = (k + 1) as f64 * TRIAL_S;
        let (prefix, inputs): (Option<&str>, &[Pointing]) = match &u.trial {
            Trial::Command(s, _) => (s.prefix, &s.inputs),
            // Something queued first, so that an undo or a stop heard would show.
            Trial::Outside(_) => (Some(CELLS[0].held), &[]),
        };
        if let Some(p) = prefix {
            out += &format!("{{\"t\": {t0}, \"modality\": \"statement\", \"text\": \"{p}\"}}\n");
        }
        out += &format!(
            "{{\"t\": {}, \"modality\": \"audio\", \"path\": \"{}\"}}\n",
            t0 + 0.5,
            u.wav.display()
        );
        let end = t0 + 0.5 + u.seconds;
        for (j, i) in inputs.iter().enumerate() {
            out += &format!("{{\"t\": {}, {}}}\n", end + 0.5 + j as f64 * 0.5, i.event);
        }
        let m = |t: f64, line: &str| {
            format!("{{\"t\": {t}, \"modality\": \"command\", \"line\": \"{line}\"}}\n")
        };
        out += &m(t0 + 30.0, "queue");
        out += &m(t0 + 30.0, MARK);
        for _ in 0..4 {
            out += &m(t0 + 31.0, "undo");
        }
    }
    out
}

/// Runs the REPL over one condition's trials; per trial its decisive replies and queue.
fn robotc_run(dir: &Path, cell: usize, run: usize, utts: &[&Utterance]) -> Vec<Outcome> {
    let file = dir.join(format!("events{cell}-{run}.jsonl"));
    std::fs::write(&file, events(utts)).unwrap();
    let o = Command::new(BIN)
        .args(["repl", CELLS[cell].file, "--events", file.to_str().unwrap()])
        .output()
        .expect("robotc runs");
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let mut out = Vec::new();
    let mut said = Vec::new();
    let mut queue = Vec::new();
    let mut after_mark = false;
    for line in text.lines() {
        if line.starts_with("fusion window: ") || line.starts_with("window: ") {
            out.push(Outcome {
                said: std::mem::take(&mut said),
                queue: std::mem::take(&mut queue),
            });
            after_mark = true;
            continue;
        }
        if line.starts_with("undone") || line.starts_with("nothing to undo") {
            if after_mark {
                continue;
            }
        } else {
            after_mark = false;
        }
        if let Some(q) = line.strip_prefix("  ").and_then(|l| {
            let (n, rest) = l.split_once(". ")?;
            n.parse::<usize>().ok().map(|_| rest.to_string())
        }) {
            queue.push(q);
        } else if decisive(line) && !line.starts_with("nothing to undo") {
            said.push(line.to_string());
        }
    }
    assert_eq!(
        out.len(),
        utts.len(),
        "one delimiter per trial:\n{text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// `pocketsphinx_continuous`'s words for a file (its default settings, the same model
/// and dictionary and the exported grammar): its hypotheses joined.
fn pocketsphinx(wav: &Path, gram: &Path, dict: &Path) -> String {
    let model = robotc_speech::decoder::ModelPaths::locate(dict);
    let o = match Command::new("pocketsphinx_continuous")
        .args([
            "-infile",
            wav.to_str().unwrap(),
            "-jsgf",
            gram.to_str().unwrap(),
            "-hmm",
            model.hmm.to_str().unwrap(),
            "-dict",
            dict.to_str().unwrap(),
            "-logfn",
            "/dev/null",
        ])
        .output()
    {
        Ok(o) => o,
        Err(e) => panic!("`pocketsphinx_continuous` cannot run ({e}): {PS}"),
    };
    String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

fn share(n: usize, of: usize) -> String {
    format!("{n}/{of} = {:.1} %", 100.0 * n as f64 / of.max(1) as f64)
}

#[test]
fn robotc_queues_at_least_as_many_commands_as_pocketsphinx_decodes_exactly() {
    let started = std::time::Instant::now();
    let sgs: Vec<SpeechGrammar> = (0..CELLS.len()).map(speech_grammar).collect();
    let (set, left_out) = test_set(&sgs);
    eprintln!(
        "{} command forms said; left out (no command when typed in any cell):",
        set.len()
    );
    for l in &left_out {
        eprintln!("  {l}");
    }
    for (s, o) in &set {
        eprintln!(
            "  {} \"{}\" {:?} [{}] -> {:?}",
            CELLS[s.cell].file,
            s.words.join(" "),
            s.inputs.iter().map(|i| &i.line).collect::<Vec<_>>(),
            s.tag,
            o.said
        );
    }
    let dir = tmpdir("versus");
    let grams: Vec<PathBuf> = sgs
        .iter()
        .enumerate()
        .map(|(k, sg)| {
            let gram = dir.join(format!("cell{k}.gram"));
            std::fs::write(&gram, robotc_speech::write::jsgf(sg)).unwrap();
            gram
        })
        .collect();
    let dict = dict_path(None);
    let conds = conditions();
    let mut utts = Vec::new();
    for ci in 0..conds.len() {
        for (k, (s, o)) in set.iter().enumerate() {
            let (name, text) = (format!("c{ci}u{k}"), s.words.join(" "));
            let trial = Trial::Command(s.clone(), o.clone());
            utts.push(Utterance::synthesised(&dir, &name, &text, ci, trial));
        }
    }
    let synthesised = started.elapsed().as_secs_f64();
    // Two threads: pocketsphinx over every file, robotc condition by condition.
    let (ps_words, robotc_out) = std::thread::scope(|sc| {
        let ps = sc.spawn(|| {
            utts.iter()
                .map(|u| {
                    let Trial::Command(s, _) = &u.trial else {
                        unreachable!()
                    };
                    pocketsphinx(&u.wav, &grams[s.cell], &dict)
                })
                .collect::<Vec<_>>()
        });
        // Per condition and cell one session; a trial that runs the queue alone.
        let mut outs: Vec<Option<Outcome>> = vec![None; utts.len()];
        let cell_of = |u: &Utterance| match &u.trial {
            Trial::Command(s, _) => (s.cell, s.alone()),
            Trial::Outside(_) => (0, false),
        };
        for ci in 0..conds.len() {
            for cell in 0..CELLS.len() {
                let shared: Vec<usize> = (0..utts.len())
                    .filter(|&i| utts[i].cond == ci && cell_of(&utts[i]) == (cell, false))
                    .collect();
                if !shared.is_empty() {
                    let mine: Vec<&Utterance> = shared.iter().map(|&i| &utts[i]).collect();
                    for (i, o) in shared.iter().zip(robotc_run(&dir, cell, ci, &mine)) {
                        outs[*i] = Some(o);
                    }
                }
                for i in (0..utts.len())
                    .filter(|&i| utts[i].cond == ci && cell_of(&utts[i]) == (cell, true))
                {
                    outs[i] = Some(robotc_run(&dir, cell, 1000 + i, &[&utts[i]]).remove(0));
                }
            }
        }
        let outs: Vec<Outcome> = outs.into_iter().map(|o| o.expect("run")).collect();
        (ps.join().unwrap(), outs)
    });
    // Per condition: (robotc correct, pocketsphinx exact, utterances).
    let mut per: BTreeMap<usize, (usize, usize, usize)> = BTreeMap::new();
    let mut misses = Vec::new();
    for ((u, heard), got) in utts.iter().zip(&ps_words).zip(&robotc_out) {
        let Trial::Command(s, want) = &u.trial else {
            unreachable!()
        };
        let e = per.entry(u.cond).or_default();
        e.2 += 1;
        let said = s.words.join(" ");
        let ok = got == want;
        let exact = *heard == said;
        e.0 += usize::from(ok);
        e.1 += usize::from(exact);
        if !ok || !exact {
            let c = &conds[u.cond];
            misses.push(format!(
                "[{} {} {}] \"{said}\": robotc {} {:?}, pocketsphinx {} \"{heard}\"",
                c.voice,
                c.rate,
                c.floor.0,
                if ok { "ok" } else { "MISS" },
                got.said,
                if exact { "ok" } else { "MISS" },
            ));
        }
    }
    for m in &misses {
        eprintln!("  {m}");
    }
    let total = per
        .values()
        .fold((0, 0, 0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2));
    eprintln!("| voice | rate | floor | robotc queued correctly | pocketsphinx_continuous exact |");
    for (ci, (r, p, n)) in &per {
        let c = &conds[*ci];
        eprintln!(
            "| {} | {} | {} | {} | {} |",
            c.voice,
            c.rate,
            c.floor.0,
            share(*r, *n),
            share(*p, *n)
        );
    }
    eprintln!(
        "| all | | | {} | {} |",
        share(total.0, total.2),
        share(total.1, total.2)
    );
    eprintln!(
        "{} utterances, synthesised in {synthesised:.0} s, {:.0} s in all",
        total.2,
        started.elapsed().as_secs_f64()
    );
    assert!(
        total.0 >= total.1,
        "robotc queued {} correctly, pocketsphinx decoded {} exactly",
        share(total.0, total.2),
        share(total.1, total.2)
    );
}

/// Everyday sentences outside the grammar besides the speech tests' six
/// (`OUT_OF_GRAMMAR`): requests, small talk and shop-floor talk, some with the grammar's
/// words in them.
const MORE_OUTSIDE: &[&str] = &[
    "could you help me with this report",
    "i will be back after lunch",
    "did you see the game last night",
    "we need to move the meeting to friday",
    "the forklift is blocking the loading bay",
    "put the kettle on would you",
    "stop by my office later",
    "the next shipment arrives on monday",
    "who left the lights on in the warehouse",
    "can we order more packing tape",
    "my shift ends at six",
    "the conveyor belt is making a strange noise",
    "please call the maintenance team",
    "i think the printer is out of paper",
    "let us take a short break",
    "the block party is on saturday",
    "do not forget your safety glasses",
    "how many pallets did we ship today",
    "thanks for your help yesterday",
    "the parking lot is full again",
    "have a nice weekend",
    "where did i put my keys",
    "that was a long day",
    "the new hire starts next week",
    "it is too cold in here",
    "turn the radio down a little",
];

#[test]
fn out_of_grammar_speech_queues_nothing_in_98_percent_of_utterances() {
    let started = std::time::Instant::now();
    let sg = speech_grammar(0);
    let dir = tmpdir("versus-outside");
    let conds = conditions();
    let mut utts = Vec::new();
    for ci in 0..conds.len() {
        let outside = super::OUT_OF_GRAMMAR.iter().chain(MORE_OUTSIDE);
        for (k, text) in outside.enumerate() {
            let ws: Vec<&str> = text.split_whitespace().collect();
            assert!(
                !sentences::accepts(&sg, &ws),
                "\"{text}\" is in the grammar"
            );
            let trial = Trial::Outside(text.to_string());
            utts.push(Utterance::synthesised(
                &dir,
                &format!("c{ci}o{k}"),
                text,
                ci,
                trial,
            ));
        }
    }
    // Two threads, a condition at a time each.
    let outs: Vec<Vec<Outcome>> = std::thread::scope(|sc| {
        let handles: Vec<_> = (0..2)
            .map(|half| {
                let (utts, dir, n) = (&utts, &dir, conds.len());
                sc.spawn(move || {
                    (0..n)
                        .filter(|ci| ci % 2 == half)
                        .map(|ci| {
                            let mine: Vec<&Utterance> =
                                utts.iter().filter(|u| u.cond == ci).collect();
                            (ci, robotc_run(dir, 0, ci, &mine))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<(usize, Vec<Outcome>)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|(ci, _)| *ci);
        all.into_iter().map(|(_, o)| o).collect()
    });
    let mut acted = Vec::new();
    let mut per = vec![(0usize, 0usize); conds.len()];
    for (ci, out) in outs.iter().enumerate() {
        let mine: Vec<&Utterance> = utts.iter().filter(|u| u.cond == ci).collect();
        for (u, o) in mine.iter().zip(out) {
            let Trial::Outside(text) = &u.trial else {
                unreachable!()
            };
            per[ci].1 += 1;
            // The prefix's own `queued 1: pick block5` (the first reply) is not the
            // utterance's.
            let did: Vec<&String> = o.said.iter().skip(1).filter(|l| acts(l)).collect();
            if did.is_empty() {
                per[ci].0 += 1;
            } else {
                let c = &conds[ci];
                acted.push(format!(
                    "[{} {} {}] \"{text}\": {did:?}",
                    c.voice, c.rate, c.floor.0
                ));
            }
        }
    }
    for a in &acted {
        eprintln!("  acted: {a}");
    }
    for (ci, (q, n)) in per.iter().enumerate() {
        let c = &conds[ci];
        eprintln!(
            "| {} | {} | {} | {} |",
            c.voice,
            c.rate,
            c.floor.0,
            share(*q, *n)
        );
    }
    let quiet: usize = per.iter().map(|p| p.0).sum();
    let n: usize = per.iter().map(|p| p.1).sum();
    eprintln!(
        "out-of-grammar utterances that queued, undid or stopped nothing: {} ({:.0} s)",
        share(quiet, n),
        started.elapsed().as_secs_f64()
    );
    assert!(
        quiet * 100 >= n * 98,
        "only {} queued nothing: {acted:#?}",
        share(quiet, n)
    );
}
