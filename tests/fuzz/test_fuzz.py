"""Issue 13 fuzz suite: the FOLD, SVG, scene, study and GUI-request parsers under
Hypothesis with structure-aware generators, each input in a worker subprocess under a
memory limit (what the imports use + 1 GB, RLIMIT_AS) and a time limit (10 s per input).

Fails on any exception other than OrigamiError (MemoryError and RecursionError included),
a multi-line error message, an input over its time limit, a dead worker, a NaN in a result
or a 5xx answer / bare NaN from the GUI.  Every failing input is written to
``tests/fuzz/regressions/`` (commit it: it is replayed by :func:`test_regression_case`
from then on).  Failures of parsers this suite does not fix are kept there with an
``"xfail"`` reason and replayed as ``xfail(strict=True)``; the live fuzz run ignores
failures with the same signature (exception type and package module).

Budget: ``ORIGAMI_FUZZ_SECONDS`` (default 100) split over the targets; the number of
inputs tried per target is printed, and written to the JSON file named by
``ORIGAMI_FUZZ_COUNTS`` when that is set (``benchmarks/out/fuzz_counts.json`` for the README's
figure; a plain test run leaves every tracked file alone).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
CASES = HERE / "regressions"
SHARE = {"fold": 0.25, "svg": 0.2, "scene": 0.2, "study": 0.15, "gui": 0.2}
BUDGET = float(os.environ.get("ORIGAMI_FUZZ_SECONDS", "100"))


def signature(error: str) -> str:
    """Exception type and the package module it came from ("RecursionError at
    sim/scene.py"); without a module, the type and the start of the message."""
    m = re.match(r"(\w+) at ([\w/]+\.py)", error)
    if m:
        return f"{m.group(1)} at {m.group(2)}"
    return re.sub(r"[-+]?\d[\d.e+-]*", "#", error)[:60]


def _case_files() -> list[Path]:
    return sorted(CASES.glob("*.json"))


def _read(p: Path) -> dict:
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(25000)
    try:
        return json.loads(p.read_text())
    finally:
        sys.setrecursionlimit(old)


def _known_xfail() -> set:
    return {signature(_read(p)["error"]) for p in _case_files() if _read(p).get("xfail")}


def save_case(case: dict) -> Path:
    CASES.mkdir(exist_ok=True)
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(25000)
    try:
        text = json.dumps(case)
    finally:
        sys.setrecursionlimit(old)
    name = f"{case['target']}-{hashlib.sha256(text.encode()).hexdigest()[:12]}.json"
    path = CASES / name
    path.write_text(text)
    return path


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    files = _case_files()
    if not files:
        return {}
    out = tmp_path_factory.mktemp("replay")
    p = subprocess.run([sys.executable, "-m", "tests.fuzz.worker", "replay", str(out),
                        *map(str, files)], cwd=str(ROOT), env=_env(), capture_output=True,
                       text=True, timeout=60 + 15 * len(files))
    res = out / "replay.json"
    if not res.is_file():
        last = (out / "replay.current").read_text() if (out / "replay.current").is_file() else "?"
        pytest.fail(f"replay worker died (exit {p.returncode}) on {last}: {p.stderr[-800:]}")
    return json.loads(res.read_text())


def _params():
    out = []
    for p in _case_files():
        case = _read(p)
        marks = [pytest.mark.xfail(strict=True, reason=case["xfail"])] if case.get("xfail") else []
        out.append(pytest.param(p, id=p.stem, marks=marks))
    return out


@pytest.mark.parametrize("path", _params())
def test_regression_case(path, replayed):
    """Every input that once failed is handled now (or is a known, xfailed defect)."""
    err = replayed[str(path)]
    assert err is None, f"{path.name}: {err}"


def _record_count(counts_file: Path, target: str, doc: dict, seconds: float) -> None:
    """Merge one target's input count into ``counts_file`` (written atomically)."""
    from origami.atomic import atomic_write_text

    counts = json.loads(counts_file.read_text()) if counts_file.is_file() else {}
    counts[target] = {"inputs": doc["count"], "seconds": seconds,
                      "memory_cap_mb": round(doc["mem_cap_bytes"] / 2**20)}
    counts["total_inputs"] = sum(v["inputs"] for k, v in counts.items() if k in SHARE)
    counts["load"] = list(os.getloadavg())
    counts_file.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(counts_file, json.dumps(counts, indent=2) + "\n")


@pytest.mark.parametrize("target", list(SHARE))
def test_fuzz(target, tmp_path):
    seconds = max(2.0, BUDGET * SHARE[target])
    p = subprocess.run([sys.executable, "-m", "tests.fuzz.worker", "fuzz", target,
                        str(seconds), str(tmp_path)], cwd=str(ROOT), env=_env(),
                       capture_output=True, text=True, timeout=seconds + 120)
    res = tmp_path / f"{target}.result.json"
    if not res.is_file():
        cur = tmp_path / f"{target}.current.json"
        inp = _read(cur) if cur.is_file() else None
        saved = save_case({"target": target, "input": inp,
                           "error": f"worker died (exit {p.returncode})"})
        pytest.fail(f"the {target} worker died (exit {p.returncode}); input saved to "
                    f"{saved}: {p.stderr[-600:]}")
    doc = _read(res)
    counts_path = os.environ.get("ORIGAMI_FUZZ_COUNTS")
    if counts_path:
        _record_count(Path(counts_path), target, doc, seconds)
    print(f"fuzz {target}: {doc['count']} inputs in {seconds:g} s")
    assert doc["count"] > 0
    known = _known_xfail()
    new = [f for f in doc["failures"] if signature(f["error"]) not in known]
    saved = [save_case(f) for f in new]
    assert not new, (f"{len(new)} new fuzz failures of {target} (saved as regression "
                     "cases): " + "; ".join(f"{s.name}: {f['error'][:150]}"
                                             for s, f in zip(saved, new, strict=True)))
