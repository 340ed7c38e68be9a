"""`ReachlabEnv`: one reachlab task as a Gymnasium 1.x environment."""
import json

import gymnasium
import numpy as np

from ._native import NativeEnv


def env_id(task):
    """The Gymnasium id of a task: `obstacle_wall` → `reachlab/ObstacleWall-v0`."""
    return "reachlab/" + "".join(part.capitalize() for part in task.split("_")) + "-v0"


def native_params(params):
    """A controller's parameters for the Rust side: name → the value as JSON text
    (`{"lambda": 0.08, "active_set": False}` → `{"lambda": "0.08", "active_set":
    "false"}`), which the controller's typed parameters check."""
    return None if params is None else {str(k): json.dumps(v) for k, v in dict(params).items()}


class ReachlabEnv(gymnasium.Env):
    """A reachlab task (the Rust `TaskEnv`) with Gymnasium's API.

    Observation: float32 q, q̇, the hand's position and orientation, then the task's own
    entries (`observation_names` says each, with its unit). Action: float32 in [-1, 1];
    entries outside are clipped and counted in `info["clipped"]`, a wrong shape or a NaN
    raises `ValueError`. `terminated` when the task ends (success or failure),
    `truncated` at its time limit. `info`: the reward terms by name, `success`,
    `clipped`, `clipped_total`, `acceleration_limited`, `chatter_stop` (True at the step
    a chatter stop refused, with `chatter_stop=True`), `time_s`, the executing
    controller's `status`, and at a reset the `seed` used when it reseeded.

    `controller_params` sets parameters of the controller that the `hand_velocity` and
    `residual` modes run (`{"lambda": 0.08}`; `reachlab list` names them with units),
    through the same typed parameters as `--param`; a wrong name or value raises
    `ValueError`. `record_dir` records every episode there, as Foxglove MCAP files or,
    with `record_format="ros2"`, as ROS 2 bags.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, task, robot="humanoid", action="joint_velocity", dt=0.02, substeps=1, record_dir=None,
                 acceleration_limits=True, render_mode=None, chatter_stop=False, controller_params=None,
                 record_format="foxglove"):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: reachlab renders 'rgb_array' (or None)")
        self._kwargs = dict(task=task, robot=robot, action=action, dt=dt, substeps=substeps,
                            record_dir=None if record_dir is None else str(record_dir), record_format=record_format,
                            acceleration_limits=acceleration_limits, chatter_stop=chatter_stop,
                            controller_params=None if controller_params is None else dict(controller_params))
        self._native = NativeEnv(**dict(self._kwargs, controller_params=native_params(controller_params)))
        self.render_mode = render_mode
        self.task = task
        obs_low, obs_high, act_low, act_high = self._native.spaces()
        self.observation_space = gymnasium.spaces.Box(obs_low, obs_high, dtype=np.float32)
        self.action_space = gymnasium.spaces.Box(act_low, act_high, dtype=np.float32)
        self.observation_names = self._native.observation_names()
        self.max_episode_steps = self._native.max_episode_steps()
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._native.control_dt()))

    def reset(self, *, seed=None, options=None):
        """Starts an episode. `options` may fix `target` (3 floats, m, world) and
        `start_posture` (one float per joint, model order) instead of drawing them."""
        super().reset(seed=seed)
        options = dict(options or {})
        target = options.pop("target", None)
        start = options.pop("start_posture", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; valid: ['start_posture', 'target']")
        return self._native.reset(
            seed=seed,
            target=None if target is None else [float(x) for x in target],
            start_posture=None if start is None else [float(x) for x in start],
        )

    def step(self, action):
        a = np.ascontiguousarray(action, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action of shape {a.shape}; expected {self.action_space.shape} (float32 in [-1, 1])")
        return self._native.step(a)

    def render(self):
        """The state as an RGB array (rows × columns × 3, uint8): the robot and the scene
        from the front, the right side and above."""
        if self.render_mode == "rgb_array":
            return self._native.render()
        return None

    def close(self):
        self._native.close()

    # Pickling (SubprocVecEnv, Ray workers): the config and where the stream of episodes
    # stands, so the copy's next resets without a seed draw what the original's would.
    def __getstate__(self):
        return {"kwargs": self._kwargs, "render_mode": self.render_mode, "stream": self._native.stream()}

    def __setstate__(self, state):
        self.__init__(**state["kwargs"], render_mode=state["render_mode"])
        self._native.set_stream(*state["stream"])
