//! The viewer pages: one HTML file with the style, the renderer and the page's script
//! inlined (no network: `robotc preview`'s output opens from disk), and for
//! `robotc preview` the scene document embedded as JSON.

use crate::doc::ViewDoc;
use serde::Serialize;

/// The Canvas2D renderer, forward kinematics and picking (shared by both pages).
pub const RENDER_JS: &str = include_str!("../assets/render.js");
/// The preview page's script: timeline, steps, diagnostics.
pub const PREVIEW_JS: &str = include_str!("../assets/preview.js");
/// The `robotc serve` page's script: queue, statement box, buttons, clicks as events.
pub const SERVE_JS: &str = include_str!("../assets/serve.js");
pub const STYLE_CSS: &str = include_str!("../assets/style.css");
const PAGE: &str = include_str!("../assets/page.html");

/// JSON that is safe inside a `<script>` element: `<` only occurs in JSON strings, where
/// `\u003c` means the same, so no `</script>` or `<!--` can end the element early.
pub fn script_json<T: Serialize>(v: &T) -> String {
    let mut out = String::new();
    push_script_json(&mut out, v);
    out
}

/// [`script_json`] appended to `out`, escaped as it is written: the scene document of a
/// long program is tens of megabytes, and no second copy of it is made.
fn push_script_json<T: Serialize>(out: &mut String, v: &T) {
    let start = out.len();
    let mut w = ScriptSafe {
        out: std::mem::take(out).into_bytes(),
        pending: Vec::new(),
    };
    let ok = serde_json::to_writer(&mut w, v).is_ok();
    let mut bytes = w.finish();
    if !ok {
        bytes.truncate(start);
        bytes.extend_from_slice(b"null");
    }
    // The JSON is UTF-8 and the escapes are ASCII.
    *out = String::from_utf8(bytes).unwrap_or_else(|_| "null".into());
}

/// Writes bytes through, `<`, U+2028 and U+2029 as JSON `\u` escapes (a character split
/// over two writes is held back until it is whole).
struct ScriptSafe {
    out: Vec<u8>,
    pending: Vec<u8>,
}

impl ScriptSafe {
    fn push(&mut self, b: u8) {
        self.pending.push(b);
        loop {
            match self.pending.as_slice() {
                [0xE2] | [0xE2, 0x80] => return,
                [0xE2, 0x80, 0xA8] => self.out.extend_from_slice(b"\\u2028"),
                [0xE2, 0x80, 0xA9] => self.out.extend_from_slice(b"\\u2029"),
                [b'<'] => self.out.extend_from_slice(b"\\u003c"),
                [_] => self.out.push(self.pending[0]),
                _ => {
                    // Not one of the escaped characters: its first byte goes through, the
                    // rest is looked at again.
                    let first = self.pending.remove(0);
                    self.out.push(first);
                    continue;
                }
            }
            self.pending.clear();
            return;
        }
    }

    fn finish(mut self) -> Vec<u8> {
        let rest = std::mem::take(&mut self.pending);
        self.out.extend_from_slice(&rest);
        self.out
    }
}

impl std::io::Write for ScriptSafe {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.reserve(buf.len());
        for &b in buf {
            self.push(b);
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn esc(t: &str) -> String {
    crate::svg::esc(t)
}

/// The page template filled in one pass (a placeholder inside a filled-in text is left
/// alone); `data` writes the scene document straight into the page.
fn page(title: &str, data: &dyn Fn(&mut String), app: &str) -> String {
    // The script texts are ours and never contain `</script`; the title is escaped.
    let mut out = String::with_capacity(PAGE.len() + STYLE_CSS.len() + RENDER_JS.len() + app.len());
    let mut rest = PAGE;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let key = after.find("}}").map_or(after, |j| &after[..j + 2]);
        match key {
            "{{TITLE}}" => out.push_str(&esc(title)),
            "{{STYLE}}" => out.push_str(STYLE_CSS),
            "{{DATA}}" => data(&mut out),
            "{{RENDER}}" => out.push_str(RENDER_JS),
            "{{APP}}" => out.push_str(app),
            _ => {
                out.push_str("{{");
                rest = &after[2..];
                continue;
            }
        }
        rest = &after[key.len()..];
    }
    out.push_str(rest);
    out
}

/// The self-contained preview page of a scene document.
pub fn preview_html(doc: &ViewDoc) -> String {
    page(
        &format!("robotc preview — {}", doc.title),
        &|out: &mut String| {
            out.push_str("<script type=\"application/json\" id=\"robotc-scene\">");
            push_script_json(out, doc);
            out.push_str("</script>");
        },
        PREVIEW_JS,
    )
}

/// The `robotc serve` page; it fetches the scene and the session's state from the API.
pub fn serve_html(title: &str) -> String {
    page(
        &format!("robotc serve — {title}"),
        &|_: &mut String| {},
        SERVE_JS,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_json_cannot_close_the_script_element() {
        let v = serde_json::json!({"name": "</script><script>alert(1)</script>", "c": "<!--"});
        let s = script_json(&v);
        assert!(!s.contains('<'));
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back, v);
    }

    #[test]
    fn line_separators_are_escaped_even_split_over_writes() {
        use std::io::Write;
        let text = "a\u{2028}b\u{2029}<\u{e9}\u{20ac}";
        let bytes = serde_json::to_vec(&text).unwrap();
        for cut in 0..bytes.len() {
            let mut w = ScriptSafe {
                out: Vec::new(),
                pending: Vec::new(),
            };
            w.write_all(&bytes[..cut]).unwrap();
            w.write_all(&bytes[cut..]).unwrap();
            let s = String::from_utf8(w.finish()).unwrap();
            assert!(!s.contains(['<', '\u{2028}', '\u{2029}']), "{s}");
            assert_eq!(serde_json::from_str::<String>(&s).unwrap(), text);
        }
    }

    #[test]
    fn a_title_that_looks_like_a_placeholder_stays_text() {
        let page = serve_html("{{DATA}}{{APP}}");
        assert!(page.contains("robotc serve — {{DATA}}{{APP}}</title>"));
        assert_eq!(page.matches(SERVE_JS).count(), 1);
    }

    #[test]
    fn the_assets_load_nothing_from_the_network() {
        for text in [RENDER_JS, PREVIEW_JS, SERVE_JS, STYLE_CSS, PAGE] {
            assert!(!text.contains("http://") && !text.contains("https://"));
            assert!(!text.contains("<script src") && !text.contains("@import"));
        }
        // Inlined into <script> elements: none may end its element early.
        for js in [RENDER_JS, PREVIEW_JS, SERVE_JS, STYLE_CSS] {
            assert!(!js.contains("</script") && !js.contains("</style"));
        }
    }
}
