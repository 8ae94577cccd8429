//! Sentences of a projected grammar: a matcher (does the grammar accept these words?), a
//! deterministic sampler (sentences the grammar generates), and the rewriting of
//! recognised words into the words the multimodal parser knows.

use crate::project::{SItem, SpeechGrammar};
use std::collections::{BTreeSet, HashMap};

/// Whether the root rule accepts exactly `words`.
pub fn accepts(sg: &SpeechGrammar, words: &[&str]) -> bool {
    let index: HashMap<&str, usize> = sg
        .rules
        .iter()
        .enumerate()
        .map(|(i, r)| (r.name.as_str(), i))
        .collect();
    let m = Matcher { sg, index, words };
    m.rule(sg.root, 0, 0).contains(&words.len())
}

struct Matcher<'a> {
    sg: &'a SpeechGrammar,
    index: HashMap<&'a str, usize>,
    words: &'a [&'a str],
}

impl Matcher<'_> {
    fn rule(&self, r: usize, at: usize, depth: usize) -> BTreeSet<usize> {
        let mut out = BTreeSet::new();
        if depth > 64 {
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
                if self.words.get(at).is_some_and(|x| x == w) {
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
            SItem::Garbage => (at..=self.words.len()).collect(),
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
