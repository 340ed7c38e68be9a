#!/usr/bin/env bash
# reachlab from Python beside the anchors, in one run of interleaved rounds:
#   - one env from Python (gym.make, pre-generated actions, reset when done) against
#     Gymnasium's Pusher-v5 (MuJoCo, control period 0.05 s), at Pusher's period and at
#     reachlab's default 0.02 s;
#   - the Python overhead per step: the same env's step from Python against
#     `reachlab bench --env-only` (the Rust env alone);
#   - the native vector env against EnvPool's Pusher-v5 with the same envs and threads
#     (EnvPool's num_threads = our worker threads + the caller's).
# Each round measures every variant once; the table gives each ratio's median round.
# Needs a venv with the package and the anchors' dependencies:
#   pip install ./python "gymnasium[mujoco]" envpool
# and the anchor scripts (../shared/anchors, whose own measurement functions it uses).
set -euo pipefail
cd "$(dirname "$0")/.."
anchors=$(cd "${ANCHORS:-../shared/anchors}" && pwd)
python=${PYTHON:-target/ci-venv/bin/python}
rounds=${ROUNDS:-5}
steps=${STEPS:-4000}
envs=${ENVS:-2,8}
threads=${THREADS:-2}
if ! "$python" -c 'import reachlab, gymnasium, mujoco, envpool' 2> /dev/null; then
  echo "bench/python.sh: $python cannot import reachlab, gymnasium, mujoco and envpool; set PYTHON, or:" >&2
  echo "  $python -m pip install ./python \"gymnasium[mujoco]\" envpool" >&2
  exit 1
fi
cargo build --quiet --release
"$python" - "$anchors" "$rounds" "$steps" "$envs" "$threads" <<'PY'
import json, statistics, subprocess, sys, time

import gymnasium as gym
import numpy as np

anchors, rounds, steps, envs, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], int(sys.argv[5])
sys.path.insert(0, anchors)
from envpool_bench import envpool_rate, gymnasium_rate  # the anchors' own measurements

import reachlab

ns = [int(n) for n in envs.split(",")]


def reachlab_rate(n_steps, **kwargs):
    """As gymnasium_rate: one env, pre-generated actions, reset when done."""
    env = gym.make("reachlab/Reach-v0", **kwargs)
    env.reset(seed=0)
    acts = [env.action_space.sample() for _ in range(n_steps)]
    t = time.perf_counter()
    for a in acts:
        _, _, te, tr, _ = env.step(a)
        if te or tr:
            env.reset()
    return n_steps / (time.perf_counter() - t)


def vector_rate(n, n_steps):
    """As envpool_rate: one step of all n envs per call (next-step autoreset)."""
    env = gym.make_vec("reachlab/Reach-v0", num_envs=n, vectorization_mode="vector_entry_point", dt=0.05,
                       threads=threads - 1)
    env.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1, 1, (n_steps, *env.action_space.shape)).astype(np.float32)
    t = time.perf_counter()
    for a in acts:
        env.step(a)
    return n_steps * n / (time.perf_counter() - t)


def rust_rate():
    """The Rust env alone at the same settings (reachlab bench --env-only)."""
    out = subprocess.run(["target/release/reachlab", "bench", "--env-only", "--json", "--steps", str(steps),
                          "--repeats", "1"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


gymnasium_rate(500), reachlab_rate(500)  # warm-up: imports, first make
rows = []
for r in range(rounds):
    row = {"pusher": gymnasium_rate(steps)}
    row["py_0_05"] = reachlab_rate(steps, dt=0.05)
    row["py_0_02"] = reachlab_rate(steps)
    rust = rust_rate()
    row["rust_0_05"], row["rust_0_02"] = rust["env_steps_per_s_at_0_05_s_split"], rust["env_steps_per_s"]
    for n in ns:
        row[f"envpool_{n}"] = envpool_rate(n, threads, steps)
        row[f"vec_{n}"] = vector_rate(n, steps)
    row["pusher_after"] = gymnasium_rate(steps)
    rows.append(row)
    print(f"round {r}: " + ", ".join(f"{k} {v:.0f}/s" for k, v in row.items()), file=sys.stderr, flush=True)


def med(f):
    return statistics.median(f(row) for row in rows)


pusher = lambda row: (row["pusher"] + row["pusher_after"]) / 2  # noqa: E731
print(f"{rounds} rounds of {steps} steps; medians (env steps/s), ratios per round then the median")
print("| measured | reachlab | anchor | ratio |")
print("|---|---|---|---|")
for key, name in [("py_0_05", "one env from Python, period 0.05 s (dt 0.05 × 1), vs Gymnasium Pusher-v5"),
                  ("py_0_02", "one env from Python, period 0.02 s (default), vs Gymnasium Pusher-v5")]:
    print(f"| {name} | {med(lambda r: r[key]):.0f} | {med(pusher):.0f} | {med(lambda r: r[key] / pusher(r)):.2f}× |")
for key, name in [("rust_0_05", "the Rust env alone (reachlab bench --env-only), period 0.05 s, vs Pusher-v5"),
                  ("rust_0_02", "the Rust env alone, period 0.02 s, vs Pusher-v5")]:
    print(f"| {name} | {med(lambda r: r[key]):.0f} | {med(pusher):.0f} | {med(lambda r: r[key] / pusher(r)):.2f}× |")
for n in ns:
    print(f"| vector env, {n} envs on {threads} threads (period 0.05 s), vs EnvPool Pusher-v5, same envs and threads | "
          f"{med(lambda r: r[f'vec_{n}']):.0f} | {med(lambda r: r[f'envpool_{n}']):.0f} | "
          f"{med(lambda r: r[f'vec_{n}'] / r[f'envpool_{n}']):.2f}× |")
for p in ["0_05", "0_02"]:
    over = med(lambda r: 1e6 / r[f"py_{p}"] - 1e6 / r[f"rust_{p}"])
    print(f"| Python overhead per step, period {p.replace('_', '.')} s: the env from Python vs the Rust env alone | "
          f"{1e6 / med(lambda r: r[f'py_{p}']):.1f} µs | {1e6 / med(lambda r: r[f'rust_{p}']):.1f} µs | +{over:.1f} µs |")
PY
