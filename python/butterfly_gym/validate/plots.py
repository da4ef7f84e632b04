"""Simulation-over-log pictures of a validation (PNG, matplotlib): the frame's rate in each run
without the ball, the ball's angle in the first seconds of each log with the ball (replays of
:data:`PLOT_HORIZON` s from every :data:`PLOT_SPACING` s), and a free oscillation replayed whole."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from butterfly_gym._native import Simulator
from butterfly_gym.replay import BALL_FIT_HALF_WIDTH, FRAME_FIT_HALF_WIDTH, frame_simulator, replay
from butterfly_gym.robot import Robot
from butterfly_gym.robot_logs import LogSegment
from butterfly_gym.validate import log_rate

__all__ = ["draw"]

#: Length [s] of each replay drawn over a log with the ball, and the spacing of their starts [s].
PLOT_HORIZON = 0.5
PLOT_SPACING = 0.5
#: Seconds of each log with the ball that are drawn.
PLOT_SPAN = 6.0


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover - depends on the install
        raise ImportError("drawing needs matplotlib: pip install 'butterfly-gym[train]'") from err
    return plt


def draw(segments: Sequence[LogSegment], robot: Robot, folder: str | Path) -> list[Path]:
    """Writes one PNG per segment into ``folder``; returns their paths."""
    plt = _pyplot()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for s in segments:
        fig, ax = plt.subplots(figsize=(9, 4))
        if s.has_ball:
            _ball(ax, s, robot)
        else:
            _frame(ax, s, robot)
        ax.set_title(s.name)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        path = folder / f"{s.name.replace('#', '_')}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def _frame(ax, s: LogSegment, robot: Robot) -> None:
    theta = robot.camera.frame_angle(s.theta)
    stop = len(s.time) if s.duration <= 2.0 else int(np.searchsorted(s.time, 2.0))
    run = replay(frame_simulator(robot.params), s, robot, 0, stop)
    ax.plot(s.time[:stop], log_rate(s.time[:stop], theta[:stop], FRAME_FIT_HALF_WIDTH), "k", lw=1, label="log (encoder, fitted)")
    ax.plot(run.time, run.qd[:, 0], "C1", lw=1, label="simulator from the log's start")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("theta' [rad/s]")


def _ball(ax, s: LogSegment, robot: Robot) -> None:
    shown, varphi, _ = robot.camera.ball_angle(s)
    first = s.camera_start + BALL_FIT_HALF_WIDTH
    keep = (shown >= first) & (shown <= first + PLOT_SPAN)
    ax.plot(shown[keep], varphi[keep], "k.", ms=2, label="log (camera)")
    sim = Simulator(robot.params, robot.plate())
    for k, t0 in enumerate(np.arange(first, first + PLOT_SPAN - PLOT_HORIZON, PLOT_SPACING)):
        lo = int(np.searchsorted(s.time, t0))
        run = replay(sim, s, robot, lo, int(np.searchsorted(s.time, t0 + PLOT_HORIZON)))
        ax.plot(run.time, run.q[:, 2], "C1", lw=1, label=f"simulator, {PLOT_HORIZON} s from the log's state" if k == 0 else None)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("varphi [rad]")
