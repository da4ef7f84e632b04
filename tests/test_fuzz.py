"""Random states, commands and parameters: no exception but ValueError, no NaN, no penetration,
no energy above the motor's work."""


import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import butterfly_gym as bg

finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    varphi=st.floats(-4.0, 4.0),
    gap=st.floats(-1e-3, 0.05),
    rates=st.lists(st.floats(-20.0, 20.0), min_size=4, max_size=4),
    torques=st.lists(st.floats(-0.5, 0.5), min_size=1, max_size=20),
    friction=st.floats(0.0, 100.0),
    restitution=st.floats(0.0, 1.0),
    drive=st.sampled_from(["torque", "velocity"]),
)
# once found: a ball driven into the lower waist at 16 m/s slides fast along it (energy rose
# 0.5% before sub-steps were bounded by the turning rate)
@example(varphi=3.5, gap=0.0, rates=[0.0, -16.0, 0.0, 0.0], torques=[0.0], friction=0.0, restitution=0.0, drive="torque")
def test_random_runs_stay_finite_and_out_of_the_plate(varphi, gap, rates, torques, friction, restitution, drive):
    params = bg.Params(friction_static=friction, friction_kinetic=0.8 * friction, restitution=restitution, frame_drive=drive)
    sim = bg.Simulator(params)
    q, _ = sim.rest_state(varphi)
    q[1] += gap
    try:
        sim.set_state(q, rates)
    except ValueError as err:
        assert gap < 0 and "penetrates" in str(err)
        return
    for u in torques:
        energy, theta = sim.energy(), sim.get_state()[0][0]
        sim.step(u, 0.01)
        q, qd = sim.get_state()
        assert np.isfinite(q).all() and np.isfinite(qd).all()
        assert sim.gap() > -1e-12, f"penetration {sim.gap()} m in mode {sim.mode}"
        if sim.mode != "flight":
            assert abs(sim.gap()) < 1e-12
        if drive == "torque":
            # the motor's work over the step is u times the frame's turn; the rest only dissipates
            work = u * (q[0] - theta)
            assert sim.energy() - energy - work < 1e-9 + 1e-6 * (abs(energy) + abs(work)), "energy rose above the work"


@settings(max_examples=100, deadline=None)
@given(value=finite, field=st.sampled_from(bg.Params.fields()[:-1]))
def test_any_number_for_any_field_is_accepted_or_a_value_error(value, field):
    try:
        params = bg.Params(**{field: value})
    except ValueError as err:
        assert field in str(err)
        return
    try:
        bg.Simulator(params)
    except ValueError as err:
        assert "plate" in str(err) or field in str(err)
