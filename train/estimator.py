"""The state estimator on the sensor observation, measured against the true state.

    python train/estimator.py [--robot ntnu-2021] [--distribution] [--episodes 20] [--seed 1000000]
    python train/estimator.py --validate [--robot ntnu-2021]    # chooses the process noise
    python train/estimator.py --distribution --known-sensors | --distribution-sensors  # what it is told
    python train/estimator.py --distribution --known-robot     # the episode's own robot modelled

Runs ``TransverseLQR`` (designed for the env's nominal robot) on ``observation_mode="sensors"``
through :class:`butterfly_gym.estimation.RollingEstimator` (closed loop: the controller sees only
the estimate; ``--open-loop``: the controller reads the true state and the estimator runs beside
it, which measures the estimator apart from what its errors do to the controller) and reports
the estimate's error against the simulator's true state while the ball rolls (contact mode
stick, after the first 0.5 s): RMS and 90th percentile of theta, varphi, theta' and varphi',
with the controller's success and mean |u|. ``--distribution`` draws the robot per episode
(``domain_randomization="robot"``, the estimator keeps the nominal robot; ``--known-robot``
models each episode's own draw, its parameters and outline, as a lab models its identified robot). ``--validate`` runs
the validation seeds (2_000_000 + i) for each process noise of a grid and prints one row each;
the package default was chosen there.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

import gymnasium as gym
import numpy as np

from butterfly_gym import CONTACT_MODES, MAX_EPISODE_STEPS
from butterfly_gym.controllers import OnObservation, TransverseLQR, transverse_design
from butterfly_gym.estimation import PROCESS_NOISE
from evaluation import KNOWN_LATENCY_ERROR, SUCCESS_LAPS, TEST_SEED, VALIDATION_SEED, estimator_settings

NAMES = ("theta", "varphi", "theta_rate", "varphi_rate")
#: Process noises (the frame's jerk [rad/s^3], the ball's acceleration [rad/s^2]) the validation tries.
GRID = [(10.0, 1.0), (10.0, 0.5), (30.0, 1.0), (30.0, 0.5), (30.0, 0.25), (30.0, 0.1), (50.0, 0.5), (100.0, 1.0),
        (100.0, 4.0), (300.0, 1.0), (300.0, 4.0), (1000.0, 2.0)]


def run(env_kwargs: dict[str, Any], episodes: int, seed: int, max_episode_steps: int = MAX_EPISODE_STEPS, open_loop: bool = False,
        latency_error: float | None = None, distribution: bool = False, known_robot: bool = False,
        **estimator: Any) -> dict[str, Any]:
    """Episodes seeded ``seed + i``, the controller on the estimate (closed loop) or, with
    ``open_loop``, on the true state with the estimator beside it; the estimate's errors while
    rolling and the gait. The estimator is told what ``evaluation.estimator_settings`` gives for
    ``latency_error`` [s] and ``distribution`` (without either, the nominal sensors); it models the
    env's nominal robot, or with ``known_robot`` each episode's own."""
    env = gym.make("ButterflyRoll-v0", observation_mode="sensors", max_episode_steps=max_episode_steps, **env_kwargs)
    config = env.unwrapped.config
    design = transverse_design(params=config.params, plate=config.plate) if config.robot is not None else None
    errors, success, torque = [], [], []
    for i in range(episodes):
        obs, info = env.reset(seed=seed + i)
        told = estimator_settings(config, env.unwrapped.sensors, latency_error, distribution)
        controller = OnObservation.for_env(env, TransverseLQR(hold=config.control_period, design=design), episode=known_robot,
                                           **{**told, **estimator})
        controller.reset(obs)
        u, terminated, truncated, k = [], False, False, 0
        while not (terminated or truncated):
            if open_loop:
                # the estimator updated, the controller called on the true state alone (its
                # launch latch is set by the state it acts on)
                controller.state(obs)
                action = controller.controller(info["q"], info["qd"])
            else:
                action = controller(obs)
            # the estimate the action came from, against the state of the observation
            if CONTACT_MODES[info["mode"]] == "stick" and k * config.control_period > 0.5:
                x = controller.estimator.x[:4]
                errors.append(x - np.array([info["q"][0], info["q"][2], info["qd"][0], info["qd"][2]]))
            obs, _, terminated, truncated, info = env.step([action])
            u.append(abs(info["torque"]))
            k += 1
        success.append(bool(info["laps"] >= SUCCESS_LAPS and not terminated))
        torque.append(float(np.mean(u)))
    e = np.abs(np.array(errors)) if errors else np.full((1, 4), np.nan)
    return {"episodes": episodes, "success": float(np.mean(success)), "mean_abs_u": float(np.mean(torque)),
            "rms": dict(zip(NAMES, np.sqrt((e**2).mean(axis=0)).tolist())),
            "p90": dict(zip(NAMES, np.percentile(e, 90, axis=0).tolist()))}


def row(label: str, r: dict[str, Any]) -> str:
    """One markdown table row."""
    rms, p90 = r["rms"], r["p90"]
    return (f"| {label} | {r['episodes']} | {100 * r['success']:.0f}% | {r['mean_abs_u']:.4f} | "
            + " | ".join(f"{rms[n]:.2g} / {p90[n]:.2g}" for n in NAMES) + " |")


HEADER = ("| case | episodes | success | mean abs u [N m] | theta [rad] RMS / p90 | varphi [rad] | theta' [rad/s] "
          "| varphi' [rad/s] |\n|---|---|---|---|---|---|---|---|")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default=None, help="a preset or robot file (default: the default robot)")
    parser.add_argument("--distribution", action="store_true", help="draw the robot per episode")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=TEST_SEED)
    parser.add_argument("--validate", action="store_true", help="the process-noise grid on the validation seeds")
    parser.add_argument("--open-loop", action="store_true", help="the controller on the true state, the estimator beside")
    parser.add_argument("--known-sensors", type=float, nargs="?", const=KNOWN_LATENCY_ERROR, default=None, metavar="ERROR",
                        help="tell the estimator each episode's sensors, the camera's latency ERROR s late (default "
                             f"{KNOWN_LATENCY_ERROR}: the identification's bound on synthetic logs)")
    parser.add_argument("--distribution-sensors", action="store_true",
                        help="the estimator set for the robot distribution's sensors, none told (the latency learned)")
    parser.add_argument("--known-robot", action="store_true",
                        help="the estimator models each episode's own robot (a distribution's draw), not the nominal one")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    args = parser.parse_args(argv)
    if args.distribution_sensors and args.known_sensors is not None:
        parser.error("--distribution-sensors and --known-sensors: give one of them")
    kwargs: dict[str, Any] = {"robot": args.robot} if args.robot else {}
    if args.distribution:
        kwargs["domain_randomization"] = "robot"
    print(HEADER)
    if args.validate:
        for noise in GRID:
            for dist in ({}, {"domain_randomization": "robot"}):
                r = run({**kwargs, **dist}, args.episodes, VALIDATION_SEED, open_loop=args.open_loop, process_noise=noise)
                print(row(f"process noise {noise}{', distribution' if dist else ''}", r), flush=True)
        return
    r = run(kwargs, args.episodes, args.seed, open_loop=args.open_loop, latency_error=args.known_sensors,
            distribution=args.distribution_sensors, known_robot=args.known_robot)
    label = f"{args.robot or 'default robot'}{', distribution' if args.distribution else ''}{', open loop' if args.open_loop else ''}"
    if args.known_sensors is not None:
        label += f", sensors known (latency {1e3 * args.known_sensors:g} ms late)"
    if args.distribution_sensors:
        label += ", the distribution's sensors (latency learned)"
    if args.known_robot:
        label += ", the episode's robot known"
    print(row(f"{label}, process noise {PROCESS_NOISE}", r))
    if args.json:
        print(json.dumps(r, indent=2))


if __name__ == "__main__":
    main()
