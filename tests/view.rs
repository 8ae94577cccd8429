//! `robotc preview` and `robotc serve` end to end (docs/view.md): exit codes, the HTML
//! page's embedded scene, SVG snapshots and determinism, the failing program's diagnostic
//! in the view, W1101/W1102, and the HTTP server's contract — Origin and Host checks, no
//! path traversal, 404/405/413, malformed bodies answered with E1110 and never a panic,
//! the approval gate (E1115), and a seed-000 session over the API.
//! (tests/browser/run.mjs drives the same pages in Chromium.)

use serde_json::Value;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::robotc;

fn temp_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("robotc-view-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(name: &str, text: &str) -> String {
    let p = temp_dir().join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn palette_with(from: &str, to: &str) -> String {
    let src = std::fs::read_to_string("examples/palette/main.robo").unwrap();
    assert!(src.contains(from));
    src.replace(from, to)
}

/// The scene document embedded in a preview page.
fn embedded_doc(html: &str) -> Value {
    let start = html
        .find("<script type=\"application/json\" id=\"robotc-scene\">")
        .expect("the page embeds the scene");
    let rest = &html[start..];
    let open = rest.find('>').unwrap() + 1;
    let close = rest.find("</script>").unwrap();
    serde_json::from_str(&rest[open..close]).expect("the embedded scene is JSON")
}

const EXAMPLES: [&str; 5] = [
    "die_assembly",
    "handover",
    "palette",
    "regions",
    "screw_nut",
];

#[test]
fn preview_of_every_example_is_one_self_contained_page() {
    for ex in EXAMPLES {
        let out = temp_dir().join(format!("{ex}.html"));
        let o = robotc(&[
            "preview",
            &format!("examples/{ex}/main.robo"),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{ex}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let html = std::fs::read_to_string(&out).unwrap();
        // Self-contained: no external scripts, styles or fetches.
        for bad in [
            "<script src",
            "<link rel=\"stylesheet\"",
            "http://",
            "https://",
            "import(",
        ] {
            let hits: Vec<_> = html.match_indices(bad).collect();
            // The SVG namespace never appears in the page; nothing else may.
            assert!(hits.is_empty(), "{ex}: the page contains `{bad}`");
        }
        let doc = embedded_doc(&html);
        assert_eq!(doc["version"], 2);
        let robot = &doc["cell"]["robot"];
        assert!(robot["joints"].as_array().unwrap().len() >= 6, "{ex}");
        assert!(
            !robot["tool"].as_array().unwrap().is_empty(),
            "{ex}: the tool is drawn"
        );
        let plans = doc["plans"].as_array().unwrap();
        assert!(!plans.is_empty());
        let shown = &plans[doc["selected"].as_u64().unwrap() as usize];
        assert!(shown["verified"].as_bool().unwrap());
        assert!(shown["failure"].is_null(), "{ex}: {}", shown["failure"]);
        let kinds: Vec<&str> = shown["segments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["kind"].as_str().unwrap())
            .collect();
        assert!(
            kinds.contains(&"joint") && kinds.contains(&"linear"),
            "{ex}: {kinds:?}"
        );
        let markers = shown["markers"].as_array().unwrap();
        assert!(
            markers.iter().any(|m| m["kind"] == "close"),
            "{ex}: the gripper closes somewhere"
        );
        // Frames are in time order and end at the plan's duration. The columns (docs/view.md):
        // one time and one step a frame, the joints of every frame in a row, each column as
        // differences from the frame before.
        let frames = &shown["frames"];
        let column = |k: &str| -> Vec<i64> {
            frames[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_i64().unwrap())
                .collect()
        };
        let (t_ms, q_urad, steps) = (column("t_ms"), column("q_urad"), column("step"));
        assert!(t_ms.iter().all(|&d| d >= 0), "{ex}: time never goes back");
        assert!(steps.iter().all(|&d| d >= 0), "{ex}: steps never go back");
        let joints = doc["cell"]["robot"]["home"].as_array().unwrap().len();
        assert_eq!(steps.len(), t_ms.len(), "{ex}");
        assert_eq!(q_urad.len(), t_ms.len() * joints, "{ex}");
        let end_ms: i64 = t_ms.iter().sum();
        assert_eq!(end_ms as f64 / 1000.0, shown["duration"].as_f64().unwrap());
        // Each segment ends at a frame, and its path is whole points.
        for seg in shown["segments"].as_array().unwrap() {
            assert!(
                (seg["end_frame"].as_u64().unwrap() as usize) < t_ms.len(),
                "{ex}"
            );
            assert_eq!(seg["points_um"].as_array().unwrap().len() % 3, 0, "{ex}");
        }
        assert!(shown["duration"].as_f64().unwrap() > 1.0);
    }
}

#[test]
fn guarded_moves_are_their_own_kind() {
    let o = robotc(&["preview", "examples/handover/main.robo"]);
    assert_eq!(o.status.code(), Some(0));
    let doc = embedded_doc(&String::from_utf8_lossy(&o.stdout));
    let plan = &doc["plans"][doc["selected"].as_u64().unwrap() as usize];
    assert!(plan["segments"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s["kind"] == "guarded"));
}

#[test]
fn preview_of_a_program_failing_verification_shows_the_failed_target() {
    // L10 2.6 m away: the first move of `sort` cannot reach it.
    let file = write(
        "unreachable.robo",
        &palette_with(
            "slot L10 at [0, 260, 10] mm",
            "slot L10 at [0, 2600, 10] mm",
        ),
    );
    let out = temp_dir().join("unreachable.html");
    let o = robotc(&[
        "preview",
        &file,
        "--task",
        "sort",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "written, but the program has errors"
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("E0701"), "{stderr}");
    let html = std::fs::read_to_string(&out).unwrap();
    let doc = embedded_doc(&html);
    let plans = doc["plans"].as_array().unwrap();
    assert_eq!(plans.len(), 1, "--task keeps only that task");
    let plan = &plans[0];
    let f = &plan["failure"];
    assert_eq!(f["code"], "E0701");
    assert_eq!(f["step"], 0);
    assert!(
        f["message"].as_str().unwrap().contains("out of reach"),
        "{f}"
    );
    assert!(f["target"].as_str().unwrap().contains("palette.L10"), "{f}");
    // The marker is at the unreachable point, 150 mm above L10 (y = -60 + 2600 mm).
    let at = f["at"].as_array().unwrap();
    assert!((at[1].as_f64().unwrap() - 2.54).abs() < 0.01, "{f}");
    assert!(plan["steps"][0]["failed"].as_bool().unwrap());
    // What was verified before the failure is shown: the pick of block3 (grasp, lift).
    assert!(!plan["segments"].as_array().unwrap().is_empty());
    assert_eq!(plan["steps"].as_array().unwrap().len(), 1);

    // The SVG shows it too.
    let o = robotc(&["preview", &file, "--task", "sort", "--format", "svg"]);
    assert_eq!(o.status.code(), Some(1));
    let svg = String::from_utf8_lossy(&o.stdout);
    assert!(svg.contains("error[E0701]"), "{svg}");
    assert!(svg.contains("stroke=\"#e00000\""));
}

#[test]
fn preview_without_a_verified_plan_warns_w1102_and_exits_1() {
    let file = write(
        "symbolic.robo",
        &palette_with("task warmup {\n", "task warmup {\n    pick block77\n"),
    );
    let o = robotc(&["preview", &file]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("W1102"), "{stderr}");
    let doc = embedded_doc(&String::from_utf8_lossy(&o.stdout));
    assert!(doc["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .any(|d| d["code"] == "W1102"));
    assert!(doc["plans"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["verified"] == false && p["segments"].as_array().unwrap().is_empty()));
    // The cell is still drawn.
    assert!(doc["cell"]["objects"].as_array().unwrap().len() > 5);
}

#[test]
fn an_object_without_a_size_warns_w1101() {
    let file = write(
        "nosize.robo",
        &palette_with(
            "    object block3: block in palette.L1\n",
            "    object block3: block in palette.L1\n    object marker_post: misc at [300, 300, 0] mm\n",
        ),
    );
    let o = robotc(&["preview", &file, "--task", "warmup"]);
    assert_eq!(o.status.code(), Some(0), "a warning only");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("W1101") && stderr.contains("marker_post"),
        "{stderr}"
    );
}

#[test]
fn preview_usage_errors_exit_2_and_write_nothing() {
    let out = temp_dir().join("never.html");
    let o = robotc(&[
        "preview",
        "examples/palette/main.robo",
        "--task",
        "nope",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no task `nope`"));
    assert!(!out.exists());
    let o = robotc(&["preview", "no/such/file.robo", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
    let o = robotc(&[
        "preview",
        "examples/palette/main.robo",
        "-o",
        "/no/such/dir/x.html",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = robotc(&["preview", "examples/palette/main.robo", "--format", "png"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn svg_views_are_deterministic() {
    for ex in EXAMPLES {
        let a = robotc(&[
            "preview",
            &format!("examples/{ex}/main.robo"),
            "--format",
            "svg",
        ]);
        let b = robotc(&[
            "preview",
            &format!("examples/{ex}/main.robo"),
            "--format",
            "svg",
        ]);
        assert_eq!(a.status.code(), Some(0));
        assert_eq!(a.stdout, b.stdout, "{ex}");
        let s = String::from_utf8(a.stdout).unwrap();
        assert!(s.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(s.contains("<g id=\"top\">") && s.contains("<g id=\"side\">"));
        // One decimal everywhere, no negative zero.
        assert!(!s.contains("-0.0,") && !s.contains("\"-0.0\""), "{ex}");
    }
}

#[test]
fn svg_snapshot_screw_nut() {
    let o = robotc(&["preview", "examples/screw_nut/main.robo", "--format", "svg"]);
    assert_eq!(o.status.code(), Some(0));
    insta::assert_snapshot!("svg_screw_nut", String::from_utf8(o.stdout).unwrap());
}

#[test]
fn svg_snapshot_of_a_failed_target() {
    // Written under target/ by a relative path, so the title in the SVG is the same everywhere.
    let src = palette_with(
        "slot L10 at [0, 260, 10] mm",
        "slot L10 at [0, 2600, 10] mm",
    );
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/view-tests");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("unreachable.robo"), src).unwrap();
    let o = robotc(&[
        "preview",
        "target/view-tests/unreachable.robo",
        "--task",
        "sort",
        "--format",
        "svg",
    ]);
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!("svg_failed_target", String::from_utf8(o.stdout).unwrap());
}

#[test]
fn svg_snapshot_handover() {
    let o = robotc(&["preview", "examples/handover/main.robo", "--format", "svg"]);
    assert_eq!(o.status.code(), Some(0));
    insta::assert_snapshot!("svg_handover", String::from_utf8(o.stdout).unwrap());
}

// ---- robotc serve ------------------------------------------------------------------------

struct Server {
    child: Child,
    port: u16,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(file: &str) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_robotc"))
        .args(["serve", file, "--port", "0"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("serve starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let port = line
        .trim()
        .strip_prefix("robotc serve: http://127.0.0.1:")
        .and_then(|r| r.strip_suffix('/'))
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("serve printed `{line}`"));
    Server { child, port }
}

/// Sends raw bytes, returns (status, body).
fn raw(port: u16, request: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    s.write_all(request).unwrap();
    // Nothing more comes: a request cut short is answered at once, not at the timeout.
    let _ = s.shutdown(std::net::Shutdown::Write);
    let mut buf = Vec::new();
    let _ = s.read_to_end(&mut buf);
    let text = String::from_utf8_lossy(&buf).into_owned();
    let status = text
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    let body = text
        .split_once("\r\n\r\n")
        .map(|x| x.1.to_string())
        .unwrap_or_default();
    (status, body)
}

fn request(
    port: u16,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &str,
) -> (u16, String) {
    let mut r = format!("{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n");
    for (k, v) in headers {
        r.push_str(&format!("{k}: {v}\r\n"));
    }
    r.push_str(&format!("Content-Length: {}\r\n\r\n{body}", body.len()));
    raw(port, r.as_bytes())
}

fn json(body: &str) -> Value {
    serde_json::from_str(body).unwrap_or_else(|e| panic!("not JSON ({e}): {body}"))
}

fn event(port: u16, ev: &str) -> (u16, Value) {
    let (s, b) = request(
        port,
        "POST",
        "/api/event",
        &[("Content-Type", "application/json")],
        ev,
    );
    (s, json(&b))
}

fn error_code(v: &Value) -> &str {
    v["error"]["code"].as_str().unwrap_or("")
}

#[test]
fn serve_serves_its_page_scene_and_state() {
    let srv = serve("examples/palette/main.robo");
    let (s, page) = request(srv.port, "GET", "/", &[], "");
    assert_eq!(s, 200);
    assert!(page.contains("<canvas id=\"view\""));
    let (s, scene) = request(srv.port, "GET", "/api/scene", &[], "");
    assert_eq!(s, 200);
    let scene = json(&scene);
    assert!(scene["cell"]["objects"]
        .as_array()
        .unwrap()
        .iter()
        .any(|o| o["name"] == "block3" && o["selectable"] == true));
    assert!(scene["cell"]["slots"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s["id"] == "palette.L10" && s["drawn"] == true));
    let (s, state) = request(srv.port, "GET", "/api/state?x=1", &[], "");
    assert_eq!(s, 200);
    let state = json(&state);
    assert_eq!(state["running"], false);
    assert_eq!(state["queue"].as_array().unwrap().len(), 0);
    assert_eq!(
        state["current"]["objects"].as_array().unwrap().len(),
        scene["cell"]["objects"].as_array().unwrap().len()
    );
}

#[test]
fn serve_checks_origin_and_host() {
    let srv = serve("examples/palette/main.robo");
    let p = srv.port;
    let ev = r#"{"modality":"command","line":"queue"}"#;
    let own = format!("http://127.0.0.1:{p}");
    let (s, _) = request(p, "POST", "/api/event", &[("Origin", &own)], ev);
    assert_eq!(s, 200, "the page's own origin");
    for foreign in [
        "http://evil.example",
        "null",
        "http://127.0.0.1:1",
        "https://127.0.0.1",
    ] {
        let (s, b) = request(p, "POST", "/api/event", &[("Origin", foreign)], ev);
        assert_eq!(s, 403, "{foreign}");
        assert_eq!(error_code(&json(&b)), "E1111");
    }
    let (s, b) = request(
        p,
        "GET",
        "/api/state",
        &[("Origin", "http://evil.example")],
        "",
    );
    assert_eq!(s, 403);
    assert_eq!(error_code(&json(&b)), "E1111");
    // DNS rebinding: the right address under another name.
    let (s, b) = raw(
        p,
        format!("GET /api/state HTTP/1.1\r\nHost: evil.example:{p}\r\n\r\n").as_bytes(),
    );
    assert_eq!(s, 403);
    assert_eq!(error_code(&json(&b)), "E1111");
    let (s, _) = raw(
        p,
        format!("GET /api/state HTTP/1.1\r\nHost: localhost:{p}\r\n\r\n").as_bytes(),
    );
    assert_eq!(s, 200);
    let (s, b) = raw(p, b"GET /api/state HTTP/1.1\r\n\r\n");
    assert_eq!(s, 400, "no Host");
    assert_eq!(error_code(&json(&b)), "E1110");
}

#[test]
fn serve_serves_nothing_outside_its_own_assets() {
    let srv = serve("examples/palette/main.robo");
    for path in [
        "/../../etc/passwd",
        "/..%2f..%2fetc%2fpasswd",
        "/%2e%2e/Cargo.toml",
        "/Cargo.toml",
        "/src/main.rs",
        "/examples/palette/main.robo",
        "/api/",
        "/api/state/../../Cargo.toml",
        "//etc/passwd",
        "/index.html/..",
        "*",
    ] {
        let (s, b) = request(srv.port, "GET", path, &[], "");
        assert_eq!(s, 404, "{path}");
        assert_eq!(error_code(&json(&b)), "E1112", "{path}");
        assert!(!b.contains("root:"), "{path}");
    }
    let (s, b) = request(srv.port, "GET", "/api/event", &[], "");
    assert_eq!(s, 405);
    assert_eq!(error_code(&json(&b)), "E1113");
    let (s, b) = request(srv.port, "DELETE", "/", &[], "");
    assert_eq!(s, 405);
    assert_eq!(error_code(&json(&b)), "E1113");
}

#[test]
fn serve_answers_bad_requests_with_errors_and_keeps_going() {
    let srv = serve("examples/palette/main.robo");
    let p = srv.port;
    for body in [
        "not json",
        "[1, 2]",
        "\"say\"",
        "{\"modality\": 5}",
        "{}",
        "{\"modality\":",
        "\u{0}\u{1}",
    ] {
        let (s, b) = event(p, body);
        assert_eq!(s, 400, "{body}");
        assert_eq!(error_code(&b), "E1110", "{body}");
    }
    // Well-formed JSON the engine cannot use: its own error line, as a 400.
    for body in [
        r#"{"modality":"select"}"#,
        r#"{"modality":"point","x":"a","y":1,"z":2}"#,
        r#"{"modality":"telepathy"}"#,
    ] {
        let (s, b) = event(p, body);
        assert_eq!(s, 400, "{body}: {b}");
        assert_eq!(error_code(&b), "E1110");
        assert!(b["lines"][0].as_str().unwrap().starts_with("error:"), "{b}");
    }
    let (s, b) = request(p, "POST", "/api/approve", &[], "{bad");
    assert_eq!(s, 400);
    assert_eq!(error_code(&json(&b)), "E1110");
    // Invalid UTF-8 body.
    let mut r =
        format!("POST /api/event HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\nContent-Length: 3\r\n\r\n")
            .into_bytes();
    r.extend_from_slice(&[0xff, 0xfe, 0x7b]);
    let (s, _) = raw(p, &r);
    assert_eq!(s, 400);
    // Malformed request lines and headers.
    for req in [
        &b"GARBAGE\r\n\r\n"[..],
        b"GET / HTTP/9\r\n\r\n",
        b"GET / HTTP/1.1 extra\r\n\r\n",
        b"GET / HTTP/1.1\r\nno colon here\r\n\r\n",
        b"\xff\xfe / HTTP/1.1\r\n\r\n",
    ] {
        let (s, b) = raw(p, req);
        assert_eq!(s, 400, "{}", String::from_utf8_lossy(req));
        assert_eq!(error_code(&json(&b)), "E1110");
    }
    let (s, b) = raw(
        p,
        format!("POST /api/event HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\nContent-Length: x\r\n\r\n")
            .as_bytes(),
    );
    assert_eq!(s, 400);
    assert_eq!(error_code(&json(&b)), "E1110");
    let (s, b) = raw(p, format!("POST /api/event HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n").as_bytes());
    assert_eq!(s, 400);
    assert_eq!(error_code(&json(&b)), "E1110");
    // Too large.
    let (s, b) = raw(
        p,
        format!(
            "POST /api/event HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\nContent-Length: 100000\r\n\r\n"
        )
        .as_bytes(),
    );
    assert_eq!(s, 413);
    assert_eq!(error_code(&json(&b)), "E1114");
    let mut big = format!("GET / HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\n");
    for i in 0..800 {
        big.push_str(&format!("X-Filler-{i}: {}\r\n", "a".repeat(20)));
    }
    big.push_str("\r\n");
    let (s, b) = raw(p, big.as_bytes());
    assert_eq!(s, 413);
    assert_eq!(error_code(&json(&b)), "E1114");
    // A connection that sends nothing, or half a request, does not block the others.
    let idle = TcpStream::connect(("127.0.0.1", p)).unwrap();
    let mut half = TcpStream::connect(("127.0.0.1", p)).unwrap();
    half.write_all(b"POST /api/event HTTP/1.1\r\nContent-Length: 50\r\n\r\n{")
        .unwrap();
    // After all that the server still works.
    let (s, b) = request(p, "GET", "/api/state", &[], "");
    assert_eq!(s, 200);
    assert_eq!(json(&b)["running"], false);
    drop((idle, half));
}

fn state(port: u16) -> Value {
    let (s, b) = request(port, "GET", "/api/state", &[], "");
    assert_eq!(s, 200);
    json(&b)
}

#[test]
fn serve_move_and_two_clicks_queue_approve_and_execute() {
    let srv = serve("examples/palette/main.robo");
    let p = srv.port;
    let (s, r) = event(p, r#"{"modality":"speech","text":"move"}"#);
    assert_eq!(s, 200, "{r}");
    let (s, _) = event(p, r#"{"modality":"select","target":"block3"}"#);
    assert_eq!(s, 200);
    let (s, r) = event(p, r#"{"modality":"select","target":"palette.L10"}"#);
    assert_eq!(s, 200);
    assert_eq!(r["lines"][0], "queued 1: move block3 to palette.L10", "{r}");
    let st = &r["state"];
    assert_eq!(st["queue"][0]["text"], "move block3 to palette.L10");
    assert_eq!(st["queue"][0]["approved"], false);
    // The queued command's path is previewed from where the robot is.
    let plan = &st["plan"];
    assert!(!plan["segments"].as_array().unwrap().is_empty());
    assert!(plan["steps"][0]["text"]
        .as_str()
        .unwrap()
        .contains("block3"));
    assert!(plan["groups"].is_null());
    assert_eq!(st["groups"][0], 0);
    // Execute waits for approval.
    let (s, r) = event(p, r#"{"modality":"command","line":"execute"}"#);
    assert_eq!(s, 409);
    assert_eq!(error_code(&r), "E1115");
    assert_eq!(
        r["state"]["queue"].as_array().unwrap().len(),
        1,
        "the queue is unchanged"
    );
    let (s, r) = request(p, "POST", "/api/approve", &[], "{}");
    assert_eq!(s, 200);
    let r = json(&r);
    assert_eq!(r["state"]["approved"], 1);
    let (s, r) = event(p, r#"{"modality":"command","line":"execute"}"#);
    assert_eq!(s, 200, "{r}");
    assert!(
        r["lines"][0]
            .as_str()
            .unwrap()
            .starts_with("executing 1 step"),
        "{r}"
    );
    let run = &r["state"]["run"];
    assert!(run["end"].as_f64().unwrap() > run["start"].as_f64().unwrap());
    assert!(!run["plan"]["frames"]["t_ms"].as_array().unwrap().is_empty());
    // The run takes its simulated time on the wall clock.
    let start = Instant::now();
    let mut st = state(p);
    while st["running"] == true && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(200));
        st = state(p);
    }
    assert_eq!(st["running"], false);
    assert_eq!(st["world"]["objects"]["block3"]["parent"], "palette.L10");
    assert!(st["log"]
        .as_array()
        .unwrap()
        .iter()
        .any(|l| l["text"].as_str().unwrap().starts_with("done:")));
    // The view of the world now has block3 over L10 (0, 260 mm from the palette centre).
    let names = scene_names(p);
    let i = names.iter().position(|n| n == "block3").unwrap();
    let y = st["current"]["objects"][i]["p"][1].as_f64().unwrap();
    assert!((y - 0.2).abs() < 0.002, "block3 at y = {y}");
}

fn scene_names(port: u16) -> Vec<String> {
    let (_, b) = request(port, "GET", "/api/scene", &[], "");
    let v = json(&b);
    v["cell"]["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["name"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn serve_reject_takes_the_proposed_command_off_the_queue() {
    let srv = serve("examples/palette/main.robo");
    let p = srv.port;
    let (s, r) = event(
        p,
        r#"{"modality":"statement","text":"move block3 to palette.L10"}"#,
    );
    assert_eq!(s, 200);
    assert_eq!(r["state"]["queue"].as_array().unwrap().len(), 1);
    let (s, r) = request(p, "POST", "/api/reject", &[], "");
    assert_eq!(s, 200);
    let r = json(&r);
    assert_eq!(r["state"]["queue"].as_array().unwrap().len(), 0);
    assert!(
        r["lines"][1].as_str().unwrap().starts_with("undone:"),
        "{r}"
    );
    // A rejected (unreachable) statement never joins the queue; its diagnostic is told.
    let (s, r) = event(
        p,
        r#"{"modality":"statement","text":"move block3 to nowhere"}"#,
    );
    assert_eq!(s, 200);
    assert!(
        r["lines"][0].as_str().unwrap().starts_with("rejected:"),
        "{r}"
    );
    assert_eq!(r["state"]["queue"].as_array().unwrap().len(), 0);
}

#[test]
fn serve_refuses_a_program_with_errors() {
    let file = write("broken.robo", "task t {\n  pick nothing_here\n}\n");
    let o = robotc(&["serve", &file, "--port", "0"]);
    assert_eq!(o.status.code(), Some(1));
    let o = robotc(&["serve", "no/such/file.robo", "--port", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn serve_survives_random_requests() {
    let srv = serve("examples/palette/main.robo");
    let p = srv.port;
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let pieces: [&[u8]; 10] = [
        b"GET ",
        b"POST ",
        b"/api/event",
        b" HTTP/1.1\r\n",
        b"Host: 127.0.0.1\r\n",
        b"Content-Length: 7\r\n",
        b"\r\n",
        b"{\"modality\":\"select\",\"target\":\"block3\"}",
        b"\xff\x00\x80",
        b":",
    ];
    for _ in 0..60 {
        let mut req = Vec::new();
        for _ in 0..(next() % 12) {
            let k = (next() % 12) as usize;
            match pieces.get(k) {
                Some(piece) => req.extend_from_slice(piece),
                None => req.extend((0..next() % 20).map(|_| (next() % 256) as u8)),
            }
        }
        req.extend_from_slice(b"\r\n\r\n");
        let (s, _) = raw(p, &req);
        assert!(s == 0 || (200..500).contains(&s), "status {s}");
    }
    let (s, b) = request(p, "GET", "/api/state", &[], "");
    assert_eq!(s, 200);
    assert_eq!(json(&b)["running"], false);
}

/// A task with branches on the cell's inputs is previewed one plan per path: each named
/// by its readings as `check` names it, its timeline as long as the simulator's run of
/// that path (the cross-check's), its steps labelled with the reading they run under.
#[test]
fn preview_of_a_branching_task_has_a_plan_and_a_timeline_per_path() {
    let file = "tests/branches/irb140.robo";
    let out = temp_dir().join("branches.html");
    let o = robotc(&["preview", file, "-o", out.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let doc = embedded_doc(&std::fs::read_to_string(&out).unwrap());
    let plans = doc["plans"].as_array().unwrap();
    let loaded = robotc::driver::load(&[file.into()]).unwrap();
    let mut c = robotc::driver::check_for_robot(&loaded, None, None);
    let runs = robotc::driver::cross_check(&mut c, &loaded.map, None, None).expect("simulated");
    let task = &c.ir.tasks[0];
    assert_eq!(plans.len(), runs.paths.len());
    assert_eq!(plans.len(), 16);
    for (plan, run) in plans.iter().zip(&runs.paths) {
        assert_eq!(plan["name"], "main");
        let label =
            robotc_sema::print::path_label(&c.program, &loaded.map, &task.branches, &run.reads);
        assert_eq!(plan["path"].as_str(), Some(label.as_str()));
        let (sim, preview) = (run.report.cycle_time_s, plan["duration"].as_f64().unwrap());
        assert!(
            (sim - preview).abs() <= 1e-3,
            "{label}: run {sim:.4} s, preview {preview:.4} s"
        );
        assert!(plan["failure"].is_null());
        assert!(plan.get("more_paths").is_none());
    }
    // The first path puts the block into the tray; the ninth (part_good false) into the
    // bin, after setting the lamp: each step says the reading it runs under.
    let when = |p: &Value| -> Vec<String> {
        p["steps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                format!(
                    "{} [{}]",
                    s["text"].as_str().unwrap(),
                    s["when"].as_str().unwrap_or("")
                )
            })
            .collect()
    };
    assert_eq!(
        when(&plans[0]),
        ["move block1 to tray.A [part_good true (line 27)]"]
    );
    assert_eq!(
        when(&plans[9]),
        [
            "set reject_lamp [part_good false (line 27)]",
            "move block1 to bin.A [part_good false (line 27)]",
            "reset reject_lamp [part_good false (line 36)]",
        ]
    );
    assert_eq!(
        when(&plans[7])[1..4],
        [
            "pulse next_part 200 ms [tray_full false: iteration 1 (line 33)]",
            "pulse next_part 200 ms [tray_full false: iteration 2 (line 33)]",
            "pulse next_part 200 ms [tray_full false: iteration 3 (line 33)]",
        ]
    );
}
