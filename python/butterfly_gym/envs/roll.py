"""``ButterflyRoll-v0``: roll the ball around the Butterfly robot's plates without dropping it."""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from butterfly_gym import checks
from butterfly_gym.envs.config import BatchBuffers, RollConfig, check_action, check_state_option
from butterfly_gym.render import HumanWindow, Renderer


class ButterflyRollEnv(gym.Env[np.ndarray, np.ndarray]):
    r"""
    ## Description

    The Butterfly robot: a motor turns two parallel figure-eight plates about a horizontal axis
    and a hollow ball rolls along their edge. The task is to make the ball roll around the plates
    in one direction for as long as possible without dropping it, as the robot's builders did with
    a virtual-holonomic-constraint controller (a half lap, pi in varphi, in 1.4-2.1 s with torques
    under 0.031 N m). The physics is the event-driven polar model of ``butterfly_gym.Simulator``
    (flight, rolling, slipping, impacts; every mode change located in time).

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the motor torque as a fraction of ``max_torque`` (default
    0.1 N m). Actions outside [-1, 1] are clipped; NaN, infinite or wrongly shaped actions raise
    ``ValueError``. The torque is held for one control period (default 0.01 s), during which the
    physics is sub-stepped.

    ## Observation Space

    ``observation_mode="encoded"`` (default): ``Box((13,), float32)``, continuous across revolutions:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0, 1 | sin theta, cos theta (plate angle, counter-clockwise) | -1 | 1 | - |
    | 2, 3 | sin varphi, cos varphi (ball-centre angle in the plate frame) | -1 | 1 | - |
    | 4, 5 | sin, cos of varphi - theta (ball-centre angle from the top, inertial) | -1 | 1 | - |
    | 6 | (R_c - 0.1) / 0.05, ball-centre distance from the axis | -10 | 10 | 0.05 m |
    | 7, 8 | sin psi, cos psi (ball rotation relative to the plate) | -1 | 1 | - |
    | 9 | theta' / 5 | -10 | 10 | 5 rad/s |
    | 10 | R_c' / 0.5 | -10 | 10 | 0.5 m/s |
    | 11 | varphi' / 5 | -10 | 10 | 5 rad/s |
    | 12 | psi' / 50 | -10 | 10 | 50 rad/s |

    Scaled entries are clipped to [-10, 10] (beyond that the ball is long lost).

    ``observation_mode="sensors"``: ``Box((8,), float32)``, what the real robot measures: an
    encoder on the frame read every control step and a camera on the ball (docs/physics.md
    section 11), with no psi, no R_c and no rates:

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0, 1 | sin, cos of the encoder's frame angle theta, quantized to ``encoder_resolution`` | -1 | 1 | - |
    | 2, 3 | ball centre x, y in the inertial frame (x right, y up, from the axis) / 0.1, from the last camera frame | -10 | 10 | 0.1 m |
    | 4 | age of that frame (time since it arrived) / 0.01 | 0 | 10 | 0.01 s |
    | 5, 6, 7 | the last three actions (clipped), newest first | -1 | 1 | - |

    Camera frames arrive ``camera_rate`` times a second (at a phase drawn per episode), show the
    ball as it was ``camera_latency`` before and carry Gaussian noise of ``camera_noise`` per
    axis; a frame is held until the next one. A frame showing a time before the episode's start
    shows the start position. The angles and positions are the simulator's (``theta`` from the
    direction of gravity, counter-clockwise): a robot's own readings are turned into them with its
    calibrated ``butterfly_gym.robot.Camera`` (encoder offset, tilt).
    ``observation_noise`` and ``latency`` (below) apply to the exact-state modes only.

    With ``command_speeds`` (below) every mode appends one entry: the commanded speed over 5
    rad/s, signed (positive forward), in [-10, 10].

    ``observation_mode="raw"``: ``Box(-1e6, 1e6, (8,), float64)``: ``(theta [rad], R_c [m],
    varphi [rad], psi [rad], theta' [rad/s], R_c' [m/s], varphi' [rad/s], psi' [rad/s])``, angles
    unwrapped (clipped to +-1e6).

    ## Rewards

    Per step, with ``dvarphi`` the ball's progress along the outline in the chosen direction [rad]
    and ``a`` the clipped action:

        r = progress_weight * dvarphi - torque_cost * a^2 - drop_penalty * [dropped]

    (defaults 10 per rad, 0.01, 10), minus ``flight_cost`` or ``slip_cost`` when the step ends in
    flight or slipping (default 0). With ``target_speed=v`` [rad/s] the progress term becomes
    ``progress_weight * (v dt - |dvarphi - v dt|)``, largest when rolling at ``v``. A step's reward
    lies in ``[-progress_weight |dvarphi| - torque_cost - drop_penalty, progress_weight |dvarphi|]``;
    at the real robot's speed (pi in 1.4 s) and 0.01 s steps the progress term is about 0.22.

    ## Starting State

    The ball rolling in contact near the waist (varphi = 0): varphi and theta uniform in
    ``[-reset_angle, reset_angle]`` (0.05 rad), varphi' and theta' uniform in
    ``[-reset_rate, reset_rate]`` (0.05 rad/s), the ball's spin from the no-slip
    condition. ``reset(options={"state": (q, qd)})`` starts at an exact state instead. With
    ``domain_randomization`` the parameters are redrawn at every reset.

    ## Episode End

    - Termination: the ball is dropped, that is in flight with a gap to the plate above
      ``drop_distance`` (0.02 m, about twice the ball's effective radius), or the simulation
      refuses to go on (``info["sim_error"]``).
    - Truncation: the time limit, 2000 steps = 20 s by default (``max_episode_steps``), room for
      five to seven laps at the real robot's speed.
    - ``step()`` before the first ``reset()`` or after a termination raises
      ``gymnasium.error.ResetNeeded`` (the unwrapped env too).

    ## Arguments

    ```python
    import gymnasium as gym
    env = gym.make("butterfly_gym:ButterflyRoll-v0", render_mode="rgb_array")
    ```

    - ``params`` (``Params``), ``plate`` (``Plate``): physics and outline (defaults: ``Params()``,
      ``plates.Butterfly()``).
    - ``robot``: a robot's parameters and outline at once, instead of ``params`` and ``plate``: a
      preset's name (``"ntnu-2021"``, the robot calibrated on real logs, docs/robot.md), a robot
      file's path (``python -m butterfly_gym.identify ... --out robot.json``) or a
      ``butterfly_gym.robot.Robot``; with ``domain_randomization="robot"`` the distribution is
      re-centred on it (``butterfly_gym.randomization.CALIBRATED_SPREAD``).
    - ``control_period`` [s] 0.01; ``max_torque`` [N m] 0.1 (up to 5); ``direction`` "forward" (varphi
      increasing), "backward" or, with ``command_speeds``, "both".
    - ``command_speeds`` [rad/s] None, or ``(low, high)``: a commanded speed drawn uniformly in
      that range per episode (and, with ``command_period`` [s], again every ``command_period``
      seconds of it), tracked by the reward as ``target_speed`` is, with the progress term scaled by
      ``5 / |command|`` (every pace earns as much for tracking it), and shown in the observation;
      with ``direction="both"`` each command draws its direction too (even odds). From its own
      generator stream: the episode's other draws are those without commands.
    - ``target_speed`` [rad/s] None; ``progress_weight`` 10; ``torque_cost`` 0.01;
      ``drop_penalty`` 10; ``drop_distance`` [m] 0.02; ``reset_angle`` [rad] 0.05;
      ``reset_rate`` [rad/s] 0.05.
    - ``observation_mode`` "encoded", "raw" or "sensors".
    - ``encoder_resolution`` [rad] 0.001, ``camera_rate`` [Hz] 156.25, ``camera_latency`` [s]
      0.027, ``camera_noise`` [m] 1.3e-5: the sensors of the sensor observation (the real robot's,
      ``butterfly_gym.TASK_DEFAULTS``); with ``robot=`` the robot's camera where it knows them.
      ``domain_randomization="robot"`` draws the camera's latency, rate and noise as factors
      (``robot_ranges`` entries ``camera_latency`` [0.5, 1.5], ``camera_rate`` [0.9, 1.1],
      ``camera_noise`` [0.5, 15]); ``env.unwrapped.sensors`` is the episode's draw.
    - ``domain_randomization``: None; ``"robot"``, the robot distribution of
      ``butterfly_gym.randomization.ROBOT_RANGES`` (frame inertia 7.5e-4 to 1.8e-3 kg m^2,
      friction 0.2 to 1.0, restitution 0 to 0.8, frame Coulomb friction 0 to 0.005 N m, ball mass
      and torque limit +-10%, the nominal or the measured plate with smooth deviations up to 0.5
      mm, observation noise scale 0 to 2, latency 0 to 2 steps), entries replaced by
      ``robot_ranges={...}`` (``"scale"`` narrows it towards the nominal robot); True (factor
      ranges) or a dict of ``name -> (low, high)`` factors for ``ball_mass`` (mass and inertia,
      [0.9, 1.1]), ``frame_inertia`` ([0.5, 1.1]), ``friction`` ([0.6, 1.4]), ``frame_friction``
      ([0.5, 1.5]), ``max_torque`` ([0.9, 1.1]), and an offset range for ``restitution``
      ([-0.2, 0.2]). Drawn per episode from the env's seed.
    - ``flight_cost`` 0, ``slip_cost`` 0: costs of a step that ends with the ball in flight or
      slipping.
    - ``observation_noise`` 0: scale of Gaussian noise on the observed state, times per-component
      standard deviations (1e-3 rad, 1e-4 m, 1e-3 rad, 1e-2 rad, 1e-2 rad/s, 1e-3 m/s, 1e-2 rad/s,
      0.1 rad/s).
    - ``latency``: the observation shows the state this many control steps ago (sensing delay);
      default 0. ``info`` always reports the current state.
    - ``render_mode``: "rgb_array" (uint8 H x W x 3) or "human" (pygame window).

    ``info`` holds mode (0 flight, 1 stick, 2 slip: an index into ``butterfly_gym.CONTACT_MODES``),
    gap [m], contact_angle [rad], normal_force [N], friction_force [N],
    slip_velocity [m/s], energy [J], laps (progress / 2 pi, in the current command's direction
    where there is one), torque [N m], command (the speed the reward tracks [rad/s], signed by
    its direction; 0 for maximal progress), q, qd, the numbers of
    impacts, slip_starts, lift_offs and frictionless_impacts (impacts whose frictional impulse
    would have added energy and was replaced by the frictionless one) during the step, and
    sim_error (the simulation refused to go on, in contact or in flight; the episode then
    terminates).

    ## Version History

    - v0: initial version (butterfly-gym 0.1.0). Since 0.2.0 the physics finds events that
      begin and end inside one integrator sub-step (a brief slip, a grazing touch in flight)
      and events at the start of a step, which the first release missed, and a sliding impact
      follows the slip
      along the impulse (Routh's method: friction against the slip velocity, stick or reversal
      where it reaches zero) where it took one direction from the plastic impulse; physics bugs
      are not kept as versions.
      New arguments (``domain_randomization="robot"``, ``robot_ranges``, ``flight_cost``,
      ``slip_cost``, ``robot``, ``observation_mode="sensors"`` and the sensor settings, whose camera
      draws from a generator stream of its own, ``command_speeds``, ``command_period`` and
      ``direction="both"``, whose commands draw from another) leave the results of the old ones unchanged. In the current release the
      integrator's stages take the integrated contact angle as their contact point (no search
      inside a sub-step): trajectories differ from the release before within the integration
      tolerance (as close or closer to the reference solutions), while the model, reward,
      observation and termination are unchanged, so the id stays v0. ``info["mode"]`` is the
      mode's index (an int) in the single, vector and SB3 envs alike, where the single env gave
      its name before; the vector env's infos carry ``q`` and ``qd``, and its reset gives the
      same keys as its step. A free frame that its friction stops within 1 us of a plastic impact
      is stopped there (a ball captured on a stopping frame chattered until the step failed).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        self.config = RollConfig(**kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r} is invalid: must be None, 'human' or 'rgb_array'")
        self.render_mode = render_mode
        self._batch = self.config.batch(1, autoreset="disabled")
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.config.control_period)}
        self.observation_space = self.config.observation_space()
        self.action_space = self.config.action_space()
        self._buffers = BatchBuffers(self._batch, self.observation_space.dtype)
        self._renderer: Renderer | None = None
        self._window: HumanWindow | None = None
        self._last_action = 0.0
        self._needs_reset = True

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        seed = checks.seed("seed", seed)
        super().reset(seed=seed)
        state = check_state_option(options)
        # np_random is the generator the Rust seed is drawn from (see BatchBuffers)
        self._np_random = self._buffers.reset(0, seed, state)
        self._needs_reset = False
        self._last_action = 0.0
        if self._renderer is not None:
            self._renderer.clear()
        if self.render_mode == "human":
            self.render()
        return self._buffers.obs[0].copy(), self._batch.info(0)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise ResetNeeded("step() needs reset() first: the env was just made or its episode terminated")
        if self.render_mode is None:
            out = self._batch.step_one(action)
            self._needs_reset = out[2]
            return out
        self._last_action = check_action(action)
        obs, reward, terminated, truncated, info = self._batch.step_one(action)
        self._needs_reset = terminated
        if self._renderer is None:
            self._renderer = Renderer()
        self._renderer.record(info["q"])
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, info

    def simulator(self):
        """A copy of the current simulator (for analysis; changing it does not change the env)."""
        return self._batch.simulator(0)

    @property
    def sensors(self) -> dict[str, float]:
        """The sensors of the current episode (drawn under the robot distribution):
        ``encoder_resolution`` [rad], ``camera_rate`` [Hz], ``camera_latency`` [s],
        ``camera_noise`` [m]."""
        return self._batch.sensors(0)

    @property
    def episode_max_torque(self) -> float:
        """Torque at action 1 in the current episode [N m]: ``max_torque``, or the value drawn
        for the episode under domain randomization."""
        return self._batch.max_torque(0)

    def linearize(self, action: Any):
        """The Jacobians of the next control step under ``action`` at the physical state (not
        the observation; the env is left as it is): a :class:`butterfly_gym.Linearization`,
        ``A, B = env.unwrapped.linearize(action)``. ``B`` is per N m of motor torque; per unit
        of action it is ``B * env.unwrapped.episode_max_torque``."""
        torque = check_action(action) * self.episode_max_torque
        return self._batch.simulator(0).linearize(torque, self.config.control_period)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human' to make()")
            return None
        if self._renderer is None:
            self._renderer = Renderer()
        frame = self._renderer.frame(self._batch.simulator(0), self._last_action)
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = HumanWindow(self._renderer.width, self._renderer.height, self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

    def __deepcopy__(self, memo: dict[int, Any]) -> ButterflyRollEnv:
        twin = copy.copy(self)
        twin.__dict__ = {k: copy.deepcopy(v, memo) for k, v in self.__dict__.items() if k not in ("_window",)}
        twin._window = None
        return twin

    # Pickling keeps everything but the renderer and the window: the simulator, generators and
    # observation history travel as bytes, and the copy continues bit for bit.
    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in ("_renderer", "_window")}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._renderer = None
        self._window = None
