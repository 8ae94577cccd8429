//! The language server, `robotc lsp`: JSON-RPC over stdio (the `lsp-server` crate), a thin
//! protocol layer over the `robotc-ide` crate, which answers every request.
//!
//! The main loop only reads messages and answers from the latest *analysis* of each
//! document; analyses are made on a worker thread, so a slow check never blocks the editor.
//! Each document has one slot for the next analysis: an edit replaces the text waiting
//! there (a superseded text is dropped, never queued), and the worker takes the newest. A
//! request that arrives while its document's analysis is out of date waits (without
//! blocking the loop) until the analysis of the current text is ready, so positions always
//! refer to the text the client sees. Geometric verification runs on a third thread, from
//! a per-document memo of verified steps (an edit re-verifies from the first step whose
//! inputs changed); its diagnostics follow the symbolic ones of the same version, and the
//! next edit of the document cancels it (a flag the verifier reads before each step).
//! `shutdown` and `exit` are answered by the main loop at once; `exit` does not wait for
//! the threads.

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{self as note, Notification as _};
use lsp_types::request::{self as req, Request as _};
use lsp_types::{
    CompletionItem, CompletionOptions, DocumentSymbol, Hover, HoverContents,
    HoverProviderCapability, Location, MarkupContent, MarkupKind, NumberOrString, OneOf,
    PositionEncodingKind, RenameOptions, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, TextDocumentSyncOptions, Uri, WorkspaceEdit,
};
use std::collections::HashMap;
use std::str::FromStr;

use std::sync::{mpsc, Arc};

mod document;
mod jobs;
use document::{apply_change, Analysis, Verification};
use jobs::{verifier, worker, Event, Slots};

/// Runs the server until the client says `exit`. Returns the process exit code: 0 after a
/// `shutdown` request, 1 otherwise (as the protocol asks).
pub fn lsp_main() -> i32 {
    let (connection, io_threads) = Connection::stdio();
    let code = serve(connection).unwrap_or_else(|e| {
        eprintln!("robotc lsp: {e}");
        1
    });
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
        rename_provider: Some(OneOf::Right(RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: Default::default(),
        })),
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
    let jobs = Arc::new(Slots::<Arc<String>>::default());
    let verify = Arc::new(Slots::<Arc<Analysis>>::default());
    let verified = events_tx.clone();
    {
        let jobs = jobs.clone();
        std::thread::spawn(move || worker(&jobs, events_tx));
    }
    {
        let verify = verify.clone();
        std::thread::spawn(move || verifier(&verify, verified));
    }
    let mut server = Server {
        // The writer thread only stops when the client is gone; then nothing can be said.
        out: Box::new(move |msg| drop(sender.send(msg))),
        jobs: jobs.clone(),
        verify: verify.clone(),
        docs: HashMap::new(),
        pending: Vec::new(),
        shutdown: false,
        next_revision: 1,
    };
    let code = server.run(&events_rx);
    // The threads stop when they look at their slots next; a running verification is
    // cancelled. Nothing waits for them: the answer to `exit` is the process's end.
    jobs.close();
    verify.close();
    drop(server);
    Ok(code)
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
    /// Texts to analyse, the newest of each document.
    jobs: Arc<Slots<Arc<String>>>,
    /// Symbolically sound analyses, for geometric verification.
    verify: Arc<Slots<Arc<Analysis>>>,
    docs: HashMap<Uri, Doc>,
    /// Requests waiting for the analysis of their document's current text.
    pending: Vec<(Uri, Request)>,
    shutdown: bool,
    next_revision: u64,
}

/// Reads a notification's or request's parameters, or returns from the function.
macro_rules! params_or_return {
    ($params:expr) => {
        match serde_json::from_value($params) {
            Ok(p) => p,
            Err(_) => return,
        }
    };
}

impl Server {
    fn run(&mut self, events: &mpsc::Receiver<Event>) -> i32 {
        while let Ok(event) = events.recv() {
            match event {
                Event::Client(Message::Request(r)) if self.shutdown => {
                    let message = "the server is shutting down".into();
                    self.reply_err(r.id, ErrorCode::InvalidRequest, message);
                }
                Event::Client(Message::Request(r)) if r.method == req::Shutdown::METHOD => {
                    self.shutdown = true;
                    self.send(Response::new_ok(r.id, serde_json::Value::Null).into());
                }
                Event::Client(Message::Request(r)) => self.on_request(r),
                Event::Client(Message::Notification(n)) if n.method == note::Exit::METHOD => {
                    return if self.shutdown { 0 } else { 1 };
                }
                Event::Client(Message::Notification(n)) => self.on_notification(n),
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
            note::DidOpenTextDocument::METHOD => {
                let p: lsp_types::DidOpenTextDocumentParams = params_or_return!(n.params);
                let (revision, text) = (self.bump(), Arc::new(p.text_document.text));
                let uri = p.text_document.uri;
                self.verify.supersede(&uri);
                self.jobs.put(uri.clone(), revision, text.clone());
                let (version, analysis, verification, last_with_cell) =
                    (p.text_document.version, None, None, None);
                let doc = Doc {
                    text,
                    version,
                    revision,
                    analysis,
                    verification,
                    last_with_cell,
                };
                self.docs.insert(uri, doc);
            }
            note::DidChangeTextDocument::METHOD => {
                let p: lsp_types::DidChangeTextDocumentParams = params_or_return!(n.params);
                let revision = self.bump();
                let Some(doc) = self.docs.get_mut(&p.text_document.uri) else {
                    return;
                };
                let mut text = String::clone(&doc.text);
                for change in p.content_changes {
                    apply_change(&mut text, change.range, &change.text);
                }
                (doc.text, doc.version, doc.revision) =
                    (Arc::new(text), p.text_document.version, revision);
                let (uri, text) = (p.text_document.uri, doc.text.clone());
                self.verify.supersede(&uri);
                self.jobs.put(uri, revision, text);
            }
            note::DidCloseTextDocument::METHOD => {
                let p: lsp_types::DidCloseTextDocumentParams = params_or_return!(n.params);
                let uri = p.text_document.uri;
                self.jobs.supersede(&uri);
                self.verify.supersede(&uri);
                self.docs.remove(&uri);
                for req in self.take_pending(&uri) {
                    self.send(Response::new_ok(req.id, serde_json::Value::Null).into());
                }
                self.publish(uri, Vec::new(), None);
            }
            note::Cancel::METHOD => {
                let p: lsp_types::CancelParams = params_or_return!(n.params);
                let id: RequestId = match p.id {
                    NumberOrString::Number(i) => i.into(),
                    NumberOrString::String(s) => s.into(),
                };
                if let Some(i) = self.pending.iter().position(|(_, r)| r.id == id) {
                    let (_, r) = self.pending.remove(i);
                    let message = "canceled by the client".into();
                    self.reply_err(r.id, ErrorCode::RequestCanceled, message);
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

    fn take_pending(&mut self, uri: &Uri) -> Vec<Request> {
        let (mine, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending)
            .into_iter()
            .partition(|(u, _)| u == uri);
        self.pending = rest;
        mine.into_iter().map(|(_, r)| r).collect()
    }

    fn publish(&self, uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>, version: Option<i32>) {
        let params = lsp_types::PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        let method = note::PublishDiagnostics::METHOD.into();
        self.send(Notification::new(method, params).into());
    }

    fn on_analysis(&mut self, a: Arc<Analysis>) {
        let Some(doc) = self.docs.get_mut(&a.uri) else {
            return;
        };
        if doc.revision != a.revision {
            return; // A newer text is queued; its analysis will come.
        }
        // What this analysis replaces is freed after the publish and the answers: freeing
        // a 10 000-line analysis and its verification takes 5–7 ms, which the symbolic
        // diagnostics need not wait for.
        let old_analysis = doc.analysis.replace(a.clone());
        let old_verification = doc.verification.take();
        let old_with_cell = match a.ide.program().cell_name {
            Some(_) => doc.last_with_cell.replace(a.clone()),
            None => None,
        };
        if a.ide.symbolically_sound() {
            self.verify.put(a.uri.clone(), a.revision, a.clone());
        }
        let version = doc.version;
        self.publish(a.uri.clone(), a.diagnostics.clone(), Some(version));
        for req in self.take_pending(&a.uri) {
            self.answer(req);
        }
        drop((old_analysis, old_verification, old_with_cell));
    }

    fn on_request(&mut self, req: Request) {
        let uri = match request_uri(&req) {
            Ok(Some(uri)) => uri,
            Ok(None) => {
                let message = format!("robotc lsp does not handle `{}`", req.method);
                return self.reply_err(req.id, ErrorCode::MethodNotFound, message);
            }
            Err(e) => return self.reply_err(req.id, ErrorCode::InvalidParams, e),
        };
        let Some(doc) = self.docs.get(&uri) else {
            // Not an open document: nothing is known about it.
            return self.send(Response::new_ok(req.id, serde_json::Value::Null).into());
        };
        if doc
            .analysis
            .as_ref()
            .is_some_and(|a| a.revision == doc.revision)
        {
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
        let doc = request_uri(&req)
            .ok()
            .flatten()
            .and_then(|u| self.docs.get(&u));
        let Some((doc, a)) = doc.and_then(|d| Some((d, d.analysis.clone()?))) else {
            return self.send(Response::new_ok(id, serde_json::Value::Null).into());
        };
        let (fallback, verification) = (doc.last_with_cell.as_deref(), doc.verification.as_deref());
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            handle(&a, fallback, verification, &req)
        }));
        match outcome {
            Ok(Ok(value)) => self.send(Response::new_ok(id, value).into()),
            Ok(Err((code, e))) => self.reply_err(id, code, e),
            Err(_) => {
                let message = format!("internal error while answering `{}`", req.method);
                self.reply_err(id, ErrorCode::InternalError, message)
            }
        }
    }
}

const FEATURES: &[&str] = &[
    req::HoverRequest::METHOD,
    req::GotoDefinition::METHOD,
    req::References::METHOD,
    req::PrepareRenameRequest::METHOD,
    req::Rename::METHOD,
    req::Completion::METHOD,
    req::DocumentSymbolRequest::METHOD,
];

/// The document a request is about; `Ok(None)` for methods the server does not handle.
fn request_uri(req: &Request) -> Result<Option<Uri>, String> {
    if !FEATURES.contains(&req.method.as_str()) {
        return Ok(None);
    }
    let uri = req.params.get("textDocument").and_then(|d| d.get("uri"));
    let uri = uri
        .and_then(serde_json::Value::as_str)
        .ok_or_else(|| format!("`{}` needs `textDocument.uri`", req.method))?;
    Uri::from_str(uri)
        .map(Some)
        .map_err(|e| format!("invalid document URI `{uri}`: {e}"))
}

type Answer = Result<serde_json::Value, (ErrorCode, String)>;

/// Reads a request's parameters as the given type. (A macro, not a generic function:
/// naming serde's traits would need serde as a direct dependency.)
macro_rules! params {
    ($req:expr, $ty:ty) => {
        serde_json::from_value::<$ty>($req.params.clone()).map_err(|e| {
            let message = format!("invalid parameters for `{}`: {e}", $req.method);
            (ErrorCode::InvalidParams, message)
        })?
    };
}

fn handle(
    a: &Analysis,
    fallback: Option<&Analysis>,
    v: Option<&Verification>,
    r: &Request,
) -> Answer {
    match r.method.as_str() {
        req::HoverRequest::METHOD => {
            let at = a.offset(
                params!(r, lsp_types::HoverParams)
                    .text_document_position_params
                    .position,
            );
            let hover = a.ide.hover(at, v.map(|v| &v.ir)).map(|h| Hover {
                contents: HoverContents::Markup(MarkupContent {
                    kind: MarkupKind::Markdown,
                    value: h.markdown,
                }),
                range: Some(a.range(h.span)),
            });
            Ok(serde_json::to_value(hover).unwrap_or_default())
        }
        req::GotoDefinition::METHOD => {
            let p = params!(r, lsp_types::GotoDefinitionParams).text_document_position_params;
            Ok(serde_json::to_value(
                a.ide
                    .definition(a.offset(p.position))
                    .and_then(|s| a.location(s)),
            )
            .unwrap_or_default())
        }
        req::References::METHOD => {
            let p = params!(r, lsp_types::ReferenceParams);
            let at = a.offset(p.text_document_position.position);
            let spans = a.ide.references(at, p.context.include_declaration);
            let mut found: Vec<Location> =
                spans.into_iter().filter_map(|s| a.location(s)).collect();
            found.dedup();
            Ok(serde_json::to_value(found).unwrap_or_default())
        }
        req::PrepareRenameRequest::METHOD => {
            let p = params!(r, lsp_types::TextDocumentPositionParams);
            let span = a
                .ide
                .prepare_rename(a.offset(p.position))
                .map_err(refused)?;
            Ok(serde_json::to_value(a.range(span)).unwrap_or_default())
        }
        req::Rename::METHOD => {
            let p = params!(r, lsp_types::RenameParams);
            let at = a.offset(p.text_document_position.position);
            let edits = a.ide.rename(at, &p.new_name).map_err(refused)?;
            // `WorkspaceEdit` keys edits by URI; no key is changed while in the map.
            #[allow(clippy::mutable_key_type)]
            let mut changes: HashMap<Uri, Vec<lsp_types::TextEdit>> = HashMap::new();
            for e in edits {
                let loc = a.location(e.span).ok_or_else(|| {
                    let message = "the name is used in a file that cannot be edited".into();
                    (ErrorCode::RequestFailed, message)
                })?;
                let edit = lsp_types::TextEdit::new(loc.range, e.new_text);
                changes.entry(loc.uri).or_default().push(edit);
            }
            let edit = WorkspaceEdit {
                changes: Some(changes),
                ..Default::default()
            };
            Ok(serde_json::to_value(edit).unwrap_or_default())
        }
        req::Completion::METHOD => {
            let p = params!(r, lsp_types::CompletionParams).text_document_position;
            let items = a
                .ide
                .completions(a.offset(p.position), fallback.map(|f| &f.ide));
            let items: Vec<CompletionItem> = items.into_iter().map(|c| a.completion(c)).collect();
            Ok(serde_json::to_value(items).unwrap_or_default())
        }
        req::DocumentSymbolRequest::METHOD => {
            let _ = params!(r, lsp_types::DocumentSymbolParams);
            let symbols: Vec<DocumentSymbol> = a
                .ide
                .document_symbols()
                .into_iter()
                .map(|s| a.symbol(s))
                .collect();
            Ok(serde_json::to_value(symbols).unwrap_or_default())
        }
        _ => Ok(serde_json::Value::Null),
    }
}

fn refused(e: robotc_ide::RenameError) -> (ErrorCode, String) {
    (ErrorCode::RequestFailed, e.to_string())
}
