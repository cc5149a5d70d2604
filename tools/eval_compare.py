#!/usr/bin/env python3
"""Cross-checks `workzone eval` against tools/eval_reference.py on random GT/prediction pairs.

    python3 tools/eval_compare.py --cli build/dev/bin/workzone [--trials 20] [--videos 40] [--seed 1]

Each trial writes a random annotation file and random predictions (timeline directories with every naming
convention, single CSVs, or the JSON form; strides, shuffled rows, duplicate frames, alias and unknown
labels, missing time_sec, overlapping and swapped intervals, empty and missing videos), runs both
implementations and compares every per-video and summary value. Exits 1 on any difference > --tol.
"""
import argparse
import json
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eval_reference  # noqa: E402

STATES = ["outside", "approaching", "inside", "exiting"]
SPELL = {
    "outside": ["OUTSIDE", "outside", "OUT", "out"],
    "approaching": ["APPROACHING", "Approach", "approaching"],
    "inside": ["INSIDE", "in", "Inside"],
    "exiting": ["EXITING", "exit", "Exiting"],
}


def random_segments(rng, length, mean_len):
    segs, f = [], 0
    while f < length:
        n = max(1, int(rng.expovariate(1.0 / mean_len)))
        segs.append((rng.choice(STATES) if rng.random() < 0.4 else STATES[len(segs) % 4], f, min(length, f + n) - 1))
        f += n
    return segs


def random_gt(rng):
    length = rng.randint(50, 1500)
    gt = {s: [] for s in STATES}
    for s, a, b in random_segments(rng, length, rng.choice([30, 80, 200])):
        if rng.random() < 0.05:
            continue  # a gap: painted outside
        if rng.random() < 0.05 and a > 0:
            a -= 1  # a one-frame overlap with the previous segment
        gt[s].append([b, a] if rng.random() < 0.05 else [a, b])
    if rng.random() < 0.05:
        gt = {s: [] for s in STATES}
    if rng.random() < 0.05:
        gt["exiting"] = None
    return gt, length


def random_rows(rng, length):
    stride = rng.choice([1, 1, 2, 3, 5])
    segs = random_segments(rng, length + rng.randint(-40, 40), rng.choice([5, 40, 150]))
    fps = rng.choice([30.0, 29.97, 15.0, 10.0])
    rows = []
    start = rng.choice([0, 0, 0, rng.randint(1, 20)])
    for s, a, b in segs:
        for f in range(a, b + 1):
            if f < start or (f - start) % stride:
                continue
            label = rng.choice(SPELL[s]) if rng.random() > 0.01 else "UNKNOWN"
            rows.append((f, round(f / fps + rng.uniform(-0.002, 0.002), 4), label))
    if not rows:
        rows.append((0, 0.0, "OUTSIDE"))
    if rng.random() < 0.1:
        rows.append(rng.choice(rows))  # a duplicated frame
    if rng.random() < 0.2:
        rng.shuffle(rows)
    return rows


def write_csv(path, rows, with_time, rng):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        if with_time:
            f.write(rng.choice(["frame,time_sec,state,c_yolo,c_fused,c_ema\n", "Frame,Time_Sec,State\n"]))
        else:
            f.write("Frame,State,Score\n")
        for fr, t, lab in rows:
            f.write("%d,%s,%s%s\n" % (fr, t, lab, ",0.1,0.2,0.3" if with_time else "") if with_time else
                    "%d,%s,0.5\n" % (fr, lab))


def make_trial(rng, root, n_videos):
    gt, preds_json = {}, {}
    pred_dir = os.path.join(root, "pred")
    form = rng.choice(["dir", "dir", "json", "single"])
    for i in range(n_videos):
        stem = "vid_%03d_snippet" % i
        g, length = random_gt(rng)
        gt[stem + ".mp4"] = g
        if rng.random() < 0.08:
            continue  # no prediction
        rows = random_rows(rng, length)
        with_time = rng.random() > 0.1
        if form == "json":
            states = {}
            for s, a, b in random_segments(rng, length, 60):
                states.setdefault(rng.choice(SPELL[s]), []).append([a, b] if rng.random() > 0.05 else [b, a])
            preds_json[stem + ".mp4"] = {"fps": rng.choice([30, 29.97, None]), "states": states, "detections": []}
            continue
        naming = rng.choice(["%s_timeline.csv", "%s/timeline.csv", "sota_%s.csv", "%s_timeline_fusion.csv"])
        if form == "single":
            path = os.path.join(pred_dir, "%s_timeline.csv" % stem)
            write_csv(path, rows, with_time, rng)
            break
        write_csv(os.path.join(pred_dir, naming % stem), rows, with_time, rng)
    gt_path = os.path.join(root, "gt.json")
    with open(gt_path, "w") as f:
        json.dump(gt, f)
    if form == "json":
        pred_path = os.path.join(root, "pred.json")
        with open(pred_path, "w") as f:
            json.dump(preds_json, f)
    elif form == "single":
        pred_path = os.path.join(pred_dir, os.listdir(pred_dir)[0])
        # A single file evaluates only its own video; drop the others from GT to keep the check meaningful.
    else:
        pred_path = pred_dir
        if not os.path.isdir(pred_dir):
            os.makedirs(pred_dir)
            write_csv(os.path.join(pred_dir, "vid_000_snippet_timeline.csv"), [(0, 0.0, "OUTSIDE")], True, rng)
    return gt_path, pred_path


def compare(a, b, where, tol, diffs):
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            diffs.append("%s: keys differ: only C++ %s, only Python %s" % (
                where, sorted(set(a) - set(b))[:5], sorted(set(b) - set(a))[:5]))
        for k in set(a) & set(b):
            compare(a[k], b[k], where + "." + k, tol, diffs)
        return 0.0
    if isinstance(a, list) or isinstance(b, list):
        if a != b:
            diffs.append("%s: C++ %r vs Python %r" % (where, a, b))
        return 0.0
    if a is None or b is None or isinstance(a, str) or isinstance(b, str):
        if a != b:
            diffs.append("%s: C++ %r vs Python %r" % (where, a, b))
        return 0.0
    d = abs(float(a) - float(b))
    if d > tol:
        diffs.append("%s: C++ %r vs Python %r" % (where, a, b))
    compare.max_diff = max(compare.max_diff, d)
    return d


compare.max_diff = 0.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--videos", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tol", type=float, default=1e-9)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    diffs, values = [], 0
    for t in range(a.trials):
        with tempfile.TemporaryDirectory() as root:
            gt_path, pred_path = make_trial(rng, root, a.videos)
            tol_frames = rng.choice([0, 0, 5, 15, 30])
            min_ov = rng.choice([1, 1, 5, 20])
            out = os.path.join(root, "out")
            r = subprocess.run([a.cli, "eval", "--gt", gt_path, "--pred", pred_path, "--out", out, "--no-plots",
                                "--transition-tolerance-frames", str(tol_frames),
                                "--min-event-overlap-frames", str(min_ov)], capture_output=True, text=True)
            if r.returncode != 0:
                diffs.append("trial %d: workzone eval failed: %s" % (t, r.stderr.strip()))
                continue
            with open(os.path.join(out, "metrics.json")) as f:
                cpp = json.load(f)
            py = eval_reference.evaluate(eval_reference.load_gt(gt_path), eval_reference.load_pred(pred_path),
                                         tol_frames, min_ov)
            before = len(diffs)
            compare(cpp, py, "trial%d" % t, a.tol, diffs)
            values += sum(len(v) for v in cpp["per_video"].values()) + len(cpp["summary"])
            status = "ok" if len(diffs) == before else "%d differences" % (len(diffs) - before)
            print("trial %2d: %3d/%3d videos evaluated, tol %2d, overlap %2d: %s" % (
                t, cpp["summary"]["videos_evaluated"], cpp["summary"]["videos_total"], tol_frames, min_ov, status))
    for d in diffs[:30]:
        print("DIFF", d)
    print("compared %d values, max |C++ - Python| = %.3g, %d differences > %g" % (
        values, compare.max_diff, len(diffs), a.tol))
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
