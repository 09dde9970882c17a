"""Rail point receptance from the assembled M, K, D matrices of the track (Exudyn's
``mbs.ComputeLinearizedSystem``), with a loss factor."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse.linalg as spla

from slabtrack.models.errors import InputError
from slabtrack.models.exudyn.track import observation_points
from slabtrack.models.parameters import ParameterSet
from slabtrack.runners.output_paths import output_dir
from slabtrack.runners.track.limits import DEFAULT_LOSS_FACTOR
from slabtrack.runners.track.system import (
    TRACK_LIBRARIES,
    assemble,
)
from slabtrack.runners.versions import library_versions


@dataclass(frozen=True, eq=False)
class ReceptanceResult:
    """Vertical point receptance of the rail.

    Attributes
    ----------
    params : ParameterSet
        Parameters of the run.
    frequencies_hz : numpy.ndarray, shape (n_freq,)
        Frequencies (Hz).
    points_m : tuple of float
        Rail positions (m): (over a pad, mid-span) near the centre.
    point_names : tuple of str
        ``("above_pad", "mid_span")``.
    values : numpy.ndarray of complex, shape (n_points, n_freq)
        Receptance w/F (m/N), force and deflection both positive down.
    loss_factor : float
        Structural loss factor η: K is replaced by (1 + iη) K (-).
    damping : str
        Description of the damping used.
    versions : dict of str to str
        Versions of Exudyn, NumPy and SciPy that computed it.
    files : tuple of pathlib.Path
        ``receptance.csv`` and ``receptance.png`` when they were written
        (:func:`slabtrack.receptance` with ``out_dir``), else empty.
    """

    params: ParameterSet
    frequencies_hz: np.ndarray
    points_m: tuple[float, ...]
    point_names: tuple[str, ...]
    values: np.ndarray
    loss_factor: float
    damping: str
    versions: dict[str, str] = field(default_factory=dict)
    files: tuple[Path, ...] = ()

    @property
    def magnitude(self) -> np.ndarray:
        """|w/F| (m/N), shape (n_points, n_freq)."""
        return np.abs(self.values)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of w/F (degrees, 0 at quasi-static), shape (n_points, n_freq)."""
        return np.degrees(np.angle(self.values))

    @property
    def peaks(self) -> dict[str, tuple[float, float] | None]:
        """The slab-on-bearing, rail-on-pads and pinned-pinned peaks, (f in Hz, |w/F| in
        m/N) or None where not found, as ``slabtrack receptance`` prints and marks them
        (:func:`postprocess.receptance_plot.receptance_peaks`)."""
        from slabtrack.postprocess.receptance_plot import receptance_peaks

        return receptance_peaks(self)

    def plot(self, path: str | Path | None = None) -> Any:
        """The |w/F| and phase over frequency with the marked peaks that ``slabtrack
        receptance`` writes as ``receptance.png``.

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
        >>> slabtrack.receptance().plot("receptance.png")  # doctest: +SKIP
        """
        from slabtrack.postprocess.figure_file import figure_or_png
        from slabtrack.postprocess.receptance_plot import RECEPTANCE_DPI, receptance_figure

        args = (self.frequencies_hz, dict(zip(self.point_names, self.values)), self.peaks)
        title = (f"rail receptance, k_p = {self.params.pads.k_p:g} N/m, "
                 f"k_s = {self.params.slab.k_s:g} N/m², η = {self.loss_factor:g}")
        return figure_or_png(receptance_figure(*args, title=title), path, RECEPTANCE_DPI)


def default_frequencies(f_min: float = 10.0, f_max: float = 3000.0,
                        count: int = 400) -> np.ndarray:
    """Logarithmic frequency grid (Hz) from f_min to f_max."""
    return np.geomspace(f_min, f_max, count)


def receptance(params: ParameterSet, freqs: np.ndarray | None = None,
               loss_factor: float = DEFAULT_LOSS_FACTOR) -> ReceptanceResult:
    """Vertical point receptance of the rail above a pad and at mid-span near the centre.

    H(ω) = [K (1 + iη) + iω D - ω² M]⁻¹ at the loaded rail node, with M, K, D assembled by
    Exudyn (``ComputeLinearizedSystem``). D contains the pad damping c_p and the bearing
    damping c_s of the parameters. Because the paper's track is undamped (c_p = c_s = 0), a
    small structural loss factor η (default 0.05) is added to the whole stiffness matrix so
    that the curve is finite and the waves reflected by the rail ends 50 m away are damped;
    ``loss_factor=0`` gives the undamped (or viscously damped only) receptance.

    Parameters
    ----------
    params : ParameterSet
        Track parameters.
    freqs : numpy.ndarray, optional
        Frequencies (Hz, > 0); default :func:`default_frequencies` (10..3000 Hz, 400 points).
    loss_factor : float, optional
        Structural loss factor η >= 0 (-).

    Returns
    -------
    ReceptanceResult
    """
    f = default_frequencies() if freqs is None else np.asarray(freqs, dtype=float)
    if f.ndim != 1 or f.size < 1 or not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise InputError("frequencies: a non-empty list of finite values > 0 (Hz)")
    if not (math.isfinite(loss_factor) and loss_factor >= 0.0):
        raise InputError(f"loss factor = {loss_factor!r}: a finite number >= 0 (-)")
    asm = assemble(params)
    points = observation_points(params)
    dofs = [int(asm.rail_w[asm.handles.rail_node_at(x)]) for x in points]
    rhs = np.zeros((asm.K.shape[0], len(dofs)), dtype=complex)
    for col, dof in enumerate(dofs):
        rhs[dof, col] = 1.0
    k_c = (asm.K * (1.0 + 1j * loss_factor)).tocsc()
    values = np.empty((len(dofs), f.size), dtype=complex)
    for i, fi in enumerate(f):
        omega = 2.0 * math.pi * fi
        dyn = (k_c + (1j * omega) * asm.D - omega**2 * asm.M).tocsc()
        sol = spla.splu(dyn).solve(rhs)
        values[:, i] = [sol[dof, col] for col, dof in enumerate(dofs)]
    damping = (f"structural loss factor eta = {loss_factor:g} on K; viscous c_p = "
               f"{params.pads.c_p:g} N s/m, c_s = {params.slab.c_s:g} N s/m^2")
    return ReceptanceResult(params=params, frequencies_hz=f, points_m=points,
                            point_names=("above_pad", "mid_span"), values=values,
                            loss_factor=float(loss_factor), damping=damping,
                            versions=library_versions(*TRACK_LIBRARIES))


def write_receptance(result: ReceptanceResult, out_dir: str | Path, option: str = "--out"
                     ) -> tuple[Path, Path]:
    """Write ``receptance.csv`` and ``receptance.png`` (what ``slabtrack receptance`` writes)
    into ``out_dir``, checked first (errors name ``option``); return both paths."""
    from slabtrack.postprocess.receptance_plot import write_receptance_csv

    out = output_dir(out_dir, option)
    out.mkdir(parents=True, exist_ok=True)
    peaks = result.peaks
    named = dict(zip(result.point_names, result.values))
    header = [
        "slabtrack receptance: rail vertical point receptance w/F (m/N), both positive down",
        f"points: above_pad x = {result.points_m[0]:g} m, mid_span x = {result.points_m[1]:g} m",
        f"damping: {result.damping}",
        "peaks: " + ", ".join(f"{k} {v[0]:.1f} Hz" if v else f"{k} not found"
                              for k, v in peaks.items()),
        "parameters: " + json.dumps(result.params.to_dict()),
    ]
    csv_path = write_receptance_csv(out / "receptance.csv", result.frequencies_hz, named,
                                    header)
    return csv_path, result.plot(out / "receptance.png")
