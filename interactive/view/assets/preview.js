// robotc preview: the verified plan of a task over the cell, with a timeline.
'use strict';

(() => {
  const doc = JSON.parse(document.getElementById('robotc-scene').textContent);
  doc.plans.forEach(RV.decodePlan);
  const canvas = document.getElementById('view');
  const panel = document.getElementById('panel');
  const view = new RV.View(canvas, doc.cell);
  const el = RV.el;
  let plan = null, t = 0, playing = false, last = 0, speed = 1, current = null;

  panel.append(el('h1', {}, doc.title));
  const info = el('div', { class: 'info' });
  panel.append(info);
  const controls = el('div', { class: 'controls' });
  const taskSel = el('select', { id: 'task' });
  // A task with branches on the cell's inputs has one plan per path: the selector names it.
  doc.plans.forEach((p, i) => taskSel.append(el('option', { value: String(i) }, 'task ' + p.name + (p.path ? ' · ' + p.path : ''))));
  taskSel.addEventListener('change', () => choose(Number(taskSel.value)));
  const play = el('button', { id: 'play', onclick: () => { playing = !playing; if (playing && plan && t >= plan.duration) t = 0; play.textContent = playing ? 'pause' : 'play'; last = performance.now(); if (playing) requestAnimationFrame(tick); } }, 'play');
  const slider = el('input', { id: 'time', type: 'range', min: '0', max: '1000', value: '0' });
  slider.addEventListener('input', () => { if (plan) { t = plan.duration * Number(slider.value) / 1000; show(); } });
  const clock = el('span', { id: 'clock', class: 'clock' }, '0.0 s');
  const speedSel = el('select', { id: 'speed' });
  for (const s of [1, 2, 4, 8]) speedSel.append(el('option', { value: String(s) }, s + '×'));
  speedSel.addEventListener('change', () => { speed = Number(speedSel.value); });
  if (doc.plans.length > 1) controls.append(taskSel);
  controls.append(play, slider, clock, speedSel);
  const views = RV.viewButtons(view);
  const labels = el('input', { type: 'checkbox', id: 'labels' });
  labels.checked = true;
  labels.addEventListener('change', () => { view.labels = labels.checked; view.draw(); });
  views.append(el('label', {}, labels, ' labels'));
  panel.append(controls, views);
  panel.append(RV.legend(true));
  const pathBox = el('div', { id: 'path', class: 'path' });
  panel.append(pathBox);
  const failureBox = el('div', { id: 'failure', class: 'failure' });
  const stepList = el('ol', { id: 'steps', class: 'steps' });
  const diagList = el('ul', { id: 'diagnostics', class: 'diags' });
  panel.append(failureBox, el('h2', {}, 'Steps'), stepList, el('h2', {}, 'Diagnostics'), diagList);
  if (!doc.diagnostics.length) diagList.append(el('li', { class: 'none' }, 'none'));
  for (const d of doc.diagnostics) {
    const li = el('li', { class: d.severity }, `${d.severity}[${d.code}]: ${d.message}`);
    if (d.at) li.append(el('div', { class: 'at' }, d.at));
    for (const n of d.notes) li.append(el('div', { class: 'note' }, 'note: ' + n));
    if (d.help) li.append(el('div', { class: 'note' }, 'help: ' + d.help));
    diagList.append(li);
  }

  function choose(i) {
    plan = doc.plans[i] || null;
    t = 0;
    stepList.textContent = '';
    current = null;
    failureBox.textContent = '';
    failureBox.style.display = 'none';
    pathBox.textContent = '';
    pathBox.style.display = 'none';
    if (!plan) {
      info.textContent = doc.cell.robot ? 'No task to preview.' : 'The cell has no robot.';
      view.overlay = { segments: [], markers: [], failure: null, highlight: -1, dim: [] };
      view.setState(null);
      return;
    }
    RV.checkPlan(doc.cell, plan);
    info.textContent = `${plan.steps.length} step${plan.steps.length === 1 ? '' : 's'}, ${plan.duration.toFixed(1)} s planned` +
      (plan.verified ? '' : ' — not verified geometrically: the program has errors (see below)');
    if (plan.path) {
      pathBox.style.display = 'block';
      const n = doc.plans.filter((p) => p.name === plan.name).length;
      pathBox.append(el('b', {}, 'path: '), plan.path,
        el('div', { class: 'note' }, `one of ${plan.more_paths ? 'more than ' : ''}${n} paths of task ${plan.name}: the others are drawn dashed, each arm labelled with the reading that takes it`));
    }
    plan.steps.forEach((s, k) => {
      const li = el('li', { class: s.failed ? 'failed' : '' }, s.text);
      if (s.when) li.append(el('span', { class: 'when' }, ' [' + s.when + ']'));
      li.append(el('span', { class: 'at' }, ' ' + s.at));
      li.addEventListener('click', () => { t = plan.frames.t[s.frame_start]; show(); });
      stepList.append(li);
    });
    const f = plan.failure;
    if (f) {
      failureBox.style.display = 'block';
      failureBox.append(el('b', {}, `step ${f.step + 1} failed verification — ${f.code}`), el('div', {}, f.message));
      for (const n of f.notes) failureBox.append(el('div', { class: 'note' }, 'note: ' + n));
      if (f.help) failureBox.append(el('div', { class: 'note' }, 'help: ' + f.help));
    }
    const siblings = doc.plans.filter((p) => p !== plan && p.path && p.name === plan.name);
    view.overlay = {
      segments: plan.segments, markers: plan.markers, failure: f, highlight: -1, dim: [],
      others: siblings.flatMap((p) => p.segments),
      branchLabels: [plan, ...siblings].flatMap((p) => armLabels(p, p === plan)),
    };
    view.fit(f && f.at ? [f.at] : []);
    show();
  }
  // Each arm of a path (the steps under one reading, in a row) labelled with its reading
  // where its last motion ends: two arms that begin alike (the same pick) end apart.
  function armLabels(p, selected) {
    const out = [];
    let k = 0;
    while (k < p.steps.length) {
      const when = p.steps[k].when;
      let j = k;
      while (j < p.steps.length && p.steps[j].when === when) j++;
      const segs = when ? p.segments.filter((g) => g.step >= k && g.step < j) : [];
      if (segs.length) {
        const pts = segs[segs.length - 1].points;
        out.push({ at: pts.slice(-3), text: when, selected });
      }
      k = j;
    }
    return out;
  }
  function show() {
    if (!plan) return;
    const f = RV.frameAt(plan, t);
    const st = RV.stateAt(doc.cell, plan, f);
    view.overlay.highlight = plan.frames.t.length > 1 ? st.step : -1;
    view.setState(st);
    slider.value = String(plan.duration > 0 ? Math.round(1000 * t / plan.duration) : 0);
    clock.textContent = `${t.toFixed(1)} / ${plan.duration.toFixed(1)} s`;
    // Only the step marked before and the one now (a pass over every step per animation
    // frame is slow for a long program).
    const now = plan.frames.t.length > 1 ? stepList.children[st.step] : null;
    if (current !== now) {
      if (current) current.classList.remove('current');
      if (now) now.classList.add('current');
      current = now;
    }
  }
  function tick(now) {
    if (!playing || !plan) return;
    t += (now - last) / 1000 * speed;
    last = now;
    if (t >= plan.duration) { t = plan.duration; playing = false; play.textContent = 'play'; }
    show();
    if (playing) requestAnimationFrame(tick);
  }
  window.addEventListener('resize', () => view.draw());
  choose(Math.min(doc.selected, Math.max(0, doc.plans.length - 1)));
  taskSel.value = String(doc.selected);
  window.robotcView = { view, doc, get plan() { return plan; }, seek: (s) => { t = s; show(); }, ready: true };
})();
