"""Amplitude spectra of contact-force histories, over distance (cycles/m) or time (Hz).

The paper's Figs. 5, 10 and 11 are spectra over distance (paper-reading §5): its "1.67 Hz
(0.6 m)" is the pad-passing wavenumber 1/0.6 cycles/m and its "0.17 Hz (6 m)" the slab-length
wavenumber 1/6 cycles/m. At constant speed v a wavenumber κ (cycles/m) is the frequency
f = κ v (Hz), so the two spectra of one run differ only by that factor on the frequency axis.

Conventions (all functions here):

- **Samples.** Positions x (m) or times t (s), strictly increasing. They are uniformly spaced
  for a constant-speed run; if the spacing varies by more than ``rtol`` of its mean, the values
  are linearly interpolated onto a uniform grid with the same first and last sample and the
  same number of samples (``AmplitudeSpectrum.resampled`` says so).
- **Mean.** Removed by default (``remove_mean=True``): the static wheel load would otherwise
  put a large zero-wavenumber line, and its window leakage, over the low-wavenumber content.
  With ``remove_mean=False`` the mean stays in: the bin at 0 then holds the mean value, and
  with the Hann window the first bin shows the same amplitude again (main-lobe leakage:
  half of the DC line at each of ±1 bin, doubled by the single-sided folding) and the second
  bin nothing; the paper's "0-1 Hz component" then mixes low-wavenumber content with the
  static load.
- **Window.** Hann (periodic, ``scipy.signal.get_window("hann", N)``) by default, rectangular
  as an option.
- **Scaling.** Single-sided amplitude spectrum with coherent-gain correction:
  A_k = 2 |X_k| / Σ w_n (X the DFT of the windowed record), not doubled at 0 and at the
  Nyquist bin. A sine of amplitude A whose wavelength fits the record a whole number of times
  (on-bin) peaks at 1/λ with amplitude A exactly (to rounding). Off-bin the peak sits within
  half a bin of 1/λ and its amplitude is reduced by at most the window's scalloping loss:
  1.424 dB (factor 0.849) for Hann, 3.92 dB (factor 0.637) for rectangular.
- **Resolution.** 1 / (N Δ) (cycles/m or Hz), N samples of spacing Δ. Zero padding
  (``n_fft > N``) samples the same spectrum more finely (bin spacing 1 / (n_fft Δ)) without
  improving the resolution; the scaling stays Σ w_n, so on-bin amplitudes are unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from scipy import signal

from slabtrack.models.units import kmh_to_ms

WINDOWS = ("hann", "rectangular")
"""Window names accepted by :func:`amplitude_spectrum`."""

SCALLOPING_LOSS_DB = MappingProxyType({"hann": 1.4236, "rectangular": 3.9224})
"""Largest amplitude loss (dB) of a sine midway between two bins, large-N limit.

Hann: 20 log10((2/π) / (1 − 1/4)); rectangular: 20 log10(2/π) (Harris, "On the use of windows
for harmonic analysis with the discrete Fourier transform", Proc. IEEE 66, 1978, Table I).
"""


@dataclass(frozen=True)
class AmplitudeSpectrum:
    """Single-sided amplitude spectrum of one record."""

    frequencies: np.ndarray
    """Bin frequencies, shape (n_bins,), in ``unit`` (cycles/m or Hz), from 0 upwards."""
    amplitudes: np.ndarray
    """Amplitude of the sinusoidal component at each bin, shape (n_bins,), in the unit of the
    input values (N for a contact force); the 0 bin holds the mean if it was kept."""
    unit: str
    """``"cycles/m"`` (over distance) or ``"Hz"`` (over time)."""
    window: str
    """``"hann"`` or ``"rectangular"``."""
    resolution: float
    """Frequency resolution 1 / (N Δ) of the record, in ``unit``."""
    bin_spacing: float
    """Spacing of ``frequencies``, 1 / (n_fft Δ) (equals ``resolution`` without padding)."""
    spacing: float
    """Sample spacing Δ (m or s) after any resampling."""
    n_samples: int
    """Number of samples N of the record."""
    mean: float
    """Mean of the input values (removed if ``mean_removed``)."""
    mean_removed: bool
    """Whether the mean was subtracted before windowing."""
    resampled: bool
    """Whether the samples were interpolated onto a uniform grid."""

    def amplitude_at(self, frequency: float, half_width: float | None = None) -> float:
        """Largest amplitude within ``frequency ± half_width`` (default: one bin spacing).

        Parameters
        ----------
        frequency : float
            Centre frequency, in ``unit`` (e.g. ``1 / 0.6`` cycles/m).
        half_width : float, optional
            Half width of the search band, in ``unit``; defaults to ``bin_spacing``, which
            catches an off-bin component whose peak lies on either neighbouring bin; 0 takes
            the bin at ``frequency`` (within 1e-6 of a bin spacing).

        Returns
        -------
        float
            The amplitude, in the unit of the input values; 0.0 if no bin lies in the band.
        """
        hw = self.bin_spacing if half_width is None else half_width
        band = np.abs(self.frequencies - frequency) <= hw + 1e-6 * self.bin_spacing
        return float(self.amplitudes[band].max()) if band.any() else 0.0


def uniform_samples(samples: np.ndarray, values: np.ndarray,
                    rtol: float = 1e-6) -> tuple[np.ndarray, np.ndarray, bool]:
    """Check that samples are uniformly spaced; if not, interpolate linearly onto a uniform grid.

    Parameters
    ----------
    samples : numpy.ndarray, shape (N,)
        Strictly increasing positions (m) or times (s), N >= 4.
    values : numpy.ndarray, shape (N,)
        Finite values at those samples.
    rtol : float
        Largest accepted deviation of a spacing from the mean spacing, relative to it.

    Returns
    -------
    samples, values, resampled : numpy.ndarray (N,), numpy.ndarray (N,), bool
        The uniform grid (``linspace(samples[0], samples[-1], N)`` if resampled, else the
        input), the values on it, and whether interpolation was needed.

    Raises
    ------
    ValueError
        If the shapes differ, fewer than 4 samples are given, a value is not finite, or the
        samples are not strictly increasing.
    """
    s = np.asarray(samples, dtype=float)
    v = np.asarray(values, dtype=float)
    if s.ndim != 1 or v.shape != s.shape:
        raise ValueError(f"samples {s.shape} and values {v.shape}: two arrays of shape (N,)")
    if s.size < 4:
        raise ValueError(f"{s.size} samples: at least 4 needed for a spectrum")
    if not (np.isfinite(s).all() and np.isfinite(v).all()):
        raise ValueError("samples and values must be finite (no NaN or inf)")
    steps = np.diff(s)
    if not (steps > 0.0).all():
        raise ValueError("samples must be strictly increasing (positions or times of one run)")
    mean_step = (s[-1] - s[0]) / (s.size - 1)
    if np.max(np.abs(steps - mean_step)) <= rtol * mean_step:
        return s, v, False
    grid = np.linspace(s[0], s[-1], s.size)
    return grid, np.interp(grid, s, v), True


def trim_to_whole_periods(samples: np.ndarray, values: np.ndarray,
                          period: float) -> tuple[np.ndarray, np.ndarray]:
    """The first part of a record spanning a whole number of periods, for on-bin spectra.

    With N samples of spacing Δ the DFT bins lie at k / (N Δ); a record of N Δ = m · period
    puts every harmonic of 1/period on a bin, so that its amplitude is exact instead of
    reduced by the scalloping loss. Over distance, period = 6 m (one slab) puts both the slab
    line 1/6 and the pad line 1/0.6 cycles/m on bins (0.6 m divides 6 m).

    Parameters
    ----------
    samples : numpy.ndarray, shape (N,)
        Uniformly spaced, increasing positions (m) or times (s).
    values : numpy.ndarray, shape (N,)
        Values at those samples.
    period : float
        Period (same unit as ``samples``), at most the record length N Δ.

    Returns
    -------
    samples, values : numpy.ndarray, shape (M,)
        The first M = round(m · period / Δ) samples, m the largest whole number of periods
        that fits; M Δ differs from m · period by at most Δ / 2.
    """
    s = np.asarray(samples, dtype=float)
    v = np.asarray(values, dtype=float)
    if s.size < 2 or v.shape != s.shape:
        raise ValueError(f"samples {s.shape} and values {v.shape}: two arrays of shape (N,)")
    spacing = (s[-1] - s[0]) / (s.size - 1)
    length = s.size * spacing
    if not (math.isfinite(period) and 0.0 < period <= length * (1.0 + 1e-9)):
        raise ValueError(f"period = {period!r}: positive and at most the record length "
                         f"{length:g}")
    whole = math.floor(length / period * (1.0 + 1e-9))
    keep = min(s.size, int(round(whole * period / spacing)))
    return s[:keep], v[:keep]


def amplitude_spectrum(samples: np.ndarray, values: np.ndarray, unit: str,
                       window: str = "hann", remove_mean: bool = True,
                       n_fft: int | None = None, rtol: float = 1e-6) -> AmplitudeSpectrum:
    """Single-sided, coherent-gain-corrected amplitude spectrum (conventions: module docstring).

    Parameters
    ----------
    samples : numpy.ndarray, shape (N,)
        Strictly increasing sample positions (m) or times (s).
    values : numpy.ndarray, shape (N,)
        Signal values (e.g. contact force, N).
    unit : str
        Label of the frequency axis, ``"cycles/m"`` or ``"Hz"``.
    window : {"hann", "rectangular"}
        Window applied after the mean removal.
    remove_mean : bool
        Subtract the mean before windowing (default True).
    n_fft : int, optional
        DFT length >= N (zero padding); default N.
    rtol : float
        Uniform-spacing tolerance of :func:`uniform_samples`.

    Returns
    -------
    AmplitudeSpectrum
        Frequencies 0 .. 1/(2Δ) with bin spacing 1/(n_fft Δ) and amplitudes in the unit of
        ``values``.
    """
    if window not in WINDOWS:
        raise ValueError(f"window = {window!r}: one of {', '.join(WINDOWS)}")
    if unit not in ("cycles/m", "Hz"):
        raise ValueError(f"unit = {unit!r}: 'cycles/m' or 'Hz'")
    s, v, resampled = uniform_samples(samples, values, rtol)
    n = s.size
    n_fft = n if n_fft is None else int(n_fft)
    if n_fft < n:
        raise ValueError(f"n_fft = {n_fft}: at least the number of samples {n}")
    spacing = (s[-1] - s[0]) / (n - 1)
    mean = float(v.mean())
    x = v - mean if remove_mean else v
    w = signal.get_window("hann", n) if window == "hann" else np.ones(n)
    spectrum = np.abs(np.fft.rfft(x * w, n=n_fft)) / w.sum()
    spectrum[1:] *= 2.0
    if n_fft % 2 == 0:
        spectrum[-1] /= 2.0
    return AmplitudeSpectrum(
        frequencies=np.fft.rfftfreq(n_fft, d=spacing), amplitudes=spectrum, unit=unit,
        window=window, resolution=1.0 / (n * spacing), bin_spacing=1.0 / (n_fft * spacing),
        spacing=spacing, n_samples=n, mean=mean, mean_removed=remove_mean,
        resampled=resampled,
    )


def distance_spectrum(x: np.ndarray, values: np.ndarray, window: str = "hann",
                      remove_mean: bool = True, n_fft: int | None = None,
                      rtol: float = 1e-6) -> AmplitudeSpectrum:
    """Spectrum over distance (cycles/m) of a contact force sampled at wheel positions x.

    Used for the paper's Figs. 5, 10 and 11 (paper-reading §5). Pass only the evaluation window
    of a run, so that the lead-in and the track ends are left out.

    Parameters
    ----------
    x : numpy.ndarray, shape (N,)
        Wheel positions along the rail (m), strictly increasing.
    values : numpy.ndarray, shape (N,)
        Contact force of that wheel (N).
    window, remove_mean, n_fft, rtol
        As in :func:`amplitude_spectrum`.

    Returns
    -------
    AmplitudeSpectrum
        ``unit == "cycles/m"``; a component of wavelength λ (m) peaks at 1/λ.
    """
    return amplitude_spectrum(x, values, "cycles/m", window, remove_mean, n_fft, rtol)


def time_spectrum(t: np.ndarray, values: np.ndarray, window: str = "hann",
                  remove_mean: bool = True, n_fft: int | None = None,
                  rtol: float = 1e-6) -> AmplitudeSpectrum:
    """Spectrum over time (Hz) of a signal sampled at times t.

    Parameters
    ----------
    t : numpy.ndarray, shape (N,)
        Times (s), strictly increasing.
    values : numpy.ndarray, shape (N,)
        Signal values (e.g. contact force, N).
    window, remove_mean, n_fft, rtol
        As in :func:`amplitude_spectrum`.

    Returns
    -------
    AmplitudeSpectrum
        ``unit == "Hz"``.
    """
    return amplitude_spectrum(t, values, "Hz", window, remove_mean, n_fft, rtol)


def distance_to_time(spectrum: AmplitudeSpectrum, speed_kmh: float) -> AmplitudeSpectrum:
    """Re-express a distance spectrum (cycles/m) over time (Hz) for a constant speed: f = κ v.

    Parameters
    ----------
    spectrum : AmplitudeSpectrum
        A spectrum with ``unit == "cycles/m"``.
    speed_kmh : float
        The constant speed of the run (km/h), > 0.

    Returns
    -------
    AmplitudeSpectrum
        Same amplitudes; frequencies, resolution and bin spacing multiplied by v (m/s), and
        the sample spacing divided by it.
    """
    if spectrum.unit != "cycles/m":
        raise ValueError(f"spectrum unit {spectrum.unit!r}: expected 'cycles/m'")
    if not (math.isfinite(speed_kmh) and speed_kmh > 0.0):
        raise ValueError(f"speed_kmh = {speed_kmh!r}: a positive speed")
    v = kmh_to_ms(speed_kmh)
    return AmplitudeSpectrum(
        frequencies=spectrum.frequencies * v, amplitudes=spectrum.amplitudes, unit="Hz",
        window=spectrum.window, resolution=spectrum.resolution * v,
        bin_spacing=spectrum.bin_spacing * v, spacing=spectrum.spacing / v,
        n_samples=spectrum.n_samples, mean=spectrum.mean, mean_removed=spectrum.mean_removed,
        resampled=spectrum.resampled,
    )
