//! Deterministic top and side views of a scene document (`robotc preview --format svg`):
//! the same cell, robot and plan as the HTML viewer, projected orthographically. Every
//! number is printed with one decimal, everything is drawn in declaration order, so the
//! same program gives the same bytes (the snapshot tests rely on it).

use crate::doc::{PlanView, PoseJ, RobotView, ShapeView, ViewDoc};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::fmt::Write;

type Pose = Isometry3<f64>;

const VIEW_W: f64 = 480.0;
const VIEW_H: f64 = 420.0;
const MARGIN: f64 = 20.0;
const TOP: f64 = 40.0;

/// Colours of the path per move kind (the HTML viewer uses the same).
pub fn kind_colour(kind: &str) -> &'static str {
    match kind {
        "joint" => "#e0a800",
        "linear" => "#1f8fd6",
        "guarded" => "#c2188c",
        _ => "#666666",
    }
}

/// A CSS colour for an object: its `color` property when it names one, else by category.
pub fn object_colour(color: Option<&str>, category: &str, human: bool) -> &'static str {
    if human {
        return "#e8b48f";
    }
    if let Some(c) = color {
        let c = c.to_ascii_lowercase();
        let named = [
            ("brown", "#9a6b3f"),
            ("red", "#d03a2f"),
            ("green", "#3f9a4a"),
            ("blue", "#3a6fd0"),
            ("yellow", "#e2c431"),
            ("orange", "#e98a2b"),
            ("black", "#333333"),
            ("white", "#f2f2f2"),
            ("grey", "#9a9a9a"),
            ("gray", "#9a9a9a"),
            ("purple", "#8a4fc0"),
            ("silver", "#c0c6cc"),
        ];
        if let Some((_, v)) = named.iter().find(|(n, _)| *n == c) {
            return v;
        }
    }
    match category {
        "bench" => "#c9c3b8",
        "machine" => "#8fa3b3",
        "part" => "#d9a35f",
        "tool" => "#7d8b99",
        _ => "#b9c7a6",
    }
}

/// Formats a number with one decimal; `-0.0` prints as `0.0`.
pub fn f1(v: f64) -> String {
    let s = format!("{:.1}", if v.is_finite() { v } else { 0.0 });
    if s == "-0.0" {
        "0.0".into()
    } else {
        s
    }
}

pub fn pose_of(p: &PoseJ) -> Pose {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(p.q[0], p.q[1], p.q[2], p.q[3]));
    Isometry3::from_parts(Translation3::new(p.p[0], p.p[1], p.p[2]), q)
}

/// Forward kinematics over the document's chain: the pose of every body in the cell, then
/// the flange last (as `RobotModel::body_poses`, composed with the base).
pub fn body_poses(r: &RobotView, q: &[f64]) -> Vec<Pose> {
    let mut t = pose_of(&r.base);
    let mut out = vec![t];
    for (j, v) in r.joints.iter().zip(q) {
        t *= pose_of(&j.origin);
        let axis = Vector3::from(j.axis);
        let Some(axis) = nalgebra::Unit::try_new(axis, 1e-12) else {
            out.push(t);
            continue;
        };
        if j.kind == "prismatic" {
            t *= Translation3::from(axis.into_inner() * *v);
        } else {
            t *= UnitQuaternion::from_axis_angle(&axis, *v);
        }
        out.push(t);
    }
    out.push(t * pose_of(&r.flange_offset));
    out
}

/// Points on a shape's surface (cell frame) whose convex hull outlines it in any view.
pub fn shape_points(s: &ShapeView, at: &Pose) -> Vec<Point3<f64>> {
    let local = at * pose_of(&s.pose);
    let mut pts = Vec::new();
    let ring = |z: f64, r: f64, pts: &mut Vec<Point3<f64>>| {
        for i in 0..16 {
            let a = i as f64 * std::f64::consts::TAU / 16.0;
            pts.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    };
    match s.shape {
        "box" => {
            let h = s.half.unwrap_or([0.0; 3]);
            for i in 0..8 {
                let sx = if i & 1 == 0 { -1.0 } else { 1.0 };
                let sy = if i & 2 == 0 { -1.0 } else { 1.0 };
                let sz = if i & 4 == 0 { -1.0 } else { 1.0 };
                pts.push(Point3::new(sx * h[0], sy * h[1], sz * h[2]));
            }
        }
        "cylinder" => {
            let (r, hl) = (s.radius.unwrap_or(0.0), s.half_length.unwrap_or(0.0));
            ring(-hl, r, &mut pts);
            ring(hl, r, &mut pts);
        }
        "mesh" => pts.extend(s.vertices.iter().flatten().map(|v| Point3::from(*v))),
        "capsule" => {
            let (r, hl) = (s.radius.unwrap_or(0.0), s.half_length.unwrap_or(0.0));
            for z in [-hl, hl] {
                ring(z, r, &mut pts);
                pts.push(Point3::new(0.0, 0.0, z + z.signum() * r));
                ring(z + z.signum() * r * 0.7, r * 0.7, &mut pts);
            }
        }
        _ => {
            let r = s.radius.unwrap_or(0.0);
            ring(0.0, r, &mut pts);
            for i in 0..16 {
                let a = i as f64 * std::f64::consts::TAU / 16.0;
                pts.push(Point3::new(r * a.cos(), 0.0, r * a.sin()));
                pts.push(Point3::new(0.0, r * a.cos(), r * a.sin()));
            }
        }
    }
    pts.into_iter().map(|p| local * p).collect()
}

/// The convex hull of 2-D points (Andrew's monotone chain), counter-clockwise.
pub fn hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.retain(|p| p[0].is_finite() && p[1].is_finite());
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], *p) <= 0.0 {
            lower.pop();
        }
        lower.push(*p);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], *p) <= 0.0 {
            upper.pop();
        }
        upper.push(*p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

#[derive(Clone, Copy)]
enum View {
    Top,
    Side,
}

impl View {
    fn project(self, p: &Point3<f64>) -> [f64; 2] {
        match self {
            View::Top => [p.x, p.y],
            View::Side => [p.x, p.z],
        }
    }
}

/// Maps cell metres onto one view's pixels.
struct Frame2 {
    x0: f64,
    y0: f64,
    min: [f64; 2],
    scale: f64,
}

impl Frame2 {
    /// Pixel coordinates rounded to the printed 0.1 px.
    fn pxf(&self, p: [f64; 2]) -> [f64; 2] {
        let r = |v: f64| (v * 10.0).round() / 10.0;
        [
            r(self.x0 + (p[0] - self.min[0]) * self.scale),
            r(self.y0 + VIEW_H - (p[1] - self.min[1]) * self.scale),
        ]
    }

    fn px(&self, p: [f64; 2]) -> (String, String) {
        (
            f1(self.x0 + (p[0] - self.min[0]) * self.scale),
            f1(self.y0 + VIEW_H - (p[1] - self.min[1]) * self.scale),
        )
    }
}

struct Item {
    /// Outline points in the cell frame.
    pts: Vec<Point3<f64>>,
    fill: &'static str,
    stroke: &'static str,
    title: String,
    dashed: bool,
}

fn items(doc: &ViewDoc, plan: Option<&PlanView>) -> Vec<Item> {
    let mut out = Vec::new();
    for r in &doc.cell.regions {
        let at = pose_of(&r.pose);
        let half = [
            (r.extent[0] / 2.0).max(0.002),
            (r.extent[1] / 2.0).max(0.002),
            (r.extent[2] / 2.0).max(0.002),
        ];
        let s = ShapeView {
            shape: "box",
            half: Some(half),
            radius: None,
            half_length: None,
            vertices: None,
            triangles: None,
            pose: PoseJ::of(&Pose::identity()),
        };
        out.push(Item {
            pts: shape_points(&s, &at),
            fill: "none",
            stroke: "#2e9d57",
            title: format!("region {}", r.name),
            dashed: true,
        });
    }
    // The cell at its start: a part that has not arrived is not in it.
    for o in doc.cell.objects.iter().filter(|o| !o.absent) {
        let at = pose_of(&o.pose);
        let pts = match &o.shape {
            Some(s) => shape_points(s, &at),
            None => {
                let s = ShapeView {
                    shape: "sphere",
                    half: None,
                    radius: Some(0.03),
                    half_length: None,
                    vertices: None,
                    triangles: None,
                    pose: PoseJ::of(&Pose::identity()),
                };
                shape_points(&s, &at)
            }
        };
        out.push(Item {
            pts,
            fill: object_colour(o.color.as_deref(), o.category, o.human),
            stroke: "#444444",
            title: o.name.clone(),
            dashed: false,
        });
    }
    if let Some(r) = &doc.cell.robot {
        let q = plan
            .and_then(|p| p.frames.q(0))
            .unwrap_or_else(|| r.home.clone());
        let poses = body_poses(r, &q);
        for (b, at) in r.bodies.iter().zip(&poses) {
            for s in &b.shapes {
                out.push(Item {
                    pts: shape_points(s, at),
                    fill: "#f0a33a",
                    stroke: "#7a4a10",
                    title: format!("{} {}", r.name, b.name),
                    dashed: false,
                });
            }
        }
        if let Some(flange) = poses.last() {
            for s in &r.tool {
                out.push(Item {
                    pts: shape_points(s, flange),
                    fill: "#5d6b78",
                    stroke: "#2b333b",
                    title: format!("{} tool", r.name),
                    dashed: false,
                });
            }
        }
    }
    out
}

/// The SVG document with a top view (x right, y up) and a side view (x right, z up) of
/// the cell, the robot at the plan's first frame, and the plan `plan` (index into
/// `doc.plans`) with its failure, if any.
pub fn svg(doc: &ViewDoc, plan: Option<usize>) -> String {
    let plan = plan.and_then(|i| doc.plans.get(i));
    let items = items(doc, plan);
    let failure_lines = plan
        .and_then(|p| p.failure.as_ref())
        .map(|f| {
            let mut v = vec![format!("error[{}]: {}", f.code, f.message)];
            v.extend(f.notes.iter().map(|n| format!("note: {n}")));
            v
        })
        .unwrap_or_default();
    let height = TOP + VIEW_H + 90.0 + 16.0 * failure_lines.len() as f64;
    let width = 2.0 * VIEW_W + 3.0 * MARGIN;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" font-family=\"sans-serif\" font-size=\"11\">",
        f1(width),
        f1(height),
        f1(width),
        f1(height)
    );
    let _ = writeln!(
        s,
        "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
        f1(width),
        f1(height)
    );
    let title = match plan {
        Some(p) => format!("{} — task {}", doc.title, p.name),
        None => doc.title.clone(),
    };
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"18\" font-size=\"14\" font-weight=\"bold\">{}</text>",
        f1(MARGIN),
        esc(&title)
    );
    for (vi, view) in [View::Top, View::Side].into_iter().enumerate() {
        let x0 = MARGIN + vi as f64 * (VIEW_W + MARGIN);
        // Bounds of everything drawn in this view.
        let mut all: Vec<[f64; 2]> = items
            .iter()
            .flat_map(|it| it.pts.iter().map(|p| view.project(p)))
            .collect();
        if let Some(pl) = plan {
            for seg in &pl.segments {
                all.extend(
                    seg.points_m()
                        .map(|p| view.project(&Point3::new(p[0], p[1], p[2]))),
                );
            }
            if let Some(at) = pl.failure.as_ref().and_then(|f| f.at) {
                all.push(view.project(&Point3::new(at[0], at[1], at[2])));
            }
        }
        if all.is_empty() {
            all.push([0.0, 0.0]);
        }
        let min = [
            all.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
            all.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min),
        ];
        let max = [
            all.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
            all.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max),
        ];
        let span = [(max[0] - min[0]).max(0.05), (max[1] - min[1]).max(0.05)];
        let scale = ((VIEW_W - 20.0) / span[0]).min((VIEW_H - 20.0) / span[1]);
        let fr = Frame2 {
            x0: x0 + 10.0 + ((VIEW_W - 20.0) - span[0] * scale) / 2.0,
            y0: TOP - 10.0 - ((VIEW_H - 20.0) - span[1] * scale) / 2.0,
            min,
            scale,
        };
        let (name, axes) = match view {
            View::Top => ("top", "x →, y ↑"),
            View::Side => ("side", "x →, z ↑"),
        };
        let _ = writeln!(s, "<g id=\"{name}\">");
        let _ = writeln!(
            s,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#f7f8fa\" stroke=\"#cccccc\"/>",
            f1(x0),
            f1(TOP),
            f1(VIEW_W),
            f1(VIEW_H)
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\">{name} view ({axes}; 1 px = {} mm)</text>",
            f1(x0 + 4.0),
            f1(TOP - 4.0),
            f1(1000.0 / scale)
        );
        for it in &items {
            let h = hull(it.pts.iter().map(|p| view.project(p)).collect());
            if h.is_empty() {
                continue;
            }
            let pts = points_attr(h.iter().map(|p| fr.pxf(*p)).collect(), true);
            let _ = writeln!(
                s,
                "<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"{}\" stroke=\"{}\" stroke-width=\"1\"{}><title>{}</title></polygon>",
                pts,
                it.fill,
                if it.fill == "none" { "0" } else { "0.85" },
                it.stroke,
                if it.dashed { " stroke-dasharray=\"4 3\"" } else { "" },
                esc(&it.title)
            );
        }
        // Slots: small crosses.
        for sl in doc.cell.slots.iter().filter(|s| s.drawn) {
            let Some(owner) = doc.cell.objects.get(sl.owner) else {
                continue;
            };
            let at = pose_of(&owner.pose) * pose_of(&sl.local);
            let c = view.project(&Point3::from(at.translation.vector));
            let (x, y) = fr.px(c);
            let (xf, yf): (f64, f64) = (x.parse().unwrap_or(0.0), y.parse().unwrap_or(0.0));
            let _ = writeln!(
                s,
                "<path d=\"M{} {}H{}M{} {}V{}\" stroke=\"#2e6fb7\" stroke-width=\"1\"><title>{}</title></path>",
                f1(xf - 3.0),
                y,
                f1(xf + 3.0),
                x,
                f1(yf - 3.0),
                f1(yf + 3.0),
                esc(&sl.id)
            );
        }
        if let Some(pl) = plan {
            for seg in &pl.segments {
                let pts = points_attr(
                    seg.points_m()
                        .map(|p| fr.pxf(view.project(&Point3::new(p[0], p[1], p[2]))))
                        .collect(),
                    false,
                );
                let _ = writeln!(
                    s,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"><title>step {}: {}</title></polyline>",
                    pts,
                    kind_colour(seg.kind),
                    seg.step + 1,
                    esc(&seg.motion)
                );
            }
            for m in &pl.markers {
                let (x, y) = fr.px(view.project(&Point3::new(m.at[0], m.at[1], m.at[2])));
                let (xf, yf): (f64, f64) = (x.parse().unwrap_or(0.0), y.parse().unwrap_or(0.0));
                let _ = writeln!(
                    s,
                    "<rect x=\"{}\" y=\"{}\" width=\"5.0\" height=\"5.0\" fill=\"{}\"><title>gripper {} (step {})</title></rect>",
                    f1(xf - 2.5),
                    f1(yf - 2.5),
                    if m.kind == "close" { "#d62b2b" } else { "#2b9d3a" },
                    m.kind,
                    m.step + 1
                );
            }
            if let Some(f) = &pl.failure {
                if let Some(at) = f.at {
                    let (x, y) = fr.px(view.project(&Point3::new(at[0], at[1], at[2])));
                    let (xf, yf): (f64, f64) = (x.parse().unwrap_or(0.0), y.parse().unwrap_or(0.0));
                    let _ = writeln!(
                        s,
                        "<g stroke=\"#e00000\" stroke-width=\"2\" fill=\"none\"><circle cx=\"{x}\" cy=\"{y}\" r=\"8.0\"/><path d=\"M{} {}L{} {}M{} {}L{} {}\"/><title>{}</title></g>",
                        f1(xf - 5.0),
                        f1(yf - 5.0),
                        f1(xf + 5.0),
                        f1(yf + 5.0),
                        f1(xf - 5.0),
                        f1(yf + 5.0),
                        f1(xf + 5.0),
                        f1(yf - 5.0),
                        esc(&format!("{}: {}", f.target, f.message))
                    );
                }
            }
        }
        let _ = writeln!(s, "</g>");
    }
    // Legend and the failure's text.
    let ly = TOP + VIEW_H + 20.0;
    let mut x = MARGIN;
    for (label, colour) in [
        ("joint move", kind_colour("joint")),
        ("linear move", kind_colour("linear")),
        ("guarded move", kind_colour("guarded")),
    ] {
        let _ = writeln!(
            s,
            "<path d=\"M{} {}h24\" stroke=\"{colour}\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\">{label}</text>",
            f1(x),
            f1(ly),
            f1(x + 28.0),
            f1(ly + 4.0)
        );
        x += 130.0;
    }
    for (label, colour) in [("gripper closes", "#d62b2b"), ("gripper opens", "#2b9d3a")] {
        let _ = writeln!(
            s,
            "<rect x=\"{}\" y=\"{}\" width=\"6.0\" height=\"6.0\" fill=\"{colour}\"/><text x=\"{}\" y=\"{}\">{label}</text>",
            f1(x),
            f1(ly - 3.0),
            f1(x + 10.0),
            f1(ly + 4.0)
        );
        x += 120.0;
    }
    let mut ty = ly + 24.0;
    if let Some(pl) = plan {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\">{} step{}, {} s planned{}</text>",
            f1(MARGIN),
            f1(ty),
            pl.steps.len(),
            if pl.steps.len() == 1 { "" } else { "s" },
            f1(pl.duration),
            if pl.verified {
                ""
            } else {
                " (not verified geometrically: the program has errors)"
            }
        );
        ty += 18.0;
    }
    for line in &failure_lines {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" fill=\"#c00000\">{}</text>",
            f1(MARGIN),
            f1(ty),
            esc(line)
        );
        ty += 16.0;
    }
    s.push_str("</svg>\n");
    s
}

/// The `points` attribute of rounded pixel points, without repeated points and without
/// points on the straight line between their neighbours (a linear move is its two ends;
/// `closed`: a polygon, whose first point is also a neighbour of its last).
fn points_attr(mut pts: Vec<[f64; 2]>, closed: bool) -> String {
    pts.dedup();
    if closed && pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    let straight = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        let (ux, uy) = (c[0] - a[0], c[1] - a[1]);
        let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
        let len = ux.hypot(uy);
        let along = (ux * vx + uy * vy) / len.max(1e-9);
        len > 0.0 && (ux * vy - uy * vx).abs() / len < 0.06 && along >= 0.0 && along <= len
    };
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        let next = match pts.get(i + 1) {
            Some(n) => Some(*n),
            None if closed => out.first().copied(),
            None => None,
        };
        if let (Some(prev), Some(next)) = (out.last().copied(), next) {
            if straight(prev, *p, next) {
                continue;
            }
        }
        out.push(*p);
    }
    out.iter()
        .map(|p| format!("{},{}", f1(p[0]), f1(p[1])))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Escapes text for XML.
pub fn esc(t: &str) -> String {
    let mut o = String::with_capacity(t.len());
    for c in t.chars() {
        match c {
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '&' => o.push_str("&amp;"),
            '"' => o.push_str("&quot;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => {}
            c => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::doc::{robot_view, RobotSetup};
    use robotc_geometry::{pose, RobotModel};

    /// The chain the document carries gives the same body poses as the model's own forward
    /// kinematics (the page's JavaScript composes it the same way).
    #[test]
    fn document_chain_matches_the_model_forward_kinematics() {
        for name in robotc_geometry::shipped_robot_names() {
            let model = RobotModel::shipped(name).unwrap();
            let base = pose::from_xyz_rpy([0.1, -0.2, 0.3], [0.0, 0.0, 0.5]);
            let setup = RobotSetup {
                tool: None,
                base,
                tcp: pose::from_xyz_rpy([0.0, 0.0, 0.13], [0.0; 3]),
                name: "arm".into(),
                speed: None,
                accel: None,
                model,
            };
            let view = robot_view(&setup);
            let mut rng = robotc_geometry::rng::SplitMix64::new(7);
            for _ in 0..20 {
                let q = setup.model.random_joints(&mut rng);
                let ours = body_poses(&view, &q);
                let theirs = setup.model.body_poses(&q).unwrap();
                assert_eq!(ours.len(), theirs.len());
                for (a, b) in ours.iter().zip(&theirs) {
                    let b = base * b;
                    let d = (a.translation.vector - b.translation.vector).norm();
                    assert!(d < 1e-5, "{name}: {d} m");
                    assert!(a.rotation.angle_to(&b.rotation) < 1e-5, "{name}");
                }
            }
        }
    }

    #[test]
    fn hull_of_a_square_with_inner_points() {
        let h = hull(vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [0.2, 0.7],
        ]);
        assert_eq!(h, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert!(hull(vec![[f64::NAN, 0.0]]).is_empty());
    }

    #[test]
    fn points_drop_repeats_and_straight_runs() {
        let line = points_attr(
            vec![[0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [2.0, 3.0]],
            false,
        );
        assert_eq!(line, "0.0,0.0 2.0,2.0 2.0,3.0");
        // A back-and-forth move keeps its turning point.
        assert_eq!(
            points_attr(vec![[0.0, 0.0], [5.0, 0.0], [0.0, 0.0]], false),
            "0.0,0.0 5.0,0.0 0.0,0.0"
        );
        assert_eq!(f1(-0.04), "0.0");
        assert_eq!(f1(f64::NAN), "0.0");
    }
}
