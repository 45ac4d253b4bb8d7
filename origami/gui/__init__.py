"""The browser design tool (``origami gui``): draw, define faces, add joints, simulate.

The design logic lives in :mod:`origami.gui.state` (importable without the web stack); the
server (:func:`create_app`) needs the ``gui`` extra.
"""

from origami.gui.server import create_app
from origami.gui.session import GuiSession
from origami.gui.state import Design, DesignError

__all__ = ["Design", "DesignError", "GuiSession", "create_app"]
