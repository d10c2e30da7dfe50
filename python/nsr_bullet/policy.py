"""The deterministic policies of runs trained by `nsr train`."""

import os

from nsr_bullet import _core


class Policy:
    """A trained run's deterministic policy: policy(obs) -> action.

    obs is a Fetch observation dict (its "observation" and "desired_goal" are used): one
    observation gives one action (4,), a batch (N, k) gives (N, 4)."""

    def __init__(self, path):
        self._policy = _core.Policy(os.fspath(path))

    def __call__(self, obs):
        return self._policy.act(obs["observation"], obs["desired_goal"])

    @property
    def task(self):
        """The task id of the run (e.g. "FetchPush")."""
        return self._policy.task

    @property
    def reset_rejection(self):
        """The run's reset rejection distance (m), or None: evaluation resets again while the
        object starts within it of the goal."""
        return self._policy.reset_rejection

    @property
    def path(self):
        return self._policy.path


def load_policy(path):
    """The policy of a run folder (runs/x/seed0) or of its checkpoint.ckpt. A missing path
    raises FileNotFoundError."""
    return Policy(path)


def evaluate(policy, episodes=100, seed=1000000, env=None):
    """Success rate of `policy` over `episodes` episodes reset with seeds seed, seed + 1, ...,
    as `nsr eval` computes it (same defaults, the run's reset rejection); env: a FetchEnv of the
    policy's task (made if None)."""
    from nsr_bullet.envs import FetchEnv

    if env is None:
        env = FetchEnv(policy.task)
    successes = 0
    for episode in range(episodes):
        obs = env._reset_with_rejection(seed + episode, policy.reset_rejection)
        info = {"is_success": 0.0}
        for _ in range(env.max_episode_steps):
            obs, _, _, _, info = env.step(policy(obs))
        successes += info["is_success"] > 0.5
    return successes / episodes
