"""Filipov et al.'s panel-bending law ``k_B = C_B D (L/t)^(1/3)`` on a plate strip under a tip
load, against Kirchhoff's cylindrical bending ``delta = P L^3 / (3 D b)``.

Hand derivation (rigid panels): a cantilever strip of ``n`` square panels of side ``a`` with
the first panel clamped bends at its ``n - 1`` transverse flat edges ``i = 1 .. n-1``
(hinges of stiffness ``k = C_B D (a/t)^(1/3)``, arm ``(n - i) a`` to the tip).  Each turns by
``theta_i = P (n - i) a / k``; the tip deflects ``delta = sum theta_i (n - i) a =
P a^2 / k * sum_{m=1}^{n-1} m^2``.  Divided by the plate's ``P ((n-1) a)^3 / (3 D a)``:

    delta / delta_plate = 3 sum m^2 / ((n - 1)^3 C_B (a/t)^(1/3)),

which is not constant in ``a/t``: Kirchhoff's developable bending has no ``(a/t)^(1/3)``
(dimensional analysis: a hinge of a plate in pure bending is ``D`` times a function of the
in-plane shape only).  The ``1/3`` power is Filipov et al.'s fit to non-developable panel
bending (the bending localises in a band of width ~ ``t^(1/3) a^(2/3)``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from origami.barhinge import barhinge_model
from origami.barhinge.laws import FILIPOV_CB, plate_rigidity
from origami.barhinge.solve import solve_force

E, NU, A = 1e9, 0.3, 0.05


def _strip(n: int):
    v = np.array([(i * A, j * A, 0.0) for i in range(n + 1) for j in range(2)])
    faces = [[2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1] for i in range(n)]
    edges, asg = [], []
    for i in range(n):
        edges += [(2 * i, 2 * i + 2), (2 * i + 1, 2 * i + 3)]
        asg += ["B", "B"]
    for i in range(n + 1):
        edges.append((2 * i, 2 * i + 1))
        asg.append("B" if i in (0, n) else "F")
    return v, faces, np.array(edges), np.array(asg)


def _tip_ratio(n: int, a_over_t: float, *, rigid_diagonals: bool = False) -> float:
    """Tip deflection of the bar-and-hinge cantilever over Kirchhoff's P L^3 / (3 D b)."""
    t = A / a_over_t
    v, faces, edges, asg = _strip(n)
    m = barhinge_model(v, faces, edges, asg, young=E, thickness=t, poisson=NU)
    if rigid_diagonals:
        diag = m.hinge_edge < 0
        m = dataclasses.replace(m, hinge_k=np.where(diag, m.hinge_k * 1e4, m.hinge_k))
    D = plate_rigidity(E, t, NU)
    L = (n - 1) * A  # the first panel (nodes 0-3) is clamped
    P = 1e-3 * D * A / L**2  # tip rotation ~1e-3: linear to ~1e-6
    f = np.zeros(m.ndof)
    f[3 * (2 * n) + 2] = f[3 * (2 * n + 1) + 2] = P / 2
    fixed = (3 * np.arange(4)[:, None] + np.arange(3)).ravel()
    x = solve_force(m, fixed, f, [1.0], tol=1e-4 * P).positions[-1]
    delta = x[2 * n: 2 * n + 2, 2].mean()
    return float(delta / (P * L**3 / (3 * D * A)))


@pytest.mark.parametrize("n", [4, 8])
def test_rigid_panel_strip_is_the_hand_formula(n):
    m2 = sum(k * k for k in range(1, n))
    for a_t in (30.0, 300.0):
        expect = 3 * m2 / ((n - 1) ** 3 * FILIPOV_CB * a_t ** (1 / 3))
        np.testing.assert_allclose(_tip_ratio(n, a_t, rigid_diagonals=True), expect,
                                   rtol=2e-3)


def test_panel_law_is_not_kirchhoff_its_compliance_scales_with_t_over_a_to_the_third():
    """The strip's compliance relative to the plate falls as (a/t)^(-1/3): Kirchhoff would
    keep it constant.  Measured: with C_B = 0.55 the 8-panel strip is about right at
    a/t = 30 (ratio ~0.98), 2.2x too stiff at a/t = 300 (~0.45) and 3.3x at a/t = 1000
    (~0.30; not run here: the bars' round-off floor then exceeds the tiny tip load)."""
    r30, r300 = _tip_ratio(8, 30.0), _tip_ratio(8, 300.0)
    np.testing.assert_allclose(r30 / r300, 10 ** (1 / 3), rtol=2e-3)
    # the diagonals bend too: softer than the rigid-panel bound, never stiffer
    assert r30 > _tip_ratio(8, 30.0, rigid_diagonals=True)
    assert 0.8 < r30 < 1.2 and 0.4 < r300 < 0.5
