// guifold: the 3D camera (issue 14 item 12): Reset view (the default direction, fitted to
// the sheet) and refitting as the design grows (a sheet that no longer fits the view it was
// fitted to is fitted again, keeping the direction the user orbited to).

let hooks = null;
const cam = { fitted: null, refits: 0, resets: 0 };

function bounds(coords) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of coords) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  return { lo, hi, size: Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-6) };
}

// fit the camera distance and target to coords, keeping the current view direction
function fitKeepDirection(coords) {
  const { lo, hi, size } = bounds(coords);
  const { camera, controls } = hooks;
  const center = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
  const dir = camera.position.clone().sub(controls.target);
  const len = dir.length() || 1;
  const dist = 3.5 * size;  // the distance fit3d uses: |(1.7, -2.5, 1.9)| x size
  controls.target.set(...center);
  camera.position.set(center[0] + dir.x / len * dist, center[1] + dir.y / len * dist,
    center[2] + dir.z / len * dist);
  camera.near = size * 1e-3; camera.far = size * 100;
  camera.updateProjectionMatrix();
  controls.update();
  hooks.requestRender();
}

// the growth test looks at the 2D drawing (vertices added, a bigger pattern), not at the
// 3D start shape: dragging a vertex up or folding the sheet does not move the camera
function drawing(s) { return s.vertices.map((v) => [v.x, v.y, 0]); }
function remember(s) { cam.fitted = s && s.vertices.length ? bounds(drawing(s)) : null; }

function onState(s) {
  const mesh = s.derived && s.derived.mesh;
  if (!mesh || !mesh.coords.length || !s.vertices.length || hooks.app.sim.source !== 'design') return;
  const b = bounds(drawing(s));
  const f = cam.fitted;
  if (f === null) { remember(s); return; }
  // grown out of the fitted drawing by more than 5 % of its size, or shrunk under a third
  const tol = 0.05 * f.size;
  const out = [0, 1].some((k) => b.lo[k] < f.lo[k] - tol || b.hi[k] > f.hi[k] + tol);
  if (out || b.size < f.size / 3) {
    fitKeepDirection(mesh.coords);
    remember(s);
    cam.refits += 1;
  }
}

function resetView() {
  const coords = hooks.currentCoords();
  if (!coords || !coords.length) return;
  hooks.camera.up.set(0, 0, 1);
  hooks.fit3d(coords);  // the default direction
  remember(hooks.app.state);
  cam.resets += 1;
}

export function initCamera(h) {
  hooks = h;
  hooks.app.camera = cam;
  cam.position = () => hooks.camera.position.toArray();
  cam.target = () => hooks.controls.target.toArray();
  const btn = document.createElement('button');
  btn.id = 'btn-reset-view';
  btn.textContent = 'Reset view';
  btn.title = 'Back to the default view of the sheet (direction and zoom)';
  btn.addEventListener('click', resetView);
  document.getElementById('btn-fit3d').after(btn);
  document.getElementById('btn-fit3d').title = 'Fit the sheet in the 3D view, keeping the view direction';
  return { onState, fit: (coords) => { fitKeepDirection(coords); remember(hooks.app.state); } };
}
