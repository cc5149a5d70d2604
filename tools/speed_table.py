#!/usr/bin/env python3
"""Aggregates `workzone eval-speed` results written by tools/measure_speed.sh into one table per scenario.

    python3 tools/speed_table.py OUT --seeds "501 502" --scenarios "speed-static speed-board"

Per scenario and sign kind: signs, read (the correct regulatory value confirmed on that sign), confirmations,
correct ones, precision, recall; then wrong regulatory values, advisory plaques reported as limits, limits
matching no sign, message-board passes read / total (and among the passes that show both phases for at
least MIN_PHASE_FRAMES legible frames: the generated boards alternate phases every 1.5 s, so some passes
show their value only while too small to read) and the median time from the first legible frame to
confirmation. Drives whose speed_truth.json names a render condition (blur, rain, night, glare, ...) also
get one row per condition when a scenario has more than one.
"""
import argparse
import json
import os
import statistics

MIN_PHASE_FRAMES = 3


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--scenarios", required=True)
    a = ap.parse_args()
    totals = {}
    for sc in a.scenarios.split():
        kinds = {}
        wrong = adv = unmatched = 0
        lat = []
        board_read = board_total = 0
        readable_read = readable_total = 0
        runs = 0
        by_condition = {}  # condition -> [drives, signs, read, confirmations, correct]
        for seed in a.seeds.split():
            path = os.path.join(a.out, sc, seed, "eval", "speed_metrics.json")
            if not os.path.exists(path):
                continue
            runs += 1
            m = json.load(open(path))
            truth_path = os.path.join(a.out, sc, seed, "speed_truth.json")
            truth_json = json.load(open(truth_path)) if os.path.exists(truth_path) else {}
            truth = {s["id"]: s for s in truth_json.get("signs", [])}
            cond = by_condition.setdefault(truth_json.get("render", {}).get("condition", "unknown"), [0] * 5)
            cond[0] += 1
            cond[1] += m["signs"]
            cond[2] += m["read"]
            cond[3] += m["confirmations"] + m["advisory_as_limit"] + m["unmatched_limits"]
            cond[4] += m["correct_confirmations"]
            wrong += m["wrong_value"]
            adv += m["advisory_as_limit"]
            unmatched += m["unmatched_limits"]
            for k, v in m["by_kind"].items():
                c = kinds.setdefault(k, [0, 0, 0, 0])
                c[0] += v["signs"]
                c[1] += v["read"]
                c[2] += v["confirmations"]
                c[3] += v["correct_confirmations"]
            for s in m["signs_detail"]:
                if s["kind"] == "message_board":
                    board_total += 1
                    board_read += 1 if s.get("read") else 0
                    phases = truth.get(s["id"], {}).get("legible_phase_frames")
                    if phases and min(phases) >= MIN_PHASE_FRAMES:
                        readable_total += 1
                        readable_read += 1 if s.get("read") else 0
                if "seconds_to_confirm" in s:
                    lat.append(s["seconds_to_confirm"])
        allc = [sum(c[i] for c in kinds.values()) for i in range(4)]
        allc[2] += adv + unmatched  # eval counts these as wrong confirmations outside any regulatory kind
        kinds_rows = sorted(kinds.items()) + [("all", allc)]
        print(f"## {sc} (seeds {a.seeds}, {runs} drives)\n")
        print("| kind | signs | read | confirmations | correct | precision | recall |")
        print("|---|---|---|---|---|---|---|")
        for k, c in kinds_rows:
            p = c[3] / c[2] if c[2] else float("nan")
            r = c[1] / c[0] if c[0] else float("nan")
            print(f"| {k} | {c[0]} | {c[1]} | {c[2]} | {c[3]} | {p:.3f} | {r:.3f} |")
        med = statistics.median(lat) if lat else float("nan")
        print(f"\n- wrong regulatory values: {wrong}")
        print(f"- advisory plaques reported as limits: {adv}")
        print(f"- limits matching no sign: {unmatched}")
        print(f"- message-board passes read: {board_read}/{board_total} "
              f"(showing both phases while legible: {readable_read}/{readable_total})")
        print(f"- median time first legible -> confirmed: {med:.2f} s (n = {len(lat)})\n")
        if len(by_condition) > 1:
            print("| condition | drives | signs | read | precision | recall |")
            print("|---|---|---|---|---|---|")
            for name, c in sorted(by_condition.items()):
                p = c[4] / c[3] if c[3] else float("nan")
                r = c[2] / c[1] if c[1] else float("nan")
                print(f"| {name} | {c[0]} | {c[1]} | {c[2]} | {p:.3f} | {r:.3f} |")
            print()
        t = totals.setdefault("x", [0, 0, 0, 0, 0, 0, 0])
        t[0] += wrong; t[1] += adv; t[2] += unmatched; t[3] += board_read; t[4] += board_total
        t[5] += readable_read; t[6] += readable_total
    if totals:
        t = totals["x"]
        print(f"## overall\n\n- wrong regulatory values: {t[0]}\n- advisory as limit: {t[1]}\n"
              f"- limits matching no sign: {t[2]}\n- message-board passes read: {t[3]}/{t[4]} "
              f"(showing both phases while legible: {t[5]}/{t[6]})\n")


if __name__ == "__main__":
    main()
