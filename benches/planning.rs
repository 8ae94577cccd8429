//! The motion planner (docs/planning.md) on six kinds of scene per robot family — a table
//! with a wall between pick and place, a shelf with dividers, two bins, an overhead beam
//! over a low wall, a narrow window in a wall, a cluttered table — 100 blocked queries
//! each (the direct joint move collides; start and goal are free). It prints, per family
//! and scene, the success rate within the default budget, the median and 95th percentile
//! of the planning time per query, and the path quality (median ratio of the path's cost
//! to the best of 20 runs with other seeds and a 20× budget, over the first 20 queries
//! of each scene), beside the same figures of
//! a peer: the `rrt` crate's RRT-Connect (`dual_rrt_connect` + `smooth_path`) over the
//! same collision check. Then criterion times the first query of each scene.
//!
//! `ROBOTC_PLANNING_BENCH=quick` (or a run without `--bench`: `cargo test --benches`) runs 10
//! queries per scene and no quality runs; `ROBOTC_PLANNING_BENCH=one` plans the first
//! query of every scene once each (for callgrind instruction counts).
//! `ROBOTC_PLANNING_SOLVABLE=1` plans every failed query again with five other seeds and 20×
//! the budget, and says how many of the failed no run solves. `ROBOTC_PLANNING_SCENE=narrow`
//! measures the scenes whose name holds that word only (here the narrow passage).

use criterion::Criterion;
use robotc_geometry::ik::{IkOptions, IkOutcome};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::rng::SplitMix64;
use robotc_geometry::{CollisionWorld, Primitive, RobotModel, ToolModel};
use robotc_verify::planning::{self, Problem};
use std::time::Instant;

/// The queries per scene whose path quality is measured (each costs 20 more plans), unless
/// `ROBOTC_PLANNING_QUALITY` says how many.
const QUALITY_QUERIES: usize = 20;

/// One robot of each kinematic family (docs/robots.md).
const FAMILIES: &[(&str, &str)] = &[
    ("UR (offset wrist)", "ur5e"),
    ("OPW (ABB)", "abb_irb1200"),
    ("S-R-S (LBR iiwa)", "kuka_iiwa14"),
];

/// A box: centre and half extents (m, base frame), before scaling by the robot's reach.
type BoxSpec = ([f64; 3], [f64; 3]);

struct Scene {
    name: &'static str,
    obstacles: Vec<(String, BoxSpec)>,
    /// Where the TCP starts and ends (boxes of positions).
    from: BoxSpec,
    to: BoxSpec,
    /// The TCP's orientation at both ends (rpy).
    rpy: [f64; 3],
}

fn b(name: &str, centre: [f64; 3], half: [f64; 3]) -> (String, BoxSpec) {
    (name.to_string(), (centre, half))
}

/// The six scenes for an arm of reach about 0.85 m; `robot_scene` scales them.
fn scenes() -> Vec<Scene> {
    let down = [std::f64::consts::PI, 0.0, 0.0];
    let table = b("table", [0.6, 0.0, -0.02], [0.25, 0.45, 0.02]);
    let mut out = Vec::new();
    out.push(Scene {
        name: "table with a wall",
        obstacles: vec![
            table.clone(),
            b("wall", [0.6, 0.0, 0.15], [0.2, 0.02, 0.15]),
        ],
        from: ([0.55, -0.25, 0.2], [0.08, 0.06, 0.05]),
        to: ([0.55, 0.25, 0.2], [0.08, 0.06, 0.05]),
        rpy: down,
    });
    // Three compartments side by side, open toward the robot (−x); the TCP reaches in
    // horizontally.
    let shelf_x = 0.65;
    out.push(Scene {
        name: "shelf with dividers",
        obstacles: vec![
            b("bottom", [shelf_x, 0.0, 0.18], [0.12, 0.36, 0.01]),
            b("board", [shelf_x, 0.0, 0.5], [0.12, 0.36, 0.01]),
            b("back", [shelf_x + 0.13, 0.0, 0.34], [0.01, 0.36, 0.17]),
            b("divider1", [shelf_x, -0.12, 0.34], [0.12, 0.01, 0.15]),
            b("divider2", [shelf_x, 0.12, 0.34], [0.12, 0.01, 0.15]),
        ],
        from: ([shelf_x - 0.02, -0.24, 0.34], [0.03, 0.04, 0.04]),
        to: ([shelf_x - 0.02, 0.24, 0.34], [0.03, 0.04, 0.04]),
        rpy: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
    });
    let bin = |name: &str, y: f64| {
        let (x, h, r) = (0.55, 0.1, 0.13);
        vec![
            b(&format!("{name} wall -x"), [x - r, y, h], [0.01, r, h]),
            b(&format!("{name} wall +x"), [x + r, y, h], [0.01, r, h]),
            b(&format!("{name} wall -y"), [x, y - r, h], [r, 0.01, h]),
            b(&format!("{name} wall +y"), [x, y + r, h], [r, 0.01, h]),
        ]
    };
    let mut bins = vec![table.clone()];
    bins.extend(bin("bin1", -0.25));
    bins.extend(bin("bin2", 0.25));
    out.push(Scene {
        name: "bins",
        obstacles: bins,
        from: ([0.55, -0.25, 0.22], [0.04, 0.04, 0.03]),
        to: ([0.55, 0.25, 0.22], [0.04, 0.04, 0.03]),
        rpy: down,
    });
    out.push(Scene {
        name: "overhead beam",
        obstacles: vec![
            table.clone(),
            b("low wall", [0.6, 0.0, 0.08], [0.25, 0.02, 0.08]),
            b("beam", [0.6, 0.0, 0.55], [0.3, 0.04, 0.04]),
        ],
        from: ([0.55, -0.25, 0.15], [0.08, 0.06, 0.04]),
        to: ([0.55, 0.25, 0.15], [0.08, 0.06, 0.04]),
        rpy: down,
    });
    // A wall from the floor to far above the arm, with a 220 mm square window.
    let (wx, wy, wz) = (0.5, 0.0, 0.35);
    out.push(Scene {
        name: "narrow passage",
        obstacles: vec![
            b(
                "wall below",
                [wx, wy, (wz - 0.11) / 2.0],
                [0.3, 0.02, (wz - 0.11) / 2.0],
            ),
            b("wall above", [wx, wy, wz + 0.11 + 0.5], [0.3, 0.02, 0.5]),
            b(
                "wall left",
                [wx - 0.11 - 0.095, wy, wz],
                [0.095, 0.02, 0.11],
            ),
            b(
                "wall right",
                [wx + 0.11 + 0.095, wy, wz],
                [0.095, 0.02, 0.11],
            ),
        ],
        from: ([wx, -0.2, wz], [0.03, 0.03, 0.03]),
        to: ([wx, 0.2, wz], [0.03, 0.03, 0.03]),
        rpy: [-std::f64::consts::FRAC_PI_2, 0.0, 0.0],
    });
    // Twelve posts on the table, from a fixed generator.
    let mut rng = SplitMix64::new(12);
    let mut clutter = vec![table];
    for i in 0..12 {
        let x = rng.range(0.4, 0.8);
        let y = rng.range(-0.15, 0.15);
        let h = rng.range(0.05, 0.25);
        clutter.push(b(
            &format!("post{i}"),
            [x, y, h / 2.0],
            [0.025, 0.025, h / 2.0],
        ));
    }
    out.push(Scene {
        name: "cluttered table",
        obstacles: clutter,
        from: ([0.55, -0.3, 0.15], [0.08, 0.05, 0.05]),
        to: ([0.55, 0.3, 0.15], [0.08, 0.05, 0.05]),
        rpy: down,
    });
    out
}

/// A scene's world for `model`, scaled by its reach; the tool is the pneumatic gripper.
struct Setup<'m> {
    world: CollisionWorld<'m>,
    tcp: Pose,
    queries: Vec<(Vec<f64>, Vec<f64>)>,
}

fn setup<'m>(model: &'m RobotModel, scene: &Scene, n: usize) -> Setup<'m> {
    let s = model.arm_reach_m() / 0.85;
    let scale = |v: [f64; 3]| v.map(|x| x * s);
    let tool = ToolModel::shipped("pneumatic_gripper").expect("shipped tool");
    let mut world = CollisionWorld::new(model);
    world.set_tool(&tool.attached("gripper"));
    for (name, (c, h)) in &scene.obstacles {
        world
            .add_obstacle(
                name,
                Primitive::Box {
                    half_extents: scale(*h),
                },
                pose::from_xyz_rpy(scale(*c), [0.0; 3]),
            )
            .expect("a valid box");
    }
    let tcp = tool.tcp;
    let mut rng = SplitMix64::new(2026);
    let at = |region: &BoxSpec, rng: &mut SplitMix64, seed: &[f64]| -> Option<Vec<f64>> {
        let (c, h) = (scale(region.0), scale(region.1));
        let p = [0, 1, 2].map(|i| rng.range(c[i] - h[i], c[i] + h[i]));
        let yaw = rng.range(-0.3, 0.3);
        let target =
            pose::from_xyz_rpy(p, [0.0, 0.0, yaw]) * pose::from_xyz_rpy([0.0; 3], scene.rpy);
        let flange = target * tcp.inverse();
        match model.ik(&flange, &IkOptions::seeded(seed)) {
            IkOutcome::Solved { solutions } => solutions
                .iter()
                .map(|s| s.joints.to_vec())
                .find(|q| matches!(world.first_collision(q, None, &[]), Ok(None))),
            _ => None,
        }
    };
    let home = model.home();
    let mut queries = Vec::new();
    for _ in 0..20_000 {
        if queries.len() == n {
            break;
        }
        let Some(start) = at(&scene.from, &mut rng, &home) else {
            continue;
        };
        let Some(goal) = at(&scene.to, &mut rng, &start) else {
            continue;
        };
        let problem = Problem {
            world: &world,
            held: None,
            ignore: &[],
            tcp,
        };
        // Only blocked moves are planning problems.
        if planning::check_path(&problem, &[start.clone(), goal.clone()]).is_ok() {
            continue;
        }
        queries.push((start, goal));
    }
    Setup {
        world,
        tcp,
        queries,
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// The peer: the `rrt` crate's RRT-Connect over the same world, with points checked every
/// 1° (its extension length) as ours are, and its own shortcutting.
fn peer(
    model: &RobotModel,
    problem: &Problem,
    start: &[f64],
    goal: &[f64],
    budget: usize,
    seed: u64,
) -> Option<Vec<Vec<f64>>> {
    let rng = std::cell::RefCell::new(SplitMix64::new(seed));
    let free = |q: &[f64]| {
        matches!(
            problem
                .world
                .first_collision(q, problem.held, problem.ignore),
            Ok(None)
        )
    };
    let mut path = rrt::dual_rrt_connect(
        start,
        goal,
        free,
        || model.random_joints(&mut rng.borrow_mut()),
        1f64.to_radians(),
        budget,
    )
    .ok()?;
    rrt::smooth_path(&mut path, free, 1f64.to_radians(), 120);
    Some(path)
}

struct Figures {
    queries: usize,
    found: usize,
    median_ms: f64,
    p95_ms: f64,
    quality: f64,
}

fn report_line(family: &str, scene: &str, who: &str, f: &Figures) {
    println!(
        "| {family} | {scene} | {who} | {} | {:.1} % | {:.2} | {:.2} | {} |",
        f.queries,
        100.0 * f.found as f64 / f.queries.max(1) as f64,
        f.median_ms,
        f.p95_ms,
        if f.quality.is_nan() {
            "–".to_string()
        } else {
            format!("{:.2}", f.quality)
        }
    );
}

fn main() {
    let mode = std::env::var("ROBOTC_PLANNING_BENCH").unwrap_or_default();
    // `cargo bench` passes `--bench`; without it (`cargo test --benches`, as CI runs the
    // benchmarks once) this is the quick test run, as criterion decides too.
    let test_mode =
        std::env::args().any(|a| a == "--test") || !std::env::args().any(|a| a == "--bench");
    let quick = test_mode || mode == "quick";
    let one = mode == "one";
    let n = if quick || one {
        if one {
            1
        } else {
            10
        }
    } else {
        100
    };
    // `ROBOTC_PLANNING_ROBOT=ur5e` measures one family only.
    let only = std::env::var("ROBOTC_PLANNING_ROBOT").ok();
    // `ROBOTC_PLANNING_SOLVABLE=1` tries every failed query again with other seeds and
    // more samples, to tell the queries without a path from the planner's misses.
    let solvable_runs = std::env::var("ROBOTC_PLANNING_SOLVABLE").is_ok_and(|v| v == "1");
    let quality_queries = std::env::var("ROBOTC_PLANNING_QUALITY")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(QUALITY_QUERIES);
    // `ROBOTC_PLANNING_SCENE=narrow` measures the scenes whose name holds the word only.
    let scene_filter = std::env::var("ROBOTC_PLANNING_SCENE").unwrap_or_default();
    let models: Vec<(&str, RobotModel)> = FAMILIES
        .iter()
        .filter(|(_, m)| only.as_deref().is_none_or(|o| o == *m))
        .map(|(f, m)| (*f, RobotModel::shipped(m).expect("shipped model")))
        .collect();
    if !one {
        println!("| family | scene | planner | queries | success | median ms | p95 ms | quality |");
        println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    }
    let mut all_times = Vec::new();
    // Why robotc's failed queries failed, printed after the table.
    let mut failures: Vec<String> = Vec::new();
    for (family, model) in &models {
        for scene in scenes() {
            if !scene.name.contains(scene_filter.as_str()) {
                continue;
            }
            let st = setup(model, &scene, n);
            let problem = Problem {
                world: &st.world,
                held: None,
                ignore: &[],
                tcp: st.tcp,
            };
            let mut times = Vec::new();
            let mut ratios = Vec::new();
            let mut found = 0;
            let (mut unconnected, mut failed_check, mut no_path_known) = (0, 0, 0);
            let (mut peer_times, mut peer_ratios, mut peer_found) = (Vec::new(), Vec::new(), 0);
            for (qi, (start, goal)) in st.queries.iter().enumerate() {
                let t = Instant::now();
                let r = planning::plan(
                    &problem,
                    start,
                    std::slice::from_ref(goal),
                    planning::DEFAULT_BUDGET,
                    planning::SEED,
                );
                let ms = t.elapsed().as_secs_f64() * 1e3;
                times.push(ms);
                if one {
                    continue;
                }
                let cost = r.as_ref().ok().map(|p| planning::path_cost(model, &p.path));
                match &r {
                    Ok(_) => found += 1,
                    Err(e) if e.connected => failed_check += 1,
                    Err(_) => unconnected += 1,
                }
                // A run with another seed and twenty times the budget.
                let longer = |seed: u64| {
                    planning::plan(
                        &problem,
                        start,
                        std::slice::from_ref(goal),
                        20 * planning::DEFAULT_BUDGET,
                        seed,
                    )
                };
                // Whether a failed query has a path at all, as far as five such runs find.
                if r.is_err() && solvable_runs {
                    let known = (1..=5u64).any(|seed| longer(seed).is_ok());
                    if !known {
                        no_path_known += 1;
                    }
                }
                let t = Instant::now();
                let pr = peer(
                    model,
                    &problem,
                    start,
                    goal,
                    planning::DEFAULT_BUDGET,
                    planning::SEED,
                );
                peer_times.push(t.elapsed().as_secs_f64() * 1e3);
                let peer_cost = pr.as_ref().map(|p| planning::path_cost(model, p));
                if peer_cost.is_some() {
                    peer_found += 1;
                }
                if quick || qi >= quality_queries {
                    continue;
                }
                // The best of 20 runs with other seeds and twenty times the budget.
                let best = (1..=20u64)
                    .filter_map(|seed| {
                        longer(seed)
                            .ok()
                            .map(|p| planning::path_cost(model, &p.path))
                    })
                    .chain(cost)
                    .fold(f64::INFINITY, f64::min);
                if let Some(c) = cost {
                    ratios.push(c / best);
                }
                if let Some(c) = peer_cost {
                    peer_ratios.push(c / best);
                }
            }
            all_times.extend(times.iter().copied());
            if one {
                continue;
            }
            let t = sorted(times);
            let q = sorted(ratios);
            report_line(
                family,
                scene.name,
                "robotc",
                &Figures {
                    queries: st.queries.len(),
                    found,
                    median_ms: percentile(&t, 0.5),
                    p95_ms: percentile(&t, 0.95),
                    quality: percentile(&q, 0.5),
                },
            );
            if found < st.queries.len() {
                let known = if solvable_runs {
                    format!(
                        "; {no_path_known} of the failed have no path that 5 other seeds with 20× the budget find ({:.1} % of the rest planned)",
                        100.0 * found as f64 / (st.queries.len() - no_path_known).max(1) as f64
                    )
                } else {
                    String::new()
                };
                failures.push(format!(
                    "{family}, {}: {unconnected} not connected within the budget, {failed_check} connected but failed the final check{known}",
                    scene.name
                ));
            }
            let t = sorted(peer_times);
            let q = sorted(peer_ratios);
            report_line(
                family,
                scene.name,
                "rrt crate",
                &Figures {
                    queries: st.queries.len(),
                    found: peer_found,
                    median_ms: percentile(&t, 0.5),
                    p95_ms: percentile(&t, 0.95),
                    quality: percentile(&q, 0.5),
                },
            );
        }
    }
    for f in &failures {
        println!("failed: {f}");
    }
    let t = sorted(all_times);
    println!(
        "all queries: {} planned, median {:.2} ms, p95 {:.2} ms",
        t.len(),
        percentile(&t, 0.5),
        percentile(&t, 0.95)
    );
    if one {
        return;
    }

    // Criterion: the first query of each scene, for medians across runs.
    let mut c = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .measurement_time(std::time::Duration::from_secs(2));
    for (family, model) in &models {
        let mut g = c.benchmark_group(format!("plan/{family}"));
        for scene in scenes() {
            if !scene.name.contains(scene_filter.as_str()) {
                continue;
            }
            let st = setup(model, &scene, 1);
            let Some((start, goal)) = st.queries.first().cloned() else {
                continue;
            };
            let problem = Problem {
                world: &st.world,
                held: None,
                ignore: &[],
                tcp: st.tcp,
            };
            g.bench_function(scene.name, |bch| {
                bch.iter(|| {
                    planning::plan(
                        &problem,
                        &start,
                        std::slice::from_ref(&goal),
                        planning::DEFAULT_BUDGET,
                        planning::SEED,
                    )
                })
            });
        }
        g.finish();
    }
    c.final_summary();
}
