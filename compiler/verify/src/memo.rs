//! Per-step memo of geometric verification: a step whose inputs were verified before is
//! not verified again.
//!
//! A step's verification is a function of the verifier's constants (the program's cell,
//! skills and robot: the *fingerprint*), the state before it (joint values, every
//! object's pose and location in the scene, what is held and how, the last grasp, what
//! was learnt about goal-region samples) and the step itself without its spans and
//! without what verification writes (its skill, arguments, `any` choices, the worlds
//! before and after, its motions and failure reactions). The memo keys each verified
//! step by a 128-bit hash of all three and keeps what verification produced: the
//! motions' solutions, the region placement and the state after. So an edit re-verifies
//! from the first step whose inputs changed, and a step met again with the same inputs —
//! later in the same run (backtracking over `any` choices), in the next run of the
//! language server, after an undo in the REPL — is taken from the memo.
//!
//! Failed steps are not kept (their diagnostics name spans and are cheap: one step).
//! Entries not used by the last two complete runs are dropped, so the memo holds about
//! two versions of a program's steps.

use crate::{Snapshot, StepFailure, TaskVerifier};
use robotc_geometry::digest::Digest;
use robotc_sema::ir::{Motions, PoseRecord, Step};
use robotc_sema::model::Program;
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a verified step produced.
struct Entry {
    motions: Motions,
    region_choice: Option<PoseRecord>,
    after: Snapshot,
    last_grasp: Option<(usize, String)>,
    used: u64,
}

/// The memo tables of one session (a language server's document, a REPL session).
#[derive(Default)]
pub struct StepMemo {
    entries: RefCell<HashMap<u128, Entry>>,
    run: Cell<u64>,
    verified: Cell<usize>,
    reused: Cell<usize>,
}

impl StepMemo {
    pub fn new() -> StepMemo {
        StepMemo::default()
    }

    /// Steps verified (not taken from the memo) since the memo was made.
    pub fn verified(&self) -> usize {
        self.verified.get()
    }

    /// Steps taken from the memo since it was made.
    pub fn reused(&self) -> usize {
        self.reused.get()
    }

    /// Steps kept.
    pub fn len(&self) -> usize {
        self.entries.borrow().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub(crate) fn begin_run(&self) {
        self.run.set(self.run.get() + 1);
    }

    /// After a complete run: drops what neither it nor the run before used.
    pub(crate) fn end_run(&self) {
        let run = self.run.get();
        self.entries.borrow_mut().retain(|_, e| e.used + 1 >= run);
    }
}

/// What a verification run is given besides the program: the memo, the cancel flag.
#[derive(Clone, Copy, Default)]
pub struct Hooks<'a> {
    pub memo: Option<&'a StepMemo>,
    /// Set by another thread when the run's result is no longer wanted (the language
    /// server's next edit): the run stops before its next step.
    pub cancel: Option<&'a AtomicBool>,
}

impl Hooks<'_> {
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// The hooks of one run with the fingerprint of its program and robot.
#[derive(Clone, Copy)]
pub(crate) struct Run<'a> {
    pub hooks: Hooks<'a>,
    fingerprint: u128,
}

impl<'a> Run<'a> {
    /// No memo, no cancelling.
    pub fn none() -> Run<'a> {
        Run {
            hooks: Hooks::default(),
            fingerprint: 0,
        }
    }

    pub fn new(hooks: Hooks<'a>, p: &Program, robot_override: Option<&str>) -> Run<'a> {
        let fingerprint = match hooks.memo {
            Some(_) => fingerprint(p, robot_override),
            None => 0,
        };
        Run { hooks, fingerprint }
    }

    /// With a fingerprint computed before (a REPL session's program does not change).
    pub fn with_fingerprint(hooks: Hooks<'a>, fingerprint: u128) -> Run<'a> {
        Run { hooks, fingerprint }
    }

    /// The key of `step` verified from the verifier's state.
    fn key(&self, v: &mut TaskVerifier, step: &Step) -> u128 {
        let mut h = Digest::new("verified step");
        h.u128(self.fingerprint);
        for q in &v.q {
            h.f64(*q);
        }
        for pose in v.scene.poses() {
            h.pose(&pose);
        }
        let _ = h.write_fmt(format_args!("{:?}", v.scene.locs()));
        match &v.held {
            Some((o, rel)) => {
                h.u64(*o as u64 + 1).pose(rel);
            }
            None => {
                h.u64(0);
            }
        }
        match &v.last_grasp {
            Some((o, g)) => {
                let _ = write!(h, "{o} {g}");
            }
            None => {
                h.u64(0);
            }
        }
        let learnt = v.scene.take_region_priorities();
        let mut sorted: Vec<_> = learnt.iter().collect();
        sorted.sort();
        let _ = h.write_fmt(format_args!("{sorted:?}"));
        v.scene.set_region_priorities(learnt);
        // The step without its spans (serde skips them) and without what verification
        // writes (solutions, the region choice, rejected candidates).
        let nodes: Vec<_> = step.motions.iter().map(|n| (&n.motion, &n.skill)).collect();
        let inputs = (
            &step.skill,
            &step.args,
            &step.choices,
            &step.pre,
            &step.post,
            &step.reactions,
            nodes,
        );
        let _ = serde_json::to_writer(&mut h, &inputs);
        h.finish()
    }

    /// A verified step with this key: writes its results into `step` and returns the
    /// state after it.
    fn lookup(&self, key: u128, step: &mut Step) -> Option<(Snapshot, Option<(usize, String)>)> {
        let memo = self.hooks.memo?;
        let mut entries = memo.entries.borrow_mut();
        let e = entries.get_mut(&key)?;
        e.used = memo.run.get();
        let same_spans = e.motions.len() == step.motions.len()
            && e.motions
                .iter()
                .zip(&step.motions)
                .all(|(a, b)| a.span == b.span);
        if same_spans {
            step.motions = e.motions.clone();
        } else {
            for (to, from) in step.motions.make_mut().iter_mut().zip(e.motions.iter()) {
                to.solution.clone_from(&from.solution);
            }
        }
        step.region_choice.clone_from(&e.region_choice);
        memo.reused.set(memo.reused.get() + 1);
        Some((e.after.clone(), e.last_grasp.clone()))
    }

    /// Counts a step verified, and keeps its results when it succeeded.
    fn store(
        &self,
        key: Option<u128>,
        step: &Step,
        after: Option<(Snapshot, Option<(usize, String)>)>,
    ) {
        let Some(memo) = self.hooks.memo else { return };
        memo.verified.set(memo.verified.get() + 1);
        let (Some(key), Some((after, last_grasp))) = (key, after) else {
            return;
        };
        let entry = Entry {
            motions: step.motions.clone(),
            region_choice: step.region_choice.clone(),
            after,
            last_grasp,
            used: memo.run.get(),
        };
        memo.entries.borrow_mut().insert(key, entry);
    }
}

/// What a step's verification depends on besides the state and the step: the cell, the
/// skills, the robot as declared, the text of a user's URDF file and of every mesh file
/// (they can change while their declarations do not); the tasks are left out: they are the steps. Spans are in it, so
/// an edit before the cell's declarations starts a new memo; edits in tasks do not.
pub(crate) fn fingerprint(p: &Program, robot_override: Option<&str>) -> u128 {
    let mut h = Digest::new("verifier constants");
    // A user's URDF: its text and its meshes' (the declaration names only the file).
    let mut urdf = |path: &std::path::Path| {
        let text = std::fs::read(path).unwrap_or_default();
        h.bytes(&text);
        let meshes = robotc_geometry::robot_model::urdf_mesh_files(
            &String::from_utf8_lossy(&text),
            path.parent(),
        );
        for m in meshes {
            h.bytes(&std::fs::read(m).unwrap_or_default());
        }
    };
    for r in &p.robots {
        if let Some(u) = &r.urdf {
            urdf(&u.path);
        }
    }
    if let Some(path) = robot_override.filter(|o| o.ends_with(".urdf")) {
        urdf(std::path::Path::new(path));
    }
    // Objects' and kinds' mesh files (the program holds only their bounding boxes).
    let mesh_files = p
        .kinds
        .iter()
        .map(|k| &k.props)
        .chain(p.objects.iter().map(|o| &o.props))
        .filter_map(|props| props.mesh.as_ref());
    for m in mesh_files {
        h.bytes(&std::fs::read(&m.path).unwrap_or_default());
    }
    let _ = h.write_fmt(format_args!(
        "{:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
        p.cell_name,
        p.tolerance,
        p.planning_budget,
        p.kinds,
        p.objects,
        p.slots,
        p.regions,
        p.robots,
        p.skills,
        p.facts,
        p.initially,
        robot_override
    ));
    h.finish()
}

impl TaskVerifier<'_> {
    /// Verifies `step` from the current state, or takes it from the memo. A cancelled
    /// run skips its remaining steps (its caller discards the result).
    pub(crate) fn memo_step(&mut self, step: &mut Step) -> Result<(), StepFailure> {
        let run = self.incr;
        if run.hooks.cancelled() {
            return Ok(());
        }
        if run.hooks.memo.is_none() {
            return self.step(step);
        }
        let key = run.key(self, step);
        if let Some((after, last_grasp)) = run.lookup(key, step) {
            self.q = after.q;
            self.scene = after.scene;
            self.held = after.held;
            self.last_grasp = last_grasp;
            return Ok(());
        }
        let r = self.step(step);
        let after = r.is_ok().then(|| (self.save(), self.last_grasp.clone()));
        run.store(Some(key), step, after);
        r
    }
}
