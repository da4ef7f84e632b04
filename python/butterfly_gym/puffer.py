"""PufferLib's native env interface over one native batch (``pip install pufferlib-core``).

:class:`ButterflyPufferEnv` is a ``pufferlib.PufferEnv`` whose ``num_agents`` are the batch's
episodes: ``reset`` and ``step`` write observations, rewards, terminals and truncations into the
shared buffers PufferLib hands it (``buf``, from ``pufferlib.vector.Serial``), with no Python
per episode. Episodes restart inside the step (autoreset on the same step): the observation of
an episode that ended is its next episode's first, as PufferLib's native envs do. Rewards are
the task's (PufferLib's buffers hold them as float32).

```python
import pufferlib.vector
from butterfly_gym.puffer import ButterflyPufferEnv

vecenv = pufferlib.vector.make(ButterflyPufferEnv, backend=pufferlib.vector.Serial, num_envs=1,
                               env_kwargs={"num_envs": 256, "domain_randomization": "robot"})
```

Seeding follows the other vector envs: episode ``i`` of a reset with ``seed=s`` is seeded
``s + i`` and reproduces a single env seeded ``s + i``; the step's infos are empty (the task's
diagnostics are in ``ButterflyRollVectorEnv``'s infos).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pufferlib

from butterfly_gym import MAX_EPISODE_STEPS
from butterfly_gym.envs.config import BatchBuffers, RollConfig, check_actions, check_count


class ButterflyPufferEnv(pufferlib.PufferEnv):
    """``num_envs`` rolling-task episodes as one PufferLib native env (see the module docstring);
    the other keyword arguments are the single env's."""

    def __init__(self, num_envs: int = 256, max_episode_steps: int | None = MAX_EPISODE_STEPS, num_threads: int | None = None,
                 buf: dict[str, np.ndarray] | None = None, seed: int | None = 0, **kwargs: Any) -> None:
        self.config = RollConfig(**kwargs)
        self.num_agents = check_count("num_envs", num_envs, 1)
        self._batch = self.config.batch(self.num_agents, autoreset="same_step",
                                        max_episode_steps=check_count("max_episode_steps", max_episode_steps, 1, none=True),
                                        num_threads=check_count("num_threads", num_threads, 1, none=True))
        self.single_observation_space = self.config.observation_space()
        self.single_action_space = self.config.action_space()
        super().__init__(buf)
        self._buffers = BatchBuffers(self._batch, self.observations.dtype)
        self._seed = seed

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, list]:
        """Starts every episode: episode ``i`` seeded ``seed + i`` (with no seed: the
        constructor's on the first reset, the generators continued after)."""
        seed = self._seed if seed is None else seed
        self._seed = None
        for i in range(self.num_agents):
            self._buffers.reset(i, None if seed is None else seed + i, None)
        self.observations[:] = self._buffers.obs
        self.rewards[:] = 0.0
        self.terminals[:] = False
        self.truncations[:] = False
        return self.observations, []

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list]:
        """One control step of every episode under ``actions`` (one normalized torque each)."""
        b = self._buffers
        b.step(check_actions(actions, self.num_agents))
        self.observations[:] = b.obs
        self.rewards[:] = b.rewards
        self.terminals[:] = b.terminated
        self.truncations[:] = b.truncated & ~b.terminated
        return self.observations, self.rewards, self.terminals, self.truncations, []

    def close(self) -> None:
        """Nothing to release: the batch goes with the env."""
