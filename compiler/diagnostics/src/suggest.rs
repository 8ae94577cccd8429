//! "Did you mean": the one rule by which robotc suggests a name for a misspelt one — names
//! of objects, kinds, skills, tasks, fields, stdlib modules, grammar rules, units, robot and
//! tool models all go through [`did_you_mean`].
//!
//! A candidate is plausible when, compared without regard to case, it contains the word
//! (of at least 3 characters), is at most one edit away, at most two edits for a word
//! longer than 2 characters, or has a Jaro–Winkler similarity of at least 0.82. Among the
//! plausible candidates the first by this order wins (the tie-break):
//! 1. one that contains the word (`irb140` → `abb_irb140`);
//! 2. fewer edits (Levenshtein distance);
//! 3. a length nearer the word's (`mn` → `mm`, not `m`);
//! 4. the higher Jaro–Winkler similarity;
//! 5. the earlier in the candidates' order (their declaration order).

/// The candidate `name` most likely meant, if one is plausible (the module's rule). The
/// name itself is never suggested.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let word = name.to_lowercase();
    let word_len = word.chars().count();
    let mut best: Option<(Rank, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let lower = c.to_lowercase();
        let contains = word_len >= 3 && lower.contains(&word);
        let edits = strsim::levenshtein(&word, &lower);
        let similarity = strsim::jaro_winkler(&word, &lower);
        let plausible =
            contains || edits <= 1 || (edits <= 2 && word_len > 2) || similarity >= 0.82;
        if !plausible {
            continue;
        }
        let rank = Rank {
            not_contained: !contains,
            edits,
            length_gap: lower.chars().count().abs_diff(word_len),
            similarity,
        };
        if best.as_ref().is_none_or(|(b, _)| rank.before(b)) {
            best = Some((rank, c));
        }
    }
    best.map(|(_, c)| c)
}

/// The "did you mean `X`?" help line of a suggestion.
pub fn help(suggestion: Option<&str>) -> Option<String> {
    suggestion.map(|s| format!("did you mean `{s}`?"))
}

struct Rank {
    not_contained: bool,
    edits: usize,
    length_gap: usize,
    similarity: f64,
}

impl Rank {
    /// Whether this candidate comes strictly before `other` (ties keep the earlier one).
    fn before(&self, other: &Rank) -> bool {
        (self.not_contained, self.edits, self.length_gap)
            .cmp(&(other.not_contained, other.edits, other.length_gap))
            .then(other.similarity.total_cmp(&self.similarity))
            .is_lt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_find_typos_and_ignore_strangers() {
        let names = ["block1", "block2", "palette", "table"];
        assert_eq!(did_you_mean("blok1", names), Some("block1"));
        assert_eq!(did_you_mean("palete", names), Some("palette"));
        assert_eq!(did_you_mean("gripper", names), None);
        assert_eq!(did_you_mean("block1", ["block1"]), None);
    }

    #[test]
    fn ties_go_by_containment_then_edits_then_length_then_order() {
        // Containment first: the vendor prefix of a model name.
        assert_eq!(
            did_you_mean("irb140", ["abb_irb1400", "abb_irb140"]),
            Some("abb_irb140")
        );
        // Fewer edits, then the nearer length: `mn` is `mm`, not `m` or `min`.
        assert_eq!(did_you_mean("mn", ["m", "min", "mm"]), Some("mm"));
        // Equal on every count: the earlier candidate.
        assert_eq!(did_you_mean("blockx", ["block1", "block2"]), Some("block1"));
        // Case does not count as an edit.
        assert_eq!(did_you_mean("UR5E", ["ur5", "ur5e"]), Some("ur5e"));
    }

    #[test]
    fn short_words_need_a_near_match() {
        assert_eq!(did_you_mean("xy", ["mm", "deg"]), None);
        assert_eq!(did_you_mean("mn", ["mm"]), Some("mm"));
    }
}
