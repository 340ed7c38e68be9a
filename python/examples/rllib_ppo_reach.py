"""RLlib PPO learns `reach` (joint-velocity actions) with 2 EnvRunners on a Ray cluster,
then is scored on held-out seeds.

    pip install "./python[rllib]"
    ray start --head --num-cpus 3                                  # a cluster on this machine
    python python/examples/rllib_ppo_reach.py --address auto       # connects to it
    python python/examples/rllib_ppo_reach.py --iterations 2       # a smoke run (own cluster)
    ray stop

Each EnvRunner (a Ray actor) builds its own `ReachlabEnv`s from the registered creator;
the learner runs in this process. Prints each iteration's mean episode return, then the
success rate of the deterministic policy (the action distribution's mean) on fresh
episodes from seeds 1,000,000 on, and the wall time. The full run (400 iterations,
820k steps) reached 98 % in 556 s on a 2-core machine with two `ray start` nodes.
"""
import argparse
import sys
import time

import numpy as np
import ray
import torch
from ray.rllib.algorithms.ppo import PPOConfig
from ray.tune.registry import register_env

import reachlab
from reachlab.policy import success_rate

def deterministic(module, act_dim):
    """The policy's action for one observation: its Gaussian's mean, clipped."""
    def act(obs):
        with torch.no_grad():
            out = module.forward_inference({"obs": torch.from_numpy(obs[None])})
        return np.clip(out["action_dist_inputs"][0, :act_dim].numpy(), -1, 1).astype(np.float32)
    return act


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--address", help="the Ray cluster's ('auto': the one `ray start` started here); "
                                     "without it, a cluster of this process")
    p.add_argument("--iterations", type=int, default=400)
    p.add_argument("--env-runners", type=int, default=2)
    p.add_argument("--envs-per-runner", type=int, default=4)
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--min-success", type=float, default=0.0, help="exit 1 below this held-out success rate")
    a = p.parse_args()
    ray.init(address=a.address, log_to_driver=False, **({} if a.address else {"num_cpus": a.env_runners + 1}))
    register_env("reachlab-reach", lambda cfg: reachlab.ReachlabEnv("reach", **cfg))
    config = (
        PPOConfig()
        .environment("reachlab-reach", env_config={})
        .env_runners(num_env_runners=a.env_runners, num_envs_per_env_runner=a.envs_per_runner,
                     rollout_fragment_length=256)
        .training(train_batch_size_per_learner=a.env_runners * a.envs_per_runner * 256, minibatch_size=512,
                  num_epochs=10, lr=3e-4, gamma=0.99, lambda_=0.95, clip_param=0.2, entropy_coeff=0.0)
        .rl_module(model_config={"fcnet_hiddens": [256, 256]})
        .debugging(seed=0)
    )
    algo = config.build_algo()
    started = time.monotonic()
    steps = 0
    for i in range(a.iterations):
        result = algo.train()
        runners = result["env_runners"]
        steps = int(result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime", steps)))
        print(f"iteration {i + 1}: mean return {runners.get('episode_return_mean', float('nan')):.1f}, "
              f"{steps} env steps", flush=True)
    train_s = time.monotonic() - started
    act_dim = reachlab.ReachlabEnv("reach").action_space.shape[0]
    rate = success_rate(deterministic(algo.get_module(), act_dim), "reach", a.eval_episodes)
    print(f"RLlib PPO on reach, {a.env_runners} EnvRunners × {a.envs_per_runner} envs: {steps} steps in "
          f"{train_s:.0f} s; success on {a.eval_episodes} held-out seeds: {100 * rate:.0f} %")
    algo.stop()
    ray.shutdown()
    return 0 if rate >= a.min_success else 1


if __name__ == "__main__":
    sys.exit(main())
