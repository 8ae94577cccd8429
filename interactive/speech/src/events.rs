//! Recognition results as the REPL's speech events (docs/repl.md): partial results of
//! one utterance (`"final": false`) revising each other, then the final result with its
//! word timings. Recognised words are turned into the parser's words first
//! ([`crate::sentences::to_parser_words`]).

use crate::project::SpeechGrammar;
use serde_json::{json, Value};

/// A partial result while the audio comes in.
#[derive(Clone, Debug, PartialEq)]
pub struct Partial {
    /// Audio time (s) when it was seen.
    pub t: f64,
    pub text: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct WordTiming {
    pub word: String,
    pub start: f64,
    pub end: f64,
}

/// What the recogniser made of one utterance.
#[derive(Clone, Debug, Default)]
pub struct Decoded {
    /// Partial results, each different from the one before (they grow word by word and
    /// may revise the last word).
    pub partials: Vec<Partial>,
    /// The final hypothesis when accepted; `None` when the utterance is rejected.
    pub text: Option<String>,
    /// What the grammar search found, accepted or not.
    pub best: Option<String>,
    pub words: Vec<WordTiming>,
    /// Distinct N-best strings, best first (grammar mode repeats strings).
    pub nbest: Vec<String>,
    /// The grammar path's acoustic score minus the phone loop's, per frame (log base
    /// 1.0001): how much worse the grammar's words fit the sounds than free phones.
    pub margin_per_frame: f64,
    /// Seconds of speech (by frame energy) the grammar path put into silence or noise.
    pub unexplained_s: f64,
    pub frames: i32,
    pub audio_s: f64,
}

fn parser_text(sg: &SpeechGrammar, text: &str) -> String {
    let words: Vec<String> = text.split_whitespace().map(String::from).collect();
    crate::sentences::to_parser_words(sg, &words).join(" ")
}

/// The speech events of a decoded utterance that started at session time `t0`: the
/// partial results (at the audio time they appeared) and the final result at the end
/// of the audio. A rejected utterance gives no event.
pub fn speech_events(sg: &SpeechGrammar, d: &Decoded, t0: f64, utterance: &str) -> Vec<Value> {
    let Some(text) = &d.text else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for p in &d.partials {
        if &p.text == text {
            continue;
        }
        out.push(json!({
            "t": t0 + p.t,
            "modality": "speech",
            "text": parser_text(sg, &p.text),
            "utterance": utterance,
            "final": false,
        }));
    }
    let timings: Vec<Value> = d
        .words
        .iter()
        .map(|w| json!({"word": w.word, "start": t0 + w.start, "end": t0 + w.end}))
        .collect();
    out.push(json!({
        "t": t0 + d.audio_s,
        "modality": "speech",
        "text": parser_text(sg, text),
        "utterance": utterance,
        "final": true,
        "heard": text,
        "timings": timings,
        "alternatives": d.nbest,
    }));
    out
}
