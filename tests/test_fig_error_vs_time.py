"""Figure (f), error against run time: every row of the benchmark output is drawn.

The figure reads ``error_vs_time_summary.json`` (written by
``benchmarks/bench_error_vs_time.py``).  Each row must appear as one marker in its case's
panel: stable rows at (median CPU time, error) with the repeats' time range as an error bar,
unstable rows (and rows without an error) as crosses on the panel's top edge at their time to
failure, and the package defaults labelled with the step derived when they ran.  Checked on
synthetic rows in the benchmark's format (every kind of row, four panels) and, when present,
on the committed benchmark output itself.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib  # noqa: E402
import pytest  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from analysis import common, error_vs_time  # noqa: E402
from paper_figs import fig_error_vs_time as fig_f  # noqa: E402

COMMITTED = REPO / "benchmarks" / "out" / "error_vs_time_summary.json"


def _row(case, group, setting, t, err, *, stable=True, lo=None, hi=None, dt=1e-3):
    return {"case": case, "group": group, "setting": setting, "stable": stable,
            "max_error_deg": err, "rms_error_deg": err, "max_strain": 1e-4,
            "time_s": t, "time_min_s": t if lo is None else lo,
            "time_max_s": t if hi is None else hi, "wall_time_s": 2 * t, "repeats": 3,
            "timestep": dt, "message": "" if stable else "step 7: edge strain 0.07"}


def synthetic_rows() -> list[dict]:
    rows = []
    for case in ("degree4", "miura", "miura_10x10", "miura_20x20"):
        rows += [
            _row(case, "defaults", "package defaults", 0.08, 0.007, lo=0.075, hi=0.09),
            _row(case, "baseline", "seed layout + MuJoCo defaults dt=0.002", 0.03, 1.06,
                 dt=2e-3, lo=0.028, hi=0.035),
            _row(case, "timestep", "dt=0.005", 0.035, 0.09, dt=5e-3),
            _row(case, "face", "face_rigidity 1000", 0.07, 0.004, lo=0.06, hi=0.081),
            _row(case, "integrator", "euler dt=0.01", 0.002, None, stable=False, dt=1e-2),
            _row(case, "edge", "solref=mujoco (no error measured)", 0.05, None),
        ]
    # a case the figure has no title for still gets its panel
    rows.append(_row("other_case", "defaults", "package defaults", 1.0, 0.2))
    return rows


def _panel_of(fig) -> dict:
    """gid -> the title of the panel holding that marker."""
    out = {}
    for ax in fig.axes:
        for coll in ax.collections:
            if coll.get_gid():
                out[coll.get_gid()] = ax.get_title()
    return out


def _check_every_row_drawn(rows, summary, run=None):
    for r in rows:
        r.setdefault("pareto", False)
    fig = fig_f.plot(rows, summary, run=run)
    try:
        drawn = fig_f.drawn_rows(fig)
        want = {fig_f.row_gid(r) for r in rows}
        assert len(want) == len(rows), "two rows of one case share a setting label"
        assert set(drawn) == want, (want - set(drawn), set(drawn) - want)
        panels = _panel_of(fig)
        for r in rows:
            x, y = drawn[fig_f.row_gid(r)]
            title = fig_f.CASE_TITLE.get(r["case"], r["case"])
            assert panels[fig_f.row_gid(r)].startswith(title), (r["case"], panels)
            if r["stable"] and r["max_error_deg"] is not None:
                assert x == pytest.approx(r["time_s"], rel=1e-12)
                assert y == pytest.approx(r["max_error_deg"], rel=1e-12)
            else:  # on the top edge, above every stable point of its case, at its time
                errs = [q["max_error_deg"] for q in rows if q["case"] == r["case"]
                        and q["stable"] and q["max_error_deg"] is not None]
                assert y > max(errs + [1.0])
                assert x == pytest.approx(max(r["time_s"], 1e-4), rel=1e-12)
        # the defaults are labelled with the step they ran at, in every panel
        for ax in fig.axes:
            if not ax.get_visible() or not ax.collections:
                continue
            texts = " ".join(t.get_text() for t in ax.texts)
            assert "derived dt = " in texts, ax.get_title()
        return fig, drawn
    finally:
        plt.close(fig)


def test_every_synthetic_row_is_drawn():
    rows = synthetic_rows()
    error_vs_time._mark_pareto(rows)
    summary = error_vs_time.summarize(rows)
    run = {"machine": {"cpu": "test cpu", "cores": 2, "mujoco": "4"},
           "uptime_start": "load average: 1.00, 1.00, 1.00"}
    _check_every_row_drawn(rows, summary, run)


def test_time_range_is_drawn_as_error_bars():
    rows = synthetic_rows()
    error_vs_time._mark_pareto(rows)
    fig = fig_f.plot(rows, error_vs_time.summarize(rows))
    try:
        for ax in fig.axes:
            if not ax.get_visible() or not ax.collections:
                continue
            case = next(c for c in {r["case"] for r in rows}
                        if ax.get_title().startswith(fig_f.CASE_TITLE.get(c, c)))
            ranged = [r for r in rows if r["case"] == case and r["stable"]
                      and r["max_error_deg"] is not None and r["time_max_s"] > r["time_min_s"]]
            bars = [c for c in ax.collections if isinstance(c, LineCollection)]
            spans = sorted((min(s[0][0], s[1][0]), max(s[0][0], s[1][0]))
                           for c in bars for s in c.get_segments())
            assert spans == sorted((r["time_min_s"], r["time_max_s"]) for r in ranged)
    finally:
        plt.close(fig)


def test_summary_says_why_dominating_settings_are_not_default():
    rows = synthetic_rows()
    error_vs_time._mark_pareto(rows)
    s = error_vs_time.summarize(rows)["degree4"]
    assert not s["defaults_on_front"]
    dom = {d["setting"]: d for d in s["dominating_defaults"]}
    assert set(dom) == {"face_rigidity 1000"}
    assert dom["face_rigidity 1000"]["why_not_default"] == \
        error_vs_time.NOT_DEFAULT_BECAUSE["face"]
    assert not dom["face_rigidity 1000"]["beyond_noise"]  # 0.06-0.081 overlaps 0.075-0.09
    assert "euler dt=0.01" in s["unstable"]


def test_figure_file_reads_and_draws_every_row(tmp_path):
    """``make`` reads the benchmark's file (the path the figure takes in make_all)."""
    rows = synthetic_rows()
    error_vs_time._mark_pareto(rows)
    common.write_json(tmp_path / "error_vs_time_summary.json",
                      {"summary": error_vs_time.summarize(rows), "rows": rows,
                       "run": {"machine": {"cpu": "c", "cores": 2}, "uptime_start": "u"}})
    got_rows, summary, run = fig_f.load_doc(tmp_path)
    assert run["uptime_start"] == "u" and len(got_rows) == len(rows)
    _check_every_row_drawn(got_rows, summary, run)
    paths = fig_f.make(tmp_path / "figs", data_dir=tmp_path)
    assert sorted(p.suffix for p in paths) == [".pdf", ".png"]


def test_large_rows_repeat_and_stop_at_a_failure(monkeypatch):
    """run_large: one row per planned setting, repeats as planned, CPU time of stepping,
    an unstable setting not repeated after its failure."""
    import origami.validate.cases as vc
    from origami.validate.result import CaseResult

    calls = []

    def fake_run_case(name, settings=None):
        calls.append((name, dict(settings or {})))
        bad = (settings or {}).get("timestep") == 1e-2
        r = CaseResult.__new__(CaseResult)
        r.max_error_deg = None if bad else 0.1 + 0.01 * len(calls)
        r.rms_error_deg = r.max_error_deg
        r.max_strain = 1e-4
        r.error = "step 3, t=0.03 s: edge strain 0.9 exceeds" if bad else None
        r.steps = 3 if bad else 100
        r.wall_time_s = 2.0 * len(calls)
        r.passed = not bad
        r.extra = {"step_cpu_s": float(len(calls)), "timestep": 5e-4}
        return r

    monkeypatch.setattr(vc, "run_case", fake_run_case)
    rows = error_vs_time.run_large()
    plan = [(b, p) for b, ps in error_vs_time.LARGE_SETTINGS.items() for p in ps]
    assert [(r["case"], r["setting"]) for r in rows] == [(b, p[1]) for b, p in plan]
    for r, (bench, (_, _, st, n)) in zip(rows, plan, strict=True):
        assert r["validate_case"] == error_vs_time.LARGE_CASES[bench]
        assert r["s_validate_settings"] == st
        if st.get("timestep") == 1e-2:
            assert not r["stable"] and r["repeats"] == 1
        else:
            assert r["stable"] and r["repeats"] == n
            assert r["time_min_s"] <= r["time_s"] <= r["time_max_s"]
            assert r["time_max_s"] - r["time_min_s"] == pytest.approx(n - 1)
    # the defaults carry no timestep: derive_options picks it when the case runs
    assert all("timestep" not in st for name, st in calls[:3])
    assert len(calls) == sum(1 if st.get("timestep") == 1e-2 else n for _, (_, _, st, n)
                             in plan)


@pytest.mark.skipif(not COMMITTED.is_file(), reason="no committed benchmark output")
def test_committed_benchmark_output_is_drawn_whole():
    doc = common.read_json(COMMITTED)
    rows = doc["rows"]
    assert {"degree4", "miura", "miura_10x10", "miura_20x20"} <= {r["case"] for r in rows}
    assert "uptime" in doc["run"]["machine"] and doc["run"]["uptime_end"]
    _check_every_row_drawn(rows, doc["summary"], doc["run"])


def test_parts_combine_into_one_sweep():
    """Parts of the sweep run in separate processes combine into the rows of one run: the
    Pareto front is marked again over the union, and overlapping parts are refused."""
    rows = synthetic_rows()
    big = [r for r in rows if r["case"] == "miura_20x20"]
    part_a = [r for r in big if r["group"] == "face"]
    part_b = [r for r in big if r["group"] != "face"]
    for part in (part_a, part_b):
        error_vs_time._mark_pareto(part)
    assert next(r for r in part_b if r["group"] == "defaults")["pareto"]  # alone: on it
    got, summary = error_vs_time.combine([{"rows": part_a}, {"rows": part_b}])
    assert sorted((r["case"], r["setting"]) for r in got) == sorted(
        (r["case"], r["setting"]) for r in big)
    dflt = next(r for r in got if r["group"] == "defaults")
    assert not dflt["pareto"]  # face_rigidity 1000 (the other part) dominates it
    assert [d["setting"] for d in summary["miura_20x20"]["dominating_defaults"]] == [
        "face_rigidity 1000"]
    with pytest.raises(ValueError, match="two of the combined parts"):
        error_vs_time.combine([{"rows": part_a}, {"rows": part_a}])
    # a part without the defaults still summarizes (rows only)
    assert "defaults" not in error_vs_time.summarize(part_a)["miura_20x20"]


def _bench():
    sys.path.insert(0, str(REPO / "benchmarks"))
    import bench_error_vs_time

    return bench_error_vs_time


def test_repeats_of_a_row_in_two_parts_pool_into_one_row():
    """--pool-repeats: an old 1-repeat row and a new 1-repeat run of the same (deterministic)
    setting become one row with both times (median, min-max); a row whose runs disagree on
    the physics (another tree: other step or error) is refused, never averaged."""
    b = _bench()
    old = _row("miura_20x20", "defaults", "package defaults", 179.4, 0.0582, dt=5e-4)
    old["repeats"] = 1
    new = dict(old, time_s=151.0, time_min_s=151.0, time_max_s=151.0, wall_time_s=300.0)
    got = b.pool_rows(old, new)
    assert got["repeats"] == 2 and (got["time_min_s"], got["time_max_s"]) == (151.0, 179.4)
    assert got["time_s"] == pytest.approx(0.5 * (151.0 + 179.4))
    assert got["max_error_deg"] == old["max_error_deg"]
    two = dict(new, repeats=2, time_min_s=150.0, time_max_s=152.0)
    got3 = b.pool_rows(old, two)
    assert got3["repeats"] == 3 and got3["time_s"] == 152.0
    with pytest.raises(ValueError, match="the runs differ"):
        b.pool_rows(old, dict(new, max_error_deg=0.07))
    with pytest.raises(ValueError, match="the runs differ"):
        b.pool_rows(old, dict(new, timestep=1e-3))
    with pytest.raises(ValueError, match="repeats"):
        b.pool_rows(dict(old, repeats=3), new)
    face = _row("miura_20x20", "face", "face_rigidity 1000", 170.0, 0.03, dt=5e-4)
    face["repeats"] = 1
    docs = b.pool_repeats([{"rows": [old]}, {"rows": [new, face]}])
    rows, _ = error_vs_time.combine(docs)
    assert sorted((r["setting"], r["repeats"]) for r in rows) == [
        ("face_rigidity 1000", 1), ("package defaults", 2)]


def test_fill_plans_exactly_the_missing_large_runs():
    """--fill: absent rows of the plan run in full, present ones only their missing repeats;
    an unstable row does not count as present; other sections are left alone."""
    b = _bench()
    have = [dict(_row("miura_20x20", "defaults", "package defaults", 179.4, 0.058, dt=5e-4),
                 repeats=1),
            dict(_row("miura_20x20", "timestep", "dt=0.002", 42.6, 0.68, dt=2e-3), repeats=1),
            dict(_row("miura_10x10", "defaults", "package defaults", 22.6, 0.14), repeats=2)]
    plan = b.missing_plan({"rows": have}, {"miura_20x20"}, repeats=2)
    assert plan == [("miura_20x20", "package defaults", 1),
                    ("miura_20x20", "face_rigidity 1000", 2), ("miura_20x20", "dt=0.002", 1)]
    # the plan's own repeats (1 at 20 x 20): only the absent face_rigidity 1000 row
    assert b.missing_plan({"rows": have}, {"miura_20x20"}, None) == [
        ("miura_20x20", "face_rigidity 1000", 1)]
    have[1]["stable"] = False
    assert ("miura_20x20", "dt=0.002", 2) in b.missing_plan({"rows": have}, {"miura_20x20"}, 2)


def test_rows_rerun_on_a_changed_tree_replace_the_old_ones():
    b = _bench()
    old = _row("miura_20x20", "defaults", "package defaults", 179.4, 0.058, dt=5e-4)
    keep = _row("miura_10x10", "defaults", "package defaults", 22.6, 0.14)
    new = _row("miura_20x20", "defaults", "package defaults", 90.0, 0.05, dt=1e-3)
    docs = b.replace_rows([{"rows": [old, keep]}, {"rows": [new]}])
    rows, _ = error_vs_time.combine(docs)
    got = {(r["case"], r["setting"]): r["timestep"] for r in rows}
    assert got == {("miura_20x20", "package defaults"): 1e-3,
                   ("miura_10x10", "package defaults"): keep["timestep"]}
