//! Multimodal latency (issue 6): a 200-rule grammar, a 100-object scene and 100 live
//! hypotheses.
//!
//! - `event_to_pool`: one click arrives while 100 hypotheses wait after "move"; every
//!   hypothesis takes it (as a pending input) and the pool is pruned and deduplicated.
//! - `last_event_to_queued`: the word that completes one of them arrives; the command is
//!   evaluated, lowered from the world after the queue, verified geometrically from the
//!   queue's last state, and queued.
//!
//! Criterion reports the mean of batches; the per-call p50/p99 are printed too (the
//! issue's goal is on p99).

#[path = "common/bench_cell.rs"]
mod bench_cell;

use criterion::{criterion_group, criterion_main, Criterion};
use robotc_diagnostics::SourceMap;
use robotc_fusion::lexicon::Lexicon;
use robotc_fusion::modality::{Perceived, Reading, Token};
use robotc_fusion::parser::{Context, Outcome, Parser};
use robotc_fusion::referents::SceneIndex;
use robotc_fusion::reply::Reply;
use robotc_fusion::session::{Input, Session};
use robotc_fusion::term::Entity;
use robotc_sema::model::Program;
use robotc_sema::world::World;
use std::time::Instant;

/// The shared scene (100 blocks on a 10 x 11 palette: 102 objects) and a grammar of 200
/// rules: 100 "move WORD_i" rules that all stay alive after "move", and 99 others.
fn source() -> String {
    let mut s = bench_cell::cell();
    s.push_str("\ngrammar big {\n    rule command = <m1>");
    for i in 2..=100 {
        s.push_str(&format!(" | <m{i}>"));
    }
    for i in 1..=99 {
        s.push_str(&format!(" | <p{i}>"));
    }
    s.push('\n');
    for i in 1..=100 {
        s.push_str(&format!(
            "    rule m{i} = \"move\" \"w{i}\" [ \"the\" ] o:select [ \"to\" ] l:select => move(o, l)\n"
        ));
    }
    for i in 1..=99 {
        s.push_str(&format!(
            "    rule p{i} = \"pick\" \"v{i}\" [ \"the\" ] o:select => pick(o)\n"
        ));
    }
    s.push_str("}\n");
    s
}

fn program() -> (Program, SourceMap) {
    let (c, map) = bench_cell::compile(&source());
    (c.program, map)
}

fn speech(text: &str) -> Perceived {
    Perceived {
        modality: "speech".into(),
        readings: vec![Reading {
            tokens: robotc_fusion::modality::words(text),
            confidence: 1.0,
        }],
        utterance: None,
    }
}

fn click(e: Entity) -> Perceived {
    Perceived {
        modality: "select".into(),
        readings: vec![Reading {
            tokens: vec![Token::Entity(e)],
            confidence: 1.0,
        }],
        utterance: None,
    }
}

fn percentiles(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() as f64 - 1.0) * q).round() as usize];
    (at(0.5), at(0.99))
}

fn bench(c: &mut Criterion) {
    let (p, map) = program();
    assert!(p.objects.len() >= 100);
    // Event -> pool, on the parser alone.
    let src = robotc_fusion::graph::from_native(&p.grammars);
    let (g, diags) = robotc_fusion::graph::compile(&src, &p);
    assert!(diags.iter().all(|d| !d.is_error()), "{diags:?}");
    let rules = g.rules.iter().filter(|r| !r.anonymous).count();
    assert!(rules >= 200, "{rules} rules");
    let lexicon = Lexicon::default();
    let world = World::initial(&p);
    let scene = SceneIndex::new(&p, &|_| [0.0; 3]);
    let cx = Context {
        program: &p,
        world: &world,
        scene: &scene,
        lexicon: &lexicon,
        last_object: None,
    };
    let mut parser = Parser::new(g);
    let b50 = Entity::Object(p.object_named("b50").unwrap());
    let free = Entity::Slot(
        (0..p.slots.len())
            .find(|s| p.slot_path(*s) == "palette.L105")
            .unwrap(),
    );
    assert!(matches!(
        parser.feed(0.0, &speech("move"), &cx),
        Outcome::Listening { .. }
    ));
    let live = parser.pool_len();
    assert!(live >= 100, "{live} live hypotheses");
    parser.feed(0.5, &click(b50), &cx);
    let before = parser.snapshot();
    let slot_click = click(free);
    let mut samples = Vec::new();
    for _ in 0..2000 {
        parser.restore(before.clone());
        let t = Instant::now();
        let o = parser.feed(1.0, &slot_click, &cx);
        samples.push(t.elapsed().as_secs_f64() * 1e6);
        assert!(matches!(o, Outcome::Listening { .. }));
    }
    let (p50, p99) = percentiles(samples);
    println!("event_to_pool: {live} live hypotheses, per call p50 {p50:.1} µs, p99 {p99:.1} µs");
    c.bench_function("event_to_pool", |b| {
        b.iter_batched(
            || before.clone(),
            |s| {
                parser.restore(s);
                parser.feed(1.0, &slot_click, &cx)
            },
            criterion::BatchSize::SmallInput,
        )
    });

    // Last event -> verified command queued, through the session.
    let mut session = Session::new(p.clone(), map, None).expect("a session");
    // Some commands already queued: the new one is verified after them.
    for line in ["move b1 to palette.L101", "move b2 to palette.L102"] {
        let out = session.input(0.0, Input::Line(line.into()));
        assert!(matches!(out[0], Reply::Queued { .. }), "{out:?}");
    }
    for l in ["say move", "click b50", "click palette.L105"] {
        session.input(0.2, Input::Line(l.into()));
    }
    let ready = session.parser.snapshot();
    let mut samples = Vec::new();
    for _ in 0..200 {
        session.parser.restore(ready.clone());
        let t = Instant::now();
        let out = session.input(1.0, Input::Line("say w7".into()));
        samples.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(
            out.iter()
                .any(|r| r.text().starts_with("queued 3: move b50")),
            "{out:?}"
        );
        session.input(1.0, Input::Line("undo".into()));
    }
    let (p50, p99) = percentiles(samples);
    println!("last_event_to_queued: per call p50 {p50:.2} ms, p99 {p99:.2} ms");
    // The same command typed as a statement: lowering and verification without fusion,
    // and the parser's share alone (the fused command before the session takes it).
    let mut samples = Vec::new();
    for _ in 0..100 {
        let t = Instant::now();
        let out = session.input(1.0, Input::Line("move b50 to palette.L105".into()));
        samples.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(
            matches!(out[0], Reply::Queued { position: 3, .. }),
            "{out:?}"
        );
        session.input(1.0, Input::Line("undo".into()));
    }
    let (s50, s99) = percentiles(samples);
    println!("statement_to_queued (no fusion): per call p50 {s50:.2} ms, p99 {s99:.2} ms");
    c.bench_function("last_event_to_queued", |b| {
        b.iter(|| {
            session.parser.restore(ready.clone());
            let out = session.input(1.0, Input::Line("say w7".into()));
            session.input(1.0, Input::Line("undo".into()));
            out
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50);
    targets = bench
}
criterion_main!(benches);
