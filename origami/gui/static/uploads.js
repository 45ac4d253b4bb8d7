// Files from this computer (issue 14 item 11): a file picker and drag and drop.  Each file is
// uploaded (POST /api/upload), copied by the server into the start folder and opened from
// there; a scene's pattern file dropped with it is copied first.  An SVG opened in pixels
// gets a unit bar: 1 px = 1 mm, 1 px = 1/96 in, a target width, or keep (POST
// /api/open_scaled).  Page state for tests: app.uploads.

const SCENE_RE = /\.(scene\.json|toml)$/i;

export function installUploads(app) {
  const st = { uploaded: [], lastResult: null, svg: null };
  app.uploads = st;

  // --- picker: a button beside Open and a hidden file input
  const input = document.createElement('input');
  input.type = 'file';
  input.id = 'file-upload';
  input.multiple = true;
  input.accept = '.fold,.svg,.json,.toml';
  input.hidden = true;
  const button = document.createElement('button');
  button.id = 'btn-upload';
  button.textContent = 'Upload\u2026';
  button.title = 'Open a file from this computer (copied into the start folder); or drop '
    + 'files on the page';
  document.getElementById('btn-open').after(button, input);
  button.addEventListener('click', () => input.click());
  input.addEventListener('change', async () => {
    await uploadFiles([...input.files]);
    input.value = '';
  });

  // --- drag and drop anywhere on the page
  let depth = 0;
  const hasFiles = (ev) => ev.dataTransfer && [...ev.dataTransfer.types].includes('Files');
  window.addEventListener('dragenter', (ev) => {
    if (!hasFiles(ev)) return;
    depth += 1;
    document.body.classList.add('drop-target');
  });
  window.addEventListener('dragleave', () => {
    depth = Math.max(0, depth - 1);
    if (!depth) document.body.classList.remove('drop-target');
  });
  window.addEventListener('dragover', (ev) => { if (hasFiles(ev)) ev.preventDefault(); });
  window.addEventListener('drop', (ev) => {
    if (!ev.dataTransfer || !ev.dataTransfer.files.length) return;
    ev.preventDefault();
    depth = 0;
    document.body.classList.remove('drop-target');
    uploadFiles([...ev.dataTransfer.files]);
  });

  async function post(file, open) {
    app.pending += 1;
    try {
      const q = new URLSearchParams({ name: file.name, open: open ? '1' : '0' });
      const r = await fetch(`/api/upload?${q}`, { method: 'POST', body: file,
        headers: { 'Content-Type': 'application/octet-stream' } });
      const data = await r.json();
      if (!r.ok) { app.showMessage(data.error || `${r.status} ${r.statusText}`, 'error'); return null; }
      return data;
    } catch (e) {
      app.showMessage(`upload of ${file.name} failed: ${e}`, 'error');
      return null;
    } finally {
      app.pending -= 1;
    }
  }

  // The last scene (else the last file) is opened; the others are only copied.
  async function uploadFiles(files) {
    if (!files.length) return;
    const order = [...files.filter((f) => !SCENE_RE.test(f.name)),
      ...files.filter((f) => SCENE_RE.test(f.name))];
    let reply = null;
    for (const [i, f] of order.entries()) {
      const last = i === order.length - 1;
      const r = await post(f, last);
      if (!r) return;
      st.uploaded.push(r.result.path);
      if (last) reply = r;
    }
    st.lastResult = reply.result;
    const copied = reply.result.renamed ? ` as ${reply.result.path} (the name was taken)` : '';
    app.opened({ result: reply.result.opened, state: reply.state });
    app.showMessage(`copied ${order.map((f) => f.name).join(', ')} into the start folder${copied}`
      + ` and opened it. ${reply.result.opened.notices.join(' ')}`, 'notice');
    app.loadFileList();
  }
  st.uploadFiles = uploadFiles;

  // --- units of a pixel SVG
  const bar = document.createElement('div');
  bar.id = 'svg-units';
  bar.hidden = true;
  document.getElementById('canvas2d').before(bar);

  function hideBar() { bar.hidden = true; st.svg = null; }
  async function rescale(body) {
    app.pending += 1;
    try {
      const r = await fetch('/api/open_scaled', { method: 'POST',
        headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ path: st.svg.path, revision: st.svg.revision, ...body }) });
      const data = await r.json();
      if (!r.ok) { app.showMessage(data.error, 'error'); return; }
      const path = st.svg.path;
      hideBar();
      app.opened({ result: { ...data.result, notices: data.result.notices }, state: data.state },
        { units: false });
      app.showMessage(`opened ${path} at ${data.result.width.toPrecision(4)} x `
        + `${data.result.height.toPrecision(4)} m (${data.result.factor.toPrecision(4)} m per `
        + 'SVG unit)', 'notice');
    } finally {
      app.pending -= 1;
    }
  }

  function showBar(result, state) {
    const xs = state.vertices.map((v) => v.x), ys = state.vertices.map((v) => v.y);
    if (!xs.length) return;
    const w = Math.max(...xs) - Math.min(...xs), h = Math.max(...ys) - Math.min(...ys);
    st.svg = { path: result.path, revision: state.revision, width: w, height: h };
    const mk = (id, text, title, body) => {
      const b = document.createElement('button');
      b.id = id; b.textContent = text; b.title = title;
      b.addEventListener('click', () => rescale(body));
      return b;
    };
    const width = document.createElement('input');
    width.id = 'svg-width'; width.type = 'number'; width.step = 'any'; width.min = '0';
    width.placeholder = 'width';
    const apply = document.createElement('button');
    apply.id = 'svg-width-apply'; apply.textContent = 'm wide';
    apply.addEventListener('click', () => {
      const v = Number(width.value);
      if (!width.value || !Number.isFinite(v)) { app.showMessage('type the width in metres', 'error'); return; }
      rescale({ width: v });
    });
    const keep = document.createElement('button');
    keep.id = 'svg-keep'; keep.textContent = 'keep'; keep.title = 'Keep the SVG units as metres';
    keep.addEventListener('click', hideBar);
    bar.replaceChildren(
      `${result.path} is ${w.toPrecision(4)} x ${h.toPrecision(4)} SVG units (pixels), read as `
      + 'metres under SI gravity and material. Scale it: ',
      mk('svg-px-mm', '1 px = 1 mm', `${(w / 1000).toPrecision(3)} m wide`, { unit: 'px_mm' }),
      mk('svg-css', '1 px = 1/96 in', `${(w * 0.0254 / 96).toPrecision(3)} m wide`, { unit: 'css' }),
      ' or ', width, apply, keep);
    bar.hidden = false;
  }

  // after any open (Open button, upload): an SVG gets the unit bar
  window.addEventListener('origami:opened', (ev) => {
    const { reply, options } = ev.detail;
    const r = reply.result;
    if (options && options.units === false) return;
    if (r && r.kind === 'pattern' && /\.svg$/i.test(r.path)) showBar(r, reply.state);
    else hideBar();
  });
}
