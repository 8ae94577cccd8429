//! Go to definition, find references and rename: all read the name table.

use crate::Analysis;
use robotc_diagnostics::Span;
use robotc_sema::names::{Def, Occurrence};
use robotc_syntax::lexer::Tok;

/// One replacement of a rename: the text at `span` becomes `new_text`.
#[derive(Clone, Debug, PartialEq)]
pub struct TextEdit {
    pub span: Span,
    pub new_text: String,
}

/// Why a rename is refused.
#[derive(Clone, Debug, PartialEq)]
pub enum RenameError {
    /// The cursor is not on a name the program declares.
    NoName,
    /// The thing is declared by the stdlib or built in (categories, `top`): renaming it
    /// would mean editing files the user does not own.
    NotInUserSource(String),
    /// The thing is declared by a clause that names many things at once (a slot grid, a
    /// `stackable` object's `top`): renaming one of them cannot be written.
    DeclaredByGroup(String),
    /// The new name is not one identifier (empty, a keyword, a unit, punctuation).
    NotAnIdentifier(String),
    /// The new name already names something of the program.
    Taken(String),
}

impl std::fmt::Display for RenameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenameError::NoName => write!(f, "there is no name to rename here"),
            RenameError::NotInUserSource(n) => {
                write!(f, "`{n}` is built in or from the standard library")
            }
            RenameError::DeclaredByGroup(n) => write!(
                f,
                "`{n}` is declared by a clause that declares several names; rename that clause"
            ),
            RenameError::NotAnIdentifier(n) => write!(f, "`{n}` is not a name"),
            RenameError::Taken(n) => write!(f, "`{n}` already names something in the program"),
        }
    }
}

impl std::error::Error for RenameError {}

impl Analysis {
    fn occurrence_at(&self, offset: usize) -> Option<&Occurrence> {
        let offset = offset.min(u32::MAX as usize) as u32;
        self.names.at(self.doc(), offset)
    }

    /// Where the name at a byte offset of the document is declared (in any loaded file).
    pub fn definition(&self, offset: usize) -> Option<Span> {
        let occ = self.occurrence_at(offset)?;
        self.names.declaration(occ.def)
    }

    /// Every occurrence of the thing named at a byte offset, in any loaded file; with
    /// `include_declaration`, its declaration first.
    pub fn references(&self, offset: usize, include_declaration: bool) -> Vec<Span> {
        let Some(target) = self.occurrence_at(offset) else {
            return Vec::new();
        };
        let mut out: Vec<Span> = self
            .names
            .uses(target.def)
            .filter(|o| include_declaration || !o.is_def)
            .map(|o| o.span)
            .collect();
        if include_declaration {
            // A declaration that is not a name occurrence (a slot grid, `stackable`).
            if let Some(decl) = self.names.declaration(target.def) {
                if !out.contains(&decl) {
                    out.insert(0, decl);
                }
            }
        }
        out.dedup();
        out
    }

    /// The span of the name a rename at this offset would change, or why it cannot.
    pub fn prepare_rename(&self, offset: usize) -> Result<Span, RenameError> {
        let occ = self.occurrence_at(offset).ok_or(RenameError::NoName)?;
        self.renamable(occ.def)?;
        Ok(occ.span)
    }

    /// The edits that rename the thing at a byte offset to `new_name`, in every file that
    /// mentions it. Refused (with the reason) when the result would not mean the same
    /// program with another name.
    pub fn rename(&self, offset: usize, new_name: &str) -> Result<Vec<TextEdit>, RenameError> {
        let occ = *self.occurrence_at(offset).ok_or(RenameError::NoName)?;
        self.renamable(occ.def)?;
        if !is_identifier(new_name) {
            return Err(RenameError::NotAnIdentifier(new_name.to_string()));
        }
        if self.text_of(occ.span) != Some(new_name) && self.is_taken(occ.def, new_name) {
            return Err(RenameError::Taken(new_name.to_string()));
        }
        let mut edits: Vec<TextEdit> = self
            .names
            .uses(occ.def)
            .map(|o| TextEdit {
                span: o.span,
                new_text: new_name.to_string(),
            })
            .collect();
        edits.sort_by_key(|e| (e.span.file, e.span.start));
        edits.dedup();
        Ok(edits)
    }

    fn text_of(&self, span: Span) -> Option<&str> {
        self.file_text(span.file)?.get(span.range())
    }

    fn renamable(&self, def: Def) -> Result<(), RenameError> {
        let decl = self.names.declaration(def);
        let name = decl
            .and_then(|d| self.text_of(d))
            .or_else(|| {
                self.names
                    .uses(def)
                    .next()
                    .and_then(|o| self.text_of(o.span))
            })
            .unwrap_or("?")
            .to_string();
        let Some(decl) = decl else {
            return Err(RenameError::NotInUserSource(name));
        };
        let uses: Vec<&Occurrence> = self.names.uses(def).collect();
        if uses.iter().any(|o| self.is_stdlib(o.span.file)) {
            return Err(RenameError::NotInUserSource(name));
        }
        if !uses.iter().any(|o| o.is_def && o.span == decl) {
            let clause = self.text_of(decl).unwrap_or("?");
            let head = clause.split_whitespace().take(2).collect::<Vec<_>>();
            return Err(RenameError::DeclaredByGroup(if is_identifier(clause) {
                name
            } else {
                head.join(" ")
            }));
        }
        Ok(())
    }

    /// Whether `name` already names something a use of `def` could be confused with.
    fn is_taken(&self, def: Def, name: &str) -> bool {
        let p = self.program();
        match def {
            Def::Local(l) => {
                let Some(local) = self.names.locals.get(l) else {
                    return false;
                };
                self.names
                    .locals
                    .iter()
                    .any(|x| x.scope == local.scope && x.name == name)
                    || p.object_named(name).is_some()
            }
            Def::Slot(s) => p
                .slots
                .get(s)
                .is_some_and(|sl| p.slot_named(sl.owner, name).is_some()),
            Def::KindSlot(k, _) => p
                .kinds
                .get(k)
                .is_some_and(|k| k.props.slots.iter().any(|s| s.name == name)),
            Def::Rule(g, _) => p
                .grammars
                .get(g)
                .is_some_and(|g| g.rules.iter().any(|r| r.name.name == name)),
            _ => {
                p.object_named(name).is_some()
                    || p.robots
                        .iter()
                        .any(|r| r.name == name || r.tool.as_ref().is_some_and(|t| t.name == name))
                    || p.regions.iter().any(|r| r.name == name)
                    || p.kinds.iter().any(|k| k.name == name)
                    || p.skill_named(name).is_some()
                    || p.task_named(name).is_some()
                    || p.facts.iter().any(|f| f.name == name)
                    || p.grammars.iter().any(|g| g.name.name == name)
                    || p.signal_named(name).is_some()
            }
        }
    }
}

/// Whether `text` lexes as exactly one identifier (not a keyword, unit or number).
fn is_identifier(text: &str) -> bool {
    let mut ignored = Vec::new();
    let tokens = robotc_syntax::lexer::lex(text, robotc_diagnostics::FileId(0), &mut ignored);
    let words: Vec<&Tok> = tokens
        .iter()
        .map(|(_, t, _)| t)
        .filter(|t| !matches!(t, Tok::Semi))
        .collect();
    ignored.is_empty() && matches!(words.as_slice(), [Tok::Ident(w)] if w.len() == text.len())
}
