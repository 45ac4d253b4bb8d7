// guifold: the fold-percent slider (issue 14 item 8).
// 0-100 % of the pattern's target fold angles (signed by mountain/valley).  Where the sheet
// has a rigid-folding path (computed once on the server, GET /api/fold) moving the slider
// shows the sheet on that path (GET /api/fold/preview, interpolated) and releasing it makes
// that closed state the start shape of the next Run (POST /api/fold/set).  Where there is
// none the slider folds by the simulation: springs rest at the percent and Run folds.
// With several edges selected the slider springs only those edges (op fold_to_targets).
// The page says which (#fold-method).

let hooks = null;
const fold = { state: null, message: '', percent: 0, previews: 0, sets: 0, polling: null,
  revision: -1, inflight: false, queued: null };

const $ = (id) => document.getElementById(id);

function angleParam() {
  const v = $('fold-angle').value.trim();
  return v === '' ? '' : `&angle=${encodeURIComponent(v)}`;
}

function showStatus(st) {
  fold.state = st.state;
  fold.message = st.message;
  const el = $('fold-method');
  const projected = st.projection ? '; pattern projected onto flat-foldability first '
    + `(vertices moved by at most ${Number(st.projection.moved).toPrecision(2)})` : '';
  el.textContent = st.state === 'rigid' ? `rigid folding path (reaches ${st.reached} %)${projected}`
    : st.state === 'computing' ? 'computing the rigid folding path...'
      : 'by the simulation (no rigid path; springs, then Run)';
  el.title = st.message || '';
  el.dataset.state = st.state;
}

// Status polls bypass the page's api() (they are not edits: app.pending stays 0, and a
// refused poll does not overwrite the message line); one poll at a time.
async function quietGet(path) {
  const r = await fetch(path);
  const data = await r.json();
  if (!r.ok) throw new Error(data.error || String(r.status));
  return data;
}

async function refreshStatus() {
  if (fold.refreshing) { fold.again = true; return; }
  if (!hooks.app.state || !hooks.app.state.faces.length) {
    showStatus({ state: 'none', message: 'define faces first' });
    $('fold-method').textContent = 'define faces first';
    return;
  }
  fold.refreshing = true;
  clearTimeout(fold.polling);
  let computing = false;
  try {
    const st = await quietGet(`/api/fold?wait=0.2${angleParam()}`);
    showStatus(st);
    computing = st.state === 'computing';
  } catch (e) {
    showStatus({ state: 'none', message: String(e.message || e) });
  } finally {
    fold.refreshing = false;
    if (fold.again) { fold.again = false; refreshStatus(); }
    else if (computing) fold.polling = setTimeout(refreshStatus, 400);
  }
}

// the design changed: the path may be another one.  It is looked for when the user
// reaches for the slider (pointer down, focus, a key) or changes the M/V angle, not on
// every edit: on a shared machine its computation would compete with the edits and the
// DOF count for the CPU.
function onState(s) {
  if (s.revision === fold.revision) return;
  fold.revision = s.revision;
  const el = $('fold-method');
  el.dataset.state = 'pending';
  el.textContent = s.faces.length ? 'rigid folding path: looked for when you move the slider'
    : 'define faces first';
}

async function preview(percent) {
  if (fold.inflight) { fold.queued = percent; return; }
  fold.inflight = true;
  try {
    const r = await quietGet(`/api/fold/preview?percent=${percent}${angleParam()}`);
    showStatus(r);
    if (r.state === 'rigid' && hooks.app.sim.source === 'design') {
      const mesh = hooks.designMesh();
      const pos = hooks.app.sheetPositions();
      if (mesh && pos) {
        const out = Float32Array.from(pos);
        // preview coordinates are the sheet's vertices, first in the 3D mesh's order
        r.coords.forEach((p, i) => out.set(p, 3 * i));
        hooks.updateSheetPositions(out);
        fold.previews += 1;
        fold.previewPercent = percent;
      }
    }
  } catch (e) { /* shown */ } finally {
    fold.inflight = false;
    if (fold.queued !== null) { const q = fold.queued; fold.queued = null; preview(q); }
  }
}

async function setPercent(percent) {
  const sel = hooks.app.selection.edges;
  if (sel.length > 1) { await hooks.foldToTargets(); return; }
  const body = { percent };
  const a = $('fold-angle').value.trim();
  if (a !== '') body.angle = Number(a);
  const k = $('fold-k').value.trim();
  if (k !== '') body.stiffness = Number(k);
  try {
    const r = await hooks.api('/api/fold/set', body);
    fold.sets += 1;
    hooks.setState(r.state);
    fold.revision = r.state.revision;
    showStatus(r.fold);
    hooks.showMessage(r.result.method === 'rigid'
      ? `start shape: ${percent} % along the rigid folding path (closure residual ${r.result.residual.toExponential(1)} rad); Run starts from it`
      : `no rigid folding path: springs rest at ${percent} % of the targets; Run folds the sheet`, 'notice');
  } catch (e) { /* shown */ }
}

export function initFoldSlider(h) {
  hooks = h;
  hooks.app.fold = fold;
  const slider = $('fold-percent');
  const head = $('fold-targets').querySelector('b');
  head.textContent = 'fold the sheet';
  if (head.nextSibling && head.nextSibling.nodeType === Node.TEXT_NODE) {
    head.nextSibling.textContent = ' (rigid path, else springs and Run)';
  }
  slider.value = 0;
  $('fold-percent-value').textContent = '0';
  slider.title = 'Fold the sheet to this percent of its target angles (mountain -, valley +): '
    + 'along its rigid folding path when it has one, else by the simulation (springs, then '
    + 'Run). Releasing it sets the start shape of the next Run. With several edges '
    + 'selected: springs on those edges only.';
  const status = document.createElement('span');
  status.id = 'fold-method';
  status.className = 'hint';
  status.style.display = 'block';
  slider.parentElement.after(status);
  let last = 0, timer = null;
  slider.addEventListener('input', () => {
    const p = Number(slider.value);
    $('fold-percent-value').textContent = String(p);
    fold.percent = p;
    if (hooks.app.selection.edges.length > 1) return;
    clearTimeout(timer);
    if (performance.now() - last > 50) { last = performance.now(); preview(p); }
    else timer = setTimeout(() => { last = performance.now(); preview(p); }, 50);
  });
  slider.addEventListener('change', () => setPercent(Number(slider.value)));
  for (const ev of ['pointerdown', 'focus', 'keydown']) {
    slider.addEventListener(ev, () => { if ($('fold-method').dataset.state === 'pending') refreshStatus(); });
  }
  $('fold-angle').addEventListener('change', refreshStatus);
  return { onState };
}
