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
origami.studies.errors.StudyError: parameters.material.yung.path: ... unknown key; ...
"""

from __future__ import annotations

import dataclasses
import itertools
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from origami.documents import check_depth, read_document
from origami.errors import OrigamiError
from origami.studies.errors import StudyError
from origami.studies.metrics import check_metrics
from origami.studies.optimize_settings import check_optimize
from origami.studies.parameters import Parameter, canonical, fingerprint, parse_parameter, run_id
from origami.studies.paths import apply_path, get_path, parse_path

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
        params = {k: canonical(v) for k, v in params.items()}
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
                from origami.validate.settings import as_settings

                as_settings(run.settings)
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
        return canonical({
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
    origami.studies.errors.StudyError: samples: the lhs design needs samples (an integer >= 1)
    """
    if isinstance(study, Study):
        return study
    src = None
    here = None
    if isinstance(study, Mapping):
        check_depth(study, error=StudyError)
        doc = dict(study)
    elif not isinstance(study, str | os.PathLike):
        raise StudyError(f"a study is a table (mapping) or a file path, got "
                         f"{type(study).__name__}")
    else:
        path = Path(study)
        src = str(path)
        if not path.is_file():
            raise StudyError("no such study file", source=src)
        doc = read_document(path, error=StudyError)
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
        from origami.validate.cases import CASES, Settings
        from origami.validate.settings import as_settings

        kind, case, base_dir = "case", doc["case"], None
        if case not in CASES:
            raise _err("case", f"unknown validation case {case!r}; cases: "
                       f"{', '.join(CASES)}", src)
        fields = [f.name for f in dataclasses.fields(Settings)]
        for k in fixed:
            if k not in fields:
                raise _err(f"set.{k}", f"not a validation setting; settings: "
                           f"{', '.join(fields)}", src)
        base = canonical(dict(fixed))
        try:
            as_settings(base)
        except (OrigamiError, TypeError) as exc:
            raise _err("set", str(exc), src) from None
    else:
        kind, case = "scene", None
        base, base_dir = _base_scene(doc["scene"], src, here)
        for k, v in fixed.items():
            try:
                base = apply_path(base, k, canonical(v))
            except StudyError as exc:
                raise _err(f"set.{k}", exc.detail, src) from None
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
    params = tuple(parse_parameter(n, {k: v for k, v in p.items() if k != "name"}, key, src,
                                    kind) for n, p, key in items)
    if kind == "scene":
        for p, (_, _, key) in zip(params, items, strict=True):
            for i, (tp, _, _) in enumerate(p.targets):
                tkey = f"{key}.path" if len(p.targets) == 1 else f"{key}.path[{i}]"
                try:
                    apply_path(base, tp, 0)
                except StudyError as exc:
                    raise _err(tkey, f"{tp!r}: {exc.detail}", src) from None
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
    metrics, theory, target = check_metrics(doc.get("metrics"), doc.get("theory"),
                                            doc.get("target"), kind=kind, base=base,
                                            source=src)
    record = doc.get("record", True)
    if not isinstance(record, bool):
        raise _err("record", f"must be true or false, got {record!r}", src)
    optimize = doc.get("optimize", {})
    if not isinstance(optimize, Mapping):
        raise _err("optimize", f"must be a table, got {optimize!r}", src)
    out = Study(name=name, description=description, kind=kind, base=base, case=case,
                base_dir=base_dir, parameters=params, design=design, samples=samples,
                seed=seed, metrics=metrics, theory=theory, target=target, record=record,
                optimize=canonical(dict(optimize)), source=src)
    if optimize:
        check_optimize(out)
    return out


def _check_scene(doc: dict, base_dir: str | None, key: str, src: str | None,
                 prefix: str) -> None:
    from origami.sim.scene import load_scene

    try:
        load_scene(doc, base_dir=base_dir)
    except OrigamiError as exc:
        raise _err(key, prefix + str(exc), src) from None
