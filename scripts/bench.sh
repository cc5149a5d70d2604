#!/usr/bin/env bash
# Throughput on this machine: stage benchmarks (Google Benchmark) and end-to-end `workzone run` timings.
# Prints one table; numbers vary with machine load, so run it on an idle machine.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target workzone workzone_bench
bin=build/release/bin
out=out/bench
rm -rf "$out" && mkdir -p "$out"

"$bin/workzone_bench" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_format=console | tee "$out/stages.txt"

row() { printf '| %-58s | %10s |\n' "$1" "$2"; }
fps_of() { python3 -c 'import json,sys; print("%.0f" % json.load(open(sys.argv[1]))["fps"])' "$1/summary.json"; }
echo
row "end to end" "frames/s"
row "---" "---"
"$bin/workzone" synth --scenario two-zones --duration 1800 --no-video --seed 3 --out "$out/trace" >/dev/null
"$bin/workzone" run -q --replay-perception "$out/trace/perception.jsonl" --out "$out/replay"
row "replay, temporal stages only (54,000-frame trace, no video)" "$(fps_of "$out/replay")"
clip="$root/../shared/data/clips/boston.mp4"
if [[ -f $clip ]]; then
  "$bin/workzone" run -q --input "$clip" --out "$out/boston"
  row "boston.mp4 722x406, default config (cue detector + speed)" "$(fps_of "$out/boston")"
  printf 'speed:\n  enabled: false\n' > "$out/nospeed.yaml"
  "$bin/workzone" run -q --input "$clip" --config "$out/nospeed.yaml" --out "$out/boston_nospeed"
  row "boston.mp4, speed reading off" "$(fps_of "$out/boston_nospeed")"
else
  echo "(../shared/data/clips absent: real-clip rows skipped)"
fi
"$bin/workzone" synth --scenario default --seed 7 --out "$out/synth" >/dev/null
"$bin/workzone" run -q --input "$out/synth/drive.mp4" --out "$out/synth_run"
row "synthetic 960x540 drive, default config" "$(fps_of "$out/synth_run")"
