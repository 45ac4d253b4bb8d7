"""Design studies: parameter sweeps and optimisation over scenes, run sequentially, on a
process pool or on a Dask cluster, with resumable, atomically written results.

>>> from origami.studies import load_study
>>> study = load_study({"study": 1, "name": "demo", "scene": "main_scene",
...                     "parameters": {"material.young": [1e9, 3e9]},
...                     "set": {"sim.duration": 0.01}})
>>> [run.params for run in study.runs()]
[{'material.young': 1000000000.0}, {'material.young': 3000000000.0}]
"""

from origami.studies.errors import StudyError
from origami.studies.optimize import OptimizeResult, optimize
from origami.studies.registry import METRICS, MetricContext, register_metric
from origami.studies.runner import (
    DaskBackend,
    ProcessBackend,
    SequentialBackend,
    StudyResult,
    execute,
    make_backend,
    make_task,
    run_study,
)
from origami.studies.spec import Parameter, Run, Study, load_study
from origami.studies.store import read_table, write_table

__all__ = [
    "METRICS",
    "DaskBackend",
    "MetricContext",
    "OptimizeResult",
    "Parameter",
    "ProcessBackend",
    "Run",
    "SequentialBackend",
    "Study",
    "StudyError",
    "StudyResult",
    "execute",
    "load_study",
    "make_backend",
    "make_task",
    "optimize",
    "register_metric",
    "read_table",
    "run_study",
    "write_table",
]
