#!/usr/bin/env python3
"""Throughput of several robots for one learner (docs/learner.md, "Several robots"): the same
`whirl train` experiment on drawer_a with one `whirl sim serve` in its kitchen, then with two,
each a child process on loopback. The samples per minute are counted from the record's lines as
they appear (from the first to the last, so the set-up is left out and the fits between
iterations are in).

Usage: bench_robots.py --whirl build/apps/whirl [--servers 1,2] [--time-scale 1] [--samples 10]
                       [--iterations 2] [--json OUT]
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "link"))
from linkpeer import RobotSide  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def cpu_s(pid):
    """User + system CPU seconds of a process so far (/proc/PID/stat), or None once it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def run(args, work, n):
    task = os.path.abspath(os.path.join(ROOT, "assets", "tasks", "drawer_a.yaml"))
    serve = [args.whirl, "sim", "serve", "--task", task, "--time-scale", str(args.time_scale)]
    servers = [RobotSide(serve) for _ in range(n)]
    out = os.path.join(work, "run%d" % n)
    try:
        with open(os.path.join(work, "exp%d.yaml" % n), "w") as f:
            f.write("robots:\n")
            for s in servers:
                f.write("  - {connect: \"%s\", tasks: [drawer_a]}\n" % s.endpoint)
            f.write("tasks: [%s]\nwhirl: whirl.yaml\nseed: 3\ncalibration_poses: 8\nsession_gap: false\n" % task)
        learner = subprocess.Popen([args.whirl, "train", "--config", "exp%d.yaml" % n, "--out", out], cwd=work,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        record = os.path.join(out, "experiment", "record.jsonl")
        seen, times, cpu = 0, [], []  # per line: when it appeared, the learner's CPU then
        while learner.poll() is None:
            if os.path.exists(record):
                with open(record) as f:
                    count = sum(1 for line in f if line.strip())
                now, used = time.monotonic(), cpu_s(learner.pid)
                times += [now] * (count - seen)
                cpu += [used] * (count - seen)
                seen = count
            time.sleep(0.05)
        text = learner.stdout.read()
        assert learner.returncode == 0, text
    finally:
        for s in servers:
            s.stop()
    with open(record) as f:
        lines = [json.loads(line) for line in f if line.strip()]
    executed = sum(1 for r in lines if r.get("executed"))
    span = times[-1] - times[0]
    # The first line appears when the first sample is done: the span covers executed - 1 samples' time.
    per_minute = (executed - 1) / span * 60.0
    # The learner's CPU per sample over the same span: screen, link, masks, cost, fits, record.
    learner_cpu = (cpu[-1] - cpu[0]) / (executed - 1) if None not in (cpu[0], cpu[-1]) else float("nan")
    print("%d server(s): %d samples executed (%d lines) in %.1f s: %.2f samples per minute; the learner's CPU "
          "%.3f s a sample" % (n, executed, len(lines), span, per_minute, learner_cpu), flush=True)
    return {"servers": n, "executed": executed, "lines": len(lines), "span_s": span, "per_minute": per_minute,
            "learner_cpu_s_per_sample": learner_cpu}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--whirl", required=True)
    ap.add_argument("--servers", default="1,2")
    ap.add_argument("--time-scale", type=float, default=1.0)
    ap.add_argument("--samples", type=int, default=10)
    ap.add_argument("--iterations", type=int, default=2)
    ap.add_argument("--json")
    args = ap.parse_args()
    args.whirl = os.path.abspath(args.whirl)
    work = tempfile.mkdtemp(prefix="whirl-bench-robots-")
    try:
        with open(os.path.join(work, "whirl.yaml"), "w") as f:
            f.write("iterations: %d\nsamples: %d\nelites: 3\ntest_samples: 1\n" % (args.iterations, args.samples))
        results = [run(args, work, int(n)) for n in args.servers.split(",")]
    finally:
        shutil.rmtree(work, ignore_errors=True)
    base = results[0]["per_minute"]
    for r in results:
        r["ratio"] = r["per_minute"] / base
        print("%d server(s): %.2f x the samples per minute of %d" % (r["servers"], r["ratio"], results[0]["servers"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"time_scale": args.time_scale, "samples": args.samples, "iterations": args.iterations,
                       "results": results}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
