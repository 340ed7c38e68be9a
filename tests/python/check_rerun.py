"""Convert reachlab recordings with `rerun mcap convert` and check what Rerun made of them.

The converter can exit 0 on a damaged file, so this checks content: `rerun rrd verify`
passes, the links move as Transform3D rows on /tf (one per URDF joint plus world→root
per recorded state), the URDF's geometry became entities, and the other channels came
through with their message counts.

usage: check_rerun.py RERUN_BIN FILE.mcap [FILE.mcap ...]
"""
import re
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

CHUNK = re.compile(r"^Chunk\(\S+\) with (\d+) rows \([^)]*\) - (\S+) - data columns: \[(.*)\]$")


def check(rerun: str, mcap: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / (mcap.stem + ".rrd")
        subprocess.run([rerun, "mcap", "convert", str(mcap), "-o", str(rrd)], check=True, capture_output=True)
        subprocess.run([rerun, "rrd", "verify", str(rrd)], check=True, capture_output=True)
        printed = subprocess.run([rerun, "rrd", "print", str(rrd)], check=True, capture_output=True, text=True).stdout
    rows = defaultdict(int)  # (entity path, first column) -> rows
    for line in printed.splitlines():
        m = CHUNK.match(line.strip())
        if m:
            rows[(m.group(2), m.group(3).split()[0])] += int(m.group(1))
    states = rows[("/joint_states", "jointstates.JointStates:message")]
    assert states > 1, f"{mcap}: no joint states in the Rerun file"
    transforms = rows[("/tf", "Transform3D:child_frame")]
    joints = transforms // states
    assert transforms == joints * states and joints >= 2, f"{mcap}: {transforms} transforms for {states} states"
    visuals = {p for (p, _) in rows if "/visual_geometries/" in p}
    collisions = {p for (p, _) in rows if "/collision_geometries/" in p}
    assert len(visuals) >= 7 and len(collisions) >= 6, f"{mcap}: geometry {sorted(visuals | collisions)}"
    for topic, column in [("/controller", "controllerstate.ControllerState:message"), ("/reward", "rewardterms.RewardTerms:message")]:
        assert rows[(topic, column)] == states - 1, f"{mcap}: {topic} has {rows[(topic, column)]} rows for {states} states"
    assert rows[("/scene", "foxglove.SceneUpdate:message")] >= 1 and rows[("/robot_description", "TextDocument:text")] == 1
    print(f"{mcap}: rerun ok ({states} states, {joints} transforms each, {len(visuals)} visual and {len(collisions)} collision entities)")


if __name__ == "__main__":
    rerun_bin, files = sys.argv[1], [Path(f) for f in sys.argv[2:]]
    for f in files:
        check(rerun_bin, f)
    print(f"{len(files)} passed")
