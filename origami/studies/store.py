"""The results folder of a study: one file per run, written atomically, and the table.

Layout of ``OUT/``::

    study.json          the study (with its fingerprint)
    runs/<id>.json      one finished run: parameters, status, error, metrics (the row)
    runs/<id>.npz       its recording (when the study records)
    results.csv         the tidy table: one row per run, in design order
    results.parquet     the same table, when pyarrow is installed

A run counts as finished when its ``.json`` holds its row; the recording is renamed into
place before it, and every file goes through a temporary file, ``fsync`` and
:func:`os.replace` (:mod:`origami.atomic`), so an interrupted study never leaves a
half-written file and resumes with the runs it lacks.  A ``.json`` that is empty or
corrupt all the same (a crash of the machine on a file system that reorders writes) counts
as unfinished: the run is done again and the file replaced.

>>> import tempfile
>>> d = tempfile.mkdtemp()
>>> write_table(d, [{"run": "a", "x": 1.5, "ok": True}, {"run": "b", "x": None}]).name
'results.csv'
>>> read_table(Path(d) / "results.csv")
[{'run': 'a', 'x': 1.5, 'ok': True}, {'run': 'b', 'x': None, 'ok': None}]
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path

from origami.atomic import atomic_output, atomic_write_bytes
from origami.studies.errors import StudyError
from origami.studies.spec import Study

__all__ = [
    "finished_runs",
    "json_clean",
    "prepare_folder",
    "read_row",
    "read_table",
    "write_run",
    "write_table",
]


def json_clean(x):
    """``x`` with non-finite floats as None (valid JSON), recursively."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_clean(v) for v in x]
    return x


def prepare_folder(out: str | os.PathLike, study: Study, *, resume: bool) -> Path:
    """Create (or reopen with ``resume``) the results folder of ``study``.

    Raises
    ------
    StudyError
        The folder holds another study (different fingerprint), or finished runs while
        ``resume`` is false.
    """
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    meta = out / "study.json"
    fp = study.fingerprint()
    if meta.is_file():
        try:
            old = json.loads(meta.read_text(encoding="utf-8")).get("fingerprint")
        except ValueError:
            old = None
        if old != fp:
            raise StudyError(f"{out} holds the results of a different study (fingerprint "
                             f"{old} != {fp}: base scene, targets or metrics changed); "
                             "use another output folder", key="-o")
    done = finished_runs(out)
    if done and not resume:
        raise StudyError(f"{out} already holds {len(done)} finished runs of this study; pass "
                         "--resume (resume=True) to continue it or choose another folder",
                         key="-o")
    atomic_write_bytes(meta, (json.dumps(json_clean(study.to_dict()), indent=1)
                              + "\n").encode())
    return out


def _load_row(p: Path) -> dict | None:
    """The row stored in ``p``, or None when the file is missing, empty or not a row
    (a crash before the data reached the disk: the run counts as unfinished)."""
    try:
        row = json.loads(p.read_bytes().decode("utf-8"))
    except (OSError, ValueError):  # missing, unreadable, empty, truncated, not UTF-8
        return None
    if not isinstance(row, dict) or row.get("run") != p.stem or "status" not in row:
        return None
    return row


def finished_runs(out: str | os.PathLike) -> set[str]:
    """Ids of the finished runs in a results folder (a run whose ``.json`` is empty or
    corrupt is unfinished and will be run again)."""
    d = Path(out) / "runs"
    if not d.is_dir():
        return set()
    return {p.stem for p in d.glob("*.json")
            if not p.name.startswith(".") and _load_row(p) is not None}


def write_run(out: str | os.PathLike, row: dict, recording: bytes | None) -> None:
    """Store one finished run: the recording first, then the row (which marks it done)."""
    d = Path(out) / "runs"
    if recording is not None:
        atomic_write_bytes(d / f"{row['run']}.npz", recording)
    atomic_write_bytes(d / f"{row['run']}.json",
                       (json.dumps(json_clean(row), indent=1) + "\n").encode())


def read_row(out: str | os.PathLike, rid: str) -> dict | None:
    """The stored row of run ``rid`` (None when it has not finished, or its file is empty
    or corrupt)."""
    return _load_row(Path(out) / "runs" / f"{rid}.json")


def _columns(rows: Sequence[dict]) -> list[str]:
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def write_table(out: str | os.PathLike, rows: Sequence[dict], *, stem: str = "results") -> Path:
    """Write the tidy table ``<stem>.csv`` (and ``<stem>.parquet`` with pyarrow) atomically.

    Floats are written with full precision (``repr``), None as an empty cell, booleans as
    ``true``/``false``.  Returns the CSV path.
    """
    out = Path(out)
    cols = _columns(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in cols])
    path = atomic_write_bytes(out / f"{stem}.csv", buf.getvalue().encode())
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return path
    table = pa.Table.from_pylist([{c: _parquet_value(r.get(c)) for c in cols} for r in rows])
    with atomic_output(out / f"{stem}.parquet") as tmp:
        pq.write_table(table, tmp)
    return path


def _parquet_value(v):
    return json.dumps(v) if isinstance(v, (list, dict)) else v


def _parse(text: str):
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_table(path: str | os.PathLike) -> list[dict]:
    """Read a table written by :func:`write_table` back into a list of row dicts."""
    with open(path, newline="", encoding="utf-8") as fh:
        return [{k: _parse(v) for k, v in r.items()} for r in csv.DictReader(fh)]
