#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the tests and for trying `--executor slurm`.
#
#   scripts/slurm-local.sh start [DIR]   install what is missing (scripts/setup.sh), start munged,
#                                        slurmctld and slurmd as root with their config, state,
#                                        logs, sockets and PID files in DIR, wait until the node is idle
#   scripts/slurm-local.sh stop [DIR]    stop exactly the processes that `start` started (PID files)
#   scripts/slurm-local.sh env [DIR]     print the line that points Slurm's commands at DIR
#
# DIR defaults to $VANTAGE_SLURM_DIR, else /tmp/vantage-slurm. The cluster listens on 127.0.0.1
# only, on two free ports chosen at start; nothing goes to systemd or /etc: the config is
# proctrack/linuxproc, task/none, no accounting, munge with its own key and socket in DIR. Slurm's
# commands find it through SLURM_CONF=DIR/slurm.conf (`eval "$(scripts/slurm-local.sh env DIR)"`).
# Exit codes: 0 done, 1 failure (the logs' tails are printed), 77 Slurm or munge cannot be
# installed on this machine.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cmd="${1:-}"
dir="${2:-${VANTAGE_SLURM_DIR:-/tmp/vantage-slurm}}"
DAEMONS=(slurmd slurmctld munged)  # stop order
# A Unix socket path has at most 107 bytes: a deep DIR keeps munge's socket in a short folder.
sock_dir="$dir/munge"
[ ${#sock_dir} -le 80 ] || sock_dir="/tmp/vantage-munge-$(printf %s "$dir" | md5sum | cut -c1-12)"

die() { echo "slurm-local: $*" >&2; exit 1; }
usage() { echo "usage: $0 start|stop|env [DIR]" >&2; exit 2; }

pid_alive() {  # pid_alive PIDFILE NAME: the PID in the file is running NAME
  local pid
  [ -s "$1" ] || return 1
  pid="$(cat "$1")"
  [[ "$pid" =~ ^[0-9]+$ ]] || return 1
  [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ]
}

stop_cluster() {
  local d pidfile pid i jobs
  # Jobs first, so that none of their processes outlives the cluster.
  if pid_alive "$dir/run/slurmctld.pid" slurmctld && [ -f "$dir/slurm.conf" ]; then
    jobs="$(SLURM_CONF="$dir/slurm.conf" squeue -h -o %A 2>/dev/null || true)"
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      SLURM_CONF="$dir/slurm.conf" scancel $jobs 2>/dev/null || true
      for i in $(seq 1 100); do
        [ -z "$(SLURM_CONF="$dir/slurm.conf" squeue -h -t R,CG -o %A 2>/dev/null || true)" ] && break
        sleep 0.1
      done
    fi
  fi
  for d in "${DAEMONS[@]}"; do
    pidfile="$dir/run/$d.pid"
    if pid_alive "$pidfile" "$d"; then
      pid="$(cat "$pidfile")"
      kill "$pid" 2>/dev/null || true
      for i in $(seq 1 100); do
        [ -d "/proc/$pid" ] || break
        sleep 0.1
      done
      if [ -d "/proc/$pid" ]; then
        echo "slurm-local: $d ($pid) did not stop in 10 s; killing it" >&2
        kill -9 "$pid" 2>/dev/null || true
      fi
    fi
    rm -f "$pidfile"
  done
  # Job steps outlive slurmd only when their own processes hang on: those are ours too (they
  # run with this cluster's SLURM_CONF in their environment).
  for pid in $(pgrep -x slurmstepd 2>/dev/null || true); do
    if tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx "SLURM_CONF=$dir/slurm.conf"; then
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
}

free_port() {  # a TCP port in 20000-39999 that nothing listens on (and that is not $1)
  local p i
  for i in $(seq 1 200); do
    p=$((20000 + RANDOM % 20000))
    [ "$p" = "${1:-}" ] && continue
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then echo "$p"; return 0; fi
  done
  die "no free port found"
}

logs_tail() {
  local f
  for f in "$dir"/log/*.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }
  done >&2
}

start_cluster() {
  [ "$(id -u)" -eq 0 ] || die "start needs root (slurmd runs jobs as their users); run it with sudo"
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null \
      || ! command -v sbatch >/dev/null; then
    echo "slurm-local: installing slurm-wlm and munge (scripts/setup.sh)" >&2
    if ! bash "$here/setup.sh" >&2; then
      command -v slurmctld >/dev/null && command -v munged >/dev/null || {
        echo "slurm-local: slurm-wlm and munge cannot be installed here" >&2; exit 77; }
    fi
    command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null \
      || { echo "slurm-local: slurm-wlm and munge cannot be installed here" >&2; exit 77; }
  fi
  if pid_alive "$dir/run/slurmctld.pid" slurmctld; then
    echo "slurm-local: a cluster already runs in $dir (stop it first)" >&2
    exit 1
  fi
  stop_cluster  # leftovers of an earlier start that did not finish
  rm -rf "$dir/state" "$dir/spool" "$dir/log" "$dir/run" "$dir/munge" "$sock_dir"
  mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/run" "$dir/munge" "$sock_dir"
  chmod 0700 "$dir/munge" "$dir/run" "$sock_dir"
  # munged refuses keys, sockets and logs that others can write.
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 0400 "$dir/munge/munge.key"

  local cpus ctld_port slurmd_port
  cpus="$(nproc)"
  ctld_port="$(free_port)"
  slurmd_port="$(free_port "$ctld_port")"
  cat > "$dir/slurm.conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster on 127.0.0.1.
ClusterName=vantage-local
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock_dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=300
MaxArraySize=10001
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"

  munged --force --socket="$sock_dir/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" \
    || { logs_tail; stop_cluster; die "munged did not start"; }
  slurmctld -f "$SLURM_CONF" || { logs_tail; stop_cluster; die "slurmctld did not start"; }
  slurmd -f "$SLURM_CONF" -N localhost || { logs_tail; stop_cluster; die "slurmd did not start"; }

  local i state=""
  for i in $(seq 1 300); do
    state="$(sinfo -h -N -o %T 2>/dev/null | head -1 || true)"
    [ "$state" = "idle" ] && break
    sleep 0.1
  done
  if [ "$state" != "idle" ]; then
    logs_tail
    stop_cluster
    die "the node is not idle after 30 s (sinfo says '${state:-nothing}')"
  fi
  for d in munged slurmctld slurmd; do
    pid_alive "$dir/run/$d.pid" "$d" || { logs_tail; stop_cluster; die "$d has no PID file or is not running"; }
  done
  echo "slurm-local: cluster up in $dir (slurmctld on 127.0.0.1:$ctld_port); export SLURM_CONF=$SLURM_CONF" >&2
}

case "$cmd" in
  start) start_cluster ;;
  stop)
    stop_cluster
    [ "$sock_dir" = "$dir/munge" ] || rm -rf "$sock_dir"
    echo "slurm-local: stopped the cluster in $dir" >&2 ;;
  env) echo "export SLURM_CONF=$dir/slurm.conf" ;;
  *) usage ;;
esac
