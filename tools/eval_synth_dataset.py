#!/usr/bin/env python3
"""Builds a labelled replay dataset from `workzone synth` drives, in the layout calibrate/ablate/eval read:

    OUT/annotations.json          {"synth_<scenario>_<seed>.mp4": {state: [[start, end], ...]}}
    OUT/traces/<stem>.jsonl       perception trace of each drive (the calibrate/ablate input)

    python3 tools/eval_synth_dataset.py --cli build/dev/bin/workzone --out /tmp/synth_ds --clips 40
"""
import argparse
import json
import os
import shutil
import subprocess
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--clips", type=int, default=40)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--scenarios", default="default,two-zones,no-workzone,short")
    ap.add_argument("--synth-args", default="", help="extra `workzone synth` options, e.g. noise levels")
    a = ap.parse_args()
    scenarios = a.scenarios.split(",")
    os.makedirs(os.path.join(a.out, "traces"), exist_ok=True)
    gt = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(a.clips):
            seed = a.first_seed + i
            scenario = scenarios[i % len(scenarios)]
            stem = "synth_%s_%d" % (scenario.replace("-", "_"), seed)
            d = os.path.join(tmp, stem)
            subprocess.run([a.cli, "synth", "--out", d, "--no-video", "--seed", str(seed), "--scenario", scenario]
                           + a.synth_args.split(),
                           check=True, stdout=subprocess.DEVNULL)
            with open(os.path.join(d, "ground_truth.json")) as f:
                (value,) = json.load(f).values()
            gt[stem + ".mp4"] = value
            shutil.copy(os.path.join(d, "perception.jsonl"), os.path.join(a.out, "traces", stem + ".jsonl"))
    with open(os.path.join(a.out, "annotations.json"), "w") as f:
        json.dump(gt, f, indent=1, sort_keys=True)
    print("wrote %d clips to %s" % (len(gt), a.out))


if __name__ == "__main__":
    main()
