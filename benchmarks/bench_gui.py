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

    python benchmarks/bench_gui.py --quick
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a clone without installing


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

    asyncio.run(run())


def serve_forever(name: str, port: int, in_process_dof: bool) -> None:
    """The server process: one design, its simulation running, DOF counts back to back."""
    import uvicorn

    from origami.gui.server import create_app

    session = designs()[name]
    if in_process_dof:
        session.dof_workers = 0
    stop = threading.Event()
    stats = {"counts": []}

    def dof_loop():
        while not stop.is_set():
            with session.lock:
                session._dof = None  # as after an edit of the sheet: count again
            t0 = time.perf_counter()
            session.dof()
            stats["counts"].append(time.perf_counter() - t0)
            Path(os.environ["BENCH_GUI_DOF"]).write_text(json.dumps(stats["counts"]))

    threading.Thread(target=dof_loop, daemon=True).start()
    uvicorn.run(create_app(session), host="127.0.0.1", port=port, log_level="warning")


def measure(name: str, edits: int, warm: float, in_process_dof: bool) -> dict:
    import subprocess

    import httpx

    port = _free_port()
    dof_file = Path(tempfile.mkdtemp()) / "dof.json"
    env = {**os.environ, "BENCH_GUI_DOF": str(dof_file)}
    cmd = [sys.executable, __file__, "--serve", name, "--port", str(port)]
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
        fr = {"frames": 0, "times": []}
        th = threading.Thread(target=_frames, args=(port, stop, fr), daemon=True)
        th.start()
        time.sleep(warm)
        st = client.get("/api/state").json()
        fold = next(e["id"] for e in st["edges"] if e["kind"] in ("M", "V"))
        x_off = max(float(v["x"]) for v in st["vertices"]) + 10.0
        lat = {"add_vertex": [], "undo": [], "set_fold_target": []}
        f0, t_start = fr["frames"], time.perf_counter()
        for i in range(edits):
            for kind, body in (("add_vertex", {"op": "add_vertex", "x": x_off + i, "y": 0.0}),
                               ("undo", {"op": "undo"}),
                               ("set_fold_target", {"op": "set_edges", "ids": [fold],
                                                    "target": 10.0 + i})):
                t1 = time.perf_counter()
                client.post("/api/edit", json=body).raise_for_status()
                lat[kind].append(time.perf_counter() - t1)
            time.sleep(0.05)  # a user does not edit back to back
        elapsed = time.perf_counter() - t_start
        frames = fr["frames"] - f0
        sim = client.get("/api/state").json()["sim"]
        stop.set()
        client.post("/api/sim", json={"action": "stop"})
        th.join(timeout=5)
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    counts = json.loads(dof_file.read_text()) if dof_file.exists() else []
    allv = np.concatenate([np.asarray(v) for v in lat.values()])
    return {"design": name, "vertices": len(st["vertices"]), "edits": int(allv.size),
            "edit_p50_ms": round(1e3 * float(np.percentile(allv, 50)), 1),
            "edit_p95_ms": round(1e3 * float(np.percentile(allv, 95)), 1),
            "per_edit_p95_ms": {k: round(1e3 * float(np.percentile(v, 95)), 1)
                                for k, v in lat.items()},
            "frames_per_s": round(frames / elapsed, 1), "sim_rtf": sim.get("rtf"),
            "run_start_s": round(start_s, 2),
            "dof_counts_done": len(counts),
            "dof_count_s_median": round(float(np.median(counts)), 3) if counts else None,
            "seconds": round(elapsed, 2), "loadavg": [round(x, 2) for x in os.getloadavg()],
            "dof": "in process" if in_process_dof else "worker process"}


def designs():
    from origami.gui.session import GuiSession
    from origami.pattern.library import miura_ori
    from origami.sim.scene import builtin_scene_path, load_scene

    root = tempfile.mkdtemp()
    fig1 = GuiSession(root)
    fig1.design.load_scene(load_scene(builtin_scene_path("main_scene")))
    miura = GuiSession(root)
    miura.design.load_pattern(miura_ori(m=20, n=20, a=0.01, b=0.01), name="miura441")
    miura.design.apply({"op": "fold_to_targets", "angle": 30, "stiffness": 1e-4})
    return {"fig1": fig1, "miura441": miura}



def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer edits")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "out" / "bench_gui.json"))
    ap.add_argument("--in-process-dof", action="store_true",
                    help="count DOF in the server's process (the old way), for comparison")
    ap.add_argument("--serve", help=argparse.SUPPRESS)
    ap.add_argument("--port", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.serve:
        serve_forever(args.serve, args.port, args.in_process_dof)
        return 0
    edits = 8 if args.quick else 30
    results = []
    for name in ("fig1", "miura441"):
        res = measure(name, edits, 3.0 if args.quick else 5.0, args.in_process_dof)
        print(json.dumps(res))
        results.append(res)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"results": results, "goal": {"edit_p95_ms": 100,
                                                            "frames_per_s": 20}}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
