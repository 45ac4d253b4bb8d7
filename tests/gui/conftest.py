"""Shared helpers of the GUI tests: a server session in a temporary folder."""

from __future__ import annotations

import pytest
from gui_helpers import BASE


@pytest.fixture
def dof_workers():
    """DOF worker processes of the session (None: the server's default).  A test module
    that counts no DOF overrides this fixture with 0: starting and stopping a worker process
    per test costs seconds on shared cores."""
    return None


@pytest.fixture
def session(tmp_path, dof_workers):
    pytest.importorskip("starlette", reason="the gui extra (starlette, uvicorn) is not installed")
    from origami.gui.server import GuiSession

    s = GuiSession(tmp_path)
    if dof_workers is not None:
        s.dof_workers = dof_workers
    return s


@pytest.fixture
def client(session):
    import warnings

    pytest.importorskip("httpx", reason="starlette's test client needs httpx (gui-test extra)")
    from origami.gui.server import create_app

    with warnings.catch_warnings():
        # starlette 1.x asks for httpx2 instead of httpx; both work for these tests
        warnings.simplefilter("ignore")
        from starlette.testclient import TestClient

    with TestClient(create_app(session), base_url=BASE) as c:
        yield c
