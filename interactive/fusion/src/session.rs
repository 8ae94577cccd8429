//! The REPL's engine: one session over a checked program. Lines and events come in with
//! their time (s); replies go out as text lines. It holds the command queue (each entry
//! verified, symbolically and geometrically, against the world the entries before it
//! leave), undo, execution in the interpreter with simulated time, and code generation.
//!
//! Architecture invariant: the engine is pure — no clock, no terminal, no files. Time comes
//! in with every call, so a session replayed from the same timestamped inputs gives the
//! same replies. The CLI (`src/repl.rs`) supplies wall-clock time for typed lines and the
//! events' own `t` for `--events`.

use crate::graph::{self, GrammarGraph, Role};
use crate::lexicon::Lexicon;
use crate::modality::{Perceived, Reading, Token, Utterance};
use crate::parser::{show, Arg, Ask, Context, Effect, Outcome, Parser};
use crate::referents::SceneIndex;
use crate::reply::{Reply, COMMAND_FILE};
use crate::term::Entity;
use robotc_diagnostics::{Diagnostic, SourceMap, Span};
use robotc_sema::ir::{next_test, Motion, Step, TaskIr, Test};
use robotc_sema::model::Parent;
use robotc_sema::model::{Program, Task};
use robotc_sema::world::{Loc, World};
use robotc_syntax::ast;
use robotc_verify::incremental::{Incremental, VerifyState};
use serde_json::{json, Value};
use std::sync::Arc;

/// One verified command in the queue.
#[derive(Clone)]
pub struct Queued {
    pub text: String,
    steps: Vec<Step>,
    state: VerifyState,
    world: Arc<World>,
    /// The inputs a command with branches reads (`if part_good`): its steps are the path
    /// they select, so they may not change while it is queued.
    reads: Vec<robotc_sema::model::SignalId>,
}

struct Timed {
    cmd: usize,
    step: usize,
    motion: usize,
    end: f64,
}

/// An execution in progress, in simulated time.
struct Run {
    batch: Vec<Queued>,
    timeline: Vec<Timed>,
    done_motions: usize,
    done_steps: usize,
}

/// A queued or running command as viewers see it: its text and its verified steps.
pub type CommandSteps<'a> = (&'a str, &'a [Step]);

/// Inputs the session takes: a typed line or an event object.
#[derive(Clone, Debug)]
pub enum Input {
    Line(String),
    Event(Value),
}

pub struct Session {
    pub program: Program,
    pub map: SourceMap,
    pub parser: Parser,
    pub lexicon: Lexicon,
    verifier: Incremental,
    robot_model: String,
    world: Arc<World>,
    state: VerifyState,
    queue: Vec<Queued>,
    /// Every step executed so far, for viewers.
    history: Vec<Step>,
    /// Where the interpreter left the machine after the last execution (`None` before
    /// the first): the next execution continues from it.
    machine: Option<robotc_runtime::Resume>,
    run: Option<Run>,
    waiting: Vec<(f64, Input)>,
    lines: usize,
    scene: Option<SceneIndex>,
    partial: Option<String>,
    /// What the last partial speech result would queue were it final (its words and the
    /// command's text): the final result queues it, or drops it with a reply.
    prepared: Option<(String, String)>,
    utterances: usize,
    /// Words of a command not yet complete were said (for what a `stop` drops).
    giving: bool,
    /// The cell's inputs as `input NAME on|off` set them (all off at the start), by signal.
    inputs: Vec<bool>,
    /// The lines of a statement whose braces are still open (`if part_good {`), and how
    /// many are.
    block: Option<(String, i64)>,
    pub quit: bool,
    /// Wall time spent lowering and verifying commands (`statement`), for `repl
    /// --timings`: a measurement only, no reply depends on it.
    verifying: std::time::Duration,
    /// Diagnostics of the grammar in use (warnings of a loaded `.3mg`, say).
    pub grammar_diagnostics: Vec<Diagnostic>,
}

/// The grammar a program is commanded with: its own `grammar` blocks, or — for programs
/// without one — the standard English grammar (its source added to `map`). The one
/// choice, used by the session and by the speech exporter.
pub fn program_grammar(program: &Program, map: &mut SourceMap) -> graph::GrammarSrc {
    if program.grammars.iter().any(|g| !g.rules.is_empty()) {
        graph::from_native(&program.grammars)
    } else {
        graph::from_native(&std_english(map))
    }
}

/// The standard English grammar's source, for programs without a grammar.
fn std_english(map: &mut SourceMap) -> Vec<ast::GrammarDecl> {
    let Some((_, name, text)) = robotc_sema::STD_MODULES
        .iter()
        .find(|(n, _, _)| *n == "english")
    else {
        return Vec::new();
    };
    let id = map.add(*name, *text);
    let (file, _) = robotc_syntax::parse(text, id);
    file.items
        .into_iter()
        .filter_map(|i| match i {
            ast::Item::Grammar(g) => Some(g),
            _ => None,
        })
        .collect()
}

impl Session {
    /// A session over a checked program (no errors) and its sources. Programs without a
    /// grammar get the standard English one.
    pub fn new(
        program: Program,
        mut map: SourceMap,
        robot: Option<&str>,
    ) -> Result<Session, robotc_cell::RobotError> {
        let verifier = Incremental::new(&program, robot)?;
        let robot_model = robot
            .map(String::from)
            .or_else(|| program.robots.first().map(|r| r.model.clone()))
            .unwrap_or_default();
        let world = Arc::new(World::initial(&program));
        let state = verifier.start(&program, &world);
        let src = program_grammar(&program, &mut map);
        let (g, diags) = graph::compile(&src, &program);
        let lexicon = Lexicon::standard().for_program(&program);
        let mut s = Session {
            parser: Parser::new(GrammarGraph::default()),
            lexicon,
            verifier,
            robot_model,
            world,
            state,
            queue: Vec::new(),
            history: Vec::new(),
            machine: None,
            run: None,
            waiting: Vec::new(),
            lines: 0,
            scene: None,
            partial: None,
            prepared: None,
            utterances: 0,
            giving: false,
            inputs: vec![false; program.signals.len()],
            block: None,
            quit: false,
            verifying: std::time::Duration::ZERO,
            grammar_diagnostics: diags,
            program,
            map,
        };
        s.use_graph(g);
        Ok(s)
    }

    fn use_graph(&mut self, mut g: GrammarGraph) {
        self.lexicon.extend_graph(&mut g);
        crate::goals::extend_graph(&self.program, &mut g);
        let window = self.parser.window_s;
        self.parser = Parser::new(g);
        self.parser.window_s = window;
    }

    /// Replaces the grammar with a `.3mg` text. Errors keep the old grammar.
    pub fn load_3mg(&mut self, name: &str, text: &str) -> Vec<Diagnostic> {
        let id = self.map.add(name, text);
        let (src, mut diags) = crate::threemg::parse(text, id);
        let (g, more) = graph::compile(&src, &self.program);
        diags.extend(more);
        if !diags.iter().any(|d| d.is_error()) {
            self.use_graph(g);
        }
        self.grammar_diagnostics = diags.clone();
        diags
    }

    pub fn queue_len(&self) -> usize {
        self.queue.len()
    }

    pub fn queue_texts(&self) -> Vec<String> {
        self.queue.iter().map(|q| q.text.clone()).collect()
    }

    pub fn is_running(&self) -> bool {
        self.run.is_some()
    }

    /// The queue for viewers: each command's text and its verified steps, in order.
    pub fn queued(&self) -> Vec<CommandSteps<'_>> {
        self.queue
            .iter()
            .map(|q| (q.text.as_str(), q.steps.as_slice()))
            .collect()
    }

    /// Every step executed so far, in order, for viewers.
    pub fn history(&self) -> &[Step] {
        &self.history
    }

    /// The batch being executed (each command's text and steps) and the session time its
    /// last motion ends at, for viewers.
    pub fn running(&self) -> Option<(Vec<CommandSteps<'_>>, f64)> {
        let r = self.run.as_ref()?;
        let end = r.timeline.last().map_or(0.0, |m| m.end);
        Some((
            r.batch
                .iter()
                .map(|q| (q.text.as_str(), q.steps.as_slice()))
                .collect(),
            end,
        ))
    }

    /// Where the interpreter left the machine after the last execution (`None` before the
    /// first): the next execution continues from it.
    pub fn machine(&self) -> Option<&robotc_runtime::Resume> {
        self.machine.as_ref()
    }

    /// The world as executed so far.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world as it will be after the queue.
    pub fn predicted_world(&self) -> &World {
        self.queue.last().map(|q| &*q.world).unwrap_or(&self.world)
    }

    fn predicted_state(&self) -> &VerifyState {
        self.queue.last().map(|q| &q.state).unwrap_or(&self.state)
    }

    /// Names for completion: objects, slots, skills, tasks and the REPL's own words.
    pub fn completions(&self) -> Vec<String> {
        let p = &self.program;
        let mut v: Vec<String> = p.objects.iter().map(|o| o.name.clone()).collect();
        v.extend((0..p.slots.len()).map(|s| p.slot_path(s)));
        v.extend(p.skills.iter().map(|s| s.name.clone()));
        v.extend(p.tasks.iter().map(|t| t.name.clone()));
        v.extend(
            [
                "say", "partial", "click", "point", "gesture", "intent", "queue", "undo", "world",
                "execute", "quit", "help", "grammar", "window", "input",
            ]
            .map(String::from),
        );
        v
    }

    /// The world and queue as JSON (`--world-out`).
    pub fn world_json(&self) -> Value {
        let p = &self.program;
        let w = &self.world;
        let mut objects = serde_json::Map::new();
        for (i, o) in p.objects.iter().enumerate() {
            let parent = match w.loc[i] {
                Loc::Fixed => match o.parent {
                    Parent::World => "world".to_string(),
                    Parent::Object(x) => p.objects[x].name.clone(),
                    Parent::Slot(s) => p.slot_path(s),
                },
                Loc::Slot(s) => p.slot_path(s),
                Loc::On(x) => p.objects[x].name.clone(),
                Loc::Region(r) => p.regions[r].name.clone(),
                Loc::Held => "gripper".to_string(),
                Loc::Handed(Some(h)) => p.objects[h].name.clone(),
                Loc::Handed(None) => "operator".to_string(),
                Loc::Absent => "absent".to_string(),
            };
            objects.insert(o.name.clone(), json!({ "parent": parent }));
        }
        // The fact lines of the world's text form (the others are `name: location`).
        let facts: Vec<String> = robotc_sema::print::world(p, w)
            .into_iter()
            .filter(|l| !l.contains(": "))
            .collect();
        json!({
            "objects": objects,
            "holding": w.holding.map(|h| p.objects[h].name.clone()),
            "facts": facts,
            "queue": self.queue_texts(),
        })
    }

    /// How the things of the world after the queue can be spoken of and pointed at (their
    /// words, positions and sizes), as the parser resolves inputs against it.
    pub fn scene(&mut self) -> &SceneIndex {
        if self.scene.is_none() {
            let st = self.predicted_state().clone();
            let p = &self.program;
            let mut idx = SceneIndex::new(p, &|e| match e {
                Entity::Object(o) => st.object_position(o),
                Entity::Slot(s) => st.slot_position(p, s),
            });
            // What each thing stands on, for pointing (a thing wins over what it stands on).
            let w = self.predicted_world();
            for x in &mut idx.entries {
                x.on = support(p, w, x.entity);
            }
            self.scene = Some(idx);
        }
        self.scene.get_or_insert_with(SceneIndex::default)
    }

    /// When the next motion of a running execution ends (for the CLI's timer).
    pub fn next_deadline(&self) -> Option<f64> {
        let r = self.run.as_ref()?;
        r.timeline.get(r.done_motions).map(|m| m.end)
    }

    /// Takes one input at time `t` and returns the reply lines.
    pub fn input(&mut self, t: f64, input: Input) -> Vec<Reply> {
        let mut out = self.advance(t);
        if self.run.is_some() {
            if is_stop(&input) {
                out.extend(self.halt(t));
            } else if is_query(&input) {
                // Looking does not change anything: answered at once.
                out.extend(self.take(t, input));
            } else {
                self.waiting.push((t, input));
            }
            return out;
        }
        out.extend(self.take(t, input));
        out
    }

    /// Lets simulated time pass to `t`: motions that end by then are done; a run that ends
    /// is reported, and the inputs that waited for it are taken.
    pub fn advance(&mut self, t: f64) -> Vec<Reply> {
        let mut out = Vec::new();
        let Some(run) = &mut self.run else {
            return out;
        };
        while run.done_motions < run.timeline.len() && run.timeline[run.done_motions].end <= t {
            run.done_motions += 1;
        }
        let steps_done = if run.done_motions == run.timeline.len() {
            usize::MAX
        } else {
            let m = &run.timeline[run.done_motions];
            run.batch[..m.cmd]
                .iter()
                .map(|q| q.steps.len())
                .sum::<usize>()
                + m.step
        };
        let total: usize = run.batch.iter().map(|q| q.steps.len()).sum();
        while run.done_steps < steps_done.min(total) {
            run.done_steps += 1;
            let (c, s) = locate(&run.batch, run.done_steps - 1);
            let step = &run.batch[c].steps[s];
            out.push(Reply::Progress {
                done: run.done_steps,
                total,
                step: step_text(&self.program, step),
            });
        }
        if run.done_motions == run.timeline.len() {
            out.extend(self.finish_run(None));
            let waiting = std::mem::take(&mut self.waiting);
            for (wt, i) in waiting {
                out.extend(self.input(wt.max(t.min(f64::MAX)), i));
            }
        }
        out
    }

    /// Runs whatever is running to its end (the input has ended).
    pub fn finish(&mut self) -> Vec<Reply> {
        let mut out = Vec::new();
        // Inputs that waited for a run may start another one: run until all is done.
        while let Some(end) = self
            .run
            .as_ref()
            .map(|r| r.timeline.last().map_or(0.0, |m| m.end))
        {
            out.extend(self.advance(end));
        }
        out
    }

    fn take(&mut self, t: f64, input: Input) -> Vec<Reply> {
        // The fusion window applies first: a refusal held for words that did not come
        // within it is given now, whatever the input is.
        self.parser.expire(t);
        let mut out: Vec<Reply> = self
            .parser
            .take_held_refusal()
            .map(|reason| Reply::Refused { reason })
            .into_iter()
            .collect();
        out.extend(match input {
            Input::Line(l) => self.line(t, &l),
            Input::Event(v) => self.event(t, &v),
        });
        out
    }

    fn line(&mut self, t: f64, line: &str) -> Vec<Reply> {
        let line = line.trim();
        // A block's lines go on until its braces close: then it is one statement.
        if let Some((mut text, open)) = self.block.take() {
            text.push('\n');
            text.push_str(line);
            return match open + open_braces(line) {
                n if n > 0 => {
                    self.block = Some((text, n));
                    vec![Reply::info(block_open(n))]
                }
                _ => self.statement(&text),
            };
        }
        if line.is_empty() || line.starts_with('#') || line.starts_with("//") {
            return vec![];
        }
        let (head, rest) = match line.split_once(char::is_whitespace) {
            Some((h, r)) => (h, r.trim()),
            None => (line, ""),
        };
        match head {
            "say" | "partial" => match parse_say(rest) {
                Ok(readings) => {
                    let utterance = if head == "partial" {
                        let id = self.partial.get_or_insert_with(|| {
                            self.utterances += 1;
                            format!("repl-{}", self.utterances)
                        });
                        Some(Utterance {
                            id: id.clone(),
                            is_final: false,
                        })
                    } else {
                        self.partial
                            .take()
                            .map(|id| Utterance { id, is_final: true })
                    };
                    let p = Perceived {
                        modality: "speech".into(),
                        readings,
                        utterance,
                    };
                    self.perceived(t, p)
                }
                Err(e) => vec![Reply::error(e)],
            },
            "click" | "select" => self.event(t, &json!({"modality": "select", "target": rest})),
            "point" => {
                let nums: Vec<&str> = rest
                    .split(|c: char| c.is_whitespace() || c == ',')
                    .filter(|s| !s.is_empty())
                    .collect();
                let vals: Vec<f64> = nums.iter().filter_map(|n| n.parse().ok()).collect();
                if nums.len() != 3 || vals.len() != 3 {
                    return vec![Reply::error(
                        "write `point X Y Z` in mm, e.g. `point 450 -120 20`",
                    )];
                }
                self.event(
                    t,
                    &json!({"modality": "point", "x": vals[0], "y": vals[1], "z": vals[2]}),
                )
            }
            "gesture" => self.event(t, &json!({"modality": "gesture", "name": rest})),
            "intent" => match serde_json::from_str::<Value>(rest) {
                Ok(mut v) => {
                    if let Value::Object(m) = &mut v {
                        m.insert("modality".into(), json!("intent"));
                    }
                    self.event(t, &v)
                }
                Err(e) => vec![Reply::error(format!("the intent is not JSON: {e}"))],
            },
            "queue" => {
                if self.queue.is_empty() {
                    vec![Reply::info("queue: empty")]
                } else {
                    self.queue
                        .iter()
                        .enumerate()
                        .map(|(i, q)| Reply::info(format!("  {}. {}", i + 1, q.text)))
                        .collect()
                }
            }
            "undo" => self.undo(),
            "world" => self.world_lines(),
            "execute" | "run" => self.execute(t, rest),
            "stop" => self.control(t, "stop"),
            "quit" | "exit" => {
                self.quit = true;
                vec![]
            }
            "help" => vec![Reply::info(HELP)],
            "window" => match rest.parse::<f64>() {
                Ok(w) if w > 0.0 && w.is_finite() => {
                    self.parser.window_s = w;
                    vec![Reply::info(format!("fusion window: {w} s"))]
                }
                _ => vec![Reply::error("write `window SECONDS`, e.g. `window 8`")],
            },
            "grammar" => vec![Reply::error(
                "`grammar FILE` is read by the REPL front end (it needs the file system)",
            )],
            "input" => self.set_input(rest),
            _ => match (self.typed_answer(line), open_braces(line)) {
                (Some(answer), _) => self.perceived(t, answer),
                (None, n) => {
                    // A typed statement is a new command: it supersedes an open question.
                    let mut out = self.drop_question();
                    if n > 0 {
                        self.block = Some((line.to_string(), n));
                        out.push(Reply::info(block_open(n)));
                    } else {
                        out.extend(self.statement(line));
                    }
                    out
                }
            },
        }
    }

    /// What "it" is when the gripper holds nothing: the object the last command acted on
    /// (the last queued one's last step, else the last executed step).
    fn last_object(&self) -> Option<usize> {
        let step = match self.queue.last() {
            Some(q) => q.steps.last(),
            None => self.history.last(),
        }?;
        step.args.iter().find_map(|a| match a {
            robotc_sema::ir::Value::Object(o) => Some(*o),
            _ => None,
        })
    }

    /// Closes the open question, if any, with a reply naming its readings: a new command
    /// supersedes it.
    fn drop_question(&mut self) -> Vec<Reply> {
        let readings = self.parser.drop_question();
        if readings.is_empty() {
            return Vec::new();
        }
        vec![self.question_dropped(&readings)]
    }

    /// The reply that a new command closed the question offering `readings`.
    fn question_dropped(&self, readings: &[Vec<Effect>]) -> Reply {
        let listed: Vec<String> = readings
            .iter()
            .map(|c| format!("`{}`", self.effects_text(c)))
            .collect();
        Reply::info(format!(
            "  (question about {} dropped: new command)",
            listed.join(", ")
        ))
    }

    /// A typed line that answers the open question (`2`, `the second`, `block4`), or names
    /// what it did not list, as the words it would be said as.
    /// What the parser reads an input against: the scene and the world after the queue,
    /// and what "it" is. Copies, as the parser is borrowed mutably beside them.
    fn reading_state(&mut self) -> (SceneIndex, World, Option<usize>) {
        self.scene();
        let scene = self.scene.clone().unwrap_or_default();
        (scene, self.predicted_world().clone(), self.last_object())
    }

    fn typed_answer(&mut self, line: &str) -> Option<Perceived> {
        if !self.parser.is_asking() {
            return None;
        }
        let readings = parse_say(line).ok()?;
        let p = Perceived {
            modality: "speech".into(),
            readings,
            utterance: None,
        };
        let (scene, world, last_object) = self.reading_state();
        let cx = Context {
            program: &self.program,
            world: &world,
            scene: &scene,
            lexicon: &self.lexicon,
            last_object,
        };
        self.parser.answers(&p, &cx).then_some(p)
    }

    /// `input` lists the cell's inputs with their values; `input NAME on|off` sets one.
    /// An input that a queued command's branch reads keeps its value until the command
    /// is executed or undone: the command's steps are the path it selects.
    fn set_input(&mut self, rest: &str) -> Vec<Reply> {
        let p = &self.program;
        let inputs: Vec<usize> = (0..p.signals.len())
            .filter(|&s| !p.signals[s].output)
            .collect();
        let words: Vec<&str> = rest.split_whitespace().collect();
        let value = match words.as_slice() {
            [] if inputs.is_empty() => return vec![Reply::info("the cell has no inputs")],
            [] => {
                let listed: Vec<String> = inputs
                    .iter()
                    .map(|&s| format!("{} {}", p.signals[s].name, on_off(self.inputs[s])))
                    .collect();
                return vec![Reply::info(format!("inputs: {}", listed.join(", ")))];
            }
            [_, "on" | "true" | "1"] => true,
            [_, "off" | "false" | "0"] => false,
            _ => return vec![Reply::error("write `input NAME on` or `input NAME off`")],
        };
        let name = words[0];
        let Some(sid) = p.signal_named(name) else {
            let names: Vec<&str> = inputs.iter().map(|&s| p.signals[s].name.as_str()).collect();
            let mut msg = format!("the cell has no input `{name}`");
            match robotc_diagnostics::suggest::did_you_mean(name, names.iter().copied()) {
                Some(m) => msg += &format!(": did you mean `{m}`?"),
                None if names.is_empty() => msg += " (it has none)",
                None => msg += &format!(" (its inputs: {})", names.join(", ")),
            }
            return vec![Reply::error(msg)];
        };
        if p.signals[sid].output {
            return vec![Reply::error(format!(
                "`{name}` is an output of the cell ({}): the program sets it",
                p.signals[sid].declared()
            ))];
        }
        if self.inputs[sid] != value {
            if let Some((i, q)) = self
                .queue
                .iter()
                .enumerate()
                .find(|(_, q)| q.reads.contains(&sid))
            {
                return vec![Reply::error(format!(
                    "`{name}` decides queued command {} (`{}`), verified for it {}: execute or undo that command first",
                    i + 1,
                    q.text,
                    on_off(self.inputs[sid])
                ))];
            }
        }
        self.inputs[sid] = value;
        vec![Reply::info(format!("input {name}: {}", on_off(value)))]
    }

    fn event(&mut self, t: f64, v: &Value) -> Vec<Reply> {
        let Some(modality) = v.get("modality").and_then(Value::as_str) else {
            return vec![Reply::error("an event needs a \"modality\"")];
        };
        match modality {
            "command" => {
                let line = v.get("line").and_then(Value::as_str).unwrap_or("");
                return self.line(t, line);
            }
            "statement" => {
                let text = v.get("text").and_then(Value::as_str).unwrap_or("");
                return self.statement(text);
            }
            _ => {}
        }
        self.scene();
        let scene = self.scene.clone().unwrap_or_default();
        if modality == "point" {
            return self.point(t, v, &scene);
        }
        let Some(parser) = self.parser.modalities.get(modality) else {
            let known: Vec<&str> = self
                .parser
                .modalities
                .parsers
                .iter()
                .map(|p| p.name())
                .collect();
            return vec![Reply::error(format!(
                "unknown modality `{modality}` (known: {}, command, statement)",
                known.join(", ")
            ))];
        };
        match parser.parse(v, &scene) {
            Ok(p) => self.perceived(t, p),
            Err(e) => vec![Reply::error(format!("{modality}: {e}"))],
        }
    }

    /// A point is kept raw, the things near it with their distances, and resolved by the
    /// role of the input it fills when it is placed (docs/repl.md, *Pointing*;
    /// [`crate::parser::by_role`]): by the role, not by when it came. The reply names what
    /// it is at: as placed, or — waiting for a command — the nearest thing.
    fn point(&mut self, t: f64, v: &Value, scene: &SceneIndex) -> Vec<Reply> {
        use crate::modality::{nothing_near, point_location, PointedAt, POINT_TOLERANCE_M};
        let tol = POINT_TOLERANCE_M;
        let at = match point_location(v) {
            Ok(a) => a,
            Err(e) => return vec![Reply::error(format!("point: {e}"))],
        };
        let Some(pointed) = PointedAt::new(scene, at, tol) else {
            return vec![Reply::error(format!("point: {}", nothing_near(at, tol)))];
        };
        let input = Perceived {
            modality: "point".into(),
            readings: vec![Reading {
                tokens: vec![Token::Point(pointed.clone())],
                confidence: 1.0,
            }],
            utterance: None,
        };
        // The things of the question open before it: a point at one of them answers it.
        let asked = self.parser.question_things();
        let replies = self.perceived(t, input);
        let mm = |d: f64| format!("{:.0} mm", d * 1000.0);
        // A question (two things about as near, or the answer to one) says it all.
        if replies.iter().any(|r| matches!(r, Reply::Question { .. })) {
            return replies;
        }
        let answered = || {
            let queued = replies.iter().any(|r| matches!(r, Reply::Queued { .. }));
            pointed
                .near
                .iter()
                .find(|(e, _)| queued && asked.contains(e))
                .map(|(e, _)| *e)
        };
        let placed = self.parser.last_point_placed().or_else(answered);
        let e = placed.unwrap_or(pointed.nearest);
        let d = pointed.distance(e).unwrap_or(0.0);
        let mut note = format!(
            "  (pointing at {}: {} from it, within the tolerance of {}",
            scene.name(e),
            mm(d),
            mm(tol)
        );
        if placed.is_none() {
            // Waiting: another thing as near may be what a command wants.
            if let Some((b, db)) = pointed
                .near
                .iter()
                .find(|(x, db)| *x != e && db - d < crate::parser::POINT_MARGIN_M)
            {
                note.push_str(&format!("; {} is as near, {}", scene.name(*b), mm(*db)));
            }
        }
        note.push(')');
        let mut out = vec![Reply::info(note)];
        out.extend(replies);
        out
    }

    fn perceived(&mut self, t: f64, p: Perceived) -> Vec<Reply> {
        let (scene, world, last_object) = self.reading_state();
        let cx = Context {
            program: &self.program,
            world: &world,
            scene: &scene,
            lexicon: &self.lexicon,
            last_object,
        };
        let modality = p.modality.clone();
        let said: Option<String> = p.readings.first().map(|r| {
            r.tokens
                .iter()
                .map(|t| match t {
                    Token::Word(w) => w.clone(),
                    Token::Entity(e) => scene.name(*e),
                    Token::Point(p) => scene.name(p.nearest),
                    Token::Symbol(s) => s.clone(),
                    Token::Command(_) => "a command".into(),
                })
                .collect::<Vec<_>>()
                .join(" ")
        });
        let partial = p.utterance.as_ref().is_some_and(|u| !u.is_final);
        // The question open before this input (the window applied first: a question the
        // window closes lapses with it, not with the input).
        self.parser.expire(t);
        let asked = self.parser.question_readings();
        let outcome = self.parser.feed(t, &p, &cx);
        // Words of a new command let the question lapse: said, as for a typed statement.
        let superseded = !asked.is_empty()
            && !self.parser.is_asking()
            && !matches!(&outcome, Outcome::Command(c) if asked.contains(c));
        let (gone, command_gone) = self.parser.take_expired();
        self.giving = match &outcome {
            Outcome::Listening { .. } => (self.giving && !command_gone) || modality == "speech",
            _ => false,
        };
        let dropped = self.parser.take_dropped();
        let window = self.parser.window_s;
        let max_loose = self.parser.max_loose;
        let input_name = |m: &str, tok: &Token| {
            let m = match m {
                "select" => "click",
                "point" => "pointing",
                other => other,
            };
            match tok {
                Token::Entity(e) => format!("the {m} at {}", scene.name(*e)),
                Token::Point(p) => format!("the {m} at {}", scene.name(p.nearest)),
                Token::Symbol(s) => format!("the {m} `{s}`"),
                Token::Word(w) => format!("\"{w}\""),
                Token::Command(_) => "a command".into(),
            }
        };
        let mut expired: Vec<Reply> = gone
            .iter()
            .map(|(m, tok)| {
                Reply::info(format!(
                    "  (expired: {}, older than the fusion window of {window} s)",
                    input_name(m, tok)
                ))
            })
            .collect();
        expired.extend(dropped.iter().map(|(m, tok)| {
            Reply::info(format!(
                "  (dropped: {}, the oldest of more than {max_loose} inputs waiting for a command)",
                input_name(m, tok)
            ))
        }));
        if command_gone {
            expired.push(Reply::info(format!(
                "  (expired: the command being given, older than the fusion window of {window} s)"
            )));
        }
        // A refusal held while more words could come: nothing more came.
        if let Some(reason) = self.parser.take_held_refusal() {
            expired.push(Reply::Refused { reason });
        }
        let text = match &outcome {
            Outcome::Command(effects) => show(effects, &cx),
            _ => String::new(),
        };
        let mut replies = expired;
        if superseded {
            replies.push(self.question_dropped(&asked));
        }
        if partial {
            // A partial result may prepare a command — what its words would queue were
            // they final — but never queues it: only the final result does.
            let mut prepared = None;
            if matches!(outcome, Outcome::Listening { hint: None, .. }) {
                let before = self.parser.snapshot();
                let mut as_final = p.clone();
                if let Some(u) = &mut as_final.utterance {
                    u.is_final = true;
                }
                if let Outcome::Command(effects) = self.parser.feed(t, &as_final, &cx) {
                    prepared = Some(self.effects_text(&effects));
                }
                self.parser.restore(before);
                let _ = (self.parser.take_expired(), self.parser.take_dropped());
            }
            let said = said.unwrap_or_default();
            self.prepared = prepared.clone().map(|c| (said.clone(), c));
            if !matches!(outcome, Outcome::Listening { hint: None, .. }) {
                replies.extend(self.outcome_replies(t, outcome, &text, modality, Some(said)));
            } else if let Some(c) = prepared {
                replies.push(Reply::info(format!(
                    "  (partial: \"{said}\" prepares `{c}`; only the final result queues it)"
                )));
            } else {
                replies.push(Reply::info(format!(
                    "  (partial: \"{said}\"; waiting for the final result)"
                )));
            }
            return replies;
        }
        // The final result wins over what a partial one prepared.
        let prepared = if modality == "speech" {
            self.prepared.take()
        } else {
            None
        };
        let final_text = match &outcome {
            Outcome::Command(effects) => self.effects_text(effects),
            _ => String::new(),
        };
        let confirmed = prepared.as_ref().is_some_and(|(_, c)| *c == final_text);
        let final_said = said.clone().unwrap_or_default();
        replies.extend(self.outcome_replies(t, outcome, &text, modality, said));
        if let Some((psaid, c)) = prepared.filter(|_| !confirmed) {
            replies.push(Reply::info(format!(
                "  (dropped: `{c}`, prepared by the partial result \"{psaid}\": the final result \"{final_said}\" says otherwise)"
            )));
        }
        replies
    }

    /// The replies to what the parser made of an input.
    fn outcome_replies(
        &mut self,
        t: f64,
        outcome: Outcome,
        text: &str,
        modality: String,
        said: Option<String>,
    ) -> Vec<Reply> {
        match outcome {
            Outcome::Listening {
                hint: Some(text), ..
            } => vec![Reply::Question { text }],
            // Every input gets a reply: what it waits for (docs/repl.md, "Replies").
            Outcome::Listening { hint: None, .. } => {
                let window = self.parser.window_s;
                let said = said.unwrap_or_default();
                // Only the clicks or points of deictic words are missing: name them.
                let deictics = self.parser.waiting_for();
                if !deictics.is_empty() {
                    let role = |r: Role| match r {
                        Role::Object => "an object",
                        Role::Location => "a place",
                        Role::Any => "an object or a place",
                    };
                    let each: Vec<String> = deictics
                        .iter()
                        .map(|(w, r)| format!("for \"{w}\" ({})", role(*r)))
                        .collect();
                    let needs = format!("a click or a point {}", each.join(" and "));
                    return vec![Reply::info(if modality == "speech" {
                        format!("  (waiting: \"{said}\" needs {needs} within {window} s)")
                    } else if self.parser.placed_last() {
                        format!("  (waiting: {said} is taken; the command needs {needs} within {window} s)")
                    } else {
                        format!("  (waiting: {said} is held; the command being given needs {needs} within {window} s)")
                    })];
                }
                vec![Reply::info(if modality == "speech" {
                    format!("  (waiting: \"{said}\" needs more: click, point or say the rest within {window} s)")
                } else {
                    format!("  (waiting: {said} is held for a command for {window} s)")
                })]
            }
            Outcome::Question(text) => vec![Reply::Question { text }],
            Outcome::Ask(ask) => self.choose(t, ask),
            Outcome::Refused(reason) => vec![Reply::Refused { reason }],
            Outcome::NotUnderstood(reason) => vec![Reply::NotUnderstood { reason }],
            Outcome::Command(effects) => self.command(t, effects, text),
        }
    }

    /// A command with several readings: each is verified as it would be queued
    /// (symbolically and geometrically, against the world after the queue), and only
    /// those that pass are offered, numbered, in a question a click, a point, a name or a
    /// number answers. When one passes it is queued, unless the question must be asked
    /// (two inputs for one role: never a silent choice); when none passes the command
    /// being given goes on if it can ("move block three" may still get its place), else it
    /// is refused with why each reading fails.
    fn choose(&mut self, t: f64, ask: Ask) -> Vec<Reply> {
        let mut ok: Vec<(Entity, Vec<Effect>, String)> = Vec::new();
        let mut failed: Vec<String> = Vec::new();
        for (e, c) in ask.readings {
            let text = self.effects_text(&c);
            match self.verifies(&c) {
                Ok(()) => ok.push((e, c, text)),
                Err(why) => failed.push(format!("`{text}`: {why}")),
            }
        }
        let passed_over = if failed.is_empty() {
            String::new()
        } else {
            format!(" (cannot be executed: {})", failed.join("; "))
        };
        let more = if ask.more > 0 {
            format!(" ({} more fit the words: say more of the name)", ask.more)
        } else {
            String::new()
        };
        match ok.len() {
            0 => {
                if self.parser.drop_complete() {
                    let window = self.parser.window_s;
                    return vec![Reply::info(format!(
                        "  (waiting: no reading so far can be executed{passed_over}; click, point or say the rest within {window} s)"
                    ))];
                }
                vec![Reply::Refused {
                    reason: format!("{}: no reading can be executed{passed_over}", ask.lead),
                }]
            }
            1 if !ask.always && ask.more == 0 => {
                self.parser.settle_question();
                let (_, c, text) = ok.remove(0);
                let mut out = self.command(t, c, &text);
                if !failed.is_empty() {
                    out.push(Reply::info(format!(
                        "  (the only reading that can be executed; passed over: {})",
                        failed.join("; ")
                    )));
                }
                out
            }
            _ => {
                let list: Vec<String> = ok
                    .iter()
                    .enumerate()
                    .map(|(i, (_, _, text))| format!("{}. `{text}`", i + 1))
                    .collect();
                let text = format!(
                    "{}: {}?{passed_over}{more} Click or point at one, or say or type its name or number",
                    ask.lead,
                    list.join(", ")
                );
                let choices = ok.into_iter().map(|(e, c, _)| (e, c)).collect();
                self.parser.ask(t, choices, text.clone());
                vec![Reply::Question { text }]
            }
        }
    }

    /// Whether a fused command would verify against the world after the queue, as
    /// queuing it would verify it (the queue is left as it was); else the first reason.
    fn verifies(&mut self, effects: &[Effect]) -> Result<(), String> {
        let texts: Vec<String> = effects
            .iter()
            .filter_map(|e| match e {
                Effect::Skill { name, args } => Some(self.statement_text(name, args)),
                Effect::Goal(g) => Some(format!("{} {g}", crate::goals::ACHIEVE)),
                Effect::Control(_) => None,
            })
            .collect();
        if texts.is_empty() {
            return Ok(());
        }
        let replies = self.statement(&texts.join("\n"));
        if matches!(replies.first(), Some(Reply::Queued { .. })) {
            self.queue.pop();
            self.scene = None;
            return Ok(());
        }
        Err(replies
            .iter()
            .find_map(|r| match r {
                Reply::Diagnostic { message, .. } => Some(message.clone()),
                Reply::NotUnderstood { reason } => Some(reason.clone()),
                Reply::Info { text } => Some(text.trim().to_string()),
                _ => None,
            })
            .unwrap_or_else(|| "it does not verify".into()))
    }

    fn command(&mut self, t: f64, effects: Vec<Effect>, _text: &str) -> Vec<Reply> {
        let mut texts = Vec::new();
        let mut out = Vec::new();
        for e in effects {
            match e {
                Effect::Control(c) => {
                    if !texts.is_empty() {
                        out.extend(self.statement(&std::mem::take(&mut texts).join("\n")));
                    }
                    out.extend(self.control(t, &c));
                }
                Effect::Skill { name, args } => texts.push(self.statement_text(&name, &args)),
                Effect::Goal(g) => texts.push(format!("{} {g}", crate::goals::ACHIEVE)),
            }
        }
        if !texts.is_empty() {
            out.extend(self.statement(&texts.join("\n")));
        }
        out
    }

    fn control(&mut self, t: f64, c: &str) -> Vec<Reply> {
        match c {
            "execute" => self.execute(t, ""),
            "undo" => self.undo(),
            "stop" => {
                // What was being given is dropped, and said so: every input gets a reply.
                let mut out = Vec::new();
                let readings = self.parser.drop_question();
                if !readings.is_empty() {
                    let listed: Vec<String> = readings
                        .iter()
                        .map(|c| format!("`{}`", self.effects_text(c)))
                        .collect();
                    out.push(Reply::info(format!(
                        "  (dropped by stop: the question about {})",
                        listed.join(", ")
                    )));
                }
                // The inputs waiting in a command being given go with it.
                match self.parser.waiting_inputs() {
                    _ if self.giving && self.parser.pool_len() > 0 => {
                        out.push(Reply::info("  (dropped by stop: the command being given)"))
                    }
                    0 => {}
                    n => out.push(Reply::info(format!(
                        "  (dropped by stop: {n} click(s), point(s) or gesture(s) waiting for a command)"
                    ))),
                }
                self.parser.reset();
                if self.run.is_some() {
                    out.extend(self.halt(t));
                } else {
                    out.push(Reply::info("stopped (nothing was running)"));
                }
                out
            }
            other => vec![Reply::error(format!("unknown control action `{other}`"))],
        }
    }

    /// The statements a fused command queues, as they will be listed: `move block3 to
    /// palette.L10`, several joined by `; `.
    fn effects_text(&self, effects: &[Effect]) -> String {
        effects
            .iter()
            .map(|e| match e {
                Effect::Skill { name, args } => self.statement_text(name, args),
                Effect::Goal(g) => format!("{} {g}", crate::goals::ACHIEVE),
                Effect::Control(c) => c.clone(),
            })
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// Statement text of a fused command: `move block3 to palette.L10`.
    fn statement_text(&self, name: &str, args: &[Arg]) -> String {
        let p = &self.program;
        let params = p.skill_named(name).map(|s| &p.skills[s].params);
        let mut parts = vec![name.to_string()];
        for (i, a) in args.iter().enumerate() {
            if let Some(l) = params
                .and_then(|ps| ps.get(i))
                .and_then(|p| p.label.clone())
            {
                parts.push(l);
            }
            parts.push(match a {
                Arg::Entity(Entity::Object(o)) => p.objects[*o].name.clone(),
                Arg::Entity(Entity::Slot(s)) => p.slot_path(*s),
                Arg::Atom(s) => s.clone(),
            });
        }
        parts.join(" ")
    }

    /// The utterance `id` of a live audio stream ends without a final result (the
    /// recogniser rejected it): what its partial results began is dropped, and a command
    /// they prepared is named.
    pub fn utterance_rejected(&mut self, id: &str) -> Vec<Reply> {
        if !self.parser.abandon_utterance(id) {
            return Vec::new();
        }
        self.giving = false;
        match self.prepared.take() {
            Some((said, c)) => vec![Reply::info(format!(
                "  (dropped: `{c}`, prepared by the partial result \"{said}\": the utterance was not understood)"
            ))],
            None => Vec::new(),
        }
    }

    /// The wall time spent so far lowering, planning and verifying commands (typed,
    /// fused, or tried for a question): `robotc repl --timings` reads it before and
    /// after an input, and counts the rest of the input's time as fusion.
    pub fn verification_time(&self) -> std::time::Duration {
        self.verifying
    }

    /// Verifies statements (one command) against the world after the queue and queues
    /// them, or says why not.
    pub fn statement(&mut self, text: &str) -> Vec<Reply> {
        let t = std::time::Instant::now();
        let out = self.verify_statement(text);
        self.verifying += t.elapsed();
        out
    }

    fn verify_statement(&mut self, text: &str) -> Vec<Reply> {
        self.lines += 1;
        // Named as the command it becomes, so that a later rejection can say what made
        // its state so ("… since queued command 1"); one line when the text is one line.
        // (The name is `reply::COMMAND_FILE`: a diagnostic's place is not repeated for it.)
        let name = format!("{COMMAND_FILE}{}", self.queue.len() + 1);
        // The text's first line is the source's first, so that a path's line (`when
        // part_good is false at line 1`) is the line as typed.
        let src = if text.contains('\n') {
            format!("task repl {{ {text}\n}}\n")
        } else {
            format!("task repl {{ {text} }}")
        };
        let id = self.map.add(name, src.clone());
        let (file, mut diags) = robotc_syntax::parse(&src, id);
        let body: std::sync::Arc<Vec<ast::Stmt>> = file
            .items
            .into_iter()
            .find_map(|i| match i {
                ast::Item::Task(t) => Some(t.body),
                _ => None,
            })
            .unwrap_or_default();
        if diags.iter().any(|d| d.is_error()) || body.is_empty() {
            if diags.is_empty() {
                return vec![Reply::NotUnderstood {
                    reason: format!("`{text}` is no statement, event or command (try `help`)"),
                }];
            }
            diags.retain(|d| d.is_error());
            return self.rejection(text, &diags);
        }
        let task = Task {
            name: "repl".into(),
            body,
            span: Span::new(id, 0, src.len()),
        };
        let before = self.predicted_world().clone();
        let mut lw = robotc_sema::lower::Lowerer::new(&self.program, &self.map);
        let mut ir = lw.task_from(&task, Arc::new(before));
        let errs: Vec<Diagnostic> = lw.diags.into_iter().filter(|d| d.is_error()).collect();
        if !errs.is_empty() {
            return self.rejection(text, &errs);
        }
        if ir.steps.is_empty() {
            return vec![Reply::info(format!("nothing to do: `{text}` has no steps"))];
        }
        if !ir.branches.is_empty() {
            return self.branching(text, ir);
        }
        let mut state = self.predicted_state().clone();
        let lowering = robotc_verify::Lowering {
            map: &self.map,
            task: &task,
        };
        if let Err(d) =
            self.verifier
                .verify_task(&self.program, &mut state, &mut ir, Some(&lowering))
        {
            return self.rejection(text, &[d]);
        }
        let steps = ir.steps;
        let world = steps
            .last()
            .map(|s| s.post.clone())
            .unwrap_or_else(|| self.world.clone());
        let shown = one_line(text);
        let chosen = self.choice_lines(&steps);
        self.queue.push(Queued {
            text: shown.clone(),
            steps,
            state,
            world,
            reads: Vec::new(),
        });
        self.scene = None;
        let mut out = vec![Reply::Queued {
            position: self.queue.len(),
            text: shown,
        }];
        out.extend(chosen);
        out
    }

    /// A command with branches on the cell's inputs (`if part_good { … } else { … }`,
    /// `while not tray_full max 3 { … }`): every path is verified from the state after the
    /// queue, as `robotc check` verifies a task's, and the path the inputs select as
    /// they are now (`input NAME on|off`) is queued: the world after the command, which
    /// later commands are verified against, is that path's. The inputs it reads keep
    /// their values while it is queued.
    fn branching(&mut self, text: &str, mut ir: TaskIr) -> Vec<Reply> {
        let state = self.predicted_state().clone();
        if let Err(d) = self
            .verifier
            .verify_paths(&self.program, &state, &mut ir, &self.map)
        {
            return self.rejection(text, &[d]);
        }
        // The path the inputs select: each branch reads its input when its first step
        // comes up, as a run does.
        let mut reads: Vec<Test> = Vec::new();
        let mut steps: Vec<Step> = Vec::new();
        for s in &ir.steps {
            let runs = loop {
                match next_test(s, &reads) {
                    Ok(runs) => break runs,
                    Err(b) => match ir.branches.get(b as usize) {
                        Some(branch) => reads.push(Test {
                            branch: b,
                            reads: self.inputs[branch.signal],
                        }),
                        None => break false,
                    },
                }
            };
            if runs {
                steps.push(Step {
                    guard: Vec::new(),
                    ..s.clone()
                });
            }
        }
        let mut read: Vec<robotc_sema::model::SignalId> = Vec::new();
        for b in &ir.branches {
            if !read.contains(&b.signal) {
                read.push(b.signal);
            }
        }
        let p = &self.program;
        let inputs_now: Vec<String> = read
            .iter()
            .map(|&s| format!("{} {}", p.signals[s].name, on_off(self.inputs[s])))
            .collect();
        let shown = one_line(text);
        let verified = format!(
            "  verified on every path; with the inputs as they are ({})",
            inputs_now.join(", ")
        );
        if steps.is_empty() {
            return vec![Reply::info(format!(
                "{verified} `{shown}` does nothing: not queued"
            ))];
        }
        // The selected path's steps from the same state: verified already on their path
        // (the memo answers), this gives the state after them.
        let mut state = state;
        if let Err(d) = self
            .verifier
            .verify_steps(&self.program, &mut state, &mut steps)
        {
            return self.rejection(text, &[d]);
        }
        let world = steps
            .last()
            .map(|s| s.post.clone())
            .unwrap_or_else(|| self.world.clone());
        let n = steps.len();
        let chosen = self.choice_lines(&steps);
        self.queue.push(Queued {
            text: shown.clone(),
            steps,
            state,
            world,
            reads: read,
        });
        self.scene = None;
        let mut out = vec![
            Reply::Queued {
                position: self.queue.len(),
                text: shown,
            },
            Reply::info(format!(
                "{verified} it runs {n} step{}",
                if n == 1 { "" } else { "s" }
            )),
        ];
        out.extend(chosen);
        out
    }

    /// What each `any KIND` of a queued command chose, and the candidates verification
    /// passed over: `  any cylinder: can1 (passed over: far_can is out of reach: …)`.
    fn choice_lines(&self, steps: &[Step]) -> Vec<Reply> {
        let p = &self.program;
        let mut out = Vec::new();
        for st in steps {
            for (k, c) in st.choices.iter().enumerate() {
                // The step's rejected candidates are told with its last choice.
                let passed_over = if k + 1 == st.choices.len() {
                    st.rejected.iter().map(|r| r.reason.clone()).collect()
                } else {
                    Vec::new()
                };
                out.push(Reply::Choice {
                    of_kind: p.kinds[c.kind].name.clone(),
                    chosen: p.objects[c.object].name.clone(),
                    passed_over,
                });
            }
        }
        out
    }

    fn rejection(&self, text: &str, diags: &[Diagnostic]) -> Vec<Reply> {
        let mut out = vec![Reply::Rejected {
            text: one_line(text),
            queue_len: self.queue.len(),
        }];
        out.extend(diags.iter().map(|d| Reply::diagnostic(d, &self.map)));
        out
    }

    fn undo(&mut self) -> Vec<Reply> {
        match self.queue.pop() {
            Some(q) => {
                self.scene = None;
                vec![Reply::info(format!(
                    "undone: {} ({} left in the queue)",
                    q.text,
                    self.queue.len()
                ))]
            }
            None => vec![Reply::info("nothing to undo: the queue is empty")],
        }
    }

    fn world_lines(&self) -> Vec<Reply> {
        let p = &self.program;
        let w = self.predicted_world();
        let mut out = vec![Reply::info(format!(
            "world{}: holding {}",
            if self.queue.is_empty() {
                ""
            } else {
                " (after the queue)"
            },
            w.holding
                .map(|o| p.objects[o].name.clone())
                .unwrap_or_else(|| "nothing".into())
        ))];
        for (i, o) in p.objects.iter().enumerate() {
            if matches!(
                o.category,
                robotc_sema::model::Category::Part | robotc_sema::model::Category::Tool
            ) && !o.human
            {
                out.push(Reply::info(format!(
                    "  {} {}",
                    o.name,
                    w.describe_loc(p, i)
                )));
            }
        }
        out
    }

    /// The queue as one verified task (for the interpreter and the code generators).
    fn queue_task(&self, batch: &[Queued]) -> TaskIr {
        TaskIr {
            name: "repl".into(),
            span: Span::default(),
            initial: Arc::new((*self.world).clone()),
            steps: batch.iter().flat_map(|q| q.steps.iter().cloned()).collect(),
            branches: Vec::new(),
        }
    }

    fn execute(&mut self, t: f64, target: &str) -> Vec<Reply> {
        if !target.is_empty() {
            let Some(tg) = robotc_codegen::Target::from_name(target) else {
                return vec![Reply::error(format!(
                    "unknown target `{target}` (rapid, urscript or sunrise)"
                ))];
            };
            if self.queue.is_empty() {
                return vec![Reply::info("nothing to generate: the queue is empty")];
            }
            let task = self.queue_task(&self.queue);
            // The one build path of `robotc build`: the same vendor and capability checks.
            return match robotc_codegen::build(
                &self.program,
                &[task],
                &self.map,
                &self.robot_model,
                Some(tg),
            ) {
                Ok(build) => build
                    .files
                    .into_iter()
                    .map(|f| Reply::Code {
                        file: f.name,
                        contents: f.contents,
                    })
                    .collect(),
                Err(robotc_codegen::BuildError::NoTarget { robot_model }) => {
                    vec![Reply::info(format!(
                        "cannot generate {target}: robot model `{robot_model}` has no language"
                    ))]
                }
                Err(robotc_codegen::BuildError::Diagnostics(diags)) => {
                    let mut out = vec![Reply::info(format!("cannot generate {target}:"))];
                    out.extend(diags.iter().map(|d| Reply::diagnostic(d, &self.map)));
                    out
                }
            };
        }
        if self.queue.is_empty() {
            return vec![Reply::info("nothing to execute: the queue is empty")];
        }
        let batch = std::mem::take(&mut self.queue);
        self.scene = None;
        let timeline = self.timeline(&batch, t);
        let n: usize = batch.iter().map(|q| q.steps.len()).sum();
        let total = timeline.last().map(|m| m.end - t).unwrap_or(0.0);
        self.run = Some(Run {
            batch,
            timeline,
            done_motions: 0,
            done_steps: 0,
        });
        let mut out = vec![Reply::info(format!(
            "executing {n} step{} ({total:.1} s simulated)",
            if n == 1 { "" } else { "s" }
        ))];
        out.extend(self.advance(t));
        out
    }

    /// When each motion of the batch ends, from its joint solutions and speeds, by the
    /// simulator's time model (`robotc_runtime::timing`); a linear move is timed over the
    /// straight distance between its verified end points.
    fn timeline(&self, batch: &[Queued], t0: f64) -> Vec<Timed> {
        use robotc_geometry::speeds::{trapezoid_duration, JointSettings};
        use robotc_runtime::timing;
        let model = self.verifier.model();
        let mut q: Vec<f64> = self.state.joints().to_vec();
        let mut tcp: Option<[f64; 3]> = None;
        let robot = self.program.robots.first();
        let (robot_speed, robot_accel) = (robot.and_then(|r| r.speed), robot.and_then(|r| r.accel));
        let linear = |from: Option<[f64; 3]>, to: [f64; 3], speed, accel| {
            let c = timing::linear_settings(speed, accel, robot_speed, robot_accel);
            let dist = from.map_or(0.0, |p| dist3(p, to));
            trapezoid_duration(dist, c.speed_m_s, c.accel_m_s2)
        };
        let mut t = t0;
        let mut out = Vec::new();
        for (ci, cmd) in batch.iter().enumerate() {
            for (si, step) in cmd.steps.iter().enumerate() {
                for (mi, node) in step.motions.iter().enumerate() {
                    let d = match (&node.motion, &node.solution) {
                        (Motion::Approach { .. }, Some(s)) => {
                            timing::joint_move_s(model, &q, &s.joints_rad, JointSettings::FULL)
                                .unwrap_or(0.0)
                        }
                        (
                            Motion::MoveJoint {
                                speed_m_s,
                                accel_m_s2,
                                ..
                            },
                            Some(s),
                        ) => timing::joint_move_s(
                            model,
                            &q,
                            &s.joints_rad,
                            JointSettings::resolve(model, *speed_m_s, *accel_m_s2),
                        )
                        .unwrap_or(0.0),
                        (
                            Motion::MoveLinear {
                                speed_m_s,
                                accel_m_s2,
                                ..
                            }
                            | Motion::GuardedMove {
                                speed_m_s,
                                accel_m_s2,
                                ..
                            },
                            Some(s),
                        ) => linear(tcp, s.tcp_world.position_m, *speed_m_s, *accel_m_s2),
                        (Motion::Retract { .. }, Some(s)) => {
                            linear(tcp, s.tcp_world.position_m, None, None)
                        }
                        (Motion::Open, _) => {
                            timing::gripper_s(robot.and_then(|r| r.tool.as_ref()), false)
                        }
                        (Motion::Close, _) => {
                            timing::gripper_s(robot.and_then(|r| r.tool.as_ref()), true)
                        }
                        (Motion::Wait { duration_s }, _) => timing::wait_s(*duration_s),
                        (Motion::WaitForce { timeout_s, .. }, _) => timeout_s.min(1.0),
                        (Motion::Rotate { angle_rad, .. }, _) => timing::rotate_s(*angle_rad),
                        _ => 0.0,
                    };
                    if let Some(s) = &node.solution {
                        q = s.joints_rad.clone();
                        tcp = Some(s.tcp_world.position_m);
                    }
                    t += d.max(0.02);
                    out.push(Timed {
                        cmd: ci,
                        step: si,
                        motion: mi,
                        end: t,
                    });
                }
            }
        }
        out
    }

    fn halt(&mut self, t: f64) -> Vec<Reply> {
        let mut out = self.advance_without_finishing(t);
        let Some(run) = &self.run else {
            return out;
        };
        let at = run
            .timeline
            .get(run.done_motions)
            .map(|m| (m.cmd, m.step, m.motion));
        out.push(Reply::info(match at {
            Some((c, s, m)) => format!(
                "STOP at {t:.2} s: halted during {} (motion {} of {})",
                step_text(&self.program, &run.batch[c].steps[s]),
                m + 1,
                run.batch[c].steps[s].motions.len()
            ),
            None => format!("STOP at {t:.2} s"),
        }));
        out.extend(self.finish_run(at));
        // What waited for the run is dropped: it was meant for a world that did not come.
        let dropped = self.waiting.len();
        self.waiting.clear();
        if dropped > 0 {
            out.push(Reply::info(format!(
                "  {dropped} input(s) given during the run were dropped"
            )));
        }
        self.parser.reset();
        out
    }

    fn advance_without_finishing(&mut self, t: f64) -> Vec<Reply> {
        let mut out = Vec::new();
        let Some(run) = &mut self.run else {
            return out;
        };
        while run.done_motions < run.timeline.len() && run.timeline[run.done_motions].end <= t {
            run.done_motions += 1;
        }
        let total: usize = run.batch.iter().map(|q| q.steps.len()).sum();
        let steps_done = match run.timeline.get(run.done_motions) {
            Some(m) => {
                run.batch[..m.cmd]
                    .iter()
                    .map(|q| q.steps.len())
                    .sum::<usize>()
                    + m.step
            }
            None => total,
        };
        while run.done_steps < steps_done {
            run.done_steps += 1;
            let (c, s) = locate(&run.batch, run.done_steps - 1);
            out.push(Reply::Progress {
                done: run.done_steps,
                total,
                step: step_text(&self.program, &run.batch[c].steps[s]),
            });
        }
        out
    }

    /// Runs the executed part of the batch in the interpreter: all of it, or up to a
    /// motion (`cut`: command, step, motion not done) when stopped.
    fn finish_run(&mut self, cut: Option<(usize, usize, usize)>) -> Vec<Reply> {
        let Some(run) = self.run.take() else {
            return vec![];
        };
        let mut steps: Vec<Step> = Vec::new();
        let mut discarded = 0;
        // The commands a stop drops, whole or in part, for the reply.
        let mut dropped_commands: Vec<String> = Vec::new();
        for (ci, q) in run.batch.iter().enumerate() {
            for (si, s) in q.steps.iter().enumerate() {
                if let Some((c, st, _)) = cut {
                    if (ci, si) > (c, st) && !dropped_commands.contains(&q.text) {
                        dropped_commands.push(q.text.clone());
                    }
                }
                match cut {
                    Some((c, st, m)) if (ci, si) == (c, st) => {
                        let mut partial = s.clone();
                        partial.motions.truncate(m);
                        partial.post = partial.pre.clone();
                        if !partial.motions.is_empty() {
                            steps.push(partial);
                        }
                    }
                    Some((c, st, _)) if (ci, si) > (c, st) => discarded += 1,
                    _ => steps.push(s.clone()),
                }
            }
        }
        // The interpreter continues from where the last execution left it (no replay of
        // what ran before): its cost is this batch's, whatever the session's length.
        let task = TaskIr {
            name: "repl".into(),
            span: Span::default(),
            initial: self.world.clone(),
            steps: steps.clone(),
            branches: Vec::new(),
        };
        let map = &self.map;
        let inputs =
            robotc_runtime::Inputs::constant((0..self.inputs.len()).filter(|&s| self.inputs[s]));
        let (rep, world, resume) =
            robotc_runtime::run_from(&self.program, &task, self.machine.as_ref(), &inputs, &|s| {
                map.location(s.span)
            });
        self.machine = resume;
        self.history.extend(steps.iter().cloned());
        let mut out: Vec<Reply> = Vec::new();
        if let Some(why) = &rep.stopped {
            out.push(Reply::info(format!("  the interpreter stopped: {why}")));
        }
        let world = Arc::new(world);
        match cut {
            None if rep.stopped.is_none() => {
                self.state = run
                    .batch
                    .last()
                    .map(|q| q.state.clone())
                    .unwrap_or_else(|| self.state.clone());
                out.push(Reply::info(format!(
                    "done: {} step{} ({} executed in this session)",
                    steps.len(),
                    if steps.len() == 1 { "" } else { "s" },
                    rep.steps,
                )));
            }
            _ => {
                // The robot stopped between the verified states: verify what it did to know
                // where it is.
                if let Some(last) = steps.last_mut() {
                    if cut.is_some() {
                        last.post = world.clone();
                    }
                }
                let mut st = self.state.clone();
                let _ = self
                    .verifier
                    .verify_steps(&self.program, &mut st, &mut steps);
                self.state = st;
                if discarded > 0 {
                    out.push(Reply::info(format!(
                        "  {discarded} step(s) not executed were dropped from the queue, of {}; give them again",
                        dropped_commands
                            .iter()
                            .map(|c| format!("`{c}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
        }
        self.world = world;
        self.scene = None;
        out
    }
}

/// What `e` stands on in the world `w`: a slot's object, an object's slot or the object it
/// is on or fixed to.
fn support(p: &Program, w: &World, e: Entity) -> Option<Entity> {
    match e {
        Entity::Slot(s) => Some(Entity::Object(p.slots.get(s)?.owner)),
        Entity::Object(o) => match w.loc.get(o)? {
            Loc::Slot(s) => Some(Entity::Slot(*s)),
            Loc::On(x) => Some(Entity::Object(*x)),
            Loc::Fixed => match p.objects.get(o)?.parent {
                Parent::Object(x) => Some(Entity::Object(x)),
                Parent::Slot(s) => Some(Entity::Slot(s)),
                Parent::World => None,
            },
            _ => None,
        },
    }
}

/// A command of several lines as one: `if part_good { pick block1 } else { set lamp;
/// pick block2 }`.
fn one_line(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if !out.is_empty() {
            out.push_str(if out.ends_with('{') || line.starts_with('}') {
                " "
            } else {
                "; "
            });
        }
        out.push_str(line);
    }
    out
}

fn on_off(v: bool) -> &'static str {
    if v {
        "on"
    } else {
        "off"
    }
}

/// How many braces `text` opens and does not close (negative: closes more), outside
/// strings and `//` comments.
fn open_braces(text: &str) -> i64 {
    let mut n = 0i64;
    for line in text.lines() {
        let mut in_string = false;
        let mut prev = ' ';
        for c in line.chars() {
            match c {
                '"' => in_string = !in_string,
                '/' if !in_string && prev == '/' => break,
                '{' if !in_string => n += 1,
                '}' if !in_string => n -= 1,
                _ => {}
            }
            prev = c;
        }
    }
    n
}

fn block_open(n: i64) -> String {
    format!(
        "  … ({n} open brace{}: the block goes on until `}}`)",
        if n == 1 { "" } else { "s" }
    )
}

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn locate(batch: &[Queued], mut k: usize) -> (usize, usize) {
    for (c, q) in batch.iter().enumerate() {
        if k < q.steps.len() {
            return (c, k);
        }
        k -= q.steps.len();
    }
    (batch.len().saturating_sub(1), 0)
}

fn step_text(p: &Program, s: &Step) -> String {
    let args: Vec<String> = s
        .args
        .iter()
        .map(|a| robotc_sema::print::value(p, a))
        .collect();
    format!("{} {}", s.skill, args.join(" "))
}

/// Whether an input only looks (`queue`, `world`, `help`).
fn is_query(i: &Input) -> bool {
    let line = match i {
        Input::Line(l) => l.trim(),
        Input::Event(v) if v.get("modality").and_then(Value::as_str) == Some("command") => {
            v.get("line").and_then(Value::as_str).unwrap_or("").trim()
        }
        Input::Event(_) => return false,
    };
    matches!(line, "queue" | "world" | "help")
}

/// Whether an input is a stop, which has priority over everything else.
pub fn is_stop(i: &Input) -> bool {
    match i {
        Input::Line(l) => {
            let l = l.trim();
            let (head, rest) = l.split_once(char::is_whitespace).unwrap_or((l, ""));
            match head {
                "stop" => true,
                "gesture" => rest.trim().eq_ignore_ascii_case("stop"),
                "say" | "partial" => {
                    parse_say(rest).is_ok_and(|rs| rs.iter().any(reading_says_stop))
                }
                "intent" => serde_json::from_str::<Value>(rest)
                    .is_ok_and(|v| v.get("action").and_then(Value::as_str) == Some("stop")),
                _ => false,
            }
        }
        Input::Event(v) => {
            let m = v.get("modality").and_then(Value::as_str).unwrap_or("");
            match m {
                "gesture" => v
                    .get("name")
                    .and_then(Value::as_str)
                    .is_some_and(|n| n.eq_ignore_ascii_case("stop")),
                "intent" => v.get("action").and_then(Value::as_str) == Some("stop"),
                "command" => v
                    .get("line")
                    .and_then(Value::as_str)
                    .is_some_and(|l| is_stop(&Input::Line(l.to_string()))),
                "speech" => crate::modality::Speech
                    .parse(v, &SceneIndex::default())
                    .is_ok_and(|p| p.readings.iter().any(reading_says_stop)),
                _ => false,
            }
        }
    }
}

use crate::modality::ModalityParser as _;

fn reading_says_stop(r: &Reading) -> bool {
    r.tokens
        .iter()
        .any(|t| matches!(t, Token::Word(w) if w == "stop" || w == "halt"))
}

/// `"blue block" 0.6 | "brown block" 0.4`, or unquoted `move it`.
pub(crate) fn parse_say(rest: &str) -> Result<Vec<Reading>, String> {
    let rest = rest.trim();
    if rest.is_empty() {
        return Err("say what? e.g. `say \"move it\"`".into());
    }
    if !rest.starts_with('"') {
        return Ok(vec![Reading {
            tokens: crate::modality::words(rest),
            confidence: 1.0,
        }]);
    }
    let mut out = Vec::new();
    for part in rest.split('|') {
        let part = part.trim();
        let Some(stripped) = part.strip_prefix('"') else {
            return Err(format!("expected a quoted phrase, found `{part}`"));
        };
        let Some(end) = stripped.find('"') else {
            return Err("a quoted phrase is not closed".into());
        };
        let text = &stripped[..end];
        let conf = stripped[end + 1..].trim();
        let confidence = if conf.is_empty() {
            1.0
        } else {
            match conf.parse::<f64>() {
                Ok(c) if c > 0.0 && c <= 1.0 => c,
                _ => return Err(format!("`{conf}` is not a confidence in (0, 1]")),
            }
        };
        out.push(Reading {
            tokens: crate::modality::words(text),
            confidence,
        });
    }
    Ok(out)
}

pub const HELP: &str = "\
statements:  pick block3 · move block3 to palette.L10 · any statement of a task
events:      say \"move it\" · say \"blue block\" 0.6 | \"brown block\" 0.4 · partial \"move\"
             click block3 · click palette.L10 · point 450 -120 20 · gesture stop
             intent {\"action\":\"place_operator\",\"parameters\":{\"label\":\"Object 4\"}}
blocks:      if part_good {  …  } else {  …  } · while not tray_full max 3 {  …  }
             (over several lines: a line that opens a brace goes on until it closes)
commands:    queue · undo · world · execute · execute rapid|urscript|sunrise
             input · input NAME on|off (the cell's inputs the branches read)
             grammar FILE.3mg · window SECONDS · stop · help · quit";
