"""``python -m butterfly_gym.identify LOG... --out robot.json``: identifies a robot from its logs
(see :mod:`butterfly_gym.identify`), prints each log's report and each estimate with its standard
error, and writes the robot file."""

from __future__ import annotations

import argparse
import sys

from butterfly_gym.identify import BALL_DEFAULT, BALL_FIELDS, identify
from butterfly_gym.identify.geometry import MAX_WAIST_SIZE, WAIST_SIZE
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import load


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m butterfly_gym.identify", description=__doc__)
    parser.add_argument("logs", nargs="+", help="CSV logs (docs/robot.md: format)")
    parser.add_argument("--out", required=True, help="robot file to write (JSON)")
    parser.add_argument("--robot", help="robot file to start from (default: the default parameters, measured outline)")
    parser.add_argument("--ball-fields", default=",".join(BALL_DEFAULT),
                        help=f"what the ball stage fits, comma-separated, of {', '.join(BALL_FIELDS)} (default: %(default)s)")
    parser.add_argument("--waist", type=int, nargs="?", const=WAIST_SIZE, default=0, metavar="SIZE",
                        help=f"also correct the waist's shape locally with SIZE B-spline coefficients (4-{MAX_WAIST_SIZE}; "
                        f"{WAIST_SIZE} if no SIZE is given; docs/robot.md); it doubles the cost of a step in the waist")
    args = parser.parse_args(argv)
    if args.waist and not 4 <= args.waist <= MAX_WAIST_SIZE:
        parser.error(f"--waist {args.waist} is invalid: must be in [4, {MAX_WAIST_SIZE}]")
    segments = [s for path in args.logs for s in load(path)]
    for s in segments:
        print(f"{s.name} ({s.duration:.1f} s, {'ball' if s.has_ball else 'no ball'})")
        for line in s.report.lines():
            print(f"  {line}")
    fields = [f for f in args.ball_fields.split(",") if f]
    robot, estimates = identify(segments, Robot.load(args.robot) if args.robot else None, ball_fields=fields,
                                waist=args.waist)
    for stage, est in estimates.items():
        print(f"{stage}: {est.windows} windows, RMS residual {est.rms:.3g}")
        for name, value in est.values.items():
            se = est.standard_errors[name]
            flag = "  (not resolved by these logs)" if se > abs(value) else ""
            print(f"  {name} = {value:.6g} +- {se:.2g}{flag}")
    robot.save(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
