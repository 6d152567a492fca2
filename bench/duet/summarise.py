#!/usr/bin/env python3
"""bench/duet/run.sh's figures as one JSON object: per generated role, each held-out couple's
placement and facing error beside the uncoordinated baseline, and the couple's measures as
ratios to the real couple's; then the generated dancers' own dance (bones, joints, speed, jerk)
against the real held-out dancers of that role. Targets of issue 34 are checked in "met"."""
import glob
import json
import os
import sys

out, threads = sys.argv[1], int(sys.argv[2])


def load(path):
    with open(path) as f:
        return json.load(f)


summary = {"threads": threads, "couples": {}, "roles": {}}
if os.path.exists(os.path.join(out, "train_time.json")):
    summary.update(load(os.path.join(out, "train_time.json")))
for role_index, role in enumerate(["follow", "lead"]):
    rows = []
    for path in sorted(glob.glob(os.path.join(out, "eval", "couple_*.json"))):
        name = os.path.basename(path)
        gen = load(path)[role_index]
        real = load(os.path.join(out, "eval", "real_" + name))[0]
        e, u = gen["placement_error"], gen["uncoordinated_error"]
        row = {
            "couple": name[:-5],
            "placement": e["position"], "placement_uncoordinated": u["position"],
            "placement_ratio": e["position"] / u["position"],
            "facing_deg": e["facing_deg"], "facing_uncoordinated_deg": u["facing_deg"],
            "facing_ratio": e["facing_deg"] / u["facing_deg"],
            "distance_ratio": gen["distance"] / real["distance"],
            "coupling": gen["coupling"], "coupling_real": real["coupling"],
            "coupling_ratio": gen["coupling"] / real["coupling"] if real["coupling"] > 0 else None,
            "clash": gen["clash"], "clash_real": real["clash"],
            "hand_hold": gen["hand_hold"], "hand_hold_real": real["hand_hold"],
        }
        rows.append(row)
    mean = lambda k: sum(r[k] for r in rows if r[k] is not None) / max(1, sum(r[k] is not None for r in rows))
    agg = {k: mean(k) for k in rows[0] if k != "couple"} if rows else {}
    solo = load(os.path.join(out, "eval", f"solo_{role}.json"))
    smean = lambda k: sum(s[k] for s in solo if s[k] is not None) / len(solo)
    own = {k: smean(k) for k in ["bone_off_fraction", "joint_off_fraction", "speed_ratio", "jerk_ratio",
                                 "stagnation", "foot_skating_ratio"]}
    met = {
        "placement <= 0.7x uncoordinated": agg["placement_ratio"] <= 0.7,
        "facing <= 0.7x uncoordinated": agg["facing_ratio"] <= 0.7,
        "distance 0.85-1.15x": 0.85 <= agg["distance_ratio"] <= 1.15,
        "coupling >= 0.7x": agg["coupling_ratio"] is not None and agg["coupling_ratio"] >= 0.7,
        "clash <= 2x real": agg["clash"] <= max(2 * agg["clash_real"], 0.0),
        "hands within +-15 points": abs(agg["hand_hold"] - agg["hand_hold_real"]) <= 0.15,
    }
    summary["roles"][role] = {"mean": agg, "own_dance": own, "met": met}
    summary["couples"][role] = rows
live = os.path.join(out, "eval", "live.jsonl")
if os.path.exists(live):
    rows = [json.loads(line) for line in open(live) if line.strip()]
    keys = ["placement_ratio", "facing_ratio", "step_ms_mean", "step_ms_max", "dropped", "coupling", "coupling_real",
            "clash", "hand_hold", "hand_hold_real"]
    summary["live"] = {k: sum(r[k] for r in rows) / len(rows) for k in keys}
    summary["live"]["step_ms_max"] = max(r["step_ms_max"] for r in rows)
    summary["live"]["distance_ratio"] = sum(r["distance"] / r["distance_real"] for r in rows) / len(rows)
print(json.dumps(summary, indent=1))
