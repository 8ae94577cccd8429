//! `robotc preview FILE [--task NAME] [--robot NAME] [--format html|svg] [-o OUT]`: the
//! verified plan over the cell, as one self-contained HTML page (3-D view, timeline) or as
//! deterministic top and side views in SVG (docs/view.md).
//!
//! Exit status: 0 when the view was written and the program has no errors; 1 when it was
//! written and the program has errors (the view shows what was verified up to the first
//! failure, the failed target and its diagnostic; the diagnostics also go to stderr);
//! 2 when nothing was written (unreadable file, unknown task, unwritable output).

use robotc::driver;
use robotc_diagnostics::{registry as codes, Diagnostic};
use robotc_sema::ir::TaskIr;
use robotc_view::doc::{RobotSetup, ViewDoc};
use std::io::Write;
use std::path::Path;

#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub enum Format {
    Html,
    Svg,
}

pub struct PreviewArgs<'a> {
    pub file: &'a Path,
    pub task: Option<&'a str>,
    pub robot: Option<&'a str>,
    pub format: Format,
    pub out: Option<&'a Path>,
    pub report: robotc::report::Reporter,
}

/// Builds the scene document of a loaded program.
pub fn build_doc(
    loaded: &driver::Loaded,
    title: &str,
    task: Option<&str>,
    robot: Option<&str>,
) -> Result<(ViewDoc, Vec<Diagnostic>), String> {
    let mut c = driver::check_symbolic(loaded, task);
    let symbolic_ok = !c.diagnostics.iter().any(|d| d.is_error());
    if symbolic_ok {
        let geo = robotc_verify::verify(&c.program, &loaded.map, &mut c.ir, robot);
        c.diagnostics.extend(geo);
    }
    if let Some(t) = task {
        if c.program.task_named(t).is_none() {
            let names: Vec<&str> = c.program.tasks.iter().map(|t| t.name.as_str()).collect();
            return Err(format!(
                "no task `{t}` in {title} (tasks: {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ));
        }
    }
    // Taken from the IR: the replay drops each step once it is in the plan.
    let tasks: Vec<TaskIr> = std::mem::take(&mut c.ir.tasks)
        .into_iter()
        .filter(|t| task.is_none_or(|n| t.name == n))
        .collect();
    let mut diags = c.diagnostics.clone();
    if !symbolic_ok {
        let span = tasks.first().map(|t| t.span).or_else(|| {
            c.diagnostics
                .iter()
                .find(|d| d.is_error())
                .and_then(|d| d.primary_span())
        });
        diags.push(
            Diagnostic::warning(
                codes::PREVIEW_UNVERIFIED,
                "the preview shows the cell without a verified plan: the program has errors",
                span,
            )
            .with_help(
                "fix the errors above; geometric verification runs on a program without them",
            ),
        );
    }
    for o in &c.program.objects {
        if o.props.size.is_none() && !o.human {
            diags.push(
                Diagnostic::warning(
                    codes::PREVIEW_NO_SHAPE,
                    format!(
                        "`{}` has no size: the view draws it as a small sphere",
                        o.name
                    ),
                    o.span,
                )
                .with_help("give it (or its kind) a `size [x, y, z] mm`"),
            );
        }
    }
    let setup = RobotSetup::of(&c.program, robot).ok();
    let mut doc = robotc_view::view_doc(
        title,
        &c.program,
        setup.as_ref(),
        &loaded.map,
        tasks,
        symbolic_ok,
        &diags,
    );
    doc.selected = doc.plans.iter().position(|p| p.name == "main").unwrap_or(0);
    Ok((doc, diags))
}

/// Writes the preview of a file to `out` (the page as it is made); returns whether the
/// program has errors.
fn write(a: &PreviewArgs, out: &mut dyn Write) -> Result<bool, String> {
    let loaded = driver::load(&[a.file.to_path_buf()]).map_err(|e| e.to_string())?;
    let title = a.file.display().to_string();
    let (doc, diags) = build_doc(&loaded, &title, a.task, a.robot)?;
    a.report.print(&diags, &loaded.map);
    let written = match a.format {
        Format::Html => robotc_view::html::write_preview_html(out, &doc),
        Format::Svg => out.write_all(
            robotc_view::svg::svg(&doc, (!doc.plans.is_empty()).then_some(doc.selected)).as_bytes(),
        ),
    };
    written
        .and_then(|_| out.flush())
        .map_err(|e| format!("cannot write the preview: {e}"))?;
    Ok(diags.iter().any(|d| d.is_error()))
}

pub fn preview_main(a: &PreviewArgs) -> i32 {
    let has_errors = match a.out {
        Some(path) => {
            // Written to a temporary name, then renamed: a reader never sees half a page.
            let tmp = path.with_extension(format!(
                "{}.tmp",
                path.extension().and_then(|e| e.to_str()).unwrap_or("out")
            ));
            let res = std::fs::File::create(&tmp)
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
                .and_then(|f| write(a, &mut std::io::BufWriter::with_capacity(1 << 16, f)))
                .and_then(|has_errors| {
                    std::fs::rename(&tmp, path)
                        .map(|_| has_errors)
                        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
                });
            match res {
                Ok(has_errors) => {
                    eprintln!(
                        "wrote {}{}",
                        path.display(),
                        if has_errors {
                            " (the program has errors: the view shows them)"
                        } else {
                            ""
                        }
                    );
                    has_errors
                }
                Err(e) => {
                    let _ = std::fs::remove_file(&tmp);
                    eprintln!("error: {e}");
                    return 2;
                }
            }
        }
        None => {
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
            match write(a, &mut out) {
                Ok(has_errors) => has_errors,
                Err(e) => {
                    eprintln!("error: {e}");
                    return 2;
                }
            }
        }
    };
    i32::from(has_errors)
}
