//! `robotc grammar export FILE --format srgs|jsgf [-o OUT] [--dict FILE] [--grammar G.3mg]`:
//! the speech projection of the grammar the REPL uses for a program (docs/speech.md).
//!
//! Exit status: 0 written (warnings allowed), 1 the program or grammar has errors
//! (unknown words: E1001, nothing to say: E1005, …), 2 a file cannot be read or written
//! or the dictionary is missing (E1002).

use robotc::driver;
use robotc_diagnostics::{registry as codes, render_human, Diagnostic, SourceMap};
use robotc_speech::Format;
use std::io::Write;
use std::path::{Path, PathBuf};

pub struct ExportArgs<'a> {
    pub file: &'a Path,
    pub format: Format,
    pub out: Option<&'a Path>,
    pub dict: Option<&'a Path>,
    pub three_mg: Option<&'a Path>,
    pub color: bool,
}

/// Prints diagnostics: with source snippets when they point into a file, else as
/// `error[CODE]: message` with their notes and help.
pub fn print_diagnostics(diags: &[Diagnostic], map: &SourceMap, color: bool) {
    let (located, loose): (Vec<&Diagnostic>, Vec<&Diagnostic>) = diags
        .iter()
        .partition(|d| d.primary_span() != robotc_diagnostics::Span::default());
    let mut err = anstream::stderr();
    if !located.is_empty() {
        let owned: Vec<Diagnostic> = located.into_iter().cloned().collect();
        let _ = err.write_all(render_human(&owned, map, color).as_bytes());
    }
    for d in loose {
        let _ = err.write_all(short(d).as_bytes());
    }
}

/// A diagnostic without a source location, in a few lines.
pub fn short(d: &Diagnostic) -> String {
    let mut s = format!(
        "{}[{}]: {}\n",
        if d.is_error() { "error" } else { "warning" },
        d.code,
        d.message
    );
    for n in &d.notes {
        s.push_str(&format!("  = note: {n}\n"));
    }
    if let Some(h) = &d.help {
        s.push_str(&format!("  = help: {h}\n"));
    }
    s
}

/// Loads the dictionary for export and recognition (E1002 when it cannot be read).
pub fn load_dictionary(flag: Option<&Path>) -> Result<robotc_speech::dict::Dictionary, Diagnostic> {
    let path = robotc_speech::dict::dict_path(flag);
    robotc_speech::dict::Dictionary::load(&path).map_err(|why| {
        Diagnostic::error(
            codes::SPEECH_NO_DICTIONARY,
            format!(
                "cannot read the recogniser's dictionary `{}`: {why}",
                path.display()
            ),
            robotc_diagnostics::Span::default(),
        )
        .with_help(format!(
            "install Debian's pocketsphinx-en-us (apt-get install pocketsphinx-en-us), or give a CMUdict-format file with --dict FILE or ${}",
            robotc_speech::dict::DICT_ENV
        ))
    })
}

pub fn export_main(a: &ExportArgs) -> i32 {
    let loaded = match driver::load_or_exit(&[a.file.to_path_buf()]) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let c = driver::check_symbolic(&loaded, None);
    let mut map = loaded.map;
    if c.diagnostics.iter().any(|d| d.is_error()) {
        print_diagnostics(&c.diagnostics, &map, a.color);
        return 1;
    }
    let three_mg = match a.three_mg {
        None => None,
        Some(p) => match std::fs::read(p) {
            Ok(b) => Some((p.display().to_string(), driver::decode(&b).0)),
            Err(e) => {
                eprintln!("error: cannot read `{}`: {e}", p.display());
                return 2;
            }
        },
    };
    let dict = match load_dictionary(a.dict) {
        Ok(d) => d,
        Err(d) => {
            print_diagnostics(&[d], &map, a.color);
            return 2;
        }
    };
    let (graph, spans, gdiags) = robotc_speech::repl_grammar(
        &c.program,
        &mut map,
        three_mg.as_ref().map(|(n, t)| (n.as_str(), t.as_str())),
    );
    if gdiags.iter().any(|d| d.is_error()) {
        print_diagnostics(&gdiags, &map, a.color);
        return 1;
    }
    let name = a
        .file
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "robotc".into());
    let name = if name == "main" {
        a.file
            .parent()
            .and_then(|p| p.file_name())
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or(name)
    } else {
        name
    };
    let (sg, mut diags) = robotc_speech::speech_grammar(&c.program, &graph, &spans, &dict, &name);
    let Some(sg) = sg else {
        print_diagnostics(&diags, &map, a.color);
        return 1;
    };
    let (text, more) = robotc_speech::render(&sg, a.format);
    diags.extend(more);
    print_diagnostics(&diags, &map, a.color);
    match a.out {
        None => {
            let mut out = std::io::stdout().lock();
            if out
                .write_all(text.as_bytes())
                .and_then(|_| out.flush())
                .is_err()
            {
                return 2;
            }
        }
        Some(path) => {
            let tmp: PathBuf = path.with_extension("robotc-tmp");
            if let Err(e) = std::fs::write(&tmp, &text).and_then(|_| std::fs::rename(&tmp, path)) {
                let _ = std::fs::remove_file(&tmp);
                eprintln!("error: cannot write `{}`: {e}", path.display());
                return 2;
            }
        }
    }
    0
}
