//! A fixed kinematics workload for instruction-count profiling (docs/performance.md,
//! "Kinematics"): `valgrind --tool=callgrind target/release/examples/kin_profile WHAT`,
//! where WHAT is a shipped model's name (1000 closed-form queries, an S-R-S arm at the
//! generating configuration's arm angle, as `benches/kinematics.rs`), `iiwa` (1000 numeric
//! solves from home) or `linear` (one verified 1 m linear move); an optional second argument
//! N repeats the query part N times (N = 0 measures the set-up alone, to subtract).
//! Instruction counts do not depend on machine load, so they compare two builds where
//! wall-clock timings cannot.

use robotc_geometry::collision::Primitive;
use robotc_geometry::rng::SplitMix64;
use robotc_geometry::{
    check_linear_move_collision_free, pose, CollisionWorld, IkOptions, Pose, RobotModel, ToolModel,
};
use std::hint::black_box;

fn random_targets(m: &RobotModel, n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let q = m.random_joints(&mut rng);
            m.fk(&q).unwrap()
        })
        .collect()
}

fn linear(n: usize) {
    let m = RobotModel::shipped("abb_irb140").unwrap();
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let mut world = CollisionWorld::new(&m);
    world.set_tool(&tool.attached("gripper"));
    let boxes = [
        ("table", [0.4, 0.8, 0.02], [0.55, 0.0, -0.02]),
        ("palette", [0.12, 0.12, 0.01], [0.45, -0.12, 0.01]),
        ("shelf", [0.2, 0.1, 0.3], [-0.4, 0.5, 0.3]),
    ];
    for (name, half_extents, xyz) in boxes {
        world
            .add_obstacle(
                name,
                Primitive::Box { half_extents },
                pose::from_xyz_rpy(xyz, [0.0; 3]),
            )
            .unwrap();
    }
    let opts = robotc_geometry::LinearMoveOptions {
        tcp: tool.tcp,
        ..Default::default()
    };
    let down = nalgebra::UnitQuaternion::from_axis_angle(
        &nalgebra::Vector3::y_axis(),
        std::f64::consts::PI,
    );
    let from = Pose::from_parts(nalgebra::Translation3::new(0.45, -0.5, 0.25), down);
    let to = Pose::from_parts(nalgebra::Translation3::new(0.45, 0.5, 0.25), down);
    let start = m
        .ik(&(from * tool.tcp.inverse()), &IkOptions::default())
        .best()
        .unwrap()
        .joints
        .clone();
    for _ in 0..n {
        let path = check_linear_move_collision_free(&world, &start, &to, &opts, None, &[]);
        assert_eq!(black_box(path).unwrap().samples.len(), 1001);
    }
}

fn main() {
    let what = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "ur5e".to_string());
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    match what.as_str() {
        "linear" => linear(n),
        "iiwa" => {
            let m = RobotModel::shipped("kuka_iiwa14").unwrap();
            let opts = IkOptions::default();
            let targets = random_targets(&m, 1000, 7);
            for _ in 0..n {
                for t in &targets {
                    black_box(m.ik(t, &opts));
                }
            }
        }
        name => {
            // As the closed-form benchmark: an S-R-S arm at the generator's arm angle.
            let m = RobotModel::shipped(name).unwrap();
            let mut rng = SplitMix64::new(1);
            let queries: Vec<(Pose, IkOptions)> = (0..1000)
                .map(|_| {
                    let q = m.random_joints(&mut rng);
                    let opts = IkOptions {
                        arm_angle: m.arm_angle(&q),
                        ..IkOptions::default()
                    };
                    (m.fk(&q).unwrap(), opts)
                })
                .collect();
            for _ in 0..n {
                for (t, opts) in &queries {
                    black_box(m.ik(t, opts));
                }
            }
        }
    }
}
