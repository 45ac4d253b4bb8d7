"""``origami simulate`` / ``origami mjcf`` and optional offscreen rendering."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from origami.cli import main
from origami.sim.render import rendering_available, write_png
from origami.sim.run import Simulation


def test_mjcf_export_writes_xml_and_the_exact_model(tmp_path, capsys):
    """The .mjb steps identically to the package's own model; the XML loads."""
    out = tmp_path / "model.xml"
    assert main(["mjcf", "-o", str(out)]) == 0
    said = capsys.readouterr().out
    assert f"exact: {tmp_path / 'model.mjb'}" in said and "Not exact" in said
    from origami.sim.build import build_model
    from origami.sim.scene import builtin_scene_path, load_scene

    b = build_model(load_scene(builtin_scene_path()))
    m = mujoco.MjModel.from_xml_path(str(out))
    assert (m.nbody, m.njnt, m.nu, m.nflex, m.ngeom, m.neq) == (
        b.model.nbody, b.model.njnt, b.model.nu, b.model.nflex, b.model.ngeom, b.model.neq)
    exact = mujoco.MjModel.from_binary_path(str(tmp_path / "model.mjb"))
    np.testing.assert_array_equal(exact.flex_bending, b.model.flex_bending)
    d1, d2 = mujoco.MjData(b.model), mujoco.MjData(exact)
    for _ in range(300):
        d1.ctrl[:] = d2.ctrl[:] = 0.001
        mujoco.mj_step(b.model, d1)
        mujoco.mj_step(exact, d2)
    np.testing.assert_array_equal(d2.qpos, d1.qpos)
    np.testing.assert_array_equal(d2.qvel, d1.qvel)


def test_simulate_cli_json(tmp_path, capsys):
    assert main(["simulate", "--duration", "0.2", "-o", str(tmp_path), "--json",
                 "--no-render"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["scene"] == "main_scene" and s["duration"] == 0.2
    assert (tmp_path / "results.npz").is_file() and (tmp_path / "fold_angles.csv").is_file()
    assert set(s["final_fold_angles_deg"]) == {"edge10", "edge11", "edge12"}


def test_simulate_cli_bad_input(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "missing.json")]) == 2
    assert "no such scene file" in capsys.readouterr().err
    assert main(["simulate", "--duration", "-1", "-o", str(tmp_path)]) == 2
    assert "--duration" in capsys.readouterr().err


def test_png_writer_round_trip(tmp_path):
    zlib = pytest.importorskip("zlib")
    img = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    write_png(tmp_path / "a.png", img)
    data = (tmp_path / "a.png").read_bytes()
    idat = data[data.index(b"IDAT") + 4: data.index(b"IEND") - 8]
    raw = zlib.decompress(idat)
    rows = [raw[i * 10 + 1: (i + 1) * 10] for i in range(2)]  # filter byte + 9 bytes per row
    assert b"".join(rows) == img.tobytes()


def test_render_main_scene(tmp_path):
    ok, why = rendering_available()
    if not ok:
        pytest.skip(why)
    from origami.sim.render import render_image
    from origami.sim.scene import builtin_scene_path

    sim = Simulation(builtin_scene_path())
    img = render_image(sim, tmp_path / "f.png", width=160, height=120)
    assert img.shape == (120, 160, 3) and img.std() > 5  # not a blank frame
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"


def test_animation(tmp_path):
    ok, why = rendering_available()
    if not ok:
        pytest.skip(why)
    from origami.sim.render import render_animation
    from origami.sim.run import simulate
    from origami.sim.scene import builtin_scene_path, load_scene

    sc = load_scene(builtin_scene_path()).replace(sim={"duration": 0.1})
    res = simulate(sc)
    out = render_animation(Simulation(sc), res, tmp_path / "a.gif", max_frames=3, width=80,
                           height=60)
    assert out.endswith("a.gif") or out.endswith("_frames")
    assert (tmp_path / "a.gif").is_file() or (tmp_path / "a_frames").is_dir()


def _png_pixels(path) -> np.ndarray:
    """(H, W, 3) pixels of a PNG written by ``write_png`` (one IDAT, filter 0 rows)."""
    import struct
    import zlib

    data = path.read_bytes()
    w, h = struct.unpack(">II", data[16:24])
    raw = zlib.decompress(data[data.index(b"IDAT") + 4: data.index(b"IEND") - 8])
    rows = np.frombuffer(raw, dtype=np.uint8).reshape(h, 1 + 3 * w)
    assert (rows[:, 0] == 0).all()
    return rows[:, 1:].reshape(h, w, 3)


def test_renderer_without_shadow_map_draws_the_same_pixels():
    """The headlight casts no shadow: a zero-size shadow map changes no pixel."""
    ok, why = rendering_available()
    if not ok:
        pytest.skip(why)
    from origami.sim.render import open_renderer
    from origami.sim.scene import builtin_scene_path

    sim = Simulation(builtin_scene_path())
    m = sim.model
    assert m.vis.quality.shadowsize == 4096  # MuJoCo's default, left in the model
    imgs = []
    for make in (lambda: mujoco.Renderer(m, 120, 160), lambda: open_renderer(m, 120, 160)):
        with make() as r:
            r.update_scene(sim.data)
            imgs.append(r.render().copy())
    assert m.vis.quality.shadowsize == 4096  # restored
    assert imgs[0].std() > 5
    np.testing.assert_array_equal(imgs[1], imgs[0])


def test_small_scene_capacity_draws_the_same_pixels(capfd):
    """A visual scene sized by ``scene_capacity`` (68 geoms for the Fig. 1 scene instead of
    MuJoCo's 10,000) draws the same pixels; the capacity grows past a full scene silently."""
    ok, why = rendering_available()
    if not ok:
        pytest.skip(why)
    from origami.sim.render import _camera, open_renderer, scene_capacity
    from origami.sim.scene import builtin_scene_path

    sim = Simulation(builtin_scene_path())
    sim.step(50)
    m, d = sim.model, sim.data
    cam = _camera(sim.vertex_positions(), None)
    cap = scene_capacity(m, d, cam)
    assert cap < 1000
    imgs = []
    for g in (10000, cap):
        with open_renderer(m, 120, 160, max_geom=g) as r:
            r.update_scene(d, camera=cam)
            assert r.scene.ngeom < g
            imgs.append(r.render().copy())
    assert imgs[0].std() > 5
    np.testing.assert_array_equal(imgs[1], imgs[0])
    # from a capacity of 1 it grows (1, 4) until the scene's 3 geoms fit, printing nothing
    capfd.readouterr()
    assert scene_capacity(m, d, cam, start=1) == 4
    assert "WARNING" not in "".join(capfd.readouterr())


def test_image_worker_draws_what_render_image_draws(tmp_path):
    """The worker thread (context and first frame made while the caller steps) writes the
    pixels render_image gives for the same state; cancel() frees an unused worker."""
    ok, why = rendering_available()
    if not ok:
        pytest.skip(why)
    from origami.sim.render import ImageWorker, render_image
    from origami.sim.scene import builtin_scene_path

    sim = Simulation(builtin_scene_path())
    worker = ImageWorker(sim.model, sim.built.start, width=200, height=150, threaded=True)
    serial = ImageWorker(sim.model, sim.built.start, width=200, height=150, threaded=False)
    sim.step(300)  # (mj_step releases the GIL: the worker makes its context meanwhile)
    worker.start(sim, tmp_path / "w.png")
    got = worker.result()
    serial.start(sim, tmp_path / "s.png")
    got_serial = serial.result()
    want = render_image(sim, width=200, height=150)
    assert got.shape == (150, 200, 3) and want.std() > 5
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(got_serial, want)
    np.testing.assert_array_equal(_png_pixels(tmp_path / "w.png"), want)
    np.testing.assert_array_equal(_png_pixels(tmp_path / "s.png"), want)
    idle = ImageWorker(sim.model, sim.built.start, threaded=True)
    idle.cancel()
    assert not idle._thread.is_alive()
    ImageWorker(sim.model, sim.built.start, threaded=False).cancel()


def test_simulate_without_opengl_says_so_and_writes_the_results(tmp_path, capsys,
                                                                monkeypatch):
    """No offscreen context: one line on stderr, exit 0, the results written, no image."""
    from origami.errors import SimulationError
    from origami.sim import render

    def no_gl(*a, **k):
        raise SimulationError("offscreen rendering unavailable (test)")

    monkeypatch.setattr(render, "open_renderer", no_gl)
    for spare in (True, False):  # the image worker in a thread, or after the run
        monkeypatch.setattr(render, "spare_core", lambda spare=spare: spare)
        out = tmp_path / str(spare)
        assert main(["simulate", "--duration", "0.05", "-o", str(out)]) == 0
        captured = capsys.readouterr()
        assert "origami simulate: no image: offscreen rendering unavailable (test)" in (
            captured.err)
        assert (out / "summary.json").exists() and not (out / "final.png").exists()
        assert "final.png" not in captured.out


@pytest.mark.parametrize("spare", [True, False], ids=["worker_thread", "after_the_run"])
def test_simulate_cli_image_is_the_last_sample(tmp_path, capsys, monkeypatch, spare):
    """final.png (rendered with the run's own simulation, by the image worker's thread or
    after the run) has the pixels of a freshly built Simulation put into the last recorded
    sample."""
    ok, why = rendering_available()
    if not ok:
        pytest.skip(why)
    from origami.sim import render
    from origami.sim.render import render_image, set_sample_state

    monkeypatch.setattr(render, "spare_core", lambda: spare)
    from origami.sim.results import read_results
    from origami.sim.scene import builtin_scene_path, load_scene

    assert main(["simulate", "--duration", "0.1", "-o", str(tmp_path)]) == 0
    capsys.readouterr()
    d, _ = read_results(tmp_path)
    sim = Simulation(load_scene(builtin_scene_path()).replace(sim={"duration": 0.1}))
    set_sample_state(sim, d["positions"][-1], d["object_pos"][-1], d["object_quat"][-1])
    want = render_image(sim)
    got = _png_pixels(tmp_path / "final.png")
    assert got.shape == want.shape and want.std() > 5
    np.testing.assert_array_equal(got, want)


@pytest.mark.skipif(not rendering_available(), reason="no offscreen OpenGL")
def test_animation_frame_rate_count_and_size_are_the_ones_asked(tmp_path, capsys):
    PIL = pytest.importorskip("PIL.Image")
    out = tmp_path / "o"
    rc = main(["simulate", "--duration", "0.5", "--animate", "--fps", "10", "--frames", "8",
               "--size", "200x150", "-o", str(out), "--json"])
    assert rc == 0
    im = PIL.open(out / "animation.gif")
    assert im.size == (200, 150)
    assert im.n_frames == 8
    assert im.info["duration"] == 100  # ms per frame at 10 frames/s


@pytest.mark.parametrize("flag, value", [("--size", "2000x10"), ("--size", "wide"),
                                         ("--fps", "0"), ("--fps", "nan"), ("--frames", "1")])
def test_animation_options_out_of_range_are_refused_before_the_run(tmp_path, capsys, flag,
                                                                   value):
    args = ["simulate", "--animate", flag, value, "-o", str(tmp_path / "o")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert flag in err and "got" in err
    assert not (tmp_path / "o").exists()  # refused before anything ran or was written
