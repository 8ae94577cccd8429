//! `robotc grammar export FILE --format srgs|jsgf [-o OUT] [--dict FILE] [--grammar G.3mg]`:
//! the speech projection of the grammar the REPL uses for a program (docs/speech.md).
//!
//! Exit status: 0 written (warnings allowed), 1 the program or grammar has errors
//! (unknown words: E1001, nothing to say: E1005, …), 2 a file cannot be read or written
//! or the dictionary is missing (E1002).

use robotc::driver;
use robotc::report::Reporter;
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_speech::Format;
use std::io::Write;
use std::path::{Path, PathBuf};

pub struct ExportArgs<'a> {
    pub file: &'a Path,
    pub format: Format,
    pub out: Option<&'a Path>,
    pub dict: Option<&'a Path>,
    pub three_mg: Option<&'a Path>,
    pub report: Reporter,
}

/// Loads the dictionary for export and recognition (E1002 when it cannot be read).
pub fn load_dictionary(flag: Option<&Path>) -> Result<robotc_speech::dict::Dictionary, Diagnostic> {
    let path = robotc_speech::dict::dict_path(flag);
    let dict = robotc_speech::dict::Dictionary::load(&path).map_err(|why| {
        Diagnostic::error(
            codes::SPEECH_NO_DICTIONARY,
            format!(
                "cannot read the recogniser's dictionary `{}`: {why}",
                path.display()
            ), None
        )
        .with_help(format!(
            "install Debian's pocketsphinx-en-us (apt-get install pocketsphinx-en-us), or give a CMUdict-format file with --dict FILE or ${}",
            robotc_speech::dict::DICT_ENV
        ))
    })?;
    // Words the dictionary lacks get a pronunciation from espeak-ng (docs/speech.md,
    // "Letter to sound").
    Ok(match robotc_speech::lts::Espeak::from_env() {
        Some(e) => dict.with_letter_to_sound(Box::new(e)),
        None => dict,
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
        a.report.print(&c.diagnostics, &map);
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
            a.report.print(&[d], &map);
            return 2;
        }
    };
    let (graph, spans, gdiags) = robotc_speech::repl_grammar(
        &c.program,
        &mut map,
        three_mg.as_ref().map(|(n, t)| (n.as_str(), t.as_str())),
    );
    if gdiags.iter().any(|d| d.is_error()) {
        a.report.print(&gdiags, &map);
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
        a.report.print(&diags, &map);
        return 1;
    };
    let (text, more) = robotc_speech::render(&sg, a.format);
    diags.extend(more);
    a.report.print(&diags, &map);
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
