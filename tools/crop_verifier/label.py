#!/usr/bin/python3
"""Labelling tool for the learned crop verifier: cue-detector proposals -> contact sheets -> labels.

  label.py sample --runs out/props/clips --source-dir clips --every 10 --out work/sample.json
      proposals of every 10th frame of each run (a run dir holds <stem>/perception.jsonl of the video
      <shared>/data/<source-dir>/<stem>.mp4, or of an image folder with --images)
  label.py sheet --sample work/sample.json --page 3 --out work/sheet3.png
      64 proposals per page (8 x 8 tiles: the box in green inside its context, the index top left, the
      cue detector's class bottom left), for labelling by eye
  label.py apply --sample work/sample.json --page 3 --codes "ccbb wbbe ..."
      one code per tile in page order (see common.CODES; '?' = unsure, skipped; spaces ignored),
      stored in tests/data/labels/crops.jsonl as (source, frame, box, label)
  label.py propagate --runs out/props/clips
      each labelled proposal's track in the neighbouring frames (IoU chain), stored with its label
  label.py negatives --runs out/props/neg
      every proposal of the freeway negatives stored as background
  label.py stats
      label counts per source and class

Nothing from ../shared is written into the repository: only the labels.
"""
import argparse
import collections
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

PAGE = 64
COLS = 8
TILE = 112
LABELS = os.path.join(common.repo_root(), "tests", "data", "labels", "crops.jsonl")


def video_path(source):
    return os.path.join(common.shared_root(), "data", source)


def read_frames(source, frames):
    """{frame: image} for the wanted frames of a video (or the single image of a still)."""
    import cv2

    path = video_path(source)
    if not path.endswith(".mp4"):
        img = cv2.imread(path)
        return {f: img for f in frames}
    want = set(frames)
    out = {}
    cap = cv2.VideoCapture(path)
    i = 0
    last = max(want) if want else -1
    while i <= last:
        ok, img = cap.read()
        if not ok:
            break
        if i in want:
            out[i] = img
        i += 1
    return out


def cmd_sample(a):
    items = []
    for stem in sorted(os.listdir(a.runs)):
        if a.stems and stem not in a.stems.split(","):
            continue
        trace = os.path.join(a.runs, stem, "perception.jsonl")
        if not os.path.isfile(trace):
            continue
        by_frame = common.read_trace(trace)
        if a.images:
            # An image-folder run: frame i is the i-th image in sorted order.
            names = sorted(n for n in os.listdir(os.path.join(common.shared_root(), "data", a.source_dir))
                           if n.lower().endswith((".jpg", ".jpeg", ".png")))
        for frame in sorted(by_frame):
            if frame % a.every != a.offset % a.every:
                continue
            if a.images:
                source, src_frame = f"{a.source_dir}/{names[frame]}", 0
            else:
                source, src_frame = f"{a.source_dir}/{stem}.mp4", frame
            for d in by_frame[frame]:
                items.append({"source": source, "frame": src_frame,
                              "box": [round(v, 1) for v in d["box"]],
                              "proposed": d["class"], "score": round(d["score"], 3)})
    for i, it in enumerate(items):
        it["id"] = i
    with open(a.out, "w") as f:
        json.dump(items, f)
    print(f"{len(items)} proposals, {(len(items) + PAGE - 1) // PAGE} pages")


def tile_of(image, box, proposed, index):
    import cv2

    x1, y1, x2, y2 = box
    w, h = x2 - x1, y2 - y1
    side = max(24.0, 2.2 * max(w, h))
    cx, cy = (x1 + x2) / 2, (y1 + y2) / 2
    left, top, s = int(cx - side / 2), int(cy - side / 2), int(side)
    H, W = image.shape[:2]
    canvas = np.full((s, s, 3), 60, np.uint8)
    sx0, sy0, sx1, sy1 = max(0, left), max(0, top), min(W, left + s), min(H, top + s)
    if sx1 > sx0 and sy1 > sy0:
        canvas[sy0 - top:sy1 - top, sx0 - left:sx1 - left] = image[sy0:sy1, sx0:sx1]
    k = TILE / s
    t = cv2.resize(canvas, (TILE, TILE), interpolation=cv2.INTER_CUBIC if k > 1 else cv2.INTER_AREA)
    bx0, by0 = int((x1 - left) * k), int((y1 - top) * k)
    bx1, by1 = int((x2 - left) * k), int((y2 - top) * k)
    cv2.rectangle(t, (bx0 - 1, by0 - 1), (bx1 + 1, by1 + 1), (0, 255, 0), 1)
    cv2.rectangle(t, (0, 0), (26, 13), (0, 0, 0), -1)
    cv2.putText(t, str(index), (1, 11), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 255, 255), 1)
    short = "".join(word[0] for word in proposed.split())
    cv2.rectangle(t, (0, TILE - 12), (34, TILE), (0, 0, 0), -1)
    cv2.putText(t, short, (1, TILE - 2), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (255, 255, 255), 1)
    return t


def cmd_sheet(a):
    import cv2

    items = json.load(open(a.sample))
    page = items[a.page * PAGE:(a.page + 1) * PAGE]
    if not page:
        sys.exit(f"page {a.page} is empty")
    frames = collections.defaultdict(set)
    for it in page:
        frames[it["source"]].add(it["frame"])
    images = {s: read_frames(s, sorted(fs)) for s, fs in frames.items()}
    rows = (len(page) + COLS - 1) // COLS
    sheet = np.full((rows * (TILE + 2), COLS * (TILE + 2), 3), 255, np.uint8)
    for k, it in enumerate(page):
        t = tile_of(images[it["source"]][it["frame"]], it["box"], it["proposed"], k)
        r, c = divmod(k, COLS)
        sheet[r * (TILE + 2):r * (TILE + 2) + TILE, c * (TILE + 2):c * (TILE + 2) + TILE] = t
    cv2.imwrite(a.out, sheet)
    print(f"page {a.page}: {len(page)} tiles from {sorted(frames)}")


def key(rec):
    return (rec["source"], rec["frame"], tuple(int(round(v)) for v in rec["box"]))


def load_labels():
    out = {}
    if os.path.isfile(LABELS):
        for line in open(LABELS):
            r = json.loads(line)
            out[key(r)] = r
    return out


def save_labels(labels):
    tmp = LABELS + ".tmp"
    with open(tmp, "w") as f:
        for k in sorted(labels):
            f.write(json.dumps(labels[k], separators=(",", ":")) + "\n")
    os.replace(tmp, LABELS)


def cmd_apply(a):
    import fcntl

    lock = open(LABELS + ".lock", "w")
    fcntl.flock(lock, fcntl.LOCK_EX)  # two labellers at once must not lose each other's pages
    items = json.load(open(a.sample))
    page = items[a.page * PAGE:(a.page + 1) * PAGE]
    codes = [c for c in a.codes if not c.isspace()]
    if len(codes) != len(page):
        sys.exit(f"page {a.page} has {len(page)} tiles but {len(codes)} codes were given")
    labels = load_labels()
    n = 0
    for it, c in zip(page, codes):
        if c == "?":
            labels.pop(key({"source": it["source"], "frame": it["frame"], "box": it["box"]}), None)
            continue
        if c not in common.CODES:
            sys.exit(f"unknown code '{c}' (codes: {', '.join(sorted(common.CODES))}, ?)")
        rec = {"source": it["source"], "frame": it["frame"],
               "box": [int(round(v)) for v in it["box"]], "label": common.CODES[c],
               "proposed": it["proposed"]}
        labels[key(rec)] = rec
        n += 1
    save_labels(labels)
    print(f"page {a.page}: {n} labels stored ({len(labels)} in all)")


def follow(by_frame, frame, box, step, n, min_iou):
    """The proposal chain from (frame, box) over n frames in direction step (best IoU >= min_iou)."""
    out, cur = [], box
    for k in range(1, n + 1):
        best, best_iou = None, min_iou
        for d in by_frame.get(frame + step * k, []):
            v = common.iou(cur, d["box"])
            if v >= best_iou:
                best, best_iou = d, v
        if best is None:
            break
        cur = best["box"]
        out.append(track_entry(frame + step * k, best))
    return out


def track_entry(frame, d):
    """[frame, x1, y1, x2, y2, proposal score, proposal class]: what the verifier sees of one proposal."""
    return [frame] + [int(round(v)) for v in d["box"]] + [round(d["score"], 3), d["class"]]


def own_proposal(by_frame, frame, box):
    """The proposal a label was made on (the best-overlapping one of its frame)."""
    cands = [d for d in by_frame.get(frame, []) if max(abs(a - b) for a, b in zip(d["box"], box)) <= 1.0]
    return max(cands, key=lambda d: common.iou(box, d["box"]), default=None)


def cmd_propagate(a):
    """Adds to each labelled clip proposal its track in the neighbouring frames (same label)."""
    import fcntl

    lock = open(LABELS + ".lock", "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    labels = load_labels()
    traces = {}
    n_added = 0
    if a.images:
        # An image-folder run (one trace, frame i = the i-th image): each label is its own one-entry track.
        names = sorted(n for n in os.listdir(os.path.join(common.shared_root(), "data", a.source_dir))
                       if n.lower().endswith((".jpg", ".jpeg", ".png")))
        trace = common.read_trace(os.path.join(a.runs, a.source_dir, "perception.jsonl"))
        by_image = {names[f]: dets for f, dets in trace.items()}
    for rec in labels.values():
        if not rec["source"].startswith(a.source_dir + "/") or rec.get("auto"):
            continue
        if a.images:
            own = own_proposal({0: by_image.get(os.path.basename(rec["source"]), [])}, 0, rec["box"])
            if own is None:
                sys.exit(f"{rec['source']}: no proposal at the labelled box {rec['box']}")
            rec["track"] = [track_entry(0, own)]
            continue
        stem = os.path.splitext(os.path.basename(rec["source"]))[0]
        if stem not in traces:
            path = os.path.join(a.runs, stem, "perception.jsonl")
            traces[stem] = common.read_trace(path) if os.path.isfile(path) else None
        by_frame = traces[stem]
        if by_frame is None:
            continue
        own = own_proposal(by_frame, rec["frame"], rec["box"])
        if own is None:
            sys.exit(f"{rec['source']} frame {rec['frame']}: no proposal at the labelled box {rec['box']}")
        back = follow(by_frame, rec["frame"], rec["box"], -1, a.before, a.min_iou)
        fwd = follow(by_frame, rec["frame"], rec["box"], +1, a.after, a.min_iou)
        rec["track"] = back[::-1] + [track_entry(rec["frame"], own)] + fwd
        n_added += len(back) + len(fwd)
    save_labels(labels)
    print(f"{n_added} track boxes added to {len(labels)} labels")


def cmd_negatives(a):
    """Every proposal of a no-work-zone run is background: stored as labels (auto), every k-th frame."""
    import fcntl

    lock = open(LABELS + ".lock", "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    labels = load_labels()
    n = 0
    for stem in sorted(os.listdir(a.runs)):
        trace = os.path.join(a.runs, stem, "perception.jsonl")
        if not os.path.isfile(trace):
            continue
        for frame, dets in sorted(common.read_trace(trace).items()):
            if frame % a.every:
                continue
            for d in dets:
                rec = {"source": f"{a.source_dir}/{stem}.mp4", "frame": frame,
                       "box": [int(round(v)) for v in d["box"]], "label": "background",
                       "proposed": d["class"], "auto": True, "track": [track_entry(frame, d)]}
                labels[key(rec)] = rec
                n += 1
    save_labels(labels)
    print(f"{n} background proposals stored")


def cmd_stats(_):
    labels = load_labels()
    by = collections.defaultdict(collections.Counter)
    for r in labels.values():
        by[r["source"].split("/")[0] + "/" + os.path.basename(r["source"])][r["label"]] += 1
    total = collections.Counter()
    for s in sorted(by):
        print(s, dict(by[s]))
        total.update(by[s])
    print("total", sum(total.values()), dict(total))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sample")
    s.add_argument("--runs", required=True)
    s.add_argument("--source-dir", required=True, help="folder under <shared>/data: clips, negatives, ...")
    s.add_argument("--images", action="store_true", help="the run is of an image folder")
    s.add_argument("--every", type=int, default=10)
    s.add_argument("--offset", type=int, default=0)
    s.add_argument("--stems", default="", help="comma-separated runs to take (default: all)")
    s.add_argument("--out", required=True)
    s = sub.add_parser("sheet")
    s.add_argument("--sample", required=True)
    s.add_argument("--page", type=int, required=True)
    s.add_argument("--out", required=True)
    s = sub.add_parser("apply")
    s.add_argument("--sample", required=True)
    s.add_argument("--page", type=int, required=True)
    s.add_argument("--codes", required=True)
    s = sub.add_parser("propagate")
    s.add_argument("--runs", required=True)
    s.add_argument("--source-dir", default="clips")
    s.add_argument("--before", type=int, default=5)
    s.add_argument("--after", type=int, default=4)
    s.add_argument("--min-iou", type=float, default=0.5)
    s.add_argument("--images", action="store_true", help="the run is of an image folder (no neighbours)")
    s = sub.add_parser("negatives")
    s.add_argument("--runs", required=True)
    s.add_argument("--source-dir", default="negatives")
    s.add_argument("--every", type=int, default=2)
    sub.add_parser("stats")
    a = p.parse_args()
    {"sample": cmd_sample, "sheet": cmd_sheet, "apply": cmd_apply, "stats": cmd_stats,
     "propagate": cmd_propagate, "negatives": cmd_negatives}[a.cmd](a)


if __name__ == "__main__":
    main()
