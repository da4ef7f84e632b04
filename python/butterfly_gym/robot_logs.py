"""Logs of a real Butterfly robot: read, split, mapped onto the simulator's conventions, and
checked for what real logs carry (reported, never fixed).

The format is a CSV with one row per control-loop iteration and these columns (the controller's
own names and units; docs/robot.md says how they were established):

==============================  =====  ========  ===================================================
column                          unit   required  meaning
==============================  =====  ========  ===================================================
``t_s``                         s      yes       the controller's clock
``torque_Nm``                   N m    yes       the motor torque commanded in that iteration
``theta_rad``                   rad    yes       the frame angle from the motor encoder, unwrapped
``x_m``, ``y_m``                m      no        the ball centre from the camera, inertial frame
                                                 (0, 0 where no ball is tracked)
``phi_rad``                     rad    no        the controller's ball angle, ``atan2(x, y) + theta``
``dtheta_rad_s``, ``dphi_rad_s``  rad/s  no        the controller's own rate estimates (not used)
==============================  =====  ========  ===================================================

Conventions, as the logs show them: the encoder's ``theta`` is the simulator's ``theta``
(counter-clockwise positive, a positive torque turns it forward, 0 with the waist up); the camera's
``(x, y)`` is the simulator's inertial frame (y up), so that ``varphi = atan2(x, y) + theta``.
A calibration (``camera`` in a robot file, :mod:`butterfly_gym.identify`) adds the camera's
latency, its tilt against gravity and the encoder's zero.

:func:`load` returns one :class:`LogSegment` per run in the file (the clock restarting splits
them) with a :class:`LogReport` of each: time-stamp jitter, a start-up backlog, camera frames
held between updates, torques at a clip, the encoder's resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

__all__ = ["REQUIRED_COLUMNS", "BALL_COLUMNS", "ENCODER_SMOOTHING", "LogReport", "LogSegment", "load", "local_quadratic",
           "read_columns"]

#: Columns a log must have.
REQUIRED_COLUMNS = ("t_s", "torque_Nm", "theta_rad")
#: Columns of a log with the ball (the camera's ball centre [m]).
BALL_COLUMNS = ("x_m", "y_m")
#: A time step this many times the median is a gap (start-up backlog, dropped iterations).
GAP_FACTOR = 20.0
#: A camera frame interval under this fraction of the steady one belongs to a backlog.
BACKLOG_FACTOR = 0.5
#: Fraction of a segment's rows at one torque magnitude above which that magnitude is a clip.
CLIP_FRACTION = 0.005
#: Half width [s] of the rows the encoder's angle is smoothed over where it is read between rows
#: (:attr:`LogSegment.theta_smoothed`): wide enough to average out the encoder's steps, short
#: against the frame's motion.
ENCODER_SMOOTHING = 0.01


@dataclass(frozen=True)
class LogReport:
    """What one segment of a log carries that an ideal log would not. Times [s], rates [Hz]."""

    rows: int
    #: Median, 1st and 99th percentile and largest loop time step [s].
    time_step: tuple[float, float, float, float]
    #: Standard deviation of the loop time step [s].
    jitter: float
    #: Rows whose time stamp does not advance.
    repeated_stamps: int
    #: Rows at the start before a gap of more than ``GAP_FACTOR`` median steps (a backlog of the
    #: start-up, flushed with stale stamps), and the gap [s].
    backlog_rows: int
    backlog_gap: float
    #: Gaps inside the segment after the backlog (the longest is ``time_step``'s largest).
    gaps: int
    #: Camera: updates, their median rate [Hz], median and largest rows held between updates
    #: (after its backlog), and rows with no ball tracked.
    camera_updates: int
    camera_rate: float
    camera_hold_rows: tuple[float, int]
    untracked_rows: int
    #: The camera's start-up backlog: frames that arrive at the loop's rate, much faster than the
    #: camera's own (a queue of old frames drained), and the time [s] it ends.
    camera_backlog_frames: int
    camera_backlog_time: float
    #: Torque magnitude the controller clipped to [N m] (None: no clip seen) and rows at it.
    torque_clip: float | None
    clipped_rows: int
    #: Smallest nonzero change of the encoder angle [rad] (resolution or print precision).
    encoder_step: float

    def lines(self) -> list[str]:
        """The report as short lines for a terminal."""
        med, p1, p99, big = self.time_step
        out = [f"{self.rows} rows; loop step median {1e3 * med:.2f} ms (1-99%: {1e3 * p1:.2f}-{1e3 * p99:.2f} ms, "
               f"max {1e3 * big:.1f} ms), jitter {1e3 * self.jitter:.2f} ms, {self.repeated_stamps} repeated stamps"]
        if self.backlog_rows:
            out.append(f"start-up backlog: {self.backlog_rows} rows before a gap of {self.backlog_gap:.3f} s")
        if self.gaps:
            out.append(f"{self.gaps} gaps of more than {GAP_FACTOR:.0f} steps, longest {1e3 * big:.1f} ms")
        if self.camera_updates:
            med_hold, max_hold = self.camera_hold_rows
            out.append(f"camera: {self.camera_updates} updates at {self.camera_rate:.1f} Hz, each held for {med_hold:.0f} rows "
                       f"(max {max_hold}); {self.untracked_rows} rows without the ball")
            if self.camera_backlog_frames:
                out.append(f"camera backlog: {self.camera_backlog_frames} frames drained at the loop's rate until "
                           f"{self.camera_backlog_time:.3f} s (left out: their age is unknown)")
        if self.torque_clip is not None:
            out.append(f"torque clipped at +-{self.torque_clip:g} N m in {self.clipped_rows} rows")
        out.append(f"encoder: smallest step {self.encoder_step:.1e} rad" if self.encoder_step else "encoder: constant (frame held)")
        return out


@dataclass(frozen=True)
class LogSegment:
    """One run of a log: the loop's rows from ``start`` (the backlog left out) on.

    ``time`` [s] counts from the segment's first row; ``theta`` [rad] is the encoder's angle less a
    whole number of turns (``turns_removed`` [rad]) so that the segment starts within (-pi, pi];
    ``ball`` (n, 2) [m] is the camera's centre at each row (NaN where untracked), and
    ``camera_rows`` the rows where a new camera frame arrived, from ``camera_start`` [s] on (the
    end of the camera's backlog, which the report counts).
    """

    name: str
    time: np.ndarray
    torque: np.ndarray
    theta: np.ndarray
    ball: np.ndarray | None
    camera_rows: np.ndarray
    camera_start: float
    turns_removed: float
    report: LogReport = field(repr=False)

    @property
    def has_ball(self) -> bool:
        """Whether the camera tracked a ball in this segment."""
        return self.ball is not None

    @property
    def frame_held(self) -> bool:
        """Whether the encoder never moves in this segment (the frame held still)."""
        return bool(np.ptp(self.theta) == 0.0)

    @cached_property
    def theta_smoothed(self) -> np.ndarray:
        """The encoder's angle [rad] at each row from the least-squares quadratic in time through
        the rows within about :data:`ENCODER_SMOOTHING` of it: free of the encoder's steps, which
        read between rows would shift the angle by up to half a step."""
        step = float(np.median(np.diff(self.time))) if len(self.time) > 1 else 0.0
        half = max(2, round(ENCODER_SMOOTHING / step)) if step > 0.0 else 2
        return local_quadratic(self.time, self.theta, half)

    @property
    def duration(self) -> float:
        """Length of the segment [s]."""
        return float(self.time[-1] - self.time[0])

    def camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Times [s] (of the loop row where each frame arrived) and positions (n, 2) [m] of the
        camera's frames with the ball tracked."""
        if self.ball is None:
            return np.zeros(0), np.zeros((0, 2))
        rows = self.camera_rows[np.isfinite(self.ball[self.camera_rows, 0])]
        return self.time[rows], self.ball[rows]


def local_quadratic(t: np.ndarray, y: np.ndarray, half_rows: int) -> np.ndarray:
    """The value at each ``t[i]`` of the least-squares quadratic through the ``2 half_rows + 1``
    rows around row ``i`` (the window kept inside the data at its ends; ``y`` itself where there
    are fewer than 3 rows or the times do not separate them)."""
    n, width = len(t), min(2 * half_rows + 1, len(t))
    if width < 3:
        return np.asarray(y, dtype=float).copy()
    first = np.clip(np.arange(n) - half_rows, 0, n - width)
    rows = first[:, None] + np.arange(width)[None, :]
    dt = t[rows] - t[:, None]
    basis = np.stack([np.ones_like(dt), dt, dt * dt], axis=-1)
    normal = np.einsum("nki,nkj->nij", basis, basis)
    ok = np.abs(np.linalg.det(normal)) > 0.0
    out = np.asarray(y, dtype=float).copy()
    rhs = np.einsum("nki,nk->ni", basis[ok], y[rows[ok]])
    out[ok] = np.linalg.solve(normal[ok], rhs[..., None])[:, 0, 0]
    return out


def read_columns(path: str | Path) -> dict[str, np.ndarray]:
    """A log's columns by name; ``ValueError`` naming what is missing or malformed."""
    path = Path(path)
    with path.open() as f:
        header = f.readline().strip().split(",")
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise ValueError(f"log {path} lacks the required columns {missing}; it has {header}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"log {path} has {data.shape[1]} values per row for {len(header)} columns")
    if len(data) < 2:
        raise ValueError(f"log {path} has {len(data)} rows; at least 2 are needed")
    columns = {name: data[:, i] for i, name in enumerate(header)}
    for name in REQUIRED_COLUMNS:
        if not np.isfinite(columns[name]).all():
            raise ValueError(f"log {path}: column {name} has non-finite values")
    if any(c in header for c in BALL_COLUMNS) and not all(c in header for c in BALL_COLUMNS):
        raise ValueError(f"log {path} must have both {BALL_COLUMNS} or neither")
    return columns


def load(path: str | Path) -> list[LogSegment]:
    """The segments of the log at ``path``, each with its report (see the module docstring)."""
    path = Path(path)
    columns = read_columns(path)
    t = columns["t_s"]
    restarts = np.flatnonzero(np.diff(t) < -1e-9) + 1
    bounds = [0, *restarts.tolist(), len(t)]
    segments = []
    for k, (lo, hi) in enumerate(zip(bounds[:-1], bounds[1:])):
        name = path.stem if len(bounds) == 2 else f"{path.stem}#{k}"
        if hi - lo >= 2:
            segments.append(_segment(name, {c: v[lo:hi] for c, v in columns.items()}))
    return segments


def _segment(name: str, c: dict[str, np.ndarray]) -> LogSegment:
    t = c["t_s"]
    dt = np.diff(t)
    median = float(np.median(dt[dt > 0])) if (dt > 0).any() else 0.0
    gap = dt > GAP_FACTOR * median
    head = np.flatnonzero(gap[: max(1, len(dt) // 10)])
    start = int(head[-1]) + 1 if len(head) else 0
    backlog_gap = float(dt[start - 1]) if start else 0.0
    rows = slice(start, len(t))
    t, dt = t[rows], np.diff(t[rows])
    torque, theta = c["torque_Nm"][rows], c["theta_rad"][rows]
    ball, camera_rows, untracked = None, np.zeros(0, dtype=int), 0
    if "x_m" in c:
        xy = np.column_stack([c["x_m"][rows], c["y_m"][rows]])
        tracked = (xy != 0.0).any(axis=1)
        untracked = int((~tracked).sum())
        if tracked.any():
            ball = np.where(tracked[:, None], xy, np.nan)
            changed = np.r_[True, (np.diff(xy, axis=0) != 0).any(axis=1)]
            camera_rows = np.flatnonzero(changed & tracked)
    backlog = _camera_backlog(t[camera_rows])
    all_updates = len(camera_rows)
    camera_rows = camera_rows[backlog:]
    camera_start = float(t[camera_rows[0]] - t[0]) if len(camera_rows) else 0.0
    holds = np.diff(camera_rows)
    camera_dt = np.diff(t[camera_rows]) if len(camera_rows) > 1 else np.zeros(0)
    steps = np.abs(np.diff(theta))
    steps = steps[steps > 0]
    clip, clipped = _clip(torque)
    report = LogReport(
        rows=len(t),
        time_step=(median, *(float(x) for x in np.percentile(dt, [1, 99])), float(dt.max())) if len(dt) else (0.0,) * 4,
        jitter=float(np.std(dt)) if len(dt) else 0.0,
        repeated_stamps=int((dt <= 0).sum()),
        backlog_rows=start,
        backlog_gap=backlog_gap,
        gaps=int((dt > GAP_FACTOR * median).sum()),
        camera_updates=all_updates,
        camera_rate=float(1.0 / np.median(camera_dt[camera_dt > 0])) if (camera_dt > 0).any() else 0.0,
        camera_hold_rows=(float(np.median(holds)), int(holds.max())) if len(holds) else (0.0, 0),
        untracked_rows=untracked,
        camera_backlog_frames=backlog,
        camera_backlog_time=camera_start if backlog else 0.0,
        torque_clip=clip,
        clipped_rows=clipped,
        encoder_step=float(steps.min()) if len(steps) else 0.0,
    )
    turns = 2.0 * math.pi * round(theta[0] / (2.0 * math.pi))
    return LogSegment(name=name, time=t - t[0], torque=torque, theta=theta - turns, ball=ball, camera_rows=camera_rows,
                      camera_start=camera_start, turns_removed=turns, report=report)


def _camera_backlog(times: np.ndarray) -> int:
    """Frames at the start that arrive faster than half the camera's steady rate (the median
    interval of the second half), until 10 in a row keep to it."""
    dt = np.diff(times)
    if len(dt) < 20:
        return 0
    steady = np.median(dt[len(dt) // 2:])
    slow = dt > BACKLOG_FACTOR * steady
    for k in range(len(dt) - 10):
        if slow[k] and slow[k:k + 10].mean() >= 0.8:
            return k
    return 0


def _clip(torque: np.ndarray) -> tuple[float | None, int]:
    """The largest torque magnitude if the controller sat at it (a clip), and its row count."""
    big = float(np.abs(torque).max())
    at = int((np.abs(torque) == big).sum())
    if big > 0.0 and max(2, CLIP_FRACTION * len(torque)) < at < len(torque):
        return big, at
    return None, 0
