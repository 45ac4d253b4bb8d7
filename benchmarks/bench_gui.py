"""GUI responsiveness: edit round trips and simulation frames while a DOF count runs.

Serves a :class:`origami.gui.session.GuiSession` with uvicorn on 127.0.0.1 (as ``origami
gui`` does), runs its simulation with one WebSocket page attached (counting the binary frames
it receives), keeps a DOF count running in the background the whole time (the cache is
dropped after each count, as after an edit of the sheet), and sends edits over HTTP, timing
each round trip (request sent -> new state received).  Two designs:

* ``fig1``: the seed paper's Fig. 1 scene (``origami/data/main_scene.json``);
* ``miura441``: a 20 x 20 Miura-ori (441 vertices), flat, with folds driven by springs.

Edits alternate a vertex added beside the sheet, its removal (undo), and a change of a fold
edge's target angle (the sheet is triangulated and its start shape solved again).  Goal
(issue 14): p95 < 100 ms for edits and >= 20 frames/s, while a DOF count runs.  Wall times
on a shared machine are noisy: the load (``os.getloadavg``) is written next to them.

Edits ask for a delta (``?since=R``) as the page does; a server without deltas ignores it.
``--before DIR`` measures another checkout (the main branch) too, interleaved design by
design and round by round; ``cpu_per_edit`` in the output is the server's own CPU time per
edit (apply, reply, JSON), measured in a process per checkout: unlike the wall-clock
round trips it hardly depends on the machine's load.

    python benchmarks/bench_gui.py --quick
    python benchmarks/bench_gui.py --before /work/main --rounds 2
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# --src DIR measures another checkout (e.g. the main branch, for the "before" numbers)
_SRC = sys.argv[sys.argv.index("--src") + 1] if "--src" in sys.argv[:-1] else str(ROOT)
sys.path.insert(0, _SRC)  # run from a clone without installing
os.environ["PYTHONPATH"] = _SRC  # the server's DOF worker process imports the same code


def _uptime() -> str:
    """The ``uptime`` line (load averages), as the project reports them beside figures."""
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True,
                              timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "load average: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _serve(session):
    import uvicorn

    from origami.gui.server import create_app

    port = _free_port()
    srv = uvicorn.Server(uvicorn.Config(create_app(session), host="127.0.0.1", port=port,
                                        log_level="warning", lifespan="on"))
    th = threading.Thread(target=srv.run, daemon=True)
    th.start()
    while not srv.started:
        time.sleep(0.02)
    return srv, th, port


def _frames(port: int, stop: threading.Event, out: dict) -> None:
    import websockets

    async def run():
        async with websockets.connect(f"ws://127.0.0.1:{port}/ws",
                                      origin=f"http://127.0.0.1:{port}") as ws:
            while not stop.is_set():
                try:
                    m = await asyncio.wait_for(ws.recv(), 0.5)
                except TimeoutError:
                    continue
                if isinstance(m, bytes):
                    out["frames"] += 1
                    out["times"].append(time.perf_counter())
                    # the frame's simulated time (header: magic, seq, V, F, O, time):
                    # frames repeating a state would not count as new ones
                    t_sim = struct.unpack_from("<f", m, 20)[0]
                    if t_sim != out["last_t"]:
                        out["new"] += 1
                        out["last_t"] = t_sim

    asyncio.run(run())


def serve_forever(name: str, port: int, in_process_dof: bool) -> None:
    """The server process: one design, its simulation running, DOF counts back to back."""
    import uvicorn

    from origami.gui.server import create_app

    session = designs()[name]
    if in_process_dof:
        session.dof_workers = 0
    import origami

    stop = threading.Event()
    # counts as (start, end) wall clock times, to tell how much of the edits a count overlapped
    stats = {"counts": [], "origami": origami.__file__}

    def dof_loop():
        while not stop.is_set():
            with session.lock:
                session._dof = None  # as after an edit of the sheet: count again
            t0 = time.time()
            session.dof()
            stats["counts"].append((t0, time.time()))
            stats["dof_stats"] = dict(session.dof_stats)
            out = Path(os.environ["BENCH_GUI_DOF"])
            tmp = out.with_suffix(".tmp")
            tmp.write_text(json.dumps(stats))
            tmp.replace(out)  # never half-written when the measurement reads it

    threading.Thread(target=dof_loop, daemon=True).start()
    uvicorn.run(create_app(session), host="127.0.0.1", port=port, log_level="warning")


def measure(name: str, edits: int, warm: float, in_process_dof: bool,
            src: str = _SRC) -> dict:
    import httpx

    port = _free_port()
    dof_file = Path(tempfile.mkdtemp()) / "dof.json"
    env = {**os.environ, "BENCH_GUI_DOF": str(dof_file), "PYTHONPATH": src}
    cmd = [sys.executable, __file__, "--serve", name, "--port", str(port), "--src", src]
    if in_process_dof:
        cmd.append("--in-process-dof")
    proc = subprocess.Popen(cmd, env=env)
    base = f"http://127.0.0.1:{port}"
    client = httpx.Client(base_url=base, headers={"origin": base}, timeout=120)
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                client.get("/api/state").raise_for_status()
                break
            except httpx.HTTPError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("the server did not start") from None
                time.sleep(0.2)
        t0 = time.perf_counter()
        client.post("/api/sim", json={"action": "start"}).raise_for_status()
        start_s = time.perf_counter() - t0
        stop = threading.Event()
        fr = {"frames": 0, "times": [], "new": 0, "last_t": None}
        th = threading.Thread(target=_frames, args=(port, stop, fr), daemon=True)
        th.start()
        time.sleep(warm)
        st = client.get("/api/state").json()
        fold = next(e["id"] for e in st["edges"] if e["kind"] in ("M", "V"))
        x_off = max(float(v["x"]) for v in st["vertices"]) + 10.0
        lat = {"add_vertex": [], "undo": [], "set_fold_target": []}
        sizes = []
        rev = st["revision"]
        f0, n0, t_start, wall0 = fr["frames"], fr["new"], time.perf_counter(), time.time()
        for i in range(edits):
            for kind, body in (("add_vertex", {"op": "add_vertex", "x": x_off + i, "y": 0.0}),
                               ("undo", {"op": "undo"}),
                               ("set_fold_target", {"op": "set_edges", "ids": [fold],
                                                    "target": 10.0 + i})):
                t1 = time.perf_counter()
                # as the page does: ask for the changes since the revision it has (a server
                # without deltas ignores the parameter and sends the whole state)
                r = client.post(f"/api/edit?since={rev}", json=body)
                r.raise_for_status()
                reply = r.json()
                lat[kind].append(time.perf_counter() - t1)
                sizes.append(len(r.content))
                rev = reply["result"]["revision"]
            time.sleep(0.05)  # a user does not edit back to back
        elapsed = time.perf_counter() - t_start
        wall1 = time.time()
        frames = fr["frames"] - f0
        new_frames = fr["new"] - n0
        sim = client.get("/api/state").json()["sim"]
        stop.set()
        client.post("/api/sim", json={"action": "stop"})
        th.join(timeout=5)
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    stats = json.loads(dof_file.read_text()) if dof_file.exists() else {"counts": []}
    spans = stats["counts"]
    counts = [b - a for a, b in spans]
    # fraction of the edit window during which a DOF count was running (the goal's condition)
    busy = sum(max(0.0, min(b, wall1) - max(a, wall0)) for a, b in spans) / (wall1 - wall0)
    allv = np.concatenate([np.asarray(v) for v in lat.values()])
    return {"design": name, "vertices": len(st["vertices"]), "edits": int(allv.size),
            "edit_p50_ms": round(1e3 * float(np.percentile(allv, 50)), 1),
            "edit_p95_ms": round(1e3 * float(np.percentile(allv, 95)), 1),
            "per_edit_p95_ms": {k: round(1e3 * float(np.percentile(v, 95)), 1)
                                for k, v in lat.items()},
            "reply_bytes_median": int(np.median(sizes)),
            "frames_per_s": round(frames / elapsed, 1),
            "new_states_per_s": round(new_frames / elapsed, 1), "sim_rtf": sim.get("rtf"),
            "sim_time_s": sim.get("time"), "solver": sim.get("solver"),
            "run_start_s": round(start_s, 2),
            "dof_counts_done": len(counts), "dof_busy_fraction": round(busy, 2),
            "dof_stats": stats.get("dof_stats"), "origami": stats.get("origami"),
            "dof_count_s_median": round(float(np.median(counts)), 3) if counts else None,
            "seconds": round(elapsed, 2), "loadavg": [round(x, 2) for x in os.getloadavg()],
            "uptime": _uptime(),
            "dof": "in process" if in_process_dof else "worker process", "src": src}


def cpu_per_edit(name: str, edits: int) -> dict:
    """CPU seconds of the server's own work per edit, in this process (no HTTP, no load
    sensitivity): apply the edit, build the reply (a delta where the code has them) and
    encode it as JSON, as ``POST /api/edit`` does.  Run with ``--cpu`` in a process per
    checkout (``--src``)."""
    session = designs()[name]
    session.dof_workers = 0
    st = session.state()
    fold = next(e["id"] for e in st["edges"] if e["kind"] in ("M", "V"))
    x_off = max(float(v["x"]) for v in st["vertices"]) + 10.0
    delta = hasattr(session, "state_reply")
    out: dict[str, list[float]] = {"add_vertex": [], "undo": [], "set_fold_target": []}
    size = []
    for i in range(edits + 2):
        for kind, body in (("add_vertex", {"op": "add_vertex", "x": x_off + i, "y": 0.0}),
                           ("undo", {"op": "undo"}),
                           ("set_fold_target", {"op": "set_edges", "ids": [fold],
                                                "target": 10.0 + i})):
            rev = session.design.revision
            t0 = time.process_time()
            result = session.design.apply(body)
            reply = ({"result": result, **session.state_reply(rev)} if delta
                     else {"result": result, "state": session.state()})
            text = json.dumps(reply, separators=(",", ":"))
            if i >= 2:  # the first rounds fill caches
                out[kind].append(time.process_time() - t0)
                size.append(len(text))
    allv = np.concatenate([np.asarray(v) for v in out.values()])
    return {"design": name, "src": _SRC, "deltas": delta, "edits": int(allv.size),
            "cpu_ms_median": round(1e3 * float(np.median(allv)), 2),
            "cpu_ms_per_edit": {k: round(1e3 * float(np.median(v)), 2) for k, v in out.items()},
            "reply_bytes_median": int(np.median(size)),
            "loadavg": [round(x, 2) for x in os.getloadavg()]}


def designs():
    from origami.gui.session import GuiSession
    from origami.pattern.library import miura_ori
    from origami.sim.scene import builtin_scene_path, load_scene

    root = tempfile.mkdtemp()
    fig1 = GuiSession(root)
    # the run pauses at sim.duration (4 s, reached before the edits end): keep it running
    # for the whole measurement, so frames are counted while the edits go on
    doc = json.loads(Path(builtin_scene_path("main_scene")).read_text(encoding="utf-8"))
    doc["sim"]["duration"] = 600.0
    fig1.design.load_scene(load_scene(doc))
    miura = GuiSession(root)
    miura.design.load_pattern(miura_ori(m=20, n=20, a=0.01, b=0.01), name="miura441")
    miura.design.apply({"op": "fold_to_targets", "angle": 30, "stiffness": 1e-4})
    return {"fig1": fig1, "miura441": miura}


def _summary(results: list[dict]) -> list[dict]:
    """Median over rounds of each (design, code): edit p50/p95, frames/s, reply size."""
    rows = []
    for name in dict.fromkeys(r["design"] for r in results):
        for code in dict.fromkeys(r["code"] for r in results):
            rs = [r for r in results if r["design"] == name and r["code"] == code]
            if rs:
                rows.append({"design": name, "code": code, "rounds": len(rs), **{
                    k: float(np.median([r.get(k, np.nan) for r in rs]))
                    for k in ("edit_p50_ms", "edit_p95_ms", "frames_per_s", "new_states_per_s",
                              "reply_bytes_median", "run_start_s")}})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer edits")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out" / "bench_gui.json"))
    ap.add_argument("--in-process-dof", action="store_true",
                    help="count DOF in the server's process (the old way), for comparison")
    ap.add_argument("--src", default=str(ROOT),
                    help="the checkout to measure (default this one; e.g. /work/main)")
    ap.add_argument("--before", help="also measure this checkout (e.g. /work/main), "
                    "interleaved with --src")
    ap.add_argument("--rounds", type=int, default=1, help="rounds of every measurement")
    ap.add_argument("--cpu-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--serve", help=argparse.SUPPRESS)
    ap.add_argument("--port", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.serve:
        serve_forever(args.serve, args.port, args.in_process_dof)
        return 0
    edits = 8 if args.quick else 30
    if args.cpu_only:
        print(json.dumps([cpu_per_edit(n, edits) for n in ("fig1", "miura441")]))
        return 0
    up0 = _uptime()
    # CPU per edit of each checkout, in a process of its own (before and after in turn)
    cpu = []
    for src in [args.src] + ([args.before] if args.before else []):
        run = subprocess.run([sys.executable, __file__, "--cpu-only", "--src", src]
                             + (["--quick"] if args.quick else []),
                             capture_output=True, text=True, env={**os.environ,
                                                                  "PYTHONPATH": src})
        if run.returncode != 0:
            raise RuntimeError(run.stderr)
        for row in json.loads(run.stdout.strip().splitlines()[-1]):
            row["code"] = "after" if src == args.src else "before"
            print(json.dumps(row), flush=True)
            cpu.append(row)
    # --before DIR: the same measurement of another checkout, interleaved design by design
    # and round by round (the machine's load drifts; back-to-back pairs compare fairly)
    codes = [("after", args.src)] + ([("before", args.before)] if args.before else [])
    results = []
    for rnd in range(args.rounds):
        for name in ("fig1", "miura441"):
            for label, src in codes if rnd % 2 == 0 else codes[::-1]:
                res = measure(name, edits, 3.0 if args.quick else 5.0, args.in_process_dof,
                              src)
                res.update(code=label, round=rnd)
                print(json.dumps(res), flush=True)
                results.append(res)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"uptime_start": up0, "uptime_end": _uptime(),
                               "command": " ".join(["python", "benchmarks/bench_gui.py"]
                                                   + (argv if argv is not None
                                                      else sys.argv[1:])),
                               "cpu_per_edit": cpu, "results": results,
                               "summary": _summary(results),
                               "goal": {"edit_p95_ms": 100, "frames_per_s": 20}}, indent=1))
    for row in _summary(results):
        print(row)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
