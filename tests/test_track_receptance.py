"""Rail point receptance (runners/track/receptance.py) and its post-processing.

Tolerances:

* quasi-static limit, 1e-3: at 1 Hz the inertia term is (1 Hz / 80 Hz)² ~ 2e-4 of the
  stiffness (lowest mode: slab bounce at 80 Hz);
* against the numpy oracle, 1e-8: the same M, K, D and the same complex linear solve;
* peak finding on synthetic curves: within one step of the frequency grid.
"""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.figure_file import figure_or_png
from slabtrack.postprocess.receptance_plot import (
    RECEPTANCE_DPI,
    find_peak,
    receptance_figure,
    receptance_peaks,
    write_receptance_csv,
)
from slabtrack.runners.track.receptance import receptance
from slabtrack.runners.track.static import static_response
from tests.track_oracle import assemble, oracle_h_s

SMALL = {"track.n_slabs": 3}


@pytest.mark.exudyn
def test_quasi_static_limit_equals_static_flexibility():
    params = ParameterSet().with_overrides(SMALL)
    result = receptance(params, np.array([1.0]), loss_factor=0.0)
    for value, x in zip(result.values[:, 0], result.points_m):
        static = static_response(params, 1.0e3, x).rail_deflection_m / 1.0e3
        assert value.real == pytest.approx(static, rel=1e-3)
        assert abs(value.imag) <= 1e-12 * abs(value)


@pytest.mark.exudyn
def test_damped_receptance_matches_oracle():
    params = ParameterSet().with_overrides({**SMALL, "pads.c_p": 7.5e4, "slab.c_s": 7.5e4})
    freqs = np.array([20.0, 81.0, 207.0, 900.0, 1430.0])
    eta = 0.05
    result = receptance(params, freqs, loss_factor=eta)
    r, pads, s, t = params.rail, params.pads, params.slab, params.track
    oracle = assemble(EI=r.EI, m_r=r.m_r, k_p=pads.k_p, c_p=pads.c_p, l_p=pads.l_p,
                      EI_s=s.EI, m_s=s.m_s, l_s=s.l_s, k_s=s.k_s, c_s=s.c_s,
                      n_slabs=t.n_slabs, h_r=params.rail_element_length,
                      h_s=oracle_h_s(params))
    import scipy.sparse.linalg as spla

    for i, f in enumerate(freqs):
        w = 2 * np.pi * f
        dyn = (oracle.K * (1 + 1j * eta) + 1j * w * oracle.D - w**2 * oracle.M).tocsc()
        for j, x in enumerate(result.points_m):
            dof = oracle.rail_w_dof(x)
            rhs = np.zeros(oracle.K.shape[0], dtype=complex)
            rhs[dof] = 1.0
            expected = spla.spsolve(dyn, rhs)[dof]
            assert result.values[j, i] == pytest.approx(expected, rel=1e-8)
    # passive system: the point receptance lags the force, phase in [-180, 0] degrees
    assert np.all(result.values.imag < 0.0)


@pytest.mark.exudyn
def test_pad_damping_is_honoured():
    freqs = np.array([207.0])
    undamped = ParameterSet().with_overrides(SMALL)
    damped = undamped.with_overrides({"pads.c_p": 7.5e4})
    a = receptance(undamped, freqs, loss_factor=0.0).values
    b = receptance(damped, freqs, loss_factor=0.0).values
    assert np.all(np.abs(a.imag) <= 1e-9 * np.abs(a))
    assert np.all(b.imag < -1e-3 * np.abs(b))


@pytest.mark.exudyn
def test_peaks_of_default_track():
    result = receptance(ParameterSet())
    peaks = receptance_peaks(result)
    f_rp, _ = peaks["rail on pads"]
    f_pp, _ = peaks["pinned-pinned"]
    f_s, _ = peaks["slab on bearing"]
    # rail mass on the pads near sqrt(k_f / m_r) / 2π = 204 Hz; pinned-pinned just below the
    # rigid-support value of 1440 Hz (flexible pads)
    assert 180.0 < f_rp < 240.0
    assert 1300.0 < f_pp < 1460.0
    # the slabs bouncing on their bearing near sqrt(k_s / m_s) / 2π = 81 Hz
    assert 75.0 < f_s < 85.0


@pytest.mark.parametrize("freqs,eta", [(np.array([0.0, 10.0]), 0.05),
                                       (np.array([10.0]), -0.1),
                                       (np.array([np.nan]), 0.05)])
def test_bad_input(freqs, eta):
    with pytest.raises(InputError):
        receptance(ParameterSet().with_overrides({"track.n_slabs": 1}), freqs, eta)


# -- postprocess on synthetic signals ----------------------------------------------------------

def _sdof(freqs, f_n=150.0, k=1e8, eta=0.05):
    w, w_n = 2 * np.pi * freqs, 2 * np.pi * f_n
    return 1.0 / (k * (1 + 1j * eta) - k * (w / w_n) ** 2)


def test_find_peak_on_sdof():
    freqs = np.geomspace(10.0, 3000.0, 800)
    h = _sdof(freqs)
    f, value = find_peak(freqs, np.abs(h), 50.0, 500.0)
    step = freqs[1] / freqs[0]
    assert 150.0 / step <= f <= 150.0 * step
    assert value == pytest.approx(1.0 / (0.05 * 1e8), rel=1e-2)
    assert find_peak(freqs, np.abs(h), 400.0, 3000.0) is None  # monotonic there


def test_csv_and_png_writers(tmp_path):
    freqs = np.geomspace(10.0, 3000.0, 50)
    h = {"above_pad": _sdof(freqs), "mid_span": _sdof(freqs, 160.0)}
    csv_path = write_receptance_csv(tmp_path / "r.csv", freqs, h, ["synthetic"])
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "# synthetic"
    data = np.genfromtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", names=True)
    np.testing.assert_allclose(data["frequency_hz"], freqs, rtol=1e-5)
    np.testing.assert_allclose(data["above_pad_magnitude_m_per_n"], np.abs(h["above_pad"]),
                               rtol=1e-7)
    np.testing.assert_allclose(data["mid_span_phase_deg"],
                               np.degrees(np.angle(h["mid_span"])), atol=1e-3)
    figure = receptance_figure(freqs, h, {"peak": (150.0, 2e-8), "missing": None},
                               title="synthetic")
    png = figure_or_png(figure, tmp_path / "r.png", RECEPTANCE_DPI)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_postprocess_does_not_import_exudyn():
    code = ("import sys, postprocess.receptance_plot as m; "
            "m.receptance_figure; sys.exit('exudyn' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
