"""Extended Kalman filter of the unmeasured plant states from the pulses applied and the coordinate.

The NMPC needs the full state at the next pulse: the Ding forces F_m (and their calcium,
known from the pulse schedule), the plant's coordinate q and velocity q̇ (``Plant.coordinate``:
the crank angle of a cycle, the seat position in m of a rowing machine), and the load. Only
q (and, on a rowing machine, the handle: ``extra_measured``) is sensed.
:class:`CoordinateEKF` (alias :class:`CrankEKF`) is a discrete EKF on the *same* interval model as the NMPC
(:class:`~.model.IntervalModel`: the predictive OCP's multiple-shooting interval, Ding
forces exact between pulses), one step per stimulator pulse:

- predict: x̂⁻_{k+1} = Φ(x̂_k, p_k) + E â_k, P⁻ = F P Fᵀ + Q, with F the interval's Jacobian
  ∂Φ/∂x augmented by the disturbance column E;
- update: y_k = (q, q̇[, extra measured states]) as the sensor chain reports them, the
  innovation of q wrapped to (−period/2, period/2] for an angle (``period`` 2π: a wrapped
  encoder angle is fine; None for a linear coordinate such as the rowing seat), gain
  K = P⁻Hᵀ(HP⁻Hᵀ+R)⁻¹, Joseph-form covariance update.

**Load as an offset-free disturbance.** The augmented state â (rad/s² of a crank, m/s² of a
seat: the coordinate's unit per s², a random walk) is an unknown acceleration of q added over
every interval: Δθ̇ = â h, Δθ = â h²/2 (E). It absorbs
an extra viscous load (Ramos 2017's 2 N·m·s/rad), a mis-identified K_m or fatigue, so the NMPC
tracks without offset (the standard disturbance model of offset-free MPC, Pannocchia &
Rawlings 2003). The choice of an EKF over MHE: one Jacobian per pulse, which is already
computed, versus a second NLP per pulse; the test checks convergence from a wrong initial
force and velocity (tests/test_nmpc.py).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["CoordinateEKF", "CrankEKF", "ObserverTuning"]

TWO_PI = 2.0 * math.pi


class ObserverTuning:
    """Noise levels (SI, per pulse interval) of :class:`CrankEKF`.

    ``sigma_crank_rad`` / ``sigma_velocity_rad_s``: measurement noise (the ideal sensor:
    1e-3 rad, 5e-3 rad/s; Ramos's noise, uniform ±5° on the angle and ±5°/s on the velocity
    (:class:`~fesmsk.control.sensors.NoisySensor`): σ = 5°/√3 each); process noise per interval: ``q_velocity_rad_s`` on the crank velocity,
    ``q_force_rel`` of each force (relative to F_ref), ``q_disturbance_rad_s2`` of the load
    random walk; ``p0_*`` initial standard deviations. ``sigma_velocity_rad_s`` = inf: the
    sensor's velocity is not used (Rothe's filtered cadence, :meth:`for_sensor`);
    ``angle_offset_rad``: added to the measured angle before the update (a truncating
    encoder reads the bottom of its count: + half a count centres it).
    """

    def __init__(self, sigma_crank_rad=1e-3, sigma_velocity_rad_s=5e-3,
                 q_velocity_rad_s=2e-3, q_force_rel=2e-3, q_disturbance_rad_s2=0.2,
                 p0_velocity_rad_s=0.5, p0_force_rel=0.2, p0_disturbance_rad_s2=2.0,
                 angle_offset_rad=0.0):
        self.angle_offset_rad = float(angle_offset_rad)
        self.sigma_crank_rad = float(sigma_crank_rad)
        self.sigma_velocity_rad_s = float(sigma_velocity_rad_s)
        self.q_velocity_rad_s = float(q_velocity_rad_s)
        self.q_force_rel = float(q_force_rel)
        self.q_disturbance_rad_s2 = float(q_disturbance_rad_s2)
        self.p0_velocity_rad_s = float(p0_velocity_rad_s)
        self.p0_force_rel = float(p0_force_rel)
        self.p0_disturbance_rad_s2 = float(p0_disturbance_rad_s2)

    @classmethod
    def for_sensor(cls, sensor) -> "ObserverTuning":
        """Measurement noise of a :mod:`fesmsk.control.sensors` chain.

        Rothe's encoder (:class:`~fesmsk.control.sensors.RotheEncoder`, possibly under
        Ramos's noise): the angle's error is the truncation to one count c = 2π/2^bits,
        uniform in [0, c): offset + c/2, σ = c/√12 (with noise ±a: σ² + a²/3); its cadence is
        not used (σ = inf): it is a 0.1 s difference through the 0.85 / 0.15 filter, a lag of
        T_s/(−ln 0.85) = 0.62 s, not a measurement of the velocity now."""
        from fesmsk.control.sensors import RotheEncoder  # noqa: PLC0415

        amp = float(getattr(sensor, "amplitude_deg", 0.0) or 0.0)
        base = getattr(sensor, "base", sensor)
        s_noise = math.radians(amp) / math.sqrt(3.0)
        if isinstance(base, RotheEncoder):
            c = TWO_PI / (1 << base.bits)
            return cls(sigma_crank_rad=math.hypot(c / math.sqrt(12.0), s_noise),
                       sigma_velocity_rad_s=math.inf, angle_offset_rad=0.5 * c)
        if amp:       # Ramos's noise: uniform ±a on the angle (°) and the velocity (°/s)
            return cls(sigma_crank_rad=s_noise, sigma_velocity_rad_s=s_noise)
        return cls()

    def describe(self) -> dict:
        """JSON-ready: an unused row's infinite σ as None."""
        return {k: (None if isinstance(v, float) and math.isinf(v) else v)
                for k, v in self.__dict__.items()}


class CoordinateEKF:
    """EKF over the scaled plant state plus one load disturbance (module docstring).

    ``i_crank``/``i_velocity``: the state indices of q and q̇ (the names are the cycling
    ones; on a rowing plant the seat and its velocity, with the tuning's ``sigma_crank_rad``
    and ``q_velocity_rad_s`` read in m and m/s); ``period``: q's wrap (2π, None: not
    wrapped); ``extra_measured``: ((state index, σ in the state's unit), …) further measured
    states (the rowing handle), appended to y after (q, q̇)."""

    def __init__(self, model, i_crank: int, i_velocity: int, force_index=(), force_scale_N=(),
                 tuning: ObserverTuning | None = None, disturbance: bool = True,
                 period: float | None = TWO_PI, extra_measured=()):
        self.model, self.t = model, tuning or ObserverTuning()
        self.ic, self.iw = int(i_crank), int(i_velocity)
        self.period = None if period is None else float(period)
        self.extra = tuple((int(i), float(sg)) for i, sg in extra_measured)
        sc = model.x_scale
        h = model.interval_s
        nx = model.plant.nx
        self.n = nx + (1 if disturbance else 0)
        self.disturbance = bool(disturbance)
        E = np.zeros(nx)
        E[self.ic], E[self.iw] = 0.5 * h * h / sc[self.ic], h / sc[self.iw]
        self.E = E
        q = np.zeros(self.n)
        q[self.iw] = self.t.q_velocity_rad_s / sc[self.iw]
        p0 = np.full(self.n, 1e-9)
        p0[self.ic] = 1e-3 / sc[self.ic]
        p0[self.iw] = self.t.p0_velocity_rad_s / sc[self.iw]
        for i, f in zip(force_index, force_scale_N):
            q[i] = self.t.q_force_rel * f / sc[i]
            p0[i] = self.t.p0_force_rel * f / sc[i]
        if self.disturbance:
            q[-1] = self.t.q_disturbance_rad_s2
            p0[-1] = self.t.p0_disturbance_rad_s2
        self.Q = np.diag(q ** 2)
        self.P0 = np.diag(p0 ** 2)
        H = np.zeros((2 + len(self.extra), self.n))
        H[0, self.ic], H[1, self.iw] = sc[self.ic], sc[self.iw]
        for r, (i, _) in enumerate(self.extra):
            H[2 + r, i] = sc[i]
        self.H = H
        self.R = np.diag([self.t.sigma_crank_rad ** 2, self.t.sigma_velocity_rad_s ** 2,
                          *[sg ** 2 for _, sg in self.extra]])
        #: the rows measured (an infinite σ: that row is never used)
        self.rows = np.isfinite(np.diag(self.R))
        self.xs = np.zeros(nx)
        self.a = 0.0
        self.P = self.P0.copy()

    def reset(self, xs0, disturbance_rad_s2: float = 0.0) -> None:
        self.xs = np.asarray(xs0, float).copy()
        self.a = float(disturbance_rad_s2)
        self.P = self.P0.copy()

    @property
    def state(self) -> np.ndarray:
        """Physical state estimate."""
        return self.xs * self.model.x_scale

    def update(self, crank_rad: float, velocity_rad_s: float, extra=()) -> None:
        """Correct with a measurement of q (an angle possibly wrapped), q̇ and the
        ``extra_measured`` states (``extra``, in their order); rows of infinite σ are left
        out (their value is not read)."""
        sc = self.model.x_scale
        th = self.xs[self.ic] * sc[self.ic]
        dq = float(crank_rad) + self.t.angle_offset_rad - th
        innov = np.array([dq if self.period is None else math.remainder(dq, self.period),
                          float(velocity_rad_s) - self.xs[self.iw] * sc[self.iw],
                          *[float(y) - self.xs[i] * sc[i]
                            for y, (i, _) in zip(extra, self.extra)]])
        use = self.rows
        innov = innov[use]
        if not np.all(np.isfinite(innov)):
            return
        H, R = self.H[use], self.R[np.ix_(use, use)]
        PHt = self.P @ H.T
        K = np.linalg.solve(H @ PHt + R, PHt.T).T
        dx = K @ innov
        nx = self.xs.size
        self.xs = self.xs + dx[:nx]
        if self.disturbance:
            self.a += float(dx[-1])
        IKH = np.eye(self.n) - K @ H
        self.P = IKH @ self.P @ IKH.T + K @ R @ K.T

    def predict(self, p, k: int) -> None:
        """Propagate over pulse interval k under the plant controls ``p``."""
        xs1, A, _, _ = self.model.step(self.xs, p, k)
        nx = self.xs.size
        F = np.eye(self.n)
        F[:nx, :nx] = A
        if self.disturbance:
            F[:nx, -1] = self.E
            xs1 = xs1 + self.a * self.E
        self.xs = xs1
        self.P = F @ self.P @ F.T + self.Q


#: the cycling name of :class:`CoordinateEKF` (q = the crank angle)
CrankEKF = CoordinateEKF
