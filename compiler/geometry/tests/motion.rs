//! Linear moves, joint moves and collisions.

use robotc_geometry::collision::Primitive;
use robotc_geometry::path::LinearMoveFailure;
use robotc_geometry::{
    check_linear_move, check_linear_move_collision_free, interpolate_joint_move,
    joint_move_duration, pose, CollisionWorld, LinearMoveOptions, PartId, Pose, RobotModel,
    ToolModel,
};

fn model(name: &str) -> RobotModel {
    RobotModel::shipped(name).unwrap()
}

fn shifted(p: &Pose, dx: f64, dy: f64, dz: f64) -> Pose {
    let mut q = *p;
    q.translation.vector += nalgebra::Vector3::new(dx, dy, dz);
    q
}

#[test]
fn a_short_linear_move_is_sampled_at_one_millimetre() {
    for name in ["ur5e", "abb_irb140", "kuka_iiwa14"] {
        let m = model(name);
        let start = m.home();
        let from = m.fk(&start).unwrap();
        let to = shifted(&from, 0.0, 0.05, -0.05);
        let path = check_linear_move(&m, &start, &to, &LinearMoveOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        // 70.7 mm at ≤ 1 mm per step: 71 steps.
        assert_eq!(path.samples.len(), 72, "{name}");
        for (q, t) in path.samples.iter().zip(&path.fractions) {
            let p = m.fk(q).unwrap();
            let expected = pose::interpolate(&from, &to, *t);
            let (dp, da) = pose::distance(&p, &expected);
            assert!(
                dp < 1e-6 && da < 1e-6,
                "{name}: sample off the line by {dp}"
            );
        }
        for w in path.samples.windows(2) {
            let step = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(step < 0.05, "{name}: joint step {step}");
        }
    }
}

#[test]
fn a_linear_move_through_the_wrist_singularity_is_rejected_with_its_fraction() {
    // IRB 140 at θ5 = 30°: a move that rotates the flange so that θ5 passes 0 crosses the
    // wrist singularity (axes 4 and 6 aligned).
    let m = model("abb_irb140");
    let start = [0.0, 0.0, 0.0, 0.0, 30f64.to_radians(), 0.0];
    let end = [0.0, 0.0, 0.0, 0.0, -30f64.to_radians(), 0.0];
    let target = m.fk(&end).unwrap();
    let e = check_linear_move(&m, &start, &target, &LinearMoveOptions::default()).unwrap_err();
    assert!(
        matches!(
            e.failure,
            LinearMoveFailure::Singularity { .. }
                | LinearMoveFailure::JointJump { .. }
                | LinearMoveFailure::ConfigurationChange { .. }
        ),
        "{e:?}"
    );
    assert!(e.fraction > 0.3 && e.fraction < 0.7, "{e}");
}

#[test]
fn a_linear_move_out_of_reach_fails_where_the_reach_ends() {
    let m = model("abb_irb140");
    let start = m.home();
    let from = m.fk(&start).unwrap();
    let target = shifted(&from, 1.0, 0.0, 0.0);
    let e = check_linear_move(&m, &start, &target, &LinearMoveOptions::default()).unwrap_err();
    assert!(e.fraction > 0.05 && e.fraction < 0.5, "{e}");
    assert!(e.to_string().contains("% of the move"), "{e}");
}

#[test]
fn the_tcp_moves_on_the_line_not_the_flange() {
    let m = model("abb_irb140");
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let opts = LinearMoveOptions {
        tcp: tool.tcp,
        ..LinearMoveOptions::default()
    };
    let start = m.home();
    let from = m.fk(&start).unwrap() * tool.tcp;
    let mut to = from;
    to.rotation = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.3)
        * from.rotation;
    let path = check_linear_move(&m, &start, &to, &opts).unwrap();
    for q in &path.samples {
        let tcp = m.fk(q).unwrap() * tool.tcp;
        assert!(
            (tcp.translation.vector - from.translation.vector).norm() < 1e-6,
            "a pure rotation keeps the TCP in place"
        );
    }
    // 0.3 rad at ≤ 0.5° per sample.
    assert_eq!(
        path.samples.len(),
        (0.3f64.to_degrees() / 0.5).ceil() as usize + 1
    );
}

#[test]
fn joint_moves_are_interpolated_and_timed() {
    let m = model("ur5e");
    let from = m.home();
    let mut to = from.clone();
    to[0] += 1.0;
    to[2] -= 0.5;
    let path = interpolate_joint_move(&m, &from, &to, 0.01).unwrap();
    assert_eq!(path.samples.len(), 101);
    assert_eq!(path.samples[100], to);
    // Joint 1 at 180°/s and 1.4 rad/s² never reaches full speed over 1 rad (that needs
    // π²/1.4 = 7 rad): a triangle profile of 2·sqrt(1 / 1.4) s.
    let t = joint_move_duration(&m, &from, &to).unwrap();
    let expected = 2.0 * (1.0 / 1.4f64).sqrt();
    // A long move reaches full speed: d/v + v/a.
    let mut far = from.clone();
    far[0] += 10.0;
    let t_far = joint_move_duration(&m, &from, &far).unwrap();
    assert!((t_far - (10.0 / std::f64::consts::PI + std::f64::consts::PI / 1.4)).abs() < 1e-12);
    assert!((t - expected).abs() < 1e-12, "{t} vs {expected}");
    assert!(interpolate_joint_move(&m, &from, &[0.0; 3], 0.01).is_err());
}

#[test]
fn the_forearm_hits_the_shelf() {
    let m = model("ur5e");
    let home = m.home();
    let mut world = CollisionWorld::new(&m);
    assert_eq!(world.first_collision(&home, None, &[]).unwrap(), None);
    // A thin shelf 65 mm under the middle of the forearm's axis: the 50 mm forearm capsule
    // reaches 30 mm into its 40 mm thickness.
    let forearm = m.body_poses(&home).unwrap()[3];
    let middle = forearm * nalgebra::Point3::new(-0.1961, 0.0, 0.007);
    let shelf = world
        .add_obstacle(
            "shelf",
            Primitive::Box {
                half_extents: [0.05, 0.05, 0.02],
            },
            pose::from_xyz_rpy([middle.x, middle.y, middle.z - 0.065], [0.0; 3]),
        )
        .unwrap();
    let c = world
        .first_collision(&home, None, &[])
        .unwrap()
        .expect("contact");
    assert_eq!((c.a_name.as_str(), c.b_name.as_str()), ("forearm", "shelf"));
    assert_eq!(c.b, PartId::Obstacle(shelf));
    assert_eq!(c.to_string(), "the forearm hits shelf");
    // 20 mm lower, it is clear.
    let mut clear = CollisionWorld::new(&m);
    clear
        .add_obstacle(
            "shelf",
            Primitive::Box {
                half_extents: [0.05, 0.05, 0.02],
            },
            pose::from_xyz_rpy([middle.x, middle.y, middle.z - 0.085], [0.0; 3]),
        )
        .unwrap();
    assert_eq!(clear.first_collision(&home, None, &[]).unwrap(), None);
    // Ignoring the pair clears it.
    assert_eq!(
        world.first_collision(&home, None, &[(c.a, c.b)]).unwrap(),
        None
    );
}

#[test]
fn self_collision_is_found_and_neighbours_are_skipped() {
    let m = model("ur5e");
    let world = CollisionWorld::new(&m);
    // Elbow folded fully back: the forearm lies on the upper arm's shoulder end.
    let folded = [0.0, -1.57, 3.1, 0.0, 1.57, 0.0];
    let c = world
        .first_collision(&folded, None, &[])
        .unwrap()
        .expect("self contact");
    assert!(
        matches!((c.a, c.b), (PartId::Link(_), PartId::Link(_))),
        "{c:?}"
    );
    let (PartId::Link(a), PartId::Link(b)) = (c.a, c.b) else {
        unreachable!()
    };
    assert!(a.abs_diff(b) >= 2, "neighbours are never reported");
    // Random configurations: neighbouring links overlap at every joint, and are never reported.
    let mut rng = robotc_geometry::rng::SplitMix64::new(1);
    for _ in 0..300 {
        let q: Vec<f64> = (0..6).map(|_| rng.range(-3.0, 3.0)).collect();
        if let Some(c) = world.first_collision(&q, None, &[]).unwrap() {
            if let (PartId::Link(a), PartId::Link(b)) = (c.a, c.b) {
                assert!(a.abs_diff(b) >= 2);
            }
        }
    }
}

#[test]
fn the_irb140_wrist_bends_through_axis_5_without_touching_itself() {
    // The robot's own wrist: the flange swings through the whole +-120 deg of axis 5 with
    // the upper arm straight out, in any turn of axes 4 and 6. The forearm envelope once
    // reached past axis 5 and made the flange "hit" it from 75 deg on.
    let m = model("abb_irb140");
    let world = CollisionWorld::new(&m);
    for a4 in [-90.0f64, 0.0, 45.0, 180.0] {
        for k in 0..=48 {
            let a5 = -120.0 + 5.0 * k as f64;
            for a6 in [0.0f64, 90.0] {
                let q = [
                    0.0,
                    0.0,
                    0.0,
                    a4.to_radians(),
                    a5.to_radians(),
                    a6.to_radians(),
                ];
                assert_eq!(
                    world.first_collision(&q, None, &[]).unwrap(),
                    None,
                    "axis 4 {a4} deg, axis 5 {a5} deg, axis 6 {a6} deg"
                );
            }
        }
    }
    // Still a real envelope: over random configurations within the limits, the arm folds
    // onto itself in some.
    let mut rng = robotc_geometry::rng::SplitMix64::new(7);
    let contacts = (0..2000)
        .filter(|_| {
            let q = m.random_joints(&mut rng);
            world.first_collision(&q, None, &[]).unwrap().is_some()
        })
        .count();
    assert!(
        contacts > 20,
        "{contacts} self-contacts in 2000 configurations"
    );
}

#[test]
fn tool_and_held_object_collide_too() {
    let m = model("abb_irb140");
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let mut world = CollisionWorld::new(&m);
    world.set_tool(&tool.attached("gripper"));
    let home = m.home();
    let tcp = m.fk(&home).unwrap() * tool.tcp;
    // A table top 5 mm below the TCP: the fingers reach 10 mm past the TCP.
    let table_z = tcp.translation.z - 0.005 - 0.01;
    world
        .add_obstacle(
            "table",
            Primitive::Box {
                half_extents: [0.1, 0.1, 0.01],
            },
            pose::from_xyz_rpy([tcp.translation.x, 0.0, table_z], [0.0; 3]),
        )
        .unwrap();
    let c = world
        .first_collision(&home, None, &[])
        .unwrap()
        .expect("fingers touch the table");
    assert_eq!((c.a, c.b_name.as_str()), (PartId::Tool, "table"));
    // A held block hanging 60 mm below the TCP hits a fixture only when held.
    let mut world2 = CollisionWorld::new(&m);
    world2.set_tool(&tool.attached("gripper"));
    let block = robotc_geometry::Attached {
        name: "block3".into(),
        shapes: vec![robotc_geometry::collision::LinkShape {
            name: "block".into(),
            primitive: Primitive::Box {
                half_extents: [0.02, 0.02, 0.02],
            },
            pose: tool.tcp * pose::from_xyz_rpy([0.0, 0.0, 0.04], [0.0; 3]),
        }],
    };
    let block_world = m.fk(&home).unwrap() * block.shapes[0].pose;
    world2
        .add_obstacle(
            "fixture",
            Primitive::Sphere { radius: 0.01 },
            pose::from_xyz_rpy(
                (block_world.translation.vector
                    + block_world.rotation * nalgebra::Vector3::new(0.0, 0.0, 0.025))
                .into(),
                [0.0; 3],
            ),
        )
        .unwrap();
    assert_eq!(world2.first_collision(&home, None, &[]).unwrap(), None);
    let c = world2
        .first_collision(&home, Some(&block), &[])
        .unwrap()
        .expect("held block hits");
    assert_eq!(
        (c.a_name.as_str(), c.b_name.as_str()),
        ("block3", "fixture")
    );
}

#[test]
fn a_linear_move_into_an_obstacle_reports_the_fraction() {
    let m = model("abb_irb140");
    let mut world = CollisionWorld::new(&m);
    let start = m.home();
    let from = m.fk(&start).unwrap();
    let to = shifted(&from, 0.0, 0.2, 0.0);
    // A post beside the path, reached by the flange after 100 mm of 200.
    let post_y = from.translation.y + 0.1 + 0.032 + 0.02;
    world
        .add_obstacle(
            "post",
            Primitive::Cylinder {
                radius: 0.02,
                half_length: 0.3,
            },
            pose::from_xyz_rpy(
                [from.translation.x - 0.01, post_y, from.translation.z],
                [0.0; 3],
            ),
        )
        .unwrap();
    let e = check_linear_move_collision_free(
        &world,
        &start,
        &to,
        &LinearMoveOptions::default(),
        None,
        &[],
    )
    .unwrap_err();
    match &e.failure {
        LinearMoveFailure::Collision { contact } => assert_eq!(contact.b_name, "post"),
        other => panic!("{other:?}"),
    }
    // The reported fraction is the first colliding 1 mm sample: the one before is clear.
    let path = check_linear_move(&m, &start, &to, &LinearMoveOptions::default()).unwrap();
    let k = path
        .fractions
        .iter()
        .position(|f| *f == e.fraction)
        .unwrap();
    assert!(k > 0 && e.fraction > 0.2 && e.fraction < 0.6, "{e}");
    assert!(world
        .first_collision(&path.samples[k], None, &[])
        .unwrap()
        .is_some());
    assert!(world
        .first_collision(&path.samples[k - 1], None, &[])
        .unwrap()
        .is_none());
    assert!(e.to_string().contains("hits post at"), "{e}");
}
