//! Modality-specific parsers. Each turns one kind of raw input (a JSON payload) into
//! readings the central parser understands: spoken words, scene entities, symbols, or a
//! complete command. A new modality is one more [`ModalityParser`] registered in
//! [`Modalities`]; the central parser does not change.

use crate::referents::SceneIndex;
use crate::term::{Entity, SemTerm};
use serde_json::Value;

/// One unit of perceived input.
#[derive(Clone, Debug, PartialEq)]
pub enum Token {
    Word(String),
    Entity(Entity),
    /// A point, kept raw until the role it fills is known: what it is at depends on what
    /// the command wants there (docs/repl.md, *Pointing*).
    Point(PointedAt),
    Symbol(String),
    /// A whole command (skill calls and control actions), e.g. from an external NLU.
    Command(Vec<SemTerm>),
}

/// Where a point points: the things within the tolerance, nearest first with their
/// distances (m), resolved by role when the point is placed (`crate::parser::by_role`).
/// What the resolution needs of the scene is taken when the point comes (the scene does
/// not change before it is placed: a queued command drops the waiting inputs).
#[derive(Clone, Debug, PartialEq)]
pub struct PointedAt {
    /// At most [`MAX_NEAR`] things.
    pub near: Vec<(Entity, f64)>,
    /// What it is at when no role says (pointing before speaking): the nearest, a slot
    /// before the object around it ([`SceneIndex::nearest`]).
    pub nearest: Entity,
    /// Which of the things near stands on which (indices into `near`: below, above),
    /// directly or through what it stands on.
    pub stands: Vec<(usize, usize)>,
    /// For each thing near, the movable object it belongs to when that is near too (a
    /// block's top slot: the block), as an index into `near`.
    pub owner: Vec<Option<usize>>,
    /// For each thing near, whether it is a part or a tool (something to act on).
    pub movable: Vec<bool>,
}

/// The most things a point is kept with, the nearest: far more than are ever about as near
/// as the nearest, few enough that resolving it stays cheap in a crowded cell.
pub const MAX_NEAR: usize = 16;

impl PointedAt {
    /// The point at `at` (m), or `None` when nothing is within `tolerance_m` of it.
    pub fn new(scene: &SceneIndex, at: [f64; 3], tolerance_m: f64) -> Option<PointedAt> {
        let (nearest, _) = scene.nearest(at, tolerance_m)?;
        let mut near = scene.within(at, tolerance_m);
        near.truncate(MAX_NEAR);
        let mut stands = Vec::new();
        for (i, (below, _)) in near.iter().enumerate() {
            for (j, (above, _)) in near.iter().enumerate() {
                if i != j && scene.stands_on(*below, *above) {
                    stands.push((i, j));
                }
            }
        }
        let entry = |e: Entity| scene.entry(e);
        let movable: Vec<bool> = near
            .iter()
            .map(|(e, _)| entry(*e).is_some_and(|x| x.movable))
            .collect();
        let owner = near
            .iter()
            .map(|(e, _)| {
                let o = entry(*e)?.owner?;
                near.iter()
                    .position(|(x, _)| *x == o)
                    .filter(|&k| movable[k])
            })
            .collect();
        Some(PointedAt {
            near,
            nearest,
            stands,
            owner,
            movable,
        })
    }

    /// The distance (m) to one of the things it may be at.
    pub fn distance(&self, e: Entity) -> Option<f64> {
        self.near.iter().find(|(x, _)| *x == e).map(|(_, d)| *d)
    }
}

/// One reading of an input, with the recogniser's confidence (0..1].
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    pub tokens: Vec<Token>,
    pub confidence: f64,
}

/// Speech results may be partial and revised: later results of the same utterance
/// replace the earlier ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    pub id: String,
    pub is_final: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Perceived {
    pub modality: String,
    pub readings: Vec<Reading>,
    pub utterance: Option<Utterance>,
}

/// Why an event's payload cannot be read: the one-line reason the session answers with.
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidEvent(pub String);

impl std::fmt::Display for InvalidEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InvalidEvent {}

impl From<String> for InvalidEvent {
    fn from(reason: String) -> Self {
        InvalidEvent(reason)
    }
}

impl From<&str> for InvalidEvent {
    fn from(reason: &str) -> Self {
        InvalidEvent(reason.to_string())
    }
}

pub trait ModalityParser: Send + Sync {
    /// The modality's name in events (`"modality": "select"`).
    fn name(&self) -> &str;
    /// Whether this modality's values can fill a grammar input written `x:item_modality`.
    fn fills(&self, item_modality: &str) -> bool {
        item_modality == self.name()
    }
    /// Whether words tied to an input of this modality (`"here":select`) are spoken
    /// (`true`), or name the input itself (`"stop":gesture` is the stop gesture).
    fn tied_words_are_spoken(&self) -> bool {
        true
    }
    /// Decodes an event payload.
    fn parse(&self, payload: &Value, scene: &SceneIndex) -> Result<Perceived, InvalidEvent>;
}

fn single(modality: &str, token: Token) -> Perceived {
    Perceived {
        modality: modality.to_string(),
        readings: vec![Reading {
            tokens: vec![token],
            confidence: 1.0,
        }],
        utterance: None,
    }
}

/// Splits recognised text into words (punctuation dropped, lower case).
pub fn words(text: &str) -> Vec<Token> {
    text.split(|c: char| c.is_whitespace() || matches!(c, ',' | '.' | '!' | '?' | ';'))
        .filter(|w| !w.is_empty())
        .map(|w| Token::Word(w.to_lowercase()))
        .collect()
}

/// Speech: `{"text": "move it"}`, `{"nbest": [{"text": …, "confidence": 0.6}, …]}`, with
/// `"utterance": id` and `"final": false` for partial results.
pub struct Speech;

impl ModalityParser for Speech {
    fn name(&self) -> &str {
        "speech"
    }
    fn fills(&self, _item: &str) -> bool {
        false
    }
    fn parse(&self, v: &Value, _scene: &SceneIndex) -> Result<Perceived, InvalidEvent> {
        let mut readings = Vec::new();
        if let Some(list) = v.get("nbest").and_then(Value::as_array) {
            for r in list {
                let text = r
                    .get("text")
                    .and_then(Value::as_str)
                    .ok_or("each N-best entry needs a \"text\"")?;
                let c = r.get("confidence").and_then(Value::as_f64).unwrap_or(1.0);
                if !(c > 0.0 && c <= 1.0) {
                    return Err(format!("confidence {c} is not in (0, 1]").into());
                }
                readings.push(Reading {
                    tokens: words(text),
                    confidence: c,
                });
            }
        } else if let Some(text) = v.get("text").or(v.get("words")).and_then(Value::as_str) {
            readings.push(Reading {
                tokens: words(text),
                confidence: v.get("confidence").and_then(Value::as_f64).unwrap_or(1.0),
            });
        } else {
            return Err("a speech event needs \"text\" or \"nbest\"".into());
        }
        if readings.is_empty() {
            return Err("the N-best list is empty".into());
        }
        // A result marked `"final"` without an utterance id belongs to the one utterance
        // without an id: a partial result is never taken for a final one.
        let is_final = v.get("final").and_then(Value::as_bool).unwrap_or(true);
        let utterance = match v.get("utterance") {
            Some(u) => Some(Utterance {
                id: match u {
                    Value::String(s) => s.clone(),
                    other => other.to_string(),
                },
                is_final,
            }),
            None if v.get("final").is_some() => Some(Utterance {
                id: String::new(),
                is_final,
            }),
            None => None,
        };
        Ok(Perceived {
            modality: "speech".into(),
            readings,
            utterance,
        })
    }
}

/// A click on an object or slot: `{"target": "block3"}` or `{"target": "palette.L10"}`.
pub struct Select;

impl ModalityParser for Select {
    fn name(&self) -> &str {
        "select"
    }
    fn parse(&self, v: &Value, scene: &SceneIndex) -> Result<Perceived, InvalidEvent> {
        let target = v
            .get("target")
            .and_then(Value::as_str)
            .ok_or("a select event needs a \"target\"")?;
        let e = scene
            .by_name(target)
            .ok_or_else(|| format!("nothing called `{target}` in the scene"))?;
        Ok(single("select", Token::Entity(e)))
    }
}

/// How far (m) from a thing's geometry a point may be and still point at it.
pub const POINT_TOLERANCE_M: f64 = 0.06;

/// Pointing: a 3D point in mm, `{"x":…, "y":…, "z":…}` or a vision tracker's
/// `{"points": [{"x":…}, …]}` (their centroid): the things within the tolerance, resolved
/// by the role of the input the parser places it in ([`Token::Point`]).
pub struct Point {
    pub tolerance_m: f64,
}

/// Where an event points (m, cell frame): its point, or the centroid of its points.
pub fn point_location(v: &Value) -> Result<[f64; 3], InvalidEvent> {
    let num = |p: &Value, k: &str| -> Result<f64, InvalidEvent> {
        match p.get(k) {
            Some(Value::Number(n)) => n.as_f64().ok_or_else(|| format!("bad `{k}`").into()),
            Some(Value::String(s)) => s.trim().parse().map_err(|_| format!("bad `{k}`").into()),
            _ => Err(format!("a point needs \"{k}\"").into()),
        }
    };
    let pts: Vec<[f64; 3]> = match v.get("points").and_then(Value::as_array) {
        Some(list) => list
            .iter()
            .map(|p| Ok([num(p, "x")?, num(p, "y")?, num(p, "z")?]))
            .collect::<Result<_, InvalidEvent>>()?,
        None => vec![[num(v, "x")?, num(v, "y")?, num(v, "z")?]],
    };
    if pts.is_empty() {
        return Err("the point list is empty".into());
    }
    if pts.iter().flatten().any(|c| !c.is_finite()) {
        return Err("point coordinates must be finite numbers".into());
    }
    let n = pts.len() as f64;
    Ok([0, 1, 2].map(|i| pts.iter().map(|p| p[i]).sum::<f64>() / n / 1000.0))
}

/// The reason a point points at nothing.
pub fn nothing_near(at: [f64; 3], tolerance_m: f64) -> InvalidEvent {
    format!(
        "nothing within {:.0} mm of [{:.0}, {:.0}, {:.0}] mm",
        tolerance_m * 1000.0,
        at[0] * 1000.0,
        at[1] * 1000.0,
        at[2] * 1000.0
    )
    .into()
}

impl ModalityParser for Point {
    fn name(&self) -> &str {
        "point"
    }
    fn fills(&self, item: &str) -> bool {
        item == "point" || item == "select"
    }
    fn parse(&self, v: &Value, scene: &SceneIndex) -> Result<Perceived, InvalidEvent> {
        let c = point_location(v)?;
        match PointedAt::new(scene, c, self.tolerance_m) {
            Some(p) => Ok(single("point", Token::Point(p))),
            None => Err(nothing_near(c, self.tolerance_m)),
        }
    }
}

/// Gestures: `{"name": "stop"}`.
pub struct Gesture;

impl ModalityParser for Gesture {
    fn name(&self) -> &str {
        "gesture"
    }
    fn tied_words_are_spoken(&self) -> bool {
        false
    }
    fn parse(&self, v: &Value, _scene: &SceneIndex) -> Result<Perceived, InvalidEvent> {
        let name = v
            .get("name")
            .or(v.get("gesture"))
            .and_then(Value::as_str)
            .ok_or("a gesture event needs a \"name\"")?;
        Ok(single("gesture", Token::Symbol(name.to_lowercase())))
    }
}

/// Structured intents from an external NLU (the handover's `place_operator`, …):
/// `{"action": "place_operator", "parameters": {"label": "Object 4"}}`.
pub struct Intent;

/// Finds the entity an intent parameter names: by name, or by label (`"Object 4"`).
fn intent_entity(
    scene: &SceneIndex,
    params: &Value,
    keys: &[&str],
) -> Result<Entity, InvalidEvent> {
    for k in keys {
        if let Some(s) = params.get(*k).and_then(Value::as_str) {
            if let Some(e) = scene.by_name(s) {
                return Ok(e);
            }
            let ws: Vec<String> = s
                .split_whitespace()
                .map(crate::referents::normalize)
                .collect();
            let hits: Vec<Entity> = scene
                .entries
                .iter()
                .filter(|x| ws.iter().all(|w| SceneIndex::word_matches(x, w)))
                .map(|x| x.entity)
                .collect();
            return match hits.as_slice() {
                [e] => Ok(*e),
                [] => Err(format!("nothing in the scene is called \"{s}\"").into()),
                _ => Err(format!(
                    "\"{s}\" could be {}",
                    hits.iter()
                        .map(|e| scene.name(*e))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
                .into()),
            };
        }
    }
    Err(format!("the intent needs one of the parameters {}", keys.join(", ")).into())
}

impl ModalityParser for Intent {
    fn name(&self) -> &str {
        "intent"
    }
    fn fills(&self, _item: &str) -> bool {
        false
    }
    fn parse(&self, v: &Value, scene: &SceneIndex) -> Result<Perceived, InvalidEvent> {
        let action = v
            .get("action")
            .and_then(Value::as_str)
            .ok_or("an intent needs an \"action\"")?;
        let empty = Value::Object(Default::default());
        let params = v.get("parameters").unwrap_or(&empty);
        let obj = |keys: &[&str]| intent_entity(scene, params, keys).map(SemTerm::Entity);
        let call = |n: &str, args: Vec<SemTerm>| SemTerm::App(n.to_string(), args);
        let cmd = match action {
            "stop" | "execute" | "undo" => vec![call(action, vec![])],
            // The handover: hand the object to the operator.
            "place_operator" | "give" | "handover" => {
                let o = obj(&["label", "object", "target"])?;
                vec![
                    call("pick", vec![o.clone()]),
                    call("handover", vec![o, SemTerm::Atom("any human".into())]),
                ]
            }
            "pick" => vec![call("pick", vec![obj(&["label", "object", "target"])?])],
            "place" | "move" | "put" => {
                let o = obj(&["label", "object"])?;
                let l = obj(&["location", "to", "destination"])?;
                vec![call("move", vec![o, l])]
            }
            // A declared goal (`goal sorted = …`): the statement `achieve sorted`.
            "achieve" => {
                let goal = params
                    .get("goal")
                    .and_then(Value::as_str)
                    .ok_or("the intent needs the parameter goal")?;
                vec![call(
                    crate::goals::ACHIEVE,
                    vec![SemTerm::Atom(goal.into())],
                )]
            }
            other => return Err(format!("unknown intent action `{other}`").into()),
        };
        Ok(single("intent", Token::Command(cmd)))
    }
}

/// The registered modality parsers.
pub struct Modalities {
    pub parsers: Vec<Box<dyn ModalityParser>>,
}

impl Default for Modalities {
    fn default() -> Self {
        Modalities {
            parsers: vec![
                Box::new(Speech),
                Box::new(Select),
                Box::new(Point {
                    tolerance_m: POINT_TOLERANCE_M,
                }),
                Box::new(Gesture),
                Box::new(Intent),
            ],
        }
    }
}

impl Modalities {
    pub fn get(&self, name: &str) -> Option<&dyn ModalityParser> {
        self.parsers
            .iter()
            .find(|p| p.name() == name)
            .map(|b| b.as_ref())
    }

    /// Whether a value from `modality` may fill an input written `x:item`.
    pub fn fills(&self, modality: &str, item: &str) -> bool {
        self.get(modality).is_some_and(|p| p.fills(item))
    }

    /// Whether words tied to an input of `modality` are spoken.
    pub fn tied_words_are_spoken(&self, modality: &str) -> bool {
        self.get(modality).is_none_or(|p| p.tied_words_are_spoken())
    }

    pub fn register(&mut self, parser: Box<dyn ModalityParser>) {
        self.parsers.retain(|p| p.name() != parser.name());
        self.parsers.push(parser);
    }
}
