#!/usr/bin/env python3
"""Opens reachlab recordings in a real Rerun viewer and checks what it shows.

For each recording: `reachlab export` writes the .rrd; `rerun rrd print` must list every
robot visual, every scene object of the task, the contacts and the line of sight (when
the recording has them) and the plots as geometry and time series entities. Then
`reachlab view --screenshot` renders the episode in the viewer (run this under Xvfb with
Mesa's software Vulkan) at an early time and at the end, and the pictures must show the
task's objects in their colours in the 3D view, and the robot in a different place.

    xvfb-run -a -s "-screen 0 3840x2160x24" python tests/python/check_viewer.py \
        REACHLAB RERUN OUT_DIR FILE.mcap [FILE.mcap ...]

The screenshots stay in OUT_DIR. Exits non-zero with a message naming the file.
"""
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from PIL import Image

WINDOW = "1400x800"
# The 3D view's part of a screenshot (fractions of width and height): the left two
# thirds of the blueprint, between the top bar and the time panel.
VIEW_BOX = (0.01, 0.07, 0.64, 0.78)
KIND = {"cubes": "Boxes3D", "spheres": "Ellipsoids3D", "cylinders": "Cylinders3D"}


def run(command, **kwargs):
    """Runs a command; on failure, exits with what it printed."""
    done = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if done.returncode != 0:
        sys.exit(f"{' '.join(map(str, command))} failed ({done.returncode}):\n{done.stdout}{done.stderr}")
    return done.stdout


def recording(path):
    """The URDF, the last scene update's entities and the topics of a recording."""
    factory, decoders, scene, topics = DecoderFactory(), {}, None, {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        urdf = next(a.data for a in reader.iter_attachments() if a.name == "robot.urdf")
        for schema, channel, message in reader.iter_messages():
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            if channel.topic == "/scene":
                if channel.id not in decoders:
                    decoders[channel.id] = factory.decoder_for(channel.message_encoding, schema)
                scene = decoders[channel.id](message.data)
    return ET.fromstring(urdf), scene, topics


def entities(rerun, rrd):
    """Entity path → the archetype columns `rerun rrd print` lists for it."""
    printed = run([rerun, "rrd", "print", str(rrd)])
    found = {}
    for path, columns in re.findall(r" - (/\S+) - data columns: \[([^\]]*)\]", printed):
        found.setdefault(path, set()).update(c.split(":")[0] for c in columns.split())
    return found


def check_entities(rerun, mcap, rrd):
    robot, scene, topics = recording(mcap)
    found = entities(rerun, rrd)
    geometry = {"Mesh3D", "Boxes3D", "Ellipsoids3D", "Cylinders3D", "Capsules3D"}
    for link in robot.findall("link"):
        for k, _ in enumerate(link.findall("visual")):
            path = f"/world/robot/{link.get('name')}/visual{k}"
            assert found.get(path, set()) & geometry, f"{rrd}: {path} has no geometry ({found.get(path)})"
            if link.findall("visual")[k].find("geometry/mesh") is not None:
                assert "Mesh3D" in found[path], f"{rrd}: {path} is a mesh but not a Mesh3D"
    solids = 0
    for e in scene.entities:
        for field, archetype in KIND.items():
            for k, _ in enumerate(getattr(e, field)):
                path = f"/world/scene/{e.id}/solid{solids_of(e, field, k)}"
                assert archetype in found.get(path, set()), f"{rrd}: scene object {e.id} is not a {archetype} at {path}"
                solids += 1
    if topics.get("/contacts"):
        assert {"Points3D"} <= found.get("/world/contacts/points", set()), f"{rrd}: no contact points"
        assert {"Arrows3D"} <= found.get("/world/contacts/forces", set()), f"{rrd}: no contact forces"
    if topics.get("/gaze"):
        assert "LineStrips3D" in found.get("/world/gaze", set()), f"{rrd}: no line of sight"
    for path in ["/world/hand/path", "/world/hand/manipulability", "/plots/task/error", "/log"]:
        assert path in found, f"{rrd}: no {path}"
    joints = [j for j in robot.findall("joint") if j.get("type") in ("revolute", "prismatic")]
    for j in joints:
        assert "Scalars" in found.get(f"/plots/position/{j.get('name')}", set()), f"{rrd}: no position plot of {j.get('name')}"
    return scene, solids, len(joints)


def solids_of(entity, field, k):
    """The number reachlab gives the k-th primitive of kind `field` among the entity's
    solids: cubes first, then spheres, then cylinders (`shapes` in recorded.rs)."""
    before = {"cubes": 0, "spheres": len(entity.cubes), "cylinders": len(entity.cubes) + len(entity.spheres)}
    return before[field] + k


def view(reachlab, rerun, mcap, png, until=None):
    command = [reachlab, "view", str(mcap), "--viewer", rerun, "--screenshot", str(png), "--window-size", WINDOW]
    if until is not None:
        command += ["--until", str(until)]
    run(command, timeout=300)
    image = Image.open(png).convert("RGB")
    w, h = image.size
    box = tuple(int(f * s) for f, s in zip(VIEW_BOX, (w, h, w, h)))
    return image.crop(box)


def like(pixel, rgb, tolerance=0.06):
    """Whether a lit or shaded pixel has the chromaticity of `rgb` (0–1)."""
    total = sum(pixel)
    want = sum(rgb)
    if total < 40 or want <= 0:
        return False
    return all(abs(p / total - c / want) < tolerance for p, c in zip(pixel, rgb))


def mask(image, colours):
    pixels = image.load()
    w, h = image.size
    return {(x, y) for y in range(0, h, 2) for x in range(0, w, 2) if any(like(pixels[x, y], c) for c in colours)}


def colour(c):
    return (c.r, c.g, c.b)


def check_pictures(reachlab, rerun, mcap, out_dir, scene, robot):
    stem = Path(mcap).stem
    early, late = out_dir / f"{stem}_early.png", out_dir / f"{stem}_end.png"
    a = view(reachlab, rerun, mcap, early, until=0.1)
    b = view(reachlab, rerun, mcap, late)
    n = (a.size[0] // 2) * (a.size[1] // 2)
    # Every object of the task but the ground (Rerun's grid draws that plane) and the
    # translucent markers shows in its colour.
    for e in scene.entities:
        prims = e.cubes or e.cylinders or e.spheres
        if e.id == "ground" or not prims or prims[0].color.a < 0.9:
            continue
        share = len(mask(b, [colour(prims[0].color)])) / n
        assert share > 0.0005, f"{mcap}: {e.id} ({colour(prims[0].color)}) fills {share:.2%} of the 3D view at the end"
    # The robot: the pixels of its visual colours, at 0.1 s and at the end.
    colours = {tuple(float(v) for v in m.get("rgba").split()[:3]) for m in robot.iter("color")}
    ma, mb = mask(a, colours), mask(b, colours)
    assert ma and mb, f"{mcap}: no robot-coloured pixels ({len(ma)}, {len(mb)})"
    moved = len(ma ^ mb) / len(ma | mb)
    assert moved > 0.05, f"{mcap}: the robot's pixels barely differ between 0.1 s and the end ({moved:.1%})"
    return early, late, moved


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    reachlab, rerun, out_dir = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    out_dir.mkdir(parents=True, exist_ok=True)
    for mcap in sys.argv[4:]:
        rrd = out_dir / (Path(mcap).stem + ".rrd")
        run([reachlab, "export", mcap, "--rrd", str(rrd)])
        run([rerun, "rrd", "verify", str(rrd)])
        scene, solids, joints = check_entities(rerun, mcap, rrd)
        robot, _, _ = recording(mcap)
        early, late, moved = check_pictures(reachlab, rerun, mcap, out_dir, scene, robot)
        print(f"{mcap}: rerun shows {solids} scene solids, {joints} joint plots; "
              f"robot pixels moved {moved:.0%} between {early.name} and {late.name}")


if __name__ == "__main__":
    main()
