//! Name checks of grammar blocks: rule references, modalities, actions and variables.
//! (The grammar graph and the multimodal parser that walks it are `robotc-fusion`, in
//! interactive/fusion; the language's own syntax is compiler/syntax/src/grammar.lalrpop.)

use crate::model::Program;
use robotc_diagnostics::{did_you_mean, registry as codes, Diagnostic, Span};
use robotc_syntax::ast::{Action, Alternative, ExprKind, ModalityBinder, Term};
use std::collections::HashMap;

/// The modalities the runtime has parsers for.
pub const MODALITIES: &[&str] = &["select", "point", "gesture"];

/// Constraints of the session that are not predicates of the world: `last(c)` binds `c`
/// to the object the last command acted on (docs/repl.md, *The standard phrases*).
pub const SESSION_CONSTRAINTS: &[&str] = &["last"];

/// Actions that are not skills: they drive the command queue.
pub const CONTROL_ACTIONS: &[&str] = &["execute", "stop", "undo"];

pub fn check(p: &Program) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let mut rules: HashMap<&str, (usize, Span)> = HashMap::new();
    for g in &p.grammars {
        for r in &g.rules {
            match rules.get(r.name.name.as_str()) {
                Some((n, span)) if *n != r.params.len() => diags.push(
                    Diagnostic::error(
                        codes::GRAMMAR_ACTION,
                        format!(
                            "rule `{}` is defined with {} and with {} parameters",
                            r.name.name,
                            n,
                            r.params.len()
                        ),
                        r.name.span,
                    )
                    .with_label(*span, "first defined here"),
                ),
                Some(_) => {}
                None => {
                    rules.insert(&r.name.name, (r.params.len(), r.name.span));
                }
            }
        }
    }
    for g in &p.grammars {
        for r in &g.rules {
            for alt in &r.alternatives {
                let mut vars: HashMap<String, (usize, Span)> = HashMap::new();
                for v in &r.params {
                    vars.entry(v.name.to_string()).or_insert((0, v.span)).0 += 1;
                }
                let mut bound: Vec<String> = r.params.iter().map(|v| v.name.to_string()).collect();
                terms(&alt.terms, &rules, &mut vars, &mut bound, &mut diags);
                actions(p, alt, &mut vars, &mut bound, &mut diags);
                for (name, (count, span)) in vars {
                    if count == 1 && !name.starts_with('_') {
                        diags.push(
                            Diagnostic::warning(
                                codes::SINGLETON_VARIABLE,
                                format!("variable `{name}` appears only once in this rule"),
                                span,
                            )
                            .with_help(format!("use it in the action, or name it `_{name}`")),
                        );
                    }
                }
            }
        }
    }
    diags.extend(structure(p));
    diags
}

/// Checks of the grammar as a whole: rules the root (`command`, else the first rule) never
/// reaches, and left recursion, which an incremental parser would expand forever.
fn structure(p: &Program) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let mut names: Vec<(&str, Span)> = Vec::new();
    let mut alts: Vec<Vec<&Alternative>> = Vec::new();
    for g in &p.grammars {
        for r in &g.rules {
            match names.iter().position(|(n, _)| *n == r.name.name) {
                Some(i) => alts[i].extend(r.alternatives.iter()),
                None => {
                    names.push((&r.name.name, r.name.span));
                    alts.push(r.alternatives.iter().collect());
                }
            }
        }
    }
    if names.is_empty() {
        return diags;
    }
    let index = |n: &str| names.iter().position(|(x, _)| *x == n);
    let root = index("command").unwrap_or(0);
    // Reachability.
    let mut seen = vec![false; names.len()];
    let mut stack = vec![root];
    while let Some(r) = stack.pop() {
        if std::mem::replace(&mut seen[r], true) {
            continue;
        }
        for a in &alts[r] {
            refs(&a.terms, &mut |n| {
                if let Some(i) = index(n) {
                    stack.push(i);
                }
            });
        }
    }
    for (i, (n, span)) in names.iter().enumerate() {
        if !seen[i] {
            let root_name = names[root].0;
            diags.push(
                Diagnostic::warning(
                    codes::UNREACHABLE_RULE,
                    format!("rule `{n}` cannot be reached from `{root_name}`"),
                    *span,
                )
                .with_primary_message("never used")
                .with_help(format!(
                    "refer to it from `{root_name}` (`<{n}>`) or remove it"
                )),
            );
        }
    }
    // Nullable rules, then left corners, then cycles through them.
    let mut nullable = vec![false; names.len()];
    loop {
        let mut changed = false;
        for i in 0..names.len() {
            if !nullable[i]
                && alts[i]
                    .iter()
                    .any(|a| seq_nullable(&a.terms, &nullable, &index))
            {
                nullable[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut left: Vec<Vec<usize>> = vec![Vec::new(); names.len()];
    for (i, rule_alts) in alts.iter().enumerate() {
        for a in rule_alts {
            left_corners(&a.terms, &nullable, &index, &mut left[i]);
        }
    }
    let mut reported = vec![false; names.len()];
    for start in 0..names.len() {
        let mut stack = vec![vec![start]];
        let mut visited = vec![false; names.len()];
        while let Some(path) = stack.pop() {
            let last = *path.last().unwrap_or(&start);
            for &next in &left[last] {
                if next == start {
                    if path.iter().any(|x| reported[*x]) {
                        continue;
                    }
                    for x in &path {
                        reported[*x] = true;
                    }
                    let chain: Vec<&str> = path
                        .iter()
                        .chain(std::iter::once(&start))
                        .map(|x| names[*x].0)
                        .collect();
                    diags.push(
                        Diagnostic::error(
                            codes::LEFT_RECURSION,
                            format!(
                                "rule `{}` is left-recursive: {}",
                                names[start].0,
                                chain.join(" → ")
                            ),
                            names[start].1,
                        )
                        .with_primary_message("can begin with itself before any input")
                        .with_help("put a word or an input before the recursive reference"),
                    );
                } else if !visited[next] {
                    visited[next] = true;
                    let mut p = path.clone();
                    p.push(next);
                    stack.push(p);
                }
            }
        }
    }
    diags
}

fn refs(ts: &[Term], f: &mut dyn FnMut(&str)) {
    for t in ts {
        match t {
            Term::RuleRef(n, _, _) => f(&n.name),
            Term::Optional(inner, _) => refs(inner, f),
            Term::Group(alts, _) => {
                for a in alts {
                    refs(&a.terms, f);
                }
            }
            _ => {}
        }
    }
}

fn term_nullable(t: &Term, nullable: &[bool], index: &dyn Fn(&str) -> Option<usize>) -> bool {
    match t {
        Term::Words(w, _) => w.trim().is_empty(),
        Term::Optional(..) | Term::Wildcard(_) => true,
        Term::RuleRef(n, _, _) => index(&n.name).is_some_and(|i| nullable[i]),
        Term::Modality { .. } => false,
        Term::Group(alts, _) => alts.iter().any(|a| seq_nullable(&a.terms, nullable, index)),
    }
}

fn seq_nullable(ts: &[Term], nullable: &[bool], index: &dyn Fn(&str) -> Option<usize>) -> bool {
    ts.iter().all(|t| term_nullable(t, nullable, index))
}

/// The rules a sequence can begin with: references reached before anything that must
/// match input.
fn left_corners(
    ts: &[Term],
    nullable: &[bool],
    index: &dyn Fn(&str) -> Option<usize>,
    out: &mut Vec<usize>,
) -> bool {
    for t in ts {
        match t {
            Term::RuleRef(n, _, _) => {
                if let Some(i) = index(&n.name) {
                    out.push(i);
                }
            }
            Term::Optional(inner, _) => {
                left_corners(inner, nullable, index, out);
            }
            Term::Group(alts, _) => {
                for a in alts {
                    left_corners(&a.terms, nullable, index, out);
                }
            }
            _ => {}
        }
        if !term_nullable(t, nullable, index) {
            return false;
        }
    }
    true
}

fn terms(
    ts: &[Term],
    rules: &HashMap<&str, (usize, Span)>,
    vars: &mut HashMap<String, (usize, Span)>,
    bound: &mut Vec<String>,
    diags: &mut Vec<Diagnostic>,
) {
    for t in ts {
        match t {
            Term::Words(..) | Term::Wildcard(_) => {}
            Term::Optional(inner, _) => terms(inner, rules, vars, bound, diags),
            Term::Group(alts, _) => {
                for a in alts {
                    terms(&a.terms, rules, vars, bound, diags);
                }
            }
            Term::RuleRef(name, args, span) => {
                match rules.get(name.name.as_str()) {
                    None => {
                        let hint = did_you_mean(&name.name, rules.keys().copied());
                        diags.push(
                            Diagnostic::error(
                                codes::UNKNOWN_RULE,
                                format!("unknown grammar rule `{}`", name.name),
                                name.span,
                            )
                            .with_primary_message("no rule of this name")
                            .with_help_opt(robotc_diagnostics::suggest::help(hint)),
                        );
                    }
                    Some((n, _)) if *n != args.len() => diags.push(Diagnostic::error(
                        codes::GRAMMAR_ACTION,
                        format!(
                            "rule `{}` takes {n} variables, found {}",
                            name.name,
                            args.len()
                        ),
                        *span,
                    )),
                    _ => {}
                }
                for a in args {
                    vars.entry(a.name.to_string()).or_insert((0, a.span)).0 += 1;
                    bound.push(a.name.to_string());
                }
            }
            Term::Modality {
                binder, modality, ..
            } => {
                if !MODALITIES.contains(&modality.name.as_str()) {
                    let hint = did_you_mean(&modality.name, MODALITIES.iter().copied());
                    diags.push(
                        Diagnostic::error(
                            codes::UNKNOWN_MODALITY,
                            format!("unknown modality `{}`", modality.name),
                            modality.span,
                        )
                        .with_help(match hint {
                            Some(h) => format!("did you mean `{h}`?"),
                            None => format!("known modalities: {}", MODALITIES.join(", ")),
                        }),
                    );
                }
                if let ModalityBinder::Var(v) = binder {
                    vars.entry(v.name.to_string()).or_insert((0, v.span)).0 += 1;
                    bound.push(v.name.to_string());
                }
            }
        }
    }
}

fn actions(
    p: &Program,
    alt: &Alternative,
    vars: &mut HashMap<String, (usize, Span)>,
    bound: &mut Vec<String>,
    diags: &mut Vec<Diagnostic>,
) {
    // Constraints such as `holding(c)` bind their variables first, wherever they stand.
    for a in &alt.actions {
        if let Action::Call(name, args, _) = a {
            if crate::skills::BUILTIN_PREDICATES.contains(&name.name.as_str())
                || SESSION_CONSTRAINTS.contains(&name.name.as_str())
                || p.facts.iter().any(|f| f.name == name.name)
            {
                for e in args {
                    if let ExprKind::Path(path) = &e.kind {
                        if path.len() == 1 {
                            bound.push(path[0].name.to_string());
                        }
                    }
                }
            }
        }
        if let Action::Bind(v, _, _) = a {
            bound.push(v.name.to_string());
        }
    }
    for a in &alt.actions {
        match a {
            Action::Bind(v, e, _) => {
                vars.entry(v.name.to_string()).or_insert((0, v.span)).0 += 1;
                use_expr(p, e, vars, bound, diags);
            }
            Action::Call(name, args, span) => {
                let n = name.name.as_str();
                let is_pred = crate::skills::BUILTIN_PREDICATES.contains(&n)
                    || SESSION_CONSTRAINTS.contains(&n)
                    || p.facts.iter().any(|f| f.name == n);
                if !is_pred && !CONTROL_ACTIONS.contains(&n) {
                    match p.skill_named(n) {
                        None => {
                            let names = p
                                .skills
                                .iter()
                                .map(|s| s.name.as_str())
                                .chain(CONTROL_ACTIONS.iter().copied());
                            let hint = did_you_mean(n, names);
                            diags.push(
                                Diagnostic::error(
                                    codes::GRAMMAR_ACTION,
                                    format!("the action calls `{n}`, which is not a skill"),
                                    name.span,
                                )
                                .with_help_opt(robotc_diagnostics::suggest::help(hint)),
                            );
                        }
                        Some(s) if p.skills[s].params.len() != args.len() => {
                            diags.push(Diagnostic::error(
                                codes::GRAMMAR_ACTION,
                                format!(
                                    "`{n}` takes {} arguments, the action gives {}",
                                    p.skills[s].params.len(),
                                    args.len()
                                ),
                                *span,
                            ))
                        }
                        _ => {}
                    }
                }
                for e in args {
                    use_expr(p, e, vars, bound, diags);
                }
            }
        }
    }
}

fn use_expr(
    p: &Program,
    e: &robotc_syntax::ast::Expr,
    vars: &mut HashMap<String, (usize, Span)>,
    bound: &[String],
    diags: &mut Vec<Diagnostic>,
) {
    if let ExprKind::Path(path) = &e.kind {
        if path.len() == 1 {
            let n = &path[0].name;
            // Object names of the cell may appear in actions directly.
            if p.object_named(n).is_some() {
                return;
            }
            vars.entry(n.to_string()).or_insert((0, path[0].span)).0 += 1;
            if !bound.iter().any(|b| b == n) {
                diags.push(
                    Diagnostic::error(
                        codes::GRAMMAR_ACTION,
                        format!("variable `{n}` is not bound by the rule"),
                        path[0].span,
                    )
                    .with_primary_message("never bound")
                    .with_help(format!(
                        "bind it with a term such as `{n}:select` or `<object({n})>`"
                    )),
                );
            }
        }
    }
}
