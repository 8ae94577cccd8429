//! Object poses in the cell as the task proceeds: from the declared frames, from slots and
//! stacks, from releases, and from goal-region choices.

use robotc_geometry::collision::MeshShape;
use robotc_geometry::mesh::MeshCollision;
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::Primitive;
use robotc_sema::ir::{PoseRecord, Value};
use robotc_sema::model::{Object, Parent, Program, Region, Shape};
use robotc_sema::world::{Loc, World};
use std::collections::HashMap;

// The frames of the cell, each relative to its parent. They are the one definition of where
// things are: the verifier's scene below and the runtime's scene graph both compose them.

/// An object's declared offset in its parent's frame (the world, an object or a slot).
pub fn offset_in_parent(o: &Object) -> Pose {
    pose::from_xyz_rpy(o.offset.xyz, o.offset.rpy)
}

/// A slot's frame in its owner's frame.
pub fn slot_in_owner(p: &Program, s: usize) -> Pose {
    let slot = &p.slots[s];
    pose::from_xyz_rpy(slot.pose.xyz, slot.pose.rpy)
}

/// Where an object stands on another object `x`, in `x`'s frame: its `top` slot if it has
/// one, else the centre of its top face.
pub fn top_in_owner(p: &Program, x: usize) -> Pose {
    match p.slot_named(x, "top") {
        Some(s) => slot_in_owner(p, s),
        None => pose::from_xyz_rpy([0.0, 0.0, p.objects[x].size()[2]], [0.0; 3]),
    }
}

/// A goal region's frame (its centre) in its parent's frame.
pub fn region_in_parent(r: &Region) -> Pose {
    pose::from_xyz_rpy(r.center.xyz, r.center.rpy)
}

pub fn pose_record(p: &Pose) -> PoseRecord {
    let t = p.translation.vector;
    PoseRecord {
        position_m: [t.x, t.y, t.z],
        quaternion_wxyz: pose::quaternion_wxyz(&p.rotation),
    }
}

/// The pose an IR record stands for: what the simulator and the backends move to (a
/// record that is no pose, which verification never writes, is the identity). The round
/// trip through [`pose_record`] may move the last bits (the quaternion is normalised
/// again), so verification checks a motion to this pose, the one that is executed.
pub fn pose_of_record(r: &PoseRecord) -> Pose {
    pose::from_xyz_quat_wxyz(r.position_m, r.quaternion_wxyz).unwrap_or_else(|_| Pose::identity())
}

/// The collision shape of an object and its centre relative to the object's frame (whose
/// origin is the centre of its bottom face). A mesh body is its solid (the checker loaded
/// it; a file changed since that cannot be read again is its bounding box, which contains
/// it), with the frame at the centre of its bounding box's bottom face.
pub fn shape_of(o: &Object) -> Option<(Primitive, Pose)> {
    if let Some(m) = &o.props.mesh {
        let collision = if m.exact {
            MeshCollision::Exact
        } else {
            MeshCollision::Hull
        };
        let [lo, hi] = m.bounds;
        let half = [0, 1, 2].map(|i| (hi[i] - lo[i]) / 2.0);
        let centre = pose::from_xyz_rpy([0.0, 0.0, half[2]], [0.0; 3]);
        return Some(
            match robotc_geometry::mesh::load_solid(&m.path, m.scale, collision) {
                Ok(solid) => (Primitive::Mesh(MeshShape(solid)), centre),
                Err(_) => (Primitive::Box { half_extents: half }, centre),
            },
        );
    }
    let s = o.props.size?;
    if s.iter().any(|v| *v <= 0.0) {
        return None;
    }
    let centre = pose::from_xyz_rpy([0.0, 0.0, s[2] / 2.0], [0.0; 3]);
    Some(match o.props.shape {
        Some(Shape::Cylinder) => (
            Primitive::Cylinder {
                radius: s[0].max(s[1]) / 2.0,
                half_length: s[2] / 2.0,
            },
            centre,
        ),
        _ => (
            Primitive::Box {
                half_extents: [s[0] / 2.0, s[1] / 2.0, s[2] / 2.0],
            },
            centre,
        ),
    })
}

/// One sample of a goal region: the object's pose in the cell, and where that is in the
/// region's frame (offset from its centre, rotation about z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegionSample {
    pub pose: Pose,
    pub offset: [f64; 3],
    pub yaw: f64,
    /// Its place in the region's sampling order (centre first), the key of its priority.
    pub index: usize,
}

impl RegionSample {
    /// The sample as a diagnostic names it: "[+50, -50, 0] mm, yaw 45°" from the centre.
    pub fn describe(&self) -> String {
        let mm = |v: f64| {
            let r = (v * 1000.0).round();
            if r == 0.0 {
                "0".to_string()
            } else {
                format!("{r:+}")
            }
        };
        format!(
            "[{}, {}, {}] mm from its centre, yaw {:.0}°",
            mm(self.offset[0]),
            mm(self.offset[1]),
            mm(self.offset[2]),
            self.yaw.to_degrees()
        )
    }
}

/// How far (m, rad) a released object may be from the pose its place asked for and still
/// be recorded there: rounding, not a robot's accuracy (the closed-form IK and forward
/// kinematics put it about 1e-15 m away).
pub const RELEASE_SNAP: f64 = 1e-9;

/// Where a released object is recorded: where the gripper let go of it (`at`: the TCP at
/// the solved joints times the grasp), or `asked`, the pose the place asked for, when `at`
/// is that pose up to rounding ([`RELEASE_SNAP`]). So a part taken away and put back is,
/// bit for bit, where it was, and the steps after it start from the state they were
/// verified from before (the memo of verified steps finds them).
pub fn released_pose(at: Pose, asked: Option<Pose>) -> Pose {
    match asked {
        Some(asked) => {
            let (dp, da) = pose::distance(&at, &asked);
            if dp <= RELEASE_SNAP && da <= RELEASE_SNAP {
                asked
            } else {
                at
            }
        }
        None => at,
    }
}

#[derive(Clone)]
pub struct Scene {
    /// Current pose of each object in the cell frame; `None` until computed.
    poses: Vec<Option<Pose>>,
    /// Objects whose pose is fixed by a release (not by their declared frame).
    held: Option<usize>,
    loc: Vec<Loc>,
    gone: Vec<bool>,
    /// The priority of each goal-region sample, by region and sample index:
    /// raised each time the sample worked, lowered each time it failed.
    region_priority: HashMap<(usize, usize), i64>,
}

impl Scene {
    pub fn new(p: &Program) -> Self {
        let n = p.objects.len();
        Scene {
            poses: vec![None; n],
            held: None,
            loc: vec![Loc::Fixed; n],
            gone: vec![false; n],
            region_priority: HashMap::new(),
        }
    }

    pub fn reset(&mut self, p: &Program, w: &World) {
        let n = p.objects.len();
        self.poses = vec![None; n];
        self.held = None;
        self.loc = w.loc.clone();
        self.gone = vec![false; n];
        for o in 0..n {
            let pose = self.declared(p, o, 0);
            self.poses[o] = Some(pose);
        }
    }

    fn declared(&self, p: &Program, o: usize, depth: usize) -> Pose {
        let obj = &p.objects[o];
        let offset = offset_in_parent(obj);
        if depth > p.objects.len() {
            return offset;
        }
        let parent = match obj.parent {
            Parent::World => Pose::identity(),
            Parent::Object(x) => self.poses[x].unwrap_or_else(|| self.declared(p, x, depth + 1)),
            Parent::Slot(s) => {
                let slot = &p.slots[s];
                let owner = self.poses[slot.owner]
                    .unwrap_or_else(|| self.declared(p, slot.owner, depth + 1));
                owner * slot_in_owner(p, s)
            }
        };
        parent * offset
    }

    pub fn pose(&self, o: usize) -> Pose {
        self.poses[o].unwrap_or_else(Pose::identity)
    }

    /// Where an object goes at a location: a slot's frame, or the top of an object.
    pub fn location_pose(&self, p: &Program, v: &Value) -> Pose {
        match v {
            Value::Slot(s) => self.pose(p.slots[*s].owner) * slot_in_owner(p, *s),
            Value::Object(x) => self.pose(*x) * top_in_owner(p, *x),
            _ => Pose::identity(),
        }
    }

    pub fn hold(&mut self, o: usize) {
        self.held = Some(o);
        self.loc[o] = Loc::Held;
    }

    /// Records where the symbolic world says an object is after a step (region
    /// membership is what the overlap test needs).
    pub fn set_loc(&mut self, o: usize, l: Loc) {
        self.loc[o] = l;
    }

    /// The object is released at `at` (nothing stands on a picked object: `pick` requires
    /// it clear); see [`released_pose`] for what `at` is.
    pub fn release(&mut self, o: usize, at: Pose) {
        self.poses[o] = Some(at);
        if self.held == Some(o) {
            self.held = None;
        }
    }

    /// Every object that can be hit, with its pose in the cell: all but the held one, the
    /// operators and the parts that have not arrived.
    pub fn obstacles(&self, p: &Program, held: Option<usize>) -> Vec<(usize, Pose)> {
        (0..p.objects.len())
            .filter(|&i| {
                Some(i) != held
                    && !self.gone[i]
                    && !p.objects[i].human
                    && self.loc[i] != Loc::Absent
            })
            .map(|i| (i, self.pose(i)))
            .collect()
    }

    /// Where the symbolic world says each object is, as the scene last recorded it.
    pub fn locs(&self) -> &[Loc] {
        &self.loc
    }

    /// Every object's current pose in the cell.
    pub fn poses(&self) -> Vec<Pose> {
        (0..self.poses.len()).map(|o| self.pose(o)).collect()
    }

    /// Whether an object is the one the robot stands on (its base touches it).
    pub fn supports_robot(&self, p: &Program, o: usize, base: &Pose) -> bool {
        supports_robot(p, o, &self.pose(o), base)
    }

    /// Records that a goal-region sample worked (`true`) or failed (out of reach, a joint
    /// limit, a collision on the way; not a place that was taken).
    pub fn record_region_sample(&mut self, r: usize, s: &RegionSample, worked: bool) {
        *self.region_priority.entry((r, s.index)).or_insert(0) += if worked { 1 } else { -1 };
    }

    /// What was learnt about region samples, kept when the scene itself is set back to
    /// an earlier state (a rejected try).
    pub fn take_region_priorities(&mut self) -> HashMap<(usize, usize), i64> {
        std::mem::take(&mut self.region_priority)
    }

    pub fn set_region_priorities(&mut self, m: HashMap<(usize, usize), i64>) {
        self.region_priority = m;
    }

    /// Samples of a goal region: a grid over its box of positions (5 points per extent,
    /// centre first, then outwards), times the free (45° steps) or bounded rotations about
    /// z; in the order of their priority, ties centre first.
    pub fn region_candidates(&self, p: &Program, r: usize) -> Vec<RegionSample> {
        let region = &p.regions[r];
        let parent = match region.parent {
            Parent::World => Pose::identity(),
            Parent::Object(x) => self.pose(x),
            Parent::Slot(s) => self.location_pose(p, &Value::Slot(s)),
        };
        let frame = parent * region_in_parent(region);
        let steps = |extent: f64| -> Vec<f64> {
            if extent <= 0.0 {
                return vec![0.0];
            }
            let n = 5;
            (0..n)
                .map(|i| -extent / 2.0 + extent * i as f64 / (n - 1) as f64)
                .collect()
        };
        let yaws: Vec<f64> = match region.rotation[2] {
            Some(robotc_sema::model::Freedom::Free) => (0..8)
                .map(|i| i as f64 * std::f64::consts::PI / 4.0)
                .collect(),
            Some(robotc_sema::model::Freedom::Within(b)) => vec![0.0, b, -b],
            None => vec![0.0],
        };
        // Centre first, then outwards, so the chosen pose is the most central that works.
        let mut grid = Vec::new();
        for x in steps(region.extent[0]) {
            for y in steps(region.extent[1]) {
                for z in steps(region.extent[2]) {
                    grid.push([x, y, z]);
                }
            }
        }
        grid.sort_by(|a, b| {
            (libm::hypot(a[0], a[1]) + a[2].abs())
                .total_cmp(&(libm::hypot(b[0], b[1]) + b[2].abs()))
        });
        let mut out = Vec::with_capacity(grid.len() * yaws.len());
        for xyz in grid {
            for yaw in &yaws {
                out.push(RegionSample {
                    // Where the region is now (its parent may have moved).
                    pose: frame * pose::from_xyz_rpy(xyz, [0.0, 0.0, *yaw]),
                    offset: xyz,
                    yaw: *yaw,
                    index: out.len(),
                });
            }
        }
        if !self.region_priority.is_empty() {
            out.sort_by_key(|s| {
                -self
                    .region_priority
                    .get(&(r, s.index))
                    .copied()
                    .unwrap_or(0)
            });
        }
        out
    }
}

/// Whether a robot's base at `base` stands on something the cell declares: on the floor
/// (z = 0, upright), or on a face of an object of the scene (a pedestal's top, a beam's
/// underside, a wall: the base's origin on the face of the object's box within `tol`, its
/// z axis within about 2.6° of the face's outward normal). Stricter than
/// [`supports_robot`], which says what the base may touch.
pub fn robot_stands(p: &Program, scene: &Scene, base: &Pose, tol: f64) -> bool {
    let up = base.rotation * nalgebra::Vector3::z();
    let along = |normal: nalgebra::Vector3<f64>| up.dot(&normal) >= 0.999;
    let origin = nalgebra::Point3::from(base.translation.vector);
    if origin.z.abs() <= tol && along(nalgebra::Vector3::z()) {
        return true;
    }
    p.objects.iter().enumerate().any(|(o, obj)| {
        let Some(size) = obj.props.size else {
            return false;
        };
        let at = scene.pose(o);
        // From the box's centre (the frame's origin is its bottom face's): a face is the
        // plane at ±half along one axis, its extent the other two halves.
        let c = at.inverse_transform_point(&origin).coords
            - nalgebra::Vector3::new(0.0, 0.0, size[2] / 2.0);
        let half = nalgebra::Vector3::new(size[0], size[1], size[2]) / 2.0;
        (0..3).any(|k| {
            [1.0, -1.0].into_iter().any(|sign: f64| {
                let gap = sign * c[k] - half[k];
                let inside = (0..3).all(|j| j == k || c[j].abs() <= half[j] + tol);
                gap.abs() <= tol && inside && along(at.rotation * nalgebra::Vector3::ith(k, sign))
            })
        })
    })
}

/// Whether object `o`, at `at` in the cell, is the one the robot stands on (its base
/// touches it).
pub fn supports_robot(p: &Program, o: usize, at: &Pose, base: &Pose) -> bool {
    let Some(s) = p.objects[o].props.size else {
        return false;
    };
    // Farther from the object's frame than the box below reaches: not on it (the test
    // of most objects of a large cell; 1 µm of margin covers the rounding of the exact
    // test's transform, which keeps distances).
    let reach = [
        s[0] / 2.0 + 0.05,
        s[1] / 2.0 + 0.05,
        (s[2] + 0.05).max(0.01),
    ];
    let d = base.translation.vector - at.translation.vector;
    let r = reach.iter().map(|v| v * v).sum::<f64>().sqrt() + 1e-6;
    if d.norm_squared() > r * r {
        return false;
    }
    let local = at.inverse_transform_point(&nalgebra::Point3::from(base.translation.vector));
    local.x.abs() <= s[0] / 2.0 + 0.05
        && local.y.abs() <= s[1] / 2.0 + 0.05
        && local.z >= -0.01
        && local.z <= s[2] + 0.05
}

#[cfg(test)]
mod tests {
    use super::*;
    use robotc_sema::model::{Freedom, LocalPose, Region};

    fn program() -> Program {
        let mut p = Program::default();
        p.regions.push(Region {
            name: "goal".into(),
            parent: Parent::World,
            center: LocalPose::default(),
            extent: [0.2, 0.2, 0.0],
            rotation: [None, None, Some(Freedom::Free)],
            span: Default::default(),
        });
        p
    }

    #[test]
    fn region_samples_are_tried_by_priority_centre_first_on_ties() {
        let p = program();
        let mut scene = Scene::new(&p);
        let fresh = scene.region_candidates(&p, 0);
        assert_eq!(fresh.len(), 25 * 8);
        assert_eq!(fresh[0].offset, [0.0, 0.0, 0.0]);
        assert!(fresh.windows(2).all(|w| w[0].index < w[1].index));
        // The centre failed (twice), a sample at a corner worked: the corner comes first,
        // the centre's yaw-0 sample last, the rest in their order.
        let corner = *fresh.iter().find(|s| s.offset == [0.1, 0.1, 0.0]).unwrap();
        scene.record_region_sample(0, &fresh[0], false);
        scene.record_region_sample(0, &fresh[0], false);
        scene.record_region_sample(0, &corner, true);
        let now = scene.region_candidates(&p, 0);
        assert_eq!(now[0].index, corner.index);
        assert_eq!(now.last().unwrap().index, fresh[0].index);
        assert_eq!(now[1].index, fresh[1].index);
        // One success does not make up for two failures.
        scene.record_region_sample(0, &fresh[0], true);
        assert_eq!(scene.region_candidates(&p, 0).last().unwrap().index, 0);
    }

    #[test]
    fn a_release_within_rounding_of_the_place_is_recorded_at_the_place() {
        let asked = pose::from_xyz_rpy([0.4, -0.1, 0.02], [0.0, 0.0, 0.7]);
        let near = pose::from_xyz_rpy([0.4 + 3e-10, -0.1, 0.02], [0.0, 0.0, 0.7 + 2e-10]);
        assert_ne!(near, asked);
        assert_eq!(released_pose(near, Some(asked)), asked);
        // A micrometre, or a microradian, is where the gripper let go: kept.
        let off = pose::from_xyz_rpy([0.4 + 1e-6, -0.1, 0.02], [0.0, 0.0, 0.7]);
        assert_eq!(released_pose(off, Some(asked)), off);
        let turned = pose::from_xyz_rpy([0.4, -0.1, 0.02], [0.0, 0.0, 0.7 + 1e-6]);
        assert_eq!(released_pose(turned, Some(asked)), turned);
        assert_eq!(released_pose(near, None), near);
    }
}
