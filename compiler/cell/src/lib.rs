//! The cell in space, for every pass that needs it: where each object is as a task
//! proceeds and what shape it has ([`poses`]), whether a world state is physically valid
//! ([`physics`]), the shipped robot and tool models as sema's catalog, the models a cell's
//! robot runs with ([`robot_models`]), the collision world of a step
//! ([`cell_collision_world`], [`involved_objects`], [`held_attached`]; a thread feed's
//! [`feed_collision_world`]) and the TCP pose a
//! motion target asks for ([`target_pose`]).
//!
//! Invariant: one definition of where things are. The verifier, the simulator, the code
//! generator and the scene view compose object poses and shapes only through this crate.

mod catalog;
/// Physical validity of a world state (support, stability, overlaps, regions).
pub mod physics;
/// Object poses and shapes in the cell as a task proceeds.
pub mod poses;

pub use catalog::ShippedCatalog;

use poses::Scene;
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::{CollisionWorld, Obstacles, PartId, RobotModel, ToolModel};
use robotc_sema::ir::{PoseRecord, Step, Target, Value};
use robotc_sema::model::{PoseValue, Program};

/// The models a cell robot is verified and simulated with: its robot model (or
/// `robot_override`, `--robot`) and its tool's shipped model, if the tool has one. The one
/// loader, for the verifier, the simulator, the REPL and the scene view; `Err` says why the
/// robot model cannot be loaded.
pub fn robot_models(
    robot: &robotc_sema::model::Robot,
    robot_override: Option<&str>,
) -> Result<(RobotModel, Option<ToolModel>), RobotError> {
    let name = robot_override.unwrap_or(&robot.model);
    let fail = |reason: String| RobotError::Model {
        name: name.to_string(),
        reason,
        span: robot.model_span,
        mesh_code: None,
    };
    // A path (`--robot cells/arm.urdf`) or the cell's own URDF robot is loaded from its
    // file with the declaration's settings; a name is a shipped model.
    let file = match (robot_override, &robot.urdf) {
        (Some(o), _) if o.ends_with(".urdf") => Some(std::path::PathBuf::from(o)),
        (Some(_), _) => None,
        (None, Some(u)) => Some(u.path.clone()),
        (None, None) => None,
    };
    let model = match file {
        Some(path) => {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| fail(format!("cannot read `{}`: {e}", path.display())))?;
            let u = robot.urdf.as_ref();
            let user = robotc_geometry::UserRobot {
                name,
                vendor: u.map_or("user", |u| u.vendor.display_name()),
                flange: u.and_then(|u| u.flange.as_deref()),
                payload_kg: u.and_then(|u| u.payload_kg),
                home_rad: u.and_then(|u| u.home_rad.as_deref()),
            };
            let model = RobotModel::from_user_urdf(&text, &path.display().to_string(), &user)
                .map_err(|e| RobotError::Model {
                    name: name.to_string(),
                    reason: e.message,
                    span: robot.model_span,
                    mesh_code: e.mesh_code,
                })?;
            if let Some(u) = u {
                let dof = model.dof();
                for (what, n) in [
                    ("joint_offsets", u.joint_offsets_rad.as_ref().map(Vec::len)),
                    ("joint_signs", u.joint_signs.as_ref().map(Vec::len)),
                ] {
                    if let Some(n) = n.filter(|n| *n != dof) {
                        return Err(fail(format!(
                            "`{what}` gives {n} values; the robot has {dof} joints"
                        )));
                    }
                }
            }
            model
        }
        None => RobotModel::shipped(name).map_err(|e| fail(e.to_string()))?,
    };
    let tool = robot
        .tool
        .as_ref()
        .and_then(|t| ToolModel::shipped(&t.model).ok());
    Ok((model, tool))
}

/// Why a program has no robot to verify, simulate or show with: a diagnostic (E0708) for
/// whoever asked, with the robot's model name as its place when there is one.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotError {
    /// The cell declares no robot.
    NoRobot,
    /// The cell declares several robots and none was chosen (`--robot`).
    SeveralRobots {
        /// The second robot's declaration.
        span: robotc_diagnostics::Span,
    },
    /// The robot's model (or `--robot`'s) cannot be loaded.
    Model {
        name: String,
        reason: String,
        /// The model name in the robot's declaration.
        span: robotc_diagnostics::Span,
        /// A link's mesh that cannot be used has its own code (E0730–E0737); else E0708.
        mesh_code: Option<robotc_diagnostics::registry::Code>,
    },
}

impl RobotError {
    /// The error as the diagnostic every command reports.
    pub fn diagnostic(&self) -> Diagnostic {
        match self {
            RobotError::NoRobot => Diagnostic::error(codes::NO_ROBOT, self.to_string(), None)
                .with_help("declare a robot in the cell: `robot arm: ur5e at [0, 0, 0] mm`"),
            RobotError::SeveralRobots { span } => {
                Diagnostic::error(codes::NO_ROBOT, self.to_string(), *span)
                    .with_help("remove the others, or choose one with `--robot`")
            }
            RobotError::Model {
                span, mesh_code, ..
            } => {
                let d = Diagnostic::error(
                    mesh_code.unwrap_or(codes::NO_ROBOT),
                    self.to_string(),
                    *span,
                );
                match *mesh_code {
                    Some(codes::MESH_PACKAGE) => d.with_help(
                        "pass the folder that holds the package: `--package-path DIR`",
                    ),
                    Some(_) => d.with_help(
                        "a URDF's mesh paths are relative to the URDF's folder (docs/robots.md, *Meshes*)",
                    ),
                    None => d,
                }
            }
        }
    }
}

impl std::fmt::Display for RobotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RobotError::NoRobot => f.write_str("the cell has no robot"),
            RobotError::SeveralRobots { .. } => {
                f.write_str("the cell has several robots; choose one with --robot")
            }
            RobotError::Model { name, reason, .. } => {
                write!(f, "robot model `{name}` cannot be loaded: {reason}")
            }
        }
    }
}

impl std::error::Error for RobotError {}

/// The collision world of a step: the robot with its tool, and every object that can be hit
/// (`objects`: object and its pose in the cell). Intended contacts are ignored pairs: tool
/// and held part against the objects the step touches (`involved`), and the robot's base
/// against what it stands on. Shared by the verifier and the runtime's path monitor, so
/// both test the same pairs.
pub fn cell_collision_world<'m>(
    p: &Program,
    model: &'m RobotModel,
    tool: Option<&ToolModel>,
    base: &Pose,
    objects: &[(usize, Pose)],
    involved: &[usize],
) -> (CollisionWorld<'m>, Vec<(PartId, PartId)>) {
    collision_world_touching(p, model, tool, base, objects, Touch::Step(involved))
}

/// The collision world of a thread feed (the TCP advancing by a screw's pitch while the
/// spindle turns): the one intended contact is the held screw inside what it is threaded
/// into (`partners`, [`thread_partners`]). The tool, the links and the screw against
/// everything else collide, the nut and its holder included, so a feed that drives the
/// tool onto the nut is found. Shared by the verifier and the runtime.
pub fn feed_collision_world<'m>(
    p: &Program,
    model: &'m RobotModel,
    tool: Option<&ToolModel>,
    base: &Pose,
    objects: &[(usize, Pose)],
    partners: &[usize],
) -> (CollisionWorld<'m>, Vec<(PartId, PartId)>) {
    collision_world_touching(p, model, tool, base, objects, Touch::Feed(partners))
}

/// What a screw is threaded into in a step: the objects it is fastened to before or after
/// it (a slot stands for its owner), the nut of `screw s into n`, the die of `unscrew b`.
pub fn thread_partners(p: &Program, step: &Step, screw: usize) -> Vec<usize> {
    let mut out: Vec<usize> = [&step.pre.facts, &step.post.facts]
        .into_iter()
        .flat_map(|facts| physics::fastenings(p, facts))
        .filter_map(|(a, b)| match (a == screw, b == screw) {
            (true, false) => Some(b),
            (false, true) => Some(a),
            _ => None,
        })
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The contacts a collision world allows on purpose, besides the robot's base on what it
/// stands on.
#[derive(Clone, Copy, Debug)]
pub enum Touch<'a> {
    /// A skill's motions: the tool and the held part may touch the objects the step
    /// touches ([`involved_objects`]): fingers and the grasped part, the part and its
    /// support at release.
    Step(&'a [usize]),
    /// A thread feed: only the held screw, and only inside what it is threaded into.
    Feed(&'a [usize]),
}

impl Touch<'_> {
    fn parts(self, o: usize) -> &'static [PartId] {
        match self {
            Touch::Step(involved) if involved.contains(&o) => &[PartId::Tool, PartId::Held],
            Touch::Feed(partners) if partners.contains(&o) => &[PartId::Held],
            _ => &[],
        }
    }
}

/// The robot with its tool and every object in `objects`, built afresh, and the pairs
/// `touch` allows.
fn collision_world_touching<'m>(
    p: &Program,
    model: &'m RobotModel,
    tool: Option<&ToolModel>,
    base: &Pose,
    objects: &[(usize, Pose)],
    touch: Touch,
) -> (CollisionWorld<'m>, Vec<(PartId, PartId)>) {
    let mut set = Obstacles::new();
    place_obstacles(p, base, &mut set, objects);
    let ignore = intended_contacts(p, base, &set, objects, touch);
    (
        kept_collision_world(model, tool, std::sync::Arc::new(set)),
        ignore,
    )
}

/// The collision world of a step on an obstacle set the caller keeps between worlds
/// ([`place_obstacles`] brings it to the step's scene): the same answers as
/// [`cell_collision_world`] on the same objects, without building every obstacle again.
pub fn kept_collision_world<'m>(
    model: &'m RobotModel,
    tool: Option<&ToolModel>,
    set: std::sync::Arc<Obstacles>,
) -> CollisionWorld<'m> {
    let mut w = CollisionWorld::with_shared_obstacles(model, set);
    if let Some(t) = tool {
        w.set_tool(&t.attached("tool"));
    }
    w
}

/// Brings a kept obstacle set to a scene: slot `o` holds object `o` (in the robot's base
/// frame) when it is one of `objects` and has a shape, and is empty otherwise; slots from
/// `p.objects.len()` on are the caller's (the simulator's fault obstacles). Only the slots
/// whose object moved, came or went change, so the slots' order, and with it which contact
/// a query reports first, is that of the objects.
pub fn place_obstacles(p: &Program, base: &Pose, set: &mut Obstacles, objects: &[(usize, Pose)]) {
    place_obstacles_since(p, base, set, objects, None);
}

/// [`place_obstacles`] on a set this function last brought to `last` (with the same
/// program and base): the objects at the same pose there are not looked at again (their
/// slots are what the same arguments made them).
pub fn place_obstacles_since(
    p: &Program,
    base: &Pose,
    set: &mut Obstacles,
    objects: &[(usize, Pose)],
    last: Option<&[(usize, Pose)]>,
) {
    let inv = base.inverse();
    let mut present = vec![false; p.objects.len()];
    let mut before: Vec<Option<Pose>> = Vec::new();
    if let Some(last) = last {
        before.resize(p.objects.len(), None);
        for (o, at) in last {
            if let Some(b) = before.get_mut(*o) {
                *b = Some(*at);
            }
        }
    }
    for (o, at) in objects {
        if before.get(*o) == Some(&Some(*at)) {
            present[*o] = set.occupied(*o);
            continue;
        }
        let Some(obj) = p.objects.get(*o) else {
            continue;
        };
        let Some((prim, centre)) = poses::shape_of(obj) else {
            continue;
        };
        // An invalid shape leaves its slot empty: the object is no obstacle, as when it
        // could not be added.
        if set
            .place(*o, *o as u64, &obj.name, || prim, inv * at * centre)
            .is_ok()
        {
            present[*o] = true;
        }
    }
    for (o, here) in present.iter().enumerate() {
        if !here {
            set.clear(o);
        }
    }
}

/// The contacts a world allows (`touch`), as pairs to ignore, and the robot's base with
/// what it stands on.
pub fn intended_contacts(
    p: &Program,
    base: &Pose,
    set: &Obstacles,
    objects: &[(usize, Pose)],
    touch: Touch,
) -> Vec<(PartId, PartId)> {
    let mut ignore = Vec::new();
    for (o, at) in objects {
        if !set.occupied(*o) {
            continue;
        }
        for part in touch.parts(*o) {
            ignore.push((*part, PartId::Obstacle(*o)));
        }
        if poses::supports_robot(p, *o, at, base) {
            ignore.push((PartId::Link(0), PartId::Obstacle(*o)));
        }
    }
    ignore
}

/// The collision shape of a held object `o`, at `rel` in the TCP frame (`tcp`: the TCP in
/// the flange frame).
pub fn held_attached(
    p: &Program,
    o: usize,
    tcp: &Pose,
    rel: &Pose,
) -> Option<robotc_geometry::Attached> {
    let (prim, centre) = poses::shape_of(&p.objects[o])?;
    Some(robotc_geometry::Attached {
        name: p.objects[o].name.clone(),
        shapes: vec![robotc_geometry::collision::LinkShape {
            name: p.objects[o].name.clone(),
            primitive: prim,
            pose: tcp * rel * centre,
        }],
    })
}

/// Objects a step touches on purpose: its object arguments, the owners of its slot
/// arguments, what they stand on, and what stands on its object arguments (a stack moves
/// together). What else stands on a location's owner (the other blocks of a palette, a
/// post on the table a region is on) is not touched on purpose, so it is an obstacle.
pub fn involved_objects(p: &Program, step: &Step) -> Vec<usize> {
    let mut out = Vec::new();
    let moved: Vec<usize> = step
        .args
        .iter()
        .filter_map(|a| match a {
            Value::Object(o) => Some(*o),
            _ => None,
        })
        .collect();
    for a in &step.args {
        match a {
            Value::Object(o) => out.push(*o),
            Value::Slot(s) => out.push(p.slots[*s].owner),
            Value::Region(r) => match p.regions[*r].parent {
                robotc_sema::model::Parent::Object(x) => out.push(x),
                robotc_sema::model::Parent::Slot(s) => out.push(p.slots[s].owner),
                robotc_sema::model::Parent::World => {}
            },
            _ => {}
        }
    }
    let direct = out.clone();
    for o in direct {
        for w in [&step.pre, &step.post] {
            match w.loc.get(o) {
                Some(robotc_sema::world::Loc::Slot(s)) => out.push(p.slots[*s].owner),
                Some(robotc_sema::world::Loc::On(x)) => out.push(*x),
                // What a region lies on carries what stands in it: a can picked from a
                // region on a table touches the table with its bottom face.
                Some(robotc_sema::world::Loc::Region(r)) => match p.regions[*r].parent {
                    robotc_sema::model::Parent::Object(x) => out.push(x),
                    robotc_sema::model::Parent::Slot(s) => out.push(p.slots[s].owner),
                    robotc_sema::model::Parent::World => {}
                },
                _ => {}
            }
        }
        if !moved.contains(&o) {
            continue;
        }
        // Objects standing on a moved object are touched too (a stack moves together).
        for (i, l) in step.pre.loc.iter().enumerate() {
            if matches!(l, robotc_sema::world::Loc::Slot(s) if p.slots[*s].owner == o)
                || *l == robotc_sema::world::Loc::On(o)
            {
                out.push(i);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// For callers that only need to know whether a pose record is a real pose.
pub fn is_valid(p: &PoseRecord) -> bool {
    p.position_m
        .iter()
        .chain(&p.quaternion_wxyz)
        .all(|v| v.is_finite())
}

/// Where a place target puts the object (cell frame): the location's frame in `scene`
/// (a slot, the top of an object), or `region_pose` for a goal region.
pub fn place_pose(p: &Program, scene: &Scene, location: &Value, region_pose: Option<Pose>) -> Pose {
    match location {
        Value::Region(_) => region_pose.unwrap_or_else(Pose::identity),
        other => scene.location_pose(p, other),
    }
}

/// The TCP pose (cell frame) a target asks for in `scene`: a grasp on the object's frame,
/// a place with the held object's pose in the TCP frame (`held`; else its first grasp),
/// a height above another target, the operator's hand from above, or `here` (the current
/// TCP, asked only then), or a named pose: a TCP pose as declared, or the TCP at a joint
/// pose's joints (`tcp_at`, the robot's forward kinematics, asked only then). `region_pose`
/// is the object's pose in a goal region when the location is one.
/// The one composition of targets, used by the verifier and the scene view.
pub fn target_pose(
    p: &Program,
    scene: &Scene,
    held: Option<(usize, Pose)>,
    tcp_now: &dyn Fn() -> Pose,
    tcp_at: &dyn Fn(&[f64]) -> Pose,
    t: &Target,
    region_pose: Option<Pose>,
) -> Pose {
    match t {
        Target::Grasp { object, grasp } => {
            let g = p.objects[*object]
                .props
                .grasps
                .iter()
                .find(|g| *g.name == **grasp)
                .map(|g| pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy))
                .unwrap_or_else(Pose::identity);
            scene.pose(*object) * g
        }
        Target::Place { object, location } => {
            let obj_at = place_pose(p, scene, location, region_pose);
            let rel = match held {
                Some((o, rel)) if o == *object => rel,
                _ => {
                    let g = p.objects[*object].props.grasps.first();
                    g.map(|g| pose::from_xyz_rpy(g.pose.xyz, g.pose.rpy))
                        .unwrap_or_else(Pose::identity)
                        .inverse()
                }
            };
            obj_at * rel.inverse()
        }
        Target::Above { target, height_m } => {
            pose::from_xyz_rpy([0.0, 0.0, *height_m], [0.0; 3])
                * target_pose(p, scene, held, tcp_now, tcp_at, target, region_pose)
        }
        Target::Hand { operator } => {
            let at = scene.pose(*operator);
            pose::from_xyz_rpy(
                [at.translation.x, at.translation.y, at.translation.z],
                [std::f64::consts::PI, 0.0, 0.0],
            )
        }
        Target::Here => tcp_now(),
        Target::Pose { pose } => match &p.poses[*pose].value {
            PoseValue::Tcp(at) => pose::from_xyz_rpy(at.xyz, at.rpy),
            PoseValue::Joints(q) => tcp_at(q),
        },
    }
}
