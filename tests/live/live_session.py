#!/usr/bin/env python3
"""A whole live session against the simulated Stretch, through the link only (docs/live-training.md):
`whirl sim serve` stands in a kitchen as a real robot would (manual resets, the tag card on the
gripper), and the session runs the commands a person runs in a real kitchen:

  calibrate capture --connect -> calibrate solve -> calibrate check --connect -> scene --connect
  -> record --connect (the simulated person demonstrating) -> sim detect (the hand detector's
  stand-in) -> prior -> train (2 iterations; the operator's resets scripted on stdin: at each
  prompt the simulated person resets the kitchen on the server's console, then Enter)

and checks each step's output: the calibration within 5 mm / 0.3 deg of the simulated camera's
true pose, the check passing, the scene's obstacles, the recording's frames and detections, the
prior, the training's record, gates, results and pictures. Then `train` once more, interrupted
by SIGINT mid-episode: the robot stops, the sample is recorded as interrupted, and --resume
completes the run.

Usage: live_session.py --whirl build/apps/whirl --task assets/tasks/drawer_a.yaml [--keep DIR]
"""

import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "link"))
from linkpeer import RobotSide, StateWatch  # noqa: E402

MAX_MM, MAX_DEG = 5.0, 0.3


def run(cmd, **kw):
    """Runs a command, echoing it and its output; fails the test on a non-zero exit."""
    print("$ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    print(p.stdout, flush=True)
    assert p.returncode == 0, "%s exited %d" % (cmd[1:3], p.returncode)
    return p.stdout


def quaternion_angle_deg(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b))) / math.sqrt(sum(x * x for x in a) * sum(y * y for y in b))
    return math.degrees(2 * math.acos(min(1.0, dot)))


def check_calibration(calibration_yaml, task_yaml):
    """The estimate against the task's true X_BC (the camera the simulator renders through)."""
    est = yaml.safe_load(open(calibration_yaml))["X_BC"]
    task = yaml.safe_load(open(task_yaml))
    true = task["X_BC"]
    dt = math.dist(est["translation"], true["translation"]) * 1e3
    dr = quaternion_angle_deg(est["quaternion_xyzw"], true["quaternion_xyzw"])
    print("calibration vs the simulated camera's true pose: %.2f mm, %.3f deg" % (dt, dr), flush=True)
    assert dt <= MAX_MM and dr <= MAX_DEG, "calibration off by %.2f mm / %.3f deg" % (dt, dr)
    return dt, dr


class Operator:
    """`whirl train` at a terminal, its operator scripted: at each prompt the simulated person
    resets the kitchen (the server's console), then presses Enter; `interrupt_after` prompts on,
    SIGINT arrives while the episode runs."""

    def __init__(self, cmd, robot, cwd, interrupt_at=None):
        self.robot = robot
        self.prompts = 0
        self.interrupt_at = interrupt_at
        self.proc = subprocess.Popen(cmd, cwd=cwd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, bufsize=1)
        self.out = []

    def play(self, timeout_s=900):
        deadline = time.monotonic() + timeout_s
        buf = ""
        while True:
            assert time.monotonic() < deadline, "train did not finish in %d s" % timeout_s
            c = self.proc.stdout.read(1)
            if not c:
                break
            sys.stdout.write(c)
            buf += c
            if buf == "> ":  # the prompt, at the start of a line
                self.prompts += 1
                self.robot.console("reset")  # the person resets the kitchen
                time.sleep(0.1)
                self.proc.stdin.write("\n")
                self.proc.stdin.flush()
                if self.interrupt_at is not None and self.prompts == self.interrupt_at:
                    time.sleep(1.0)  # the episode is under way
                    self.proc.send_signal(signal.SIGINT)
            if c == "\n":
                self.out.append(buf)
                buf = ""
        sys.stdout.flush()
        return self.proc.wait(), "".join(self.out) + buf


def records(folder):
    with open(os.path.join(folder, "experiment", "record.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def write_exp(work, name, endpoint, task_extra, whirl_yaml):
    """A live exp.yaml for the drawer, with `task_extra` in its task (a reset, a name)."""
    with open(os.path.join(work, name), "w") as f:
        f.write("robot: {kind: stretch, connect: %s}\nkitchen: {calibration: calibration.yaml, gate_every: 4}\n"
                "tasks:\n  - {name: %s, recording: rec, prior: prior.yaml}\nwhirl: %s\nseed: 3\n"
                % (endpoint, task_extra, whirl_yaml))


def scripted_reset(w, robot, work, ep, psi):
    with open(os.path.join(work, "whirl1.yaml"), "w") as f:
        f.write("iterations: 1\nsamples: 2\nelites: 1\ncvae: {epochs: 5}\n")
    with open(os.path.join(work, "reset_ok.jsonl"), "w") as f:
        f.write(json.dumps({"psi": psi}) + "\n")  # the prior's Ψ: screened and executed like a sample
    bad = list(psi)
    bad[2] = -0.3  # w_interaction under the floor: no IK, the screen refuses it
    with open(os.path.join(work, "reset_bad.jsonl"), "w") as f:
        f.write(json.dumps({"psi": bad}) + "\n")
    write_exp(work, "exp_reset.yaml", ep, "drawer, reset_psi: reset_ok.jsonl", "whirl1.yaml")
    op = Operator(w("train", "--config", "exp_reset.yaml", "--out", "train_reset"), robot, work)
    code, out = op.play()
    assert code == 0 and "the experiment is complete" in out, "train with a scripted reset exited %d" % code
    assert op.prompts == 1, "the operator was asked %d times with a scripted reset (want once, at the start)" % op.prompts
    executed = sum(1 for x in records(os.path.join(work, "train_reset")) if x["executed"])
    resets = out.count("scripted reset of drawer")
    assert executed == 2 and resets == 1, "%d episodes, %d scripted resets (want 2 and 1)" % (executed, resets)
    robot.console("reset")
    write_exp(work, "exp_reset_bad.yaml", ep, "drawer, reset_psi: reset_bad.jsonl", "whirl1.yaml")
    code, out = Operator(w("train", "--config", "exp_reset_bad.yaml", "--out", "train_reset_bad"), robot, work).play()
    assert code == 2, "train with a scripted reset the screen refuses exited %d, not 2" % code
    assert "PAUSED: the scripted reset of drawer fails the screen" in out, out[-1500:]
    robot.console("reset")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--whirl", required=True)
    ap.add_argument("--task", required=True)
    ap.add_argument("--keep", help="work in this folder and keep it")
    a = ap.parse_args()
    whirl = os.path.abspath(a.whirl)
    task = os.path.abspath(a.task)
    work = a.keep or tempfile.mkdtemp(prefix="whirl-live-")
    os.makedirs(work, exist_ok=True)
    robot = RobotSide([whirl, "sim", "serve", "--task", task, "--manual-resets", "--tag-card",
                       "--time-scale", "4"])
    started = time.monotonic()
    try:
        ep = robot.endpoint
        w = lambda *args: [whirl] + list(args)  # noqa: E731
        # 1. The calibration, live: captured through the link, solved, checked live.
        out = run(w("calibrate", "capture", "--connect", ep, "--out", "cal"), cwd=work)
        n = int(re.search(r"wrote (\d+) frames", out).group(1))
        assert n >= 6, "only %d frames with the tag" % n
        with open(os.path.join(work, "cal", "samples.jsonl")) as f:
            lines = [json.loads(x) for x in f if x.strip()]
        assert len(lines) == n and all("joint_lift" in x["joints"] for x in lines), "samples.jsonl lacks the joints"
        run(w("calibrate", "solve", "--dataset", "cal", "--out", "calibration.yaml", "--no-pictures"), cwd=work)
        check_calibration(os.path.join(work, "calibration.yaml"), task)
        out = run(w("calibrate", "check", "--connect", ep, "--calibration", "calibration.yaml"), cwd=work)
        assert "OK: the calibration still holds" in out
        # 2. The scene at the robot's posture, self-filtered with its joints.
        out = run(w("scene", "--connect", ep, "--calibration", "calibration.yaml", "--out", "scene.pcd",
                    "--colour", "scene.png"), cwd=work)
        m = re.search(r"(\d+) points: (\d+) on the robot, \d+ floor, \d+ cropped -> (\d+) obstacle voxels", out)
        assert m and int(m.group(2)) > 1000 and int(m.group(3)) > 100, "scene: %s" % out
        # 3. The person's demonstration, recorded with the same camera; the detector; the prior.
        robot.console("demonstrate")
        time.sleep(0.2)
        run(w("record", "--connect", ep, "--out", "rec", "--seconds", "28", "--fps", "10"), cwd=work)
        rec = yaml.safe_load(open(os.path.join(work, "rec", "recording.yaml")))
        assert rec["frames"] >= 150, rec
        out = run(w("sim", "detect", "--task", task, "--recording", "rec"), cwd=work)
        hands = int(re.search(r"(\d+) with a hand detected", out).group(1))
        assert hands >= 20, "the detector saw a hand in %d frames" % hands
        run(w("prior", "--detections", "rec/detections.jsonl", "--depth", "rec/depth", "--camera", "rec/camera.yaml",
              "--calibration", "calibration.yaml", "--out", "prior.yaml"), cwd=work)
        psi = yaml.safe_load(open(os.path.join(work, "prior.yaml")))["psi"]
        assert len(psi) == 13, psi
        # 4. Live training: 2 iterations, the operator's resets scripted.
        with open(os.path.join(work, "whirl.yaml"), "w") as f:
            f.write("iterations: 2\nsamples: 3\nelites: 2\ncvae: {epochs: 20}\n")
        with open(os.path.join(work, "exp.yaml"), "w") as f:
            f.write("robot: {kind: stretch, connect: %s}\nkitchen: {calibration: calibration.yaml, gate_every: 4}\n"
                    "tasks:\n  - {name: drawer, recording: rec, prior: prior.yaml, reset: close the drawer}\n"
                    "whirl: whirl.yaml\nseed: 3\n" % ep)
        code, out = Operator(w("train", "--config", "exp.yaml", "--out", "train"), robot, work).play()
        assert code == 0, "train exited %d" % code
        assert "the experiment is complete" in out, out[-2000:]
        r = records(os.path.join(work, "train"))
        done = [x for x in r if x["iteration"] == 1]
        assert any(x["executed"] for x in r) and done, "no executed sample, or no iteration 1"
        assert not any(x.get("robot_error") for x in r), "a sample not executed: %s" % [x.get("robot_error") for x in r]
        for f in ("results.json", "learning_curve.png", "gates/gate-001.pcd", "gates/gate-001.png", "exp.yaml",
                  "start-drawer.yaml"):
            assert os.path.exists(os.path.join(work, "train", f)), "train wrote no " + f
        gates = len(re.findall(r"gate \d+: calibration holds", out))
        executed = sum(1 for x in r if x["executed"])
        assert gates >= 1 + (executed - 1) // 4, "%d gates for %d episodes (one every 4)" % (gates, executed)
        assert re.search(r"iteration 1, drawer, sample 3/3", out), "no progress line of the last sample"
        # 5. Ctrl-C mid-episode: the robot stops, the sample is recorded as interrupted; --resume completes.
        code, out = Operator(w("train", "--config", "exp.yaml", "--out", "train2"), robot, work, interrupt_at=2).play()
        assert code == 130, "an interrupted train exited %d, not 130" % code
        assert "INTERRUPTED" in out
        watch = StateWatch(robot.state_endpoint)
        state = watch.latest()
        watch.close()
        assert not state["moving"], "the robot still moves after Ctrl-C"
        r = records(os.path.join(work, "train2"))
        assert r and "interrupted" in r[-1].get("robot_error", ""), "the interrupted sample: %s" % (r[-1] if r else None)
        code, out = Operator(w("train", "--resume", "train2"), robot, work).play()
        assert code == 0 and "the experiment is complete" in out, "resume exited %d" % code
        # Iteration 0's draws depend on the seeds alone: the resumed run drew what the uninterrupted one did.
        first = lambda rs: sorted((x["index"], x["psi"]) for x in rs if x["iteration"] == 0 and x["attempt"] == 0)  # noqa
        r2 = [x for x in records(os.path.join(work, "train2")) if not x.get("robot_error")]
        a_, b_ = first(records(os.path.join(work, "train"))), first(r2)
        assert a_ == b_, "the resumed run's iteration 0 differs from the uninterrupted run's"
        assert sorted({x["index"] for x in r2 if x["iteration"] == 1}) == [0, 1, 2], "iteration 1 incomplete"
        # 6. A scripted reset, screened like a sample: one that passes runs after each episode (no
        #    operator asked); one that fails the screen pauses the session, saying so.
        scripted_reset(w, robot, work, ep, psi)
        # 7. A camera nudged by 8 mm since the calibration: the first gate's check pauses the session.
        moved = RobotSide([whirl, "sim", "serve", "--task", task, "--manual-resets", "--tag-card", "--time-scale", "4",
                           "--shift-camera-mm", "8,0,0"])
        try:
            write_exp(work, "exp_moved.yaml", moved.endpoint, "drawer", "whirl1.yaml")
            code, out = Operator(w("train", "--config", "exp_moved.yaml", "--out", "train_moved"), moved, work).play()
        finally:
            moved.stop()
        assert code == 2, "train with a moved camera exited %d, not 2" % code
        assert "the calibration check did not pass" in out and "FAILED: the camera has moved" in out, out[-1500:]
        assert "continue with: whirl train --resume" in out
        assert not [x for x in records(os.path.join(work, "train_moved")) if x["executed"]], "a sample ran"
        print("live session: passed in %.0f s" % (time.monotonic() - started))
    finally:
        code = robot.stop()
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
