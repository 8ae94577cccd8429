// robotc serve: the REPL session behind the page. Clicks on objects and slots are `select`
// events, clicks on surfaces `point` events (mm), typed words `speech` events, all through
// the event protocol of docs/repl.md (POST /api/event).
'use strict';

(async () => {
  const el = RV.el;
  const getJson = async (path) => (await fetch(path, { cache: 'no-store' })).json();
  const doc = await getJson('/api/scene');
  const canvas = document.getElementById('view');
  const panel = document.getElementById('panel');
  const view = new RV.View(canvas, doc.cell);
  let state = null, busy = false, clientStart = performance.now();

  panel.append(el('h1', {}, doc.title));
  const mode = el('select', { id: 'mode' },
    el('option', { value: 'speech' }, 'say'),
    el('option', { value: 'statement' }, 'statement'),
    el('option', { value: 'command' }, 'REPL line'));
  const box = el('input', { id: 'say', type: 'text', placeholder: 'move  ·  pick block3  ·  queue', autocomplete: 'off' });
  box.addEventListener('keydown', (e) => { if (e.key === 'Enter') submit(); });
  const send = el('button', { id: 'send', onclick: () => submit() }, 'send');
  panel.append(el('div', { class: 'controls' }, mode, box, send));
  panel.append(el('div', { class: 'pending', id: 'pending' }, 'Click an object or slot to select it, a surface to point at it.'));
  const approve = el('button', { id: 'approve', onclick: () => post('/api/approve', {}) }, 'approve');
  const reject = el('button', { id: 'reject', onclick: () => post('/api/reject', {}) }, 'reject');
  const undo = el('button', { id: 'undo', onclick: () => event({ modality: 'command', line: 'undo' }) }, 'undo');
  const exec = el('button', { id: 'execute', onclick: () => event({ modality: 'command', line: 'execute' }) }, 'execute');
  const stop = el('button', { id: 'stop', onclick: () => event({ modality: 'command', line: 'stop' }) }, 'stop');
  panel.append(el('div', { class: 'controls' }, approve, reject, undo, exec, stop));
  panel.append(RV.viewButtons(view), RV.legend(false));
  const queueList = el('ol', { id: 'queue', class: 'queue' });
  const logList = el('ul', { id: 'log', class: 'log' });
  const worldBox = el('div', { id: 'world', class: 'note' });
  panel.append(el('h2', {}, 'Queue'), queueList, el('h2', {}, 'Session'), logList, el('h2', {}, 'World'), worldBox);

  async function post(path, body) {
    busy = true;
    try {
      const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
      const j = await r.json();
      if (j.state) apply(j.state);
      return j;
    } finally { busy = false; }
  }
  const event = (ev) => post('/api/event', ev);
  function submit() {
    const text = box.value.trim();
    if (!text) return;
    box.value = '';
    const m = mode.value;
    if (m === 'speech') event({ modality: 'speech', text });
    else if (m === 'statement') event({ modality: 'statement', text });
    else event({ modality: 'command', line: text });
  }
  const selectable = new Set(doc.cell.objects.filter((o) => o.selectable).map((o) => o.name));
  view.onpick = (hit) => {
    if (hit.kind === 'object' && selectable.has(hit.name)) event({ modality: 'select', target: hit.name });
    else if (hit.kind === 'slot') event({ modality: 'select', target: hit.name });
    else if (hit.kind !== 'robot') {
      const mm = hit.point.map((v) => Math.round(v * 10000) / 10);
      event({ modality: 'point', x: mm[0], y: mm[1], z: mm[2] });
    }
  };

  function apply(s) {
    state = s;
    RV.decodePlan(s.plan);
    if (s.run) RV.decodePlan(s.run.plan);
    queueList.textContent = '';
    if (!s.queue.length) queueList.append(el('li', { class: 'none' }, 'empty'));
    s.queue.forEach((q) => queueList.append(el('li', { class: q.approved ? 'approved' : 'proposed' }, q.text + (q.approved ? '  ✓' : '  (proposed)'))));
    approve.disabled = s.running || s.approved >= s.queue.length;
    reject.disabled = s.running || s.approved >= s.queue.length;
    exec.disabled = s.running || !s.queue.length || s.approved < s.queue.length;
    undo.disabled = s.running || !s.queue.length;
    stop.disabled = !s.running;
    logList.textContent = '';
    for (const l of s.log.slice(-120)) logList.append(el('li', { class: l.kind }, l.text));
    logList.scrollTop = logList.scrollHeight;
    const w = s.world || {};
    worldBox.textContent = `holding ${w.holding || 'nothing'}; ` + Object.entries(w.objects || {})
      .filter(([n]) => selectable.has(n)).map(([n, o]) => `${n} in ${o.parent}`).join(', ');
    clientStart = performance.now() - s.now * 1000;
    draw();
  }
  function draw() {
    if (!state) return;
    const run = state.run;
    if (state.running && run && run.plan && run.plan.frames) {
      // The simulator's run, animated over its simulated time window.
      const now = (performance.now() - clientStart) / 1000;
      const u = Math.max(0, Math.min(1, (now - run.start) / Math.max(1e-3, run.end - run.start)));
      const st = RV.stateAt(doc.cell, run.plan, RV.frameAt(run.plan, u * run.plan.duration));
      view.overlay = { segments: run.plan.segments, markers: run.plan.markers, failure: null, highlight: st.step, dim: [] };
      view.setState(st);
      return;
    }
    const plan = state.plan;
    const cur = state.current || {};
    if (plan && plan.segments) {
      const segs = plan.segments.map((sg) => {
        const g = state.groups[sg.step];
        const proposed = g >= state.approved;
        return Object.assign({}, sg, { colour: undefined, step: proposed ? -2 : sg.step });
      });
      view.overlay = { segments: segs, markers: plan.markers, failure: null, highlight: state.approved < state.queue.length ? -2 : -1, dim: [] };
    } else view.overlay = { segments: [], markers: [], failure: null, highlight: -1, dim: [] };
    view.setState({ q: cur.q, objects: cur.objects });
  }
  function frame() {
    if (state && state.running) draw();
    requestAnimationFrame(frame);
  }
  async function poll() {
    if (!busy) {
      try { apply(await getJson('/api/state')); } catch (e) { /* the server may be restarting */ }
    }
    setTimeout(poll, state && state.running ? 250 : 1500);
  }
  window.addEventListener('resize', () => view.draw());
  apply(await getJson('/api/state'));
  requestAnimationFrame(frame);
  setTimeout(poll, 1500);
  window.robotcView = { view, doc, get state() { return state; }, event, ready: true };
})().catch((e) => console.error('robotc serve page:', e));
