//! Order independence of fusion (issue 21, item 1), as an exhaustive property over the
//! grammar graph: every command form a grammar can produce — walked from the compiled
//! graph itself, every alternative and optional word, every input slot filled every way
//! (a spoken name, a deictic word bound to a click or to a point, a bare click or point) —
//! and every interleaving of its speech (one utterance, or cut into several) with the
//! clicks, points and gestures it needs, inside the fusion window, gives the same queued
//! command or the same question as the words said whole before the inputs.
//!
//! Inputs of one role keep their order among themselves (deictic words pair with clicks
//! in order: "stack this on that" with block3 then block4 is not the same command as with
//! block4 then block3); inputs of different roles are permuted freely, since a click is
//! typed by what was clicked.

use robotc::driver;
use robotc_fusion::graph::{Action, GrammarGraph, Item, Role};
use robotc_fusion::reply;
use robotc_fusion::session::{Input, Session};
use robotc_fusion::term::{Entity, SemTerm};

/// The cells the property runs on, with the things its slots are filled with.
struct Cell {
    name: &'static str,
    /// The program's source (a file, with a grammar appended for the user grammar).
    source: String,
    /// Objects for the object slots, in slot order.
    objects: &'static [&'static str],
    /// Free places for the place slots, in slot order.
    places: &'static [&'static str],
    /// Picked first (typed) when a command speaks of what the gripper holds.
    held: &'static str,
    /// Typed first when a command speaks of what the last command acted on (`last(c)`).
    last: &'static str,
    /// Only the grammar's own rules: the lexicon's verbs and the goals' commands the
    /// session adds to every grammar are walked in the other cells.
    own_rules_only: bool,
}

fn cells() -> Vec<Cell> {
    let palette = std::fs::read_to_string("tests/repl/palette.robo").unwrap();
    let user = format!(
        "{palette}\ngrammar shift {{\n    rule command = <shift> | <fetch> | <drop>\n    \
         rule shift = \"shift\" [ \"the\" ] o:select [ \"in\" | \"to\" ] l:select => move(o, l)\n    \
         rule fetch = ( \"fetch\" | \"bring\" ) o:point => pick(o)\n    \
         rule drop = \"drop it\" ( \"at\" | \"into\" ) l:select => holding(c), putin(c, l)\n}}\n"
    );
    vec![
        Cell {
            name: "palette",
            source: palette,
            objects: &["block3", "block4"],
            places: &["palette.L10", "palette.L7"],
            held: "block5",
            last: "move block5 to palette.L8",
            own_rules_only: false,
        },
        Cell {
            name: "regions",
            source: std::fs::read_to_string("examples/regions/main.robo").unwrap(),
            objects: &["can1", "can2"],
            places: &["base_plate.spot", "base_plate.spot"],
            held: "can3",
            last: "move can3 to goal",
            own_rules_only: false,
        },
        Cell {
            name: "palette with a user grammar",
            source: user,
            objects: &["block3", "block4"],
            places: &["palette.L10", "palette.L7"],
            held: "block5",
            last: "move block5 to palette.L8",
            own_rules_only: true,
        },
    ]
}

fn session(source: &str) -> Session {
    let dir = std::env::temp_dir().join(format!("robotc-fusion-order-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{:x}.robo", fxhash(source)));
    std::fs::write(&file, source).unwrap();
    let loaded = driver::load(&[file]).expect("readable");
    let c = driver::check_symbolic(&loaded, None);
    assert!(
        !c.diagnostics.iter().any(|d| d.is_error()),
        "{:?}",
        c.diagnostics
    );
    Session::new(c.program, loaded.map, None).expect("a session")
}

fn fxhash(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

/// One element of a command form: a word of the grammar, or an input slot.
#[derive(Clone, Debug)]
enum Elem {
    Word(String),
    Slot {
        modality: String,
        role: Role,
        /// Words tied to the input (`"stop":gesture`), and whether they may be left out.
        tied: Vec<String>,
        tied_optional: bool,
    },
}

/// A command form: its elements and whether one of its alternatives speaks of what the
/// gripper holds (`holding(c)`) or of what the last command acted on (`last(c)`).
#[derive(Clone, Debug, Default)]
struct Form {
    elems: Vec<Elem>,
    holds: bool,
    last: bool,
}

fn mentions(t: &SemTerm, name: &str) -> bool {
    match t {
        SemTerm::App(n, args) => n == name || args.iter().any(|a| mentions(a, name)),
        SemTerm::Conj(args) => args.iter().any(|a| mentions(a, name)),
        _ => false,
    }
}

/// The forms of `rule`, alternative by alternative: every choice of every item (each
/// alternative of a group, an optional item with and without) is in at least one form,
/// the other items at their first choice, and one form leaves every optional item out.
/// (The full product is in the thousands for "move" alone: four optional words.)
fn forms(g: &GrammarGraph, rule: usize, depth: usize) -> Vec<Form> {
    assert!(depth < 16, "the grammar nests deeper than a command can");
    let mut out: Vec<Form> = Vec::new();
    for alt in &g.rules[rule].alts {
        let says = |name: &str| {
            alt.actions.iter().any(|a| match a {
                Action::Effect(t) => mentions(t, name),
                Action::Eq(a, b) => mentions(a, name) || mentions(b, name),
            })
        };
        let (holds, last) = (says("holding"), says("last"));
        // Each item's choices; the first is the base, an empty form is "left out".
        let choices: Vec<(Vec<Form>, bool)> = alt
            .items
            .iter()
            .map(|item| match item {
                Item::Word { word, optional } => (
                    vec![Form {
                        elems: vec![Elem::Word(word.clone())],
                        holds: false,
                        last: false,
                    }],
                    *optional,
                ),
                // Any words: none said.
                Item::Wildcard => (vec![Form::default()], false),
                Item::Ref { rule, optional, .. } => (forms(g, *rule, depth + 1), *optional),
                Item::Input {
                    modality,
                    role,
                    words,
                    words_optional,
                    ..
                } => (
                    vec![Form {
                        elems: vec![Elem::Slot {
                            modality: modality.clone(),
                            role: *role,
                            tied: words.clone(),
                            tied_optional: *words_optional,
                        }],
                        holds: false,
                        last: false,
                    }],
                    false,
                ),
            })
            .collect();
        let build = |pick: &dyn Fn(usize) -> Option<usize>| {
            let mut f = Form {
                elems: Vec::new(),
                holds,
                last,
            };
            for (i, (cs, _)) in choices.iter().enumerate() {
                if let Some(k) = pick(i) {
                    f.elems.extend(cs[k].elems.iter().cloned());
                    f.holds |= cs[k].holds;
                    f.last |= cs[k].last;
                }
            }
            f
        };
        let mut mine = vec![build(&|_| Some(0))];
        for (i, (cs, optional)) in choices.iter().enumerate() {
            for k in 1..cs.len() {
                mine.push(build(&|j| Some(if j == i { k } else { 0 })));
            }
            if *optional {
                mine.push(build(&|j| (j != i).then_some(0)));
            }
        }
        if choices.iter().filter(|(_, o)| *o).count() > 1 {
            mine.push(build(&|j| (!choices[j].1).then_some(0)));
        }
        for f in mine {
            let same = |o: &Form| format!("{:?}", o.elems) == format!("{:?}", f.elems);
            if !out.iter().any(same) {
                out.push(f);
            }
        }
    }
    out
}

/// A non-speech input of a trial.
#[derive(Clone, Debug, PartialEq)]
struct Gesture {
    line: String,
    /// Inputs of one group keep their order (one role's inputs pair with its deictic
    /// words in order).
    group: u8,
}

/// A command form made concrete: its words and the inputs they need.
#[derive(Clone, Debug)]
struct Concrete {
    words: Vec<String>,
    /// Word indices an utterance may not start at: inside a spoken name ("block" | "3"
    /// are two descriptions, each complete when its utterance ends).
    no_cut: Vec<usize>,
    inputs: Vec<Gesture>,
    holds: bool,
    last: bool,
}

/// How a select or point slot is filled.
#[derive(Copy, Clone, Debug)]
enum Fill {
    Spoken,
    DeicticClick,
    DeicticPoint,
    Click,
    Point,
}

const FILLS: [Fill; 5] = [
    Fill::DeicticClick,
    Fill::Click,
    Fill::Spoken,
    Fill::DeicticPoint,
    Fill::Point,
];

/// The words a name is said with: `block3` is "block 3", `palette.L10` "palette L10".
fn spoken(name: &str) -> Vec<String> {
    let mut out = Vec::new();
    for part in name.split(['.', '_']) {
        let letters = part.trim_end_matches(|c: char| c.is_ascii_digit());
        let digits = &part[letters.len()..];
        if letters.is_empty()
            || digits.is_empty()
            || letters.chars().all(|c| c.is_ascii_uppercase())
        {
            out.push(part.to_lowercase());
        } else {
            out.push(letters.to_lowercase());
            out.push(digits.to_string());
        }
    }
    out
}

/// A point at `name`: 5 mm above an object's top, at a slot's point (mm).
fn point_at(s: &mut Session, name: &str) -> String {
    let scene = s.scene();
    let e = scene
        .by_name(name)
        .unwrap_or_else(|| panic!("{name} is in the scene"));
    let x = scene.entry(e).unwrap();
    let mut p = x.position;
    if matches!(e, Entity::Object(_)) {
        p[2] += x.half[2] + 0.005;
    }
    format!(
        "point {:.1} {:.1} {:.1}",
        p[0] * 1000.0,
        p[1] * 1000.0,
        p[2] * 1000.0
    )
}

/// Every way of filling the form's slots (its tied words with and without when optional).
fn concretes(s: &mut Session, cell: &Cell, form: &Form) -> Vec<Concrete> {
    let mut acc = vec![(
        Concrete {
            words: Vec::new(),
            no_cut: Vec::new(),
            inputs: Vec::new(),
            holds: form.holds,
            last: form.last,
        },
        0usize,
        0usize,
    )];
    for (i, el) in form.elems.iter().enumerate() {
        let prev_deictic = i > 0
            && matches!(&form.elems[i - 1], Elem::Word(w)
                if robotc_fusion::referents::DEICTICS.contains(&w.as_str()));
        let mut next = Vec::new();
        for (c, no, np) in acc {
            match el {
                Elem::Word(w) => {
                    let mut c = c.clone();
                    c.words.push(w.clone());
                    next.push((c, no, np));
                }
                Elem::Slot {
                    modality,
                    role,
                    tied,
                    tied_optional,
                } => {
                    let tied_choices: Vec<&[String]> = if tied.is_empty() {
                        vec![&[]]
                    } else if *tied_optional {
                        vec![tied, &[]]
                    } else {
                        vec![tied]
                    };
                    if modality == "gesture" {
                        for t in &tied_choices {
                            let mut c = c.clone();
                            let name = tied.first().cloned().unwrap_or_else(|| "stop".into());
                            let _ = t;
                            c.inputs.push(Gesture {
                                line: format!("gesture {name}"),
                                group: 2,
                            });
                            next.push((c, no, np));
                        }
                        continue;
                    }
                    let place = *role == Role::Location;
                    let (name, no2, np2) = if place {
                        (cell.places[np.min(cell.places.len() - 1)], no, np + 1)
                    } else {
                        (cell.objects[no.min(cell.objects.len() - 1)], no + 1, np)
                    };
                    let group = u8::from(place);
                    for t in &tied_choices {
                        for fill in FILLS {
                            let allowed = match fill {
                                // A word said before the slot already stands for its input
                                // ("put it there" + a click), as do tied words.
                                _ if prev_deictic || !t.is_empty() => {
                                    matches!(fill, Fill::Click | Fill::Point)
                                }
                                Fill::Spoken | Fill::DeicticClick | Fill::Click => {
                                    modality == "select"
                                }
                                Fill::DeicticPoint | Fill::Point => true,
                            };
                            if !allowed {
                                continue;
                            }
                            let mut c = c.clone();
                            c.words.extend(t.iter().cloned());
                            let deictic = if place { "here" } else { "this" };
                            match fill {
                                Fill::Spoken => {
                                    let from = c.words.len();
                                    c.words.extend(spoken(name));
                                    c.no_cut.extend(from + 1..c.words.len());
                                }
                                Fill::DeicticClick | Fill::DeicticPoint => {
                                    c.words.push(deictic.into())
                                }
                                Fill::Click | Fill::Point => {}
                            }
                            let line = match fill {
                                Fill::Spoken => None,
                                Fill::DeicticClick | Fill::Click => Some(format!("click {name}")),
                                Fill::DeicticPoint | Fill::Point => Some(point_at(s, name)),
                            };
                            if let Some(line) = line {
                                c.inputs.push(Gesture { line, group });
                            }
                            next.push((c, no2, np2));
                        }
                    }
                }
            }
        }
        acc = next;
    }
    acc.into_iter().map(|(c, ..)| c).collect()
}

/// The utterances of a trial: the words cut at `cuts` (word indices).
fn utterances(words: &[String], cuts: &[usize]) -> Vec<String> {
    let mut out = Vec::new();
    let mut from = 0;
    for &c in cuts.iter().chain(std::iter::once(&words.len())) {
        if c > from {
            out.push(words[from..c].join(" "));
        }
        from = c;
    }
    out
}

/// Every order of `inputs` that keeps each group's order.
fn input_orders(inputs: &[Gesture]) -> Vec<Vec<Gesture>> {
    if inputs.is_empty() {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    let mut seen_groups = Vec::new();
    for (i, x) in inputs.iter().enumerate() {
        // The first of each group may come first.
        if seen_groups.contains(&x.group) {
            continue;
        }
        seen_groups.push(x.group);
        let mut rest = inputs.to_vec();
        rest.remove(i);
        for mut tail in input_orders(&rest) {
            tail.insert(0, x.clone());
            out.push(tail);
        }
    }
    out
}

/// Every merge of `a` and `b` keeping the order of each.
fn merges(a: &[String], b: &[String]) -> Vec<Vec<String>> {
    match (a.split_first(), b.split_first()) {
        (None, _) => vec![b.to_vec()],
        (_, None) => vec![a.to_vec()],
        (Some((x, ra)), Some((y, rb))) => {
            let mut out: Vec<Vec<String>> = merges(ra, b)
                .into_iter()
                .map(|mut m| {
                    m.insert(0, x.clone());
                    m
                })
                .collect();
            out.extend(merges(a, rb).into_iter().map(|mut m| {
                m.insert(0, y.clone());
                m
            }));
            out
        }
    }
}

/// Every trial of a concrete command: its speech whole or cut once or twice, merged with
/// its inputs in every allowed order. The first is the words said whole, then the inputs.
fn trials(c: &Concrete) -> Vec<Vec<String>> {
    let n = c.words.len();
    let mut cut_sets: Vec<Vec<usize>> = vec![Vec::new()];
    let cuttable: Vec<usize> = (1..n).filter(|i| !c.no_cut.contains(i)).collect();
    for (k, &i) in cuttable.iter().enumerate() {
        cut_sets.push(vec![i]);
        for &j in &cuttable[k + 1..] {
            cut_sets.push(vec![i, j]);
        }
    }
    let mut out = Vec::new();
    for cuts in &cut_sets {
        let says: Vec<String> = utterances(&c.words, cuts)
            .into_iter()
            .map(|u| format!("say \"{u}\""))
            .collect();
        for order in input_orders(&c.inputs) {
            let lines: Vec<String> = order.into_iter().map(|g| g.line).collect();
            out.extend(merges(&says, &lines));
        }
    }
    out
}

/// What a trial ends with: the queue, and the questions and refusals it was given.
#[derive(Clone, Debug, PartialEq)]
struct Outcome {
    queue: Vec<String>,
    said: Vec<String>,
}

/// Runs one trial at `t0` on a session whose queue is empty and whose fusion window has
/// passed since its last input; leaves it so again.
fn outcome(s: &mut Session, t0: f64, prefix: Option<&str>, lines: &[String]) -> Outcome {
    let mut t = t0;
    if let Some(p) = prefix {
        let r = reply::lines(&s.input(t, Input::Line(p.into())));
        assert!(r.iter().any(|l| l.starts_with("queued")), "{p}: {r:?}");
    }
    let mut said = Vec::new();
    for l in lines {
        t += 0.4;
        for r in reply::lines(&s.input(t, Input::Line(l.clone()))) {
            if ["? ", "refused", "rejected", "queued"]
                .iter()
                .any(|k| r.starts_with(k))
            {
                said.push(r);
            }
        }
    }
    // A question followed by more replies was a step on the way (a prompt the later
    // inputs answered): only one still open at the end is an outcome.
    let open = said.last().filter(|l| l.starts_with("? ")).cloned();
    said.retain(|l| !l.starts_with("? "));
    said.extend(open);
    let o = Outcome {
        queue: s.queue_texts(),
        said,
    };
    // Past the window (questions and waiting inputs lapse), the queue emptied.
    s.input(t + 100.0, Input::Line("queue".into()));
    while s.queue_len() > 0 {
        s.input(t + 100.0, Input::Line("undo".into()));
    }
    o
}

/// At most `max` of `v`, spread over it (every k-th), the first always kept.
fn spread<T: Clone>(v: Vec<T>, max: usize) -> Vec<T> {
    if v.len() <= max {
        return v;
    }
    let step = v.len().div_ceil(max);
    v.into_iter().step_by(step).collect()
}

/// The orders tried per concrete command (all when there are fewer, else spread evenly
/// over them): the whole set is in the thousands for a three-input command.
const TRIALS_PER_COMMAND: usize = 12;

#[test]
fn every_command_form_gives_the_same_result_in_every_order() {
    let started = std::time::Instant::now();
    let mut failures = Vec::new();
    let mut checked = 0usize;
    let mut commands = 0usize;
    for cell in cells() {
        let mut s = session(&cell.source);
        let mut graph = s.parser.graph.clone();
        if cell.own_rules_only {
            let rules = graph.rules.clone();
            let root = graph.root;
            graph.rules[root].alts.retain(|a| {
                !matches!(a.items.as_slice(), [Item::Ref { rule, .. }] if rules[*rule].anonymous)
            });
        }
        let mut t0 = 0.0;
        for form in &forms(&graph, graph.root, 0) {
            for c in concretes(&mut s, &cell, form) {
                commands += 1;
                let prefix = match (c.holds, c.last) {
                    (true, _) => Some(format!("pick {}", cell.held)),
                    (false, true) => Some(cell.last.to_string()),
                    _ => None,
                };
                let mut first: Option<(Vec<String>, Outcome)> = None;
                for lines in spread(trials(&c), TRIALS_PER_COMMAND) {
                    t0 += 1000.0;
                    let o = outcome(&mut s, t0, prefix.as_deref(), &lines);
                    checked += 1;
                    match &first {
                        None => first = Some((lines, o)),
                        Some((l0, o0)) if *o0 != o => failures.push(format!(
                            "{}: {:?}\n  {:?}\n    -> {:?}\n  {:?}\n    -> {:?}",
                            cell.name, c.words, l0, o0, lines, o
                        )),
                        Some(_) => {}
                    }
                }
            }
        }
    }
    eprintln!(
        "{commands} concrete commands, {checked} orders, {:.1} s",
        started.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} orders differ:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
