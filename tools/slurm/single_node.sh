#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on 127.0.0.1 for CI and local tests: munged, slurmctld and
# slurmd started as plain background processes (root, no systemd, no cgroups), everything under
# one folder, stopped by the PIDs this script recorded.
#
#   tools/slurm/single_node.sh start   bring the cluster up; prints `export SLURM_CONF=...`
#   tools/slurm/single_node.sh stop    cancel jobs, stop the daemons started by `start`
#   tools/slurm/single_node.sh env     print the `export SLURM_CONF=...` line
#
# Settings (environment): HEVSIM_SLURM_DIR (default /tmp/hevsim-slurm), HEVSIM_SLURM_PORT (first
# port tried for slurmctld, default 16817; slurmd gets the next one; busy ports are skipped).
# Needs: apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge
#
# What this works around (Debian 12, Slurm 22.05, munge 0.5.15, no systemd as PID 1):
#  - installing the packages starts no daemon and leaves no /run/munge: we run our own munged
#    with its own key and socket, and tell Slurm where it is (AuthInfo=socket=...).
#  - munged refuses to run as root with a key owned by munge: it runs as the munge user (setpriv,
#    which execs, so the recorded PID is munged's); its folder must be world-searchable.
#  - proctrack/cgroup fails every job step without a cgroup freezer: proctrack/linuxproc and
#    task/none instead.
#  - Slurm clients need SLURM_CONF (otherwise they look for DNS SRV records).
#  - slurmd must be told its node name (-N) when it is not `hostname -s`.
#  - batch_sched_delay defaults to 3 s per scheduling pass: set to 0.
#  - the node line comes from `slurmd -C` so the node is not drained for a topology mismatch, and
#    RealMemory stays below what is free.
#  - a zombie answers `kill -0`: a process counts as running only if /proc says it is not a zombie.
set -euo pipefail

dir=${HEVSIM_SLURM_DIR:-/tmp/hevsim-slurm}
conf=$dir/etc/slurm.conf
sock=$dir/munge/socket
node=$(hostname -s)
export SLURM_CONF=$conf

say() { echo "single_node: $*" >&2; }
die() { say "error: $*"; exit 1; }

alive() {  # pidfile exe-name: true if the recorded process runs that executable and is no zombie
  [ -s "$1" ] || return 1
  local p; p=$(cat "$1")
  case $p in '' | *[!0-9]*) return 1 ;; esac
  local exe; exe=$(readlink "/proc/$p/exe" 2>/dev/null) || return 1
  case $(basename "$exe") in "$2"*) ;; *) return 1 ;; esac
  [ "$(awk '{print $3}' "/proc/$p/stat" 2>/dev/null)" != Z ]
}

stop_one() {  # pidfile exe-name
  if alive "$1" "$2"; then
    local p; p=$(cat "$1")
    kill -TERM "$p" 2>/dev/null || true
    for _ in $(seq 50); do alive "$1" "$2" || break; sleep 0.1; done
    alive "$1" "$2" && kill -KILL "$p" 2>/dev/null || true
    say "stopped $2 (pid $p)"
  fi
  rm -f "$1"
}

port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

retry() {  # seconds command...
  local end=$(($(date +%s) + $1)); shift
  until "$@" >/dev/null 2>&1; do
    [ "$(date +%s)" -lt "$end" ] || return 1
    sleep 0.2
  done
}

do_stop() {
  if alive "$dir/run/slurmctld.pid" slurmctld; then
    scancel --quiet --full "--user=$(id -un)" 2>/dev/null || true
    retry 10 bash -c '[ -z "$(squeue -h 2>/dev/null)" ]' || true
  fi
  stop_one "$dir/run/slurmd.pid" slurmd
  stop_one "$dir/run/slurmctld.pid" slurmctld
  stop_one "$dir/run/munged.pid" munged
}

do_start() {
  [ "$(id -u)" -eq 0 ] || die "must run as root (slurmd runs jobs as their users)"
  local b
  for b in munged munge unmunge slurmctld slurmd sbatch scontrol sinfo setpriv; do
    command -v "$b" >/dev/null || die "$b not found (apt-get install slurmctld slurmd slurm-client munge)"
  done
  id munge >/dev/null 2>&1 || die "no munge user (is the munge package installed?)"
  do_stop
  rm -rf "$dir/etc" "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"
  mkdir -p "$dir/run" "$dir/etc" "$dir/state" "$dir/spool" "$dir/log"
  chmod 755 "$dir" "$dir/run" "$dir/etc" "$dir/log"
  chmod 700 "$dir/state" "$dir/spool"

  # munge: own key, socket and daemon, as the munge user.
  install -d -o munge -g munge -m 0755 "$dir/munge"
  dd if=/dev/urandom of="$dir/munge/key" bs=1024 count=1 status=none
  chown munge:munge "$dir/munge/key"
  chmod 600 "$dir/munge/key"
  setpriv --reuid=munge --regid=munge --init-groups \
    "$(command -v munged)" --foreground --socket="$sock" --key-file="$dir/munge/key" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/seed" \
    >"$dir/log/munged.out" 2>&1 </dev/null &
  echo $! >"$dir/run/munged.pid"
  retry 10 bash -c "munge -S '$sock' -n | unmunge -S '$sock'" || { cat "$dir/log/munged.out" >&2; die "munged did not start"; }

  # Two free ports.
  local p=${HEVSIM_SLURM_PORT:-16817}
  while port_busy "$p" || port_busy $((p + 1)); do
    p=$((p + 2))
    [ "$p" -lt $((${HEVSIM_SLURM_PORT:-16817} + 100)) ] || die "no two free ports near ${HEVSIM_SLURM_PORT:-16817}"
  done
  local hw mem
  hw=$(slurmd -C 2>/dev/null | head -1 | sed -E 's/^NodeName=[^ ]+ //; s/ RealMemory=[0-9]+//; s/ UpTime=.*//')
  [ -n "$hw" ] || hw="CPUs=$(nproc)"
  mem=$(awk '/MemAvailable/ {printf "%d", $2 / 1024 * 0.8}' /proc/meminfo)
  cat >"$conf" <<EOF
# Written by tools/slurm/single_node.sh: one node on loopback, for tests.
ClusterName=hevsimci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$p
SlurmdPort=$((p + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.own.pid
SlurmdPidFile=$dir/run/slurmd.own.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node $hw RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  chmod 644 "$conf"

  slurmctld -D -f "$conf" >"$dir/log/slurmctld.out" 2>&1 </dev/null &
  echo $! >"$dir/run/slurmctld.pid"
  retry 20 scontrol ping || { tail -20 "$dir/log/slurmctld.out" >&2; die "slurmctld does not answer"; }
  slurmd -D -f "$conf" -N "$node" >"$dir/log/slurmd.out" 2>&1 </dev/null &
  echo $! >"$dir/run/slurmd.pid"
  retry 30 bash -c "sinfo -h -n '$node' -o %T | grep -q '^idle'" ||
    { tail -20 "$dir/log/slurmd.out" >&2; die "node $node did not become idle"; }
  say "up: node $node, slurmctld port $p, SLURM_CONF=$conf"
  echo "export SLURM_CONF=$conf"
}

case ${1:-} in
  start) do_start ;;
  stop) do_stop ;;
  env) echo "export SLURM_CONF=$conf" ;;
  *) echo "usage: $0 start|stop|env" >&2; exit 2 ;;
esac
