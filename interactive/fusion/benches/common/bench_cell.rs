//! The scene of the fusion benchmark and of the verification profile
//! (`examples/verify_profile.rs`), so that the two measure the same thing: 100 blocks on a
//! 10 × 11 palette (102 objects with the table and the palette), an IRB 140 with the
//! pneumatic gripper. Included by both with `#[path]`.

use robotc_diagnostics::SourceMap;

/// The cell, closing brace included; each user appends its grammar or task.
pub fn cell() -> String {
    let mut s = String::from(
        "cell bench {\n\
         robot arm: abb_irb140 at [0, 0, 0] mm {\n\
         tool gripper: pneumatic_gripper { tcp [0, 0, 130] mm }\n}\n\
         object table: bench at [500, 0, 0] mm { size [600, 800, 20] mm }\n\
         kind block: part { size [30, 30, 30] mm\n mass 50 g\n stackable }\n\
         object palette: misc on table at [0, 0, 20] mm {\n size [500, 600, 10] mm\n\
         slots L grid 10 x 11 pitch 40 mm 55 mm at [0, 0, 10] mm\n}\n",
    );
    for i in 1..=100 {
        s.push_str(&format!("object b{i}: block in palette.L{i}\n"));
    }
    s.push_str("}\n");
    s
}

/// `text` checked symbolically with the standard library, as `bench.robo`; it must have
/// no errors.
pub fn compile(text: &str) -> (robotc_sema::Compilation, SourceMap) {
    let mut map = SourceMap::new();
    let mut files = Vec::new();
    for (name, text) in robotc_sema::STDLIB {
        let id = map.add(*name, *text);
        files.push((id, robotc_syntax::parse(text, id).0, true));
    }
    let id = map.add("bench.robo", text.to_string());
    let (f, d) = robotc_syntax::parse(text, id);
    assert!(d.is_empty(), "{d:?}");
    files.push((id, f, false));
    let refs: Vec<_> = files.iter().map(|(i, f, s)| (*i, f, *s)).collect();
    let c = robotc_sema::check(&refs, &map, &robotc_cell::ShippedCatalog, None);
    let errors: Vec<_> = c.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    (c, map)
}
