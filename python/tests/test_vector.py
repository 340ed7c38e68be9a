"""The native vector env against Gymnasium's own SyncVectorEnv over ReachlabEnvs on the
same seeds and actions: observations, rewards, flags and infos equal, in all three
autoreset modes, reset_mask included."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import reachlab

MODES = [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED]


def pair(task, n, mode, **kwargs):
    native = gym.make_vec(reachlab.env_id(task), num_envs=n, vectorization_mode="vector_entry_point",
                          autoreset_mode=mode, **kwargs)
    sync = gym.make_vec(reachlab.env_id(task), num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": mode}, **kwargs)
    return native, sync


def assert_same(a, b):
    """Equal values, dtypes and keys, recursively (object arrays element by element)."""
    if isinstance(a, dict):
        assert sorted(a) == sorted(b)
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert b.dtype == object and a.shape == b.shape
        for x, y in zip(a, b):
            assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype, (a.dtype, b.dtype)
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


def assert_steps_equal(native, sync, steps, seed):
    rng = np.random.default_rng(seed)
    for x, y in zip(native.reset(seed=seed), sync.reset(seed=seed)):
        assert_same(x, y)
    ends = 0
    for _ in range(steps):
        # Large actions, often clipped, so episodes end by success, failure or time.
        actions = rng.uniform(-1.5, 1.5, native.action_space.shape).astype(np.float32)
        a, b = native.step(actions), sync.step(actions)
        for x, y in zip(a, b):
            assert_same(x, y)
        ends += int(np.sum(a[2] | a[3]))
        if native.metadata["autoreset_mode"] == AutoresetMode.DISABLED and (a[2] | a[3]).any():
            mask = a[2] | a[3]
            for x, y in zip(native.reset(options={"reset_mask": mask}), sync.reset(options={"reset_mask": mask})):
                assert_same(x, y)
    return ends


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_native_vector_env_steps_as_sync_vector_env(mode):
    # Past the time limit, so that every env autoresets within the test.
    native, sync = pair("reach", 3, mode)
    assert native.metadata["autoreset_mode"] == mode
    assert native.observation_space == sync.observation_space
    assert native.action_space == sync.action_space
    ends = assert_steps_equal(native, sync, native.unwrapped.max_episode_steps + 30, seed=5)
    assert ends >= 3, "every env ended an episode within the test"


def test_episodes_that_end_apart_reset_alike():
    # A task whose episodes end at different steps (terminations before the time
    # limit), in each autoreset mode.
    for mode in MODES:
        native, sync = pair("obstacle_wall", 4, mode, substeps=4)
        assert_steps_equal(native, sync, native.unwrapped.max_episode_steps + 10, seed=11)


def test_reset_mask_resets_only_those_envs_and_seeds_them_alike():
    native, sync = pair("reach", 3, AutoresetMode.DISABLED)
    native.reset(seed=1), sync.reset(seed=1)
    actions = np.full(native.action_space.shape, 0.3, np.float32)
    for _ in range(5):
        native.step(actions), sync.step(actions)
    mask = np.array([False, True, False])
    a = native.reset(seed=7, options={"reset_mask": mask})
    b = sync.reset(seed=7, options={"reset_mask": mask})
    for x, y in zip(a, b):
        assert_same(x, y)
    assert a[1]["_seed"].tolist() == [False, True, False] and a[1]["seed"][1] == 8


def test_a_list_of_seeds_seeds_each_env():
    native, sync = pair("reach", 2, AutoresetMode.NEXT_STEP)
    for x, y in zip(native.reset(seed=[3, 9]), sync.reset(seed=[3, 9])):
        assert_same(x, y)


def test_bad_input_is_a_value_error_with_what_is_valid():
    env = gym.make_vec("reachlab/Reach-v0", num_envs=2, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(3, 13\); expected \(2, 13\)"):
        env.step(np.zeros((3, 13), np.float32))
    bad = np.zeros(env.action_space.shape, np.float32)
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="finite"):
        env.step(bad)
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.array([1, 0])})
    with pytest.raises(ValueError, match="at least one"):
        env.reset(options={"reset_mask": np.zeros(2, np.bool_)})
    with pytest.raises(ValueError, match="autoreset_mode"):
        gym.make_vec("reachlab/Reach-v0", num_envs=2, vectorization_mode="vector_entry_point",
                     autoreset_mode="Sometimes")
    with pytest.raises(ValueError, match="at least one env"):
        reachlab.ReachlabVectorEnv("reach", 0)


def test_disabled_autoreset_refuses_to_step_a_finished_env():
    env = gym.make_vec("reachlab/Reach-v0", num_envs=2, vectorization_mode="vector_entry_point",
                       autoreset_mode=AutoresetMode.DISABLED)
    env.reset(seed=0)
    actions = np.zeros(env.action_space.shape, np.float32)
    for _ in range(env.unwrapped.max_episode_steps):
        *_, truncated, _ = env.step(actions)
    assert truncated.all()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(actions)


def test_threads_do_not_change_the_results():
    one = reachlab.ReachlabVectorEnv("reach", 4, threads=0)
    many = reachlab.ReachlabVectorEnv("reach", 4, threads=3)
    a, _ = one.reset(seed=2)
    b, _ = many.reset(seed=2)
    np.testing.assert_array_equal(a, b)
    actions = np.full(one.action_space.shape, -0.4, np.float32)
    for _ in range(20):
        np.testing.assert_array_equal(one.step(actions)[0], many.step(actions)[0])


def test_render_gives_one_picture_per_env_and_close_ends_it():
    env = reachlab.ReachlabVectorEnv("reach", 2, render_mode="rgb_array")
    env.reset(seed=0)
    frames = env.render()
    assert len(frames) == 2 and frames[0].ndim == 3 and frames[0].dtype == np.uint8
    env.close()
    with pytest.raises(RuntimeError):
        env.step(np.zeros(env.action_space.shape, np.float32))


def test_seeds_drawn_from_entropy_fit_the_int64_that_vector_infos_batch_them_in():
    # Gymnasium's SyncVectorEnv batches an int info["seed"] as int64: a seed ≥ 2⁶³ would
    # overflow there, and each of 16 envs would draw one half the time.
    for mode in ["sync", "vector_entry_point"]:
        env = gym.make_vec("reachlab/Reach-v0", num_envs=16, vectorization_mode=mode)
        _, info = env.reset()
        assert info["seed"].dtype == np.int64 and info["_seed"].all() and (info["seed"] >= 0).all()
