#!/usr/bin/env bash
# The README's accuracy rows for real footage: runs the default pipeline on the shared work-zone clips and
# the freeway clips without a work zone, scores them against tests/data/labels/clips.json (labelled by eye)
# and prints the rows. Speed reading is off: it does not change the states, and it is measured on rendered
# drives instead (tools/measure_speed.sh). Outputs in out/accuracy/. Needs ../shared (WORKZONE_SHARED_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
shared="${WORKZONE_SHARED_DIR:-$root/../shared}"
if [[ ! -d $shared/data/clips || ! -d $shared/data/negatives ]]; then
  echo "accuracy: $shared/data/clips and negatives/ not found (set WORKZONE_SHARED_DIR)" >&2
  exit 2
fi
bin="${WORKZONE_BIN:-build/release/bin/workzone}"
if [[ -z ${WORKZONE_BIN:-} ]]; then
  cmake --preset release >/dev/null
  cmake --build --preset release --target workzone >/dev/null
fi
out=out/accuracy
rm -rf "$out/runs" "$out/eval"
mkdir -p "$out"
printf 'speed:\n  enabled: false\n' > "$out/config.yaml"
# One of the freeway clips is truncated at its end: its run keeps the frames decoded, and the batch exits
# non-zero naming it (batch_summary.json), which is not a failure here.
for set in clips negatives; do
  "$bin" run --input "$shared/data/$set" -j 2 --config "$out/config.yaml" --out "$out/runs" --quiet ||
    echo "accuracy: $set: a video ended early (see $out/runs/batch_summary.json); its frames so far are scored"
done
"$bin" eval --gt tests/data/labels/clips.json --pred "$out/runs" --out "$out/eval" --no-plots >/dev/null
python3 - "$out" "$shared" <<'EOF'
import csv, json, os, sys
out, shared = sys.argv[1], sys.argv[2]
per = json.load(open(os.path.join(out, "eval", "metrics.json")))["per_video"]
clips = sorted(f for f in os.listdir(os.path.join(shared, "data", "clips")) if f.endswith(".mp4"))
negatives = sorted(f for f in os.listdir(os.path.join(shared, "data", "negatives")) if f.endswith(".mp4"))
acc = [per[c]["frame_accuracy"] for c in clips]
entered = sum(round(per[c]["event_recall"] * per[c]["gt_event_count"]) for c in clips)
zones = sum(per[c]["gt_event_count"] for c in clips)
false_inside = sum(per[c]["pred_event_count"] - round((per[c]["event_precision"] or 0) * per[c]["pred_event_count"])
                   for c in clips)
inside_frames = approach = neg_frames = 0
neg_acc = []
for n in negatives:
    rows = list(csv.DictReader(open(os.path.join(out, "runs", n[:-4], "timeline.csv"))))
    neg_frames += len(rows)
    inside_frames += sum(r["state"] == "INSIDE" for r in rows)
    approach += sum(1 for a, b in zip(rows, rows[1:]) if b["state"] == "APPROACHING" and a["state"] != "APPROACHING")
    neg_acc.append(per[n]["frame_accuracy"])
print("| material | frame accuracy | zones entered | false INSIDE | speed limits confirmed (wrong) |")
print("|---|---|---|---|---|")
print("| %d real work-zone clips | %.2f (%.2f-%.2f) | %d/%d | %d | - |"
      % (len(clips), sum(acc) / len(acc), min(acc), max(acc), entered, zones, false_inside))
print("| %d freeway clips, no work zone (%d frames) | %.2f | - | %d frames; %d APPROACHING activations | - |"
      % (len(negatives), neg_frames, sum(neg_acc) / len(neg_acc), inside_frames, approach))
print()
print("| clip | frame accuracy | INSIDE entered | INSIDE begins (s after the label) |")
print("|---|---|---|---|")
for c in clips:
    v = per[c]
    d = v.get("pred_minus_gt_inside_start_frames")
    fps = v.get("fps_estimate") or 30.0
    print("| %s | %.2f | %s | %s |" % (c[:-4], v["frame_accuracy"], "yes" if v["event_recall"] == 1 else "no",
                                       "%+.1f" % (d / fps) if d is not None else "-"))
EOF
echo "accuracy: per-clip scores in $out/eval/metrics.md"
