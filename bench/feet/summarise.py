#!/usr/bin/env python3
"""One JSON line for a dataset from the files bench/feet/run.sh left in FEET.

usage: summarise.py DATASET FEET THREADS

foot_skating is eval-motion's (mean horizontal speed of the feet while they are down, the take's
unit per second) and pfc EDGE's physical foot contact score, each averaged over the takes;
"x_real" divides by the real held-out takes' own mean (real.json: held-out takes scored against
the training takes). Per --clean-feet set: the contacts locked, the largest acceleration at a
contact's edge over the take's 95th percentile (the pop check, <= 1.5), and the points that
differ at all from the same takes generated without --clean-feet (only knees, ankles, toes may).
"""
import json
import os
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def mean(rows, key):
    values = [r[key] for r in rows if r.get(key) is not None]
    return sum(values) / len(values) if values else None


def changed_points(plain_dir, clean_dir):
    names = set()
    for t in load(os.path.join(clean_dir, "takes.json"))["takes"]:
        a = load(os.path.join(plain_dir, t["file"]))
        b = load(os.path.join(clean_dir, t["file"]))
        n = len(a["names"])
        for fa, fb in zip(a["frames"], b["frames"]):
            for p in range(n):
                if fa[3 * p:3 * p + 3] != fb[3 * p:3 * p + 3]:
                    names.add(a["names"][p])
    return sorted(names)


def main():
    dataset, feet, threads = sys.argv[1], sys.argv[2], int(sys.argv[3])
    real = load(os.path.join(feet, "real.json"))
    out = {"dataset": dataset, "threads": threads,
           "real": {"foot_skating": mean(real, "foot_skating"), "pfc": mean(real, "pfc")}}
    for mode in ["rnn_free", "rnn_prompted"]:
        for suffix in ["", "_clean"]:
            name = mode + suffix
            rows = load(os.path.join(feet, name + ".json"))
            m = {"foot_skating": mean(rows, "foot_skating"), "pfc": mean(rows, "pfc")}
            for key in ["foot_skating", "pfc"]:
                if m[key] is not None and out["real"][key]:
                    m[key + "_x_real"] = round(m[key] / out["real"][key], 3)
            if suffix:
                takes = load(os.path.join(feet, name, "takes.json"))["takes"]
                cleans = [t["clean_feet"] for t in takes]
                m["contacts"] = sum(c["contacts"] for c in cleans)
                m["edge_over_p95"] = round(max(c["edge_acceleration"] / c["acceleration_p95"] for c in cleans
                                               if c["acceleration_p95"] > 0), 3)
                m["changed_points"] = changed_points(os.path.join(feet, mode), os.path.join(feet, name))
            out[name] = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in m.items()}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
