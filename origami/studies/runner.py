"""Running a study: one run per task, on this process, a process pool or a Dask cluster.

Every backend calls the same function, :func:`execute`, on the same task dictionaries (the
run's complete scene document or settings, built by the parent from the study), and the
parent alone writes the results folder (:mod:`origami.studies.store`).  Workers therefore
need the package but no shared file system, and the three backends give identical rows
(apart from ``wall_time_s``) for the same study: MuJoCo is deterministic on one thread and
every sampled design is seeded.

Backends
--------
``SequentialBackend()``
    In this process, in design order (the default).
``ProcessBackend(workers)``
    :class:`concurrent.futures.ProcessPoolExecutor` with ``workers`` processes (started
    with ``spawn``, so nothing of the parent's state leaks into them).
``DaskBackend(address_or_client)``
    :mod:`dask.distributed`: ``"tcp://scheduler:8786"`` connects a
    :class:`distributed.Client` (closed at the end), or pass a client of your own (a
    ``LocalCluster``'s, say).

>>> st = load_study({"study": 1, "scene": {"version": 1, "pattern": {
...     "library": "single_crease", "params": {"width": 0.1, "height": 0.05}},
...     "joints": [{"vertices": [0, 1, 4, 5], "type": "pinned"}]},
...     "set": {"sim.duration": 0.05},
...     "parameters": {"sim.max_strain": {"values": [0.05, 1e-12]}}, "record": False})
>>> import tempfile
>>> res = run_study(st, tempfile.mkdtemp())
>>> [r["status"] for r in res.rows], res.executed
(['ok', 'unstable'], 2)
>>> "exceeds sim.max_strain" in res.rows[1]["error"]
True
"""

from __future__ import annotations

import dataclasses
import io
import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from origami.errors import OrigamiError, SimulationError
from origami.studies import store
from origami.studies.errors import StudyError
from origami.studies.metrics import (
    MetricContext,
    ensure_metrics,
    metric_modules,
    needed_records,
    run_metrics,
)
from origami.studies.spec import Run, Study, load_study

__all__ = [
    "DaskBackend",
    "ProcessBackend",
    "SequentialBackend",
    "StudyResult",
    "evaluate",
    "execute",
    "make_backend",
    "make_task",
    "order_columns",
    "run_study",
]

#: Columns every row has, before the metrics.
STATUS_COLUMNS = ("status", "error", "error_step", "error_time")
#: Columns every row ends with: the run's wall and CPU time (s), which vary between runs
#: of the same parameters (every other column is reproducible).
TIME_COLUMNS = ("wall_time_s", "cpu_time_s")


# ----------------------------------------------------------------------------- one run
def make_task(study: Study, run: Run) -> dict:
    """The self-contained, picklable description of one run that :func:`execute` runs."""
    task = {"id": run.id, "study": study.fingerprint(), "index": run.index,
            "params": dict(run.params), "kind": study.kind,
            "metrics": list(study.metrics), "metric_modules": metric_modules(study.metrics),
            "theory": dict(study.theory),
            "target": dict(study.target), "record": study.record}
    if study.kind == "case":
        task.update(case=study.case, settings=dict(run.settings))
    else:
        scene = dict(run.scene)
        sim = dict(scene.get("sim", {}))
        rec = list(sim.get("record", needed_records(study.metrics)))
        sim["record"] = rec + [r for r in needed_records(study.metrics) if r not in rec]
        scene["sim"] = sim
        task.update(scene=scene, base_dir=study.base_dir)
    return task


def _npz_bytes(arrays: dict) -> bytes:
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    return buf.getvalue()


def execute(task: dict) -> dict:
    """Run one task in this process.

    Returns
    -------
    dict
        ``{"row": {run, index, parameters..., status, error, error_step, error_time,
        metrics..., wall_time_s, cpu_time_s}, "recording": npz bytes or None}``.
        Instability is a row with ``status = "unstable"`` and the SimulationError's
        message, step and time; any other error a row with ``status = "failed"``.
    """
    row: dict = {"run": task["id"], "index": task["index"], **task["params"],
                 "status": "ok", "error": None, "error_step": None, "error_time": None}
    recording = None
    if task["kind"] == "case":  # imports before the clock starts (a fresh worker pays them)
        from origami.validate.cases import run_case
    else:
        from origami.sim.run import simulate
        from origami.sim.scene import load_scene
    t0 = time.perf_counter()
    c0 = time.process_time()
    metrics: dict = {}
    try:
        ensure_metrics(task["metrics"], task.get("metric_modules", {}))
        if task["kind"] == "case":
            res = run_case(task["case"], settings=task["settings"])
            metrics = run_metrics(res, task["metrics"], MetricContext())
            if res.error is not None:
                row.update(status="unstable", error=res.error)
            if task["record"] and res.series:
                recording = _npz_bytes(res.series)
        else:
            scene = load_scene(task["scene"], base_dir=task.get("base_dir"))
            res = simulate(scene)
            metrics = run_metrics(res, task["metrics"], MetricContext(
                scene=task["scene"], theory=task["theory"], target=task["target"]))
            metrics["sim_steps"] = int(res.summary["steps"])
            if task["record"]:
                recording = _npz_bytes(res.data)
    except SimulationError as exc:
        row.update(status="unstable", error=str(exc), error_step=exc.step,
                   error_time=exc.time)
    except (OrigamiError, ValueError, ArithmeticError) as exc:
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}")
    row.update(metrics)
    row["wall_time_s"] = time.perf_counter() - t0
    row["cpu_time_s"] = time.process_time() - c0
    return {"row": row, "recording": recording}


# ----------------------------------------------------------------------------- backends
class SequentialBackend:
    """Run tasks one after the other in this process."""

    name = "sequential"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def imap(self, tasks: Sequence[dict]) -> Iterator[dict]:
        """Results of ``execute`` over ``tasks`` as they finish."""
        for t in tasks:
            yield execute(t)


#: How often (s) a pool worker checks that the process that started it is still alive.
PARENT_POLL_S = 0.5


def _exit_with_parent(parent: int, interval: float = PARENT_POLL_S) -> None:
    """Pool-worker initializer: end this worker as soon as its parent process is gone.

    A killed parent (``SIGKILL``, ``SIGTERM``, a crash) cannot shut its pool down, and its
    workers would wait on their task queue for ever (they hold both ends of its pipe, so
    they never see end-of-file), keeping the resource tracker alive with them.  A daemon
    thread polls the parent pid (a dead parent's children are re-parented) and exits.
    """
    def watch():
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(3)

    threading.Thread(target=watch, name="origami-exit-with-parent", daemon=True).start()


class ProcessBackend:
    """Run tasks on a pool of ``workers`` processes (``spawn`` start method).

    The pool starts on first use and is kept for the life of the ``with`` block, so an
    optimiser's generations reuse the same warm workers.  Workers end within
    :data:`PARENT_POLL_S` of their parent when it is killed (:func:`_exit_with_parent`).
    """

    name = "process"

    def __init__(self, workers: int):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise StudyError(f"must be an integer >= 1, got {workers!r}", key="--workers")
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        return False

    def imap(self, tasks: Sequence[dict]) -> Iterator[dict]:
        """Results of ``execute`` over ``tasks`` as they finish."""
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.workers,
                                             mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_exit_with_parent,
                                             initargs=(os.getpid(),))
        futures = [self._pool.submit(execute, t) for t in tasks]
        try:
            for f in as_completed(futures):
                yield f.result()
        finally:
            for f in futures:
                f.cancel()


class DaskBackend:
    """Run tasks on a Dask cluster (``dask.distributed``).

    Parameters
    ----------
    client : str or distributed.Client
        Scheduler address (``"tcp://host:8786"``; a client is connected and closed on
        exit) or an existing client (left open).
    """

    name = "dask"

    def __init__(self, client):
        try:
            import distributed
        except ImportError:
            raise StudyError("the Dask backend needs dask.distributed: pip install "
                             "'dask[distributed]'", key="--dask") from None
        self._distributed = distributed
        self._own = isinstance(client, str)
        self._address = client if self._own else None
        self.client = None if self._own else client

    def __enter__(self):
        if self.client is None:
            try:
                self.client = self._distributed.Client(self._address, timeout="20s")
            except OSError as exc:
                raise StudyError(f"cannot connect to the Dask scheduler {self._address!r}: "
                                 f"{exc}", key="--dask") from None
        return self

    def __exit__(self, *exc):
        if self._own and self.client is not None:
            self.client.close()
            self.client = None
        return False

    def imap(self, tasks: Sequence[dict]) -> Iterator[dict]:
        """Results of ``execute`` over ``tasks`` as they finish."""
        if self.client is None:
            self.__enter__()
        futures = [self.client.submit(execute, t, key=f"origami-run-{t['study']}-{t['id']}",
                                      pure=False) for t in tasks]
        try:
            for _, result in self._distributed.as_completed(futures, with_results=True):
                yield result
        finally:
            for f in futures:
                f.cancel()


def make_backend(*, workers: int | None = None, dask=None):
    """The backend for the CLI options: Dask if ``dask`` is given, a process pool for
    ``workers`` > 1, else sequential.

    >>> make_backend().name, make_backend(workers=2).name
    ('sequential', 'process')
    """
    if dask is not None:
        if workers not in (None, 1):
            raise StudyError("give either --workers or --dask, not both", key="--workers")
        return DaskBackend(dask)
    if workers is None or workers == 1:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)):
            raise StudyError(f"must be an integer >= 1, got {workers!r}", key="--workers")
        return SequentialBackend()
    return ProcessBackend(workers)


# ----------------------------------------------------------------------------- progress
class Progress:
    """A one-line progress bar on stderr: runs done, unstable/failed, elapsed, ETA."""

    def __init__(self, total: int, done: int = 0, *, enabled: bool = True, label: str = ""):
        self.total, self.done, self.enabled, self.label = total, done, enabled, label
        self.bad = 0
        self.new = 0
        self.t0 = time.perf_counter()
        self._draw()

    def update(self, row: dict) -> None:
        self.done += 1
        self.new += 1
        self.bad += row.get("status") != "ok"
        self._draw()

    def _draw(self) -> None:
        if not self.enabled or self.total == 0:
            return
        width = 30
        frac = self.done / self.total
        n = int(round(frac * width))
        el = time.perf_counter() - self.t0
        left = self.total - self.done
        eta = el / self.new * left if self.new else float("nan")
        sys.stderr.write(f"\r{self.label}[{'#' * n}{'-' * (width - n)}] {self.done}/"
                         f"{self.total} runs  {self.bad} unstable/failed  elapsed {el:.1f} s"
                         f"  eta {eta:.0f} s ")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.total:
            sys.stderr.write("\n")
            sys.stderr.flush()


# ----------------------------------------------------------------------------- studies
def evaluate(study: Study, runs: Sequence[Run], out: str | os.PathLike, backend, *,
             progress: Progress | None = None,
             on_row: Callable[[dict], None] | None = None) -> tuple[dict, int]:
    """Rows of ``runs``, reading finished ones from ``out`` and executing the others.

    Returns
    -------
    rows : dict of id -> row
    executed : int
        How many runs were executed (not read back).
    """
    rows: dict = {}
    todo = []
    for r in runs:
        row = store.read_row(out, r.id)
        if row is None:
            todo.append(make_task(study, r))
        else:
            rows[r.id] = row
    seen = set()
    todo = [t for t in todo if not (t["id"] in seen or seen.add(t["id"]))]
    for res in backend.imap(todo):
        row = res["row"]
        store.write_run(out, row, res["recording"])
        rows[row["run"]] = row
        if progress is not None:
            progress.update(row)
        if on_row is not None:
            on_row(row)
    return rows, len(todo)


@dataclasses.dataclass
class StudyResult:
    """Outcome of :func:`run_study`.

    Attributes
    ----------
    rows : list of dict
        One per run, in design order, every row with every column (None where a metric
        does not apply, e.g. the metrics of an unstable run).
    table : Path
        The CSV table.
    out : Path
        The results folder.
    executed, reused : int
        Runs executed now and runs read back from an earlier (interrupted) invocation.
    wall_time_s : float
    """

    rows: list
    table: Path
    out: Path
    executed: int
    reused: int
    wall_time_s: float

    @property
    def unstable(self) -> list:
        """Rows whose status is not ``ok``."""
        return [r for r in self.rows if r["status"] != "ok"]


def order_columns(study: Study, rows: Iterable[dict]) -> list[dict]:
    """Rows with every column, in table order: run, index, parameters, status, metrics,
    times (None where a row lacks a column)."""
    rows = list(rows)
    cols = ["run", "index", *[p.name for p in study.parameters], *STATUS_COLUMNS]
    for r in rows:
        cols += [k for k in r if k not in cols and k not in TIME_COLUMNS]
    cols += list(TIME_COLUMNS)
    return [{k: r.get(k) for k in cols} for r in rows]


def run_study(study, out: str | os.PathLike, *, backend=None, workers: int | None = None,
              dask=None, resume: bool = False, progress: bool = False,
              on_row: Callable[[dict], None] | None = None) -> StudyResult:
    """Run every run of a study and write its results folder (see :mod:`.store`).

    Parameters
    ----------
    study : Study, mapping or path
    out : path
        Results folder.
    backend : backend, optional
        A backend object; default from ``workers`` / ``dask`` (:func:`make_backend`).
    workers : int, optional
        Process-pool size.
    dask : str or distributed.Client, optional
        Dask scheduler address or client.
    resume : bool
        Continue an interrupted study in ``out`` (finished runs are not redone).
    progress : bool
        Progress bar on stderr.
    on_row : callable, optional
        Called with every newly finished row (after it is stored).

    Returns
    -------
    StudyResult
    """
    study = load_study(study)
    t0 = time.perf_counter()
    runs = study.runs()
    out = store.prepare_folder(out, study, resume=resume)
    backend = backend if backend is not None else make_backend(workers=workers, dask=dask)
    done = len(store.finished_runs(out) & {r.id for r in runs})
    bar = Progress(len(runs), done, enabled=progress, label=f"{study.name} ")
    try:
        with backend:
            rows, executed = evaluate(study, runs, out, backend, progress=bar, on_row=on_row)
    finally:
        bar.close()
    ordered = order_columns(study, [{**rows[r.id], "index": r.index} for r in runs])
    table = store.write_table(out, ordered)
    return StudyResult(rows=ordered, table=table, out=Path(out), executed=executed,
                       reused=len(runs) - executed, wall_time_s=time.perf_counter() - t0)
