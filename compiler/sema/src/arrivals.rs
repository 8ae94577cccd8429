//! Sensed objects: a kind's `arrives at OBJECT.SLOT when SIGNAL` (docs/language.md,
//! *Sensed objects*). A part of the kind appears in the slot when the program's
//! `wait for SIGNAL` completes; the sensor on the cell input says it is there.

use crate::model::*;
use crate::resolve::{slot_ref, Resolver};
use crate::values::{expr, is_word, word};
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_syntax::ast::{self, Clause, ExprKind};

const SHAPE_HELP: &str =
    "write `arrives at OBJECT.SLOT when SIGNAL`, e.g. `arrives at belt.P1 when part_present`";

/// A kind's `arrives` clause, after the cell (its objects, slots and signals) is
/// resolved; `None` after reporting what is wrong.
pub(crate) fn declaration(r: &mut Resolver, kind: KindId, cl: &Clause) -> Option<Arrival> {
    let (place, signal) = match cl.args.as_slice() {
        [at, place, when, signal]
            if cl.body.is_none() && is_word(at, "at") && is_word(when, "when") =>
        {
            (place, signal)
        }
        _ => {
            r.err(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    "an arrival says where the parts arrive and which input senses them",
                    cl.span,
                )
                .with_help(SHAPE_HELP),
            );
            return None;
        }
    };
    let kind_name = r.p.kinds[kind].name.clone();
    if let Some(prev) = r.p.arrivals.iter().find(|a| a.kind == kind) {
        let prev = prev.span;
        r.err(
            Diagnostic::error(
                codes::DUPLICATE,
                format!("kind `{kind_name}` arrives twice"),
                cl.span,
            )
            .with_primary_message("a second arrival")
            .with_label(prev, "first declared here")
            .with_help(
                "the parts of a kind arrive at one place: declare another kind for the other place",
            ),
        );
        return None;
    }
    // Only parts arrive: the robot picks what arrives, and a fixed part never leaves.
    let k = &r.p.kinds[kind];
    let fixed = r.kind_props(kind).fixed.unwrap_or(false);
    if k.category != Category::Part || k.human || fixed {
        let why = if fixed {
            format!("`{kind_name}` is declared `fixed`: a part that arrives is picked up and taken away")
        } else {
            format!(
                "`{kind_name}` is {}: {}",
                crate::resolve::with_article(if k.human { "human" } else { k.category.name() }),
                k.category.rule()
            )
        };
        r.err(
            Diagnostic::error(
                codes::ARRIVAL_KIND,
                format!("kind `{kind_name}` cannot arrive"),
                cl.head.span,
            )
            .with_primary_message(if fixed {
                "a fixed part stays where it is"
            } else {
                "only parts arrive"
            })
            .with_note(why)
            .with_help(format!(
                "declare it as a part (`kind {kind_name}: part {{ … }}`){}",
                if fixed { " without `fixed`" } else { "" }
            )),
        );
        return None;
    }
    let slot = arrival_slot(r, place)?;
    let signal = arrival_signal(r, signal)?;
    if let Some(other) = r.p.arrivals.iter().find(|a| a.signal == signal) {
        let (other_kind, other_span) = (r.p.kinds[other.kind].name.clone(), other.span);
        let sig = &r.p.signals[signal];
        r.err(
            Diagnostic::error(
                codes::ARRIVAL_SIGNAL_SHARED,
                format!(
                    "`{}` already senses the parts of kind `{other_kind}`",
                    sig.name
                ),
                cl.span,
            )
            .with_primary_message(format!("a second kind arriving on `{}`", sig.name))
            .with_label(other_span, format!("`{other_kind}` arrives on it here"))
            .with_help(
                "each arriving kind needs its own sensor: declare another `di` signal for it",
            ),
        );
        return None;
    }
    Some(Arrival {
        kind,
        slot,
        signal,
        instances: 0..0,
        too_many: false,
        span: cl.span,
    })
}

/// The slot of `arrives at OBJECT.SLOT`, on something the robot never moves.
fn arrival_slot(r: &mut Resolver, place: &robotc_syntax::ast::Arg) -> Option<SlotId> {
    let path = match expr(place).map(|e| &e.kind) {
        Some(ExprKind::Path(p)) => p,
        _ => {
            r.err(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    "parts arrive in a slot of the cell",
                    place.span(),
                )
                .with_help(SHAPE_HELP),
            );
            return None;
        }
    };
    let obj = r.object_ref(&path[0])?;
    let slot = match path.len() {
        2 => slot_ref(&r.p, &mut r.diags, obj, &path[1])?,
        n => {
            let names: Vec<&str> =
                r.p.slots
                    .iter()
                    .filter(|s| s.owner == obj)
                    .map(|s| s.name.as_str())
                    .collect();
            let oname = &r.p.objects[obj].name;
            let help = match names.first() {
                Some(first) if n == 1 => format!("name its slot, e.g. `{oname}.{first}`"),
                _ if n == 1 => {
                    format!("`{oname}` declares no slots: give it one (`slot P1 at [0, 0, 10] mm`)")
                }
                _ => SHAPE_HELP.to_string(),
            };
            r.err(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    "parts arrive in a slot: `OBJECT.SLOT`",
                    place.span(),
                )
                .with_help(help),
            );
            return None;
        }
    };
    // The sensor is mounted in the cell: the place it watches must not move with the robot.
    let mut cur = obj;
    for _ in 0..=r.p.objects.len() {
        let o = &r.p.objects[cur];
        if matches!(o.category, Category::Part | Category::Tool) {
            let what = o.name.clone();
            r.err(
                Diagnostic::error(
                    codes::ARRIVAL_PLACE_MOVES,
                    format!(
                        "`{}` is on `{what}`, which the robot can move",
                        r.p.slot_path(slot)
                    ),
                    place.span(),
                )
                .with_primary_message("the arrival place can move")
                .with_note(format!(
                    "`{what}` is {}: {}",
                    crate::resolve::with_article(o.category.name()),
                    o.category.rule()
                ))
                .with_help("let the parts arrive in a slot of a fixture (a `misc`, `bench` or `machine` object), where the sensor is"),
            );
            return None;
        }
        cur = match o.parent {
            Parent::World => break,
            Parent::Object(x) => x,
            Parent::Slot(s) => r.p.slots[s].owner,
        };
    }
    Some(slot)
}

/// The cell input of `when SIGNAL`.
fn arrival_signal(r: &mut Resolver, signal: &robotc_syntax::ast::Arg) -> Option<SignalId> {
    let declare = "declare the part sensor in the cell: `signal NAME: di N`";
    let id = match crate::cell_io::cell_signal(&r.p, signal, "an input", SHAPE_HELP, declare) {
        Ok(id) => id,
        Err(d) => {
            r.err(d);
            return None;
        }
    };
    let sig = &r.p.signals[id];
    if sig.output {
        let d = Diagnostic::error(
            codes::SIGNAL_WRONG_WAY,
            format!(
                "`{}` is an output ({}): parts are sensed by an input",
                sig.name,
                sig.declared()
            ),
            signal.span(),
        )
        .with_primary_message("an output of the cell")
        .with_label(sig.span, format!("declared `{}` here", sig.declared()))
        .with_help("name the part sensor's input (`signal NAME: di N`), or declare this signal as it is wired");
        r.err(d);
        return None;
    }
    Some(id)
}

/// The most instances one arriving kind may need (E1228 past it).
pub const MAX_INSTANCES: u64 = 1000;

/// Declares each arriving kind's instances, `KIND#1` to `KIND#N`, after the tasks: `N` is
/// the most `wait for SIGNAL` (or `wait until SIGNAL`) completions any one task can reach,
/// each wait counted once per iteration of the loops around it (`repeat N`, `while … max
/// N`, a `for` over its list) and with the tasks it calls; both arms of an `if` count.
/// That over-counts the paths that take one arm, never under-counts one that is taken:
/// every arrival the program can wait for has an instance. They are declared in the
/// arrival's slot and start absent ([`crate::world::Loc::Absent`]).
pub(crate) fn declare_instances(r: &mut Resolver) {
    for a in 0..r.p.arrivals.len() {
        let (kind, slot, signal, span) = {
            let x = &r.p.arrivals[a];
            (x.kind, x.slot, x.signal, x.span)
        };
        let signal_name = r.p.signals[signal].name.clone();
        let tasks: Vec<_> = r.p.tasks.iter().map(|t| t.body.clone()).collect();
        let mut counter = WaitCounter {
            p: &r.p,
            signal: &signal_name,
            stack: Vec::new(),
        };
        let bound = tasks
            .iter()
            .map(|body| counter.stmts(body))
            .max()
            .unwrap_or(0);
        let kind_name = r.p.kinds[kind].name.clone();
        if bound > MAX_INSTANCES {
            r.err(
                Diagnostic::error(
                    codes::ARRIVALS_TOO_MANY,
                    format!(
                        "the tasks can wait for {bound} `{kind_name}` parts on `{signal_name}`, more than {MAX_INSTANCES}"
                    ),
                    span,
                )
                .with_primary_message("each arrival is verified as a part of its own")
                .with_help("lower the loops' bounds (`while … max N`, `repeat N`) around `wait for`"),
            );
            r.p.arrivals[a].too_many = true;
            continue;
        }
        let first = r.p.objects.len();
        let props = r.kind_props(kind);
        let category = r.p.kinds[kind].category;
        for i in 1..=bound {
            let id = r.p.objects.len();
            r.p.objects.push(Object {
                name: format!("{kind_name}#{i}"),
                kind,
                category,
                human: false,
                parent: Parent::Slot(slot),
                offset: LocalPose::default(),
                props: props.clone(),
                span,
                arrival: Some(a),
            });
            r.finish_object(id);
        }
        r.p.arrivals[a].instances = first..r.p.objects.len();
    }
}

/// Counts the completions of `wait for SIGNAL` a block of statements can reach.
struct WaitCounter<'a> {
    p: &'a Program,
    signal: &'a str,
    /// The tasks being counted, so a task that calls itself (E0504 where it is lowered)
    /// counts once.
    stack: Vec<&'a str>,
}

impl<'a> WaitCounter<'a> {
    fn stmts(&mut self, body: &'a [ast::Stmt]) -> u64 {
        body.iter()
            .map(|s| self.stmt(s))
            .fold(0, u64::saturating_add)
    }

    fn stmt(&mut self, s: &'a ast::Stmt) -> u64 {
        match s {
            ast::Stmt::Call(c) => self.call(c),
            ast::Stmt::For(f) => {
                let n = f.lists.iter().map(list_len).max().unwrap_or(0);
                n.saturating_mul(self.stmts(&f.body))
            }
            ast::Stmt::Repeat(r) => {
                let n = if r.count.fract() == 0.0 && (1.0..=10_000.0).contains(&r.count) {
                    r.count as u64
                } else {
                    0
                };
                n.saturating_mul(self.stmts(&r.body))
            }
            ast::Stmt::Block(b) => {
                let body = self.stmts(&b.body);
                if b.word.name.as_str() != "while" {
                    return body;
                }
                // `while … max N`: the bound (an invalid one is refused where it is
                // lowered; counting it as written keeps the count an upper bound).
                let max = b.args.iter().position(|a| is_word(a, "max"));
                let n = max
                    .and_then(|i| b.args.get(i + 1))
                    .and_then(expr)
                    .and_then(|e| match e.kind {
                        ExprKind::Number { value, .. } if value >= 0.0 => {
                            Some(value.ceil().min(1e9) as u64)
                        }
                        _ => None,
                    })
                    .unwrap_or(0);
                n.saturating_mul(body)
            }
            ast::Stmt::Let(_) | ast::Stmt::Achieve(_) => 0,
        }
    }

    fn call(&mut self, c: &'a ast::Call) -> u64 {
        let name = c.name.name.as_str();
        if name == "wait" {
            return u64::from(waits_for(c, self.signal));
        }
        let Some(t) = self.p.tasks.iter().find(|t| t.name == name) else {
            return 0;
        };
        if self.stack.contains(&name) {
            return 0;
        }
        self.stack.push(name);
        let n = self.stmts(&t.body);
        self.stack.pop();
        n
    }
}

/// Whether `c` is `wait for SIGNAL …` or `wait until SIGNAL …` (not `until not`): a wait
/// that completes when the input comes on.
pub(crate) fn waits_for(c: &ast::Call, signal: &str) -> bool {
    let on_word = match c.args.first() {
        Some(a) if is_word(a, "for") => 1,
        Some(a) if is_word(a, "until") => {
            if c.args.get(1).is_some_and(|a| is_word(a, "not")) {
                return false;
            }
            1
        }
        _ => return false,
    };
    c.args
        .get(on_word)
        .and_then(word)
        .is_some_and(|w| w.name.as_str() == signal)
}

/// The items of a `for` list, as lowering expands them (`part1..part3` is three).
fn list_len(e: &ast::Expr) -> u64 {
    let items: Vec<&ast::Expr> = match &e.kind {
        ExprKind::List { items, .. } => items.iter().collect(),
        _ => vec![e],
    };
    items
        .iter()
        .map(|it| match &it.kind {
            ExprKind::Range(a, b) => {
                let num = |s: &str| -> Option<u64> {
                    let digits = s.len() - s.trim_end_matches(|c: char| c.is_ascii_digit()).len();
                    s[s.len() - digits..].parse().ok()
                };
                match (a.last(), b.last()) {
                    (Some(x), Some(y)) => match (num(&x.name), num(&y.name)) {
                        (Some(m), Some(n)) if n >= m => n - m + 1,
                        _ => 0,
                    },
                    _ => 0,
                }
            }
            _ => 1,
        })
        .fold(0, u64::saturating_add)
}
