#!/usr/bin/env bash
# one_node_cluster.sh — a real one-node Slurm cluster on this machine, for the submit test:
#   one_node_cluster.sh start DIR   munged (if none runs), then slurmctld and slurmd with a
#                                   slurm.conf generated under DIR; prints the SLURM_CONF to export
#   one_node_cluster.sh stop DIR    stops the daemons it started
# Needs root and Debian's slurm-wlm and munge (scripts/install_deps.sh installs them).
set -euo pipefail
cmd=${1:?start or stop}
dir=${2:?a directory for the cluster}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf=$dir/slurm.conf

running() {  # a live process (a daemon's zombie, left to a PID 1 that never reaps it, is gone)
  local st
  st=$(ps -o stat= -p "$1" 2>/dev/null) || return 1
  [ -n "$st" ] && [ "${st:0:1}" != Z ]
}

stop() {  # each daemon asked to end, then ended (the next start finds the ports free)
  for d in slurmd slurmctld munged; do
    [ -f "$dir/$d.pid" ] || continue
    pid=$(cat "$dir/$d.pid")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do running "$pid" || break; sleep 0.2; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$dir/$d.pid"
  done
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "one_node_cluster.sh: needs root (slurmd runs jobs as their user)" >&2; exit 3; }
for p in munged slurmctld slurmd sbatch sinfo; do
  command -v "$p" >/dev/null || [ -x "/usr/sbin/$p" ] || { echo "one_node_cluster.sh: $p is missing (apt-get install slurm-wlm munge)" >&2; exit 3; }
done
export PATH=$PATH:/usr/sbin

# munge: the key the package made, its socket where Slurm's plugin looks
if ! pgrep -x munged >/dev/null; then
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  [ -s /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; }
  runuser -u munge -- munged --pid-file="$dir/munged.pid.tmp" 2>"$dir/munged.log" || munged --force 2>>"$dir/munged.log"
  for _ in $(seq 50); do [ -S /run/munge/munge.socket.2 ] && break; sleep 0.1; done
  pgrep -x munged > "$dir/munged.pid"
fi

host=$(hostname -s)
cpus=$(( $(nproc) < 4 ? 4 : $(nproc) ))  # a test's tasks of one thread each all run at once
mkdir -p "$dir/state" "$dir/spool" "$dir/log"
cat > "$conf" <<CONF
ClusterName=mflmtest
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
SchedulerType=sched/builtin
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MinJobAge=300
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$conf
if pgrep -r R,S,D -x slurmctld >/dev/null || pgrep -r R,S,D -x slurmd >/dev/null; then
  echo "one_node_cluster.sh: a slurmctld or slurmd already runs here; stop it first" >&2; exit 1
fi
slurmctld -f "$conf"
slurmd -f "$conf"
alive() { [ -f "$dir/$1.pid" ] && running "$(cat "$dir/$1.pid")"; }
for _ in $(seq 150); do
  if alive slurmctld && alive slurmd && sinfo -h -o %T 2>/dev/null | grep -qx idle; then echo "$conf"; exit 0; fi
  sleep 0.2
done
echo "one_node_cluster.sh: the node did not come up; logs in $dir/log" >&2
stop
exit 1
