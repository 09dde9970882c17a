"""report.md with the periodic cross-check: per-study differences, not-steady runs decided by
the periodic engine, and the claims that were "not decidable" decided where it is bounded."""

from __future__ import annotations

from slabtrack.postprocess.report import write_report
from tests.test_report import FIELDS, _inputs


def _cross_checked(offset: float = 0.001, unsteady_ks: float | None = None,
                   resonant_at: float | None = None):
    """The synthetic records of tests/test_report.py, each with a periodic answer ``offset``
    below the Exudyn value; with ``unsteady_ks`` that bearing's runs above 100 km/h are not
    steady in Exudyn (value 9.9, a growing response) and the periodic engine gives the
    synthetic curve; with ``resonant_at`` the periodic engine is resonant at that speed."""
    inputs = _inputs([108, 237, 343, 480])
    for record in inputs.records:
        summary = record["summary"]
        ks = record["parameters"]["slab"]["k_s"]
        unsteady = ks == unsteady_ks and record["speed_kmh"] > 100.0
        record["periodic"] = {"status": "ok", "steady_state": "bounded",
                              **{f: summary[f] - offset for f in FIELDS}, "wall_time_s": 0.5}
        if unsteady and record["speed_kmh"] == resonant_at:
            record["periodic"]["steady_state"] = "resonant"
        summary.update(steady=not unsteady, steady_change_contact=0.01 if unsteady else 0.0,
                       steady_change_rail=0.0)
        if unsteady:
            summary.update({f: 9.9 for f in FIELDS})
    return inputs


def _claim4(text: str) -> str:
    return text.split("4. *Lower k_s")[1].split("5. *")[0]


def test_cross_check_section_gives_the_largest_difference_per_study(tmp_path):
    text = write_report(tmp_path / "r.md", _cross_checked(offset=0.0012)).read_text()
    section = text.split("## Cross-check")[1].split("\n## ")[0]
    assert "- baseline: 97 of 97 runs cross-checked" in section
    assert "contact force (low-passed) +0.0012" in section
    assert "not steady" not in section.split("- baseline")[1].split("\n")[0]


def test_not_steady_runs_get_the_periodic_value_or_resonant(tmp_path):
    inputs = _cross_checked(unsteady_ks=6.5e6, resonant_at=300.0)
    text = write_report(tmp_path / "r.md", inputs).read_text()
    line = next(x for x in text.split("## Cross-check")[1].splitlines()
                if x.startswith("- ks 6.5e6"))
    assert "105 km/h 9.9000 → " in line and "300 km/h 9.9000 → resonant" in line
    assert "105 km/h 9.9000 → 9.9000" not in line  # the periodic value, not Exudyn's


def test_claim_4_decided_from_the_periodic_engine_where_bounded(tmp_path):
    text = write_report(tmp_path / "r.md", _cross_checked(unsteady_ks=6.5e6)).read_text()
    claim4 = _claim4(text)
    assert "Not decidable from steady runs" in claim4  # Exudyn alone still cannot decide
    decided = claim4.split("With the periodic engine's value")[1].split("spectra")[0]
    # the soft bearing's maximum is the periodic engine's, the stiff bearing's Exudyn's
    assert "(periodic, " in decided and "(exudyn, " in decided
    assert decided.count("**agrees**") == 3 and "not decidable" not in decided
    assert "9.9" not in decided  # the not-steady Exudyn numbers are not used


def test_claim_4_stays_not_decidable_where_the_periodic_engine_is_resonant(tmp_path):
    text = write_report(tmp_path / "r.md",
                        _cross_checked(unsteady_ks=6.5e6, resonant_at=110.0)).read_text()
    decided = _claim4(text).split("With the periodic engine's value")[1].split("spectra")[0]
    assert decided.count("**not decidable**") == 3
    assert "no number at 110 km/h (resonant)" in decided


def test_literal_eq19_and_vehicle_growth_say_which_engine(tmp_path):
    text = write_report(tmp_path / "r.md", _cross_checked()).read_text()
    undamped = text.split("## Eq. (19) with and without")[1].split("\n## ")[0]
    assert "periodic engine, contact force (no c_pz)" in undamped
    assert "literal Eq. (19), largest contact force (low-passed) impact factor" in undamped
    assert "(from the exudyn engine)" in undamped
    claim5 = text.split("5. *Vehicle and sprung mass")[1].split("\n## ")[0]
    assert "the periodic engine's value where Exudyn is not steady" in claim5
    assert "(numbers: vehicle 61 Exudyn, 0 periodic" in claim5


def test_without_cross_check_the_report_says_so(tmp_path):
    text = write_report(tmp_path / "r.md", _inputs([108, 237, 343, 480])).read_text()
    assert "- not computed (the runs were made with `--no-periodic`" in text
    assert "With the periodic engine's value" not in text


def test_rises_by_bounds_decides_only_what_the_bounds_decide():
    """A curve with runs left without a number has a maximum >= its largest number, with no
    upper bound: a rise from a complete curve to a larger lower bound is decided, a rise from
    an incomplete curve is not, a fall onto a complete curve is."""
    import numpy as np

    from slabtrack.postprocess.cross_check import DecidedCurve, rises_by_bounds

    def curve(values, undecided=()):
        return DecidedCurve(np.arange(len(values), dtype=float), np.asarray(values, float),
                            ("exudyn",) * len(values), tuple((v, "undecided") for v in undecided))

    complete_low, incomplete_mid, complete_high = (curve([0.01, 0.04]), curve([0.3], [300.0]),
                                                   curve([5.0]))
    assert rises_by_bounds([complete_low, incomplete_mid, complete_high]) == (True, None)
    assert rises_by_bounds([curve([0.5]), curve([0.2])]) == (False,)
    assert rises_by_bounds([curve([0.5], [1.0]), curve([0.2], [2.0])]) == (None,)
    assert rises_by_bounds([curve([0.5]), curve([], [2.0])]) == (None,)
