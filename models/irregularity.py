"""Vertical rail irregularity profiles r(x) under the wheels; numpy, and SciPy inside
the functions that need it (so that planning a run, :mod:`runners.engines.exudyn.plan`, loads no
SciPy); no Exudyn.

:func:`make_profile` turns the ``[irregularity]`` table
(:class:`models.parameters.IrregularityParams`) into a :class:`Profile`, a callable r(x)
with its sample arrays. The solver integration is not part of this module: a run makes the
profile over its rail, checks with :func:`check_coverage` that the samples cover every
wheel's path, and evaluates ``profile(x)`` (and ``profile.slope(x)``) at the wheels.

**Sign.** r(x) > 0 is a **dip**: the running surface lies r lower than the straight rail,
like the deflections, which are positive down. x is the position along the rail (m), SI
inside.

**Kinds.**

- ``"none"``: r ≡ 0.
- ``"harmonic"``: r(x) = amplitude · sin(2π x / wavelength + phase), evaluated exactly.
- ``"psd"``: a random profile of the one-sided spectrum S(Ω) of ``irregularity.psd``
  (:mod:`models.irregularity_psd`: the convention and the sources), with all its variance
  in the band Ω_lo = 2π/wavelength_max <= Ω <= Ω_hi = 2π/wavelength_min. Generator: the
  spectral representation with random phases and deterministic amplitudes (Shinozuka &
  Deodatis, *Simulation of stochastic processes by spectral representation*, Appl. Mech. Rev.
  44(4), 1991, Eq. (45) written one-sided)::

      r(x) = Σ_{k=0}^{N-1} a_k cos(Ω_k x + φ_k),   Ω_k = Ω_lo + (k + ½) ΔΩ,
      a_k = √(2 S(Ω_k) ΔΩ),   φ_k ~ uniform[0, 2π) from numpy.random.default_rng(seed),

  N equal bins tiling the band, ΔΩ = (Ω_hi − Ω_lo)/N <= 2π/:data:`REPEAT_LENGTH_M`. Each
  cosine carries the variance a_k²/2 = S(Ω_k) ΔΩ, so the variance of the process is the
  midpoint sum of ∫ S dΩ over the band; over a length L the variance of one realisation
  scatters about it (the tests derive that scatter). The sum repeats (up to one common phase
  shift) after 2π/ΔΩ >= 5 km, far longer than a track. It is evaluated exactly on the grid
  x_j = j h, h = wavelength_min / :data:`SAMPLES_PER_WAVELENGTH` (one chirp-z transform,
  :func:`scipy.signal.czt`), and between grid points by a cubic spline (error below 2e-4 of the
  amplitude of the shortest wavelength, 5 h⁴ r''''/384). The grid and the components do not
  depend on the x range asked for, so the same parameters give the same r(x) on any range.
- ``"file"``: the samples of a CSV file with the header ``x_m,r_m`` (lines starting with ``#``
  are comments; other columns are ignored), x finite and strictly increasing, r finite,
  linear between samples. A relative path is relative to the working folder.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.irregularity_psd import SPECTRA, RoughnessPsd
from slabtrack.models.parameters import IrregularityParams

SAMPLES_PER_WAVELENGTH = 20
"""Grid points per shortest wavelength of a generated (harmonic or PSD) profile."""

REPEAT_LENGTH_M = 5000.0
"""Least repeat length 2π/ΔΩ of a PSD profile (m): sets the number of cosines N."""

MAX_COMPONENTS = 2**17
"""Most cosines of a PSD profile (below wavelength_min ~ 4 cm the repeat length shrinks to
2π N/(Ω_hi − Ω_lo) ~ MAX_COMPONENTS · wavelength_min)."""

MAX_SAMPLES = 2**23
"""Most grid points of one generated profile (about 64 MB per array)."""

CSV_COLUMNS = ("x_m", "r_m")
"""Header of a profile file: position along the rail (m) and dip of the running surface (m)."""

_PAD = 2
"""Grid points added beyond each end of the asked range (the spline's end conditions)."""


@dataclass(frozen=True, eq=False)
class Profile:
    """A vertical rail irregularity r(x) (m, > 0 a dip) and its samples.

    Call it with positions (m, scalar or array) to get r; :meth:`slope` gives dr/dx. It is
    defined on ``[x[0], x[-1]]``; positions outside raise :class:`InputError`
    (:func:`check_coverage`).

    Attributes
    ----------
    params : IrregularityParams
        The ``[irregularity]`` table the profile was made from.
    x : numpy.ndarray, shape (n,)
        Sample positions (m), strictly increasing: the generator's grid, the file's samples,
        or the two ends of the range for ``"none"``.
    r : numpy.ndarray, shape (n,)
        r at the samples (m).
    curve : callable
        ``curve(x, nu)``: r (nu = 0) or dr/dx (nu = 1) inside the samples' range (exact sine,
        cubic spline or linear interpolation by kind).
    spectrum : RoughnessPsd or None
        The target PSD (kind ``"psd"``).
    band : (float, float) or None
        (Ω_lo, Ω_hi) in rad/m of a PSD profile.
    """

    params: IrregularityParams
    x: np.ndarray
    r: np.ndarray
    curve: Callable[[np.ndarray, int], np.ndarray]
    spectrum: RoughnessPsd | None = None
    band: tuple[float, float] | None = None

    @property
    def kind(self) -> str:
        """``irregularity.kind`` of the profile."""
        return self.params.kind

    def __call__(self, x: np.ndarray | float) -> np.ndarray | float:
        """r(x) in m at the positions ``x`` (m); a float for a scalar."""
        return self._evaluate(x, 0)

    def slope(self, x: np.ndarray | float) -> np.ndarray | float:
        """dr/dx at the positions ``x`` (m); a float for a scalar (one-sided at file samples)."""
        return self._evaluate(x, 1)

    def _evaluate(self, x: np.ndarray | float, nu: int) -> np.ndarray | float:
        xs = np.asarray(x, dtype=float)
        if xs.size:
            check_coverage(self, float(np.min(xs)), float(np.max(xs)))
        value = np.asarray(self.curve(xs, nu), dtype=float)
        return float(value) if xs.ndim == 0 else value


def make_profile(params: IrregularityParams, x_min: float, x_max: float) -> Profile:
    """The profile of an ``[irregularity]`` table over at least ``[x_min, x_max]``.

    Parameters
    ----------
    params : IrregularityParams
        The validated table.
    x_min, x_max : float
        Range of positions along the rail (m) the profile must cover (generated kinds); a file
        profile keeps the file's range, to be checked with :func:`check_coverage`.

    Returns
    -------
    Profile

    Raises
    ------
    models.errors.InputError
        A file that is missing or malformed (naming the file, the line and the problem), or a
        range that would need more than :data:`MAX_SAMPLES` grid points.
    """
    if not (math.isfinite(x_min) and math.isfinite(x_max) and x_min < x_max):
        raise InputError(f"irregularity range x = {x_min!r} to {x_max!r} m: two finite "
                         "positions with x_min < x_max")
    if params.kind == "none":
        x = np.array([x_min, x_max])
        return Profile(params, x, np.zeros(2), _Linear(x, np.zeros(2)))
    if params.kind == "harmonic":
        curve = _Harmonic(params.amplitude, 2.0 * math.pi / params.wavelength, params.phase)
        x = _grid(params.wavelength / SAMPLES_PER_WAVELENGTH, x_min, x_max, "wavelength",
                  params.wavelength)
        return Profile(params, x, curve(x, 0), curve)
    if params.kind == "psd":
        spectrum = SPECTRA[params.psd]
        omega, amplitudes, phases = psd_components(spectrum, params.wavelength_min,
                                                   params.wavelength_max, params.seed)
        h = params.wavelength_min / SAMPLES_PER_WAVELENGTH
        x = _grid(h, x_min, x_max, "wavelength_min", params.wavelength_min)
        r = cosine_sum_on_grid(omega, amplitudes, phases, x[0], h, x.size)
        band = (2.0 * math.pi / params.wavelength_max, 2.0 * math.pi / params.wavelength_min)
        from scipy.interpolate import CubicSpline

        return Profile(params, x, r, CubicSpline(x, r), spectrum, band)
    x, r = read_profile_csv(params.file)
    return Profile(params, x, r, _Linear(x, r))


def psd_components(spectrum: RoughnessPsd, wavelength_min: float, wavelength_max: float,
                   seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wavenumbers, amplitudes and phases of the random-phase cosine sum of a PSD profile.

    Parameters
    ----------
    spectrum : RoughnessPsd
        One-sided target S(Ω), m²/(rad/m).
    wavelength_min, wavelength_max : float
        Band edges as wavelengths (m), 0 < wavelength_min < wavelength_max.
    seed : int
        Seed of ``numpy.random.default_rng`` for the phases.

    Returns
    -------
    omega, amplitudes, phases : numpy.ndarray, shape (N,)
        Ω_k = Ω_lo + (k + ½) ΔΩ (rad/m), a_k = √(2 S(Ω_k) ΔΩ) (m), φ_k (rad), as in the
        module docstring; N = min(⌈(Ω_hi − Ω_lo) REPEAT_LENGTH_M / 2π⌉, MAX_COMPONENTS).
    """
    omega_lo, omega_hi = 2.0 * math.pi / wavelength_max, 2.0 * math.pi / wavelength_min
    n = min(max(1, math.ceil((omega_hi - omega_lo) * REPEAT_LENGTH_M / (2.0 * math.pi))),
            MAX_COMPONENTS)
    d_omega = (omega_hi - omega_lo) / n
    omega = omega_lo + (np.arange(n) + 0.5) * d_omega
    amplitudes = np.sqrt(2.0 * np.asarray(spectrum(omega)) * d_omega)
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, n)
    return omega, amplitudes, phases


def cosine_sum_on_grid(omega: np.ndarray, amplitudes: np.ndarray, phases: np.ndarray,
                       x0: float, h: float, n: int) -> np.ndarray:
    """Σ_k a_k cos(Ω_k x_j + φ_k) at x_j = x0 + j h, j = 0 ... n−1, for equally spaced Ω_k.

    With Ω_k = Ω_0 + k ΔΩ the sum is Re(e^{iΩ_0 x_j} Σ_k c_k w^{kj}), c_k = a_k e^{i(φ_k + k ΔΩ
    x0)} and w = e^{iΔΩ h}: a chirp-z transform (:func:`scipy.signal.czt`), O((N + n) log) in
    place of the N·n cosines of the direct sum.

    Parameters
    ----------
    omega : numpy.ndarray, shape (N,)
        Equally spaced wavenumbers (rad/m).
    amplitudes, phases : numpy.ndarray, shape (N,)
        a_k (m) and φ_k (rad).
    x0, h : float
        First position and grid spacing (m).
    n : int
        Number of grid points.

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    omega = np.asarray(omega, dtype=float)
    if omega.size == 1:
        x = x0 + h * np.arange(n)
        return float(amplitudes[0]) * np.cos(omega[0] * x + float(phases[0]))
    from scipy.signal import czt

    d_omega = (omega[-1] - omega[0]) / (omega.size - 1)
    k = np.arange(omega.size)
    c = amplitudes * np.exp(1j * (phases + k * d_omega * x0))
    sums = czt(c, m=n, w=np.exp(1j * d_omega * h), a=1.0)
    x = x0 + h * np.arange(n)
    return np.real(np.exp(1j * omega[0] * x) * sums)


def check_coverage(profile: Profile, x_min: float, x_max: float,
                   needed_for: str = "every wheel's path") -> None:
    """Check that the profile's samples cover the positions ``x_min`` ... ``x_max`` (m).

    A run calls it with the range of every wheel's path before it evaluates the profile.

    Parameters
    ----------
    profile : Profile
    x_min, x_max : float
        Range that must be covered (m).
    needed_for : str
        What needs the range, for the message.

    Raises
    ------
    models.errors.InputError
        Naming the file (kind ``"file"``) or the profile, its range and the range asked for.
    """
    lo, hi = float(profile.x[0]), float(profile.x[-1])
    tol = 1e-9 * max(1.0, abs(lo), abs(hi))
    if x_min >= lo - tol and x_max <= hi + tol:
        return
    what = (f"irregularity.file = {profile.params.file!r}" if profile.kind == "file"
            else f"the irregularity profile (kind {profile.kind!r})")
    raise InputError(f"{what} covers x = {lo:g} to {hi:g} m, but x = {x_min:g} to {x_max:g} m "
                     f"is needed ({needed_for}); give samples over the whole range")


def shortest_wavelength(profile: Profile) -> float | None:
    """The shortest wavelength of the profile that matters for the time step (m).

    ``harmonic``: the wavelength; ``psd``: ``wavelength_min``; ``file``: twice the smallest
    sample spacing (the shortest wavelength the samples can carry); ``none``: None.
    """
    if profile.kind == "harmonic":
        return profile.params.wavelength
    if profile.kind == "psd":
        return profile.params.wavelength_min
    if profile.kind == "file":
        return 2.0 * float(np.min(np.diff(profile.x)))
    return None


def estimate_psd(x: np.ndarray, r: np.ndarray, segment_length: float | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Welch estimate of the one-sided PSD of a uniformly sampled profile, per rad/m.

    :func:`scipy.signal.welch` (Hann segments, 50 % overlap, mean removed per segment) gives
    the one-sided density G(n) in m²/(cycles/m) over n in cycles/m, with ∫ G dn = variance;
    with Ω = 2π n and S dΩ = G dn this is S(Ω) = G(n)/2π in m²/(rad/m), the convention of
    :mod:`models.irregularity_psd`.

    Parameters
    ----------
    x : numpy.ndarray, shape (n,)
        Equally spaced positions (m), n >= 8.
    r : numpy.ndarray, shape (n,)
        Profile at those positions (m).
    segment_length : float, optional
        Welch segment length (m); default an eighth of the record (at least 8 samples).

    Returns
    -------
    omega : numpy.ndarray, shape (m,)
        Angular wavenumbers (rad/m), > 0 (the zero bin is left out).
    S : numpy.ndarray, shape (m,)
        Estimated S(Ω) in m²/(rad/m).
    """
    x = np.asarray(x, dtype=float)
    r = np.asarray(r, dtype=float)
    if x.ndim != 1 or x.shape != r.shape or x.size < 8:
        raise ValueError("x and r: equal 1-D arrays of at least 8 samples")
    h = (x[-1] - x[0]) / (x.size - 1)
    if not h > 0.0 or np.max(np.abs(np.diff(x) - h)) > 1e-6 * h:
        raise ValueError("x must be equally spaced and increasing")
    length = x[-1] - x[0]
    nperseg = round((segment_length if segment_length is not None else length / 8.0) / h)
    nperseg = int(min(x.size, max(8, nperseg)))
    from scipy.signal import welch

    n, G = welch(r, fs=1.0 / h, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
                 detrend="constant", scaling="density")
    keep = n > 0.0
    return 2.0 * math.pi * n[keep], G[keep] / (2.0 * math.pi)


def read_profile_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Samples (x, r) of a profile file with the header ``x_m,r_m`` (m).

    Lines starting with ``#`` and blank lines are skipped; the first other line is the
    header, which must name the columns ``x_m`` and ``r_m`` (others are ignored).

    Raises
    ------
    models.errors.InputError
        Naming ``irregularity.file``, the line and the problem: file missing or unreadable, no
        header, a cell that is not a finite number, fewer than two samples, x not strictly
        increasing.
    """
    name = f"irregularity.file = {str(path)!r}"
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{name}: {'not a file' if path.exists() else 'file not found'} "
                         f"(give a CSV file with columns {', '.join(CSV_COLUMNS)})")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{name}: cannot be read ({exc.__class__.__name__}: {exc}); give a "
                         "readable UTF-8 CSV file") from None
    columns: tuple[int, int] | None = None
    xs: list[float] = []
    rs: list[float] = []
    for line_no, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        cells = [c.strip() for c in row]
        if not any(cells) or cells[0].startswith("#"):
            continue
        if columns is None:
            if not set(CSV_COLUMNS) <= set(cells):
                raise InputError(f"{name}: line {line_no}: header {','.join(cells)!r}; the "
                                 f"first line that is not a comment must be "
                                 f"'{','.join(CSV_COLUMNS)}'")
            columns = (cells.index(CSV_COLUMNS[0]), cells.index(CSV_COLUMNS[1]))
            continue
        x, r = (_cell(name, line_no, cells, i, CSV_COLUMNS[j]) for j, i in enumerate(columns))
        if xs and not x > xs[-1]:
            raise InputError(f"{name}: line {line_no}: x_m = {x!r} is not greater than the "
                             f"previous x_m = {xs[-1]!r} (x must increase strictly)")
        xs.append(x)
        rs.append(r)
    if columns is None:
        raise InputError(f"{name}: no header line '{','.join(CSV_COLUMNS)}'")
    if len(xs) < 2:
        raise InputError(f"{name}: {len(xs)} sample(s); at least two are needed")
    return np.array(xs), np.array(rs)


def _cell(name: str, line_no: int, cells: list[str], index: int, column: str) -> float:
    text = cells[index] if index < len(cells) else ""
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{name}: line {line_no}: {column} = {text!r} is not a number"
                         ) from None
    if not math.isfinite(value):
        raise InputError(f"{name}: line {line_no}: {column} = {text!r} is not finite")
    return value


def _grid(h: float, x_min: float, x_max: float, field: str, value: float) -> np.ndarray:
    """Grid x_j = j h covering [x_min, x_max] with _PAD points beyond each end."""
    j_lo = math.floor(x_min / h) - _PAD
    j_hi = math.ceil(x_max / h) + _PAD
    if j_hi - j_lo + 1 > MAX_SAMPLES:
        raise InputError(f"irregularity.{field} = {value!r}: x = {x_min:g} to {x_max:g} m "
                         f"would need {j_hi - j_lo + 1} samples ({SAMPLES_PER_WAVELENGTH} "
                         f"per wavelength), more than {MAX_SAMPLES}; give a longer "
                         f"{field} or a shorter range")
    return h * np.arange(j_lo, j_hi + 1, dtype=float)


@dataclass(frozen=True)
class _Harmonic:
    """r = A sin(k x + φ) and its derivative, exactly."""

    amplitude: float
    wavenumber: float
    phase: float

    def __call__(self, x: np.ndarray, nu: int = 0) -> np.ndarray:
        theta = self.wavenumber * np.asarray(x, dtype=float) + self.phase
        if nu == 0:
            return self.amplitude * np.sin(theta)
        return self.amplitude * self.wavenumber * np.cos(theta)


@dataclass(frozen=True, eq=False)
class _Linear:
    """Linear interpolation between samples and its (piecewise constant) derivative."""

    x: np.ndarray
    r: np.ndarray

    def __call__(self, x: np.ndarray, nu: int = 0) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if nu == 0:
            return np.interp(x, self.x, self.r)
        i = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, self.x.size - 2)
        return (self.r[i + 1] - self.r[i]) / (self.x[i + 1] - self.x[i])
