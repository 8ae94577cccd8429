//! `robotc build` end to end: outputs per target, retargeting, the mismatch and capability
//! errors, and that nothing partial is ever written.

use std::path::{Path, PathBuf};

mod common;
use common::robotc;

fn fresh_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robotc-build-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn files_in(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn the_palette_builds_for_its_own_robot_and_for_the_other_two() {
    let d = fresh_dir("palette");
    let out = robotc(&[
        "build",
        "examples/palette/main.robo",
        "-o",
        d.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(files_in(&d), ["palette_lab.io.json", "palette_lab.mod"]);
    let module = std::fs::read_to_string(d.join("palette_lab.mod")).unwrap();
    // The cell wires its gripper to one valve on `do 1`: that valve, and nothing else.
    let io: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("palette_lab.io.json")).unwrap())
            .unwrap();
    assert_eq!(
        io["signals"],
        serde_json::json!([{
            "role": "grip",
            "direction": "output",
            "type": "DO",
            "name": "do1",
            "declared": "cell: signal grip: do 1",
            "meaning": "on closes the jaws, off opens them",
        }])
    );
    assert!(module.contains("SetDO do1, 1;") && module.contains("SetDO do1, 0;"));
    assert!(!module.contains("doGripper") && !module.contains("diGripper"));
    assert!(module.contains("MODULE"), "{module}");
    assert!(module.contains("abb_irb140"));
    assert!(
        module.contains("examples/palette/main.robo:"),
        "motions carry their source line"
    );

    let d = fresh_dir("palette-ur");
    let out = robotc(&[
        "build",
        "examples/palette/main.robo",
        "--robot",
        "ur5e",
        "-o",
        d.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        files_in(&d).iter().any(|f| f.ends_with(".script")),
        "{:?}",
        files_in(&d)
    );

    let d = fresh_dir("palette-kuka");
    let out = robotc(&[
        "build",
        "examples/palette/main.robo",
        "--robot",
        "kuka_iiwa14",
        "-o",
        d.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        files_in(&d).iter().any(|f| f.ends_with(".java")),
        "{:?}",
        files_in(&d)
    );
}

#[test]
fn a_target_the_robot_does_not_run_is_e0902_and_writes_nothing() {
    let d = fresh_dir("mismatch");
    let out = robotc(&[
        "build",
        "examples/palette/main.robo",
        "--target",
        "urscript",
        "-o",
        d.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("E0902") && err.contains("does not run urscript"),
        "{err}"
    );
    assert!(files_in(&d).is_empty());
}

#[test]
fn a_skill_the_target_cannot_express_is_refused_and_writes_nothing() {
    let d = fresh_dir("capability");
    // A nutrunner with a spindle on an IRB 140, whose standard controller cannot hold the
    // arm compliant along the tool axis while it turns (E0910; the missing `start` and
    // `torque_reached` signals would be E0901 anyway): the cell verifies for the IRB 140,
    // so the only obstacle is the target, and `check` reports it as `build` does.
    let src = d.join("unscrew_abb.robo");
    std::fs::write(
        &src,
        "cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool driver: custom {
            tcp [0, 0, 130] mm
            mass 1 kg
            stroke [0, 30] mm
            grip 80 N
            spindle
            signal close: do 1
            signal open: do 2
        }
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind bolt: part { size [10, 10, 40] mm; mass 25 g }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
    }
    object bolt1: bolt in palette.L1
    initially fastened(bolt1, palette)
}
task main {
    unscrew bolt1
}
",
    )
    .unwrap();
    let check = robotc(&["check", src.to_str().unwrap()]);
    let check_err = String::from_utf8_lossy(&check.stderr);
    assert_eq!(check.status.code(), Some(1), "{check_err}");
    assert!(
        check_err.contains("E0910") && check_err.contains("rapid cannot screw"),
        "{check_err}"
    );
    let sim = robotc(&["check", "--target", "sim", src.to_str().unwrap()]);
    assert_eq!(
        sim.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let out_dir = d.join("out");
    let out = robotc(&[
        "build",
        src.to_str().unwrap(),
        "-o",
        out_dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("E0910") && err.contains("rapid cannot screw"),
        "{err}"
    );
    assert!(!out_dir.exists() || files_in(&out_dir).is_empty());
}

#[test]
fn a_program_that_fails_verification_writes_no_files() {
    let d = fresh_dir("unverified");
    let text = std::fs::read_to_string("examples/palette/main.robo")
        .unwrap()
        .replace("slot L10 at [0, 260, 10] mm", "slot L10 at [0, 900, 10] mm");
    let src = d.join("far.robo");
    std::fs::write(&src, text).unwrap();
    let out_dir = d.join("out");
    let out = robotc(&[
        "build",
        src.to_str().unwrap(),
        "-o",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0701"));
    assert!(
        !out_dir.exists(),
        "no output directory for a program that does not verify"
    );
}

#[test]
fn an_unwritable_output_is_exit_2_with_a_message() {
    let d = fresh_dir("unwritable");
    // A regular file where the output directory should be.
    let blocker = d.join("not_a_dir");
    std::fs::write(&blocker, "x").unwrap();
    let out = robotc(&[
        "build",
        "examples/palette/main.robo",
        "-o",
        blocker.join("sub").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot create output directory"));
}

#[test]
fn builds_are_deterministic_and_leave_no_temporary_files() {
    let a = fresh_dir("det-a");
    let b = fresh_dir("det-b");
    for d in [&a, &b] {
        let out = robotc(&[
            "build",
            "examples/screw_nut/main.robo",
            "-o",
            d.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert_eq!(files_in(&a), files_in(&b));
    assert!(
        files_in(&a).iter().all(|f| !f.contains("robotc-tmp")),
        "{:?}",
        files_in(&a)
    );
    for f in files_in(&a) {
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            "{f} differs"
        );
    }
}

/// Which task a built program runs follows `robotc run`'s rule for every target: `main`,
/// else the only task; several and none named `main` is exit 2 asking for `--task`, and
/// nothing is written. With `--task` it builds, and the program runs that task.
#[test]
fn several_tasks_without_main_need_task_for_every_target() {
    let dir = fresh_dir("multi");
    let src = dir.join("multi.robo");
    let palette = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/palette/main.robo"),
    )
    .unwrap();
    let cell = &palette[..palette.find("\ntask ").expect("the example has tasks")];
    std::fs::write(
        &src,
        format!(
            "{cell}\ntask first {{ move block1 to palette.L10 }}\n\
             task second {{ move block3 to palette.L10 }}\n"
        ),
    )
    .unwrap();
    let src = src.to_str().unwrap();
    for robot in ["abb_irb140", "ur5e", "kuka_iiwa14"] {
        let out_dir = dir.join(robot);
        let o = out_dir.to_str().unwrap();
        let out = robotc(&["build", src, "--robot", robot, "-o", o]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{robot}: {err}");
        assert!(
            err.contains("say which task to build with --task (tasks: first, second)"),
            "{robot}: {err}"
        );
        assert!(
            !out_dir.exists() || files_in(&out_dir).is_empty(),
            "{robot}"
        );

        let out = robotc(&["build", src, "--robot", robot, "--task", "second", "-o", o]);
        assert!(
            out.status.success(),
            "{robot}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let files = files_in(&out_dir);
        let text: String = files
            .iter()
            .map(|f| std::fs::read_to_string(out_dir.join(f)).unwrap())
            .collect();
        // Task names appear as routine names and in the source comments (`(second)`).
        assert!(
            text.contains("second"),
            "{robot}: the task `second` is built"
        );
        let routines = ["task_first", "def first", "taskFirst", "task first"];
        assert!(
            !routines.iter().any(|r| text.contains(r)),
            "{robot}: only the chosen task is built"
        );
    }
}

/// Every build's `PROGRAM.io.json` lists exactly the tool signals its program drives or
/// reads: each one listed appears in the program, and every signal access in the program
/// is listed. The cell's signals are the one source (the palette's valve on `do 1`).
#[test]
fn every_build_lists_exactly_the_signals_its_program_uses() {
    let cases: &[(&str, Option<&str>)] = &[
        ("palette", None),
        ("palette", Some("ur5e")),
        ("palette", Some("kuka_iiwa14")),
        ("handover", None),
        ("regions", None),
        ("die_assembly", None),
        ("screw_nut", None),
    ];
    for (ex, robot) in cases {
        let d = fresh_dir(&format!("io-{ex}-{}", robot.unwrap_or("own")));
        let src = format!("examples/{ex}/main.robo");
        let mut args = vec!["build", src.as_str(), "-o", d.to_str().unwrap()];
        if let Some(r) = robot {
            args.extend(["--robot", r]);
        }
        let out = robotc(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{ex} {robot:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let files = files_in(&d);
        let json = files
            .iter()
            .find(|f| f.ends_with(".io.json"))
            .expect("an io.json");
        let io: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(json)).unwrap()).unwrap();
        let program_file = io["program"].as_str().unwrap();
        assert_eq!(
            json,
            &format!("{}.io.json", program_file.split('.').next().unwrap())
        );
        let program = std::fs::read_to_string(d.join(program_file)).unwrap();
        let code: String = program
            .lines()
            .filter(|l| {
                let t = l.trim_start();
                !t.starts_with('!') && !t.starts_with('#') && !t.starts_with("//")
            })
            .collect::<Vec<_>>()
            .join("\n");
        let mut listed = Vec::new();
        for s in io["signals"].as_array().unwrap() {
            let ty = s["type"].as_str().unwrap();
            let access: Vec<String> = match ty {
                "DO" | "DI" => {
                    let n = s["name"].as_str().unwrap();
                    vec![
                        format!("SetDO {n},"),
                        format!("WaitDI {n},"),
                        format!("DInput({n})"),
                    ]
                }
                "urcap_function" => vec![format!("{}()", s["name"].as_str().unwrap())],
                "io_group_boolean" => {
                    let sig = s["signal"].as_str().unwrap();
                    vec![
                        format!(".set{sig}("),
                        format!(".getInput(\"{sig}\")"),
                        format!(".get{sig}()"),
                    ]
                }
                t => {
                    let n = s["number"].as_u64().unwrap();
                    let f = match t {
                        "tool_digital_out" => "set_tool_digital_out",
                        "tool_digital_in" => "get_tool_digital_in",
                        "standard_digital_out" => "set_standard_digital_out",
                        _ => "get_standard_digital_in",
                    };
                    // Inputs may be read through the backend's wait helper.
                    vec![format!("{f}({n}"), format!("rc_wait_input({n},")]
                }
            };
            assert!(
                access.iter().any(|a| code.contains(a.as_str())),
                "{ex} {robot:?}: {s} is listed but not used"
            );
            listed.extend(access);
        }
        // Every signal access of the program is a listed one.
        for l in code.lines() {
            let t = l.trim();
            for prefix in ["SetDO ", "WaitDI ", "IF DInput("] {
                if let Some(rest) = t.strip_prefix(prefix) {
                    let n = rest.split([',', ')']).next().unwrap();
                    assert!(
                        listed.iter().any(|a| a.contains(n)),
                        "{ex} {robot:?}: `{t}` uses a signal the io.json does not list"
                    );
                }
            }
            for f in [
                "set_tool_digital_out(",
                "set_standard_digital_out(",
                "get_tool_digital_in(",
                "get_standard_digital_in(",
            ] {
                if let Some(i) = t.find(f) {
                    let n = &t[i + f.len()..].split([',', ')']).next().unwrap();
                    if n.chars().all(|c| c.is_ascii_digit()) {
                        assert!(
                            listed.iter().any(|a| a == &format!("{}{n}", &f[..f.len()])),
                            "{ex} {robot:?}: `{t}` is not listed"
                        );
                    }
                }
            }
            if let Some(i) = t.find("IO.set") {
                let sig = t[i + 6..].split('(').next().unwrap();
                assert!(
                    listed.iter().any(|a| a == &format!(".set{sig}(")),
                    "{ex} {robot:?}: `{t}` is not listed"
                );
            }
        }
    }
}

/// Retargeting across the vendors' line-ups: each example builds for the models of each
/// vendor whose reach fits its cell and whose backend can express its tool (the handover's
/// and the regions' grippers switch Robotiq URCap signals, which RAPID cannot; the screw
/// driver is an LBR tool), and a cell too large for a small model fails with the reach
/// diagnostic naming the model.
#[test]
fn examples_retarget_across_the_line_ups() {
    let cases: &[(&str, &[&str])] = &[
        (
            "palette",
            &[
                "ur5e",
                "ur10e",
                "ur16e",
                "abb_irb140",
                "abb_irb1200",
                "kuka_iiwa7",
                "kuka_iiwa14",
                "kuka_med14",
            ],
        ),
        (
            "handover",
            // The Hand-E's URCap functions exist only on UR controllers (E0906 elsewhere).
            &["ur5e", "ur10e", "ur16e"],
        ),
        ("regions", &["ur5e", "ur10e", "ur16e"]),
        (
            "screw_nut",
            &["kuka_iiwa7", "kuka_iiwa14", "kuka_med7", "kuka_med14"],
        ),
    ];
    for (example, models) in cases {
        for model in *models {
            let d = fresh_dir(&format!("retarget-{example}-{model}"));
            let out = robotc(&[
                "build",
                &format!("examples/{example}/main.robo"),
                "--robot",
                model,
                "-o",
                d.to_str().unwrap(),
            ]);
            assert_eq!(
                out.status.code(),
                Some(0),
                "{example} on {model}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(!files_in(&d).is_empty(), "{example} on {model}");
        }
    }
    for (example, small) in [("palette", "ur3e"), ("palette", "abb_irb120")] {
        let d = fresh_dir(&format!("retarget-{example}-{small}"));
        let out = robotc(&[
            "build",
            &format!("examples/{example}/main.robo"),
            "--robot",
            small,
            "-o",
            d.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{example} on {small}: {err}");
        assert!(
            err.contains("[E0701]")
                && err.contains(&format!("({small})"))
                && err.contains("out of reach"),
            "{example} on {small}: {err}"
        );
        assert!(files_in(&d).is_empty(), "nothing written for {small}");
    }
}
