"""The recorded output of a batch run: :class:`SimResult`, its file set, :func:`read_results`.

Output set: :meth:`SimResult.save` first removes ``manifest.json``, then writes the files,
then writes ``manifest.json`` (names, sizes and SHA-256 of the set) last; a run killed in
between leaves no manifest, and :func:`read_results` refuses a folder whose manifest is
missing or does not match its files.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

from origami.atomic import atomic_output
from origami.errors import OrigamiError

__all__ = ["SimResult", "read_results"]

_MANIFEST = "manifest.json"


@dataclasses.dataclass(eq=False)
class SimResult:
    """Recorded time series of a run and its summary.

    ``data`` maps names to arrays with the sample axis first: ``time (S,)``, ``positions
    (S, V, 3)``, ``fold_angles (S, N)`` (rad, unwrapped), ``strain (S, E)``, ``flatness
    (S, F)``, ``contact_objects (S, n_obj, 3)`` (and its parts from the sheet and from the
    ground, ``contact_objects_sheet``/``contact_objects_ground``), ``contact_ground (S, 3)``,
    ``ncon (S,)``,
    ``kinetic``/``potential``/``fold_energy (S,)``, ``object_pos (S, n_obj, 3)``,
    ``object_quat (S, n_obj, 4)``, ``ctrl``/``actuator_force (S, nu)``; plus the index arrays
    ``fold_edges``, ``fold_source_edges``, ``edges``, ``triangles``.

    ``simulation`` is the :class:`~origami.sim.simulation.Simulation` that ran it (in its
    final state; ``None`` when not given): ``origami simulate`` renders the final image with
    it instead of building the model again.  It is not saved.
    """

    data: dict
    summary: dict
    simulation: object = dataclasses.field(default=None, repr=False)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]

    def save(self, directory: str | os.PathLike) -> dict:
        """Write ``results.npz``, ``summary.json``, ``fold_angles.csv`` and, last,
        ``manifest.json`` into ``directory`` (created if needed; each file written to a
        temporary file and renamed).

        The old ``manifest.json`` is removed first, so a run killed half-way leaves a folder
        without a manifest (or with files that do not match it): :func:`read_results`
        refuses both.  Files of an older run that this one does not write are removed.

        Returns ``{kind: path}``.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        (out / _MANIFEST).unlink(missing_ok=True)
        paths = {}

        def atomic(name, write):
            with atomic_output(out / name) as tmp:
                write(str(tmp))
            paths[name] = str(out / name)

        def write_npz(tmp):
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, **self.data)

        atomic("results.npz", write_npz)
        atomic("summary.json", lambda tmp: Path(tmp).write_text(
            _json_text(self.summary), encoding="utf-8"))
        if "fold_angles" in self.data:
            src = self.data["fold_source_edges"]
            head = "time," + ",".join(f"edge{int(e)}_deg" for e in src)
            rows = np.column_stack([self.data["time"], np.degrees(self.data["fold_angles"])])
            atomic("fold_angles.csv", lambda tmp: np.savetxt(
                tmp, rows, delimiter=",", header=head, comments="", fmt="%.9g"))
        else:
            (out / "fold_angles.csv").unlink(missing_ok=True)
        files = {name: {"bytes": Path(p).stat().st_size, "sha256": _sha256(p)}
                 for name, p in paths.items()}
        atomic(_MANIFEST, lambda tmp: Path(tmp).write_text(
            _json_text({"complete": True, "files": files}), encoding="utf-8"))
        return paths


def _sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _json_safe(x):
    """``x`` with every non-finite float replaced by None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    if isinstance(x, float | np.floating) and not math.isfinite(float(x)):
        return None
    if isinstance(x, np.floating):
        return float(x)
    if isinstance(x, np.integer):
        return int(x)
    return x


def _json_text(doc) -> str:
    """Strict JSON (never a bare NaN/Infinity), indented, newline-terminated."""
    return json.dumps(_json_safe(doc), indent=2, allow_nan=False) + "\n"


def read_results(directory: str | os.PathLike) -> tuple[dict, dict]:
    """The ``(data, summary)`` of a folder written by :meth:`SimResult.save`.

    Raises
    ------
    OrigamiError
        No ``manifest.json`` (the run that wrote the folder did not finish), or a file
        missing or different from what the manifest records (a mixed set of two runs).

    Examples
    --------
    >>> import tempfile
    >>> from origami.sim.run import simulate
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> res = simulate(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...     "joints": [{"vertices": [0, 2], "type": "pinned"}], "sim": {"duration": 0.1}}))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = res.save(tmp)
    ...     data, summary = read_results(tmp)
    >>> summary["steps"], data["positions"].shape[1:]
    (50, (4, 3))
    """
    out = Path(directory)
    man = out / _MANIFEST
    if not man.is_file():
        raise OrigamiError(f"{out}: no {_MANIFEST}: the run that wrote this folder did not "
                           "finish (or it predates manifests); run it again")
    from origami.documents import read_document

    files = read_document(man).get("files", {})
    for name, meta in files.items():
        p = out / name
        if not p.is_file() or p.stat().st_size != meta.get("bytes") or (
                _sha256(p) != meta.get("sha256")):
            raise OrigamiError(f"{p}: missing or not the file {_MANIFEST} records (a mixed "
                               "set of outputs from two runs); run it again")
    with np.load(out / "results.npz") as z:
        data = {k: z[k] for k in z.files}
    return data, read_document(out / "summary.json")
