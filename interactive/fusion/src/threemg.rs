//! The published 3MG notation (its sample grammar is stdlib/grammars/published_sample.3mg), read from standalone `.3mg` files:
//!
//! ```text
//! pickup(TragObj, Retval) --> pickup:singleObjectSelect
//! {TargObj=mouseReturnValue, Retval=pickup(TargObj)}.
//! ```
//!
//! A clause is `head(Params) --> terms {actions}.`; terms are words, `[optional words]`,
//! `word:modality` and `[word]:modality` (a word tied to an input of another modality),
//! `<rule(Args)>` references, `*` wildcards and `"quoted phrases"`. Variables start with a
//! capital letter or `_`, as in Prolog. Actions are `A = B` unifications, `call(X)` (the
//! command is what `X` stands for), and bare calls such as `execute`. `mouseReturnValue` is
//! the value of the alternative's input. Whitespace, including line breaks, may stand
//! anywhere between tokens (the figure breaks `property (…)` over lines); `%` starts a
//! comment. Errors are reported per clause and the next clause is read.

use crate::graph::{ActionSrc, AltSrc, ExprSrc, GrammarSrc, Named, RuleSrc, TermSrc};
use robotc_diagnostics::{registry as codes, Diagnostic, FileId, Span};

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Str(String),
    Arrow,
    Punct(char),
}

struct Lexed {
    toks: Vec<(Tok, usize, usize)>,
}

fn lex(text: &str, file: FileId, diags: &mut Vec<Diagnostic>) -> Lexed {
    let mut toks = Vec::new();
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c == b'%' || (c == b'/' && b.get(i + 1) == Some(&b'/')) {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c.is_ascii_alphanumeric() || c == b'_' || c >= 0x80 {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] >= 0x80) {
                i += 1;
            }
            toks.push((Tok::Ident(text[s..i].to_string()), s, i));
        } else if c == b'"' || c == b'\'' {
            let s = i;
            i += 1;
            while i < b.len() && b[i] != c && b[i] != b'\n' {
                i += 1;
            }
            let inner = text[s + 1..i.min(b.len())].to_string();
            if i < b.len() && b[i] == c {
                i += 1;
            } else {
                diags.push(Diagnostic::error(
                    codes::UNEXPECTED_TOKEN,
                    "unterminated quoted phrase",
                    Span::new(file, s, i),
                ));
            }
            toks.push((Tok::Str(inner), s, i));
        } else if c == b'-' && text[i..].starts_with("-->") {
            toks.push((Tok::Arrow, i, i + 3));
            i += 3;
        } else if b"()<>[]{},.=:*|".contains(&c) {
            toks.push((Tok::Punct(c as char), i, i + 1));
            i += 1;
        } else {
            // A character the notation has no use for: report it and go on.
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            diags.push(Diagnostic::error(
                codes::UNKNOWN_CHARACTER,
                format!("`{}` has no meaning in a 3MG grammar", &text[i..i + len]),
                Span::new(file, i, i + len),
            ));
            i += len;
        }
    }
    Lexed { toks }
}

struct P<'a> {
    toks: &'a [(Tok, usize, usize)],
    pos: usize,
    file: FileId,
    end: usize,
}

type PResult<T> = Result<T, Diagnostic>;

fn is_var(name: &str) -> bool {
    name.starts_with(|c: char| c.is_uppercase() || c == '_')
}

impl<'a> P<'a> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.0)
    }
    fn span_here(&self) -> Span {
        match self.toks.get(self.pos) {
            Some((_, s, e)) => Span::new(self.file, *s, *e),
            None => Span::new(self.file, self.end, self.end),
        }
    }
    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Punct(c)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    fn expect(&mut self, c: char, what: &str) -> PResult<()> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(self.error(format!("expected `{c}` {what}")))
        }
    }
    fn error(&self, msg: String) -> Diagnostic {
        let found = match self.peek() {
            Some(Tok::Ident(s)) => format!("`{s}`"),
            Some(Tok::Str(s)) => format!("\"{s}\""),
            Some(Tok::Arrow) => "`-->`".into(),
            Some(Tok::Punct(c)) => format!("`{c}`"),
            None => "the end of the file".into(),
        };
        Diagnostic::error(codes::UNEXPECTED_TOKEN, msg, self.span_here())
            .with_primary_message(format!("found {found}"))
    }
    fn ident(&mut self, what: &str) -> PResult<Named> {
        match self.toks.get(self.pos) {
            Some((Tok::Ident(s), a, b)) => {
                self.pos += 1;
                Ok(Named {
                    name: s.clone(),
                    span: Span::new(self.file, *a, *b),
                })
            }
            _ => Err(self.error(format!("expected {what}"))),
        }
    }

    fn clause(&mut self) -> PResult<RuleSrc> {
        let name = self.ident("a rule name")?;
        let mut params = Vec::new();
        if self.eat('(') {
            loop {
                params.push(self.ident("a parameter")?);
                if !self.eat(',') {
                    break;
                }
            }
            self.expect(')', "after the parameters")?;
        }
        if self.peek() != Some(&Tok::Arrow) {
            return Err(self.error("expected `-->` after the rule head".into()));
        }
        let start = self.toks[self.pos].1;
        self.pos += 1;
        let terms = self.terms()?;
        let mut actions = Vec::new();
        if self.eat('{') && !self.eat('}') {
            loop {
                actions.push(self.action()?);
                if !self.eat(',') {
                    break;
                }
            }
            self.expect('}', "to close the actions")?;
        }
        let end = self.toks.get(self.pos).map_or(self.end, |t| t.2);
        self.expect('.', "at the end of the clause")?;
        Ok(RuleSrc {
            name,
            params,
            alts: vec![AltSrc {
                terms,
                actions,
                span: Span::new(self.file, start, end),
            }],
        })
    }

    fn terms(&mut self) -> PResult<Vec<TermSrc>> {
        let mut out = Vec::new();
        loop {
            match self.peek() {
                Some(Tok::Punct('<')) => {
                    self.pos += 1;
                    let name = self.ident("a rule name")?;
                    let mut args = Vec::new();
                    if self.eat('(') {
                        loop {
                            args.push(self.ident("a variable")?);
                            if !self.eat(',') {
                                break;
                            }
                        }
                        self.expect(')', "after the arguments")?;
                    }
                    self.expect('>', "to close the rule reference")?;
                    out.push(TermSrc::Ref(name, args));
                }
                Some(Tok::Punct('[')) => {
                    self.pos += 1;
                    let mut words = Vec::new();
                    while let Some(Tok::Ident(w) | Tok::Str(w)) = self.peek() {
                        words.extend(w.split_whitespace().map(str::to_lowercase));
                        self.pos += 1;
                    }
                    self.expect(']', "to close the optional phrase")?;
                    if self.eat(':') {
                        let modality = self.ident("a modality")?;
                        out.push(TermSrc::Input {
                            var: None,
                            words,
                            words_optional: true,
                            modality,
                        });
                    } else {
                        out.push(TermSrc::Optional(vec![TermSrc::Words(words)]));
                    }
                }
                Some(Tok::Punct('*')) => {
                    self.pos += 1;
                    out.push(TermSrc::Wildcard);
                }
                Some(Tok::Ident(_) | Tok::Str(_)) => {
                    let (w, is_str) = match self.peek() {
                        Some(Tok::Ident(w)) => (w.clone(), false),
                        Some(Tok::Str(w)) => (w.clone(), true),
                        _ => unreachable!("matched above"),
                    };
                    let span = self.span_here();
                    self.pos += 1;
                    if self.eat(':') {
                        let modality = self.ident("a modality")?;
                        if !is_str && is_var(&w) {
                            out.push(TermSrc::Input {
                                var: Some(Named { name: w, span }),
                                words: Vec::new(),
                                words_optional: false,
                                modality,
                            });
                        } else {
                            out.push(TermSrc::Input {
                                var: None,
                                words: w.split_whitespace().map(str::to_lowercase).collect(),
                                words_optional: false,
                                modality,
                            });
                        }
                    } else {
                        out.push(TermSrc::Words(
                            w.split_whitespace().map(str::to_lowercase).collect(),
                        ));
                    }
                }
                _ => return Ok(out),
            }
        }
    }

    fn action(&mut self) -> PResult<ActionSrc> {
        let start = self.span_here();
        let lhs = self.expr(0)?;
        if self.eat('=') {
            let rhs = self.expr(0)?;
            return Ok(ActionSrc::Eq(lhs, rhs, start));
        }
        Ok(match lhs {
            ExprSrc::App(n, mut args) if n.name == "call" && args.len() == 1 => {
                ActionSrc::Effect(args.remove(0))
            }
            ExprSrc::Atom(n) => ActionSrc::Effect(ExprSrc::App(n, Vec::new())),
            other => ActionSrc::Effect(other),
        })
    }

    fn expr(&mut self, depth: usize) -> PResult<ExprSrc> {
        if depth > 32 {
            return Err(self.error("terms nest too deeply".into()));
        }
        if self.eat('(') {
            let mut items = vec![self.expr(depth + 1)?];
            while self.eat(',') {
                items.push(self.expr(depth + 1)?);
            }
            self.expect(')', "to close the term")?;
            return Ok(if items.len() == 1 {
                items.remove(0)
            } else {
                ExprSrc::Conj(items)
            });
        }
        let n = self.ident("a term")?;
        if self.eat('(') {
            let mut args = Vec::new();
            if !self.eat(')') {
                loop {
                    args.push(self.expr(depth + 1)?);
                    if !self.eat(',') {
                        break;
                    }
                }
                self.expect(')', "to close the arguments")?;
            }
            return Ok(ExprSrc::App(n, args));
        }
        Ok(if is_var(&n.name) {
            ExprSrc::Var(n)
        } else {
            ExprSrc::Atom(n)
        })
    }
}

/// Reads a `.3mg` text (already added to the source map as `file`). Never fails: clauses
/// with errors are reported and skipped.
pub fn parse(text: &str, file: FileId) -> (GrammarSrc, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let lexed = lex(text, file, &mut diags);
    let mut p = P {
        toks: &lexed.toks,
        pos: 0,
        file,
        end: text.len(),
    };
    let mut rules: Vec<RuleSrc> = Vec::new();
    while p.pos < p.toks.len() {
        let before = p.pos;
        match p.clause() {
            Ok(r) => rules.push(r),
            Err(d) => {
                diags.push(d);
                // Skip to the end of this clause: a `.` after which a new head starts.
                if p.pos == before {
                    p.pos += 1;
                }
                while p.pos < p.toks.len() && p.toks[p.pos].0 != Tok::Punct('.') {
                    p.pos += 1;
                }
                p.pos += 1;
            }
        }
    }
    (
        GrammarSrc {
            rules,
            check_names: true,
        },
        diags,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ok(text: &str) -> GrammarSrc {
        let (g, d) = parse(text, FileId(0));
        assert!(d.is_empty(), "{d:?}");
        g
    }

    #[test]
    fn reads_a_clause_with_a_tied_word_and_actions() {
        let g = parse_ok(
            "pickup(T, R) --> pickup:singleObjectSelect\n{T=mouseReturnValue, R=pickup(T)}.",
        );
        assert_eq!(g.rules.len(), 1);
        let alt = &g.rules[0].alts[0];
        assert!(
            matches!(&alt.terms[0], TermSrc::Input { var: None, words, .. } if words == &["pickup"])
        );
        assert_eq!(alt.actions.len(), 2);
    }

    #[test]
    fn conjunctions_and_a_functor_before_a_line_break() {
        let g = parse_ok("object(T, R) -->a wooden block {R = property\n(T,name,woodenblock)}.");
        let alt = &g.rules[0].alts[0];
        assert!(matches!(&alt.terms[0], TermSrc::Words(w) if w == &["a"]));
        assert!(
            matches!(&alt.actions[0], ActionSrc::Eq(_, ExprSrc::App(n, a), _) if n.name == "property" && a.len() == 3)
        );
    }

    #[test]
    fn a_broken_clause_is_reported_and_the_next_one_read() {
        let (g, d) = parse("a --> x {R = }.\nb --> y {execute}.", FileId(0));
        assert_eq!(d.len(), 1);
        assert_eq!(g.rules.len(), 1);
        assert_eq!(g.rules[0].name.name, "b");
    }
}
