"""`python -m reachlab eval [flags]`: `reachlab eval` from Python, with `--address` to run
the episodes on a Ray cluster (see `reachlab.evaluation`)."""
import sys

from .evaluation import main

if len(sys.argv) < 2 or sys.argv[1] != "eval":
    print("usage: python -m reachlab eval [--tasks ...] [--controllers ...] [--episodes N] [--seed S] "
          "[--format md|grid|csv|json] [--address ADDRESS] (python -m reachlab eval --help)", file=sys.stderr)
    sys.exit(2)
sys.exit(main(sys.argv[2:]))
