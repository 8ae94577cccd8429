//! Audio input of the REPL: `robotc repl FILE --audio FILE.wav`, the `audio PATH` line
//! and the `{"t": …, "modality": "audio", "path": …}` event. A WAV file is decoded
//! against the speech projection of the session's grammar (exported as JSGF) and what
//! was said goes into the session as speech events: partial results, then the final
//! result with word timings (docs/speech.md).
//!
//! Without the `speech` feature every audio input is answered with E1008; a bad WAV
//! file with E1006/E1007. Nothing here panics on bad input.

use robotc::report::Reporter;
use robotc_diagnostics::{registry as codes, Diagnostic, SourceMap};
use robotc_fusion::reply::Reply;
use robotc_fusion::session::Session;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// `--audio` and `--dict` of `robotc repl`.
pub struct Options {
    pub audio: Option<PathBuf>,
    pub dict: Option<PathBuf>,
}

fn not_built() -> Diagnostic {
    Diagnostic::error(
        codes::SPEECH_NOT_BUILT,
        "this robotc was built without speech recognition: it cannot decode audio", None
    )
    .with_help("build with `cargo build --features speech` (needs Debian's libpocketsphinx-dev and pocketsphinx-en-us)")
}

impl Options {
    /// Checks what can be checked before the session starts: `--audio` in a build
    /// without speech is E1008 (exit 2); a WAV file that cannot be used is E1006/E1007
    /// (exit 2).
    pub fn new(
        audio: Option<&Path>,
        dict: Option<&Path>,
        report: Reporter,
    ) -> Result<Options, i32> {
        if let Some(path) = audio {
            if !robotc_speech::HAS_RECOGNISER {
                report.print(&[not_built()], &SourceMap::new());
                return Err(2);
            }
            if let Err(d) = read_wav(path) {
                report.print(&[d], &SourceMap::new());
                return Err(2);
            }
        }
        Ok(Options {
            audio: audio.map(Path::to_path_buf),
            dict: dict.map(Path::to_path_buf),
        })
    }
}

fn read_wav(path: &Path) -> Result<robotc_speech::wav::Audio, Diagnostic> {
    robotc_speech::wav::read(path).map_err(|e| {
        let (code, help) = match &e {
            robotc_speech::wav::WavError::Malformed(_) => (
                codes::AUDIO_MALFORMED,
                "give a RIFF WAVE file (16 kHz, mono, 16-bit PCM)",
            ),
            robotc_speech::wav::WavError::Unsupported(_) => (
                codes::AUDIO_FORMAT,
                "convert it: sox IN.wav -r 16000 -c 1 -b 16 OUT.wav",
            ),
        };
        Diagnostic::error(code, format!("`{}`: {e}", path.display()), None).with_help(help)
    })
}

/// The recogniser and the grammar it was made for, kept between audio inputs.
#[cfg_attr(not(feature = "speech"), allow(dead_code))]
struct Loaded {
    jsgf: String,
    grammar: robotc_speech::SpeechGrammar,
    #[cfg(feature = "speech")]
    recogniser: robotc_speech::decoder::Recogniser,
}

pub struct Speech {
    pub opts: Options,
    loaded: Option<Loaded>,
    utterances: usize,
    /// Some audio input could not be used (the REPL then exits with status 1).
    pub failed: bool,
}

fn err_replies(d: &Diagnostic) -> Vec<Reply> {
    vec![Reply::diagnostic(d, &SourceMap::new())]
}

impl Speech {
    pub fn new(opts: Options) -> Speech {
        Speech {
            opts,
            loaded: None,
            utterances: 0,
            failed: false,
        }
    }

    /// The `audio` event: `Some(reply lines)` when `v` is one, else `None` (not ours).
    pub fn event(&mut self, session: &mut Session, t: f64, v: &Value) -> Option<Vec<Reply>> {
        if v.get("modality").and_then(Value::as_str) != Some("audio") {
            return None;
        }
        let Some(path) = v.get("path").and_then(Value::as_str) else {
            self.failed = true;
            return Some(err_replies(
                &Diagnostic::error(
                    codes::AUDIO_EVENT,
                    "an audio event needs a \"path\" (a WAV file)",
                    None,
                )
                .with_help(r#"write {"t": 0.0, "modality": "audio", "path": "command.wav"}"#),
            ));
        };
        Some(self.audio(session, t, Path::new(path)).0)
    }

    /// Decodes `path` as said from session time `t0` and feeds the session. Returns the
    /// reply lines and the session time at the end of the audio.
    pub fn audio(&mut self, session: &mut Session, t0: f64, path: &Path) -> (Vec<Reply>, f64) {
        match self.decode_and_feed(session, t0, path) {
            Ok(r) => r,
            Err(d) => {
                self.failed = true;
                (err_replies(&d), t0)
            }
        }
    }

    fn grammar(&mut self, session: &Session) -> Result<&mut Loaded, Diagnostic> {
        let dict = crate::grammar_cmd::load_dictionary(self.opts.dict.as_deref())?;
        let spans = std::collections::HashMap::new();
        let (sg, diags) = robotc_speech::speech_grammar(
            &session.program,
            &session.parser.graph,
            &spans,
            &dict,
            "repl",
        );
        let Some(sg) = sg else {
            let first = diags.into_iter().find(|d| d.is_error());
            return Err(first.unwrap_or_else(|| {
                Diagnostic::error(codes::SPEECH_EMPTY, "nothing can be said", None)
            }));
        };
        let (jsgf, _) = robotc_speech::render(&sg, robotc_speech::Format::Jsgf);
        if self.loaded.as_ref().is_some_and(|l| l.jsgf == jsgf) {
            return self.loaded.as_mut().ok_or_else(not_built);
        }
        #[cfg(feature = "speech")]
        {
            let paths = robotc_speech::decoder::ModelPaths::locate(&dict.path);
            let recogniser =
                robotc_speech::decoder::Recogniser::new(&paths, &jsgf).map_err(|e| {
                    Diagnostic::error(
                        codes::SPEECH_RECOGNISER,
                        format!("the recogniser cannot start: {e}"),
                        None,
                    )
                })?;
            self.loaded = Some(Loaded {
                jsgf,
                grammar: sg,
                recogniser,
            });
            self.loaded.as_mut().ok_or_else(not_built)
        }
        #[cfg(not(feature = "speech"))]
        {
            let _ = Loaded { jsgf, grammar: sg };
            Err(not_built())
        }
    }

    #[cfg(not(feature = "speech"))]
    fn decode_and_feed(
        &mut self,
        _session: &mut Session,
        _t0: f64,
        _path: &Path,
    ) -> Result<(Vec<Reply>, f64), Diagnostic> {
        let _ = (&self.loaded, self.utterances, Self::grammar);
        Err(not_built())
    }

    #[cfg(feature = "speech")]
    fn decode_and_feed(
        &mut self,
        session: &mut Session,
        t0: f64,
        path: &Path,
    ) -> Result<(Vec<Reply>, f64), Diagnostic> {
        use robotc_fusion::session::Input;
        let audio = read_wav(path)?;
        self.utterances += 1;
        let id = format!("audio-{}", self.utterances);
        let loaded = self.grammar(session)?;
        let decoded = loaded
            .recogniser
            .decode(&audio.samples, audio.rate)
            .map_err(|e| {
                Diagnostic::error(
                    codes::SPEECH_RECOGNISER,
                    format!("the recogniser failed on `{}`: {e}", path.display()),
                    None,
                )
            })?;
        let end = t0 + decoded.audio_s;
        let mut out = Vec::new();
        let Some(text) = &decoded.text else {
            out.push(Reply::NotUnderstood { reason: format!(
                "`{}` fits no command the grammar knows{}",
                path.display(),
                match &decoded.best {
                    Some(b) => format!(
                        " (the closest sentence, \"{b}\", fits the sounds {:.0} per frame worse than free speech and leaves {:.2} s of speech unexplained)",
                        -decoded.margin_per_frame, decoded.unexplained_s
                    ),
                    None => String::new(),
                }
            )});
            return Ok((out, end));
        };
        let span = match (decoded.words.first(), decoded.words.last()) {
            (Some(a), Some(b)) => format!(", {:.2}-{:.2} s", t0 + a.start, t0 + b.end),
            _ => String::new(),
        };
        out.push(Reply::info(format!("  (heard \"{text}\"{span})")));
        for ev in robotc_speech::events::speech_events(&loaded.grammar, &decoded, t0, &id) {
            let t = ev.get("t").and_then(Value::as_f64).unwrap_or(end);
            let partial = ev.get("final").and_then(Value::as_bool) == Some(false);
            let replies = session.input(t, Input::Event(ev));
            // A partial result may stop inside a phrase ("wooden" of "wooden block"):
            // what it does not fit is revised by the next result, so it is not reported.
            out.extend(
                replies
                    .into_iter()
                    .filter(|r| !(partial && matches!(r, Reply::NotUnderstood { .. }))),
            );
        }
        Ok((out, end))
    }
}
