#!/usr/bin/python3
"""Independent implementation of the temporal rules of issue 2 (cue groups, gated fusion, EMA, the
four-state machine), written from the rule text, not from the C++. Used by tests to cross-check
`workzone run --replay-perception` frame by frame.

Usage: reference_temporal.py TRACE.jsonl [CONFIG.json] > states.txt   (one "frame state" line per record)
CONFIG.json may override: clip_gate, yolo_weight, ema_beta, approach, entry, exit, confirm, timeout.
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


def main():
    cfg = dict(clip_gate=0.45, yolo_weight=0.6, ema_beta=0.3, approach=0.30, entry=0.70, exit=0.45,
               confirm=0.67, timeout=30.0)
    if len(sys.argv) > 2:
        cfg.update(json.load(open(sys.argv[2])))
    eps = 1e-9
    state, entered, ema = "OUTSIDE", None, 0.0
    low_since = None      # first frame time of the current run of s < approach, within the current state
    blocked = False       # re-entry disarmed after an APPROACHING timeout
    for line in open(sys.argv[1]):
        if not line.strip():
            continue
        rec = json.loads(line)
        t = rec["time_sec"]
        if entered is None:
            entered = t
        best = {g: 0.0 for g in GROUPS}
        for d in rec.get("detections", []):
            g = group(d["class"])
            if g:
                best[g] = max(best[g], d["score"])
        c_yolo = sum(best.values()) / len(GROUPS)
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
        print(rec["frame"], state)


if __name__ == "__main__":
    main()
