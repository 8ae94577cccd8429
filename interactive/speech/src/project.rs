//! The speech projection of a 3MG grammar graph: what can be *said*.
//!
//! - Spoken words stay; words the recogniser's dictionary lacks are written as the
//!   dictionary words they are made of (`woodenblock` → `wooden block`, remembered in
//!   [`SpeechGrammar::spoken_forms`] so the recognised words can be joined again before
//!   the multimodal parser sees them), else reported with their rule.
//! - An input of another modality (`o:select`, `o:point`) becomes optional: the click
//!   may supply it. In its place a deictic word (`this`, `that`) or a spoken description
//!   of something in the scene that fits the input's role may be said ("block three",
//!   "brown block", "palette l ten", "object four") — exactly the descriptions the
//!   parser resolves against the scene (every word is checked with
//!   [`SceneIndex::word_matches`]).
//! - Words tied to an input (`"here":select`) are spoken; a gesture's own name
//!   (`"stop":gesture`) is not, so an alternative that is only a gesture is dropped.
//! - Groups and optional phrases (anonymous rules) are written inline; named rules stay
//!   rules. A wildcard is SRGS's `GARBAGE` (JSGF: any word of the grammar, repeated).

use crate::dict::Dictionary;
use robotc_diagnostics::{registry as codes, Diagnostic, Span};
use robotc_fusion::graph::{Action, GrammarGraph, Item, Role};
use robotc_fusion::referents::SceneIndex;
use robotc_fusion::term::{Entity, SemTerm};
use robotc_sema::model::Program;
use std::collections::{BTreeMap, BTreeSet, HashMap};

#[derive(Clone, Debug, PartialEq)]
pub enum SItem {
    Word(String),
    Optional(Vec<SItem>),
    OneOf(Vec<SAlt>),
    Ref(String),
    /// Any words (the 3MG wildcard `*`).
    Garbage,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct SAlt {
    pub items: Vec<SItem>,
    /// Semantic tag: what the alternative does (`pick`, `holding_putin`) or names
    /// (`block3`).
    pub tag: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SRule {
    pub name: String,
    pub public: bool,
    pub alts: Vec<SAlt>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SpeechGrammar {
    pub name: String,
    pub rules: Vec<SRule>,
    /// Index of the root rule in `rules`.
    pub root: usize,
    /// Recognised word sequences the parser knows as one word (`wooden block` →
    /// `woodenblock`).
    pub spoken_forms: Vec<(Vec<String>, String)>,
    /// Words the dictionary lacks, with the pronunciation (the acoustic model's phones)
    /// the letter-to-sound step gave them: the session dictionary the recogniser adds
    /// to its own (docs/speech.md, "Letter to sound").
    pub pronunciations: Vec<(String, Vec<String>)>,
}

/// Names of the rules the exporter adds.
pub const DEICTIC_RULE: &str = "robotc_deictic";
pub const GARBAGE_RULE: &str = "robotc_garbage";

fn role_rule(role: Role) -> &'static str {
    match role {
        Role::Object => "robotc_object",
        Role::Location => "robotc_place",
        Role::Any => "robotc_thing",
    }
}

const DEICTICS: &[&str] = &["this", "that"];

const NUMBER_WORDS: &[&str] = &[
    "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
];

/// What the projection needs.
pub struct Projection<'a> {
    pub program: &'a Program,
    pub graph: &'a GrammarGraph,
    pub scene: &'a SceneIndex,
    pub dict: &'a Dictionary,
    /// Where each named rule is defined (for diagnostics).
    pub rule_spans: &'a HashMap<String, Span>,
    /// The grammar's name in the exported file.
    pub name: &'a str,
}

struct Ctx<'a> {
    pj: &'a Projection<'a>,
    names: Vec<String>,
    diags: Vec<Diagnostic>,
    reported: BTreeSet<(String, String)>,
    spoken_forms: BTreeMap<Vec<String>, String>,
    pronunciations: BTreeMap<String, Vec<String>>,
    roles_used: BTreeSet<&'static str>,
    garbage_used: bool,
}

/// Projects the grammar graph; `None` when an error makes the grammar unusable (the
/// diagnostics say why).
pub fn project(pj: &Projection) -> (Option<SpeechGrammar>, Vec<Diagnostic>) {
    let g = pj.graph;
    let mut cx = Ctx {
        pj,
        names: Vec::new(),
        diags: Vec::new(),
        reported: BTreeSet::new(),
        pronunciations: BTreeMap::new(),
        spoken_forms: BTreeMap::new(),
        roles_used: BTreeSet::new(),
        garbage_used: false,
    };
    if g.rules.is_empty() {
        cx.diags.push(
            Diagnostic::error(
                codes::SPEECH_EMPTY,
                "the grammar has no rules: there is nothing to say", None
            )
            .with_help("add a `grammar` block, or leave the program without one to use the standard English grammar"),
        );
        return (None, cx.diags);
    }
    // Rule names, made safe for SRGS ids and JSGF rule names, and unique.
    let mut taken: BTreeSet<String> = [DEICTIC_RULE, GARBAGE_RULE]
        .iter()
        .chain(["robotc_object", "robotc_place", "robotc_thing"].iter())
        .map(|s| s.to_string())
        .collect();
    for r in &g.rules {
        let mut n: String = r
            .name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        if n.is_empty() || n.starts_with(|c: char| c.is_ascii_digit()) {
            n.insert(0, 'r');
        }
        let base = n.clone();
        let mut k = 2;
        while taken.contains(&n) {
            n = format!("{base}_{k}");
            k += 1;
        }
        taken.insert(n.clone());
        cx.names.push(n);
    }
    let mut rules = Vec::new();
    let mut index = HashMap::new();
    for (i, r) in g.rules.iter().enumerate() {
        if r.anonymous && i != g.root {
            continue;
        }
        let alts = cx.alts_of(i, 0);
        index.insert(cx.names[i].clone(), rules.len());
        rules.push(SRule {
            name: cx.names[i].clone(),
            public: i == g.root,
            alts,
        });
    }
    let Some(&root) = index.get(&cx.names[g.root]) else {
        return (None, cx.diags);
    };
    // Rules the exporter adds.
    if !cx.roles_used.is_empty() {
        rules.push(SRule {
            name: DEICTIC_RULE.into(),
            public: false,
            alts: DEICTICS
                .iter()
                .map(|w| SAlt {
                    items: vec![SItem::Word(w.to_string())],
                    tag: None,
                })
                .collect(),
        });
    }
    for role in [Role::Object, Role::Location, Role::Any] {
        if cx.roles_used.contains(role_rule(role)) {
            let mut alts = cx.descriptions(role);
            // A place may be pointed at by "here" ("move this here"). Not "there": after
            // the optional "the" before every input, pyjsgf (a literal matched as a
            // prefix) reads "there" as "the" + "re" and rejects the sentence, so the
            // exported file would not be read as written; the parser takes typed "there".
            if role != Role::Object {
                alts.push(SAlt {
                    items: vec![SItem::Word("here".to_string())],
                    tag: None,
                });
            }
            rules.push(SRule {
                name: role_rule(role).into(),
                public: false,
                alts,
            });
        }
    }
    let mut sg = SpeechGrammar {
        name: pj.name.to_string(),
        rules,
        root,
        spoken_forms: cx
            .spoken_forms
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect(),
        pronunciations: cx
            .pronunciations
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect(),
    };
    if cx.garbage_used {
        let vocab: BTreeSet<String> = vocabulary(&sg);
        sg.rules.push(SRule {
            name: GARBAGE_RULE.into(),
            public: false,
            alts: vocab
                .into_iter()
                .map(|w| SAlt {
                    items: vec![SItem::Word(w)],
                    tag: None,
                })
                .collect(),
        });
    }
    prune_empty(&mut sg);
    let mut diags = cx.diags;
    diags.extend(check(&sg));
    if sg.rules[sg.root].alts.is_empty() {
        diags.push(
            Diagnostic::error(
                codes::SPEECH_EMPTY,
                format!(
                    "nothing can be said: every alternative of `{}` needs another modality or was dropped",
                    g.rules[g.root].name
                ),
                pj.rule_spans
                    .get(&g.rules[g.root].name)
                    .copied()
                    .unwrap_or_default(),
            )
            .with_help("give the root rule an alternative with spoken words"),
        );
    }
    if diags.iter().any(|d| d.is_error()) {
        return (None, diags);
    }
    (Some(sg), diags)
}

/// Every word the grammar can produce, sorted.
pub fn vocabulary(sg: &SpeechGrammar) -> BTreeSet<String> {
    fn walk(items: &[SItem], out: &mut BTreeSet<String>) {
        for it in items {
            match it {
                SItem::Word(w) => {
                    out.insert(w.clone());
                }
                SItem::Optional(v) => walk(v, out),
                SItem::OneOf(alts) => {
                    for a in alts {
                        walk(&a.items, out);
                    }
                }
                _ => {}
            }
        }
    }
    let mut out = BTreeSet::new();
    for r in &sg.rules {
        for a in &r.alts {
            walk(&a.items, &mut out);
        }
    }
    out
}

impl Ctx<'_> {
    fn span_of(&self, rule: usize) -> Span {
        let name = &self.pj.graph.rules[rule].name;
        let base = name.split('#').next().unwrap_or(name);
        self.pj.rule_spans.get(base).copied().unwrap_or_default()
    }

    fn shown_rule(&self, rule: usize) -> String {
        let name = &self.pj.graph.rules[rule].name;
        name.split('#').next().unwrap_or(name).to_string()
    }

    /// The spoken form of a grammar word: itself, or the dictionary words it is made of.
    /// `None` when the dictionary has neither (reported once per word and rule).
    fn spoken(&mut self, word: &str, rule: usize) -> Option<Vec<String>> {
        let w = word.to_lowercase();
        if self.pj.dict.contains(&w) {
            return Some(vec![w]);
        }
        if let Some(parts) = self.pj.dict.split_compound(&w) {
            self.spoken_forms.insert(parts.clone(), w);
            return Some(parts);
        }
        let rname = self.shown_rule(rule);
        let lexicon = rname.starts_with("lexicon:");
        // A word of the program's grammar is said as the letter-to-sound step spells it;
        // the lexicon's verbs (Spanish among them) are not, English rules would say them
        // wrongly.
        let learned = if lexicon {
            None
        } else {
            match self.pj.dict.learn(&w) {
                Ok(phones) => {
                    self.pronunciations.insert(w.clone(), phones);
                    return Some(vec![w]);
                }
                Err(why) => Some(why),
            }
        };
        if self.reported.insert((rname.clone(), w.clone())) {
            let d = if lexicon {
                Diagnostic::warning(
                    codes::SPEECH_LEXICON_WORD,
                    format!(
                        "the lexicon word `{w}` (rule `{rname}`) is not in the recogniser's dictionary: its commands are not exported"
                    ), None
                )
                .with_note(format!("dictionary: {}", self.pj.dict.path.display()))
                .with_help("say the verb in the recogniser's language, or add the word to the dictionary (--dict)")
            } else {
                Diagnostic::error(
                    codes::SPEECH_UNKNOWN_WORD,
                    format!(
                        "the word `{w}` of rule `{rname}` is not in the recogniser's dictionary"
                    ),
                    self.span_of(rule),
                )
                .with_primary_message(format!("rule `{rname}` uses `{w}`"))
                .with_note(format!("dictionary: {}", self.pj.dict.path.display()))
                .with_note(format!(
                    "no pronunciation from letter to sound: {}",
                    learned.unwrap_or_default()
                ))
                .with_help(
                    "use a word the recogniser knows, or a dictionary that has it (--dict FILE)",
                )
            };
            self.diags.push(d);
        }
        None
    }

    /// The alternatives of graph rule `r`, projected. Alternatives that cannot be said
    /// (unknown words in lexicon rules, nothing spoken at all) are left out.
    fn alts_of(&mut self, r: usize, depth: usize) -> Vec<SAlt> {
        let g = self.pj.graph;
        let mut out = Vec::new();
        for a in &g.rules[r].alts {
            let mut ok = true;
            let items = self.items(r, &a.items, depth, &mut ok);
            if !ok || !has_word(&items) {
                continue;
            }
            let alt = SAlt {
                items,
                tag: tag_of(&a.actions),
            };
            if !out.contains(&alt) {
                out.push(alt);
            }
        }
        out
    }

    fn items(&mut self, r: usize, items: &[Item], depth: usize, ok: &mut bool) -> Vec<SItem> {
        let g = self.pj.graph;
        let mut out = Vec::new();
        for it in items {
            match it {
                Item::Word { word, optional } => match self.spoken(word, r) {
                    Some(ws) => {
                        let ws: Vec<SItem> = ws.into_iter().map(SItem::Word).collect();
                        if *optional {
                            out.push(SItem::Optional(ws));
                        } else {
                            out.extend(ws);
                        }
                    }
                    None => *ok = false,
                },
                Item::Wildcard => {
                    self.garbage_used = true;
                    out.push(SItem::Garbage);
                }
                Item::Ref { rule, optional, .. } => {
                    let callee = &g.rules[*rule];
                    let inner = if callee.anonymous && depth < 32 {
                        let alts = self.alts_of(*rule, depth + 1);
                        if alts.is_empty() {
                            if !*optional {
                                *ok = false;
                            }
                            continue;
                        }
                        inline(alts)
                    } else {
                        vec![SItem::Ref(self.names[*rule].clone())]
                    };
                    if *optional {
                        out.push(SItem::Optional(inner));
                    } else {
                        out.extend(inner);
                    }
                }
                Item::Input {
                    modality,
                    role,
                    words,
                    words_optional,
                    ..
                } => {
                    let spoken_modality = modality == "select" || modality == "point";
                    if !words.is_empty() {
                        // Tied words: spoken for clicks and pointing, the input's own
                        // name for a gesture (nothing to say). The parser takes a single
                        // tied word.
                        if !spoken_modality || words.len() != 1 {
                            continue;
                        }
                        match self.spoken(&words[0], r) {
                            Some(ws) => {
                                let ws: Vec<SItem> = ws.into_iter().map(SItem::Word).collect();
                                if *words_optional {
                                    out.push(SItem::Optional(ws));
                                } else {
                                    out.extend(ws);
                                }
                            }
                            None => *ok = false,
                        }
                        continue;
                    }
                    if !spoken_modality {
                        continue;
                    }
                    let rr = role_rule(*role);
                    self.roles_used.insert(rr);
                    out.push(SItem::Optional(vec![SItem::OneOf(vec![
                        SAlt {
                            items: vec![SItem::Ref(DEICTIC_RULE.into())],
                            tag: None,
                        },
                        SAlt {
                            items: vec![SItem::Ref(rr.into())],
                            tag: None,
                        },
                    ])]));
                }
            }
        }
        out
    }

    /// Spoken descriptions of everything in the scene that fits `role`, each word checked
    /// against what the parser matches. Words the dictionary lacks drop their phrase
    /// (reported once).
    fn descriptions(&mut self, role: Role) -> Vec<SAlt> {
        let p = self.pj.program;
        let scene = self.pj.scene;
        let mut out: Vec<SAlt> = Vec::new();
        let mut seen: BTreeMap<Vec<String>, usize> = BTreeMap::new();
        for entry in &scene.entries {
            let fits = match (role, entry.entity) {
                (Role::Any, _) => true,
                (Role::Location, Entity::Slot(_)) => true,
                (Role::Location, Entity::Object(_)) => !entry.movable,
                (Role::Object, Entity::Object(_)) => true,
                (Role::Object, Entity::Slot(_)) => false,
            };
            if !fits {
                continue;
            }
            for phrase in phrases(p, entry.entity) {
                // Every token must describe the entry as the parser sees it.
                if phrase.is_empty()
                    || !phrase.iter().all(|t| SceneIndex::word_matches(entry, t))
                    || robotc_fusion::referents::FILLERS.contains(&phrase[0].as_str())
                {
                    continue;
                }
                let mut spoken = Vec::new();
                let mut ok = true;
                for t in &phrase {
                    match self.scene_word(t, &entry.name) {
                        Some(ws) => spoken.extend(ws),
                        None => ok = false,
                    }
                }
                if !ok {
                    continue;
                }
                match seen.get(&spoken) {
                    Some(&i) => {
                        // Said of several things: no tag names one of them.
                        out[i].tag = None;
                    }
                    None => {
                        seen.insert(spoken.clone(), out.len());
                        // No article of its own: the grammar has its `[ "the" ]` where
                        // it wants one, and every optional word is one more place for a
                        // recogniser to insert a short word.
                        let items = spoken.into_iter().map(SItem::Word).collect();
                        out.push(SAlt {
                            items,
                            tag: Some(tag_word(&entry.name)),
                        });
                    }
                }
            }
        }
        out
    }

    fn scene_word(&mut self, token: &str, entity: &str) -> Option<Vec<String>> {
        if self.pj.dict.contains(token) {
            return Some(vec![token.to_string()]);
        }
        if let Some(parts) = self.pj.dict.split_compound(token) {
            self.spoken_forms.insert(parts.clone(), token.to_string());
            return Some(parts);
        }
        let why = match self.pj.dict.learn(token) {
            Ok(phones) => {
                self.pronunciations.insert(token.to_lowercase(), phones);
                return Some(vec![token.to_lowercase()]);
            }
            Err(why) => why,
        };
        if self.reported.insert(("<scene>".into(), token.to_string())) {
            self.diags.push(
                Diagnostic::warning(
                    codes::SPEECH_SCENE_WORD,
                    format!(
                        "`{token}` (describing `{entity}`) is not in the recogniser's dictionary: descriptions with it are not exported"
                    ), None
                )
                .with_note(format!("dictionary: {}", self.pj.dict.path.display()))
                .with_note(format!("no pronunciation from letter to sound: {why}"))
                .with_help("click or point at it instead, or give it a label of dictionary words"),
            );
        }
        None
    }
}

/// Alternatives written inline: one alternative is its items; several a `one-of`.
fn inline(alts: Vec<SAlt>) -> Vec<SItem> {
    if alts.len() == 1 && alts[0].tag.is_none() {
        return alts.into_iter().next().map(|a| a.items).unwrap_or_default();
    }
    vec![SItem::OneOf(alts)]
}

fn has_word(items: &[SItem]) -> bool {
    items.iter().any(|it| match it {
        SItem::Word(_) | SItem::Ref(_) | SItem::Garbage => true,
        SItem::Optional(v) => has_word(v),
        SItem::OneOf(alts) => alts.iter().any(|a| has_word(&a.items)),
    })
}

/// The tag of an alternative: the skills and control actions it calls (a declared goal's
/// command: `achieve_NAME`), `_`-joined.
fn tag_of(actions: &[Action]) -> Option<String> {
    fn walk(t: &SemTerm, out: &mut Vec<String>) {
        match t {
            SemTerm::App(n, args) if n == robotc_fusion::lexicon::SENSE => {
                // A lexicon verb: its skill depends on the target.
                if let Some(SemTerm::Atom(verb)) = args.first() {
                    out.push(verb.clone());
                }
            }
            SemTerm::App(n, args) if n == robotc_fusion::goals::ACHIEVE => {
                // A declared goal's command: which goal it reaches.
                if let Some(SemTerm::Atom(goal)) = args.first() {
                    out.push(format!("{n}_{goal}"));
                }
            }
            SemTerm::App(n, args) => {
                if n != "call" && n != "property" {
                    out.push(n.clone());
                }
                for a in args {
                    walk(a, out);
                }
            }
            SemTerm::Conj(items) => {
                for a in items {
                    walk(a, out);
                }
            }
            SemTerm::Atom(a) if robotc_fusion::graph::CONTROL_ACTIONS.contains(&a.as_str()) => {
                out.push(a.clone())
            }
            _ => {}
        }
    }
    let mut names = Vec::new();
    for a in actions {
        match a {
            Action::Effect(t) => walk(t, &mut names),
            Action::Eq(l, r) => {
                walk(l, &mut names);
                walk(r, &mut names);
            }
        }
    }
    let names: Vec<String> = names
        .into_iter()
        .map(|n| tag_word(&n))
        .filter(|n| !n.is_empty())
        .collect();
    if names.is_empty() {
        None
    } else {
        Some(names.join("_"))
    }
}

/// A name as a tag word: `[A-Za-z0-9_]` only (`palette.L10` → `palette_L10`).
pub fn tag_word(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// `block3` → `block` + 3; `L10` → `l` + 10.
fn stem_number(part: &str) -> (String, Option<u32>) {
    let lower = part.to_lowercase();
    let stem = lower.trim_end_matches(|c: char| c.is_ascii_digit());
    let digits = &lower[stem.len()..];
    (stem.to_string(), digits.parse().ok())
}

/// The words of a name part as spoken (digits as number words up to ten, which is what
/// the parser reads as digits); `None` when a number has no spoken form the parser
/// knows.
fn spoken_part(part: &str) -> Option<Vec<String>> {
    let (stem, n) = stem_number(part);
    let mut out = Vec::new();
    if !stem.is_empty() {
        out.push(stem);
    }
    if let Some(n) = n {
        if !(1..=10).contains(&n) {
            return None;
        }
        out.push(NUMBER_WORDS[n as usize].to_string());
    }
    Some(out)
}

fn name_phrase(name: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    for part in name
        .split(robotc_fusion::referents::NAME_SEPARATORS)
        .filter(|s| !s.is_empty())
    {
        out.extend(spoken_part(part)?);
    }
    Some(out)
}

/// Phrases (parser words) that describe an entity: its name, the slot's own name, its
/// label, and `[colour] kind [number]`.
pub fn phrases(p: &Program, e: Entity) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    let mut push = |v: Option<Vec<String>>| {
        if let Some(v) = v {
            if !v.is_empty() && !out.contains(&v) {
                out.push(v);
            }
        }
    };
    match e {
        Entity::Object(o) => {
            let obj = &p.objects[o];
            push(name_phrase(&obj.name));
            if let Some(l) = &obj.props.label {
                push(name_phrase(l));
            }
            let kind = p.kinds[obj.kind].name.to_lowercase();
            // The built-in categories (`misc`, `part`, …) describe nothing.
            let builtin = obj.kind < p.kinds.len()
                && matches!(
                    kind.as_str(),
                    "part" | "tool" | "machine" | "bench" | "misc" | "human"
                )
                && p.kinds[obj.kind].parent.is_none();
            let number = obj
                .name
                .split(robotc_fusion::referents::NAME_SEPARATORS)
                .next_back()
                .and_then(|last| stem_number(last).1)
                .filter(|n| (1..=10).contains(n))
                .map(|n| NUMBER_WORDS[n as usize].to_string());
            let kind_words: Vec<String> = kind
                .split('_')
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            let colour = obj.props.color.as_ref().map(|c| c.to_lowercase());
            for with_colour in [false, true] {
                if (with_colour && colour.is_none()) || (builtin && kind != "bench") {
                    continue;
                }
                let mut base = Vec::new();
                if with_colour {
                    base.extend(colour.clone());
                }
                base.extend(kind_words.iter().cloned());
                push(Some(base.clone()));
                if let Some(n) = &number {
                    let mut b = base.clone();
                    b.push(n.clone());
                    push(Some(b));
                }
            }
            if obj.human {
                for w in ["operator", "person"] {
                    push(Some(vec![w.to_string()]));
                }
            }
        }
        // An object's `top` is spoken of as the object ("stack it on block four").
        Entity::Slot(s) if p.slots[s].name == "top" => {}
        Entity::Slot(s) => {
            push(name_phrase(&p.slot_path(s)));
            push(name_phrase(&p.slots[s].name));
        }
    }
    out
}

/// Drops references to rules that cannot produce a sentence (and the alternatives that
/// need them) until nothing changes.
fn prune_empty(sg: &mut SpeechGrammar) {
    loop {
        let empty: BTreeSet<String> = sg
            .rules
            .iter()
            .filter(|r| r.alts.is_empty())
            .map(|r| r.name.clone())
            .collect();
        if empty.is_empty() {
            return;
        }
        fn fix(items: &mut Vec<SItem>, empty: &BTreeSet<String>) -> bool {
            let mut ok = true;
            items.retain_mut(|it| match it {
                SItem::Ref(n) if empty.contains(n) => {
                    ok = false;
                    true
                }
                SItem::Optional(v) => fix(v, empty) && !v.is_empty(),
                SItem::OneOf(alts) => {
                    alts.retain_mut(|a| fix(&mut a.items, empty));
                    if alts.is_empty() {
                        ok = false;
                    }
                    true
                }
                _ => true,
            });
            ok
        }
        let mut changed = false;
        for r in &mut sg.rules {
            let before = r.alts.len();
            r.alts.retain_mut(|a| fix(&mut a.items, &empty));
            changed |= r.alts.len() != before;
        }
        // Rules that are empty and unreferenced go.
        let root_name = sg.rules[sg.root].name.clone();
        let before = sg.rules.len();
        sg.rules
            .retain(|r| !r.alts.is_empty() || r.name == root_name);
        sg.root = sg
            .rules
            .iter()
            .position(|r| r.name == root_name)
            .unwrap_or(0);
        if !changed && sg.rules.len() == before {
            return;
        }
    }
}

/// The exporter's own checks of a projected grammar: every rule reference names a rule,
/// rule names are unique, and no rule can begin with itself before a word (a click made
/// optional can do that).
pub fn check(sg: &SpeechGrammar) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let mut names: HashMap<&str, usize> = HashMap::new();
    for (i, r) in sg.rules.iter().enumerate() {
        if names.insert(r.name.as_str(), i).is_some() {
            diags.push(Diagnostic::error(
                codes::SPEECH_BAD_REFERENCE,
                format!("the exported grammar defines rule `{}` twice", r.name),
                None,
            ));
        }
    }
    fn refs<'a>(items: &'a [SItem], out: &mut Vec<&'a str>) {
        for it in items {
            match it {
                SItem::Ref(n) => out.push(n),
                SItem::Optional(v) => refs(v, out),
                SItem::OneOf(alts) => {
                    for a in alts {
                        refs(&a.items, out);
                    }
                }
                SItem::Garbage => out.push(GARBAGE_RULE),
                _ => {}
            }
        }
    }
    for r in &sg.rules {
        let mut out = Vec::new();
        for a in &r.alts {
            refs(&a.items, &mut out);
        }
        for n in out {
            if !names.contains_key(n) {
                diags.push(
                    Diagnostic::error(
                        codes::SPEECH_BAD_REFERENCE,
                        format!("rule `{}` refers to `<{n}>`, which the exported grammar does not define", r.name), None
                    )
                    .with_help("this is a defect of the exporter: please report it with the program"),
                );
            }
        }
    }
    if !diags.is_empty() {
        return diags;
    }
    // Left recursion in the projection.
    let n = sg.rules.len();
    let mut nullable = vec![false; n];
    fn null_items(items: &[SItem], nullable: &[bool], names: &HashMap<&str, usize>) -> bool {
        items.iter().all(|it| match it {
            SItem::Word(_) => false,
            SItem::Optional(_) | SItem::Garbage => true,
            SItem::Ref(r) => names.get(r.as_str()).is_some_and(|&i| nullable[i]),
            SItem::OneOf(alts) => alts.iter().any(|a| null_items(&a.items, nullable, names)),
        })
    }
    loop {
        let mut changed = false;
        for i in 0..n {
            if !nullable[i]
                && sg.rules[i]
                    .alts
                    .iter()
                    .any(|a| null_items(&a.items, &nullable, &names))
            {
                nullable[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    fn left(
        items: &[SItem],
        nullable: &[bool],
        names: &HashMap<&str, usize>,
        out: &mut Vec<usize>,
    ) -> bool {
        // Returns whether the whole sequence is nullable.
        for it in items {
            let null = match it {
                SItem::Word(_) => false,
                SItem::Garbage => true,
                SItem::Ref(r) => {
                    let i = names[r.as_str()];
                    out.push(i);
                    nullable[i]
                }
                SItem::Optional(v) => {
                    left(v, nullable, names, out);
                    true
                }
                SItem::OneOf(alts) => {
                    let mut any = false;
                    for a in alts {
                        any |= left(&a.items, nullable, names, out);
                    }
                    any
                }
            };
            if !null {
                return false;
            }
        }
        true
    }
    let mut corners: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, r) in sg.rules.iter().enumerate() {
        for a in &r.alts {
            left(&a.items, &nullable, &names, &mut corners[i]);
        }
    }
    for start in 0..n {
        let mut stack = corners[start].clone();
        let mut seen = vec![false; n];
        while let Some(x) = stack.pop() {
            if x == start {
                diags.push(
                    Diagnostic::error(
                        codes::SPEECH_LEFT_RECURSIVE,
                        format!(
                            "rule `{}` can begin with itself in its speech projection (an input before the recursion is optional when spoken)",
                            sg.rules[start].name
                        ), None
                    )
                    .with_help("put a spoken word before the recursive reference"),
                );
                break;
            }
            if !std::mem::replace(&mut seen[x], true) {
                stack.extend(corners[x].iter().copied());
            }
        }
    }
    diags
}
