//! Numeric IK for any serial chain: Levenberg–Marquardt on the geometric Jacobian, joint
//! limits by clamping, redundancy resolved by a null-space pull toward the seed, random
//! restarts from a deterministic generator, an iteration cap and a wall-clock cap.

use super::{IkOptions, IkOutcome, JointSolution};
use crate::kinematics::{jjt, Frame};
use crate::pose::{orientation_error, Pose};
use crate::rng::SplitMix64;
use crate::robot_model::RobotModel;
use nalgebra::{Cholesky, Matrix6, Rotation3, UnitQuaternion, Vector6, U6};
use std::time::Instant;

pub(super) fn solve(model: &RobotModel, target: &Pose, opts: &IkOptions) -> IkOutcome {
    if let Some(reason) = model.reach_check(target) {
        return IkOutcome::Unreachable { reason };
    }
    let n = model.dof();
    let seed = model.seed_of(opts);
    let started = Instant::now();
    let mut rng = SplitMix64::new(opts.rng_seed);
    let mut ws = Workspace::new(n);
    let target = Target {
        frame: Frame::from_pose(target),
        rotation: target.rotation,
    };
    let mut iterations = 0u32;
    let mut best = (f64::INFINITY, f64::INFINITY);
    let mut timed_out = false;
    let attempts = opts.max_attempts.max(1);
    let mut tried = 0;
    for attempt in 0..attempts {
        if attempt > 0 && started.elapsed() > opts.time_limit {
            timed_out = true;
            break;
        }
        tried += 1;
        let start: Vec<f64> = if attempt == 0 {
            clamp(model, &seed)
        } else {
            model.random_joints(&mut rng)
        };
        let (q, its, err) = descend(model, &target, &start, &seed, opts, &mut ws, started);
        iterations += its;
        if err.0 < best.0 {
            best = err;
        }
        if let Some(q) = q {
            if model.verify_frame(&q, &target.frame, opts) {
                let config = model.configuration(&q);
                return IkOutcome::Solved {
                    solutions: vec![JointSolution {
                        arm_angle_rad: model.arm_angle(&q),
                        joints: q.into(),
                        config,
                        branch_key: None,
                    }],
                };
            }
        }
    }
    IkOutcome::NoSolutionFound {
        attempts: tried,
        iterations,
        best_position_error_m: best.0,
        best_orientation_error_rad: best.1,
        timed_out,
    }
}

/// Scratch buffers reused across iterations and restarts (no allocation per iteration).
struct Workspace {
    jac: nalgebra::Matrix6xX<f64>,
    /// The Jacobian at the trial step (the next `jac` if the step is taken).
    jac_new: nalgebra::Matrix6xX<f64>,
    q: Vec<f64>,
    q_new: Vec<f64>,
    dq: Vec<f64>,
    z: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        Workspace {
            jac: nalgebra::Matrix6xX::zeros(n),
            jac_new: nalgebra::Matrix6xX::zeros(n),
            q: vec![0.0; n],
            q_new: vec![0.0; n],
            dq: vec![0.0; n],
            z: vec![0.0; n],
        }
    }
}

fn clamp(model: &RobotModel, q: &[f64]) -> Vec<f64> {
    model
        .joints
        .iter()
        .zip(q)
        .map(|(j, v)| v.clamp(j.limits.lower, j.limits.upper))
        .collect()
}

/// The Cartesian error `target ⊖ current`: position difference and rotation vector of
/// `R_target·R_currentᵀ`, both in the base frame.
fn error(target: &Target, current: &Frame) -> Vector6<f64> {
    let dp = target.frame.p - current.p;
    let current_q =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(current.r));
    let dr = orientation_error(&target.rotation, &current_q);
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// The target in both forms the solver needs.
struct Target {
    frame: Frame,
    rotation: UnitQuaternion<f64>,
}

/// `chol.solve(b)`, kept out of line: inlined into the iteration it made the solver's
/// loop about 1 % more instructions (register pressure and copies), for the same result.
#[inline(never)]
fn chol_solve(chol: &Cholesky<f64, U6>, b: &Vector6<f64>) -> Vector6<f64> {
    chol.solve(b)
}

fn split_norms(e: &Vector6<f64>) -> (f64, f64) {
    (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
}

/// `out = Jᵀ·y`.
fn jt_mul(j: &nalgebra::Matrix6xX<f64>, y: &Vector6<f64>, out: &mut [f64]) {
    for (o, col) in out.iter_mut().zip(j.column_iter()) {
        *o = col.dot(y);
    }
}

/// `J·z`.
fn j_mul(j: &nalgebra::Matrix6xX<f64>, z: &[f64]) -> Vector6<f64> {
    let mut out = Vector6::zeros();
    for (col, &v) in j.column_iter().zip(z) {
        out += col * v;
    }
    out
}

/// One start: returns the converged joints (if any), iterations used, and the best
/// (position, orientation) error reached.
fn descend(
    model: &RobotModel,
    target: &Target,
    start: &[f64],
    seed: &[f64],
    opts: &IkOptions,
    ws: &mut Workspace,
    started: Instant,
) -> (Option<Vec<f64>>, u32, (f64, f64)) {
    let n = model.dof();
    ws.q.copy_from_slice(start);
    let mut lambda = 1e-3;
    let current = model.jacobian_into(&ws.q, &mut ws.jac);
    let mut e = error(target, &current);
    let mut cost = e.norm_squared();
    let mut best = split_norms(&e);
    let redundant = n > 6 && opts.null_space_gain > 0.0;
    let mut its = 0;
    while its < opts.max_iterations {
        let (ep, eo) = split_norms(&e);
        if ep <= opts.position_tolerance_m && eo <= opts.orientation_tolerance_rad {
            return (Some(ws.q.clone()), its, (ep, eo));
        }
        if its % 16 == 15 && started.elapsed() > opts.time_limit {
            break;
        }
        its += 1;
        let j = &ws.jac;
        let a = jjt(j) + Matrix6::identity() * lambda;
        let Some(chol) = a.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let y = chol_solve(&chol, &e);
        jt_mul(j, &y, &mut ws.dq);
        // The damped projection is not exact, so the self-motion would disturb the last
        // digits of convergence: pull toward the seed only while still far from the target.
        if redundant && (ep > 1e-4 || eo > 1e-4) {
            // Null-space pull toward the seed: z − Jᵀ(JJᵀ + λI)⁻¹J z keeps the task error to
            // first order and moves the self-motion (for the iiwa, the arm angle) toward it.
            for ((z, s), q) in ws.z.iter_mut().zip(seed).zip(&ws.q) {
                *z = (s - q) * opts.null_space_gain;
            }
            let w = chol_solve(&chol, &j_mul(j, &ws.z));
            for ((d, z), col) in ws.dq.iter_mut().zip(&ws.z).zip(j.column_iter()) {
                *d += z - col.dot(&w);
            }
        }
        // Keep steps local: the linearisation is poor beyond a fraction of a radian.
        let max_step = ws.dq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        if max_step > 0.4 {
            let k = 0.4 / max_step;
            for d in &mut ws.dq {
                *d *= k;
            }
        }
        for (((v, q), d), jt) in ws
            .q_new
            .iter_mut()
            .zip(&ws.q)
            .zip(&ws.dq)
            .zip(&model.joints)
        {
            *v = (q + d).clamp(jt.limits.lower, jt.limits.upper);
        }
        // The trial step's flange by the Jacobian's own forward pass (the same frame, bit
        // for bit, as `fk_frame`): most steps are taken, and the next iteration needs the
        // Jacobian there.
        let pose_new = model.jacobian_into(&ws.q_new, &mut ws.jac_new);
        let e_new = error(target, &pose_new);
        let cost_new = e_new.norm_squared();
        if cost_new < cost {
            std::mem::swap(&mut ws.q, &mut ws.q_new);
            std::mem::swap(&mut ws.jac, &mut ws.jac_new);
            e = e_new;
            cost = cost_new;
            lambda = (lambda * 0.2).max(1e-12);
            let norms = split_norms(&e);
            if norms.0 < best.0 {
                best = norms;
            }
        } else {
            lambda *= 8.0;
            if lambda > 1e6 {
                // Stuck at a local minimum or a joint limit: give up on this start.
                break;
            }
        }
    }
    let (ep, eo) = split_norms(&e);
    if ep <= opts.position_tolerance_m && eo <= opts.orientation_tolerance_rad {
        return (Some(ws.q.clone()), its, (ep, eo));
    }
    (None, its, best)
}
