#!/usr/bin/env python3
"""One JSON line per model from the files bench/quality/run.sh left in DIR/gen.

usage: summarise.py DATASET DIR PRESET THREADS AE_SECONDS RNN_SECONDS VAE_SECONDS

Every eval-motion file is an array with one object per take; each measure is averaged over the
takes (diversity is already one number per set; pose_diversity is the same with every frame
centred horizontally, so it compares movement, not where in the room the takes were captured). "real" is the held-out real takes scored
against the training takes: the number a perfect generator would get.
"""
import json
import os
import re
import sys

MEASURES = ["bone_length_spread", "bone_length_spread_ratio", "bone_off_fraction", "joint_off_fraction",
            "speed_ratio",
            "acceleration_ratio", "jerk_ratio", "stagnation", "fid_k", "fid_k_ratio", "diversity", "pose_diversity",
            "distance_to_source", "foot_skating_ratio"]


def load(path):
    with open(path) as f:
        return json.load(f)


def steps_trained(log_path):
    """Optimizer steps the run did, from its `choreo train` log (a time budget may end it early)."""
    try:
        with open(log_path) as f:
            text = f.read()
    except OSError:
        return None
    found = re.findall(r"ran out at step (\d+) of|: (\d+) steps in ", text)
    return int(next(x for x in found[-1] if x)) if found else None


def mean_of(rows):
    out = {}
    for key in MEASURES:
        values = [r[key] for r in rows if r.get(key) is not None]
        if values:
            out[key] = round(sum(values) / len(values), 4)
    return out


def joint_off(gen, name):
    """joint_off_fraction of the takes in gen/NAME scored against the training takes (run.sh's
    joints.json, one entry per take, its "file" in that folder); None without them."""
    path = gen + "joints.json"
    if not os.path.exists(path):
        return None
    rows = [r for r in load(path) if os.path.basename(os.path.dirname(r["file"])) == name]
    return mean_of(rows).get("joint_off_fraction")


def discrimination(gen, name):
    """The classifier test's accuracy, floor and first giveaway (discriminate_NAME.json); None
    when the run did not make it."""
    path = gen + "discriminate_" + name + ".json"
    if not os.path.exists(path):
        return None
    d = load(path)
    return {"accuracy": round(d["accuracy"], 3),
            "real_vs_real": d["real_vs_real"] and round(d["real_vs_real"], 3),
            "gives_away": [k["name"] for k in d["kinds"][:2]] + [p["name"] for p in d["points"][:2]]}


def with_joints(m, gen, name):
    """m with its joint_off_fraction replaced by the one against the training takes."""
    joints = joint_off(gen, name)
    if joints is not None:
        m["joint_off_fraction"] = joints
    return m


def main():
    dataset, d, preset, threads = sys.argv[1:5]
    t_ae, t_rnn, t_vae = (float(x) for x in sys.argv[5:8])
    gen = d + "/gen/"
    real = mean_of(load(gen + "real.json"))
    common = {"dataset": dataset, "preset": preset, "threads": int(threads)}

    def line(**kw):
        print(json.dumps({**common, **kw}), flush=True)

    line(model="real", what="held-out takes against the training takes", **real)
    # A family run.sh did not train (FAMILIES) left no files and gets no line.
    if os.path.exists(gen + "ae_eval.json"):
        pose_ae_line(gen, t_ae, line)
    if os.path.exists(gen + "rnn_free.json"):
        rnn_line(gen, t_rnn, real, line)
    if os.path.exists(gen + "vae_eval.json"):
        vae_line(gen, t_vae, line)


def pose_ae_line(gen, t_ae, line):
    ae = load(gen + "ae_eval.json")
    line(model="pose-ae", train_seconds=t_ae, train_steps=steps_trained(gen + "../ae.choreo.log"),
         heldout_mpjpe_mm=ae.get("mpjpe_mm"),
         heldout_frames=ae.get("frames"))


def rnn_line(gen, t_rnn, real, line):
    free = with_joints(mean_of(load(gen + "rnn_free.json")), gen, "rnn_free")
    prompted = with_joints(mean_of(load(gen + "rnn_prompted.json")), gen, "rnn_prompted")
    fid_real = real.get("fid_k")
    for name, m in (("free", free), ("prompted", prompted)):
        if fid_real and m.get("fid_k") is not None:
            m["fid_k_over_real"] = round(m["fid_k"] / fid_real, 3)
        for key in ("diversity", "pose_diversity"):
            if real.get(key) and m.get(key) is not None:
                m[key + "_over_real"] = round(m[key] / real[key], 3)
    free["discriminate"] = discrimination(gen, "rnn_free")
    prompted["discriminate"] = discrimination(gen, "rnn_prompted")
    line(model="rnn", train_seconds=t_rnn, train_steps=steps_trained(gen + "../rnn.choreo.log"),
         unprompted=free, prompted=prompted)


def vae_line(gen, t_vae, line):
    vae = load(gen + "vae_eval.json")
    sigmas = ["0", "0.5", "1", "2", "3", "4"]
    dist = {s: mean_of(load(gen + "vary_" + s + ".json")).get("distance_to_source") for s in sigmas}
    monotone = all(dist[a] is not None and dist[b] is not None and dist[a] <= dist[b]
                   for a, b in zip(sigmas, sigmas[1:]))
    ratio = dist["3"] / dist["0.5"] if dist["0.5"] else None
    sample = with_joints(mean_of(load(gen + "sample.json")), gen, "sample")
    sample["discriminate"] = discrimination(gen, "sample")
    joints = {s: joint_off(gen, "vary_" + s) for s in ("0", "1", "3")}
    line(model="seq-vae", train_seconds=t_vae, train_steps=steps_trained(gen + "../vae.choreo.log"),
         heldout_recon_mm=vae.get("mpjpe_mm"),
         # The encoder's μ alone, where the model refines its latents (refine_steps).
         heldout_recon_encoder_mm=vae.get("encoder_mpjpe_mm"),
         distance_to_source=dist, sigma3_over_sigma05=ratio and round(ratio, 3),
         monotone=monotone, vary_joint_off_fraction=joints, sample=sample)


if __name__ == "__main__":
    main()
