//! Physical validity of a world state: the declared cell and the world after every step.
//!
//! Gravity is the cell's −z. Every object with a size (humans aside) is a solid of its true
//! shape (`scene::shape_of`, the one place an object's shape comes from). A state is valid
//! when:
//! - **support**: every object that is not `fixed`, nor fastened to something, rests with a
//!   face on the top face of what is below it, or on the cell floor (z = 0), within the
//!   cell's tolerance: not hovering above it, not sunk into it, not on an edge or a corner;
//! - **stability**: the centre of mass of each such object, and of everything it carries
//!   (a stack as a whole), lies inside the hull of its contact with its supports;
//! - **no interpenetration**: no two objects overlap deeper than the tolerance (objects
//!   fastened to each other, a screw in its nut, may);
//! - **regions**: an object in a goal region has its whole footprint inside the region's box.
//!
//! A fresh check sweeps the objects' bounding boxes (sorted along x) for the pairs, so a
//! state costs O(n log n + touching pairs). A check kept from the last state ([`Bodies`],
//! what the verifier and the simulator use from step to step) recomputes only what depends
//! on the objects whose pose or location changed (their neighbours, what carries them),
//! with the same violations in the same order; its own bookkeeping is a few linear scans.

use crate::poses::{self as scene, Scene};
use nalgebra::{Point3, Vector3};
use robotc_diagnostics::{registry as codes, Code, Diagnostic, SourceMap, Span};
use robotc_geometry::pose::Pose;
use robotc_geometry::{penetration_depth, Primitive};
use robotc_sema::model::{Category, Parent, Pred, Program, Term};
use robotc_sema::world::{FactEntry, Loc, World};
use std::collections::BTreeMap;

/// What an object rests on.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Support {
    Floor,
    Object(usize),
}

/// One way a world state cannot exist. Lengths in metres.
#[derive(Clone, Debug, PartialEq)]
pub enum Violation {
    /// The object's bottom is `gap` above the top face below it (or the floor).
    Hovering {
        object: usize,
        above: Support,
        gap: f64,
    },
    /// The object's bottom is `depth` below the top face of what it stands in.
    Sunk {
        object: usize,
        into: Support,
        depth: f64,
    },
    /// The object does not rest on a face (tilted onto an edge, lying on its round side).
    NotOnFace { object: usize, tilt: f64 },
    /// Its own centre of mass is `by` outside its contact with its supports.
    OverEdge {
        object: usize,
        supports: Vec<Support>,
        by: f64,
    },
    /// It stands, but with what it carries the centre of mass is `by` outside.
    UnstableStack {
        base: usize,
        load: Vec<usize>,
        by: f64,
    },
    /// Two objects overlap by `depth` (both in `slot` when they share one).
    Overlap {
        a: usize,
        b: usize,
        depth: f64,
        slot: Option<usize>,
    },
    /// It rests on `on`, not on `declared`, what the symbolic world says carries it (a
    /// block declared on the table that stands on a tray): `clear` and `on` would be
    /// wrong about both.
    RestsElsewhere {
        object: usize,
        declared: usize,
        on: Support,
    },
    /// Its footprint reaches `by` beyond the region's box.
    OutsideRegion {
        object: usize,
        region: usize,
        by: f64,
    },
}

/// What the checker needs besides the program: each object's pose in the cell (its frame:
/// the centre of its bottom face), where the symbolic world says it is, and its relations.
pub struct State<'a> {
    pub poses: &'a [Pose],
    pub loc: &'a [Loc],
    pub facts: &'a [FactEntry],
}

impl State<'_> {
    fn present(&self, p: &Program, o: usize) -> bool {
        !p.objects[o].human
            && !matches!(
                self.loc.get(o),
                Some(Loc::Held | Loc::Handed(_) | Loc::Absent)
            )
    }
}

/// The objects fastened to each other, as object pairs (a slot stands for its owner).
pub fn fastenings(p: &Program, facts: &[FactEntry]) -> Vec<(usize, usize)> {
    let obj = |t: &Term| match t {
        Term::Object(o) => Some(*o),
        Term::Slot(s) => p.slots.get(*s).map(|s| s.owner),
        _ => None,
    };
    facts
        .iter()
        .filter_map(|f| match &f.pred {
            Pred::Fastened(a, b) => Some((obj(a)?, obj(b)?)),
            _ => None,
        })
        .collect()
}

/// A solid in the cell.
struct Body {
    object: usize,
    prim: Primitive,
    /// The shape's centre in the cell.
    centre: Pose,
    lo: [f64; 3],
    hi: [f64; 3],
    /// Its bottom and top faces in the cell's xy, as convex counter-clockwise pieces: one
    /// for a convex solid, the face's triangles for an exact mesh (an L's top is an L);
    /// none when it has no face there.
    bottom: Face,
    top: Face,
    weight: f64,
}

/// How far the shape reaches along the unit direction `d` from the origin of the frame
/// `centre` is given in: the maximum of `d·x` over the solid.
fn reach(prim: &Primitive, centre: &Pose, d: &Vector3<f64>) -> f64 {
    let c = centre.translation.vector.dot(d);
    let local = centre.rotation.inverse() * d;
    match *prim {
        Primitive::Box { half_extents: h } => {
            c + (h[0] * local.x).abs() + (h[1] * local.y).abs() + (h[2] * local.z).abs()
        }
        Primitive::Cylinder {
            radius,
            half_length,
        } => {
            let along = local.z.abs();
            c + half_length * along + radius * (1.0 - along * along).max(0.0).sqrt()
        }
        Primitive::Capsule {
            radius,
            half_length,
        } => c + half_length * local.z.abs() + radius,
        Primitive::Sphere { radius } => c + radius,
        Primitive::Mesh(ref m) => c + m.0.support(&local),
    }
}

/// Points on the solid's boundary that can form a face: a box's corners, the rims of a
/// cylinder's end discs (48 points each, inscribed, so a face is never larger than it is).
fn face_points(prim: &Primitive, centre: &Pose) -> Vec<Point3<f64>> {
    match *prim {
        Primitive::Box { half_extents: h } => {
            let mut v = Vec::with_capacity(8);
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        v.push(centre * Point3::new(sx * h[0], sy * h[1], sz * h[2]));
                    }
                }
            }
            v
        }
        Primitive::Cylinder {
            radius,
            half_length,
        } => {
            const N: usize = 48;
            let mut v = Vec::with_capacity(2 * N);
            for end in [-half_length, half_length] {
                for i in 0..N {
                    let t = i as f64 * std::f64::consts::TAU / N as f64;
                    v.push(centre * Point3::new(radius * libm::cos(t), radius * libm::sin(t), end));
                }
            }
            v
        }
        // Round solids touch a plane at a point: no face.
        Primitive::Capsule { .. } | Primitive::Sphere { .. } => Vec::new(),
        // A mesh's points (its hull's, or all of an exact one's): a face is the convex hull
        // of those at its height, as for a box's corners.
        Primitive::Mesh(ref m) => m.0.points.iter().map(|q| centre * q).collect(),
    }
}

/// A face as convex counter-clockwise pieces that do not overlap.
type Face = Vec<Vec<[f64; 2]>>;

/// The area two faces share and the convex hull of what they share (the support polygon of
/// a contact).
fn shared(a: &Face, b: &Face) -> (f64, Vec<[f64; 2]>) {
    let mut total = 0.0;
    let mut points = Vec::new();
    for pa in a {
        for pb in b {
            let c = clip(pa, pb);
            let s = area(&c);
            if s > 0.0 {
                total += s;
                points.extend(c);
            }
        }
    }
    (total, convex_hull(points))
}

/// An exact mesh's face at a height: its triangles with every corner within `tol` of it
/// (`keep`), in the cell's xy, counter-clockwise.
fn mesh_face(
    m: &robotc_geometry::mesh::MeshSolid,
    centre: &Pose,
    keep: &dyn Fn(f64) -> bool,
) -> Face {
    m.triangles
        .iter()
        .filter_map(|t| {
            let q = t.map(|i| centre * m.points[i as usize]);
            if !q.iter().all(|v| keep(v.z)) {
                return None;
            }
            let mut tri = vec![[q[0].x, q[0].y], [q[1].x, q[1].y], [q[2].x, q[2].y]];
            if cross(tri[0], tri[1], tri[2]) < 0.0 {
                tri.swap(1, 2);
            }
            (area(&tri) > 0.0).then_some(tri)
        })
        .collect()
}

fn body(p: &Program, o: usize, at: &Pose, tol: f64) -> Option<Body> {
    let obj = &p.objects[o];
    let (prim, local) = scene::shape_of(obj)?;
    let centre = at * local;
    let (lo, hi) = bounds(&prim, &centre);
    let exact = prim
        .mesh()
        .filter(|m| m.collision == robotc_geometry::mesh::MeshCollision::Exact);
    let points = if exact.is_some() {
        Vec::new()
    } else {
        face_points(&prim, &centre)
    };
    let face = |keep: &dyn Fn(f64) -> bool| {
        let pieces = match exact {
            Some(m) => mesh_face(m, &centre, keep),
            None => {
                let xy: Vec<[f64; 2]> = points
                    .iter()
                    .filter(|q| keep(q.z))
                    .map(|q| [q.x, q.y])
                    .collect();
                vec![convex_hull(xy)]
            }
        };
        let total: f64 = pieces.iter().map(|f| area(f)).sum();
        if total > 4.0 * tol * tol {
            pieces.into_iter().filter(|f| f.len() >= 3).collect()
        } else {
            Vec::new()
        }
    };
    let bottom = face(&|z| z <= lo[2] + tol);
    let top = face(&|z| z >= hi[2] - tol);
    let volume = match prim {
        Primitive::Box { half_extents: h } => 8.0 * h[0] * h[1] * h[2],
        Primitive::Cylinder {
            radius,
            half_length,
        } => std::f64::consts::PI * radius * radius * 2.0 * half_length,
        Primitive::Mesh(ref m) => m.0.volume,
        _ => 0.0,
    };
    // Mass when declared; otherwise the solid's volume at the density of water, so an
    // object without a mass still weighs on the stability of what carries it.
    let weight = if obj.mass() > 0.0 {
        obj.mass()
    } else {
        volume * 1000.0
    };
    Some(Body {
        object: o,
        prim,
        centre,
        lo,
        hi,
        bottom,
        top,
        weight,
    })
}

/// The solids of one program's objects and what the last check found about each, kept
/// between checks of states that differ in a few objects (the verifier's and the
/// simulator's steps). Use one per program.
///
/// Every kept result is recomputed when one of its inputs changed, and only then: an
/// object is *dirty* when its pose or its location differs from the last check's (a
/// change of the fastenings, the tolerance or the number of objects starts afresh, as
/// does the first check); its support is recomputed with that of every object whose
/// neighbours (grown boxes that meet) include a dirty one before or after, and of every
/// object that hovers (its search for what is below spans the cell); the loads and tips
/// of everything that carries a recomputed object, down to the floor; the overlaps of
/// every pair with a recomputed member; the regions every time. A fresh check is the same
/// code with every object dirty, so the kept and the fresh check agree by construction,
/// and `a_kept_check_reports_what_a_fresh_one_does` (tests/physics.rs) compares them on
/// random sequences of moves in random cells.
#[derive(Default)]
pub struct Bodies {
    objects: Vec<Kept>,
    /// What every kept result depends on besides the objects' own poses and locations.
    fastened: Vec<(usize, usize)>,
    tol_bits: u64,
    primed: bool,
    /// The violations of each pass, keyed by their place in the pass's order: support by
    /// object, stability by (height from the top down, object), overlaps by pair.
    support_out: BTreeMap<usize, Violation>,
    stability_out: BTreeMap<(u64, usize), Violation>,
    overlap_out: BTreeMap<(usize, usize), Violation>,
    out: Vec<Violation>,
}

/// One object's part of the last check.
#[derive(Default)]
struct Kept {
    /// The pose and location it was checked at (`None` before its first check).
    pose: Option<Pose>,
    loc: Option<Loc>,
    /// Whether it is in the check (present, humans aside).
    present: bool,
    /// Its solid at a pose (kept while it is away: put back where it was, it is the same).
    solid: Option<(Pose, Option<Body>)>,
    /// The objects in the check whose boxes, grown by the tolerance, meet its own; ascending.
    near: Vec<usize>,
    /// What it rests on and its contact with each; what it is sunk into; whether it hovers.
    rests: Vec<(Support, Vec<[f64; 2]>)>,
    sunk_into: Option<usize>,
    hovering: bool,
    /// The objects that rest on it; ascending.
    carried: Vec<usize>,
    /// Its load (weight, weighted centre in xy, the objects it carries) and whether it, or
    /// something it carries, tips; the key of its stability violation, if any.
    load: Load,
    tips: bool,
    stability_key: Option<(u64, usize)>,
    /// The other objects of its kept overlap violations.
    overlaps: Vec<usize>,
}

type Load = (f64, [f64; 2], Vec<usize>);

impl Kept {
    fn body(&self) -> Option<&Body> {
        if !self.present {
            return None;
        }
        self.solid.as_ref().and_then(|(_, b)| b.as_ref())
    }
}

/// Objects dirty at once up to which their new neighbours are found by a scan of every
/// box; more, by a sweep of the boxes sorted along x (the same pairs).
const SCAN_LIMIT: usize = 16;

/// Every violation of the state, in a stable order (by object, then by kind).
pub fn check(p: &Program, s: &State) -> Vec<Violation> {
    check_kept(p, s, &mut Bodies::default())
}

/// Whether two solids' boxes, grown by `tol`, meet.
fn boxes_meet(a: &Body, b: &Body, tol: f64) -> bool {
    (0..3).all(|k| b.lo[k] <= a.hi[k] + tol && a.lo[k] <= b.hi[k] + tol)
}

/// The place in the stability pass's order (the highest bottom first, then by object).
fn height_key(b: &Body) -> (u64, usize) {
    // `total_cmp`'s order as unsigned bits, reversed: the top down.
    let bits = b.lo[2].to_bits();
    let ordered = if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    };
    (!ordered, b.object)
}

fn insert_sorted(v: &mut Vec<usize>, x: usize) {
    if let Err(k) = v.binary_search(&x) {
        v.insert(k, x);
    }
}

fn remove_sorted(v: &mut Vec<usize>, x: usize) {
    if let Ok(k) = v.binary_search(&x) {
        v.remove(k);
    }
}

/// [`check`], with the objects' solids and the last check's results from (and into) a
/// cache kept by the caller: the same violations in the same order (see [`Bodies`]).
pub fn check_kept(p: &Program, s: &State, kept: &mut Bodies) -> Vec<Violation> {
    let tol = p.tolerance();
    let n = p.objects.len().min(s.poses.len());
    let fastened = fastenings(p, s.facts);
    let fresh = !kept.primed
        || kept.fastened != fastened
        || kept.tol_bits != tol.to_bits()
        || kept.objects.len() != n;
    if fresh {
        // The solids depend on the poses and the tolerance alone.
        let mut solids: Vec<_> = std::mem::take(&mut kept.objects)
            .into_iter()
            .map(|k| k.solid)
            .collect();
        if kept.tol_bits != tol.to_bits() {
            solids.clear();
        }
        solids.resize_with(n, || None);
        *kept = Bodies {
            objects: solids
                .into_iter()
                .take(n)
                .map(|solid| Kept {
                    solid,
                    ..Kept::default()
                })
                .collect(),
            fastened: fastened.clone(),
            tol_bits: tol.to_bits(),
            primed: true,
            ..Bodies::default()
        };
    }
    let dirty: Vec<usize> = (0..n)
        .filter(|&o| {
            let k = &kept.objects[o];
            k.pose != Some(s.poses[o]) || k.loc != s.loc.get(o).copied()
        })
        .collect();
    if dirty.is_empty() {
        return kept.out.clone();
    }
    let mut is_dirty = vec![false; n];
    // The objects whose support is computed again.
    let mut again = vec![false; n];
    for &d in &dirty {
        is_dirty[d] = true;
        again[d] = true;
        for x in std::mem::take(&mut kept.objects[d].near) {
            remove_sorted(&mut kept.objects[x].near, d);
            again[x] = true;
        }
        let present = s.present(p, d);
        let k = &mut kept.objects[d];
        k.pose = Some(s.poses[d]);
        k.loc = s.loc.get(d).copied();
        k.present = present;
        if present && !matches!(&k.solid, Some((at, _)) if *at == s.poses[d]) {
            k.solid = Some((s.poses[d], body(p, d, &s.poses[d], tol)));
        }
    }
    // The dirty bodies' neighbours now.
    let with_body: Vec<usize> = (0..n)
        .filter(|&o| kept.objects[o].body().is_some())
        .collect();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    if dirty.len() <= SCAN_LIMIT {
        for &d in &dirty {
            let Some(a) = kept.objects[d].body() else {
                continue;
            };
            for &x in &with_body {
                if x != d && (!is_dirty[x] || x > d) {
                    let b = kept.objects[x].body().expect("listed with a body");
                    if boxes_meet(a, b, tol) {
                        pairs.push((d, x));
                    }
                }
            }
        }
    } else {
        let lo_x = |o: usize| kept.objects[o].body().map_or(0.0, |b| b.lo[0]);
        let mut order = with_body.clone();
        order.sort_by(|&a, &b| lo_x(a).total_cmp(&lo_x(b)));
        for (k, &i) in order.iter().enumerate() {
            let a = kept.objects[i].body().expect("listed with a body");
            for &j in &order[k + 1..] {
                let b = kept.objects[j].body().expect("listed with a body");
                if b.lo[0] > a.hi[0] + tol {
                    break;
                }
                if (is_dirty[i] || is_dirty[j]) && boxes_meet(a, b, tol) {
                    pairs.push((i, j));
                }
            }
        }
    }
    for &(a, b) in &pairs {
        kept.objects[a].near.push(b);
        kept.objects[b].near.push(a);
        again[a] = true;
        again[b] = true;
    }
    for (again, k) in again.iter_mut().zip(&kept.objects) {
        *again |= k.hovering;
    }
    let anchored = |o: usize| p.objects[o].fixed() || fastened_any(&fastened, o);
    // Support, and the objects whose load may have changed: the recomputed ones and what
    // they rested on before and rest on now.
    let again: Vec<usize> = (0..n).filter(|&o| again[o]).collect();
    let mut loaded = vec![false; n];
    let mut seeds: Vec<usize> = Vec::new();
    for &o in &again {
        kept.objects[o].near.sort_unstable();
        kept.objects[o].near.dedup();
    }
    for &o in &again {
        for (sup, _) in std::mem::take(&mut kept.objects[o].rests) {
            if let Support::Object(y) = sup {
                remove_sorted(&mut kept.objects[y].carried, o);
                seeds.push(y);
            }
        }
        seeds.push(o);
        kept.support_out.remove(&o);
        let (violation, rests, sunk_into, hovering) = match kept.objects[o].body() {
            Some(b) if !anchored(o) => support_of(p, s, kept, b, tol, &anchored),
            _ => (None, Vec::new(), None, false),
        };
        for (sup, _) in &rests {
            if let Support::Object(y) = sup {
                insert_sorted(&mut kept.objects[*y].carried, o);
                seeds.push(*y);
            }
        }
        let k = &mut kept.objects[o];
        k.rests = rests;
        k.sunk_into = sunk_into;
        k.hovering = hovering;
        if let Some(v) = violation {
            kept.support_out.insert(o, v);
        }
    }
    // Stability: everything that carries a seed, down to the floor, from the top down.
    while let Some(o) = seeds.pop() {
        if std::mem::replace(&mut loaded[o], true) {
            continue;
        }
        for (sup, _) in &kept.objects[o].rests {
            if let Support::Object(y) = sup {
                seeds.push(*y);
            }
        }
    }
    let mut by_height: Vec<((u64, usize), usize)> = Vec::new();
    for o in (0..n).filter(|&o| loaded[o]) {
        if let Some(key) = kept.objects[o].stability_key.take() {
            kept.stability_out.remove(&key);
        }
        match kept.objects[o].body() {
            Some(b) => by_height.push((height_key(b), o)),
            None => {
                let k = &mut kept.objects[o];
                k.load = (0.0, [0.0; 2], Vec::new());
                k.tips = false;
            }
        }
    }
    by_height.sort_unstable();
    for &(key, i) in &by_height {
        let (load, tips, violation) = stability_of(kept, i, key);
        let k = &mut kept.objects[i];
        k.load = load;
        k.tips = tips;
        if let Some(v) = violation {
            k.stability_key = Some(key);
            kept.stability_out.insert(key, v);
        }
    }
    // Interpenetration, on the true shapes: every pair with a recomputed member.
    for &x in &again {
        for y in std::mem::take(&mut kept.objects[x].overlaps) {
            kept.overlap_out.remove(&(x.min(y), x.max(y)));
            let partners = &mut kept.objects[y].overlaps;
            partners.retain(|&z| z != x);
        }
    }
    let mut recomputed = vec![false; n];
    for &x in &again {
        recomputed[x] = true;
        let Some(b) = kept.objects[x].body() else {
            continue;
        };
        let mut found = Vec::new();
        for &y in &kept.objects[x].near {
            if recomputed[y] {
                continue;
            }
            let c = kept.objects[y].body().expect("a neighbour has a body");
            let (first, second) = if x < y { (b, c) } else { (c, b) };
            if let Some(v) = overlap_of(s, kept, first, second, tol) {
                found.push((y, v));
            }
        }
        for (y, v) in found {
            kept.overlap_out.insert((x.min(y), x.max(y)), v);
            kept.objects[x].overlaps.push(y);
            kept.objects[y].overlaps.push(x);
        }
    }
    let mut out: Vec<Violation> = kept
        .support_out
        .values()
        .chain(kept.stability_out.values())
        .chain(kept.overlap_out.values())
        .cloned()
        .collect();
    // Regions hold the whole footprint (a region moves with its parent: every time).
    for &o in &with_body {
        if let Some(Loc::Region(r)) = s.loc.get(o) {
            let b = kept.objects[o].body().expect("listed with a body");
            let frame = region_frame(p, s.poses, *r);
            let by = outside_region(p, *r, &frame, &b.prim, &b.centre);
            if by > tol {
                out.push(Violation::OutsideRegion {
                    object: o,
                    region: *r,
                    by,
                });
            }
        }
    }
    kept.out = out.clone();
    out
}

fn fastened_any(fastened: &[(usize, usize)], o: usize) -> bool {
    fastened.iter().any(|&(a, b)| a == o || b == o)
}

/// A body's violation of support, if any, what it rests on (its contact with each), what
/// it is sunk into, and whether it hovers.
type SupportFound = (
    Option<Violation>,
    Vec<(Support, Vec<[f64; 2]>)>,
    Option<usize>,
    bool,
);

/// What body `b` rests on: its violation of support, if any, what it rests on (its
/// contact with each), what it is sunk into, and whether it hovers.
fn support_of(
    p: &Program,
    s: &State,
    kept: &Bodies,
    b: &Body,
    tol: f64,
    anchored: &dyn Fn(usize) -> bool,
) -> SupportFound {
    let mut rests: Vec<(Support, Vec<[f64; 2]>)> = Vec::new();
    if b.bottom.is_empty() {
        let up = b.centre.rotation * Vector3::z();
        let v = Violation::NotOnFace {
            object: b.object,
            tilt: libm::acos(up.z.clamp(-1.0, 1.0)),
        };
        return (Some(v), rests, None, false);
    }
    let near = || {
        kept.objects[b.object]
            .near
            .iter()
            .map(|&j| kept.objects[j].body().expect("a neighbour has a body"))
    };
    let zb = b.lo[2];
    let under = |c: &Body| {
        let face = if !c.top.is_empty() { &c.top } else { &c.bottom };
        shared(&b.bottom, face).0 > 4.0 * tol * tol
    };
    // Sunk: its bottom inside something under it (below that thing's top face), or
    // below the floor.
    // What the symbolic world says it stands on or in.
    let declared = match s.loc.get(b.object) {
        Some(Loc::On(x)) => Some(*x),
        Some(Loc::Slot(sl)) => p.slots.get(*sl).map(|sl| sl.owner),
        Some(Loc::Region(r)) => match p.regions[*r].parent {
            Parent::Object(x) => Some(x),
            Parent::Slot(sl) => p.slots.get(sl).map(|sl| sl.owner),
            Parent::World => None,
        },
        _ => None,
    };
    let sunk = near()
        .filter(|c| {
            c.hi[2] > zb + tol
                && (c.lo[2] < zb - tol || (declared == Some(c.object) && c.lo[2] <= zb + tol))
                && under(c)
        })
        .max_by(|x, y| x.hi[2].total_cmp(&y.hi[2]));
    if let Some(c) = sunk {
        let v = Violation::Sunk {
            object: b.object,
            into: Support::Object(c.object),
            depth: c.hi[2] - zb,
        };
        return (Some(v), rests, Some(c.object), false);
    }
    if zb < -tol {
        let v = Violation::Sunk {
            object: b.object,
            into: Support::Floor,
            depth: -zb,
        };
        return (Some(v), rests, None, false);
    }
    if zb.abs() <= tol {
        let all: Vec<[f64; 2]> = b.bottom.iter().flatten().copied().collect();
        rests.push((Support::Floor, convex_hull(all)));
    }
    for c in near() {
        if (c.hi[2] - zb).abs() <= tol && !c.top.is_empty() {
            let (touching, contact) = shared(&b.bottom, &c.top);
            if touching > 4.0 * tol * tol {
                rests.push((Support::Object(c.object), contact));
            }
        }
    }
    if !rests.is_empty() {
        // Something the robot can move must not carry what the symbolic world puts
        // elsewhere: `clear` would hold on it, and picking it would lift or topple
        // the object. (Resting on furniture other than the declared parent, such as
        // a slot beside a fixture on its bench, misleads no check.)
        let movable = |o: usize| {
            matches!(p.objects[o].category, Category::Part | Category::Tool) && !anchored(o)
        };
        let mut v = None;
        if let Some(x) = declared {
            let carrier = rests.iter().find_map(|(s, _)| match s {
                Support::Object(c) if *c != x && movable(*c) => Some(*c),
                _ => None,
            });
            // A bridge over its declared parent and another part is a stack the
            // language can write (on one of them); only resting on neither is said.
            let on_declared = rests.iter().any(|(s, _)| *s == Support::Object(x));
            if let (Some(c), false) = (carrier, on_declared) {
                v = Some(Violation::RestsElsewhere {
                    object: b.object,
                    declared: x,
                    on: Support::Object(c),
                });
            }
        }
        return (v, rests, None, false);
    }
    // Nothing to rest on: hovering above the highest thing below (the floor at least).
    let below = kept
        .objects
        .iter()
        .filter_map(Kept::body)
        .filter(|c| c.object != b.object && c.hi[2] < zb - tol && under(c))
        .max_by(|x, y| x.hi[2].total_cmp(&y.hi[2]));
    let v = match below {
        Some(c) => Violation::Hovering {
            object: b.object,
            above: Support::Object(c.object),
            gap: zb - c.hi[2],
        },
        None => Violation::Hovering {
            object: b.object,
            above: Support::Floor,
            gap: zb,
        },
    };
    (Some(v), rests, None, true)
}

/// Body `i`'s load, whether it tips, and its violation of stability, in the pass from the
/// top down at `key`: what it carries contributes its load when it comes earlier in the
/// pass (higher), its own weight alone otherwise (bodies of no height), as when every
/// load is computed in one pass.
fn stability_of(kept: &Bodies, i: usize, key: (u64, usize)) -> (Load, bool, Option<Violation>) {
    let b = kept.objects[i].body().expect("in the pass with a body");
    let own = |b: &Body| -> Load {
        let c = b.centre.translation.vector;
        (b.weight, [c.x * b.weight, c.y * b.weight], Vec::new())
    };
    let earlier = |k: usize| kept.objects[k].body().is_some_and(|c| height_key(c) < key);
    let mut total = own(b);
    for &k in &kept.objects[i].carried {
        let c = kept.objects[k].body().expect("what rests has a body");
        let initial;
        let (kw, km, members) = if earlier(k) {
            let l = &kept.objects[k].load;
            (l.0, l.1, &l.2)
        } else {
            initial = own(c);
            (initial.0, initial.1, &initial.2)
        };
        let rests_k = &kept.objects[k].rests;
        let supports = rests_k.len();
        if supports == 1 {
            total.0 += kw;
            total.1[0] += km[0];
            total.1[1] += km[1];
        } else {
            let at = rests_k
                .iter()
                .find(|(s, _)| *s == Support::Object(i))
                .map(|(_, c)| centroid(c))
                .unwrap_or([
                    km[0] / kw.max(f64::MIN_POSITIVE),
                    km[1] / kw.max(f64::MIN_POSITIVE),
                ]);
            let share = kw / supports as f64;
            total.0 += share;
            total.1[0] += share * at[0];
            total.1[1] += share * at[1];
        }
        for m in members.iter().copied().chain([k]) {
            if !total.2.contains(&m) {
                total.2.push(m);
            }
        }
    }
    // From the top down, so a stack is blamed where it first tips: an object that tips
    // over itself, or carries one that does, is not reported again as a tipping stack.
    let rests = &kept.objects[i].rests;
    if rests.is_empty() {
        return (total, false, None);
    }
    let points: Vec<[f64; 2]> = rests.iter().flat_map(|(_, c)| c.iter().copied()).collect();
    let hull = convex_hull(points);
    let centre = b.centre.translation.vector;
    let d = inside_by(&hull, [centre.x, centre.y]);
    if d <= 1e-9 {
        let v = Violation::OverEdge {
            object: i,
            supports: rests.iter().map(|(s, _)| *s).collect(),
            by: -d,
        };
        return (total, true, Some(v));
    }
    let above_tips = total.2.iter().any(|&o| earlier(o) && kept.objects[o].tips);
    if above_tips {
        return (total, true, None);
    }
    let (w, m) = (total.0, total.1);
    if !total.2.is_empty() && w > 0.0 {
        let d = inside_by(&hull, [m[0] / w, m[1] / w]);
        if d <= 1e-9 {
            let mut load = total.2.clone();
            load.sort_unstable();
            let v = Violation::UnstableStack {
                base: i,
                load,
                by: -d,
            };
            return (total, true, Some(v));
        }
    }
    (total, false, None)
}

/// The overlap of two neighbours (`b` declared first), unless they are fastened or one is
/// sunk into the other.
fn overlap_of(s: &State, kept: &Bodies, b: &Body, c: &Body, tol: f64) -> Option<Violation> {
    // The later declared one first: it is the one placed into the other.
    let (x, y) = (b.object.max(c.object), b.object.min(c.object));
    let fastened = &kept.fastened;
    if fastened.contains(&(x, y)) || fastened.contains(&(y, x)) {
        return None;
    }
    let sunk = |a: usize, into: usize| kept.objects[a].sunk_into == Some(into);
    if sunk(x, y) || sunk(y, x) {
        return None;
    }
    let depth = penetration_depth(&b.prim, &b.centre, &c.prim, &c.centre);
    if depth <= tol {
        return None;
    }
    let slot = match (s.loc.get(x), s.loc.get(y)) {
        (Some(Loc::Slot(a)), Some(Loc::Slot(b))) if a == b => Some(*a),
        _ => None,
    };
    Some(Violation::Overlap {
        a: x,
        b: y,
        depth,
        slot,
    })
}

/// A goal region's centre frame in the cell, its parent posed as in `poses`.
pub fn region_frame(p: &Program, poses: &[Pose], r: usize) -> Pose {
    let region = &p.regions[r];
    let pose_of = |o: usize| poses.get(o).copied().unwrap_or_else(Pose::identity);
    let parent = match region.parent {
        Parent::World => Pose::identity(),
        Parent::Object(x) => pose_of(x),
        Parent::Slot(s) => pose_of(p.slots[s].owner) * scene::slot_in_owner(p, s),
    };
    parent * scene::region_in_parent(region)
}

/// How far (metres) the footprint of a solid reaches beyond region `r`'s box, in the
/// region's x and y; 0 or less when it is inside.
pub fn outside_region(p: &Program, r: usize, frame: &Pose, prim: &Primitive, centre: &Pose) -> f64 {
    let ext = p.regions[r].extent;
    let local = frame.inverse() * centre;
    let mut by = f64::NEG_INFINITY;
    for (axis, half) in [(Vector3::x(), ext[0] / 2.0), (Vector3::y(), ext[1] / 2.0)] {
        by = by.max(reach(prim, &local, &axis) - half);
        by = by.max(reach(prim, &local, &-axis) - half);
    }
    by
}

/// How far a solid of object `o` at `at` reaches beyond region `r`'s box (see
/// [`outside_region`]); `None` for an object without a shape.
pub fn footprint_outside_region(
    p: &Program,
    poses: &[Pose],
    r: usize,
    o: usize,
    at: &Pose,
) -> Option<f64> {
    let (prim, local) = scene::shape_of(&p.objects[o])?;
    Some(outside_region(
        p,
        r,
        &region_frame(p, poses, r),
        &prim,
        &(at * local),
    ))
}

/// The deepest overlap (object, depth) of object `o` posed at `at` with the objects
/// present in the state, deeper than the tolerance; objects fastened to `o` aside.
pub fn overlap_at(p: &Program, s: &State, o: usize, at: &Pose) -> Option<(usize, f64)> {
    let tol = p.tolerance();
    let b = solid(p, o, at)?;
    let fastened = fastenings(p, s.facts);
    (0..p.objects.len().min(s.poses.len()))
        .filter(|&x| x != o && s.present(p, x))
        .filter(|&x| !fastened.contains(&(o, x)) && !fastened.contains(&(x, o)))
        .filter_map(|x| {
            let c = solid(p, x, &s.poses[x])?;
            let apart = (0..3).any(|a| c.2[a] > b.3[a] + tol || b.2[a] > c.3[a] + tol);
            if apart {
                return None;
            }
            let d = penetration_depth(&b.0, &b.1, &c.0, &c.1);
            (d > tol).then_some((x, d))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// An object's shape, its centre in the cell and its bounding box (no faces: the overlap
/// query of a region sample needs no more).
fn solid(p: &Program, o: usize, at: &Pose) -> Option<(Primitive, Pose, [f64; 3], [f64; 3])> {
    let (prim, local) = scene::shape_of(&p.objects[o])?;
    let centre = at * local;
    let (lo, hi) = bounds(&prim, &centre);
    Some((prim, centre, lo, hi))
}

/// The bounding box of a solid in the cell.
fn bounds(prim: &Primitive, centre: &Pose) -> ([f64; 3], [f64; 3]) {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for (i, axis) in [Vector3::x(), Vector3::y(), Vector3::z()]
        .iter()
        .enumerate()
    {
        hi[i] = reach(prim, centre, axis);
        lo[i] = -reach(prim, centre, &-axis);
    }
    (lo, hi)
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Andrew's monotone chain: the convex hull, counter-clockwise, without collinear points.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 1e-15
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

fn area(poly: &[[f64; 2]]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut a = 0.0;
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        a += p[0] * q[1] - q[0] * p[1];
    }
    a.abs() / 2.0
}

fn centroid(poly: &[[f64; 2]]) -> [f64; 2] {
    if poly.is_empty() {
        return [0.0, 0.0];
    }
    let n = poly.len() as f64;
    let s = poly
        .iter()
        .fold([0.0, 0.0], |acc, p| [acc[0] + p[0], acc[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

/// Sutherland–Hodgman: the part of convex `subject` inside convex counter-clockwise `clip`.
fn clip(subject: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = subject.to_vec();
    for i in 0..clip.len() {
        if out.is_empty() {
            break;
        }
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        let input = std::mem::take(&mut out);
        for k in 0..input.len() {
            let (p, q) = (input[k], input[(k + 1) % input.len()]);
            let (dp, dq) = (cross(a, b, p), cross(a, b, q));
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let t = dp / (dp - dq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
    }
    out
}

/// How far `q` lies inside the convex counter-clockwise polygon (negative: outside by).
fn inside_by(poly: &[[f64; 2]], q: [f64; 2]) -> f64 {
    if poly.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let mut d = f64::INFINITY;
    let mut outside: f64 = 0.0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let len = libm::hypot(b[0] - a[0], b[1] - a[1]);
        if len == 0.0 {
            continue;
        }
        let s = cross(a, b, q) / len;
        d = d.min(s);
        if s < 0.0 {
            // Distance to the segment, for the amount outside.
            let t = (((q[0] - a[0]) * (b[0] - a[0]) + (q[1] - a[1]) * (b[1] - a[1])) / (len * len))
                .clamp(0.0, 1.0);
            let e = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let dist = libm::hypot(q[0] - e[0], q[1] - e[1]);
            outside = if outside == 0.0 {
                dist
            } else {
                outside.min(dist)
            };
        }
    }
    if d < 0.0 {
        -outside
    } else {
        d
    }
}

/// The state of the declared cell: poses composed from the declared frames.
pub fn declared_state_poses(p: &Program, w: &World) -> Vec<Pose> {
    let mut s = Scene::new(p);
    s.reset(p, w);
    s.poses()
}

fn mm(v: f64) -> String {
    format!("{:.1} mm", v * 1000.0)
}

/// "12.0 mm outside", or "on the edge of" when it is less than 0.05 mm outside.
fn outside(by: f64) -> String {
    if by < 0.000_05 {
        "on the edge of".to_string()
    } else {
        format!("{} outside", mm(by))
    }
}

fn support_name(p: &Program, s: &Support) -> String {
    match s {
        Support::Floor => "the cell floor (z = 0)".to_string(),
        Support::Object(o) => format!("`{}`", p.objects[*o].name),
    }
}

impl Violation {
    /// The objects the violation is about (the first is the one to blame).
    pub fn objects(&self) -> Vec<usize> {
        match self {
            Violation::Hovering {
                object, above: s, ..
            }
            | Violation::Sunk {
                object, into: s, ..
            } => match s {
                Support::Object(x) => vec![*object, *x],
                Support::Floor => vec![*object],
            },
            Violation::NotOnFace { object, .. } | Violation::OutsideRegion { object, .. } => {
                vec![*object]
            }
            Violation::RestsElsewhere {
                object,
                declared,
                on,
            } => match on {
                Support::Object(x) => vec![*object, *x, *declared],
                Support::Floor => vec![*object, *declared],
            },
            Violation::OverEdge {
                object, supports, ..
            } => {
                let mut v = vec![*object];
                v.extend(supports.iter().filter_map(|s| match s {
                    Support::Object(x) => Some(*x),
                    Support::Floor => None,
                }));
                v
            }
            Violation::UnstableStack { base, load, .. } => {
                let mut v = vec![*base];
                v.extend(load);
                v
            }
            Violation::Overlap { a, b, .. } => vec![*a, *b],
        }
    }

    /// The same violation, whatever its measured amount: states are compared by it.
    pub fn key(&self) -> (Code, Vec<usize>) {
        (self.code(), self.objects())
    }

    pub fn code(&self) -> Code {
        match self {
            Violation::Hovering { .. } => codes::HOVERING,
            Violation::Sunk { .. } => codes::SUNK,
            Violation::NotOnFace { .. } => codes::UNSUPPORTED,
            Violation::OverEdge { .. } => codes::OVER_EDGE,
            Violation::UnstableStack { .. } => codes::UNSTABLE_STACK,
            Violation::Overlap { .. } => codes::OVERLAP,
            Violation::OutsideRegion { .. } => codes::REGION_FOOTPRINT,
            Violation::RestsElsewhere { .. } => codes::RESTS_ELSEWHERE,
        }
    }

    /// The one-line reason, naming the objects and the amounts.
    pub fn message(&self, p: &Program) -> String {
        let n = |o: &usize| format!("`{}`", p.objects[*o].name);
        match self {
            Violation::Hovering { object, above, gap } => format!(
                "{} hovers {} above {}",
                n(object),
                mm(*gap),
                match above {
                    Support::Floor => "the cell floor (z = 0)".to_string(),
                    Support::Object(_) => format!("the top face of {}", support_name(p, above)),
                }
            ),
            Violation::Sunk {
                object,
                into,
                depth,
            } => format!(
                "{} is sunk {} into {}",
                n(object),
                mm(*depth),
                support_name(p, into)
            ),
            Violation::NotOnFace { object, tilt } => format!(
                "{} does not rest on a face (its axis is tilted {:.0}° from vertical): it \
                 stands on an edge, a corner or its round side",
                n(object),
                tilt.to_degrees()
            ),
            Violation::OverEdge {
                object,
                supports,
                by,
            } => format!(
                "{} would tip over: its centre of mass is {} what it rests on ({})",
                n(object),
                outside(*by),
                supports
                    .iter()
                    .map(|s| support_name(p, s))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Violation::UnstableStack { base, load, by } => format!(
                "the stack on {} would tip over: with {} its centre of mass is {} what {} \
                 rests on",
                n(base),
                load.iter().map(n).collect::<Vec<_>>().join(", "),
                outside(*by),
                n(base)
            ),
            Violation::Overlap { a, b, depth, slot } => match slot {
                Some(s) => format!(
                    "{} and {} are both in {}: they overlap by {}",
                    n(a),
                    n(b),
                    p.slot_path(*s),
                    mm(*depth)
                ),
                None => format!("{} and {} overlap by {}", n(a), n(b), mm(*depth)),
            },
            Violation::OutsideRegion { object, region, by } => format!(
                "{} reaches {} beyond region `{}`: a region holds the whole footprint of \
                 what is placed in it",
                n(object),
                mm(*by),
                p.regions[*region].name
            ),
            Violation::RestsElsewhere {
                object,
                declared,
                on,
            } => format!(
                "{} is placed on {}, but it rests on {}",
                n(object),
                n(declared),
                support_name(p, on)
            ),
        }
    }

    pub fn help(&self, p: &Program) -> String {
        match self {
            Violation::Hovering { object, .. } | Violation::Sunk { object, .. } => {
                let o = &p.objects[*object];
                let top = match o.parent {
                    Parent::Object(x) => format!(
                        " (the top face of `{}` is at z = {} in its frame)",
                        p.objects[x].name,
                        mm(p.objects[x].size()[2])
                    ),
                    _ => String::new(),
                };
                format!(
                    "put its bottom face on the top face of what carries it{top}, or declare \
                     it `fixed` if it is mounted"
                )
            }
            Violation::NotOnFace { .. } => {
                "turn it to stand on a face, or declare it `fixed` if it is held in place"
                    .to_string()
            }
            Violation::OverEdge { .. } | Violation::UnstableStack { .. } => {
                "move it (or the stack) so its centre of mass is over its support".to_string()
            }
            Violation::Overlap { .. } => "move one of them, or give each its own slot".to_string(),
            Violation::OutsideRegion { .. } => {
                "enlarge the region, or place a smaller object in it".to_string()
            }
            Violation::RestsElsewhere { on, .. } => match on {
                Support::Object(x) => format!(
                    "declare it `on {}` (its position then in that object's frame), so the \
                     checks know what carries it",
                    p.objects[*x].name
                ),
                Support::Floor => "declare it without a parent, standing on the floor".into(),
            },
        }
    }

    /// The diagnostic for the declared cell: at the declaration of the first object, with
    /// the others labelled.
    pub fn cell_diagnostic(&self, p: &Program) -> Diagnostic {
        let objects = self.objects();
        let span: Span = p.objects[objects[0]].span;
        let mut d = Diagnostic::error(self.code(), self.message(p), span)
            .with_primary_message("declared here")
            .with_help(self.help(p));
        for o in &objects[1..] {
            if *o != objects[0] {
                d = d.with_label(p.objects[*o].span, format!("`{}`", p.objects[*o].name));
            }
        }
        d
    }
}

/// The state of the declared cell (humans and what the world holds aside).
pub fn declared(p: &Program) -> (Vec<Pose>, World) {
    let w = World::initial(p);
    (declared_state_poses(p, &w), w)
}

/// Physical validity of the declared cell: one diagnostic per violation, at the
/// declaration of the object to blame.
pub fn check_cell(p: &Program, _map: &SourceMap) -> Vec<Diagnostic> {
    let (poses, w) = declared(p);
    let state = State {
        poses: &poses,
        loc: &w.loc,
        facts: &w.facts,
    };
    check(p, &state)
        .iter()
        .map(|v| v.cell_diagnostic(p))
        .collect()
}
