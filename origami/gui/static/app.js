// origami design GUI: draws the server's design state and sends edits.
// All design logic lives in Python (origami.gui.state); this page only draws, picks what
// the user points at and posts {op: ...} edits.  Page state is exposed as window.__app.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
// guiview (issue 14 items 10, 11): colour maps + legend, plots, hover ids, uploads + SVG units
import { installViewFields } from './view_fields.js';
import { installPlots } from './plots.js';
import { installHoverIds } from './hover_ids.js';
import { installUploads } from './uploads.js';
import { mergeState } from './state_delta.js'; // guiperf: edit replies carry deltas
// guifold (issue 14 items 8, 9, 12): fold slider on the rigid path, signals and run
// settings with the real-time factor, camera reset and refit; each module gets hooks in
// main() and is told of every state (onState) and WebSocket message (onMessage)
import { initFoldSlider } from './fold_slider.js';
import { initRunSettings } from './run_settings.js';
import { initCamera } from './camera.js';
const guifold = [];

const KIND_COLORS = { B: '#000000', M: '#d62728', V: '#1f4fd6', F: '#b8a000', C: '#2ca02c',
  U: '#c020c0', J: '#bbbbbb' };
const COLOR_MOVING = '#8e44ad';   // vertices with slide joints (paper: purple circles)
const COLOR_ACTUATOR = '#f1c40f'; // actuated vertices (paper: yellow)
const COLOR_PINNED = '#000000';
const COLOR_SELECT = '#ff7f0e';
const PICK_VERTEX_PX = 9;
const PICK_EDGE_PX = 6;

const $ = (id) => document.getElementById(id);

const app = {
  state: null,          // last state from the server (GET /api/state or an edit reply)
  dof: null,            // last DOF readout
  tool: 'select',
  selection: { vertices: [], edge: null, edges: [], face: null },  // edge: the last of edges
  chainStart: null,     // edge tool: vertex id or [x, y] of the pending segment start
  view: { scale: 200, ox: 80, oy: 400 },
  sim: { hello: null, status: null, frame: null, framesReceived: 0, source: 'design',
    modes: {}, ctrl: {}, dragging: null, touched: {}, versions: {} },
  messages: [],
  lastError: null,
  ready: false,
  renders: 0,
  pending: 0,
};
window.__app = app;
// guiview: what the view/file modules use (events 'origami:sheet|frame|hello|simdrop|opened')
app.emit = (name, detail) => window.dispatchEvent(new CustomEvent(`origami:${name}`, { detail }));
app.showMessage = (...a) => showMessage(...a);
app.redraw2d = () => draw2d();
app.loadFileList = () => loadFileList();

// ------------------------------------------------------------------ messages
function showMessage(text, kind = 'notice') {
  const el = $('message');
  el.textContent = text || '';
  el.className = text ? kind : '';
  app.messages.push({ text, kind });
  if (app.messages.length > 50) app.messages.shift();
  if (kind === 'error') app.lastError = text;
}

// ------------------------------------------------------------------ server calls
async function api(path, body) {
  app.pending += 1;
  try {
    const opts = body === undefined ? {} : {
      method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(body),
    };
    const r = await fetch(path, opts);
    const ctype = r.headers.get('content-type') || '';
    const data = ctype.includes('json') ? await r.json() : await r.text();
    if (!r.ok) {
      const msg = (data && data.error) || `${r.status} ${r.statusText}`;
      showMessage(msg, 'error');
      const err = new Error(msg);
      err.status = r.status;
      throw err;
    }
    return data;
  } finally {
    app.pending -= 1;
  }
}

async function edit(request) {
  try {
    // guiperf: ask for the changes since the revision this page has, not the whole state
    const since = app.state ? `?since=${app.state.revision}` : '';
    const reply = await api('/api/edit' + since, request);
    const notices = (reply.result && reply.result.notices) || [];
    showMessage(notices.join(' '), notices.length ? 'notice' : '');
    if (reply.delta) {
      const merged = mergeState(app.state, reply.delta);
      if (merged) setState(merged); else await refresh(); // another reply came in between
    } else {
      setState(reply.state);
    }
    return reply.result;
  } catch (e) {
    return null;
  }
}

async function refresh() {
  setState(await api('/api/state'));
}
app.refresh = refresh;

// ------------------------------------------------------------------ state
function byId(list) {
  const m = new Map();
  for (const x of list) m.set(x.id, x);
  return m;
}

function setState(s) {
  const prev = app.state;
  app.state = s;
  app.index = {
    vertices: byId(s.vertices), edges: byId(s.edges), faces: byId(s.faces),
    joints: byId(s.joints), actuators: byId(s.actuators),
  };
  const sel = app.selection;
  sel.vertices = sel.vertices.filter((v) => app.index.vertices.has(v));
  sel.edges = sel.edges.filter((e) => app.index.edges.has(e));
  if (sel.edge !== null && !app.index.edges.has(sel.edge)) sel.edge = null;
  if (sel.edge === null && sel.edges.length) sel.edge = sel.edges[sel.edges.length - 1];
  if (sel.face !== null && !app.index.faces.has(sel.face)) sel.face = null;
  $('btn-undo').disabled = !s.can_undo;
  $('btn-redo').disabled = !s.can_redo;
  $('snap').checked = s.settings.snap;
  if (document.activeElement !== $('grid')) $('grid').value = s.settings.grid;
  $('ground').checked = s.ground.enabled;
  if (document.activeElement !== $('ground-z')) $('ground-z').value = s.ground.height;
  $('others').value = s.settings.others;
  if (s.sim && (!app.sim.status || typeof app.sim.status === 'string' || app.sim.status.state !== s.sim.state)) setSimStatus(s.sim);
  draw2d();
  updateInspector();
  updateScenePanel();
  updateWarnings();
  // guiperf: an edit that left the preview, ground and objects alone keeps the 3D sheet
  const same3d = prev && s.derived === prev.derived && s.ground === prev.ground &&
    s.objects === prev.objects;
  if (app.sim.source === 'design') { if (same3d) updateSelection3d(); else show3dDesign(); }
  scheduleDof();
  for (const m of guifold) if (m.onState) m.onState(s);  // guifold
}

// ------------------------------------------------------------------ 2D view
const canvas = $('canvas2d');
const ctx = canvas.getContext('2d');

function worldToScreen(x, y) {
  return [app.view.ox + x * app.view.scale, app.view.oy - y * app.view.scale];
}
function screenToWorld(px, py) {
  return [(px - app.view.ox) / app.view.scale, (app.view.oy - py) / app.view.scale];
}
// page coordinates of a world point (for tests driving the mouse)
app.worldToPage = (x, y) => {
  const r = canvas.getBoundingClientRect();
  const [sx, sy] = worldToScreen(x, y);
  return [r.left + sx, r.top + sy];
};
app.worldToScreen = worldToScreen;
app.screenToWorld = screenToWorld;

function resize2d() {
  const r = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.max(1, Math.round(r.width * dpr));
  canvas.height = Math.max(1, Math.round(r.height * dpr));
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  draw2d();
}

function fitView() {
  const r = canvas.getBoundingClientRect();
  const vs = app.state ? app.state.vertices : [];
  let xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (vs.length) {
    xmin = Math.min(...vs.map((v) => v.x)); xmax = Math.max(...vs.map((v) => v.x));
    ymin = Math.min(...vs.map((v) => v.y)); ymax = Math.max(...vs.map((v) => v.y));
  }
  const size = Math.max(xmax - xmin, ymax - ymin) || 1;
  // a margin of a third of the size around the drawing
  const w = (xmax - xmin) + 0.66 * size, hh = (ymax - ymin) + 0.66 * size;
  const scale = Math.min(r.width / w, r.height / hh);
  app.view.scale = scale;
  app.view.ox = r.width / 2 - scale * (xmin + xmax) / 2;
  app.view.oy = r.height / 2 + scale * (ymin + ymax) / 2;
  draw2d();
}

function vertexRoles() {
  const s = app.state;
  const moving = new Set(s.joints.map((j) => j.vertex));
  const actuated = new Set(s.actuators.map((a) => app.index.joints.get(a.joint).vertex));
  return { moving, actuated, pinned: new Set(s.pins) };
}

function drawGrid(r) {
  const g = app.state.settings.grid;
  if (!app.state.settings.snap || !(g > 0)) return;
  const step = g * app.view.scale;
  if (step < 6) return;
  const [x0, y1] = screenToWorld(0, 0);
  const [x1, y0] = screenToWorld(r.width, r.height);
  ctx.fillStyle = '#a8a8a8';
  for (let i = Math.ceil(x0 / g); i <= Math.floor(x1 / g); i++) {
    for (let j = Math.ceil(y0 / g); j <= Math.floor(y1 / g); j++) {
      const [sx, sy] = worldToScreen(i * g, j * g);
      ctx.fillRect(sx - 1, sy - 1, 2, 2);
    }
  }
}

function draw2d() {
  const r = canvas.getBoundingClientRect();
  ctx.clearRect(0, 0, r.width, r.height);
  const s = app.state;
  if (!s) return;
  drawGrid(r);
  const V = app.index.vertices;
  const sel = app.selection;
  // faces: filled, with their triangulation
  for (const f of s.faces) {
    ctx.beginPath();
    f.cycle.forEach((vid, i) => {
      const v = V.get(vid);
      const [sx, sy] = worldToScreen(v.x, v.y);
      if (i === 0) ctx.moveTo(sx, sy); else ctx.lineTo(sx, sy);
    });
    ctx.closePath();
    ctx.fillStyle = f.id === sel.face ? 'rgba(255,127,14,0.30)' : 'rgba(120,170,230,0.28)';
    ctx.fill();
  }
  const mesh = s.derived && s.derived.mesh;
  if (mesh) {
    ctx.strokeStyle = 'rgba(90,90,90,0.45)';
    ctx.lineWidth = 0.7;
    ctx.setLineDash([3, 3]);
    const vid = mesh.vertex_ids;
    mesh.edges.forEach((e, k) => {
      if (mesh.kinds[k] !== 'J') return;
      const a = V.get(vid[e[0]]), b = V.get(vid[e[1]]);
      if (!a || !b) return;
      const [ax, ay] = worldToScreen(a.x, a.y), [bx, by] = worldToScreen(b.x, b.y);
      ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke();
    });
    ctx.setLineDash([]);
  }
  // edges
  for (const e of s.edges) {
    const a = V.get(e.a), b = V.get(e.b);
    const [ax, ay] = worldToScreen(a.x, a.y), [bx, by] = worldToScreen(b.x, b.y);
    ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by);
    const picked = e.id === sel.edge || sel.edges.includes(e.id);
    ctx.strokeStyle = picked ? COLOR_SELECT : KIND_COLORS[e.kind];
    ctx.lineWidth = picked ? 4 : (e.kind === 'B' ? 2.5 : 2);
    if (e.kind === 'F' || e.kind === 'U') ctx.setLineDash([6, 4]);
    ctx.stroke();
    ctx.setLineDash([]);
    // angle labels: rounded, and only where there is room for them (large patterns)
    const shown = e.angle ?? e.target;
    if (shown !== null && shown !== undefined && Math.hypot(bx - ax, by - ay) > 36
        && (s.edges.length <= 400 || picked)) {
      ctx.fillStyle = KIND_COLORS[e.kind];
      ctx.font = '11px sans-serif';
      ctx.fillText(`${e.angle === null ? '\u2192' : ''}${fmtAngle(shown)}\u00b0`,
        (ax + bx) / 2 + 4, (ay + by) / 2 - 4);
    }
  }
  // pending edge chain
  if (app.tool === 'edge' && app.chainStart !== null && app.cursor) {
    const p = typeof app.chainStart === 'number' ? V.get(app.chainStart) : null;
    const [x, y] = p ? [p.x, p.y] : app.chainStart;
    const [ax, ay] = worldToScreen(x, y);
    ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(app.cursor[0], app.cursor[1]);
    ctx.strokeStyle = KIND_COLORS[currentKind()]; ctx.lineWidth = 1.5;
    ctx.setLineDash([4, 4]); ctx.stroke(); ctx.setLineDash([]);
  }
  if (app.box) {
    const [ax, ay] = app.box.start, [bx, by] = app.box.end;
    ctx.strokeStyle = COLOR_SELECT; ctx.lineWidth = 1; ctx.setLineDash([4, 3]);
    ctx.strokeRect(Math.min(ax, bx), Math.min(ay, by), Math.abs(bx - ax), Math.abs(by - ay));
    ctx.setLineDash([]);
  }
  // vertices with their roles (paper Fig. 1 colours)
  const roles = vertexRoles();
  for (const v of s.vertices) {
    let [sx, sy] = worldToScreen(v.x, v.y);
    if (app.drag && app.drag.id === v.id && app.drag.moved) [sx, sy] = app.drag.screen;
    if (roles.actuated.has(v.id)) {
      ctx.beginPath(); ctx.arc(sx, sy, 11, 0, 2 * Math.PI);
      ctx.fillStyle = COLOR_ACTUATOR; ctx.fill();
    }
    if (roles.moving.has(v.id)) {
      ctx.beginPath(); ctx.arc(sx, sy, 7, 0, 2 * Math.PI);
      ctx.strokeStyle = COLOR_MOVING; ctx.lineWidth = 3; ctx.stroke();
    }
    if (roles.pinned.has(v.id)) {
      ctx.fillStyle = COLOR_PINNED;
      ctx.beginPath(); ctx.moveTo(sx, sy - 2); ctx.lineTo(sx - 7, sy + 9); ctx.lineTo(sx + 7, sy + 9);
      ctx.closePath(); ctx.fill();
    }
    ctx.beginPath(); ctx.arc(sx, sy, 3.5, 0, 2 * Math.PI);
    ctx.fillStyle = v.pos ? '#16a085' : '#333';
    ctx.fill();
    if (app.selection.vertices.includes(v.id)) {
      ctx.beginPath(); ctx.arc(sx, sy, 9, 0, 2 * Math.PI);
      ctx.strokeStyle = COLOR_SELECT; ctx.lineWidth = 2; ctx.stroke();
    }
  }
  // objects resting on faces
  for (const o of s.objects) {
    // objects resting on a face are drawn at its centroid; free objects live in 3D only
    if (o.face === null || !app.index.faces.has(o.face)) continue;
    const cyc = app.index.faces.get(o.face).cycle.map((vid) => V.get(vid));
    const cx = cyc.reduce((t, v) => t + v.x, 0) / cyc.length;
    const cy = cyc.reduce((t, v) => t + v.y, 0) / cyc.length;
    const [sx, sy] = worldToScreen(cx, cy);
    const rad = Math.max(4, o.size[0] * app.view.scale);
    ctx.beginPath(); ctx.arc(sx, sy, rad, 0, 2 * Math.PI);
    ctx.strokeStyle = '#7f8c8d'; ctx.lineWidth = 1.5; ctx.setLineDash([2, 2]); ctx.stroke();
    ctx.setLineDash([]);
  }
}

// ------------------------------------------------------------------ picking
function pickVertex(px, py) {
  let best = null, bestD = PICK_VERTEX_PX;
  for (const v of app.state.vertices) {
    const [sx, sy] = worldToScreen(v.x, v.y);
    const d = Math.hypot(sx - px, sy - py);
    if (d <= bestD) { best = v.id; bestD = d; }
  }
  return best;
}

function pickEdge(px, py) {
  let best = null, bestD = PICK_EDGE_PX;
  for (const e of app.state.edges) {
    const a = app.index.vertices.get(e.a), b = app.index.vertices.get(e.b);
    const [ax, ay] = worldToScreen(a.x, a.y), [bx, by] = worldToScreen(b.x, b.y);
    const dx = bx - ax, dy = by - ay;
    const t = Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)));
    const d = Math.hypot(ax + t * dx - px, ay + t * dy - py);
    if (d <= bestD) { best = e.id; bestD = d; }
  }
  return best;
}

function pickFace(x, y) {
  let best = null, bestArea = Infinity;
  for (const f of app.state.faces) {
    const pts = f.cycle.map((vid) => app.index.vertices.get(vid));
    let inside = false, area = 0;
    for (let i = 0, j = pts.length - 1; i < pts.length; j = i++) {
      const a = pts[i], b = pts[j];
      if ((a.y > y) !== (b.y > y) && x < ((b.x - a.x) * (y - a.y)) / (b.y - a.y) + a.x) inside = !inside;
      area += (b.x - a.x) * (b.y + a.y);
    }
    area = Math.abs(area / 2);
    if (inside && area < bestArea) { best = f.id; bestArea = area; }
  }
  return best;
}

function currentKind() {
  const el = document.querySelector('input[name=kind]:checked');
  return el ? el.value : 'M';
}

// ------------------------------------------------------------------ mouse and keys
function eventPos(ev) {
  const r = canvas.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
}

canvas.addEventListener('contextmenu', (ev) => ev.preventDefault());

canvas.addEventListener('mousedown', async (ev) => {
  canvas.focus();
  const [px, py] = eventPos(ev);
  if (ev.button === 2 || ev.button === 1) {
    app.pan = { px, py, ox: app.view.ox, oy: app.view.oy };
    if (ev.button === 2 && app.tool === 'edge') { app.chainStart = null; draw2d(); }
    return;
  }
  if (!app.state) return;
  const [x, y] = screenToWorld(px, py);
  const v = pickVertex(px, py);
  if (app.tool === 'select') {
    if (v !== null) {
      if (ev.shiftKey) toggle(app.selection.vertices, v);
      else if (!app.selection.vertices.includes(v)) app.selection.vertices = [v];
      app.selection.edge = null; app.selection.face = null;
      app.drag = { id: v, start: [px, py], moved: false, screen: [px, py] };
    } else {
      const e = pickEdge(px, py);
      const f = e === null ? pickFace(x, y) : null;
      if (!ev.shiftKey) app.selection.vertices = [];
      // shift-click adds edges to the selection (one edit then sets all of them)
      if (e !== null && ev.shiftKey) toggle(app.selection.edges, e);
      else app.selection.edges = e === null ? [] : [e];
      const es = app.selection.edges;
      app.selection.edge = es.length ? es[es.length - 1] : null;
      app.selection.face = f;
      app.box = { start: [px, py], end: [px, py], add: ev.shiftKey };
    }
    draw2d(); updateInspector();
  } else if (app.tool === 'vertex') {
    await edit({ op: 'add_vertex', x, y });
  } else if (app.tool === 'edge') {
    const end = v !== null ? v : [x, y];
    if (app.chainStart === null) {
      if (v === null) {
        const r = await edit({ op: 'add_vertex', x, y });
        if (r) app.chainStart = r.id;
      } else {
        app.chainStart = v;
      }
    } else {
      const r = await edit({ op: 'add_edge', a: app.chainStart, b: end, kind: currentKind() });
      if (r) app.chainStart = r.b;
    }
    draw2d();
  } else if (app.tool === 'face') {
    const r = await edit({ op: 'define_face', x, y });
    if (r) showMessage(`face ${r.id} defined (${r.cycle.length} vertices)`, 'notice');
  } else if (app.tool === 'delete') {
    if (v !== null) { await edit({ op: 'delete_vertices', ids: [v] }); return; }
    const e = pickEdge(px, py);
    if (e !== null) { await edit({ op: 'delete_edges', ids: [e] }); return; }
    const f = pickFace(x, y);
    if (f !== null) await edit({ op: 'delete_faces', ids: [f] });
  }
});

canvas.addEventListener('mousemove', (ev) => {
  const [px, py] = eventPos(ev);
  app.cursor = [px, py];
  const [x, y] = screenToWorld(px, py);
  $('cursor-pos').textContent = `x ${x.toFixed(3)}, y ${y.toFixed(3)}`;
  if (app.pan) {
    app.view.ox = app.pan.ox + px - app.pan.px;
    app.view.oy = app.pan.oy + py - app.pan.py;
    draw2d();
    return;
  }
  if (app.box) {
    app.box.end = [px, py];
    draw2d();
    return;
  }
  if (app.drag) {
    if (Math.hypot(px - app.drag.start[0], py - app.drag.start[1]) > 3) app.drag.moved = true;
    app.drag.screen = [px, py];
    draw2d();
    return;
  }
  if (app.tool === 'edge' && app.chainStart !== null) draw2d();
});

window.addEventListener('mouseup', async (ev) => {
  app.pan = null;
  const box = app.box;
  app.box = null;
  if (box && Math.hypot(box.end[0] - box.start[0], box.end[1] - box.start[1]) > 4) {
    // rubber-band selection of vertices
    const [x0, x1] = [Math.min(box.start[0], box.end[0]), Math.max(box.start[0], box.end[0])];
    const [y0, y1] = [Math.min(box.start[1], box.end[1]), Math.max(box.start[1], box.end[1])];
    const inside = app.state.vertices.filter((v) => {
      const [sx, sy] = worldToScreen(v.x, v.y);
      return sx >= x0 && sx <= x1 && sy >= y0 && sy <= y1;
    }).map((v) => v.id);
    app.selection.vertices = box.add ? [...new Set([...app.selection.vertices, ...inside])] : inside;
    app.selection.edge = null;
    app.selection.edges = [];
    app.selection.face = null;
    updateInspector();
  }
  const drag = app.drag;
  app.drag = null;
  if (drag && drag.moved) {
    const [x, y] = screenToWorld(...eventPos(ev));
    await edit({ op: 'move_vertex', id: drag.id, x, y });
  }
  draw2d();
});

canvas.addEventListener('wheel', (ev) => {
  ev.preventDefault();
  const [px, py] = eventPos(ev);
  const [x, y] = screenToWorld(px, py);
  const k = Math.exp(-ev.deltaY * 0.0015);
  app.view.scale *= k;
  app.view.ox = px - x * app.view.scale;
  app.view.oy = py + y * app.view.scale;
  draw2d();
}, { passive: false });

// an angle as the page shows it: at most one decimal, no trailing zeros ("-45.5", "90")
function fmtAngle(a) { return String(Math.round(a * 10) / 10); }
app.fmtAngle = fmtAngle;

function toggle(list, x) {
  const i = list.indexOf(x);
  if (i >= 0) list.splice(i, 1); else list.push(x);
}

function setTool(t) {
  app.tool = t;
  app.chainStart = null;
  for (const b of document.querySelectorAll('#tools button')) {
    b.classList.toggle('active', b.dataset.tool === t);
  }
  draw2d();
}

document.querySelectorAll('#tools button').forEach((b) => {
  b.addEventListener('click', () => setTool(b.dataset.tool));
});

window.addEventListener('keydown', async (ev) => {
  if (ev.target.tagName === 'INPUT' || ev.target.tagName === 'SELECT') return;
  const k = ev.key.toLowerCase();
  // Ctrl+Shift+Z redoes (k is lower case; with Shift the key is 'Z')
  if ((ev.ctrlKey || ev.metaKey) && k === 'z') {
    ev.preventDefault(); await edit({ op: ev.shiftKey ? 'redo' : 'undo' }); return;
  }
  if ((ev.ctrlKey || ev.metaKey) && k === 'y') { ev.preventDefault(); await edit({ op: 'redo' }); return; }
  if (k === 'escape') { app.chainStart = null; draw2d(); return; }
  if (k === 'delete' || k === 'backspace') { await deleteSelection(); return; }
  const tools = { s: 'select', a: 'vertex', e: 'edge', f: 'face', x: 'delete' };
  if (tools[k] && !ev.ctrlKey && !ev.metaKey) setTool(tools[k]);
});

async function deleteSelection() {
  const sel = app.selection;
  if (sel.vertices.length) await edit({ op: 'delete_vertices', ids: [...sel.vertices] });
  else if (sel.edges.length) await edit({ op: 'delete_edges', ids: [...sel.edges] });
  else if (sel.face !== null) await edit({ op: 'delete_faces', ids: [sel.face] });
}

// ------------------------------------------------------------------ inspector
function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
    else if (k === 'text') el.textContent = v;
    else el.setAttribute(k, v);
  }
  for (const c of children) el.append(c);
  return el;
}
const num = (id, value, step = 'any') => h('input', { id, type: 'number', step, value: value ?? '' });
const val = (id) => {
  const x = document.getElementById(id).value;
  return x === '' ? null : Number(x);
};

function updateInspector() {
  updateSelection3d();
  const box = $('inspector');
  box.replaceChildren();
  const s = app.state;
  if (!s) return;
  const sel = app.selection;
  if (sel.vertices.length) {
    const vids = [...sel.vertices];
    const one = vids.length === 1 ? app.index.vertices.get(vids[0]) : null;
    const pinned = vids.filter((v) => s.pins.includes(v));
    box.append(h('div', { class: 'row', text: `vertex ${vids.join(', ')}`
      + (pinned.length ? ` (pinned: ${pinned.join(', ')})` : '') }));
    if (one) {
      box.append(h('div', { class: 'row' }, 'x ', num('ins-x', one.x), ' y ', num('ins-y', one.y),
        h('button', { id: 'ins-move', text: 'Move', onclick: () => edit({
          op: 'move_vertex', id: one.id, x: val('ins-x'), y: val('ins-y'), snap: false }) })));
      const p = one.pos || [one.x, one.y, 0];
      box.append(h('div', { class: 'row' }, '3D start ', num('ins-px', p[0]), num('ins-py', p[1]),
        num('ins-pz', p[2]),
        h('button', { id: 'ins-setpos', text: 'Set', onclick: () => edit({
          op: 'set_position', id: one.id, xyz: [val('ins-px'), val('ins-py'), val('ins-pz')] }) }),
        h('button', { id: 'ins-clearpos', text: 'Flat', onclick: () => edit({
          op: 'clear_positions', ids: [one.id] }) })));
    }
    const axisRow = h('div', { class: 'row' }, 'slide joint ');
    for (const a of ['x', 'y', 'z']) {
      axisRow.append(h('button', { id: `ins-joint-${a}`, text: `+${a}`, onclick: () => edit({
        op: 'add_joint', vertices: vids, axis: a }) }));
    }
    axisRow.append(' axis ', num('ins-ax', 0), num('ins-ay', 0), num('ins-az', 1),
      h('button', { id: 'ins-joint-custom', text: '+axis', onclick: () => edit({
        op: 'add_joint', vertices: vids, axis: [val('ins-ax'), val('ins-ay'), val('ins-az')] }) }));
    box.append(axisRow);
    box.append(h('div', { class: 'row' },
      h('button', { id: 'ins-pin', text: 'Pin', onclick: () => edit({ op: 'pin', ids: vids }) }),
      h('button', { id: 'ins-unpin', text: 'Unpin', onclick: () => edit({ op: 'unpin', ids: vids }) }),
      h('button', { id: 'ins-delete', text: 'Delete', onclick: deleteSelection })));
    for (const j of s.joints.filter((jj) => vids.includes(jj.vertex))) {
      const act = s.actuators.find((a) => a.joint === j.id);
      const label = j.axes === null ? `[${j.axis.map((c) => c.toFixed(3)).join(', ')}]` : j.axes;
      const row = h('div', { class: 'row joint', 'data-joint': j.id },
        `joint ${j.id}: v${j.vertex} ${label} `,
        h('button', { text: '\u00d7', title: 'delete joint', onclick: () => edit({
          op: 'delete_joints', ids: [j.id] }) }));
      if (act) {
        // the page says "gain"; the scene's field is kp, kv or gear by the actuator type
        const gk = GAIN_KEY[act.type];
        row.append(h('div', {},
          `actuator ${act.name} (${act.type}) ${gk} `, num(`act-gain-${act.id}`, act[gk]),
          h('button', { text: 'Set', onclick: () => edit({ op: 'set_actuator', id: act.id,
            [gk]: val(`act-gain-${act.id}`) }) }),
          h('button', { text: '\u00d7', title: 'delete actuator', onclick: () => edit({
            op: 'delete_actuators', ids: [act.id] }) })));
      } else {
        const typeSel = h('select', { id: `act-type-${j.id}` },
          h('option', { value: 'position', text: 'position servo' }),
          h('option', { value: 'velocity', text: 'velocity servo' }),
          h('option', { value: 'motor', text: 'motor (force)' }));
        row.append(h('div', {}, typeSel, ' gain ', num(`act-newgain-${j.id}`, 100),
          h('button', { class: 'add-actuator', 'data-joint': j.id, text: '+actuator',
            onclick: () => edit({ op: 'add_actuator', joint: j.id, type: typeSel.value,
              [GAIN_KEY[typeSel.value]]: val(`act-newgain-${j.id}`) }) })));
      }
      box.append(row);
    }
  } else if (sel.edge !== null) {
    const e = app.index.edges.get(sel.edge);
    const ids = sel.edges.length ? [...sel.edges] : [e.id];
    const many = ids.length > 1;
    const kindSel = h('select', { id: 'ins-kind' },
      ...['B', 'M', 'V', 'F', 'C', 'U'].map((k) => h('option', { value: k, text: k })));
    kindSel.value = e.kind;
    kindSel.addEventListener('change', () => edit({ op: 'set_edges', ids, kind: kindSel.value }));
    const folds = ids.every((i) => ['M', 'V', 'U'].includes(app.index.edges.get(i).kind));
    box.append(h('div', { class: 'row', id: 'ins-edges', text: many
      ? `${ids.length} edges: ${ids.slice(0, 12).join(', ')}${ids.length > 12 ? ' ...' : ''}`
      : `edge ${e.id}: v${e.a} - v${e.b}` }),
      h('div', { class: 'row' }, 'kind ', kindSel),
      h('div', { class: 'row' }, 'start fold angle ', num('ins-angle', many ? null : e.angle),
        h('button', { id: 'ins-set-angle', text: 'Set', onclick: () => edit({
          op: 'set_edges', ids, angle: val('ins-angle') }) })),
      ...(folds ? [h('div', { class: 'row', id: 'fold-model' },
        'fold model ', foldEditor('ins-fold', many ? null : e.fold, (fold) => edit({
          op: 'set_folds', ids, fold }), { allowDefault: true }),
        h('div', { class: 'hint', text: many ? 'sets the fold model of every selected edge'
          : (e.fold ? 'this edge has its own fold model'
            : 'this edge uses the default fold model (Scene panel)') }))] : []),
      h('div', { class: 'row' },
        h('button', { id: 'ins-select-folds', text: 'Select all M/V', title: 'select every '
          + 'mountain and valley edge', onclick: () => {
          sel.edges = app.state.edges.filter((x) => x.kind === 'M' || x.kind === 'V').map((x) => x.id);
          draw2d(); updateInspector();
        } }),
        h('button', { text: 'Delete', onclick: deleteSelection })),
      h('div', { class: 'hint', text: 'shift-click adds edges to the selection' }));
  } else if (sel.face !== null) {
    const f = app.index.faces.get(sel.face);
    box.append(h('div', { class: 'row', text: `face ${f.id}: vertices ${f.cycle.join(', ')}` }),
      h('div', { class: 'row' }, 'sphere radius ', num('ins-radius', defaultRadius()), ' mass ',
        num('ins-mass', 0.01),
        h('button', { id: 'ins-add-sphere', text: 'Add sphere', onclick: () => edit({
          op: 'add_object', shape: 'sphere', size: [val('ins-radius')], mass: val('ins-mass'),
          face: f.id }) })),
      h('div', { class: 'row' }, h('button', { text: 'Delete face', onclick: deleteSelection })));
  } else {
    box.append(h('p', { class: 'hint', text: 'Click a vertex, edge or face in Select mode '
      + '(shift-click adds vertices to the selection).' }));
  }
}

function defaultRadius() {
  const vs = app.state.vertices;
  if (!vs.length) return 0.1;
  const w = Math.max(...vs.map((v) => v.x)) - Math.min(...vs.map((v) => v.x));
  return Number((0.1 * (w || 1)).toPrecision(2));
}

// A fold model editor: model, stiffness (spring), kappa and width (continuum), rest angle
// (empty = the start shape's angle).  onSet gets a scene fold table, or null for "default".
function foldEditor(prefix, current, onSet, { allowDefault = false } = {}) {
  const f = current || (allowDefault ? null : { model: 'free' });
  const models = [...(allowDefault ? ['default'] : []), 'free', 'spring', 'continuum'];
  const modelSel = h('select', { id: `${prefix}-model` },
    ...models.map((m) => h('option', { value: m, text: m })));
  modelSel.value = f ? f.model : 'default';
  const rest = f && f.rest_angle !== undefined && f.rest_angle !== 'initial' ? f.rest_angle : '';
  const fields = h('span', {},
    h('span', { class: 'f-spring' }, ' k ', num(`${prefix}-stiffness`, f && f.stiffness), ' N m/rad'),
    h('span', { class: 'f-continuum' }, ' \u03ba ', num(`${prefix}-kappa`, f && f.kappa), ' w ',
      num(`${prefix}-width`, f && f.width)),
    h('span', { class: 'f-rest' }, ' rest ', num(`${prefix}-rest`, rest), '\u00b0'));
  const showFields = () => {
    const m = modelSel.value;
    fields.querySelector('.f-spring').hidden = m !== 'spring';
    fields.querySelector('.f-continuum').hidden = m !== 'continuum';
    fields.querySelector('.f-rest').hidden = m !== 'spring' && m !== 'continuum';
  };
  modelSel.addEventListener('change', showFields);
  showFields();
  const set = h('button', { id: `${prefix}-set`, text: 'Set', onclick: () => {
    const m = modelSel.value;
    if (m === 'default') { onSet(null); return; }
    const out = { model: m };
    if (m === 'spring') out.stiffness = val(`${prefix}-stiffness`) ?? 0;
    if (m === 'continuum') {
      const k = val(`${prefix}-kappa`), w = val(`${prefix}-width`);
      if (k !== null) out.kappa = k;
      if (w !== null) out.width = w;
    }
    if (m !== 'free') out.rest_angle = val(`${prefix}-rest`) ?? 'initial';
    onSet(out);
  } });
  return h('span', { class: 'fold-model', id: prefix }, modelSel, fields, set);
}

function updateScenePanel() {
  const sc = app.state.scene || {};
  const mat = sc.material || {};
  for (const k of MATERIAL_KEYS) {
    const el = $(`mat-${k}`);
    if (document.activeElement !== el) el.value = mat[k] ?? '';
  }
  const def = (sc.folds && sc.folds.default) || null;
  const key = JSON.stringify(def);
  const holder = $('default-fold-editor');
  if (holder.dataset.key !== key) {
    holder.dataset.key = key;
    holder.replaceChildren(foldEditor('fold-default', def, (fold) => edit({ op: 'set_scene',
      key: 'folds', value: fold === null ? null : { default: fold } })));
  }
  const box = $('objects');
  box.replaceChildren();
  for (const o of app.state.objects) {
    const name = o.name || `object${o.id}`;
    const what = o.shape === 'mesh'
      ? `mesh ${name} (${o.mesh.faces.length} triangles, not editable) m=${o.mass}`
      : `${o.shape} ${name} size=${o.size.join('/')} m=${o.mass}`;
    box.append(h('div', { class: 'row object', 'data-object': o.id },
      what + (o.face !== null ? ` on face ${o.face}` : ''),
      h('button', { text: '\u00d7', onclick: () => edit({ op: 'delete_objects', ids: [o.id] }) })));
  }
}

function updateWarnings() {
  const ul = $('warnings');
  ul.replaceChildren();
  const msgs = [...app.state.warnings, ...((app.state.derived && app.state.derived.messages) || [])];
  for (const w of msgs) ul.append(h('li', { text: w }));
}

// ------------------------------------------------------------------ DOF readout
// The count runs on the server (it can take seconds on big patterns).  Only the answer for
// the design on screen is shown: a reply for an older revision, or one the server
// superseded because the design changed while it waited, is dropped (a newer request
// follows every change).
let dofTimer = null;
let dofSeq = 0;
function scheduleDof() {
  clearTimeout(dofTimer);
  const box = $('dof');
  if (app.dof) box.classList.add('stale');
  dofTimer = setTimeout(async () => {
    const seq = ++dofSeq;
    app.dofPending = (app.dofPending || 0) + 1;
    try {
      const d = await api('/api/dof');
      if (seq !== dofSeq || d.superseded || d.revision < app.state.revision) {
        app.dofDropped = (app.dofDropped || 0) + 1;
        return;
      }
      app.dof = d;
      box.classList.remove('stale');
      if (!d.available) { box.textContent = d.message; return; }
      box.replaceChildren(h('table', {},
        ...[['isometries', d.isometries], ['nontrivial flexes', d.nontrivial],
          ['predicted', d.predicted], ['with planar faces', d.planar_faces_isometries],
          ['V_b / V_i', `${d.boundary_vertices} / ${d.interior_vertices}`],
          ['flat', d.flat], ['actuators', d.actuators], ['seconds', d.seconds]]
          .filter(([, x]) => x !== undefined)
          .map(([k, x]) => h('tr', {}, h('td', { text: k }), h('td', { text: String(x) })))),
        ...(d.notes || []).map((n) => h('p', { class: 'hint', text: n })));
    } catch (e) { /* message shown */ } finally {
      app.dofPending -= 1;
    }
  }, 150);
}

// ------------------------------------------------------------------ 3D view
const view3d = $('view3d');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view3d.append(renderer.domElement);
const scene3 = new THREE.Scene();
scene3.background = new THREE.Color(0xe8ecf1);
const camera = new THREE.PerspectiveCamera(40, 1, 0.001, 1000);
camera.up.set(0, 0, 1);
camera.position.set(1.5, -2.0, 1.6);
const controls = new OrbitControls(camera, renderer.domElement);
app.cameraPosition = () => camera.position.toArray();
controls.addEventListener('change', () => { needsRender = true; });
scene3.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, -3, 5);
scene3.add(sun);
const sheetGroup = new THREE.Group();
scene3.add(sheetGroup);
let sheet = null;          // {mesh, lines, positions, nv}
let groundMesh = null;
let objectMeshes = [];
let needsRender = true;
let fitted3d = false;
// guiview: the 3D view for the colour-map module
app.view3d = { THREE, sheetGroup, sheet: () => sheet, render: () => { needsRender = true; },
  objects: () => objectMeshes.length, ground: () => groundMesh !== null };

function resize3d() {
  const r = view3d.getBoundingClientRect();
  renderer.setSize(Math.max(1, r.width), Math.max(1, r.height), false);
  camera.aspect = Math.max(1, r.width) / Math.max(1, r.height);
  camera.updateProjectionMatrix();
  needsRender = true;
}

function buildSheet(coords, triangles, edges, kinds) {
  sheetGroup.clear();
  const nv = coords.length;
  const positions = new Float32Array(3 * nv);
  coords.forEach((p, i) => positions.set(p, 3 * i));
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geom.setIndex(triangles.flat());
  geom.computeVertexNormals();
  const mat = new THREE.MeshLambertMaterial({ color: 0xf4e3c1, side: THREE.DoubleSide,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
  const mesh = new THREE.Mesh(geom, mat);
  sheetGroup.add(mesh);
  const lines = [];
  for (const kind of ['B', 'M', 'V', 'U', 'C', 'F', 'J']) {
    const idx = [];
    edges.forEach((e, k) => { if (kinds[k] === kind) idx.push(e[0], e[1]); });
    if (!idx.length) continue;
    const lg = new THREE.BufferGeometry();
    lg.setAttribute('position', geom.getAttribute('position'));
    lg.setIndex(idx);
    const color = new THREE.Color(KIND_COLORS[kind]);
    const lm = new THREE.LineBasicMaterial({ color, transparent: kind === 'J' || kind === 'F',
      opacity: kind === 'J' || kind === 'F' ? 0.35 : 1 });
    const seg = new THREE.LineSegments(lg, lm);
    sheetGroup.add(seg);
    lines.push(seg);
  }
  sheet = { mesh, lines, positions, nv };
  needsRender = true;
  app.emit('sheet');  // guiview
}

function updateSheetPositions(pos) {
  if (!sheet) return;
  const n = Math.min(sheet.positions.length, pos.length);
  sheet.positions.set(pos.subarray ? pos.subarray(0, n) : pos.slice(0, n));
  const attr = sheet.mesh.geometry.getAttribute('position');
  attr.needsUpdate = true;
  sheet.mesh.geometry.computeVertexNormals();
  sheet.mesh.geometry.computeBoundingSphere();
  needsRender = true;
}

function updateGround(enabled, z, size) {
  if (groundMesh) { scene3.remove(groundMesh); groundMesh = null; }
  if (!enabled) return;
  const g = new THREE.Group();
  const plane = new THREE.Mesh(new THREE.PlaneGeometry(size * 4, size * 4),
    new THREE.MeshLambertMaterial({ color: 0xb9c4cf, side: THREE.DoubleSide }));
  plane.position.z = z - 1e-4 * size;
  g.add(plane);
  const grid = new THREE.GridHelper(size * 4, 20, 0x888888, 0xaaaaaa);
  grid.rotation.x = Math.PI / 2;
  grid.position.z = z;
  g.add(grid);
  groundMesh = g;
  scene3.add(g);
  needsRender = true;
}

function updateObjects(objs) {
  for (const m of objectMeshes) scene3.remove(m);
  objectMeshes = [];
  for (const o of objs) {
    let geom;
    const shape = o.shape || o.type;
    const meshData = o.mesh || (o.extra && o.extra.mesh);
    if (shape === 'sphere') geom = new THREE.SphereGeometry(o.size[0], 32, 16);
    else if (shape === 'box') geom = new THREE.BoxGeometry(2 * o.size[0], 2 * o.size[1], 2 * o.size[2]);
    else if (shape === 'capsule') {
      // three's capsule runs along y, MuJoCo's along z
      geom = new THREE.CapsuleGeometry(o.size[0], 2 * o.size[1], 8, 16);
      geom.rotateX(Math.PI / 2);
    } else if (shape === 'mesh' && meshData) {
      geom = new THREE.BufferGeometry();
      geom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(meshData.vertices.flat()), 3));
      geom.setIndex(meshData.faces.flat());
      geom.computeVertexNormals();
    } else continue;
    const m = new THREE.Mesh(geom, new THREE.MeshLambertMaterial({ color: 0x7f8c8d,
      side: shape === 'mesh' ? THREE.DoubleSide : THREE.FrontSide }));
    m.userData = { name: o.name || (o.extra && o.extra.name), shape };
    if (o.center) m.position.set(...o.center);
    if (o.pos) m.position.set(...o.pos);
    const euler = o.euler || (o.extra && o.extra.euler);
    if (euler && !o.fromSim) m.rotation.set(...euler.map((d) => d * Math.PI / 180), 'ZYX');
    scene3.add(m);
    objectMeshes.push(m);
  }
  needsRender = true;
}

function sheetSize(coords) {
  if (!coords.length) return 1;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of coords) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  return { size: Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-6),
    center: [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2] };
}

function fit3d(coords) {
  const { size, center } = sheetSize(coords);
  controls.target.set(...center);
  camera.position.set(center[0] + 1.7 * size, center[1] - 2.5 * size, center[2] + 1.9 * size);
  camera.near = size * 1e-3; camera.far = size * 100;
  camera.updateProjectionMatrix();
  controls.update();
  fitted3d = true;
  needsRender = true;
}

function show3dDesign() {
  const mesh = app.state.derived && app.state.derived.mesh;
  if (!mesh) { sheetGroup.clear(); sheet = null; updateObjects([]); updateGround(false); needsRender = true; return; }
  buildSheet(mesh.coords, mesh.triangles, mesh.edges, mesh.kinds);
  const { size } = sheetSize(mesh.coords);
  updateGround(app.state.ground.enabled, app.state.ground.height, size);
  updateObjects(app.state.objects);
  if (!fitted3d) fit3d(mesh.coords);
  updateSelection3d();
}

// ------------------------------------------------------------------ 3D vertex dragging
// Press on a vertex of the design in the 3D view and drag: the page shows where it goes
// (the point of the chosen axis through the vertex closest to the pointer ray, or where the
// ray meets the view plane through it) and on release sends the ray to the server, which
// computes and stores the new start position (op drag_position).
const raycaster = new THREE.Raycaster();
const markerGeom = new THREE.SphereGeometry(1, 16, 8);
const selMarker = new THREE.Mesh(markerGeom, new THREE.MeshBasicMaterial({ color: COLOR_SELECT }));
const dragMarker = new THREE.Mesh(markerGeom, new THREE.MeshBasicMaterial({ color: 0x16a085 }));
const axisLine = new THREE.Line(new THREE.BufferGeometry(),
  new THREE.LineBasicMaterial({ color: COLOR_SELECT }));
selMarker.visible = dragMarker.visible = axisLine.visible = false;
scene3.add(selMarker, dragMarker, axisLine);
const PICK3D_PX = 10;

function designMesh() { return app.state && app.state.derived && app.state.derived.mesh; }

function vertexPage3d(i) {
  const p = new THREE.Vector3(sheet.positions[3 * i], sheet.positions[3 * i + 1],
    sheet.positions[3 * i + 2]).project(camera);
  const r = renderer.domElement.getBoundingClientRect();
  return [r.left + (p.x + 1) / 2 * r.width, r.top + (1 - p.y) / 2 * r.height, p.z];
}
// the 3D sheet's vertex positions as drawn (for tests)
app.sheetPositions = () => (sheet ? Array.from(sheet.positions) : null);
// page coordinates of a design vertex in the 3D view (for tests driving the mouse)
app.vertexToPage3d = (vid) => {
  const mesh = designMesh();
  const i = mesh ? mesh.vertex_ids.indexOf(vid) : -1;
  return i < 0 || !sheet ? null : vertexPage3d(i).slice(0, 2);
};

function pick3d(cx, cy) {
  const mesh = designMesh();
  if (!mesh || !sheet || app.sim.source !== 'design') return null;
  let best = null, bestD = PICK3D_PX;
  mesh.vertex_ids.forEach((vid, i) => {
    if (vid < 0) return;
    const [px, py, z] = vertexPage3d(i);
    const d = Math.hypot(px - cx, py - cy);
    if (z < 1 && d <= bestD) { best = { vid, i }; bestD = d; }
  });
  return best;
}

function pointerRay(cx, cy) {
  const r = renderer.domElement.getBoundingClientRect();
  raycaster.setFromCamera(new THREE.Vector2((cx - r.left) / r.width * 2 - 1,
    1 - (cy - r.top) / r.height * 2), camera);
  return raycaster.ray;
}

// preview only: the server does the same construction when the drag ends
function dragPoint(ray, drag) {
  const b = new THREE.Vector3(...drag.from);
  if (drag.constraint === 'plane') {
    const n = new THREE.Vector3(...drag.normal);
    const den = n.dot(ray.direction);
    if (Math.abs(den) < 1e-9) return null;
    const s = n.dot(b.clone().sub(ray.origin)) / den;
    return s > 0 ? ray.origin.clone().addScaledVector(ray.direction, s) : null;
  }
  const a = new THREE.Vector3(...{ x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] }[drag.constraint]);
  const w = b.clone().sub(ray.origin);
  const ad = a.dot(ray.direction);
  const den = 1 - ad * ad;
  if (den < 1e-9) return null;
  const t = (ad * ray.direction.dot(w) - a.dot(w)) / den;
  return b.addScaledVector(a, t);
}

function markerSize() {
  const mesh = designMesh();
  return 0.018 * (mesh ? sheetSize(mesh.coords).size : 1);
}

function updateSelection3d() {
  const mesh = designMesh();
  const vid = app.selection.vertices.length === 1 ? app.selection.vertices[0] : null;
  const i = mesh && sheet && vid !== null && app.sim.source === 'design'
    ? mesh.vertex_ids.indexOf(vid) : -1;
  selMarker.visible = i >= 0;
  if (i >= 0) {
    selMarker.position.fromArray(sheet.positions, 3 * i);
    selMarker.scale.setScalar(markerSize());
  }
  needsRender = true;
}

view3d.addEventListener('pointerdown', (ev) => {
  const constraint = $('drag-axis').value;
  if (ev.button !== 0 || constraint === 'off') return;
  const hit = pick3d(ev.clientX, ev.clientY);
  if (hit === null) return;
  ev.stopPropagation();   // capture phase: the orbit controls never see this press
  ev.preventDefault();
  controls.enabled = false;
  const from = Array.from(sheet.positions.subarray(3 * hit.i, 3 * hit.i + 3));
  const normal = camera.getWorldDirection(new THREE.Vector3()).toArray();
  app.drag3d = { vid: hit.vid, i: hit.i, from, constraint, normal, moved: false,
    start: [ev.clientX, ev.clientY], point: from, orig: sheet.positions.slice() };
  app.selection.vertices = [hit.vid]; app.selection.edge = null; app.selection.edges = [];
  app.selection.face = null;
  draw2d(); updateInspector(); updateSelection3d();
  if (constraint !== 'plane') {
    const a = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] }[constraint];
    const L = 2 * sheetSize(designMesh().coords).size;
    axisLine.geometry.setFromPoints([
      new THREE.Vector3(from[0] - L * a[0], from[1] - L * a[1], from[2] - L * a[2]),
      new THREE.Vector3(from[0] + L * a[0], from[1] + L * a[1], from[2] + L * a[2])]);
    axisLine.visible = true;
  }
  $('drag-info').textContent = `vertex ${hit.vid}: drag ${constraint === 'plane' ? 'in the view plane' : 'along ' + constraint}`;
}, { capture: true });

window.addEventListener('pointermove', (ev) => {
  const d = app.drag3d;
  if (!d) {
    // a vertex under the pointer can be dragged: say so with the cursor
    if (ev.target === renderer.domElement && ev.buttons === 0) {
      const can = $('drag-axis').value !== 'off' && pick3d(ev.clientX, ev.clientY) !== null;
      renderer.domElement.style.cursor = can ? 'grab' : '';
    }
    return;
  }
  if (Math.hypot(ev.clientX - d.start[0], ev.clientY - d.start[1]) > 2) d.moved = true;
  const p = dragPoint(pointerRay(ev.clientX, ev.clientY), d);
  if (!p) return;
  d.point = p.toArray();
  dragMarker.position.copy(p);
  dragMarker.scale.setScalar(markerSize());
  dragMarker.visible = d.moved;
  // the preview moves the sheet itself: the dragged vertex with its triangles and creases
  if (d.moved && sheet) {
    const pos = d.orig.slice();
    pos.set(d.point, 3 * d.i);
    updateSheetPositions(pos);
    selMarker.position.copy(p);
  }
  $('drag-info').textContent = `vertex ${d.vid} \u2192 (${d.point.map((c) => c.toFixed(3)).join(', ')})`;
  needsRender = true;
});

window.addEventListener('pointerup', async (ev) => {
  const d = app.drag3d;
  if (!d) return;
  app.drag3d = null;
  controls.enabled = true;
  dragMarker.visible = axisLine.visible = false;
  needsRender = true;
  if (!d.moved) return;
  if (sheet) updateSheetPositions(d.orig);  // the server's answer redraws the new start
  const ray = pointerRay(ev.clientX, ev.clientY);
  const r = await edit({ op: 'drag_position', id: d.vid, origin: ray.origin.toArray(),
    direction: ray.direction.toArray(), constraint: d.constraint, normal: d.normal,
    from: d.from, snap: $('drag-snap').checked });
  if (r) $('drag-info').textContent = `vertex ${r.id} at (${r.pos.map((c) => c.toFixed(3)).join(', ')})`;
});

function animate() {
  requestAnimationFrame(animate);
  if (!needsRender) return;
  needsRender = false;
  renderer.render(scene3, camera);
  app.renders += 1;
}

// ------------------------------------------------------------------ simulation
let ws = null;
function connectWs() {
  ws = new WebSocket(`ws://${location.host}/ws`);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => { app.wsOpen = true; };
  ws.onclose = () => { app.wsOpen = false; setTimeout(connectWs, 1000); };
  ws.onmessage = (ev) => {
    if (typeof ev.data === 'string') {
      const msg = JSON.parse(ev.data);
      if (msg.type === 'sim') onSimHello(msg);
      else if (msg.type === 'ctrl') onCtrlMessage(msg);
      for (const m of guifold) if (m.onMessage) m.onMessage(msg);  // guifold
      else if (msg.type === 'error') { showMessage(msg.message, 'error'); setSimStatus('error'); }
      else if (msg.type === 'reset') dropSimView('idle');
      return;
    }
    onFrame(ev.data);
  };
}

function decodeFrame(buf) {
  const dv = new DataView(buf);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== 'OGF1') throw new Error('bad frame');
  const seq = dv.getUint32(4, true), nv = dv.getUint32(8, true), nf = dv.getUint32(12, true);
  const no = dv.getUint32(16, true);
  const time = dv.getFloat32(20, true), strain = dv.getFloat32(24, true);
  const positions = new Float32Array(buf, 28, 3 * nv);
  const folds = new Float32Array(buf, 28 + 12 * nv, nf);
  const objects = new Float32Array(buf, 28 + 12 * nv + 4 * nf, 7 * no);
  return { seq, nv, nf, no, time, strain, positions, folds, objects };
}

function onSimHello(msg) {
  app.sim.hello = msg;
  app.sim.source = 'sim';
  selMarker.visible = false;
  const coords = msg.vertex_ids.map(() => [0, 0, 0]);
  buildSheet(coords, msg.triangles, msg.edges, msg.kinds);
  updateObjects(msg.objects.map((o) => ({ ...o, pos: [0, 0, 0], fromSim: true })));
  buildSliders(msg.actuators);
  const tb = $('fold-table').tBodies[0];
  tb.replaceChildren(...msg.fold_edges.map((e, k) => h('tr', {},
    h('td', { text: e >= 0 ? `edge ${e}` : `#${k}` }), h('td', { class: 'fold-angle', text: '-' }))));
  if (msg.revision !== app.state.revision) showMessage('the design changed since this run started; press Run to rebuild', 'notice');
  app.emit('hello', msg);  // guiview
}

function onFrame(buf) {
  const f = decodeFrame(buf);
  app.sim.framesReceived += 1;
  app.sim.frame = { seq: f.seq, time: f.time, strain: f.strain,
    positions: Array.from(f.positions), folds: Array.from(f.folds), objects: Array.from(f.objects) };
  if (app.sim.source !== 'sim' || !sheet) return;
  if (app.sim.framesReceived === 1 || !fitted3d) {
    const c = [];
    for (let i = 0; i < f.nv; i++) c.push([f.positions[3 * i], f.positions[3 * i + 1], f.positions[3 * i + 2]]);
    fit3d(c);
  }
  updateSheetPositions(f.positions);
  objectMeshes.forEach((m, k) => {
    const o = f.objects.subarray(7 * k, 7 * k + 7);
    m.position.set(o[0], o[1], o[2]);
    m.quaternion.set(o[4], o[5], o[6], o[3]);
  });
  const hello = app.sim.hello;
  if (hello && groundMesh === null && hello.ground !== null) {
    updateGround(true, hello.ground, sheetSize(app.state.derived.mesh ? app.state.derived.mesh.coords : [[0, 0, 0], [1, 1, 0]]).size);
  }
  const cells = document.querySelectorAll('#fold-table .fold-angle');
  f.folds.forEach((a, k) => { if (cells[k]) cells[k].textContent = a.toFixed(2); });
  $('sim-readout').textContent = `t = ${f.time.toFixed(3)} s   max strain ${f.strain.toExponential(2)}   frame ${f.seq}`;
  app.emit('frame', f);  // guiview: plots, colour maps
}

// Each actuator follows its scene signal ("signal") until its slider is moved ("manual");
// the "follow signal" button gives it back to the signal.  The server says which is which
// ({type: "ctrl"} messages) and the controls' values; the page only shows them.
function setSliderMode(name, mode) {
  app.sim.modes[name] = mode;
  const row = document.querySelector(`#sliders .slider[data-actuator="${name}"]`);
  if (!row) return;
  const a = (app.sim.hello && app.sim.hello.actuators.find((x) => x.name === name)) || {};
  row.querySelector('.mode').textContent = mode === 'manual' ? 'manual' : `signal (${a.signal || '?'})`;
  row.classList.toggle('manual', mode === 'manual');
  row.querySelector('.follow').disabled = mode !== 'manual';
}

// A ctrl message may have left the server before it got this page's latest setting of an
// actuator: while a setting is on its way (touched) and for messages older than the version
// the server returned for it, the page's own value and mode win.
function onCtrlMessage(msg) {
  app.sim.ctrl = msg.values;
  for (const [name, mode] of Object.entries(msg.modes)) {
    if (app.sim.touched[name]) continue;
    if ((msg.versions[name] ?? 0) < (app.sim.versions[name] ?? 0)) continue;
    if (app.sim.modes[name] !== mode) setSliderMode(name, mode);
    if (mode !== 'signal') continue;
    const row = document.querySelector(`#sliders .slider[data-actuator="${name}"]`);
    if (!row) continue;
    const input = row.querySelector('input[type=range]');
    if (document.activeElement === input && app.sim.dragging === name) continue;
    input.value = msg.values[name];
    row.querySelector('.value').textContent = msg.values[name].toFixed(3);
  }
}

function buildSliders(acts) {
  const box = $('sliders');
  box.replaceChildren();
  app.sim.modes = {};
  app.sim.touched = {};
  app.sim.versions = {};
  for (const a of acts) {
    const [lo, hi] = a.range;
    const out = h('span', { class: 'value', text: a.value.toFixed(3) });
    const input = h('input', { type: 'range', min: lo, max: hi, step: (hi - lo) / 500,
      value: a.value, 'data-actuator': a.name });
    let last = 0;
    let timer = null;
    const send = async () => {
      last = performance.now();
      timer = null;
      try {
        const r = await api('/api/ctrl', { name: a.name, value: Number(input.value) });
        settled(r);
        out.textContent = r.value.toFixed(3);
        setSliderMode(a.name, r.mode);
      } catch (e) { /* shown */ } finally {
        if (timer === null) app.sim.touched[a.name] = false;
      }
    };
    input.addEventListener('pointerdown', () => { app.sim.dragging = a.name; });
    input.addEventListener('pointerup', () => { app.sim.dragging = null; });
    const settled = (r) => {
      app.sim.versions[a.name] = Math.max(app.sim.versions[a.name] ?? 0, r.version);
    };
    input.addEventListener('input', () => {
      app.sim.touched[a.name] = true;
      out.textContent = Number(input.value).toFixed(3);
      setSliderMode(a.name, 'manual');
      clearTimeout(timer);
      if (performance.now() - last > 40) send(); else timer = setTimeout(send, 40);
    });
    const follow = h('button', { class: 'follow', text: 'follow signal',
      title: 'Give this actuator back to its scene signal', onclick: async () => {
        clearTimeout(timer);
        try {
          app.sim.touched[a.name] = true;
          const r = await api('/api/ctrl', { name: a.name, follow_signal: true });
          settled(r);
          input.value = r.value;
          out.textContent = r.value.toFixed(3);
          setSliderMode(a.name, r.mode);
        } catch (e) { /* shown */ } finally {
          app.sim.touched[a.name] = false;
        }
      } });
    box.append(h('div', { class: 'slider', 'data-actuator': a.name }, h('label', { text: a.name }),
      input, out, h('span', { class: 'mode' }), follow));
    setSliderMode(a.name, 'signal');
  }
}

// The run is over or belongs to another design (the server said "reset"): draw the design
// again, without the run's sheet, objects, ground and sliders.
function dropSimView(status) {
  app.sim.source = 'design';
  app.sim.hello = null;
  app.sim.frame = null;
  $('sliders').replaceChildren();
  $('fold-table').tBodies[0].replaceChildren();
  $('sim-readout').textContent = '';  // guiview: no stale time/strain (issue 14 item 4)
  show3dDesign();
  if (status) setSimStatus(status);
  app.emit('simdrop');  // guiview
}

function setSimStatus(st) {
  app.sim.status = st;
  const text = typeof st === 'string' ? st : `${st.state}${st.error ? ': ' + st.error : ''}`;
  $('sim-status').textContent = text;
  const state = typeof st === 'string' ? st : st.state;
  $('btn-pause').textContent = state === 'paused' ? 'Resume' : 'Pause';
}

async function simAction(action, extra = {}) {
  try {
    const r = await api('/api/sim', { action, ...extra });
    setSimStatus(r.sim);
    if (action === 'reset' && app.sim.hello) buildSliders(app.sim.hello.actuators);
    if (action === 'stop') dropSimView(null);
    return r.sim;
  } catch (e) {
    setSimStatus('error');
    return null;
  }
}

$('btn-run').addEventListener('click', () => simAction('start', { speed: Number($('speed').value) || 1 }));
$('btn-pause').addEventListener('click', () => {
  const st = app.sim.status && app.sim.status.state;
  simAction(st === 'paused' ? 'resume' : 'pause');
});
$('btn-reset').addEventListener('click', () => simAction('reset'));
$('btn-stop').addEventListener('click', () => simAction('stop'));

// ------------------------------------------------------------------ toolbar and panels
$('btn-undo').addEventListener('click', () => edit({ op: 'undo' }));
$('btn-redo').addEventListener('click', () => edit({ op: 'redo' }));
$('btn-clear').addEventListener('click', () => edit({ op: 'clear' }));
$('btn-fit').addEventListener('click', fitView);
$('btn-flat').addEventListener('click', () => edit({ op: 'clear_positions', angles: true }));
$('btn-all-faces').addEventListener('click', () => edit({ op: 'define_all_faces' }));
$('btn-add-xy').addEventListener('click', () => {
  const x = val('new-x'), y = val('new-y');
  if (x === null || y === null) { showMessage('type both x and y', 'error'); return; }
  edit({ op: 'add_vertex', x, y, snap: false });
});
$('snap').addEventListener('change', () => edit({ op: 'set_settings', snap: $('snap').checked }));
$('grid').addEventListener('change', () => {
  const g = val('grid');
  if (g !== null) edit({ op: 'set_settings', grid: g });
});
$('ground').addEventListener('change', () => edit({ op: 'set_ground', enabled: $('ground').checked,
  height: val('ground-z') ?? 0 }));
$('ground-z').addEventListener('change', () => edit({ op: 'set_ground', height: val('ground-z') ?? 0 }));
// fold to targets: springs resting at a percent of each edge's target (signed by M/V)
function foldToTargets() {
  // the slider starts at 0 % (the flat sheet it shows): the button then means the whole way
  const req = { op: 'fold_to_targets', percent: Number($('fold-percent').value) || 100,
    stiffness: val('fold-k') ?? 0.01 };
  const angle = val('fold-angle');
  if (angle !== null) req.angle = angle;
  if (app.selection.edges.length > 1) req.ids = [...app.selection.edges];
  return edit(req);
}
// guifold: the fold-percent slider's listeners are in fold_slider.js
$('btn-fold-targets').addEventListener('click', foldToTargets);
$('others').addEventListener('change', () => edit({ op: 'set_settings', others: $('others').value }));
$('gravity').addEventListener('change', () => edit({ op: 'set_scene', key: 'gravity',
  value: [0, 0, val('gravity') ?? -9.81] }));
// The material fields come from the scene schema (GET /api/schema); these are labels only.
let MATERIAL_KEYS = [];
let GAIN_KEY = {};   // actuator type -> its gain field (kp, kv, gear), from the server
const MATERIAL_LABELS = { young: ['E', 'Pa', "Young's modulus"], poisson: ['\u03bd', '', 'Poisson ratio'],
  thickness: ['t', 'm', 'thickness'], density: ['\u03c1', 'kg/m\u00b3', 'density'],
  damping: ['damping', '', 'flex damping'], face_rigidity: ['face rigidity', '', 'face stiffening factor'] };
async function loadSchema() {
  const r = await api('/api/schema');
  app.schema = r;
  MATERIAL_KEYS = r.material.map((f) => f.key);
  GAIN_KEY = r.gain_keys;
  $('material-fields').replaceChildren(...r.material.flatMap((f, i) => {
    const [lab, unit, title] = MATERIAL_LABELS[f.key] || [f.key, '', f.key];
    const inp = h('input', { id: `mat-${f.key}`, type: 'number', step: 'any',
      placeholder: String(f.default), title: `${title} (${f.key})` });
    return [`${lab} `, inp, unit ? ` ${unit} ` : ' ', ...(i % 2 ? [h('br')] : [])];
  }));
}
$('btn-material').addEventListener('click', () => {
  const m = {};
  for (const k of MATERIAL_KEYS) {
    const x = val(`mat-${k}`);
    if (x !== null) m[k] = x;
  }
  edit({ op: 'set_scene', key: 'material', value: Object.keys(m).length ? m : null });
});
$('layout').addEventListener('change', () => edit({ op: 'set_scene', key: 'sim',
  value: { ...((app.state.scene && app.state.scene.sim) || {}), layout: $('layout').value } }));

async function loadFileList() {
  try {
    const r = await api('/api/files');
    $('file-list').replaceChildren(...r.files.map((f) => h('option', { value: f.path })));
  } catch (e) { /* shown */ }
}

// the page after a file was opened (Open; guiview: uploads, SVG units)
function opened(r, options = {}) {
  app.sim.source = 'design'; app.sim.hello = null; $('sliders').replaceChildren();
  fitted3d = false;
  setState(r.state);
  fitView();
  showMessage(`opened ${r.result.path} (${r.result.kind}) ${r.result.notices.join(' ')}`, 'notice');
  app.emit('opened', { reply: r, options });
}
app.opened = opened;

$('btn-open').addEventListener('click', async () => {
  const path = $('file-path').value.trim();
  try {
    opened(await api('/api/open', { path }));
  } catch (e) { /* shown */ }
});

$('btn-save').addEventListener('click', async () => {
  const path = $('file-path').value.trim();
  try {
    let r;
    try {
      r = await api('/api/save', { path });
    } catch (e) {
      if (e.status !== 409 || !window.confirm(`${path} exists. Replace it?`)) throw e;
      r = await api('/api/save', { path, overwrite: true });
    }
    showMessage(`saved ${r.result.path} (${r.result.kind}, ${r.result.bytes} bytes)`, 'notice');
    loadFileList();
  } catch (e) { /* shown */ }
});

$('btn-mjcf').addEventListener('click', async () => {
  try {
    $('mjcf-text').textContent = await api('/api/mjcf');
    $('mjcf-dialog').showModal();
  } catch (e) { /* shown */ }
});
$('mjcf-close').addEventListener('click', () => $('mjcf-dialog').close());
// first-run help: shown once (until closed), and from the Help button
$('btn-help').addEventListener('click', () => $('help-panel').showModal());
$('help-close').addEventListener('click', () => {
  $('help-panel').close();
  try { localStorage.setItem('origami-help-seen', '1'); } catch (e) { /* private mode */ }
});
$('btn-fit3d').addEventListener('click', () => {
  const mesh = designMesh();
  const coords = app.sim.source === 'sim' && app.sheetPositions()
    ? Array.from({ length: sheet.nv }, (_, i) => Array.from(sheet.positions.subarray(3 * i, 3 * i + 3)))
    : (mesh ? mesh.coords : null);
  if (coords && coords.length) (guifold.camera ? guifold.camera.fit(coords) : fit3d(coords));  // guifold
});

// ------------------------------------------------------------------ start
window.addEventListener('resize', () => { resize2d(); resize3d(); });
async function main() {
  resize3d();
  resize2d();
  setTool('select');
  await loadSchema();
  // guifold: fold slider, run settings and signals, camera
  const sheetCoords = () => Array.from({ length: sheet.nv }, (_, i) => Array.from(sheet.positions.subarray(3 * i, 3 * i + 3)));
  const hooks = { app, api, edit, setState, showMessage, setSimStatus, designMesh, updateSheetPositions,
    foldToTargets, fit3d, camera, controls, requestRender: () => { needsRender = true; },
    currentCoords: () => (sheet ? sheetCoords() : null) };
  guifold.push(initFoldSlider(hooks), await initRunSettings(hooks));
  guifold.camera = initCamera(hooks);
  guifold.push(guifold.camera);
  await refresh();
  fitView();
  loadFileList();
  connectWs();
  animate();
  let seen = false;
  try { seen = localStorage.getItem('origami-help-seen') === '1' || navigator.webdriver; } catch (e) { seen = true; }
  if (!seen) $('help-panel').showModal();
  // guiview: colour maps + legend, plots, hover ids, uploads + SVG units
  installViewFields(app);
  installPlots(app);
  installHoverIds(app);
  installUploads(app);
  app.ready = true;
}
main();
