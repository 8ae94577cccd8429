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
    serde_json::to_string(v)
        .unwrap_or_else(|_| "null".into())
        .replace('<', "\\u003c")
        .replace('\u{2028}', "\\u2028")
        .replace('\u{2029}', "\\u2029")
}

fn esc(t: &str) -> String {
    crate::svg::esc(t)
}

fn page(title: &str, data: &str, app: &str) -> String {
    // The script texts are ours and never contain `</script`; the title is escaped.
    PAGE.replace("{{TITLE}}", &esc(title))
        .replace("{{STYLE}}", STYLE_CSS)
        .replace("{{DATA}}", data)
        .replace("{{RENDER}}", RENDER_JS)
        .replace("{{APP}}", app)
}

/// The self-contained preview page of a scene document.
pub fn preview_html(doc: &ViewDoc) -> String {
    let data = format!(
        "<script type=\"application/json\" id=\"robotc-scene\">{}</script>",
        script_json(doc)
    );
    page(
        &format!("robotc preview — {}", doc.title),
        &data,
        PREVIEW_JS,
    )
}

/// The `robotc serve` page; it fetches the scene and the session's state from the API.
pub fn serve_html(title: &str) -> String {
    page(&format!("robotc serve — {title}"), "", SERVE_JS)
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
