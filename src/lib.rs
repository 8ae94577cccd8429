//! The robotc driver: loads files (the only IO of the compiler), supplies the robot and tool
//! catalog from the geometry crate, and runs the pipeline. The CLI, the language server and
//! the tests all go through [`driver`].

pub mod driver;
pub mod editor;
pub mod report;
