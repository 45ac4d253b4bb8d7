"""A folded maze (issue 12): certified on the sparse path, equal to the dense SVD.

Issue 12 reports a 1783-vertex folded maze from another project's test files that
``origami dof`` refused, where a dense SVD gives 966 with a clear gap.  No maze FOLD file is
among the shared patterns yet: these tests skip until one is added (any ``*maze*.fold``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from origami.kinematics.counting import dof_report, sheet_bars
from origami.kinematics.rank import dense_rank
from origami.kinematics.rigidity import rigidity_matrix

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "patterns"
MAZES = sorted(SHARED.glob("*[mM]aze*.fold")) if SHARED.is_dir() else []


@pytest.mark.slow
@pytest.mark.skipif(not MAZES, reason="no *maze*.fold among the shared patterns")
@pytest.mark.parametrize("path", MAZES, ids=lambda p: p.name)
def test_folded_maze_is_certified_sparse_and_equals_dense(path):
    from origami.pattern.cli import load_pattern

    cp = load_pattern(str(path))
    rep = dof_report(cp, method="sparse")  # raises when no certificate
    assert not rep["ambiguous"]
    x, _t, bars, _polys = sheet_bars(cp)
    ref = dense_rank(rigidity_matrix(x, bars, normalize=True), max_size=20_000)
    assert not ref.ambiguous
    assert rep["isometries"] == 3 * len(x) - ref.rank
    assert np.isfinite(rep["margin"])
