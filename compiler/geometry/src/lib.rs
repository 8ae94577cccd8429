//! Pose math, robot and tool models (URDF), kinematics and collision queries: the one
//! geometry module used by both the verifier and the simulator, so "reachable" means the
//! same thing at compile time and at run time.
//!
//! # Map
//! * [`pose`] — the pose type ([`Pose`] = `Isometry3<f64>`, metres and radians) and every
//!   conversion to a vendor's form (quaternion `wxyz`, rotation vector, KUKA ABC, rpy).
//! * [`model`] — [`RobotModel`]: a serial chain read from URDF with urdf-rs, plus metadata
//!   (payload, flange frame, solver, configuration flags); the shipped models are embedded.
//! * [`kinematics`] — forward kinematics, Jacobian, manipulability of any chain.
//! * [`ik`] — closed-form IK written once per kinematic family and parameterised by the
//!   model (the UR family; ortho-parallel arms with a spherical wrist, OPW; the 7R S-R-S
//!   arms at a given arm angle), with all branches, a numeric solver for any other chain,
//!   and the typed outcome that separates a proof of unreachability from a numeric failure.
//! * [`contact`] — the guarded move's rule: overshoot past the nominal contact, a stop on
//!   the force change along the travel.
//! * [`path`] — linear moves checked sample by sample, joint-move interpolation.
//! * [`collision`] — [`CollisionWorld`]: links, tool and held object against obstacles and
//!   the robot itself, with parry3d.
//! * [`tool`] — tool models (TCP, mass, centre of gravity, shapes, I/O names).
//!
//! # Why nalgebra 0.34 with parry3d 0.25
//! parry3d releases from 0.26 on are built on glam; 0.25 is the last one built on nalgebra,
//! and it uses the same nalgebra 0.34 as our kinematics. Pinning that pair gives the crate
//! one math type system: a link pose from forward kinematics goes into a collision query as
//! the same `Isometry3` (cast to parry's `f32`), with no conversion layer to maintain or to
//! get wrong. The cost is staying on an older parry3d; moving to glam later means replacing
//! the few lines in [`collision`] that call parry, nothing else.
//!
//! # Invariants
//! * Loading never panics: a malformed URDF or metadata file is a [`ModelError`].
//! * Every IK solution returned is within limits and re-checked by forward kinematics.
//! * `Unreachable` is only ever returned with a proof; numeric failure is
//!   `NoSolutionFound`.
//! * Everything is deterministic and portable: the trigonometry is the `libm` crate's,
//!   the same bits on every platform, and the numeric solver's restarts come from a seeded
//!   generator ([`rng::SplitMix64`]).

pub mod collision;
pub mod contact;
pub mod digest;
pub mod ik;
pub mod kinematics;
pub mod mesh;
pub mod path;
pub mod pose;
pub mod rng;
pub mod robot_model;
pub mod speeds;
pub mod tool;

pub use collision::{
    penetration_depth, Attached, CollisionWorld, Contact, Obstacles, PartId, PathContact,
    Primitive, Refined,
};
pub use ik::{
    nearest_solution, turn_variants, Configuration, IkOptions, IkOutcome, JointSolution,
    JointValues, Unreachable,
};
pub use kinematics::KinError;
pub use path::{
    check_linear_move, check_linear_move_collision_free, check_linear_move_collision_free_after,
    interpolate_joint_move, joint_move_duration, joint_move_duration_with, JointPath, LastLinear,
    LinearMoveError, LinearMoveFailure, LinearMoveOptions,
};
pub use pose::Pose;
pub use robot_model::{shipped_robot_names, ModelError, RobotModel, UserRobot};
pub use tool::{shipped_tool_names, ToolModel};
