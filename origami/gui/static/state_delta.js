// guiperf (issue 14 item 7): merge an edit reply's delta into the page state.
// The server sends only what changed since the revision the page has (origami.gui.delta):
// {base, set: {key: value}, records: {key: {changed: [records], removed: [ids]}}, dropped?}.
// Same rule as origami.gui.delta.apply_delta; unchanged values keep their identity, so the
// page can tell that e.g. the 3D preview (derived) did not change and skip rebuilding it.
export function mergeState(old, delta) {
  if (!old || delta.base !== old.revision) return null;
  const s = { ...old, ...delta.set };
  for (const k of delta.dropped || []) delete s[k];
  for (const [key, change] of Object.entries(delta.records)) {
    const recs = new Map(old[key].map((r) => [r.id, r]));
    for (const id of change.removed) recs.delete(id);
    let added = false;
    for (const r of change.changed) {
      if (!recs.has(r.id)) added = true;
      recs.set(r.id, r);
    }
    const list = [...recs.values()];
    if (added) list.sort((a, b) => a.id - b.id);
    s[key] = list;
  }
  return s;
}
