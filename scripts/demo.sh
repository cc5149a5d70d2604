#!/usr/bin/env bash
# The main job on a built-in input: renders a drive through a work zone with speed signs (`workzone synth
# --scenario demo`), runs the default pipeline on its video (cue detector, context verifier, speed-limit
# reading: nothing replayed) with the overlay, scores the run against the drive's truth, and prints the state
# timeline, the limits confirmed and the scores. Outputs in out/demo/ (report.html shows the overlay video).
# Installs and builds what is missing; quick when nothing changed. WORKZONE_DEMO_SEED picks another drive;
# WORKZONE_BIN=path runs that program instead of building the release one.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin="${WORKZONE_BIN:-build/release/bin/workzone}"
if [[ -z ${WORKZONE_BIN:-} ]]; then
  bash scripts/setup.sh
  cmake --preset release >/dev/null
  cmake --build --preset release --target workzone
fi
seed="${WORKZONE_DEMO_SEED:-7}"
out=out/demo
mkdir -p "$out"
# The drive is rendered again when the program is newer than it (the renderer may have changed).
if [[ ! -f $out/drive/drive.mp4 || $bin -nt $out/drive/drive.mp4 || ! -f $out/drive/seed-$seed ]]; then
  rm -rf "$out/drive"
  echo "demo: rendering the drive (workzone synth --scenario demo --seed $seed)"
  "$bin" synth --scenario demo --seed "$seed" --out "$out/drive" >"$out/synth.log"
  touch "$out/drive/seed-$seed"
fi
rm -rf "$out/runs" "$out/plots" "$out/speed_eval"
echo "demo: running the default pipeline on the drive's video (workzone run --overlay)"
"$bin" run --input "$out/drive/drive.mp4" --overlay --quiet --out "$out/runs/drive"
"$bin" eval --gt "$out/drive/ground_truth.json" --pred "$out/runs" --out "$out" >/dev/null
"$bin" eval-speed --truth "$out/drive/speed_truth.json" --run "$out/runs/drive" --out "$out/speed_eval" >/dev/null
"$bin" report "$out" --out "$out/report.html" >/dev/null
python3 tools/demo_report.py --drive "$out/drive" --run "$out/runs/drive" --eval "$out" --speed-eval "$out/speed_eval"
echo
echo "Outputs: $out/runs/drive/ (timeline.csv, events.jsonl, overlay.mp4), scores $out/metrics.md,"
echo "         $out/speed_eval/speed_metrics.md, and $out/report.html (open it in a browser)."
