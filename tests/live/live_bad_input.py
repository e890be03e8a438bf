#!/usr/bin/env python3
"""Bad input to the live sessions (docs/live-training.md): each is a clear error that names its
cause, a non-zero exit, and nothing written half.

  - an unreachable robot: `scene --connect` to a port nobody serves;
  - a capture with no tag in view: `calibrate capture` against `whirl sim serve` without the tag card;
  - a camera whose intrinsics do not match the calibration: `scene --connect` and
    `calibrate check --connect` with a calibration.yaml whose fx differs by 12 px;
  - a robot that reports a joint the robot model lacks: the bridge (file backend) describing a
    URDF with an extra joint, met by `scene --connect`, `calibrate capture` and `record`.

Usage: live_bad_input.py --whirl build/apps/whirl --task assets/tasks/drawer_a.yaml
"""

import argparse
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "link"))
from linkpeer import RobotSide  # noqa: E402

FAILURES = []


def refused(cmd, cwd, contains, nothing_at=()):
    """`cmd` exits 2 with every text of `contains` in its output, and writes none of `nothing_at`."""
    p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    name = " ".join(os.path.basename(c) if i == 0 else c for i, c in enumerate(cmd[:3]))
    problems = []
    if p.returncode != 2:
        problems.append("exit %d, not 2" % p.returncode)
    problems += ["'%s' not in its output" % c for c in contains if c not in p.stdout]
    problems += ["%s was written" % f for f in nothing_at if os.path.exists(os.path.join(cwd, f)) or
                 os.path.exists(os.path.join(cwd, f + ".partial"))]
    if problems:
        FAILURES.append(name)
        print("FAIL %s: %s\n%s" % (name, "; ".join(problems), p.stdout))
    else:
        last = [line for line in p.stdout.splitlines() if "error" in line]
        print("ok   %s: %s" % (name, last[-1] if last else p.stdout.strip().splitlines()[-1]))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def calibration_with_camera(path, camera_yaml, fx_offset):
    """A calibration.yaml of the served camera's intrinsics (fx moved by `fx_offset` px)."""
    cam = yaml.safe_load(open(camera_yaml))
    data = list(cam["camera_matrix"]["data"])
    data[0] += fx_offset
    doc = {"X_BC": {"translation": [0.95, -0.4, 1.5], "quaternion_xyzw": [-0.650963, -0.601833, 0.314072, 0.339711]},
           "X_MT": {"translation": [0.003, -0.0747, 0.0932], "quaternion_xyzw": [1, 0, 0, 0]},
           "camera": {"image_width": cam["image_width"], "image_height": cam["image_height"],
                      "camera_matrix": {"rows": 3, "cols": 3, "data": data}, "distortion_model": "plumb_bob",
                      "distortion_coefficients": cam["distortion_coefficients"]},
           "stddev": {"translation_m": [1e-4] * 3, "rotation_rad": [1e-4] * 3}, "rms_reprojection_px": 0.1}
    with open(path, "w") as f:
        yaml.safe_dump(doc, f)


def urdf_with_extra_joint(src, dst):
    """The Stretch's URDF with a head pan joint the twin's model does not have."""
    text = open(src).read()
    extra = ('  <link name="link_head_extra"/>\n  <joint name="joint_head_pan" type="revolute">\n'
             '    <parent link="base_link"/>\n    <child link="link_head_extra"/>\n'
             '    <origin xyz="0 0 1.3" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>\n'
             '    <limit lower="-3.9" upper="1.5" effort="10" velocity="1.0"/>\n  </joint>\n')
    i = text.rindex("</robot>")
    with open(dst, "w") as f:
        f.write(text[:i] + extra + text[i:])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--whirl", required=True)
    ap.add_argument("--task", required=True)
    a = ap.parse_args()
    whirl, task = os.path.abspath(a.whirl), os.path.abspath(a.task)
    work = tempfile.mkdtemp(prefix="whirl-live-bad-")
    try:
        camera_yaml = os.path.join(ROOT, "assets", "tasks", yaml.safe_load(open(task))["camera"])
        calibration_with_camera(os.path.join(work, "good.yaml"), camera_yaml, 0.0)
        calibration_with_camera(os.path.join(work, "fx.yaml"), camera_yaml, 12.0)
        # An unreachable robot.
        nobody = "tcp://127.0.0.1:%d" % free_port()
        refused([whirl, "scene", "--connect", nobody, "--calibration", "good.yaml", "--out", "s0.pcd"], work,
                ["cannot reach the robot at " + nobody], ["s0.pcd"])
        # No tag in view: the simulated Stretch without the tag card.
        robot = RobotSide([whirl, "sim", "serve", "--task", task, "--manual-resets", "--time-scale", "4"])
        try:
            refused([whirl, "calibrate", "capture", "--connect", robot.endpoint, "--out", "cal"], work,
                    ["no tag 0 of family tag36h11 on link_gripper in view", "nothing was written"], ["cal"])
            # Intrinsics that differ from the calibration's.
            refused([whirl, "scene", "--connect", robot.endpoint, "--calibration", "fx.yaml", "--out", "s1.pcd"], work,
                    ["is not the camera of fx.yaml", "fx is"], ["s1.pcd"])
            refused([whirl, "calibrate", "check", "--connect", robot.endpoint, "--calibration", "fx.yaml"], work,
                    ["is not the camera of fx.yaml", "fx is"])
        finally:
            robot.stop()
        # A robot reporting a joint the twin's model lacks: the bridge describing another URDF.
        urdf = os.path.join(work, "extra_joint.urdf")
        urdf_with_extra_joint(os.path.join(ROOT, "assets", "stretch", "stretch.urdf"), urdf)
        subprocess.run([whirl, "calibrate", "synth", "--out", os.path.join(work, "ds"), "--poses", "4"], check=True,
                       stdout=subprocess.DEVNULL)
        bridge = RobotSide([sys.executable, os.path.join(ROOT, "robot", "bridge", "whirl-bridge"), "--backend",
                            "files", "--urdf", urdf, "--files", os.path.join(work, "ds")])
        try:
            lacks = "reports a joint 'joint_head_pan' that the twin's model (stretch) lacks"
            refused([whirl, "scene", "--connect", bridge.endpoint, "--calibration", "good.yaml", "--out", "s2.pcd"],
                    work, [lacks], ["s2.pcd"])
            refused([whirl, "calibrate", "capture", "--connect", bridge.endpoint, "--out", "cal2"], work, [lacks],
                    ["cal2"])
            refused([whirl, "record", "--connect", bridge.endpoint, "--out", "rec", "--seconds", "1"], work, [lacks],
                    ["rec"])
        finally:
            bridge.stop()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("live bad input: %s" % ("%d failed: %s" % (len(FAILURES), ", ".join(FAILURES)) if FAILURES else "all refused as they should"))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
