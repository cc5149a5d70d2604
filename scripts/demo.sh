#!/usr/bin/env bash
# The main job on a built-in input: generates a synthetic drive through a work zone (video, ground truth and
# a perception trace), runs the pipeline on it with the overlay, and scores the result against the truth.
# Outputs land in out/demo/. Installs and builds what is missing; quick when nothing changed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target workzone
bin=build/release/bin/workzone
out=out/demo
mkdir -p "$out"
if [[ ! -f $out/drive/drive.mp4 ]]; then
  "$bin" synth --scenario default --seed 7 --out "$out/drive"
fi
"$bin" run --input "$out/drive/drive.mp4" --replay-perception "$out/drive/perception.jsonl" --overlay --out "$out/runs/drive"
"$bin" eval --gt "$out/drive/ground_truth.json" --pred "$out/runs" --out "$out/eval"
echo "demo: timeline, events and overlay in $out/runs/drive/, scores $out/eval/"
