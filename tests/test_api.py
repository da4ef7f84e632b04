"""The Python API: names, types, shapes, and a clear exception for every kind of bad input."""

import copy
import math
import pickle
import threading
import time

import numpy as np
import pytest

import butterfly_gym as bg
from butterfly_gym import plates


def test_state_is_float64_arrays_of_shape_4(sim):
    q, qd = sim.state()
    for a in (q, qd):
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (4,)
    assert sim.mode == "stick" and sim.frame_mode in ("free", "stuck")
    assert sim.time == 0.0


def test_rest_state_is_in_contact_at_rest_at_the_requested_angle(sim):
    q, qd = sim.rest_state(varphi=0.4, theta=0.1)
    assert q[2] == 0.4 and q[0] == 0.1 and not qd.any()
    sim.set_state(q, qd)
    assert abs(sim.gap()) < 1e-15
    phi = sim.contact_angle()
    rc, varphi = sim.plate.center_of_ball(phi, sim.params.effective_radius)
    assert rc == pytest.approx(q[1], abs=1e-15) and varphi == pytest.approx(0.4, abs=1e-14)


def test_step_advances_time_and_reports_events(sim):
    sim.step(0.0, 0.25)
    assert sim.time == pytest.approx(0.25, abs=1e-15)
    assert isinstance(sim.last_events, list)
    assert set(sim.event_counts) == {
        "impact", "lift_off", "slip_start", "stick_start", "slip_reversal", "frame_stick", "frame_release", "inconsistent",
        "frictionless_impact",
    }
    assert math.isfinite(sim.energy()) and sim.normal_force() > 0.0


def test_dropped_ball_event_carries_the_state(sim):
    r = sim.params.effective_radius
    sim.set_state([0.0, 0.069 + r + 0.01, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0])
    assert sim.mode == "flight" and sim.gap() == pytest.approx(0.01, abs=1e-12)
    while not sim.last_events:
        sim.step(0.0, 0.01)
    time, kind, q, qd = sim.last_events[0]
    assert kind == "impact" and q.shape == (4,) and qd[1] > 0.0
    assert time == pytest.approx(math.sqrt(2 * 0.01 / 9.81), abs=1e-12)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("ball_mass", 0.0),
        ("ball_mass", -1.0),
        ("ball_radius", math.nan),
        ("ball_inertia", 0.0),
        ("frame_inertia", -1e-3),
        ("friction_static", -0.1),
        ("friction_kinetic", 2.0),
        ("restitution", 1.5),
        ("restitution", -0.1),
        ("plate_distance", 0.04),
        ("time_step", 0.0),
        ("time_step", 1.0),
        ("event_tolerance", 0.0),
        ("capture_speed", math.inf),
        ("frame_coulomb", -1.0),
        ("frame_viscous", -1.0),
        ("gravity", -9.81),
    ],
)
def test_invalid_parameter_is_a_value_error_naming_it(field, value):
    with pytest.raises(ValueError, match=field) as info:
        bg.Params(**{field: value})
    assert "must be" in str(info.value)


def test_params_are_immutable_validated_copies():
    p = bg.Params(ball_mass=4e-3)
    assert p.ball_mass == 4e-3 and p.ball_radius == 16.55e-3
    q = p.replace(friction_static=0.9)
    assert q.friction_static == 0.9 and p.friction_static == 0.5
    with pytest.raises(AttributeError):
        p.ball_mass = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError, match='unexpected field "ball_mas"'):
        bg.Params(ball_mas=1.0)
    with pytest.raises(TypeError, match="real number"):
        bg.Params(ball_mass="heavy")
    with pytest.raises(ValueError, match="frame_drive"):
        bg.Params(frame_drive="position")
    assert pickle.loads(pickle.dumps(q)) == q
    assert set(p.to_dict()) == set(bg.Params.fields())
    default = bg.Params()
    assert default.effective_radius == pytest.approx(10.8468e-3, rel=1e-5)
    assert default.inertia_ratio == pytest.approx(1.552, rel=1e-3)


def test_plate_queries_and_refusals():
    b = plates.Butterfly()
    assert b.radius(0.0) == pytest.approx(0.069) and b.radius(math.pi / 2) == pytest.approx(0.150)
    lo, hi = b.radius_range
    assert lo == pytest.approx(0.069) and hi == pytest.approx(0.150)
    phi, dist = b.closest_point(0.0, 0.09)
    assert phi == pytest.approx(0.0, abs=1e-12) and dist == pytest.approx(0.09 - 0.069, abs=1e-14)
    # from high above the waist the lobes' shoulders are nearer than the waist's floor
    phi, dist = b.closest_point(0.0, 0.2)
    assert abs(phi) > 0.3 and dist < 0.2 - 0.069
    with pytest.raises(ValueError, match=r"radius must stay within \[0.001, 10000\] m"):
        bg.Plate.circle(1e-4)
    with pytest.raises(ValueError, match="radius must be > 0"):
        plates.Butterfly(a=0.03, b=0.05)
    with pytest.raises(ValueError, match="semi_x"):
        plates.Ellipse(0.0, 0.1)
    with pytest.raises(ValueError, match="cos"):
        plates.Fourier([])
    with pytest.raises(ValueError, match="phi_p"):
        b.radius(math.nan)
    with pytest.raises(ValueError, match="concave"):
        b.contact_angle(0.0, 0.06)
    for plate in (b, plates.Circle(0.1), plates.Ellipse(0.12, 0.09), plates.Measured()):
        back = pickle.loads(pickle.dumps(plate))
        assert repr(back) == repr(plate) and back.radius(0.7) == plate.radius(0.7)


def test_a_ball_too_large_for_the_waist_is_refused():
    sharp = plates.Butterfly(a=0.1, b=0.06)
    with pytest.raises(ValueError, match="plate.*concave"):
        bg.Simulator(plate=sharp)


@pytest.mark.parametrize(
    ("q", "qd", "message"),
    [
        ([0.0, math.nan, 0.0, 0.0], [0.0] * 4, "finite"),
        ([0.0, 0.1, 0.0, 0.0], [math.inf, 0.0, 0.0, 0.0], "finite"),
        ([0.0, 0.05, 0.0, 0.0], [0.0] * 4, "penetrates"),
        ([0.0, -0.1, 0.0, 0.0], [0.0] * 4, "R_c"),
        ([0.0, 2e5, 0.0, 0.0], [0.0] * 4, r"R_c = q\[1\] must be in \(0, 100000"),
        ([0.0, 0.2, 0.0, 0.0], [0.0, 2e4, 0.0, 0.0], "rates within"),
        ([3e6, 0.2, 0.0, 0.0], [0.0] * 4, "angles must be within"),
        ([0.0, 0.1, 0.0], [0.0] * 4, r"shape \(4,\)"),
        ([0.0, 0.1, 0.0, 0.0], [0.0] * 5, r"qd must have shape \(4,\)"),
    ],
)
def test_bad_states_are_value_errors_and_leave_the_state_alone(sim, q, qd, message):
    before = [a.copy() for a in sim.state()]
    with pytest.raises(ValueError, match=message):
        sim.set_state(q, qd)
    for a, b in zip(before, sim.state()):
        np.testing.assert_array_equal(a, b)


def test_states_of_the_wrong_type_are_type_errors(sim):
    with pytest.raises(TypeError):
        sim.set_state("theta", [0.0] * 4)
    with pytest.raises(TypeError):
        sim.set_state(np.zeros((2, 2)), [0.0] * 4)


@pytest.mark.parametrize(("command", "duration", "name"), [
    (math.nan, 0.01, "command"), (11.0, 0.01, r"command = 11 is invalid: must be finite and within \+-10 N m"),
    (0.0, 0.0, "duration"), (0.0, -1.0, "duration"), (0.0, math.inf, "duration"), (0.0, 1e4, "duration"),
])
def test_bad_step_arguments_are_value_errors(sim, command, duration, name):
    with pytest.raises(ValueError, match=name):
        sim.step(command, duration)
    assert sim.time == 0.0


@pytest.mark.parametrize("kind", ["copy", "deepcopy", "pickle"])
def test_copies_are_independent_and_continue_bit_identically(sim, kind):
    sim.step(0.01, 0.1)
    twin = {"copy": copy.copy, "deepcopy": copy.deepcopy, "pickle": lambda s: pickle.loads(pickle.dumps(s))}[kind](sim)
    assert twin.plate.radius(0.3) == sim.plate.radius(0.3) and twin.params == sim.params
    for i in range(150):  # the torque drops the ball: flight and impacts too
        torque = 0.08 * np.sin(0.1 * i)
        sim.step(torque, 0.01)
        twin.step(torque, 0.01)
        for a, b in zip(sim.state(), twin.state()):
            assert a.tobytes() == b.tobytes(), (kind, i)
        assert (sim.time, sim.mode, sim.event_counts) == (twin.time, twin.mode, twin.event_counts)
    assert sim.event_counts["lift_off"] > 0
    sim.step(0.0, 0.1)
    assert sim.time != twin.time


def test_corrupt_pickles_are_value_errors(sim):
    restore, (data, plate) = sim.__reduce__()
    for bad in (b"", data[: len(data) // 2], b"\xff" * 64):
        with pytest.raises(ValueError, match="not a simulator snapshot"):
            restore(bad, plate)


def test_step_releases_the_gil():
    # one long call of the physics (1e5 sub-steps of 10 ms at rest) while a pure-Python thread
    # counts: with the GIL released the counter runs during the call, with it held it cannot
    sim = bg.Simulator()
    count, running = [0], [True]

    def counter():
        while running[0]:
            count[0] += 1

    thread = threading.Thread(target=counter)
    thread.start()
    try:
        time.sleep(0.01)
        before = count[0]
        start = time.perf_counter()
        sim.step(0.0, 1000.0)
        seconds = time.perf_counter() - start
        during = count[0] - before
    finally:
        running[0] = False
        thread.join()
    assert sim.time == pytest.approx(1000.0)
    # the counter managed at least a million increments a second of the call (it does 1e7+)
    assert seconds > 0.01 and during > 1e6 * seconds, (during, seconds)


def _end_state(sim, q, qd, command, duration):
    copy_ = bg.Simulator(sim.params.replace(tolerance=1e-13), sim.plate)
    copy_.set_state(q, qd)
    copy_.step(command, duration)
    return np.concatenate(copy_.state())


def test_linearize_matches_differences_of_the_step_and_leaves_the_state_alone():
    """In flight (no manifold) A and B against central differences of the step computed here."""
    sim = bg.Simulator(bg.Params(frame_coulomb=0.0))
    q, qd = np.array([0.1, 0.13, 0.2, 0.0]), np.array([0.5, 0.1, -1.0, 3.0])
    sim.set_state(q, qd)
    lin = sim.linearize(0.02, 0.005)
    A, B = lin
    assert A.shape == (8, 8) and B.shape == (8,) and lin.tangent.shape == (8, 8) and not lin.mode_change
    assert np.array_equal(np.concatenate(sim.state()), np.concatenate([q, qd])) and sim.time == 0.0
    h = 1e-5
    x = np.concatenate([q, qd])
    columns = []
    for i in range(8):
        e = np.zeros(8)
        e[i] = h
        plus, minus = _end_state(sim, *np.split(x + e, 2), 0.02, 0.005), _end_state(sim, *np.split(x - e, 2), 0.02, 0.005)
        columns.append((plus - minus) / (2 * h))
    reference = np.column_stack(columns)
    assert np.max(np.abs(A - reference)) < 1e-6 * np.max(np.abs(reference))
    b_ref = (_end_state(sim, q, qd, 0.02 + 1e-4, 0.005) - _end_state(sim, q, qd, 0.02 - 1e-4, 0.005)) / 2e-4
    assert np.max(np.abs(B - b_ref)) < 1e-6 * np.max(np.abs(b_ref))


def test_linearize_in_the_locked_waist_has_the_small_oscillation_eigenvalues():
    p = bg.Params(frame_drive="velocity", friction_static=1e6, friction_kinetic=1e6, frame_coulomb=0.0)
    sim = bg.Simulator(p)
    lin = sim.linearize(0.0, 0.01)
    assert sim.mode == "stick" and lin.tangent.shape == (8, 5) and lin.reduced.shape == (5, 5)
    # tangent vectors keep the gap, normal speed and slip speed at zero to first order
    assert np.allclose(lin.tangent.T @ lin.tangent, np.eye(5), atol=1e-12)
    w = 2 * np.pi / 0.643715
    eig = np.linalg.eigvals(lin.reduced)
    assert np.min(np.abs(eig - np.exp(1j * w * 0.01))) < 1e-6, eig


def test_env_linearize_is_the_simulators_at_the_episode_torque():
    import gymnasium as gym

    env = gym.make("ButterflyRoll-v0")
    env.reset(seed=3)
    sim = env.unwrapped.simulator()
    A, B = env.unwrapped.linearize(np.array([0.5], dtype=np.float32))
    A2, B2 = sim.linearize(0.5 * env.unwrapped.episode_max_torque, 0.01)
    assert np.array_equal(A, A2) and np.array_equal(B, B2)
    with pytest.raises(ValueError, match="action"):
        env.unwrapped.linearize(np.array([np.nan]))
