//! Hover: what a name under the cursor is, from the program the checker built.

use crate::Analysis;
use robotc_diagnostics::Span;
use robotc_sema::ir::Ir;
use robotc_sema::model::{Category, LocalPose, Parent, Program};
use robotc_sema::names::{Def, LocalRole};
use robotc_syntax::ast;
use robotc_syntax::lexer::Tok;

/// What hover shows: Markdown text about the word at `span`.
#[derive(Clone, Debug, PartialEq)]
pub struct HoverInfo {
    pub markdown: String,
    pub span: Span,
}

impl Analysis {
    /// Hover at a byte offset of the document; `verified` is the IR after geometric
    /// verification, when it is done (hover on a statement then says what it found).
    pub fn hover(&self, offset: usize, verified: Option<&Ir>) -> Option<HoverInfo> {
        let offset = offset.min(u32::MAX as usize) as u32;
        let ir = verified.unwrap_or(self.ir());
        if let Some(occ) = self.names.at(self.doc(), offset) {
            let mut markdown = hover_def(self, occ.def)?;
            if let Some(ir) = verified {
                markdown += &reachability(self, ir, offset);
            }
            if let Some((_, states)) = path_states(self, ir, offset) {
                markdown += &format!("\n\n{states}");
            }
            return Some(HoverInfo {
                markdown,
                span: occ.span,
            });
        }
        // Words the name table does not hold: units and motion primitives.
        let at = offset as usize;
        let word = self
            .tokens()
            .iter()
            .find(|(s, _, e)| *s <= at && at <= *e && s < e)
            .and_then(|(start, tok, end)| {
                let markdown = match tok {
                    Tok::Unit(u) => {
                        let unit = robotc_units::unit(u)?;
                        format!(
                            "unit `{}`: {} ({} in SI units)",
                            unit.name,
                            unit.dimension.describe(),
                            num(unit.to_si)
                        )
                    }
                    Tok::Ident(w) => primitive_doc(w)?.to_string(),
                    _ => return None,
                };
                Some(HoverInfo {
                    markdown,
                    span: self.doc_span(*start, *end),
                })
            });
        if word.is_some() {
            return word;
        }
        // Anywhere else in a statement of a task (`set lamp`, `pulse next_part 200 ms`):
        // the statement's state on each path.
        let (span, markdown) = path_states(self, ir, offset)?;
        Some(HoverInfo { markdown, span })
    }
}

/// At most this many paths are listed in a hover; the rest are counted.
const HOVER_PATHS: usize = 8;

/// The symbolic state after the task statement under the cursor on each path that runs it
/// (a statement inside or after a branch on the cell's inputs: docs/language.md, *Branches
/// and bounded loops*), each path named as `check` names it ("when part_good is false at
/// line 27"): what every path has once, then what each path has besides. `None` outside a
/// statement of a task with branches; the statement's span and the Markdown.
fn path_states(a: &Analysis, ir: &Ir, offset: u32) -> Option<(Span, String)> {
    let p = a.program();
    let inside = |s: &Span| s.file == a.doc() && s.start <= offset && offset <= s.end;
    // The innermost statement around the cursor (a call of a task holds its steps' spans
    // only when they are in this document).
    let (task, span) = ir
        .tasks
        .iter()
        .flat_map(|t| t.steps.iter().map(move |s| (t, s.span)))
        .filter(|(_, s)| inside(s))
        .min_by_key(|(_, s)| s.end - s.start)?;
    if task.branches.is_empty() {
        return None;
    }
    let steps: Vec<_> = task.steps.iter().filter(|s| s.span == span).collect();
    let states: Vec<(Option<String>, Vec<String>)> = steps
        .iter()
        .map(|s| {
            let path = robotc_sema::print::path_text(p, a.map(), &task.branches, &s.guard);
            (path, robotc_sema::print::world(p, &s.post))
        })
        .collect();
    let common: Vec<&String> = states[0]
        .1
        .iter()
        .filter(|l| states.iter().all(|(_, w)| w.contains(l)))
        .collect();
    let quoted = |lines: &[&String]| {
        lines
            .iter()
            .map(|l| format!("- `{l}`"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let mut md = match (states.len(), &states[0].0) {
        // After branches whose arms left one world: one state for every path.
        (1, None) => "**After this statement**, the same on every path\n\n".to_string(),
        (1, Some(_)) => "**After this statement**, on the one path that runs it\n\n".to_string(),
        (n, _) => format!("**After this statement**, on each of the {n} paths that run it\n\n"),
    };
    if states.len() == 1 {
        let lines: Vec<&String> = states[0].1.iter().collect();
        if let Some(path) = &states[0].0 {
            md += &format!("{path}:\n");
        }
        md += &quoted(&lines);
        return Some((span, md));
    }
    if common.len() == states[0].1.len() && states.iter().all(|(_, w)| w.len() == common.len()) {
        // A loop's iterations that leave the world as they found it: one state, the
        // paths listed.
        md = format!(
            "**After this statement**, the same on each of the {} paths that run it\n\n{}\n\nthe paths:",
            states.len(),
            quoted(&common)
        );
        for (path, _) in states.iter().take(HOVER_PATHS) {
            md += &format!("\n- {}", path.as_deref().unwrap_or("on every path"));
        }
        if states.len() > HOVER_PATHS {
            md += &format!("\n- … and {} more", states.len() - HOVER_PATHS);
        }
        return Some((span, md));
    }
    if !common.is_empty() {
        md += &format!("on every one of them:\n{}", quoted(&common));
    }
    for (path, world) in states.iter().take(HOVER_PATHS) {
        let own: Vec<&String> = world.iter().filter(|l| !common.contains(l)).collect();
        md += &format!(
            "\n\n{}:\n{}",
            path.as_deref().unwrap_or("on every path"),
            if own.is_empty() {
                "- nothing besides".to_string()
            } else {
                quoted(&own)
            }
        );
    }
    if states.len() > HOVER_PATHS {
        md += &format!("\n\n… and {} more paths", states.len() - HOVER_PATHS);
    }
    Some((span, md))
}

fn num(v: f64) -> String {
    let r = (v * 1000.0).round() / 1000.0;
    let r = if r == 0.0 { 0.0 } else { r }; // no `-0`
    format!("{r}")
}

fn pose_text(pose: &LocalPose) -> String {
    let mm: Vec<String> = pose.xyz.iter().map(|v| num(v * 1000.0)).collect();
    let deg: Vec<String> = pose.rpy.iter().map(|v| num(v.to_degrees())).collect();
    format!("at [{}] mm rot [{}] deg", mm.join(", "), deg.join(", "))
}

fn parent_text(p: &Program, parent: Parent) -> String {
    match parent {
        Parent::World => "in the cell".into(),
        Parent::Object(o) => format!("on `{}`", p.objects[o].name),
        Parent::Slot(s) => format!("in `{}`", p.slot_path(s)),
    }
}

fn kind_chain(p: &Program, mut k: usize) -> String {
    let mut names = vec![p.kinds[k].name.clone()];
    while let Some(parent) = p.kinds[k].parent {
        names.push(p.kinds[parent].name.clone());
        k = parent;
    }
    names.join(" → ")
}

pub(crate) fn signature(s: &ast::SkillDecl) -> String {
    let params: Vec<String> = s
        .params
        .iter()
        .map(|p| {
            let ty: Vec<&str> = p.ty.alternatives.iter().map(|a| a.name.as_str()).collect();
            match &p.label {
                Some(l) => format!("{} {}: {}", l.name, p.name.name, ty.join(" | ")),
                None => format!("{}: {}", p.name.name, ty.join(" | ")),
            }
        })
        .collect();
    format!("skill {}({})", s.name.name, params.join(", "))
}

/// What hover says about a motion primitive.
pub(crate) fn primitive_doc(name: &str) -> Option<&'static str> {
    Some(match name {
        "approach" => "`approach T [by D]`: joint move to `D` before target `T` (default: the grasp's approach distance)",
        "joint" => "`joint to T [speed S]`: joint-interpolated move",
        "linear" => "`linear to T [speed S]`: straight-line move of the TCP",
        "guarded" => "`guarded linear to T until F [speed S]`: linear move that stops at contact force `F`",
        "wait" => "`wait D` pauses; `wait force F timeout D` waits until the external force exceeds `F` (handover)",
        "rotate" => "`rotate A torque TQ`: turn the tool by `A` with a torque limit (screwing)",
        "retract" => "`retract [D]`: move back along the tool axis (default 50 mm)",
        "open" => "`open`: open the gripper",
        "close" => "`close`: close the gripper",
        "attach" => "`attach o`: `o` moves with the gripper from now on",
        "detach" => "`detach o`: `o` stays where it is released",
        _ => return None,
    })
}

fn code_block(text: &str) -> String {
    format!("```robo\n{text}\n```")
}

/// What geometric verification found for the task statement under the cursor: each of its
/// motions, reached or not.
fn reachability(a: &Analysis, verified: &Ir, offset: u32) -> String {
    let mut steps = verified
        .tasks
        .iter()
        .flat_map(|t| &t.steps)
        .filter(|s| s.span.file == a.doc() && s.span.start <= offset && offset <= s.span.end);
    let mut lines = Vec::new();
    // One statement may run several times (loops); its first run is enough here.
    if let Some(step) = steps.next() {
        for m in &step.motions {
            let kind = serde_json::to_value(&m.motion)
                .ok()
                .and_then(|j| j["kind"].as_str().map(str::to_string))
                .unwrap_or_else(|| "motion".into());
            lines.push(match &m.solution {
                Some(s) => {
                    let deg: Vec<String> =
                        s.joints_rad.iter().map(|j| num(j.to_degrees())).collect();
                    format!(
                        "- `{kind}` ({}): reachable, joints [{}] deg, {} samples checked",
                        m.skill,
                        deg.join(", "),
                        s.samples_checked
                    )
                }
                None => format!("- `{kind}` ({}): no target to solve", m.skill),
            });
        }
    }
    if lines.is_empty() {
        return String::new();
    }
    format!("\n\n**Geometric verification**\n\n{}", lines.join("\n"))
}

fn hover_def(a: &Analysis, def: Def) -> Option<String> {
    let p = a.program();
    Some(match def {
        Def::Object(o) => {
            let o = p.objects.get(o)?;
            {
                let kind = &p.kinds[o.kind];
                let mut s = code_block(&format!(
                    "object {}: {} ({})",
                    o.name,
                    kind.name,
                    if o.human { "human" } else { o.category.name() }
                ));
                s += &format!(
                    "\n\n{}, {} relative to it",
                    parent_text(p, o.parent),
                    pose_text(&o.offset)
                );
                s += &format!("\n\nkind: {}", kind_chain(p, o.kind));
                if let Some(size) = o.props.size {
                    let mm: Vec<String> = size.iter().map(|v| num(v * 1000.0)).collect();
                    s += &format!(" · size [{}] mm", mm.join(", "));
                }
                if let Some(m) = o.props.mass {
                    s += &format!(" · mass {} kg", num(m));
                }
                if let Some(pitch) = o.props.pitch {
                    s += &format!(" · thread pitch {} mm", num(pitch * 1000.0));
                }
                if o.stackable() {
                    s += " · stackable";
                }
                if let Some(l) = &o.props.label {
                    s += &format!(" · label \"{l}\"");
                }
                s += &format!("\n\n{}", o.category.rule());
                s
            }
        }
        Def::Robot(r) => {
            let r = p.robots.get(r)?;
            {
                let mut s = code_block(&format!("robot {}: {}", r.name, r.model));
                s += &format!("\n\nbase {}", pose_text(&r.base));
                if let Some(t) = &r.tool {
                    s += &format!("\n\ntool `{}`: {}", t.name, t.model);
                }
                s
            }
        }
        Def::Tool(r) => {
            let r = p.robots.get(r)?;
            let t = r.tool.as_ref()?;
            {
                let mut s = code_block(&format!("tool {}: {}", t.name, t.model));
                s += &format!(
                    "\n\non robot `{}` · tcp {} · mass {} kg",
                    r.name,
                    pose_text(&t.tcp),
                    num(t.mass)
                );
                for sig in &t.signals {
                    s += &format!("\n\nsignal `{}`: {} {}", sig.name, sig.direction, sig.index);
                }
                s
            }
        }
        Def::Signal(id) => {
            let sig = p.signals.get(id)?;
            let mut s = code_block(&format!("signal {}: {}", sig.name, sig.declared()));
            s += if sig.output {
                "\n\nan output of the cell: the program sets it"
            } else {
                "\n\nan input of the cell: the program reads it"
            };
            s
        }
        Def::Region(r) => {
            let r = p.regions.get(r)?;
            {
                let mut s = code_block(&format!("region {}", r.name));
                let mm: Vec<String> = r.extent.iter().map(|v| num(v * 1000.0)).collect();
                s += &format!(
                    "\n\n{}, {} · size [{}] mm",
                    parent_text(p, r.parent),
                    pose_text(&r.center),
                    mm.join(", ")
                );
                s
            }
        }
        Def::Slot(id) => {
            let sl = p.slots.get(id)?;
            let owner = &p.objects.get(sl.owner)?.name;
            let mut s = code_block(&format!("slot {}.{}", owner, sl.name));
            s += &format!("\n\n{} relative to `{owner}`", pose_text(&sl.pose));
            let held: Vec<&str> = p
                .objects
                .iter()
                .filter(|x| x.parent == Parent::Slot(id))
                .map(|x| x.name.as_str())
                .collect();
            s += &if held.is_empty() {
                "\n\nempty at the start".to_string()
            } else {
                format!("\n\nholds `{}` at the start", held.join("`, `"))
            };
            s
        }
        Def::KindSlot(kind, slot) => {
            let k = p.kinds.get(kind)?;
            let sl = k.props.slots.get(slot)?;
            format!(
                "{}\n\n{} relative to each `{}`",
                code_block(&format!("slot {}", sl.name)),
                k.name,
                pose_text(&sl.pose)
            )
        }
        Def::Kind(id) => {
            let k = p.kinds.get(id)?;
            let name = &k.name;
            if k.parent.is_none() {
                let rule = Category::from_name(name).map_or(
                    "the operator of a handover: it cannot be picked",
                    Category::rule,
                );
                return Some(format!(
                    "{}\n\n{rule}",
                    code_block(&format!("{name}  // category"))
                ));
            }
            let count = p.objects.iter().filter(|o| p.kind_is(o.kind, id)).count();
            let mut s = code_block(&format!(
                "kind {}: {}",
                k.name,
                k.parent.map_or("?", |x| p.kinds[x].name.as_str())
            ));
            s += &format!(
                "\n\n{} · category {} · {count} object{}",
                kind_chain(p, id),
                k.category.name(),
                if count == 1 { "" } else { "s" }
            );
            if let Some(size) = k.props.size {
                let mm: Vec<String> = size.iter().map(|v| num(v * 1000.0)).collect();
                s += &format!(" · size [{}] mm", mm.join(", "));
            }
            if let Some(m) = k.props.mass {
                s += &format!(" · mass {} kg", num(m));
            }
            if let Some(pitch) = k.props.pitch {
                s += &format!(" · thread pitch {} mm", num(pitch * 1000.0));
            }
            if k.props.stackable == Some(true) {
                s += " · stackable";
            }
            s
        }
        Def::Skill(id) => {
            let name = &p.skills.get(id)?.name;
            let (file, decl) = a.skill_decl(name)?;
            let text = a.file_text(file).unwrap_or("");
            let snippet = |span: Span| text.get(span.range()).unwrap_or("").trim().to_string();
            let mut lines = vec![signature(decl)];
            for item in &decl.body {
                match item {
                    ast::SkillItem::Requires(c, _) => {
                        lines.push(format!("    requires {}", snippet(c.span())))
                    }
                    ast::SkillItem::Ensures(c, _) => {
                        lines.push(format!("    ensures {}", snippet(c.span())))
                    }
                    ast::SkillItem::Stmt(_) => {}
                }
            }
            let from_std = p.skills[id].from_stdlib;
            let mut s = code_block(&lines.join("\n"));
            if from_std {
                s += "\n\nfrom the standard library";
            }
            s
        }
        Def::Task(id) => {
            let t = p.tasks.get(id)?;
            let mut s = code_block(&format!("task {}", t.name));
            if let Some(ir) = a.ir().tasks.iter().find(|x| x.name == t.name) {
                let motions: usize = ir.steps.iter().map(|s| s.motions.len()).sum();
                let solved: usize = ir
                    .steps
                    .iter()
                    .flat_map(|s| &s.motions)
                    .filter(|m| m.solution.is_some())
                    .count();
                s += &format!(
                    "\n\n{} skill step{}, {motions} motion{}, verified from the cell's initial state",
                    ir.steps.len(),
                    if ir.steps.len() == 1 { "" } else { "s" },
                    if motions == 1 { "" } else { "s" },
                );
                if solved > 0 {
                    s += &format!(" · {solved} of {motions} motions have a joint solution");
                }
            }
            s
        }
        Def::Fact(id) => {
            let f = p.facts.get(id)?;
            format!(
                "{}\n\na user relation with {} argument{}",
                code_block(&format!("fact {}", f.name)),
                f.arity,
                if f.arity == 1 { "" } else { "s" }
            )
        }
        Def::Grammar(id) => {
            let g = p.grammars.get(id)?;
            format!(
                "{}\n\n{} rules",
                code_block(&format!("grammar {}", g.name.name)),
                g.rules.len()
            )
        }
        Def::Rule(grammar, rule) => {
            let g = p.grammars.get(grammar)?;
            let r = g.rules.get(rule)?;
            let (grammar, rule) = (&g.name.name, &r.name.name);
            let params: Vec<&str> = r.params.iter().map(|p| p.name.as_str()).collect();
            let head = if params.is_empty() {
                format!("rule {rule}")
            } else {
                format!("rule {rule}({})", params.join(", "))
            };
            format!(
                "{}\n\nin grammar `{grammar}` · {} alternative{}",
                code_block(&head),
                r.alternatives.len(),
                if r.alternatives.len() == 1 { "" } else { "s" }
            )
        }
        Def::Local(l) => {
            // A skill parameter shows its accepted kinds; other locals just their role.
            let local = a.names().locals.get(l)?;
            match &local.role {
                LocalRole::Parameter { skill, types } => format!(
                    "{}\n\nparameter of skill `{skill}`",
                    code_block(&format!("{}: {}", local.name, types.join(" | "))),
                ),
                LocalRole::Variable => code_block(&local.name) + "\n\nvariable",
            }
        }
    })
}
