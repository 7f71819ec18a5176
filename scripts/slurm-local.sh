#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the campaign scenario test and for trying the
# job templates (docs/campaigns.md). Everything lives in one folder: its own slurm.conf, a fresh
# MUNGE key and socket, the daemons' state, spool, logs and PID files. No systemd: the daemons are
# started by hand, as root (Debian's slurmctld, slurmd and munge: install-deps.sh --scenario).
#
#   scripts/slurm-local.sh start DIR   write DIR/slurm.conf, start munged, slurmctld and slurmd,
#                                      wait until the node is idle; prints `export SLURM_CONF=...`
#   scripts/slurm-local.sh stop DIR    stop the daemons this folder started (by their PID files)
#
# Clients (sbatch, squeue, scontrol) find the cluster through SLURM_CONF=DIR/slurm.conf. The ports
# (SLURM_LOCAL_PORT, default 16817, and the next one) keep it apart from a system-wide Slurm.
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
action=$1
dir=$(mkdir -p "$2" && cd "$2" && pwd)
conf=$dir/slurm.conf
port=${SLURM_LOCAL_PORT:-16817}

stop_pid() {  # stop the process whose PID file is $1, if it is still running
  local f=$1 pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

case "$action" in
  start)
    [ "$(id -u)" -eq 0 ] || { echo "slurm-local: the daemons are started as root" >&2; exit 2; }
    for p in munged mungekey slurmctld slurmd sbatch; do
      command -v "$p" >/dev/null || { echo "slurm-local: $p missing (scripts/install-deps.sh --scenario)" >&2; exit 2; }
    done
    host=$(hostname -s)
    mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
    chmod 700 "$dir/munge"
    # MUNGE: a key of this cluster only, its own socket.
    [ -f "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key" --force
    chmod 600 "$dir/munge/munge.key"
    munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
      --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed"
    # The node as slurmd detects it (CPUs, memory), so it is not drained for a mismatch.
    node=$(slurmd -C | head -n 1)
    cat > "$conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster in $dir
ClusterName=bruce-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
MaxArraySize=10001
SchedulerParameters=defer_batch
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
    export SLURM_CONF=$conf
    slurmctld -f "$conf" -i
    slurmd -f "$conf"
    for _ in $(seq 100); do
      state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
      case "$state" in idle*|mixed*|allocated*) echo "export SLURM_CONF=$conf"; exit 0 ;; esac
      sleep 0.2
    done
    echo "slurm-local: the node did not come up (state '${state:-none}'; logs in $dir/log)" >&2
    exit 1
    ;;
  stop)
    if [ -f "$conf" ] && [ -f "$dir/slurmctld.pid" ]; then
      SLURM_CONF=$conf scontrol shutdown >/dev/null 2>&1 || true
    fi
    stop_pid "$dir/slurmd.pid"
    stop_pid "$dir/slurmctld.pid"
    stop_pid "$dir/munge/munged.pid"
    ;;
  *) usage ;;
esac
