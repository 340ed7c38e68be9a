"""Stable-Baselines3: its checker on every env and action mode, the native SB3 VecEnv
against SB3's own DummyVecEnv on the same seeds, and PPO learning from it (a short run;
the learning itself is checked by .ci/run with python/examples/sb3_ppo_reach.py)."""
import gymnasium
import numpy as np
import pytest

import reachlab

sb3 = pytest.importorskip("stable_baselines3", reason="stable-baselines3 (and torch) are not installed")
from stable_baselines3.common.env_checker import check_env  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from reachlab.sb3 import ReachlabSB3VecEnv  # noqa: E402

MODES = ["joint_velocity", "hand_velocity", "residual"]


@pytest.mark.parametrize("env_id", reachlab.ids())
@pytest.mark.parametrize("mode", MODES)
def test_sb3s_checker_passes_on_every_env_and_action_mode(env_id, mode):
    # It raises on what breaks SB3, and warns on advice (an unbounded observation space:
    # the joint velocities and some task entries are).
    check_env(gymnasium.make(env_id, action=mode).unwrapped, warn=True)


def _strip(info):
    return {k: v for k, v in info.items() if k != "is_success"}


@pytest.mark.parametrize("task", ["reach", "obstacle_wall"])
def test_the_native_sb3_vec_env_steps_as_dummy_vec_env(task):
    n = 3
    native = ReachlabSB3VecEnv(task, n, substeps=4)
    dummy = DummyVecEnv([lambda: reachlab.ReachlabEnv(task, substeps=4) for _ in range(n)])
    native.seed(21)
    dummy.seed(21)
    np.testing.assert_array_equal(native.reset(), dummy.reset())
    assert native.reset_infos == dummy.reset_infos
    rng = np.random.default_rng(0)
    dones = 0
    for _ in range(native.get_attr("max_episode_steps")[0] + 5):
        actions = rng.uniform(-1.5, 1.5, (n, *native.action_space.shape)).astype(np.float32)
        a = native.step(actions)
        b = dummy.step(actions)
        for x, y in zip(a[:3], b[:3]):
            assert x.dtype == y.dtype
            np.testing.assert_array_equal(x, y)
        for i, (x, y) in enumerate(zip(a[3], b[3])):
            if "terminal_observation" in y:
                np.testing.assert_array_equal(x.pop("terminal_observation"), y.pop("terminal_observation"))
                assert x["is_success"] == x["success"]
            assert _strip(x) == y, i
        dones += int(a[2].sum())
    assert dones >= n


def test_ppo_trains_on_it_for_a_few_updates():
    from stable_baselines3 import PPO

    env = ReachlabSB3VecEnv("reach", 4)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=512)
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (4, 13) and np.isfinite(action).all()
