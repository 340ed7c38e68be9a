"""The Gymnasium envs: registration, Gymnasium's own checker on every env and action
mode, seeding, errors as Python exceptions, and pickling."""
import pickle

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import reachlab

MODES = ["joint_velocity", "hand_velocity", "residual"]


def test_every_task_is_registered_under_its_camel_case_id():
    assert reachlab.env_id("obstacle_wall") == "reachlab/ObstacleWall-v0"
    assert len(reachlab.ids()) == len(reachlab.tasks()) >= 14
    for env_id in reachlab.ids():
        assert env_id in gymnasium.registry


@pytest.mark.parametrize("env_id", reachlab.ids())
@pytest.mark.parametrize("mode", MODES)
def test_gymnasiums_checker_passes_on_every_env_and_action_mode(env_id, mode):
    env = gymnasium.make(env_id, action=mode, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


def test_spaces_are_float32_boxes_and_steps_give_the_five_tuple():
    env = gymnasium.make("reachlab/Reach-v0")
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32
    assert env.action_space.shape == (13,) and np.all(env.action_space.low == -1)
    obs, info = env.reset(seed=42)
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape and info["seed"] == 42
    assert set(info["reward_terms"]) == {"distance", "control_effort", "success"}
    obs, reward, terminated, truncated, info = env.step(np.full(13, 2.0, dtype=np.float32))
    assert isinstance(reward, float) and not terminated and not truncated
    assert info["clipped"] == 13 and info["time_s"] == pytest.approx(0.02)
    assert abs(reward - sum(info["reward_terms"].values())) < 1e-9


def test_the_same_seed_gives_the_same_episode_and_another_seed_another():
    env = gymnasium.make("reachlab/ObstacleWall-v0")
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    c, _ = env.reset(seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_bad_actions_and_names_raise_value_errors_with_reachlabs_message():
    env = gymnasium.make("reachlab/Reach-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match="NaN|finite"):
        env.step(np.full(13, np.nan, dtype=np.float32))
    with pytest.raises(ValueError, match="unknown task"):
        reachlab.ReachlabEnv("reech")
    with pytest.raises(ValueError, match="action mode"):
        reachlab.ReachlabEnv("reach", action="torque")
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"goal": [0, 0, 0]})


def test_a_step_after_the_episode_ended_is_a_runtime_error():
    env = reachlab.ReachlabEnv("reach")
    env.reset(seed=0)
    for _ in range(env.max_episode_steps):
        *_, terminated, truncated, _ = env.step(np.zeros(13, dtype=np.float32))
        if terminated or truncated:
            break
    with pytest.raises(RuntimeError, match="no episode is running"):
        env.step(np.zeros(13, dtype=np.float32))


def test_chattering_actions_run_unless_the_chatter_stop_is_asked_for():
    # Every joint back and forth: each change after the first reverses the last one, so
    # with the stop the fifth action (the fourth reversal in a second) ends the episode.
    for stop, steps in [(False, 20), (True, 5)]:
        env = gymnasium.make("reachlab/Reach-v0", chatter_stop=stop)
        env.reset(seed=0)
        for k in range(20):
            action = np.full(13, 0.2 if k % 2 == 0 else -0.2, dtype=np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            assert info["chatter_stop"] == (stop and terminated), (stop, k)
            if terminated:
                break
        assert k + 1 == steps, (stop, k)
        if stop:
            assert terminated and reward == 0.0 and not info["success"]
        env.close()


def test_a_pickled_env_resets_and_steps_exactly_as_the_original():
    env = gymnasium.make("reachlab/Push-v0", action="hand_velocity")
    env.reset(seed=11)
    env.reset()
    copy = pickle.loads(pickle.dumps(env))
    rng = np.random.default_rng(0)
    for _ in range(2):
        a, b = env.reset()[0], copy.reset()[0]
        assert np.array_equal(a, b)
        for _ in range(20):
            action = rng.uniform(-1, 1, 3).astype(np.float32)
            sa, sb = env.step(action), copy.step(action)
            assert np.array_equal(sa[0], sb[0]) and sa[1:4] == sb[1:4]


def test_render_gives_an_rgb_array_and_reset_options_fix_the_target():
    env = gymnasium.make("reachlab/Reach-v0", render_mode="rgb_array")
    obs, _ = env.reset(seed=1, options={"target": [0.45, -0.25, 0.95]})
    picture = env.render()
    assert picture.dtype == np.uint8 and picture.ndim == 3 and picture.shape[2] == 3
    names = env.unwrapped.observation_names
    assert names[:1] == ["q.torso_yaw_rad"] and len(names) == obs.shape[0]


@pytest.mark.parametrize("make", ["gymnasium.make('reachlab/Reach-v0')",
                                  "gymnasium.make_vec('reachlab/Reach-v0', num_envs=4, "
                                  "vectorization_mode='vector_entry_point')"])
def test_ctrl_c_in_a_long_step_loop_raises_keyboard_interrupt_within_a_second(make):
    import signal
    import subprocess
    import sys
    import time

    code = f"""
import gymnasium, numpy as np, reachlab
env = {make}
env.reset(seed=0)
a = np.zeros(env.action_space.shape, np.float32)
print("stepping", flush=True)
try:
    while True:
        _, _, terminated, truncated, _ = env.step(a)
        if np.any(terminated | truncated) and not hasattr(env, "num_envs"):
            env.reset()
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    raise
"""
    # Python raises KeyboardInterrupt only where SIGINT is not ignored, and a runner's
    # background job ignores it: the child gets the default disposition back.
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert p.stdout.readline().strip() == "stepping"
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    t = time.monotonic()
    out, err = p.communicate(timeout=10)
    assert time.monotonic() - t < 1.0
    assert "KeyboardInterrupt" in out and "KeyboardInterrupt" in err and p.returncode != 0


def test_an_mjcf_robot_runs_in_the_env_and_passes_gymnasiums_checker():
    """reachlab's MJCF test model (tests/fixtures/mjcf), read by MuJoCo's rules: its four
    joints are the action, its keyframe the rest posture."""
    import os
    model = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "fixtures", "mjcf", "features.xml")
    env = gymnasium.make("reachlab/Track-v0", robot=os.path.abspath(model))
    check_env(env.unwrapped)
    assert env.action_space.shape == (4,)
    obs, _ = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert np.isfinite(reward) and obs.dtype == np.float32
    env.close()


def test_controller_params_set_the_modes_controller_and_bad_ones_raise():
    def rollout(**kwargs):
        env = reachlab.ReachlabEnv("reach", action="residual", **kwargs)
        env.reset(seed=3)
        for _ in range(10):
            obs, *_ = env.step(np.zeros(13, dtype=np.float32))
        return env, obs

    default, obs_default = rollout()
    damped, obs_damped = rollout(controller_params={"lambda": 0.5, "gain": 2})
    assert not np.array_equal(obs_default, obs_damped), "the residual's dls ignored its parameters"
    # A pickled env keeps them.
    clone = pickle.loads(pickle.dumps(damped))
    assert clone._kwargs["controller_params"] == {"lambda": 0.5, "gain": 2}
    with pytest.raises(ValueError, match="unknown parameter 'lamda'.*lambda"):
        reachlab.ReachlabEnv("reach", action="residual", controller_params={"lamda": 0.1})
    with pytest.raises(ValueError, match="parameter 'gain' = true"):
        reachlab.ReachlabEnv("reach", action="hand_velocity", controller_params={"gain": True})
    with pytest.raises(ValueError, match="runs no controller"):
        reachlab.ReachlabEnv("reach", controller_params={"lambda": 0.1})
    vec = reachlab.ReachlabVectorEnv("reach", 2, action="residual", controller_params={"lambda": 0.5, "gain": 2},
                                     threads=0)
    obs, _ = vec.reset(seed=3)
    for _ in range(10):
        obs, *_ = vec.step(np.zeros((2, 13), dtype=np.float32))
    assert np.array_equal(obs[0], obs_damped)
    for env in (default, damped, clone, vec):
        env.close()


def test_record_format_ros2_writes_a_bag_per_episode(tmp_path):
    env = reachlab.ReachlabEnv("reach", action="hand_velocity", record_dir=tmp_path, record_format="ros2")
    env.reset(seed=5)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(3, dtype=np.float32))
        done = terminated or truncated
    env.close()
    bag = tmp_path / "reach_hand_velocity_ep0"
    assert (bag / "metadata.yaml").is_file() and not (tmp_path / "reach_hand_velocity_ep0.mcap").exists()
    with pytest.raises(ValueError, match="unknown recording format 'ros1'.*foxglove, ros2"):
        reachlab.ReachlabEnv("reach", record_dir=tmp_path, record_format="ros1")
    rosbags = pytest.importorskip("rosbags.highlevel")
    from rosbags.typesys import Stores, get_typestore
    with rosbags.AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        topics = {c.topic for c in reader.connections}
        assert {"/joint_states", "/tf", "/tf_static", "/robot_description", "/clock"} <= topics
        states = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                  if c.topic == "/joint_states"]
    assert len(states) > 1 and len(states[0].position) == 13
