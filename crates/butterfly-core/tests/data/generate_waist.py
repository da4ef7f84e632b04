"""Writes the rolling reference trajectories ``waist_*.csv`` of this folder from an independent
reduced model: rolling without slip leaves one degree of freedom, the contact angle ``phi_p``
on the plate's outline, with the frame angle ``theta(t)`` prescribed. Its Lagrangian is built
here with sympy from the outline's geometry (the ball centre on the outline's offset curve at
the effective radius; its spin from the no-slip condition), not from the simulator's equations,
and integrated with scipy's DOP853 at rtol 1e-12.

    python crates/butterfly-core/tests/data/generate_waist.py [--out DIR]

``tests/test_reference_data.py`` runs it and compares its output with the committed files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent

# docs/physics.md section 2: the default robot
BALL_MASS = 3.0e-3  # [kg]
BALL_RADIUS = 16.55e-3  # [m]
PLATE_DISTANCE = 25e-3  # [m]
BALL_INERTIA = 2.0 / 3.0 * BALL_MASS * BALL_RADIUS**2  # [kg m^2], a hollow ball
GRAVITY = 9.81  # [m/s^2]
A, B = 0.1095, 0.0405  # [m], the outline delta = a - b cos(2 phi_p)
RADIUS = float(np.sqrt(BALL_RADIUS**2 - (PLATE_DISTANCE / 2) ** 2))  # rolling radius in the groove [m]

CASES = {
    "waist_oscillation_locked_frame.csv": {
        "header": [
            "Ball released at rest in contact at contact angle phi_p = 0.3 rad (plate outline angle), frame locked",
            "(theta = 0), rolling without slip; default parameters of docs/physics.md section 2. Independent reduced model",
            "in (theta, phi_p), DOP853 rtol 1e-12. Normal force stays >= {normal} N throughout (no lift-off).",
        ],
        "phi0": 0.3, "rate": 0.0, "duration": 3.0,
    },
    "waist_start_frame_turning.csv": {
        "header": [
            "Frame turned at a constant 0.5 rad/s counter-clockwise from theta = 0; ball starts in the waist",
            "(phi_p = 0) at rest relative to the plate; rolling without slip; default parameters.",
            "Independent reduced model, DOP853 rtol 1e-12. Normal force stays >= {normal} N (no lift-off).",
        ],
        "phi0": 0.0, "rate": 0.5, "duration": 1.0,
    },
}


def model():
    """Functions of ``(t, phi, dphi, rate)``: the acceleration of ``phi``, the simulator's
    coordinates and rates, the spin rate, and the plate's normal force on the ball."""
    t, rate, x, v, a = sp.symbols("t w x v a", real=True)  # time, frame rate, phi_p, phi_p', phi_p''
    theta = rate * t
    delta = A - B * sp.cos(2 * x)
    point = sp.Matrix([delta * sp.sin(x), delta * sp.cos(x)])  # plate frame, phi_p from y towards x
    tangent = point.diff(x)
    normal = sp.Matrix([-tangent[1], tangent[0]]) / sp.sqrt(tangent.dot(tangent))  # outward
    centre = point + RADIUS * normal
    rot = sp.Matrix([[sp.cos(theta), -sp.sin(theta)], [sp.sin(theta), sp.cos(theta)]])
    inertial = rot * centre

    def rate_of(expr):
        """d/dt of an expression of (t, x) along x' = v."""
        return expr.diff(x) * v + expr.diff(t)

    # no slip: the ball turns against the plate by the centre's arc length over the radius
    dpsi = -sp.sqrt(centre.diff(x).dot(centre.diff(x))) * v / RADIUS
    velocity = inertial.applyfunc(rate_of)
    kinetic = (BALL_MASS * velocity.dot(velocity) + BALL_INERTIA * (rate + dpsi) ** 2) / 2
    lagrangian = kinetic - BALL_MASS * GRAVITY * inertial[1]
    # Euler-Lagrange, d/dt dL/dv - dL/dx = 0, is linear in x'': mass x'' + rest = 0
    momentum = lagrangian.diff(v)
    mass = momentum.diff(v)
    rest = momentum.diff(x) * v + momentum.diff(t) - lagrangian.diff(x)
    args = (t, x, v, rate)
    mass_fn, rest_fn = (sp.lambdify(args, e, "numpy", cse=True) for e in (mass, rest))

    def acceleration(t_, x_, v_, w_):
        return -rest_fn(t_, x_, v_, w_) / mass_fn(t_, x_, v_, w_)

    r_c, varphi = sp.sqrt(centre.dot(centre)), sp.atan2(centre[0], centre[1])
    outputs = [theta, r_c, varphi, rate, rate_of(r_c), rate_of(varphi), dpsi]
    coordinates = sp.lambdify(args, outputs, "numpy", cse=True)
    spin = sp.lambdify(args, dpsi, "numpy", cse=True)
    # the plate's force on the ball: mass times acceleration plus the weight's support
    accel = velocity.applyfunc(lambda e: e.diff(x) * v + e.diff(v) * a + e.diff(t))
    force = BALL_MASS * accel + sp.Matrix([0, BALL_MASS * GRAVITY])
    pushing = sp.lambdify((t, x, v, a, rate), (force.T * (rot * normal))[0], "numpy", cse=True)
    return acceleration, coordinates, spin, pushing


def trajectory(phi0: float, rate: float, duration: float, functions) -> tuple[np.ndarray, float]:
    """Rows ``(t, q, qd)`` every 1 ms and the smallest normal force [N]."""
    acceleration, coordinates, spin, pushing = functions

    def rhs(t, y):
        return [y[1], acceleration(t, y[0], y[1], rate), spin(t, y[0], y[1], rate)]

    times = np.linspace(0.0, duration, round(duration / 1e-3) + 1)
    sol = solve_ivp(rhs, (0.0, duration), [phi0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=times)
    rows, normal = [], np.inf
    for t, (x, v, psi) in zip(sol.t, sol.y.T):
        theta, r_c, varphi, dtheta, dr_c, dvarphi, dpsi = coordinates(t, x, v, rate)
        rows.append([t, theta, r_c, varphi, psi, dtheta, dr_c, dvarphi, dpsi])
        normal = min(normal, pushing(t, x, v, acceleration(t, x, v, rate), rate))
    return np.array(rows, dtype=float), float(normal)


def write(out: Path) -> None:
    functions = model()
    for name, case in CASES.items():
        rows, normal = trajectory(case["phi0"], case["rate"], case["duration"], functions)
        header = [line.format(normal=f"{normal:.4f}".rstrip("0")) for line in case["header"]]
        with open(out / name, "w") as f:
            f.writelines(f"# {line}\n" for line in header)
            f.write("t,theta,R_c,varphi,psi,theta_dot,R_c_dot,varphi_dot,psi_dot\n")
            for row in rows:
                f.write(",".join(f"{x:.15e}" for x in row) + "\n")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE, help="folder to write into (default: this one)")
    write(parser.parse_args().out)
