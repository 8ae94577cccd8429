//! The viewer pages: one HTML file with the style, the renderer and the page's script
//! inlined (no network: `robotc preview`'s output opens from disk), and for
//! `robotc preview` the scene document embedded as JSON.

use crate::doc::ViewDoc;
use serde::Serialize;
use std::io::Write;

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
    let mut out = Vec::new();
    if write_script_json(&mut out, v).is_err() {
        return "null".into();
    }
    // The JSON is UTF-8 and the escapes are ASCII.
    String::from_utf8(out).unwrap_or_else(|_| "null".into())
}

/// [`script_json`] written to `out` as it is serialised: the scene document of a long
/// program is tens of megabytes, and no copy of it is held.
fn write_script_json<T: Serialize>(out: &mut dyn Write, v: &T) -> std::io::Result<()> {
    let mut w = ScriptSafe {
        out,
        buf: Vec::with_capacity(1 << 16),
        pending: Vec::new(),
    };
    serde_json::to_writer(&mut w, v).map_err(std::io::Error::other)?;
    w.finish()
}

/// Writes bytes through, `<`, U+2028 and U+2029 as JSON `\u` escapes (a character split
/// over two writes is held back until it is whole).
struct ScriptSafe<'a> {
    out: &'a mut dyn Write,
    /// Escaped bytes not yet written to `out`.
    buf: Vec<u8>,
    pending: Vec<u8>,
}

impl ScriptSafe<'_> {
    fn push(&mut self, b: u8) {
        self.pending.push(b);
        loop {
            match self.pending.as_slice() {
                [0xE2] | [0xE2, 0x80] => return,
                [0xE2, 0x80, 0xA8] => self.buf.extend_from_slice(b"\\u2028"),
                [0xE2, 0x80, 0xA9] => self.buf.extend_from_slice(b"\\u2029"),
                [b'<'] => self.buf.extend_from_slice(b"\\u003c"),
                [_] => self.buf.push(self.pending[0]),
                _ => {
                    // Not one of the escaped characters: its first byte goes through, the
                    // rest is looked at again.
                    let first = self.pending.remove(0);
                    self.buf.push(first);
                    continue;
                }
            }
            self.pending.clear();
            return;
        }
    }

    fn finish(mut self) -> std::io::Result<()> {
        let rest = std::mem::take(&mut self.pending);
        self.buf.extend_from_slice(&rest);
        self.out.write_all(&self.buf)
    }
}

impl Write for ScriptSafe<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        for &b in buf {
            self.push(b);
        }
        if self.buf.len() >= 1 << 16 {
            self.out.write_all(&self.buf)?;
            self.buf.clear();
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
/// alone) and written to `out`; `data` writes the scene document straight into the page.
fn page(
    out: &mut dyn Write,
    title: &str,
    data: &dyn Fn(&mut dyn Write) -> std::io::Result<()>,
    app: &str,
) -> std::io::Result<()> {
    // The script texts are ours and never contain `</script`; the title is escaped.
    let mut rest = PAGE;
    while let Some(i) = rest.find("{{") {
        out.write_all(&rest.as_bytes()[..i])?;
        let after = &rest[i..];
        let key = after.find("}}").map_or(after, |j| &after[..j + 2]);
        match key {
            "{{TITLE}}" => out.write_all(esc(title).as_bytes())?,
            "{{STYLE}}" => out.write_all(STYLE_CSS.as_bytes())?,
            "{{DATA}}" => data(out)?,
            "{{RENDER}}" => out.write_all(RENDER_JS.as_bytes())?,
            "{{APP}}" => out.write_all(app.as_bytes())?,
            _ => {
                out.write_all(b"{{")?;
                rest = &after[2..];
                continue;
            }
        }
        rest = &after[key.len()..];
    }
    out.write_all(rest.as_bytes())
}

/// A page written into a string.
fn page_text(
    title: &str,
    data: &dyn Fn(&mut dyn Write) -> std::io::Result<()>,
    app: &str,
) -> String {
    let mut out = Vec::with_capacity(PAGE.len() + STYLE_CSS.len() + RENDER_JS.len() + app.len());
    // Writing into a `Vec` fails only when serialising fails, and then the data is `null`.
    if page(&mut out, title, data, app).is_err() {
        out.clear();
        let null = |w: &mut dyn Write| w.write_all(b"null");
        let _ = page(&mut out, title, &null, app);
    }
    String::from_utf8(out).unwrap_or_default()
}

fn preview_title(doc: &ViewDoc) -> String {
    format!("robotc preview — {}", doc.title)
}

fn preview_data(doc: &ViewDoc) -> impl Fn(&mut dyn Write) -> std::io::Result<()> + '_ {
    move |out: &mut dyn Write| {
        out.write_all(b"<script type=\"application/json\" id=\"robotc-scene\">")?;
        write_script_json(out, doc)?;
        out.write_all(b"</script>")
    }
}

/// The self-contained preview page of a scene document.
pub fn preview_html(doc: &ViewDoc) -> String {
    page_text(&preview_title(doc), &preview_data(doc), PREVIEW_JS)
}

/// [`preview_html`] written to `out` as it is made: the page of a long program is tens of
/// megabytes, and no copy of it is held in memory.
pub fn write_preview_html(out: &mut dyn Write, doc: &ViewDoc) -> std::io::Result<()> {
    page(out, &preview_title(doc), &preview_data(doc), PREVIEW_JS)
}

/// The `robotc serve` page; it fetches the scene and the session's state from the API.
pub fn serve_html(title: &str) -> String {
    page_text(
        &format!("robotc serve — {title}"),
        &|_: &mut dyn Write| Ok(()),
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
            let mut out = Vec::new();
            let mut w = ScriptSafe {
                out: &mut out,
                buf: Vec::new(),
                pending: Vec::new(),
            };
            w.write_all(&bytes[..cut]).unwrap();
            w.write_all(&bytes[cut..]).unwrap();
            w.finish().unwrap();
            let s = String::from_utf8(out).unwrap();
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
