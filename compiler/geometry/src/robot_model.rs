//! Robot models: a serial chain read from URDF, plus the metadata a URDF cannot say (rated
//! payload, the vendor's name for the flange frame, which closed-form solver applies, the
//! configuration flags the vendor's controller uses).
//!
//! Architecture invariant: a [`RobotModel`] is immutable and fully validated when it exists.
//! Loading never panics; a malformed URDF or metadata file is a [`ModelError`] that says
//! what is wrong and where.

use crate::collision::{LinkShape, Primitive};
use crate::pose::{self, Pose};
use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// What went wrong while loading a robot or tool model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// Which model or file the error is about.
    pub source: String,
    /// What is wrong, in a sentence.
    pub message: String,
    /// The code of a link's mesh that cannot be used (E0730–E0737); `None` for every other
    /// fault of the model.
    pub mesh_code: Option<robotc_diagnostics::registry::Code>,
}

impl ModelError {
    pub(crate) fn new(source: impl Into<String>, message: impl Into<String>) -> Self {
        ModelError {
            source: source.into(),
            message: message.into(),
            mesh_code: None,
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.source, self.message)
    }
}

impl std::error::Error for ModelError {}

/// A moving joint's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about the axis (rad).
    Revolute,
    /// Translation along the axis (m).
    Prismatic,
}

/// Position, velocity and acceleration limits of one joint, in rad (or m) and per second.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lowest position (−∞ for a continuous joint).
    pub lower: f64,
    /// Highest position (+∞ for a continuous joint).
    pub upper: f64,
    /// Maximum speed (rad/s or m/s).
    pub velocity: f64,
    /// Maximum acceleration used by the simulator (rad/s² or m/s²).
    pub acceleration: f64,
}

impl JointLimits {
    /// Whether `q` is within the position limits, allowing `tol` of rounding.
    pub fn contains(&self, q: f64, tol: f64) -> bool {
        q >= self.lower - tol && q <= self.upper + tol
    }

    /// A finite range to sample from: the limits, or ±π for a continuous joint.
    pub fn sampling_range(&self) -> (f64, f64) {
        let lo = if self.lower.is_finite() {
            self.lower
        } else {
            -std::f64::consts::PI
        };
        let hi = if self.upper.is_finite() {
            self.upper
        } else {
            std::f64::consts::PI
        };
        (lo, hi)
    }
}

/// One moving joint of the chain.
#[derive(Debug, Clone)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame in the parent body's frame (fixed joints before it folded in).
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits.
    pub limits: JointLimits,
}

/// A rigid body of the chain: the base (body 0) or what joint `i` moves (body `i + 1`),
/// with every link fixed to it merged in.
#[derive(Debug, Clone)]
pub struct Body {
    /// The URDF name of the body's main link.
    pub link: String,
    /// The name diagnostics use: the link name without a `_link` suffix ("forearm").
    pub display_name: String,
    /// Collision shapes in the body's frame.
    pub shapes: Vec<LinkShape>,
    /// Mass (kg), 0 when the URDF gives none.
    pub mass: f64,
}

/// Which closed-form solver applies, with its geometric parameters (metres, radians).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SolverSpec {
    /// No closed form: the numeric solver only.
    Numeric,
    /// The Universal Robots geometry: three parallel middle axes, DH parameters as published.
    Ur {
        /// DH d1.
        d1: f64,
        /// DH a2 (negative for UR).
        a2: f64,
        /// DH a3 (negative for UR).
        a3: f64,
        /// DH d4.
        d4: f64,
        /// DH d5.
        d5: f64,
        /// DH d6.
        d6: f64,
    },
    /// An ortho-parallel arm with a spherical wrist (OPW: ABB, KUKA KR, Fanuc, …), in the
    /// parametrisation of Brandstötter, Angerer and Hofbaur (2014): shoulder offset `a1`,
    /// elbow offset `a2`, lateral offset `b`, lengths `c1..c4`. Vendor joint `i` relates to
    /// the solver's angle by `θ_solver = signs[i]·θ_vendor + offsets_rad[i]` (the solver's
    /// zero has the arm straight up).
    #[serde(alias = "spherical_wrist")]
    Opw {
        /// Shoulder offset.
        a1: f64,
        /// Elbow (axis 3 to axis 4) offset.
        a2: f64,
        /// Lateral offset.
        b: f64,
        /// Height of axis 2.
        c1: f64,
        /// Lower arm length.
        c2: f64,
        /// Upper arm length to the wrist centre.
        c3: f64,
        /// Wrist centre to flange.
        c4: f64,
        /// Joint zero offsets between the vendor's and the solver's angles.
        offsets_rad: [f64; 6],
        /// Joint directions between the vendor's and the solver's angles (±1).
        #[serde(default = "plus_six")]
        signs: [f64; 6],
    },
    /// A 7R arm with a spherical shoulder, an elbow and a spherical wrist (S-R-S: the KUKA
    /// LBR), axes z-y-z-y-z-y-z with the arm straight up at zero; solved in closed form at a
    /// given arm angle. `θ_solver = signs[i]·θ_vendor`.
    Srs {
        /// Base to shoulder (axes 1 and 2 meet there).
        d_bs: f64,
        /// Shoulder to elbow (axis 4).
        d_se: f64,
        /// Elbow to wrist (axes 5, 6 and 7 meet there).
        d_ew: f64,
        /// Wrist to flange.
        d_wf: f64,
        /// Joint directions between the vendor's and the solver's angles (±1).
        signs: [f64; 7],
    },
}

fn plus_six() -> [f64; 6] {
    [1.0; 6]
}

/// Which vendor's configuration flags a solution carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConfigurationKind {
    /// Universal Robots: shoulder, elbow, wrist.
    Ur,
    /// ABB confdata: cf1, cf4, cf6, cfx.
    Abb,
    /// KUKA LBR (Sunrise): status, turn, redundancy angle E1.
    KukaLbr,
    /// A user's robot: only the joint signs.
    Generic,
}

/// What a URDF cannot say about a robot. Shipped models carry a JSON file of this shape next
/// to their URDF; a user's URDF gets [`RobotInfo::for_user_urdf`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotInfo {
    /// Model name used in programs (`abb_irb140`).
    pub name: String,
    /// Human name ("ABB IRB 140-6/0.8").
    pub display_name: String,
    /// Vendor.
    pub vendor: String,
    /// The URDF link that is the flange.
    pub flange_link: String,
    /// The vendor's name for the flange frame (`tool0`).
    pub flange_frame: String,
    /// The vendor's name for the base frame.
    pub base_frame: String,
    /// Rated payload (kg) at the flange.
    pub rated_payload_kg: f64,
    /// The vendor's published reach (m).
    pub reach_m: f64,
    /// Robot mass (kg).
    pub mass_kg: f64,
    /// Per-joint acceleration limits for the simulator.
    pub acceleration_limits_rad_s2: Vec<f64>,
    /// A comfortable configuration away from singularities (degrees), the default IK seed.
    pub home_deg: Vec<f64>,
    /// Which configuration flags to compute.
    pub configuration: ConfigurationKind,
    /// Which IK solver applies.
    pub solver: SolverSpec,
    /// How the robot senses contact forces (`tcp_force_torque_sensor`,
    /// `joint_torque_sensors`), or `None`: it cannot make force-guarded moves or wait for a
    /// force.
    #[serde(default)]
    pub force_sensing: Option<String>,
    /// Below this Yoshikawa manipulability a configuration counts as singular.
    pub singularity_manipulability: f64,
    /// Pairs of bodies (display names) that may touch by design.
    #[serde(default)]
    pub allowed_collision_pairs: Vec<(String, String)>,
    /// Where every figure comes from.
    #[serde(default)]
    pub sources: HashMap<String, String>,
}

impl RobotInfo {
    /// Metadata for a user's URDF without a metadata file: no payload rating, numeric IK,
    /// generic configuration flags.
    pub fn for_user_urdf(name: &str, flange_link: &str, dof: usize) -> Self {
        RobotInfo {
            name: name.to_string(),
            display_name: name.to_string(),
            vendor: "user".to_string(),
            flange_link: flange_link.to_string(),
            flange_frame: flange_link.to_string(),
            base_frame: "URDF root link".to_string(),
            rated_payload_kg: f64::INFINITY,
            reach_m: f64::NAN,
            mass_kg: f64::NAN,
            acceleration_limits_rad_s2: vec![f64::INFINITY; dof],
            home_deg: vec![0.0; dof],
            configuration: ConfigurationKind::Generic,
            solver: SolverSpec::Numeric,
            force_sensing: None,
            singularity_manipulability: 1e-4,
            allowed_collision_pairs: Vec::new(),
            sources: HashMap::new(),
        }
    }
}

/// What a program's declaration says about a user's URDF robot (see
/// [`RobotModel::from_user_urdf`]).
#[derive(Debug, Clone, Copy)]
pub struct UserRobot<'a> {
    /// The model's name in messages (the file as written).
    pub name: &'a str,
    /// The vendor as the shipped models spell it ("Universal Robots", "ABB", "KUKA").
    pub vendor: &'a str,
    pub flange: Option<&'a str>,
    pub payload_kg: Option<f64>,
    /// URDF joint values (rad).
    pub home_rad: Option<&'a [f64]>,
}

/// A validated serial robot.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// Metadata.
    pub info: RobotInfo,
    /// Moving joints, base to flange.
    pub joints: Vec<Joint>,
    /// Bodies: `bodies[0]` is the base, `bodies[i + 1]` is moved by `joints[i]`.
    pub bodies: Vec<Body>,
    /// Flange frame in the last body's frame.
    pub flange_offset: Pose,
    /// Things the loader simplified (off-chain joints frozen…).
    pub notes: Vec<String>,
    /// A point fixed in the base frame from which the flange can be at most `reach_bound`
    /// away, whatever the joints do (a proof of unreachability when exceeded).
    pub(crate) reach_centre: Vector3<f64>,
    pub(crate) reach_bound: f64,
    /// `joints` and `flange_offset` folded for the fast forward kinematics of the hot paths
    /// (built once at load; the model is immutable afterwards).
    pub(crate) folded: crate::kinematics::FoldedChain,
    /// A digest of everything above but the notes, made once at load (the model is
    /// immutable afterwards, as `folded` already assumes): a memo key's stand-in for it.
    digest: u128,
}

/// One shipped robot: its name, URDF and metadata, embedded.
macro_rules! shipped {
    ($($name:literal),* $(,)?) => {
        &[$((
            $name,
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../stdlib/robots/", $name, ".urdf")),
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../stdlib/robots/", $name, ".json")),
        )),*]
    };
}

/// The robots that ship with the compiler, embedded so the binary works from any directory
/// (sorted by name; docs/robots.md lists them with their sources).
const SHIPPED: &[(&str, &str, &str)] = shipped!(
    "abb_irb120",
    "abb_irb1200",
    "abb_irb140",
    "abb_irb1600",
    "abb_irb2600",
    "abb_irb4600",
    "kuka_iiwa14",
    "kuka_iiwa7",
    "kuka_med14",
    "kuka_med7",
    "ur10e",
    "ur16e",
    "ur20",
    "ur30",
    "ur3e",
    "ur5e",
);

/// The lowest joint acceleration limit (rad/s²) of the shipped models of `vendor` (as
/// their metadata spells it), or of all of them when it has none.
fn vendor_acceleration_floor(vendor: &str) -> f64 {
    let lowest = |of_vendor: bool| {
        SHIPPED
            .iter()
            .filter_map(|(_, _, meta)| serde_json::from_str::<RobotInfo>(meta).ok())
            .filter(|i| !of_vendor || i.vendor == vendor)
            .flat_map(|i| i.acceleration_limits_rad_s2)
            .fold(f64::INFINITY, f64::min)
    };
    let v = lowest(true);
    if v.is_finite() {
        v
    } else {
        lowest(false)
    }
}

/// Names of the shipped robot models, sorted.
pub fn shipped_robot_names() -> Vec<&'static str> {
    SHIPPED.iter().map(|(n, _, _)| *n).collect()
}

/// The shipped robot name closest to `name`, for a "did you mean" hint.
pub fn suggest_robot_name(name: &str) -> Option<&'static str> {
    suggest(name, &shipped_robot_names())
}

/// The candidate closest to `name` (the rule of `robotc_diagnostics::suggest`).
pub(crate) fn suggest(name: &str, candidates: &[&'static str]) -> Option<&'static str> {
    robotc_diagnostics::did_you_mean(name, candidates.iter().copied())
}

/// Each shipped robot as loaded the first time it was asked for: one `check` asks for its
/// robot's model six times (verification, the simulator's cross-check, code generation…),
/// and parsing the URDF cost 3.4 M instructions each time, 15 % of checking the palette
/// example (docs/performance.md).
static LOADED: [std::sync::OnceLock<Result<RobotModel, ModelError>>; SHIPPED.len()] =
    [const { std::sync::OnceLock::new() }; SHIPPED.len()];

impl RobotModel {
    /// Loads a shipped model by name ([`shipped_robot_names`]; parsed once per process, then
    /// copied).
    pub fn shipped(name: &str) -> Result<RobotModel, ModelError> {
        match SHIPPED.iter().position(|(n, _, _)| *n == name) {
            Some(i) => LOADED[i].get_or_init(|| Self::load_shipped(name)).clone(),
            None => Self::load_shipped(name),
        }
    }

    fn load_shipped(name: &str) -> Result<RobotModel, ModelError> {
        let (_, urdf, meta) = SHIPPED.iter().find(|(n, _, _)| *n == name).ok_or_else(|| {
            ModelError::new(
                name,
                format!(
                    "no shipped robot model of this name (known: {})",
                    shipped_robot_names().join(", ")
                ),
            )
        })?;
        let info: RobotInfo = serde_json::from_str(meta).map_err(|e| {
            ModelError::new(format!("{name}.json"), format!("invalid metadata: {e}"))
        })?;
        RobotModel::from_urdf_str_with_info(urdf, info)
    }

    /// Loads a user's URDF. The flange is the chain's tip link: the URDF must have exactly one
    /// leaf on a path of moving joints, or name it with [`RobotModel::from_urdf_str_with_info`].
    pub fn from_urdf_str(urdf: &str) -> Result<RobotModel, ModelError> {
        RobotModel::from_urdf_str_in(urdf, None)
    }

    /// [`RobotModel::from_urdf_str`] with the folder the URDF's relative mesh paths start
    /// from (`None`: the working directory).
    pub fn from_urdf_str_in(urdf: &str, base: Option<&Path>) -> Result<RobotModel, ModelError> {
        let robot = parse_urdf(urdf, "URDF")?;
        let tip = find_tip(&robot)?;
        let tree = Tree::new(&robot)?;
        let dof = tree.moving_joints_to(&robot, &tip)?;
        let info = RobotInfo::for_user_urdf(&robot.name, &tip, dof);
        RobotModel::build(&robot, info, base)
    }

    /// Loads a user's URDF file (see [`RobotModel::from_urdf_str`]).
    pub fn from_urdf_file(path: &Path) -> Result<RobotModel, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ModelError::new(
                path.display().to_string(),
                format!("cannot read the file: {e}"),
            )
        })?;
        RobotModel::from_urdf_str_in(&text, path.parent()).map_err(|mut e| {
            e.source = path.display().to_string();
            e
        })
    }

    /// Loads the URDF of a robot a program declares (`robot arm: urdf "…" { vendor …; … }`):
    /// the declaration's flange link (else the chain's only tip), payload and home. A robot
    /// in a program is held to more than one for `robotc kin`: what the loader would
    /// simplify is refused — a moving joint off the chain to the flange (the chain
    /// branches) — because the verifier would otherwise accept motions the real robot's
    /// body contradicts. Mesh collisions are loaded as convex hulls (relative to the URDF's
    /// folder, or `package://`), and a mesh that cannot be used is an error with its code.
    pub fn from_user_urdf(
        text: &str,
        source: &str,
        user: &UserRobot,
    ) -> Result<RobotModel, ModelError> {
        let robot = parse_urdf(text, source)?;
        let tip = match user.flange {
            Some(f) => {
                if !robot.links.iter().any(|l| l.name == f) {
                    let links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
                    return Err(ModelError::new(
                        source,
                        format!(
                            "it has no link `{f}` for the flange (its links: {})",
                            links.join(", ")
                        ),
                    ));
                }
                f.to_string()
            }
            None => find_tip(&robot)?,
        };
        let tree = Tree::new(&robot)?;
        let dof = tree.moving_joints_to(&robot, &tip)?;
        let mut info = RobotInfo::for_user_urdf(user.name, &tip, dof);
        info.vendor = user.vendor.to_string();
        // A URDF has no acceleration limits: the lowest of the vendor's shipped arms, a
        // figure its controllers take on every joint (of every arm, for an unknown vendor).
        info.acceleration_limits_rad_s2 = vec![vendor_acceleration_floor(user.vendor); dof];
        if let Some(kg) = user.payload_kg {
            info.rated_payload_kg = kg;
        }
        if let Some(home) = user.home_rad {
            if home.len() != dof {
                return Err(ModelError::new(
                    source,
                    format!(
                        "`home` gives {} joint values; the chain to `{tip}` has {dof} joints",
                        home.len()
                    ),
                ));
            }
            info.home_deg = home.iter().map(|q| q.to_degrees()).collect();
        }
        let model =
            RobotModel::build(&robot, info, Path::new(source).parent()).map_err(|mut e| {
                e.source = source.to_string();
                e
            })?;
        if let Some(note) = model.notes.first() {
            return Err(ModelError::new(source, note.clone()));
        }
        if let Some(j) = model.joints.iter().find(|j| !j.limits.velocity.is_finite()) {
            return Err(ModelError::new(
                source,
                format!(
                    "joint `{}` has no velocity limit (`<limit velocity=\"…\"/>`): the controller's speeds and the cycle time need one",
                    j.name
                ),
            ));
        }
        model.check_joints(&model.home()).map_err(|e| {
            ModelError::new(
                source,
                format!("its home configuration is not allowed: {e}"),
            )
        })?;
        Ok(model)
    }

    /// Loads a URDF with its metadata; checks that the metadata fits the chain (joint count,
    /// and that a closed-form solver's parameters reproduce the URDF's kinematics).
    pub fn from_urdf_str_with_info(urdf: &str, info: RobotInfo) -> Result<RobotModel, ModelError> {
        let robot = parse_urdf(urdf, &info.name)?;
        RobotModel::build(&robot, info, None)
    }

    /// The model of a parsed URDF; its meshes' relative paths start at `base`.
    fn build(
        robot: &urdf_rs::Robot,
        info: RobotInfo,
        base: Option<&Path>,
    ) -> Result<RobotModel, ModelError> {
        let src = info.name.clone();
        let tree = Tree::new(robot)?;
        let chain = tree.path_to(robot, &info.flange_link)?;
        let mut notes = Vec::new();

        // Walk the path root → flange, folding fixed joints into the next moving joint's
        // origin and into the flange offset.
        let mut joints = Vec::new();
        let mut bodies = vec![Body {
            link: tree.root.clone(),
            display_name: display_name(&tree.root),
            shapes: Vec::new(),
            mass: 0.0,
        }];
        let mut pending = Pose::identity();
        // Pose of each link (by name) in the frame of the body that carries it.
        let mut link_in_body: HashMap<String, (usize, Pose)> = HashMap::new();
        link_in_body.insert(tree.root.clone(), (0, Pose::identity()));
        for &ji in &chain {
            let j = &robot.joints[ji];
            let origin = urdf_pose(&j.origin);
            match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    pending *= origin;
                    let body = bodies.len() - 1;
                    link_in_body.insert(j.child.link.clone(), (body, pending));
                }
                urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic => {
                    if j.mimic.is_some() {
                        return Err(ModelError::new(
                            &src,
                            format!("joint `{}` on the arm's chain mimics another joint; mimic joints are only supported off the chain", j.name),
                        ));
                    }
                    let axis_v = Vector3::from(j.axis.xyz.0);
                    let norm = axis_v.norm();
                    if !(norm.is_finite() && norm > 1e-9) {
                        return Err(ModelError::new(&src, format!("joint `{}` has a zero or invalid axis", j.name)));
                    }
                    let kind = if j.joint_type == urdf_rs::JointType::Prismatic {
                        JointKind::Prismatic
                    } else {
                        JointKind::Revolute
                    };
                    let (lower, upper) = if j.joint_type == urdf_rs::JointType::Continuous {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        (j.limit.lower, j.limit.upper)
                    };
                    if lower.is_nan() || upper.is_nan() || lower > upper {
                        return Err(ModelError::new(
                            &src,
                            format!("joint `{}` has lower limit {lower} above upper limit {upper}", j.name),
                        ));
                    }
                    let idx = joints.len();
                    let acceleration = info.acceleration_limits_rad_s2.get(idx).copied().unwrap_or(f64::INFINITY);
                    let velocity = if j.limit.velocity > 0.0 { j.limit.velocity } else { f64::INFINITY };
                    joints.push(Joint {
                        name: j.name.clone(),
                        kind,
                        origin: pending * origin,
                        axis: Unit::new_normalize(axis_v),
                        limits: JointLimits {
                            lower,
                            upper,
                            velocity,
                            acceleration,
                        },
                    });
                    pending = Pose::identity();
                    bodies.push(Body {
                        link: j.child.link.clone(),
                        display_name: display_name(&j.child.link),
                        shapes: Vec::new(),
                        mass: 0.0,
                    });
                    link_in_body.insert(j.child.link.clone(), (bodies.len() - 1, Pose::identity()));
                }
                ref other => {
                    return Err(ModelError::new(
                        &src,
                        format!("joint `{}` is of type {other:?}; only revolute, continuous, prismatic and fixed joints are supported", j.name),
                    ))
                }
            }
        }
        let flange_offset = pending;
        if joints.is_empty() {
            return Err(ModelError::new(
                &src,
                "the chain to the flange has no moving joint",
            ));
        }

        // Links off the chain hang on some chain link through a subtree; freeze their joints
        // at zero (a gripper's fingers, a camera) and attach their shapes to that body.
        let on_chain: Vec<bool> = (0..robot.joints.len())
            .map(|i| chain.contains(&i))
            .collect();
        let mut frontier: Vec<String> = link_in_body.keys().cloned().collect();
        while let Some(link) = frontier.pop() {
            for (ji, j) in robot.joints.iter().enumerate() {
                if on_chain[ji] || j.parent.link != link || link_in_body.contains_key(&j.child.link)
                {
                    continue;
                }
                let (body, at) = link_in_body[&link];
                if j.joint_type != urdf_rs::JointType::Fixed {
                    notes.push(format!(
                        "joint `{}` is not on the chain to the flange; it is frozen at 0",
                        j.name
                    ));
                }
                link_in_body.insert(j.child.link.clone(), (body, at * urdf_pose(&j.origin)));
                frontier.push(j.child.link.clone());
            }
        }

        for link in &robot.links {
            let Some(&(body, at)) = link_in_body.get(&link.name) else {
                continue;
            };
            bodies[body].mass += link.inertial.mass.value.max(0.0);
            for (k, c) in link.collision.iter().enumerate() {
                let name = c
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{}#{k}", link.name));
                match Primitive::from_urdf(&c.geometry) {
                    Ok(Some(primitive)) => {
                        primitive.validate().map_err(|m| {
                            ModelError::new(
                                &src,
                                format!("collision `{name}` of link `{}`: {m}", link.name),
                            )
                        })?;
                        bodies[body].shapes.push(LinkShape {
                            name,
                            primitive,
                            pose: at * urdf_pose(&c.origin),
                        })
                    }
                    // A mesh collides as its convex hull (crate::mesh), placed by the
                    // collision's origin; its frame is its bounding box's centre.
                    Ok(None) => {
                        let urdf_rs::Geometry::Mesh { filename, scale } = &c.geometry else {
                            continue;
                        };
                        let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
                        let solid = crate::mesh::resolve_urdf_mesh(filename, base)
                            .and_then(|path| {
                                crate::mesh::load_solid(
                                    &path,
                                    scale,
                                    crate::mesh::MeshCollision::Hull,
                                )
                            })
                            .map_err(|e| ModelError {
                                source: src.clone(),
                                message: format!("collision `{name}` of link `{}`: {e}", link.name),
                                mesh_code: Some(e.code),
                            })?;
                        let centre = nalgebra::Translation3::from(solid.centre);
                        bodies[body].shapes.push(LinkShape {
                            name,
                            primitive: Primitive::Mesh(crate::collision::MeshShape(solid)),
                            pose: at * urdf_pose(&c.origin) * centre,
                        })
                    }
                    Err(m) => {
                        return Err(ModelError::new(
                            &src,
                            format!("collision `{name}` of link `{}`: {m}", link.name),
                        ))
                    }
                }
            }
        }

        let dof = joints.len();
        if info.home_deg.len() != dof {
            return Err(ModelError::new(
                &src,
                format!(
                    "metadata home_deg has {} values, the chain has {dof} joints",
                    info.home_deg.len()
                ),
            ));
        }
        let (reach_centre, reach_bound) = reach_bound(&joints, &flange_offset);
        let folded = crate::kinematics::FoldedChain::new(&joints, &flange_offset);
        let mut model = RobotModel {
            folded,
            info,
            joints,
            bodies,
            flange_offset,
            notes,
            reach_centre,
            reach_bound,
            digest: 0,
        };
        model.check_solver()?;
        model.digest = model.content_digest();
        Ok(model)
    }

    /// The digest of the model (see its field).
    pub fn digest(&self) -> u128 {
        self.digest
    }

    /// Its metadata, joints and flange by their debug text (every number printed so it
    /// reads back to the same bits), its bodies by their shapes and masses.
    fn content_digest(&self) -> u128 {
        let mut d = crate::digest::Digest::new("robot model");
        // The data sheets' sources are a map (printed in no fixed order) and change no
        // answer.
        let info = RobotInfo {
            sources: Default::default(),
            ..self.info.clone()
        };
        d.str(&format!("{:?}", (&info, &self.joints, &self.flange_offset)));
        d.u64(self.bodies.len() as u64);
        for b in &self.bodies {
            d.str(&b.link).f64(b.mass).shapes(&b.shapes);
        }
        d.finish()
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Model name.
    pub fn name(&self) -> &str {
        &self.info.name
    }

    /// The home configuration (rad).
    pub fn home(&self) -> Vec<f64> {
        self.info.home_deg.iter().map(|d| d.to_radians()).collect()
    }

    /// A uniform random configuration within the joints' sampling ranges
    /// ([`JointLimits::sampling_range`]), deterministic for a given generator state.
    pub fn random_joints(&self, rng: &mut crate::rng::SplitMix64) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| {
                let (lo, hi) = j.limits.sampling_range();
                rng.range(lo, hi)
            })
            .collect()
    }

    /// Whether every joint is within its limits (with `tol` of rounding).
    pub fn within_limits(&self, q: &[f64], tol: f64) -> bool {
        q.len() == self.dof()
            && self
                .joints
                .iter()
                .zip(q)
                .all(|(j, v)| j.limits.contains(*v, tol))
    }

    /// The first joint outside its limits: (index, value).
    pub fn first_limit_violation(&self, q: &[f64], tol: f64) -> Option<(usize, f64)> {
        self.joints
            .iter()
            .zip(q)
            .enumerate()
            .find(|(_, (j, v))| !j.limits.contains(**v, tol))
            .map(|(i, (_, v))| (i, *v))
    }

    /// A proven bound: the flange stays within `bound` metres of `centre` (base frame).
    /// The arm's reach (m): the vendor's published figure, else the bound of the chain.
    pub fn arm_reach_m(&self) -> f64 {
        if self.info.reach_m.is_finite() && self.info.reach_m > 0.0 {
            self.info.reach_m
        } else {
            self.reach_bound.max(1e-3)
        }
    }

    pub fn reach_sphere(&self) -> (Vector3<f64>, f64) {
        (self.reach_centre, self.reach_bound)
    }

    /// Index of a body by display or link name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies
            .iter()
            .position(|b| b.display_name == name || b.link == name)
    }

    fn check_solver(&mut self) -> Result<(), ModelError> {
        // A closed-form solver is only trusted if its parameters reproduce the URDF chain:
        // compare at a fixed set of configurations.
        if matches!(self.info.solver, SolverSpec::Numeric) {
            return Ok(());
        }
        let dof = if matches!(self.info.solver, SolverSpec::Srs { .. }) {
            7
        } else {
            6
        };
        if self.dof() != dof || self.joints.iter().any(|j| j.kind != JointKind::Revolute) {
            return Err(ModelError::new(
                &self.info.name,
                format!("this closed-form solver needs {dof} revolute joints"),
            ));
        }
        // The zero configuration, then a fixed pseudo-random set: the closed form's own
        // forward kinematics must be the URDF chain's.
        let mut rng = crate::rng::SplitMix64::new(0x0f1c_4ec6);
        for i in 0..32 {
            let q: Vec<f64> = (0..dof)
                .map(|_| if i == 0 { 0.0 } else { rng.range(-3.2, 3.2) })
                .collect();
            let urdf = self.fk_unchecked(&q);
            let closed = crate::ik::closed_form_fk(&self.info.solver, &q).ok_or_else(|| {
                ModelError::new(&self.info.name, "the solver parameters are invalid")
            })?;
            let (dp, da) = pose::distance(&urdf, &closed);
            if dp > 1e-9 || da > 1e-9 {
                return Err(ModelError::new(
                    &self.info.name,
                    format!(
                        "the closed-form solver's parameters do not match the URDF chain (at {q:?} the flange differs by {:.3} mm and {:.4}°)",
                        dp * 1000.0,
                        da.to_degrees()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The display name diagnostics use for a link: `forearm_link` → `forearm`.
fn display_name(link: &str) -> String {
    link.strip_suffix("_link").unwrap_or(link).to_string()
}

fn urdf_pose(p: &urdf_rs::Pose) -> Pose {
    pose::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

/// The mesh files a URDF's collisions name, resolved as the loader resolves them (relative
/// to `base`, the URDF's folder); those that cannot be resolved are left out. For the
/// fingerprint of what a verification depends on.
pub fn urdf_mesh_files(text: &str, base: Option<&Path>) -> Vec<std::path::PathBuf> {
    let Ok(robot) = urdf_rs::read_from_string(text) else {
        return Vec::new();
    };
    robot
        .links
        .iter()
        .flat_map(|l| &l.collision)
        .filter_map(|c| match &c.geometry {
            urdf_rs::Geometry::Mesh { filename, .. } => {
                crate::mesh::resolve_urdf_mesh(filename, base).ok()
            }
            _ => None,
        })
        .collect()
}

fn parse_urdf(text: &str, source: &str) -> Result<urdf_rs::Robot, ModelError> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| ModelError::new(source, format!("malformed URDF: {e}")))?;
    for j in &robot.joints {
        let nums = j
            .origin
            .xyz
            .0
            .iter()
            .chain(j.origin.rpy.0.iter())
            .chain(j.axis.xyz.0.iter());
        if nums.into_iter().any(|v| !v.is_finite()) {
            return Err(ModelError::new(
                source,
                format!("joint `{}` has a non-finite origin or axis", j.name),
            ));
        }
    }
    Ok(robot)
}

/// Parent/child structure of a URDF, checked to be a tree.
struct Tree {
    root: String,
    /// child link → index of the joint that carries it.
    parent_joint: HashMap<String, usize>,
}

impl Tree {
    fn new(robot: &urdf_rs::Robot) -> Result<Tree, ModelError> {
        let name = &robot.name;
        if robot.links.is_empty() {
            return Err(ModelError::new(name, "the URDF has no links"));
        }
        let mut links = std::collections::HashSet::new();
        for l in &robot.links {
            if !links.insert(l.name.as_str()) {
                return Err(ModelError::new(
                    name,
                    format!("link `{}` is defined twice", l.name),
                ));
            }
        }
        let mut parent_joint = HashMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            for l in [&j.parent.link, &j.child.link] {
                if !links.contains(l.as_str()) {
                    return Err(ModelError::new(
                        name,
                        format!(
                            "joint `{}` refers to link `{l}`, which is not defined",
                            j.name
                        ),
                    ));
                }
            }
            if parent_joint.insert(j.child.link.clone(), i).is_some() {
                return Err(ModelError::new(
                    name,
                    format!(
                        "link `{}` has two parent joints; a URDF must be a tree",
                        j.child.link
                    ),
                ));
            }
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_joint.contains_key(*l))
            .collect();
        match roots.as_slice() {
            [root] => {
                let tree = Tree {
                    root: root.to_string(),
                    parent_joint,
                };
                // Every link must reach the root (no cycles).
                for l in &robot.links {
                    tree.path_to(robot, &l.name)?;
                }
                Ok(tree)
            }
            [] => Err(ModelError::new(
                name,
                "every link has a parent: the joints form a cycle",
            )),
            many => Err(ModelError::new(
                name,
                format!(
                    "the URDF has several root links ({}); it must have one",
                    many.join(", ")
                ),
            )),
        }
    }

    /// Joint indices from the root to `link`.
    fn path_to(&self, robot: &urdf_rs::Robot, link: &str) -> Result<Vec<usize>, ModelError> {
        if !robot.links.iter().any(|l| l.name == link) {
            return Err(ModelError::new(
                &robot.name,
                format!("the flange link `{link}` is not defined in the URDF"),
            ));
        }
        let mut path = Vec::new();
        let mut cur = link.to_string();
        while let Some(&ji) = self.parent_joint.get(&cur) {
            if path.len() > robot.joints.len() {
                return Err(ModelError::new(&robot.name, "the joints form a cycle"));
            }
            path.push(ji);
            cur = robot.joints[ji].parent.link.clone();
        }
        path.reverse();
        Ok(path)
    }

    fn moving_joints_to(&self, robot: &urdf_rs::Robot, link: &str) -> Result<usize, ModelError> {
        Ok(self
            .path_to(robot, link)?
            .iter()
            .filter(|&&i| robot.joints[i].joint_type != urdf_rs::JointType::Fixed)
            .count())
    }
}

/// The flange of a user's URDF: the leaf link with the most moving joints above it, if that
/// is unique.
fn find_tip(robot: &urdf_rs::Robot) -> Result<String, ModelError> {
    let tree = Tree::new(robot)?;
    let has_child: std::collections::HashSet<&str> = robot
        .joints
        .iter()
        .map(|j| j.parent.link.as_str())
        .collect();
    let mut best: Vec<(usize, usize, String)> = Vec::new();
    for l in robot
        .links
        .iter()
        .filter(|l| !has_child.contains(l.name.as_str()))
    {
        let path = tree.path_to(robot, &l.name)?;
        let moving = path
            .iter()
            .filter(|&&i| robot.joints[i].joint_type != urdf_rs::JointType::Fixed)
            .count();
        best.push((moving, path.len(), l.name.clone()));
    }
    best.sort_by(|a, b| b.0.cmp(&a.0).then(b.1.cmp(&a.1)));
    match best.as_slice() {
        [] => Err(ModelError::new(&robot.name, "the URDF has no leaf link")),
        [(m, _, _), ..] if *m == 0 => Err(ModelError::new(&robot.name, "the URDF has no moving joint")),
        [(m1, d1, a), (m2, d2, b), ..] if m1 == m2 && d1 == d2 => Err(ModelError::new(
            &robot.name,
            format!("the URDF has several tips with {m1} moving joints (`{a}`, `{b}`); say which link is the flange"),
        )),
        [(_, _, tip), ..] => Ok(tip.clone()),
    }
}

/// A proven bound on where the flange can be. Joint origins that lie on every earlier joint's
/// axis are fixed points of the base frame; from the last such point, the flange is at most
/// the sum of the distances between consecutive joint origins (plus prismatic travel) away.
fn reach_bound(joints: &[Joint], flange: &Pose) -> (Vector3<f64>, f64) {
    // Joint origins in the base frame at zero, and axes in the base frame.
    let mut t = Pose::identity();
    let mut origins = Vec::new();
    let mut axes = Vec::new();
    for j in joints {
        t *= j.origin;
        origins.push(t.translation.vector);
        axes.push(t.rotation * j.axis.into_inner());
    }
    let flange_pos = (t * flange).translation.vector;
    // The centre: the last joint origin that lies on the axes of all revolute joints before
    // it (and before it no prismatic joint), so that it never moves.
    let mut centre_idx = 0;
    'outer: for k in 1..joints.len() {
        for i in 0..k {
            if joints[i].kind == JointKind::Prismatic {
                break 'outer;
            }
            let d = origins[k] - origins[i];
            if d.cross(&axes[i]).norm() > 1e-12 {
                break 'outer;
            }
        }
        centre_idx = k;
    }
    let centre = if joints[0].kind == JointKind::Prismatic {
        // Nothing is fixed: fall back to the base origin with the whole chain length.
        Vector3::zeros()
    } else {
        origins[centre_idx]
    };
    let start = if joints[0].kind == JointKind::Prismatic {
        0
    } else {
        centre_idx
    };
    let mut bound = if start == 0 && joints[0].kind == JointKind::Prismatic {
        origins[0].norm()
    } else {
        0.0
    };
    for k in start..joints.len() {
        let next = if k + 1 < joints.len() {
            origins[k + 1]
        } else {
            flange_pos
        };
        bound += (next - origins[k]).norm();
        if joints[k].kind == JointKind::Prismatic {
            let (lo, hi) = (joints[k].limits.lower, joints[k].limits.upper);
            bound += lo.abs().max(hi.abs());
        }
    }
    (centre, bound)
}
