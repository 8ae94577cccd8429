//! Completion: what may be typed at the cursor, by context (a slot after `palette.`, a unit
//! after a number, a grammar's rules after `<`, names and words elsewhere).

use crate::hover::{primitive_doc, signature};
use crate::Analysis;
use robotc_diagnostics::Span;
use robotc_sema::names::Def;
use robotc_syntax::ast;
use robotc_syntax::lexer::{Spanned, Tok};

/// What a completion offers.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum CompletionKind {
    /// An object, a region, a parameter or a loop variable.
    Variable,
    /// A slot.
    Field,
    Unit,
    /// A skill, a grammar rule or a motion target.
    Function,
    Task,
    /// A kind or category.
    Class,
    /// A fact or a built-in condition.
    Condition,
    /// A keyword or a motion primitive.
    Keyword,
}

/// One completion item.
#[derive(Clone, Debug, PartialEq)]
pub struct Completion {
    pub label: String,
    pub kind: CompletionKind,
    pub detail: String,
    /// The order among the items: lower ranks first, then by label.
    pub sort: Option<String>,
    /// The span the item replaces, when it is more than the word being typed (`mm/s`).
    pub replace: Option<Span>,
}

/// The conditions every program has (docs/language.md, "Facts and conditions").
const BUILTIN_CONDITIONS: &[(&str, &str)] = &[
    ("hand_empty", "the gripper holds nothing"),
    ("holding", "holding(o): the gripper holds o"),
    ("clear", "clear(o): nothing is on or in o"),
    ("free", "free(l): nothing is in slot l"),
    ("at", "at(o, l): o is in slot or region l"),
    ("on", "on(a, b): a is on b"),
    ("stackable", "stackable(o): o's kind is stackable"),
    ("handed", "handed(o): o was handed to an operator"),
    ("fastened", "fastened(a, b): a recorded relation"),
    ("aligned", "aligned(a, b): a recorded relation"),
];

/// Motion targets.
const TARGETS: &[(&str, &str)] = &[
    ("grasp", "grasp(o[, name]): the TCP pose grasping o"),
    (
        "place",
        "place(o, l): where the TCP is when the held o sits at l",
    ),
    ("above", "above(T, D): target T lifted by D"),
    ("hand", "hand(operator): the operator's hand"),
    ("here", "the current pose"),
];

/// Where the cursor is, for choosing what to offer.
#[derive(Copy, Clone, PartialEq, Debug)]
enum Context {
    Skill,
    Task,
    Cell,
    Grammar,
    TopLevel,
}

fn context_at(a: &Analysis, offset: usize) -> Context {
    let Some(file) = a.doc_ast() else {
        return Context::TopLevel;
    };
    let inside = |s: Span| (s.start as usize) < offset && offset <= s.end as usize;
    for item in &file.items {
        match item {
            ast::Item::Skill(s) if inside(s.span) => return Context::Skill,
            ast::Item::Task(t) if inside(t.span) => return Context::Task,
            ast::Item::Cell(c) if inside(c.span) => return Context::Cell,
            ast::Item::Grammar(g) if inside(g.span) => return Context::Grammar,
            _ => {}
        }
    }
    Context::TopLevel
}

fn item(label: impl Into<String>, kind: CompletionKind, detail: impl Into<String>) -> Completion {
    Completion {
        label: label.into(),
        kind,
        detail: detail.into(),
        sort: None,
        replace: None,
    }
}

impl Analysis {
    /// Completions at a byte offset of the document. Names come from `fallback` (the
    /// newest analysis that had a cell) while this text has none, so completion keeps
    /// working while the cell itself is being edited.
    pub fn completions(&self, offset: usize, fallback: Option<&Analysis>) -> Vec<Completion> {
        completion(self, fallback, offset)
    }
}

fn completion(a: &Analysis, fallback: Option<&Analysis>, offset: usize) -> Vec<Completion> {
    // Names come from the newest analysis that has a cell, so completion keeps working
    // while the cell itself is being edited.
    let names = match fallback {
        Some(f) if a.program().cell_name.is_none() => f.program(),
        _ => a.program(),
    };
    // The token being typed (if the cursor is at the end of or inside a word) and the
    // tokens before it.
    let before: Vec<&Spanned> = a.tokens().iter().filter(|(s, _, _)| *s < offset).collect();
    let (typing, prev) = match before.last() {
        Some(t @ (_, Tok::Ident(_) | Tok::Unit(_), e)) if *e >= offset => {
            (Some(*t), before.len().checked_sub(2).map(|i| before[i]))
        }
        Some(t) => (None, Some(*t)),
        None => (None, None),
    };
    let prev_tok = prev.map(|(_, t, _)| t);

    // `palette.` → the slots of `palette`.
    if let Some(Tok::Dot) = prev_tok {
        // A `.` at the start of the text has no owner before it.
        let owner_idx = before
            .len()
            .checked_sub(if typing.is_some() { 3 } else { 2 });
        if let Some((_, Tok::Ident(owner), _)) = owner_idx.and_then(|i| before.get(i)).copied() {
            let Some(o) = names.object_named(owner) else {
                return Vec::new();
            };
            return names
                .slots
                .iter()
                .filter(|s| s.owner == o)
                .map(|s| item(&s.name, CompletionKind::Field, format!("slot of {owner}")))
                .collect();
        }
        return Vec::new();
    }

    // After a number or a vector: units.
    let unit_context = matches!(typing, Some((_, Tok::Unit(_), _)))
        || matches!(prev_tok, Some(Tok::Number(_) | Tok::RBracket));
    if unit_context {
        return robotc_units::UNITS
            .iter()
            .map(|u| {
                let mut it = item(u.name, CompletionKind::Unit, u.dimension.describe());
                // `mm/s` holds a `/`, which is not part of a word: replace what was typed.
                if let Some((s, _, _)) = typing {
                    it.replace = Some(a.doc_span(*s, offset));
                }
                it
            })
            .collect();
    }

    // `<` in a grammar: its rules.
    let context = context_at(a, offset);
    if context == Context::Grammar {
        if let Some(Tok::Lt) = prev_tok {
            return a
                .program()
                .grammars
                .iter()
                .filter(|g| g.span.file == a.doc())
                .flat_map(|g| &g.rules)
                .map(|r| item(&r.name.name, CompletionKind::Function, "rule"))
                .collect();
        }
    }

    let mut out: Vec<Completion> = Vec::new();
    let mut add = |mut it: Completion, rank: u8| {
        it.sort = Some(format!("{rank}{}", it.label));
        out.push(it);
    };
    let locations = matches!(context, Context::Task | Context::Cell | Context::TopLevel);
    for o in &names.objects {
        let kind = &names.kinds[o.kind];
        add(
            item(
                &o.name,
                CompletionKind::Variable,
                format!("object: {}", kind.name),
            ),
            1,
        );
    }
    for r in &names.regions {
        add(item(&r.name, CompletionKind::Variable, "region"), 1);
    }
    if locations {
        for (i, s) in names.slots.iter().enumerate() {
            add(
                item(names.slot_path(i), CompletionKind::Field, "slot"),
                if s.name == "top" { 4 } else { 3 },
            );
        }
    }
    for s in &names.skills {
        let detail = a
            .skill_decl(&s.name)
            .map(|(_, d)| signature(d))
            .unwrap_or_else(|| format!("skill {}", s.name));
        add(
            item(&s.name, CompletionKind::Function, detail),
            if matches!(context, Context::Task | Context::Skill) {
                0
            } else {
                2
            },
        );
    }
    if matches!(context, Context::Task | Context::TopLevel) {
        for t in &names.tasks {
            add(item(&t.name, CompletionKind::Task, "task"), 2);
        }
    }
    for k in &names.kinds {
        let detail = match k.parent {
            Some(p) => format!("kind: {}", names.kinds[p].name),
            None => "category".to_string(),
        };
        add(item(&k.name, CompletionKind::Class, detail), 5);
    }
    if matches!(context, Context::Skill | Context::TopLevel) {
        for prim in robotc_sema::skills::PRIMITIVES {
            let doc = primitive_doc(prim).unwrap_or("motion primitive");
            add(item(*prim, CompletionKind::Keyword, doc), 0);
        }
        for f in &names.facts {
            add(item(&f.name, CompletionKind::Condition, "fact"), 5);
        }
        for (word, what) in BUILTIN_CONDITIONS {
            add(item(*word, CompletionKind::Condition, *what), 4);
        }
        for (word, what) in TARGETS {
            add(item(*word, CompletionKind::Function, *what), 3);
        }
    }
    // Parameters and loop variables in scope.
    let names_table = a.names();
    for o in &names_table.occurrences {
        let Def::Local(l) = o.def else { continue };
        let local = &names_table.locals[l];
        let scope = local.scope;
        if o.is_def
            && o.span.file == a.doc()
            && scope.start as usize <= offset
            && offset <= scope.end as usize
        {
            add(item(&local.name, CompletionKind::Variable, "parameter"), 0);
        }
    }
    for (kw, _) in robotc_syntax::lexer::KEYWORDS {
        add(item(*kw, CompletionKind::Keyword, "keyword"), 6);
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|i| seen.insert(i.label.clone()));
    out
}
