//! Scene views of robotc programs (docs/view.md).
//!
//! * [`doc`] — the cell and each task's verified plan, replayed motion by motion, as a
//!   JSON document (robot chain and shapes, objects, slots, regions, joint frames, TCP
//!   paths per move kind, gripper markers, object tracks, the first failed target).
//! * [`svg`] — deterministic top and side views of that document.
//! * [`html`] — the self-contained viewer pages (renderer and scripts inlined).
//!
//! Invariants: pure (no IO); the plan shown is the verifier's — joint solutions come from
//! the verified IR, object poses are composed with `robotc_cell::poses`, and the page
//! checks its own forward kinematics against the verified TCP of every motion.

pub mod doc;
pub mod html;
pub mod svg;

pub use doc::{
    cell_view, plan_view, plan_view_owned, plan_views, plan_views_owned, view_doc, PlanView,
    Replay, RobotSetup, ViewDoc, MAX_PREVIEW_PATHS,
};
