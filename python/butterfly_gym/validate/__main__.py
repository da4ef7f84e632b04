"""``python -m butterfly_gym.validate LOG... [--robot robot.json] [--json FILE]``: judges a robot's
parameters against its logs (see :mod:`butterfly_gym.validate`) and prints every figure; without
``--robot``, the default robot on its default plate."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from butterfly_gym.plates import BUTTERFLY_A, BUTTERFLY_B
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import load
from butterfly_gym.validate import HORIZONS, validate


def _stats(values: list[float]) -> dict[str, float]:
    v = np.asarray(values)
    return {"median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "windows": int(len(v))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m butterfly_gym.validate", description=__doc__)
    parser.add_argument("logs", nargs="+", help="CSV logs (docs/robot.md: format)")
    parser.add_argument("--robot", help="robot file (default: Params() on plates.Butterfly())")
    parser.add_argument("--json", help="write every figure to this JSON file")
    args = parser.parse_args(argv)
    robot = Robot.load(args.robot) if args.robot else Robot(plate_cos=(BUTTERFLY_A, 0.0, -BUTTERFLY_B))
    segments = [s for path in args.logs for s in load(path)]
    result = validate(segments, robot)
    figures: dict = {"frame": result.frame, "prediction": {}, "oscillation": result.oscillation}
    if result.frame:
        print("frame, replayed from the log: RMS error of the rate [rad/s]")
        for e in result.frame:
            print(f"  {e['log']:32s} torque {e['torque']:+.4f} N m: {e['rms_rate_error']:.3f}")
    units = {"position": ("mm", 1e3), "varphi": ("rad", 1.0), "theta": ("rad", 1.0)}
    for who, quantities in result.prediction.items():
        figures["prediction"][who] = {k: {str(h): _stats(v) for h, v in by_h.items() if v} for k, by_h in quantities.items()}
    if figures["prediction"].get("model", {}).get("position"):
        print("prediction from logged states under logged torques: median (90th percentile); model | constant velocity")
        for key, (unit, factor) in units.items():
            cells = []
            for h in HORIZONS:
                m, c = (figures["prediction"][w][key][str(h)] for w in ("model", "constant_velocity"))
                cells.append(f"{h:.2f} s: {factor * m['median']:.3g} ({factor * m['p90']:.3g}) | {factor * c['median']:.3g}")
            print(f"  {key} [{unit}]: " + "; ".join(cells))
    for osc in result.oscillation:
        print(f"free oscillation, {osc['log']}: amplitude [rad], half period [s] log/model, drop per half cycle [rad] log/model")
        for row in zip(osc["amplitude"], osc["half_period"], osc["model_half_period"], osc["drop"], osc["model_drop"]):
            print("  {:.3f}: {:.3f} / {:.3f}, {:.4f} / {:.4f}".format(*row))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
