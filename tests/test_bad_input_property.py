"""Random values of random types thrown at every public constructor and entry point: each call
either works (and then gives finite results) or raises ``TypeError``/``ValueError`` whose
message names the argument. Nothing else passes: no other exception, no crash, no NaN.

The examples per test are the hypothesis profile's (``HYPOTHESIS_PROFILE=thorough`` runs
10,000 of each; the default profile runs a few hundred, see ``tests/conftest.py``).
"""

import dataclasses

import gymnasium as gym
import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

import butterfly_gym as bg
from butterfly_gym import controllers, plates
from butterfly_gym.envs import ButterflyRollEnv
from butterfly_gym.envs.config import RollConfig

ID = "ButterflyRoll-v0"

#: Anything a caller might pass: wrong types, non-finite and huge numbers, containers.
ANYTHING = st.one_of(
    st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(), st.floats(-2.0, 2.0), st.integers(-3, 3),
    st.text(max_size=4), st.lists(st.floats(), max_size=4), st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
    st.dictionaries(st.sampled_from(["scale", "friction", "a"]), st.floats(), max_size=2), st.builds(object),
    st.sampled_from([np.float32(0.5), np.int64(3), np.array([0.1]), np.array([[0.1]]), complex(1, 1)]),
)
ENV_ARGS = sorted({f.name for f in dataclasses.fields(RollConfig)} | {"render_mode"})
VECTOR_ARGS = ("num_envs", "max_episode_steps", "num_threads", "autoreset_mode", "render_mode")


def named(fn, names, *args, **kwargs):
    """``fn(*args, **kwargs)``, or None if it raised TypeError/ValueError naming one of ``names``
    (in its message or its notes: PyO3 names a wrongly typed argument in a note, "while
    processing 'radius'", which Python prints with the message)."""
    try:
        return fn(*args, **kwargs)
    except (TypeError, ValueError) as err:
        text = " ".join([str(err), *getattr(err, "__notes__", [])])
        assert any(n in text for n in names), f"{type(err).__name__} that names none of {names}: {text}"
        return None


def finite(*values):
    for v in values:
        assert np.all(np.isfinite(np.asarray(v, dtype=np.float64))), values


@given(name=st.sampled_from(ENV_ARGS), value=ANYTHING)
def test_env_arguments(name, value):
    # the env class itself: gym.make reads render_mode before the env does (and fails on a
    # non-string with an AttributeError of its own)
    env = named(ButterflyRollEnv, [name], **{name: value})
    if env is not None:
        obs, _ = env.reset(seed=0)
        obs2, reward, *_ = env.step(np.zeros(1, dtype=np.float32))
        finite(obs, obs2, reward)


@given(name=st.sampled_from(VECTOR_ARGS), value=ANYTHING)
@example(name="max_episode_steps", value=2**64)  # once an OverflowError from the binding
def test_vector_env_arguments(name, value):
    kwargs = {"num_envs": 2, name: value}
    if name == "num_envs" and isinstance(value, int) and value > 64:
        return  # a valid, merely large batch
    venv = named(gym.make_vec, [name], ID, vectorization_mode="vector_entry_point", **kwargs)
    if venv is not None:
        obs, _ = venv.reset(seed=0)
        finite(obs, venv.step(np.zeros((venv.num_envs, 1)))[0])


@given(seed=ANYTHING, options=st.one_of(ANYTHING, st.fixed_dictionaries({"state": ANYTHING}),
                                         st.fixed_dictionaries({"reset_mask": ANYTHING})))
@example(seed=0.0, options=None).via("once Gymnasium's own error, not a TypeError")
@example(seed=-1, options=None).via("once Gymnasium's own error, not a ValueError")
@example(seed=np.int64(3), options=None)
def test_reset_arguments(seed, options):
    for env in (gym.make(ID), gym.make_vec(ID, num_envs=2)):
        out = named(env.reset, ["seed", "options", "state", "q", "qd", "reset_mask"], seed=seed, options=options)
        if out is not None:
            finite(out[0])


@given(action=ANYTHING)
def test_step_actions(action):
    env, venv = gym.make(ID), gym.make_vec(ID, num_envs=2)
    env.reset(seed=0)
    venv.reset(seed=0)
    for e in (env, venv):
        out = named(e.step, ["action"], action)
        if out is not None:
            finite(out[0], out[1])


@given(field=st.sampled_from(bg.Params.fields()), value=ANYTHING, plate=st.sampled_from([None, plates.Measured()]))
@example(field="time_step", value=2.8e-293, plate=None).via("once a sub-step count that wrapped around")
@example(field="frame_viscous", value=4089, plate=None).via("once a non-finite state: too stiff")
def test_params_and_simulator(field, value, plate):
    params = named(bg.Params, [field], **{field: value})
    if params is None:
        return
    sim = named(bg.Simulator, [field, "plate", "ball"], params, plate)
    if sim is not None:
        sim.step(0.01, 0.01)
        finite(*sim.state())


@given(method=st.sampled_from(["rest_state", "rolling_state", "set_state", "step", "linearize", "energy_of"]),
       a=ANYTHING, b=ANYTHING)
def test_simulator_methods(method, a, b):
    sim = bg.Simulator()
    names = {"rest_state": ["varphi", "theta"], "rolling_state": ["varphi", "theta"], "set_state": ["q", "qd", "state"],
             "step": ["command", "duration"], "linearize": ["command", "duration"], "energy_of": ["q", "qd"]}[method]
    if not hasattr(sim, method):
        return
    out = named(getattr(sim, method), names, a, b)
    if out is not None and method == "step":
        finite(*sim.state())


@given(kind=st.sampled_from(["Butterfly", "Circle", "Ellipse", "Fourier"]), a=ANYTHING, b=ANYTHING)
@example(kind="Fourier", a=None, b=None)
def test_plates(kind, a, b):
    names = {"Butterfly": ["a", "b", "outline"], "Circle": ["radius", "outline"], "Ellipse": ["a", "b", "outline"],
             "Fourier": ["cos", "sin", "outline"]}[kind]
    args = (a,) if kind == "Circle" else (a, b)
    plate = named(getattr(plates, kind), names, *args)
    if plate is not None:
        finite(plate.radius(0.3))


#: Each state controller's settings, by class.
CONTROLLER_SETTINGS = [(controllers.TransverseLQR, n) for n in (
    "half_lap", "direction", "launch_tilt", "launch_kp", "launch_kd", "launch_fraction", "relaunch_fraction",
    "relaunch_after", "max_torque", "hold", "last_torque", "stopped_for")]
CONTROLLER_SETTINGS += [(controllers.VirtualConstraint, f.name) for f in dataclasses.fields(controllers.VirtualConstraint)]


@given(setting=st.sampled_from(CONTROLLER_SETTINGS), value=ANYTHING)
@example(setting=(controllers.TransverseLQR, "half_lap"), value=None)
@example(setting=(controllers.VirtualConstraint, "max_torque"), value=None)
def test_controllers(setting, value):
    kind, name = setting
    controller = named(kind, [name], **{name: value})
    if controller is not None:
        q, qd = bg.Simulator().rolling_state(0.02, 0.0, 0.1)
        finite(controller(q, qd))


@given(name=st.sampled_from(["control_period", "camera_latency", "camera_noise", "encoder_resolution", "process_noise",
                             "latency_spread"]),
       value=ANYTHING)
@example(name="process_noise", value="")
def test_estimator(name, value):
    from butterfly_gym.estimation import RollingEstimator

    named(RollingEstimator, [name], **{name: value})


@given(name=st.sampled_from(["controller", "observation_mode"]), value=ANYTHING)
def test_on_observation(name, value):
    kwargs = {"controller": controllers.ZeroTorque(), name: value}
    named(controllers.OnObservation, [name], **kwargs)


@given(length=ANYTHING, num_envs=ANYTHING)
@example(length=2**32, num_envs=1).via("once a MemoryError: a history of 2^32 actions")
def test_sb3_wrappers(length, num_envs):
    from butterfly_gym.sb3 import ButterflyVecEnv, VecActionHistory

    if isinstance(num_envs, int) and not isinstance(num_envs, bool) and num_envs > 64:
        return
    venv = named(ButterflyVecEnv, ["num_envs"], num_envs=num_envs)
    if venv is None:
        return
    wrapped = named(VecActionHistory, ["length"], venv, length)
    if wrapped is not None:
        finite(wrapped.reset())
