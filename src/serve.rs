//! `robotc serve FILE [--port N] [--host H]`: the REPL's session engine behind a local web
//! page (docs/view.md). A small HTTP/1.1 server on `std::net`: one thread accepts, one
//! thread per connection reads the request (bounded in size and time), and the main thread
//! owns the session and answers requests one at a time, so the engine sees one ordered
//! stream of inputs exactly as the terminal REPL does. Time is the wall clock since start.
//!
//! Security: it listens on 127.0.0.1 unless `--host` says otherwise; a request whose
//! `Host` is not the server's own name or whose `Origin` is not the server's own address
//! gets 403; only the page and the API are served (no files by path); bodies are JSON
//! of at most 64 KiB. Bad requests get a 4xx reply with a diagnostic code, never a panic.

use robotc::driver;
use robotc_diagnostics::registry as codes;
use robotc_fusion::reply::{self, Reply};
use robotc_fusion::session::{Input, Session};
use robotc_sema::ir::Step;
use robotc_sema::world::World;
use robotc_view::doc::{DiagView, PoseJ, Replay, RobotSetup, ViewDoc};
use serde_json::{json, Value};
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::sync::mpsc;
use std::time::{Duration, Instant};

const MAX_HEAD: usize = 16 * 1024;
const MAX_BODY: usize = 64 * 1024;
const LOG_LINES: usize = 400;

pub struct ServeArgs<'a> {
    pub file: &'a Path,
    pub host: &'a str,
    pub port: u16,
    pub report: robotc::report::Reporter,
}

/// A parsed HTTP request.
#[derive(Debug, Clone)]
pub struct Request {
    pub method: String,
    pub path: String,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Request {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
}

/// A reply: status, content type and body.
#[derive(Debug, Clone)]
pub struct Response {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
}

impl Response {
    fn json(status: u16, v: &Value) -> Response {
        Response {
            status,
            content_type: "application/json",
            body: serde_json::to_vec(v).unwrap_or_default(),
        }
    }

    /// An error reply carrying a registered code.
    pub fn error(
        status: u16,
        code: robotc_diagnostics::Code,
        message: impl Into<String>,
    ) -> Response {
        Response::json(
            status,
            &json!({"error": {"code": code.0, "message": message.into()}}),
        )
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        409 => "Conflict",
        413 => "Payload Too Large",
        _ => "Internal Server Error",
    }
}

/// Reads one request from a stream: request line, headers (at most 16 KiB) and a body of
/// `Content-Length` bytes (at most 64 KiB). `Err` is the reply to send instead.
pub fn read_request(stream: &mut dyn Read) -> Result<Request, Response> {
    let mut reader = BufReader::new(stream);
    let mut head: Vec<String> = Vec::new();
    let mut total = 0usize;
    loop {
        let mut line = Vec::new();
        let n = reader
            .by_ref()
            .take((MAX_HEAD + 1 - total.min(MAX_HEAD)) as u64)
            .read_until(b'\n', &mut line)
            .map_err(|e| {
                Response::error(
                    400,
                    codes::SERVE_BAD_REQUEST,
                    format!("cannot read the request: {e}"),
                )
            })?;
        if n == 0 {
            return Err(Response::error(
                400,
                codes::SERVE_BAD_REQUEST,
                "the request ended before its headers did",
            ));
        }
        total += n;
        if total > MAX_HEAD {
            return Err(Response::error(
                413,
                codes::SERVE_TOO_LARGE,
                "the request headers exceed 16 KiB",
            ));
        }
        let text = String::from_utf8(line).map_err(|_| {
            Response::error(
                400,
                codes::SERVE_BAD_REQUEST,
                "the request headers are not UTF-8",
            )
        })?;
        let text = text.trim_end_matches(['\r', '\n']).to_string();
        if text.is_empty() {
            if head.is_empty() {
                continue; // stray line breaks before a request are allowed
            }
            break;
        }
        head.push(text);
    }
    let mut first = head[0].split_whitespace();
    let (Some(method), Some(target), Some(version)) = (first.next(), first.next(), first.next())
    else {
        return Err(Response::error(
            400,
            codes::SERVE_BAD_REQUEST,
            "malformed request line",
        ));
    };
    if !version.starts_with("HTTP/1.") || first.next().is_some() {
        return Err(Response::error(
            400,
            codes::SERVE_BAD_REQUEST,
            "malformed request line",
        ));
    }
    let mut headers = Vec::new();
    for h in &head[1..] {
        let Some((k, v)) = h.split_once(':') else {
            return Err(Response::error(
                400,
                codes::SERVE_BAD_REQUEST,
                format!("malformed header line `{h}`"),
            ));
        };
        headers.push((k.trim().to_string(), v.trim().to_string()));
    }
    let mut req = Request {
        method: method.to_string(),
        path: target.split(['?', '#']).next().unwrap_or("").to_string(),
        headers,
        body: Vec::new(),
    };
    if req.header("transfer-encoding").is_some() {
        return Err(Response::error(
            400,
            codes::SERVE_BAD_REQUEST,
            "chunked bodies are not accepted: send Content-Length",
        ));
    }
    let len = match req.header("content-length") {
        None => 0,
        Some(v) => v.parse::<usize>().map_err(|_| {
            Response::error(
                400,
                codes::SERVE_BAD_REQUEST,
                "Content-Length is not a number",
            )
        })?,
    };
    if len > MAX_BODY {
        return Err(Response::error(
            413,
            codes::SERVE_TOO_LARGE,
            "the request body exceeds 64 KiB",
        ));
    }
    let mut body = vec![0u8; len];
    reader.read_exact(&mut body).map_err(|_| {
        Response::error(
            400,
            codes::SERVE_BAD_REQUEST,
            "the body is shorter than its Content-Length",
        )
    })?;
    req.body = body;
    Ok(req)
}

pub fn write_response(stream: &mut dyn Write, r: &Response) -> std::io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    if r.content_type.starts_with("text/html") {
        head.push_str("Content-Security-Policy: default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; img-src 'self' data:\r\n");
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    stream.write_all(&r.body)?;
    stream.flush()
}

/// The addresses requests may come from: `Host` must be one of `hosts` and `Origin`, when
/// present, `http://` plus that host.
pub struct Guard {
    pub hosts: Vec<String>,
    /// Any host is allowed (`--host 0.0.0.0`); the origin must still be the host's.
    pub any_host: bool,
}

impl Guard {
    pub fn new(bound: &str, port: u16) -> Guard {
        let mut names: Vec<String> = vec!["127.0.0.1".into(), "localhost".into(), "[::1]".into()];
        let b = if bound.contains(':') && !bound.starts_with('[') {
            format!("[{bound}]")
        } else {
            bound.to_string()
        };
        if !names.contains(&b) {
            names.push(b.clone());
        }
        Guard {
            hosts: names.iter().map(|n| format!("{n}:{port}")).collect(),
            any_host: matches!(bound, "0.0.0.0" | "::" | "[::]"),
        }
    }

    /// `Err` is the 400/403 reply.
    pub fn check(&self, req: &Request) -> Result<(), Response> {
        let Some(host) = req.header("host") else {
            return Err(Response::error(
                400,
                codes::SERVE_BAD_REQUEST,
                "the request has no Host header",
            ));
        };
        let host = host.to_ascii_lowercase();
        if !self.any_host && !self.hosts.contains(&host) {
            return Err(Response::error(
                403,
                codes::SERVE_FORBIDDEN,
                format!("requests for host `{host}` are not served here (open the URL robotc serve printed)"),
            ));
        }
        if let Some(origin) = req.header("origin") {
            let origin = origin.to_ascii_lowercase();
            if origin != format!("http://{host}") {
                return Err(Response::error(
                    403,
                    codes::SERVE_FORBIDDEN,
                    format!("requests from origin `{origin}` are not accepted"),
                ));
            }
        }
        Ok(())
    }
}

/// The server's side of a session: the engine, the page's bookkeeping (approvals, the
/// log) and the views it draws.
pub struct App {
    pub session: Session,
    setup: Option<RobotSetup>,
    scene: String,
    page: String,
    approved: usize,
    log: VecDeque<Value>,
    seq: u64,
    cache: Option<(String, Value)>,
    run: Option<Value>,
}

impl App {
    /// A session over a loaded program (`Err`: why there is none).
    pub fn new(loaded: driver::Loaded, title: &str) -> Result<App, String> {
        let c = driver::check_symbolic(&loaded, None);
        if c.diagnostics.iter().any(|d| d.is_error()) {
            return Err("the program has errors (see above)".into());
        }
        let diags: Vec<DiagView> = c
            .diagnostics
            .iter()
            .map(|d| DiagView::of(d, &loaded.map))
            .collect();
        let session = Session::new(c.program, loaded.map, None).map_err(|e| e.to_string())?;
        let setup = RobotSetup::of(&session.program, None).ok();
        let doc = ViewDoc {
            version: 1,
            title: title.to_string(),
            cell: robotc_view::cell_view(&session.program, setup.as_ref()),
            plans: Vec::new(),
            selected: 0,
            diagnostics: diags,
        };
        Ok(App {
            session,
            setup,
            scene: robotc_view::html::script_json(&doc),
            page: robotc_view::html::serve_html(title),
            approved: 0,
            log: VecDeque::new(),
            seq: 0,
            cache: None,
            run: None,
        })
    }

    fn push_log(&mut self, kind: &str, text: &str) {
        for l in text.lines() {
            self.seq += 1;
            self.log
                .push_back(json!({"seq": self.seq, "kind": kind, "text": l}));
        }
        while self.log.len() > LOG_LINES {
            self.log.pop_front();
        }
    }

    /// Logs the engine's replies, each line under its reply's kind (`Reply::log_kind`).
    fn log_replies(&mut self, replies: &[Reply]) {
        for r in replies {
            self.push_log(r.log_kind(), &r.text());
        }
    }

    /// Lets simulated time pass (the main loop's timer).
    pub fn advance(&mut self, t: f64) {
        let replies = self.session.advance(t);
        self.log_replies(&replies);
        self.after(t);
    }

    pub fn next_deadline(&self) -> Option<f64> {
        self.session.next_deadline()
    }

    /// Bookkeeping after the engine took an input or time passed.
    fn after(&mut self, t: f64) {
        let n = self.session.queue_len();
        self.approved = self.approved.min(n);
        match (self.session.is_running(), self.run.is_some()) {
            (true, false) => {
                // A run started: replay what ran before, then the batch, for the animation.
                let Some((batch, end)) = self.session.running() else {
                    return;
                };
                let steps: Vec<Vec<Step>> = batch.iter().map(|(_, s)| s.to_vec()).collect();
                let texts: Vec<String> = batch.iter().map(|(t, _)| t.to_string()).collect();
                let (plan, groups, _) = self.replay(&steps);
                self.run = Some(json!({
                    "start": t,
                    "end": end,
                    "commands": texts,
                    "groups": groups,
                    "plan": plan,
                }));
            }
            (false, true) => self.run = None,
            _ => {}
        }
    }

    /// Replays the executed history, then `pending` (commands' steps), from the declared
    /// cell: the plan of `pending` from where the robot is, which step belongs to which
    /// command, and the current state (joints and object poses).
    fn replay(&self, pending: &[Vec<Step>]) -> (Value, Vec<usize>, Value) {
        let Some(setup) = &self.setup else {
            return (Value::Null, Vec::new(), Value::Null);
        };
        let p = &self.session.program;
        let mut rp = Replay::new(p, setup, &self.session.map, &World::initial(p), None);
        for (i, s) in self.session.history().iter().enumerate() {
            rp.step(i, s, None);
        }
        let current = json!({
            "q": rp.joints().iter().map(|v| robotc_view::doc::r6(*v)).collect::<Vec<_>>(),
            "objects": rp.object_poses().iter().map(PoseJ::of).collect::<Vec<_>>(),
        });
        rp.restart();
        let mut groups = Vec::new();
        let mut k = 0;
        for (c, steps) in pending.iter().enumerate() {
            for s in steps {
                rp.step(k, s, None);
                groups.push(c);
                k += 1;
            }
        }
        let plan = serde_json::to_value(rp.finish("queue")).unwrap_or(Value::Null);
        (plan, groups, current)
    }

    /// The state the page draws.
    pub fn state(&mut self, now: f64) -> Value {
        let queued: Vec<(String, Vec<Step>)> = self
            .session
            .queued()
            .into_iter()
            .map(|(t, s)| (t.to_string(), s.to_vec()))
            .collect();
        let key = format!(
            "{}|{}|{}",
            self.session.history().len(),
            queued
                .iter()
                .map(|q| q.0.as_str())
                .collect::<Vec<_>>()
                .join("\n"),
            self.session.history().last().map_or(0, |s| s.motions.len())
        );
        let view = match &self.cache {
            Some((k, v)) if *k == key => v.clone(),
            _ => {
                let steps: Vec<Vec<Step>> = queued.iter().map(|q| q.1.clone()).collect();
                let (plan, groups, current) = self.replay(&steps);
                let v = json!({"plan": plan, "groups": groups, "current": current});
                self.cache = Some((key, v.clone()));
                v
            }
        };
        let queue: Vec<Value> = queued
            .iter()
            .enumerate()
            .map(|(i, (t, _))| json!({"text": t, "approved": i < self.approved}))
            .collect();
        json!({
            "now": now,
            "running": self.session.is_running(),
            "run": self.run.clone(),
            "queue": queue,
            "approved": self.approved,
            "plan": view["plan"],
            "groups": view["groups"],
            "current": view["current"],
            "world": self.session.world_json(),
            "log": self.log.iter().cloned().collect::<Vec<_>>(),
            "seq": self.seq,
        })
    }

    /// A reply to a POST: the replies' text lines (`lines`, as the terminal shows them),
    /// the replies themselves (`replies`, docs/repl.md *Replies*) and the new state.
    fn reply(&mut self, status: u16, replies: &[Reply], now: f64) -> Response {
        let state = self.state(now);
        Response::json(
            status,
            &json!({"lines": reply::lines(replies), "replies": replies, "state": state}),
        )
    }

    /// Whether an event asks to run the queue (typed `execute`/`run` with no target, an
    /// `execute` intent) — the requests the approval gate applies to.
    fn asks_execute(v: &Value) -> bool {
        match v.get("modality").and_then(Value::as_str) {
            Some("command") => {
                let line = v.get("line").and_then(Value::as_str).unwrap_or("").trim();
                matches!(line, "execute" | "run")
            }
            _ => false,
        }
    }

    /// Answers one request.
    pub fn handle(&mut self, req: &Request, now: f64) -> Response {
        let route = req.path.as_str();
        let want = |m: &str| req.method == m;
        match route {
            "/" | "/index.html" => {
                if !want("GET") {
                    return Response::error(405, codes::SERVE_METHOD, "the page takes GET");
                }
                Response {
                    status: 200,
                    content_type: "text/html; charset=utf-8",
                    body: self.page.clone().into_bytes(),
                }
            }
            "/api/scene" => {
                if !want("GET") {
                    return Response::error(405, codes::SERVE_METHOD, "/api/scene takes GET");
                }
                Response {
                    status: 200,
                    content_type: "application/json",
                    body: self.scene.clone().into_bytes(),
                }
            }
            "/api/state" => {
                if !want("GET") {
                    return Response::error(405, codes::SERVE_METHOD, "/api/state takes GET");
                }
                self.advance(now);
                let s = self.state(now);
                Response::json(200, &s)
            }
            "/api/event" | "/api/approve" | "/api/reject" => {
                if !want("POST") {
                    return Response::error(
                        405,
                        codes::SERVE_METHOD,
                        format!("{route} takes POST"),
                    );
                }
                let body: Value = if req.body.iter().all(u8::is_ascii_whitespace) {
                    json!({})
                } else {
                    match std::str::from_utf8(&req.body)
                        .ok()
                        .and_then(|s| serde_json::from_str::<Value>(s).ok())
                    {
                        Some(v) => v,
                        None => {
                            return Response::error(
                                400,
                                codes::SERVE_BAD_REQUEST,
                                "the body is not a JSON object",
                            )
                        }
                    }
                };
                if !body.is_object() {
                    return Response::error(
                        400,
                        codes::SERVE_BAD_REQUEST,
                        "the body is not a JSON object",
                    );
                }
                match route {
                    "/api/event" => self.event(body, now),
                    "/api/approve" => self.approve(now),
                    _ => self.reject(now),
                }
            }
            _ => Response::error(
                404,
                codes::SERVE_NOT_FOUND,
                format!("nothing is served at `{}`", truncate(route, 200)),
            ),
        }
    }

    fn event(&mut self, v: Value, now: f64) -> Response {
        if v.get("modality").and_then(Value::as_str).is_none() {
            return Response::error(
                400,
                codes::SERVE_BAD_REQUEST,
                "an event needs a string \"modality\" (docs/repl.md)",
            );
        }
        if Self::asks_execute(&v)
            && self.approved < self.session.queue_len()
            && !self.session.is_running()
        {
            let n = self.session.queue_len() - self.approved;
            let msg = format!(
                "{n} queued command{} not approved: approve or reject {} before executing",
                if n == 1 { " is" } else { "s are" },
                if n == 1 { "it" } else { "them" }
            );
            self.push_log(
                "error",
                &format!("error[{}]: {msg}", codes::SERVE_NOT_APPROVED),
            );
            let state = self.state(now);
            return Response::json(
                409,
                &json!({"error": {"code": codes::SERVE_NOT_APPROVED.0, "message": msg}, "lines": [], "state": state}),
            );
        }
        self.push_log("in", &format!("> {}", describe_event(&v)));
        let before = self.session.queue_len();
        let replies = self.session.input(now, Input::Event(v.clone()));
        self.log_replies(&replies);
        // A spoken or intended `execute` is the user's approval of what it runs.
        if self.session.is_running() && before > 0 && self.session.queue_len() == 0 {
            self.approved = 0;
        }
        self.after(now);
        if let Some(Reply::Error { message }) = replies.first() {
            let state = self.state(now);
            return Response::json(
                400,
                &json!({"error": {"code": codes::SERVE_BAD_REQUEST.0, "message": message}, "lines": reply::lines(&replies), "replies": replies, "state": state}),
            );
        }
        self.reply(200, &replies, now)
    }

    fn approve(&mut self, now: f64) -> Response {
        let n = self.session.queue_len();
        let replies = if self.approved >= n {
            vec![Reply::info("nothing to approve")]
        } else {
            let texts: Vec<Reply> = self
                .session
                .queue_texts()
                .into_iter()
                .enumerate()
                .skip(self.approved)
                .map(|(i, t)| Reply::info(format!("approved {}: {t}", i + 1)))
                .collect();
            self.approved = n;
            texts
        };
        self.log_replies(&replies);
        self.reply(200, &replies, now)
    }

    fn reject(&mut self, now: f64) -> Response {
        if self.session.is_running() {
            let replies = vec![Reply::error("the queue is executing; `stop` halts it")];
            self.log_replies(&replies);
            return self.reply(409, &replies, now);
        }
        if self.approved >= self.session.queue_len() {
            let replies = vec![Reply::info(
                "nothing to reject: no command is waiting for approval",
            )];
            self.log_replies(&replies);
            return self.reply(200, &replies, now);
        }
        let mut replies = vec![Reply::info("rejected the proposed command")];
        replies.extend(self.session.input(now, Input::Line("undo".into())));
        self.log_replies(&replies);
        self.after(now);
        self.reply(200, &replies, now)
    }
}

fn truncate(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}

/// A log line for an input event.
fn describe_event(v: &Value) -> String {
    let m = v.get("modality").and_then(Value::as_str).unwrap_or("");
    let s = |k: &str| v.get(k).and_then(Value::as_str).unwrap_or("").to_string();
    match m {
        "speech" => format!("say \"{}\"", s("text")),
        "select" => format!("click {}", s("target")),
        "point" => {
            let n = |k: &str| v.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
            format!("point {:.0} {:.0} {:.0}", n("x"), n("y"), n("z"))
        }
        "statement" => s("text"),
        "command" => s("line"),
        other => format!("{other} event"),
    }
}

enum Msg {
    Request(Request, mpsc::Sender<Response>),
}

/// Reads a request on its own thread and hands it to the main thread.
fn connection(mut stream: TcpStream, guard: &Guard, tx: &mpsc::Sender<Msg>) {
    let _ = stream.set_read_timeout(Some(Duration::from_secs(10)));
    let _ = stream.set_write_timeout(Some(Duration::from_secs(10)));
    let resp = match read_request(&mut stream) {
        Err(r) => r,
        Ok(req) => match guard.check(&req) {
            Err(r) => r,
            Ok(()) => {
                let (rtx, rrx) = mpsc::channel();
                if tx.send(Msg::Request(req, rtx)).is_err() {
                    return;
                }
                match rrx.recv() {
                    Ok(r) => r,
                    Err(_) => return,
                }
            }
        },
    };
    let _ = write_response(&mut stream, &resp);
    let _ = stream.shutdown(std::net::Shutdown::Both);
}

pub fn serve_main(a: &ServeArgs) -> i32 {
    let loaded = match driver::load_or_exit(&[a.file.to_path_buf()]) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let c = driver::check_symbolic(&loaded, None);
    a.report.print(&c.diagnostics, &loaded.map);
    drop(c);
    let mut app = match App::new(loaded, &a.file.display().to_string()) {
        Ok(app) => app,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let addr = if a.host.contains(':') && !a.host.starts_with('[') {
        format!("[{}]:{}", a.host, a.port)
    } else {
        format!("{}:{}", a.host, a.port)
    };
    let listener = match TcpListener::bind(&addr) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: cannot listen on {addr}: {e}");
            return 2;
        }
    };
    let port = listener.local_addr().map(|a| a.port()).unwrap_or(a.port);
    let shown_host = match a.host {
        "0.0.0.0" | "::" | "[::]" => "127.0.0.1".to_string(),
        h if h.contains(':') && !h.starts_with('[') => format!("[{h}]"),
        h => h.to_string(),
    };
    println!("robotc serve: http://{shown_host}:{port}/");
    let _ = std::io::stdout().flush();
    let guard = std::sync::Arc::new(Guard::new(a.host, port));
    let (tx, rx) = mpsc::channel::<Msg>();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(stream) = stream else { continue };
            let tx = tx.clone();
            let guard = guard.clone();
            std::thread::spawn(move || connection(stream, &guard, &tx));
        }
    });
    let start = Instant::now();
    loop {
        let now = start.elapsed().as_secs_f64();
        let msg = match app.next_deadline() {
            Some(d) => match rx.recv_timeout(Duration::from_secs_f64((d - now).clamp(0.0, 3600.0)))
            {
                Ok(m) => m,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    app.advance(start.elapsed().as_secs_f64());
                    continue;
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            },
            None => match rx.recv() {
                Ok(m) => m,
                Err(_) => break,
            },
        };
        let Msg::Request(req, reply) = msg;
        let now = start.elapsed().as_secs_f64();
        // A panic in one request must not end the session for the others: answer 500.
        let resp = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| app.handle(&req, now)))
            .unwrap_or_else(|_| Response::error(500, codes::SERVE_BAD_REQUEST, "internal error"));
        let _ = reply.send(resp);
    }
    0
}
