//! Meshes on objects and kinds (`mesh "FILE" unit mm; collision hull|exact`): STL (ASCII
//! and binary) and OBJ files written by the tests load as the same solid; unit and scale
//! reach the size; a file that cannot be used is its diagnostic; an L-shaped fixture is
//! collided as its mesh — the exact mesh lets the arm through its notch where its convex
//! hull and its bounding box refuse the move (E0705).

mod common;

use common::meshes::{ascii_stl, binary_stl, cuboid, obj, obj_box_quads, prism};
use robotc::driver;
use robotc_geometry::mesh::{self, MeshCollision};
use robotc_sema::Compilation;
use std::path::Path;

fn errors(c: &Compilation) -> Vec<(String, String)> {
    c.diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| (d.code.0.to_string(), d.message.clone()))
        .collect()
}

/// Checks `text` as the file `dir/cell.robo` (its mesh paths are relative to `dir`).
fn check_in(dir: &Path, text: &str) -> (driver::Loaded, Compilation) {
    let name = dir.join("cell.robo");
    std::fs::write(&name, text).unwrap();
    let loaded = driver::load_str(&name.display().to_string(), text);
    let c = driver::check(&loaded, None);
    (loaded, c)
}

/// The 100 × 60 × 40 mm box, from (-50, -30, 0) mm.
const LO: [f64; 3] = [-50.0, -30.0, 0.0];
const HI: [f64; 3] = [50.0, 30.0, 40.0];

#[test]
fn ascii_and_binary_stl_and_obj_load_the_same_solid() {
    let dir = common::tmpdir("mesh-formats");
    let tris = cuboid(LO, HI);
    std::fs::write(dir.join("a.stl"), ascii_stl("box", &tris)).unwrap();
    std::fs::write(dir.join("b.stl"), binary_stl(&tris, false)).unwrap();
    // A binary file whose header begins with `solid` is still binary (by its length).
    std::fs::write(dir.join("c.STL"), binary_stl(&tris, true)).unwrap();
    std::fs::write(dir.join("d.obj"), obj(&tris)).unwrap();
    std::fs::write(dir.join("e.obj"), obj_box_quads(LO, HI)).unwrap();
    for f in ["a.stl", "b.stl", "c.STL", "d.obj", "e.obj"] {
        let m = mesh::read(&dir.join(f), [1e-3; 3]).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(m.vertices.len(), 8, "{f}: shared corners are one vertex");
        assert_eq!(m.triangles.len(), 12, "{f}");
        assert_eq!(m.closed_surface_fault(), None, "{f}");
        let (lo, hi) = m.bounds();
        for i in 0..3 {
            assert!((lo[i] - LO[i] * 1e-3).abs() < 1e-9, "{f}: {lo:?}");
            assert!((hi[i] - HI[i] * 1e-3).abs() < 1e-9, "{f}: {hi:?}");
        }
        for mode in [MeshCollision::Hull, MeshCollision::Exact] {
            let s = mesh::load_solid(&dir.join(f), [1e-3; 3], mode).unwrap();
            let volume = 0.1 * 0.06 * 0.04;
            assert!(
                (s.volume - volume).abs() < 1e-4 * volume,
                "{f}: {}",
                s.volume
            );
            assert_eq!(
                s.half_extents.map(|h| (h * 1e4).round()),
                [500.0, 300.0, 200.0]
            );
        }
    }
}

/// A cell with one fixture on a table: `{FIXTURE}` is its body.
const ONE_FIXTURE: &str = r#"cell bench_cell {
    robot arm: ur5e at [0, 0, 0] mm
    object table: bench at [500, 0, 0] mm { size [400, 600, 20] mm }
    object fixture: misc on table at [0, 0, 20] mm { FIXTURE }
}
"#;

fn fixture_cell(body: &str) -> String {
    ONE_FIXTURE.replace("FIXTURE", body)
}

#[test]
fn unit_and_scale_give_the_size() {
    let dir = common::tmpdir("mesh-units");
    std::fs::write(dir.join("box.stl"), ascii_stl("box", &cuboid(LO, HI))).unwrap();
    for (body, size) in [
        (r#"mesh "box.stl" unit mm"#, [0.1, 0.06, 0.04]),
        (r#"mesh "box.stl" unit cm"#, [1.0, 0.6, 0.4]),
        (r#"mesh "box.stl" unit mm scale 2"#, [0.2, 0.12, 0.08]),
        (
            r#"mesh "box.stl" unit mm scale [1, 0.5, 2]"#,
            [0.1, 0.03, 0.08],
        ),
        (r#"mesh "box.stl" scale 0.001"#, [0.1, 0.06, 0.04]),
        // A size given wins for slots and supports; the mesh is still the body.
        (
            r#"mesh "box.stl" unit mm; size [100, 60, 40] mm"#,
            [0.1, 0.06, 0.04],
        ),
    ] {
        let (_, c) = check_in(&dir, &fixture_cell(body));
        assert!(errors(&c).is_empty(), "{body}: {:?}", errors(&c));
        let o = c.program.object_named("fixture").unwrap();
        let got = c.program.objects[o].props.size.unwrap();
        for i in 0..3 {
            assert!((got[i] - size[i]).abs() < 1e-9, "{body}: {got:?}");
        }
        assert!(c.program.objects[o].props.mesh.is_some());
    }
}

#[test]
fn a_mesh_that_cannot_be_used_is_its_diagnostic() {
    let dir = common::tmpdir("mesh-faults");
    let open_box: Vec<_> = cuboid(LO, HI).into_iter().skip(1).collect();
    std::fs::write(dir.join("open.stl"), ascii_stl("open", &open_box)).unwrap();
    std::fs::write(
        dir.join("broken.stl"),
        "solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0\n",
    )
    .unwrap();
    std::fs::write(dir.join("garbage.stl"), [7u8; 40]).unwrap();
    std::fs::write(dir.join("points.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    std::fs::write(
        dir.join("bad_index.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
    )
    .unwrap();
    let sheet = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 0.0]];
    std::fs::write(dir.join("sheet.stl"), binary_stl(&[sheet], false)).unwrap();
    // Over a million triangles, refused by the count before the faces are stored.
    let mut huge = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n");
    huge.push_str(&"f 1 2 3\n".repeat(mesh::MAX_TRIANGLES + 1));
    std::fs::write(dir.join("huge.obj"), huge).unwrap();
    let mut header = vec![0u8; 84];
    header[80..].copy_from_slice(&5_000_000u32.to_le_bytes());
    std::fs::write(dir.join("huge.stl"), header).unwrap();
    std::fs::write(dir.join("fixture.dae"), "<COLLADA/>").unwrap();
    std::fs::write(dir.join("box.stl"), ascii_stl("box", &cuboid(LO, HI))).unwrap();
    for (body, code, says) in [
        (r#"mesh "nowhere.stl""#, "E0730", "cannot read it"),
        (
            r#"mesh "fixture.dae""#,
            "E0731",
            "neither `.stl` nor `.obj`",
        ),
        (r#"mesh "broken.stl""#, "E0732", "broken STL"),
        (r#"mesh "garbage.stl""#, "E0732", "not ASCII STL"),
        (r#"mesh "bad_index.obj""#, "E0732", "index out of bounds"),
        (r#"mesh "points.obj""#, "E0733", "no triangle"),
        (r#"mesh "huge.obj""#, "E0734", "more than 1000000 triangles"),
        (r#"mesh "huge.stl""#, "E0734", "counts 5000000 triangles"),
        (r#"mesh "sheet.stl""#, "E0735", "one plane"),
        (r#"mesh "open.stl"; collision exact"#, "E0736", "hole"),
        (r#"mesh "box.stl" unit furlong"#, "E0738", "length unit"),
        (r#"mesh "box.stl" scale -1"#, "E0738", "positive"),
        (
            r#"mesh "box.stl"; collision fuzzy"#,
            "E0738",
            "`hull` or `exact`",
        ),
        (
            r#"size [10, 10, 10] mm; collision exact"#,
            "E0738",
            "no `mesh`",
        ),
    ] {
        let (_, c) = check_in(&dir, &fixture_cell(body));
        let e = errors(&c);
        assert!(
            e.iter().any(|(c, m)| c == code && m.contains(says)),
            "{body}: expected {code} saying {says:?}, got {e:?}"
        );
    }
    // The open box is fine as a hull, which needs only its points, with a warning.
    let (_, c) = check_in(
        &dir,
        &fixture_cell(r#"mesh "open.stl" unit mm; collision hull"#),
    );
    assert!(errors(&c).is_empty(), "{:?}", errors(&c));
    assert!(
        c.diagnostics
            .iter()
            .any(|d| d.code.0 == "E0739" && d.message.contains("hole")),
        "{:?}",
        c.diagnostics
    );
}

/// The palette cell of the IRB 140 with an L-shaped fixture (400 mm tall) whose notch
/// holds the tenth slot: one leg beside the slot along y, the other beyond it along x.
const L_CELL: &str = r#"cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 260, 0] mm
    }
    object fixture: misc on table at [X, 250, 20] mm { FIXTURE }
    object block1: block in palette.L1
}

task tidy {
    move block1 to palette.L10
}
"#;

/// The L's footprint (mm, the file's frame, counter-clockwise): the leg along y at
/// x ∈ [220, 260], the leg along x at y ∈ [340, 380]; index 5 is its inner corner. Its
/// bounding box is x ∈ [-200, 260], y ∈ [120, 380], z ∈ [0, 300].
const L: [[f64; 2]; 6] = [
    [220.0, 120.0],
    [260.0, 120.0],
    [260.0, 380.0],
    [-200.0, 380.0],
    [-200.0, 340.0],
    [220.0, 340.0],
];

fn l_cell(x_mm: f64, body: &str) -> String {
    L_CELL
        .replace("[X, 250, 20]", &format!("[{x_mm}, 250, 20]"))
        .replace("FIXTURE", body)
}

#[test]
fn an_l_shaped_fixture_collides_as_its_mesh() {
    let dir = common::tmpdir("mesh-l-fixture");
    let tris = prism(&L, 5, 0.0, 300.0);
    std::fs::write(dir.join("l_fixture.stl"), binary_stl(&tris, true)).unwrap();
    std::fs::write(dir.join("l_fixture.obj"), obj(&tris)).unwrap();
    // The block goes down into the notch: the exact mesh lets it through…
    for file in ["l_fixture.stl", "l_fixture.obj"] {
        let body = format!(r#"mesh "{file}" unit mm; collision exact"#);
        let (loaded, c) = check_in(&dir, &l_cell(10.0, &body));
        assert!(errors(&c).is_empty(), "{file}: {:?}", errors(&c));
        // …and the program builds and runs in the simulator.
        assert!(driver::generate(&c, &loaded.map, None, None).is_ok());
        let o = common::run_schedule(&c, "", &mut robotc_runtime::Quiet);
        assert_eq!(o.report.stopped, None);
        // The preview draws the mesh's own triangles (the L's 20), in its frame.
        let view = robotc_view::doc::cell_view(&c.program, None);
        let fixture = view.objects.iter().find(|o| o.name == "fixture").unwrap();
        let shape = fixture.shape.as_ref().expect("a drawn shape");
        assert_eq!(shape.shape, "mesh");
        assert_eq!(shape.triangles.as_ref().map(Vec::len), Some(tris.len()));
        let v = shape.vertices.as_ref().unwrap();
        let top = v.iter().map(|p| p[2]).fold(f64::MIN, f64::max);
        assert!((top - 0.15).abs() < 1e-6, "centred on its box: {top}");
    }
    // …while its convex hull fills the notch, and so does its bounding box as a box.
    let hits_fixture = |c: &Compilation| {
        errors(c)
            .iter()
            .any(|(code, m)| code == "E0705" && m.contains("hits fixture"))
    };
    let (_, hull) = check_in(
        &dir,
        &l_cell(10.0, r#"mesh "l_fixture.stl" unit mm; collision hull"#),
    );
    assert!(hits_fixture(&hull), "{:?}", errors(&hull));
    // The default is the hull.
    let (_, default) = check_in(&dir, &l_cell(10.0, r#"mesh "l_fixture.stl" unit mm"#));
    assert!(hits_fixture(&default), "{:?}", errors(&default));
    let (_, boxed) = check_in(&dir, &l_cell(10.0, "size [460, 260, 300] mm"));
    assert!(hits_fixture(&boxed), "{:?}", errors(&boxed));
    // Shifted 220 mm along -x, the leg along y stands where the block goes down: the exact
    // mesh is hit too.
    let (_, shifted) = check_in(
        &dir,
        &l_cell(-210.0, r#"mesh "l_fixture.stl" unit mm; collision exact"#),
    );
    assert!(hits_fixture(&shifted), "{:?}", errors(&shifted));
}

/// `--package-path DIR` (every command, repeatable) finds a URDF's `package://` meshes.
#[test]
fn package_path_flag_finds_a_urdfs_package_meshes() {
    let dir = common::tmpdir("mesh-package-flag");
    let urdf = std::fs::read_to_string("tests/user_robot/arm6.urdf").unwrap();
    let housing = r#"<geometry><cylinder radius="0.045" length="0.08"/></geometry>"#;
    assert!(urdf.contains(housing));
    let urdf = urdf.replacen(
        housing,
        r#"<geometry><mesh filename="package://wrist_pkg/meshes/wrist_3.obj"/></geometry>"#,
        1,
    );
    std::fs::create_dir_all(dir.join("robot")).unwrap();
    std::fs::write(dir.join("robot/arm.urdf"), urdf).unwrap();
    let pkg = dir.join("ws/src/wrist_pkg/meshes");
    std::fs::create_dir_all(&pkg).unwrap();
    let octagon: Vec<[f64; 2]> = (0..8)
        .map(|k| {
            let a = k as f64 * std::f64::consts::FRAC_PI_4;
            [0.045 * a.cos(), 0.045 * a.sin()]
        })
        .collect();
    std::fs::write(
        pkg.join("wrist_3.obj"),
        obj(&prism(&octagon, 0, -0.04, 0.04)),
    )
    .unwrap();
    let cell = std::fs::read_to_string("tests/user_robot/cell.robo")
        .unwrap()
        .replace("\"arm6.urdf\"", "\"robot/arm.urdf\"");
    let robo = dir.join("cell.robo");
    std::fs::write(&robo, cell).unwrap();
    let robo = robo.display().to_string();
    let ws = dir.join("ws/src").display().to_string();
    let other = dir.join("elsewhere").display().to_string();
    let without = common::robotc(&["check", &robo]);
    let stderr = String::from_utf8_lossy(&without.stderr);
    assert!(
        !without.status.success() && stderr.contains("E0737"),
        "{stderr}"
    );
    let with = common::robotc(&[
        "check",
        "--package-path",
        &other,
        "--package-path",
        &ws,
        &robo,
    ]);
    assert!(
        with.status.success(),
        "{}",
        String::from_utf8_lossy(&with.stderr)
    );
    // The package folder itself works too.
    let pkg_dir = dir.join("ws/src/wrist_pkg").display().to_string();
    let kin = common::robotc(&[
        "kin",
        "fk",
        "--robot",
        &dir.join("robot/arm.urdf").display().to_string(),
        "--joints",
        "0,-90,90,-90,-90,0",
        "--package-path",
        &pkg_dir,
    ]);
    assert!(
        kin.status.success(),
        "{}",
        String::from_utf8_lossy(&kin.stderr)
    );
}

/// A kind's mesh is its objects' body: blocks from an OBJ (a 40 mm cube as a hull) are
/// picked, held and placed in the L's notch like boxes; their size, default grasp and jaw
/// width come from the mesh.
#[test]
fn a_kind_with_a_mesh_gives_its_parts_their_body() {
    let dir = common::tmpdir("mesh-kind");
    let tris = prism(&L, 5, 0.0, 300.0);
    std::fs::write(dir.join("l_fixture.stl"), binary_stl(&tris, false)).unwrap();
    std::fs::write(
        dir.join("block.obj"),
        obj_box_quads([-20.0, -20.0, 0.0], [20.0, 20.0, 40.0]),
    )
    .unwrap();
    let text = l_cell(10.0, r#"mesh "l_fixture.stl" unit mm; collision exact"#).replace(
        "kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }",
        "kind block: part { mesh \"block.obj\" unit mm; mass 60 g; stackable }",
    );
    assert!(text.contains("block.obj"));
    let (loaded, c) = check_in(&dir, &text);
    assert!(errors(&c).is_empty(), "{:?}", errors(&c));
    let b = c.program.object_named("block1").unwrap();
    let size = c.program.objects[b].props.size.unwrap();
    assert!(size.iter().all(|s| (s - 0.04).abs() < 1e-9), "{size:?}");
    let grasp = &c.program.objects[b].props.grasps[0];
    assert!(
        (grasp.pose.xyz[2] - 0.04).abs() < 1e-9,
        "top grasp on the mesh's top"
    );
    assert!(driver::generate(&c, &loaded.map, None, None).is_ok());
}
