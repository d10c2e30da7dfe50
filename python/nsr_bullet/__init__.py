"""nsr_bullet: the Fetch manipulation tasks of nsr-bullet (Bullet physics, MuJoCo's semantics)
as Gymnasium environments, a threaded vector env, and the policies trained by `nsr train`.

    import nsr_bullet
    env = nsr_bullet.FetchEnv("FetchPush", render_mode="rgb_array")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

With the gymnasium package installed, the environments are registered as
"nsr_bullet/FetchPush-v0" and so on (gymnasium.make). Without it, the same classes and methods
work on their own. docs/python.md says more.
"""

from nsr_bullet.envs import TASK_IDS, FetchEnv
from nsr_bullet.policy import Policy, evaluate, load_policy
from nsr_bullet.registration import register_environments
from nsr_bullet.vector import VectorEnv

__all__ = ["TASK_IDS", "FetchEnv", "VectorEnv", "Policy", "load_policy", "evaluate"]

register_environments()
