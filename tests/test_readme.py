"""The README documents every parameter and the commands that exist."""

from __future__ import annotations

from models.parameters import TABLES, field_info
from runners.cli import build_parser
from tests.conftest import REPO


def test_every_parameter_is_in_the_readme_table():
    text = (REPO / "README.md").read_text()
    for table in TABLES:
        for name, _, _ in field_info(table):
            assert f"`{table.table}.{name}`" in text, f"{table.table}.{name} missing in README"


def test_every_command_is_in_the_readme():
    text = (REPO / "README.md").read_text()
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name in sub.choices:
        assert f"slabtrack {name}" in text, name
