//! A fixed verification workload for instruction-count profiling (docs/performance.md,
//! "Multimodal"): the fusion benchmark's scene (100 blocks on a 10 × 11 palette, IRB 140)
//! and its command, `move b50 to palette.L105`, verified geometrically N times
//! (`cargo build --release -p robotc-fusion --example verify_profile`, then
//! `valgrind --tool=callgrind target/release/examples/verify_profile N`; N = 0 measures
//! the set-up alone, to subtract). Instruction counts do not depend on machine load.

#[path = "../benches/common/bench_cell.rs"]
mod bench_cell;

use std::hint::black_box;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let (c, map) = bench_cell::compile(
        &(bench_cell::cell() + "\ntask t {\n    move b50 to palette.L105\n}\n"),
    );
    for _ in 0..n {
        let mut ir = c.ir.clone();
        let diags = robotc_verify::verify(&c.program, &map, &mut ir, None);
        assert!(diags.is_empty(), "{diags:?}");
        black_box(ir);
    }
}
