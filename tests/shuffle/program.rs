//! The palette shuffle used by the incremental-verification tests and the language-server
//! benchmark: an IRB 140 with a pneumatic gripper, nine blocks in a 2 × 5 grid with L10
//! free, a far shelf out of reach, and a task of moves, each moving block 1, 2, …, 9, 1, …
//! into the free slot (whose old slot becomes the free one). Every move verifies.
//! Included with `#[path]`; each includer uses one of the two orders.
#![allow(dead_code)]

/// The program with `moves` moves; `edit(k, line, free, slot_of)` gives the text of move
/// `k` (its line, the free slot and each block's slot before it).
pub fn program(moves: usize, edit: impl Fn(usize, String, usize, &[usize]) -> String) -> String {
    shuffled(moves, |k| k % 9, edit)
}

/// As [`program`], with the block of each move drawn from a fixed pseudo-random sequence
/// (never the block the move before placed): the arrangement of the blocks and the robot's
/// pose between moves almost never come back, so the steps of a long task are different
/// steps (in [`program`] they come back every 90 moves, bit for bit, and the memo of
/// verified steps verifies only the first 90).
pub fn random_program(
    moves: usize,
    edit: impl Fn(usize, String, usize, &[usize]) -> String,
) -> String {
    let mut rng = robotc_geometry::rng::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let mut last = usize::MAX;
    shuffled(
        moves,
        move |_| loop {
            let b = (rng.next_u64() % 9) as usize;
            if b != last {
                last = b;
                return b;
            }
        },
        edit,
    )
}

/// The shuffle whose move `k` moves block `pick(k) + 1`.
fn shuffled(
    moves: usize,
    mut pick: impl FnMut(usize) -> usize,
    edit: impl Fn(usize, String, usize, &[usize]) -> String,
) -> String {
    let mut s = String::from(
        "cell bench_cell {\n robot arm: abb_irb140 at [0, 0, 0] mm {\n  tool g: pneumatic_gripper\n }\n\
         object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }\n\
         kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }\n\
         object palette: misc on table at [0, 0, 20] mm {\n  size [480, 600, 10] mm\n  slots L grid 2 x 5 pitch 80 mm at [0, 0, 10] mm\n }\n\
         object far: misc at [2500, 0, 0] mm { size [300, 300, 20] mm\n slot S1 at [0, 0, 20] mm }\n",
    );
    for b in 1..=9 {
        s.push_str(&format!(" object block{b}: block in palette.L{b}\n"));
    }
    s.push_str("}\n\ntask shuffle {\n");
    let mut slot_of: Vec<usize> = (1..=9).collect();
    let mut free = 10;
    for k in 0..moves {
        let b = pick(k);
        let line = format!("    move block{} to palette.L{free}", b + 1);
        s.push_str(&edit(k, line, free, &slot_of));
        s.push('\n');
        (slot_of[b], free) = (free, slot_of[b]);
    }
    s.push_str("}\n");
    s
}
