#!/usr/bin/env bash
# Reproducible speed-limit measurement on generated drives the reader was not developed on.
#
#   tools/measure_speed.sh [--bin build/release/workzone] [--out out/measure_speed] \
#                          [--seeds "501 502 503 504 505"] [--scenarios "speed-static speed-digital ..."] \
#                          [--config FILE] [--run-args "--speed-mode sync"] [--paced | --emulate]
#
# For every scenario x seed: `workzone synth` (drive.mp4 + speed_truth.json; values, layout, background and,
# for speed-degraded, the degradation all follow from the seed), `workzone run` with the default config (or
# --config), `workzone eval-speed`; then tools/speed_table.py prints one table per scenario. Everything goes
# to OUT (drives are deleted after scoring unless KEEP=1); the tables also to OUT/tables.md.
# Development used seeds 1-50; keep 501+ for measurement only.
# --paced replays each drive like a live camera (a GStreamer pipeline ending in `appsink sync=true`, so the
# frame loop runs at 30 fps and OCR reads on its worker at speed.ocr_hz): the live path's numbers. Paced drives
# run one at a time, in real time (~40 s each), and need the GStreamer plugins scripts/setup.sh installs.
# --emulate replays each drive with the live timing, inline (`--speed-mode emulate`): the live path's
# numbers without the run-to-run noise of --paced, and drives may run side by side.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="$here/build/release/bin/workzone"
out="$here/out/measure_speed"
seeds="501 502 503 504 505"
scenarios="speed-static speed-digital speed-board speed-mixed speed-degraded"
config=""
run_args=""
paced=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --scenarios) scenarios="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --run-args) run_args="$2"; shift 2 ;;
    --paced) paced=1; shift ;;
    --emulate) run_args="$run_args --speed-mode emulate"; shift ;;
    -h|--help) sed -n 2,17p "$0"; exit 0 ;;
    *) echo "measure_speed: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -x "$bin" ]] || { echo "measure_speed: $bin not built (cmake --build --preset release --target workzone)" >&2; exit 2; }
mkdir -p "$out"
start=$(date +%s)
for sc in $scenarios; do
  for seed in $seeds; do
    d="$out/$sc/$seed"
    mkdir -p "$d"
    if [[ ! -f "$d/eval/speed_metrics.json" ]]; then
      "$bin" synth --scenario "$sc" --seed "$seed" --out "$d/drive" > "$d/synth.log" 2>&1
      cargs=()
      [[ -n "$config" ]] && cargs=(--config "$config")
      input="$d/drive/drive.mp4"
      if [[ $paced == 1 ]]; then
        input="filesrc location=$input ! decodebin ! videoconvert ! video/x-raw,format=BGR ! appsink sync=true"
      fi
      # shellcheck disable=SC2086
      "$bin" run --input "$input" --out "$d/run" --quiet "${cargs[@]}" $run_args > "$d/run.log" 2>&1
      "$bin" eval-speed --truth "$d/drive/speed_truth.json" --run "$d/run" --out "$d/eval" > /dev/null
      cp "$d/drive/speed_truth.json" "$d/speed_truth.json"
      [[ "${KEEP:-0}" == 1 ]] || rm -rf "$d/drive"
    fi
    echo "$sc seed $seed: $(( $(date +%s) - start )) s" >&2
  done
done
python3 "$here/tools/speed_table.py" "$out" --seeds "$seeds" --scenarios "$scenarios" | tee "$out/tables.md"
echo "total $(( $(date +%s) - start )) s" | tee -a "$out/tables.md"
