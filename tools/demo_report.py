#!/usr/bin/env python3
"""Prints what scripts/demo.sh found: the state timeline against the truth, the speed limits confirmed
against the signs on the drive, the scores, and where the run falls short, why (from the run's own data).

    tools/demo_report.py --drive DRIVE_DIR --run RUN_DIR --eval EVAL_DIR --speed-eval SPEED_EVAL_DIR

DRIVE_DIR is what `workzone synth` wrote (ground_truth.json, speed_truth.json), RUN_DIR what `workzone run`
wrote (timeline.csv, events.jsonl, summary.json, config.yaml), EVAL_DIR what `workzone eval` wrote
(metrics.json) and SPEED_EVAL_DIR what `workzone eval-speed` wrote (speed_metrics.json). Standard library only.
"""
import argparse
import csv
import json
import os
import re
import sys

STATES = ["OUTSIDE", "APPROACHING", "INSIDE", "EXITING"]
KIND_NAMES = {
    "r2_1": "R2-1 SPEED LIMIT sign",
    "digital_sign": "digital speed sign",
    "message_board": "message board",
    "advisory_plaque": "advisory plaque (W13-1P)",
}


def load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def truth_entries(gt, fps):
    """(state, start frame) for each state change of the truth, in order."""
    intervals = []
    for state, spans in gt.items():
        for start, end in spans:
            intervals.append((start, end, state.upper()))
    intervals.sort()
    entries = []
    for start, _end, state in intervals:
        if not entries or entries[-1][0] != state:
            entries.append((state, start))
    return entries


def run_entries(timeline):
    entries = []
    for row in timeline:
        if not entries or entries[-1][0] != row["state"]:
            entries.append((row["state"], int(row["frame"]), float(row["time_sec"])))
    return entries


def config_number(config_text, section, key):
    """A number from the run's config.yaml (flat two-level sections as `workzone config` writes them)."""
    m = re.search(r"^%s:\s*\n((?:[ ]+.*\n)+)" % re.escape(section), config_text, re.M)
    if not m:
        return None
    k = re.search(r"^\s+%s:\s*([-0-9.eE]+)\s*$" % re.escape(key), m.group(1), re.M)
    return float(k.group(1)) if k else None


def group_weights(config_text):
    m = re.search(r"^  group_weights:\s*\n((?:    .*\n)+)", config_text, re.M)
    if not m:
        return {}
    return {k: float(v) for k, v in re.findall(r"^\s+([a-z_]+):\s*([-0-9.eE]+)", m.group(1), re.M)}


def seconds(frame, fps):
    return frame / fps


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--drive", required=True)
    ap.add_argument("--run", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--speed-eval", required=True)
    a = ap.parse_args()

    gt_all = load_json(os.path.join(a.drive, "ground_truth.json"))
    clip, gt = next(iter(gt_all.items()))
    speed_truth = load_json(os.path.join(a.drive, "speed_truth.json"))
    fps = float(speed_truth.get("fps", 30.0))
    with open(os.path.join(a.run, "timeline.csv"), encoding="utf-8") as f:
        timeline = list(csv.DictReader(f))
    summary = load_json(os.path.join(a.run, "summary.json"))
    with open(os.path.join(a.run, "config.yaml"), encoding="utf-8") as f:
        config_text = f.read()
    metrics = load_json(os.path.join(a.eval, "metrics.json"))["per_video"][clip]
    speed = load_json(os.path.join(a.speed_eval, "speed_metrics.json"))
    events = []
    with open(os.path.join(a.run, "events.jsonl"), encoding="utf-8") as f:
        events = [json.loads(line) for line in f if line.strip()]

    frames = len(timeline)
    duration = frames / fps
    print()
    print("workzone demo: a rendered %.0f s drive (%dx%d, %.0f fps) through one work zone with %d speed signs"
          % (duration, speed_truth.get("width", 0), speed_truth.get("height", 0), fps,
             len(speed_truth.get("signs", []))))
    print("  ran: detector %s (preset %s), verifier %s, speed reading %s"
          % (summary.get("detector", "?"), summary.get("preset", "?"), summary.get("verifier", "?"),
             summary.get("speed", {}).get("mode", "off") if summary.get("speed", {}).get("enabled") else "off"))
    wall = summary.get("seconds_wall")
    if wall:
        rate = summary.get("frames", frames) / wall
        print("  %d frames in %.0f s: %.0f frames/s, overlay video included" % (summary.get("frames", frames), wall, rate))
        load = os.getloadavg()[0]
        cores = os.cpu_count() or 1
        if load > cores:
            print("  (other jobs share this machine: load average %.1f on %d cores, so this is slower than it can be)"
                  % (load, cores))

    # --- states ---------------------------------------------------------------------------------------
    print()
    print("State timeline: when each state began")
    print("  %-12s %10s %10s   %s" % ("state", "truth", "workzone", "difference"))
    truth = truth_entries(gt, fps)
    pred = run_entries(timeline)
    late = {}
    used = set()
    for state, start in truth:
        if start == 0 and state == "OUTSIDE":
            continue
        match = None
        for i, (s, frame, t) in enumerate(pred):
            if s == state and i not in used and frame > 0:
                match = (i, frame, t)
                break
        t_truth = seconds(start, fps)
        if match is None:
            print("  %-12s %9.1fs %10s   never entered" % (state, t_truth, "-"))
            late[state] = None
            continue
        used.add(match[0])
        diff = match[2] - t_truth
        late[state] = diff
        word = "late" if diff > 0 else "early"
        print("  %-12s %9.1fs %9.1fs   %+.1f s %s" % (state, t_truth, match[2], diff, word if diff else ""))
    extra = [p for i, p in enumerate(pred) if i not in used and p[1] > 0]
    for s, _frame, t in extra:
        print("  %-12s %10s %9.1fs   not in the truth" % (s, "-", t))

    # --- speed ----------------------------------------------------------------------------------------
    print()
    print("Speed limits: the signs on the drive and what workzone confirmed")
    detail = {d["id"]: d for d in speed.get("signs_detail", [])}
    advisory_events = [e for e in events if e.get("type") == "speed_limit" and e.get("field") == "advisory_mph"]
    print("  %-28s %5s %10s %12s   %s" % ("sign", "value", "legible", "confirmed", "result"))
    for sign in speed_truth.get("signs", []):
        kind = KIND_NAMES.get(sign["kind"], sign["kind"])
        legible = sign.get("first_legible_frame")
        legible_s = "%9.1fs" % seconds(legible, fps) if legible is not None else "%10s" % "-"
        if not sign.get("regulatory", False):
            hit = [e for e in advisory_events if e.get("advisory_mph") == sign["value_mph"]]
            if hit:
                print("  %-28s %5d %s %11.1fs   advisory, never the limit (right)"
                      % (kind, sign["value_mph"], legible_s, hit[0]["time_sec"]))
            else:
                print("  %-28s %5d %s %12s   advisory, not reported" % (kind, sign["value_mph"], legible_s, "-"))
            continue
        d = detail.get(sign["id"], {})
        confirmations = d.get("confirmations", [])
        if confirmations:
            c = confirmations[0]
            ok = c.get("value_mph") == sign["value_mph"]
            print("  %-28s %5d %s %11.1fs   %s" % (kind, sign["value_mph"], legible_s, seconds(c["frame"], fps),
                                                  "right" if ok else "WRONG: %s" % c.get("value_mph")))
        else:
            print("  %-28s %5d %s %12s   missed" % (kind, sign["value_mph"], legible_s, "-"))
    print("  %d of %d regulatory signs confirmed, %d wrong values, %d advisory plaques taken for a limit"
          % (speed.get("correct_confirmations", 0), speed.get("signs", 0),
             speed.get("wrong_value", 0),
             speed.get("advisory_as_limit", 0)))

    # --- scores ---------------------------------------------------------------------------------------
    print()
    print("Scores (workzone eval; every metric is defined in docs/metrics.md)")
    print("  frame accuracy %.2f   mean IoU per state %.2f (OUTSIDE %.2f, APPROACHING %.2f, INSIDE %.2f, EXITING %.2f)"
          % (metrics["frame_accuracy"], metrics["mean_iou"], metrics["iou_outside"], metrics["iou_approaching"],
             metrics["iou_inside"], metrics["iou_exiting"]))
    print("  work zone entered: INSIDE event precision %.2f, recall %.2f; entry %.1f s after the truth"
          % (metrics["event_precision"], metrics["event_recall"], metrics["entry_timing_mae_sec"]))
    print("  false activations %d; state changes %d (the truth has %d)"
          % (metrics["false_activation_events"], metrics["pred_state_changes"], metrics["transition_gt_count"]))

    # --- why ------------------------------------------------------------------------------------------
    notes = []
    approach_late = late.get("APPROACHING")
    if approach_late is None or approach_late > 2.0:
        start = next(f for s, f in truth if s == "APPROACHING")
        end = next((f for s, f, _t in pred if s == "APPROACHING"), frames)
        rows = timeline[start:end]
        thr = config_number(config_text, "state_machine", "approach_threshold")
        weights = group_weights(config_text)
        peak_ema = max((float(r["c_ema"]) for r in rows), default=0.0)
        mean_yolo = sum(float(r["c_yolo"]) for r in rows) / max(1, len(rows))
        why = ("APPROACHING begins %.1f s late. The truth starts it when the first advance warning sign is in view "
               "(about 12 px tall); between then and workzone's APPROACHING, c_yolo averaged %.2f and c_ema "
               "stayed under approach_threshold %s (at most %.3f)."
               % (approach_late or duration, mean_yolo, "%.2f" % thr if thr is not None else "?", peak_ema))
        if weights:
            total = sum(weights.values())
            sig = weights.get("signage")
            if sig is not None and total > 0:
                why += (" With the cue preset's group weights the signage group is %.0f of %.1f of c_yolo, so "
                        "warning signs alone lift it to at most %.2f: the state waits for channelization."
                        % (sig, total, sig / total))
        notes.append(why)
    outside_late = late.get("OUTSIDE")
    if outside_late is not None and outside_late > 1.0:
        confirm = config_number(config_text, "state_machine", "outside_confirm_s")
        notes.append("OUTSIDE returns %.1f s after the truth: it needs c_ema below approach_threshold for "
                     "outside_confirm_s (%s s), which keeps a zone from flickering off between devices."
                     % (outside_late, "%.1f" % confirm if confirm is not None else "?"))
    entry_late = late.get("INSIDE")
    if entry_late is not None and entry_late > 1.0:
        notes.append("INSIDE begins %.1f s after the first channelizing device: the slow EMA of the cue preset "
                     "(ema_beta %s per frame) trades this delay for no flicker on a per-frame colour detector."
                     % (entry_late, config_number(config_text, "fusion", "ema_beta")))
    if notes:
        print()
        print("Where it falls short, and why")
        for n in notes:
            words = n.split()
            line = "  -"
            for w in words:
                if len(line) + 1 + len(w) > 108:
                    print(line)
                    line = "   "
                line += " " + w
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
