"""The Kresling cell's snap with a plane-stress membrane against the bar-and-hinge truss.

Why the MuJoCo elastic sheet and the bar-and-hinge model disagree in force: both are given
the same cell (``n = 6``, ``R = 1 m``, design height 1.5 m, twist 100 deg) and the same
``E, t, nu``; each relaxes along its own path (bottom ring held, top ring at a prescribed
height, free in x and y).  The membrane is the constant-strain plane-stress triangle (the law
MuJoCo's flex stretch matches, :mod:`origami.validate.continuum`): energy
``A t e' C e / 2`` of the Green-Lagrange strain (:func:`origami.sim.fields.membrane_strain`),
minimised by BFGS; the truss is :func:`origami.barhinge.barhinge_model` (bars matched to the
same triangles by non-negative least squares, :func:`origami.barhinge.laws.truss_plate_ratio`)
solved by :func:`origami.barhinge.solve_displacement`.  Only the in-plane law differs.

``python analysis/kresling_membrane.py [-o DIR] [--heights N]`` writes
``kresling_membrane.json``: energies and forces along the path, the barrier and peak-force
ratios, the truss/plate eigenvalue range of the cell's triangles, and the bar-and-hinge model
with the exact plane-stress triangles (``in_plane="cst"``) along the same heights: it
reproduces the BFGS membrane (``cst_vs_membrane_max_rel``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

__all__ = ["compute", "main", "plane_stress_energy"]

N, R, H, TWIST_DEG = 6, 1.0, 1.5, 100.0
E, T, NU = 1e3, 1e-2, 1 / 3


def plane_stress_energy(x0, x, faces, young=E, thickness=T, poisson=NU) -> float:
    """Constant-strain plane-stress energy (J) of the triangles ``faces`` from ``x0`` to ``x``.

    >>> x0 = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> round(plane_stress_energy(x0, x0 * [1.01, 1, 1], [[0, 1, 2]], 1.0, 1.0, 0.0), 10)
    2.52506e-05
    """
    from origami.sim.fields import membrane_strain

    x0 = np.asarray(x0, dtype=float)
    faces = np.asarray(faces, dtype=np.int64)
    strain, _ = membrane_strain(x0, x, faces)
    nu = poisson
    C = young / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    total = 0.0
    for k, f in enumerate(faces):
        p = x0[f]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        ex = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
        ey = np.cross(n / np.linalg.norm(n), ex)
        S = strain[k]
        e = np.array([ex @ S @ ex, ey @ S @ ey, 2 * ex @ S @ ey])  # engineering shear
        total += 0.25 * np.linalg.norm(n) * thickness * e @ C @ e
    return float(total)


def compute(heights: int = 31) -> dict:
    """Both models along the height from the design state to the other stable state."""
    from scipy.optimize import minimize

    from origami.barhinge import barhinge_model, solve_displacement
    from origami.barhinge.laws import truss_plate_ratio
    from origami.barhinge.reference import kresling_states, kresling_vertices

    tw = np.radians(TWIST_DEG)
    (h0, _), (h1, _) = kresling_states(N, R, H, tw)
    x0, faces = kresling_vertices(N, R, H, tw)
    hs = np.linspace(H, min(h0, h1), int(heights))
    x = x0.copy()
    e_m = []
    for h in hs:
        def energy(q, h=h):
            xx = x.copy()
            xx[N:, :2] = q.reshape(N, 2)
            xx[N:, 2] = h
            return plane_stress_energy(x0, xx, faces)

        r = minimize(energy, x[N:, :2].ravel(), method="BFGS",
                     options={"gtol": 1e-12, "maxiter": 2000})
        x[N:, :2] = r.x.reshape(N, 2)
        x[N:, 2] = h
        e_m.append(float(r.fun))
    m = barhinge_model(x0, faces, young=E, thickness=T, poisson=NU)
    e_b = np.asarray(solve_displacement(m, np.arange(3 * N), 3 * np.arange(N, 2 * N) + 2,
                                        1.0, hs - H).energy)
    # the bar-and-hinge model with the exact plane-stress triangles (in_plane="cst"): the
    # same energy as the BFGS membrane above, minimised by Newton instead
    mc = barhinge_model(x0, faces, young=E, thickness=T, poisson=NU, in_plane="cst")
    e_c = np.asarray(solve_displacement(mc, np.arange(3 * N), 3 * np.arange(N, 2 * N) + 2,
                                        1.0, hs - H).energy)
    e_m = np.array(e_m)
    f_m, f_b = np.gradient(e_m, hs), np.gradient(e_b, hs)
    lam = np.array([truss_plate_ratio(x0[f], E, T, NU) for f in faces])
    return {"height_m": hs.tolist(), "energy_membrane_J": e_m.tolist(),
            "energy_barhinge_J": e_b.tolist(), "energy_barhinge_cst_J": e_c.tolist(),
            "cst_vs_membrane_max_rel": float(np.abs(e_c - e_m).max() / e_m.max()),
            "force_membrane_N": (-f_m).tolist(),
            "force_barhinge_N": (-f_b).tolist(),
            "barrier_ratio": float(e_m.max() / e_b.max()),
            "peak_force_ratio": float(np.abs(f_m).max() / np.abs(f_b).max()),
            "truss_plate_eigenvalues": [float(lam.min()), float(lam.max())],
            "material": {"young_Pa": E, "thickness_m": T, "poisson": NU}}


def main(argv=None) -> int:
    """Command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=str(Path(__file__).resolve().parent / "out"))
    ap.add_argument("--heights", type=int, default=31)
    args = ap.parse_args(argv)
    from origami.atomic import atomic_write_text

    d = compute(args.heights)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = atomic_write_text(out / "kresling_membrane.json", json.dumps(d, indent=1) + "\n")
    print(f"bar-and-hinge cst vs membrane {d['cst_vs_membrane_max_rel']:.2g} (max rel); "
          f"barrier energy ratio membrane / bar-and-hinge {d['barrier_ratio']:.3g}, peak "
          f"force ratio {d['peak_force_ratio']:.3g}; truss/plate energy eigenvalues "
          f"{d['truss_plate_eigenvalues'][0]:.3g}-{d['truss_plate_eigenvalues'][1]:.3g}: "
          f"{path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
