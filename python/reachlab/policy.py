"""Scoring a learned policy on seeds it never trained on."""
from .env import ReachlabEnv

#: The first held-out seed of the learning examples (training draws from 0 on).
HELD_OUT = 1_000_000


def success_rate(policy, task="reach", episodes=100, seed=HELD_OUT, **env_kwargs):
    """The fraction of `episodes` episodes of `task` (a `ReachlabEnv` with `env_kwargs`,
    episode k from seed `seed + k`) that `policy` ends in success; `policy(obs)` returns
    the action for an observation."""
    env = ReachlabEnv(task, **env_kwargs)
    wins = 0
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            if terminated or truncated:
                wins += info["success"]
                break
    env.close()
    return wins / episodes
