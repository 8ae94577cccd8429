//! Source files, byte spans and line/column conversion.

use line_index::{LineIndex, TextSize};
use serde::Serialize;

/// Index of a file in the [`SourceMap`].
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct FileId(pub u32);

/// A byte range in one file. Spans are what every AST and IR node carries.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    // (Inline across crates: the lexer and the parser make several per token.)
    #[inline]
    pub fn new(file: FileId, start: usize, end: usize) -> Self {
        Span {
            file,
            start: start.min(u32::MAX as usize) as u32,
            end: end.min(u32::MAX as usize) as u32,
        }
    }

    /// The smallest span covering both (they must be in the same file).
    #[inline]
    pub fn to(self, other: Span) -> Span {
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// A 1-based line and a 1-based column counted in characters.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
pub struct LineCol {
    pub line: u32,
    pub column: u32,
}

/// One loaded file. Its text is always valid UTF-8 (invalid bytes were replaced when it was
/// read, and a diagnostic said so).
#[derive(Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    index: LineIndex,
}

impl SourceFile {
    pub fn line_col(&self, offset: u32) -> LineCol {
        let offset = (offset as usize).min(self.text.len());
        // Step back to a character boundary so a span inside a replaced byte still maps.
        let mut o = offset;
        while o > 0 && !self.text.is_char_boundary(o) {
            o -= 1;
        }
        let lc = self.index.line_col(TextSize::from(o as u32));
        // Characters, not bytes: the index knows the line's multi-byte characters, so the
        // column costs their number, not the line's length.
        let column = match self.index.to_wide(line_index::WideEncoding::Utf32, lc) {
            Some(w) => w.col,
            None => {
                let line_start = self
                    .index
                    .line(lc.line)
                    .map(|r| u32::from(r.start()) as usize)
                    .unwrap_or(0);
                self.text[line_start..o].chars().count() as u32
            }
        } + 1;
        LineCol {
            line: lc.line + 1,
            column,
        }
    }
}

/// All files of one compilation, so a [`Span`] can be turned back into text.
#[derive(Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> FileId {
        let text = text.into();
        let index = LineIndex::new(&text);
        self.files.push(SourceFile {
            name: name.into(),
            text,
            index,
        });
        FileId(self.files.len() as u32 - 1)
    }

    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn try_get(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.0 as usize)
    }

    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .map(|(i, f)| (FileId(i as u32), f))
    }

    /// The text a span covers, or "" when the span is out of range.
    pub fn snippet(&self, span: Span) -> &str {
        self.try_get(span.file)
            .and_then(|f| f.text.get(span.range()))
            .unwrap_or("")
    }

    pub fn line_col(&self, span: Span) -> LineCol {
        self.try_get(span.file)
            .map(|f| f.line_col(span.start))
            .unwrap_or(LineCol { line: 1, column: 1 })
    }

    /// "file:line" for comments in generated code and for messages.
    pub fn location(&self, span: Span) -> String {
        let lc = self.line_col(span);
        let name = self
            .try_get(span.file)
            .map(|f| f.name.as_str())
            .unwrap_or("?");
        format!("{name}:{}", lc.line)
    }

    /// Where a span is, for a message about another file than the one being reported on:
    /// `file:line`, or just the file's name when its text is one line (a REPL command).
    pub fn place(&self, span: Span) -> String {
        match self.try_get(span.file) {
            Some(f) if !f.text.trim_end().contains('\n') => f.name.clone(),
            _ => self.location(span),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_characters_not_bytes() {
        let mut map = SourceMap::new();
        let f = map.add("a.robo", "ab\n±x y\n");
        let span = Span::new(f, 7, 8); // the `y` after a two-byte `±`
        assert_eq!(map.line_col(span), LineCol { line: 2, column: 4 });
        assert_eq!(map.snippet(span), "y");
    }
}

#[cfg(test)]
mod column_tests {
    use super::*;

    #[test]
    fn columns_count_characters() {
        let mut m = SourceMap::new();
        let f = m.add("a.robo", "ab\nxéy€z\n");
        let file = m.try_get(f).unwrap();
        // Line 2 starts at byte 3: x 3, é 4..6, y 6, € 7..10, z 10, so `z` is column 5.
        assert_eq!(file.line_col(10), LineCol { line: 2, column: 5 });
        assert_eq!(file.line_col(6), LineCol { line: 2, column: 3 });
        assert_eq!(file.line_col(0), LineCol { line: 1, column: 1 });
    }
}
