//! Audio input of the REPL: `robotc repl FILE --audio FILE.wav`, the `audio PATH` line
//! and the `{"t": …, "modality": "audio", "path": …}` event. A WAV file is decoded
//! against the speech projection of the session's grammar (exported as JSGF) and what
//! was said goes into the session as speech events: partial results, then the final
//! result with word timings (docs/speech.md).
//!
//! Live audio comes as it is recorded: raw samples on `--audio-stream PATH` (read by a
//! thread of `repl.rs`) or `{"modality": "audio", "pcm": …}` chunks of the events
//! protocol. Each chunk is fed to the recogniser when it arrives; partial results go to
//! the session at once, and where the voice-activity detector hears the speech end the
//! utterance's final result goes in and the next chunk starts a new utterance.
//!
//! Without the `speech` feature every audio input is answered with E1008; a bad WAV
//! file with E1006/E1007, a bad chunk with E1116. Nothing here panics on bad input.

use robotc::report::Reporter;
use robotc_diagnostics::{registry as codes, Diagnostic, SourceMap};
use robotc_fusion::reply::Reply;
use robotc_fusion::session::Session;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The sample rate of live audio (the acoustic model's): 16 kHz, mono, 16-bit.
pub const LIVE_RATE: u32 = 16_000;

/// `--audio`, `--audio-stream` and `--dict` of `robotc repl`.
pub struct Options {
    pub audio: Option<PathBuf>,
    /// Raw live audio: a FIFO, a file, or `-` (standard input).
    pub stream: Option<PathBuf>,
    pub dict: Option<PathBuf>,
}

/// Where the time of one command went, for `robotc repl --timings` (docs/repl.md).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    /// In the recogniser: feeding the utterance's audio and ending it.
    pub decoding: Duration,
    /// In the session outside verification: parsing, fusing, replying.
    pub fusion: Duration,
    /// Lowering, planning and verifying (`Session::verification_time`).
    pub verification: Duration,
    /// Live audio: from the arrival of the audio in which the voice-activity detector
    /// heard the speech end to the reply to the final result, and whether that queued a
    /// command.
    pub end_of_speech: Option<(Duration, bool)>,
}

impl Timing {
    /// The time of `f` (one call into the session), split into fusion and verification.
    pub fn of<R>(session: &mut Session, f: impl FnOnce(&mut Session) -> R) -> (R, Timing) {
        let t = Instant::now();
        let v0 = session.verification_time();
        let r = f(session);
        let verification = session.verification_time().saturating_sub(v0);
        let timing = Timing {
            verification,
            fusion: t.elapsed().saturating_sub(verification),
            ..Timing::default()
        };
        (r, timing)
    }

    #[cfg_attr(not(feature = "speech"), allow(dead_code))]
    fn add(&mut self, o: Timing) {
        self.decoding += o.decoding;
        self.fusion += o.fusion;
        self.verification += o.verification;
    }

    /// The `--timings` line (docs/repl.md, *Timings*): milliseconds with one decimal.
    pub fn text(self) -> String {
        let ms = |d: Duration| format!("{:.1} ms", d.as_secs_f64() * 1e3);
        let mut s = format!(
            "  (timings: decoding {}, fusion {}, verification {}",
            ms(self.decoding),
            ms(self.fusion),
            ms(self.verification)
        );
        if let Some((d, queued)) = self.end_of_speech {
            let what = if queued { "queued" } else { "reply" };
            s.push_str(&format!(", end of speech to {what} {}", ms(d)));
        }
        s.push(')');
        s
    }

    /// The `--timings` object of `--format json`.
    pub fn to_json(self) -> Value {
        let ms = |d: Duration| (d.as_secs_f64() * 1e4).round() / 10.0;
        serde_json::json!({
            "kind": "timings",
            "decoding_ms": ms(self.decoding),
            "fusion_ms": ms(self.fusion),
            "verification_ms": ms(self.verification),
            "end_of_speech_ms": self.end_of_speech.map(|(d, _)| ms(d)),
            "queued": self.end_of_speech.map(|(_, q)| q),
        })
    }
}

fn not_built() -> Diagnostic {
    Diagnostic::error(
        codes::SPEECH_NOT_BUILT,
        "this robotc was built without speech recognition: it cannot decode audio", None
    )
    .with_help("build with `cargo build --features speech` (needs Debian's libpocketsphinx-dev and pocketsphinx-en-us)")
}

impl Options {
    /// Checks what can be checked before the session starts: `--audio` or
    /// `--audio-stream` in a build without speech is E1008 (exit 2); a WAV file that cannot
    /// be used is E1006/E1007, a stream that does not exist E1117 (exit 2).
    pub fn new(
        audio: Option<&Path>,
        stream: Option<&Path>,
        dict: Option<&Path>,
        report: Reporter,
    ) -> Result<Options, i32> {
        let problem = if (audio.is_some() || stream.is_some()) && !robotc_speech::HAS_RECOGNISER {
            Some(not_built())
        } else {
            stream
                .filter(|p| *p != Path::new("-") && !p.exists())
                .map(|p| stream_error(p, "it does not exist"))
                .or_else(|| audio.and_then(|p| read_wav(p).err()))
        };
        if let Some(d) = problem {
            report.print(&[d], &SourceMap::new());
            return Err(2);
        }
        Ok(Options {
            audio: audio.map(Path::to_path_buf),
            stream: stream.map(Path::to_path_buf),
            dict: dict.map(Path::to_path_buf),
        })
    }
}

/// E1117: the live audio stream `path` cannot be read.
pub fn stream_error(path: &Path, why: &str) -> Diagnostic {
    Diagnostic::error(
        codes::AUDIO_STREAM,
        format!("the audio stream `{}` cannot be read: {why}", path.display()),
        None,
    )
    .with_help("give a FIFO or file of raw 16 kHz mono 16-bit little-endian samples, or `-` for standard input (mkfifo /tmp/mic.pcm; arecord -f S16_LE -r 16000 -c 1 -t raw > /tmp/mic.pcm)")
}

/// The samples of a live chunk's `pcm` (base64 of 16-bit little-endian samples).
fn pcm_samples(pcm: &str) -> Result<Vec<i16>, String> {
    use base64::Engine;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(pcm.trim())
        .map_err(|e| format!("`pcm` is not base64: {e}"))?;
    if bytes.len() % 2 != 0 {
        return Err(format!(
            "`pcm` has {} bytes: 16-bit samples come in pairs of bytes",
            bytes.len()
        ));
    }
    Ok(le_samples(&bytes))
}

/// 16-bit little-endian samples of `bytes` (a last odd byte is left out): the format of
/// live audio, on a stream and in `pcm` chunks.
pub fn le_samples(bytes: &[u8]) -> Vec<i16> {
    bytes
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect()
}

/// The utterance of live audio being decoded.
#[cfg_attr(not(feature = "speech"), allow(dead_code))]
struct LiveUtterance {
    id: String,
    /// Session time of its first sample.
    t0: f64,
    timing: Timing,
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
    live: Option<LiveUtterance>,
    /// The live audio was answered with an error (no recogniser): the rest of it until it
    /// stops gets no more replies.
    live_refused: bool,
    /// The timings of the last command that came from audio, for `--timings`.
    timing: Option<Timing>,
    /// The recogniser's dictionary, read once (a few MB of text).
    dict: Option<robotc_speech::dict::Dictionary>,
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
            live: None,
            live_refused: false,
            timing: None,
            dict: None,
        }
    }

    /// Loads the recogniser for the session's grammar before live audio comes, so that
    /// the first utterance does not wait for the model. An error is the reply.
    pub fn prepare(&mut self, session: &Session) -> Vec<Reply> {
        match self.grammar(session) {
            Ok(_) => Vec::new(),
            Err(d) => {
                self.failed = true;
                self.live_refused = true;
                err_replies(&d)
            }
        }
    }

    /// The timings of the command the last audio input gave, once.
    pub fn take_timing(&mut self) -> Option<Timing> {
        self.timing.take()
    }

    /// The `audio` event: `Some(reply lines)` when `v` is one, else `None` (not ours).
    /// `arrived` is when its line was read (the start of `--timings`' end of speech).
    pub fn event(
        &mut self,
        session: &mut Session,
        t: f64,
        v: &Value,
        arrived: Instant,
    ) -> Option<Vec<Reply>> {
        if v.get("modality").and_then(Value::as_str) != Some("audio") {
            return None;
        }
        if let Some(pcm) = v.get("pcm") {
            let chunk = |d: String| {
                err_replies(
                    &Diagnostic::error(codes::AUDIO_CHUNK, d, None).with_help(
                        r#"send base64 of 16 kHz mono 16-bit little-endian samples: {"t": 0.0, "modality": "audio", "pcm": "AAABAP7/"}"#,
                    ),
                )
            };
            let Some(pcm) = pcm.as_str() else {
                return Some(chunk("`pcm` must be a string (base64)".into()));
            };
            if let Some(rate) = v.get("rate") {
                if rate.as_u64() != Some(u64::from(LIVE_RATE)) {
                    return Some(err_replies(
                        &Diagnostic::error(
                            codes::AUDIO_FORMAT,
                            format!("live audio at {rate} Hz: the recogniser takes 16000 Hz"),
                            None,
                        )
                        .with_help("resample it: sox IN -r 16000 -c 1 -b 16 -t raw -"),
                    ));
                }
            }
            return Some(match pcm_samples(pcm) {
                Ok(samples) => self.live(session, t, &samples, arrived),
                Err(why) => chunk(why),
            });
        }
        if v.get("end").and_then(Value::as_bool) == Some(true) {
            return Some(self.live_end(session, t, arrived));
        }
        let Some(path) = v.get("path").and_then(Value::as_str) else {
            self.failed = true;
            return Some(err_replies(
                &Diagnostic::error(
                    codes::AUDIO_EVENT,
                    "an audio event needs a \"path\" (a WAV file), a \"pcm\" chunk or \"end\": true",
                    None,
                )
                .with_help(r#"write {"t": 0.0, "modality": "audio", "path": "command.wav"}"#),
            ));
        };
        Some(self.audio(session, t, Path::new(path)).0)
    }

    /// Live audio: `samples` (16 kHz mono) whose first sample is at session time `t`,
    /// arrived at `arrived`. Fed to the recogniser now, in pieces of at most 0.1 s; a
    /// partial result goes to the session at once, and where the voice-activity detector
    /// hears the speech end, the final result (the rest of the audio starts the next
    /// utterance).
    pub fn live(
        &mut self,
        session: &mut Session,
        t: f64,
        samples: &[i16],
        arrived: Instant,
    ) -> Vec<Reply> {
        if !robotc_speech::HAS_RECOGNISER {
            self.failed = true;
            if std::mem::replace(&mut self.live_refused, true) {
                return Vec::new();
            }
            return err_replies(&not_built());
        }
        let mut out = Vec::new();
        let rate = f64::from(LIVE_RATE);
        for (k, piece) in samples.chunks(LIVE_RATE as usize / 10).enumerate() {
            let at = t + (k * LIVE_RATE as usize / 10) as f64 / rate;
            match self.live_piece(session, at, piece, arrived) {
                Ok(r) => out.extend(r),
                Err(d) => {
                    self.failed = true;
                    self.live = None;
                    if !std::mem::replace(&mut self.live_refused, true) {
                        out.extend(err_replies(&d));
                    }
                    break;
                }
            }
        }
        out
    }

    /// The live audio stopped at session time `t` (the end of `--audio-stream`, or an
    /// `"end": true` event): an utterance under way gets its final result.
    pub fn live_end(&mut self, session: &mut Session, t: f64, arrived: Instant) -> Vec<Reply> {
        self.live_refused = false;
        match self.finish_live(session, t, arrived) {
            Ok(r) => r,
            Err(d) => {
                self.failed = true;
                err_replies(&d)
            }
        }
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
        if self.dict.is_none() {
            self.dict = Some(crate::grammar_cmd::load_dictionary(
                self.opts.dict.as_deref(),
            )?);
        }
        let dict = self.dict.as_ref().ok_or_else(not_built)?;
        let spans = std::collections::HashMap::new();
        let (sg, diags) = robotc_speech::speech_grammar(
            &session.program,
            &session.parser.graph,
            &spans,
            dict,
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
            let mut recogniser =
                robotc_speech::decoder::Recogniser::with_words(&paths, &jsgf, &sg.pronunciations)
                    .map_err(|e| {
                    Diagnostic::error(
                        codes::SPEECH_RECOGNISER,
                        format!("the recogniser cannot start: {e}"),
                        None,
                    )
                })?;
            // A live utterance whose words make a sentence nothing can follow ends
            // after a short silence (docs/speech.md, "Live audio").
            recogniser.sentences = Some(sg.clone());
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
        let _ = (&self.loaded, self.utterances, Self::grammar, &self.timing);
        Err(not_built())
    }

    #[cfg(not(feature = "speech"))]
    fn live_piece(
        &mut self,
        _session: &mut Session,
        _t: f64,
        _piece: &[i16],
        _arrived: Instant,
    ) -> Result<Vec<Reply>, Diagnostic> {
        Err(not_built())
    }

    #[cfg(not(feature = "speech"))]
    fn finish_live(
        &mut self,
        _session: &mut Session,
        _t: f64,
        _arrived: Instant,
    ) -> Result<Vec<Reply>, Diagnostic> {
        self.live = None;
        Ok(Vec::new())
    }

    /// One piece (at most 0.1 s) of live audio, its first sample at session time `t`.
    #[cfg(feature = "speech")]
    fn live_piece(
        &mut self,
        session: &mut Session,
        t: f64,
        piece: &[i16],
        arrived: Instant,
    ) -> Result<Vec<Reply>, Diagnostic> {
        use robotc_fusion::session::Input;
        let end_t = t + piece.len() as f64 / f64::from(LIVE_RATE);
        if self.live.is_none() {
            let loaded = self.grammar(session)?;
            loaded
                .recogniser
                .begin_live(LIVE_RATE)
                .map_err(|e| recogniser_failed("the live audio", &e))?;
            self.utterances += 1;
            self.live = Some(LiveUtterance {
                id: format!("audio-{}", self.utterances),
                t0: t,
                timing: Timing::default(),
            });
        }
        let (Some(loaded), Some(live)) = (self.loaded.as_mut(), self.live.as_mut()) else {
            return Err(not_built());
        };
        let clock = Instant::now();
        let partial = loaded.recogniser.feed(piece);
        live.timing.decoding += clock.elapsed();
        let partial = partial.map_err(|e| recogniser_failed("the live audio", &e))?;
        let mut out = Vec::new();
        if let Some(p) = partial {
            let ev =
                robotc_speech::events::partial_event(&loaded.grammar, &p.text, end_t, &live.id);
            let (replies, timing) = Timing::of(session, |s| s.input(end_t, Input::Event(ev)));
            live.timing.add(timing);
            // As for a file: what a partial result does not fit yet is not reported.
            out.extend(
                replies
                    .into_iter()
                    .filter(|r| !matches!(r, Reply::NotUnderstood { .. })),
            );
        }
        if loaded.recogniser.ended() {
            out.extend(self.finish_live(session, end_t, arrived)?);
        }
        Ok(out)
    }

    /// Ends the live utterance under way at session time `t`: its final result goes to
    /// the session (or its rejection is said, and what its partial results began is
    /// dropped). `arrived` is when the audio that ended it came.
    #[cfg(feature = "speech")]
    fn finish_live(
        &mut self,
        session: &mut Session,
        t: f64,
        arrived: Instant,
    ) -> Result<Vec<Reply>, Diagnostic> {
        use robotc_fusion::session::Input;
        let Some(mut live) = self.live.take() else {
            return Ok(Vec::new());
        };
        let Some(loaded) = self.loaded.as_mut() else {
            return Err(not_built());
        };
        let heard = loaded.recogniser.heard();
        let clock = Instant::now();
        let decoded = loaded.recogniser.end();
        live.timing.decoding += clock.elapsed();
        let decoded = decoded.map_err(|e| recogniser_failed("the live audio", &e))?;
        let what = format!("the speech ending at {t:.2} s");
        let Some(ev) =
            robotc_speech::events::final_event(&loaded.grammar, &decoded, live.t0, &live.id)
        else {
            let mut out = session.utterance_rejected(&live.id);
            if heard && decoded.best.is_some() {
                out.insert(0, not_understood(&what, &decoded));
                live.timing.end_of_speech = Some((arrived.elapsed(), false));
                self.timing = Some(live.timing);
            }
            return Ok(out);
        };
        let mut out = vec![heard_line(&decoded, live.t0)];
        let (replies, timing) = Timing::of(session, |s| s.input(t, Input::Event(ev)));
        live.timing.add(timing);
        let queued = replies.iter().any(|r| matches!(r, Reply::Queued { .. }));
        live.timing.end_of_speech = Some((arrived.elapsed(), queued));
        self.timing = Some(live.timing);
        out.extend(replies);
        Ok(out)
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
        // A live utterance under way ends first: the recogniser decodes one at a time.
        let mut out = self.finish_live(session, t0, Instant::now())?;
        self.utterances += 1;
        let id = format!("audio-{}", self.utterances);
        let loaded = self.grammar(session)?;
        let clock = Instant::now();
        let decoded = loaded.recogniser.decode(&audio.samples, audio.rate);
        let mut timing = Timing {
            decoding: clock.elapsed(),
            ..Timing::default()
        };
        let decoded =
            decoded.map_err(|e| recogniser_failed(&format!("`{}`", path.display()), &e))?;
        let end = t0 + decoded.audio_s;
        if decoded.text.is_none() {
            out.push(not_understood(&format!("`{}`", path.display()), &decoded));
            return Ok((out, end));
        }
        out.push(heard_line(&decoded, t0));
        for ev in robotc_speech::events::speech_events(&loaded.grammar, &decoded, t0, &id) {
            let t = ev.get("t").and_then(Value::as_f64).unwrap_or(end);
            let partial = ev.get("final").and_then(Value::as_bool) == Some(false);
            let (replies, tm) = Timing::of(session, |s| s.input(t, Input::Event(ev)));
            timing.add(tm);
            // A partial result may stop inside a phrase ("wooden" of "wooden block"):
            // what it does not fit is revised by the next result, so it is not reported.
            out.extend(
                replies
                    .into_iter()
                    .filter(|r| !(partial && matches!(r, Reply::NotUnderstood { .. }))),
            );
        }
        self.timing = Some(timing);
        Ok((out, end))
    }
}

#[cfg(feature = "speech")]
fn recogniser_failed(what: &str, e: &robotc_speech::decoder::RecogniserError) -> Diagnostic {
    Diagnostic::error(
        codes::SPEECH_RECOGNISER,
        format!("the recogniser failed on {what}: {e}"),
        None,
    )
}

/// `(heard "…", 0.41-1.87 s)`: the words and when they were said, in session time.
#[cfg(feature = "speech")]
fn heard_line(d: &robotc_speech::decoder::Decoded, t0: f64) -> Reply {
    let span = match (d.words.first(), d.words.last()) {
        (Some(a), Some(b)) => format!(
            ", {:.2}-{:.2} s",
            t0 + d.lead_s + a.start,
            t0 + d.lead_s + b.end
        ),
        _ => String::new(),
    };
    Reply::info(format!(
        "  (heard \"{}\"{span})",
        d.text.as_deref().unwrap_or_default()
    ))
}

/// The reply to a rejected utterance: what `what` was closest to, and by how much it
/// missed (docs/speech.md, "Rejection").
#[cfg(feature = "speech")]
fn not_understood(what: &str, d: &robotc_speech::decoder::Decoded) -> Reply {
    Reply::NotUnderstood {
        reason: format!(
            "{what} fits no command the grammar knows{}",
            match &d.best {
                Some(b) => format!(
                    " (the closest sentence, \"{b}\", fits the sounds {:.0} per frame worse than free speech and leaves {:.2} s of speech unexplained{})",
                    -d.margin_per_frame,
                    d.unexplained_s,
                    match d.variation_db {
                        Some(v) if v < robotc_speech::decoder::MIN_VARIATION_DB => format!(
                            "; its loudness varies by {v:.1} dB, a steady sound rather than speech"
                        ),
                        Some(_) => String::new(),
                        None => "; hardly any of it is louder than the noise floor".into(),
                    }
                ),
                None => String::new(),
            }
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::pcm_samples;

    #[test]
    fn live_chunks_are_base64_of_little_endian_samples() {
        assert_eq!(pcm_samples("AAABAP7/"), Ok(vec![0, 1, -2]));
        assert_eq!(pcm_samples(""), Ok(vec![]));
        assert!(pcm_samples("AAAB").unwrap_err().contains("pairs of bytes"));
        assert!(pcm_samples("not base64!")
            .unwrap_err()
            .contains("not base64"));
    }
}
