"""PPO (Stable-Baselines3) learns `reach` with joint-velocity actions on the native vector
env, then is scored on held-out seeds it never trained on.

    pip install "./python[sb3]"
    python python/examples/sb3_ppo_reach.py                      # the full run
    python python/examples/sb3_ppo_reach.py --timesteps 20000    # a smoke run

Prints the success rate on the held-out seeds and the wall time; exits 1 if the success
rate is below --min-success. Observations and rewards are normalised (SB3's
VecNormalize); the policy is scored deterministically on `reachlab/Reach-v0` from seeds
1,000,000 on (training draws its episodes from seed --seed on). Under the acceleration
limits (the default) the full run (1M steps) reached 97 % in 405 s on a 2-core machine
(92 % with torch 2.16.0), 500k steps 78 % in 186 s (21 % with torch 2.16.0; without the
limits: 100 % and, at 250k steps, 69 %).
"""
import argparse
import sys
import time

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from reachlab.policy import success_rate
from reachlab.sb3 import ReachlabSB3VecEnv

def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--timesteps", type=int, default=1_000_000)
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--min-success", type=float, default=0.0, help="exit 1 below this held-out success rate")
    p.add_argument("--save", help="write the policy (and the normaliser beside it) here")
    a = p.parse_args()
    torch.set_num_threads(1)  # one core for the learner, the others for the envs
    env = VecMonitor(ReachlabSB3VecEnv("reach", a.envs, threads=None), info_keywords=("is_success",))
    env.seed(a.seed)
    env = VecNormalize(env, gamma=0.99)
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=512, n_epochs=10, learning_rate=3e-4, gamma=0.99,
                gae_lambda=0.95, clip_range=0.2, ent_coef=0.0, seed=a.seed, device="cpu", verbose=0,
                policy_kwargs=dict(net_arch=[256, 256], log_std_init=-1.0))
    started = time.monotonic()
    model.learn(total_timesteps=a.timesteps)
    train_s = time.monotonic() - started
    env.training = False
    rate = success_rate(lambda obs: model.predict(env.normalize_obs(obs[None]), deterministic=True)[0][0],
                        "reach", a.eval_episodes)
    print(f"PPO on reach: {a.timesteps} steps on {a.envs} envs in {train_s:.0f} s "
          f"({a.timesteps / train_s:.0f} steps/s); success on {a.eval_episodes} held-out seeds: {100 * rate:.0f} %")
    if a.save:
        model.save(a.save)
        env.save(a.save + ".vecnormalize.pkl")
    return 0 if rate >= a.min_success else 1


if __name__ == "__main__":
    sys.exit(main())
