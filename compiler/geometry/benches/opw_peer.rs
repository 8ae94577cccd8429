//! The OPW closed form against its peer, the `rs-opw-kinematics` crate (issue 19; figures in
//! docs/performance.md, "One closed form per family"): the same 10 000 poses of the same
//! models in the same run, all branches per query.
//!
//! Both solvers get the same kinematic parameters, ours (`stdlib/robots/*.json`, converted
//! to the peer's sign convention), so they solve the same problem; before timing, the bench
//! checks on every pose that the peer's solutions contain the generating configuration, and
//! prints how far the peer's own parameter table (where it has the model) puts the flange
//! from ours. Besides criterion's figures it prints the ratio of paired rounds (below).
//!
//! `cargo bench -p robotc-geometry --bench opw_peer`.

use criterion::{criterion_group, criterion_main, Criterion};
use robotc_geometry::rng::SplitMix64;
use robotc_geometry::robot_model::SolverSpec;
use robotc_geometry::{IkOptions, Pose, RobotModel};
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose as PeerPose};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use std::hint::black_box;
use std::time::Instant;

/// Our OPW parameters in the peer's form. Ours map a vendor angle to the solver's as
/// `θ = sign·q + offset`, the peer's as `θ = sign·q − offset`.
fn peer_parameters(m: &RobotModel) -> Parameters {
    let SolverSpec::Opw {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
        offsets_rad,
        signs,
    } = m.info.solver
    else {
        panic!("{} is not an OPW arm", m.info.name);
    };
    Parameters {
        a1,
        a2,
        b,
        c1,
        c2,
        c3,
        c4,
        offsets: offsets_rad.map(|o| -o),
        sign_corrections: signs.map(|s| s as i8),
        dof: 6,
    }
}

/// The peer's own table entry for the model, where it has one.
fn peer_table(name: &str) -> Option<(&'static str, Parameters)> {
    match name {
        "abb_irb1200" => Some(("irb1200_5_90", Parameters::irb1200_5_90())),
        "abb_irb4600" => Some(("irb4600_60_205", Parameters::irb4600_60_205())),
        _ => None,
    }
}

fn peer_pose(p: &Pose) -> PeerPose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    PeerPose::from_parts(
        DVec3::new(t.x, t.y, t.z),
        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn same_angle(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d) < 1e-6
}

fn opw_peer(c: &mut Criterion) {
    for name in ["abb_irb140", "abb_irb1200", "abb_irb4600"] {
        let m = RobotModel::shipped(name).unwrap();
        let mut rng = SplitMix64::new(1);
        let generators: Vec<Vec<f64>> = (0..10_000).map(|_| m.random_joints(&mut rng)).collect();
        let ours: Vec<Pose> = generators.iter().map(|q| m.fk(q).unwrap()).collect();
        let theirs: Vec<PeerPose> = ours.iter().map(peer_pose).collect();
        let peer = OPWKinematics::new(peer_parameters(&m));

        // The same problem: the peer's solutions contain the generator on every pose.
        let recovered = generators
            .iter()
            .zip(&theirs)
            .filter(|(q, p)| {
                peer.inverse(p)
                    .iter()
                    .any(|s| s.iter().zip(q.iter()).all(|(a, b)| same_angle(*a, *b)))
            })
            .count();
        println!(
            "{name}: rs-opw-kinematics with our parameters recovers the generator on {recovered} of {} poses",
            generators.len()
        );
        if let Some((entry, table)) = peer_table(name) {
            let own = OPWKinematics::new(table);
            let worst = generators
                .iter()
                .zip(&theirs)
                .map(|(q, p)| {
                    let f = own.forward(&[q[0], q[1], q[2], q[3], q[4], q[5]]);
                    (f.translation - p.translation).length()
                })
                .fold(0.0f64, f64::max);
            println!(
                "{name}: the peer's table entry {entry} puts the flange up to {:.3} mm from ours",
                worst * 1000.0
            );
        }

        let opts = IkOptions::default();
        // Paired rounds: the two alternate on chunks of 100 poses (0.2–0.5 ms each), so a
        // shift of the shared machine's load falls on both alike; each round covers all
        // 10 000 poses; the best round of each side is taken, and the median of the rounds'
        // ratios.
        // `cargo test --benches` runs this once, unoptimised where the peer is: one round,
        // said to be no measurement.
        let measuring = std::env::args().any(|a| a == "--bench");
        let rounds = if measuring { 15 } else { 1 };
        let (mut best_ours, mut best_peer) = (f64::INFINITY, f64::INFINITY);
        let mut ratios = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            let (mut t_ours, mut t_peer) = (0.0, 0.0);
            for (mine, peers) in ours.chunks(100).zip(theirs.chunks(100)) {
                let t0 = Instant::now();
                for p in mine {
                    black_box(m.ik(black_box(p), &opts));
                }
                t_ours += t0.elapsed().as_secs_f64();
                let t0 = Instant::now();
                for p in peers {
                    black_box(peer.inverse(black_box(p)));
                }
                t_peer += t0.elapsed().as_secs_f64();
            }
            ratios.push(t_peer / t_ours);
            best_ours = best_ours.min(t_ours / ours.len() as f64);
            best_peer = best_peer.min(t_peer / theirs.len() as f64);
        }
        ratios.sort_by(f64::total_cmp);
        println!(
            "{name}: paired rounds, best of {rounds}: robotc {:.3} µs, rs-opw-kinematics {:.3} µs, ratio {:.2}; median ratio of the rounds {:.2}{}",
            best_ours * 1e6,
            best_peer * 1e6,
            best_peer / best_ours,
            ratios[ratios.len() / 2],
            if measuring { "" } else { " (a test run, not a measurement)" }
        );
        let mut i = 0;
        c.bench_function(&format!("opw_peer/robotc/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % ours.len();
                black_box(m.ik(black_box(&ours[i]), &opts))
            })
        });
        let mut j = 0;
        c.bench_function(&format!("opw_peer/rs_opw_kinematics/{name}"), |b| {
            b.iter(|| {
                j = (j + 1) % theirs.len();
                black_box(peer.inverse(black_box(&theirs[j])))
            })
        });
    }
}

criterion_group!(benches, opw_peer);
criterion_main!(benches);
