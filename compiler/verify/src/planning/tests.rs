use super::*;
use robotc_geometry::ik::{IkOptions, IkOutcome};
use robotc_geometry::pose;
use robotc_geometry::Primitive;

/// Flange pointing down at `xyz` (base frame): the joint solution nearest to `seed`.
fn down_at(model: &RobotModel, xyz: [f64; 3], seed: &[f64]) -> Vec<f64> {
    let target = pose::from_xyz_rpy(xyz, [std::f64::consts::PI, 0.0, 0.0]);
    match model.ik(&target, &IkOptions::seeded(seed)) {
        IkOutcome::Solved { solutions } => solutions[0].joints.to_vec(),
        other => panic!("no IK at {xyz:?}: {other:?}"),
    }
}

/// A table top (z = 0 … 0.02 m under the base plane's level 0.0) and a wall across it
/// between a pick point on the right and a place point on the left.
fn wall_world(model: &RobotModel, wall_height: f64) -> CollisionWorld<'_> {
    let mut w = CollisionWorld::new(model);
    w.add_obstacle(
        "wall",
        Primitive::Box {
            half_extents: [0.12, 0.02, wall_height / 2.0],
        },
        pose::from_xyz_rpy([0.5, 0.0, wall_height / 2.0], [0.0; 3]),
    )
    .unwrap();
    w
}

fn problem<'a, 'm>(world: &'a CollisionWorld<'m>) -> Problem<'a, 'm> {
    Problem {
        world,
        held: None,
        ignore: &[],
        tcp: Pose::identity(),
    }
}

#[test]
fn a_wall_between_pick_and_place_is_planned_around() {
    let model = RobotModel::shipped("ur5e").unwrap();
    let world = wall_world(&model, 0.3);
    let home = model.home();
    let start = down_at(&model, [0.5, -0.3, 0.1], &home);
    let goal = down_at(&model, [0.5, 0.3, 0.1], &start);
    let pr = problem(&world);
    assert_eq!(world.first_collision(&start, None, &[]).unwrap(), None);
    assert_eq!(world.first_collision(&goal, None, &[]).unwrap(), None);
    // The direct joint move hits the wall.
    let direct = check_path(&pr, &[start.clone(), goal.clone()]);
    assert!(
        matches!(&direct, Err(CheckFailure::Collision(c)) if c.contact.b_name == "wall"),
        "{direct:?}"
    );
    let planned = plan(
        &pr,
        &start,
        std::slice::from_ref(&goal),
        DEFAULT_BUDGET,
        SEED,
    )
    .expect("a path over the wall");
    assert_eq!(planned.path.first(), Some(&start));
    assert_eq!(planned.path.last(), Some(&goal));
    assert!(planned.path.len() >= 3, "{:?}", planned.path);
    let checked = check_path(&pr, &planned.path).expect("the planned path is free");
    assert!(checked > planned.path.len());
    // Determinism: the same query, the same bits.
    let again = plan(
        &pr,
        &start,
        std::slice::from_ref(&goal),
        DEFAULT_BUDGET,
        SEED,
    )
    .unwrap();
    assert_eq!(planned, again);
    // Shortcutting keeps the path within a sane factor of the direct move's time.
    let direct_time = path_cost(&model, &[start.clone(), goal.clone()]);
    assert!(path_cost(&model, &planned.path) < 4.0 * direct_time + 2.0);
}

#[test]
fn a_budget_too_small_gives_up_after_its_samples() {
    let model = RobotModel::shipped("ur5e").unwrap();
    let world = wall_world(&model, 0.3);
    let home = model.home();
    let start = down_at(&model, [0.5, -0.3, 0.1], &home);
    let goal = down_at(&model, [0.5, 0.3, 0.1], &start);
    match plan(&problem(&world), &start, &[goal], 2, SEED) {
        Err(e) => {
            assert_eq!(e.samples, 2);
            assert!(e.checks > 0);
        }
        Ok(p) => panic!("a path in two samples: {:?}", p.path),
    }
}

/// A wall across the whole reach with one 400 mm square window: the goal lies behind it,
/// so the only way there is through the window, with the forearm in it (at 320 mm no
/// joint solution of the goal fits: the UR5e's forearm crosses the wall plane at a slant).
#[test]
fn a_path_through_a_narrow_window_is_found() {
    let model = RobotModel::shipped("ur5e").unwrap();
    let mut world = CollisionWorld::new(&model);
    let (x, zc, half_window) = (0.55, 0.3, 0.2);
    for (name, centre, half) in [
        (
            "below",
            [x, 0.0, (zc - half_window - 0.5) / 2.0],
            [0.01, 1.0, (zc - half_window + 0.5) / 2.0],
        ),
        (
            "above",
            [x, 0.0, zc + half_window + 0.75],
            [0.01, 1.0, 0.75],
        ),
        (
            "left",
            [x, -0.5 - half_window, zc],
            [0.01, 0.5, half_window],
        ),
        (
            "right",
            [x, 0.5 + half_window, zc],
            [0.01, 0.5, half_window],
        ),
    ] {
        world
            .add_obstacle(
                name,
                Primitive::Box { half_extents: half },
                pose::from_xyz_rpy(centre, [0.0; 3]),
            )
            .unwrap();
    }
    let forward = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
    let ik = |xyz: [f64; 3], seed: &[f64]| -> Vec<Vec<f64>> {
        match model.ik(&pose::from_xyz_rpy(xyz, forward), &IkOptions::seeded(seed)) {
            IkOutcome::Solved { solutions } => solutions
                .iter()
                .map(|s| s.joints.to_vec())
                .filter(|q| world.first_collision(q, None, &[]).unwrap().is_none())
                .collect(),
            other => panic!("no IK at {xyz:?}: {other:?}"),
        }
    };
    let start = ik([0.3, -0.3, 0.2], &model.home())[0].clone();
    let goals = ik([0.72, 0.0, zc], &start);
    assert!(!goals.is_empty(), "the goal behind the window is reachable");
    let pr = problem(&world);
    for g in &goals {
        assert!(check_path(&pr, &[start.clone(), g.clone()]).is_err());
    }
    let planned = plan(&pr, &start, &goals, DEFAULT_BUDGET, SEED).expect("through the window");
    check_path(&pr, &planned.path).expect("the path is free");
}
