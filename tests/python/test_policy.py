"""nsr_bullet.load_policy: the policy of a run trained by `nsr train`, scoring what `nsr eval`
prints."""

import subprocess

import numpy as np
import pytest

import nsr_bullet


def test_policy_scores_what_nsr_eval_prints(trained_run, nsr_binary):
    result = subprocess.run([str(nsr_binary), "eval", str(trained_run), "--episodes", "20",
                             "--seed", "500"], check=True, capture_output=True, text=True)
    printed = float(result.stdout.split("success_rate:")[1])
    policy = nsr_bullet.load_policy(trained_run)
    assert policy.task == "FetchReach"
    assert nsr_bullet.evaluate(policy, episodes=20, seed=500) == printed
    assert 0.0 < printed  # the short run learnt something: the comparison is not 0 == 0
    # The run folder and its checkpoint file load the same policy.
    from_file = nsr_bullet.load_policy(trained_run / "checkpoint.ckpt")
    obs, _ = nsr_bullet.FetchEnv("FetchReach").reset(seed=3)
    assert np.array_equal(policy(obs), from_file(obs))


def test_batched_actions_equal_single_ones(trained_run):
    policy = nsr_bullet.load_policy(trained_run)
    vec = nsr_bullet.VectorEnv("FetchReach", num_envs=4)
    obs, _ = vec.reset(seed=9)
    actions = policy(obs)
    assert actions.shape == (4, 4) and actions.dtype == np.float64
    assert (np.abs(actions) <= 1.0).all()
    for i in range(4):
        single = {k: v[i] for k, v in obs.items()}
        assert np.array_equal(policy(single), actions[i])


def test_bad_paths_and_inputs(trained_run, tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        nsr_bullet.load_policy(tmp_path / "no_such_run")
    assert "no_such_run" in str(e.value) and "\n" not in str(e.value)
    broken = tmp_path / "broken.ckpt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(RuntimeError) as e:
        nsr_bullet.load_policy(broken)  # no config.yaml beside it
    assert str(tmp_path) in str(e.value) and "\n" not in str(e.value)
    # A checkpoint that is not one, in a run folder.
    import shutil
    run = tmp_path / "run"
    shutil.copytree(trained_run, run)
    (run / "checkpoint.ckpt").write_bytes(b"not a checkpoint")
    with pytest.raises(RuntimeError) as e:
        nsr_bullet.load_policy(run)
    assert "checkpoint.ckpt" in str(e.value) and "\n" not in str(e.value)
    policy = nsr_bullet.load_policy(trained_run)
    with pytest.raises(ValueError, match="expected"):
        policy({"observation": np.zeros(25), "desired_goal": np.zeros(3)})
    with pytest.raises(ValueError, match="non-finite"):
        policy({"observation": np.full(10, np.nan), "desired_goal": np.zeros(3)})


def test_evaluate_stops_a_reset_rejection_no_goal_clears(trained_run):
    """A rejection distance beyond every goal of the task: evaluate raises the error that
    training and `nsr eval` give, after their bounded number of resets, instead of looping."""
    policy = nsr_bullet.load_policy(trained_run)

    class FarRejection:  # the trained policy with a rejection no Reach goal can clear
        task = policy.task
        reset_rejection = 10.0

        def __call__(self, obs):
            return policy(obs)

    with pytest.raises(RuntimeError) as e:
        nsr_bullet.evaluate(FarRejection(), episodes=1)
    message = str(e.value)
    assert message.startswith(f"reset rejection: {nsr_bullet._core.MAX_RESETS_PER_EPISODE} resets")
    assert "10.000000 m" in message and "\n" not in message
