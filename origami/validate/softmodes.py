"""Soft-mode cases: near-zero stiffness modes of flat and folded sheets against counting.

``modes_*``
    Soft-mode counts of flat and folded sheets (degree-4, 3x3 Miura-ori, waterbomb) with
    nothing pinned and every fold free (:func:`origami.sim.modes.soft_modes`) against the
    theory's isometry counts (:func:`origami.kinematics.counting.dof_report`).

>>> [c.name for c in cases()][:2]
['modes_degree4_flat', 'modes_degree4_folded']
"""

from __future__ import annotations

import math
import time

import numpy as np

from origami.pattern import library
from origami.sim.build import build_model
from origami.sim.scene import load_scene
from origami.validate.harness import Motion, modes_for, scene_doc
from origami.validate.result import Case, CaseResult
from origami.validate.selffold import SELF_FOLD_SECTORS

__all__ = ["cases"]


def _modes_case(name, pattern: dict, cp, fold_angles_rad, desc, fast=True):
    def run(st):
        t0 = time.perf_counter()
        fa = {str(e): float(np.degrees(a)) for e, a in enumerate(fold_angles_rad)
              if np.isfinite(a) and cp.edges_assignment[e] in ("M", "V", "U")}
        mo = Motion(name=name, pattern=pattern, cp=cp, start=np.asarray(fold_angles_rad),
                     pinned=(), driven=(), schedule=None, compared=(), predict=None)
        doc = scene_doc(mo, st, springs={}, pinned=False)
        doc["shape"] = {"fold_angles": fa} if fa else {}
        built = build_model(load_scene(doc))
        x0 = built.start[: cp.num_vertices]
        res = CaseResult(case=name, kind="modes", description=desc, settings=st.to_dict(),
                         theory="counting theory")
        count, pred, spec = modes_for(doc, cp.replace(vertices_coords=x0), extra=res.extra)
        res.soft_modes, res.predicted_isometries = count, pred
        res.checks["soft_modes_exact"] = count == pred
        res.checks["soft_modes_bars_exact"] = (res.extra["soft_modes_bars"]
                                               == res.extra["predicted_isometries_bars"])
        res.checks["gap_clear"] = not spec.ambiguous
        res.series = {"eigenvalues": spec.eigenvalues,
                      "constraint_eigenvalues": spec.constraint_eigenvalues}
        res.passed = all(res.checks.values())
        res.wall_time_s = time.perf_counter() - t0
        return res

    return Case(name, "modes", desc, run, tier="fast" if fast else "standard",
                family="softmodes")


def cases() -> list[Case]:
    """The soft-mode cases."""
    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.kinematics.vertex import degree4_fold_angles

    out = []
    cp4 = library.degree4_vertex(SELF_FOLD_SECTORS, assignments="UUUU")
    flat4 = np.where(cp4.edges_assignment == "B", np.nan, 0.0)
    fold4 = flat4.copy()
    fold4[:4] = degree4_fold_angles(np.radians(SELF_FOLD_SECTORS), math.radians(50.0), 0, 1)
    p4 = {"library": "degree4_vertex", "params": {"sector_angles": list(SELF_FOLD_SECTORS),
                                                  "assignments": "UUUU"}}
    out.append(_modes_case("modes_degree4_flat", p4, cp4, flat4,
                           "degree-4 vertex, flat: V_b + V_i + 3 = 8 isometries"))
    out.append(_modes_case("modes_degree4_folded", p4, cp4, fold4,
                           "degree-4 vertex, folded: V_b + 3 = 7 isometries"))
    cpm = library.miura_ori(3, 3, folded=False)
    pm = {"library": "miura_ori", "params": {"m": 3, "n": 3, "folded": False}}
    flatm = np.where(cpm.edges_assignment == "B", np.nan, 0.0)
    foldm = miura_edge_fold_angles(cpm, math.radians(60.0), math.radians(30.0))
    out.append(_modes_case("modes_miura_flat", pm, cpm, flatm,
                           "3x3 Miura-ori flat, quads kept planar by face bending"))
    out.append(_modes_case("modes_miura_folded", pm, cpm, foldm,
                           "3x3 Miura-ori folded (theta 30 deg), quads kept planar"))
    cpw = library.waterbomb_vertex()
    out.append(_modes_case("modes_waterbomb_flat", {"library": "waterbomb_vertex",
                                                    "params": {}}, cpw,
                           np.where(cpw.edges_assignment == "B", np.nan, 0.0),
                           "waterbomb vertex, flat: V_b + V_i + 3 = 10", fast=False))
    return out


