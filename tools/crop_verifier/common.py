"""Shared definitions of the learned crop verifier: classes, label codes, and the crop geometry.

The crop geometry here must match src/workzone/verify/crop_verifier.cpp exactly (the C++ stage cuts the
same square around each proposal and resizes it the same way), so a model trained on these crops sees the
same pixels at run time. tests/verify/crop_verifier_test.cpp checks the two agree on a fixture.
"""
import json
import math
import os

import numpy as np

# Model output classes, in order. Index 0 is background. The ROADWork name is what a detection becomes.
CLASSES = [
    ("background", None),
    ("cone", "Cone"),
    ("drum", "Drum"),
    ("channelizer", "Vertical Panel"),  # vertical panels and tubular markers: tall narrow striped posts
    ("barricade", "Barricade"),
    ("ttc_sign", "Temporary Traffic Control Sign"),  # orange diamond warning signs
    ("arrow_board", "Arrow Board"),
    ("worker", "Worker"),  # a person in high-visibility clothing
    ("equipment", "Work Equipment"),  # construction machines and work vehicles
]
CLASS_NAMES = [c for c, _ in CLASSES]

# One-letter codes used when labelling contact sheets by eye ('?' = unsure, not used for training).
CODES = {
    "b": "background",
    "c": "cone",
    "d": "drum",
    "p": "channelizer",
    "r": "barricade",
    "s": "ttc_sign",
    "a": "arrow_board",
    "w": "worker",
    "e": "equipment",
}

# Crop: a square centred on the box, side = CONTEXT * max(w, h) (at least MIN_SIDE px), filled with grey
# where it leaves the frame, resized to INPUT x INPUT with INTER_AREA (INTER_LINEAR when enlarging).
CONTEXT = float(os.environ.get("WZ_CROP_CONTEXT", "1.25"))
MIN_SIDE = 8.0
INPUT = 24
FILL = 114
# What the cue detector proposes, in the order of the proposal-class features.
PROPOSAL_CLASS_LIST = [
    "Cone", "Drum", "Vertical Panel", "Tubular Marker", "Barricade", "Barrier",
    "Temporary Traffic Control Sign", "Arrow Board", "Worker", "Work Equipment",
]
PROPOSAL_CLASSES = set(PROPOSAL_CLASS_LIST)
# Scalar features next to the pixels: box height / frame height, aspect log(h / w), centre row / frame
# height, bottom row / frame height, the proposal's own score, and its class one-hot.
NUM_FEATURES = 5 + len(PROPOSAL_CLASS_LIST)


def repo_root():
    return os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def shared_root():
    return os.environ.get("WORKZONE_SHARED_DIR", os.path.join(repo_root(), "..", "shared"))


def crop_square(image, box):
    """box = [x1, y1, x2, y2] in pixels of image; returns the INPUT x INPUT BGR crop (uint8)."""
    import cv2

    x1, y1, x2, y2 = box
    w = max(1.0, x2 - x1)
    h = max(1.0, y2 - y1)
    side = max(MIN_SIDE, CONTEXT * max(w, h))
    cx = 0.5 * (x1 + x2)
    cy = 0.5 * (y1 + y2)
    left = int(math.floor(cx - side / 2))
    top = int(math.floor(cy - side / 2))
    s = int(math.ceil(side))
    H, W = image.shape[:2]
    out = np.full((s, s, 3), FILL, np.uint8)
    sx0, sy0 = max(0, left), max(0, top)
    sx1, sy1 = min(W, left + s), min(H, top + s)
    if sx1 > sx0 and sy1 > sy0:
        out[sy0 - top:sy1 - top, sx0 - left:sx1 - left] = image[sy0:sy1, sx0:sx1]
    interp = cv2.INTER_AREA if s >= INPUT else cv2.INTER_LINEAR
    return cv2.resize(out, (INPUT, INPUT), interpolation=interp)


def box_features(box, frame_w, frame_h, score, proposed):
    x1, y1, x2, y2 = box
    w = max(1.0, x2 - x1)
    h = max(1.0, y2 - y1)
    onehot = [1.0 if proposed == c else 0.0 for c in PROPOSAL_CLASS_LIST]
    return np.array([h / frame_h, math.log(h / w), 0.5 * (y1 + y2) / frame_h, y2 / frame_h, score] + onehot,
                    np.float32)


def iou(a, b):
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def read_trace(path):
    """Perception trace (JSON Lines) -> {frame: [detection dicts]} of non-coasted proposals."""
    out = {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            out[r["frame"]] = [d for d in r["detections"]
                               if not d.get("coasted") and d["class"] in PROPOSAL_CLASSES]
    return out
