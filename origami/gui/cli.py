"""``origami gui [PATTERN_OR_SCENE] [-p NAME=VALUE ...] [--port N] [--no-browser]``: the GUI.

Starts a local web server (uvicorn) bound to 127.0.0.1 and opens the page in the default
browser.  Files can be opened and saved only inside the folder the command was started in.
"""

from __future__ import annotations

import argparse
import errno
import socket
import sys
from pathlib import Path

from origami.errors import OrigamiError

__all__ = ["GuiError", "load_initial", "parse_param", "register", "run_server"]

HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class GuiError(OrigamiError):
    """The GUI cannot start (missing extra, port in use, bad start file); names the element.

    Examples
    --------
    >>> str(GuiError("in use", element="port 8765"))
    'port 8765: in use'
    """

    def __init__(self, message: str, *, element: str | None = None, key: str | None = None):
        self.element = element
        self.key = key
        super().__init__(f"{element}: {message}" if element else message)


def parse_param(item: str) -> tuple[str, object]:
    """``NAME=VALUE`` of a library pattern parameter (VALUE is JSON, else a string).

    Examples
    --------
    >>> parse_param("m=8"), parse_param("name=abc")
    (('m', 8), ('name', 'abc'))
    """
    import json

    key, sep, raw = item.partition("=")
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"a parameter looks like name=value, got {item!r}")
    try:
        value = json.loads(raw)
    except ValueError:
        value = raw
    return key, value


def load_initial(target: str | None, params: dict | None = None):
    """The design to start with: a pattern or scene file, a built-in scene or a library pattern.

    ``params`` are keyword parameters of a library pattern (``-p m=8``).

    Examples
    --------
    >>> len(load_initial("main_scene").to_json()["faces"])
    4
    >>> load_initial("single_crease").can_undo
    False
    >>> len(load_initial("miura_ori", {"m": 3, "n": 2}).to_json()["faces"])
    6
    >>> load_initial("Sequence")
    Traceback (most recent call last):
    ...
    origami.gui.cli.GuiError: Sequence: no such file, built-in scene (main_scene) or library \
pattern (degree4_vertex, kresling, miura_ori, random_triangulated_disk, single_crease, \
square_twist, triangulated_grid, waterbomb_vertex, yoshimura)
    """
    from origami.gui.state import Design

    design = Design()
    if params and (not target or Path(target).is_file()):
        raise GuiError(f"-p {', '.join(params)}: parameters are for a library pattern name")
    if not target:
        return design
    path = Path(target)
    if path.is_file():
        from origami.gui.files import file_kind, looks_like_scene
        from origami.gui.session import GuiSession

        tmp = GuiSession(path.resolve().parent, design)
        kind = file_kind(path.name)

        if kind == "scene" or (kind == "pattern" and path.suffix.lower() == ".json"
                               and looks_like_scene(path)):
            tmp.open_scene(path.resolve())
        elif kind == "pattern":
            from origami.pattern import io as pio

            design.load_pattern(pio.load(path), name=path.stem)
        else:
            raise GuiError(f"{target}: open a .fold, .svg, .json or .toml file")
        design.clear_history()
        return design
    from origami.sim.scene import builtin_scenes

    if target in builtin_scenes():
        from origami.sim.scene import builtin_scene_path, load_scene

        if params:
            raise GuiError(f"-p: {target} is a built-in scene; parameters are for a library "
                           "pattern")
        design.load_scene(load_scene(builtin_scene_path(target)), name=target)
        design.clear_history()
        return design
    from origami.pattern import library

    if target not in library.LIBRARY:  # only the pattern generators, by their registry
        raise GuiError(f"{target}: no such file, built-in scene ({', '.join(builtin_scenes())}) "
                       f"or library pattern ({', '.join(sorted(library.LIBRARY))})")
    if params and builtin_scenes() and target in builtin_scenes():
        raise GuiError(f"-p: {target} is a scene; parameters are for a library pattern")
    try:
        cp = library.get(target, **(params or {}))
    except (TypeError, ValueError, OverflowError) as exc:
        if isinstance(exc, OrigamiError):
            raise
        raise GuiError(f"{target} -p {params}: {exc}") from None
    design.load_pattern(cp, name=target)
    design.clear_history()
    return design


def _free_port(port: int, tries: int) -> int:
    for p in range(port, port + tries):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            # as the server itself binds (uvicorn/asyncio): a port whose last connections
            # are in TIME_WAIT after a restart is free
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind((HOST, p))
            except OSError as exc:
                if exc.errno == errno.EADDRINUSE:
                    continue
                raise
            return p
    raise GuiError(f"ports {port}..{port + tries - 1} on {HOST} are in use; choose one with "
                   "--port")


def run_server(session, port: int, *, open_browser: bool = True) -> None:
    """Serve the session's app on 127.0.0.1:port until interrupted."""
    try:
        import uvicorn
    except ImportError:
        raise GuiError("the GUI needs the gui extra: pip install 'origami[gui]'") from None
    from origami.gui.server import create_app

    app = create_app(session)
    url = f"http://{HOST}:{port}/"
    print(f"origami gui: serving {session.root} at {url} (Ctrl+C to stop)", file=sys.stderr)
    if open_browser:
        import threading
        import webbrowser

        threading.Timer(0.8, lambda: webbrowser.open(url)).start()
    uvicorn.run(app, host=HOST, port=port, log_level="warning")


def _cmd_gui(args: argparse.Namespace) -> int:
    try:
        from origami.gui.server import GuiSession
    except ImportError as exc:
        raise GuiError(f"the GUI needs the gui extra (pip install 'origami[gui]'): {exc}") from None
    root = Path.cwd()
    design = load_initial(args.target, dict(args.param or []))
    if args.port is not None and not 1 <= args.port <= 65535:
        raise GuiError(f"--port must be in 1..65535, got {args.port}")
    port = _free_port(DEFAULT_PORT, 20) if args.port is None else _free_port(args.port, 1)
    run_server(GuiSession(root, design), port, open_browser=not args.no_browser)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``gui`` sub-command."""
    p = sub.add_parser("gui", help="the browser design tool (draw, define faces, simulate)",
                       description=__doc__.split("\n\n")[1])
    p.add_argument("target", nargs="?", metavar="PATTERN_OR_SCENE",
                   help="pattern (.fold/.svg), scene (.scene.json/.toml), built-in scene "
                   "(main_scene: the seed paper's Fig. 1) or library pattern name")
    p.add_argument("-p", "--param", action="append", type=parse_param, metavar="NAME=VALUE",
                   help="parameter of a library pattern (repeatable; VALUE is JSON, e.g. -p m=8)")
    p.add_argument("--port", type=int, help=f"port on {HOST} (default {DEFAULT_PORT} or the "
                   "next free one)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(func=_cmd_gui)
