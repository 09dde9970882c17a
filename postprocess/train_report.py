"""The train study's report: which train governs where, its figures and its section of
``report.md``. No Exudyn: rows of :func:`runners.studies.train_study.study_rows` in, text and
PNGs out. Units SI in the rows; mm and km/h only in the text and figures."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

FIGURE_KEYS = {
    "impact_rail_deflection_pad": ("impact factor, rail deflection over a pad (Eq. 23)", 1.0),
    "max_rail_deflection_pad_m": ("largest rail deflection over a pad (mm)", 1e3),
}
"""Per figure: the row key, its axis label and the factor from SI to the label's unit."""


@dataclass(frozen=True)
class Band:
    """A speed band of one track (km/h): the train that governs it and its values, or, where
    ``train`` is None, speeds where no train can be named, because some planned train has no
    bounded value there (``undecided``: the engine's verdict was not bounded; ``missing``:
    not computed)."""

    train: str | None
    low_kmh: float
    high_kmh: float
    low_value: float = float("nan")
    high_value: float = float("nan")
    undecided: tuple[str, ...] = ()
    missing: tuple[str, ...] = ()


def bounded(rows: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The rows whose steady state the engine decided bounded (damped tracks: all)."""
    return [r for r in rows if r["steady_state"] == "bounded"]


def governing(rows: Sequence[Mapping[str, Any]], track: str, key: str,
              planned: Mapping[float, Sequence[str]]) -> list[Band]:
    """Speed bands of the train with the largest ``key`` on ``track``. A speed is decided
    only when every train ``planned`` there (speed -> train names) has a bounded value: a
    train that is undecided or not computed could be the largest."""
    at: dict[float, dict[str, Mapping[str, Any]]] = {}
    for r in rows:
        if r["track"] == track:
            at.setdefault(float(r["speed_kmh"]), {})[r["train"]] = r
    bands: list[Band] = []
    for v in sorted(float(x) for x in planned):
        found = at.get(v, {})
        missing = tuple(t for t in planned[v] if t not in found)
        undecided = tuple(t for t in planned[v]
                          if t in found and found[t]["steady_state"] != "bounded")
        if missing or undecided:
            band = Band(None, v, v, undecided=undecided, missing=missing)
            last = bands[-1] if bands else None
            if last is not None and last.train is None:
                band = Band(None, last.low_kmh, v,
                            undecided=tuple(dict.fromkeys(last.undecided + undecided)),
                            missing=tuple(dict.fromkeys(last.missing + missing)))
                bands[-1] = band
            else:
                bands.append(band)
            continue
        name = max(planned[v], key=lambda t: float(found[t][key]))
        value = float(found[name][key])
        if bands and bands[-1].train == name:
            last = bands[-1]
            bands[-1] = Band(name, last.low_kmh, v, min(last.low_value, value),
                             max(last.high_value, value))
        else:
            bands.append(Band(name, v, v, value, value))
    return bands


def largest(rows: Sequence[Mapping[str, Any]], track: str, train: str,
            key: str) -> tuple[float, float, int] | None:
    """(value, km/h, number of bounded speeds) of the largest bounded ``key`` of ``train``
    on ``track``, or None."""
    found = [(float(r[key]), float(r["speed_kmh"])) for r in bounded(rows)
             if r["track"] == track and r["train"] == train]
    return (*max(found), len(found)) if found else None


def not_bounded(rows: Sequence[Mapping[str, Any]], track: str) -> dict[str, list[float]]:
    """Per steady-state verdict other than bounded: the speeds (km/h) of ``track`` where
    some train has it, as ``{"undecided": [...], "resonant": [...]}``."""
    out: dict[str, set[float]] = {}
    for r in rows:
        if r["track"] == track and r["steady_state"] != "bounded":
            out.setdefault(r["steady_state"], set()).add(float(r["speed_kmh"]))
    return {k: sorted(v) for k, v in sorted(out.items())}


def _speeds_text(speeds: Sequence[float]) -> str:
    return ", ".join(f"{v:g}" for v in speeds)


def plot_trains(rows: Sequence[Mapping[str, Any]], tracks: Sequence[Any], key: str,
                path: str | Path, title: str, trains: Sequence[str] | None = None,
                dpi: int = 110) -> Path:
    """``key`` over speed per train, one panel per track (undamped above, damped below):
    HSLM-A1 to A10 thin (colour by number), the suspended trains thick with markers; values
    the engine did not decide bounded as hollow circles (the last value computed) or red
    crosses (resonant, or critical: the legend names critical only when a run is). The
    legend fills a panel left empty (an odd number of tracks), else the figure's right.
    ``trains``: the legend's order (default: as the rows come);
    ``dpi``: the PNG's resolution."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    label, scale = FIGURE_KEYS[key]
    n_cols = max(1, (len(tracks) + 1) // 2)
    n_rows = 1 if len(tracks) <= n_cols else 2
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(6.2 * n_cols, 4.6 * n_rows),
                             squeeze=False)
    present = set(r["train"] for r in rows)
    trains = [t for t in (trains or dict.fromkeys(r["train"] for r in rows)) if t in present]
    hslm = [t for t in trains if t.startswith("HSLM")]
    others = [t for t in trains if t not in hslm]
    colours = {t: plt.cm.viridis(i / max(1, len(hslm) - 1)) for i, t in enumerate(hslm)}
    markers = dict(zip(others, "osD^v<>"))
    thick = dict(zip(others, ("k", "tab:red", "tab:orange", "tab:blue", "tab:purple")))
    for ax, track in zip(axes.ravel(), tracks):
        for name in trains:
            sel = sorted((r for r in rows if r["track"] == track.name and r["train"] == name),
                         key=lambda r: r["speed_kmh"])
            if not sel:
                continue
            v = np.array([r["speed_kmh"] for r in sel])
            y = np.array([r[key] * scale for r in sel])
            ok = np.array([r["steady_state"] == "bounded" for r in sel])
            yb = np.where(ok, y, np.nan)
            if name in colours:
                ax.plot(v, yb, "-", lw=1.0, color=colours[name], label=name)
            else:
                ax.plot(v, yb, "-", lw=2.0, color=thick[name], marker=markers[name], ms=4,
                        label=name)
            und = np.array([r["steady_state"] == "undecided" for r in sel])
            res = np.array([r["steady_state"] in ("resonant", "critical") for r in sel])
            colour = colours.get(name, thick.get(name))
            if und.any():
                ax.plot(v[und], y[und], "o", mfc="none", color=colour, ms=5)
            if res.any():
                ax.plot(v[res], y[res], "x", color="red", ms=7)
        ax.set_title(track.label, fontsize=10)
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel(label, fontsize=9)
        ax.grid(alpha=0.3)
    spare = axes.ravel()[len(tracks):]
    for ax in spare:
        ax.set_visible(False)
    seen: dict[str, Any] = {}
    for ax in axes.ravel():  # every train of any panel, in the legend's order
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    labels = [t for t in trains if t in seen]
    handles = [seen[t] for t in labels]
    handles += [plt.Line2D([], [], ls="none", marker="o", mfc="none", color="grey"),
                plt.Line2D([], [], ls="none", marker="x", color="red")]
    critical = any(r["steady_state"] == "critical" for r in rows)
    labels += ["undecided (the last value computed)",
               "resonant or critical" if critical else "resonant"]
    fig.suptitle(title, fontsize=11)
    if len(spare):  # an empty panel: the legend there, clear of every curve
        spare[0].set_visible(True)
        spare[0].axis("off")
        spare[0].legend(handles, labels, loc="center", fontsize=9, frameon=False,
                        ncol=2 if len(labels) > 12 else 1)
        fig.tight_layout(rect=(0, 0, 1, 0.96))
    else:
        fig.legend(handles, labels, loc="center right", fontsize=8, frameon=False)
        fig.tight_layout(rect=(0, 0, 0.82, 0.96))
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _names(names: Sequence[str], most: int = 4) -> str:
    shown = ", ".join(names[:most])
    return shown + (f" and {len(names) - most} more" if len(names) > most else "")


def _band_text(b: Band, scale: float, unit: str) -> str:
    speeds = f"{b.low_kmh:g}" if b.low_kmh == b.high_kmh else f"{b.low_kmh:g}-{b.high_kmh:g}"
    if b.train is None:
        why = []
        if b.undecided:
            why.append(f"not bounded: {_names(b.undecided)}")
        if b.missing:
            why.append(f"not computed: {_names(b.missing)}")
        return f"{speeds} km/h not decided ({'; '.join(why)})"
    low, high = f"{b.low_value * scale:.3f}", f"{b.high_value * scale:.3f}"
    dash = " to " if b.low_value < 0 else "-"  # "-0.004 to -0.001", not "-0.004--0.001"
    values = f"{low}{unit}" if low == high else f"{low}{dash}{high}{unit}"
    return f"{speeds} km/h {b.train} ({values})"


def report_lines(rows: Sequence[Mapping[str, Any]], tracks: Sequence[Any],
                 planned: Mapping[float, Sequence[str]], plan_text: str,
                 cost_lines: Sequence[str], check_lines: Sequence[str],
                 figures: Sequence[str]) -> list[str]:
    """The report section "Beyond the paper: trains" (markdown lines); ``planned``: speed
    (km/h) -> the trains the plan runs there."""
    trains = list(dict.fromkeys(t for names in planned.values() for t in names))
    lines = ["", "## Beyond the paper: trains (`slabtrack paper --trains`)", "", plan_text, ""]
    lines += list(cost_lines) + [""]
    lines += ["### Largest impact factor over a pad per train and track",
              "", "Bounded values only: the value, the speed in km/h, and how many of the "
              "train's planned speeds are bounded where not all are; `-`: no bounded "
              "value.", ""]
    lines.append("| train | " + " | ".join(t.name for t in tracks) + " |")
    lines.append("|---|" + "---|" * len(tracks))
    for name in trains:
        cells = []
        for t in tracks:
            found = largest(rows, t.name, name, "impact_rail_deflection_pad")
            n_planned = sum(name in names for names in planned.values())
            if found is None:
                cells.append("-")
            else:
                count = f", {found[2]}/{n_planned}" if found[2] < n_planned else ""
                cells.append(f"{found[0]:.3f} ({found[1]:g}{count})")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    for key, what in (("max_rail_deflection_pad_m", "the largest rail deflection over a pad"),
                      ("impact_rail_deflection_pad", "the largest impact factor over a pad")):
        lines += ["", f"### Which train governs: {what}", ""]
        lines.append("A speed is decided where every train planned there has a bounded "
                     "value; elsewhere the trains that are not bounded or not computed are "
                     "named.")
        lines.append("")
        scale, unit = (1e3, " mm") if key.endswith("_m") else (1.0, "")
        for t in tracks:
            bands = governing(rows, t.name, key, planned)
            lines.append(f"- {t.label}: "
                         + "; ".join(_band_text(b, scale, unit) for b in bands))
    lines += ["", "### Speeds the engine did not decide bounded", ""]
    for t in tracks:
        verdicts = not_bounded(rows, t.name)
        text = "; ".join(f"{k} at {_speeds_text(v)} km/h" for k, v in verdicts.items())
        lines.append(f"- {t.label}: {text or 'every run bounded'}")
    lines += ["", "### Exudyn cross-check", ""] + list(check_lines)
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in figures), ""]
    return lines
