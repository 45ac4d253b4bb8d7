"""Scenes shared by the sim tests (imported as ``sim_scenes``; pytest puts tests/sim on
the path because the folder has no ``__init__``)."""

from __future__ import annotations

from origami.sim.scene import load_scene

D4 = {"library": "degree4_vertex", "params": {"sector_angles": [60, 120, 120, 60],
                                             "radius": 0.1}}
D4_SHAPE = {"fold_angles": {"0": -15.26148042486, "1": 30.0, "2": 15.26148042486, "3": 30.0}}
SQUARE = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}


def miura(integrator="discrete", face_rigidity=1000.0, duration=0.05):
    """A 2 x 2 Miura (quads: every face has a bending diagonal) folded at 40 degrees,
    falling under gravity."""
    return load_scene({
        "version": 1, "pattern": {"library": "miura_ori", "params": {
            "m": 2, "n": 2, "a": 0.05, "b": 0.05, "fold_angle": 40}},
        "material": {"face_rigidity": face_rigidity},
        "folds": {"default": {"model": "spring", "stiffness": 1e-3}},
        "sim": {"duration": duration, "integrator": integrator,
                "record": ["fold_angles", "strain", "flatness"]}})


def degree4(size=0.1, density=800.0, integrator="discrete", timestep=None, duration=0.3,
            face_rigidity=1.0):
    sim = {"duration": duration, "integrator": integrator, "record": ["fold_angles", "strain"]}
    if timestep is not None:
        sim["timestep"] = timestep
    return load_scene({
        "version": 1, "pattern": {**D4, "scale": size / 0.1}, "shape": D4_SHAPE,
        "material": {"density": density, "face_rigidity": face_rigidity,
                     "thickness": 3e-4 * size / 0.1},
        "gravity": [0, 0, 0], "joints": [{"vertices": [0, 1, 2], "type": "pinned"}],
        "actuators": [{"name": "lift", "joint": "v3_z", "type": "position", "kp": 50.0,
                       "signal": {"type": "ramp", "from": 0, "to": 0.2 * size,
                                  "end": duration}}],
        "sim": sim})


def refined_crease(max_area=None, split=True):
    mesh = {} if max_area is None else {"max_area": max_area, "split_edges": split}
    fold = {"vertices_coords": [[0, 0], [0.05, 0], [0.1, 0], [0.1, 0.05], [0.05, 0.05],
                                [0, 0.05]],
            "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]],
            "edges_assignment": ["B", "B", "B", "B", "B", "B", "V"],
            "faces_vertices": [[0, 1, 4, 5], [1, 2, 3, 4]]}
    return load_scene({
        "version": 1, "pattern": {"fold": fold, "mesh": mesh}, "gravity": [0, 0, 0],
        "joints": [{"vertices": [0, 1, 4, 5], "type": "pinned"}],
        "folds": {"default": {"model": "spring", "stiffness": 2e-3, "rest_angle": 0}},
        "shape": {"fold_angles": {"6": 5}}, "vertices": "free",
        "sim": {"duration": 0.5, "record_rate": 4000, "record": ["fold_angles"]}})


def spring_miura_doc(m: int, *, ground: bool = False, pinned: bool = False,
                     sim: dict | None = None) -> dict:
    """The folded Miura sheet of ``benchmarks/bench_sim.py`` (m x m cells, 0.2 m wide, fold
    springs resting at the start, 5 cm above z = 0) as a scene document; ``ground`` adds the
    ground plane, ``pinned`` pins the first row of vertices, ``sim`` is its ``sim`` section
    (default: recorded positions)."""
    a = 0.2 / m
    doc = {"version": 1, "pattern": {"library": "miura_ori", "params": {
        "m": m, "n": m, "a": a, "b": a, "sector_angle": 60.0, "fold_angle": 60.0}},
        "shape": {"offset": [0, 0, 0.05]},
        "material": {"young": 3e9, "thickness": 3e-4, "density": 800, "face_rigidity": 10},
        "folds": {"default": {"model": "spring", "stiffness": 1e-4 * a / 0.02}},
        "sim": dict(sim) if sim is not None else {"record": ["positions"]}}
    if ground:
        doc["ground"] = {"height": 0.0}
    if pinned:
        doc["joints"] = [{"vertices": list(range(m + 1)), "type": "pinned"}]
    return doc
