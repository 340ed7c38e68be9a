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
`acceleration_limits`, `chatter_stop` (default False: an action is executed however it
chatters; True ends the episode, `terminated` with reward 0, at the first action that
would reverse a joint's command more than 3 times in a second), `render_mode`
(`"rgb_array"`).

`gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")` gives the
native vector env (`ReachlabVectorEnv`): the N envs stepped in parallel in Rust, with
`autoreset_mode=` any of Gymnasium's three modes and `threads=` the worker threads.
"""
import gymnasium

from ._native import __version__, tasks
from .env import ReachlabEnv, env_id
from .evaluation import Evaluation, evaluate as eval  # noqa: A004 (the issue's and the CLI's name)
from .vector import ReachlabVectorEnv

__all__ = ["Evaluation", "ReachlabEnv", "ReachlabVectorEnv", "env_id", "eval", "ids", "tasks", "__version__"]


def ids():
    """Every registered Gymnasium id, in the order of `tasks()`."""
    return [env_id(t) for t in tasks()]


for _task in tasks():
    if env_id(_task) not in gymnasium.registry:
        gymnasium.register(id=env_id(_task), entry_point="reachlab.env:ReachlabEnv",
                           vector_entry_point="reachlab.vector:ReachlabVectorEnv", kwargs={"task": _task})
