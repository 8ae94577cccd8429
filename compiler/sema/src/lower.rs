//! Lowering tasks to the action IR, with symbolic verification on the way: every call's
//! `requires` is evaluated against the world the previous statements left, its `ensures`
//! produce the next world, and a failure is reported at the user's statement.

use crate::conditions::{apply, eval, eval_pred, explain, fix_hint, show_cond, subst};
use crate::ir::*;
use crate::model::*;
use crate::resolve::PREPOSITIONS;
use crate::values::{expr, word, Values};
use crate::world::Loc;
use crate::world::World;
use robotc_diagnostics::{did_you_mean, registry as codes, Diagnostic, SourceMap, Span};
use robotc_syntax::ast::{self, Arg, ExprKind, Ident};
use robotc_units::Dimension;
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

mod achieve;
mod branch;
pub use achieve::{AchieveProblem, Exclusion, GoalLit, MAX_STATES};
pub(crate) use branch::Live;
pub use branch::MAX_PATHS;

/// How deep skills and tasks may call each other before it counts as recursion.
const MAX_CALL_DEPTH: usize = 32;

pub struct Lowerer<'a> {
    pub p: &'a Program,
    pub map: &'a SourceMap,
    pub diags: Vec<Diagnostic>,
    /// The tasks and skills being expanded, outermost first.
    stack: Vec<Cow<'a, str>>,
    /// Each skill's name as motion nodes carry it (shared, so a node does not allocate).
    skill_names: Vec<Name>,
    /// Each object's default grasp (its first, or `top`).
    default_grasps: Vec<Name>,
    /// The motion list of every skill call made so far, by [`motion_key`] (skill and
    /// arguments, which are all a call's motions depend on): a repeated call shares it
    /// and does not expand its motions again.
    motion_lists: HashMap<Box<[u64]>, Motions, foldhash::fast::FixedState>,
    /// The key of the call being lowered, and the nodes of a call not seen before.
    key_buf: Vec<u64>,
    motion_buf: Vec<MotionNode>,
    /// Argument lists of nested skill calls, reused so expanding a call does not allocate.
    value_pool: Vec<Vec<Value>>,
    /// The argument buffers of [`Lowerer::call`], reused from call to call. These buffers
    /// and `key_buf`, `motion_buf` and `value_pool` are measured: plain local vectors cost
    /// 6 % more instructions on the 100 000-line `check` benchmark (docs/performance.md).
    vals_buf: Vec<(ArgVal, Span)>,
    args_buf: Vec<Option<Value>>,
    /// Set once a statement of the task could not be run at all (an unknown skill, a skill
    /// whose signature is broken): the world after it is unknown, so conditions that fail
    /// later are not reported; they would be echoes of that one error.
    pub(crate) world_unknown: bool,
    /// Declared goals found wrong by [`Lowerer::check_goals`]: reported there, once, and
    /// not again at each `achieve` of them.
    bad_goals: std::collections::HashSet<String>,
    /// The failure reactions of the skills of the step being lowered.
    reactions: Vec<Reaction>,
    /// `any` choices forced by the caller ([`Lowerer::task_with_choices`]).
    pub(crate) forced: Vec<(ChoiceSite, ObjectId)>,
    /// Planned steps an `achieve` must not take (geometric verification could not execute
    /// them): [`Lowerer::task_excluding`].
    excluded: Vec<Exclusion>,
    /// How many choices each `any` argument has made in the task being lowered.
    pub(crate) occurrences: HashMap<Span, u32>,
    /// Name lookups of every call, by hash instead of a scan of the program's lists (the
    /// first declaration wins, as in [`Program::object_named`] and its siblings).
    index: NameIndex<'a>,
    /// Names of bindings (`as p`) whose call failed: their uses are not reported again.
    pub(crate) unbound: Vec<String>,
    /// States the `achieve` searches of this lowering made, all together.
    pub states_made: usize,
    /// When `Some`, the most states all `achieve` searches of this lowering may make
    /// together (geometric replanning shares one bound across its lowerings).
    pub states_allowance: Option<usize>,
    /// When `Some`, each `achieve` lowered records its symbolic problem here
    /// ([`crate::pddl`]: `robotc plan`).
    pub achieve_log: Option<Vec<achieve::AchieveProblem>>,
    /// The input readings the statement being lowered runs under (its path), and the
    /// task's branches they name (see [`TaskIr::branches`]).
    guard: Vec<Test>,
    pub(crate) branches: Vec<Branch>,
    /// Every name bound so far in the task (`let p = …`, `… as p`) and where: a use of
    /// one after its block ended is E1221, not an unknown object.
    pub(crate) bound: Vec<(String, Span)>,
    /// The names bound by `let` (whose choice is recorded on the steps that use them),
    /// and each use of one by a step: `bind.rs` records the choice there.
    pub(crate) let_names: Vec<String>,
    pub(crate) let_uses: Vec<crate::bind::LetUse>,
    /// Loop variables whose value in the iteration being lowered is a `let` binding's.
    pub(crate) let_alias: Vec<(String, String)>,
    /// How many more times the statements after a binding may be lowered again with
    /// another candidate in this task (`bind.rs`).
    pub(crate) rebind_budget: u32,
}

/// The program's objects, slots, skills and tasks by name.
struct NameIndex<'a> {
    objects: NameMap<&'a str, ObjectId>,
    /// Each object's slots.
    slots: Vec<NameMap<&'a str, SlotId>>,
    skills: NameMap<&'a str, SkillId>,
    tasks: NameMap<&'a str, TaskId>,
}

type NameMap<K, V> = HashMap<K, V, foldhash::fast::FixedState>;

impl<'a> NameIndex<'a> {
    fn new(p: &'a Program) -> Self {
        fn build<K: std::hash::Hash + Eq, V>(it: impl Iterator<Item = (K, V)>) -> NameMap<K, V> {
            let mut m = NameMap::default();
            for (k, v) in it {
                m.entry(k).or_insert(v);
            }
            m
        }
        let mut slots: Vec<NameMap<&str, SlotId>> = Vec::new();
        slots.resize_with(p.objects.len(), NameMap::default);
        for (i, s) in p.slots.iter().enumerate() {
            if let Some(m) = slots.get_mut(s.owner) {
                m.entry(s.name.as_str()).or_insert(i);
            }
        }
        NameIndex {
            objects: build(
                p.objects
                    .iter()
                    .enumerate()
                    .map(|(i, o)| (o.name.as_str(), i)),
            ),
            slots,
            skills: build(
                p.skills
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (s.name.as_str(), i)),
            ),
            tasks: build(
                p.tasks
                    .iter()
                    .enumerate()
                    .map(|(i, t)| (t.name.as_str(), i)),
            ),
        }
    }

    fn object(&self, name: &str) -> Option<ObjectId> {
        self.objects.get(name).copied()
    }
}

/// The key of a skill call's motion list: the skill and each argument's value, bit for
/// bit (a quantity's dimension and the bits of its SI value).
fn motion_key(sid: SkillId, args: &[Value], key: &mut Vec<u64>) {
    key.clear();
    key.push(sid as u64);
    for a in args {
        let (tag, payload) = match a {
            Value::Object(o) => (0, *o as u64),
            Value::Slot(s) => (1, *s as u64),
            Value::Region(r) => (2, *r as u64),
            Value::Quantity(x, d) => (3 + *d as u64, x.to_bits()),
        };
        key.push(tag);
        key.push(payload);
    }
}

/// An argument before type checking.
#[derive(Clone, Debug)]
enum ArgVal {
    Value(Value),
    Any(KindId),
}

pub(crate) type Scope = HashMap<String, Value>;

impl<'a> Lowerer<'a> {
    pub fn new(p: &'a Program, map: &'a SourceMap) -> Self {
        Lowerer {
            p,
            map,
            diags: Vec::new(),
            stack: Vec::new(),
            skill_names: p
                .skills
                .iter()
                .map(|s| Name::from(s.name.as_str()))
                .collect(),
            default_grasps: p
                .objects
                .iter()
                .map(|o| Name::from(o.props.grasps.first().map_or("top", |g| g.name.as_str())))
                .collect(),
            motion_lists: HashMap::default(),
            key_buf: Vec::new(),
            motion_buf: Vec::new(),
            value_pool: Vec::new(),
            vals_buf: Vec::new(),
            args_buf: Vec::new(),
            world_unknown: false,
            bad_goals: Default::default(),
            reactions: Vec::new(),
            index: NameIndex::new(p),
            forced: Vec::new(),
            excluded: Vec::new(),
            occurrences: HashMap::new(),
            unbound: Vec::new(),
            achieve_log: None,
            states_made: 0,
            states_allowance: None,
            guard: Vec::new(),
            branches: Vec::new(),
            bound: Vec::new(),
            let_names: Vec::new(),
            let_uses: Vec::new(),
            let_alias: Vec::new(),
            rebind_budget: crate::bind::REBIND_BUDGET,
        }
    }

    pub fn task(&mut self, t: &Task) -> TaskIr {
        self.task_from(t, Arc::new(World::initial(self.p)))
    }

    /// Lowers a task starting from `initial` instead of the cell's declared state (the REPL
    /// lowers each new command from the world the queue leaves).
    pub fn task_from(&mut self, t: &Task, initial: Arc<World>) -> TaskIr {
        self.task_with_choices(t, initial, &[])
    }

    /// Lowers a task from `initial` with some `any` choices forced: at each site in
    /// `forced` the given object is chosen instead of the first candidate (geometric
    /// verification does this when the first candidate cannot be executed, so that every
    /// later step follows from the choice). A forced object that is not a candidate at its
    /// site is ignored.
    pub fn task_with_choices(
        &mut self,
        t: &Task,
        initial: Arc<World>,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> TaskIr {
        self.forced.clear();
        self.forced.extend_from_slice(forced);
        self.occurrences.clear();
        self.unbound.clear();
        self.clear_bindings();
        let mut ir = TaskIr {
            name: t.name.clone(),
            span: t.span,
            initial: initial.clone(),
            steps: Vec::new(),
            branches: Vec::new(),
        };
        self.world_unknown = false;
        self.guard.clear();
        self.branches.clear();
        self.stack.push(Cow::Owned(t.name.clone()));
        let start = vec![Live::new(initial)];
        self.stmts(&t.body, start, &mut ir.steps);
        self.stack.pop();
        ir.branches = std::mem::take(&mut self.branches);
        ir
    }

    /// As [`Lowerer::task_with_choices`], with planned steps excluded: each `achieve`
    /// plans around the calls in `excluded` (from the states they were made in). Geometric
    /// verification lowers so after a planned step it could not execute.
    pub fn task_excluding(
        &mut self,
        t: &Task,
        initial: Arc<World>,
        forced: &[(ChoiceSite, ObjectId)],
        excluded: &[Exclusion],
    ) -> TaskIr {
        self.excluded = excluded.to_vec();
        let ir = self.task_with_choices(t, initial, forced);
        self.excluded.clear();
        ir
    }

    /// The steps [`Lowerer::task_with_choices`] makes of the statements `t.body[from..]`,
    /// lowered from `world` (the world after the statements before) alone: what lets the
    /// verifier try another `any` candidate at statement `from` without lowering the
    /// statements before it again. `None` when the task's body is not all skill calls
    /// ([`Lowerer::plain_body`]): then the caller lowers the whole task.
    pub fn task_tail_with_choices(
        &mut self,
        t: &Task,
        from: usize,
        world: Arc<World>,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> Option<Vec<Step>> {
        let index = &self.index.tasks;
        if !plain_body_with(t, |name| index.contains_key(name)) || from > t.body.len() {
            return None;
        }
        Some(self.task_statements_with_choices(t, from..t.body.len(), world, forced))
    }

    /// Whether every statement of `t` is a plain skill call, lowered from the world
    /// before it alone: no loop or called task (which repeat statements, whose choices
    /// then count occurrences from earlier statements), no binding (`let`, `… as p`, seen
    /// by the statements after it), no block and no `achieve`.
    pub fn plain_body(p: &Program, t: &Task) -> bool {
        let tasks: std::collections::HashSet<&str> =
            p.tasks.iter().map(|t| t.name.as_str()).collect();
        plain_body_with(t, |name| tasks.contains(name))
    }

    /// The steps the statements `t.body[range]` make, lowered from `world` with `forced`
    /// choices. When [`Lowerer::plain_body`] holds, these are the steps
    /// [`Lowerer::task_with_choices`] makes of those statements when `world` is the world
    /// it reaches before them: each statement is its own `any` site and is lowered from
    /// the world before it alone. The verifier lowers one statement at a time so (the
    /// statements after an `any` step lowered again are lowered when verification
    /// reaches them), with one `Lowerer` for the task: the diagnostics of earlier calls
    /// are the caller's to clear.
    pub fn task_statements_with_choices(
        &mut self,
        t: &Task,
        range: std::ops::Range<usize>,
        world: Arc<World>,
        forced: &[(ChoiceSite, ObjectId)],
    ) -> Vec<Step> {
        self.forced.clear();
        self.forced.extend_from_slice(forced);
        // Each statement is its own site: none of these was met before them.
        self.occurrences.clear();
        self.world_unknown = false;
        self.guard.clear();
        self.branches.clear();
        self.stack.push(Cow::Owned(t.name.clone()));
        let mut steps = Vec::new();
        let body = t.body.get(range).unwrap_or_default();
        self.stmts(body, vec![Live::new(world)], &mut steps);
        self.stack.pop();
        steps
    }

    /// Lowers `body` on every path of `lives` (the paths the statements before left, each
    /// with its world and names) and returns the paths after it: one per distinct world
    /// (see `lower/branch.rs`). Each statement's steps are pushed for every path in order,
    /// guarded by the path's readings.
    pub(crate) fn stmts(
        &mut self,
        body: &[ast::Stmt],
        mut lives: Vec<Live>,
        out: &mut Vec<Step>,
    ) -> Vec<Live> {
        // A call makes at most one step per path (a called task's are counted as they come).
        out.reserve(body.len() * lives.len());
        let mut i = 0;
        while i < body.len() {
            let s = &body[i];
            lives = match s {
                ast::Stmt::For(f) => self.for_loop(f, lives, out),
                ast::Stmt::Repeat(r) => self.repeat(r, lives, out),
                ast::Stmt::Block(b) => {
                    let els = match body.get(i + 1) {
                        Some(ast::Stmt::Block(e))
                            if e.word.name == "else" && b.word.name == "if" =>
                        {
                            i += 1;
                            Some(e)
                        }
                        _ => None,
                    };
                    self.block(b, els, lives, out)
                }
                // A binding is lowered with the statements after it in its block, which
                // the choice must satisfy (`bind.rs`).
                ast::Stmt::Let(l) => {
                    return self.binding(crate::bind::Binder::Let(l), &body[i + 1..], lives, out)
                }
                ast::Stmt::Call(c) if crate::bind::split_as(c).is_some() => {
                    return self.binding(crate::bind::Binder::Call(c), &body[i + 1..], lives, out)
                }
                ast::Stmt::Call(c) => match self.called_task(c) {
                    Some(t) => {
                        let p = self.p;
                        self.stack.push(Cow::Borrowed(&p.tasks[t].name));
                        // A called task has names of its own; the caller's come back after it.
                        let outer = branch::scopes(&lives);
                        lives.iter_mut().for_each(|l| l.scope.clear());
                        let after = self.stmts(&p.tasks[t].body, lives, out);
                        self.stack.pop();
                        branch::restore_scopes(after, &outer)
                    }
                    None => self.each_path(lives, out, |lw, scope, world, out| {
                        lw.call(c, scope, world, out)
                    }),
                },
                ast::Stmt::Achieve(a) => self.each_path(lives, out, |lw, scope, world, out| {
                    lw.achieve(a, scope, world, out)
                }),
            };
            i += 1;
        }
        lives
    }

    fn for_loop(&mut self, f: &ast::ForStmt, lives: Vec<Live>, out: &mut Vec<Step>) -> Vec<Live> {
        if f.vars.len() != f.lists.len() {
            self.diags.push(
                Diagnostic::error(
                    codes::LOOP_MISMATCH,
                    format!(
                        "{} loop variables but {} lists",
                        f.vars.len(),
                        f.lists.len()
                    ),
                    f.span,
                )
                .with_help("write `for a, b in LIST_A, LIST_B`"),
            );
            return lives;
        }
        // The lists name cell objects and the task's names before the loop, which are
        // the same on every path (a binding inside a branch ends with it).
        let Some(first) = lives.first() else {
            return lives;
        };
        let scope = first.scope.clone();
        let mut lists = Vec::new();
        for l in &f.lists {
            match self.list(l, &scope) {
                Some(v) => lists.push(v),
                None => return lives,
            }
        }
        let n = lists[0].len();
        if let Some((i, l)) = lists.iter().enumerate().find(|(_, l)| l.len() != n) {
            self.diags.push(
                Diagnostic::error(
                    codes::LOOP_MISMATCH,
                    format!("the lists have different lengths ({n} and {})", l.len()),
                    f.lists[i].span,
                )
                .with_label(f.lists[0].span, format!("{n} items"))
                .with_primary_message(format!("{} items", l.len())),
            );
            return lives;
        }
        let outer = branch::scopes(&lives);
        let mut lives = lives;
        // The items that name a `let` binding: a use of the loop variable uses it.
        let lets: Vec<Vec<Option<String>>> = match self.let_names.is_empty() {
            true => Vec::new(),
            false => f
                .lists
                .iter()
                .map(|l| self.let_items(l, &scope, n))
                .collect(),
        };
        for k in 0..n {
            // Each iteration has the names from before the loop and binds its own.
            lives = branch::restore_scopes(lives, &outer);
            for l in &mut lives {
                for (v, list) in f.vars.iter().zip(&lists) {
                    l.scope.insert(v.name.to_string(), list[k].clone());
                }
            }
            let aliases = self.let_alias.len();
            for (v, items) in f.vars.iter().zip(&lets) {
                if let Some(Some(name)) = items.get(k) {
                    self.let_alias.push((v.name.to_string(), name.clone()));
                }
            }
            let before = self.diags.len();
            lives = self.stmts(&f.body, lives, out);
            self.let_alias.truncate(aliases);
            if self.diags[before..].iter().any(|d| d.is_error()) {
                // One failing iteration explains the rest.
                break;
            }
        }
        branch::restore_scopes(lives, &outer)
    }

    /// `repeat N { … }`: the body N times (1 to 10 000), each iteration lowered from the
    /// world the one before left, as a `for` loop's; every iteration's steps are verified.
    fn repeat(&mut self, r: &ast::RepeatStmt, lives: Vec<Live>, out: &mut Vec<Step>) -> Vec<Live> {
        if r.word.name != "repeat" {
            self.diags.push(
                Diagnostic::error(
                    codes::UNEXPECTED_TOKEN,
                    format!("`{} {} {{ … }}` is not a statement", r.word.name, r.count),
                    r.word.span,
                )
                .with_help("a loop is `repeat N { … }`, `for x in LIST { … }` or `while [not] INPUT max N { … }`"),
            );
            return lives;
        }
        if r.count.fract() != 0.0 || !(1.0..=10_000.0).contains(&r.count) {
            self.diags.push(
                Diagnostic::error(
                    codes::OUT_OF_RANGE,
                    "a `repeat` count is a whole number from 1 to 10000",
                    r.count_span,
                )
                .with_help("e.g. `repeat 6 { … }`"),
            );
            return lives;
        }
        let outer = branch::scopes(&lives);
        let mut lives = lives;
        for _ in 0..r.count as usize {
            let before = self.diags.len();
            lives = branch::restore_scopes(lives, &outer);
            lives = self.stmts(&r.body, lives, out);
            if self.diags[before..].iter().any(|d| d.is_error()) {
                // One failing iteration explains the rest.
                break;
            }
        }
        branch::restore_scopes(lives, &outer)
    }

    /// The items of a loop list: `[a, b]`, `block1..block9`, `[palette.L1..L9]`.
    fn list(&mut self, e: &ast::Expr, scope: &Scope) -> Option<Vec<Value>> {
        let mut out = Vec::new();
        let items: Vec<&ast::Expr> = match &e.kind {
            ExprKind::List { items, unit: None } => items.iter().collect(),
            _ => vec![e],
        };
        for it in items {
            match &it.kind {
                ExprKind::Range(a, b) => out.extend(self.range(a, b, it.span)?),
                ExprKind::Path(p) => out.push(self.path_value(p, scope)?),
                _ => {
                    self.diags.push(Diagnostic::error(
                        codes::WRONG_ARG_KIND,
                        "a loop list holds objects, slots or ranges",
                        it.span,
                    ));
                    return None;
                }
            }
        }
        Some(out)
    }

    fn range(&mut self, a: &[Ident], b: &[Ident], span: Span) -> Option<Vec<Value>> {
        // `palette.L1..L9` and `palette.L1..palette.L9` name slots; `block1..block9` objects.
        let (prefix, first, last) = match (a.len(), b.len()) {
            (1, 1) => (None, &a[0], &b[0]),
            (2, 1) => (Some(&a[0]), &a[1], &b[0]),
            (2, 2) if a[0].name == b[0].name => (Some(&a[0]), &a[1], &b[1]),
            _ => {
                self.diags.push(
                    Diagnostic::error(
                        codes::BAD_RANGE,
                        "a range joins names of one object's slots or numbered objects",
                        span,
                    )
                    .with_help("e.g. `block1..block9` or `palette.L1..L9`"),
                );
                return None;
            }
        };
        let split = |s: &str| -> Option<(String, u32)> {
            let digits = s.len() - s.trim_end_matches(|c: char| c.is_ascii_digit()).len();
            if digits == 0 || digits > 6 {
                return None;
            }
            let (stem, num) = s.split_at(s.len() - digits);
            Some((stem.to_string(), num.parse().ok()?))
        };
        let (Some((s1, n1)), Some((s2, n2))) = (split(&first.name), split(&last.name)) else {
            self.diags.push(Diagnostic::error(
                codes::BAD_RANGE,
                "both ends of a range must end in a number",
                span,
            ));
            return None;
        };
        if s1 != s2 || n2 < n1 || n2 - n1 > 10_000 {
            self.diags.push(
                Diagnostic::error(
                    codes::BAD_RANGE,
                    format!(
                        "`{}..{}` is not an increasing range of one stem",
                        first.name, last.name
                    ),
                    span,
                )
                .with_help("write the smaller number first, with the same name before it"),
            );
            return None;
        }
        let mut out = Vec::new();
        for n in n1..=n2 {
            let name = format!("{s1}{n}");
            let ident = Ident {
                name: name.into(),
                span,
            };
            let v = match prefix {
                None => Value::Object(crate::resolve::object_ref(self.p, &mut self.diags, &ident)?),
                Some(o) => {
                    let obj = crate::resolve::object_ref(self.p, &mut self.diags, o)?;
                    Value::Slot(crate::resolve::slot_ref(
                        self.p,
                        &mut self.diags,
                        obj,
                        &ident,
                    )?)
                }
            };
            out.push(v);
        }
        Some(out)
    }

    fn path_value(&mut self, path: &[Ident], scope: &Scope) -> Option<Value> {
        let first = &path[0];
        if path.len() == 1 {
            if let Some(v) = scope.get(first.name.as_str()) {
                return Some(v.clone());
            }
            if self.unbound.iter().any(|n| *n == first.name) {
                // Named by a binding whose call failed (reported there).
                return None;
            }
            if let Some(o) = self.index.object(&first.name) {
                return Some(Value::Object(o));
            }
            if let Some(r) = self.p.regions.iter().position(|r| r.name == first.name) {
                return Some(Value::Region(r));
            }
            if self.out_of_scope(first) {
                return None;
            }
            let names = scope
                .keys()
                .map(String::as_str)
                .chain(
                    self.p
                        .objects
                        .iter()
                        .filter(|o| o.arrival.is_none())
                        .map(|o| o.name.as_str()),
                )
                .chain(self.p.regions.iter().map(|r| r.name.as_str()));
            let hint = did_you_mean(&first.name, names);
            self.diags.push(
                Diagnostic::error(
                    codes::UNKNOWN_NAME,
                    format!("unknown object `{}`", first.name),
                    first.span,
                )
                .with_primary_message("not declared in the cell")
                .with_help(match hint {
                    Some(h) => format!("did you mean `{h}`?"),
                    None => "declare it in the cell: `object NAME: KIND ...`".into(),
                }),
            );
            return None;
        }
        if path.len() == 2 {
            let owner = match scope.get(first.name.as_str()) {
                Some(Value::Object(o)) => *o,
                _ => match self.index.object(&first.name) {
                    Some(o) => o,
                    None => crate::resolve::object_ref(self.p, &mut self.diags, first)?,
                },
            };
            if let Some(&s) = self
                .index
                .slots
                .get(owner)
                .and_then(|m| m.get(path[1].name.as_str()))
            {
                return Some(Value::Slot(s));
            }
            return crate::resolve::slot_ref(self.p, &mut self.diags, owner, &path[1])
                .map(Value::Slot);
        }
        self.diags.push(Diagnostic::error(
            codes::UNKNOWN_NAME,
            "a location is `object` or `object.slot`",
            path[2].span,
        ));
        None
    }

    /// The kind `any KIND` names, or its diagnostic (with did-you-mean).
    pub(crate) fn any_kind(&mut self, k: &ast::Ident) -> Option<usize> {
        let found = self.p.kinds.iter().position(|x| x.name == k.name);
        if found.is_none() {
            let hint = did_you_mean(&k.name, self.p.kinds.iter().map(|k| k.name.as_str()));
            self.diags.push(
                Diagnostic::error(
                    codes::UNKNOWN_KIND,
                    format!("unknown kind `{}`", k.name),
                    k.span,
                )
                .with_help_opt(robotc_diagnostics::suggest::help(hint)),
            );
        }
        found
    }

    fn arg_value(&mut self, e: &ast::Expr, scope: &Scope) -> Option<ArgVal> {
        match &e.kind {
            ExprKind::Path(p) => self.path_value(p, scope).map(ArgVal::Value),
            ExprKind::Any(k) => self.any_kind(k).map(ArgVal::Any),
            ExprKind::Number { .. } => {
                // A quantity argument: its dimension is checked against the parameter.
                let ExprKind::Number { value, unit } = &e.kind else {
                    return None;
                };
                let Some(u) = unit else {
                    self.diags.push(
                        Diagnostic::error(
                            codes::MISSING_UNIT,
                            "a quantity argument needs a unit",
                            e.span,
                        )
                        .with_help(format!(
                            "write `{value} mm` (or the unit the skill expects)"
                        )),
                    );
                    return None;
                };
                let unit = robotc_units::unit(&u.name);
                match unit {
                    Some(un) => Some(ArgVal::Value(Value::Quantity(
                        value * un.to_si,
                        un.dimension,
                    ))),
                    None => {
                        Values {
                            diags: &mut self.diags,
                        }
                        .quantity(e, Dimension::Length, "an argument");
                        None
                    }
                }
            }
            _ => {
                let mut d = Diagnostic::error(
                    codes::WRONG_ARG_KIND,
                    "expected an object, a slot, a region or a quantity",
                    e.span,
                );
                // `place b1 at [780, 390, 20] mm`: a position where a location is wanted.
                if matches!(e.kind, ExprKind::List { .. }) {
                    d = d.with_primary_message("a position is not a location").with_help(
                        "name the place: declare `slot NAME at [x, y, z] mm` on the object it is on \
                         (or a `region`) and write `OBJECT.NAME`",
                    );
                }
                self.diags.push(d);
                None
            }
        }
    }

    pub(crate) fn call(
        &mut self,
        c: &ast::Call,
        scope: &Scope,
        world: &mut Arc<World>,
        out: &mut Vec<Step>,
    ) {
        let name = c.name.name.as_str();
        if let Some(&t) = self.index.tasks.get(name) {
            if !c.args.is_empty() {
                self.diags.push(Diagnostic::error(
                    codes::WRONG_ARITY,
                    format!("task `{name}` takes no arguments"),
                    c.args[0].span(),
                ));
                return;
            }
            if self.stack.iter().any(|s| s == name) || self.stack.len() > MAX_CALL_DEPTH {
                self.diags.push(
                    Diagnostic::error(codes::RECURSION, format!("`{name}` calls itself"), c.span)
                        .with_note(format!("call chain: {} -> {name}", self.stack.join(" -> "))),
                );
                return;
            }
            // A task called on one path (`called_task` takes the others).
            let p = self.p;
            self.stack.push(Cow::Borrowed(&p.tasks[t].name));
            let live = Live {
                world: world.clone(),
                ..Live::new(world.clone())
            };
            let after = self.stmts(&p.tasks[t].body, vec![live], out);
            self.stack.pop();
            if let Some(l) = after.into_iter().next() {
                *world = l.world;
            }
            return;
        }
        let Some(sid) = self.index.skills.get(name).copied() else {
            if self.is_io_statement(c) {
                self.io_statement(c, world, out);
                return;
            }
            if crate::poses::POSE_MOVES.contains(&name) {
                self.pose_move(c, world, out);
                return;
            }
            if crate::skills::PRIMITIVES.contains(&name) {
                self.diags.push(
                    Diagnostic::error(codes::UNKNOWN_SKILL, format!("`{name}` is a motion primitive, usable only inside a skill"), c.name.span)
                        .with_help("tasks call skills (pick, place, stack, …); define a skill for custom motions"),
                );
                return;
            }
            let names = self
                .p
                .skills
                .iter()
                .map(|s| s.name.as_str())
                .chain(self.p.tasks.iter().map(|t| t.name.as_str()));
            let hint = did_you_mean(name, names);
            self.world_unknown = true;
            self.diags.push(
                Diagnostic::error(codes::UNKNOWN_SKILL, format!("unknown skill `{name}`"), c.name.span)
                    .with_primary_message("no skill or task of this name")
                    .with_help(match hint {
                        Some(h) => format!("did you mean `{h}`?"),
                        None => "standard skills: pick, place, putin, stack, move, handover, screw, unscrew, deburr".into(),
                    }),
            );
            return;
        };
        let skill = &self.p.skills[sid];
        if skill.signature_error {
            // Its declaration is already reported; what the call meant is unknown.
            self.world_unknown = true;
            return;
        }
        // Match arguments to parameters, honouring their prepositions.
        // (A buffer lost on an early return is simply allocated again.)
        let mut vals = std::mem::take(&mut self.vals_buf);
        vals.clear();
        let mut pi = 0;
        let mut i = 0;
        let args = &c.args;
        let mut ok = true;
        // The arguments that name a `let` binding, by parameter.
        let mut let_uses: Vec<(usize, String)> = Vec::new();
        while i < args.len() {
            let a = &args[i];
            let prep = match a {
                Arg::In(_) => Some("in"),
                _ => word(a)
                    .map(|w| w.name.as_str())
                    .filter(|w| PREPOSITIONS.contains(w) && !self.is_value_name(w, scope)),
            };
            if let Some(prep) = prep {
                let want = skill.params.get(pi).and_then(|p| p.label.as_deref());
                if want != Some(prep) {
                    let mut d = Diagnostic::error(
                        codes::WRONG_PREPOSITION,
                        format!("unexpected `{prep}` in a call of `{name}`"),
                        a.span(),
                    )
                    .with_note(format!(
                        "`{name}` is declared as `{}`",
                        signature(self.p, skill)
                    ));
                    d = match want {
                        Some(w) => d
                            .with_primary_message(format!("expected `{w}` here"))
                            .with_help(format!("write `{w}` instead of `{prep}`")),
                        None => d
                            .with_primary_message("no parameter is introduced by this word")
                            .with_help("remove the word"),
                    };
                    self.diags.push(d);
                    ok = false;
                }
                i += 1;
                continue;
            }
            if let Arg::Typed(n, _) = a {
                self.diags.push(Diagnostic::error(
                    codes::UNEXPECTED_TOKEN,
                    "`name: type` is a declaration, not an argument",
                    n.span,
                ));
                return;
            }
            let Some(e) = expr(a) else { return };
            if !self.let_names.is_empty() {
                if let Some(n) = self.let_name(e, scope) {
                    let_uses.push((pi, n));
                }
            }
            match self.arg_value(e, scope) {
                Some(v) => vals.push((v, e.span)),
                None => ok = false,
            }
            pi += 1;
            i += 1;
        }
        if !ok {
            return;
        }
        if vals.len() != skill.params.len() {
            let d = Diagnostic::error(
                codes::WRONG_ARITY,
                format!(
                    "`{name}` takes {} argument{}, found {}",
                    skill.params.len(),
                    if skill.params.len() == 1 { "" } else { "s" },
                    vals.len()
                ),
                c.span,
            )
            .with_primary_message(if vals.len() < skill.params.len() {
                "missing arguments"
            } else {
                "too many arguments"
            })
            .with_help(format!("usage: `{}`", usage(self.p, skill)))
            .with_label(skill.span, "the skill is declared here");
            self.diags.push(self.keep_user_labels(d));
            return;
        }
        // Type-check concrete arguments; `any` is resolved after the others.
        let mut args_v = std::mem::take(&mut self.args_buf);
        args_v.clear();
        for (k, (v, span)) in vals.iter().enumerate() {
            match v {
                ArgVal::Value(val) => {
                    if !self.check_kind(skill, k, val, *span, name) {
                        return;
                    }
                    args_v.push(Some(val.clone()));
                }
                ArgVal::Any(..) => args_v.push(None),
            }
        }
        let mut choices = Vec::new();
        for (k, (v, span)) in vals.iter().enumerate() {
            if let ArgVal::Any(kind) = v {
                let Some(choice) = self.choose_any(sid, k, *kind, &args_v, world, *span) else {
                    return;
                };
                args_v[k] = Some(Value::Object(choice.object));
                choices.push(choice);
            }
        }
        let mut args: Vec<Value> = Vec::with_capacity(args_v.len());
        args.extend(args_v.drain(..).flatten());
        self.args_buf = args_v;
        self.vals_buf = vals;
        if self.push_step(sid, args, choices, c.span, world, out, None) {
            self.record_let_uses(sid, let_uses, out.len() - 1);
        }
    }

    /// Runs skill `sid` with `args` on `world` (its conditions, body and effects) and, when
    /// every condition held, adds the step: a written call's, or a planned one's with the
    /// `achieve` it came from. `false` when a condition failed.
    #[allow(clippy::too_many_arguments)]
    fn push_step(
        &mut self,
        sid: SkillId,
        args: Vec<Value>,
        choices: Vec<Choice>,
        span: Span,
        world: &mut Arc<World>,
        out: &mut Vec<Step>,
        achieve: Option<AchieveMark>,
    ) -> bool {
        // A part that has not arrived is not in the cell: no skill can use it. `any`
        // never chooses one and the language cannot name one (`widget#1`), but a front
        // end that resolves objects itself (the REPL's pointing) could.
        if let Some(o) = args.iter().find_map(|a| match a {
            Value::Object(o) if world.loc[*o] == Loc::Absent => Some(*o),
            _ => None,
        }) {
            let p = self.p;
            self.diags.push(
                Diagnostic::error(
                    codes::REQUIRES_FAILED,
                    format!(
                        "`{}` needs {}, which has not arrived yet",
                        p.skills[sid].name, p.objects[o].name
                    ),
                    span,
                )
                .with_help(absent_help(p, p.objects[o].kind, world)),
            );
            return false;
        }
        let pre = world.clone();
        let mut key = std::mem::take(&mut self.key_buf);
        motion_key(sid, &args, &mut key);
        let known = self.motion_lists.get(&key[..]).cloned();
        let mut buf = std::mem::take(&mut self.motion_buf);
        buf.clear();
        let mut w = (**world).clone();
        let p = self.p;
        self.stack.push(Cow::Borrowed(&p.skills[sid].name));
        self.reactions.clear();
        // A known call's conditions and effects are still run (they depend on the
        // world); only its motions are not built again.
        let done = self.run_skill(
            sid,
            &args,
            span,
            &mut w,
            known.is_none().then_some(&mut buf),
        );
        self.stack.pop();
        let reactions = std::mem::take(&mut self.reactions);
        let post = Arc::new(w);
        *world = post.clone();
        let motions = match known {
            Some(m) => m,
            None if done => {
                let m: Motions = buf.drain(..).collect();
                self.motion_lists.insert(key.as_slice().into(), m.clone());
                m
            }
            None => Motions::default(),
        };
        self.key_buf = key;
        self.motion_buf = buf;
        if !done {
            return false;
        }
        out.push(Step {
            skill: self.skill_names[sid].clone(),
            args,
            span,
            choices,
            rejected: Vec::new(),
            pre,
            post,
            motions,
            region_choice: None,
            reactions,
            achieve,
            guard: Vec::new(),
        });
        true
    }

    pub(crate) fn is_value_name(&self, w: &str, scope: &Scope) -> bool {
        scope.contains_key(w) || self.index.object(w).is_some()
    }

    /// Stdlib spans are not the user's: keep labels in user files only.
    fn keep_user_labels(&self, mut d: Diagnostic) -> Diagnostic {
        d.labels.retain(|l| l.primary || !self.is_stdlib(l.span));
        d
    }

    fn is_stdlib(&self, span: Span) -> bool {
        self.map
            .try_get(span.file)
            .is_some_and(|f| f.name.starts_with("<std>"))
    }

    fn value_name(&self, v: &Value) -> String {
        match v {
            Value::Object(o) => self.p.objects[*o].name.clone(),
            Value::Slot(s) => self.p.slot_path(*s),
            Value::Region(r) => self.p.regions[*r].name.clone(),
            Value::Quantity(..) => crate::print::value(self.p, v),
        }
    }

    fn check_kind(&mut self, skill: &Skill, k: usize, v: &Value, span: Span, call: &str) -> bool {
        let prm = &skill.params[k];
        if prm.accepts.is_empty() || accepts(self.p, &prm.accepts, v) {
            return true;
        }
        let wanted = describe_accepts(self.p, &prm.accepts);
        let given = self.value_name(v);
        let d = match v {
            Value::Object(o)
                if prm.accepts.iter().any(|a| {
                    matches!(a, TypeAlt::Category(_) | TypeAlt::Kind(_) | TypeAlt::Object)
                }) =>
            {
                let obj = &self.p.objects[*o];
                let cat = obj.category;
                let kind = &self.p.kinds[obj.kind].name;
                let is_category_rule =
                    matches!(cat, Category::Bench | Category::Machine | Category::Misc)
                        && !prm.accepts.iter().any(|a| matches!(a, TypeAlt::Kind(_)));
                if is_category_rule {
                    Diagnostic::error(
                        codes::CATEGORY_FORBIDS,
                        format!("`{call}` cannot take `{given}`: it is a {}", cat.name()),
                        span,
                    )
                    .with_primary_message(if *kind == cat.name() {
                        format!("`{given}` is a {kind}")
                    } else {
                        format!("`{given}` is a {kind} ({})", cat.name())
                    })
                    .with_note(format!("{}; `{}` accepts {wanted}", cat.rule(), prm.name))
                    .with_label(obj.span, "declared here")
                } else {
                    Diagnostic::error(
                        codes::WRONG_ARG_KIND,
                        format!(
                            "`{call}` expects {wanted} for `{}`, but `{given}` is a {kind}",
                            prm.name
                        ),
                        span,
                    )
                    .with_primary_message(format!("a {kind}"))
                    .with_label(obj.span, "declared here")
                }
            }
            _ => {
                let what = match v {
                    Value::Object(_) => "an object".to_string(),
                    Value::Slot(_) => "a slot".to_string(),
                    Value::Region(_) => "a region".to_string(),
                    Value::Quantity(_, d) => d.describe().to_string(),
                };
                let code = match v {
                    Value::Quantity(..)
                        if prm
                            .accepts
                            .iter()
                            .any(|a| matches!(a, TypeAlt::Quantity(_))) =>
                    {
                        codes::WRONG_DIMENSION
                    }
                    _ => codes::WRONG_ARG_KIND,
                };
                Diagnostic::error(
                    code,
                    format!(
                        "`{call}` expects {wanted} for `{}`, but `{given}` is {what}",
                        prm.name
                    ),
                    span,
                )
                .with_primary_message(what)
            }
        };
        let d = d.with_help(format!("usage: `{}`", usage(self.p, skill)));
        let d = self.keep_user_labels(d);
        self.diags.push(d);
        false
    }

    /// Resolves `any KIND` for parameter `k`: every object of the kind that the skill
    /// accepts, that is not already where the call would put it, whose `requires` hold
    /// and whose body lowers is a candidate; the first is chosen, unless the caller forced
    /// another at this site.
    fn choose_any(
        &mut self,
        sid: SkillId,
        k: usize,
        kind: KindId,
        args: &[Option<Value>],
        world: &World,
        span: Span,
    ) -> Option<Choice> {
        let skill = &self.p.skills[sid];
        let occurrence = {
            let n = self.occurrences.entry(span).or_insert(0);
            *n += 1;
            *n - 1
        };
        let site = ChoiceSite { span, occurrence };
        let mut feasible = Vec::new();
        let mut reasons = Vec::new();
        let candidates = any_candidates(self.p, world, kind);
        for &o in &candidates {
            let v = Value::Object(o);
            if !accepts(self.p, &skill.params[k].accepts, &v) {
                reasons.push(format!(
                    "{} is not accepted by `{}`",
                    self.p.objects[o].name, skill.name
                ));
                continue;
            }
            let mut trial: Vec<Value> = Vec::new();
            for (i, a) in args.iter().enumerate() {
                trial.push(if i == k {
                    v.clone()
                } else {
                    a.clone().unwrap_or(Value::Object(o))
                });
            }
            // Already where the call would put it: choosing it would do nothing.
            let already = trial.iter().any(|l| {
                matches!(l, Value::Slot(_) | Value::Region(_))
                    && eval_pred(self.p, world, &Pred::At(Term::Object(o), term_of(l)), &[])
            });
            if already {
                reasons.push(format!("{} is already there", self.p.objects[o].name));
                continue;
            }
            if let Some(c) = skill
                .requires
                .iter()
                .find(|c| !eval(self.p, world, c, &trial))
            {
                reasons.push(format!(
                    "{}: {} does not hold",
                    self.p.objects[o].name,
                    show_cond(self.p, c, &trial)
                ));
                continue;
            }
            // Composite skills: the candidate must get through the whole body.
            let mut w = world.clone();
            let mark = self.diags.len();
            self.stack.push(Cow::Borrowed(&skill.name));
            let ok = self.run_skill(sid, &trial, span, &mut w, None);
            self.stack.pop();
            let why: Vec<String> = self.diags.drain(mark..).map(|d| d.message).collect();
            if ok {
                feasible.push(o);
                continue;
            }
            reasons.push(format!(
                "{}: {}",
                self.p.objects[o].name,
                why.first().cloned().unwrap_or_default()
            ));
        }
        if let Some(&first) = feasible.first() {
            let object = self
                .forced
                .iter()
                .find(|(s, o)| *s == site && feasible.contains(o))
                .map_or(first, |f| f.1);
            return Some(Choice {
                param: skill.params[k].name.clone(),
                kind,
                object,
                candidates: feasible,
                site,
                binding: None,
            });
        }
        let kname = &self.p.kinds[kind].name;
        let mut d = Diagnostic::error(
            codes::NO_CANDIDATE,
            format!("no {kname} can be used here"),
            span,
        )
        .with_primary_message(format!(
            "no {kname} satisfies `{}` at this point",
            skill.name
        ));
        if candidates.is_empty() {
            d = d.with_help(absent_help(self.p, kind, world));
        }
        for r in reasons.into_iter().take(3) {
            d = d.with_note(r);
        }
        if !self.world_unknown {
            self.diags.push(d);
        }
        None
    }

    /// Checks requires, expands the body, applies ensures. `false` when a condition failed.
    fn run_skill(
        &mut self,
        sid: SkillId,
        args: &[Value],
        call: Span,
        w: &mut World,
        mut motions: Option<&mut Vec<MotionNode>>,
    ) -> bool {
        let skill = &self.p.skills[sid];
        for c in &skill.requires {
            if !eval(self.p, w, c, args) {
                if !self.world_unknown {
                    self.requires_failed(skill, c, args, call, w);
                }
                // Go on as if the step had succeeded, so one mistake gives one error and
                // not a cascade through every later statement.
                for c in &skill.ensures {
                    apply(self.p, w, c, args, call, false);
                }
                return false;
            }
        }
        if let Some((o, to)) = skill
            .ensures
            .iter()
            .find_map(|c| crate::conditions::onto_itself(self.p, w, c, args))
        {
            if !self.world_unknown {
                let name = &self.p.objects[o].name;
                let to_name = crate::print::value(self.p, &to);
                let message = if to == Value::Object(o) {
                    format!("`{}` would put {name} on itself", skill.name)
                } else {
                    format!(
                        "`{}` would put {name} onto {to_name}, which is {name}'s own or stands on it",
                        skill.name
                    )
                };
                // The world stays as it was (the object where it is): no loop enters it.
                self.diags.push(
                    Diagnostic::error(codes::ONTO_ITSELF, message, call).with_help(format!(
                        "put {name} into a free slot or onto another object"
                    )),
                );
            }
            return false;
        }
        if !skill.reaction.is_empty()
            && !self
                .reactions
                .iter()
                .any(|r| r.skill == skill.name && r.args == args)
        {
            let motions = skill
                .reaction
                .iter()
                .filter_map(|st| match st {
                    SkillStmt::Primitive(p, span) => Some(MotionNode {
                        motion: self.motion(p, args)?,
                        span: *span,
                        skill: self.skill_names[sid].clone(),
                        solution: None,
                    }),
                    SkillStmt::Call(..) => None,
                })
                .collect();
            self.reactions.push(Reaction {
                skill: skill.name.clone(),
                args: args.to_vec(),
                motions,
            });
        }
        for st in &skill.body {
            match st {
                SkillStmt::Primitive(p, span) => {
                    let Some(motions) = motions.as_deref_mut() else {
                        continue;
                    };
                    if let Some(m) = self.motion(p, args) {
                        motions.push(MotionNode {
                            motion: m,
                            span: *span,
                            skill: self.skill_names[sid].clone(),
                            solution: None,
                        });
                    }
                }
                SkillStmt::Call(callee, terms, _) => {
                    let mut sub = self.value_pool.pop().unwrap_or_default();
                    sub.clear();
                    sub.extend(terms.iter().filter_map(|t| subst(t, args)));
                    if self.stack.len() > MAX_CALL_DEPTH
                        || self
                            .stack
                            .iter()
                            .filter(|s| **s == self.p.skills[*callee].name)
                            .count()
                            > 0
                    {
                        self.diags.push(
                            Diagnostic::error(
                                codes::RECURSION,
                                format!("`{}` calls itself", self.p.skills[*callee].name),
                                call,
                            )
                            .with_note(format!("call chain: {}", self.stack.join(" -> "))),
                        );
                        return false;
                    }
                    self.stack.push(Cow::Borrowed(&self.p.skills[*callee].name));
                    let ok = self.run_skill(*callee, &sub, call, w, motions.as_deref_mut());
                    self.stack.pop();
                    self.value_pool.push(sub);
                    if !ok {
                        return false;
                    }
                }
            }
        }
        for c in &skill.ensures {
            apply(self.p, w, c, args, call, false);
        }
        true
    }

    fn motion(&self, p: &Primitive, args: &[Value]) -> Option<Motion> {
        let obj = |t: &Term| match subst(t, args) {
            Some(Value::Object(o)) => Some(o),
            _ => None,
        };
        let q = |q: &Q| quantity(q, args);
        let oq = |o: &Option<Q>| o.as_ref().and_then(|x| quantity(x, args));
        Some(match p {
            Primitive::Approach { target, distance } => {
                let t = self.target(target, args)?;
                let d = oq(distance).unwrap_or_else(|| self.approach_distance(&t));
                Motion::Approach {
                    target: t,
                    distance_m: d,
                }
            }
            Primitive::MoveJoint {
                target,
                speed,
                accel,
            } => Motion::MoveJoint {
                target: self.target(target, args)?,
                speed_m_s: oq(speed),
                accel_m_s2: oq(accel),
            },
            Primitive::MoveLinear {
                target,
                speed,
                accel,
            } => Motion::MoveLinear {
                target: self.target(target, args)?,
                speed_m_s: oq(speed),
                accel_m_s2: oq(accel),
            },
            Primitive::GuardedMove {
                target,
                force,
                speed,
                accel,
            } => Motion::GuardedMove {
                target: self.target(target, args)?,
                force_n: q(force)?,
                speed_m_s: oq(speed),
                accel_m_s2: oq(accel),
            },
            Primitive::WaitForce { force, timeout } => Motion::WaitForce {
                force_n: q(force)?,
                timeout_s: q(timeout)?,
            },
            Primitive::Rotate { angle, torque } => {
                let angle_rad = q(angle)?;
                Motion::Rotate {
                    angle_rad,
                    torque_nm: q(torque)?,
                    feed: self.thread_feed(args, angle_rad),
                }
            }
            Primitive::Retract { distance } => Motion::Retract {
                distance_m: oq(distance).unwrap_or_else(|| self.retract_distance(args)),
            },
            Primitive::Open => Motion::Open,
            Primitive::Close => Motion::Close,
            Primitive::Attach(t) => Motion::Attach { object: obj(t)? },
            Primitive::Detach(t) => Motion::Detach { object: obj(t)? },
            Primitive::Wait(d) => Motion::Wait { duration_s: q(d)? },
        })
    }

    /// The feed of a spindle run in a step: the thread of its first object argument with
    /// a `pitch` (the screw of `screw s into n`, the bolt of `unscrew b`); none without one.
    fn thread_feed(&self, args: &[Value], angle_rad: f64) -> Option<crate::ir::Feed> {
        args.iter().find_map(|a| match a {
            Value::Object(o) => self.p.objects[*o]
                .props
                .pitch
                .map(|pitch| crate::ir::Feed::of(*o, pitch, angle_rad)),
            _ => None,
        })
    }

    /// A retract without a distance backs off as far as the step's object was approached,
    /// so a tall part clears its neighbours.
    fn retract_distance(&self, args: &[Value]) -> f64 {
        args.iter()
            .find_map(|a| match a {
                Value::Object(o) => self.p.objects[*o].props.grasps.first().map(|g| g.approach),
                _ => None,
            })
            .unwrap_or(0.05)
    }

    fn approach_distance(&self, t: &Target) -> f64 {
        match t {
            Target::Grasp { object, grasp } => self.p.objects[*object]
                .props
                .grasps
                .iter()
                .find(|g| &g.name == grasp)
                .map(|g| g.approach)
                .unwrap_or(0.05),
            _ => 0.05,
        }
    }

    fn target(&self, t: &TargetExpr, args: &[Value]) -> Option<Target> {
        Some(match t {
            TargetExpr::Grasp(o, g) => {
                let Some(Value::Object(o)) = subst(o, args) else {
                    return None;
                };
                let grasp = match g {
                    Some(g) => Name::from(g.as_str()),
                    None => self.default_grasps[o].clone(),
                };
                Target::Grasp { object: o, grasp }
            }
            TargetExpr::Place(o, l) => {
                let Some(Value::Object(o)) = subst(o, args) else {
                    return None;
                };
                Target::Place {
                    object: o,
                    location: subst(l, args)?,
                }
            }
            TargetExpr::Above(inner, h) => Target::Above {
                target: Box::new(self.target(inner, args)?),
                height_m: quantity(h, args)?,
            },
            TargetExpr::Hand(h) => {
                let Some(Value::Object(h)) = subst(h, args) else {
                    return None;
                };
                Target::Hand { operator: h }
            }
            TargetExpr::Here => Target::Here,
            TargetExpr::Pose(pose) => Target::Pose { pose: *pose },
        })
    }

    fn requires_failed(
        &mut self,
        skill: &Skill,
        c: &CondExpr,
        args: &[Value],
        call: Span,
        w: &World,
    ) {
        let shown = show_cond(self.p, c, args);
        let map = self.map;
        let since_text = |s: Option<Span>| match s {
            // Made so in another file: a `use`d one, or an earlier REPL command.
            Some(span) if span.file != call.file => format!(" since {}", map.place(span)),
            Some(span) => format!(" since line {}", map.line_col(span).line),
            None => " as the cell declares".to_string(),
        };
        let (code, why, since) = explain(self.p, w, c, args, &since_text);
        let user_call = self.stack.first().map(|s| s.as_ref()).unwrap_or("");
        let via = if self.stack.len() > 2 {
            format!(" (while running `{}`)", self.stack[1..].join(" → "))
        } else {
            String::new()
        };
        let msg = format!("`{}` requires {shown}, but {why}{via}", skill.name);
        let mut d = Diagnostic::error(code, msg, call)
            .with_primary_message(format!("{shown} does not hold here"));
        let _ = user_call;
        match since {
            Some(span) if !self.is_stdlib(span) && span != call => {
                let lc = self.map.line_col(span);
                d = d.with_label(span, format!("made so here (line {})", lc.line));
            }
            _ => {}
        }
        let hint = fix_hint(self.p, w, c, args, skill).or_else(|| {
            (code == codes::FASTENED)
                .then(|| "undo the fastening first (`unscrew` it), then pick it".to_string())
        });
        d = d.with_help_opt(hint);
        self.diags.push(d);
    }
}

/// A skill-body quantity at a call: the literal, or the argument given for the parameter.
fn quantity(q: &Q, args: &[Value]) -> Option<f64> {
    match q {
        Q::Lit(v) => Some(*v),
        Q::Param(i) => match args.get(*i) {
            Some(Value::Quantity(v, _)) => Some(*v),
            _ => None,
        },
    }
}

fn term_of(v: &Value) -> Term {
    match v {
        Value::Object(o) => Term::Object(*o),
        Value::Slot(s) => Term::Slot(*s),
        Value::Region(r) => Term::Region(*r),
        Value::Quantity(..) => Term::Wildcard,
    }
}

pub fn accepts(p: &Program, alts: &[TypeAlt], v: &Value) -> bool {
    alts.iter().any(|a| match (a, v) {
        (TypeAlt::Object, Value::Object(_)) => true,
        (TypeAlt::Category(c), Value::Object(o)) => {
            p.objects[*o].category == *c && !p.objects[*o].human
        }
        (TypeAlt::Kind(k), Value::Object(o)) => p.kind_is(p.objects[*o].kind, *k),
        (TypeAlt::Human, Value::Object(o)) => p.objects[*o].human,
        (TypeAlt::Slot, Value::Slot(_)) => true,
        (TypeAlt::Region, Value::Region(_)) => true,
        (TypeAlt::Quantity(d), Value::Quantity(_, d2)) => d == d2,
        _ => false,
    })
}

fn describe_accepts(p: &Program, alts: &[TypeAlt]) -> String {
    let names: Vec<String> = alts
        .iter()
        .map(|a| match a {
            TypeAlt::Category(c) => format!("a {}", c.name()),
            TypeAlt::Kind(k) => format!("a {}", p.kinds[*k].name),
            TypeAlt::Object => "an object".into(),
            TypeAlt::Human => "an operator (human)".into(),
            TypeAlt::Slot => "a slot".into(),
            TypeAlt::Region => "a region".into(),
            TypeAlt::Quantity(d) => d.describe().into(),
        })
        .collect();
    match names.len() {
        0 => "anything".into(),
        1 => names[0].clone(),
        n => format!("{} or {}", names[..n - 1].join(", "), names[n - 1]),
    }
}

pub fn signature(p: &Program, s: &Skill) -> String {
    let params: Vec<String> = s
        .params
        .iter()
        .map(|prm| {
            let ty: Vec<String> = prm
                .accepts
                .iter()
                .map(|a| match a {
                    TypeAlt::Category(c) => c.name().to_string(),
                    TypeAlt::Kind(k) => p.kinds[*k].name.clone(),
                    TypeAlt::Object => "object".into(),
                    TypeAlt::Human => "human".into(),
                    TypeAlt::Slot => "slot".into(),
                    TypeAlt::Region => "region".into(),
                    TypeAlt::Quantity(d) => d.example_unit().into(),
                })
                .collect();
            match &prm.label {
                Some(l) => format!("{l} {}: {}", prm.name, ty.join(" | ")),
                None => format!("{}: {}", prm.name, ty.join(" | ")),
            }
        })
        .collect();
    format!("skill {}({})", s.name, params.join(", "))
}

pub fn usage(_p: &Program, s: &Skill) -> String {
    let mut out = s.name.clone();
    for prm in &s.params {
        if let Some(l) = &prm.label {
            out.push(' ');
            out.push_str(l);
        }
        out.push_str(&format!(" {}", prm.name.to_uppercase()));
    }
    out
}

/// The objects `any KIND` may take in `world`, in the order lowering tries them: a part
/// waiting at its kind's arrival slot first (the one that just came: `wait for
/// part_present` then `pick any widget`), then every other present object of the kind in
/// declaration order. Parts of an arriving kind still on their way are none.
/// [`Lowerer::plain_body`], with `is_task` saying which names are the program's tasks.
fn plain_body_with(t: &Task, is_task: impl Fn(&str) -> bool) -> bool {
    t.body.iter().all(|s| match s {
        ast::Stmt::Call(c) => !is_task(c.name.name.as_str()) && crate::bind::split_as(c).is_none(),
        ast::Stmt::For(_)
        | ast::Stmt::Repeat(_)
        | ast::Stmt::Achieve(_)
        | ast::Stmt::Block(_)
        | ast::Stmt::Let(_) => false,
    })
}

pub(crate) fn any_candidates(p: &Program, world: &World, kind: KindId) -> Vec<ObjectId> {
    let mut out: Vec<ObjectId> = (0..p.objects.len())
        .filter(|&o| p.kind_is(p.objects[o].kind, kind) && world.loc[o] != Loc::Absent)
        .collect();
    let arrived = |o: ObjectId| {
        p.arrivals
            .iter()
            .any(|a| a.instances.contains(&o) && world.loc[o] == Loc::Slot(a.slot))
    };
    // Stable: declaration order within each group.
    out.sort_by_key(|&o| !arrived(o));
    out
}

/// The help of an `any KIND` without a candidate: declare one, or, when the only ones are
/// parts of an arriving kind still on their way, wait for them first.
pub(crate) fn absent_help(p: &Program, kind: KindId, world: &World) -> String {
    let kname = &p.kinds[kind].name;
    let waiting = p.arrivals.iter().find(|a| {
        p.kind_is(a.kind, kind) && a.instances.clone().any(|o| world.loc[o] == Loc::Absent)
    });
    match waiting {
        Some(a) => format!(
            "no `{kname}` has arrived yet here: wait for one first (`wait for {}`)",
            p.signals[a.signal].name
        ),
        None => format!("declare an object of kind `{kname}` in the cell"),
    }
}
