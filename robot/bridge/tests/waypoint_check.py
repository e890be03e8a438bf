#!/usr/bin/env python3
"""What the bridge sends stretch_body for the learner's screened trajectories: the waypoints
(stretch_backend.choose_waypoints: the path's corners, every point dropped within 5 mm / 0.01 rad
of the line between those sent) and how much slower the robot moves than the trajectory asked
(waypoint_times: intervals stretched to 0.85 s). Reads the trajectories `whirl dry-run --wire
FILE` writes, with the joint units of the robot's URDF.

Usage: waypoint_check.py --urdf assets/stretch/stretch.urdf WIRE.jsonl [WIRE.jsonl ...]
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from whirl_bridge.stretch_backend import PATH_TOLERANCE, choose_waypoints, waypoint_times  # noqa: E402
from whirl_bridge.urdf import read_urdf_joints  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--urdf", required=True)
    ap.add_argument("wire", nargs="+")
    a = ap.parse_args()
    units = {j.name: j.unit for j in read_urdf_joints(a.urdf)}
    for path in a.wire:
        rows = []
        with open(path) as f:
            for line in f:
                if not line.strip():
                    continue
                t = json.loads(line)["trajectory"]
                times = [p["t"] for p in t["points"]]
                qs = [p["q"] for p in t["points"]]
                tol = [PATH_TOLERANCE.get(units.get(n, ""), 0.0) for n in t["joints"]]
                keep = choose_waypoints(times, qs, tol)
                at = waypoint_times(times, keep)
                rows.append((len(times), len(keep), times[-1], at[-1]))
        if not rows:
            print("%s: no trajectory" % path)
            continue
        med = lambda xs: sorted(xs)[len(xs) // 2]  # noqa: E731
        print("%s: %d trajectories; points per trajectory median %d, waypoints sent median %d (max %d); "
              "duration planned median %.2f s, sent median %.2f s (slowest %.2fx)" % (
                  path, len(rows), med([r[0] for r in rows]), med([r[1] for r in rows]), max(r[1] for r in rows),
                  med([r[2] for r in rows]), med([r[3] for r in rows]), max(r[3] / r[2] for r in rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
