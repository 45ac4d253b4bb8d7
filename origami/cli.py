"""The ``origami`` command line (``python -m origami``).

Each stage of the package contributes its own sub-commands through a ``register(sub)``
function in its ``cli`` module; this file only wires them together and turns the
package's errors into a one-line message and exit status 2 (no traceback).

Only the module of the sub-command being run is imported (:data:`COMMANDS` says which
module registers which command): ``origami simulate`` does not import the GUI server,
the studies or the validation cases.  ``origami --help`` (or an unknown command) imports
them all, to list every command with its own help text.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from origami.errors import OrigamiError

__all__ = ["main"]

#: Modules that add sub-commands, in the order they appear in ``--help``.
COMMAND_MODULES = (
    "origami.pattern.cli",  # info, convert
    "origami.kinematics.cli",  # dof, branches
    "origami.sim.cli",  # simulate, mjcf
    "origami.validate.cli",  # validate
    "origami.studies.cli",  # study
    "origami.gui.cli",  # gui
)


#: Sub-command -> the module whose ``register`` adds it.
COMMANDS = {
    "info": "origami.pattern.cli",
    "convert": "origami.pattern.cli",
    "dof": "origami.kinematics.cli",
    "branches": "origami.kinematics.cli",
    "simulate": "origami.sim.cli",
    "mjcf": "origami.sim.cli",
    "validate": "origami.validate.cli",
    "study": "origami.studies.cli",
    "optimize": "origami.studies.cli",
    "gui": "origami.gui.cli",
}


def _command_of(argv: list[str]) -> str | None:
    """The sub-command named in ``argv`` (the first word that is not an option)."""
    for a in argv:
        if not a.startswith("-"):
            return a
    return None


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser: with ``argv`` naming a known command only that command's module
    is imported; otherwise every available sub-command is added.

    >>> p = build_parser(["info", "miura_ori"])   # only origami.pattern.cli is imported
    >>> p.parse_args(["info", "miura_ori"]).command
    'info'
    >>> sorted(a for act in p._actions if isinstance(act, argparse._SubParsersAction)
    ...        for a in act.choices)
    ['convert', 'info']
    """
    parser = argparse.ArgumentParser(
        prog="origami",
        description="Origami mechanisms: crease patterns, ideal-origami theory, MuJoCo dynamics.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    command = _command_of(argv) if argv is not None else None
    modules = (COMMANDS[command],) if command in COMMANDS else COMMAND_MODULES
    for name in modules:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # that stage has no commands (yet)
                continue
            raise
        module.register(sub)
    return parser


#: Commands whose NumPy work is small-array only: OpenBLAS is started with one thread
#: (unless the user set ``OPENBLAS_NUM_THREADS``).  Its idle threads spin on the other
#: core after every small BLAS call: ``origami simulate`` of the Fig. 1 scene stepped in
#: 0.46-0.50 s with one thread against 0.60-0.87 s with the default (2 cores, quiet), and
#: its image worker thread competes with them too.
SINGLE_BLAS_THREAD = frozenset({"simulate"})


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status (0 ok, 2 bad input or failed run)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if _command_of(argv) in SINGLE_BLAS_THREAD and "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # read when numpy is imported
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except OrigamiError as exc:
        print(f"origami {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # missing files, permissions
        print(f"origami {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
