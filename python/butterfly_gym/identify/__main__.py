"""``python -m butterfly_gym.identify LOG... --out robot.json``: identifies a robot from its logs
(see :mod:`butterfly_gym.identify`), prints each log's report and each estimate with its standard
error, and writes the robot file."""

from __future__ import annotations

import argparse
import sys

from butterfly_gym.identify import BALL_DEFAULT, BALL_FIELDS, identify
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import load


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m butterfly_gym.identify", description=__doc__)
    parser.add_argument("logs", nargs="+", help="CSV logs (docs/robot.md: format)")
    parser.add_argument("--out", required=True, help="robot file to write (JSON)")
    parser.add_argument("--robot", help="robot file to start from (default: the default parameters, measured outline)")
    parser.add_argument("--ball-fields", default=",".join(BALL_DEFAULT),
                        help=f"what the ball stage fits, comma-separated, of {', '.join(BALL_FIELDS)} (default: %(default)s)")
    args = parser.parse_args(argv)
    segments = [s for path in args.logs for s in load(path)]
    for s in segments:
        print(f"{s.name} ({s.duration:.1f} s, {'ball' if s.has_ball else 'no ball'})")
        for line in s.report.lines():
            print(f"  {line}")
    fields = [f for f in args.ball_fields.split(",") if f]
    robot, estimates = identify(segments, Robot.load(args.robot) if args.robot else None, ball_fields=fields)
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
