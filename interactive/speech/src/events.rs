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
    /// Audio time (s) before the frames the word timings count from: 0 for a file; in a
    /// live stream the silence before the speech that was not kept.
    pub lead_s: f64,
    /// The standard deviation (dB) of the speech frames' energies (ten or more of them).
    pub variation_db: Option<f64>,
    /// A live utterance: its pauses that speech followed, and the silence at its end.
    pub pauses: Vec<Pause>,
    pub end_pause: Option<Pause>,
    /// Seconds without speech at the end of the audio fed (by the frame energies).
    pub trailing_s: f64,
}

/// A pause (10 ms frames without speech) inside a live utterance, or the silence that
/// ended it: what the live endpointing's waits were chosen against (docs/speech.md,
/// "Live audio").
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Pause {
    pub frames: usize,
    /// The partial result at its end, as a sentence of the grammar.
    pub sentence: crate::sentences::Completion,
    /// Frames the partial result had stayed the same at its end.
    pub hyp_age: usize,
    /// Frames the grammar's best path had spent after its last word at its end (in
    /// silence or noise).
    pub after_word: Option<usize>,
}

fn parser_text(sg: &SpeechGrammar, text: &str) -> String {
    let words: Vec<String> = text.split_whitespace().map(String::from).collect();
    crate::sentences::to_parser_words(sg, &words).join(" ")
}

/// A partial result of utterance `utterance` as a speech event at session time `t`.
pub fn partial_event(sg: &SpeechGrammar, text: &str, t: f64, utterance: &str) -> Value {
    json!({
        "t": t,
        "modality": "speech",
        "text": parser_text(sg, text),
        "utterance": utterance,
        "final": false,
    })
}

/// The final result of a decoded utterance that started at session time `t0`, at the
/// end of its audio, with its word timings; `None` when it was rejected.
pub fn final_event(sg: &SpeechGrammar, d: &Decoded, t0: f64, utterance: &str) -> Option<Value> {
    let text = d.text.as_ref()?;
    let timings: Vec<Value> = d
        .words
        .iter()
        .map(|w| json!({"word": w.word, "start": t0 + d.lead_s + w.start, "end": t0 + d.lead_s + w.end}))
        .collect();
    Some(json!({
        "t": t0 + d.audio_s,
        "modality": "speech",
        "text": parser_text(sg, text),
        "utterance": utterance,
        "final": true,
        "heard": text,
        "timings": timings,
        "alternatives": d.nbest,
    }))
}

/// The speech events of a decoded utterance that started at session time `t0`: the
/// partial results (at the audio time they appeared) and the final result at the end
/// of the audio. A rejected utterance gives no event.
pub fn speech_events(sg: &SpeechGrammar, d: &Decoded, t0: f64, utterance: &str) -> Vec<Value> {
    let Some(text) = &d.text else {
        return Vec::new();
    };
    let mut out: Vec<Value> = d
        .partials
        .iter()
        .filter(|p| &p.text != text)
        .map(|p| partial_event(sg, &p.text, t0 + p.t, utterance))
        .collect();
    out.extend(final_event(sg, d, t0, utterance));
    out
}
