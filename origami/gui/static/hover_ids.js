// Ids in the 2D view on hover (issue 14 item 10): the edge (or vertex) under the pointer,
// with its kind and angles, so the fold table ("edge N") can be matched to the lines.
// Hovering a row of the fold table outlines its edge in the 2D view.  Page state: app.hover.

const PICK_VERTEX_PX = 9;
const PICK_EDGE_PX = 6;
const KIND_NAMES = { B: 'boundary', M: 'mountain', V: 'valley', F: 'facet', C: 'cut',
  U: 'undriven', J: 'join' };

function fmt(a) { return a === null || a === undefined ? null : `${Math.round(a * 10) / 10}\u00b0`; }

export function installHoverIds(app) {
  const canvas = document.getElementById('canvas2d');
  const tip = document.createElement('div');
  tip.id = 'hover-id';
  tip.hidden = true;
  document.body.append(tip);
  const st = { edge: null, vertex: null, text: '', row: null };
  app.hover = st;

  function pick(px, py) {
    const s = app.state;
    if (!s) return [null, null];
    let v = null, dv = PICK_VERTEX_PX;
    for (const x of s.vertices) {
      const [sx, sy] = app.worldToScreen(x.x, x.y);
      const d = Math.hypot(sx - px, sy - py);
      if (d <= dv) { v = x; dv = d; }
    }
    if (v) return [null, v];
    let e = null, de = PICK_EDGE_PX;
    for (const x of s.edges) {
      const a = app.index.vertices.get(x.a), b = app.index.vertices.get(x.b);
      if (!a || !b) continue;
      const [ax, ay] = app.worldToScreen(a.x, a.y), [bx, by] = app.worldToScreen(b.x, b.y);
      const dx = bx - ax, dy = by - ay;
      const L2 = dx * dx + dy * dy || 1;
      const t = Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / L2));
      const d = Math.hypot(ax + t * dx - px, ay + t * dy - py);
      if (d <= de) { e = x; de = d; }
    }
    return [e, null];
  }

  function describe(e, v) {
    if (v) return `vertex ${v.id} (${v.x.toPrecision(4)}, ${v.y.toPrecision(4)})`;
    const parts = [`edge ${e.id}`, `${KIND_NAMES[e.kind] || e.kind}`, `v${e.a}-v${e.b}`];
    if (fmt(e.angle)) parts.push(`start ${fmt(e.angle)}`);
    if (fmt(e.target)) parts.push(`target ${fmt(e.target)}`);
    // the simulated angle, when this edge is in the run's fold table
    const h = app.sim.hello, f = app.sim.frame;
    const k = h ? h.fold_edges.indexOf(e.id) : -1;
    if (k >= 0 && f && f.folds[k] !== undefined) parts.push(`now ${fmt(f.folds[k])}`);
    return parts.join(', ');
  }

  canvas.addEventListener('mousemove', (ev) => {
    const r = canvas.getBoundingClientRect();
    const [e, v] = pick(ev.clientX - r.left, ev.clientY - r.top);
    st.edge = e ? e.id : null;
    st.vertex = v ? v.id : null;
    if (!e && !v) { tip.hidden = true; st.text = ''; return; }
    st.text = describe(e, v);
    tip.textContent = st.text;
    tip.hidden = false;
    tip.style.left = `${ev.clientX + 14}px`;
    tip.style.top = `${ev.clientY + 12}px`;
  });
  canvas.addEventListener('mouseleave', () => {
    tip.hidden = true; st.edge = null; st.vertex = null; st.text = '';
  });

  // fold table row -> its edge outlined in the 2D view (drawn over the design)
  const table = document.getElementById('fold-table');
  function outline(eid) {
    app.redraw2d();
    const e = app.index && app.index.edges.get(eid);
    if (!e) return;
    const a = app.index.vertices.get(e.a), b = app.index.vertices.get(e.b);
    const ctx = canvas.getContext('2d');
    const [ax, ay] = app.worldToScreen(a.x, a.y), [bx, by] = app.worldToScreen(b.x, b.y);
    ctx.save();
    ctx.strokeStyle = 'rgba(255, 200, 0, 0.75)'; ctx.lineWidth = 9;
    ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke();
    ctx.fillStyle = '#000'; ctx.font = 'bold 12px sans-serif';
    ctx.fillText(`edge ${eid}`, (ax + bx) / 2 + 6, (ay + by) / 2 + 14);
    ctx.restore();
  }
  table.addEventListener('mouseover', (ev) => {
    const tr = ev.target.closest('tr');
    const rows = [...table.tBodies[0].rows];
    const k = rows.indexOf(tr);
    const h = app.sim.hello;
    if (k < 0 || !h || h.fold_edges[k] < 0) return;
    st.row = h.fold_edges[k];
    outline(st.row);
  });
  table.addEventListener('mouseleave', () => { st.row = null; app.redraw2d(); });
}
