"""nsr_bullet.FetchEnv: Gymnasium-Robotics' semantics, bit-identical to the C++ env."""

import csv
import subprocess

import numpy as np
import pytest

import nsr_bullet
from conftest import needs_rendering, random_actions, without_rendering, write_action_file

TASKS = ("FetchReach", "FetchPush", "FetchPickAndPlace", "FetchSlide")


def run_episode(env, seed, actions, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    steps = [(obs, None, None, None, None)]
    for a in actions:
        steps.append(env.step(a))
    return steps


@pytest.mark.parametrize("task", TASKS)
def test_same_as_nsr_rollout_bit_for_bit(task, tmp_path, nsr_binary):
    actions = random_actions(60, seed=7)
    action_file = tmp_path / "random.actions"
    write_action_file(action_file, actions)
    out = tmp_path / "states.csv"
    subprocess.run([str(nsr_binary), "rollout", "--env", task, "--seed", "3", "--actions",
                    str(action_file), "--out", str(out)], check=True, capture_output=True)
    rows = list(csv.DictReader(open(out)))
    env = nsr_bullet.FetchEnv(task)
    steps = run_episode(env, 3, actions)
    assert len(rows) == len(steps) == 61
    # PickAndPlace observes positions from the start of a step's last substep, as the
    # benchmark's stale kinematics (docs/physics.md); the CSV has the state at its end.
    stale = task == "FetchPickAndPlace"
    for t, (row, (obs, reward, terminated, truncated, info)) in enumerate(zip(rows, steps)):
        o = obs["observation"]
        assert [float(row[c]) for c in ("goal_x", "goal_y", "goal_z")] == list(obs["desired_goal"]), t
        if not stale or t == 0:
            assert [float(row[c]) for c in ("grip_x", "grip_y", "grip_z")] == list(o[:3]), t
        if task != "FetchReach" and (not stale or t == 0):
            assert [float(row[c]) for c in ("obj_x", "obj_y", "obj_z")] == list(o[3:6]), t
        if t > 0:
            assert float(row["reward"]) == reward, t
            assert float(row["is_success"]) == info["is_success"], t
            assert terminated is False
            assert truncated is (t >= 50), t  # the env steps on past its 50, as the C++ env


@pytest.mark.parametrize("task", nsr_bullet.TASK_IDS)
def test_every_id_gives_float64_observations(task):
    env = nsr_bullet.FetchEnv(task)
    obs, info = env.reset(seed=0)
    assert info == {}
    sizes = {"observation": 10 if task.startswith("FetchReach") else 25, "achieved_goal": 3,
             "desired_goal": 3}
    for key, size in sizes.items():
        assert obs[key].dtype == np.float64 and obs[key].shape == (size,)
    obs, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
    assert isinstance(reward, float) and isinstance(info["is_success"], float)
    expected = env.compute_reward(obs["achieved_goal"], obs["desired_goal"])
    assert reward == float(expected)
    if task.endswith("Dense"):
        assert np.isclose(reward, -np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]),
                          rtol=1e-14, atol=0)
    else:
        assert reward in (0.0, -1.0)


def test_same_seed_and_actions_give_identical_episodes():
    actions = random_actions(30, seed=1)
    first = run_episode(nsr_bullet.FetchEnv("FetchPush"), 11, actions)
    env = nsr_bullet.FetchEnv("FetchPush")
    run_episode(env, 5, random_actions(20, seed=2))  # something else before
    second = run_episode(env, 11, actions)
    for a, b in zip(first, second):
        for key in ("observation", "achieved_goal", "desired_goal"):
            assert np.array_equal(a[0][key], b[0][key])
        assert a[1:] == b[1:]


def test_truncated_at_step_50_never_terminated():
    env = nsr_bullet.FetchEnv("FetchReach")
    env.reset(seed=0)
    for t in range(1, 51):
        _, _, terminated, truncated, _ = env.step(np.zeros(4))
        assert terminated is False
        assert truncated is (t == 50)
    assert env.elapsed_steps == 50


def test_actions_outside_the_box_are_clipped():
    a = run_episode(nsr_bullet.FetchEnv("FetchPush"), 4, [np.array([5.0, -3.0, 1.0, 9.0])] * 3)
    b = run_episode(nsr_bullet.FetchEnv("FetchPush"), 4, [np.array([1.0, -1.0, 1.0, 1.0])] * 3)
    for x, y in zip(a, b):
        assert np.array_equal(x[0]["observation"], y[0]["observation"])


def test_compute_reward_is_vectorised_over_leading_dimensions():
    env = nsr_bullet.FetchEnv("FetchPush")
    rng = np.random.default_rng(3)
    achieved = rng.uniform(1.0, 1.1, size=(7, 4, 3))
    desired = achieved + rng.normal(0.0, 0.05, size=(7, 4, 3))
    batched = env.compute_reward(achieved, desired, None)
    assert batched.shape == (7, 4) and batched.dtype == np.float64
    flat = env.compute_reward(achieved.reshape(-1, 3), desired.reshape(-1, 3), [{}] * 28)
    assert flat.shape == (28,)
    for i in range(7):
        for k in range(4):
            single = env.compute_reward(achieved[i, k], desired[i, k], {})
            assert single.shape == ()
            assert batched[i, k] == flat[4 * i + k] == float(single)
    assert set(np.unique(batched)) <= {0.0, -1.0} and (batched == 0.0).any() and (batched == -1.0).any()
    dense = nsr_bullet.FetchEnv("FetchPushDense")
    assert np.allclose(dense.compute_reward(achieved, desired),
                       -np.linalg.norm(achieved - desired, axis=-1), rtol=1e-14, atol=0)


def test_reset_options_are_the_rollout_overrides():
    env = nsr_bullet.FetchEnv("FetchPush")
    obs, _ = env.reset(seed=2, options={"object_xy": [1.30, 0.70], "goal": (1.25, 0.8, 0.42)})
    assert np.allclose(obs["observation"][3:5], [1.30, 0.70], atol=1e-9)
    assert np.array_equal(obs["desired_goal"], [1.25, 0.8, 0.42])
    start, _ = nsr_bullet.FetchEnv("FetchPush").reset(seed=2)
    obs, _ = env.reset(seed=2, options={"gripper_xy": start["observation"][:2] + [-0.03, 0.04]})
    assert np.linalg.norm(obs["observation"][:2] - start["observation"][:2] - [-0.03, 0.04]) < 0.016
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"object_z": 1.0})
    with pytest.raises(ValueError, match="object_xy"):
        env.reset(options={"object_xy": [1.0, 2.0, 3.0]})
    with pytest.raises(ValueError, match="no object"):
        nsr_bullet.FetchEnv("FetchReach").reset(options={"object_xy": [1.3, 0.7]})


@needs_rendering
def test_render_gives_rgb_frames():
    env = nsr_bullet.FetchEnv("FetchPush", render_mode="rgb_array", width=96, height=64,
                              camera="front")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (64, 96, 3)
    assert frame.std() > 5  # a scene, not a blank image
    assert np.array_equal(frame, env.render())
    env.step(np.array([1.0, 0.0, 0.0, 0.0]))
    assert not np.array_equal(frame, env.render())
    with pytest.warns(UserWarning, match="render_mode"):
        assert nsr_bullet.FetchEnv("FetchPush").render() is None


@without_rendering
def test_render_without_rendering_raises_one_line():
    env = nsr_bullet.FetchEnv("FetchPush", render_mode="rgb_array", width=96, height=64,
                              camera="front")
    env.reset(seed=0)
    with pytest.raises(RuntimeError) as e:
        env.render()
    assert one_line(e) == (
        "FetchPush: render(): this build has no rendering (configured with "
        "-DNSR_WITH_RENDER=OFF); reconfigure with -DNSR_WITH_RENDER=ON to make images and videos")
    env.step(np.array([1.0, 0.0, 0.0, 0.0]))  # the env goes on
    with pytest.warns(UserWarning, match="render_mode"):
        assert nsr_bullet.FetchEnv("FetchPush").render() is None


def one_line(error):
    text = str(error.value)
    assert "\n" not in text and text
    return text


def test_bad_inputs_raise_one_line_errors():
    env = nsr_bullet.FetchEnv("FetchPush")
    env.reset(seed=0)
    with pytest.raises(ValueError) as e:
        env.step(np.zeros(3))
    assert one_line(e) == "FetchPush: action has shape (3,), expected (4,)"
    with pytest.raises(ValueError) as e:
        env.step(np.zeros((2, 4)))
    assert "shape (2, 4)" in one_line(e)
    with pytest.raises(ValueError) as e:
        env.step([0.0, np.nan, 0.0, 0.0])
    assert "non-finite" in one_line(e) and "component 1" in one_line(e)
    with pytest.raises(ValueError) as e:
        env.step([0.0, 0.0, np.inf, 0.0])
    assert "non-finite" in one_line(e)
    with pytest.raises(ValueError) as e:
        nsr_bullet.FetchEnv("FetchPushy")
    assert "FetchPushy" in one_line(e)
    with pytest.raises(ValueError) as e:
        nsr_bullet.FetchEnv("FetchPush", render_mode="human")
    assert "render_mode" in one_line(e)
    with pytest.raises(ValueError) as e:
        nsr_bullet.FetchEnv("FetchPush", camera="moon")
    assert "moon" in one_line(e)
    with pytest.raises(ValueError) as e:
        env.reset(seed=-1)
    assert "seed" in one_line(e)
    with pytest.raises(ValueError) as e:
        env.compute_reward(np.zeros((2, 3)), np.zeros((3, 3)))
    assert "different shapes" in one_line(e)
    # Still usable after every rejected call.
    obs, *_ = env.step(np.zeros(4))
    assert np.isfinite(obs["observation"]).all() and env.elapsed_steps == 1


def test_threads_sharing_one_env_take_turns():
    import threading

    env = nsr_bullet.FetchEnv("FetchPush")
    env.reset(seed=0)
    errors = []

    def stepper():
        try:
            for _ in range(20):
                env.step(np.zeros(4))
        except Exception as error:  # pragma: no cover - reported below
            errors.append(error)

    threads = [threading.Thread(target=stepper) for _ in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors and env.elapsed_steps == 60
