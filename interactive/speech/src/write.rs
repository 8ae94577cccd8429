//! Writers of a projected grammar: W3C SRGS 1.0 XML and JSGF 1.0.

use crate::project::{SAlt, SItem, SpeechGrammar, GARBAGE_RULE};

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// SRGS 1.0 XML (`tag-format="semantics/1.0-literals"`: a tag is the literal value of its
/// alternative). Deterministic: the same grammar gives the same bytes.
pub fn srgs(sg: &SpeechGrammar) -> String {
    let mut o = String::new();
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    o.push_str(&format!(
        "<!-- robotc grammar export: the speech projection of grammar `{}` -->\n",
        xml_escape(&sg.name).replace("--", "- -")
    ));
    for (w, phones) in &sg.pronunciations {
        o.push_str(&format!(
            "<!-- pronunciation from letter to sound (not in the dictionary): {} {} -->\n",
            xml_escape(w).replace("--", "- -"),
            phones.join(" ")
        ));
    }
    o.push_str(&format!(
        "<grammar xmlns=\"http://www.w3.org/2001/06/grammar\" version=\"1.0\" xml:lang=\"en-US\" mode=\"voice\" root=\"{}\" tag-format=\"semantics/1.0-literals\">\n",
        xml_escape(&sg.rules[sg.root].name)
    ));
    for r in &sg.rules {
        if r.name == GARBAGE_RULE {
            // The wildcard is SRGS's own `GARBAGE`: the vocabulary rule is for JSGF.
            continue;
        }
        o.push_str(&format!(
            "  <rule id=\"{}\" scope=\"{}\">\n",
            xml_escape(&r.name),
            if r.public { "public" } else { "private" }
        ));
        o.push_str("    <one-of>\n");
        for a in &r.alts {
            o.push_str("      ");
            srgs_alt(a, &mut o);
            o.push('\n');
        }
        o.push_str("    </one-of>\n");
        o.push_str("  </rule>\n");
    }
    o.push_str("</grammar>\n");
    o
}

fn srgs_alt(a: &SAlt, o: &mut String) {
    o.push_str("<item>");
    srgs_items(&a.items, o);
    if let Some(t) = &a.tag {
        o.push_str(&format!("<tag>{}</tag>", xml_escape(t)));
    }
    o.push_str("</item>");
}

fn srgs_items(items: &[SItem], o: &mut String) {
    let mut first = true;
    for it in items {
        if !first {
            o.push(' ');
        }
        first = false;
        match it {
            SItem::Word(w) => o.push_str(&xml_escape(w)),
            SItem::Optional(v) => {
                o.push_str("<item repeat=\"0-1\">");
                srgs_items(v, o);
                o.push_str("</item>");
            }
            SItem::OneOf(alts) => {
                o.push_str("<one-of>");
                for a in alts {
                    srgs_alt(a, o);
                }
                o.push_str("</one-of>");
            }
            SItem::Ref(n) => o.push_str(&format!("<ruleref uri=\"#{}\"/>", xml_escape(n))),
            SItem::Garbage => o.push_str("<ruleref special=\"GARBAGE\"/>"),
        }
    }
}

/// JSGF 1.0. Tags are word-like (`{pick}`, `{block3}`); the wildcard is any word of the
/// grammar, repeated (`<robotc_garbage>*`).
pub fn jsgf(sg: &SpeechGrammar) -> String {
    let mut o = String::new();
    o.push_str("#JSGF V1.0;\n\n");
    o.push_str(&format!(
        "// robotc grammar export: the speech projection of grammar `{}`\n",
        sg.name.replace('\n', " ")
    ));
    // The session dictionary a recogniser needs besides its own (CMUdict lines).
    for (w, phones) in &sg.pronunciations {
        o.push_str(&format!(
            "// pronunciation from letter to sound (not in the dictionary): {w} {}\n",
            phones.join(" ")
        ));
    }
    o.push_str(&format!("grammar {};\n\n", jsgf_name(&sg.name)));
    for r in &sg.rules {
        let head = format!("{}<{}> = ", if r.public { "public " } else { "" }, r.name);
        o.push_str(&head);
        let pad = " ".repeat(head.len() - 2);
        for (i, a) in r.alts.iter().enumerate() {
            if i > 0 {
                o.push('\n');
                o.push_str(&pad);
                o.push_str("| ");
            }
            jsgf_alt(a, &mut o, true);
        }
        o.push_str(";\n");
    }
    o
}

fn jsgf_name(s: &str) -> String {
    let n: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if n.is_empty() || n.starts_with(|c: char| c.is_ascii_digit()) {
        format!("g{n}")
    } else {
        n
    }
}

fn jsgf_alt(a: &SAlt, o: &mut String, top: bool) {
    // Every alternative of more than one item is grouped: JSGF readers differ in how
    // they bind a sequence next to `|` and a tag (pyjsgf 1.9 reads `a b {t} | c` as
    // `a (b {t} | c)`).
    let group = a.items.len() > 1 || (a.tag.is_some() && !top);
    if group {
        o.push_str("( ");
    }
    jsgf_items(&a.items, o);
    if group {
        o.push_str(" )");
    }
    if let Some(t) = &a.tag {
        o.push_str(&format!(" {{{t}}}"));
    }
}

fn jsgf_items(items: &[SItem], o: &mut String) {
    let mut first = true;
    for it in items {
        if !first {
            o.push(' ');
        }
        first = false;
        match it {
            SItem::Word(w) => o.push_str(w),
            SItem::Optional(v) => {
                o.push_str("[ ");
                jsgf_items(v, o);
                o.push_str(" ]");
            }
            SItem::OneOf(alts) => {
                o.push_str("( ");
                for (i, a) in alts.iter().enumerate() {
                    if i > 0 {
                        o.push_str(" | ");
                    }
                    jsgf_alt(a, o, false);
                }
                o.push_str(" )");
            }
            SItem::Ref(n) => o.push_str(&format!("<{n}>")),
            SItem::Garbage => o.push_str(&format!("<{GARBAGE_RULE}>*")),
        }
    }
}
