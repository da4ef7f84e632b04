"""Robot logs and identification on synthetic logs: the simulator with known parameters through a
sensor model (loop jitter, encoder resolution, camera rate, latency, noise, tilt, zero), written in
the log format, loaded, and identified."""

import math

import numpy as np
import pytest

from butterfly_gym import Params, Simulator, plates
from butterfly_gym.identify import identify_frame, identify_geometry
from butterfly_gym.robot import Camera, Robot
from butterfly_gym.robot_logs import load
from butterfly_gym.synthetic_logs import Sensors, write_log

FRAME_TRUTH = {"frame_inertia": 8.8e-4, "frame_coulomb": 2.6e-3, "frame_torque_bias": 0.6e-3, "frame_viscous": 2e-6}
FAR = (np.array([0.0, 1.0, 0.0, 0.0]), np.zeros(4))


def speed_loop(reference):
    """A proportional speed loop with friction feedforward, as the robot's friction logs were run."""
    return lambda t, q, qd: 0.02 * (reference - qd[1 - 1]) + 0.0025 * math.copysign(1.0, reference)


@pytest.fixture(scope="module")
def frame_logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("frame")
    robot = Robot(params=Params(gravity=0.0, **FRAME_TRUTH))
    paths = []
    for name, torque, duration in [("step", lambda t, q, qd: 0.05, 0.7), ("plus", speed_loop(1.0), 3.0),
                                   ("minus", speed_loop(-1.0), 3.0), ("slow", lambda t, q, qd: 0.01, 1.0)]:
        path = folder / f"{name}.csv"
        write_log(path, robot, torque, duration, FAR, ball=False, seed=len(paths))
        paths.append(path)
    return paths


def test_loader_splits_runs_and_reports_backlog_clip_and_camera(tmp_path):
    rows = ["t_s,torque_Nm,theta_rad,x_m,y_m", "0,0.1,0,0,0", "0,0.1,0,0,0"]
    rows += [f"{4 + 1e-3 * i:.6f},{0.1 if i % 3 else 0.05},{1e-3 * i:.6f},{0.01 * (i // 5):.4f},0.08" for i in range(200)]
    rows += [f"{4 + 1e-3 * i:.6f},0.01,0.3,0,0" for i in range(50)]  # the clock restarts: a second run
    path = tmp_path / "log.csv"
    path.write_text("\n".join(rows) + "\n")
    first, second = load(path)
    assert (first.name, second.name) == ("log#0", "log#1")
    r = first.report
    assert r.backlog_rows == 2 and r.backlog_gap == pytest.approx(4.0)
    assert r.rows == 200 and first.time[0] == 0.0
    assert r.torque_clip == pytest.approx(0.1) and r.clipped_rows == 133
    assert r.camera_updates == 40 and r.camera_hold_rows == (5.0, 5)
    assert r.camera_rate == pytest.approx(200.0, rel=1e-6)
    assert not second.has_ball and second.report.torque_clip is None


def test_loader_reports_the_camera_backlog_and_leaves_its_frames_out(tmp_path):
    # 100 frames drained one a row (1 ms), then one frame every 6 rows
    rows = ["t_s,torque_Nm,theta_rad,x_m,y_m"]
    for i in range(700):
        frame = i if i < 100 else 100 + (i - 100) // 6
        rows.append(f"{1e-3 * i:.6f},0,0,{1e-4 * frame:.6f},0.08")
    path = tmp_path / "log.csv"
    path.write_text("\n".join(rows) + "\n")
    (segment,) = load(path)
    r = segment.report
    assert r.camera_backlog_frames == 100 and r.camera_backlog_time == pytest.approx(0.1)
    assert r.camera_rate == pytest.approx(1000.0 / 6.0, rel=1e-6)
    t, _ = segment.camera()
    assert t[0] == pytest.approx(0.1) and len(t) == 100


def test_loader_names_missing_columns(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("t_s,theta_rad\n0,0\n1,0\n")
    with pytest.raises(ValueError, match="torque_Nm"):
        load(path)


def test_frame_identification_recovers_the_truth(frame_logs):
    segments = [s for p in frame_logs for s in load(p)]
    start = Robot(params=Params(frame_inertia=1.581e-3, frame_coulomb=0.002))
    _, est = identify_frame(segments, start)
    v = est.values
    assert v["frame_inertia"] == pytest.approx(FRAME_TRUTH["frame_inertia"], rel=0.01)
    assert v["frame_coulomb"] == pytest.approx(FRAME_TRUTH["frame_coulomb"], rel=0.05)
    assert v["frame_torque_bias"] == pytest.approx(FRAME_TRUTH["frame_torque_bias"], rel=0.05)
    # each standard error is finite, positive and covers the truth within 4 of itself
    for name in ("frame_inertia", "frame_coulomb", "frame_torque_bias"):
        se = est.standard_errors[name]
        assert 0.0 < se < math.inf and abs(v[name] - FRAME_TRUTH[name]) < 4.0 * se + 1e-3 * abs(FRAME_TRUTH[name]), name


def rocking_ball_log(tmp_path, latency=0.012):
    """A log of the ball rocking in the waist while a position loop swings the frame."""
    truth = Robot(params=Params(plate_distance=26e-3, frame_inertia=8.8e-4), plate_cos=plates.MEASURED_COS,
                  camera=Camera(latency=latency, encoder_offset=0.02, noise=2e-5))
    swing = lambda t, q, qd: -0.05 * (q[0] - 0.08 * math.sin(3.0 * t)) - 0.004 * qd[0]  # noqa: E731
    start = Simulator(truth.params, truth.plate()).rest_state(0.0, 0.0)
    path = tmp_path / "ball.csv"
    write_log(path, truth, swing, 8.0, start, Sensors(), seed=3)
    return truth, load(path)


def test_geometry_identification_recovers_radius_encoder_zero_and_noise(tmp_path):
    truth, segments = rocking_ball_log(tmp_path)
    robot, _ = identify_geometry(segments, Robot())
    assert robot.params.effective_radius == pytest.approx(truth.params.effective_radius, rel=0.01)
    assert abs(robot.camera.encoder_offset - 0.02) < 1e-3
    assert robot.camera.noise == pytest.approx(2e-5, rel=0.3)


@pytest.mark.parametrize("latency", [0.005, 0.012, 0.02])
def test_geometry_identification_recovers_the_latency_within_1_ms(tmp_path, latency):
    _, segments = rocking_ball_log(tmp_path, latency)
    robot, est = identify_geometry(segments, Robot())
    assert abs(robot.camera.latency - latency) < 1e-3
    assert abs(robot.camera.latency - latency) < 3.0 * est.standard_errors["latency"]


def test_smoothed_encoder_is_exact_on_a_quadratic_and_removes_the_encoders_steps():
    from butterfly_gym.robot_logs import local_quadratic

    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.8e-3, 1.4e-3, 2000))
    quadratic = 0.3 - 2.0 * t + 5.0 * t**2
    np.testing.assert_allclose(local_quadratic(t, quadratic, 9), quadratic, rtol=0, atol=1e-12)
    # a swing read through a 1e-3 rad encoder: between rows the steps err by up to half a step,
    # the smoothed angle by less than half as much (RMS; at the swing's turns the encoder rests
    # on one step, which no smoothing undoes)
    swing = 0.08 * np.sin(3.0 * t)
    steps = np.round(swing / 1e-3) * 1e-3
    between = 0.5 * (t[1:] + t[:-1])
    truth = 0.08 * np.sin(3.0 * between)
    raw = np.abs(np.interp(between, t, steps) - truth)[20:-20]
    smooth = np.abs(np.interp(between, t, local_quadratic(t, steps, 9)) - truth)[20:-20]
    assert raw.max() > 4e-4 and smooth.max() <= raw.max() and np.sqrt(np.mean(smooth**2)) < 0.5 * np.sqrt(np.mean(raw**2))


def test_validation_of_the_frame_tells_the_truth_from_the_published_inertia(frame_logs):
    from butterfly_gym.validate import frame_errors

    segments = [s for p in frame_logs for s in load(p)]
    truth = Robot(params=Params(**FRAME_TRUTH))
    published = Robot(params=Params(frame_inertia=1.581e-3))
    right, wrong = frame_errors(segments, truth), frame_errors(segments, published)
    assert [e["log"] for e in right] == ["step", "plus", "minus", "slow"]
    # the encoder's 1e-3 rad steps differentiated over 30 ms: a few hundredths of a rad/s
    assert max(e["rms_rate_error"] for e in right) < 0.1
    assert right[0]["rms_rate_error"] * 20 < wrong[0]["rms_rate_error"]


def test_ball_identification_recovers_rolling_inertia_and_resistance(tmp_path):
    from dataclasses import replace

    from butterfly_gym.identify import identify_ball

    truth, segments = rocking_ball_log(tmp_path)
    truth = replace(truth, params=truth.params.replace(ball_inertia=4.5e-7, rolling_resistance=4e-5))
    path = tmp_path / "resisting.csv"
    swing = lambda t, q, qd: -0.05 * (q[0] - 0.08 * math.sin(3.0 * t)) - 0.004 * qd[0]  # noqa: E731
    write_log(path, truth, swing, 16.0, Simulator(truth.params, truth.plate()).rest_state(0.05, 0.0), Sensors(), seed=5)
    start = replace(truth, params=truth.params.replace(ball_inertia=5.48e-7, rolling_resistance=1e-5))
    robot, est = identify_ball(load(path), start, ["ball_inertia", "rolling_resistance"])
    assert robot.params.ball_inertia == pytest.approx(4.5e-7, rel=0.02)
    assert robot.params.rolling_resistance == pytest.approx(4e-5, rel=0.1)
    for name, value in (("ball_inertia", 4.5e-7), ("rolling_resistance", 4e-5)):
        assert abs(est.values[name] - value) < 3.0 * est.standard_errors[name], name


def test_validation_command_prints_every_figure_writes_json_and_draws(tmp_path, frame_logs):
    import json
    import subprocess
    import sys

    truth, _ = rocking_ball_log(tmp_path)
    robot_file = tmp_path / "robot.json"
    truth.save(robot_file)
    out = subprocess.run([sys.executable, "-m", "butterfly_gym.validate", str(frame_logs[0]), str(tmp_path / "ball.csv"),
                          "--robot", str(robot_file), "--json", str(tmp_path / "v.json"), "--plots", str(tmp_path / "png")],
                         capture_output=True, text=True, check=True, env={"MPLBACKEND": "Agg", **__import__("os").environ})
    assert "RMS error of the rate" in out.stdout and "prediction, ball" in out.stdout
    figures = json.loads((tmp_path / "v.json").read_text())
    model = figures["prediction"]["ball"]["model"]["position"]
    # the truth replayed against its own log: errors at the camera's noise and the fits' level
    assert model["0.2"]["median"] < 3e-4 and figures["frame"][0]["rms_rate_error"] < 0.1
    for png in ("step.png", "ball.png"):
        assert (tmp_path / "png" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_mujoco_engine_maps_states_both_ways_and_replays_the_frame(frame_logs):
    pytest.importorskip("mujoco")
    from butterfly_gym.mujoco_peer import MujocoRobot
    from butterfly_gym.validate import frame_errors

    robot = Robot(params=Params(**FRAME_TRUTH))
    mj = MujocoRobot(robot.params, robot.plate())
    q, qd = mj.rolling_state(0.3, 0.2, 1.5, -0.7)
    mj.set_state(q, qd)
    back_q, back_qd = mj.state()
    np.testing.assert_allclose(back_q, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back_qd, qd, rtol=0, atol=1e-12)
    # MuJoCo's frame on the same logs: its soft bearing friction within a few tenths of a rad/s
    segments = [s for p in frame_logs for s in load(p)]
    errors = frame_errors(segments, robot, MujocoRobot)
    assert max(e["rms_rate_error"] for e in errors) < 0.3


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_logged_gait_gives_the_ball_angle_rate_and_torque_the_log_shows(tmp_path, direction):
    from butterfly_gym.validate import logged_gait

    truth = Robot(camera=Camera(latency=0.012, encoder_offset=0.02, noise=1.3e-5))
    recorded = []

    def loop(t, q, qd):
        # the frame led round slowly: the ball rolls along with it, the torque varies
        u = -0.2 * (q[0] - direction * 0.5 * t) - 0.02 * (qd[0] - direction * 0.5)
        recorded.append((t, q[2], qd[2], u))
        return u

    start = Simulator(truth.params, truth.plate()).rolling_state(0.0, 0.0, 0.0, 0.0)
    write_log(tmp_path / "gait.csv", truth, loop, 3.0, start, Sensors(), seed=2)
    gait = logged_gait(load(tmp_path / "gait.csv"), truth)
    t, varphi, rate, torque = (np.array(c) for c in zip(*recorded))
    assert len(gait["time"]) > 300 and abs(varphi[-1]) > 1.0, "the ball did not roll round"
    # mirrored when rolling backward; the log's clock starts at its first row (the latency in)
    shown = gait["time"] + t[np.searchsorted(t, truth.camera.latency)]
    sign = np.sign(varphi[-1])
    angle = sign * np.interp(shown, t, varphi)
    np.testing.assert_allclose(np.angle(np.exp(1j * (gait["varphi"] - angle))), 0.0, atol=2e-3)
    error = gait["varphi_rate"] - sign * np.interp(shown, t, rate)
    assert np.sqrt(np.mean(error[5:-5] ** 2)) < 0.05, "rate off by more than 0.05 rad/s RMS"
    # the torque of the row in force at the time shown, as the log's 9 significant digits hold it
    held = torque[np.searchsorted(t, shown + 1e-12, side="right") - 1]
    np.testing.assert_allclose(sign * gait["torque"], held, rtol=1e-8, atol=1e-12)


def test_the_ball_stage_weighs_each_log_by_its_own_fit():
    from butterfly_gym.identify import _log_weights

    good, bad = object(), object()
    rng = np.random.default_rng(0)
    # two logs of equal fit weigh alike; a log missed ten times as far weighs a tenth of the other
    logs = [good, good, bad, bad]
    blocks = [rng.normal(0, 1e-4, 50) for _ in range(4)]
    equal = _log_weights(logs, blocks)
    np.testing.assert_allclose(equal / equal[0], 1.0, rtol=0.2)
    blocks[2:] = [10 * b for b in blocks[2:]]
    w = _log_weights(logs, blocks)
    assert w[0] == w[1] and w[2] == w[3]
    np.testing.assert_allclose(w[2] / w[0], 0.1, rtol=0.2)
    pooled = np.sqrt(np.mean(np.concatenate(blocks) ** 2))
    weighted = [np.sqrt(np.mean(np.concatenate([w[i] * blocks[i] for i in pair]) ** 2)) for pair in ((0, 1), (2, 3))]
    # after weighting every log's RMS is the pooled one
    np.testing.assert_allclose(weighted, pooled, rtol=1e-12)


def dented_waist_log(tmp_path):
    """A log of the ball swinging freely in a waist whose shape the measured outline's series
    does not carry (a dent of a few tenths of a millimetre), the frame held (too heavy to move)."""
    from butterfly_gym.identify.geometry import WAIST_SIZE, waist_outline

    plain = Robot(params=Params(frame_inertia=1e3), camera=Camera(noise=1e-5))
    dent = np.zeros(WAIST_SIZE)
    dent[1:-1] = [-0.8e-3, -0.3e-3, 0.05e-3, 0.0, 0.0, 0.05e-3, -0.3e-3, -0.9e-3]
    cos, sin = waist_outline(plain, dent)
    truth = Robot(params=plain.params, plate_cos=cos, plate_sin=sin, camera=plain.camera)
    start = Simulator(truth.params, truth.plate()).rest_state(0.3, 0.0)
    write_log(tmp_path / "free.csv", truth, lambda t, q, qd: 0.0, 8.0, start, Sensors(), seed=4)
    return plain, truth, tmp_path / "free.csv"


def test_waist_stage_recovers_a_local_dent_and_with_it_the_free_oscillations_period(tmp_path):
    from butterfly_gym.identify import identify_waist
    from butterfly_gym.validate import oscillation

    plain, truth, path = dented_waist_log(tmp_path)
    segments = load(path)
    assert segments[0].frame_held
    robot, est = identify_waist(segments, plain)
    assert est.rms < 2e-5, "the centre's path is not matched to the camera's noise"
    # the identified waist: the truth's radius within 0.02 mm over the angles the ball swept
    phi = np.linspace(-0.25, 0.25, 51)
    radius = lambda r: np.array([r.plate().radius(p) for p in phi])  # noqa: E731
    np.testing.assert_allclose(radius(robot), radius(truth), rtol=0, atol=2e-5)
    # the free oscillation's half period within 0.5% of the log's at every amplitude; without the
    # waist's correction it is not
    for r, bound in ((robot, 0.005), (plain, None)):
        rows = oscillation(segments, r)[0]["half_cycles"]
        errors = [abs(d["model_half_period"] / d["half_period"] - 1.0) for d in rows]
        assert len(rows) >= 6
        if bound is None:
            assert max(errors) > 0.02, errors
        else:
            assert max(errors) < bound, errors


def test_waist_stage_names_its_bad_input(tmp_path):
    from butterfly_gym.identify import identify_waist

    _, segments = rocking_ball_log(tmp_path)
    with pytest.raises(ValueError, match="frame held still"):
        identify_waist(segments, Robot())
    with pytest.raises(ValueError, match="size"):
        identify_waist(segments, Robot(), 2)


def test_robot_step_bench_times_each_robot_file(tmp_path, capsys):
    from bench.robots import main

    Robot(params=Params(frame_inertia=8.8e-4)).save(tmp_path / "a.json")
    main([str(tmp_path / "a.json"), "ntnu-2021", "--rounds", "1"])
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in lines] == [str(tmp_path / "a.json"), "ntnu-2021"]
    assert lines[0].endswith("(1.00 x the first)") and float(lines[1].split()[1]) > 0.0


def test_identify_command_with_the_waist_writes_a_robot_that_carries_it(tmp_path, capsys):
    from butterfly_gym.identify.__main__ import main

    plain, _, path = dented_waist_log(tmp_path)
    plain.save(tmp_path / "start.json")
    with pytest.raises(SystemExit):
        main([str(path), "--out", str(tmp_path / "bad.json"), "--waist", "2"])
    assert "--waist 2 is invalid" in capsys.readouterr().err
    main([str(path), "--robot", str(tmp_path / "start.json"), "--out", str(tmp_path / "robot.json"), "--waist",
          "--ball-fields", "ball_inertia"])
    assert "waist: " in capsys.readouterr().out
    # the written robot traces the centre's path the camera saw to its noise (1e-5 m); the start
    # robot misses it by the dent
    from butterfly_gym.identify.geometry import centre_distance_residuals

    def rms(r):
        return np.sqrt(np.mean(np.concatenate(centre_distance_residuals(load(path), r.camera, r.plate(),
                                                                        r.params.effective_radius)) ** 2))

    assert rms(Robot.load(tmp_path / "robot.json")) < 2e-5 and rms(plain) > 1e-4
