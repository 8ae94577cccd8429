//! The one diagnostic type of robotc.
//!
//! Diagnostics are data: every pass returns them next to its result, and rendering (ariadne
//! for terminals, JSON for `--format json`, LSP conversion in the language server) is
//! separate. Every diagnostic carries a stable code from [`registry`].

pub mod docs;
mod fix_examples;
pub mod registry;
mod render;
mod source;
pub mod suggest;

pub use registry::{lookup, Code, CodeInfo, CODES};
pub use render::{capped, render_human, set_limit, to_json, to_json_value, DIAGNOSTICS_PER_FILE};
pub use source::{FileId, LineCol, SourceFile, SourceMap, Span};
pub use suggest::did_you_mean;

use serde::Serialize;

/// How bad a diagnostic is. Errors make `robotc check` exit 1; warnings do not.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
}

/// A labelled source span: the primary label says where, secondary ones say why.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
    pub primary: bool,
}

/// One finding of the compiler. Most point into a source file (their primary label);
/// some concern no place in any file (a dictionary that cannot be read, a robot model name
/// on the command line) and have no primary label: [`Diagnostic::primary_span`] is `None`
/// and the renderers print them without a snippet.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub code: Code,
    pub message: String,
    pub labels: Vec<Label>,
    pub notes: Vec<String>,
    pub help: Option<String>,
}

impl Diagnostic {
    /// An error at `span`, or (with `None`) an error about no place in the sources.
    pub fn error(code: Code, message: impl Into<String>, span: impl Into<Option<Span>>) -> Self {
        Self::new(Severity::Error, code, message, span.into())
    }

    /// A warning at `span`, or (with `None`) a warning about no place in the sources.
    pub fn warning(code: Code, message: impl Into<String>, span: impl Into<Option<Span>>) -> Self {
        Self::new(Severity::Warning, code, message, span.into())
    }

    fn new(severity: Severity, code: Code, message: impl Into<String>, span: Option<Span>) -> Self {
        Diagnostic {
            severity,
            code,
            message: message.into(),
            labels: span
                .map(|span| Label {
                    span,
                    message: String::new(),
                    primary: true,
                })
                .into_iter()
                .collect(),
            notes: Vec::new(),
            help: None,
        }
    }

    /// Sets the message shown under the primary span (nothing without one).
    pub fn with_primary_message(mut self, message: impl Into<String>) -> Self {
        if let Some(l) = self.labels.iter_mut().find(|l| l.primary) {
            l.message = message.into();
        }
        self
    }

    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: false,
        });
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn with_help_opt(mut self, help: Option<String>) -> Self {
        if help.is_some() {
            self.help = help;
        }
        self
    }

    /// Where the diagnostic is, if it is anywhere in the sources.
    pub fn primary_span(&self) -> Option<Span> {
        self.labels.iter().find(|l| l.primary).map(|l| l.span)
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}
