//! What the session engine answers: typed replies, one per line of meaning. The engine
//! never formats for a screen; its front ends each render the same replies — the terminal
//! and the `--events` protocol print [`Reply::text`], `robotc repl --format json` prints
//! each reply as a JSON object (its `kind` and fields, [`Reply::to_json`]), and `robotc
//! serve` logs them under [`Reply::log_kind`] and returns both forms. docs/repl.md
//! (*Replies*) is the contract.

use robotc_diagnostics::{Diagnostic, Severity, SourceMap};
use serde::Serialize;

/// One reply of the engine.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Reply {
    /// A command was verified and joined the queue at `position` (1-based).
    Queued { position: usize, text: String },
    /// What an `any KIND` of the queued command chose, and the candidates verification
    /// passed over (with why).
    Choice {
        of_kind: String,
        chosen: String,
        passed_over: Vec<String>,
    },
    /// A command was verified and refused; the diagnostics follow as their own replies.
    Rejected { text: String, queue_len: usize },
    /// One diagnostic of a rejection or of code generation. `at` is its place
    /// (`file:line:column`), absent for the command's own text.
    Diagnostic {
        severity: Severity,
        code: String,
        message: String,
        at: Option<String>,
        help: Option<String>,
        notes: Vec<String>,
    },
    /// A request its target cannot support (the lexicon's verbs).
    Refused { reason: String },
    /// Input that fits nothing the grammar knows.
    NotUnderstood { reason: String },
    /// A clarification question: the user's next input answers it.
    Question { text: String },
    /// Malformed input (the session is unchanged).
    Error { message: String },
    /// A step of a running execution is done.
    Progress {
        done: usize,
        total: usize,
        step: String,
    },
    /// A vendor program file made from the queue (`execute rapid`).
    Code { file: String, contents: String },
    /// Any other answer: listings, the world, help, the run's start and end.
    Info { text: String },
}

impl Reply {
    /// An informational reply.
    pub fn info(text: impl Into<String>) -> Reply {
        Reply::Info { text: text.into() }
    }

    /// A malformed-input reply.
    pub fn error(message: impl Into<String>) -> Reply {
        Reply::Error {
            message: message.into(),
        }
    }

    /// A diagnostic as a reply; its place is named unless it is in a command's own text
    /// (a file of `map` named `queued command N`) or in no file.
    pub fn diagnostic(d: &Diagnostic, map: &SourceMap) -> Reply {
        let at = d
            .primary_span()
            .and_then(|span| Some((span, map.try_get(span.file)?)))
            .filter(|(_, f)| !f.name.starts_with(COMMAND_FILE))
            .map(|(span, _)| map.location(span));
        Reply::Diagnostic {
            severity: d.severity,
            code: d.code.0.to_string(),
            message: d.message.clone(),
            at,
            help: d.help.clone(),
            notes: d.notes.clone(),
        }
    }

    /// The reply as the terminal prints it (possibly several lines).
    pub fn text(&self) -> String {
        match self {
            Reply::Queued { position, text } => format!("queued {position}: {text}"),
            Reply::Choice {
                of_kind,
                chosen,
                passed_over,
            } => {
                let mut s = format!("  any {of_kind}: {chosen}");
                if !passed_over.is_empty() {
                    s.push_str(&format!(" (passed over: {})", passed_over.join("; ")));
                }
                s
            }
            Reply::Rejected { text, queue_len } => format!(
                "rejected: {} (the queue is unchanged, {queue_len} command{})",
                cut(text),
                if *queue_len == 1 { "" } else { "s" }
            ),
            Reply::Diagnostic {
                severity,
                code,
                message,
                at,
                help,
                notes,
            } => {
                let mut s = format!(
                    "  {}[{code}]: {}",
                    match severity {
                        Severity::Error => "error",
                        Severity::Warning => "warning",
                    },
                    cut(message)
                );
                if let Some(at) = at {
                    s.push_str(&format!("\n    at {at}"));
                }
                if let Some(h) = help {
                    s.push_str(&format!("\n    help: {h}"));
                }
                for n in notes {
                    s.push_str(&format!("\n    note: {n}"));
                }
                s
            }
            Reply::Refused { reason } => format!("refused: {reason}"),
            Reply::NotUnderstood { reason } => format!("not understood: {}", cut(reason)),
            Reply::Question { text } => format!("? {text}"),
            Reply::Error { message } => format!("error: {}", cut(message)),
            Reply::Progress { done, total, step } => format!("  done {done}/{total}: {step}"),
            Reply::Code { file, contents } => {
                let mut s = format!("--- {file} ---");
                for l in contents.lines() {
                    s.push('\n');
                    s.push_str(l);
                }
                s
            }
            Reply::Info { text } => text.clone(),
        }
    }

    /// The class of `robotc serve`'s log entry (`{seq, kind, text}`), by which the page
    /// colours it: `queued`; `rejected` for a rejection, a refusal and input not
    /// understood; `error` for malformed input and an error diagnostic; `question`; `reply`
    /// for everything else.
    pub fn log_kind(&self) -> &'static str {
        match self {
            Reply::Queued { .. } => "queued",
            Reply::Rejected { .. } | Reply::Refused { .. } | Reply::NotUnderstood { .. } => {
                "rejected"
            }
            Reply::Error { .. } => "error",
            Reply::Diagnostic {
                severity: Severity::Error,
                ..
            } => "error",
            Reply::Question { .. } => "question",
            _ => "reply",
        }
    }

    /// The reply as the JSON object of docs/repl.md (*Replies*): `kind` and the variant's
    /// fields.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_else(|_| serde_json::json!({"kind": "info"}))
    }
}

/// The most characters of an input a text reply echoes: past it the middle is cut (the
/// start says what it was, the end why it was not taken). JSON replies keep it whole.
pub const MAX_ECHO_CHARS: usize = 320;

/// `text` with its middle cut when it is longer than [`MAX_ECHO_CHARS`].
fn cut(text: &str) -> std::borrow::Cow<'_, str> {
    let n = text.chars().count();
    if n <= MAX_ECHO_CHARS {
        return text.into();
    }
    let (head, tail) = (MAX_ECHO_CHARS * 2 / 3, MAX_ECHO_CHARS / 3);
    let start: String = text.chars().take(head).collect();
    let end: String = text.chars().skip(n - tail).collect();
    format!("{start} … ({} characters cut) … {end}", n - head - tail).into()
}

/// The text lines of replies, as the terminal prints them.
pub fn lines(replies: &[Reply]) -> Vec<String> {
    replies
        .iter()
        .flat_map(|r| r.text().lines().map(String::from).collect::<Vec<_>>())
        .collect()
}

/// The source-map name prefix of a command's own text (`queued command 3`).
pub(crate) const COMMAND_FILE: &str = "queued command ";
