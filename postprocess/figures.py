"""The paper's figure groups (Figs. 4-15) from plain data, as PNG files (no Exudyn import).

One function per figure group; each takes plain data and an output path and returns the path.
Axes are in km/h, m, mm, kN and cycles/m (or Hz), with units in the labels; every figure has a
title and a legend that say what is plotted without the paper's text. Figures are drawn on a
:class:`matplotlib.figure.Figure` (Agg canvas), never through pyplot's global state.

Inputs
------
- **Force histories** (Figs. 4, 5, 10, 11): ``(x, force)`` pairs of one wheel, x the wheel
  position along the rail (m, increasing, shape (n,)), force its compressive contact force
  (N, shape (n,)). For spectra pass only the evaluation window of the run.
- **Run records** (Figs. 6-9, 12-15): a list of sweep run records (dicts), selected and
  sorted per case with :func:`postprocess.curves.select_curve`; failed runs are skipped and
  counted in the figure's footnote. Runs that are not steady are drawn with hollow markers
  and named in the legend and the footnote (:mod:`postprocess.steady_marks`).
- **Analytical speeds** for the grey bands are passed in km/h by the caller (e.g. from
  :func:`postprocess.peaks.series_from_estimate`), never computed here. A band is
  ``speed ± band_half_width_kmh``.

Figure data are drawn as given: no smoothing, and spectra use
:func:`postprocess.spectra.distance_spectrum` with the conventions stated there.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from slabtrack.models.units import kmh_to_ms
from slabtrack.postprocess.curves import SpeedCurve, parameter, select_curve
from slabtrack.postprocess.paper_reference import PEAK_SPEEDS_KMH
from slabtrack.postprocess.spectra import (
    AmplitudeSpectrum,
    distance_spectrum,
    distance_to_time,
    trim_to_whole_periods,
)
from slabtrack.postprocess.steady_marks import (
    clip_to_steady,
    legend_handles,
    mark_unsteady,
    plot_over_speed,
    steady_mask,
)

History = tuple[np.ndarray, np.ndarray]
"""One wheel's history: positions x (m, shape (n,)) and contact force (N, shape (n,))."""

POINTS = MappingProxyType({"pad": "over a pad", "mid": "mid-span between pads"})
"""Rail-deflection observation points: summary-field suffix -> legend text (paper-reading §5)."""

LINESTYLES = MappingProxyType({"pad": "-", "mid": "--", "lowpass": "-", "raw": ":"})
"""Line style per observation point (deflection) and per force variant."""

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
"""Colours of the curves of one figure, in order."""

DPI = 120
"""Resolution of the PNG files (dots per inch)."""


# -- helpers ----------------------------------------------------------------------------------

def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def _sci(value: float) -> str:
    """Compact scientific notation as the paper prints it: 6.5e8, 7.5e7."""
    mantissa, exponent = f"{value:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _speed_label(speed_kmh: float) -> str:
    return f"{speed_kmh:g} km/h"


def _lowpass_text(curves: Sequence[SpeedCurve]) -> str:
    """Legend text of the low-passed force, with the cutoff if the records carry it."""
    for curve in curves:
        for rec in curve.records:
            try:
                return f"low-passed ({float(parameter(rec, 'solver.lowpass_hz')):g} Hz)"
            except (KeyError, TypeError, ValueError):
                continue
    return "low-passed"


def _footnote(fig: Figure, curves: Sequence[SpeedCurve]) -> None:
    """The selected cases and their skipped failed runs, in a strip below the axes."""
    lines = []
    for c in curves:
        unsteady = [float(r["speed_kmh"]) for r, ok in zip(c.records, steady_mask(c.records))
                    if not ok]
        text = c.describe() + (f", {len(unsteady)} not steady (hollow: "
                               + ", ".join(f"{v:g}" for v in unsteady) + " km/h)"
                               if unsteady else "")
        # wrapped to the figure's width: 6.5 pt text is ~19 characters per inch
        lines += textwrap.wrap(text, width=max(40, int(18.5 * fig.get_figwidth())),
                               subsequent_indent="    ")
    height = (0.0135 * len(lines) + 0.015) * 7.5 / fig.get_figheight()
    fig.get_layout_engine().set(rect=(0.0, height, 1.0, 1.0 - height))
    fig.text(0.01, 0.005, "\n".join(lines), fontsize=6.5, va="bottom", ha="left",
             color="0.3")


def _outside_legend(ax: Axes) -> None:
    """Legend right of the axes, with the entry of the hollow (not-steady) markers if any;
    the y axis kept on the steady runs (:func:`postprocess.steady_marks.clip_to_steady`)."""
    clip_to_steady(ax)
    ax.legend(*legend_handles(ax), fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0)


def _speed_range(curves: Sequence[SpeedCurve]) -> tuple[float, float] | None:
    """Speed axis limits (km/h): the curves' speeds with a 2 % margin; None without data."""
    speeds = np.concatenate([c.speeds_kmh for c in curves if c.records] or [np.zeros(0)])
    if not speeds.size:
        return None
    margin = 0.02 * max(float(np.ptp(speeds)), 1.0)
    return float(speeds.min()) - margin, float(speeds.max()) + margin


def _bands(ax: Axes, speeds_kmh: Sequence[float], half_width_kmh: float,
           limits: tuple[float, float] | None, color: str | None = None,
           label_n: bool = True) -> None:
    """Grey bands speed ± half width; a dashed line at each speed in ``color`` if given.

    Bands wholly outside ``limits`` (the speed axis) are left out.
    """
    for n, s in enumerate(speeds_kmh, start=1):
        if limits is not None and not (limits[0] <= s + half_width_kmh
                                       and s - half_width_kmh <= limits[1]):
            continue
        ax.axvspan(s - half_width_kmh, s + half_width_kmh, color="0.6", alpha=0.25, lw=0,
                   zorder=0)
        if color is not None:
            ax.axvline(s, color=color, lw=0.8, ls="--", alpha=0.8, zorder=1)
        if label_n:
            text = ax.annotate(f"n={n}", (s, 1.0), xycoords=("data", "axes fraction"),
                               xytext=(0, -9), textcoords="offset points", ha="center",
                               fontsize=7, color="0.35")
            text.set_in_layout(False)


def _set_speed_axis(ax: Axes, limits: tuple[float, float] | None) -> None:
    if limits is not None:
        ax.set_xlim(*limits)


def _check_points(points: Sequence[str], force_kinds: Sequence[str]) -> None:
    for p in points:
        if p not in POINTS:
            raise ValueError(f"point {p!r}: one of {', '.join(POINTS)}")
    for k in force_kinds:
        if k not in ("raw", "lowpass"):
            raise ValueError(f"force kind {k!r}: 'raw' or 'lowpass'")
    if not points or not force_kinds:
        raise ValueError("at least one observation point and one force kind")


def _spectrum_panel(ax: Axes, spectra: Mapping[str, AmplitudeSpectrum], speed_kmh: float,
                    marks_wavelength_m: Sequence[float], max_wavenumber: float,
                    axis: str, log_amplitude: bool) -> None:
    """Amplitude (kN) against cycles/m (or Hz), wavelength marks as dotted lines."""
    scale = 1.0 if axis == "distance" else float(kmh_to_ms(speed_kmh))
    for i, (label, s) in enumerate(spectra.items()):
        shown = s if axis == "distance" else distance_to_time(s, speed_kmh)
        keep = shown.frequencies <= max_wavenumber * scale
        ax.plot(shown.frequencies[keep], shown.amplitudes[keep] / 1e3, lw=1.0,
                color=COLORS[i % len(COLORS)], label=label)
    unit = "cycles/m" if axis == "distance" else "Hz"
    for wl in marks_wavelength_m:
        f = scale / wl
        ax.axvline(f, color="k", ls=":", lw=0.8)
        text = ax.annotate(f"{wl:g} m\n({f:.3g} {unit})", (f, 1.0),
                           xycoords=("data", "axes fraction"), xytext=(3, -20),
                           textcoords="offset points", fontsize=7)
        text.set_in_layout(False)
    ax.set_xlim(0.0, max_wavenumber * scale)
    if log_amplitude:
        ax.set_yscale("log")
    ax.set_ylabel("amplitude (kN)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="center right")


def _spectrum_caption(window: str, remove_mean: bool, whole_period_m: float | None) -> str:
    trim = (f"; record cut to whole {whole_period_m:g} m periods" if whole_period_m else "")
    name = {"hann": "Hann"}.get(window, window)
    return (f"single-sided amplitude, {name} window (coherent gain corrected)\n"
            + ("mean removed" if remove_mean else "mean kept (0 bin = mean force)") + trim)


def _spectrum(history: History, window: str, remove_mean: bool,
              whole_period_m: float | None) -> AmplitudeSpectrum:
    x, force = history
    if whole_period_m:
        x, force = trim_to_whole_periods(x, force, whole_period_m)
    return distance_spectrum(x, force, window=window, remove_mean=remove_mean)


def _check_axis(axis: str) -> None:
    if axis not in ("distance", "time"):
        raise ValueError(f"axis = {axis!r}: 'distance' (cycles/m) or 'time' (Hz)")


# -- Fig. 4 and 5 -----------------------------------------------------------------------------

def fig4_force_histories(histories: Mapping[float, History], path: str | Path,
                         static_force_n: float | None = None, model: str = "sprung") -> Path:
    """Fig. 4: contact force against wheel position at several speeds, stacked panels.

    Parameters
    ----------
    histories : mapping of float to (numpy.ndarray, numpy.ndarray)
        ``speed_kmh -> (x, force)``: wheel position (m, shape (n,)) and contact force (N,
        shape (n,)); the paper shows 50, 120 and 300 km/h. One panel per speed, in
        increasing speed.
    path : str or Path
        Output PNG.
    static_force_n : float, optional
        Static wheel-rail force (N) drawn as a dashed line (85 347 N, paper-reading §3).
    model : str
        Model name for the title.

    Returns
    -------
    Path
        The written PNG.
    """
    if not histories:
        raise ValueError("no force history given")
    speeds = sorted(histories)
    fig = Figure(figsize=(8, 2.2 * len(speeds) + 1.0), layout="constrained")
    axes = fig.subplots(len(speeds), 1, sharex=True, squeeze=False)[:, 0]
    for ax, v in zip(axes, speeds):
        x, force = (np.asarray(a, dtype=float) for a in histories[v])
        ax.plot(x, force / 1e3, lw=0.8, color="tab:blue", label=f"dynamic, {_speed_label(v)}")
        if static_force_n is not None:
            ax.axhline(static_force_n / 1e3, color="k", ls="--", lw=0.8,
                       label=f"static {static_force_n / 1e3:.1f} kN")
        ax.set_ylabel("contact force (kN)")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("wheel position along the rail (m)")
    fig.suptitle(f"Fig. 4: wheel-rail contact force vs distance, {model} model", fontsize=10)
    return _save(fig, path)


def fig5_force_spectra(histories: Mapping[float, History], path: str | Path,
                       window: str = "hann", remove_mean: bool = True,
                       axis: str = "distance", max_wavenumber: float = 4.0,
                       marks_wavelength_m: Sequence[float] = (0.6, 6.0),
                       log_amplitude: bool = False, whole_period_m: float | None = 6.0,
                       model: str = "sprung") -> Path:
    """Fig. 5: contact-force spectra over distance at several speeds, stacked panels.

    Parameters
    ----------
    histories : mapping of float to (numpy.ndarray, numpy.ndarray)
        ``speed_kmh -> (x, force)`` as for :func:`fig4_force_histories`, evaluation window
        only.
    path : str or Path
        Output PNG.
    window : {"hann", "rectangular"}
        Spectral window (:func:`postprocess.spectra.distance_spectrum`).
    remove_mean : bool
        Remove the mean (static load) first.
    axis : {"distance", "time"}
        Frequency axis in cycles/m (default, as the paper) or in Hz (cycles/m × speed).
    max_wavenumber : float
        Upper end of the axis (cycles/m; × speed in Hz).
    marks_wavelength_m : sequence of float
        Wavelengths (m) marked at 1/λ: the 0.6 m pad spacing and the 6 m slab length.
    log_amplitude : bool
        Logarithmic amplitude axis (small components beside the pad-passing line).
    whole_period_m : float or None
        Cut each record to a whole number of these periods (m) first
        (:func:`postprocess.spectra.trim_to_whole_periods`); the default 6 m (one slab) puts
        the 1/6 and 1/0.6 cycles/m lines on bins, so their amplitudes carry no scalloping
        loss. None: use the whole record.
    model : str
        Model name for the title.

    Returns
    -------
    Path
        The written PNG.
    """
    _check_axis(axis)
    if not histories:
        raise ValueError("no force history given")
    speeds = sorted(histories)
    fig = Figure(figsize=(8, 2.2 * len(speeds) + 1.2), layout="constrained")
    axes = fig.subplots(len(speeds), 1, squeeze=False)[:, 0]
    for ax, v in zip(axes, speeds):
        s = _spectrum(histories[v], window, remove_mean, whole_period_m)
        _spectrum_panel(ax, {f"{_speed_label(v)} (resolution {s.resolution:.3g} cycles/m)": s},
                        v, marks_wavelength_m, max_wavenumber, axis, log_amplitude)
    axes[-1].set_xlabel("spatial frequency (cycles/m)" if axis == "distance"
                        else "frequency (Hz) = cycles/m × speed")
    fig.suptitle(f"Fig. 5: contact-force spectrum at several speeds, {model} model\n"
                 + _spectrum_caption(window, remove_mean, whole_period_m), fontsize=9)
    return _save(fig, path)


# -- Figs. 6-7 --------------------------------------------------------------------------------

def fig6_7_sprung_baseline(records: Sequence[Mapping[str, Any]], path: str | Path,
                           band_speeds_kmh: Sequence[float],
                           paper_peaks_kmh: Sequence[float] = PEAK_SPEEDS_KMH,
                           k_p: float = 6.0e7, k_s: float = 6.5e8, model: str = "sprung",
                           points: Sequence[str] = ("pad", "mid"),
                           force_kinds: Sequence[str] = ("raw", "lowpass"),
                           band_half_width_kmh: float = 5.0,
                           match: Mapping[str, Any] | None = None) -> Path:
    """Figs. 6-7: max rail deflection (mm) and max contact force (kN) vs speed, with statics.

    Parameters
    ----------
    records : sequence of mapping
        Sweep run records (:mod:`postprocess.curves`).
    path : str or Path
        Output PNG (two panels: deflection above, force below).
    band_speeds_kmh : sequence of float
        Analytical resonant speeds n·v_1 (km/h), Table 2, drawn as grey bands.
    paper_peaks_kmh : sequence of float
        The paper's peak speeds (km/h), §4 (108, 237, 343, 480), drawn as red dotted lines.
    k_p, k_s : float
        Case to select: pad stiffness (N/m) and bearing stiffness (N/m²).
    model : str
        ``"sprung"`` (the paper's Figs. 6-7) or ``"vehicle"``.
    points : sequence of {"pad", "mid"}
        Rail-deflection observation points to draw.
    force_kinds : sequence of {"raw", "lowpass"}
        Contact-force maxima to draw: raw and/or after the zero-phase low-pass.
    band_half_width_kmh : float
        Half width of each grey band (km/h).
    match : mapping, optional
        Further parameter filter, as in :func:`postprocess.curves.select_curve`.

    Returns
    -------
    Path
        The written PNG.
    """
    _check_points(points, force_kinds)
    curve = select_curve(records, model, k_p, k_s, match)
    v = curve.speeds_kmh
    steady = steady_mask(curve.records)
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    ax_d, ax_f = fig.subplots(2, 1, sharex=True)
    for i, p in enumerate(points):
        c = COLORS[i]
        plot_over_speed(ax_d, v, curve.field(f"max_rail_deflection_{p}_m") * 1e3, steady,
                        "-", color=c, label=f"dynamic, {POINTS[p]}", ms=2.5)
        ax_d.plot(v, curve.field(f"static_rail_deflection_{p}_m") * 1e3, "--", color=c,
                  label=f"static, {POINTS[p]}")
    lp = _lowpass_text([curve])
    for kind in force_kinds:
        name = "max_contact_force_lowpass_n" if kind == "lowpass" else "max_contact_force_n"
        plot_over_speed(ax_f, v, curve.field(name) / 1e3, steady, LINESTYLES[kind],
                        color="tab:blue" if kind == "lowpass" else "tab:gray",
                        label=f"dynamic, {lp if kind == 'lowpass' else 'raw'}", ms=2.5)
    ax_f.plot(v, curve.field("static_contact_force_n") / 1e3, "k--", label="static")
    limits = _speed_range([curve])
    for ax in (ax_d, ax_f):
        _bands(ax, band_speeds_kmh, band_half_width_kmh, limits, label_n=ax is ax_d)
        for j, s in enumerate(paper_peaks_kmh):
            ax.axvline(s, color="tab:red", ls=":", lw=1.0,
                       label="paper's peak speeds (§4)" if j == 0 else None)
        ax.grid(True, lw=0.3)
        _outside_legend(ax)
    _set_speed_axis(ax_f, limits)
    ax_d.set_ylabel("max rail deflection (mm)")
    ax_f.set_ylabel("max contact force (kN)")
    ax_f.set_xlabel("speed (km/h)")
    ax_d.set_title(f"Figs. 6-7: {model} model, k_p = {_sci(k_p)} N/m, k_s = {_sci(k_s)} N/m²; "
                   f"grey: n·v_1 (Eq. 22) ± {band_half_width_kmh:g} km/h", fontsize=9)
    _footnote(fig, [curve])
    return _save(fig, path)


# -- impact-factor figures (Figs. 8-9, 12-13, 14-15) --------------------------------------------

def _impact_figure(curves: Sequence[tuple[str, SpeedCurve]],
                   bands: Sequence[tuple[Sequence[float], str | None]], path: str | Path,
                   title: str, points: Sequence[str], force_kinds: Sequence[str],
                   band_half_width_kmh: float) -> Path:
    """Two panels of impact factors (Eq. 23) vs speed: rail deflection above, force below."""
    _check_points(points, force_kinds)
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    ax_d, ax_f = fig.subplots(2, 1, sharex=True)
    lp = _lowpass_text([c for _, c in curves])
    for i, (label, curve) in enumerate(curves):
        color = COLORS[i % len(COLORS)]
        v = curve.speeds_kmh
        steady = steady_mask(curve.records)
        for p in points:
            plot_over_speed(ax_d, v, curve.field(f"impact_rail_deflection_{p}"), steady,
                            LINESTYLES[p], color=color, label=f"{label}, {POINTS[p]}", ms=2.0)
        for kind in force_kinds:
            name = "impact_contact_force_lowpass" if kind == "lowpass" else \
                "impact_contact_force"
            plot_over_speed(ax_f, v, curve.field(name), steady, LINESTYLES[kind], color=color,
                            label=f"{label}, {lp if kind == 'lowpass' else 'raw'}", ms=2.0)
    limits = _speed_range([c for _, c in curves])
    for ax in (ax_d, ax_f):
        for j, (speeds, color) in enumerate(bands):
            _bands(ax, speeds, band_half_width_kmh, limits, color,
                   label_n=(ax is ax_d and j == 0))
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(True, lw=0.3)
        _outside_legend(ax)
    _set_speed_axis(ax_f, limits)
    ax_d.set_ylabel("impact factor of rail deflection (-)")
    ax_f.set_ylabel("impact factor of contact force (-)")
    ax_f.set_xlabel("speed (km/h)")
    ax_d.set_title(title + f"\nimpact factor I = (R_d − R_s)/R_s (Eq. 23); grey: n·v_1 "
                   f"(Eq. 22) ± {band_half_width_kmh:g} km/h", fontsize=9)
    _footnote(fig, [c for _, c in curves])
    return _save(fig, path)


STIFFNESS_FIGURES = MappingProxyType({
    "k_p": ("Figs. 8-9", "rail pad stiffness", "N/m", "k_s", "N/m²"),
    "k_s": ("Figs. 12-13", "slab bearing stiffness", "N/m²", "k_p", "N/m")})
"""The stiffness studies of the paper: varied parameter -> (figures, what it is, its unit, the
parameter held fixed, that one's unit)."""


def fig_impact_stiffness(records: Sequence[Mapping[str, Any]], path: str | Path,
                         parameter: str, values: Sequence[float], fixed: float,
                         band_speeds_kmh: Mapping[float, Sequence[float]] | Sequence[float],
                         model: str = "sprung", points: Sequence[str] = ("pad", "mid"),
                         force_kinds: Sequence[str] = ("raw", "lowpass"),
                         band_half_width_kmh: float = 5.0,
                         match: Mapping[str, Any] | None = None) -> Path:
    """Figs. 8-9 (``parameter="k_p"``) and 12-13 (``"k_s"``): impact factors (Eq. 23) of rail
    deflection and contact force vs speed, one curve per stiffness value.

    Parameters
    ----------
    records : sequence of mapping
        Sweep run records (:mod:`postprocess.curves`).
    path : str or Path
        Output PNG.
    parameter : {"k_p", "k_s"}
        The varied stiffness: the pad's k_p (N/m, Figs. 8-9) or the bearing's k_s (N/m²,
        Figs. 12-13); the other one is held at ``fixed``.
    values : sequence of float
        The varied stiffness's values, one curve each.
    fixed : float
        The other stiffness, the same for every curve.
    band_speeds_kmh : mapping of float to sequence of float, or sequence of float
        n·v_1 of Eq. (22) (km/h) as grey bands. A mapping ``value -> speeds`` gives each curve
        its own bands with a dashed line in the curve's colour (Eq. (22) depends on k_p; a value
        missing from the mapping gets no band); a sequence gives one set of bands for all curves
        (Eq. (22) does not depend on k_s).
    model : str
        ``"sprung"`` (the paper) or ``"vehicle"``.
    points, force_kinds, band_half_width_kmh, match
        As in :func:`fig6_7_sprung_baseline`.

    Returns
    -------
    Path
        The written PNG.

    Examples
    --------
    >>> fig_impact_stiffness(records, "fig12_13.png", "k_s", (6.5e8, 6.5e7, 6.5e6), 6.0e7,
    ...                      [115.8 * n for n in range(1, 5)])  # doctest: +SKIP
    """
    if parameter not in STIFFNESS_FIGURES:
        raise ValueError(f"parameter = {parameter!r}: one of {', '.join(STIFFNESS_FIGURES)}")
    figs, what, unit, other, other_unit = STIFFNESS_FIGURES[parameter]

    def stiffnesses(value: float) -> tuple[float, float]:  # (k_p, k_s) of a curve
        return (value, fixed) if parameter == "k_p" else (fixed, value)

    curves = [(f"{parameter} = {_sci(v)} {unit}",
               select_curve(records, model, *stiffnesses(v), match)) for v in values]
    if isinstance(band_speeds_kmh, Mapping):
        bands = [(speeds, COLORS[i % len(COLORS)]) for i, v in enumerate(values)
                 for key, speeds in band_speeds_kmh.items() if abs(key - v) <= 1e-9 * abs(v)]
    else:
        bands = [(band_speeds_kmh, None)]
    return _impact_figure(curves, bands, path,
                          f"{figs}: {what} {parameter}, {model} model, "
                          f"{other} = {_sci(fixed)} {other_unit}", points, force_kinds,
                          band_half_width_kmh)


ENGINE_FIELDS = MappingProxyType({
    "impact_rail_deflection_pad": "impact factor, rail over a pad (-)",
    "impact_contact_force_lowpass": "impact factor, contact force (low-passed) (-)"})
"""Rows of :func:`fig_engines_ks`: summary field -> y-axis label."""

PERIODIC_NO_VALUE_GID = "periodic no value"
"""``gid`` of the crosses of :func:`fig_engines_ks` at speeds where the periodic engine gives
no value (resonant or undecided)."""


def fig_engines_ks(records: Sequence[Mapping[str, Any]], path: str | Path,
                   k_s_values: Sequence[float] = (6.5e8, 6.5e7, 6.5e6), k_p: float = 6.0e7,
                   model: str = "sprung", match: Mapping[str, Any] | None = None) -> Path:
    """Beyond the paper: impact factor over speed from both engines, one column per k_s
    (the Exudyn runs alone, and the title says so, where no record has the periodic engine's
    cross-check).

    Exudyn runs are markers (filled where steady, hollow where not,
    :mod:`postprocess.steady_marks`); the periodic engine's value of the same case
    (``record["periodic"]``, :mod:`postprocess.cross_check`) is a line through its bounded
    values, broken where it is resonant or undecided, which are marked by crosses at the
    bottom of the panel. Rows: rail deflection over a pad, low-passed contact force.
    """

    from slabtrack.postprocess.cross_check import periodic_state, periodic_value

    curves = [select_curve(records, model, k_p, ks, match) for ks in k_s_values]
    fig = Figure(figsize=(15, 7.5), layout="constrained")
    axes = fig.subplots(len(ENGINE_FIELDS), len(curves), sharex=True, squeeze=False)
    limits = _speed_range(curves)
    # one label for the crosses of every panel: 'critical' named only where a run is
    no_value = ("periodic engine resonant,\ncritical or undecided (no value)"
                if any(periodic_state(r) == "critical" for c in curves for r in c.records)
                else "periodic engine resonant\nor undecided (no value)")
    for j, (ks, curve) in enumerate(zip(k_s_values, curves)):
        v = curve.speeds_kmh
        states = [periodic_state(r) for r in curve.records]
        for i, (field, ylabel) in enumerate(ENGINE_FIELDS.items()):
            ax = axes[i, j]
            values, steady = curve.field(field), steady_mask(curve.records)
            ax.plot(v[steady], values[steady], "o", ms=3.5, color="tab:blue",
                    label="Exudyn run (time domain),\nsteady")
            mark_unsteady(ax, v, values, steady, color="tab:blue", ms=6.0)
            periodic = np.array([periodic_value(r, field) if s == "bounded" else np.nan
                                 for r, s in zip(curve.records, states)], dtype=float)
            if np.isfinite(periodic).any():
                ax.plot(v, periodic, "-", color="tab:red", lw=1.2, gid="periodic",
                        label="periodic engine,\nbounded steady state")
            missing = [s for s, st in zip(v, states)
                       if st in ("resonant", "critical", "undecided")]
            if missing:
                ax.plot(missing, [0.02] * len(missing), "x", color="tab:red", ms=5,
                        transform=ax.get_xaxis_transform(), gid=PERIODIC_NO_VALUE_GID,
                        label=no_value)
            ax.axhline(0.0, color="k", lw=0.5)
            ax.grid(True, lw=0.3)
            clip_to_steady(ax, keep=("periodic",))
            if j == 0:
                ax.set_ylabel(ylabel)
            if i == 0:
                ax.set_title(f"k_s = {_sci(ks)} N/m²", fontsize=9)
        _set_speed_axis(axes[-1, j], limits)
        axes[-1, j].set_xlabel("speed (km/h)")
    handles: dict[str, Any] = {}
    for ax in axes.flat:
        for h, label in zip(*legend_handles(ax)):
            handles.setdefault(label, h)
    # the legend lists only what is drawn; without the cross-check the title says so
    both = any("periodic engine" in label for label in handles)
    engines = "both engines" if both else "Exudyn runs only"
    fig.legend(list(handles.values()), list(handles), loc="outside right upper", fontsize=7)
    fig.suptitle(f"Beyond the paper: {engines}, {model} model, k_p = {_sci(k_p)} N/m; "
                 "impact factor I = (R_d − R_s)/R_s (Eq. 23)"
                 + ("" if both else "\n(no periodic-engine cross-check in these runs)"),
                 fontsize=10)
    _footnote(fig, curves)
    return _save(fig, path)


def fig14_15_impact_models(records: Sequence[Mapping[str, Any]], path: str | Path,
                           band_speeds_kmh: Sequence[float], k_p: float = 6.0e7,
                           k_s: float = 6.5e8, models: Sequence[str] = ("sprung", "vehicle"),
                           points: Sequence[str] = ("pad", "mid"),
                           force_kinds: Sequence[str] = ("raw", "lowpass"),
                           band_half_width_kmh: float = 5.0,
                           match: Mapping[str, Any] | None = None) -> Path:
    """Figs. 14-15: impact factors of rail deflection and contact force, vehicle vs sprung mass.

    Parameters
    ----------
    records : sequence of mapping
        Sweep run records (:mod:`postprocess.curves`).
    path : str or Path
        Output PNG.
    band_speeds_kmh : sequence of float
        n·v_1 (km/h) for k_p: grey bands.
    k_p, k_s : float
        Case of all curves: pad stiffness (N/m) and bearing stiffness (N/m²).
    models : sequence of str
        Models, one curve each (``"sprung"``, ``"vehicle"``). For the vehicle the records'
        contact force is the one its summary reports (the maximum over its wheels).
    points, force_kinds, band_half_width_kmh, match
        As in :func:`fig_impact_stiffness`.

    Returns
    -------
    Path
        The written PNG.
    """
    names = {"sprung": "sprung mass (Eq. 19)", "vehicle": "vehicle"}
    curves = [(names.get(m, m), select_curve(records, m, k_p, k_s, match)) for m in models]
    return _impact_figure(curves, [(band_speeds_kmh, None)], path,
                          f"Figs. 14-15: vehicle vs sprung mass, k_p = {_sci(k_p)} N/m, "
                          f"k_s = {_sci(k_s)} N/m²", points, force_kinds, band_half_width_kmh)


# -- Figs. 10-11 ------------------------------------------------------------------------------

def fig10_11_spectra_ks(histories: Mapping[float, Mapping[float, History]], path: str | Path,
                        window: str = "hann", remove_mean: bool = True,
                        axis: str = "distance", max_wavenumber: float = 4.0,
                        marks_wavelength_m: Sequence[float] = (0.6, 6.0),
                        log_amplitude: bool = False, whole_period_m: float | None = 6.0,
                       model: str = "sprung") -> Path:
    """Figs. 10-11: contact-force spectra at 120 and 200 km/h for three k_s, one panel per speed.

    Parameters
    ----------
    histories : mapping of float to mapping of float to (numpy.ndarray, numpy.ndarray)
        ``speed_kmh -> {k_s -> (x, force)}``: wheel position (m) and contact force (N) of
        one wheel in the evaluation window, for each bearing stiffness k_s (N/m²).
    path : str or Path
        Output PNG.
    window, remove_mean, axis, max_wavenumber, marks_wavelength_m, log_amplitude,
    whole_period_m, model
        As in :func:`fig5_force_spectra`.

    Returns
    -------
    Path
        The written PNG.
    """
    _check_axis(axis)
    if not histories:
        raise ValueError("no force history given")
    speeds = sorted(histories)
    fig = Figure(figsize=(8, 2.8 * len(speeds) + 1.2), layout="constrained")
    axes = fig.subplots(len(speeds), 1, squeeze=False)[:, 0]
    for ax, v in zip(axes, speeds):
        spectra = {f"k_s = {_sci(ks)} N/m²": _spectrum(h, window, remove_mean, whole_period_m)
                   for ks, h in sorted(histories[v].items(), reverse=True)}
        _spectrum_panel(ax, spectra, v, marks_wavelength_m, max_wavenumber, axis,
                        log_amplitude)
        ax.set_title(_speed_label(v), fontsize=9)
    axes[-1].set_xlabel("spatial frequency (cycles/m)" if axis == "distance"
                        else "frequency (Hz) = cycles/m × speed")
    fig.suptitle(f"Figs. 10-11: contact-force spectrum for three slab bearing stiffnesses, "
                 f"{model} model\n" + _spectrum_caption(window, remove_mean, whole_period_m),
                 fontsize=9)
    return _save(fig, path)
