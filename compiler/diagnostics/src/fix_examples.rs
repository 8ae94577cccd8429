//! Examples of each diagnostic for docs/diagnostics.md: a wrong program and its fix.
//! The explanation itself is the registry's; this file holds only what the page adds.
//! A code without an example here gets none on the page.

use crate::registry::*;

/// Each code's example, in Markdown, in code order.
pub static EXAMPLES: &[(Code, &str)] = &[
    (
        INVALID_UTF8,
        r#"Wrong (from `tests/corpus/lex_invalid_utf8.robo`):

```robo
// Greifer f\xfcr Bl\xf6cke   <- saved as Latin-1: byte 0xFC is not UTF-8
```

Fix: Re-save the file as UTF-8 (`iconv -f latin1 -t utf-8`)."#,
    ),
    (
        UNKNOWN_CHARACTER,
        r#"Wrong (from `tests/corpus/lex_bad_character.robo`):

```robo
task tidy {
    pick block1 \
    place block1 at palette.L9
}
```

Fix: Lines need no continuation character: remove the `\`. Comments start with `//`, not `#`."#,
    ),
    (
        UNTERMINATED_STRING,
        r#"Wrong (from `tests/corpus/lex_unterminated_string.robo`):

```robo
object tray: misc on table at [300, 0, 20] mm {
    label "Output tray
}
```

Fix: Close the string on the same line: `label "Output tray"`."#,
    ),
    (
        UNTERMINATED_COMMENT,
        r#"Wrong (from `tests/corpus/lex_unterminated_comment.robo`):

```robo
task tidy {
    move block1 to palette.L9
    /* disabled until the new fixture arrives
    move block2 to palette.L8
}
```

Fix: End the comment with `*/`, or comment single lines with `//`."#,
    ),
    (
        INVALID_NUMBER,
        r#"Wrong (from `tests/corpus/lex_huge_number.robo`):

```robo
kind block: part {
    mass 1e999 g
}
```

Fix: Write the value you mean: `mass 60 g`."#,
    ),
    (
        TOO_DEEP,
        r#"Wrong (from `tests/corpus/lex_deep_nesting.robo`):

```robo
object marker: misc on table at [[[[[[ ... 70 levels ... ]]]]]] mm
```

Fix: Positions are flat vectors: `at [0, 0, 0] mm`. Look for a generator that opens brackets without closing them."#,
    ),
    (
        UNKNOWN_ESCAPE,
        r#"Wrong (from `tests/corpus/lex_unknown_escape.robo`):

```robo
    object box1: box in counter.P1 { label "C:\parts\box1" }
```

Fix: Write `\\` for a backslash: `"C:\\parts\\box1"`."#,
    ),
    (
        UNEXPECTED_TOKEN,
        r#"Wrong (from `tests/corpus/syntax_several_errors.robo`):

```robo
task tidy {
    move block1 to palette.L9 ,
    place block2 at palette.L8 }
    pick = block3
}
```

Fix: One statement per line, no separators, no `=`: `move block1 to palette.L9`. Every error in the file is reported; fix them top to bottom."#,
    ),
    (
        UNEXPECTED_EOF,
        r#"Wrong (from `tests/corpus/syntax_missing_brace_eof.robo`):

```robo
task tidy {
    move block1 to palette.L9
    move block2 to palette.L8

```

Fix: Add the missing `}` at the end of the task."#,
    ),
    (
        UNKNOWN_NAME,
        r#"Wrong (from `tests/corpus/name_object_typo.robo`):

```robo
task tidy {
    move blokc1 to palette.L9
}
```

Fix: Use the declared name: `move block1 to palette.L9` (the help line suggests it)."#,
    ),
    (
        DUPLICATE,
        r#"Wrong (from `tests/corpus/dup_object.robo`):

```robo
object block2: block in palette.L2
object block2: block in palette.L3
```

Fix: Give each object its own name: `object block3: block in palette.L3`."#,
    ),
    (
        UNKNOWN_KIND,
        r#"Wrong (from `tests/corpus/name_kind_typo.robo`):

```robo
object block1: blcok in palette.L1
```

Fix: Use a declared kind or a category: `object block1: block in palette.L1`."#,
    ),
    (
        UNKNOWN_ROBOT,
        r#"Wrong (from `tests/corpus/name_robot_model.robo`):

```robo
robot arm: abb_irb120 at [0, 0, 0] mm
```

Fix: Use a shipped model (`robotc robots` lists them), e.g. `abb_irb140`."#,
    ),
    (
        UNKNOWN_TOOL,
        r#"Wrong (from `tests/corpus/name_tool_model.robo`):

```robo
tool gripper: robotiq_hand_f { tcp [0, 0, 150] mm }
```

Fix: Use a shipped tool such as `robotiq_hand_e`, or `custom` with your own `tcp` and `mass`."#,
    ),
    (
        UNKNOWN_SLOT,
        r#"Wrong (from `tests/corpus/name_slot_typo.robo`):

```robo
move block1 to palette.l9
```

Fix: Slot names are case-sensitive: `palette.L9`. A `3 x 3` grid named `L` has the slots L1 to L9."#,
    ),
    (
        FRAME_CYCLE,
        r#"Wrong (from `tests/corpus/frame_cycle.robo`):

```robo
object riser: misc on plate at [0, 0, 10] mm
object plate: misc on riser at [0, 0, 10] mm
```

Fix: Place one of them on something fixed: `object plate: misc on table at [0, 0, 20] mm`."#,
    ),
    (
        UNKNOWN_FILE,
        r#"Wrong (from `tests/corpus/name_use_std_module.robo`):

```robo
use std.englsh
```

Fix: Write `use std.english`; a file is used with `use "path/relative/to/this/file.robo"`."#,
    ),
    (
        UNKNOWN_PREDICATE,
        r#"Wrong (from `tests/corpus/name_unknown_condition.robo`):

```robo
skill drop(o: part, at loc: slot) {
    requires gripping(o)
    ...
}
```

Fix: Use the built-in `holding(o)`, or declare your own condition with `fact gripping(part)`."#,
    ),
    (
        UNKNOWN_SKILL,
        r#"Wrong (from `tests/corpus/name_skill_typo.robo`):

```robo
task tidy {
    pikc block1
}
```

Fix: Call an existing skill: `pick block1`. Motion primitives (`open`, `linear`, …) belong inside a `skill`, not in a task."#,
    ),
    (
        UNKNOWN_PROPERTY,
        r#"Wrong (from `tests/corpus/name_unknown_property.robo`):

```robo
kind block: part {
    weight 60 g
}
```

Fix: Use the property the compiler knows: `mass 60 g`."#,
    ),
    (
        CELL_COUNT,
        r#"Wrong (from `tests/corpus/cell_two_cells.robo`):

```robo
cell lab { ... }
cell lab2 { ... }
task tidy { ... }
```

Fix: Merge the cells into one, or split the program. A task also needs a cell: a file with only tasks reports E0213 too."#,
    ),
    (
        RESERVED_NAME,
        r#"Wrong (from `tests/corpus/name_reserved_skill.robo`):

```robo
skill rotate(o: part) {
    ...
}
```

Fix: Choose a name that is not a primitive or category: `skill turn_over(o: part)`."#,
    ),
    (
        WRONG_DIMENSION,
        r#"Wrong (from `tests/corpus/unit_rotation_in_mm.robo`):

```robo
object palette: misc on table at [0, 0, 20] mm rot [0, 0, 90] mm
```

Fix: Rotations are angles: `rot [0, 0, 90] deg`."#,
    ),
    (
        UNKNOWN_UNIT,
        r#"Wrong (from `tests/corpus/name_unit_unknown.robo`):

```robo
kind block: part {
    mass 60 gr
}
```

Fix: Use a known unit: `mass 60 g`."#,
    ),
    (
        MISSING_UNIT,
        r#"Wrong (from `tests/corpus/unit_missing_size.robo`):

```robo
kind block: part {
    size [40, 40, 40]
}
```

Fix: Add the unit: `size [40, 40, 40] mm`."#,
    ),
    (
        WRONG_SHAPE,
        r#"Wrong (from `tests/corpus/unit_size_two_components.robo`):

```robo
kind block: part {
    size [40, 40] mm
}
```

Fix: Give all three components: `size [40, 40, 40] mm`."#,
    ),
    (
        WRONG_ARG_KIND,
        r#"Wrong (from `tests/corpus/call_slot_for_part.robo`):

```robo
task tidy {
    pick palette.L1
}
```

Fix: Pick the part that is in the slot: `pick block1`."#,
    ),
    (
        WRONG_ARITY,
        r#"Wrong (from `tests/corpus/call_wrong_arity.robo`):

```robo
task tidy {
    pick block1
    place block1
}
```

Fix: Give every argument the skill declares: `place block1 at palette.L9`."#,
    ),
    (
        OUT_OF_RANGE,
        r#"Wrong (from `tests/corpus/unit_negative_mass.robo`):

```robo
kind block: part {
    mass -60 g
}
```

Fix: Masses, sizes and grid pitches are positive: `mass 60 g`."#,
    ),
    (
        WRONG_PREPOSITION,
        r#"Wrong (from `tests/corpus/call_wrong_preposition.robo`):

```robo
task tidy {
    pick block3
    stack block3 in block2
}
```

Fix: Use the word the skill declares: `stack block3 on block2`."#,
    ),
    (
        MISSING_SIZE,
        r#"Wrong (from `tests/corpus/sema_part_without_size.robo`):

```robo
    kind widget: part { mass 60 g }
    object w1: widget on table at [0, 0, 300] mm
```

Fix: give the kind its size, and the object will be checked by it (here it would hover
280 mm above the table, E0720): `kind widget: part { size [40, 40, 20] mm; mass 60 g }` and
`object w1: widget on table at [0, 0, 20] mm`."#,
    ),
    (
        CATEGORY_FORBIDS,
        r#"Wrong (from `tests/corpus/cat_pick_bench.robo`):

```robo
object table: bench at [500, 0, 0] mm
...
task tidy {
    pick table
}
```

Fix: Only parts and tools can be picked or moved, and nothing is stacked on a machine. Pick the part on the table instead."#,
    ),
    (
        NOT_STACKABLE,
        r#"Wrong (from `tests/corpus/cat_stack_not_stackable.robo`):

```robo
kind cylinder: part { size [30, 30, 60] mm }
object roll1: cylinder in palette.L5
...
    pick block1
    stack block1 on roll1
```

Fix: Mark the kind `stackable` if it really is, or stack into a slot or onto a stackable object."#,
    ),
    (
        ONTO_ITSELF,
        r#"Wrong (from `tests/corpus/stack_on_itself.robo`):

```robo
    pick block1
    stack block1 on block1
```

Fix: Stack it onto another block, or place it into a free slot: `stack block1 on block4`."#,
    ),
    (
        GRASP_OUTSIDE_STROKE,
        r#"Wrong (from `tests/corpus/tool_grasp_wider_than_stroke.robo`):

```robo
    robot arm: ur5e at [0, 0, 0] mm {
        tool hand: robotiq_hand_e
    }
    ...
    kind crate: part { size [70, 70, 60] mm; mass 300 g }
    object crate1: crate in counter.P1
...
    move crate1 to counter.P2
```

Fix: Grasp the object across a narrower side (a grasp with another `rot`), or use a gripper with a longer stroke."#,
    ),
    (
        GRIP_TOO_WEAK,
        r#"Wrong (from `tests/corpus/tool_grip_too_weak.robo`):

```robo
        tool gripper: pneumatic_gripper { friction 0.1 }
    ...
    kind bar: part { size [30, 30, 60] mm; mass 4 kg }
```

Fix: A stronger gripper, jaw pads of higher friction (`friction` in the tool), or a lighter part."#,
    ),
    (
        NO_SPINDLE,
        r#"Wrong (from `tests/corpus/tool_rotate_without_spindle.robo`):

```robo
        tool hand: robotiq_hand_e
    ...
    pick screw1
    screw screw1 into nut1
```

Fix: Use a screwdriver or nutrunner tool, or declare `spindle` in a custom tool that has one."#,
    ),
    (
        NO_FORCE_SENSING,
        r#"Wrong (from `tests/corpus/tool_guarded_move_without_force_sensing.robo`):

```robo
    robot arm: abb_irb140 at [0, 0, 0] mm {
    ...
    pick block1
    handover block1 to operator
```

Fix: Use a robot that senses forces (`--robot ur5e`), or a skill without force-guarded moves."#,
    ),
    (
        REQUIRES_FAILED,
        r#"Wrong (from `tests/corpus/verify_late_requires.robo`):

```robo
task tidy {
    pick block3
    stack block3 on block2
    pick block1
    place block1 at palette.L9
    pick block2        // block3 is still on block2
}
```

Fix: Change the order of the statements, or first move away what blocks the condition (the notes name the statement that made it false)."#,
    ),
    (
        LOOP_MISMATCH,
        r#"Wrong (from `tests/corpus/loop_length_mismatch.robo`):

```robo
for b, s in block1..block3, palette.L8..palette.L9 {
    move b to s
}
```

Fix: Make the lists equally long: `palette.L7..palette.L9`."#,
    ),
    (
        NO_CANDIDATE,
        r#"Wrong (from `tests/corpus/any_no_candidate.robo`):

```robo
task tidy {
    pick block1
    pick any block     // the gripper is full
}
```

Fix: Make one candidate satisfy the skill's conditions first (here: place block1), or name the object."#,
    ),
    (
        RECURSION,
        r#"Wrong (from `tests/corpus/recursion_task.robo`):

```robo
task tidy {
    move block1 to palette.L9
    tidy
}
```

Fix: Repeat with a `for` loop over a list or range instead of calling the task from itself."#,
    ),
    (
        BAD_RANGE,
        r#"Wrong (from `tests/corpus/range_decreasing.robo`):

```robo
for b, s in block3..block1, palette.L7..palette.L9 { ... }
```

Fix: Write the smaller number first: `block1..block3`, and use one stem on both ends."#,
    ),
    (
        ENSURES_INVALID,
        r#"Wrong (from `tests/corpus/ensures_derived.robo`):

```robo
skill unstack(o: part) {
    requires hand_empty
    ensures holding(o) and clear(o)
    pick o
}
```

Fix: Ensure only facts: `ensures holding(o)`; `clear`, `free`, `hand_empty` and `stackable` follow from them. An `ensures` cannot use `or`."#,
    ),
    (
        REACTION,
        r#"Wrong (from `tests/corpus/reaction_moves_to_target.robo`):

```robo
skill careful_pick(o: part) {
    requires hand_empty
    ensures holding(o)
    approach grasp(o)
    linear to grasp(o)
    close
    attach o
    retract
    on failure open
    on failure linear to above(grasp(o), 100 mm)
}
```

Fix: React with motions relative to where the robot stopped: `on failure open` then `on failure retract 100 mm`. `on error …` is the same error: the word after `on` must be `failure` (`tests/corpus/reaction_not_failure.robo`)."#,
    ),
    (
        UNKNOWN_RULE,
        r#"Wrong (from `tests/corpus/grammar_unknown_rule.robo`):

```robo
grammar shop {
    rule command = <fetch> | <stpo>
    rule stop = "stop" => stop
}
```

Fix: Refer to a defined rule: `<stop>`."#,
    ),
    (
        UNKNOWN_MODALITY,
        r#"Wrong (from `tests/corpus/grammar_unknown_modality.robo`):

```robo
grammar shop {
    rule fetch = "fetch" o:click => pick(o)
}
```

Fix: Use `o:select` (a click), `o:point` or `g:gesture`."#,
    ),
    (
        GRAMMAR_ACTION,
        r#"Wrong (from `tests/corpus/grammar_unbound_variable.robo`):

```robo
grammar shop {
    rule fetch = "fetch" o:select => pick(b)
}
```

Fix: Use the variable the rule binds: `=> pick(o)`; call skills that exist, with all their arguments."#,
    ),
    (
        LEFT_RECURSION,
        r#"Wrong (from `tests/corpus/grammar_left_recursion.robo`):

```robo
grammar shop {
    rule command = <things>
    rule things = [ "and" ] <things> o:select => pick(o)
}
```

Fix: Put a word or an input before the recursive reference (`rule things = o:select [ "and" <things> ] => pick(o)`), or write the repetition as separate commands."#,
    ),
    (
        OUT_OF_REACH,
        r#"Wrong (from `tests/corpus/geo_out_of_reach.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 700, 10] mm
    }
    object block1: block in palette.L1
}

task tidy {
    move block1 to palette.L10
}
```

Fix: Move the object (or the robot) closer: the help line says by how much."#,
    ),
    (
        JOINT_LIMIT,
        r#"Wrong (from `tests/corpus/geo_joint_limit.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 260, 10] mm
    }
    kind cup: part { size [40, 40, 40] mm; mass 60 g; grasp under { at [0, 0, 0] mm; rot [0, 0, 0] deg } }
    // On a thin stand: the grasp from below is what the test is about.
    object stand: misc at [270, 0, 0] mm { size [20, 20, 180] mm }
    object cup1: cup on stand
}

task t {
    pick cup1
}
```

Fix: Give the kind a grasp the wrist can take (from above), or turn the object."#,
    ),
    (
        NO_IK_SOLUTION,
        r#"Wrong (from `tests/corpus/geo_no_ik_solution.robo`):

```robo
cell lab {
    robot lbr: kuka_iiwa14 at [0, 0, 0] mm {
        tool driver: iiwa_screwdriver
    }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object shelf_top: misc at [0, 0, 860] mm { size [100, 100, 20] mm; fixed }
    object cap: block on shelf_top at [0, 0, 20] mm
}
task t {
    pick cap
}
```

Fix: Move the target toward the middle of the workspace, or lower it; the numeric solver proves nothing, so a small change often helps."#,
    ),
    (
        PATH_BLOCKED,
        r#"Wrong (from `tests/corpus/geo_path_config_change.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 260, 10] mm
    }
    object block1: block in palette.L1
    object far_block: block at [-300, -250, 0] mm
}

skill sweep(a: part, b: part) {
    requires hand_empty
    approach grasp(a)
    linear to grasp(b)
}

task t {
    sweep block1 far_block
}
```

Fix: Replace the straight-line move by a joint move, or split it with a waypoint on the same side of the robot."#,
    ),
    (
        COLLISION,
        r#"Wrong (from `tests/corpus/geo_collision.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 260, 10] mm
    }
    object post: misc on table at [0, 130, 20] mm { size [300, 40, 400] mm }
    object block1: block in palette.L1
}

task tidy {
    move block1 to palette.L10
}
```

Fix: Move the obstacle out of the path, or choose a place that does not need to pass it."#,
    ),
    (
        PAYLOAD,
        r#"Wrong (from `tests/corpus/geo_payload.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 260, 10] mm
    }
    kind casting: part { size [40, 40, 40] mm; mass 5.5 kg }
    object c1: casting in palette.L1
}

task tidy {
    move c1 to palette.L10
}
```

Fix: Use a lighter tool, a robot with a larger payload, or handle the part differently."#,
    ),
    (
        NO_PLACEMENT,
        r#"Wrong (from `tests/corpus/geo_region_unreachable.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
        slot L10 at [0, 260, 10] mm
    }
    object block1: block in palette.L1
    region goal on table at [0, 0, 1500] mm { size [100, 100, 0] mm; rotation z free }
}

task tidy {
    move block1 to goal
}
```

Fix: Move the region closer to the robot or enlarge it."#,
    ),
    (
        NO_ROBOT,
        r#"Wrong (from `tests/corpus/geo_no_robot.robo`):

```robo
cell lab {
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object palette: misc on table at [0, 0, 20] mm { size [300, 300, 10] mm; slots L grid 1 x 2 pitch 80 mm at [0, 0, 10] mm }
    object block1: block in palette.L1
}

task tidy {
    move block1 to palette.L2
}
```

Fix: Declare the robot in the cell: `robot arm: abb_irb140 at [0, 0, 0] mm { tool gripper: pneumatic_gripper }`."#,
    ),
    (
        NO_EXECUTABLE_CANDIDATE,
        r#"Wrong (from `tests/corpus/geo_any_no_candidate.robo`):

```robo
cell region_lab {
    robot arm: ur5e at [0, 0, 200] mm {
        tool hand: robotiq_hand_e
    }
    object far: bench at [1300, 0, 0] mm {
        size [200, 400, 250] mm
        slots P grid 1 x 2 pitch 150 mm at [0, 0, 250] mm
    }
    object shelf: bench at [0, 450, 0] mm {
        size [600, 200, 250] mm
        slots S grid 1 x 4 pitch 150 mm at [0, 0, 250] mm
    }
    object roof: misc on shelf at [0, 0, 420] mm { size [600, 200, 20] mm; fixed }
    object table: bench at [450, 0, 0] mm {
        size [400, 500, 200] mm
    }
    kind cylinder: part {
        shape cylinder
        size [60, 60, 110] mm
        mass 150 g
        grasp top { at [0, 0, 110] mm; rot [180, 0, 0] deg; approach 150 mm }
    }
    object can1: cylinder in far.P1
    object can2: cylinder in shelf.S2
    object can3: cylinder in far.P2
    region goal on table at [0, 0, 200] mm {
        size [200, 200, 0] mm
        rotation z free
    }
}

task tidy {
    move any cylinder to goal
}
```

Fix: Move a cylinder within reach, or the roof out of the way; when every candidate fails the same way (a goal region out of reach for all), that failure is reported once under its own code instead.

The codes E0801–E0808 come from `robotc kin` and `robotc robots`, which print them as `error[CODE]: message` on stderr (exit 2 for usage errors, 1 when a pose has no solution, 0 for the E0808 warning)."#,
    ),
    (
        HOVERING,
        r#"Wrong (from `tests/corpus/phys_hovering.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object block1: block on table at [0, 0, 30] mm
}
```

Fix: Put its bottom face on the top face: `on table at [0, 0, 20] mm`, or `on table` alone (centred on the top face)."#,
    ),
    (
        SUNK,
        r#"Wrong (from `tests/corpus/phys_sunk.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object block1: block on table at [100, 0, 0] mm
}
```

Fix: `on table at [100, 0, 20] mm`: z is measured from the table's bottom face, its frame's origin."#,
    ),
    (
        UNSUPPORTED,
        r#"Wrong (from `tests/corpus/phys_unsupported.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object block1: block on table at [0, 0, 34.142] mm rot [45, 0, 0] deg
}
```

Fix: Stand it upright on a face (`rot [0, 0, 45] deg` turns it about the vertical instead), or declare it `fixed` if a holder keeps it tilted."#,
    ),
    (
        OVER_EDGE,
        r#"Wrong (from `tests/corpus/phys_over_edge.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object block1: block on table at [0, 400, 20] mm
}
```

Fix: Move it inwards so its centre of mass is over the table: `at [0, 350, 20] mm`."#,
    ),
    (
        UNSTABLE_STACK,
        r#"Wrong (from `tests/corpus/phys_unstable_stack.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g; stackable }
    object block1: block on table at [0, 0, 20] mm
    object block2: block on block1 at [15, 0, 0] mm
    object block3: block on block2 at [15, 0, 0] mm
}
```

Fix: Stack the blocks straighter (`on block1` alone centres a block on the one below)."#,
    ),
    (
        OVERLAP,
        r#"Wrong (from `tests/corpus/phys_two_in_one_slot.robo`):

```robo
cell lab {
    robot arm: abb_irb140 at [0, 0, 0] mm {
        tool gripper: pneumatic_gripper
    }
    object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }
    kind block: part { size [40, 40, 40] mm; mass 60 g }
    object palette: misc on table at [0, -60, 20] mm {
        size [300, 300, 10] mm
        slots L grid 3 x 3 pitch 80 mm at [0, 0, 10] mm
    }
    object block1: block in palette.L1
    object block2: block in palette.L1
}
```

Fix: Give each object its own slot (`block2: block in palette.L2`); see also `tests/corpus/phys_wall_through_block.robo` and `phys_overlap_after_step.robo`."#,
    ),
    (
        REGION_FOOTPRINT,
        r#"Wrong (from `tests/corpus/phys_region_too_small.robo`):

```robo
cell region_lab {
    robot arm: ur5e at [0, 0, 200] mm {
        tool hand: robotiq_hand_e
    }
    object shelf: bench at [0, 450, 0] mm {
        size [600, 200, 250] mm
        slots S grid 1 x 4 pitch 150 mm at [0, 0, 250] mm
    }
    object table: bench at [450, 0, 0] mm { size [400, 500, 200] mm }
    kind can: part {
        shape cylinder
        size [60, 60, 110] mm
        mass 150 g
        grasp top { at [0, 0, 110] mm; rot [180, 0, 0] deg; approach 150 mm }
    }
    object can1: can in shelf.S1
    region spot on table at [0, 0, 200] mm {
        size [40, 40, 0] mm
        rotation z free
    }
}

task to_spot {
    move can1 to spot
}
```

Fix: Make the region at least as large as the can's footprint: `size [60, 60, 0] mm` holds it at its centre only, `[200, 200, 0] mm` in many places."#,
    ),
    (
        FASTENED,
        r#"Wrong (from `tests/corpus/sema_pick_fastened.robo`):

```robo
cell die_cell {
    robot arm: ur5e at [0, 0, 200] mm {
        tool hand: robotiq_hand_e
    }
    object bench1: bench at [380, 0, 0] mm { size [500, 700, 100] mm }
    kind die_block: part {
        size [200, 200, 150] mm
        mass 4 kg
        slot side_a at [100, 0, 75] mm rot [0, 90, 0] deg
    }
    kind bolt: part {
        shape cylinder
        size [10, 10, 40] mm
        mass 25 g
    }
    object die: die_block on bench1
    object bolt_a: bolt in die.side_a
    initially fastened(bolt_a, die)
}

task take_bolt {
    pick bolt_a
}
```

Fix: `unscrew bolt_a` first: it undoes the fastening and leaves the bolt in the gripper."#,
    ),
    (
        FIXED_OBJECT,
        r#"Wrong (from `tests/corpus/verify_pick_fixed.robo`):

```robo
    object locator: jig on bench1 at [0, 100, 100] mm { fixed }
    object spare: jig on bench1 at [0, -100, 100] mm
}

task tidy {
    pick locator
}
```

Fix: pick the loose part (`pick spare`, or `pick any jig`, which passes over the fixed one), or remove `fixed` if the locator only rests on the bench."#,
    ),
    (
        RESTS_ELSEWHERE,
        r#"Wrong (from `tests/corpus/phys_rests_on_another_part.robo`):

```robo
    object tray: tray_kind on table at [0, 200, 20] mm
    object b: block on table at [0, 200, 30] mm
```

Fix: `object b: block on tray` (centred on its top face), or `on tray at [x, y, 10] mm` in
the tray's frame: then `pick tray` is refused until `b` is moved, since the tray is not
clear."#,
    ),
    (
        MESH_UNREADABLE,
        r#"Wrong (from `tests/corpus/geo_mesh_missing.robo`):

```robo
        mesh "meshes/fixture.stl" unit mm
```

There is no `tests/corpus/meshes/fixture.stl`: the path is relative to the folder of the
file that declares the object.

Fix: Name the file where it lies (`mesh "meshes/open_box.stl" unit mm`), or copy the export next to the cell."#,
    ),
    (
        MESH_FORMAT,
        r#"Wrong (from `tests/corpus/geo_mesh_format.robo`):

```robo
        mesh "meshes/fixture.step" unit mm
```

Fix: Export the part from CAD as STL or OBJ (`mesh "meshes/fixture.stl" unit mm`)."#,
    ),
    (
        MESH_MALFORMED,
        r#"Wrong (from `tests/corpus/geo_mesh_malformed.robo`):

```robo
        mesh "meshes/broken.stl" unit mm
```

The file ends in the middle of a facet: its second vertex has two coordinates.

Fix: Export the mesh again, completely."#,
    ),
    (
        MESH_EMPTY,
        r#"Wrong (from `tests/corpus/geo_mesh_empty.robo`):

```robo
        mesh "meshes/points.obj" unit mm
```

The OBJ holds three vertices and a point element, no face.

Fix: Export the part's surface (its faces) as OBJ or STL."#,
    ),
    (
        MESH_TOO_LARGE,
        r#"Wrong (from `tests/corpus/geo_mesh_huge.robo`):

```robo
        mesh "meshes/huge.stl" unit mm
```

The binary STL's header counts 2 000 000 triangles; it is refused before they are read.

Fix: Decimate the mesh below 1 000 000 triangles (a collision solid needs far fewer), or export it coarser."#,
    ),
    (
        MESH_DEGENERATE,
        r#"Wrong (from `tests/corpus/geo_mesh_flat.robo`):

```robo
        mesh "meshes/sheet.obj" unit mm
```

The sheet is 300 × 300 mm and 0 mm thick.

Fix: Model the plate with its thickness in CAD, or declare it as a box: `size [300, 300, 5] mm`."#,
    ),
    (
        MESH_NOT_CLOSED,
        r#"Wrong (from `tests/corpus/geo_mesh_open_exact.robo`):

```robo
        mesh "meshes/open_box.stl" unit mm
        collision exact
```

The box mesh lacks one face, so it has no inside.

Fix: Close the mesh (export it as a solid), or let it collide as its convex hull: `collision hull`."#,
    ),
    (
        MESH_PACKAGE,
        r#"Wrong (from `tests/corpus/geo_mesh_package.robo`):

```robo
    robot arm: urdf "meshes/package_arm.urdf" at [0, 0, 200] mm {
```

The URDF names `package://wrist_meshes/meshes/wrist_3.stl`, and no folder searched holds a
package `wrist_meshes`.

Fix: Pass the folder that holds the package: `robotc check --package-path ~/ws/src cell.robo`."#,
    ),
    (
        MESH_CLAUSE,
        r#"Wrong (from `tests/corpus/geo_mesh_clause.robo`):

```robo
        size [300, 40, 200] mm
        collision exact
```

Fix: `collision` goes with a mesh: `mesh "fixture.stl" unit mm` and `collision exact`, or remove it."#,
    ),
    (
        MESH_OPEN,
        r#"Wrong (from `tests/corpus/geo_mesh_open_hull.robo`):

```robo
        mesh "meshes/open_box.stl" unit mm
```

The box mesh lacks one face; its hull is the whole box.

Fix: Export the part again as a closed solid; if the hull is what you mean, the warning can stay."#,
    ),
    (
        LAYOUT_OVERLAP,
        r#"Wrong (from `tests/corpus/geo_robot_inside_table.robo`, the README's tour before it was fixed):

```robo
    robot arm: abb_irb140 at [0, 0, 0] mm {
    ...
    object table: bench at [450, 0, 0] mm { size [600, 800, 20] mm }
```

The table reaches from x = 150 mm to 750 mm, and the IRB 140's base is wider than that.

Fix: Move the robot or the object so that they do not overlap (`object table: bench at [550, 0, 0] mm { size [500, 800, 20] mm }`)."#,
    ),
    (
        ROBOT_UNSUPPORTED,
        r#"Wrong (from `tests/corpus/geo_robot_in_mid_air.robo`):

```robo
    robot arm: ur5e at [0, 0, 200] mm {
```

The base is 200 mm above the floor, and the cell declares nothing under it.

Fix: Declare what the robot stands on (`object pedestal: bench at [0, 0, 0] mm { size [200, 200, 200] mm }`), or put it on the floor."#,
    ),
    (
        NO_PATH_PLANNED,
        r#"Wrong (from `tests/corpus/geo_no_path_planned.robo`):

```robo
    planning budget 5
    ...
    object wall: misc on table at [0, 0, 20] mm { size [500, 40, 520] mm }
    object side_wall: misc at [0, -450, 0] mm { size [40, 300, 1200] mm }
```

Every direct joint move from above the pick to above the place hits a wall, and five
samples are too few to find the way over the one on the table.

Fix: Leave the budget at its default (3000 samples), which finds the path over the wall, or
give a larger one (`planning budget 6000`); or move the walls."#,
    ),
    (
        KIN_UNKNOWN_ROBOT,
        r#"Wrong:

```sh
robotc kin fk --robot ur5 --joints 0,0,0,0,0,0
```

Fix: Use a name from `robotc robots` (the help line names the closest)."#,
    ),
    (
        KIN_BAD_NUMBER,
        r#"Wrong:

```sh
robotc kin fk --robot ur5e --joints 0,x,0,0,0,0
```

Fix: Write plain decimal numbers, degrees for joints."#,
    ),
    (
        KIN_WRONG_COUNT,
        r#"Wrong:

```sh
robotc kin fk --robot kuka_iiwa14 --joints 0,0,0,0,0,0
```

Fix: Give one value per joint, or seven pose values."#,
    ),
    (
        KIN_BAD_QUATERNION,
        r#"Wrong:

```sh
robotc kin ik --robot ur5e --pose 400,0,400,2,0,0,0
```

Fix: Normalise the quaternion; the order is w, x, y, z."#,
    ),
    (
        KIN_UNREACHABLE,
        r#"Wrong:

```sh
robotc kin ik --robot abb_irb140 --pose 5000,0,0,1,0,0,0
```

Fix: Choose a pose inside the workspace."#,
    ),
    (
        KIN_NO_SOLUTION,
        r#"Wrong:

```sh
robotc kin ik --robot kuka_iiwa14 --pose 0,0,1300,0,1,0,0
```

Fix: Give `--seed` near the configuration you expect."#,
    ),
    (
        KIN_BAD_MODEL,
        r#"Wrong:

```sh
robotc kin fk --robot /no/such/robot.urdf --joints 0
```

Fix: Check the path and the URDF's syntax."#,
    ),
    (
        KIN_OUTSIDE_LIMITS,
        r#"Wrong:

```sh
robotc kin fk --robot abb_irb140 --joints 0,0,0,0,130,0
```

Fix: Stay within the limits `robotc robots` and docs/robots.md list."#,
    ),
    (
        CAPABILITY,
        r#"Wrong: the handover example built for an ABB IRB 140 without the Force Control option:

```sh
robotc build examples/handover/main.robo --robot abb_irb140
```

Fix: build for a robot whose controller can release on force (`--robot ur5e`), or hand over with a skill that does not wait for a pull."#,
    ),
    (
        TARGET_MISMATCH,
        r#"Wrong:

```sh
robotc build examples/palette/main.robo --target urscript
```

Fix: `robotc build examples/palette/main.robo` (RAPID for its IRB 140), or `robotc build examples/palette/main.robo --robot ur5e` for URScript."#,
    ),
    (
        UNKNOWN_SIGNAL_ROLE,
        r#"Wrong (from `tests/corpus/io_unknown_role.robo`):

```robo
tool gripper: pneumatic_gripper {
    signal valve: do 1
}
```

Fix: name the signal by what it does: `signal grip: do 1` for one valve that closes the jaws when on."#,
    ),
    (
        SIGNAL_DIRECTION,
        r#"Wrong (from `tests/corpus/io_wrong_direction.robo`):

```robo
signal open_sensor: do 2
```

Fix: `signal open_sensor: di 2`."#,
    ),
    (
        GRIPPER_WIRING,
        r#"Wrong (from `tests/corpus/io_close_without_open.robo`):

```robo
signal close: do 1
```

Fix: `signal grip: do 1` (on closes, off opens), or declare both coils: `signal close: do 1` and `signal open: do 2`."#,
    ),
    (
        SIGNAL_NOT_ADDRESSABLE,
        r#"Wrong (from `tests/corpus/io_not_addressable.robo`): a Robotiq Hand-E, whose model signals are URCap script functions, on an ABB IRB 140:

```robo
robot arm: abb_irb140 at [0, 0, 0] mm {
    tool hand: robotiq_hand_e
}
```

Fix: wire the gripper to the controller's I/O in the cell (`signal grip: do 1`), or use a UR robot."#,
    ),
    (
        SCREWING_NOT_COMPLIANT,
        r#"Wrong (from `tests/build.rs`): unscrewing with a nutrunner on an ABB IRB 140, whose standard controller cannot hold the arm compliant along the tool axis:

```robo
robot arm: abb_irb140 at [0, 0, 0] mm {
    tool driver: custom {
        spindle
        …
    }
}
…
task main {
    unscrew bolt1
}
```

Fix: screw on a UR or an LBR iiwa cell (`robot arm: ur5e`, or `--robot ur5e`), whose program runs the spindle under `force_mode` or an impedance mode."#,
    ),
    (
        THREAD_PITCH,
        r#"Wrong (from `tests/corpus/unit_thread_pitch_in_cm.robo`): an M8 screw's pitch in the wrong unit, 12.5 mm per turn:

```robo
kind screw_m8: part {
    shape cylinder
    size [8, 8, 30] mm
    pitch 1.25 cm
}
```

Fix: `pitch 1.25 mm` (M8 coarse; M6 is 1 mm, M10 1.5 mm), or no `pitch` for a screw turned without a feed."#,
    ),
    (
        SPEECH_UNKNOWN_WORD,
        r#"Wrong (from `tests/speech/unknown_word.robo`, exported with `ROBOTC_SPEECH_LTS=none` or
without espeak-ng):

```robo
grammar shop {
    rule command = "frobnicate" [ "the" ] o:select => pick(o)
}
```

Fix: Install espeak-ng (`apt-get install espeak-ng`: its letter-to-sound step gives the word
a pronunciation), use a word the recogniser knows (`"pick"`), or give a dictionary that has
it (`--dict FILE`)."#,
    ),
    (
        SPEECH_NO_DICTIONARY,
        r#"Wrong: `robotc grammar export main.robo --format jsgf --dict /nonexistent/cmudict.dict`

Fix: `apt-get install pocketsphinx-en-us`, or point `--dict` at a CMUdict-format file."#,
    ),
    (
        SPEECH_BAD_REFERENCE,
        r#"Fix: Report it with the program; nothing is written."#,
    ),
    (
        SPEECH_LEFT_RECURSIVE,
        r#"Wrong (from `tests/speech/left_recursive.robo`):

```robo
rule more = o:select <more> => pick(o) | o:select "done" => pick(o)
```

Fix: Put a spoken word before the recursive reference (`o:select "and" <more>`)."#,
    ),
    (
        SPEECH_EMPTY,
        r#"Wrong (from `tests/speech/gesture_only.robo`):

```robo
grammar signs {
    rule command = "stop":gesture => stop
}
```

Fix: Give the root an alternative with spoken words (`| "stop" => stop`)."#,
    ),
    (
        AUDIO_MALFORMED,
        r#"Wrong: `robotc repl main.robo --audio notes.txt`

Fix: Give a RIFF WAVE file (16 kHz, mono, 16-bit PCM)."#,
    ),
    (
        AUDIO_FORMAT,
        r#"Wrong: a 44.1 kHz stereo recording.

Fix: `sox IN.wav -r 16000 -c 1 -b 16 OUT.wav`."#,
    ),
    (
        SPEECH_NOT_BUILT,
        r#"Fix: `apt-get install libpocketsphinx-dev pocketsphinx-en-us && cargo build --features speech`."#,
    ),
    (
        SPEECH_RECOGNISER,
        r#"Wrong: `ROBOTC_SPEECH_MODEL=/nonexistent robotc repl main.robo --audio a.wav`

Fix: Install `pocketsphinx-en-us`, or point `$ROBOTC_SPEECH_MODEL` at a directory with `en-us/` and `en-us-phone.lm.bin`."#,
    ),
    (
        AUDIO_EVENT,
        r#"Wrong: `{"t": 0, "modality": "audio"}`

Fix: `{"t": 0, "modality": "audio", "path": "command.wav"}`, or a chunk of live audio `{"t": 0, "modality": "audio", "pcm": "AAABAP7/"}`"#,
    ),
    (
        SERVE_BAD_REQUEST,
        r#"Wrong:

```sh
curl -X POST --data 'say move' http://127.0.0.1:8137/api/event
```

Fix: Send an event object of docs/repl.md: `--data '{"modality": "speech", "text": "move"}'`."#,
    ),
    (
        SERVE_FORBIDDEN,
        r#"Wrong:

```sh
curl -H 'Origin: http://example.com' http://127.0.0.1:8137/api/state
```

Fix: Open the page at the URL `robotc serve` printed; command-line clients send no `Origin`."#,
    ),
    (
        SERVE_NOT_FOUND,
        r#"Wrong:

```sh
curl http://127.0.0.1:8137/../../etc/passwd
```

Fix: Use `/`, `/api/scene`, `/api/state`, `/api/event`, `/api/approve` or `/api/reject`."#,
    ),
    (
        SERVE_METHOD,
        r#"Wrong:

```sh
curl http://127.0.0.1:8137/api/event
```

Fix: `curl -X POST -H 'Content-Type: application/json' --data '{"modality": "command", "line": "queue"}' http://127.0.0.1:8137/api/event`."#,
    ),
    (SERVE_TOO_LARGE, r#"Fix: Send one event per request."#),
    (
        SERVE_NOT_APPROVED,
        r#"Fix: Press **approve** (`POST /api/approve`), then **execute**.

## Speech (E1001–E1010, W1021–W1023; E1116, E1117)

These come from `robotc grammar export` and from audio input of `robotc repl`
(docs/speech.md). tests/speech.rs produces each of them (E1008 in tests/speech_cli.rs,
in a build without the `speech` feature); E1116 and E1117, of live audio, come from
tests/speech_stream.rs."#,
    ),
    (
        AUDIO_CHUNK,
        r#"Wrong: `{"t": 0.0, "modality": "audio", "pcm": "AAAB"}` (three bytes: not whole 16-bit samples)

Fix: `{"t": 0.0, "modality": "audio", "pcm": "AAABAP7/"}` (the samples 0, 1, -2), e.g. `base64 -w0` of 20 ms of `sox IN.wav -t raw -r 16000 -c 1 -b 16 -e signed -L -`"#,
    ),
    (
        AUDIO_STREAM,
        r#"Wrong: `robotc repl main.robo --audio-stream /tmp/mic.pcm` when `/tmp/mic.pcm` does not exist

Fix: Make the FIFO first and write raw audio to it: `mkfifo /tmp/mic.pcm; arecord -f S16_LE -r 16000 -c 1 -t raw > /tmp/mic.pcm &`"#,
    ),
    (
        POSE_UNREACHABLE,
        r#"Wrong (from `tests/corpus/pose_out_of_reach.robo`):

```robo
robot arm: abb_irb140 at [0, 0, 0] mm {
    pose over_bin: at [1200, 0, 400] mm rot [180, 0, 0] deg   // 1.2 m out
}
```

Fix: Put the pose where the arm reaches (`at [500, 0, 400] mm`), or the bin and its via point nearer the robot."#,
    ),
    (
        POSE_JOINTS,
        r#"Wrong (from `tests/corpus/pose_joints_out_of_limits.robo`):

```robo
robot arm: abb_irb140 at [0, 0, 0] mm {
    pose home: joints [0, -20, 30, 0, 130, 0] deg   // axis 5 reaches ±120°
}
```

Fix: Give every joint an angle within its limits (`joints [0, -20, 30, 0, 90, 0] deg`), one per joint of the robot."#,
    ),
    (
        SIGNAL_WRONG_WAY,
        r#"Wrong (from `tests/corpus/io_cell_signal_wrong_way.robo`):

```robo
signal part_present: di 3
task main {
    set part_present   // an input: the sensor says, the program cannot set it
}
```

Fix: Wait for the input (`wait for part_present timeout 5 s`), or declare the signal as it is wired (`do N` for an output)."#,
    ),
    (
        SIGNAL_CLASH,
        r#"Wrong (from `tests/corpus/io_cell_signal_clash.robo`):

```robo
tool gripper: pneumatic_gripper { signal grip: do 1 }
signal conveyor: do 1   // the gripper's valve
```

Fix: Declare the conveyor on the output it is wired to (`signal conveyor: do 5`)."#,
    ),
    (
        LOOP_UNBOUNDED,
        r#"Wrong (from `tests/corpus/branch_while_unbounded.robo`):

```robo
task main {
    while not tray_full {   // how many parts at most?
        pulse next_part 200 ms
    }
}
```

Fix: Give the loop the most iterations the cell can need: `while not tray_full max 20 { … }`."#,
    ),
    (
        ELSE_WITHOUT_IF,
        r#"Wrong (from `tests/corpus/branch_else_without_if.robo`):

```robo
task main {
    set conveyor
    else {              // no `if` before it
        reset conveyor
    }
}
```

Fix: Put the `else` right after an `if` block: `if part_present { … } else { … }`."#,
    ),
    (
        TOO_MANY_PATHS,
        r#"Wrong (from `tests/corpus/branch_too_many_paths.robo`):

```robo
task main {
    while not tray_full max 10 {
        if part_good { move block1 to tray.B } else { move block1 to tray.A }
    }   // each iteration doubles the paths
}
```

Fix: Lower the bound, or make the arms end alike (the block in one place)."#,
    ),
    (
        PATHS_DISAGREE,
        r#"Wrong (from `tests/corpus/branch_paths_disagree.robo`):

```robo
task main {
    if part_good { go home } else { go ready }   // two elbow angles of the iiwa
    move block1 to bin.B   // its first move seeded from each
}
```

Fix: End both arms at the same pose (`go home` in each arm, or after the `if`)."#,
    ),
    (
        BINDING_NO_CANDIDATE,
        r#"Wrong (from `tests/corpus/binding_no_candidate.robo`):

```robo
task main {
    pick any can as p
    label p             // `label` requires marked(p): no can is marked
    place p at tray.A
}
```

Fix: Make the later statements hold for one of the candidates (`initially marked(can3)` in the cell), or change them."#,
    ),
    (
        BINDING_OUT_OF_SCOPE,
        r#"Wrong (from `tests/corpus/binding_out_of_scope.robo`):

```robo
task main {
    if part_good {
        pick any can as p
        place p at tray.A
    }
    pick p              // p ended with the arm
}
```

Fix: Use the name inside the block that chose it, or choose again where it is needed (`pick any can as q`)."#,
    ),
    (
        BINDING_REBOUND,
        r#"Wrong (from `tests/corpus/binding_rebound.robo`):

```robo
pick any can as p
place p at tray.A
pick any can as p   // p still names the first can
```

Fix: Give the second choice a name of its own: `pick any can as p2`."#,
    ),
    (
        BINDING_SHADOWS,
        r#"Wrong (from `tests/corpus/binding_shadows.robo`):

```robo
let can3 = any can  // can3 is an object of the cell
```

Fix: Choose a name the cell does not use: `let c = any can`."#,
    ),
    (
        LET_NOT_ANY,
        r#"Wrong (from `tests/corpus/binding_let_not_any.robo`):

```robo
let p = can2
move p to tray.A
```

Fix: Write the object's name where it is used (`move can2 to tray.A`), or let the compiler choose: `let p = any can`."#,
    ),
    (
        ARRIVAL_KIND,
        r#"Wrong (from `tests/corpus/arrival_not_part.robo`):

```robo
kind pallet: misc {
    size [120, 80, 15] mm
    arrives at belt.P1 when part_present   // a fixture does not arrive
}
```

Fix: Declare what arrives as a part: `kind pallet: part { … arrives at belt.P1 when part_present }` (and without `fixed`)."#,
    ),
    (
        ARRIVAL_PLACE_MOVES,
        r#"Wrong (from `tests/corpus/arrival_place_moves.robo`):

```robo
object crate1: box on table at [0, -200, 20] mm   // box: part
kind widget: part {
    size [40, 40, 40] mm
    arrives at crate1.inside when part_present
}
```

Fix: Let the parts arrive in a slot of the belt, a fixture: `arrives at belt.P1 when part_present`."#,
    ),
    (
        ARRIVAL_OCCUPIED,
        r#"Wrong (from `tests/corpus/arrival_slot_taken.robo`):

```robo
repeat 2 {
    set conveyor
    wait for part_present timeout 10 s   // nothing took the first part away
    reset conveyor
}
```

Fix: Take each part away before the next comes: `pick any widget as p` and `place p at tray.A1` after `reset conveyor`."#,
    ),
    (
        ARRIVALS_TOO_MANY,
        r#"Wrong (from `tests/corpus/arrival_too_many.robo`):

```robo
repeat 50 {
    repeat 30 {
        wait for part_present   // 1500 parts
    }
}
```

Fix: Bound the loops by what the cell can hold: `repeat 6 { … }`, `while not tray_full max 20 { … }`."#,
    ),
    (
        ARRIVAL_SIGNAL_SHARED,
        r#"Wrong (from `tests/corpus/arrival_signal_shared.robo`):

```robo
kind widget: part { size [40, 40, 40] mm; arrives at belt.P1 when part_present }
kind gadget: part { size [30, 30, 30] mm; arrives at belt.P1 when part_present }
```

Fix: Give each kind its own sensor: `signal gadget_present: di 4` and `arrives at belt.P1 when gadget_present`."#,
    ),
    (
        ACHIEVE_CONTRADICTION,
        r#"Wrong (from `tests/corpus/achieve_contradiction.robo`):

```robo
achieve at(block1, palette.L1) and at(block2, palette.L1)
```

Fix: Give each block its own slot: `achieve at(block1, palette.L1) and at(block2, palette.L2)`."#,
    ),
    (
        ACHIEVE_UNMOVABLE,
        r#"Wrong (from `tests/corpus/achieve_unmovable.robo`):

```robo
achieve at(block1, palette.L1) and at(jig, palette.L5)   // jig: misc, bolted down
```

Fix: Drop the jig's condition, or declare it a `part` if the gripper really can carry it."#,
    ),
    (
        ACHIEVE_NO_BUFFER,
        r#"Wrong (from `tests/corpus/achieve_no_buffer.robo`):

```robo
achieve at(block1, palette.L1) and at(block2, palette.L2) using move buffer palette.L10   // L10 is taken
```

Fix: Name a free buffer: `buffer palette.L9`."#,
    ),
    (
        ACHIEVE_GEOMETRY,
        r#"Wrong (from `tests/corpus/achieve_geometry.robo`):

```robo
achieve at(block1, palette.L1) and at(block2, palette.L2) using move buffer palette.L10   // L10 out of reach, block2 7 kg
```

Fix: Name a buffer within reach (`buffer palette.L3`), and a robot that carries block2 (or a lighter block2)."#,
    ),
    (
        ACHIEVE_TOO_LONG,
        r#"Wrong (from `tests/corpus/achieve_too_long.robo`):

```robo
achieve at(block1, palette.L1) and at(block2, palette.L2) using move within 2 steps
```

Fix: A swap takes three moves: `within 3 steps`."#,
    ),
    (
        ACHIEVE_BUDGET,
        r#"Wrong (from `tests/corpus/achieve_budget.robo`):

```robo
achieve on(block1, block2) and on(block2, block3) and on(block3, block4) budget 2 states
```

Fix: Drop the budget (the default is 300 000 states) or raise it: `budget 1000 states`."#,
    ),
    (
        ACHIEVE_MALFORMED,
        r#"Wrong (from `tests/corpus/achieve_malformed.robo`):

```robo
achieve at(block1, palette.L1) or at(block1, palette.L3)
```

Fix: Choose one arrangement: `achieve at(block1, palette.L1)`."#,
    ),
    (
        ACHIEVE_UNREACHABLE,
        r#"Wrong (from `tests/corpus/achieve_unreachable.robo`):

```robo
achieve at(block1, palette.L3) and handed(block2)   // handover is not a moving skill
```

Fix: Allow the skill that ensures it: `using move, pick, handover`."#,
    ),
    (
        UNKNOWN_GOAL,
        r#"Wrong (from `tests/corpus/achieve_unknown_goal.robo`):

```robo
goal sorted = for b, s in [block1, block2], [palette.L1, palette.L2] { at(b, s) }

task sort {
    achieve sortd
}
```

Fix: Name the declared goal: `achieve sorted`."#,
    ),
    (
        UNUSED_PARAMETER,
        r#"Wrong (from `tests/corpus/warn_unused_parameter.robo`):

```robo
skill fetch(o: part, at loc: slot) {
    pick o
}
```

Fix: Use the parameter (`place o at loc`) or remove it."#,
    ),
    (
        SINGLETON_VARIABLE,
        r#"Wrong (from `tests/corpus/grammar_singleton_variable.robo`):

```robo
grammar shop {
    rule fetch = "fetch" o:select l:select => pick(o)
}
```

Fix: Use the variable in the action, or name it `_l` to say it is ignored on purpose."#,
    ),
    (
        UNREACHABLE_RULE,
        r#"Wrong (from `tests/corpus/grammar_unreachable_rule.robo`):

```robo
grammar shop {
    rule command = <fetch>
    rule fetch = "fetch" o:select => pick(o)
    rule drop = "drop it" l:select => holding(c), place(c, l)
}
```

Fix: Refer to the rule from `command` (`rule command = <fetch> | <drop>`), or remove it."#,
    ),
    (
        SPEECH_LEXICON_WORD,
        r#"Fix: Nothing to fix for the shipped lexicon with the English model; a dictionary with the words (`--dict`) exports them."#,
    ),
    (
        SPEECH_SCENE_WORD,
        r#"Wrong (from `tests/speech/scene_word.robo`, exported without a letter-to-sound step): `object qzxv2: block in tray.L2`

Fix: Install espeak-ng (its letter-to-sound step gives the word a pronunciation), name it
with dictionary words (`block2`), or give it a `label` of dictionary words."#,
    ),
    (
        SPEECH_WILDCARD,
        r#"Fix: Export SRGS for recognisers that take `GARBAGE`, or replace `*` with the words meant."#,
    ),
    (
        PREVIEW_NO_SHAPE,
        r#"Wrong:

```robo
object fixture: misc at [400, 0, 0] mm
```

Fix: Give it (or its kind) a size: `object fixture: misc at [400, 0, 0] mm { size [100, 100, 50] mm }`."#,
    ),
    (
        PREVIEW_UNVERIFIED,
        r#"Wrong (`robotc preview`, exit status 1):

```robo
task main {
    pick block1   // block2 is on it
}
```

Fix: Fix the errors listed with it (here: move block2 away first); then the preview shows the plan."#,
    ),
];
