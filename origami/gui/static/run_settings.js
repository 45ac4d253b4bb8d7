// guifold: actuator signals, run duration and timestep, live real-time factor (issue 14 item 9).
// The signal types and their parameters come from the scene schema's declaration
// (GET /api/signals, origami.sim.scene.signals.SIGNAL_PARAMS): nothing is re-declared here.
// A signal is set with op set_actuator {signal}; duration and timestep with op set_scene
// {key: "sim"}; the scene loader checks the values and its message names the key.

let hooks = null;
let types = {};
const run = { rtf: null, rtfUpdates: 0, simTime: null };
const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function asTable(sig) {
  if (sig === undefined || sig === null) return { type: 'constant', value: 0 };
  if (typeof sig === 'number') return { type: 'constant', value: sig };
  return sig;
}

function fieldInput(prefix, p, value) {
  const id = `${prefix}-${p.key}`;
  const title = `${p.doc}${p.unit ? ` (${p.unit})` : ''}${p.required ? ', required' : ''}`;
  if (p.kind === 'choice') {
    const s = el('select', { id, 'data-key': p.key, title },
      ...p.choices.map((c) => el('option', { value: c, text: c })));
    s.value = value ?? p.default ?? p.choices[0];
    return s;
  }
  const inp = el('input', { id, 'data-key': p.key, title, size: p.kind === 'vector' ? 14 : 6,
    type: p.kind === 'vector' ? 'text' : 'number', step: 'any',
    placeholder: p.kind === 'vector' ? 'comma-separated' : (p.default ?? '') });
  if (value !== undefined && value !== null) inp.value = Array.isArray(value) ? value.join(', ') : value;
  return inp;
}

function readFields(box, kind) {
  const out = { type: kind };
  for (const p of types[kind]) {
    const inp = box.querySelector(`[data-key="${p.key}"]`);
    const raw = inp.value.trim();
    if (raw === '') continue;  // absent: the scene's default (or its "required" message)
    if (p.kind === 'choice') out[p.key] = raw;
    else if (p.kind === 'vector') out[p.key] = raw.split(/[,\s]+/).filter((x) => x).map(Number);
    else out[p.key] = Number(raw);
  }
  return out;
}

function signalEditor(act) {
  const prefix = `sig-${act.id}`;
  const sig = asTable(act.signal);
  const kindSel = el('select', { id: `${prefix}-type`, title: 'signal type' },
    ...Object.keys(types).map((k) => el('option', { value: k, text: k })));
  kindSel.value = types[sig.type] ? sig.type : 'constant';
  const fields = el('span', { class: 'sig-fields' });
  const fill = () => {
    const kind = kindSel.value;
    fields.replaceChildren(...types[kind].flatMap((p) => [` ${p.label.replace(/^(sine|ramp|signal) /, '')}`
      + `${p.unit ? ` (${p.unit})` : ''} `, fieldInput(prefix, p, kind === sig.type ? sig[p.key] : undefined)]));
  };
  kindSel.addEventListener('change', fill);
  fill();
  const set = el('button', { id: `${prefix}-set`, text: 'Set', title: 'Set this actuator\'s signal',
    onclick: () => hooks.edit({ op: 'set_actuator', id: act.id, signal: readFields(fields, kindSel.value) }) });
  return el('div', { class: 'row signal', 'data-actuator': act.name },
    el('b', { text: act.name }), ' ', kindSel, fields, ' ', set);
}

function updateSignals(s) {
  const box = $('signals-panel');
  const key = JSON.stringify(s.actuators.map((a) => [a.id, a.name, a.signal]));
  if (box.dataset.key === key) return;
  box.dataset.key = key;
  if (!s.actuators.length) {
    box.replaceChildren(el('p', { class: 'hint', text: 'no actuators (select a vertex, add a joint and an actuator)' }));
    return;
  }
  box.replaceChildren(...s.actuators.map(signalEditor));
}

function updateRunFields(s) {
  const sim = (s.scene && s.scene.sim) || {};
  for (const [id, k] of [['run-duration', 'duration'], ['run-timestep', 'timestep']]) {
    const inp = $(id);
    if (document.activeElement !== inp) inp.value = sim[k] ?? '';
  }
}

function setRun() {
  const sim = { ...((hooks.app.state.scene && hooks.app.state.scene.sim) || {}) };
  const d = $('run-duration').value.trim(), t = $('run-timestep').value.trim();
  if (d === '') delete sim.duration; else sim.duration = Number(d);
  if (t === '') delete sim.timestep; else sim.timestep = t === 'auto' ? 'auto' : Number(t);
  return hooks.edit({ op: 'set_scene', key: 'sim', value: Object.keys(sim).length ? sim : null });
}

function onMessage(msg) {
  if (msg.type !== 'ctrl' || msg.rtf === undefined) return;
  run.rtf = msg.rtf;
  run.simTime = msg.time;
  run.rtfUpdates += 1;
  const dur = msg.duration ? ` / ${msg.duration} s` : '';
  $('rtf').textContent = `real-time factor ${msg.rtf.toFixed(2)}  (t = ${msg.time.toFixed(2)} s${dur})`;
  $('rtf').classList.toggle('slow', msg.rtf < 0.5);
  if (msg.duration && msg.time >= msg.duration - 1e-9 && !run.atEnd) {
    run.atEnd = true;  // the server paused the run at the duration
    hooks.setSimStatus({ state: 'paused', error: null });
    $('rtf').textContent += ' - paused at the duration (Reset to run again)';
  } else if (!msg.duration || msg.time < msg.duration - 1e-9) run.atEnd = false;
}

export async function initRunSettings(h) {
  hooks = h;
  hooks.app.run = run;
  types = (await hooks.api('/api/signals')).types;
  // run settings and the RTF readout, beside the Run buttons
  const controls = $('sim-controls');
  controls.append(
    el('label', { title: 'simulated time of the run (s); the run pauses there (empty: runs on)' },
      ' duration ', el('input', { id: 'run-duration', type: 'number', step: 'any', min: 0, size: 5, placeholder: 'on' }), ' s'),
    el('label', { title: 'timestep (s), or auto (derived from the sheet)' },
      ' dt ', el('input', { id: 'run-timestep', type: 'text', size: 6, placeholder: 'auto' })),
    el('button', { id: 'btn-run-settings', text: 'Set', title: 'Set duration and timestep', onclick: setRun }),
    el('span', { id: 'rtf', class: 'hint', title: 'simulated seconds per wall-clock second', text: 'real-time factor -' }));
  // signal editors: one per actuator, in the side panel before the DOF readout
  const dofHead = [...document.querySelectorAll('#panel h3')].find((x) => x.textContent.includes('Degrees'));
  const head = el('h3', { text: 'Actuator signals' });
  const box = el('div', { id: 'signals-panel' });
  dofHead.before(head, box);
  return { onState: (s) => { updateSignals(s); updateRunFields(s); }, onMessage };
}
