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
        energy, theta = sim.energy(), sim.state()[0][0]
        sim.step(u, 0.01)
        q, qd = sim.state()
        assert np.isfinite(q).all() and np.isfinite(qd).all()
        assert sim.gap() > -1e-12, f"penetration {sim.gap()} m in mode {sim.mode}"
        if sim.mode != "flight":
            assert abs(sim.gap()) < 1e-12
        if drive == "torque":
            # the motor's work over the step is u times the frame's turn; the rest only dissipates
            work = u * (q[0] - theta)
            assert sim.energy() - energy - work < 1e-9 + 1e-6 * (abs(energy) + abs(work)), "energy rose above the work"


#: The relations between fields Params checks besides each field's range, by the field named.
RELATIONS = {"plate_distance": "2 ball_radius", "ball_radius": "2 ball_radius", "friction_kinetic": "friction_static",
             "friction_static": "friction_static", "frame_viscous": "frame_inertia", "frame_inertia": "frame_inertia"}


@settings(max_examples=300, deadline=None)
@given(value=finite, field=st.sampled_from(sorted(bg.Params.ranges())))
def test_a_field_inside_its_range_is_accepted_and_outside_refused_by_name(value, field):
    low, high, low_closed, _ = bg.Params.ranges()[field]
    inside = (value >= low if low_closed else value > low) and value <= high
    try:
        params = bg.Params(**{field: value})
    except ValueError as err:
        message = str(err)
        assert field in message and " is invalid: must be " in message, message
        # inside its own range a value is refused only by a relation with another field
        assert not inside or RELATIONS.get(field, "-") in message, message
        return
    assert inside, f"{field} = {value} outside [{low}, {high}] was accepted"
    try:
        bg.Simulator(params)
    except ValueError as err:
        # a ball that no longer fits the waist is the plate's to refuse
        assert "plate" in str(err) or "waist" in str(err), str(err)
