"""Model-based control on a virtual holonomic constraint (VHC), as the robot's builders did.

While the ball rolls without slip, the robot has two degrees of freedom: the frame angle
``theta`` and the ball's angle ``varphi`` on the plate (its distance ``R_c(varphi)`` from the axis
and its spin ``psi' = k(varphi) varphi'`` follow from the outline). Its Lagrangian

    T = 1/2 J_f th'^2 + 1/2 J_b (th' + k ph')^2 + 1/2 m (R_c'(ph)^2 ph'^2 + R_c^2 (ph' - th')^2)
    V = m g R_c cos(ph - th)

gives ``M(ph) [th'', ph''] + C + G = [u, 0]`` (:class:`RollingModel`, derived here from the
polar model's Lagrangian, independently of the simulator, whose accelerations the tests check
it against). On a constraint ``theta = Theta(varphi)`` the unactuated row reduces to

    alpha(ph) ph'' + beta(ph) ph'^2 + gamma(ph) = 0,

whose rotations ``ph'^2 = W(ph)`` are the periodic rollings (:class:`Orbit`, chosen by the time
of a half lap). Transverse coordinates ``x = (I, y, y')`` with ``I = ph'^2 - W(ph)`` and
``y = th - Theta(ph)`` vanish on the orbit; with ``y'' = v`` imposed by partial feedback
linearization their linearization along the orbit is

    I' = -2 ph' beta/alpha I + 2 ph'/alpha (g_y y + g_yd y' + g_ydd v),   y'' = v,

(``g_*`` the unactuated row's sensitivities to ``y, y', y''``), and a periodic Riccati equation
over one lap gives the gains ``v = K(ph) x`` (:class:`TransverseDesign`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson, solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from butterfly_gym._native import Params, Plate, Simulator

#: Grid of the outline's functions over one turn of varphi.
GRID = 1440


#: Range of ``varphi'^2`` [rad^2/s^2] at the orbit's start that ``Orbit.for_half_lap`` searches.
ORBIT_SPEEDS = (1e-3, 1e3)


def wrap(phi):
    """``phi`` [rad] wrapped into ``[-pi, pi)``."""
    return np.mod(np.asarray(phi, dtype=float) + np.pi, 2.0 * np.pi) - np.pi


class RollingModel:
    """The two-degree-of-freedom rolling model ``(theta, varphi)`` of a robot (module docstring),
    with ``R_c(varphi)`` and ``k(varphi) = psi'/varphi'`` tabulated from the outline by the
    simulator's contact geometry and interpolated by periodic cubic splines."""

    def __init__(self, params: Params | None = None, plate: Plate | None = None) -> None:
        self.params = params or Params()
        sim = Simulator(self.params, plate) if plate is not None else Simulator(self.params)
        phi = np.linspace(-np.pi, np.pi, GRID + 1)
        rc = np.empty_like(phi)
        spin = np.empty_like(phi)
        for i, a in enumerate(phi):
            q, qd = sim.rolling_state(a, 0.0, 1.0, 0.0)
            rc[i], spin[i] = q[1], qd[3]
        rc[-1], spin[-1] = rc[0], spin[0]
        self._rc = CubicSpline(phi, rc, bc_type="periodic")
        self._spin = CubicSpline(phi, spin, bc_type="periodic")
        p = self.params
        self.m, self.jb, self.jf, self.g = p.ball_mass, p.ball_inertia, p.frame_inertia, p.gravity

    def shape(self, phi):
        """``R_c, R_c', R_c'', k, k'`` at ``phi`` [m, m/rad, m/rad^2, -, 1/rad]."""
        x = wrap(phi)
        return self._rc(x), self._rc(x, 1), self._rc(x, 2), self._spin(x), self._spin(x, 1)

    def mass_matrix(self, phi) -> tuple[np.ndarray, np.ndarray]:
        """``M(phi)`` and ``dM/dphi`` (2 x 2 each)."""
        rc, drc, ddrc, k, dk = self.shape(phi)
        m, jb, jf = self.m, self.jb, self.jf
        mass = np.array([[jf + jb + m * rc**2, jb * k - m * rc**2], [jb * k - m * rc**2, jb * k**2 + m * drc**2 + m * rc**2]])
        dmass = np.array([[2 * m * rc * drc, jb * dk - 2 * m * rc * drc],
                          [jb * dk - 2 * m * rc * drc, 2 * jb * k * dk + 2 * m * drc * ddrc + 2 * m * rc * drc]])
        return mass, dmass

    def bias(self, theta, phi, dtheta, dphi) -> np.ndarray:
        """``C(q, q') q' + G(q)``: the velocity and gravity terms of both rows."""
        rc, drc, *_ = self.shape(phi)
        _, dmass = self.mass_matrix(phi)
        v = np.array([dtheta, dphi])
        coriolis = dmass @ v * dphi - np.array([0.0, 0.5 * v @ dmass @ v])
        s, c = np.sin(phi - theta), np.cos(phi - theta)
        gravity = self.m * self.g * np.array([rc * s, drc * c - rc * s])
        return coriolis + gravity

    def row_slopes(self, theta, phi, dtheta, dphi) -> tuple[float, float]:
        """Sensitivities of the ball's (unactuated) row to the frame angle and rate,
        ``d b_2 / d theta`` and ``d b_2 / d theta'`` (central differences, h = 1e-6)."""
        h = 1e-6

        def row(th, dth):
            return self.bias(th, phi, dth, dphi)[1]

        return (float((row(theta + h, dtheta) - row(theta - h, dtheta)) / (2 * h)),
                float((row(theta, dtheta + h) - row(theta, dtheta - h)) / (2 * h)))

    def accelerations(self, theta, phi, dtheta, dphi, torque) -> np.ndarray:
        """``(theta'', varphi'')`` [rad/s^2] under the frame torque ``torque`` [N m]."""
        mass, _ = self.mass_matrix(phi)
        return np.linalg.solve(mass, np.array([torque, 0.0]) - self.bias(theta, phi, dtheta, dphi))

    def torque_for(self, theta, phi, dtheta, dphi, ddtheta) -> tuple[float, float]:
        """The frame torque [N m] that gives the frame acceleration ``ddtheta``, and the ball's
        ``varphi''`` then (partial feedback linearization of the frame)."""
        mass, _ = self.mass_matrix(phi)
        b = self.bias(theta, phi, dtheta, dphi)
        ddphi = -(mass[1, 0] * ddtheta + b[1]) / mass[1, 1]
        return float(mass[0, 0] * ddtheta + mass[0, 1] * ddphi + b[0]), float(ddphi)


@dataclass(frozen=True)
class SineConstraint:
    """``Theta(varphi) = varphi - shape sin(2 varphi)`` (the report's form, 0.49 there)."""

    shape: float = 0.3

    def __call__(self, phi):
        """``Theta, Theta', Theta''`` at ``phi``."""
        s, c = np.sin(2 * phi), np.cos(2 * phi)
        return phi - self.shape * s, 1 - 2 * self.shape * c, 4 * self.shape * s


@dataclass(frozen=True)
class AtanConstraint:
    """``Theta(varphi) = varphi + c1 atan(sum_k c_k sin(2 k varphi))`` (the builders' form, with
    ``c1 = -6.926763`` and their coefficients in their conventions); ``coefficients`` are
    ``(c_1, c_2, ...)`` of ``sin(2 varphi), sin(4 varphi), ...``."""

    c1: float = -0.3
    coefficients: tuple[float, ...] = (1.0,)

    def __call__(self, phi):
        k = 2.0 * np.arange(1, len(self.coefficients) + 1)
        c = np.asarray(self.coefficients)
        z = np.sum(c * np.sin(np.multiply.outer(phi, k)), axis=-1)
        dz = np.sum(c * k * np.cos(np.multiply.outer(phi, k)), axis=-1)
        ddz = -np.sum(c * k**2 * np.sin(np.multiply.outer(phi, k)), axis=-1)
        w = 1.0 / (1.0 + z * z)
        return phi + self.c1 * np.arctan(z), 1 + self.c1 * dz * w, self.c1 * (ddz * w - 2 * z * dz * dz * w * w)


class UprightConstraint:
    """``Theta(varphi)``: the frame angle that holds the contact normal upright, so that the
    ball rests wherever it is (``gamma = 0``), plus small harmonics ``sum_j c_j sin(2 j varphi)``
    that even out the rolling speed and the torque. The defaults, ``(0.0318, -0.0396)``, were
    found by :func:`tune_corrections` on the default robot for a half lap of 1.75 s (mean |u|
    0.011 N m, friction at most 0.07 of the normal force)."""

    def __init__(self, plate: Plate | None = None, params: Params | None = None,
                 corrections: tuple[float, ...] = (0.0318, -0.0396)) -> None:
        plate = plate or Plate.butterfly()
        radius = (params or Params()).effective_radius
        phi = np.linspace(-np.pi, np.pi, GRID + 1)
        normal = np.array([plate.normal(plate.contact_angle(a, radius)) for a in phi])
        offset = wrap(np.arctan2(normal[:, 0], normal[:, 1]) - phi)
        offset[-1] = offset[0]
        self._offset = CubicSpline(phi, offset, bc_type="periodic")
        self.corrections = tuple(float(c) for c in corrections)

    def with_corrections(self, corrections: tuple[float, ...]) -> UprightConstraint:
        """The same upright constraint with other harmonics (sharing the tabulated normal)."""
        other = copy.copy(self)
        other.corrections = tuple(float(c) for c in corrections)
        return other

    def __call__(self, phi):
        """``Theta, Theta', Theta''`` at ``phi``."""
        phi = np.asarray(phi, dtype=float)
        x = wrap(phi)
        theta, dtheta, ddtheta = phi + self._offset(x), 1.0 + self._offset(x, 1), self._offset(x, 2)
        for j, c in enumerate(self.corrections, start=1):
            k = 2.0 * j
            theta, dtheta, ddtheta = theta + c * np.sin(k * phi), dtheta + c * k * np.cos(k * phi), ddtheta - c * k * k * np.sin(k * phi)
        return theta, dtheta, ddtheta


def reduced_coefficients(model: RollingModel, constraint, phi: float) -> tuple[float, float, float]:
    """``alpha, beta, gamma`` of the reduced dynamics on ``theta = Theta(varphi)`` at ``phi``."""
    theta, dtheta, ddtheta = constraint(phi)
    mass, _ = model.mass_matrix(phi)
    # the unactuated row is affine in the accelerations and quadratic in the rates
    gamma = model.bias(theta, phi, 0.0, 0.0)[1]
    beta = mass[1, 0] * ddtheta + model.bias(theta, phi, dtheta, 1.0)[1] - gamma
    alpha = mass[1, 0] * dtheta + mass[1, 1]
    return float(alpha), float(beta), float(gamma)


class Orbit:
    """The rotation ``varphi'^2 = W(varphi)`` [rad^2/s^2] of the reduced dynamics with
    ``W(0) = w0``, direction ``direction`` (+1: varphi increasing), tabulated over one turn;
    ``closure = W(2 pi) - W(0)`` is zero for a periodic rotation (the reduced dynamics of a
    constraint that advances with varphi are conservative)."""

    def __init__(self, model: RollingModel, constraint, w0: float, direction: float = 1.0, points: int = GRID,
                 coefficients: tuple[CubicSpline, CubicSpline, CubicSpline] | None = None) -> None:
        self.model, self.constraint, self.direction = model, constraint, float(direction)
        phi = np.linspace(0.0, 2.0 * np.pi, points + 1)
        alpha, beta, gamma = coefficients or self.coefficients(model, constraint, points)

        def rate(a, w):
            return -2.0 * (beta(a) * w + gamma(a)) / alpha(a)

        sol = solve_ivp(rate, (0.0, 2.0 * np.pi), [w0], t_eval=phi, rtol=1e-10, atol=1e-12)
        self.phi, self.w = phi, sol.y[0]
        self.alpha, self.beta, self.gamma = alpha, beta, gamma
        self.closure = float(self.w[-1] - self.w[0])
        self._w = CubicSpline(phi, self.w)

    @staticmethod
    def coefficients(model: RollingModel, constraint, points: int = GRID) -> tuple[CubicSpline, CubicSpline, CubicSpline]:
        """``alpha, beta, gamma`` over one turn, as splines."""
        phi = np.linspace(0.0, 2.0 * np.pi, points + 1)
        table = np.array([reduced_coefficients(model, constraint, a) for a in phi])
        return tuple(CubicSpline(phi, table[:, i]) for i in range(3))

    @property
    def rotates(self) -> bool:
        """Whether the ball keeps rolling: ``W > 0`` all the way round."""
        return bool(np.all(self.w > 0.0))

    def speed(self, phi):
        """``varphi'`` on the orbit at ``phi`` [rad/s]."""
        return self.direction * np.sqrt(np.maximum(self._w(np.mod(phi, 2.0 * np.pi)), 0.0))

    def W(self, phi, derivative: int = 0):
        """``W`` [rad^2/s^2] at ``phi``, or its ``derivative``-th derivative in ``phi``."""
        return self._w(np.mod(phi, 2.0 * np.pi), derivative)

    def half_lap_time(self) -> float:
        """Time of half a turn of varphi [s], averaged over the two halves."""
        if not self.rotates:
            return np.inf
        return float(simpson(1.0 / np.sqrt(self.w), x=self.phi) / 2.0)

    @classmethod
    def for_half_lap(cls, model: RollingModel, constraint, half_lap: float, direction: float = 1.0) -> Orbit:
        """The rotation with half-lap time ``half_lap`` [s]."""
        coefficients = cls.coefficients(model, constraint)

        def orbit(log_w0):
            return cls(model, constraint, np.exp(log_w0), direction, coefficients=coefficients)

        ends = np.log(ORBIT_SPEEDS)
        slowest, fastest = (orbit(x).half_lap_time() for x in ends)
        if not (isinstance(half_lap, (int, float, np.floating)) and fastest <= half_lap <= slowest):
            span = f"at least {fastest:.3g} s" if np.isinf(slowest) else f"{fastest:.3g} to {slowest:.3g} s"
            raise ValueError(f"half_lap = {half_lap!r} is invalid: this constraint's rotations take {span} per half lap")
        return orbit(brentq(lambda x: orbit(x).half_lap_time() - half_lap, *ends, xtol=1e-12))


def orbit_torque(model: RollingModel, constraint, orbit: Orbit, phi: float) -> float:
    """The frame torque [N m] that keeps the ball on ``orbit`` at ``phi`` (bearing friction
    not included)."""
    theta, dtheta, ddtheta = constraint(phi)
    dphi = float(orbit.speed(phi))
    ddphi = 0.5 * float(orbit.W(phi, 1))
    return model.torque_for(theta, phi, dtheta * dphi, dphi, dtheta * ddphi + ddtheta * dphi**2)[0]


def gait_profile(model: RollingModel, constraint, orbit: Orbit, plate: Plate | None = None, points: int = 180) -> dict[str, np.ndarray]:
    """Along ``orbit``: the torque [N m], and the in-plane normal force [N] and friction ratio
    ``|lambda_t| / lambda_n`` the simulator gives there in rolling."""
    sim = Simulator(model.params, plate) if plate is not None else Simulator(model.params)
    phi = np.linspace(0.0, 2.0 * np.pi, points, endpoint=False)
    torque, normal, ratio = np.empty(points), np.empty(points), np.empty(points)
    for i, a in enumerate(phi):
        theta, dtheta, _ = constraint(a)
        dphi = float(orbit.speed(a))
        torque[i] = orbit_torque(model, constraint, orbit, a)
        q, qd = sim.rolling_state(a, float(theta), dphi, float(dtheta) * dphi)
        sim.set_state(q, qd)
        sim.step(torque[i] + model.params.frame_coulomb * np.sign(qd[0]), 1e-9)
        normal[i] = sim.normal_force()
        ratio[i] = abs(sim.friction_force()) / max(normal[i], 1e-12)
    return {"phi": phi, "torque": torque, "normal_force": normal, "friction_ratio": ratio}


def gait_cost(model: RollingModel, constraint, half_lap: float = 1.75, plate: Plate | None = None) -> float:
    """How close the rolling at half-lap time ``half_lap`` [s] on ``constraint`` comes to the
    real robot's limits: the largest of the mean torque over 0.031 N m, the peak torque over
    0.1 N m and the friction ratio over the static friction cone (10 where there is no rotation)."""
    cone = model.params.friction_static * model.params.groove_factor
    try:
        g = gait_profile(model, constraint, Orbit.for_half_lap(model, constraint, half_lap), plate, 90)
    except (ValueError, RuntimeError):
        return 10.0
    u = np.abs(g["torque"])
    return float(max(u.mean() / 0.031, u.max() / 0.1, g["friction_ratio"].max() / cone)) if np.isfinite(u).all() else 10.0


def tune_corrections(model: RollingModel | None = None, half_lap: float = 1.75, start: tuple[float, ...] = (0.0, 0.0),
                     plate: Plate | None = None, evaluations: int = 80) -> tuple[float, ...]:
    """Harmonic corrections of :class:`UprightConstraint` that minimize :func:`gait_cost`
    (Nelder-Mead from ``start``, at most ``evaluations`` evaluations of a few seconds each)."""
    from scipy.optimize import minimize

    model = model or RollingModel()
    upright = UprightConstraint(plate, model.params)
    result = minimize(lambda c: gait_cost(model, upright.with_corrections(tuple(c)), half_lap, plate), np.asarray(start, dtype=float),
                      method="Nelder-Mead", options={"maxfev": evaluations, "xatol": 1e-3, "fatol": 1e-3})
    return tuple(float(c) for c in result.x)


class TransverseDesign:
    """Orbital stabilization of the rolling at half-lap time ``half_lap`` [s] in ``direction``
    (+1: varphi increasing) on ``constraint``: the orbit, the transverse linearization along it
    (module docstring) and the periodic Riccati solution for weights ``Q = diag(q)`` on
    ``(I [rad^2/s^2], y [rad], y' [rad/s])`` and ``r`` on ``v [rad/s^2]``, tabulated over one turn.
    The default weights were chosen on validation episodes (50 each) among ``q_I`` = 1, 2, 4, 10,
    30: from 4 down every episode rolls on the default robot, at the identified frame inertia and
    on the measured outline; 1 slips 7% of the time at the identified inertia, 10 and more drop
    the ball on the measured outline."""

    def __init__(self, model: RollingModel | None = None, constraint=None, half_lap: float = 1.75, direction: float = 1.0,
                 q: tuple[float, float, float] = (4.0, 10.0, 1.0), r: float = 1.0, points: int = 720, laps: int = 6) -> None:
        self.model = model or RollingModel()
        self.constraint = constraint or UprightConstraint(params=self.model.params)
        self.direction = 1.0 if direction >= 0 else -1.0
        self.orbit = Orbit.for_half_lap(self.model, self.constraint, half_lap, self.direction)
        progress = np.linspace(0.0, 2.0 * np.pi, points + 1)
        mats = [self.linearization(self.direction * p) for p in progress]
        a_spline = CubicSpline(progress, np.array([m[0] for m in mats]), axis=0)
        b_spline = CubicSpline(progress, np.array([m[1] for m in mats]), axis=0)
        speed = CubicSpline(progress, np.abs(self.orbit.speed(self.direction * progress)))
        weights, inverse_r = np.diag(q), 1.0 / r

        def riccati(p, flat):
            # backward in time along the orbit, with progress p as the independent variable
            pm = flat.reshape(3, 3)
            a, b = a_spline(p), b_spline(p)[:, None]
            dp_dt = -(a.T @ pm + pm @ a - inverse_r * pm @ b @ b.T @ pm + weights)
            return (dp_dt / speed(p)).ravel()

        pm = np.eye(3)
        for _ in range(laps):
            sol = solve_ivp(riccati, (2.0 * np.pi, 0.0), pm.ravel(), t_eval=progress[::-1], rtol=1e-8, atol=1e-10)
            pm = sol.y[:, -1].reshape(3, 3)
        riccati_solution = sol.y.T[::-1].reshape(-1, 3, 3)
        self.riccati = 0.5 * (riccati_solution + riccati_solution.transpose(0, 2, 1))
        self.progress = progress
        gains = np.array([-inverse_r * b_spline(p) @ pp for p, pp in zip(progress, self.riccati)])
        gains[-1] = gains[0]
        self._gains = CubicSpline(progress, gains, axis=0, bc_type="periodic")
        self._a, self._b, self._speed = a_spline, b_spline, speed

    def monodromy(self) -> np.ndarray:
        """The closed loop's monodromy matrix (3 x 3): ``x(T) = Phi x(0)`` over one lap of the
        linearized transverse dynamics under ``v = K x``; orbitally stable where its spectral
        radius is below 1."""
        def rate(p, flat):
            closed = self._a(p) + np.outer(self._b(p), self._gains(p))
            return (closed @ flat.reshape(3, 3) / self._speed(p)).ravel()

        return solve_ivp(rate, (0.0, 2.0 * np.pi), np.eye(3).ravel(), rtol=1e-9, atol=1e-12).y[:, -1].reshape(3, 3)

    def linearization(self, phi: float) -> tuple[np.ndarray, np.ndarray]:
        """``A, B`` of the transverse linearization at ``phi`` on the orbit."""
        model, constraint = self.model, self.constraint
        theta, dtheta, _ = constraint(phi)
        dphi = float(self.orbit.speed(phi))
        alpha, beta, _ = reduced_coefficients(model, constraint, phi)
        mass, _ = model.mass_matrix(phi)
        g_y, g_yd = model.row_slopes(theta, phi, dtheta * dphi, dphi)
        g_ydd = mass[1, 0]
        k = -2.0 * dphi / alpha
        a = np.array([[-2.0 * dphi * beta / alpha, k * g_y, k * g_yd], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
        return a, np.array([k * g_ydd, 0.0, 1.0])

    def gains(self, phi: float) -> np.ndarray:
        """The feedback ``K`` at ``phi``: ``v = K (I, y, y')``."""
        return self._gains(np.mod(self.direction * phi, 2.0 * np.pi))

    def transverse(self, theta: float, phi: float, dtheta: float, dphi: float) -> np.ndarray:
        """Transverse coordinates ``(I, y, y')`` of a state."""
        target, slope, _ = self.constraint(phi)
        return np.array([dphi**2 - float(self.orbit.W(phi)), theta - float(target), dtheta - float(slope) * dphi])

    def launch_tilt(self, phi: float) -> float:
        """The sign of ``y`` [rad] that accelerates a ball at rest on the constraint at ``phi``
        in the design's direction (from the ball's row: ``alpha phi'' = -g_y y``)."""
        theta, _, _ = self.constraint(phi)
        alpha, _, _ = reduced_coefficients(self.model, self.constraint, phi)
        g_y, _ = self.model.row_slopes(theta, phi, 0.0, 0.0)
        return float(-self.direction * np.sign(g_y / alpha))

    def torque(self, theta: float, phi: float, dtheta: float, dphi: float, v: float | None = None) -> float:
        """The frame torque [N m] (bearing friction compensated) that imposes ``y'' = v`` by
        partial feedback linearization, ``v = K (I, y, y')`` unless given."""
        model = self.model
        _, slope, curvature = self.constraint(phi)
        if v is None:
            v = float(self.gains(phi) @ self.transverse(theta, phi, dtheta, dphi))
        mass, _ = model.mass_matrix(phi)
        b = model.bias(theta, phi, dtheta, dphi)
        # y'' = v: theta'' = Theta' phi'' + Theta'' phi'^2 + v, with phi'' from the ball's row
        ddphi = -(mass[1, 0] * (curvature * dphi**2 + v) + b[1]) / (mass[1, 0] * slope + mass[1, 1])
        ddtheta = slope * ddphi + curvature * dphi**2 + v
        p = model.params
        return float(mass[0, 0] * ddtheta + mass[0, 1] * ddphi + b[0] + p.frame_coulomb * np.sign(dtheta) + p.frame_viscous * dtheta)
