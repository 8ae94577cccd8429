//! The scene of a program as data for the viewers: the cell (robot chain and shapes,
//! objects, slots, regions) and, per task, the verified plan replayed motion by motion —
//! joint frames for the animation, TCP paths per move kind, gripper markers, where each
//! object is (or which it follows, held in the gripper) from which frame on, and the first
//! target that failed verification with its diagnostic.
//!
//! The replay composes object poses exactly as the verifier does (`robotc_cell::poses`:
//! declared frames, slots, attach keeps the object's pose relative to the TCP, detach
//! releases it there), so the picture is the plan the verifier checked. Joint moves are
//! interpolated in joint space (the controller's interpolation); linear and guarded moves
//! are re-sampled with `check_linear_move` from the verified start joints, so the drawn
//! TCP path is the straight line the verifier checked.

use robotc_cell::poses::{self as vscene, Scene};
use robotc_diagnostics::{Diagnostic, SourceMap};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::robot_model::JointKind;
use robotc_geometry::{LinearMoveOptions, Primitive, RobotModel, ToolModel};
use robotc_runtime::timing;
use robotc_sema::ir::{Motion, Step, Target, TaskIr, Value};
use robotc_sema::model::{Category, Parent, Program};
use robotc_sema::world::{Loc, World};
use serde::Serialize;

/// Most animation samples per motion.
const MAX_SAMPLES: usize = 24;

/// A pose: position (m) and unit quaternion `[w, x, y, z]`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PoseJ {
    pub p: [f64; 3],
    pub q: [f64; 4],
}

impl PoseJ {
    pub fn of(pose: &Pose) -> PoseJ {
        let t = pose.translation.vector;
        let q = pose::quaternion_wxyz(&pose.rotation);
        PoseJ {
            p: [r6(t.x), r6(t.y), r6(t.z)],
            q: [r6(q[0]), r6(q[1]), r6(q[2]), r6(q[3])],
        }
    }
}

/// Rounds to 1e-6 (µm, µrad): enough for drawing, and stable JSON.
pub fn r6(v: f64) -> f64 {
    if !v.is_finite() {
        return 0.0;
    }
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

fn p3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [r6(v.x), r6(v.y), r6(v.z)]
}

/// A drawable primitive in its parent's frame.
#[derive(Clone, Debug, Serialize)]
pub struct ShapeView {
    /// `box` (with `half`), `cylinder` / `capsule` (along z: `radius`, `half_length`),
    /// `sphere` (`radius`), `mesh` (`half` of its bounding box, `vertices` and
    /// `triangles` over them: the convex hull, or the mesh itself for `collision exact`).
    pub shape: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half_length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<[f64; 3]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triangles: Option<Vec<[u32; 3]>>,
    pub pose: PoseJ,
}

impl ShapeView {
    pub fn of(prim: &Primitive, at: &Pose) -> ShapeView {
        let mut s = ShapeView {
            shape: "box",
            half: None,
            radius: None,
            half_length: None,
            vertices: None,
            triangles: None,
            pose: PoseJ::of(at),
        };
        match *prim {
            Primitive::Mesh(ref m) => {
                s.shape = "mesh";
                s.half = Some(m.0.half_extents.map(r6));
                s.vertices = Some(m.0.points.iter().map(|p| p3(&p.coords)).collect());
                s.triangles = Some(m.0.triangles.clone());
            }
            Primitive::Box { half_extents } => {
                s.half = Some(half_extents.map(r6));
            }
            Primitive::Cylinder {
                radius,
                half_length,
            } => {
                s.shape = "cylinder";
                s.radius = Some(r6(radius));
                s.half_length = Some(r6(half_length));
            }
            Primitive::Capsule {
                radius,
                half_length,
            } => {
                s.shape = "capsule";
                s.radius = Some(r6(radius));
                s.half_length = Some(r6(half_length));
            }
            Primitive::Sphere { radius } => {
                s.shape = "sphere";
                s.radius = Some(r6(radius));
            }
        }
        s
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct JointView {
    pub name: String,
    /// `revolute` or `prismatic`.
    pub kind: &'static str,
    /// The joint frame in the parent body's frame.
    pub origin: PoseJ,
    pub axis: [f64; 3],
}

#[derive(Clone, Debug, Serialize)]
pub struct BodyView {
    pub name: String,
    pub shapes: Vec<ShapeView>,
}

/// The robot: base pose in the cell, the chain (for forward kinematics in the page), the
/// bodies' collision shapes, the tool's shapes and TCP in the flange frame.
#[derive(Clone, Debug, Serialize)]
pub struct RobotView {
    pub name: String,
    pub model: String,
    pub display_name: String,
    pub base: PoseJ,
    pub joints: Vec<JointView>,
    /// `bodies[0]` is the base, `bodies[i + 1]` moves with joint `i`.
    pub bodies: Vec<BodyView>,
    pub flange_offset: PoseJ,
    pub tool: Vec<ShapeView>,
    pub tcp: PoseJ,
    pub home: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ObjectView {
    pub name: String,
    pub kind: String,
    pub category: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub color: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The shape in the object's frame (origin at the centre of its bottom face); `None`
    /// for objects without a size (operators), drawn as a marker.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeView>,
    pub human: bool,
    /// A click on it is a `select` event (parts and tools); elsewhere a click is a `point`.
    pub selectable: bool,
    /// The pose at the start (declared frames).
    pub pose: PoseJ,
    /// A part of an arriving kind that has not arrived at the start (`widget#1`): not
    /// drawn until its track says where it is.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub absent: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct SlotView {
    /// `owner.slot`, the name a `select` event takes.
    pub id: String,
    pub owner: usize,
    /// In the owner's frame.
    pub local: PoseJ,
    /// Whether the view draws it (and a click can select it). The `top` slot of a part
    /// is not drawn: a click on the part means the part (stacking takes the object).
    pub drawn: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct RegionView {
    pub name: String,
    /// The region's centre frame in the cell at the start.
    pub pose: PoseJ,
    /// Full extents (m).
    pub extent: [f64; 3],
}

/// The cell at its declared state.
#[derive(Clone, Debug, Serialize)]
pub struct CellView {
    pub name: String,
    pub robot: Option<RobotView>,
    pub objects: Vec<ObjectView>,
    pub slots: Vec<SlotView>,
    pub regions: Vec<RegionView>,
}

/// The animation frames of a plan, as columns: the time of each frame (ms), the joints of
/// every frame one after the other (µrad, as many a frame as the robot has joints) and the
/// step of each frame. In the JSON, each column is written as differences from the frame
/// before (the first frame's own values first; each joint from the same joint): a long
/// program's page is mostly its frames, and small integers are a third of the size. (An
/// object per frame was most of a long program's preview, in memory and in the page.)
#[derive(Clone, Debug, Default)]
pub struct Frames {
    t_ms: Column<i64>,
    q_urad: Column<i32>,
    step: Column<u32>,
    joints: usize,
}

impl Frames {
    pub fn len(&self) -> usize {
        self.t_ms.len
    }

    pub fn is_empty(&self) -> bool {
        self.t_ms.len == 0
    }

    fn push(&mut self, t_s: f64, q: &[f64], step: usize) {
        self.joints = q.len();
        self.t_ms.push((t_s * 1000.0).round() as i64);
        for v in q {
            self.q_urad.push(micro(*v));
        }
        self.step.push(u32::try_from(step).unwrap_or(u32::MAX));
    }

    fn clear(&mut self) {
        self.t_ms.clear();
        self.q_urad.clear();
        self.step.clear();
    }

    /// The time of frame `i` (s).
    pub fn t(&self, i: usize) -> Option<f64> {
        self.t_ms.get(i).map(|ms| ms as f64 / 1000.0)
    }

    /// The joints of frame `i` (rad, rounded as [`r6`]).
    pub fn q(&self, i: usize) -> Option<Vec<f64>> {
        let n = self.joints;
        (0..n)
            .map(|j| self.q_urad.get(i * n + j).map(|v| f64::from(v) / 1e6))
            .collect()
    }

    /// The step of frame `i`.
    pub fn step(&self, i: usize) -> Option<usize> {
        self.step.get(i).map(|k| k as usize)
    }
}

impl Serialize for Frames {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Frames", 3)?;
        st.serialize_field("t_ms", &Deltas(|| self.t_ms.iter(), 1))?;
        st.serialize_field("q_urad", &Deltas(|| self.q_urad.iter(), self.joints.max(1)))?;
        st.serialize_field("step", &Deltas(|| self.step.iter(), 1))?;
        st.end()
    }
}

/// A column that grows in chunks of [`CHUNK`] values rather than by doubling, so at most
/// one chunk is unused (a long program's frames are tens of megabytes).
#[derive(Clone, Debug)]
struct Column<T> {
    chunks: Vec<Vec<T>>,
    len: usize,
}

const CHUNK: usize = 1 << 15;

impl<T> Default for Column<T> {
    fn default() -> Self {
        Column {
            chunks: Vec::new(),
            len: 0,
        }
    }
}

impl<T: Copy> Column<T> {
    fn push(&mut self, v: T) {
        match self.chunks.last_mut() {
            Some(c) if c.len() < CHUNK => c.push(v),
            _ => {
                let mut c = Vec::with_capacity(CHUNK);
                c.push(v);
                self.chunks.push(c);
            }
        }
        self.len += 1;
    }

    fn clear(&mut self) {
        self.chunks.clear();
        self.len = 0;
    }

    fn get(&self, i: usize) -> Option<T> {
        self.chunks.get(i / CHUNK)?.get(i % CHUNK).copied()
    }

    fn iter(&self) -> impl Iterator<Item = T> + '_ {
        self.chunks.iter().flatten().copied()
    }
}

/// A column written as differences from the value `stride` places before (the first
/// `stride` values as they are).
struct Deltas<F>(F, usize);

impl<F: Fn() -> I, I: Iterator<Item = T>, T: Into<i64>> Serialize for Deltas<F> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = self.1.max(1);
        let mut before = vec![0i64; k];
        s.collect_seq((self.0)().enumerate().map(|(i, x)| {
            let x: i64 = x.into();
            let d = x - before[i % k];
            before[i % k] = x;
            d
        }))
    }
}

/// A path's points in the JSON: one flat array, each coordinate a difference from the same
/// coordinate of the point before (the first point's own).
fn deltas_3<S: serde::Serializer>(points: &[[i32; 3]], s: S) -> Result<S::Ok, S::Error> {
    Deltas(|| points.iter().flatten().copied(), 3).serialize(s)
}

/// A position (m) in µm, rounded as [`r6`].
fn micro(v: f64) -> i32 {
    (r6(v) * 1e6).round() as i32
}

/// A TCP path piece of one motion.
#[derive(Clone, Debug, Serialize)]
pub struct Segment {
    /// `joint`, `linear` or `guarded`.
    pub kind: &'static str,
    pub step: usize,
    /// The motion as the IR prints it (`movel above(...)`).
    pub motion: String,
    /// TCP positions in the cell (µm); in the JSON `points_um`, see [`deltas_3`] (an array
    /// per point was most of a long program's page and of its parse time).
    #[serde(rename = "points_um", serialize_with = "deltas_3")]
    pub points: Vec<[i32; 3]>,
    /// The frame where the motion ends (its joints are the motion's end joints) and the
    /// verified TCP there: the page checks its forward kinematics against these.
    pub end_frame: usize,
    pub end_tcp: [f64; 3],
}

impl Segment {
    /// The points in metres.
    pub fn points_m(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.points.iter().map(|p| p.map(|v| f64::from(v) / 1e6))
    }
}

/// Where the gripper opens or closes.
#[derive(Clone, Debug, Serialize)]
pub struct Marker {
    /// `open` or `close`.
    pub kind: &'static str,
    pub at: [f64; 3],
    pub step: usize,
    pub frame: usize,
}

/// From `frame` on, an object is at `pose` (cell frame), or held at `held` (TCP frame).
#[derive(Clone, Debug, Serialize)]
pub struct TrackEntry {
    pub frame: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pose: Option<PoseJ>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held: Option<PoseJ>,
    /// Not in the cell from `frame` on (a part that has not arrived).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub absent: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct StepView {
    /// The user's statement as written.
    pub text: String,
    /// `file:line:column` of the statement.
    pub at: String,
    pub skill: String,
    pub frame_start: usize,
    pub frame_end: usize,
    pub failed: bool,
    /// In a task with branches, the last input reading the step runs under, in short
    /// (`part_good false (line 27)`, `tray_full false: iteration 2 (line 33)`); the page
    /// labels the path where it starts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub when: Option<String>,
}

/// The first target that failed geometric verification.
#[derive(Clone, Debug, Serialize)]
pub struct FailureView {
    pub step: usize,
    pub code: String,
    pub message: String,
    pub notes: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub help: Option<String>,
    /// What the failing motion aimed at, as the user names it.
    pub target: String,
    /// The failing target's TCP position (m), when it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at: Option<[f64; 3]>,
}

/// One task's plan, replayed.
#[derive(Clone, Debug, Serialize, Default)]
pub struct PlanView {
    pub name: String,
    pub steps: Vec<StepView>,
    pub frames: Frames,
    pub segments: Vec<Segment>,
    pub markers: Vec<Marker>,
    /// Per object (index as in `cell.objects`): where it is from which frame on.
    pub tracks: Vec<Vec<TrackEntry>>,
    pub failure: Option<FailureView>,
    /// Whether geometric verification ran (it does not when the program has other errors).
    pub verified: bool,
    pub duration: f64,
    /// For a task with branches on the cell's inputs, one plan per path: the path's
    /// readings (`print::path_label`: `part_good true (line 27), while not tray_full max
    /// 3: 2 iterations (line 33)`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// Whether the task has more paths than [`MAX_PREVIEW_PATHS`], which are not shown.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub more_paths: bool,
}

/// Most paths of one task the preview replays, each as its own plan.
pub const MAX_PREVIEW_PATHS: usize = 32;

#[derive(Clone, Debug, Serialize)]
pub struct DiagView {
    pub severity: &'static str,
    pub code: String,
    pub message: String,
    pub at: String,
    pub notes: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub help: Option<String>,
}

impl DiagView {
    pub fn of(d: &Diagnostic, map: &SourceMap) -> DiagView {
        let span = d.primary_span().filter(|s| map.try_get(s.file).is_some());
        DiagView {
            severity: if d.is_error() { "error" } else { "warning" },
            code: d.code.0.to_string(),
            message: d.message.clone(),
            at: if let Some(span) = span {
                map.location(span)
            } else {
                String::new()
            },
            notes: d.notes.clone(),
            help: d.help.clone(),
        }
    }
}

/// Everything a viewer page shows: the cell, the plans and the diagnostics.
#[derive(Clone, Debug, Serialize)]
pub struct ViewDoc {
    /// Format version of this JSON.
    pub version: u32,
    pub title: String,
    pub cell: CellView,
    pub plans: Vec<PlanView>,
    /// The plan shown first.
    pub selected: usize,
    pub diagnostics: Vec<DiagView>,
}

/// The robot of the cell as verification sees it (model, tool, base and TCP poses).
pub struct RobotSetup {
    pub model: RobotModel,
    pub tool: Option<ToolModel>,
    pub base: Pose,
    /// TCP in the flange frame.
    pub tcp: Pose,
    pub name: String,
    pub speed: Option<f64>,
    /// The robot's default acceleration of linear moves (m/s²).
    pub accel: Option<f64>,
}

impl RobotSetup {
    /// The cell's first robot, loaded as the verifier loads it (`robotc_cell::robot_models`;
    /// `robot_override`: `--robot`). `Err` says why there is none.
    pub fn of(
        p: &Program,
        robot_override: Option<&str>,
    ) -> Result<RobotSetup, robotc_cell::RobotError> {
        let robot = p.robots.first().ok_or(robotc_cell::RobotError::NoRobot)?;
        let (model, tool) = robotc_cell::robot_models(robot, robot_override)?;
        let tcp = match &robot.tool {
            Some(t) => pose::from_xyz_rpy(t.tcp.xyz, t.tcp.rpy),
            None => Pose::identity(),
        };
        Ok(RobotSetup {
            model,
            tool,
            base: pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy),
            tcp,
            name: robot.name.clone(),
            speed: robot.speed,
            accel: robot.accel,
        })
    }

    pub fn tcp_world(&self, q: &[f64]) -> Pose {
        self.base * self.model.fk(q).unwrap_or_else(|_| Pose::identity()) * self.tcp
    }
}

fn category_name(c: Category) -> &'static str {
    c.name()
}

/// The cell at its declared state.
pub fn cell_view(p: &Program, robot: Option<&RobotSetup>) -> CellView {
    let mut scene = Scene::new(p);
    scene.reset(p, &World::initial(p));
    let objects = p
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| ObjectView {
            name: o.name.clone(),
            kind: p
                .kinds
                .get(o.kind)
                .map(|k| k.name.clone())
                .unwrap_or_default(),
            category: category_name(o.category),
            color: o.props.color.clone(),
            label: o.props.label.clone(),
            shape: vscene::shape_of(o).map(|(prim, centre)| ShapeView::of(&prim, &centre)),
            human: o.human,
            selectable: matches!(o.category, Category::Part | Category::Tool) && !o.human,
            pose: PoseJ::of(&scene.pose(i)),
            absent: scene.locs()[i] == Loc::Absent,
        })
        .collect();
    let slots = p
        .slots
        .iter()
        .enumerate()
        .map(|(s, slot)| {
            let owner = &p.objects[slot.owner];
            let part = matches!(owner.category, Category::Part | Category::Tool) && !owner.human;
            SlotView {
                id: p.slot_path(s),
                owner: slot.owner,
                local: PoseJ::of(&vscene::slot_in_owner(p, s)),
                drawn: !(part && slot.name == "top"),
            }
        })
        .collect();
    let regions = p
        .regions
        .iter()
        .map(|r| {
            let parent = match r.parent {
                Parent::World => Pose::identity(),
                Parent::Object(x) => scene.pose(x),
                Parent::Slot(s) => scene.location_pose(p, &Value::Slot(s)),
            };
            RegionView {
                name: r.name.clone(),
                pose: PoseJ::of(&(parent * vscene::region_in_parent(r))),
                extent: r.extent.map(r6),
            }
        })
        .collect();
    CellView {
        name: p.cell_name.clone().unwrap_or_default(),
        robot: robot.map(robot_view),
        objects,
        slots,
        regions,
    }
}

/// The robot part of the document.
pub fn robot_view(r: &RobotSetup) -> RobotView {
    let m = &r.model;
    RobotView {
        name: r.name.clone(),
        model: m.name().to_string(),
        display_name: m.info.display_name.clone(),
        base: PoseJ::of(&r.base),
        joints: m
            .joints
            .iter()
            .map(|j| JointView {
                name: j.name.clone(),
                kind: match j.kind {
                    JointKind::Prismatic => "prismatic",
                    _ => "revolute",
                },
                origin: PoseJ::of(&j.origin),
                axis: p3(&j.axis.into_inner()),
            })
            .collect(),
        bodies: m
            .bodies
            .iter()
            .map(|b| BodyView {
                name: b.display_name.clone(),
                shapes: b
                    .shapes
                    .iter()
                    .map(|s| ShapeView::of(&s.primitive, &s.pose))
                    .collect(),
            })
            .collect(),
        flange_offset: PoseJ::of(&m.flange_offset),
        tool: match &r.tool {
            Some(t) => t
                .shapes
                .iter()
                .map(|s| ShapeView::of(&s.primitive, &s.pose))
                .collect(),
            None => generic_tool(&r.tcp),
        },
        tcp: PoseJ::of(&r.tcp),
        home: m.home().into_iter().map(r6).collect(),
    }
}

/// A tool without a shipped model (`custom`) is drawn as a cylinder of 25 mm radius from
/// the flange to the TCP, so the view shows where the TCP is.
fn generic_tool(tcp: &Pose) -> Vec<ShapeView> {
    let v = tcp.translation.vector;
    let len = v.norm();
    if len < 1e-3 {
        return Vec::new();
    }
    let rot = nalgebra::UnitQuaternion::rotation_between(&nalgebra::Vector3::z(), &v)
        .unwrap_or_else(|| {
            nalgebra::UnitQuaternion::from_axis_angle(
                &nalgebra::Vector3::x_axis(),
                std::f64::consts::PI,
            )
        });
    let at = Pose::from_parts(nalgebra::Translation3::from(v / 2.0), rot);
    vec![ShapeView::of(
        &Primitive::Cylinder {
            radius: 0.025,
            half_length: len / 2.0,
        },
        &at,
    )]
}

/// Replays verified steps from a world and a joint state, building a plan view.
pub struct Replay<'a> {
    p: &'a Program,
    r: &'a RobotSetup,
    map: &'a SourceMap,
    scene: Scene,
    q: Vec<f64>,
    held: Option<(usize, Pose)>,
    t: f64,
    plan: PlanView,
    stopped: bool,
}

impl<'a> Replay<'a> {
    /// Starts at `world` (object locations) with the robot at `q` (its home when `None`).
    pub fn new(
        p: &'a Program,
        r: &'a RobotSetup,
        map: &'a SourceMap,
        world: &World,
        q: Option<Vec<f64>>,
    ) -> Replay<'a> {
        let mut scene = Scene::new(p);
        scene.reset(p, world);
        let q = q
            .filter(|q| q.len() == r.model.dof())
            .unwrap_or_else(|| r.model.home());
        let mut rp = Replay {
            p,
            r,
            map,
            scene,
            q,
            held: None,
            t: 0.0,
            plan: PlanView {
                tracks: vec![Vec::new(); p.objects.len()],
                verified: true,
                ..PlanView::default()
            },
            stopped: false,
        };
        rp.push_frame(0.0, usize::MAX);
        for o in 0..p.objects.len() {
            let pose = rp.scene.pose(o);
            let absent = rp.scene.locs()[o] == Loc::Absent;
            rp.plan.tracks[o].push(TrackEntry {
                frame: 0,
                pose: (!absent).then(|| PoseJ::of(&pose)),
                held: None,
                absent,
            });
        }
        rp
    }

    /// Current joints.
    pub fn joints(&self) -> &[f64] {
        &self.q
    }

    /// Whether a failure stopped the replay.
    pub fn stopped(&self) -> bool {
        self.stopped
    }

    /// Every object's pose in the cell now (a held object where the gripper has it).
    pub fn object_poses(&self) -> Vec<Pose> {
        let mut v = self.scene.poses();
        if let Some((o, rel)) = self.held {
            if let Some(x) = v.get_mut(o) {
                *x = self.tcp_now() * rel;
            }
        }
        v
    }

    /// Starts a new plan from where the replay is now: frames, paths, markers and steps so
    /// far are dropped, and every object's track starts at its current pose (the REPL
    /// replays what was executed, then shows the queue from there).
    pub fn restart(&mut self) {
        let poses = self.object_poses();
        self.plan.steps.clear();
        self.plan.frames.clear();
        self.plan.segments.clear();
        self.plan.markers.clear();
        self.plan.failure = None;
        self.stopped = false;
        self.t = 0.0;
        self.push_frame(0.0, usize::MAX);
        for (o, pose) in poses.iter().enumerate() {
            let entry = match self.held {
                Some((h, rel)) if h == o => TrackEntry {
                    frame: 0,
                    pose: None,
                    held: Some(PoseJ::of(&rel)),
                    absent: false,
                },
                _ => TrackEntry {
                    frame: 0,
                    pose: Some(PoseJ::of(pose)),
                    held: None,
                    absent: false,
                },
            };
            self.plan.tracks[o] = vec![entry];
        }
    }

    /// The held object and its pose in the TCP frame.
    pub fn held(&self) -> Option<(usize, Pose)> {
        self.held
    }

    fn push_frame(&mut self, dt: f64, step: usize) {
        self.t += dt.max(0.0);
        let step = if step == usize::MAX { 0 } else { step };
        self.plan.frames.push(self.t, &self.q, step);
    }

    fn frame_index(&self) -> usize {
        self.plan.frames.len().saturating_sub(1)
    }

    fn tcp_now(&self) -> Pose {
        self.r.tcp_world(&self.q)
    }

    /// Adds the samples of one motion as frames (spread over `duration`) and a segment.
    fn motion_samples(
        &mut self,
        samples: Vec<Vec<f64>>,
        duration: f64,
        kind: &'static str,
        step: usize,
        text: String,
        end_tcp: [f64; 3],
    ) {
        let samples = thin(samples, MAX_SAMPLES);
        let r = self.r;
        let tcp: Vec<[f64; 3]> = samples
            .iter()
            .map(|q| p3(&r.tcp_world(q).translation.vector))
            .collect();
        let n = samples.len().saturating_sub(1).max(1);
        // Frames only where the joints leave the straight line (in joint space, at the
        // samples' even times) between the kept ones; the page interpolates between
        // frames the same way, so a joint move is its ends and a linear move a few frames.
        let mut prev = 0;
        for i in keep_within(&samples, JOINT_TOLERANCE_RAD)
            .into_iter()
            .skip(1)
        {
            self.q = samples[i].clone();
            self.push_frame(duration * (i - prev) as f64 / n as f64, step);
            prev = i;
        }
        if samples.len() <= 1 {
            self.push_frame(duration, step);
        }
        // The drawn path within 0.01 mm of every sample.
        let points = keep_near_path(&tcp, PATH_TOLERANCE_M)
            .into_iter()
            .map(|i| tcp[i].map(micro))
            .collect();
        self.plan.segments.push(Segment {
            kind,
            step,
            motion: text,
            points,
            end_frame: self.frame_index(),
            end_tcp,
        });
    }

    /// Replays one step; returns `false` (and records the failure) when a motion has no
    /// verified solution. `diag` is the diagnostic verification gave for this step.
    pub fn step(&mut self, index: usize, step: &Step, diag: Option<&Diagnostic>) -> bool {
        if self.stopped {
            return false;
        }
        let frame_start = self.frame_index();
        // The statement as the user wrote it when it names its arguments; a statement in a
        // loop (`move b to s`) is shown with the values it was called with.
        let written = self.map.snippet(step.span).trim().to_string();
        let written = written
            .lines()
            .next()
            .unwrap_or_default()
            .trim()
            .to_string();
        let called = step_text(self.p, step);
        let names: Vec<String> = step
            .args
            .iter()
            .filter(|a| !matches!(a, Value::Quantity(..)))
            .map(|a| robotc_sema::print::value(self.p, a))
            .collect();
        let written_words = words(&written);
        let names_written = names.iter().all(|n| written_words.contains(&n.as_str()));
        let text = if !written.is_empty() && written.len() <= 200 && names_written {
            written
        } else {
            called
        };
        self.plan.steps.push(StepView {
            text,
            at: if self.map.try_get(step.span.file).is_some() {
                self.map.location(step.span)
            } else {
                String::new()
            },
            skill: step.skill.to_string(),
            frame_start,
            frame_end: frame_start,
            failed: false,
            when: None,
        });
        let region_pose = step
            .region_choice
            .as_ref()
            .and_then(|r| pose::from_xyz_quat_wxyz(r.position_m, r.quaternion_wxyz).ok());
        let mut ok = true;
        for node in &step.motions {
            let text = robotc_sema::print::motion(self.p, &node.motion);
            let targeted = matches!(
                node.motion,
                Motion::Approach { .. }
                    | Motion::MoveJoint { .. }
                    | Motion::MoveLinear { .. }
                    | Motion::GuardedMove { .. }
                    | Motion::Retract { .. }
                    | Motion::Rotate { feed: Some(_), .. }
            );
            if targeted && node.solution.is_none() {
                self.fail(index, step, &node.motion, region_pose, diag);
                ok = false;
                break;
            }
            match (&node.motion, &node.solution) {
                (Motion::Approach { .. } | Motion::MoveJoint { .. }, Some(s)) => {
                    let to = s.joints_rad.clone();
                    // A planned motion goes through its via configurations, a joint move
                    // from each to the next.
                    let mut corners = vec![self.q.clone()];
                    corners.extend(s.planned.iter().flat_map(|p| p.vias_rad.iter().cloned()));
                    corners.push(to.clone());
                    let mut path = vec![self.q.clone()];
                    for w in corners.windows(2) {
                        let piece = robotc_geometry::interpolate_joint_move(
                            &self.r.model,
                            &w[0],
                            &w[1],
                            2f64.to_radians(),
                        )
                        .map(|p| p.samples)
                        .unwrap_or_else(|_| vec![w[0].clone(), w[1].clone()]);
                        path.extend(piece.into_iter().skip(1));
                    }
                    let settings = match node.motion {
                        Motion::MoveJoint {
                            speed_m_s,
                            accel_m_s2,
                            ..
                        } => robotc_geometry::speeds::JointSettings::resolve(
                            &self.r.model,
                            speed_m_s,
                            accel_m_s2,
                        ),
                        _ => robotc_geometry::speeds::JointSettings::FULL,
                    };
                    let d = corners
                        .windows(2)
                        .map(|w| {
                            timing::joint_move_s(&self.r.model, &w[0], &w[1], settings)
                                .unwrap_or(0.0)
                        })
                        .sum();
                    let end = s.tcp_world.position_m.map(r6);
                    self.motion_samples(path, d, "joint", index, text, end);
                }
                (
                    Motion::MoveLinear {
                        speed_m_s,
                        accel_m_s2,
                        ..
                    }
                    | Motion::GuardedMove {
                        speed_m_s,
                        accel_m_s2,
                        ..
                    },
                    Some(s),
                ) => {
                    let (kind, guard) = match node.motion {
                        Motion::GuardedMove { force_n, .. } => ("guarded", Some(force_n)),
                        _ => ("linear", None),
                    };
                    let speed = timing::linear_settings(
                        *speed_m_s,
                        *accel_m_s2,
                        self.r.speed,
                        self.r.accel,
                    );
                    self.linear(s, speed, guard, kind, index, text);
                }
                (Motion::Retract { .. }, Some(s)) => {
                    let speed = timing::linear_settings(None, None, self.r.speed, self.r.accel);
                    self.linear(s, speed, None, "linear", index, text);
                }
                (Motion::Open | Motion::Close, _) => {
                    let kind = if matches!(node.motion, Motion::Open) {
                        "open"
                    } else {
                        "close"
                    };
                    let at = p3(&self.tcp_now().translation.vector);
                    let tool = self.p.robots.first().and_then(|r| r.tool.as_ref());
                    self.push_frame(
                        timing::gripper_s(tool, matches!(node.motion, Motion::Close)),
                        index,
                    );
                    let frame = self.frame_index();
                    self.plan.markers.push(Marker {
                        kind,
                        at,
                        step: index,
                        frame,
                    });
                }
                (Motion::Attach { object }, _) => {
                    let rel = self.tcp_now().inverse() * self.scene.pose(*object);
                    self.held = Some((*object, rel));
                    self.scene.hold(*object);
                    let frame = self.frame_index();
                    self.plan.tracks[*object].push(TrackEntry {
                        frame,
                        pose: None,
                        held: Some(PoseJ::of(&rel)),
                        absent: false,
                    });
                }
                (Motion::Detach { object }, _) => {
                    let (o, at) = match self.held.take() {
                        Some((o, rel)) => (o, self.tcp_now() * rel),
                        None => (*object, self.scene.pose(*object)),
                    };
                    self.scene.release(o, at);
                    let frame = self.frame_index();
                    self.plan.tracks[o].push(TrackEntry {
                        frame,
                        pose: Some(PoseJ::of(&at)),
                        held: None,
                        absent: false,
                    });
                }
                (Motion::Wait { duration_s }, _) => {
                    self.push_frame(timing::wait_s(*duration_s), index)
                }
                // The nominal operator of the simulator pulls after its delay.
                (Motion::WaitForce { force_n, timeout_s }, _) => self.push_frame(
                    timing::wait_force_s(
                        *force_n,
                        *timeout_s,
                        robotc_runtime::process::OPERATOR_DELAY_S,
                        robotc_runtime::process::OPERATOR_FORCE_N,
                    ),
                    index,
                ),
                // A thread feed: the TCP along the tool axis in the spindle's time.
                (Motion::Rotate { angle_rad, .. }, Some(s)) => {
                    let samples = self.linear_samples(s);
                    let end = s.tcp_world.position_m.map(r6);
                    let d = timing::rotate_s(*angle_rad);
                    self.motion_samples(samples, d, "linear", index, text, end);
                }
                (Motion::Rotate { angle_rad, .. }, None) => {
                    self.push_frame(timing::rotate_s(*angle_rad), index)
                }
                // The program goes on when the output is off again, as the simulator has it.
                (Motion::PulseSignal { duration_s, .. }, _) => {
                    self.push_frame(timing::wait_s(*duration_s), index)
                }
                _ => {}
            }
        }
        if ok {
            let frame = self.frame_index();
            for (o, l) in step.post.loc.iter().enumerate() {
                // A part that arrived (its `wait for` completed) is drawn from here on, at
                // its declared place: its arrival's slot.
                if self.scene.locs()[o] == Loc::Absent && *l != Loc::Absent {
                    let pose = self.scene.pose(o);
                    self.plan.tracks[o].push(TrackEntry {
                        frame,
                        pose: Some(PoseJ::of(&pose)),
                        held: None,
                        absent: false,
                    });
                }
                self.scene.set_loc(o, *l);
            }
        }
        let end = self.frame_index();
        if let Some(s) = self.plan.steps.last_mut() {
            s.frame_end = end;
            s.failed = !ok;
        }
        ok
    }

    fn linear(
        &mut self,
        s: &robotc_sema::ir::Solution,
        speed: robotc_geometry::speeds::CartesianSettings,
        guard: Option<f64>,
        kind: &'static str,
        index: usize,
        text: String,
    ) {
        let samples = self.linear_samples(s);
        let end = s.tcp_world.position_m.map(r6);
        let r = self.r;
        let timed = timing::linear_move(&r.model, &samples, speed, &|i| r.tcp_world(&samples[i]));
        // A guarded move stops where its contact trips the guard (the simulator's rule).
        let d = match guard {
            Some(threshold) => timing::guarded_move_s(timed.length_m, speed, threshold),
            None => timed.duration_s,
        };
        self.motion_samples(samples, d, kind, index, text, end);
    }

    /// The joint samples of a straight-line move from here to a verified solution.
    fn linear_samples(&self, s: &robotc_sema::ir::Solution) -> Vec<Vec<f64>> {
        let to = s.joints_rad.clone();
        let target = pose::from_xyz_quat_wxyz(s.tcp_world.position_m, s.tcp_world.quaternion_wxyz)
            .ok()
            .map(|t| self.r.base.inverse() * t);
        let opts = LinearMoveOptions {
            tcp: self.r.tcp,
            ..LinearMoveOptions::default()
        };
        let mut samples = target
            .and_then(|t| {
                robotc_geometry::check_linear_move(&self.r.model, &self.q, &t, &opts).ok()
            })
            .map(|p| p.samples)
            .unwrap_or_else(|| vec![self.q.clone(), to.clone()]);
        // The verified end joints are the end of the path, whatever the re-sampling gave.
        if let Some(last) = samples.last_mut() {
            *last = to;
        }
        samples
    }

    fn fail(
        &mut self,
        index: usize,
        step: &Step,
        motion: &Motion,
        region_pose: Option<Pose>,
        diag: Option<&Diagnostic>,
    ) {
        self.stopped = true;
        let payload = diag.is_some_and(|d| d.code == robotc_diagnostics::registry::PAYLOAD);
        let (target, at) = if payload {
            (
                "the payload".to_string(),
                Some(p3(&self.tcp_now().translation.vector)),
            )
        } else {
            match motion.target() {
                Some(t) => {
                    let rp = region_pose.or_else(|| self.region_centre(step));
                    (
                        robotc_sema::print::target(self.p, t),
                        Some(p3(&self.target_pose(t, rp).translation.vector)),
                    )
                }
                None => (
                    "the retract point".to_string(),
                    Some(p3(&self.tcp_now().translation.vector)),
                ),
            }
        };
        self.plan.failure = Some(match diag {
            Some(d) => FailureView {
                step: index,
                code: d.code.0.to_string(),
                message: d.message.clone(),
                notes: d.notes.clone(),
                help: d.help.clone(),
                target,
                at,
            },
            None => FailureView {
                step: index,
                code: String::new(),
                message: format!(
                    "`{}` was not verified geometrically",
                    robotc_sema::print::motion(self.p, motion)
                ),
                notes: Vec::new(),
                help: None,
                target,
                at,
            },
        });
    }

    /// The centre of the goal region a step places into (for a failed region choice).
    fn region_centre(&self, step: &Step) -> Option<Pose> {
        step.args.iter().find_map(|a| match a {
            Value::Region(r) => {
                let region = &self.p.regions[*r];
                let parent = match region.parent {
                    Parent::World => Pose::identity(),
                    Parent::Object(x) => self.scene.pose(x),
                    Parent::Slot(s) => self.scene.location_pose(self.p, &Value::Slot(s)),
                };
                Some(parent * vscene::region_in_parent(region))
            }
            _ => None,
        })
    }

    /// The TCP pose a target asks for, composed by the verifier's own function.
    fn target_pose(&self, t: &Target, region_pose: Option<Pose>) -> Pose {
        robotc_cell::target_pose(
            self.p,
            &self.scene,
            self.held,
            &|| self.tcp_now(),
            &|q| self.r.tcp_world(q),
            t,
            region_pose,
        )
    }

    pub fn finish(mut self, name: &str) -> PlanView {
        self.plan.name = name.to_string();
        self.plan.duration = self
            .plan
            .frames
            .t(self.plan.frames.len().wrapping_sub(1))
            .unwrap_or(0.0);
        self.plan
    }
}

/// How far (rad) the page's interpolation between frames may leave a sample's joints.
const JOINT_TOLERANCE_RAD: f64 = 1e-4;
/// How far (m) the drawn TCP path may leave a sample's TCP.
const PATH_TOLERANCE_M: f64 = 1e-5;

/// The indices of the points to keep, first and last always, so that every dropped point
/// is within `tol` (per coordinate) of the straight line between its kept neighbours at
/// its index's share of the way (Douglas–Peucker on the index as time): what the page's
/// interpolation between frames needs.
fn keep_within<P: AsRef<[f64]>>(pts: &[P], tol: f64) -> Vec<usize> {
    keep_by(pts, tol, |p, a, b, u| {
        p.iter()
            .zip(a.iter().zip(b))
            .map(|(v, (x, y))| (v - (x + (y - x) * u)).abs())
            .fold(0.0, f64::max)
    })
}

/// The indices of the points of a drawn path to keep, first and last always, so that every
/// dropped point is within `tol` of the segment between its kept neighbours (Douglas–Peucker
/// on the shape alone: a straight move is its two ends, however its samples are spaced).
fn keep_near_path(pts: &[[f64; 3]], tol: f64) -> Vec<usize> {
    keep_by(pts, tol, |p, a, b, _| distance_to_piece(p, a, b))
}

/// The distance from `p` to the straight piece from `a` to `b` (3-D).
fn distance_to_piece(p: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let d: [f64; 3] = std::array::from_fn(|k| b[k] - a[k]);
    let w: [f64; 3] = std::array::from_fn(|k| p[k] - a[k]);
    let dd: f64 = d.iter().map(|x| x * x).sum();
    let s = if dd > 0.0 {
        (w.iter().zip(&d).map(|(x, y)| x * y).sum::<f64>() / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (0..3)
        .map(|k| (w[k] - s * d[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Douglas–Peucker with the distance `far(point, kept start, kept end, index share)`.
fn keep_by<P: AsRef<[f64]>>(
    pts: &[P],
    tol: f64,
    far: impl Fn(&[f64], &[f64], &[f64], f64) -> f64,
) -> Vec<usize> {
    if pts.len() <= 2 {
        return (0..pts.len()).collect();
    }
    let last = pts.len() - 1;
    let mut keep = vec![false; pts.len()];
    keep[0] = true;
    keep[last] = true;
    let mut todo = vec![(0, last)];
    while let Some((a, b)) = todo.pop() {
        let (pa, pb) = (pts[a].as_ref(), pts[b].as_ref());
        let mut worst = (0.0, a);
        for (i, p) in pts.iter().enumerate().take(b).skip(a + 1) {
            let u = (i - a) as f64 / (b - a) as f64;
            let d = far(p.as_ref(), pa, pb, u);
            if d > worst.0 {
                worst = (d, i);
            }
        }
        if worst.0 > tol {
            keep[worst.1] = true;
            todo.push((a, worst.1));
            todo.push((worst.1, b));
        }
    }
    (0..pts.len()).filter(|&i| keep[i]).collect()
}

/// At most `n` samples, first and last kept, evenly spaced.
fn thin(samples: Vec<Vec<f64>>, n: usize) -> Vec<Vec<f64>> {
    if samples.len() <= n || n < 2 {
        return samples;
    }
    let last = samples.len() - 1;
    (0..n)
        .map(|i| samples[(i * last + (n - 1) / 2) / (n - 1)].clone())
        .collect()
}

/// `move block3 to palette.L10`: the skill and its arguments with their prepositions, as
/// the statement would be written.
pub fn step_text(p: &Program, s: &Step) -> String {
    let params = p.skill_named(&s.skill).map(|k| &p.skills[k].params);
    let mut parts = vec![s.skill.to_string()];
    for (i, a) in s.args.iter().enumerate() {
        if let Some(l) = params
            .and_then(|ps| ps.get(i))
            .and_then(|x| x.label.clone())
        {
            parts.push(l);
        }
        parts.push(robotc_sema::print::value(p, a));
    }
    parts.join(" ")
}

fn words(s: &str) -> Vec<&str> {
    s.split_whitespace().collect()
}

/// Replays one task of the verified IR. `verified`: whether geometric verification ran;
/// `diags`: the program's diagnostics (the failing step's is matched by its span).
pub fn plan_view(
    p: &Program,
    r: &RobotSetup,
    map: &SourceMap,
    task: &TaskIr,
    verified: bool,
    diags: &[Diagnostic],
) -> PlanView {
    let steps = task.steps.iter().map(std::borrow::Cow::Borrowed);
    replay_counted(p, r, map, task, steps, counts(&task.steps), verified, diags)
}

/// [`plan_view`] of a task that is not needed afterwards: each step is dropped once it is
/// replayed, so a long program's verified IR and its plan are not both held whole.
pub fn plan_view_owned(
    p: &Program,
    r: &RobotSetup,
    map: &SourceMap,
    mut task: TaskIr,
    verified: bool,
    diags: &[Diagnostic],
) -> PlanView {
    let steps = std::mem::take(&mut task.steps);
    let n = counts(&steps);
    let steps = steps.into_iter().map(std::borrow::Cow::Owned);
    replay_counted(p, r, map, &task, steps, n, verified, diags)
}

/// How many steps and verified motions (a segment each) `steps` has.
fn counts(steps: &[Step]) -> (usize, usize) {
    let verified = steps
        .iter()
        .flat_map(|s| s.motions.iter())
        .filter(|m| m.solution.is_some())
        .count();
    (steps.len(), verified)
}

/// Replays `steps` of `task` (its name, start and branches); `counts`: how many steps and
/// verified motions there are.
#[allow(clippy::too_many_arguments)]
fn replay_counted<'s>(
    p: &Program,
    r: &RobotSetup,
    map: &SourceMap,
    task: &TaskIr,
    steps: impl Iterator<Item = std::borrow::Cow<'s, Step>>,
    (step_count, verified_motions): (usize, usize),
    verified: bool,
    diags: &[Diagnostic],
) -> PlanView {
    let mut rp = Replay::new(p, r, map, &task.initial, None);
    // A segment a verified motion: reserved, as a doubling vector of a long program's
    // segments is up to half unused.
    rp.plan.segments.reserve_exact(verified_motions);
    rp.plan.steps.reserve_exact(step_count);
    if verified {
        // The gripper's activation at the start, as the simulated run has it.
        rp.t += timing::activation_s(p.robots.first().and_then(|r| r.tool.as_ref()));
        for (i, step) in steps.enumerate() {
            let diag = diags
                .iter()
                .find(|d| d.is_error() && d.primary_span() == Some(step.span));
            let diag = diag.or_else(|| diags.iter().find(|d| d.is_error()));
            let replayed = rp.step(i, &step, diag);
            if let (Some(v), Some(t)) = (rp.plan.steps.last_mut(), step.guard.last()) {
                v.when = Some(reading_text(p, map, &task.branches, t));
            }
            if !replayed {
                break;
            }
        }
    }
    let mut plan = rp.finish(&task.name);
    plan.verified = verified;
    plan
}

/// One reading of a branch in short: `part_good false (line 27)`, `tray_full false:
/// iteration 2 (line 33)`, `tray_full true: the loop ends after 1 (line 33)`.
fn reading_text(
    p: &Program,
    map: &SourceMap,
    branches: &[robotc_sema::ir::Branch],
    t: &robotc_sema::ir::Test,
) -> String {
    let Some(b) = branches.get(t.branch as usize) else {
        return String::new();
    };
    let name = &p.signals[b.signal].name;
    let line = map.try_get(b.span.file).map(|_| map.line_col(b.span).line);
    let at = line.map_or(String::new(), |l| format!(" (line {l})"));
    match b.kind {
        robotc_sema::ir::BranchKind::If { .. } => format!("{name} {}{at}", t.reads),
        robotc_sema::ir::BranchKind::While {
            iteration,
            continues,
            ..
        } if t.reads == continues => format!("{name} {}: iteration {iteration}{at}", t.reads),
        robotc_sema::ir::BranchKind::While { iteration, .. } => format!(
            "{name} {}: the loop ends after {}{at}",
            t.reads,
            iteration - 1
        ),
    }
}

/// The plans of a task: one, or for a task with branches on the cell's inputs one per
/// path (at most [`MAX_PREVIEW_PATHS`]), each the replay of the steps that path runs.
pub fn plan_views(
    p: &Program,
    r: &RobotSetup,
    map: &SourceMap,
    task: &TaskIr,
    verified: bool,
    diags: &[Diagnostic],
) -> Vec<PlanView> {
    if task.branches.is_empty() {
        return vec![plan_view(p, r, map, task, verified, diags)];
    }
    let mut paths = task.paths_up_to(MAX_PREVIEW_PATHS + 1);
    let more = paths.len() > MAX_PREVIEW_PATHS;
    paths.truncate(MAX_PREVIEW_PATHS);
    paths
        .into_iter()
        .map(|(reads, steps)| {
            let path = TaskIr {
                name: task.name.clone(),
                span: task.span,
                initial: task.initial.clone(),
                steps: steps.iter().map(|&k| task.steps[k].clone()).collect(),
                branches: task.branches.clone(),
            };
            let mut plan = plan_view(p, r, map, &path, verified, diags);
            plan.path = Some(robotc_sema::print::path_label(
                p,
                map,
                &task.branches,
                &reads,
            ));
            plan.more_paths = more;
            plan
        })
        .collect()
}

/// [`plan_views`] of a task that is not needed afterwards (see [`plan_view_owned`]).
pub fn plan_views_owned(
    p: &Program,
    r: &RobotSetup,
    map: &SourceMap,
    task: TaskIr,
    verified: bool,
    diags: &[Diagnostic],
) -> Vec<PlanView> {
    if task.branches.is_empty() {
        return vec![plan_view_owned(p, r, map, task, verified, diags)];
    }
    plan_views(p, r, map, &task, verified, diags)
}

/// The whole document for `robotc preview`. The tasks are taken: each step of the IR is
/// dropped once it is replayed (see [`plan_view_owned`]).
pub fn view_doc(
    title: &str,
    p: &Program,
    r: Option<&RobotSetup>,
    map: &SourceMap,
    tasks: Vec<TaskIr>,
    verified: bool,
    diags: &[Diagnostic],
) -> ViewDoc {
    let plans = match r {
        Some(r) => tasks
            .into_iter()
            .flat_map(|t| plan_views_owned(p, r, map, t, verified, diags))
            .collect(),
        None => Vec::new(),
    };
    ViewDoc {
        version: 2,
        title: title.to_string(),
        cell: cell_view(p, r),
        plans,
        selected: 0,
        diagnostics: diags.iter().map(|d| DiagView::of(d, map)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_keeps_the_ends_and_the_corners() {
        let line: Vec<Vec<f64>> = (0..10).map(|i| vec![i as f64, 2.0 * i as f64]).collect();
        assert_eq!(keep_within(&line, 1e-9), vec![0, 9]);
        let mut bent = line.clone();
        bent[4][1] += 1.0;
        assert_eq!(keep_within(&bent, 0.5), vec![0, 3, 4, 5, 9]);
        assert_eq!(keep_within(&bent, 2.0), vec![0, 9]);
        let one = vec![vec![1.0]];
        assert_eq!(keep_within(&one, 1.0), vec![0]);
        assert!(keep_within::<Vec<f64>>(&[], 1.0).is_empty());
    }

    #[test]
    fn a_drawn_path_keeps_its_shape_not_its_spacing() {
        // A straight move sampled unevenly (as a move that speeds up and slows down is).
        let line: Vec<[f64; 3]> = [0.0, 0.004, 0.007, 0.017, 0.02, 0.03, 0.05]
            .iter()
            .map(|&z| [0.55, 0.02, 0.12 - z])
            .collect();
        assert_eq!(keep_near_path(&line, 1e-5), vec![0, 6]);
        // Spaced unevenly, the page's time interpolation would need every sample.
        assert!(keep_within(&line, 1e-5).len() > 2);
        // A corner 1 mm off the line is kept; 5 µm is not.
        let mut bent = line.clone();
        bent[3][0] += 0.001;
        let kept = keep_near_path(&bent, 1e-5);
        assert!(kept.contains(&3) && kept[0] == 0 && kept.last() == Some(&6));
        // Every dropped point lies within the tolerance of the kept piece around it.
        for w in kept.windows(2) {
            for p in &bent[w[0] + 1..w[1]] {
                assert!(
                    distance_to_piece(p, &bent[w[0]], &bent[w[1]]) <= 1e-5,
                    "{p:?}"
                );
            }
        }
        bent[3][0] = 0.55 + 5e-6;
        assert_eq!(keep_near_path(&bent, 1e-5), vec![0, 6]);
        // A path that turns back on itself keeps the turn (the segment, not the line).
        let back = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.05, 0.0, 0.0]];
        assert_eq!(keep_near_path(&back, 1e-5), vec![0, 1, 2]);
        assert_eq!(keep_near_path(&back[..1], 1e-5), vec![0]);
        assert!(keep_near_path(&[], 1e-5).is_empty());
    }

    #[test]
    fn frames_are_written_as_differences_and_read_back_exactly() {
        let mut f = Frames::default();
        // More frames than a chunk holds, so a frame's joints straddle two chunks.
        let n = CHUNK / 3 + 7;
        for i in 0..n {
            let q: Vec<f64> = (0..7)
                .map(|j| ((i * 7 + j) as f64 * 0.37).sin() * 3.0)
                .collect();
            f.push(i as f64 * 0.0125, &q, i / 5);
        }
        assert_eq!(f.len(), n);
        let json = serde_json::to_value(&f).unwrap();
        let col = |k: &str| -> Vec<i64> {
            json[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_i64().unwrap())
                .collect()
        };
        let sum = |d: Vec<i64>, k: usize| -> Vec<i64> {
            let mut out: Vec<i64> = Vec::with_capacity(d.len());
            for (i, x) in d.iter().enumerate() {
                out.push(x + if i < k { 0 } else { out[i - k] });
            }
            out
        };
        let (t, q, step) = (
            sum(col("t_ms"), 1),
            sum(col("q_urad"), 7),
            sum(col("step"), 1),
        );
        for i in [0, 1, n / 2, n - 1] {
            assert_eq!(f.t(i), Some(t[i] as f64 / 1000.0));
            assert_eq!(f.step(i), Some(step[i] as usize));
            let back: Vec<f64> = q[i * 7..(i + 1) * 7]
                .iter()
                .map(|&v| v as f64 / 1e6)
                .collect();
            assert_eq!(f.q(i), Some(back.clone()));
            let want: Vec<f64> = (0..7)
                .map(|j| r6(((i * 7 + j) as f64 * 0.37).sin() * 3.0))
                .collect();
            for (a, b) in back.iter().zip(&want) {
                assert!((a - b).abs() < 1e-9, "{a} {b}");
            }
        }
        assert_eq!(f.t(n), None);
        assert_eq!(f.q(n), None);
    }

    #[test]
    fn thinning_keeps_the_ends() {
        let v: Vec<Vec<f64>> = (0..100).map(|i| vec![i as f64]).collect();
        let t = thin(v, 24);
        assert_eq!(t.len(), 24);
        assert_eq!(t[0], vec![0.0]);
        assert_eq!(t[23], vec![99.0]);
        assert!(t.windows(2).all(|w| w[0][0] < w[1][0]));
        assert_eq!(thin(vec![vec![1.0]], 24).len(), 1);
    }

    #[test]
    fn rounding_is_stable() {
        assert_eq!(r6(-0.0000001), 0.0);
        assert_eq!(r6(f64::INFINITY), 0.0);
        assert_eq!(r6(0.1234567), 0.123457);
    }
}
