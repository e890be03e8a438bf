#!/usr/bin/env python3
"""Several robots for one experiment (docs/learner.md, "Several robots"): `whirl train` with
`robots:`, one `whirl sim serve` per kitchen, each a child process on loopback started and stopped
by PID.

  equal   one server per task: the record, sorted by (iteration, task, sample), equals the
          in-process run's byte for byte.
  faults  the same tasks, with a second server in the first task's kitchen. Mid-episode one of
          the first task's servers is killed (SIGKILL) for good, and one of the second task's is
          killed and started again on the same ports a few seconds later. The learner does not
          stop: each sample in flight is recorded as not executed and dealt again (to the first
          kitchen's other robot; to the second kitchen's robot when it is back), the other
          kitchens' samples go on meanwhile, and the record, without the robot_error lines and
          sorted, equals the in-process run's, no sample lost or twice.

Usage: robots.py equal|faults --whirl WHIRL --tasks-dir DIR [--json OUT]
"""

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from linkpeer import RobotSide, StateWatch  # noqa: E402

TASKS = ["drawer_a", "door_a", "dishwasher_a", "drawer_d"]  # three kitchens to train in, one test instance
WHIRL_YAML = "iterations: 2\nsamples: 6\nelites: 2\ntest_samples: 2\ncvae: {epochs: 20}\n"


def records(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def lines(path):
    with open(path) as f:
        return [line for line in f if line.strip()]


def sort_key(line):
    r = json.loads(line)
    return (r["iteration"], r["task"], r["index"], r["attempt"])


def write_experiment(work, name, robots, task_files):
    with open(os.path.join(work, "exp_%s.yaml" % name), "w") as f:
        if robots is None:
            f.write("robot: simulated\n")
        else:
            f.write("robots:\n")
            for endpoint, tasks in robots:
                f.write("  - {connect: \"%s\", tasks: [%s]}\n" % (endpoint, ", ".join(tasks)))
            f.write("robot_wait_s: 120\n")
        f.write("tasks: [%s]\nwhirl: whirl.yaml\nseed: 7\ncalibration_poses: 8\nsession_gap: false\n" %
                ", ".join(task_files))


def reference(args, work, task_files):
    write_experiment(work, "sim", None, task_files)
    run = subprocess.run([args.whirl, "train", "--config", "exp_sim.yaml", "--out", "ref"], cwd=work,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert run.returncode == 0, run.stdout
    return sorted(lines(os.path.join(work, "ref", "experiment", "record.jsonl")), key=sort_key)


def serve(args, task_file, bind=None):
    argv = [args.whirl, "sim", "serve", "--task", task_file, "--time-scale", str(args.time_scale)]
    if bind is None:
        return RobotSide(argv)
    return RobotSide(argv, bind, replace_bind=True)


def equal(args, work, task_files, ref):
    servers = [serve(args, t) for t in task_files]
    try:
        write_experiment(work, "link", [(s.endpoint, [n]) for s, n in zip(servers, TASKS)], task_files)
        t0 = time.monotonic()
        run = subprocess.run([args.whirl, "train", "--config", "exp_link.yaml", "--out", "link"], cwd=work,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        seconds = time.monotonic() - t0
        assert run.returncode == 0, run.stdout
    finally:
        codes = [s.stop() for s in servers]
    assert codes == [0] * len(servers), "a server did not exit 0 on SIGTERM: %s" % codes
    got = lines(os.path.join(work, "link", "experiment", "record.jsonl"))
    assert all("robot_error" not in line for line in got), "a robot was lost in a run with no faults"
    in_order = [sort_key(line) for line in got]
    interleaved = in_order != sorted(in_order)
    assert sorted(got, key=sort_key) == ref, \
        "the record of %d robots, sorted, differs from the in-process run's (%d vs %d lines)" % (
            len(servers), len(got), len(ref))
    # All robots executed at once: the record is not in the in-process order.
    assert interleaved, "the record is in the in-process order: were the robots dealt samples one after another?"
    print("equal: %d robots, %d lines in %.0f s, finished out of order, sorted equal to the in-process run's" %
          (len(servers), len(got), seconds))
    return {"robots": len(servers), "lines": len(got), "seconds": seconds}


def wait_moving(watch, timeout_s):
    return watch.wait(lambda s: s["moving"], timeout_s)


def faults(args, work, task_files, ref):
    rng = random.Random(args.seed)
    # Robot 0 and 1 in drawer_a's kitchen, 2 in door_a's, then one per remaining task.
    servers = [serve(args, task_files[0]), serve(args, task_files[0])] + [serve(args, t) for t in task_files[1:]]
    names = [TASKS[0], TASKS[0]] + TASKS[1:]
    record = os.path.join(work, "faults", "experiment", "record.jsonl")
    learner = None
    try:
        write_experiment(work, "faults", [(s.endpoint, [n]) for s, n in zip(servers, names)], task_files)
        learner = subprocess.Popen([args.whirl, "train", "--config", "exp_faults.yaml", "--out", "faults"], cwd=work,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # Robot 0 killed for good mid-episode.
        watch = StateWatch(servers[0].state_endpoint)
        assert wait_moving(watch, 300), "robot 0 never moved"
        time.sleep(rng.uniform(0.0, 0.3))
        servers[0].kill()
        watch.close()
        # Robot 2 killed mid-episode, started again on the same ports after 5 s.
        watch = StateWatch(servers[2].state_endpoint)
        assert wait_moving(watch, 120), "robot 2 never moved"
        time.sleep(rng.uniform(0.0, 0.3))
        port = servers[2].endpoint.rsplit(":", 1)[1]
        bind = ["--bind", "tcp://127.0.0.1:%s" % port, "--state-port", str(servers[2].state_port)]
        servers[2].kill()
        watch.close()
        before = len(lines(record))
        time.sleep(5.0)
        during = [x for x in lines(record)[before:] if "robot_error" not in json.loads(x)]
        servers[2] = serve(args, task_files[1], bind)
        out, _ = learner.communicate(timeout=1200)
        assert learner.returncode == 0, "the learner stopped (%s):\n%s" % (learner.returncode, out)
        print("".join(line + "\n" for line in out.splitlines() if "robots:" in line), end="")
    finally:
        if learner is not None and learner.poll() is None:
            learner.kill()
        codes = [s.stop() for s in servers[1:]]
    assert codes == [0] * len(codes), "a server did not exit 0 on SIGTERM: %s" % codes
    got = lines(record)
    lost = [json.loads(x) for x in got if "robot_error" in json.loads(x)]
    kept = [x for x in got if "robot_error" not in json.loads(x)]
    keys = [sort_key(x) for x in kept]
    assert len(keys) == len(set(keys)), "a sample was recorded twice"
    assert sorted({r["task"] for r in lost}) == sorted({TASKS[0], TASKS[1]}), \
        "expected a sample in flight recorded as not executed on %s and %s, got %s" % (
            TASKS[0], TASKS[1], [r["task"] for r in lost])
    others = {json.loads(x)["task"] for x in during}
    assert others - {TASKS[1]}, "no other kitchen's sample was recorded while %s's robot was down" % TASKS[1]
    assert TASKS[1] not in others, "%s was recorded while its only robot was down" % TASKS[1]
    assert "answers again" in out and "lost during task" in out, out
    assert sorted(kept, key=sort_key) == ref, \
        "the record after the kills, sorted, differs from the in-process run's (%d vs %d lines)" % (len(kept), len(ref))
    print("faults: robot 0 (%s) killed for good, robot 2 (%s) killed and back after 5 s: %d samples in flight "
          "recorded as not executed and dealt again; %d samples of the other kitchens recorded meanwhile; the "
          "record of %d samples, sorted, equals the in-process run's" % (TASKS[0], TASKS[1], len(lost), len(during), len(kept)))
    return {"lost_lines": len(lost), "recorded_during_outage": len(during), "samples": len(kept)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["equal", "faults"])
    ap.add_argument("--whirl", required=True)
    ap.add_argument("--tasks-dir", required=True)
    ap.add_argument("--time-scale", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    args = ap.parse_args()
    args.whirl = os.path.abspath(args.whirl)
    task_files = [os.path.join(os.path.abspath(args.tasks_dir), t + ".yaml") for t in TASKS]
    work = tempfile.mkdtemp(prefix="whirl-robots-")
    try:
        with open(os.path.join(work, "whirl.yaml"), "w") as f:
            f.write(WHIRL_YAML)
        ref = reference(args, work, task_files)
        result = (equal if args.mode == "equal" else faults)(args, work, task_files, ref)
        if args.json:
            with open(args.json, "w") as f:
                json.dump(result, f)
    finally:
        if args.keep:
            print("work folder: %s" % work)
        else:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
