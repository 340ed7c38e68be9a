#!/usr/bin/env bash
# reachlab's env benchmark and Gymnasium Pusher-v5 (MuJoCo, 7-DoF arm, control period
# 0.05 s) measured one after the other (MuJoCo pinned to one core, as its anchor
# asks; reachlab unpinned so its VecEnv can use both), and their ratios.
# Needs the anchor venv (.venv-anchors with "gymnasium[mujoco]"; see
# ../shared/anchors/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
anchors=${ANCHORS:-../shared/anchors}
python=${PYTHON:-.venv-anchors/bin/python}
out=${OUT:-target/compare}
steps=${STEPS:-20000}
mkdir -p "$out"
cargo build --quiet --release
target/release/reachlab bench --json --steps "$steps" > "$out/reachlab.json"
OMP_NUM_THREADS=1 taskset -c 0 "$python" "$anchors/mujoco_bench.py" --steps "$steps" --repeats 3 --no-async \
  | sed -n '/^{/,$p' > "$out/mujoco.json"
python3 - "$out/reachlab.json" "$out/mujoco.json" <<'PY'
import json, sys
ours, mj = (json.load(open(p)) for p in sys.argv[1:3])
pusher = mj["results"]["Pusher-v5"]["make_pregen_actions_sps"]["wall_median"]
rows = [
    ("reach, control period 0.05 s, dt 0.01 × 5 (default dt)", ours["env_steps_per_s_at_0_05_s"], 0.05),
    ("reach, control period 0.05 s, dt 0.05 × 1 (one physics step)", ours["env_steps_per_s_at_0_05_s_one_step"], 0.05),
    ("reach, control period 0.05 s, dt 0.05 × 1, split branches", ours["env_steps_per_s_at_0_05_s_split"], 0.05),
    ("reach, control period 0.02 s (reachlab's default)", ours["env_steps_per_s"], 0.02),
]
print(f"Gymnasium Pusher-v5 (pre-generated actions, period 0.05 s): {pusher} env steps/s, "
      f"{1e6 / pusher:.1f} µs/step, {1e3 / (pusher * 0.05):.1f} ms per simulated s")
print("| reachlab | env steps/s | ÷ Pusher-v5 | µs per step | ms per simulated s | ÷ Pusher-v5 (per sim s) |")
print("|---|---|---|---|---|---|")
for name, eps, period in rows:
    per_sim = 1e3 / (eps * period)
    pusher_per_sim = 1e3 / (pusher * 0.05)
    print(f"| {name} | {eps:.0f} | {eps / pusher:.2f}× | {1e6 / eps:.1f} | {per_sim:.1f} | {pusher_per_sim / per_sim:.2f}× |")
print(f"VecEnv of 2: {ours['vec_env_steps_per_s']:.0f} env steps/s "
      f"({ours['vec_env_speedup']:.2f}× one thread)")
print(f"recording: +{100 * ours['recording_overhead']:.1f} % of the simulation thread's CPU time, "
      f"+{100 * ours['recording_overhead_wall']:.1f} % wall time per episode")
print("control ticks (µs): " + ", ".join(f"{k} {v:.1f}" for k, v in ours["control_tick_us"].items()))
PY
