//! Rendering: ariadne for people, JSON for scripts. Every command prints its diagnostics
//! through these two functions (docs/diagnostics.md, *Output*).

use crate::{Diagnostic, Severity, SourceMap};
use ariadne::{Color, Config, IndexType, Label, Report, ReportKind};
use serde_json::{json, Value};
use std::borrow::Cow;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How many diagnostics per file every output shows by default.
pub const DIAGNOSTICS_PER_FILE: usize = 100;

static LIMIT: AtomicUsize = AtomicUsize::new(DIAGNOSTICS_PER_FILE);

/// Sets how many diagnostics per file the renderers show (`None`: all of them), for the
/// whole process: the command line's `--all-diagnostics`.
pub fn set_limit(limit: Option<usize>) {
    LIMIT.store(limit.unwrap_or(usize::MAX), Ordering::Relaxed);
}

/// The diagnostics to show: the first ones of each file up to the limit, in order, and
/// for each file with more, one E0008 at the first left out saying how many.
pub fn capped(diags: &[Diagnostic]) -> Cow<'_, [Diagnostic]> {
    capped_at(diags, LIMIT.load(Ordering::Relaxed))
}

fn capped_at(diags: &[Diagnostic], limit: usize) -> Cow<'_, [Diagnostic]> {
    // Diagnostics without a place count as one file of their own.
    type PerFile = (Option<crate::FileId>, usize, Option<Option<crate::Span>>);
    let mut per_file: Vec<PerFile> = Vec::new();
    let mut keep = Vec::with_capacity(diags.len().min(limit.saturating_mul(2)));
    for (i, d) in diags.iter().enumerate() {
        let span = d.primary_span();
        let file = span.map(|s| s.file);
        let entry = match per_file.iter_mut().find(|(f, ..)| *f == file) {
            Some(e) => e,
            None => {
                per_file.push((file, 0, None));
                per_file.last_mut().expect("just pushed")
            }
        };
        entry.1 += 1;
        if entry.1 <= limit {
            keep.push(i);
        } else if entry.2.is_none() {
            entry.2 = Some(span);
        }
    }
    if keep.len() == diags.len() {
        return Cow::Borrowed(diags);
    }
    let mut out: Vec<Diagnostic> = keep.into_iter().map(|i| diags[i].clone()).collect();
    for (_, n, first_hidden) in per_file {
        if let Some(span) = first_hidden {
            let hidden = n - limit;
            out.push(
                Diagnostic::warning(
                    crate::registry::MORE_DIAGNOSTICS,
                    format!(
                        "{hidden} more diagnostic{} in this file {} not shown",
                        if hidden == 1 { "" } else { "s" },
                        if hidden == 1 { "is" } else { "are" }
                    ),
                    span,
                )
                .with_primary_message("the first left out")
                .with_help("fix the first errors and check again, or pass `--all-diagnostics`"),
            );
        }
    }
    Cow::Owned(out)
}

/// Renders diagnostics for a terminal (or, with `color == false`, as plain text): with a
/// source snippet when the diagnostic has a place in a file of `map`, else as
/// `error[CODE]: message` followed by its `= note:` and `= help:` lines.
pub fn render_human(diags: &[Diagnostic], map: &SourceMap, color: bool) -> String {
    let diags = capped(diags);
    let mut out = Vec::new();
    let sources: Vec<(String, String)> = map
        .files()
        .map(|(_, f)| (f.name.clone(), f.text.clone()))
        .collect();
    let mut cache = ariadne::sources(sources);
    for d in diags.iter() {
        let Some(primary) = d.primary_span().filter(|s| map.try_get(s.file).is_some()) else {
            out.extend(unlocated(d).into_bytes());
            continue;
        };
        if d.labels.iter().any(|l| line_len(map, l.span) > LONG_LINE) {
            out.extend(excerpt(d, primary, map).into_bytes());
            continue;
        }
        let file_name = |span: crate::Span| {
            map.try_get(span.file)
                .map(|f| f.name.clone())
                .unwrap_or_default()
        };
        let kind = match d.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let mut labels: Vec<&crate::Label> = d.labels.iter().collect();
        labels.sort_by_key(|l| (l.span.file, l.span.start, !l.primary));
        let mut report = Report::build(kind, (file_name(primary), clamp(map, primary)))
            .with_config(
                Config::default()
                    .with_index_type(IndexType::Byte)
                    .with_color(color),
            )
            .with_code(d.code)
            .with_message(&d.message);
        for l in labels {
            let mut label = Label::new((file_name(l.span), clamp(map, l.span)));
            // ariadne underlines only labels with a message: a primary label without one
            // gets the code's title, so every diagnostic marks where it is.
            let title = crate::lookup(d.code.0).map(|c| c.title).unwrap_or("here");
            let message = if l.message.is_empty() && l.primary {
                title
            } else {
                l.message.as_str()
            };
            if !message.is_empty() {
                label = label.with_message(message);
            }
            if color {
                label = label.with_color(if l.primary { Color::Red } else { Color::Blue });
            }
            report = report.with_label(label);
        }
        for n in &d.notes {
            report = report.with_note(n);
        }
        if let Some(h) = &d.help {
            report = report.with_help(h);
        }
        // Writing into a Vec cannot fail for IO reasons; a rendering failure falls back
        // to a one-line form so no diagnostic is ever lost.
        let mut buf = Vec::new();
        if report.finish().write(&mut cache, &mut buf).is_err() {
            buf = one_line(d, map).into_bytes();
        }
        out.extend(buf);
    }
    let text = String::from_utf8_lossy(&out).into_owned();
    // Trailing spaces make snapshots fragile and carry no information.
    text.lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n")
        + if text.is_empty() { "" } else { "\n" }
}

/// Lines longer than this (bytes) are not printed whole under a diagnostic: it shows an
/// excerpt around its span instead, so the output stays linear in the number of
/// diagnostics and not in their product with the line's length.
const LONG_LINE: usize = 1000;

/// How far an excerpt reaches on each side of the span's start (characters).
const EXCERPT: usize = 40;

/// The length of the line `span` starts on (bytes; 0 for a span outside every file).
fn line_len(map: &SourceMap, span: crate::Span) -> usize {
    let Some(file) = map.try_get(span.file) else {
        return 0;
    };
    let r = clamp(map, span);
    let text = &file.text;
    let start = text[..r.start].rfind('\n').map_or(0, |i| i + 1);
    let end = text[r.start..]
        .find('\n')
        .map_or(text.len(), |i| r.start + i);
    end - start
}

/// A diagnostic on a very long line: the one-line form, an excerpt of the line around
/// the primary span, and its notes and help.
fn excerpt(d: &Diagnostic, primary: crate::Span, map: &SourceMap) -> String {
    let mut s = one_line(d, map);
    if let Some(file) = map.try_get(primary.file) {
        let r = clamp(map, primary);
        let text = &file.text;
        let line_start = text[..r.start].rfind('\n').map_or(0, |i| i + 1);
        let before: Vec<char> = text[line_start..r.start]
            .chars()
            .rev()
            .take(EXCERPT)
            .collect();
        let after: String = text[r.start..]
            .chars()
            .take_while(|c| *c != '\n')
            .take(EXCERPT)
            .collect();
        let before: String = before.into_iter().rev().collect();
        s += &format!(
            "  | {}{before}{after}{}\n  | (a line of {} bytes: only this part is shown)\n",
            if line_start + before.len() < r.start {
                "…"
            } else {
                ""
            },
            if line_len(map, primary) > r.start - line_start + after.len() {
                "…"
            } else {
                ""
            },
            line_len(map, primary),
        );
    }
    for n in &d.notes {
        s += &format!("  = note: {n}\n");
    }
    if let Some(h) = &d.help {
        s += &format!("  = help: {h}\n");
    }
    s
}

fn clamp(map: &SourceMap, span: crate::Span) -> std::ops::Range<usize> {
    let Some(file) = map.try_get(span.file) else {
        return 0..0;
    };
    let text = &file.text;
    let mut start = (span.start as usize).min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut end = (span.end as usize).clamp(start, text.len());
    while !text.is_char_boundary(end) {
        end += 1;
    }
    start..end
}

/// A diagnostic without a place in the sources, in a few lines.
fn unlocated(d: &Diagnostic) -> String {
    let mut s = format!("{}[{}]: {}\n", severity_word(d), d.code, d.message);
    for n in &d.notes {
        s.push_str(&format!("  = note: {n}\n"));
    }
    if let Some(h) = &d.help {
        s.push_str(&format!("  = help: {h}\n"));
    }
    s
}

fn severity_word(d: &Diagnostic) -> &'static str {
    match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

fn one_line(d: &Diagnostic, map: &SourceMap) -> String {
    let Some(span) = d.primary_span() else {
        return unlocated(d);
    };
    let lc = map.line_col(span);
    let name = map
        .try_get(span.file)
        .map(|f| f.name.as_str())
        .unwrap_or("?");
    format!(
        "{}[{}]: {} at {}:{}:{}\n",
        severity_word(d),
        d.code,
        d.message,
        name,
        lc.line,
        lc.column
    )
}

/// One diagnostic as the JSON object documented in docs/diagnostics.md (*Output*): a
/// diagnostic with no place in the sources has `null` file, span, line and column.
pub fn to_json_value(d: &Diagnostic, map: &SourceMap) -> Value {
    let span = d.primary_span().filter(|s| map.try_get(s.file).is_some());
    let file = span
        .and_then(|s| map.try_get(s.file))
        .map(|f| f.name.clone());
    let lc = span.map(|s| map.line_col(s));
    let labels: Vec<Value> = d
        .labels
        .iter()
        .map(|l| {
            let lc = map.line_col(l.span);
            json!({
                "file": map.try_get(l.span.file).map(|f| f.name.clone()),
                "span": { "start": l.span.start, "end": l.span.end },
                "line": lc.line,
                "column": lc.column,
                "message": l.message,
                "primary": l.primary,
            })
        })
        .collect();
    json!({
        "severity": d.severity,
        "code": d.code.0,
        "message": d.message,
        "file": file,
        "span": span.map(|s| json!({ "start": s.start, "end": s.end })),
        "line": lc.map(|lc| lc.line),
        "column": lc.map(|lc| lc.column),
        "labels": labels,
        "notes": d.notes,
        "help": d.help,
    })
}

/// All diagnostics as a JSON array (the `--format json` output of every command).
pub fn to_json(diags: &[Diagnostic], map: &SourceMap) -> String {
    let list: Vec<Value> = capped(diags)
        .iter()
        .map(|d| to_json_value(d, map))
        .collect();
    serde_json::to_string_pretty(&Value::Array(list)).unwrap_or_else(|_| "[]".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{registry, Span};

    fn at(file: u32, start: u32) -> Diagnostic {
        Diagnostic::error(
            registry::UNKNOWN_NAME,
            "x",
            Span::new(crate::FileId(file), start as usize, start as usize + 1),
        )
    }

    #[test]
    fn each_file_shows_its_first_diagnostics_then_one_line_with_the_rest() {
        let mut diags: Vec<Diagnostic> = (0..7).map(|i| at(0, i)).collect();
        diags.extend((0..2).map(|i| at(1, i)));
        let shown = capped_at(&diags, 3);
        let codes: Vec<(&str, u32)> = shown
            .iter()
            .map(|d| (d.code.0, d.primary_span().expect("placed").start))
            .collect();
        assert_eq!(
            codes,
            [
                ("E0201", 0),
                ("E0201", 1),
                ("E0201", 2),
                ("E0201", 0),
                ("E0201", 1),
                ("E0008", 3)
            ]
        );
        assert_eq!(
            shown[5].message,
            "4 more diagnostics in this file are not shown"
        );
        assert!(matches!(capped_at(&diags, 7), Cow::Borrowed(_)));
    }
}
