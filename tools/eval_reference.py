#!/usr/bin/env python3
"""Independent reference implementation of the work-zone evaluation metrics (stdlib only).

Written from the text of reference-implementation.md §4.1-4.2 (the `workzone_metrics` harness) and the
additions documented in docs/metrics.md, not from the C++ code, so the two can check each other:

    python3 tools/eval_reference.py --gt GT.json --pred PRED --out metrics.json \
        [--transition-tolerance-frames N] [--min-event-overlap-frames N]

PRED is a timeline CSV, a directory of them, or the reference JSON form {video: {fps, states}}.
The output has the same layout as `workzone eval`'s metrics.json.
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys

ORDER = ["inside", "exiting", "approaching", "outside"]
STATES = ["outside", "approaching", "inside", "exiting"]
ALIASES = {"out": "outside", "approach": "approaching", "in": "inside", "exit": "exiting"}
TOLERANCES = [0, 5, 15, 30]


def norm_label(s):
    s = s.strip().lower()
    return ALIASES.get(s, s)


def norm_intervals(d):
    out = {}
    for state, lst in d.items():
        if lst is None:
            continue
        ivs = []
        for a, b in lst:
            a, b = int(a), int(b)
            if a > b:
                a, b = b, a
            ivs.append((a, b))
        out[state] = sorted(ivs)
    return out


def load_gt(path):
    with open(path) as f:
        data = json.load(f)
    return {video: norm_intervals(states) for video, states in data.items()}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    rows = [r for r in rows if any(c.strip() for c in r)]
    header = [h.strip().lower() for h in rows[0]]
    fi, si = header.index("frame"), header.index("state")
    ti = header.index("time_sec") if "time_sec" in header else None
    recs = []
    for r in rows[1:]:
        t = None
        if ti is not None and ti < len(r) and r[ti].strip() != "":
            t = float(r[ti])
        recs.append((int(float(r[fi])), norm_label(r[si]), t))
    recs.sort(key=lambda x: x[0])
    labels = {}
    # sample and hold: a row's label lasts until the next row; the first also covers frames before it
    for k, (fr, lab, _) in enumerate(recs):
        start = 0 if k == 0 else fr
        stop = recs[k + 1][0] if k + 1 < len(recs) else fr + 1
        for x in range(start, stop):
            labels[x] = lab
    states = {}
    last = max(labels)
    cur, begin = labels[0], 0
    for x in range(1, last + 1):
        if labels[x] != cur:
            states.setdefault(cur, []).append((begin, x - 1))
            cur, begin = labels[x], x
    states.setdefault(cur, []).append((begin, last))
    fps = None
    if ti is not None:
        rates = []
        for (f0, _, t0), (f1, _, t1) in zip(recs, recs[1:]):
            if t0 is None or t1 is None or t1 - t0 <= 0 or f1 - f0 <= 0:
                continue
            rates.append((f1 - f0) / (t1 - t0))
        if rates:
            fps = statistics.median(rates)
    return {"fps": fps, "states": states}


def video_key(path):
    base = os.path.basename(path)
    stem = base[:-4] if base.lower().endswith(".csv") else base
    if stem == "timeline":
        return os.path.basename(os.path.dirname(os.path.abspath(path))) + ".mp4"
    if stem.startswith("sota_"):
        stem = stem[len("sota_"):]
    for suf in ("_timeline_fusion", "_timeline", "_calibrated"):
        if stem.endswith(suf):
            stem = stem[: -len(suf)]
            break
    return stem + ".mp4"


def load_pred(path):
    if os.path.isdir(path):
        timeline, rest = [], []
        for root, _, files in os.walk(path):
            for n in files:
                if not n.lower().endswith(".csv"):
                    continue
                p = os.path.join(root, n)
                stem = n[:-4]
                if "_timeline" in stem or stem == "timeline" or stem.startswith("sota_"):
                    timeline.append(p)
                else:
                    rest.append(p)
        files = sorted(timeline) if timeline else sorted(rest)
        return {video_key(p): read_csv(p) for p in files}
    if path.lower().endswith(".json"):
        with open(path) as f:
            data = json.load(f)
        out = {}
        for video, v in data.items():
            if v.get("states") is None:
                continue
            st = {}
            for s, lst in norm_intervals(v["states"]).items():
                st.setdefault(norm_label(s), []).extend(lst)
            out[video] = {"fps": v.get("fps"), "states": {k: sorted(x) for k, x in st.items()}}
        return out
    return {video_key(path): read_csv(path)}


def paint(states, n):
    lab = ["outside"] * n
    for s in ORDER:
        for a, b in states.get(s, []):
            for x in range(a, min(b, n - 1) + 1):
                lab[x] = s
    return lab


def div(a, b):
    return None if b == 0 else a / b


def f1(p, r):
    if p is None or r is None or p + r <= 0:
        return None
    return 2 * p * r / (p + r)


def changes(lab):
    return [(lab[i - 1], lab[i], i) for i in range(1, len(lab)) if lab[i] != lab[i - 1]]


def greedy_transitions(gt, pr, tol):
    taken = set()
    hits = 0
    for a, b, i in gt:
        for j, (c, d, k) in enumerate(pr):
            if j not in taken and (c, d) == (a, b) and abs(k - i) <= tol:
                taken.add(j)
                hits += 1
                break
    return hits


def ov(x, y):
    return min(x[1], y[1]) - max(x[0], y[0]) + 1


def greedy_events(gt, pr, k):
    taken = set()
    hits = 0
    for g in gt:
        for j, p in enumerate(pr):
            if j not in taken and ov(g, p) >= k:
                taken.add(j)
                hits += 1
                break
    return hits


def segments(lab, fn):
    segs = []
    start = None
    for i, v in enumerate(lab):
        if fn(v) and start is None:
            start = i
        elif not fn(v) and start is not None:
            segs.append((start, i - 1))
            start = None
    if start is not None:
        segs.append((start, len(lab) - 1))
    return segs


def sec(x, fps):
    return None if x is None or not fps else x / fps


def evaluate_video(gt, pred, tol, min_ov):
    fps = pred.get("fps")
    if fps is not None and fps <= 0:
        fps = None
    ps = pred["states"]
    ends = [b for lst in gt.values() for _, b in lst] + [b for lst in ps.values() for _, b in lst]
    n = max(ends) + 1
    g, p = paint(gt, n), paint(ps, n)
    m = {"total_frames": n, "fps_estimate": fps}
    ok = sum(1 for a, b in zip(g, p) if a == b)
    m["frame_accuracy"] = ok / n
    m["time_in_error_frames"] = n - ok
    m["time_in_error_sec"] = sec(n - ok, fps)

    gtr, ptr = changes(g), changes(p)

    def tmetrics(t, suf):
        h = greedy_transitions(gtr, ptr, t)
        m["transition_recall" + suf] = div(h, len(gtr))
        m["transition_precision" + suf] = div(h, len(ptr))
        m["transition_accuracy" + suf] = 1.0 if not gtr and not ptr else h / max(len(gtr), len(ptr))
        return h

    m["transition_matched"] = tmetrics(tol, "")
    for t in TOLERANCES:
        tmetrics(t, "_tol%d" % t)
    m["transition_gt_count"] = len(gtr)
    m["transition_pred_count"] = len(ptr)

    gi, pi = gt.get("inside", []), ps.get("inside", [])
    h = greedy_events(gi, pi, min_ov)
    m["event_recall"] = div(h, len(gi))
    m["event_precision"] = div(h, len(pi))
    m["event_f1"] = f1(m["event_precision"], m["event_recall"])
    m["event_overlap_precision"] = div(sum(1 for x in pi if any(ov(x, y) >= min_ov for y in gi)), len(pi))
    m["event_overlap_recall"] = div(sum(1 for x in gi if any(ov(x, y) >= min_ov for y in pi)), len(gi))
    m["event_overlap_f1"] = f1(m["event_overlap_precision"], m["event_overlap_recall"])
    m["gt_event_count"] = len(gi)
    m["pred_event_count"] = len(pi)

    ga = segments(g, lambda v: v != "outside")
    pa = segments(p, lambda v: v != "outside")
    h = greedy_events(ga, pa, min_ov)
    m["advisory_event_recall"] = div(h, len(ga))
    m["advisory_event_precision"] = div(h, len(pa))
    m["advisory_event_f1"] = f1(m["advisory_event_precision"], m["advisory_event_recall"])

    for s in ("inside", "approaching"):
        gl, pl = gt.get(s, []), ps.get(s, [])
        gs = min(a for a, _ in gl) if gl else None
        pst = min(a for a, _ in pl) if pl else None
        m["gt_%s_start_frame" % s] = gs
        m["pred_%s_start_frame" % s] = pst
        m["pred_minus_gt_%s_start_frames" % s] = None if gs is None or pst is None else pst - gs
        found = None
        for gg in gl:
            for pp in pl:
                if ov(gg, pp) >= 1:
                    found = pp[0]
                    break
            if found is not None:
                break
        m["pred_%s_start_matched_frame" % s] = found
    d = m["pred_minus_gt_inside_start_frames"]
    m["entry_timing_mae_frames"] = None if d is None else abs(d)
    m["entry_timing_mae_sec"] = sec(m["entry_timing_mae_frames"], fps)

    mask = [a == "outside" and b != "outside" for a, b in zip(g, p)]
    n_out = sum(1 for a in g if a == "outside")
    m["false_activation_rate"] = 0.0 if n_out == 0 else sum(mask) / n_out
    m["false_advisory_rate"] = m["false_activation_rate"]
    edges = sum(1 for i, v in enumerate(mask) if v and (i == 0 or not mask[i - 1]))
    m["false_activation_count"] = edges
    minutes = n / fps / 60 if fps else None
    per_min = edges / minutes if minutes else None
    for k in ("false_activations_per_minute", "false_positives_per_minute", "false_advisories_per_minute"):
        m[k] = per_min
    m["false_activations_per_hour"] = None if per_min is None else per_min * 60
    fa_ev = sum(1 for x in pa if not any(ov(x, y) >= 1 for y in ga))
    m["false_activation_events"] = fa_ev
    m["false_activation_events_per_hour"] = fa_ev / minutes * 60 if minutes else None
    m["pred_state_changes"] = len(ptr)
    m["flicker_per_min"] = len(ptr) / minutes if minutes else None

    m["mean_activation_persistence_frames"] = sum(b - a + 1 for a, b in pa) / len(pa) if pa else 0.0
    m["mean_activation_persistence_sec"] = sec(m["mean_activation_persistence_frames"], fps)

    g0 = next((i for i, v in enumerate(g) if v != "outside"), None)
    p0 = next((i for i, v in enumerate(p) if v != "outside"), None)
    err = None if g0 is None or p0 is None else p0 - g0
    m["advisory_start_error_frames"] = err
    m["advisory_start_error_sec"] = sec(err, fps)
    m["advisory_timing_mae_frames"] = None if err is None else abs(err)
    m["advisory_timing_mae_sec"] = sec(m["advisory_timing_mae_frames"], fps)
    gin0 = min(a for a, _ in gi) if gi else None
    m["lead_time_sec"] = None if gin0 is None or p0 is None or not fps else (gin0 - p0) / fps
    n_adv = sum(1 for a in g if a != "outside")
    m["late_advisory_rate"] = (
        None if g0 is None or p0 is None or n_adv == 0 else min(1.0, max(0, p0 - g0) / n_adv))
    cov = div(sum(1 for a, b in zip(g, p) if a != "outside" and b != "outside"), n_adv)
    m["advisory_coverage_ratio"] = cov
    m["simulated_speed_violation_reduction"] = None if cov is None else cov * 0.4

    ious, precs, recs, f1s = [], [], [], []
    for s in STATES:
        tp = sum(1 for a, b in zip(g, p) if a == s and b == s)
        fp = sum(1 for a, b in zip(g, p) if a != s and b == s)
        fn = sum(1 for a, b in zip(g, p) if a == s and b != s)
        iou = div(tp, tp + fp + fn)
        m["iou_" + s] = iou
        if iou is not None:
            ious.append(iou)
        pr, rc = div(tp, tp + fp), div(tp, tp + fn)
        if pr is not None:
            precs.append(pr)
        if rc is not None:
            recs.append(rc)
        ff = f1(pr, rc)
        if ff is not None:
            f1s.append(ff)
    mean = lambda xs: sum(xs) / len(xs) if xs else None
    m["mean_iou"] = mean(ious)
    m["macro_precision"] = mean(precs)
    m["macro_recall"] = mean(recs)
    m["macro_f1"] = mean(f1s)
    return m


def summarise(rows):
    keys = sorted({k for r in rows for k in r})
    out = {}
    for k in keys:
        vals = [r[k] for r in rows if r.get(k) is not None]
        out[k + "_n"] = len(vals)
        if not vals:
            out[k + "_mean"] = out[k + "_std"] = out[k + "_median"] = None
            continue
        out[k + "_mean"] = statistics.fmean(vals)
        out[k + "_std"] = statistics.pstdev(vals) if len(vals) > 1 else 0.0
        out[k + "_median"] = statistics.median(vals)
    return out


def evaluate(gt, preds, tol=0, min_ov=1):
    per_video, valid = {}, []
    for video in sorted(gt):
        states = gt[video]
        if not any(states.values()):
            per_video[video] = {"error": "empty_ground_truth"}
        elif video not in preds:
            per_video[video] = {"error": "missing predictions or states"}
        else:
            per_video[video] = evaluate_video(states, preds[video], tol, min_ov)
            valid.append(per_video[video])
    summary = summarise(valid)
    summary["videos_evaluated"] = len(valid)
    summary["videos_total"] = len(gt)
    return {
        "options": {"transition_tolerance_frames": tol, "min_event_overlap_frames": min_ov,
                    "tolerance_table": TOLERANCES},
        "per_video": per_video,
        "summary": summary,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gt", required=True)
    ap.add_argument("--pred", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--transition-tolerance-frames", type=int, default=0)
    ap.add_argument("--min-event-overlap-frames", type=int, default=1)
    a = ap.parse_args()
    res = evaluate(load_gt(a.gt), load_pred(a.pred), a.transition_tolerance_frames, a.min_event_overlap_frames)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=2, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
