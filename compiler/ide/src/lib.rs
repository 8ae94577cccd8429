//! Editor features over one checked document: hover, completion, go to definition, find
//! references, rename, document symbols and the document's diagnostics.
//!
//! Architecture invariant: this crate is pure and protocol-free. It takes a checked
//! program (loaded by the caller, who does the IO) and answers in byte offsets and
//! [`Span`]s; the language server (`src/lsp.rs`) converts positions, URIs and message
//! types. Names are never resolved here: every answer about a name reads sema's
//! [`NameTable`], where each occurrence points at the thing it names by a typed id.

mod complete;
mod diagnostics;
mod hover;
mod navigate;
mod symbols;

pub use complete::{Completion, CompletionKind};
pub use diagnostics::DocDiagnostic;
pub use hover::HoverInfo;
pub use navigate::{RenameError, TextEdit};
pub use symbols::{Symbol, SymbolKind};

use robotc_diagnostics::{Diagnostic, FileId, SourceMap, Span};
use robotc_sema::ir::Ir;
use robotc_sema::model::Program;
use robotc_sema::names::NameTable;
use robotc_syntax::ast;
use robotc_syntax::lexer::Spanned;
use std::collections::HashMap;
use std::sync::OnceLock;

/// A checked document with the files it uses, as the caller loaded them.
pub struct Input {
    /// The document's file in `map`.
    pub doc: FileId,
    pub map: SourceMap,
    /// Every parsed file (the stdlib included), and whether it is the stdlib's.
    pub files: Vec<(FileId, ast::File, bool)>,
    pub program: Program,
    pub ir: Ir,
    /// What loading and checking found, in any file.
    pub diagnostics: Vec<Diagnostic>,
    /// For each file other than the document, the `use` in the document that brought it.
    pub origins: HashMap<FileId, Span>,
}

/// Everything the features need about one revision of a document.
pub struct Analysis {
    input: Input,
    /// The document's tokens, lexed when a feature first asks (hover and completion do;
    /// an edit's diagnostics never do, and 10 000 lines of tokens are about 6 MB).
    tokens: OnceLock<Vec<Spanned>>,
    names: NameTable,
}

impl Analysis {
    pub fn new(input: Input) -> Analysis {
        let names = NameTable::build(input.files.iter().map(|(_, f, _)| f), &input.program);
        Analysis {
            input,
            tokens: OnceLock::new(),
            names,
        }
    }

    /// The document's tokens (lexed on the first call).
    fn tokens(&self) -> &[Spanned] {
        self.tokens
            .get_or_init(|| match self.input.map.try_get(self.input.doc) {
                Some(f) => robotc_syntax::lexer::lex(&f.text, self.input.doc, &mut Vec::new()),
                None => Vec::new(),
            })
    }

    /// An analysis that knows nothing (the compiler could not check the text).
    pub fn empty() -> Analysis {
        Analysis::new(Input {
            doc: FileId(u32::MAX),
            map: SourceMap::new(),
            files: Vec::new(),
            program: Program::default(),
            ir: Ir::default(),
            diagnostics: Vec::new(),
            origins: HashMap::new(),
        })
    }

    pub fn doc(&self) -> FileId {
        self.input.doc
    }

    pub fn program(&self) -> &Program {
        &self.input.program
    }

    pub fn ir(&self) -> &Ir {
        &self.input.ir
    }

    pub fn map(&self) -> &SourceMap {
        &self.input.map
    }

    pub fn names(&self) -> &NameTable {
        &self.names
    }

    /// Whether checking found no error: geometric verification may run.
    pub fn symbolically_sound(&self) -> bool {
        !self.input.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The text of a loaded file.
    pub fn file_text(&self, file: FileId) -> Option<&str> {
        self.input.map.try_get(file).map(|f| f.text.as_str())
    }

    /// Whether a file is one of the stdlib's.
    fn is_stdlib(&self, file: FileId) -> bool {
        self.input
            .files
            .iter()
            .any(|(id, _, std)| *id == file && *std)
    }

    fn skill_decl(&self, name: &str) -> Option<(FileId, &ast::SkillDecl)> {
        self.input.files.iter().find_map(|(id, f, _)| {
            f.items.iter().find_map(|i| match i {
                ast::Item::Skill(s) if s.name.name == name => Some((*id, s)),
                _ => None,
            })
        })
    }

    fn doc_ast(&self) -> Option<&ast::File> {
        self.input
            .files
            .iter()
            .find(|(id, _, _)| *id == self.input.doc)
            .map(|(_, f, _)| f)
    }

    fn doc_span(&self, start: usize, end: usize) -> Span {
        Span::new(self.input.doc, start, end)
    }
}
