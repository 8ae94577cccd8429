//! Lexer, parser and syntax tree of the robotc language.
//!
//! Architecture invariant: parsing never fails. [`parse`] always returns a [`ast::File`]
//! (possibly missing the broken parts) together with the diagnostics that explain what was
//! dropped, and never panics or recurses without bound, whatever the input.

pub mod ast;
pub mod lexer;

use lalrpop_util::{lalrpop_mod, ErrorRecovery, ParseError};
use lexer::Tok;
use robotc_diagnostics::{registry as codes, Diagnostic, FileId, Span};

lalrpop_mod!(
    #[allow(clippy::all, clippy::pedantic, unused)]
    grammar
);

/// A mistake the grammar recognises and recovers from by itself (byte ranges).
#[doc(hidden)]
#[derive(Clone, Debug, PartialEq)]
pub enum Mistake {
    /// `pick block1, place block1 at L9`: the `,` between two statements.
    StatementComma(usize, usize),
    /// `task tidy(b: part) { ... }`: the parameter list.
    TaskParams(usize, usize),
}

/// Parses one file. Lexical and syntax errors come back as diagnostics; at most one syntax
/// error is reported per line, since the ones after it on that line are usually echoes.
pub fn parse(text: &str, file: FileId) -> (ast::File, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    // The parser pulls the tokens as the lexer makes them.
    let mut tokens = lexer::Tokens::new(text, file);
    let mut recovered: Vec<ErrorRecovery<usize, Tok, Mistake>> = Vec::new();
    let result = grammar::FileParser::new().parse(
        file,
        &mut recovered,
        tokens.by_ref().map(Ok::<_, Mistake>),
    );
    tokens.finish(&mut diags);
    let mut syntax: Vec<Diagnostic> = Vec::new();
    let mut brackets = None;
    for r in recovered {
        syntax.push(convert_error(r.error, text, file, &mut brackets));
    }
    let ast = match result {
        Ok(ast) => ast,
        Err(e) => {
            syntax.push(convert_error(e, text, file, &mut brackets));
            ast::File::default()
        }
    };
    // Keep the first syntax error of each line. The errors come in text order, so the
    // line starts are found by one scan forward (a long line with many errors is not
    // scanned back once per error).
    let mut last_line_start = usize::MAX;
    let (mut scanned, mut line_start) = (0usize, 0usize);
    for d in syntax {
        let start = d
            .primary_span()
            .map_or(0, |s| s.start as usize)
            .min(text.len());
        if start >= scanned {
            if let Some(i) = text.as_bytes()[scanned..start]
                .iter()
                .rposition(|b| *b == b'\n')
            {
                line_start = scanned + i + 1;
            }
        } else {
            line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        }
        scanned = start;
        if line_start != last_line_start {
            diags.push(d);
            last_line_start = line_start;
        }
    }
    (ast, diags)
}

fn convert_error(
    e: ParseError<usize, Tok, Mistake>,
    text: &str,
    file: FileId,
    brackets: &mut Option<OpenBrackets>,
) -> Diagnostic {
    match e {
        ParseError::InvalidToken { location } => Diagnostic::error(
            codes::UNEXPECTED_TOKEN,
            "invalid token",
            Span::new(file, location, location + 1),
        ),
        ParseError::UnrecognizedEof { location, expected } => Diagnostic::error(
            codes::UNEXPECTED_EOF,
            "the file ends too early",
            Span::new(file, location, location),
        )
        .with_primary_message(format!("expected {} here", summarise(&expected)))
        .with_help_opt(
            expected
                .iter()
                .any(|e| e == "\"}\"")
                .then(|| "a block is not closed: add the missing `}`".to_string()),
        ),
        ParseError::UnrecognizedToken {
            token: (l, tok, r),
            expected,
        } => {
            if expected.iter().any(|e| e == "\")\"" || e == "\"]\"") {
                let open = brackets.get_or_insert_with(|| OpenBrackets::new(text, file));
                if let Some(d) = unclosed_on_earlier_line(open, text, file, l, r) {
                    return d;
                }
            }
            let (l, r) = if tok == Tok::Semi {
                // An inserted end of statement has no width: point at the line's end.
                (l, l.max(r))
            } else {
                (l, r)
            };
            let what = if tok == Tok::Semi && l == r {
                "end of line".to_string()
            } else {
                tok.to_string()
            };
            let mut d = Diagnostic::error(
                codes::UNEXPECTED_TOKEN,
                format!("unexpected {what}"),
                Span::new(file, l, r),
            )
            .with_primary_message(format!("expected {}", summarise(&expected)));
            if let Some(h) = hint(&tok, &expected, text, l) {
                d = d.with_help(h);
            }
            d
        }
        ParseError::ExtraToken { token: (l, tok, r) } => Diagnostic::error(
            codes::UNEXPECTED_TOKEN,
            format!("unexpected {tok}"),
            Span::new(file, l, r),
        ),
        ParseError::User {
            error: Mistake::StatementComma(l, r),
        } => {
            // Nothing after the `,` on its line: the next line's statement was joined on.
            let rest = text.get(r..).unwrap_or("");
            let rest = rest[..rest.find('\n').unwrap_or(rest.len())].trim();
            let at_line_end = rest.is_empty() || rest.starts_with("//");
            let (message, help) = if at_line_end {
                (
                    "a `,` after a statement",
                    "remove the `,`; each statement goes on its own line",
                )
            } else {
                (
                    "two statements on one line",
                    "put each statement on its own line",
                )
            };
            Diagnostic::error(codes::UNEXPECTED_TOKEN, message, Span::new(file, l, r))
                .with_primary_message("statements are not separated by `,`")
                .with_help(help)
        }
        ParseError::User {
            error: Mistake::TaskParams(l, r),
        } => Diagnostic::error(
            codes::UNEXPECTED_TOKEN,
            "a task takes no parameters",
            Span::new(file, l, r),
        )
        .with_primary_message("parameters are declared here")
        .with_help(
            "name the objects in the task's statements, or declare a `skill` with these \
             parameters and call it from the task",
        )
        .with_note("the task's body is checked once the parameters are removed"),
    }
}

/// For each token of the file (by start), the innermost `(` or `[` open before it (`None`
/// when that is a `{` or nothing): built once, on the first error that needs it, so many
/// errors in a large file cost one extra lexing pass.
struct OpenBrackets {
    starts: Vec<usize>,
    open: Vec<Option<(usize, usize, Tok)>>,
}

impl OpenBrackets {
    fn new(text: &str, file: FileId) -> Self {
        let mut scratch = Vec::new();
        let tokens = lexer::lex(text, file, &mut scratch);
        let mut stack: Vec<(usize, usize, Tok)> = Vec::new();
        let mut starts = Vec::with_capacity(tokens.len());
        let mut open = Vec::with_capacity(tokens.len());
        for (l, t, r) in tokens {
            starts.push(l);
            open.push(stack.last().filter(|b| b.2 != Tok::LBrace).cloned());
            match t {
                Tok::LParen | Tok::LBracket | Tok::LBrace => stack.push((l, r, t)),
                Tok::RParen | Tok::RBracket | Tok::RBrace => {
                    stack.pop();
                }
                _ => {}
            }
        }
        OpenBrackets { starts, open }
    }

    fn before(&self, at: usize) -> Option<&(usize, usize, Tok)> {
        let i = self.starts.partition_point(|&s| s < at);
        self.open.get(i)?.as_ref()
    }
}

/// An error inside brackets at a token on a later line than the innermost open `(` or `[`:
/// newlines do not end statements inside brackets, so a bracket left open swallows the
/// next line. Points at the bracket instead of at the next line's first word.
fn unclosed_on_earlier_line(
    open: &OpenBrackets,
    text: &str,
    file: FileId,
    at: usize,
    end: usize,
) -> Option<Diagnostic> {
    let &(l, r, ref t) = open.before(at)?;
    // (The line's start, not the text in between: that is bounded by the line's length.)
    let line_start = text.get(..at)?.rfind('\n')?;
    if r > line_start {
        return None;
    }
    let (what, close) = if *t == Tok::LParen {
        ("(", ")")
    } else {
        ("[", "]")
    };
    Some(
        Diagnostic::error(
            codes::UNEXPECTED_TOKEN,
            format!("`{what}` is never closed"),
            Span::new(file, l, r),
        )
        .with_primary_message(format!(
            "this `{what}` has no matching `{close}` on its line"
        ))
        .with_label(
            Span::new(file, at, end.max(at)),
            "so this line was read as part of it",
        )
        .with_help(format!("add the missing `{close}`")),
    )
}

/// lalrpop lists every terminal that could come next; people want a few meaningful ones.
fn summarise(expected: &[String]) -> String {
    let pretty = |e: &str| -> Option<String> {
        Some(match e {
            "IDENT" => "a name".into(),
            "NUMBER" => "a number".into(),
            "STRING" => "a string".into(),
            "UNIT" => "a unit".into(),
            "\";\"" => "end of line".into(),
            other => format!("`{}`", other.trim_matches('"')),
        })
    };
    let mut items: Vec<String> = expected.iter().filter_map(|e| pretty(e)).collect();
    items.dedup();
    let has_expr_start =
        items.iter().any(|i| i == "a number") && items.iter().any(|i| i == "a name");
    if has_expr_start {
        // Expression starts are many; name the family instead of each token.
        items.retain(|i| {
            !matches!(
                i.as_str(),
                "a number" | "a string" | "`[`" | "`-`" | "`any`" | "`true`" | "`false`"
            )
        });
        items.insert(0, "a value".into());
    }
    match items.len() {
        0 => "nothing more".into(),
        1 => items[0].clone(),
        n if n <= 5 => format!("{} or {}", items[..n - 1].join(", "), items[n - 1]),
        _ => format!("{}, …", items[..4].join(", ")),
    }
}

fn hint(tok: &Tok, expected: &[String], text: &str, at: usize) -> Option<String> {
    match tok {
        Tok::Ident(w) if expected.iter().any(|e| e == "\";\"") => {
            let before = text[..at].trim_end();
            if before.ends_with(|c: char| c.is_ascii_digit()) || before.ends_with(']') {
                let closest =
                    robotc_diagnostics::did_you_mean(w, robotc_units::UNITS.iter().map(|u| u.name));
                return Some(match closest {
                    Some(u) => format!("`{w}` is not a unit; did you mean `{u}`?"),
                    None => "put one statement on each line".to_string(),
                });
            }
            Some("put one statement on each line".to_string())
        }
        Tok::Semi
            if expected
                .iter()
                .any(|e| e == "\"}\"" || e == "\")\"" || e == "\"]\"") =>
        {
            Some("a bracket opened on this line is not closed".to_string())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests;
