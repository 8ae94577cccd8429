//! `robotc robots` and `robotc kin fk|ik`: the robot models and their kinematics from the
//! command line.
//!
//! Exit codes: 0 success, 1 no IK solution (unreachable, or the numeric solver found none),
//! 2 usage errors (unknown robot, bad numbers, wrong counts, a malformed URDF).
//! Diagnostics on stderr read `error[E08xx]: …` (one JSON array on a line with `--format
//! json`); the codes are listed in [`codes`].

use clap::{Args, Subcommand, ValueEnum};
use robotc::report::{Format, Reporter};
use robotc_diagnostics::{registry::Code, render_human, Diagnostic, SourceMap};
use robotc_geometry::ik::{format_limits, IkOptions, IkOutcome};
use robotc_geometry::robot_model::{suggest_robot_name, RobotModel, SolverSpec};
use robotc_geometry::{pose, shipped_robot_names, shipped_tool_names, Configuration, ToolModel};
use serde_json::json;
use std::io::Write;
use std::path::Path;

/// The diagnostics this module emits.
pub mod codes {
    /// Unknown robot model name (with the nearest shipped name as help).
    pub const UNKNOWN_ROBOT: robotc_diagnostics::Code =
        robotc_diagnostics::registry::KIN_UNKNOWN_ROBOT;
    /// A value of `--joints`, `--pose` or `--seed` is not a finite number.
    pub const BAD_NUMBER: robotc_diagnostics::Code = robotc_diagnostics::registry::KIN_BAD_NUMBER;
    /// `--joints` or `--seed` has the wrong number of values, or `--pose` not 7.
    pub const WRONG_COUNT: robotc_diagnostics::Code = robotc_diagnostics::registry::KIN_WRONG_COUNT;
    /// `--pose` has a quaternion that is not of unit length.
    pub const BAD_QUATERNION: robotc_diagnostics::Code =
        robotc_diagnostics::registry::KIN_BAD_QUATERNION;
    /// The target pose is proven unreachable (the reason says why).
    pub const UNREACHABLE: robotc_diagnostics::Code = robotc_diagnostics::registry::KIN_UNREACHABLE;
    /// The numeric IK solver found no solution (the target may still be reachable).
    pub const NO_SOLUTION_FOUND: robotc_diagnostics::Code =
        robotc_diagnostics::registry::KIN_NO_SOLUTION;
    /// A user's URDF file could not be loaded.
    pub const BAD_MODEL: robotc_diagnostics::Code = robotc_diagnostics::registry::KIN_BAD_MODEL;
    /// Warning: `fk` was given joints outside their limits.
    pub const OUTSIDE_LIMITS: robotc_diagnostics::Code =
        robotc_diagnostics::registry::KIN_OUTSIDE_LIMITS;
}

/// Output format of `robots` and `kin`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum KinFormat {
    /// Readable text.
    Human,
    /// JSON on stdout.
    Json,
}

/// `robotc robots [NAME]`: list the shipped robot (and tool) models, or print one.
#[derive(Args, Debug, Clone)]
pub struct RobotsArgs {
    /// A shipped robot to print in full (joints, limits, speeds, payload, home, sources).
    pub name: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "human")]
    pub format: KinFormat,
}

/// `robotc kin`: forward and inverse kinematics of a robot model.
#[derive(Args, Debug, Clone)]
pub struct KinArgs {
    /// fk or ik.
    #[command(subcommand)]
    pub command: KinCommand,
}

/// The `kin` subcommands.
#[derive(Subcommand, Debug, Clone)]
pub enum KinCommand {
    /// Flange pose (mm, quaternion wxyz) in the robot's base frame for joint values.
    Fk(FkArgs),
    /// All joint solutions (degrees) for a flange pose in the robot's base frame.
    Ik(IkArgs),
}

/// `robotc kin fk`.
#[derive(Args, Debug, Clone)]
pub struct FkArgs {
    /// A shipped model (`robotc robots`) or the path of a URDF file.
    #[arg(long)]
    pub robot: String,
    /// Joint values in degrees (mm for prismatic joints), comma-separated: J1,...,Jn.
    #[arg(long, allow_hyphen_values = true)]
    pub joints: String,
    /// Output format.
    #[arg(long, value_enum, default_value = "human")]
    pub format: KinFormat,
}

/// `robotc kin ik`.
#[derive(Args, Debug, Clone)]
pub struct IkArgs {
    /// A shipped model (`robotc robots`) or the path of a URDF file.
    #[arg(long)]
    pub robot: String,
    /// Flange pose in the base frame: X,Y,Z (mm) and a unit quaternion QW,QX,QY,QZ.
    #[arg(long, allow_hyphen_values = true)]
    pub pose: String,
    /// Preferred joint values in degrees: solutions are ordered by travel from it (and the
    /// numeric solver starts there). Default: the model's home.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// List every in-limit 2π representative of each solution (robots with ±360° joints).
    #[arg(long)]
    pub all_turns: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "human")]
    pub format: KinFormat,
}

/// What a command produced: exit code, the text for stdout, and its diagnostics (none has
/// a place in a source file).
#[derive(Debug, Default, PartialEq)]
pub struct CmdOutput {
    /// Exit code.
    pub code: i32,
    /// Text for stdout.
    pub stdout: String,
    /// The diagnostics in the human form (what stderr shows with `--format human`).
    pub stderr: String,
    /// The diagnostics themselves.
    pub diagnostics: Vec<Diagnostic>,
}

impl CmdOutput {
    /// Prints stdout, and the diagnostics on stderr in `format` (the JSON form when the
    /// command's own `--format` or the global one is `json`).
    fn print(self, format: Format) -> i32 {
        let _ = std::io::stdout().write_all(self.stdout.as_bytes());
        let reporter = Reporter {
            format,
            color: false,
        };
        reporter.print(&self.diagnostics, &SourceMap::new());
        self.code
    }

    fn push(&mut self, d: Diagnostic) {
        self.stderr.push_str(&render_human(
            std::slice::from_ref(&d),
            &SourceMap::new(),
            false,
        ));
        self.diagnostics.push(d);
    }

    fn error(code: i32, diag: Code, message: &str, help: Option<String>) -> Self {
        let mut out = CmdOutput {
            code,
            ..CmdOutput::default()
        };
        out.push(Diagnostic::error(diag, message, None).with_help_opt(help));
        out
    }
}

impl KinFormat {
    /// The diagnostics' format: JSON when this output is JSON or the global `--format` is.
    fn diagnostics(self, global: Format) -> Format {
        match self {
            KinFormat::Json => Format::Json,
            KinFormat::Human => global,
        }
    }
}

/// Entry point of `robotc robots`; returns the exit code. `global` is the `--format`
/// given before the command.
pub fn robots_main(args: &RobotsArgs, global: Format) -> i32 {
    run_robots(args).print(args.format.diagnostics(global))
}

/// Entry point of `robotc kin`; returns the exit code.
pub fn kin_main(args: &KinArgs, global: Format) -> i32 {
    let format = match &args.command {
        KinCommand::Fk(a) => a.format,
        KinCommand::Ik(a) => a.format,
    };
    run_kin(args).print(format.diagnostics(global))
}

/// `robotc robots` without printing.
pub fn run_robots(args: &RobotsArgs) -> CmdOutput {
    if let Some(name) = &args.name {
        // A file path is not a shipped model: only names here.
        if name.ends_with(".urdf") || name.contains('/') || name.contains('\\') {
            return CmdOutput::error(
                2,
                codes::UNKNOWN_ROBOT,
                &format!("`robotc robots` prints shipped models; `{name}` is a path"),
                Some("`robotc kin fk --robot PATH` loads a URDF file".to_string()),
            );
        }
        return match load_robot(name) {
            Ok(m) => robot_details(&m, args.format),
            Err(e) => e,
        };
    }
    let mut robots = Vec::new();
    for name in shipped_robot_names() {
        match RobotModel::shipped(name) {
            Ok(m) => robots.push(m),
            Err(e) => return CmdOutput::error(2, codes::BAD_MODEL, &e.to_string(), None),
        }
    }
    let mut tools = Vec::new();
    for name in shipped_tool_names() {
        match ToolModel::shipped(name) {
            Ok(t) => tools.push(t),
            Err(e) => return CmdOutput::error(2, codes::BAD_MODEL, &e.to_string(), None),
        }
    }
    let stdout = match args.format {
        KinFormat::Json => {
            let robots: Vec<_> = robots
                .iter()
                .map(|m| {
                    json!({
                        "name": m.info.name,
                        "display_name": m.info.display_name,
                        "vendor": m.info.vendor,
                        "dof": m.dof(),
                        "reach_mm": (m.info.reach_m * 1000.0).round(),
                        "payload_kg": m.info.rated_payload_kg,
                        "flange_frame": m.info.flange_frame,
                    })
                })
                .collect();
            let tools: Vec<_> = tools
                .iter()
                .map(|t| {
                    json!({
                        "name": t.info.name,
                        "display_name": t.info.display_name,
                        "vendor": t.info.vendor,
                        "tcp_mm": pose::position_mm(&t.tcp),
                        "mass_kg": t.mass_kg,
                    })
                })
                .collect();
            format!("{}\n", json!({ "robots": robots, "tools": tools }))
        }
        KinFormat::Human => {
            let mut s = String::from("robots:\n");
            s.push_str(&format!(
                "  {:<13} {:>3}  {:>9}  {:>8}  {}\n",
                "NAME", "DOF", "REACH", "PAYLOAD", "MODEL"
            ));
            for m in &robots {
                s.push_str(&format!(
                    "  {:<13} {:>3}  {:>6.0} mm  {:>5.1} kg  {}\n",
                    m.info.name,
                    m.dof(),
                    m.info.reach_m * 1000.0,
                    m.info.rated_payload_kg,
                    m.info.display_name
                ));
            }
            s.push_str("tools:\n");
            for t in &tools {
                let tcp = pose::position_mm(&t.tcp);
                s.push_str(&format!(
                    "  {:<18} TCP [{:.0}, {:.0}, {:.0}] mm  {:.2} kg  {}\n",
                    t.info.name, tcp[0], tcp[1], tcp[2], t.mass_kg, t.info.display_name
                ));
            }
            s
        }
    };
    CmdOutput {
        code: 0,
        stdout,
        ..CmdOutput::default()
    }
}

/// The solver family of a model, as `robotc robots NAME` names it.
fn solver_name(m: &RobotModel) -> &'static str {
    match m.info.solver {
        SolverSpec::Ur { .. } => "closed form, UR family (8 branches)",
        SolverSpec::Opw { .. } => {
            "closed form, ortho-parallel with a spherical wrist (OPW, 8 branches)"
        }
        SolverSpec::Srs { .. } => {
            "closed form, 7R S-R-S at an arm angle (8 branches per arm angle)"
        }
        SolverSpec::Numeric => "numeric (Levenberg-Marquardt)",
    }
}

/// `robotc robots NAME`: one model in full.
fn robot_details(m: &RobotModel, format: KinFormat) -> CmdOutput {
    let deg = |v: f64| {
        if v.is_finite() {
            Some(v.to_degrees())
        } else {
            None
        }
    };
    let stdout = match format {
        KinFormat::Json => {
            let joints: Vec<_> = m
                .joints
                .iter()
                .map(|j| {
                    json!({
                        "name": j.name,
                        "lower_deg": deg(j.limits.lower),
                        "upper_deg": deg(j.limits.upper),
                        "speed_deg_s": deg(j.limits.velocity),
                        "acceleration_deg_s2": deg(j.limits.acceleration),
                    })
                })
                .collect();
            let sources: std::collections::BTreeMap<_, _> = m.info.sources.iter().collect();
            format!(
                "{}\n",
                json!({
                    "name": m.info.name,
                    "display_name": m.info.display_name,
                    "vendor": m.info.vendor,
                    "dof": m.dof(),
                    "reach_mm": (m.info.reach_m * 1000.0).round(),
                    "payload_kg": m.info.rated_payload_kg,
                    "mass_kg": m.info.mass_kg,
                    "base_frame": m.info.base_frame,
                    "flange_frame": m.info.flange_frame,
                    "home_deg": m.info.home_deg,
                    "configuration": m.info.configuration,
                    "solver": m.info.solver,
                    "joints": joints,
                    "sources": sources,
                })
            )
        }
        KinFormat::Human => {
            let mut s = format!(
                "{} ({}), {}\n  {} joints, reach {:.0} mm, payload {:.1} kg, mass {:.1} kg\n  base frame: {}\n  flange frame: {}\n  IK: {}\n  home: [{}] deg\n  joints:\n",
                m.info.display_name,
                m.info.name,
                m.info.vendor,
                m.dof(),
                m.info.reach_m * 1000.0,
                m.info.rated_payload_kg,
                m.info.mass_kg,
                m.info.base_frame,
                m.info.flange_frame,
                solver_name(m),
                m.info
                    .home_deg
                    .iter()
                    .map(|v| format!("{v:.0}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            for (i, j) in m.joints.iter().enumerate() {
                s.push_str(&format!(
                    "    {} {:<20} {:>8.1} .. {:>7.1} deg  {:>6.1} deg/s\n",
                    i + 1,
                    j.name,
                    j.limits.lower.to_degrees(),
                    j.limits.upper.to_degrees(),
                    j.limits.velocity.to_degrees()
                ));
            }
            s.push_str("  sources:\n");
            let mut keys: Vec<_> = m.info.sources.keys().collect();
            keys.sort();
            for k in keys {
                s.push_str(&format!("    {k}: {}\n", m.info.sources[k]));
            }
            s
        }
    };
    CmdOutput {
        code: 0,
        stdout,
        ..CmdOutput::default()
    }
}

/// `robotc kin` without printing.
pub fn run_kin(args: &KinArgs) -> CmdOutput {
    match &args.command {
        KinCommand::Fk(a) => run_fk(a),
        KinCommand::Ik(a) => run_ik(a),
    }
}

fn load_robot(name: &str) -> Result<RobotModel, CmdOutput> {
    let looks_like_file = name.ends_with(".urdf") || name.contains('/') || name.contains('\\');
    if looks_like_file {
        return RobotModel::from_urdf_file(Path::new(name))
            .map_err(|e| CmdOutput::error(2, codes::BAD_MODEL, &e.to_string(), None));
    }
    if !shipped_robot_names().contains(&name) {
        let known = shipped_robot_names().join(", ");
        let help = match suggest_robot_name(name) {
            Some(s) => format!(
                "did you mean `{s}`? (shipped models: {known}; a URDF file path also works)"
            ),
            None => format!("shipped models: {known}; a URDF file path also works"),
        };
        return Err(CmdOutput::error(
            2,
            codes::UNKNOWN_ROBOT,
            &format!("unknown robot `{name}`"),
            Some(help),
        ));
    }
    RobotModel::shipped(name)
        .map_err(|e| CmdOutput::error(2, codes::BAD_MODEL, &e.to_string(), None))
}

fn parse_numbers(flag: &str, text: &str) -> Result<Vec<f64>, CmdOutput> {
    text.split(',')
        .map(|t| t.trim())
        .enumerate()
        .map(|(i, t)| match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(CmdOutput::error(
                2,
                codes::BAD_NUMBER,
                &format!("value {} of {flag} is `{t}`, not a finite number", i + 1),
                Some(format!(
                    "give {flag} as comma-separated numbers, e.g. {flag} 0,-90,90"
                )),
            )),
        })
        .collect()
}

/// Joint values from degrees (revolute) or mm (prismatic).
fn joints_from_user(model: &RobotModel, flag: &str, text: &str) -> Result<Vec<f64>, CmdOutput> {
    let values = parse_numbers(flag, text)?;
    if values.len() != model.dof() {
        return Err(CmdOutput::error(
            2,
            codes::WRONG_COUNT,
            &format!(
                "{flag} has {} values, {} has {} joints",
                values.len(),
                model.name(),
                model.dof()
            ),
            None,
        ));
    }
    Ok(model
        .joints
        .iter()
        .zip(values)
        .map(|(j, v)| match j.kind {
            robotc_geometry::robot_model::JointKind::Revolute => v.to_radians(),
            robotc_geometry::robot_model::JointKind::Prismatic => v / 1000.0,
        })
        .collect())
}

fn joints_to_user(model: &RobotModel, q: &[f64]) -> Vec<f64> {
    model
        .joints
        .iter()
        .zip(q)
        .map(|(j, v)| match j.kind {
            robotc_geometry::robot_model::JointKind::Revolute => v.to_degrees(),
            robotc_geometry::robot_model::JointKind::Prismatic => v * 1000.0,
        })
        // Adding 0.0 turns −0.0 into 0.0, so no "-0.000" is printed.
        .map(|v| v + 0.0)
        .collect()
}

fn run_fk(a: &FkArgs) -> CmdOutput {
    let model = match load_robot(&a.robot) {
        Ok(m) => m,
        Err(e) => return e,
    };
    let q = match joints_from_user(&model, "--joints", &a.joints) {
        Ok(q) => q,
        Err(e) => return e,
    };
    let mut out = CmdOutput::default();
    for (i, (j, v)) in model.joints.iter().zip(&q).enumerate() {
        if !j.limits.contains(*v, 1e-12) {
            out.push(Diagnostic::warning(
                codes::OUTSIDE_LIMITS,
                format!(
                    "joint {} at {:.1}° is outside its limit {}",
                    i + 1,
                    v.to_degrees(),
                    format_limits(j.limits.lower, j.limits.upper)
                ),
                None,
            ));
        }
    }
    let p = match model.fk(&q) {
        Ok(p) => p,
        Err(e) => return CmdOutput::error(2, codes::WRONG_COUNT, &e.to_string(), None),
    };
    let mm = pose::position_mm(&p).map(|v| v + 0.0);
    let quat = pose::quaternion_wxyz(&p.rotation).map(|v| v + 0.0);
    let stdout = match a.format {
        KinFormat::Json => format!(
            "{}\n",
            json!({ "position_mm": mm, "quaternion_wxyz": quat })
        ),
        KinFormat::Human => {
            let mut s = format!(
                "{} flange ({}) in the base frame:\n  position_mm      [{:.3}, {:.3}, {:.3}]\n  quaternion_wxyz  [{:.6}, {:.6}, {:.6}, {:.6}]\n",
                model.name(),
                model.info.flange_frame,
                mm[0],
                mm[1],
                mm[2],
                quat[0],
                quat[1],
                quat[2],
                quat[3]
            );
            s.push_str(&vendor_pose_line(&model, &p));
            s.push_str(&format!(
                "  configuration    {}\n",
                config_text(&model.configuration(&q))
            ));
            s
        }
    };
    out.stdout = stdout;
    out
}

/// The pose as the robot's controller writes it.
fn vendor_pose_line(model: &RobotModel, p: &robotc_geometry::Pose) -> String {
    let mm = pose::position_mm(p);
    match model.configuration(&vec![0.0; model.dof()]) {
        Configuration::Ur { .. } => {
            let rv = pose::rotation_vector(&p.rotation);
            let t = p.translation.vector;
            format!(
                "  URScript         p[{:.5}, {:.5}, {:.5}, {:.5}, {:.5}, {:.5}]\n",
                t.x, t.y, t.z, rv[0], rv[1], rv[2]
            )
        }
        Configuration::KukaLbr { .. } => {
            let abc = pose::abc(&p.rotation);
            format!(
                "  KUKA frame       X {:.3} Y {:.3} Z {:.3} mm, A {:.4} B {:.4} C {:.4} deg\n",
                mm[0],
                mm[1],
                mm[2],
                abc[0].to_degrees(),
                abc[1].to_degrees(),
                abc[2].to_degrees()
            )
        }
        _ => String::new(),
    }
}

fn config_text(c: &Configuration) -> String {
    match c {
        Configuration::Ur {
            shoulder,
            elbow,
            wrist,
        } => format!("shoulder {shoulder:?}, elbow {elbow:?}, wrist {wrist:?}").to_lowercase(),
        Configuration::Abb { cf1, cf4, cf6, cfx } => {
            format!("confdata [{cf1}, {cf4}, {cf6}, {cfx}]")
        }
        Configuration::KukaLbr {
            status,
            turn,
            e1_rad,
        } => {
            format!(
                "status {status} (b{status:03b}), turn {turn} (b{turn:07b}), E1 {:.2}°",
                e1_rad.to_degrees()
            )
        }
        Configuration::Generic { turn } => format!("negative joints (bits) {turn:b}"),
    }
}

fn run_ik(a: &IkArgs) -> CmdOutput {
    let model = match load_robot(&a.robot) {
        Ok(m) => m,
        Err(e) => return e,
    };
    let v = match parse_numbers("--pose", &a.pose) {
        Ok(v) => v,
        Err(e) => return e,
    };
    if v.len() != 7 {
        return CmdOutput::error(
            2,
            codes::WRONG_COUNT,
            &format!(
                "--pose has {} values; it needs 7: X,Y,Z in mm and QW,QX,QY,QZ",
                v.len()
            ),
            None,
        );
    }
    let target = match pose::from_xyz_quat_wxyz(
        [v[0] / 1000.0, v[1] / 1000.0, v[2] / 1000.0],
        [v[3], v[4], v[5], v[6]],
    ) {
        Ok(p) => p,
        Err(e) => {
            return CmdOutput::error(
                2,
                codes::BAD_QUATERNION,
                &format!("invalid --pose: {e}"),
                Some(
                    "the quaternion is scalar first: QW,QX,QY,QZ, e.g. 1,0,0,0 for no rotation"
                        .into(),
                ),
            )
        }
    };
    let mut opts = IkOptions {
        all_turns: a.all_turns,
        ..IkOptions::default()
    };
    if let Some(seed) = &a.seed {
        match joints_from_user(&model, "--seed", seed) {
            Ok(q) => opts.seed = Some(q),
            Err(e) => return e,
        }
    }
    let outcome = model.ik(&target, &opts);
    let sols = outcome.solutions();
    let mut out = CmdOutput::default();
    match a.format {
        KinFormat::Json => {
            let list: Vec<_> = sols
                .iter()
                .map(|s| json!({ "joints_deg": joints_to_user(&model, &s.joints), "config": s.config }))
                .collect();
            out.stdout = format!("{}\n", json!({ "solutions": list }));
        }
        KinFormat::Human => {
            if !sols.is_empty() {
                out.stdout.push_str(&format!(
                    "{} solution(s) for {}, nearest the seed first:\n",
                    sols.len(),
                    model.name()
                ));
                for (i, s) in sols.iter().enumerate() {
                    let deg: Vec<String> = joints_to_user(&model, &s.joints)
                        .iter()
                        .map(|d| format!("{d:.3}"))
                        .collect();
                    out.stdout.push_str(&format!(
                        "  {:>2}. [{}]  {}\n",
                        i + 1,
                        deg.join(", "),
                        config_text(&s.config)
                    ));
                }
            }
        }
    }
    match outcome {
        IkOutcome::Solved { .. } => {}
        IkOutcome::Unreachable { reason } => {
            out.code = 1;
            out.push(Diagnostic::error(
                codes::UNREACHABLE,
                format!("the pose is out of reach for {}: {reason}", model.name()),
                None,
            ));
        }
        IkOutcome::NoSolutionFound {
            attempts,
            best_position_error_m,
            best_orientation_error_rad,
            timed_out,
            ..
        } => {
            out.code = 1;
            let why = if timed_out {
                "the time limit ended the search"
            } else {
                "the search was exhausted"
            };
            out.push(
                Diagnostic::error(
                    codes::NO_SOLUTION_FOUND,
                    format!(
                        "no IK solution found for {} after {attempts} start(s); {why} (closest: {:.3} mm, {:.3}°)",
                        model.name(),
                        best_position_error_m * 1000.0,
                        best_orientation_error_rad.to_degrees()
                    ),
                    None,
                )
                .with_note("the numeric solver proves nothing: the pose may still be reachable; try --seed near the expected configuration"),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fk(robot: &str, joints: &str, format: KinFormat) -> CmdOutput {
        run_kin(&KinArgs {
            command: KinCommand::Fk(FkArgs {
                robot: robot.into(),
                joints: joints.into(),
                format,
            }),
        })
    }

    fn ik(robot: &str, pose: &str, format: KinFormat) -> CmdOutput {
        run_kin(&KinArgs {
            command: KinCommand::Ik(IkArgs {
                robot: robot.into(),
                pose: pose.into(),
                seed: None,
                all_turns: false,
                format,
            }),
        })
    }

    #[test]
    fn robots_lists_the_shipped_models() {
        let out = run_robots(&RobotsArgs {
            name: None,
            format: KinFormat::Json,
        });
        assert_eq!(out.code, 0);
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        let robots = v["robots"].as_array().unwrap();
        assert_eq!(robots.len(), 16);
        let med = robots.iter().find(|r| r["name"] == "kuka_med14").unwrap();
        assert_eq!(
            (med["dof"].as_u64(), med["payload_kg"].as_f64()),
            (Some(7), Some(14.0))
        );
        let abb = robots.iter().find(|r| r["name"] == "abb_irb140").unwrap();
        assert_eq!(
            (
                abb["dof"].as_u64(),
                abb["reach_mm"].as_f64(),
                abb["payload_kg"].as_f64()
            ),
            (Some(6), Some(810.0), Some(6.0))
        );
        let human = run_robots(&RobotsArgs {
            name: None,
            format: KinFormat::Human,
        });
        assert!(
            human
                .stdout
                .contains("kuka_iiwa14     7     820 mm   14.0 kg  KUKA LBR iiwa 14 R820"),
            "{}",
            human.stdout
        );
    }

    #[test]
    fn robots_name_prints_one_model_with_its_limits_and_sources() {
        let out = run_robots(&RobotsArgs {
            name: Some("abb_irb4600".to_string()),
            format: KinFormat::Json,
        });
        assert_eq!(out.code, 0, "{}", out.stderr);
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        assert_eq!(v["display_name"], "ABB IRB 4600-60/2.05");
        assert_eq!(v["solver"]["kind"], "opw");
        assert_eq!(v["joints"].as_array().unwrap().len(), 6);
        assert!((v["joints"][1]["upper_deg"].as_f64().unwrap() - 150.0).abs() < 1e-9);
        assert!((v["joints"][5]["speed_deg_s"].as_f64().unwrap() - 360.0).abs() < 1e-9);
        assert!(v["sources"]["kinematics"]
            .as_str()
            .unwrap()
            .contains("IRB 4600"));
        let human = run_robots(&RobotsArgs {
            name: Some("ur20".to_string()),
            format: KinFormat::Human,
        });
        assert!(
            human.stdout.contains("UR family") && human.stdout.contains("210.0 deg/s"),
            "{}",
            human.stdout
        );
        let unknown = run_robots(&RobotsArgs {
            name: Some("ur10".to_string()),
            format: KinFormat::Human,
        });
        assert_eq!(unknown.code, 2);
        assert!(unknown.stderr.contains("E0801"), "{}", unknown.stderr);
    }

    #[test]
    fn fk_prints_the_contract_json() {
        let out = fk("abb_irb140", "0,0,0,0,0,0", KinFormat::Json);
        assert_eq!(out.code, 0);
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        assert_eq!(v.as_object().unwrap().len(), 2);
        let p: Vec<f64> = v["position_mm"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let q: Vec<f64> = v["quaternion_wxyz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!((p[0] - 515.0).abs() < 1e-9 && p[1].abs() < 1e-9 && (p[2] - 712.0).abs() < 1e-9);
        assert!(
            (q[0] - q[2]).abs() < 1e-12 && (q[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12
        );
        let human = fk("ur5e", "0,-90,90,-90,-90,0", KinFormat::Human);
        assert!(
            human.stdout.contains("URScript         p["),
            "{}",
            human.stdout
        );
    }

    #[test]
    fn fk_warns_outside_limits_and_rejects_bad_input() {
        let out = fk("abb_irb140", "0,0,0,0,130,0", KinFormat::Json);
        assert_eq!(out.code, 0);
        assert_eq!(
            out.stderr,
            "warning[E0808]: joint 5 at 130.0° is outside its limit ±120°\n"
        );
        let bad = fk("abb_irb140", "0,0,x,0,0,0", KinFormat::Json);
        assert_eq!(bad.code, 2);
        assert!(
            bad.stderr
                .starts_with("error[E0802]: value 3 of --joints is `x`"),
            "{}",
            bad.stderr
        );
        let count = fk("kuka_iiwa14", "0,0,0,0,0,0", KinFormat::Json);
        assert_eq!(count.code, 2);
        assert_eq!(
            count.stderr,
            "error[E0803]: --joints has 6 values, kuka_iiwa14 has 7 joints\n"
        );
        let unknown = fk("ur5", "0,0,0,0,0,0", KinFormat::Json);
        assert_eq!(unknown.code, 2);
        assert!(
            unknown
                .stderr
                .starts_with("error[E0801]: unknown robot `ur5`\n  = help: did you mean `ur5e`?"),
            "{}",
            unknown.stderr
        );
        let missing = fk("/no/such/robot.urdf", "0", KinFormat::Json);
        assert_eq!(missing.code, 2);
        assert!(missing.stderr.starts_with("error[E0807]:"));
    }

    #[test]
    fn ik_round_trips_fk() {
        for (robot, joints) in [
            ("ur5e", "10,-80,70,-60,-85,20"),
            ("abb_irb140", "10,20,-30,40,50,60"),
            ("kuka_iiwa14", "10,30,-20,-60,15,70,5"),
        ] {
            let f = fk(robot, joints, KinFormat::Json);
            let v: serde_json::Value = serde_json::from_str(&f.stdout).unwrap();
            let mut nums: Vec<f64> = v["position_mm"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            nums.extend(
                v["quaternion_wxyz"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap()),
            );
            let pose: Vec<String> = nums.iter().map(|x| format!("{x:.12}")).collect();
            let out = ik(robot, &pose.join(","), KinFormat::Json);
            assert_eq!(out.code, 0, "{robot}: {}", out.stderr);
            let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
            let sols = v["solutions"].as_array().unwrap();
            assert!(!sols.is_empty());
            // Every solution's FK is the pose.
            for s in sols {
                let deg: Vec<String> = s["joints_deg"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| format!("{:.12}", x.as_f64().unwrap()))
                    .collect();
                let back = fk(robot, &deg.join(","), KinFormat::Json);
                let b: serde_json::Value = serde_json::from_str(&back.stdout).unwrap();
                for i in 0..3 {
                    assert!((b["position_mm"][i].as_f64().unwrap() - nums[i]).abs() < 1e-6);
                }
                assert!(s["config"]["kind"].is_string());
            }
            if robot != "kuka_iiwa14" {
                let want: Vec<f64> = joints.split(',').map(|x| x.parse().unwrap()).collect();
                assert!(
                    sols.iter().any(|s| s["joints_deg"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .zip(&want)
                        .all(|(a, b)| (a.as_f64().unwrap() - b).abs() < 1e-6)),
                    "{robot}: generator not listed"
                );
            }
        }
    }

    #[test]
    fn ik_without_solution_exits_1_with_a_reason() {
        let out = ik("abb_irb140", "2000,0,500,1,0,0,0", KinFormat::Json);
        assert_eq!(out.code, 1);
        assert_eq!(out.stdout, "{\"solutions\":[]}\n");
        assert!(
            out.stderr
                .starts_with("error[E0805]: the pose is out of reach for abb_irb140: "),
            "{}",
            out.stderr
        );
        assert!(out.stderr.contains("the reach is 740 mm"), "{}", out.stderr);
        let bad_q = ik("abb_irb140", "500,0,500,2,0,0,0", KinFormat::Json);
        assert_eq!(bad_q.code, 2);
        assert!(bad_q.stderr.starts_with("error[E0804]:"));
        let short = ik("abb_irb140", "500,0,500", KinFormat::Json);
        assert_eq!(short.code, 2);
        assert!(short.stderr.starts_with("error[E0803]:"));
    }
}
