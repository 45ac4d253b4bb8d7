"""Reports of validation results: a markdown table and a JSON list.

Examples
--------
>>> from origami.validate.cases import CaseResult
>>> r = CaseResult(case="demo", kind="motion", max_error_deg=0.04, rms_error_deg=0.01,
...                max_strain=8.7e-5, soft_modes=7, predicted_isometries=7, wall_time_s=0.3,
...                steps=4000, tolerance_deg=0.5, passed=True)
>>> print(to_markdown([r]).splitlines()[2])
| demo | motion | 0.040 | 0.010 | 8.7e-05 | - | 7 | 7 | 0.30 | 4000 | 0.5 | yes |
>>> import json
>>> json.loads(to_json([r]))[0]["max_error_deg"]
0.04
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from origami.atomic import atomic_write_text

__all__ = ["continuum_rows", "extremes_markdown", "to_json", "to_markdown", "write_report"]

_COLUMNS = ("case", "kind", "max err (deg)", "rms err (deg)", "max strain", "flatness (deg)",
            "soft modes", "predicted", "wall (s)", "steps", "tol (deg)", "pass")


def _f(x, fmt: str) -> str:
    if x is None:
        return "-"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if v != v:  # NaN
        return "-"
    return format(v, fmt)


def to_markdown(results, *, details: bool = True, extremes=None) -> str:
    """Markdown table of results (one row per case), then failures and notes.

    Parameters
    ----------
    results : sequence of CaseResult
    details : bool
        Append the error messages of unstable runs and the checks that failed.
    extremes : sequence of ExtremeResult, optional
        Append the stiff-and-extreme matrix (:func:`extremes_markdown`).
    """
    rows = ["| " + " | ".join(_COLUMNS) + " |", "|" + "---|" * len(_COLUMNS)]
    notes = []
    for r in results:
        passed = {True: "yes", False: "NO", None: "-"}[r.passed]
        rows.append("| " + " | ".join([
            r.case, r.kind, _f(r.max_error_deg, ".3f"), _f(r.rms_error_deg, ".3f"),
            _f(r.max_strain, ".1e"), _f(r.max_flatness_deg, ".3f"),
            "-" if r.soft_modes is None else str(r.soft_modes),
            "-" if r.predicted_isometries is None else str(r.predicted_isometries),
            _f(r.wall_time_s, ".2f"), str(r.steps), _f(r.tolerance_deg, "g"), passed]) + " |")
        if details:
            failed = [k for k, v in r.checks.items() if not v]
            if r.error:
                notes.append(f"- {r.case}: {r.error}")
            if failed:
                notes.append(f"- {r.case}: failed checks: {', '.join(failed)}")
            if r.kind == "mechanics" and r.extra.get("summary"):
                notes.append(f"- {r.case}: {r.extra['summary']}")
            if r.kind == "not_rigid" and r.theory:
                notes.append(f"- {r.case}: theory: {r.theory}")
            if r.kind == "continuum" and r.extra.get("convergence"):
                notes.append(f"- {r.case}: " + continuum_rows(r))
            if r.kind == "self_folding" and r.extra:
                e = r.extra
                quad = _f(e.get('error_vs_quadratic_minimum_deg'), '.3f')
                notes.append(
                    f"- {r.case}: branch predicted {e.get('predicted_branch')} (unique: "
                    f"{e.get('unique')}), observed {e.get('observed_branch')}; final vs "
                    f"cosine-energy minimum {_f(e.get('error_vs_cosine_minimum_deg'), '.3f')} "
                    f"deg, vs quadratic minimum {quad} deg; quadratic/cosine energy differ "
                    "by up to "
                    f"{_f(100 * e.get('energy_max_rel_difference', float('nan')), '.1f')} %; "
                    f"MuJoCo's spring work along the branch vs -k sin: "
                    f"{_f(e.get('torque_law_rel_error_cosine'), '.1e')}, vs -k (theta - "
                    f"thetabar): {_f(e.get('torque_law_rel_error_quadratic'), '.2f')}")
    out = "\n".join(rows)
    if notes:
        out += "\n\n" + "\n".join(notes)
    if extremes:
        out += "\n\n## Stiff and extreme cases\n\n" + extremes_markdown(extremes).rstrip()
    return out + "\n"


def continuum_rows(r) -> str:
    """One line per mesh of a continuum case: ``n``, vertices and each relative error (%).

    >>> from origami.validate.result import CaseResult
    >>> r = CaseResult(case="c", kind="continuum", extra={"errors": {"error": [0.1, 0.02]},
    ...     "convergence": [{"n": 2, "vertices": 10}, {"n": 4, "vertices": 30}]})
    >>> continuum_rows(r)
    'n=2 (10 vertices): error +10.00 %; n=4 (30 vertices): error +2.00 %'
    """
    errs = r.extra.get("errors", {})
    out = []
    for i, row in enumerate(r.extra["convergence"]):
        cells = ", ".join(f"{k} {100 * v[i]:+.2f} %" for k, v in errs.items())
        out.append(f"n={row['n']} ({row['vertices']} vertices): {cells}")
    return "; ".join(out)


def extremes_markdown(extremes) -> str:
    """Markdown table of :class:`~origami.validate.extreme.ExtremeResult` rows: status
    (``stable``, ``bent``, ``refused``, ``rejected``, ``garbage``), the error bound and the
    face-flatness bound with the measured values, then the statuses' meaning.

    >>> from origami.validate.extreme import ExtremeResult
    >>> x = ExtremeResult("demo", "degree4_flat_b0", "d", "bent", None, None, 3.0, 1.0, 1e-4,
    ...                   109.0, 1.5, 4000, None, {}, flatness_bound_deg=5.0)
    >>> print(extremes_markdown([x]).splitlines()[2])
    | demo | degree4_flat_b0 | bent | - | - | 3.000 | 5 | 109.000 | 1.0e-04 | 4000 | 1.50 | yes |  |
    """
    rows = ["| extreme | case | status | error bound (deg) | within | max err (deg) | "
            "flatness bound (deg) | flatness (deg) | max strain | steps | wall (s) | "
            "acceptable | note |", "|" + "---|" * 13]
    for x in extremes:
        within = "-" if x.within_bound is None else ("yes" if x.within_bound else "NO")
        note = (x.error or "").split(";")[0][:70].replace("|", "/")
        rows.append("| " + " | ".join([
            x.name, x.case, x.status, _f(x.bound_deg, "g"), within, _f(x.max_error_deg, ".3f"),
            _f(x.flatness_bound_deg, "g"), _f(x.max_flatness_deg, ".3f"),
            _f(x.max_strain, ".1e"), str(x.steps), _f(x.wall_time_s, ".2f"),
            "yes" if x.acceptable else "NO", note]) + " |")
    rows += ["", "stable: finished, finite, faces within the flatness bound (and the error "
             "within its bound where one is stated); bent: finished and finite but faces bent "
             "beyond the flatness bound (rigid-face theory does not apply: no accuracy "
             "claim); refused: SimulationError naming step, time and remedy; rejected: the "
             "scene could not be built; garbage: NaN/Inf or another exception (never "
             "acceptable)."]
    return "\n".join(rows) + "\n"


def to_json(results, *, series: bool = False, indent: int | None = 2, extremes=None) -> str:
    """JSON list of objects (``case``, ``max_error_deg``, ``rms_error_deg``, ``max_strain``,
    ``soft_modes``, ``predicted_isometries``, ``wall_time_s`` and more; ``series`` adds the
    time series).  With ``extremes``: an object ``{"cases": [...], "extremes": [...]}``."""
    cases = [r.to_dict(series=series) for r in results]
    doc = cases if extremes is None else {"cases": cases,
                                          "extremes": [x.to_dict() for x in extremes]}
    return json.dumps(doc, indent=indent, allow_nan=False)


def write_report(results, path: str | os.PathLike, *, series: bool = False,
                 extremes=None) -> Path:
    """Write ``.json`` (with ``series`` on request) or ``.md`` atomically; returns the path."""
    p = Path(path)
    text = to_json(results, series=series, extremes=extremes) + "\n" if (
        p.suffix.lower() == ".json") else to_markdown(results, extremes=extremes)
    p.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(p, text)
    return p
