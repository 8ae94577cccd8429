//! The `robotc` command line: a thin layer over the driver, compiler and runtime crates.

use clap::{Parser, Subcommand, ValueEnum};
use robotc::driver;
use robotc::report::{self, Reporter};
use std::io::Write;
use std::path::PathBuf;

mod audio;
mod build_cmd;
mod grammar_cmd;
mod kin_cmd;
mod lsp;
mod plan_cmd;
mod preview;
mod repl;
mod serve;

#[derive(Parser)]
#[command(
    name = "robotc",
    version,
    about = "Compiler and interpreter for an object-based robot programming language"
)]
struct Cli {
    /// How diagnostics are printed, for every command: human (default) or json (one
    /// array; docs/diagnostics.md, *Output*).
    #[arg(long, value_enum)]
    format: Option<DiagFormat>,
    #[command(subcommand)]
    command: Command,
    /// Show every diagnostic (by default each file shows its first 100, then how many
    /// more there are).
    #[arg(long, global = true)]
    all_diagnostics: bool,
    /// A folder searched for a URDF's `package://NAME/…` meshes (the package folder NAME
    /// itself, or the folder that holds it); repeatable, searched in order before
    /// `ROS_PACKAGE_PATH` and the folders above the URDF (docs/robots.md, *Meshes*).
    #[arg(long = "package-path", value_name = "DIR", global = true)]
    package_path: Vec<std::path::PathBuf>,
}

#[derive(Copy, Clone, ValueEnum)]
enum DiagFormat {
    Human,
    Json,
}

impl DiagFormat {
    /// The command's own `--format`, else the global one, else human.
    fn pick(own: Option<DiagFormat>, global: Option<DiagFormat>) -> report::Format {
        match own.or(global) {
            Some(DiagFormat::Json) => report::Format::Json,
            Some(DiagFormat::Human) | None => report::Format::Human,
        }
    }
}

#[derive(Copy, Clone, ValueEnum)]
enum PreviewFormat {
    Html,
    Svg,
}

#[derive(Copy, Clone, ValueEnum)]
enum IrFormat {
    Text,
    Json,
}

#[derive(Subcommand)]
enum Command {
    /// Check programs: syntax, names, kinds, units and symbolic verification.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// human (default) or json: each file's diagnostics as one array on stdout.
        #[arg(long, value_enum)]
        format: Option<DiagFormat>,
        /// Verify for another robot model than the cell's.
        #[arg(long)]
        robot: Option<String>,
        /// Check that the program builds for rapid, urscript or sunrise, or `sim`: for the
        /// simulator alone (default: the robot's own language, as `build`).
        #[arg(long)]
        target: Option<String>,
        /// No summary line on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Print the plan of every `achieve` (the skill calls it stands for), and with
    /// --emit-pddl write each one's problem as PDDL for another planner.
    Plan {
        file: PathBuf,
        #[arg(long)]
        task: Option<String>,
        /// Write DIR/TASK-K.domain.pddl, DIR/TASK-K.problem.pddl and DIR/TASK-K.names.tsv
        /// for the K-th `achieve` lowered in TASK.
        #[arg(long = "emit-pddl", value_name = "DIR")]
        emit_pddl: Option<PathBuf>,
    },
    /// Print the verified action IR of a program.
    Ir {
        file: PathBuf,
        #[arg(long)]
        task: Option<String>,
        #[arg(long, value_enum, default_value = "text")]
        format: IrFormat,
        /// Verify for another robot model than the cell's.
        #[arg(long)]
        robot: Option<String>,
    },
    /// Run a task in the simulator (default: `main`, else the only task).
    Run {
        file: PathBuf,
        #[arg(long)]
        task: Option<String>,
        /// Write the final world as JSON.
        #[arg(long)]
        world_out: Option<PathBuf>,
        /// Run for another robot model than the cell's.
        #[arg(long)]
        robot: Option<String>,
        /// Write a JSON-lines trace (time, step, joints, TCP, gripper, force, events).
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Inject faults from a JSON-lines file (see docs/runtime.md).
        #[arg(long)]
        faults: Option<PathBuf>,
        /// When the cell's digital inputs change: a JSON-lines file (see docs/runtime.md).
        #[arg(long)]
        inputs: Option<PathBuf>,
        /// Pace the simulation to the wall clock.
        #[arg(long)]
        realtime: bool,
        /// How diagnostics are printed: human (default) or json.
        #[arg(long, value_enum)]
        format: Option<DiagFormat>,
    },
    /// Verify a program and write vendor code for its robot.
    Build {
        file: PathBuf,
        /// rapid, urscript or sunrise (default: the robot's own language).
        #[arg(long)]
        target: Option<String>,
        /// Retarget to another robot model; the program is verified again for it.
        #[arg(long)]
        robot: Option<String>,
        #[arg(long)]
        task: Option<String>,
        /// Output directory (default: the current directory).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// How diagnostics are printed: human (default) or json.
        #[arg(long, value_enum)]
        format: Option<DiagFormat>,
    },
    /// List the shipped robot models.
    Robots(kin_cmd::RobotsArgs),
    /// Forward and inverse kinematics of a shipped robot.
    Kin(kin_cmd::KinArgs),
    /// Explain a diagnostic code, e.g. `robotc explain E0501`.
    Explain {
        code: String,
        /// human (default) or json: `{"code", "title", "explanation"}` on stdout.
        #[arg(long, value_enum)]
        format: Option<DiagFormat>,
    },
    /// Run the language server on stdio.
    Lsp,
    /// Write a view of the verified plan: a self-contained HTML page (3-D, timeline) or SVG.
    Preview {
        file: PathBuf,
        /// Only this task (default: every task, `main` shown first).
        #[arg(long)]
        task: Option<String>,
        /// Verify for another robot model than the cell's.
        #[arg(long)]
        robot: Option<String>,
        /// html (default) or svg (top and side views).
        #[arg(long, value_enum, default_value = "html")]
        format: PreviewFormat,
        /// Output file (default: standard output).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
    },
    /// Command the cell from a local web page: the REPL's engine, a 3-D view, clicks as events.
    Serve {
        file: PathBuf,
        /// Port (0: any free port; the URL is printed).
        #[arg(long, default_value_t = 8137)]
        port: u16,
        /// Address to listen on (default: 127.0.0.1, this machine only).
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// How diagnostics are printed: human (default) or json.
        #[arg(long, value_enum)]
        format: Option<DiagFormat>,
    },
    /// Command the robot interactively: statements, multimodal events and queue commands.
    Repl {
        file: PathBuf,
        /// Read timestamped events (JSON lines) from this file instead of the terminal.
        #[arg(long)]
        events: Option<PathBuf>,
        /// Write the final world (and the queue) as JSON.
        #[arg(long = "world-out")]
        world_out: Option<PathBuf>,
        /// Decode a 16 kHz mono WAV file first and feed what was said as speech events
        /// (needs a build with `--features speech`; docs/speech.md).
        #[arg(long)]
        audio: Option<PathBuf>,
        /// Decode live audio while the session runs: raw 16 kHz mono 16-bit little-endian
        /// samples from this FIFO or file, or `-` for standard input (`--features speech`).
        #[arg(long = "audio-stream")]
        audio_stream: Option<PathBuf>,
        /// Print, per command, the time spent decoding, in fusion and in verification
        /// (and, for live audio, from the end of speech to the reply).
        #[arg(long)]
        timings: bool,
        /// The recogniser's pronunciation dictionary (default: Debian's cmudict-en-us.dict).
        #[arg(long)]
        dict: Option<PathBuf>,
        /// How diagnostics are printed: human (default) or json.
        #[arg(long, value_enum)]
        format: Option<DiagFormat>,
    },
    /// Speech grammars: `robotc grammar export FILE --format srgs|jsgf`.
    #[command(subcommand)]
    Grammar(GrammarCommand),
}

#[derive(Subcommand)]
enum GrammarCommand {
    /// Write the speech part of the program's grammar for a recogniser (SRGS 1.0 or JSGF).
    Export {
        file: PathBuf,
        #[arg(long, value_enum)]
        format: SpeechFormat,
        /// Output file (default: standard output).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
        /// The recogniser's pronunciation dictionary (default: $ROBOTC_SPEECH_DICT, else
        /// Debian's /usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict).
        #[arg(long)]
        dict: Option<PathBuf>,
        /// Export a `.3mg` grammar over the program's scene instead of its own grammar.
        #[arg(long = "grammar")]
        three_mg: Option<PathBuf>,
    },
}

#[derive(Copy, Clone, ValueEnum)]
enum SpeechFormat {
    Srgs,
    Jsgf,
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    if cli.all_diagnostics {
        robotc_diagnostics::set_limit(None);
    }
    robotc_geometry::mesh::set_package_paths(cli.package_path.clone());
    let global = cli.format;
    let reporter = |own| Reporter::new(DiagFormat::pick(own, global));
    let code = match cli.command {
        Command::Check {
            files,
            format,
            robot,
            target,
            quiet,
        } => check(
            &files,
            reporter(format),
            robot.as_deref(),
            target.as_deref(),
            quiet,
        ),
        Command::Plan {
            file,
            task,
            emit_pddl,
        } => plan_cmd::plan(&file, task.as_deref(), emit_pddl.as_deref(), reporter(None)),
        Command::Ir {
            file,
            task,
            format,
            robot,
        } => ir(
            &file,
            task.as_deref(),
            format,
            robot.as_deref(),
            reporter(None),
        ),
        Command::Build {
            file,
            target,
            robot,
            task,
            out,
            format,
        } => build_cmd::build_main(&build_cmd::BuildArgs {
            file: &file,
            target: target.as_deref(),
            robot: robot.as_deref(),
            task: task.as_deref(),
            out_dir: out.as_deref(),
            report: reporter(format),
        }),
        Command::Robots(args) => kin_cmd::robots_main(&args, DiagFormat::pick(None, global)),
        Command::Kin(args) => kin_cmd::kin_main(&args, DiagFormat::pick(None, global)),
        Command::Run {
            file,
            task,
            world_out,
            robot,
            trace,
            faults,
            inputs,
            realtime,
            format,
        } => run(&RunArgs {
            file: &file,
            task: task.as_deref(),
            world_out: world_out.as_deref(),
            robot: robot.as_deref(),
            trace: trace.as_deref(),
            faults: faults.as_deref(),
            inputs: inputs.as_deref(),
            realtime,
            report: reporter(format),
        }),
        Command::Explain { code, format } => explain(&code, DiagFormat::pick(format, global)),
        Command::Preview {
            file,
            task,
            robot,
            format,
            out,
        } => preview::preview_main(&preview::PreviewArgs {
            file: &file,
            task: task.as_deref(),
            robot: robot.as_deref(),
            format: match format {
                PreviewFormat::Html => preview::Format::Html,
                PreviewFormat::Svg => preview::Format::Svg,
            },
            out: out.as_deref(),
            report: reporter(None),
        }),
        Command::Serve {
            file,
            port,
            host,
            format,
        } => serve::serve_main(&serve::ServeArgs {
            file: &file,
            host: &host,
            port,
            report: reporter(format),
        }),
        Command::Lsp => lsp::lsp_main(),
        Command::Repl {
            file,
            events,
            world_out,
            audio,
            audio_stream,
            timings,
            dict,
            format,
        } => {
            let report = reporter(format);
            match audio::Options::new(
                audio.as_deref(),
                audio_stream.as_deref(),
                dict.as_deref(),
                report,
            ) {
                Ok(speech) => repl::repl_main(
                    &file,
                    events.as_deref(),
                    world_out.as_deref(),
                    speech,
                    timings,
                    report,
                ),
                Err(code) => code,
            }
        }
        Command::Grammar(GrammarCommand::Export {
            file,
            format,
            out,
            dict,
            three_mg,
        }) => grammar_cmd::export_main(&grammar_cmd::ExportArgs {
            file: &file,
            format: match format {
                SpeechFormat::Srgs => robotc_speech::Format::Srgs,
                SpeechFormat::Jsgf => robotc_speech::Format::Jsgf,
            },
            out: out.as_deref(),
            dict: dict.as_deref(),
            three_mg: three_mg.as_deref(),
            report: reporter(None),
        }),
    };
    std::process::exit(code);
}

use driver::load_or_exit as load;

/// `robotc check`: each file is its own program, checked symbolically and geometrically
/// and then through the code generator for the target `build` would use (or `--target`;
/// `sim`: the simulator alone), so it fails exactly when `build` would. On success, one
/// summary line per file on standard output (not with `--quiet` or `--format json`).
fn check(
    files: &[PathBuf],
    report: Reporter,
    robot: Option<&str>,
    target: Option<&str>,
    quiet: bool,
) -> i32 {
    if let Some(t) = target {
        if t != "sim" && robotc_codegen::Target::from_name(t).is_none() {
            eprintln!("error: unknown target `{t}` (targets: rapid, urscript, sunrise, sim)");
            return 2;
        }
    }
    let mut code = 0;
    for file in files {
        let loaded = match load(std::slice::from_ref(file)) {
            Ok(l) => l,
            Err(c) => return c,
        };
        // The cross-check's linear moves are the verifier's, remembered (`PathMemo`).
        let memo = robotc_geometry::path::memo::PathMemo::open();
        let mut c = driver::check_for_robot(&loaded, None, robot);
        let mut built_for = None;
        // The code generator beside the cross-check; the generator's diagnostics come
        // first, and no cross-check counts after a generator's error.
        let generate = !c.diagnostics.iter().any(|d| d.is_error()) && target != Some("sim");
        let (generated, (checked_run, found)) =
            driver::generate_beside_cross_check(&c, &loaded.map, None, robot, target, generate);
        match generated {
            Some(Err(driver::BuildError::Usage(msg, exit))) => {
                report.print_check(&c.diagnostics, &loaded.map);
                eprintln!("error: {msg}");
                code = code.max(exit);
                continue;
            }
            Some(Err(driver::BuildError::Program(diags))) => c.diagnostics.extend(diags),
            Some(Ok((t, _))) => built_for = Some(t.name()),
            None => {}
        }
        let run = if c.diagnostics.iter().any(|d| d.is_error()) {
            None
        } else {
            c.diagnostics.extend(found);
            checked_run
        };
        if std::env::var_os("ROBOTC_MEMO_HITS").is_some() {
            eprintln!("path memo: {} hits", memo.hits());
        }
        drop(memo);
        report.print_check(&c.diagnostics, &loaded.map);
        if c.diagnostics.iter().any(|d| d.is_error()) {
            code = code.max(1);
            continue;
        }
        if !quiet && report.format == report::Format::Human {
            println!(
                "{}",
                summary(file, &c, &loaded.map, run.as_ref(), built_for)
            );
        }
    }
    code
}

/// `FILE: ok: 3 tasks, 27 steps, cycle time 41.20 s (main), builds for rapid`: the cycle
/// time is the simulator's (`run`: the cross-check's run of the task `run` runs, `main`,
/// else the only task). A task that branches on the cell's inputs has one per path: the
/// shortest and the longest, each with its path (`cycle time 2.10 to 5.30 s over 8 paths
/// (main; shortest: part_good false (line 27), …; longest: …)`).
fn summary(
    file: &std::path::Path,
    c: &robotc_sema::Compilation,
    map: &robotc_diagnostics::SourceMap,
    run: Option<&driver::SimulatedRuns>,
    built_for: Option<&str>,
) -> String {
    let tasks = c.ir.tasks.len();
    let steps: usize = c.ir.tasks.iter().map(|t| t.steps.len()).sum();
    let chosen = driver::run_task(&c.ir.tasks, None);
    let label = |t: &robotc_sema::ir::TaskIr, r: &driver::PathRun| {
        robotc_sema::print::path_label(&c.program, map, &t.branches, &r.reads)
    };
    let cycle = match (
        chosen,
        run.and_then(|r| Some((r, r.shortest_and_longest()?))),
    ) {
        (None, _) if tasks == 0 => String::new(),
        (None, _) => ", no cycle time (no task `main`)".to_string(),
        // Its time is the cell's: `robotc run --inputs` gives it for an input schedule.
        (Some(t), _) if driver::waits_for_inputs(t) => {
            format!(", no cycle time ({} waits for the cell's inputs)", t.name)
        }
        (Some(t), Some((r, _))) if r.more => format!(
            ", no cycle time ({} branches on the cell's inputs: more than {} paths to simulate)",
            t.name,
            driver::MAX_SIMULATED_PATHS
        ),
        (Some(t), Some((r, (min, max)))) if !t.branches.is_empty() => {
            let (lo, hi) = (min.report.cycle_time_s, max.report.cycle_time_s);
            if format!("{lo:.2}") == format!("{hi:.2}") {
                format!(
                    ", cycle time {lo:.2} s on each of {} paths ({})",
                    r.paths.len(),
                    t.name
                )
            } else {
                format!(
                    ", cycle time {lo:.2} to {hi:.2} s over {} paths ({}; shortest: {}; longest: {})",
                    r.paths.len(),
                    t.name,
                    label(t, min),
                    label(t, max)
                )
            }
        }
        (Some(t), Some((_, (run, _)))) => {
            format!(", cycle time {:.2} s ({})", run.report.cycle_time_s, t.name)
        }
        (Some(t), None) => format!(", task {} cannot be simulated", t.name),
    };
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    format!(
        "{}: ok: {}, {}{cycle}, {}",
        file.display(),
        plural(tasks, "task"),
        plural(steps, "step"),
        match built_for {
            Some(t) => format!("builds for {t}"),
            None => "checked for the simulator".to_string(),
        }
    )
}

fn ir(
    file: &PathBuf,
    task: Option<&str>,
    format: IrFormat,
    robot: Option<&str>,
    report: Reporter,
) -> i32 {
    let loaded = match load(std::slice::from_ref(file)) {
        Ok(l) => l,
        Err(c) => return c,
    };
    let c = driver::check_for_robot(&loaded, task, robot);
    if let Some(msg) = driver::unknown_task(&c.program, file, task) {
        eprintln!("{msg}");
        return 2;
    }
    report.print(&c.diagnostics, &loaded.map);
    if c.diagnostics.iter().any(|d| d.is_error()) {
        return 1;
    }
    match format {
        IrFormat::Text => print!(
            "{}",
            robotc_sema::print::ir_text(&c.program, &c.ir, &loaded.map)
        ),
        IrFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&c.ir).unwrap_or_default()
        ),
    }
    0
}

fn explain(code: &str, format: report::Format) -> i32 {
    match robotc_diagnostics::lookup(code) {
        Some(info) if format == report::Format::Json => {
            let entry = serde_json::json!({
                "code": info.code.0,
                "title": info.title,
                "explanation": info.explanation,
            });
            println!("{entry}");
            0
        }
        Some(info) => {
            println!("{}: {}\n\n{}", info.code, info.title, info.explanation);
            0
        }
        None => {
            eprintln!("error: unknown diagnostic code `{code}` (codes look like E0201; see docs/diagnostics.md)");
            2
        }
    }
}

struct RunArgs<'a> {
    file: &'a std::path::Path,
    task: Option<&'a str>,
    world_out: Option<&'a std::path::Path>,
    robot: Option<&'a str>,
    trace: Option<&'a std::path::Path>,
    faults: Option<&'a std::path::Path>,
    inputs: Option<&'a std::path::Path>,
    realtime: bool,
    report: Reporter,
}

/// Prints progress lines, writes trace records, and with `--realtime` sleeps so that
/// simulated time does not run ahead of the wall clock.
struct CliObserver {
    trace: Option<std::io::BufWriter<std::fs::File>>,
    trace_error: Option<String>,
    realtime: Option<std::time::Instant>,
}

impl robotc_runtime::Observer for CliObserver {
    fn line(&mut self, text: &str) {
        println!("{text}");
        let _ = std::io::stdout().flush();
    }
    fn wants_trace(&self) -> bool {
        self.trace.is_some()
    }
    fn trace(&mut self, record: &robotc_runtime::TraceRecord) {
        if let Some(w) = &mut self.trace {
            let line = serde_json::to_string(record).unwrap_or_default();
            if let Err(e) = writeln!(w, "{line}") {
                self.trace_error.get_or_insert(e.to_string());
            }
        }
    }
    fn wants_time(&self) -> bool {
        self.realtime.is_some()
    }
    fn time(&mut self, t_s: f64) {
        if let Some(start) = self.realtime {
            let due = std::time::Duration::from_secs_f64(t_s.clamp(0.0, 1e7));
            if let Some(wait) = due.checked_sub(start.elapsed()) {
                std::thread::sleep(wait);
            }
        }
    }
}

/// A file of the command line as text (invalid UTF-8 replaced); `None` after saying why
/// it cannot be read.
fn read_text(path: &std::path::Path) -> Option<String> {
    match std::fs::read(path) {
        Ok(b) => Some(String::from_utf8_lossy(&b).into_owned()),
        Err(e) => {
            eprintln!("error: cannot read `{}`: {e}", path.display());
            None
        }
    }
}

fn run(a: &RunArgs) -> i32 {
    let file = a.file.to_path_buf();
    let loaded = match load(std::slice::from_ref(&file)) {
        Ok(l) => l,
        Err(c) => return c,
    };
    // `--task T` verifies T (and what it calls) only, as `build --task T` does.
    // The simulated controller's linear moves are the verifier's, remembered (`PathMemo`);
    // a fault that changes the world changes their digests, and they are computed.
    let _memo = robotc_geometry::path::memo::PathMemo::open();
    let c = driver::check_for_robot(&loaded, a.task, a.robot);
    if let Some(msg) = driver::unknown_task(&c.program, &file, a.task) {
        eprintln!("{msg}");
        return 2;
    }
    a.report.print(&c.diagnostics, &loaded.map);
    if c.diagnostics.iter().any(|d| d.is_error()) {
        return 1;
    }
    let chosen = driver::run_task(&c.ir.tasks, a.task);
    let Some(t) = chosen else {
        let names: Vec<&str> = c.ir.tasks.iter().map(|t| t.name.as_str()).collect();
        match a.task {
            Some(name) => eprintln!(
                "error: no task `{name}` in {} (tasks: {})",
                file.display(),
                names.join(", ")
            ),
            None => eprintln!(
                "error: say which task to run with --task (tasks: {})",
                names.join(", ")
            ),
        }
        return 2;
    };
    let faults = match a.faults {
        None => robotc_runtime::Faults::default(),
        Some(path) => {
            let Some(text) = read_text(path) else {
                return 2;
            };
            match robotc_runtime::Faults::parse(&text, &c.program, t) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("error: in the faults file `{}`: {e}", path.display());
                    return 2;
                }
            }
        }
    };
    let inputs = match a.inputs {
        None => robotc_runtime::Inputs::default(),
        Some(path) => {
            let Some(text) = read_text(path) else {
                return 2;
            };
            match robotc_runtime::Inputs::parse(&text, &c.program) {
                Ok(i) => i,
                Err(e) => {
                    eprintln!("error: in the inputs file `{}`: {e}", path.display());
                    return 2;
                }
            }
        }
    };
    let trace = match a.trace {
        None => None,
        Some(path) => match std::fs::File::create(path) {
            Ok(f) => Some(std::io::BufWriter::new(f)),
            Err(e) => {
                eprintln!("error: cannot write `{}`: {e}", path.display());
                return 2;
            }
        },
    };
    let mut obs = CliObserver {
        trace,
        trace_error: None,
        realtime: a.realtime.then(std::time::Instant::now),
    };
    let map = &loaded.map;
    let locate = |s: &robotc_sema::ir::Step| robotc_runtime::SourceLoc::of(map, s.span);
    let setup = robotc_runtime::Setup {
        program: &c.program,
        task: t,
        robot: a.robot,
        faults: &faults,
        inputs: &inputs,
        locate: &locate,
    };
    let outcome = match robotc_runtime::simulate(&setup, &mut obs) {
        Ok(o) => o,
        Err(e) => {
            a.report.print(&[e.diagnostic()], &loaded.map);
            return 2;
        }
    };
    let rep = &outcome.report;
    println!(
        "summary: task {}, {} steps, {}",
        t.name,
        rep.steps,
        match &rep.stopped {
            Some(s) => format!("stopped: {s}"),
            None => "completed".into(),
        }
    );
    println!("  cycle time      {:.2} s", rep.cycle_time_s);
    println!("  TCP path        {:.3} m", rep.path_length_m);
    println!("  gripper cycles  {}", rep.gripper_cycles);
    if rep.faults_seen.is_empty() {
        println!("  faults seen     none");
    } else {
        println!("  faults seen     {}", rep.faults_seen.len());
        for f in &rep.faults_seen {
            println!("    {f}");
        }
    }
    for f in &rep.faults_unused {
        println!("  warning: fault {f}");
    }
    // A failure the controller would not notice: the run carried on as the program would,
    // and the task did not do what was verified.
    if !rep.unnoticed.is_empty() {
        println!("  unnoticed       {}", rep.unnoticed.len());
        for u in &rep.unnoticed {
            println!("    {u}");
        }
    }
    let mut code = i32::from(rep.stopped.is_some() || !rep.unnoticed.is_empty());
    if let Some(mut w) = obs.trace.take() {
        if let Err(e) = w.flush() {
            obs.trace_error.get_or_insert(e.to_string());
        }
    }
    if let (Some(e), Some(path)) = (&obs.trace_error, a.trace) {
        eprintln!("error: cannot write `{}`: {e}", path.display());
        code = 2;
    }
    if let Some(path) = a.world_out {
        let text =
            serde_json::to_string_pretty(&robotc_runtime::world_json(&c.program, &outcome.scene))
                .unwrap_or_default();
        if let Err(e) = std::fs::write(path, text + "\n") {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return 2;
        }
    }
    code
}
