"""`ReachlabSB3VecEnv`: the native vector env as a Stable-Baselines3 `VecEnv`, with SB3's
own conventions: a finished env resets within the step that ended it, its final
observation in `infos[i]["terminal_observation"]`, `infos[i]["TimeLimit.truncated"]` for
a time limit, `infos[i]["is_success"]` at the end of an episode (what SB3's `Monitor` and
`EvalCallback` read). Needs `stable-baselines3` (`pip install ./python[sb3]`).

    from stable_baselines3 import PPO
    from reachlab.sb3 import ReachlabSB3VecEnv

    env = ReachlabSB3VecEnv("reach", num_envs=8)
    PPO("MlpPolicy", env).learn(100_000)
"""
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .vector import ReachlabVectorEnv


class ReachlabSB3VecEnv(VecEnv):
    """`num_envs` envs of `task` stepped in parallel in Rust (keyword arguments as
    `ReachlabVectorEnv`'s). Steps, observations, rewards, dones and infos are those of
    SB3's `DummyVecEnv` over `ReachlabEnv`s on the same seeds (`seed(s)` gives env i the
    seed s + i at the next `reset()`)."""

    def __init__(self, task, num_envs, **kwargs):
        self.vector = ReachlabVectorEnv(task, num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
        super().__init__(num_envs, self.vector.single_observation_space, self.vector.single_action_space)
        self.render_mode = self.vector.render_mode
        self.metadata = self.vector.metadata
        self._actions = None

    def reset(self):
        seeds = None if all(s is None for s in self._seeds) else self._seeds
        obs, info = self.vector.reset(seed=seeds)
        self.reset_infos = [_one(info, i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions):
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.vector.step(self._actions)
        dones = terminated | truncated
        infos = []
        for i in range(self.num_envs):
            if dones[i]:
                # The step's own info; the top level of `info` is the next episode's reset.
                one = _one(info["final_info"], i)
                one["terminal_observation"] = info["final_obs"][i]
                one["is_success"] = one["success"]
                self.reset_infos[i] = _one(info, i)
            else:
                one = _one(info, i)
            one["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos.append(one)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self):
        self.vector.close()

    def get_images(self):
        return list(self.vector.render() or [None] * self.num_envs)

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.vector, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        raise AttributeError(f"the envs of a ReachlabSB3VecEnv are in Rust; '{attr_name}' cannot be set on them")

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        raise AttributeError(f"the envs of a ReachlabSB3VecEnv are in Rust; they have no method '{method_name}'")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]


def _one(info, i):
    """Env i's info out of a Gymnasium vector info: the keys whose mask marks env i,
    without `final_info` and `final_obs` (which the caller reads)."""
    out = {}
    for key, value in info.items():
        if key.startswith("_") or key in ("final_info", "final_obs") or not info["_" + key][i]:
            continue
        out[key] = _one(value, i) if isinstance(value, dict) else _item(value[i])
    return out


def _item(x):
    return x.item() if isinstance(x, np.generic) else x
