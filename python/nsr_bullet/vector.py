"""VectorEnv: N environments of one Fetch task stepped together on C++ threads, with the GIL
released (a gymnasium.vector.VectorEnv when gymnasium is importable)."""

import os

import numpy as np

from nsr_bullet import _core
from nsr_bullet.envs import observation_space

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector.utils import batch_space
except ImportError:  # pragma: no cover - depends on the machine
    gymnasium = None

try:
    from gymnasium.vector import AutoresetMode
    _NEXT_STEP = AutoresetMode.NEXT_STEP
except ImportError:  # gymnasium < 1.1 (or none): the mode by name
    _NEXT_STEP = "NextStep"

_Base = gymnasium.vector.VectorEnv if gymnasium is not None else object


class VectorEnv(_Base):
    """num_envs environments of `task` on num_threads C++ threads (default: as many as envs,
    at most the CPU count).

    reset(seed) -> (obs, info); step(actions (num_envs, 4)) -> (obs, rewards, terminations,
    truncations, infos), every value an array with num_envs rows: Gymnasium's vector
    conventions, with its next-step autoreset (an env whose episode ended at one step is reset
    at the next, its action unused, reward 0). Env i is seeded with seed + i, so env i's
    episodes are those of a FetchEnv reset with seed + i, bit for bit, for any thread count.

    The arrays are the vector env's own and are overwritten in place by the next reset or step
    (no Python objects per env and step); copy=True returns copies instead.
    """

    metadata = {"autoreset_mode": _NEXT_STEP, "render_modes": []}

    def __init__(self, task="FetchPush", num_envs=1, num_threads=None, copy=False,
                 max_episode_steps=None):
        # gymnasium.make_vec passes the registered max_episode_steps; the tasks' is fixed.
        if max_episode_steps not in (None, 50):
            raise ValueError(f"{task}: max_episode_steps is 50 for every Fetch task, not "
                             f"{max_episode_steps}")
        if num_threads is None:
            num_threads = max(1, min(num_envs, os.cpu_count() or 1))
        self._vector = _core.VectorEnv(task, num_envs, num_threads)
        self.task = task
        self.num_envs = num_envs
        self.copy = copy
        self.render_mode = None
        self.max_episode_steps = self._vector.max_episode_steps
        self._all_true = np.ones(num_envs, dtype=bool)
        self._all_true.flags.writeable = False
        if gymnasium is not None:
            self.single_observation_space = observation_space(self._vector.observation_size)
            self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self._vector.action_size,),
                                                  dtype=np.float32)
            self.observation_space = batch_space(self.single_observation_space, num_envs)
            self.action_space = batch_space(self.single_action_space, num_envs)

    @property
    def num_threads(self):
        return self._vector.num_threads

    def reset(self, *, seed=None, options=None):
        """Resets every env; with an int seed env i restarts from seed + i."""
        if options:
            raise ValueError(f"{self.task}: the vector env takes no reset options (got "
                             f"{', '.join(sorted(options))})")
        self._vector.reset(seed)  # checks the seed (ValueError)
        if gymnasium is not None and seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        return self._observation(), {}

    def step(self, actions):
        """Steps every env (or resets those whose episode ended at the previous step)."""
        self._vector.step(actions)
        v = self._vector
        results = (self._observation(), v.reward, v.terminated, v.truncated,
                   {"is_success": v.is_success, "_is_success": self._all_true})
        if self.copy:
            obs, rewards, terminations, truncations, infos = results
            results = ({k: a.copy() for k, a in obs.items()}, rewards.copy(), terminations.copy(),
                       truncations.copy(), {k: a.copy() for k, a in infos.items()})
        return results

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """Rewards of goal pairs of shape (..., 3), as FetchEnv.compute_reward."""
        return self._vector.compute_reward(achieved_goal, desired_goal)

    def close(self, **kwargs):
        """Nothing to release beyond what the garbage collector frees."""

    def _observation(self):
        v = self._vector
        obs = {"observation": v.observation, "achieved_goal": v.achieved_goal,
               "desired_goal": v.desired_goal}
        return {k: a.copy() for k, a in obs.items()} if self.copy else obs
