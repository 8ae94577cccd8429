//! The name table: every occurrence of a name in the source files, with the thing of the
//! resolved [`Program`] it names (a typed id, never a string), and where that thing is
//! declared. The language server's hover, definition, references and rename read this
//! table; they never resolve names themselves.
//!
//! The table is built on demand from the syntax trees and the program the resolver made
//! (the command line never pays for it): names are looked up in the program, so a name the
//! resolver rejected has no entry, and one the resolver accepted points where it does.

use crate::model::{
    FactId, KindId, ObjectId, Program, RegionId, SignalId, SkillId, SlotId, TaskId,
};
use crate::values::is_word;
use robotc_diagnostics::{FileId, Span};
use robotc_syntax::ast;
use std::collections::HashMap;

/// An index into [`Program::robots`].
pub type RobotId = usize;
/// An index into [`Program::grammars`].
pub type GrammarId = usize;
/// An index into [`NameTable::locals`].
pub type LocalId = usize;

/// A named thing of a program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Def {
    Object(ObjectId),
    Robot(RobotId),
    /// The tool mounted on a robot.
    Tool(RobotId),
    Region(RegionId),
    /// A slot of an object (declared on it or through its kind).
    Slot(SlotId),
    /// A slot declared in a kind: the kind, and the slot's index in its properties.
    KindSlot(KindId, usize),
    Kind(KindId),
    Skill(SkillId),
    Task(TaskId),
    Fact(FactId),
    Grammar(GrammarId),
    /// A rule of a grammar: the grammar, and the rule's index in it.
    Rule(GrammarId, usize),
    /// A parameter, loop variable or grammar variable.
    Local(LocalId),
    /// A digital signal of the cell (`signal part_present: di 3`).
    Signal(SignalId),
}

/// What a local name is.
#[derive(Clone, Debug, PartialEq)]
pub enum LocalRole {
    /// A skill's parameter, with the kinds and categories it accepts.
    Parameter { skill: String, types: Vec<String> },
    /// A loop variable, a grammar rule's parameter or a variable a grammar binds.
    Variable,
}

/// A parameter, loop variable or grammar variable: its name, where it is declared and
/// the span it is visible in.
#[derive(Clone, Debug)]
pub struct Local {
    pub name: String,
    pub decl: Span,
    pub scope: Span,
    pub role: LocalRole,
}

/// One occurrence of a name.
#[derive(Clone, Copy, Debug)]
pub struct Occurrence {
    pub span: Span,
    pub def: Def,
    /// The occurrence declares the thing (rather than using it).
    pub is_def: bool,
}

#[derive(Default, Debug)]
pub struct NameTable {
    pub occurrences: Vec<Occurrence>,
    pub locals: Vec<Local>,
    decls: HashMap<Def, Span>,
}

impl NameTable {
    /// The table of the given files (the stdlib included) against their program.
    pub fn build<'a>(files: impl IntoIterator<Item = &'a ast::File>, p: &Program) -> NameTable {
        let mut w = Walker {
            p,
            t: NameTable::default(),
            scopes: Vec::new(),
            grammar: None,
        };
        for file in files {
            w.file(file);
        }
        let mut t = w.t;
        // Slots are declared in many ways (one by one, in grids, by `stackable`, through a
        // kind); the resolver recorded where each came from.
        for (id, s) in p.slots.iter().enumerate() {
            t.decls.entry(Def::Slot(id)).or_insert(s.span);
        }
        for (k, kind) in p.kinds.iter().enumerate() {
            for (i, s) in kind.props.slots.iter().enumerate() {
                t.decls.entry(Def::KindSlot(k, i)).or_insert(s.span);
            }
        }
        t.decls.retain(|_, s| *s != Span::default());
        t
    }

    /// The occurrence under a byte offset of a file (a cursor just after a name counts).
    pub fn at(&self, file: FileId, offset: u32) -> Option<&Occurrence> {
        let inside = |o: &&Occurrence| o.span.file == file && o.span.start <= offset;
        let mut occ = self.occurrences.iter().filter(inside);
        occ.clone()
            .find(|o| offset < o.span.end)
            .or_else(|| occ.find(|o| offset == o.span.end))
    }

    /// Where a thing is declared in a source, if it is (categories are not).
    pub fn declaration(&self, def: Def) -> Option<Span> {
        self.decls.get(&def).copied()
    }

    /// Whether two names mean the same thing: the same declaration (an object's slot
    /// that comes from its kind is the kind's slot), or the same thing without one.
    pub fn same(&self, a: Def, b: Def) -> bool {
        match (self.declaration(a), self.declaration(b)) {
            (Some(x), Some(y)) => x == y,
            (None, None) => a == b,
            _ => false,
        }
    }

    /// Every occurrence of the thing `def` names, in source order per file.
    pub fn uses(&self, def: Def) -> impl Iterator<Item = &Occurrence> + '_ {
        self.occurrences
            .iter()
            .filter(move |o| self.same(o.def, def))
    }
}

struct Walker<'a> {
    p: &'a Program,
    t: NameTable,
    /// Visible locals, innermost scope last, each with the span it covers.
    scopes: Vec<(Span, Vec<LocalId>)>,
    /// The grammar being walked: names in it may bind new variables.
    grammar: Option<GrammarId>,
}

impl Walker<'_> {
    fn push(&mut self, id: &ast::Ident, def: Def, is_def: bool) {
        if is_def {
            self.t.decls.entry(def).or_insert(id.span);
        }
        self.t.occurrences.push(Occurrence {
            span: id.span,
            def,
            is_def,
        });
    }

    fn cell_name(&self, name: &str) -> Option<Def> {
        let p = self.p;
        if let Some(o) = p.object_named(name) {
            return Some(Def::Object(o));
        }
        if let Some(r) = p.robots.iter().position(|r| r.name == name) {
            return Some(Def::Robot(r));
        }
        if let Some(r) = p
            .robots
            .iter()
            .position(|r| r.tool.as_ref().is_some_and(|t| t.name == name))
        {
            return Some(Def::Tool(r));
        }
        if let Some(r) = p.regions.iter().position(|r| r.name == name) {
            return Some(Def::Region(r));
        }
        p.signal_named(name).map(Def::Signal)
    }

    fn kind(&self, name: &str) -> Option<Def> {
        self.p
            .kinds
            .iter()
            .position(|k| k.name == name)
            .map(Def::Kind)
    }

    fn fact(&self, name: &str) -> Option<Def> {
        self.p
            .facts
            .iter()
            .position(|f| f.name == name)
            .map(Def::Fact)
    }

    fn push_kind(&mut self, id: &ast::Ident) {
        if let Some(def) = self.kind(&id.name) {
            self.push(id, def, false);
        }
    }

    fn local(&self, name: &str) -> Option<Def> {
        self.scopes.iter().rev().find_map(|(_, s)| {
            s.iter()
                .rev()
                .find(|&&l| self.t.locals[l].name == name)
                .map(|&l| Def::Local(l))
        })
    }

    fn declare_local(&mut self, id: &ast::Ident, role: LocalRole) {
        let scope = self.scopes.last().map_or(id.span, |(s, _)| *s);
        let l = self.t.locals.len();
        self.t.locals.push(Local {
            name: id.name.to_string(),
            decl: id.span,
            scope,
            role,
        });
        if let Some((_, s)) = self.scopes.last_mut() {
            s.push(l);
        }
        self.push(id, Def::Local(l), true);
    }

    fn file(&mut self, f: &ast::File) {
        for item in &f.items {
            match item {
                ast::Item::Use(_) => {}
                ast::Item::Cell(c) => self.cell(c),
                ast::Item::Kind(k) => self.kind_decl(k),
                ast::Item::Skill(s) => self.skill(s),
                ast::Item::Task(t) => {
                    if let Some(id) = self.p.task_named(&t.name.name) {
                        self.push(&t.name, Def::Task(id), true);
                    }
                    // The task's own names (`let p = any can`) are its body's.
                    self.scopes.push((t.span, Vec::new()));
                    for s in t.body.iter() {
                        self.stmt(s);
                    }
                    self.scopes.pop();
                }
                ast::Item::Grammar(g) => self.grammar(g),
                ast::Item::Goal(g) => self.goal(&g.goal, &g.options),
                ast::Item::Fact(f) => {
                    if let Some(def) = self.fact(&f.name.name) {
                        self.push(&f.name, def, true);
                    }
                    for t in &f.params {
                        self.type_expr(t);
                    }
                }
            }
        }
    }

    fn cell(&mut self, c: &ast::CellDecl) {
        for item in &c.items {
            match item {
                ast::CellItem::Kind(k) => self.kind_decl(k),
                ast::CellItem::Initially(cond, _) => self.cond(cond),
                ast::CellItem::Clause(cl) => match cl.head.name.as_str() {
                    "object" => {
                        let mut owner = None;
                        if let Some((name, kind)) = &cl.decl {
                            owner = self.p.object_named(&name.name);
                            if let Some(o) = owner {
                                self.push(name, Def::Object(o), true);
                            }
                            self.push_kind(kind);
                        }
                        self.args(&cl.args);
                        if let Some(o) = owner {
                            let p = self.p;
                            self.props(cl.body.as_deref().unwrap_or(&[]), |s| {
                                p.slot_named(o, s).map(Def::Slot)
                            });
                        }
                    }
                    "robot" => {
                        if let Some((name, _model)) = &cl.decl {
                            if let Some(r) = self.p.robots.iter().position(|r| r.name == name.name)
                            {
                                self.push(name, Def::Robot(r), true);
                            }
                        }
                        for b in cl.body.iter().flatten() {
                            if let ("tool", Some((name, _))) = (b.head.name.as_str(), &b.decl) {
                                if let Some(def @ Def::Tool(_)) = self.cell_name(&name.name) {
                                    self.push(name, def, true);
                                }
                            }
                        }
                    }
                    "region" => {
                        let mut args = cl.args.iter();
                        if let Some(ast::Arg::Expr(ast::Expr {
                            kind: ast::ExprKind::Path(path),
                            ..
                        })) = args.next()
                        {
                            if let [name] = &path[..] {
                                if let Some(def @ Def::Region(_)) = self.cell_name(&name.name) {
                                    self.push(name, def, true);
                                }
                            }
                        }
                        for a in args {
                            self.args(std::slice::from_ref(a));
                        }
                    }
                    "signal" => {
                        if let Some((name, _direction)) = &cl.decl {
                            if let Some(id) = self.p.signal_named(&name.name) {
                                self.push(name, Def::Signal(id), true);
                            }
                        }
                        self.args(&cl.args);
                    }
                    _ => self.args(&cl.args),
                },
            }
        }
    }

    fn kind_decl(&mut self, k: &ast::KindDecl) {
        let id = self.p.kinds.iter().position(|x| x.name == k.name.name);
        if let Some(id) = id {
            self.push(&k.name, Def::Kind(id), true);
        }
        self.push_kind(&k.parent);
        // `arrives at belt.P1 when SIGNAL`: the place is a use of the object and its slot,
        // the signal a use of the signal.
        for c in k.body.iter().filter(|c| c.head.name == "arrives") {
            for (i, a) in c.args.iter().enumerate().skip(1) {
                if let ast::Arg::Expr(
                    e @ ast::Expr {
                        kind: ast::ExprKind::Path(_),
                        ..
                    },
                ) = a
                {
                    let after_when =
                        i >= 2 && c.args.get(i - 1).is_some_and(|w| is_word(w, "when"));
                    if i == 1 || after_when {
                        self.expr(e);
                    }
                }
            }
        }
        if let Some(id) = id {
            let kind = &self.p.kinds[id];
            self.props(&k.body, |s| {
                kind.props
                    .slots
                    .iter()
                    .position(|x| x.name == s)
                    .map(|i| Def::KindSlot(id, i))
            });
        }
    }

    /// Properties of an object or kind: records the slots declared one by one.
    fn props(&mut self, body: &[ast::Clause], slot: impl Fn(&str) -> Option<Def>) {
        for c in body {
            if c.head.name == "slot" {
                if let Some(ast::Arg::Expr(ast::Expr {
                    kind: ast::ExprKind::Path(path),
                    ..
                })) = c.args.first()
                {
                    if let [name] = &path[..] {
                        if let Some(def) = slot(&name.name) {
                            self.push(name, def, true);
                        }
                    }
                }
            }
        }
    }

    fn type_expr(&mut self, t: &ast::TypeExpr) {
        for alt in &t.alternatives {
            self.push_kind(alt);
        }
    }

    fn skill(&mut self, s: &ast::SkillDecl) {
        if let Some(id) = self.p.skill_named(&s.name.name) {
            self.push(&s.name, Def::Skill(id), true);
        }
        self.scopes.push((s.span, Vec::new()));
        for prm in &s.params {
            let types = prm.ty.alternatives.iter().map(|a| a.name.to_string());
            let role = LocalRole::Parameter {
                skill: s.name.name.to_string(),
                types: types.collect(),
            };
            self.declare_local(&prm.name, role);
            self.type_expr(&prm.ty);
        }
        for item in &s.body {
            match item {
                ast::SkillItem::Requires(c, _) | ast::SkillItem::Ensures(c, _) => self.cond(c),
                ast::SkillItem::Stmt(st) => self.stmt(st),
            }
        }
        self.scopes.pop();
    }

    fn callee(&mut self, name: &ast::Ident) {
        if let Some(id) = self.p.skill_named(&name.name) {
            self.push(name, Def::Skill(id), false);
        } else if let Some(id) = self.p.task_named(&name.name) {
            self.push(name, Def::Task(id), false);
        }
    }

    fn stmt(&mut self, s: &ast::Stmt) {
        match s {
            ast::Stmt::Call(c) => {
                self.callee(&c.name);
                match crate::bind::split_as(c) {
                    Some((call, name)) => {
                        self.args(&call.args);
                        self.declare_local(name, LocalRole::Variable);
                    }
                    None => self.args(&c.args),
                }
            }
            ast::Stmt::Let(l) => {
                self.expr(&l.value);
                self.declare_local(&l.name, LocalRole::Variable);
            }
            ast::Stmt::For(f) => {
                for l in &f.lists {
                    self.expr(l);
                }
                self.scopes.push((f.span, Vec::new()));
                for v in &f.vars {
                    self.declare_local(v, LocalRole::Variable);
                }
                for b in &f.body {
                    self.stmt(b);
                }
                self.scopes.pop();
            }
            ast::Stmt::Repeat(r) => {
                for b in &r.body {
                    self.stmt(b);
                }
            }
            ast::Stmt::Block(b) => {
                self.args(&b.args);
                self.scopes.push((b.span, Vec::new()));
                for s in &b.body {
                    self.stmt(s);
                }
                self.scopes.pop();
            }
            ast::Stmt::Achieve(a) => self.achieve(a),
        }
    }

    /// An `achieve`: its goal's names, a `for` goal's variables, and the option values
    /// (`using` names skills, `buffer` locations).
    fn achieve(&mut self, a: &ast::AchieveStmt) {
        self.goal(&a.goal, &a.options);
    }

    /// The names in a goal and its options (an `achieve`'s or a `goal` declaration's).
    fn goal(&mut self, goal: &ast::Goal, options: &[ast::AchieveItem]) {
        match goal {
            ast::Goal::Cond(c) => self.cond(c),
            ast::Goal::For {
                vars,
                lists,
                body,
                span,
            } => {
                for l in lists {
                    self.expr(l);
                }
                self.scopes.push((*span, Vec::new()));
                for v in vars {
                    self.declare_local(v, LocalRole::Variable);
                }
                self.cond(body);
                self.scopes.pop();
            }
        }
        for it in options {
            let ast::AchieveItem::Expr(e) = it else {
                continue;
            };
            match &e.kind {
                ast::ExprKind::Path(p) if p.len() == 1 => {
                    if let Some(id) = self.p.skill_named(&p[0].name) {
                        self.push(&p[0], Def::Skill(id), false);
                    } else if self.p.object_named(&p[0].name).is_some() {
                        self.path(p);
                    }
                }
                _ => self.expr(e),
            }
        }
    }

    fn args(&mut self, args: &[ast::Arg]) {
        for a in args {
            match a {
                ast::Arg::Expr(e) => self.expr(e),
                ast::Arg::In(_) => {}
                ast::Arg::Typed(_, t) => self.push_kind(t),
            }
        }
    }

    fn cond(&mut self, c: &ast::Cond) {
        match c {
            ast::Cond::Or(list, _) | ast::Cond::And(list, _) => {
                for c in list {
                    self.cond(c);
                }
            }
            ast::Cond::Not(c, _) => self.cond(c),
            ast::Cond::Atom(a) => {
                if let Some(def) = self.fact(&a.name.name) {
                    self.push(&a.name, def, false);
                }
                for e in &a.args {
                    self.expr(e);
                }
            }
            ast::Cond::Bool(..) => {}
        }
    }

    /// A name used as a value: a local, a name of the cell, or (in a grammar) a new
    /// variable bound by the rule.
    fn name(&mut self, id: &ast::Ident) -> Option<Def> {
        if let Some(def) = self.local(&id.name).or_else(|| self.cell_name(&id.name)) {
            self.push(id, def, false);
            return Some(def);
        }
        if self.grammar.is_some() && id.name != "_" {
            self.declare_local(id, LocalRole::Variable);
            return self.local(&id.name);
        }
        None
    }

    /// A path `a` or `a.b`; returns the object `a` names, if it does.
    fn path(&mut self, path: &[ast::Ident]) -> Option<ObjectId> {
        let first = path.first()?;
        let Some(Def::Object(owner)) = self.name(first) else {
            return None;
        };
        if let Some(slot) = path.get(1) {
            self.slot(owner, slot);
        }
        Some(owner)
    }

    fn slot(&mut self, owner: ObjectId, slot: &ast::Ident) {
        if let Some(s) = self.p.slot_named(owner, &slot.name) {
            self.push(slot, Def::Slot(s), false);
        }
    }

    fn expr(&mut self, e: &ast::Expr) {
        match &e.kind {
            ast::ExprKind::Number { .. } | ast::ExprKind::Str(_) | ast::ExprKind::Bool(_) => {}
            ast::ExprKind::List { items, .. } => {
                for i in items {
                    self.expr(i);
                }
            }
            ast::ExprKind::Path(p) => {
                self.path(p);
            }
            ast::ExprKind::Range(a, b) => {
                let owner = self.path(a);
                match (owner, a.len(), b.as_slice()) {
                    // `palette.L1..L9`: the end is a slot of the same object.
                    (Some(owner), 2, [slot]) => self.slot(owner, slot),
                    _ => {
                        self.path(b);
                    }
                }
            }
            ast::ExprKind::Call(name, args) => {
                if let Some(def) = self.fact(&name.name) {
                    self.push(name, def, false);
                } else if self.grammar.is_some() {
                    if let Some(id) = self.p.skill_named(&name.name) {
                        self.push(name, Def::Skill(id), false);
                    }
                }
                for a in args {
                    self.expr(a);
                }
            }
            ast::ExprKind::Any(k) => self.push_kind(k),
        }
    }

    fn grammar(&mut self, g: &ast::GrammarDecl) {
        let Some(gid) = self
            .p
            .grammars
            .iter()
            .position(|x| x.name.name == g.name.name)
        else {
            return;
        };
        self.push(&g.name, Def::Grammar(gid), true);
        let rule_index = |name: &str| {
            self.p.grammars[gid]
                .rules
                .iter()
                .position(|r| r.name.name == name)
        };
        let rules: Vec<Option<usize>> = g.rules.iter().map(|r| rule_index(&r.name.name)).collect();
        for (r, i) in g.rules.iter().zip(&rules) {
            if let Some(i) = i {
                self.push(&r.name, Def::Rule(gid, *i), true);
            }
        }
        self.grammar = Some(gid);
        for r in &g.rules {
            self.scopes.push((r.span, Vec::new()));
            for prm in &r.params {
                self.declare_local(prm, LocalRole::Variable);
            }
            for alt in &r.alternatives {
                // Each alternative binds its own variables, beside the rule's parameters.
                self.scopes.push((alt.span, Vec::new()));
                self.alternative(alt);
                self.scopes.pop();
            }
            self.scopes.pop();
        }
        self.grammar = None;
    }

    fn alternative(&mut self, alt: &ast::Alternative) {
        for t in &alt.terms {
            self.term(t);
        }
        for action in &alt.actions {
            match action {
                ast::Action::Call(name, args, _) => {
                    if let Some(id) = self.p.skill_named(&name.name) {
                        self.push(name, Def::Skill(id), false);
                    } else if let Some(def) = self.fact(&name.name) {
                        self.push(name, def, false);
                    }
                    for a in args {
                        self.expr(a);
                    }
                }
                ast::Action::Bind(name, e, _) => {
                    self.expr(e);
                    self.name(name);
                }
            }
        }
    }

    fn term(&mut self, t: &ast::Term) {
        match t {
            ast::Term::Words(..) | ast::Term::Wildcard(_) => {}
            ast::Term::Optional(terms, _) => {
                for t in terms {
                    self.term(t);
                }
            }
            ast::Term::RuleRef(name, args, _) => {
                if let Some(gid) = self.grammar {
                    let rules = &self.p.grammars[gid].rules;
                    if let Some(i) = rules.iter().position(|r| r.name.name == name.name) {
                        self.push(name, Def::Rule(gid, i), false);
                    }
                }
                for a in args {
                    self.name(a);
                }
            }
            ast::Term::Modality { binder, .. } => {
                if let ast::ModalityBinder::Var(v) = binder {
                    self.name(v);
                }
            }
            ast::Term::Group(alts, _) => {
                for a in alts {
                    for t in &a.terms {
                        self.term(t);
                    }
                }
            }
        }
    }
}
