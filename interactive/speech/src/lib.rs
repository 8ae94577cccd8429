//! Speech in: the speech projection of a program's 3MG grammar, written as W3C SRGS 1.0
//! and JSGF for recognisers ([`project`], [`write`]), checked against the recogniser's
//! dictionary ([`dict`]); WAV input ([`wav`]); and, with the `pocketsphinx` feature,
//! offline recognition with Debian's libpocketsphinx ([`decoder`]) whose results become
//! speech events of the multimodal parser ([`events`]).
//!
//! Architecture invariant: the projection is computed from the same grammar graph and
//! scene index the REPL's parser uses, so what the recogniser can hear is what the
//! parser can take; tests/speech.rs checks both directions on sampled sentences.

#[cfg(feature = "pocketsphinx")]
pub mod decoder;
pub mod dict;
pub mod events;
pub mod lts;
pub mod project;
pub mod sentences;
pub mod wav;
pub mod write;

use robotc_diagnostics::{Diagnostic, SourceMap, Span};
use robotc_fusion::graph::{self, GrammarGraph};
use robotc_fusion::lexicon::Lexicon;
use robotc_fusion::referents::SceneIndex;
use robotc_sema::model::Program;
use std::collections::HashMap;

pub use project::SpeechGrammar;

/// Whether this build can recognise speech (the `pocketsphinx` feature).
pub const HAS_RECOGNISER: bool = cfg!(feature = "pocketsphinx");

/// The grammar the REPL uses for a program: its own `grammar` blocks, or the standard
/// English grammar, or a `.3mg` text instead; then the lexicon's verbs. Returns the graph,
/// where each named rule is defined, and the grammar's diagnostics.
pub fn repl_grammar(
    program: &Program,
    map: &mut SourceMap,
    three_mg: Option<(&str, &str)>,
) -> (GrammarGraph, HashMap<String, Span>, Vec<Diagnostic>) {
    let (src, mut diags) = match three_mg {
        Some((name, text)) => {
            let id = map.add(name, text);
            robotc_fusion::threemg::parse(text, id)
        }
        None => (
            robotc_fusion::session::program_grammar(program, map),
            Vec::new(),
        ),
    };
    let spans: HashMap<String, Span> = src
        .rules
        .iter()
        .map(|r| (r.name.name.clone(), r.name.span))
        .collect();
    let (mut g, more) = graph::compile(&src, program);
    diags.extend(more);
    Lexicon::standard()
        .for_program(program)
        .extend_graph(&mut g);
    robotc_fusion::goals::extend_graph(program, &mut g);
    (g, spans, diags)
}

/// The scene index for descriptions (positions do not matter to what can be said).
pub fn scene_words(program: &Program) -> SceneIndex {
    SceneIndex::new(program, &|_| [0.0; 3])
}

/// Projects a grammar graph for speech; `None` with the errors when it cannot be used.
pub fn speech_grammar(
    program: &Program,
    graph: &GrammarGraph,
    spans: &HashMap<String, Span>,
    dict: &dict::Dictionary,
    name: &str,
) -> (Option<SpeechGrammar>, Vec<Diagnostic>) {
    let scene = scene_words(program);
    project::project(&project::Projection {
        program,
        graph,
        scene: &scene,
        dict,
        rule_spans: spans,
        name,
    })
}

/// Output formats of `robotc grammar export`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    Srgs,
    Jsgf,
}

/// The grammar in a format, with the format's own warnings (a wildcard in JSGF).
pub fn render(sg: &SpeechGrammar, format: Format) -> (String, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    match format {
        Format::Srgs => (write::srgs(sg), diags),
        Format::Jsgf => {
            if sg.rules.iter().any(|r| r.name == project::GARBAGE_RULE) {
                diags.push(
                    Diagnostic::warning(
                        robotc_diagnostics::registry::SPEECH_WILDCARD,
                        "JSGF has no wildcard: `*` is written as any word of the grammar, repeated", None
                    )
                    .with_help("SRGS keeps the wildcard (`<ruleref special=\"GARBAGE\"/>`): export with --format srgs where the recogniser takes it"),
                );
            }
            (write::jsgf(sg), diags)
        }
    }
}
