"""The docstrings of the public API and the comments of the code, checked so they cannot go stale.

What is checked, driven by ``slabtrack.__all__`` (a public name added there is checked without
touching this file):

- every public callable (each function of ``__all__``, and each public method, classmethod and
  staticmethod that a public class defines or inherits from a slabtrack class) has a numpydoc
  docstring: a summary line; a ``Parameters`` section naming every parameter of its signature
  as ``name : type`` followed by an indented description; a ``Returns`` (or ``Yields``) section
  unless it returns None; a ``Raises`` section when its own source raises or passes on an
  :class:`InputError` (``raise InputError``, a ``ParameterError``, ``api_error``, a call of an
  argument check); and, for a
  function (not a method), an ``Examples`` section;
- the examples run under doctest with ``slabtrack`` imported (in a temporary working folder):
  the lines that start an Exudyn run or a long periodic run carry ``# doctest: +SKIP``, every
  other line must print what its text says; an example that runs the periodic engine or draws
  a figure is marked ``slow`` (a second or more);
- no comment or docstring in those folders points at an issue number (``issue 16``, ``#27``):
  the code explains itself; ``docs/`` keeps the history.
"""

from __future__ import annotations

import doctest
import inspect
import io
import re
import tokenize
from collections.abc import Callable, Iterator

import pytest

import slabtrack
from slabtrack.runners.output_paths import output_dir
from tests.conftest import REPO
from tests.test_architecture import SOURCE_DIRS

SECTION = re.compile(r"^(\w[\w ]*)\n-{3,}$", re.M)
"""A numpydoc section header: its name on one line, dashes under it."""

RAISES_INPUT_ERROR = re.compile(
    r"raise (?:\w+\.)*InputError\b|ParameterError\(|api_error\("
    r"|\b(?:checked_\w+|check_\w+|output_dir|output_file|real_number|speed_list|vary_grid"
    r"|with_engine|max_hours_limit)\(")
"""Where a function's own source refuses an argument with an :class:`InputError`: a raise, or
a call of one of the argument checks (``runners/api/arguments.py``, ``runners/output_paths.py``,
the ``check_*`` and ``checked_*`` functions)."""

RETURNS_NOTHING = ("None", "NoReturn")
"""Return annotations (strings, ``from __future__ import annotations``) of a callable without a
``Returns`` section."""


def public_callables() -> Iterator[tuple[str, Callable, bool]]:
    """``(label, callable, is_function)`` of every public function of ``slabtrack.__all__``
    and every public method of its public classes (those defined by a slabtrack class of the
    class's MRO; the dataclass and Exception machinery is not ours to document)."""
    for name in slabtrack.__all__:
        obj = getattr(slabtrack, name)
        if not inspect.isclass(obj):
            if callable(obj):
                yield name, obj, True
            continue
        seen = set()
        for klass in obj.__mro__:
            if not klass.__module__.startswith("slabtrack"):
                continue
            for attr, value in vars(klass).items():
                if attr.startswith("_") or attr in seen:
                    continue
                seen.add(attr)
                if isinstance(value, (classmethod, staticmethod)) or inspect.isfunction(value):
                    yield f"{name}.{attr}", getattr(obj, attr), False


CALLABLES = sorted(public_callables(), key=lambda c: c[0])


def sections(doc: str) -> dict[str, str]:
    """``{section name: its body}`` of a numpydoc docstring (as :func:`inspect.getdoc` gives
    it, dedented)."""
    heads = list(SECTION.finditer(doc))
    return {h.group(1): doc[h.end():heads[i + 1].start() if i + 1 < len(heads) else len(doc)]
            for i, h in enumerate(heads)}


def documented_parameters(body: str) -> dict[str, str]:
    """``{name: its type}`` of the entries of a ``Parameters`` section: the unindented lines
    ``name : type`` (``a, b : float`` documents both, ``*args`` is ``args``) that have an
    indented description under them."""
    lines = body.strip("\n").splitlines()
    found = {}
    for i, line in enumerate(lines):
        if not line or line[0].isspace():
            continue
        names, sep, kind = line.partition(" : ")
        described = i + 1 < len(lines) and lines[i + 1].startswith("    ") and lines[i + 1].strip()
        if sep and kind.strip() and described:
            for n in names.split(","):
                found[n.strip().lstrip("*")] = kind.strip()
    return found


def parameters_of(func: Callable) -> list[str]:
    return [p for p in inspect.signature(func).parameters if p not in ("self", "cls")]


def returns_nothing(func: Callable) -> bool:
    annotation = inspect.signature(func).return_annotation
    return annotation is None or annotation in RETURNS_NOTHING


def own_source(func: Callable) -> str:
    """The source of ``func`` without its docstring (a docstring naming ``InputError`` does
    not make it raise one)."""
    source = inspect.getsource(inspect.unwrap(func))
    doc = func.__doc__ or ""
    return source.replace(doc, "") if doc else source


def missing_sections(func: Callable, is_function: bool) -> list[str]:
    """What the docstring of ``func`` lacks, in words (empty: complete)."""
    doc = inspect.getdoc(func) or ""
    if not doc.strip():
        return ["a docstring"]
    missing = []
    if not doc.splitlines()[0].strip() or SECTION.match(doc):
        missing.append("a summary line")
    found = sections(doc)
    params = parameters_of(func)
    if params:
        if "Parameters" not in found:
            missing.append("Parameters")
        else:
            documented = documented_parameters(found["Parameters"])
            undocumented = [p for p in params if p not in documented]
            if undocumented:
                missing.append(f"'name : type' and a description for {undocumented}")
            extra = sorted(set(documented) - set(params))
            if extra:
                missing.append(f"no documented parameters that are not in the signature {extra}")
    if not returns_nothing(func) and not {"Returns", "Yields"} & set(found):
        missing.append("Returns")
    if RAISES_INPUT_ERROR.search(own_source(func)) and "Raises" not in found:
        missing.append("Raises (it refuses an argument with InputError)")
    elif "Raises" in found and not found["Raises"].strip():
        missing.append("a non-empty Raises")
    if is_function and "Examples" not in found:
        missing.append("Examples")
    return missing


@pytest.mark.parametrize("label, func, is_function", CALLABLES, ids=[c[0] for c in CALLABLES])
def test_every_public_callable_has_its_numpydoc_sections(label, func, is_function):
    missing = missing_sections(func, is_function)
    assert not missing, f"{label}: the docstring lacks {', '.join(missing)}"


def test_the_checker_finds_what_a_docstring_lacks():
    def bare(a, b=1):
        """Sum.

        Parameters
        ----------
        a : float
            The first.
        b :
            No type.

        Examples
        --------
        >>> 1
        1
        """
        return a + b

    def refuses(x) -> None:
        """Refuse.

        Parameters
        ----------
        x : int
            Anything.
        """
        raise slabtrack.InputError(f"x = {x!r}: never")

    def checks(folder) -> None:
        """Check.

        Parameters
        ----------
        folder : str
            A folder.
        """
        output_dir(folder)

    def complete(a: float) -> float:
        """Twice ``a``.

        Parameters
        ----------
        a, b : float
            A value (m).

        Returns
        -------
        float

        Raises
        ------
        InputError
            Never.
        """
        return 2 * a

    assert missing_sections(bare, True) == ["'name : type' and a description for ['b']",
                                            "Returns"]
    assert missing_sections(refuses, False) == [
        "Raises (it refuses an argument with InputError)"]
    assert missing_sections(checks, False) == [
        "Raises (it refuses an argument with InputError)"]
    assert missing_sections(complete, True) == [
        "no documented parameters that are not in the signature ['b']", "Examples"]
    assert missing_sections(complete, False) == [
        "no documented parameters that are not in the signature ['b']"]
    assert missing_sections(lambda: None, False) == ["a docstring"]


def test_the_public_api_has_functions_and_methods_to_check():
    labels = {c[0] for c in CALLABLES}
    assert {"run", "preset", "ParameterSet.with_values", "RunSummary.to_dict"} <= labels
    assert all(c[2] == ("." not in c[0]) for c in CALLABLES)


PARSER = doctest.DocTestParser()
SLOW_EXAMPLE = re.compile(r'engine="periodic"|plot|critical_speeds\(')
"""What makes an example that is not skipped take a second or more: a periodic run, a figure
(matplotlib's import), the Bloch bands' eigen-solves of the critical speeds."""
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def example_tests() -> Iterator[object]:
    """One pytest parameter per public callable with examples; ``slow`` when an example that
    is not skipped runs the periodic engine."""
    for label, func, _ in CALLABLES:
        doc = inspect.getdoc(func) or ""
        examples = PARSER.get_examples(doc)
        if not examples:
            continue
        runs = [e for e in examples if not e.options.get(doctest.SKIP)]
        marks = [pytest.mark.slow] if any(SLOW_EXAMPLE.search(e.source) for e in runs) else []
        yield pytest.param(label, doc, marks=marks, id=label)


@pytest.mark.parametrize("label, doc", list(example_tests()))
def test_the_examples_print_what_they_say(label, doc, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    test = PARSER.get_doctest(doc, {"slabtrack": slabtrack}, label, None, 0)
    out = io.StringIO()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    result = runner.run(test, out=out.write)
    assert result.failed == 0, out.getvalue()


def test_every_function_has_an_example_that_runs_or_is_skipped():
    functions = [c for c in CALLABLES if c[2]]
    assert functions
    for label, func, _ in functions:
        assert PARSER.get_examples(inspect.getdoc(func) or ""), f"{label}: no >>> example"


ISSUE_REFERENCE = re.compile(r"\bissues? \d|\(issue\b|(?<![\w&/])#\d+\b", re.I)
"""A pointer at an issue: ``issue 16``, ``issues 3 and 4``, ``(issue 3)``, ``#27`` (not a
colour ``#0072B2``, an anchor ``page.md#2`` or an HTML entity ``&#8201;``)."""


def issue_references(source: str) -> Iterator[tuple[int, str]]:
    """``(line, text)`` of every pointer at an issue number in the comments and strings
    (docstrings included) of ``source``."""
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in (tokenize.COMMENT, tokenize.STRING):
            for found in ISSUE_REFERENCE.finditer(tok.string):
                yield tok.start[0] + tok.string.count("\n", 0, found.start()), found.group(0)


def test_the_scan_finds_issue_references_in_comments_and_docstrings():
    source = ('"""Done for issue 16."""\nx = 1  # see #27\ny = "#0072B2"  # a colour\n'
              'z = 2  # (issue 3 item 5)\nw = "page.md#2"\n# issue-free text\n'
              '"""A docstring\nof issues 3 and 4."""\n')
    assert list(issue_references(source)) == [(1, "issue 1"), (2, "#27"), (4, "(issue"),
                                              (8, "issues 3")]


def test_no_comment_points_at_an_issue_number():
    found = {}
    for d in SOURCE_DIRS:
        for file in sorted((REPO / d).rglob("*.py")):
            refs = list(issue_references(file.read_text()))
            if refs:
                found[file.relative_to(REPO).as_posix()] = refs
    assert not found, ("comments or docstrings that point at an issue number instead of "
                       f"saying what the code does or why: {found}")
