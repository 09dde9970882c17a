"""The command line apart from the engines (issue 17 item 3): every argparse piece lives in
``runners/cli/``, no engine imports it, a command module that fails to import is an error, and
``slabtrack --help`` imports neither Exudyn nor SciPy."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from slabtrack.runners import cli
from tests.conftest import REPO

ENGINE_DIRS = ("models", "postprocess", "runners")


def _engine_files() -> list[Path]:
    files = []
    for folder in ENGINE_DIRS:
        for path in sorted((REPO / folder).rglob("*.py")):
            if (REPO / "runners" / "cli") not in path.parents:
                files.append(path)
    return files


def _imported_modules(path: Path) -> set[str]:
    """Every module an ``import`` or ``from ... import`` names in ``path``, at any depth
    (function-local imports too)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names |= {f"{node.module}.{alias.name}" for alias in node.names}
    return names


def test_the_engine_files_are_found():
    files = {p.relative_to(REPO).as_posix() for p in _engine_files()}
    assert {"runners/studies/sweep.py", "runners/engines/exudyn/summary.py", "models/layout.py",
            "postprocess/impact.py"} <= files
    assert not any(f.startswith("runners/cli/") for f in files)


@pytest.mark.parametrize("path", _engine_files(), ids=lambda p: p.relative_to(REPO).as_posix())
def test_no_engine_module_imports_the_command_line(path):
    imported = _imported_modules(path)
    assert not {m for m in imported if m == "slabtrack.runners.cli"
                or m.startswith("slabtrack.runners.cli.")}, path
    assert "argparse" not in imported, f"{path}: argparse belongs in runners/cli/"


def test_every_command_module_is_in_the_cli_package():
    for name in cli.COMMAND_MODULES:
        assert name.startswith("slabtrack.runners.cli."), name
    stray = sorted(p.name for p in (REPO / "runners").glob("*_command*.py"))
    assert not stray, f"command modules outside runners/cli/: {stray}"


def test_a_missing_command_module_is_an_error(monkeypatch):
    monkeypatch.setattr(cli, "COMMAND_MODULES",
                        (*cli.COMMAND_MODULES, "slabtrack.runners.cli.no_such_command"))
    with pytest.raises(ModuleNotFoundError, match="no_such_command"):
        cli.build_parser()


def test_a_command_module_that_fails_to_import_is_an_error(monkeypatch, tmp_path):
    (tmp_path / "broken_command.py").write_text(
        "import slabtrack_no_such_dependency\n\ndef register(subparsers, common):\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(cli, "COMMAND_MODULES", (*cli.COMMAND_MODULES, "broken_command"))
    with pytest.raises(ModuleNotFoundError, match="slabtrack_no_such_dependency"):
        cli.build_parser()


def test_help_imports_no_engine():
    code = ("import sys; from slabtrack.runners.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('exudyn', 'scipy', 'matplotlib',"
            " 'slabtrack.runners.studies.sweep',"
            " 'slabtrack.runners.engines.exudyn.solve',"
            " 'slabtrack.runners.engines.periodic.single', "
            "'slabtrack.runners.engines.exudyn', 'slabtrack.runners.engines.periodic') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO)
    assert out.stdout.strip() == "[]"


@pytest.mark.slow
def test_planning_a_run_imports_no_exudyn():
    # the plan, the result type and the cases of a sweep are pure (docs/code-layout.md)
    code = ("import sys, slabtrack.runners.engines.exudyn.plan, "
            "slabtrack.runners.engines.exudyn.result, slabtrack.runners.engines.cost, "
            "slabtrack.runners.studies.cases; print('exudyn' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=REPO)
    assert out.stdout.strip() == "False"
