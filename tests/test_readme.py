"""README and docs/ document every parameter and the commands that exist, their commands parse,
their links resolve and the README's Python example runs."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys

import pytest

from slabtrack.models.parameters import TABLES, field_info
from slabtrack.runners.cli import build_parser
from slabtrack.runners.cli.options import parameters_from_args, parse_speeds, parse_vary
from tests.conftest import REPO

DOCS = sorted((REPO / "docs").glob("*.md"))
PAGES = [REPO / "README.md", *DOCS]


def _subparsers():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sub.choices


def _fenced_blocks(text: str, lang: str | None = None) -> list[str]:
    blocks = re.findall(r"^ *```(\w*)\n(.*?)^ *```", text, flags=re.M | re.S)
    return [body for tag, body in blocks if lang is None or tag == lang]


def _without_fences(text: str) -> str:
    return re.sub(r"^ *```\w*\n.*?^ *```", "", text, flags=re.M | re.S)


def _block_commands(text: str) -> list[str]:
    """Every `slabtrack ...` command line of the fenced code blocks (continuations joined,
    `a && b` chains split, the part from `slabtrack` on)."""
    commands = []
    for body in _fenced_blocks(text):
        for line in body.replace("\\\n", " ").splitlines():
            for part in line.split("&&"):
                match = re.search(r"(?:^|[\s/])slabtrack (.*)$", part.strip())
                if match and not part.strip().startswith("#"):
                    commands.append(match.group(1).split(">")[0].strip())
    return commands


def _inline_commands(text: str) -> list[str]:
    """Every inline code span that starts with `slabtrack ` (spans may wrap a line)."""
    spans = re.findall(r"`([^`]+)`", _without_fences(text))
    return [" ".join(s.split())[len("slabtrack "):] for s in spans
            if " ".join(s.split()).startswith("slabtrack ")]


def test_every_parameter_is_in_the_model_table():
    text = (REPO / "docs" / "model.md").read_text()
    for table in TABLES:
        for name, _, _ in field_info(table):
            assert f"`{table.table}.{name}`" in text, \
                f"{table.table}.{name} missing in docs/model.md"


def test_every_command_is_in_the_readme_and_the_reference():
    for page in (REPO / "README.md", REPO / "docs" / "commands.md"):
        text = page.read_text()
        for name in _subparsers():
            assert f"slabtrack {name}" in text, (page.name, name)


def test_every_command_shown_in_readme_and_docs_parses():
    # issue 17 item 4: the README test checks every command shown in README and docs. A command
    # of a code block must parse completely (argparse, then the parameter options, speeds and
    # map axes as the commands read them); a command quoted inline (often partial, or the
    # reference's syntax with [...] and |) must name an existing command and only its options.
    parser = build_parser()
    subparsers = _subparsers()
    checked = 0
    for page in PAGES:
        text = page.read_text()
        for command in _block_commands(text):
            where = f"{page.relative_to(REPO)}: slabtrack {command}"
            try:
                args = parser.parse_args(shlex.split(command))
            except SystemExit as exc:
                raise AssertionError(f"{where} does not parse") from exc
            parameters_from_args(args)
            if getattr(args, "speeds", None) and isinstance(args.speeds, str):
                parse_speeds(args.speeds)
            for axis in getattr(args, "vary", None) or []:
                parse_vary(axis)
            checked += 1
        for command in _inline_commands(text):
            where = f"{page.relative_to(REPO)}: `slabtrack {command}`"
            name = command.split()[0]
            if name.startswith("-"):  # `slabtrack --help`: the top-level options
                cmd_parser = parser
            else:
                assert name in subparsers, f"{where}: no command {name}"
                cmd_parser = subparsers[name]
            known = {o for a in cmd_parser._actions for o in a.option_strings}
            for flag in re.findall(r"(?<![\w-])--[a-z][a-z-]*", command):
                assert flag in known, f"{where}: {name} has no option {flag}"
            checked += 1
    assert checked >= 20, checked


def test_readme_needs_nothing_outside_the_repository():
    # issue 19: README cited shared/model-notes.md, a file of another repository
    for page in PAGES:
        text = page.read_text()
        assert "shared/" not in text and "model-notes" not in text, page.name


def _anchors(text: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to hyphens."""
    anchors = set()
    for heading in re.findall(r"^#+ (.+)$", _without_fences(text), flags=re.M):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        anchors.add(slug)
    return anchors


def test_every_link_of_readme_and_docs_resolves():
    for page in PAGES:
        text = _without_fences(page.read_text())
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if target.startswith(("http://", "https://")):
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            assert dest.exists(), f"{page.relative_to(REPO)} links to missing {target}"
            if anchor and dest.suffix == ".md":
                assert anchor in _anchors(dest.read_text()), \
                    f"{page.relative_to(REPO)} links to missing section {target}"


def test_readme_pictures_are_committed_and_small():
    text = (REPO / "README.md").read_text()
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert {p.rsplit("/", 1)[-1] for p in pictures} >= {
        "force.png", "impact.png", "map.png", "receptance.png"}
    for picture in pictures:
        assert picture.startswith("docs/img/"), picture
        size = (REPO / picture).stat().st_size
        assert 0 < size < 200_000, (picture, size)


@pytest.mark.slow
def test_readme_python_example_runs():
    # the README's Python block, run as a user would (periodic engine, table1-damped: ~3 s);
    # its printed numbers are the ones the README shows
    text = (REPO / "README.md").read_text()
    (code,) = _fenced_blocks(text, "python")
    shown = next(b for b in _fenced_blocks(text, "text") if "impact factor" in b)
    assert_example_prints(code, shown)


def assert_example_prints(code: str, shown: str) -> None:
    """Run ``code`` in a fresh interpreter as a user would; it prints the lines of
    ``shown``: the same words, the numbers to their fourth decimal."""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=REPO, timeout=600)
    assert proc.returncode == 0, proc.stderr
    number = r"-?\d+\.\d+(?:e[+-]\d+)?"
    got, want = proc.stdout.strip().splitlines(), shown.strip().splitlines()
    assert [re.sub(number, "#", line) for line in got] == \
        [re.sub(number, "#", line) for line in want], (proc.stdout, shown)
    for line_got, line_want in zip(got, want):
        for a, b in zip(re.findall(number, line_got), re.findall(number, line_want)):
            # printed to 4 decimals: a BLAS of another machine may move the last digit
            assert abs(float(a) - float(b)) <= 1.5e-4 * max(1.0, abs(float(b))), \
                (line_got, line_want)


def test_every_cited_section_of_the_paper_reading_exists():
    doc = (REPO / "docs" / "paper-reading.md").read_text()
    sections = set(re.findall(r"^## §(\d+)", doc, flags=re.M))
    assert sections == {str(n) for n in range(1, 9)}
    cited = set()
    for path in [*PAGES, *REPO.glob("models/*.py"), *REPO.glob("runners/**/*.py"),
                 *REPO.glob("postprocess/*.py"), *REPO.glob("tests/*.py")]:
        for match in re.finditer(r"paper-reading(?:\.md``?)? (§\d+(?:, §\d+)*)",
                                 path.read_text()):
            cited |= set(re.findall(r"§(\d+)", match.group(1)))
    assert cited and cited <= sections, sorted(cited - sections)
