//! Numbers and user text as RAPID prints them.
//!
//! RAPID's `num` is a 32-bit float, so every value is printed with a fixed number of
//! decimals chosen per quantity (well inside the 0.01 mm / 0.001° the read-back test
//! demands, and no finer than the controller can store), with trailing zeros trimmed and
//! never as `-0`. User text only ever reaches comments, never string literals: a comment
//! ends at the end of its line, so everything but printable ASCII is replaced.

/// Decimals for lengths in millimetres.
pub const MM: usize = 3;
/// Decimals for angles in degrees.
pub const DEG: usize = 4;
/// Decimals for quaternion components.
pub const QUAT: usize = 6;
/// Decimals for masses in kilograms.
pub const KG: usize = 4;
/// Decimals for times in seconds.
pub const SECONDS: usize = 3;
/// Decimals for moments of inertia in kg·m² (a 60 g, 40 mm block has 1.6e-5).
pub const KGM2: usize = 8;
/// Decimals for accelerations in m/s² (`PathAccLim`), 1 mm/s².
pub const ACCEL: usize = 3;

/// `v` rounded to `decimals`, trailing zeros trimmed, `-0` printed as `0`.
pub fn num(v: f64, decimals: usize) -> String {
    let mut s = String::with_capacity(16);
    push_num(&mut s, v, decimals);
    s
}

/// [`num`] appended to `out` (no string of its own: a program prints tens of thousands).
pub fn push_num(out: &mut String, v: f64, decimals: usize) {
    use std::fmt::Write;
    let start = out.len();
    // Writing to a `String` cannot fail.
    let _ = write!(out, "{v:.decimals$}");
    if out[start..].contains('.') {
        let kept = out.trim_end_matches('0').trim_end_matches('.').len();
        out.truncate(kept);
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

/// A list of numbers as a RAPID array aggregate: `[a,b,c]`.
pub fn list(values: &[f64], decimals: usize) -> String {
    let mut s = String::with_capacity(2 + 12 * values.len());
    s.push('[');
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        push_num(&mut s, *v, decimals);
    }
    s.push(']');
    s
}

/// The longest piece of user text put into one comment, in characters.
const MAX_COMMENT_TEXT: usize = 120;

/// User text made safe for a `!` comment: printable ASCII only (CR, LF, tabs, other
/// control characters and non-ASCII become `?`), at most [`MAX_COMMENT_TEXT`] characters.
pub fn comment_text(s: &str) -> String {
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i == MAX_COMMENT_TEXT {
            out.push_str("...");
            break;
        }
        out.push(if (' '..='~').contains(&c) { c } else { '?' });
    }
    out.trim_end().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_fixed_trimmed_and_never_negative_zero() {
        assert_eq!(num(470.0, MM), "470");
        assert_eq!(num(-60.00004, MM), "-60");
        assert_eq!(num(-0.0000001, QUAT), "0");
        assert_eq!(num(-0.0, MM), "0");
        assert_eq!(num(std::f64::consts::FRAC_1_SQRT_2, QUAT), "0.707107");
        assert_eq!(num(2.0 / 3.0, QUAT), "0.666667");
        assert_eq!(num(12.5, MM), "12.5");
        assert_eq!(num(1e-9, DEG), "0");
        assert_eq!(list(&[1.0, 0.0, -0.0, 0.5], QUAT), "[1,0,0,0.5]");
        assert_eq!(list(&[-0.0, 100.0, -12.34000], MM), "[0,100,-12.34]");
        assert_eq!(list(&[], MM), "[]");
        let mut s = "x=".to_string();
        push_num(&mut s, -0.00001, MM);
        push_num(&mut s, 10.0, MM);
        push_num(&mut s, -1.5, MM);
        assert_eq!(s, "x=010-1.5");
    }

    #[test]
    fn comment_text_cannot_leave_its_line() {
        assert_eq!(comment_text("a\nMODULE x\r\n"), "a?MODULE x??");
        assert_eq!(comment_text("tab\there \u{7f} é"), "tab?here ? ?");
        assert_eq!(comment_text("ok ! %%% \"q\""), "ok ! %%% \"q\"");
        let long = "x".repeat(200);
        assert_eq!(comment_text(&long).len(), MAX_COMMENT_TEXT + 3);
    }
}
