"""Scene loading and validation: every wrong value names its key path."""

from __future__ import annotations

import json
import math
import re
import time
from pathlib import Path

import numpy as np
import pytest

from origami.errors import SceneError
from origami.sim.scene import (
    Signal,
    apply_overrides,
    builtin_scene_path,
    dump_scene,
    load_scene,
    scene_json_schema,
    scene_to_dict,
    scene_to_toml,
    write_schema_files,
)

SQUARE = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}


def doc(**extra):
    d = {"version": 1, "pattern": {"fold": SQUARE}}
    d.update(extra)
    return d


@pytest.mark.parametrize(
    "extra, key, phrase",
    [
        ({"version": 2}, "version", "must be 1"),
        ({"bogus": 1}, "bogus", "unknown key"),
        ({"sim": {"timestep": -1}}, "sim.timestep", "(0, 1]"),
        ({"sim": {"timestep": "fast"}}, "sim.timestep", "auto"),
        ({"sim": {"integrator": "implicitfast"}}, "sim.integrator", "discrete"),
        ({"sim": {"solver": "PGS"}}, "sim.solver", "CG"),
        ({"sim": {"layout": "faces"}}, "sim.layout", "per_face"),
        ({"sim": {"record": ["positions", "vorticity"]}}, "sim.record[1]", "fold_angles"),
        ({"material": {"poisson": 0.5}}, "material.poisson", "[0, 0.5)"),
        ({"material": {"young": 0}}, "material.young", "(0, 1e+13]"),
        ({"material": {"face_rigidity": 0.5}}, "material.face_rigidity", "[1, 1e+06]"),
        ({"joints": [{"vertex": 1, "type": "pinned"}, {"vertex": 2, "axis": [0, 0, 0]}]},
         "joints[1].axis", "non-zero"),
        ({"joints": [{"vertex": 1, "axes": "xw"}]}, "joints[0].axes", "xyz"),
        ({"joints": [{"vertex": 9, "type": "pinned"}]}, "joints[0].vertex", "0..3"),
        ({"joints": [{"vertices": [1, 1], "type": "pinned"}]}, "joints[0].vertices[1]",
         "already"),
        ({"joints": [{"vertex": 1, "type": "pinned", "axes": "x"}]}, "joints[0].axes",
         "slide"),
        ({"actuators": [{"joint": "v0_x", "type": "position"}]}, "actuators[0].kp", "required"),
        ({"actuators": [{"joint": "v0_x", "kp": -3}]}, "actuators[0].kp", "> 0"),
        ({"vertices": "pinned", "actuators": [{"joint": "v0_x", "kp": 3}]},
         "actuators[0].joint", "pinned"),
        ({"actuators": [{"joint": "v0_x", "kp": 3, "ctrlrange": [1, 0]}]},
         "actuators[0].ctrlrange", "lo < hi"),
        ({"actuators": [{"joint": "v0_x", "kp": 3, "signal": {"type": "piecewise",
                                                                "times": [0, 1, 1],
                                                                "values": [0, 1, 2]}}]},
         "actuators[0].signal.times", "increasing"),
        ({"actuators": [{"joint": "v0_x", "kp": 3, "signal": {"type": "sine"}}]},
         "actuators[0].signal.amplitude", "required"),
        ({"actuators": [{"joint": "v0_x", "kp": 1}, {"joint": "v1_x", "kp": 1,
                                                      "name": "act0"}]},
         "actuators[1].name", "duplicate"),
        ({"objects": [{"shape": "sphere", "size": [-1], "mass": 1}]}, "objects[0].size[0]",
         "sphere radius must be a finite number in (0, 1e+06]"),
        ({"objects": [{"shape": "cone", "size": [1], "mass": 1}]}, "objects[0].shape",
         "sphere"),
        ({"objects": [{"shape": "sphere", "size": [1]}]}, "objects[0].mass", "required"),
        ({"objects": [{"name": "ground", "shape": "sphere", "size": [1], "mass": 1}]},
         "objects[0].name", "other than"),
        ({"folds": {"default": {"model": "spring"}}}, "folds.default.stiffness", "required"),
        ({"folds": {"default": {"model": "free", "stiffness": 1}}}, "folds.default.stiffness",
         "free"),
        ({"folds": {"edges": {"0": {"model": "free"}}}}, "folds.edges.0", "fold edge"),
        ({"folds": {"edges": {"4": {"rest_angle": 200, "stiffness": 1}}}},
         "folds.edges.4.rest_angle", "[-180, 180]"),
        ({"shape": {"vertices": {"7": [0, 0, 0]}}}, "shape.vertices.7", "0..3"),
        ({"shape": {"vertices": {"1": [0, 0]}}}, "shape.vertices.1", "3 numbers"),
        ({"gravity": [0, 0, float("nan")]}, "gravity[2]", "number"),
        ({"contact": {"self_collision": "maybe"}}, "contact.self_collision", "bvh"),
    ],
)
def test_wrong_values_name_key_path(extra, key, phrase):
    with pytest.raises(SceneError) as info:
        load_scene(doc(**extra))
    assert info.value.key == key, str(info.value)
    assert phrase in str(info.value)


def test_pattern_sources(tmp_path):
    with pytest.raises(SceneError, match="exactly one"):
        load_scene({"version": 1, "pattern": {}})
    with pytest.raises(SceneError, match="unknown pattern 'nope'"):
        load_scene({"version": 1, "pattern": {"library": "nope"}})
    with pytest.raises(SceneError) as info:
        load_scene({"version": 1, "pattern": {"library": "degree4_vertex",
                                              "params": {"sides": 3}}})
    assert info.value.key == "pattern.params.sides"
    s = load_scene({"version": 1, "pattern": {"library": "degree4_vertex",
                                              "params": {"radius": 0.1}}})
    assert s.pattern.num_vertices == 5
    # a relative pattern file next to a TOML scene
    (tmp_path / "sq.fold").write_text(json.dumps(SQUARE))
    (tmp_path / "s.toml").write_text('version = 1\n[pattern]\nfile = "sq.fold"\n'
                                     '[sim]\nduration = 0.5\n')
    s = load_scene(tmp_path / "s.toml")
    assert s.pattern.num_vertices == 4 and s.sim.duration == 0.5 and s.name == "s"
    with pytest.raises(SceneError, match="no such file"):
        load_scene({"version": 1, "pattern": {"file": "missing.fold"}},
                   base_dir=str(tmp_path))
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(SceneError, match="not valid JSON"):
        load_scene(tmp_path / "bad.json")


def test_round_trip_main_scene():
    s = load_scene(builtin_scene_path())
    d = scene_to_dict(s)
    s2 = load_scene(json.loads(json.dumps(d)))
    assert scene_to_dict(s2) == d
    assert s2 == s  # frozen dataclass equality (the pattern is compared by its source)


def test_signals():
    assert Signal("constant", {"value": 2.5})(10.0) == 2.5
    r = Signal("ramp", {"from": 1.0, "to": 3.0, "start": 1.0, "end": 2.0})
    assert [r(t) for t in (0.0, 1.5, 5.0)] == [1.0, 2.0, 3.0]
    p = Signal("piecewise", {"times": [0.0, 1.0, 2.0], "values": [0.0, 1.0, 0.0],
                             "interp": "step"})
    assert [p(t) for t in (0.5, 1.0, 1.5, 9.0)] == [0.0, 1.0, 1.0, 0.0]
    s = Signal("sine", {"amplitude": 1.0, "frequency": 1.0, "phase": 90.0, "offset": 1.0,
                        "start": 1.0})
    assert s(0.5) == 1.0 and s(1.0) == pytest.approx(2.0, abs=1e-12)


def test_callable_controls_replace_signal():
    s = load_scene(doc(actuators=[{"joint": "v1_z", "kp": 5, "name": "lift"}]),
                   controls={"lift": lambda t: 2 * t})
    assert s.actuators[0].signal(0.25) == 0.5
    with pytest.raises(SceneError, match="no actuator named 'nope'"):
        load_scene(doc(), controls={"nope": abs})
    with pytest.raises(SceneError, match="callable"):
        scene_to_dict(s)


# ----------------------------------------------------------------------------- round trips
ROOT = Path(__file__).resolve().parents[2]
SCENE_FILES = sorted([*ROOT.glob("examples/*.json"), *ROOT.glob("examples/*.toml"),
                      *ROOT.glob("origami/data/*.json"), *ROOT.glob("origami/data/*.toml")])


def test_every_example_scene_is_found():
    names = {p.name for p in SCENE_FILES}
    assert {"main_scene.json", "miura_drop.json", "single_crease_drop.toml"} <= names


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.name)
def test_round_trip_every_example_scene(path, tmp_path):
    """load -> dict -> load gives an equal scene; so do TOML and JSON files written by
    dump_scene (the pattern itself is compared by its coordinates and edges)."""
    s = load_scene(path)
    d = scene_to_dict(s)
    again = load_scene(json.loads(json.dumps(d)), base_dir=str(path.parent))
    assert again == s and scene_to_dict(again) == d
    suffixes = [".toml", ".json"]
    if "null" in json.dumps(d):  # a FOLD with null entries: TOML has no null
        with pytest.raises(SceneError, match="TOML cannot write") as info:
            dump_scene(s, tmp_path / "copy.toml")
        assert info.value.key.startswith("pattern.fold.")
        assert not (tmp_path / "copy.toml").exists()
        suffixes = [".json"]
    for suffix in suffixes:
        out = dump_scene(s, tmp_path / f"copy{suffix}")
        back = load_scene(out, base_dir=str(path.parent))
        assert back == s, suffix
        np.testing.assert_array_equal(back.pattern.vertices_coords, s.pattern.vertices_coords)
        np.testing.assert_array_equal(back.pattern.edges_vertices, s.pattern.edges_vertices)
    if ".toml" in suffixes:
        assert scene_to_toml(d) == scene_to_toml(s)


def test_toml_writer_output_reads_back_with_tomllib():
    import tomllib

    s = load_scene(builtin_scene_path()).replace(pattern_source=load_scene(
        doc()).pattern_source)
    d = scene_to_dict(s)
    assert "[[actuators]]" in scene_to_toml(s) and tomllib.loads(scene_to_toml(s)) == d


# ----------------------------------------------------------------------------- generated docs
def test_generated_docs_and_json_schema_are_current():
    stale = write_schema_files(check=True)
    assert not stale, (f"stale generated files {[str(p) for p in stale]}: run "
                       "`python -m origami.sim.scene` and commit the result")


def test_docs_table_lists_every_declared_key():
    from origami.sim.scene.docs import schema_rows

    keys = {r.key for r in schema_rows()}
    for k in ("version", "material.face_rigidity", "joints[i].vertex", "joints[i].axis",
              "actuators[i].kp", "actuators[i].signal.to (ramp)", "objects[i].mesh",
              "sim.iterations", "folds.default.rest_angle", "folds.edges", "ground.height",
              "pattern.mesh.max_area", "gravity"):
        assert k in keys, k
    import origami.sim.scene as scene_package

    assert "``material.young``" in scene_package.__doc__  # the table in the docstring


def _validate(schema: dict, x, where="") -> list[str]:
    """A small independent validator for the JSON Schema subset the scene schema uses."""
    errs: list[str] = []
    if "anyOf" in schema:
        if all(_validate(s, x, where) for s in schema["anyOf"]):
            errs.append(f"{where}: matches no alternative")
        return errs
    if "const" in schema and x != schema["const"]:
        errs.append(f"{where}: != {schema['const']!r}")
    if "enum" in schema and x not in schema["enum"]:
        errs.append(f"{where}: not in {schema['enum']}")
    t = schema.get("type")
    types = {"number": (int, float), "integer": (int,), "string": (str,), "boolean": (bool,),
             "array": (list,), "object": (dict,)}
    if t is not None:
        ok = isinstance(x, types[t]) and not (t in ("number", "integer")
                                              and isinstance(x, bool))
        if not ok:
            return [f"{where}: not {t}"]
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        for kw, bad in (("minimum", x < schema.get("minimum", -math.inf)),
                        ("maximum", x > schema.get("maximum", math.inf)),
                        ("exclusiveMinimum", x <= schema.get("exclusiveMinimum", -math.inf)),
                        ("exclusiveMaximum", x >= schema.get("exclusiveMaximum", math.inf))):
            if bad:
                errs.append(f"{where}: {kw}")
    if isinstance(x, list):
        if len(x) < schema.get("minItems", 0) or len(x) > schema.get("maxItems", 10**9):
            errs.append(f"{where}: length {len(x)}")
        if "items" in schema:
            for i, v in enumerate(x):
                errs += _validate(schema["items"], v, f"{where}[{i}]")
    if isinstance(x, dict):
        props = schema.get("properties", {})
        for k in schema.get("required", []):
            if k not in x:
                errs.append(f"{where}.{k}: required")
        for k, v in x.items():
            if k in props:
                errs += _validate(props[k], v, f"{where}.{k}")
            elif schema.get("additionalProperties") is False:
                errs.append(f"{where}.{k}: unknown")
            elif isinstance(schema.get("additionalProperties"), dict):
                if "propertyNames" in schema and not re.fullmatch(
                        schema["propertyNames"]["pattern"], k):
                    errs.append(f"{where}.{k}: bad key")
                errs += _validate(schema["additionalProperties"], v, f"{where}.{k}")
    return errs


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.name)
def test_json_schema_accepts_every_example_and_its_dict(path):
    from origami.documents import read_document

    schema = scene_json_schema()
    assert _validate(schema, read_document(path)) == []
    assert _validate(schema, scene_to_dict(load_scene(path))) == []


@pytest.mark.parametrize("extra", [
    {"material": {"young": 0}}, {"material": {"poisson": 0.5}}, {"sim": {"iterations": 1.5}},
    {"gravity": [0, 0, 1e9]}, {"sim": {"layout": "faces"}}, {"bogus": 1},
    {"objects": [{"shape": "sphere", "size": [-1], "mass": 1}]},
    {"sim": {"timestep": "fast"}}, {"contact": {"radius": 0}},
])
def test_json_schema_and_parser_refuse_the_same_values(extra):
    with pytest.raises(SceneError):
        load_scene(doc(**extra))
    assert _validate(scene_json_schema(), doc(**extra)) != []


# ----------------------------------------------------------------------------- overrides
def test_apply_overrides_sets_validated_paths():
    base = {"version": 1, "pattern": {"library": "miura_ori", "params": {"m": 2, "n": 2}}}
    new = apply_overrides(base, {"material.face_rigidity": 10, "pattern.params.m": 3,
                                 "folds.default.model": "spring",
                                 "folds.default.stiffness": 0.5, "sim.timestep": "auto"})
    assert base == {"version": 1, "pattern": {"library": "miura_ori",
                                              "params": {"m": 2, "n": 2}}}  # not changed
    s = load_scene(new)
    assert s.material.face_rigidity == 10 and s.pattern_source.params["m"] == 3
    assert s.folds.stiffness == 0.5 and s.sim.timestep is None
    for bad, key in (({"material.rigidity": 1}, "material.rigidity"),
                     ({"folds.x": 1}, "folds.x"), ({"sim.duration.x": 1}, "sim.duration.x"),
                     ({"joints[0].vertex": 1}, "joints[0]"),
                     ({"gravity[2]": 1e9}, "gravity[2]"), ({"a..b": 1}, "a..b")):
        with pytest.raises(SceneError) as info:
            apply_overrides(base, bad)
        assert info.value.key == key, str(info.value)
    d = apply_overrides(doc(joints=[{"vertex": 1, "type": "pinned"}]), {"joints[0].vertex": 2})
    assert load_scene(d).joints[0].vertices == (2,)


def test_replace_validates_section_changes():
    s = load_scene(doc())
    assert s.replace(sim={"duration": 2.0, "timestep": 1e-3}).sim.timestep == 1e-3
    assert s.replace(material={"face_rigidity": 5}).material.face_rigidity == 5.0
    assert s.replace(shape={"fold_angles": {4: 10}}).shape.fold_angles == {4: 10.0}
    with pytest.raises(SceneError) as info:
        s.replace(sim={"duration": math.inf})
    assert info.value.key == "sim.duration"
    with pytest.raises(SceneError) as info:
        s.replace(material={"nope": 1})
    assert info.value.key == "material.nope"


# ----------------------------------------------------------------------------- hostile input
def _one_line_scene_error(fn, key=None, phrase=""):
    with pytest.raises(SceneError) as info:
        fn()
    msg = str(info.value)
    assert "\n" not in msg and len(msg) < 400, msg
    if key is not None:
        assert info.value.key == key, msg
    assert phrase in msg, msg
    return info.value


def _cli(argv, capsys) -> tuple[int, str]:
    from origami.cli import main

    code = main(argv)
    err = capsys.readouterr().err.strip()
    return code, err


HOSTILE_FILES = {
    "latin1.json": (b'{"version": 1, "name": "caf\xe9", "pattern": {"library": "miura_ori"}}',
                    "not UTF-8"),
    "array.json": (b'[{"version": 1}]', "must be a JSON object"),
    "deep.json": (b'{"version": 1, "a": ' + b"[" * 100_000 + b"]" * 100_000 + b"}",
                  "nested deeper"),
    "deep.toml": (b"version = 1\na = " + b"[" * 100_000 + b"]" * 100_000 + b"\n",
                  "nested deeper"),
    "deeptable.json": (b'{"v": ' + b'{"a": ' * 100_000 + b"1" + b"}" * 100_001,
                       "nested deeper"),
    "nan.json": (b'{"version": 1, "pattern": {"fold": {}}, "sim": {"iterations": NaN}}',
                 "NaN"),
    "inf.json": (b'{"version": 1, "pattern": {"fold": {}}, "sim": {"iterations": 1e400}}',
                 "sim.iterations"),
    "infvertex.json": (b'{"version": 1, "pattern": {"fold": {}}, '
                       b'"joints": [{"vertex": -1e400, "type": "pinned"}]}',
                       "joints[0].vertex"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE_FILES))
def test_hostile_scene_files_one_line_error_and_exit_2(name, tmp_path, capsys):
    data, phrase = HOSTILE_FILES[name]
    path = tmp_path / name
    path.write_bytes(data)
    _one_line_scene_error(lambda: load_scene(path), phrase=phrase)
    code, err = _cli(["simulate", str(path), "-o", str(tmp_path / "out"), "--no-render"],
                     capsys)
    assert code == 2 and phrase in err and "\n" not in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("key, value", [
    ("joints[0].vertex", math.nan), ("joints[0].vertex", math.inf),
    ("joints[0].vertex", 1.5), ("sim.iterations", math.nan), ("sim.iterations", -math.inf),
    ("sim.iterations", 10**400), ("objects[0].mesh.faces[0][1]", math.nan),
])
def test_nan_and_infinity_in_integer_fields(key, value):
    d = doc(joints=[{"vertex": 1, "type": "pinned"}],
            objects=[{"shape": "mesh", "mass": 1, "mesh": {
                "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                "faces": [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]}}])
    load_scene(d)  # valid as given
    _one_line_scene_error(lambda: load_scene(apply_overrides(d, {key: value})), key=key,
                          phrase="must be an integer")


@pytest.mark.parametrize("params, key, phrase", [
    ({"m": "four"}, "pattern.params.m", "must be an integer"),
    ({"m": 2.5}, "pattern.params.m", "must be an integer"),
    ({"m": math.nan}, "pattern.params.m", "must be an integer"),
    ({"a": "wide"}, "pattern.params.a", "must be a finite number"),
    ({"a": math.inf}, "pattern.params.a", "must be a finite number"),
    ({"folded": 1}, "pattern.params.folded", "true or false"),
    ({"mm": 3}, "pattern.params.mm", "unknown parameter"),
    ({"m": 100_000, "n": 100_000}, "pattern.params", "MAX_PATTERN_VERTICES"),
    ({"m": 10**30}, "pattern.params", "vertices"),
])
def test_pattern_params_wrong_type_or_huge(params, key, phrase):
    t0 = time.process_time()
    _one_line_scene_error(lambda: load_scene({"version": 1, "pattern": {
        "library": "miura_ori", "params": params}}), key=key, phrase=phrase)
    assert time.process_time() - t0 < 5.0  # refused before anything is allocated


def test_pattern_params_lists_are_checked():
    _one_line_scene_error(lambda: load_scene({"version": 1, "pattern": {
        "library": "degree4_vertex", "params": {"sector_angles": [90, 90, "x", 90]}}}),
        key="pattern.params.sector_angles[2]")
    _one_line_scene_error(lambda: load_scene({"version": 1, "pattern": {
        "library": "degree4_vertex", "params": {"sector_angles": [90] * 10**6}}}),
        key="pattern.params", phrase="vertices")


def test_tiny_mesh_area_refused_before_meshing():
    t0 = time.process_time()
    e = _one_line_scene_error(lambda: load_scene(doc(pattern={
        "fold": SQUARE, "mesh": {"max_area": 1e-12}})), key="pattern.mesh.max_area",
        phrase="use max_area >=")
    assert time.process_time() - t0 < 5.0
    assert "MAX_MESH_TRIANGLES" in str(e)
    # the remedy it names is accepted
    remedy = float(str(e).rsplit(">=", 1)[1])
    s = load_scene(doc(pattern={"fold": SQUARE, "mesh": {"max_area": remedy * 1.01}}))
    assert s.pattern_source.mesh == {"max_area": remedy * 1.01}


def test_gravity_and_lengths_bounded_with_user_facing_names():
    e = _one_line_scene_error(lambda: load_scene(doc(gravity=[0, 0, 1e9])), key="gravity[2]",
                              phrase="gravity must be a finite number in [-1000, 1000]")
    assert e.detail.startswith("gravity")
    _one_line_scene_error(lambda: load_scene(doc(objects=[
        {"shape": "sphere", "size": [-1], "mass": 1}])), key="objects[0].size[0]",
        phrase="sphere radius must be")
    _one_line_scene_error(lambda: load_scene(doc(shape={"offset": [0, 0, 1e300]})),
                          key="shape.offset[2]", phrase="start offset")
    _one_line_scene_error(lambda: load_scene(doc(material={"thickness": -1})),
                          key="material.thickness", phrase="sheet thickness must be")


def test_simulate_duration_inf_exit_2(tmp_path, capsys):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc(vertices="pinned")))
    for bad in ("inf", "nan", "1e400", "-1"):
        code, err = _cli(["simulate", str(path), "--duration", bad, "-o",
                          str(tmp_path / "out"), "--no-render"], capsys)
        assert code == 2 and "duration" in err and "\n" not in err, (bad, err)
    assert not (tmp_path / "out").exists()


# ----------------------------------------------------------------------------- one declaration
def test_a_new_section_needs_only_its_declaration():
    """A section declared with ``spec`` fields is read, refused, written, documented and
    exposed as JSON Schema by the generic machinery, with no other code."""
    import dataclasses

    from origami.sim.scene import spec
    from origami.sim.scene.docs import _json_section, _rows
    from origami.sim.scene.dump import dump_section
    from origami.sim.scene.fields import Checker
    from origami.sim.scene.load import parse_section

    @dataclasses.dataclass(frozen=True)
    class LoadingSpec:
        force: float = spec(1.0, kind="number", lo=0.0, hi=10.0, unit="N",
                            label="applied force", doc="force on the tip")
        mode: str = spec("push", kind="choice", choices=("push", "pull"), label="mode",
                         doc="direction")
        cycles: int = spec(1, kind="integer", lo=1, hi=100, label="cycles", doc="cycles")
        point: tuple = spec((0.0, 0.0, 0.0), kind="vector", lo=-1.0, hi=1.0, unit="m",
                            label="load point", doc="where")

    ck = Checker(None)
    assert LoadingSpec(**parse_section(ck, LoadingSpec, {}, "loading")) == LoadingSpec()
    got = LoadingSpec(**parse_section(ck, LoadingSpec, {"force": 2, "cycles": 3.0},
                                      "loading"))
    assert (got.force, got.cycles, got.mode) == (2.0, 3, "push")
    for bad, key, phrase in (({"force": 11}, "loading.force", "applied force must be"),
                             ({"cycles": math.nan}, "loading.cycles", "integer"),
                             ({"mode": "twist"}, "loading.mode", "'pull'"),
                             ({"point": [0, 0, 2]}, "loading.point[2]", "load point"),
                             ({"forse": 1}, "loading.forse", "accepted keys: force")):
        with pytest.raises(SceneError) as info:
            parse_section(ck, LoadingSpec, bad, "loading")
        assert info.value.key == key and phrase in str(info.value), str(info.value)
    d = dump_section(got, LoadingSpec)
    assert d == {"force": 2.0, "mode": "push", "cycles": 3, "point": [0.0, 0.0, 0.0]}
    assert LoadingSpec(**parse_section(ck, LoadingSpec, d, "loading")) == got
    rows = []
    _rows(LoadingSpec, "loading.", rows)
    assert [r.key for r in rows] == ["loading.force", "loading.mode", "loading.cycles",
                                     "loading.point"]
    assert rows[0].unit == "N" and rows[0].accepted == "in [0, 10]"
    js = _json_section(LoadingSpec)
    assert js["properties"]["force"]["maximum"] == 10.0
    assert js["properties"]["mode"]["enum"] == ["push", "pull"]
    assert js["additionalProperties"] is False


def test_vertex_estimate_bounds_every_library_pattern():
    """The size estimate that guards pattern.params is checked against the patterns built."""
    import inspect

    from origami.pattern.library import LIBRARY
    from origami.sim.scene.patterns import estimate_vertices

    for name, func in LIBRARY.items():
        counts = [n for n, p in inspect.signature(func).parameters.items()
                  if type(p.default) is int and n != "seed"]
        for k in (5, 12):
            kw = {n: k for n in counts}
            cp = func(**kw)
            est = estimate_vertices(func, kw)
            assert cp.num_vertices <= 1.25 * est + 20, (name, kw, cp.num_vertices, est)
