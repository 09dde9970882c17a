"""Independent numpy/scipy model of a vehicle crossing the slab track, used as a test oracle.

It does not import the model code (``models``, ``runners``, ``postprocess``); the track comes
from :mod:`tests.track_oracle` (its own assembly of rail, pads, slabs and bearing), the vehicle
matrices and the moving contact are set up here from the description in ``docs/paper-reading.md``.

Formulation
-----------
Coordinates: the track's q (rail nodes first, then the slabs, ``[w, θ]`` per node, w up,
θ = dw/dx) and the suspended bodies' y (sprung mass: its bounce; vehicle: car, front bogie,
rear bogie, each ``[z, θ]`` with z up and the pitch θ such that a point at x_local ahead of
the body centre moves by z + x_local θ). Everything is linear.

The bilateral contact (paper Eq. 17) is not enforced with a multiplier: the wheel coordinates
are **eliminated**, z_w = N(ξ(t)) q with the Hermite row N of the rail element under the wheel
at x_w(t) = x_w0 + v t, so that

    ż_w = N q̇ + v N' q,      z̈_w = N q̈ + 2 v N' q̇ + v² N'' q      (' = d/dx).

The wheel's equation m_w z̈_w + (suspension force on the wheel) = (its load) + P, with P the
upward force of the rail on the wheel (compressive contact force), is multiplied by N^T and
added to the rail's equations (virtual work of δz_w = N δq), which leaves an ODE in [q, y] with
time-varying mass, damping and stiffness matrices (the classical moving-mass model). The
contact force is recovered afterwards from the wheel's equation.

Integrator: Newmark's average acceleration (trapezoidal) rule, γ = 1/2, β = 1/4, equilibrium
at the step's end time with the wheel positions of that time. It is second order, has no
numerical damping and needs no constraint stabilisation, as the elimination leaves no
algebraic equation. (The product integrates the same model as an index-3 DAE with
generalized-α; the two share nothing but the equations of motion.)

Linear algebra: the effective matrix S(t) = M(t) + γ Δt C(t) + β Δt² K(t) is a constant
block-diagonal part (track, factored once by sparse LU; bodies, small and dense) plus a
low-rank part coupling the few wheel rows N (rank n_wheels + n_bodies), solved each step by
the Sherman-Morrison-Woodbury identity: two triangular solves with the track's factors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from tests.track_oracle import OracleTrack, assemble, slab_local_nodes


@dataclass(frozen=True)
class TrackSpec:
    """Track data (SI): rail, pads, slabs, bearing and mesh, as in Table 1.

    Attributes
    ----------
    EI, m_r : float
        Rail bending stiffness (N m²) and mass per length (kg/m).
    k_p, c_p, l_p : float
        Pad stiffness (N/m), damping (N s/m) and spacing (m).
    EI_s, m_s, l_s : float
        Slab bending stiffness (N m²), mass per length (kg/m) and length (m).
    k_s, c_s : float
        Bearing stiffness (N/m²) and damping (N s/m²) per metre of slab.
    n_slabs : int
        Number of slabs.
    h_r, h_s : float
        Rail and slab element lengths (m); h_s None: slab nodes only at the pads and ends.
    """

    EI: float
    m_r: float
    k_p: float
    c_p: float
    l_p: float
    EI_s: float
    m_s: float
    l_s: float
    k_s: float
    c_s: float
    n_slabs: int
    h_r: float
    h_s: float | None

    def assemble(self) -> OracleTrack:
        """Sparse M, K, D of :func:`tests.track_oracle.assemble`."""
        return assemble(EI=self.EI, m_r=self.m_r, k_p=self.k_p, c_p=self.c_p, l_p=self.l_p,
                        EI_s=self.EI_s, m_s=self.m_s, l_s=self.l_s, k_s=self.k_s,
                        c_s=self.c_s, n_slabs=self.n_slabs, h_r=self.h_r, h_s=self.h_s)

    @property
    def n_rail_elements(self) -> int:
        return int(round(self.n_slabs * self.l_s / self.h_r))

    @property
    def slab_local_x(self) -> np.ndarray:
        return slab_local_nodes(self.l_s, self.l_p, self.h_s)

    @property
    def n_slab_elements(self) -> int:
        return self.slab_local_x.size - 1

    def beams(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(global w indices, node x in m) of every beam: the rail, then each slab."""
        n_rail = self.n_rail_elements + 1
        n_slab = self.n_slab_elements + 1
        out = [(2 * np.arange(n_rail), np.arange(n_rail) * self.h_r)]
        for s in range(self.n_slabs):
            base = 2 * n_rail + 2 * n_slab * s
            out.append((base + 2 * np.arange(n_slab), s * self.l_s + self.slab_local_x))
        return out


@dataclass(frozen=True)
class VehicleSpec:
    """Vehicle data (SI, Table 1) and which model to build.

    Attributes
    ----------
    model : str
        ``"sprung"`` (Eq. 19: m_t on k_pz, c_pz above m_w; load w/4 on m_t, m_w g on the
        wheel), ``"vehicle"`` (car body and two bogies with bounce and pitch, four wheels) or
        ``"force"`` (a massless wheel carrying w/4 + m_w g).
    m_c, r_c, m_t, r_t, m_w : float
        Car mass (kg) and pitch inertia (kg m²), bogie mass and pitch inertia, wheel mass.
    l_c, l_t : float
        Half distance of the bogie centres and half bogie wheelbase (m).
    k_tz, c_tz, k_pz, c_pz : float
        Secondary and primary vertical stiffness (N/m) and damping (N s/m).
    g : float
        Gravitational acceleration (m/s²).
    """

    model: str
    m_c: float
    r_c: float
    m_t: float
    r_t: float
    m_w: float
    l_c: float
    l_t: float
    k_tz: float
    c_tz: float
    k_pz: float
    c_pz: float
    g: float

    @property
    def static_wheel_load(self) -> float:
        """(m_c g + 2 m_t g) / 4 + m_w g (N)."""
        return (self.m_c + 2.0 * self.m_t) * self.g / 4.0 + self.m_w * self.g

    def wheel_offsets(self) -> np.ndarray:
        """Wheel positions relative to the rearmost wheel (m), front wheel first."""
        if self.model == "vehicle":
            a = 2.0 * (self.l_c + self.l_t)
            return np.array([a, a - 2.0 * self.l_t, 2.0 * self.l_t, 0.0])
        return np.zeros(1)


@dataclass(frozen=True)
class _Suspension:
    """Linear vehicle M ü + C u̇ + K u = F + E P on u = [bodies y, wheels z_w] (z up)."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    F: np.ndarray
    n_bodies: int


def _suspension(spec: VehicleSpec) -> _Suspension:
    """Mass, damping, stiffness and weight of the vehicle model (bodies first, then wheels)."""
    g = spec.g
    if spec.model == "force":
        z = np.zeros((1, 1))
        return _Suspension(M=z, C=z.copy(), K=z.copy(),
                           F=np.array([-spec.static_wheel_load]), n_bodies=0)
    if spec.model == "sprung":
        # u = [z_t, z_w]
        n_b = 1
        masses = np.array([spec.m_t, spec.m_w])
        weight = np.array([-(spec.m_c + 2.0 * spec.m_t) * g / 4.0, -spec.m_w * g])
        springs = [(np.array([1.0, -1.0]), spec.k_pz, spec.c_pz)]
    elif spec.model == "vehicle":
        # u = [z_c, th_c, z_1, th_1, z_2, th_2, z_w1, z_w2, z_w3, z_w4]
        n_b = 6
        masses = np.array([spec.m_c, spec.r_c, spec.m_t, spec.r_t, spec.m_t, spec.r_t]
                          + [spec.m_w] * 4)
        weight = -g * np.array([spec.m_c, 0.0, spec.m_t, 0.0, spec.m_t, 0.0] + [spec.m_w] * 4)
        springs = []
        for bogie, sign in ((0, 1.0), (1, -1.0)):
            zb = 2 + 2 * bogie
            d = np.zeros(10)
            d[0], d[1], d[zb] = 1.0, sign * spec.l_c, -1.0  # car point at ±l_c minus bogie
            springs.append((d, spec.k_tz, spec.c_tz))
            for j, local in enumerate((spec.l_t, -spec.l_t)):
                d = np.zeros(10)
                d[zb], d[zb + 1], d[n_b + 2 * bogie + j] = 1.0, local, -1.0
                springs.append((d, spec.k_pz, spec.c_pz))
    else:
        raise ValueError(f"model = {spec.model!r}: 'sprung', 'vehicle' or 'force'")
    n = masses.size
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for d, k, c in springs:
        K += k * np.outer(d, d)
        C += c * np.outer(d, d)
    return _Suspension(M=np.diag(masses), C=C, K=K, F=weight, n_bodies=n_b)


def hermite_rows(xi: float, h: float) -> np.ndarray:
    """Hermite cubics and their first and second x-derivatives at ξ, shape (3, 4).

    Row 0: N = [1 - 3ξ² + 2ξ³, h(ξ - 2ξ² + ξ³), 3ξ² - 2ξ³, h(ξ³ - ξ²)]; rows 1, 2: dN/dx,
    d²N/dx² (1/m, 1/m²); coordinates [w_1, θ_1, w_2, θ_2] of the element.
    """
    return np.array([
        [1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
         h * (xi**3 - xi**2)],
        [(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h,
         3 * xi**2 - 2 * xi],
        [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h],
    ])


@dataclass(frozen=True)
class OracleResult:
    """Time histories of an oracle run (SI; deflections positive down, forces compressive).

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Times (s), t[0] = 0 the static state.
    wheel_x : numpy.ndarray, shape (n, n_wheels)
        Wheel positions (m), front first.
    contact_force : numpy.ndarray, shape (n, n_wheels)
        Upward force of the rail on each wheel (N), compressive positive.
    rail_under_wheel : numpy.ndarray, shape (n, n_wheels)
        Rail deflection under each wheel (m, positive down).
    rail_obs : numpy.ndarray, shape (n, n_obs)
        Rail deflection at the rail nodes nearest to the requested points (m, positive down).
    """

    t: np.ndarray
    wheel_x: np.ndarray
    contact_force: np.ndarray
    rail_under_wheel: np.ndarray
    rail_obs: np.ndarray


class _Coupled:
    """The eliminated moving-mass system in [q, y] and the Woodbury solves on it."""

    def __init__(self, track: TrackSpec, vehicle: VehicleSpec, speed: float,
                 wheel_x0: np.ndarray) -> None:
        self.track = track
        self.oracle = track.assemble()
        self.sus = _suspension(vehicle)
        self.speed = float(speed)
        self.wheel_x0 = np.asarray(wheel_x0, dtype=float)
        self.n = self.oracle.K.shape[0]
        nb = self.sus.n_bodies
        self.nb, self.nw = nb, self.sus.M.shape[0] - nb
        if self.wheel_x0.size != self.nw:
            raise ValueError(f"{self.wheel_x0.size} wheel positions for {self.nw} wheels")
        b, w = slice(0, nb), slice(nb, None)
        s = self.sus
        self.Myy, self.Cyy, self.Kyy = s.M[b, b], s.C[b, b], s.K[b, b]
        self.Cyw, self.Kyw = s.C[b, w], s.K[b, w]
        self.Cwy, self.Kwy = s.C[w, b], s.K[w, b]
        self.Mww, self.Cww, self.Kww = s.M[w, w], s.C[w, w], s.K[w, w]
        self.Fy, self.Fw = s.F[b], s.F[w]

    # -- kinematics of the moving wheels -----------------------------------------------------
    def rows(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense rows N, N', N'' (n_wheels x n) of the wheels at time t."""
        h = self.track.h_r
        n_el = self.track.n_rail_elements
        rows = np.zeros((3, self.nw, self.n))
        for i, x in enumerate(self.wheel_x0 + self.speed * t):
            e = min(max(int(np.floor(x / h + 1e-9)), 0), n_el - 1)
            xi = min(max((x - e * h) / h, 0.0), 1.0)
            rows[:, i, 2 * e:2 * e + 4] = hermite_rows(xi, h)
        return rows[0], rows[1], rows[2]

    # -- forces --------------------------------------------------------------------------------
    def wheel_internal(self, B, B1, B2, q, qd, y, yd, v):
        """Suspension force and moving-mass inertia on each wheel except m_w N q̈ (N)."""
        zw = B @ q
        zwd = B @ qd + v * (B1 @ q)
        return (self.Cwy @ yd + self.Cww @ zwd + self.Kwy @ y + self.Kww @ zw
                + self.Mww @ (2.0 * v * (B1 @ qd) + v**2 * (B2 @ q)))

    def internal(self, t, x, xd, v):
        """C(t) ẋ + K(t) x of the eliminated system at time t, speed v (N)."""
        n = self.n
        q, y, qd, yd = x[:n], x[n:], xd[:n], xd[n:]
        B, B1, B2 = self.rows(t)
        fw = self.wheel_internal(B, B1, B2, q, qd, y, yd, v)
        zw = B @ q
        zwd = B @ qd + v * (B1 @ q)
        f_track = self.oracle.K @ q + self.oracle.D @ qd + B.T @ fw
        f_body = self.Cyy @ yd + self.Cyw @ zwd + self.Kyy @ y + self.Kyw @ zw
        return np.concatenate([f_track, f_body])

    def external(self, t):
        """Weights on the eliminated coordinates: [N^T F_w, F_y] (N)."""
        B, _, _ = self.rows(t)
        return np.concatenate([B.T @ self.Fw, self.Fy])

    def contact_force(self, t, x, xd, xdd, static=False):
        """P = m_w z̈_w + suspension force on the wheel − wheel load (N, compressive)."""
        n = self.n
        B, B1, B2 = self.rows(t)
        if static:
            fw = self.Kwy @ x[n:] + self.Kww @ (B @ x[:n])
            return fw - self.Fw
        fw = self.wheel_internal(B, B1, B2, x[:n], xd[:n], x[n:], xd[n:], self.speed)
        return self.Mww @ (B @ xdd[:n]) + fw - self.Fw

    # -- the effective matrix S = c_m M(t) + c_c C(t) + c_k K(t) -----------------------------
    def factor(self, c_m: float, c_c: float, c_k: float):
        """Constant parts of S: sparse LU of the track block, inverse of the body block."""
        o = self.oracle
        track = (c_m * o.M + c_c * o.D + c_k * o.K).tocsc()
        lu = spla.splu(track)
        body = c_m * self.Myy + c_c * self.Cyy + c_k * self.Kyy
        inv_body = np.linalg.inv(body) if self.nb else np.zeros((0, 0))
        return lu, inv_body, (c_m, c_c, c_k)

    def solve(self, factors, t: float, rhs: np.ndarray, v: float) -> np.ndarray:
        """Solve S(t) a = rhs by Woodbury: S = blockdiag(S_q, S_y) + U W, U = diag(N^T, I)."""
        lu, inv_body, (c_m, c_c, c_k) = factors
        n, nw = self.n, self.nw
        B, B1, B2 = self.rows(t)
        Mw, Cw, Kw = self.Mww, self.Cww, self.Kww
        R1 = (c_m * Mw @ B + c_c * (Cw @ B + 2.0 * v * Mw @ B1)
              + c_k * (Kw @ B + v * Cw @ B1 + v**2 * Mw @ B2))
        R2 = c_c * self.Cwy + c_k * self.Kwy
        R3 = c_c * self.Cyw @ B + c_k * (self.Kyw @ B + v * self.Cyw @ B1)
        Zq = lu.solve(np.ascontiguousarray(B.T))
        Zy = inv_body
        z_q = lu.solve(rhs[:n])
        z_y = inv_body @ rhs[n:]
        cap = np.eye(nw + self.nb)
        cap[:nw, :nw] += R1 @ Zq
        cap[:nw, nw:] += R2 @ Zy
        cap[nw:, :nw] += R3 @ Zq
        wz = np.concatenate([R1 @ z_q + R2 @ z_y, R3 @ z_q])
        c = np.linalg.solve(cap, wz)
        return np.concatenate([z_q - Zq @ c[:nw], z_y - Zy @ c[nw:]])

    def moving_velocity(self, x: np.ndarray) -> np.ndarray:
        """Initial velocity of the static bowl moving with the load: ẇ = −v θ, θ̇ = −v dθ/dx.

        dθ/dx by second-order finite differences over each beam's nodes (numpy.gradient),
        rail and every slab separately; the bodies start at rest.
        """
        xd = np.zeros_like(x)
        v = self.speed
        for w_idx, xs in self.track.beams():
            theta = x[w_idx + 1]
            xd[w_idx] = -v * theta
            xd[w_idx + 1] = -v * np.gradient(theta, xs)
        return xd

    def contact_impulse(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:
        """Velocities after the wheels, at rest, are made to follow the moving rail.

        With the track moving and the wheels at rest, the rail under a wheel between two
        nodes has a vertical velocity N q̇ + v N' q ≠ 0 (the finite-difference θ̇ is not the
        derivative of the interpolated slope), which the bilateral contact does not allow. A
        perfectly plastic contact impulse Λ (momentum conserved; springs and dampers pass no
        impulse) makes it consistent: m_w Δż_w = Λ, M Δq̇ = −N^T Λ, ż_w + Δż_w = N (q̇ + Δq̇)
        + v N' q. This is the limit, as Δt → 0, of a position-level (index-3) contact
        constraint started from the same inconsistent velocities. Massless wheels carry no
        velocity of their own: nothing to do.
        """
        m_w = np.diag(self.Mww)
        if self.nw == 0 or not np.all(m_w > 0.0):
            return xd
        n = self.n
        B, B1, _ = self.rows(0.0)
        residual = B @ xd[:n] + self.speed * (B1 @ x[:n])  # wheel velocity 0 before
        mass_lu = spla.splu(self.oracle.M.tocsc())
        minv_bt = mass_lu.solve(np.ascontiguousarray(B.T))
        impulse = np.linalg.solve(np.diag(1.0 / m_w) + B @ minv_bt, residual)
        out = xd.copy()
        out[:n] -= minv_bt @ impulse
        return out


def static_state(track: TrackSpec, vehicle: VehicleSpec, wheel_x0: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibrium with the vehicle standing at ``wheel_x0``.

    Returns
    -------
    (x, P) : tuple of numpy.ndarray
        State [q, y] (m, rad; up positive) and the static contact forces (N, compressive).
    """
    sysm = _Coupled(track, vehicle, 0.0, wheel_x0)
    x = sysm.solve(sysm.factor(0.0, 0.0, 1.0), 0.0, sysm.external(0.0), 0.0)
    return x, sysm.contact_force(0.0, x, None, None, static=True)


def simulate(track: TrackSpec, vehicle: VehicleSpec, speed: float, wheel_x0: np.ndarray,
             time_step: float, n_steps: int, obs_x: tuple[float, ...] = (),
             start: str = "moving") -> OracleResult:
    """Run the vehicle over the track at constant speed with Newmark's trapezoidal rule.

    Parameters
    ----------
    track : TrackSpec
    vehicle : VehicleSpec
    speed : float
        Vehicle speed v (m/s).
    wheel_x0 : array_like, shape (n_wheels,)
        Wheel positions at t = 0 (m), front first.
    time_step : float
        Δt (s).
    n_steps : int
        Number of steps; the run covers t = 0 ... n_steps Δt.
    obs_x : tuple of float
        Rail positions (m) whose deflection is recorded (nearest rail node).
    start : str
        ``"moving"``: static state with the moving-bowl velocity field on the track (bodies at
        rest); ``"rest"``: static state at rest.

    Returns
    -------
    OracleResult
    """
    if start not in ("moving", "rest"):
        raise ValueError(f"start = {start!r}: 'moving' or 'rest'")
    sysm = _Coupled(track, vehicle, speed, wheel_x0)
    n, v, dt = sysm.n, sysm.speed, float(time_step)
    gamma, beta = 0.5, 0.25
    x, _ = static_state(track, vehicle, wheel_x0)
    xd = sysm.contact_impulse(x, sysm.moving_velocity(x)) if start == "moving" \
        else np.zeros_like(x)
    ext = sysm.external
    xdd = sysm.solve(sysm.factor(1.0, 0.0, 0.0), 0.0, ext(0.0) - sysm.internal(0.0, x, xd, v), v)
    newmark = sysm.factor(1.0, gamma * dt, beta * dt**2)

    obs_w = np.array([2 * int(np.argmin(np.abs(sysm.oracle.rail_x - p))) for p in obs_x],
                     dtype=int)
    t_out = np.arange(n_steps + 1) * dt
    force = np.zeros((n_steps + 1, sysm.nw))
    under = np.zeros((n_steps + 1, sysm.nw))
    obs = np.zeros((n_steps + 1, obs_w.size))

    def record(k: int, t: float, static: bool) -> None:
        B, _, _ = sysm.rows(t)
        force[k] = sysm.contact_force(t, x, xd, xdd, static=static)
        under[k] = -(B @ x[:n])
        obs[k] = -x[obs_w]

    record(0, 0.0, static=True)
    for k in range(1, n_steps + 1):
        t = k * dt
        x_pred = x + dt * xd + (0.5 - beta) * dt**2 * xdd
        xd_pred = xd + (1.0 - gamma) * dt * xdd
        rhs = ext(t) - sysm.internal(t, x_pred, xd_pred, v)
        xdd = sysm.solve(newmark, t, rhs, v)
        x = x_pred + beta * dt**2 * xdd
        xd = xd_pred + gamma * dt * xdd
        record(k, t, static=False)
    wheel_x = sysm.wheel_x0[None, :] + v * t_out[:, None]
    return OracleResult(t=t_out, wheel_x=wheel_x, contact_force=force,
                        rail_under_wheel=under, rail_obs=obs)
