//! The `any` workload of the `any`-choice test and the check benchmark: `statements`
//! statements `move any block to palette.L<k>`, each to a fresh slot of a `grid` × `grid`
//! palette (`pitch` mm), where lowering's first candidate, `block0`, stands out of reach: every
//! statement rejects it (or the priorities pass it over) and lowers the task again with
//! `block1`. Included with `#[path]`.

pub fn any_moves(statements: usize, grid: usize, pitch: usize) -> String {
    assert!(statements < grid * grid);
    let mut s = format!(
        "cell any_cell {{
    robot arm: abb_irb140 at [0, 0, 0] mm {{
        tool gripper: pneumatic_gripper {{
            tcp [0, 0, 130] mm
        }}
    }}
    object far: bench at [1500, 0, 0] mm {{ size [200, 200, 20] mm }}
    object table: bench at [550, 0, 0] mm {{ size [500, 800, 20] mm }}
    kind block: part {{ size [20, 20, 20] mm; mass 20 g }}
    object palette: misc on table at [0, 0, 20] mm {{
        size [460, 460, 10] mm
        slots L grid {grid} x {grid} pitch {pitch} mm at [0, 0, 10] mm
    }}
    object block0: block on far at [0, 0, 20] mm
    object block1: block in palette.L1
}}

task shuffle {{
"
    );
    for i in 0..statements {
        s.push_str(&format!("    move any block to palette.L{}\n", i + 2));
    }
    s.push_str("}\n");
    s
}
