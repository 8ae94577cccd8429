//! Sentences of a projected grammar: a matcher (does the grammar accept these words?), a
//! deterministic sampler (sentences the grammar generates), and the rewriting of
//! recognised words into the words the multimodal parser knows.

use crate::project::{SItem, SpeechGrammar};
use std::collections::{BTreeSet, HashMap};

/// Whether the root rule accepts exactly `words`.
pub fn accepts(sg: &SpeechGrammar, words: &[&str]) -> bool {
    Matcher::new(sg, words, false)
        .rule(sg.root, 0, 0)
        .contains(&words.len())
}

/// What a sequence of words is as far as the grammar goes: the live endpointing's
/// question about the recogniser's partial result (docs/speech.md, "Live audio").
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Completion {
    /// Not a sentence of the grammar (perhaps the beginning of one).
    Incomplete,
    /// A sentence that is also the beginning of a longer one ("move block six" and
    /// "move block six to palette l ten").
    Open,
    /// A sentence that no word can follow.
    Complete,
}

/// Whether the root rule accepts `words`, and whether it accepts more words after them.
pub fn completion(sg: &SpeechGrammar, words: &[&str]) -> Completion {
    let ends = Matcher::new(sg, words, true).rule(sg.root, 0, 0);
    match (
        ends.contains(&words.len()),
        ends.contains(&(words.len() + 1)),
    ) {
        (false, _) => Completion::Incomplete,
        (true, true) => Completion::Open,
        (true, false) => Completion::Complete,
    }
}

struct Matcher<'a> {
    sg: &'a SpeechGrammar,
    index: HashMap<&'a str, usize>,
    words: &'a [&'a str],
    /// Also follow the grammar past the last word: a word expected there moves to the
    /// position `words.len() + 1` ("more words can follow"), which every item after it
    /// keeps.
    beyond: bool,
}

impl<'a> Matcher<'a> {
    fn new(sg: &'a SpeechGrammar, words: &'a [&'a str], beyond: bool) -> Matcher<'a> {
        let index = sg
            .rules
            .iter()
            .enumerate()
            .map(|(i, r)| (r.name.as_str(), i))
            .collect();
        Matcher {
            sg,
            index,
            words,
            beyond,
        }
    }

    fn rule(&self, r: usize, at: usize, depth: usize) -> BTreeSet<usize> {
        let mut out = BTreeSet::new();
        if depth > 64 {
            return out;
        }
        if at > self.words.len() {
            // Past the words: only whether the rule can say something matters.
            if !self.sg.rules[r].alts.is_empty() {
                out.insert(at);
            }
            return out;
        }
        for a in &self.sg.rules[r].alts {
            out.extend(self.seq(&a.items, at, depth));
        }
        out
    }

    fn seq(&self, items: &[SItem], at: usize, depth: usize) -> BTreeSet<usize> {
        let mut cur: BTreeSet<usize> = [at].into();
        for it in items {
            let mut next = BTreeSet::new();
            for &p in &cur {
                next.extend(self.item(it, p, depth));
            }
            cur = next;
            if cur.is_empty() {
                break;
            }
        }
        cur
    }

    fn item(&self, it: &SItem, at: usize, depth: usize) -> BTreeSet<usize> {
        match it {
            SItem::Word(w) => {
                if at >= self.words.len() && self.beyond {
                    [self.words.len() + 1].into()
                } else if self.words.get(at).is_some_and(|x| x == w) {
                    [at + 1].into()
                } else {
                    BTreeSet::new()
                }
            }
            SItem::Optional(v) => {
                let mut s = self.seq(v, at, depth);
                s.insert(at);
                s
            }
            SItem::OneOf(alts) => {
                let mut s = BTreeSet::new();
                for a in alts {
                    s.extend(self.seq(&a.items, at, depth));
                }
                s
            }
            SItem::Ref(n) => match self.index.get(n.as_str()) {
                Some(&i) => self.rule(i, at, depth + 1),
                None => BTreeSet::new(),
            },
            SItem::Garbage if at > self.words.len() => [at].into(),
            SItem::Garbage => {
                let mut s: BTreeSet<usize> = (at..=self.words.len()).collect();
                if self.beyond {
                    s.insert(self.words.len() + 1);
                }
                s
            }
        }
    }
}

/// A small deterministic generator (xorshift64*), so samples are the same on every run.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.max(1))
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
}

/// Up to `n` distinct sentences the grammar generates (random walks from the root;
/// every choice uniform, optional parts half the time). Stops after `20 * n` walks.
pub fn sample(sg: &SpeechGrammar, n: usize, seed: u64) -> Vec<String> {
    let index: HashMap<&str, usize> = sg
        .rules
        .iter()
        .enumerate()
        .map(|(i, r)| (r.name.as_str(), i))
        .collect();
    let vocab: Vec<String> = crate::project::vocabulary(sg).into_iter().collect();
    let mut rng = Rng::new(seed);
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for _ in 0..n.saturating_mul(20) {
        if out.len() >= n {
            break;
        }
        let mut words = Vec::new();
        if !gen_rule(sg, &index, &vocab, sg.root, &mut rng, &mut words, 0) {
            continue;
        }
        let s = words.join(" ");
        if !s.is_empty() && seen.insert(s.clone()) {
            out.push(s);
        }
    }
    out
}

fn gen_rule(
    sg: &SpeechGrammar,
    index: &HashMap<&str, usize>,
    vocab: &[String],
    r: usize,
    rng: &mut Rng,
    out: &mut Vec<String>,
    depth: usize,
) -> bool {
    if depth > 24 || sg.rules[r].alts.is_empty() {
        return false;
    }
    let a = &sg.rules[r].alts[rng.below(sg.rules[r].alts.len())];
    gen_items(sg, index, vocab, &a.items, rng, out, depth)
}

fn gen_items(
    sg: &SpeechGrammar,
    index: &HashMap<&str, usize>,
    vocab: &[String],
    items: &[SItem],
    rng: &mut Rng,
    out: &mut Vec<String>,
    depth: usize,
) -> bool {
    for it in items {
        let ok = match it {
            SItem::Word(w) => {
                out.push(w.clone());
                true
            }
            SItem::Optional(v) => {
                rng.below(2) == 1 || {
                    let mark = out.len();
                    let ok = gen_items(sg, index, vocab, v, rng, out, depth + 1);
                    if !ok {
                        out.truncate(mark);
                    }
                    true
                }
            }
            SItem::OneOf(alts) => {
                let a = &alts[rng.below(alts.len())];
                gen_items(sg, index, vocab, &a.items, rng, out, depth + 1)
            }
            SItem::Ref(n) => match index.get(n.as_str()) {
                Some(&i) => gen_rule(sg, index, vocab, i, rng, out, depth + 1),
                None => false,
            },
            SItem::Garbage => {
                if rng.below(2) == 1 && !vocab.is_empty() {
                    out.push(vocab[rng.below(vocab.len())].clone());
                }
                true
            }
        };
        if !ok {
            return false;
        }
    }
    true
}

/// Recognised words as the parser's words: spoken forms of compounds joined again
/// (`wooden block` → `woodenblock`), longest form first.
pub fn to_parser_words(sg: &SpeechGrammar, words: &[String]) -> Vec<String> {
    let mut forms: Vec<&(Vec<String>, String)> = sg.spoken_forms.iter().collect();
    forms.sort_by_key(|(k, _)| std::cmp::Reverse(k.len()));
    let mut out = Vec::with_capacity(words.len());
    let mut i = 0;
    'outer: while i < words.len() {
        for (k, v) in &forms {
            if words[i..].starts_with(k) {
                out.push(v.clone());
                i += k.len();
                continue 'outer;
            }
        }
        out.push(words[i].clone());
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{completion, Completion};
    use crate::project::{SAlt, SItem, SRule, SpeechGrammar};

    fn words(s: &str) -> Vec<SItem> {
        s.split_whitespace()
            .map(|w| SItem::Word(w.to_string()))
            .collect()
    }

    fn alt(items: Vec<SItem>) -> SAlt {
        SAlt { items, tag: None }
    }

    /// "pick up block five|six", "move block five|six [to palette l ten]", "say *".
    fn grammar() -> SpeechGrammar {
        let block = {
            let mut v = words("block");
            v.push(SItem::OneOf(vec![alt(words("five")), alt(words("six"))]));
            v
        };
        let rule = |name: &str, alts: Vec<SAlt>| SRule {
            name: name.into(),
            public: name == "root",
            alts,
        };
        let mut pick = words("pick up");
        pick.push(SItem::Ref("object".into()));
        let mut mv = words("move");
        mv.push(SItem::Ref("object".into()));
        let mut to = words("to");
        to.push(SItem::Ref("place".into()));
        mv.push(SItem::Optional(to));
        let mut say = words("say");
        say.push(SItem::Garbage);
        SpeechGrammar {
            name: "t".into(),
            rules: vec![
                rule("root", vec![alt(pick), alt(mv), alt(say)]),
                rule("object", vec![alt(block)]),
                rule("place", vec![alt(words("palette l ten"))]),
            ],
            root: 0,
            spoken_forms: Vec::new(),
            pronunciations: Vec::new(),
        }
    }

    #[test]
    fn a_sentence_is_complete_open_or_not_a_sentence_by_the_grammar_graph() {
        let g = grammar();
        for (s, want) in [
            ("pick up block five", Completion::Complete),
            ("pick up block", Completion::Incomplete),
            ("pick up", Completion::Incomplete),
            ("", Completion::Incomplete),
            ("move block six", Completion::Open),
            ("move block six to", Completion::Incomplete),
            ("move block six to palette l ten", Completion::Complete),
            (
                "move block six to palette l ten please",
                Completion::Incomplete,
            ),
            ("pick up block five six", Completion::Incomplete),
            ("say", Completion::Open),
            ("say anything at all", Completion::Open),
        ] {
            let ws: Vec<&str> = s.split_whitespace().collect();
            assert_eq!(completion(&g, &ws), want, "\"{s}\"");
            assert_eq!(
                super::accepts(&g, &ws),
                want != Completion::Incomplete,
                "\"{s}\""
            );
        }
    }
}
