"""The metric registry: metrics are registered in code and named in study files.

:func:`register_metric` (a decorator) adds a metric to :data:`METRICS`; a study's
``metrics`` list may name only registered metrics, so a study file can never make the
package import or call anything.  The built-in metrics are registered by
:mod:`origami.studies.metrics`, which re-exports these names.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from origami.studies.errors import StudyError

__all__ = [
    "METRICS",
    "Metric",
    "MetricContext",
    "ensure_metrics",
    "metric_columns",
    "metric_modules",
    "needed_records",
    "register_metric",
    "run_metrics",
]

_BUILTIN_MODULE = "origami.studies.metrics"


@dataclasses.dataclass(frozen=True)
class MetricContext:
    """What a metric function sees besides the run's result.

    Attributes
    ----------
    scene : dict or None
        The run's complete scene document (scene studies).
    theory, target : dict
        The study's ``theory`` and ``target`` tables (empty when not given).
    """

    scene: Mapping | None = None
    theory: Mapping = dataclasses.field(default_factory=dict)
    target: Mapping = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class Metric:
    """A registered metric (see :func:`register_metric`).

    Attributes
    ----------
    name : str
    compute : callable
        ``compute(result, ctx: MetricContext) -> {column: value}``; ``result`` is a
        :class:`~origami.sim.run.SimResult` (scene studies) or a
        :class:`~origami.validate.cases.CaseResult` (case studies).
    kind : {"scene", "case"}
    needs : tuple of str
        ``sim.record`` quantities it reads (added to every run's scene).
    columns : callable or None
        ``columns(base_scene, base_dir) -> [column names]`` when they are known before running
        (lets ``optimize.objective`` be checked on load); None: not known in advance.
    default : bool or callable
        Part of the default list; a callable ``default(base, theory, target) -> bool``.
    module : str
        The module that registered it (imported by process-pool workers).
    """

    name: str
    compute: Callable
    kind: str = "scene"
    needs: tuple = ()
    columns: Callable | None = None
    default: Any = False
    module: str = ""


#: The registry: metric name -> :class:`Metric`, in registration order.
METRICS: dict[str, Metric] = {}


def register_metric(name: str, *, kind: str = "scene", needs: Sequence[str] = (),
                    columns: Callable | None = None, default: Any = False,
                    replace: bool = False):
    """Decorator registering ``compute(result, ctx) -> dict`` as the metric ``name``.

    Parameters
    ----------
    name : str
        The name a study lists in ``metrics`` (letters, digits, ``_``).
    kind : {"scene", "case"}
        Scene studies get a SimResult, validation-case studies a CaseResult.
    needs : sequence of str
        ``sim.record`` quantities the metric reads (scene studies).
    columns : callable, optional
        ``columns(base_scene_document, base_dir) -> list of column names``.
    default : bool or callable
        Include it when a study gives no ``metrics`` list.
    replace : bool
        Allow re-registering an existing name (otherwise an error: two metrics with one
        name would make a study's meaning depend on import order).

    Examples
    --------
    >>> from origami.studies.registry import METRICS, metric_columns
    >>> @register_metric("demo_steps", kind="case", columns=lambda base, d: ["demo_steps"])
    ... def _demo(result, ctx):
    ...     return {"demo_steps": result.steps}
    >>> METRICS["demo_steps"].kind, "demo_steps" in metric_columns(["demo_steps"], {})
    ('case', True)
    >>> _ = METRICS.pop("demo_steps")
    """
    if not isinstance(name, str) or not name.replace("_", "").isalnum():
        raise ValueError(f"a metric name must be letters, digits and _, got {name!r}")
    if kind not in ("scene", "case"):
        raise ValueError(f"kind must be 'scene' or 'case', got {kind!r}")

    def deco(fn: Callable) -> Callable:
        if name in METRICS and not replace and METRICS[name].compute is not fn:
            raise ValueError(f"a metric {name!r} is already registered (by "
                             f"{METRICS[name].module}); pass replace=True to override it")
        METRICS[name] = Metric(name=name, compute=fn, kind=kind, needs=tuple(needs),
                               columns=columns, default=default,
                               module=getattr(fn, "__module__", "") or "")
        return fn

    return deco


def needed_records(metrics) -> list[str]:
    """The ``sim.record`` quantities the metrics need.

    >>> needed_records(["objects", "theory"])
    ['objects', 'fold_angles']
    """
    out: list[str] = []
    for m in metrics:
        for r in METRICS[m].needs if m in METRICS else ():
            if r not in out:
                out.append(r)
    return out


def metric_columns(metrics, base: Mapping, base_dir: str | None = None) -> list[str] | None:
    """The columns the metrics write for this base scene (None if any is not known)."""
    cols: list[str] = []
    for m in metrics:
        fn = METRICS[m].columns
        if fn is None:
            return None
        cols += [c for c in fn(base, base_dir) if c not in cols]
    return cols


def metric_modules(metrics) -> dict[str, str]:
    """``{metric: module}`` of the metrics registered outside this module (for workers)."""
    return {m: METRICS[m].module for m in metrics
            if m in METRICS and METRICS[m].module not in (_BUILTIN_MODULE, "")}


def ensure_metrics(metrics, modules: Mapping[str, str]) -> None:
    """Import the modules that register ``metrics`` when they are not registered here
    (a fresh worker process).  ``modules`` comes from the parent's registry.

    Raises
    ------
    StudyError
        A metric is still unknown (defined interactively, say).
    """
    for m in metrics:
        if m in METRICS:
            continue
        mod = modules.get(m)
        if mod and mod != "__main__":
            importlib.import_module(mod)
        if m not in METRICS:
            raise StudyError(f"metric {m!r} is not registered in this process (it was "
                             f"registered in {mod or 'an unknown module'}; define it in an "
                             "importable module to use it on a process pool)", key="metrics")


def run_metrics(result, metrics, ctx: MetricContext) -> dict:
    """The columns of every metric in ``metrics`` for one finished run."""
    out: dict = {}
    for m in metrics:
        out.update(METRICS[m].compute(result, ctx))
    return out
