"""Training crops for the learned crop verifier, re-cut from ../shared at training time.

Sources (every crop carries the group it came from, for leave-one-clip-out folds):
- tests/data/labels/crops.jsonl: cue-detector proposals labelled by eye on the shared clips and VTTI
  frames (label.py), each with the proposal's track in neighbouring frames (the same label);
- the freeway negatives: every proposal there is background (label.py negatives stores them the same way);
- the synthetic renderer: the rendered devices' own boxes (`workzone synth --clean`), and background
  squares that touch no device.
"""
import collections
import json
import os
import random
import subprocess

import numpy as np

import common

SYNTH_CLASS = {
    "Cone": "cone", "Drum": "drum", "Vertical Panel": "channelizer", "Tubular Marker": "channelizer",
    "Barricade": "barricade", "Barrier": "barrier", "Temporary Traffic Control Sign": "ttc_sign",
    "Arrow Board": "arrow_board", "Worker": "worker", "Work Vehicle": "equipment", "Work Equipment": "equipment",
}


def load_labels(path):
    recs = []
    with open(path) as f:
        for line in f:
            if line.strip():
                recs.append(json.loads(line))
    return recs


def _frames_wanted(recs):
    want = collections.defaultdict(set)
    for r in recs:
        for entry in r["track"]:
            want[r["source"]].add(entry[0])
    return want


def _read(source, frames):
    import cv2

    path = os.path.join(common.shared_root(), "data", source)
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    if not path.endswith(".mp4"):
        img = cv2.imread(path)
        yield 0, img
        return
    cap = cv2.VideoCapture(path)
    last = max(frames)
    i = 0
    while i <= last:
        ok, img = cap.read()
        if not ok:
            break
        if i in frames:
            yield i, img
        i += 1


def group_of(source):
    """Fold group: the clip for clip labels, a shared group for the other material."""
    top, name = source.split("/", 1)
    if top == "clips":
        return os.path.splitext(name)[0]
    return top


def labelled_crops(recs, jitter=0, seed=0):
    """-> X uint8 [N,32,32,3], F float32 [N,4], y int [N], groups list[str]."""
    rng = random.Random(seed)
    by_source = collections.defaultdict(list)
    for r in recs:
        by_source[r["source"]].append(r)
    X, F, y, g = [], [], [], []
    for source in sorted(by_source):
        rs = by_source[source]
        want = _frames_wanted(rs)[source]
        at = collections.defaultdict(list)
        for r in rs:
            cls = common.CLASS_NAMES.index(r["label"])
            for f, x1, y1, x2, y2, score, proposed in r["track"]:
                at[f].append(([x1, y1, x2, y2], cls, score, proposed))
        for f, img in _read(source, want):
            H, W = img.shape[:2]
            for box, cls, score, proposed in at.get(f, []):
                variants = [box]
                for _ in range(jitter):
                    w, h = box[2] - box[0], box[3] - box[1]
                    dx, dy = rng.uniform(-0.1, 0.1) * w, rng.uniform(-0.1, 0.1) * h
                    s = rng.uniform(0.87, 1.15)
                    cx, cy = (box[0] + box[2]) / 2 + dx, (box[1] + box[3]) / 2 + dy
                    variants.append([cx - s * w / 2, cy - s * h / 2, cx + s * w / 2, cy + s * h / 2])
                for b in variants:
                    X.append(common.crop_square(img, b))
                    F.append(common.box_features(b, W, H, score, proposed))
                    y.append(cls)
                    g.append(group_of(source))
    return np.array(X, np.uint8), np.array(F, np.float32), np.array(y, np.int64), g


def random_proposal(rng, true_class):
    """Rendered crops have no cue proposal: a plausible one, right about the class half of the time."""
    score = rng.uniform(0.2, 0.9)
    if true_class in common.PROPOSAL_CLASSES and rng.random() < 0.5:
        return score, true_class
    return score, rng.choice(common.PROPOSAL_CLASS_LIST)


def synthetic_crops(workzone_bin, work_dir, seeds=(11, 12, 13), stride=6, seed=0):
    """Rendered devices (their true boxes) and background squares from `workzone synth --clean`."""
    import cv2

    rng = random.Random(seed)
    X, F, y = [], [], []
    for s in seeds:
        out = os.path.join(work_dir, f"synth_{s}")
        if not os.path.exists(os.path.join(out, "drive.mp4")):
            subprocess.run([workzone_bin, "synth", "--scenario", "default", "--seed", str(s), "--clean",
                            "--out", out], check=True, stdout=subprocess.DEVNULL)
        trace = {}
        for line in open(os.path.join(out, "perception.jsonl")):
            r = json.loads(line)
            trace[r["frame"]] = r["detections"]
        cap = cv2.VideoCapture(os.path.join(out, "drive.mp4"))
        i = 0
        while True:
            ok, img = cap.read()
            if not ok:
                break
            if i % stride == 0:
                H, W = img.shape[:2]
                boxes = []
                for d in trace.get(i, []):
                    cls = SYNTH_CLASS.get(d["class"])
                    b = d["box"]
                    boxes.append(b)
                    if cls is None or b[3] - b[1] < 8:
                        continue
                    X.append(common.crop_square(img, b))
                    F.append(common.box_features(b, W, H, *random_proposal(rng, d["class"])))
                    y.append(common.CLASS_NAMES.index(cls))
                for _ in range(2):
                    h = rng.uniform(10, 60)
                    w = h * rng.uniform(0.4, 2.0)
                    x1, y1 = rng.uniform(0, W - w), rng.uniform(0.2 * H, H - h)
                    b = [x1, y1, x1 + w, y1 + h]
                    if all(common.iou(b, o) < 0.05 for o in boxes):
                        X.append(common.crop_square(img, b))
                        F.append(common.box_features(b, W, H, *random_proposal(rng, None)))
                        y.append(0)
            i += 1
    return np.array(X, np.uint8), np.array(F, np.float32), np.array(y, np.int64), ["synth"] * len(y)
