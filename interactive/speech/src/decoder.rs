//! Offline recognition with Debian's libpocketsphinx (`libpocketsphinx3`,
//! "5prealpha" API: configuration through sphinxbase's `cmd_ln_t`). Only the few
//! functions used are declared, as they are in `/usr/include/pocketsphinx/pocketsphinx.h`
//! and `ps_search.h`; the registry crates declare an older, different API.
//!
//! Two decoders run over the same audio, chunk by chunk: one constrained by the exported
//! JSGF grammar, and a phone loop (`-allphone`) that may say anything. The grammar path
//! cannot score better than free phones; how much worse it scores per frame is the
//! rejection measure: speech outside the grammar forces the grammar path through
//! phones that were not said, and scores far below the phone loop.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr;

#[repr(C)]
struct PsDecoder {
    _p: [u8; 0],
}
#[repr(C)]
struct CmdLn {
    _p: [u8; 0],
}
#[repr(C)]
struct ArgT {
    _p: [u8; 0],
}
#[repr(C)]
struct PsSeg {
    _p: [u8; 0],
}
#[repr(C)]
struct PsNbest {
    _p: [u8; 0],
}
#[repr(C)]
struct Cmn {
    _p: [u8; 0],
}

/// The leading fields of sphinxbase's `feat_t` (`sphinxbase/feat.h` of Debian's
/// 0.8+5prealpha), up to the cepstral-mean state, which no function returns: the
/// layout is the header's, field for field.
#[repr(C)]
struct FeatHead {
    refcount: c_int,
    name: *mut c_char,
    cepsize: i32,
    n_stream: i32,
    stream_len: *mut u32,
    window_size: i32,
    n_sv: i32,
    sv_len: *mut u32,
    subvecs: *mut *mut i32,
    sv_buf: *mut f32,
    sv_dim: i32,
    cmn: c_int,
    varnorm: i32,
    agc: c_int,
    compute_feat: *mut c_void,
    cmn_struct: *mut Cmn,
}

extern "C" {
    fn ps_args() -> *const ArgT;
    fn cmd_ln_parse_r(
        inout: *mut CmdLn,
        defn: *const ArgT,
        argc: i32,
        argv: *mut *mut c_char,
        strict: i32,
    ) -> *mut CmdLn;
    fn cmd_ln_free_r(c: *mut CmdLn) -> c_int;
    fn err_set_logfp(stream: *mut c_void);
    fn ps_init(config: *mut CmdLn) -> *mut PsDecoder;
    fn ps_free(ps: *mut PsDecoder) -> c_int;
    fn ps_set_jsgf_string(ps: *mut PsDecoder, name: *const c_char, jsgf: *const c_char) -> c_int;
    fn ps_add_word(
        ps: *mut PsDecoder,
        word: *const c_char,
        phones: *const c_char,
        update: c_int,
    ) -> c_int;
    fn ps_set_search(ps: *mut PsDecoder, name: *const c_char) -> c_int;
    fn ps_start_stream(ps: *mut PsDecoder) -> c_int;
    fn ps_start_utt(ps: *mut PsDecoder) -> c_int;
    fn ps_process_raw(
        ps: *mut PsDecoder,
        data: *const i16,
        n_samples: usize,
        no_search: c_int,
        full_utt: c_int,
    ) -> c_int;
    fn ps_end_utt(ps: *mut PsDecoder) -> c_int;
    fn ps_get_hyp(ps: *mut PsDecoder, out_best_score: *mut i32) -> *const c_char;
    fn ps_get_n_frames(ps: *mut PsDecoder) -> c_int;
    fn ps_get_in_speech(ps: *mut PsDecoder) -> u8;
    fn ps_seg_iter(ps: *mut PsDecoder) -> *mut PsSeg;
    fn ps_seg_next(seg: *mut PsSeg) -> *mut PsSeg;
    fn ps_seg_word(seg: *mut PsSeg) -> *const c_char;
    fn ps_seg_frames(seg: *mut PsSeg, sf: *mut c_int, ef: *mut c_int);
    fn ps_seg_prob(seg: *mut PsSeg, ascr: *mut i32, lscr: *mut i32, lback: *mut i32) -> i32;
    fn ps_nbest(ps: *mut PsDecoder) -> *mut PsNbest;
    fn ps_nbest_next(nb: *mut PsNbest) -> *mut PsNbest;
    fn ps_nbest_hyp(nb: *mut PsNbest, out_score: *mut i32) -> *const c_char;
    fn ps_nbest_free(nb: *mut PsNbest);
    fn ps_get_feat(ps: *mut PsDecoder) -> *mut FeatHead;
    fn cmn_live_get(cmn: *mut Cmn, vec: *mut f32);
    fn cmn_live_set(cmn: *mut Cmn, vec: *const f32);
}

/// Where Debian's `pocketsphinx-en-us` puts the US-English model.
pub const DEFAULT_MODEL: &str = "/usr/share/pocketsphinx/model/en-us";
/// Overrides [`DEFAULT_MODEL`] (a directory with `en-us/` and `en-us-phone.lm.bin`).
pub const MODEL_ENV: &str = "ROBOTC_SPEECH_MODEL";

/// Frames per second of the model's front end (`-frate`, default 100).
const FRAME_RATE: f64 = 100.0;

/// Per-frame acoustic margin (log base 1.0001) of the grammar path below the phone loop
/// beyond which an utterance is rejected as outside the grammar: the 1st percentile of
/// in-grammar synthetic speech kept apart from the tests (docs/speech.md, "Rejection").
pub const DEFAULT_REJECT_MARGIN: f64 = 26.0;

/// Seconds of speech (by frame energy) the grammar path may put into silence or noise
/// before the utterance is rejected: above the most (0.15 s) of in-grammar synthetic
/// speech kept apart from the tests (docs/speech.md, "Rejection").
pub const MAX_UNEXPLAINED_S: f64 = 0.2;

/// The least variation (standard deviation, dB) of an utterance's frame energies from its
/// first speech frame to its last ([`Energies::variation_db`]) that is accepted, which
/// must also have ten or more speech frames: a steady loud tone in a live stream was
/// heard as "undo" once a second with margins and unexplained speech both within their
/// bounds (its frames vary by 0.0–0.8 dB, and once the stream's floor has risen to it
/// none is 12 dB above it). Speech varies by several dB on a faint floor, but a
/// one-syllable command on a loud floor (white noise at 5 % of full scale) by as little as
/// 1.8 dB: the bound is about twice the tone's most (docs/speech.md, "Rejection").
pub const MIN_VARIATION_DB: f64 = 1.5;

/// A frame (25 ms window every 10 ms, as the model's front end) is speech when its
/// energy is this many dB above the utterance's quietest tenth.
const SPEECH_ABOVE_FLOOR_DB: f64 = 12.0;

/// Frame energies (dB) of the audio as it comes: a 25 ms window every 10 ms, as the
/// model's front end frames it, computed while the audio is fed so that the end of the
/// utterance only compares them.
struct Energies {
    step: usize,
    win: usize,
    /// Samples not yet dropped (the last window's worth and what follows).
    pending: Vec<i16>,
    db: Vec<f64>,
    /// A live stream's floor before this utterance ([`Recogniser::begin_live`]): the
    /// floor is the lower of it and the utterance's own.
    stream_floor: Option<f64>,
}

impl Energies {
    fn new(rate: u32) -> Energies {
        let step = (rate as usize / FRAME_RATE as usize).max(1);
        Energies {
            step,
            win: step * 5 / 2,
            pending: Vec::new(),
            db: Vec::new(),
            stream_floor: None,
        }
    }

    fn feed(&mut self, chunk: &[i16]) {
        self.pending.extend_from_slice(chunk);
        let mut start = 0;
        while start + self.win <= self.pending.len() {
            let w = &self.pending[start..start + self.win];
            let mut e = 0.0;
            for &x in w {
                e += f64::from(x) * f64::from(x);
            }
            self.db.push(10.0 * (e / self.win as f64 + 1.0).log10());
            start += self.step;
        }
        self.pending.drain(..start);
    }

    /// The standard deviation (dB) of the frames' energies from the first speech frame to
    /// the last, when ten or more are speech: speech rises and falls with its syllables,
    /// down towards the floor between them, by several dB, a steady sound (a tone, a
    /// machine's hum) hardly at all. The frames between the speech frames count: on a
    /// loud floor only the loudest part of each syllable is 12 dB above it, and those
    /// alone varied by as little as 1.6 dB (docs/speech.md, "Side by side").
    fn variation_db(&self) -> Option<f64> {
        let sp = self.speech();
        if sp.iter().filter(|s| **s).count() < 10 {
            return None;
        }
        let first = sp.iter().position(|s| *s)?;
        let last = sp.iter().rposition(|s| *s)?;
        let e = &self.db[first..=last];
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let var = e.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / e.len() as f64;
        Some(var.sqrt())
    }

    /// How many frames at the end carry no speech.
    fn trailing_silence(&self) -> usize {
        self.speech().iter().rev().take_while(|s| !**s).count()
    }

    /// Which frames carry speech: this many dB above the utterance's own floor (the
    /// 10th percentile of its frame energies), or a live stream's floor when lower.
    fn speech(&self) -> Vec<bool> {
        if self.db.is_empty() {
            return Vec::new();
        }
        let Some(own) = tenth_percentile(self.db.clone()) else {
            return Vec::new();
        };
        let floor = self.stream_floor.map_or(own, |f| f.min(own));
        self.db
            .iter()
            .map(|&e| e > floor + SPEECH_ABOVE_FLOOR_DB)
            .collect()
    }
}

/// The 10th percentile of frame energies (the value a sort would put at `len / 10`), in
/// linear time; `None` of none.
fn tenth_percentile(mut db: Vec<f64>) -> Option<f64> {
    if db.is_empty() {
        return None;
    }
    let k = db.len() / 10;
    Some(*db.select_nth_unstable_by(k, f64::total_cmp).1)
}

/// The grammar decoder's word insertion penalty (`-wip`): a probability that multiplies
/// the path's score at every word, scaled by the language weight (6.5). Chosen on
/// synthetic speech separate from the tests (docs/speech.md, "Status"): the earlier
/// 1e-4 cost e^-60 per word and deleted the grammar's short words ("grab block one"
/// for "grab the block one", "screw into" for "screw it into").
pub const GRAMMAR_WIP: &str = "0.1";

pub struct ModelPaths {
    pub hmm: PathBuf,
    pub phone_lm: PathBuf,
    pub dict: PathBuf,
}

impl ModelPaths {
    /// The model directory from `$ROBOTC_SPEECH_MODEL` or the Debian path, and a
    /// dictionary.
    pub fn locate(dict: &Path) -> ModelPaths {
        let dir = match std::env::var_os(MODEL_ENV) {
            Some(v) if !v.is_empty() => PathBuf::from(v),
            _ => PathBuf::from(DEFAULT_MODEL),
        };
        ModelPaths {
            hmm: dir.join("en-us"),
            phone_lm: dir.join("en-us-phone.lm.bin"),
            dict: dict.to_path_buf(),
        }
    }

    fn check(&self) -> Result<(), RecogniserError> {
        for (what, p) in [
            ("acoustic model", &self.hmm),
            ("phone language model", &self.phone_lm),
            ("dictionary", &self.dict),
        ] {
            if !p.exists() {
                return Err(RecogniserError::MissingModel {
                    what,
                    path: p.clone(),
                });
            }
        }
        Ok(())
    }
}

/// Why the recogniser cannot start or failed on an utterance.
#[derive(Debug, Clone, PartialEq)]
pub enum RecogniserError {
    /// A model file is not where it was looked for.
    MissingModel { what: &'static str, path: PathBuf },
    /// A path or the grammar contains a NUL byte (C strings cannot carry it).
    NulByte(String),
    /// libpocketsphinx refused: what it did not do.
    Pocketsphinx(&'static str),
    /// Audio was fed, or an utterance ended, with no utterance started.
    NoUtterance,
}

impl std::fmt::Display for RecogniserError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecogniserError::MissingModel { what, path } => write!(
                f,
                "the {what} `{}` does not exist (install Debian's pocketsphinx-en-us, or set {MODEL_ENV})",
                path.display()
            ),
            RecogniserError::NulByte(s) => write!(f, "`{s}` contains a NUL byte"),
            RecogniserError::Pocketsphinx(what) => write!(f, "pocketsphinx {what}"),
            RecogniserError::NoUtterance => f.write_str("no utterance was started"),
        }
    }
}

impl std::error::Error for RecogniserError {}

/// One decoder instance.
struct Decoder {
    ps: *mut PsDecoder,
    config: *mut CmdLn,
    /// Where the live cepstral mean lives, and its value after loading (the model's
    /// `-cmninit` of `feat.params`).
    cmn: *mut Cmn,
    cmn_init: Vec<f32>,
}

impl Drop for Decoder {
    fn drop(&mut self) {
        // SAFETY: both were returned non-null by pocketsphinx and are freed once here.
        unsafe {
            ps_free(self.ps);
            cmd_ln_free_r(self.config);
        }
    }
}

fn cstr(s: &str) -> Result<CString, RecogniserError> {
    CString::new(s).map_err(|_| RecogniserError::NulByte(s.to_string()))
}

fn path_str(p: &Path) -> Result<CString, RecogniserError> {
    cstr(&p.to_string_lossy())
}

impl Decoder {
    fn new(args: &[(&str, CString)]) -> Result<Decoder, RecogniserError> {
        // SAFETY: disabling sphinxbase's log output (a NULL stream is documented).
        unsafe { err_set_logfp(ptr::null_mut()) };
        let mut owned: Vec<CString> = vec![cstr("robotc")?];
        for (k, v) in args {
            owned.push(cstr(k)?);
            owned.push(v.clone());
        }
        let mut argv: Vec<*mut c_char> = owned.iter().map(|s| s.as_ptr() as *mut c_char).collect();
        // SAFETY: argv points at NUL-terminated strings that outlive the call;
        // cmd_ln_parse_r copies what it keeps.
        let config = unsafe {
            cmd_ln_parse_r(
                ptr::null_mut(),
                ps_args(),
                argv.len() as i32,
                argv.as_mut_ptr(),
                1,
            )
        };
        if config.is_null() {
            return Err(RecogniserError::Pocketsphinx("rejected its configuration"));
        }
        // SAFETY: config is a valid cmd_ln_t.
        let ps = unsafe { ps_init(config) };
        if ps.is_null() {
            // SAFETY: config is ours to free.
            unsafe { cmd_ln_free_r(config) };
            return Err(RecogniserError::Pocketsphinx("could not load the model"));
        }
        // SAFETY: ps is valid; its feat_t outlives the decoder's use of it, and the
        // head mirrors the header's layout.
        let (cmn, cepsize) = unsafe {
            let feat = ps_get_feat(ps);
            if feat.is_null() {
                (ptr::null_mut(), 0)
            } else {
                ((*feat).cmn_struct, (*feat).cepsize)
            }
        };
        let mut decoder = Decoder {
            ps,
            config,
            cmn,
            cmn_init: Vec::new(),
        };
        if cmn.is_null() || !(1..=64).contains(&cepsize) {
            return Err(RecogniserError::Pocketsphinx(
                "computes features other than the expected ones",
            ));
        }
        decoder.cmn_init = vec![0f32; cepsize as usize];
        // SAFETY: cmn is the decoder's; the vector holds cepsize values.
        unsafe { cmn_live_get(cmn, decoder.cmn_init.as_mut_ptr()) };
        Ok(decoder)
    }

    /// Puts the live cepstral mean back to the model's initial one. Debian's decoder
    /// carries it from utterance to utterance (and `ps_start_stream` does not reset
    /// it): estimated over the speech frames the voice-activity detector keeps, it
    /// drifts away from the whole-utterance mean the model was trained with, and every
    /// utterance after the first was decoded worse (docs/speech.md, "Status").
    fn reset_cmn(&self) {
        // SAFETY: cmn is the decoder's; cmn_init has the feature's cepsize values.
        unsafe { cmn_live_set(self.cmn, self.cmn_init.as_ptr()) };
    }

    /// Frames of the best path so far after its last word (in silence or noise), `None`
    /// before any word.
    fn after_last_word(&self) -> Option<usize> {
        // SAFETY: ps is valid; the iterator is walked to its end, where pocketsphinx
        // frees it, and its strings are read before the next call.
        unsafe {
            let frames = ps_get_n_frames(self.ps).max(0);
            let mut base = None;
            let mut last_word_end = None;
            let mut seg = ps_seg_iter(self.ps);
            while !seg.is_null() {
                let (mut sf, mut ef) = (0, 0);
                ps_seg_frames(seg, &mut sf, &mut ef);
                let b = *base.get_or_insert(sf);
                let w = ps_seg_word(seg);
                if !w.is_null() {
                    let w = CStr::from_ptr(w).to_bytes();
                    if !w.is_empty() && !w.starts_with(b"<") && !w.starts_with(b"[") {
                        last_word_end = Some(ef - b);
                    }
                }
                seg = ps_seg_next(seg);
            }
            last_word_end.map(|e| (frames - 1 - e).max(0) as usize)
        }
    }

    fn hyp(&self) -> (Option<String>, i32) {
        let mut score = 0i32;
        // SAFETY: ps is valid; the returned string belongs to the decoder and is copied.
        let p = unsafe { ps_get_hyp(self.ps, &mut score) };
        if p.is_null() {
            return (None, score);
        }
        // SAFETY: non-null, NUL-terminated.
        let s = unsafe { CStr::from_ptr(p) }
            .to_string_lossy()
            .trim()
            .to_string();
        ((!s.is_empty()).then_some(s), score)
    }
}

pub use crate::events::{Decoded, Partial, Pause, WordTiming};
use crate::sentences::Completion;
use crate::SpeechGrammar;

struct Stream {
    rate: u32,
    samples: usize,
    /// Frame energies of the audio decoded so far (for the rejection's speech check).
    energies: Energies,
    partials: Vec<Partial>,
    /// The voice-activity detector heard speech, and then heard it stop: the utterance
    /// is over (as `pocketsphinx_continuous` ends it); later audio is not decoded.
    heard: bool,
    /// Samples fed when speech was first heard.
    heard_at: usize,
    ended: bool,
    /// A live stream (`begin_live`): audio of any length may come before the speech.
    live: bool,
    /// Frame energies dropped from the front while a live stream had heard no speech.
    dropped_frames: usize,
    /// A live utterance: the frame of `energies` the decoder's search began at (its
    /// first segment), known when the detector first hears speech.
    searched_from: Option<usize>,
    /// The last partial result as far as the grammar goes, and the frame (counted with
    /// the dropped ones) from which it has been the partial result.
    hyp: Completion,
    hyp_since: usize,
    /// Frames of silence at the end of the audio fed so far, and what the partial
    /// result was when they were counted (for [`Decoded::pauses`]).
    trailing: usize,
    trailing_hyp: Pause,
    trailing_after_speech: bool,
    pauses: Vec<Pause>,
}

/// Frame energies a live stream keeps before the voice-activity detector hears speech:
/// 0.6 s, what an utterance of a WAV file of the tests has there (its 0.4 s of padding
/// and the 0.2 s the detector takes to declare speech), so that the rejection's speech
/// check sees the frames of a live utterance as it sees a file's.
const LIVE_LEAD_FRAMES: usize = 60;

/// A live utterance also ends after this many frames (0.4 s) without speech by the
/// rejection's energy measure, once the detector has heard speech: pocketsphinx's
/// voice-activity detector waits at least its `-vad_postspeech` (0.5 s) and, on the
/// tests' noise floor, took 1.2–1.7 s after the last word — the whole of the latency an
/// operator waits for. A pause inside a command longer than this ends it there
/// (docs/speech.md, "Live audio").
pub const LIVE_END_FRAMES: usize = 40;

/// Frames without speech that end a live utterance whose partial result is a sentence
/// no word can follow ([`Completion::Complete`]) and has not changed since the silence
/// began: the words are there and the grammar allows nothing after them
/// (docs/speech.md, "Live audio", where the length was measured).
pub const LIVE_END_COMPLETE_FRAMES: usize = 16;

/// Frames without speech that end a live utterance whose settled partial result is a
/// sentence that is also the beginning of a longer one ([`Completion::Open`]): "move
/// block six" may still go on "to palette l ten" (docs/speech.md, "Live audio").
pub const LIVE_END_OPEN_FRAMES: usize = 40;

/// Frames a live utterance's partial result must have stayed the same before what it
/// is as a sentence chooses the wait: two or more of `--audio-stream`'s 20 ms pieces,
/// so that a last word the search is still revising does not end the utterance.
pub const LIVE_SETTLED_FRAMES: usize = 5;

/// Frames the grammar decoder's best path must have spent after its last word (in
/// silence) before a complete sentence's short wait counts: inside a command, at a
/// pause, the partial result is often a wrong complete sentence ("move block four that"
/// for "move block four to …") whose last word the path is still stretching over the
/// pause; at the end of a command the path has gone into silence (docs/speech.md,
/// "Live audio").
pub const LIVE_PATH_SILENCE_FRAMES: usize = 2;

/// Frames the grammar's path may have been in silence before the audio's silence began
/// (the model's 25 ms window against the energy's), for a complete sentence's short wait.
pub const LIVE_PATH_SILENCE_SLACK: usize = 2;

/// How long (frames without speech) a live utterance waits before it ends, by what its
/// partial result is ([`Recogniser::waits`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct LiveWaits {
    pub incomplete: usize,
    pub open: usize,
    pub complete: usize,
    /// Frames the partial result must have stayed the same for its wait to count
    /// ([`LIVE_SETTLED_FRAMES`]).
    pub settled: usize,
    /// Frames the grammar's best path must have spent in silence after its last word
    /// for [`LiveWaits::complete`] to count ([`LIVE_PATH_SILENCE_FRAMES`]).
    pub path_silence: usize,
}

impl LiveWaits {
    pub const DEFAULT: LiveWaits = LiveWaits {
        incomplete: LIVE_END_FRAMES,
        open: LIVE_END_OPEN_FRAMES,
        complete: LIVE_END_COMPLETE_FRAMES,
        settled: LIVE_SETTLED_FRAMES,
        path_silence: LIVE_PATH_SILENCE_FRAMES,
    };

    fn of(&self, hyp: Option<Completion>) -> usize {
        match hyp {
            Some(Completion::Complete) => self.complete,
            Some(Completion::Open) => self.open,
            Some(Completion::Incomplete) | None => self.incomplete,
        }
    }
}

/// Frames of a live stream's recent utterances its floor is taken from (30 s).
const LIVE_HISTORY_FRAMES: usize = 3000;

/// A live utterance is ended after this much audio (s) since the detector heard speech,
/// whatever it carries: noise the detector takes for speech (music, a machine running)
/// would otherwise grow one utterance, and the decoder's memory with it, without end.
pub const LIVE_MAX_S: f64 = 30.0;

/// The frames of noise floor after the last word in the utterances the rejection margin
/// was calibrated on (docs/speech.md, "Rejection"): espeak-ng's own 0.38 s of trailing
/// silence and the 0.4 s of padding. The margin is a sum over the utterance divided by
/// its frames, and on noise both decoders put silence and score alike, so a live
/// utterance ended sooner ([`LIVE_END_FRAMES`]) is divided as if it had as many: its
/// margin is then the one the same speech has in a file.
const CALIBRATION_TRAIL_FRAMES: usize = 78;

pub struct Recogniser {
    grammar: Decoder,
    phones: Decoder,
    stream: Option<Stream>,
    /// Frame energies (dB) of the last 30 s of live utterances: the stream's floor, so
    /// that an utterance that begins inside a loud sound (a tone, a machine) measures
    /// speech against the quiet before it, not against the sound.
    live_history: std::collections::VecDeque<f64>,
    /// How many N-best entries to read at the end of an utterance (0, the default:
    /// none; the A* search over the grammar's lattice costs tens of milliseconds of
    /// latency, docs/speech.md).
    pub nbest: usize,
    /// End the utterance where the voice-activity detector hears speech stop.
    pub endpoint: bool,
    /// Samples per chunk fed to the decoders (default 0.1 s).
    pub chunk: usize,
    /// [`DEFAULT_REJECT_MARGIN`] unless changed.
    pub reject_margin: f64,
    /// [`MAX_UNEXPLAINED_S`] unless changed.
    pub max_unexplained_s: f64,
    /// The grammar whose sentences end a live utterance early ([`Recogniser::waits`]);
    /// without it every live utterance waits [`LiveWaits::incomplete`].
    pub sentences: Option<SpeechGrammar>,
    /// [`LiveWaits::DEFAULT`] unless changed.
    pub waits: LiveWaits,
}

impl Recogniser {
    /// Loads the model twice (grammar and phone loop) and the grammar.
    pub fn new(paths: &ModelPaths, jsgf: &str) -> Result<Recogniser, RecogniserError> {
        Recogniser::with_words(paths, jsgf, &[])
    }

    /// [`Recogniser::new`] with a session dictionary: words the dictionary lacks and
    /// their pronunciations in the model's phones ([`SpeechGrammar::pronunciations`],
    /// from the letter-to-sound step), added to the grammar decoder before the grammar.
    pub fn with_words(
        paths: &ModelPaths,
        jsgf: &str,
        words: &[(String, Vec<String>)],
    ) -> Result<Recogniser, RecogniserError> {
        paths.check()?;
        let common =
            |extra: Vec<(&'static str, CString)>| -> Result<Vec<(&'static str, CString)>, RecogniserError> {
                let mut v = vec![
                    ("-hmm", path_str(&paths.hmm)?),
                    ("-dict", path_str(&paths.dict)?),
                    ("-logfn", cstr("/dev/null")?),
                ];
                v.extend(extra);
                Ok(v)
            };
        // A low word insertion penalty: grammars of commands are full of optional short
        // words (`[ "the" ]`, `[ "to" ]`) that the default (0.65) lets the decoder put
        // into pauses and noise.
        let grammar = Decoder::new(&common(vec![("-wip", cstr(GRAMMAR_WIP)?)])?)?;
        // Context-independent phones: the triphone loop costs several times real time.
        let phones = Decoder::new(&common(vec![
            ("-allphone", path_str(&paths.phone_lm)?),
            ("-allphone_ci", cstr("yes")?),
        ])?)?;
        for (word, phones) in words {
            let w = cstr(word)?;
            let p = cstr(&phones.join(" "))?;
            // SAFETY: a valid decoder and NUL-terminated strings, which pocketsphinx
            // copies. Without `update` the word only enters the dictionary, which the
            // grammar set next reads.
            if unsafe { ps_add_word(grammar.ps, w.as_ptr(), p.as_ptr(), 0) } < 0 {
                return Err(RecogniserError::Pocketsphinx(
                    "rejected a pronunciation of the session dictionary",
                ));
            }
        }
        let name = cstr("robotc")?;
        let text = cstr(jsgf)?;
        // SAFETY: valid decoder and NUL-terminated strings; pocketsphinx copies them.
        let rc = unsafe { ps_set_jsgf_string(grammar.ps, name.as_ptr(), text.as_ptr()) };
        if rc != 0 {
            return Err(RecogniserError::Pocketsphinx("rejected the JSGF grammar"));
        }
        // SAFETY: as above.
        if unsafe { ps_set_search(grammar.ps, name.as_ptr()) } != 0 {
            return Err(RecogniserError::Pocketsphinx(
                "could not select the grammar",
            ));
        }
        Ok(Recogniser {
            grammar,
            phones,
            stream: None,
            live_history: std::collections::VecDeque::new(),
            nbest: 0,
            endpoint: true,
            chunk: 1600,
            reject_margin: DEFAULT_REJECT_MARGIN,
            max_unexplained_s: MAX_UNEXPLAINED_S,
            sentences: None,
            waits: LiveWaits::DEFAULT,
        })
    }

    /// Starts an utterance: a stream of its own (the frame counter of word timings, the
    /// noise estimates and the cepstral mean start again).
    pub fn begin(&mut self, rate: u32) -> Result<(), RecogniserError> {
        self.start(rate, false)
    }

    /// Starts an utterance of a live stream: audio comes as it is recorded, with any
    /// amount of silence before the speech. Only the last 0.6 s of that silence is kept
    /// for the rejection's speech check, as a WAV file of the tests has it; the
    /// utterance ends where the voice-activity detector hears speech stop
    /// ([`Recogniser::ended`]).
    pub fn begin_live(&mut self, rate: u32) -> Result<(), RecogniserError> {
        self.start(rate, true)
    }

    /// The 10th percentile of the live stream's recent frame energies.
    fn live_floor(&self) -> Option<f64> {
        tenth_percentile(self.live_history.iter().copied().collect())
    }

    /// Whether an utterance is under way.
    pub fn in_utterance(&self) -> bool {
        self.stream.is_some()
    }

    /// Whether the voice-activity detector has heard the utterance's speech end (with
    /// [`Recogniser::endpoint`]): later audio is not decoded; [`Recogniser::end`] it.
    pub fn ended(&self) -> bool {
        self.stream.as_ref().is_some_and(|s| s.ended)
    }

    /// Whether the voice-activity detector has heard speech in the utterance.
    pub fn heard(&self) -> bool {
        self.stream.as_ref().is_some_and(|s| s.heard)
    }

    fn start(&mut self, rate: u32, live: bool) -> Result<(), RecogniserError> {
        self.grammar.reset_cmn();
        self.phones.reset_cmn();
        // SAFETY: valid decoders.
        unsafe {
            if ps_start_stream(self.grammar.ps) < 0
                || ps_start_stream(self.phones.ps) < 0
                || ps_start_utt(self.grammar.ps) < 0
                || ps_start_utt(self.phones.ps) < 0
            {
                return Err(RecogniserError::Pocketsphinx(
                    "could not start an utterance",
                ));
            }
        }
        self.stream = Some(Stream {
            rate,
            samples: 0,
            energies: Energies {
                stream_floor: if live { self.live_floor() } else { None },
                ..Energies::new(rate)
            },
            partials: Vec::new(),
            heard: false,
            heard_at: 0,
            ended: false,
            live,
            dropped_frames: 0,
            searched_from: None,
            hyp: Completion::Incomplete,
            hyp_since: 0,
            trailing: 0,
            trailing_hyp: Pause {
                frames: 0,
                sentence: Completion::Incomplete,
                hyp_age: 0,
                after_word: None,
            },
            trailing_after_speech: false,
            pauses: Vec::new(),
        });
        Ok(())
    }

    /// Feeds audio of the utterance; returns the partial result when it changed.
    pub fn feed(&mut self, chunk: &[i16]) -> Result<Option<Partial>, RecogniserError> {
        let Some(st) = &mut self.stream else {
            return Err(RecogniserError::NoUtterance);
        };
        let (g, ph) = (self.grammar.ps, self.phones.ps);
        st.samples += chunk.len();
        if st.ended {
            return Ok(None);
        }
        st.energies.feed(chunk);
        // SAFETY: chunk is a valid slice of i16 of the given length.
        unsafe {
            if ps_process_raw(g, chunk.as_ptr(), chunk.len(), 0, 0) < 0
                || ps_process_raw(ph, chunk.as_ptr(), chunk.len(), 0, 0) < 0
            {
                return Err(RecogniserError::Pocketsphinx("failed on the audio"));
            }
            let speech = ps_get_in_speech(g) != 0;
            if st.live && !st.heard {
                let excess = st.energies.db.len().saturating_sub(LIVE_LEAD_FRAMES);
                st.energies.db.drain(..excess);
                st.dropped_frames += excess;
            }
            if speech {
                if !st.heard {
                    st.heard_at = st.samples;
                    if st.live {
                        let searched = ps_get_n_frames(g).max(0) as usize;
                        st.searched_from = Some(st.energies.db.len().saturating_sub(searched));
                    }
                }
                st.heard = true;
            } else if st.heard && self.endpoint {
                st.ended = true;
            }
        }
        let t = st.samples as f64 / st.rate as f64;
        let frames = st.dropped_frames + st.energies.db.len();
        let mut partial = None;
        if let (Some(text), _) = self.grammar.hyp() {
            if st.partials.last().is_none_or(|p| p.text != text) {
                st.hyp = match &self.sentences {
                    Some(sg) => {
                        let ws: Vec<&str> = text.split_whitespace().collect();
                        crate::sentences::completion(sg, &ws)
                    }
                    None => Completion::Incomplete,
                };
                st.hyp_since = frames;
                let p = Partial { t, text };
                st.partials.push(p.clone());
                partial = Some(p);
            }
        }
        if st.live && st.heard && self.endpoint {
            let too_long = (st.samples - st.heard_at) as f64 > LIVE_MAX_S * f64::from(st.rate);
            // What the partial result is, once it has stayed the same for the last
            // pieces: a sentence's words must have settled before its wait counts.
            let settled = (frames - st.hyp_since >= self.waits.settled).then_some(st.hyp);
            let trailing = st.energies.trailing_silence();
            let after_word = if trailing > 0 {
                self.grammar.after_last_word()
            } else {
                Some(0)
            };
            let wait = match settled {
                // The path has gone into silence after the sentence, and no earlier
                // than the audio did (speech the path puts into silence is the rest of
                // a longer sentence, as the rejection's unexplained speech).
                Some(Completion::Complete)
                    if after_word.is_some_and(|a| {
                        a >= self.waits.path_silence && a <= trailing + LIVE_PATH_SILENCE_SLACK
                    }) =>
                {
                    self.waits.complete
                }
                Some(Completion::Complete) => self.waits.incomplete,
                s => self.waits.of(s),
            };
            // A pause that speech came before and after (the silence before the first
            // speech is none).
            if trailing < st.trailing && st.trailing > 0 && st.trailing_after_speech {
                st.pauses.push(st.trailing_hyp);
            }
            st.trailing = trailing;
            st.trailing_after_speech = trailing < st.energies.db.len();
            st.trailing_hyp = Pause {
                frames: trailing,
                sentence: st.hyp,
                hyp_age: frames - st.hyp_since,
                after_word,
            };
            let in_silence = trailing >= wait && trailing < st.energies.db.len();
            if too_long || in_silence {
                st.ended = true;
            }
        }
        Ok(partial)
    }

    /// Ends the utterance: the final hypothesis (or its rejection), word timings and the
    /// distinct N-best strings.
    pub fn end(&mut self) -> Result<Decoded, RecogniserError> {
        let Some(st) = self.stream.take() else {
            return Err(RecogniserError::NoUtterance);
        };
        if st.live {
            self.live_history.extend(st.energies.db.iter().copied());
            let excess = self.live_history.len().saturating_sub(LIVE_HISTORY_FRAMES);
            self.live_history.drain(..excess);
        }
        let (g, ph) = (self.grammar.ps, self.phones.ps);
        // SAFETY: valid decoders with an utterance started.
        unsafe {
            ps_end_utt(g);
            ps_end_utt(ph);
        }
        let (best, _) = self.grammar.hyp();
        // SAFETY: valid decoder.
        let frames = unsafe { ps_get_n_frames(g) }.max(1);
        let mut words = Vec::new();
        let mut nbest = Vec::new();
        // The rejection measures: the grammar path's acoustic score against the phone
        // loop's, and the speech frames it leaves to silence and noise.
        let mut margin = 0.0;
        let mut unexplained = 0usize;
        if best.is_some() {
            // SAFETY: each iterator is walked to its end (where pocketsphinx frees it) or
            // freed explicitly; strings are copied before the next call.
            unsafe {
                let mut raw: Vec<(String, i32, i32)> = Vec::new();
                // Silence and noise segments of the grammar path.
                let mut fillers: Vec<(i32, i32)> = Vec::new();
                // Debian's decoder numbers segment frames from the decoder's first
                // utterance: the first segment (silence included) starts this one.
                let mut first_frame: Option<i32> = None;
                let mut last_frame = 0;
                let mut g_ascr = 0i64;
                let mut seg = ps_seg_iter(g);
                while !seg.is_null() {
                    let w = ps_seg_word(seg);
                    let (mut sf, mut ef) = (0, 0);
                    ps_seg_frames(seg, &mut sf, &mut ef);
                    let (mut ascr, mut lscr, mut lback) = (0, 0, 0);
                    ps_seg_prob(seg, &mut ascr, &mut lscr, &mut lback);
                    g_ascr += i64::from(ascr);
                    first_frame.get_or_insert(sf);
                    last_frame = last_frame.max(ef);
                    if !w.is_null() {
                        let mut w = CStr::from_ptr(w).to_string_lossy().to_string();
                        // Pronunciation variants are `to(3)`: the word is `to`.
                        if let Some(i) = w.find('(').filter(|&i| i > 0 && w.ends_with(')')) {
                            w.truncate(i);
                        }
                        if w.starts_with(['<', '[']) {
                            fillers.push((sf, ef));
                        } else if !w.is_empty() && !w.starts_with('(') {
                            raw.push((w, sf, ef));
                        }
                    }
                    seg = ps_seg_next(seg);
                }
                let base = first_frame.unwrap_or(0);
                let mut p_ascr = 0i64;
                let mut seg = ps_seg_iter(ph);
                while !seg.is_null() {
                    let (mut ascr, mut lscr, mut lback) = (0, 0, 0);
                    ps_seg_prob(seg, &mut ascr, &mut lscr, &mut lback);
                    p_ascr += i64::from(ascr);
                    seg = ps_seg_next(seg);
                }
                let mut span = (last_frame - base + 1).max(1);
                if st.live {
                    let trail = st.energies.trailing_silence();
                    span += CALIBRATION_TRAIL_FRAMES.saturating_sub(trail) as i32;
                }
                margin = (g_ascr - p_ascr) as f64 / f64::from(span);
                let speech = st.energies.speech();
                // A file's frames are counted from its start (the thresholds were chosen
                // so); a live utterance's from where the search began, which its silence
                // before the speech, of any length, would otherwise shift.
                let shift = st.searched_from.unwrap_or(0) as i32;
                for (sf, ef) in fillers {
                    unexplained += (sf - base + shift..=ef - base + shift)
                        .filter(|&t| t >= 0 && speech.get(t as usize) == Some(&true))
                        .count();
                }
                for (w, sf, ef) in raw {
                    words.push(WordTiming {
                        word: w,
                        start: (sf - base) as f64 / FRAME_RATE,
                        end: (ef + 1 - base) as f64 / FRAME_RATE,
                    });
                }
                if self.nbest > 0 {
                    let mut nb = ps_nbest(g);
                    let mut k = 0;
                    while !nb.is_null() && k < self.nbest {
                        let mut sc = 0;
                        let h = ps_nbest_hyp(nb, &mut sc);
                        if !h.is_null() {
                            let s = CStr::from_ptr(h).to_string_lossy().trim().to_string();
                            if !s.is_empty() && !nbest.contains(&s) {
                                nbest.push(s);
                            }
                        }
                        k += 1;
                        nb = ps_nbest_next(nb);
                    }
                    if !nb.is_null() {
                        ps_nbest_free(nb);
                    }
                }
            }
        }
        let unexplained_s = unexplained as f64 / FRAME_RATE;
        let variation_db = st.energies.variation_db();
        let accepted = best.is_some()
            && margin >= -self.reject_margin
            && unexplained_s <= self.max_unexplained_s
            && variation_db.is_some_and(|v| v >= MIN_VARIATION_DB);
        Ok(Decoded {
            partials: st.partials,
            text: if accepted { best.clone() } else { None },
            best,
            words,
            nbest,
            margin_per_frame: margin,
            unexplained_s,
            frames,
            end_pause: (st.live && st.trailing > 0).then_some(st.trailing_hyp),
            pauses: st.pauses,
            trailing_s: st.energies.trailing_silence() as f64 / FRAME_RATE,
            audio_s: st.samples as f64 / st.rate as f64,
            lead_s: st.dropped_frames as f64 / FRAME_RATE,
            variation_db,
        })
    }

    /// Decodes one utterance in chunks of [`Recogniser::chunk`] samples.
    pub fn decode(&mut self, samples: &[i16], rate: u32) -> Result<Decoded, RecogniserError> {
        self.begin(rate)?;
        for chunk in samples.chunks(self.chunk.max(160)) {
            if let Err(e) = self.feed(chunk) {
                let _ = self.end();
                return Err(e);
            }
        }
        self.end()
    }
}

#[cfg(test)]
mod tests {
    use super::Energies;

    /// The floor's percentile without a sort is the sort's `len / 10`-th value, bit for
    /// bit, at every length (ties and negative energies included).
    #[test]
    fn the_tenth_percentile_is_the_sorted_value() {
        assert_eq!(super::tenth_percentile(Vec::new()), None);
        let mut x: u64 = 1;
        for n in 1..300 {
            let v: Vec<f64> = (0..n)
                .map(|_| {
                    x = x
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((x >> 40) % 97) as f64 - 60.0
                })
                .collect();
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            let want = sorted[sorted.len() / 10];
            assert_eq!(
                super::tenth_percentile(v).map(f64::to_bits),
                Some(want.to_bits())
            );
        }
    }

    /// A quiet floor, half a second of a loud tone, the floor again: the tone's frames
    /// are speech, the floor's are not, whichever chunk sizes the audio comes in.
    #[test]
    fn speech_frames_are_the_loud_ones_against_the_utterance_floor() {
        let rate = 16_000;
        let mut audio: Vec<i16> = Vec::new();
        let floor = |i: usize| ((i * 7919 % 201) as i16) - 100;
        audio.extend((0..8000).map(floor));
        audio.extend((0..8000).map(|i| {
            (8000.0 * (i as f64 * 2.0 * std::f64::consts::PI * 440.0 / 16000.0).sin()) as i16
        }));
        audio.extend((0..8000).map(floor));
        for chunk in [160, 1600, 1234] {
            let mut e = Energies::new(rate);
            for c in audio.chunks(chunk) {
                e.feed(c);
            }
            let sp = e.speech();
            // (24 000 - 400) / 160 + 1 frames of 25 ms every 10 ms.
            assert_eq!(sp.len(), 148, "chunk {chunk}");
            let speech: Vec<usize> = (0..sp.len()).filter(|&t| sp[t]).collect();
            // Frames wholly inside the tone are speech; those wholly in the floor not.
            assert!((50..98).all(|t| sp[t]), "chunk {chunk}: {speech:?}");
            assert!(
                speech.iter().all(|&t| (48..=100).contains(&t)),
                "chunk {chunk}: {speech:?}"
            );
        }
        assert!(Energies::new(rate).speech().is_empty());
    }
}
