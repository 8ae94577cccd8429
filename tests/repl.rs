//! Scripted REPL sessions: input piped into `robotc repl` (or given with `--events`), the
//! replies and the `--world-out` JSON checked. Each case is one session.

use serde_json::Value;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

const PALETTE: &str = "tests/repl/palette.robo";
const DIE: &str = "examples/die_assembly/main.robo";

struct Session {
    out: String,
    err: String,
    world: Value,
    code: i32,
}

fn world_path(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("robotc-repl-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{tag}.json"))
}

fn repl(file: &str, input: &str, events: Option<&str>, tag: &str) -> Session {
    let world = world_path(tag);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_robotc"));
    cmd.arg("repl").arg(file).arg("--world-out").arg(&world);
    if let Some(e) = events {
        cmd.arg("--events").arg(e);
    }
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env("NO_COLOR", "1")
        .spawn()
        .expect("robotc runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let text = std::fs::read_to_string(&world).unwrap_or_else(|_| "null".into());
    Session {
        out: String::from_utf8_lossy(&o.stdout).into_owned(),
        err: String::from_utf8_lossy(&o.stderr).into_owned(),
        world: serde_json::from_str(&text).unwrap_or(Value::Null),
        code: o.status.code().unwrap_or(-1),
    }
}

fn run(file: &str, input: &str, tag: &str) -> Session {
    repl(file, input, None, tag)
}

fn parent(s: &Session, object: &str) -> String {
    s.world["objects"][object]["parent"]
        .as_str()
        .unwrap_or("?")
        .to_string()
}

fn queue(s: &Session) -> Vec<String> {
    s.world["queue"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

#[track_caller]
fn has(s: &Session, needle: &str) {
    assert!(
        s.out.contains(needle),
        "expected `{needle}` in the output:\n{}\n--- stderr:\n{}",
        s.out,
        s.err
    );
}

// The three orderings of "move", and the clicks given before the speech.

#[test]
fn move_then_object_then_location() {
    let s = run(
        PALETTE,
        "say \"move\"\nclick block3\nclick palette.L10\nexecute\n",
        "m1",
    );
    has(&s, "queued 1: move block3 to palette.L10");
    assert_eq!(parent(&s, "block3"), "palette.L10");
    assert_eq!(s.code, 0);
}

#[test]
fn move_then_location_then_object() {
    let s = run(
        PALETTE,
        "say \"move\"\nclick palette.L10\nclick block3\nexecute\n",
        "m2",
    );
    has(&s, "queued 1: move block3 to palette.L10");
    assert_eq!(parent(&s, "block3"), "palette.L10");
}

#[test]
fn move_it_then_object_then_location() {
    let s = run(
        PALETTE,
        "say \"move it\"\nclick block3\nclick palette.L10\nexecute\n",
        "m3",
    );
    has(&s, "queued 1: move block3 to palette.L10");
    assert_eq!(parent(&s, "block3"), "palette.L10");
}

#[test]
fn clicks_before_the_speech_in_either_order() {
    let s = run(
        PALETTE,
        "click palette.L10\nclick block3\nsay \"move\"\nclick block1\nclick palette.L3\nsay \"move it\"\n",
        "m4",
    );
    has(&s, "queued 1: move block3 to palette.L10");
    has(&s, "queued 2: move block1 to palette.L3");
    assert_eq!(queue(&s).len(), 2);
}

/// Deictic words ("this", "that") stand for clicks, which may come before, between or after
/// the words: every order of "move this to that" and its two clicks queues the one
/// command, and a click before "pick up this" is what it points at.
#[test]
fn deictic_words_take_the_clicks_in_every_order() {
    let say = "say \"move this to that\"";
    let (obj, loc) = ("click block3", "click palette.L10");
    let orders = [
        [say, obj, loc],
        [say, loc, obj],
        [obj, say, loc],
        [loc, say, obj],
        [obj, loc, say],
        [loc, obj, say],
    ];
    for (i, o) in orders.iter().enumerate() {
        let s = run(PALETTE, &format!("{}\n", o.join("\n")), &format!("d{i}"));
        has(&s, "queued 1: move block3 to palette.L10");
        assert_eq!(queue(&s), vec!["move block3 to palette.L10"], "{o:?}");
    }
    let s = run(PALETTE, "click block3\nsay \"pick up this\"\n", "d6");
    assert_eq!(queue(&s), vec!["pick block3"]);
}

/// "here" and "there" point at a place (the seed's "move this here"): they take a click on
/// a slot, before or after the words, and never stand for an object to act on.
#[test]
fn here_and_there_point_at_a_place() {
    for (i, input) in [
        "say \"move this here\"\nclick block3\nclick palette.L10\n",
        "click block3\nclick palette.L10\nsay \"move this there\"\n",
        "say \"move block three here\"\nclick palette.L10\n",
        "click palette.L10\nsay \"move block three there\"\n",
    ]
    .iter()
    .enumerate()
    {
        let s = run(PALETTE, input, &format!("h{i}"));
        assert_eq!(
            queue(&s),
            vec!["move block3 to palette.L10"],
            "{input}: {}",
            s.out
        );
    }
    let s = run(
        PALETTE,
        "say \"pick up block 3\"\nsay \"put it in there\"\nclick palette.L10\n",
        "h4",
    );
    assert_eq!(
        queue(&s),
        vec!["pick block3", "putin block3 in palette.L10"],
        "{}",
        s.out
    );
    let s = run(PALETTE, "say \"pick up here\"\nclick block3\n", "h5");
    has(&s, "not understood: \"pick up here\"");
    assert!(queue(&s).is_empty(), "{}", s.out);
}

/// Two clicks of the same kind pair with the deictic words in order: in "stack this on
/// that" the first click is the one stacked, wherever the speech comes, and the clicks in
/// the other order stack the other way round. Never a question, never the wrong way.
#[test]
fn deictic_words_of_one_kind_pair_with_the_clicks_in_order() {
    let say = "say \"stack this on that\"";
    for (first, second) in [("block3", "block4"), ("block4", "block3")] {
        let (a, b) = (format!("click {first}"), format!("click {second}"));
        for (i, o) in [
            [say, a.as_str(), b.as_str()],
            [a.as_str(), say, b.as_str()],
            [a.as_str(), b.as_str(), say],
        ]
        .iter()
        .enumerate()
        {
            let s = run(
                PALETTE,
                &format!("{}\n", o.join("\n")),
                &format!("s{first}{i}"),
            );
            assert!(!s.out.contains('?'), "{o:?}: {}", s.out);
            assert_eq!(
                queue(&s),
                vec![format!("pick {first}; stack {first} on {second}")],
                "{o:?}: {}",
                s.out
            );
        }
    }
}

/// Every input gets a reply: what a click or an unfinished utterance waits for, a gesture
/// no command uses, what the fusion window dropped; and a line that is not UTF-8 is an
/// error reply while the session goes on.
#[test]
fn every_input_gets_a_reply() {
    let s = run(PALETTE, "say \"stack\"\nclick block3\ngesture wave\n", "r1");
    has(
        &s,
        "(waiting: \"stack\" needs more: click, point or say the rest within 10 s)",
    );
    has(&s, "(waiting: block3 is held for a command for 10 s)");
    has(
        &s,
        "not understood: gesture `wave`: no command the grammar knows uses it",
    );
    let s = repl(PALETTE, "", Some("tests/repl/window.jsonl"), "r2");
    has(
        &s,
        "(expired: the click at block3, older than the fusion window of 10 s)",
    );
    has(
        &s,
        "(expired: the command being given, older than the fusion window of 10 s)",
    );
    let dir = std::env::temp_dir().join(format!("robotc-repl-bytes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_robotc"));
    let mut child = cmd
        .arg("repl")
        .arg(PALETTE)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env("NO_COLOR", "1")
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"click block3\n\xff\xfe bad\nsay \"move it\"\nclick palette.L10\n")
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(
            "error: line 2 is not UTF-8 text (an invalid byte at column 1); it was ignored"
        ) && out.contains("queued 1: move block3 to palette.L10"),
        "{out}"
    );
}

/// Two clicks of one kind for one target are a question, never a silent choice: both
/// readings are listed, a click answers, and the clicks of a later command are not part
/// of it.
#[test]
fn two_clicks_for_one_target_are_a_question() {
    let s = run(
        PALETTE,
        "click block3\nclick block4\nsay \"pick up this\"\nqueue\nclick block4\n",
        "t1",
    );
    has(
        &s,
        "? two clicks for one target: 1. `pick block3`, 2. `pick block4`? Click or point at one, or say or type its name or number",
    );
    has(&s, "queue: empty");
    assert_eq!(queue(&s), vec!["pick block4"], "{}", s.out);
    let s = run(
        PALETTE,
        "click block3\nclick block1\nsay \"move\"\nclick palette.L10\n",
        "t2",
    );
    has(
        &s,
        "? two clicks for one target: 1. `move block3 to palette.L10`, 2. `move block1 to palette.L10`?",
    );
    assert!(queue(&s).is_empty(), "{}", s.out);
}

/// A question is answered by saying a name it lists: "block four" names block4 among the
/// options, not also its top slot, which the words fit as well.
#[test]
fn a_question_is_answered_by_saying_a_listed_name() {
    let s = run(
        PALETTE,
        "say \"pick up the block\"\nsay \"block four\"\n",
        "q1",
    );
    has(&s, "? which one: 1. `pick block1`, 2. `pick block2`, 3. `pick block3`, 4. `pick block4`, 5. `pick block5`?");
    assert_eq!(queue(&s), vec!["pick block4"], "{}", s.out);
    let s = run(
        PALETTE,
        "click block3\nclick block4\nsay \"pick up this\"\nsay \"block four\"\n",
        "q2",
    );
    assert_eq!(queue(&s), vec!["pick block4"], "{}", s.out);
}

#[test]
fn timed_events_in_every_order() {
    let s = repl(PALETTE, "", Some("tests/repl/move_orders.jsonl"), "m5");
    has(&s, "queued 1: move block3 to palette.L10");
    has(&s, "queued 2: move block4 to palette.L3");
    has(&s, "queued 3: move block5 to palette.L4");
}

#[test]
fn inputs_further_apart_than_the_fusion_window_are_not_fused() {
    let s = repl(PALETTE, "", Some("tests/repl/window.jsonl"), "w1");
    assert!(!s.out.contains("queued"), "{}", s.out);
    has(&s, "queue: empty");
}

// Speech: partial results revised, N-best lists pruned by the scene.

#[test]
fn partial_speech_is_revised_by_the_final_result() {
    let s = run(
        PALETTE,
        "partial \"pick up the\"\npartial \"pick up the blue\"\nsay \"pick up the brown block\"\n",
        "p1",
    );
    has(&s, "queued 1: pick block2");
    assert_eq!(queue(&s), vec!["pick block2"]);
}

#[test]
fn a_partial_result_alone_queues_nothing() {
    let s = run(PALETTE, "partial \"pick up block 3\"\nqueue\n", "p2");
    has(&s, "queue: empty");
}

// Partial results prepare, only the final one queues; a final that says otherwise wins
// and the prepared command is dropped with a reply (issue 21, item 4).

#[test]
fn a_partial_event_without_an_utterance_id_queues_nothing_and_the_final_wins() {
    let s = repl(PALETTE, "", Some("tests/repl/partial_final.jsonl"), "pf1");
    has(
        &s,
        "(partial: \"move block one to l seven\" prepares `move block1 to palette.L7`; only the final result queues it)",
    );
    has(&s, "queued 1: move block2 to palette.L7");
    has(&s, "(dropped: `move block1 to palette.L7`, prepared by the partial result \"move block one to l seven\": the final result \"move block two to l seven\" says otherwise)");
    assert_eq!(queue(&s), vec!["move block2 to palette.L7"], "{}", s.out);
}

#[test]
fn partial_events_of_one_utterance_prepare_and_the_contradicting_final_wins() {
    let s = repl(
        PALETTE,
        "",
        Some("tests/repl/partial_final_id.jsonl"),
        "pf2",
    );
    has(
        &s,
        "(partial: \"move block one\"; waiting for the final result)",
    );
    has(&s, "prepares `move block1 to palette.L7`");
    has(&s, "queued 1: move block2 to palette.L7");
    has(&s, "(dropped: `move block1 to palette.L7`");
    assert_eq!(queue(&s), vec!["move block2 to palette.L7"], "{}", s.out);
}

#[test]
fn a_typed_partial_then_a_contradicting_say() {
    let s = run(
        PALETTE,
        "partial \"move block one to l seven\"\nsay \"move block two to l seven\"\n",
        "pf3",
    );
    has(&s, "prepares `move block1 to palette.L7`");
    has(&s, "(dropped: `move block1 to palette.L7`");
    assert_eq!(queue(&s), vec!["move block2 to palette.L7"], "{}", s.out);
}

#[test]
fn a_final_result_that_agrees_queues_the_prepared_command_once() {
    let s = run(
        PALETTE,
        "partial \"move block one to l seven\"\nsay \"move block one to l seven\"\n",
        "pf4",
    );
    has(&s, "queued 1: move block1 to palette.L7");
    assert!(!s.out.contains("(dropped"), "{}", s.out);
    assert_eq!(queue(&s), vec!["move block1 to palette.L7"], "{}", s.out);
}

#[test]
fn a_click_during_a_partial_utterance_waits_for_its_final_result() {
    let s = repl(
        PALETTE,
        "",
        Some("tests/repl/partial_click_final.jsonl"),
        "pf5",
    );
    let waiting = s.out.find("(waiting: block3").expect(&s.out);
    let queued = s
        .out
        .find("queued 1: move block3 to palette.L7")
        .expect(&s.out);
    assert!(
        waiting < queued,
        "the click queued before the final result:\n{}",
        s.out
    );
    assert_eq!(queue(&s), vec!["move block3 to palette.L7"], "{}", s.out);
}

// Pointing by role: a point is at the object or the slot the command's open role needs,
// by the distance to its geometry (issue 21, item 5).

const REGIONS: &str = "examples/regions/main.robo";

#[test]
fn pointing_above_a_free_grid_slot_is_at_the_slot_not_the_fixture() {
    let s = repl(PALETTE, "", Some("tests/repl/point_free_slot.jsonl"), "pt1");
    has(
        &s,
        "(pointing at palette.L7: 9 mm from it, within the tolerance of 60 mm)",
    );
    let q = queue(&s);
    assert_eq!(q.len(), 2, "{}", s.out);
    assert!(q[1].contains("palette.L7"), "{}", s.out);
}

#[test]
fn pointing_5_mm_above_a_block_to_pick_is_at_the_block_not_its_top_slot() {
    let s = repl(PALETTE, "", Some("tests/repl/point_block.jsonl"), "pt2");
    has(
        &s,
        "(pointing at block3: 5 mm from it, within the tolerance of 60 mm)",
    );
    has(&s, "queued 1: pick block3");
}

#[test]
fn a_point_between_two_free_slots_is_a_question_a_click_answers() {
    let s = repl(PALETTE, "", Some("tests/repl/point_between.jsonl"), "pt3");
    has(
        &s,
        "? pointing between palette.L7 (40 mm) and palette.L8 (40 mm), both within 60 mm:",
    );
    let q = queue(&s);
    assert_eq!(q.len(), 2, "{}", s.out);
    assert!(q[1].contains("palette.L8"), "{}", s.out);
    // The question came before the answer, and nothing was queued for the point itself.
    let asked = s.out.find("? pointing between").unwrap();
    assert!(!s.out[..asked].contains("queued 2"), "{}", s.out);
}

#[test]
fn pointing_at_a_free_slot_of_another_cell_by_role() {
    let s = repl(
        REGIONS,
        "",
        Some("tests/repl/regions_point_spot.jsonl"),
        "pt4",
    );
    has(
        &s,
        "(pointing at base_plate.spot: 11 mm from it, within the tolerance of 60 mm)",
    );
    has(&s, "queued 1: move can1 to base_plate.spot");
}

#[test]
fn pointing_just_above_a_can_to_pick_it_in_another_cell() {
    let s = repl(
        REGIONS,
        "",
        Some("tests/repl/regions_point_can.jsonl"),
        "pt5",
    );
    has(&s, "(pointing at can1: 5 mm from it");
    has(&s, "queued 1: pick can1");
}

/// "this" and then a name: the name may begin the next input ("move this palette l10" is
/// "this" and "palette l10" as well as "this palette"), and a deictic word with a name
/// ("this block") stands for a click on what the name fits — never for the one thing the
/// name alone fits (issue 21, item 1: said whole, "this palette" was the palette, and
/// `move palette to palette.L10` was rejected; said in parts, it was the click).
#[test]
fn a_deictic_word_then_a_name_is_the_click() {
    for input in [
        "say \"move this palette l10\"\nclick block3\n",
        "say \"move it the this the palette l10\"\nclick block3\n",
        "click block3\nsay \"move this palette l10\"\n",
        "say \"move this\"\nclick block3\nsay \"palette l10\"\n",
    ] {
        let s = run(PALETTE, input, "deictic-then-name");
        assert_eq!(
            queue(&s),
            ["move block3 to palette.L10"],
            "{input}{}",
            s.out
        );
        assert!(!s.out.contains("rejected"), "{input}{}", s.out);
    }
    // "this block" is the clicked block, whichever way round.
    for input in [
        "say \"pick up this block\"\nclick block4\n",
        "click block4\nsay \"pick up this block\"\n",
    ] {
        let s = run(PALETTE, input, "deictic-and-noun");
        assert_eq!(queue(&s), ["pick block4"], "{input}{}", s.out);
    }
}

/// A name that fits the object and the next input ("move palette l10": the palette to
/// move, or the place palette.L10 with the object clicked): said whole before the click,
/// the reading complete at the words cannot be executed, so the request waits for the
/// click as it does in the other orders (it was rejected, `move palette to palette.L10`,
/// and the click then began nothing).
#[test]
fn a_command_that_cannot_be_executed_waits_for_the_click_it_skipped() {
    for input in [
        "say \"move palette l10\"\nclick block3\n",
        "click block3\nsay \"move palette l10\"\n",
        "say \"move\"\nclick block3\nsay \"palette l10\"\n",
    ] {
        let s = run(PALETTE, input, "waits-for-skipped-click");
        assert_eq!(
            queue(&s),
            ["move block3 to palette.L10"],
            "{input}{}",
            s.out
        );
        assert!(!s.out.contains("rejected"), "{input}{}", s.out);
    }
    let s = run(
        PALETTE,
        "say \"move palette l10\"\n",
        "waits-for-skipped-click-0",
    );
    has(&s, "(waiting: no reading so far can be executed (cannot be executed: `move palette to palette.L10`: `move` cannot take `palette`: it is a misc); click, point or say the rest within 10 s)");
}

/// Two objects of one command said over several utterances with the clicks between, and
/// a deictic word said after its click: the clicks pair with the inputs in the order they
/// came, whenever the words come (issue 21, item 1). (A click placed at once left no
/// reading for "this" said after it: nothing was queued; a click that came before "stack"
/// let a later one take the object, and the two readings were asked about.)
#[test]
fn clicks_pair_in_order_with_words_said_after_them() {
    let stacked = ["pick block3; stack block3 on block4"];
    for input in [
        "say \"stack\"\nclick block3\nclick block4\nsay \"this on\"\nsay \"this\"\n",
        "click block3\nsay \"stack\"\nclick block4\nsay \"this on\"\nsay \"this\"\n",
        "say \"stack the\"\nclick block3\nclick block4\nsay \"this on this\"\n",
        "click block3\nsay \"stack\"\nsay \"on\"\nsay \"this\"\nclick block4\n",
    ] {
        let s = run(PALETTE, input, "pair-in-order");
        assert_eq!(queue(&s), stacked, "{input}{}", s.out);
        assert!(!s.out.contains("did you mean"), "{input}{}", s.out);
    }
    for input in [
        "say \"move\"\nclick block3\nsay \"this to palette l10\"\n",
        "say \"move\"\nclick block3\nsay \"this\"\nsay \"to palette l10\"\n",
    ] {
        let s = run(PALETTE, input, "deictic-after-click");
        assert_eq!(
            queue(&s),
            ["move block3 to palette.L10"],
            "{input}{}",
            s.out
        );
    }
}

/// A point answers a question at a listed reading's thing within the tolerance, and the
/// reply names that thing (it named the nearest thing of all, the palette under it).
#[test]
fn a_point_answering_a_question_names_the_reading_it_chose() {
    let s = run(
        PALETTE,
        "pick block3\nsay \"put it in there\"\npoint 510 -140 35\npoint 510 -100 30\n",
        "point-answer",
    );
    has(
        &s,
        "? pointing between palette.L7 (40 mm) and palette.L8 (40 mm)",
    );
    has(
        &s,
        "(pointing at palette.L7: 57 mm from it, within the tolerance of 60 mm)",
    );
    assert_eq!(
        queue(&s),
        ["pick block3", "putin block3 in palette.L7"],
        "{}",
        s.out
    );
}

/// A lexicon verb's target given before its optional words ("remove the", a click, then
/// "bolt"): the reading complete at the click is not refused while words may still come
/// and choose the sense — it is asked about, and the words said after the click refuse it
/// as they do said before it (issue 21, item 1; the click was refused at once with every
/// sense's reason, then "bolt" was not understood). With nothing more said, the refusal
/// comes when the fusion window ends.
#[test]
fn a_lexicon_verb_waits_for_its_words_after_the_target() {
    let refused = "refused: \"remove the bolt\" does not fit block3: block3 is not fastened to anything; nothing is fastened to block3";
    for input in [
        "say \"remove the bolt\"\nclick block3\nsay \"pick up block4\"\n",
        "say \"remove the\"\nclick block3\nsay \"bolt\"\nsay \"pick up block4\"\n",
        "click block3\nsay \"remove the\"\nsay \"bolt\"\nsay \"pick up block4\"\n",
    ] {
        let s = run(PALETTE, input, "lexicon-late-words");
        // Said whole, the click ends it: the optional words left ("from", "that") cannot
        // change the reading, so it is refused at once.
        if !input.starts_with("say \"remove the bolt\"") {
            has(&s, "? as given so far, \"remove");
        }
        has(&s, refused);
        assert_eq!(s.out.matches("refused:").count(), 1, "{input}{}", s.out);
        assert!(!s.out.contains("not understood"), "{input}{}", s.out);
        assert_eq!(queue(&s), ["pick block4"], "{input}{}", s.out);
    }
    // Nothing more said: refused at the first input past the window.
    let events =
        std::env::temp_dir().join(format!("robotc-lexicon-late-{}.jsonl", std::process::id()));
    std::fs::write(
        &events,
        "{\"t\": 0, \"modality\": \"speech\", \"text\": \"remove the\"}\n\
         {\"t\": 1, \"modality\": \"select\", \"target\": \"block3\"}\n\
         {\"t\": 20, \"modality\": \"command\", \"line\": \"queue\"}\n",
    )
    .unwrap();
    let s = repl(
        PALETTE,
        "",
        Some(events.to_str().unwrap()),
        "lexicon-late-none",
    );
    has(&s, "refused: \"remove\" does not fit block3");
}

/// A point is resolved by the role it fills when it is placed, not by the command being
/// given when it comes (issue 21, item 1): before the words that give its role, between
/// them or after them, it is at the same thing. (It was resolved on arrival: a point at
/// the free slot palette.L10 after "put" was taken as the palette to move, then "it in the
/// here" put block5 in the palette; one after "move this" went to "this".)
#[test]
fn a_point_is_at_what_its_role_wants_whenever_it_comes() {
    let cases: &[(&[&str], &[&str])] = &[
        // palette.L10 as the place of "put it in the here".
        (
            &[
                "pick block5",
                "say \"put it in the here\"",
                "point 550 200 30",
            ],
            &["pick block5", "putin block5 in palette.L10"],
        ),
        (
            &[
                "pick block5",
                "say \"put\"",
                "point 550 200 30",
                "say \"it\"",
                "say \"in the here\"",
            ],
            &["pick block5", "putin block5 in palette.L10"],
        ),
        (
            &[
                "pick block5",
                "point 550 200 30",
                "say \"move it\"",
                "say \"here\"",
            ],
            &["pick block5", "putin block5 in palette.L10"],
        ),
        // palette.L10 as the place of "move this", the click the object.
        (
            &["say \"move this\"", "click block3", "point 550 200 30"],
            &["move block3 to palette.L10"],
        ),
        (
            &["say \"move this\"", "point 550 200 30", "click block3"],
            &["move block3 to palette.L10"],
        ),
        (
            &["point 550 200 30", "click block3", "say \"move this here\""],
            &["move block3 to palette.L10"],
        ),
        // 5 mm above block3 (at its top slot too), as the block to stack on: before or
        // after the words (it was block3.top when the words came first).
        (
            &["pick block5", "say \"put it on the\"", "point 630 20 55"],
            &["pick block5", "stack block5 on block3"],
        ),
        (
            &[
                "pick block5",
                "point 630 20 55",
                "say \"put\"",
                "say \"it on the\"",
            ],
            &["pick block5", "stack block5 on block3"],
        ),
    ];
    for (i, (lines, expected)) in cases.iter().enumerate() {
        let input = lines.join("\n") + "\n";
        let s = run(PALETTE, &input, &format!("point-role-{i}"));
        assert_eq!(queue(&s), *expected, "{input}{}", s.out);
    }
}

#[test]
fn the_n_best_reading_naming_nothing_in_the_scene_is_dropped() {
    let s = run(
        PALETTE,
        "say \"pick up the blue block\" 0.6 | \"pick up the brown block\" 0.4\n",
        "n1",
    );
    has(&s, "queued 1: pick block2");
}

#[test]
fn n_best_continuing_an_utterance() {
    let s = run(
        PALETTE,
        "say \"pick up\"\nsay \"blue block\" 0.6 | \"brown block\" 0.4\n",
        "n2",
    );
    has(&s, "queued 1: pick block2");
}

#[test]
fn an_ambiguous_description_becomes_a_question_and_a_click_answers_it() {
    let s = run(PALETTE, "say \"pick up the block\"\nclick block4\n", "q1");
    has(&s, "? which one: 1. `pick block1`, 2. `pick block2`, 3. `pick block3`, 4. `pick block4`, 5. `pick block5`? Click or point at one, or say or type its name or number");
    has(&s, "queued 1: pick block4");
}

#[test]
fn no_reading_at_all_is_not_understood_and_changes_nothing() {
    let s = run(
        PALETTE,
        "say \"pick up the blue block\" 0.6 | \"pick up the green block\" 0.4\nqueue\n",
        "n3",
    );
    has(&s, "not understood");
    has(&s, "queue: empty");
}

// Knowledge: "remove" by the target's relations (the die assembly).

#[test]
fn remove_the_burrs_where_the_operator_points_is_deburr() {
    let s = run(
        DIE,
        "say \"remove the burrs\"\npoint 380 0 250\nexecute\n",
        "k1",
    );
    has(&s, "(pointing at die: ");
    has(&s, "queued 1: deburr die");
    assert!(
        !s.world["facts"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "burred(die)"),
        "{}",
        s.world
    );
}

#[test]
fn remove_on_a_fastened_bolt_is_unscrew() {
    let s = run(DIE, "say \"remove\"\nclick bolt_d\nexecute\n", "k2");
    has(&s, "queued 1: unscrew bolt_d");
    assert_eq!(parent(&s, "bolt_d"), "gripper");
}

#[test]
fn remove_without_a_target_asks_for_the_candidate_skills() {
    let s = run(DIE, "say \"remove\"\n", "k3");
    has(&s, "\"remove\" what?");
    has(&s, "unscrew");
    has(&s, "deburr");
}

#[test]
fn remove_on_a_part_with_bolts_and_burrs_asks_which() {
    let s = run(DIE, "say \"remove that\"\nclick die\nclick bolt_b\n", "k4");
    // Only the readings that verify are offered: bolt_a and bolt_c are out of the arm's
    // way, and the question says why.
    has(
        &s,
        "? \"remove\" on die could mean: 1. `unscrew bolt_b`, 2. `unscrew bolt_d`, 3. `deburr die`? (cannot be executed: `unscrew bolt_a`: bolt_a is out of reach",
    );
    has(&s, "`unscrew bolt_c`: the wrist_1 hits pedestal");
    has(&s, "queued 1: unscrew bolt_b");
}

#[test]
fn removing_bolts_from_a_piece_without_bolts_is_refused_with_the_reason() {
    let s = run(
        DIE,
        "say \"remove the bolts from that piece\"\nclick tray\nqueue\n",
        "k5",
    );
    has(&s, "refused: \"remove the bolts\" does not fit tray");
    has(&s, "nothing is fastened to tray");
    has(&s, "queue: empty");
}

#[test]
fn removing_burrs_twice_is_refused_after_the_first() {
    let s = run(
        DIE,
        "say \"remove the burrs\"\nclick die\nsay \"remove the burrs\"\nclick die\n",
        "k6",
    );
    has(&s, "queued 1: deburr die");
    has(&s, "die is not burred");
}

// Verification against the world after the queue.

#[test]
fn an_unreachable_command_is_rejected_and_the_queue_is_unchanged() {
    let s = run(
        PALETTE,
        "pick block1\nsay \"put it in\"\nclick far_shelf.S1\nqueue\n",
        "v1",
    );
    has(&s, "queued 1: pick block1");
    has(
        &s,
        "rejected: putin block1 in far_shelf.S1 (the queue is unchanged, 1 command)",
    );
    has(&s, "error[E07");
    assert_eq!(queue(&s), vec!["pick block1"]);
}

#[test]
fn commands_are_verified_after_the_queue_not_the_declared_cell() {
    let s = run(
        PALETTE,
        "move block3 to palette.L10\nmove block1 to palette.L10\nmove block1 to palette.L3\n",
        "v2",
    );
    has(&s, "queued 1: move block3 to palette.L10");
    has(&s, "rejected: move block1 to palette.L10");
    has(&s, "queued 2: move block1 to palette.L3");
}

#[test]
fn put_it_here_needs_something_in_the_gripper() {
    let s = run(PALETTE, "say \"put it here\"\nclick palette.L10\n", "v3");
    has(&s, "refused: the gripper holds nothing");
}

#[test]
fn undo_removes_the_last_command_only() {
    let s = run(
        PALETTE,
        "move block3 to palette.L10\npick block1\nundo\nqueue\n",
        "u1",
    );
    has(&s, "undone: pick block1 (1 left in the queue)");
    assert_eq!(queue(&s), vec!["move block3 to palette.L10"]);
    let s = run(PALETTE, "undo\n", "u2");
    has(&s, "nothing to undo");
}

// Execution and stop.

#[test]
fn execute_runs_the_queue_and_the_next_command_starts_from_its_result() {
    let s = run(
        PALETTE,
        "move block3 to palette.L10\nexecute\nmove block1 to palette.L3\nexecute\n",
        "e1",
    );
    has(&s, "done: 1 step");
    assert_eq!(parent(&s, "block3"), "palette.L10");
    assert_eq!(parent(&s, "block1"), "palette.L3");
    assert!(queue(&s).is_empty());
}

#[test]
fn stop_during_execution_halts_it_where_it_is() {
    let s = repl(PALETTE, "", Some("tests/repl/stop.jsonl"), "s1");
    has(&s, "executing 2 steps");
    has(&s, "STOP at 3.50 s: halted during move block3 palette.L10");
    has(
        &s,
        "1 step(s) not executed were dropped from the queue, of `move block1 to palette.L3`; give them again",
    );
    // Halted between the pick and the place: the block is still in the gripper, and the
    // second command never ran.
    assert_eq!(parent(&s, "block3"), "gripper");
    assert_eq!(parent(&s, "block1"), "palette.L1");
}

#[test]
fn a_piped_stop_right_after_execute_halts_before_anything_moved() {
    let s = run(
        PALETTE,
        "move block3 to palette.L10\nexecute\ngesture stop\n",
        "s2",
    );
    has(&s, "STOP at");
    assert_eq!(parent(&s, "block3"), "palette.L3");
}

#[test]
fn said_stop_when_idle_is_harmless() {
    let s = run(PALETTE, "say \"stop\"\n", "s3");
    has(&s, "stopped (nothing was running)");
}

#[test]
fn execute_by_voice() {
    let s = run(PALETTE, "pick block3\nsay \"execute\"\n", "e2");
    has(&s, "done: 1 step");
    assert_eq!(parent(&s, "block3"), "gripper");
}

// The published sample grammar (published_sample.3mg), as printed.

#[test]
fn the_published_sample_grammar_loads_with_warnings_and_drives_a_session() {
    let s = run(
        PALETTE,
        "grammar tests/repl/published_sample.3mg\nsay \"pick up\"\nclick block3\nsay \"put it here\"\nclick palette.L10\nsay \"pickup a wooden block\"\nsay \"execute\"\n",
        "f1",
    );
    has(&s, "grammar tests/repl/published_sample.3mg loaded");
    assert!(s.err.contains("W0601"), "{}", s.err);
    has(&s, "queued 1: pick block3");
    has(&s, "queued 2: putin block3 in palette.L10");
    // "a wooden block" names five: the grammar leaves the choice to a question.
    has(&s, "? which one: 1. `pick block1`, 2. `pick block2`, 3. `pick block3`, 4. `pick block4`, 5. `pick block5`?");
    has(&s, "done: 2 steps");
    assert_eq!(parent(&s, "block3"), "palette.L10");
}

#[test]
fn a_broken_3mg_file_keeps_the_previous_grammar() {
    let dir = std::env::temp_dir().join(format!("robotc-3mg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("broken.3mg");
    std::fs::write(&f, "command --> <nothing> {call(X)}.\npickup(X) --> pick {").unwrap();
    let s = run(
        PALETTE,
        &format!(
            "grammar {}\nsay \"move\"\nclick block3\nclick palette.L10\n",
            f.display()
        ),
        "f2",
    );
    has(&s, "not loaded");
    assert!(s.err.contains("E0601"), "{}", s.err);
    has(&s, "queued 1: move block3 to palette.L10");
}

// Intents from an external NLU.

#[test]
fn an_intent_hands_object_4_to_the_operator() {
    let s = run(
        "examples/handover/main.robo",
        "intent {\"action\":\"place_operator\",\"parameters\":{\"label\":\"Object 4\"}}\nexecute\n",
        "i1",
    );
    has(&s, "queued 1: pick box4; handover box4 to any human");
    assert_eq!(parent(&s, "box4"), "operator");
}

// Bad input never panics.

#[test]
fn bad_input_gets_a_message_and_the_session_goes_on() {
    let s = run(
        PALETTE,
        "frobnicate the widget\nsay\nsay \"x\" 7\npoint a b c\nclick nothing_here\nintent {oops\ngesture\nexecute cobol\nwindow -1\n\u{1F916}\npick\nsay \"move\"\nclick block3\nclick palette.L10\n",
        "b1",
    );
    assert_eq!(s.code, 0, "{}", s.err);
    has(&s, "rejected: frobnicate the widget");
    has(&s, "unknown skill `frobnicate`");
    has(&s, "error: say what?");
    has(&s, "error: write `point X Y Z`");
    has(&s, "nothing called `nothing_here`");
    has(&s, "not JSON");
    has(&s, "unknown target `cobol`");
    has(&s, "queued 1: move block3 to palette.L10");
    assert!(!s.err.contains("panicked"), "{}", s.err);
}

#[test]
fn bad_event_lines_are_reported() {
    let dir = std::env::temp_dir().join(format!("robotc-ev-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.jsonl");
    std::fs::write(
        &f,
        "not json\n{\"modality\":\"select\",\"target\":\"block3\"}\n{\"t\":1,\"modality\":\"smell\"}\n{\"t\":2,\"modality\":\"speech\",\"nbest\":[]}\n{\"t\":3,\"modality\":\"point\",\"x\":1e308,\"y\":0,\"z\":0}\n",
    )
    .unwrap();
    let s = repl(PALETTE, "", Some(f.to_str().unwrap()), "b2");
    assert_eq!(s.code, 0, "{}", s.err);
    has(&s, "events line 1: not JSON");
    has(&s, "events line 2: needs a numeric \"t\"");
    has(&s, "unknown modality `smell`");
    has(&s, "the N-best list is empty");
}

/// On a terminal: Tab completes skill and object names, the prompt shows the queue length,
/// Up recalls the last line, Ctrl-C drops a half-typed line, and the history file keeps
/// what was entered (tests/repl/terminal_session.py drives the REPL on a pseudo-terminal).
#[test]
fn on_a_terminal_lines_are_edited_completed_and_kept_in_the_history() {
    let history = std::env::temp_dir().join(format!("robotc-history-{}", std::process::id()));
    let _ = std::fs::remove_file(&history);
    let out = Command::new("python3")
        .arg("tests/repl/terminal_session.py")
        .arg(env!("CARGO_BIN_EXE_robotc"))
        .arg("examples/palette/main.robo")
        .arg(&history)
        .output()
        .expect("python3 runs");
    let _ = std::fs::remove_file(&history);
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A rejection names the queued command that made the state so, not a line of the
/// wrapper the REPL parses a command in.
#[test]
fn a_rejection_cites_the_queued_command_that_made_it_so() {
    let s = run(
        PALETTE,
        "pick block1\nundo\npick block1\nmove block5 to palette.L10\n",
        "cite",
    );
    has(&s, "queued 1: pick block1");
    has(
        &s,
        "`pick` requires hand_empty, but the gripper holds block1 since queued command 1",
    );
    assert!(!s.out.contains("since line"), "{}", s.out);
    assert!(!s.out.contains("    at queued command"), "{}", s.out);
    assert_eq!(queue(&s), vec!["pick block1".to_string()]);
}

/// `robotc repl --format json`: each reply one JSON object on a line, the kinds and fields
/// of docs/repl.md (*Replies*), the same session as the text replies.
#[test]
fn json_replies_follow_the_documented_contract() {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_robotc"));
    let mut child = cmd
        .args(["repl", "--format", "json", PALETTE])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("robotc runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"pick block3\npick nothing_here\npoint 1\nqueue\n")
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let replies: Vec<Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    let kinds: Vec<&str> = replies
        .iter()
        .map(|r| r["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["queued", "rejected", "diagnostic", "error", "info"],
        "{replies:?}"
    );
    assert_eq!(replies[0]["position"], 1);
    assert_eq!(replies[0]["text"], "pick block3");
    assert_eq!(replies[1]["queue_len"], 1);
    assert_eq!(replies[2]["code"], "E0201");
    assert_eq!(replies[2]["severity"], "error");
    assert!(replies[2]["at"].is_null(), "in the command's own text");
    assert_eq!(replies[4]["text"], "  1. pick block3");
}

/// `robotc repl --timings`: after each input that answers a command, where its time went,
/// in the documented form (docs/repl.md, *Timings*); as text and as JSON objects.
#[test]
fn timings_follow_each_command_in_the_documented_form() {
    let run = |format: &str| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_robotc"))
            .args(["repl", "--timings", "--format", format, PALETTE])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("robotc runs");
        child
            .stdin
            .take()
            .unwrap()
            .write_all(b"pick block3\nqueue\npick nothing_here\nsay \"put it in palette l ten\"\n")
            .unwrap();
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let out = run("human");
    let timings: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("  (timings: "))
        .collect();
    // Queued, rejected, queued (spoken); the listing is no command.
    assert_eq!(timings.len(), 3, "{out}");
    for t in &timings {
        let fields: Vec<&str> = t
            .trim_start_matches("  (timings: ")
            .trim_end_matches(')')
            .split(", ")
            .collect();
        assert_eq!(fields.len(), 3, "{t}");
        for (f, name) in fields.iter().zip(["decoding ", "fusion ", "verification "]) {
            let ms = f
                .strip_prefix(name)
                .and_then(|v| v.strip_suffix(" ms"))
                .unwrap_or_else(|| panic!("{t}"));
            assert!(ms.parse::<f64>().is_ok_and(|v| v >= 0.0), "{t}");
        }
        assert!(t.starts_with("  (timings: decoding 0.0 ms, "), "typed: {t}");
    }
    let lines: Vec<&str> = out.lines().collect();
    let after = |needle: &str| {
        let i = lines.iter().position(|l| l.starts_with(needle)).unwrap();
        lines[i + 1..]
            .iter()
            .find(|l| !l.starts_with("  error") && !l.starts_with("    "))
            .copied()
            .unwrap_or_default()
    };
    assert!(
        after("queued 1: pick block3").starts_with("  (timings: "),
        "{out}"
    );
    assert!(
        after("rejected: pick nothing_here").starts_with("  (timings: "),
        "{out}"
    );
    let json: Vec<Value> = run("json")
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    let t: Vec<&Value> = json.iter().filter(|r| r["kind"] == "timings").collect();
    assert_eq!(t.len(), 3, "{json:?}");
    assert!(t[0]["verification_ms"].as_f64().is_some(), "{:?}", t[0]);
    assert!(t[0]["fusion_ms"].as_f64().is_some(), "{:?}", t[0]);
    assert_eq!(t[0]["decoding_ms"], 0.0);
    assert!(t[0]["end_of_speech_ms"].is_null());
}

// "remove that" with a click: the lexicon's verb, its target the click.
#[test]
fn remove_that_with_a_click_unscrews_the_bolt() {
    let s = run(
        DIE,
        "say \"remove that\"\nclick bolt_b\nquit\n",
        "deictic-remove",
    );
    assert_eq!(queue(&s), ["unscrew bolt_b"], "{}", s.out);
}

/// Alternatives inside an optional part: `[ "in" | "to" ]`, as in JSGF.
#[test]
fn a_user_grammar_may_give_alternatives_inside_brackets() {
    let dir = std::env::temp_dir().join(format!("robotc-repl-alt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("shift.robo");
    let cell = std::fs::read_to_string(PALETTE).unwrap();
    std::fs::write(
        &file,
        format!(
            "{cell}\ngrammar shift {{\n    rule command = <shift>\n    rule shift = \"shift\" o:select [ \"in\" | \"to\" ] l:select => move(o, l)\n}}\n"
        ),
    )
    .unwrap();
    let file = file.to_string_lossy().into_owned();
    for said in [
        "shift block three to palette L10",
        "shift block three in palette L10",
        "shift block three palette L10",
    ] {
        let s = run(&file, &format!("say \"{said}\"\nquit\n"), "alt-in-brackets");
        assert_eq!(
            queue(&s),
            ["move block3 to palette.L10"],
            "{said}\n{}\n{}",
            s.out,
            s.err
        );
    }
}

/// Inputs that wait for a command are bounded: past 64 the oldest is dropped with a reply
/// naming it, so a flood of clicks in one window costs linear time (10 000 took 58 s when
/// each input looked at all waiting ones) and the clicks that remain still make commands.
#[test]
fn a_flood_of_clicks_drops_the_oldest_with_a_reply_and_the_last_ones_still_command() {
    let mut input = String::from("say \"move\"\n");
    for i in 0..200 {
        // The cell's five blocks, in turn.
        input.push_str(&format!("click block{}\n", 1 + i % 5));
    }
    // The last clicks still make the command (answering its question).
    input.push_str("click palette.L10\nclick block3\nexecute\n");
    let s = run(PALETTE, &input, "flood");
    let dropped = s.out.matches("(dropped: the click at").count();
    // 201 clicks wait (the last answers the question), 64 may: the 137 oldest are
    // dropped, each with its own reply.
    assert_eq!(dropped, 201 - 64, "{}", s.out);
    assert!(
        s.out.contains("(dropped: the click at block1, the oldest of more than 64 inputs waiting for a command)"),
        "{}",
        s.out
    );
    assert!(
        s.out.contains("queued 1: move block3 to palette.L10"),
        "{}",
        s.out
    );
    assert!(s.out.contains("done: 1 step"), "{}", s.out);
    assert_eq!(s.code, 0, "{}", s.err);
}

// Goals: `achieve` typed as a statement, and the commands of declared goals.

const GOALS: &str = "tests/repl/goals.robo";

/// `achieve …` is a statement like any other: its plan is verified against the world after
/// the queue, queued as one command and executed to the goal.
#[test]
fn achieve_typed_in_the_repl_queues_its_plan_and_runs_to_the_goal() {
    let s = run(
        PALETTE,
        "move block3 to palette.L10\nachieve at(block1, palette.L3) and at(block2, palette.L1)\nqueue\nexecute\n",
        "achieve1",
    );
    has(
        &s,
        "queued 2: achieve at(block1, palette.L3) and at(block2, palette.L1)",
    );
    // L3 is free after the first command: block1 there, block2 to the L1 it left.
    has(&s, "executing 3 steps");
    has(&s, "done 2/3: move block1 palette.L3");
    has(&s, "done 3/3: move block2 palette.L1");
    assert_eq!(parent(&s, "block1"), "palette.L3");
    assert_eq!(parent(&s, "block2"), "palette.L1");
}

/// A declared goal is a command of the English grammar: its name as words, after
/// `achieve`, and after `make it`; typed `achieve NAME` and the intent `achieve` too. Each
/// queues `achieve NAME`.
#[test]
fn declared_goals_are_commands_of_the_english_grammar() {
    let s = run(
        GOALS,
        "say sort the blocks\nsay achieve tidy tray\nundo\nsay make it tidy tray\nsay \"tidy tray\"\nachieve tidy_tray\nintent {\"action\":\"achieve\",\"parameters\":{\"goal\":\"tidy_tray\"}}\nexecute\n",
        "goals1",
    );
    has(&s, "queued 1: achieve sort_the_blocks");
    has(&s, "queued 2: achieve tidy_tray");
    has(&s, "undone: achieve tidy_tray");
    // Once queued, the goal holds after the queue: saying it again adds nothing.
    has(&s, "nothing to do: `achieve tidy_tray` has no steps");
    // "tidy tray", the typed statement and the intent.
    assert_eq!(
        s.out.matches("nothing to do: `achieve tidy_tray`").count(),
        3
    );
    has(&s, "executing 4 steps");
    assert_eq!(queue(&s), Vec::<String>::new());
    assert_eq!(parent(&s, "block1"), "palette.L2");
    assert_eq!(parent(&s, "block2"), "palette.L1");
    assert_eq!(parent(&s, "block3"), "palette.L10");
}

/// Without a declared goal the words are no command; a misspelt goal typed is E1320 with
/// the declared name suggested.
#[test]
fn goal_commands_exist_only_for_declared_goals() {
    let s = run(PALETTE, "say sort the blocks\nachieve sorted\n", "goals2");
    has(&s, "not understood");
    has(&s, "error[E1320]: unknown goal `sorted`");
    let s = run(GOALS, "achieve tidy_tary\nsay make it sorted\nintent {\"action\":\"achieve\",\"parameters\":{\"goal\":\"tidy_tary\"}}\n", "goals3");
    has(&s, "error[E1320]: unknown goal `tidy_tary`");
    has(&s, "help: did you mean `tidy_tray`?");
    has(&s, "not understood");
    has(
        &s,
        "refused: no goal `tidy_tary` is declared (did you mean `tidy_tray`?)",
    );
    assert!(queue(&s).is_empty());
}

const BRANCHES: &str = "tests/branches/irb140.robo";

const SORT: &str = "if part_good {\n    move block1 to tray.A\n} else {\n    set reject_lamp\n    move block1 to bin.A\n}\n";

/// A block typed over several lines is one command: every path is verified, the path the
/// inputs select (`input NAME on|off`) is queued and executed, and the next command is
/// verified against the world that path leaves.
#[test]
fn a_branch_over_several_lines_runs_the_path_the_inputs_select() {
    let s = run(
        BRANCHES,
        &format!("input\n{SORT}move block1 to tray.A\nqueue\nexecute\n"),
        "branch-off",
    );
    has(&s, "inputs: part_good off, tray_full off");
    has(&s, "  … (1 open brace: the block goes on until `}`)");
    has(
        &s,
        "queued 1: if part_good { move block1 to tray.A } else { set reject_lamp; move block1 to bin.A }\n  verified on every path; with the inputs as they are (part_good off) it runs 2 steps",
    );
    // After the path that put it into the bin.
    has(&s, "queued 2: move block1 to tray.A");
    has(&s, "done 2/3: move block1 bin.A");
    has(&s, "done: 3 steps");
    assert_eq!(parent(&s, "block1"), "tray.A");

    let s = run(
        BRANCHES,
        &format!("input part_good on\n{SORT}execute\n"),
        "branch-on",
    );
    has(&s, "input part_good: on");
    has(
        &s,
        "verified on every path; with the inputs as they are (part_good on) it runs 1 step",
    );
    assert_eq!(parent(&s, "block1"), "tray.A");

    // A loop to its bound while the input stays off; none when it is on.
    let s = run(
        BRANCHES,
        "while not tray_full max 3 {\n    pulse next_part 200 ms\n}\nexecute\ninput tray_full on\nwhile not tray_full max 3 {\n    pulse next_part 200 ms\n}\n",
        "branch-loop",
    );
    has(
        &s,
        "queued 1: while not tray_full max 3 { pulse next_part 200 ms }\n  verified on every path; with the inputs as they are (tray_full off) it runs 3 steps",
    );
    has(&s, "done: 3 steps");
    has(&s, "verified on every path; with the inputs as they are (tray_full on) `while not tray_full max 3 { pulse next_part 200 ms }` does nothing: not queued");
}

/// Every path of a typed block is verified, the ones the inputs do not select too: a
/// block whose other arm cannot be executed is rejected with the path named, and an
/// input a queued block reads keeps its value until the block is executed or undone.
#[test]
fn every_path_of_a_typed_block_is_verified_and_its_inputs_are_held() {
    let far = std::env::temp_dir().join(format!("robotc-repl-far-{}.robo", std::process::id()));
    let text = std::fs::read_to_string(BRANCHES).unwrap().replace(
        "object bin: misc on table at [0, -200, 20] mm",
        "object bin: misc at [0, -1500, 0] mm",
    );
    std::fs::write(&far, text).unwrap();
    let s = run(
        far.to_str().unwrap(),
        &format!("input part_good on\n{SORT}"),
        "branch-far",
    );
    has(
        &s,
        "rejected: if part_good { move block1 to tray.A } else { set reject_lamp; move block1 to bin.A } (the queue is unchanged, 0 commands)\n  error[E0701]: the point 150 mm above bin.A is out of reach",
    );
    has(&s, "note: on the path when part_good is false at line 1");
    assert_eq!(parent(&s, "block1"), "table");
    // A `requires` that fails in the arm the inputs do not select.
    let s = run(
        BRANCHES,
        "if part_good {\n    pick block1\n} else {\n    place block1 at tray.A\n}\n",
        "branch-requires",
    );
    has(
        &s,
        "rejected: if part_good { pick block1 } else { place block1 at tray.A }",
    );
    has(&s, "error[E0501]: `place` requires holding(block1)");
    has(
        &s,
        "note: only on the path when part_good is false at line 1",
    );

    let s = run(
        BRANCHES,
        &format!("{SORT}input part_good on\ninput tray_full on\nundo\ninput part_good on\ninput part_god on\ninput next_part on\ninput part_good maybe\n"),
        "branch-held",
    );
    has(&s, "error: `part_good` decides queued command 1 (`if part_good { move block1 to tray.A } else { set reject_lamp; move block1 to bin.A }`), verified for it off: execute or undo that command first");
    has(&s, "input tray_full: on");
    has(&s, "undone: if part_good");
    has(&s, "input part_good: on");
    has(
        &s,
        "error: the cell has no input `part_god`: did you mean `part_good`?",
    );
    has(
        &s,
        "error: `next_part` is an output of the cell (do 6): the program sets it",
    );
    has(&s, "error: write `input NAME on` or `input NAME off`");
    let _ = std::fs::remove_file(far);
}

/// `execute` runs with the session's inputs: a `wait for` an input that is off times out,
/// one that `input NAME on` set passes at once.
#[test]
fn a_wait_in_the_repl_sees_the_inputs_as_set() {
    let s = run(
        "examples/conveyor/main.robo",
        "wait for part_present timeout 2 s\nexecute\ninput part_present on\nwait for part_present timeout 2 s\nexecute\n",
        "repl-wait",
    );
    has(&s, "the interpreter stopped: step 1 wait for part_present at queued command 1:1: `wait for part_present timeout 2 s` timed out");
    has(&s, "input part_present: on\nqueued 1: wait for part_present timeout 2 s\nexecuting 1 step (0.0 s simulated)\n  done 1/1: wait for part_present \ndone: 1 step");
}

// The seed's phrases (issue 21, item 2): each deictic word ("this", "that", "here",
// "there", and "it" for what is held) bound to a click or a point given before, between or
// after the words, within the fusion window.

/// Every order of one spoken phrase and its clicks: all the clicks before the speech, the
/// speech after each of them, all after.
fn every_order(say: &str, clicks: &[&str]) -> Vec<String> {
    let say = format!("say \"{say}\"");
    let clicks: Vec<String> = clicks.iter().map(|c| format!("click {c}")).collect();
    (0..=clicks.len())
        .map(|k| {
            let mut v = clicks[..k].to_vec();
            v.push(say.clone());
            v.extend(clicks[k..].iter().cloned());
            v.join("\n") + "\n"
        })
        .collect()
}

/// `say` with `clicks` in every order, after the lines `before`, queues `queued` (the
/// queue after `before` included) and asks nothing.
#[track_caller]
fn phrase(file: &str, before: &str, say: &str, clicks: &[&str], queued: &[&str]) {
    for (i, order) in every_order(say, clicks).iter().enumerate() {
        let tag = format!("ph-{}-{i}", say.replace(' ', "_"));
        let s = run(file, &format!("{before}{order}"), &tag);
        assert!(!s.out.contains("\n? "), "{say} / {order}: {}", s.out);
        assert_eq!(queue(&s), queued, "{say} / {order}: {}", s.out);
    }
}

#[test]
fn the_seed_phrases_move_this_here_and_there() {
    let m = ["move block3 to palette.L10"];
    for say in [
        "move this here",
        "move this there",
        "move that here",
        "move that there",
    ] {
        phrase(PALETTE, "", say, &["block3", "palette.L10"], &m);
    }
    for say in ["move block three here", "move block three there"] {
        phrase(PALETTE, "", say, &["palette.L10"], &m);
    }
}

#[test]
fn the_seed_phrases_put_this_there() {
    let m = ["move block3 to palette.L10"];
    for say in [
        "put this there",
        "put this here",
        "put that there",
        "put that here",
        "put block three there",
        "put the block three here",
    ] {
        let clicks: &[&str] = if say.contains("block") {
            &["palette.L10"]
        } else {
            &["block3", "palette.L10"]
        };
        phrase(PALETTE, "", say, clicks, &m);
    }
}

#[test]
fn the_seed_phrases_pick_up_this_and_that() {
    for say in [
        "pick up this",
        "pick up that",
        "pick this up",
        "pick that up",
        "take this",
        "take that",
        "grab this",
        "grab that",
    ] {
        phrase(PALETTE, "", say, &["block3"], &["pick block3"]);
    }
}

#[test]
fn the_seed_phrases_put_it_here_and_there() {
    let q = ["pick block3", "putin block3 in palette.L10"];
    for say in [
        "put it here",
        "put it there",
        "put it in here",
        "put it in there",
    ] {
        phrase(PALETTE, "pick block3\n", say, &["palette.L10"], &q);
    }
}

#[test]
fn the_seed_phrases_stack_this_on_that_and_it_on_that() {
    phrase(
        PALETTE,
        "",
        "stack this on that",
        &["block3", "block4"],
        &["pick block3; stack block3 on block4"],
    );
    for say in ["stack it on that", "put it on that", "stack it on this"] {
        phrase(
            PALETTE,
            "pick block3\n",
            say,
            &["block4"],
            &["pick block3", "stack block3 on block4"],
        );
    }
}

#[test]
fn the_seed_phrases_remove_that() {
    phrase(DIE, "", "remove that", &["bolt_b"], &["unscrew bolt_b"]);
    phrase(DIE, "", "remove this", &["bolt_b"], &["unscrew bolt_b"]);
}

/// The deictic words take points as they take clicks: a point just above a block is
/// "this", one at a free slot "here" or "there", before or after the words.
#[test]
fn deictic_words_take_points() {
    let s = repl(PALETTE, "", Some("tests/repl/deictic_points.jsonl"), "dp");
    assert_eq!(
        queue(&s),
        [
            "move block3 to palette.L10",
            "pick block3",
            "putin block3 in palette.L3"
        ],
        "{}",
        s.out
    );
}

/// A phrase said in parts, the clicks and points between them: "move this", a click,
/// "here", a click.
#[test]
fn a_phrase_said_in_parts_with_the_inputs_between() {
    let s = repl(
        PALETTE,
        "",
        Some("tests/repl/deictic_split.jsonl"),
        "dsplit",
    );
    assert_eq!(
        queue(&s),
        ["move block3 to palette.L10", "move block4 to palette.L3"],
        "{}",
        s.out
    );
}

/// A deictic word with no click or point is never guessed: the reply says which word waits
/// for what, and when the window has passed the command is given up.
#[test]
fn a_deictic_without_its_click_waits_and_is_never_guessed() {
    let s = repl(
        PALETTE,
        "",
        Some("tests/repl/deictic_no_click.jsonl"),
        "dnc",
    );
    has(
        &s,
        "(waiting: \"move this here\" needs a click or a point for \"this\" (an object) and for \"here\" (a place) within 10 s)",
    );
    has(
        &s,
        "(waiting: block3 is taken; the command needs a click or a point for \"here\" (a place) within 10 s)",
    );
    has(
        &s,
        "(expired: the command being given, older than the fusion window of 10 s)",
    );
    assert!(queue(&s).is_empty(), "{}", s.out);
    assert!(!s.out.contains("queued"), "{}", s.out);
    // The grammar's own deictic word before its input ("put it" [ "in" ] "here" l:select).
    let s = run(PALETTE, "pick block3\nsay \"put it here\"\n", "dnc2");
    has(
        &s,
        "(waiting: \"put it here\" needs a click or a point for \"here\" (a place) within 10 s)",
    );
    assert_eq!(queue(&s), ["pick block3"], "{}", s.out);
    let s = run(PALETTE, "say \"put this there\"\nclick block3\n", "dnc3");
    has(
        &s,
        "(waiting: \"put this there\" needs a click or a point for \"this\" (an object) and for \"there\" (a place) within 10 s)",
    );
    has(
        &s,
        "(waiting: block3 is taken; the command needs a click or a point for \"there\" (a place) within 10 s)",
    );
    assert!(queue(&s).is_empty(), "{}", s.out);
}

// Questions the operator can answer (issue 21, item 3): only readings that verify are
// offered, numbered; a click, a point, a spoken or typed name or number answers; a reply
// that matches nothing says so and the question stays open.

/// block1 stacked on block2: "pick up the block" cannot mean block2 (block1 is on it).
const STACKED: &str = "pick block1\nstack block1 on block2\nsay \"pick up the block\"\n";
const ASKED: &str = "? which one: 1. `pick block1`, 2. `pick block3`, 3. `pick block4`, 4. `pick block5`? (cannot be executed: `pick block2`: `pick` requires clear(block2), but block1 is on it since queued command 2) Click or point at one, or say or type its name or number";

#[track_caller]
fn answered(answer: &str, picked: &str) {
    let tag: String = answer
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    let s = run(
        PALETTE,
        &format!("{STACKED}{answer}\n"),
        &format!("qa-{tag}"),
    );
    has(&s, ASKED);
    assert_eq!(
        queue(&s),
        ["pick block1", "stack block1 on block2", picked],
        "{answer}: {}",
        s.out
    );
}

#[test]
fn a_question_lists_only_the_readings_that_verify() {
    let s = run(PALETTE, STACKED, "qv");
    has(&s, ASKED);
    assert_eq!(queue(&s).len(), 2, "{}", s.out);
}

#[test]
fn a_question_is_answered_by_its_number_said() {
    for a in [
        "say \"the second\"",
        "say \"second\"",
        "say \"the second one\"",
        "say \"number two\"",
        "say \"two\"",
        "say \"2\"",
    ] {
        answered(a, "pick block3");
    }
}

#[test]
fn a_question_is_answered_by_its_number_typed() {
    for a in ["2", "the second", "number 2", "2nd"] {
        answered(a, "pick block3");
    }
}

#[test]
fn a_question_is_answered_by_a_listed_name_said_or_typed() {
    answered("say \"block four\"", "pick block4");
    answered("block4", "pick block4");
    answered("say \"block1\"", "pick block1");
}

#[test]
fn a_question_is_answered_by_a_click_or_a_point() {
    answered("click block5", "pick block5");
    let s = repl(PALETTE, "", Some("tests/repl/answer_point.jsonl"), "qpt");
    assert_eq!(
        queue(&s),
        ["pick block1", "stack block1 on block2", "pick block5"],
        "{}",
        s.out
    );
}

/// A reply that matches no listed reading says so, and the question stays open for the
/// next one.
#[test]
fn a_reply_matching_no_reading_keeps_the_question_open() {
    let s = run(
        PALETTE,
        &format!("{STACKED}say \"block two\"\nsay \"the fifth\"\nclick block2\nsay \"please open the door\"\n7\nsay \"the first\"\n"),
        "qno",
    );
    has(
        &s,
        "? block2 is not one of the readings; the question stays open: which one: 1. `pick block1`",
    );
    has(
        &s,
        "? there is no reading 5 (the question lists 4); the question stays open:",
    );
    has(
        &s,
        "? there is no reading 7 (the question lists 4); the question stays open:",
    );
    has(&s, "? \"please open the door\" fits no command the grammar knows, nor is it one of the readings; the question stays open:");
    assert_eq!(
        queue(&s),
        ["pick block1", "stack block1 on block2", "pick block1"],
        "{}",
        s.out
    );
}

/// A question is answered within the fusion window; later, "the second" is nothing.
#[test]
fn a_question_lapses_with_the_fusion_window() {
    let s = repl(PALETTE, "", Some("tests/repl/answer_window.jsonl"), "qwin");
    assert!(queue(&s).is_empty(), "{}", s.out);
}

/// Two inputs for one role are a question even when pointed, answered by a number.
#[test]
fn two_points_for_one_role_are_a_question_answered_by_number() {
    let s = repl(
        PALETTE,
        "",
        Some("tests/repl/two_points_one_role.jsonl"),
        "q2p",
    );
    has(
        &s,
        "? two points for one target: 1. `pick block3`, 2. `pick block5`?",
    );
    has(&s, "queue: empty");
    assert_eq!(queue(&s), ["pick block5"], "{}", s.out);
}

/// The pointing question is numbered and answered by saying the number.
#[test]
fn a_point_between_two_slots_is_answered_by_its_number() {
    let s = run(
        PALETTE,
        "pick block3\nsay \"put it in there\"\npoint 510 -140 35\nsay \"the second\"\n",
        "qpb",
    );
    has(&s, "? pointing between palette.L7 (40 mm) and palette.L8 (40 mm), both within 60 mm: 1. `putin block3 in palette.L7`, 2. `putin block3 in palette.L8`?");
    assert_eq!(
        queue(&s),
        ["pick block3", "putin block3 in palette.L8"],
        "{}",
        s.out
    );
}

/// Readings no verification passes are not offered: "move block three" is not "move some
/// block to L3" (L3 holds block3), it waits for the place; "stack this on block four" is
/// on block4, not a question about its top slot.
#[test]
fn words_that_name_one_thing_are_no_question() {
    let s = run(
        PALETTE,
        "say \"move block three\"\nclick palette.L10\n",
        "qmb",
    );
    assert!(
        !s.out.contains("\n? ") && !s.out.starts_with("? "),
        "{}",
        s.out
    );
    assert_eq!(queue(&s), ["move block3 to palette.L10"], "{}", s.out);
    let s = run(
        PALETTE,
        "say \"stack this on block four\"\nclick block3\n",
        "qsb",
    );
    assert!(!s.out.contains('?'), "{}", s.out);
    assert_eq!(
        queue(&s),
        ["pick block3; stack block3 on block4"],
        "{}",
        s.out
    );
}

/// N-best readings are pruned by verification too: of "pick up block two" and "pick up
/// block three", only the one that can be executed is queued, and the reply says why the
/// other was passed over.
#[test]
fn n_best_readings_are_pruned_by_verification() {
    let s = run(
        PALETTE,
        "pick block1\nstack block1 on block2\nsay \"pick up block two\" 0.6 | \"pick up block three\" 0.4\n",
        "qnb",
    );
    assert!(!s.out.contains("\n? "), "{}", s.out);
    assert_eq!(
        queue(&s).last().map(String::as_str),
        Some("pick block3"),
        "{}",
        s.out
    );
    has(
        &s,
        "(the only reading that can be executed; passed over: `pick block2`:",
    );
}

/// A point between two blocks is a question listing both (never the nearer by a hair),
/// answered by the reading's number.
#[test]
fn a_point_between_two_objects_is_a_question_answered_by_number() {
    let s = repl(
        PALETTE,
        "",
        Some("tests/repl/point_between_objects.jsonl"),
        "qpo",
    );
    has(&s, "? pointing between block2 (21 mm) and block3 (21 mm), both within 60 mm: 1. `pick block2`, 2. `pick block3`?");
    has(&s, "queue: empty");
    assert_eq!(queue(&s), ["pick block2"], "{}", s.out);
}

/// Two clicks for one role stay a question when verification leaves one reading: it is
/// listed with why the other cannot be executed, and the operator confirms it.
#[test]
fn two_clicks_for_one_role_are_a_question_even_with_one_reading_left() {
    let s = run(
        PALETTE,
        "pick block1\nstack block1 on block2\nclick block2\nclick block3\nsay \"pick up this\"\nqueue\nsay \"one\"\n",
        "q2c1",
    );
    has(&s, "? two clicks for one target: 1. `pick block3`? (cannot be executed: `pick block2`: `pick` requires clear(block2)");
    assert_eq!(
        queue(&s),
        ["pick block1", "stack block1 on block2", "pick block3"],
        "{}",
        s.out
    );
    let asked = s.out.find("? two clicks").unwrap();
    assert!(!s.out[..asked].contains("queued 3"), "{}", s.out);
}

/// A typed statement during an open question is a new command: the question is closed
/// with a reply naming its readings, the statement is handled, and a later answer answers
/// nothing.
#[test]
fn a_typed_statement_supersedes_an_open_question() {
    let s = run(
        PALETTE,
        &format!("{STACKED}move block3 to palette.L10\nsay \"the second\"\n"),
        "q-superseded",
    );
    has(&s, ASKED);
    has(
        &s,
        "(question about `pick block1`, `pick block3`, `pick block4`, `pick block5` dropped: new command)\nqueued 3: move block3 to palette.L10",
    );
    assert_eq!(
        queue(&s),
        [
            "pick block1",
            "stack block1 on block2",
            "move block3 to palette.L10"
        ],
        "{}",
        s.out
    );
}

/// What a typed `stop` drops is said: a command being given, inputs waiting for one, an
/// open question (issue 21, item 6).
#[test]
fn stop_names_what_it_drops() {
    let s = run(
        PALETTE,
        "say \"move\"\nclick block3\nstop\nqueue\n",
        "stop-giving",
    );
    has(
        &s,
        "  (dropped by stop: the command being given)\nstopped (nothing was running)",
    );
    has(&s, "queue: empty");
    let s = run(PALETTE, "click block3\nstop\n", "stop-waiting");
    has(
        &s,
        "  (dropped by stop: 1 click(s), point(s) or gesture(s) waiting for a command)",
    );
    let s = run(
        PALETTE,
        &format!("{STACKED}stop\nsay \"the second\"\n"),
        "stop-question",
    );
    has(&s, ASKED);
    has(
        &s,
        "  (dropped by stop: the question about `pick block1`, `pick block3`, `pick block4`, `pick block5`)",
    );
    assert_eq!(queue(&s).len(), 2, "{}", s.out);
}

/// A very long line is echoed cut in the middle (its start and its end, with how much was
/// cut), and the session goes on; a click no command can use yet is held, and says so.
#[test]
fn a_very_long_line_is_echoed_cut_and_the_session_goes_on() {
    let long = format!(
        "pick {}\nsay \"{}\"\npick block3\n",
        "x".repeat(5000),
        "move ".repeat(2000)
    );
    let s = run(PALETTE, &long, "long-line");
    has(&s, "rejected: pick xxxx");
    has(&s, "characters cut) … xxxx");
    has(&s, "not understood: \"move move");
    has(&s, "queued 1: pick block3");
    let longest = s.out.lines().map(|l| l.chars().count()).max().unwrap_or(0);
    assert!(longest < 600, "a line of {longest} characters:\n{}", s.out);
    let s = run(
        PALETTE,
        "say \"pick up\"\nclick palette.L10\n",
        "pickup-slot",
    );
    has(&s, "(waiting: palette.L10 is held for a command for 10 s)");
}

/// Found by tests/fusion_order.rs: with "stack this on" said whole, the first click went
/// to the slot the grammar expected next (what it is stacked on), not to "this", still
/// waiting; clicks pair with the inputs of their kind in order ("stack on that", which
/// was right, stays so).
#[test]
fn stack_this_on_then_two_clicks_stacks_the_first_on_the_second() {
    for said in ["stack this on", "stack on that"] {
        let s = run(
            PALETTE,
            &format!("say \"{said}\"\nclick block3\nclick block4\n"),
            "stack-this-on",
        );
        assert_eq!(
            queue(&s),
            ["pick block3; stack block3 on block4"],
            "{said}: {}",
            s.out
        );
    }
}

/// "move it here" (and "put it here/there"): "it" is what the gripper holds after the
/// queue, else the object the last command acted on; the place is a click or a point,
/// before the words or after them.
#[test]
fn move_it_here_moves_what_is_held_or_the_last_commands_object() {
    for say in ["move it here", "move it there"] {
        phrase(
            PALETTE,
            "pick block3\n",
            say,
            &["palette.L10"],
            &["pick block3", "putin block3 in palette.L10"],
        );
    }
    for say in [
        "move it here",
        "move it there",
        "put it here",
        "put it there",
    ] {
        phrase(
            PALETTE,
            "move block3 to palette.L10\n",
            say,
            &["palette.L7"],
            &["move block3 to palette.L10", "move block3 to palette.L7"],
        );
    }
    // A point at palette.L10, before or after the words.
    for lines in [
        "pick block3\nsay \"move it here\"\npoint 550 200 30\n",
        "pick block3\npoint 550 200 30\nsay \"move it here\"\n",
    ] {
        let s = run(PALETTE, lines, "move-it-point");
        assert_eq!(
            queue(&s),
            ["pick block3", "putin block3 in palette.L10"],
            "{lines}: {}",
            s.out
        );
    }
    // Nothing held and no command before: there is no "it", and nothing is queued.
    let s = run(
        PALETTE,
        "say \"move it here\"\nclick palette.L10\n",
        "move-it-none",
    );
    assert!(queue(&s).is_empty(), "{}", s.out);
}

/// Words of a new command said during an open question let it lapse, and the reply says
/// so, as for a typed statement; an answer is not a new command.
#[test]
fn a_spoken_command_during_a_question_says_the_question_was_dropped() {
    let s = run(
        PALETTE,
        &format!("{STACKED}say \"move block 3 to palette L10\"\n"),
        "q-spoken-superseded",
    );
    has(
        &s,
        "(question about `pick block1`, `pick block3`, `pick block4`, `pick block5` dropped: new command)\nqueued 3: move block3 to palette.L10",
    );
    let s = run(
        PALETTE,
        &format!("{STACKED}say \"the second\"\n"),
        "q-answered",
    );
    assert!(!s.out.contains("dropped: new command"), "{}", s.out);
    assert_eq!(queue(&s).len(), 3, "{}", s.out);
}

/// The session holds one path memo: executing a queued command takes the clear paths its
/// verification found instead of checking them again (`ROBOTC_MEMO_HITS` prints how many
/// queries the memo answered when the session ends).
#[test]
fn executing_takes_the_paths_verification_found() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_robotc"))
        .args(["repl", PALETTE])
        .env("ROBOTC_MEMO_HITS", "1")
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("robotc runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"move block1 to palette.L10\nexecute\nquit\n")
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(out.contains("done 1/1: move block1 palette.L10"), "{out}");
    let hits: usize = err
        .lines()
        .find_map(|l| l.strip_prefix("path memo: "))
        .and_then(|l| l.strip_suffix(" hits"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no memo count in {err}"));
    // A `move` is two joint paths and four linear moves; the simulator asks for each.
    assert!(hits >= 6, "{hits} hits");
}
