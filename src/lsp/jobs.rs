//! The language server's two threads and the slots that feed them: the worker analyses
//! each document's newest text symbolically, the verifier verifies it geometrically; a new
//! edit replaces what waits and cancels what runs.

use super::document::{analyze_guarded, Analysis, Verification};
use lsp_server::Message;
use lsp_types::Uri;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex};

/// Work waiting for a thread: one entry per document (its newest), plus the cancel flag of
/// the entry being worked on.
pub(super) struct Slots<T> {
    state: Mutex<SlotState<T>>,
    ready: Condvar,
}

struct SlotState<T> {
    waiting: Vec<(Uri, u64, T)>,
    running: Option<(Uri, Arc<AtomicBool>)>,
    closed: bool,
}

impl<T> Default for Slots<T> {
    fn default() -> Self {
        Slots {
            state: Mutex::new(SlotState {
                waiting: Vec::new(),
                running: None,
                closed: false,
            }),
            ready: Condvar::new(),
        }
    }
}

impl<T> Slots<T> {
    fn lock(&self) -> std::sync::MutexGuard<'_, SlotState<T>> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Puts a document's newest work in its slot, dropping what waited there.
    pub(super) fn put(&self, uri: Uri, revision: u64, work: T) {
        let mut s = self.lock();
        s.waiting.retain(|(u, _, _)| *u != uri);
        s.waiting.push((uri, revision, work));
        self.ready.notify_one();
    }

    /// The document changed: what waits for it is dropped, and the work on it under way
    /// is cancelled.
    pub(super) fn supersede(&self, uri: &Uri) {
        let mut s = self.lock();
        s.waiting.retain(|(u, _, _)| u != uri);
        if let Some((u, cancel)) = &s.running {
            if u == uri {
                cancel.store(true, Ordering::Relaxed);
            }
        }
    }

    /// Waits for work and takes the oldest document's, with the flag that cancels it;
    /// `None` once closed.
    pub(super) fn take(&self) -> Option<(Uri, u64, T, Arc<AtomicBool>)> {
        let mut s = self.lock();
        loop {
            if s.closed {
                return None;
            }
            if !s.waiting.is_empty() {
                let (uri, revision, work) = s.waiting.remove(0);
                let cancel = Arc::new(AtomicBool::new(false));
                s.running = Some((uri.clone(), cancel.clone()));
                return Some((uri, revision, work, cancel));
            }
            s = self.ready.wait(s).unwrap_or_else(|e| e.into_inner());
        }
    }

    pub(super) fn close(&self) {
        let mut s = self.lock();
        s.closed = true;
        s.waiting.clear();
        if let Some((_, cancel)) = &s.running {
            cancel.store(true, Ordering::Relaxed);
        }
        self.ready.notify_all();
    }
}

pub(super) enum Event {
    Client(Message),
    ClientGone,
    Analyzed(Arc<Analysis>),
    Verified(Arc<Verification>),
}

/// The worker: analyses the newest text of each document (symbolically). An analysis made
/// superseded while it ran is dropped by the main loop (its revision is old).
pub(super) fn worker(jobs: &Slots<Arc<String>>, events: mpsc::Sender<Event>) {
    while let Some((uri, revision, text, _)) = jobs.take() {
        let analysis = analyze_guarded(uri, revision, text);
        if events.send(Event::Analyzed(Arc::new(analysis))).is_err() {
            return;
        }
    }
}

/// Verifies geometrically, on its own thread so that a slow verification never delays the
/// symbolic diagnostics, hover or completion of newer text. Each document keeps a memo of
/// its verified steps between versions; the next edit cancels a verification under way.
pub(super) fn verifier(jobs: &Slots<Arc<Analysis>>, events: mpsc::Sender<Event>) {
    let mut memos: HashMap<String, robotc_verify::memo::StepMemo> = HashMap::new();
    while let Some((uri, revision, a, cancel)) = jobs.take() {
        let memo = memos.entry(uri.as_str().to_string()).or_default();
        let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let ide = &a.ide;
            let mut ir = ide.ir().clone();
            let hooks = robotc_verify::memo::Hooks {
                memo: Some(memo),
                cancel: Some(&cancel),
            };
            let found = robotc_verify::verify_with(ide.program(), ide.map(), &mut ir, None, hooks)?;
            let diagnostics = ide.place(&found).iter().map(|d| a.diagnostic(d)).collect();
            Some((diagnostics, ir))
        }));
        let (diagnostics, ir) = match attempt {
            Ok(Some(done)) => done,
            Ok(None) => continue, // cancelled: a newer text is coming
            Err(_) => {
                // The memo may hold a half-made entry: start this document afresh.
                memos.remove(uri.as_str());
                continue;
            }
        };
        let v = Verification {
            uri,
            revision,
            diagnostics,
            ir,
        };
        if events.send(Event::Verified(Arc::new(v))).is_err() {
            return;
        }
    }
}
