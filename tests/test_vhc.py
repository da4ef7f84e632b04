"""Model-based control: the rolling model against the simulator, the reduced dynamics on a
virtual constraint, the periodic Riccati solution and the transverse controller in closed loop."""

import gymnasium as gym
import numpy as np
import pytest

import butterfly_gym as bg
from butterfly_gym.controllers import TransverseLQR, transverse_design
from butterfly_gym.vhc import AtanConstraint, Orbit, RollingModel, SineConstraint, UprightConstraint, reduced_coefficients


@pytest.fixture(scope="module")
def model():
    return RollingModel()


@pytest.fixture(scope="module")
def design():
    return transverse_design()


@pytest.mark.parametrize(("varphi", "theta", "rate", "theta_rate", "torque"),
                         [(0.3, 0.1, 1.0, 0.5, 0.02), (2.5, 2.0, -1.5, 0.3, 0.05), (-1.0, 0.4, 0.7, -2.0, -0.03)])
def test_rolling_model_gives_the_simulators_accelerations(model, varphi, theta, rate, theta_rate, torque):
    """The model, derived from the Lagrangian with the outline's R_c(varphi) and spin ratio,
    against the core's constrained accelerations (ample friction, no bearing friction)."""
    p = bg.Params(frame_coulomb=0.0, friction_static=10.0, friction_kinetic=10.0)
    sim = bg.Simulator(p)
    sim.set_state(*sim.rolling_state(varphi, theta, rate, theta_rate))
    sim.step(torque, 1e-9)
    assert sim.mode == "stick"
    q, qd = sim.state()
    ours = RollingModel(p).accelerations(q[0], q[2], qd[0], qd[2], torque)
    theirs = sim.accelerations()[[0, 2]]
    assert np.allclose(ours, theirs, rtol=1e-6, atol=1e-6), (ours, theirs)


def test_upright_constraint_leaves_the_ball_at_rest_anywhere(model):
    """With the contact normal upright, gravity has no component along the ball's path."""
    upright = UprightConstraint(corrections=())
    scale = model.m * model.g * 0.1
    gammas = [reduced_coefficients(model, upright, a)[2] for a in np.linspace(-3.0, 3.0, 25)]
    assert np.max(np.abs(gammas)) < 1e-6 * scale
    # the sine form does not: the ball rolls towards the waist
    assert np.max(np.abs([reduced_coefficients(model, SineConstraint(0.3), a)[2] for a in (0.5, 1.0)])) > 1e-3 * scale


def test_constraint_families_give_their_derivatives():
    for constraint in (SineConstraint(0.49), AtanConstraint(-0.3, (1.0, 0.2)), UprightConstraint()):
        phi, h = np.linspace(-3.0, 3.0, 13), 1e-5
        theta, slope, curvature = constraint(phi)
        assert np.allclose(slope, (constraint(phi + h)[0] - constraint(phi - h)[0]) / (2 * h), atol=1e-6)
        assert np.allclose(curvature, (constraint(phi + h)[1] - constraint(phi - h)[1]) / (2 * h), atol=1e-5)


def test_tuned_corrections_lower_the_gait_cost(model):
    from butterfly_gym.vhc import gait_cost, tune_corrections

    upright = UprightConstraint(corrections=())
    start = gait_cost(model, upright.with_corrections((0.0, 0.0)))
    tuned = tune_corrections(model, evaluations=6)
    assert len(tuned) == 2 and gait_cost(model, upright.with_corrections(tuned)) < start
    # the defaults: mean torque a third of the real robot's, friction far inside the cone
    assert gait_cost(model, UprightConstraint()) < 0.4


def test_orbit_closes_and_has_the_commanded_half_lap(model):
    orbit = Orbit.for_half_lap(model, UprightConstraint(), 1.75)
    assert orbit.rotates and abs(orbit.closure) < 1e-6 * orbit.w.max()
    assert orbit.half_lap_time() == pytest.approx(1.75, abs=1e-6)
    # the reduced dynamics integrated in time for one period return to the start
    from scipy.integrate import solve_ivp

    def rate(_, x):
        phi, dphi = x
        return [dphi, -(orbit.beta(phi) * dphi**2 + orbit.gamma(phi)) / orbit.alpha(phi)]

    start = [0.0, float(orbit.speed(0.0))]
    end = solve_ivp(rate, (0.0, 2 * orbit.half_lap_time()), start, rtol=1e-13, atol=1e-13).y[:, -1]
    assert abs(end[0] - 2 * np.pi) < 1e-8 and abs(end[1] - start[1]) < 1e-8, end


def test_closed_loop_monodromy_is_contracting(design):
    radius = np.max(np.abs(np.linalg.eigvals(design.monodromy())))
    assert radius < 1.0, radius


def test_riccati_solution_is_periodic_and_positive_definite(design):
    p = design.riccati
    assert np.allclose(p[0], p[-1], rtol=1e-4, atol=1e-8)
    assert all(np.linalg.eigvalsh(x).min() > 0 for x in p[::30])


def test_transverse_lqr_stays_on_the_orbit_from_an_orbit_state(design):
    sim = bg.Simulator()
    theta, slope, _ = design.constraint(0.0)
    speed = float(design.orbit.speed(0.0))
    sim.set_state(*sim.rolling_state(0.0, float(theta), speed, float(slope) * speed))
    controller = TransverseLQR(design=design)
    controller.launched = True
    worst = np.zeros(3)
    for _ in range(700):
        q, qd = sim.state()
        sim.step(controller(q, qd) * controller.max_torque, 0.01)
        assert sim.mode == "stick"
        worst = np.maximum(worst, np.abs(design.transverse(q[0], q[2], qd[0], qd[2])))
    # 7 s at a half lap of 1.75 s: two laps
    assert sim.state()[0][2] / (2 * np.pi) == pytest.approx(2.0, abs=0.05)
    # the frame within 0.01 rad of the constraint, the level within 10% of the orbit's largest W
    assert worst[1] < 0.01 and worst[0] < 0.1 * design.orbit.w.max(), worst


def roll_on_the_state(env, controller, steps: int) -> dict:
    """``steps`` of ``controller`` on the env's exact state, asserting no drop and no flight;
    the last info."""
    for _ in range(steps):
        q, qd = env.unwrapped.simulator().state()
        _, _, terminated, _, info = env.step(np.array([controller(q, qd)], dtype=np.float32))
        assert not terminated
        assert bg.CONTACT_MODES[info["mode"]] != "flight"
    return info


def test_transverse_lqr_evaluates_the_torque_half_a_hold_ahead(design):
    """``ahead`` is the rolling model's state half a hold later under the last torque: against
    the model integrated finely (constant torque), within the error of constant accelerations
    over h = 5 ms (the angles to h^3, the rates to h^2 times the jerk)."""
    controller = TransverseLQR(design=design, hold=0.01)
    controller.last_torque = 0.03
    state = (0.4, 0.6, 1.2, 1.8)
    ahead = np.array(controller.ahead(np.array([state[0], 0.1, state[1], 0.0]), np.array([state[2], 0.0, state[3], 0.0])))
    x, h = np.array(state, dtype=float), 0.005 / 500
    for _ in range(500):
        acc = design.model.accelerations(x[0], x[1], x[2], x[3], 0.03)
        x = x + h * np.array([x[2], x[3], acc[0], acc[1]])
    assert np.allclose(ahead[:2], x[:2], atol=1e-5) and np.allclose(ahead[2:], x[2:], atol=2e-3), (ahead, x)
    # the rates moved by the accelerations: the prediction is not the sampled state
    assert abs(ahead[2] - state[2]) > 10 * 2e-3
    still = TransverseLQR(design=design, hold=0.0)
    assert still.ahead(np.array([0.4, 0.1, 0.6, 0.0]), np.array([1.2, 0.0, 1.8, 0.0])) == state


def test_transverse_lqr_remembers_the_clipped_torque_and_forgets_it_at_reset(design):
    controller = TransverseLQR(design=design)
    theta, _, _ = design.constraint(0.3)
    action = controller(np.array([float(theta) + 1.0, 0.1, 0.3, 0.0]), np.zeros(4))
    assert abs(action) == 1.0 and controller.last_torque == action * controller.max_torque
    controller.reset()
    assert controller.last_torque == 0.0 and not controller.launched


def test_transverse_lqr_launches_again_when_the_ball_stops(design):
    """Held by the bearing's friction the ball can stop on the constraint with the feedback's
    torque below the friction: below ``relaunch_fraction`` of the orbit's speed for
    ``relaunch_after`` the launch starts again; a shorter dip, or the orbit, leaves it launched."""
    theta, slope, _ = design.constraint(0.3)
    speed = float(design.orbit.speed(0.3))
    q = np.array([float(theta), 0.1, 0.3, 0.0])
    stopped, rolling = np.array([0.0, 0.0, 0.1 * speed, 0.0]), np.array([float(slope) * speed, 0.0, speed, 0.0])
    controller = TransverseLQR(design=design, hold=0.01, relaunch_after=0.05)
    controller.launched = True
    for _ in range(4):
        controller(q, stopped)
    assert controller.launched and controller.stopped_for == pytest.approx(0.04)
    controller(q, rolling)
    assert controller.launched and controller.stopped_for == 0.0
    for _ in range(5):
        controller(q, stopped)
    assert not controller.launched and controller.stopped_for == 0.0
    controller(q, np.array([0.0, 0.0, 0.5 * speed, 0.0]))
    assert not controller.launched  # the launch hands over at launch_fraction only


def test_transverse_lqr_rolls_the_calibrated_robot_on_its_exact_state_at_100_hz():
    """The torque held for the control period from the state half a period ahead: the calibrated
    robot (its light, nearly solid ball), on its exact state, rolls without a drop or flight."""
    env = gym.make("ButterflyRoll-v0", robot="ntnu-2021")
    config = env.unwrapped.config
    controller = TransverseLQR(hold=config.control_period, design=transverse_design(params=config.params, plate=config.plate))
    env.reset(seed=3)
    # 6 s at about 2.1 s a half lap, the launch included: more than a lap
    assert roll_on_the_state(env, controller, 600)["laps"] > 1.0


@pytest.mark.parametrize("direction", ["forward", "backward"])
def test_transverse_lqr_launches_from_the_env_start_and_rolls_in_the_commanded_direction(direction):
    env = gym.make("ButterflyRoll-v0", direction=direction)
    env.reset(seed=11)
    sign = 1.0 if direction == "forward" else -1.0
    controller = TransverseLQR(direction=sign)
    start = env.unwrapped.simulator().state()[0][2]
    assert roll_on_the_state(env, controller, 1000)["laps"] > 2.0
    assert sign * (env.unwrapped.simulator().state()[0][2] - start) > 4 * np.pi


def test_transverse_designs_are_cached_by_value_and_bounded(monkeypatch):
    from collections import OrderedDict

    from butterfly_gym import controllers

    monkeypatch.setattr(controllers, "_DESIGNS", OrderedDict())
    monkeypatch.setattr(controllers, "DESIGN_CACHE_SIZE", 2)
    first = transverse_design(1.75, 1.0)
    assert transverse_design(1.75, 1.0) is first
    second, third = transverse_design(1.8, 1.0), transverse_design(1.85, 1.0)
    # found by the bad-input property test: 10,000 half-lap times kept 23 GB of designs
    assert list(controllers._DESIGNS.values()) == [second, third]
    assert transverse_design(1.8, 1.0) is second and list(controllers._DESIGNS.values()) == [third, second]
