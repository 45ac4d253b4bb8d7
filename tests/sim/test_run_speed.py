"""The runner's fast paths against their slow references: block-evaluated actuator signals
against calling the signal every step, the few-operation fold angles against
:func:`origami.pattern.geometry.fold_angles`, and importing the scene without MuJoCo."""

from __future__ import annotations

import math
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from origami.pattern.geometry import fold_angles as geometry_fold_angles
from origami.sim.measure import fold_angle_stencil, sheet_fold_angles, stencil_fold_angles
from origami.sim.run import Simulation, signal_values, simulate
from origami.sim.scene import builtin_scene_path, load_scene
from origami.sim.scene.signals import Signal

SIGNALS = [
    Signal("constant", {"value": 0.7}),
    Signal("ramp", {"from": -1.0, "to": 2.0, "start": 0.013, "end": 0.0371}),
    Signal("ramp", {"from": 1.0, "to": 3.0, "start": 0.02, "end": 0.02}),
    Signal("piecewise", {"times": [0, 0.01, 0.03], "values": [0, 2, -1], "interp": "linear"}),
    Signal("piecewise", {"times": [0, 0.01, 0.03], "values": [0, 2, -1], "interp": "step"}),
    Signal("sine", {"amplitude": 0.3, "frequency": 7.0, "phase": 30.0, "offset": 0.1,
                    "start": 0.005}),
    Signal("callable", {}, func=lambda t: math.cos(3 * t) ** 2),
]


@pytest.mark.parametrize("sig", SIGNALS, ids=lambda s: s.kind)
def test_signal_values_equal_the_signal_bit_for_bit(sig):
    times = np.cumsum(np.r_[0.0, np.full(4999, 1e-5)])
    got = signal_values(sig, times)
    want = np.array([sig(float(t)) for t in times])
    np.testing.assert_array_equal(got, want)


def test_block_controls_step_exactly_like_per_step_controls():
    """The runner's block-evaluated controls give the trajectory of the reference loop
    (the signal called at ``d.time`` before every single ``mj_step``), bit for bit."""
    scene = load_scene(builtin_scene_path("main_scene")).replace(sim={"duration": 0.05})
    sim = Simulation(scene)
    n = 400
    sim.step(n)
    ref = Simulation(sim.built)
    m, d = ref.model, ref.data
    for _ in range(n):
        for i, s in enumerate(ref._signals):
            d.ctrl[i] = s(float(d.time))
        mujoco.mj_step(m, d)
    assert sim.model.nu > 0
    np.testing.assert_array_equal(sim.data.qpos, d.qpos)
    np.testing.assert_array_equal(sim.data.ctrl, d.ctrl)
    assert sim.time == d.time


def test_controls_kept_across_step_calls_equal_per_step_controls():
    """The control block kept between ``step`` calls (a batch run steps ~20 at a time) gives
    the reference loop's trajectory bit for bit, also across a held value, its release, a
    reset and block ends (700 steps: more than one 512-step block)."""
    scene = load_scene(builtin_scene_path("main_scene")).replace(sim={"duration": 1.0})
    sim = Simulation(scene)
    ref = Simulation(sim.built)
    m, d = ref.model, ref.data
    held = {}

    def ref_steps(k):
        for _ in range(k):
            for i, s in enumerate(ref._signals):
                d.ctrl[i] = held[i] if i in held else s(float(d.time))
            mujoco.mj_step(m, d)

    for _ in range(20):
        sim.step(17)
        ref_steps(17)
    sim.set_ctrl("left_front", 0.003)
    held[0] = 0.003
    for _ in range(10):
        sim.step(23)
        ref_steps(23)
    sim.clear_ctrl("left_front")
    held.clear()
    sim.step(20)
    ref_steps(20)
    np.testing.assert_array_equal(sim.data.qpos, d.qpos)
    assert sim.time == d.time
    m.opt.timestep = sim.model.opt.timestep = 0.5e-3  # (a GUI may change it mid-run)
    for _ in range(3):
        sim.step(20)
        ref_steps(20)
    np.testing.assert_array_equal(sim.data.qpos, d.qpos)
    sim.reset()
    mujoco.mj_resetData(m, d)
    for _ in range(5):
        sim.step(20)
    ref_steps(100)
    np.testing.assert_array_equal(sim.data.qpos, d.qpos)
    np.testing.assert_array_equal(sim.data.ctrl, d.ctrl)


def test_sheet_fold_angles_match_geometry_on_random_shapes():
    rng = np.random.default_rng(7)
    x = rng.normal(size=(40, 3))
    tri = rng.integers(0, 40, size=(60, 3))
    tri = tri[(tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])]
    pairs = rng.integers(0, len(tri), size=(200, 2))
    edges = tri[pairs[:, 0], :2]
    got = sheet_fold_angles(x, tri, edges, pairs)
    want = geometry_fold_angles(x, tri, edges, pairs)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    # an edge without a second triangle falls back to the reference (NaN there)
    pairs[3, 1] = -1
    got = sheet_fold_angles(x, tri, edges, pairs)
    assert np.isnan(got[3]) and np.isfinite(np.delete(got, 3)).all()


def test_stencil_fold_angles_match_geometry_on_random_shapes():
    """The precomputed-stencil path a simulation records with (and which
    :func:`sheet_fold_angles` uses) against :func:`origami.pattern.geometry.fold_angles`
    (all triangles' normals by ``np.cross``), on random shapes and sizes."""
    rng = np.random.default_rng(11)
    for n in (1, 3, 200):
        x = rng.normal(size=(40, 3))
        tri = rng.permuted(np.tile(np.arange(40), (90, 1)), axis=1)[:, :3]
        pairs = rng.integers(0, len(tri), size=(n, 2))
        edges = tri[pairs[:, 0], :2]
        st = fold_angle_stencil(tri, edges, pairs)
        np.testing.assert_allclose(stencil_fold_angles(x, st),
                                   geometry_fold_angles(x, tri, edges, pairs), rtol=0,
                                   atol=1e-12)
    pairs[0, 1] = -1  # no second triangle: no stencil (the caller falls back)
    assert fold_angle_stencil(tri, edges, pairs) is None


def test_records_equal_the_public_readers():
    """A record reads the positions once and evaluates every dihedral once; its fold
    angles, flatness, strain and fold energy equal the public readers' in the same state."""
    scene = load_scene(builtin_scene_path("main_scene")).replace(
        sim={"duration": 0.1, "record": ["positions", "fold_angles", "strain", "flatness",
                                         "energy", "objects"]})
    res = simulate(scene)
    sim = res.simulation
    tri = sim.built.mesh.triangles
    np.testing.assert_array_equal(res["fold_angles"][-1], sim.fold_angles())
    # (recorded angles are unwrapped: prev + wrapped difference, equal to rounding)
    np.testing.assert_allclose(res["fold_angles"][-1], sheet_fold_angles(
        sim.vertex_positions(), tri, sim._fold_e, sim._fold_p), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(res["flatness"][-1], sim.face_flatness())
    np.testing.assert_array_equal(res["strain"][-1], sim.edge_strain())
    assert res["fold_energy"][-1] == sim.energies()["fold"]
    assert len(sim._panel_e) > 0 and sim._stencil is not None


def test_importing_scenes_does_not_import_mujoco_or_scipy():
    code = ("import sys; import origami.sim.scene as s; "
            "s.load_scene(s.builtin_scene_path('main_scene')); "
            "print('mujoco' in sys.modules, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]


def test_small_pattern_candidate_pairs_equal_the_tree():
    """Up to ``_ALL_PAIRS_MAX_EDGES`` edges the crossing check compares every pair of boxes
    directly (no shapely tree): the same candidate pairs and the same crossings as the
    tree, on random segment sets with shared, repeated and grid-aligned vertices."""
    from origami.pattern import proximity
    from origami.pattern.planarize import find_crossings

    rng = np.random.default_rng(3)
    found = 0
    for k in range(30):
        n = int(rng.integers(3, 80))
        v = rng.random((n, 2))
        v[rng.integers(0, n, 5)] = v[rng.integers(0, n, 5)]
        if k % 3 == 0:
            v = np.round(v * 4) / 4  # touching, collinear and overlapping segments
        e = rng.integers(0, n, size=(int(rng.integers(2, 200)), 2))
        e = e[e[:, 0] != e[:, 1]]
        direct = proximity.candidate_pairs(v, e, 1e-9)
        crossings = find_crossings(v, e)
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(proximity, "_ALL_PAIRS_MAX_EDGES", -1)
            tree = proximity.candidate_pairs(v, e, 1e-9)
            np.testing.assert_array_equal(find_crossings(v, e), crossings)
        assert sorted(map(tuple, direct.tolist())) == sorted(map(tuple, tree.tolist()))
        found += len(crossings) > 0
    assert found > 10  # the cases do cross


def test_loading_the_main_scene_does_not_import_shapely():
    code = ("import sys; from origami.sim.cli import resolve_scene; resolve_scene(None); "
            "print('shapely' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False"]


def test_simulate_command_imports_no_scipy_sympy_networkx_or_shapely(tmp_path):
    """``origami simulate`` of the Fig. 1 scene needs none of them: none is imported."""
    code = ("import sys; from origami.cli import main; "
            f"main(['simulate', '--no-render', '--duration', '0.02', '-o', {str(tmp_path)!r}]); "
            "print(*[m in sys.modules for m in ('scipy', 'sympy', 'networkx', 'shapely', "
            "'origami.gui', 'origami.studies', 'origami.validate', 'origami.kinematics')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out[-8:] == ["False"] * 8


@pytest.mark.parametrize(("command", "preset", "want"), [
    ("simulate", None, "1"), ("simulate", "3", "3"), ("info", None, "unset")])
def test_simulate_starts_openblas_with_one_thread_unless_the_user_chose(tmp_path, command,
                                                                        preset, want):
    import os

    args = (["simulate", "--no-render", "--duration", "0.02", "-o", str(tmp_path)]
            if command == "simulate" else ["info", "miura_ori"])
    code = ("import os; from origami.cli import main; import contextlib, io; "
            f"f = io.StringIO(); c = contextlib.redirect_stdout(f); c.__enter__(); "
            f"main({args!r}); c.__exit__(None, None, None); "
            "print(os.environ.get('OPENBLAS_NUM_THREADS', 'unset'))")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if preset is not None:
        env["OPENBLAS_NUM_THREADS"] = preset
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env).stdout.split()
    assert out[-1] == want
