//! The document's diagnostics: every finding placed in the document, so an editor that
//! shows one file still sees problems of the files it uses.

use crate::Analysis;
use robotc_diagnostics::{Diagnostic, Severity, Span};

/// A diagnostic as the document shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct DocDiagnostic {
    /// Where in the document: the diagnostic's own place, or for a problem in a used
    /// file the `use` that brought the file in (the document's start if none did).
    pub span: Span,
    pub severity: Severity,
    pub code: &'static str,
    /// The message with the primary label, the notes and the help line, one a line.
    pub message: String,
    /// Other places worth showing (in any file), each with what it is.
    pub related: Vec<(Span, String)>,
}

impl Analysis {
    /// What loading and symbolic checking found, placed in the document.
    pub fn diagnostics(&self) -> Vec<DocDiagnostic> {
        self.place(&self.input.diagnostics)
    }

    /// Places other findings (geometric verification's) in the document.
    pub fn place(&self, found: &[Diagnostic]) -> Vec<DocDiagnostic> {
        found.iter().map(|d| self.place_one(d)).collect()
    }

    fn place_one(&self, d: &Diagnostic) -> DocDiagnostic {
        let doc = self.doc();
        // A diagnostic about no place in the sources is shown at the document's start.
        let primary = d.primary_span().unwrap_or(Span::new(doc, 0, 0));
        let mut message = d.message.clone();
        let span = if primary.file == doc {
            primary
        } else {
            let map = self.map();
            let lc = map.line_col(primary);
            let name = map.try_get(primary.file).map_or("?", |f| f.name.as_str());
            message = format!("{name}:{}:{}: {message}", lc.line, lc.column);
            self.input
                .origins
                .get(&primary.file)
                .copied()
                .unwrap_or(Span::new(doc, 0, 0))
        };
        if let Some(label) = d.labels.iter().find(|l| l.primary) {
            if !label.message.is_empty() {
                message.push('\n');
                message.push_str(&label.message);
            }
        }
        for note in &d.notes {
            message.push_str("\nnote: ");
            message.push_str(note);
        }
        if let Some(help) = &d.help {
            message.push_str("\nhelp: ");
            message.push_str(help);
        }
        let mut related: Vec<(Span, String)> = d
            .labels
            .iter()
            .filter(|l| !l.primary)
            .map(|l| {
                let what = if l.message.is_empty() {
                    "related".to_string()
                } else {
                    l.message.clone()
                };
                (l.span, what)
            })
            .collect();
        if primary.file != doc {
            related.insert(0, (primary, d.message.clone()));
        }
        DocDiagnostic {
            span,
            severity: d.severity,
            code: d.code.0,
            message,
            related,
        }
    }
}
