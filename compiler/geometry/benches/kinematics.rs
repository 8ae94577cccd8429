//! Kinematics benchmarks (figures in docs/performance.md, "Kinematics").
//!
//! `cargo bench -p robotc-geometry` runs them. Besides criterion's medians, the numeric-IK
//! benchmark prints a per-solve latency distribution (median, p95, max) and success rate,
//! because criterion reports batch statistics, not per-call percentiles.

use criterion::{criterion_group, criterion_main, Criterion};
use robotc_geometry::collision::Primitive;
use robotc_geometry::rng::SplitMix64;
use robotc_geometry::{
    check_linear_move_collision_free, pose, CollisionWorld, IkOptions, IkOutcome,
    LinearMoveOptions, Pose, RobotModel, ToolModel,
};
use std::hint::black_box;
use std::time::Instant;

fn random_targets(m: &RobotModel, n: usize, seed: u64) -> Vec<(Vec<f64>, Pose)> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let q = m.random_joints(&mut rng);
            let p = m.fk(&q).unwrap();
            (q, p)
        })
        .collect()
}

fn closed_form(c: &mut Criterion) {
    // One model per family and size: the UR family, the OPW family, and the S-R-S family
    // at one arm angle (the generator's, so one closed-form solve per query).
    for name in ["ur5e", "ur10e", "abb_irb140", "abb_irb4600", "kuka_iiwa14"] {
        let m = RobotModel::shipped(name).unwrap();
        let targets = random_targets(&m, 10_000, 1);
        let opts: Vec<IkOptions> = targets
            .iter()
            .map(|(q, _)| IkOptions {
                arm_angle: m.arm_angle(q),
                ..IkOptions::default()
            })
            .collect();
        let mut i = 0;
        c.bench_function(&format!("ik_closed_form_all_branches/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % targets.len();
                black_box(m.ik(black_box(&targets[i].1), &opts[i]))
            })
        });
    }
}

fn latency_report(
    label: &str,
    m: &RobotModel,
    targets: &[(Vec<f64>, Pose)],
    mut opts_for: impl FnMut(&[f64]) -> IkOptions,
) {
    let mut times = Vec::with_capacity(targets.len());
    let mut solved = 0;
    for (q, p) in targets {
        let opts = opts_for(q);
        let t0 = Instant::now();
        let out = m.ik(p, &opts);
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        if matches!(out, IkOutcome::Solved { .. }) {
            solved += 1;
        }
    }
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| times[((times.len() as f64 * p) as usize).min(times.len() - 1)];
    println!(
        "{label}: {} solves, solved {:.2} %, median {:.2} µs, p95 {:.2} µs, p99 {:.2} µs, max {:.1} µs",
        times.len(),
        100.0 * solved as f64 / times.len() as f64,
        pct(0.5),
        pct(0.95),
        pct(0.99),
        times[times.len() - 1]
    );
}

fn numeric(c: &mut Criterion) {
    // A user's URDF (the LBR's chain without its metadata: no closed form).
    let m = RobotModel::from_urdf_str(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../stdlib/robots/kuka_iiwa14.urdf"
    )))
    .unwrap();
    let targets = random_targets(&m, 10_000, 7);
    // Cold: every solve starts from the model's home, whatever the target.
    latency_report("ik_numeric/user_urdf_7r/from_home", &m, &targets, |_| {
        IkOptions::default()
    });
    // Warm: the seed is the generating configuration perturbed by up to ±0.2 rad per joint,
    // the situation of a path or a neighbouring target.
    let mut rng = SplitMix64::new(8);
    let perturbed: Vec<Vec<f64>> = targets
        .iter()
        .map(|(q, _)| q.iter().map(|v| v + rng.range(-0.2, 0.2)).collect())
        .collect();
    let mut k = 0;
    latency_report(
        "ik_numeric/user_urdf_7r/seeded_nearby",
        &m,
        &targets,
        |_| {
            k += 1;
            IkOptions::seeded(&perturbed[k - 1])
        },
    );
    let opts = IkOptions::default();
    let mut i = 0;
    c.bench_function("ik_numeric/user_urdf_7r/from_home", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(m.ik(black_box(&targets[i].1), &opts))
        })
    });
    let mut j = 0;
    let seeded: Vec<IkOptions> = perturbed
        .iter()
        .take(1000)
        .map(|s| IkOptions::seeded(s))
        .collect();
    c.bench_function("ik_numeric/user_urdf_7r/seeded_nearby", |b| {
        b.iter(|| {
            j = (j + 1) % seeded.len();
            black_box(m.ik(black_box(&targets[j].1), &seeded[j]))
        })
    });
}

fn linear_move(c: &mut Criterion) {
    // The palette cell's arm (IRB 140) and one model of each other family (the UR5e's
    // offset wrist, the LBR iiwa 14's S-R-S arm at its arm angle), each with the pneumatic
    // gripper, a table and a palette. A 1 m straight TCP move (1000 samples at 1 mm), IK
    // and collisions at every sample.
    for robot in ["abb_irb140", "ur5e", "kuka_iiwa14"] {
        linear_move_of(c, robot);
    }
}

fn linear_move_of(c: &mut Criterion, robot: &str) {
    let m = RobotModel::shipped(robot).unwrap();
    let tool = ToolModel::shipped("pneumatic_gripper").unwrap();
    let mut world = CollisionWorld::new(&m);
    world.set_tool(&tool.attached("gripper"));
    world
        .add_obstacle(
            "table",
            Primitive::Box {
                half_extents: [0.4, 0.8, 0.02],
            },
            pose::from_xyz_rpy([0.55, 0.0, -0.02], [0.0; 3]),
        )
        .unwrap();
    world
        .add_obstacle(
            "palette",
            Primitive::Box {
                half_extents: [0.12, 0.12, 0.01],
            },
            pose::from_xyz_rpy([0.45, -0.12, 0.01], [0.0; 3]),
        )
        .unwrap();
    world
        .add_obstacle(
            "shelf",
            Primitive::Box {
                half_extents: [0.2, 0.1, 0.3],
            },
            pose::from_xyz_rpy([-0.4, 0.5, 0.3], [0.0; 3]),
        )
        .unwrap();
    let opts = LinearMoveOptions {
        tcp: tool.tcp,
        ..LinearMoveOptions::default()
    };
    // TCP pointing down, from (450, −500, 250) mm to (450, 500, 250) mm.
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
    let path = check_linear_move_collision_free(&world, &start, &to, &opts, None, &[])
        .unwrap_or_else(|e| panic!("the benchmark move must be valid on {robot}: {e}"));
    assert_eq!(path.samples.len(), 1001);
    c.bench_function(&format!("linear_move_1m_verified/{robot}"), |b| {
        b.iter(|| {
            black_box(check_linear_move_collision_free(
                &world,
                black_box(&start),
                &to,
                &opts,
                None,
                &[],
            ))
        })
    });
}

criterion_group!(benches, closed_form, numeric, linear_move);
criterion_main!(benches);
