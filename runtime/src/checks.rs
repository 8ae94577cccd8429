//! Which conditions to check when: a step's motions interleaved with the skills they come
//! from. A composite skill (`move` = `pick` + `place`) contributes the requires and ensures
//! of each skill it calls at the point where that skill begins and ends, so a fault during
//! the pick is reported against `pick`'s `ensures`, not only at the end of the `move`.

use robotc_sema::ir::{Step, Value};
use robotc_sema::model::{Program, SkillId, SkillStmt};

/// One point of a step's execution.
#[derive(Clone, Debug, PartialEq)]
pub enum Segment {
    /// A skill begins: check its `requires`.
    Enter { skill: SkillId, args: Vec<Value> },
    /// Execute this motion of the step (index into `Step::motions`).
    Motion(usize),
    /// A skill ends: establish its process facts and check its `ensures`.
    Exit { skill: SkillId, args: Vec<Value> },
}

/// The segments of a step. Lowering emits exactly one motion per primitive statement of
/// the skill bodies, in order; if the counts do not agree (a skill changed since the IR was
/// built), the step is checked as one skill around all its motions.
pub fn segments(p: &Program, step: &Step) -> Vec<Segment> {
    let flat = || {
        let mut out = Vec::with_capacity(step.motions.len() + 2);
        if let Some(sid) = p.skill_named(&step.skill) {
            out.push(Segment::Enter {
                skill: sid,
                args: step.args.clone(),
            });
        }
        out.extend((0..step.motions.len()).map(Segment::Motion));
        if let Some(sid) = p.skill_named(&step.skill) {
            out.push(Segment::Exit {
                skill: sid,
                args: step.args.clone(),
            });
        }
        out
    };
    let Some(sid) = p.skill_named(&step.skill) else {
        return flat();
    };
    let mut out = Vec::new();
    let mut next = 0;
    if expand(p, sid, &step.args, &mut next, &mut out, 0) && next == step.motions.len() {
        out
    } else {
        flat()
    }
}

fn expand(
    p: &Program,
    sid: SkillId,
    args: &[Value],
    next: &mut usize,
    out: &mut Vec<Segment>,
    depth: usize,
) -> bool {
    // Lowering rejects recursion; this bound only keeps a malformed program from looping.
    if depth > 32 {
        return false;
    }
    out.push(Segment::Enter {
        skill: sid,
        args: args.to_vec(),
    });
    for st in &p.skills[sid].body {
        match st {
            SkillStmt::Primitive(..) => {
                out.push(Segment::Motion(*next));
                *next += 1;
            }
            SkillStmt::Call(callee, terms, _) => {
                let sub: Vec<Value> = terms.iter().filter_map(|t| t.value(args)).collect();
                if !expand(p, *callee, &sub, next, out, depth + 1) {
                    return false;
                }
            }
        }
    }
    out.push(Segment::Exit {
        skill: sid,
        args: args.to_vec(),
    });
    true
}
