//! The recogniser's pronunciation dictionary (CMUdict format: `word PH ON ES`, alternates
//! written `word(2)`): which words the recogniser can hear.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Where Debian's `pocketsphinx-en-us` puts the US-English dictionary.
pub const DEFAULT_DICT: &str = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
/// The environment variable that overrides [`DEFAULT_DICT`] (the `--dict` flag wins).
pub const DICT_ENV: &str = "ROBOTC_SPEECH_DICT";

pub struct Dictionary {
    pub path: PathBuf,
    words: HashSet<String>,
}

/// The dictionary path: the flag, else `$ROBOTC_SPEECH_DICT`, else the Debian path.
pub fn dict_path(flag: Option<&Path>) -> PathBuf {
    if let Some(p) = flag {
        return p.to_path_buf();
    }
    match std::env::var_os(DICT_ENV) {
        Some(v) if !v.is_empty() => PathBuf::from(v),
        _ => PathBuf::from(DEFAULT_DICT),
    }
}

/// Why a dictionary cannot be used (reported as E1002 by whoever loads it).
#[derive(Debug)]
pub enum DictError {
    /// The file cannot be read.
    Unreadable(std::io::Error),
    /// The file has no `word PHONES` line.
    Empty,
}

impl std::fmt::Display for DictError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DictError::Unreadable(e) => write!(f, "{e}"),
            DictError::Empty => f.write_str("it has no `word PHONES` entries"),
        }
    }
}

impl std::error::Error for DictError {}

impl Dictionary {
    /// Reads a dictionary file. Lines that are not `word phones…` are ignored; an
    /// unreadable file or one without a single entry is an error (with the reason).
    pub fn load(path: &Path) -> Result<Dictionary, DictError> {
        let bytes = std::fs::read(path).map_err(DictError::Unreadable)?;
        let text = String::from_utf8_lossy(&bytes);
        let d = Dictionary::parse(&text, path);
        if d.words.is_empty() {
            return Err(DictError::Empty);
        }
        Ok(d)
    }

    pub fn parse(text: &str, path: &Path) -> Dictionary {
        let mut words = HashSet::new();
        for line in text.lines() {
            let mut it = line.split_whitespace();
            let (Some(w), Some(_phone)) = (it.next(), it.next()) else {
                continue;
            };
            if w.starts_with(";;") {
                continue;
            }
            let base = match w.find('(') {
                Some(i) if w.ends_with(')') && i > 0 => &w[..i],
                _ => w,
            };
            words.insert(base.to_lowercase());
        }
        Dictionary {
            path: path.to_path_buf(),
            words,
        }
    }

    pub fn contains(&self, word: &str) -> bool {
        self.words.contains(&word.to_lowercase())
    }

    pub fn len(&self) -> usize {
        self.words.len()
    }

    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// A word the dictionary lacks written as two words it has, each of at least four
    /// letters (`woodenblock` → `wooden block`), the longest first part first. Shorter
    /// parts would make syllables into words (`quitar` is not `quit ar`).
    pub fn split_compound(&self, word: &str) -> Option<Vec<String>> {
        let w = word.to_lowercase();
        if self.contains(&w) || !w.chars().all(|c| c.is_alphabetic()) {
            return None;
        }
        let idx: Vec<usize> = w.char_indices().map(|(i, _)| i).collect();
        for &i in idx.iter().rev() {
            let (a, b) = w.split_at(i);
            if a.chars().count() < 4 || b.chars().count() < 4 {
                continue;
            }
            if self.contains(a) && self.contains(b) {
                return Some(vec![a.to_string(), b.to_string()]);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_entries_and_alternates_and_splits_compounds() {
        let d = Dictionary::parse(
            ";;; comment\nwooden W UH D AH N\nblock B L AA K\nblock(2) B L AO K\n\nbad\n",
            Path::new("x"),
        );
        assert!(d.contains("Block"));
        assert!(!d.contains("bad"));
        assert_eq!(d.len(), 2);
        assert_eq!(
            d.split_compound("woodenblock"),
            Some(vec!["wooden".into(), "block".into()])
        );
        assert_eq!(d.split_compound("block"), None);
        assert_eq!(d.split_compound("xyz"), None);
        let d = Dictionary::parse(
            "quit K W IH T\nar AA R\nun AH N\nfasten F AE S AH N\n",
            Path::new("x"),
        );
        assert_eq!(d.split_compound("quitar"), None);
        assert_eq!(d.split_compound("unfasten"), None);
    }
}
