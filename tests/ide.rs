//! The IDE features through the `robotc-ide` crate: hover, definition, references, rename,
//! completion, document symbols and diagnostics, on text with a `$0` cursor marker.

use robotc::editor;
use robotc_ide::{Analysis, RenameError};
use std::path::Path;

const PALETTE: &str = include_str!("../examples/palette/main.robo");
const DIE: &str = include_str!("../examples/die_assembly/main.robo");

fn analyze(text: &str) -> Analysis {
    let path = Path::new("/robotc-test/main.robo");
    editor::analyze(Some(path), "/robotc-test/main.robo", text).analysis
}

/// Analyses `text` with `$0` marking the cursor; returns the analysis and the cursor.
fn at(text: &str) -> (Analysis, usize) {
    let offset = text.find("$0").expect("a $0 cursor marker");
    (analyze(&text.replacen("$0", "", 1)), offset)
}

/// Puts the cursor just after the first occurrence of `needle` in `text` (which may
/// include a marker of where in the needle: `pick blo$0ck6`).
fn cursor(text: &str, needle: &str) -> String {
    let plain = needle.replace("$0", "");
    let at = text
        .find(&plain)
        .unwrap_or_else(|| panic!("`{plain}` not in the text"));
    let inner = needle.find("$0").unwrap_or(plain.len());
    format!("{}$0{}", &text[..at + inner], &text[at + inner..])
}

fn hover_text(text: &str) -> String {
    let (a, offset) = at(text);
    a.hover(offset, None).expect("a hover").markdown
}

fn line_of(text: &str, offset: u32) -> usize {
    text[..offset as usize].matches('\n').count()
}

/// The text a definition points at, and its line (0-based).
fn definition_text(text: &str) -> (String, usize) {
    let (a, offset) = at(text);
    let span = a.definition(offset).expect("a definition");
    let file = a.file_text(span.file).unwrap();
    (file[span.range()].to_string(), line_of(file, span.start))
}

fn completion_labels(text: &str) -> Vec<String> {
    let (a, offset) = at(text);
    a.completions(offset, None)
        .into_iter()
        .map(|i| i.label)
        .collect()
}

/// Applies a rename's edits to the document's text.
fn renamed(text: &str, new_name: &str) -> Result<String, RenameError> {
    let (a, offset) = at(text);
    let mut edits = a.rename(offset, new_name)?;
    assert!(edits.iter().all(|e| e.span.file == a.doc()), "{edits:?}");
    let mut out = a.file_text(a.doc()).unwrap().to_string();
    edits.sort_by_key(|e| std::cmp::Reverse(e.span.start));
    for e in edits {
        out.replace_range(e.span.range(), &e.new_text);
    }
    Ok(out)
}

#[test]
fn hover_on_an_object_says_kind_parent_and_pose() {
    let text = hover_text(&cursor(PALETTE, "pick blo$0ck6"));
    assert!(text.contains("object block6: block (part)"), "{text}");
    assert!(text.contains("in `palette.L5`"), "{text}");
    assert!(text.contains("at [0, 0, 0] mm rot [0, 0, 0] deg"), "{text}");
    assert!(text.contains("kind: block → part"), "{text}");
}

#[test]
fn hover_on_a_skill_shows_signature_and_conditions() {
    let text = hover_text(&cursor(PALETTE, "sta$0ck block6"));
    assert!(
        text.contains("skill stack(o: part, on base: part | slot)"),
        "{text}"
    );
    assert!(text.contains("requires stackable(base)"), "{text}");
    assert!(
        text.contains("ensures on(o, base) and not holding(o)"),
        "{text}"
    );
    assert!(text.contains("from the standard library"), "{text}");
}

#[test]
fn hover_on_slots_kinds_units_parameters_and_primitives() {
    let slot = hover_text(&cursor(PALETTE, "block3: block in palette.L1$0"));
    assert!(slot.contains("slot palette.L1"), "{slot}");
    assert!(slot.contains("holds `block3` at the start"), "{slot}");
    let kind = hover_text(&cursor(PALETTE, "object block3: blo$0ck"));
    assert!(kind.contains("kind block: part"), "{kind}");
    assert!(kind.contains("9 objects"), "{kind}");
    let unit = hover_text("skill s(o: part) { linear to grasp(o) speed 5 mm/$0s }");
    assert!(unit.contains("unit `mm/s`: a linear speed"), "{unit}");
    let prim = hover_text("skill s(o: part) { retr$0act }");
    assert!(prim.contains("move back along the tool axis"), "{prim}");
    let category = hover_text(&cursor(PALETTE, "table: ben$0ch"));
    assert!(category.contains("cannot be picked or moved"), "{category}");
    let param = hover_text("skill s(o: part | tool) { approach grasp(o$0) }");
    assert!(param.contains("o: part | tool"), "{param}");
    assert!(param.contains("parameter of skill `s`"), "{param}");
}

#[test]
fn definitions_of_every_kind_of_name() {
    // A slot of a grid: the grid clause.
    let (def, _) = definition_text(&cursor(PALETTE, "in palette.L4$0"));
    assert!(def.starts_with("slots L grid 3 x 3"), "{def}");
    // A slot declared one by one.
    assert_eq!(definition_text(&cursor(PALETTE, "palette.L10$0")).0, "L10");
    // A slot an object has through its kind.
    let (def, line) = definition_text(&cursor(DIE, "die.side_a$0"));
    assert_eq!(def, "side_a");
    assert!(DIE.lines().nth(line).unwrap().contains("slot side_a"));
    // A kind, an object, a task.
    assert_eq!(
        definition_text(&cursor(PALETTE, "block3: blo$0ck")).0,
        "block"
    );
    assert_eq!(definition_text(&cursor(PALETTE, "on tab$0le")).0, "table");
    assert_eq!(definition_text(&cursor(PALETTE, "    so$0rt\n}")).0, "sort");
    // A loop variable and a skill parameter.
    let (def, line) = definition_text(&cursor(PALETTE, "move b$0 to s"));
    assert_eq!(def, "b");
    assert!(PALETTE.lines().nth(line).unwrap().contains("for b, s"));
    let skill = "skill lift(o: part) {\n    requires hand_empty\n    approach grasp(o$0)\n}\n";
    assert_eq!(definition_text(skill), ("o".to_string(), 0));
    // A grammar rule reference.
    let g = "grammar g {\n    rule a = <b$0>\n    rule b = \"go\" => execute\n}\n";
    assert_eq!(definition_text(g), ("b".to_string(), 2));
    // A stdlib skill is declared in the stdlib's file.
    let (a, offset) = at(&cursor(PALETTE, "pick$0 block6"));
    let span = a.definition(offset).expect("the stdlib's `pick`");
    assert_ne!(span.file, a.doc());
    assert_eq!(&a.file_text(span.file).unwrap()[span.range()], "pick");
    // Nothing is declared at a keyword.
    let (a, offset) = at(&cursor(PALETTE, "ta$0sk sort"));
    assert_eq!(a.definition(offset), None);
}

#[test]
fn references_find_every_use_of_the_same_thing() {
    let (a, offset) = at(&cursor(PALETTE, "kind blo$0ck"));
    // The declaration and the nine objects of the kind.
    assert_eq!(a.references(offset, true).len(), 10);
    assert_eq!(a.references(offset, false).len(), 9);
    // Slots reached through a kind are the kind's slot.
    let (a, offset) = at(&cursor(DIE, "slot side_a$0"));
    let lines: Vec<usize> = a
        .references(offset, true)
        .iter()
        .map(|s| line_of(DIE, s.start))
        .collect();
    let expect: Vec<usize> = DIE
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains("side_a"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(lines, expect);
}

#[test]
fn rename_changes_every_use_and_nothing_else() {
    let out = renamed(&cursor(PALETTE, "kind blo$0ck"), "brick").unwrap();
    assert_eq!(out.matches("brick").count(), 10, "{out}");
    assert!(!out.contains(": block in"), "{out}");
    // The objects named `block1`... keep their names: only the kind's name changed.
    assert!(out.contains("object block3: brick"), "{out}");
    assert_eq!(
        analyze(&out)
            .diagnostics()
            .iter()
            .filter(|d| d.severity == robotc_diagnostics::Severity::Error)
            .count(),
        0
    );
    // A slot through its kind, in the kind and at every `die.side_a`.
    let out = renamed(&cursor(DIE, "slot side_a$0"), "face_a").unwrap();
    assert_eq!(out.matches("face_a").count(), DIE.matches("side_a").count());
    // A loop variable, in its loop only.
    let out = renamed(&cursor(PALETTE, "move b$0 to s"), "item").unwrap();
    assert!(out.contains("for item, s in"), "{out}");
    assert!(out.contains("move item to s"), "{out}");
}

#[test]
fn rename_refuses_what_it_cannot_write() {
    let refuse = |text: &str, new: &str| renamed(text, new).unwrap_err();
    // From the stdlib, a keyword, a taken name, a slot of a grid, nothing at all.
    assert!(matches!(
        refuse(&cursor(PALETTE, "pick$0 block6"), "grab"),
        RenameError::NotInUserSource(_)
    ));
    assert!(matches!(
        refuse(&cursor(PALETTE, "kind blo$0ck"), "task"),
        RenameError::NotAnIdentifier(_)
    ));
    assert!(matches!(
        refuse(&cursor(PALETTE, "kind blo$0ck"), "two words"),
        RenameError::NotAnIdentifier(_)
    ));
    assert!(matches!(
        refuse(&cursor(PALETTE, "pick blo$0ck6"), "block7"),
        RenameError::Taken(_)
    ));
    assert!(matches!(
        refuse(&cursor(PALETTE, "in palette.L4$0"), "M4"),
        RenameError::DeclaredByGroup(_)
    ));
    assert!(matches!(
        refuse(&cursor(PALETTE, "table: ben$0ch"), "desk"),
        RenameError::NotInUserSource(_)
    ));
    assert_eq!(
        refuse(&cursor(PALETTE, "ta$0sk sort"), "x"),
        RenameError::NoName
    );
    let (a, offset) = at(&cursor(PALETTE, "pick blo$0ck6"));
    let span = a.prepare_rename(offset).unwrap();
    assert_eq!(&a.file_text(a.doc()).unwrap()[span.range()], "block6");
}

#[test]
fn completion_by_context() {
    let slots = completion_labels(&cursor(PALETTE, "move block4 to palette.$0"));
    assert!(slots.contains(&"L10".to_string()) && slots.contains(&"L1".to_string()));
    assert!(!slots.contains(&"block4".to_string()));
    let units = completion_labels("cell c { object t: bench at [0, 0, 0] m$0 }");
    let expected: Vec<String> = robotc_units::UNITS.iter().map(|u| u.name.into()).collect();
    assert_eq!(units, expected);
    let in_skill = completion_labels("skill s(o: part) {\n    $0\n}\n");
    for w in ["approach", "guarded", "o", "pick", "hand_empty", "burred"] {
        assert!(in_skill.contains(&w.to_string()), "{w}: {in_skill:?}");
    }
    let in_task = completion_labels(&cursor(PALETTE, "    move block4 to palette.L10\n$0"));
    for w in ["move", "block4", "palette.L10", "sort", "block"] {
        assert!(in_task.contains(&w.to_string()), "{w}: {in_task:?}");
    }
    assert!(!in_task.contains(&"approach".to_string()));
    let rules = completion_labels("grammar g {\n    rule a = <$0\n    rule bee = \"b\"\n}\n");
    assert!(rules.contains(&"bee".to_string()), "{rules:?}");
}

#[test]
fn document_symbols_outline_the_file() {
    let symbols = analyze(PALETTE).document_symbols();
    let top: Vec<&str> = symbols.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        top,
        vec!["palette_lab", "warmup", "sort", "main", "sort_by_goal"]
    );
    let cell: Vec<&str> = symbols[0]
        .children
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(&cell[..4], &["arm", "table", "block", "palette"]);
    let slots: Vec<&str> = symbols[0].children[3]
        .children
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(slots, vec!["L…", "L10"]);
}

#[test]
fn uses_are_loaded_like_the_cli_does() {
    let dir = std::env::temp_dir().join(format!("robotc-ide-use-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("kinds.robo"),
        "kind crate: part { size [1, 1, 1] mm\n",
    )
    .unwrap();
    let doc = "use std.english\nuse \"kinds.robo\"\nuse \"missing.robo\"\nuse std.englsh\n";
    let path = dir.join("main.robo");
    let loaded = editor::analyze(Some(&path), &path.display().to_string(), doc);
    let a = loaded.analysis;
    assert!(a
        .program()
        .grammars
        .iter()
        .any(|g| g.name.name == "english"));
    let by_line: Vec<(usize, &str)> = a
        .diagnostics()
        .iter()
        .map(|d| (line_of(doc, d.span.start), d.code))
        .collect();
    // The broken `kinds.robo` is reported at the `use` that loads it, with its place.
    let diags = a.diagnostics();
    let in_kinds = diags
        .iter()
        .find(|d| line_of(doc, d.span.start) == 1)
        .expect("kinds.robo's error");
    assert!(
        in_kinds.message.contains("kinds.robo:1:"),
        "{}",
        in_kinds.message
    );
    let (related, _) = in_kinds.related[0];
    assert!(loaded
        .disk
        .iter()
        .any(|(id, p)| *id == related.file && p.ends_with("kinds.robo")));
    assert!(by_line.contains(&(2, "E0208")), "{by_line:?}");
    assert!(by_line.iter().any(|(l, _)| *l == 3), "{by_line:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_prefix_of_every_example_answers_without_panicking() {
    for (name, text) in [("palette", PALETTE), ("die", DIE)] {
        let mut cut = 0;
        while cut < text.len() {
            while !text.is_char_boundary(cut) {
                cut += 1;
            }
            let prefix = &text[..cut];
            let a = analyze(prefix);
            for offset in (0..=prefix.len()).step_by(41) {
                let _ = a.hover(offset, None);
                let _ = a.definition(offset);
                let _ = a.references(offset, true);
                let _ = a.completions(offset, None);
                let _ = a.rename(offset, "renamed");
            }
            let _ = a.document_symbols();
            assert!(
                a.diagnostics().iter().all(|d| d.span.start <= d.span.end),
                "{name} cut at {cut}"
            );
            cut += 53;
        }
    }
}

const BRANCHES: &str = include_str!("branches/irb140.robo");

/// Hover on a statement of a task with branches on the cell's inputs shows the symbolic
/// state after it on each path that runs it, each path named as `check` names it.
#[test]
fn hover_in_and_after_a_branch_shows_the_state_on_each_path() {
    // Inside the `else` arm: the one path that runs it.
    let arm = hover_text(&cursor(BRANCHES, "move blo$0ck1 to bin.A"));
    assert!(arm.contains("object block1: block (part)"), "{arm}");
    assert!(
        arm.contains(
            "**After this statement**, on the one path that runs it\n\nwhen part_good is false at line 27:\n"
        ),
        "{arm}"
    );
    assert!(arm.contains("- `block1: at bin.A`"), "{arm}");
    // A statement that is no name (`reset reject_lamp`) still has its paths: the loop's
    // exits left one world each side of the first `if`, and part_good is read again at
    // line 36, whatever it read at line 27.
    let reset = hover_text(&cursor(BRANCHES, "re$0set reject_lamp"));
    assert!(
        reset.starts_with("**After this statement**, on each of the 2 paths that run it"),
        "{reset}"
    );
    assert!(
        reset.contains("on every one of them:\n- `holding: nothing`\n\n"),
        "{reset}"
    );
    assert!(
        reset.contains("when part_good is true at line 27, when part_good is false at line 36:\n- `block1: at tray.A`"),
        "{reset}"
    );
    assert!(
        reset.contains("when part_good is false at line 27, when part_good is false at line 36:\n- `block1: at bin.A`"),
        "{reset}"
    );
    // After an `if` whose arms leave different worlds: both worlds, what they share once.
    let after = BRANCHES.replace(
        "    while not tray_full max 3 {",
        "    pulse next_part 200 ms\n    while not tray_full max 3 {",
    );
    let pulse = hover_text(&cursor(&after, "pu$0lse next_part 200 ms\n    while"));
    assert!(
        pulse.starts_with("**After this statement**, on each of the 2 paths that run it"),
        "{pulse}"
    );
    assert!(
        pulse.contains("when part_good is true at line 27:\n- `block1: at tray.A`"),
        "{pulse}"
    );
    assert!(
        pulse.contains("when part_good is false at line 27:\n- `block1: at bin.A`"),
        "{pulse}"
    );
    assert!(
        pulse.contains("on every one of them:\n- `holding: nothing`"),
        "{pulse}"
    );
    // After arms that leave one world, one state.
    let merged = after.replace(
        "        move block1 to bin.A\n",
        "        move block1 to tray.A\n",
    );
    let pulse = hover_text(&cursor(&merged, "pu$0lse next_part 200 ms\n    while"));
    assert!(
        pulse.starts_with("**After this statement**, the same on every path\n\n- `holding: nothing`\n- `block1: at tray.A`"),
        "{pulse}"
    );
    // In a loop whose iterations change nothing: one state, each iteration's path.
    let one_world = BRANCHES.replace(
        "        move block1 to bin.A\n",
        "        move block1 to tray.A\n",
    );
    let body = hover_text(&cursor(&one_world, "pu$0lse next_part"));
    assert!(
        body.starts_with("**After this statement**, the same on each of the 3 paths that run it\n\n- `holding: nothing`\n- `block1: at tray.A`\n\nthe paths:\n"),
        "{body}"
    );
    assert!(
        body.contains("\n- when tray_full is false at line 33 (before iteration 1), when tray_full is false at line 33 (before iteration 2)\n"),
        "{body}"
    );
    // A task without branches keeps its hover as it was.
    let plain = hover_text(&cursor(PALETTE, "pick blo$0ck6"));
    assert!(!plain.contains("After this statement"), "{plain}");
}

#[test]
fn a_bound_name_is_defined_where_it_is_bound() {
    let text = format!(
        "{PALETTE}\ntask bound {{\n    pick any block as p\n    place p at palette.L10\n    let q = any block\n    pick q\n}}\n"
    );
    let (def, line) = definition_text(&cursor(&text, "place p$0 at palette.L10"));
    assert_eq!(def, "p");
    assert!(text.lines().nth(line).unwrap().contains("as p"));
    let (def, line) = definition_text(&cursor(&text, "pick q$0"));
    assert_eq!(def, "q");
    assert!(text.lines().nth(line).unwrap().contains("let q"));
}

#[test]
fn hover_on_a_screw_says_its_thread_pitch() {
    let screw = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/screw_nut/main.robo"
    ))
    .unwrap();
    let object = hover_text(&cursor(&screw, "pick scr$0ew1"));
    assert!(object.contains("· thread pitch 1.25 mm"), "{object}");
    let kind = hover_text(&cursor(&screw, "object screw1: screw$0_m8"));
    assert!(kind.contains("· thread pitch 1.25 mm"), "{kind}");
}

#[test]
fn a_cell_signal_is_a_name_like_any_other() {
    let conveyor = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/conveyor/main.robo"
    ))
    .unwrap();
    // Renamed at its declaration: the declaration, the arrival's `when` and the wait.
    let out = renamed(&cursor(&conveyor, "signal part_pre$0sent"), "part_here").unwrap();
    assert!(out.contains("signal part_here: di 3"), "{out}");
    assert!(out.contains("arrives at belt.P1 when part_here"), "{out}");
    assert!(out.contains("wait for part_here timeout 10 s"), "{out}");
    assert!(!out.contains("part_present"), "{out}");
    let errors = |t: &str| {
        analyze(t)
            .diagnostics()
            .iter()
            .filter(|d| d.severity == robotc_diagnostics::Severity::Error)
            .count()
    };
    assert_eq!(errors(&out), 0, "{out}");
    // From a use: `if part_good`, `set conveyor`.
    let out = renamed(&cursor(&conveyor, "if part_go$0od"), "verdict_ok").unwrap();
    assert_eq!(
        out.matches("verdict_ok").count(),
        conveyor.matches("part_good").count()
    );
    assert_eq!(errors(&out), 0, "{out}");
    let out = renamed(&cursor(&conveyor, "set conv$0eyor"), "belt_motor").unwrap();
    assert!(out.contains("signal belt_motor: do 5") && out.contains("reset belt_motor"));
    // Taken: a signal's name is a name of the cell.
    assert!(matches!(
        renamed(&cursor(&conveyor, "if part_go$0od"), "tray_full"),
        Err(RenameError::Taken(_))
    ));
    // Definition and hover.
    let (text, _) = definition_text(&cursor(&conveyor, "if tray_fu$0ll"));
    assert_eq!(text, "tray_full");
    let hover = hover_text(&cursor(&conveyor, "wait for part_pres$0ent"));
    assert!(hover.contains("signal part_present: di 3"), "{hover}");
    assert!(hover.contains("input of the cell"), "{hover}");
}
