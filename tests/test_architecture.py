"""Rules of the code's architecture, checked on the source (parsed, not imported).

``test_no_engine_name_comparison_outside_the_engines``: which engine runs a case is decided
in one place, the engines and their registry; every other module decides by what it is given
(a field of a summary or record, an engine object), never by comparing an engine's name. The
files that still compare are listed in :data:`ENGINE_NAME_ALLOWED`, each with its reason; the
list shrinks as the engine interface takes their decisions over, and a comparison in any other
file fails.
"""

from __future__ import annotations

import ast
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
PERIODIC``, ``run_summary_type.EXUDYN``)."""

ENGINE_NAME_ALLOWED: dict[str, str] = {
    # inside an engine: allowed for good once the module lives under runners/engines/
    "runners/run_plan.py": "the Exudyn plan refuses another engine (moves in step 8)",
    "runners/run_summary_type.py": "RunSummary leaves Exudyn's implicit engine key out "
                                   "(the result type of the engines)",
}
"""Files (relative to the repository) allowed to compare with an engine's name, and why."""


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
    outside = {f: lines for f, lines in found.items() if f not in ENGINE_NAME_ALLOWED}
    assert not outside, (
        "comparisons with an engine's name outside the engines (decide by a field of the "
        f"summary or record, or through the engine interface): {outside}")
    # an entry whose file no longer compares is stale: take it out so the list only shrinks
    stale = sorted(set(ENGINE_NAME_ALLOWED) - set(found))
    assert not stale, f"allowed but no longer comparing, remove from ENGINE_NAME_ALLOWED: {stale}"
