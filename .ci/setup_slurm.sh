#!/usr/bin/env bash
# Bring up a single-node SLURM cluster on localhost for tests/test_slurm.py (idempotent).
#
# Installs Debian's slurm-wlm and munge, writes /etc/slurm/slurm.conf for this machine's real CPUs
# and memory (from `slurmd -C`), starts munged, slurmctld and slurmd, and waits until the node
# accepts jobs. Prints what failed and exits non-zero if SLURM cannot be started; the test then
# skips with that reason. Needs root (apt-get, daemons). Safe to run again: running daemons are
# kept, the config is rewritten only when it changed (then the daemons are restarted).
#
# Choices for a throw-away CI cluster, not for production:
# - no accounting (no slurmdbd): sacct/sacctmgr do not work. profiles/slurm therefore uses squeue
#   for job status and MinJobAge below keeps finished jobs visible to squeue long enough.
# - proctrack/linuxproc and task/none, no cgroup.conf: cgroups are often unavailable or read-only
#   in containers (slurmd then only loads the cgroup/v1 plugin, unused).
# - SlurmUser=root: the daemons run as root, jobs run as the submitting user.
set -u

log() { echo "setup_slurm: $*"; }
fail() { echo "setup_slurm: ERROR: $*" >&2; exit 1; }

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then exec sudo -n bash "$0" "$@"; fi
  fail "must run as root or with password-less sudo (installs packages and starts daemons)"
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  log "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null 2>&1 || log "apt-get update failed (trying install anyway)"
  apt-get install -y -qq slurm-wlm munge >/tmp/setup_slurm_apt.log 2>&1 \
    || fail "apt-get install slurm-wlm munge failed, see /tmp/setup_slurm_apt.log"
fi

# --- munge: authentication between the SLURM daemons and clients -------------------------------
if [ ! -s /etc/munge/munge.key ]; then
  log "creating /etc/munge/munge.key"
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=128 status=none
fi
install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge /etc/munge
install -d -o munge -g munge -m 0755 /run/munge
chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  log "starting munged"
  runuser -u munge -- /usr/sbin/munged --force || fail "munged did not start (see /var/log/munge/munged.log)"
  for _ in $(seq 1 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
  munge -n | unmunge >/dev/null 2>&1 || fail "munge does not authenticate (munge -n | unmunge)"
fi

# --- slurm.conf for one node: this host, its real CPUs and memory --------------------------------
HOST=$(hostname -s)
NODE_LINE=$(slurmd -C 2>/dev/null | head -1) || true
case "$NODE_LINE" in NodeName=*) ;; *) fail "slurmd -C did not report the node's hardware";; esac
NODE_HW=${NODE_LINE#NodeName=* }          # "CPUs=2 Boards=1 ... RealMemory=24105"
install -d -m 0755 /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/slurm
NEW_CONF=$(cat <<CONF
# Written by .ci/setup_slurm.sh: single-node test cluster on localhost, no accounting.
ClusterName=flockpipe-ci
SlurmctldHost=${HOST}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurm/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
SchedulerType=sched/backfill
# Finished jobs stay in slurmctld (and so in squeue --states=all) for 10 minutes: without
# accounting this is the only place the Snakemake plugin can read a job's final state from.
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MpiDefault=none
MailProg=/bin/true
NodeName=${HOST} NodeAddr=127.0.0.1 ${NODE_HW} State=UNKNOWN
PartitionName=debug Nodes=${HOST} Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
)
RESTART=0
if [ ! -f /etc/slurm/slurm.conf ] || [ "$(cat /etc/slurm/slurm.conf)" != "$NEW_CONF" ]; then
  log "writing /etc/slurm/slurm.conf (node ${HOST}: ${NODE_HW})"
  printf '%s\n' "$NEW_CONF" > /etc/slurm/slurm.conf
  RESTART=1
fi

stop_daemon() {  # stop one daemon by its pid file, never by name
  local pidfile=$1
  if [ -f "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null; then
    kill "$(cat "$pidfile")"; sleep 1
  fi
}
alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

if [ "$RESTART" -eq 1 ]; then
  stop_daemon /run/slurm/slurmd.pid
  stop_daemon /run/slurm/slurmctld.pid
fi
if ! alive /run/slurm/slurmctld.pid; then
  log "starting slurmctld"
  /usr/sbin/slurmctld -c || fail "slurmctld did not start (see /var/log/slurm/slurmctld.log)"
fi
if ! alive /run/slurm/slurmd.pid; then
  log "starting slurmd"
  /usr/sbin/slurmd || fail "slurmd did not start (see /var/log/slurm/slurmd.log)"
fi

# --- wait until the node is idle and a job actually runs -------------------------------------------
for _ in $(seq 1 30); do
  STATE=$(sinfo -h -n "$HOST" -o %T 2>/dev/null | head -1)
  case "$STATE" in idle|mixed|allocated) break;; esac
  sleep 1
done
case "${STATE:-}" in
  idle|mixed|allocated) ;;
  *) scontrol update nodename="$HOST" state=resume >/dev/null 2>&1; sleep 2
     STATE=$(sinfo -h -n "$HOST" -o %T 2>/dev/null | head -1)
     case "$STATE" in idle|mixed|allocated) ;; *)
       tail -5 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2
       fail "node $HOST is '${STATE:-unknown}', not idle";; esac;;
esac
OUT=$(timeout 60 srun -N1 -n1 -t 1 hostname 2>&1) || fail "test job did not run: $OUT"
log "SLURM is up: node $HOST ($NODE_HW), partition debug, test job ran on $OUT"
