"""Optimisation: CMA-ES and scipy over study runs, resumable by replay."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from origami.cli import main
from origami.studies import store
from origami.studies.optimize import optimize
from origami.studies.spec import StudyError, load_study

pytest.importorskip("cma")

CREASE = {"version": 1, "pattern": {"library": "single_crease",
                                    "params": {"width": 0.1, "height": 0.05}},
          "joints": [{"vertices": [0, 1, 4, 5], "type": "pinned"}],
          "folds": {"default": {"model": "spring", "stiffness": 0.01, "rest_angle": 0}},
          "sim": {"duration": 0.06, "record_rate": 100}}


def opt_study(**opt):
    o = {"objective": "target_error_deg", "method": "cma", "budget": 8, "popsize": 4,
         "seed": 1}
    o.update(opt)
    return {"study": 1, "name": "crease_opt", "scene": CREASE,
            "metrics": ["fold_angles", "target"], "target": {"fold_angles": {"6": -1.0}},
            "record": False,
            "parameters": {"k": {"path": "folds.default.stiffness", "range": [1e-4, 1e-1],
                                 "spacing": "log"},
                           "rest": {"path": "folds.default.rest_angle", "range": [-5, 5]}},
            "optimize": o}


def test_cma_progress_and_resume_by_replay(tmp_path):
    out = tmp_path / "o"
    res = optimize(opt_study(), out)
    h = res.history
    assert len(h) == 8 and res.executed == 8
    assert [x["generation"] for x in h] == [0] * 4 + [1] * 4
    fs = [x["f"] for x in h]
    assert [x["best_f"] for x in h] == [min(fs[:i + 1]) for i in range(8)]
    assert res.best_value == min(fs)
    assert res.best_row["target_error_deg"] == pytest.approx(res.best_value, abs=0)
    for x in h:
        assert 1e-4 <= x["k"] <= 1e-1 and -5 <= x["rest"] <= 5
        assert x["f"] == pytest.approx(x["objective"], abs=0)
    best = json.loads((out / "best.json").read_text())
    assert best["params"] == res.best_params and best["evaluations"] == 8
    assert len(store.read_table(out / "optimize.csv")) == 8
    # interrupted: lose three runs, resume replays the optimiser and redoes only those
    lost = [x["run"] for x in h[2:5]]
    for rid in lost:
        (out / "runs" / f"{rid}.json").unlink()
    again = optimize(opt_study(), out, resume=True)
    assert again.executed == 3 and again.reused == 5
    assert [x["run"] for x in again.history] == [x["run"] for x in h]
    assert [x["f"] for x in again.history] == fs
    # a different seed explores other points
    other = optimize(opt_study(seed=2), tmp_path / "o2")
    assert [x["run"] for x in other.history] != [x["run"] for x in h]


def test_scipy_and_require_penalty(tmp_path):
    res = optimize(opt_study(method="nelder-mead", budget=6), tmp_path / "nm")
    assert 1 <= len(res.history) <= 6
    assert all(x["status"] == "ok" for x in res.history)
    pen = optimize(opt_study(budget=4, require={"fold6_deg": [50.0, None]}, penalty=123.0),
                   tmp_path / "pen")
    assert [x["f"] for x in pen.history] == [123.0] * 4


def test_maximize_sign(tmp_path):
    res = optimize(opt_study(objective="fold6_deg", goal="maximize", budget=4), tmp_path / "m")
    for x in res.history:
        assert x["f"] == pytest.approx(-x["objective"], abs=0)


@pytest.mark.parametrize("change, key", [
    ({"objective": "nope"}, "optimize.objective"),
    ({"method": "bfgs"}, "optimize.method"),
    ({"budget": 2}, "optimize.budget"),
    ({"sigma0": 2.0}, "optimize.sigma0"),
    ({"x0": {"k": 5.0}}, "optimize.x0.k"),
    ({"require": {"fold6_deg": [None, None]}}, "optimize.require.fold6_deg"),
    ({"colour": 1}, "optimize.colour"),
    ({"xtol": 0}, "optimize.xtol"),
    ({"ftol": -1}, "optimize.ftol"),
    ({"ftarget": "low"}, "optimize.ftarget"),
    ({"method": "bounded"}, "optimize.method"),  # two parameters
])
def test_optimize_errors(change, key):
    with pytest.raises(StudyError) as exc:
        load_study(opt_study(**change))
    assert key in str(exc.value)
    doc = opt_study()
    doc["parameters"]["k"] = {"path": "folds.default.stiffness", "values": [0.01, 0.02]}
    with pytest.raises(StudyError, match="parameters.k"):
        load_study(doc)


def test_cli_optimize(tmp_path, capsys):
    path = tmp_path / "o.json"
    path.write_text(json.dumps(opt_study(budget=4)))
    assert main(["optimize", str(path), "-o", str(tmp_path / "out"), "-q"]) == 0
    out = capsys.readouterr().out
    assert "4 evaluations (4 run now, 0 resumed)" in out and "best:" in out
    assert "stopped: budget (not converged" in out


# ----------------------------------------------------------------------------- known optimum
# The example study optimize_degree4_track.json: a flat-foldable degree-4 vertex with
# sectors (a, 180-a, 180-a, a), a damped spring on crease 1 (rest 45 deg), released from
# flat, must settle at fold angles -30 deg (crease 0) and 45 deg (crease 1).  The rigid
# vertex does so at one sector angle a*, derived here independently of the package: the
# closure condition of a single vertex, prod_i R_x(rho_i) R_z(alpha_i) = I, solved by Newton
# for creases 0, 2, 3 at rho_1 = 45 deg, and a root-find on a for |rho_0| = 30 deg.
def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _closure(rho, sectors):
    r = np.eye(3)
    for fold, sector in zip(rho, sectors, strict=True):
        r = r @ _rx(fold) @ _rz(sector)
    return np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2


def _newton_others(a_deg, rho1):
    """(rho_0, rho_2, rho_3) closing the vertex at rho_1, by Newton (central-difference
    Jacobian), started on the branch where creases 1 and 3 fold alike."""
    sectors = np.radians([a_deg, 180 - a_deg, 180 - a_deg, a_deg])
    x = np.array([-0.5, 0.5, 0.8])

    def res(y):
        return _closure([y[0], rho1, y[1], y[2]], sectors)

    for _ in range(50):
        f = res(x)
        if np.linalg.norm(f) < 1e-15:
            break
        jac = np.column_stack([(res(x + h) - res(x - h)) / 2e-7 for h in np.eye(3) * 1e-7])
        x = x - np.linalg.solve(jac, f)
    assert np.linalg.norm(res(x)) < 1e-13
    return x


def analytic_optimum() -> float:
    """The sector angle (deg) where the rigid vertex has rho_1 = 45 and |rho_0| = 30 deg."""
    from scipy.optimize import brentq

    rho1 = np.radians(45.0)
    return brentq(lambda a: abs(_newton_others(a, rho1)[0]) - np.radians(30.0), 40.0, 85.0,
                  xtol=1e-12)


A_STAR = analytic_optimum()
#: Stated tolerance on the optimiser's sector angle (deg): the simulated sheet's fold angles
#: differ from the rigid vertex's by ~0.02 deg (face bending, edge compliance), which moves
#: its optimum by 0.02 / (d rho_0 / d a = 0.59) ~ 0.04 deg.
A_TOL = 0.1
TRACK = Path(__file__).resolve().parents[2] / "examples" / "studies" / \
    "optimize_degree4_track.json"


def test_analytic_optimum_is_the_packages_vertex():
    # closed form of a flat-foldable vertex, tan(rho_0/2) = cos(a) tan(rho_1/2) ...
    closed = np.degrees(np.arccos(np.tan(np.radians(15)) / np.tan(np.radians(22.5))))
    assert A_STAR == pytest.approx(closed, abs=1e-9)
    assert A_STAR == pytest.approx(49.69, abs=0.01)
    # ... and the package's rigid-folding solution agrees at a*: (-30, 45, 30, 45) deg
    from origami.kinematics.vertex import degree4_fold_angles

    s = np.radians([A_STAR, 180 - A_STAR, 180 - A_STAR, A_STAR])
    # (on branch 1 crease 1 does not move to first order: branch 0 is the one)
    got = np.degrees(degree4_fold_angles(s, np.radians(45.0), 1, 0))
    np.testing.assert_allclose(got, [-30, 45, 30, 45], atol=1e-9)
    x = np.degrees(_newton_others(A_STAR, np.radians(45.0)))
    np.testing.assert_allclose(x, [-30, 30, 45], atol=1e-9)


def _track(**opt):
    doc = json.loads(TRACK.read_text())
    doc["optimize"].update(opt)
    return doc


def _check_history(res):
    fs = [h["f"] for h in res.history]
    assert [h["best_f"] for h in res.history] == [min(fs[:i + 1]) for i in range(len(fs))]
    assert res.best_value == min(fs)


def test_bounded_search_reaches_the_analytic_optimum(tmp_path):
    res = optimize(_track(method="bounded"), tmp_path / "b")
    _check_history(res)
    assert res.stop_reason == "xtol" and res.converged
    assert len(res.history) <= 25
    a = res.best_params["sector_angle"]
    assert abs(a - A_STAR) < A_TOL, (a, A_STAR)
    assert res.best_value < 0.05  # deg: both fold angles within 0.05 deg of the target
    best = json.loads((tmp_path / "b" / "best.json").read_text())
    assert best["stop_reason"] == "xtol" and best["converged"] is True


@pytest.mark.slow
def test_cma_reaches_the_analytic_optimum(tmp_path):
    res = optimize(_track(), tmp_path / "c")  # the example file as it is: CMA-ES
    _check_history(res)
    assert res.stop_reason == "xtol" and res.converged, res.stop_reason
    assert res.history[-1]["step"] < 0.01
    assert abs(res.best_params["sector_angle"] - A_STAR) < A_TOL
    assert res.best_value < 0.05


def test_stop_reasons(tmp_path):
    # the budget runs out before the step is small: reported as not converged
    res = optimize(opt_study(budget=8), tmp_path / "budget")
    assert res.stop_reason == "budget" and not res.converged and res.generations == 2
    # ftarget: stops after the first generation that reaches it
    res = optimize(opt_study(budget=40, ftarget=1e9), tmp_path / "ft")
    assert res.stop_reason == "ftarget" and len(res.history) == 4
    res = optimize(opt_study(method="nelder-mead", budget=40, ftarget=1e9), tmp_path / "nm")
    assert res.stop_reason == "ftarget" and len(res.history) == 1
    # steps are recorded per CMA-ES generation and shrink from sigma0
    steps = [h["step"] for h in optimize(opt_study(budget=16), tmp_path / "s").history]
    assert steps[0] == 0.25 and steps[-1] < steps[0]
