#!/usr/bin/env bash
# Haviland & Corke (2023) Table 1 on the UR5, reachlab beside Robotics Toolbox's C++
# solvers on the same 10,000 problems in one run, plus the Panda with joint limits.
# Needs the anchor venv (.venv-anchors with roboticstoolbox-python, scipy; see
# ../shared/anchors/README.md). Each side is pinned to its own core.
set -euo pipefail
cd "$(dirname "$0")/.."
anchors=${ANCHORS:-../shared/anchors}
python=${PYTHON:-.venv-anchors/bin/python}
out=${OUT:-target/ik-table}
mkdir -p "$out"
OMP_NUM_THREADS=1 taskset -c 0 "$python" "$anchors/rtb_table1.py" --problems 10000 --skip-python \
  --dump-problems "$out/ur5_problems.json" --dump-n 10000 --out "$out/rtb_cpp.json" > "$out/rtb.log"
cargo build --quiet --release --example ik_table
taskset -c 1 target/release/examples/ik_table "$out/ur5_problems.json" "$out/rtb_cpp.json" --panda 2000
