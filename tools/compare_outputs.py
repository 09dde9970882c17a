"""Run a fixed set of ``slabtrack`` commands on two checkouts and diff their numbers.

A refactoring must not change what a user sees: this script runs every command of
:data:`COMMANDS` with the ``slabtrack`` of each checkout, collects what they print with
``--format json`` and the JSON and CSV files they write, and compares them value by value.
Numbers must be equal bit for bit (both checkouts run on this machine, with the same
libraries); a value that depends on the run itself (wall times, library versions, output
paths: :data:`VOLATILE`) is left out of the comparison and listed as such.

Usage::

    python tools/compare_outputs.py BEFORE [AFTER]

``BEFORE`` and ``AFTER`` are git revisions (a worktree and a virtual environment are made for
each in ``--work``, reused when present) or folders of checkouts that hold a ``.venv`` with
slabtrack installed (``AFTER`` defaults to this checkout). Exit status 0 when every number
agrees, 1 when some differ (each difference is printed), 2 on bad input.

The commands cost about three minutes per checkout on two idle cores (the Exudyn runs are on
a short track).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

SHORT = ("--set", "track.n_slabs=9", "--set", "solver.settle_distance=10")
"""A short track for the Exudyn runs (about a thousand steps for the sprung mass)."""

DAMPED = ("--preset", "table1-damped")

COMMANDS: dict[str, tuple[str, ...]] = {
    "params-baseline": ("params", "--format", "json"),
    "params-ks-6.5e6": ("params", "--preset", "ks-6.5e6", "--format", "json"),
    "params-hslm-a3": ("params", "--train", "HSLM-A3", "--format", "json"),
    "params-toml": ("params", "--preset", "table1-damped", "--format", "toml"),
    "presets": ("presets",),
    "trains": ("trains", "--format", "json"),
    "analytic": ("analytic", "--format", "json"),
    "analytic-hslm-a3": ("analytic", "--train", "HSLM-A3", "--format", "json"),
    "static": ("static", "--format", "json"),
    "modes": ("modes", "--count", "20", "--format", "json"),
    "receptance": ("receptance", *DAMPED, "--points", "60", "--out", "{out}"),
    "profile": ("profile", "--set", "irregularity.kind=psd", "--length", "60",
                "--out", "{out}/profile.csv"),
    "run-periodic-sprung": ("run", *DAMPED, "--model", "sprung", "--speed", "200",
                            "--engine", "periodic", "--format", "json", "--no-progress"),
    "run-periodic-vehicle": ("run", *DAMPED, "--model", "vehicle", "--speed", "300",
                             "--engine", "periodic", "--format", "json", "--no-progress"),
    "run-periodic-force-undamped": ("run", "--model", "force", "--speed", "250",
                                    "--engine", "periodic", "--format", "json",
                                    "--no-progress"),
    "run-periodic-hslm-a1": ("run", *DAMPED, "--train", "HSLM-A1", "--speed", "300",
                             "--engine", "periodic", "--format", "json", "--no-progress"),
    "run-exudyn-force": ("run", *SHORT, "--model", "force", "--speed", "200",
                         "--format", "json", "--no-progress"),
    "run-exudyn-sprung": ("run", *SHORT, *DAMPED, "--model", "sprung", "--speed", "108",
                          "--out", "{out}", "--format", "json", "--no-progress", "--no-plot"),
    "sweep-periodic": ("sweep", *DAMPED, "--engine", "periodic", "--model", "sprung",
                       "--speeds", "108,200,300", "--out", "{out}", "--no-progress"),
    "map-periodic": ("map", *DAMPED, "--engine", "periodic", "--model", "sprung",
                     "--speeds", "100:300:50", "--vary", "pads.k_p=6e7,1.2e8",
                     "--limit", "0.03", "--operating", "160:300", "--out", "{out}",
                     "--no-progress"),
}
"""The commands, by name; ``{out}`` is a fresh folder per command and checkout."""

VOLATILE = frozenset({
    "versions", "version", "exudyn_version", "python", "platform", "created", "started",
    "finished", "date", "host", "out", "folder", "path", "result_file",
})
"""Keys (JSON) and columns (CSV) whose values depend on the run, not on the case."""

VOLATILE_SUFFIXES = ("wall_time_s", "build_time_s", "solve_time_s", "cpu_time_s")
"""Key endings of measured times (``simulate_wall_time_s``, ``solve_time_s``)."""

VOLATILE_TEXT = (re.compile(r"wall time [0-9.]+ s"), re.compile(r"\b[0-9.]+ s of CPU"))
"""Measured times in printed lines, masked before the lines are compared."""


@dataclass(frozen=True)
class Output:
    """What one command produced in one checkout: its exit status, stdout and files."""

    status: int
    stdout: str
    files: dict[str, str]


def checkout(spec: str, work: Path) -> Path:
    """The folder of a checkout with a ``.venv``: ``spec`` itself if it is one, else a
    worktree of revision ``spec`` in ``work`` with its own virtual environment."""
    folder = Path(spec)
    if folder.is_dir():
        if not (folder / ".venv" / "bin" / "slabtrack").exists():
            raise SystemExit(f"compare_outputs: {folder} has no .venv/bin/slabtrack")
        return folder.resolve()
    sha = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--verify", spec + "^{commit}"],
                         capture_output=True, text=True)
    if sha.returncode != 0:
        raise SystemExit(f"compare_outputs: {spec!r} is neither a folder nor a git revision")
    target = work / sha.stdout.strip()[:12]
    if not target.exists():
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(target),
                        sha.stdout.strip()], check=True, capture_output=True)
    if not (target / ".venv" / "bin" / "slabtrack").exists():
        subprocess.run([sys.executable, "-m", "venv", str(target / ".venv")], check=True)
        subprocess.run([str(target / ".venv" / "bin" / "pip"), "install", "-q", "-e",
                        str(target)], check=True)
    return target


def run_all(folder: Path, scratch: Path) -> dict[str, Output]:
    """Every command of :data:`COMMANDS` with the checkout's ``slabtrack``."""
    outputs = {}
    exe = str(folder / ".venv" / "bin" / "slabtrack")
    env = dict(os.environ, MPLBACKEND="Agg")
    for name, args in COMMANDS.items():
        out = scratch / name
        out.mkdir(parents=True)
        argv = [exe] + [a.replace("{out}", str(out)) for a in args]
        print(f"  {folder.name}: {name}", file=sys.stderr, flush=True)
        done = subprocess.run(argv, capture_output=True, text=True, cwd=scratch, env=env)
        files = {str(p.relative_to(out)): p.read_text().replace(str(out), "{out}")
                 for p in sorted(out.rglob("*"))
                 if p.is_file() and p.suffix in (".json", ".csv", ".toml")}
        outputs[name] = Output(done.returncode, done.stdout.replace(str(out), "{out}"), files)
    return outputs


def parse(text: str, name: str):
    """A file or stdout as comparable data: JSON as parsed, CSV as rows of dicts, anything
    else as its lines."""
    if name.endswith(".csv"):
        return list(csv.DictReader(text.splitlines()))
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        lines = text.splitlines()
        for pattern in VOLATILE_TEXT:
            lines = [pattern.sub("(time)", line) for line in lines]
        return lines


def differences(before, after, where: str = "") -> list[str]:
    """Every place where ``before`` and ``after`` differ, skipping :data:`VOLATILE` keys;
    numbers (also numbers written as CSV text) must be equal exactly."""
    if isinstance(before, dict) and isinstance(after, dict):
        found = []
        for key in sorted(set(before) | set(after), key=str):
            if key in VOLATILE or str(key).endswith(VOLATILE_SUFFIXES):
                continue
            if key not in before or key not in after:
                found.append(f"{where}/{key}: only in {'after' if key in after else 'before'}")
                continue
            found += differences(before[key], after[key], f"{where}/{key}")
        return found
    if isinstance(before, list) and isinstance(after, list):
        if len(before) != len(after):
            return [f"{where}: {len(before)} items before, {len(after)} after"]
        return [d for i, (b, a) in enumerate(zip(before, after))
                for d in differences(b, a, f"{where}[{i}]")]
    if before == after:
        return []
    b, a = _number(before), _number(after)
    if b is not None and a is not None and (b == a or (math.isnan(b) and math.isnan(a))):
        return []
    return [f"{where}: {before!r} before, {after!r} after"]


def _number(value) -> float | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return None
    return None


def compare(before: dict[str, Output], after: dict[str, Output]) -> list[str]:
    """The differences of every command's status, stdout and files."""
    found = []
    for name in COMMANDS:
        b, a = before[name], after[name]
        if b.status != a.status:
            found.append(f"{name}: exit status {b.status} before, {a.status} after")
        found += [f"{name} stdout{d}" for d in
                  differences(parse(b.stdout, "stdout"), parse(a.stdout, "stdout"))]
        for file in sorted(set(b.files) | set(a.files)):
            if file not in b.files or file not in a.files:
                found.append(f"{name}: {file} only {'after' if file in a.files else 'before'}")
                continue
            found += [f"{name} {file}{d}" for d in
                      differences(parse(b.files[file], file), parse(a.files[file], file))]
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", help="git revision or checkout folder with a .venv")
    parser.add_argument("after", nargs="?", default=str(REPO),
                        help="git revision or checkout folder (default: this checkout)")
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) /
                        "slabtrack-compare", help="where worktrees of revisions are made")
    parser.add_argument("--only", nargs="*", choices=sorted(COMMANDS),
                        help="compare only these commands")
    args = parser.parse_args(argv)
    if args.only:
        for name in set(COMMANDS) - set(args.only):
            del COMMANDS[name]
    args.work.mkdir(parents=True, exist_ok=True)
    folders = [checkout(spec, args.work) for spec in (args.before, args.after)]
    scratch = Path(tempfile.mkdtemp(prefix="compare-", dir=args.work))
    try:
        before, after = (run_all(f, scratch / side)
                         for f, side in zip(folders, ("before", "after")))
        found = compare(before, after)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    failing = [n for n in COMMANDS if before[n].status != 0]
    for line in found:
        print(line)
    print(f"{len(COMMANDS)} commands on {folders[0]} and {folders[1]}: "
          f"{len(found)} differences" + (f"; exit status != 0 before: {failing}"
                                         if failing else ""))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
