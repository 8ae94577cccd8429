//! The recogniser's pronunciation dictionary (CMUdict format: `word PH ON ES`, alternates
//! written `word(2)`): which words the recogniser can hear.

use crate::lts::LetterToSound;
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Where Debian's `pocketsphinx-en-us` puts the US-English dictionary.
pub const DEFAULT_DICT: &str = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
/// The environment variable that overrides [`DEFAULT_DICT`] (the `--dict` flag wins).
pub const DICT_ENV: &str = "ROBOTC_SPEECH_DICT";

pub struct Dictionary {
    pub path: PathBuf,
    words: HashSet<String>,
    /// The letter-to-sound step for words the file lacks ([`Dictionary::learn`]); none
    /// unless given ([`Dictionary::with_letter_to_sound`]).
    lts: Option<Box<dyn LetterToSound>>,
    /// What the step said for each word asked about, so each is asked once.
    learned: Mutex<BTreeMap<String, Result<Vec<String>, String>>>,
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
            lts: None,
            learned: Mutex::new(BTreeMap::new()),
        }
    }

    /// The dictionary with a letter-to-sound step for the words it lacks.
    pub fn with_letter_to_sound(mut self, lts: Box<dyn LetterToSound>) -> Dictionary {
        self.lts = Some(lts);
        self
    }

    /// A pronunciation (the acoustic model's phones) for a word the file lacks, from the
    /// letter-to-sound step; why there is none otherwise (no step, or the step's reason).
    pub fn learn(&self, word: &str) -> Result<Vec<String>, String> {
        let w = word.to_lowercase();
        let Some(lts) = &self.lts else {
            return Err("no letter-to-sound step was given".into());
        };
        let mut learned = self.learned.lock().unwrap_or_else(|e| e.into_inner());
        learned
            .entry(w.clone())
            .or_insert_with(|| lts.pronounce(&w))
            .clone()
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

    struct Spell;
    impl LetterToSound for Spell {
        fn pronounce(&self, word: &str) -> Result<Vec<String>, String> {
            match word {
                "florp" => Ok(vec![
                    "F".into(),
                    "L".into(),
                    "AO".into(),
                    "R".into(),
                    "P".into(),
                ]),
                _ => Err(format!("cannot say `{word}`")),
            }
        }
    }

    #[test]
    fn a_word_the_file_lacks_is_learned_by_the_letter_to_sound_step() {
        let d = Dictionary::parse("block B L AA K\n", Path::new("x"));
        assert!(d.learn("florp").unwrap_err().contains("no letter-to-sound"));
        let d = d.with_letter_to_sound(Box::new(Spell));
        assert_eq!(d.learn("Florp").unwrap().join(" "), "F L AO R P");
        assert_eq!(d.learn("zzz").unwrap_err(), "cannot say `zzz`");
        assert!(!d.contains("florp"));
    }
}
