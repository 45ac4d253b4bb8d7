"""Rows and results of the model comparisons (MuJoCo sheet, bar-and-hinge, analytic).

One row compares one quantity across the three: its analytic value, the MuJoCo sheet's and the
bar-and-hinge model's, their relative errors against the analytic value and the MuJoCo /
bar-and-hinge disagreement, with the reason for any gap.  Shared by
:mod:`origami.validate.barhinge_compare` and :mod:`origami.validate.barhinge_kresling`.

Examples
--------
>>> r = comparison_row("strip", "force", "N", 2.0, 2.1, 1.9, "hand case")
>>> round(r["err_mujoco"], 3), round(r["mujoco_vs_barhinge"], 3)
(0.05, 0.105)
>>> rows_summary([r])
'force: mujoco +5%, bar-and-hinge -5% (vs analytic)'
"""

from __future__ import annotations

__all__ = ["comparison_result", "comparison_row", "rows_summary"]


def comparison_row(case, quantity, unit, analytic, mujoco, barhinge, reason):
    def rel(v):
        if v is None or analytic is None or analytic == 0:
            return None
        return float((v - analytic) / abs(analytic))

    dis = None
    if mujoco is not None and barhinge is not None and barhinge != 0:
        dis = float((mujoco - barhinge) / abs(barhinge))
    return {"case": case, "quantity": quantity, "unit": unit, "analytic": analytic,
            "mujoco": mujoco, "barhinge": barhinge, "err_mujoco": rel(mujoco),
            "err_barhinge": rel(barhinge), "mujoco_vs_barhinge": dis, "reason": reason}


def rows_summary(rows: list) -> str:
    def err(r, model):
        if r[model] is None:
            return "n/a"
        if r["analytic"] == 0:
            return f"{r[model]:.3g} {r['unit']}"
        return f"{100 * r['err_' + model]:+.3g}%"

    return "; ".join(f"{r['quantity']}: mujoco {err(r, 'mujoco')}, bar-and-hinge "
                     f"{err(r, 'barhinge')} (vs analytic)" for r in rows)


def comparison_result(name, description, rows, checks, st, t0, extra):
    import time

    from origami.validate.result import CaseResult

    return CaseResult(case=name, kind="mechanics", description=description,
                      wall_time_s=time.perf_counter() - t0, passed=all(checks.values()),
                      checks=checks, settings=st.to_dict(),
                      extra={"rows": rows, "summary": rows_summary(rows), **extra})
