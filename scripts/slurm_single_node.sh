#!/usr/bin/env bash
# A one-node Slurm (Debian's slurm-wlm with munge) on this machine, for trying the job-array
# sweeps of scripts/slurm_bench.sh; not used by CI. Needs root (or sudo).
# Usage: bash scripts/slurm_single_node.sh start|stop|status
set -euo pipefail
sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
conf=/etc/slurm/slurm.conf
start() {
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    $sudo apt-get install -y -q --no-install-recommends slurm-wlm munge
  fi
  [ -s /etc/munge/munge.key ] || $sudo /usr/sbin/mungekey --create --force 2>/dev/null ||
    $sudo dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
  $sudo chown munge:munge /etc/munge/munge.key && $sudo chmod 400 /etc/munge/munge.key
  $sudo mkdir -p /run/munge /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
  $sudo chown munge:munge /run/munge
  $sudo chown slurm:slurm /var/spool/slurmctld /var/log/slurm 2>/dev/null || true
  if ! pgrep -x munged >/dev/null; then
    if [ -z "$sudo" ]; then runuser -u munge -- /usr/sbin/munged; else sudo -u munge /usr/sbin/munged; fi
  fi
  local host cpus mem
  host=$(hostname -s) cpus=$(nproc) mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512))
  $sudo tee "$conf" >/dev/null <<CONF
# Written by pzt's scripts/slurm_single_node.sh: one node, this machine.
ClusterName=pzt-local
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/spool/slurmd
StateSaveLocation=/var/spool/slurmctld
SlurmUser=root
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  pgrep -x slurmctld >/dev/null || $sudo slurmctld
  pgrep -x slurmd >/dev/null || $sudo slurmd
  for _ in $(seq 30); do sinfo -h -o %T 2>/dev/null | grep -qE 'idle|mixed|alloc' && break; sleep 1; done
  sinfo
}
stop() {
  # Only the daemons this script starts, by their pid files.
  for pid in /run/slurmd.pid /run/slurmctld.pid; do
    [ -s "$pid" ] && $sudo kill "$(cat "$pid")" 2>/dev/null || true
  done
  [ -s /run/munge/munged.pid ] && $sudo kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
}
case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) sinfo; squeue ;;
  *) sed -n 2,5p "$0"; exit 2 ;;
esac
