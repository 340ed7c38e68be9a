"""reachlab: IK-driven reaching in Rapier, from Python.

Importing registers every task as a Gymnasium env, `reachlab/<Task>-v0` (`reach` is
`reachlab/Reach-v0`, `obstacle_wall` is `reachlab/ObstacleWall-v0`):

    import gymnasium as gym
    import reachlab

    env = gym.make("reachlab/Reach-v0", action="joint_velocity", robot="humanoid")
    obs, info = env.reset(seed=42)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

kwargs: `robot` (`humanoid`, `panda`, `ur5`, a URDF or a robot profile), `action`
(`joint_velocity`, `hand_velocity`, `residual`), `dt` and `substeps` (the control
period is their product, s), `record_dir` (every episode to MCAP there),
`acceleration_limits`, `render_mode` (`"rgb_array"`).
"""
import gymnasium

from ._native import __version__, tasks
from .env import ReachlabEnv, env_id

__all__ = ["ReachlabEnv", "env_id", "ids", "tasks", "__version__"]


def ids():
    """Every registered Gymnasium id, in the order of `tasks()`."""
    return [env_id(t) for t in tasks()]


for _task in tasks():
    if env_id(_task) not in gymnasium.registry:
        gymnasium.register(id=env_id(_task), entry_point="reachlab.env:ReachlabEnv", kwargs={"task": _task})
