"""The cost of a robot's model: ``python -m bench.robots ROBOT.json...`` times the simulator's 10 ms
control step for each robot file (a preset's name will do) with the ball swinging in the waist
from rest at 0.25 rad, the frame at rest, no torque; the robots taken in turn over interleaved
rounds, the median per robot. The steps are called from Python (about 1 us of each), so the
ratios are those a Python user sees."""

from __future__ import annotations

import argparse
import statistics
import time

from butterfly_gym import Simulator
from butterfly_gym.robot import PRESETS, Robot, as_robot

#: Control step [s], steps per round and the start's distance from the waist's centre [rad].
STEP, STEPS, SWING = 0.01, 3000, 0.25


def step_times(robots: dict[str, Robot], rounds: int = 7) -> dict[str, float]:
    """Median microseconds per control step of each robot over ``rounds`` interleaved rounds."""
    sims = {name: Simulator(r.params, r.plate()) for name, r in robots.items()}
    times: dict[str, list[float]] = {name: [] for name in robots}
    for _ in range(rounds):
        for name, sim in sims.items():
            sim.set_state(*sim.rest_state(SWING, 0.0))
            start = time.perf_counter()
            for _ in range(STEPS):
                sim.step(0.0, STEP)
            times[name].append(1e6 * (time.perf_counter() - start) / STEPS)
    return {name: statistics.median(t) for name, t in times.items()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.robots", description=__doc__)
    parser.add_argument("robots", nargs="+", help=f"robot files (JSON) or preset names ({', '.join(PRESETS)})")
    parser.add_argument("--rounds", type=int, default=7, help="interleaved rounds (default 7)")
    args = parser.parse_args(argv)
    times = step_times({name: as_robot(name) for name in args.robots}, args.rounds)
    first = next(iter(times.values()))
    for name, us in times.items():
        print(f"{name}: {us:.2f} us per control step ({us / first:.2f} x the first)")


if __name__ == "__main__":
    main()
