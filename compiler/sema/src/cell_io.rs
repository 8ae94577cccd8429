//! The cell's own digital I/O: `signal part_present: di 3` and `signal conveyor: do 5` at
//! cell level, and the task statements that use them — `set S`, `reset S`, `pulse S D`,
//! `wait for S [timeout D]`, `wait until [not] S [timeout D]`. Each statement is one step
//! of one I/O motion that changes no fact of the world.

use crate::ir::{Motion, Name, Step};
use crate::lower::Lowerer;
use crate::model::*;
use crate::resolve::Resolver;
use crate::values::{expr, is_word, word, Values};
use crate::world::World;

use robotc_diagnostics::{did_you_mean, registry as codes, Diagnostic};
use robotc_syntax::ast::{self, Arg, Clause};
use robotc_units::Dimension;
use std::sync::Arc;

/// The task statements of the cell's I/O (`wait` only with `for` or `until`: `wait D` is
/// the skill primitive).
pub const IO_STATEMENTS: &[&str] = &["set", "reset", "pulse", "wait"];

const SHAPE_HELP: &str =
    "write `signal NAME: di N` for an input, `signal NAME: do N` for an output";

/// A cell-level `signal` clause; `None` after reporting what is wrong.
pub(crate) fn declaration(r: &mut Resolver, cl: &Clause) -> Option<CellSignal> {
    let Some((name, dir)) = &cl.decl else {
        r.err(
            Diagnostic::error(
                codes::WRONG_SHAPE,
                "a signal is declared with a name",
                cl.span,
            )
            .with_help(SHAPE_HELP),
        );
        return None;
    };
    let output = match dir.name.as_str() {
        "do" => true,
        "di" => false,
        other => {
            r.err(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    format!("a cell signal is `do` or `di`, not `{other}`"),
                    dir.span,
                )
                .with_help(SHAPE_HELP),
            );
            return None;
        }
    };
    let e = match cl.args.as_slice() {
        [Arg::Expr(e)] if cl.body.is_none() => e,
        _ => {
            r.err(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    "a signal takes its number: `do N` or `di N`",
                    cl.span,
                )
                .with_help(SHAPE_HELP),
            );
            return None;
        }
    };
    let index = r.values().index(e, "a signal number")? as u32;
    let sig = CellSignal {
        name: name.name.to_string(),
        output,
        index,
        span: name.span,
    };
    // One channel, one meaning: another cell signal or a signal of the tool on the same
    // number is a wiring mistake.
    let same = |s: &CellSignal| s.output == output && s.index == index;
    let taken = r
        .program()
        .signals
        .iter()
        .find(|s| same(s))
        .map(|s| (format!("the cell's `{}`", s.name), s.span))
        .or_else(|| {
            r.program()
                .robots
                .iter()
                .filter_map(|rb| rb.tool.as_ref())
                .flat_map(|t| t.signals.iter().map(move |s| (t, s)))
                .find(|(_, s)| s.direction == dir.name.as_str() && s.index == index)
                .map(|(t, s)| {
                    (
                        format!("the `{}` signal of tool `{}`", s.name, t.name),
                        s.span,
                    )
                })
        });
    if let Some((who, span)) = taken {
        r.err(
            Diagnostic::error(
                codes::SIGNAL_CLASH,
                format!(
                    "`{}` is declared on {}, which {who} uses",
                    sig.name,
                    sig.declared()
                ),
                e.span,
            )
            .with_primary_message(format!("{} is taken", sig.declared()))
            .with_label(span, "declared here")
            .with_help("give each signal the number it is wired to"),
        );
        // Still declared: its uses are not unknown names (the build fails on the clash).
    }
    if !r.declare_cell_name(name, "signal") {
        return None;
    }
    Some(sig)
}

/// How a statement uses a signal: drives an output or reads an input.
fn wants_output(verb: &str) -> bool {
    verb != "wait"
}

impl Lowerer<'_> {
    /// Whether `c` is a statement of the cell's I/O (`wait` must say `for` or `until`).
    pub(crate) fn is_io_statement(&self, c: &ast::Call) -> bool {
        match c.name.name.as_str() {
            "wait" => c
                .args
                .first()
                .is_some_and(|a| is_word(a, "for") || is_word(a, "until")),
            n => IO_STATEMENTS.contains(&n),
        }
    }

    /// `set S`, `reset S`, `pulse S D`, `wait for S [timeout D]`, `wait until [not] S
    /// [timeout D]` in a task: one step of one I/O motion.
    pub(crate) fn io_statement(
        &mut self,
        c: &ast::Call,
        world: &mut Arc<World>,
        out: &mut Vec<Step>,
    ) {
        let verb = c.name.name.as_str();
        let usage = match verb {
            "set" => "usage: `set OUTPUT`",
            "reset" => "usage: `reset OUTPUT`",
            "pulse" => "usage: `pulse OUTPUT DURATION` (e.g. `pulse conveyor 200 ms`)",
            _ => "usage: `wait for INPUT [timeout DURATION]` or `wait until [not] INPUT [timeout DURATION]`",
        };
        let mut i = 0;
        let mut on = true;
        let mut text = verb.to_string();
        if verb == "wait" {
            // `for` or `until`, checked by `is_io_statement`.
            let w = word(&c.args[0]).map_or("for", |w| w.name.as_str());
            text = format!("wait {w}");
            i = 1;
            if w == "until" && c.args.get(1).is_some_and(|a| is_word(a, "not")) {
                on = false;
                text.push_str(" not");
                i = 2;
            }
        } else if verb == "reset" {
            on = false;
        }
        let Some(a) = c.args.get(i) else {
            self.diags.push(
                Diagnostic::error(
                    codes::WRONG_ARITY,
                    format!("`{verb}` needs a signal"),
                    c.span,
                )
                .with_help(usage),
            );
            return;
        };
        let Some(sid) = self.signal_ref(a, usage) else {
            return;
        };
        let sig = &self.p.signals[sid];
        if sig.output != wants_output(verb) {
            let (is, fits) = if sig.output {
                ("an output", "`set`, `reset` or `pulse` it")
            } else {
                ("an input", "wait for it (`wait for`, `wait until`)")
            };
            self.diags.push(
                Diagnostic::error(
                    codes::SIGNAL_WRONG_WAY,
                    format!(
                        "`{}` is {is} ({}): `{verb}` {}",
                        sig.name,
                        sig.declared(),
                        if sig.output {
                            "reads an input"
                        } else {
                            "drives an output"
                        }
                    ),
                    a.span(),
                )
                .with_primary_message(format!("{is} of the cell"))
                .with_label(sig.span, format!("declared `{}` here", sig.declared()))
                .with_help(format!(
                    "{fits}, or declare it as it is wired (`do` for an output, `di` for an input)"
                )),
            );
            return;
        }
        text = format!("{text} {}", sig.name);
        let mut k = i + 1;
        let mut duration = None;
        let mut timeout = None;
        if verb == "pulse" {
            let Some(e) = c.args.get(k).and_then(expr) else {
                self.diags.push(
                    Diagnostic::error(codes::WRONG_ARITY, "`pulse` needs a duration", c.span)
                        .with_help(usage),
                );
                return;
            };
            duration = Some(self.positive_time(e, "a pulse", usage));
            k += 1;
        } else if verb == "wait" && c.args.get(k).is_some_and(|a| is_word(a, "timeout")) {
            let Some(e) = c.args.get(k + 1).and_then(expr) else {
                self.diags.push(
                    Diagnostic::error(codes::WRONG_ARITY, "`timeout` needs a duration", c.span)
                        .with_help(usage),
                );
                return;
            };
            timeout = Some(self.positive_time(e, "a timeout", usage));
            k += 2;
        }
        if let Some(extra) = c.args.get(k) {
            self.diags.push(
                Diagnostic::error(
                    codes::UNEXPECTED_TOKEN,
                    format!("unexpected argument of `{verb}`"),
                    extra.span(),
                )
                .with_help(usage),
            );
            return;
        }
        let motion = match verb {
            "set" | "reset" => Motion::SetSignal { signal: sid, on },
            "pulse" => {
                let Some(Some(d)) = duration else { return };
                Motion::PulseSignal {
                    signal: sid,
                    duration_s: d,
                }
            }
            _ => {
                let timeout_s = match timeout {
                    None => None,
                    Some(Some(t)) => Some(t),
                    Some(None) => return,
                };
                Motion::WaitSignal {
                    signal: sid,
                    on,
                    timeout_s,
                }
            }
        };
        // The step is named by the statement (`wait for part_present`): it calls no skill.
        let mut step = Step::lone_motion(Name::from(text), motion, c.span, world);
        if verb == "wait" && on {
            if let Some(a) = self.p.arrivals.iter().position(|a| a.signal == sid) {
                let Some(after) = self.arrive(a, c, world) else {
                    return;
                };
                step.post = after.clone();
                *world = after;
            }
        }
        out.push(step);
    }

    /// The world after a `wait for SIGNAL` that brings a part (`arrives at … when
    /// SIGNAL`): the lowest-numbered absent instance in the arrival's slot. Numbering is
    /// deterministic, so two paths that waited as often and kept the same parts reach the
    /// same world and merge (`lower/branch.rs`); a slot still taken is E1227.
    fn arrive(&mut self, a: usize, c: &ast::Call, world: &Arc<World>) -> Option<Arc<World>> {
        let p = self.p;
        let arrival = &p.arrivals[a];
        let kind = &p.kinds[arrival.kind].name;
        let slot = p.slot_path(arrival.slot);
        if let Some(there) = world.in_slot(arrival.slot) {
            let mut d = Diagnostic::error(
                codes::ARRIVAL_OCCUPIED,
                format!(
                    "a `{kind}` arrives at {slot} here, but `{}` is still there",
                    p.objects[there].name
                ),
                c.span,
            )
            .with_primary_message(format!("the next `{kind}` arrives"))
            .with_help(format!(
                "take `{}` away from {slot} before waiting for the next part",
                p.objects[there].name
            ));
            let name = &p.objects[there].name;
            d = match world.since.get(there).copied().flatten() {
                Some(s) if s == c.span => d.with_note(format!(
                    "`{name}` arrived at this `wait` in an earlier iteration and is still there"
                )),
                Some(s) => d.with_label(s, format!("`{name}` was put there here")),
                None => d.with_label(arrival.span, "the parts arrive there"),
            };
            self.diags.push(d);
            return None;
        }
        if arrival.too_many {
            // Refused at the declaration (E1228).
            self.world_unknown = true;
            return None;
        }
        let Some(next) = arrival
            .instances
            .clone()
            .find(|&o| world.loc[o] == crate::world::Loc::Absent)
        else {
            // The instances are counted from the tasks (`arrivals::declare_instances`);
            // a wait the count missed is refused, never given a part twice.
            self.diags.push(
                Diagnostic::error(
                    codes::ARRIVALS_TOO_MANY,
                    format!(
                        "more `{kind}` parts arrive here than the {} counted for the tasks",
                        arrival.instances.len()
                    ),
                    c.span,
                )
                .with_primary_message("no instance left for this arrival")
                .with_help("write the waits in loops with a bound (`repeat N`, `while … max N`)"),
            );
            return None;
        };
        let mut after = (**world).clone();
        after.loc[next] = crate::world::Loc::Slot(arrival.slot);
        after.since[next] = Some(c.span);
        Some(Arc::new(after))
    }

    /// A duration greater than zero (`None` once reported).
    fn positive_time(&mut self, e: &ast::Expr, what: &str, usage: &str) -> Option<f64> {
        let v = Values {
            diags: &mut self.diags,
        }
        .quantity(e, Dimension::Time, what)?;
        if v <= 0.0 {
            self.diags.push(
                Diagnostic::error(
                    codes::OUT_OF_RANGE,
                    format!("{what} must last longer than zero"),
                    e.span,
                )
                .with_help(usage),
            );
            return None;
        }
        Some(v)
    }

    /// The cell signal an argument names, or an error saying what it is instead.
    pub(crate) fn signal_ref(&mut self, a: &Arg, usage: &str) -> Option<SignalId> {
        let declare = "declare it in the cell: `signal NAME: di N` or `signal NAME: do N`";
        match cell_signal(self.p, a, "a signal", usage, declare) {
            Ok(id) => Some(id),
            Err(d) => {
                self.diags.push(d);
                None
            }
        }
    }
}

/// The cell signal an argument names, or the diagnostic saying what it is instead: `what`
/// the argument should be (`a signal`, `an input`), `usage` the help for an argument that
/// is no name, `declare` how to declare the signal when no name is near.
pub(crate) fn cell_signal(
    p: &Program,
    a: &Arg,
    what: &str,
    usage: &str,
    declare: &str,
) -> Result<SignalId, Diagnostic> {
    let Some(w) = word(a) else {
        return Err(Diagnostic::error(
            codes::WRONG_ARG_KIND,
            format!("expected {what} of the cell"),
            a.span(),
        )
        .with_help(usage));
    };
    if let Some(id) = p.signal_named(&w.name) {
        return Ok(id);
    }
    let hint = did_you_mean(&w.name, p.signals.iter().map(|x| x.name.as_str()));
    let tool_signal = p
        .robots
        .iter()
        .filter_map(|r| r.tool.as_ref())
        .any(|t| t.signals.iter().any(|s| s.name == w.name));
    Err(Diagnostic::error(
        codes::UNKNOWN_NAME,
        format!("unknown signal `{}`", w.name),
        w.span,
    )
    .with_primary_message("no signal of the cell has this name")
    .with_help(match (hint, tool_signal) {
        (Some(h), _) => format!("did you mean `{h}`?"),
        (None, true) => format!(
            "`{}` is the tool's signal, which its skills drive (`open`, `close`); declare the cell's own at cell level",
            w.name
        ),
        (None, false) => declare.to_string(),
    }))
}
