//! Cross-checks of the shipped robot models against independent DH models, and of the IK
//! solvers against forward kinematics.
//!
//! Sample counts: the statistical tests use a count sized for a debug run (< 60 s on two
//! cores); the full 10 000-pose runs are
//! `ROBOTC_IK_SAMPLES=10000 cargo test --release -p robotc-geometry --test kinematics`.

mod common;

use common::{pose_error, reference, sample_count};
use robotc_geometry::ik::{format_limits, IkOptions, IkOutcome, Unreachable};
use robotc_geometry::rng::SplitMix64;
use robotc_geometry::{pose, Configuration, RobotModel};
use std::f64::consts::{PI, TAU};

/// Every shipped model.
const ROBOTS: [&str; 16] = [
    "ur3e",
    "ur5e",
    "ur10e",
    "ur16e",
    "ur20",
    "ur30",
    "abb_irb120",
    "abb_irb140",
    "abb_irb1200",
    "abb_irb1600",
    "abb_irb2600",
    "abb_irb4600",
    "kuka_iiwa7",
    "kuka_iiwa14",
    "kuka_med7",
    "kuka_med14",
];

fn model(name: &str) -> RobotModel {
    RobotModel::shipped(name).unwrap_or_else(|e| panic!("{e}"))
}

fn check_zero_pose(name: &str, mm: [f64; 3], wxyz: [f64; 4]) {
    let m = model(name);
    let p = m.fk(&vec![0.0; m.dof()]).unwrap();
    let got = pose::position_mm(&p);
    for i in 0..3 {
        assert!(
            (got[i] - mm[i]).abs() < 1e-9,
            "{name}: position {got:?}, expected {mm:?}"
        );
    }
    let q = pose::quaternion_wxyz(&p.rotation);
    for i in 0..4 {
        assert!(
            (q[i] - wxyz[i]).abs() < 1e-12,
            "{name}: quaternion {q:?}, expected {wxyz:?}"
        );
    }
}

#[test]
fn flange_at_all_zero_joints_matches_the_vendor_conventions() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // UR: arm stretched along −x of Base, tool flange facing −y (PolyScope shows
    // X −817.2, Y −232.9, Z 62.8 mm at all-zero joints).
    check_zero_pose("ur5e", [-817.2, -232.9, 62.8], [h, h, 0.0, 0.0]);
    // ABB: tool0 at [515, 0, 712] mm, z out of the flange along +x: q = [0.7071, 0, 0.7071, 0].
    check_zero_pose("abb_irb140", [515.0, 0.0, 712.0], [h, 0.0, h, 0.0]);
    // KUKA: straight up, flange aligned with the base.
    check_zero_pose("kuka_iiwa14", [0.0, 0.0, 1306.0], [1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn forward_kinematics_agrees_with_independent_dh_models() {
    for name in ROBOTS {
        let m = model(name);
        let dh = reference(name);
        let mut rng = SplitMix64::new(11);
        let mut worst = (0.0f64, 0.0f64);
        for _ in 0..sample_count(1000) {
            let q = m.random_joints(&mut rng);
            let (dp, da) = pose_error(&m.fk(&q).unwrap(), &dh.fk(&q));
            worst = (worst.0.max(dp), worst.1.max(da));
        }
        assert!(
            worst.0 < 1e-9 && worst.1 < 1e-9,
            "{name}: worst FK disagreement {worst:?}"
        );
    }
}

/// Angles equal modulo 2π.
fn same_angle(a: f64, b: f64, tol: f64) -> bool {
    let d = (a - b).rem_euclid(TAU);
    d < tol || TAU - d < tol
}

fn closed_form_recovers_generator(name: &str, samples: usize) {
    let m = model(name);
    let dh = reference(name);
    let mut rng = SplitMix64::new(2024);
    let opts = IkOptions::default();
    let (mut recovered, mut tested) = (0, 0);
    let mut failures = Vec::new();
    while tested < samples {
        let q = m.random_joints(&mut rng);
        // At |sin θ5| → 0 the wrist axes 4 and 6 align and only their sum is defined: no
        // solver can recover the generator's split. Such poses are excluded (and rare).
        if q[4].sin().abs() < 1e-6 {
            continue;
        }
        // An S-R-S arm at its redundancy: solved at the generator's arm angle.
        if m.dof() == 7 && [1, 3, 5].iter().any(|&k| q[k].sin().abs() < 1e-6) {
            continue;
        }
        tested += 1;
        let target = m.fk(&q).unwrap();
        let opts = IkOptions {
            arm_angle: m.arm_angle(&q),
            ..opts.clone()
        };
        let out = m.ik(&target, &opts);
        let sols = out.solutions();
        for s in sols {
            assert!(
                m.within_limits(&s.joints, 0.0),
                "{name}: solution out of limits {:?}",
                s.joints
            );
            let (dp, da) = pose_error(&target, &dh.fk(&s.joints));
            assert!(
                dp < 1e-9 && da < 1e-9,
                "{name}: solution off target by {dp} m / {da} rad"
            );
        }
        if sols.iter().any(|s| {
            s.joints
                .iter()
                .zip(&q)
                .all(|(a, b)| same_angle(*a, *b, 1e-7))
        }) {
            recovered += 1;
        } else if failures.len() < 5 {
            failures.push((q.clone(), out.clone()));
        }
    }
    assert_eq!(
        recovered, tested,
        "{name}: generator not recovered for {:?}",
        failures
    );
}

#[test]
fn ur5e_closed_form_recovers_every_generating_configuration() {
    closed_form_recovers_generator("ur5e", sample_count(2000));
}

/// Every shipped model is solved in closed form by its family's solver, which recovers the
/// generating configuration of every random pose (10 000 per model with
/// `ROBOTC_IK_SAMPLES=10000`).
#[test]
fn every_family_recovers_every_generating_configuration() {
    for name in ROBOTS {
        let m = model(name);
        assert!(
            !matches!(
                m.info.solver,
                robotc_geometry::robot_model::SolverSpec::Numeric
            ),
            "{name} has a closed form"
        );
        closed_form_recovers_generator(name, sample_count(500));
    }
}

/// A branch asked for alone (`IkOptions::branch_key`, what a linear move asks from its
/// second sample on) is the full answer's solution of that key, bit for bit, for every key
/// of every shipped family; a key the full answer lacks gives no solution and no proof.
#[test]
fn a_branch_asked_for_alone_is_the_full_answers_branch() {
    for name in ROBOTS {
        let m = model(name);
        let mut rng = SplitMix64::new(77);
        let mut keys_seen = 0;
        for _ in 0..sample_count(200) {
            let q = m.random_joints(&mut rng);
            let target = m.fk(&q).unwrap();
            let seed = m.random_joints(&mut rng);
            // The seed's arm angle, as a linear move's samples are solved.
            let full_opts = IkOptions {
                seed: Some(seed.to_vec()),
                ..IkOptions::default()
            };
            let full = m.ik(&target, &full_opts);
            for key in 0..8u8 {
                let alone = m.ik(
                    &target,
                    &IkOptions {
                        branch_key: Some(key),
                        ..full_opts.clone()
                    },
                );
                let expected: Vec<_> = full
                    .solutions()
                    .iter()
                    .filter(|s| s.branch_key == Some(key))
                    .collect();
                assert!(
                    !matches!(alone, IkOutcome::Unreachable { .. }),
                    "{name}: branch {key} alone gave a proof: {alone:?}"
                );
                // A 7-axis arm's full answer may come from another arm angle than the
                // seed's (when none is in limits there); the branch alone is asked there only.
                let full_psi = full.solutions().first().and_then(|s| s.arm_angle_rad);
                let alone_psi = alone.solutions().first().and_then(|s| s.arm_angle_rad);
                if m.dof() == 7 && !alone.solutions().is_empty() && full_psi != alone_psi {
                    continue;
                }
                if m.dof() == 7 && alone.solutions().is_empty() && !expected.is_empty() {
                    // Only possible when the full answer searched away from the seed's angle.
                    assert_ne!(
                        full_psi,
                        m.arm_angle(&seed),
                        "{name}: branch {key} missing at the seed's arm angle"
                    );
                    continue;
                }
                let got: Vec<_> = alone.solutions().iter().collect();
                assert_eq!(
                    got.len(),
                    expected.len(),
                    "{name}: branch {key}: {alone:?} against {expected:?}"
                );
                for (a, b) in got.iter().zip(&expected) {
                    assert_eq!(a.config, b.config, "{name}: branch {key}");
                    assert!(
                        a.joints
                            .iter()
                            .zip(&b.joints)
                            .all(|(x, y)| x.to_bits() == y.to_bits()),
                        "{name}: branch {key}: {:?} against {:?}",
                        a.joints,
                        b.joints
                    );
                }
                keys_seen += expected.len();
            }
        }
        assert!(keys_seen > 0, "{name}: no branch compared");
    }
}

#[test]
fn irb140_closed_form_recovers_every_generating_configuration() {
    closed_form_recovers_generator("abb_irb140", sample_count(2000));
}

#[test]
fn all_turns_lists_the_exact_generator_of_a_360_degree_robot() {
    let m = model("ur5e");
    let mut rng = SplitMix64::new(5);
    let opts = IkOptions {
        all_turns: true,
        ..IkOptions::default()
    };
    for _ in 0..50 {
        let q = m.random_joints(&mut rng);
        let out = m.ik(&m.fk(&q).unwrap(), &opts);
        assert!(
            out.solutions().iter().any(|s| s
                .joints
                .iter()
                .zip(&q)
                .all(|(a, b)| (a - b).abs() < 1e-7)),
            "generator {q:?} not among {} solutions",
            out.solutions().len()
        );
        // Every in-limit representative: for ±360° joints that is two per angle.
        assert!(out.solutions().len() >= 64);
    }
}

#[test]
fn ur5e_has_eight_distinct_solutions_for_a_generic_pose() {
    let m = model("ur5e");
    let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.4];
    let out = m.ik(&m.fk(&q).unwrap(), &IkOptions::default());
    assert_eq!(out.solutions().len(), 8);
    let configs: std::collections::HashSet<String> = out
        .solutions()
        .iter()
        .map(|s| format!("{:?}", s.config))
        .collect();
    assert_eq!(
        configs.len(),
        8,
        "each branch has its own configuration flags"
    );
}

#[test]
fn irb140_solutions_carry_distinct_cfx() {
    let m = model("abb_irb140");
    let q = [0.2, 0.3, -0.4, 0.5, 0.6, 0.7];
    let out = m.ik(&m.fk(&q).unwrap(), &IkOptions::default());
    let cfx: std::collections::BTreeSet<i32> = out
        .solutions()
        .iter()
        .map(|s| match s.config {
            Configuration::Abb { cfx, .. } => cfx,
            ref c => panic!("wrong configuration kind {c:?}"),
        })
        .collect();
    assert!(out.solutions().len() >= 4);
    assert_eq!(
        cfx.len(),
        out.solutions().len(),
        "cfx tells the branches apart"
    );
    // The generator itself: wrist in front of axis 1 and of the lower arm, axis 5 positive.
    let first = out.best().unwrap();
    assert_eq!(
        first.config,
        Configuration::Abb {
            cf1: 0,
            cf4: 0,
            cf6: 0,
            cfx: 0
        }
    );
}

#[test]
fn numeric_solver_solves_the_iiwa() {
    let m = model("kuka_iiwa14");
    let dh = reference("kuka_iiwa14");
    let samples = sample_count(1000);
    let mut rng = SplitMix64::new(99);
    // The time cap is wall-clock and a debug build is ~30x slower than release: give the
    // debug run the time a release build has within the default cap.
    let opts = IkOptions {
        time_limit: std::time::Duration::from_secs(3),
        ..IkOptions::default()
    };
    let mut solved = 0;
    for _ in 0..samples {
        let q = m.random_joints(&mut rng);
        let target = m.fk(&q).unwrap();
        // The numeric solver, as a user's 7-axis URDF without a closed form gets it.
        if let IkOutcome::Solved { solutions } = m.ik_numeric(&target, &opts) {
            let s = &solutions[0];
            assert!(m.within_limits(&s.joints, 0.0));
            let (dp, da) = pose_error(&target, &dh.fk(&s.joints));
            if dp <= 1e-6 && da <= 1e-6 {
                solved += 1;
            }
        }
    }
    let rate = solved as f64 / samples as f64;
    assert!(
        rate >= 0.999,
        "solved {solved} of {samples} ({:.2} %)",
        rate * 100.0
    );
}

#[test]
fn numeric_solver_agrees_with_closed_form_on_the_ur5e() {
    let m = model("ur5e");
    let mut rng = SplitMix64::new(3);
    for _ in 0..100 {
        let q = m.random_joints(&mut rng);
        let target = m.fk(&q).unwrap();
        let numeric = m.ik_numeric(&target, &IkOptions::default());
        let s = numeric.best().expect("numeric solution");
        // The numeric answer is one of the closed-form branches (same flags, same FK).
        let closed = m.ik(&target, &IkOptions::seeded(&s.joints));
        assert!(closed.solutions().iter().any(|c| c.config == s.config));
    }
}

#[test]
fn redundancy_prefers_the_seed() {
    // The same flange pose from two seeds with different arm angles gives two different,
    // valid solutions, each near its seed: the null-space preference is doing the choosing.
    let m = model("kuka_iiwa14");
    let q = [0.1, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0];
    let target = m.fk(&q).unwrap();
    let seed_a = [0.1, 0.6, 0.5, -1.2, 0.0, 0.9, 0.0];
    let seed_b = [0.1, 0.6, -0.5, -1.2, 0.0, 0.9, 0.0];
    let a = m
        .ik(&target, &IkOptions::seeded(&seed_a))
        .best()
        .unwrap()
        .clone();
    let b = m
        .ik(&target, &IkOptions::seeded(&seed_b))
        .best()
        .unwrap()
        .clone();
    assert!(
        a.joints[2] > 0.05 && b.joints[2] < -0.05,
        "E1 follows the seed: {} vs {}",
        a.joints[2],
        b.joints[2]
    );
    match (a.config, b.config) {
        (Configuration::KukaLbr { e1_rad: ea, .. }, Configuration::KukaLbr { e1_rad: eb, .. }) => {
            assert!(ea > eb)
        }
        other => panic!("wrong configuration kind {other:?}"),
    }
}

#[test]
fn numeric_results_are_deterministic() {
    let m = model("kuka_iiwa14");
    let target = m.fk(&[1.0, -0.5, 0.3, 1.5, -0.2, -1.0, 2.0]).unwrap();
    let a = m.ik(&target, &IkOptions::default());
    let b = m.ik(&target, &IkOptions::default());
    assert_eq!(a, b);
}

fn random_unit(rng: &mut SplitMix64) -> nalgebra::Vector3<f64> {
    loop {
        let v = nalgebra::Vector3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

fn random_rotation(rng: &mut SplitMix64) -> nalgebra::UnitQuaternion<f64> {
    nalgebra::UnitQuaternion::from_scaled_axis(random_unit(rng) * rng.range(0.0, PI))
}

#[test]
fn poses_beyond_the_proven_reach_are_always_rejected() {
    for name in ROBOTS {
        let m = model(name);
        let (centre, bound) = m.reach_sphere();
        let mut rng = SplitMix64::new(17);
        for _ in 0..500 {
            let p = centre + random_unit(&mut rng) * (bound + rng.range(0.001, 1.0));
            let target = robotc_geometry::Pose::from_parts(
                nalgebra::Translation3::from(p),
                random_rotation(&mut rng),
            );
            match m.ik(&target, &IkOptions::default()) {
                // The reach sphere is one proof; a closed-form solver may find a sharper one
                // (the wrist point inside the shoulder cylinder, say) first.
                IkOutcome::Unreachable {
                    reason:
                        Unreachable::OutOfReach {
                            distance_m,
                            reach_m,
                            ..
                        },
                } => {
                    assert!(distance_m > reach_m)
                }
                IkOutcome::Unreachable {
                    reason:
                        Unreachable::TooClose {
                            distance_m, min_m, ..
                        },
                } => assert!(distance_m < min_m),
                other => panic!("{name}: {p:?} should be out of reach, got {other:?}"),
            }
        }
    }
}

#[test]
fn irb140_wrist_centre_below_axis_2_is_rejected_with_the_joint_2_limit() {
    // By construction: a wrist centre 0.60–0.74 m from axis 2 and within 15° of straight
    // below it needs the lower arm to point down, |θ2| ≥ 180° − 15° − 37° − 11° > 110° (the
    // 37° is the largest triangle angle at axis 2 for those distances, the 11° the extra
    // offset of the backward branches), beyond both of joint 2's limits (−90°..110°).
    let m = model("abb_irb140");
    let mut rng = SplitMix64::new(23);
    let mut by_joint_2 = 0;
    for _ in 0..500 {
        let s = rng.range(0.60, 0.74);
        let tilt = rng.range(-15f64, 15.0).to_radians();
        let azimuth = rng.range(-PI, PI);
        // Joint 2 sits 70 mm out from axis 1 in the azimuth direction, 352 mm up.
        let (sa, ca) = azimuth.sin_cos();
        let j2 = nalgebra::Vector3::new(0.07 * ca, 0.07 * sa, 0.352);
        let wc =
            j2 + nalgebra::Vector3::new(s * tilt.sin() * ca, s * tilt.sin() * sa, -s * tilt.cos());
        let rot = random_rotation(&mut rng);
        let flange = wc + rot * nalgebra::Vector3::new(0.0, 0.0, 0.065);
        let target = robotc_geometry::Pose::from_parts(nalgebra::Translation3::from(flange), rot);
        match m.ik(&target, &IkOptions::default()) {
            IkOutcome::Unreachable {
                reason:
                    Unreachable::JointLimit {
                        joint,
                        needed_rad,
                        lower_rad,
                        upper_rad,
                        ..
                    },
            } => {
                // The reported joint (of the branch that misses least) really is outside.
                assert!(needed_rad < lower_rad || needed_rad > upper_rad);
                if joint == 2 {
                    by_joint_2 += 1;
                }
            }
            other => panic!("should be rejected by joint 2's limits: {other:?}"),
        }
    }
    // Most branches miss by joint 2 alone; some miss joint 5 as well, by more.
    assert!(by_joint_2 > 250, "joint 2 named in {by_joint_2} of 500");
}

#[test]
fn ur5e_wrist_inside_the_shoulder_cylinder_is_rejected() {
    // The wrist-1 point must be at least d4 = 133.3 mm from axis 1: closer is unreachable.
    let m = model("ur5e");
    let mut rng = SplitMix64::new(31);
    for _ in 0..200 {
        let rot = random_rotation(&mut rng);
        let r = rng.range(0.0, 0.13);
        let a = rng.range(-PI, PI);
        let wrist = nalgebra::Vector3::new(r * a.cos(), r * a.sin(), rng.range(-0.3, 0.8));
        let flange = wrist + rot * nalgebra::Vector3::new(0.0, 0.0, 0.0996);
        let target = robotc_geometry::Pose::from_parts(nalgebra::Translation3::from(flange), rot);
        assert!(matches!(
            m.ik(&target, &IkOptions::default()),
            IkOutcome::Unreachable {
                reason: Unreachable::TooClose { .. }
            }
        ));
    }
}

#[test]
fn joint_limit_reasons_read_like_the_pendant() {
    let r = Unreachable::JointLimit {
        joint: 5,
        joint_name: "joint_5".into(),
        needed_rad: 131f64.to_radians(),
        lower_rad: -120f64.to_radians(),
        upper_rad: 120f64.to_radians(),
        branches: 1,
    };
    assert_eq!(r.to_string(), "joint 5 would need 131°, its limit is ±120°");
    assert_eq!(
        format_limits(-90f64.to_radians(), 110f64.to_radians()),
        "-90°..110°"
    );
    let far = Unreachable::OutOfReach {
        measured_from: "the axis of joint 1".into(),
        distance_m: 0.905,
        reach_m: 0.81,
    };
    assert_eq!(
        far.to_string(),
        "905 mm from the axis of joint 1, the reach is 810 mm"
    );
}

#[test]
fn jacobian_matches_finite_differences() {
    for name in ROBOTS {
        let m = model(name);
        let mut rng = SplitMix64::new(8);
        for _ in 0..20 {
            let q = m.random_joints(&mut rng);
            let j = m.jacobian(&q).unwrap();
            let p0 = m.fk(&q).unwrap();
            let h = 1e-6;
            for k in 0..m.dof() {
                let mut qh = q.clone();
                qh[k] += h;
                let p1 = m.fk(&qh).unwrap();
                let v = (p1.translation.vector - p0.translation.vector) / h;
                let w = nalgebra::Vector3::from(pose::rotation_vector(
                    &(p1.rotation * p0.rotation.inverse()),
                )) / h;
                for r in 0..3 {
                    assert!(
                        (j[(r, k)] - v[r]).abs() < 1e-5,
                        "{name} linear row {r} col {k}"
                    );
                    assert!(
                        (j[(r + 3, k)] - w[r]).abs() < 1e-5,
                        "{name} angular row {r} col {k}"
                    );
                }
            }
        }
    }
}

#[test]
fn manipulability_vanishes_at_known_singularities() {
    // All-zero joints: UR arm stretched (θ3 = 0) and wrist aligned; IRB 140 wrist straight
    // (θ5 = 0); iiwa straight up. Home poses are well away from them.
    for name in ROBOTS {
        let m = model(name);
        let zero = m.manipulability(&vec![0.0; m.dof()]).unwrap();
        let home = m.manipulability(&m.home()).unwrap();
        assert!(zero < 1e-9, "{name}: {zero}");
        assert!(
            home > 10.0 * m.info.singularity_manipulability,
            "{name}: home {home}"
        );
    }
}

#[test]
fn manipulability_thresholds_are_sane() {
    // Each model's singularity threshold is about 5 % of its median manipulability over
    // random configurations (between 1 % and 15 %, so it neither flags ordinary poses nor
    // misses real singularities).
    for name in ROBOTS {
        let m = model(name);
        let mut rng = SplitMix64::new(4);
        let mut v: Vec<f64> = (0..2000)
            .map(|_| m.manipulability(&m.random_joints(&mut rng)).unwrap())
            .collect();
        v.sort_by(f64::total_cmp);
        let median = v[v.len() / 2];
        let ratio = m.info.singularity_manipulability / median;
        assert!(
            (0.01..=0.15).contains(&ratio),
            "{name}: threshold {} vs median {median} (ratio {ratio})",
            m.info.singularity_manipulability
        );
    }
}

#[test]
fn nearest_solution_minimises_joint_travel() {
    let m = model("abb_irb140");
    let q = [0.2, 0.3, -0.4, 0.5, 0.6, 0.7];
    let out = m.ik(&m.fk(&q).unwrap(), &IkOptions::default());
    let near = robotc_geometry::nearest_solution(out.solutions(), &q).unwrap();
    assert!(near.travel_from(&q) < 1e-9);
    let other_seed = out
        .solutions()
        .iter()
        .max_by(|a, b| a.travel_from(&q).total_cmp(&b.travel_from(&q)))
        .unwrap();
    let near2 = robotc_geometry::nearest_solution(out.solutions(), &other_seed.joints).unwrap();
    assert_eq!(near2, other_seed);
}

#[test]
fn wrong_joint_vectors_are_errors_not_panics() {
    let m = model("ur5e");
    assert!(m.fk(&[0.0; 5]).is_err());
    assert!(m.fk(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]).is_err());
    assert!(m.jacobian(&[0.0; 7]).is_err());
}
