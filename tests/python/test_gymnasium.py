"""The Gymnasium side: spaces, registration, gymnasium.make, check_env, the vector env with
Gymnasium's wrappers. Skipped where gymnasium is not installed (it is not a Debian 12 package)."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import nsr_bullet  # noqa: E402  (after the skip)
from conftest import WITH_RENDER  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402


@pytest.mark.parametrize("task", ["FetchReach", "FetchPush", "FetchPickAndPlaceDense", "FetchSlide"])
def test_check_env_passes_without_warnings(task):
    assert isinstance(nsr_bullet.FetchEnv(task), gymnasium.Env)
    # Through gymnasium.make, so that the env has a spec and check_env tests everything
    # (determinism of the observations, the other render modes; frames only where the build has
    # rendering).
    env = gymnasium.make(f"nsr_bullet/{task}-v0", render_mode="rgb_array" if WITH_RENDER else None,
                         width=64, height=48).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_spaces_match_the_observations():
    env = nsr_bullet.FetchEnv("FetchPush")
    assert env.action_space == gymnasium.spaces.Box(-1.0, 1.0, (4,), np.float32)
    assert env.metadata["render_fps"] == 25
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)


def test_gymnasium_make_with_the_namespace():
    env = gymnasium.make("nsr_bullet/FetchPush-v0")
    assert env.spec.max_episode_steps == 50
    obs, _ = env.reset(seed=5)
    plain, _ = nsr_bullet.FetchEnv("FetchPush").reset(seed=5)
    assert np.array_equal(obs["observation"], plain["observation"])
    for t in range(1, 51):
        *_, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated and truncated == (t == 50)
    assert env.unwrapped.compute_reward(np.zeros((3, 3)), np.zeros((3, 3)), [{}] * 3).shape == (3,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gymnasium.make("nsr_bullet/FetchReachDense-v0").unwrapped)
    assert len([i for i in gymnasium.registry if i.startswith("nsr_bullet/")]) == 8


def test_vector_env_with_gymnasium_conventions():
    vec = gymnasium.make_vec("nsr_bullet/FetchPush-v0", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, gymnasium.vector.VectorEnv)
    assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    assert vec.single_action_space == gymnasium.spaces.Box(-1.0, 1.0, (4,), np.float32)
    recorded = gymnasium.wrappers.vector.RecordEpisodeStatistics(vec)
    obs, _ = recorded.reset(seed=0)
    assert vec.observation_space.contains(obs)
    for t in range(1, 51):
        obs, rewards, terminations, truncations, infos = recorded.step(vec.action_space.sample())
        assert rewards.shape == (3,) and truncations.all() == (t == 50)
    assert infos["_episode"].all() and (infos["episode"]["l"] == 50).all()
    obs, rewards, terminations, truncations, infos = recorded.step(vec.action_space.sample())
    assert not truncations.any() and (rewards == 0).all()  # the next-step autoreset
