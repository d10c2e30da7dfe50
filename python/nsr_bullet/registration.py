"""Registers the eight tasks with gymnasium, when it is importable: gymnasium.make(
"nsr_bullet/FetchPush-v0") and so on (max_episode_steps 50, as Gymnasium-Robotics' ids)."""

from nsr_bullet.envs import TASK_IDS

NAMESPACE = "nsr_bullet"
VERSION = 0


def gymnasium_id(task):
    """The registered id of a task: "nsr_bullet/FetchPush-v0"."""
    return f"{NAMESPACE}/{task}-v{VERSION}"


def register_environments():
    """Registers every task once; does nothing without gymnasium."""
    try:
        import gymnasium
    except ImportError:
        return
    for task in TASK_IDS:
        env_id = gymnasium_id(task)
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point="nsr_bullet.envs:FetchEnv",
                           vector_entry_point="nsr_bullet.vector:VectorEnv",
                           max_episode_steps=50, kwargs={"task": task})
