//! Loading sources and running the front end and symbolic verification.

use robotc_diagnostics::{registry as codes, Diagnostic, FileId, SourceMap, Span};
use robotc_sema::Compilation;
use robotc_syntax::ast;
use std::path::{Path, PathBuf};

pub use robotc_cell::ShippedCatalog;

/// A loaded program: its sources, their syntax trees, and everything found on the way.
pub struct Loaded {
    pub map: SourceMap,
    pub files: Vec<(FileId, ast::File, bool)>,
    pub diagnostics: Vec<Diagnostic>,
}

/// A file that could not be read at all: a usage error (exit 2), not a program error.
#[derive(Debug)]
pub struct IoError {
    pub path: PathBuf,
    pub message: String,
}

impl IoError {
    /// The exit status of a command whose input cannot be read.
    pub const EXIT: i32 = 2;

    /// Says so on standard error (`error: cannot read …`) and gives the exit status.
    pub fn report(&self) -> i32 {
        eprintln!("error: {self}");
        Self::EXIT
    }
}

impl std::fmt::Display for IoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot read `{}`: {}", self.path.display(), self.message)
    }
}

/// [`load`] for a command: an unreadable root is reported on standard error, and the
/// error is the exit status (2).
pub fn load_or_exit(paths: &[PathBuf]) -> Result<Loaded, i32> {
    load(paths).map_err(|e| e.report())
}

/// Colour in human diagnostics: only on a terminal, and never when `NO_COLOR` is set.
pub fn use_color() -> bool {
    use std::io::IsTerminal;
    color_wanted(
        std::env::var_os("NO_COLOR"),
        std::io::stderr().is_terminal(),
    )
}

/// Whether to colour: on a terminal, unless `NO_COLOR` is set to a non-empty value
/// (no-color.org).
pub fn color_wanted(no_color: Option<std::ffi::OsString>, terminal: bool) -> bool {
    no_color.is_none_or(|v| v.is_empty()) && terminal
}

/// Turns bytes into text, reporting invalid UTF-8 at the first bad byte.
pub fn decode(bytes: &[u8]) -> (String, Option<usize>) {
    match std::str::from_utf8(bytes) {
        Ok(s) => (s.to_string(), None),
        Err(e) => (
            String::from_utf8_lossy(bytes).into_owned(),
            Some(e.valid_up_to()),
        ),
    }
}

/// Adds one source text, parses it and records its diagnostics.
pub fn add_source(l: &mut Loaded, name: &str, bytes: &[u8], std: bool) -> FileId {
    let (text, bad) = decode(bytes);
    let id = l.map.add(name, text);
    if let Some(at) = bad {
        l.diagnostics.push(
            Diagnostic::error(
                codes::INVALID_UTF8,
                "the file is not valid UTF-8",
                Span::new(id, at, at + 1),
            )
            .with_primary_message("invalid byte here")
            .with_help(
                "save the file as UTF-8; invalid bytes were replaced so checking could go on",
            ),
        );
    }
    let (ast, diags) = robotc_syntax::parse(&l.map.get(id).text, id);
    l.diagnostics.extend(diags);
    l.files.push((id, ast, std));
    id
}

/// A loader with the stdlib already in it.
pub fn new_loaded() -> Loaded {
    let mut l = Loaded {
        map: SourceMap::new(),
        files: Vec::new(),
        diagnostics: Vec::new(),
    };
    for (name, text) in robotc_sema::STDLIB {
        add_source(&mut l, name, text.as_bytes(), true);
    }
    l
}

/// A file to load: one on disk, or an editor's buffer (its text, and its path when it is
/// saved, for the `use`s relative to it).
pub enum Root<'a> {
    Path(PathBuf),
    Buffer {
        name: &'a str,
        text: &'a str,
        path: Option<&'a Path>,
    },
}

/// What [`load_roots`] loaded, and where each file came from.
pub struct LoadReport {
    pub loaded: Loaded,
    /// The roots' file ids, in the order they were loaded (the last root first).
    pub roots: Vec<FileId>,
    /// The files read from disk (roots given as paths and every `use`d file).
    pub disk: Vec<(FileId, PathBuf)>,
    /// For each file a `use` brought in (stdlib modules included): the `use` in a root
    /// file that brought it, directly or through other files.
    pub origins: std::collections::HashMap<FileId, Span>,
}

/// Loads the given files and, transitively, what they `use`.
pub fn load(paths: &[PathBuf]) -> Result<Loaded, IoError> {
    load_roots(paths.iter().cloned().map(Root::Path).collect()).map(|r| r.loaded)
}

/// The one loader of `use`d files, for `robotc` and the language server: the roots and
/// what they `use`, depth first from the last root, each file once (by canonical path). A root path that
/// cannot be read is an [`IoError`]; a `use`d file that cannot be read is an E0209 at the
/// `use`.
pub fn load_roots(roots: Vec<Root>) -> Result<LoadReport, IoError> {
    let mut l = new_loaded();
    let mut report_roots = Vec::new();
    let mut disk: Vec<(FileId, PathBuf)> = Vec::new();
    let mut origins: std::collections::HashMap<FileId, Span> = Default::default();
    let mut seen: Vec<PathBuf> = Vec::new();
    let mut std_loaded: Vec<String> = Vec::new();
    let canonical = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    // (file to read, or a buffer already added; the `use` that asked for it)
    enum Next<'a> {
        Disk(PathBuf, Option<(Span, Option<Span>)>),
        Buffer(&'a str, &'a str, Option<&'a Path>),
    }
    let mut queue: Vec<Next> = roots
        .into_iter()
        .map(|r| match r {
            Root::Path(p) => Next::Disk(p, None),
            Root::Buffer { name, text, path } => Next::Buffer(name, text, path),
        })
        .collect();
    // A stack: the last root first, each file followed by what it uses.
    while let Some(next) = queue.pop() {
        let (id, path, origin) = match next {
            Next::Buffer(name, text, path) => {
                if let Some(p) = path {
                    seen.push(canonical(p));
                }
                let id = add_source(&mut l, name, text.as_bytes(), false);
                report_roots.push(id);
                (id, path.map(Path::to_path_buf), None)
            }
            Next::Disk(path, from) => {
                let key = canonical(&path);
                if seen.contains(&key) {
                    continue;
                }
                seen.push(key);
                let bytes = match std::fs::read(&path) {
                    Ok(b) => b,
                    Err(e) => match from {
                        None => {
                            return Err(IoError {
                                path,
                                message: e.to_string(),
                            })
                        }
                        Some((span, _)) => {
                            l.diagnostics.push(
                                Diagnostic::error(
                                    codes::UNKNOWN_FILE,
                                    format!("cannot read `{}`: {e}", path.display()),
                                    span,
                                )
                                .with_primary_message("used here")
                                .with_help(
                                    "paths in `use` are relative to the file that uses them",
                                ),
                            );
                            continue;
                        }
                    },
                };
                let id = add_source(&mut l, &path.display().to_string(), &bytes, false);
                disk.push((id, path.clone()));
                match from {
                    None => report_roots.push(id),
                    Some((span, root_use)) => {
                        origins.insert(id, root_use.unwrap_or(span));
                    }
                }
                (
                    id,
                    Some(path),
                    from.map(|(span, root_use)| root_use.unwrap_or(span)),
                )
            }
        };
        let uses: Vec<ast::UseDecl> = l
            .files
            .iter()
            .rev()
            .find(|(f, _, _)| *f == id)
            .map(|(_, f, _)| {
                f.items
                    .iter()
                    .filter_map(|i| match i {
                        ast::Item::Use(u) => Some(u.clone()),
                        _ => None,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let dir = path
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf);
        for u in uses {
            // The `use` in a root that (transitively) brought this file in.
            let root_use = origin.unwrap_or(u.span);
            match u.target {
                ast::UseTarget::File(rel, span) => match &dir {
                    Some(dir) => {
                        queue.push(Next::Disk(dir.join(rel), Some((span, Some(root_use)))))
                    }
                    None => l.diagnostics.push(
                        Diagnostic::error(
                            codes::UNKNOWN_FILE,
                            format!("cannot read `{rel}`: the document is not saved"),
                            span,
                        )
                        .with_help("paths in `use` are relative to the file that uses them; save the file first"),
                    ),
                },
                ast::UseTarget::Std(parts) => {
                    if let Some(sid) = use_std(&mut l, &parts, &mut std_loaded) {
                        origins.insert(sid, root_use);
                    }
                }
            }
        }
    }
    Ok(LoadReport {
        loaded: l,
        roots: report_roots,
        disk,
        origins,
    })
}

/// Resolves `use std` / `use std.NAME`: adds the module's source once (returning its id
/// when it was added now), or reports an unknown module. Shared by [`load`] and the
/// language server.
pub fn use_std(l: &mut Loaded, path: &[ast::Ident], loaded: &mut Vec<String>) -> Option<FileId> {
    let first = path.first()?;
    if first.name != "std" {
        l.diagnostics.push(
            Diagnostic::error(
                codes::UNKNOWN_FILE,
                format!("unknown module `{}`", first.name),
                first.span,
            )
            .with_help("write `use std`, `use std.english` or `use \"file.robo\"`"),
        );
        return None;
    }
    if let Some(extra) = path.get(2) {
        l.diagnostics.push(Diagnostic::error(
            codes::UNKNOWN_FILE,
            "stdlib modules are one level deep",
            extra.span,
        ));
        return None;
    }
    let module = path.get(1)?;
    match robotc_sema::STD_MODULES
        .iter()
        .find(|(n, _, _)| *n == module.name)
    {
        Some((n, file, text)) => {
            if loaded.iter().any(|x| x == n) {
                return None;
            }
            loaded.push(n.to_string());
            Some(add_source(l, file, text.as_bytes(), true))
        }
        None => {
            let names: Vec<&str> = robotc_sema::STD_MODULES.iter().map(|m| m.0).collect();
            l.diagnostics.push(
                Diagnostic::error(
                    codes::UNKNOWN_FILE,
                    format!("the stdlib has no module `{}`", module.name),
                    module.span,
                )
                .with_help_opt(
                    robotc_diagnostics::did_you_mean(&module.name, names.iter().copied())
                        .map(|h| format!("did you mean `std.{h}`?")),
                )
                .with_note(format!("stdlib modules: {}", names.join(", "))),
            );
            None
        }
    }
}

/// Loads in-memory sources (tests, the language server, the REPL).
pub fn load_str(name: &str, text: &str) -> Loaded {
    let mut l = new_loaded();
    add_source(&mut l, name, text.as_bytes(), false);
    l
}

/// Runs semantic analysis, symbolic and then geometric verification over a loaded program,
/// then the simulator's cross-check ([`cross_check`]), as `robotc check` does.
/// Geometric verification runs only when the program is symbolically sound.
pub fn check(l: &Loaded, task: Option<&str>) -> Compilation {
    // The cross-check's linear moves are the verifier's, remembered (`PathMemo`).
    let _memo = robotc_geometry::path::memo::PathMemo::open();
    let mut c = check_for_robot(l, task, None);
    let _ = cross_check(&mut c, &l.map, task, None);
    c
}

/// As [`check`], verifying geometrically for another robot model (`--robot`).
pub fn check_for_robot(l: &Loaded, task: Option<&str>, robot: Option<&str>) -> Compilation {
    let mut c = check_symbolic(l, task);
    // The tool's wiring against the controller of the robot verified for: a signal it
    // cannot address is an error of `check` as of `build` (docs/targets/io.md).
    let model = robot
        .map(str::to_string)
        .or_else(|| c.program.robots.first().map(|r| r.model.clone()));
    if let Some(target) =
        model.and_then(|m| robotc_codegen::Target::native_for_robot(&c.program, &m))
    {
        if !c.diagnostics.iter().any(|d| d.is_error()) {
            let wiring = robotc_codegen::io::check_program(&c.program, target);
            c.diagnostics.extend(wiring);
        }
    }
    if !c.diagnostics.iter().any(|d| d.is_error()) {
        let geo = robotc_verify::verify(&c.program, &l.map, &mut c.ir, robot);
        c.diagnostics.extend(geo);
    }
    c
}

/// `check` and `build`'s last word: the task `run` would run (`task`, else `main`, else the
/// only one) is simulated without faults, and a stop is E0770 at the step it stopped in.
/// Verification and the simulator compose poses and shapes through the same crates, so
/// they agree by construction; this is the test that they did. A task that waits for the
/// cell's inputs has no run without an input schedule and is not simulated here. A task
/// that branches on the cell's inputs is simulated once per path (`TaskIr::paths`, at most
/// [`MAX_SIMULATED_PATHS`] of them), each path's steps as one straight task, and a stop
/// on one path names it.
/// Returns the simulated runs (`None` when there was none to make; after a stop, up to the
/// path that stopped), whose cycle times `check` prints.
pub fn cross_check(
    c: &mut Compilation,
    map: &SourceMap,
    task: Option<&str>,
    robot: Option<&str>,
) -> Option<SimulatedRuns> {
    let (runs, found) = cross_check_of(c, map, task, robot);
    c.diagnostics.extend(found);
    runs
}

/// [`cross_check`] without changing `c`: the runs, and the diagnostics it would add (a
/// caller that runs the code generator beside it, on another thread, adds them after the
/// generator's).
pub fn cross_check_of(
    c: &Compilation,
    map: &SourceMap,
    task: Option<&str>,
    robot: Option<&str>,
) -> (Option<SimulatedRuns>, Vec<Diagnostic>) {
    let mut found = Vec::new();
    if c.diagnostics.iter().any(|d| d.is_error()) {
        return (None, found);
    }
    let runs = simulate_paths(c, map, task, robot, &mut found);
    (runs, found)
}

fn simulate_paths(
    c: &Compilation,
    map: &SourceMap,
    task: Option<&str>,
    robot: Option<&str>,
    found: &mut Vec<Diagnostic>,
) -> Option<SimulatedRuns> {
    let t = run_task(&c.ir.tasks, task)?;
    if waits_for_inputs(t) {
        return None;
    }
    let mut all = t.paths_up_to(MAX_SIMULATED_PATHS + 1);
    let more = all.len() > MAX_SIMULATED_PATHS;
    all.truncate(MAX_SIMULATED_PATHS);
    let mut runs = SimulatedRuns {
        task: t.name.clone(),
        paths: Vec::new(),
        more,
    };
    for (reads, steps) in all {
        let path = path_task(t, &steps);
        let faults = robotc_runtime::Faults::default();
        let locate = |s: &robotc_sema::ir::Step| robotc_runtime::SourceLoc::of(map, s.span);
        let setup = robotc_runtime::Setup {
            program: &c.program,
            task: &path,
            robot,
            faults: &faults,
            inputs: robotc_runtime::Inputs::NONE,
            locate: &locate,
        };
        // A robot the simulator cannot load was reported by verification already.
        let o = robotc_runtime::simulate(&setup, &mut robotc_runtime::Quiet).ok()?;
        // A stop, or a failure the controller would not notice (the run carries on).
        let (why, span) = match (&o.report.stopped, o.report.stopped_step) {
            (Some(why), Some(k)) => (why, path.steps.get(k).map_or(t.span, |s| s.span)),
            _ => match o.report.unnoticed.first() {
                Some(why) => (why, t.span),
                None => {
                    runs.paths.push(PathRun {
                        reads,
                        report: o.report,
                    });
                    continue;
                }
            },
        };
        let why = why.clone();
        let mut d = Diagnostic::error(
            codes::SIM_DISAGREES,
            format!(
                "verification accepted task `{}`, but the simulator contradicts it: {why}",
                t.name
            ),
            span,
        )
        .with_primary_message("the simulated run differs here")
        .with_help("this is a defect of robotc; `robotc run` shows the simulated run, and changing this step (another slot, target or approach) avoids it until it is fixed");
        if let Some(text) = robotc_sema::print::path_text(&c.program, map, &t.branches, &reads) {
            d = d.with_note(format!("on the path {text}"));
        }
        found.push(d);
        // The first path that differs is reported; its run is the last one returned.
        runs.paths.push(PathRun {
            reads,
            report: o.report,
        });
        break;
    }
    Some(runs)
}

/// What [`generate`] gives, when it ran.
pub type Generated =
    Option<Result<(robotc_codegen::Target, Vec<robotc_codegen::OutputFile>), BuildError>>;

/// [`generate`] (when `generate` is set) on a second thread, and [`cross_check_of`] on
/// this one (whose path memo the cross-check's moves meet): both only read the verified
/// compilation, so the two answers are those of running them one after the other. The
/// caller decides what each answer means in its order (`check` adds the generator's
/// diagnostics first, `build` the cross-check's).
pub fn generate_beside_cross_check(
    c: &Compilation,
    map: &SourceMap,
    task: Option<&str>,
    robot: Option<&str>,
    target: Option<&str>,
    generate: bool,
) -> (Generated, (Option<SimulatedRuns>, Vec<Diagnostic>)) {
    std::thread::scope(|s| {
        let generator = generate.then(|| {
            std::thread::Builder::new()
                .name("codegen".into())
                // A main thread's usual 8 MiB, not a spawned one's 2 MiB.
                .stack_size(8 << 20)
                .spawn_scoped(s, || self::generate(c, map, robot, target))
        });
        let checked = cross_check_of(c, map, task, robot);
        let generated = generator.map(|g| match g {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: generate here.
            Err(_) => self::generate(c, map, robot, target),
        });
        (generated, checked)
    })
}

/// At most this many paths of a task are simulated by [`cross_check`] (a `while … max
/// 100` has 101; independent `if`s double the paths each).
pub const MAX_SIMULATED_PATHS: usize = 128;

/// The cross-check's runs of a task: one per path simulated, in the order of
/// `TaskIr::paths` (one path of every step for a task without branches).
pub struct SimulatedRuns {
    pub task: String,
    pub paths: Vec<PathRun>,
    /// Whether the task has more paths than [`MAX_SIMULATED_PATHS`], the rest not simulated.
    pub more: bool,
}

/// One path's simulated run: the readings that make it (none for a task without
/// branches) and the run's report.
pub struct PathRun {
    pub reads: Vec<robotc_sema::ir::Test>,
    pub report: robotc_runtime::RunReport,
}

impl SimulatedRuns {
    /// The path of the shortest and of the longest cycle time (the first of equal ones).
    pub fn shortest_and_longest(&self) -> Option<(&PathRun, &PathRun)> {
        let time = |r: &&PathRun| r.report.cycle_time_s;
        let min = self
            .paths
            .iter()
            .min_by(|a, b| time(a).total_cmp(&time(b)))?;
        let max = self
            .paths
            .iter()
            .rev()
            .max_by(|a, b| time(a).total_cmp(&time(b)))?;
        Some((min, max))
    }
}

/// The steps `steps` of task `t` (one of its paths) as a task without branches: what the
/// simulator runs when the inputs read as the path does.
pub fn path_task(t: &robotc_sema::ir::TaskIr, steps: &[usize]) -> robotc_sema::ir::TaskIr {
    robotc_sema::ir::TaskIr {
        name: t.name.clone(),
        span: t.span,
        initial: t.initial.clone(),
        steps: steps
            .iter()
            .map(|&k| robotc_sema::ir::Step {
                guard: Vec::new(),
                ..t.steps[k].clone()
            })
            .collect(),
        branches: Vec::new(),
    }
}

/// `error: no task `T` in FILE (tasks: …)` when `task` names no task of the program (the
/// commands that take `--task` exit 2 with it).
pub fn unknown_task(
    p: &robotc_sema::model::Program,
    file: &Path,
    task: Option<&str>,
) -> Option<String> {
    let t = task?;
    if p.task_named(t).is_some() {
        return None;
    }
    let names: Vec<&str> = p.tasks.iter().map(|t| t.name.as_str()).collect();
    Some(format!(
        "error: no task `{t}` in {} (tasks: {})",
        file.display(),
        names.join(", ")
    ))
}

/// The task `run` runs: `name`, else `main`, else the only one.
pub fn run_task<'t>(
    tasks: &'t [robotc_sema::ir::TaskIr],
    name: Option<&str>,
) -> Option<&'t robotc_sema::ir::TaskIr> {
    match name {
        Some(n) => tasks.iter().find(|x| x.name == n),
        None => tasks
            .iter()
            .find(|x| x.name == "main")
            .or(if tasks.len() == 1 {
                tasks.first()
            } else {
                None
            }),
    }
}

/// Whether a task waits for the cell's inputs (its time and its path are the cell's).
pub fn waits_for_inputs(t: &robotc_sema::ir::TaskIr) -> bool {
    t.steps
        .iter()
        .flat_map(|s| s.motions.iter())
        .any(|m| matches!(m.motion, robotc_sema::ir::Motion::WaitSignal { .. }))
}

/// Semantic analysis and symbolic verification only (the front end's benchmark).
pub fn check_symbolic(l: &Loaded, task: Option<&str>) -> Compilation {
    let files: Vec<(FileId, &ast::File, bool)> =
        l.files.iter().map(|(id, f, s)| (*id, f, *s)).collect();
    let mut c = robotc_sema::check(&files, &l.map, &ShippedCatalog, task);
    let mut all = l.diagnostics.clone();
    all.append(&mut c.diagnostics);
    c.diagnostics = all;
    c
}

/// Why a verified program cannot be printed for a target.
pub enum BuildError {
    /// Not a diagnostic: the message for standard error (`error: …`) and the exit status
    /// (2 for a usage error, 1 for a cell without a robot).
    Usage(String, i32),
    /// The program cannot be built (exit 1): the diagnostics.
    Program(Vec<Diagnostic>),
}

/// The target `robotc build` prints for: `--target NAME`, else the robot model's own
/// language (`robot_override` is `--robot`).
pub fn build_target(
    c: &Compilation,
    robot_override: Option<&str>,
    target: Option<&str>,
) -> Result<robotc_codegen::Target, BuildError> {
    use robotc_codegen::Target;
    let Some(robot) = c.program.robots.first() else {
        return Err(BuildError::Usage("the cell has no robot".into(), 1));
    };
    let model = robot_override.unwrap_or(&robot.model);
    let native = Target::native_for_robot(&c.program, model);
    let target = match target {
        None => native.ok_or_else(|| {
            BuildError::Usage(
                format!("robot model `{model}` has no default target; pass --target"),
                2,
            )
        })?,
        Some(name) => Target::from_name(name).ok_or_else(|| {
            BuildError::Usage(
                format!("unknown target `{name}` (targets: rapid, urscript, sunrise)"),
                2,
            )
        })?,
    };
    // Whether the robot's controller runs that target (E0902) is the build path's own
    // check (`robotc_codegen::build`), shared with the REPL's `execute TARGET`.
    Ok(target)
}

/// The one path from a verified program to vendor code, for `robotc build` (which writes
/// the files) and `robotc check` (which only wants to know it would work, so `check`
/// fails exactly when `build` would): the target ([`build_target`]), the code generator's
/// plan of every task of `c`, and the printer's output or its capability errors.
pub fn generate(
    c: &Compilation,
    map: &SourceMap,
    robot_override: Option<&str>,
    target: Option<&str>,
) -> Result<(robotc_codegen::Target, Vec<robotc_codegen::OutputFile>), BuildError> {
    let target = build_target(c, robot_override, target)?;
    let model = robot_override
        .or(c.program.robots.first().map(|r| r.model.as_str()))
        .unwrap_or_default();
    // The code generator's one build path (shared with the REPL's `execute TARGET`):
    // the wiring check, the plan, the printer and the program's io.json.
    robotc_codegen::build(&c.program, &c.ir.tasks, map, model, Some(target))
        .map(|b| (b.target, b.files))
        .map_err(|e| match e {
            robotc_codegen::BuildError::Diagnostics(d) => BuildError::Program(d),
            robotc_codegen::BuildError::NoTarget { robot_model } => BuildError::Usage(
                format!("robot model `{robot_model}` has no default target; pass --target"),
                2,
            ),
        })
}
