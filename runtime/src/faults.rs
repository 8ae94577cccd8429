//! Fault injection: the `--faults` file.
//!
//! One JSON object per line (blank lines and lines starting with `#` are skipped). Each
//! names a `kind` and, except for the operator's settings, the step (`at_step`, 1-based, as
//! `robotc run` prints it) where it happens. docs/runtime.md lists every kind and field.
//! Parsing is strict: an unknown kind or field, a wrong type or a step the task does not
//! have is an error naming the line, so a typo never silently disables a fault.

use robotc_sema::ir::{TaskIr, Value};
use robotc_sema::model::Program;
use serde_json::{Map, Value as Json};

/// What goes wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum FaultKind {
    /// The held part slips out of the gripper during the given motion of the step (1-based,
    /// as `robotc ir` lists them) or, by default, during the first motion after it was
    /// attached.
    GraspSlip { motion: Option<usize> },
    /// Someone takes the object away before the step starts (default: the step's first
    /// object argument).
    ObjectRemoved { object: Option<usize> },
    /// A box appears in the cell before the step. Without `at_mm` it is centred on the
    /// TCP's path halfway through the step's first move.
    Obstacle {
        size_m: [f64; 3],
        at_m: Option<[f64; 3]>,
    },
    /// The operator never takes the object: the handover's force never comes.
    OperatorAbsent,
    /// The operator's hand touches the object at the handover but never pulls.
    TouchWithoutPull,
    /// The operator withdraws the hand after the object reached it, without taking it.
    HandWithdrawn,
    /// The operator grabs and pulls while the robot is still `before_m` above the hand.
    OperatorPullsEarly { before_m: f64 },
    /// The screw jams: the torque reaches the limit after `at_rad` of rotation (default: a
    /// third of the commanded angle).
    ScrewJam { at_rad: Option<f64> },
    /// The step's grasp misses: the jaws close on nothing (the part is pushed aside as they
    /// close), and the grasp check after the close (docs/targets/io.md) fails.
    MissedGrasp,
    /// The simulated operator's behaviour: pull with `force_n` after `delay_s` once the
    /// object reached the hand.
    Operator { delay_s: f64, force_n: f64 },
}

impl FaultKind {
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::GraspSlip { .. } => "grasp_slip",
            FaultKind::ObjectRemoved { .. } => "object_removed",
            FaultKind::Obstacle { .. } => "obstacle",
            FaultKind::OperatorAbsent => "operator_absent",
            FaultKind::TouchWithoutPull => "touch_without_pull",
            FaultKind::HandWithdrawn => "hand_withdrawn",
            FaultKind::OperatorPullsEarly { .. } => "operator_pulls_early",
            FaultKind::ScrewJam { .. } => "screw_jam",
            FaultKind::MissedGrasp => "missed_grasp",
            FaultKind::Operator { .. } => "operator",
        }
    }
}

/// One line of the faults file.
#[derive(Clone, Debug, PartialEq)]
pub struct Fault {
    /// Line in the file (1-based), for messages.
    pub line: usize,
    /// The step it applies to (1-based); `None` for settings that apply to every step.
    pub at_step: Option<usize>,
    pub kind: FaultKind,
}

/// The faults of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Faults {
    pub faults: Vec<Fault>,
}

/// Every fault kind the `--faults` file knows, as it names them (comma-separated).
pub const KINDS: &str = "grasp_slip, object_removed, obstacle, operator_absent, touch_without_pull, hand_withdrawn, operator_pulls_early, screw_jam, missed_grasp, operator";

/// A line of a faults file that cannot be used: where, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultsError {
    /// The 1-based line.
    pub line: usize,
    pub reason: String,
}

impl std::fmt::Display for FaultsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.reason)
    }
}

impl std::error::Error for FaultsError {}

impl Faults {
    /// Parses a faults file. Object names are resolved against the program; the step
    /// numbers are checked against the task.
    pub fn parse(text: &str, p: &Program, task: &TaskIr) -> Result<Faults, FaultsError> {
        let mut faults = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let t = raw.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let at = |reason: String| FaultsError { line, reason };
            let v: Json = serde_json::from_str(t).map_err(|e| {
                at(format!(
                    "not a JSON object ({e}); write one object per line, e.g. {{\"at_step\": 3, \"kind\": \"grasp_slip\"}}"
                ))
            })?;
            let Json::Object(obj) = v else {
                return Err(at(
                    "expected a JSON object like {\"at_step\": 3, \"kind\": \"grasp_slip\"}".into(),
                ));
            };
            faults.push(parse_fault(line, &obj, p, task).map_err(at)?);
        }
        Ok(Faults { faults })
    }

    /// The faults of one kind-predicate at a step.
    pub fn at(&self, step: usize) -> impl Iterator<Item = &Fault> {
        self.faults.iter().filter(move |f| f.at_step == Some(step))
    }

    /// The operator's settings for a step: the step's own, else the file-wide ones, else
    /// the defaults (pull with 8 N after 1.5 s).
    pub fn operator_for(&self, step: usize) -> (f64, f64) {
        let pick = |f: &Fault| match f.kind {
            FaultKind::Operator { delay_s, force_n } => Some((delay_s, force_n)),
            _ => None,
        };
        self.faults
            .iter()
            .filter(|f| f.at_step == Some(step))
            .find_map(pick)
            .or_else(|| {
                self.faults
                    .iter()
                    .filter(|f| f.at_step.is_none())
                    .find_map(pick)
            })
            .unwrap_or((
                crate::process::OPERATOR_DELAY_S,
                crate::process::OPERATOR_FORCE_N,
            ))
    }
}

fn parse_fault(
    line: usize,
    obj: &Map<String, Json>,
    p: &Program,
    task: &TaskIr,
) -> Result<Fault, String> {
    let kind = match obj.get("kind") {
        Some(Json::String(k)) => k.as_str(),
        Some(_) => return Err(format!("`kind` must be a string (one of {KINDS})")),
        None => return Err(format!("missing `kind` (one of {KINDS})")),
    };
    let allowed: &[&str] = match kind {
        "grasp_slip" => &["motion"],
        "object_removed" => &["object"],
        "obstacle" => &["size_mm", "at_mm"],
        "operator_absent" | "touch_without_pull" | "hand_withdrawn" => &[],
        "operator_pulls_early" => &["before_mm"],
        "screw_jam" => &["at_deg"],
        "missed_grasp" => &[],
        "operator" => &["delay_s", "force_n"],
        other => return Err(format!("unknown fault kind `{other}` (kinds: {KINDS})")),
    };
    for key in obj.keys() {
        if key != "kind" && key != "at_step" && !allowed.contains(&key.as_str()) {
            let fields = if allowed.is_empty() {
                "none".to_string()
            } else {
                allowed.join(", ")
            };
            return Err(format!(
                "unknown field `{key}` for `{kind}` (fields: at_step, {fields})"
            ));
        }
    }
    let at_step = match obj.get("at_step") {
        None if kind == "operator" => None,
        None => {
            return Err(format!(
                "`{kind}` needs `at_step` (the 1-based step number that `robotc run` prints)"
            ))
        }
        Some(v) => {
            let n = v
                .as_u64()
                .filter(|n| *n >= 1)
                .ok_or_else(|| format!("`at_step` must be a whole number from 1, got {v}"))?
                as usize;
            if n > task.steps.len() {
                return Err(format!(
                    "`at_step` is {n} but task `{}` has {} steps",
                    task.name,
                    task.steps.len()
                ));
            }
            Some(n)
        }
    };
    let number = |key: &str, min: f64, max: f64| -> Result<Option<f64>, String> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => match v.as_f64() {
                Some(x) if x.is_finite() && (min..=max).contains(&x) => Ok(Some(x)),
                _ => Err(format!(
                    "`{key}` must be a number from {min} to {max}, got {v}"
                )),
            },
        }
    };
    let triple = |key: &str, min: f64, max: f64| -> Result<Option<[f64; 3]>, String> {
        match obj.get(key) {
            None => Ok(None),
            Some(Json::Array(a))
                if a.len() == 3
                    && a.iter().all(|x| {
                        x.as_f64()
                            .is_some_and(|x| x.is_finite() && (min..=max).contains(&x))
                    }) =>
            {
                let v: Vec<f64> = a.iter().filter_map(Json::as_f64).collect();
                Ok(Some([v[0], v[1], v[2]]))
            }
            Some(v) => Err(format!(
                "`{key}` must be three numbers from {min} to {max} (mm), got {v}"
            )),
        }
    };
    let kind = match kind {
        "grasp_slip" => {
            let motion = number("motion", 1.0, 1e6)?.map(|m| m as usize);
            if let (Some(m), Some(s)) = (motion, at_step) {
                let n = task.steps[s - 1].motions.len();
                if m > n || number("motion", 1.0, 1e6)?.is_some_and(|x| x.fract() != 0.0) {
                    return Err(format!(
                        "`motion` must be a whole number from 1 to {n} (the motions of step {s})"
                    ));
                }
            }
            FaultKind::GraspSlip { motion }
        }
        "object_removed" => {
            let object = match obj.get("object") {
                None => None,
                Some(Json::String(name)) => Some(
                    p.object_named(name)
                        .ok_or_else(|| format!("the cell has no object `{name}`"))?,
                ),
                Some(v) => return Err(format!("`object` must be an object's name, got {v}")),
            };
            if object.is_none() {
                let s = at_step.unwrap_or(1);
                let has = task.steps[s - 1]
                    .args
                    .iter()
                    .any(|a| matches!(a, Value::Object(_)));
                if !has {
                    return Err(format!(
                        "step {s} has no object argument; say which with `object`"
                    ));
                }
            }
            FaultKind::ObjectRemoved { object }
        }
        "obstacle" => FaultKind::Obstacle {
            size_m: triple("size_mm", 1.0, 10_000.0)?
                .map(|s| s.map(|v| v / 1000.0))
                .unwrap_or([0.1; 3]),
            at_m: triple("at_mm", -100_000.0, 100_000.0)?.map(|s| s.map(|v| v / 1000.0)),
        },
        "operator_absent" => FaultKind::OperatorAbsent,
        "touch_without_pull" => FaultKind::TouchWithoutPull,
        "hand_withdrawn" => FaultKind::HandWithdrawn,
        "operator_pulls_early" => FaultKind::OperatorPullsEarly {
            before_m: number("before_mm", 0.1, 10_000.0)?.unwrap_or(50.0) / 1000.0,
        },
        "screw_jam" => FaultKind::ScrewJam {
            at_rad: number("at_deg", 0.0, 1e6)?.map(f64::to_radians),
        },
        "missed_grasp" => {
            let s = at_step.unwrap_or(1);
            if !task.steps[s - 1]
                .motions
                .iter()
                .any(|m| matches!(m.motion, robotc_sema::ir::Motion::Close))
            {
                return Err(format!(
                    "step {s} does not close the gripper, so it has no grasp to miss"
                ));
            }
            FaultKind::MissedGrasp
        }
        _ => FaultKind::Operator {
            delay_s: number("delay_s", 0.0, 3600.0)?.unwrap_or(crate::process::OPERATOR_DELAY_S),
            force_n: number("force_n", 0.0, 10_000.0)?.unwrap_or(crate::process::OPERATOR_FORCE_N),
        },
    };
    Ok(Fault {
        line,
        at_step,
        kind,
    })
}
