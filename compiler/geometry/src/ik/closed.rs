//! What every closed-form solver shares: from a family's geometric branches to the answer —
//! each joint's in-limit representative nearest the seed, the forward-kinematics re-check,
//! duplicates dropped, the configuration flags, the order by joint travel, and the proof
//! when every branch misses a limit. The families (`ur.rs`, `opw.rs`, `srs.rs`) only write
//! their geometry.

use super::{wrap, Configuration, IkOptions, IkOutcome, JointSolution, JointValues, Unreachable};
use crate::kinematics::{mul3, Frame};
use crate::pose::Pose;
use crate::robot_model::{RobotModel, SolverSpec};
use nalgebra::Matrix3;
use smallvec::SmallVec;

/// Below this |sin θ| a wrist is treated as singular: the two axes that θ separates line
/// up, only their sum (or difference) is determined, and the seed decides the split.
pub(super) const WRIST_SINGULAR: f64 = 1e-10;

/// One geometric branch: the joint values (rad) of up to 7 joints, in the vendor's
/// angles, and the sines and cosines the family computed on the way.
#[derive(Debug, Clone, Copy)]
pub(super) struct Branch {
    /// The joint values.
    pub(super) q: [f64; 7],
    /// `Some((t, sin t, cos t))` where the branch computed `libm::sincos(t)` of joint `i`'s
    /// family angle `t`; the re-check takes them when the returned value's family angle is
    /// `t` to the bit, so it computes exactly what it would compute afresh.
    pub(super) trig: [Option<(f64, f64, f64)>; 7],
    /// `Some(k)`: this branch is the twin of branch `k` of a spherical wrist or shoulder,
    /// `(a + π, −b, c − π)` for `(a, b, c)`, the same rotation; it reaches the target if
    /// branch `k` does (up to the rounding of adding π), so it shares its re-check.
    pub(super) twin_of: Option<usize>,
    /// The family's sign choices that made this branch, as bits (each family documents its
    /// own): the same key names the same formulas at every target, so a linear move can
    /// ask for the branch of its previous sample alone ([`IkOptions::branch_key`]).
    pub(super) key: u8,
}

impl Branch {
    /// The branch `key` of the values `q`, no sines known yet.
    pub(super) fn new(key: u8, q: [f64; 7]) -> Branch {
        Branch {
            q,
            trig: [None; 7],
            twin_of: None,
            key,
        }
    }

    /// Records `sincos(t)` as computed for joint `i`'s family angle `t`.
    pub(super) fn knows(mut self, i: usize, t: f64, (s, c): (f64, f64)) -> Branch {
        self.trig[i] = Some((t, s, c));
        self
    }

    /// Marks this branch as the twin of branch `k`.
    pub(super) fn twin_of(mut self, k: Option<usize>) -> Branch {
        self.twin_of = k;
        self
    }
}

/// A family's branches of one query (up to 8).
pub(super) type Branches = SmallVec<[Branch; 8]>;

/// What `finish` needs of a family: its angles and its forward kinematics.
pub(super) trait Family {
    /// The family's angle of vendor joint `i` at `v` (rad).
    fn angle(&self, i: usize, v: f64) -> f64;
    /// The flange frame from the sines and cosines of the family's angles of every joint.
    fn flange(&self, sc: &[(f64, f64); 7]) -> Frame;
}

/// The accepted distance of a closed-form solution from the target, squared: the
/// tolerance or 1e-9, whichever is larger (closed-form solutions are exact up to rounding,
/// so a tight numeric tolerance does not reject them). The rotation's is of the Frobenius
/// norm of `R − T`, `8·sin²(θ/2)` at an angle `θ` between them.
#[derive(Debug, Clone, Copy)]
struct Tolerance {
    position2: f64,
    rotation2: f64,
}

impl Tolerance {
    fn of(opts: &IkOptions) -> Tolerance {
        let p = opts.position_tolerance_m.max(1e-9);
        // `max` first: a NaN tolerance is 1e-9; beyond π every rotation is within it.
        let angle = opts.orientation_tolerance_rad.max(1e-9);
        let half = libm::sin(0.5 * angle.min(std::f64::consts::PI));
        Tolerance {
            position2: p * p,
            rotation2: 8.0 * half * half,
        }
    }

    /// Whether `f` is within the tolerance of `t`.
    fn accepts(&self, f: &Frame, t: &Frame) -> bool {
        let dp = f.p - t.p;
        let dr = f.r - t.r;
        dp.norm_squared() <= self.position2 && dr.norm_squared() <= self.rotation2
    }
}

/// A solution found: its travel from the seed, its joints, its flags and its branch key.
type Found = (f64, [f64; 7], Configuration, u8);

/// Whether a family computes the branch of key `key`, given the query's
/// [`IkOptions::branch_key`]: every one, or only that one. `mask` selects the bits decided so
/// far (a family skips a whole sub-loop whose bits already differ).
#[inline]
pub(super) fn wanted(only: Option<u8>, key: u8, mask: u8) -> bool {
    only.is_none_or(|k| k & mask == key & mask)
}

/// A closed form's failure that proves nothing (a search that sampled, or fewer branches
/// than all asked for).
pub(super) fn no_proof() -> IkOutcome {
    IkOutcome::NoSolutionFound {
        attempts: 1,
        iterations: 0,
        best_position_error_m: f64::NAN,
        best_orientation_error_rad: f64::NAN,
        timed_out: false,
    }
}

/// What a closed form's query gives when it was asked for one branch
/// ([`IkOptions::branch_key`]): a failure among fewer branches proves nothing, so it is
/// never `Unreachable`.
pub(super) fn keyed(opts: &IkOptions, outcome: IkOutcome) -> IkOutcome {
    match outcome {
        IkOutcome::Unreachable { .. } if opts.branch_key.is_some() => no_proof(),
        other => other,
    }
}

/// The query of a family solved at one point of its (non-redundant) geometry: its
/// geometric branches (`branches(target frame, seed, the key asked for, out)`), then
/// [`finish`].
pub(super) fn solve_branches<F: Family>(
    family: &F,
    model: &RobotModel,
    target: &Pose,
    opts: &IkOptions,
    branches: impl FnOnce(&Frame, &[f64; 7], Option<u8>, &mut Branches) -> Result<(), Unreachable>,
) -> IkOutcome {
    let seed = seed_array(model, opts);
    let frame = Frame::from_pose(target);
    let mut b = Branches::new();
    match branches(&frame, &seed, opts.branch_key, &mut b) {
        Ok(()) => finish(family, model, target, &frame, opts, &seed, &b, None),
        Err(reason) => IkOutcome::Unreachable { reason },
    }
}

/// The answer of a closed-form query from its geometric `branches` (each `dof` values long):
/// limits, representatives, the re-check by the family's forward kinematics (which the
/// loader holds to the URDF chain's, `RobotModel::check_solver`), flags, order.
/// `arm_angle` is recorded on the solutions (S-R-S arms).
#[allow(clippy::too_many_arguments)]
pub(super) fn finish(
    family: &impl Family,
    model: &RobotModel,
    target: &Pose,
    frame: &Frame,
    opts: &IkOptions,
    seed: &[f64; 7],
    branches: &[Branch],
    arm_angle: Option<f64>,
) -> IkOutcome {
    let dof = model.dof();
    let tol = Tolerance::of(opts);
    let flags = super::config::FlagContext::new(model, target);
    let mut found: SmallVec<[Found; 8]> = SmallVec::new();
    let push = |q: &[f64], config: Configuration, key: u8, found: &mut SmallVec<[Found; 8]>| {
        // Branches coincide at singular configurations (θ3 = 0, θ5 = 0, …): keep one.
        if found
            .iter()
            .any(|(_, s, _, _)| s.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9))
        {
            return;
        }
        let travel: f64 = q.iter().zip(seed).map(|(a, b)| (a - b).abs()).sum();
        let mut joints = [0.0; 7];
        joints[..q.len()].copy_from_slice(q);
        found.push((travel, joints, config, key));
    };
    // The family angles of the branches so far and the sines and cosines computed of them:
    // branches share joint values (a wrist's twins share the arm's), computed once. In
    // place, one row per branch (families give at most 8).
    let mut angles = [[0.0f64; 7]; 8];
    let mut known: [[Option<(f64, f64)>; 7]; 8] = [[None; 7]; 8];
    // Per branch: whether it passed the re-check, if it was made (for its twin).
    let mut verdict: [Option<bool>; 8] = [None; 8];
    let mut in_limits = 0;
    for (index, b) in branches.iter().enumerate() {
        let mut q = [0.0; 7];
        let mut ok = true;
        for (i, j) in model.joints.iter().enumerate() {
            match nearest_representative(wrap(b.q[i]), j.limits.lower, j.limits.upper, seed[i]) {
                Some(v) => q[i] = v,
                None => ok = false,
            }
        }
        if !ok {
            continue;
        }
        let row = index.min(7);
        for i in 0..dof {
            let a = family.angle(i, q[i]);
            angles[row][i] = a;
            known[row][i] = match b.trig[i] {
                Some((t, s, c)) if t.to_bits() == a.to_bits() => Some((s, c)),
                _ => (0..row)
                    .find(|&k| angles[k][i].to_bits() == a.to_bits() && known[k][i].is_some())
                    .and_then(|k| known[k][i]),
            };
        }
        in_limits += 1;
        let (angles, known) = (&angles[row], &mut known[row]);
        let mut trig = |i: usize| *known[i].get_or_insert_with(|| libm::sincos(angles[i]));
        let q = &q[..dof];
        let config = flags.flags_with(model, q, &mut trig);
        if let Some(keep) = &opts.branch {
            if !crate::path::same_branch(&config, keep) {
                continue;
            }
        }
        let twin = b.twin_of.and_then(|k| verdict.get(k).copied().flatten());
        let reaches = twin.unwrap_or_else(|| {
            let sc: [(f64, f64); 7] = std::array::from_fn(&mut trig);
            tol.accepts(&family.flange(&sc), frame)
        });
        if let Some(v) = verdict.get_mut(index) {
            *v = Some(reaches);
        }
        if reaches {
            if opts.all_turns {
                for v in super::turn_variants(model, q) {
                    let config = flags.flags(model, &v);
                    push(&v, config, b.key, &mut found);
                }
            } else {
                push(q, config, b.key, &mut found);
            }
            continue;
        }
        // Rounding near a singularity can leave a closed-form branch slightly off: polish
        // it numerically from where it is (the numeric solver re-checks by the URDF
        // chain); drop it if that fails.
        let polish = IkOptions {
            seed: Some(q.to_vec()),
            max_attempts: 1,
            max_iterations: 20,
            null_space_gain: 0.0,
            ..opts.clone()
        };
        let polished = match model.ik_numeric(target, &polish) {
            IkOutcome::Solved { solutions } if solutions[0].travel_from(q) < 1e-3 => {
                solutions[0].joints.clone()
            }
            _ => continue,
        };
        let config = flags.flags(model, &polished);
        if let Some(keep) = &opts.branch {
            if !crate::path::same_branch(&config, keep) {
                continue;
            }
        }
        if opts.all_turns {
            for v in super::turn_variants(model, &polished) {
                let config = flags.flags(model, &v);
                push(&v, config, b.key, &mut found);
            }
        } else {
            push(&polished, config, b.key, &mut found);
        }
    }

    if found.is_empty() {
        if in_limits == 0 {
            if let Some((_, joint, needed)) = best_miss(model, branches, seed) {
                let j = &model.joints[joint];
                return IkOutcome::Unreachable {
                    reason: Unreachable::JointLimit {
                        joint: joint + 1,
                        joint_name: j.name.clone(),
                        needed_rad: needed,
                        lower_rad: j.limits.lower,
                        upper_rad: j.limits.upper,
                        branches: branches.len(),
                    },
                };
            }
        }
        // Geometry said reachable but no branch survived the re-check: a numeric failure,
        // not a proof.
        return IkOutcome::NoSolutionFound {
            attempts: branches.len() as u32,
            iterations: 0,
            best_position_error_m: f64::NAN,
            best_orientation_error_rad: f64::NAN,
            timed_out: false,
        };
    }
    // Nearest the seed first (a stable sort: equal travels keep the branch order).
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut solutions = Vec::with_capacity(found.len());
    solutions.extend(found.iter().map(|(_, q, config, key)| JointSolution {
        joints: JointValues::from_slice(&q[..dof]),
        config: config.clone(),
        arm_angle_rad: arm_angle,
        branch_key: Some(*key),
    }));
    IkOutcome::Solved { solutions }
}

/// Of the branches with a joint out of limits, the one that misses least (by the sum over
/// its joints of how far the representative nearest the limits is outside them), as
/// `(total, joint that misses most, the value it would need)`: the proof when no solution
/// is found. `None` if no branch misses.
fn best_miss(model: &RobotModel, branches: &[Branch], seed: &[f64]) -> Option<(f64, usize, f64)> {
    let mut best: Option<(f64, usize, f64)> = None;
    for b in branches {
        let mut miss: Option<(f64, usize, f64)> = None;
        let mut total_miss = 0.0;
        for (i, j) in model.joints.iter().enumerate() {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            let principal = wrap(b.q[i]);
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

/// Of `v + 2πk` within `[lo, hi]`, the one nearest `to`; ties (a seed exactly between two
/// representatives) go to the smaller magnitude. `None` if no representative is in limits
/// (or `v` is not finite).
#[inline]
pub(super) fn nearest_representative(v: f64, lo: f64, hi: f64, to: f64) -> Option<f64> {
    // The common case, without the four roundings below: `v` itself in limits and within
    // less than half a turn of `to`, so every other representative is more than half a
    // turn away (3 < π leaves room for rounding); what the general search returns too.
    if v >= lo && v <= hi && (to - v).abs() < 3.0 {
        return Some(v);
    }
    // The next case: of the two representatives either side of `to`, those in limits.
    // Any other is farther from `to` than the one on its side, and outside the limits if
    // that one is; so if one of the two is in limits, the nearest of them is the answer
    // (the candidates and the tie rule of the general search below, without its bounds).
    let k0 = ((to - v) / std::f64::consts::TAU).floor();
    if k0.is_finite() {
        let x0 = v + k0 * std::f64::consts::TAU;
        let x1 = v + (k0 + 1.0) * std::f64::consts::TAU;
        match (x0 >= lo && x0 <= hi, x1 >= lo && x1 <= hi) {
            (true, true) => {
                let (d0, d1) = ((x0 - to).abs(), (x1 - to).abs());
                return Some(if d1 < d0 || (d1 == d0 && x1.abs() < x0.abs()) {
                    x1
                } else {
                    x0
                });
            }
            (true, false) => return Some(x0),
            (false, true) => return Some(x1),
            (false, false) => {}
        }
    }
    nearest_representative_search(v, lo, hi, to)
}

/// [`nearest_representative`] beyond its common case.
#[inline(never)]
fn nearest_representative_search(v: f64, lo: f64, hi: f64, to: f64) -> Option<f64> {
    use std::f64::consts::TAU;
    let k_lo = if lo.is_finite() {
        ((lo - v) / TAU).ceil()
    } else {
        f64::NEG_INFINITY
    };
    let k_hi = if hi.is_finite() {
        ((hi - v) / TAU).floor()
    } else {
        f64::INFINITY
    };
    // NaN (a non-finite branch value) is out too: `clamp` below must not see it.
    if k_lo > k_hi || k_lo.is_nan() || k_hi.is_nan() || !v.is_finite() {
        return None;
    }
    let ideal = (to - v) / TAU;
    let mut best: Option<f64> = None;
    for k in [ideal.floor(), ideal.ceil()] {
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

/// The seed of a query ([`RobotModel::seed_of`]) as a fixed array (the first `dof` used),
/// without the `Vec`.
pub(super) fn seed_array(model: &RobotModel, opts: &IkOptions) -> [f64; 7] {
    let mut out = [0.0; 7];
    match &opts.seed {
        Some(s) if s.len() == model.dof() && s.iter().all(|v| v.is_finite()) => {
            for (o, v) in out.iter_mut().zip(s) {
                *o = *v;
            }
        }
        _ => {
            for (o, d) in out.iter_mut().zip(&model.info.home_deg) {
                *o = d.to_radians();
            }
        }
    }
    out
}

/// The forward kinematics of a closed-form solver's own parametrisation, used to check at
/// load time that its parameters describe the same robot as the URDF.
pub(crate) fn closed_form_fk(spec: &SolverSpec, q: &[f64]) -> Option<Pose> {
    match spec {
        SolverSpec::Ur { .. } => super::ur::fk(&super::ur::UrParams::of(spec)?, q),
        SolverSpec::Opw { .. } => super::opw::fk(&super::opw::OpwParams::of(spec)?, q),
        SolverSpec::Srs { .. } => super::srs::fk(&super::srs::SrsParams::of(spec)?, q),
        SolverSpec::Numeric => None,
    }
    .map(Frame::to_pose)
}

/// `atan2(y, x)` with every zero argument's sign dropped, so that `atan2(±0, −x)` is π, not
/// ±π by the sign of a rounding zero.
#[inline]
pub(super) fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y + 0.0, x + 0.0)
}

/// `acos` of a cosine that rounding may have pushed just outside [−1, 1] (by at most
/// `slack`); `None` if it is farther out.
#[inline]
pub(super) fn acos_clamped(c: f64, slack: f64) -> Option<f64> {
    if c.abs() <= 1.0 {
        Some(libm::acos(c))
    } else if c.abs() <= 1.0 + slack {
        Some(if c > 0.0 { 0.0 } else { std::f64::consts::PI })
    } else {
        None
    }
}

/// `Rz(a)·Ry(b)·Rz(c)`, the rotation of a spherical wrist (or shoulder) of z, y, z axes.
pub(super) fn rot_zyz(a: f64, b: f64, c: f64) -> Matrix3<f64> {
    mul3(&mul3(&rot_z(a), &rot_y(b)), &rot_z(c))
}

/// A rotation about z.
pub(super) fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = libm::sincos(a);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// A rotation about y.
pub(super) fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = libm::sincos(a);
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// The z-y-z angles `(a, b, c)` of `m = Rz(a)·Ry(b)·Rz(c)`: both branches (`b ≥ 0` and its
/// twin `(a + π, −b, c − π)`), or, when `sin b` vanishes (the outer axes line up and only
/// `a ± c` is determined), one, with `a` taken from `seed_a`.
pub(super) fn zyz_angles(m: &Matrix3<f64>, seed_a: f64) -> SmallVec<[[f64; 3]; 2]> {
    let sb = libm::hypot(m[(0, 2)], m[(1, 2)]);
    let b = atan2(sb, m[(2, 2)]);
    let mut out = SmallVec::new();
    if libm::sin(b).abs() < WRIST_SINGULAR {
        let a = seed_a;
        let c = if m[(2, 2)] > 0.0 {
            // Rz(a + c): c = (a + c) − a.
            atan2(m[(1, 0)], m[(0, 0)]) - a
        } else {
            // Rz(a)·Ry(π)·Rz(c) = Ry(π)·Rz(c − a).
            atan2(m[(1, 0)], -m[(0, 0)]) + a
        };
        out.push([
            a,
            if m[(2, 2)] > 0.0 {
                0.0
            } else {
                std::f64::consts::PI
            },
            c,
        ]);
        return out;
    }
    let a = atan2(m[(1, 2)], m[(0, 2)]);
    let c = atan2(m[(2, 1)], -m[(2, 0)]);
    out.push([a, b, c]);
    out.push([a + std::f64::consts::PI, -b, c - std::f64::consts::PI]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zyz_angles_rebuild_the_rotation() {
        let mut rng = crate::rng::SplitMix64::new(5);
        for i in 0..20_000 {
            let (a, mut b, c) = (
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            );
            if i % 10 == 0 {
                b = if i % 20 == 0 {
                    0.0
                } else {
                    std::f64::consts::PI
                };
            }
            let m = rot_zyz(a, b, c);
            let got = zyz_angles(&m, 0.4);
            assert_eq!(got.len(), if i % 10 == 0 { 1 } else { 2 });
            for [x, y, z] in got {
                let back = rot_zyz(x, y, z);
                assert!((back - m).abs().max() < 1e-12, "{a} {b} {c}: {x} {y} {z}");
            }
        }
    }

    #[test]
    fn a_nan_value_has_no_representative() {
        assert_eq!(nearest_representative(f64::NAN, -3.0, 3.0, 0.0), None);
    }

    /// The representative nearest the seed against the exhaustive list.
    #[test]
    fn the_nearest_representative_is_the_nearest_in_limits() {
        use std::f64::consts::{PI, TAU};
        let mut rng = crate::rng::SplitMix64::new(21);
        let limits = [
            (-TAU, TAU),
            (-PI, PI),
            (-std::f64::consts::FRAC_PI_2, 1.9198621771937625),
            (-4.014257279586958, 0.8726646259971648),
            (-6.981317007977318, 6.981317007977318),
            (-0.3, 0.2),
            (0.0, 12.0),
        ];
        for _ in 0..200_000 {
            let (lo, hi) = limits[(rng.range(0.0, limits.len() as f64) as usize).min(6)];
            let v = rng.range(-PI, PI);
            let to = rng.range(lo - 1.0, hi + 1.0);
            let got = nearest_representative(v, lo, hi, to);
            let all = super::super::representatives(v, lo, hi, true);
            let want = all
                .iter()
                .copied()
                .min_by(|a, b| (a - to).abs().total_cmp(&(b - to).abs()));
            match (got, want) {
                (Some(g), Some(w)) => assert!((g - to).abs() <= (w - to).abs() + 1e-12),
                (None, None) => {}
                other => panic!("v {v}, limits [{lo}, {hi}], seed {to}: {other:?}"),
            }
        }
    }
}
