//! Letter to sound: a pronunciation for a word the recogniser's dictionary lacks, so that
//! every word of a grammar can be said (docs/speech.md, "Letter to sound"). espeak-ng
//! spells the word in its phoneme mnemonics (`espeak-ng -q -x --sep=_ -v en-us WORD`:
//! `zorbex` is `z_'o@_b_E_k_s`), and [`cmu_phones`] maps them to the CMU phone set of the
//! US-English acoustic model (`Z AO R B EH K S`).
//!
//! The step is behind a trait so that the projection stays free of processes: the CLI and
//! the REPL give the dictionary an [`Espeak`]; a dictionary without one reports the
//! word as unknown (E1001), as before.

use std::process::Command;

/// A pronunciation for a word, in the acoustic model's phones, or why there is none.
pub trait LetterToSound: Send + Sync {
    fn pronounce(&self, word: &str) -> Result<Vec<String>, String>;
}

/// espeak-ng's US-English rules, the same voice the speech tests synthesise with.
pub struct Espeak {
    pub program: String,
    pub voice: String,
}

/// The environment variable naming the letter-to-sound program (espeak-ng by default;
/// `none` for no letter-to-sound step: a word the dictionary lacks is then E1001).
pub const LTS_ENV: &str = "ROBOTC_SPEECH_LTS";

impl Espeak {
    /// espeak-ng, or the program `$ROBOTC_SPEECH_LTS` names; `None` when it says `none`.
    pub fn from_env() -> Option<Espeak> {
        match std::env::var(LTS_ENV) {
            Ok(v) if v == "none" => None,
            Ok(v) if !v.is_empty() => Some(Espeak {
                program: v,
                ..Espeak::default()
            }),
            _ => Some(Espeak::default()),
        }
    }
}

impl Default for Espeak {
    fn default() -> Espeak {
        Espeak {
            program: "espeak-ng".into(),
            voice: "en-us".into(),
        }
    }
}

impl LetterToSound for Espeak {
    fn pronounce(&self, word: &str) -> Result<Vec<String>, String> {
        if word.is_empty() || !word.chars().all(|c| c.is_alphabetic() || c == '\'') {
            return Err(format!("`{word}` is not a word of letters"));
        }
        let o = Command::new(&self.program)
            .args(["-q", "-x", "--sep=_", "-v", &self.voice, word])
            .output()
            .map_err(|e| {
                format!(
                    "the letter-to-sound step cannot run `{}` ({e}; apt-get install espeak-ng)",
                    self.program
                )
            })?;
        if !o.status.success() {
            return Err(format!(
                "`{}` failed: {}",
                self.program,
                String::from_utf8_lossy(&o.stderr).trim()
            ));
        }
        cmu_phones(&String::from_utf8_lossy(&o.stdout))
    }
}

/// espeak-ng's English phoneme mnemonics and the CMU phones they are (an r-coloured
/// vowel is the vowel and R, as CMUdict writes `more` M AO R). espeak-ng's US-English
/// flap and glottal stop are T, as CMUdict writes `water` and `button`.
const TABLE: &[(&str, &str)] = &[
    // Vowels and diphthongs.
    ("a", "AE"),
    ("aa", "AE"),
    ("a#", "AH"),
    ("A:", "AA"),
    ("A@", "AA R"),
    ("A", "AA"),
    ("0", "AA"),
    ("O:", "AO"),
    ("O", "AO"),
    ("O@", "AO R"),
    ("o@", "AO R"),
    ("oU", "OW"),
    ("o", "OW"),
    ("V", "AH"),
    ("@", "AH"),
    ("@2", "AH"),
    ("@5", "AH"),
    ("@L", "AH L"),
    ("3", "ER"),
    ("3:", "ER"),
    ("I", "IH"),
    ("I#", "IH"),
    ("I2", "IH"),
    ("i", "IY"),
    ("i:", "IY"),
    ("i@", "IH R"),
    ("i@3", "IH R"),
    ("E", "EH"),
    ("e", "EH"),
    ("e@", "EH R"),
    ("eI", "EY"),
    ("aI", "AY"),
    ("aI@", "AY ER"),
    ("aI3", "AY ER"),
    ("aU", "AW"),
    ("aU@", "AW ER"),
    ("OI", "OY"),
    ("U", "UH"),
    ("u:", "UW"),
    ("u", "UW"),
    ("U@", "UH R"),
    ("u@", "UH R"),
    // Consonants.
    ("p", "P"),
    ("b", "B"),
    ("t", "T"),
    ("t#", "T"),
    ("*", "T"),
    ("?", "T"),
    ("d", "D"),
    ("k", "K"),
    ("x", "K"),
    ("g", "G"),
    ("f", "F"),
    ("v", "V"),
    ("T", "TH"),
    ("D", "DH"),
    ("s", "S"),
    ("z", "Z"),
    ("S", "SH"),
    ("Z", "ZH"),
    ("h", "HH"),
    ("C", "HH"),
    ("m", "M"),
    ("m-", "M"),
    ("n", "N"),
    ("n-", "N"),
    ("N", "NG"),
    ("l", "L"),
    ("l-", "L"),
    ("L", "L"),
    ("r", "R"),
    ("r-", "R"),
    ("w", "W"),
    ("W", "W"),
    ("j", "Y"),
    ("tS", "CH"),
    ("dZ", "JH"),
];

/// The CMU phones of espeak-ng's `-x --sep=_` output: phonemes separated by `_` (words
/// by spaces), stress marks (`'`, `,`, `%`, `=`) and espeak-ng's length and boundary
/// marks (`!`, `;`, `:` alone, `|`) dropped. A mnemonic without a counterpart is an error
/// naming it.
pub fn cmu_phones(espeak: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for ph in espeak.split(|c: char| c == '_' || c.is_whitespace()) {
        let ph: String = ph
            .chars()
            .filter(|c| !matches!(c, '\'' | ',' | '%' | '=' | '!' | '|' | ';'))
            .collect();
        if ph.is_empty() || ph == ":" {
            continue;
        }
        let Some((_, cmu)) = TABLE.iter().find(|(e, _)| *e == ph) else {
            return Err(format!(
                "espeak-ng's phoneme `{ph}` (of `{}`) has no counterpart in the acoustic model's phone set",
                espeak.trim()
            ));
        };
        out.extend(cmu.split_whitespace().map(String::from));
    }
    if out.is_empty() {
        return Err("espeak-ng gave no phonemes".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::cmu_phones;

    fn cmu(s: &str) -> String {
        cmu_phones(s).unwrap().join(" ")
    }

    #[test]
    fn espeak_mnemonics_become_the_models_phones() {
        // espeak-ng 1.51's en-us output for each word, and CMUdict's entry beside it.
        assert_eq!(cmu("z_'o@_b_E_k_s"), "Z AO R B EH K S");
        assert_eq!(cmu("f_l_'o@_p"), "F L AO R P");
        assert_eq!(cmu("b_l_'0_k"), "B L AA K"); // block: B L AA K
        assert_eq!(cmu("T_r_'i:"), "TH R IY"); // three: TH R IY
        assert_eq!(cmu("b_'3:_z"), "B ER Z"); // burrs: B ER Z
        assert_eq!(cmu("V_n_f_'aa_s_@_n"), "AH N F AE S AH N"); // unfasten: AH N F AE S AH N
        assert_eq!(cmu("b_'V_?_n-"), "B AH T N"); // button: B AH T AH N
        assert_eq!(cmu("w_'O:_t#_3"), "W AO T ER"); // water: W AO T ER
        assert_eq!(cmu("tS_'3:_tS  dZ_'V_dZ"), "CH ER CH JH AH JH");
        // A word espeak-ng spells out letter by letter (`qzxv`).
        assert_eq!(
            cmu("k_j_,u:_z_,i:_;_,E_k_s_v_'i:"),
            "K Y UW Z IY EH K S V IY"
        );
        assert!(cmu_phones("q_'0").unwrap_err().contains("`q`"));
        assert!(cmu_phones("  ").is_err());
    }
}
