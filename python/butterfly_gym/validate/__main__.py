"""``python -m butterfly_gym.validate LOG... [--robot robot.json] [--json FILE]``: judges a robot's
parameters against its logs (see :mod:`butterfly_gym.validate`) and prints every figure; without
``--robot``, the default robot on its default plate."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from butterfly_gym.plates import BUTTERFLY_A, BUTTERFLY_B
from butterfly_gym.robot import Robot, as_robot
from butterfly_gym.robot_logs import load
from butterfly_gym.validate import HORIZONS, validate


def _stats(values: list[float]) -> dict[str, float]:
    v = np.asarray(values)
    return {"median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "windows": int(len(v))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m butterfly_gym.validate", description=__doc__)
    parser.add_argument("logs", nargs="+", help="CSV logs (docs/robot.md: format)")
    parser.add_argument("--robot", help="robot file or preset name (default: Params() on plates.Butterfly())")
    parser.add_argument("--json", help="write every figure to this JSON file")
    parser.add_argument("--engine", choices=("butterfly-gym", "mujoco"), default="butterfly-gym",
                        help="what simulates the robot: this package, or MuJoCo's model of it (the tuned build of "
                             "butterfly_gym.mujoco_peer; needs the bench extra)")
    parser.add_argument("--plots", help="draw simulator-over-log pictures (PNG) into this folder (needs matplotlib)")
    args = parser.parse_args(argv)
    robot = as_robot(args.robot) if args.robot else Robot(plate_cos=(BUTTERFLY_A, 0.0, -BUTTERFLY_B))
    segments = [s for path in args.logs for s in load(path)]
    if args.engine == "mujoco":
        from butterfly_gym.mujoco_peer import MujocoRobot

        result = validate(segments, robot, MujocoRobot)
    else:
        result = validate(segments, robot)
    figures: dict = {"frame": result.frame, "prediction": {}, "oscillation": result.oscillation}
    if result.frame:
        print("frame, replayed from the log: RMS error of the rate [rad/s]")
        for e in result.frame:
            print(f"  {e['log']:32s} torque {e['torque']:+.4f} N m: {e['rms_rate_error']:.3f}")
    units = {"position": ("mm", 1e3), "varphi": ("rad", 1.0), "theta": ("rad", 1.0)}
    for log, by_who in result.prediction.items():
        figures["prediction"][log] = {who: {k: {str(h): _stats(v) for h, v in by_h.items() if v} for k, by_h in q.items()}
                                      for who, q in by_who.items()}
    for log, table in figures["prediction"].items():
        if not table["model"]["position"]:
            continue
        print(f"prediction, {log}, from logged states under logged torques: median (90th percentile) of the model | "
              "median of constant velocity")
        for key, (unit, factor) in units.items():
            cells = []
            for h in HORIZONS:
                m, c = (table[w][key][str(h)] for w in ("model", "constant_velocity"))
                cells.append(f"{h:.2f} s: {factor * m['median']:.3g} ({factor * m['p90']:.3g}) | {factor * c['median']:.3g}")
            print(f"  {key} [{unit}]: " + "; ".join(cells))
    for osc in result.oscillation:
        print(f"free oscillation, {osc['log']} (centre {osc['centre']:.4f} rad): per half cycle from a turning point, its "
              "distance from the centre [rad]; half period [s] log / model; distance lost [rad] log / model")
        for c in osc["half_cycles"]:
            print(f"  {c['amplitude']:.3f}: {c['half_period']:.3f} / {c['model_half_period']:.3f} "
                  f"({100 * (c['model_half_period'] / c['half_period'] - 1):+.1f}%); {c['drop']:.4f} / {c['model_drop']:.4f}")
    if args.plots:
        from butterfly_gym.validate.plots import draw

        for path in draw(segments, robot, args.plots):
            print(f"drew {path}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
