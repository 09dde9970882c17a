"""Rail irregularity profiles (issue 9): parameters, spectra, generator, files, ``profile``.

Fast: no Exudyn simulation. The statistical tolerances are derived in the comments of the
tests that use them.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

from slabtrack.models.errors import InputError, ParameterError
from slabtrack.models.irregularity import (
    SAMPLES_PER_WAVELENGTH,
    check_coverage,
    cosine_sum_on_grid,
    estimate_psd,
    make_profile,
    psd_components,
    read_profile_csv,
    shortest_wavelength,
)
from slabtrack.models.irregularity_psd import SPECTRA
from slabtrack.models.parameters import TABLES, IrregularityParams, ParameterSet
from slabtrack.models.scenario import parse_overrides, resolve_parameters, to_toml
from slabtrack.runners import cli
from slabtrack.runners.studies.cases import Case, expand_cases

TWO_PI = 2.0 * math.pi


def _psd(**kw) -> IrregularityParams:
    return IrregularityParams(kind="psd", **kw)


# -- parameters -------------------------------------------------------------------------------
def test_default_is_no_irregularity_and_part_of_the_set():
    p = ParameterSet()
    assert IrregularityParams in TABLES
    assert p.irregularity == IrregularityParams()
    assert p.irregularity.kind == "none"
    assert p.to_dict()["irregularity"]["kind"] == "none"
    assert ParameterSet.from_dict(p.to_dict()) == p


@pytest.mark.parametrize("override,message", [
    ({"irregularity.kind": "wavy"},
     "irregularity.kind = 'wavy': one of 'none', 'harmonic', 'psd', 'file'"),
    ({"irregularity.kind": "harmonic"},
     "irregularity.amplitude = 0.0: a finite number > 0 (m) when kind = 'harmonic'"),
    ({"irregularity.kind": "harmonic", "irregularity.amplitude": 1e-3},
     "irregularity.wavelength = 0.0: a finite number > 0 (m) when kind = 'harmonic'"),
    ({"irregularity.amplitude": -1e-3}, "irregularity.amplitude = -0.001: a finite number >= 0"),
    ({"irregularity.phase": math.nan}, "irregularity.phase = nan: a finite number (rad)"),
    ({"irregularity.psd": "fra7"}, "irregularity.psd = 'fra7': one of 'fra1'"),
    ({"irregularity.seed": -1}, "irregularity.seed = -1: a whole number >= 0"),
    ({"irregularity.seed": 1.5}, "irregularity.seed = 1.5: a whole number >= 0"),
    ({"irregularity.seed": True}, "irregularity.seed = True: a whole number >= 0"),
    ({"irregularity.wavelength_min": 0.0},
     "irregularity.wavelength_min = 0.0: a finite number > 0 (m)"),
    ({"irregularity.wavelength_max": 0.5},
     "irregularity.wavelength_max = 0.5: greater than irregularity.wavelength_min = 1 m"),
    ({"irregularity.kind": "file"},
     "irregularity.file = '': the path of a CSV file with columns x_m, r_m when kind = 'file'"),
    ({"irregularity.file": 3}, "irregularity.file = 3: a string"),
    ({"irregularity.amplitud": 1.0}, "did you mean 'amplitude'"),
])
def test_invalid_values_name_field_value_and_rule(override, message):
    with pytest.raises(ParameterError) as info:
        ParameterSet().with_overrides(override)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_fields_of_other_kinds_keep_valid_defaults():
    assert IrregularityParams(kind="psd").amplitude == 0.0
    harmonic = IrregularityParams(kind="harmonic", amplitude=1e-3, wavelength=6.0)
    assert (harmonic.psd, harmonic.seed, harmonic.file) == ("german-low", 0, "")
    assert IrregularityParams(kind="file", file="p.csv").wavelength == 0.0


def test_scenario_file_with_an_irregularity_table(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text('[irregularity]\nkind = "psd"\npsd = "fra6"\nseed = 4\n'
                    'wavelength_min = 2.0\n')
    p = resolve_parameters(scenario=path)
    assert (p.irregularity.kind, p.irregularity.psd, p.irregularity.seed) == ("psd", "fra6", 4)
    assert p.irregularity.wavelength_min == 2.0 and p.irregularity.wavelength_max == 80.0
    full = tmp_path / "full.toml"
    q = p.with_overrides({"irregularity.file": "profiles/a b.csv"})
    full.write_text(to_toml(q))
    assert resolve_parameters(scenario=full) == q


def test_params_command_shows_the_table(capsys):
    assert cli.main(["params", "--set", "irregularity.kind=psd", "--set",
                     "irregularity.psd=german-high", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["irregularity"]["kind"] == "psd" and data["irregularity"]["psd"] == "german-high"
    assert cli.main(["params"]) == 0
    assert "[irregularity]" in capsys.readouterr().out


@pytest.mark.parametrize("setting,fragment", [
    ("irregularity.kind=psdd", "irregularity.kind = 'psdd': one of"),
    ("irregularity.seed=-2", "irregularity.seed = -2: a whole number >= 0"),
    ("irregularity.kind=harmonic", "irregularity.amplitude = 0.0"),
])
def test_bad_irregularity_input_exits_2_with_one_line(capsys, setting, fragment):
    assert cli.main(["params", "--set", setting]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err


def test_seed_list_is_a_sweep_axis_and_every_field_changes_the_run_key():
    grid = parse_overrides(["irregularity.seed=1,2"], allow_lists=True)
    assert grid == {"irregularity.seed": [1, 2]}
    base = ParameterSet().with_overrides({"irregularity.kind": "psd"})
    cases = expand_cases(base, "sprung", [300.0], grid)
    assert [c.params.irregularity.seed for c in cases] == [1, 2]
    assert cases[0].key != cases[1].key
    reference = Case(ParameterSet(), "sprung", 300.0).key
    changed = {"kind": "psd", "amplitude": 1e-3, "wavelength": 6.0, "phase": 0.5,
               "psd": "fra6", "seed": 1, "wavelength_min": 0.5, "wavelength_max": 100.0,
               "file": "p.csv"}
    assert set(changed) == set(IrregularityParams().to_dict())
    for name, value in changed.items():
        params = ParameterSet().with_overrides({f"irregularity.{name}": value})
        assert Case(params, "sprung", 300.0).key != reference, name


# -- spectra ----------------------------------------------------------------------------------
def test_spectrum_constants_as_cited():
    # A_v tabulated in cm^2 rad/m for FRA classes 1-6, converted with 1 cm^2 = 1e-4 m^2
    for n, a_cm2 in enumerate((1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339), start=1):
        s = SPECTRA[f"fra{n}"]
        assert (s.A_v, s.k, s.omega_c, s.omega_r) == (pytest.approx(a_cm2 * 1e-4, rel=1e-12),
                                                      0.25, 0.8245, 0.0)
    assert (SPECTRA["german-low"].A_v, SPECTRA["german-high"].A_v) == (4.032e-7, 1.080e-6)
    for name in ("german-low", "german-high"):
        assert (SPECTRA[name].omega_c, SPECTRA[name].omega_r, SPECTRA[name].k) == (
            0.8246, 0.0206, 1.0)
    # S(1 rad/m) of FRA class 6 by hand: 0.25 * 0.0339e-4 * 0.8245^2 / (1 * (1 + 0.8245^2))
    assert SPECTRA["fra6"](1.0) == pytest.approx(
        0.25 * 0.0339e-4 * 0.8245**2 / (1.0 + 0.8245**2), rel=1e-12)
    assert set(SPECTRA) == set(IrregularityParams.__dataclass_fields__["psd"].metadata[
        "choices"])


@pytest.mark.parametrize("name", sorted(SPECTRA))
def test_band_variance_closed_form_matches_quadrature(name):
    s = SPECTRA[name]
    for lo, hi in ((TWO_PI / 80, TWO_PI / 1), (TWO_PI / 300, TWO_PI / 1.5), (0.5, 0.6)):
        assert s.band_variance(lo, hi) == pytest.approx(
            quad(s, lo, hi, limit=200, epsrel=1e-12)[0], rel=1e-8)


# -- PSD generator ----------------------------------------------------------------------------
def _mean_square_scatter(omega: np.ndarray, a: np.ndarray, h: float, n: int) -> float:
    """Standard deviation, over the random phases, of the mean of r² over n grid points.

    r = Σ a_k cos(θ_k), θ_k = Ω_k x + φ_k. With cos² θ = (1 + cos 2θ)/2 and
    cos θ_j cos θ_k = [cos(θ_j − θ_k) + cos(θ_j + θ_k)]/2 the mean over the grid is

        M = Σ a_k²/2 + Σ_k (a_k²/2) C(2Ω_k) + Σ_{j<k} a_j a_k [C(Ω_j − Ω_k) + C(Ω_j + Ω_k)],

    where C(ω) = D(ω) cos(ψ), D(ω) = |sin(nωh/2) / (n sin(ωh/2))| is the grid average of
    e^{iωx} and ψ is uniform (a sum or difference of independent uniform phases). The terms
    are pairwise uncorrelated with variance D²/2 each, so E[M] = Σ a_k²/2 and

        Var M = Σ_k (a_k²/2)² D²(2Ω_k)/2 + Σ_{j<k} a_j² a_k² [D²(Ω_j − Ω_k) + D²(Ω_j + Ω_k)]/2.
    """
    def d2(w: np.ndarray) -> np.ndarray:
        return (np.sin(0.5 * n * w * h) / (n * np.sin(0.5 * w * h))) ** 2

    p = 0.5 * a**2
    var = float(np.sum(p**2 * d2(2.0 * omega)) / 2.0)
    cols = np.arange(omega.size)
    for i0 in range(0, omega.size, 256):
        rows = np.arange(i0, min(i0 + 256, omega.size))
        upper = cols[None, :] > rows[:, None]
        w_diff = np.where(upper, omega[rows, None] - omega[None, :], 1.0)
        terms = (a[rows, None] * a[None, :]) ** 2 * (
            d2(w_diff) + d2(omega[rows, None] + omega[None, :])) / 2.0
        var += float(np.sum(terms[upper]))
    return math.sqrt(var)


BANDS_M = ((80.0, 20.0), (20.0, 5.0), (5.0, 1.0))
"""Test bands as (longest, shortest) wavelength in m."""


@pytest.mark.parametrize("seed,name", [(11, "fra1"), (12, "fra6"), (13, "german-low"),
                                       (14, "german-high")])
@pytest.mark.slow
@pytest.mark.parametrize("band", BANDS_M)
def test_generated_band_variance_matches_the_spectrum(seed, name, band):
    # The generator puts all its variance into [2π/λ_max, 2π/λ_min]; one realisation over a
    # finite length L has the mean square M, whose expectation over the phases is the
    # midpoint sum V = Σ a_k²/2 = Σ S(Ω_k) ΔΩ and whose scatter σ is derived in
    # _mean_square_scatter. Tolerances: the midpoint rule differs from ∫S by at most
    # ΔΩ²/24 ∫|S''| (ΔΩ <= 2π/5 km: below 1e-4 relative here), and M is a sum of many
    # uncorrelated terms, close to normal, so |M − V| <= 4σ fails with probability ~6e-5.
    # L = 4.5 km is not a multiple of the repeat length 2π/ΔΩ (5 km), so σ is not zero:
    # 3.1 / 1.8 / 1.1 % of V for the 80-20 / 20-5 / 5-1 m bands (on 1 km: 19 / 11 / 7 %; a
    # band scatters the more, the fewer of its wavelengths the length holds).
    lam_max, lam_min = band
    spectrum = SPECTRA[name]
    target = spectrum.band_variance(TWO_PI / lam_max, TWO_PI / lam_min)
    omega, a, _ = psd_components(spectrum, lam_min, lam_max, seed=seed)
    design = float(np.sum(a**2) / 2.0)
    assert design == pytest.approx(target, rel=1e-4)
    length = 4500.0
    profile = make_profile(_psd(psd=name, seed=seed, wavelength_min=lam_min,
                                wavelength_max=lam_max), 0.0, length)
    inside = (profile.x >= 0.0) & (profile.x < length)
    mean_square = float(np.mean(profile.r[inside] ** 2))
    h = lam_min / SAMPLES_PER_WAVELENGTH
    sigma = _mean_square_scatter(omega, a, h, int(np.count_nonzero(inside)))
    assert sigma < 0.04 * design
    assert abs(mean_square - design) <= 4.0 * sigma, (mean_square, design, sigma)


def test_welch_estimate_agrees_with_the_target_in_the_middle_of_the_band():
    # One 5 km realisation of the default band (1-80 m), Welch with 200 m Hann segments,
    # 50 % overlap (K = 49 segments). For a Gaussian process each bin would be S χ²_ν/ν with
    # ν ≈ 2K/(1 + 2·0.167²) ≈ 93 (overlap correlation of Hann at 50 %: Harris 1978), a
    # relative scatter √(2/ν) = 0.15 per bin; the random-phase sum with fixed amplitudes
    # scatters less (its energy in a band is fixed), so this is a bound. Adjacent Hann bins
    # correlate by |−2/3|² = 4/9 (and 1/36 at two bins), so the mean ratio over m bins
    # scatters by at most 0.15 √((1 + 8/9 + 1/18)/m). The window's smoothing biases a
    # convex spectrum by ½ (S''/S) σ_Ω², σ_Ω = 2π/(√3 · 200 m) = 0.018 rad/m: at most 1.3 %
    # above 0.5 rad/m for S ∝ Ω^-4. Tolerances: each bin within 1 ± 5·0.15; the mean within
    # 4 standard deviations plus the bias.
    for seed, name in ((5, "german-low"), (6, "fra6")):
        length = 5000.0
        profile = make_profile(_psd(psd=name, seed=seed), 0.0, length)
        inside = (profile.x >= 0.0) & (profile.x <= length)
        omega, estimate = estimate_psd(profile.x[inside], profile.r[inside],
                                       segment_length=200.0)
        middle = (omega >= 0.5) & (omega <= 3.0)
        ratio = estimate[middle] / SPECTRA[name](omega[middle])
        per_bin = math.sqrt(2.0 / 93.0)
        assert np.all(np.abs(ratio - 1.0) <= 5.0 * per_bin), ratio
        mean_sigma = per_bin * math.sqrt((1.0 + 8.0 / 9.0 + 1.0 / 18.0) / ratio.size)
        assert abs(float(np.mean(ratio)) - 1.0) <= 4.0 * mean_sigma + 0.013, ratio.mean()


def test_estimate_psd_convention_on_a_sine():
    # A sine of amplitude A has the variance A²/2: the one-sided estimate per rad/m must
    # integrate to it over Ω.
    h, amplitude, wavelength = 0.05, 2e-3, 6.25
    x = h * np.arange(20000)
    omega, s = estimate_psd(x, amplitude * np.sin(TWO_PI * x / wavelength), 100.0)
    assert float(np.sum(s) * (omega[1] - omega[0])) == pytest.approx(amplitude**2 / 2, rel=1e-3)
    assert omega[np.argmax(s)] == pytest.approx(TWO_PI / wavelength, rel=0.01)


def test_grid_values_are_the_cosine_sum_and_the_spline_is_close():
    omega, a, phi = psd_components(SPECTRA["fra6"], 1.0, 80.0, seed=3)
    profile = make_profile(_psd(psd="fra6", seed=3), 12.3, 40.0)
    x = profile.x[:400]
    direct = np.sum(a * np.cos(np.outer(x, omega) + phi), axis=1)
    assert np.max(np.abs(profile.r[:400] - direct)) <= 1e-12 * np.sum(a)
    # cubic spline between the grid points: error <= 5 h^4 max|r''''| / 384 with
    # max|r''''| <= Σ a_k Ω_k^4
    h = 1.0 / SAMPLES_PER_WAVELENGTH
    mid = x[:-1] + h / 2
    exact = np.sum(a * np.cos(np.outer(mid, omega) + phi), axis=1)
    bound = 5.0 * h**4 * float(np.sum(a * omega**4)) / 384.0
    assert np.max(np.abs(profile(mid) - exact)) <= bound
    single = cosine_sum_on_grid(omega[:1], a[:1], phi[:1], 0.0, h, 10)
    assert np.allclose(single, a[0] * np.cos(omega[0] * h * np.arange(10) + phi[0]))


def test_same_seed_same_profile_other_seed_other_profile_any_range():
    a = make_profile(_psd(seed=1), 0.0, 200.0)
    b = make_profile(_psd(seed=1), 0.0, 200.0)
    c = make_profile(_psd(seed=2), 0.0, 200.0)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.r, b.r)
    rms = float(np.sqrt(np.mean(a.r**2)))
    assert float(np.max(np.abs(a.r - c.r))) > 0.5 * rms
    part = make_profile(_psd(seed=1), 50.0, 120.0)
    x = np.linspace(55.0, 115.0, 777)
    assert np.max(np.abs(part(x) - a(x))) <= 1e-9 * rms


def test_a_200_m_track_at_1e5_positions():
    # (~0.03 s measured; not asserted: a test never depends on the machine's load)
    profile = make_profile(_psd(psd="german-high", seed=9), 0.0, 200.0)
    values = profile(np.linspace(0.0, 200.0, 100_000))
    slopes = profile.slope(np.linspace(0.0, 200.0, 100_000))
    assert np.all(np.isfinite(values)) and np.all(np.isfinite(slopes))


# -- harmonic, none, shortest wavelength -------------------------------------------------------
def test_harmonic_profile_is_exact():
    amplitude, wavelength, phase = 1.5e-3, 6.0, 0.3
    profile = make_profile(IrregularityParams(kind="harmonic", amplitude=amplitude,
                                              wavelength=wavelength, phase=phase), 0.0, 30.0)
    x = np.random.default_rng(0).uniform(0.0, 24.0, 1000)
    k = TWO_PI / wavelength
    assert np.allclose(profile(x), amplitude * np.sin(k * x + phase), rtol=0, atol=1e-18)
    assert np.allclose(profile(x + wavelength), profile(x), rtol=0, atol=1e-15)
    assert np.allclose(profile.slope(x), amplitude * k * np.cos(k * x + phase), rtol=0,
                       atol=1e-16)
    assert profile((math.pi / 2 - phase) / k) == pytest.approx(amplitude, rel=1e-12)
    assert shortest_wavelength(profile) == wavelength


def test_none_is_zero_and_has_no_wavelength():
    profile = make_profile(IrregularityParams(), -5.0, 10.0)
    assert np.all(profile(np.linspace(-5.0, 10.0, 50)) == 0.0)
    assert shortest_wavelength(profile) is None
    assert shortest_wavelength(make_profile(_psd(wavelength_min=0.5), 0.0, 10.0)) == 0.5


# -- files ------------------------------------------------------------------------------------
def test_profile_command_round_trip_through_a_file(tmp_path, capsys):
    out = tmp_path / "prof.csv"
    assert cli.main(["profile", "--length", "60", "--start", "5", "--out", str(out),
                     "--plot", "--set", "irregularity.kind=psd", "--set",
                     "irregularity.psd=fra5", "--set", "irregularity.seed=3"]) == 0
    assert "wrote" in capsys.readouterr().out
    assert out.with_suffix(".png").stat().st_size > 0
    x, r = read_profile_csv(out)
    assert x[0] == 5.0 and x[-1] == 65.0
    assert np.max(np.diff(x)) <= 1.0 / SAMPLES_PER_WAVELENGTH * (1 + 1e-9)
    generated = make_profile(_psd(psd="fra5", seed=3), 5.0, 65.0)
    assert np.array_equal(r, generated(x))  # written exactly (shortest round-trip repr)
    from_file = make_profile(IrregularityParams(kind="file", file=str(out)), 0.0, 1.0)
    check_coverage(from_file, 5.0, 65.0)
    assert np.array_equal(from_file(x), r)
    mid = 0.5 * (x[:-1] + x[1:])
    assert np.allclose(from_file(mid), 0.5 * (r[:-1] + r[1:]), rtol=0, atol=1e-15)
    assert shortest_wavelength(from_file) == pytest.approx(2.0 * float(np.min(np.diff(x))))
    # the file profile written again keeps the file's samples
    again = tmp_path / "again.csv"
    assert cli.main(["profile", "--length", "60", "--start", "5", "--out", str(again),
                     "--set", "irregularity.kind=file", "--set",
                     f"irregularity.file={out}"]) == 0
    assert np.array_equal(read_profile_csv(again)[1], r)


def test_none_profile_command_writes_zeros(tmp_path):
    out = tmp_path / "zero.csv"
    assert cli.main(["profile", "--length", "3", "--out", str(out), "--plot"]) == 0
    x, r = read_profile_csv(out)
    assert x[0] == 0.0 and x[-1] == 3.0 and np.all(r == 0.0)


@pytest.mark.parametrize("text,fragment", [
    ("x,r\n0,0\n1,0\n", "line 1: header 'x,r'"),
    ("# c\nx_m,r_m\n0,0\n1,abc\n", "line 4: r_m = 'abc' is not a number"),
    ("x_m,r_m\n0,0\ninf,0\n", "line 3: x_m = 'inf' is not finite"),
    ("x_m,r_m\n0,0\n1,0\n1,0\n", "line 4: x_m = 1.0 is not greater than the previous"),
    ("x_m,r_m\n0,0\n", "1 sample(s); at least two are needed"),
    ("# only a comment\n", "no header line 'x_m,r_m'"),
    ("r_m,x_m\n0.001,0\n0.002\n", "line 3: x_m = '' is not a number"),
])
def test_malformed_files_are_refused_naming_file_and_line(tmp_path, text, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_profile_csv(path)
    assert f"irregularity.file = {str(path)!r}" in str(info.value)
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_columns_by_name_and_missing_files(tmp_path):
    path = tmp_path / "swapped.csv"
    path.write_text("r_m,x_m,note\n0.001,0,a\n0.003,2,b\n")
    x, r = read_profile_csv(path)
    assert list(x) == [0.0, 2.0] and list(r) == [0.001, 0.003]
    with pytest.raises(InputError, match="file not found"):
        read_profile_csv(tmp_path / "nope.csv")
    with pytest.raises(InputError, match="not a file"):
        read_profile_csv(tmp_path)


def test_coverage_is_checked_naming_file_and_ranges(tmp_path):
    path = tmp_path / "short.csv"
    path.write_text("x_m,r_m\n0,0\n10,0.001\n")
    profile = make_profile(IrregularityParams(kind="file", file=str(path)), 0.0, 1.0)
    with pytest.raises(InputError) as info:
        check_coverage(profile, -1.0, 12.0)
    message = str(info.value)
    assert str(path) in message and "0 to 10 m" in message and "-1 to 12 m" in message
    with pytest.raises(InputError, match="covers x = 0 to 10 m"):
        profile(np.array([5.0, 10.5]))
    assert profile(5.0) == pytest.approx(0.0005)


@pytest.mark.parametrize("args,fragment", [
    (["--out", "p.csv"], "--length: missing"),
    (["--length", "0", "--out", "p.csv"], "--length = '0': the profile length in m"),
    (["--length", "-3", "--out", "p.csv"], "--length = '-3'"),
    (["--length", "nan", "--out", "p.csv"], "--length = 'nan'"),
    (["--length", "10"], "--out: missing"),
    (["--length", "10", "--out", "p.png"], "--out = 'p.png': a file name ending in .csv"),
    (["--length", "10", "--start", "x", "--out", "p.csv"], "--start = 'x'"),
    (["--length", "10", "--out", "p.csv", "--set", "irregularity.kind=file", "--set",
      "irregularity.file=missing.csv"], "irregularity.file = 'missing.csv': file not found"),
    (["--length", "10", "--out", "p.csv", "--set", "irregularity.kind=harmonic"],
     "irregularity.amplitude = 0.0"),
])
def test_profile_command_bad_input_exits_2_with_one_line(tmp_path, monkeypatch, capsys, args,
                                                         fragment):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["profile", *args]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "p.csv").exists()
