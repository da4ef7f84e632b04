"""M, C, G and the free accelerations against an independent derivation with sympy.

The Lagrangian is built from the inertial kinematics of ball and frame (not from the report's
matrices) and differentiated symbolically; the simulator's matrices must match it at random
states to round-off.
"""

import numpy as np
import pytest
import sympy as sp

import butterfly_gym as bg


@pytest.fixture(scope="module")
def derived():
    t = sp.symbols("t")
    m, jb, jf, g = sp.symbols("m J_b J_f g", positive=True)
    theta, rc, varphi, psi = (sp.Function(n)(t) for n in ("theta", "R_c", "varphi", "psi"))
    q = [theta, rc, varphi, psi]
    # inertial ball centre: plate-frame point R_c (sin varphi, cos varphi) seen from a plate
    # turned counter-clockwise by theta
    x, y = rc * sp.sin(varphi - theta), rc * sp.cos(varphi - theta)
    kinetic = (jf * theta.diff(t) ** 2 + jb * (theta.diff(t) + psi.diff(t)) ** 2 + m * (x.diff(t) ** 2 + y.diff(t) ** 2)) / 2
    lagrangian = kinetic - m * g * y
    qd = [qi.diff(t) for qi in q]
    qdd = [qi.diff(t, 2) for qi in q]
    eqs = [sp.simplify(sp.diff(lagrangian, v).diff(t) - sp.diff(lagrangian, c)) for v, c in zip(qd, q)]
    mass = sp.Matrix([[sp.simplify(e.diff(a)) for a in qdd] for e in eqs])
    rest = sp.Matrix([sp.simplify(e.subs({a: 0 for a in qdd})) for e in eqs])
    gravity = rest.subs({v: 0 for v in qd})
    coriolis_times_qd = sp.simplify(rest - gravity)
    plain = sp.symbols("th r ph ps thd rd phd psd")
    subs = dict(zip(qd + q, plain[4:] + plain[:4]))
    args = (m, jb, jf, g, *plain)
    return (
        sp.lambdify(args, mass.subs(subs), "numpy"),
        sp.lambdify(args, coriolis_times_qd.subs(subs), "numpy"),
        sp.lambdify(args, gravity.subs(subs), "numpy"),
    )


def random_states(n: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = np.array([rng.uniform(-7, 7), rng.uniform(0.05, 0.3), rng.uniform(-7, 7), rng.uniform(-50, 50)])
        yield q, rng.normal(scale=[2.0, 0.5, 5.0, 40.0])


def test_matrices_match_the_symbolic_lagrangian(derived):
    mass_fn, cqd_fn, grav_fn = derived
    sim = bg.Simulator()
    p = sim.params
    consts = (p.ball_mass, p.ball_inertia, p.frame_inertia, p.gravity)
    for q, qd in random_states(50):
        args = (*consts, *q, *qd)
        np.testing.assert_allclose(sim.mass_matrix(q), mass_fn(*args), rtol=1e-13, atol=1e-18)
        cqd = sim.coriolis_matrix(q, qd) @ qd
        np.testing.assert_allclose(cqd, np.asarray(cqd_fn(*args), float).ravel(), rtol=1e-12, atol=1e-16)
        np.testing.assert_allclose(sim.gravity_vector(q), np.asarray(grav_fn(*args), float).ravel(), rtol=1e-13, atol=1e-18)


def test_free_accelerations_solve_the_symbolic_equations(derived):
    mass_fn, cqd_fn, grav_fn = derived
    sim = bg.Simulator()
    p = sim.params
    consts = (p.ball_mass, p.ball_inertia, p.frame_inertia, p.gravity)
    for i, (q, qd) in enumerate(random_states(50, seed=11)):
        torque = 0.01 * (i - 25)
        args = (*consts, *q, *qd)
        mass = np.asarray(mass_fn(*args), float)
        rhs = np.array([torque, 0, 0, 0]) - np.asarray(cqd_fn(*args), float).ravel() - np.asarray(grav_fn(*args), float).ravel()
        np.testing.assert_allclose(sim.free_accelerations(q, qd, torque), np.linalg.solve(mass, rhs), rtol=1e-9, atol=1e-9)
