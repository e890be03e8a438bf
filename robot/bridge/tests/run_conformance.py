#!/usr/bin/env python3
"""The bridge's tests against its file backend: its unit tests, the link's conformance suite
(tests/link/conformance.py, the one `whirl sim serve` passes), the hello's joints against `whirl
sim serve`'s for the same URDF, `whirl-bridge --self-test`, and the watchdog fault test
(tests/link/faults.py watchdog). The dataset the file backend plays is made by
`WHIRL calibrate synth` in a temporary folder.

Usage: run_conformance.py WHIRL [--repeat 20]
  e.g. python3 robot/bridge/tests/run_conformance.py build/apps/whirl
Exit code 0 when every step passed, 1 otherwise.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
BRIDGE_DIR = os.path.dirname(HERE)
ROOT = os.path.dirname(os.path.dirname(BRIDGE_DIR))
URDF = os.path.join(ROOT, "assets", "stretch", "stretch.urdf")
TASK = os.path.join(ROOT, "assets", "tasks", "drawer_a.yaml")  # its robot is URDF
LINK_TESTS = os.path.join(ROOT, "tests", "link")
sys.path.insert(0, LINK_TESTS)
from linkpeer import Client, RobotSide  # noqa: E402


def lowest_lift_sample(dataset):
    """The sample with the most room above the lift: the fault test raises it 40 times, and a real
    robot (like the file backend) stays where each run stopped it."""
    with open(os.path.join(dataset, "samples.jsonl")) as f:
        lifts = [json.loads(line)["joints"]["joint_lift"] for line in f if line.strip()]
    return min(range(len(lifts)), key=lifts.__getitem__)


def hello_joints(argv):
    robot = RobotSide(argv)
    try:
        c = Client(robot.endpoint)
        joints = c.hello()["robot"]["joints"]
        c.close()
        return joints
    finally:
        robot.stop()


def hello_matches_sim(whirl, bridge):
    """The file backend describes the URDF's joints exactly as `whirl sim serve` does."""
    sim = hello_joints([whirl, "sim", "serve", "--task", TASK])
    ours = hello_joints(bridge)
    print("whirl sim serve: %s\nwhirl-bridge:    %s" % (json.dumps(sim), json.dumps(ours)))
    return 0 if sim == ours else 1


def run_step(name, fn):
    started = time.monotonic()
    print("==== %s" % name, flush=True)
    code = fn()
    print("==== %s: %s (%.1f s)" % (name, "ok" if code == 0 else "FAILED (exit %s)" % code, time.monotonic() - started),
          flush=True)
    return code == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("whirl", help="the whirl binary (build/apps/whirl)")
    ap.add_argument("--repeat", type=int, default=20, help="runs of each watchdog fault")
    a = ap.parse_args()
    whirl = os.path.abspath(a.whirl)
    python = sys.executable
    with tempfile.TemporaryDirectory(prefix="whirl-bridge-test-") as tmp:
        dataset = os.path.join(tmp, "dataset")
        subprocess.run([whirl, "calibrate", "synth", "--out", dataset], check=True, stdout=subprocess.DEVNULL)
        bridge = [python, os.path.join(BRIDGE_DIR, "whirl-bridge"), "--backend", "files", "--urdf", URDF,
                  "--files", dataset]
        run = lambda argv: subprocess.run(argv, cwd=ROOT).returncode  # noqa: E731
        steps = [
            ("unit tests", lambda: run([python, "-m", "unittest", "discover", "-s", HERE, "-t", HERE])),
            ("conformance", lambda: run([python, os.path.join(LINK_TESTS, "conformance.py"),
                                         "--keygen", "%s link keygen" % whirl, "--"] + bridge)),
            ("hello matches whirl sim serve", lambda: hello_matches_sim(whirl, bridge)),
            ("self-test", lambda: run(bridge + ["--self-test"])),
            ("faults watchdog", lambda: run([python, os.path.join(LINK_TESTS, "faults.py"), "watchdog",
                                             "--repeat", str(a.repeat), "--"] + bridge +
                                            ["--start-sample", str(lowest_lift_sample(dataset))])),
        ]
        passed = [run_step(name, fn) for name, fn in steps]
    failed = [name for (name, _), ok in zip(steps, passed) if not ok]
    print("bridge tests: %s" % ("FAILED: " + ", ".join(failed) if failed else "all %d steps passed" % len(steps)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
