//! Named poses (`pose home: joints [..] deg`, `pose over_bin: at [..] mm rot [..] deg`):
//! each declaration is checked against the robot once (its joints fit the arm and lie
//! within their limits; a TCP pose has a joint solution), and a joint move to a joint pose
//! goes to exactly its joints, not to another solution of the same TCP pose.

use crate::{unreachable_failure, Failure, TaskVerifier};
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_geometry::ik::{IkOptions, IkOutcome, JointSolution};
use robotc_geometry::pose::{self, Pose};
use robotc_geometry::RobotModel;
use robotc_sema::ir::{Solution, Target};
use robotc_sema::model::{PoseValue, Program, Robot};

/// The joints of a target that is a joint pose.
pub(crate) fn joint_pose<'p>(p: &'p Program, t: &Target) -> Option<&'p [f64]> {
    match t {
        Target::Pose { pose } => match &p.poses[*pose].value {
            PoseValue::Joints(q) => Some(q),
            PoseValue::Tcp(_) => None,
        },
        _ => None,
    }
}

/// Why joints `q` do not fit `model`: a count other than its joints', or a joint beyond
/// its limits.
fn joints_problem(model: &RobotModel, q: &[f64]) -> Option<String> {
    if q.len() != model.dof() {
        return Some(format!(
            "gives {} joint values, and {} has {} joints",
            q.len(),
            model.name(),
            model.dof()
        ));
    }
    let (j, v) = model.first_limit_violation(q, 1e-9)?;
    let l = &model.joints[j].limits;
    Some(format!(
        "needs joint {} at {:.1}°, outside its limits {}",
        j + 1,
        v.to_degrees(),
        robotc_geometry::ik::format_limits(l.lower, l.upper)
    ))
}

/// Checks every named pose of `robot_id` against the arm: E1201 for joints that do not fit
/// it, E1200 for a TCP pose without a joint solution. At each declaration.
pub(crate) fn check_declared(
    p: &Program,
    model: &RobotModel,
    robot: &Robot,
    robot_id: usize,
) -> Vec<Diagnostic> {
    let base = pose::from_xyz_rpy(robot.base.xyz, robot.base.rpy);
    let tcp = match &robot.tool {
        Some(t) => pose::from_xyz_rpy(t.tcp.xyz, t.tcp.rpy),
        None => Pose::identity(),
    };
    let robot_name = format!("{} ({})", robot.name, model.name());
    let mut out = Vec::new();
    for np in p.poses.iter().filter(|x| x.robot == robot_id) {
        match &np.value {
            PoseValue::Joints(q) => {
                if let Some(why) = joints_problem(model, q) {
                    out.push(
                        Diagnostic::error(
                            codes::POSE_JOINTS,
                            format!("the pose `{}` {why}", np.name),
                            np.span,
                        )
                        .with_primary_message(format!("not a configuration of {robot_name}"))
                        .with_help(format!(
                            "give {} joint angles within the limits of {}",
                            model.dof(),
                            model.name()
                        )),
                    );
                }
            }
            PoseValue::Tcp(at) => {
                let flange = base.inverse() * pose::from_xyz_rpy(at.xyz, at.rpy) * tcp.inverse();
                let opts = IkOptions {
                    time_limit: std::time::Duration::from_secs(3600),
                    ..IkOptions::seeded(&model.home())
                };
                let why = match model.ik(&flange, &opts) {
                    IkOutcome::Solved { .. } => continue,
                    IkOutcome::Unreachable { reason } => {
                        let describe = format!("the pose `{}`", np.name);
                        let f = unreachable_failure(&reason, &describe, &robot_name);
                        (f.message, f.help)
                    }
                    _ => (
                        format!(
                            "no joint solution found for the pose `{}` on {robot_name} (the numeric solver did not converge)",
                            np.name
                        ),
                        Some("move the pose toward the middle of the workspace".into()),
                    ),
                };
                out.push(
                    Diagnostic::error(codes::POSE_UNREACHABLE, why.0, np.span)
                        .with_primary_message(format!("{robot_name} cannot reach this pose"))
                        .with_help_opt(why.1),
                );
            }
        }
    }
    out
}

impl TaskVerifier<'_> {
    /// A joint move to exactly the joints `q` of a joint pose (checked like any joint
    /// move: limits, the path's collisions, a planned path when the direct one is blocked).
    pub(crate) fn joint_move_to_joints(
        &mut self,
        q: &[f64],
        describe: &str,
        involved: &[usize],
    ) -> Result<Solution, Failure> {
        if let Some(why) = joints_problem(self.model, q) {
            return Err(Failure::new(
                codes::POSE_JOINTS,
                format!("{describe} {why}"),
                Some(format!(
                    "give {} joint angles within the limits of {}",
                    self.model.dof(),
                    self.model.name()
                )),
            ));
        }
        let tcp_world = self.tcp_at(q);
        let flange = self.flange_in_base(&tcp_world);
        let solutions = [JointSolution {
            joints: q.iter().copied().collect(),
            config: self.model.configuration(q),
            arm_angle_rad: None,
            branch_key: None,
        }];
        self.joint_move_among(&flange, &tcp_world, &solutions, None, describe, involved)
    }
}
