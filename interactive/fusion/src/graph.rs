//! The grammar graph: 3MG rules compiled for the incremental parser, and the checks that
//! need the whole grammar (reachability, left recursion, variables, skills and kinds).
//!
//! Both notations reach it through one source form, [`GrammarSrc`]: native `grammar`
//! blocks of `.robo` files ([`from_native`]) and the `.3mg` notation
//! ([`crate::threemg`]). Groups `( a | b )` and optional phrases `[ … ]` longer than one
//! word become anonymous rules, so the parser walks only words, wildcards, rule references
//! and other-modality inputs.

use crate::term::{SemTerm, VarId};
use robotc_diagnostics::{did_you_mean, registry as codes, Diagnostic, Span};
use robotc_sema::model::{Program, TypeAlt};
use robotc_syntax::ast;
use std::collections::HashMap;

/// A name with the span it was written at.
#[derive(Clone, Debug)]
pub struct Named {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct GrammarSrc {
    pub rules: Vec<RuleSrc>,
    /// Whether names, modalities and actions still need checking (sema checks native
    /// grammars already; `.3mg` files come only through here).
    pub check_names: bool,
}

#[derive(Clone, Debug)]
pub struct RuleSrc {
    pub name: Named,
    pub params: Vec<Named>,
    pub alts: Vec<AltSrc>,
}

#[derive(Clone, Debug)]
pub struct AltSrc {
    pub terms: Vec<TermSrc>,
    pub actions: Vec<ActionSrc>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum TermSrc {
    Words(Vec<String>),
    Optional(Vec<TermSrc>),
    Wildcard,
    Ref(Named, Vec<Named>),
    /// An input of another modality; `var` binds its value; `words` are spoken words tied
    /// to it (`"here":select`), optional when `words_optional`.
    Input {
        var: Option<Named>,
        words: Vec<String>,
        words_optional: bool,
        modality: Named,
    },
    Group(Vec<AltSrc>),
}

/// A value in an action.
#[derive(Clone, Debug)]
pub enum ExprSrc {
    Var(Named),
    Atom(Named),
    App(Named, Vec<ExprSrc>),
    Conj(Vec<ExprSrc>),
}

#[derive(Clone, Debug)]
pub enum ActionSrc {
    /// `A = B`: unification.
    Eq(ExprSrc, ExprSrc, Span),
    /// A skill call, a control action or a constraint the completed command carries.
    Effect(ExprSrc),
}

/// What an other-modality input is expected to refer to, from how its variable is used.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Role {
    /// An object to act on (a part or a tool).
    Object,
    /// A place: a slot or a region.
    Location,
    /// Either.
    Any,
}

#[derive(Clone, Debug)]
pub enum Item {
    Word {
        word: String,
        optional: bool,
    },
    Wildcard,
    Ref {
        rule: usize,
        args: Vec<VarId>,
        optional: bool,
    },
    Input {
        modality: String,
        var: VarId,
        role: Role,
        /// Spoken words tied to the input (`"here":select`).
        words: Vec<String>,
        words_optional: bool,
    },
}

#[derive(Clone, Debug)]
pub enum Action {
    Eq(SemTerm, SemTerm),
    Effect(SemTerm),
}

#[derive(Clone, Debug)]
pub struct Alt {
    /// Variables of this alternative: the rule's parameters first.
    pub nvars: u32,
    pub var_names: Vec<String>,
    pub items: Vec<Item>,
    pub actions: Vec<Action>,
}

#[derive(Clone, Debug)]
pub struct Rule {
    pub name: String,
    pub arity: usize,
    pub alts: Vec<Alt>,
    /// Made from a group or an optional phrase.
    pub anonymous: bool,
}

/// A compiled grammar. The parser starts at `root` (the rule `command`, else the first).
#[derive(Clone, Debug, Default)]
pub struct GrammarGraph {
    pub rules: Vec<Rule>,
    pub root: usize,
    /// Every spoken word the grammar knows (for joining "pick up" into `pickup`).
    pub vocabulary: std::collections::HashSet<String>,
}

impl GrammarGraph {
    /// Adds a rule of `alts` named `name` and makes it one more command of the root (the
    /// lexicon's verbs, declared goals).
    pub fn add_command_rule(&mut self, name: String, alts: Vec<Alt>) {
        let idx = self.rules.len();
        self.rules.push(Rule {
            name,
            arity: 0,
            alts,
            anonymous: true,
        });
        let root = self.root;
        self.rules[root].alts.push(Alt {
            nvars: 0,
            var_names: Vec::new(),
            items: vec![Item::Ref {
                rule: idx,
                args: Vec::new(),
                optional: false,
            }],
            actions: Vec::new(),
        });
    }
}

/// Names that are actions but not skills: they drive the queue.
pub const CONTROL_ACTIONS: &[&str] = &["execute", "stop", "undo"];
/// Constraints a command may carry: `holding(c)` binds `c` to the held object,
/// `last(c)` to the object the last command acted on when nothing is held ("move it
/// here" after "move block3 to palette L10"), `property(o, name, v)` restricts `o` to the
/// objects whose name, kind, colour or label is `v`.
pub const CONSTRAINTS: &[&str] = &["holding", "last", "property"];

/// Skill names of other grammars (the Prolog predicates of `.3mg` files) and what they mean here.
pub const SKILL_SYNONYMS: &[(&str, &str)] = &[
    ("pickup", "pick"),
    ("pick_up", "pick"),
    ("putdown", "place"),
    ("put", "putin"),
    ("give", "handover"),
];

/// The skill an action name means: itself, or its synonym.
pub fn skill_name<'a>(p: &Program, name: &'a str) -> Option<&'a str> {
    if p.skill_named(name).is_some() {
        return Some(name);
    }
    SKILL_SYNONYMS
        .iter()
        .find(|(a, b)| *a == name && p.skill_named(b).is_some())
        .map(|(_, b)| *b)
}

/// Maps the modality names of other notations onto the parsers robotc has.
pub fn canonical_modality(name: &str) -> Option<&'static str> {
    let n = name.to_ascii_lowercase();
    if n == "select" || n.contains("select") || n.contains("click") || n.contains("mouse") {
        Some("select")
    } else if n.contains("point") {
        Some("point")
    } else if n.contains("gesture") {
        Some("gesture")
    } else {
        None
    }
}

/// Converts native grammar blocks.
pub fn from_native(grammars: &[ast::GrammarDecl]) -> GrammarSrc {
    let mut rules = Vec::new();
    for g in grammars {
        for r in &g.rules {
            let params: Vec<Named> = r.params.iter().map(named).collect();
            let alts = r
                .alternatives
                .iter()
                .map(|a| native_alt(a, &r.params))
                .collect();
            rules.push(RuleSrc {
                name: named(&r.name),
                params,
                alts,
            });
        }
    }
    GrammarSrc {
        rules,
        check_names: false,
    }
}

fn named(i: &ast::Ident) -> Named {
    Named {
        name: i.name.to_string(),
        span: i.span,
    }
}

fn split_words(s: &str) -> Vec<String> {
    s.split_whitespace().map(|w| w.to_lowercase()).collect()
}

fn native_alt(a: &ast::Alternative, params: &[ast::Ident]) -> AltSrc {
    // Variables: the parameters, binders, reference arguments and the targets of bindings
    // and constraints. Any other lower-case name in an action is an atom (an object name).
    let mut vars: Vec<String> = params.iter().map(|p| p.name.to_string()).collect();
    fn collect(ts: &[ast::Term], vars: &mut Vec<String>) {
        for t in ts {
            match t {
                ast::Term::Optional(inner, _) => collect(inner, vars),
                ast::Term::Group(alts, _) => {
                    for a in alts {
                        collect(&a.terms, vars);
                    }
                }
                ast::Term::RuleRef(_, args, _) => {
                    vars.extend(args.iter().map(|a| a.name.to_string()))
                }
                ast::Term::Modality {
                    binder: ast::ModalityBinder::Var(v),
                    ..
                } => vars.push(v.name.to_string()),
                _ => {}
            }
        }
    }
    collect(&a.terms, &mut vars);
    for act in &a.actions {
        match act {
            ast::Action::Bind(v, _, _) => vars.push(v.name.to_string()),
            ast::Action::Call(n, args, _) if CONSTRAINTS.contains(&n.name.as_str()) => {
                for e in args {
                    if let ast::ExprKind::Path(p) = &e.kind {
                        if p.len() == 1 {
                            vars.push(p[0].name.to_string());
                        }
                    }
                }
            }
            _ => {}
        }
    }
    let terms = a.terms.iter().map(|t| native_term(t, params)).collect();
    let actions = a
        .actions
        .iter()
        .map(|act| match act {
            ast::Action::Call(n, args, span) => {
                let args = args.iter().map(|e| native_expr(e, &vars)).collect();
                let _ = span;
                ActionSrc::Effect(ExprSrc::App(named(n), args))
            }
            ast::Action::Bind(v, e, span) => {
                ActionSrc::Eq(ExprSrc::Var(named(v)), native_expr(e, &vars), *span)
            }
        })
        .collect();
    AltSrc {
        terms,
        actions,
        span: a.span,
    }
}

fn native_term(t: &ast::Term, params: &[ast::Ident]) -> TermSrc {
    match t {
        ast::Term::Words(w, _) => TermSrc::Words(split_words(w)),
        ast::Term::Optional(inner, _) => {
            TermSrc::Optional(inner.iter().map(|t| native_term(t, params)).collect())
        }
        ast::Term::Wildcard(_) => TermSrc::Wildcard,
        ast::Term::RuleRef(n, args, _) => TermSrc::Ref(named(n), args.iter().map(named).collect()),
        ast::Term::Modality {
            binder, modality, ..
        } => match binder {
            ast::ModalityBinder::Var(v) => TermSrc::Input {
                var: Some(named(v)),
                words: Vec::new(),
                words_optional: false,
                modality: named(modality),
            },
            ast::ModalityBinder::Words(w, _) => TermSrc::Input {
                var: None,
                words: split_words(w),
                words_optional: false,
                modality: named(modality),
            },
        },
        ast::Term::Group(alts, _) => {
            TermSrc::Group(alts.iter().map(|a| native_alt(a, params)).collect())
        }
    }
}

fn native_expr(e: &ast::Expr, vars: &[String]) -> ExprSrc {
    let span = e.span;
    let atom = |s: String| ExprSrc::Atom(Named { name: s, span });
    match &e.kind {
        ast::ExprKind::Path(p) if p.len() == 1 && vars.iter().any(|v| *v == p[0].name) => {
            ExprSrc::Var(named(&p[0]))
        }
        ast::ExprKind::Path(p) => atom(
            p.iter()
                .map(|i| i.name.as_str())
                .collect::<Vec<_>>()
                .join("."),
        ),
        ast::ExprKind::Any(k) => atom(format!("any {}", k.name)),
        ast::ExprKind::Call(n, args) => ExprSrc::App(
            named(n),
            args.iter().map(|a| native_expr(a, vars)).collect(),
        ),
        ast::ExprKind::Number { value, unit } => atom(match unit {
            Some(u) => format!("{value} {}", u.name),
            None => format!("{value}"),
        }),
        ast::ExprKind::Str(s) => atom(s.clone()),
        ast::ExprKind::Bool(b) => atom(b.to_string()),
        _ => atom("?".into()),
    }
}

/// Compiles a grammar to its graph, with every check that needs the whole grammar.
pub fn compile(src: &GrammarSrc, p: &Program) -> (GrammarGraph, Vec<Diagnostic>) {
    let mut c = Compiler {
        p,
        src,
        diags: Vec::new(),
        rules: Vec::new(),
        index: HashMap::new(),
        first_span: HashMap::new(),
    };
    // Rules of one name (in several grammars, or several `-->` clauses) are one rule.
    for r in &src.rules {
        match c.index.get(&r.name.name) {
            Some(&i) => {
                if c.rules[i].arity != r.params.len() && src.check_names {
                    c.diags.push(
                        Diagnostic::error(
                            codes::GRAMMAR_ACTION,
                            format!(
                                "rule `{}` is defined with {} and with {} parameters",
                                r.name.name,
                                c.rules[i].arity,
                                r.params.len()
                            ),
                            r.name.span,
                        )
                        .with_label(c.first_span[&i], "first defined here"),
                    );
                }
            }
            None => {
                c.index.insert(r.name.name.clone(), c.rules.len());
                c.first_span.insert(c.rules.len(), r.name.span);
                c.rules.push(Rule {
                    name: r.name.name.clone(),
                    arity: r.params.len(),
                    alts: Vec::new(),
                    anonymous: false,
                });
            }
        }
    }
    for r in &src.rules {
        let i = c.index[&r.name.name];
        if c.rules[i].arity != r.params.len() {
            continue;
        }
        for a in &r.alts {
            let alt = c.alt(&r.params, a, &r.name.name);
            c.rules[i].alts.push(alt);
        }
    }
    let root = c.index.get("command").copied().unwrap_or(0);
    c.reachability(root);
    c.left_recursion();
    let mut vocabulary = std::collections::HashSet::new();
    for r in &c.rules {
        for a in &r.alts {
            for it in &a.items {
                match it {
                    Item::Word { word, .. } => {
                        vocabulary.insert(word.clone());
                    }
                    Item::Input { words, .. } => vocabulary.extend(words.iter().cloned()),
                    _ => {}
                }
            }
        }
    }
    (
        GrammarGraph {
            rules: c.rules,
            root,
            vocabulary,
        },
        c.diags,
    )
}

struct Compiler<'a> {
    p: &'a Program,
    src: &'a GrammarSrc,
    diags: Vec<Diagnostic>,
    rules: Vec<Rule>,
    index: HashMap<String, usize>,
    first_span: HashMap<usize, Span>,
}

/// Variables of one alternative while it is compiled.
#[derive(Default)]
struct Vars {
    names: Vec<String>,
    /// Occurrences, for the singleton warning.
    uses: Vec<(usize, Span)>,
    bound: Vec<bool>,
}

impl Vars {
    fn id(&mut self, n: &Named) -> VarId {
        let i = match self.names.iter().position(|x| *x == n.name) {
            Some(i) => i,
            None => {
                self.names.push(n.name.clone());
                self.uses.push((0, n.span));
                self.bound.push(false);
                self.names.len() - 1
            }
        };
        self.uses[i].0 += 1;
        i as VarId
    }
    fn fresh(&mut self, name: &str, span: Span) -> VarId {
        self.names.push(name.to_string());
        self.uses.push((2, span));
        self.bound.push(true);
        (self.names.len() - 1) as VarId
    }
}

impl<'a> Compiler<'a> {
    fn alt(&mut self, params: &[Named], a: &AltSrc, rule: &str) -> Alt {
        let mut vars = Vars::default();
        for prm in params {
            let v = vars.id(prm);
            vars.bound[v as usize] = true;
        }
        let mut mouse: Option<VarId> = None;
        let items = self.items(&a.terms, &mut vars, &mut mouse, rule);
        let actions: Vec<Action> = a
            .actions
            .iter()
            .map(|act| match act {
                ActionSrc::Eq(l, r, _) => Action::Eq(
                    self.expr(l, &mut vars, mouse),
                    self.expr(r, &mut vars, mouse),
                ),
                ActionSrc::Effect(e) => Action::Effect(self.expr(e, &mut vars, mouse)),
            })
            .collect();
        self.bind_through_actions(&actions, &mut vars);
        if self.src.check_names {
            self.check_actions(a, &actions, &vars);
            for (i, (count, span)) in vars.uses.iter().enumerate() {
                let n = &vars.names[i];
                if *count == 1 && !n.starts_with('_') && !n.starts_with('$') {
                    self.diags.push(
                        Diagnostic::warning(
                            codes::SINGLETON_VARIABLE,
                            format!("variable `{n}` appears only once in this rule"),
                            *span,
                        )
                        .with_help(format!("use it in the action, or name it `_{n}`")),
                    );
                }
            }
        }
        let mut alt = Alt {
            nvars: vars.names.len() as u32,
            var_names: vars.names,
            items,
            actions,
        };
        infer_roles(self.p, &mut alt);
        alt
    }

    fn items(
        &mut self,
        ts: &[TermSrc],
        vars: &mut Vars,
        mouse: &mut Option<VarId>,
        rule: &str,
    ) -> Vec<Item> {
        let mut out = Vec::new();
        for t in ts {
            match t {
                TermSrc::Words(ws) => out.extend(ws.iter().map(|w| Item::Word {
                    word: w.clone(),
                    optional: false,
                })),
                TermSrc::Wildcard => out.push(Item::Wildcard),
                TermSrc::Optional(inner) => match inner.as_slice() {
                    [TermSrc::Words(ws)] if ws.len() == 1 => out.push(Item::Word {
                        word: ws[0].clone(),
                        optional: true,
                    }),
                    _ => {
                        let alt = AltSrc {
                            terms: inner.clone(),
                            actions: Vec::new(),
                            span: Span::default(),
                        };
                        out.push(self.anonymous(&[alt], vars, true, rule));
                    }
                },
                TermSrc::Group(alts) => out.push(self.anonymous(alts, vars, false, rule)),
                TermSrc::Ref(name, args) => {
                    let arg_ids: Vec<VarId> = args
                        .iter()
                        .map(|a| {
                            let v = vars.id(a);
                            vars.bound[v as usize] = true;
                            v
                        })
                        .collect();
                    match self.index.get(&name.name) {
                        Some(&ri) => {
                            if self.rules[ri].arity != args.len() {
                                if self.src.check_names {
                                    self.diags.push(Diagnostic::error(
                                        codes::GRAMMAR_ACTION,
                                        format!(
                                            "rule `{}` takes {} variables, found {}",
                                            name.name,
                                            self.rules[ri].arity,
                                            args.len()
                                        ),
                                        name.span,
                                    ));
                                }
                                continue;
                            }
                            out.push(Item::Ref {
                                rule: ri,
                                args: arg_ids,
                                optional: false,
                            });
                        }
                        None => {
                            if self.src.check_names {
                                let names: Vec<&str> =
                                    self.index.keys().map(String::as_str).collect();
                                let hint = did_you_mean(&name.name, names.iter().copied());
                                self.diags.push(
                                    Diagnostic::error(
                                        codes::UNKNOWN_RULE,
                                        format!("unknown grammar rule `{}`", name.name),
                                        name.span,
                                    )
                                    .with_primary_message("no rule of this name")
                                    .with_help_opt(robotc_diagnostics::suggest::help(hint)),
                                );
                            }
                        }
                    }
                }
                TermSrc::Input {
                    var,
                    words,
                    words_optional,
                    modality,
                } => {
                    let m = match canonical_modality(&modality.name) {
                        Some(m) => m.to_string(),
                        None => {
                            if self.src.check_names {
                                self.diags.push(
                                    Diagnostic::error(
                                        codes::UNKNOWN_MODALITY,
                                        format!("unknown modality `{}`", modality.name),
                                        modality.span,
                                    )
                                    .with_help("known modalities: select, point, gesture"),
                                );
                            }
                            modality.name.clone()
                        }
                    };
                    let v = match var {
                        Some(n) => {
                            let v = vars.id(n);
                            vars.bound[v as usize] = true;
                            v
                        }
                        None => {
                            let v = vars.fresh("$input", modality.span);
                            *mouse = Some(v);
                            v
                        }
                    };
                    out.push(Item::Input {
                        modality: m,
                        var: v,
                        role: Role::Any,
                        words: words.clone(),
                        words_optional: *words_optional,
                    });
                }
            }
        }
        out
    }

    /// A group or optional phrase as a rule of its own, sharing the enclosing variables.
    fn anonymous(&mut self, alts: &[AltSrc], vars: &mut Vars, optional: bool, rule: &str) -> Item {
        let idx = self.rules.len();
        self.rules.push(Rule {
            name: format!("{rule}#{idx}"),
            arity: 0,
            alts: Vec::new(),
            anonymous: true,
        });
        // The anonymous rule's parameters are the enclosing alternative's variables that
        // its terms mention, passed by position.
        let mut mentioned: Vec<Named> = Vec::new();
        fn mention(ts: &[TermSrc], out: &mut Vec<Named>) {
            for t in ts {
                match t {
                    TermSrc::Optional(i) => mention(i, out),
                    TermSrc::Group(alts) => {
                        for a in alts {
                            mention(&a.terms, out);
                        }
                    }
                    TermSrc::Ref(_, args) => out.extend(args.iter().cloned()),
                    TermSrc::Input { var: Some(v), .. } => out.push(v.clone()),
                    _ => {}
                }
            }
        }
        for a in alts {
            mention(&a.terms, &mut mentioned);
        }
        let mut seen = Vec::new();
        mentioned.retain(|n| {
            let new = !seen.contains(&n.name);
            seen.push(n.name.clone());
            new
        });
        let args: Vec<VarId> = mentioned
            .iter()
            .map(|n| {
                let v = vars.id(n);
                vars.bound[v as usize] = true;
                v
            })
            .collect();
        self.rules[idx].arity = mentioned.len();
        for a in alts {
            let alt = self.alt(&mentioned, a, rule);
            self.rules[idx].alts.push(alt);
        }
        Item::Ref {
            rule: idx,
            args,
            optional,
        }
    }

    fn expr(&mut self, e: &ExprSrc, vars: &mut Vars, mouse: Option<VarId>) -> SemTerm {
        match e {
            ExprSrc::Var(n) => SemTerm::Var(vars.id(n)),
            ExprSrc::Atom(n) if n.name == "mouseReturnValue" => match mouse {
                Some(v) => SemTerm::Var(v),
                None => {
                    if self.src.check_names {
                        self.diags.push(
                            Diagnostic::error(
                                codes::GRAMMAR_ACTION,
                                "`mouseReturnValue` is used, but the alternative has no click",
                                n.span,
                            )
                            .with_help("add an input such as `[here]:singleObjectSelect`"),
                        );
                    }
                    SemTerm::Atom(n.name.clone())
                }
            },
            ExprSrc::Atom(n) => SemTerm::Atom(n.name.clone()),
            ExprSrc::App(n, args) => SemTerm::App(
                n.name.clone(),
                args.iter().map(|a| self.expr(a, vars, mouse)).collect(),
            ),
            ExprSrc::Conj(items) => {
                SemTerm::Conj(items.iter().map(|a| self.expr(a, vars, mouse)).collect())
            }
        }
    }

    /// Variables bound by equations with bound sides and by constraints.
    fn bind_through_actions(&self, actions: &[Action], vars: &mut Vars) {
        fn constraint_vars(t: &SemTerm, vars: &mut Vars) {
            match t {
                SemTerm::App(n, args) if CONSTRAINTS.contains(&n.as_str()) => {
                    if let Some(SemTerm::Var(v)) = args.first() {
                        vars.bound[*v as usize] = true;
                    }
                }
                SemTerm::App(_, args) | SemTerm::Conj(args) => {
                    for a in args {
                        constraint_vars(a, vars);
                    }
                }
                _ => {}
            }
        }
        for a in actions {
            match a {
                Action::Eq(l, r) => {
                    constraint_vars(l, vars);
                    constraint_vars(r, vars);
                }
                Action::Effect(t) => constraint_vars(t, vars),
            }
        }
        loop {
            let mut changed = false;
            for a in actions {
                if let Action::Eq(l, r) = a {
                    let lb = ground(l, vars);
                    let rb = ground(r, vars);
                    for (side, other_bound) in [(l, rb), (r, lb)] {
                        if other_bound {
                            let mut vs = Vec::new();
                            side.vars(&mut vs);
                            for v in vs {
                                if !vars.bound[v as usize] {
                                    vars.bound[v as usize] = true;
                                    changed = true;
                                }
                            }
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        fn ground(t: &SemTerm, vars: &Vars) -> bool {
            let mut vs = Vec::new();
            t.vars(&mut vs);
            vs.iter().all(|v| vars.bound[*v as usize])
        }
    }

    fn check_actions(&mut self, a: &AltSrc, actions: &[Action], vars: &Vars) {
        // Unbound variables.
        let mut reported = Vec::new();
        for act in actions {
            let mut vs = Vec::new();
            match act {
                Action::Eq(l, r) => {
                    l.vars(&mut vs);
                    r.vars(&mut vs);
                }
                Action::Effect(t) => t.vars(&mut vs),
            }
            for v in vs {
                if !vars.bound[v as usize] && !reported.contains(&v) {
                    reported.push(v);
                    let n = &vars.names[v as usize];
                    self.diags.push(
                        Diagnostic::error(
                            codes::GRAMMAR_ACTION,
                            format!("variable `{n}` is not bound by the rule"),
                            vars.uses[v as usize].1,
                        )
                        .with_primary_message("never bound")
                        .with_help(format!(
                            "bind it with an input such as `{n}:select`, a rule reference, or `holding({n})`"
                        )),
                    );
                }
            }
        }
        // Calls of skills: names, arities and the kinds of named objects.
        let mut calls = Vec::new();
        for act in &a.actions {
            match act {
                ActionSrc::Eq(l, r, _) => {
                    app_srcs(l, &mut calls);
                    app_srcs(r, &mut calls);
                }
                ActionSrc::Effect(e) => app_srcs(e, &mut calls),
            }
        }
        for (name, args) in calls {
            let n = name.name.as_str();
            if n == "call" || CONTROL_ACTIONS.contains(&n) || CONSTRAINTS.contains(&n) {
                continue;
            }
            if robotc_sema::skills::BUILTIN_PREDICATES.contains(&n)
                || self.p.facts.iter().any(|f| f.name == n)
            {
                continue;
            }
            let Some(skill) = skill_name(self.p, n) else {
                let names = self
                    .p
                    .skills
                    .iter()
                    .map(|s| s.name.as_str())
                    .chain(CONTROL_ACTIONS.iter().copied());
                let hint = did_you_mean(n, names);
                self.diags.push(
                    Diagnostic::error(
                        codes::GRAMMAR_ACTION,
                        format!("the action calls `{n}`, which is not a skill"),
                        name.span,
                    )
                    .with_help_opt(robotc_diagnostics::suggest::help(hint)),
                );
                continue;
            };
            let sid = self.p.skill_named(skill).unwrap_or(0);
            let params = &self.p.skills[sid].params;
            if params.len() != args.len() {
                self.diags.push(Diagnostic::error(
                    codes::GRAMMAR_ACTION,
                    format!(
                        "`{skill}` takes {} arguments, the action gives {}",
                        params.len(),
                        args.len()
                    ),
                    name.span,
                ));
                continue;
            }
            // A named object must be of a kind some parameter accepts.
            for arg in args {
                let ExprSrc::Atom(atom) = arg else { continue };
                let Some(o) = self.p.object_named(&atom.name) else {
                    continue;
                };
                let fits = params
                    .iter()
                    .any(|prm| prm.accepts.iter().any(|t| accepts_object(self.p, t, o)));
                if !fits {
                    let obj = &self.p.objects[o];
                    self.diags.push(
                        Diagnostic::error(
                            codes::GRAMMAR_ACTION,
                            format!(
                                "`{skill}` cannot take `{}`: it is a {} ({})",
                                atom.name,
                                self.p.kinds[obj.kind].name,
                                obj.category.name()
                            ),
                            atom.span,
                        )
                        .with_note(obj.category.rule()),
                    );
                }
            }
        }
    }

    fn reachability(&mut self, root: usize) {
        if self.rules.is_empty() {
            return;
        }
        let mut seen = vec![false; self.rules.len()];
        let mut stack = vec![root];
        while let Some(r) = stack.pop() {
            if std::mem::replace(&mut seen[r], true) {
                continue;
            }
            for a in &self.rules[r].alts {
                for it in &a.items {
                    if let Item::Ref { rule, .. } = it {
                        stack.push(*rule);
                    }
                }
            }
        }
        for (i, r) in self.rules.iter().enumerate() {
            if !seen[i] && !r.anonymous {
                let span = self.first_span.get(&i).copied().unwrap_or_default();
                let root_name = &self.rules[root].name;
                self.diags.push(
                    Diagnostic::warning(
                        codes::UNREACHABLE_RULE,
                        format!("rule `{}` cannot be reached from `{root_name}`", r.name),
                        span,
                    )
                    .with_primary_message("never used")
                    .with_help(format!(
                        "refer to it from `{root_name}` (`<{}>`) or remove it",
                        r.name
                    )),
                );
            }
        }
    }

    fn left_recursion(&mut self) {
        let n = self.rules.len();
        // Rules that can match no input at all.
        let mut nullable = vec![false; n];
        loop {
            let mut changed = false;
            for i in 0..n {
                if nullable[i] {
                    continue;
                }
                if self.rules[i]
                    .alts
                    .iter()
                    .any(|a| a.items.iter().all(|it| item_nullable(it, &nullable)))
                {
                    nullable[i] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        // Left corners: the rules an alternative can start with.
        let mut left: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, r) in self.rules.iter().enumerate() {
            for a in &r.alts {
                for it in &a.items {
                    if let Item::Ref { rule, .. } = it {
                        left[i].push(*rule);
                    }
                    if !item_nullable(it, &nullable) {
                        break;
                    }
                }
            }
        }
        let mut reported = vec![false; n];
        for start in 0..n {
            // Depth-first search for a path back to `start`.
            let mut stack = vec![(start, vec![start])];
            let mut seen = vec![false; n];
            while let Some((r, path)) = stack.pop() {
                for &next in &left[r] {
                    if next == start {
                        if path.iter().any(|x| reported[*x]) {
                            continue;
                        }
                        for x in &path {
                            reported[*x] = true;
                        }
                        let named_rule = path
                            .iter()
                            .copied()
                            .find(|x| !self.rules[*x].anonymous)
                            .unwrap_or(start);
                        let chain: Vec<&str> = path
                            .iter()
                            .chain(std::iter::once(&start))
                            .filter(|x| !self.rules[**x].anonymous)
                            .map(|x| self.rules[*x].name.as_str())
                            .collect();
                        let span = self
                            .first_span
                            .get(&named_rule)
                            .copied()
                            .unwrap_or_default();
                        self.diags.push(
                            Diagnostic::error(
                                codes::LEFT_RECURSION,
                                format!(
                                    "rule `{}` is left-recursive: {}",
                                    self.rules[named_rule].name,
                                    chain.join(" → ")
                                ),
                                span,
                            )
                            .with_primary_message("can begin with itself before any input")
                            .with_help("put a word or an input before the recursive reference"),
                        );
                    } else if !seen[next] {
                        seen[next] = true;
                        let mut p = path.clone();
                        p.push(next);
                        stack.push((next, p));
                    }
                }
            }
        }
        if reported.iter().any(|r| *r) {
            // The parser must never walk a left-recursive rule: drop those alternatives.
            for (i, r) in reported.iter().enumerate() {
                if *r {
                    self.rules[i].alts.clear();
                }
            }
        }
    }
}

fn item_nullable(it: &Item, nullable: &[bool]) -> bool {
    match it {
        Item::Word { optional, .. } => *optional,
        Item::Wildcard => true,
        Item::Ref { rule, optional, .. } => *optional || nullable[*rule],
        Item::Input { .. } => false,
    }
}

fn app_srcs<'e>(e: &'e ExprSrc, out: &mut Vec<(&'e Named, &'e [ExprSrc])>) {
    match e {
        ExprSrc::App(n, args) => {
            out.push((n, args));
            for a in args {
                app_srcs(a, out);
            }
        }
        ExprSrc::Conj(items) => {
            for a in items {
                app_srcs(a, out);
            }
        }
        _ => {}
    }
}

/// Whether a parameter type accepts object `o`.
pub fn accepts_object(p: &Program, t: &TypeAlt, o: usize) -> bool {
    let obj = &p.objects[o];
    match t {
        TypeAlt::Category(c) => obj.category == *c && !obj.human,
        TypeAlt::Kind(k) => p.kind_is(obj.kind, *k),
        TypeAlt::Object => true,
        TypeAlt::Human => obj.human,
        // An object can be where another goes when it has a `top` slot.
        TypeAlt::Slot => p.slot_named(o, "top").is_some(),
        TypeAlt::Region | TypeAlt::Quantity(_) => false,
    }
}

/// Gives every input the role its variable plays in the skill calls of the alternative.
fn infer_roles(p: &Program, alt: &mut Alt) {
    // Union of variables equated with each other.
    let n = alt.nvars as usize;
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while parent[r] != r {
            r = parent[r];
        }
        parent[x] = r;
        r
    }
    for a in &alt.actions {
        if let Action::Eq(SemTerm::Var(x), SemTerm::Var(y)) = a {
            let (rx, ry) = (
                find(&mut parent, *x as usize),
                find(&mut parent, *y as usize),
            );
            parent[rx] = ry;
        }
    }
    let mut role: HashMap<usize, Role> = HashMap::new();
    fn scan(p: &Program, t: &SemTerm, parent: &mut [usize], role: &mut HashMap<usize, Role>) {
        match t {
            SemTerm::App(name, args) => {
                if let Some(sk) = skill_name(p, name).and_then(|s| p.skill_named(s)) {
                    let params = &p.skills[sk].params;
                    if params.len() == args.len() {
                        for (prm, a) in params.iter().zip(args) {
                            if let SemTerm::Var(v) = a {
                                let loc = prm
                                    .accepts
                                    .iter()
                                    .all(|t| matches!(t, TypeAlt::Slot | TypeAlt::Region));
                                let obj = prm
                                    .accepts
                                    .iter()
                                    .all(|t| !matches!(t, TypeAlt::Slot | TypeAlt::Region));
                                let r = if loc {
                                    Role::Location
                                } else if obj {
                                    Role::Object
                                } else {
                                    Role::Any
                                };
                                let root = find(parent, *v as usize);
                                role.entry(root).or_insert(r);
                            }
                        }
                    }
                }
                for a in args {
                    scan(p, a, parent, role);
                }
            }
            SemTerm::Conj(items) => {
                for a in items {
                    scan(p, a, parent, role);
                }
            }
            _ => {}
        }
    }
    for a in &alt.actions {
        match a {
            Action::Eq(l, r) => {
                scan(p, l, &mut parent, &mut role);
                scan(p, r, &mut parent, &mut role);
            }
            Action::Effect(t) => scan(p, t, &mut parent, &mut role),
        }
    }
    for it in &mut alt.items {
        if let Item::Input { var, role: r, .. } = it {
            let root = find(&mut parent, *var as usize);
            if let Some(x) = role.get(&root) {
                *r = *x;
            }
        }
    }
}
