"""nsr_bullet.VectorEnv: N envs on C++ threads, in-place arrays, next-step autoreset, results
bit-identical to single envs for any thread count."""

import numpy as np
import pytest

import nsr_bullet
from conftest import random_actions


def single_env_episodes(task, seed, actions):
    """What env i of a vector env with base seed `seed` should report, from a FetchEnv: step
    rows of (obs, reward, terminated, truncated, is_success), resetting (continuing its stream)
    the step after an episode ends, with reward 0, as the next-step autoreset does."""
    env = nsr_bullet.FetchEnv(task)
    obs, _ = env.reset(seed=seed)
    rows, ended = [], False
    for a in actions:
        if ended:
            obs, _ = env.reset()
            row = (obs, 0.0, False, False, None)
        else:
            obs, reward, terminated, truncated, info = env.step(a)
            row = (obs, reward, terminated, truncated, info["is_success"])
        ended = row[2] or row[3]
        rows.append(row)
    return obs, rows


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_vector_episodes_equal_single_env_episodes(threads):
    task, n, steps, seed = "FetchPush", 3, 56, 40
    actions = np.stack([random_actions(steps, seed=100 + i) for i in range(n)], axis=1)
    vec = nsr_bullet.VectorEnv(task, num_envs=n, num_threads=threads)
    assert vec.num_threads == threads
    obs, info = vec.reset(seed=seed)
    assert info == {}
    expected = [single_env_episodes(task, seed + i, actions[:, i]) for i in range(n)]
    for i in range(n):  # the reset
        first, _ = nsr_bullet.FetchEnv(task).reset(seed=seed + i)
        assert np.array_equal(obs["observation"][i], first["observation"])
    for t in range(steps):
        obs, rewards, terminations, truncations, infos = vec.step(actions[t])
        assert rewards.shape == terminations.shape == truncations.shape == (n,)
        assert obs["observation"].shape == (n, 25) and obs["desired_goal"].shape == (n, 3)
        assert terminations.dtype == truncations.dtype == np.bool_
        for i in range(n):
            row = expected[i][1][t]
            for key in ("observation", "achieved_goal", "desired_goal"):
                assert np.array_equal(obs[key][i], row[0][key]), (t, i, key)
            assert rewards[i] == row[1] and terminations[i] == row[2] and truncations[i] == row[3]
            if row[4] is not None:
                assert infos["is_success"][i] == row[4]
        assert infos["_is_success"].all()
    # Step 50 truncated every env; step 51 reset them all (reward 0, flags cleared).
    assert not vec.step(actions[0])[3].any()


def test_arrays_are_written_in_place_unless_copy():
    vec = nsr_bullet.VectorEnv("FetchReach", num_envs=2, num_threads=2)
    obs, _ = vec.reset(seed=0)
    before = obs["observation"].copy()
    obs2, rewards, *_ = vec.step(np.ones((2, 4)))
    assert obs2["observation"] is obs["observation"]  # the same array, overwritten
    assert not np.array_equal(obs["observation"], before)
    _, rewards2, *_ = vec.step(np.ones((2, 4)))
    assert rewards2 is rewards
    copying = nsr_bullet.VectorEnv("FetchReach", num_envs=2, copy=True)
    a, _ = copying.reset(seed=0)
    b, *_ = copying.step(np.ones((2, 4)))
    assert a["observation"] is not b["observation"]
    assert np.array_equal(a["observation"], before)


def test_compute_reward_and_bad_inputs():
    vec = nsr_bullet.VectorEnv("FetchPush", num_envs=2)
    vec.reset(seed=1)
    goals = np.zeros((2, 5, 3))
    assert vec.compute_reward(goals, goals + 0.01).shape == (2, 5)
    for bad in (np.zeros((3, 4)), np.zeros(4), np.zeros((2, 3))):
        with pytest.raises(ValueError) as e:
            vec.step(bad)
        assert "expected (2, 4)" in str(e.value) and "\n" not in str(e.value)
    actions = np.zeros((2, 4))
    actions[1, 2] = np.nan
    with pytest.raises(ValueError, match="action of env 1 has a non-finite value"):
        vec.step(actions)
    with pytest.raises(ValueError, match="num_envs"):
        nsr_bullet.VectorEnv("FetchPush", num_envs=0)
    with pytest.raises(ValueError, match="FetchPushy"):
        nsr_bullet.VectorEnv("FetchPushy", num_envs=1)
    with pytest.raises(ValueError, match="reset options"):
        vec.reset(options={"goal": [1, 2, 3]})
    vec.step(np.zeros((2, 4)))  # still usable
