//! Rendering: ariadne for people, JSON for scripts. Every command prints its diagnostics
//! through these two functions (docs/diagnostics.md, *Output*).

use crate::{Diagnostic, Severity, SourceMap};
use ariadne::{Color, Config, IndexType, Label, Report, ReportKind};
use serde_json::{json, Value};

/// Renders diagnostics for a terminal (or, with `color == false`, as plain text): with a
/// source snippet when the diagnostic has a place in a file of `map`, else as
/// `error[CODE]: message` followed by its `= note:` and `= help:` lines.
pub fn render_human(diags: &[Diagnostic], map: &SourceMap, color: bool) -> String {
    let mut out = Vec::new();
    let sources: Vec<(String, String)> = map
        .files()
        .map(|(_, f)| (f.name.clone(), f.text.clone()))
        .collect();
    let mut cache = ariadne::sources(sources);
    for d in diags {
        let Some(primary) = d.primary_span().filter(|s| map.try_get(s.file).is_some()) else {
            out.extend(unlocated(d).into_bytes());
            continue;
        };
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
    let list: Vec<Value> = diags.iter().map(|d| to_json_value(d, map)).collect();
    serde_json::to_string_pretty(&Value::Array(list)).unwrap_or_else(|_| "[]".into())
}
