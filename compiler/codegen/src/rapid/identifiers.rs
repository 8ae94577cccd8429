//! RAPID identifiers: valid, unique and never a reserved word, by construction.
//!
//! An identifier starts with a letter, has only `[A-Za-z0-9_]`, at most 32 characters, and
//! is not a reserved word. RAPID names are case-insensitive, so uniqueness is decided on the
//! lower-cased name. Names derived from user text are sanitised; a clash (with a reserved
//! word, an earlier name, or a predefined name the module uses) gets a numbered suffix
//! `_2`, `_3`, … that is kept within 32 characters by truncating the stem.

use std::collections::HashSet;

/// Longest RAPID identifier.
pub const MAX_LEN: usize = 32;

/// The reserved words of RAPID (the RAPID kernel reference manual's list, plus `TASK`,
/// which prefixes task-persistent data).
pub const RESERVED: &[&str] = &[
    "ALIAS",
    "AND",
    "BACKWARD",
    "CASE",
    "CONNECT",
    "CONST",
    "DEFAULT",
    "DIV",
    "DO",
    "ELSE",
    "ELSEIF",
    "ENDFOR",
    "ENDFUNC",
    "ENDIF",
    "ENDMODULE",
    "ENDPROC",
    "ENDRECORD",
    "ENDTEST",
    "ENDTRAP",
    "ENDWHILE",
    "ERROR",
    "EXIT",
    "FALSE",
    "FOR",
    "FROM",
    "FUNC",
    "GOTO",
    "IF",
    "INOUT",
    "LOCAL",
    "MOD",
    "MODULE",
    "NOSTEPIN",
    "NOT",
    "NOVIEW",
    "OR",
    "PERS",
    "PROC",
    "RAISE",
    "READONLY",
    "RECORD",
    "RETRY",
    "RETURN",
    "STEP",
    "SYSMODULE",
    "TASK",
    "TEST",
    "THEN",
    "TO",
    "TRAP",
    "TRUE",
    "TRYNEXT",
    "UNDO",
    "VAR",
    "VIEWONLY",
    "WHILE",
    "WITH",
    "XOR",
];

/// Predefined names, instructions and types the generated module refers to: no generated
/// name may shadow them.
const PREDEFINED: &[&str] = &[
    "main",
    "tool0",
    "wobj0",
    "load0",
    "fine",
    "z5",
    "v100",
    "v500",
    "MoveJ",
    "MoveL",
    "MoveAbsJ",
    "SetDO",
    "WaitDI",
    "WaitTime",
    "GripLoad",
    "num",
    "bool",
    "string",
    "robtarget",
    "jointtarget",
    "tooldata",
    "wobjdata",
    "loaddata",
    "speeddata",
    "zonedata",
    "confdata",
];

pub fn is_reserved(s: &str) -> bool {
    RESERVED.iter().any(|r| r.eq_ignore_ascii_case(s))
}

/// Whether `s` is a RAPID identifier as it stands.
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && s.len() <= MAX_LEN
        && !is_reserved(s)
}

/// User text reduced to identifier characters (every other character becomes `_`), cut
/// to `max` characters. May be empty and may start with a digit: it is a stem, not a name.
pub fn stem(s: &str, max: usize) -> String {
    let out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(max)
        .collect();
    if out.is_empty() {
        "x".to_string()
    } else {
        out
    }
}

/// The names handed out so far in one module.
pub struct Names {
    used: HashSet<String>,
    /// Whether the names are whole identifiers (reserved words refused) or stems that are
    /// only ever used inside composed names.
    whole: bool,
}

impl Names {
    pub fn new() -> Names {
        Names {
            used: PREDEFINED.iter().map(|s| s.to_ascii_lowercase()).collect(),
            whole: true,
        }
    }

    /// An allocator of stems: unique among themselves, used only inside composed names
    /// (`task_<stem>`), so a reserved word is a fine stem.
    pub fn stems() -> Names {
        Names {
            used: HashSet::new(),
            whole: false,
        }
    }

    /// A fresh identifier as close to `wanted` as the rules allow.
    pub fn fresh(&mut self, wanted: &str) -> String {
        let mut base = stem(wanted, MAX_LEN);
        if self.whole && !base.starts_with(|c: char| c.is_ascii_alphabetic()) {
            base = format!("r_{base}");
            base.truncate(MAX_LEN);
        }
        let mut n = 1usize;
        loop {
            let candidate = if n == 1 {
                base.clone()
            } else {
                let suffix = format!("_{n}");
                let mut s = base.clone();
                s.truncate(MAX_LEN - suffix.len());
                s + &suffix
            };
            let key = candidate.to_ascii_lowercase();
            let refused = self.whole && is_reserved(&candidate);
            if !refused && !self.used.contains(&key) {
                self.used.insert(key);
                debug_assert!(!self.whole || is_identifier(&candidate));
                return candidate;
            }
            n += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_valid_unique_and_case_insensitive() {
        let mut n = Names::new();
        assert_eq!(n.fresh("MODULE"), "MODULE_2");
        assert_eq!(n.fresh("module"), "module_3");
        assert_eq!(n.fresh("main"), "main_2");
        assert_eq!(n.fresh("9lives"), "r_9lives");
        assert_eq!(n.fresh("a b\"c\n"), "a_b_c_");
        assert_eq!(n.fresh(""), "x");
        let long = "a".repeat(40);
        let first = n.fresh(&long);
        let second = n.fresh(&format!("{long}b"));
        assert_eq!(first, "a".repeat(32));
        assert_eq!(second, format!("{}_2", "a".repeat(30)));
        for s in [first, second] {
            assert!(is_identifier(&s), "{s}");
        }
    }

    #[test]
    fn stems_are_unique_but_may_be_reserved_words() {
        let mut s = Names::stems();
        assert_eq!(s.fresh("PROC"), "PROC");
        assert_eq!(s.fresh("proc"), "proc_2");
        assert_eq!(s.fresh("main"), "main");
    }

    #[test]
    fn reserved_words_are_recognised_in_any_case() {
        assert!(is_reserved("endproc"));
        assert!(is_reserved("True"));
        assert!(!is_identifier("ENDMODULE"));
        assert!(is_identifier("doGripperClose"));
        assert!(!is_identifier("rq close"));
    }
}
