"""Power spectral densities of the vertical rail profile (``irregularity.psd``).

Convention (every spectrum here is written in it): S(Ω) is the **one-sided** PSD over the
angular wavenumber Ω >= 0 in rad/m, in m²/(rad/m), so that the variance of the profile in a
band is the integral of S over that band::

    var(r; Ω_1 <= Ω <= Ω_2) = ∫_{Ω_1}^{Ω_2} S(Ω) dΩ.

Most papers print the formulas below without saying whether they are one- or two-sided; the
one-sided reading is also that of public cosine-sum generators that use them with component
amplitudes √(2 S ΔΩ) (a cosine of amplitude a carries the variance a²/2 = S ΔΩ). Both
families are one formula::

    S(Ω) = k A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))

- **US FRA track classes 1-6, vertical profile** (Federal Railroad Administration): k = 0.25,
  Ω_r = 0, Ω_c = 0.8245 rad/m, A_v = 1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339 cm²·rad/m
  for classes 1-6. The constants are tabulated in cm²·rad/m (S then comes out in
  cm²/(rad/m)); here they are converted to m²·rad/m by 1 cm² = 1e-4 m²: A_v = 1.2107e-4 ...
  0.0339e-4 m·rad. Source as read: the FRA spectrum in D. Cantero's TTB-2D
  (github.com/DanielCanteroNTNU/TTB-2D, ``A04_Options.m``, "FRA version 2"; SoftwareX 20,
  2022, doi:10.1016/j.softx.2022.101253), which takes it from A. R. B. Berawi, *Improving
  railway track maintenance using power spectral density (PSD)*, doctoral thesis, FEUP
  (University of Porto), and converts with the same factor 1e-4; the same values in
  m²·rad/m and the same k and Ω_c in other public vehicle-track codes.
- **German high-speed spectra** (low and high disturbance): k = 1, Ω_c = 0.8246 rad/m,
  Ω_r = 0.0206 rad/m, A_v = 4.032e-7 m·rad (low) and 1.080e-6 m·rad (high). Source as read:
  TTB-2D ``A04_Options.m`` ("German spectra for high-speed", citing W. W. Guo, H. Xia,
  G. De Roeck, K. Liu, *Integral model for train-track-bridge interaction on the Sesia
  viaduct*, Computers & Structures 112-113 (2012) 205-216) for the low-disturbance constants
  as printed (TTB-2D then multiplies A_v by conversion factors of its own, not used here),
  and public generators that list both levels (low 4.032e-7, high 10.80e-7 = 1.080e-6 m·rad,
  with the same Ω_c and Ω_r).

The original FRA report and the German (DB) documents were not read directly: the constants
are checked against the secondary sources named above, which agree with each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RoughnessPsd:
    """One-sided vertical-profile PSD S(Ω) = k A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)).

    Attributes
    ----------
    name : str
        Value of ``irregularity.psd``, e.g. ``"fra6"``.
    A_v : float
        Roughness coefficient (m·rad, i.e. m²·rad/m).
    omega_c : float
        Critical (cut-off) wavenumber Ω_c (rad/m).
    omega_r : float
        Second cut-off Ω_r (rad/m); 0 for the FRA spectra.
    k : float
        Factor k (0.25 for the FRA spectra, 1 for the German ones).
    source : str
        Where the constants come from (see the module docstring).
    """

    name: str
    A_v: float
    omega_c: float
    omega_r: float
    k: float
    source: str

    def __call__(self, omega: np.ndarray | float) -> np.ndarray | float:
        """S(Ω) in m²/(rad/m) at the angular wavenumbers ``omega`` (rad/m, > 0)."""
        w2 = np.asarray(omega, dtype=float) ** 2
        value = self.k * self.A_v * self.omega_c**2 / ((w2 + self.omega_r**2)
                                                        * (w2 + self.omega_c**2))
        return float(value) if np.ndim(omega) == 0 else value

    def band_variance(self, omega_1: float, omega_2: float) -> float:
        """∫ S(Ω) dΩ over [omega_1, omega_2] (m²), in closed form.

        Partial fractions: Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)) = Ω_c²/(Ω_c² − Ω_r²) ·
        [1/(Ω² + Ω_r²) − 1/(Ω² + Ω_c²)], and ∫ dΩ/(Ω² + a²) = atan(Ω/a)/a (−1/Ω for a = 0).

        Parameters
        ----------
        omega_1, omega_2 : float
            Band edges in rad/m, 0 < omega_1 <= omega_2.
        """
        if not 0.0 < omega_1 <= omega_2:
            raise ValueError(f"band [{omega_1}, {omega_2}] rad/m: need 0 < omega_1 <= omega_2")

        def antiderivative(w: float) -> float:
            return (_inverse_square_integral(w, self.omega_r)
                    - _inverse_square_integral(w, self.omega_c))

        scale = self.k * self.A_v * self.omega_c**2 / (self.omega_c**2 - self.omega_r**2)
        return scale * (antiderivative(omega_2) - antiderivative(omega_1))


def _inverse_square_integral(w: float, a: float) -> float:
    """An antiderivative of 1/(w² + a²): atan(w/a)/a, or −1/w for a = 0."""
    return -1.0 / w if a == 0.0 else math.atan(w / a) / a


_FRA_SOURCE = ("FRA vertical profile, class {n}; A_v = {a} cm^2 rad/m = {a}e-4 m rad "
               "(Berawi, FEUP thesis, via TTB-2D A04_Options.m)")
_FRA_A_V_CM2 = (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339)
"""A_v of FRA classes 1-6 as tabulated, in cm²·rad/m."""

CM2_TO_M2 = 1.0e-4
"""m² per cm² (exact)."""

SPECTRA: dict[str, RoughnessPsd] = {
    **{f"fra{n}": RoughnessPsd(f"fra{n}", a * CM2_TO_M2, 0.8245, 0.0, 0.25,
                               _FRA_SOURCE.format(n=n, a=a))
       for n, a in enumerate(_FRA_A_V_CM2, start=1)},
    "german-low": RoughnessPsd("german-low", 4.032e-7, 0.8246, 0.0206, 1.0,
                               "German high-speed spectrum, low disturbance (Guo et al. 2012 "
                               "via TTB-2D A04_Options.m)"),
    "german-high": RoughnessPsd("german-high", 1.080e-6, 0.8246, 0.0206, 1.0,
                                "German high-speed spectrum, high disturbance"),
}
"""The spectra of ``irregularity.psd`` by name (the module docstring gives the sources)."""
