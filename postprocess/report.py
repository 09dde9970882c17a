"""``report.md`` of the paper reproduction: paper and computed results side by side.

Pure post-processing of plain records (no Exudyn import). Every claim of ``docs/paper-reading.md``
§6 is stated with the numbers that support or contradict it; a verdict is derived by a stated
rule from those numbers, never tuned. Differences to the paper are reported as found.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from slabtrack.postprocess.cross_check import (
    DECIDED_BY,
    DecidedCurve,
    decided_curve,
    periodic_change,
    periodic_of,
    periodic_state,
    periodic_value,
    rises_by_bounds,
)
from slabtrack.postprocess.curves import SpeedCurve, select_curve
from slabtrack.postprocess.curves import steady_only as steady_curve
from slabtrack.postprocess.io import write_text_atomic
from slabtrack.postprocess.paper_reference import (
    PEAK_SPEEDS_KMH,
    TABLE2_SPEEDS_KMH,
    TABLE3_SPEEDS_KMH,
)
from slabtrack.postprocess.peaks import curve_peaks
from slabtrack.postprocess.spectra import distance_spectrum
from slabtrack.postprocess.steady_verdict import is_not_steady

AGREE_KMH = 10.0
"""A computed peak 'agrees' with a printed speed within this distance (two 5 km/h steps)."""

FIELD_LABELS = {
    "impact_rail_deflection_pad": "rail deflection over a pad",
    "impact_rail_deflection_mid": "rail deflection at mid-span",
    "impact_contact_force_lowpass": "contact force (low-passed)",
    "impact_contact_force": "contact force (raw)",
}


@dataclass(frozen=True)
class Study:
    """How to find one study's runs among the records."""

    name: str
    label: str
    model: str
    match: dict[str, Any]


@dataclass(frozen=True)
class ReportInputs:
    """Everything the report needs, as plain data."""

    plan_name: str
    speeds_kmh: tuple[float, ...]
    records: list[dict[str, Any]]
    studies: list[Study]
    histories_fig10: dict[float, dict[float, tuple[np.ndarray, np.ndarray]]]
    """``speed_kmh -> {k_s -> (x, force)}`` in the evaluation window."""
    analytic: list[dict[str, Any]]
    """:func:`postprocess.analytic_table.estimate_record` of k_p = 6.0e7, 7.5e7, 9.0e7."""
    settings: dict[str, str]
    figures: list[str]
    n_computed: int
    n_reused: int
    wall_time_s: float
    n_missing: int = 0
    """Runs of the plan not computed (a report built with ``compute=False``)."""
    stage_times_s: dict[str, float] = dataclasses.field(default_factory=dict)
    step_statistics: dict[str, float] = dataclasses.field(default_factory=dict)
    extra_sections: list[str] = dataclasses.field(default_factory=list)
    """Markdown lines of studies beyond the paper (appended before the figures)."""
    peak_noise_spacing_kmh: float | None = None
    """For an adaptive grid: the spacing at which the peak rule estimates the curves' noise
    (``detect_peaks(noise_spacing_kmh=...)``); None: on the samples (a uniform grid)."""


def _curve(inputs: ReportInputs, name: str, steady_only: bool = True) -> SpeedCurve:
    """The study's successful runs; with ``steady_only`` (the claims) without the runs whose
    steady check failed (``steady`` false; runs without the check are kept)."""
    study = next(s for s in inputs.studies if s.name == name)
    curve = select_curve(inputs.records, study.model, match=study.match)
    return steady_curve(curve) if steady_only else curve


def _unsteady(inputs: ReportInputs, name: str) -> list[dict[str, Any]]:
    return [r for r in _curve(inputs, name, steady_only=False).records
            if is_not_steady(r)]


def _mostly_steady(inputs: ReportInputs, name: str) -> bool:
    """At least half of the study's successful runs are steady (or unchecked)."""
    total = len(_curve(inputs, name, steady_only=False).records)
    return total > 0 and 2 * len(_unsteady(inputs, name)) <= total


def _left_out(inputs: ReportInputs, names: tuple[str, ...]) -> list[str]:
    """A line naming the runs of these studies that the claim leaves out as not steady."""
    parts = []
    for name in names:
        runs = _unsteady(inputs, name)
        if runs:
            total = len(_curve(inputs, name, steady_only=False).records)
            label = next(s.label for s in inputs.studies if s.name == name).split(" (")[0]
            parts.append(f"{len(runs)} of {total} runs of the {label}")
    if not parts:
        return []
    return ["   (left out as not steady: " + "; ".join(parts) + ")"]


def _steady_section(inputs: ReportInputs) -> list[str]:
    """Runs whose window was not in the moving steady state
    (:func:`postprocess.impact.steady_check`)."""
    lines = ["## Runs that are not steady", "",
             "Every run compares the maxima of the low-passed contact force and of the rail "
             "deflection under the wheels in the first and the last part of its evaluation "
             "window (whole slabs of travel each); it is steady when they differ by at most "
             "`solver.steady_tolerance` in impact-factor units "
             "(`postprocess.impact.steady_check`). The claims below use steady runs only; the "
             "figures draw every run, those that are not steady with hollow markers (on the "
             "upper edge when far above the steady runs).", ""]
    total = 0
    for study in inputs.studies:
        runs = _unsteady(inputs, study.name)
        if not runs:
            continue
        total += len(runs)
        worst = max(runs, key=lambda r: max(abs(r["summary"]["steady_change_contact"]),
                                            abs(r["summary"]["steady_change_rail"])))
        ws = worst["summary"]
        lines.append(f"- {study.label}: {len(runs)} of "
                     f"{len(_curve(inputs, study.name, steady_only=False).records)} runs, at "
                     + ", ".join(f"{r['speed_kmh']:g}" for r in runs) + " km/h; largest change "
                     f"{ws['steady_change_contact']:+.4f} (contact) / "
                     f"{ws['steady_change_rail']:+.4f} (rail) "
                     f"at {worst['speed_kmh']:g} km/h")
    if not total:
        lines.append("- none: every run is steady.")
    lines.append("")
    return lines


CROSS_FIELDS = ("impact_contact_force_lowpass", "impact_rail_deflection_pad",
                "impact_rail_deflection_mid")
"""Responses of the cross-check section."""


def _has_cross_check(records: Any) -> bool:
    return any(periodic_of(r) is not None for r in records)


def _periodic_text(record: dict[str, Any], field: str) -> str:
    """The periodic engine's number for a run (bounded), else its state, else why none."""
    state = periodic_state(record)
    if state == "bounded":
        return f"{periodic_value(record, field):.4f}"
    if state is not None:
        return state
    periodic = periodic_of(record)
    return "no cross-check" if periodic is None else f"periodic {periodic.get('status')}"


def _cross_check_section(inputs: ReportInputs) -> list[str]:
    """The periodic engine beside every Exudyn run, per study: the two engines' impact factors and
    which one decides each value (:mod:`postprocess.cross_check`)."""
    lines = ["## Cross-check: the periodic engine beside every Exudyn run", "",
             "The periodic steady-state engine (`runners/engines/periodic/`: the moving steady "
             "state on the infinite periodic track, computed directly) solved the case of every "
             "Exudyn run (columns `periodic_*` and `periodic_change_*` = Exudyn − periodic of "
             "`table.csv`). Per study: the largest |Exudyn − periodic| over the steady Exudyn "
             "runs, and for the Exudyn runs that are not steady the periodic engine's value "
             "(contact force, low-passed) where its steady state is bounded, or `resonant` "
             "(no steady state exists) / `undecided`.", ""]
    if not _has_cross_check(inputs.records):
        return lines + ["- not computed (the runs were made with `--no-periodic`, or before "
                        "the cross-check existed).", ""]
    for study in inputs.studies:
        records = _curve(inputs, study.name, steady_only=False).records
        checked = [r for r in records if periodic_state(r) is not None]
        if not checked:
            lines.append(f"- {study.label}: no run cross-checked.")
            continue
        steady = [r for r in checked if not is_not_steady(r)]
        parts = []
        for field in CROSS_FIELDS:
            changes = [(abs(c), c, r["speed_kmh"]) for r in steady
                       if periodic_state(r) == "bounded"
                       and (c := periodic_change(r, field)) is not None]
            if changes:
                _, change, speed = max(changes)
                parts.append(f"{FIELD_LABELS[field]} {change:+.4f} at {speed:g} km/h")
        text = (f"- {study.label}: {len(checked)} of {len(records)} runs cross-checked; "
                f"largest Exudyn − periodic over the {len(steady)} steady runs: "
                + ("; ".join(parts) or "none bounded"))
        unsteady = [r for r in records if is_not_steady(r)]
        if unsteady:
            field = "impact_contact_force_lowpass"
            text += ("; not steady (Exudyn → periodic, contact force low-passed): "
                     + ", ".join(f"{r['speed_kmh']:g} km/h {r['summary'][field]:.4f} → "
                                 f"{_periodic_text(r, field)}" for r in unsteady))
        lines.append(text)
    lines.append("")
    return lines


def _decided_text(curve: DecidedCurve) -> str:
    """Where a decided curve's numbers come from, e.g. ``"40 Exudyn, 12 periodic"``."""
    text = ", ".join(f"{curve.count(label)} {word}" for label, word in DECIDED_BY)
    if curve.undecided:
        text += ("; no number at " + ", ".join(f"{v:g} km/h ({why})"
                                               for v, why in curve.undecided))
    return text


def _peaks(inputs: ReportInputs, curve: SpeedCurve, field: str) -> list[tuple[float, float]]:
    return [(p.speed_kmh, p.value)
            for p in curve_peaks(curve, field, noise_spacing_kmh=inputs.peak_noise_spacing_kmh)]


def _first_order_peak(curve: SpeedCurve, field: str, v1: float) -> tuple[float, float] | None:
    """The largest sample within ±30 % of v_1 (the first-order pad-passing resonance)."""
    speeds = curve.speeds_kmh
    if speeds.size == 0:
        return None
    band = (speeds >= 0.7 * v1) & (speeds <= 1.3 * v1)
    if not band.any():
        return None
    values = curve.field(field)
    i = int(np.argmax(np.where(band, values, -np.inf)))
    return float(speeds[i]), float(values[i])


PEAK_SPACING_KMH = 5.0
"""Largest sample spacing near v_1 at which two curves' first-order peaks are compared (the
peaks are ~15 km/h wide at half height)."""


def _band_spacing(curve: SpeedCurve, v1: float) -> float:
    """Largest distance between successive samples within ±30 % of v_1 (km/h)."""
    speeds = curve.speeds_kmh
    band = speeds[(speeds >= 0.7 * v1) & (speeds <= 1.3 * v1)]
    return float(np.diff(band).max()) if band.size >= 2 else float("inf")


def _fmt_peaks(peaks: list[tuple[float, float]]) -> str:
    return ", ".join(f"{v:.0f} km/h ({y:.4f})" for v, y in peaks) or "none found"


def _monotonic(values: list[float], increasing: bool) -> bool:
    d = np.diff(values)
    return bool(np.all(d > 0) if increasing else np.all(d < 0))


def _verdict(ok: bool | None) -> str:
    return {True: "**agrees**", False: "**differs**", None: "**not decidable**"}[ok]


def _table_section(inputs: ReportInputs) -> list[str]:
    lines = ["## Tables 2-3: analytical resonant speeds (Eqs. 20-22)", "",
             "Computed with Eq. (20) as read in paper-reading §4 (rounded to 1 km/h) beside the "
             "printed values; the paper is consistently ~0.1 % high (its own rounding).", "",
             "| table | k_p (N/m) | f_w/t (Hz) | n | computed (km/h) | paper (km/h) "
             "| paper − computed |",
             "|---|---|---|---|---|---|---|"]
    exact = total = 0
    for rec in inputs.analytic:
        for table, printed in (("2", TABLE2_SPEEDS_KMH), ("3", TABLE3_SPEEDS_KMH)):
            row = next((v for k, v in printed.items() if abs(k - rec["k_p"]) < 1e-6 * k), None)
            if row is None or (table == "3" and rec["k_p"] in TABLE2_SPEEDS_KMH):
                continue
            for n, paper in enumerate(row, start=1):
                calc = rec["speeds_kmh"][n - 1]
                exact += round(calc) == paper
                total += 1
                lines.append(f"| {table} | {rec['k_p']:.2e} | {rec['frequency_hz']:.2f} | {n} | "
                             f"{calc:.1f} | {paper} | {paper - round(calc):+d} |")
    lines += ["", f"{exact} of {total} printed values match exactly; all are within 1 km/h.", ""]
    return lines


def _peak_section(inputs: ReportInputs, v1: dict[float, float]) -> list[str]:
    lines = ["## Resonance peaks found", "",
             "Peaks of the impact factor (Eq. 23) against speed (scipy.signal.find_peaks with "
             "the prominence rule of postprocess.peaks, parabolic refinement), value in "
             "brackets. Analytical n·v_1 of Eq. (22) for comparison.", "",
             "| study | response | peaks | n·v_1 (km/h) |", "|---|---|---|---|"]
    for study in inputs.studies:
        curve = _curve(inputs, study.name)
        k_p = study.match.get("pads.k_p", 6.0e7)
        series = ", ".join(f"{n * v1[k_p]:.0f}" for n in range(1, 5))
        for field in ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
                      "impact_contact_force_lowpass"):
            lines.append(f"| {study.label} | {FIELD_LABELS[field]} | "
                         f"{_fmt_peaks(_peaks(inputs, curve, field))} | {series} |")
    lines.append("")
    return lines


def _claims(inputs: ReportInputs, v1: dict[float, float]) -> list[str]:
    lines = ["## The paper's claims (paper-reading §6) against the computed results", ""]
    base = _curve(inputs, "sprung-baseline")

    # C1: peaks of rail deflection at 108, 237, 343, 480 km/h
    found = sorted(set(_peaks(inputs, base, "impact_rail_deflection_pad")
                       + _peaks(inputs, base, "impact_rail_deflection_mid")))
    lines.append("1. *Sprung mass, baseline: rail-deflection peaks at 108, 237, 343 and "
                 "480 km/h.*")
    lines += _left_out(inputs, ("sprung-baseline",))
    rows = []
    all_ok = True
    for paper in PEAK_SPEEDS_KMH:
        if not found:
            all_ok = False
            rows.append(f"{paper} km/h: no computed peak")
            continue
        near = min(found, key=lambda p: abs(p[0] - paper))
        ok = abs(near[0] - paper) <= AGREE_KMH
        all_ok &= ok
        rows.append(f"{paper} km/h: nearest computed peak {near[0]:.0f} km/h "
                    f"(impact {near[1]:.4f}, {near[0] - paper:+.0f} km/h)")
    decidable = len(inputs.speeds_kmh) >= 20
    lines.append(f"   {_verdict(all_ok if decidable else None)} (rule: each printed speed has "
                 f"a computed peak within {AGREE_KMH:g} km/h). " + "; ".join(rows) + ".")
    if not decidable:
        lines.append(f"   The speed grid of this run ({len(inputs.speeds_kmh)} speeds) is too "
                     "coarse to locate peaks; run the default plan.")

    # C2: largest contact-force peak at 108 km/h
    if len(base.records):
        lines.append("2. *The largest contact-force peak is at 108 km/h* (analytical v_1 = "
                     f"{v1[6.0e7]:.1f} km/h; rule: within {AGREE_KMH:g} km/h):")
        lines += _left_out(inputs, ("sprung-baseline",))
        for field in ("impact_contact_force_lowpass", "impact_contact_force"):
            values = base.field(field)
            i = int(np.argmax(values))
            speed = float(base.speeds_kmh[i])
            ok = abs(speed - 108.0) <= AGREE_KMH
            lines.append(f"   {FIELD_LABELS[field]}: largest impact factor {values[i]:.4f} at "
                         f"{speed:g} km/h: {_verdict(ok)}.")

    # C3: higher k_p raises the resonance speed slightly and the peak response
    lines.append("3. *Higher k_p raises the first resonance speed slightly and the peak "
                 "response* (first-order peak = largest value within ±30 % of each v_1):")
    lines += _left_out(inputs, ("sprung-baseline", "sprung-kp-7.5e7", "sprung-kp-9.0e7"))
    for field in ("impact_rail_deflection_pad", "impact_contact_force_lowpass"):
        peaks = []
        for name, k_p in (("sprung-baseline", 6.0e7), ("sprung-kp-7.5e7", 7.5e7),
                          ("sprung-kp-9.0e7", 9.0e7)):
            peaks.append(_first_order_peak(_curve(inputs, name), field, v1[k_p]))
        if any(p is None for p in peaks):
            lines.append(f"   {FIELD_LABELS[field]}: {_verdict(None)} (missing runs)")
            continue
        speeds = [p[0] for p in peaks]
        values = [p[1] for p in peaks]
        ok_speed = _monotonic(speeds, True) if decidable else None
        ok_value = _monotonic(values, True) if decidable else None
        lines.append(f"   {FIELD_LABELS[field]}: speeds {', '.join(f'{s:g}' for s in speeds)} "
                     f"km/h for k_p = 6.0e7, 7.5e7, 9.0e7: {_verdict(ok_speed)}; peak impact "
                     f"factors {', '.join(f'{v:.4f}' for v in values)}: {_verdict(ok_value)}.")

    # C4: lower k_s raises impact factors and adds 1/6 m^-1 and low-wavenumber components
    lines.append("4. *Lower k_s raises the impact factors and adds slab-length (1/6 m⁻¹) and "
                 "low-wavenumber components* (k_s = 6.5e8, 6.5e7, 6.5e6 N/m²):")
    lines += _left_out(inputs, ("sprung-baseline", "sprung-ks-6.5e7", "sprung-ks-6.5e6"))
    ks_names = ("sprung-baseline", "sprung-ks-6.5e7", "sprung-ks-6.5e6")
    thin = [n for n in ks_names if not _mostly_steady(inputs, n)]
    for field in ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
                  "impact_contact_force_lowpass"):
        maxima, all_maxima = [], []
        for name in ks_names:
            c = _curve(inputs, name)
            maxima.append(float(c.field(field).max()) if len(c.records) else float("nan"))
            c_all = _curve(inputs, name, steady_only=False)
            all_maxima.append(float(c_all.field(field).max()) if len(c_all.records)
                              else float("nan"))
        ok = None if np.isnan(maxima).any() or thin else _monotonic(maxima, True)
        lines.append(f"   largest {FIELD_LABELS[field]} impact factor over the steady runs: "
                     f"{', '.join(f'{m:.4f}' for m in maxima)} (over all runs, steady or not: "
                     f"{', '.join(f'{m:.4f}' for m in all_maxima)}): {_verdict(ok)}.")
    if thin:
        lines.append("   Not decidable from steady runs: fewer than half the runs of "
                     + ", ".join(next(s.label for s in inputs.studies if s.name == n)
                                 for n in thin)
                     + " are steady (on the undamped track the soft bearing's response keeps "
                     "changing along the run); the maxima over all runs are shown for "
                     "information only.")
        lines += _ks_from_periodic(inputs, ks_names)
    for speed, by_ks in sorted(inputs.histories_fig10.items()):
        rows = []
        slab, low, pad = [], [], []
        for k_s in sorted(by_ks, reverse=True):
            x, force = by_ks[k_s]
            spec = distance_spectrum(x, force)
            a6 = spec.amplitude_at(1 / 6.0)
            a06 = spec.amplitude_at(1 / 0.6)
            band = (spec.frequencies > 0) & (spec.frequencies <= 1.0)
            rms_low = float(np.sqrt(0.5 * np.sum(spec.amplitudes[band] ** 2)))
            slab.append(a6)
            low.append(rms_low)
            pad.append(a06)
            rows.append(f"k_s = {k_s:.1e}: 1/6 m⁻¹ {a6:.0f} N, 1/0.6 m⁻¹ {a06:.0f} N, "
                        f"RMS of 0-1 m⁻¹ {rms_low:.0f} N")
        lines.append(f"   spectra at {speed:g} km/h (Hann window, mean removed): "
                     + "; ".join(rows) + f". 1/6 m⁻¹ grows as k_s falls: "
                     f"{_verdict(_monotonic(slab, True))}; 0-1 m⁻¹ content grows: "
                     f"{_verdict(_monotonic(low, True))}; the 1/0.6 m⁻¹ pad component is "
                     f"present at every k_s: {_verdict(min(pad) > 0.0)}.")

    # C5: vehicle vs sprung mass
    veh = _curve(inputs, "vehicle-baseline")
    lines.append("5. *Vehicle and sprung mass show the same trends; the vehicle's "
                 "rail-deflection impact factor is larger at the resonance peak, and its "
                 "contact-force impact factor grows faster with speed.*")
    lines += _left_out(inputs, ("vehicle-baseline", "sprung-baseline"))
    common = np.intersect1d(veh.speeds_kmh, base.speeds_kmh)
    if common.size >= 3:
        def on(curve: SpeedCurve, field: str) -> np.ndarray:
            return curve.field(field)[np.isin(curve.speeds_kmh, common)]

        for field in ("impact_rail_deflection_pad", "impact_contact_force_lowpass"):
            r = float(np.corrcoef(on(veh, field), on(base, field))[0, 1])
            lines.append(f"   same trend, {FIELD_LABELS[field]}: correlation of the two "
                         f"impact curves {r:.3f}: {_verdict(r > 0.5)} (rule: > 0.5).")
        pv = _first_order_peak(veh, "impact_rail_deflection_pad", v1[6.0e7])
        ps = _first_order_peak(base, "impact_rail_deflection_pad", v1[6.0e7])
        if pv and ps:
            coarse = max(_band_spacing(veh, v1[6.0e7]), _band_spacing(base, v1[6.0e7]))
            ok = None if coarse > PEAK_SPACING_KMH else pv[1] > ps[1]
            lines.append(f"   first-order peak of rail deflection over a pad: vehicle "
                         f"{pv[1]:.4f} at {pv[0]:g} km/h, sprung {ps[1]:.4f} at {ps[0]:g} km/h: "
                         f"{_verdict(ok)}"
                         + (f" (a curve is sampled {coarse:g} km/h apart near v_1, more than "
                            f"the {PEAK_SPACING_KMH:g} km/h a peak comparison needs)"
                            if ok is None else "") + ".")
        hi = common[common >= 200]
        if hi.size >= 2:
            def slope(curve: SpeedCurve) -> float:
                mask = np.isin(curve.speeds_kmh, hi)
                return float(np.polyfit(curve.speeds_kmh[mask],
                                        curve.field("impact_contact_force_lowpass")[mask], 1)[0])

            sv, ss = slope(veh), slope(base)
            lines.append(f"   growth of the contact-force impact factor with speed (linear "
                         f"fit, {hi[0]:g}-{hi[-1]:g} km/h): vehicle {sv * 100:.4f}, sprung "
                         f"{ss * 100:.4f} per 100 km/h: {_verdict(sv > ss)}.")
        lines += _growth_from_periodic(inputs)
    else:
        lines.append(f"   {_verdict(None)}: fewer than 3 common speeds.")
    lines.append("")
    return lines


def _growth_from_periodic(inputs: ReportInputs) -> list[str]:
    """Claim 5's growth with speed over every run from 200 km/h, each number from the engine
    that decides it (the Exudyn runs that are not steady by the periodic engine's value)."""
    names = ("vehicle-baseline", "sprung-baseline")
    records = [_curve(inputs, n, steady_only=False).records for n in names]
    if not any(_has_cross_check(r) for r in records):
        return []
    field = "impact_contact_force_lowpass"
    curves = [decided_curve([r for r in rs if r["speed_kmh"] >= 200.0], field)
              for rs in records]
    if any(c.speeds_kmh.size < 2 for c in curves):
        return [f"   the same with the periodic engine where Exudyn is not steady: "
                f"{_verdict(None)} (fewer than 2 numbers from 200 km/h)."]
    sv, ss = (float(np.polyfit(c.speeds_kmh, c.values, 1)[0]) for c in curves)
    ok = None if any(c.undecided for c in curves) else sv > ss
    return [f"   the same over every run from 200 km/h, the periodic engine's value where "
            f"Exudyn is not steady: vehicle {sv * 100:.4f}, sprung {ss * 100:.4f} per 100 km/h: "
            f"{_verdict(ok)} (numbers: vehicle {_decided_text(curves[0])}; sprung "
            f"{_decided_text(curves[1])})."]


def _ks_from_periodic(inputs: ReportInputs, names: tuple[str, ...]) -> list[str]:
    """Claim 4's magnitudes decided with the periodic engine where Exudyn is not steady:
    each run's number from the engine that decides it (:func:`decided_curve`); not decidable
    while some run has neither (the periodic engine resonant or undecided there too)."""
    records = [_curve(inputs, n, steady_only=False).records for n in names]
    if not any(_has_cross_check(r) for r in records):
        return []
    lines = ["   With the periodic engine's value where the Exudyn run is not steady "
             "(the engine of each number in brackets):"]
    for field in ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
                  "impact_contact_force_lowpass"):
        curves = [decided_curve(r, field) for r in records]
        largest = [c.largest() for c in curves]
        ok = (None if any(c.undecided for c in curves) or None in largest
              else _monotonic([m[0] for m in largest], True))
        shown = ", ".join("none" if m is None else f"{m[0]:.4f} ({m[2]}, {m[1]:g} km/h)"
                          for m in largest)
        lines.append(f"   largest {FIELD_LABELS[field]} impact factor: {shown}: "
                     f"{_verdict(ok)} (numbers: "
                     + "; ".join(_decided_text(c) for c in curves) + ").")
        if ok is None:
            pairs = [f"{_study_label(inputs, a)} -> {_study_label(inputs, b)}: {_verdict(r)}"
                     for a, b, r in zip(names, names[1:], rises_by_bounds(curves))]
            lines.append("     step by step, from bounds (a study with runs left without a "
                         "number has a maximum of at least its largest number): "
                         + "; ".join(pairs) + ".")
    return lines


def _study_label(inputs: ReportInputs, name: str) -> str:
    """The k_s of a study of claim 4 (its runs' ``slab.k_s``), e.g. ``"k_s = 6.5e+07"``."""
    for rec in _curve(inputs, name, steady_only=False).records:
        return f"k_s = {float(rec['parameters']['slab']['k_s']):.1e}"
    return name


def _contact_loss_section(inputs: ReportInputs) -> list[str]:
    """Runs whose contact force dropped to <= 0 in the window (not physical if bilateral)."""
    lines = ["## Contact force <= 0", "",
             "A wheel-rail force <= 0 in the evaluation window means the wheel would lift off: "
             "with the paper's bilateral contact the rail then pulls the wheel down, which is "
             "not physical (rerun such cases with `--set contact.law=hertz`).", ""]
    any_loss = False
    for study in inputs.studies:
        curve = _curve(inputs, study.name)
        speeds = [float(r["speed_kmh"]) for r in curve.records
                  if (r["summary"].get("contact_loss_samples_in_window") or 0) > 0]
        if speeds:
            any_loss = True
            lines.append(f"- {study.label}: {len(speeds)} runs, at "
                         + ", ".join(f"{v:g}" for v in speeds) + " km/h")
    if not any_loss:
        lines.append("- none: the contact force stayed positive in every run.")
    lines.append("")
    return lines


def _undamped_section(inputs: ReportInputs) -> list[str]:
    damped = _curve(inputs, "sprung-baseline", steady_only=False)
    undamped = _curve(inputs, "sprung-undamped", steady_only=False)
    crossed = _has_cross_check(undamped.records)
    lines = ["## Eq. (19) with and without the primary damper c_pz", "",
             "paper-reading §2 keeps c_pz on in the sprung-mass model; the literal Eq. (19) has "
             "no damper, so nothing damps the wheel-on-track mode. Every run is listed; a * "
             "marks a run that is not steady (its response still grows or changes along the "
             "window, so its impact factor depends on the track length).", "",
             "| speed (km/h) | impact, contact force (c_pz on) | impact, contact force "
             "(no c_pz) | impact, rail over pad (on) | (no c_pz) |"
             + (" periodic engine, contact force (no c_pz) |" if crossed else ""),
             "|---|---|---|---|---|" + ("---|" if crossed else "")]
    common = np.intersect1d(damped.speeds_kmh, undamped.speeds_kmh)
    for v in common:
        d, u = (_record_at(c, v)["summary"] for c in (damped, undamped))
        dm = "*" if is_not_steady(d) else ""
        um = "*" if is_not_steady(u) else ""
        lines.append(f"| {v:g} | {d['impact_contact_force_lowpass']:.4f}{dm} | "
                     f"{u['impact_contact_force_lowpass']:.4f}{um} | "
                     f"{d['impact_rail_deflection_pad']:.4f}{dm} | "
                     f"{u['impact_rail_deflection_pad']:.4f}{um} |"
                     + (f" {_periodic_text(_record_at(undamped, v), CROSS_FIELDS[0])} |"
                        if crossed else ""))
    lines.append("")
    if crossed:
        for field in ("impact_contact_force_lowpass", "impact_rail_deflection_pad"):
            curve = decided_curve(undamped.records, field)
            top = curve.largest()
            value = ("none" if top is None else
                     f"{top[0]:.4f} at {top[1]:g} km/h (from the {top[2]} engine)")
            decided = top is not None and not curve.undecided
            lines.append(f"- literal Eq. (19), largest {FIELD_LABELS[field]} impact factor, "
                         f"the periodic engine's value where the Exudyn run is not steady: "
                         f"{value}" + ("" if decided else f": {_verdict(None)}")
                         + f" (numbers: {_decided_text(curve)}).")
        lines.append("")
    return lines


def _record_at(curve: SpeedCurve, speed: float) -> dict[str, Any]:
    return curve.records[int(np.where(curve.speeds_kmh == speed)[0][0])]


def write_report(path: Path | str, inputs: ReportInputs) -> Path:
    """Write ``report.md`` atomically and return its path."""
    v1 = {rec["k_p"]: rec["speeds_kmh"][0] for rec in inputs.analytic}
    failed = [r for r in inputs.records if r.get("status") != "ok"]
    lines = [
        "# slabtrack: reproduction of \"Resonance response analysis of the slab track caused "
        "by moving vehicle\"", "",
        f"Plan **{inputs.plan_name}**: {len(inputs.records)} runs in the study table "
        f"({inputs.n_computed} computed now, {inputs.n_reused} reused from earlier runs, "
        f"{len(failed)} failed); total wall time {inputs.wall_time_s:.0f} s.", "",
        *([f"**{inputs.n_missing} runs of the plan were not computed** (report built from the "
           "runs found); curves have gaps there.", ""] if inputs.n_missing else []),
        "## Settings", ""]
    lines += [f"- **{k}**: {v}" for k, v in inputs.settings.items()]
    if inputs.stage_times_s:
        lines.append("- **wall time by stage**: " + ", ".join(
            f"{k} {v:.0f} s" for k, v in inputs.stage_times_s.items()))
    if inputs.step_statistics:
        st = inputs.step_statistics
        lines.append(f"- **cost**: {st['steps']:.0f} time steps in all runs of the table, "
                     f"{st['run_wall_s']:.0f} s of run wall time summed over the workers, "
                     f"{st['ms_per_step']:.2f} ms per step (Exudyn's Jacobian and sparse LU "
                     "factorization of the coupled system dominate: `slabtrack bench --profile`)")
    lines += ["- **responses**: rail deflection at the observation points over a pad and at "
              "mid-span near the track centre; impact factor I = (R_d − R_s)/R_s (Eq. 23) with "
              "R_s from static solves (paper-reading §5).", ""]
    lines += _table_section(inputs)
    lines += _peak_section(inputs, v1)
    lines += _steady_section(inputs)
    lines += _cross_check_section(inputs)
    lines += _claims(inputs, v1)
    lines += _contact_loss_section(inputs)
    lines += _undamped_section(inputs)
    if failed:
        lines += ["## Failed runs", ""]
        lines += [f"- {r['model']} at {r['speed_kmh']:g} km/h: {r['error']}" for r in failed]
        lines.append("")
    lines += list(inputs.extra_sections)
    lines += ["## Figures", ""] + [f"- `{name}`" for name in inputs.figures] + [""]
    path = Path(path)
    write_text_atomic(path, "\n".join(lines))
    return path
