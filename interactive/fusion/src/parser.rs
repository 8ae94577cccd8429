//! The central incremental parser of multimodal input: a pool of hypotheses over the
//! grammar graph, extended by every event as it arrives.
//!
//! A hypothesis is a position in the graph (a stack of rule frames), its variable
//! bindings, the inputs it has placed, and two kinds of fusion state:
//! - *deferred* inputs: a click the grammar expects here but that has not come yet (the
//!   speech went on past it — "put it here" before the click);
//! - *pending* events: clicks that came before the grammar wanted them (clicks first, or
//!   the location before the object); they are placed when a matching input is reached,
//!   typed by what was clicked (a slot is a location, a part an object).
//!
//! After each event, hypotheses that could not take it are dropped (speech words must
//! fit; the scene prunes spoken descriptions naming nothing), and so are those older than
//! the fusion window. A complete hypothesis becomes a command; when several complete
//! ones disagree, or a description fits several objects, the result is a question.
//!
//! Architecture invariant: the parser knows modalities only through
//! [`crate::modality::Modalities`] and the tokens they produce; adding a modality changes
//! nothing here.

use crate::graph::{Action, GrammarGraph, Item, Role};
use crate::lexicon::{Lexicon, Meaning, SENSE};
use crate::modality::{Modalities, Perceived, PointedAt, Token};
use crate::referents::{points_only, SceneIndex, FILLERS};
use crate::term::{Bindings, Entity, SemTerm, VarId};
use robotc_sema::model::Program;
use robotc_sema::world::World;

#[derive(Clone, Debug, PartialEq)]
struct Frame {
    rule: u32,
    alt: u32,
    pos: u32,
    base: VarId,
}

#[derive(Clone, Debug, PartialEq)]
struct Deferred {
    modality: String,
    var: VarId,
    role: Role,
    /// The deictic word that stands for the input ("this", "here"), for the replies.
    word: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
struct Describing {
    var: VarId,
    role: Role,
    modality: String,
    words: Vec<String>,
    cands: Vec<Entity>,
    /// The deictic word that began it ("this", "there"), if one did.
    said: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Hyp {
    stack: Vec<Frame>,
    b: Bindings,
    /// Completed frames (rule, alternative, variable base), children before parents.
    done: Vec<(u32, u32, VarId)>,
    deferred: Vec<Deferred>,
    /// Event ids placed nowhere yet.
    pending: Vec<usize>,
    used: Vec<usize>,
    /// What each point placed is at, by the role it fills (event id, thing).
    points: Vec<(usize, Entity)>,
    /// A point placed at one of two things about as near (event id): the readings are a
    /// question "pointing between", never the nearer by a hair.
    tie: Option<usize>,
    describing: Option<Describing>,
    /// Variables a spoken description narrowed to several entities.
    constraints: Vec<(VarId, Vec<Entity>)>,
    /// Sum of log confidences.
    pub score: f64,
    first_t: f64,
    /// A command given whole (an intent).
    direct: Option<Vec<SemTerm>>,
    /// Which request it belongs to: the number of inputs logged when its root began.
    born: usize,
    /// How many inputs it skipped to let words go on (filled later or not): inputs pair
    /// with the grammar's in order, so of two complete readings the one that skipped
    /// fewer is meant.
    skipped: u32,
}

/// A resolved argument of a command.
#[derive(Clone, Debug, PartialEq)]
pub enum Arg {
    Entity(Entity),
    /// A name passed through as written (`any human`, a quantity).
    Atom(String),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    Skill {
        name: String,
        args: Vec<Arg>,
    },
    Control(String),
    /// `achieve NAME` of a declared goal ([`crate::goals`]).
    Goal(String),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Still listening; `live` hypotheses remain.
    Listening {
        live: usize,
        hint: Option<String>,
    },
    Command(Vec<Effect>),
    Question(String),
    /// Several readings: the session keeps those that verify and asks which is meant
    /// ([`Parser::ask`]), or queues the only one.
    Ask(Ask),
    Refused(String),
    /// The input fits no hypothesis; the pool is as it was.
    NotUnderstood(String),
}

/// A question to be asked: the readings of one command, each by the thing it differs by.
#[derive(Clone, Debug, PartialEq)]
pub struct Ask {
    /// What is unclear ("which one", "two clicks for one target").
    pub lead: String,
    pub readings: Vec<(Entity, Vec<Effect>)>,
    /// Asked even when verification leaves one reading: two inputs for one role are a
    /// question, never a silent choice.
    pub always: bool,
    /// Things the words fit beyond the readings listed ([`MAX_READINGS`]).
    pub more: usize,
}

/// The most readings of one question (each is verified before it is offered).
pub const MAX_READINGS: usize = 12;

/// What the parser needs to know of the world to finish a command.
pub struct Context<'a> {
    pub program: &'a Program,
    /// The world after the queue.
    pub world: &'a World,
    pub scene: &'a SceneIndex,
    pub lexicon: &'a Lexicon,
    /// What "it" is when the gripper holds nothing (`last(c)`): the object the last
    /// command acted on.
    pub last_object: Option<usize>,
}

#[derive(Clone, Debug)]
struct Logged {
    t: f64,
    modality: String,
    token: Token,
}

/// A saved parser state.
#[derive(Clone)]
pub struct PoolState {
    pool: Vec<Hyp>,
    events: Vec<Logged>,
    loose: Vec<usize>,
    utterance: Option<(String, Vec<Hyp>, Vec<usize>)>,
    choices: Vec<(Entity, Vec<Effect>)>,
    asked: String,
    held: Option<(String, usize)>,
}

pub struct Parser {
    pub graph: GrammarGraph,
    pub modalities: Modalities,
    /// How far apart (s) the inputs of one command may be.
    pub window_s: f64,
    /// The most hypotheses kept after an event (best scores first).
    pub max_pool: usize,
    pool: Vec<Hyp>,
    events: Vec<Logged>,
    /// Non-speech events not yet part of a command.
    loose: Vec<usize>,
    /// The utterance being recognised: its id and the pool and loose events before it.
    utterance: Option<(String, Vec<Hyp>, Vec<usize>)>,
    /// When its last partial result came: an utterance whose final result does not come
    /// within the fusion window is given up.
    utterance_t: f64,
    /// Inputs the fusion window dropped, not yet replied to.
    expired: Vec<(String, Token)>,
    /// The most non-speech inputs that wait for a command at once ([`MAX_LOOSE`]): past
    /// it the oldest is dropped, with a reply, so that each input costs at most this much.
    pub max_loose: usize,
    /// Inputs dropped because too many waited, not yet replied to.
    dropped: Vec<(String, Token)>,
    /// A command being given (live hypotheses) was dropped by the window.
    expired_command: bool,
    /// The readings a question offered, in its order, by the thing each differs by.
    choices: Vec<(Entity, Vec<Effect>)>,
    /// What the points of the last command made were placed as (event id, thing).
    made_points: Vec<(usize, Entity)>,
    /// The refusal of a reading complete at an input while the request goes on ("remove
    /// the", a click: the noun may still come and choose the sense), and the number of its
    /// request: asked about while more may come, given when the request ends without more
    /// (`take_held_refusal`), dropped when more words make it a command or a refusal.
    held: Option<(String, usize)>,
    /// A held refusal whose request ended (the fusion window, or new words that do not go
    /// on with it), not yet replied to.
    held_expired: Option<String>,
    /// The question as asked (said again when a reply answers nothing) and when.
    asked: String,
    asked_t: f64,
}

const MAX_SETTLE_DEPTH: usize = 64;
const MAX_PENDING: usize = 4;
/// The default of [`Parser::max_loose`]: far more clicks than any command takes, few
/// enough that the work per input stays bounded (every input looks at the waiting ones).
pub const MAX_LOOSE: usize = 64;

/// Two things a point could be at whose distances differ by less than this (m) are a
/// question, never the nearer by a hair.
pub const POINT_MARGIN_M: f64 = 0.01;

/// What a point is at in an input of `role` (docs/repl.md, *Pointing*). The point is at
/// the things nothing else near stands on (a block, not the palette under it; a free
/// slot, not its fixture) and at the object a slot of those belongs to (block3 for a point
/// just above it, at `block3.top`), the nearest of them and those about as near; of these,
/// the ones that fit the role (an object to act on, a place to fill) and are `among` the
/// things a description names, when one does; of these, not one another stands on (a slot
/// over its object); the nearest — or the two nearest when they are about as near (a
/// question). Empty when none fits. It depends on the role only, not on when the point
/// came: a point before the words is at what it is at after them.
pub fn by_role(p: &PointedAt, role: Role, among: Option<&[Entity]>) -> Vec<(Entity, f64)> {
    let on = |below: usize, above: usize| p.stands.contains(&(below, above));
    let n = p.near.len();
    let mut at: Vec<usize> = Vec::new();
    for i in (0..n).filter(|&i| !(0..n).any(|j| on(i, j))) {
        at.push(i);
        if let Some(o) = p.owner.get(i).copied().flatten() {
            if !at.contains(&o) {
                at.push(o);
            }
        }
    }
    let d = |i: usize| p.near[i].1;
    let Some(d0) = at.iter().map(|&i| d(i)).min_by(f64::total_cmp) else {
        return Vec::new();
    };
    let fits = |i: usize| match (role, p.near[i].0) {
        (Role::Any, _) | (Role::Location, Entity::Slot(_)) | (Role::Object, Entity::Object(_)) => {
            true
        }
        (Role::Location, Entity::Object(_)) => !p.movable[i],
        (Role::Object, Entity::Slot(_)) => false,
    };
    let mut fit: Vec<usize> = at
        .into_iter()
        .filter(|&i| {
            d(i) - d0 < POINT_MARGIN_M && fits(i) && among.is_none_or(|a| a.contains(&p.near[i].0))
        })
        .collect();
    fit.sort_by(|&a, &b| d(a).total_cmp(&d(b)));
    let top: Vec<(Entity, f64)> = fit
        .iter()
        .filter(|&&i| !fit.iter().any(|&j| j != i && on(i, j)))
        .map(|&i| p.near[i])
        .collect();
    match top.as_slice() {
        [] => Vec::new(),
        [a, b, ..] if b.1 - a.1 < POINT_MARGIN_M => vec![*a, *b],
        [a, ..] => vec![*a],
    }
}

/// Whether `e` can stand for an input of `role`: a slot (or a fixture) is a place, a part or
/// a tool an object.
pub fn fits(role: Role, e: Entity, scene: &SceneIndex) -> bool {
    match (role, e) {
        (Role::Any, _) => true,
        (Role::Location, Entity::Slot(_)) => true,
        (Role::Location, Entity::Object(_)) => scene.entry(e).is_some_and(|x| !x.movable),
        (Role::Object, Entity::Object(_)) => true,
        (Role::Object, Entity::Slot(_)) => false,
    }
}

impl Parser {
    pub fn new(graph: GrammarGraph) -> Parser {
        Parser {
            graph,
            modalities: Modalities::default(),
            window_s: 10.0,
            max_pool: 256,
            pool: Vec::new(),
            events: Vec::new(),
            loose: Vec::new(),
            utterance: None,
            utterance_t: 0.0,
            expired: Vec::new(),
            max_loose: MAX_LOOSE,
            dropped: Vec::new(),
            expired_command: false,
            choices: Vec::new(),
            made_points: Vec::new(),
            held: None,
            held_expired: None,
            asked: String::new(),
            asked_t: 0.0,
        }
    }

    /// The parser's state (pool, inputs, open questions), to return to with
    /// [`Parser::restore`] (benchmarks, and replays from one point).
    pub fn snapshot(&self) -> PoolState {
        PoolState {
            pool: self.pool.clone(),
            events: self.events.clone(),
            loose: self.loose.clone(),
            utterance: self.utterance.clone(),
            choices: self.choices.clone(),
            asked: self.asked.clone(),
            held: self.held.clone(),
        }
    }

    pub fn restore(&mut self, s: PoolState) {
        self.pool = s.pool;
        self.events = s.events;
        self.loose = s.loose;
        self.utterance = s.utterance;
        self.choices = s.choices;
        self.asked = s.asked;
        self.held = s.held;
    }

    /// The live hypotheses.
    pub fn pool_len(&self) -> usize {
        self.pool.len()
    }

    /// The clicks, points and gestures that wait for a command.
    pub fn waiting_inputs(&self) -> usize {
        self.loose.len()
    }

    /// What a command being given waits for when only clicks or points for its deictic
    /// words are missing ("move this here" said, nothing clicked): each word with the role
    /// of its input, in the order said. Empty when it waits for anything else.
    pub fn waiting_for(&self) -> Vec<(String, Role)> {
        let mut each = self.likeliest().map(|h| {
            // The grammar's own deictic word before its last input ("put it here"
            // l:select): that input is what is left.
            let last_input = match h.stack.last() {
                None => Some(None),
                Some(f) => self.deictic_last_input(h, f),
            };
            let only_deictics = h.describing.is_none()
                && h.constraints.is_empty()
                && h.deferred.iter().all(|d| d.word.is_some());
            let last_input = last_input.filter(|_| only_deictics)?;
            let mut needs: Vec<(String, Role)> = h
                .deferred
                .iter()
                .filter_map(|d| Some((d.word.clone()?, d.role)))
                .collect();
            needs.extend(last_input);
            Some(needs)
        });
        let Some(Some(first)) = each.next() else {
            return Vec::new();
        };
        if each.all(|x| x.as_ref() == Some(&first)) {
            first
        } else {
            Vec::new()
        }
    }

    /// When `f`, the top frame of `h`, is at the last input of the command, right after a
    /// deictic word of the grammar ("put it here" l:select) and with every frame under it
    /// at its end: that word and the input's role.
    fn deictic_last_input(&self, h: &Hyp, f: &Frame) -> Option<Option<(String, Role)>> {
        let alt = &self.graph.rules[f.rule as usize].alts[f.alt as usize];
        let pos = f.pos as usize;
        let Some(Item::Input { role, words, .. }) = alt.items.get(pos) else {
            return None;
        };
        // The word itself, or a group of words just completed (`( "here" | "there" )`):
        // the one said.
        let word = match pos.checked_sub(1).and_then(|p| alt.items.get(p))? {
            Item::Word { word, .. } => word,
            Item::Ref { rule, .. } => {
                let &(r, a, _) = h.done.last()?;
                match self.graph.rules[r as usize].alts[a as usize]
                    .items
                    .as_slice()
                {
                    [Item::Word { word, .. }] if r as usize == *rule => word,
                    _ => return None,
                }
            }
            _ => return None,
        };
        let at_end = |g: &Frame| {
            g.pos as usize + 1
                >= self.graph.rules[g.rule as usize].alts[g.alt as usize]
                    .items
                    .len()
        };
        let ends = pos + 1 == alt.items.len() && h.stack.iter().rev().skip(1).all(at_end);
        (ends && words.is_empty())
            .then(|| deictic(word).map(|w| (w, *role)))
            .flatten()
            .map(Some)
    }

    /// The live hypotheses that skipped the fewest inputs: deictic words pair with the
    /// grammar's inputs in order, so a reading that passed over an input to let "this"
    /// stand for a later one is less likely than the one that did not.
    /// A description still open at the end of an utterance has its closed twin in the pool
    /// (kept so that more words may continue it); the twin stands for it. Hypotheses that
    /// have taken nothing yet (a click may also begin a new command) are not the command
    /// being given.
    fn likeliest(&self) -> impl Iterator<Item = &Hyp> {
        let skips = |h: &Hyp| h.deferred.iter().filter(|d| d.word.is_none()).count();
        // Fresh hypotheses (a click may begin a new command) have taken nothing yet.
        let started = |h: &Hyp| h.stack.is_empty() || h.stack.iter().any(|f| f.pos > 0);
        let closed = self
            .pool
            .iter()
            .any(|h| started(h) && h.describing.is_none());
        let live = move |h: &&Hyp| started(h) && !(closed && h.describing.is_some());
        let least = self.pool.iter().filter(live).map(skips).min().unwrap_or(0);
        self.pool
            .iter()
            .filter(live)
            .filter(move |h| skips(h) == least)
    }

    /// The role of the input a click or a point would fill next in every live hypothesis:
    /// the first deictic word still waiting ("this" before "here": deictic words and
    /// inputs pair in order), else the input the grammar expects now. `None` when the
    /// hypotheses disagree or none waits for an input.
    pub fn next_role(&self) -> Option<Role> {
        let mut roles = self.likeliest().map(|h| {
            if let Some(d) = h.deferred.iter().find(|d| d.word.is_some()) {
                return Some(d.role);
            }
            if let Some(d) = &h.describing {
                return Some(d.role);
            }
            match h.stack.last().and_then(|f| self.item(f)) {
                Some(Item::Input { role, .. }) => Some(*role),
                _ => h.deferred.first().map(|d| d.role),
            }
        });
        let first = roles.next()??;
        roles.all(|r| r == Some(first)).then_some(first)
    }

    /// Whether the last input was placed in a live hypothesis (it fills an input of a
    /// command being given), not only kept waiting.
    pub fn placed_last(&self) -> bool {
        let Some(last) = self.events.len().checked_sub(1) else {
            return false;
        };
        self.pool.iter().any(|h| h.used.contains(&last))
    }

    /// What the last input, a point, was placed as: in the command it made, or in every
    /// command being given alike. `None` when it waits, or when they place it apart.
    pub fn last_point_placed(&self) -> Option<Entity> {
        let last = self.events.len().checked_sub(1)?;
        let of =
            |points: &[(usize, Entity)]| points.iter().find(|(ev, _)| *ev == last).map(|&(_, e)| e);
        if let Some(e) = of(&self.made_points) {
            return Some(e);
        }
        let mut each = self
            .likeliest()
            .filter(|h| h.used.contains(&last))
            .map(|h| of(&h.points));
        let first = each.next()??;
        each.all(|e| e == Some(first)).then_some(first)
    }

    /// Asks which of several commands is meant (`question` as the operator reads it, the
    /// readings in its order, each by the thing it differs by): the pool is given up, and
    /// a click or a point at one of the things, its spoken or typed name, or the reading's
    /// number ("2", "the second", "number two") answers.
    pub fn ask(&mut self, t: f64, choices: Vec<(Entity, Vec<Effect>)>, question: String) {
        self.pool.clear();
        self.loose.clear();
        self.utterance = None;
        self.choices = choices;
        self.asked = question;
        self.asked_t = t;
    }

    /// Whether a question is open.
    pub fn is_asking(&self) -> bool {
        !self.choices.is_empty()
    }

    /// None of the readings of an [`Outcome::Ask`] can be executed: the complete
    /// hypotheses are given up. Whether a command is still being given (live incomplete
    /// hypotheses: "move block three" may still get its place); if not, all is forgotten.
    pub fn drop_complete(&mut self) -> bool {
        self.pool
            .retain(|h| !(h.stack.is_empty() && h.deferred.is_empty() && h.describing.is_none()));
        let live = !self.pool.is_empty();
        if !live {
            self.reset();
        }
        live
    }

    /// A command made of an [`Outcome::Ask`]'s only reading (or its answer): the inputs
    /// are used up.
    pub fn settle_question(&mut self) {
        self.reset();
    }

    /// The readings the open question offers, in its order (none when no question is open).
    pub fn question_readings(&self) -> Vec<Vec<Effect>> {
        self.choices.iter().map(|(_, c)| c.clone()).collect()
    }

    /// The things by which the open question's readings differ, in its order.
    pub fn question_things(&self) -> Vec<Entity> {
        self.choices.iter().map(|(e, _)| *e).collect()
    }

    /// Closes the open question (a new command supersedes it): the readings it offered,
    /// in its order; none when no question was open.
    pub fn drop_question(&mut self) -> Vec<Vec<Effect>> {
        std::mem::take(&mut self.choices)
            .into_iter()
            .map(|(_, c)| c)
            .collect()
    }

    /// The utterance `id`, whose partial results were taken, gets no final result (the
    /// recogniser rejected it): the hypotheses its partial results made are dropped, and
    /// the pool and the inputs waiting for a command are what they were at its start
    /// with the inputs given since. Whether it was the utterance under way.
    pub fn abandon_utterance(&mut self, id: &str) -> bool {
        match self.utterance.take() {
            Some((u, pool, loose)) if u == id => {
                self.pool = pool;
                self.loose = loose;
                true
            }
            other => {
                self.utterance = other;
                false
            }
        }
    }

    /// Forgets every hypothesis and unplaced input.
    pub fn reset(&mut self) {
        self.pool.clear();
        self.loose.clear();
        self.utterance = None;
        self.choices.clear();
        self.held = None;
    }

    /// The question a held refusal asks: why it cannot be done as given so far, and that
    /// more words may still say what is meant.
    fn held_hint(&self) -> Option<String> {
        let (why, _) = self.held.as_ref()?;
        Some(format!(
            "as given so far, {why}: say more within {} s, or it is refused",
            self.window_s
        ))
    }

    /// The refusal held for a request the fusion window ended since the last call.
    pub fn take_held_refusal(&mut self) -> Option<String> {
        self.held_expired.take()
    }

    /// Drops hypotheses and inputs older than the fusion window at time `t`.
    pub fn expire(&mut self, t: f64) {
        let w = self.window_s;
        let before = self.pool.len();
        self.pool.retain(|h| t - h.first_t <= w);
        let events = &self.events;
        let mut gone = Vec::new();
        self.loose.retain(|&i| {
            let keep = t - events[i].t <= w;
            if !keep {
                gone.push(i);
            }
            keep
        });
        if !self.choices.is_empty() && t - self.asked_t > w {
            self.choices.clear();
        }
        if self.utterance.is_some() && t - self.utterance_t > w {
            self.utterance = None;
        }
        for i in gone {
            self.expired.push((
                self.events[i].modality.clone(),
                self.events[i].token.clone(),
            ));
        }
        self.expired_command |= before > 0 && self.pool.is_empty();
        if self.pool.is_empty() {
            if let Some((r, _)) = self.held.take() {
                self.held_expired = Some(r);
            }
        }
    }

    /// Drops the oldest waiting inputs past [`Parser::max_loose`], from every hypothesis
    /// too, and keeps them for the replies.
    fn bound_loose(&mut self) {
        while self.loose.len() > self.max_loose.max(1) {
            let ev = self.loose.remove(0);
            for h in self.pool.iter_mut() {
                h.pending.retain(|&x| x != ev);
            }
            self.dropped.push((
                self.events[ev].modality.clone(),
                self.events[ev].token.clone(),
            ));
        }
    }

    /// The inputs dropped since the last call because more than [`Parser::max_loose`]
    /// waited (modality, token), for the replies.
    pub fn take_dropped(&mut self) -> Vec<(String, Token)> {
        std::mem::take(&mut self.dropped)
    }

    /// What the fusion window dropped since the last call (for the replies): the loose
    /// inputs (modality, token), and whether a command being given was dropped.
    pub fn take_expired(&mut self) -> (Vec<(String, Token)>, bool) {
        (
            std::mem::take(&mut self.expired),
            std::mem::take(&mut self.expired_command),
        )
    }

    fn root_hyp(&self, t: f64) -> Hyp {
        let mut b = Bindings::default();
        b.alloc(0);
        Hyp {
            stack: vec![],
            b,
            done: vec![],
            deferred: vec![],
            pending: self.loose.clone(),
            used: vec![],
            points: vec![],
            tie: None,
            describing: None,
            constraints: vec![],
            score: 0.0,
            first_t: self
                .loose
                .iter()
                .map(|&i| self.events[i].t)
                .fold(t, f64::min),
            direct: None,
            born: self.events.len(),
            skipped: 0,
        }
    }

    /// The hypotheses a fresh start gives: every alternative of the root, settled.
    fn fresh(&self, t: f64, scene: &SceneIndex) -> Vec<Hyp> {
        let mut out = Vec::new();
        if self.graph.rules.is_empty() {
            return out;
        }
        let h = self.root_hyp(t);
        let root = self.graph.root;
        for (ai, alt) in self.graph.rules[root].alts.iter().enumerate() {
            let mut h2 = h.clone();
            let base = h2.b.alloc(alt.nvars);
            h2.stack.push(Frame {
                rule: root as u32,
                alt: ai as u32,
                pos: 0,
                base,
            });
            self.settle(h2, &mut out, scene, 0);
        }
        out
    }

    fn item(&self, f: &Frame) -> Option<&Item> {
        self.graph.rules[f.rule as usize].alts[f.alt as usize]
            .items
            .get(f.pos as usize)
    }

    fn advance(h: &mut Hyp) {
        if let Some(f) = h.stack.last_mut() {
            f.pos += 1;
        }
    }

    /// Expands `h` until its next item is a terminal (a word, a wildcard, an input) or it
    /// is complete; pending events that fit an input reached on the way are placed.
    fn settle(&self, mut h: Hyp, out: &mut Vec<Hyp>, scene: &SceneIndex, depth: usize) {
        if depth > MAX_SETTLE_DEPTH {
            return;
        }
        loop {
            let Some(f) = h.stack.last().cloned() else {
                out.push(h);
                return;
            };
            let alt = &self.graph.rules[f.rule as usize].alts[f.alt as usize];
            if f.pos as usize >= alt.items.len() {
                h.stack.pop();
                h.done.push((f.rule, f.alt, f.base));
                Self::advance(&mut h);
                continue;
            }
            match &alt.items[f.pos as usize] {
                Item::Word { optional, .. } => {
                    if *optional {
                        let mut skip = h.clone();
                        Self::advance(&mut skip);
                        self.settle(skip, out, scene, depth + 1);
                    }
                    out.push(h);
                    return;
                }
                Item::Wildcard => {
                    let mut skip = h.clone();
                    Self::advance(&mut skip);
                    self.settle(skip, out, scene, depth + 1);
                    out.push(h);
                    return;
                }
                Item::Ref {
                    rule,
                    args,
                    optional,
                } => {
                    if *optional {
                        let mut skip = h.clone();
                        Self::advance(&mut skip);
                        self.settle(skip, out, scene, depth + 1);
                    }
                    let callee = &self.graph.rules[*rule];
                    for (ai, calt) in callee.alts.iter().enumerate() {
                        let mut h2 = h.clone();
                        let base = h2.b.alloc(calt.nvars);
                        let ok = args.iter().enumerate().all(|(i, a)| {
                            h2.b.unify(&SemTerm::Var(base + i as VarId), &SemTerm::Var(f.base + a))
                        });
                        if !ok {
                            continue;
                        }
                        h2.stack.push(Frame {
                            rule: *rule as u32,
                            alt: ai as u32,
                            pos: 0,
                            base,
                        });
                        self.settle(h2, out, scene, depth + 1);
                    }
                    return;
                }
                Item::Input {
                    modality,
                    var,
                    role,
                    words,
                    words_optional,
                } => {
                    if words.is_empty() || *words_optional {
                        // A pending event of the right type fills it now.
                        let gv = f.base + var;
                        for (k, &ev) in h.pending.iter().enumerate() {
                            let lg = &self.events[ev];
                            if !self.modalities.fills(&lg.modality, modality) {
                                continue;
                            }
                            let vals: Vec<(Option<Entity>, SemTerm)> = match &lg.token {
                                Token::Entity(_) | Token::Point(_) => self
                                    .as_input(ev, *role, scene, None)
                                    .into_iter()
                                    .map(|e| (Some(e), SemTerm::Entity(e)))
                                    .collect(),
                                Token::Symbol(_) => vec![(None, token_value(&lg.token))],
                                _ => Vec::new(),
                            };
                            let tie = vals.len() > 1;
                            let mut placed = false;
                            for (e, val) in vals {
                                let mut h2 = h.clone();
                                if h2.b.unify(&SemTerm::Var(gv), &val) {
                                    h2.pending.remove(k);
                                    match e {
                                        Some(e) => self.place(&mut h2, ev, e, tie),
                                        None => h2.used.push(ev),
                                    }
                                    Self::advance(&mut h2);
                                    self.settle(h2, out, scene, depth + 1);
                                    placed = true;
                                }
                            }
                            if placed {
                                // Speech may still describe what was clicked ("pick up
                                // wooden block three" after the click): the input also
                                // stays open for a description, which then takes the
                                // click when they agree (`close_description`).
                                if words.is_empty() && (modality == "select" || modality == "point")
                                {
                                    out.push(h);
                                }
                                return;
                            }
                        }
                    }
                    out.push(h);
                    return;
                }
            }
        }
    }

    /// Applies one token to one hypothesis; the results are settled.
    fn apply(&self, h: &Hyp, ev: usize, scene: &SceneIndex, out: &mut Vec<Hyp>, depth: usize) {
        if depth > 8 {
            return;
        }
        let lg = &self.events[ev];
        match &lg.token {
            Token::Word(w) => self.apply_word(h, w, scene, out, depth),
            Token::Entity(_) | Token::Point(_) => self.apply_entity(h, ev, scene, out),
            Token::Symbol(_) => self.apply_symbol(h, ev, scene, out),
            Token::Command(_) => {}
        }
    }

    fn apply_word(&self, h: &Hyp, w: &str, scene: &SceneIndex, out: &mut Vec<Hyp>, depth: usize) {
        // Skipping inputs and closing descriptions re-apply the word: bound the chain.
        if depth > 8 {
            return;
        }
        // A description in progress may take the word, or end before it.
        if let Some(d) = &h.describing {
            // Two deictic words in a row ("this here") stand for two inputs, not one.
            let next_deictic = d.said.is_some() && deictic(w).is_some();
            if next_deictic {
                // The first word's input waits for its click; the next one begins below.
            } else if points_only(w, d.role) && d.words.is_empty() {
                // "the this": the description is begun by a deictic word all the same.
                let mut h2 = h.clone();
                if let Some(d2) = h2.describing.as_mut().filter(|d2| d2.said.is_none()) {
                    d2.said = deictic(w);
                }
                out.push(h2);
            } else {
                let cands: Vec<Entity> = d
                    .cands
                    .iter()
                    .copied()
                    .filter(|e| {
                        scene
                            .entry(*e)
                            .is_some_and(|x| SceneIndex::word_matches(x, w))
                    })
                    .collect();
                if !cands.is_empty() {
                    let mut h2 = h.clone();
                    if let Some(d2) = &mut h2.describing {
                        d2.words.push(w.to_string());
                        d2.cands = cands;
                    }
                    out.push(h2);
                    // A word that goes on describing does (the longest description):
                    // "move block three" names block3, it is not "move some block to
                    // L3". Only a deictic word's first name may also begin the next
                    // input: "move this palette l10" is "this" and "palette l10" as well
                    // as "this palette" (the click decides), as it is said in parts.
                    if d.said.is_none() || !d.words.is_empty() {
                        return;
                    }
                }
            }
            // Only a deictic so far ("move that to …"): a word that is not one ends it,
            // and the input waits for its click.
            // A deictic word and a filler ("this the palette l10"): the filler may begin
            // the next input too.
            if !d.words.is_empty() || !points_only(w, d.role) || next_deictic || d.said.is_some() {
                let mut closed = Vec::new();
                self.close_description(h.clone(), scene, &mut closed);
                for c in closed {
                    self.apply_word(&c, w, scene, out, depth + 1);
                }
            }
            return;
        }
        let Some(f) = h.stack.last() else {
            return;
        };
        let Some(item) = self.item(f) else {
            return;
        };
        match item {
            Item::Word { word, .. } => {
                if word == w {
                    let mut h2 = h.clone();
                    Self::advance(&mut h2);
                    self.settle(h2, out, scene, 0);
                }
            }
            Item::Wildcard => out.push(h.clone()),
            Item::Ref { .. } => {}
            Item::Input {
                modality,
                var,
                role,
                words,
                ..
            } => {
                let gv = f.base + var;
                if !self.modalities.tied_words_are_spoken(modality) {
                    // The words name the input itself (a gesture): speech cannot give it.
                    return;
                }
                if words.len() == 1 && words[0] == w {
                    // The word tied to the input: the input itself comes later.
                    let mut h2 = h.clone();
                    h2.deferred.push(Deferred {
                        modality: modality.clone(),
                        var: gv,
                        role: *role,
                        word: deictic(w),
                    });
                    Self::advance(&mut h2);
                    self.settle(h2, out, scene, 0);
                    return;
                }
                if words.is_empty() && (modality == "select" || modality == "point") {
                    // Spoken words may describe what would be clicked.
                    let all: Vec<Entity> = scene
                        .entries
                        .iter()
                        .map(|x| x.entity)
                        .filter(|e| fits(*role, *e, scene))
                        .collect();
                    if points_only(w, *role) {
                        let mut h2 = h.clone();
                        h2.describing = Some(Describing {
                            var: gv,
                            role: *role,
                            modality: modality.clone(),
                            words: vec![],
                            cands: all,
                            said: deictic(w),
                        });
                        out.push(h2);
                    } else {
                        let cands: Vec<Entity> = all
                            .into_iter()
                            .filter(|e| {
                                scene
                                    .entry(*e)
                                    .is_some_and(|x| SceneIndex::word_matches(x, w))
                            })
                            .collect();
                        if !cands.is_empty() {
                            let mut h2 = h.clone();
                            h2.describing = Some(Describing {
                                var: gv,
                                role: *role,
                                modality: modality.clone(),
                                words: vec![w.to_string()],
                                cands,
                                said: None,
                            });
                            out.push(h2);
                        }
                    }
                }
                // Fusion: the input is skipped for now and filled later.
                if words.is_empty() || h.deferred.len() < 3 {
                    let mut h2 = h.clone();
                    h2.skipped += 1;
                    h2.deferred.push(Deferred {
                        modality: modality.clone(),
                        var: gv,
                        role: *role,
                        word: None,
                    });
                    Self::advance(&mut h2);
                    let mut settled = Vec::new();
                    self.settle(h2, &mut settled, scene, 0);
                    for s in settled {
                        // Skipping must lead to a word that takes this one.
                        if s.stack.is_empty() {
                            continue;
                        }
                        self.apply_word(&s, w, scene, out, depth + 1);
                    }
                }
            }
        }
    }

    fn close_description(&self, mut h: Hyp, scene: &SceneIndex, out: &mut Vec<Hyp>) {
        let Some(mut d) = h.describing.take() else {
            out.push(h);
            return;
        };
        if d.role == Role::Any {
            // An object named and its own slots (its top), named through it: the object
            // ("stack it on block four" is on block4, not a question about block4.top).
            let named = d.cands.clone();
            d.cands.retain(|e| {
                !scene
                    .entry(*e)
                    .and_then(|x| x.owner)
                    .is_some_and(|o| named.contains(&o))
            });
        }
        // A click of the right kind that came before, and what it stands for here: the
        // first one, so that deictic words and clicks pair in order.
        let earlier = |among: Option<&[Entity]>| {
            h.pending.iter().enumerate().find_map(|(k, &ev)| {
                let lg = &self.events[ev];
                if !self.modalities.fills(&lg.modality, &d.modality) {
                    return None;
                }
                let es = self.as_input(ev, d.role, scene, among);
                (!es.is_empty()).then_some((k, ev, es))
            })
        };
        // Only a deictic ("this", "that") or "the": nothing was described, and an earlier
        // click is what it points at; with words, an earlier click that fits what they
        // describe: they name one thing together.
        let taken = if d.words.is_empty() {
            earlier(None)
        } else {
            earlier(Some(&d.cands))
        };
        if let Some((k, ev, es)) = taken {
            h.pending.remove(k);
            let tie = es.len() > 1;
            for e in es {
                let mut h2 = h.clone();
                if h2.b.unify(&SemTerm::Var(d.var), &SemTerm::Entity(e)) {
                    self.place(&mut h2, ev, e, tie);
                    Self::advance(&mut h2);
                    self.settle(h2, out, scene, 0);
                }
            }
            return;
        }
        if d.words.is_empty() {
            // Else it waits for a click.
            h.deferred.push(Deferred {
                modality: d.modality,
                var: d.var,
                role: d.role,
                word: d.said,
            });
        } else if d.said.is_some() {
            // A deictic word and a name ("this block"): a click on what the name fits.
            h.constraints.push((d.var, d.cands));
            h.deferred.push(Deferred {
                modality: d.modality,
                var: d.var,
                role: d.role,
                word: d.said,
            });
        } else if d.cands.len() == 1 {
            if !h
                .b
                .unify(&SemTerm::Var(d.var), &SemTerm::Entity(d.cands[0]))
            {
                return;
            }
        } else {
            h.constraints.push((d.var, d.cands));
        }
        Self::advance(&mut h);
        self.settle(h, out, scene, 0);
    }

    /// What event `ev` can stand for in an input of `role` (and `among` the things a
    /// description names, when one does): a click what it is at when that fits; a point
    /// what it is at by the role ([`by_role`]), two things when they are about as near.
    fn as_input(
        &self,
        ev: usize,
        role: Role,
        scene: &SceneIndex,
        among: Option<&[Entity]>,
    ) -> Vec<Entity> {
        match &self.events[ev].token {
            Token::Entity(e) if fits(role, *e, scene) && among.is_none_or(|a| a.contains(e)) => {
                vec![*e]
            }
            Token::Point(p) => by_role(p, role, among)
                .into_iter()
                .map(|(e, _)| e)
                .collect(),
            _ => Vec::new(),
        }
    }

    /// Records that `h` placed event `ev` as `e` (a point at one of two things about as
    /// near when `tie`).
    fn place(&self, h: &mut Hyp, ev: usize, e: Entity, tie: bool) {
        h.used.push(ev);
        if matches!(self.events[ev].token, Token::Point(_)) {
            h.points.push((ev, e));
            if tie {
                h.tie = Some(ev);
            }
        }
    }

    /// A click or a point: placed in the inputs it can stand for, earlier ones first.
    fn apply_entity(&self, h: &Hyp, ev: usize, scene: &SceneIndex, out: &mut Vec<Hyp>) {
        let lg = &self.events[ev];
        // What the input stands for in an input of `role` (a point: by the role).
        let as_role = |role: Role| self.as_input(ev, role, scene, None);
        // Clicks pair with the inputs of their kind in order: while an earlier input the
        // click fits still waits (skipped, or a deictic word's), it takes the click before
        // the input expected now ("stack this on that", or "stack on that", then two
        // clicks: the first is what is stacked) — whenever the click comes.
        let earlier_waits = h.deferred.iter().any(|d| {
            self.modalities.fills(&lg.modality, &d.modality) && !as_role(d.role).is_empty()
        });
        // The input the grammar expects now.
        if let Some(f) = h.stack.last().filter(|_| !earlier_waits) {
            if let Some(Item::Input {
                modality,
                var,
                role,
                words,
                ..
            }) = self.item(f)
            {
                // A click that came before and can fill it still waits for it (the input
                // is open for words describing that click): it goes first, and this one
                // waits after it ("stack", clicks on block3 and block4, "this on this").
                let earlier_pending = h.pending.iter().any(|&p| {
                    self.modalities.fills(&self.events[p].modality, modality)
                        && !self.as_input(p, *role, scene, None).is_empty()
                });
                if self.modalities.fills(&lg.modality, modality) && !earlier_pending {
                    let gv = f.base + var;
                    // What was said of it, when something was: the click must agree.
                    let among = h.describing.as_ref().map(|d| d.cands.as_slice());
                    let es = self.as_input(ev, *role, scene, among);
                    let tie = es.len() > 1;
                    let mut placed = false;
                    for e in es {
                        let mut h2 = h.clone();
                        h2.describing = None;
                        if h2.b.unify(&SemTerm::Var(gv), &SemTerm::Entity(e)) {
                            self.place(&mut h2, ev, e, tie);
                            Self::advance(&mut h2);
                            self.settle(h2, out, scene, 0);
                            placed = true;
                        }
                    }
                    if placed {
                        // Words said after the click may still speak of it ("stack", a
                        // click, "this on that"): the input also stays open with the
                        // click waiting for it, as for a click that came before the verb
                        // (`settle`).
                        if words.is_empty()
                            && h.describing.is_none()
                            && h.pending.len() < MAX_PENDING
                        {
                            let mut h2 = h.clone();
                            h2.pending.push(ev);
                            out.push(h2);
                        }
                        return;
                    }
                }
            }
        }
        // A deferred input of the right type.
        for (k, d) in h.deferred.iter().enumerate() {
            if !self.modalities.fills(&lg.modality, &d.modality) {
                continue;
            }
            let es = as_role(d.role);
            let tie = es.len() > 1;
            let mut placed = false;
            for e in es {
                let mut h2 = h.clone();
                if h2.b.unify(&SemTerm::Var(d.var), &SemTerm::Entity(e)) {
                    h2.deferred.remove(k);
                    self.place(&mut h2, ev, e, tie);
                    out.push(h2);
                    placed = true;
                }
            }
            if placed {
                return;
            }
        }
        // The answer to an ambiguous description.
        for (k, (v, cands)) in h.constraints.iter().enumerate() {
            if h.b.is_bound(*v) {
                continue;
            }
            let es = self.as_input(ev, Role::Any, scene, Some(cands));
            let tie = es.len() > 1;
            let mut placed = false;
            for e in es {
                let mut h2 = h.clone();
                if h2.b.unify(&SemTerm::Var(*v), &SemTerm::Entity(e)) {
                    h2.constraints.remove(k);
                    self.place(&mut h2, ev, e, tie);
                    out.push(h2);
                    placed = true;
                }
            }
            if placed {
                return;
            }
        }
        if h.pending.len() < MAX_PENDING && !h.stack.is_empty() {
            let mut h2 = h.clone();
            h2.pending.push(ev);
            out.push(h2);
        }
    }

    fn apply_symbol(&self, h: &Hyp, ev: usize, scene: &SceneIndex, out: &mut Vec<Hyp>) {
        let lg = &self.events[ev];
        if let Some(f) = h.stack.last() {
            if let Some(Item::Input {
                modality,
                var,
                words,
                ..
            }) = self.item(f)
            {
                let named = match &lg.token {
                    Token::Symbol(s) => words.is_empty() || words.iter().any(|w| w == s),
                    _ => false,
                };
                if named && self.modalities.fills(&lg.modality, modality) {
                    let mut h2 = h.clone();
                    if h2
                        .b
                        .unify(&SemTerm::Var(f.base + var), &token_value(&lg.token))
                    {
                        h2.used.push(ev);
                        Self::advance(&mut h2);
                        self.settle(h2, out, scene, 0);
                        return;
                    }
                }
            }
        }
        // A gesture the hypothesis has no place for leaves it as it was.
        out.push(h.clone());
    }

    fn log(&mut self, t: f64, modality: &str, token: Token) -> usize {
        self.events.push(Logged {
            t,
            modality: modality.to_string(),
            token,
        });
        self.events.len() - 1
    }

    /// Feeds one perceived input at time `t` (s) and says what came of it.
    pub fn feed(&mut self, t: f64, input: &Perceived, cx: &Context) -> Outcome {
        self.expire(t);
        self.made_points.clear();
        // A whole command (an intent) needs no grammar.
        if let Some(Token::Command(cmd)) = input.readings.first().and_then(|r| r.tokens.first()) {
            self.choices.clear();
            let mut h = self.root_hyp(t);
            h.pending.clear();
            h.direct = Some(cmd.clone());
            return self.finish(vec![h], cx, t);
        }
        if self.choices.is_empty() {
            return self.feed_input(t, input, cx);
        }
        // An open question: a listed reading's thing, name or number answers it; a reply
        // naming something else says so and the question stays open.
        match self.answer(input, cx) {
            Answer::Reading(i) => {
                let c = self.choices[i].1.clone();
                self.reset();
                return Outcome::Command(c);
            }
            Answer::NotOffered(why) => {
                return Outcome::Question(format!("{why}; the question stays open: {}", self.asked))
            }
            Answer::None => {}
        }
        if input.utterance.as_ref().is_some_and(|u| !u.is_final) {
            // A partial result answers nothing yet: its final result will.
            return Outcome::Listening {
                live: self.pool.len(),
                hint: None,
            };
        }
        // Anything else lets the question lapse, unless it is understood as nothing at all.
        let saved = (std::mem::take(&mut self.choices), self.asked.clone());
        match self.feed_input(t, input, cx) {
            Outcome::NotUnderstood(why) => {
                self.choices = saved.0;
                Outcome::Question(format!(
                    "{why}, nor is it one of the readings; the question stays open: {}",
                    saved.1
                ))
            }
            other => other,
        }
    }

    /// What an input means as the answer to the open question.
    fn answer(&self, input: &Perceived, cx: &Context) -> Answer {
        let offered: Vec<usize> = (0..self.choices.len()).collect();
        let Some(first) = input.readings.first() else {
            return Answer::None;
        };
        if let Some(Token::Entity(e)) = first.tokens.first() {
            return match offered.iter().find(|&&i| self.choices[i].0 == *e) {
                Some(&i) => Answer::Reading(i),
                None => {
                    Answer::NotOffered(format!("{} is not one of the readings", cx.scene.name(*e)))
                }
            };
        }
        // A point is at a listed reading's thing when one is within the tolerance, the
        // nearest first.
        if let Some(Token::Point(p)) = first.tokens.first() {
            let listed = p
                .near
                .iter()
                .find_map(|(e, _)| offered.iter().find(|&&i| self.choices[i].0 == *e).copied());
            return match listed {
                Some(i) => Answer::Reading(i),
                None => Answer::NotOffered(format!(
                    "{} is not one of the readings",
                    cx.scene.name(p.nearest)
                )),
            };
        }
        if input.modality != "speech" {
            return Answer::None;
        }
        let mut not_offered = None;
        for r in &input.readings {
            let words: Vec<String> = r
                .tokens
                .iter()
                .filter_map(|t| match t {
                    Token::Word(w) => Some(w.to_lowercase()),
                    _ => None,
                })
                .collect();
            // Its number: "2", "two", "number two", "the second", "the second one".
            if let Some(n) = reading_number(&words) {
                if (1..=self.choices.len()).contains(&n) {
                    return Answer::Reading(n - 1);
                }
                not_offered = Some(format!(
                    "there is no reading {n} (the question lists {})",
                    self.choices.len()
                ));
                continue;
            }
            // A name: only what the question offered ("block four" names block4, not also
            // its top slot `block4.top`).
            let named: Vec<&str> = words
                .iter()
                .map(String::as_str)
                .filter(|w| !FILLERS.contains(w))
                .collect();
            if named.is_empty() {
                continue;
            }
            let fits = |e: Entity| {
                cx.scene.entry(e).is_some_and(|x| {
                    x.name.eq_ignore_ascii_case(&named.join(" "))
                        || named.iter().all(|w| SceneIndex::word_matches(x, w))
                })
            };
            let mut hits: Vec<usize> = offered
                .iter()
                .copied()
                .filter(|&i| fits(self.choices[i].0))
                .collect();
            // Several readings by one thing (a part with bolts and burrs): its number says.
            hits.dedup_by_key(|i| self.choices[*i].0);
            match hits.as_slice() {
                [i] => {
                    let e = self.choices[*i].0;
                    let same: Vec<usize> = offered
                        .iter()
                        .copied()
                        .filter(|&k| self.choices[k].0 == e)
                        .collect();
                    if same.len() == 1 {
                        return Answer::Reading(*i);
                    }
                    not_offered = Some(format!(
                        "{} is in {} readings: say the number of the one you mean",
                        cx.scene.name(e),
                        same.len()
                    ));
                }
                [] => {
                    if let Some(x) = cx.scene.entries.iter().find(|x| fits(x.entity)) {
                        not_offered.get_or_insert_with(|| {
                            format!("{} is not one of the readings", x.name)
                        });
                    }
                }
                _ => {
                    not_offered.get_or_insert_with(|| {
                        format!(
                            "\"{}\" fits several readings: say more of the name, or its number",
                            named.join(" ")
                        )
                    });
                }
            }
        }
        match not_offered {
            Some(why) => Answer::NotOffered(why),
            None => Answer::None,
        }
    }

    /// Whether `input` is an answer to the open question (a listed thing, name or number)
    /// or names something the question did not list: a typed line that is one goes to
    /// the question, not to the statement parser.
    pub fn answers(&self, input: &Perceived, cx: &Context) -> bool {
        !self.choices.is_empty() && !matches!(self.answer(input, cx), Answer::None)
    }

    fn feed_input(&mut self, t: f64, input: &Perceived, cx: &Context) -> Outcome {
        let is_speech = input.modality == "speech";
        // A speech result without an utterance id after partial results is their final
        // result: it revises them, it does not continue them.
        let closes_utterance = is_speech && input.utterance.is_none() && self.utterance.is_some();
        let (base_pool, base_loose) = match (&input.utterance, &self.utterance) {
            (Some(u), Some((id, pool, loose))) if *id == u.id => (pool.clone(), loose.clone()),
            (None, Some((_, pool, loose))) if is_speech => (pool.clone(), loose.clone()),
            (Some(u), _) => {
                self.utterance = Some((u.id.clone(), self.pool.clone(), self.loose.clone()));
                (self.pool.clone(), self.loose.clone())
            }
            (None, _) => (self.pool.clone(), self.loose.clone()),
        };
        self.loose = base_loose;
        let first_new_event = self.events.len();
        let mut next: Vec<Hyp> = Vec::new();
        let readings: Vec<crate::modality::Reading> = input
            .readings
            .iter()
            .map(|r| crate::modality::Reading {
                tokens: self.join_compounds(&r.tokens),
                confidence: r.confidence,
            })
            .collect();
        for r in &readings {
            let mut cur: Vec<Hyp> = base_pool.clone();
            let ln = r.confidence.max(1e-9).ln();
            for h in &mut cur {
                h.score += ln;
            }
            let mut first = true;
            for tok in &r.tokens {
                let ev = self.log(t, &input.modality, tok.clone());
                let mut starts = if first || !is_speech {
                    self.fresh(t, cx.scene)
                } else {
                    Vec::new()
                };
                for h in &mut starts {
                    h.score += ln;
                }
                first = false;
                let mut out = Vec::new();
                for h in cur.iter().chain(starts.iter()) {
                    self.apply(h, ev, cx.scene, &mut out, 0);
                }
                dedup(&mut out);
                cur = out;
                if !is_speech {
                    self.loose.push(ev);
                    self.bound_loose();
                }
            }
            next.extend(cur);
        }
        dedup(&mut next);
        next.sort_by(|a, b| b.score.total_cmp(&a.score));
        next.truncate(self.max_pool);
        if next.is_empty() {
            let what = match input.readings.first().map(|r| r.tokens.as_slice()) {
                Some(toks) => toks
                    .iter()
                    .map(|t| match t {
                        Token::Word(w) => w.clone(),
                        Token::Entity(e) => cx.scene.name(*e),
                        Token::Point(p) => cx.scene.name(p.nearest),
                        Token::Symbol(s) => s.clone(),
                        Token::Command(_) => "a command".into(),
                    })
                    .collect::<Vec<_>>()
                    .join(" "),
                None => String::new(),
            };
            if is_speech {
                // Clicks given with an utterance that was not understood belong to it.
                self.loose.clear();
                return Outcome::NotUnderstood(format!(
                    "\"{what}\" fits no command the grammar knows{}",
                    if input.readings.len() > 1 {
                        " (no reading names something in the scene)"
                    } else {
                        ""
                    }
                ));
            }
            return Outcome::NotUnderstood(format!("{what}: no command can use it"));
        }
        // A gesture no hypothesis has a place for ("wave" when no command takes it) is
        // used by nothing; say so rather than keep it silently.
        let events_now = self.events.len();
        let symbol_unused = !is_speech
            && input
                .readings
                .first()
                .and_then(|r| r.tokens.first())
                .is_some_and(|t| matches!(t, Token::Symbol(_)))
            && !next.iter().any(|h| {
                h.used
                    .iter()
                    .chain(&h.pending)
                    .any(|&ev| ev + 1 == events_now)
            });
        if symbol_unused {
            self.loose.retain(|&ev| ev + 1 != events_now);
            let what = match input.readings.first().and_then(|r| r.tokens.first()) {
                Some(Token::Symbol(s)) => s.clone(),
                _ => String::new(),
            };
            return Outcome::NotUnderstood(format!(
                "{} `{what}`: no command the grammar knows uses it",
                input.modality
            ));
        }
        let partial = input.utterance.as_ref().is_some_and(|u| !u.is_final);
        if partial {
            self.utterance_t = t;
            self.pool = next;
            return Outcome::Listening {
                live: self.pool.len(),
                hint: None,
            };
        }
        // A click or a point while an utterance is still partial joins it and queues
        // nothing: only the final result queues. The final result is parsed again from the
        // utterance's start, with the inputs given since.
        if !is_speech {
            let loose_now = self.loose.clone();
            if let Some((_, _, loose)) = &mut self.utterance {
                loose.extend((first_new_event..events_now).filter(|ev| loose_now.contains(ev)));
                self.pool = next;
                return Outcome::Listening {
                    live: self.pool.len(),
                    hint: None,
                };
            }
        }
        if input.utterance.is_some() || closes_utterance {
            self.utterance = None;
        }
        // At the end of an utterance a description is complete.
        if is_speech {
            let mut closed = Vec::new();
            for h in next {
                if h.describing.is_some() {
                    closed.push(h.clone());
                    let mut c = Vec::new();
                    self.close_description(h, cx.scene, &mut c);
                    closed.extend(c);
                } else {
                    closed.push(h);
                }
            }
            dedup(&mut closed);
            next = closed;
        }
        self.pool = next;
        // A held refusal whose request the input did not go on with is over: it is given.
        if let Some((_, born)) = &self.held {
            if !self.pool.iter().any(|h| h.born == *born) {
                self.held_expired = self.held.take().map(|(r, _)| r);
            }
        }
        let complete: Vec<Hyp> = self
            .pool
            .iter()
            .filter(|h| h.stack.is_empty() && h.deferred.is_empty() && h.describing.is_none())
            .cloned()
            .collect();
        if complete.is_empty() {
            let hint = match self.held_hint() {
                Some(h) => Some(h),
                None if is_speech => self.hint(cx),
                None => None,
            };
            return Outcome::Listening {
                live: self.pool.len(),
                hint,
            };
        }
        self.finish(complete, cx, t)
    }

    /// Joins spoken words the grammar knows only as one (`pick up` → `pickup` for
    /// published_sample.3mg).
    fn join_compounds(&self, toks: &[Token]) -> Vec<Token> {
        let v = &self.graph.vocabulary;
        let mut out: Vec<Token> = Vec::with_capacity(toks.len());
        let mut i = 0;
        while i < toks.len() {
            if let (Token::Word(a), Some(Token::Word(b))) = (&toks[i], toks.get(i + 1)) {
                let joined = format!("{a}{b}");
                if v.contains(&joined) && !(v.contains(a) && v.contains(b)) {
                    out.push(Token::Word(joined));
                    i += 2;
                    continue;
                }
            }
            out.push(toks[i].clone());
            i += 1;
        }
        out
    }

    /// What the live hypotheses wait for, when a verb came without its target.
    fn hint(&self, cx: &Context) -> Option<String> {
        let mut verbs: Vec<String> = Vec::new();
        for h in &self.pool {
            for f in &h.stack {
                let r = &self.graph.rules[f.rule as usize];
                // Only a verb that was said: the frame is past its first word.
                if f.pos == 0 {
                    continue;
                }
                if let Some(v) = r.name.strip_prefix("lexicon:") {
                    if !verbs.iter().any(|x| x == v) {
                        verbs.push(v.to_string());
                    }
                }
            }
        }
        let v = verbs.first()?;
        let c = cx.lexicon.candidates(v);
        Some(format!(
            "\"{v}\" what? Point at or name the target: it could be {}",
            c.join(", or ")
        ))
    }

    /// Turns complete hypotheses into a command, a question or a refusal.
    fn finish(&mut self, complete: Vec<Hyp>, cx: &Context, _t: f64) -> Outcome {
        // Hypotheses that left inputs unused are worse than those that used everything.
        let least_left = complete.iter().map(|h| h.pending.len()).min().unwrap_or(0);
        // Of those, the ones that skipped the fewest inputs (a click that came before an
        // input it fits fills it, not a later one).
        let least_skipped = complete
            .iter()
            .filter(|h| h.pending.len() == least_left)
            .map(|h| h.skipped)
            .min()
            .unwrap_or(0);
        // The request of the refused readings that took a click or a point (for a held
        // refusal).
        let mut refused_born: Option<usize> = None;
        // The grammar paths of the refused readings: more words matter only to a reading
        // on another path (a noun choosing the sense), not to optional words of its own.
        let mut refused_paths: Vec<Vec<(u32, u32)>> = Vec::new();
        let mut commands: Vec<(Vec<Effect>, f64, Hyp)> = Vec::new();
        let mut ambiguous: Vec<Ask> = Vec::new();
        let mut refusals: Vec<String> = Vec::new();
        for h in complete
            .into_iter()
            .filter(|h| h.pending.len() == least_left && h.skipped == least_skipped)
        {
            match evaluate(&self.graph, &h, cx) {
                Eval::Command(c) => {
                    if !commands.iter().any(|(x, _, _)| *x == c) {
                        commands.push((c, h.score, h));
                    }
                }
                Eval::Ambiguous(lead, readings) => ambiguous.push(Ask {
                    lead,
                    readings,
                    always: false,
                    more: 0,
                }),
                Eval::Describe(v, cands) => ambiguous.push(self.readings_of(&h, v, &cands, cx)),
                Eval::Invalid(r) => {
                    if h.used
                        .iter()
                        .any(|&ev| self.events[ev].modality != "speech")
                    {
                        refused_born.get_or_insert(h.born);
                    }
                    refused_paths.push(grammar_path(&h));
                    if !refusals.contains(&r) {
                        refusals.push(r)
                    }
                }
            }
        }
        let live_incomplete = self.pool.iter().filter(|h| !h.stack.is_empty()).count();
        match commands.len() {
            1 => {
                let (c, _, h) = commands.remove(0);
                if let Some(q) = self.second_click(&c, &h, cx) {
                    return q;
                }
                // The request can also go on with a click for an input it skipped ("move
                // palette l10" said whole: the palette to move, or — with a click for what
                // to move — the place palette.L10): the command is offered as the one
                // reading, verified before it is taken; when it cannot be executed the
                // request goes on and waits for the click, as in the other orders.
                let waits_for_click = self
                    .pool
                    .iter()
                    .any(|x| x.born == h.born && x.stack.is_empty() && !x.deferred.is_empty());
                let by = differing_entity(&c, std::slice::from_ref(&c));
                if let Some(e) = by.filter(|_| waits_for_click) {
                    return Outcome::Ask(Ask {
                        lead: "did you mean".into(),
                        readings: vec![(e, c)],
                        always: false,
                        more: 0,
                    });
                }
                self.consume(&h);
                return Outcome::Command(c);
            }
            0 => {}
            _ => {
                // Readings that disagree (an N-best list, two ways to parse the words): each
                // by the thing it differs by, best first.
                commands.sort_by(|a, b| b.1.total_cmp(&a.1));
                if let Some(ask) = self.pointing_between(&commands, cx) {
                    return Outcome::Ask(ask);
                }
                let all: Vec<Vec<Effect>> = commands.into_iter().map(|(c, _, _)| c).collect();
                let readings = all
                    .iter()
                    .map(|c| (differing_entity(c, &all), c.clone()))
                    .filter_map(|(e, c)| Some((e?, c)))
                    .collect::<Vec<_>>();
                if readings.len() == all.len() {
                    return Outcome::Ask(Ask {
                        lead: "did you mean".into(),
                        readings,
                        always: false,
                        more: 0,
                    });
                }
                let opts: Vec<String> = all.iter().map(|c| show(c, cx)).collect();
                self.pool.clear();
                self.loose.clear();
                return Outcome::Question(format!(
                    "did you mean {}? Say it again",
                    opts.join(" or ")
                ));
            }
        }
        if let Some(mut ask) = ambiguous.into_iter().next() {
            if ask.readings.is_empty() && ask.more == 0 {
                self.pool.clear();
                self.loose.clear();
                return Outcome::Refused(format!(
                    "{}: none of the things fits the command",
                    ask.lead
                ));
            }
            ask.readings.truncate(MAX_READINGS);
            return Outcome::Ask(ask);
        }
        if live_incomplete > 0 && refusals.is_empty() {
            return Outcome::Listening {
                live: self.pool.len(),
                hint: None,
            };
        }
        // A reading complete at an input while the request it belongs to can still take
        // words ("remove the", a click, then "bolt"): its refusal waits for them, so that
        // words said after the input choose the sense as they do said before it. Only
        // hypotheses that took words and the same inputs go on with the request.
        let goes_on = refused_born.filter(|&b| {
            self.pool.iter().any(|h| {
                h.born == b
                    && !h.stack.is_empty()
                    && self.takes_words(h)
                    && !refused_paths.contains(&grammar_path(h))
            })
        });
        if let Some(born) = goes_on {
            self.held = Some((refusals.join("; "), born));
            return Outcome::Listening {
                live: self.pool.len(),
                hint: self.held_hint(),
            };
        }
        // The request is over: what was given with it goes with it.
        self.pool.clear();
        self.loose.clear();
        self.held = None;
        Outcome::Refused(refusals.join("; "))
    }

    /// Whether the next item of `h` is a word of the grammar: more speech can go on with
    /// it. (A description left open at the end of an utterance is not: its closed twin
    /// stands for it.)
    fn takes_words(&self, h: &Hyp) -> bool {
        let Some(f) = h.stack.last() else {
            return false;
        };
        h.describing.is_none() && matches!(self.item(f), Some(Item::Word { .. } | Item::Wildcard))
    }

    /// Readings that differ only by where one point is, at two things about as near: the
    /// question "pointing between", never the nearer by a hair.
    fn pointing_between(&self, commands: &[(Vec<Effect>, f64, Hyp)], cx: &Context) -> Option<Ask> {
        let ev = commands.first()?.2.tie?;
        let Token::Point(p) = &self.events[ev].token else {
            return None;
        };
        let mut readings: Vec<(Entity, Vec<Effect>)> = Vec::new();
        for (c, _, h) in commands {
            if h.tie != Some(ev) {
                return None;
            }
            let e = h.points.iter().find(|(x, _)| *x == ev)?.1;
            readings.push((e, c.clone()));
        }
        readings.sort_by(|a, b| {
            let d = |e: Entity| p.distance(e).unwrap_or(f64::MAX);
            d(a.0).total_cmp(&d(b.0))
        });
        let [(a, _), (b, _)] = readings.as_slice() else {
            return None;
        };
        let mm = |d: Option<f64>| format!("{:.0} mm", d.unwrap_or(0.0) * 1000.0);
        let lead = format!(
            "pointing between {} ({}) and {} ({}), both within {}",
            cx.scene.name(*a),
            mm(p.distance(*a)),
            cx.scene.name(*b),
            mm(p.distance(*b)),
            mm(Some(crate::modality::POINT_TOLERANCE_M))
        );
        Some(Ask {
            lead,
            readings,
            always: true,
            more: 0,
        })
    }

    /// The readings of a command whose spoken description fits several things: one per
    /// thing (at most [`MAX_READINGS`]), each evaluated with the description bound to it.
    fn readings_of(&self, h: &Hyp, v: VarId, cands: &[Entity], cx: &Context) -> Ask {
        let mut commands: Vec<Vec<Effect>> = Vec::new();
        let mut more = 0;
        self.expand(h, v, cands, cx, &mut commands, &mut more, 0);
        let readings = commands
            .iter()
            .filter_map(|c| Some((differing_entity(c, &commands)?, c.clone())))
            .collect();
        Ask {
            lead: "which one".into(),
            readings,
            always: false,
            more,
        }
    }

    /// Each candidate of a description bound in turn; a second ambiguous description is
    /// expanded the same way (at most [`MAX_READINGS`] readings in all).
    #[allow(clippy::too_many_arguments)]
    fn expand(
        &self,
        h: &Hyp,
        v: VarId,
        cands: &[Entity],
        cx: &Context,
        out: &mut Vec<Vec<Effect>>,
        more: &mut usize,
        depth: usize,
    ) {
        for &e in cands {
            if out.len() >= MAX_READINGS || depth > 2 {
                *more += 1;
                continue;
            }
            let mut h2 = h.clone();
            h2.constraints.retain(|(x, _)| *x != v);
            if !h2.b.unify(&SemTerm::Var(v), &SemTerm::Entity(e)) {
                continue;
            }
            match evaluate(&self.graph, &h2, cx) {
                Eval::Command(c) => {
                    if !out.contains(&c) {
                        out.push(c)
                    }
                }
                Eval::Describe(v2, c2) => self.expand(&h2, v2, &c2, cx, out, more, depth + 1),
                Eval::Ambiguous(..) | Eval::Invalid(_) => {}
            }
        }
    }

    /// A command was made: its inputs are used up, and unplaced ones are dropped (they
    /// belonged to this utterance or to none).
    /// Two clicks of one kind for one role (block3 and block4 before "pick up this"): the
    /// command used one and left the other. That is a question, never a silent choice: it
    /// lists both readings, and a click or a spoken name answers it.
    fn second_click(&mut self, c: &[Effect], h: &Hyp, cx: &Context) -> Option<Outcome> {
        // What a used input stood for in the command (a point: as it was placed).
        let entity = |ev: usize| match &self.events[ev].token {
            Token::Entity(e) => Some((*e, self.events[ev].modality.as_str())),
            Token::Point(_) => h
                .points
                .iter()
                .find(|(x, _)| *x == ev)
                .map(|&(_, e)| (e, self.events[ev].modality.as_str())),
            _ => None,
        };
        let same_kind = |a: &Entity, b: &Entity| {
            matches!(
                (a, b),
                (Entity::Object(_), Entity::Object(_)) | (Entity::Slot(_), Entity::Slot(_))
            )
        };
        let in_command = |e: Entity| {
            c.iter().any(|x| match x {
                Effect::Skill { args, .. } => args.contains(&Arg::Entity(e)),
                Effect::Control(_) | Effect::Goal(_) => false,
            })
        };
        for &left in &h.pending {
            let mb = self.events[left].modality.as_str();
            // What the input left over would stand for in the role of one used: a point
            // by that role.
            let as_used = |a: Entity| match &self.events[left].token {
                Token::Entity(b) => Some(*b),
                Token::Point(_) => {
                    let role = match a {
                        Entity::Object(_) => Role::Object,
                        Entity::Slot(_) => Role::Location,
                    };
                    self.as_input(left, role, cx.scene, None).first().copied()
                }
                _ => None,
            };
            let used = h
                .used
                .iter()
                .filter_map(|&u| entity(u))
                .find_map(|(a, ma)| {
                    let b = as_used(a)?;
                    (ma == mb && same_kind(&a, &b) && a != b && in_command(a)).then_some((a, b))
                });
            let Some((a, b)) = used else { continue };
            let swapped: Vec<Effect> = c
                .iter()
                .map(|x| match x {
                    Effect::Skill { name, args } => Effect::Skill {
                        name: name.clone(),
                        args: args
                            .iter()
                            .map(|g| match g {
                                Arg::Entity(e) if *e == a => Arg::Entity(b),
                                other => other.clone(),
                            })
                            .collect(),
                    },
                    other => other.clone(),
                })
                .collect();
            let what = if mb == "point" { "points" } else { "clicks" };
            return Some(Outcome::Ask(Ask {
                lead: format!("two {what} for one target"),
                readings: vec![(a, c.to_vec()), (b, swapped)],
                always: true,
                more: 0,
            }));
        }
        None
    }

    fn consume(&mut self, h: &Hyp) {
        self.made_points = h.points.clone();
        self.held = None;
        self.pool.clear();
        self.loose.clear();
        self.choices.clear();
        self.utterance = None;
    }
}

/// `w` when it is a deictic word ("this", "there"), for the replies.
fn deictic(w: &str) -> Option<String> {
    crate::referents::DEICTICS
        .contains(&w)
        .then(|| w.to_string())
}

/// What an input is as the answer to a question.
enum Answer {
    /// The reading at this index.
    Reading(usize),
    /// It names a thing or a number the question did not list: why.
    NotOffered(String),
    /// No answer: the question lapses (unless the input is understood as nothing).
    None,
}

const ORDINALS: &[&str] = &[
    "first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth",
    "eleventh", "twelfth",
];

/// The reading a reply numbers: "2", "two", "number two", "the second (one)", "2nd".
fn reading_number(words: &[String]) -> Option<usize> {
    let rest: Vec<&str> = words
        .iter()
        .map(String::as_str)
        .filter(|w| {
            !matches!(
                *w,
                "the" | "number" | "no" | "option" | "reading" | "please"
            )
        })
        .collect();
    let (w, tail) = rest.split_first()?;
    if let Some(i) = ORDINALS.iter().position(|o| o == w) {
        return (tail.is_empty() || tail == ["one"]).then_some(i + 1);
    }
    if !tail.is_empty() {
        return None;
    }
    let w = w.trim_end_matches(['.', ')']);
    let digits = w.trim_end_matches(|c: char| c.is_ascii_alphabetic());
    let ordinal_suffix = matches!(&w[digits.len()..], "" | "st" | "nd" | "rd" | "th");
    if !digits.is_empty() && ordinal_suffix {
        return digits.parse().ok();
    }
    crate::referents::normalize(w).parse().ok()
}

fn token_value(t: &Token) -> SemTerm {
    match t {
        Token::Entity(e) => SemTerm::Entity(*e),
        Token::Point(p) => SemTerm::Entity(p.nearest),
        Token::Symbol(s) => SemTerm::Symbol(s.clone()),
        Token::Word(w) => SemTerm::Atom(w.clone()),
        Token::Command(_) => SemTerm::Atom("command".into()),
    }
}

/// The rule alternatives a hypothesis is in and has completed, in order of rule: which
/// reading of the grammar it is, whatever optional words it took.
fn grammar_path(h: &Hyp) -> Vec<(u32, u32)> {
    let mut p: Vec<(u32, u32)> = h
        .stack
        .iter()
        .map(|f| (f.rule, f.alt))
        .chain(h.done.iter().map(|&(r, a, _)| (r, a)))
        .collect();
    p.sort_unstable();
    p.dedup();
    p
}

fn dedup(v: &mut Vec<Hyp>) {
    let mut out: Vec<Hyp> = Vec::with_capacity(v.len());
    for h in v.drain(..) {
        match out.iter_mut().find(|x| same_state(x, &h)) {
            Some(x) => {
                if h.score > x.score {
                    *x = h;
                }
            }
            None => out.push(h),
        }
    }
    *v = out;
}

fn same_state(a: &Hyp, b: &Hyp) -> bool {
    a.stack == b.stack
        && a.deferred == b.deferred
        && a.pending == b.pending
        && a.describing == b.describing
        && a.constraints == b.constraints
        && a.done == b.done
        && a.b == b.b
}

enum Eval {
    Command(Vec<Effect>),
    /// What is unclear, and the commands it offers by the object each acts on.
    Ambiguous(String, Vec<(Entity, Vec<Effect>)>),
    /// A spoken description (of this variable) fits several things.
    Describe(VarId, Vec<Entity>),
    Invalid(String),
}

/// The thing by which `c` differs from the other readings in `all`: the first argument
/// where they disagree (`block3` of `move block3 to palette.L10` against `move block1 to
/// palette.L10`), else the first thing it acts on.
fn differing_entity(c: &[Effect], all: &[Vec<Effect>]) -> Option<Entity> {
    let args = |c: &[Effect]| -> Vec<Entity> {
        c.iter()
            .flat_map(|e| match e {
                Effect::Skill { args, .. } => args
                    .iter()
                    .filter_map(|a| match a {
                        Arg::Entity(e) => Some(*e),
                        Arg::Atom(_) => None,
                    })
                    .collect(),
                _ => Vec::new(),
            })
            .collect()
    };
    let mine = args(c);
    let others: Vec<Vec<Entity>> = all
        .iter()
        .filter(|x| x.as_slice() != c)
        .map(|x| args(x))
        .collect();
    (0..mine.len())
        .find(|&i| others.iter().any(|o| o.get(i) != Some(&mine[i])))
        .or(if mine.is_empty() { None } else { Some(0) })
        .map(|i| mine[i])
}

/// The command text of effects, for messages.
pub fn show(effects: &[Effect], cx: &Context) -> String {
    effects
        .iter()
        .map(|e| match e {
            Effect::Control(c) => c.clone(),
            Effect::Goal(g) => format!("{} {g}", crate::goals::ACHIEVE),
            Effect::Skill { name, args } => {
                let a: Vec<String> = args
                    .iter()
                    .map(|a| match a {
                        Arg::Entity(e) => cx.scene.name(*e),
                        Arg::Atom(s) => s.clone(),
                    })
                    .collect();
                format!("{name} {}", a.join(" "))
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn evaluate(g: &GrammarGraph, h: &Hyp, cx: &Context) -> Eval {
    let mut b = h.b.clone();
    let mut effects: Vec<SemTerm> = Vec::new();
    match &h.direct {
        Some(cmd) => effects.extend(cmd.iter().cloned()),
        None => {
            for &(r, a, base) in &h.done {
                let alt = &g.rules[r as usize].alts[a as usize];
                for act in &alt.actions {
                    match act {
                        Action::Eq(l, rr) => {
                            if !b.unify(&l.offset(base), &rr.offset(base)) {
                                return Eval::Invalid(
                                    "the inputs contradict each other in the grammar".into(),
                                );
                            }
                        }
                        Action::Effect(t) => effects.push(t.offset(base)),
                    }
                }
            }
        }
    }
    // Flatten conjunctions and what variables stand for.
    let mut flat = Vec::new();
    fn flatten(t: SemTerm, b: &Bindings, out: &mut Vec<SemTerm>, depth: usize) {
        if depth > 16 {
            return;
        }
        match b.resolve(&t) {
            SemTerm::Conj(items) => {
                for i in items {
                    flatten(i, b, out, depth + 1);
                }
            }
            SemTerm::App(n, mut args) if n == "call" && args.len() == 1 => {
                flatten(args.remove(0), b, out, depth + 1)
            }
            SemTerm::Var(_) => {}
            other => out.push(other),
        }
    }
    for e in effects {
        flatten(e, &b, &mut flat, 0);
    }
    let p = cx.program;
    // Constraints first: `holding(c)`, `property(o, name, v)`, then descriptions.
    let mut constraints = h.constraints.clone();
    for t in &flat {
        let SemTerm::App(n, args) = t else { continue };
        match (n.as_str(), args.as_slice()) {
            ("holding", [x]) => match cx.world.holding {
                Some(o) => {
                    if !b.unify(x, &SemTerm::Entity(Entity::Object(o))) {
                        return Eval::Invalid(format!(
                            "the gripper holds {}, not what the command names",
                            p.objects[o].name
                        ));
                    }
                }
                None => {
                    return Eval::Invalid(
                        "the gripper holds nothing (after the queue), so there is no \"it\" to put down"
                            .into(),
                    )
                }
            },
            ("last", [x]) => match (cx.world.holding, cx.last_object) {
                (Some(o), _) => {
                    return Eval::Invalid(format!(
                        "the gripper holds {}: \"it\" is what it holds",
                        p.objects[o].name
                    ))
                }
                (None, Some(o)) => {
                    if !b.unify(x, &SemTerm::Entity(Entity::Object(o))) {
                        return Eval::Invalid(format!(
                            "\"it\" is {}, not what the command names",
                            p.objects[o].name
                        ));
                    }
                }
                (None, None) => {
                    return Eval::Invalid(
                        "the gripper holds nothing and no command so far acted on an object, so there is no \"it\""
                            .into(),
                    )
                }
            },
            ("property", [x, _, v]) => {
                let val = match v {
                    SemTerm::Atom(s) => s.to_lowercase(),
                    _ => continue,
                };
                let cands: Vec<Entity> = (0..p.objects.len())
                    .filter(|&o| {
                        let obj = &p.objects[o];
                        let kind = &p.kinds[obj.kind].name;
                        obj.name.to_lowercase() == val
                            || kind.to_lowercase() == val
                            || obj.props.color.as_deref().is_some_and(|c| c == val)
                            || obj
                                .props
                                .label
                                .as_deref()
                                .is_some_and(|l| l.to_lowercase() == val)
                    })
                    .map(Entity::Object)
                    .collect();
                if cands.is_empty() {
                    return Eval::Invalid(format!("nothing in the scene is a {val}"));
                }
                if let SemTerm::Var(v) = b.resolve(x) {
                    constraints.push((v, cands));
                } else if let SemTerm::Entity(e) = b.resolve(x) {
                    if !cands.contains(&e) {
                        return Eval::Invalid(format!("{} is not a {val}", cx.scene.name(e)));
                    }
                }
            }
            _ => {}
        }
    }
    for (v, cands) in &constraints {
        match b.resolve(&SemTerm::Var(*v)) {
            SemTerm::Entity(e) => {
                if !cands.contains(&e) {
                    return Eval::Invalid(format!(
                        "{} is not what was described",
                        cx.scene.name(e)
                    ));
                }
            }
            _ => {
                if cands.len() == 1 {
                    b.bind(*v, SemTerm::Entity(cands[0]));
                } else {
                    return Eval::Describe(*v, cands.clone());
                }
            }
        }
    }
    let mut out = Vec::new();
    for t in flat {
        let t = b.resolve(&t);
        let SemTerm::App(n, args) = t else {
            if let SemTerm::Atom(a) = t {
                if crate::graph::CONTROL_ACTIONS.contains(&a.as_str()) {
                    out.push(Effect::Control(a));
                }
            }
            continue;
        };
        if crate::graph::CONSTRAINTS.contains(&n.as_str()) {
            continue;
        }
        if crate::graph::CONTROL_ACTIONS.contains(&n.as_str()) {
            out.push(Effect::Control(n));
            continue;
        }
        if n == crate::goals::ACHIEVE {
            match args.as_slice() {
                [SemTerm::Atom(goal)] if p.goal_named(goal).is_some() => {
                    out.push(Effect::Goal(goal.clone()));
                    continue;
                }
                [SemTerm::Atom(goal)] => {
                    let names = p.goals.iter().map(|g| g.name.as_str());
                    let hint = robotc_diagnostics::did_you_mean(goal, names)
                        .map(|h| format!(" (did you mean `{h}`?)"))
                        .unwrap_or_default();
                    return Eval::Invalid(format!("no goal `{goal}` is declared{hint}"));
                }
                _ => return Eval::Invalid("`achieve` needs a declared goal".into()),
            }
        }
        if n == SENSE {
            let (Some(SemTerm::Atom(verb)), Some(target), Some(SemTerm::Atom(noun))) =
                (args.first(), args.get(1), args.get(2))
            else {
                continue;
            };
            let SemTerm::Entity(target) = target else {
                return Eval::Invalid(format!("\"{verb}\" needs a target"));
            };
            match cx.lexicon.meaning(p, cx.world, verb, *target, noun) {
                Meaning::Command(skill, e) => out.push(Effect::Skill {
                    name: skill,
                    args: vec![Arg::Entity(e)],
                }),
                Meaning::Ask(q, readings) => {
                    let choices = readings
                        .into_iter()
                        .map(|(skill, e)| {
                            (
                                e,
                                vec![Effect::Skill {
                                    name: skill,
                                    args: vec![Arg::Entity(e)],
                                }],
                            )
                        })
                        .collect();
                    return Eval::Ambiguous(q, choices);
                }
                Meaning::Refuse(r) => return Eval::Invalid(r),
            }
            continue;
        }
        let Some(skill) = crate::graph::skill_name(p, &n) else {
            return Eval::Invalid(format!("`{n}` is not a skill"));
        };
        let mut resolved = Vec::new();
        for a in args {
            match a {
                SemTerm::Entity(e) => resolved.push(Arg::Entity(e)),
                SemTerm::Atom(s) => match cx.scene.by_name(&s) {
                    Some(e) => resolved.push(Arg::Entity(e)),
                    None => resolved.push(Arg::Atom(s)),
                },
                SemTerm::Symbol(s) => resolved.push(Arg::Atom(s)),
                _ => return Eval::Invalid(format!("`{skill}` is missing an argument")),
            }
        }
        out.push(Effect::Skill {
            name: skill.to_string(),
            args: order_args(p, skill, resolved),
        });
    }
    if out.is_empty() {
        return Eval::Invalid("the command does nothing".into());
    }
    Eval::Command(out)
}

/// Arguments in the skill's parameter order: as given when their kinds fit, else the one
/// permutation of them that fits (published_sample.3mg's `putin(TargLoc, CurObj)` gives the place
/// first).
fn order_args(p: &Program, skill: &str, args: Vec<Arg>) -> Vec<Arg> {
    let Some(sid) = p.skill_named(skill) else {
        return args;
    };
    let params = &p.skills[sid].params;
    if params.len() != 2 || args.len() != 2 {
        return args;
    }
    let ok = |prm: &robotc_sema::model::ParamDef, a: &Arg| match a {
        Arg::Entity(Entity::Object(o)) => prm
            .accepts
            .iter()
            .any(|t| crate::graph::accepts_object(p, t, *o)),
        Arg::Entity(Entity::Slot(_)) => prm
            .accepts
            .iter()
            .any(|t| matches!(t, robotc_sema::model::TypeAlt::Slot)),
        Arg::Atom(_) => true,
    };
    if ok(&params[0], &args[0]) && ok(&params[1], &args[1]) {
        return args;
    }
    if ok(&params[0], &args[1]) && ok(&params[1], &args[0]) {
        let mut a = args;
        a.swap(0, 1);
        return a;
    }
    args
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point just above a block on a palette: block3.top and block3 5 mm away, the
    /// palette under them 30 mm.
    fn above_a_block() -> PointedAt {
        let (top, block, palette) = (Entity::Slot(0), Entity::Object(0), Entity::Object(1));
        PointedAt {
            near: vec![(top, 0.005), (block, 0.005), (palette, 0.030)],
            nearest: top,
            // The block stands on the palette, its top slot on the block (and so on the
            // palette).
            stands: vec![(1, 0), (2, 1), (2, 0)],
            owner: vec![Some(1), None, None],
            movable: vec![false, true, false],
        }
    }

    #[test]
    fn a_point_is_at_what_the_role_wants() {
        let p = above_a_block();
        let at = |role| by_role(&p, role, None);
        assert_eq!(at(Role::Object), [(Entity::Object(0), 0.005)]);
        assert_eq!(at(Role::Location), [(Entity::Slot(0), 0.005)]);
        // A slot wins over its object.
        assert_eq!(at(Role::Any), [(Entity::Slot(0), 0.005)]);
        // Words that name only the palette: it is not at the palette (the block is on it).
        assert!(by_role(&p, Role::Object, Some(&[Entity::Object(1)])).is_empty());
    }

    #[test]
    fn two_things_about_as_near_are_both_kept_and_a_far_one_is_not_at_all() {
        let p = PointedAt {
            near: vec![
                (Entity::Slot(7), 0.040),
                (Entity::Slot(8), 0.041),
                (Entity::Object(2), 0.055),
            ],
            nearest: Entity::Slot(7),
            stands: vec![],
            owner: vec![None, None, None],
            movable: vec![false, false, true],
        };
        assert_eq!(
            by_role(&p, Role::Location, None),
            [(Entity::Slot(7), 0.040), (Entity::Slot(8), 0.041)]
        );
        // The block 15 mm farther than the slots is not what the point is at.
        assert!(by_role(&p, Role::Object, None).is_empty());
    }
}
