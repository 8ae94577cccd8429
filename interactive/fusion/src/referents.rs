//! What the parser knows of the scene: the names, kinds, colours and labels by which
//! objects and slots can be spoken of, and where they are (for pointing).

use crate::term::Entity;
use robotc_sema::model::Program;

/// One thing that can be referred to.
#[derive(Clone, Debug)]
pub struct SceneEntry {
    pub entity: Entity,
    /// The name used in statements: `block3`, `palette.L10`.
    pub name: String,
    /// Words it may be called by, lower case: name parts, kinds, category, colour, label.
    pub words: Vec<String>,
    /// Position in the cell frame, metres (after the queue).
    pub position: [f64; 3],
    /// A part or tool (something to act on), as opposed to a place.
    pub movable: bool,
    /// Half the object's size (m), for pointing at its surface; zero for slots.
    pub half: [f64; 3],
    /// The object a slot belongs to (`block3` of `block3.top`).
    pub owner: Option<Entity>,
    /// What it stands on in the world after the queue: a slot's object, an object's slot
    /// or the object it is on or fixed to (set by the session; `None` when unknown).
    pub on: Option<Entity>,
}

#[derive(Clone, Debug, Default)]
pub struct SceneIndex {
    pub entries: Vec<SceneEntry>,
}

/// Words that carry no description (articles and deictics).
/// Generic nouns ("that piece") point like a deictic: they leave the choice to a click.
pub const FILLERS: &[&str] = &[
    "the", "a", "an", "this", "that", "these", "those", "one", "piece", "thing", "item",
];

/// Words that stand for a click or a point ("move this here"): the replies name them.
pub const DEICTICS: &[&str] = &["this", "that", "these", "those", "here", "there"];

/// Deictic words that point at a place only ("move this here", "put it in there"): they
/// stand for a click on a location, never on an object to act on.
pub const PLACE_DEICTICS: &[&str] = &["here", "there"];

/// Whether `w` carries no description for an input of `role`: a filler, or a place
/// deictic where a place is wanted.
pub fn points_only(w: &str, role: crate::graph::Role) -> bool {
    FILLERS.contains(&w) || (role != crate::graph::Role::Object && PLACE_DEICTICS.contains(&w))
}

const NUMBERS: &[(&str, &str)] = &[
    ("one", "1"),
    ("two", "2"),
    ("three", "3"),
    ("four", "4"),
    ("five", "5"),
    ("six", "6"),
    ("seven", "7"),
    ("eight", "8"),
    ("nine", "9"),
    ("ten", "10"),
];

/// What separates the words of a name: `tray_a`, `palette.L10`, a label's spaces, and an
/// arriving part's number (`widget#2`).
pub const NAME_SEPARATORS: [char; 4] = ['_', '.', ' ', '#'];

/// Splits `block3` into `block` and `3`, `L10` into `l` and `10`.
fn name_words(name: &str, out: &mut Vec<String>) {
    let lower = name.to_lowercase();
    out.push(lower.clone());
    for part in lower.split(NAME_SEPARATORS) {
        if part.is_empty() {
            continue;
        }
        out.push(part.to_string());
        let stem = part.trim_end_matches(|c: char| c.is_ascii_digit());
        if !stem.is_empty() && stem.len() < part.len() {
            out.push(stem.to_string());
            out.push(part[stem.len()..].trim_start_matches('0').to_string());
        }
    }
}

/// The canonical form of a spoken word: lower case, number words as digits, plurals
/// singular.
pub fn normalize(word: &str) -> String {
    let w = word.to_lowercase();
    if let Some((_, d)) = NUMBERS.iter().find(|(n, _)| *n == w) {
        return d.to_string();
    }
    w
}

impl SceneIndex {
    /// Builds the index; `position` gives each entity's place after the queue.
    pub fn new(p: &Program, position: &dyn Fn(Entity) -> [f64; 3]) -> SceneIndex {
        let mut entries = Vec::new();
        for (i, o) in p.objects.iter().enumerate() {
            let mut words = Vec::new();
            name_words(&o.name, &mut words);
            let mut k = Some(o.kind);
            let mut guard = 0;
            while let Some(kid) = k {
                name_words(&p.kinds[kid].name, &mut words);
                k = p.kinds[kid].parent;
                guard += 1;
                if guard > p.kinds.len() {
                    break;
                }
            }
            words.push(o.category.name().to_string());
            if o.human {
                words.extend(["operator", "human", "person", "hand"].map(String::from));
            }
            if let Some(c) = &o.props.color {
                words.push(c.to_lowercase());
            }
            if let Some(l) = &o.props.label {
                name_words(l, &mut words);
            }
            words.sort();
            words.dedup();
            let e = Entity::Object(i);
            entries.push(SceneEntry {
                entity: e,
                name: o.name.clone(),
                words,
                position: position(e),
                movable: matches!(
                    o.category,
                    robotc_sema::model::Category::Part | robotc_sema::model::Category::Tool
                ) && !o.human,
                half: o.size().map(|x| x / 2.0),
                owner: None,
                on: None,
            });
        }
        for (i, s) in p.slots.iter().enumerate() {
            let mut words = Vec::new();
            name_words(&s.name, &mut words);
            name_words(&p.objects[s.owner].name, &mut words);
            words.extend(["slot", "location", "place", "position"].map(String::from));
            words.sort();
            words.dedup();
            let e = Entity::Slot(i);
            entries.push(SceneEntry {
                entity: e,
                name: p.slot_path(i),
                words,
                position: position(e),
                movable: false,
                half: [0.0; 3],
                owner: Some(Entity::Object(s.owner)),
                on: Some(Entity::Object(s.owner)),
            });
        }
        SceneIndex { entries }
    }

    pub fn entry(&self, e: Entity) -> Option<&SceneEntry> {
        self.entries.iter().find(|x| x.entity == e)
    }

    pub fn name(&self, e: Entity) -> String {
        self.entry(e)
            .map(|x| x.name.clone())
            .unwrap_or_else(|| format!("{e:?}"))
    }

    /// Whether `above` stands on `below`, directly or through what it stands on.
    pub fn stands_on(&self, below: Entity, above: Entity) -> bool {
        let mut cur = above;
        for _ in 0..=self.entries.len() {
            match self.entry(cur).and_then(|x| x.on) {
                Some(x) if x == below => return true,
                Some(x) => cur = x,
                None => return false,
            }
        }
        false
    }

    /// The entity a statement name refers to: `block3`, `palette.L10`.
    pub fn by_name(&self, name: &str) -> Option<Entity> {
        self.entries
            .iter()
            .find(|x| x.name == name)
            .or_else(|| {
                self.entries
                    .iter()
                    .find(|x| x.name.eq_ignore_ascii_case(name))
            })
            .map(|x| x.entity)
    }

    /// Whether a spoken word describes the entry (plurals match their singular).
    pub fn word_matches(entry: &SceneEntry, word: &str) -> bool {
        let w = normalize(word);
        if entry.words.contains(&w) {
            return true;
        }
        w.len() > 2 && w.ends_with('s') && entry.words.iter().any(|x| *x == w[..w.len() - 1])
    }

    /// The entities a spoken word may describe.
    pub fn matching(&self, word: &str) -> Vec<Entity> {
        self.entries
            .iter()
            .filter(|x| Self::word_matches(x, word))
            .map(|x| x.entity)
            .collect()
    }

    /// The distance (m) from a point to an entry's geometry: an object's box (its frame is
    /// at the centre of its base), a slot's point.
    pub fn distance(e: &SceneEntry, at: [f64; 3]) -> f64 {
        let centre = [e.position[0], e.position[1], e.position[2] + e.half[2]];
        (0..3)
            .map(|i| ((centre[i] - at[i]).abs() - e.half[i]).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Everything within `tolerance_m` of a point (m), nearest first, with its distance.
    pub fn within(&self, at: [f64; 3], tolerance_m: f64) -> Vec<(Entity, f64)> {
        let mut v: Vec<(Entity, f64)> = self
            .entries
            .iter()
            .map(|e| (e.entity, Self::distance(e, at)))
            .filter(|(_, d)| *d <= tolerance_m)
            .collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
        v
    }

    /// The entity nearest to a point (m), if within `tolerance_m` of it, whatever it is
    /// for: at the same distance the smaller thing (a slot before the object around it),
    /// an object before a slot of its size. The session resolves points by role instead
    /// when it is placed in an input (`crate::parser::by_role`).
    pub fn nearest(&self, at: [f64; 3], tolerance_m: f64) -> Option<(Entity, f64)> {
        let mut best: Option<(Entity, f64)> = None;
        let mut best_rank: Option<(f64, f64, bool)> = None;
        for e in &self.entries {
            let d = Self::distance(e, at);
            // Ties (a point inside several boxes) go to the smallest thing, and objects
            // win over the slot they stand in.
            let size = e.half[0] * e.half[1] * e.half[2];
            let slot = matches!(e.entity, Entity::Slot(_));
            let rank = (d, size, slot);
            if d <= tolerance_m && best_rank.is_none_or(|b| rank < b) {
                best = Some((e.entity, d));
                best_rank = Some(rank);
            }
        }
        best
    }
}
