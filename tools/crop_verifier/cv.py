#!/usr/bin/python3
"""Leave-one-clip-out cross-validation of the whole perception path: crop verifier + temporal preset.

  cv.py [--models models/crop_verifier] [--out out/cv] [--grid fusion] [--check-min ACC]

1. Runs `workzone run` (speed reading off) on every labelled shared clip with the fold model that was trained
   without that clip (<models>/folds/<clip>.onnx, train.py --folds), and on the freeway negatives with the
   fold model trained without them (folds/negatives.onnx), once per operating point of the grid
   (crop_verifier.min_probability), so that later stages see exactly the detections the verifier accepts.
2. For each clip, picks the verifier operating point and the temporal parameters that score best on the
   OTHER clips (mean frame accuracy, every zone entered, nothing on the negatives), and scores the held-out
   clip with them. The held-out figures are the result; the fitted ones are printed beside them.
3. Prints the parameters chosen on all clips (what the shipped preset should be) and writes
   <out>/cv.json. --check-min fails (exit 1) when held-out mean frame accuracy is below ACC.

Temporal rules: tools/reference_temporal.py (checked against the C++ core by the test suite); the fast
replay below reproduces it exactly (checked on every clip at start).
"""
import argparse
import itertools
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, ".."))
import common  # noqa: E402
from reference_temporal import DEFAULTS, GROUPS, group, states  # noqa: E402

STATES = ["OUTSIDE", "APPROACHING", "INSIDE", "EXITING"]
GROUP_NAMES = list(GROUPS)

GRIDS = {
    "full": dict(min_probability=[0.1, 0.2, 0.3, 0.45], tau_s=[0.5, 1.0, 2.0], approach=[0.03, 0.05, 0.1, 0.15],
                 entry=[0.2, 0.25, 0.3, 0.35, 0.45, 0.55], exit=[0.05, 0.1, 0.15, 0.25], w_channel=[1.0, 2.0, 4.0],
                 others=[0.25, 0.5, 1.0], crowd_gain=[0.25, 0.5], clip_gate=[0.15, 0.3], yolo_weight=[0.6, 1.0]),
    "fusion": dict(min_probability=[0.2, 0.3], tau_s=[1.0, 2.0], approach=[0.05, 0.1],
                   entry=[0.2, 0.25, 0.3, 0.35, 0.45], exit=[0.05, 0.1], w_channel=[1.0], others=[0.25, 0.5],
                   crowd_gain=[0.25], clip_gate=[0.0, 0.15, 0.3], yolo_weight=[0.3, 0.45, 0.6, 0.8, 1.0]),
    # Floors for plain roads: an activation needs c_ema >= 0.1 and a detection >= 0.3 probable, whatever
    # the labelled clips prefer (their ~17 s of freeway cannot bound a rate per hour).
    "veto": dict(min_probability=[0.3, 0.5, 0.7], tau_s=[1.0, 2.0], approach=[0.05, 0.1],
                 entry=[0.2, 0.25, 0.3, 0.35, 0.45], exit=[0.05, 0.1], w_channel=[1.0], others=[0.25, 0.5],
                 crowd_gain=[0.25], clip_gate=[0.0, 0.15, 0.3], yolo_weight=[0.3, 0.45, 0.6, 0.8, 1.0]),
    "safe": dict(min_probability=[0.3, 0.4, 0.5], tau_s=[1.0, 2.0], approach=[0.1, 0.15],
                 entry=[0.2, 0.25, 0.3, 0.35, 0.45], exit=[0.05, 0.1, 0.15], w_channel=[1.0, 2.0],
                 others=[0.25, 0.5], crowd_gain=[0.25, 0.5], clip_gate=[0.0, 0.15],
                 yolo_weight=[0.3, 0.45, 0.6, 0.8, 1.0]),
    "small": dict(min_probability=[0.2, 0.3], tau_s=[1.0], approach=[0.05, 0.1], entry=[0.25, 0.35],
                  exit=[0.1, 0.15], w_channel=[2.0], others=[0.5], crowd_gain=[0.5], clip_gate=[0.15, 0.3],
                  yolo_weight=[0.6, 1.0]),
}
FIXED = dict(confirm=3.0, timeout=40.0)
FPS = 30.0


def beta_of(tau_s, fps=FPS):
    """Per-frame EMA weight with time constant tau_s seconds."""
    return 1.0 - math.exp(-1.0 / (fps * tau_s))


def labels_of(intervals, n):
    lab = [0] * n
    for state, spans in intervals.items():
        for a, b in spans:
            for i in range(a, min(b + 1, n)):
                lab[i] = STATES.index(state.upper())
    return lab


def segments(seq, value):
    out, start = [], None
    for i, s in enumerate(list(seq) + [-1]):
        if s == value and start is None:
            start = i
        if s != value and start is not None:
            out.append((start, i - 1))
            start = None
    return out


def run_clips(args, videos, min_probability):
    """Runs workzone on each video with its fold model at one operating point; returns {stem: records}.
    Each operating point is a run of its own: later stages (the scene verifier's alongside term) see only
    the detections the verifier accepted, as they do at run time."""
    out = {}
    for video, source_dir in videos:
        stem = os.path.splitext(video)[0]
        fold = "negatives" if source_dir == "negatives" else stem
        model = os.path.join(args.models, "folds", f"{fold}.onnx")
        run_dir = os.path.join(args.out, "runs", f"p{min_probability}", stem)
        trace = os.path.join(run_dir, "perception.jsonl")
        if not os.path.exists(os.path.join(run_dir, "summary.json")) or args.rerun:
            os.makedirs(run_dir, exist_ok=True)
            cfg = os.path.join(run_dir, "cv.yaml")
            with open(cfg, "w") as f:
                # The scene verifier runs ungated (gate 0), so any gate can be applied offline.
                f.write("fusion:\n  clip_gate: 0.0\n")
                if args.no_verifier:
                    # The baseline: the cue detector's own scores, its min_score the operating point.
                    f.write(f"crop_verifier:\n  type: none\ndetector:\n  cue:\n    min_score: {min_probability}\n")
                else:
                    f.write(f"crop_verifier:\n  type: onnx\n  model: {model}\n"
                            f"  card: {os.path.join(args.models, 'crop_verifier.yaml')}\n"
                            f"  min_probability: {min_probability}\n  score: {args.score}\n"
                            f"  proposal_min_score: {args.proposal_min_score}\n")
            src = os.path.join(common.shared_root(), "data", source_dir, video)
            # A truncated video (negatives/test_small1.mp4 ends 3 frames early) still leaves its frames.
            subprocess.run([args.workzone, "run", "-q", "--input", src, "--speed-mode", "off", "-c", cfg,
                            "--out", run_dir], check=False)
        out[stem] = [json.loads(line) for line in open(trace) if line.strip()] if os.path.exists(trace) else []
        if not out[stem]:
            sys.exit(f"cv: no perception records in {trace}")
    return out


def group_arrays(records, min_probability):
    """Per frame and group: best score and sum of scores of detections with score >= min_probability."""
    best = [[0.0] * len(GROUP_NAMES) for _ in records]
    total = [[0.0] * len(GROUP_NAMES) for _ in records]
    for i, r in enumerate(records):
        for d in r.get("detections", []):
            if d["score"] < min_probability:
                continue
            g = group(d["class"])
            if g:
                k = GROUP_NAMES.index(g)
                best[i][k] = max(best[i][k], d["score"])
                total[i][k] += d["score"]
    return best, total


def replay(times, clips, best, total, p):
    """States per frame for parameters p (same rules as reference_temporal.states)."""
    weights = [p["w_channel"], 1.0, p["others"], p["others"]]  # channelization, signage, equipment, personnel
    wsum = sum(weights)
    beta = beta_of(p["tau_s"])
    eps = 1e-9
    state, entered, ema, low_since, blocked = 0, None, 0.0, None, False
    out = []
    for t, clip, b, s_ in zip(times, clips, best, total):
        if entered is None:
            entered = t
        c = sum(w * min(1.0, bb + p["crowd_gain"] * (ss - bb)) for w, bb, ss in zip(weights, b, s_)) / wsum
        fused = c if clip is None or c <= p["clip_gate"] else p["yolo_weight"] * c + (1 - p["yolo_weight"]) * clip
        ema = beta * fused + (1 - beta) * ema
        s = ema
        low = s < p["approach"]
        if low and low_since is None:
            low_since = t
        if not low:
            low_since = None
        held = low_since is not None and t - low_since >= FIXED["confirm"] - eps
        new, timed_out = state, False
        if state == 0:
            if low:
                blocked = False
            elif not blocked:
                new = 1
        elif state == 1:
            if s >= p["entry"]:
                new = 2
            elif held:
                new = 0
            elif t - entered >= FIXED["timeout"] - eps:
                new, timed_out = 0, True
        elif state == 2:
            if s < p["exit"]:
                new = 3
        elif state == 3:
            if s >= p["entry"]:
                new = 2
            elif held:
                new = 0
        if new != state:
            state, entered = new, t
            low_since = t if low else None
            if state == 0:
                blocked = timed_out
        out.append(state)
    return out


def score_clip(pred, lab):
    acc = sum(a == b for a, b in zip(pred, lab)) / len(lab)
    g, p = segments(lab, 2), segments(pred, 2)
    entered = sum(any(c <= b and d >= a for c, d in p) for a, b in g)
    matched = sum(any(c <= b and d >= a for a, b in g) for c, d in p)
    entry_delay = None
    if g:
        starts = [c for c, d in p if d >= g[0][0]]
        entry_delay = (starts[0] - g[0][0]) / FPS if starts else None
    return dict(acc=acc, zones=len(g), entered=entered, inside_events=len(p), matched=matched,
                approach_events=len(segments(pred, 1)), inside_frames=sum(1 for x in pred if x == 2),
                entry_delay_s=entry_delay)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = common.repo_root()
    ap.add_argument("--labels", default=os.path.join(root, "tests", "data", "labels", "clips.json"))
    ap.add_argument("--models", default=os.path.join(root, "models", "crop_verifier"))
    ap.add_argument("--out", default=os.path.join(root, "out", "cv"))
    ap.add_argument("--workzone", default=os.path.join(root, "build", "release", "bin", "workzone"))
    ap.add_argument("--proposal-min-score", type=float, default=0.1)
    ap.add_argument("--grid", choices=sorted(GRIDS), default="fusion")
    ap.add_argument("--rerun", action="store_true")
    ap.add_argument("--score", default="probability", choices=["probability", "veto"],
                    help="crop_verifier.score of the runs")
    ap.add_argument("--no-verifier", action="store_true",
                    help="the cue detector's own scores (the baseline), thresholded by the min_probability grid")
    ap.add_argument("--check-min", type=float)
    args = ap.parse_args()
    if not os.path.isdir(os.path.join(common.shared_root(), "data", "clips")):
        print(f"cv: skipped, {common.shared_root()}/data/clips is absent (the labelled clips are needed)")
        sys.exit(77)
    if not os.path.exists(args.workzone):
        sys.exit(f"cv: {args.workzone}: no workzone binary (build the release preset or pass --workzone)")
    labels = json.load(open(args.labels))
    videos = []
    for video, iv in labels.items():
        src = "clips" if iv.get("inside") else "negatives"
        videos.append((video, src))
    grid = GRIDS[args.grid]
    keys = list(grid)
    traces = {mp: run_clips(args, videos, mp) for mp in grid["min_probability"]}
    clips = {}
    for video, src in videos:
        stem = os.path.splitext(video)[0]
        runs = {mp: traces[mp][stem] for mp in grid["min_probability"]}
        n = min(len(r) for r in runs.values())
        clips[stem] = dict(runs={mp: r[:n] for mp, r in runs.items()}, lab=labels_of(labels[video], n),
                           negative=src == "negatives", times=[r["time_sec"] for r in runs[grid["min_probability"][0]][:n]])
    # Check the fast replay against the reference implementation on one parameter set.
    p0 = {k: v[0] for k, v in grid.items()}
    cfg = dict(DEFAULTS, ema_beta=beta_of(p0["tau_s"]), clip_gate=p0["clip_gate"], yolo_weight=p0["yolo_weight"],
               approach=p0["approach"], entry=p0["entry"], exit=p0["exit"],
               confirm=FIXED["confirm"], timeout=FIXED["timeout"], crowd_gain=p0["crowd_gain"],
               weights=dict(channelization=p0["w_channel"], signage=1.0, equipment=p0["others"],
                            personnel=p0["others"]))
    for stem, c in clips.items():
        recs = c["runs"][p0["min_probability"]]
        ref = [STATES.index(s) for _, s in states(recs, cfg)]
        b, t = group_arrays(recs, 0.0)
        assert ref == replay(c["times"], [r.get("clip") for r in recs], b, t, p0), \
            f"fast replay differs from the reference on {stem}"
    # Score every combination on every clip.
    arrays = {(stem, mp): group_arrays(c["runs"][mp], 0.0) + ([r.get("clip") for r in c["runs"][mp]],)
              for stem, c in clips.items() for mp in grid["min_probability"]}
    combos = [dict(zip(keys, v)) for v in itertools.product(*grid.values())]
    table = []
    for p in combos:
        row = {}
        for stem, c in clips.items():
            b, t, clip = arrays[(stem, p["min_probability"])]
            row[stem] = score_clip(replay(c["times"], clip, b, t, p), c["lab"])
        table.append(row)
    zone_clips = sorted(s for s, c in clips.items() if not c["negative"])
    negatives = sorted(s for s, c in clips.items() if c["negative"])

    def objective(row, train):
        accs = [row[s]["acc"] for s in train]
        all_entered = all(row[s]["entered"] == row[s]["zones"] for s in train)
        neg_clean = all(row[s]["inside_frames"] == 0 and row[s]["approach_events"] == 0 for s in negatives)
        return (all_entered and neg_clean, sum(accs) / len(accs))

    held, chosen = {}, {}
    for k in zone_clips:
        train = [s for s in zone_clips if s != k]
        i = max(range(len(combos)), key=lambda j: objective(table[j], train))
        chosen[k] = combos[i]
        held[k] = table[i][k]
    final_i = max(range(len(combos)), key=lambda j: objective(table[j], zone_clips))
    final = combos[final_i]
    mean_held = sum(h["acc"] for h in held.values()) / len(held)
    mean_fit = sum(table[final_i][s]["acc"] for s in zone_clips) / len(zone_clips)
    print(f"{'clip':16s} {'held-out acc':>12s} {'entered':>8s} {'INSIDE ev':>9s} {'entry delay':>11s}  chosen on the other clips")
    for k in zone_clips:
        h = held[k]
        d = "-" if h["entry_delay_s"] is None else f"{h['entry_delay_s']:.1f} s"
        print(f"{k:16s} {h['acc']:12.3f} {h['entered']:>4d}/{h['zones']:<3d} {h['inside_events']:9d} {d:>11s}  {chosen[k]}")
    entered = sum(h["entered"] for h in held.values())
    zones = sum(h["zones"] for h in held.values())
    ev = sum(h["inside_events"] for h in held.values())
    matched = sum(h["matched"] for h in held.values())
    print(f"held-out mean frame accuracy {mean_held:.3f}; zones entered {entered}/{zones}; "
          f"INSIDE event precision {matched}/{ev}")
    print(f"fitted on all clips: mean frame accuracy {mean_fit:.3f} with {final}")
    for s in negatives:
        r = table[final_i][s]
        print(f"negative {s}: INSIDE frames {r['inside_frames']}, APPROACHING activations {r['approach_events']}")
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "cv.json"), "w") as f:
        json.dump(dict(held_out=held, chosen=chosen, mean_held_out_accuracy=mean_held, final=final,
                       fitted_accuracy=mean_fit, zones_entered=[entered, zones], inside_precision=[matched, ev],
                       negatives={s: table[final_i][s] for s in negatives}, grid=args.grid), f, indent=1)
    if args.check_min is not None and mean_held < args.check_min:
        print(f"FAIL: held-out mean frame accuracy {mean_held:.3f} < {args.check_min}")
        sys.exit(1)


if __name__ == "__main__":
    main()
