"""Fuzz worker: runs many inputs of one target in this process, under limits.

    python -m tests.fuzz.worker fuzz TARGET SECONDS OUTDIR [--mem-mb 1024] [--seed N]
    python -m tests.fuzz.worker replay OUTDIR CASE.json [CASE.json ...]

Limits: the address space is capped at (what the imports use) + ``--mem-mb`` MB with
``resource.setrlimit(RLIMIT_AS)`` and every input gets :data:`INPUT_SECONDS` of wall
time (``signal.setitimer``; the alarm raises :class:`InputTimeout`, a BaseException the
package cannot swallow).  Before each input it is written to ``OUTDIR/TARGET.current.json``
so that if the process dies (a hang in C code, the OOM killer) the parent still has the
input.  ``fuzz`` generates inputs with Hypothesis in batches of :data:`BATCH` examples
(one seed each) until SECONDS have passed, records every failure (an exception other than
OrigamiError, MemoryError/RecursionError, a timeout, a NaN result) without stopping, and
writes ``OUTDIR/TARGET.result.json``: ``{"count": inputs tried, "failures": [...]}``.
``replay`` runs saved cases and writes ``OUTDIR/replay.json``: ``{case file: error or
null}``.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time
import traceback
from pathlib import Path

INPUT_SECONDS = 10.0
BATCH = 50


class InputTimeout(BaseException):
    """One input ran longer than INPUT_SECONDS."""


def _alarm(signum, frame):
    raise InputTimeout(f"input took more than {INPUT_SECONDS:g} s")


def _limit_memory(mem_mb: int) -> int:
    with open("/proc/self/status") as fh:
        vm = next(int(line.split()[1]) * 1024 for line in fh if line.startswith("VmSize"))
    cap = vm + mem_mb * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    return cap


def _describe(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    where = ""
    for fr in reversed(tb):
        if "/origami/" in fr.filename:
            where = f" at {fr.filename.split('/origami/')[-1]}:{fr.lineno}"
            break
    first = (str(exc).splitlines() or [""])[0][:300]
    return f"{type(exc).__name__}{where}: {first}"


def dumps(x) -> str:
    """JSON text of an input (NaN allowed; deep nesting allowed up to 20000 levels)."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 25000))
    try:
        return json.dumps(x)
    finally:
        sys.setrecursionlimit(old)


def loads(text: str):
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 25000))
    try:
        return json.loads(text)
    finally:
        sys.setrecursionlimit(old)


def run_one(target, value) -> str | None:
    """None if the input was handled well, else a one-line description of the failure."""
    from origami.errors import OrigamiError

    signal.setitimer(signal.ITIMER_REAL, INPUT_SECONDS)
    try:
        target(value)
    except OrigamiError as exc:
        msg = str(exc)
        if "\n" in msg.strip():
            return f"multi-line error message: {msg[:200]!r}"
        return None
    except InputTimeout as exc:
        return f"timeout: {exc}"
    except (Exception, RecursionError, MemoryError) as exc:  # noqa: BLE001 - the point
        return _describe(exc)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    return None


def fuzz(name: str, seconds: float, outdir: Path, mem_mb: int, seed: int) -> None:
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed

    from tests.fuzz import strategies as S
    from tests.fuzz.targets import TARGETS, encode

    strategy = {"fold": S.fold_docs, "svg": S.svg_docs(), "scene": st_scene(S),
                "study": st_study(S), "gui": S.gui_requests}[name]
    target = TARGETS[name]
    target_warm(target)
    cap = _limit_memory(mem_mb)
    current = outdir / f"{name}.current.json"
    state = {"count": 0, "failures": {}, "mem_cap_bytes": cap}
    t_end = time.monotonic() + seconds

    import random

    from hypothesis import strategies as hst

    from tests.fuzz.mutate import variants

    def body(value, rseed):
        try:
            guarded(value, rseed)
        except RecursionError:  # in the harness (deep copies of deep values): skip
            pass

    def guarded(value, rseed):
        if time.monotonic() > t_end:
            return
        one(value)
        old = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old, 25000))  # (harness only: deep copies of deep values)
        try:
            vs = variants(value, name, random.Random(rseed))
        finally:
            sys.setrecursionlimit(old)
        for v in vs:
            if time.monotonic() > t_end:
                return
            one(v)

    def one(value):
        enc = encode(value)
        try:
            text = dumps(enc)
        except (ValueError, TypeError, RecursionError):
            text = json.dumps("<not JSON-serialisable>")
        current.write_text(text)
        state["count"] += 1
        err = run_one(target, value)
        if err is not None:
            key = err.split(":")[0] + err.split(":")[1][:60] if ":" in err else err
            cases = state["failures"].setdefault(key, [])
            if len(cases) < 3:
                cases.append({"target": name, "error": err, "input": loads(text)})

    k = 0
    while time.monotonic() < t_end:
        test = settings(max_examples=BATCH, database=None, deadline=None,
                        phases=(Phase.generate,), suppress_health_check=list(HealthCheck))(
            given(strategy, hst.integers(0, 2**32))(body))
        hseed(seed * 100003 + k)(test)()
        k += 1
    current.unlink(missing_ok=True)
    out = {"target": name, "count": state["count"], "seconds": seconds,
           "mem_cap_bytes": cap, "failures": [c for v in state["failures"].values() for c in v]}
    (outdir / f"{name}.result.json").write_text(dumps(out))


def st_scene(S):
    from hypothesis import strategies as st

    return st.one_of(S.scene_docs, S.scene_docs, S.scene_docs, S.raw_documents)


def st_study(S):
    from hypothesis import strategies as st

    return st.one_of(S.study_docs, S.study_docs, S.study_docs, S.raw_documents)


def target_warm(target) -> None:
    """Import everything the target needs before the memory cap is measured."""
    import origami.gui.server  # noqa: F401
    import origami.pattern.io  # noqa: F401
    import origami.sim.scene  # noqa: F401
    import origami.studies.spec  # noqa: F401
    from tests.fuzz.strategies import SQUARE_FOLD

    run_one(target, SQUARE_FOLD if target.__name__ != "run_gui" else [SQUARE_FOLD])


def replay(outdir: Path, cases: list[str], mem_mb: int) -> None:
    from tests.fuzz.targets import TARGETS

    for t in TARGETS.values():
        target_warm(t)
    _limit_memory(mem_mb)
    results = {}
    for c in cases:
        case = loads(Path(c).read_text())
        (outdir / "replay.current").write_text(c)
        results[c] = run_one(TARGETS[case["target"]], case["input"])
    (outdir / "replay.json").write_text(json.dumps(results))


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    signal.signal(signal.SIGALRM, _alarm)
    mem_mb = 1024
    if "--mem-mb" in argv:
        i = argv.index("--mem-mb")
        mem_mb = int(argv[i + 1])
        del argv[i : i + 2]
    seed = 0
    if "--seed" in argv:
        i = argv.index("--seed")
        seed = int(argv[i + 1])
        del argv[i : i + 2]
    if argv[0] == "fuzz":
        fuzz(argv[1], float(argv[2]), Path(argv[3]), mem_mb, seed)
    elif argv[0] == "replay":
        replay(Path(argv[1]), argv[2:], mem_mb)
    else:
        raise SystemExit(__doc__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
