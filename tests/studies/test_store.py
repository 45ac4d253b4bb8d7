"""The results folder under crashes: corrupt run files, a killed parent of a process pool."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from origami.studies import store
from origami.studies.runner import run_study

CREASE = {"version": 1, "pattern": {"library": "single_crease",
                                    "params": {"width": 0.1, "height": 0.05}},
          "joints": [{"vertices": [0, 1, 4, 5], "type": "pinned"}],
          "folds": {"default": {"model": "spring", "stiffness": 0.001, "rest_angle": 0}},
          "sim": {"duration": 0.04, "record_rate": 100}}
STUDY = {"study": 1, "name": "crease", "scene": CREASE, "record": False,
         "metrics": ["fold_angles"],
         "parameters": {"k": {"path": "folds.default.stiffness",
                              "values": [0.001, 0.002, 0.004, 0.008]}}}


@pytest.mark.parametrize("content", [b"", b"{", b"\x00\x00\x00", b'{"run": "other"}', b"[]"])
def test_resume_treats_an_empty_or_corrupt_run_file_as_unfinished(tmp_path, content):
    out = tmp_path / "o"
    first = run_study(STUDY, out)
    victim = first.rows[1]["run"]
    (out / "runs" / f"{victim}.json").write_bytes(content)  # as a crash may leave it
    assert store.read_row(out, victim) is None
    assert victim not in store.finished_runs(out)
    again = run_study(STUDY, out, resume=True)
    assert again.executed == 1 and again.reused == 3
    assert store.read_row(out, victim)["run"] == victim
    strip = [{k: v for k, v in r.items() if not k.endswith("time_s")} for r in again.rows]
    assert strip == [{k: v for k, v in r.items() if not k.endswith("time_s")}
                     for r in first.rows]


def _children(pid: int) -> set[int]:
    """Live (non-zombie) descendants of ``pid``, from /proc."""
    parents: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        rest = stat[stat.rindex(")") + 2:].split()
        if rest[0] != "Z":
            parents[int(d.name)] = int(rest[1])
    out: set[int] = set()
    todo = [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parents.items() if pp == p}
        todo += list(kids - out)
        out |= kids
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2:].split()[0] != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_the_parent_of_a_pool_leaves_no_process(tmp_path, sig):
    doc = dict(STUDY, scene=dict(CREASE, sim={"duration": 20.0, "record_rate": 10}),
               parameters={"k": {"path": "folds.default.stiffness",
                                 "values": [0.001 * (i + 1) for i in range(6)]}})
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    code = ("import sys; from origami.cli import main; "
            f"sys.exit(main(['study', {str(path)!r}, '-o', {str(tmp_path / 'o')!r}, "
            "'--workers', '2', '-q']))")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    kids: set[int] = set()
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:  # 2 workers and the resource tracker
            kids = _children(parent.pid)
            if len(kids) >= 3:
                break
            time.sleep(0.2)
        assert len(kids) >= 3, f"the pool did not start: {kids}"
        time.sleep(1.0)  # the workers are importing or running
        os.kill(parent.pid, sig)
        parent.wait(10)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.2)
        left = [k for k in kids if _alive(k)]
        assert not left, f"still alive after the parent was killed: {left}"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        for k in kids:  # only when the test fails: end what it started
            if _alive(k):
                os.kill(k, signal.SIGKILL)
