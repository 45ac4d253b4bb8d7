"""The import graph of the ``origami`` package, read from the source with :mod:`ast`.

Every ``import`` statement of every module under ``origami/`` is read, at module level and
inside function bodies (``from . import x`` and other relative imports resolved), and classified
by where it runs:

``module``
    executed when the module is imported (module body, class bodies, ``try``/``if`` blocks);
``function``
    inside a ``def``/``lambda``: executed when the function is called (a *lazy* import);
``type``
    inside ``if TYPE_CHECKING:``: never executed, for annotations only;
``script``
    inside ``if __name__ == "__main__":``: only when the file is run as a script (not subject
    to the stage order or the cycle rule: the file then runs as module ``__main__``, and a
    script entry is not a dependency of the module);
``dynamic``
    ``importlib.import_module(name)`` where ``name`` is resolved from the module's own
    tuples of string constants (``origami/cli.py``'s ``COMMAND_MODULES``, the validation
    ``FAMILIES``); by-name imports it cannot resolve are listed, not drawn.

From that it derives the module graph and the stage graph (``core`` = the root modules
errors, atomic, tolerances, documents, lazy; then the sub-packages ``pattern``, ``kinematics``,
``sim``, ``barhinge``, ``validate``, ``studies``, ``gui``; ``api`` = the entry points on top:
``origami/__init__.py``, ``__main__.py`` and ``cli.py``, which loads every stage's ``cli`` by
name), the
cycles between modules (strongly connected components, networkx), the cross-module imports of
private names, and the function-level imports, each labelled as a justified lazy import (a heavy
or optional dependency, directly or through the imported module) or not, and whether it is the
only import making its stage edge (a *hidden* edge).

Usage::

    python tools/import_graph.py              # Markdown section for ARCHITECTURE.md
    python tools/import_graph.py --functions  # ... plus every function-level import
    python tools/import_graph.py --check      # list rule violations; exit status 1 if any
    python tools/import_graph.py --tree       # the package layout, one line per module
    python tools/import_graph.py --update ARCHITECTURE.md   # rewrite its generated section

``--check`` applies the rules with no exceptions; ``tests/test_architecture.py`` applies the
same rules with its commented allow-list and list of known violations.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import Counter, defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx

__all__ = [
    "ALLOWED",
    "HEAVY",
    "Graph",
    "Import",
    "STAGES",
    "Violation",
    "check",
    "function_imports",
    "main",
    "markdown",
    "read_package",
    "stage_of",
]

ROOT = Path(__file__).resolve().parents[1]

#: Stages in dependency order (each may import only the ones listed in :data:`ALLOWED`).
STAGES = ("core", "pattern", "kinematics", "sim", "barhinge", "validate", "studies", "gui", "api")
#: Root modules that form the ``core`` stage (everything else at the root is ``api``).
#: ``cli`` is not core: it imports every stage's ``cli`` module (by name), so it is an entry
#: point on top of the stages, like ``__main__``.
CORE_MODULES = ("errors", "atomic", "tolerances", "documents", "lazy")

_BELOW_SIM = {"core", "pattern", "kinematics"}
#: Which stages each stage may import (itself always allowed).  One-way along
#: core <- pattern <- kinematics <- sim <- validate <- studies; barhinge is a sibling of sim
#: (core/pattern/kinematics only); gui may import every stage and nothing imports gui; ``api``
#: (the root package's public names, ``python -m origami``) sits on top of everything.
ALLOWED: dict[str, set[str]] = {
    "core": set(),
    "pattern": {"core"},
    "kinematics": {"core", "pattern"},
    "sim": set(_BELOW_SIM),
    "barhinge": set(_BELOW_SIM),
    "validate": _BELOW_SIM | {"sim", "barhinge"},
    "studies": _BELOW_SIM | {"sim", "barhinge", "validate"},
    "gui": _BELOW_SIM | {"sim", "barhinge", "validate", "studies"},
    "api": set(STAGES) - {"api"},
}

#: Third-party modules that are slow to import or an optional extra: a function-level import
#: of one (directly or through the imported origami module) is a justified lazy import.
HEAVY = frozenset({
    "mujoco", "matplotlib", "mpl_toolkits", "PIL", "meshio", "starlette", "uvicorn",
    "websockets", "httpx", "playwright", "dask", "distributed", "cma", "pyarrow", "sksparse",
    "pyrigi", "sympy", "scipy", "shapely", "svgelements", "nbclient", "nbformat",
})
#: Levels of imports that run (``type`` never runs).  ``dynamic``: ``importlib.import_module``
#: with a name the reader could resolve from the module's own string constants.
RUNTIME = ("module", "function", "script", "dynamic")
LEVELS = (*RUNTIME, "type")
#: Stages that must never import mujoco, at any level, directly or through other modules.
NO_MUJOCO = ("kinematics", "barhinge")


@dataclass(frozen=True)
class Import:
    """One imported module (one statement may give several).

    ``target`` is the dotted module the statement loads: a module of the package when
    ``internal``, otherwise the top-level name of the distribution (``scipy``).  ``names`` are
    the names taken from it (``from x import a, b``); empty for ``import x``.
    """

    source: str
    target: str
    names: tuple[str, ...]
    path: str
    line: int
    level: str  # module | function | type | script | dynamic
    function: str | None
    internal: bool

    @property
    def where(self) -> str:
        return f"{self.path}:{self.line}"

    @property
    def runtime(self) -> bool:
        """Executed at some point in a normal run (not a type-only import)."""
        return self.level != "type"


@dataclass
class Graph:
    """Every import of a package, with the module and stage graphs derived from it."""

    package: str
    modules: dict[str, str]  # dotted name -> path relative to the root
    imports: list[Import]
    #: (path, line, expression) of imports by name that could not be resolved
    dynamic: list[tuple[str, int, str]] = field(default_factory=list)
    #: module -> (line count, docstring)
    info: dict[str, tuple[int, str]] = field(default_factory=dict)

    def internal(self, levels: Iterable[str] = RUNTIME) -> list[Import]:
        levels = set(levels)
        return [i for i in self.imports if i.internal and i.level in levels
                and i.source != i.target]

    def module_graph(self, levels: Iterable[str] = RUNTIME) -> nx.DiGraph:
        """Module -> module edges; each edge's ``imports`` attribute lists its statements."""
        g = nx.DiGraph()
        g.add_nodes_from(self.modules)
        for imp in self.internal(levels):
            if not g.has_edge(imp.source, imp.target):
                g.add_edge(imp.source, imp.target, imports=[])
            g.edges[imp.source, imp.target]["imports"].append(imp)
        return g

    def runtime_graph(self, levels: Iterable[str] = RUNTIME) -> nx.DiGraph:
        """:meth:`module_graph` plus the implicit edge from every module to its parent
        package: ``import origami.sim.scene`` first runs ``origami/__init__.py`` and
        ``origami/sim/__init__.py``, and whatever they import."""
        g = self.module_graph(levels)
        for m in self.modules:
            parent = m.rpartition(".")[0]
            if parent in self.modules and not g.has_edge(m, parent):
                g.add_edge(m, parent, imports=[])
        return g

    def stage(self, module: str) -> str:
        return stage_of(module, self.package)

    def stage_edges(self) -> dict[tuple[str, str], Counter]:
        """(stage, stage) -> Counter of import levels, for imports between different stages."""
        out: dict[tuple[str, str], Counter] = defaultdict(Counter)
        for imp in self.internal(LEVELS):
            a, b = self.stage(imp.source), self.stage(imp.target)
            if a != b:
                out[a, b][imp.level] += 1
        return dict(out)

    def external_reach(self) -> dict[str, set[str]]:
        """Module -> third-party top-level names it loads when imported, transitively
        (module-level imports, parent packages, and imports by name, which over-approximates
        when the by-name import sits in a function not called at import time)."""
        direct: dict[str, set[str]] = defaultdict(set)
        for imp in self.imports:
            if not imp.internal and imp.level == "module":
                direct[imp.source].add(imp.target)
        g = self.runtime_graph(("module", "dynamic"))
        out = {}
        for m in self.modules:
            seen = {m} | nx.descendants(g, m)
            out[m] = set().union(*(direct[x] for x in seen))
        return out


def stage_of(module: str, package: str = "origami") -> str:
    """The stage of a dotted module name of ``package``.

    >>> stage_of("origami.sim.scene.load"), stage_of("origami.errors"), stage_of("origami.cli")
    ('sim', 'core', 'api')
    """
    parts = module.split(".")
    if parts[0] != package:
        raise ValueError(f"{module!r} is not in package {package!r}")
    if len(parts) == 1:
        return "api"
    if len(parts) == 2 and parts[1] in CORE_MODULES:
        return "core"
    if parts[1] in STAGES:
        return parts[1]
    return "api"


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _is_main_guard(test: ast.expr) -> bool:
    return (isinstance(test, ast.Compare) and isinstance(test.left, ast.Name)
            and test.left.id == "__name__" and len(test.comparators) == 1
            and isinstance(test.comparators[0], ast.Constant)
            and test.comparators[0].value == "__main__")


class _Reader(ast.NodeVisitor):
    """Collects the import statements of one module with their level and enclosing function."""

    def __init__(self, module: str, is_package: bool):
        self.module = module
        self.package = module if is_package else module.rpartition(".")[0]
        self.found: list[tuple[ast.AST, str, str | None]] = []
        self.dynamic: list[tuple[int, str, str | None]] = []  # line, expression, prefix
        self.strings: list[str] = []  # module-level tuples/lists of string constants
        self._level = "module"
        self._func: list[str] = []

    def _enter(self, node, name: str | None, level: str | None):
        old = self._level
        if level is not None and old == "module" or level == "type":
            self._level = level
        if name is not None:
            self._func.append(name)
        self.generic_visit(node)
        if name is not None:
            self._func.pop()
        self._level = old

    def visit_FunctionDef(self, node):
        self._enter(node, node.name, "function")

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_Lambda(self, node):
        self._enter(node, "<lambda>", "function")

    def visit_ClassDef(self, node):  # class bodies run at import time
        self._enter(node, node.name, None)

    def visit_If(self, node):
        if _is_type_checking(node.test) or _is_main_guard(node.test):
            level = "type" if _is_type_checking(node.test) else "script"
            old = self._level
            if old != "function" or level == "type":
                self._level = level
            for child in node.body:
                self.visit(child)
            self._level = old
            for child in node.orelse:
                self.visit(child)
        else:
            self.generic_visit(node)

    def _record(self, node):
        self.found.append((node, self._level, ".".join(self._func) or None))

    visit_Import = _record
    visit_ImportFrom = _record

    def visit_Call(self, node):
        f = node.func
        name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
        if name in ("import_module", "__import__") and node.args:
            arg, prefix = node.args[0], None
            if isinstance(arg, ast.Name):
                prefix = ""
            elif (isinstance(arg, ast.JoinedStr) and len(arg.values) == 2
                  and isinstance(arg.values[0], ast.Constant)):
                prefix = arg.values[0].value
            elif isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                self.strings.append(arg.value)
                prefix = ""
            self.dynamic.append((node.lineno, ast.unparse(arg), prefix))
        self.generic_visit(node)

    def visit_Assign(self, node):
        if self._level == "module" and not self._func and isinstance(node.value,
                                                                     (ast.Tuple, ast.List)):
            elts = node.value.elts
            if elts and all(isinstance(e, ast.Constant) and isinstance(e.value, str)
                            for e in elts):
                self.strings += [e.value for e in elts]
        self.generic_visit(node)

    def visit_AnnAssign(self, node):
        if node.value is not None:
            self.visit_Assign(node)
        else:
            self.generic_visit(node)

    def resolve(self, node: ast.ImportFrom) -> str:
        if not node.level:
            return node.module or ""
        base = self.package.split(".")
        if node.level > 1:
            base = base[: len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))


def _known(name: str, modules: Mapping[str, str]) -> str | None:
    """The longest prefix of ``name`` that is a module of the package."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in modules:
            return cand
    return None


def read_package(package_dir: Path | str = ROOT / "origami", root: Path | str | None = None
                 ) -> Graph:
    """Parse every ``.py`` file of a package directory into a :class:`Graph`.

    ``root`` is the directory that contains the package (default: its parent); paths in the
    result are relative to it.
    """
    package_dir = Path(package_dir).resolve()
    root = Path(root).resolve() if root is not None else package_dir.parent
    files = sorted(package_dir.rglob("*.py"))
    modules = {_module_name(p, root): p.relative_to(root).as_posix() for p in files}
    package = package_dir.name
    imports: list[Import] = []
    dynamic: list[tuple[str, int, str]] = []
    info: dict[str, tuple[int, str]] = {}
    for p in files:
        mod = _module_name(p, root)
        rel = modules[mod]
        reader = _Reader(mod, p.name == "__init__.py")
        text = p.read_text(encoding="utf-8")
        tree = ast.parse(text, filename=rel)
        info[mod] = (text.count("\n"), ast.get_docstring(tree) or "")
        reader.visit(tree)
        for line, expr, prefix in reader.dynamic:
            names = sorted({prefix + x for x in reader.strings} & set(modules)
                           ) if prefix is not None else []
            if not names:
                dynamic.append((rel, line, expr))
            imports += [Import(source=mod, target=t, names=(), path=rel, line=line,
                               level="dynamic", function=None, internal=True) for t in names]
        for node, level, func in reader.found:
            common = dict(source=mod, path=rel, line=node.lineno, level=level, function=func)
            if isinstance(node, ast.Import):
                for alias in node.names:
                    target = _known(alias.name, modules)
                    imports.append(Import(target=target or alias.name.split(".")[0], names=(),
                                          internal=target is not None, **common))
                continue
            base = reader.resolve(node)
            if base.split(".")[0] != package:
                imports.append(Import(target=base.split(".")[0],
                                      names=tuple(a.name for a in node.names),
                                      internal=False, **common))
                continue
            # ``from pkg import sub`` loads module pkg.sub; ``from mod import name`` loads mod
            by_target: dict[str, list[str]] = defaultdict(list)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                if sub in modules:
                    by_target[sub].append("")
                else:
                    by_target[_known(base, modules) or base].append(alias.name)
            for target, names in by_target.items():
                imports.append(Import(target=target, names=tuple(n for n in names if n),
                                      internal=target in modules, **common))
    return Graph(package=package, modules=modules, imports=imports, dynamic=dynamic, info=info)


# ---------------------------------------------------------------------------------------------
# rules


@dataclass(frozen=True)
class Violation:
    """A broken rule.  ``key`` is stable across edits (no line numbers): the allow-lists in the
    tests name violations by it."""

    rule: str  # stage | cycle | private | mujoco
    key: str
    where: tuple[str, ...]
    message: str


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_imports(graph: Graph) -> list[tuple[str, Import]]:
    """(``module.name`` imported, import) for private names taken across modules, and private
    modules (``pkg._m``) imported from outside their parent package."""
    out = []
    for imp in graph.internal(LEVELS):
        for name in imp.names:
            if _private(name):
                out.append((f"{imp.target}.{name}", imp))
        last = imp.target.rpartition(".")
        if _private(last[2]) and not (imp.source == last[0]
                                      or imp.source.startswith(last[0] + ".")):
            out.append((imp.target, imp))
    return out


def check(graph: Graph) -> list[Violation]:
    """Every violation of the architecture rules (no exceptions applied)."""
    out: list[Violation] = []
    # stage order, at every level (a type-only import is still a dependency of the design)
    per_edge: dict[tuple[str, str], list[Import]] = defaultdict(list)
    for imp in graph.internal(("module", "function", "dynamic", "type")):
        a, b = graph.stage(imp.source), graph.stage(imp.target)
        if a != b and b not in ALLOWED[a]:
            per_edge[imp.source, imp.target].append(imp)
    for (s, t), imps in sorted(per_edge.items()):
        a, b = graph.stage(s), graph.stage(t)
        levels = ",".join(sorted({i.level for i in imps}))
        out.append(Violation("stage", f"{s} -> {t}", tuple(i.where for i in imps),
                             f"{a} may not import {b} ({levels})"))
    # cycles between modules, through every import that runs
    # (a ``__main__`` block runs as module ``__main__``, so it cannot close a cycle)
    g = graph.module_graph(("module", "function", "dynamic"))
    for comp in nx.strongly_connected_components(g):
        if len(comp) > 1:
            members = sorted(comp)
            sub = g.subgraph(members)
            where = tuple(i.where for _, _, d in sorted(sub.edges(data=True), key=str)
                          for i in d["imports"])
            path = [a for a, _ in nx.find_cycle(sub)]
            lazy = sorted(i.where for _, _, d in sub.edges(data=True) for i in d["imports"]
                          if i.level != "module")
            out.append(Violation("cycle", " <-> ".join(members), where,
                                 f"import cycle between {len(members)} modules, e.g. "
                                 + " -> ".join(path + path[:1])
                                 + (f"; closed inside functions at {', '.join(lazy)}"
                                    if lazy else "")))
    # private names across modules
    priv: dict[str, list[Import]] = defaultdict(list)
    for name, imp in private_imports(graph):
        priv[f"{imp.source} -> {name}"].append(imp)
    for key, imps in priv.items():
        levels = ",".join(sorted({i.level for i in imps}))
        out.append(Violation("private", key, tuple(i.where for i in imps),
                             f"private name {key.split(' -> ')[1]} imported by "
                             f"{imps[0].source} ({levels})"))
    # no mujoco in kinematics/barhinge, at any level, directly or through package modules
    gall = graph.runtime_graph(LEVELS)
    muj = {i.source: i for i in graph.imports if not i.internal and i.target == "mujoco"}
    for m in sorted(graph.modules):
        if graph.stage(m) not in NO_MUJOCO:
            continue
        reach = ({m} | nx.descendants(gall, m)) & set(muj)
        for r in sorted(reach):
            chain = nx.shortest_path(gall, m, r)
            out.append(Violation("mujoco", f"{m} -> mujoco", (muj[r].where,),
                                 "imports mujoco via " + " -> ".join(chain + ["mujoco"])))
    return out


def function_imports(graph: Graph) -> list[dict]:
    """Every function-level import with why it is lazy.

    Each row: ``import`` (the :class:`Import`), ``reason`` (the heavy/optional modules it loads
    that the importing module does not already load at module level, or ``""``),
    ``justified`` (``reason`` is not empty), ``stage_edge`` (``"a -> b"`` when it crosses
    stages) and ``hidden`` (no module-level import makes that stage edge).
    """
    reach = graph.external_reach()
    module_level = {(graph.stage(i.source), graph.stage(i.target))
                    for i in graph.internal(("module",))}
    rows = []
    for imp in graph.imports:
        if imp.level != "function":
            continue
        have = reach.get(imp.source, set())
        loads = reach.get(imp.target, set()) if imp.internal else {imp.target}
        heavy = sorted((loads - have) & HEAVY)
        edge, hidden = "", False
        if imp.internal:
            a, b = graph.stage(imp.source), graph.stage(imp.target)
            if a != b:
                edge, hidden = f"{a} -> {b}", (a, b) not in module_level
        rows.append(dict(**{"import": imp}, reason=", ".join(heavy), justified=bool(heavy),
                         stage_edge=edge, hidden=hidden))
    return rows


# ---------------------------------------------------------------------------------------------
# report


def _fmt_counts(c: Counter) -> str:
    parts = [f"{c[k]} {k}" for k in LEVELS if c[k]]
    return ", ".join(parts)


def _edge_list(graph: Graph, g: nx.DiGraph, stages, cross: bool) -> list[str]:
    by_src: dict[str, list[str]] = defaultdict(list)
    short = len(graph.package) + 1
    for s, t, d in sorted(g.edges(data=True)):
        if (graph.stage(s) != graph.stage(t)) != cross:
            continue
        levels = {i.level for i in d["imports"]}
        mark = "" if "module" in levels else " (" + ",".join(
            sorted(lv[0] for lv in levels)) + ")"
        by_src[s].append(f"`{t[short:]}`{mark}")
    L = []
    for a in stages:
        mods = [m for m in sorted(by_src) if graph.stage(m) == a]
        if mods:
            L.append(f"- **{a}**")
            L += [f"  - `{m[short:] or m}` -> " + ", ".join(by_src[m]) for m in mods]
    return L


def markdown(graph: Graph, functions: bool = False) -> str:
    """The generated Markdown section: stage table, every cross-stage module edge, cycles,
    private imports, function-level imports."""
    stages = [s for s in STAGES if any(graph.stage(m) == s for m in graph.modules)]
    edges = graph.stage_edges()
    L = ["## Import graph (generated by `python tools/import_graph.py`; do not edit by hand)",
         "",
         "Counts are import statements from the row stage into the column stage: `m` at module "
         "level, `f` inside functions (lazy), `t` type-only, `s` under `__main__`, `d` by name "
         "(`importlib.import_module`); "
         "**bold**: no module-level import makes the edge (it is hidden from a reader of the "
         "module headers). "
         "`x`: forbidden edge present.",
         "",
         "| imports -> | " + " | ".join(stages) + " |",
         "|---|" + "---|" * len(stages)]
    for a in stages:
        cells = []
        for b in stages:
            c = edges.get((a, b))
            if a == b:
                cells.append("-")
            elif not c:
                cells.append("")
            else:
                txt = " ".join(f"{c[k]}{k[0]}" for k in LEVELS if c[k])
                if not c["module"]:
                    txt = f"**{txt}**"
                if b not in ALLOWED[a] and sum(c.values()) > c["script"]:
                    txt = f"x {txt}"
                cells.append(txt)
        L.append(f"| {a} | " + " | ".join(cells) + " |")
    g = graph.module_graph(LEVELS)
    L += ["", "### Cross-stage module edges", "",
          "`a -> b (f)`: only inside functions; `(t)`: type-only; `(s)`: under `__main__`; "
          "`(d)`: by name.", ""]
    L += _edge_list(graph, g, stages, cross=True)
    L += ["", "<details><summary>Module edges inside each stage</summary>", ""]
    L += _edge_list(graph, g, stages, cross=False)
    L += ["", "</details>"]
    # cycles
    L += ["", "### Cycles between modules", ""]
    cyc = [v for v in check(graph) if v.rule == "cycle"]
    L += [f"- {v.message}" for v in cyc] or ["none"]
    tcyc = [c for c in nx.strongly_connected_components(g) if len(c) > 1]
    if len(tcyc) > len(cyc):
        L.append("")
        L.append("Counting type-only imports as well: " + "; ".join(
            " <-> ".join(sorted(c)) for c in tcyc))
    L += ["", "### Private names imported across modules", ""]
    L += [f"- `{imp.source}` imports `{name}` ({imp.where}, {imp.level})"
          for name, imp in private_imports(graph)] or ["none"]
    rows = function_imports(graph)
    n_int = sum(r["import"].internal for r in rows)
    n_j = sum(r["justified"] for r in rows)
    hidden = [r for r in rows if r["hidden"]]
    L += ["", "### Imports inside functions", "",
          f"{len(rows)} imports inside functions ({n_int} of package modules); {n_j} are "
          "justified lazy imports (they load a heavy or optional dependency the importing "
          f"module does not load at module level); {len(hidden)} make a stage edge that no "
          "module-level import makes:", ""]
    for r in hidden:
        imp = r["import"]
        why = f"lazy: {r['reason']}" if r["justified"] else "not lazy for a reason"
        L.append(f"- {r['stage_edge']}: {imp.where} `{imp.function}` imports "
                 f"`{imp.target}` ({why})")
    if functions:
        L += ["", "| where | function | imports | stage edge | lazy because |",
              "|---|---|---|---|---|"]
        for r in rows:
            imp = r["import"]
            edge = r["stage_edge"] + (" (hidden)" if r["hidden"] else "")
            L.append(f"| {imp.where} | `{imp.function}` | `{imp.target}` | {edge} | "
                     f"{r['reason'] or '-'} |")
    if graph.dynamic:
        L += ["", "Imports by name that could not be resolved (not in the graph): " + ", ".join(
            f"{p}:{n} `{e}`" for p, n, e in graph.dynamic)]
    return "\n".join(L) + "\n"


def _summary(doc: str, width: int) -> str:
    first = " ".join(doc.split("\n\n")[0].split())
    first = first.split(". ")[0].rstrip(".")
    return first if len(first) <= width else first[: width - 3].rstrip() + "..."


def layout(graph: Graph, width: int = 64) -> str:
    """The package tree, one line per module: its line count and the first sentence of its
    docstring (a draft for ARCHITECTURE.md's layout block)."""
    by_path = {rel: mod for mod, rel in graph.modules.items()}
    lines = [f"{graph.package}/"]
    seen_dirs: set[tuple[str, ...]] = set()
    for rel in sorted(graph.modules.values(), key=lambda r: r.split("/")):
        parts = rel.split("/")[1:]
        for k in range(1, len(parts)):
            d = tuple(parts[:k])
            if d not in seen_dirs:
                seen_dirs.add(d)
                lines.append("  " * k + d[-1] + "/")
        n, doc = graph.info[by_path[rel]]
        name = "  " * len(parts) + parts[-1]
        lines.append(f"{name:<28} {n:>5}  {_summary(doc, width)}")
    return "\n".join(lines) + "\n"


BEGIN, END = "<!-- import-graph:begin -->", "<!-- import-graph:end -->"


def embedded(text: str) -> str | None:
    """The generated section between the markers of a Markdown file (``None``: no markers)."""
    if BEGIN not in text or END not in text:
        return None
    return text.split(BEGIN, 1)[1].split(END, 1)[0].strip("\n") + "\n"


def update(path: Path | str, graph: Graph) -> bool:
    """Replace the generated section of a Markdown file in place; ``True`` if it changed."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    old = embedded(text)
    if old is None:
        raise SystemExit(f"{path}: no {BEGIN} ... {END} markers")
    new = markdown(graph)
    if old == new:
        return False
    head, rest = text.split(BEGIN, 1)
    path.write_text(head + BEGIN + "\n" + new + END + rest.split(END, 1)[1], encoding="utf-8")
    return True


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("package", nargs="?", default=str(ROOT / "origami"),
                    help="package directory (default: origami/)")
    ap.add_argument("--check", action="store_true",
                    help="list rule violations; exit status 1 if there is any")
    ap.add_argument("--functions", action="store_true",
                    help="also list every import inside a function")
    ap.add_argument("--update", metavar="MARKDOWN",
                    help=f"rewrite the section between {BEGIN} and {END} of this file")
    ap.add_argument("--tree", action="store_true",
                    help="print the package layout (line counts, docstring summaries)")
    args = ap.parse_args(argv)
    graph = read_package(args.package)
    if args.update:
        print(f"{args.update}: " + ("updated" if update(args.update, graph) else "up to date"))
        return 0
    if args.tree:
        sys.stdout.write(layout(graph))
        return 0
    if args.check:
        bad = check(graph)
        for v in bad:
            print(f"{v.rule}: {v.key}: {v.message} [{', '.join(v.where)}]")
        print(f"{len(bad)} violation(s)", file=sys.stderr)
        return 1 if bad else 0
    sys.stdout.write(markdown(graph, functions=args.functions))
    return 0


if __name__ == "__main__":
    sys.exit(main())
