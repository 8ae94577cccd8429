//! Closed-form IK: every geometric branch, then limits, representatives and an FK re-check.

use super::{wrap, IkOptions, IkOutcome, JointSolution, JointValues, Unreachable};
use crate::kinematics::{mul3, Frame, FrameTolerance, Frames, SharedFk};
use crate::lanes::{LaneMask, Lanes};
use crate::model::{pose_from, RobotModel, SolverSpec};
use crate::pose::Pose;
use crate::trig::{self, ceil, ceil_from_floor, floor};
use nalgebra::{Matrix3, Translation3, UnitQuaternion, Vector3};
use smallvec::SmallVec;
use std::f64::consts::{FRAC_PI_2, PI};

/// Below this |sin θ5| the wrist is treated as singular: the two wrist axes that θ5
/// separates line up, only their sum (or difference) is determined, and the seed decides.
const WRIST_SINGULAR: f64 = 1e-10;

type Branch = [f64; 6];

#[cfg(target_arch = "x86_64")]
mod avx;

/// Whether the CPU runs `avx::solve_avx`: AVX2 and POPCNT (every AVX2 CPU has both).
#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("popcnt")
}

pub(super) fn solve(
    model: &RobotModel,
    spec: &SolverSpec,
    target: &Pose,
    opts: &IkOptions,
) -> IkOutcome {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 and POPCNT (just checked).
        return unsafe { avx::solve_avx(model, spec, target, opts) };
    }
    #[cfg(target_arch = "x86_64")]
    return solve_with::<crate::lanes::Sse4>(model, spec, target, opts);
    #[cfg(not(target_arch = "x86_64"))]
    solve_with::<crate::lanes::F64x4>(model, spec, target, opts)
}

/// The closed-form solver, with its groups of four lanes on `L4`; inlined into [`solve`]
/// (`L4` = two SSE2 registers on x86-64, `F64x4`, the portable four lanes, elsewhere) and
/// into `avx::solve_avx` (`L4` one AVX register), with its branch geometry, re-check and
/// flags, so that each instruction set compiles all of it. No FMA in any (a fused
/// multiply-add rounds once, so it would change the bits): the builds give the same
/// results, bit for bit (tested below).
#[inline(always)]
fn solve_with<L4: Lanes>(
    model: &RobotModel,
    spec: &SolverSpec,
    target: &Pose,
    opts: &IkOptions,
) -> IkOutcome {
    let seed = seed6(model, opts);
    // The target in matrix form, once: the branches and every FK re-check use it.
    let frame = Frame::from_pose(target);
    let mut branches = Branches::new();
    let found = match spec {
        SolverSpec::Ur {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
        } => ur_branches::<L4>([*d1, *a2, *a3, *d4, *d5, *d6], &frame, &seed, &mut branches),
        _ => match SwParams::of(spec) {
            Some(p) => sw_branches::<L4>(&p, &frame, &seed, &mut branches),
            None => return model.ik_numeric(target, opts),
        },
    };
    if let Err(reason) = found {
        return IkOutcome::Unreachable { reason };
    }

    // Each solution with its joint travel from the seed (the same sum as `travel_from`),
    // inline up to the 8 branches.
    let mut solutions = Solutions::new();
    let geometric = branches.len();
    // Closed-form solutions are exact up to rounding; allow the tolerance or 1e-9,
    // whichever is larger, so a tight numeric tolerance does not reject them.
    let tol = FrameTolerance::new(
        opts.position_tolerance_m.max(1e-9),
        opts.orientation_tolerance_rad.max(1e-9),
    );
    // The flags' per-target quantities, once per query.
    let flags = super::config::FlagContext::new(model, target);

    // Per joint and branch, the in-limit representative nearest the seed (no allocation:
    // this is the hot path of path checking; consecutive branches share many joint values).
    let mut first = [[0.0; 8]; 6];
    // Per joint, the branches whose representative is the branch value itself, and whose
    // sine and cosine the solver computed: those the re-check takes from the solver.
    let mut known = branches.known;
    // The branches with a joint that has no representative in limits.
    let mut missing = 0u32;
    let limits: [(f64, f64); 6] =
        std::array::from_fn(|i| (model.joints[i].limits.lower, model.joints[i].limits.upper));
    // Four branches at a time (the UR's branches of one shoulder branch, the spherical
    // wrist's of one joint-1 branch): a joint value all four share (joint 1) once, the
    // others in the four lanes. Each lane's answer is the scalar one.
    for a in [0, 4] {
        if a >= geometric {
            break;
        }
        // A short group repeats its last branch in the lanes left.
        let b: [usize; 4] = std::array::from_fn(|l| (a + l).min(geometric - 1));
        for i in 0..6 {
            let (lo, hi) = limits[i];
            let col = &branches.q[i];
            let v = L4::from_fn(|l| col[b[l]]);
            let shared = col[b[0]].to_bits();
            let r = if b[1..].iter().all(|&b| col[b].to_bits() == shared) {
                let one = nearest_representative(wrap(col[b[0]]), lo, hi, seed[i]);
                L4::splat(one.unwrap_or(f64::NAN))
            } else {
                nearest_representative_lanes(v, lo, hi, seed[i])
            };
            let mut out = [0.0; 4];
            r.store(&mut out);
            first[i][a..a + 4].copy_from_slice(&out);
            // NaN: no representative in limits (the proof, if it comes to that, is computed
            // at the end).
            missing |= (!r.eq(r).bits() & 0b1111) << a;
            // As masks, without a branch (as often taken as not).
            known[i] &= !(((!r.same_bits(v).bits() & 0b1111) << a) as u8);
        }
    }
    // The in-limit branches in order, by a count rather than a branch per branch.
    let mut listed = [0usize; 8];
    let mut count = 0;
    for b in 0..geometric {
        listed[count] = b;
        count += usize::from(missing & (1 << b) == 0);
    }
    let in_limits = &listed[..count];

    // Re-check the in-limit branches with the URDF chain, four at a time (the branches of
    // one UR shoulder branch, or of one spherical-wrist joint-1 branch, share joint 1, whose
    // frame is then computed once), keeping the sines and cosines each used, for the flags.
    let mut verified = [false; 8];
    // Per group, the sines and cosines its lanes were evaluated with (per joint k, the sines
    // at 2k and the cosines at 2k + 1, by lane); per branch, its group and lane.
    let mut group_sc = [[[0.0; 4]; 12]; 2];
    let mut slot = [(0, 0); 8];
    let recheck = Recheck::<L4>::new(model, &frame);
    for (g, group) in in_limits.chunks(4).enumerate() {
        // A short group repeats its last branch in the lanes left.
        let n: [usize; 4] = std::array::from_fn(|l| group[l.min(group.len() - 1)]);
        let ok = recheck.group(
            model,
            &branches,
            &first,
            &known,
            n,
            &frame,
            &tol,
            &mut group_sc[g],
        );
        for (l, &b) in n.iter().enumerate() {
            verified[b] = ok & (1 << l) != 0;
            slot[b] = (g, l);
        }
    }

    // The solutions in branch order.
    for &n in in_limits {
        let first: [f64; 6] = std::array::from_fn(|k| first[k][n]);
        let first = &first;
        if verified[n] {
            if opts.all_turns {
                for q in super::turn_variants(model, first) {
                    push_unique::<L4>(model, &flags, &seed, &mut solutions, &q, None);
                }
            } else {
                let (g, l) = slot[n];
                let by_lane = &group_sc[g];
                let sc = std::array::from_fn(|k| (by_lane[2 * k][l], by_lane[2 * k + 1][l]));
                push_unique::<L4>(model, &flags, &seed, &mut solutions, first, Some(&sc));
            }
        } else {
            // Rounding near a singularity can leave a closed-form branch slightly off: polish
            // it numerically from where it is; drop it if that fails.
            let polish = IkOptions {
                seed: Some(first.to_vec()),
                max_attempts: 1,
                max_iterations: 20,
                null_space_gain: 0.0,
                ..opts.clone()
            };
            let polished = match model.ik_numeric(target, &polish) {
                IkOutcome::Solved { solutions } if solutions[0].travel_from(first) < 1e-3 => {
                    solutions[0].joints.clone()
                }
                _ => continue,
            };
            if opts.all_turns {
                for q in super::turn_variants(model, &polished) {
                    push_unique::<L4>(model, &flags, &seed, &mut solutions, &q, None);
                }
            } else {
                push_unique::<L4>(model, &flags, &seed, &mut solutions, &polished, None);
            }
        }
    }

    if solutions.found.is_empty() {
        if let Some((_, joint, needed)) = best_miss(model, &branches, &seed) {
            let j = &model.joints[joint];
            return IkOutcome::Unreachable {
                reason: Unreachable::JointLimit {
                    joint: joint + 1,
                    joint_name: j.name.clone(),
                    needed_rad: needed,
                    lower_rad: j.limits.lower,
                    upper_rad: j.limits.upper,
                    branches: geometric,
                },
            };
        }
        // Geometry said reachable but no branch survived the FK re-check: a numeric failure,
        // not a proof.
        return IkOutcome::NoSolutionFound {
            attempts: geometric as u32,
            iterations: 0,
            best_position_error_m: f64::NAN,
            best_orientation_error_rad: f64::NAN,
            timed_out: false,
        };
    }
    // Nearest the seed first: a stable sort on the travel computed once per solution (of
    // the indices, which is the same order as sorting the solutions themselves).
    let order = stable_order::<L4>(&solutions);
    IkOutcome::Solved {
        solutions: order
            .iter()
            .map(|&i| {
                let f = &solutions.found[i];
                let mut buf = [0.0; 8];
                buf[..6].copy_from_slice(&f.q);
                JointSolution {
                    joints: JointValues::from_buf_and_len(buf, 6),
                    config: f.config.clone(),
                }
            })
            .collect(),
    }
}

/// The solutions' indices by travel, equal travels in their order: the permutation a
/// stable sort of the solutions by travel (`total_cmp`) gives. A travel is a sum of
/// absolute values of finite differences, from `0.0`: finite and never `−0.0`, where `<`
/// is `total_cmp`'s order. Up to the 8 branches, by rank (each solution's place is the
/// number of solutions before it in that order), compared in the lanes of `L4`, without a
/// branch on the travels, which are as good as random; more (all turns), by the library's
/// stable sort.
#[inline(always)]
fn stable_order<L4: Lanes>(solutions: &Solutions) -> SmallVec<[usize; 8]> {
    const { assert!(L4::N == 4) };
    let n = solutions.found.len();
    if n > 8 {
        let f = &solutions.found;
        let mut order: SmallVec<[usize; 8]> = (0..n).collect();
        order.sort_by(|&a, &b| f[a].travel.total_cmp(&f[b].travel));
        return order;
    }
    // The rank of i: the solutions with a smaller travel, and those before it with an equal
    // one (the unused entries, at +∞, count for no one: travels are finite).
    let travel = &solutions.travel;
    let (lo, hi) = (L4::from_fn(|l| travel[l]), L4::from_fn(|l| travel[4 + l]));
    let mut order = [0usize; 8];
    for (i, &t) in travel.iter().enumerate().take(n) {
        let t = L4::splat(t);
        let le = lo.le(t).bits() | hi.le(t).bits() << 4;
        let lt = lo.lt(t).bits() | hi.lt(t).bits() << 4;
        let before = (1u32 << i) - 1;
        order[((le & before) | (lt & !before)).count_ones() as usize] = i;
    }
    SmallVec::from_slice(&order[..n])
}

/// The FK re-check of closed-form branches four at a time ([`RobotModel::fk_recheck_lanes`]
/// on four lanes): the target and the limits in every lane.
struct Recheck<L4> {
    target: Frames<L4>,
    /// Per joint, the limits widened by 1e-12 as [`RobotModel::within_limits`] widens them.
    lower: [L4; 6],
    upper: [L4; 6],
}

impl<L4: Lanes> Recheck<L4> {
    #[inline(always)]
    fn new(model: &RobotModel, target: &Frame) -> Recheck<L4> {
        let limit = |f: &dyn Fn(&crate::model::JointLimits) -> f64| {
            std::array::from_fn(|k| L4::splat(f(&model.joints[k].limits)))
        };
        Recheck {
            target: Frames::splat(target),
            lower: limit(&|l| l.lower - 1e-12),
            upper: limit(&|l| l.upper + 1e-12),
        }
    }

    /// Which of branches `n[0..4]` (their representatives `first[joint][branch]`) are within
    /// limits and within `tol` of `target` by the URDF chain (bit `l` for `n[l]`); fills
    /// `used` with the sines (`used[2k]`) and cosines (`used[2k + 1]`) of joint `k` the chain
    /// was evaluated with, by lane. Bit `b` of `known[k]` says that the solver's sine and
    /// cosine of branch `b`'s joint `k` are those of the representative itself, the bits
    /// `trig::sin_cos` gives; a joint known in every lane takes them, the others are computed
    /// in the four lanes (the same bits again).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn group(
        &self,
        model: &RobotModel,
        branches: &Branches,
        first: &[[f64; 8]; 6],
        known: &[u8; 6],
        n: [usize; 4],
        target: &Frame,
        tol: &FrameTolerance,
        used: &mut [[f64; 4]; 12],
    ) -> u32 {
        let lanes = (1u8 << n[0]) | (1 << n[1]) | (1 << n[2]) | (1 << n[3]);
        // The representatives are in limits by construction; the re-check says so too, as
        // `RobotModel::verify_frame` does (here a comparison per joint and lane).
        let mut in_limits = L4::splat(0.0).eq(L4::splat(0.0));
        let mut sc = [(L4::splat(0.0), L4::splat(1.0)); 6];
        for k in 0..6 {
            let v = L4::from_fn(|l| first[k][n[l]]);
            in_limits = in_limits.and(v.ge(self.lower[k])).and(v.le(self.upper[k]));
            sc[k] = if known[k] & lanes == lanes {
                (
                    L4::from_fn(|l| branches.sin[k][n[l]]),
                    L4::from_fn(|l| branches.cos[k][n[l]]),
                )
            } else {
                trig::sin_cos_lanes(v)
            };
            sc[k].0.store(&mut used[2 * k]);
            sc[k].1.store(&mut used[2 * k + 1]);
        }
        let within = match model.fk_recheck_lanes(&sc, &self.target, tol) {
            Some(ok) => ok,
            // No exact chain: lane by lane, by the folded chain.
            None => (0..4)
                .map(|l| {
                    let q: [f64; 6] = std::array::from_fn(|k| first[k][n[l]]);
                    let ok = model
                        .fk_recheck(&q, &mut SharedFk::new())
                        .within(target, tol);
                    u32::from(ok) << l
                })
                .sum(),
        };
        in_limits.bits() & within
    }
}

/// The seed of a query as [`RobotModel::seed_of`] gives it, for a 6-joint arm, without
/// allocating.
fn seed6(model: &RobotModel, opts: &IkOptions) -> [f64; 6] {
    match &opts.seed {
        Some(s) if s.len() == 6 && s.iter().all(|v| v.is_finite()) => std::array::from_fn(|i| s[i]),
        _ => std::array::from_fn(|i| model.info.home_deg[i].to_radians()),
    }
}

/// Of the branches with a joint out of limits, the one that misses least (by the sum over
/// its joints of how far the representative nearest the limits is outside them), as
/// `(total, joint that misses most, the value it would need)`: the proof when no solution
/// is found. `None` if no branch misses.
fn best_miss(
    model: &RobotModel,
    branches: &Branches,
    seed: &[f64; 6],
) -> Option<(f64, usize, f64)> {
    let mut best: Option<(f64, usize, f64)> = None;
    for b in (0..branches.len()).map(|b| branches.branch(b)) {
        let mut miss: Option<(f64, usize, f64)> = None;
        let mut total_miss = 0.0;
        for (i, j) in model.joints.iter().enumerate() {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            let principal = wrap(b[i]);
            if nearest_representative(principal, lo, hi, seed[i]).is_none() {
                // The representative nearest the allowed interval, and how far out it is.
                let (needed, out) = nearest_to_interval(principal, lo, hi);
                total_miss += out;
                if miss.is_none_or(|(o, _, _)| out > o) {
                    miss = Some((out, i, needed));
                }
            }
        }
        if let Some((_, joint, needed)) = miss {
            if best.is_none_or(|(t, _, _)| total_miss < t) {
                best = Some((total_miss, joint, needed));
            }
        }
    }
    best
}

/// A solution while the query runs: its joints, their travel from the seed (the same sum as
/// [`JointSolution::travel_from`]) and its flags.
struct Found {
    travel: f64,
    q: [f64; 6],
    config: super::Configuration,
}

/// The solutions of a query while it runs, and the first 8 travels again in an array
/// (`+∞` where there is none), which the duplicate test and the ordering compare in lanes.
struct Solutions {
    found: SmallVec<[Found; 8]>,
    travel: [f64; 8],
}

impl Solutions {
    fn new() -> Solutions {
        Solutions {
            found: SmallVec::new(),
            travel: [f64::INFINITY; 8],
        }
    }
}

#[inline(always)]
fn push_unique<L4: Lanes>(
    model: &RobotModel,
    flags: &super::config::FlagContext,
    seed: &[f64; 6],
    out: &mut Solutions,
    q: &[f64],
    sin_cos: Option<&[(f64, f64); 6]>,
) {
    const { assert!(L4::N == 4) };
    let Ok(q) = <[f64; 6]>::try_from(q) else {
        return;
    };
    let mut travel = 0.0;
    for k in 0..6 {
        travel += (q[k] - seed[k]).abs();
    }
    // Branches coincide at singular configurations (θ3 = 0, θ5 = 0, …): keep one. Two
    // solutions within 1e-9 per joint have travels within 6e-9 of each other (plus the
    // sums' rounding, below 1e-13 here), so a larger travel difference proves them
    // distinct without comparing the joints. Up to 8 solutions, the travels are compared in
    // the lanes first (the joints only if one is near, which is rare).
    let n = out.found.len();
    let near = if n <= 8 {
        let (t, tol) = (L4::splat(travel), L4::splat(1e-8));
        let (lo, hi) = (
            L4::from_fn(|l| out.travel[l]),
            L4::from_fn(|l| out.travel[4 + l]),
        );
        (lo - t).abs().le(tol).bits() | (hi - t).abs().le(tol).bits() << 4
    } else {
        u32::MAX
    };
    if near != 0
        && out.found.iter().any(|f| {
            (f.travel - travel).abs() <= 1e-8 && (0..6).all(|k| (f.q[k] - q[k]).abs() < 1e-9)
        })
    {
        return;
    }
    // The solution's flange is the target (just verified), so the flags need no FK.
    let config = flags.flags_with(model, &q, sin_cos);
    if n < 8 {
        out.travel[n] = travel;
    }
    out.found.push(Found { travel, q, config });
}

/// Of `v + 2πk` within `[lo, hi]`, the one nearest `to`; ties (a seed exactly between two
/// representatives) go to the smaller magnitude. `None` if no representative is in limits.
///
/// The usual case, a seed within the limits, takes one division and one rounding: the two
/// representatives around the seed, `x₀ = v + k₀τ` and `x₀ + τ` (`k₀ = ⌊(to − v)/τ⌋`), are
/// the only candidates (every other one is farther from the seed and, if these are out of
/// limits, out of limits too). When both are out, or the seed is outside the limits, the
/// general search ([`nearest_representative_bounded`]) decides.
#[inline(always)]
fn nearest_representative(v: f64, lo: f64, hi: f64, to: f64) -> Option<f64> {
    use std::f64::consts::TAU;
    if to >= lo && to <= hi {
        let k0 = floor((to - v) / TAU);
        let x0 = v + k0 * TAU;
        let x1 = v + (k0 + 1.0) * TAU;
        // The choice as selects, not branches (which candidates are in limits, and which
        // is nearer, vary from branch to branch as good as randomly).
        let in0 = (x0 >= lo) & (x0 <= hi);
        let in1 = (x1 >= lo) & (x1 <= hi);
        let (d0, d1) = ((x0 - to).abs(), (x1 - to).abs());
        let nearer1 = (d1 < d0) | ((d1 == d0) & (x1.abs() < x0.abs()));
        if in0 | in1 {
            return Some(if in1 & (!in0 | nearer1) { x1 } else { x0 });
        }
    }
    nearest_representative_bounded(v, lo, hi, to)
}

/// [`nearest_representative`] of the wrapped branch values of one joint, a value per lane
/// (NaN where there is none): its usual case on the lanes, each lane the scalar operations
/// in the scalar order, so the same bits; a lane that leaves it (or all of them, when the
/// seed is outside the limits) takes the scalar function.
#[inline(always)]
fn nearest_representative_lanes<L: Lanes>(v: L, lo: f64, hi: f64, to: f64) -> L {
    use std::f64::consts::TAU;
    let w = super::wrap_lanes(v);
    let (r, found) = if to >= lo && to <= hi {
        let (lo2, hi2, to2) = (L::splat(lo), L::splat(hi), L::splat(to));
        let k0 = trig::floor_lanes((to2 - w) / TAU);
        let x0 = w + k0 * TAU;
        let x1 = w + (k0 + 1.0) * TAU;
        // (A NaN lane is in limits nowhere and takes the scalar path below.)
        let in0 = x0.ge(lo2).and(x0.le(hi2));
        let in1 = x1.ge(lo2).and(x1.le(hi2));
        let (d0, d1) = ((x0 - to2).abs(), (x1 - to2).abs());
        let nearer1 = d1.lt(d0).or(d1.eq(d0).and(x1.abs().lt(x0.abs())));
        // x1 where it is in limits and nearer, or in limits where x0 is not.
        let r = in1.and(nearer1).or(in0.and_not(in1)).select(x1, x0);
        let found = in0.or(in1);
        if found.all() {
            return r;
        }
        (r, found.bits())
    } else {
        (w, 0)
    };
    let (mut out, mut wrapped) = ([0.0; 4], [0.0; 4]);
    r.store(&mut out);
    w.store(&mut wrapped);
    for l in (0..L::N).filter(|&l| found & (1 << l) == 0) {
        out[l] = nearest_representative(wrapped[l], lo, hi, to).unwrap_or(f64::NAN);
    }
    L::from_fn(|l| out[l])
}

/// [`nearest_representative`] for any seed: the in-limit range of `k` first, then the
/// representatives around the seed clamped into it.
fn nearest_representative_bounded(v: f64, lo: f64, hi: f64, to: f64) -> Option<f64> {
    use std::f64::consts::TAU;
    let k_lo = if lo.is_finite() {
        ceil((lo - v) / TAU)
    } else {
        f64::NEG_INFINITY
    };
    let k_hi = if hi.is_finite() {
        floor((hi - v) / TAU)
    } else {
        f64::INFINITY
    };
    // NaN (a non-finite branch value) is out too: `clamp` below must not see it.
    if k_lo > k_hi || k_lo.is_nan() || k_hi.is_nan() {
        return None;
    }
    let ideal = (to - v) / TAU;
    let below = floor(ideal);
    let mut best: Option<f64> = None;
    for k in [below, ceil_from_floor(ideal, below)] {
        let x = v + k.clamp(k_lo, k_hi) * TAU;
        // Rounding of v + kτ can step just outside a limit; such a representative is out.
        if x < lo || x > hi {
            continue;
        }
        let better = match best {
            None => true,
            Some(b) => {
                let (db, dx) = ((b - to).abs(), (x - to).abs());
                dx < db || (dx == db && x.abs() < b.abs())
            }
        };
        if better {
            best = Some(x);
        }
    }
    best.or_else(|| {
        // Both candidates rounded outside: fall back to the exhaustive list.
        super::representatives(v, lo, hi, true)
            .into_iter()
            .min_by(|a, b| (a - to).abs().total_cmp(&(b - to).abs()))
    })
}

/// Of the representatives `v + 2πk`, the one nearest `[lo, hi]`, and its distance outside.
fn nearest_to_interval(v: f64, lo: f64, hi: f64) -> (f64, f64) {
    let mut best = (v, f64::INFINITY);
    for k in -3..=3 {
        let x = v + k as f64 * std::f64::consts::TAU;
        let out = if x < lo {
            lo - x
        } else if x > hi {
            x - hi
        } else {
            0.0
        };
        if out < best.1 || (out == best.1 && x.abs() < best.0.abs()) {
            best = (x, out);
        }
    }
    best
}

/// A standard DH transform `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> Pose {
    let (s, c) = theta.sin_cos();
    pose_from(
        Vector3::new(a * c, a * s, d),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
    )
}

/// The forward kinematics of a closed-form solver's own parametrisation, used to check at
/// load time that its parameters describe the same robot as the URDF.
pub(crate) fn closed_form_fk(spec: &SolverSpec, q: &[f64]) -> Option<Pose> {
    match spec {
        SolverSpec::Ur {
            d1,
            a2,
            a3,
            d4,
            d5,
            d6,
        } => {
            let (d, a, al) = ur_dh([*d1, *a2, *a3, *d4, *d5, *d6]);
            let mut t = Pose::identity();
            for i in 0..6 {
                t *= dh(q[i], d[i], a[i], al[i]);
            }
            Some(t)
        }
        SolverSpec::SphericalWrist { .. } => {
            let p = SwParams::of(spec)?;
            if !(p.c2 > 0.0 && p.c3.hypot(p.a2) > 0.0) {
                return None;
            }
            let t: Vec<f64> = (0..6).map(|i| q[i] + p.offsets[i]).collect();
            Some(p.fk(&t))
        }
        SolverSpec::Numeric => None,
    }
}

fn ur_dh(p: [f64; 6]) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let [d1, a2, a3, d4, d5, d6] = p;
    (
        [d1, 0.0, 0.0, d4, d5, d6],
        [0.0, a2, a3, 0.0, 0.0, 0.0],
        [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0],
    )
}

/// All geometric branches of the UR geometry (up to 8), or a proof that none exists.
///
/// The derivation follows the structure of the arm: the wrist-1 point lies `d6` behind the
/// flange along its z axis, joint 1 must turn the arm plane so that this point sits at the
/// lateral offset `d4`; then θ5 and θ6 follow from the orientation, and joints 2–4 are a
/// planar two-link problem.
///
/// Written in the trigonometry of [`trig`] and written-out 3×3 products (the DH rotations
/// have `α = 0, ±90°`, whose sines and cosines are exact), with θ4 = θ234 − θ2 − θ3 from the
/// rotation about the parallel axes 2–4. What the two branches of an elbow pair share is
/// computed once: θ5 = ±acos c5 and θ3 = ±acos c3 have one
/// cosine and opposite sines (`trig::sin_cos` is odd in its argument bit for bit), and
/// θ2 = atan2(p₁₃) ∓ atan2(a3·sin θ3, a2 + a3·cos θ3) (`trig::atan2` is odd in `y`). The two
/// shoulder and wrist branches (s1 = ±1, s5 = ±1) go through the same formulas in the
/// four lanes of `L4` (s1 = +1, +1, −1, −1 and s5 = +1, −1, +1, −1), each lane the scalar
/// operations in the scalar order.
#[inline(always)]
fn ur_branches<L4: Lanes>(
    p: [f64; 6],
    t: &Frame,
    seed: &[f64; 6],
    out: &mut Branches,
) -> Result<(), Unreachable> {
    let [d1, a2, a3, d4, d5, d6] = p;
    let m = &t.r;
    let pos = t.p;
    let z6 = m.column(2).into_owned();
    let p05 = pos - z6 * d6;
    let rxy = (p05.x * p05.x + p05.y * p05.y).sqrt();
    if rxy < d4.abs() {
        return Err(Unreachable::TooClose {
            measured_from: "the axis of joint 1 (wrist point)".to_string(),
            distance_m: rxy,
            min_m: d4.abs(),
        });
    }
    let phi = trig::atan2(p05.y, p05.x);
    let psi = trig::acos((d4 / rxy).clamp(-1.0, 1.0));
    let mut nearest_span = f64::INFINITY;
    let mut farthest_span: f64 = 0.0;
    let p0 = Vector3::new(pos.x, pos.y, pos.z - d1);
    // x and y axes of the base expressed in frame 6 are the rows of R.
    let (x0y, y0y) = (m[(0, 1)], m[(1, 1)]);
    let (x0x, y0x) = (m[(0, 0)], m[(1, 0)]);
    // The four shoulder × wrist branches in the four lanes, the shoulder's quantities (θ1,
    // θ5's cosine, θ6's direction, the target in frame 1) in the two lanes of its wrist pair.
    let s1 = L4::from_fn(|l| if l < 2 { 1.0 } else { -1.0 });
    let s5 = L4::from_fn(|l| if l % 2 == 0 { 1.0 } else { -1.0 });
    let t1 = s1 * psi + phi + FRAC_PI_2;
    let (sn1, cs1) = trig::sin_cos_lanes(t1);
    let c5 = sn1 * z6.x - cs1 * z6.y;
    let one = L4::splat(1.0);
    let c5 = c5.lt(-one).select(-one, c5.gt(one).select(one, c5));
    let acos5 = trig::acos_lanes(c5);
    let (sin_acos5, cs5) = trig::sin_cos_lanes(acos5);
    // sin θ6 and cos θ6 times sin θ5: θ6 is their angle, on the side of sin θ5's sign
    // (acos5 is in [0, π], so that sign is s5's).
    let (y6, x6) = (sn1 * -x0y + cs1 * y0y, sn1 * x0x - cs1 * y0x);
    // R₁ = Rz(θ1)·Rx(90°); its transpose (rows (c1, s1, 0), (0, 0, 1), (s1, −c1, 0)) takes
    // the target into frame 1, as `mul3` and `mul3v` compute it.
    let (zero, unit) = (L4::splat(0.0), L4::splat(1.0));
    let r1t = [[cs1, sn1, zero], [zero, zero, unit], [sn1, -cs1, zero]];
    let row = |i: usize, c: [f64; 3]| r1t[i][0] * c[0] + r1t[i][1] * c[1] + r1t[i][2] * c[2];
    let col = |j: usize| [m[(0, j)], m[(1, j)], m[(2, j)]];
    let m1 = [
        [row(0, col(0)), row(0, col(1)), row(0, col(2))],
        [row(1, col(0)), row(1, col(1)), row(1, col(2))],
        [row(2, col(0)), row(2, col(1)), row(2, col(2))],
    ];
    let p0v = [p0.x, p0.y, p0.z];
    let v1 = [row(0, p0v), row(1, p0v), row(2, p0v)];
    let t5 = s5 * acos5;
    let sn5 = s5 * sin_acos5;
    // Axes 4 and 6 parallel (|sin θ5| tiny): keep joint 6 where the seed has it.
    let singular = sn5.abs().lt(L4::splat(WRIST_SINGULAR));
    let t6 = singular.select(L4::splat(seed[5]), trig::atan2_lanes(s5 * y6, s5 * x6));
    let (sn6, cs6) = trig::sin_cos_lanes(t6);
    // R₄₆ = Rz(θ5)·Rx(−90°)·Rz(θ6), transposed (row by row); p₄₆ = (0, 0, d5) + d6·(R₅ z).
    let r46t = [
        [cs5 * cs6, sn5 * cs6, -sn6],
        [-cs5 * sn6, -sn5 * sn6, -cs6],
        [-sn5, cs5, zero],
    ];
    let p46 = [L4::splat(-d6) * sn5, cs5 * d6, L4::splat(d5)];
    // r14 = m1·r46t (row i, column j), written as `mul3` writes it.
    let r14 =
        |i: usize, j: usize| m1[i][0] * r46t[0][j] + m1[i][1] * r46t[1][j] + m1[i][2] * r46t[2][j];
    // Written out: an array `map` is not always inlined.
    let r14m = [
        [r14(0, 0), r14(0, 1), r14(0, 2)],
        [r14(1, 0), r14(1, 1), r14(1, 2)],
        [r14(2, 0), r14(2, 1), r14(2, 2)],
    ];
    let p14 = |i: usize| v1[i] - (r14m[i][0] * p46[0] + r14m[i][1] * p46[1] + r14m[i][2] * p46[2]);
    let p13 = [
        p14(0) - r14m[0][1] * d4,
        p14(1) - r14m[1][1] * d4,
        p14(2) - r14m[2][1] * d4,
    ];
    let t234 = trig::atan2_lanes(r14m[1][0], r14m[0][0]);
    let span = (p13[0] * p13[0] + p13[1] * p13[1]).sqrt();
    for l in 0..L4::N {
        nearest_span = nearest_span.min(span.lane(l));
        farthest_span = farthest_span.max(span.lane(l));
    }
    let c3 = (span * span - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
    let reach = c3
        .ge(L4::splat(-1.0 - 1e-12))
        .and(c3.le(L4::splat(1.0 + 1e-12)));
    if reach.any() {
        let c3 = c3.lt(-one).select(-one, c3.gt(one).select(one, c3));
        let acos3 = trig::acos_lanes(c3);
        let (sin_acos3, cs3) = trig::sin_cos_lanes(acos3);
        let shoulder = trig::atan2_lanes(p13[1], p13[0]);
        let elbow = trig::atan2_lanes(sin_acos3 * a3, cs3 * a3 + a2);
        // The elbow pair of lane l as branches 2l and 2l + 1 (θ3 = ±acos, θ2 = shoulder ∓
        // elbow); the lanes that do not reach are dropped after.
        let (up, down) = (L4::splat(1.0), L4::splat(-1.0));
        let (t3u, t3d) = (up * acos3, down * acos3);
        let (t2u, t2d) = (shoulder - up * elbow, shoulder - down * elbow);
        let (t4u, t4d) = (t234 - t2u - t3u, t234 - t2d - t3d);
        let (zero, one) = (L4::splat(0.0), L4::splat(1.0));
        // sin_cos(±x) = (±sin x, cos x) bit for bit, so these are sin_cos(θ3), sin_cos(θ5).
        out.set_all(
            [
                t1.interleave(t1),
                t2u.interleave(t2d),
                t3u.interleave(t3d),
                t4u.interleave(t4d),
                t5.interleave(t5),
                t6.interleave(t6),
            ],
            [
                sn1.interleave(sn1),
                (zero, zero),
                (up * sin_acos3).interleave(down * sin_acos3),
                (zero, zero),
                sn5.interleave(sn5),
                sn6.interleave(sn6),
            ],
            [
                cs1.interleave(cs1),
                (one, one),
                cs3.interleave(cs3),
                (one, one),
                cs5.interleave(cs5),
                cs6.interleave(cs6),
            ],
            0b11_0101,
        );
        out.keep(pairs(reach.bits()));
    }
    if out.is_empty() {
        let max = a2.abs() + a3.abs();
        let min = (a2.abs() - a3.abs()).abs();
        return Err(if nearest_span > max {
            Unreachable::OutOfReach {
                measured_from: "the axis of joint 2 (to the axis of joint 4)".to_string(),
                distance_m: nearest_span,
                reach_m: max,
            }
        } else {
            Unreachable::TooClose {
                measured_from: "the axis of joint 2 (to the axis of joint 4)".to_string(),
                distance_m: farthest_span,
                min_m: min,
            }
        });
    }
    Ok(())
}

/// Up to 8 branches, without allocation, stored by joint (branch `b` in column `b`, so the
/// four branches of a group are one load per joint); with each branch, the `trig::sin_cos`
/// of those of its joint values the solver computed them for (bit `b` of `known[k]`), for
/// the re-check.
struct Branches {
    q: [[f64; 8]; 6],
    sin: [[f64; 8]; 6],
    cos: [[f64; 8]; 6],
    known: [u8; 6],
    n: usize,
}

impl Branches {
    fn new() -> Branches {
        Branches {
            q: [[0.0; 8]; 6],
            sin: [[0.0; 8]; 6],
            cos: [[1.0; 8]; 6],
            known: [0; 6],
            n: 0,
        }
    }

    /// All 8 branches at once, per joint the first four in `q[k].0` and the last four in
    /// `q[k].1`, with `sin[k]`, `cos[k]` equal to `trig::sin_cos(q[k])` bit for bit for every
    /// bit `k` of `known`; on an empty list.
    #[inline(always)]
    fn set_all<L4: Lanes>(
        &mut self,
        q: [(L4, L4); 6],
        sin: [(L4, L4); 6],
        cos: [(L4, L4); 6],
        known: u8,
    ) {
        const { assert!(L4::N == 4) };
        debug_assert_eq!(self.n, 0);
        #[inline(always)]
        fn put<L4: Lanes>(row: &mut [f64; 8], (a, b): (L4, L4)) {
            let (lo, hi) = row.split_at_mut(4);
            a.store(lo.try_into().expect("four entries"));
            b.store(hi.try_into().expect("four entries"));
        }
        for k in 0..6 {
            put(&mut self.q[k], q[k]);
            put(&mut self.sin[k], sin[k]);
            put(&mut self.cos[k], cos[k]);
            self.known[k] = if known & (1 << k) != 0 { 0xff } else { 0 };
        }
        self.n = 8;
    }

    /// Keeps the branches of the bits of `keep`, in their order.
    fn keep(&mut self, keep: u8) {
        if keep == u8::MAX {
            return;
        }
        let mut known = [0u8; 6];
        let mut n = 0;
        for b in (0..8).filter(|&b| keep & (1 << b) != 0) {
            for (k, kept) in known.iter_mut().enumerate() {
                self.q[k][n] = self.q[k][b];
                self.sin[k][n] = self.sin[k][b];
                self.cos[k][n] = self.cos[k][b];
                *kept |= ((self.known[k] >> b) & 1) << n;
            }
            n += 1;
        }
        self.known = known;
        self.n = n;
    }

    /// Branch `b`'s joint values.
    fn branch(&self, b: usize) -> Branch {
        std::array::from_fn(|k| self.q[k][b])
    }

    fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn len(&self) -> usize {
        self.n
    }
}

/// Both bits `2l` and `2l + 1` for each bit `l` of a four-lane mask: the pair of branches of
/// each lane.
fn pairs(lanes: u32) -> u8 {
    (0..4)
        .filter(|&l| lanes & (1 << l) != 0)
        .fold(0, |m, l| m | 0b11 << (2 * l))
}

/// Parameters of an ortho-parallel arm with a spherical wrist. The solver's zero has the
/// lower and upper arm straight up; joints 2, 3 and 5 turn about y (positive tips the arm
/// toward +x), joints 1, 4 and 6 about z.
struct SwParams {
    a1: f64,
    a2: f64,
    b: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    c4: f64,
    offsets: [f64; 6],
}

fn ry(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}

fn rz(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

impl SwParams {
    /// The parameters of a spherical-wrist solver spec.
    fn of(spec: &SolverSpec) -> Option<SwParams> {
        match *spec {
            SolverSpec::SphericalWrist {
                a1,
                a2,
                b,
                c1,
                c2,
                c3,
                c4,
                offsets_rad,
            } => Some(SwParams {
                a1,
                a2,
                b,
                c1,
                c2,
                c3,
                c4,
                offsets: offsets_rad,
            }),
            _ => None,
        }
    }

    /// Forward kinematics in the solver's angles.
    fn fk(&self, t: &[f64]) -> Pose {
        let t23 = t[1] + t[2];
        let r = self.a1 + self.c2 * t[1].sin() + self.a2 * t23.cos() + self.c3 * t23.sin();
        let z = self.c1 + self.c2 * t[1].cos() - self.a2 * t23.sin() + self.c3 * t23.cos();
        let rot = rz(t[0]) * ry(t23) * rz(t[3]) * ry(t[4]) * rz(t[5]);
        let wrist = rz(t[0]) * Vector3::new(r, self.b, z);
        let flange = wrist + rot * Vector3::new(0.0, 0.0, self.c4);
        Pose::from_parts(Translation3::from(flange), rot)
    }
}

/// All geometric branches of an ortho-parallel arm with a spherical wrist (up to 8), in the
/// vendor's angles, or a proof that none exists. The trigonometry of [`trig`] and
/// written-out 3×3 products: the wrist's ZYZ angles come from `R₀₃ᵀ·R`, `R₀₃ = Rz(θ1)·Ry(θ2+θ3)`. The two joint-1 branches
/// and the two elbow branches (±ρ and s3 = ±1) go through the same formulas in the four
/// lanes of `L4` (+ρ, +ρ, −ρ, −ρ and s3 = +1, −1, +1, −1), each lane the scalar operations
/// in the scalar order.
#[inline(always)]
fn sw_branches<L4: Lanes>(
    p: &SwParams,
    t: &Frame,
    seed: &[f64; 6],
    out: &mut Branches,
) -> Result<(), Unreachable> {
    let rot = &t.r;
    let c = t.p - rot.column(2) * p.c4;
    let rho2 = c.x * c.x + c.y * c.y - p.b * p.b;
    if rho2 < 0.0 {
        return Err(Unreachable::TooClose {
            measured_from: "the axis of joint 1 (wrist centre)".to_string(),
            distance_m: (c.x * c.x + c.y * c.y).sqrt(),
            min_m: p.b.abs(),
        });
    }
    let rho = rho2.sqrt();
    let k = (p.a2 * p.a2 + p.c3 * p.c3).sqrt();
    let psi = trig::atan2(p.a2, p.c3);
    let zz = c.z - p.c1;
    let (smax, smin) = (p.c2 + k, (p.c2 - k).abs());
    let azimuth = trig::atan2(c.y, c.x);
    let seed_t4 = seed[3] + p.offsets[3];
    let seed_t6 = seed[5] + p.offsets[5];
    // The arm's quantities per joint-1 branch (in the two lanes of its elbow pair).
    let r = L4::from_fn(|l| if l < 2 { rho } else { -rho });
    let s3 = L4::from_fn(|l| if l % 2 == 0 { 1.0 } else { -1.0 });
    let t1 = L4::splat(azimuth) - trig::atan2_lanes(L4::splat(p.b), r);
    let (sn1, cs1) = trig::sin_cos_lanes(t1);
    let rr = r - p.a1;
    let s2 = rr * rr + zz * zz;
    let spans = [s2.lane(0).sqrt(), s2.lane(2).sqrt()];
    let cos3 = (s2 - p.c2 * p.c2 - k * k) / (2.0 * p.c2 * k);
    let reach = cos3
        .ge(L4::splat(-1.0 - 1e-12))
        .and(cos3.le(L4::splat(1.0 + 1e-12)));
    if reach.any() {
        let one = L4::splat(1.0);
        let acos3 = trig::acos_lanes(cos3.lt(-one).select(-one, cos3.gt(one).select(one, cos3)));
        let towards = trig::atan2_lanes(rr, L4::splat(zz));
        // θ1's sine and cosine, for the re-check, when the vendor's θ1 is the solver's.
        let known1 = u8::from(p.offsets[0] == 0.0);
        let t3 = s3 * acos3 - psi;
        let (sn3, cs3) = trig::sin_cos_lanes(t3);
        let wx = cs3 * p.a2 + sn3 * p.c3;
        let wz = L4::splat(p.c2) - sn3 * p.a2 + cs3 * p.c3;
        let t2 = towards - trig::atan2_lanes(wx, wz);
        // Wrist: R = Rz(θ1)·Ry(θ2+θ3)·[Rz(θ4)·Ry(θ5)·Rz(θ6)]; the bracket is ZYZ Euler.
        let (sa, ca) = trig::sin_cos_lanes(t2 + t3);
        // R₀₃ᵀ = Ry(θ2+θ3)ᵀ·Rz(θ1)ᵀ (rows ca·cs1, ca·sn1, −sa; −sn1, cs1, 0; sa·cs1, sa·sn1,
        // ca), times R as `mul3` writes it: rows 0 and 2 of M, and row 1's last entry.
        let r0 = [ca * cs1, ca * sn1, -sa];
        let r2 = [sa * cs1, sa * sn1, ca];
        let row =
            |r: &[L4; 3], j: usize| r[0] * rot[(0, j)] + r[1] * rot[(1, j)] + r[2] * rot[(2, j)];
        let m02 = row(&r0, 2);
        let (m20, m21, m22) = (row(&r2, 0), row(&r2, 1), row(&r2, 2));
        let m12 = -sn1 * rot[(0, 2)] + cs1 * rot[(1, 2)] + 0.0 * rot[(2, 2)];
        let sb = (m02 * m02 + m12 * m12).sqrt();
        let singular = sb.lt(L4::splat(WRIST_SINGULAR));
        let t5 = trig::atan2_lanes(sb, m22);
        let t4 = trig::atan2_lanes(m12, m02);
        let t6 = trig::atan2_lanes(m21, -m20);
        // The wrist pair of lane l as branches 2l and 2l + 1 (the second with θ4 + π, −θ5,
        // θ6 + π), in the vendor's angles; a singular lane keeps one branch, the lanes that
        // do not reach none.
        let o = &p.offsets;
        let vendor = |t: L4, k: usize| t - o[k];
        let pi = L4::splat(PI);
        let (zero, one) = (L4::splat(0.0), L4::splat(1.0));
        let same = |t: L4, k: usize| vendor(t, k).interleave(vendor(t, k));
        out.set_all(
            [
                same(t1, 0),
                same(t2, 1),
                same(t3, 2),
                vendor(t4, 3).interleave(vendor(t4 + pi, 3)),
                vendor(t5, 4).interleave(vendor(-t5, 4)),
                vendor(t6, 5).interleave(vendor(t6 + pi, 5)),
            ],
            [
                sn1.interleave(sn1),
                (zero, zero),
                (zero, zero),
                (zero, zero),
                (zero, zero),
                (zero, zero),
            ],
            [
                cs1.interleave(cs1),
                (one, one),
                (one, one),
                (one, one),
                (one, one),
                (one, one),
            ],
            known1,
        );
        let singular = singular.bits() & reach.bits();
        for l in (0..L4::N).filter(|&l| singular & (1 << l) != 0) {
            // Axes 4 and 6 in line: the lane's M in full, as the one-branch code computes it,
            // and the seed decides the split of θ4 ± θ6.
            let (sn1, cs1, sa, ca) = (sn1.lane(l), cs1.lane(l), sa.lane(l), ca.lane(l));
            let r03t = Matrix3::new(
                ca * cs1,
                ca * sn1,
                -sa,
                -sn1,
                cs1,
                0.0,
                sa * cs1,
                sa * sn1,
                ca,
            );
            let m = mul3(&r03t, rot);
            let (t4, t5, t6) = if m[(2, 2)] > 0.0 {
                // θ5 = 0: only θ4 + θ6 is determined.
                let sum = trig::atan2(m[(1, 0)], m[(0, 0)]);
                (seed_t4, 0.0, sum - seed_t4)
            } else {
                // θ5 = π: only θ4 − θ6 is determined.
                let diff = trig::atan2(-m[(0, 1)], m[(1, 1)]);
                (diff + seed_t6, PI, seed_t6)
            };
            for (k, t) in [(3, t4), (4, t5), (5, t6)] {
                out.q[k][2 * l] = t - o[k];
            }
        }
        // Of a singular lane's pair, only the first (the odd branches are the second ones).
        out.keep(pairs(reach.bits()) & !(pairs(singular) & 0b1010_1010));
    }
    if out.is_empty() {
        let nearest = spans.iter().copied().fold(f64::INFINITY, f64::min);
        let farthest = spans.iter().copied().fold(0.0, f64::max);
        return Err(if nearest > smax {
            Unreachable::OutOfReach {
                measured_from: "the axis of joint 2 (wrist centre)".to_string(),
                distance_m: nearest,
                reach_m: smax,
            }
        } else {
            Unreachable::TooClose {
                measured_from: "the axis of joint 2 (wrist centre)".to_string(),
                distance_m: farthest,
                min_m: smin,
            }
        });
    }
    Ok(())
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::lanes::F64x4;

    /// The three builds of the solver give the same answers bit for bit: the portable
    /// lanes, the SSE2 lanes and the AVX2 build (their arithmetic is the same IEEE
    /// operations; only their encoding differs).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_builds_answer_alike() {
        let avx = has_avx2();
        if !avx {
            eprintln!("this CPU has no AVX2: only the portable and SSE2 builds are compared");
        }
        let mut rng = crate::rng::SplitMix64::new(31);
        for name in ["ur5e", "abb_irb140"] {
            let m = RobotModel::shipped(name).unwrap();
            let spec = m.info.solver.clone();
            let mut solved = 0;
            for i in 0..20_000 {
                let q = m.random_joints(&mut rng);
                let mut p = m.fk(&q).unwrap();
                // Some out of reach or too close.
                if i % 4 == 1 {
                    p.translation.vector *= rng.range(0.0, 2.0);
                }
                let opts = IkOptions {
                    seed: (i % 2 == 0).then(|| m.random_joints(&mut rng)),
                    all_turns: i % 7 == 0,
                    ..IkOptions::default()
                };
                let portable = format!("{:?}", solve_with::<F64x4>(&m, &spec, &p, &opts));
                let sse2 = solve_with::<crate::lanes::Sse4>(&m, &spec, &p, &opts);
                solved += usize::from(matches!(sse2, IkOutcome::Solved { .. }));
                // `{:?}` prints each f64 so that it reads back to the same bits.
                assert_eq!(portable, format!("{sse2:?}"), "{name} {i}");
                if avx {
                    // SAFETY: the CPU has AVX2 and POPCNT (checked above).
                    let avx = unsafe { avx::solve_avx(&m, &spec, &p, &opts) };
                    assert_eq!(portable, format!("{avx:?}"), "{name} {i}");
                }
            }
            assert!(solved > 10_000, "{name}: {solved}");
        }
    }

    /// Every check of a kernel written on lanes, for one implementation of [`Lanes`] (the
    /// portable one has each check as its own test, in its module).
    pub(super) fn check_kernels_on<L: Lanes>() {
        crate::lanes::tests::check_lanes::<L>();
        crate::trig::tests::check_sin_cos_lanes::<L>();
        crate::trig::tests::check_atan2_acos_lanes::<L>();
        let mut rng = crate::rng::SplitMix64::new(8);
        let mut values: Vec<f64> = (0..100_000).map(|_| rng.range(-1e6, 1e6)).collect();
        values.extend([
            0.0,
            -0.0,
            0.5,
            -0.5,
            4.5e15,
            -4.5e15,
            1e300,
            f64::INFINITY,
            f64::NAN,
        ]);
        crate::trig::tests::check_floor_lanes::<L>(&values);
        crate::kinematics::tests::recheck_on_lanes_is_scalar::<L>();
        crate::ik::tests::check_wrap_lanes::<L>();
        check_representatives_lanes::<L>();
        check_stable_order::<L>();
    }

    /// The SSE2 lanes (what an x86-64 CPU without AVX2 runs) pass every check.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_sse2_lanes_pass_every_check() {
        check_kernels_on::<crate::lanes::Sse4>();
    }

    /// The representatives on lanes are the scalar ones, bit for bit, lane by lane.
    #[test]
    fn the_representatives_on_lanes_are_the_scalar_ones() {
        check_representatives_lanes::<F64x4>();
    }

    /// [`nearest_representative_lanes`] on `L` against [`nearest_representative`] lane by
    /// lane (the AVX build's four lanes call it too).
    pub(super) fn check_representatives_lanes<L: Lanes>() {
        use std::f64::consts::{PI, TAU};
        let mut rng = crate::rng::SplitMix64::new(22);
        let limits = [
            (-TAU, TAU),
            (-PI, PI),
            (-std::f64::consts::FRAC_PI_2, 1.9198621771937625),
            (-0.3, 0.2),
            (0.0, 12.0),
        ];
        let specials = [f64::NAN, f64::INFINITY, PI, -PI, TAU, 0.0, -0.0, 3.0 * TAU];
        for i in 0..1_000_000 {
            let (lo, hi) = limits[(rng.range(0.0, limits.len() as f64) as usize).min(4)];
            let mut v: [f64; 4] = std::array::from_fn(|l| {
                if l % 2 == 0 {
                    rng.range(-3.0 * TAU, 3.0 * TAU)
                } else {
                    rng.range(-PI, PI)
                }
            });
            if i % 97 == 0 {
                v[i % L::N] = specials[(i / 97) % specials.len()];
            }
            let to = rng.range(lo - 1.0, hi + 1.0);
            let got = nearest_representative_lanes(L::from_fn(|l| v[l]), lo, hi, to);
            for (l, &v) in v.iter().enumerate().take(L::N) {
                let want = nearest_representative(wrap(v), lo, hi, to).unwrap_or(f64::NAN);
                assert_eq!(
                    got.lane(l).to_bits(),
                    want.to_bits(),
                    "v {v}, limits [{lo}, {hi}], seed {to}"
                );
            }
        }
    }

    /// The order by rank is the library's stable sort by travel, ties included.
    #[test]
    fn the_solutions_are_ordered_as_a_stable_sort_orders_them() {
        check_stable_order::<F64x4>();
    }

    /// [`stable_order`] on `L4` against the library's stable sort (the AVX build's four
    /// lanes call it too).
    pub(super) fn check_stable_order<L4: Lanes>() {
        let mut rng = crate::rng::SplitMix64::new(41);
        for _ in 0..20_000 {
            let n = rng.range(0.0, 13.0) as usize;
            let mut found = Solutions::new();
            for i in 0..n {
                // Few distinct values, so that ties are common; zeros too.
                let travel = (rng.range(0.0, 4.0) as u32) as f64 * 0.5;
                found.found.push(Found {
                    travel,
                    q: [0.0; 6],
                    config: super::super::Configuration::Generic { turn: 0 },
                });
                if i < 8 {
                    found.travel[i] = travel;
                }
            }
            let f = &found.found;
            let mut want: Vec<usize> = (0..n).collect();
            want.sort_by(|&a, &b| f[a].travel.total_cmp(&f[b].travel));
            assert_eq!(stable_order::<L4>(&found).to_vec(), want);
        }
    }

    /// An arm branch whose wrist is singular (θ5 = 0, axes 4 and 6 in line) gives one
    /// solution, with joint 4 where the seed has it, not a wrist pair: the flipped twin
    /// would reach the same pose by another split of the same sum θ4 + θ6.
    #[test]
    fn a_singular_wrist_gives_one_solution_with_the_seeds_joint_4() {
        let m = RobotModel::shipped("abb_irb140").unwrap();
        let target = m.fk(&[0.3, 0.4, -0.2, 0.5, 0.0, 0.7]).unwrap();
        let seed = vec![0.1, 0.2, 0.0, 0.9, 0.0, 0.0];
        let opts = IkOptions {
            seed: Some(seed.clone()),
            ..IkOptions::default()
        };
        let IkOutcome::Solved { solutions } = m.ik(&target, &opts) else {
            panic!("the singular pose is reachable");
        };
        let q: Vec<Vec<f64>> = solutions
            .iter()
            .map(|s| s.joints.iter().copied().collect())
            .collect();
        for s in &q {
            let p = m.fk(s).unwrap();
            assert!((p.translation.vector - target.translation.vector).norm() < 1e-9);
            assert!(p.rotation.angle_to(&target.rotation) < 1e-9);
        }
        let singular: Vec<&Vec<f64>> = q.iter().filter(|s| s[4].abs() < 1e-9).collect();
        assert!(
            !singular.is_empty(),
            "the generating arm branch is singular: {q:?}"
        );
        for s in singular {
            assert!(
                (s[3] - seed[3]).abs() < 1e-12,
                "joint 4 from the seed: {s:?}"
            );
            let same_arm = q
                .iter()
                .filter(|o| (0..3).all(|k| (o[k] - s[k]).abs() < 1e-9))
                .count();
            assert_eq!(
                same_arm, 1,
                "one solution for the singular arm branch: {q:?}"
            );
        }
        // The geometry itself gives the singular arm branch one branch, not a wrist pair
        // whose second member the re-check would have to reject.
        let p = SwParams::of(&m.info.solver).expect("the IRB 140 has a spherical wrist");
        let mut branches = Branches::new();
        let seed6: [f64; 6] = std::array::from_fn(|k| seed[k]);
        sw_branches::<F64x4>(&p, &Frame::from_pose(&target), &seed6, &mut branches).unwrap();
        let all: Vec<Branch> = (0..branches.len()).map(|b| branches.branch(b)).collect();
        let generating = all
            .iter()
            .filter(|g| (0..3).all(|k| (g[k] - [0.3, 0.4, -0.2][k]).abs() < 1e-9))
            .count();
        assert_eq!(generating, 1, "{all:?}");
        assert_eq!(
            all.len(),
            7,
            "three wrist pairs and one singular branch: {all:?}"
        );
    }

    #[test]
    fn a_nan_value_has_no_representative() {
        assert_eq!(nearest_representative(f64::NAN, -3.0, 3.0, 0.0), None);
    }

    #[test]
    fn the_two_representatives_around_the_seed_are_the_nearest() {
        use std::f64::consts::{PI, TAU};
        let mut rng = crate::rng::SplitMix64::new(21);
        // The shipped robots' ranges, and narrow and one-sided ones.
        let limits = [
            (-TAU, TAU),
            (-PI, PI),
            (-std::f64::consts::FRAC_PI_2, 1.9198621771937625),
            (-4.014257279586958, 0.8726646259971648),
            (-6.981317007977318, 6.981317007977318),
            (-0.3, 0.2),
            (0.0, 12.0),
        ];
        for _ in 0..1_000_000 {
            let (lo, hi) = limits[(rng.range(0.0, limits.len() as f64) as usize).min(6)];
            let v = rng.range(-PI, PI);
            // Seeds mostly within the limits, some outside.
            let to = rng.range(lo - 1.0, hi + 1.0);
            let fast = nearest_representative(v, lo, hi, to);
            let bounded = nearest_representative_bounded(v, lo, hi, to);
            assert_eq!(
                fast.map(f64::to_bits),
                bounded.map(f64::to_bits),
                "v {v}, limits [{lo}, {hi}], seed {to}"
            );
        }
    }
}
