"""Run a fixed set of ``slabtrack`` commands on two checkouts and diff what a user sees.

A refactoring must not change what a user sees (issue 28, rule 4): this script runs every
command of :data:`COMMANDS` with the ``slabtrack`` of each checkout, collects what they print
(stdout; stderr of the commands that fail) and the files they write, and compares them:

- JSON (printed or in files) value by value and in its key order (the order of
  ``run --format json`` is user-visible); CSV value by value and in its column order;
- ``.npz`` files array by array (names in order, dtype, shape, ``np.array_equal`` with
  ``equal_nan``; a JSON string stored in one, such as ``metadata``, parsed and compared as
  JSON);
- the names of every file written (run keys are part of the names: ``runs/<key>.json``,
  ``results/run-<model>-<speed>kmh-<key>``), PNG files by name only;
- other text (``--help``, tables, ``report.md``) line by line;
- the exit status, and stderr when the command failed (the refusals).

Numbers must be equal bit for bit (both checkouts run on this machine, with the same
libraries). What depends on the run itself is left out and listed here: keys and columns of
:data:`VOLATILE` and :data:`VOLATILE_SUFFIXES` (wall times, library versions, output paths),
per-command keys (:attr:`Command.volatile`), and measured times in printed text
(:data:`VOLATILE_TEXT`). The output folder, the scratch folder and the checkout's folder are
replaced by ``{out}``, ``{scratch}`` and ``{checkout}`` in everything compared. The wall-time
*estimates* printed before Exudyn runs (``--max-hours``) come from the planned number of time
steps and fixed costs per step, not from a clock, so they are compared as they are.

Usage::

    python tools/compare_outputs.py BEFORE [AFTER] [--slow] [--only NAME ...] [--list]

``BEFORE`` and ``AFTER`` are git revisions (a worktree and a virtual environment are made for
each in ``--work``, reused when present) or folders of checkouts that hold a ``.venv`` with
slabtrack installed (``AFTER`` defaults to this checkout). ``--slow`` adds
:data:`SLOW_COMMANDS` (the quick paper without the cross-check, the quick train study). Exit
status 0 when everything agrees, 1 when something differs (each difference is printed), 2 on
bad input.

Cost per checkout (41 default commands; measured 2026-12-22 on two cores shared with other
work, load average 13-15, so an upper bound): 392-464 s of wall time. The 21 commands of the
first version took about three minutes on two idle cores; the 20 added here (two short Exudyn
force runs with their cross-check and a resume, two periodic runs of ``bench``, a periodic
run, three refusals, fourteen ``--help``) should add about a minute of CPU time (an estimate,
not measured on idle cores), so expect about four minutes on idle cores. ``--slow`` adds two
quick paper reproductions: ``paper --quick --no-periodic`` alone took 1492 s of wall time at
load 12-15 (the one with ``--trains`` is longer, not measured; ``--slow`` is not yet verified
main vs main). The progress lines on stderr give each command's wall and CPU time, the last
line both sums. Comparing a checkout with itself (``python tools/compare_outputs.py . .``)
finds 0 differences (the default set, measured the same day).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]

SHORT = ("--set", "track.n_slabs=9", "--set", "solver.settle_distance=10")
"""A short track for the Exudyn runs (about a thousand steps for the sprung mass)."""

DAMPED = ("--preset", "table1-damped")


@dataclass(frozen=True)
class Command:
    """One command of the comparison.

    Attributes
    ----------
    args : tuple of str
        The arguments of ``slabtrack``; ``{out}`` is the command's output folder (a fresh one
        per command and checkout, or ``in_folder``'s).
    in_folder : str, optional
        Run in the output folder of this earlier command (a resume); the folder's files are
        collected again afterwards.
    cwd_out : bool
        Run with the output folder as working directory (the default folders, e.g.
        ``results/run-...``, land in it); else the checkout's scratch folder.
    expect : str, optional
        A text stdout must contain on both sides (e.g. ``0 computed now`` on a resume).
    volatile : frozenset of str
        Further keys of this command's JSON whose values are measured, not computed.
    """

    args: tuple[str, ...]
    in_folder: str | None = None
    cwd_out: bool = False
    expect: str | None = None
    volatile: frozenset[str] = frozenset()


SUBCOMMANDS = ("params", "presets", "trains", "analytic", "static", "modes", "receptance",
               "run", "bench", "paper", "sweep", "map", "profile")
"""The commands whose ``--help`` is compared (``slabtrack --help`` lists them)."""

SWEEP_EXUDYN = ("sweep", *SHORT, *DAMPED, "--model", "force", "--speeds", "300,400",
                "--save-series", "--out", "{out}", "--jobs", "1", "--no-progress")

COMMANDS: dict[str, Command] = {name: Command(args) for name, args in {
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
    "sweep-exudyn": SWEEP_EXUDYN,
    "map-periodic": ("map", *DAMPED, "--engine", "periodic", "--model", "sprung",
                     "--speeds", "100:300:50", "--vary", "pads.k_p=6e7,1.2e8",
                     "--limit", "0.03", "--operating", "160:300", "--out", "{out}",
                     "--no-progress"),
}.items()}
COMMANDS.update({
    # the same sweep folder again: every run reused, the table and figures written again
    "sweep-resume": Command(SWEEP_EXUDYN, in_folder="sweep-exudyn",
                            expect="2 runs: 0 computed now, 2 reused"),
    # no --out: the default folder results/run-<model>-<speed>kmh-<key> in the working dir
    "run-periodic-default-dir": Command(("run", *DAMPED, "--model", "sprung", "--speed", "200",
                                         "--engine", "periodic", "--no-progress"),
                                        cwd_out=True),
    "bench-periodic": Command(("bench", "--engine", "periodic", "--no-exudyn", "--models",
                               "sprung", "--speeds", "200", "--format", "json"),
                              volatile=frozenset({"ratio", "ratio_repeat"})),
    # refusals: exit status 2 and the one-line error on stderr
    "run-negative-speed-refused": Command(("run", "--speed", "-5", "--no-progress")),
    "paper-periodic-refused": Command(("paper", "--quick", "--set", "solver.engine=periodic",
                                       "--out", "{out}", "--no-progress")),
    "sweep-max-hours-refused": Command(("sweep", *DAMPED, "--model", "force", "--speeds",
                                        "300", "--out", "{out}", "--max-hours", "0.0001",
                                        "--no-progress")),
    "help": Command(("--help",)),
    **{f"help-{name}": Command((name, "--help")) for name in SUBCOMMANDS},
})
"""The default commands, by name, run in this order."""

SLOW_COMMANDS: dict[str, Command] = {
    "paper-quick-no-periodic": Command(("paper", "--quick", "--no-periodic", "--out", "{out}",
                                        "--jobs", "2", "--no-progress")),
    "paper-quick-trains": Command(("paper", "--quick", "--trains", "--out", "{out}",
                                   "--jobs", "2", "--no-progress")),
}
"""Added by ``--slow``: the quick paper reproduction (report.md, table.csv and every file of
it) without the periodic cross-check, and with the train study's quick plan."""

VOLATILE = frozenset({
    "versions", "version", "exudyn_version", "python", "platform", "created", "started",
    "finished", "date", "host", "out", "folder", "path", "result_file",
})
"""Keys (JSON) and columns (CSV) whose values depend on the run, not on the case."""

VOLATILE_SUFFIXES = ("wall_time_s", "build_time_s", "solve_time_s", "cpu_time_s", "_wall_s")
"""Key endings of measured times (``simulate_wall_time_s``, ``solve_time_s``,
``periodic_wall_s``)."""

VOLATILE_TEXT = (
    re.compile(r"wall time [0-9.]+ s"),
    re.compile(r"\b[0-9.]+ s of CPU"),
    re.compile(r"\b[0-9.]+ s of worker time, [0-9.]+ s per run"),
    re.compile(r"\b[0-9.]+ s of run wall time"),  # report.md
    re.compile(r"wall time by stage\*\*: .*"),  # report.md: measured per stage
    re.compile(r"\b[0-9.]+ ms per step"),  # report.md: run wall time / steps
)
"""Measured times in printed lines (stdout, stderr, text files), masked before the lines are
compared."""

MAX_SHOWN = 12
"""Differences printed per command and file (all are counted)."""

TEXT_FILES = (".json", ".csv", ".toml", ".md", ".txt")
"""Files compared by content (besides ``.npz``); any other file by its name only."""


@dataclass(frozen=True)
class Output:
    """What one command produced in one checkout: exit status, stdout, stderr, the files
    (text, the arrays of a ``.npz``, or None: compared by name only), its wall time and the
    CPU time of its processes (s)."""

    status: int
    stdout: str
    stderr: str
    files: dict[str, Any]
    seconds: float
    cpu_seconds: float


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


def run_all(folder: Path, scratch: Path, commands: dict[str, Command]) -> dict[str, Output]:
    """Every command of ``commands`` with the checkout's ``slabtrack``, in order."""
    outputs = {}
    outs: dict[str, Path] = {}
    exe = str(folder / ".venv" / "bin" / "slabtrack")
    # the same environment on both sides; COLUMNS fixes the width argparse wraps --help to
    env = dict(os.environ, MPLBACKEND="Agg", COLUMNS="80", LC_ALL="C.UTF-8")
    env.pop("PYTHONPATH", None)
    for name, command in commands.items():
        out = outs[command.in_folder] if command.in_folder else scratch / name
        out.mkdir(parents=True, exist_ok=True)
        outs[name] = out
        argv = [exe] + [a.replace("{out}", str(out)) for a in command.args]
        print(f"  {folder.name}: {name}", end="", file=sys.stderr, flush=True)
        start, cpu = time.perf_counter(), _children_cpu()
        done = subprocess.run(argv, capture_output=True, text=True,
                              cwd=out if command.cwd_out else scratch, env=env)
        seconds, cpu = time.perf_counter() - start, _children_cpu() - cpu
        print(f" ({seconds:.1f} s, {cpu:.1f} s of CPU)", file=sys.stderr, flush=True)

        labels = ((out, "{out}"), (scratch, "{scratch}"), (folder, "{checkout}"))

        def mask(text: str, labels=labels) -> str:
            for path, label in labels:
                text = text.replace(str(path), label)
            return text

        files = {str(p.relative_to(out)): _read(p, mask)
                 for p in sorted(out.rglob("*")) if p.is_file()}
        outputs[name] = Output(done.returncode, mask(done.stdout), mask(done.stderr), files,
                               seconds, cpu)
    return outputs


def _children_cpu() -> float:
    """User and system time of the finished child processes so far (s)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _read(path: Path, mask) -> Any:
    """A file's content as compared: masked text, the arrays of a ``.npz``, or None."""
    if path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}
    if path.suffix in TEXT_FILES:
        return mask(path.read_text(encoding="utf-8"))
    return None


def parse(text: str, name: str):
    """A file or stdout as comparable data: JSON as parsed, CSV as rows of dicts, anything
    else as its lines (measured times masked)."""
    if name.endswith(".csv"):
        return list(csv.DictReader(text.splitlines()))
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text_lines(text)


def text_lines(text: str) -> list[str]:
    """The lines of a text with the measured times of :data:`VOLATILE_TEXT` masked."""
    lines = text.splitlines()
    for pattern in VOLATILE_TEXT:
        lines = [pattern.sub("(time)", line) for line in lines]
    return lines


def _volatile(key: Any, volatile: frozenset[str]) -> bool:
    return key in VOLATILE or key in volatile or str(key).endswith(VOLATILE_SUFFIXES)


def differences(before, after, where: str = "", volatile: frozenset[str] = frozenset(),
                order: bool = True) -> list[str]:
    """Every place where ``before`` and ``after`` differ, skipping :data:`VOLATILE` keys and
    ``volatile``: numbers must be equal exactly and of the same type (``1`` is not ``1.0``;
    NaN equals NaN), texts (also the numbers of a CSV file) character by character; with
    ``order``, the keys of each dict must come in the same order."""
    if isinstance(before, dict) and isinstance(after, dict):
        found = []
        keys_b = [k for k in before if not _volatile(k, volatile)]
        keys_a = [k for k in after if not _volatile(k, volatile)]
        for key in sorted(set(keys_b) | set(keys_a), key=str):
            if key not in before or key not in after:
                found.append(f"{where}/{key}: only in {'after' if key in after else 'before'}")
                continue
            found += differences(before[key], after[key], f"{where}/{key}", volatile, order)
        if order and not found and keys_b != keys_a:
            found.append(f"{where}: key order {keys_b} before, {keys_a} after")
        return found
    if isinstance(before, list) and isinstance(after, list):
        if len(before) != len(after):
            return [f"{where}: {len(before)} items before, {len(after)} after"]
        return [d for i, (b, a) in enumerate(zip(before, after))
                for d in differences(b, a, f"{where}[{i}]", volatile, order)]
    if type(before) is type(after):
        if before == after:
            return []
        if isinstance(before, float) and math.isnan(before) and math.isnan(after):
            return []
    return [f"{where}: {before!r} before, {after!r} after"]


def file_differences(before: Any, after: Any, file: str,
                     volatile: frozenset[str] = frozenset()) -> list[str]:
    """The differences of one file of both sides (``file``: its name, which says its type)."""
    if before is None and after is None:  # compared by name only (PNG, lock files)
        return []
    if file.endswith(".npz"):
        return npz_differences(before, after, volatile)
    if file.endswith(".csv"):
        header_b = next(csv.reader(before.splitlines()), [])
        header_a = next(csv.reader(after.splitlines()), [])
        found = []
        kept_b = [c for c in header_b if not _volatile(c, volatile)]
        kept_a = [c for c in header_a if not _volatile(c, volatile)]
        if kept_b != kept_a:
            found.append(f": columns {kept_b} before, {kept_a} after")
        return found + differences(parse(before, file), parse(after, file), "", volatile,
                                   order=False)
    if file.endswith((".md", ".txt", ".toml")):
        return differences(text_lines(before), text_lines(after))
    return differences(parse(before, file), parse(after, file), "", volatile)


def npz_differences(before: dict[str, np.ndarray], after: dict[str, np.ndarray],
                    volatile: frozenset[str] = frozenset()) -> list[str]:
    """Array by array: the names in order, dtype, shape, values (NaN equal to NaN); a JSON
    text stored as an array (``metadata``) is parsed and compared as JSON."""
    if list(before) != list(after):
        return [f": arrays {list(before)} before, {list(after)} after"]
    found = []
    for key in before:
        b, a = before[key], after[key]
        if b.dtype.kind == "U" and b.ndim == 0 and a.dtype.kind == "U" and a.ndim == 0:
            try:
                jb, ja = json.loads(str(b)), json.loads(str(a))
            except json.JSONDecodeError:
                pass
            else:
                found += differences(jb, ja, f"[{key}]", volatile)
                continue
        if b.dtype != a.dtype or b.shape != a.shape:
            found.append(f"[{key}]: {b.dtype}{b.shape} before, {a.dtype}{a.shape} after")
        elif not np.array_equal(b, a, equal_nan=b.dtype.kind in "fc"):
            bad = np.argwhere(~((b == a) | (np.isnan(b) & np.isnan(a))
                                if b.dtype.kind in "fc" else b != a))
            first = tuple(int(i) for i in bad[0]) if bad.size else ()
            found.append(f"[{key}]: {len(bad)} values differ, first at {first}: "
                         f"{b[first]!r} before, {a[first]!r} after")
    return found


def compare(before: dict[str, Output], after: dict[str, Output],
            commands: dict[str, Command]) -> list[str]:
    """The differences of every command's status, stdout, stderr (when it failed) and
    files, and the texts a command must print that it does not."""
    found = []
    for name, command in commands.items():
        b, a = before[name], after[name]
        for side, output in (("before", b), ("after", a)):
            if command.expect is not None and command.expect not in output.stdout:
                found.append(f"{name}: stdout {side} lacks {command.expect!r}")
        if b.status != a.status:
            found.append(f"{name}: exit status {b.status} before, {a.status} after")
        found += [f"{name} stdout{d}" for d in
                  differences(parse(b.stdout, "stdout"), parse(a.stdout, "stdout"), "",
                              command.volatile)]
        if b.status != 0 or a.status != 0:
            found += [f"{name} stderr{d}" for d in
                      differences(text_lines(b.stderr), text_lines(a.stderr))]
        for file in sorted(set(b.files) | set(a.files)):
            if file not in b.files or file not in a.files:
                found.append(f"{name}: {file} only {'after' if file in a.files else 'before'}")
                continue
            found += [f"{name} {file}{d}" for d in
                      file_differences(b.files[file], a.files[file], file, command.volatile)]
    return found


def shown(found: list[str], per_place: int = MAX_SHOWN) -> list[str]:
    """The differences to print: at most ``per_place`` per command and file (or stream),
    then one line with the number left out."""
    lines, counts = [], {}
    for line in found:
        place = line.split("/")[0].split("[")[0].split(":")[0]
        counts[place] = counts.get(place, 0) + 1
        if counts[place] <= per_place:
            lines.append(line)
        elif counts[place] == per_place + 1:
            lines.append(f"{place}: ... (further differences not shown)")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", nargs="?", help="git revision or checkout folder with a .venv")
    parser.add_argument("after", nargs="?", default=str(REPO),
                        help="git revision or checkout folder (default: this checkout)")
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) /
                        "slabtrack-compare", help="where worktrees of revisions are made")
    parser.add_argument("--slow", action="store_true",
                        help="also the slow commands (the quick paper, the quick train study)")
    parser.add_argument("--only", nargs="*", choices=sorted({**COMMANDS, **SLOW_COMMANDS}),
                        help="compare only these commands (and the ones they resume)")
    parser.add_argument("--list", action="store_true", help="list the commands and exit")
    parser.add_argument("--keep", action="store_true",
                        help="keep the scratch folders of both sides (their path is printed)")
    args = parser.parse_args(argv)
    commands = {**COMMANDS, **(SLOW_COMMANDS if args.slow else {})}
    if args.only:
        wanted = set(args.only)
        wanted |= {commands.get(n, SLOW_COMMANDS.get(n)).in_folder for n in args.only} - {None}
        commands = {n: c for n, c in {**COMMANDS, **SLOW_COMMANDS}.items() if n in wanted}
    if args.list:
        for name, command in commands.items():
            print(f"{name}: slabtrack {' '.join(command.args)}")
        return 0
    if args.before is None:
        parser.error("BEFORE is required (a git revision or a checkout folder)")
    args.work.mkdir(parents=True, exist_ok=True)
    folders = [checkout(spec, args.work) for spec in (args.before, args.after)]
    scratch = Path(tempfile.mkdtemp(prefix="compare-", dir=args.work))
    seconds = []
    try:
        before, after = (run_all(f, scratch / side, commands)
                         for f, side in zip(folders, ("before", "after")))
        for outputs in (before, after):
            seconds.append((sum(o.seconds for o in outputs.values()),
                            sum(o.cpu_seconds for o in outputs.values())))
        found = compare(before, after, commands)
    finally:
        if args.keep:
            print(f"scratch folders kept in {scratch}", file=sys.stderr)
        else:
            shutil.rmtree(scratch, ignore_errors=True)
    failing = [n for n in commands if before[n].status != 0]
    for line in shown(found):
        print(line)
    cost = [f"{wall:.0f} s, {cpu:.0f} s of CPU" for wall, cpu in seconds]
    print(f"{len(commands)} commands on {folders[0]} ({cost[0]}) and {folders[1]} "
          f"({cost[1]}): {len(found)} differences"
          + (f"; exit status != 0 before: {failing}" if failing else ""))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
