#!/usr/bin/env bash
# A single-node Slurm on 127.0.0.1 (munged, slurmctld, slurmd) for tests and for trying `workzone fleet`.
#
#   scripts/slurm_local.sh start    # prints the `export SLURM_CONF=...` line to use it
#   scripts/slurm_local.sh stop     # cancels its jobs, stops the three daemons; nothing keeps running
#   scripts/slurm_local.sh status   # which daemons run; exit 0 when all three do
#   scripts/slurm_local.sh env      # the export line only
#
# Everything (munge key and socket, slurm.conf, state, spool, logs, pid files) lives in one folder of its
# own, WORKZONE_SLURM_DIR (default /tmp/workzone-slurm); the ports are WORKZONE_SLURM_PORT (slurmctld,
# default 16817) and the next one (slurmd), so several instances and a system Slurm can coexist. start and
# stop are idempotent. Needs root (slurmd runs jobs as their user) and Debian's slurm-wlm and munge.
# Exit codes: 0 done, 2 usage, 3 cannot run here (not root, packages absent), 1 a daemon failed.
set -euo pipefail

dir="${WORKZONE_SLURM_DIR:-/tmp/workzone-slurm}"
port="${WORKZONE_SLURM_PORT:-16817}"
conf="$dir/slurm.conf"
munge_dir="$dir/munge"
socket="$munge_dir/munge.sock"

say() { echo "slurm_local: $*" >&2; }

# pid from a pid file when that process is alive and is the expected program (a reused pid is not ours).
live_pid() {
  local file=$1 name=$2 pid
  [[ -f $file ]] || return 1
  pid="$(tr -dc 0-9 <"$file")"
  [[ -n $pid && -r /proc/$pid/comm ]] || return 1
  [[ "$(cat "/proc/$pid/comm")" == "$name" ]] || return 1
  echo "$pid"
}

# Sends TERM to each live daemon of "file:name" pairs, waits up to 10 s for all, then KILLs what is left.
stop_pids() {
  local pair pids=() pid i
  for pair in "$@"; do
    pid="$(live_pid "${pair%%:*}" "${pair##*:}")" && { kill -TERM "$pid" 2>/dev/null || true; pids+=("$pid"); }
  done
  for ((i = 0; i < 100; i++)); do
    local alive=0
    for pid in "${pids[@]+"${pids[@]}"}"; do [[ -d /proc/$pid ]] && alive=1; done
    ((alive)) || break
    sleep 0.1
  done
  for pid in "${pids[@]+"${pids[@]}"}"; do
    if [[ -d /proc/$pid ]]; then
      say "$(cat "/proc/$pid/comm" 2>/dev/null) ($pid) did not stop on TERM; killing it"
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
  for pair in "$@"; do rm -f "${pair%%:*}"; done
}

# Step daemons of this instance run in its log folder (slurmd's working directory).
instance_steps() {
  local p
  for p in /proc/[0-9]*; do
    [[ "$(cat "$p/comm" 2>/dev/null)" == slurmstepd ]] || continue
    [[ "$(readlink "$p/cwd" 2>/dev/null)" == "$dir/log" ]] && echo "${p#/proc/}"
  done
  return 0
}

running() {
  live_pid "$munge_dir/munged.pid" munged >/dev/null && live_pid "$dir/slurmctld.pid" slurmctld >/dev/null &&
    live_pid "$dir/slurmd.pid" slurmd >/dev/null
}

check_can_run() {
  if [[ $(id -u) != 0 ]]; then
    say "needs root (slurmd runs jobs as their user and munged as munge)"
    exit 3
  fi
  local missing=() p
  for p in munged munge unmunge slurmctld slurmd sbatch squeue scancel sinfo; do
    command -v "$p" >/dev/null 2>&1 || [[ -x /usr/sbin/$p ]] || missing+=("$p")
  done
  if ((${#missing[@]})); then
    say "not installed: ${missing[*]} (apt-get install slurm-wlm munge, or scripts/setup.sh)"
    exit 3
  fi
  id munge >/dev/null 2>&1 || { say "no munge user (reinstall the munge package)"; exit 3; }
}

write_conf() {
  local host mem
  host="$(hostname -s)"
  mem="$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)"
  cat >"$conf.tmp" <<EOF
# Written by scripts/slurm_local.sh: one node on 127.0.0.1, state in $dir.
ClusterName=wzlocal
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
# A cancelled task gets SIGTERM, then SIGKILL this many seconds later.
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$conf.tmp" "$conf"
}

start() {
  check_can_run
  if running; then
    say "already running in $dir"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  stop_daemons  # a partial instance (one daemon died) restarts whole
  mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$munge_dir"
  chmod 755 "$dir"
  chown munge:munge "$munge_dir"
  chmod 711 "$munge_dir"  # munged requires the socket's folder to be searchable by all
  if [[ ! -s $munge_dir/munge.key ]]; then
    dd if=/dev/urandom bs=1 count=1024 of="$munge_dir/munge.key" status=none
  fi
  chown munge:munge "$munge_dir/munge.key"
  chmod 400 "$munge_dir/munge.key"
  su -s /bin/sh munge -c "test -w '$munge_dir'" ||
    { say "the munge user cannot reach $munge_dir: make the folders above it searchable (chmod o+x)"; exit 1; }
  su -s /bin/sh munge -c "/usr/sbin/munged --socket='$socket' --key-file='$munge_dir/munge.key' \
    --log-file='$munge_dir/munged.log' --pid-file='$munge_dir/munged.pid' --seed-file='$munge_dir/munged.seed'" ||
    { say "munged did not start (see $munge_dir/munged.log)"; stop_daemons; exit 1; }
  local i
  for ((i = 0; i < 50; i++)); do
    munge -S "$socket" -n 2>/dev/null | unmunge -S "$socket" >/dev/null 2>&1 && break
    sleep 0.1
  done
  ((i < 50)) || { say "munge credentials do not round-trip (see $munge_dir/munged.log)"; stop_daemons; exit 1; }
  write_conf
  export SLURM_CONF="$conf"
  slurmctld -f "$conf" || { say "slurmctld did not start (see $dir/log/slurmctld.log)"; stop_daemons; exit 1; }
  slurmd -f "$conf" || { say "slurmd did not start (see $dir/log/slurmd.log)"; stop_daemons; exit 1; }
  for ((i = 0; i < 300; i++)); do
    if [[ "$(sinfo -h -o %t 2>/dev/null)" =~ ^(idle|mix|alloc) ]]; then
      say "running in $dir (slurmctld :$port, slurmd :$((port + 1)))"
      echo "export SLURM_CONF=$conf"
      return 0
    fi
    sleep 0.1
  done
  say "the node did not come up within 30 s (see $dir/log/)"
  stop_daemons
  exit 1
}

stop_daemons() {
  stop_pids "$dir/slurmd.pid:slurmd" "$dir/slurmctld.pid:slurmctld"
  stop_pids "$munge_dir/munged.pid:munged"  # last: the others talk to it until they exit
}

stop() {
  if [[ -f $conf ]] && live_pid "$dir/slurmctld.pid" slurmctld >/dev/null; then
    export SLURM_CONF="$conf"
    local jobs i
    jobs="$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')"
    if [[ -n ${jobs// /} ]]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for ((i = 0; i < 150; i++)); do
        [[ -z "$(squeue -h -o %A 2>/dev/null)" ]] && break
        sleep 0.1
      done
    fi
  fi
  stop_daemons
  local pid
  for pid in $(instance_steps); do
    say "slurmstepd $pid outlived its slurmd; killing it"
    kill -KILL "$pid" 2>/dev/null || true
  done
  say "stopped ($dir)"
}

status() {
  local name file ok=0 pid
  for name in munged slurmctld slurmd; do
    file="$dir/$name.pid"
    [[ $name == munged ]] && file="$munge_dir/munged.pid"
    if pid="$(live_pid "$file" "$name")"; then echo "$name: running ($pid)"; else echo "$name: stopped"; ok=1; fi
  done
  return $ok
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  env) echo "export SLURM_CONF=$conf" ;;
  *)
    echo "usage: $0 start|stop|status|env   (WORKZONE_SLURM_DIR=$dir, WORKZONE_SLURM_PORT=$port)" >&2
    exit 2
    ;;
esac
