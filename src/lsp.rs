//! The language server, `robotc lsp`: JSON-RPC over stdio (the `lsp-server` crate).
//!
//! The main loop only reads messages and answers from the latest *analysis* of each
//! document; analyses are made on a worker thread, so a slow check never blocks the editor.
//! Edits are debounced: the worker waits a moment after a change and then checks only the
//! newest text of each document. A request that arrives while its document's analysis is
//! out of date waits (without blocking the loop) until the analysis of the current text is
//! ready, so positions always refer to the text the client sees.
//!
//! Every feature is a pure function from an [`Analysis`] and a position to an answer; the
//! symbol index behind hover, definition and references is built by walking the syntax
//! trees with the names the checker resolved in its `Program`.

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::Notification as _;
use lsp_types::request::Request as _;
use lsp_types::{
    CompletionItem, CompletionItemKind, CompletionOptions, CompletionParams, CompletionResponse,
    DiagnosticRelatedInformation, DiagnosticSeverity, DidChangeTextDocumentParams,
    DidCloseTextDocumentParams, DidOpenTextDocumentParams, DocumentSymbol, DocumentSymbolParams,
    DocumentSymbolResponse, GotoDefinitionParams, GotoDefinitionResponse, Hover, HoverContents,
    HoverParams, HoverProviderCapability, Location, MarkupContent, MarkupKind, NumberOrString,
    OneOf, Position, PositionEncodingKind, PublishDiagnosticsParams, Range, ReferenceParams,
    ServerCapabilities, SymbolKind, TextDocumentSyncCapability, TextDocumentSyncKind,
    TextDocumentSyncOptions, Uri,
};
use robotc::driver;
use robotc_diagnostics::{Diagnostic, FileId, Severity, Span};
use robotc_sema::model::{Category, LocalPose, Parent, Program};
use robotc_syntax::ast;
use robotc_syntax::lexer::{Spanned, Tok};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

/// How long the worker waits after an edit for further edits before checking.
const DEBOUNCE: Duration = Duration::from_millis(60);

/// Runs the server until the client says `exit`. Returns the process exit code: 0 after a
/// `shutdown` request, 1 otherwise (as the protocol asks).
pub fn lsp_main() -> i32 {
    let (connection, io_threads) = Connection::stdio();
    let code = match serve(connection) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("robotc lsp: {e}");
            1
        }
    };
    // The reader thread has stopped (after `exit` or end of input) and every sender is
    // dropped, so the IO threads finish.
    if let Err(e) = io_threads.join() {
        eprintln!("robotc lsp: {e}");
    }
    code
}

fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(PositionEncodingKind::UTF16),
        text_document_sync: Some(TextDocumentSyncCapability::Options(
            TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(TextDocumentSyncKind::INCREMENTAL),
                ..Default::default()
            },
        )),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".into(), "<".into()]),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn serve(connection: Connection) -> Result<i32, lsp_server::ProtocolError> {
    let (init_id, _params) = connection.initialize_start()?;
    let result = serde_json::json!({
        "capabilities": capabilities(),
        "serverInfo": { "name": "robotc", "version": env!("CARGO_PKG_VERSION") },
    });
    connection.initialize_finish(init_id, result)?;

    let Connection { sender, receiver } = connection;
    let (events_tx, events_rx) = mpsc::channel::<Event>();
    let forward = events_tx.clone();
    std::thread::spawn(move || {
        for msg in &receiver {
            if forward.send(Event::Client(msg)).is_err() {
                return;
            }
        }
        let _ = forward.send(Event::ClientGone);
    });
    let (jobs_tx, jobs_rx) = mpsc::channel::<Job>();
    let (verify_tx, verify_rx) = mpsc::channel::<Arc<Analysis>>();
    let verified = events_tx.clone();
    let worker = std::thread::spawn(move || worker(jobs_rx, events_tx));
    let verifier = std::thread::spawn(move || verifier(verify_rx, verified));

    let mut server = Server {
        out: Box::new(move |msg| {
            // The writer thread only stops when the client is gone; then nothing can be said.
            let _ = sender.send(msg);
        }),
        jobs: jobs_tx,
        verify: verify_tx,
        docs: HashMap::new(),
        pending: Vec::new(),
        shutdown: false,
        next_revision: 1,
    };
    let code = server.run(&events_rx);
    // Stopping the threads: they end when their job channels close.
    drop(server);
    let _ = worker.join();
    let _ = verifier.join();
    Ok(code)
}

enum Event {
    Client(Message),
    ClientGone,
    Analyzed(Arc<Analysis>),
    Verified(Arc<Verification>),
}

/// A document's newest text, to be checked.
struct Job {
    uri: Uri,
    revision: u64,
    text: Arc<String>,
}

/// The worker: debounces jobs, keeps only the newest text of each document, analyses it.
fn worker(jobs: mpsc::Receiver<Job>, events: mpsc::Sender<Event>) {
    while let Ok(first) = jobs.recv() {
        let mut latest: Vec<Job> = vec![first];
        let deadline = Instant::now() + DEBOUNCE;
        let mut closing = false;
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            match jobs.recv_timeout(wait) {
                Ok(job) => match latest.iter_mut().find(|j| j.uri == job.uri) {
                    Some(slot) => *slot = job,
                    None => latest.push(job),
                },
                Err(mpsc::RecvTimeoutError::Timeout) => break,
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    closing = true;
                    break;
                }
            }
        }
        if closing {
            return;
        }
        for job in latest {
            let analysis = analyze_guarded(job.uri, job.revision, job.text);
            if events.send(Event::Analyzed(Arc::new(analysis))).is_err() {
                return;
            }
        }
    }
}

/// Analyses a document; a panic in the compiler becomes an empty analysis with one
/// diagnostic, so the editor keeps working and the bug is visible.
fn analyze_guarded(uri: Uri, revision: u64, text: Arc<String>) -> Analysis {
    let attempt = {
        let (uri, text) = (uri.clone(), text.clone());
        std::panic::catch_unwind(move || analyze(uri, revision, text))
    };
    attempt.unwrap_or_else(|_| {
        let mut a = analyze_text_only(uri, revision, text);
        a.diagnostics.push(lsp_types::Diagnostic {
            range: Range::default(),
            severity: Some(DiagnosticSeverity::ERROR),
            source: Some("robotc".into()),
            message: "internal error: the compiler crashed on this file; please report it".into(),
            ..Default::default()
        });
        a
    })
}

struct Doc {
    text: Arc<String>,
    version: i32,
    revision: u64,
    analysis: Option<Arc<Analysis>>,
    /// Geometric verification of `analysis`, once it is done.
    verification: Option<Arc<Verification>>,
    /// The last analysis that found a cell, for completing names while the cell is broken.
    last_with_cell: Option<Arc<Analysis>>,
}

struct Server {
    /// Sends to the client (the connection's channel, owned by a closure so the channel
    /// crate stays lsp-server's business).
    out: Box<dyn Fn(Message)>,
    jobs: mpsc::Sender<Job>,
    /// Symbolically sound analyses, for geometric verification.
    verify: mpsc::Sender<Arc<Analysis>>,
    docs: HashMap<Uri, Doc>,
    /// Requests waiting for the analysis of their document's current text.
    pending: Vec<(Uri, Request)>,
    shutdown: bool,
    next_revision: u64,
}

impl Server {
    fn run(&mut self, events: &mpsc::Receiver<Event>) -> i32 {
        while let Ok(event) = events.recv() {
            match event {
                Event::Client(Message::Request(req)) => {
                    if self.shutdown {
                        self.reply_err(
                            req.id,
                            ErrorCode::InvalidRequest,
                            "the server is shutting down".into(),
                        );
                    } else if req.method == lsp_types::request::Shutdown::METHOD {
                        self.shutdown = true;
                        self.send(Response::new_ok(req.id, serde_json::Value::Null).into());
                    } else {
                        self.on_request(req);
                    }
                }
                Event::Client(Message::Notification(n)) => {
                    if n.method == lsp_types::notification::Exit::METHOD {
                        return if self.shutdown { 0 } else { 1 };
                    }
                    self.on_notification(n);
                }
                Event::Client(Message::Response(_)) => {}
                Event::ClientGone => return 1,
                Event::Analyzed(a) => self.on_analysis(a),
                Event::Verified(v) => self.on_verification(v),
            }
        }
        1
    }

    fn send(&self, msg: Message) {
        (self.out)(msg);
    }

    fn reply_err(&self, id: RequestId, code: ErrorCode, message: String) {
        self.send(Response::new_err(id, code as i32, message).into());
    }

    fn on_notification(&mut self, n: Notification) {
        match n.method.as_str() {
            lsp_types::notification::DidOpenTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(n.params) else {
                    return;
                };
                let revision = self.bump();
                let doc = Doc {
                    text: Arc::new(p.text_document.text),
                    version: p.text_document.version,
                    revision,
                    analysis: None,
                    verification: None,
                    last_with_cell: None,
                };
                self.schedule(&p.text_document.uri, &doc);
                self.docs.insert(p.text_document.uri, doc);
            }
            lsp_types::notification::DidChangeTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(n.params) else {
                    return;
                };
                let revision = self.bump();
                let Some(doc) = self.docs.get_mut(&p.text_document.uri) else {
                    return;
                };
                let mut text = String::clone(&doc.text);
                for change in p.content_changes {
                    apply_change(&mut text, change.range, &change.text);
                }
                doc.text = Arc::new(text);
                doc.version = p.text_document.version;
                doc.revision = revision;
                let job = Job {
                    uri: p.text_document.uri.clone(),
                    revision,
                    text: doc.text.clone(),
                };
                let _ = self.jobs.send(job);
            }
            lsp_types::notification::DidCloseTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(n.params) else {
                    return;
                };
                self.docs.remove(&p.text_document.uri);
                let (waiting, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending)
                    .into_iter()
                    .partition(|(u, _)| *u == p.text_document.uri);
                self.pending = rest;
                for (_, req) in waiting {
                    self.send(Response::new_ok(req.id, serde_json::Value::Null).into());
                }
                self.publish(p.text_document.uri, Vec::new(), None);
            }
            "$/cancelRequest" => {
                let Ok(p) = serde_json::from_value::<lsp_types::CancelParams>(n.params) else {
                    return;
                };
                let id: RequestId = match p.id {
                    NumberOrString::Number(i) => i.into(),
                    NumberOrString::String(s) => s.into(),
                };
                if let Some(i) = self.pending.iter().position(|(_, r)| r.id == id) {
                    let (_, req) = self.pending.remove(i);
                    self.reply_err(
                        req.id,
                        ErrorCode::RequestCanceled,
                        "canceled by the client".into(),
                    );
                }
            }
            // Other notifications (`initialized`, `$/setTrace`, saves, ...) need nothing.
            _ => {}
        }
    }

    fn bump(&mut self) -> u64 {
        self.next_revision += 1;
        self.next_revision
    }

    fn schedule(&self, uri: &Uri, doc: &Doc) {
        let _ = self.jobs.send(Job {
            uri: uri.clone(),
            revision: doc.revision,
            text: doc.text.clone(),
        });
    }

    fn publish(&self, uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>, version: Option<i32>) {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        self.send(
            Notification::new(
                lsp_types::notification::PublishDiagnostics::METHOD.into(),
                params,
            )
            .into(),
        );
    }

    fn on_analysis(&mut self, a: Arc<Analysis>) {
        let Some(doc) = self.docs.get_mut(&a.uri) else {
            return;
        };
        if doc.revision != a.revision {
            // A newer text is queued; its analysis will come.
            return;
        }
        doc.analysis = Some(a.clone());
        doc.verification = None;
        if a.symbolically_sound {
            let _ = self.verify.send(a.clone());
        }
        if a.program.cell_name.is_some() {
            doc.last_with_cell = Some(a.clone());
        }
        let version = doc.version;
        self.publish(a.uri.clone(), a.diagnostics.clone(), Some(version));
        let (ready, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending)
            .into_iter()
            .partition(|(u, _)| *u == a.uri);
        self.pending = rest;
        for (_, req) in ready {
            self.answer(req);
        }
    }

    fn on_request(&mut self, req: Request) {
        let uri = match request_uri(&req) {
            Ok(Some(uri)) => uri,
            Ok(None) => {
                self.reply_err(
                    req.id,
                    ErrorCode::MethodNotFound,
                    format!("robotc lsp does not handle `{}`", req.method),
                );
                return;
            }
            Err(e) => {
                self.reply_err(req.id, ErrorCode::InvalidParams, e);
                return;
            }
        };
        let Some(doc) = self.docs.get(&uri) else {
            // Not an open document: nothing is known about it.
            self.send(Response::new_ok(req.id, serde_json::Value::Null).into());
            return;
        };
        let current = doc
            .analysis
            .as_ref()
            .is_some_and(|a| a.revision == doc.revision);
        if current {
            self.answer(req);
        } else {
            self.pending.push((uri, req));
        }
    }

    fn on_verification(&mut self, v: Arc<Verification>) {
        let Some(doc) = self.docs.get_mut(&v.uri) else {
            return;
        };
        let Some(a) = doc.analysis.clone().filter(|a| a.revision == v.revision) else {
            return; // verified an old text
        };
        if doc.revision != v.revision {
            return;
        }
        doc.verification = Some(v.clone());
        let mut all = a.diagnostics.clone();
        all.extend(v.diagnostics.iter().cloned());
        let version = doc.version;
        self.publish(v.uri.clone(), all, Some(version));
    }

    /// Answers a request from its document's current analysis.
    fn answer(&self, req: Request) {
        let id = req.id.clone();
        let result = request_uri(&req)
            .ok()
            .flatten()
            .and_then(|uri| self.docs.get(&uri))
            .and_then(|doc| {
                let a = doc.analysis.clone()?;
                let fallback = doc.last_with_cell.clone();
                Some((a, fallback, doc.verification.clone()))
            });
        let Some((a, fallback, verification)) = result else {
            self.send(Response::new_ok(id, serde_json::Value::Null).into());
            return;
        };
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            handle(&a, fallback.as_deref(), verification.as_deref(), &req)
        }));
        match outcome {
            Ok(Ok(value)) => self.send(Response::new_ok(id, value).into()),
            Ok(Err(e)) => self.reply_err(id, ErrorCode::InvalidParams, e),
            Err(_) => self.reply_err(
                id,
                ErrorCode::InternalError,
                format!("internal error while answering `{}`", req.method),
            ),
        }
    }
}

/// The document a request is about; `Ok(None)` for methods the server does not handle.
fn request_uri(req: &Request) -> Result<Option<Uri>, String> {
    if !FEATURES.contains(&req.method.as_str()) {
        return Ok(None);
    }
    let uri = req
        .params
        .get("textDocument")
        .and_then(|d| d.get("uri"))
        .and_then(serde_json::Value::as_str)
        .ok_or_else(|| format!("`{}` needs `textDocument.uri`", req.method))?;
    Uri::from_str(uri)
        .map(Some)
        .map_err(|e| format!("invalid document URI `{uri}`: {e}"))
}

const FEATURES: &[&str] = &[
    lsp_types::request::HoverRequest::METHOD,
    lsp_types::request::GotoDefinition::METHOD,
    lsp_types::request::References::METHOD,
    lsp_types::request::Completion::METHOD,
    lsp_types::request::DocumentSymbolRequest::METHOD,
];

/// Reads a request's parameters as the given type. (A macro, not a generic function:
/// naming serde's traits would need serde as a direct dependency.)
macro_rules! params {
    ($req:expr, $ty:ty) => {
        serde_json::from_value::<$ty>($req.params.clone())
            .map_err(|e| format!("invalid parameters for `{}`: {e}", $req.method))?
    };
}

macro_rules! to_json {
    ($v:expr $(,)?) => {
        serde_json::to_value($v).unwrap_or(serde_json::Value::Null)
    };
}

fn handle(
    a: &Analysis,
    fallback: Option<&Analysis>,
    verification: Option<&Verification>,
    req: &Request,
) -> Result<serde_json::Value, String> {
    Ok(match req.method.as_str() {
        lsp_types::request::HoverRequest::METHOD => {
            let p = params!(req, HoverParams);
            to_json!(hover(
                a,
                verification,
                p.text_document_position_params.position
            ))
        }
        lsp_types::request::GotoDefinition::METHOD => {
            let p = params!(req, GotoDefinitionParams);
            to_json!(definition(a, p.text_document_position_params.position)
                .map(GotoDefinitionResponse::Scalar),)
        }
        lsp_types::request::References::METHOD => {
            let p = params!(req, ReferenceParams);
            to_json!(references(
                a,
                p.text_document_position.position,
                p.context.include_declaration,
            ))
        }
        lsp_types::request::Completion::METHOD => {
            let p = params!(req, CompletionParams);
            to_json!(CompletionResponse::Array(completion(
                a,
                fallback,
                p.text_document_position.position,
            )))
        }
        lsp_types::request::DocumentSymbolRequest::METHOD => {
            let _ = params!(req, DocumentSymbolParams);
            to_json!(DocumentSymbolResponse::Nested(document_symbols(a)))
        }
        _ => serde_json::Value::Null,
    })
}

// ---------------------------------------------------------------------------------------
// Positions: byte offsets ↔ LSP lines and UTF-16 columns.

/// Line starts of one text, for converting byte offsets to LSP positions and back.
struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The position of a byte offset (clamped to the text and to a character boundary).
    fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        let start = self.starts.get(line).copied().unwrap_or(0);
        let column = text[start..offset].encode_utf16().count();
        Position::new(line as u32, column as u32)
    }

    /// The byte offset of a position; positions past a line's end or the text's end clamp.
    fn offset(&self, text: &str, pos: Position) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(text.len(), |next| next - 1);
        let mut units = 0u32;
        for (i, ch) in text[start..end].char_indices() {
            if units >= pos.character {
                return start + i;
            }
            units += ch.len_utf16() as u32;
        }
        end
    }

    fn range(&self, text: &str, start: usize, end: usize) -> Range {
        Range::new(
            self.position(text, start),
            self.position(text, end.max(start)),
        )
    }
}

/// Applies one content change (a range edit, or the whole text when `range` is absent).
fn apply_change(text: &mut String, range: Option<Range>, new: &str) {
    match range {
        None => *text = new.to_string(),
        Some(r) => {
            let lines = LineIndex::new(text);
            let start = lines.offset(text, r.start);
            let end = lines.offset(text, r.end).max(start);
            text.replace_range(start..end, new);
        }
    }
}

// ---------------------------------------------------------------------------------------
// File URIs.

fn uri_to_path(uri: &Uri) -> Option<PathBuf> {
    let s = uri.as_str();
    let rest = s.strip_prefix("file://")?;
    // `file:///path` has an empty host; `file://host/path` is a network path.
    let path = if rest.starts_with('/') {
        rest.to_string()
    } else {
        format!("//{rest}")
    };
    let decoded = percent_decode(&path)?;
    // Windows: `/c:/dir` is `c:/dir`.
    let b = decoded.as_bytes();
    if cfg!(windows) && b.len() > 2 && b[0] == b'/' && b[2] == b':' {
        return Some(PathBuf::from(&decoded[1..]));
    }
    Some(PathBuf::from(decoded))
}

fn percent_decode(s: &str) -> Option<String> {
    let mut out = Vec::with_capacity(s.len());
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn path_to_uri(path: &Path) -> Option<Uri> {
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    let s = abs.to_string_lossy().replace('\\', "/");
    let mut out = String::from("file://");
    if !s.starts_with('/') {
        out.push('/');
    }
    for byte in s.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                out.push(byte as char)
            }
            _ => out.push_str(&format!("%{byte:02X}")),
        }
    }
    Uri::from_str(&out).ok()
}

// ---------------------------------------------------------------------------------------
// Analysis: load, check, index.

/// Everything known about one revision of a document.
pub struct Analysis {
    uri: Uri,
    revision: u64,
    text: Arc<String>,
    lines: LineIndex,
    /// The document's file in `loaded.map`.
    doc: FileId,
    loaded: driver::Loaded,
    /// Files other than the document that have a URI (files it `use`s).
    disk_files: HashMap<FileId, Uri>,
    program: Program,
    ir: robotc_sema::ir::Ir,
    tokens: Vec<Spanned>,
    index: Index,
    diagnostics: Vec<lsp_types::Diagnostic>,
    /// For each file other than the document, the `use` that brought it in.
    origins: HashMap<FileId, Span>,
    /// No errors so far: geometric verification may run.
    symbolically_sound: bool,
}

/// The geometric verification of one analysis: its diagnostics and the IR with the joint
/// solutions it found.
pub struct Verification {
    uri: Uri,
    revision: u64,
    diagnostics: Vec<lsp_types::Diagnostic>,
    ir: robotc_sema::ir::Ir,
}

/// Verifies geometrically, on its own thread so that a slow verification never delays the
/// symbolic diagnostics, hover or completion of newer text. Only the newest analysis of
/// each document waiting in the queue is verified; results for old text are dropped.
fn verifier(jobs: mpsc::Receiver<Arc<Analysis>>, events: mpsc::Sender<Event>) {
    while let Ok(first) = jobs.recv() {
        let mut latest = vec![first];
        while let Ok(a) = jobs.try_recv() {
            match latest.iter_mut().find(|x| x.uri == a.uri) {
                Some(slot) => *slot = a,
                None => latest.push(a),
            }
        }
        for a in latest {
            let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let mut ir = a.ir.clone();
                let found = robotc_verify::verify(&a.program, &a.loaded.map, &mut ir, None);
                let diagnostics = found
                    .iter()
                    .map(|d| a.convert_diagnostic(d, &a.origins))
                    .collect();
                (diagnostics, ir)
            }));
            let Ok((diagnostics, ir)) = attempt else {
                continue;
            };
            let v = Verification {
                uri: a.uri.clone(),
                revision: a.revision,
                diagnostics,
                ir,
            };
            if events.send(Event::Verified(Arc::new(v))).is_err() {
                return;
            }
        }
    }
}

fn analyze(uri: Uri, revision: u64, text: Arc<String>) -> Analysis {
    let path = uri_to_path(&uri);
    let name = path
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| uri.as_str().to_string());
    let LoadedDocument {
        loaded,
        doc,
        disk,
        origins,
    } = load_document(path.as_deref(), &name, &text);
    // Symbolic checking only: geometric verification comes later, from `verifier`.
    let compilation = driver::check_symbolic(&loaded, None);
    let symbolically_sound = !compilation.diagnostics.iter().any(Diagnostic::is_error);
    let mut lex_diags = Vec::new();
    let tokens = robotc_syntax::lexer::lex(&text, doc, &mut lex_diags);
    let disk_files: HashMap<FileId, Uri> = disk
        .iter()
        .filter_map(|(id, p)| Some((*id, path_to_uri(p)?)))
        .collect();
    let index = Index::build(&loaded, &compilation.program);
    let mut a = Analysis {
        uri,
        revision,
        lines: LineIndex::new(&text),
        text,
        doc,
        loaded,
        disk_files,
        program: compilation.program,
        ir: compilation.ir,
        tokens,
        index,
        diagnostics: Vec::new(),
        origins,
        symbolically_sound,
    };
    a.diagnostics = compilation
        .diagnostics
        .iter()
        .map(|d| a.convert_diagnostic(d, &a.origins))
        .collect();
    a
}

/// An analysis of a text the compiler could not check: positions only.
fn analyze_text_only(uri: Uri, revision: u64, text: Arc<String>) -> Analysis {
    let loaded = driver::new_loaded();
    Analysis {
        uri,
        revision,
        lines: LineIndex::new(&text),
        text,
        doc: FileId(u32::MAX),
        loaded,
        disk_files: HashMap::new(),
        program: Program::default(),
        ir: Default::default(),
        tokens: Vec::new(),
        index: Index::default(),
        diagnostics: Vec::new(),
        origins: HashMap::new(),
        symbolically_sound: false,
    }
}

/// A document with the files it uses.
struct LoadedDocument {
    loaded: driver::Loaded,
    /// The document's own file.
    doc: FileId,
    /// Files read from disk, with their paths.
    disk: Vec<(FileId, PathBuf)>,
    /// For each other file, the `use` in the document that brought it in.
    origins: HashMap<FileId, Span>,
}

/// Loads the document's text (not the file on disk: the editor's buffer may be unsaved)
/// and what it `use`s, as `robotc check` does. Problems in a used file are shown at the
/// `use` in the document that brought it in.
fn load_document(path: Option<&Path>, name: &str, text: &str) -> LoadedDocument {
    match driver::load_roots(vec![driver::Root::Buffer { name, text, path }]) {
        Ok(r) => LoadedDocument {
            doc: r.roots.first().copied().unwrap_or_default(),
            loaded: r.loaded,
            disk: r.disk,
            origins: r.origins,
        },
        // Only a root given as a path can fail to be read; the buffer is in memory.
        Err(_) => {
            let mut l = driver::new_loaded();
            let doc = driver::add_source(&mut l, name, text.as_bytes(), false);
            LoadedDocument {
                loaded: l,
                doc,
                disk: Vec::new(),
                origins: HashMap::new(),
            }
        }
    }
}

impl Analysis {
    fn file_text(&self, file: FileId) -> Option<&str> {
        if file == self.doc {
            return Some(&self.text);
        }
        self.loaded.map.try_get(file).map(|f| f.text.as_str())
    }

    /// The LSP location of a span, when its file is the document or a file on disk.
    fn location(&self, span: Span) -> Option<Location> {
        if span.file == self.doc {
            return Some(Location::new(self.uri.clone(), self.range(span)));
        }
        let uri = self.disk_files.get(&span.file)?;
        let text = self.file_text(span.file)?;
        let lines = LineIndex::new(text);
        Some(Location::new(
            uri.clone(),
            lines.range(text, span.start as usize, span.end as usize),
        ))
    }

    /// The range of a span in the document.
    fn range(&self, span: Span) -> Range {
        self.lines
            .range(&self.text, span.start as usize, span.end as usize)
    }

    fn offset(&self, pos: Position) -> usize {
        self.lines.offset(&self.text, pos)
    }

    /// Converts a compiler diagnostic. Problems in other files are shown at the `use` that
    /// brought the file in (or at the start of the document), with their own location.
    fn convert_diagnostic(
        &self,
        d: &Diagnostic,
        origins: &HashMap<FileId, Span>,
    ) -> lsp_types::Diagnostic {
        let primary = d.primary_span();
        let mut message = d.message.clone();
        let range = if primary.file == self.doc {
            self.range(primary)
        } else {
            let lc = self.loaded.map.line_col(primary);
            let name = self
                .loaded
                .map
                .try_get(primary.file)
                .map_or("?", |f| f.name.as_str());
            message = format!("{name}:{}:{}: {message}", lc.line, lc.column);
            origins
                .get(&primary.file)
                .map_or_else(Range::default, |s| self.range(*s))
        };
        if let Some(label) = d.labels.iter().find(|l| l.primary) {
            if !label.message.is_empty() {
                message.push('\n');
                message.push_str(&label.message);
            }
        }
        for note in &d.notes {
            message.push_str("\nnote: ");
            message.push_str(note);
        }
        if let Some(help) = &d.help {
            message.push_str("\nhelp: ");
            message.push_str(help);
        }
        let mut related: Vec<DiagnosticRelatedInformation> = d
            .labels
            .iter()
            .filter(|l| !l.primary)
            .filter_map(|l| {
                Some(DiagnosticRelatedInformation {
                    location: self.location(l.span)?,
                    message: if l.message.is_empty() {
                        "related".into()
                    } else {
                        l.message.clone()
                    },
                })
            })
            .collect();
        if primary.file != self.doc {
            if let Some(location) = self.location(primary) {
                related.insert(
                    0,
                    DiagnosticRelatedInformation {
                        location,
                        message: d.message.clone(),
                    },
                );
            }
        }
        lsp_types::Diagnostic {
            range,
            severity: Some(match d.severity {
                Severity::Error => DiagnosticSeverity::ERROR,
                Severity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(d.code.0.to_string())),
            source: Some("robotc".into()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..Default::default()
        }
    }

    fn skill_decl(&self, name: &str) -> Option<(FileId, &ast::SkillDecl)> {
        self.loaded.files.iter().find_map(|(id, f, _)| {
            f.items.iter().find_map(|i| match i {
                ast::Item::Skill(s) if s.name.name == name => Some((*id, s)),
                _ => None,
            })
        })
    }

    fn doc_ast(&self) -> Option<&ast::File> {
        self.loaded
            .files
            .iter()
            .find(|(id, _, _)| *id == self.doc)
            .map(|(_, f, _)| f)
    }
}

// ---------------------------------------------------------------------------------------
// The symbol index.

/// A named thing of a program, as the editor sees it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Sym {
    /// A name of the cell: an object, robot, tool or region.
    Cell(String),
    /// A slot of an object: owner, slot.
    Slot(String, String),
    /// A slot declared in a kind: kind, slot.
    KindSlot(String, String),
    Kind(String),
    Skill(String),
    Task(String),
    Fact(String),
    Grammar(String),
    /// A rule of a grammar: grammar, rule.
    Rule(String, String),
    /// A parameter, loop variable or grammar variable, scoped to where it is declared.
    Local(Span, String),
}

/// One occurrence of a name in a source file.
#[derive(Clone, Debug)]
struct Occurrence {
    span: Span,
    sym: Sym,
    is_def: bool,
    /// Where the thing is declared, when it is declared in a source.
    def: Option<Span>,
}

#[derive(Default)]
struct Index {
    occurrences: Vec<Occurrence>,
}

impl Index {
    fn build(loaded: &driver::Loaded, p: &Program) -> Index {
        let mut w = Walker {
            p,
            occ: Vec::new(),
            defs: HashMap::new(),
            scopes: Vec::new(),
            grammar: String::new(),
            in_grammar: false,
        };
        for (_, file, _) in &loaded.files {
            w.file(file);
        }
        let Walker {
            mut occ, mut defs, ..
        } = w;
        // Slots are declared in many ways (one by one, in grids, by `stackable`, through a
        // kind); the checker knows where each came from.
        for s in &p.slots {
            let owner = &p.objects[s.owner].name;
            defs.entry(Sym::Slot(owner.clone(), s.name.clone()))
                .or_insert(s.span);
        }
        for k in &p.kinds {
            for s in &k.props.slots {
                defs.entry(Sym::KindSlot(k.name.clone(), s.name.clone()))
                    .or_insert(s.span);
            }
        }
        for o in &mut occ {
            o.def = defs.get(&o.sym).copied().filter(|s| *s != Span::default());
        }
        Index { occurrences: occ }
    }

    /// The occurrence under a byte offset of a file (a cursor just after a name counts).
    fn at(&self, file: FileId, offset: usize) -> Option<&Occurrence> {
        let offset = offset as u32;
        let inside = |o: &&Occurrence| o.span.file == file && o.span.start <= offset;
        self.occurrences
            .iter()
            .filter(inside)
            .find(|o| offset < o.span.end)
            .or_else(|| {
                self.occurrences
                    .iter()
                    .filter(inside)
                    .find(|o| offset == o.span.end)
            })
    }

    /// Whether two occurrences name the same thing: the same declaration, or (for things
    /// without one in a source, such as categories) the same name.
    fn same(a: &Occurrence, b: &Occurrence) -> bool {
        match (a.def, b.def) {
            (Some(x), Some(y)) => x == y,
            (None, None) => a.sym == b.sym,
            _ => false,
        }
    }
}

struct Walker<'a> {
    p: &'a Program,
    occ: Vec<Occurrence>,
    defs: HashMap<Sym, Span>,
    scopes: Vec<Vec<(String, Sym)>>,
    grammar: String,
    in_grammar: bool,
}

impl Walker<'_> {
    fn push(&mut self, id: &ast::Ident, sym: Sym, is_def: bool) {
        if is_def {
            self.defs.entry(sym.clone()).or_insert(id.span);
        }
        self.occ.push(Occurrence {
            span: id.span,
            sym,
            is_def,
            def: None,
        });
    }

    fn is_cell_name(&self, name: &str) -> bool {
        let p = self.p;
        p.objects.iter().any(|o| o.name == name)
            || p.regions.iter().any(|r| r.name == name)
            || p.robots
                .iter()
                .any(|r| r.name == name || r.tool.as_ref().is_some_and(|t| t.name == name))
    }

    fn is_kind(&self, name: &str) -> bool {
        self.p.kinds.iter().any(|k| k.name == name)
    }

    fn local(&self, name: &str) -> Option<Sym> {
        self.scopes.iter().rev().find_map(|s| {
            s.iter()
                .rev()
                .find(|(n, _)| n == name)
                .map(|(_, s)| s.clone())
        })
    }

    fn declare_local(&mut self, id: &ast::Ident, scope: Span) {
        let sym = Sym::Local(scope, id.name.to_string());
        if let Some(s) = self.scopes.last_mut() {
            s.push((id.name.to_string(), sym.clone()));
        }
        self.push(id, sym, true);
    }

    fn file(&mut self, f: &ast::File) {
        for item in &f.items {
            match item {
                ast::Item::Use(_) => {}
                ast::Item::Cell(c) => self.cell(c),
                ast::Item::Kind(k) => self.kind(k),
                ast::Item::Skill(s) => self.skill(s),
                ast::Item::Task(t) => {
                    self.push(&t.name, Sym::Task(t.name.name.to_string()), true);
                    for s in t.body.iter() {
                        self.stmt(s);
                    }
                }
                ast::Item::Grammar(g) => self.grammar(g),
                ast::Item::Fact(f) => {
                    self.push(&f.name, Sym::Fact(f.name.name.to_string()), true);
                    for t in &f.params {
                        self.type_expr(t);
                    }
                }
            }
        }
    }

    fn cell(&mut self, c: &ast::CellDecl) {
        for item in &c.items {
            match item {
                ast::CellItem::Kind(k) => self.kind(k),
                ast::CellItem::Initially(cond, _) => self.cond(cond),
                ast::CellItem::Clause(cl) => match cl.head.name.as_str() {
                    "object" => {
                        let owner = cl.decl.as_ref().map(|(n, _)| n.name.clone());
                        if let Some((name, kind)) = &cl.decl {
                            self.push(name, Sym::Cell(name.name.to_string()), true);
                            self.push(kind, Sym::Kind(kind.name.to_string()), false);
                        }
                        self.args(&cl.args);
                        if let Some(owner) = owner {
                            self.props(cl.body.as_deref().unwrap_or(&[]), |s| {
                                Sym::Slot(owner.to_string(), s)
                            });
                        }
                    }
                    "robot" => {
                        if let Some((name, _model)) = &cl.decl {
                            self.push(name, Sym::Cell(name.name.to_string()), true);
                        }
                        for b in cl.body.iter().flatten() {
                            if let ("tool", Some((name, _))) = (b.head.name.as_str(), &b.decl) {
                                self.push(name, Sym::Cell(name.name.to_string()), true);
                            }
                        }
                    }
                    "region" => {
                        let mut args = cl.args.iter();
                        if let Some(ast::Arg::Expr(ast::Expr {
                            kind: ast::ExprKind::Path(path),
                            ..
                        })) = args.next()
                        {
                            if let [name] = &path[..] {
                                self.push(name, Sym::Cell(name.name.to_string()), true);
                            }
                        }
                        let rest: Vec<ast::Arg> = args.cloned().collect();
                        self.args(&rest);
                    }
                    _ => self.args(&cl.args),
                },
            }
        }
    }

    fn kind(&mut self, k: &ast::KindDecl) {
        self.push(&k.name, Sym::Kind(k.name.name.to_string()), true);
        self.push(&k.parent, Sym::Kind(k.parent.name.to_string()), false);
        let kind = k.name.name.clone();
        self.props(&k.body, |s| Sym::KindSlot(kind.to_string(), s));
    }

    /// Properties of an object or kind: records the slots declared one by one.
    fn props(&mut self, body: &[ast::Clause], slot: impl Fn(String) -> Sym) {
        for c in body {
            if c.head.name == "slot" {
                if let Some(ast::Arg::Expr(ast::Expr {
                    kind: ast::ExprKind::Path(path),
                    ..
                })) = c.args.first()
                {
                    if let [name] = &path[..] {
                        self.push(name, slot(name.name.to_string()), true);
                    }
                }
            }
        }
    }

    fn type_expr(&mut self, t: &ast::TypeExpr) {
        for alt in &t.alternatives {
            if self.is_kind(&alt.name) {
                self.push(alt, Sym::Kind(alt.name.to_string()), false);
            }
        }
    }

    fn skill(&mut self, s: &ast::SkillDecl) {
        self.push(&s.name, Sym::Skill(s.name.name.to_string()), true);
        self.scopes.push(Vec::new());
        for p in &s.params {
            self.declare_local(&p.name, s.span);
            self.type_expr(&p.ty);
        }
        for item in &s.body {
            match item {
                ast::SkillItem::Requires(c, _) | ast::SkillItem::Ensures(c, _) => self.cond(c),
                ast::SkillItem::Stmt(st) => self.stmt(st),
            }
        }
        self.scopes.pop();
    }

    fn stmt(&mut self, s: &ast::Stmt) {
        match s {
            ast::Stmt::Call(c) => {
                let name = &c.name.name;
                if self.p.skill_named(name).is_some() {
                    self.push(&c.name, Sym::Skill(name.to_string()), false);
                } else if self.p.task_named(name).is_some() {
                    self.push(&c.name, Sym::Task(name.to_string()), false);
                }
                self.args(&c.args);
            }
            ast::Stmt::For(f) => {
                for l in &f.lists {
                    self.expr(l);
                }
                self.scopes.push(Vec::new());
                for v in &f.vars {
                    self.declare_local(v, f.span);
                }
                for b in &f.body {
                    self.stmt(b);
                }
                self.scopes.pop();
            }
        }
    }

    fn args(&mut self, args: &[ast::Arg]) {
        for a in args {
            match a {
                ast::Arg::Expr(e) => self.expr(e),
                ast::Arg::In(_) => {}
                ast::Arg::Typed(_, t) => {
                    if self.is_kind(&t.name) {
                        self.push(t, Sym::Kind(t.name.to_string()), false);
                    }
                }
            }
        }
    }

    fn cond(&mut self, c: &ast::Cond) {
        match c {
            ast::Cond::Or(list, _) | ast::Cond::And(list, _) => {
                for c in list {
                    self.cond(c);
                }
            }
            ast::Cond::Not(c, _) => self.cond(c),
            ast::Cond::Atom(a) => {
                if self.p.facts.iter().any(|f| f.name == a.name.name) {
                    self.push(&a.name, Sym::Fact(a.name.name.to_string()), false);
                }
                for e in &a.args {
                    self.expr(e);
                }
            }
            ast::Cond::Bool(..) => {}
        }
    }

    /// A name used as a value: a local, a name of the cell, or (in a grammar) a new
    /// variable bound by the rule.
    fn name(&mut self, id: &ast::Ident) -> Option<Sym> {
        if let Some(sym) = self.local(&id.name) {
            self.push(id, sym.clone(), false);
            return Some(sym);
        }
        if self.is_cell_name(&id.name) {
            let sym = Sym::Cell(id.name.to_string());
            self.push(id, sym.clone(), false);
            return Some(sym);
        }
        if self.in_grammar && id.name != "_" {
            let scope = self.scope_span();
            self.declare_local(id, scope);
            return self.local(&id.name);
        }
        None
    }

    fn scope_span(&self) -> Span {
        self.scopes
            .last()
            .and_then(|s| s.first())
            .and_then(|(_, sym)| match sym {
                Sym::Local(scope, _) => Some(*scope),
                _ => None,
            })
            .unwrap_or_default()
    }

    fn path(&mut self, path: &[ast::Ident]) -> Option<String> {
        let first = path.first()?;
        let sym = self.name(first);
        match (sym, path.get(1)) {
            (Some(Sym::Cell(owner)), Some(slot)) => {
                self.push(slot, Sym::Slot(owner.clone(), slot.name.to_string()), false);
                Some(owner)
            }
            (Some(Sym::Cell(owner)), None) => Some(owner),
            _ => None,
        }
    }

    fn expr(&mut self, e: &ast::Expr) {
        match &e.kind {
            ast::ExprKind::Number { .. } | ast::ExprKind::Str(_) | ast::ExprKind::Bool(_) => {}
            ast::ExprKind::List { items, .. } => {
                for i in items {
                    self.expr(i);
                }
            }
            ast::ExprKind::Path(p) => {
                self.path(p);
            }
            ast::ExprKind::Range(a, b) => {
                let owner = self.path(a);
                match (owner, a.len(), b.as_slice()) {
                    // `palette.L1..L9`: the end is a slot of the same object.
                    (Some(owner), 2, [slot]) => {
                        self.push(slot, Sym::Slot(owner, slot.name.to_string()), false);
                    }
                    _ => {
                        self.path(b);
                    }
                }
            }
            ast::ExprKind::Call(name, args) => {
                if self.p.facts.iter().any(|f| f.name == name.name) {
                    self.push(name, Sym::Fact(name.name.to_string()), false);
                } else if self.in_grammar && self.p.skill_named(&name.name).is_some() {
                    self.push(name, Sym::Skill(name.name.to_string()), false);
                }
                for a in args {
                    self.expr(a);
                }
            }
            ast::ExprKind::Any(k) => {
                if self.is_kind(&k.name) {
                    self.push(k, Sym::Kind(k.name.to_string()), false);
                }
            }
        }
    }

    fn grammar(&mut self, g: &ast::GrammarDecl) {
        self.push(&g.name, Sym::Grammar(g.name.name.to_string()), true);
        self.grammar = g.name.name.to_string();
        for r in &g.rules {
            self.push(
                &r.name,
                Sym::Rule(self.grammar.clone(), r.name.name.to_string()),
                true,
            );
        }
        self.in_grammar = true;
        for r in &g.rules {
            self.scopes.push(Vec::new());
            for p in &r.params {
                self.declare_local(p, r.span);
            }
            for alt in &r.alternatives {
                // Each alternative binds its own variables, beside the rule's parameters.
                self.scopes
                    .push(vec![(String::new(), Sym::Local(alt.span, String::new()))]);
                self.alternative(alt);
                self.scopes.pop();
            }
            self.scopes.pop();
        }
        self.in_grammar = false;
    }

    fn alternative(&mut self, alt: &ast::Alternative) {
        for t in &alt.terms {
            self.term(t);
        }
        for action in &alt.actions {
            match action {
                ast::Action::Call(name, args, _) => {
                    if self.p.skill_named(&name.name).is_some() {
                        self.push(name, Sym::Skill(name.name.to_string()), false);
                    } else if self.p.facts.iter().any(|f| f.name == name.name) {
                        self.push(name, Sym::Fact(name.name.to_string()), false);
                    }
                    for a in args {
                        self.expr(a);
                    }
                }
                ast::Action::Bind(name, e, _) => {
                    self.expr(e);
                    self.name(name);
                }
            }
        }
    }

    fn term(&mut self, t: &ast::Term) {
        match t {
            ast::Term::Words(..) | ast::Term::Wildcard(_) => {}
            ast::Term::Optional(terms, _) => {
                for t in terms {
                    self.term(t);
                }
            }
            ast::Term::RuleRef(name, args, _) => {
                self.push(
                    name,
                    Sym::Rule(self.grammar.clone(), name.name.to_string()),
                    false,
                );
                for a in args {
                    self.name(a);
                }
            }
            ast::Term::Modality { binder, .. } => {
                if let ast::ModalityBinder::Var(v) = binder {
                    self.name(v);
                }
            }
            ast::Term::Group(alts, _) => {
                for a in alts {
                    for t in &a.terms {
                        self.term(t);
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Hover.

fn num(v: f64) -> String {
    let r = (v * 1000.0).round() / 1000.0;
    let r = if r == 0.0 { 0.0 } else { r }; // no `-0`
    format!("{r}")
}

fn pose_text(pose: &LocalPose) -> String {
    let mm: Vec<String> = pose.xyz.iter().map(|v| num(v * 1000.0)).collect();
    let deg: Vec<String> = pose.rpy.iter().map(|v| num(v.to_degrees())).collect();
    format!("at [{}] mm rot [{}] deg", mm.join(", "), deg.join(", "))
}

fn parent_text(p: &Program, parent: Parent) -> String {
    match parent {
        Parent::World => "in the cell".into(),
        Parent::Object(o) => format!("on `{}`", p.objects[o].name),
        Parent::Slot(s) => format!("in `{}`", p.slot_path(s)),
    }
}

fn kind_chain(p: &Program, mut k: usize) -> String {
    let mut names = vec![p.kinds[k].name.clone()];
    while let Some(parent) = p.kinds[k].parent {
        names.push(p.kinds[parent].name.clone());
        k = parent;
    }
    names.join(" → ")
}

fn signature(s: &ast::SkillDecl) -> String {
    let params: Vec<String> = s
        .params
        .iter()
        .map(|p| {
            let ty: Vec<&str> = p.ty.alternatives.iter().map(|a| a.name.as_str()).collect();
            match &p.label {
                Some(l) => format!("{} {}: {}", l.name, p.name.name, ty.join(" | ")),
                None => format!("{}: {}", p.name.name, ty.join(" | ")),
            }
        })
        .collect();
    format!("skill {}({})", s.name.name, params.join(", "))
}

/// What hover says about a motion primitive.
fn primitive_doc(name: &str) -> Option<&'static str> {
    Some(match name {
        "approach" => "`approach T [by D]`: joint move to `D` before target `T` (default: the grasp's approach distance)",
        "joint" => "`joint to T [speed S]`: joint-interpolated move",
        "linear" => "`linear to T [speed S]`: straight-line move of the TCP",
        "guarded" => "`guarded linear to T until F [speed S]`: linear move that stops at contact force `F`",
        "wait" => "`wait D` pauses; `wait force F timeout D` waits until the external force exceeds `F` (handover)",
        "rotate" => "`rotate A torque TQ`: turn the tool by `A` with a torque limit (screwing)",
        "retract" => "`retract [D]`: move back along the tool axis (default 50 mm)",
        "open" => "`open`: open the gripper",
        "close" => "`close`: close the gripper",
        "attach" => "`attach o`: `o` moves with the gripper from now on",
        "detach" => "`detach o`: `o` stays where it is released",
        _ => return None,
    })
}

fn markdown(value: String) -> HoverContents {
    HoverContents::Markup(MarkupContent {
        kind: MarkupKind::Markdown,
        value,
    })
}

fn code_block(text: &str) -> String {
    format!("```robo\n{text}\n```")
}

fn hover(a: &Analysis, verification: Option<&Verification>, pos: Position) -> Option<Hover> {
    let offset = a.offset(pos);
    if let Some(occ) = a.index.at(a.doc, offset) {
        let mut value = hover_symbol(a, &occ.sym)?;
        if let Some(v) = verification {
            value += &reachability(a, v, offset);
        }
        return Some(Hover {
            contents: markdown(value),
            range: Some(a.range(occ.span)),
        });
    }
    // Words the index does not hold: units and motion primitives.
    let (start, tok, end) = a
        .tokens
        .iter()
        .find(|(s, _, e)| *s <= offset && offset <= *e && s < e)?;
    let value = match tok {
        Tok::Unit(u) => {
            let unit = robotc_units::unit(u)?;
            format!(
                "unit `{}`: {} ({} in SI units)",
                unit.name,
                unit.dimension.describe(),
                num(unit.to_si)
            )
        }
        Tok::Ident(w) => primitive_doc(w)?.to_string(),
        _ => return None,
    };
    Some(Hover {
        contents: markdown(value),
        range: Some(a.lines.range(&a.text, *start, *end)),
    })
}

/// What geometric verification found for the task statement under the cursor: each of its
/// motions, reached or not.
fn reachability(a: &Analysis, v: &Verification, offset: usize) -> String {
    let offset = offset as u32;
    let mut steps =
        v.ir.tasks
            .iter()
            .flat_map(|t| &t.steps)
            .filter(|s| s.span.file == a.doc && s.span.start <= offset && offset <= s.span.end);
    let mut lines = Vec::new();
    // One statement may run several times (loops); its first run is enough here.
    if let Some(step) = steps.next() {
        for m in &step.motions {
            let kind = serde_json::to_value(&m.motion)
                .ok()
                .and_then(|j| j["kind"].as_str().map(str::to_string))
                .unwrap_or_else(|| "motion".into());
            lines.push(match &m.solution {
                Some(s) => {
                    let deg: Vec<String> =
                        s.joints_rad.iter().map(|j| num(j.to_degrees())).collect();
                    format!(
                        "- `{kind}` ({}): reachable, joints [{}] deg, {} samples checked",
                        m.skill,
                        deg.join(", "),
                        s.samples_checked
                    )
                }
                None => format!("- `{kind}` ({}): no target to solve", m.skill),
            });
        }
    }
    if lines.is_empty() {
        return String::new();
    }
    format!("\n\n**Geometric verification**\n\n{}", lines.join("\n"))
}

fn hover_symbol(a: &Analysis, sym: &Sym) -> Option<String> {
    let p = &a.program;
    Some(match sym {
        Sym::Cell(name) => {
            if let Some(o) = p.objects.iter().find(|o| &o.name == name) {
                let kind = &p.kinds[o.kind];
                let mut s = code_block(&format!(
                    "object {}: {} ({})",
                    o.name,
                    kind.name,
                    if o.human { "human" } else { o.category.name() }
                ));
                s += &format!(
                    "\n\n{}, {} relative to it",
                    parent_text(p, o.parent),
                    pose_text(&o.offset)
                );
                s += &format!("\n\nkind: {}", kind_chain(p, o.kind));
                if let Some(size) = o.props.size {
                    let mm: Vec<String> = size.iter().map(|v| num(v * 1000.0)).collect();
                    s += &format!(" · size [{}] mm", mm.join(", "));
                }
                if let Some(m) = o.props.mass {
                    s += &format!(" · mass {} kg", num(m));
                }
                if o.stackable() {
                    s += " · stackable";
                }
                if let Some(l) = &o.props.label {
                    s += &format!(" · label \"{l}\"");
                }
                s += &format!("\n\n{}", o.category.rule());
                s
            } else if let Some(r) = p.robots.iter().find(|r| &r.name == name) {
                let mut s = code_block(&format!("robot {}: {}", r.name, r.model));
                s += &format!("\n\nbase {}", pose_text(&r.base));
                if let Some(t) = &r.tool {
                    s += &format!("\n\ntool `{}`: {}", t.name, t.model);
                }
                s
            } else if let Some((r, t)) = p
                .robots
                .iter()
                .find_map(|r| r.tool.as_ref().filter(|t| &t.name == name).map(|t| (r, t)))
            {
                let mut s = code_block(&format!("tool {}: {}", t.name, t.model));
                s += &format!(
                    "\n\non robot `{}` · tcp {} · mass {} kg",
                    r.name,
                    pose_text(&t.tcp),
                    num(t.mass)
                );
                for sig in &t.signals {
                    s += &format!("\n\nsignal `{}`: {} {}", sig.name, sig.direction, sig.index);
                }
                s
            } else if let Some(r) = p.regions.iter().find(|r| &r.name == name) {
                let mut s = code_block(&format!("region {}", r.name));
                let mm: Vec<String> = r.extent.iter().map(|v| num(v * 1000.0)).collect();
                s += &format!(
                    "\n\n{}, {} · size [{}] mm",
                    parent_text(p, r.parent),
                    pose_text(&r.center),
                    mm.join(", ")
                );
                s
            } else {
                return None;
            }
        }
        Sym::Slot(owner, slot) => {
            let o = p.object_named(owner)?;
            let id = p.slot_named(o, slot)?;
            let sl = &p.slots[id];
            let mut s = code_block(&format!("slot {}.{}", owner, slot));
            s += &format!("\n\n{} relative to `{owner}`", pose_text(&sl.pose));
            let held: Vec<&str> = p
                .objects
                .iter()
                .filter(|x| x.parent == Parent::Slot(id))
                .map(|x| x.name.as_str())
                .collect();
            s += &if held.is_empty() {
                "\n\nempty at the start".to_string()
            } else {
                format!("\n\nholds `{}` at the start", held.join("`, `"))
            };
            s
        }
        Sym::KindSlot(kind, slot) => {
            let k = p.kinds.iter().find(|k| &k.name == kind)?;
            let sl = k.props.slots.iter().find(|s| &s.name == slot)?;
            format!(
                "{}\n\n{} relative to each `{kind}`",
                code_block(&format!("slot {slot}")),
                pose_text(&sl.pose)
            )
        }
        Sym::Kind(name) => {
            let id = p.kinds.iter().position(|k| &k.name == name)?;
            let k = &p.kinds[id];
            if k.parent.is_none() {
                let rule = Category::from_name(name).map_or(
                    "the operator of a handover: it cannot be picked",
                    Category::rule,
                );
                return Some(format!(
                    "{}\n\n{rule}",
                    code_block(&format!("{name}  // category"))
                ));
            }
            let count = p.objects.iter().filter(|o| p.kind_is(o.kind, id)).count();
            let mut s = code_block(&format!(
                "kind {}: {}",
                k.name,
                k.parent.map_or("?", |x| p.kinds[x].name.as_str())
            ));
            s += &format!(
                "\n\n{} · category {} · {count} object{}",
                kind_chain(p, id),
                k.category.name(),
                if count == 1 { "" } else { "s" }
            );
            if let Some(size) = k.props.size {
                let mm: Vec<String> = size.iter().map(|v| num(v * 1000.0)).collect();
                s += &format!(" · size [{}] mm", mm.join(", "));
            }
            if let Some(m) = k.props.mass {
                s += &format!(" · mass {} kg", num(m));
            }
            if k.props.stackable == Some(true) {
                s += " · stackable";
            }
            s
        }
        Sym::Skill(name) => {
            let (file, decl) = a.skill_decl(name)?;
            let text = a.file_text(file).unwrap_or("");
            let snippet = |span: Span| text.get(span.range()).unwrap_or("").trim().to_string();
            let mut lines = vec![signature(decl)];
            for item in &decl.body {
                match item {
                    ast::SkillItem::Requires(c, _) => {
                        lines.push(format!("    requires {}", snippet(c.span())))
                    }
                    ast::SkillItem::Ensures(c, _) => {
                        lines.push(format!("    ensures {}", snippet(c.span())))
                    }
                    ast::SkillItem::Stmt(_) => {}
                }
            }
            let from_std = p.skills.iter().any(|s| &s.name == name && s.from_stdlib);
            let mut s = code_block(&lines.join("\n"));
            if from_std {
                s += "\n\nfrom the standard library";
            }
            s
        }
        Sym::Task(name) => {
            let t = p.tasks.iter().find(|t| &t.name == name)?;
            let mut s = code_block(&format!("task {}", t.name));
            if let Some(ir) = a.ir.tasks.iter().find(|x| &x.name == name) {
                let motions: usize = ir.steps.iter().map(|s| s.motions.len()).sum();
                let solved: usize = ir
                    .steps
                    .iter()
                    .flat_map(|s| &s.motions)
                    .filter(|m| m.solution.is_some())
                    .count();
                s += &format!(
                    "\n\n{} skill step{}, {motions} motion{}, verified from the cell's initial state",
                    ir.steps.len(),
                    if ir.steps.len() == 1 { "" } else { "s" },
                    if motions == 1 { "" } else { "s" },
                );
                if solved > 0 {
                    s += &format!(" · {solved} of {motions} motions have a joint solution");
                }
            }
            s
        }
        Sym::Fact(name) => {
            let f = p.facts.iter().find(|f| &f.name == name)?;
            format!(
                "{}\n\na user relation with {} argument{}",
                code_block(&format!("fact {}", f.name)),
                f.arity,
                if f.arity == 1 { "" } else { "s" }
            )
        }
        Sym::Grammar(name) => {
            let g = p.grammars.iter().find(|g| &g.name.name == name)?;
            format!(
                "{}\n\n{} rules",
                code_block(&format!("grammar {name}")),
                g.rules.len()
            )
        }
        Sym::Rule(grammar, rule) => {
            let g = p.grammars.iter().find(|g| &g.name.name == grammar)?;
            let r = g.rules.iter().find(|r| &r.name.name == rule)?;
            let params: Vec<&str> = r.params.iter().map(|p| p.name.as_str()).collect();
            let head = if params.is_empty() {
                format!("rule {rule}")
            } else {
                format!("rule {rule}({})", params.join(", "))
            };
            format!(
                "{}\n\nin grammar `{grammar}` · {} alternative{}",
                code_block(&head),
                r.alternatives.len(),
                if r.alternatives.len() == 1 { "" } else { "s" }
            )
        }
        Sym::Local(scope, name) => {
            // A skill parameter shows its accepted kinds; other locals just their role.
            let param = a.loaded.files.iter().find_map(|(_, f, _)| {
                f.items.iter().find_map(|i| match i {
                    ast::Item::Skill(s) if s.span == *scope => s
                        .params
                        .iter()
                        .find(|p| &p.name.name == name)
                        .map(|p| (s, p)),
                    _ => None,
                })
            });
            match param {
                Some((s, prm)) => {
                    let ty: Vec<&str> = prm
                        .ty
                        .alternatives
                        .iter()
                        .map(|a| a.name.as_str())
                        .collect();
                    format!(
                        "{}\n\nparameter of skill `{}`",
                        code_block(&format!("{}: {}", name, ty.join(" | "))),
                        s.name.name
                    )
                }
                None => code_block(name) + "\n\nvariable",
            }
        }
    })
}

// ---------------------------------------------------------------------------------------
// Definition and references.

fn definition(a: &Analysis, pos: Position) -> Option<Location> {
    let occ = a.index.at(a.doc, a.offset(pos))?;
    a.location(occ.def?)
}

fn references(a: &Analysis, pos: Position, include_declaration: bool) -> Vec<Location> {
    let Some(target) = a.index.at(a.doc, a.offset(pos)) else {
        return Vec::new();
    };
    let mut out: Vec<Location> = a
        .index
        .occurrences
        .iter()
        .filter(|o| Index::same(o, target))
        .filter(|o| include_declaration || !o.is_def)
        .filter_map(|o| a.location(o.span))
        .collect();
    if include_declaration {
        // A declaration the walker does not visit by name (a slot grid, `stackable`).
        if let Some(loc) = target.def.and_then(|d| a.location(d)) {
            if !out.contains(&loc) {
                out.insert(0, loc);
            }
        }
    }
    out.dedup();
    out
}

// ---------------------------------------------------------------------------------------
// Completion.

/// The conditions every program has (docs/language.md, "Facts and conditions").
const BUILTIN_CONDITIONS: &[(&str, &str)] = &[
    ("hand_empty", "the gripper holds nothing"),
    ("holding", "holding(o): the gripper holds o"),
    ("clear", "clear(o): nothing is on or in o"),
    ("free", "free(l): nothing is in slot l"),
    ("at", "at(o, l): o is in slot or region l"),
    ("on", "on(a, b): a is on b"),
    ("stackable", "stackable(o): o's kind is stackable"),
    ("handed", "handed(o): o was handed to an operator"),
    ("fastened", "fastened(a, b): a recorded relation"),
    ("aligned", "aligned(a, b): a recorded relation"),
];

/// Motion targets.
const TARGETS: &[(&str, &str)] = &[
    ("grasp", "grasp(o[, name]): the TCP pose grasping o"),
    (
        "place",
        "place(o, l): where the TCP is when the held o sits at l",
    ),
    ("above", "above(T, D): target T lifted by D"),
    ("hand", "hand(operator): the operator's hand"),
    ("here", "the current pose"),
];

/// Where the cursor is, for choosing what to offer.
#[derive(Copy, Clone, PartialEq, Debug)]
enum Context {
    Skill,
    Task,
    Cell,
    Grammar,
    TopLevel,
}

fn context_at(a: &Analysis, offset: usize) -> Context {
    let Some(file) = a.doc_ast() else {
        return Context::TopLevel;
    };
    let inside = |s: Span| (s.start as usize) < offset && offset <= s.end as usize;
    for item in &file.items {
        match item {
            ast::Item::Skill(s) if inside(s.span) => return Context::Skill,
            ast::Item::Task(t) if inside(t.span) => return Context::Task,
            ast::Item::Cell(c) if inside(c.span) => return Context::Cell,
            ast::Item::Grammar(g) if inside(g.span) => return Context::Grammar,
            _ => {}
        }
    }
    Context::TopLevel
}

fn item(
    label: impl Into<String>,
    kind: CompletionItemKind,
    detail: impl Into<String>,
) -> CompletionItem {
    CompletionItem {
        label: label.into(),
        kind: Some(kind),
        detail: Some(detail.into()),
        ..Default::default()
    }
}

fn completion(a: &Analysis, fallback: Option<&Analysis>, pos: Position) -> Vec<CompletionItem> {
    let offset = a.offset(pos);
    // Names come from the newest analysis that has a cell, so completion keeps working
    // while the cell itself is being edited.
    let names = match fallback {
        Some(f) if a.program.cell_name.is_none() => &f.program,
        _ => &a.program,
    };
    // The token being typed (if the cursor is at the end of or inside a word) and the
    // tokens before it.
    let before: Vec<&Spanned> = a.tokens.iter().filter(|(s, _, _)| *s < offset).collect();
    let (typing, prev) = match before.last() {
        Some(t @ (_, Tok::Ident(_) | Tok::Unit(_), e)) if *e >= offset => {
            (Some(*t), before.len().checked_sub(2).map(|i| before[i]))
        }
        Some(t) => (None, Some(*t)),
        None => (None, None),
    };
    let prev_tok = prev.map(|(_, t, _)| t);

    // `palette.` → the slots of `palette`.
    if let Some(Tok::Dot) = prev_tok {
        let owner_idx = before.len() - if typing.is_some() { 3 } else { 2 };
        if let Some((_, Tok::Ident(owner), _)) = before.get(owner_idx).copied() {
            let Some(o) = names.object_named(owner) else {
                return Vec::new();
            };
            return names
                .slots
                .iter()
                .filter(|s| s.owner == o)
                .map(|s| {
                    item(
                        &s.name,
                        CompletionItemKind::FIELD,
                        format!("slot of {owner}"),
                    )
                })
                .collect();
        }
        return Vec::new();
    }

    // After a number or a vector: units.
    let unit_context = matches!(typing, Some((_, Tok::Unit(_), _)))
        || matches!(prev_tok, Some(Tok::Number(_) | Tok::RBracket));
    if unit_context {
        return robotc_units::UNITS
            .iter()
            .map(|u| {
                let mut it = item(u.name, CompletionItemKind::UNIT, u.dimension.describe());
                // `mm/s` holds a `/`, which is not part of a word: replace what was typed.
                if let Some((s, _, _)) = typing {
                    it.text_edit = Some(lsp_types::CompletionTextEdit::Edit(lsp_types::TextEdit {
                        range: a.lines.range(&a.text, *s, offset),
                        new_text: u.name.to_string(),
                    }));
                    it.filter_text = Some(u.name.to_string());
                }
                it
            })
            .collect();
    }

    // `<` in a grammar: its rules.
    let context = context_at(a, offset);
    if context == Context::Grammar {
        if let Some(Tok::Lt) = prev_tok {
            return a
                .program
                .grammars
                .iter()
                .filter(|g| g.span.file == a.doc)
                .flat_map(|g| &g.rules)
                .map(|r| item(&r.name.name, CompletionItemKind::FUNCTION, "rule"))
                .collect();
        }
    }

    let mut out: Vec<CompletionItem> = Vec::new();
    let mut add = |mut it: CompletionItem, rank: u8| {
        it.sort_text = Some(format!("{rank}{}", it.label));
        out.push(it);
    };
    let locations = matches!(context, Context::Task | Context::Cell | Context::TopLevel);
    for o in &names.objects {
        let kind = &names.kinds[o.kind];
        add(
            item(
                &o.name,
                CompletionItemKind::VARIABLE,
                format!("object: {}", kind.name),
            ),
            1,
        );
    }
    for r in &names.regions {
        add(item(&r.name, CompletionItemKind::VARIABLE, "region"), 1);
    }
    if locations {
        for (i, s) in names.slots.iter().enumerate() {
            add(
                item(names.slot_path(i), CompletionItemKind::FIELD, "slot"),
                if s.name == "top" { 4 } else { 3 },
            );
        }
    }
    for s in &names.skills {
        let detail = a
            .skill_decl(&s.name)
            .map(|(_, d)| signature(d))
            .unwrap_or_else(|| format!("skill {}", s.name));
        add(
            item(&s.name, CompletionItemKind::FUNCTION, detail),
            if matches!(context, Context::Task | Context::Skill) {
                0
            } else {
                2
            },
        );
    }
    if matches!(context, Context::Task | Context::TopLevel) {
        for t in &names.tasks {
            add(item(&t.name, CompletionItemKind::MODULE, "task"), 2);
        }
    }
    for k in &names.kinds {
        let detail = match k.parent {
            Some(p) => format!("kind: {}", names.kinds[p].name),
            None => "category".to_string(),
        };
        add(item(&k.name, CompletionItemKind::CLASS, detail), 5);
    }
    if matches!(context, Context::Skill | Context::TopLevel) {
        for prim in robotc_sema::skills::PRIMITIVES {
            let doc = primitive_doc(prim).unwrap_or("motion primitive");
            add(item(*prim, CompletionItemKind::KEYWORD, doc), 0);
        }
        for f in &names.facts {
            add(item(&f.name, CompletionItemKind::INTERFACE, "fact"), 5);
        }
        for (word, what) in BUILTIN_CONDITIONS {
            add(item(*word, CompletionItemKind::INTERFACE, *what), 4);
        }
        for (word, what) in TARGETS {
            add(item(*word, CompletionItemKind::FUNCTION, *what), 3);
        }
    }
    // Parameters and loop variables in scope.
    let scoped: Vec<&Occurrence> = a
        .index
        .occurrences
        .iter()
        .filter(|o| o.is_def && o.span.file == a.doc)
        .filter(|o| matches!(&o.sym, Sym::Local(scope, _) if scope.start as usize <= offset && offset <= scope.end as usize))
        .collect();
    for o in scoped {
        if let Sym::Local(_, name) = &o.sym {
            if !name.is_empty() {
                add(item(name, CompletionItemKind::VARIABLE, "parameter"), 0);
            }
        }
    }
    for (kw, _) in robotc_syntax::lexer::KEYWORDS {
        add(item(*kw, CompletionItemKind::KEYWORD, "keyword"), 6);
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|i| seen.insert(i.label.clone()));
    out
}

// ---------------------------------------------------------------------------------------
// Document symbols.

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written even though it is.
fn symbol(
    a: &Analysis,
    name: &str,
    detail: Option<String>,
    kind: SymbolKind,
    range: Span,
    selection: Span,
    children: Vec<DocumentSymbol>,
) -> DocumentSymbol {
    let range = range.to(selection);
    DocumentSymbol {
        name: if name.is_empty() {
            "?".into()
        } else {
            name.into()
        },
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: a.range(range),
        selection_range: a.range(selection),
        children: (!children.is_empty()).then_some(children),
    }
}

fn slot_symbols(a: &Analysis, body: &[ast::Clause]) -> Vec<DocumentSymbol> {
    body.iter()
        .filter(|c| c.head.name == "slot" || c.head.name == "slots")
        .filter_map(|c| {
            let name = match c.args.first() {
                Some(ast::Arg::Expr(ast::Expr {
                    kind: ast::ExprKind::Path(p),
                    ..
                })) => p.first()?,
                _ => return None,
            };
            let (label, detail) = if c.head.name == "slots" {
                (format!("{}…", name.name), "slot grid")
            } else {
                (name.name.to_string(), "slot")
            };
            Some(symbol(
                a,
                &label,
                Some(detail.into()),
                SymbolKind::FIELD,
                c.span,
                name.span,
                Vec::new(),
            ))
        })
        .collect()
}

fn kind_symbol(a: &Analysis, k: &ast::KindDecl) -> DocumentSymbol {
    symbol(
        a,
        &k.name.name,
        Some(format!("kind: {}", k.parent.name)),
        SymbolKind::CLASS,
        k.span,
        k.name.span,
        slot_symbols(a, &k.body),
    )
}

fn document_symbols(a: &Analysis) -> Vec<DocumentSymbol> {
    let Some(file) = a.doc_ast() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for item in &file.items {
        match item {
            ast::Item::Use(_) => {}
            ast::Item::Cell(c) => {
                let mut children = Vec::new();
                for ci in &c.items {
                    match ci {
                        ast::CellItem::Kind(k) => children.push(kind_symbol(a, k)),
                        ast::CellItem::Initially(..) => {}
                        ast::CellItem::Clause(cl) => {
                            let (name, detail, kind) = match (cl.head.name.as_str(), &cl.decl) {
                                ("object", Some((n, k))) => {
                                    (n, format!("object: {}", k.name), SymbolKind::OBJECT)
                                }
                                ("robot", Some((n, m))) => {
                                    (n, format!("robot: {}", m.name), SymbolKind::CLASS)
                                }
                                ("region", _) => match cl.args.first() {
                                    Some(ast::Arg::Expr(ast::Expr {
                                        kind: ast::ExprKind::Path(p),
                                        ..
                                    })) if p.len() == 1 => {
                                        (&p[0], "region".to_string(), SymbolKind::STRUCT)
                                    }
                                    _ => continue,
                                },
                                _ => continue,
                            };
                            let body = cl.body.as_deref().unwrap_or(&[]);
                            let mut grand = slot_symbols(a, body);
                            for b in body {
                                if let ("tool", Some((n, m))) = (b.head.name.as_str(), &b.decl) {
                                    grand.push(symbol(
                                        a,
                                        &n.name,
                                        Some(format!("tool: {}", m.name)),
                                        SymbolKind::PROPERTY,
                                        b.span,
                                        n.span,
                                        Vec::new(),
                                    ));
                                }
                            }
                            children.push(symbol(
                                a,
                                &name.name,
                                Some(detail),
                                kind,
                                cl.span,
                                name.span,
                                grand,
                            ));
                        }
                    }
                }
                out.push(symbol(
                    a,
                    &c.name.name,
                    Some("cell".into()),
                    SymbolKind::MODULE,
                    c.span,
                    c.name.span,
                    children,
                ));
            }
            ast::Item::Kind(k) => out.push(kind_symbol(a, k)),
            ast::Item::Skill(s) => out.push(symbol(
                a,
                &s.name.name,
                Some(signature(s)),
                SymbolKind::FUNCTION,
                s.span,
                s.name.span,
                Vec::new(),
            )),
            ast::Item::Task(t) => out.push(symbol(
                a,
                &t.name.name,
                Some("task".into()),
                SymbolKind::EVENT,
                t.span,
                t.name.span,
                Vec::new(),
            )),
            ast::Item::Grammar(g) => {
                let rules = g
                    .rules
                    .iter()
                    .map(|r| {
                        symbol(
                            a,
                            &r.name.name,
                            Some("rule".into()),
                            SymbolKind::METHOD,
                            r.span,
                            r.name.span,
                            Vec::new(),
                        )
                    })
                    .collect();
                out.push(symbol(
                    a,
                    &g.name.name,
                    Some("grammar".into()),
                    SymbolKind::NAMESPACE,
                    g.span,
                    g.name.span,
                    rules,
                ));
            }
            ast::Item::Fact(f) => out.push(symbol(
                a,
                &f.name.name,
                Some("fact".into()),
                SymbolKind::INTERFACE,
                f.span,
                f.name.span,
                Vec::new(),
            )),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const PALETTE: &str = include_str!("../examples/palette/main.robo");
    const DIE: &str = include_str!("../examples/die_assembly/main.robo");

    /// Analyses `text` with `$0` marking the cursor; returns the analysis and the cursor.
    fn at(text: &str) -> (Analysis, Position) {
        let offset = text.find("$0").expect("a $0 cursor marker");
        let clean = text.replacen("$0", "", 1);
        let a = analyze(
            Uri::from_str("file:///robotc-test/main.robo").unwrap(),
            1,
            Arc::new(clean),
        );
        let pos = a.lines.position(&a.text, offset);
        (a, pos)
    }

    /// Puts the cursor just after the first occurrence of `needle` in `text` (which may
    /// include a marker of where in the needle: `pick blo$0ck6`).
    fn cursor(text: &str, needle: &str) -> String {
        let plain = needle.replace("$0", "");
        let at = text
            .find(&plain)
            .unwrap_or_else(|| panic!("`{plain}` not in the text"));
        let inner = needle.find("$0").unwrap_or(plain.len());
        format!("{}$0{}", &text[..at + inner], &text[at + inner..])
    }

    fn hover_text(text: &str) -> String {
        let (a, pos) = at(text);
        match hover(&a, None, pos).map(|h| h.contents) {
            Some(HoverContents::Markup(m)) => m.value,
            other => panic!("no hover: {other:?}"),
        }
    }

    /// The text a definition points at, and its line (0-based).
    fn definition_text(text: &str) -> (String, u32) {
        let (a, pos) = at(text);
        let loc = definition(&a, pos).expect("a definition");
        let start = a.offset(loc.range.start);
        let end = a.offset(loc.range.end);
        (a.text[start..end].to_string(), loc.range.start.line)
    }

    fn completion_labels(text: &str) -> Vec<String> {
        let (a, pos) = at(text);
        completion(&a, None, pos)
            .into_iter()
            .map(|i| i.label)
            .collect()
    }

    #[test]
    fn positions_count_utf16_units() {
        let text = "ab\n±𝛑x\n";
        let lines = LineIndex::new(text);
        // `x` is after `±` (2 bytes, 1 unit) and `𝛑` (4 bytes, 2 units).
        let x = text.find('x').unwrap();
        assert_eq!(lines.position(text, x), Position::new(1, 3));
        assert_eq!(lines.offset(text, Position::new(1, 3)), x);
        // Inside a surrogate pair, past a line's end, past the text's end: clamped.
        assert_eq!(
            lines.offset(text, Position::new(1, 2)),
            text.find('x').unwrap()
        );
        assert_eq!(lines.offset(text, Position::new(0, 99)), 2);
        assert_eq!(lines.offset(text, Position::new(99, 0)), text.len());
        assert_eq!(lines.position(text, 5), Position::new(1, 1)); // inside `𝛑`
    }

    #[test]
    fn range_edits_apply_in_utf16() {
        let mut text = String::from("move 𝛑 blok1 to tray\n");
        let start = Position::new(0, 8); // after `move 𝛑 `
        apply_change(
            &mut text,
            Some(Range::new(start, Position::new(0, 13))),
            "block1",
        );
        assert_eq!(text, "move 𝛑 block1 to tray\n");
        apply_change(&mut text, None, "task t {}");
        assert_eq!(text, "task t {}");
    }

    #[test]
    fn file_uris_round_trip() {
        let path = Path::new("/tmp/a dir/ünï.robo");
        let uri = path_to_uri(path).unwrap();
        assert_eq!(uri.as_str(), "file:///tmp/a%20dir/%C3%BCn%C3%AF.robo");
        assert_eq!(uri_to_path(&uri).unwrap(), path);
        assert_eq!(
            uri_to_path(&Uri::from_str("untitled:Untitled-1").unwrap()),
            None
        );
    }

    #[test]
    fn hover_on_an_object_says_kind_parent_and_pose() {
        let text = hover_text(&cursor(PALETTE, "pick blo$0ck6"));
        assert!(text.contains("object block6: block (part)"), "{text}");
        assert!(text.contains("in `palette.L5`"), "{text}");
        assert!(text.contains("at [0, 0, 0] mm rot [0, 0, 0] deg"), "{text}");
        assert!(text.contains("kind: block → part"), "{text}");
    }

    #[test]
    fn hover_on_a_skill_shows_signature_and_conditions() {
        let text = hover_text(&cursor(PALETTE, "sta$0ck block6"));
        assert!(
            text.contains("skill stack(o: part, on base: part | slot)"),
            "{text}"
        );
        assert!(text.contains("requires stackable(base)"), "{text}");
        assert!(
            text.contains("ensures on(o, base) and not holding(o)"),
            "{text}"
        );
        assert!(text.contains("from the standard library"), "{text}");
    }

    #[test]
    fn hover_on_slots_kinds_units_and_primitives() {
        let slot = hover_text(&cursor(PALETTE, "block3: block in palette.L1$0"));
        assert!(slot.contains("slot palette.L1"), "{slot}");
        assert!(slot.contains("holds `block3` at the start"), "{slot}");
        let kind = hover_text(&cursor(PALETTE, "object block3: blo$0ck"));
        assert!(kind.contains("kind block: part"), "{kind}");
        assert!(kind.contains("9 objects"), "{kind}");
        let unit = hover_text("skill s(o: part) { linear to grasp(o) speed 5 mm/$0s }");
        assert!(unit.contains("unit `mm/s`: a linear speed"), "{unit}");
        let prim = hover_text("skill s(o: part) { retr$0act }");
        assert!(prim.contains("move back along the tool axis"), "{prim}");
        let category = hover_text(&cursor(PALETTE, "table: ben$0ch"));
        assert!(category.contains("cannot be picked or moved"), "{category}");
    }

    #[test]
    fn definitions_of_every_kind_of_name() {
        // A slot of a grid: the grid clause.
        let (def, _) = definition_text(&cursor(PALETTE, "in palette.L4$0"));
        assert!(def.starts_with("slots L grid 3 x 3"), "{def}");
        // A slot declared one by one.
        assert_eq!(definition_text(&cursor(PALETTE, "palette.L10$0")).0, "L10");
        // A slot an object has through its kind.
        let (def, line) = definition_text(&cursor(DIE, "die.side_a$0"));
        assert_eq!(def, "side_a");
        assert!(DIE
            .lines()
            .nth(line as usize)
            .unwrap()
            .contains("slot side_a"));
        // A kind, an object, a task.
        assert_eq!(
            definition_text(&cursor(PALETTE, "block3: blo$0ck")).0,
            "block"
        );
        assert_eq!(definition_text(&cursor(PALETTE, "on tab$0le")).0, "table");
        assert_eq!(definition_text(&cursor(PALETTE, "    so$0rt\n}")).0, "sort");
        // A loop variable and a skill parameter.
        let (def, line) = definition_text(&cursor(PALETTE, "move b$0 to s"));
        assert_eq!(def, "b");
        assert!(PALETTE
            .lines()
            .nth(line as usize)
            .unwrap()
            .contains("for b, s"));
        let skill = "skill lift(o: part) {\n    requires hand_empty\n    approach grasp(o$0)\n}\n";
        assert_eq!(definition_text(skill), ("o".to_string(), 0));
        // A grammar rule reference.
        let g = "grammar g {\n    rule a = <b$0>\n    rule b = \"go\" => execute\n}\n";
        assert_eq!(definition_text(g), ("b".to_string(), 2));
        // The stdlib has no file to open.
        let (a, pos) = at(&cursor(PALETTE, "pick$0 block6"));
        assert_eq!(definition(&a, pos), None);
    }

    #[test]
    fn references_find_every_use_of_the_same_thing() {
        let (a, pos) = at(&cursor(PALETTE, "kind blo$0ck"));
        let refs = references(&a, pos, true);
        // The declaration and the nine objects of the kind.
        assert_eq!(refs.len(), 10, "{refs:?}");
        assert_eq!(references(&a, pos, false).len(), 9);
        // Slots reached through a kind are the kind's slot.
        let (a, pos) = at(&cursor(DIE, "slot side_a$0"));
        let lines: Vec<u32> = references(&a, pos, true)
            .iter()
            .map(|l| l.range.start.line)
            .collect();
        let expect: Vec<u32> = DIE
            .lines()
            .enumerate()
            .filter(|(_, l)| l.contains("side_a"))
            .map(|(i, _)| i as u32)
            .collect();
        assert_eq!(lines, expect);
    }

    #[test]
    fn completion_by_context() {
        let slots = completion_labels(&cursor(PALETTE, "move block4 to palette.$0"));
        assert!(slots.contains(&"L10".to_string()) && slots.contains(&"L1".to_string()));
        assert!(!slots.contains(&"block4".to_string()));
        let units = completion_labels("cell c { object t: bench at [0, 0, 0] m$0 }");
        let expected: Vec<String> = robotc_units::UNITS.iter().map(|u| u.name.into()).collect();
        assert_eq!(units, expected);
        let in_skill = completion_labels("skill s(o: part) {\n    $0\n}\n");
        for w in ["approach", "guarded", "o", "pick", "hand_empty", "burred"] {
            assert!(in_skill.contains(&w.to_string()), "{w}: {in_skill:?}");
        }
        let in_task = completion_labels(&cursor(PALETTE, "    move block4 to palette.L10\n$0"));
        for w in ["move", "block4", "palette.L10", "sort", "block"] {
            assert!(in_task.contains(&w.to_string()), "{w}: {in_task:?}");
        }
        assert!(!in_task.contains(&"approach".to_string()));
        let rules = completion_labels("grammar g {\n    rule a = <$0\n    rule bee = \"b\"\n}\n");
        assert!(rules.contains(&"bee".to_string()), "{rules:?}");
    }

    #[test]
    fn document_symbols_outline_the_file() {
        let (a, _) = at(&format!("$0{PALETTE}"));
        let symbols = document_symbols(&a);
        let top: Vec<&str> = symbols.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(top, vec!["palette_lab", "warmup", "sort", "main"]);
        let cell: Vec<&str> = symbols[0]
            .children
            .iter()
            .flatten()
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(&cell[..4], &["arm", "table", "block", "palette"]);
        let palette = &symbols[0].children.as_ref().unwrap()[3];
        let slots: Vec<&str> = palette
            .children
            .iter()
            .flatten()
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(slots, vec!["L…", "L10"]);
    }

    #[test]
    fn uses_are_loaded_like_the_cli_does() {
        let dir = std::env::temp_dir().join(format!("robotc-lsp-use-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("kinds.robo"),
            "kind crate: part { size [1, 1, 1] mm\n",
        )
        .unwrap();
        let doc = "use std.english\nuse \"kinds.robo\"\nuse \"missing.robo\"\nuse std.englsh\n";
        let uri = path_to_uri(&dir.join("main.robo")).unwrap();
        let a = analyze(uri, 1, Arc::new(doc.to_string()));
        assert!(a.program.grammars.iter().any(|g| g.name.name == "english"));
        let by_line: Vec<(u32, String)> = a
            .diagnostics
            .iter()
            .map(|d| {
                let code = match &d.code {
                    Some(NumberOrString::String(s)) => s.clone(),
                    _ => String::new(),
                };
                (d.range.start.line, code)
            })
            .collect();
        // The broken `kinds.robo` is reported at the `use` that loads it, with its place.
        let in_kinds = a
            .diagnostics
            .iter()
            .find(|d| d.range.start.line == 1)
            .expect("kinds.robo's error");
        assert!(
            in_kinds.message.contains("kinds.robo:1:"),
            "{}",
            in_kinds.message
        );
        let related = in_kinds.related_information.as_ref().unwrap();
        assert!(related[0].location.uri.as_str().ends_with("/kinds.robo"));
        assert!(by_line.contains(&(2, "E0101".into())) || by_line.iter().any(|(l, _)| *l == 2));
        assert!(by_line.iter().any(|(l, _)| *l == 3), "{by_line:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_prefix_of_every_example_answers_without_panicking() {
        for (name, text) in [("palette", PALETTE), ("die", DIE)] {
            let mut cut = 0;
            while cut < text.len() {
                while !text.is_char_boundary(cut) {
                    cut += 1;
                }
                let prefix = &text[..cut];
                let a = analyze(
                    Uri::from_str("file:///robotc-test/main.robo").unwrap(),
                    1,
                    Arc::new(prefix.to_string()),
                );
                for offset in (0..=prefix.len()).step_by(41) {
                    let pos = a.lines.position(&a.text, offset);
                    let _ = hover(&a, None, pos);
                    let _ = definition(&a, pos);
                    let _ = references(&a, pos, true);
                    let _ = completion(&a, None, pos);
                }
                let _ = document_symbols(&a);
                assert!(
                    a.diagnostics.iter().all(|d| d.range.start <= d.range.end),
                    "{name} cut at {cut}"
                );
                cut += 53;
            }
        }
    }
}
