#!/usr/bin/env python3
"""Pinocchio's kinematics of every URDF in example-robot-data: the reference the
robot corpus test (tests/robots.rs) checks reachlab's loader and forward kinematics
against.

    python robot_fixtures.py ROBOTS_DIR OUT.json

For each URDF under ROBOTS_DIR (sorted by path): whether Pinocchio loads it (fixed
base, no geometry) and, if it does, two configurations drawn uniformly within the
joint limits (±π for unbounded joints; numpy default_rng seeded by the file's index)
given as {joint: value}, and the world pose of every leaf link (a link no joint
leaves) at each: position (m) and row-major rotation.
"""
import json
import os
import sys

import numpy as np
import pinocchio as pin


def leaf_links(model):
    bodies = [f for f in range(model.nframes) if model.frames[f].type == pin.FrameType.BODY]
    # a BODY frame's parentFrame is the frame of the joint (or fixed joint) carrying it,
    # whose own parentFrame is the parent body
    parent_body = set()
    for f in range(model.nframes):
        frame = model.frames[f]
        if frame.type in (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT):
            parent_body.add(frame.parentFrame)
    return [model.frames[f].name for f in bodies if f not in parent_body]


def main():
    root, out = sys.argv[1], sys.argv[2]
    paths = sorted(
        os.path.relpath(os.path.join(d, f), root)
        for d, _, files in os.walk(root)
        for f in files
        if f.endswith(".urdf")
    )
    robots = []
    for index, rel in enumerate(paths):
        entry = {"urdf": rel}
        try:
            model = pin.buildModelFromUrdf(os.path.join(root, rel))
        except Exception as e:  # Pinocchio refuses it: record why
            entry["pinocchio_error"] = str(e).splitlines()[0][:200]
            robots.append(entry)
            continue
        data = model.createData()
        rng = np.random.default_rng(index)
        leaves = leaf_links(model)
        entry["dof"] = model.nv
        entry["configurations"] = []
        for _ in range(2):
            values = {}
            q = pin.neutral(model)
            for j in range(1, model.njoints):
                joint = model.joints[j]
                if joint.nv != 1:
                    continue
                lo = model.lowerPositionLimit[joint.idx_q]
                hi = model.upperPositionLimit[joint.idx_q]
                if joint.nq == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > 1e6:
                    lo, hi = -np.pi, np.pi
                v = float(rng.uniform(lo, hi))
                values[model.names[j]] = v
                if joint.nq == 2:
                    q[joint.idx_q:joint.idx_q + 2] = [np.cos(v), np.sin(v)]
                else:
                    q[joint.idx_q] = v
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            poses = {}
            for name in leaves:
                m = data.oMf[model.getFrameId(name, pin.FrameType.BODY)]
                poses[name] = {"position": m.translation.tolist(), "rotation": m.rotation.flatten().tolist()}
            entry["configurations"].append({"q": values, "leaves": poses})
        robots.append(entry)
    with open(out, "w") as f:
        json.dump({"pinocchio": pin.__version__, "robots": robots}, f, indent=None, separators=(",", ":"))
        f.write("\n")
    loaded = sum("dof" in r for r in robots)
    print(f"{loaded} of {len(robots)} URDFs load in Pinocchio {pin.__version__}")


if __name__ == "__main__":
    main()
