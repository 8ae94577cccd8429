//! A fixed verification workload for instruction-count profiling (docs/performance.md,
//! "Multimodal"): the fusion benchmark's scene (100 blocks on a 10 × 11 palette, IRB 140)
//! and its command, `move b50 to palette.L105`, verified geometrically N times
//! (`cargo build --release -p robotc-fusion --example verify_profile`, then
//! `valgrind --tool=callgrind target/release/examples/verify_profile N`; N = 0 measures
//! the set-up alone, to subtract). Instruction counts do not depend on machine load.

use robotc_diagnostics::SourceMap;
use std::hint::black_box;

fn source() -> String {
    let mut s = String::from(
        "cell bench {\n\
         robot arm: abb_irb140 at [0, 0, 0] mm {\n\
         tool gripper: pneumatic_gripper { tcp [0, 0, 130] mm }\n}\n\
         object table: bench at [500, 0, 0] mm { size [600, 800, 20] mm }\n\
         kind block: part { size [30, 30, 30] mm\n mass 50 g\n stackable }\n\
         object palette: misc on table at [0, 0, 20] mm {\n size [500, 500, 10] mm\n\
         slots L grid 10 x 11 pitch 40 mm at [0, 0, 10] mm\n}\n",
    );
    for i in 1..=100 {
        s.push_str(&format!("object b{i}: block in palette.L{i}\n"));
    }
    s.push_str("}\n\ntask t {\n    move b50 to palette.L105\n}\n");
    s
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let mut map = SourceMap::new();
    let mut files = Vec::new();
    for (name, text) in robotc_sema::STDLIB {
        let id = map.add(*name, *text);
        files.push((id, robotc_syntax::parse(text, id).0, true));
    }
    let text = source();
    let id = map.add("bench.robo", text.clone());
    let (f, d) = robotc_syntax::parse(&text, id);
    assert!(d.is_empty(), "{d:?}");
    files.push((id, f, false));
    let refs: Vec<_> = files.iter().map(|(i, f, s)| (*i, f, *s)).collect();
    let c = robotc_sema::check(&refs, &map, &robotc_verify::ShippedCatalog, None);
    assert!(
        c.diagnostics.iter().all(|d| !d.is_error()),
        "{:?}",
        c.diagnostics
    );
    for _ in 0..n {
        let mut ir = c.ir.clone();
        let diags = robotc_verify::verify(&c.program, &map, &mut ir, None);
        assert!(diags.is_empty(), "{diags:?}");
        black_box(ir);
    }
}
