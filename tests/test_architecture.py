"""The package's import architecture, read from the source by ``tools/import_graph.py``.

Rules (every import counts: module level, inside functions, type-only, by name):

* the stage graph is one-way: core <- pattern <- kinematics <- sim <- validate <- studies;
  barhinge imports only core/pattern/kinematics; gui may import every stage and nothing
  imports gui; ``api`` (``origami/__init__.py``, ``__main__.py``, ``cli.py``) sits on top;
* ``origami.kinematics`` and ``origami.barhinge`` never import mujoco, directly or through
  another module, not even inside a function;
* no import cycles between modules;
* private names (``_x``) are imported across modules only when listed in
  :data:`ALLOWED_PRIVATE`, with the reason.

:data:`KNOWN_VIOLATIONS` lists what the branches being merged still break, each with its fix.
Delete an entry when its fix lands (the test fails on an entry that no longer occurs, so the
list only shrinks); a violation not listed fails the test.
"""

from __future__ import annotations

import doctest
import importlib.util
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_tool():
    spec = importlib.util.spec_from_file_location("import_graph", ROOT / "tools/import_graph.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("import_graph", mod)  # dataclasses look the module up by name
    spec.loader.exec_module(mod)
    return mod


ig = _load_tool()

#: Cross-module imports of private names that stay, and why.  Keep it short: a name another
#: module needs is part of its module's interface; give it a public name (``__all__`` keeps
#: the package's API small) instead of adding it here.
ALLOWED_PRIVATE: dict[str, str] = {}

#: Violations still to fix, key -> "owner: fix" (none since the integration of 17 Dec).
KNOWN_VIOLATIONS: dict[str, str] = {}


@pytest.fixture(scope="module")
def graph():
    return ig.read_package(ROOT / "origami")


def _fmt(vs) -> str:
    return "\n".join(f"{v.rule}: {v.key}: {v.message} [{', '.join(v.where)}]" for v in vs)


def test_rules_hold_apart_from_the_listed_exceptions(graph):
    excused = ALLOWED_PRIVATE.keys() | KNOWN_VIOLATIONS.keys()
    new = [v for v in ig.check(graph) if v.key not in excused]
    assert not new, "architecture rule broken (fix it; see tests/test_architecture.py):\n" + \
        _fmt(new)


def test_listed_exceptions_still_occur(graph):
    keys = {v.key for v in ig.check(graph)}
    stale = sorted((ALLOWED_PRIVATE.keys() | KNOWN_VIOLATIONS.keys()) - keys)
    assert not stale, "fixed: delete these entries from tests/test_architecture.py:\n" + \
        "\n".join(stale)


def test_no_mujoco_and_no_back_edges_are_ever_excused(graph):
    bad = [v for v in ig.check(graph) if v.rule in ("mujoco", "stage")]
    assert not bad, _fmt(bad)


def test_graph_reads_the_whole_package(graph):
    files = {p.relative_to(ROOT).as_posix() for p in (ROOT / "origami").rglob("*.py")}
    assert set(graph.modules.values()) == files
    # the edge the old ARCHITECTURE.md missed: sim -> kinematics, only inside a function
    rows = ig.function_imports(graph)
    assert any(r["stage_edge"] == "sim -> kinematics" for r in rows)
    assert "| sim |" in ig.markdown(graph)
    tree = ig.layout(graph)
    assert len(tree.splitlines()) == len(files) + len({Path(f).parent for f in files})


def test_architecture_md_shows_the_current_graph(graph):
    """Once ARCHITECTURE.md embeds the generated section, it must match the code (up to line
    numbers, which move with every edit)."""
    doc = ROOT / "ARCHITECTURE.md"
    old = ig.embedded(doc.read_text(encoding="utf-8")) if doc.exists() else None
    if old is None:
        pytest.skip("ARCHITECTURE.md has no generated import-graph section yet")

    def stable(md):
        return [line for line in md.splitlines() if ".py:" not in line]

    assert stable(old) == stable(ig.markdown(graph)), \
        "imports changed: run  python tools/import_graph.py --update ARCHITECTURE.md"


def test_update_rewrites_only_the_section(tiny, tmp_path):
    doc = tmp_path / "A.md"
    doc.write_text(f"# Title\n\n{ig.BEGIN}\nold\n{ig.END}\n\ntail\n")
    assert ig.update(doc, tiny) and not ig.update(doc, tiny)
    text = doc.read_text()
    assert text.startswith("# Title\n") and text.endswith(f"{ig.END}\n\ntail\n")
    assert ig.embedded(text) == ig.markdown(tiny)


def test_tool_doctests():
    assert doctest.testmod(ig).failed == 0


# --- the checker itself, on a package small enough to know every answer --------------------

_TINY = {
    "__init__.py": "from pkg.pattern import a\n",
    "errors.py": "class Error(Exception):\n    pass\n",
    "cli.py": textwrap.dedent("""\
        import importlib
        COMMANDS = ("pkg.pattern.cli",)
        def main():
            for name in COMMANDS:
                importlib.import_module(name)
        """),
    "pattern/__init__.py": "from . import a\n",
    "pattern/cli.py": "from pkg.errors import Error\n",
    "pattern/a.py": textwrap.dedent("""\
        import json
        from pkg.errors import Error

        def _helper():
            return Error

        def lazy():
            import json as js
            import matplotlib
            from pkg.kinematics import b   # back edge pattern -> kinematics, and a cycle
            return js, matplotlib, b
        """),
    "kinematics/__init__.py": "",
    "kinematics/b.py": textwrap.dedent("""\
        from ..pattern.a import _helper    # relative, private, closes the cycle a <-> b
        """),
    "kinematics/c.py": textwrap.dedent("""\
        from pkg.kinematics import b

        def show():
            import mujoco.viewer             # forbidden even inside a function
            return mujoco.viewer
        """),
    "kinematics/d.py": "from pkg.sim import e   # kinematics -> sim, which imports mujoco\n",
    "sim/__init__.py": "",
    "sim/e.py": textwrap.dedent("""\
        from typing import TYPE_CHECKING

        import mujoco

        from pkg.sim import _private_mod
        if TYPE_CHECKING:
            from pkg.gui.g import Thing       # type-only, still a forbidden stage edge
        """),
    "sim/_private_mod.py": "",
    "barhinge/__init__.py": "from pkg.barhinge import h\nimport pkg.sim.e\n",
    "barhinge/h.py": "X = 1  # imports nothing, but its package's __init__ loads mujoco\n",
    "gui/__init__.py": "",
    "gui/g.py": textwrap.dedent("""\
        from pkg.sim import _private_mod     # private module from outside its package
        Thing = 1
        if __name__ == "__main__":
            import pkg.cli                    # script entry: outside the rules
        """),
}


@pytest.fixture
def tiny(tmp_path):
    for rel, text in _TINY.items():
        p = tmp_path / "pkg" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return ig.read_package(tmp_path / "pkg")


def test_checker_finds_each_kind_of_violation(tiny):
    keys = {(v.rule, v.key) for v in ig.check(tiny)}
    assert keys == {
        ("stage", "pkg.pattern.a -> pkg.kinematics.b"),
        ("stage", "pkg.kinematics.d -> pkg.sim.e"),
        ("stage", "pkg.sim.e -> pkg.gui.g"),
        ("cycle", "pkg.kinematics.b <-> pkg.pattern.a"),
        ("private", "pkg.kinematics.b -> pkg.pattern.a._helper"),
        ("private", "pkg.gui.g -> pkg.sim._private_mod"),
        ("mujoco", "pkg.kinematics.c -> mujoco"),
        ("mujoco", "pkg.kinematics.d -> mujoco"),
        ("stage", "pkg.barhinge -> pkg.sim.e"),
        ("mujoco", "pkg.barhinge -> mujoco"),
        ("mujoco", "pkg.barhinge.h -> mujoco"),  # through the parent package
    }
    (cyc,) = [v for v in ig.check(tiny) if v.rule == "cycle"]
    assert "pkg/pattern/a.py:10" in cyc.message  # the function-level import closing it


def test_levels_relative_imports_and_names(tiny):
    by = {(i.source, i.target, i.level) for i in tiny.imports if i.internal}
    assert ("pkg.pattern", "pkg.pattern.a", "module") in by  # from . import a
    assert ("pkg.kinematics.b", "pkg.pattern.a", "module") in by  # from ..pattern.a import
    assert ("pkg.pattern.a", "pkg.kinematics.b", "function") in by
    assert ("pkg.sim.e", "pkg.gui.g", "type") in by
    assert ("pkg.gui.g", "pkg.cli", "script") in by
    assert ("pkg.cli", "pkg.pattern.cli", "dynamic") in by  # resolved from COMMANDS
    assert ig.stage_of("pkg.cli", "pkg") == "api" and ig.stage_of("pkg.errors", "pkg") == "core"


def test_function_imports_are_labelled(tiny):
    rows = {(r["import"].line, r["import"].target): r for r in ig.function_imports(tiny)
            if r["import"].path == "pkg/pattern/a.py"}
    assert not rows[8, "json"]["justified"]  # stdlib already loaded: no reason to be lazy
    assert rows[9, "matplotlib"]["justified"] and rows[9, "matplotlib"]["reason"] == "matplotlib"
    hid = rows[10, "pkg.kinematics.b"]
    assert hid["stage_edge"] == "pattern -> kinematics" and hid["hidden"]
    md = ig.markdown(tiny, functions=True)
    assert "x **1f**" in md  # forbidden and hidden
    assert "pkg/pattern/a.py:10" in md


def test_cli_exit_status(tiny, tmp_path, capsys):
    assert ig.main(["--check", str(tmp_path / "pkg")]) == 1
    clean = tmp_path / "clean" / "pkg"
    (clean / "pattern").mkdir(parents=True)
    (clean / "__init__.py").write_text("")
    (clean / "errors.py").write_text("")
    (clean / "pattern" / "__init__.py").write_text("from pkg.errors import *  # noqa\n")
    assert ig.main(["--check", str(clean)]) == 0
    assert ig.main([str(clean)]) == 0
    assert "| pattern | 1m |" in capsys.readouterr().out
