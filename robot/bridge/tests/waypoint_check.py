#!/usr/bin/env python3
"""How many of the learner's screened trajectories the bridge can send to stretch_body within its
path tolerance (stretch_backend.choose_waypoints: waypoints >= 0.85 s apart, every point dropped
within 5 mm / 0.01 rad of the line between those sent). Reads the trajectories `whirl dry-run
--wire FILE` writes, with the joint units of the robot's URDF.

Usage: waypoint_check.py --urdf assets/stretch/stretch.urdf WIRE.jsonl [WIRE.jsonl ...]
"""

import argparse
import collections
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from whirl_bridge.stretch_backend import PATH_TOLERANCE, choose_waypoints  # noqa: E402
from whirl_bridge.urdf import read_urdf_joints  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--urdf", required=True)
    ap.add_argument("wire", nargs="+")
    a = ap.parse_args()
    units = {j.name: j.unit for j in read_urdf_joints(a.urdf)}
    for path in a.wire:
        counts, kept, why = collections.Counter(), [], collections.Counter()
        with open(path) as f:
            for line in f:
                if not line.strip():
                    continue
                t = json.loads(line)["trajectory"]
                times = [p["t"] for p in t["points"]]
                qs = [p["q"] for p in t["points"]]
                tol = [PATH_TOLERANCE.get(units.get(n, ""), 0.0) for n in t["joints"]]
                keep, reason = choose_waypoints(times, qs, tol)
                counts["sendable" if keep else "refused"] += 1
                if keep:
                    kept.append((len(keep), len(times)))
                else:
                    why["off the path" if "times the tolerance" in reason else "points too close"] += 1
        n = sum(counts.values())
        print("%s: %d trajectories, %d sendable to stretch_body within %.0f mm / %.2f rad, %d refused %s" % (
            path, n, counts["sendable"], PATH_TOLERANCE["m"] * 1e3, PATH_TOLERANCE["rad"], counts["refused"],
            dict(why)))
        if kept:
            print("  waypoints sent: median %d of median %d points" % (
                sorted(k for k, _ in kept)[len(kept) // 2], sorted(p for _, p in kept)[len(kept) // 2]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
