// Colour maps on the 3D sheet of a run (issue 14 item 10): membrane strain per triangle and
// fold-angle error per crease, with a legend (colour bar, units, range) and a control to
// choose the field.  The values come from the server (GET /api/run_fields, computed by
// origami.gui.view_fields from the run's last frame); this module only colours and draws.
//
// installViewFields(app) needs from app.js: app.view3d ({THREE, sheetGroup, sheet(),
// render()}), app.sim (source, hello) and the 'origami:*' window events (sheet, frame,
// hello, simdrop).  Page state for tests: app.fields.

const POLL_MS = 250;
const RIBBON = 0.12;           // crease band width, as a fraction of the way to the apex

// Colour scales: sequential (strain, 0..max) and diverging (error, -m..+m).
const VIRIDIS = [[0.267, 0.005, 0.329], [0.230, 0.322, 0.546], [0.128, 0.567, 0.551],
  [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];
const DIVERGING = [[0.230, 0.299, 0.754], [0.706, 0.016, 0.150]];

function lerp(a, b, t) { return a + (b - a) * t; }
function ramp(stops, t) {
  const x = Math.min(1, Math.max(0, t)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x));
  const f = x - i;
  return [0, 1, 2].map((k) => lerp(stops[i][k], stops[i + 1][k], f));
}
// blue - white - red through 0
function diverging(t) {
  const w = [0.965, 0.965, 0.965];
  if (t < 0.5) return [0, 1, 2].map((k) => lerp(DIVERGING[0][k], w[k], t / 0.5));
  return [0, 1, 2].map((k) => lerp(w[k], DIVERGING[1][k], (t - 0.5) / 0.5));
}

export function colourFor(field, value, range) {
  if (value === null || !Number.isFinite(value)) return [0.6, 0.6, 0.6];
  if (field === 'fold_error') {
    const m = Math.max(Math.abs(range[0]), Math.abs(range[1]));
    return diverging(0.5 + 0.5 * value / m);
  }
  return ramp(VIRIDIS, (value - range[0]) / (range[1] - range[0]));
}

// the range the legend shows: the field's own, never narrower than the noise floor
function displayRange(field, data) {
  const [lo, hi] = data.range[field];
  if (field === 'fold_error') {
    const m = Math.max(Math.abs(lo), Math.abs(hi), 0.1);
    return [-m, m];
  }
  return [0, Math.max(hi, 1e-6)];
}

function fmt(x) {
  const a = Math.abs(x);
  if (a === 0) return '0';
  if (a >= 100) return x.toFixed(0);
  if (a >= 0.01) return String(Number(x.toPrecision(3)));
  return x.toExponential(1);
}

export function installViewFields(app) {
  const { THREE } = app.view3d;
  const st = { field: 'none', data: null, applied: 0, polls: 0, overlay: null, legend: '',
    inflight: false, timer: null, listeners: [], wantEnergy: false };
  app.fields = st;

  // --- the control (in the 3D view's tool bar) and the legend (over the 3D view)
  const select = document.createElement('select');
  select.id = 'field-select';
  select.title = 'Colour the sheet of a run by a field';
  for (const [v, t] of [['none', 'no colour map'], ['strain', 'membrane strain'],
    ['fold_error', 'fold-angle error']]) {
    const o = document.createElement('option'); o.value = v; o.textContent = t; select.append(o);
  }
  const label = document.createElement('label');
  label.append('colour ', select);
  document.getElementById('view3d-tools').append(label);
  const legend = document.createElement('div');
  legend.id = 'field-legend';
  legend.hidden = true;
  legend.innerHTML = '<div class="title"></div><canvas width="180" height="12"></canvas>'
    + '<div class="ticks"><span class="lo"></span><span class="mid"></span><span class="hi">'
    + '</span></div><div class="note"></div>';
  document.getElementById('view3d').append(legend);

  select.addEventListener('change', () => { st.field = select.value; update(); });

  function sheetTriangles() {
    const h = app.sim.hello;
    return h && app.sim.source === 'sim' ? h.triangles : null;
  }

  function removeOverlay() {
    const sheet = app.view3d.sheet();
    if (st.overlay) {
      st.overlay.parent && st.overlay.parent.remove(st.overlay);
      st.overlay.geometry.dispose();
      st.overlay = null;
    }
    if (sheet) sheet.mesh.visible = true;
    legend.hidden = true;
    app.view3d.render();
  }

  // Non-indexed triangles (one colour per triangle): the sheet's triangles, and for the
  // crease field a band on both sides of every crease.
  function overlayGeometry(data) {
    // strain: [i, j, k, -1], one per sheet triangle
    if (st.field === 'strain') return sheetTriangles().map((t) => [t[0], t[1], t[2], -1]);
    const corners = [];
    {
      // [a, b, c, side]: quad a-b towards apex c, drawn as two triangles on the sheet
      data.creases.forEach(([a, b, c, d], n) => {
        for (const apex of [c, d]) if (apex >= 0) corners.push([a, b, apex, n]);
      });
    }
    return corners;
  }

  function fillPositions(geom) {
    const sheet = app.view3d.sheet();
    const P = sheet.positions;
    const pos = geom.getAttribute('position').array;
    let o = 0;
    const at = (i, k) => P[3 * i + k];
    for (const [i, j, k, n] of geom.userData.corners) {
      if (n < 0) {
        for (const v of [i, j, k]) for (let c = 0; c < 3; c++) pos[o++] = at(v, c);
      } else {
        // a band along a-b, RIBBON of the way to the apex: (a, b, b'), (a, b', a')
        const pa = [0, 1, 2].map((c) => at(i, c)), pb = [0, 1, 2].map((c) => at(j, c));
        const pc = [0, 1, 2].map((c) => at(k, c));
        const a2 = pa.map((x, c) => x + RIBBON * (pc[c] - x));
        const b2 = pb.map((x, c) => x + RIBBON * (pc[c] - x));
        for (const p of [pa, pb, b2, pa, b2, a2]) for (let c = 0; c < 3; c++) pos[o++] = p[c];
      }
    }
    geom.getAttribute('position').needsUpdate = true;
    geom.computeVertexNormals();
    geom.computeBoundingSphere();
  }

  function apply() {
    const data = st.data;
    const sheet = app.view3d.sheet();
    if (st.field === 'none' || !data || !data.available || !sheet || !sheetTriangles()) {
      removeOverlay();
      return;
    }
    const corners = overlayGeometry(data);
    const nvert = corners.reduce((s, c) => s + (c[3] < 0 ? 3 : 6), 0);
    let geom = st.overlay && st.overlay.geometry;
    if (!geom || geom.userData.key !== `${st.field}:${corners.length}:${nvert}`) {
      removeOverlay();
      geom = new THREE.BufferGeometry();
      geom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * nvert), 3));
      geom.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * nvert), 3));
      geom.userData = { key: `${st.field}:${corners.length}:${nvert}`, corners };
      // strain replaces the sheet's faces; crease bands lie on the sheet, drawn in front
      const front = st.field === 'fold_error';
      const mat = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide,
        polygonOffset: true, polygonOffsetFactor: front ? -1 : 1, polygonOffsetUnits: front ? -4 : 1 });
      st.overlay = new THREE.Mesh(geom, mat);
      st.overlay.name = 'field-overlay';
    }
    if (!st.overlay.parent) app.view3d.sheetGroup.add(st.overlay);
    sheet.mesh.visible = st.field !== 'strain';
    const range = displayRange(st.field, data);
    const col = geom.getAttribute('color').array;
    let o = 0;
    for (const [, , , n] of corners) {
      let rgb;
      if (n < 0) {
        rgb = colourFor('strain', data.strain[o / 9], range);
        for (let v = 0; v < 3; v++) col.set(rgb, o + 3 * v);
        o += 9;
      } else {
        rgb = colourFor('fold_error', data.fold_error[n], range);
        for (let v = 0; v < 6; v++) col.set(rgb, o + 3 * v);
        o += 18;
      }
    }
    geom.getAttribute('color').needsUpdate = true;
    fillPositions(geom);
    drawLegend(data, range);
    st.applied += 1;
    app.view3d.render();
  }

  function drawLegend(data, range) {
    const info = data.info[st.field];
    const s = info.scale;
    legend.hidden = false;
    legend.querySelector('.title').textContent = `${info.label} [${info.unit}]`;
    const c = legend.querySelector('canvas');
    const g = c.getContext('2d');
    for (let x = 0; x < c.width; x++) {
      const v = range[0] + (range[1] - range[0]) * (x + 0.5) / c.width;
      const [r, gg, b] = colourFor(st.field, v, range);
      g.fillStyle = `rgb(${Math.round(255 * r)},${Math.round(255 * gg)},${Math.round(255 * b)})`;
      g.fillRect(x, 0, 1, c.height);
    }
    legend.querySelector('.lo').textContent = `${fmt(range[0] * s)} ${info.unit}`;
    legend.querySelector('.mid').textContent = fmt((range[0] + range[1]) / 2 * s);
    legend.querySelector('.hi').textContent = `${fmt(range[1] * s)} ${info.unit}`;
    const [lo, hi] = data.range[st.field];
    let note = `t = ${data.time.toFixed(3)} s, range ${fmt(lo * s)} .. ${fmt(hi * s)} ${info.unit}`;
    if (st.field === 'fold_error') {
      const count = (kind) => data.reference_kind.filter((k) => k === kind).length;
      const nr = count('rigid');
      note += nr ? `; vs the rigid-folding prediction (${nr} creases)` : '';
      const nt = count('target'), nrest = count('rest');
      if (nt || nrest) note += `; vs ${nt} target / ${nrest} rest angles`;
    }
    if (!data.current) note += ' (the design changed since this run started)';
    legend.querySelector('.note').textContent = note;
    st.legend = legend.innerText;
  }

  async function poll() {
    st.timer = null;
    if (st.inflight || app.sim.source !== 'sim') return;
    st.inflight = true;
    try {
      const r = await fetch('/api/run_fields');
      if (r.ok) {
        st.data = await r.json();
        st.polls += 1;
        if (app.sim.source === 'sim') apply();
        for (const f of st.listeners) f(st.data);
      }
    } catch (e) { /* the next poll tries again */ } finally {
      st.inflight = false;
    }
    schedule();
  }

  function wanted() { return st.field !== 'none' || st.wantEnergy; }
  function schedule() {
    if (st.timer === null && wanted() && app.sim.source === 'sim') st.timer = setTimeout(poll, POLL_MS);
  }
  function update() {
    if (st.field === 'none') removeOverlay(); else if (st.data) apply();
    if (wanted()) { clearTimeout(st.timer); st.timer = null; poll(); }
  }
  // other modules (the plots) ask for the same data: onFields(callback), wantEnergy(bool)
  st.onFields = (f) => st.listeners.push(f);
  st.setWantEnergy = (on) => { st.wantEnergy = on; if (on) update(); };

  window.addEventListener('origami:hello', () => { st.data = null; removeOverlay(); update(); });
  window.addEventListener('origami:simdrop', () => { st.data = null; removeOverlay(); });
  // the sheet was rebuilt (its group cleared): the overlay goes back on
  window.addEventListener('origami:sheet', () => {
    if (st.overlay) { st.overlay.geometry.dispose(); st.overlay = null; }
    if (app.sim.source === 'sim' && st.data) apply();
  });
  window.addEventListener('origami:frame', () => {
    if (st.overlay && st.overlay.parent && app.view3d.sheet()) {
      fillPositions(st.overlay.geometry);
      app.view3d.render();
    }
    schedule();
  });
}
