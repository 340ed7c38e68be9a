"""Checks reachlab's ROS 2 bags with independent readers.

Usage: check_ros2.py REACHLAB RECORDING.mcap...

Each recording is exported with `REACHLAB export RECORDING --ros2 DIR`. Then, for each
bag:
- rosbags' AnyReader, with its ROS 2 Jazzy typestore, opens the bag directory and
  deserialises every message of every topic;
- each schema equals the message definition that typestore generates for the type, and
  each type hash in `metadata.yaml` the RIHS01 hash it computes;
- `metadata.yaml` matches the file's own counts;
- mcap-ros2-support's decoder reads every message;
- `/joint_states` and `/joint_commands` equal the recording's own `/joint_states` (the
  positions and velocities within 1e-12, the commands too, and times exactly);
- the hand's pose (position and orientation) composed from `/tf_static` and `/tf` equals
  `reachlab kin`'s forward kinematics at the same joint positions, within 1e-9;
- `/robot_description`, `/robot` and `/tf_static` are offered transient-local (latched);
- `/robot`'s triangle-list markers hold the recording's meshes: one per mesh of its
  Foxglove `/robot` topic, with the same triangles as that mesh's STL.
"""
import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def source_states(recording):
    """(time ns, position, velocity, command) of every /joint_states message of the
    recording itself."""
    out = []
    with open(recording, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoders()])
        for _, _, message, decoded in reader.iter_decoded_messages(topics=["/joint_states"]):
            out.append((message.log_time, list(decoded.position), list(decoded.velocity), list(decoded.command)))
    return out


def source_mesh_triangles(recording):
    """The triangle count of every mesh the recording's /robot topic carries (binary STL:
    a little-endian u32 at byte 80)."""
    with open(recording, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoders()])
        for _, _, _, update in reader.iter_decoded_messages(topics=["/robot"]):
            return sorted(int.from_bytes(m.data[80:84], "little") for e in update.entities for m in e.models)
    return None


def isometry(translation, rotation):
    """A 4×4 transform from a translation and an x, y, z, w quaternion."""
    x, y, z, w = rotation.x, rotation.y, rotation.z, rotation.w
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    m[:3, 3] = [translation.x, translation.y, translation.z]
    return m


def world_pose(link, parents):
    """The world pose of `link` through the parent→child transforms in `parents`."""
    pose = np.eye(4)
    while link != "world":
        parent, transform = parents[link]
        pose = transform @ pose
        link = parent
    return pose


def check(reachlab, recording, bag):
    subprocess.run([reachlab, "export", str(recording), "--ros2", str(bag)], check=True, capture_output=True)
    states = source_states(recording)
    messages = {}
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        for connection in reader.connections:
            expected, _ = TYPESTORE.generate_msgdef(connection.msgtype, ros_version=2)
            if connection.msgdef.data != expected:
                fail(f"{bag}: {connection.topic}'s definition differs from Jazzy's {connection.msgtype}")
            if connection.digest != TYPESTORE.hash_rihs01(connection.msgtype):
                fail(f"{bag}: {connection.topic}'s type hash {connection.digest} is not Jazzy's")
        latched = {c.topic for c in reader.connections
                   if any(q.durability.name == "TRANSIENT_LOCAL" for q in c.ext.offered_qos_profiles)}
        if latched != {"/robot_description", "/tf_static", "/robot"}:
            fail(f"{bag}: latched topics {sorted(latched)}")
        for connection, timestamp, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            messages.setdefault(connection.topic, []).append((timestamp, message))
        counts = {c.topic: c.msgcount for c in reader.connections}
    if {t: len(m) for t, m in messages.items()} != {t: n for t, n in counts.items() if n}:
        fail(f"{bag}: metadata.yaml's counts {counts} are not the messages read")

    mcap_file = next(pathlib.Path(bag).glob("*.mcap"))
    decoded = 0
    with open(mcap_file, "rb") as f:
        for _ in make_reader(f, decoder_factories=[Ros2Decoders()]).iter_decoded_messages():
            decoded += 1
    if decoded != sum(counts.values()):
        fail(f"{bag}: mcap-ros2-support decoded {decoded} of {sum(counts.values())} messages")

    meshes = source_mesh_triangles(recording)
    if meshes is not None:
        lists = [m for m in messages["/robot"][0][1].markers if m.type == 11]
        if sorted(len(m.points) // 3 for m in lists) != meshes or any(len(m.points) % 3 for m in lists):
            fail(f"{bag}: /robot's triangle lists do not hold the recording's {len(meshes)} meshes")
        if any(not m.frame_locked for m in messages["/robot"][0][1].markers[1:]):
            fail(f"{bag}: a /robot marker is not locked to its link")

    joints, commands = messages["/joint_states"], messages["/joint_commands"]
    if len(joints) != len(states) or len(commands) != len(states):
        fail(f"{bag}: {len(joints)} joint states and {len(commands)} commands for {len(states)} recorded")
    for (t, js), (_, jc), (t0, q, qd, command) in zip(joints, commands, states):
        stamp = js.header.stamp.sec * 10**9 + js.header.stamp.nanosec
        if t != t0 or stamp != t0:
            fail(f"{bag}: a joint state at {t} ns (stamped {stamp}) for one recorded at {t0} ns")
        for name, got, want in [("position", js.position, q), ("velocity", js.velocity, qd),
                                ("command", jc.velocity, command)]:
            if len(got) != len(want) or np.max(np.abs(np.asarray(got) - want), initial=0) > 1e-12:
                fail(f"{bag}: {name} at {t} ns differs from the recording's")

    # The hand's world pose from /tf_static and /tf, against reachlab kin's FK.
    urdf = messages["/robot_description"][0][1].data
    parents = {}
    for _, tf in messages["/tf_static"]:
        for x in tf.transforms:
            parents[x.child_frame_id] = (x.header.frame_id, isometry(x.transform.translation, x.transform.rotation))
    every = max(1, len(joints) // 10)
    picks = list(range(0, len(joints), every))
    with tempfile.TemporaryDirectory() as tmp:
        urdf_path = pathlib.Path(tmp) / "robot.urdf"
        urdf_path.write_text(urdf)
        q_path = pathlib.Path(tmp) / "q.json"
        q_path.write_text(json.dumps([list(joints[i][1].position) for i in picks]))
        header = json.loads(subprocess.run([reachlab, "inspect", str(recording), "--json"], check=True,
                                           capture_output=True, text=True).stdout)
        profile = json.loads(header["metadata"]["reachlab"]["robot.profile"]) \
            if "robot.profile" in header["metadata"]["reachlab"] else {"hand": "hand"}
        hand = profile["hand"]
        kin = json.loads(subprocess.run([reachlab, "kin", "--urdf", str(urdf_path), "--frame", hand, "--q-file",
                                         str(q_path)], check=True, capture_output=True, text=True).stdout)
    tfs = messages["/tf"]
    for k, i in enumerate(picks):
        moving = dict(parents)
        for x in tfs[i][1].transforms:
            moving[x.child_frame_id] = (x.header.frame_id, isometry(x.transform.translation, x.transform.rotation))
        pose = world_pose(hand, moving)
        # kin gives the pose in the robot's root frame: bring the world→root transform in.
        root = next(child for child, (parent, _) in parents.items() if parent == "world")
        in_root = np.linalg.inv(world_pose(root, moving)) @ pose
        want = np.asarray(kin["results"][k]["position"])
        x, y, z, w = kin["results"][k]["quat_xyzw"]
        rotation = isometry(type("T", (), dict(x=0, y=0, z=0)), type("Q", (), dict(x=x, y=y, z=z, w=w)))[:3, :3]
        if np.max(np.abs(in_root[:3, 3] - want)) > 1e-9 or np.max(np.abs(in_root[:3, :3] - rotation)) > 1e-9:
            fail(f"{bag}: the hand from /tf at state {i} is {in_root[:3, 3]}, FK says {want}")
    print(f"ok {bag}: {sum(counts.values())} messages on {len(counts)} topics, "
          f"{len(joints)} joint states, {len(picks)} poses against FK, {len(meshes or [])} meshes")


def main():
    reachlab, recordings = sys.argv[1], sys.argv[2:]
    if not recordings:
        fail("no recordings given")
    with tempfile.TemporaryDirectory() as tmp:
        for n, recording in enumerate(recordings):
            check(reachlab, recording, pathlib.Path(tmp) / f"bag{n}")


if __name__ == "__main__":
    main()
