//! Synthetic speech for the speech tests and the speech benchmark (one recipe, so the
//! benchmark decodes the same kind of audio the tests check). Included by both with
//! `#[path]`; panics with the install hint when espeak-ng or sox is missing. Each includer
//! uses a part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

const SYNTH: &str = "apt-get install espeak-ng sox";

fn tool(cmd: &str, args: &[&str]) -> std::process::Output {
    match Command::new(cmd).args(args).output() {
        Ok(o) => o,
        Err(e) => panic!("`{cmd}` cannot run ({e}): {SYNTH}"),
    }
}

/// The faint noise floor of the speech tests: white noise at 2 % of full scale.
pub const FAINT_FLOOR: f64 = 0.02;
/// A louder floor (5 % of full scale, 8 dB above the faint one) for the side-by-side
/// comparison with `pocketsphinx_continuous` (tests/speech/versus.rs).
pub const LOUD_FLOOR: f64 = 0.05;

/// espeak-ng at `speed` words per minute (20 ms between words), as 16 kHz mono 16-bit,
/// with a faint noise floor ([`FAINT_FLOOR`]) under the speech and as 0.4 s of padding on
/// both sides. Plain silence does worse: the model's cepstral mean and noise estimates
/// need some signal.
pub fn synthesise(dir: &Path, name: &str, text: &str, voice: &str, speed: u32) -> PathBuf {
    synthesise_on(dir, name, text, voice, speed, FAINT_FLOOR)
}

/// [`synthesise`] with white noise at `floor` of full scale instead of the faint floor.
pub fn synthesise_on(
    dir: &Path,
    name: &str,
    text: &str,
    voice: &str,
    speed: u32,
    floor: f64,
) -> PathBuf {
    let p = |s: &str| dir.join(format!("{name}.{s}.wav")).display().to_string();
    let (raw, speech, floor_wav, mixed, pad) =
        (p("raw"), p("16k"), p("floor"), p("mixed"), p("pad"));
    let out = dir.join(format!("{name}.wav"));
    // `-R`: sox's repeatable mode seeds its noise generator and dither with a fixed
    // value, so the same sentence gives the same audio on every run (and the recogniser,
    // being deterministic, the same words): without it the noise floor differs per run
    // and a marginal utterance passes or fails by chance.
    let sox = |args: &[&str]| {
        let args: Vec<&str> = std::iter::once("-R").chain(args.iter().copied()).collect();
        let args = args.as_slice();
        let o = tool("sox", args);
        assert!(
            o.status.success(),
            "sox {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let s = speed.to_string();
    let o = tool(
        "espeak-ng",
        &["-v", voice, "-s", &s, "-g", "2", "-w", &raw, text],
    );
    assert!(
        o.status.success(),
        "espeak-ng: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    sox(&[&raw, "-r", "16000", "-c", "1", "-b", "16", &speech]);
    let secs = robotc_speech::wav::read(Path::new(&speech))
        .unwrap()
        .seconds();
    let secs = format!("{secs:.3}");
    let vol = format!("{floor}");
    let noise = |path: &str, len: &str| {
        sox(&[
            "-n",
            "-r",
            "16000",
            "-c",
            "1",
            "-b",
            "16",
            path,
            "synth",
            len,
            "whitenoise",
            "vol",
            &vol,
        ])
    };
    noise(&floor_wav, &secs);
    sox(&["-m", &speech, &floor_wav, &mixed]);
    noise(&pad, "0.4");
    sox(&[&pad, &mixed, &pad, out.to_str().unwrap()]);
    // Only the result is kept (the disk is small; a test set is hundreds of files).
    for f in [&raw, &speech, &floor_wav, &mixed, &pad] {
        let _ = std::fs::remove_file(f);
    }
    out
}

/// Where the speech of synthesised 16 kHz samples ends: the end of the last 10 ms frame
/// 12 dB or more above the quietest tenth of the frames (the recogniser's own measure of
/// speech); the first frame's end when none is.
pub fn speech_end(samples: &[i16]) -> usize {
    let db: Vec<f64> = samples
        .chunks(160)
        .map(|f| {
            let e: f64 = f.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
            10.0 * (e / f.len() as f64 + 1.0).log10()
        })
        .collect();
    let mut sorted = db.clone();
    sorted.sort_by(f64::total_cmp);
    let floor = sorted[sorted.len() / 10];
    let last = db.iter().rposition(|&e| e > floor + 12.0).unwrap_or(0);
    ((last + 1) * 160).min(samples.len())
}

/// The noise floor of the synthesised speech (white noise at 2 % of full scale), from a
/// repeatable generator, so every run streams the same.
pub fn noise_floor(n: usize, seed: &mut u64) -> Vec<i16> {
    (0..n)
        .map(|_| {
            *seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = ((*seed >> 33) as f64) / f64::from(1u32 << 31);
            ((u * 2.0 - 1.0) * 0.02 * 32767.0) as i16
        })
        .collect()
}
