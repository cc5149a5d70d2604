#!/usr/bin/python3
"""Independent implementation of the temporal rules of issue 2 (cue groups, gated fusion, EMA, the
four-state machine), written from the rule text, not from the C++. Used by tests to cross-check
`workzone run --replay-perception` frame by frame.

Usage: reference_temporal.py TRACE.jsonl [CONFIG.json] > states.txt   (one "frame state" line per record)
CONFIG.json may override: clip_gate, yolo_weight, ema_beta, approach, entry, exit, confirm, timeout,
weights ({group: weight}, default 1 each) and crowd_gain (default 0).
tools/tune_cue_preset.py imports states() from here.
"""
import json
import sys

GROUPS = {
    "channelization": {"Cone", "Fence", "Drum", "Barricade", "Barrier", "Vertical Panel", "Tubular Marker"},
    "signage": {"Arrow Board", "Temporary Traffic Control Message Board", "Temporary Traffic Control Sign"},
    "equipment": {"Police Vehicle", "Work Vehicle", "Work Equipment"},
    "personnel": {"Police Officer", "Worker"},
}


def group(name):
    for g, members in GROUPS.items():
        if name in members or (g == "signage" and name.startswith("Temporary Traffic Control Sign: ")):
            return g
    return None


DEFAULTS = dict(clip_gate=0.45, yolo_weight=0.6, ema_beta=0.3, approach=0.30, entry=0.70, exit=0.45,
                confirm=0.67, timeout=30.0, weights={}, crowd_gain=0.0)


def c_yolo_of(detections, cfg):
    """Weighted mean over groups of min(1, best + crowd_gain * (sum of the others))."""
    best = {g: 0.0 for g in GROUPS}
    total = {g: 0.0 for g in GROUPS}
    for d in detections:
        g = group(d["class"])
        if g:
            best[g] = max(best[g], d["score"])
            total[g] += d["score"]
    weights = {g: cfg["weights"].get(g, 1.0) for g in GROUPS}
    terms = {g: min(1.0, best[g] + cfg["crowd_gain"] * (total[g] - best[g])) for g in GROUPS}
    return sum(weights[g] * terms[g] for g in GROUPS) / sum(weights.values())


def states(records, cfg):
    """Yields (frame, state) per perception record (dicts with time_sec, frame, detections, clip)."""
    eps = 1e-9
    state, entered, ema = "OUTSIDE", None, 0.0
    low_since = None      # first frame time of the current run of s < approach, within the current state
    blocked = False       # re-entry disarmed after an APPROACHING timeout
    for rec in records:
        t = rec["time_sec"]
        if entered is None:
            entered = t
        c_yolo = c_yolo_of(rec.get("detections", []), cfg)
        clip = rec.get("clip")
        fused = c_yolo if clip is None or c_yolo <= cfg["clip_gate"] else \
            cfg["yolo_weight"] * c_yolo + (1 - cfg["yolo_weight"]) * clip
        ema = cfg["ema_beta"] * fused + (1 - cfg["ema_beta"]) * ema
        s = ema
        low = s < cfg["approach"]
        if low and low_since is None:
            low_since = t
        if not low:
            low_since = None
        held = low_since is not None and t - low_since >= cfg["confirm"] - eps
        new, timed_out = state, False
        if state == "OUTSIDE":
            if low:
                blocked = False
            elif not blocked:
                new = "APPROACHING"
        elif state == "APPROACHING":
            if s >= cfg["entry"]:
                new = "INSIDE"
            elif held:
                new = "OUTSIDE"
            elif t - entered >= cfg["timeout"] - eps:
                new, timed_out = "OUTSIDE", True
        elif state == "INSIDE":
            if s < cfg["exit"]:
                new = "EXITING"
        elif state == "EXITING":
            if s >= cfg["entry"]:
                new = "INSIDE"
            elif held:
                new = "OUTSIDE"
        if new != state:
            state, entered = new, t
            low_since = t if low else None
            if state == "OUTSIDE":
                blocked = timed_out
        yield rec["frame"], state


def main():
    cfg = dict(DEFAULTS)
    if len(sys.argv) > 2:
        cfg.update(json.load(open(sys.argv[2])))
    records = (json.loads(line) for line in open(sys.argv[1]) if line.strip())
    for frame, state in states(records, cfg):
        print(frame, state)


if __name__ == "__main__":
    main()
