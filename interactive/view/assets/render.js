// robotc scene renderer: a small Canvas2D 3-D renderer (flat-shaded triangles sorted back
// to front, lines and markers on top), orbit/pan/zoom, ray picking, and forward
// kinematics over the chain the compiler embeds. No third-party code.
'use strict';

const RV = (() => {
  // ---- poses: {p: [x, y, z] (m), q: [w, x, y, z]} -------------------------------------
  const ID = { p: [0, 0, 0], q: [1, 0, 0, 0] };
  function qmul(a, b) {
    const [aw, ax, ay, az] = a, [bw, bx, by, bz] = b;
    return [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
      aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw];
  }
  function qrot(q, v) {
    const [w, x, y, z] = q;
    const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
    return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
  }
  function pmul(a, b) {
    const r = qrot(a.q, b.p);
    return { p: [a.p[0] + r[0], a.p[1] + r[1], a.p[2] + r[2]], q: qmul(a.q, b.q) };
  }
  function papply(a, v) {
    const r = qrot(a.q, v);
    return [a.p[0] + r[0], a.p[1] + r[1], a.p[2] + r[2]];
  }
  function axisAngle(ax, ang) {
    const n = Math.hypot(ax[0], ax[1], ax[2]) || 1, s = Math.sin(ang / 2);
    return [Math.cos(ang / 2), ax[0] / n * s, ax[1] / n * s, ax[2] / n * s];
  }
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scl = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => { const n = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / n, a[1] / n, a[2] / n]; };
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

  // ---- kinematics ----------------------------------------------------------------------
  // Poses of [base, body 1 .. body n, flange] in the cell, as RobotModel::body_poses.
  function fk(robot, q) {
    let t = robot.base;
    const out = [t];
    robot.joints.forEach((j, i) => {
      t = pmul(t, j.origin);
      const v = q[i] || 0;
      if (j.kind === 'prismatic') t = pmul(t, { p: scl(norm(j.axis), v), q: [1, 0, 0, 0] });
      else t = pmul(t, { p: [0, 0, 0], q: axisAngle(j.axis, v) });
      out.push(t);
    });
    out.push(pmul(t, robot.flange_offset));
    return out;
  }
  function tcpOf(robot, q) {
    const b = fk(robot, q);
    return pmul(b[b.length - 1], robot.tcp);
  }

  // ---- meshes (local triangles, cached per shape) -----------------------------------------
  const meshCache = new Map();
  // Large faces are split into patches of at most ~6 cm so that sorting triangles by depth
  // (the painter's algorithm) orders a bench top correctly against what stands on it.
  function boxTris(h) {
    const c = (sx, sy, sz) => [sx * h[0], sy * h[1], sz * h[2]];
    const v = [c(-1, -1, -1), c(1, -1, -1), c(1, 1, -1), c(-1, 1, -1), c(-1, -1, 1), c(1, -1, 1), c(1, 1, 1), c(-1, 1, 1)];
    const quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
    const out = [];
    const lerp = (a, b, t) => [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t];
    for (const [a, b, cc, d] of quads) {
      const A = v[a], B = v[b], C = v[cc], D = v[d];
      const n = Math.min(8, Math.max(1, Math.ceil(dist(A, B) / 0.06)));
      const m = Math.min(8, Math.max(1, Math.ceil(dist(A, D) / 0.06)));
      const at = (i, j) => lerp(lerp(A, B, i / n), lerp(D, C, i / n), j / m);
      for (let i = 0; i < n; i++) {
        for (let j = 0; j < m; j++) {
          const p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
          out.push([p00, p10, p11], [p00, p11, p01]);
        }
      }
    }
    return out;
  }
  function ring(r, z, n) {
    const out = [];
    for (let i = 0; i < n; i++) { const a = i * 2 * Math.PI / n; out.push([r * Math.cos(a), r * Math.sin(a), z]); }
    return out;
  }
  function cylTris(r, hl, n) {
    const a = ring(r, -hl, n), b = ring(r, hl, n), out = [];
    for (let i = 0; i < n; i++) {
      const j = (i + 1) % n;
      out.push([a[i], a[j], b[j]], [a[i], b[j], b[i]]);
      out.push([[0, 0, -hl], a[j], a[i]], [[0, 0, hl], b[i], b[j]]);
    }
    return out;
  }
  // A sphere (or capsule: hemispheres `hl` apart along z) from latitude rings.
  function roundTris(r, hl, n, m) {
    const rows = [];
    for (let k = 0; k <= m; k++) {
      const phi = -Math.PI / 2 + k * Math.PI / m;
      const z = r * Math.sin(phi) + (phi < 0 ? -hl : phi > 0 ? hl : 0);
      rows.push(ring(r * Math.cos(phi), z, n));
      if (Math.abs(phi) < 1e-9 && hl > 0) { rows.pop(); rows.push(ring(r, -hl, n)); rows.push(ring(r, hl, n)); }
    }
    const out = [];
    for (let k = 0; k + 1 < rows.length; k++) {
      const a = rows[k], b = rows[k + 1];
      for (let i = 0; i < n; i++) {
        const j = (i + 1) % n;
        out.push([a[i], a[j], b[j]], [a[i], b[j], b[i]]);
      }
    }
    return out;
  }
  function meshOf(s) {
    // A mesh's own triangles (its convex hull, or the exact mesh), over its vertices.
    if (s.shape === 'mesh') {
      const v = s.vertices || [];
      return (s.triangles || []).filter((t) => t.every((i) => i < v.length)).map((t) => t.map((i) => v[i]))
        .filter((t) => Math.hypot(...cross(sub(t[1], t[0]), sub(t[2], t[0]))) > 1e-14);
    }
    const key = JSON.stringify([s.shape, s.half, s.radius, s.half_length]);
    let m = meshCache.get(key);
    if (m) return m;
    if (s.shape === 'box') m = boxTris(s.half);
    else if (s.shape === 'cylinder') m = cylTris(s.radius, s.half_length, 18);
    else if (s.shape === 'capsule') m = roundTris(s.radius, s.half_length, 14, 8);
    else m = roundTris(s.radius, 0, 14, 8);
    // Drop degenerate triangles (zero-size caps).
    m = m.filter((t) => Math.hypot(...cross(sub(t[1], t[0]), sub(t[2], t[0]))) > 1e-14);
    meshCache.set(key, m);
    return m;
  }

  // ---- colours ---------------------------------------------------------------------------
  const NAMED = { brown: '#9a6b3f', red: '#d03a2f', green: '#3f9a4a', blue: '#3a6fd0', yellow: '#e2c431', orange: '#e98a2b',
    black: '#333333', white: '#f2f2f2', grey: '#9a9a9a', gray: '#9a9a9a', purple: '#8a4fc0', silver: '#c0c6cc' };
  const BY_CATEGORY = { bench: '#c9c3b8', machine: '#8fa3b3', part: '#d9a35f', tool: '#7d8b99', misc: '#b9c7a6' };
  const KIND = { joint: '#e0a800', linear: '#1f8fd6', guarded: '#c2188c' };
  function objectColour(o) {
    if (o.human) return '#e8b48f';
    if (o.color && NAMED[o.color.toLowerCase()]) return NAMED[o.color.toLowerCase()];
    return BY_CATEGORY[o.category] || '#b9c7a6';
  }
  function hexRgb(h) { return [parseInt(h.slice(1, 3), 16), parseInt(h.slice(3, 5), 16), parseInt(h.slice(5, 7), 16)]; }

  // ---- the view --------------------------------------------------------------------------
  class View {
    constructor(canvas, cell) {
      this.canvas = canvas;
      this.ctx = canvas.getContext('2d');
      this.cell = cell;
      this.cam = { target: [0.3, 0, 0.2], yaw: -0.9, pitch: 0.55, dist: 2.2 };
      this.overlay = { segments: [], markers: [], failure: null, highlight: -1, dim: [] };
      this.labels = true;
      this.tris = [];
      this.onpick = null;
      this.state = null;
      this.fit();
      this.bindInput();
    }

    // Frames the whole cell (and `extra` points: a failed target far away).
    fit(extra) {
      if (extra) this.extra = extra;
      const pts = [...(this.extra || [])];
      for (const o of this.cell.objects) pts.push(o.pose.p);
      if (this.cell.robot) pts.push(this.cell.robot.base.p, tcpOf(this.cell.robot, this.cell.robot.home).p);
      if (!pts.length) pts.push([0, 0, 0]);
      const lo = [0, 1, 2].map((i) => Math.min(...pts.map((p) => p[i])));
      const hi = [0, 1, 2].map((i) => Math.max(...pts.map((p) => p[i])));
      this.cam.target = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, Math.max(0.1, (lo[2] + hi[2]) / 2)];
      this.cam.dist = Math.max(1.2, 1.9 * Math.max(hi[0] - lo[0], hi[1] - lo[1], 0.6) + 0.6);
      this.cam.yaw = -0.9; this.cam.pitch = 0.55;
    }
    setView(name) {
      if (name === 'top') { this.cam.yaw = -Math.PI / 2; this.cam.pitch = 1.55; }
      else if (name === 'side') { this.cam.yaw = -Math.PI / 2; this.cam.pitch = 0.02; }
      else this.fit();
      this.draw();
    }

    basis() {
      const c = this.cam, cp = Math.cos(c.pitch);
      const eye = add(c.target, scl([cp * Math.cos(c.yaw), cp * Math.sin(c.yaw), Math.sin(c.pitch)], c.dist));
      const f = norm(sub(c.target, eye));
      let r = cross(f, [0, 0, 1]);
      if (Math.hypot(...r) < 1e-6) r = [1, 0, 0];
      r = norm(r);
      const u = cross(r, f);
      const w = this.canvas.width, h = this.canvas.height;
      return { eye, f, r, u, cx: w / 2, cy: h / 2, focal: 0.9 * Math.min(w, h) };
    }
    toCam(B, v) { const d = sub(v, B.eye); return [dot(d, B.r), dot(d, B.u), dot(d, B.f)]; }
    proj(B, c) { return [B.cx + c[0] / c[2] * B.focal, B.cy - c[1] / c[2] * B.focal]; }

    bindInput() {
      const cv = this.canvas;
      let drag = null;
      cv.addEventListener('mousedown', (e) => { drag = { x: e.clientX, y: e.clientY, moved: 0, pan: e.shiftKey || e.button === 2 }; });
      window.addEventListener('mouseup', (e) => {
        if (drag && drag.moved < 4 && e.target === cv) this.click(e);
        drag = null;
      });
      window.addEventListener('mousemove', (e) => {
        if (!drag) return;
        const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
        drag.moved += Math.abs(dx) + Math.abs(dy);
        drag.x = e.clientX; drag.y = e.clientY;
        if (drag.moved < 4) return;
        if (drag.pan) {
          const B = this.basis(), k = this.cam.dist / B.focal;
          this.cam.target = add(this.cam.target, add(scl(B.r, -dx * k), scl(B.u, dy * k)));
        } else {
          this.cam.yaw -= dx * 0.008;
          this.cam.pitch = Math.max(-0.1, Math.min(1.56, this.cam.pitch + dy * 0.008));
        }
        this.draw();
      });
      cv.addEventListener('contextmenu', (e) => e.preventDefault());
      cv.addEventListener('wheel', (e) => {
        e.preventDefault();
        this.cam.dist = Math.max(0.2, Math.min(20, this.cam.dist * Math.exp(e.deltaY * 0.001)));
        this.draw();
      }, { passive: false });
    }

    // The pick under a canvas pixel: {kind: 'object'|'slot'|'robot'|'floor', name, point (m)}.
    pickAt(px, py) {
      const B = this.basis();
      const d = norm(add(B.f, add(scl(B.r, (px - B.cx) / B.focal), scl(B.u, (B.cy - py) / B.focal))));
      let best = null;
      for (const t of this.tris) {
        if (!t.id) continue;
        const e1 = sub(t.w[1], t.w[0]), e2 = sub(t.w[2], t.w[0]);
        const p = cross(d, e2), det = dot(e1, p);
        if (Math.abs(det) < 1e-12) continue;
        const inv = 1 / det, s = sub(B.eye, t.w[0]);
        const u = dot(s, p) * inv;
        if (u < 0 || u > 1) continue;
        const q = cross(s, e1), v = dot(d, q) * inv;
        if (v < 0 || u + v > 1) continue;
        const tt = dot(e2, q) * inv;
        if (tt > 1e-4 && (!best || tt < best.t)) best = { t: tt, id: t.id };
      }
      if (best) {
        const point = add(B.eye, scl(d, best.t));
        const [kind, ...rest] = best.id.split(':');
        return { kind, name: rest.join(':'), point };
      }
      if (Math.abs(d[2]) > 1e-9) {
        const tt = -B.eye[2] / d[2];
        if (tt > 0) return { kind: 'floor', name: '', point: add(B.eye, scl(d, tt)) };
      }
      return null;
    }
    click(e) {
      const rect = this.canvas.getBoundingClientRect();
      const px = (e.clientX - rect.left) * this.canvas.width / rect.width;
      const py = (e.clientY - rect.top) * this.canvas.height / rect.height;
      const hit = this.pickAt(px, py);
      if (hit && this.onpick) this.onpick(hit);
    }
    // Canvas pixel of a cell point (for tests and labels); null behind the camera.
    screenOf(p) {
      const B = this.basis(), c = this.toCam(B, p);
      if (c[2] < 0.05) return null;
      return this.proj(B, c);
    }

    // state: {q: joints, objects: [pose per object]}.
    setState(state) { this.state = state; this.draw(); }

    draw() {
      const cv = this.canvas, ctx = this.ctx;
      const wantW = Math.max(200, Math.floor(cv.clientWidth || 800)), wantH = Math.max(200, Math.floor(cv.clientHeight || 600));
      if (cv.width !== wantW || cv.height !== wantH) { cv.width = wantW; cv.height = wantH; }
      const B = this.basis();
      ctx.fillStyle = '#eef1f5';
      ctx.fillRect(0, 0, cv.width, cv.height);
      // Floor grid (z = 0), every 100 mm.
      ctx.strokeStyle = '#d5dae1'; ctx.lineWidth = 1;
      const g0 = this.cam.target;
      for (let i = -15; i <= 15; i++) {
        this.line3(B, [Math.round(g0[0] * 10) / 10 + i * 0.1, g0[1] - 1.5, 0], [Math.round(g0[0] * 10) / 10 + i * 0.1, g0[1] + 1.5, 0]);
        this.line3(B, [g0[0] - 1.5, Math.round(g0[1] * 10) / 10 + i * 0.1, 0], [g0[0] + 1.5, Math.round(g0[1] * 10) / 10 + i * 0.1, 0]);
      }
      const st = this.state || {};
      const tris = [];
      const push = (shape, at, colour, id, alpha) => {
        const rgb = hexRgb(colour);
        const pose = pmul(at, shape.pose);
        for (const t of meshOf(shape)) {
          tris.push({ w: [papply(pose, t[0]), papply(pose, t[1]), papply(pose, t[2])], rgb, id, alpha: alpha || 1 });
        }
      };
      const objs = this.cell.objects;
      // A part that has not arrived (null) is not drawn.
      const poses = st.objects || objs.map((o) => (o.absent ? null : o.pose));
      objs.forEach((o, i) => {
        const at = poses[i] === undefined ? o.pose : poses[i];
        if (!at) return;
        const id = 'object:' + o.name;
        const dim = this.overlay.dim.includes(i);
        if (o.shape) push(o.shape, at, objectColour(o), id, dim ? 0.35 : 1);
        else push({ shape: 'sphere', radius: 0.03, pose: ID }, at, objectColour(o), id);
      });
      for (const s of this.cell.slots) {
        if (!s.drawn) continue;
        const owner = poses[s.owner] || (objs[s.owner] || {}).pose || ID;
        push({ shape: 'box', half: [0.012, 0.012, 0.0006], pose: ID }, pmul(pmul(owner, s.local), { p: [0, 0, 0.0008], q: [1, 0, 0, 0] }), '#7fb2e5', 'slot:' + s.id);
      }
      const robot = this.cell.robot;
      let flange = null;
      if (robot) {
        const q = st.q || robot.home;
        const bp = fk(robot, q);
        robot.bodies.forEach((b, i) => { for (const s of b.shapes) push(s, bp[i], i % 2 ? '#f0a33a' : '#e38f1c', 'robot:' + b.name); });
        flange = bp[bp.length - 1];
        for (const s of robot.tool) push(s, flange, '#5d6b78', 'robot:tool');
      }
      // Project, cull, shade, sort.
      const light = norm([0.4, 0.3, 1.0]);
      const out = [];
      for (const t of tris) {
        const c = t.w.map((v) => this.toCam(B, v));
        if (c[0][2] < 0.05 || c[1][2] < 0.05 || c[2][2] < 0.05) continue;
        const n = norm(cross(sub(t.w[1], t.w[0]), sub(t.w[2], t.w[0])));
        const toEye = sub(B.eye, t.w[0]);
        if (dot(n, toEye) <= 0) continue;
        const k = 0.45 + 0.55 * Math.max(0, dot(n, light));
        const s = c.map((v) => this.proj(B, v));
        out.push({ s, z: (c[0][2] + c[1][2] + c[2][2]) / 3, k, t });
      }
      out.sort((a, b) => b.z - a.z);
      for (const o of out) {
        const [r, g, b] = o.t.rgb;
        ctx.fillStyle = `rgba(${Math.round(r * o.k)},${Math.round(g * o.k)},${Math.round(b * o.k)},${o.t.alpha})`;
        ctx.beginPath();
        ctx.moveTo(o.s[0][0], o.s[0][1]); ctx.lineTo(o.s[1][0], o.s[1][1]); ctx.lineTo(o.s[2][0], o.s[2][1]);
        ctx.closePath();
        ctx.fill();
        ctx.strokeStyle = ctx.fillStyle; ctx.lineWidth = 0.6; ctx.stroke();
      }
      this.tris = tris;
      this.drawn = out.length;
      // Goal regions: dashed green boxes.
      ctx.setLineDash([5, 4]); ctx.strokeStyle = '#2e9d57'; ctx.lineWidth = 1.5;
      for (const r of this.cell.regions) {
        const h = [Math.max(r.extent[0] / 2, 0.002), Math.max(r.extent[1] / 2, 0.002), Math.max(r.extent[2] / 2, 0.001)];
        const c = (x, y, z) => papply(r.pose, [x * h[0], y * h[1], z * h[2]]);
        const e = [[[-1, -1], [1, -1]], [[1, -1], [1, 1]], [[1, 1], [-1, 1]], [[-1, 1], [-1, -1]]];
        for (const z of [-1, 1]) for (const [a, b] of e) this.line3(B, c(a[0], a[1], z), c(b[0], b[1], z));
        const mid = this.screenOf(r.pose.p);
        if (mid && this.labels) { ctx.fillStyle = '#2e9d57'; ctx.font = '11px sans-serif'; ctx.fillText('region ' + r.name, mid[0] + 4, mid[1] - 4); }
      }
      ctx.setLineDash([]);
      // The other paths of a task with branches: dashed and grey, under the shown one.
      ctx.setLineDash([4, 3]); ctx.strokeStyle = '#8a8f99'; ctx.lineWidth = 1.5; ctx.globalAlpha = 0.6;
      this.strokeAll(B, this.overlay.others || []);
      ctx.setLineDash([]); ctx.globalAlpha = 1;
      // Planned TCP paths: one stroke per colour and emphasis (a stroke per motion is
      // seconds for a program of thousands), the highlighted step's last, on top.
      const hl = this.overlay.highlight;
      const groups = new Map();
      for (const seg of this.overlay.segments) {
        const colour = seg.colour || KIND[seg.kind] || '#666';
        const on = seg.step === hl;
        const key = `${on ? 1 : 0}${hl < 0 || on ? 1 : 0.35}|${colour}`;
        if (!groups.has(key)) groups.set(key, { colour, alpha: hl < 0 || on ? 1 : 0.35, width: on ? 3 : 2, segs: [] });
        groups.get(key).segs.push(seg);
      }
      for (const key of [...groups.keys()].sort()) {
        const g = groups.get(key);
        ctx.strokeStyle = g.colour; ctx.globalAlpha = g.alpha; ctx.lineWidth = g.width;
        this.strokeAll(B, g.segs);
      }
      ctx.globalAlpha = 1;
      // The gripper markers: one fill per colour (a fill per marker is most of a long
      // program's drawing time).
      for (const [kind, colour] of [['open', '#2b9d3a'], ['close', '#d62b2b']]) {
        ctx.fillStyle = colour;
        ctx.beginPath();
        for (const m of this.overlay.markers) {
          if ((m.kind === 'close') !== (kind === 'close')) continue;
          const s = this.screenOf(m.at);
          if (s) ctx.rect(s[0] - 4, s[1] - 4, 8, 8);
        }
        ctx.fill();
      }
      const f = this.overlay.failure;
      if (f && f.at) {
        const s = this.screenOf(f.at);
        if (s) {
          ctx.strokeStyle = '#e00000'; ctx.lineWidth = 2.5;
          ctx.beginPath(); ctx.arc(s[0], s[1], 11, 0, 2 * Math.PI); ctx.stroke();
          ctx.beginPath(); ctx.moveTo(s[0] - 7, s[1] - 7); ctx.lineTo(s[0] + 7, s[1] + 7); ctx.moveTo(s[0] - 7, s[1] + 7); ctx.lineTo(s[0] + 7, s[1] - 7); ctx.stroke();
          ctx.font = 'bold 12px sans-serif';
          const text = `${f.code ? f.code + ': ' : ''}${f.message}`;
          const lines = wrap(text, 60);
          const w = Math.max(...lines.map((l) => ctx.measureText(l).width)) + 10;
          const x = Math.min(s[0] + 16, cv.width - w - 4), y = Math.max(4, s[1] - 10);
          ctx.fillStyle = 'rgba(255,240,240,0.93)'; ctx.fillRect(x, y, w, 16 * lines.length + 6);
          ctx.strokeStyle = '#e00000'; ctx.lineWidth = 1; ctx.strokeRect(x, y, w, 16 * lines.length + 6);
          ctx.fillStyle = '#a00000';
          lines.forEach((l, i) => ctx.fillText(l, x + 5, y + 15 + 16 * i));
        }
      }
      // Each arm of a branch labelled with the reading that takes it (the shown path's
      // bold), once per place and text.
      this.branchLabelsDrawn = 0;
      if (this.labels) {
        const seen = new Set();
        for (const l of (this.overlay.branchLabels || []).slice().sort((a, b) => b.selected - a.selected)) {
          const s = this.screenOf(l.at);
          const key = l.text + '@' + (s ? Math.round(s[0]) + ',' + Math.round(s[1]) : '');
          if (!s || seen.has(key)) continue;
          seen.add(key);
          ctx.font = (l.selected ? 'bold ' : '') + '11px sans-serif';
          ctx.fillStyle = l.selected ? '#5b2a86' : '#8a7a9a';
          ctx.fillText(l.text, s[0] + 6, s[1] + 12);
          this.branchLabelsDrawn++;
        }
      }
      // TCP and labels.
      if (robot && flange) {
        const tcp = pmul(flange, robot.tcp);
        const s = this.screenOf(tcp.p);
        if (s) { ctx.strokeStyle = '#222'; ctx.lineWidth = 1; ctx.beginPath(); ctx.arc(s[0], s[1], 3, 0, 2 * Math.PI); ctx.stroke(); }
      }
      if (this.labels) {
        ctx.font = '10px sans-serif'; ctx.fillStyle = '#333';
        objs.forEach((o, i) => {
          const at = poses[i] === undefined ? o.pose : poses[i];
          if (!at) return;
          const top = papply(at, [0, 0, o.shape ? 2 * ((o.shape.half && o.shape.half[2]) || o.shape.half_length || 0.02) : 0.04]);
          const s = this.screenOf(top);
          if (s) ctx.fillText(o.name, s[0] + 3, s[1] - 3);
        });
      }
    }
    // Strokes the segments' paths in the current style, a few hundred points to a stroke
    // (one stroke per line is slow, and so is one path of a whole long program).
    strokeAll(B, segs) {
      const ctx = this.ctx;
      let n = 0;
      ctx.beginPath();
      for (const seg of segs) {
        this.path3(B, seg.points);
        n += seg.points.length / 3;
        if (n >= 512) { ctx.stroke(); ctx.beginPath(); n = 0; }
      }
      ctx.stroke();
    }
    // Adds a 3-D polyline to the current path (clipped at the near plane), unstroked.
    // `pts` is flat: [x, y, z, x, y, z, …]. Plain numbers, no arrays per point: a long
    // program's paths have hundreds of thousands of them.
    path3(B, pts) {
      const ctx = this.ctx, near = 0.05;
      const [ex, ey, ez] = B.eye, [rx, ry, rz] = B.r, [ux, uy, uz] = B.u, [fx, fy, fz] = B.f;
      let open = false, ax = 0, ay = 0, az = 0;
      for (let i = 0; i + 2 < pts.length; i += 3) {
        const dx = pts[i] - ex, dy = pts[i + 1] - ey, dz = pts[i + 2] - ez;
        let bx = dx * rx + dy * ry + dz * rz, by = dx * ux + dy * uy + dz * uz, bz = dx * fx + dy * fy + dz * fz;
        if (i > 0 && !(az < near && bz < near)) {
          let sx = ax, sy = ay, sz = az, startCut = false, endCut = false;
          const cx = bx, cy = by, cz = bz;
          if (sz < near || cz < near) {
            const t = (near - sz) / (cz - sz);
            const mx = sx + (cx - sx) * t, my = sy + (cy - sy) * t;
            if (sz < near) { sx = mx; sy = my; sz = near; startCut = true; } else { bx = mx; by = my; bz = near; endCut = true; }
          }
          if (!open || startCut) ctx.moveTo(B.cx + sx / sz * B.focal, B.cy - sy / sz * B.focal);
          ctx.lineTo(B.cx + bx / bz * B.focal, B.cy - by / bz * B.focal);
          open = !endCut;
          if (endCut) { bx = cx; by = cy; bz = cz; }
        } else open = false;
        ax = bx; ay = by; az = bz;
      }
    }
    line3(B, a, b) {
      this.ctx.beginPath();
      this.path3(B, [a[0], a[1], a[2], b[0], b[1], b[2]]);
      this.ctx.stroke();
    }
  }
  function wrap(text, n) {
    const out = [];
    let line = '';
    for (const w of text.split(/\s+/)) {
      if (line && line.length + w.length + 1 > n) { out.push(line); line = w; } else line = line ? line + ' ' + w : w;
    }
    if (line) out.push(line);
    return out.slice(0, 6);
  }

  // ---- plans -----------------------------------------------------------------------------
  // The state of a plan at time t: joints interpolated between frames, objects from their
  // tracks (held ones follow the TCP).
  // A plan's frames and paths come as integer differences (docs/view.md, "The scene
  // document"); decoded once, in place, into columns of seconds, radians and metres:
  // `frames.t` and `frames.step` one value a frame, `frames.q` the joints of every frame
  // one after the other, a segment's `points` flat [x, y, z, x, y, z, …].
  function decodePlan(plan) {
    if (!plan || plan.decoded) return plan;
    const fr = plan.frames || { t_ms: [], q_urad: [], step: [] };
    const count = fr.t_ms.length, n = count ? fr.q_urad.length / count : 0;
    const t = new Float64Array(count), q = new Float64Array(fr.q_urad.length);
    let ms = 0;
    for (let i = 0; i < count; i++) { ms += fr.t_ms[i]; t[i] = ms / 1000; }
    // Sums of integers are exact in doubles; divided once at the end.
    for (let i = 0; i < q.length; i++) q[i] = (i < n ? 0 : q[i - n]) + fr.q_urad[i];
    for (let i = 0; i < q.length; i++) q[i] /= 1e6;
    const step = new Array(count);
    for (let i = 0, k = 0; i < count; i++) { k += fr.step[i]; step[i] = k; }
    plan.frames = { t, q, step };
    for (const s of plan.segments || []) {
      const d = s.points_um || [];
      const p = new Float64Array(d.length);
      for (let i = 0; i < d.length; i++) p[i] = (i < 3 ? 0 : p[i - 3]) + d[i];
      for (let i = 0; i < d.length; i++) p[i] /= 1e6;
      s.points = p;
      delete s.points_um;
    }
    plan.decoded = true;
    return plan;
  }
  function frameAt(plan, t) {
    const fr = plan.frames.t;
    if (!fr.length) return 0;
    if (t <= fr[0]) return 0;
    if (t >= fr[fr.length - 1]) return fr.length - 1;
    let lo = 0, hi = fr.length - 1;
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (fr[mid] <= t) lo = mid; else hi = mid; }
    const span = fr[hi] - fr[lo];
    return lo + (span > 0 ? (t - fr[lo]) / span : 0);
  }
  function stateAt(cell, plan, f) {
    const fr = plan.frames, count = fr.t.length;
    const k = Math.max(0, Math.min(count - 1, Math.floor(f)));
    const k2 = Math.min(count - 1, k + 1);
    const n = count ? fr.q.length / count : 0;
    const u = f - k;
    const q = [];
    for (let i = 0; i < n; i++) { const v = fr.q[k * n + i]; q.push(v + (fr.q[k2 * n + i] - v) * u); }
    if (!n && cell.robot) q.push(...cell.robot.home);
    const tcp = cell.robot ? tcpOf(cell.robot, q) : ID;
    const objects = cell.objects.map((o, i) => {
      const tr = plan.tracks[i] || [];
      let e = null;
      for (const x of tr) { if (x.frame <= k) e = x; else break; }
      if (!e) return o.absent ? null : o.pose;
      if (e.absent) return null;
      return e.held ? pmul(tcp, e.held) : e.pose;
    });
    return { q, objects, step: fr.step[k] };
  }
  // Checks the page's forward kinematics against the compiler's verified TCP at the end
  // of every motion; a mismatch is a console error (the browser tests fail on it).
  function checkPlan(cell, plan) {
    if (!cell.robot) return 0;
    let worst = 0;
    // At most about 2 000 motion ends, evenly spread, and the last: the same check of the
    // same code for a program of any length (every end costs a forward kinematics).
    const all = plan.segments, every = Math.max(1, Math.floor(all.length / 2000));
    const some = all.filter((_, i) => i % every === 0 || i === all.length - 1);
    for (const s of some) {
      const n = plan.frames.q.length / Math.max(1, plan.frames.t.length);
      const q = Array.from(plan.frames.q.subarray(s.end_frame * n, (s.end_frame + 1) * n));
      const d = dist(tcpOf(cell.robot, q).p, s.end_tcp);
      worst = Math.max(worst, d);
      if (d > 0.0015) {
        console.error(`robotc view: forward kinematics disagrees with the verified TCP by ${(d * 1000).toFixed(2)} mm at step ${s.step + 1} (${s.motion})`);
        return d;
      }
    }
    return worst;
  }

  // The pages' DOM helpers. `el('div', { class: 'x', onclick: f }, child, …)`.
  function el(tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'class') e.className = v; else if (k.startsWith('on')) e.addEventListener(k.slice(2), v); else e.setAttribute(k, v);
    }
    for (const k of kids) e.append(k);
    return e;
  }
  // The fit / top / side buttons of a view.
  function viewButtons(view) {
    return el('div', { class: 'controls' },
      el('button', { onclick: () => view.setView('fit') }, 'fit'),
      el('button', { onclick: () => view.setView('top') }, 'top'),
      el('button', { onclick: () => view.setView('side') }, 'side'));
  }
  // The colours of the path kinds and gripper events; `long` spells them out.
  function legend(long) {
    const w = long
      ? ['joint move ', 'linear move ', 'guarded move ', 'gripper closes ', 'gripper opens']
      : ['joint ', 'linear ', 'guarded ', 'closes ', 'opens'];
    return el('div', { class: 'legend' },
      el('span', { class: 'sw', style: 'background:' + KIND.joint }), w[0],
      el('span', { class: 'sw', style: 'background:' + KIND.linear }), w[1],
      el('span', { class: 'sw', style: 'background:' + KIND.guarded }), w[2],
      el('span', { class: 'sq', style: 'background:#d62b2b' }), w[3],
      el('span', { class: 'sq', style: 'background:#2b9d3a' }), w[4]);
  }
  return { View, fk, tcpOf, pmul, papply, decodePlan, frameAt, stateAt, checkPlan, KIND, ID, el, viewButtons, legend };
})();
