"""Scene descriptions: a crease pattern plus everything needed to simulate it.

A scene is a versioned JSON or TOML document (``"version": 1``) loaded by
:func:`load_scene` into a frozen tree of dataclasses (:class:`Scene`).  Every value is
checked on load; a wrong one raises :class:`~origami.errors.SceneError` naming the key path
(for example ``joints[2].axis``), the value's user-facing name and the accepted range.
:func:`scene_to_dict` gives the document back (a loaded scene round-trips through it);
:func:`dump_scene` / :func:`scene_to_toml` write it; :func:`apply_overrides` sets values by
key path; :func:`scene_json_schema` is the JSON Schema of the document.

The schema is declared once, in :mod:`origami.sim.scene.schema`: each document key is one
dataclass field carrying a :class:`~origami.sim.scene.fields.Meta` (kind, unit, range,
choices, default, meaning, label).  The parser (:mod:`.load`), the writer (:mod:`.dump`),
the table below, ``docs/scene.md`` and the JSON Schema (:mod:`.docs`) are derived from it.

Modules: ``fields`` (the Meta vocabulary and the checker), ``signals`` (control signals),
``schema`` (the declaration), ``load`` (parser and cross-checks), ``patterns``
(building the named pattern, size limits estimated first), ``dump``
(serialiser, TOML/JSON writing), ``overrides`` (key-path overrides), ``docs`` (table and
JSON Schema).

How to add a scene field
------------------------
1. Add one field to the dataclass of its section in ``origami/sim/scene/schema.py``::

       class MaterialSpec:
           ...
           shear: float = spec(1e9, kind="number", lo=0.0, lo_open=True, hi=1e13,
                               unit="Pa", label="shear modulus", doc="in-plane shear modulus")

   Kind, range, unit, default, label and meaning go into ``spec``; nothing else is needed
   for numbers, integers, strings, booleans, choices, vectors, nested tables (``kind=
   "section", cls=NewSpec``), lists of tables (``kind="list"``) and index tables
   (``kind="map"``).  A new section is a new frozen dataclass of ``spec`` fields plus one
   ``spec(NewSpec(), kind="section", cls=NewSpec, ...)`` field on :class:`Scene`.
2. Run ``python -m origami.sim.scene`` to regenerate ``docs/scene.md`` and the JSON
   Schema file (a test fails while they are stale).
3. Only if the value has its own syntax, give it ``kind="custom", parse="name", json={...}``
   and add ``name`` to ``load.CUSTOM``; only if it depends on other keys of its section,
   add a check to that section's function in ``load.RULES``; only if it is written in a
   shape other than its attribute, add to ``dump.DUMPS``.

The parser, the writer, ``scene_to_dict`` round trips, :func:`apply_overrides`, the docs
table and the JSON Schema then all know the field.

Limits
------
:data:`MAX_PATTERN_VERTICES` (vertices a ``pattern.library`` call may build, estimated from
its parameters before it runs), :data:`MAX_MESH_TRIANGLES` (triangles ``pattern.mesh``
may ask for, estimated as sheet area / ``max_area`` before meshing), :data:`MAX_LENGTH`
(every length and coordinate, m) and :data:`MAX_GRAVITY` (each gravity component, m/s^2).
Files are read by :func:`origami.documents.read_document` (UTF-8, table root, nesting and
size limits).

Examples
--------
>>> scene = load_scene({"version": 1, "pattern": {"fold": {
...     "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
...     "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
...     "edges_assignment": ["B", "B", "B", "B", "V"],
...     "faces_vertices": [[0, 1, 2], [0, 2, 3]]}},
...     "joints": [{"vertices": [0, 2], "type": "pinned"}]})
>>> scene.pattern.num_vertices, scene.joints[0].kind
(4, 'pinned')
>>> load_scene({"version": 1, "pattern": {"library": "x"}, "sim": {"duration": -1}})
Traceback (most recent call last):
...
origami.errors.SceneError: sim.duration: duration must be a finite number in (0, 1e+06], got -1

Schema (version 1)
------------------
All lengths are in metres, masses in kg, angles in degrees, times in seconds.  Only
``version`` and ``pattern`` are required.  (The table is generated from the declaration.)

"""

from __future__ import annotations

from origami.sim.scene.docs import scene_json_schema, schema_table, write_schema_files
from origami.sim.scene.dump import dump_scene, fold_to_dict, scene_to_dict, scene_to_toml
from origami.sim.scene.fields import Meta, spec
from origami.sim.scene.load import builtin_scene_path, builtin_scenes, load_scene
from origami.sim.scene.overrides import apply_overrides, override_meta
from origami.sim.scene.schema import (
    DEFAULT_FACE_RIGIDITY,
    MAX_GRAVITY,
    MAX_LENGTH,
    MAX_MESH_TRIANGLES,
    MAX_PATTERN_VERTICES,
    RECORDABLE,
    SCHEMA_VERSION,
    ActuatorSpec,
    ContactSpec,
    FoldSpec,
    GroundSpec,
    JointSpec,
    LoadingSpec,
    MaterialSpec,
    MeshOptions,
    ObjectSpec,
    PatternSource,
    Scene,
    ShapeSpec,
    SimOptions,
)
from origami.sim.scene.signals import SIGNAL_PARAMS, Signal

__all__ = [
    "ActuatorSpec",
    "ContactSpec",
    "DEFAULT_FACE_RIGIDITY",
    "FoldSpec",
    "GroundSpec",
    "JointSpec",
    "LoadingSpec",
    "MAX_GRAVITY",
    "MAX_LENGTH",
    "MAX_MESH_TRIANGLES",
    "MAX_PATTERN_VERTICES",
    "MaterialSpec",
    "MeshOptions",
    "Meta",
    "ObjectSpec",
    "PatternSource",
    "RECORDABLE",
    "SCHEMA_VERSION",
    "SIGNAL_PARAMS",
    "Scene",
    "ShapeSpec",
    "Signal",
    "SimOptions",
    "apply_overrides",
    "builtin_scene_path",
    "builtin_scenes",
    "dump_scene",
    "fold_to_dict",
    "load_scene",
    "override_meta",
    "scene_json_schema",
    "scene_to_dict",
    "scene_to_toml",
    "schema_table",
    "spec",
    "write_schema_files",
]

#: A unit square folded along its diagonal (used in examples and tests).
_SQUARE_FOLD = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}

__doc__ = (__doc__ or "") + schema_table() + "\n"
