"""One reader for the package's JSON and TOML documents (scenes, studies, GUI files).

:func:`read_document` turns a file, bytes or text into a plain ``dict`` and refuses, with one
line naming the file and the problem, everything a hostile or broken file can do to a naive
``json.load``: bytes that are not UTF-8 (the offset is named), a root that is not a table,
nesting deeper than :data:`MAX_DEPTH` (no ``RecursionError``), more than :data:`MAX_BYTES`,
and JSON's non-standard ``NaN`` / ``Infinity`` tokens.  The caller chooses the error class,
so a scene file raises :class:`~origami.errors.SceneError` and a study file its own.

Examples
--------
>>> read_document(b'{"version": 1, "pattern": {"library": "miura_ori"}}', fmt="json")
{'version': 1, 'pattern': {'library': 'miura_ori'}}
>>> read_document(b'version = 1', fmt="toml")
{'version': 1}
>>> read_document(b'[1, 2]', fmt="json", label="a.json")
Traceback (most recent call last):
...
origami.errors.SceneError: a.json: the document must be a JSON object (a table), got list
>>> read_document(b'{"a": NaN}', fmt="json")
Traceback (most recent call last):
...
origami.errors.SceneError: not valid JSON: NaN is not a JSON number (use a finite number)
>>> read_document(b'[' * 100000, fmt="json")
Traceback (most recent call last):
...
origami.errors.SceneError: not valid JSON: nested deeper than 64 levels
"""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from typing import Any

from origami.errors import OrigamiError, SceneError

__all__ = ["MAX_BYTES", "MAX_DEPTH", "check_depth", "document_format", "read_document"]

#: Largest document read, in bytes (a scene with an inline 10^5-vertex FOLD is ~10 MB).
MAX_BYTES: int = 64 * 2**20
#: Deepest nesting of arrays and tables accepted (real documents use fewer than 10).
MAX_DEPTH: int = 64


def document_format(path: str | os.PathLike) -> str:
    """``"toml"`` for a ``.toml`` file, else ``"json"``.

    >>> document_format("a/b.TOML"), document_format("scene.json")
    ('toml', 'json')
    """
    return "toml" if Path(path).suffix.lower() == ".toml" else "json"


def _max_depth_of_text(text: str, limit: int) -> bool:
    """True when the bracket nesting of ``text`` (outside strings) exceeds ``limit``.

    A cheap linear scan done before parsing, so that neither the JSON scanner nor
    ``tomllib`` can recurse past Python's stack.  Brackets inside strings are skipped
    (JSON and TOML basic strings with backslash escapes, TOML literal strings).
    """
    depth = 0
    quote = ""
    escape = False
    for ch in text:
        if quote:
            if escape:
                escape = False
            elif ch == "\\" and quote == '"':
                escape = True
            elif ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return True
        elif ch in "]}":
            depth -= 1
    return False


def check_depth(doc: Any, *, max_depth: int = MAX_DEPTH,
                error: type[OrigamiError] = SceneError, label: str | None = None) -> None:
    """Refuse a parsed document (or a caller's dict) nested deeper than ``max_depth``.

    Iterative, so a 10^5-deep list cannot exhaust Python's stack; documents read by
    :func:`read_document` are already checked, this is for mappings given directly.

    >>> check_depth({"a": [[1, 2], {"b": []}]})
    >>> check_depth({"a": [[[]]]}, max_depth=2)
    Traceback (most recent call last):
    ...
    origami.errors.SceneError: nested deeper than 2 levels
    """
    stack = [(doc, 1)]
    while stack:
        obj, depth = stack.pop()
        if isinstance(obj, dict | list | tuple):
            if depth > max_depth:
                raise error(f"nested deeper than {max_depth} levels", source=label)
            items = obj.values() if isinstance(obj, dict) else obj
            stack.extend((v, depth + 1) for v in items if isinstance(v, dict | list | tuple))


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a JSON number (use a finite number)")


def read_document(source: str | os.PathLike | bytes, *, fmt: str | None = None,
                  error: type[OrigamiError] = SceneError, label: str | None = None,
                  max_bytes: int = MAX_BYTES, max_depth: int = MAX_DEPTH) -> dict[str, Any]:
    """Read a JSON or TOML document whose root is a table.

    Parameters
    ----------
    source : path or bytes
        A file path, or the document's bytes.
    fmt : {"json", "toml"}, optional
        The format; default from the file suffix (``.toml`` is TOML, anything else JSON).
        Required for bytes.
    error : OrigamiError subclass
        Raised for every problem, with ``source=`` naming the file (default
        :class:`~origami.errors.SceneError`).
    label : str, optional
        What to call the document in messages (default: the path, nothing for bytes).
    max_bytes, max_depth : int
        Size and nesting limits (:data:`MAX_BYTES`, :data:`MAX_DEPTH`).

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    OrigamiError
        Of class ``error``: missing or unreadable file, too large, not UTF-8, invalid
        JSON/TOML, too deeply nested, NaN/Infinity in JSON, or a root that is not a table.
    """
    if isinstance(source, bytes | bytearray):
        data = bytes(source)
        if fmt is None:
            raise TypeError("read_document: give fmt= for bytes")
        where = label
    else:
        path = Path(source)
        where = label if label is not None else str(path)
        fmt = fmt or document_format(path)
        try:
            size = path.stat().st_size
            if size > max_bytes:
                raise error(f"the file has {size} bytes, more than the {max_bytes} accepted",
                            source=where)
            data = path.read_bytes()
        except FileNotFoundError:
            raise error("no such file", source=where) from None
        except IsADirectoryError:
            raise error("is a folder, not a file", source=where) from None
        except OSError as exc:
            raise error(f"cannot be read ({exc.strerror or exc})", source=where) from None
    if len(data) > max_bytes:
        raise error(f"the document has {len(data)} bytes, more than the {max_bytes} accepted",
                    source=where)
    name = "TOML" if fmt == "toml" else "JSON"
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"not UTF-8 text: byte {exc.start} is 0x{data[exc.start]:02x}; save the file "
                    "as UTF-8", source=where) from None
    if _max_depth_of_text(text, max_depth):
        raise error(f"not valid {name}: nested deeper than {max_depth} levels", source=where)
    try:
        if fmt == "toml":
            doc = tomllib.loads(text)
        else:
            doc = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:  # pragma: no cover - the depth scan above comes first
        raise error(f"not valid {name}: nested deeper than {max_depth} levels",
                    source=where) from None
    except ValueError as exc:  # json.JSONDecodeError and tomllib.TOMLDecodeError
        msg = " ".join(str(exc).split())
        raise error(f"not valid {name}: {msg}", source=where) from None
    if not isinstance(doc, dict):
        raise error(f"the document must be a {name} object (a table), got "
                    f"{type(doc).__name__}", source=where)
    return doc
