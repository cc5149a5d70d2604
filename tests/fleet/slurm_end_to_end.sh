#!/usr/bin/env bash
# End to end on a real single-node Slurm (scripts/slurm_local.sh, its own folder and ports): plan four
# short synthetic drives and a broken file into two shards, submit --slurm, cancel one task in the middle
# of a video, check the merge reports that video missing, resubmit, and check that every video is
# complete, none was completed twice, nothing is lost, only the missing work was resubmitted, and the
# merged outputs equal those of `fleet submit --local` on the same plan byte for byte.
#
#   slurm_end_to_end.sh WORKZONE_BINARY SLURM_LOCAL_SH
# Exit 77 (ctest: skipped) with one line saying why when this machine cannot run Slurm.
set -euo pipefail
workzone="$(realpath "$1")"
slurm_local="$(realpath "$2")"

skip() { echo "SKIPPED: $*"; exit 77; }
die() { echo "FAILED: $*" >&2; exit 1; }
[[ $(id -u) == 0 ]] || skip "needs root to run a single-node Slurm (slurmd, munged)"
for p in munged slurmctld slurmd sbatch squeue scancel; do
  command -v "$p" >/dev/null 2>&1 || [[ -x /usr/sbin/$p ]] || skip "$p not installed (apt-get install slurm-wlm munge)"
done

tmp="$(mktemp -d /tmp/workzone-fleet-e2e.XXXXXX)"
chmod 755 "$tmp"  # munged runs as munge and must reach its socket folder inside
export WORKZONE_SLURM_DIR="$tmp/slurm"
# Two free ports in a range no default service uses, so parallel runs and a system Slurm coexist.
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
for ((try = 0; try < 50; try++)); do
  p=$((20000 + (RANDOM % 10000) * 2))
  port_free "$p" && port_free $((p + 1)) && break
done
export WORKZONE_SLURM_PORT="$p"
cleanup() {
  bash "$slurm_local" stop >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT

set +e
bash "$slurm_local" start >"$tmp/start.log" 2>&1
rc=$?
set -e
if ((rc == 3)); then skip "$(tail -1 "$tmp/start.log")"; fi
((rc == 0)) || { cat "$tmp/start.log" >&2; die "scripts/slurm_local.sh start failed"; }
eval "$(bash "$slurm_local" env)"

cd "$tmp"
for i in 1 2 3 4; do
  "$workzone" synth --scenario short --seed "$i" --fps 10 --duration 20 --width 320 --height 180 \
    --out "drives/d$i" >/dev/null
done
echo "not a video" >drives/broken.mp4
"$workzone" fleet plan --input drives --out slurm_run --shards 2 >"$tmp/plan.log" 2>&1
mkdir local_run
cp slurm_run/plan.json slurm_run/ground_truth.json local_run/  # the same plan, run without a scheduler

json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
wait_for_empty_queue() {
  local i
  for ((i = 0; i < 1200; i++)); do
    [[ -z "$(squeue -h -o %A)" ]] && return 0
    sleep 0.1
  done
  squeue >&2
  die "jobs still queued after 120 s"
}

"$workzone" fleet submit slurm_run --slurm --speed-mode off >"$tmp/submit1.log"
array="$(json slurm_run/submissions/1/submission.json "d['array_job']")"

# Cancel shard 0's task while one of its videos is part-way: its run has rows in work/, not all of them.
shard0="$(json slurm_run/plan.json "' '.join(s for s in d['shards'][0]['videos'] if s != 'broken')")"
victim=""
shopt -s nullglob
for ((i = 0; i < 3000; i++)); do
  [[ -z $victim ]] || break
  for id in $shard0; do
    for run in slurm_run/work/"$id"/*/; do
      # The run may finish and move to runs/ between two looks: a vanished file counts as no rows.
      rows=$(($({ wc -l <"$run/timeline.csv"; } 2>/dev/null || echo 1) - 1))
      if ((rows >= 2 && rows <= 100)); then victim="$id"; break 2; fi
    done
  done
  sleep 0.02
done
shopt -u nullglob
[[ -n $victim ]] || die "never saw a shard-0 video in progress"
scancel "${array}_0"
wait_for_empty_queue

# The merge after the cancel: the victim is missing (interrupted), not done, not failed.
summary=slurm_run/batch_summary.json
[[ -f $summary ]] || die "the merge job wrote no batch_summary.json"
[[ "$(json $summary "[m['video'] for m in d['missing'] if m['video'] == '$victim'][0]")" == "$victim" ]] ||
  die "$victim is not reported missing after its task was cancelled"
json $summary "[m['reason'] for m in d['missing'] if m['video'] == '$victim'][0]" | grep -q interrupted ||
  die "$victim is missing but not said to be interrupted"
[[ ! -e slurm_run/runs/$victim ]] || die "the cancelled run of $victim was taken for a finished one"
"$workzone" fleet status slurm_run >"$tmp/status1.log"
grep -q "^shard 0: failed" "$tmp/status1.log" || { cat "$tmp/status1.log" >&2; die "status does not call shard 0 failed"; }
missing_before="$(json $summary "' '.join(sorted(m['video'] for m in d['missing']))")"

"$workzone" fleet submit slurm_run --slurm >"$tmp/submit2.log"
[[ "$(json slurm_run/submissions/2/submission.json "d['shards']")" == "[0]" ]] || die "the resubmission is not shard 0 alone"
[[ "$(json slurm_run/submissions/2/submission.json "' '.join(d['videos'])")" == "$missing_before" ]] ||
  die "the resubmission does not run exactly the missing videos ($missing_before)"
wait_for_empty_queue

# Every video complete or failed for its own reason, each completed exactly once, nothing left over.
[[ "$(json $summary "d['counts']")" == "{'done': 4, 'failed': 1, 'missing': 0}" ]] ||
  die "after the resubmission: $(json $summary "d['counts']")"
[[ "$(json $summary "d['failed'][0]['video']")" == broken ]] || die "the failed entry is not the broken file"
python3 - slurm_run "$victim" <<'EOF' || die "completions.log does not show each video completed once"
import collections, json, sys
root, victim = sys.argv[1], sys.argv[2]
lines = [json.loads(l) for l in open(root + "/completions.log")]
count = collections.Counter(l["video"] for l in lines)
assert sorted(count) == ["d1__drive", "d2__drive", "d3__drive", "d4__drive"], count
assert set(count.values()) == {1}, count
by = {l["video"]: l["by"]["submission"] for l in lines}
assert by[victim] == 2, by
EOF
[[ -z "$(find slurm_run/work -mindepth 1 2>/dev/null)" ]] || die "unfinished runs left in work/: $(ls -R slurm_run/work)"

"$workzone" fleet submit local_run --local --speed-mode off >"$tmp/local.log" 2>&1 || true
[[ "$(json local_run/batch_summary.json "d['counts']")" == "{'done': 4, 'failed': 1, 'missing': 0}" ]] ||
  die "--local: $(json local_run/batch_summary.json "d['counts']")"
compared=0
for f in batch_summary.json eval/metrics.json eval/metrics.md \
  $(cd local_run && echo runs/*/timeline.csv runs/*/events.jsonl runs/*/perception.jsonl); do
  cmp -s "slurm_run/$f" "local_run/$f" || die "--slurm and --local differ in $f"
  compared=$((compared + 1))
done
((compared == 15)) || die "compared $compared files, expected 15"
echo "PASSED: cancelled $victim mid-video, resubmitted shard 0 ($missing_before), 4 done once each, 1 failed; --slurm == --local (15 files)"
