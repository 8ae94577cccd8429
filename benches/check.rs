//! `check` throughput on a generated 100 000-line program, against lexing alone, and the
//! full (symbolic + geometric) verification of the palette sorting task.
//!
//! The program is the palette cell with a task of 100 000 `move` statements that shuffle
//! nine blocks through ten slots, so every statement is a real skill call whose conditions
//! are evaluated and whose effects change the world.

use criterion::{criterion_group, Criterion, Throughput};
use robotc_diagnostics::FileId;

const LINES: usize = 100_000;

pub fn program(lines: usize) -> String {
    // Blocks 1..9 in L1..L9, L10 free; block 1, 2, …, 9, 1, … moves in turn.
    let mut i = 0;
    shuffle(lines, "2 x 5 pitch 80 mm", 40, 9, || {
        i += 1;
        (i - 1) % 9
    })
}

/// The same kind of program in a cell of 103 objects: 99 blocks on a 10 x 10 palette,
/// each line moving a block chosen by a fixed pseudo-random sequence into the free slot.
/// Each step's world has 103 locations, so this measures how the IR's worlds scale with
/// the cell.
pub fn program_big_cell(lines: usize) -> String {
    let mut rng = robotc_geometry::rng::SplitMix64::new(1);
    shuffle(lines, "10 x 10 pitch 40 mm", 20, 99, || {
        (rng.next_u64() % 99) as usize
    })
}

/// The bench cell with `blocks` blocks (`size_mm` cubes) in slots 1..=blocks of a palette
/// `grid`, the next slot free, and a task of `lines` lines in all: each moves the block
/// `next()` picks (0-based) into the free slot, whose old slot becomes the free one.
fn shuffle(
    lines: usize,
    grid: &str,
    size_mm: u32,
    blocks: usize,
    mut next: impl FnMut() -> usize,
) -> String {
    let mut s = format!(
        "cell bench_cell {{\n robot arm: abb_irb140 at [0, 0, 0] mm {{\n  tool g: pneumatic_gripper\n }}\n\
         object table: bench at [450, 0, 0] mm {{ size [600, 800, 20] mm }}\n\
         kind block: part {{ size [{size_mm}, {size_mm}, {size_mm}] mm; mass 60 g; stackable }}\n\
         object palette: misc on table at [0, 0, 20] mm {{\n  slots L grid {grid}\n }}\n",
    );
    let mut slot_of: Vec<usize> = (1..=blocks).collect();
    for b in 1..=blocks {
        s.push_str(&format!(" object block{b}: block in palette.L{b}\n"));
    }
    s.push_str("}\n\ntask shuffle {\n");
    let header = s.lines().count() + 1;
    let mut free = blocks + 1;
    for _ in 0..lines.saturating_sub(header) {
        let b = next();
        let from = slot_of[b];
        s.push_str(&format!("    move block{} to palette.L{free}\n", b + 1));
        slot_of[b] = free;
        free = from;
    }
    s.push_str("}\n");
    s
}

fn check_text(text: &str) -> usize {
    let loaded = robotc::driver::load_str("bench.robo", text);
    let c = robotc::driver::check_symbolic(&loaded, None);
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics.first());
    c.ir.tasks[0].steps.len()
}

fn bench(c: &mut Criterion) {
    let text = program(LINES);
    let lines = text.lines().count() as u64;
    let mut g = c.benchmark_group("check_100k_lines");
    g.sample_size(10);
    g.throughput(Throughput::Elements(lines));
    g.bench_function("lex", |b| {
        b.iter(|| {
            let mut d = Vec::new();
            robotc_syntax::lexer::lex(&text, FileId(1), &mut d).len()
        })
    });
    g.bench_function("parse", |b| {
        b.iter(|| robotc_syntax::parse(&text, FileId(1)).0.items.len())
    });
    g.bench_function("check", |b| b.iter(|| check_text(&text)));
    let big = program_big_cell(LINES);
    g.bench_function("check_103_objects", |b| b.iter(|| check_text(&big)));
    g.finish();

    // Issue 3's figure: the palette sorting task fully verified (symbolic and geometric:
    // IK, linear paths at 1 mm, collisions).
    let palette = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/palette/main.robo"
    ))
    .unwrap();
    let mut g = c.benchmark_group("verify");
    g.sample_size(10);
    g.bench_function("palette_sort_full", |b| {
        b.iter(|| {
            let loaded = robotc::driver::load_str("main.robo", &palette);
            let c = robotc::driver::check(&loaded, Some("sort"));
            assert!(c.diagnostics.is_empty());
            c.ir.tasks[0].steps.len()
        })
    });
    // The same sort verified for one model of each other kinematic family (`--robot`):
    // the UR family's closed form and the LBR's S-R-S one at its arm angles.
    let loaded = robotc::driver::load_str("main.robo", &palette);
    for robot in ["ur5e", "kuka_iiwa14"] {
        g.bench_function(format!("palette_sort_full/{robot}"), |b| {
            b.iter(|| {
                let _memo = robotc_geometry::path::memo::PathMemo::open();
                let mut c = robotc::driver::check_for_robot(&loaded, Some("sort"), Some(robot));
                let run =
                    robotc::driver::cross_check(&mut c, &loaded.map, Some("sort"), Some(robot));
                assert!(c.diagnostics.is_empty() && run.is_some());
                c.ir.tasks[0].steps.len()
            })
        });
    }
    // `any cylinder` three times where lowering's first candidate is out of reach: one
    // rejected try, one re-lowering, then the priorities pick right at once.
    let far_first = far_first();
    g.bench_function("any_far_first_three", |b| {
        b.iter(|| {
            let loaded = robotc::driver::load_str("far_first.robo", &far_first);
            let c = robotc::driver::check(&loaded, Some("three"));
            assert!(c.diagnostics.is_empty());
            c.ir.tasks[0].steps.len()
        })
    });
    g.finish();
}

/// The palette example's cell with a task of `moves` `move` statements, each moving a block
/// into the free slot (each `move` is a pick and a place: two joint moves, four linear moves,
/// grasp and release), every one verified geometrically and simulated. The block of each
/// move is drawn from a fixed pseudo-random sequence (never the block the move before
/// placed), so the arrangements almost never come back and every step is verified: in the
/// cyclic order of [`palette_moves_cyclic`] they come back every 90 moves, bit for bit, and
/// the memo of verified steps answers all the others.
pub fn palette_moves(moves: usize) -> String {
    let mut rng = robotc_geometry::rng::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let mut last = 0;
    palette_shuffle(moves, move |_| loop {
        let b = (rng.next_u64() % 9) as usize + 1;
        if b != last {
            last = b;
            return b;
        }
    })
}

/// The palette example's cell with `moves` moves cycling the nine blocks (1, 2, …, 9, 1, …)
/// through the ten slots: the preview's workload.
pub fn palette_moves_cyclic(moves: usize) -> String {
    palette_shuffle(moves, |i| i % 9 + 1)
}

/// The palette example's cell with a task of `moves` moves, move `i` taking block
/// `pick(i)` into the free slot.
fn palette_shuffle(moves: usize, mut pick: impl FnMut(usize) -> usize) -> String {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/palette/main.robo"
    ))
    .unwrap();
    let cell = &src[src.find("cell palette_lab").unwrap()..src.find("// Warm-up").unwrap()];
    // Where each block is (the example's scrambled start), L10 free.
    let mut slot_of = [0, 2, 3, 1, 4, 6, 5, 8, 9, 7];
    let mut free = 10;
    let mut s = format!("{cell}task shuffle {{\n");
    for i in 0..moves {
        let b = pick(i);
        s.push_str(&format!("    move block{b} to palette.L{free}\n"));
        std::mem::swap(&mut slot_of[b], &mut free);
    }
    s.push_str("}\n");
    s
}

/// `palette_moves(moves)` in a cell of `extra` more objects: benches (100 mm cubes at a
/// 200 mm pitch, 80 to a row, from 3 m in front of the robot on, none overlapping and none
/// within reach), the large cell of issue 25's bounds (5 000 objects, 200 statements).
pub fn palette_moves_big_cell(moves: usize, extra: usize) -> String {
    let text = palette_moves(moves);
    let end = text.find("task shuffle").unwrap();
    let close = text[..end].rfind('}').unwrap();
    let mut s = text[..close].to_string();
    for k in 0..extra {
        let (x, y) = (3000 + (k % 80) * 200, (k / 80) as i64 * 200 - 6000);
        s.push_str(&format!(
            "    object crate{k}: bench at [{x}, {y}, 0] mm {{ size [100, 100, 100] mm }}\n"
        ));
    }
    s.push_str(&text[close..]);
    s
}

#[path = "../tests/shuffle/any_moves.rs"]
mod any_workload;

/// The `any` workload on a 32 × 32 palette (tests/shuffle/any_moves.rs).
pub fn any_moves(statements: usize) -> String {
    any_workload::any_moves(statements, 32, 14)
}

/// `robotc check FILE` as a user runs it (the release binary of this build: load, symbolic
/// and geometric verification, code generation, the simulated cycle time).
fn robotc_check(path: &std::path::Path) {
    robotc(&["check".as_ref(), path.as_os_str()]);
}

/// The release binary of this build with `args`, which must succeed.
fn robotc(args: &[&std::ffi::OsStr]) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_robotc"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `robotc check` end to end on the generated programs: 1 000 `move`s, 1 000 `any`
/// statements (10 of each when run by `cargo test --benches`, which passes no `--bench`).
fn end_to_end(c: &mut Criterion) {
    let n = if std::env::args().any(|a| a == "--bench") {
        1000
    } else {
        10
    };
    let dir = std::env::temp_dir().join(format!("robotc-bench-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let moves = dir.join("moves.robo");
    std::fs::write(&moves, palette_moves(n)).unwrap();
    let any = dir.join("any.robo");
    std::fs::write(&any, any_moves(n)).unwrap();
    // 5 000 objects and 200 statements (2 and 50 under `cargo test --benches`).
    let (objects, statements) = if n == 1000 { (5000, 200) } else { (50, 2) };
    let big = dir.join("big.robo");
    std::fs::write(&big, palette_moves_big_cell(statements, objects - 11)).unwrap();
    let mut g = c.benchmark_group("robotc_check");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function(format!("palette_{n}_moves"), |b| {
        b.iter(|| robotc_check(&moves))
    });
    g.bench_function(format!("any_{n}_statements"), |b| {
        b.iter(|| robotc_check(&any))
    });
    g.throughput(Throughput::Elements(statements as u64));
    g.bench_function(format!("cell_{objects}_objects_{statements}_moves"), |b| {
        b.iter(|| robotc_check(&big))
    });
    g.finish();
    // `robotc preview` of 10 000 `move`s (10 under `cargo test --benches`): the page
    // written, within issue 25's 100 MB (its peak memory: docs/performance.md, measured
    // with `/usr/bin/time`; its load in Chromium: tests/browser/time_preview.mjs).
    let m = if n == 1000 { 10_000 } else { 10 };
    let long = dir.join("preview.robo");
    std::fs::write(&long, palette_moves_cyclic(m)).unwrap();
    let page = dir.join("preview.html");
    let mut g = c.benchmark_group("robotc_preview");
    g.sample_size(10);
    g.throughput(Throughput::Elements(m as u64));
    g.bench_function(format!("palette_{m}_moves"), |b| {
        b.iter(|| robotc_preview(&long, &page))
    });
    g.finish();
    // (No page when a filter left the preview bench out.)
    if let Ok(meta) = std::fs::metadata(&page) {
        let size = meta.len();
        assert!(size > 0 && size <= 100_000_000, "the page has {size} bytes");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `robotc preview FILE -o PAGE` as a user runs it (verification, the replay, the page).
fn robotc_preview(path: &std::path::Path, page: &std::path::Path) {
    robotc(&[
        "preview".as_ref(),
        path.as_os_str(),
        "-o".as_ref(),
        page.as_os_str(),
    ]);
}

fn far_first() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/any/far_first.robo"
    ))
    .unwrap()
}

/// `ROBOTC_CHECK_PROFILE=lex|parse|check|big` runs that stage (`big`: the 103-object cell) once on the same program and
/// exits, for instruction counts (`valgrind --tool=callgrind`); `none` builds the program
/// only, to subtract (`none_big` the big cell's). `palette` and `any` check (symbolic and geometric) the palette sort
/// and `tests/any/far_first.robo`'s task `three` once.
fn profile(stage: &str) {
    let text = program(LINES);
    let n = match stage {
        "none" => text.len(),
        "lex" => {
            let mut d = Vec::new();
            robotc_syntax::lexer::lex(&text, FileId(1), &mut d).len()
        }
        "parse" => robotc_syntax::parse(&text, FileId(1)).0.items.len(),
        "check" => check_text(&text),
        "big" => check_text(&program_big_cell(LINES)),
        "none_big" => program_big_cell(LINES).len(),
        "palette" => {
            let palette = std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/examples/palette/main.robo"
            ))
            .unwrap();
            let loaded = robotc::driver::load_str("main.robo", &palette);
            let c = robotc::driver::check(&loaded, Some("sort"));
            assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics.first());
            c.ir.tasks[0].steps.len()
        }
        "any" => {
            let loaded = robotc::driver::load_str("far_first.robo", &far_first());
            let c = robotc::driver::check(&loaded, Some("three"));
            assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics.first());
            c.ir.tasks[0].steps.len()
        }
        // `moves_n` / `any_n`: the generated end-to-end programs of `ROBOTC_CHECK_N` (1 000)
        // statements, checked symbolically and geometrically once (no simulation).
        // `big_cell`: the 5 000-object cell with 200 `move`s, checked once (no simulation).
        "big_cell" => {
            let loaded = robotc::driver::load_str("big.robo", &palette_moves_big_cell(200, 4989));
            let c = robotc::driver::check(&loaded, None);
            assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics.first());
            c.ir.tasks[0].steps.len()
        }
        "moves_n" | "any_n" => {
            let n = std::env::var("ROBOTC_CHECK_N")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(1000);
            let text = if stage == "moves_n" {
                palette_moves(n)
            } else {
                any_moves(n)
            };
            let loaded = robotc::driver::load_str("gen.robo", &text);
            let c = robotc::driver::check(&loaded, None);
            assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics.first());
            c.ir.tasks[0].steps.len()
        }
        other => panic!(
            "unknown stage `{other}` (lex, parse, check, big, palette, any, moves_n, any_n or none)"
        ),
    };
    println!("{stage}: {n}");
}

criterion_group!(benches, bench, end_to_end);

fn main() {
    if let Ok(stage) = std::env::var("ROBOTC_CHECK_PROFILE") {
        profile(&stage);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
