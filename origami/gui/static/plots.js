// Plots of a run's recorded values over time (issue 14 item 10): fold angles and object /
// sheet height from the frames the page receives, energies from GET /api/run_fields.  A small
// canvas plot, no plotting library.  Page state for tests: app.plots.

const MAX_SAMPLES = 1500;      // then every other sample is dropped (the whole run is kept)
const MAX_LINES = 8;           // fold angles drawn (the first creases of the fold table)
const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b',
  '#e377c2'];

const KINDS = {
  folds: { label: 'fold angles', unit: 'deg' },
  height: { label: 'height (z)', unit: 'm' },
  energy: { label: 'energy', unit: 'J' },
};

export function installPlots(app) {
  const st = { kind: 'folds', t: [], series: {}, drawn: 0, names: [], energyT: [],
    energy: {} };
  app.plots = st;

  const box = document.createElement('div');
  box.id = 'plots';
  const select = document.createElement('select');
  select.id = 'plot-select';
  for (const [k, v] of Object.entries(KINDS)) {
    const o = document.createElement('option'); o.value = k; o.textContent = v.label; select.append(o);
  }
  const canvas = document.createElement('canvas');
  canvas.id = 'plot-canvas';
  const keyLine = document.createElement('div');
  keyLine.className = 'plot-key';
  const head = document.createElement('div');
  head.className = 'plot-head';
  head.append('plot ', select, keyLine);
  box.append(head, canvas);
  document.getElementById('right').append(box);

  select.addEventListener('change', () => {
    st.kind = select.value;
    if (app.fields) app.fields.setWantEnergy(st.kind === 'energy');
    draw();
  });

  function clear() {
    st.t = []; st.series = {}; st.energyT = []; st.energy = {};
    draw();
  }

  function thin(arr) { return arr.filter((_, i) => i % 2 === 0); }
  function push(t, values) {
    if (st.t.length && t < st.t[st.t.length - 1]) clear();   // a reset: a new time line
    st.t.push(t);
    for (const [name, v] of Object.entries(values)) {
      if (!st.series[name]) st.series[name] = new Array(st.t.length - 1).fill(null);
      st.series[name].push(v);
    }
    for (const name of Object.keys(st.series)) {
      if (st.series[name].length < st.t.length) st.series[name].push(null);
    }
    if (st.t.length > MAX_SAMPLES) {
      st.t = thin(st.t);
      for (const k of Object.keys(st.series)) st.series[k] = thin(st.series[k]);
    }
  }

  window.addEventListener('origami:hello', clear);
  window.addEventListener('origami:simdrop', clear);
  window.addEventListener('origami:frame', (ev) => {
    const f = ev.detail;
    const hello = app.sim.hello;
    const values = {};
    const nf = Math.min(f.folds.length, MAX_LINES);
    for (let k = 0; k < nf; k++) {
      const e = hello && hello.fold_edges[k];
      values[`fold:${e !== undefined && e >= 0 ? `edge ${e}` : `#${k}`}`] = f.folds[k];
    }
    let top = -Infinity;
    for (let i = 2; i < f.positions.length; i += 3) top = Math.max(top, f.positions[i]);
    if (Number.isFinite(top)) values['height:sheet top'] = top;
    const objs = (hello && hello.objects) || [];
    for (let k = 0; k < f.no; k++) {
      values[`height:${(objs[k] && objs[k].name) || `object ${k}`}`] = f.objects[7 * k + 2];
    }
    push(f.time, values);
    schedule();
  });
  // energies come with the fields (kinetic, fold springs; MuJoCo's potential if recorded)
  if (app.fields) {
    app.fields.onFields((d) => {
      if (!d.available || d.energy_time === null) return;
      if (st.energyT.length && d.energy_time < st.energyT[st.energyT.length - 1]) {
        st.energyT = []; st.energy = {};
      }
      st.energyT.push(d.energy_time);
      for (const [k, v] of Object.entries(d.energy)) (st.energy[k] = st.energy[k] || []).push(v);
      if (st.energyT.length > MAX_SAMPLES) {
        st.energyT = thin(st.energyT);
        for (const k of Object.keys(st.energy)) st.energy[k] = thin(st.energy[k]);
      }
      schedule();
    });
  }

  let pending = false;
  function schedule() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; draw(); });
  }

  function lines() {
    if (st.kind === 'energy') {
      return { t: st.energyT, ys: Object.entries(st.energy).map(([k, v]) => [k, v]) };
    }
    const pre = st.kind === 'folds' ? 'fold:' : 'height:';
    return { t: st.t, ys: Object.entries(st.series).filter(([k]) => k.startsWith(pre))
      .map(([k, v]) => [k.slice(pre.length), v]) };
  }

  function draw() {
    const r = canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    if (r.width < 2) return;
    canvas.width = Math.round(r.width * dpr);
    canvas.height = Math.round(r.height * dpr);
    const g = canvas.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, r.width, r.height);
    const { t, ys } = lines();
    st.names = ys.map(([k]) => k);
    keyLine.replaceChildren(...ys.map(([k], i) => {
      const s = document.createElement('span');
      s.style.color = COLORS[i % COLORS.length];
      s.textContent = k;
      return s;
    }));
    const L = 52, R = 6, T = 6, B = 18;
    const w = r.width - L - R, h = r.height - T - B;
    g.strokeStyle = '#999'; g.lineWidth = 1;
    g.strokeRect(L, T, w, h);
    g.fillStyle = '#555'; g.font = '10px sans-serif';
    if (t.length < 2) {
      g.fillText('no run recorded yet: press Run', L + 8, T + h / 2);
      return;
    }
    let lo = Infinity, hi = -Infinity;
    for (const [, v] of ys) for (const y of v) if (y !== null && Number.isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    if (!Number.isFinite(lo)) return;
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { lo -= 0.5; hi += 0.5; }
    const pad = 0.05 * (hi - lo); lo -= pad; hi += pad;
    const t0 = t[0], t1 = t[t.length - 1] > t0 ? t[t.length - 1] : t0 + 1;
    const X = (x) => L + (x - t0) / (t1 - t0) * w, Y = (y) => T + (hi - y) / (hi - lo) * h;
    const unit = KINDS[st.kind].unit;
    const f = (x) => (Math.abs(x) >= 1e3 || (Math.abs(x) < 1e-2 && x !== 0) ? x.toExponential(1) : x.toFixed(2));
    g.fillText(`${f(hi)} ${unit}`, 2, T + 8);
    g.fillText(`${f(lo)} ${unit}`, 2, T + h);
    g.fillText(`${t0.toFixed(2)} s`, L, T + h + 13);
    g.fillText(`${t1.toFixed(2)} s`, L + w - 34, T + h + 13);
    if (lo < 0 && hi > 0) {
      g.strokeStyle = '#ddd'; g.beginPath(); g.moveTo(L, Y(0)); g.lineTo(L + w, Y(0)); g.stroke();
    }
    ys.forEach(([, v], i) => {
      g.strokeStyle = COLORS[i % COLORS.length]; g.lineWidth = 1.5;
      g.beginPath();
      let pen = false;
      for (let k = 0; k < t.length; k++) {
        const y = v[k];
        if (y === null || y === undefined || !Number.isFinite(y)) { pen = false; continue; }
        if (pen) g.lineTo(X(t[k]), Y(y)); else g.moveTo(X(t[k]), Y(y));
        pen = true;
      }
      g.stroke();
    });
    st.drawn += 1;
  }
  window.addEventListener('resize', draw);
  draw();
}
