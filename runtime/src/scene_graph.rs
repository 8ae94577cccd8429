//! The runtime's scene graph: every object has a parent frame and a pose in it, so a child
//! moves with its parent. Attach re-parents a part to the gripper, a release to
//! the slot, object, region or hand it lands in, a fall to whatever it lands on.
//!
//! The frames themselves (a declared offset, a slot in its owner, the top of an object, a
//! region's centre) come from `robotc_cell::poses`, the one definition the verifier uses
//! too; this module only composes them.

use robotc_cell::poses as frames;
use robotc_geometry::pose::Pose;
use robotc_sema::model::{Parent, Program};
use robotc_sema::world::Loc;

/// What an object's pose is relative to.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Frame {
    /// The cell.
    World,
    /// Standing on (or declared relative to) another object.
    Object(usize),
    /// In a slot.
    Slot(usize),
    /// In a goal region (relative to the region's parent frame).
    Region(usize),
    /// In the gripper: relative to the TCP.
    Gripper,
    /// In an operator's hand: relative to the operator.
    Hand(usize),
}

#[derive(Clone, Debug)]
struct Node {
    parent: Frame,
    local: Pose,
    removed: bool,
    /// A part of an arriving kind that has not arrived yet: removed until it does.
    absent: bool,
}

/// A box that appeared in the cell (fault injection).
#[derive(Clone, Debug)]
pub struct Obstacle {
    pub name: String,
    pub half_extents: [f64; 3],
    pub centre: Pose,
}

#[derive(Clone, Debug)]
pub struct SceneGraph {
    nodes: Vec<Node>,
    /// Changed by every change of the nodes (a parent, a local pose, a removal, an
    /// arrival) to a number no scene graph had before: equal revisions, in clones too,
    /// mean equal nodes.
    revision: u64,
    /// The TCP in the cell, which the gripper frame follows.
    pub tcp: Pose,
    pub obstacles: Vec<Obstacle>,
}

/// A revision no scene graph of this process had before.
fn fresh_revision() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl SceneGraph {
    /// The cell as declared.
    pub fn new(p: &Program, tcp: Pose) -> Self {
        let nodes = p
            .objects
            .iter()
            .map(|o| Node {
                parent: match o.parent {
                    Parent::World => Frame::World,
                    Parent::Object(x) => Frame::Object(x),
                    Parent::Slot(s) => Frame::Slot(s),
                },
                local: frames::offset_in_parent(o),
                removed: o.arrival.is_some(),
                absent: o.arrival.is_some(),
            })
            .collect();
        SceneGraph {
            nodes,
            revision: fresh_revision(),
            tcp,
            obstacles: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn parent(&self, o: usize) -> Frame {
        self.nodes[o].parent
    }

    pub fn removed(&self, o: usize) -> bool {
        self.nodes[o].removed
    }

    pub fn remove(&mut self, o: usize) {
        self.nodes[o].removed = true;
        self.revision = fresh_revision();
    }

    /// Equal for two scene graphs (a scene and its clones, before and after) only when
    /// their nodes are the same: with the program and the TCP, the key of what is computed
    /// from them (the simulator's placed obstacles).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Whether `o`'s pose in the cell follows the TCP (it hangs from the gripper).
    pub fn follows_tcp(&self, p: &Program, o: usize) -> bool {
        let mut cur = Frame::Object(o);
        for _ in 0..=self.nodes.len() + 1 {
            if cur == Frame::Gripper {
                return true;
            }
            let Some(next) = frame_object(p, cur) else {
                return false;
            };
            cur = self.nodes[next].parent;
        }
        // A cycle (which the resolver and `place` rule out): composed each time.
        true
    }

    /// Whether `o` is a part of an arriving kind that has not arrived yet.
    pub fn absent(&self, o: usize) -> bool {
        self.nodes[o].absent
    }

    /// The absent part `o` arrives at its declared place (its arrival's slot).
    pub fn arrive(&mut self, o: usize) {
        let n = &mut self.nodes[o];
        n.absent = false;
        n.removed = false;
        self.revision = fresh_revision();
    }

    /// The pose of a frame in the cell. Parent chains are acyclic by construction (the
    /// resolver rejects cyclic declarations and re-parenting only goes to frames that do not
    /// descend from the object), and the walk is bounded anyway.
    pub fn frame_pose(&self, p: &Program, f: Frame) -> Pose {
        self.frame_pose_bounded(p, f, 0)
    }

    fn frame_pose_bounded(&self, p: &Program, f: Frame, depth: usize) -> Pose {
        // Each object of a chain costs up to three steps of the walk (its pose, a region's
        // frame, the slot's frame), and a chain holds each object at most once: a bound of
        // one step per object cut towers of four blocks on a palette off below the table.
        if depth > 3 * (self.nodes.len() + 2) {
            return Pose::identity();
        }
        match f {
            Frame::World => Pose::identity(),
            Frame::Gripper => self.tcp,
            Frame::Object(x) | Frame::Hand(x) => self.pose_bounded(p, x, depth + 1),
            Frame::Slot(s) => {
                self.pose_bounded(p, p.slots[s].owner, depth + 1) * frames::slot_in_owner(p, s)
            }
            Frame::Region(r) => match p.regions[r].parent {
                Parent::World => Pose::identity(),
                Parent::Object(x) => self.pose_bounded(p, x, depth + 1),
                Parent::Slot(s) => self.frame_pose_bounded(p, Frame::Slot(s), depth + 1),
            },
        }
    }

    /// An object's pose in the cell.
    pub fn pose(&self, p: &Program, o: usize) -> Pose {
        self.pose_bounded(p, o, 0)
    }

    fn pose_bounded(&self, p: &Program, o: usize, depth: usize) -> Pose {
        let n = &self.nodes[o];
        self.frame_pose_bounded(p, n.parent, depth + 1) * n.local
    }

    /// The pose of an object relative to its parent frame.
    pub fn local(&self, o: usize) -> Pose {
        self.nodes[o].local
    }

    /// Whether `f` is `o` itself or hangs below it (re-parenting there would make a cycle).
    fn descends_from(&self, p: &Program, f: Frame, o: usize) -> bool {
        let mut cur = f;
        for _ in 0..=self.nodes.len() {
            let Some(next) = frame_object(p, cur) else {
                return false;
            };
            if next == o {
                return true;
            }
            cur = self.nodes[next].parent;
        }
        true
    }

    /// Moves `o` under `f` with its pose in the cell `at`. Refused (false) if `f` hangs below
    /// `o`.
    pub fn place(&mut self, p: &Program, o: usize, f: Frame, at: &Pose) -> bool {
        if self.descends_from(p, f, o) {
            return false;
        }
        let parent = self.frame_pose(p, f);
        self.nodes[o] = Node {
            parent: f,
            local: parent.inverse() * at,
            removed: self.nodes[o].removed,
            absent: self.nodes[o].absent,
        };
        self.revision = fresh_revision();
        true
    }

    /// The symbolic location the scene graph amounts to, in the terms of the compiler's
    /// world (what conditions are evaluated against).
    pub fn loc(&self, o: usize) -> Loc {
        if self.nodes[o].absent {
            return Loc::Absent;
        }
        match self.nodes[o].parent {
            Frame::World => Loc::Fixed,
            Frame::Object(x) => Loc::On(x),
            Frame::Slot(s) => Loc::Slot(s),
            Frame::Region(r) => Loc::Region(r),
            Frame::Gripper => Loc::Held,
            Frame::Hand(h) => Loc::Handed(Some(h)),
        }
    }

    /// The object in the gripper, if any.
    pub fn in_gripper(&self) -> Option<usize> {
        self.nodes
            .iter()
            .position(|n| n.parent == Frame::Gripper && !n.removed)
    }

    /// Every object that can be hit and its pose: not removed, not in the gripper, not an
    /// operator.
    pub fn obstacle_objects(&self, p: &Program) -> Vec<(usize, Pose)> {
        (0..self.nodes.len())
            .filter(|&o| {
                !self.nodes[o].removed
                    && self.nodes[o].parent != Frame::Gripper
                    && !p.objects[o].human
            })
            .map(|o| (o, self.pose(p, o)))
            .collect()
    }

    /// Where a part released at `at` comes to rest when nothing holds it: straight down onto
    /// the highest top face under its origin (the centre of its bottom face), or the floor
    /// (z = 0 in the cell). It lands upright, keeping its heading.
    pub fn landing_below(&self, p: &Program, o: usize, at: &Pose) -> (Frame, Pose) {
        let origin = at.translation.vector;
        let mut best: Option<(f64, usize)> = None;
        for (x, pose) in self.obstacle_objects(p) {
            if x == o || self.descends_from(p, Frame::Object(x), o) {
                continue;
            }
            let Some(size) = p.objects[x].props.size else {
                continue;
            };
            let local = pose.inverse_transform_point(&nalgebra::Point3::from(origin));
            let inside = local.x.abs() <= size[0] / 2.0 && local.y.abs() <= size[1] / 2.0;
            let top = (pose * nalgebra::Point3::new(local.x, local.y, size[2])).z;
            if inside && top <= origin.z + 1e-6 && best.is_none_or(|(z, _)| top > z) {
                best = Some((top, x));
            }
        }
        let yaw = robotc_geometry::pose::rpy(&at.rotation)[2];
        let (z, frame) = match best {
            Some((z, x)) => (z, Frame::Object(x)),
            None => (0.0, Frame::World),
        };
        (
            frame,
            robotc_geometry::pose::from_xyz_rpy([origin.x, origin.y, z], [0.0, 0.0, yaw]),
        )
    }
}

/// The object a frame hangs on (a slot's or a region's owner), or `None` for the cell, the
/// gripper and a region of the cell.
fn frame_object(p: &Program, f: Frame) -> Option<usize> {
    match f {
        Frame::World | Frame::Gripper => None,
        Frame::Object(x) | Frame::Hand(x) => Some(x),
        Frame::Slot(s) => Some(p.slots[s].owner),
        Frame::Region(r) => match p.regions[r].parent {
            Parent::World => None,
            Parent::Object(x) => Some(x),
            Parent::Slot(s) => Some(p.slots[s].owner),
        },
    }
}
