//! Whole joint segments proven clear, so that a path checked at 1° / 1 mm needs its 1 mm
//! samples only where the robot comes near something.
//!
//! A query without contact proves rooms: lower bounds on the distance from each moving
//! shape to every obstacle and between the pairs of moving shapes it tested
//! ([`CollisionWorld::still_clear`]). On a straight joint segment from `a` to `b`, a point
//! of a shape moves at most `Σⱼ |bⱼ − aⱼ|·ρⱼ`, where `ρⱼ` bounds the point's distance from
//! joint `j`'s axis over every configuration (a revolute joint turning by `δ` moves a point
//! at distance `ρ` from its axis along an arc of length `ρ·δ`; a prismatic joint moves it
//! by `δ`). `ρⱼ` is the chain's link offsets from joint `j` to the shape's body plus the
//! shape's distance from its body's origin and its bounding radius (the triangle
//! inequality; joint values never change an offset's length, and a prismatic joint
//! between adds its largest extension). A segment whose every shape moves less than its
//! room, and every pair less than theirs relative to each other (only the joints between
//! the two bodies move one relative to the other), is clear at every point of it, not only
//! at its samples.

use super::{Attached, CollisionWorld, Compiled, Contact, KinError, PartId, Scratch};
use crate::pose::Pose;
use crate::robot_model::{JointKind, RobotModel};

/// How far a straight joint segment can carry the points of each moving shape of one
/// query (the shapes in the query's order: the bodies', the tool's, the held object's).
pub(super) struct Reach {
    dof: usize,
    /// Per shape, the body it moves with (`dof` for the shapes on the flange).
    body: Vec<usize>,
    /// Per shape, `dof` values: how far its points move per unit of each joint's travel
    /// (0 for the joints after its body).
    per_joint: Vec<f64>,
}

impl Reach {
    pub(super) fn new(
        model: &RobotModel,
        bodies: &[Vec<Compiled>],
        tool: Option<&[Compiled]>,
        held: Option<&[Compiled]>,
    ) -> Reach {
        let dof = model.dof();
        let prismatic: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.kind == JointKind::Prismatic)
            .collect();
        // The length a joint's offset (and, for a prismatic joint, its travel) can put
        // between two consecutive joint axes.
        let link: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                let extension = match j.kind {
                    JointKind::Revolute => 0.0,
                    JointKind::Prismatic => j.limits.lower.abs().max(j.limits.upper.abs()),
                };
                j.origin.translation.vector.norm() + extension
            })
            .collect();
        // arm(j, m): a bound on the distance from joint j's axis point to body m's origin
        // (the offsets of the joints after j up to body m; body j + 1 starts at joint j's
        // axis point).
        let arm = |j: usize, m: usize| -> f64 { ((j + 1)..m).map(|i| link[i]).sum() };
        let mut body = Vec::new();
        let mut per_joint = Vec::new();
        let mut add = |m: usize, offset: f64, c: &Compiled| {
            body.push(m);
            let own = offset + c.radius;
            per_joint.extend((0..dof).map(|j| match j {
                j if j >= m => 0.0,
                j if prismatic[j] => 1.0,
                j => arm(j, m) + own,
            }));
        };
        for (m, shapes) in bodies.iter().enumerate() {
            for c in shapes {
                add(m, c.local.translation.vector.norm(), c);
            }
        }
        let on_flange = |c: &Compiled| (model.flange_offset * c.local).translation.vector.norm();
        for c in tool.into_iter().flatten().chain(held.into_iter().flatten()) {
            add(dof, on_flange(c), c);
        }
        Reach {
            dof,
            body,
            per_joint,
        }
    }

    /// How far shape `s`'s points can move along a segment of joint travel `delta`
    /// (linear in `delta`).
    pub(super) fn along(&self, s: usize, delta: &[f64]) -> f64 {
        self.sum(s, 0, delta)
    }

    /// How far the points of one of shapes `a` and `b` can move relative to the other's
    /// body along a segment of joint travel `delta`: the farther one's reach over the
    /// joints between their two bodies (linear in `delta`).
    pub(super) fn between(&self, a: usize, b: usize, delta: &[f64]) -> f64 {
        let (near, far) = if self.body[a] <= self.body[b] {
            (a, b)
        } else {
            (b, a)
        };
        self.sum(far, self.body[near], delta)
    }

    fn sum(&self, s: usize, from: usize, delta: &[f64]) -> f64 {
        let row = &self.per_joint[s * self.dof..(s + 1) * self.dof];
        row[from..]
            .iter()
            .zip(&delta[from..])
            .map(|(r, d)| r * d)
            .sum()
    }
}

/// What [`CollisionWorld::first_collision_along_refined`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Refined {
    /// A contact (the first one met in the check's order), or `None`.
    pub contact: Option<Contact>,
    /// The samples it looked at (queried or proven by the rooms; a segment proven whole
    /// counts its first sample only).
    pub samples: usize,
}

impl CollisionWorld<'_> {
    /// The first contact found along a straight joint path given by its 1° samples
    /// `coarse`, checked as if at the samples that halving every 1° piece until the TCP
    /// (`tcp`, in the flange frame) moves at most `tcp_step` between two (at most
    /// `halvings` times) makes. Where the rooms of a query prove a whole stretch of the
    /// path clear ([`Reach`]), every point of it is clear, so every sample in it is: the
    /// check leaps over it (to the farthest coarse sample it can), and a 1° piece is halved
    /// only while its halves are not proven. Every other sample is checked as
    /// [`CollisionWorld::first_collision_along`] checks a path's, so the answer (contact
    /// or not) is that of checking every sample; which contact is reported may differ.
    pub fn first_collision_along_refined(
        &self,
        coarse: &[Vec<f64>],
        held: Option<&Attached>,
        ignore: &[(PartId, PartId)],
        tcp: &Pose,
        tcp_step: f64,
        halvings: u32,
    ) -> Result<Refined, KinError> {
        for q in coarse {
            self.model.check_joints(q)?;
        }
        let held_c = held.map(|h| super::compile(&h.shapes));
        let reach = Reach::new(
            self.model,
            &self.bodies,
            self.tool.as_ref().map(|t| t.1.as_slice()),
            held_c.as_deref(),
        );
        let mut walk = Walk {
            world: self,
            held: held_c.as_deref(),
            held_named: held,
            ignore,
            reach: &reach,
            scratch: Scratch::default(),
            poses: Vec::with_capacity(self.model.dof() + 2),
            posed_at: Vec::new(),
            delta: vec![0.0; self.model.dof()],
            anchored: false,
            samples: 0,
            tcp,
            tcp_step,
            halvings,
        };
        let contact = walk.path(coarse);
        Ok(Refined {
            contact,
            samples: walk.samples,
        })
    }
}

/// The state of one [`CollisionWorld::first_collision_along_refined`].
struct Walk<'w, 'a> {
    world: &'w CollisionWorld<'a>,
    held: Option<&'w [Compiled]>,
    held_named: Option<&'w Attached>,
    ignore: &'w [(PartId, PartId)],
    reach: &'w Reach,
    scratch: Scratch<'w>,
    /// The body poses at `posed_at`.
    poses: Vec<Pose>,
    posed_at: Vec<f64>,
    delta: Vec<f64>,
    anchored: bool,
    samples: usize,
    tcp: &'w Pose,
    tcp_step: f64,
    halvings: u32,
}

impl Walk<'_, '_> {
    fn path(&mut self, coarse: &[Vec<f64>]) -> Option<Contact> {
        let mut i = 0;
        while i < coarse.len() {
            if let Some(c) = self.visit(&coarse[i]) {
                return Some(c);
            }
            if i + 1 == coarse.len() {
                break;
            }
            if let Some(j) = self.leap(&coarse[i], &coarse[i + 1..]) {
                i += j + 1;
                // Leapt to the path's end: nothing is left to check.
                if i + 1 == coarse.len() {
                    break;
                }
                continue;
            }
            // No leap crosses the next 1° piece: halved where its halves are not proven.
            // Its end is the next coarse sample, visited next.
            let ta = self.tcp_here();
            self.pose(&coarse[i + 1]);
            let tb = self.tcp_here();
            if let Some(c) = self.piece((&coarse[i + 1], tb), (&coarse[i], ta), 0, true) {
                return Some(c);
            }
            i += 1;
        }
        None
    }

    /// The body poses at `q` in `poses` (kept from the last call when it was at `q`).
    fn pose(&mut self, q: &[f64]) {
        if self.posed_at != q {
            self.world.model.body_poses_into(q, &mut self.poses);
            self.posed_at.clear();
            self.posed_at.extend_from_slice(q);
        }
    }

    /// The TCP's position at the configuration posed last.
    fn tcp_here(&self) -> nalgebra::Vector3<f64> {
        (self.poses[self.poses.len() - 1] * self.tcp)
            .translation
            .vector
    }

    /// Checks sample `q`: proven by the last query's rooms, or queried (its contact).
    fn visit(&mut self, q: &[f64]) -> Option<Contact> {
        let w = self.world;
        self.pose(q);
        self.samples += 1;
        let flange = self.poses[self.poses.len() - 1];
        if self.anchored && w.still_clear(&self.poses, &flange, self.held, &mut self.scratch) {
            return None;
        }
        if let Some((a, b)) = w.first_collision_scratch(
            &self.poses,
            &flange,
            self.held,
            self.ignore,
            &mut self.scratch,
        ) {
            return Some(Contact {
                a,
                a_name: w.name(a, self.held_named),
                b,
                b_name: w.name(b, self.held_named),
            });
        }
        self.anchored = true;
        None
    }

    /// How much of the straight segment from `a` toward `b` the rooms of the last query
    /// prove clear, as a fraction of it ([`CollisionWorld::clear_fraction`], from `a`'s
    /// poses; stopping once it is known to be below `enough`). 0 before any query.
    fn fraction_to(&mut self, a: &[f64], b: &[f64], enough: f64) -> f64 {
        if !self.anchored {
            return 0.0;
        }
        self.pose(a);
        for ((d, x), y) in self.delta.iter_mut().zip(a).zip(b) {
            *d = (y - x).abs();
        }
        let flange = self.poses[self.poses.len() - 1];
        self.world.clear_fraction(
            &self.poses,
            &flange,
            self.held,
            &mut self.scratch,
            (self.reach, &self.delta),
            enough,
        )
    }

    /// Whether the rooms of the last query prove the whole straight segment between `a`
    /// and `b` clear (the segment is the same either way).
    fn proves(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.fraction_to(a, b, 1.0) >= 1.0
    }

    /// The piece from `from` to `to` (each with its TCP position) of a 1° segment, at
    /// halving depth `depth`: proven whole, or halved (its midpoint visited) while the TCP
    /// moves more than the step across it, down to single samples (`to` visited unless
    /// `to_known`, when it is visited elsewhere). `from` is a midpoint visited already, or
    /// (at the top) the next coarse sample, which the path visits next.
    fn piece(
        &mut self,
        (from, t_from): (&[f64], nalgebra::Vector3<f64>),
        (to, t_to): (&[f64], nalgebra::Vector3<f64>),
        depth: u32,
        to_known: bool,
    ) -> Option<Contact> {
        if self.proves(from, to) {
            return None;
        }
        if (t_from - t_to).norm() <= self.tcp_step || depth >= self.halvings {
            return if to_known { None } else { self.visit(to) };
        }
        let mid: Vec<f64> = from.iter().zip(to).map(|(x, y)| (x + y) / 2.0).collect();
        if let Some(c) = self.visit(&mid) {
            return Some(c);
        }
        let t_mid = self.tcp_here();
        // Each half from the midpoint (posed now): the half toward `from` ends at a point
        // known clear.
        if let Some(c) = self.piece((&mid, t_mid), (from, t_from), depth + 1, true) {
            return Some(c);
        }
        self.piece((&mid, t_mid), (to, t_to), depth + 1, to_known)
    }

    /// From `at`, the farthest of the samples `ahead` (which follow it on the same
    /// straight joint path) such that the rooms of the last query prove the whole stretch
    /// from `at` to it clear: how far they reach along the path is one pass over them,
    /// and the stretch to the sample chosen is then proven on its own joint travel. `None`
    /// when not even the stretch to the first sample is proven.
    fn leap(&mut self, at: &[f64], ahead: &[Vec<f64>]) -> Option<usize> {
        let last = ahead.last()?;
        let lambda = self.fraction_to(at, last, 0.0);
        let span = |q: &[f64]| {
            q.iter()
                .zip(at)
                .map(|(b, a)| (b - a).abs())
                .fold(0.0, f64::max)
        };
        let full = span(last);
        if lambda <= 0.0 || full <= 0.0 {
            return None;
        }
        // The samples are in order along the path: the last within the fraction.
        let within = ahead.partition_point(|q| span(q) <= lambda * full);
        let j = within.checked_sub(1)?;
        self.proves(at, &ahead[j]).then_some(j)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{compile, posed, round_gap, segment_distance, LinkShape, Primitive};
    use super::*;
    use crate::pose::from_xyz_rpy;
    use crate::rng::SplitMix64;
    use crate::tool::ToolModel;
    use nalgebra::Vector3;

    /// A held box a little off the flange axis, as a gripped part is.
    fn held() -> Attached {
        Attached {
            name: "part".into(),
            shapes: vec![LinkShape {
                name: "part".into(),
                primitive: Primitive::Box {
                    half_extents: [0.03, 0.02, 0.04],
                },
                pose: from_xyz_rpy([0.01, 0.0, 0.2], [0.0, 0.3, 0.0]),
            }],
        }
    }

    /// A joint vector between `a` and `b`.
    fn lerp(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + (y - x) * t).collect()
    }

    /// Every point of every moving shape moves along a straight joint segment by no more
    /// than its reach says, and relative to every other body by no more than the reach
    /// between them: measured on the shapes' frames (their centres' travel plus their
    /// turn at their bounding radius, which bounds every point's) at 200 points of
    /// random segments, on one arm of each family and on a chain with a prismatic joint.
    #[test]
    fn no_point_of_a_shape_moves_farther_than_its_reach() {
        let slider = RobotModel::from_urdf_str(
            r#"<robot name="slider">
              <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
              <link name="a"><collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry></collision></link>
              <link name="b"><collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry></collision></link>
              <link name="c"><collision><origin xyz="0 0 0.05"/><geometry><sphere radius="0.03"/></geometry></collision></link>
              <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
              <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-0.2" upper="0.1" effort="1" velocity="1"/></joint>
              <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
            </robot>"#,
        )
        .expect("a valid chain");
        let mut models = vec![slider];
        for name in ["ur5e", "abb_irb1200", "kuka_iiwa14"] {
            models.push(RobotModel::shipped(name).expect("shipped"));
        }
        let tool = ToolModel::shipped("pneumatic_gripper").expect("shipped tool");
        let mut rng = SplitMix64::new(7);
        for model in &models {
            let mut world = CollisionWorld::new(model);
            world.set_tool(&tool.attached("gripper"));
            let h = held();
            let held_c = compile(&h.shapes);
            let tool_c = world.tool.as_ref().map(|t| t.1.clone());
            let reach = Reach::new(model, &world.bodies, tool_c.as_deref(), Some(&held_c));
            // Each shape's frame at a configuration, in the order the reach counts them.
            let frames = |q: &[f64]| -> Vec<Pose> {
                let mut poses = Vec::new();
                model.body_poses_into(q, &mut poses);
                let flange = poses[poses.len() - 1];
                let mut out = Vec::new();
                for (i, shapes) in world.bodies.iter().enumerate() {
                    out.extend(shapes.iter().map(|c| poses[i] * c.local));
                }
                for c in tool_c.iter().flatten().chain(&held_c) {
                    out.push(flange * c.local);
                }
                out
            };
            let radii: Vec<f64> = world
                .bodies
                .iter()
                .flatten()
                .chain(tool_c.iter().flatten())
                .chain(&held_c)
                .map(|c| c.radius)
                .collect();
            // The most any point of shape `s` at `p` is from where it was at `p0`, in the
            // frame `f` (identity for the base frame) at each.
            let moved = |p0: &Pose, p: &Pose, r: f64| {
                let turn = 2.0 * (p0.rotation.inverse() * p.rotation).imag().norm();
                (p.translation.vector - p0.translation.vector).norm() + turn * r
            };
            for _ in 0..60 {
                let a = model.random_joints(&mut rng);
                let mut b = model.random_joints(&mut rng);
                // Short and long segments alike.
                let t = rng.range(0.01, 1.0);
                b = lerp(&a, &b, t);
                let delta: Vec<f64> = a.iter().zip(&b).map(|(x, y)| (y - x).abs()).collect();
                let f0 = frames(&a);
                for k in 1..=200 {
                    let q = lerp(&a, &b, k as f64 / 200.0);
                    let f = frames(&q);
                    for s in 0..f.len() {
                        let m = moved(&f0[s], &f[s], radii[s]);
                        assert!(
                            m <= reach.along(s, &delta) + 1e-9,
                            "{}: shape {s} moved {m} > reach {}",
                            model.info.name,
                            reach.along(s, &delta)
                        );
                        for o in 0..f.len() {
                            if reach.body[o] >= reach.body[s] {
                                continue;
                            }
                            // Shape s relative to shape o's frame.
                            let r0 = f0[o].inverse() * f0[s];
                            let r = f[o].inverse() * f[s];
                            let m = moved(&r0, &r, radii[s]);
                            assert!(
                                m <= reach.between(o, s, &delta) + 2e-9,
                                "{}: shape {s} moved {m} relative to shape {o} > {}",
                                model.info.name,
                                reach.between(o, s, &delta)
                            );
                        }
                    }
                }
            }
        }
    }

    /// The refined check finds a contact exactly when checking every sample of the 1° /
    /// 1 mm rule does (the samples made here by their own halving): on 400 straight joint
    /// moves of the UR5e between two clear configurations, with the gripper, with and
    /// without a held part, among boxes, a post, a capsule and thin wires, a rod and a
    /// sheet; then on 300 moves, each past a small ball put in its way.
    #[test]
    fn the_refined_check_agrees_with_checking_every_sample() {
        let model = RobotModel::shipped("ur5e").expect("shipped");
        let tool = ToolModel::shipped("pneumatic_gripper").expect("shipped tool");
        let mut world = CollisionWorld::new(&model);
        world.set_tool(&tool.attached("gripper"));
        let obstacles = [
            (
                "table",
                Primitive::Box {
                    half_extents: [0.4, 0.6, 0.02],
                },
                [0.5, 0.0, -0.03],
            ),
            (
                "wall",
                Primitive::Box {
                    half_extents: [0.2, 0.015, 0.2],
                },
                [0.5, 0.0, 0.2],
            ),
            (
                "post",
                Primitive::Cylinder {
                    radius: 0.03,
                    half_length: 0.2,
                },
                [0.3, 0.35, 0.2],
            ),
            (
                "rail",
                Primitive::Capsule {
                    radius: 0.02,
                    half_length: 0.3,
                },
                [0.0, -0.45, 0.5],
            ),
            // Thin things a 1° step at the tool can step over.
            (
                "wire",
                Primitive::Capsule {
                    radius: 0.003,
                    half_length: 0.5,
                },
                [0.4, -0.2, 0.45],
            ),
            (
                "rod",
                Primitive::Cylinder {
                    radius: 0.004,
                    half_length: 0.5,
                },
                [-0.3, 0.3, 0.3],
            ),
            (
                "sheet",
                Primitive::Box {
                    half_extents: [0.3, 0.002, 0.3],
                },
                [-0.2, -0.5, 0.3],
            ),
        ];
        for (name, p, at) in obstacles {
            world
                .add_obstacle(name, p, from_xyz_rpy(at, [0.0, 0.4, 0.0]))
                .expect("valid");
        }
        let h = held();
        let tcp = tool.tcp;
        let tcp_at = |q: &[f64]| (model.fk(q).expect("fk") * tcp).translation.vector;
        // The 1° / 1 mm samples of a move, by halving each 1° piece.
        fn halve(
            a: &[f64],
            b: &[f64],
            depth: u32,
            at: &dyn Fn(&[f64]) -> Vector3<f64>,
            out: &mut Vec<Vec<f64>>,
        ) {
            if (at(a) - at(b)).norm() > 0.001 && depth < 8 {
                let m = lerp(a, b, 0.5);
                halve(a, &m, depth + 1, at, out);
                halve(&m, b, depth + 1, at, out);
            } else {
                out.push(b.to_vec());
            }
        }
        // A move's 1° samples (at least `pieces` pieces) and its 1° / 1 mm samples.
        let samples = |a: &[f64], b: &[f64], pieces: usize| {
            let span = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            let n = ((span / 1f64.to_radians()).ceil() as usize).max(pieces);
            let coarse: Vec<Vec<f64>> = (0..=n).map(|i| lerp(a, b, i as f64 / n as f64)).collect();
            let mut fine = vec![coarse[0].clone()];
            for w in coarse.windows(2) {
                halve(&w[0], &w[1], 0, &tcp_at, &mut fine);
            }
            (coarse, fine)
        };
        let mut rng = SplitMix64::new(11);
        let (mut hits, mut clear, mut tried) = (0, 0, 0);
        let free = |q: &[f64], holding: Option<&Attached>| {
            matches!(world.first_collision(q, holding, &[]), Ok(None))
        };
        while tried < 400 {
            let a = model.random_joints(&mut rng);
            let b = model.random_joints(&mut rng);
            let b = lerp(&a, &b, rng.range(0.02, 0.3));
            // Moves between two clear configurations: what they meet is on the way.
            if !(free(&a, Some(&h)) && free(&b, Some(&h))) {
                continue;
            }
            tried += 1;
            let (coarse, fine) = samples(&a, &b, 1);
            for holding in [None, Some(&h)] {
                let every = world
                    .first_collision_along(&fine, holding, &[])
                    .expect("valid joints");
                let refined = world
                    .first_collision_along_refined(&coarse, holding, &[], &tcp, 0.001, 8)
                    .expect("valid joints");
                assert_eq!(
                    every.is_some(),
                    refined.contact.is_some(),
                    "from {a:?} to {b:?}: every sample says {every:?}, refined says {:?}",
                    refined.contact
                );
                if every.is_some() {
                    hits += 1;
                } else {
                    clear += 1;
                    assert!(refined.samples <= fine.len() + coarse.len());
                }
            }
        }
        assert!(
            hits > 100 && clear > 100,
            "{hits} with contact, {clear} clear"
        );

        // Moves that meet a small ball put in their way: at the centre of the gripper's
        // or a link's shape at one of the move's own samples, with both ends clear. A check
        // that leapt farther than the robot can move would step over the ball.
        let (mut met, mut built) = (0, 0);
        while built < 300 {
            let a = model.random_joints(&mut rng);
            let b = model.random_joints(&mut rng);
            let b = lerp(&a, &b, rng.range(0.02, 0.3));
            let (coarse, fine) = samples(&a, &b, 2);
            let x = &fine[1 + (rng.next_u64() as usize) % (fine.len() - 2)];
            let mut poses = Vec::new();
            model.body_poses_into(x, &mut poses);
            let flange = poses[poses.len() - 1];
            let centre = match rng.next_u64() % 3 {
                0 => (flange * tool.tcp).translation.vector,
                1 => poses[poses.len() - 2].translation.vector,
                _ => poses[3].translation.vector,
            };
            let mut w = CollisionWorld::new(&model);
            w.set_tool(&tool.attached("gripper"));
            w.add_obstacle(
                "ball",
                Primitive::Sphere {
                    radius: rng.range(0.001, 0.01),
                },
                Pose::from_parts(centre.into(), nalgebra::UnitQuaternion::identity()),
            )
            .expect("valid");
            let clear_at = |q: &[f64]| matches!(w.first_collision(q, None, &[]), Ok(None));
            if !(clear_at(&a) && clear_at(&b)) {
                continue;
            }
            built += 1;
            let every = w.first_collision_along(&fine, None, &[]).expect("valid");
            let refined = w
                .first_collision_along_refined(&coarse, None, &[], &tool.tcp, 0.001, 8)
                .expect("valid");
            assert_eq!(
                every.is_some(),
                refined.contact.is_some(),
                "from {a:?} to {b:?} past a ball at {centre:?}: every sample says {every:?}"
            );
            met += usize::from(every.is_some());
        }
        assert!(met > 150, "{met} of 300 moves met their ball");
    }

    /// The round solids' gap is a lower bound on their distance: never more than what
    /// parry measures between the solids themselves (less its `f32` rounding), on random
    /// capsules, cylinders and balls near each other; and the segments' distance is the
    /// least of a dense sampling of the two segments, and stays within the rounding
    /// allowance on nearly parallel segments.
    #[test]
    fn the_round_gap_never_exceeds_the_distance() {
        let mut rng = SplitMix64::new(3);
        let shape = |rng: &mut SplitMix64| -> Primitive {
            let r = rng.range(0.01, 0.08);
            let h = rng.range(0.0, 0.2);
            match rng.next_u64() % 3 {
                0 => Primitive::Capsule {
                    radius: r,
                    half_length: h,
                },
                1 => Primitive::Cylinder {
                    radius: r,
                    half_length: h.max(0.005),
                },
                _ => Primitive::Sphere { radius: r },
            }
        };
        let mut compared = 0;
        for _ in 0..3000 {
            let (pa, pb) = (shape(&mut rng), shape(&mut rng));
            let at = |rng: &mut SplitMix64| {
                from_xyz_rpy(
                    [
                        rng.range(-0.15, 0.15),
                        rng.range(-0.15, 0.15),
                        rng.range(-0.15, 0.15),
                    ],
                    [
                        rng.range(-3.0, 3.0),
                        rng.range(-3.0, 3.0),
                        rng.range(-3.0, 3.0),
                    ],
                )
            };
            let (xa, xb) = (at(&mut rng), at(&mut rng));
            let one = |p: &Primitive| {
                compile(&[LinkShape {
                    name: String::new(),
                    primitive: p.clone(),
                    pose: Pose::identity(),
                }])
            };
            let (ca, cb) = (one(&pa), one(&pb));
            let (sa, sb) = (posed(&ca[0], &xa), posed(&cb[0], &xb));
            let gap = round_gap(&sa, &sb).expect("round solids");
            let (ta, fa) = pa.to_parry();
            let (tb, fb) = pb.to_parry();
            let d = parry3d::query::distance(
                &(xa * fa).cast::<f32>(),
                &*ta.0,
                &(xb * fb).cast::<f32>(),
                &*tb.0,
            )
            .expect("supported pair");
            if gap > 0.0 {
                compared += 1;
                assert!(
                    gap <= f64::from(d) + 1e-5,
                    "{pa:?} at {xa:?}, {pb:?} at {xb:?}: gap {gap} > distance {d}"
                );
            }
        }
        assert!(compared > 500, "{compared} pairs apart");
        // The segments' distance against sampling.
        for _ in 0..500 {
            let v = |rng: &mut SplitMix64| {
                Vector3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            };
            let (p1, q1, p2, q2) = (v(&mut rng), v(&mut rng), v(&mut rng), v(&mut rng));
            let d = segment_distance(&p1, &q1, &p2, &q2);
            let mut least = f64::INFINITY;
            for i in 0..=200 {
                for j in 0..=200 {
                    let x = p1 + (q1 - p1) * (i as f64 / 200.0);
                    let y = p2 + (q2 - p2) * (j as f64 / 200.0);
                    least = least.min((x - y).norm());
                }
            }
            assert!(d <= least + 1e-12, "{d} > sampled {least}");
            assert!(least - d < 0.02, "{d} far below sampled {least}");
        }
        // Nearly parallel segments, whose closest points' parameters lose digits: the
        // distance found stays within the tenth of a micrometre `round_gap` takes off.
        for k in 0..=30 {
            let tilt = 10f64.powf(-3.0 - 0.3 * k as f64);
            for gap in [1e-3, 0.05, 0.3] {
                let (p1, q1) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
                // Tilting away from the first: closest at the second's start.
                let (p2, q2) = (
                    Vector3::new(0.2, gap, 0.0),
                    Vector3::new(1.2, gap + tilt, 0.0),
                );
                assert!(segment_distance(&p1, &q1, &p2, &q2) - 1e-7 <= gap);
                // Tilting toward it and ending above it: closest at the second's end.
                let (p2, q2) = (
                    Vector3::new(0.1, gap, 0.0),
                    Vector3::new(0.9, gap - tilt, 0.0),
                );
                assert!(segment_distance(&p1, &q1, &p2, &q2) - 1e-7 <= gap - tilt);
            }
        }
    }
}
