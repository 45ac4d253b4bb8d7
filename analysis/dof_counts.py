"""DOF table of the pattern library and the real patterns in ``../shared/patterns``.

For every pattern: V, E, F, V_b, V_i, flat or not, the computed number of infinitesimal
isometries (``ker R`` of the triangulated sheet, :func:`origami.kinematics.counting.dof_report`),
the counting theory's prediction, the count with the original faces kept planar, and -- for
patterns small enough (``--max-sim-vertices``, default 120) -- the soft modes of the compiled
MuJoCo sheet (:func:`origami.sim.modes.soft_modes`, free folds, no gravity, nothing
pinned, the pattern scaled to 10 cm and the default card material): ``sim_bar_modes``
(edge constraints alone, to compare with ``isometries``) and ``sim_soft_modes`` (with the
faces' bending, to compare with ``planar_faces_isometries``).

Library patterns are taken with their default parameters plus folded variants (so that both
the flat count ``V_b + V_i + 3`` and the generic ``V_b + 3`` appear).  Files of
``../shared/patterns`` (located from the repository root) are skipped when the directory is
absent; a file that cannot be loaded or counted gets a row with the error.

``python analysis/dof_counts.py [-o DIR] [--no-sim] [--max-sim-vertices N]`` writes
``dof_counts.{csv,md,json}`` (default ``analysis/out``).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from analysis.common import OUT_DIR, shared_patterns_dir, write_table  # noqa: E402
from origami.errors import OrigamiError  # noqa: E402
from origami.kinematics.counting import dof_report  # noqa: E402
from origami.pattern import library  # noqa: E402

__all__ = ["COLUMNS", "LIBRARY_CASES", "SIM_SIZE", "dof_row", "library_patterns", "main", "run",
           "shared_patterns", "sim_modes"]

#: Columns of the table.
COLUMNS = ("source", "pattern", "V", "E", "F", "V_b", "V_i", "holes", "components", "flat",
           "isometries", "predicted", "match", "planar_faces_isometries",
           "sim_bar_modes", "sim_soft_modes", "sim_gap",
           "time_s", "notes")

#: ``(label, library name, params)`` of the library rows: every generator with defaults,
#: plus folded states.
LIBRARY_CASES = (
    ("single_crease", "single_crease", {}),
    ("single_crease folded 60", "single_crease", {"fold_angle": 60.0}),
    ("degree4_vertex", "degree4_vertex", {}),
    ("degree4_vertex 60/100/120/80", "degree4_vertex",
     {"sector_angles": [60.0, 100.0, 120.0, 80.0]}),
    ("waterbomb_vertex", "waterbomb_vertex", {}),
    ("miura_ori 3x3", "miura_ori", {}),
    ("miura_ori 3x3 folded 30", "miura_ori", {"fold_angle": 30.0}),
    ("miura_ori 6x6", "miura_ori", {"m": 6, "n": 6}),
    ("yoshimura", "yoshimura", {}),
    ("kresling", "kresling", {}),
    ("square_twist", "square_twist", {}),
    ("triangulated_grid", "triangulated_grid", {}),
    ("random_triangulated_disk", "random_triangulated_disk", {}),
)


def library_patterns():
    """``(label, pattern or exception, scene pattern source)`` for :data:`LIBRARY_CASES`."""
    out = []
    for label, name, params in LIBRARY_CASES:
        if name not in library.LIBRARY:
            continue
        try:
            out.append((label, library.get(name, **params), {"library": name,
                                                              "params": dict(params)}))
        except OrigamiError as exc:
            out.append((label, exc, None))
    return out


def shared_patterns(directory: Path | None = None):
    """``(file name, pattern or exception, scene pattern source)`` for ``../shared/patterns``."""
    d = shared_patterns_dir() if directory is None else Path(directory)
    if d is None or not d.is_dir():
        return []
    from origami.pattern.io import load

    out = []
    for p in sorted(d.iterdir()):
        if p.suffix.lower() not in (".svg", ".fold"):
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out.append((p.name, load(str(p)), {"file": str(p)}))
        except (OrigamiError, ValueError, OSError) as exc:
            out.append((p.name, exc, None))
    return out


#: Size (m) every pattern is scaled to for the simulated soft modes: the faces' bending
#: stiffness relative to the edges' scales as (t / L)^2, so a pattern drawn in pixels
#: (hundreds of "metres") would have faces as floppy as its folds.
SIM_SIZE = 0.1


def sim_modes(source: dict, size: float | None = None) -> dict:
    """Soft modes of the compiled sheet of a pattern source (free folds, no gravity).

    ``size`` is the pattern's extent in its own units; it is scaled to :data:`SIM_SIZE`.
    """
    from origami.sim.build import build_model
    from origami.sim.modes import soft_modes
    from origami.sim.scene import load_scene

    src = dict(source)
    if size:
        src["scale"] = SIM_SIZE / float(size)
    scene = load_scene({"version": 1, "pattern": src, "gravity": [0, 0, 0],
                        "sim": {"record": ["positions"]}})
    res = soft_modes(build_model(scene))
    return {"sim_bar_modes": int(res.constraint_count), "sim_soft_modes": int(res.count),
            "sim_gap": float(min(res.gap, res.constraint_gap)),
            "sim_ambiguous": bool(res.ambiguous)}


def dof_row(source: str, label: str, cp, scene_source: dict | None, *, sim: bool = True,
            max_sim_vertices: int = 120) -> dict:
    """One table row (see :data:`COLUMNS`); errors end up in ``notes``."""
    row: dict = {"source": source, "pattern": label}
    if isinstance(cp, BaseException):
        row["notes"] = f"load failed: {cp}"
        return row
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = dof_report(cp)
    except (OrigamiError, ValueError) as exc:
        row.update(V=cp.num_vertices, E=cp.num_edges, notes=f"dof_report failed: {exc}")
        return row
    notes = list(r.get("notes", [])) + [f"warning: {w.message}" for w in caught]
    row.update({
        "V": r["vertices"], "E": r["edges"], "F": r["faces"], "V_b": r["boundary_vertices"],
        "V_i": r["interior_vertices"], "holes": r["holes"], "components": r["components"],
        "flat": r["flat"], "isometries": r["isometries"], "predicted": r["predicted"],
        "match": r["isometries"] == r["predicted"],
        "planar_faces_isometries": r["planar_faces_isometries"],
    })
    if sim and scene_source is not None:
        if r["vertices"] <= max_sim_vertices:
            try:
                ext = float(np.ptp(np.asarray(cp.vertices_coords, dtype=float), axis=0).max())
                try:
                    row.update(sim_modes(scene_source, ext))
                except OrigamiError as exc:  # e.g. a scaled folded state the loader refuses
                    row.update(sim_modes(scene_source))
                    notes.append(f"simulated unscaled ({exc})")
                if row["sim_bar_modes"] != r["isometries"]:
                    notes.append(f"simulated bar modes {row['sim_bar_modes']} != isometries "
                                 f"{r['isometries']}")
            except (OrigamiError, ValueError, ImportError) as exc:
                notes.append(f"simulation modes failed: {exc}")
        else:
            notes.append(f"no simulated modes (V > {max_sim_vertices})")
    row["time_s"] = round(time.perf_counter() - t0, 3)
    row["notes"] = "; ".join(notes)
    return row


def run(*, sim: bool = True, max_sim_vertices: int = 120, shared: bool = True,
        library_only_small: bool = False, progress: bool = False,
        shared_dir: str | None = None) -> list[dict]:
    """All rows: library cases, then the shared pattern files."""
    items = [("library", lab, cp, src) for lab, cp, src in library_patterns()]
    if library_only_small:
        items = [it for it in items if isinstance(it[2], BaseException)
                 or it[2].num_vertices <= 40]
    if shared:
        items += [("shared", lab, cp, src) for lab, cp, src in shared_patterns(shared_dir)]
    rows = []
    for kind, lab, cp, src in items:
        rows.append(dof_row(kind, lab, cp, src, sim=sim, max_sim_vertices=max_sim_vertices))
        if progress:
            r = rows[-1]
            print(f"{kind:8s} {lab:32s} iso {r.get('isometries')} pred {r.get('predicted')} "
                  f"sim {r.get('sim_bar_modes')}/{r.get('sim_soft_modes')} "
                  f"{r.get('time_s', '')} s", file=sys.stderr, flush=True)
    return rows


def main(argv=None) -> int:
    """Command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=str(OUT_DIR), help="output directory")
    ap.add_argument("--no-sim", action="store_true", help="skip the simulated soft modes")
    ap.add_argument("--no-shared", action="store_true", help="library patterns only")
    ap.add_argument("--max-sim-vertices", type=int, default=120)
    ap.add_argument("--shared-dir", default=None,
                    help="the shared patterns directory (default ../shared/patterns)")
    args = ap.parse_args(argv)
    rows = run(sim=not args.no_sim, max_sim_vertices=args.max_sim_vertices,
               shared=not args.no_shared, progress=True, shared_dir=args.shared_dir)
    paths = write_table(args.out, "dof_counts", rows, COLUMNS,
                        title="Infinitesimal isometries: computed, predicted, simulated")
    print(f"wrote {paths['csv']}, {paths['md']}, {paths['json']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
