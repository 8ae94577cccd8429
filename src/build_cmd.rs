//! `robotc build`: verify, then print vendor code into a directory. Output goes to a
//! temporary file that is renamed into place, so a failed build leaves nothing partial.

use robotc::driver;
use robotc::report::Reporter;
use std::path::{Path, PathBuf};

pub struct BuildArgs<'a> {
    pub file: &'a Path,
    pub target: Option<&'a str>,
    pub robot: Option<&'a str>,
    pub task: Option<&'a str>,
    pub out_dir: Option<&'a Path>,
    pub report: Reporter,
}

pub fn build_main(a: &BuildArgs) -> i32 {
    let loaded = match driver::load_or_exit(&[a.file.to_path_buf()]) {
        Ok(l) => l,
        Err(code) => return code,
    };
    // The cross-check's linear moves are the verifier's, remembered (`PathMemo`).
    let _memo = robotc_geometry::path::memo::PathMemo::open();
    let mut c = driver::check_for_robot(&loaded, a.task, a.robot);
    if let Some(msg) = driver::unknown_task(&c.program, a.file, a.task) {
        eprintln!("{msg}");
        return 2;
    }
    // No code for a task the simulator does not run as verified (E0770). The code is
    // generated beside the cross-check and used only when the cross-check agrees.
    let generate = !c.diagnostics.iter().any(|d| d.is_error());
    let (generated, (_, found)) =
        driver::generate_beside_cross_check(&c, &loaded.map, a.task, a.robot, a.target, generate);
    c.diagnostics.extend(found);
    a.report.print(&c.diagnostics, &loaded.map);
    if c.diagnostics.iter().any(|d| d.is_error()) {
        return 1;
    }
    // The program a controller starts runs one task: `main`, else the only one — the rule
    // of `robotc run`, the same for every target. Several and none named `main`: the user
    // says which.
    if a.task.is_none() && c.ir.tasks.len() > 1 && !c.ir.tasks.iter().any(|t| t.name == "main") {
        let names: Vec<&str> = c.ir.tasks.iter().map(|t| t.name.as_str()).collect();
        eprintln!(
            "error: say which task to build with --task (tasks: {}), or name one `main`",
            names.join(", ")
        );
        return 2;
    }
    let generated =
        generated.unwrap_or_else(|| driver::generate(&c, &loaded.map, a.robot, a.target));
    let files = match generated {
        Ok((_, files)) => files,
        Err(driver::BuildError::Usage(msg, code)) => {
            eprintln!("error: {msg}");
            return code;
        }
        Err(driver::BuildError::Program(diags)) => {
            a.report.print(&diags, &loaded.map);
            return 1;
        }
    };
    let dir: PathBuf = a
        .out_dir
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!(
            "error: cannot create output directory `{}`: {e}",
            dir.display()
        );
        return 2;
    }
    // Write everything to temporary names first; rename only when all writes succeeded.
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    for f in &files {
        let final_path = dir.join(&f.name);
        let tmp = dir.join(format!(".{}.robotc-tmp", f.name));
        if let Err(e) = std::fs::write(&tmp, &f.contents) {
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            let _ = std::fs::remove_file(&tmp);
            eprintln!("error: cannot write `{}`: {e}", final_path.display());
            return 2;
        }
        staged.push((tmp, final_path));
    }
    for (tmp, final_path) in &staged {
        if let Err(e) = std::fs::rename(tmp, final_path) {
            eprintln!("error: cannot write `{}`: {e}", final_path.display());
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return 2;
        }
        println!("wrote {}", final_path.display());
    }
    0
}
