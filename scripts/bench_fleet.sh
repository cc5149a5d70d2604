#!/usr/bin/env bash
# Fleet scaling on this machine: the same 12 synthetic drives planned as one shard and as two, each
# submitted to a single-node Slurm (scripts/slurm_local.sh, started and stopped here) with one CPU a
# task, timed from `fleet submit --slurm` until the merge job has finished. Prints both times, the
# speed-up (one task / two tasks) and how loaded the machine was (load average, and the share of CPU
# time that was not ours), since other work on the machine slows the two-task run most.
#
#   scripts/bench_fleet.sh            # needs root, slurm-wlm and munge
# Environment: WORKZONE_BIN (default: the release build, built here), BENCH_FLEET_DRIVES (12),
# BENCH_FLEET_SIZE (960x540), BENCH_FLEET_REPEAT (1: each configuration once), BENCH_FLEET_OUT
# (out/bench_fleet), BENCH_FLEET_SPEED_MODE (auto: the default `workzone run` does).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
drives=${BENCH_FLEET_DRIVES:-12}
size=${BENCH_FLEET_SIZE:-960x540}
repeat=${BENCH_FLEET_REPEAT:-1}
speed_mode=${BENCH_FLEET_SPEED_MODE:-auto}
out="$(realpath -m "${BENCH_FLEET_OUT:-out/bench_fleet}")"
if [[ -z ${WORKZONE_BIN:-} ]]; then
  bash scripts/setup.sh
  cmake --preset release >/dev/null
  cmake --build --preset release --target workzone
  WORKZONE_BIN="$root/build/release/bin/workzone"
fi
bin="$(realpath "$WORKZONE_BIN")"
[[ $(id -u) == 0 ]] || { echo "bench_fleet: needs root (single-node Slurm)" >&2; exit 3; }

rm -rf "$out" && mkdir -p "$out" && chmod 755 "$out"
export WORKZONE_SLURM_DIR="$out/slurm" WORKZONE_SLURM_PORT="${WORKZONE_SLURM_PORT:-16837}"
trap 'bash "$root/scripts/slurm_local.sh" stop >/dev/null 2>&1 || true' EXIT
eval "$(bash scripts/slurm_local.sh start)"

# Whole short work zones (signs to read, devices to see) at 10 fps; lengths 12 to 23 s so the two-shard
# split has to balance them.
width=${size%x*}
height=${size#*x}
for ((i = 1; i <= drives; i++)); do
  "$bin" synth --scenario short --seed "$i" --fps 10 --duration $((11 + i)) --width "$width" \
    --height "$height" --out "$out/drives/d$(printf %02d "$i")" >/dev/null
done

# CPU jiffies: all busy, and idle+iowait, from /proc/stat's first line.
cpu_busy() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9, $5+$6}' /proc/stat; }
# run_once SHARDS LABEL -> "seconds load_before load_after others_share"; our CPU is the utime+stime of
# each `fleet task` process, sampled while it lives.
run_once() {
  local shards=$1 dir="$out/$2"
  "$bin" fleet plan --input "$out/drives" --out "$dir" --shards "$shards" >/dev/null
  local load0 b0 i0 b1 i1 t0 t1 ours=0
  load0="$(cut -d' ' -f1 /proc/loadavg)"
  read -r b0 i0 < <(cpu_busy)
  t0="$(date +%s.%N)"
  "$bin" fleet submit "$dir" --slurm --cpus-per-task 1 --speed-mode "$speed_mode" >/dev/null
  declare -A last=()
  while [[ -n "$(squeue -h -o %A)" ]]; do
    for p in $(pgrep -f "fleet task $dir" || true); do
      local j
      j="$(awk '{print $14+$15}' "/proc/$p/stat" 2>/dev/null || echo 0)"
      last[$p]=$j
    done
    sleep 0.2
  done
  t1="$(date +%s.%N)"
  read -r b1 i1 < <(cpu_busy)
  for p in "${!last[@]}"; do ours=$((ours + last[$p])); done
  python3 - "$t0" "$t1" "$b0" "$b1" "$i0" "$i1" "$ours" "$load0" "$(cut -d' ' -f1 /proc/loadavg)" <<'EOF'
import os, sys
t0, t1, b0, b1, i0, i1, ours = map(float, sys.argv[1:8])
busy = b1 - b0
others = max(0.0, busy - ours) / max(1.0, busy + (i1 - i0))
print(f"{t1 - t0:.1f} {sys.argv[8]} {sys.argv[9]} {100 * others:.0f}")
EOF
}

printf '| %-24s | %9s | %12s | %17s |\n' "configuration" "seconds" "load 1 min" "CPU used by others"
printf '| %-24s | %9s | %12s | %17s |\n' "---" "---" "---" "---"
one_total=0 two_total=0
for ((r = 1; r <= repeat; r++)); do
  for shards in 1 2; do
    read -r secs l0 l1 others < <(run_once "$shards" "run$r-$shards")
    printf '| %-24s | %9s | %5s -> %-4s | %16s%% |\n' "$drives drives, $shards task(s)" "$secs" "$l0" "$l1" "$others"
    if ((shards == 1)); then one_total=$(python3 -c "print($one_total + $secs)"); else two_total=$(python3 -c "print($two_total + $secs)"); fi
  done
done
# The two ways of running the plan must give the same timelines.
for f in "$out/run1-1"/runs/*/timeline.csv; do
  cmp -s "$f" "$out/run1-2/${f#"$out/run1-1/"}" || { echo "bench_fleet: timelines differ: $f" >&2; exit 1; }
done
python3 -c "print(f'speed-up, two tasks over one: {$one_total / $two_total:.2f}x (target >= 1.7x)')"
