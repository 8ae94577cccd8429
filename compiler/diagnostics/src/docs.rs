//! docs/diagnostics.md, generated: the introduction (`docs_head.md`), then every code of
//! the registry in code order with its title, its explanation and its example
//! (`fix_examples.rs`). A test compares the page with [`markdown`].

use crate::fix_examples::EXAMPLES;
use crate::registry::{CodeInfo, CODES};

const HEAD: &str = include_str!("docs_head.md");

/// The whole page.
pub fn markdown() -> String {
    let mut codes: Vec<&CodeInfo> = CODES.iter().collect();
    codes.sort_by_key(|c| c.code);
    let entries: Vec<String> = codes.iter().map(|c| entry(c)).collect();
    format!("{HEAD}{}", entries.join("\n"))
}

/// One code's section: heading, explanation and, if there is one, its example.
pub fn entry(c: &CodeInfo) -> String {
    let mut s = format!("## {}: {}\n\n{}\n", c.code, c.title, c.explanation);
    if let Some(example) = example(c) {
        s += &format!("\n{example}\n");
    }
    s
}

/// A code's example (a wrong program and its fix), in Markdown.
pub fn example(c: &CodeInfo) -> Option<&'static str> {
    EXAMPLES
        .iter()
        .find(|(code, _)| *code == c.code)
        .map(|e| e.1)
}

#[cfg(test)]
mod tests {
    #[test]
    fn examples_are_in_code_order_once_each() {
        let codes: Vec<_> = super::EXAMPLES.iter().map(|e| e.0).collect();
        assert!(codes.windows(2).all(|w| w[0] < w[1]), "{codes:?}");
    }
}
