//! The verified-move memo (`path::memo`): a remembered answer is the answer computed, and a
//! query that differs in anything its answer depends on is computed again.

use robotc_geometry::collision::{LinkShape, Obstacles, Primitive};
use robotc_geometry::path::memo::PathMemo;
use robotc_geometry::rng::SplitMix64;
use robotc_geometry::{
    check_linear_move_collision_free, check_linear_move_collision_free_after,
    interpolate_joint_move, pose, Attached, CollisionWorld, LastLinear, LinearMoveOptions, PartId,
    Pose, RobotModel, ToolModel,
};

fn shifted(p: &Pose, dx: f64, dy: f64, dz: f64) -> Pose {
    let mut q = *p;
    q.translation.vector += nalgebra::Vector3::new(dx, dy, dz);
    q
}

fn block(half: f64) -> Attached {
    Attached {
        name: "block".into(),
        shapes: vec![LinkShape {
            name: "block".into(),
            primitive: Primitive::Box {
                half_extents: [half; 3],
            },
            pose: pose::from_xyz_rpy([0.0, 0.0, 0.17], [0.0; 3]),
        }],
    }
}

/// The world of `set` with the pneumatic gripper on the flange, and the linear-move
/// options of its TCP.
fn gripper_world<'m>(
    m: &'m RobotModel,
    set: &'m Obstacles,
    tool: &ToolModel,
) -> (CollisionWorld<'m>, LinearMoveOptions) {
    let mut world = CollisionWorld::with_obstacles(m, set);
    world.set_tool(&tool.attached("gripper"));
    let opts = LinearMoveOptions {
        tcp: tool.tcp,
        ..LinearMoveOptions::default()
    };
    (world, opts)
}

/// A random cell of boxes and spheres around the robot, as a kept obstacle set.
fn random_obstacles(rng: &mut SplitMix64, n: usize) -> Obstacles {
    let mut set = Obstacles::new();
    for i in 0..n {
        let at = pose::from_xyz_rpy(
            [
                rng.range(-0.9, 0.9),
                rng.range(-0.9, 0.9),
                rng.range(-0.2, 0.9),
            ],
            [rng.range(-3.0, 3.0), 0.0, 0.0],
        );
        let prim = if i % 2 == 0 {
            Primitive::Box {
                half_extents: [rng.range(0.01, 0.08), rng.range(0.01, 0.08), 0.02],
            }
        } else {
            Primitive::Sphere {
                radius: rng.range(0.01, 0.06),
            }
        };
        set.place(i, i as u64, &format!("o{i}"), || prim, at)
            .unwrap();
    }
    set
}

/// With the memo open, every linear move and joint path of random worlds gets the answer
/// it gets without it — the first time (computed and remembered) and the second (from the
/// memo) — and the second time of each clear one is a hit.
#[test]
fn a_remembered_answer_is_the_answer_computed() {
    let mut rng = SplitMix64::new(25);
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let (mut clear, mut blocked) = (0, 0);
    for name in ["abb_irb140", "ur5e", "kuka_iiwa14"] {
        let m = RobotModel::shipped(name).unwrap();
        for w in 0..12 {
            let set = random_obstacles(&mut rng, 6 + w);
            let (world, opts) = gripper_world(&m, &set, &tool);
            let start = m.home();
            let from = m.fk(&start).unwrap() * tool.tcp;
            let to = shifted(
                &from,
                rng.range(-0.15, 0.15),
                rng.range(-0.15, 0.15),
                rng.range(-0.15, 0.05),
            );
            let end = m.random_joints(&mut rng);
            let held = (w % 2 == 0).then(|| block(0.02));
            let ignore = [(PartId::Tool, PartId::Obstacle(0))];
            let joint = interpolate_joint_move(&m, &start, &end, 1f64.to_radians()).unwrap();
            // Both queries: the linear move, and the joint path's first collision.
            let ask = || {
                let line = check_linear_move_collision_free(
                    &world,
                    &start,
                    &to,
                    &opts,
                    held.as_ref(),
                    &ignore,
                );
                let along = world
                    .first_collision_along(&joint.samples, held.as_ref(), &ignore)
                    .unwrap();
                (line, along)
            };
            let (fresh_line, fresh_joint) = ask();
            let memo = PathMemo::open();
            for round in 0..2 {
                let hits = memo.hits();
                let (line, along) = ask();
                assert_eq!(line, fresh_line, "{name}, world {w}, round {round}");
                assert_eq!(along, fresh_joint, "{name}, world {w}, round {round}");
                let expected = match round {
                    0 => 0,
                    _ => usize::from(line.is_ok()) + usize::from(along.is_none()),
                };
                assert_eq!(memo.hits() - hits, expected, "{name}, world {w}");
            }
            clear += usize::from(fresh_line.is_ok()) + usize::from(fresh_joint.is_none());
            blocked += usize::from(fresh_line.is_err()) + usize::from(fresh_joint.is_some());
        }
    }
    // Both kinds of answer were compared.
    assert!(
        clear >= 10 && blocked >= 10,
        "{clear} clear, {blocked} blocked"
    );
}

/// A move proven clear, then asked again with one thing changed — an obstacle moved into
/// its way, a bit of the start, the target, the tool, the held object, the allowed contacts
/// or the robot — is not answered from the memo.
#[test]
fn a_query_that_differs_in_anything_is_computed_again() {
    let m = RobotModel::shipped("abb_irb140").unwrap();
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let start = m.home();
    let from = m.fk(&start).unwrap() * tool.tcp;
    let to = shifted(&from, 0.0, 0.2, 0.0);
    let opts = LinearMoveOptions {
        tcp: tool.tcp,
        ..LinearMoveOptions::default()
    };
    let mut set = Obstacles::new();
    let far = pose::from_xyz_rpy([-0.8, -0.8, 0.0], [0.0; 3]);
    let post = || Primitive::Cylinder {
        radius: 0.02,
        half_length: 0.3,
    };
    set.place(0, 0, "post", post, far).unwrap();
    let memo = PathMemo::open();
    let ask = |set: &Obstacles,
               start: &[f64],
               to: &Pose,
               tool_half: Option<f64>,
               held: Option<&Attached>,
               ignore: &[(PartId, PartId)],
               model: &RobotModel| {
        let mut world = CollisionWorld::with_obstacles(model, set);
        match tool_half {
            Some(h) => world.set_tool(&Attached {
                name: "gripper".into(),
                shapes: vec![LinkShape {
                    name: "body".into(),
                    primitive: Primitive::Box {
                        half_extents: [h; 3],
                    },
                    pose: Pose::identity(),
                }],
            }),
            None => world.set_tool(&tool.attached("gripper")),
        }
        let before = memo.hits();
        let r = check_linear_move_collision_free(&world, start, to, &opts, held, ignore);
        (r.is_ok(), memo.hits() - before)
    };
    let held = block(0.02);
    let base = |set: &Obstacles| ask(set, &start, &to, None, Some(&held), &[], &m);
    assert_eq!(base(&set), (true, 0), "computed");
    assert_eq!(base(&set), (true, 1), "remembered");

    // The post moved onto the path: computed again, and blocked.
    let mut moved = set.clone();
    let on_path = pose::from_xyz_rpy(
        [
            from.translation.x,
            from.translation.y + 0.1,
            from.translation.z,
        ],
        [0.0; 3],
    );
    moved.place(0, 0, "post", post, on_path).unwrap();
    assert_eq!(base(&moved), (false, 0), "an obstacle in the way");
    // The same post in another slot (what the allowed contacts name) is another world.
    let mut other_slot = Obstacles::new();
    other_slot.place(1, 1, "post", post, far).unwrap();
    assert_eq!(base(&other_slot).1, 0, "another slot");
    // The start one bit off.
    let mut nudged = start.clone();
    nudged[0] = f64::from_bits(nudged[0].to_bits() + 1);
    assert_eq!(
        ask(&set, &nudged, &to, None, Some(&held), &[], &m).1,
        0,
        "start"
    );
    // The target one bit off.
    let mut to2 = to;
    to2.translation.x = f64::from_bits(to2.translation.x.to_bits() + 1);
    assert_eq!(
        ask(&set, &start, &to2, None, Some(&held), &[], &m).1,
        0,
        "target"
    );
    // Another tool, another held object, nothing held, an allowed contact.
    assert_eq!(
        ask(&set, &start, &to, Some(0.03), Some(&held), &[], &m).1,
        0,
        "tool"
    );
    let bigger = block(0.021);
    assert_eq!(
        ask(&set, &start, &to, None, Some(&bigger), &[], &m).1,
        0,
        "held"
    );
    assert_eq!(
        ask(&set, &start, &to, None, None, &[], &m).1,
        0,
        "nothing held"
    );
    let allow = [(PartId::Held, PartId::Obstacle(0))];
    assert_eq!(
        ask(&set, &start, &to, None, Some(&held), &allow, &m).1,
        0,
        "allowed"
    );
    // Another robot of the same joint count.
    let other = RobotModel::shipped("abb_irb120").unwrap();
    assert_eq!(
        ask(&set, &start, &to, None, Some(&held), &[], &other).1,
        0,
        "robot"
    );
    // And the original query is still remembered.
    assert_eq!(base(&set), (true, 1), "remembered still");
}

/// A set's digest is what it holds where, however it got there: placing in another order,
/// moving an obstacle away and back, clearing and truncating give the digest of a set
/// built directly; a name is not part of it.
#[test]
fn an_obstacle_sets_digest_is_its_content() {
    let a = pose::from_xyz_rpy([0.5, 0.0, 0.1], [0.0; 3]);
    let b = pose::from_xyz_rpy([0.0, 0.5, 0.1], [0.1, 0.0, 0.0]);
    let cube = || Primitive::Box {
        half_extents: [0.05; 3],
    };
    let ball = || Primitive::Sphere { radius: 0.04 };
    let mut direct = Obstacles::new();
    direct.place(0, 0, "cube", cube, a).unwrap();
    direct.place(1, 1, "ball", ball, b).unwrap();

    let mut other_order = Obstacles::new();
    other_order.place(1, 1, "a ball", ball, b).unwrap();
    other_order.place(0, 0, "a cube", cube, a).unwrap();
    assert_eq!(other_order.digest(), direct.digest());

    let mut moved_back = direct.clone();
    moved_back.place(0, 0, "cube", cube, b).unwrap();
    assert_ne!(moved_back.digest(), direct.digest());
    moved_back.place(0, 0, "cube", cube, a).unwrap();
    assert_eq!(moved_back.digest(), direct.digest());

    let mut grown = direct.clone();
    grown.place(2, 2, "extra", ball, a).unwrap();
    assert_ne!(grown.digest(), direct.digest());
    grown.clear(2);
    assert_eq!(grown.digest(), direct.digest());
    grown.place(3, 3, "extra", ball, a).unwrap();
    grown.truncate(2);
    assert_eq!(grown.digest(), direct.digest());

    // The same solids in swapped slots are another set.
    let mut swapped = Obstacles::new();
    swapped.place(0, 0, "ball", ball, b).unwrap();
    swapped.place(1, 1, "cube", cube, a).unwrap();
    assert_ne!(swapped.digest(), direct.digest());
    assert_ne!(Obstacles::new().digest(), direct.digest());
}

/// Two loads of one model have one digest; models that differ do not.
#[test]
fn a_models_digest_is_its_content() {
    let a = RobotModel::shipped("ur5e").unwrap();
    let b = RobotModel::shipped("ur5e").unwrap();
    assert_eq!(a.digest(), b.digest());
    for other in ["ur10e", "ur3e", "ur16e"] {
        assert_ne!(
            RobotModel::shipped(other).unwrap().digest(),
            a.digest(),
            "{other}"
        );
    }
}

/// A linear move straight back along the last one (a retract after the move down to a
/// grasp) takes that move's joint samples reversed, bit for bit, and answers as a fresh
/// check of the move back does: clear or blocked alike (what is held is queried again),
/// the same failure, and an end within 1e-9 rad of the fresh check's. A move that does not
/// go back to within 1e-9 of where the last one began is computed afresh.
#[test]
fn a_move_straight_back_is_the_last_one_reversed_and_answers_as_a_fresh_check() {
    let mut rng = SplitMix64::new(41);
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let (mut reversed, mut blocked) = (0, 0);
    for name in ["abb_irb140", "ur5e", "kuka_iiwa14"] {
        let m = RobotModel::shipped(name).unwrap();
        for w in 0..16 {
            let mut set = random_obstacles(&mut rng, 6 + w);
            let start = m.home();
            let from = m.fk(&start).unwrap() * tool.tcp;
            let to = shifted(
                &from,
                rng.range(-0.1, 0.1),
                rng.range(-0.1, 0.1),
                rng.range(-0.15, -0.05),
            );
            if w % 4 == 2 {
                // A pin beside the gripper's jaws at the start, where a held block ends
                // the way back (the block is held in the flange's frame).
                let pin = || Primitive::Sphere { radius: 0.01 };
                let flange = m.fk(&start).unwrap();
                let at = flange * pose::from_xyz_rpy([0.0, 0.08, 0.17], [0.0; 3]);
                set.place(100, 100, "pin", pin, at).unwrap();
            }
            let (world, opts) = gripper_world(&m, &set, &tool);
            let ignore = [(PartId::Tool, PartId::Obstacle(0))];
            let mut last = LastLinear::default();
            let Ok(down) = check_linear_move_collision_free_after(
                &world, &start, &to, &opts, None, &ignore, &mut last,
            ) else {
                continue;
            };
            let end = down.samples.last().unwrap().clone();
            // Going back up with a block in the gripper on every other world.
            let held = (w % 2 == 0).then(|| block(0.1));
            let mut kept = last.clone();
            let back = check_linear_move_collision_free_after(
                &world,
                &end,
                &from,
                &opts,
                held.as_ref(),
                &ignore,
                &mut kept,
            );
            let fresh = check_linear_move_collision_free(
                &world,
                &end,
                &from,
                &opts,
                held.as_ref(),
                &ignore,
            );
            assert_eq!(back.is_ok(), fresh.is_ok(), "{name}, world {w}");
            match (&back, &fresh) {
                (Ok(back), Ok(fresh)) => {
                    let mut expected = down.samples.clone();
                    expected.reverse();
                    assert_eq!(
                        back.samples, expected,
                        "{name}, world {w}: not the way down reversed"
                    );
                    let n = back.samples.len();
                    assert_eq!(back.fractions[0], 0.0);
                    assert_eq!(back.fractions[n - 1], 1.0);
                    for (a, b) in back.samples[n - 1]
                        .iter()
                        .zip(fresh.samples.last().unwrap())
                    {
                        assert!(
                            (a - b).abs() < 1e-9,
                            "{name}, world {w}: end {a} against {b}"
                        );
                    }
                    for (q, f) in back.samples.iter().zip(&back.flanges) {
                        assert_eq!(m.fk(q).unwrap(), *f, "{name}, world {w}");
                    }
                    reversed += 1;
                }
                (Err(back), Err(fresh)) => {
                    assert_eq!(back, fresh, "{name}, world {w}");
                    blocked += 1;
                }
                _ => unreachable!(),
            }
            // Not quite back (1 µm short): computed afresh, the fresh answer to the bit.
            let short = shifted(&from, 0.0, 0.0, -1e-6);
            let mut kept = last.clone();
            let near = check_linear_move_collision_free_after(
                &world, &end, &short, &opts, None, &ignore, &mut kept,
            );
            let fresh =
                check_linear_move_collision_free(&world, &end, &short, &opts, None, &ignore);
            assert_eq!(near, fresh, "{name}, world {w}");
            // Nor from another start, bit for bit.
            let mut nudged = end.clone();
            nudged[0] = f64::from_bits(nudged[0].to_bits() + 1);
            let mut kept = last.clone();
            let other = check_linear_move_collision_free_after(
                &world, &nudged, &from, &opts, None, &ignore, &mut kept,
            );
            let fresh =
                check_linear_move_collision_free(&world, &nudged, &from, &opts, None, &ignore);
            assert_eq!(other, fresh, "{name}, world {w}");
            // Nor with other options (samples 2 mm apart, not 1 mm).
            let coarser = LinearMoveOptions {
                max_step_m: 0.002,
                ..opts.clone()
            };
            let mut kept = last.clone();
            let other = check_linear_move_collision_free_after(
                &world, &end, &from, &coarser, None, &ignore, &mut kept,
            );
            let fresh =
                check_linear_move_collision_free(&world, &end, &from, &coarser, None, &ignore);
            assert_eq!(other, fresh, "{name}, world {w}: other options");
        }
    }
    assert!(
        reversed >= 10 && blocked >= 3,
        "{reversed} reversed, {blocked} blocked"
    );
}
