"""The robot's mirror symmetry, for policies that learn one direction of a commanded pace.

The outlines are symmetric about the vertical axis (even cosine harmonics only), so the state
``(theta, R_c, varphi, psi)`` and its mirror image ``(-theta, R_c, -varphi, -psi)``, rates
likewise, move as mirror images under opposite torques (tested to round-off; a frame torque bias,
which the calibrated robot has, breaks the symmetry by its size). A policy that sees every
backward command's observation mirrored, and whose action is mirrored back, meets only forward
commands: :func:`signs` is the factor each observation entry is mirrored by,
:class:`butterfly_gym.sb3.VecMirror` applies it in training and
:class:`butterfly_gym.policies.Policy` (``mirror``) when it runs.
"""

from __future__ import annotations

import numpy as np

#: Per observation mode, the factor each entry changes by under the mirror (the env's docstring
#: has the tables): the sines of the angles, the camera's x, the rates of the angles and the
#: actions change sign; the cosines, R_c, its rate, the camera's y and the frame's age do not.
OBSERVATION_SIGNS = {
    "encoded": (-1, 1, -1, 1, -1, 1, 1, -1, 1, -1, 1, -1, -1),
    "sensors": (-1, 1, -1, 1, 1, -1, -1, -1),
    "raw": (-1, 1, -1, -1, -1, 1, -1, -1),
}


def signs(observation_mode: str, action_history: int = 0, frame_stack: int = 1) -> np.ndarray:
    """The mirror's factors of a commanded env's observation in ``observation_mode``, with
    ``action_history`` actions appended (they change sign, as the command does) and
    ``frame_stack`` such observations stacked."""
    if observation_mode not in OBSERVATION_SIGNS:
        raise ValueError(f"observation_mode = {observation_mode!r} is invalid: must be one of {list(OBSERVATION_SIGNS)}")
    frame = [*OBSERVATION_SIGNS[observation_mode], -1, *([-1] * action_history)]
    return np.tile(np.asarray(frame, dtype=np.float32), frame_stack)


def command_column(observation_mode: str, action_history: int = 0, frame_stack: int = 1) -> int:
    """The column of the newest stacked frame's command in such an observation."""
    frame = len(OBSERVATION_SIGNS[observation_mode]) + 1 + action_history
    return (frame_stack - 1) * frame + len(OBSERVATION_SIGNS[observation_mode])


def mirrored(obs: np.ndarray, factors: np.ndarray, column: int) -> tuple[np.ndarray, np.ndarray]:
    """A batch of observations with every backward-commanded one mirrored, and the mask of
    those (whose actions the caller mirrors back)."""
    flip = obs[:, column] < 0
    return np.where(flip[:, None], obs * factors, obs).astype(obs.dtype, copy=False), flip
