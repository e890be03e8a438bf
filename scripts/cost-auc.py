#!/usr/bin/env python3
"""The cost's iteration-0 AUC of a `whirl study` folder: how well each method's cost separates the
samples that succeeded from those that failed, before any fitting (docs/results.md).

For each instance-run (seed, method, task) with both outcomes at iteration 0, the pairs (a success,
a failure) are counted where the success costs less (a tie counts half). The AUC of a method,
task type and split pools those pairs over the instance-runs (pair-weighted), so a run with more
pairs weighs more. WHIRL's cost is the agent-agnostic one; "no agent-agnostic"'s the raw one; the
two share iteration 0's samples and episodes, so their AUCs differ by the cost alone.

Usage: scripts/cost-auc.py STUDY_DIR [--json OUT]
"""

import argparse
import collections
import glob
import json
import os
import sys

METHOD_DIRS = {"whirl": "WHIRL", "no_exploration": "no exploration", "no_agent_agnostic": "no agent-agnostic",
               "bc": "BC"}


def splits_of(study):
    """task -> (type, split), from results.json's per-seed prior summaries."""
    with open(os.path.join(study, "results.json")) as f:
        per_seed = json.load(f)["about"]["per_seed"]
    out = {}
    for seed in per_seed.values():
        for task, p in seed.get("prior", {}).items():
            out[task] = (p["type"], p["split"])
    return out


def iteration0_by_task(record):
    """(task, (cost, success)) of each executed, labelled sample of iteration 0 in one record."""
    with open(record) as f:
        for line in f:
            if not line.strip():
                continue
            r = json.loads(line)
            if r["iteration"] == 0 and r["executed"] and r.get("success") is not None and not r.get("robot_error"):
                yield r["task"], (r["cost"], r["success"])


def pairs(samples):
    """(concordant pairs, all pairs) of one instance-run: a success costing less than a failure."""
    wins = [c for c, s in samples if s]
    losses = [c for c, s in samples if not s]
    good = sum((1.0 if w < l else 0.5 if w == l else 0.0) for w in wins for l in losses)
    return good, len(wins) * len(losses)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study")
    ap.add_argument("--json")
    a = ap.parse_args()
    kind = splits_of(a.study)
    good = collections.defaultdict(float)
    total = collections.defaultdict(int)
    runs = collections.defaultdict(int)
    for record in sorted(glob.glob(os.path.join(a.study, "seed_*", "*", "*", "record.jsonl"))):
        method = METHOD_DIRS.get(record.split(os.sep)[-3])
        if method is None:
            continue
        by_task = collections.defaultdict(list)
        for task, sample in iteration0_by_task(record):
            by_task[task].append(sample)
        for task, samples in by_task.items():
            g, n = pairs(samples)
            if n == 0 or task not in kind:
                continue
            key = (method, kind[task][0], kind[task][1])
            good[key] += g
            total[key] += n
            runs[key] += 1
    if not total:
        print("%s: no instance-run with both outcomes at iteration 0" % a.study)
        return 1
    table = {}
    print("%-18s %-11s %-5s %6s %6s %6s" % ("method", "type", "split", "AUC", "pairs", "runs"))
    for key in sorted(total):
        auc = good[key] / total[key]
        table.setdefault(key[0], {}).setdefault(key[1], {})[key[2]] = {"auc": auc, "pairs": total[key],
                                                                       "runs": runs[key]}
        print("%-18s %-11s %-5s %6.3f %6d %6d" % (key + (auc, total[key], runs[key])))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"command": " ".join(sys.argv), "auc": table}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
