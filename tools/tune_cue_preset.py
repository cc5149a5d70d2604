#!/usr/bin/python3
"""Grid search behind kCueTemporalPreset (src/workzone/detect/cue_detector.hpp).

Scores every combination of cue-group weights, crowd gain, EMA and state-machine thresholds on recorded
perception traces against state labels, with a 2-fold split of the work-zone clips (the no-work-zone clips
are in both folds), and prints the configurations that reach every zone in both folds with no INSIDE and
no APPROACHING on a negative clip, best mean frame accuracy first. `workzone calibrate` searches the
thresholds but not the cue scoring; this script covers both, with the temporal rules of
tools/reference_temporal.py (checked frame for frame against the C++ core by tests/pipeline/cli_test.cpp).

Usage:
  workzone run --input ../shared/data/clips --config NOSPEED.yaml --out TRACES -j 2   (and negatives/)
  tune_cue_preset.py tests/data/labels/clips.json TRACES [--fold-a boston,chicago,...]
TRACES holds <stem>/perception.jsonl per clip. Metrics: frame accuracy over the four states (per clip,
then mean), INSIDE event recall/precision (an event matches when it overlaps a labelled INSIDE interval).
"""
import argparse
import itertools
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference_temporal import DEFAULTS, states  # noqa: E402

GRID = dict(channelization=[3, 4, 5], others=[0.25, 0.5, 1.0], crowd_gain=[0.15, 0.25, 0.4],
            ema_beta=[0.03, 0.05], approach=[0.1, 0.15, 0.2], entry=[0.45, 0.5, 0.55, 0.6],
            exit=[0.25, 0.3, 0.35, 0.4], confirm=[2.0, 3.0])


def labels_of(intervals, n):
    lab = ["OUTSIDE"] * n
    for state, spans in intervals.items():
        for a, b in spans:
            for i in range(a, min(b + 1, n)):
                lab[i] = state.upper()
    return lab


def segments(seq, state):
    out, start = [], None
    for i, s in enumerate(seq + ["#"]):
        if s == state and start is None:
            start = i
        if s != state and start is not None:
            out.append((start, i - 1))
            start = None
    return out


def score(clips, cfg):
    accs, hit, gt_n, matched, pred_n, neg_inside, neg_approach = [], 0, 0, 0, 0, 0, 0
    for records, intervals in clips:
        pred = [s for _, s in states(records, cfg)]
        lab = labels_of(intervals, len(pred))
        g, p = segments(lab, "INSIDE"), segments(pred, "INSIDE")
        if not g:
            neg_inside += len(p)
            neg_approach += len(segments(pred, "APPROACHING"))
            continue
        accs.append(sum(a == b for a, b in zip(pred, lab)) / len(lab))
        gt_n, pred_n = gt_n + len(g), pred_n + len(p)
        hit += sum(any(c <= b and d >= a for c, d in p) for a, b in g)
        matched += sum(any(c <= b and d >= a for a, b in g) for c, d in p)
    return (sum(accs) / len(accs), hit / max(gt_n, 1), matched / max(pred_n, 1), neg_inside, neg_approach)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("labels")
    ap.add_argument("traces")
    ap.add_argument("--fold-a", default="boston,chicago,denver,indianapolis,phoenix")
    ap.add_argument("--top", type=int, default=15)
    args = ap.parse_args()
    fold_a = set(args.fold_a.split(","))
    folds = {"A": [], "B": []}
    for video, intervals in json.load(open(args.labels)).items():
        stem = os.path.splitext(video)[0]
        path = os.path.join(args.traces, stem, "perception.jsonl")
        if not os.path.exists(path):
            print(f"skipping {stem}: no trace at {path}", file=sys.stderr)
            continue
        records = [json.loads(line) for line in open(path) if line.strip()]
        clip = (records, intervals)
        if not intervals.get("inside"):
            folds["A"].append(clip)
            folds["B"].append(clip)
        else:
            folds["A" if stem in fold_a else "B"].append(clip)
    rows = []
    for combo in itertools.product(*GRID.values()):
        p = dict(zip(GRID, combo))
        cfg = dict(DEFAULTS, ema_beta=p["ema_beta"], approach=p["approach"], entry=p["entry"], exit=p["exit"],
                   confirm=p["confirm"], timeout=40.0, crowd_gain=p["crowd_gain"],
                   weights=dict(channelization=p["channelization"], signage=1.0, equipment=p["others"],
                                personnel=p["others"]))
        a, b = score(folds["A"], cfg), score(folds["B"], cfg)
        clean = a[1] == b[1] == 1.0 and a[3] + a[4] + b[3] + b[4] == 0
        rows.append((clean, (a[0] + b[0]) / 2, p, a, b))
    rows.sort(key=lambda r: (r[0], r[1]), reverse=True)
    for clean, acc, p, a, b in rows[:args.top]:
        fmt = lambda s: "acc %.3f rec %.2f prec %.2f negIN %d negAPP %d" % s  # noqa: E731
        print(("ok  " if clean else "--  ") + "mean acc %.3f  %s  | A %s | B %s" % (acc, p, fmt(a), fmt(b)))


if __name__ == "__main__":
    main()
