"""FetchEnv: one Bullet Fetch task with Gymnasium-Robotics' semantics (a gymnasium.Env when the
gymnasium package is importable, a plain class with the same methods otherwise)."""

import warnings

import numpy as np

from nsr_bullet import _core

try:  # gymnasium is optional (not a Debian 12 package)
    import gymnasium
    from gymnasium import spaces
except ImportError:  # pragma: no cover - depends on the machine
    gymnasium = None
    spaces = None

# The eight task ids, as the C++ env and `nsr` accept them.
TASK_IDS = tuple(f"Fetch{task}{reward}" for task in ("Reach", "Push", "PickAndPlace", "Slide")
                 for reward in ("", "Dense"))

# The keys a reset's options may carry: the rollout command's overrides.
RESET_OPTIONS = ("object_xy", "goal", "gripper_xy")

_Base = gymnasium.Env if gymnasium is not None else object


def observation_space(observation_size, goal_size=3):
    """The Dict of float64 Boxes of a Fetch observation (gymnasium required), unbounded in
    effect: bounded by the largest float64 (check_env warns on infinite bounds)."""
    largest = np.finfo(np.float64).max

    def box(size):
        return spaces.Box(-largest, largest, shape=(size,), dtype=np.float64)
    return spaces.Dict({"observation": box(observation_size), "achieved_goal": box(goal_size),
                        "desired_goal": box(goal_size)})


class FetchEnv(_Base):
    """One Fetch task: reset(seed, options) -> (obs, info), step(action) -> (obs, reward,
    terminated, truncated, info), as Gymnasium-Robotics' FetchPush-v4 and its siblings.

    task: one of TASK_IDS. render_mode: None or "rgb_array" (frames of width x height pixels
    from the named camera: "default", "front", "side" or "top"). An episode is truncated at its
    50th step; it never terminates. Observations are new float64 arrays every step; the same
    seed and actions give bit-identical observations.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task="FetchPush", render_mode=None, width=480, height=480,
                 camera="default"):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"{task}: render_mode {render_mode!r} is not one of None, 'rgb_array'")
        self._env = _core.FetchEnv(task, width, height, camera)
        self.task = task
        self.render_mode = render_mode
        self.max_episode_steps = self._env.max_episode_steps
        if gymnasium is not None:
            self.observation_space = observation_space(self._env.observation_size)
            self.action_space = spaces.Box(-1.0, 1.0, shape=(self._env.action_size,),
                                           dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        """Starts an episode. seed: restarts the env's random stream (None: continues it).
        options: a dict with any of "object_xy" (2 numbers), "goal" (3), "gripper_xy" (2) in
        place of the sampled ones."""
        options = {} if options is None else dict(options)
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"{self.task}: unknown reset option(s) {', '.join(unknown)} "
                             f"(known: {', '.join(RESET_OPTIONS)})")
        # The C++ env checks the seed and the options first (ValueError), then gymnasium's
        # np_random is seeded as gymnasium.Env.reset does.
        observation, achieved, desired = self._env.reset(
            seed, options.get("object_xy"), options.get("goal"), options.get("gripper_xy"))
        if gymnasium is not None:
            super().reset(seed=seed)
        return _goal_observation(observation, achieved, desired), {}

    def _reset_with_rejection(self, seed, distance):
        """reset(seed=seed), then reset() again while the achieved goal lies within `distance`
        of the desired one (None: no rejection), as training and `nsr eval` start episodes (the
        C++ rule: RuntimeError after a bounded number of rejected resets). Returns the obs."""
        return _goal_observation(*self._env.reset_with_rejection(seed, distance))

    def step(self, action):
        """One env step (20 substeps of 2 ms). The action (4 numbers) is clipped to [-1, 1]; a
        wrong shape or a non-finite value raises ValueError."""
        observation, achieved, desired, reward, success, truncated = self._env.step(action)
        return (_goal_observation(observation, achieved, desired), float(reward), False,
                bool(truncated), {"is_success": float(success)})

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """Rewards of goal pairs of shape (..., 3), vectorised over the leading dimensions (as
        Stable-Baselines3's HerReplayBuffer calls it); `info` is not used."""
        return self._env.compute_reward(achieved_goal, desired_goal)

    def render(self):
        """The scene as an RGB uint8 array (height, width, 3), with render_mode "rgb_array"."""
        if self.render_mode != "rgb_array":
            warnings.warn(f"{self.task}: render() needs render_mode='rgb_array' (it is "
                          f"{self.render_mode!r}); nothing drawn", stacklevel=2)
            return None
        return self._env.render()

    def close(self):
        """Nothing to release beyond what the garbage collector frees."""

    @property
    def elapsed_steps(self):
        """Steps since the last reset."""
        return self._env.elapsed_steps


def _goal_observation(observation, achieved, desired):
    return {"observation": observation, "achieved_goal": achieved, "desired_goal": desired}
