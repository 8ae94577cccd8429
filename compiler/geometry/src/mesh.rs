//! Triangle meshes from files — STL (ASCII and binary, with `stl_io`) and Wavefront OBJ
//! (with `tobj`) — and the collision solids made of them: a convex hull
//! ([`MeshCollision::Hull`], parry3d's `ConvexPolyhedron::from_convex_hull`, checked to
//! hold every vertex; the bounding box above [`HULL_DIRECT_POINTS`] vertices) or the closed
//! triangle mesh itself ([`MeshCollision::Exact`], a parry3d `TriMesh` with its inside).
//!
//! Reading costs time linear in the file and never panics: a file that is not what its
//! extension says, has no triangle, more than [`MAX_TRIANGLES`] (refused by the binary
//! STL's header, or as soon as an ASCII STL's or an OBJ's count passes the limit, before
//! the rest is stored), no volume, or — for `exact` — no closed surface is a
//! [`MeshError`] with its registered code (E0730–E0737).
//!
//! A loaded solid is kept in a process-wide cache by file, scale and collision mode and
//! reloaded when the file's length or modification time changes, so the checker (which
//! needs the mesh's bounding box for the object's size) and the collision world (which
//! needs the solid) read a file once.

use nalgebra::{Point3, Vector3};
use parry3d::shape::{SharedShape, TriMeshFlags};
use robotc_diagnostics::registry::{self as codes, Code};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// The most triangles a mesh may have.
pub const MAX_TRIANGLES: usize = 1_000_000;

/// How a mesh collides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MeshCollision {
    /// The convex hull of its points (the default: conservative, cheap, any mesh).
    #[default]
    Hull,
    /// The closed triangle mesh itself (a notch or an L-shape counts).
    Exact,
}

impl MeshCollision {
    /// The word of the language (`collision hull|exact`).
    pub fn word(self) -> &'static str {
        match self {
            MeshCollision::Hull => "hull",
            MeshCollision::Exact => "exact",
        }
    }
}

/// Triangles over shared vertices (metres, the file's own frame after scaling).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TriangleMesh {
    /// Distinct vertices.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles as indices into `vertices`, each with three distinct corners.
    pub triangles: Vec<[u32; 3]>,
}

/// Why a mesh cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshError {
    /// The registered code (E0730–E0737).
    pub code: Code,
    /// The file, as given.
    pub path: String,
    /// What is wrong, in a phrase.
    pub reason: String,
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "mesh `{}`: {}", self.path, self.reason)
    }
}

impl std::error::Error for MeshError {}

type Fault = (Code, String);

fn fault(code: Code, reason: impl Into<String>) -> Fault {
    (code, reason.into())
}

/// Reads a mesh file (`.stl` or `.obj`) and multiplies every coordinate by `scale`.
pub fn read(path: &Path, scale: [f64; 3]) -> Result<TriangleMesh, MeshError> {
    let fail = |(code, reason): Fault| MeshError {
        code,
        path: path.display().to_string(),
        reason,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let parse: fn(&[u8]) -> Result<TriangleMesh, Fault> = match ext.as_deref() {
        Some("stl") => parse_stl,
        Some("obj") => parse_obj,
        _ => {
            return Err(fail(fault(
                codes::MESH_FORMAT,
                "the file is neither `.stl` nor `.obj`",
            )))
        }
    };
    let bytes = std::fs::read(path).map_err(|e| {
        fail(fault(
            codes::MESH_UNREADABLE,
            format!("cannot read it: {e}"),
        ))
    })?;
    let mut mesh = parse(&bytes).map_err(fail)?;
    for v in &mut mesh.vertices {
        for (c, s) in v.coords.iter_mut().zip(scale) {
            *c *= s;
        }
    }
    Ok(mesh)
}

/// Parses STL, ASCII or binary. A binary file is recognised by its length (84 bytes and
/// 50 per triangle of its header's count), even when its header begins with `solid` as
/// many CAD exports' do; anything else beginning with `solid` is read as ASCII.
pub fn parse_stl(bytes: &[u8]) -> Result<TriangleMesh, Fault> {
    let binary_count = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    let is_binary = binary_count.is_some_and(|n| 84 + 50 * n as u128 == bytes.len() as u128);
    let ascii = bytes.starts_with(b"solid") && !is_binary;
    // A binary header over the limit is refused before anything else is looked at.
    if let Some(n) = binary_count.filter(|n| !ascii && *n > MAX_TRIANGLES) {
        return Err(too_large(format!("its binary header counts {n} triangles")));
    }
    if !ascii && !is_binary {
        return Err(fault(
            codes::MESH_MALFORMED,
            match binary_count {
                Some(n) => format!(
                    "it is not ASCII STL (no `solid` at its start) and not binary STL (its header counts {n} triangles, {} bytes, the file has {})",
                    84 + 50 * n as u128,
                    bytes.len()
                ),
                None => format!(
                    "it is not ASCII STL (no `solid` at its start) and too short for binary STL ({} bytes)",
                    bytes.len()
                ),
            },
        ));
    }
    // stl_io tells the two forms apart by a leading `solid `: give it a copy whose start
    // says the truth (a binary header with `solid`, an ASCII `solid` without a name).
    let owned;
    let data: &[u8] = if is_binary && bytes.starts_with(b"solid") {
        let mut v = bytes.to_vec();
        v[..5].copy_from_slice(b"binar");
        owned = v;
        &owned
    } else if ascii && !bytes.starts_with(b"solid ") {
        let mut v = Vec::with_capacity(bytes.len() + 1);
        v.extend_from_slice(b"solid ");
        v.extend_from_slice(&bytes[5..]);
        owned = v;
        &owned
    } else {
        bytes
    };
    let mut cursor = std::io::Cursor::new(data);
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| fault(codes::MESH_MALFORMED, format!("broken STL: {e}")))?;
    let mut b = Builder::default();
    for (i, t) in reader.enumerate() {
        let t = t.map_err(|e| {
            fault(
                codes::MESH_MALFORMED,
                format!("broken STL at triangle {}: {e}", i + 1),
            )
        })?;
        if i >= MAX_TRIANGLES {
            return Err(too_large(format!(
                "it has more than {MAX_TRIANGLES} triangles"
            )));
        }
        let corner = |k: usize| t.vertices[k].0.map(f64::from);
        b.triangle([corner(0), corner(1), corner(2)], i + 1)?;
    }
    b.finish()
}

/// Parses Wavefront OBJ: every face of every object, polygons split into triangles; the
/// materials are not read. The faces are counted before the file is handed to the parser,
/// so a file over the limit is refused without storing it.
pub fn parse_obj(bytes: &[u8]) -> Result<TriangleMesh, Fault> {
    let mut triangles = 0usize;
    for line in bytes.split(|b| *b == b'\n') {
        let mut words = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty());
        if words.next() == Some(b"f") {
            triangles += words.count().saturating_sub(2);
            if triangles > MAX_TRIANGLES {
                return Err(too_large(format!(
                    "its faces make more than {MAX_TRIANGLES} triangles"
                )));
            }
        }
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut cursor = std::io::Cursor::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut cursor, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| fault(codes::MESH_MALFORMED, format!("broken OBJ: {e}")))?;
    let mut b = Builder::default();
    let mut n = 0;
    for m in &models {
        let p = &m.mesh.positions;
        let at = |i: u32| -> Result<[f64; 3], Fault> {
            let i = i as usize;
            match p.get(3 * i..3 * i + 3) {
                Some(c) => Ok([f64::from(c[0]), f64::from(c[1]), f64::from(c[2])]),
                None => Err(fault(
                    codes::MESH_MALFORMED,
                    format!(
                        "a face of `{}` names vertex {} of {}",
                        m.name,
                        i + 1,
                        p.len() / 3
                    ),
                )),
            }
        };
        for f in m.mesh.indices.chunks(3) {
            n += 1;
            if f.len() < 3 {
                return Err(fault(
                    codes::MESH_MALFORMED,
                    format!("face {n} has fewer than three corners"),
                ));
            }
            b.triangle([at(f[0])?, at(f[1])?, at(f[2])?], n)?;
        }
    }
    b.finish()
}

fn too_large(what: String) -> Fault {
    fault(
        codes::MESH_TOO_LARGE,
        format!("{what}; at most {MAX_TRIANGLES} are read"),
    )
}

/// Collects triangles over deduplicated vertices (by their exact bits).
#[derive(Default)]
struct Builder {
    mesh: TriangleMesh,
    index: HashMap<[u64; 3], u32>,
}

impl Builder {
    fn triangle(&mut self, corners: [[f64; 3]; 3], n: usize) -> Result<(), Fault> {
        let mut ids = [0u32; 3];
        for (k, c) in corners.iter().enumerate() {
            if c.iter().any(|v| !v.is_finite()) {
                return Err(fault(
                    codes::MESH_MALFORMED,
                    format!("triangle {n} has a corner that is not a finite number"),
                ));
            }
            let key = c.map(|v| (v + 0.0).to_bits());
            let next = self.mesh.vertices.len() as u32;
            ids[k] = *self.index.entry(key).or_insert(next);
            if ids[k] == next {
                self.mesh.vertices.push(Point3::from(*c));
            }
        }
        // A triangle with a repeated corner has no area and no orientation: dropped.
        if ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2] {
            self.mesh.triangles.push(ids);
        }
        Ok(())
    }

    fn finish(self) -> Result<TriangleMesh, Fault> {
        if self.mesh.triangles.is_empty() {
            return Err(fault(
                codes::MESH_EMPTY,
                "it has no triangle with three distinct corners",
            ));
        }
        Ok(self.mesh)
    }
}

impl TriangleMesh {
    /// The smallest and largest coordinates of its vertices.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for i in 0..3 {
                lo[i] = lo[i].min(v[i]);
                hi[i] = hi[i].max(v[i]);
            }
        }
        (lo, hi)
    }

    /// Why the triangles are not a closed, consistently oriented surface (every directed
    /// edge used once and its reverse once), if they are not. Linear in the triangles.
    pub fn closed_surface_fault(&self) -> Option<String> {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * self.triangles.len());
        for t in &self.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                let n = edges.entry((a, b)).or_insert(0);
                *n += 1;
                if *n > 1 {
                    return Some(format!(
                        "two triangles run along the edge {}–{} the same way (non-manifold, or normals flipped)",
                        a + 1,
                        b + 1
                    ));
                }
            }
        }
        for &(a, b) in self
            .triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .collect::<Vec<_>>()
            .iter()
        {
            if !edges.contains_key(&(b, a)) {
                return Some(format!(
                    "the edge {}–{} borders one triangle only (the surface has a hole)",
                    a + 1,
                    b + 1
                ));
            }
        }
        None
    }
}

/// A mesh made a collision solid, re-centred on its bounding box's centre (the solid's
/// frame): the box then bounds it symmetrically, which the collision world's separating-axis
/// cull and the physics' support function rely on.
#[derive(Clone)]
pub struct MeshSolid {
    /// The file it came from.
    pub path: PathBuf,
    /// How it collides.
    pub collision: MeshCollision,
    /// Where the solid's frame lies in the file's frame (the bounding box's centre, m).
    pub centre: Vector3<f64>,
    /// Half the bounding box's sizes (m).
    pub half_extents: [f64; 3],
    /// The points that matter for support and width queries, in the solid's frame: the
    /// hull's vertices (hull) or every vertex (exact).
    pub points: Vec<Point3<f64>>,
    /// The triangles drawn and, for `exact`, collided, over `points`.
    pub triangles: Vec<[u32; 3]>,
    /// The solid's volume (m³).
    pub volume: f64,
    /// Why the file's surface is not closed and consistently oriented, if it is not (only a
    /// hull can be made of it).
    pub open: Option<String>,
    /// A digest of what [`PartialEq`] compares (file, collision mode, centre, points,
    /// triangles), made once at load: a memo key's stand-in for the solid.
    pub digest: u128,
    /// The parry3d shape, in the solid's frame.
    pub(crate) shape: SharedShape,
}

impl std::fmt::Debug for MeshSolid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshSolid")
            .field("path", &self.path)
            .field("collision", &self.collision)
            .field("half_extents", &self.half_extents)
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

impl MeshSolid {
    /// The solid of a mesh: its convex hull, or (`exact`) the mesh itself, which must then be
    /// a closed surface.
    pub fn new(
        mesh: &TriangleMesh,
        collision: MeshCollision,
        path: &Path,
    ) -> Result<MeshSolid, MeshError> {
        let fail = |code: Code, reason: String| MeshError {
            code,
            path: path.display().to_string(),
            reason,
        };
        let (lo, hi) = mesh.bounds();
        let centre = Vector3::new(
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        );
        let half_extents = [
            (hi[0] - lo[0]) / 2.0,
            (hi[1] - lo[1]) / 2.0,
            (hi[2] - lo[2]) / 2.0,
        ];
        let flat = fail(
            codes::MESH_DEGENERATE,
            format!(
                "its points lie in one plane or on one line (it spans {:.3} × {:.3} × {:.3} mm)",
                2e3 * half_extents[0],
                2e3 * half_extents[1],
                2e3 * half_extents[2]
            ),
        );
        // parry works in f32: a solid thinner than a micrometre is no solid there.
        if half_extents.iter().any(|h| h.is_nan() || *h <= 5e-7) {
            return Err(flat);
        }
        let local: Vec<Point3<f32>> = mesh
            .vertices
            .iter()
            .map(|v| (v - centre).cast::<f32>())
            .collect();
        // The hull, checked to hold every vertex; else (or for a large mesh) the box.
        let h32 = half_extents.map(|h| h as f32);
        let hull = (local.len() <= HULL_DIRECT_POINTS)
            .then(|| parry3d::shape::ConvexPolyhedron::from_convex_hull(&local))
            .flatten()
            .filter(|h| hull_holds(h, &local));
        let hull = match hull {
            Some(h) => h,
            None => {
                let box_corners: Vec<Point3<f32>> = (0..8)
                    .map(|i| {
                        let s = |b: usize| if i & b == 0 { -1.0 } else { 1.0 };
                        Point3::new(s(1) * h32[0], s(2) * h32[1], s(4) * h32[2])
                    })
                    .collect();
                parry3d::shape::ConvexPolyhedron::from_convex_hull(&box_corners)
                    .ok_or(flat.clone())?
            }
        };
        let hull_volume = f64::from(parry3d::shape::Shape::mass_properties(&hull, 1.0).mass());
        let extent = half_extents.iter().fold(0.0f64, |a, h| a.max(*h));
        if hull_volume.is_nan() || hull_volume <= 1e-9 * extent.powi(3) {
            return Err(flat);
        }
        let to64 = |p: &Point3<f32>| p.cast::<f64>();
        let open = mesh.closed_surface_fault();
        let mut solid = match collision {
            MeshCollision::Hull => {
                let points: Vec<Point3<f64>> = hull.points().iter().map(to64).collect();
                let triangles = hull_triangles(&hull);
                MeshSolid {
                    path: path.to_path_buf(),
                    collision,
                    centre,
                    half_extents,
                    points,
                    triangles,
                    volume: hull_volume,
                    open,
                    digest: 0,
                    shape: SharedShape::new(hull),
                }
            }
            MeshCollision::Exact => {
                if let Some(why) = open {
                    return Err(fail(codes::MESH_NOT_CLOSED, why));
                }
                let trimesh = parry3d::shape::TriMesh::with_flags(
                    local.clone(),
                    mesh.triangles.clone(),
                    TriMeshFlags::ORIENTED,
                )
                .map_err(|e| fail(codes::MESH_MALFORMED, format!("as a triangle mesh: {e}")))?;
                // A closed surface whose triangles face inwards has a negative volume.
                let volume = signed_volume(&local, &mesh.triangles);
                if volume <= 0.0 {
                    return Err(fail(
                        codes::MESH_NOT_CLOSED,
                        "its triangles face inwards (the enclosed volume is negative)".into(),
                    ));
                }
                MeshSolid {
                    path: path.to_path_buf(),
                    collision,
                    centre,
                    half_extents,
                    points: local.iter().map(to64).collect(),
                    triangles: mesh.triangles.clone(),
                    volume,
                    open: None,
                    digest: 0,
                    shape: SharedShape::new(trimesh),
                }
            }
        };
        solid.digest = solid.content_digest();
        Ok(solid)
    }

    /// The digest of what [`PartialEq`] compares.
    fn content_digest(&self) -> u128 {
        let mut d = crate::digest::Digest::new("mesh");
        d.str(&self.path.to_string_lossy())
            .u64(self.collision as u64)
            .f64s(self.centre.as_slice());
        d.u64(self.points.len() as u64);
        for p in &self.points {
            d.f64s(p.coords.as_slice());
        }
        d.u64(self.triangles.len() as u64);
        for t in &self.triangles {
            d.u64(u64::from(t[0]) | u64::from(t[1]) << 32)
                .u64(u64::from(t[2]));
        }
        d.finish()
    }

    /// The radius of a sphere about the solid's centre that contains it.
    pub fn bounding_radius(&self) -> f64 {
        self.points
            .iter()
            .map(|p| p.coords.norm())
            .fold(0.0, f64::max)
    }

    /// The largest `d·p` over the solid's points (its support along `d`, own frame).
    pub fn support(&self, d: &Vector3<f64>) -> f64 {
        self.points
            .iter()
            .map(|p| p.coords.dot(d))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// A point of the solid (a vertex), in its frame: the witness of containment.
    pub(crate) fn inner_point(&self) -> Point3<f64> {
        self.points.first().copied().unwrap_or_else(Point3::origin)
    }
}

impl PartialEq for MeshSolid {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
            && self.collision == other.collision
            && self.centre == other.centre
            && self.points == other.points
            && self.triangles == other.triangles
    }
}

/// Above this many vertices a hull is the bounding box: parry's quickhull costs a pass over
/// every point for each hull vertex it adds (quadratic on a finely curved part), and on
/// large near-degenerate inputs it can leave points outside.
pub const HULL_DIRECT_POINTS: usize = 20_000;

/// How far a point may lie outside its hull's face planes (m): parry's `f32` rounding.
const HULL_TOLERANCE: f32 = 1e-6;

/// Whether every point lies inside the hull's face planes (within the tolerance): the
/// check of parry's result, `O(points × faces)` on at most [`HULL_DIRECT_POINTS`] points.
fn hull_holds(hull: &parry3d::shape::ConvexPolyhedron, points: &[Point3<f32>]) -> bool {
    let adj = hull.vertices_adj_to_face();
    let corners = hull.points();
    let planes: Vec<(Vector3<f32>, f32)> = hull
        .faces()
        .iter()
        .map(|f| {
            let n = f.normal.into_inner();
            let p = corners[adj[f.first_vertex_or_edge as usize] as usize];
            (n, n.dot(&p.coords))
        })
        .collect();
    points.iter().all(|p| {
        planes
            .iter()
            .all(|(n, d)| n.dot(&p.coords) - d <= HULL_TOLERANCE)
    })
}

fn signed_volume(p: &[Point3<f32>], t: &[[u32; 3]]) -> f64 {
    t.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| p[i as usize].cast::<f64>().coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

/// The hull's faces as triangles (fans over each face's vertices), for drawing.
fn hull_triangles(h: &parry3d::shape::ConvexPolyhedron) -> Vec<[u32; 3]> {
    let adj = h.vertices_adj_to_face();
    let mut out = Vec::new();
    for f in h.faces() {
        let first = f.first_vertex_or_edge as usize;
        let n = f.num_vertices_or_edges as usize;
        let ids = &adj[first..first + n];
        for k in 1..n.saturating_sub(1) {
            out.push([ids[0], ids[k], ids[k + 1]]);
        }
    }
    out
}

type CacheKey = (PathBuf, [u64; 3], MeshCollision);
type Stamp = (u64, Option<std::time::SystemTime>);
type Cache = Mutex<HashMap<CacheKey, (Stamp, Arc<MeshSolid>)>>;

fn cache() -> &'static Cache {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    CACHE.get_or_init(Default::default)
}

/// The collision solid of a mesh file at `scale`, read once per file version (see the
/// module's documentation).
pub fn load_solid(
    path: &Path,
    scale: [f64; 3],
    collision: MeshCollision,
) -> Result<Arc<MeshSolid>, MeshError> {
    if scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(MeshError {
            code: codes::MESH_MALFORMED,
            path: path.display().to_string(),
            reason: format!("the scale {scale:?} is not positive"),
        });
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("stl" | "obj")) {
        return Err(MeshError {
            code: codes::MESH_FORMAT,
            path: path.display().to_string(),
            reason: "the file is neither `.stl` nor `.obj`".into(),
        });
    }
    let stamp: Stamp = match std::fs::metadata(path) {
        Ok(m) => (m.len(), m.modified().ok()),
        Err(e) => {
            return Err(MeshError {
                code: codes::MESH_UNREADABLE,
                path: path.display().to_string(),
                reason: format!("cannot read it: {e}"),
            })
        }
    };
    let key = (path.to_path_buf(), scale.map(f64::to_bits), collision);
    if let Some((s, solid)) = cache().lock().ok().and_then(|c| c.get(&key).cloned()) {
        if s == stamp {
            return Ok(solid);
        }
    }
    let mesh = read(path, scale)?;
    let solid = Arc::new(MeshSolid::new(&mesh, collision, path)?);
    if let Ok(mut c) = cache().lock() {
        c.insert(key, (stamp, solid.clone()));
    }
    Ok(solid)
}

/// The folders `--package-path` gave (searched first for `package://NAME/…`).
fn package_paths() -> &'static Mutex<Vec<PathBuf>> {
    static PATHS: OnceLock<Mutex<Vec<PathBuf>>> = OnceLock::new();
    PATHS.get_or_init(Default::default)
}

/// Sets the folders searched for `package://NAME/…` meshes before `ROS_PACKAGE_PATH` and
/// the folders above the URDF (the CLI's `--package-path DIR`, repeatable).
pub fn set_package_paths(dirs: Vec<PathBuf>) {
    if let Ok(mut p) = package_paths().lock() {
        *p = dirs;
    }
}

/// Where a URDF's mesh `filename` lies: relative to the URDF's folder `base`, absolute,
/// `file://…`, or `package://NAME/PATH` found in a package folder (see E0737).
pub fn resolve_urdf_mesh(filename: &str, base: Option<&Path>) -> Result<PathBuf, MeshError> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (name, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut roots: Vec<PathBuf> = package_paths()
            .lock()
            .map(|p| p.clone())
            .unwrap_or_default();
        if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
            roots.extend(std::env::split_paths(&env));
        }
        for root in &roots {
            for pkg in [root.join(name), root.clone()] {
                if pkg.file_name().is_some_and(|f| f == name) && pkg.join(inner).is_file() {
                    return Ok(pkg.join(inner));
                }
            }
        }
        if let Some(base) = base {
            for dir in base.ancestors() {
                if dir.file_name().is_some_and(|f| f == name) && dir.join(inner).is_file() {
                    return Ok(dir.join(inner));
                }
            }
        }
        return Err(MeshError {
            code: codes::MESH_PACKAGE,
            path: filename.to_string(),
            reason: format!(
                "no package `{name}` with `{inner}` in the --package-path folders, ROS_PACKAGE_PATH or the folders above the URDF"
            ),
        });
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    let p = Path::new(plain);
    Ok(match base {
        Some(b) if p.is_relative() => b.join(p),
        _ => p.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube's 12 triangles, outward.
    fn cube_ascii() -> String {
        let v = |i: usize| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64];
        let faces: [[usize; 3]; 12] = [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        let mut s = String::from("solid cube\n");
        for f in faces {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for i in f {
                let p = v(i);
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
        s.push_str("endsolid cube\n");
        s
    }

    #[test]
    fn an_ascii_cube_is_closed_and_has_unit_volume() {
        let m = parse_stl(cube_ascii().as_bytes()).unwrap();
        assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
        assert_eq!(m.closed_surface_fault(), None);
        let s = MeshSolid::new(&m, MeshCollision::Exact, Path::new("cube.stl")).unwrap();
        assert!((s.volume - 1.0).abs() < 1e-6, "{}", s.volume);
        let h = MeshSolid::new(&m, MeshCollision::Hull, Path::new("cube.stl")).unwrap();
        assert!((h.volume - 1.0).abs() < 1e-5, "{}", h.volume);
        assert_eq!(h.half_extents, [0.5; 3]);
    }

    #[test]
    fn a_cube_with_a_missing_face_is_not_closed() {
        let full = cube_ascii();
        let cut = full.find("facet").unwrap();
        let end = full[cut..].find("endfacet").unwrap() + cut + "endfacet\n".len();
        let holed = format!("{}{}", &full[..cut], &full[end..]);
        let m = parse_stl(holed.as_bytes()).unwrap();
        assert!(m.closed_surface_fault().unwrap().contains("hole"));
        let e = MeshSolid::new(&m, MeshCollision::Exact, Path::new("c.stl")).unwrap_err();
        assert_eq!(e.code, codes::MESH_NOT_CLOSED);
        // The hull needs only the points.
        assert!(MeshSolid::new(&m, MeshCollision::Hull, Path::new("c.stl")).is_ok());
    }

    #[test]
    fn a_binary_header_over_the_limit_is_refused_before_reading() {
        let mut b = vec![0u8; 84];
        b[80..84].copy_from_slice(&2_000_000u32.to_le_bytes());
        assert_eq!(parse_stl(&b).unwrap_err().0, codes::MESH_TOO_LARGE);
        // A count the length contradicts is malformed.
        let mut short = vec![0u8; 84 + 50];
        short[80..84].copy_from_slice(&7u32.to_le_bytes());
        assert_eq!(parse_stl(&short).unwrap_err().0, codes::MESH_MALFORMED);
    }

    #[test]
    fn obj_faces_past_the_limit_are_refused() {
        let mut s = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
        for _ in 0..=MAX_TRIANGLES {
            s.push_str("f 1 2 3\n");
        }
        assert_eq!(
            parse_obj(s.as_bytes()).unwrap_err().0,
            codes::MESH_TOO_LARGE
        );
    }

    /// A mesh over the direct limit collides as its bounding box (sound, and linear).
    #[test]
    fn a_large_mesh_collides_as_its_bounding_box() {
        let mut rng = crate::rng::SplitMix64::new(11);
        let mut b = Builder::default();
        for n in 0..(HULL_DIRECT_POINTS / 3 + 10) {
            let mut c = || {
                [
                    rng.range(-0.1, 0.1),
                    rng.range(-0.1, 0.1),
                    rng.range(0.0, 0.05),
                ]
            };
            b.triangle([c(), c(), c()], n).unwrap();
        }
        let m = b.finish().unwrap();
        assert!(m.vertices.len() > HULL_DIRECT_POINTS);
        let s = MeshSolid::new(&m, MeshCollision::Hull, Path::new("big")).unwrap();
        assert_eq!(s.points.len(), 8);
        let h = s.half_extents;
        assert!((s.volume - 8.0 * h[0] * h[1] * h[2]).abs() < 1e-9);
    }

    #[test]
    fn a_flat_mesh_has_no_volume() {
        let m = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n").unwrap();
        let e = MeshSolid::new(&m, MeshCollision::Hull, Path::new("f.obj")).unwrap_err();
        assert_eq!(e.code, codes::MESH_DEGENERATE);
    }

    /// Seeded mutations of valid files (bytes replaced, cut, duplicated) never panic.
    #[test]
    fn mutated_files_never_panic() {
        let mut rng = crate::rng::SplitMix64::new(0x05ee_d0b1);
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3 1\nvt 0 0\nf 1/1 2/1 3/1\n".to_vec();
        let stl = cube_ascii().into_bytes();
        let mut binary = vec![0u8; 80];
        binary.extend_from_slice(&2u32.to_le_bytes());
        binary.extend(std::iter::repeat_n(0x3fu8, 100));
        let alphabet = b" \n\t0123456789.-+eEfvnsolid/#xyz\xff\x00";
        for seed in [obj, stl, binary] {
            for _ in 0..400 {
                let mut b = seed.clone();
                for _ in 0..1 + (rng.next_u64() % 6) {
                    let at = (rng.next_u64() as usize) % b.len().max(1);
                    match rng.next_u64() % 4 {
                        0 => {
                            let c = alphabet[(rng.next_u64() as usize) % alphabet.len()];
                            let last = b.len() - 1;
                            b[at.min(last)] = c;
                        }
                        1 => b.truncate(at),
                        2 => {
                            let tail = b[at..].to_vec();
                            b.extend_from_slice(&tail);
                        }
                        _ => b.insert(at, alphabet[(rng.next_u64() as usize) % alphabet.len()]),
                    }
                    if b.is_empty() {
                        break;
                    }
                }
                for m in [parse_obj(&b), parse_stl(&b)].into_iter().flatten() {
                    let _ = MeshSolid::new(&m, MeshCollision::Exact, Path::new("m"));
                    let _ = MeshSolid::new(&m, MeshCollision::Hull, Path::new("m"));
                }
            }
        }
    }

    #[test]
    fn bad_obj_indices_and_garbage_are_errors_not_panics() {
        for text in [
            &b"v 0 0 0\nf 1 2 3\n"[..],
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -9\n",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n",
            b"f 1 2 3\n",
            b"v a b c\nf 1 1 1\n",
            b"\xff\xfe\x00garbage",
            b"",
        ] {
            assert!(
                parse_obj(text).is_err(),
                "{:?}",
                String::from_utf8_lossy(text)
            );
        }
        for text in [
            &b"solid x\nfacet normal\n"[..],
            b"solid",
            b"",
            b"hello world",
        ] {
            assert!(
                parse_stl(text).is_err(),
                "{:?}",
                String::from_utf8_lossy(text)
            );
        }
    }
}
