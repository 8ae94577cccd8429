//! A strict RIFF/WAVE reader for what the recogniser takes: 16 kHz, mono, 16-bit PCM.
//! Anything else is an error with a reason, never a panic.

/// What is wrong with an audio file.
#[derive(Debug, Clone, PartialEq)]
pub enum WavError {
    /// Not a RIFF WAVE file, or cut short (E1006).
    Malformed(String),
    /// A WAVE file in a format the recogniser does not take (E1007).
    Unsupported(String),
}

impl std::fmt::Display for WavError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WavError::Malformed(s) | WavError::Unsupported(s) => f.write_str(s),
        }
    }
}

pub const RATE: u32 = 16_000;

#[derive(Debug, Clone, PartialEq)]
pub struct Audio {
    pub samples: Vec<i16>,
    pub rate: u32,
}

impl Audio {
    pub fn seconds(&self) -> f64 {
        self.samples.len() as f64 / self.rate as f64
    }
}

fn u16le(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

fn u32le(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

/// Parses a WAVE file: `RIFF`/`WAVE`, a `fmt ` chunk (PCM or WAVE_FORMAT_EXTENSIBLE with
/// the PCM sub-format), then `data`. Other chunks (`LIST`, `fact`) are skipped.
pub fn parse(bytes: &[u8]) -> Result<Audio, WavError> {
    let bad = |s: &str| Err(WavError::Malformed(s.to_string()));
    if bytes.len() < 12 {
        return bad("the file is too short to be a WAV file (fewer than 12 bytes)");
    }
    if &bytes[0..4] != b"RIFF" || &bytes[8..12] != b"WAVE" {
        return bad("not a RIFF WAVE file (it does not start with `RIFF....WAVE`)");
    }
    let mut at = 12;
    let mut fmt: Option<(u16, u16, u32, u16)> = None;
    loop {
        let (Some(id), Some(len)) = (bytes.get(at..at + 4), u32le(bytes, at + 4)) else {
            return bad("the file ends before its `data` chunk (truncated)");
        };
        let len = len as usize;
        let body = at + 8;
        match id {
            b"fmt " => {
                if len < 16 || bytes.len() < body + 16 {
                    return bad("the `fmt ` chunk is cut short (truncated)");
                }
                let mut tag = u16le(bytes, body).unwrap_or(0);
                let channels = u16le(bytes, body + 2).unwrap_or(0);
                let rate = u32le(bytes, body + 4).unwrap_or(0);
                let bits = u16le(bytes, body + 14).unwrap_or(0);
                if tag == 0xFFFE {
                    // WAVE_FORMAT_EXTENSIBLE: the sub-format GUID starts with the tag.
                    match u16le(bytes, body + 24) {
                        Some(t) if len >= 40 => tag = t,
                        _ => return bad("the extensible `fmt ` chunk is cut short (truncated)"),
                    }
                }
                fmt = Some((tag, channels, rate, bits));
            }
            b"data" => {
                let Some((tag, channels, rate, bits)) = fmt else {
                    return bad("the `data` chunk comes before any `fmt ` chunk");
                };
                let unsupported = |what: String| {
                    Err(WavError::Unsupported(format!(
                        "{what}; the recogniser takes 16 kHz mono 16-bit PCM (convert with `sox IN.wav -r 16000 -c 1 -b 16 OUT.wav`)"
                    )))
                };
                if tag != 1 {
                    return unsupported(format!("the audio is not PCM (format tag {tag})"));
                }
                if channels != 1 {
                    return unsupported(format!("the audio has {channels} channels"));
                }
                if rate != RATE {
                    return unsupported(format!("the sample rate is {rate} Hz"));
                }
                if bits != 16 {
                    return unsupported(format!("the samples have {bits} bits"));
                }
                let avail = bytes.len().saturating_sub(body);
                if len > avail {
                    return bad(&format!(
                        "the `data` chunk declares {len} bytes but the file has {avail} (truncated)"
                    ));
                }
                if !len.is_multiple_of(2) {
                    return bad("the `data` chunk has an odd number of bytes for 16-bit samples");
                }
                let samples = bytes[body..body + len]
                    .chunks_exact(2)
                    .map(|c| i16::from_le_bytes([c[0], c[1]]))
                    .collect();
                return Ok(Audio { samples, rate });
            }
            _ => {}
        }
        // Chunks are padded to an even length.
        let next = body.checked_add(len).and_then(|x| x.checked_add(len & 1));
        match next {
            Some(n) if n <= bytes.len() => at = n,
            _ => return bad("a chunk runs past the end of the file (truncated)"),
        }
    }
}

/// Reads and parses a WAV file.
pub fn read(path: &std::path::Path) -> Result<Audio, WavError> {
    let bytes = std::fs::read(path)
        .map_err(|e| WavError::Malformed(format!("cannot read `{}`: {e}", path.display())))?;
    parse(&bytes)
}

/// A WAV file's bytes (16-bit PCM, mono) — for tests and tools.
pub fn encode(samples: &[i16], rate: u32) -> Vec<u8> {
    let data_len = (samples.len() * 2) as u32;
    let mut b = Vec::with_capacity(44 + samples.len() * 2);
    b.extend_from_slice(b"RIFF");
    b.extend_from_slice(&(36 + data_len).to_le_bytes());
    b.extend_from_slice(b"WAVEfmt ");
    b.extend_from_slice(&16u32.to_le_bytes());
    b.extend_from_slice(&1u16.to_le_bytes());
    b.extend_from_slice(&1u16.to_le_bytes());
    b.extend_from_slice(&rate.to_le_bytes());
    b.extend_from_slice(&(rate * 2).to_le_bytes());
    b.extend_from_slice(&2u16.to_le_bytes());
    b.extend_from_slice(&16u16.to_le_bytes());
    b.extend_from_slice(b"data");
    b.extend_from_slice(&data_len.to_le_bytes());
    for s in samples {
        b.extend_from_slice(&s.to_le_bytes());
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_every_malformation() {
        let good = encode(&[1, -2, 3], RATE);
        assert_eq!(parse(&good).unwrap().samples, vec![1, -2, 3]);
        // Not RIFF, too short, truncated at every length.
        assert!(matches!(
            parse(b"hello world!!"),
            Err(WavError::Malformed(_))
        ));
        for n in 0..good.len() - 1 {
            assert!(
                matches!(parse(&good[..n]), Err(WavError::Malformed(_))),
                "cut at {n}"
            );
        }
        // Wrong rate, stereo, 8-bit, float.
        let mut r = good.clone();
        r[24..28].copy_from_slice(&44_100u32.to_le_bytes());
        assert!(matches!(parse(&r), Err(WavError::Unsupported(m)) if m.contains("44100")));
        let mut st = good.clone();
        st[22..24].copy_from_slice(&2u16.to_le_bytes());
        assert!(matches!(parse(&st), Err(WavError::Unsupported(m)) if m.contains("2 channels")));
        let mut b8 = good.clone();
        b8[34..36].copy_from_slice(&8u16.to_le_bytes());
        assert!(matches!(parse(&b8), Err(WavError::Unsupported(_))));
        let mut fl = good.clone();
        fl[20..22].copy_from_slice(&3u16.to_le_bytes());
        assert!(matches!(parse(&fl), Err(WavError::Unsupported(_))));
        // A huge declared chunk length does not overflow.
        let mut huge = good.clone();
        huge[16..20].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse(&huge).is_err());
    }
}
