//! Collision queries with parry3d: the robot's links posed by forward kinematics, its tool
//! and a held object against fixed obstacles and against the robot itself.
//!
//! This is the one boundary between our math types and parry3d's: parry3d 0.25 is built on
//! the same nalgebra 0.34 as the rest of the crate, in `f32`, so crossing it is a `cast`
//! of an `Isometry3<f64>` — no second math library and no conversion layer. `f32` resolves
//! about 0.1 µm at a 1 m lever, far below the millimetre scale of the shapes.

use crate::kinematics::KinError;
use crate::mesh::{MeshCollision, MeshSolid};
use crate::pose::Pose;
use crate::robot_model::RobotModel;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use parry3d::shape::SharedShape;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::Arc;

mod segments;
pub use segments::Refined;

/// A collision primitive in its own frame (cylinders and capsules along z, centred; a
/// mesh's frame at the centre of its bounding box).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum Primitive {
    /// A box with the given half extents (m).
    Box {
        /// Half sizes along x, y, z.
        half_extents: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half the length (m).
        half_length: f64,
    },
    /// A capsule along z: a cylinder of `2·half_length` with hemispherical caps.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half the length of the cylindrical part (m).
        half_length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A mesh's solid: its convex hull or the closed triangle mesh ([`crate::mesh`]).
    Mesh(MeshShape),
}

/// A loaded mesh solid, shared (cloning a shape that holds one copies a pointer). As JSON
/// it is its file, collision mode and bounding box; it cannot be read back from JSON.
#[derive(Clone, Debug)]
pub struct MeshShape(pub Arc<MeshSolid>);

impl PartialEq for MeshShape {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || *self.0 == *other.0
    }
}

impl Serialize for MeshShape {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("MeshShape", 4)?;
        st.serialize_field("file", &self.0.path.display().to_string())?;
        st.serialize_field("collision", &self.0.collision)?;
        st.serialize_field("half_extents", &self.0.half_extents)?;
        st.serialize_field("triangles", &self.0.triangles.len())?;
        st.end()
    }
}

impl<'de> Deserialize<'de> for MeshShape {
    fn deserialize<D: serde::Deserializer<'de>>(_: D) -> Result<Self, D::Error> {
        Err(serde::de::Error::custom(
            "a mesh shape is loaded from its file, not from JSON",
        ))
    }
}

/// A shape with a zero, negative or non-finite size.
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidShape(pub Primitive);

impl std::fmt::Display for InvalidShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the {:?} has a zero, negative or non-finite size",
            self.0
        )
    }
}

impl std::error::Error for InvalidShape {}

impl Primitive {
    /// The solid's width along the unit direction `dir` (its own frame): the distance
    /// between the two planes normal to `dir` that touch it — how far parallel jaws
    /// closing along `dir` must open to take it.
    pub fn width_along(&self, dir: &Vector3<f64>) -> f64 {
        let d = dir.try_normalize(0.0).unwrap_or_else(Vector3::z);
        let radial = (1.0 - d.z * d.z).max(0.0).sqrt();
        match *self {
            Primitive::Box { half_extents: h } => {
                2.0 * (d.x.abs() * h[0] + d.y.abs() * h[1] + d.z.abs() * h[2])
            }
            Primitive::Cylinder {
                radius,
                half_length,
            } => 2.0 * (d.z.abs() * half_length + radial * radius),
            Primitive::Capsule {
                radius,
                half_length,
            } => 2.0 * (d.z.abs() * half_length + radius),
            Primitive::Sphere { radius } => 2.0 * radius,
            Primitive::Mesh(ref m) => m.0.support(&d) + m.0.support(&-d),
        }
    }

    /// The frame of the solid's principal axes of inertia at its centre of mass, in its own
    /// frame: the identity, but for a mesh (its frame is its bounding box's centre, its
    /// axes the file's).
    pub fn inertia_frame(&self) -> Pose {
        match self {
            Primitive::Mesh(s) => {
                let mp = s.0.shape.mass_properties(1.0);
                Pose::from_parts(
                    nalgebra::Translation3::from(mp.local_com.coords.cast::<f64>()),
                    mp.principal_inertia_local_frame.cast::<f64>(),
                )
            }
            _ => Pose::identity(),
        }
    }

    /// The principal moments of inertia (kg·m²) of the solid of uniform density and mass
    /// `mass_kg`, about the axes of [`Primitive::inertia_frame`] (its own x, y, z but for a
    /// mesh; z is the axis of a cylinder or capsule).
    pub fn principal_inertia(&self, mass_kg: f64) -> [f64; 3] {
        let m = mass_kg;
        match *self {
            // parry's principal moments, about the axes of `inertia_frame`.
            Primitive::Mesh(ref s) => {
                let density = if s.0.volume > 0.0 {
                    m / s.0.volume
                } else {
                    0.0
                };
                let i =
                    s.0.shape
                        .mass_properties(density as f32)
                        .principal_inertia();
                [f64::from(i.x), f64::from(i.y), f64::from(i.z)]
            }
            Primitive::Box {
                half_extents: [a, b, c],
            } => {
                // (2a)² / 12 = a² / 3
                [
                    m * (b * b + c * c) / 3.0,
                    m * (a * a + c * c) / 3.0,
                    m * (a * a + b * b) / 3.0,
                ]
            }
            Primitive::Cylinder {
                radius: r,
                half_length: l,
            } => {
                let across = m * (r * r / 4.0 + l * l / 3.0);
                [across, across, m * r * r / 2.0]
            }
            Primitive::Sphere { radius: r } => [0.4 * m * r * r; 3],
            Primitive::Capsule {
                radius: r,
                half_length: l,
            } => {
                // A cylinder of length h and two hemispherical caps, by volume share; each
                // cap's moment across the axis taken about the centre (parallel axes).
                let h = 2.0 * l;
                let v_cyl = std::f64::consts::PI * r * r * h;
                let v_caps = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
                let (mc, ms) = if v_cyl + v_caps > 0.0 {
                    (m * v_cyl / (v_cyl + v_caps), m * v_caps / (v_cyl + v_caps))
                } else {
                    (0.0, m)
                };
                let across = mc * (r * r / 4.0 + h * h / 12.0)
                    + ms * (0.4 * r * r + h * h / 4.0 + 3.0 * h * r / 8.0);
                [across, across, mc * r * r / 2.0 + ms * 0.4 * r * r]
            }
        }
    }

    /// From a URDF geometry; `Ok(None)` for a mesh, which this crate does not load.
    pub(crate) fn from_urdf(g: &urdf_rs::Geometry) -> Result<Option<Primitive>, String> {
        Ok(Some(match g {
            urdf_rs::Geometry::Box { size } => Primitive::Box {
                half_extents: [size.0[0] / 2.0, size.0[1] / 2.0, size.0[2] / 2.0],
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Primitive::Cylinder {
                radius: *radius,
                half_length: length / 2.0,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Primitive::Capsule {
                radius: *radius,
                half_length: length / 2.0,
            },
            urdf_rs::Geometry::Sphere { radius } => Primitive::Sphere { radius: *radius },
            urdf_rs::Geometry::Mesh { .. } => return Ok(None),
        }))
    }

    /// Every size must be finite and positive (a capsule may have zero length).
    pub(crate) fn validate(&self) -> Result<(), InvalidShape> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let good = match *self {
            Primitive::Box { half_extents } => half_extents.iter().all(|v| ok(*v)),
            Primitive::Cylinder {
                radius,
                half_length,
            } => ok(radius) && ok(half_length),
            Primitive::Capsule {
                radius,
                half_length,
            } => ok(radius) && half_length.is_finite() && half_length >= 0.0,
            Primitive::Sphere { radius } => ok(radius),
            // Validated when it was made (crate::mesh).
            Primitive::Mesh(_) => true,
        };
        if good {
            Ok(())
        } else {
            Err(InvalidShape(self.clone()))
        }
    }

    /// Radius of a sphere around the shape's centre that contains it.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Primitive::Box { half_extents } => Vector3::from(half_extents).norm(),
            Primitive::Cylinder {
                radius,
                half_length,
            } => libm::hypot(radius, half_length),
            Primitive::Capsule {
                radius,
                half_length,
            } => radius + half_length,
            Primitive::Sphere { radius } => radius,
            Primitive::Mesh(ref m) => m.0.bounding_radius(),
        }
    }

    /// The mesh solid, if this is one.
    pub fn mesh(&self) -> Option<&MeshSolid> {
        match self {
            Primitive::Mesh(m) => Some(&m.0),
            _ => None,
        }
    }

    /// The parry3d shape and the rotation that turns parry's axis convention into ours.
    fn to_parry(&self) -> (SharedShape, Pose) {
        let f = |v: f64| v as f32;
        match *self {
            Primitive::Mesh(ref m) => (m.0.shape.clone(), Pose::identity()),
            Primitive::Box { half_extents } => (
                SharedShape::cuboid(f(half_extents[0]), f(half_extents[1]), f(half_extents[2])),
                Pose::identity(),
            ),
            // parry's cylinders are along y; ours (URDF's) along z: turn y onto z.
            Primitive::Cylinder {
                radius,
                half_length,
            } => (
                SharedShape::cylinder(f(half_length), f(radius)),
                Pose::from_parts(
                    nalgebra::Translation3::identity(),
                    crate::pose::rotation_about(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
                ),
            ),
            Primitive::Capsule {
                radius,
                half_length,
            } => (
                SharedShape::capsule_z(f(half_length), f(radius)),
                Pose::identity(),
            ),
            Primitive::Sphere { radius } => (SharedShape::ball(f(radius)), Pose::identity()),
        }
    }
}

/// A named primitive placed in a body's (or the flange's) frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkShape {
    /// The shape's name (URDF collision name).
    pub name: String,
    /// The primitive.
    pub primitive: Primitive,
    /// Its pose in the body frame.
    pub pose: Pose,
}

/// A shape carried at the flange: a tool or a held object, in the flange frame.
#[derive(Debug, Clone)]
pub struct Attached {
    /// The name diagnostics use ("gripper", "block3").
    pub name: String,
    /// Shapes in the flange frame.
    pub shapes: Vec<LinkShape>,
}

/// Which part of the cell a contact involves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "part", content = "index", rename_all = "snake_case")]
pub enum PartId {
    /// A robot body (0 = base, i = moved by joint i).
    Link(usize),
    /// The tool.
    Tool,
    /// The held object.
    Held,
    /// A fixed obstacle (index in the world).
    Obstacle(usize),
}

/// Two parts that intersect, with the names diagnostics print ("forearm", "shelf").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// First part (always a robot link, the tool or the held object).
    pub a: PartId,
    /// Its name.
    pub a_name: String,
    /// Second part.
    pub b: PartId,
    /// Its name.
    pub b_name: String,
}

impl fmt::Display for Contact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the {} hits {}", self.a_name, self.b_name)
    }
}

/// A contact found along a joint path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathContact {
    /// Index of the first colliding sample.
    pub index: usize,
    /// Its fraction along the path (0..=1).
    pub fraction: f64,
    /// The contact.
    pub contact: Contact,
}

#[derive(Clone)]
struct Compiled {
    shape: SharedShape,
    /// Pose in the owner's frame (the parry axis fix folded in).
    local: Pose,
    radius: f64,
    /// The same solid, in the same (parry's) frame, for the separating-axis test.
    support: Support,
    /// A point of the solid (parry's frame) and whether the shape is a closed triangle
    /// mesh: parry's intersection test meets only its surface, so a solid wholly inside
    /// one is found by this point of it ([`pair_gap`]).
    inner: nalgebra::Point3<f32>,
    exact: bool,
}

/// A primitive in parry's frame (cylinders along y, capsules along z), in `f64`: its
/// half-width along any direction, for [`separated`].
#[derive(Clone, Copy, Debug)]
enum Support {
    Box([f64; 3]),
    /// Radius and half length, along the frame's y axis.
    CylinderY(f64, f64),
    /// Radius and half length of the segment, along the frame's z axis.
    CapsuleZ(f64, f64),
    Ball(f64),
}

impl Support {
    fn of(p: &Primitive) -> Support {
        match *p {
            // The bounding box, centred on the solid's frame: wider than the mesh along
            // every direction, so a gap it proves is a gap of the mesh.
            Primitive::Mesh(ref m) => Support::Box(m.0.half_extents),
            Primitive::Box { half_extents } => Support::Box(half_extents),
            Primitive::Cylinder {
                radius,
                half_length,
            } => Support::CylinderY(radius, half_length),
            Primitive::Capsule {
                radius,
                half_length,
            } => Support::CapsuleZ(radius, half_length),
            Primitive::Sphere { radius } => Support::Ball(radius),
        }
    }

    /// Half the solid's extent along the unit direction `n`, whose components in the
    /// solid's frame are `l` (`l = Rᵀ·n`): every point `x` of the solid has
    /// `|n·(x − centre)| ≤ half_width`, with equality somewhere (the solids are centrally
    /// symmetric, so one number serves both sides).
    fn half_width(&self, l: &Vector3<f64>) -> f64 {
        match *self {
            Support::Box(h) => l.x.abs() * h[0] + l.y.abs() * h[1] + l.z.abs() * h[2],
            Support::CylinderY(r, hl) => l.y.abs() * hl + r * (1.0 - l.y * l.y).max(0.0).sqrt(),
            Support::CapsuleZ(r, hl) => l.z.abs() * hl + r,
            Support::Ball(r) => r,
        }
    }

    /// The solid's own axes worth trying as separating directions (in its frame): a
    /// box's face normals, a cylinder's or capsule's axis.
    fn axes(&self) -> &'static [usize] {
        match self {
            Support::Box(_) => &[0, 1, 2],
            Support::CylinderY(..) => &[1],
            Support::CapsuleZ(..) => &[2],
            Support::Ball(_) => &[],
        }
    }
}

/// Margin (m) of the separating-axis test: a pair is culled only when a plane leaves
/// this much room between the two solids. Parry's GJK calls shapes intersecting up to its
/// tolerance `10·f32::EPSILON` ≈ 1.2 µm apart and its `f32` poses are ≈ 0.1 µm off ours at
/// a metre, so at 10 µm no pair parry would report touching is culled.
const SEPARATION_MARGIN: f64 = 1e-5;

/// The widest gap between two planes normal to a direction that separate the two posed
/// solids, over the line between their centres and each solid's own axes (negative when
/// every direction tried overlaps). Exact in `f64` for each direction: the solids' extents
/// along it are their support widths, so a gap along any direction is a lower bound on
/// their distance. A gap above [`SEPARATION_MARGIN`] proves them apart; less says
/// nothing, and parry decides.
fn axis_gap(a: &Posed, b: &Posed) -> f64 {
    let d = b.centre - a.centre;
    let gap = |n: &Vector3<f64>| {
        let la = a.rot.tr_mul(n);
        let lb = b.rot.tr_mul(n);
        n.dot(&d).abs() - a.support.half_width(&la) - b.support.half_width(&lb)
    };
    let len = d.norm();
    let mut best = if len > 0.0 {
        gap(&(d / len))
    } else {
        f64::NEG_INFINITY
    };
    for s in [a, b] {
        for &i in s.support.axes() {
            let n: Vector3<f64> = s.rot.column(i).into_owned();
            best = best.max(gap(&n));
        }
    }
    best
}

#[cfg(test)]
fn separated(a: &Posed, b: &Posed) -> bool {
    axis_gap(a, b) > SEPARATION_MARGIN
}

/// [`Compiled::inner`] and [`Compiled::exact`] of a primitive (in parry's frame: the
/// primitives' centres are their frames' origins, whatever the axis fix).
fn inner_point(p: &Primitive) -> (nalgebra::Point3<f32>, bool) {
    match p.mesh() {
        Some(m) => (
            m.inner_point().cast::<f32>(),
            m.collision == MeshCollision::Exact,
        ),
        None => (nalgebra::Point3::origin(), false),
    }
}

fn compile(shapes: &[LinkShape]) -> Vec<Compiled> {
    shapes
        .iter()
        .map(|s| {
            let (shape, fix) = s.primitive.to_parry();
            let (inner, exact) = inner_point(&s.primitive);
            Compiled {
                shape,
                local: s.pose * fix,
                radius: s.primitive.bounding_radius(),
                support: Support::of(&s.primitive),
                inner,
                exact,
            }
        })
        .collect()
}

/// The robot, its tool and the fixed obstacles of a cell.
pub struct CollisionWorld<'m> {
    model: &'m RobotModel,
    bodies: Vec<Vec<Compiled>>,
    self_pairs: Vec<(usize, usize)>,
    tool: Option<(String, Vec<Compiled>)>,
    /// A digest of the tool's shapes (0: no tool).
    tool_digest: u128,
    obstacles: ObstacleStore<'m>,
}

/// A world's obstacles: its own, or a set kept by the caller between worlds.
enum ObstacleStore<'m> {
    Own(Obstacles),
    Shared(std::sync::Arc<Obstacles>),
    Borrowed(&'m Obstacles),
}

impl std::ops::Deref for ObstacleStore<'_> {
    type Target = Obstacles;
    fn deref(&self) -> &Obstacles {
        match self {
            ObstacleStore::Own(o) => o,
            ObstacleStore::Shared(o) => o,
            ObstacleStore::Borrowed(o) => o,
        }
    }
}

/// The fixed obstacles of a collision world, in numbered slots (an obstacle's index is its
/// slot; an empty slot is no obstacle). A caller whose scene changes a little between
/// worlds (a part picked, a part placed) keeps one set and updates the slots that changed
/// ([`Obstacles::place`], [`Obstacles::clear`]): the others keep their shapes and the
/// bounding-volume tree is refitted, not rebuilt. A world built on a kept set answers every
/// query exactly as one built by adding the same obstacles in slot order.
#[derive(Clone, Default)]
pub struct Obstacles {
    slots: Vec<Option<Obstacle>>,
    /// Per slot, the box its obstacle's tree leaf bounds ([`Aabb::EMPTY`] for an empty
    /// slot, which no query meets).
    aabbs: Vec<Aabb>,
    /// The bounding-volume tree over `aabbs`, built at the first query after it was
    /// dropped; refitted when a few slots change, dropped when many did.
    tree: std::sync::OnceLock<ObstacleTree>,
    /// Slots changed since the tree was built.
    changed: usize,
    /// The sum (wrapping) of the occupied slots' digests: what the set holds where
    /// ([`Obstacles::digest`]).
    digest: u128,
}

#[derive(Clone)]
struct Obstacle {
    /// The caller's identity of the shape ([`Obstacles::place`]).
    key: u64,
    /// A digest of its slot, solid and pose.
    digest: u128,
    name: String,
    compiled: Compiled,
    pose: Pose,
    /// For a box: its half extents and the inverse of its pose, for the exact
    /// sphere-against-box broad phase.
    boxed: Option<([f64; 3], Pose)>,
    /// Its parry pose and centre: what `posed` gives for it, computed once (obstacles do
    /// not move).
    posed: (
        parry3d::math::Isometry<f32>,
        Vector3<f64>,
        Matrix3<f64>,
        UnitQuaternion<f64>,
    ),
}

impl Obstacles {
    /// An empty set.
    pub fn new() -> Obstacles {
        Obstacles::default()
    }

    /// Number of slots (the highest obstacle index + 1).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there are no slots.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Adds an obstacle in a new slot at the end; returns its index.
    pub fn push(
        &mut self,
        name: &str,
        primitive: Primitive,
        pose: Pose,
    ) -> Result<usize, InvalidShape> {
        let at = self.slots.len();
        // A new slot: no key to keep.
        self.place(at, u64::MAX, name, || primitive, pose)?;
        Ok(at)
    }

    /// Puts obstacle `name` (the shape `primitive` gives, at `pose` in the robot's base
    /// frame) into slot `at`, growing the set with empty slots up to it. `key` is the
    /// caller's identity of the shape and name (an object's index, say): nothing is done
    /// when the slot holds an obstacle of that key at exactly that pose (`u64::MAX` is no
    /// key: the obstacle is built again). An invalid shape leaves the slot empty.
    pub fn place(
        &mut self,
        at: usize,
        key: u64,
        name: &str,
        primitive: impl FnOnce() -> Primitive,
        pose: Pose,
    ) -> Result<(), InvalidShape> {
        if let Some(Some(o)) = self.slots.get(at) {
            if o.key == key && key != u64::MAX && o.pose == pose {
                return Ok(());
            }
        }
        let primitive = primitive();
        if let Err(e) = primitive.validate() {
            self.clear(at);
            return Err(e);
        }
        let (shape, fix) = primitive.to_parry();
        let (inner, exact) = inner_point(&primitive);
        let boxed = match primitive {
            Primitive::Box { half_extents } => Some((half_extents, (pose * fix).inverse())),
            _ => None,
        };
        let placed = pose * fix;
        let widen = 2.0 * BROAD_PHASE_MARGIN;
        let half = match primitive {
            // A box's extent along each base axis: |R|·h.
            Primitive::Box { half_extents } => {
                let r = placed.rotation.to_rotation_matrix();
                let m = r.matrix();
                [0, 1, 2].map(|i| {
                    (0..3)
                        .map(|j| m[(i, j)].abs() * half_extents[j])
                        .sum::<f64>()
                        + widen
                })
            }
            // The bounding sphere's box: the pair is then culled only where the
            // sphere-sphere test of `hit` would reject it too.
            _ => [primitive.bounding_radius() + widen; 3],
        };
        let compiled = Compiled {
            shape,
            local: fix,
            radius: primitive.bounding_radius(),
            support: Support::of(&primitive),
            inner,
            exact,
        };
        let p = posed(&compiled, &pose);
        let posed = (p.pose, p.centre, p.rot, p.quat);
        let digest = crate::digest::Digest::new("obstacle")
            .u64(at as u64)
            .primitive(&primitive)
            .pose(&pose)
            .finish();
        self.set_slot(
            at,
            Some(Obstacle {
                key,
                digest,
                name: name.to_string(),
                compiled,
                pose,
                boxed,
                posed,
            }),
            Aabb::around(&placed.translation.vector, half),
        );
        Ok(())
    }

    /// Empties slot `at` (no obstacle there any more).
    pub fn clear(&mut self, at: usize) {
        if matches!(self.slots.get(at), Some(Some(_))) {
            self.set_slot(at, None, Aabb::EMPTY);
        }
    }

    /// Empties every slot from `len` on and drops them.
    pub fn truncate(&mut self, len: usize) {
        if len < self.slots.len() {
            for o in self.slots[len..].iter().flatten() {
                self.digest = self.digest.wrapping_sub(o.digest);
            }
            self.slots.truncate(len);
            self.aabbs.truncate(len);
            self.tree = std::sync::OnceLock::new();
            self.changed = 0;
        }
    }

    fn set_slot(&mut self, at: usize, o: Option<Obstacle>, aabb: Aabb) {
        if at >= self.slots.len() {
            self.slots.resize(at + 1, None);
            self.aabbs.resize(at + 1, Aabb::EMPTY);
            // New slots are not in the tree.
            self.tree = std::sync::OnceLock::new();
        }
        if let Some(old) = &self.slots[at] {
            self.digest = self.digest.wrapping_sub(old.digest);
        }
        if let Some(new) = &o {
            self.digest = self.digest.wrapping_add(new.digest);
        }
        self.slots[at] = o;
        self.aabbs[at] = aabb;
        self.changed += 1;
        // Refitting keeps every node's box around its leaves' boxes, so the tree still
        // finds every obstacle near a query; when many moved, their leaves' boxes would
        // grow loose, and the tree is built again.
        if self.changed > 16 + self.slots.len() / 8 {
            self.tree = std::sync::OnceLock::new();
        }
        if let Some(t) = self.tree.get_mut() {
            t.refit(at, &self.aabbs);
        } else {
            self.changed = 0;
        }
    }

    /// A digest of what the set holds where: equal for two sets with the same solids at
    /// the same poses in the same slots, however they were placed (names are not part of
    /// it). Kept up to date by every change, so reading it costs nothing.
    pub fn digest(&self) -> u128 {
        self.digest
    }

    /// Whether slot `i` holds an obstacle.
    pub fn occupied(&self, i: usize) -> bool {
        self.get(i).is_some()
    }

    fn get(&self, i: usize) -> Option<&Obstacle> {
        self.slots.get(i).and_then(Option::as_ref)
    }

    fn tree(&self) -> &ObstacleTree {
        self.tree.get_or_init(|| ObstacleTree::build(&self.aabbs))
    }
}

/// An axis-aligned box in the base frame (m).
#[derive(Debug, Clone, Copy)]
struct Aabb {
    min: [f64; 3],
    max: [f64; 3],
}

impl Aabb {
    /// The empty box: it meets nothing, and merging it changes nothing.
    const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// The box `centre ± half`; unbounded if any number is not finite, so that a NaN
    /// never lets the tree prune what the exact tests would have looked at.
    fn around(centre: &Vector3<f64>, half: [f64; 3]) -> Aabb {
        if !(centre.iter().all(|v| v.is_finite()) && half.iter().all(|v| v.is_finite())) {
            return Aabb {
                min: [f64::NEG_INFINITY; 3],
                max: [f64::INFINITY; 3],
            };
        }
        Aabb {
            min: [centre.x - half[0], centre.y - half[1], centre.z - half[2]],
            max: [centre.x + half[0], centre.y + half[1], centre.z + half[2]],
        }
    }

    fn merge(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: [0, 1, 2].map(|i| self.min[i].min(o.min[i])),
            max: [0, 1, 2].map(|i| self.max[i].max(o.max[i])),
        }
    }

    /// Overlap, closed: touching boxes overlap, and NaN bounds never prune (every
    /// comparison with NaN is false, so `disjoint` stays false).
    fn overlaps(&self, o: &Aabb) -> bool {
        let disjoint = (0..3).any(|i| self.max[i] < o.min[i] || o.max[i] < self.min[i]);
        !disjoint
    }
}

/// A bounding-volume hierarchy over the obstacles' boxes (median split on the longest
/// axis, up to 4 obstacles per leaf), so a moving shape meets only the obstacles near it
/// instead of all of them.
#[derive(Clone)]
struct ObstacleTree {
    nodes: Vec<TreeNode>,
    /// Obstacle indices, each leaf a range of it.
    order: Vec<usize>,
    /// Per node, its parent (the root's is itself).
    parent: Vec<usize>,
    /// Per obstacle, the leaf holding it.
    leaf_of: Vec<usize>,
}

#[derive(Clone)]
struct TreeNode {
    aabb: Aabb,
    /// Leaf: `order[start..end]`; inner node: children `start` and `end`.
    start: usize,
    end: usize,
    leaf: bool,
}

impl ObstacleTree {
    fn build(aabbs: &[Aabb]) -> ObstacleTree {
        let mut t = ObstacleTree {
            nodes: Vec::with_capacity(aabbs.len().max(1)),
            order: (0..aabbs.len()).collect(),
            parent: Vec::with_capacity(aabbs.len().max(1)),
            leaf_of: vec![0; aabbs.len()],
        };
        if !aabbs.is_empty() {
            t.split(aabbs, 0, aabbs.len(), 0);
        }
        for (n, node) in t.nodes.iter().enumerate() {
            if node.leaf {
                for &i in &t.order[node.start..node.end] {
                    t.leaf_of[i] = n;
                }
            }
        }
        t
    }

    /// Obstacle `i`'s box changed to `aabbs[i]`: its leaf's box and every ancestor's are
    /// computed again from what they hold, so each node bounds its obstacles exactly as
    /// a build over these boxes would (the split, chosen at the build, stays).
    fn refit(&mut self, i: usize, aabbs: &[Aabb]) {
        let Some(&leaf) = self.leaf_of.get(i) else {
            return;
        };
        let mut at = leaf;
        loop {
            let n = &self.nodes[at];
            let b = if n.leaf {
                self.order[n.start..n.end]
                    .iter()
                    .fold(Aabb::EMPTY, |b, &k| b.merge(&aabbs[k]))
            } else {
                self.nodes[n.start].aabb.merge(&self.nodes[n.end].aabb)
            };
            self.nodes[at].aabb = b;
            if self.parent[at] == at {
                break;
            }
            at = self.parent[at];
        }
    }

    /// Builds the node for `order[from..to]` under `parent` and returns its index.
    fn split(&mut self, aabbs: &[Aabb], from: usize, to: usize, parent: usize) -> usize {
        let bounds = self.order[from + 1..to]
            .iter()
            .fold(aabbs[self.order[from]], |b, &i| b.merge(&aabbs[i]));
        let me = self.nodes.len();
        self.nodes.push(TreeNode {
            aabb: bounds,
            start: from,
            end: to,
            leaf: true,
        });
        self.parent.push(if me == 0 { 0 } else { parent });
        if to - from <= 4 {
            return me;
        }
        let axis = (0..3)
            .max_by(|&a, &b| {
                (bounds.max[a] - bounds.min[a]).total_cmp(&(bounds.max[b] - bounds.min[b]))
            })
            .unwrap_or(0);
        let centre = |i: usize| aabbs[i].min[axis] + aabbs[i].max[axis];
        self.order[from..to].sort_by(|&a, &b| centre(a).total_cmp(&centre(b)).then(a.cmp(&b)));
        let mid = from + (to - from) / 2;
        let left = self.split(aabbs, from, mid, me);
        let right = self.split(aabbs, mid, to, me);
        self.nodes[me] = TreeNode {
            aabb: bounds,
            start: left,
            end: right,
            leaf: false,
        };
        me
    }

    /// Calls `f` with every obstacle whose box overlaps `q`.
    fn query(&self, q: &Aabb, stack: &mut Vec<usize>, mut f: impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        stack.clear();
        stack.push(0);
        while let Some(at) = stack.pop() {
            let n = &self.nodes[at];
            if !n.aabb.overlaps(q) {
                continue;
            }
            if n.leaf {
                for &i in &self.order[n.start..n.end] {
                    f(i);
                }
            } else {
                stack.push(n.start);
                stack.push(n.end);
            }
        }
    }
}

/// Margin (m) the broad phase leaves to parry's `f32` narrow phase: a pair is culled only
/// when the gap exceeds it, so anything parry could call touching after `f32` rounding
/// (≈ 0.1 µm at a metre) still reaches parry.
const BROAD_PHASE_MARGIN: f64 = 1e-6;

/// Up to this many obstacles every (obstacle, part) pair is tested; above it the
/// obstacle tree picks the candidates (its queries cost more than a few exact tests).
const TREE_MIN_OBSTACLES: usize = 8;

/// Whether a shape's bounding sphere stays clear of a box by more than the margin: the
/// sphere contains the shape, so then the shape cannot touch the box.
#[cfg(test)]
fn sphere_clear_of_box(s: &Posed, half: &[f64; 3], box_inv: &Pose) -> bool {
    let c = box_inv.transform_point(&nalgebra::Point3::from(s.centre));
    let gap2: f64 = (0..3)
        .map(|i| {
            let d = (c[i].abs() - half[i]).max(0.0);
            d * d
        })
        .sum();
    let r = s.radius + BROAD_PHASE_MARGIN;
    gap2 > r * r
}

/// A posed shape in the base frame.
struct Posed<'a> {
    shape: &'a SharedShape,
    pose: parry3d::math::Isometry<f32>,
    centre: Vector3<f64>,
    /// The rotation of `pose` in `f64` (its columns are the solid's axes).
    rot: Matrix3<f64>,
    quat: UnitQuaternion<f64>,
    radius: f64,
    support: Support,
    inner: nalgebra::Point3<f32>,
    exact: bool,
}

fn posed<'a>(c: &'a Compiled, owner: &Pose) -> Posed<'a> {
    posed_world(c, owner * c.local)
}

/// The shape `c` with its own frame at `world`.
fn posed_world(c: &Compiled, world: Pose) -> Posed<'_> {
    Posed {
        shape: &c.shape,
        pose: world.cast::<f32>(),
        centre: world.translation.vector,
        rot: world.rotation.to_rotation_matrix().into_inner(),
        quat: world.rotation,
        radius: c.radius,
        support: c.support,
        inner: c.inner,
        exact: c.exact,
    }
}

#[cfg(test)]
fn hit(a: &Posed, b: &Posed) -> bool {
    pair_gap(a, b).is_none()
}

/// `None` when the two posed solids touch (parry's test); otherwise a lower bound on
/// their distance (m), which may be 0 or less when only parry knows they are apart.
fn pair_gap(a: &Posed, b: &Posed) -> Option<f64> {
    let spheres = (a.centre - b.centre).norm() - a.radius - b.radius;
    if spheres >= ROOM_CAP {
        return Some(spheres);
    }
    let mut axes = axis_gap(a, b).max(spheres);
    if axes <= SEPARATION_MARGIN {
        if let Some(g) = round_gap(a, b) {
            axes = axes.max(g);
        }
    }
    if spheres > 0.0 || axes > SEPARATION_MARGIN {
        return Some(axes);
    }
    let touch = parry_touch(a, b) || inside_exact(a, b) || inside_exact(b, a);
    (!touch).then_some(axes)
}

/// The segment and radius of a round solid's hull (a capsule is its segment swept by its
/// radius; a cylinder lies inside the capsule of its axis and radius; a ball is a point
/// swept), or `None` for a box.
fn swept_segment(p: &Posed) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
    let (axis, h, r) = match p.support {
        Support::CylinderY(r, h) => (p.rot.column(1).into_owned(), h, r),
        Support::CapsuleZ(r, h) => (p.rot.column(2).into_owned(), h, r),
        Support::Ball(r) => (Vector3::zeros(), 0.0, r),
        Support::Box(_) => return None,
    };
    Some((p.centre - axis * h, p.centre + axis * h, r))
}

/// A lower bound on the distance between two round solids (capsules, cylinders, balls):
/// the distance between their hulls' segments less the two radii, in `f64`, with a tenth
/// of a micrometre taken off for its rounding (nearly parallel axes lose digits in the
/// closest points' parameters: a few nanometres at most on segments of a metre, where
/// a distance found between other points than the closest ones is too large); `None`
/// when either is a box. Where two such solids' axes cross near each other (a wrist
/// beside the forearm), no plane of [`axis_gap`] separates them, but this does.
fn round_gap(a: &Posed, b: &Posed) -> Option<f64> {
    let (p1, q1, ra) = swept_segment(a)?;
    let (p2, q2, rb) = swept_segment(b)?;
    Some(segment_distance(&p1, &q1, &p2, &q2) - ra - rb - 1e-7)
}

/// The distance between the segments `p1 q1` and `p2 q2` (the closest points by clamping
/// the lines' parameters, Ericson's "Real-Time Collision Detection", 5.1.9).
fn segment_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    const EPS: f64 = 1e-18;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t = (b * s + f) / e;
            if t < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((b - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

/// parry's intersection test of two posed solids, with its "apart" checked where parry
/// 0.25's GJK is wrong: with a cylinder or a capsule on either side it reports pairs
/// apart that overlap (by millimetres; about 1 % of overlapping capsule or cylinder pairs
/// in random poses, and two nearly coaxial cylinders always: parry issue 396). There
/// GJK's separating direction is taken as a claim and checked with the solids' exact
/// extents along it in `f64`; a pair it does not prove apart touches. Every other pair is
/// parry's answer, and a pair parry does not support touches, so a gap in coverage never
/// hides a collision.
fn parry_touch(a: &Posed, b: &Posed) -> bool {
    let curved = |p: &Posed| matches!(p.support, Support::CylinderY(..) | Support::CapsuleZ(..));
    let mapped = |p: &Posed| p.shape.0.as_support_map().is_some();
    // An exact triangle mesh against a curved solid: parry's per-triangle GJK has the same
    // fault, so each triangle near the solid is a solid of its own, checked as below.
    if curved(b) && mapped(b) && a.shape.0.as_trimesh().is_some() {
        return mesh_touch(a, b);
    }
    if curved(a) && mapped(a) && b.shape.0.as_trimesh().is_some() {
        return mesh_touch(b, a);
    }
    if !(curved(a) || curved(b)) || !(mapped(a) && mapped(b)) {
        return parry3d::query::intersection_test(&a.pose, &*a.shape.0, &b.pose, &*b.shape.0)
            .unwrap_or(true);
    }
    let pos12 = a.pose.inv_mul(&b.pose);
    // A direction claimed in `a`'s frame, checked on the true solids.
    let proves = |local: Vector3<f64>| separation_along(a, b, &(a.rot * local)) > 0.0;
    match gjk_apart(&pos12, a.shape, b.shape) {
        None => return true,
        Some(dir) if proves(dir) => return false,
        Some(_) => {}
    }
    // The line between the closest points parry finds (in the common frame).
    if let Ok(parry3d::query::ClosestPoints::WithinMargin(p1, p2)) =
        parry3d::query::closest_points(&a.pose, &*a.shape.0, &b.pose, &*b.shape.0, 1.0)
    {
        if separation_along(a, b, &(p2 - p1).cast::<f64>()) > 0.0 {
            return false;
        }
    }
    // The polytopes around the curved solids: where they are apart, GJK on them gives a
    // direction that separates the solids inside them too.
    let (outer_a, outer_b) = (outer_polytope(&a.support), outer_polytope(&b.support));
    let oa = outer_a.as_ref().unwrap_or(a.shape);
    let ob = outer_b.as_ref().unwrap_or(b.shape);
    !gjk_apart(&pos12, oa, ob).is_some_and(proves)
}

/// Whether the triangle mesh `m` touches the support-mapped solid `c`: any of the mesh's
/// triangles whose box meets `c`'s (widened for parry's `f32`) touching it by
/// [`parry_touch`], where a triangle's extents are its corners' in `f64`.
fn mesh_touch(m: &Posed, c: &Posed) -> bool {
    use parry3d::bounding_volume::BoundingVolume;
    let Some(mesh) = m.shape.0.as_trimesh() else {
        return true;
    };
    let near = c
        .shape
        .0
        .compute_aabb(&m.pose.inv_mul(&c.pose))
        .loosened(1e-5);
    let touching = mesh.bvh().intersect_aabb(&near).any(|i| {
        let triangle = SharedShape::new(mesh.triangle(i));
        let t = Posed {
            shape: &triangle,
            exact: false,
            ..*m
        };
        parry_touch(&t, c)
    });
    touching
}

/// GJK's verdict on two support-mapped shapes (`pos12`: the second in the first's frame):
/// `None` when they intersect (or either has no support map: no claim), else the direction it
/// claims separates them, in the first's frame — a claim to check.
fn gjk_apart(
    pos12: &parry3d::math::Isometry<f32>,
    a: &SharedShape,
    b: &SharedShape,
) -> Option<Vector3<f64>> {
    let (sa, sb) = (a.0.as_support_map()?, b.0.as_support_map()?);
    let (hit, dir) = parry3d::query::details::intersection_test_support_map_support_map_with_params(
        pos12,
        sa,
        sb,
        &mut parry3d::query::gjk::VoronoiSimplex::new(),
        None,
    );
    (!hit).then(|| dir.into_inner().cast::<f64>())
}

/// A convex polytope that holds a cylinder or a capsule (in parry's frame: cylinders along
/// y, capsules along z), `None` for the other solids: a prism of 32 sides around the
/// cylinder, and around each of a capsule's end balls the hull of a latitude-longitude
/// grid whose every point of the ball's sphere is within δ of a vertex, pushed out to
/// `r / cos δ` so that every face of the hull (its plane at `R·cos ρ`, ρ ≤ δ the angular
/// radius of the face's empty circumcircle) stays outside the ball.
fn outer_polytope(p: &Support) -> Option<SharedShape> {
    thread_local! {
        /// The polytopes built so far, by solid (few sizes recur: a cell's links and parts).
        static BUILT: std::cell::RefCell<std::collections::HashMap<(bool, u64, u64), Option<SharedShape>>> =
            Default::default();
    }
    let key = match *p {
        Support::CylinderY(r, hl) => (true, r.to_bits(), hl.to_bits()),
        Support::CapsuleZ(r, hl) => (false, r.to_bits(), hl.to_bits()),
        _ => return None,
    };
    BUILT.with(|b| {
        b.borrow_mut()
            .entry(key)
            .or_insert_with(|| build_outer_polytope(p))
            .clone()
    })
}

fn build_outer_polytope(p: &Support) -> Option<SharedShape> {
    const SIDES: usize = 32;
    const BANDS: usize = 8;
    let step = std::f64::consts::TAU / SIDES as f64;
    let mut pts: Vec<parry3d::math::Point<f32>> = Vec::new();
    let mut push = |x: f64, y: f64, z: f64| {
        // Rounded outwards to f32 by a relative 1e-6, more than f32's rounding.
        let k = 1.0 + 1e-6;
        pts.push(parry3d::math::Point::new(
            (x * k) as f32,
            (y * k) as f32,
            (z * k) as f32,
        ));
    };
    match *p {
        Support::CylinderY(radius, half_length) => {
            let r = radius / libm::cos(step / 2.0);
            for j in 0..SIDES {
                let t = step * j as f64;
                for y in [-half_length, half_length] {
                    push(r * libm::cos(t), y, r * libm::sin(t));
                }
            }
        }
        Support::CapsuleZ(radius, half_length) => {
            let dphi = std::f64::consts::FRAC_PI_2 / BANDS as f64;
            // Every point of a hemisphere is within half a cell's diagonal of a vertex.
            let delta = ((step / 2.0).powi(2) + (dphi / 2.0).powi(2)).sqrt();
            let r = radius / libm::cos(delta);
            for (sign, z0) in [(1.0, half_length), (-1.0, -half_length)] {
                push(0.0, 0.0, z0 + sign * r);
                for k in 0..BANDS {
                    let phi = dphi * k as f64;
                    for j in 0..SIDES {
                        let t = step * j as f64;
                        push(
                            r * libm::cos(phi) * libm::cos(t),
                            r * libm::cos(phi) * libm::sin(t),
                            z0 + sign * r * libm::sin(phi),
                        );
                    }
                }
            }
        }
        _ => return None,
    }
    SharedShape::convex_hull(&pts)
}

/// The gap between two posed solids along the line of direction `n` (any length, either
/// sign): the distance between their extents along it (negative when the extents
/// overlap), exact in `f64`: a convex hull's from its vertices, a primitive's from its
/// support width about its centre.
fn separation_along(a: &Posed, b: &Posed, n: &Vector3<f64>) -> f64 {
    let len = n.norm();
    if !(len > 0.0 && len.is_finite()) {
        return f64::NEG_INFINITY;
    }
    let n = n / len;
    let (la, ha) = extent_along(a, &n);
    let (lb, hb) = extent_along(b, &n);
    (lb - ha).max(la - hb)
}

/// The least overlap (m, at least 0) of two posed solids' extents over the separating-axis
/// candidates: each solid's own axes, their cross products and the line between their
/// centres. No less than the solids' penetration depth (the least overlap over every
/// direction).
fn least_overlap(a: &Posed, b: &Posed) -> f64 {
    let axes =
        |p: &Posed| -> Vec<Vector3<f64>> { (0..3).map(|i| p.rot.column(i).into_owned()).collect() };
    let mut dirs = axes(a);
    dirs.extend(axes(b));
    for x in axes(a) {
        for y in axes(b) {
            dirs.push(x.cross(&y));
        }
    }
    dirs.push(b.centre - a.centre);
    dirs.iter()
        .map(|n| -separation_along(a, b, n))
        .filter(|o| o.is_finite())
        .fold(f64::INFINITY, f64::min)
        .max(0.0)
}

/// The interval a posed solid covers along the unit direction `n`.
fn extent_along(p: &Posed, n: &Vector3<f64>) -> (f64, f64) {
    let c = p.centre.dot(n);
    if let Some(t) = p.shape.0.as_triangle() {
        let local = p.rot.tr_mul(n);
        let at = |v: &parry3d::math::Point<f32>| {
            f64::from(v.x) * local.x + f64::from(v.y) * local.y + f64::from(v.z) * local.z
        };
        let xs = [at(&t.a), at(&t.b), at(&t.c)];
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        return (c + lo, c + hi);
    }
    if let Some(hull) = p.shape.0.as_convex_polyhedron() {
        // Its points in its own frame (parry's, `f32`), turned into the common one.
        let local = p.rot.tr_mul(n);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in hull.points() {
            let x = f64::from(v.x) * local.x + f64::from(v.y) * local.y + f64::from(v.z) * local.z;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if lo <= hi {
            return (c + lo, c + hi);
        }
    }
    let w = p.support.half_width(&p.rot.tr_mul(n));
    (c - w, c + w)
}

/// Whether `b` is a closed triangle mesh holding `a`'s point: with their surfaces apart
/// (parry's test), `a` is then wholly inside `b`.
fn inside_exact(a: &Posed, b: &Posed) -> bool {
    b.exact && b.shape.0.contains_point(&b.pose, &(a.pose * a.inner))
}

/// The gap (m) between a shape's bounding sphere and a box (half extents `half`, `box_inv`
/// the inverse of its pose): a lower bound on the distance between the shape and the box,
/// exact for a sphere.
fn sphere_box_gap(s: &Posed, half: &[f64; 3], box_inv: &Pose) -> f64 {
    let c = box_inv.transform_point(&nalgebra::Point3::from(s.centre));
    let gap2: f64 = (0..3)
        .map(|i| {
            let d = (c[i].abs() - half[i]).max(0.0);
            d * d
        })
        .sum();
    gap2.sqrt() - s.radius
}

/// [`pair_gap`] of a moving shape and an obstacle, the box test first.
fn obstacle_gap(sh: &Posed, ob: &Obstacle) -> Option<f64> {
    let c = &ob.compiled;
    let (pose, centre, rot, quat) = &ob.posed;
    if let Some((half, inv)) = &ob.boxed {
        let g = sphere_box_gap(sh, half, inv);
        if g > BROAD_PHASE_MARGIN {
            return Some(g);
        }
    }
    let o = Posed {
        shape: &c.shape,
        pose: *pose,
        centre: *centre,
        rot: *rot,
        quat: *quat,
        radius: c.radius,
        support: c.support,
        inner: c.inner,
        exact: c.exact,
    };
    pair_gap(sh, &o)
}

/// How deep two primitives, each at its pose in one frame, interpenetrate (metres): the
/// depth along the direction that separates them soonest; 0 when they only touch or are
/// apart. parry3d's contact query on the true shapes (a cylinder is round, not its box).
pub fn penetration_depth(a: &Primitive, pose_a: &Pose, b: &Primitive, pose_b: &Pose) -> f64 {
    let (sa, fa) = a.to_parry();
    let (sb, fb) = b.to_parry();
    let ia = (pose_a * fa).cast::<f32>();
    let ib = (pose_b * fb).cast::<f32>();
    let depth_of = |sa: &SharedShape, sb: &SharedShape| match parry3d::query::contact(
        &ia, &*sa.0, &ib, &*sb.0, 0.0,
    ) {
        Ok(Some(c)) => f64::from(-c.dist).max(0.0),
        Ok(None) => 0.0,
        // Every pair of our primitives is supported; an unsupported pair counts as deep
        // so a gap in coverage can never hide an overlap.
        Err(_) => f64::INFINITY,
    };
    let mut surface = depth_of(&sa, &sb);
    // parry 0.25's contact calls overlapping cylinders and capsules apart at times
    // ([`parry_touch`]): where the pair is not proven apart, its depth is the least
    // overlap of the two solids' extents along the separating-axis candidates (each
    // solid's axes, their cross products and the line between their centres), which is
    // at least the true depth and exact for stacked and side-by-side solids.
    let curved =
        |p: &Primitive| matches!(p, Primitive::Cylinder { .. } | Primitive::Capsule { .. });
    if surface == 0.0 && (curved(a) || curved(b)) {
        let one = |p: &Primitive| {
            compile(&[LinkShape {
                name: String::new(),
                primitive: p.clone(),
                pose: Pose::identity(),
            }])
        };
        let (ca, cb) = (one(a), one(b));
        let (pa, pb) = (posed(&ca[0], pose_a), posed(&cb[0], pose_b));
        if pair_gap(&pa, &pb).is_none() {
            surface = least_overlap(&pa, &pb);
        }
    }
    // A closed triangle mesh's contact sees its surface only: a solid wholly inside it is
    // as deep as its point's distance to that surface.
    let held_inside = |outer: &SharedShape,
                       at: &parry3d::math::Isometry<f32>,
                       p: &Primitive,
                       pose: &parry3d::math::Isometry<f32>| {
        let (point, _) = inner_point(p);
        let q = pose * point;
        if outer.0.contains_point(at, &q) {
            f64::from(outer.0.distance_to_point(at, &q, false))
        } else {
            0.0
        }
    };
    let mut depth = surface;
    if a.mesh()
        .is_some_and(|m| m.collision == MeshCollision::Exact)
    {
        depth = depth.max(held_inside(&sa, &ia, b, &ib));
    }
    if b.mesh()
        .is_some_and(|m| m.collision == MeshCollision::Exact)
    {
        depth = depth.max(held_inside(&sb, &ib, a, &ia));
    }
    depth
}

impl<'m> CollisionWorld<'m> {
    /// A world with the robot alone. Self-collision is checked between bodies that are not
    /// neighbours in the chain, except the pairs the model allows.
    pub fn new(model: &'m RobotModel) -> Self {
        let bodies: Vec<Vec<Compiled>> = model.bodies.iter().map(|b| compile(&b.shapes)).collect();
        let allowed: Vec<(usize, usize)> = model
            .info
            .allowed_collision_pairs
            .iter()
            .filter_map(|(a, b)| Some((model.body_index(a)?, model.body_index(b)?)))
            .collect();
        let mut self_pairs = Vec::new();
        for i in 0..bodies.len() {
            for j in (i + 2)..bodies.len() {
                if allowed.contains(&(i, j)) || allowed.contains(&(j, i)) {
                    continue;
                }
                if !bodies[i].is_empty() && !bodies[j].is_empty() {
                    self_pairs.push((i, j));
                }
            }
        }
        CollisionWorld {
            model,
            bodies,
            self_pairs,
            tool: None,
            tool_digest: 0,
            obstacles: ObstacleStore::Own(Obstacles::new()),
        }
    }

    /// A world with the robot and a set of obstacles the caller keeps (and may update
    /// between worlds).
    pub fn with_obstacles(model: &'m RobotModel, obstacles: &'m Obstacles) -> Self {
        let mut w = CollisionWorld::new(model);
        w.obstacles = ObstacleStore::Borrowed(obstacles);
        w
    }

    /// A world with the robot and a shared set of obstacles: the caller updates its copy
    /// in place (`Arc::make_mut`) once the worlds built on it are dropped.
    pub fn with_shared_obstacles(
        model: &'m RobotModel,
        obstacles: std::sync::Arc<Obstacles>,
    ) -> Self {
        let mut w = CollisionWorld::new(model);
        w.obstacles = ObstacleStore::Shared(obstacles);
        w
    }

    /// Mounts a tool (shapes in the flange frame).
    pub fn set_tool(&mut self, tool: &Attached) {
        self.tool = Some((tool.name.clone(), compile(&tool.shapes)));
        self.tool_digest = crate::digest::Digest::new("tool")
            .shapes(&tool.shapes)
            .finish();
    }

    /// A digest of what the world's queries answer from: the robot model, the tool and the
    /// obstacles (not their names, which only name a contact).
    pub fn digest(&self) -> u128 {
        crate::digest::Digest::new("world")
            .u128(self.model.digest())
            .u128(self.tool_digest)
            .u128(self.obstacles.digest())
            .finish()
    }

    /// Adds a fixed obstacle at a pose in the robot's base frame, in a new slot; returns
    /// its index. (A world on a kept or shared set gets its own copy of it first.)
    pub fn add_obstacle(
        &mut self,
        name: &str,
        primitive: Primitive,
        pose: Pose,
    ) -> Result<usize, InvalidShape> {
        let own = match std::mem::replace(&mut self.obstacles, ObstacleStore::Own(Obstacles::new()))
        {
            ObstacleStore::Own(o) => o,
            ObstacleStore::Shared(o) => std::sync::Arc::unwrap_or_clone(o),
            ObstacleStore::Borrowed(o) => o.clone(),
        };
        self.obstacles = ObstacleStore::Own(own);
        match &mut self.obstacles {
            ObstacleStore::Own(o) => o.push(name, primitive, pose),
            _ => unreachable!("the store was just made the world's own"),
        }
    }

    /// The robot model.
    pub fn model(&self) -> &'m RobotModel {
        self.model
    }

    /// Number of obstacle slots (the highest obstacle index + 1).
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    fn name(&self, p: PartId, held: Option<&Attached>) -> String {
        match p {
            PartId::Link(i) => self.model.bodies[i].display_name.clone(),
            PartId::Tool => self.tool.as_ref().map(|t| t.0.clone()).unwrap_or_default(),
            PartId::Held => held.map(|h| h.name.clone()).unwrap_or_default(),
            PartId::Obstacle(i) => self
                .obstacles
                .get(i)
                .map(|o| o.name.clone())
                .unwrap_or_default(),
        }
    }

    /// The first contact at joint values `q`, or `None`. Covers links, tool and held object
    /// against every obstacle, non-neighbouring links against each other, and tool and held
    /// object against the links they are not mounted on. The held object is never tested
    /// against the tool (holding it is the intended contact); `ignore` lists further pairs
    /// a skill intends (a part and its slot at release, for instance), in either order.
    pub fn first_collision(
        &self,
        q: &[f64],
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> Result<Option<Contact>, KinError> {
        self.model.check_joints(q)?;
        let mut poses = Vec::with_capacity(self.model.dof() + 2);
        self.model.body_poses_into(q, &mut poses);
        let flange = poses[poses.len() - 1];
        let held_c = held.map(|h| compile(&h.shapes));
        Ok(self
            .first_collision_posed(&poses, &flange, held_c.as_deref(), ignore)
            .map(|(a, b)| Contact {
                a,
                a_name: self.name(a, held),
                b,
                b_name: self.name(b, held),
            }))
    }

    fn first_collision_posed<'a>(
        &'a self,
        poses: &[Pose],
        flange: &Pose,
        held: Option<&'a [Compiled]>,
        ignore: &[(PartId, PartId)],
    ) -> Option<(PartId, PartId)> {
        let mut scratch = Scratch::default();
        self.first_collision_scratch(poses, flange, held, ignore, &mut scratch)
    }

    /// Poses every moving part (every body, the tool, the held object) into one buffer;
    /// `movers` holds each part's range in it.
    fn pose_movers<'a>(
        &'a self,
        poses: &[Pose],
        flange: &Pose,
        held: Option<&'a [Compiled]>,
        s: &mut Scratch<'a>,
    ) {
        s.all.clear();
        s.movers.clear();
        let add = |id: PartId, shapes: &'a [Compiled], owner: &Pose, s: &mut Scratch<'a>| {
            let from = s.all.len();
            s.all.extend(shapes.iter().map(|c| posed(c, owner)));
            s.movers.push((id, from..s.all.len()));
        };
        for (i, shapes) in self.bodies.iter().enumerate() {
            add(PartId::Link(i), shapes, &poses[i], s);
        }
        if let Some((_, shapes)) = &self.tool {
            add(PartId::Tool, shapes, flange, s);
        }
        if let Some(shapes) = held {
            add(PartId::Held, shapes, flange, s);
        }
    }

    /// The first contact of the posed robot, in a fixed order: obstacles (by index, then
    /// part), the robot against itself, tool and held object against the links. When there
    /// is none, `s.rooms` holds what the query proved besides: for each moving shape the
    /// room it has to every obstacle, and for each pair of moving shapes tested the room
    /// between them (lower bounds on the distances, less [`SEPARATION_MARGIN`]), with the
    /// shapes' poses in `s.anchor`, for [`CollisionWorld::still_clear`].
    fn first_collision_scratch<'a>(
        &'a self,
        poses: &[Pose],
        flange: &Pose,
        held: Option<&'a [Compiled]>,
        ignore: &[(PartId, PartId)],
        s: &mut Scratch<'a>,
    ) -> Option<(PartId, PartId)> {
        let ignored = |a: PartId, b: PartId| {
            ignore
                .iter()
                .any(|&(x, y)| (x == a && y == b) || (x == b && y == a))
        };
        self.pose_movers(poses, flange, held, s);
        s.rooms.clear();
        // Per moving shape, the room to the nearest obstacle so far.
        s.obstacle_room.clear();
        s.obstacle_room.resize(s.all.len(), f64::INFINITY);

        // Against the fixed obstacles. The tree gives, per moving shape, the obstacles whose
        // box overlaps its bounding sphere's box widened by `ROOM_CAP`; every other
        // (obstacle, part) pair is more than `ROOM_CAP` apart (so the tests below would
        // reject it too), so only the candidates are tested, in the same order as all pairs
        // would be (obstacle, then part), and the first contact is the same.
        let (all, movers, room, tight) = (&s.all, &s.movers, &mut s.obstacle_room, &mut s.rooms);
        let mut test = |oi: usize, mi: usize| -> bool {
            let (id, range) = &movers[mi];
            let Some(ob) = self.obstacles.get(oi) else {
                return false;
            };
            if ignored(*id, PartId::Obstacle(oi)) {
                return false;
            }
            for si in range.clone() {
                let Some(lower) = obstacle_gap(&all[si], ob) else {
                    return true;
                };
                let r = lower - SEPARATION_MARGIN;
                if r < TIGHT {
                    tight.push(Room {
                        a: si,
                        b: OBSTACLE | oi,
                        room: r,
                    });
                } else {
                    room[si] = room[si].min(r);
                }
            }
            false
        };
        if self.obstacles.len() <= TREE_MIN_OBSTACLES {
            // A few obstacles: every pair, which costs less than the tree.
            for oi in 0..self.obstacles.len() {
                for (mi, (id, _)) in movers.iter().enumerate() {
                    if test(oi, mi) {
                        return Some((*id, PartId::Obstacle(oi)));
                    }
                }
            }
        } else {
            let tree = self.obstacles.tree();
            s.candidates.clear();
            for (mi, (_, range)) in movers.iter().enumerate() {
                for sh in &all[range.clone()] {
                    let q = Aabb::around(&sh.centre, [sh.radius + ROOM_CAP; 3]);
                    tree.query(&q, &mut s.stack, |oi| s.candidates.push((oi, mi)));
                }
            }
            s.candidates.sort_unstable();
            s.candidates.dedup();
            for &(oi, mi) in &s.candidates {
                if test(oi, mi) {
                    return Some((movers[mi].0, PartId::Obstacle(oi)));
                }
            }
            // The obstacles the tree left out are more than `ROOM_CAP` away.
            for r in room.iter_mut() {
                *r = r.min(ROOM_CAP - SEPARATION_MARGIN);
            }
        }
        for (si, r) in s
            .obstacle_room
            .iter()
            .enumerate()
            .filter(|r| r.1.is_finite())
        {
            s.rooms.push(Room {
                a: si,
                b: NO_SHAPE,
                room: *r,
            });
        }
        // Every pair of shapes of two parts: the first part touching the second, or the
        // rooms between them.
        let pair = |x: usize, y: usize, rooms: &mut Vec<Room>| -> bool {
            let (ra, rb) = (movers[x].1.clone(), movers[y].1.clone());
            for a in ra {
                for b in rb.clone() {
                    match pair_gap(&all[a], &all[b]) {
                        Some(g) => rooms.push(Room {
                            a,
                            b,
                            room: g - SEPARATION_MARGIN,
                        }),
                        None => return true,
                    }
                }
            }
            false
        };
        // Robot against itself.
        for &(i, j) in &self.self_pairs {
            if ignored(PartId::Link(i), PartId::Link(j)) {
                continue;
            }
            if pair(i, j, &mut s.rooms) {
                return Some((PartId::Link(j), PartId::Link(i)));
            }
        }
        // Tool and held object against the links they are not mounted on (the last body
        // carries the flange, and the body before it turns right next to the tool).
        let last = self.bodies.len() - 1;
        for (mi, &(id, _)) in movers.iter().enumerate().skip(self.bodies.len()) {
            for i in 0..last.saturating_sub(1) {
                if ignored(id, PartId::Link(i)) {
                    continue;
                }
                if pair(mi, i, &mut s.rooms) {
                    return Some((id, PartId::Link(i)));
                }
            }
        }
        s.anchor.clear();
        s.anchor
            .extend(s.all.iter().map(|p| (p.centre, p.quat, p.radius)));
        None
    }

    /// Each shape's pose at `poses` into `s.now`, and its travel since the anchor
    /// (`|Δc| + ‖R − R₀‖·r`, see [`Self::still_clear`]) into `s.travel`.
    fn travel_since_anchor<'a>(
        &'a self,
        poses: &[Pose],
        flange: &Pose,
        held: Option<&'a [Compiled]>,
        s: &mut Scratch<'a>,
    ) {
        // The shapes' poses alone (what the travel needs); a tight pair poses its two
        // shapes in full.
        s.now.clear();
        for (i, shapes) in self.bodies.iter().enumerate() {
            s.now.extend(shapes.iter().map(|c| (poses[i] * c.local, c)));
        }
        if let Some((_, shapes)) = &self.tool {
            s.now.extend(shapes.iter().map(|c| (flange * c.local, c)));
        }
        if let Some(shapes) = held {
            s.now.extend(shapes.iter().map(|c| (flange * c.local, c)));
        }
        s.travel.clear();
        s.travel
            .extend(s.now.iter().zip(&s.anchor).map(|((w, _), (c0, q0, r))| {
                let turn = 2.0 * (q0.inverse() * w.rotation).imag().norm();
                (w.translation.vector - c0).norm() + turn * r
            }));
    }

    /// The largest `λ ≥ 0` for which the rooms of the last query prove the whole straight
    /// joint segment from `poses` by a joint travel of `λ·delta` clear: each shape's
    /// travel since the anchor (as in [`Self::still_clear`]) plus how far the segment can
    /// carry its points ([`segments::Reach`], in proportion to `λ`) stays below its room,
    /// and a pair's below theirs (by their two travels, or by the one's travel relative to
    /// the other). 0 when a room is tight (it proves no segment) or used up already.
    /// Stops as soon as the answer is known to be below `enough` (then some value below
    /// it); an answer of at least `enough` may be less than the largest (still proven).
    fn clear_fraction<'a>(
        &'a self,
        poses: &[Pose],
        flange: &Pose,
        held: Option<&'a [Compiled]>,
        s: &mut Scratch<'a>,
        (reach, delta): (&segments::Reach, &[f64]),
        enough: f64,
    ) -> f64 {
        self.travel_since_anchor(poses, flange, held, s);
        // Slack over rate, two nanometres kept for the rounding of the sums.
        let per = |slack: f64, rate: f64| {
            let slack = slack - 2e-9;
            if slack.is_nan() || slack <= 0.0 {
                0.0
            } else if rate <= 0.0 {
                f64::INFINITY
            } else {
                slack / rate
            }
        };
        // Each shape's reach along the whole segment, once.
        s.reach.clear();
        s.reach
            .extend((0..s.travel.len()).map(|i| reach.along(i, delta)));
        let (now, travel, along) = (&s.now, &s.travel, &s.reach);
        let mut lambda = f64::INFINITY;
        for r in &s.rooms {
            if r.room < TIGHT {
                return 0.0;
            }
            let allowed = match r.b {
                NO_SHAPE => per(r.room - travel[r.a], along[r.a]),
                b => {
                    let apart = per(r.room - travel[r.a] - travel[b], along[r.a] + along[b]);
                    // The relative travel, asked only when the two travels constrain: below
                    // the fraction so far, or below what is asked (past it, the smaller of
                    // the two is a fraction the rooms prove as well).
                    if apart >= lambda || (enough > 0.0 && apart >= enough) {
                        apart
                    } else {
                        apart.max(per(
                            r.room - relative_travel(&s.anchor, now, r.a, b),
                            reach.between(r.a, b, delta),
                        ))
                    }
                }
            };
            lambda = lambda.min(allowed);
            if lambda.is_nan() || lambda <= 0.0 {
                return 0.0;
            }
            if lambda < enough {
                return lambda;
            }
        }
        lambda
    }

    /// Whether the robot posed at `poses` is proven clear by the rooms of the last query
    /// without contact (the anchor): each shape has moved, at any of its points, by at most
    /// `|Δc| + ‖R − R₀‖·r` (its centre's travel plus its turn at its bounding radius,
    /// `‖R − R₀‖ = 2·sin(θ/2)` for a turn by θ), so a pair whose travels together stay
    /// below its room at the anchor is still more than [`SEPARATION_MARGIN`] apart, and
    /// parry would report no contact for it. Exact for the sample: no bound on the joint
    /// speeds between samples is assumed, every sample is either tested or proven.
    ///
    /// A pair that had less than [`TIGHT`] room at the anchor (a finger next to the block
    /// it is about to take) is tested again here, by the same test as the full query.
    fn still_clear<'a>(
        &'a self,
        poses: &[Pose],
        flange: &Pose,
        held: Option<&'a [Compiled]>,
        s: &mut Scratch<'a>,
    ) -> bool {
        self.travel_since_anchor(poses, flange, held, s);
        let (now, travel) = (&s.now, &s.travel);
        let full = |i: usize| posed_world(now[i].1, now[i].0);
        s.rooms.iter().all(|r| {
            if r.room < TIGHT {
                return match r.b {
                    NO_SHAPE => false,
                    // A tight room names an obstacle the query met, so its slot is full.
                    b if b & OBSTACLE != 0 => self
                        .obstacles
                        .get(b & !OBSTACLE)
                        .is_none_or(|ob| obstacle_gap(&full(r.a), ob).is_some()),
                    b => pair_gap(&full(r.a), &full(b)).is_some(),
                };
            }
            match r.b {
                NO_SHAPE => travel[r.a] < r.room,
                // Two moving shapes: their distance is that of `b` to `a` in `a`'s frame, so
                // `b`'s travel relative to `a` bounds how much it shrank. That is much less
                // than their two travels when the joints between them hardly move (the
                // wrist's links while the base turns); asked only when the sum is too much.
                //
                // A pair whose travel outgrew its room is tested again, as a tight one is
                // (two links close beside each other stay close: testing the pair costs
                // far less than the query of the whole robot).
                b => {
                    travel[r.a] + travel[b] < r.room
                        || relative_travel(&s.anchor, now, r.a, b) < r.room
                        || pair_gap(&full(r.a), &full(b)).is_some()
                }
            }
        })
    }

    /// The first colliding sample along a joint path (samples as dense as the caller
    /// needs; [`crate::path`] produces them at ≤ 1 mm / 0.5°). Every sample is checked:
    /// one proven clear by the rooms of the last tested sample ([`Self::still_clear`]) is
    /// not queried again, so the answer is that of querying each sample.
    pub fn first_collision_along(
        &self,
        path: &[Vec<f64>],
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> Result<Option<PathContact>, KinError> {
        self.first_collision_along_with(path, None, held, ignore)
    }

    /// [`CollisionWorld::first_collision_along`] with every sample's body poses given
    /// (`bodies`: [`RobotModel::body_poses`] of each sample, one after the other), as the
    /// linear-move check has them already.
    pub(crate) fn first_collision_along_posed(
        &self,
        path: &[Vec<f64>],
        bodies: &[Pose],
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> Result<Option<PathContact>, KinError> {
        let per = self.model.dof() + 2;
        if bodies.len() != path.len() * per {
            // Not the poses of these samples: compute them.
            return self.first_collision_along_with(path, None, held, ignore);
        }
        self.first_collision_along_with(path, Some(bodies), held, ignore)
    }

    fn first_collision_along_with(
        &self,
        path: &[Vec<f64>],
        bodies: Option<&[Pose]>,
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> Result<Option<PathContact>, KinError> {
        // A path proven clear in this world before (`path::memo`) is clear.
        let key = crate::path::memo::active()
            .then(|| crate::path::memo::clear_path_key(self, path, held, ignore));
        if key.is_some_and(crate::path::memo::known_clear) {
            return Ok(None);
        }
        let found = self.first_collision_along_unmemoised(path, bodies, held, ignore);
        if let (Some(k), Ok(None)) = (key, &found) {
            crate::path::memo::put_clear(k);
        }
        found
    }

    fn first_collision_along_unmemoised(
        &self,
        path: &[Vec<f64>],
        bodies: Option<&[Pose]>,
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
    ) -> Result<Option<PathContact>, KinError> {
        let held_c = held.map(|h| compile(&h.shapes));
        let per = self.model.dof() + 2;
        let mut own = Vec::with_capacity(per);
        let mut scratch = Scratch::default();
        let mut anchored = false;
        let n = path.len();
        for (index, q) in path.iter().enumerate() {
            self.model.check_joints(q)?;
            let poses: &[Pose] = match bodies {
                Some(b) => &b[index * per..(index + 1) * per],
                None => {
                    self.model.body_poses_into(q, &mut own);
                    &own
                }
            };
            let flange = poses[poses.len() - 1];
            if anchored && self.still_clear(poses, &flange, held_c.as_deref(), &mut scratch) {
                continue;
            }
            if let Some((a, b)) = self.first_collision_scratch(
                poses,
                &flange,
                held_c.as_deref(),
                ignore,
                &mut scratch,
            ) {
                return Ok(Some(PathContact {
                    index,
                    fraction: if n > 1 {
                        index as f64 / (n - 1) as f64
                    } else {
                        0.0
                    },
                    contact: Contact {
                        a,
                        a_name: self.name(a, held),
                        b,
                        b_name: self.name(b, held),
                    },
                }));
            }
            anchored = true;
        }
        Ok(None)
    }
}

/// Reused buffers of the collision queries along a path (nothing is allocated per sample
/// once they have grown), and what the last query without contact proved.
#[derive(Default)]
struct Scratch<'a> {
    all: Vec<Posed<'a>>,
    movers: Vec<(PartId, std::ops::Range<usize>)>,
    candidates: Vec<(usize, usize)>,
    stack: Vec<usize>,
    obstacle_room: Vec<f64>,
    rooms: Vec<Room>,
    /// Per shape of `all` at the last query: its centre, rotation and bounding radius.
    anchor: Vec<(Vector3<f64>, UnitQuaternion<f64>, f64)>,
    /// Per shape, at the sample [`CollisionWorld::still_clear`] looks at: its pose and
    /// what it is.
    now: Vec<(Pose, &'a Compiled)>,
    travel: Vec<f64>,
    /// Per shape, its reach along the segment [`CollisionWorld::clear_fraction`] is asked.
    reach: Vec<f64>,
}

/// How far any point of shape `b` has moved, in shape `a`'s frame, since the anchor:
/// `|Δc| + ‖R − R₀‖·r_b` of `b`'s pose relative to `a`'s (see [`CollisionWorld::still_clear`]),
/// plus a micrometre for the rounding of the relative poses.
fn relative_travel(
    anchor: &[(Vector3<f64>, UnitQuaternion<f64>, f64)],
    now: &[(Pose, &Compiled)],
    a: usize,
    b: usize,
) -> f64 {
    let (ca0, qa0, _) = anchor[a];
    let (cb0, qb0, rb) = anchor[b];
    let (wa, wb) = (&now[a].0, &now[b].0);
    let qa0_inv = qa0.inverse();
    let qa_inv = wa.rotation.inverse();
    let at0 = qa0_inv * (cb0 - ca0);
    let at = qa_inv * (wb.translation.vector - wa.translation.vector);
    let turn0 = qa0_inv * qb0;
    let turn = qa_inv * wb.rotation;
    let t = (at - at0).norm() + 2.0 * (turn0.inverse() * turn).imag().norm() * rb;
    if t.is_finite() {
        t + 1e-6
    } else {
        f64::INFINITY
    }
}

/// A clearance proven at a query: shape `a` (an index into the posed shapes) and shape `b`
/// (or every obstacle when `b` is [`NO_SHAPE`]) are more than `room +`
/// [`SEPARATION_MARGIN`] apart.
struct Room {
    a: usize,
    b: usize,
    room: f64,
}

const NO_SHAPE: usize = usize::MAX;

/// Set in [`Room::b`] for a room to the one obstacle `b & !OBSTACLE`.
const OBSTACLE: usize = 1 << (usize::BITS - 2);

/// A pair with less room than this (m) at the anchor is tested again at every sample
/// instead of stopping the skip at once.
const TIGHT: f64 = 0.002;

/// How far (m) the rooms to the obstacles look: the tree is asked for the obstacles within
/// this distance of each moving shape's bounding sphere, and the room to any other is
/// taken as this much.
const ROOM_CAP: f64 = 0.05;

#[cfg(test)]
mod tests {
    use super::*;

    /// A pose at a random point of the box `xyz` (each axis's `(lo, hi)`) with random roll,
    /// pitch and yaw.
    fn random_pose(rng: &mut SplitMix64, xyz: [(f64, f64); 3]) -> Pose {
        let at = xyz.map(|(lo, hi)| rng.range(lo, hi));
        let rpy = [
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        ];
        crate::pose::from_xyz_rpy(at, rpy)
    }
    use crate::rng::SplitMix64;

    impl CollisionWorld<'_> {
        /// The obstacle test without the tree: every (obstacle, part) pair in order, as
        /// before the tree existed.
        fn first_obstacle_contact_brute(
            &self,
            q: &[f64],
            ignore: &[(PartId, PartId)],
        ) -> Option<(PartId, PartId)> {
            let mut poses = Vec::new();
            self.model.body_poses_into(q, &mut poses);
            let flange = poses[poses.len() - 1];
            let mut movers: Vec<(PartId, Vec<Posed>)> = Vec::new();
            for (i, shapes) in self.bodies.iter().enumerate() {
                movers.push((
                    PartId::Link(i),
                    shapes.iter().map(|c| posed(c, &poses[i])).collect(),
                ));
            }
            if let Some((_, shapes)) = &self.tool {
                movers.push((
                    PartId::Tool,
                    shapes.iter().map(|c| posed(c, &flange)).collect(),
                ));
            }
            for (oi, ob) in self.obstacles.slots.iter().enumerate() {
                let Some(ob) = ob else { continue };
                let (c, pose, boxed) = (&ob.compiled, &ob.pose, &ob.boxed);
                let o = posed(c, pose);
                for (id, shapes) in &movers {
                    if ignore.contains(&(*id, PartId::Obstacle(oi))) {
                        continue;
                    }
                    let touches = |s: &Posed| {
                        if let Some((half, inv)) = boxed {
                            if sphere_clear_of_box(s, half, inv) {
                                return false;
                            }
                        }
                        hit(s, &o)
                    };
                    if shapes.iter().any(touches) {
                        return Some((*id, PartId::Obstacle(oi)));
                    }
                }
            }
            None
        }
    }

    fn random_primitive(rng: &mut SplitMix64, kind: u64) -> Primitive {
        let mut size = || rng.range(0.002, 0.3);
        match kind % 4 {
            0 => Primitive::Box {
                half_extents: [size(), size(), size()],
            },
            1 => Primitive::Sphere { radius: size() },
            2 => Primitive::Cylinder {
                radius: size(),
                half_length: size(),
            },
            _ => Primitive::Capsule {
                radius: size(),
                half_length: size(),
            },
        }
    }

    /// The separating-axis cull never drops a pair parry calls intersecting: random pairs
    /// of every kind of primitive at random poses, many of them touching or a few
    /// micrometres apart (a thin plate against a shape just over it included), each
    /// compared with parry's own test. It must also cull most of the pairs whose bounding
    /// spheres overlap and which are apart, or it would not be worth its cost.
    #[test]
    fn separating_axes_never_cull_a_contact_parry_reports() {
        let mut rng = SplitMix64::new(7);
        let (mut touching, mut culled, mut apart) = (0, 0, 0);
        for i in 0..200_000u64 {
            let pa = random_primitive(&mut rng, i);
            let pb = if i % 5 == 0 {
                // A thin plate, the obstacle the samples must not step over.
                Primitive::Box {
                    half_extents: [rng.range(0.05, 0.5), rng.range(0.05, 0.5), 0.0005],
                }
            } else {
                random_primitive(&mut rng, i / 4)
            };
            let rpy = |rng: &mut SplitMix64| {
                [
                    rng.range(-3.2, 3.2),
                    rng.range(-1.6, 1.6),
                    rng.range(-3.2, 3.2),
                ]
            };
            let ra = rpy(&mut rng);
            let rb = rpy(&mut rng);
            let xa = crate::pose::from_xyz_rpy([0.0; 3], ra);
            let reach = pa.bounding_radius() + pb.bounding_radius();
            let mut xb = crate::pose::from_xyz_rpy(
                [
                    rng.range(-reach, reach),
                    rng.range(-reach, reach),
                    rng.range(-reach, reach),
                ],
                rb,
            );
            let ca = compile(&[LinkShape {
                name: "a".into(),
                primitive: pa.clone(),
                pose: Pose::identity(),
            }]);
            let cb = compile(&[LinkShape {
                name: "b".into(),
                primitive: pb.clone(),
                pose: Pose::identity(),
            }]);
            if i % 3 == 0 {
                // Slide b along the line of centres to just touching (parry's distance),
                // then a few micrometres either side of it.
                let a0 = posed(&ca[0], &xa);
                let b0 = posed(&cb[0], &xb);
                if let Ok(d) =
                    parry3d::query::distance(&a0.pose, &*a0.shape.0, &b0.pose, &*b0.shape.0)
                {
                    let dir = (b0.centre - a0.centre)
                        .try_normalize(0.0)
                        .unwrap_or_else(Vector3::z);
                    let shift = -f64::from(d) + rng.range(-2e-5, 2e-5);
                    xb.translation.vector += dir * shift;
                }
            }
            let a = posed(&ca[0], &xa);
            let b = posed(&cb[0], &xb);
            let parry_hit =
                parry3d::query::intersection_test(&a.pose, &*a.shape.0, &b.pose, &*b.shape.0)
                    .unwrap_or(true);
            let cull = separated(&a, &b);
            assert!(
                !(parry_hit && cull),
                "{pa:?} at {xa:?} and {pb:?} at {xb:?}: parry reports a contact, the cull drops it"
            );
            if parry_hit {
                touching += 1;
            } else if (a.centre - b.centre).norm() <= a.radius + b.radius {
                apart += 1;
                culled += usize::from(cull);
            }
        }
        assert!(touching > 20_000, "{touching} touching pairs");
        assert!(
            culled * 2 > apart,
            "{culled} of {apart} apart pairs with overlapping spheres culled"
        );
    }

    /// Along a path, skipping the samples the rooms prove clear finds the same first
    /// contact at the same sample as querying every sample: random joint paths through
    /// random obstacles, thin plates among them (1 mm, the obstacle a coarse step would
    /// jump over), with the tool and a held box, at the 1° spacing of joint moves.
    #[test]
    fn rooms_skip_no_contact_along_a_path() {
        for robot in ["abb_irb140", "ur5e", "kuka_iiwa14"] {
            let m = RobotModel::shipped(robot).unwrap();
            let mut rng = SplitMix64::new(23);
            let (mut hits, mut clear, mut skipped, mut total) = (0, 0, 0usize, 0usize);
            for world_no in 0..30 {
                let mut w = CollisionWorld::new(&m);
                w.set_tool(&Attached {
                    name: "tool".into(),
                    shapes: vec![LinkShape {
                        name: "tool".into(),
                        primitive: Primitive::Box {
                            half_extents: [0.03, 0.03, 0.06],
                        },
                        pose: crate::pose::from_xyz_rpy([0.0, 0.0, 0.06], [0.0; 3]),
                    }],
                });
                let held = Attached {
                    name: "held".into(),
                    shapes: vec![LinkShape {
                        name: "held".into(),
                        primitive: Primitive::Box {
                            half_extents: [0.02, 0.02, 0.02],
                        },
                        pose: crate::pose::from_xyz_rpy([0.0, 0.0, 0.14], [0.0; 3]),
                    }],
                };
                // 6 obstacles take the all-pairs path, 30 the tree.
                let count = if world_no % 2 == 0 { 6 } else { 30 };
                for i in 0..count {
                    let prim = if i % 3 == 0 {
                        Primitive::Box {
                            half_extents: [rng.range(0.05, 0.4), rng.range(0.05, 0.4), 0.0005],
                        }
                    } else {
                        let size = rng.range(0.01, 0.06);
                        random_primitive(&mut rng, i as u64).clone_sized(size)
                    };
                    let at = random_pose(&mut rng, [(-1.0, 1.0), (-1.0, 1.0), (0.0, 1.3)]);
                    w.add_obstacle(&format!("o{i}"), prim, at).unwrap();
                }
                for k in 0..20 {
                    let a = m.random_joints(&mut rng);
                    let b = m.random_joints(&mut rng);
                    let path = crate::path::interpolate_joint_move(&m, &a, &b, 1f64.to_radians())
                        .unwrap()
                        .samples;
                    let h = (k % 2 == 0).then_some(&held);
                    let ignore = [(PartId::Tool, PartId::Obstacle(1))];
                    let want = path.iter().enumerate().find_map(|(i, q)| {
                        w.first_collision(q, h, &ignore).unwrap().map(|c| (i, c))
                    });
                    let got = w.first_collision_along(&path, h, &ignore).unwrap();
                    assert_eq!(
                        got.as_ref().map(|g| (g.index, g.contact.clone())),
                        want,
                        "{robot}, world {world_no}, path {k}"
                    );
                    // How many samples the rooms proved (counted on the clear prefix).
                    let end = got.as_ref().map_or(path.len(), |g| g.index);
                    let held_c = h.map(|h| compile(&h.shapes));
                    let mut s = Scratch::default();
                    let mut poses = Vec::new();
                    let mut anchored = false;
                    for q in &path[..end] {
                        m.body_poses_into(q, &mut poses);
                        let flange = poses[poses.len() - 1];
                        total += 1;
                        if anchored && w.still_clear(&poses, &flange, held_c.as_deref(), &mut s) {
                            skipped += 1;
                            continue;
                        }
                        let none = w
                            .first_collision_scratch(
                                &poses,
                                &flange,
                                held_c.as_deref(),
                                &ignore,
                                &mut s,
                            )
                            .is_none();
                        assert!(none);
                        anchored = true;
                    }
                    if want.is_some() {
                        hits += 1;
                    } else {
                        clear += 1;
                    }
                }
            }
            assert!(
                hits > 50 && clear > 20,
                "{robot}: {hits} hits, {clear} clear"
            );
            // The IRB 140 proves 89 % of these samples clear, the LBR iiwa 14 82 %, the
            // UR5e 65 %: its random paths run its wrist links within millimetres of each
            // other, which only their travel relative to each other proves apart (2 % by
            // their two travels alone).
            let percent = match robot {
                "ur5e" => 60,
                "kuka_iiwa14" => 78,
                _ => 85,
            };
            assert!(
                skipped * 100 > total * percent,
                "{robot}: {skipped} of {total} samples proven clear"
            );
        }
    }

    impl Primitive {
        fn clone_sized(&self, size: f64) -> Primitive {
            match *self {
                Primitive::Box { .. } => Primitive::Box {
                    half_extents: [size; 3],
                },
                Primitive::Sphere { .. } => Primitive::Sphere { radius: size },
                Primitive::Cylinder { .. } => Primitive::Cylinder {
                    radius: size,
                    half_length: size * 1.5,
                },
                Primitive::Capsule { .. } | Primitive::Mesh(_) => Primitive::Capsule {
                    radius: size,
                    half_length: size,
                },
            }
        }
    }

    /// The tree finds the same first obstacle contact as testing every pair, on random
    /// arm configurations among 60 random obstacles of every kind (a good share of them touching
    /// the arm somewhere), with some pairs ignored.
    #[test]
    fn tree_finds_the_same_first_contact_as_all_pairs() {
        for robot in ["abb_irb140", "ur5e"] {
            let m = RobotModel::shipped(robot).unwrap();
            let mut rng = SplitMix64::new(11);
            let mut w = CollisionWorld::new(&m);
            w.set_tool(&Attached {
                name: "tool".into(),
                shapes: vec![LinkShape {
                    name: "tool".into(),
                    primitive: Primitive::Box {
                        half_extents: [0.03, 0.03, 0.06],
                    },
                    pose: crate::pose::from_xyz_rpy([0.0, 0.0, 0.06], [0.0; 3]),
                }],
            });
            for i in 0..60 {
                let size = rng.range(0.005, 0.04);
                let prim = match i % 4 {
                    0 => Primitive::Box {
                        half_extents: [size, rng.range(0.005, 0.04), rng.range(0.005, 0.04)],
                    },
                    1 => Primitive::Sphere { radius: size },
                    2 => Primitive::Cylinder {
                        radius: size,
                        half_length: rng.range(0.005, 0.04),
                    },
                    _ => Primitive::Capsule {
                        radius: size,
                        half_length: rng.range(0.0, 0.04),
                    },
                };
                let at = random_pose(&mut rng, [(-1.0, 1.0), (-1.0, 1.0), (0.1, 1.3)]);
                w.add_obstacle(&format!("o{i}"), prim, at).unwrap();
            }
            let ignore = [
                (PartId::Tool, PartId::Obstacle(3)),
                (PartId::Link(2), PartId::Obstacle(7)),
            ];
            let (mut hits, mut clear) = (0, 0);
            for _ in 0..2000 {
                let q = m.random_joints(&mut rng);
                let mut poses = Vec::new();
                m.body_poses_into(&q, &mut poses);
                let flange = poses[poses.len() - 1];
                let got = w
                    .first_collision_posed(&poses, &flange, None, &ignore)
                    .filter(|(_, b)| matches!(b, PartId::Obstacle(_)));
                let want = w.first_obstacle_contact_brute(&q, &ignore);
                // Where an obstacle is hit, the tree's answer is that obstacle contact
                // (self-collision is tested after the obstacles).
                if want.is_some() {
                    assert_eq!(got, want, "{robot} at {q:?}");
                    hits += 1;
                } else {
                    assert!(got.is_none(), "{robot} at {q:?}: {got:?}");
                    clear += 1;
                }
            }
            assert!(
                hits > 100 && clear > 100,
                "{robot}: {hits} hits, {clear} clear"
            );
        }
    }

    /// A kept set changed slot by slot (obstacles moved, removed, put back, new slots)
    /// answers every query as a world built afresh from the same obstacles in slot order:
    /// the same first contact and the same rooms, with the tree refitted or rebuilt.
    #[test]
    fn a_kept_set_answers_as_a_fresh_world() {
        let m = RobotModel::shipped("abb_irb140").unwrap();
        let mut rng = SplitMix64::new(5);
        let random_obstacle = |rng: &mut SplitMix64| {
            let prim = Primitive::Box {
                half_extents: [
                    rng.range(0.01, 0.08),
                    rng.range(0.01, 0.08),
                    rng.range(0.01, 0.08),
                ],
            };
            let at = crate::pose::from_xyz_rpy(
                [
                    rng.range(-0.9, 0.9),
                    rng.range(-0.9, 0.9),
                    rng.range(0.0, 1.2),
                ],
                [0.0, 0.0, rng.range(-3.0, 3.0)],
            );
            (prim, at)
        };
        // Slot i: obstacle `o{i}` with its primitive and pose, or none.
        let mut slots: Vec<Option<(Primitive, Pose)>> =
            (0..80).map(|_| Some(random_obstacle(&mut rng))).collect();
        let mut kept = Obstacles::new();
        for (i, s) in slots.iter().enumerate() {
            let (prim, at) = s.clone().unwrap();
            kept.place(i, i as u64, &format!("o{i}"), || prim, at)
                .unwrap();
        }
        // Each new shape its own key.
        let mut keys = 1000;
        let ignore = [(PartId::Tool, PartId::Obstacle(3))];
        let mut hits = 0;
        for round in 0..40 {
            // A few slots move, empty or fill; every tenth round many (the tree is built
            // again), and now and then the set grows or shrinks.
            let changes = if round % 10 == 9 { 30 } else { 3 };
            for _ in 0..changes {
                let i = (rng.next_u64() % slots.len() as u64) as usize;
                if rng.next_u64().is_multiple_of(4) {
                    slots[i] = None;
                    kept.clear(i);
                } else {
                    let (prim, at) = random_obstacle(&mut rng);
                    slots[i] = Some((prim.clone(), at));
                    // A new key: the slot holds another shape.
                    keys += 1;
                    kept.place(i, keys, &format!("o{i}"), || prim, at).unwrap();
                }
            }
            if round == 20 {
                slots.push(Some(random_obstacle(&mut rng)));
                let (prim, at) = slots[80].clone().unwrap();
                kept.place(80, 80, "o80", || prim, at).unwrap();
            }
            if round == 30 {
                slots.truncate(70);
                kept.truncate(70);
            }
            let mut fresh = Obstacles::new();
            for (i, s) in slots.iter().enumerate() {
                if let Some((prim, at)) = s.clone() {
                    fresh
                        .place(i, i as u64, &format!("o{i}"), || prim, at)
                        .unwrap();
                }
            }
            let a = CollisionWorld::with_obstacles(&m, &kept);
            let b = CollisionWorld::with_shared_obstacles(&m, std::sync::Arc::new(fresh));
            for _ in 0..50 {
                let q = m.random_joints(&mut rng);
                let mut poses = Vec::new();
                m.body_poses_into(&q, &mut poses);
                let flange = poses[poses.len() - 1];
                let (mut sa, mut sb) = (Scratch::default(), Scratch::default());
                let got = a.first_collision_scratch(&poses, &flange, None, &ignore, &mut sa);
                let want = b.first_collision_scratch(&poses, &flange, None, &ignore, &mut sb);
                assert_eq!(got, want, "round {round} at {q:?}");
                if got.is_none() {
                    let rooms = |s: &Scratch| {
                        s.rooms
                            .iter()
                            .map(|r| (r.a, r.b, r.room.to_bits()))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(rooms(&sa), rooms(&sb), "round {round} at {q:?}");
                } else {
                    hits += 1;
                }
            }
        }
        assert!(hits > 100, "{hits} hits");
    }

    /// A prism of `n` sides along parry's y axis: inscribed in the cylinder of radius `r`
    /// and half height `h` (its vertices on it), or circumscribed about it.
    fn prism(h: f64, r: f64, n: usize, circumscribed: bool) -> SharedShape {
        let rr = if circumscribed {
            r / (std::f64::consts::PI / n as f64).cos()
        } else {
            r
        };
        let mut pts = Vec::new();
        for k in 0..n {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            for y in [-h, h] {
                pts.push(parry3d::math::Point::new(
                    (rr * t.cos()) as f32,
                    y as f32,
                    (rr * t.sin()) as f32,
                ));
            }
        }
        SharedShape::convex_hull(&pts).unwrap()
    }

    /// Two solids whose polyhedral insides overlap are never reported apart — for every
    /// pair of boxes, cylinders, capsules and balls in random poses (parry 0.25's GJK alone
    /// reports about 1 % of the overlapping cylinder and capsule pairs apart) — and of the
    /// pairs whose polyhedral outsides are apart at most 1 % are called touching (near
    /// pairs whose separation parry's directions do not prove).
    #[test]
    fn curved_pairs_parry_calls_apart_are_checked() {
        let mut rng = SplitMix64::new(17);
        let kinds = ["box", "cylinder", "capsule", "ball"];
        let (mut overlapping, mut apart, mut called_touching) = (0, 0, 0);
        for ka in kinds {
            for kb in kinds {
                for _ in 0..400 {
                    let solid = |k: &str, rng: &mut SplitMix64| {
                        let (h, r) = (rng.range(0.005, 0.05), rng.range(0.003, 0.03));
                        // The primitive, a polyhedron inside it and one around it (parry's
                        // frame: the primitive's `to_parry` shape at the identity).
                        match k {
                            "box" => {
                                let b = Primitive::Box {
                                    half_extents: [r, h, r],
                                };
                                let c = b.to_parry().0;
                                (b, c.clone(), c)
                            }
                            "cylinder" => (
                                Primitive::Cylinder {
                                    radius: r,
                                    half_length: h,
                                },
                                prism(h, r, 64, false),
                                prism(h, r, 64, true),
                            ),
                            "capsule" => (
                                Primitive::Capsule {
                                    radius: r,
                                    half_length: h,
                                },
                                // Capsules are along z in parry: inside, a box; outside,
                                // the box around it.
                                SharedShape::cuboid((r * 0.7) as f32, (r * 0.7) as f32, h as f32),
                                SharedShape::cuboid(r as f32, r as f32, (h + r) as f32),
                            ),
                            _ => (
                                Primitive::Sphere { radius: r },
                                SharedShape::cuboid(
                                    (r * 0.57) as f32,
                                    (r * 0.57) as f32,
                                    (r * 0.57) as f32,
                                ),
                                SharedShape::cuboid(r as f32, r as f32, r as f32),
                            ),
                        }
                    };
                    let (pa, ina, outa) = solid(ka, &mut rng);
                    let (pb, inb, outb) = solid(kb, &mut rng);
                    let wa = random_pose(&mut rng, [(-0.04, 0.04), (-0.04, 0.04), (-0.04, 0.04)]);
                    let wb = Pose::identity();
                    let ca = compile(&[LinkShape {
                        name: "a".into(),
                        primitive: pa,
                        pose: Pose::identity(),
                    }]);
                    let cb = compile(&[LinkShape {
                        name: "b".into(),
                        primitive: pb,
                        pose: Pose::identity(),
                    }]);
                    let (a, b) = (posed(&ca[0], &wa), posed(&cb[0], &wb));
                    let inside =
                        parry3d::query::intersection_test(&a.pose, &*ina.0, &b.pose, &*inb.0)
                            .unwrap();
                    let outside =
                        parry3d::query::intersection_test(&a.pose, &*outa.0, &b.pose, &*outb.0)
                            .unwrap();
                    let touch = pair_gap(&a, &b).is_none();
                    if inside {
                        overlapping += 1;
                        assert!(touch, "{ka} at {wa:?} against {kb}: reported apart");
                    }
                    if !outside {
                        apart += 1;
                        if touch {
                            // Conservative: parry's directions did not prove this pair
                            // apart (it is near: its polytopes are close).
                            called_touching += 1;
                        }
                    }
                }
            }
        }
        assert!(
            overlapping > 2000 && apart > 1000,
            "{overlapping} overlapping, {apart} apart"
        );
        // Of the pairs apart, few are called touching: those parry misjudges close up.
        assert!(
            called_touching * 100 <= apart,
            "{called_touching} of {apart} pairs apart called touching"
        );
        eprintln!(
            "{overlapping} overlapping, {apart} apart, {called_touching} of them called touching"
        );
    }

    /// An exact triangle mesh (a closed box of 12 triangles) against cylinders and
    /// capsules in random poses answers as the box solid does: a curved solid whose
    /// polytope inside overlaps the box is never reported apart from the mesh (parry's
    /// per-triangle GJK has the curved-pair fault too), and the mesh is not called touching
    /// much more often than the box.
    #[test]
    fn an_exact_mesh_against_curved_solids_answers_as_its_solid() {
        let mut rng = SplitMix64::new(23);
        let (mut overlapping, mut mesh_only) = (0, 0);
        let mut tries = 0;
        for kb in ["cylinder", "capsule"] {
            for _ in 0..1500 {
                tries += 1;
                let half = [
                    rng.range(0.005, 0.05),
                    rng.range(0.005, 0.05),
                    rng.range(0.005, 0.05),
                ];
                let corners: Vec<nalgebra::Point3<f64>> = (0..8)
                    .map(|i| {
                        let sign = |bit: usize| if i & bit != 0 { 1.0 } else { -1.0 };
                        nalgebra::Point3::new(
                            half[0] * sign(1),
                            half[1] * sign(2),
                            half[2] * sign(4),
                        )
                    })
                    .collect();
                // The six faces, two triangles each, wound outwards.
                let faces: [[u32; 4]; 6] = [
                    [0, 2, 6, 4],
                    [1, 5, 7, 3],
                    [0, 4, 5, 1],
                    [2, 3, 7, 6],
                    [0, 1, 3, 2],
                    [4, 6, 7, 5],
                ];
                let triangles: Vec<[u32; 3]> = faces
                    .iter()
                    .flat_map(|f| [[f[0], f[2], f[1]], [f[0], f[3], f[2]]])
                    .collect();
                let mesh = crate::mesh::TriangleMesh {
                    vertices: corners,
                    triangles,
                };
                let solid = crate::mesh::MeshSolid::new(
                    &mesh,
                    MeshCollision::Exact,
                    std::path::Path::new("box.stl"),
                )
                .expect("a closed box mesh");
                let (h, r) = (rng.range(0.005, 0.05), rng.range(0.003, 0.03));
                let (pb, inb) = match kb {
                    "cylinder" => (
                        Primitive::Cylinder {
                            radius: r,
                            half_length: h,
                        },
                        prism(h, r, 64, false),
                    ),
                    _ => (
                        Primitive::Capsule {
                            radius: r,
                            half_length: h,
                        },
                        SharedShape::cuboid((r * 0.7) as f32, (r * 0.7) as f32, h as f32),
                    ),
                };
                let wb = random_pose(&mut rng, [(-0.06, 0.06), (-0.06, 0.06), (-0.06, 0.06)]);
                let link = |name: &str, primitive: Primitive| {
                    compile(&[LinkShape {
                        name: name.into(),
                        primitive,
                        pose: Pose::identity(),
                    }])
                };
                let cm = link("mesh", Primitive::Mesh(MeshShape(Arc::new(solid))));
                let cbox = link("box", Primitive::Box { half_extents: half });
                let cb = link("b", pb);
                let (m, bx, b) = (
                    posed(&cm[0], &Pose::identity()),
                    posed(&cbox[0], &Pose::identity()),
                    posed(&cb[0], &wb),
                );
                let cuboid = SharedShape::cuboid(half[0] as f32, half[1] as f32, half[2] as f32);
                let inside =
                    parry3d::query::intersection_test(&m.pose, &*cuboid.0, &b.pose, &*inb.0)
                        .unwrap();
                let mesh_touch = pair_gap(&m, &b).is_none();
                let box_touch = pair_gap(&bx, &b).is_none();
                if inside {
                    overlapping += 1;
                    assert!(
                        mesh_touch,
                        "{kb} at {wb:?} against the box mesh {half:?}: reported apart"
                    );
                }
                if mesh_touch && !box_touch {
                    mesh_only += 1;
                }
            }
        }
        assert!(overlapping > 500, "{overlapping} overlapping of {tries}");
        assert!(
            mesh_only * 100 <= tries,
            "{mesh_only} of {tries} touching the mesh only"
        );
        eprintln!("{overlapping} overlapping of {tries}, {mesh_only} touching the mesh only");
    }

    /// Two overlapping, nearly coaxial cylinders (a bit 2.75 mm into a nut, 0.1 mm off its
    /// axis), which parry 0.25's contact calls apart: they touch, and the depth is the
    /// overlap along their common axis, 2.75 mm.
    #[test]
    fn nearly_coaxial_cylinders_overlap() {
        let bit = Primitive::Cylinder {
            radius: 0.004,
            half_length: 0.02,
        };
        let nut = Primitive::Cylinder {
            radius: 0.0065,
            half_length: 0.003,
        };
        let at_bit = crate::pose::from_xyz_rpy([0.0001, 0.0, 0.02025], [0.0; 3]);
        let d = penetration_depth(&bit, &at_bit, &nut, &Pose::identity());
        assert!((0.0027..=0.00276).contains(&d), "{d}");
        let ca = compile(&[LinkShape {
            name: "bit".into(),
            primitive: bit,
            pose: Pose::identity(),
        }]);
        let cb = compile(&[LinkShape {
            name: "nut".into(),
            primitive: nut,
            pose: Pose::identity(),
        }]);
        assert!(pair_gap(&posed(&ca[0], &at_bit), &posed(&cb[0], &Pose::identity())).is_none());
    }
}
