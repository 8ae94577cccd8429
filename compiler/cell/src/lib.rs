//! The cell in space, for every pass that needs it: where each object is as a task
//! proceeds and what shape it has ([`poses`]), whether a world state is physically valid
//! ([`physics`]), and the shipped robot and tool models as sema's catalog ([`catalog`]).
//!
//! Invariant: one definition of where things are. The verifier, the simulator, the code
//! generator and the scene view compose object poses and shapes only through this crate.

mod catalog;
/// Physical validity of a world state (support, stability, overlaps, regions).
pub mod physics;
/// Object poses and shapes in the cell as a task proceeds.
pub mod poses;

pub use catalog::ShippedCatalog;
