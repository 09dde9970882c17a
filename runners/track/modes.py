"""Natural modes of the track: undamped natural frequencies from the mass and stiffness
matrices that Exudyn assembles (``mbs.ComputeLinearizedSystem``), solved with scipy's sparse
shift-invert Lanczos; each mode labelled by an energy / shape criterion (:func:`label_mode`)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from slabtrack.models.analytical import pinned_pinned_frequency
from slabtrack.models.beam_matrices import (
    bending_stiffness,
    consistent_mass,
    shape_functions,
    winkler_foundation,
)
from slabtrack.models.errors import InputError, SimulationError
from slabtrack.models.parameters import ParameterSet
from slabtrack.postprocess.mode_families import ModeFamily, mode_families
from slabtrack.runners.track.system import (
    TRACK_LIBRARIES,
    Assembled,
    assemble,
)
from slabtrack.runners.versions import library_versions

MODE_LABELS = ("slab bounce", "slab pitch", "slab bending", "rail on pads", "rail bending",
               "pinned-pinned", "rail end")
"""Labels of :func:`label_mode`."""


@dataclass(frozen=True)
class ModeEnergy:
    """Energy and shape measures of one mode shape (fractions, -).

    Attributes
    ----------
    rail_kinetic : float
        Rail share of the kinetic energy.
    pad_strain, rail_strain, slab_bending_strain, bearing_strain : float
        Shares of the strain energy in the pads, rail bending, slab bending, slab bearing.
    slab_translation, slab_rotation : float
        Shares of the slabs' ∫ w² dx in rigid translation and rigid rotation of each slab
        (the rest is slab bending).
    pad_node_ratio : float
        RMS rail deflection at the pad nodes over the RMS rail deflection at all rail nodes.
    rail_end_fraction : float
        Share of the rail's Σ w² (over its nodes) within 2 l_p of either rail end.
    rail_wavelength : float
        Dominant wavelength of the rail deflection (m): the peak of the discrete Fourier
        transform of the rail's nodal w (inf for a rail moving in one piece).
    rail_wavelength_ratio : float
        rail_wavelength / (2 l_p) (-): 1 for the pinned-pinned wavelength.
    """

    rail_kinetic: float
    pad_strain: float
    rail_strain: float
    slab_bending_strain: float
    bearing_strain: float
    slab_translation: float
    slab_rotation: float
    pad_node_ratio: float
    rail_end_fraction: float
    rail_wavelength: float
    rail_wavelength_ratio: float


def label_mode(energy: ModeEnergy) -> str:
    """Dominant motion of a mode, from its :class:`ModeEnergy`.

    Criterion (documented choice, thresholds not tuned to any result):

    * rail modes (rail_kinetic >= 0.5): ``rail end`` if more than half of the rail motion is
      within 2 l_p of a rail end (modes of the free rail overhang, an artefact of the finite
      track); else ``pinned-pinned`` if the rail bends with a wavelength of 2 l_p (within
      15 %) and moves less at the pads than elsewhere (pad_node_ratio < 0.75): the rail bends
      between the pads as between supports, the lower edge of the pinned-pinned stop band
      (above it, modes of the same wavelength have their antinodes at the pads, ratio > 1);
      else
      ``rail on pads`` if the pads store more strain energy than rail bending; else
      ``rail bending``;
    * slab modes: ``slab bending`` if less than half of the slabs' ∫ w² dx is rigid motion of
      each slab; else ``slab bounce`` (rigid translation dominant) or ``slab pitch``. A uniform
      free slab on a Winkler bearing has the same bounce and pitch frequency sqrt(k_s/m_s), so
      within a cluster of near-equal frequencies this split is a property of the computed
      basis, not of the physics.
    """
    if energy.rail_kinetic >= 0.5:
        if energy.rail_end_fraction > 0.5:
            return "rail end"
        if energy.pad_node_ratio < 0.75 and abs(energy.rail_wavelength_ratio - 1.0) < 0.15:
            return "pinned-pinned"
        if energy.pad_strain >= energy.rail_strain:
            return "rail on pads"
        return "rail bending"
    if energy.slab_translation + energy.slab_rotation < 0.5:
        return "slab bending"
    return "slab bounce" if energy.slab_translation >= energy.slab_rotation else "slab pitch"


def _element_energy(x_nodes: np.ndarray, w: np.ndarray, th: np.ndarray,
                    matrix: Any) -> np.ndarray:
    """Σ q_e^T A(h_e) q_e over the elements of a beam for every mode, ``matrix(h)`` the 4 x 4
    element matrix of an element of length h (elements may differ in length); ``w``, ``th``
    of shape (n_nodes, n_modes), result shape (n_modes,)."""
    q = np.stack([w[:-1], th[:-1], w[1:], th[1:]], axis=1)  # (n_el, 4, n_modes)
    lengths = np.diff(x_nodes)
    unique, inverse = np.unique(np.round(lengths, 12), return_inverse=True)
    blocks = np.stack([matrix(h) for h in unique])[inverse]  # (n_el, 4, 4)
    return np.einsum("eim,eij,ejm->m", q, blocks, q)


def _mode_energies(asm: Assembled, phi: np.ndarray) -> list[ModeEnergy]:
    """:class:`ModeEnergy` of every column of ``phi`` (shape (n_coordinates, n_modes))."""
    p = asm.handles.params
    h_r = asm.handles.rail_element_length
    total_t = np.einsum("im,im->m", phi, asm.M @ phi)
    total_v = np.einsum("im,im->m", phi, asm.K @ phi)
    w_r, th_r = phi[asm.rail_w], phi[asm.rail_w + 1]
    rail_t = _element_energy(asm.handles.rail_x, w_r, th_r,
                             lambda h: consistent_mass(p.rail.m_r, h))
    rail_v = _element_energy(asm.handles.rail_x, w_r, th_r,
                             lambda h: bending_stiffness(p.rail.EI, h))

    def k_bend(h):
        return bending_stiffness(p.slab.EI, h)

    def k_bear(h):
        return winkler_foundation(p.slab.k_s, h)

    def gram(h):
        return consistent_mass(1.0, h)

    n_modes = phi.shape[1]
    slab_bend, slab_bear = np.zeros(n_modes), np.zeros(n_modes)
    trans, rot, total_w2 = np.zeros(n_modes), np.zeros(n_modes), np.zeros(n_modes)
    w_pad_slab = []
    for idx, xs in zip(asm.slab_w, asm.handles.slab_x):
        w, th = phi[idx], phi[idx + 1]
        slab_bend += _element_energy(xs, w, th, k_bend)
        slab_bear += _element_energy(xs, w, th, k_bear)
        # rigid translation (w = 1, θ = 0) and rotation (w = x - x_c, θ = 1) of the slab,
        # orthogonal in ∫ w² dx about the slab centre
        length = xs[-1] - xs[0]
        h_e = np.diff(xs)[:, None]
        integral_w = (h_e / 2 * (w[:-1] + w[1:]) + h_e**2 / 12 * (th[:-1] - th[1:])).sum(0)
        xc = xs - 0.5 * (xs[0] + xs[-1])
        integral_xw = _first_moment(xs, xc, w, th)
        trans += integral_w**2 / length
        rot += integral_xw**2 / (length**3 / 12.0)
        total_w2 += _element_energy(xs, w, th, gram)
        w_pad_slab.append(w)
    mesh = asm.handles.mesh
    w_slab_at_pad = np.array([w_pad_slab[s][j] for s, j in zip(mesh.pad_slab,
                                                                mesh.pad_slab_node)])
    w_rail_at_pad = w_r[mesh.pad_rail_node]
    pad_v = p.pads.k_p * ((w_rail_at_pad - w_slab_at_pad) ** 2).sum(0)
    rms_all = np.sqrt((w_r**2).mean(0))
    rms_all[rms_all == 0.0] = 1.0
    ratio = np.sqrt((w_rail_at_pad**2).mean(0)) / rms_all
    total_w2[total_w2 == 0.0] = 1.0
    x_r = asm.handles.rail_x
    spectrum = np.abs(np.fft.rfft(w_r - w_r.mean(0), axis=0))
    k_peak = np.fft.rfftfreq(w_r.shape[0], d=h_r)[np.argmax(spectrum, axis=0)]
    with np.errstate(divide="ignore"):
        wavelength = np.where(k_peak > 0.0, 1.0 / k_peak, math.inf)
    near_end = (x_r < 2.0 * p.pads.l_p) | (x_r > x_r[-1] - 2.0 * p.pads.l_p)
    end_fraction = (w_r[near_end] ** 2).sum(0) / np.maximum((w_r**2).sum(0), 1e-300)
    return [ModeEnergy(
        rail_kinetic=float(rail_t[i] / total_t[i]), pad_strain=float(pad_v[i] / total_v[i]),
        rail_strain=float(rail_v[i] / total_v[i]),
        slab_bending_strain=float(slab_bend[i] / total_v[i]),
        bearing_strain=float(slab_bear[i] / total_v[i]),
        slab_translation=float(trans[i] / total_w2[i]),
        slab_rotation=float(rot[i] / total_w2[i]), pad_node_ratio=float(ratio[i]),
        rail_end_fraction=float(end_fraction[i]), rail_wavelength=float(wavelength[i]),
        rail_wavelength_ratio=float(wavelength[i] / (2.0 * p.pads.l_p)))
        for i in range(n_modes)]


def _first_moment(xs: np.ndarray, xc: np.ndarray, w: np.ndarray, th: np.ndarray
                  ) -> np.ndarray:
    """∫ (x - x_c) w dx over a slab for the Hermite field of every mode (Gauss quadrature,
    3 points per element; elements may differ in length); ``w``, ``th`` of shape
    (n_nodes, n_modes), result shape (n_modes,)."""
    gx, gw = np.polynomial.legendre.leggauss(3)
    h = np.diff(xs)[:, None]
    total = np.zeros(w.shape[1])
    for xg, wg in zip(gx, gw):
        xi = 0.5 * (xg + 1.0)
        n = shape_functions(xi, 1.0)  # the θ entries scale with each element's length
        w_g = n[0] * w[:-1] + n[1] * h * th[:-1] + n[2] * w[1:] + n[3] * h * th[1:]
        x_g = xc[:-1, None] + xi * h
        total += (0.5 * h * wg * x_g * w_g).sum(0)
    return total


@dataclass(frozen=True, eq=False)
class ModesResult:
    """Lowest natural modes of the undamped track.

    Attributes
    ----------
    params : ParameterSet
        Parameters of the run.
    frequencies_hz : numpy.ndarray, shape (count,)
        Natural frequencies (Hz), ascending.
    labels : tuple of str
        Dominant motion of each mode (:func:`label_mode`).
    energies : tuple of ModeEnergy
        The measures the labels were taken from.
    rail_x : numpy.ndarray
        Rail node positions (m).
    rail_shapes : numpy.ndarray, shape (count, n_rail_nodes)
        Rail w of each mode shape (mass-normalised, sign arbitrary).
    method : str
        How the frequencies were computed.
    n_coordinates : int
        Number of ODE2 coordinates.
    f_max_hz : float or None
        The modes are all those up to this frequency (Hz); None: the lowest ``count``.
    solve_time_s : float
        Wall time of the eigen solve and the labelling (s).
    """

    params: ParameterSet
    frequencies_hz: np.ndarray
    labels: tuple[str, ...]
    energies: tuple[ModeEnergy, ...]
    rail_x: np.ndarray
    rail_shapes: np.ndarray
    method: str
    n_coordinates: int
    versions: dict[str, str] = field(default_factory=dict)
    f_max_hz: float | None = None
    solve_time_s: float = 0.0

    @property
    def families(self) -> list[ModeFamily]:
        """Runs of modes with the same label (:func:`postprocess.mode_families.mode_families`)."""
        return mode_families(self.frequencies_hz, self.labels)

    def plot(self, path: str | Path | None = None) -> Any:
        """The natural frequencies over their index, coloured by label, with the values
        written (each mode's up to a dozen modes, else each family's range), and the rail
        shapes of the lowest four modes.

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Where to write it as a PNG.

        Returns
        -------
        matplotlib.figure.Figure or pathlib.Path
            The figure, or with ``path`` the path written.

        Raises
        ------
        InputError
            A ``path`` that cannot be written (:func:`postprocess.figure_file.figure_or_png`).

        Examples
        --------
        >>> slabtrack.modes(count=8).plot("modes.png")  # doctest: +SKIP
        """
        from slabtrack.postprocess.figure_file import figure_or_png
        from slabtrack.postprocess.track_plots import TRACK_PLOT_DPI, modes_figure

        upto = ("" if self.f_max_hz is None else f" up to {self.f_max_hz:.0f} Hz")
        title = (f"{self.frequencies_hz.size} natural modes of the track{upto}, k_p = "
                 f"{self.params.pads.k_p:g} N/m, k_s = {self.params.slab.k_s:g} N/m²")
        figure = modes_figure(self.frequencies_hz, self.labels, self.families, self.rail_x,
                              self.rail_shapes, title=title)
        return figure_or_png(figure, path, TRACK_PLOT_DPI)

    def to_dict(self) -> dict[str, Any]:
        """The result as ``slabtrack modes --format json`` prints it.

        Returns
        -------
        dict
            JSON-serialisable: ``f_max_hz`` (Hz, None with a mode count), ``families`` (label,
            ``f_min_hz``, ``f_max_hz``, ``count``, ``first_index`` of each), ``modes`` (per
            mode its 1-based ``index``, ``frequency_hz``, ``label`` and energy measures, a
            non-finite one as None), ``method``, ``n_coordinates``, ``solve_time_s`` (s),
            ``parameters`` (:meth:`ParameterSet.to_dict`) and ``versions``.
        """
        return {
            "f_max_hz": self.f_max_hz,
            "families": [f.to_dict() for f in self.families],
            "modes": [{"index": i + 1, "frequency_hz": float(f), "label": lab,
                       **{k: (float(v) if math.isfinite(v) else None)
                          for k, v in vars(e).items()}}
                      for i, (f, lab, e) in enumerate(zip(self.frequencies_hz, self.labels,
                                                          self.energies))],
            "method": self.method, "n_coordinates": self.n_coordinates,
            "solve_time_s": self.solve_time_s,
            "parameters": self.params.to_dict(), "versions": self.versions,
        }


DEFAULT_FMAX_FACTOR = 1.25
"""Default upper frequency of :func:`track_modes`: this factor times the pinned-pinned
frequency (π / l_p)² √(EI / m_r) / 2π of the parameters (1800 Hz at the baseline), so that
the rail-on-pads (~207 Hz) and pinned-pinned (~1427 Hz) families are listed."""

SLICE_MODES = 60
"""Modes per shift-invert window of :func:`eigen_below`. Measured 2026-12-17 on the default
102 m track (1770 coordinates, 428 modes up to 1800 Hz, 12 windows) on two cores shared with
other jobs (load 4-5): 2.3 s with one BLAS thread (``OPENBLAS_NUM_THREADS=1``), 5.8-7.5 s
with OpenBLAS's default threads (ARPACK's eigenvector step then waits for the busy cores);
windows of 40 or 100 were slower; the dense ``scipy.linalg.eigh`` of all 1770 modes took
26-30 s."""


def default_f_max(params: ParameterSet) -> float:
    """:data:`DEFAULT_FMAX_FACTOR` times the pinned-pinned frequency of ``params`` (Hz)."""
    return DEFAULT_FMAX_FACTOR * pinned_pinned_frequency(params.rail.EI, params.rail.m_r,
                                                         params.pads.l_p)


def start_vector(n: int) -> np.ndarray:
    """The Lanczos start vector of every ``eigsh`` call: random (so that no mode is
    orthogonal to it, as a symmetric vector would be to the track's antisymmetric modes) but
    always the same, so that a repeated command prints the same digits (ARPACK's own start
    vector is drawn anew each call, which moved the energy shares of the near-degenerate slab
    modes by up to 1e-8 between two runs)."""
    return np.random.default_rng(20161).standard_normal(n)


def eigen_below(K: Any, M: Any, lam_max: float, block: int = SLICE_MODES
                ) -> tuple[np.ndarray, np.ndarray]:
    """Every eigenpair of K φ = λ M φ with λ <= ``lam_max`` (K, M sparse, symmetric, M
    positive definite, K positive semi-definite), ascending.

    Spectrum slicing with shift-invert Lanczos (scipy ``eigsh``): each window returns the
    ``block`` eigenvalues nearest its shift σ, so every eigenvalue closer to σ than the
    farthest one returned, r, is among them; the window keeps those in (σ - r, σ + r) above
    the part already covered, and the next shift is placed 0.8 r above the covered end. A
    window whose lower end leaves a gap is repeated with its shift halfway back. The first
    shift is -1 (below the spectrum).
    """
    n = K.shape[0]
    if n <= block + 2:
        import scipy.linalg as sla

        vals, vecs = sla.eigh(K.toarray(), M.toarray())
        keep = vals <= lam_max
        return vals[keep], vecs[:, keep]
    covered, sigma = -math.inf, -1.0
    values, vectors = [], []
    while covered <= lam_max:
        vals, vecs = spla.eigsh(K, k=block, M=M, sigma=sigma, which="LM", v0=start_vector(n))
        reach = float(np.max(np.abs(vals - sigma))) * (1.0 - 1e-6)
        if covered > -math.inf and sigma - reach > covered:
            sigma = covered + 0.5 * (sigma - covered)
            continue
        keep = (vals >= covered) & (vals < sigma + reach)
        values.append(vals[keep])
        vectors.append(vecs[:, keep])
        covered, sigma = sigma + reach, sigma + 1.8 * reach
        if len(values) > 4 * n // block + 10:
            raise SimulationError("eigen_below: the spectrum slicing does not advance")
    vals, vecs = np.concatenate(values), np.hstack(vectors)
    order = np.argsort(vals)
    keep = vals[order] <= lam_max
    return vals[order][keep], vecs[:, order][:, keep]


def track_modes(params: ParameterSet, count: int | None = None,
                f_max_hz: float | None = None) -> ModesResult:
    """Natural frequencies of the undamped track, each labelled: every mode up to
    ``f_max_hz`` (default :func:`default_f_max`), or with ``count`` the lowest ``count``.

    Mass and stiffness matrices are those Exudyn assembles for the system built by
    :func:`models.exudyn.track.build_track` (``mbs.ComputeLinearizedSystem``); the eigenproblem
    K φ = ω² M φ is solved by scipy's ``eigsh`` in shift-invert mode: about ω² = -1 for the
    lowest ``count`` (K is positive definite because every slab rests on its bearing), in
    windows up to ``f_max_hz`` otherwise (:func:`eigen_below`).

    Parameters
    ----------
    params : ParameterSet
        Track parameters.
    count : int, optional
        Number of modes (>= 1, fewer than the number of coordinates).
    f_max_hz : float, optional
        Upper frequency (Hz, > 0); not with ``count``.

    Returns
    -------
    ModesResult

    Raises
    ------
    models.errors.InputError
        If count is not a whole number in range, f_max_hz not a positive finite number, or
        both are given.
    """
    if count is not None and f_max_hz is not None:
        raise InputError("give the number of modes (count) or an upper frequency (f_max_hz), "
                         "not both")
    asm = assemble(params)
    n = asm.K.shape[0]
    t0 = time.perf_counter()
    if count is not None:
        if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count < n - 1:
            raise InputError(f"count = {count!r}: a whole number of modes from 1 to {n - 2}")
        vals, vecs = spla.eigsh(asm.K, k=count, M=asm.M, sigma=-1.0, which="LM",
                                v0=start_vector(n))
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
        method = "scipy eigsh (shift-invert) on M, K from Exudyn ComputeLinearizedSystem"
    else:
        if f_max_hz is None:
            f_max_hz = default_f_max(params)
        if (isinstance(f_max_hz, bool) or not isinstance(f_max_hz, (int, float))
                or not math.isfinite(f_max_hz) or f_max_hz <= 0.0):
            raise InputError(f"f_max_hz = {f_max_hz!r}: a frequency in Hz, a finite number > 0")
        f_max_hz = float(f_max_hz)
        # one BLAS thread: the windows' small dense Lanczos steps lose to thread overhead
        # (measured 3.0 s against 3.7-3.9 s with OpenBLAS's threads, 2 cores, partly loaded)
        with threadpool_limits(1, user_api="blas"):
            vals, vecs = eigen_below(asm.K, asm.M, (2.0 * math.pi * f_max_hz) ** 2)
        method = ("scipy eigsh (shift-invert, spectrum slicing up to "
                  f"{f_max_hz:g} Hz) on M, K from Exudyn ComputeLinearizedSystem")
    energies = tuple(_mode_energies(asm, vecs))
    return ModesResult(
        params=params, frequencies_hz=np.sqrt(np.abs(vals)) / (2.0 * math.pi),
        labels=tuple(label_mode(e) for e in energies), energies=energies,
        rail_x=asm.handles.rail_x.copy(), rail_shapes=vecs[asm.rail_w, :].T.copy(),
        method=method, n_coordinates=n, versions=library_versions(*TRACK_LIBRARIES),
        f_max_hz=f_max_hz if count is None else None,
        solve_time_s=time.perf_counter() - t0)
