//! Loading robot and tool models: shipped ones, users' URDFs, and malformed input.

use robotc_geometry::robot_model::JointKind;
use robotc_geometry::{shipped_robot_names, shipped_tool_names, RobotModel, ToolModel};

fn err(urdf: &str) -> String {
    match RobotModel::from_urdf_str(urdf) {
        Ok(_) => panic!("should not load:\n{urdf}"),
        Err(e) => e.to_string(),
    }
}

const TWO_LINK: &str = r#"<robot name="arm">
  <link name="base"/>
  <link name="l1"><collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <link name="l2"><collision><geometry><mesh filename="package://x/l2.stl"/></geometry></collision></link>
  <link name="tip"/>
  <link name="camera"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="2"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit effort="1" velocity="2"/></joint>
  <joint name="tip_fixed" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
  <joint name="cam" type="fixed"><parent link="l1"/><child link="camera"/></joint>
</robot>"#;

#[test]
fn shipped_models_load() {
    assert_eq!(
        shipped_robot_names(),
        [
            "abb_irb120",
            "abb_irb1200",
            "abb_irb140",
            "abb_irb1600",
            "abb_irb2600",
            "abb_irb4600",
            "kuka_iiwa14",
            "kuka_iiwa7",
            "kuka_med14",
            "kuka_med7",
            "ur10e",
            "ur16e",
            "ur20",
            "ur30",
            "ur3e",
            "ur5e",
        ]
    );
    for (name, dof, payload) in [
        ("ur3e", 6, 3.0),
        ("ur5e", 6, 5.0),
        ("ur10e", 6, 12.5),
        ("ur16e", 6, 16.0),
        ("ur20", 6, 20.0),
        ("ur30", 6, 30.0),
        ("abb_irb120", 6, 3.0),
        ("abb_irb140", 6, 6.0),
        ("abb_irb1200", 6, 5.0),
        ("abb_irb1600", 6, 10.0),
        ("abb_irb2600", 6, 20.0),
        ("abb_irb4600", 6, 60.0),
        ("kuka_iiwa7", 7, 7.0),
        ("kuka_iiwa14", 7, 14.0),
        ("kuka_med7", 7, 7.0),
        ("kuka_med14", 7, 14.0),
    ] {
        let m = RobotModel::shipped(name).unwrap();
        assert_eq!(m.dof(), dof);
        assert_eq!(m.info.rated_payload_kg, payload);
        assert!(m.notes.is_empty(), "{name}: {:?}", m.notes);
        assert!(
            m.bodies.iter().skip(1).all(|b| !b.shapes.is_empty()),
            "{name}: every moving link has a shape"
        );
        assert!(m
            .joints
            .iter()
            .all(|j| j.limits.velocity.is_finite() && j.limits.acceleration.is_finite()));
    }
    let ur = RobotModel::shipped("ur5e").unwrap();
    assert_eq!(ur.bodies[3].display_name, "forearm");
    assert!((ur.joints[0].limits.upper - 2.0 * std::f64::consts::PI).abs() < 1e-15);
    let abb = RobotModel::shipped("abb_irb140").unwrap();
    assert!((abb.joints[4].limits.upper.to_degrees() - 120.0).abs() < 1e-9);
    assert!((abb.joints[2].limits.lower.to_degrees() + 230.0).abs() < 1e-9);
    assert!(RobotModel::shipped("abb_irb2400")
        .unwrap_err()
        .to_string()
        .contains("abb_irb140"));
}

#[test]
fn a_users_urdf_loads_with_its_tip_as_flange() {
    // Its l2 collides as `package://x/l2.stl`: not found until its package folder is given.
    let e = RobotModel::from_urdf_str(TWO_LINK).unwrap_err();
    assert_eq!(e.mesh_code.map(|c| c.0), Some("E0737"), "{e}");
    let dir = std::env::temp_dir().join(format!("robotc-models-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("x")).unwrap();
    // A 200 × 40 × 40 mm bar along x: the hull of two triangles' five corners is a solid.
    std::fs::write(
        dir.join("x/l2.stl"),
        "solid l2\nfacet normal 0 0 0\nouter loop\nvertex 0 -0.02 -0.02\nvertex 0.2 0.02 -0.02\nvertex 0 0.02 0.02\nendloop\nendfacet\nfacet normal 0 0 0\nouter loop\nvertex 0 -0.02 -0.02\nvertex 0.2 0.02 0.02\nvertex 0.2 -0.02 0.02\nendloop\nendfacet\nendsolid l2\n",
    )
    .unwrap();
    robotc_geometry::mesh::set_package_paths(vec![dir.clone()]);
    let m = RobotModel::from_urdf_str(TWO_LINK).unwrap();
    robotc_geometry::mesh::set_package_paths(Vec::new());
    let _ = std::fs::remove_dir_all(&dir);
    let l2 = &m.bodies[m.body_index("l2").unwrap()];
    let hull = l2.shapes[0]
        .primitive
        .mesh()
        .expect("l2 is its mesh's hull");
    assert_eq!(
        hull.half_extents.map(|h| (h * 1e3).round()),
        [100.0, 20.0, 20.0]
    );
    assert_eq!(m.dof(), 2);
    assert_eq!(m.info.flange_link, "tip");
    assert_eq!(m.joints[1].kind, JointKind::Revolute);
    assert!(
        m.joints[1].limits.upper.is_infinite(),
        "continuous joints are unlimited"
    );
    let p = m.fk(&[0.0, std::f64::consts::FRAC_PI_2]).unwrap();
    // Tip 0.2 m along x of l2, turned −90° about y: straight down from the joint at 0.3 m.
    assert!((p.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-12);
    // The numeric solver works on it, and the reach sphere is a proof.
    let (c, r) = m.reach_sphere();
    assert!((c - nalgebra::Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-12 && (r - 0.2).abs() < 1e-12);
}

#[test]
fn malformed_urdfs_are_errors_with_a_reason() {
    assert!(err("this is not xml").contains("malformed URDF"));
    assert!(err(r#"<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#).contains("link `b`"));
    assert!(
        err(r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#)
            .contains("several root links")
    );
    assert!(err(r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint></robot>"#).contains("lower limit"));
    assert!(err(r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#).contains("axis"));
    assert!(err(r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#).contains("no moving joint"));
    assert!(err(r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#)
    .contains("several tips"));
    assert!(err(r#"<robot name="r"><link name="a"/><link name="b"><collision><geometry><box size="0 1 1"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#)
    .contains("size"));
    let missing =
        RobotModel::from_urdf_file(std::path::Path::new("/nonexistent/robot.urdf")).unwrap_err();
    assert!(missing.to_string().contains("cannot read"));
}

#[test]
fn metadata_that_contradicts_the_urdf_is_rejected() {
    // The closed-form solver's parameters are checked against the URDF chain at load.
    let urdf = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../stdlib/robots/abb_irb140.urdf"
    ));
    let meta = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../stdlib/robots/abb_irb140.json"
    ));
    let mut info: robotc_geometry::robot_model::RobotInfo = serde_json::from_str(meta).unwrap();
    // The IRB 2400's lower arm (705 mm) on the IRB 140's URDF:
    if let robotc_geometry::robot_model::SolverSpec::Opw { c2, .. } = &mut info.solver {
        *c2 = 0.705;
    }
    let e = RobotModel::from_urdf_str_with_info(urdf, info).unwrap_err();
    assert!(e.to_string().contains("do not match the URDF"), "{e}");
}

#[test]
fn tools_load_with_tcp_mass_and_io() {
    assert_eq!(
        shipped_tool_names(),
        ["iiwa_screwdriver", "pneumatic_gripper", "robotiq_hand_e"]
    );
    let g = ToolModel::shipped("pneumatic_gripper").unwrap();
    assert!((g.tcp.translation.vector.z - 0.13).abs() < 1e-12);
    assert!((g.mass_kg - 0.9).abs() < 1e-12);
    assert!(g.cog_m.z > 0.03 && g.cog_m.z < 0.1);
    assert_eq!(g.info.io["close"], "doGripperClose");
    let h = ToolModel::shipped("robotiq_hand_e").unwrap();
    assert_eq!(h.mass_kg, 1.0);
    assert_eq!(h.info.stroke_m, Some([0.0, 0.05]));
    assert_eq!(h.info.grip_force_n, Some(185.0));
    assert!(!h.info.spindle);
    let s = ToolModel::shipped("iiwa_screwdriver").unwrap();
    assert!((s.tcp.translation.vector.z - 0.23).abs() < 1e-12 && s.shapes.len() == 3);
    assert!(ToolModel::shipped("vacuum").is_err());
}

#[test]
fn unknown_names_get_a_suggestion() {
    use robotc_geometry::robot_model::suggest_robot_name;
    assert_eq!(suggest_robot_name("ur5"), Some("ur5e"));
    assert_eq!(suggest_robot_name("irb140"), Some("abb_irb140"));
    assert_eq!(suggest_robot_name("kuka_iiwa1"), Some("kuka_iiwa14"));
    assert!(suggest_robot_name("kuka_iiwa").is_some_and(|s| s.starts_with("kuka_iiwa")));
    assert_eq!(suggest_robot_name("irb4600"), Some("abb_irb4600"));
    assert_eq!(suggest_robot_name("UR5E"), Some("ur5e"));
    assert_eq!(suggest_robot_name("fanuc_m10"), None);
    assert_eq!(
        robotc_geometry::tool::suggest_tool_name("hand_e"),
        Some("robotiq_hand_e")
    );
}
