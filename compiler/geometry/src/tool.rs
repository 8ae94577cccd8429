//! Tool models: a small URDF (the mount link is the robot's flange frame, a link named
//! `tcp` is the tool centre point, collision primitives and inertials on the links) plus a
//! JSON file with what URDF cannot say (vendor, I/O signal names, sources).

use crate::collision::{Attached, LinkShape, Primitive};
use crate::pose::{self, Pose};
use crate::robot_model::ModelError;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Metadata of a tool model (the JSON file next to its URDF).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ToolInfo {
    /// Name used in programs (`robotiq_hand_e`).
    pub name: String,
    /// Human name.
    pub display_name: String,
    /// Vendor, or "generic" for the project's own generic models.
    pub vendor: String,
    /// What the tool does: `parallel_gripper`, `screwdriver`, …
    pub kind: String,
    /// Named I/O signals by role (`close` → the output that closes the jaws).
    pub io: BTreeMap<String, String>,
    /// Jaw stroke (m), for grippers and holders: the narrowest and the widest object the
    /// jaws close on (`[min, max]`). `None`: the tool cannot hold anything.
    #[serde(default)]
    pub stroke_m: Option<[f64; 2]>,
    /// Grip force (N): the largest force the jaws press the object with. The tool holds an
    /// object by friction on its two jaws (docs/language.md, "What the tool can do").
    #[serde(default)]
    pub grip_force_n: Option<f64>,
    /// Whether the tool has a spindle (it can make `rotate`: a screwdriver, a nutrunner).
    #[serde(default)]
    pub spindle: bool,
    /// Where every figure comes from.
    #[serde(default)]
    pub sources: HashMap<String, String>,
}

/// A validated tool model.
#[derive(Debug, Clone)]
pub struct ToolModel {
    /// Metadata.
    pub info: ToolInfo,
    /// TCP in the flange frame.
    pub tcp: Pose,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of gravity in the flange frame (m).
    pub cog_m: Vector3<f64>,
    /// Collision shapes in the flange frame.
    pub shapes: Vec<LinkShape>,
}

const SHIPPED: &[(&str, &str, &str)] = &[
    (
        "iiwa_screwdriver",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../stdlib/tools/iiwa_screwdriver.urdf"
        )),
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../stdlib/tools/iiwa_screwdriver.json"
        )),
    ),
    (
        "pneumatic_gripper",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../stdlib/tools/pneumatic_gripper.urdf"
        )),
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../stdlib/tools/pneumatic_gripper.json"
        )),
    ),
    (
        "robotiq_hand_e",
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../stdlib/tools/robotiq_hand_e.urdf"
        )),
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../stdlib/tools/robotiq_hand_e.json"
        )),
    ),
];

/// Names of the shipped tool models, sorted.
pub fn shipped_tool_names() -> Vec<&'static str> {
    SHIPPED.iter().map(|(n, _, _)| *n).collect()
}

/// The shipped tool name closest to `name`, for a "did you mean" hint.
pub fn suggest_tool_name(name: &str) -> Option<&'static str> {
    crate::robot_model::suggest(name, &shipped_tool_names())
}

/// Each shipped tool as loaded the first time it was asked for: the simulator asks for the
/// gripper's model at every open and close, and parsing its URDF each time cost more
/// than simulating the motion (docs/performance.md).
static LOADED: [std::sync::OnceLock<Result<ToolModel, ModelError>>; SHIPPED.len()] =
    [const { std::sync::OnceLock::new() }; SHIPPED.len()];

impl ToolModel {
    /// Loads a shipped tool by name (parsed once per process, then copied).
    pub fn shipped(name: &str) -> Result<ToolModel, ModelError> {
        match SHIPPED.iter().position(|(n, _, _)| *n == name) {
            Some(i) => LOADED[i].get_or_init(|| Self::load_shipped(name)).clone(),
            None => Self::load_shipped(name),
        }
    }

    fn load_shipped(name: &str) -> Result<ToolModel, ModelError> {
        let (_, urdf, meta) = SHIPPED.iter().find(|(n, _, _)| *n == name).ok_or_else(|| {
            ModelError::new(
                name,
                format!(
                    "no shipped tool model of this name (known: {})",
                    shipped_tool_names().join(", ")
                ),
            )
        })?;
        let info: ToolInfo = serde_json::from_str(meta).map_err(|e| {
            ModelError::new(format!("{name}.json"), format!("invalid metadata: {e}"))
        })?;
        if let Some([lo, hi]) = info.stroke_m {
            if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
                return Err(ModelError::new(
                    format!("{name}.json"),
                    format!("invalid stroke [{lo}, {hi}] m"),
                ));
            }
        }
        if let Some(f) = info.grip_force_n {
            if !(f.is_finite() && f > 0.0) {
                return Err(ModelError::new(
                    format!("{name}.json"),
                    format!("invalid grip force {f} N"),
                ));
            }
        }
        ToolModel::from_urdf_str(urdf, info)
    }

    /// Loads a tool URDF: every joint must be fixed, the root link is the flange frame, and
    /// a link named `tcp` must exist.
    pub fn from_urdf_str(urdf: &str, info: ToolInfo) -> Result<ToolModel, ModelError> {
        let src = info.name.clone();
        let robot = urdf_rs::read_from_string(urdf)
            .map_err(|e| ModelError::new(&src, format!("malformed URDF: {e}")))?;
        let children: std::collections::HashSet<&str> =
            robot.joints.iter().map(|j| j.child.link.as_str()).collect();
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !children.contains(l))
            .collect();
        let [root] = roots.as_slice() else {
            return Err(ModelError::new(
                &src,
                format!(
                    "a tool URDF needs exactly one root link, found {}",
                    roots.len()
                ),
            ));
        };
        let mut at: HashMap<String, Pose> = HashMap::new();
        at.insert(root.to_string(), Pose::identity());
        // Resolve link poses by repeated passes (tool URDFs are a handful of links).
        for _ in 0..=robot.joints.len() {
            for j in &robot.joints {
                if j.joint_type != urdf_rs::JointType::Fixed {
                    return Err(ModelError::new(&src, format!("joint `{}` of a tool must be fixed (moving fingers are modelled by the stroke)", j.name)));
                }
                if let Some(p) = at.get(&j.parent.link).copied() {
                    at.entry(j.child.link.clone())
                        .or_insert(p * pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
                }
            }
        }
        let tcp = *at
            .get("tcp")
            .ok_or_else(|| ModelError::new(&src, "the tool URDF has no link named `tcp`"))?;
        let mut mass = 0.0;
        let mut moment = Vector3::zeros();
        let mut shapes = Vec::new();
        for l in &robot.links {
            let Some(p) = at.get(&l.name) else {
                return Err(ModelError::new(
                    &src,
                    format!("link `{}` is not connected to the root", l.name),
                ));
            };
            let m = l.inertial.mass.value;
            if !(m.is_finite() && m >= 0.0) {
                return Err(ModelError::new(
                    &src,
                    format!("link `{}` has an invalid mass {m}", l.name),
                ));
            }
            mass += m;
            moment += (p * pose::from_xyz_rpy(l.inertial.origin.xyz.0, l.inertial.origin.rpy.0))
                .translation
                .vector
                * m;
            for (k, c) in l.collision.iter().enumerate() {
                let name = c.name.clone().unwrap_or_else(|| format!("{}#{k}", l.name));
                let prim = Primitive::from_urdf(&c.geometry)
                    .map_err(|m| ModelError::new(&src, m))?
                    .ok_or_else(|| {
                        ModelError::new(
                            &src,
                            format!("collision `{name}` is a mesh; tools need primitives"),
                        )
                    })?;
                prim.validate()
                    .map_err(|m| ModelError::new(&src, format!("collision `{name}`: {m}")))?;
                shapes.push(LinkShape {
                    name,
                    primitive: prim,
                    pose: p * pose::from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0),
                });
            }
        }
        let cog = if mass > 0.0 {
            moment / mass
        } else {
            Vector3::zeros()
        };
        Ok(ToolModel {
            info,
            tcp,
            mass_kg: mass,
            cog_m: cog,
            shapes,
        })
    }

    /// The tool as a collision attachment at the flange.
    pub fn attached(&self, name: &str) -> Attached {
        Attached {
            name: name.to_string(),
            shapes: self.shapes.clone(),
        }
    }
}
