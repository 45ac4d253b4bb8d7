"""Why the bar-and-hinge Kresling cell snaps with several times less force than the MuJoCo
elastic sheet: its truss is far softer than the plane-stress membrane of the same triangles.

The continuum reference is independent of the bar law: the Green-Lagrange strain of each
triangle (:func:`origami.sim.fields.membrane_strain`, from the deformation gradient) and the
plane-stress energy ``A t e' C e / 2`` (the constant-strain triangle MuJoCo's flex stretch
matches, :mod:`origami.validate.continuum`).
"""

from __future__ import annotations

import numpy as np
import pytest

from origami.barhinge import barhinge_model, solve_displacement
from origami.barhinge.laws import truss_plate_ratio
from origami.barhinge.reference import kresling_states, kresling_vertices

N, R, H, TWIST = 6, 1.0, 1.5, np.radians(100.0)
E, T, NU = 1e3, 1e-2, 1 / 3


def _plane_stress_energy(x0, x, faces):
    from analysis.kresling_membrane import plane_stress_energy

    return plane_stress_energy(x0, x, faces, E, T, NU)


def test_truss_matches_the_plate_only_for_the_equilateral_triangle():
    eq = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    np.testing.assert_allclose(truss_plate_ratio(eq, E, T, 1 / 3), 1.0, rtol=1e-9)
    x, faces = kresling_vertices(N, R, H, TWIST)
    lam = np.array([truss_plate_ratio(x[f], E, T, NU) for f in faces])
    assert lam[:, 0].min() < 0.05 and lam[:, 0].max() < 0.1  # up to 30x softer
    assert lam[:, 2].max() > 1.3  # and stiffer in another mode


def test_plane_stress_energy_of_the_bar_and_hinge_snap_path_is_17x_the_bars():
    (h0, _), (h1, _) = kresling_states(N, R, H, TWIST)
    x, faces = kresling_vertices(N, R, H, TWIST)
    m = barhinge_model(x, faces, young=E, thickness=T, poisson=NU)
    hs = np.linspace(max(h0, h1), min(h0, h1), 21)[2:-2]
    path = solve_displacement(m, np.arange(3 * N), 3 * np.arange(N, 2 * N) + 2, 1.0, hs - H)
    ratio = np.array([_plane_stress_energy(x, xp, faces) / m.energies(xp)["bars"]
                      for xp in path.positions])
    # no fold or panel hinges here: all of the bar-and-hinge energy is in the bars
    assert np.all((ratio > 15) & (ratio < 19)), ratio


@pytest.mark.slow  # ~15 s of CPU: seven BFGS relaxations of the membrane
def test_analysis_script_membrane_snap_needs_many_times_the_bar_and_hinge_energy(tmp_path):
    """analysis/kresling_membrane.py on a coarse path (7 heights): each model relaxed along
    its own path, the plane-stress barrier is an order of magnitude above the truss's
    (13.1x with 31 heights)."""
    import json
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    from analysis import kresling_membrane

    assert kresling_membrane.main(["-o", str(tmp_path), "--heights", "7"]) == 0
    d = json.loads((tmp_path / "kresling_membrane.json").read_text())
    assert 8 < d["barrier_ratio"] < 18 and d["peak_force_ratio"] > 6
    assert d["truss_plate_eigenvalues"][0] < 0.05
    # the exact plane-stress triangles of the bar-and-hinge model are the same membrane
    assert d["cst_vs_membrane_max_rel"] < 1e-6
    # both start stress-free at the design height
    assert d["energy_membrane_J"][0] < 1e-12 and abs(d["energy_barhinge_J"][0]) < 1e-12
