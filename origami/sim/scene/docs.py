"""The schema table and the JSON Schema, both derived from the schema declaration.

``python -m origami.sim.scene`` rewrites ``docs/scene.md`` (when run from a source
checkout) and ``origami/data/schema/scene.schema.json`` (the file the GUI serves);
``--check`` only reports whether they are stale (exit 1).

>>> rows = schema_rows()
>>> [r.key for r in rows if r.key.startswith("material.")][:2]
['material.young', 'material.poisson']
>>> scene_json_schema()["properties"]["material"]["properties"]["young"]["maximum"]
10000000000000.0
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

from origami.atomic import atomic_write_text
from origami.sim.scene.fields import Meta, field_default, has_default, schema_fields
from origami.sim.scene.schema import SCHEMA_VERSION, STRING_SHORTHANDS, Scene
from origami.sim.scene.signals import SIGNAL_PARAMS

__all__ = ["SchemaRow", "scene_json_schema", "scene_markdown", "schema_rows", "schema_table",
           "write_schema_files"]

_ROOT = Path(__file__).resolve().parents[3]
#: The generated docs page (in a source checkout).
DOCS_PATH = _ROOT / "docs" / "scene.md"
#: The generated JSON Schema (package data, served by the GUI).
JSON_SCHEMA_PATH = Path(__file__).resolve().parents[2] / "data" / "schema" / "scene.schema.json"
REGENERATE = "python -m origami.sim.scene"


@dataclasses.dataclass(frozen=True)
class SchemaRow:
    """One documented key: path, kind, unit, default, accepted values, label, meaning."""

    key: str
    kind: str
    unit: str
    default: str
    accepted: str
    label: str
    doc: str


def _default_text(f, m: Meta) -> str:
    if m.required:
        return "required"
    if not has_default(f, m):
        return ""
    d = field_default(f, m)
    if d is None:  # "none", or filled in by a rule (actuator names act<i>)
        return m.auto or ("" if f.default is dataclasses.MISSING else "none")
    if dataclasses.is_dataclass(d) or (isinstance(d, dict) and not d) or d == ():
        return ""
    if isinstance(d, tuple):
        return "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in d) + "]"
    if isinstance(d, bool):
        return str(d).lower()
    if isinstance(d, float):
        return f"{d:g}"
    if hasattr(d, "kind") and hasattr(d, "params"):  # a Signal
        return "constant 0"
    return str(d)


def _accepted(m: Meta) -> str:
    if m.kind == "choice":
        return " ".join(m.choices)
    if m.kind in ("number", "integer", "vector"):
        rng = m.range_text()
        if m.kind == "vector":
            sizes = (m.size,) if isinstance(m.size, int) else m.size
            n = " or ".join(str(s) for s in sizes if s) or "any"
            rng = f"{n} numbers" + (f", each {rng}" if rng else "")
        if m.auto:
            rng = f"{rng} or {m.auto!r}" if rng else repr(m.auto)
        return rng
    if m.kind == "custom" and (m.lo is not None or m.hi is not None):
        return f"each {m.range_text()}"
    return ""


def _rows(cls: type, prefix: str, out: list[SchemaRow]) -> None:
    for f, m, dk in schema_fields(cls):
        key = f"{prefix}{dk}"
        if m.kind == "section":
            out.append(SchemaRow(key, "table", "", "", "", m.label, m.doc))
            _rows(m.cls, f"{key}.", out)
            continue
        if m.kind == "list":
            out.append(SchemaRow(key, "list of tables", "", "[]", "", m.label, m.doc))
            _rows(m.cls, f"{key}[i].", out)
            continue
        kind = m.kind
        acc = _accepted(m)
        if m.kind == "map":
            kind = "table by index" + (' or "all"' if m.all_key else "")
            if m.cls is not None:
                acc = "tables like " + key.rsplit(".", 1)[0] + ".default"
            elif m.item is not None:
                acc = _accepted(m.item)
        out.append(SchemaRow(key, kind, m.unit or (m.item.unit if m.item else ""),
                             _default_text(f, m), acc, m.label, m.doc))
        for extra, doc in m.extra:
            out.append(SchemaRow(f"{prefix}{extra}", "custom", "", "", "", m.label, doc))
        if m.parse == "signal":
            for kind_name, params in SIGNAL_PARAMS.items():
                for name, pm in params.items():
                    dflt = "required" if pm.required else (
                        "" if pm.missing is None else str(pm.missing))
                    out.append(SchemaRow(f"{key}.{name} ({kind_name})", pm.kind, pm.unit,
                                         dflt, _accepted(pm), pm.label, pm.doc))


def schema_rows() -> list[SchemaRow]:
    """Every documented key of a scene document, in declaration order."""
    out: list[SchemaRow] = []
    _rows(Scene, "", out)
    return out


def schema_table() -> str:
    """The schema as a reStructuredText table (for the module docstring)."""
    rows = schema_rows()
    w = max(len(r.key) for r in rows) + 4
    lines = []
    for r in rows:
        bits = [r.doc]
        if r.unit:
            bits.append(r.unit)
        if r.accepted:
            bits.append(r.accepted)
        if r.default:
            bits.append(f"default {r.default}")
        lines.append(f"``{r.key}``".ljust(w) + "  " + "; ".join(b for b in bits if b))
    bar = "=" * w + "  " + "=" * 60
    return "\n".join([bar, "key".ljust(w) + "  meaning; unit; accepted; default", bar, *lines,
                      bar])


def _md(text: str) -> str:
    return text.replace("|", "\\|")


def scene_markdown() -> str:
    """The text of ``docs/scene.md``."""
    head = [
        "# Scene documents (schema version 1)",
        "",
        f"<!-- generated by `{REGENERATE}` from origami/sim/scene/schema.py; do not edit -->",
        "",
        "A scene is a JSON or TOML document read by `origami.sim.scene.load_scene`. Lengths "
        "are in metres, masses in kg, angles in degrees, times in seconds. Only `version` and "
        "`pattern` are required; a JSON `null` is the same as leaving an optional key out. "
        "A wrong value is refused with one line naming its key path "
        "(`joints[2].axis: ...`). The same declaration gives the JSON Schema "
        "(`origami.sim.scene.scene_json_schema()`, file "
        "`origami/data/schema/scene.schema.json`).",
        "",
        "| key | label | kind | unit | default | accepted | meaning |",
        "|---|---|---|---|---|---|---|",
    ]
    body = [f"| `{_md(r.key)}` | {_md(r.label)} | {r.kind} | {_md(r.unit)} | "
            f"{_md(r.default)} | {_md(r.accepted)} | {_md(r.doc)} |" for r in schema_rows()]
    return "\n".join(head + body) + "\n"


# ----------------------------------------------------------------------------- JSON Schema
def _json_value(m: Meta) -> dict:
    if m.kind == "custom":
        out = dict(m.json or {})
    elif m.kind == "number" or m.kind == "integer":
        out = {"type": m.kind}
        if m.lo is not None:
            out["exclusiveMinimum" if m.lo_open else "minimum"] = m.lo
        if m.hi is not None:
            out["exclusiveMaximum" if m.hi_open else "maximum"] = m.hi
    elif m.kind == "string":
        out = {"type": "string"}
    elif m.kind == "bool":
        out = {"type": "boolean"}
    elif m.kind == "choice":
        out = {"enum": list(m.choices)}
        if m.aliases:
            out = {"anyOf": [out, {"enum": list(m.aliases)}]}
    elif m.kind == "vector":
        item = _json_value(dataclasses.replace(m, kind="number"))
        out = {"type": "array", "items": item}
        sizes = (m.size,) if isinstance(m.size, int) else m.size
        if 0 not in sizes:
            out["minItems"], out["maxItems"] = min(sizes), max(sizes)
    elif m.kind == "section":
        out = _json_section(m.cls)
        if m.cls in STRING_SHORTHANDS:
            out = {"anyOf": [{"type": "string"}, out]}
    elif m.kind == "list":
        out = {"type": "array", "items": _json_section(m.cls)}
    else:  # map
        item = (_json_value(Meta(kind="section", cls=m.cls)) if m.cls is not None
                else _json_value(m.item))
        out = {"type": "object", "additionalProperties": item,
               "propertyNames": {"pattern": "^([0-9]+|all)$" if m.all_key else "^[0-9]+$"}}
    if m.auto:
        out = {"anyOf": [out, {"const": m.auto}]}
    return out


def _optional_section(f, m: Meta, s: dict) -> dict:
    """An optional section (default None, e.g. ground) also takes true / false."""
    if m.kind == "section" and has_default(f, m) and field_default(f, m) is None:
        return {"anyOf": [{"type": "boolean"}, s]}
    return s


def _json_section(cls: type) -> dict:
    props: dict[str, Any] = {}
    required = []
    for f, m, dk in schema_fields(cls):
        head, _, rest = dk.partition(".")
        s = _optional_section(f, m, _json_value(m))
        if m.label:
            s["title"] = m.label
        if m.doc:
            s["description"] = m.doc
        if m.unit:
            s["x-unit"] = m.unit
        d = field_default(f, m) if has_default(f, m) else None
        if isinstance(d, int | float | str | bool) and d is not None:
            s["default"] = d
        elif isinstance(d, tuple) and all(isinstance(x, int | float) for x in d):
            s["default"] = list(d)
        if rest:
            sub = props.setdefault(head, {"type": "object", "properties": {},
                                          "additionalProperties": False})
            sub["properties"][rest] = s
        else:
            props[dk] = s
        for extra, doc in m.extra:
            props[extra] = {"description": doc}
        if m.required:
            required.append(head)
    out: dict[str, Any] = {"type": "object", "properties": props, "additionalProperties": False}
    if required:
        out["required"] = required
    return out


def scene_json_schema() -> dict:
    """A JSON Schema (draft 2020-12) of scene documents, derived from the declaration.

    It checks kinds, ranges, choices and unknown keys; what needs the pattern (indices in
    range, joint names) or several keys at once is left to :func:`load_scene`.  Each
    property carries ``title`` (the user-facing label), ``description``, ``default`` and
    ``x-unit``.
    """
    out = {"$schema": "https://json-schema.org/draft/2020-12/schema",
           "$id": f"https://origami.invalid/scene-v{SCHEMA_VERSION}.schema.json",
           "title": "origami scene", **_json_section(Scene)}
    return out


def write_schema_files(*, check: bool = False) -> list[Path]:
    """Write (or with ``check``, list without writing) the stale generated files."""
    wanted = {JSON_SCHEMA_PATH: json.dumps(scene_json_schema(), indent=1) + "\n"}
    if DOCS_PATH.parent.is_dir():
        wanted[DOCS_PATH] = scene_markdown()
    stale = [p for p, text in wanted.items()
             if not p.is_file() or p.read_text(encoding="utf-8") != text]
    if not check:
        for p in stale:
            atomic_write_text(p, wanted[p])
    return stale


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=REGENERATE, description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="only report stale files (exit 1)")
    args = ap.parse_args(argv)
    stale = write_schema_files(check=args.check)
    for p in stale:
        print(f"{'stale' if args.check else 'wrote'} {p}")
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
