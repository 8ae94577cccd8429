//! `any KIND` choices resolved geometrically.
//!
//! Lowering chooses the first candidate of an `any` argument whose conditions hold and
//! records every such candidate on the step ([`Choice::candidates`]). When the chosen one
//! cannot be executed (out of reach, a collision on the way, …), the verifier lowers the
//! task again with the next candidate forced at that argument
//! ([`Lowerer::task_with_choices`]), so that every later step follows from the new choice,
//! and verifies on from the same state; the steps before are not verified again (in a task
//! of plain skill calls the later steps are lowered again one by one as verification
//! reaches them: [`Relowering`]). The
//! candidates are tried in the order of their priority: verification raises the priority of a
//! goal sample each time it works and lowers it each time it fails, and so do
//! [`Priorities`], per `any` argument and object. The first combination that verifies is
//! kept, with the ones rejected before it ([`Step::rejected`]); when none does, the
//! diagnostic says why for the nearest misses. A combination that works for its own step
//! can make a later step impossible; then verification goes back to the latest step with
//! a combination left and goes on from there ([`MAX_BACKTRACKS`]).

use crate::{without_robot, Failure, Snapshot, TaskVerifier};
use robotc_diagnostics::{registry as codes, Diagnostic, SourceMap, Span};
use robotc_sema::ir::{Choice, ChoiceSite, RejectedChoice, Step, TaskIr};
use robotc_sema::lower::Lowerer;
use robotc_sema::model::{KindId, ObjectId, Parent, Program, Task};
use robotc_sema::world::{Loc, World};
use std::collections::HashMap;
use std::sync::Arc;

/// At most this many combinations of `any` choices are tried for one step.
pub const MAX_CHOICE_TRIES: usize = 64;

/// At most this many times, per task, verification goes back to an earlier step's `any`
/// choice because a later step cannot be executed after it.
pub const MAX_BACKTRACKS: usize = 16;

/// What the verifier needs to lower a task again with some `any` choices forced: the
/// task as written and the source map its diagnostics refer to.
#[derive(Clone, Copy)]
pub struct Lowering<'a> {
    pub map: &'a SourceMap,
    pub task: &'a Task,
}

impl Lowering<'_> {
    /// The task lowered from `initial` with `forced` choices; `Err` with the first
    /// symbolic error it then has (a later statement that no longer holds).
    pub(crate) fn lower(
        &self,
        p: &Program,
        initial: &Arc<World>,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> Result<TaskIr, String> {
        let mut lw = Lowerer::new(p, self.map);
        let ir = lw.task_with_choices(self.task, initial.clone(), forced);
        self.first_error(&lw).map(|()| ir)
    }

    /// The steps from statement `i` on, lowered from the world before step `i` alone
    /// (the steps before are those of `task` as it stands), when the task is made of
    /// top-level skill calls, one step each; `None` otherwise.
    fn lower_tail(
        &self,
        p: &Program,
        task: &TaskIr,
        i: usize,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> Option<Result<Vec<Step>, String>> {
        if task.steps.len() != self.task.body.len() {
            return None;
        }
        let mut lw = Lowerer::new(p, self.map);
        let steps = lw.task_tail_with_choices(self.task, i, task.steps[i].pre.clone(), forced)?;
        Some(self.first_error(&lw).map(|()| steps))
    }

    /// The first symbolic error a lowering met (a later statement that no longer holds).
    fn first_error(&self, lw: &Lowerer) -> Result<(), String> {
        match lw.diags.iter().find(|d| d.is_error()) {
            Some(d) => Err(format!(
                "then line {} fails: {}",
                d.primary_span().map_or(0, |s| self.map.line_col(s).line),
                d.message
            )),
            None => Ok(()),
        }
    }
}

thread_local! {
    /// Set by [`eagerly`]: every task is lowered again eagerly.
    static EAGER_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with every `any` choice lowered again eagerly (the rest of the task at once),
/// as before the lazy lowering again ([`Relowering`]): what the tests compare the lazy one
/// with. Verification on this thread only.
pub fn eagerly<R>(f: impl FnOnce() -> R) -> R {
    let was = EAGER_ONLY.replace(true);
    let r = f();
    EAGER_ONLY.set(was);
    r
}

/// The goal regions' prioritisation, for `any` choices: what worked and what failed so far.
/// A candidate's priority rises with each success of an object of its kind from the
/// place it stands on (the object itself, or a neighbour on the same shelf or tray) and
/// falls with each failure of the object itself; outcomes at the same `any` argument (a
/// loop's earlier iterations) count twice as much as outcomes elsewhere.
///
/// The outcomes are kept as counts (a success by its object's kind and support, with and
/// without its `any` argument; a failure by its object, the same), so that a candidate's
/// score is four look-ups, not a pass over every outcome so far: a task of N `any`
/// statements would otherwise cost O(N²) in scoring.
#[derive(Clone, Debug, Default)]
pub struct Priorities {
    worked: HashMap<(KindId, Option<ObjectId>), i64>,
    worked_at: HashMap<(Span, KindId, Option<ObjectId>), i64>,
    failed: HashMap<ObjectId, i64>,
    failed_at: HashMap<(Span, ObjectId), i64>,
}

impl Priorities {
    /// Records whether the step's choices worked.
    fn record(&mut self, p: &Program, step: &Step, success: bool) {
        for c in &step.choices {
            let site = c.site.span;
            if success {
                let kind = p.objects[c.object].kind;
                let sup = support(p, &step.pre, c.object);
                *self.worked.entry((kind, sup)).or_default() += 1;
                *self.worked_at.entry((site, kind, sup)).or_default() += 1;
            } else {
                *self.failed.entry(c.object).or_default() += 1;
                *self.failed_at.entry((site, c.object)).or_default() += 1;
            }
        }
    }

    /// Nothing recorded yet.
    fn is_empty(&self) -> bool {
        self.worked.is_empty() && self.failed.is_empty()
    }

    /// Each success of the kind from the same support counts 1, and 2 at the same `any`
    /// argument; each failure of the object itself −1, and −2 at the same argument.
    fn score(&self, p: &Program, w: &World, site: Span, o: ObjectId) -> i64 {
        let kind = p.objects[o].kind;
        let sup = support(p, w, o);
        let count = |n: Option<&i64>| n.copied().unwrap_or(0);
        count(self.worked.get(&(kind, sup))) + count(self.worked_at.get(&(site, kind, sup)))
            - count(self.failed.get(&o))
            - count(self.failed_at.get(&(site, o)))
    }

    /// A choice's candidates, highest priority first (ties in declaration order).
    pub fn order(&self, p: &Program, w: &World, c: &Choice) -> Vec<ObjectId> {
        let mut v: Vec<(i64, ObjectId)> = c
            .candidates
            .iter()
            .map(|&o| (-self.score(p, w, c.site.span, o), o))
            .collect();
        v.sort_by_key(|x| x.0);
        v.into_iter().map(|x| x.1).collect()
    }
}

/// What an object stands on in `w`: a slot's owner, the object under it, a region's
/// parent object; `None` when held or standing in the cell.
fn support(p: &Program, w: &World, o: ObjectId) -> Option<ObjectId> {
    let of_parent = |parent: Parent| match parent {
        Parent::World => None,
        Parent::Object(x) => Some(x),
        Parent::Slot(s) => Some(p.slots[s].owner),
    };
    match w.loc.get(o)? {
        Loc::Slot(s) => Some(p.slots[*s].owner),
        Loc::On(x) => Some(*x),
        Loc::Region(r) => of_parent(p.regions[*r].parent),
        Loc::Fixed => of_parent(p.objects[o].parent),
        Loc::Held | Loc::Handed(_) | Loc::Absent => None,
    }
}

/// One combination of choices that was tried for a step and did not work.
struct Attempt {
    /// The objects forced, in the order of the step's choices (all of them, or the
    /// leading ones when lowering already failed).
    objects: Vec<ObjectId>,
    /// The motion the step failed at; `None` when lowering failed.
    progress: Option<usize>,
    failure: Failure,
}

type Forced = Vec<(ChoiceSite, ObjectId)>;

/// A step with `any` choices that verified, with what it takes to try its next
/// combination when a later step cannot be executed after it: the verifier's state and
/// the forced choices before the step, and the combinations tried.
struct ChoicePoint {
    i: usize,
    start: Snapshot,
    /// How many forced choices there were before the step: the forced choices are a
    /// stack, each `any` step's after those of the steps before it (a step's choices
    /// replace only its own), so going back to the step truncates them to this.
    forced: usize,
    attempts: Vec<Attempt>,
}

impl TaskVerifier<'_> {
    /// Verifies the steps of `task` in order. With a `lowering`, a step whose `any`
    /// choices cannot be executed is tried with other candidates (see the module
    /// documentation), and when a later step cannot be executed after an `any` step, the
    /// latest such step is tried with its next combination and verification goes on from
    /// it (at most [`MAX_BACKTRACKS`] times); `task.steps` then holds the lowering with the
    /// choices that worked. When nothing works, the error is the first one met, with the
    /// task as it was lowered then.
    ///
    /// A task of plain skill calls ([`Lowerer::plain_body`]) is lowered again lazily
    /// ([`Relowering`]): another choice lowers its own statement, and each later one is
    /// lowered when verification reaches it. When such a later statement then fails
    /// symbolically, verification starts over with the eager lowering (each choice
    /// lowering the whole rest of the task at once, which rejects a choice a later
    /// statement fails after), so that lowering lazily never changes the outcome there.
    pub(crate) fn steps(
        &mut self,
        task: &mut TaskIr,
        lowering: Option<&Lowering>,
    ) -> Result<(), Diagnostic> {
        let p = self.p;
        let lazy = lowering.filter(|l| {
            !EAGER_ONLY.get()
                && task.steps.iter().any(|s| !s.choices.is_empty())
                && task.steps.len() == l.task.body.len()
                && Lowerer::plain_body(p, l.task)
        });
        let Some(l) = lazy else {
            let mut rl = lowering.map(|l| Relowering::eager(p, l));
            return self.steps_with(task, rl.as_mut()).map_err(Stop::diagnostic);
        };
        let start = (
            self.save(),
            self.last_grasp.clone(),
            self.priorities.clone(),
            task.steps.clone(),
        );
        let mut rl = Relowering::lazy(p, l);
        match self.steps_with(task, Some(&mut rl)) {
            Ok(()) => Ok(()),
            Err(Stop::Failed(d)) => Err(d),
            Err(Stop::Eager(_)) => {
                let (snap, grasp, priorities, steps) = start;
                self.q = snap.q;
                self.scene = snap.scene;
                self.held = snap.held;
                self.last_grasp = grasp;
                self.priorities = priorities;
                task.steps = steps;
                let mut rl = Relowering::eager(p, l);
                self.steps_with(task, Some(&mut rl))
                    .map_err(Stop::diagnostic)
            }
        }
    }

    /// The loop of [`TaskVerifier::steps`], lowering again as `rl` says.
    fn steps_with(
        &mut self,
        task: &mut TaskIr,
        mut rl: Option<&mut Relowering>,
    ) -> Result<(), Stop> {
        let mut forced = Forced::new();
        let mut points: Vec<ChoicePoint> = Vec::new();
        let mut first: Option<(Diagnostic, Vec<Step>, Option<Pending>)> = None;
        let mut backtracks = 0;
        let mut replans = crate::achieve::Replans::default();
        let mut i = 0;
        while i < task.steps.len() {
            if let Some(r) = rl.as_deref_mut() {
                r.lower_pending(task, i)?;
                self.achieve_enter(task, i, &mut replans);
            }
            let result = match rl.as_deref_mut() {
                Some(r) if !task.steps[i].choices.is_empty() => self
                    .choose(task, i, r, &mut forced)
                    .map(|cp| points.push(cp)),
                _ => self
                    .memo_step(&mut task.steps[i])
                    .map_err(|sf| self.failure_diagnostic(&task.steps[i], sf.failure)),
            };
            let Err(d) = result else {
                i += 1;
                continue;
            };
            let Some(r) = rl.as_deref_mut() else {
                return Err(Stop::Failed(d));
            };
            // A planned step that cannot be executed: plan the goal again without it.
            if task.steps[i].achieve.is_some() {
                i = self
                    .replan(task, i, r.l, &forced, &mut replans, d)
                    .map_err(Stop::Failed)?;
                continue;
            }
            // No earlier choice to go back to: this is the error.
            if first.is_none() && points.is_empty() {
                r.complete(task)?;
                return Err(Stop::Failed(d));
            }
            let (first_d, first_steps, first_pending) =
                first.get_or_insert_with(|| (d.clone(), task.steps.clone(), r.pending()));
            match self.backtrack(task, r, &mut forced, &mut points, &mut backtracks, &d) {
                Some(next) => i = next,
                None => {
                    task.steps = std::mem::take(first_steps);
                    r.set_pending(first_pending.take());
                    r.complete(task)?;
                    return Err(Stop::Failed(first_d.clone().with_note(format!(
                        "other `any` choices of the steps before were tried too \
                         ({backtracks} time{}): none lets this step be executed",
                        if backtracks == 1 { "" } else { "s" }
                    ))));
                }
            }
        }
        Ok(())
    }

    /// After the failure `d` of a later step: the latest `any` step before it that has a
    /// combination left is verified with it (the task lowered again from there), and the
    /// index of the step after it is returned; `None` when no step has one left or the
    /// budget is spent.
    fn backtrack(
        &mut self,
        task: &mut TaskIr,
        rl: &mut Relowering,
        forced: &mut Forced,
        points: &mut Vec<ChoicePoint>,
        backtracks: &mut usize,
        d: &Diagnostic,
    ) -> Option<usize> {
        let line = d.primary_span().map_or(0, |s| rl.l.map.line_col(s).line);
        while let Some(mut cp) = points.pop() {
            if *backtracks >= MAX_BACKTRACKS {
                return None;
            }
            *backtracks += 1;
            self.restore(&cp.start);
            forced.truncate(cp.forced);
            let step = &task.steps[cp.i];
            cp.attempts.push(Attempt {
                objects: chosen(step),
                progress: Some(step.motions.len()),
                failure: Failure::new(
                    codes::NO_EXECUTABLE_CANDIDATE,
                    format!("then line {line} cannot be executed: {}", d.message),
                    None,
                ),
            });
            let tried = std::mem::take(&mut cp.attempts);
            if let Ok(attempts) = self.choose_from(task, cp.i, rl, forced, &cp.start, tried, false)
            {
                cp.attempts = attempts;
                let next = cp.i + 1;
                points.push(cp);
                return Some(next);
            }
        }
        None
    }

    /// Verifies step `i`, which has `any` choices, trying candidates in the order of
    /// their priority until one works.
    fn choose(
        &mut self,
        task: &mut TaskIr,
        i: usize,
        rl: &mut Relowering,
        forced: &mut Forced,
    ) -> Result<ChoicePoint, Diagnostic> {
        let start = self.save();
        let before = forced.len();
        self.prefer(task, i, rl, forced);
        let attempts = self.choose_from(task, i, rl, forced, &start, Vec::new(), true)?;
        Ok(ChoicePoint {
            i,
            start,
            forced: before,
            attempts,
        })
    }

    /// The search of [`TaskVerifier::choose`] from `attempts` (the combinations tried
    /// already), with the step's current lowering tried first when `try_current`. Returns
    /// the combinations that failed before the one that worked.
    #[allow(clippy::too_many_arguments)]
    fn choose_from(
        &mut self,
        task: &mut TaskIr,
        i: usize,
        rl: &mut Relowering,
        forced: &mut Forced,
        start: &Snapshot,
        mut attempts: Vec<Attempt>,
        mut try_current: bool,
    ) -> Result<Vec<Attempt>, Diagnostic> {
        loop {
            if try_current {
                let objects = chosen(&task.steps[i]);
                match self.step(&mut task.steps[i]) {
                    Ok(()) => {
                        self.priorities.record(self.p, &task.steps[i], true);
                        task.steps[i].rejected = attempts
                            .iter()
                            .map(|a| RejectedChoice {
                                objects: a.objects.clone(),
                                reason: a.failure.message.clone(),
                            })
                            .collect();
                        return Ok(attempts);
                    }
                    Err(sf) => {
                        self.priorities.record(self.p, &task.steps[i], false);
                        self.restore(start);
                        attempts.push(Attempt {
                            objects,
                            progress: Some(sf.motion),
                            failure: sf.failure,
                        });
                    }
                }
            }
            try_current = true;
            // The next combination that lowers without errors.
            loop {
                let next = (attempts.len() < MAX_CHOICE_TRIES)
                    .then(|| self.next_choice(&task.steps[i], &attempts, forced))
                    .flatten();
                let Some((next, prefix)) = next else {
                    return Err(self.no_candidate(task, i, rl, forced, attempts));
                };
                match rl.relower(task, i, &next) {
                    Ok(()) => {
                        *forced = next;
                        break;
                    }
                    Err(reason) => attempts.push(Attempt {
                        objects: prefix,
                        progress: None,
                        failure: Failure::new(codes::NO_EXECUTABLE_CANDIDATE, reason, None),
                    }),
                }
            }
        }
    }

    /// Before step `i` is first tried: when the priorities put another candidate before
    /// lowering's first one, lower again with that one.
    fn prefer(&mut self, task: &mut TaskIr, i: usize, rl: &mut Relowering, forced: &mut Forced) {
        if self.priorities.is_empty() {
            return;
        }
        for k in 0..task.steps[i].choices.len() {
            let step = &task.steps[i];
            let c = &step.choices[k];
            let Some(&best) = self.priorities.order(self.p, &step.pre, c).first() else {
                continue;
            };
            if best == c.object {
                continue;
            }
            let objects = chosen(step);
            let next = forcing(forced, step, &objects[..k], best);
            if rl.relower(task, i, &next).is_ok() {
                *forced = next;
            }
        }
    }

    /// The next combination of choices for `step` not tried yet, varying the last choice
    /// first: the forced choices to lower with, and the objects it forces for this step.
    fn next_choice(
        &self,
        step: &Step,
        attempts: &[Attempt],
        forced: &Forced,
    ) -> Option<(Forced, Vec<ObjectId>)> {
        let current = chosen(step);
        for k in (0..step.choices.len()).rev() {
            for cand in self.priorities.order(self.p, &step.pre, &step.choices[k]) {
                let mut prefix = current[..k].to_vec();
                prefix.push(cand);
                if attempts.iter().any(|a| a.objects.starts_with(&prefix)) {
                    continue;
                }
                let next = forcing(forced, step, &current[..k], cand);
                return Some((next, prefix));
            }
        }
        None
    }

    /// The diagnostic when no combination of choices works for step `i`: the nearest
    /// misses first (those that got farthest through the step). The step is left as the
    /// nearest miss lowered it, so that what `robotc ir` and the scene view show is what
    /// the message says first.
    fn no_candidate(
        &mut self,
        task: &mut TaskIr,
        i: usize,
        rl: &mut Relowering,
        forced: &Forced,
        attempts: Vec<Attempt>,
    ) -> Diagnostic {
        let p = self.p;
        let mut order: Vec<usize> = (0..attempts.len()).collect();
        order.sort_by_key(|&a| std::cmp::Reverse(attempts[a].progress.map_or(0, |m| m + 1)));
        if let Some(&best) = order.first() {
            if attempts[best].progress.is_some() && best + 1 != attempts.len() {
                let step = &task.steps[i];
                let sites: Vec<ChoiceSite> = step.choices.iter().map(|c| c.site).collect();
                let mut next: Forced = forced
                    .iter()
                    .filter(|(s, _)| !sites.contains(s))
                    .cloned()
                    .collect();
                next.extend(
                    sites
                        .into_iter()
                        .zip(attempts[best].objects.iter().copied()),
                );
                if rl.relower(task, i, &next).is_ok() {
                    let _ = self.step(&mut task.steps[i]);
                }
            }
        }
        let step = &task.steps[i];
        let kind = &p.kinds[step.choices[0].kind].name;
        let who = |a: &Attempt| {
            a.objects
                .iter()
                .map(|o| p.objects[*o].name.as_str())
                .collect::<Vec<_>>()
                .join(" and ")
        };
        let robot = &self.robot_name;
        let tried: Vec<String> = attempts.iter().map(who).collect();
        // Candidates that fail the same way (the region is out of reach for every one)
        // are said once.
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for &a in &order {
            let name = who(&attempts[a]);
            let same = attempts[a].failure.message.replace(&name, "\u{0}");
            match groups.iter_mut().find(|g| g.0 == same) {
                Some(g) => g.1.push(a),
                None => groups.push((same, vec![a])),
            }
        }
        let all_geometric = attempts.iter().all(|a| a.progress.is_some());
        if let ([(_, members)], true) = (groups.as_slice(), all_geometric) {
            // Not a matter of the choice: the failure itself, once.
            let f = attempts[members[0]].failure.clone();
            return self.failure_diagnostic(step, f).with_note(format!(
                "every {kind} fails so; tried in this order: {}",
                tried.join(", ")
            ));
        }
        let mut parts = Vec::new();
        for (_, members) in groups.iter().take(3) {
            let first = &attempts[members[0]];
            let reason = without_robot(&first.failure.message, robot);
            let name = who(first);
            parts.push(if members.len() == 1 && reason.starts_with(&name) {
                reason
            } else {
                let names: Vec<String> = members.iter().map(|&m| who(&attempts[m])).collect();
                format!("{}: {reason}", names.join(", "))
            });
        }
        let mut message = format!(
            "no {kind} can be used for `{}` by {robot}: {}",
            statement_text(p, step),
            parts.join("; ")
        );
        let more: usize = groups.iter().skip(3).map(|g| g.1.len()).sum();
        if more > 0 {
            message.push_str(&format!(" (and {more} more)"));
        }
        let mut d = Diagnostic::error(codes::NO_EXECUTABLE_CANDIDATE, message, step.span)
            .with_primary_message(format!("no {kind} here can be executed by {robot}"));
        d = d.with_note(format!("tried in this order: {}", tried.join(", ")));
        if attempts.len() >= MAX_CHOICE_TRIES {
            d = d.with_note(format!(
                "the first {MAX_CHOICE_TRIES} combinations were tried, not all"
            ));
        }
        let best = order.first().map(|&a| &attempts[a]);
        if let Some(b) = best {
            for n in &b.failure.notes {
                d = d.with_note(format!("{}: {n}", who(b)));
            }
        }
        let help = match best.and_then(|b| b.failure.help.as_ref().map(|h| (b, h))) {
            Some((b, h)) => format!("{} comes nearest: {h}", who(b)),
            None => format!("move a {kind} within reach of {robot}, or clear its way"),
        };
        d.with_help(help)
    }
}

/// The objects chosen for a step, one per `any` argument.
fn chosen(step: &Step) -> Vec<ObjectId> {
    step.choices.iter().map(|c| c.object).collect()
}

/// `forced` without the choices of `step`, plus `step`'s first choices as `keep` and the
/// next one as `cand` (the later ones are left to lowering).
fn forcing(forced: &Forced, step: &Step, keep: &[ObjectId], cand: ObjectId) -> Forced {
    let mut next: Forced = forced
        .iter()
        .filter(|(s, _)| !step.choices.iter().any(|c| c.site == *s))
        .cloned()
        .collect();
    for (c, o) in step.choices.iter().zip(keep) {
        next.push((c.site, *o));
    }
    next.push((step.choices[keep.len()].site, cand));
    next
}

/// How verification lowers a task again after another `any` choice at step `i`.
///
/// Eager: the steps from `i` on are lowered again at once (the whole task when it is not
/// made of plain skill calls), and a choice after which a later statement fails
/// symbolically is rejected then. Lazy (a task of plain skill calls, one step each):
/// only statement `i` is lowered again, from the world before it; the statements after
/// it are [`Pending`] and each is lowered when verification reaches it, from the world
/// after the step before it, with the same forced choices: the steps the eager lowering
/// makes, one at a time, so that a task of N `any` statements costs N lowerings of one
/// statement instead of N lowerings of the rest of the task.
pub(crate) struct Relowering<'a> {
    pub(crate) l: &'a Lowering<'a>,
    p: &'a Program,
    lazy: Option<Lazy<'a>>,
}

/// The lazy state: one lowerer for the task's statements (its name index and motion
/// lists built once), and the statements not lowered again yet.
struct Lazy<'a> {
    lw: Option<Lowerer<'a>>,
    pending: Option<Pending>,
}

/// The statements from `from` on hold steps of an earlier lowering: they are lowered
/// again, with `forced` (the forced choices of those statements, from the lowering again
/// that left them pending), before verification uses them.
#[derive(Clone)]
struct Pending {
    from: usize,
    forced: Forced,
}

/// Why [`TaskVerifier::steps_with`] stopped: a step's error, or a lazily lowered
/// statement that failed symbolically (or made other steps), after which the task is
/// verified again with the eager lowering.
enum Stop {
    Failed(Diagnostic),
    Eager(Diagnostic),
}

impl Stop {
    fn diagnostic(self) -> Diagnostic {
        match self {
            Stop::Failed(d) | Stop::Eager(d) => d,
        }
    }
}

impl<'a> Relowering<'a> {
    fn eager(p: &'a Program, l: &'a Lowering<'a>) -> Self {
        Relowering { l, p, lazy: None }
    }

    fn lazy(p: &'a Program, l: &'a Lowering<'a>) -> Self {
        Relowering {
            l,
            p,
            lazy: Some(Lazy {
                lw: None,
                pending: None,
            }),
        }
    }

    fn pending(&self) -> Option<Pending> {
        self.lazy.as_ref().and_then(|z| z.pending.clone())
    }

    fn set_pending(&mut self, pending: Option<Pending>) {
        if let Some(z) = self.lazy.as_mut() {
            z.pending = pending;
        }
    }

    /// Lowers `task` again with `forced` and takes the new steps from `i` on (the steps
    /// before are the same and keep their solutions); `Err` when the lowering has errors.
    /// A task of plain skill calls is lowered from step `i` on only, from the world before
    /// it: the statements before lower as they did (their choices are forced as they
    /// were), so that is the same tail, at the cost of the tail alone; lazily, step `i`
    /// alone and the rest when verification reaches it.
    fn relower(
        &mut self,
        task: &mut TaskIr,
        i: usize,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> Result<(), String> {
        let l = self.l;
        if let Some(z) = self.lazy.as_mut() {
            let span = task.steps[i].span;
            let here: Forced = forced
                .iter()
                .filter(|(s, _)| within(s.span, span))
                .copied()
                .collect();
            let mut steps = z.lower(self.p, l, i..i + 1, task.steps[i].pre.clone(), &here)?;
            let Some(step) = steps
                .pop()
                .filter(|s| steps.is_empty() && same_call(s, &task.steps[i]))
            else {
                return Err(OTHER_STEPS.into());
            };
            task.steps[i] = step;
            z.pending = (i + 1 < task.steps.len()).then(|| Pending {
                from: i + 1,
                forced: forced
                    .iter()
                    .filter(|(s, _)| s.span.file == span.file && s.span.start >= span.end)
                    .copied()
                    .collect(),
            });
            return Ok(());
        }
        relower_eager(l, self.p, task, i, forced)
    }

    /// Before verification uses step `i`: the pending statements up to it lowered
    /// again. A symbolic failure (or a statement making other steps than one) stops the
    /// lazy verification: see [`TaskVerifier::steps`].
    fn lower_pending(&mut self, task: &mut TaskIr, i: usize) -> Result<(), Stop> {
        let l = self.l;
        let Some(z) = self.lazy.as_mut() else {
            return Ok(());
        };
        while let Some(pd) = z.pending.take_if(|pd| pd.from <= i) {
            let j = pd.from;
            let span = task.steps[j].span;
            let here: Forced = pd
                .forced
                .iter()
                .filter(|(s, _)| within(s.span, span))
                .copied()
                .collect();
            let world = task.steps[j - 1].post.clone();
            let mut steps = z
                .lower(self.p, l, j..j + 1, world, &here)
                .map_err(|_| z.error())?;
            let Some(step) = steps.pop().filter(|_| steps.is_empty()) else {
                return Err(Stop::Eager(Diagnostic::error(
                    codes::NO_EXECUTABLE_CANDIDATE,
                    OTHER_STEPS,
                    span,
                )));
            };
            task.steps[j] = step;
            z.pending = (j + 1 < task.steps.len()).then(|| Pending { from: j + 1, ..pd });
        }
        Ok(())
    }

    /// The pending statements lowered again all at once, when verification stops: the
    /// task as it was lowered then, as the eager lowering leaves it.
    fn complete(&mut self, task: &mut TaskIr) -> Result<(), Stop> {
        let l = self.l;
        let Some(z) = self.lazy.as_mut() else {
            return Ok(());
        };
        let Some(pd) = z.pending.take() else {
            return Ok(());
        };
        let n = task.steps.len();
        let world = task.steps[pd.from - 1].post.clone();
        let steps = z
            .lower(self.p, l, pd.from..n, world, &pd.forced)
            .map_err(|_| z.error())?;
        if steps.len() != n - pd.from {
            return Err(Stop::Eager(Diagnostic::error(
                codes::NO_EXECUTABLE_CANDIDATE,
                OTHER_STEPS,
                task.steps[pd.from].span,
            )));
        }
        task.steps.truncate(pd.from);
        task.steps.extend(steps);
        Ok(())
    }
}

impl<'a> Lazy<'a> {
    /// The steps of the statements `range` lowered from `world`; `Err` with the first
    /// symbolic error they have.
    fn lower(
        &mut self,
        p: &'a Program,
        l: &Lowering<'a>,
        range: std::ops::Range<usize>,
        world: Arc<World>,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> Result<Vec<Step>, String> {
        let lw = self.lw.get_or_insert_with(|| Lowerer::new(p, l.map));
        lw.diags.clear();
        let steps = lw.task_statements_with_choices(l.task, range, world, forced);
        l.first_error(lw).map(|()| steps)
    }

    /// The first symbolic error of the last lowering, as the verification's stop.
    fn error(&self) -> Stop {
        let d = self
            .lw
            .as_ref()
            .and_then(|lw| lw.diags.iter().find(|d| d.is_error()));
        Stop::Eager(d.cloned().unwrap_or_else(|| {
            Diagnostic::error(codes::NO_EXECUTABLE_CANDIDATE, OTHER_STEPS, None)
        }))
    }
}

const OTHER_STEPS: &str = "the task then lowers to other steps";

/// Whether `inner` lies within `outer` (an `any` argument within its statement).
fn within(inner: Span, outer: Span) -> bool {
    inner.file == outer.file && outer.start <= inner.start && inner.end <= outer.end
}

/// Whether a step lowered again is the same call as the one it replaces: the same
/// statement with the same `any` sites.
fn same_call(new: &Step, old: &Step) -> bool {
    new.span == old.span
        && new.choices.len() == old.choices.len()
        && new
            .choices
            .iter()
            .zip(&old.choices)
            .all(|(a, b)| a.site == b.site)
}

/// [`Relowering::relower`] eagerly: the steps from `i` on lowered again at once.
fn relower_eager(
    l: &Lowering,
    p: &Program,
    task: &mut TaskIr,
    i: usize,
    forced: &[(ChoiceSite, ObjectId)],
) -> Result<(), String> {
    if let Some(tail) = l.lower_tail(p, task, i, forced) {
        let tail = tail?;
        if !tail.first().is_some_and(|s| same_call(s, &task.steps[i])) {
            return Err(OTHER_STEPS.into());
        }
        task.steps.truncate(i);
        task.steps.extend(tail);
        return Ok(());
    }
    let new = l.lower(p, &task.initial, forced)?;
    if !new
        .steps
        .get(i)
        .is_some_and(|s| same_call(s, &task.steps[i]))
    {
        return Err(OTHER_STEPS.into());
    }
    task.steps.truncate(i);
    task.steps.extend(new.steps.into_iter().skip(i));
    Ok(())
}

/// A step's call as the user wrote it, with `any KIND` for its choices:
/// `move any cylinder to goal`.
fn statement_text(p: &Program, step: &Step) -> String {
    let mut out = step.skill.to_string();
    let Some(skill) = p.skill_named(&step.skill).map(|s| &p.skills[s]) else {
        return out;
    };
    for (k, prm) in skill.params.iter().enumerate() {
        if let Some(l) = &prm.label {
            out.push(' ');
            out.push_str(l);
        }
        out.push(' ');
        match step.choices.iter().find(|c| c.param == prm.name) {
            Some(c) => out.push_str(&format!("any {}", p.kinds[c.kind].name)),
            None => match step.args.get(k) {
                Some(v) => out.push_str(&robotc_sema::print::value(p, v)),
                None => out.push('_'),
            },
        }
    }
    out
}
