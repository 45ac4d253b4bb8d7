"""Study descriptions: a base scene (or validation case), parameters to vary, metrics to record.

A study is a versioned JSON or TOML document (``"study": 1``) loaded by :func:`load_study`
into a :class:`Study`; :meth:`Study.runs` expands it into the list of :class:`Run` objects
(one per simulation), each with the parameter values and the complete scene document it
simulates.  Every value is checked on load, and every run's scene is validated by
:func:`origami.sim.scene.load_scene` before anything is simulated, so a bad value stops the
study with a :class:`StudyError` naming the key path (``parameters.kp.range``) and, for a
scene value, the run and the scene key path it wrote.

Schema (version 1)
------------------
=======================  ==================================================================
key                      meaning (default)
=======================  ==================================================================
``study``                schema version, must be ``1``
``name``                 free text (file stem)
``description``          free text ("")
``scene``                the base scene: a built-in name (``"main_scene"``), a scene file
                         (relative to the study file) or an inline scene document
``case``                 instead of ``scene``: a validation case of
                         :mod:`origami.validate.cases`; parameters are then fields of its
                         :class:`~origami.validate.cases.Settings` (``timestep``, ``young``)
``set``                  ``{path: value}`` fixed overrides applied to every run ({})
``parameters``           ``{name: spec}`` (or a list of specs with ``name``), see below
``design``               ``grid`` (every combination, default), ``zip`` (the i-th value
                         of every parameter together), ``lhs`` (Latin hypercube,
                         :class:`scipy.stats.qmc.LatinHypercube`) or ``random`` (uniform)
``samples``              number of runs of ``lhs`` / ``random`` designs
``seed``                 seed of ``lhs`` / ``random`` designs and of the optimiser (0)
``metrics``              metric groups recorded per run (all that apply), see
                         :mod:`origami.studies.metrics`
``theory``               ``{"driving_fold": k}``: the ``theory`` metric compares a
                         degree-4 vertex scene with the rigid-folding prediction
``target``               ``{"fold_angles": {"edge": deg}}``: the ``target`` metric is the
                         distance of the final fold angles from these
``record``               keep each run's recording (``runs/<id>.npz``) (true)
``optimize``             optimiser settings, see :mod:`origami.studies.optimize`
=======================  ==================================================================

A parameter spec has ``path`` (default: its name): a key path into the scene document
(``material.young``, ``actuators[0].kp``, ``actuators[*].signal.amplitude`` for every
actuator, ``pattern.params.sector_angles[1]``) or a list of them; an entry may be
``{"path": p, "scale": a, "offset": b}`` to write ``a * value + b`` (a sector angle and its
supplement, say).  Its values are ``values`` (a list), or ``range = [lo, hi]`` with ``num``
points (grids and zips) and ``spacing`` ``linear`` or ``log``; ``integer = true`` rounds.
Latin-hypercube and random designs sample every ranged parameter within its range (in
log space for ``log`` spacing) and pick list-valued parameters uniformly from the list.

Examples
--------
>>> st = load_study({"study": 1, "scene": "main_scene",
...                  "set": {"sim.duration": 0.05},
...                  "parameters": {"material.young": {"range": [1e8, 1e10], "num": 3,
...                                                    "spacing": "log"},
...                                 "kp": {"path": "actuators[*].kp", "values": [10, 20]}}})
>>> runs = st.runs()
>>> len(runs), runs[0].params
(6, {'material.young': 100000000.0, 'kp': 10})
>>> runs[5].scene["actuators"][3]["kp"], runs[5].scene["material"]["young"]
(20, 10000000000.0)
>>> load_study({"study": 1, "scene": "main_scene",
...             "parameters": {"material.yung": {"values": [1e9]}}})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
origami.studies.spec.StudyError: parameters.material.yung.path: ... material.yung: unknown key; ...
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from origami.errors import OrigamiError, SceneError

__all__ = [
    "DESIGNS",
    "Parameter",
    "Run",
    "Study",
    "StudyError",
    "apply_path",
    "get_path",
    "load_study",
    "parse_path",
    "run_id",
]

STUDY_VERSION = 1
#: Sampling designs.
DESIGNS = ("grid", "zip", "lhs", "random")
_TOP = ("study", "name", "description", "scene", "case", "set", "parameters", "design",
        "samples", "seed", "metrics", "theory", "target", "record", "optimize")
_PARAM_KEYS = ("name", "path", "values", "range", "num", "spacing", "integer")
_TOKEN = re.compile(r"\.?([A-Za-z0-9_\-]+)|\[(\d+|\*)\]")


class StudyError(SceneError):
    """A study description has a wrong value; the message names the key path."""


# ----------------------------------------------------------------------------- key paths
def parse_path(path: str) -> list:
    """Split a key path into tokens: str keys, int indices and ``"*"`` (every element).

    Examples
    --------
    >>> parse_path("actuators[*].signal.amplitude")
    ['actuators', '*', 'signal', 'amplitude']
    >>> parse_path("pattern.params.sector_angles[1]")
    ['pattern', 'params', 'sector_angles', 1]
    >>> parse_path("a..b")
    Traceback (most recent call last):
    ...
    ValueError: malformed key path 'a..b' at character 1
    """
    if not isinstance(path, str) or not path:
        raise ValueError(f"a key path must be a non-empty string, got {path!r}")
    out: list = []
    pos = 0
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if m is None or (pos == 0 and path[0] == ".") or (pos > 0 and m.group(1) is not None
                                                          and path[pos] != "."):
            raise ValueError(f"malformed key path {path!r} at character {pos}")
        if m.group(1) is not None:
            out.append(m.group(1))
        else:
            out.append("*" if m.group(2) == "*" else int(m.group(2)))
        pos = m.end()
    return out


def _walk(doc: Any, tokens: list, path: str, *, create_last: bool):
    """Yield (container, key) pairs addressed by ``tokens`` (several with ``*``)."""
    def rec(node, i, where):
        tok = tokens[i]
        last = i == len(tokens) - 1
        if isinstance(tok, str) and tok != "*":
            if not isinstance(node, dict):
                raise ValueError(f"{where or 'the document'} is a {type(node).__name__}, "
                                 f"not a mapping with key {tok!r}")
            if tok not in node and not (last and create_last):
                keys = ", ".join(sorted(map(str, node))) or "none"
                raise ValueError(f"no key {tok!r} in {where or 'the document'} (keys: {keys})")
            sub = f"{where}.{tok}" if where else tok
            if last:
                yield node, tok
            else:
                yield from rec(node[tok], i + 1, sub)
            return
        if not isinstance(node, list):
            raise ValueError(f"{where or 'the document'} is a {type(node).__name__}, not a "
                             "list that can be indexed")
        idx = range(len(node)) if tok == "*" else [tok]
        if tok == "*" and not node:
            raise ValueError(f"{where} is an empty list: [*] addresses nothing")
        for k in idx:
            if k >= len(node):
                raise ValueError(f"index {k} out of range: {where} has {len(node)} entries")
            if last:
                yield node, k
            else:
                yield from rec(node[k], i + 1, f"{where}[{k}]")

    yield from rec(doc, 0, "")


def get_path(doc: Any, path: str) -> list:
    """The values at a key path (a list: several with ``[*]``).

    >>> get_path({"a": [{"k": 1}, {"k": 2}]}, "a[*].k")
    [1, 2]
    """
    return [c[k] for c, k in _walk(doc, parse_path(path), path, create_last=False)]


def apply_path(doc: Any, path: str, value: Any) -> Any:
    """A deep copy of ``doc`` with ``value`` written at ``path`` (every element for ``[*]``).

    The last key may be new in an existing mapping (a value left at its default); every
    other key and index must exist.  ``doc`` itself is not changed.

    Examples
    --------
    >>> d = {"a": [{"k": 1}, {"k": 2}], "b": {}}
    >>> apply_path(d, "a[*].k", 5), apply_path(d, "b.new", 1)["b"], d["a"][0]["k"]
    ({'a': [{'k': 5}, {'k': 5}], 'b': {}}, {'new': 1}, 1)
    >>> apply_path(d, "a[2].k", 0)
    Traceback (most recent call last):
    ...
    ValueError: index 2 out of range: a has 2 entries
    """
    out = copy.deepcopy(doc)
    for container, key in list(_walk(out, parse_path(path), path, create_last=True)):
        container[key] = copy.deepcopy(value)
    return out


# ----------------------------------------------------------------------------- values
def _canonical(x: Any) -> Any:
    """Plain Python scalars/lists (numpy scalars converted) for JSON and hashing."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return [_canonical(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [_canonical(v) for v in x]
    if isinstance(x, dict):
        return {str(k): _canonical(v) for k, v in x.items()}
    return x


def run_id(params: Mapping) -> str:
    """The id of a run: 16 hex digits of the SHA-256 of its parameter values.

    The values are written as canonical JSON (sorted keys, shortest round-trip floats), so
    the same parameters always get the same id, whichever process computes it.

    >>> run_id({"a": 1.0, "b": 2}) == run_id({"b": 2, "a": 1.0}), len(run_id({}))
    (True, 16)
    """
    text = json.dumps(_canonical(dict(params)), sort_keys=True, separators=(",", ":"),
                      allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def fingerprint(obj: Any) -> str:
    """SHA-256 (16 hex digits) of a JSON-able object (the study's fixed part)."""
    text = json.dumps(_canonical(obj), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One varied parameter.

    Attributes
    ----------
    name : str
        Column name in the results table.
    targets : tuple of (path, scale, offset)
        Where the value is written (``scale * value + offset``).
    values : tuple or None
        Explicit values.
    range : (lo, hi) or None
    num : int or None
        Points of a range in grid/zip designs.
    spacing : {"linear", "log"}
    integer : bool
        Round values to integers.
    """

    name: str
    targets: tuple
    values: tuple | None = None
    range: tuple | None = None
    num: int | None = None
    spacing: str = "linear"
    integer: bool = False

    def _finish(self, x):
        return int(round(float(x))) if self.integer else float(x)

    def grid_values(self) -> list:
        """The values of a grid or zip design.

        >>> Parameter("k", (("k", 1.0, 0.0),), range=(2.5e-4, 4e-3), num=5,
        ...           spacing="log").grid_values()
        [0.00025, 0.0005, 0.001, 0.002, 0.004]
        """
        if self.values is not None:
            return list(self.values)
        lo, hi = self.range
        if self.spacing == "log":
            xs = np.geomspace(lo, hi, self.num)
        else:
            xs = np.linspace(lo, hi, self.num)
        # 12 significant digits: 5e-4, not 0.0004999999999999999 (ids and tables stay tidy)
        return [self._finish(float(f"{x:.12g}")) for x in xs]

    def from_unit(self, u: float):
        """The value at ``u`` in [0, 1] of the range (log-spaced ranges in log space), or
        the list entry ``floor(u * n)`` of a list.

        >>> p = Parameter("k", (("k", 1.0, 0.0),), range=(1.0, 100.0), spacing="log")
        >>> round(p.from_unit(0.5), 12), p.from_unit(1.0)
        (10.0, 100.0)
        """
        u = min(max(float(u), 0.0), 1.0)
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        lo, hi = self.range
        if self.spacing == "log":
            x = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))
        else:
            x = lo + u * (hi - lo)
        return self._finish(min(max(x, lo), hi))

    def to_unit(self, x: float) -> float:
        """Inverse of :meth:`from_unit` for ranged parameters."""
        lo, hi = self.range
        if self.spacing == "log":
            return (math.log(x) - math.log(lo)) / (math.log(hi) - math.log(lo))
        return (float(x) - lo) / (hi - lo)

    def write(self, doc: Any, value: Any) -> Any:
        """``doc`` with ``value`` written at every target path (a new document)."""
        for path, scale, offset in self.targets:
            v = value
            if (scale, offset) != (1.0, 0.0):
                v = scale * float(value) + offset
            doc = apply_path(doc, path, v)
        return doc


@dataclasses.dataclass(frozen=True)
class Run:
    """One simulation of a study.

    Attributes
    ----------
    index : int
        Position in the design.
    id : str
        :func:`run_id` of ``params``.
    params : dict
        ``{parameter name: value}``.
    scene : dict or None
        The complete scene document (scene studies).
    settings : dict or None
        The validation settings (case studies).
    """

    index: int
    id: str
    params: dict
    scene: dict | None = None
    settings: dict | None = None


# ----------------------------------------------------------------------------- study
@dataclasses.dataclass(frozen=True)
class Study:
    """A loaded, validated study (see the module docs for the schema).

    Attributes
    ----------
    name, description : str
    kind : {"scene", "case"}
    base : dict
        The base scene document with ``set`` applied (scene studies), or the base settings
        (case studies).
    case : str or None
    base_dir : str or None
        Directory relative pattern files are resolved against.
    parameters : tuple of Parameter
    design : str
    samples : int or None
    seed : int
    metrics : tuple of str
    theory, target : dict
    record : bool
    optimize : dict
    source : str or None
    """

    name: str
    description: str
    kind: str
    base: dict
    case: str | None
    base_dir: str | None
    parameters: tuple
    design: str
    samples: int | None
    seed: int
    metrics: tuple
    theory: dict
    target: dict
    record: bool
    optimize: dict
    source: str | None = None

    def parameter(self, name: str) -> Parameter:
        """The parameter called ``name``."""
        for p in self.parameters:
            if p.name == name:
                return p
        raise StudyError(f"no parameter {name!r}; parameters: "
                         f"{[p.name for p in self.parameters]}", key="parameters")

    def design_points(self) -> list[dict]:
        """``[{name: value}]`` of every run of the design, in order."""
        ps = self.parameters
        if not ps:
            return [{}]
        if self.design in ("grid", "zip"):
            for p in ps:
                if p.values is None and p.num is None:
                    raise StudyError(f"the range of {p.name!r} has no num: give num to run "
                                     "the design (a range without num is for optimisation, "
                                     "origami optimize)", key=f"parameters.{p.name}.num",
                                     source=self.source)
        if self.design == "grid":
            return [dict(zip([p.name for p in ps], combo, strict=True))
                    for combo in itertools.product(*[p.grid_values() for p in ps])]
        if self.design == "zip":
            cols = [p.grid_values() for p in ps]
            return [dict(zip([p.name for p in ps], row, strict=True)) for row in zip(*cols,
                                                                                      strict=True)]
        if self.design == "lhs":
            from scipy.stats import qmc

            u = qmc.LatinHypercube(d=len(ps), seed=np.random.default_rng(self.seed)).random(
                self.samples)
        else:
            u = np.random.default_rng(self.seed).random((self.samples, len(ps)))
        return [{p.name: p.from_unit(x) for p, x in zip(ps, row, strict=True)} for row in u]

    def make_run(self, params: Mapping, index: int = 0) -> Run:
        """The run with these parameter values (scene document or settings filled in)."""
        params = {k: _canonical(v) for k, v in params.items()}
        if self.kind == "case":
            settings = dict(self.base)
            for p in self.parameters:
                if p.name in params:
                    for path, scale, offset in p.targets:
                        v = params[p.name]
                        settings[path] = v if (scale, offset) == (1.0, 0.0) else \
                            scale * float(v) + offset
            return Run(index=index, id=run_id(params), params=params, settings=settings)
        doc = self.base
        for p in self.parameters:
            if p.name in params:
                doc = p.write(doc, params[p.name])
        return Run(index=index, id=run_id(params), params=params, scene=doc)

    def runs(self, *, validate: bool = True) -> list[Run]:
        """Every run of the design; with ``validate`` each run's scene (or settings) is
        checked first, raising StudyError naming the run and the key path."""
        out = [self.make_run(pt, i) for i, pt in enumerate(self.design_points())]
        if validate:
            for r in out:
                self.check_run(r)
        ids = {}
        for r in out:
            if r.id in ids:
                raise StudyError(f"runs {ids[r.id]} and {r.index} have the same parameters "
                                 f"{r.params}: the design repeats a point", key="parameters")
            ids[r.id] = r.index
        return out

    def check_run(self, run: Run) -> None:
        """Validate one run's scene/settings (StudyError naming the run and key)."""
        try:
            if self.kind == "case":
                from origami.validate.cases import _settings

                _settings(run.settings)
            else:
                from origami.sim.scene import load_scene

                load_scene(run.scene, base_dir=self.base_dir)
        except (OrigamiError, TypeError) as exc:
            raise StudyError(f"run {run.index} {run.params}: {exc}", key="parameters",
                             source=self.source) from None

    def fingerprint(self) -> str:
        """Hash of what every run depends on except its own parameters (base scene or
        settings, parameter targets, metrics, theory, target): a results folder written
        under another fingerprint is not reused."""
        return fingerprint({
            "kind": self.kind, "case": self.case, "base": self.base,
            "targets": {p.name: p.targets for p in self.parameters},
            "metrics": self.metrics, "theory": self.theory, "target": self.target,
            "record": self.record,
        })

    def to_dict(self) -> dict:
        """A JSON-ready description (written to ``study.json`` of a results folder)."""
        return _canonical({
            "study": STUDY_VERSION, "name": self.name, "description": self.description,
            "kind": self.kind, "case": self.case, "design": self.design,
            "samples": self.samples, "seed": self.seed, "metrics": list(self.metrics),
            "parameters": [{"name": p.name, "targets": [list(t) for t in p.targets],
                            "values": p.values, "range": p.range, "num": p.num,
                            "spacing": p.spacing, "integer": p.integer}
                           for p in self.parameters],
            "theory": self.theory, "target": self.target, "record": self.record,
            "optimize": self.optimize, "fingerprint": self.fingerprint(),
        })


# ----------------------------------------------------------------------------- loading
def _err(key: str, msg: str, source: str | None) -> StudyError:
    return StudyError(msg, key=key, source=source)


def _read(path: Path) -> dict:
    from origami.documents import read_document

    return read_document(path, error=StudyError)


def _number(x, key, src, *, positive=False):
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise _err(key, f"must be a finite number, got {x!r}", src)
    if positive and x <= 0:
        raise _err(key, f"must be > 0, got {x!r}", src)
    return x


def _parse_parameter(name: str, spec: Any, key: str, src: str | None, kind: str) -> Parameter:
    if not isinstance(spec, Mapping):
        raise _err(key, f"must be a table with values or range, got {spec!r}", src)
    unknown = set(spec) - set(_PARAM_KEYS)
    if unknown:
        raise _err(key, f"unknown keys {sorted(unknown)}; accepted: {list(_PARAM_KEYS)}", src)
    raw = spec.get("path", name)
    raw = raw if isinstance(raw, list) else [raw]
    if not raw:
        raise _err(f"{key}.path", "must name at least one key path", src)
    targets = []
    for i, t in enumerate(raw):
        tkey = f"{key}.path" if len(raw) == 1 else f"{key}.path[{i}]"
        if isinstance(t, Mapping):
            extra = set(t) - {"path", "scale", "offset"}
            if extra or "path" not in t:
                raise _err(tkey, "must be a key path or {path, scale, offset}", src)
            tp = t["path"]
            scale = float(_number(t.get("scale", 1.0), f"{tkey}.scale", src))
            offset = float(_number(t.get("offset", 0.0), f"{tkey}.offset", src))
        else:
            tp, scale, offset = t, 1.0, 0.0
        if not isinstance(tp, str):
            raise _err(tkey, f"must be a string key path, got {tp!r}", src)
        if kind == "case":
            from origami.validate.cases import Settings

            fields = [f.name for f in dataclasses.fields(Settings)]
            if tp not in fields:
                raise _err(tkey, f"{tp!r} is not a validation setting; settings: "
                           f"{', '.join(fields)}", src)
        else:
            try:
                parse_path(tp)
            except ValueError as exc:
                raise _err(tkey, str(exc), src) from None
        targets.append((tp, scale, offset))
    spacing = spec.get("spacing", "linear")
    if spacing not in ("linear", "log"):
        raise _err(f"{key}.spacing", f"must be 'linear' or 'log', got {spacing!r}", src)
    integer = spec.get("integer", False)
    if not isinstance(integer, bool):
        raise _err(f"{key}.integer", f"must be true or false, got {integer!r}", src)
    values = rng = num = None
    if ("values" in spec) == ("range" in spec):
        raise _err(key, "needs exactly one of 'values' (a list) or 'range' ([lo, hi])", src)
    if "values" in spec:
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise _err(f"{key}.values", f"must be a non-empty list, got {values!r}", src)
        values = tuple(_canonical(values))
        if "num" in spec:
            raise _err(f"{key}.num", "only applies to a range", src)
    else:
        r = spec["range"]
        if not isinstance(r, list) or len(r) != 2:
            raise _err(f"{key}.range", f"must be [lo, hi], got {r!r}", src)
        lo = float(_number(r[0], f"{key}.range[0]", src))
        hi = float(_number(r[1], f"{key}.range[1]", src))
        if not lo < hi:
            raise _err(f"{key}.range", f"needs lo < hi, got {r!r}", src)
        if spacing == "log" and lo <= 0:
            raise _err(f"{key}.range", f"log spacing needs lo > 0, got {r!r}", src)
        rng = (lo, hi)
        if "num" in spec:
            num = spec["num"]
            if isinstance(num, bool) or not isinstance(num, int) or num < 2:
                raise _err(f"{key}.num", f"must be an integer >= 2, got {num!r}", src)
    return Parameter(name=name, targets=tuple(targets), values=values, range=rng, num=num,
                     spacing=spacing, integer=integer)


def _base_scene(scene: Any, src: str | None, here: Path | None):
    """(document with defaults filled in, base_dir) of the ``scene`` key."""
    from origami.sim.scene import builtin_scene_path, builtin_scenes, load_scene, scene_to_dict

    base_dir = str(here) if here is not None else None
    if isinstance(scene, Mapping):
        obj: Any = dict(scene)
    elif isinstance(scene, str):
        if scene in builtin_scenes():
            obj = builtin_scene_path(scene)
        else:
            p = Path(scene)
            if not p.is_absolute() and here is not None:
                p = here / p
            if not p.is_file():
                raise _err("scene", f"{scene!r} is neither a built-in scene "
                           f"({', '.join(builtin_scenes())}) nor a scene file", src)
            obj = p
    else:
        raise _err("scene", f"must be a built-in name, a file or a scene table, got {scene!r}",
                   src)
    try:
        sc = load_scene(obj, base_dir=base_dir if isinstance(obj, Mapping) else None)
        doc = scene_to_dict(sc)
    except OrigamiError as exc:
        raise _err("scene", str(exc), src) from None
    return doc, sc.base_dir


def load_study(study: str | os.PathLike | Mapping | Study) -> Study:
    """Load and validate a study from a JSON/TOML file or a dict (a Study passes through).

    Parameters
    ----------
    study : path, mapping or Study

    Returns
    -------
    Study

    Raises
    ------
    StudyError
        Naming the key path of the first wrong value.

    Examples
    --------
    >>> load_study({"study": 1, "case": "degree4_flat_b0",
    ...             "parameters": {"timestep": {"values": [1e-3, 5e-4]}}}).runs()[1].settings
    {'timestep': 0.0005}
    >>> load_study({"study": 1, "scene": "main_scene", "design": "lhs",
    ...             "parameters": {"material.young": {"range": [1e8, 1e9]}}})
    Traceback (most recent call last):
    ...
    origami.studies.spec.StudyError: samples: the lhs design needs samples (an integer >= 1)
    """
    if isinstance(study, Study):
        return study
    src = None
    here = None
    if isinstance(study, Mapping):
        doc = dict(study)
    else:
        path = Path(study)
        src = str(path)
        if not path.is_file():
            raise StudyError("no such study file", source=src)
        doc = _read(path)
        here = path.resolve().parent
        doc.setdefault("name", path.stem)
    if not isinstance(doc, dict):
        raise _err("", "a study must be a table", src)
    unknown = set(doc) - set(_TOP)
    if unknown:
        raise _err(sorted(unknown)[0], f"unknown key; accepted: {', '.join(_TOP)}", src)
    if doc.get("study") != STUDY_VERSION or isinstance(doc.get("study"), bool):
        raise _err("study", f"must be {STUDY_VERSION} (the study schema version), got "
                   f"{doc.get('study')!r}", src)
    name = doc.get("name", "study")
    if not isinstance(name, str) or not name:
        raise _err("name", f"must be a non-empty string, got {name!r}", src)
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise _err("description", f"must be a string, got {description!r}", src)
    if ("scene" in doc) == ("case" in doc):
        raise _err("scene", "give exactly one of 'scene' (a scene to vary) or 'case' (a "
                   "validation case whose settings vary)", src)
    fixed = doc.get("set", {})
    if not isinstance(fixed, Mapping):
        raise _err("set", f"must be a table of {{path: value}}, got {fixed!r}", src)
    if "case" in doc:
        from origami.validate.cases import CASES, Settings, _settings

        kind, case, base_dir = "case", doc["case"], None
        if case not in CASES:
            raise _err("case", f"unknown validation case {case!r}; cases: "
                       f"{', '.join(CASES)}", src)
        fields = [f.name for f in dataclasses.fields(Settings)]
        for k in fixed:
            if k not in fields:
                raise _err(f"set.{k}", f"not a validation setting; settings: "
                           f"{', '.join(fields)}", src)
        base = _canonical(dict(fixed))
        try:
            _settings(base)
        except (OrigamiError, TypeError) as exc:
            raise _err("set", str(exc), src) from None
    else:
        kind, case = "scene", None
        base, base_dir = _base_scene(doc["scene"], src, here)
        for k, v in fixed.items():
            try:
                base = apply_path(base, k, _canonical(v))
            except ValueError as exc:
                raise _err(f"set.{k}", str(exc), src) from None
        if fixed:
            _check_scene(base, base_dir, "set", src, "the overrides write a bad scene: ")
    raw = doc.get("parameters", {})
    if isinstance(raw, list):
        items = []
        for i, p in enumerate(raw):
            if not isinstance(p, Mapping) or "name" not in p:
                raise _err(f"parameters[{i}]", "needs a name", src)
            items.append((p["name"], p, f"parameters[{i}]"))
    elif isinstance(raw, Mapping):
        # a bare list is shorthand for {"values": [...]}
        items = [(n, {"values": list(p)} if isinstance(p, list | tuple) else p,
                  f"parameters.{n}") for n, p in raw.items()]
    else:
        raise _err("parameters", f"must be a table or a list, got {raw!r}", src)
    for _, p, k in items:
        if not isinstance(p, Mapping):
            raise _err(k, f"must be a table (values, range, ...) or a list of values, got {p!r}",
                       src)
    names = [n for n, _, _ in items]
    for n, _, k in items:
        if not isinstance(n, str) or not n:
            raise _err(k, f"a parameter name must be a non-empty string, got {n!r}", src)
        if names.count(n) > 1:
            raise _err(k, f"parameter name {n!r} used twice", src)
    params = tuple(_parse_parameter(n, {k: v for k, v in p.items() if k != "name"}, key, src,
                                    kind) for n, p, key in items)
    if kind == "scene":
        for p, (_, _, key) in zip(params, items, strict=True):
            for i, (tp, _, _) in enumerate(p.targets):
                tkey = f"{key}.path" if len(p.targets) == 1 else f"{key}.path[{i}]"
                try:
                    apply_path(base, tp, 0)
                except ValueError as exc:
                    raise _err(tkey, f"{tp!r}: {exc}", src) from None
            first = p.values[0] if p.values is not None else p.from_unit(0.0)
            _check_scene(p.write(base, first), base_dir, f"{key}.path", src,
                         f"{p.name} = {first!r} writes a bad scene: ")
    design = doc.get("design", "grid")
    if design not in DESIGNS:
        raise _err("design", f"must be one of {', '.join(DESIGNS)}, got {design!r}", src)
    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err("seed", f"must be an integer >= 0, got {seed!r}", src)
    samples = doc.get("samples")
    if design in ("lhs", "random"):
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise _err("samples", f"the {design} design needs samples (an integer >= 1)", src)
        for p, (_, _, key) in zip(params, items, strict=True):
            if p.values is None and p.num is not None:
                raise _err(f"{key}.num", f"the {design} design samples ranges: drop num", src)
    else:
        if samples is not None:
            raise _err("samples", f"only applies to lhs/random designs, not {design}", src)
        for p, (_, _, key) in zip(params, items, strict=True):
            if p.values is None and p.num is None and not doc.get("optimize"):
                raise _err(f"{key}.num", f"a range in a {design} design needs num (points)",
                           src)
        if design == "zip" and params:
            lens = {p.name: len(p.grid_values()) for p in params
                    if p.values is not None or p.num is not None}
            if len(set(lens.values())) > 1:
                raise _err("parameters", f"a zip design needs equally many values per "
                           f"parameter, got {lens}", src)
    from origami.studies.metrics import check_metrics

    try:
        metrics, theory, target = check_metrics(doc.get("metrics"), doc.get("theory"),
                                                doc.get("target"), kind=kind, base=base)
    except ValueError as exc:
        raise _err(exc.args[1] if len(exc.args) > 1 else "metrics", str(exc.args[0]),
                   src) from None
    record = doc.get("record", True)
    if not isinstance(record, bool):
        raise _err("record", f"must be true or false, got {record!r}", src)
    optimize = doc.get("optimize", {})
    if not isinstance(optimize, Mapping):
        raise _err("optimize", f"must be a table, got {optimize!r}", src)
    out = Study(name=name, description=description, kind=kind, base=base, case=case,
                base_dir=base_dir, parameters=params, design=design, samples=samples,
                seed=seed, metrics=metrics, theory=theory, target=target, record=record,
                optimize=_canonical(dict(optimize)), source=src)
    if optimize:
        from origami.studies.optimize import check_optimize

        check_optimize(out)
    return out


def _check_scene(doc: dict, base_dir: str | None, key: str, src: str | None,
                 prefix: str) -> None:
    from origami.sim.scene import load_scene

    try:
        load_scene(doc, base_dir=base_dir)
    except OrigamiError as exc:
        raise _err(key, prefix + str(exc), src) from None
