"""report.md: verdicts follow their stated rules on synthetic records with known answers."""

from __future__ import annotations

import numpy as np

from models.analytical import resonance_estimate
from models.parameters import ParameterSet
from postprocess.analytic_table import estimate_record
from postprocess.report import VEHICLE_STEP_CAVEAT, ReportInputs, Study, write_report

SPEEDS = tuple(float(v) for v in range(20, 501, 5))
FIELDS = ("impact_rail_deflection_pad", "impact_rail_deflection_mid",
          "impact_contact_force_lowpass", "impact_contact_force")


def _lorentz(v, centres, height, width=6.0):
    # peaks of decreasing height: the first-order resonance is the largest
    return sum(height * 0.7**i / (1 + ((v - c) / width) ** 2) for i, c in enumerate(centres))


def _records(model, overrides, peaks, height):
    params = ParameterSet().with_overrides(overrides).to_dict()
    out = []
    for v in SPEEDS:
        summary = {f: float(_lorentz(v, peaks, height) + 1e-4 * v / 500) for f in FIELDS}
        out.append({"key": f"{model}{overrides}{v}", "model": model, "speed_kmh": v,
                    "status": "ok", "parameters": params, "summary": summary})
    return out


STUDIES = [
    Study("sprung-baseline", "baseline", "sprung",
          {"pads.k_p": 6e7, "slab.k_s": 6.5e8, "vehicle.sprung_damper": True}),
    Study("sprung-kp-7.5e7", "kp 7.5", "sprung",
          {"pads.k_p": 7.5e7, "slab.k_s": 6.5e8, "vehicle.sprung_damper": True}),
    Study("sprung-kp-9.0e7", "kp 9", "sprung",
          {"pads.k_p": 9e7, "slab.k_s": 6.5e8, "vehicle.sprung_damper": True}),
    Study("sprung-ks-6.5e7", "ks 6.5e7", "sprung",
          {"pads.k_p": 6e7, "slab.k_s": 6.5e7, "vehicle.sprung_damper": True}),
    Study("sprung-ks-6.5e6", "ks 6.5e6", "sprung",
          {"pads.k_p": 6e7, "slab.k_s": 6.5e6, "vehicle.sprung_damper": True}),
    Study("vehicle-baseline", "vehicle", "vehicle",
          {"pads.k_p": 6e7, "slab.k_s": 6.5e8, "vehicle.sprung_damper": True}),
    Study("sprung-undamped", "undamped", "sprung",
          {"pads.k_p": 6e7, "slab.k_s": 6.5e8, "vehicle.sprung_damper": False}),
]


def _inputs(baseline_peaks):
    records = (
        _records("sprung", {}, baseline_peaks, 0.05)
        + _records("sprung", {"pads.k_p": 7.5e7}, [118, 250], 0.06)
        + _records("sprung", {"pads.k_p": 9.0e7}, [128, 265], 0.07)
        + _records("sprung", {"slab.k_s": 6.5e7}, [108], 0.2)
        + _records("sprung", {"slab.k_s": 6.5e6}, [108], 0.9)
        + _records("vehicle", {}, [108, 237], 0.08)
        + _records("sprung", {"vehicle.sprung_damper": False}, [108], 0.5))
    x = np.arange(0, 60, 0.05)
    hist = {120.0: {k_s: (x, 85e3 + a * np.sin(2 * np.pi * x / 6) + 1e3 * np.sin(
        2 * np.pi * x / 0.6)) for k_s, a in ((6.5e8, 10.0), (6.5e7, 100.0), (6.5e6, 1000.0))}}
    analytic = [estimate_record(resonance_estimate(
        ParameterSet().with_overrides({"pads.k_p": k}))) for k in (6e7, 7.5e7, 9e7)]
    return ReportInputs("test", SPEEDS, records, STUDIES, hist, analytic, {"plan": "test"},
                        ["fig.png"], 10, 0, 1.0)


def test_claims_agree_when_the_peaks_are_the_papers(tmp_path):
    text = write_report(tmp_path / "r.md", _inputs([108, 237, 343, 480])).read_text()
    claim1 = text.split("1. *Sprung mass")[1].split("2. *")[0]
    assert "**agrees**" in claim1
    claim2 = text.split("2. *The largest contact-force peak")[1].split("3. *")[0]
    assert claim2.count("**agrees**") == 2 and "at 110 km/h" in claim2  # sample next to 108
    claim3 = text.split("3. *Higher k_p")[1].split("4. *")[0]
    assert claim3.count("**agrees**") == 4
    claim4 = text.split("4. *Lower k_s")[1].split("5. *")[0]
    assert "**differs**" not in claim4
    assert "10 of 15 printed values match exactly" in text


def test_claims_differ_when_the_peaks_are_elsewhere(tmp_path):
    text = write_report(tmp_path / "r.md", _inputs([150, 300])).read_text()
    claim1 = text.split("1. *Sprung mass")[1].split("2. *")[0]
    assert "**differs**" in claim1
    claim2 = text.split("2. *The largest contact-force peak")[1].split("3. *")[0]
    assert claim2.count("**differs**") == 2


def test_vehicle_step_caveat_only_on_an_undamped_track(tmp_path):
    # The caveat states a measured limit of the undamped track; with pad damping the
    # vehicle's step check converges, so the caveat must not be printed there.
    text = write_report(tmp_path / "r.md", _inputs([108, 237, 343, 480])).read_text()
    assert VEHICLE_STEP_CAVEAT in text
    damped = _inputs([108, 237, 343, 480])
    params = ParameterSet().with_overrides({"pads.c_p": 7.5e4}).to_dict()
    for record in damped.records:
        if record["model"] == "vehicle":
            record["parameters"] = params
    text = write_report(tmp_path / "d.md", damped).read_text()
    assert VEHICLE_STEP_CAVEAT not in text
    assert "5. *Vehicle and sprung mass" in text
