"""Building the crease pattern a scene names, with its size estimated before it is built.

A ``pattern.library`` call has its parameters checked against the function's signature
(types from the defaults) and its vertex count estimated from them
(:data:`~origami.sim.scene.schema.MAX_PATTERN_VERTICES`); a ``pattern.mesh.max_area`` has
its triangle count estimated as sheet area / max_area
(:data:`~origami.sim.scene.schema.MAX_MESH_TRIANGLES`).  Both are refused, naming the key
and a remedy, before anything large is allocated.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import CreasePattern
from origami.sim.scene.fields import Checker, show
from origami.sim.scene.schema import MAX_MESH_TRIANGLES, MAX_PATTERN_VERTICES, PatternSource

__all__ = ["estimate_vertices", "load_pattern"]


def _library_call(ck: Checker, src: PatternSource) -> CreasePattern:
    from origami.pattern.library import LIBRARY

    func = LIBRARY.get(src.library)
    if func is None:
        raise ck.err("pattern.library", f"unknown pattern {show(src.library)}; available: "
                     f"{', '.join(sorted(LIBRARY))}")
    params = inspect.signature(func).parameters
    for name in src.params:
        if name not in params:
            raise ck.err(f"pattern.params.{name}", f"unknown parameter of {src.library}; "
                         f"accepted: {', '.join(params)}")
    estimate = estimate_vertices(func, src.params, ck)
    if estimate > MAX_PATTERN_VERTICES:
        # (a product of huge integer counts can exceed the float range: say so, don't format it)
        about = f"{estimate:.3g}" if estimate < 1e300 else "more than 1e300"
        raise ck.err("pattern.params", f"{src.library} with these parameters would have about "
                     f"{about} vertices, more than the {MAX_PATTERN_VERTICES} accepted "
                     "(MAX_PATTERN_VERTICES); use smaller counts")
    try:
        return func(**src.params)
    except TypeError as exc:
        raise ck.err("pattern.params", f"wrong parameters for {src.library}: {exc}") from None


def estimate_vertices(func, params: Mapping, ck: Checker | None = None) -> int:
    """Vertex count of ``func(**params)`` estimated from its parameters, checking each
    against the type of its default (a :class:`Checker` reports wrong ones).

    The product, over the parameters given or defaulted, of ``count + 1`` for integers
    and ``len + 1`` for lists; a count left to None (``triangulated_grid``'s ``m``, which
    then equals ``n``) gets the largest factor.  For every library pattern the true count
    is within 1.25 x the estimate plus a constant (tests/sim/test_scene.py).

    >>> from origami.pattern.library import miura_ori
    >>> estimate_vertices(miura_ori, {"m": 20, "n": 20}), miura_ori(m=20, n=20).num_vertices
    (441, 441)
    """
    ck = ck or Checker(None)
    factors, unknown = [], 0
    for name, p in inspect.signature(func).parameters.items():
        default = None if p.default is inspect.Parameter.empty else p.default
        if name in params:
            factors.append(_check_param(ck, params[name], default, f"pattern.params.{name}"))
        elif default is None:
            unknown += 1
        else:
            factors.append(_default_factor(name, default))
    return math.prod(factors) * max(factors, default=1) ** unknown


def _default_factor(name: str, default: Any) -> int:
    if isinstance(default, bool) or name == "seed":
        return 1
    if isinstance(default, int):
        return default + 1
    if isinstance(default, list | tuple):
        return len(default) + 1
    return 1


def _check_param(ck: Checker, value: Any, default: Any, key: str) -> int:
    """Check one library parameter against the type of its default; return its factor in
    the vertex-count estimate (``count + 1`` for integers, ``len + 1`` for lists)."""
    if isinstance(default, bool):
        ck.boolean(value, key)
        return 1
    if isinstance(default, int):
        if key.endswith(".seed"):
            ck.integer(value, key, 0)
            return 1
        return ck.integer(value, key, 0) + 1
    if isinstance(default, float):
        ck.number(value, key)
        return 1
    if isinstance(default, str):
        ck.string(value, key)
        return 1
    if isinstance(default, list | tuple) and default:  # a list like its default's items
        items = ck.list(value, key)
        for i, x in enumerate(items):
            _check_param(ck, x, default[0], f"{key}[{i}]")
        return len(items) + 1
    # no default or None: anything JSON-like, but finite numbers only
    if isinstance(value, list | tuple):
        for i, x in enumerate(value):
            _check_param(ck, x, None, f"{key}[{i}]")
        return len(value) + 1
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return 1
    if isinstance(value, int | float):
        ck.number(value, key)
        return int(value) + 1 if isinstance(value, int) and value > 0 else 1
    raise ck.err(key, f"must be a number, a string, true/false or a list, got {show(value)}")


def load_pattern(ck: Checker, src: PatternSource, base_dir: str | None) -> CreasePattern:
    try:
        if src.file is not None:
            path = Path(src.file)
            if not path.is_absolute():
                path = Path(base_dir or ".") / path
            if not path.is_file():
                raise ck.err("pattern.file", f"no such file: {path}")
            from origami.pattern import io as pio

            cp = pio.load(str(path))
        elif src.library is not None:
            cp = _library_call(ck, src)
        else:
            from origami.pattern.fold_io import fold_to_pattern

            cp = fold_to_pattern(src.fold)
    except PatternError as exc:
        raise ck.err("pattern", str(exc)) from None
    if src.scale != 1.0:
        cp = cp.replace(vertices_coords=cp.vertices_coords * src.scale)
    if cp.faces_vertices is None:
        from origami.pattern.faces import with_faces

        try:
            cp = with_faces(cp)
        except PatternError as exc:
            raise ck.err("pattern", str(exc)) from None
    _check_mesh_size(ck, cp, src.mesh)
    return cp


def _check_mesh_size(ck: Checker, cp: CreasePattern, mesh: Mapping) -> None:
    """Refuse a refinement whose triangle count (sheet area / max_area) exceeds the limit."""
    max_area = mesh.get("max_area")
    if max_area is None:
        return
    xyz = np.zeros((cp.num_vertices, 3))
    coords = np.asarray(cp.vertices_coords, dtype=float)
    xyz[:, :coords.shape[1]] = coords
    area = 0.0
    for face in cp.faces_vertices:
        p = xyz[list(face)]
        area += 0.5 * float(np.linalg.norm(np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)))
    estimate = area / max_area + len(cp.faces_vertices)
    if not estimate <= MAX_MESH_TRIANGLES:
        need = area / max(MAX_MESH_TRIANGLES - len(cp.faces_vertices), 1)
        raise ck.err("pattern.mesh.max_area",
                     f"largest triangle area {max_area:g} m^2 would cut the {area:.3g} m^2 "
                     f"sheet into about {estimate:.3g} triangles, more than the "
                     f"{MAX_MESH_TRIANGLES} accepted (MAX_MESH_TRIANGLES); use max_area >= "
                     f"{need:.3g}")
