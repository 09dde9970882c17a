"""The rail irregularity profile of a parameter set, sampled for writing (``slabtrack
profile`` and :func:`slabtrack.profile`): the profile a run would use
(:func:`models.irregularity.make_profile` of the ``[irregularity]`` table) from ``start`` to
``end``, its samples (:func:`output_positions`), the CSV ``x_m,r_m`` (r > 0: a dip) that
``irregularity.kind = "file"`` reads back, and the PNG of the profile and its Welch PSD
against the target spectrum.

SciPy (the generators) is imported when a profile is made, not with this module.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from slabtrack.models.errors import InputError
from slabtrack.models.parameters import ParameterSet

if TYPE_CHECKING:
    from slabtrack.models.irregularity import Profile

NONE_SPACING_M = 0.1
"""Sample spacing of the written profile for ``kind = "none"`` (m): zeros, a template."""

CLI_NAMES = {"length": "--length", "range": "the profile from --start over --length",
             "out": "--out"}
"""What the command line calls the length, the range and the output file in errors."""


@dataclass(frozen=True, eq=False)
class ProfileResult:
    """A sampled rail irregularity profile.

    Attributes
    ----------
    params : ParameterSet
        The parameter set (its ``irregularity`` table made the profile).
    x_m : numpy.ndarray, shape (n,)
        Positions along the rail (m), from the start to the end, increasing.
    r_m : numpy.ndarray, shape (n,)
        The vertical irregularity r there (m; r > 0: a dip, the running surface lower).
    profile : models.irregularity.Profile
        The profile itself (callable at any position of its range).
    files : tuple of pathlib.Path
        The CSV and, with ``plot=True``, the PNG that :func:`slabtrack.profile` wrote
        (``out``), else empty.
    """

    params: ParameterSet
    x_m: np.ndarray
    r_m: np.ndarray
    profile: Profile
    files: tuple[Path, ...] = ()

    @property
    def rms_m(self) -> float:
        """Root mean square of the samples of r (m)."""
        return float(np.sqrt(np.mean(self.r_m**2)))

    @property
    def max_dip_m(self) -> float:
        """Largest dip, max(0, max r) (m)."""
        return max(0.0, float(np.max(self.r_m)))

    @property
    def max_rise_m(self) -> float:
        """Largest rise, max(0, -min r) (m)."""
        return max(0.0, float(-np.min(self.r_m)))

    def write_csv(self, path: str | Path) -> Path:
        """Write the CSV that ``slabtrack profile --out`` writes (header lines with the
        kind and the ``[irregularity]`` table, then ``x_m,r_m``).

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file.

        Returns
        -------
        pathlib.Path
        """
        from slabtrack.postprocess.profile_plot import write_profile_csv

        irregularity = self.params.irregularity
        header = [
            "slabtrack profile: vertical rail irregularity r (m) at x (m) along the rail; "
            "r > 0 is a dip (running surface lower)",
            f"kind = {irregularity.kind}; linear interpolation between these samples when "
            "read back with irregularity.kind = 'file'",
            "irregularity: " + json.dumps(irregularity.to_dict()),
        ]
        return write_profile_csv(Path(path), self.x_m, self.r_m, header)

    def plot(self, path: str | Path | None = None) -> Any:
        """The picture that ``slabtrack profile --plot`` writes as a PNG: r over x and,
        unless r is identically zero, its estimated PSD against the target S(Ω).

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write it as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.

        Examples
        --------
        >>> slabtrack.profile(length_m=50.0).plot("profile.png")  # doctest: +SKIP
        """
        from slabtrack.postprocess.figure_file import figure_or_png
        from slabtrack.postprocess.profile_plot import PROFILE_DPI, profile_figure

        args, title = _picture(self.profile, self.x_m, self.r_m)
        return figure_or_png(profile_figure(*args, title=title), path, PROFILE_DPI)


def rail_profile(params: ParameterSet, start_m: float, length_m: float,
                 names: dict[str, str] = CLI_NAMES) -> ProfileResult:
    """The profile of ``params.irregularity`` sampled from ``start_m`` over ``length_m``
    (checked numbers, m); ``names``: what the errors call the length and the range."""
    from slabtrack.models.irregularity import check_coverage, make_profile

    end = start_m + length_m
    profile = make_profile(params.irregularity, start_m, end)
    check_coverage(profile, start_m, end, names["range"])
    x = output_positions(profile, start_m, end, names["length"])
    return ProfileResult(params=params, x_m=x, r_m=np.asarray(profile(x), dtype=float),
                         profile=profile)


def output_positions(profile: Profile, start: float, end: float,
                     length_option: str = "--length") -> np.ndarray:
    """Positions (m) at which the profile is written, from ``start`` to ``end`` inclusive.

    Generated kinds: equally spaced, at most the generator's spacing (shortest wavelength /
    :data:`~models.irregularity.SAMPLES_PER_WAVELENGTH`); ``file``: the file's samples
    inside the range and the two ends; ``none``: every :data:`NONE_SPACING_M`.

    Raises
    ------
    models.errors.InputError
        More than :data:`~models.irregularity.MAX_SAMPLES` positions (naming
        ``length_option``).
    """
    from slabtrack.models.irregularity import (
        MAX_SAMPLES,
        SAMPLES_PER_WAVELENGTH,
        shortest_wavelength,
    )

    if profile.kind == "file":
        inside = profile.x[(profile.x > start) & (profile.x < end)]
        return np.concatenate(([start], inside, [end]))
    wavelength = shortest_wavelength(profile)
    spacing = (NONE_SPACING_M if wavelength is None
               else wavelength / SAMPLES_PER_WAVELENGTH)
    intervals = max(1, math.ceil((end - start) / spacing * (1.0 - 1e-12)))
    if intervals + 1 > MAX_SAMPLES:
        raise InputError(f"{length_option} = {end - start:g}: {intervals + 1} samples at "
                         f"{spacing:g} m, more than {MAX_SAMPLES}; give a shorter length")
    return np.linspace(start, end, intervals + 1)


def _picture(profile: Profile, x: np.ndarray, r: np.ndarray) -> tuple[tuple[Any, ...], str]:
    """The arguments (but the title) of :func:`postprocess.profile_plot.profile_figure` for
    ``slabtrack profile --plot``, and the title; a PSD panel unless r is identically zero."""
    from slabtrack.models.irregularity import estimate_psd

    params = profile.params
    estimate = target = None
    line_at = None
    if np.any(r != 0.0) and x.size >= 16:
        xu, ru = x, r
        if profile.kind == "file":  # resample the file's samples evenly for Welch
            xu = np.linspace(x[0], x[-1], max(16, math.ceil((x[-1] - x[0])
                                                             / float(np.median(np.diff(x))))))
            ru = np.asarray(profile(xu), dtype=float)
        estimate = estimate_psd(xu, ru)
    if profile.spectrum is not None and profile.band is not None:
        omega = np.geomspace(profile.band[0], profile.band[1], 200)
        target = (omega, np.asarray(profile.spectrum(omega)))
    if profile.kind == "harmonic":
        line_at = 2.0 * math.pi / params.wavelength
    what = {"none": "no irregularity (r = 0)",
            "harmonic": f"harmonic: amplitude {params.amplitude:g} m, wavelength "
                        f"{params.wavelength:g} m, phase {params.phase:g} rad",
            "psd": f"PSD {params.psd}, seed {params.seed}, wavelengths "
                   f"{params.wavelength_min:g}-{params.wavelength_max:g} m",
            "file": f"file {params.file}"}[profile.kind]
    return ((x, r, estimate, target, profile.band, line_at),
            f"rail irregularity (r > 0: dip), {what}")
