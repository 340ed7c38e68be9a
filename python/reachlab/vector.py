"""`ReachlabVectorEnv`: N envs of one task on the Rust vector env's threads, as a
Gymnasium 1.x `VectorEnv` (what `gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")` builds)."""
import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ._native import NativeVecEnv
from .env import native_params


class ReachlabVectorEnv(gymnasium.vector.VectorEnv):
    """`num_envs` envs of `task`, stepped in parallel in Rust with the GIL released.

    Keyword arguments are `ReachlabEnv`'s (env i records into `record_dir/envI`), plus
    `autoreset_mode` (a `gymnasium.vector.AutoresetMode`, default `NEXT_STEP`) and
    `threads`, the worker threads besides the caller's (default: cores − 1; 0 steps every
    env on the caller's thread). Steps, resets, observations, rewards, flags and infos
    are those of Gymnasium's `SyncVectorEnv` over `ReachlabEnv`s on the same seeds, in
    all three autoreset modes, `reset(options={"reset_mask": m})` included. Each step
    returns one new `[N × obs]` float32 array; one Python thread at a time may use it.
    """

    def __init__(self, task, num_envs, robot="humanoid", action="joint_velocity", dt=0.02, substeps=1,
                 record_dir=None, acceleration_limits=True, autoreset_mode=AutoresetMode.NEXT_STEP, threads=None,
                 render_mode=None, chatter_stop=False, controller_params=None, record_format="foxglove"):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: reachlab renders 'rgb_array' (or None)")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(f"autoreset_mode {autoreset_mode!r}; valid: {[m.value for m in AutoresetMode]}") from None
        self._native = NativeVecEnv(task, num_envs, robot=robot, action=action, dt=dt, substeps=substeps,
                                    record_dir=None if record_dir is None else str(record_dir),
                                    record_format=record_format, acceleration_limits=acceleration_limits, chatter_stop=chatter_stop,
                                    controller_params=native_params(controller_params),
                                    autoreset_mode=mode.value,
                                    threads=threads)
        self.num_envs = num_envs
        self.task = task
        self.render_mode = render_mode
        obs_low, obs_high, act_low, act_high = self._native.spaces()
        self.single_observation_space = gymnasium.spaces.Box(obs_low, obs_high, dtype=np.float32)
        self.single_action_space = gymnasium.spaces.Box(act_low, act_high, dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_names = self._native.observation_names()
        self.max_episode_steps = self._native.max_episode_steps()
        self.metadata = {"autoreset_mode": mode, "render_modes": ["rgb_array"],
                         "render_fps": round(1.0 / self._native.control_dt())}
        self._terms = self._native.reward_term_names()

    def reset(self, *, seed=None, options=None):
        """Resets every env, or those where `options["reset_mask"]` (a bool array of
        shape `(num_envs,)`) is true. `seed`: `None`, an int (env i gets seed + i) or one
        seed per env."""
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
            super().reset(seed=int(seed))
        else:
            seeds = [None if s is None else int(s) for s in seed]
            if len(seeds) != n:
                raise ValueError(f"{len(seeds)} seeds for {n} envs; give None, an int or one seed per env")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"unknown vector reset options {sorted(options)}; valid: ['reset_mask']")
        if mask is None:
            mask = np.ones(n, dtype=np.bool_)
        elif not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,):
            raise ValueError(f"options['reset_mask'] must be a bool numpy array of shape ({n},), got {mask!r}")
        elif not mask.any():
            raise ValueError("options['reset_mask'] has no True entry; it must reset at least one env")
        obs, used, blank = self._native.reset(seeds=seeds, mask=[bool(m) for m in mask])
        info = self._info(blank, mask)
        reseeded = np.array([s is not None for s in used])
        if reseeded.any():
            info["seed"] = np.array([s or 0 for s in used], dtype=np.int64)
            info["_seed"] = reseeded
        return obs, info

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ValueError(f"actions of shape {a.shape}; expected {self.action_space.shape} (float32 in [-1, 1])")
        obs, rewards, terminated, truncated, columns, (has_final, final_obs) = self._native.step(a)
        everyone = np.ones(self.num_envs, dtype=np.bool_)
        if not has_final.any():
            return obs, rewards, terminated, truncated, self._info(columns, everyone)
        # SAME_STEP: an env that ended has reset, so the top level has its reset's info
        # and `final_info` the step's.
        info = self._info(_keep(columns, ~has_final), everyone)
        info["final_info"], info["_final_info"] = self._info(columns, has_final), has_final
        info["final_obs"], info["_final_obs"] = np.full(self.num_envs, None, dtype=object), has_final
        for i in np.flatnonzero(has_final):
            info["final_obs"][i] = final_obs[i]
        return obs, rewards, terminated, truncated, info

    def render(self):
        """One RGB array per env (rows × columns × 3, uint8), as `ReachlabEnv.render`."""
        if self.render_mode == "rgb_array":
            return tuple(self._native.render(i) for i in range(self.num_envs))
        return None

    def close_extras(self, **kwargs):
        self._native.close()

    def _info(self, columns, mask):
        """The info of a step (or reset) as Gymnasium batches it, for the envs in `mask`:
        their entries, zero (None where not a number) elsewhere, as `SyncVectorEnv`
        leaves them. `columns` holds one entry per env for each field of the step record
        (the Rust `StepInfo`), `clipped_total` and the `[N × terms]` reward terms."""
        kept = _keep(columns, mask)
        info = {"reward_terms": {}, "_reward_terms": mask}
        for k, name in enumerate(self._terms):
            info["reward_terms"][name], info["reward_terms"]["_" + name] = kept["reward_terms"][:, k], mask
        for key, value in kept.items():
            if key != "reward_terms":
                info[key], info["_" + key] = value, mask
        return info


def _keep(columns, mask):
    """The info columns with every env's entries outside `mask` zero (None in a column
    that is not a numpy array: the controller status)."""
    kept = {}
    for key, column in columns.items():
        if isinstance(column, np.ndarray) and column.dtype != object:
            where = mask if column.ndim == 1 else mask[:, None]
            kept[key] = column if mask.all() else np.where(where, column, np.zeros_like(column))
        else:
            objects = np.full(len(mask), None, dtype=object)
            objects[:] = [v if m else None for v, m in zip(column, mask)]
            kept[key] = objects
    return kept
