"""A robot file: the simulator's parameters, plate and sensors of one real robot, as
:mod:`butterfly_gym.identify` writes it and the envs, :mod:`butterfly_gym.validate` and users read it.

JSON with the keys ``params`` (every :class:`butterfly_gym.Params` field), ``plate`` (``{"cos": [...],
"sin": [...]}`` [m], :func:`butterfly_gym.plates.Fourier`), ``camera`` (the :class:`Camera` fields) and
``uncertainty`` (standard errors of the identified quantities, by name, in their units).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from butterfly_gym._native import Params, Plate
from butterfly_gym.plates import MEASURED_COS, Fourier
from butterfly_gym.robot_logs import LogSegment

__all__ = ["Camera", "Robot", "PRESETS", "as_robot"]

#: Named robots shipped with the package: ``ntnu-2021`` is the robot whose logs the package was
#: calibrated on (docs/robot.md), as ``python -m butterfly_gym.identify`` found it.
PRESETS = ("ntnu-2021",)
_PRESET_DIR = Path(__file__).parent / "presets"


@dataclass(frozen=True)
class Camera:
    """How the robot's sensors relate to the simulator's state.

    - ``latency`` [s]: a camera frame shows the ball as it was this long before its row's time;
    - ``encoder_offset`` [rad]: the encoder's angle at which the plate's waist points along the
      camera's y axis (the simulator's ``varphi = atan2(x, y) + theta_encoder - encoder_offset``);
    - ``tilt`` [rad]: the camera's y axis turned counter-clockwise from straight up (gravity's
      opposite), so that the simulator's ``theta = theta_encoder - encoder_offset + tilt``;
    - ``noise`` [m]: the standard deviation of the camera's position per axis;
    - ``rate`` [Hz]: camera frames per second;
    - ``encoder_resolution`` [rad]: the frame encoder's step.

    Zero for ``latency``, ``noise``, ``rate`` or ``encoder_resolution`` means not known: the envs then take
    their defaults (``butterfly_gym.TASK_DEFAULTS``).
    """

    latency: float = 0.0
    encoder_offset: float = 0.0
    tilt: float = 0.0
    noise: float = 0.0
    rate: float = 0.0
    encoder_resolution: float = 0.0

    def sensors(self) -> dict[str, float]:
        """The env's sensor arguments (``camera_latency``, ``camera_rate``, ``camera_noise``,
        ``encoder_resolution``) this camera knows."""
        known = {"camera_latency": self.latency, "camera_rate": self.rate, "camera_noise": self.noise,
                 "encoder_resolution": self.encoder_resolution}
        return {name: value for name, value in known.items() if value > 0.0}

    def frame_angle(self, encoder: np.ndarray) -> np.ndarray:
        """The simulator's ``theta`` [rad] of encoder angles [rad]."""
        return np.asarray(encoder) - self.encoder_offset + self.tilt

    def ball_angle(self, segment: LogSegment) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The camera's frames of ``segment`` in the simulator's terms: the times they show [s]
        (their rows' less the latency), the ball's ``varphi`` there (unwrapped; the encoder's
        angle read there from :attr:`LogSegment.theta_smoothed`) [rad] and its distance ``R_c``
        from the axis [m]."""
        t, xy = segment.camera()
        shown = t - self.latency
        encoder = np.interp(shown, segment.time, segment.theta_smoothed)
        varphi = np.unwrap(np.arctan2(xy[:, 0], xy[:, 1]) + encoder - self.encoder_offset)
        return shown, varphi, np.hypot(xy[:, 0], xy[:, 1])

    def to_camera(self, rc: np.ndarray, varphi: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Camera coordinates (n, 2) [m] of the ball at ``R_c``, ``varphi``, ``theta`` (simulator)."""
        inertial = np.asarray(varphi) - np.asarray(theta) + self.tilt
        return np.column_stack([rc * np.sin(inertial), rc * np.cos(inertial)])


@dataclass(frozen=True)
class Robot:
    """A robot's parameters, plate outline (cosine and sine coefficients [m]) and sensors."""

    params: Params = field(default_factory=Params)
    plate_cos: tuple[float, ...] = MEASURED_COS
    plate_sin: tuple[float, ...] = ()
    camera: Camera = field(default_factory=Camera)
    uncertainty: dict[str, float] = field(default_factory=dict)
    logs: tuple[str, ...] = ()

    def plate(self) -> Plate:
        """The robot's outline."""
        return Fourier(self.plate_cos, self.plate_sin)

    def to_dict(self) -> dict[str, Any]:
        """The robot file's content."""
        return {"params": self.params.to_dict(), "plate": {"cos": list(self.plate_cos), "sin": list(self.plate_sin)},
                "camera": asdict(self.camera), "uncertainty": dict(self.uncertainty), "logs": list(self.logs)}

    def save(self, path: str | Path) -> None:
        """Writes the robot file."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Robot:
        """A robot from a robot file's content; ``ValueError``/``TypeError`` naming what is wrong."""
        if not isinstance(data, dict):
            raise TypeError(f"a robot file holds a JSON object, got {type(data).__name__}")
        unknown = set(data) - {"params", "plate", "camera", "uncertainty", "logs"}
        if unknown:
            raise ValueError(f"robot file has unknown keys {sorted(unknown)}")
        plate = data.get("plate", {"cos": list(MEASURED_COS), "sin": []})
        camera = data.get("camera", {})
        bad = set(camera) - set(Camera.__dataclass_fields__)
        if bad:
            raise ValueError(f"robot file's camera has unknown keys {sorted(bad)}; keys are {sorted(Camera.__dataclass_fields__)}")
        for name, value in camera.items():
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"robot file's camera {name} = {value!r} must be a finite number")
        return cls(params=Params(**data.get("params", {})), plate_cos=tuple(plate.get("cos", ())), plate_sin=tuple(plate.get("sin", ())),
                   camera=Camera(**camera), uncertainty=dict(data.get("uncertainty", {})), logs=tuple(data.get("logs", ())))

    @classmethod
    def load(cls, path: str | Path) -> Robot:
        """The robot in the robot file at ``path``."""
        return cls.from_dict(json.loads(Path(path).read_text()))

    @classmethod
    def preset(cls, name: str) -> Robot:
        """The named robot of :data:`PRESETS`."""
        if name not in PRESETS:
            raise ValueError(f"robot preset {name!r} is unknown; presets are {list(PRESETS)}")
        return cls.load(_PRESET_DIR / f"{name}.json")


def as_robot(robot: Robot | str | Path) -> Robot:
    """A :class:`Robot`, a preset's name (:data:`PRESETS`) or a robot file's path as a robot."""
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, str) and robot in PRESETS:
        return Robot.preset(robot)
    if isinstance(robot, (str, Path)):
        path = Path(robot)
        if not path.is_file():
            raise ValueError(f"robot = {str(robot)!r} is neither a preset {list(PRESETS)} nor a robot file")
        return Robot.load(path)
    raise TypeError(f"robot must be a butterfly_gym.robot.Robot, a preset name or a path, got {type(robot).__name__}")
