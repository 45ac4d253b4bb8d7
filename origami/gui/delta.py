"""What changed between two page states: edit replies that carry only the changes.

On a 441-vertex sheet the whole page state is about 200 KB of JSON (vertices, edges, faces
and the triangulated 3D preview); an edit changes a few records of it.  The reply to an
edit therefore carries :func:`state_delta` of the state the page has (named by its
revision) and the new one: the top-level values that differ and, for the record lists
(:data:`RECORD_KEYS`, records with an ``id``), the changed or new records and the removed
ids.  The page merges it (``static/state_delta.js``, the same rule as
:func:`apply_delta`); an unchanged preview (``derived``) is not sent at all.

Examples
--------
>>> old = {"revision": 1, "name": "a", "vertices": [{"id": 0, "x": 0}, {"id": 1, "x": 1}]}
>>> new = {"revision": 2, "name": "a", "vertices": [{"id": 1, "x": 5}, {"id": 2, "x": 2}]}
>>> d = state_delta(old, new)
>>> d["set"], d["records"]["vertices"]
({'revision': 2}, {'changed': [{'id': 1, 'x': 5}, {'id': 2, 'x': 2}], 'removed': [0]})
>>> apply_delta(old, d) == new
True
"""

from __future__ import annotations

from typing import Any

__all__ = ["RECORD_KEYS", "apply_delta", "state_delta"]

#: State keys holding lists of records with an ``"id"`` (sorted by id).
RECORD_KEYS = ("vertices", "edges", "faces", "joints", "actuators", "objects")


def state_delta(old: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """The changes that turn page state ``old`` into ``new``.

    Parameters
    ----------
    old, new : dict
        Page states (:meth:`origami.gui.session.GuiSession.state`); neither is changed.

    Returns
    -------
    dict
        ``{"base": old revision, "set": {key: new value}, "records": {key: {"changed":
        [records], "removed": [ids]}}}``: ``set`` holds the top-level values that differ
        (a value that is the very same object in both, such as a cached ``derived``, is
        not compared), ``records`` the record lists that differ.
    """
    out: dict[str, Any] = {"base": old.get("revision"), "set": {}, "records": {}}
    for key, value in new.items():
        prev = old.get(key, _MISSING)
        if value is prev:
            continue
        if key in RECORD_KEYS and isinstance(prev, list):
            before = {r["id"]: r for r in prev}
            # records built once per document are the same objects: no need to compare
            changed = [r for r in value
                       if (b := before.get(r["id"], _MISSING)) is not r and b != r]
            ids = {r["id"] for r in value}
            removed = [i for i in before if i not in ids]
            if changed or removed:
                out["records"][key] = {"changed": changed, "removed": removed}
        elif prev != value:
            out["set"][key] = value
    dropped = [k for k in old if k not in new]
    if dropped:
        out["dropped"] = dropped
    return out


def apply_delta(old: dict[str, Any], delta: dict[str, Any]) -> dict[str, Any]:
    """The state ``delta`` makes of ``old`` (what the page does; ``old`` is not changed).

    Raises
    ------
    ValueError
        When ``delta`` was made against another revision than ``old``'s.
    """
    if delta.get("base") != old.get("revision"):
        raise ValueError(f"delta made against revision {delta.get('base')}, the state is at "
                         f"revision {old.get('revision')}")
    out = {k: v for k, v in old.items() if k not in delta.get("dropped", ())}
    out.update(delta["set"])
    for key, change in delta["records"].items():
        recs = {r["id"]: r for r in old[key]}
        for i in change["removed"]:
            recs.pop(i, None)
        for r in change["changed"]:
            recs[r["id"]] = r
        out[key] = [recs[i] for i in sorted(recs)]
    return out


_MISSING = object()
