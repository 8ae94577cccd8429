//! How every command prints its diagnostics: the one place that chooses between
//! `--format human` (ariadne snippets on standard error, coloured on a terminal unless
//! `NO_COLOR` is set) and `--format json` (docs/diagnostics.md, *Output*). Both go through
//! [`robotc_diagnostics::render_human`] and [`robotc_diagnostics::to_json`].

use robotc_diagnostics::{render_human, to_json, Diagnostic, SourceMap};
use std::io::Write;

/// The `--format` of the diagnostics.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// Text for people on standard error.
    #[default]
    Human,
    /// JSON for scripts.
    Json,
}

/// Where and how a command prints its diagnostics.
#[derive(Copy, Clone, Debug)]
pub struct Reporter {
    pub format: Format,
    /// Colour in the human form (ignored for JSON).
    pub color: bool,
}

impl Reporter {
    /// A reporter for this process: colour only on a terminal and without `NO_COLOR`.
    pub fn new(format: Format) -> Reporter {
        Reporter {
            format,
            color: crate::driver::use_color(),
        }
    }

    /// The diagnostics as this reporter writes them: the human text, or one JSON array
    /// (pretty-printed for `check`'s standard output, one line elsewhere).
    pub fn text(&self, diags: &[Diagnostic], map: &SourceMap) -> String {
        match self.format {
            Format::Human => render_human(diags, map, self.color),
            Format::Json => to_json_line(diags, map),
        }
    }

    /// Prints a batch of diagnostics on standard error: the human text, or (JSON) one line
    /// holding one array. An empty batch prints nothing.
    pub fn print(&self, diags: &[Diagnostic], map: &SourceMap) {
        if diags.is_empty() {
            return;
        }
        let text = self.text(diags, map);
        let _ = anstream::stderr().write_all(text.as_bytes());
    }

    /// `robotc check`'s report: with JSON, the array of each file pretty-printed on
    /// standard output (every file's, also an empty one); human text on standard error.
    pub fn print_check(&self, diags: &[Diagnostic], map: &SourceMap) {
        match self.format {
            Format::Human => self.print(diags, map),
            Format::Json => println!("{}", to_json(diags, map)),
        }
    }
}

/// The JSON array of [`to_json`] on one line, with a line break.
fn to_json_line(diags: &[Diagnostic], map: &SourceMap) -> String {
    let list: Vec<serde_json::Value> = robotc_diagnostics::capped(diags)
        .iter()
        .map(|d| robotc_diagnostics::to_json_value(d, map))
        .collect();
    serde_json::to_string(&list).unwrap_or_else(|_| "[]".into()) + "\n"
}
