"""Key paths into a scene document: ``material.young``, ``actuators[*].kp``, ``a[1].b``.

A study writes its parameter values into the base scene at key paths.  :func:`parse_path`
splits a path into tokens, :func:`get_path` reads the values it addresses and
:func:`apply_path` writes one (into a copy).  Every malformed or dangling path raises
:class:`~origami.studies.errors.StudyError` whose ``key`` is the path and whose
``detail`` says what is missing; callers re-raise it under the study key that held the path.
"""

from __future__ import annotations

import copy
import re
from typing import Any

from origami.studies.errors import StudyError

__all__ = ["apply_path", "get_path", "parse_path"]

_TOKEN = re.compile(r"\.?([A-Za-z0-9_\-]+)|\[(\d+|\*)\]")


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
    origami.studies.errors.StudyError: malformed key path 'a..b' at character 1
    """
    if not isinstance(path, str) or not path:
        raise StudyError(f"a key path must be a non-empty string, got {path!r}")
    out: list = []
    pos = 0
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if m is None or (pos == 0 and path[0] == ".") or (pos > 0 and m.group(1) is not None
                                                          and path[pos] != "."):
            raise StudyError(f"malformed key path {path!r} at character {pos}")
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
                raise StudyError(f"{where or 'the document'} is a {type(node).__name__}, "
                                 f"not a mapping with key {tok!r}")
            if tok not in node and not (last and create_last):
                keys = ", ".join(sorted(map(str, node))) or "none"
                raise StudyError(f"no key {tok!r} in {where or 'the document'} (keys: {keys})")
            sub = f"{where}.{tok}" if where else tok
            if last:
                yield node, tok
            else:
                yield from rec(node[tok], i + 1, sub)
            return
        if not isinstance(node, list):
            raise StudyError(f"{where or 'the document'} is a {type(node).__name__}, not a "
                             "list that can be indexed")
        idx = range(len(node)) if tok == "*" else [tok]
        if tok == "*" and not node:
            raise StudyError(f"{where} is an empty list: [*] addresses nothing")
        for k in idx:
            if k >= len(node):
                raise StudyError(f"index {k} out of range: {where} has {len(node)} entries")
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
    origami.studies.errors.StudyError: index 2 out of range: a has 2 entries
    """
    out = copy.deepcopy(doc)
    for container, key in list(_walk(out, parse_path(path), path, create_last=True)):
        container[key] = copy.deepcopy(value)
    return out
