"""Rules of the code's architecture, checked on the source (parsed, not imported).

``test_no_engine_name_comparison_outside_the_engines``: which engine runs a case is decided
in one place, the engines and their registry (the files under :data:`ENGINES_DIR`, allowed
by rule); every other module decides by what it is given (a field of a summary or record, an
engine object), never by comparing an engine's name. The files outside that still compare are
listed in :data:`ENGINE_NAME_ALLOWED`, each with its reason; the list shrinks as the engine
interface takes their decisions over, and a comparison in any other file fails.

``test_no_private_import_across_modules``: a module's private names (``_name``) are its own;
no other module of the package imports them (``from slabtrack.x import _name``) or reaches
them as an attribute (``x._name`` of an imported module). What two modules share is public and
documented. The uses that remain are listed in :data:`PRIVATE_IMPORT_ALLOWED`, each with its
reason; a new one fails, and so does an entry that is no longer used.

``test_no_import_cycle``: the modules' imports (every ``import`` and ``from`` of a
``slabtrack`` module, at any depth: top level, inside functions, under ``TYPE_CHECKING``) form
a graph without loops, so every module can be read, imported and tested after the ones it
imports. A loop is a strongly connected component of more than one module (Tarjan); the loops
that remain are listed in :data:`IMPORT_CYCLE_ALLOWED`, each with its reason; a new loop
fails, and so does an entry that is no longer a loop.

``test_every_module_is_on_the_map``: ``docs/code-layout.md`` names every module file of
:data:`SOURCE_DIRS` (as ```path```, with its job) and no module that does not exist, so the
map cannot go stale.

``test_layer_order``: the package is built in layers (:data:`LAYERS`: models, postprocess, the
shared run paths, the track analyses, the engines, the studies, the API modules, the command
line, ``slabtrack``); a module imports only modules of a lower layer or of its own (the longest
prefix of its name decides), so two layers of one rank (the two engines) do not import each
other. The imports against the order that remain are listed in :data:`LAYER_ORDER_ALLOWED`,
each with its reason; a new one fails, and so does a stale entry.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

from slabtrack.models.parameters import ENGINES
from tests.conftest import REPO

SOURCE_DIRS = ("models", "runners", "postprocess", "slabtrack")
"""The folders of the installed package (``slabtrack.*``)."""

ENGINE_NAMES = frozenset(ENGINES)
"""The engine names as written in the source (``solver.engine``'s choices)."""
ENGINE_CONSTANTS = frozenset({"EXUDYN", "PERIODIC", "ENGINE"})
"""Names under which the source holds an engine's name (``from ... import ENGINE as
PERIODIC``, ``engines.summary.EXUDYN``)."""

ENGINES_DIR = "runners/engines/"
"""The engines, their interface and registry (relative to the repository): a file under it may
compare with an engine's name (the Exudyn plan refuses another engine, ``RunSummary`` leaves
Exudyn's implicit engine key out)."""

ENGINE_NAME_ALLOWED: dict[str, str] = {}
"""Files (relative to the repository) outside :data:`ENGINES_DIR` allowed to compare with an
engine's name, and why."""


PRIVATE_IMPORT_ALLOWED: dict[str, str] = {}
"""``"file: module.name"`` of the private names still used outside their module, and why."""


def _source_files() -> list[Path]:
    return sorted(p for d in SOURCE_DIRS for p in (REPO / d).rglob("*.py"))


def _names_an_engine(node: ast.AST) -> bool:
    """An operand that is an engine's name: a constant of :data:`ENGINE_NAMES`, a name or an
    attribute of :data:`ENGINE_CONSTANTS`, or a tuple, list or set holding one."""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, str) and node.value in ENGINE_NAMES
    if isinstance(node, ast.Name):
        return node.id in ENGINE_CONSTANTS
    if isinstance(node, ast.Attribute):
        return node.attr in ENGINE_CONSTANTS
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return any(_names_an_engine(e) for e in node.elts)
    return False


def engine_name_comparisons(source: str, filename: str = "<source>") -> Iterator[int]:
    """The line of every comparison (``==``, ``!=``, ``in``, ``is``, ...) with an engine's name
    in ``source``."""
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Compare) and any(
                _names_an_engine(o) for o in (node.left, *node.comparators)):
            yield node.lineno


def comparisons_by_file(root: Path = REPO) -> dict[str, list[int]]:
    """{file relative to ``root``: lines} of the files that compare with an engine's name."""
    found = {}
    for path in _source_files():
        lines = list(engine_name_comparisons(path.read_text(), str(path)))
        if lines:
            found[path.relative_to(root).as_posix()] = lines
    return found


def test_the_scan_finds_every_form_of_comparison():
    source = ('a == "periodic"\n"exudyn" != b\nc.engine in ("periodic", "x")\n'
              "d == PERIODIC\ne is not mod.EXUDYN\nf == ENGINE\n"
              # not comparisons with an engine's name:
              'g = "periodic"\nh == "periodics"\ni == engine\nj.get("exudyn")\n')
    assert list(engine_name_comparisons(source)) == [1, 2, 3, 4, 5, 6]


def test_no_engine_name_comparison_outside_the_engines():
    found = comparisons_by_file()
    outside = {f: lines for f, lines in found.items()
               if f not in ENGINE_NAME_ALLOWED and not f.startswith(ENGINES_DIR)}
    assert not outside, (
        "comparisons with an engine's name outside the engines (decide by a field of the "
        f"summary or record, or through the engine interface): {outside}")
    # an entry whose file no longer compares is stale: take it out so the list only shrinks
    stale = sorted(set(ENGINE_NAME_ALLOWED) - set(found))
    assert not stale, f"allowed but no longer comparing, remove from ENGINE_NAME_ALLOWED: {stale}"


def module_name(path: Path, root: Path = REPO) -> str:
    """The installed name of the source file ``path`` (``runners/one_run.py`` ->
    ``slabtrack.runners.one_run``, ``slabtrack/__init__.py`` -> ``slabtrack``)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    if parts[0] != "slabtrack":
        parts = ["slabtrack", *parts]
    return ".".join(parts)


def _is_private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _ours(module: str) -> bool:
    return module == "slabtrack" or module.startswith("slabtrack.")


def _dotted(node: ast.AST) -> str | None:
    """``a.b.c`` of a chain of names and attributes, else None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        head = _dotted(node.value)
        return None if head is None else f"{head}.{node.attr}"
    return None


def private_imports(source: str, module: str, is_package: bool = False,
                    filename: str = "<source>") -> Iterator[tuple[int, str]]:
    """``(line, "module.name")`` of every private name of another ``slabtrack`` module that the
    source of ``module`` imports (``from m import _name``, relative or absolute) or uses as an
    attribute of an imported module (``m._name``, ``import slabtrack.x as m``, ``from slabtrack
    import x``)."""
    package = module if is_package else module.rpartition(".")[0]
    tree = ast.parse(source, filename)
    aliases: dict[str, str] = {}  # local name -> the slabtrack module (or package) it names
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, *([base] if base else [])])
            if not _ours(base):
                continue
            for a in node.names:
                if _is_private(a.name) and base != module:
                    yield node.lineno, f"{base}.{a.name}"
                aliases[a.asname or a.name] = f"{base}.{a.name}"
        elif isinstance(node, ast.Import):
            for a in node.names:
                if _ours(a.name):
                    aliases[a.asname or a.name.split(".")[0]] = (
                        a.name if a.asname else a.name.split(".")[0])
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _is_private(node.attr):
            dotted = _dotted(node.value)
            if dotted is None:
                continue
            head, _, rest = dotted.partition(".")
            if head not in aliases:
                continue
            target = aliases[head] + (f".{rest}" if rest else "")
            if target != module:
                yield node.lineno, f"{target}.{node.attr}"


def private_imports_by_use(root: Path = REPO) -> dict[str, list[int]]:
    """{``"file: module.name"``: lines} of the private names used outside their module."""
    found: dict[str, list[int]] = {}
    for path in _source_files():
        uses = private_imports(path.read_text(), module_name(path, root),
                               path.name == "__init__.py", str(path))
        for line, name in uses:
            found.setdefault(f"{path.relative_to(root).as_posix()}: {name}", []).append(line)
    return found


def test_the_scan_finds_every_form_of_private_import():
    source = ("from slabtrack.runners.one_run import _a, b\n"
              "from . import _c\n"
              "from .sweep import _d as d\n"
              "import slabtrack.runners.sweep_files as sf\n"
              "from slabtrack.runners import sweep_worker\n"
              "import slabtrack.runners.periodic\n"
              "x = sf._e + sweep_worker._f + slabtrack.runners.periodic._g\n"
              # not private imports across modules:
              "from slabtrack.runners.here import _own\n"
              "import os\nos._exit(0)\nfrom numpy import _h\nsf.__doc__\nself._x\n")
    found = sorted(private_imports(source, "slabtrack.runners.here"))
    assert found == [(1, "slabtrack.runners.one_run._a"), (2, "slabtrack.runners._c"),
                     (3, "slabtrack.runners.sweep._d"),
                     (7, "slabtrack.runners.periodic._g"),
                     (7, "slabtrack.runners.sweep_files._e"),
                     (7, "slabtrack.runners.sweep_worker._f")]


def test_no_private_import_across_modules():
    found = private_imports_by_use()
    new = {use: lines for use, lines in found.items() if use not in PRIVATE_IMPORT_ALLOWED}
    assert not new, (
        "private names used outside their module (make the name public and documented in "
        f"the module that owns it, or in the module both use): {new}")
    # an entry no longer used is stale: take it out so the list only shrinks
    stale = sorted(set(PRIVATE_IMPORT_ALLOWED) - set(found))
    assert not stale, f"allowed but no longer used, remove from PRIVATE_IMPORT_ALLOWED: {stale}"


IMPORT_CYCLE_ALLOWED: dict[str, str] = {
    "slabtrack.runners.engines.cost | slabtrack.runners.engines.exudyn.cost | "
    "slabtrack.runners.engines.exudyn.plan":
        "type-only: the Exudyn cost names RunPlan and the study sums name the Exudyn RunCost "
        "under TYPE_CHECKING (the plan calls check_cost, the Exudyn cost uses the sums' "
        "duration_text at run time); a plan-free RunCost protocol would remove the loop",
    "slabtrack.runners.engines.base | slabtrack.runners.engines.registry | "
    "slabtrack.runners.engines.result":
        "type-only: the Engine protocol names RunResult under TYPE_CHECKING, and RunResult "
        "finds its engine through the registry, which imports the protocol",
}
"""``" | "``-joined sorted modules of the import loops that remain, and why."""


def imported_modules(source: str, module: str, is_package: bool, known: set[str],
                     filename: str = "<source>") -> set[str]:
    """The modules of ``known`` that the source of ``module`` imports, at any depth:
    ``import a.b``, ``from a import b`` (the module ``a.b`` if it is one, else ``a``),
    relative imports. Importing a module also runs its packages' ``__init__``; those edges are
    left out (every module would then depend on ``slabtrack``'s API)."""
    package = module if is_package else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name in known}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, *([base] if base else [])])
            for a in node.names:
                if f"{base}.{a.name}" in known:
                    found.add(f"{base}.{a.name}")
                elif base in known:
                    found.add(base)
    found.discard(module)
    return found


def import_graph(root: Path = REPO) -> dict[str, set[str]]:
    """{module: the modules it imports} over the installed package's source."""
    paths = {module_name(p, root): p for p in _source_files()}
    known = set(paths)
    return {m: imported_modules(p.read_text(), m, p.name == "__init__.py", known, str(p))
            for m, p in paths.items()}


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components of ``graph`` (each sorted), iteratively."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, successors = work[-1]
            for nxt in successors:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph.get(nxt, ())))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    components.append(sorted(component))
    return components


def test_the_scan_finds_every_form_of_import_and_every_loop():
    known = {"slabtrack.a", "slabtrack.b", "slabtrack.p", "slabtrack.p.c", "slabtrack.p.d"}
    source = ("import slabtrack.a\n"
              "from slabtrack.p import c\n"
              "from . import d\n"
              "def f():\n    from slabtrack.b import name\n"
              "if TYPE_CHECKING:\n    from slabtrack.p import Thing\n"
              # not imports of a known module:
              "import numpy\nfrom slabtrack.p.d import x as y\nimport slabtrack.zz\n")
    assert imported_modules(source, "slabtrack.p.d", False, known) == {
        "slabtrack.a", "slabtrack.b", "slabtrack.p", "slabtrack.p.c"}
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"e", "d"}, "f": {"g"},
             "g": {"f"}}
    assert sorted(strongly_connected(graph)) == [["a", "b", "c"], ["d"], ["e"], ["f", "g"]]


def test_no_import_cycle():
    loops = {" | ".join(c) for c in strongly_connected(import_graph()) if len(c) > 1}
    new = sorted(loops - set(IMPORT_CYCLE_ALLOWED))
    assert not new, (
        "modules that import each other, directly or through others (move what they share "
        f"into one module below both): {new}")
    # an entry that is no longer a loop is stale: take it out so the list only shrinks
    stale = sorted(set(IMPORT_CYCLE_ALLOWED) - loops)
    assert not stale, f"allowed but no longer a loop, remove from IMPORT_CYCLE_ALLOWED: {stale}"


LAYERS: dict[str, int] = {
    "models": 0, "models.exudyn": 1, "models.periodic": 1,
    "postprocess": 2,
    "runners.output_paths": 3, "runners.in_process": 3, "runners.versions": 3,
    "runners.track": 4,
    "runners.engines": 5, "runners.engines.exudyn": 6, "runners.engines.periodic": 6,
    "runners.studies": 7,
    "runners.api": 8,
    "runners.cli": 9,
    "slabtrack": 10,
}
"""The layers of the package, lowest first: ``{prefix: rank}`` of the module names below
``slabtrack`` (``slabtrack`` itself: the public API). A module belongs to the layer of its
longest prefix; it imports modules of a lower rank, or of its own layer (the same prefix):
two layers of one rank do not import each other (the Exudyn engine not the periodic one)."""

LAYER_ORDER_ALLOWED: dict[str, str] = {
    "slabtrack.runners.engines.cost -> slabtrack.runners.engines.exudyn.cost":
        "type-only: the study sums name the Exudyn RunCost under TYPE_CHECKING (the loop of "
        "IMPORT_CYCLE_ALLOWED); a plan-free RunCost protocol in engines/cost.py would remove it",
}
"""``"importer -> imported"`` of the imports against :data:`LAYERS` that remain, and why."""


UNLAYERED_ALLOWED: dict[str, str] = {
    "slabtrack.runners": "the package of the runners' layers, an empty ``__init__``",
}
"""Modules in no layer of :data:`LAYERS` (the layer test passes over them), and why."""


def layer_of(module: str) -> str | None:
    """The prefix of :data:`LAYERS` that ``module`` (``slabtrack.x.y``) belongs to: the longest
    one (``slabtrack.runners.engines.exudyn.plan`` -> ``runners.engines.exudyn``); None if
    none."""
    name = module.removeprefix("slabtrack.") if module != "slabtrack" else "slabtrack"
    found = [p for p in LAYERS if name == p or name.startswith(p + ".")]
    return max(found, key=len) if found else None


def layer_violations(graph: dict[str, set[str]]) -> set[str]:
    """``"importer -> imported"`` of every import of ``graph`` into a higher layer, or into
    another layer of the same rank."""
    found = set()
    for module, imported in graph.items():
        own = layer_of(module)
        for target in imported:
            theirs = layer_of(target)
            if own is None or theirs is None:
                continue
            if LAYERS[theirs] > LAYERS[own] or (
                    LAYERS[theirs] == LAYERS[own] and theirs != own):
                found.add(f"{module} -> {target}")
    return found


def test_the_layers_take_the_longest_prefix_and_refuse_upward_imports():
    assert layer_of("slabtrack") == "slabtrack"
    assert layer_of("slabtrack.models.parameters") == "models"
    assert layer_of("slabtrack.runners.engines.exudyn.plan") == "runners.engines.exudyn"
    assert layer_of("slabtrack.runners.engines.registry") == "runners.engines"
    assert layer_of("slabtrack.elsewhere") is None
    graph = {"slabtrack.runners.api.sweep": {"slabtrack.runners.studies.sweep"},
             "slabtrack.runners.studies.sweep": {"slabtrack.runners.api.sweep",
                                                 "slabtrack.runners.studies.pool"},
             "slabtrack.runners.engines.exudyn.solve": {
                 "slabtrack.runners.engines.periodic.single", "slabtrack.models.layout"}}
    assert layer_violations(graph) == {
        "slabtrack.runners.studies.sweep -> slabtrack.runners.api.sweep",
        "slabtrack.runners.engines.exudyn.solve -> slabtrack.runners.engines.periodic.single"}


def test_every_module_has_a_layer():
    unlayered = {m for m in import_graph() if layer_of(m) is None}
    new = sorted(unlayered - set(UNLAYERED_ALLOWED))
    assert not new, f"modules in no layer (put them in a layer's folder, or add one): {new}"
    stale = sorted(set(UNLAYERED_ALLOWED) - unlayered)
    assert not stale, f"no longer without a layer, remove from UNLAYERED_ALLOWED: {stale}"


def test_layer_order():
    found = layer_violations(import_graph())
    new = sorted(found - set(LAYER_ORDER_ALLOWED))
    assert not new, (
        "imports against the layer order (a module imports the layers below its own; move "
        f"what both need down, or pass it in): {new}")
    # an entry that no longer imports against the order is stale: the list only shrinks
    stale = sorted(set(LAYER_ORDER_ALLOWED) - found)
    assert not stale, (
        f"allowed but no longer against the order, remove from LAYER_ORDER_ALLOWED: {stale}")


CODE_LAYOUT = REPO / "docs" / "code-layout.md"
"""The map of the modules, each named with its one job."""

MAPPED_MODULE = re.compile(r"`((?:" + "|".join(SOURCE_DIRS) + r")/[\w/]*\w\.py)`")
"""A module named on the map: its path from the repository's top in backquotes
(``runners/engines/base.py``)."""


def test_the_map_scan_finds_module_paths_only():
    text = ("- `models/units.py`: x; `runners/engines/exudyn/plan.py` and `tests/test_x.py`, "
            "`runners/engines/`, models/bare.py, `postprocess/figures.py`'s figure")
    assert MAPPED_MODULE.findall(text) == [
        "models/units.py", "runners/engines/exudyn/plan.py", "postprocess/figures.py"]


def test_every_module_is_on_the_map():
    named = set(MAPPED_MODULE.findall(CODE_LAYOUT.read_text()))
    files = {p.relative_to(REPO).as_posix() for p in _source_files()}
    missing = sorted(files - named)
    assert not missing, f"modules that docs/code-layout.md does not name with its job: {missing}"
    gone = sorted(named - files)
    assert not gone, f"docs/code-layout.md names modules that do not exist: {gone}"
