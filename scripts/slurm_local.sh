#!/usr/bin/env bash
# A one-machine Slurm cluster (munged + slurmctld + slurmd) for trying and testing `filmcomp farm`.
#   scripts/slurm_local.sh start    starts it (or finds it running); the last line printed is
#                                   `export SLURM_CONF=...`, so `eval "$(scripts/slurm_local.sh start)"`
#                                   points Slurm's commands at it; the same line is in $DIR/env
#   scripts/slurm_local.sh stop     cancels its jobs, stops its daemons by their PIDs
#   scripts/slurm_local.sh status   what runs; exit 0 only when all three daemons do
# Everything (config, munge key and socket, state, spool, logs, pid files) lives under
# DIR=${FILMCOMP_SLURM_DIR:-/tmp/filmcomp-slurm}, so clusters in different folders coexist (each
# takes its own free ports). Needs root (slurmd runs jobs as their users) and Debian's slurmctld,
# slurmd, slurm-client and munge packages (scripts/install_deps.sh). No systemd is used.
set -euo pipefail

dir="${FILMCOMP_SLURM_DIR:-/tmp/filmcomp-slurm}"
conf="$dir/slurm.conf"
host="$(hostname -s)"
daemons=(munged slurmctld slurmd)

say() { echo "slurm_local: $*" >&2; }
die() { say "error: $*"; exit 1; }

pid_file() {
  case "$1" in
    munged) echo "$dir/munge/munged.pid" ;;
    *) echo "$dir/run/$1.pid" ;;
  esac
}

# The PID of a daemon of this cluster, or nothing. A stopped daemon can stay a zombie for a while
# (this machine's PID 1 reaps orphans late), so kill -0 is not enough: /proc/PID/stat's state must
# not be Z, and the process must still be that daemon (PIDs are reused).
live_pid() {
  local file pid stat
  file="$(pid_file "$1")"
  # The daemon removes its pid file as it ends, maybe between a test and a read: read only once.
  pid="$({ tr -dc 0-9 <"$file"; } 2>/dev/null)" || return 0
  [[ -n "$pid" ]] || return 0
  stat="$(cat "/proc/$pid/stat" 2>/dev/null)" || return 0
  [[ "$stat" == "$pid ($1) "* ]] || return 0
  [[ "${stat#*) }" == Z* ]] && return 0
  echo "$pid"
}

all_running() {
  local d
  for d in "${daemons[@]}"; do [[ -n "$(live_pid "$d")" ]] || return 1; done
}

# A dead slurmctld makes each client command hang about 10 s, hence timeout on every call.
node_state() { SLURM_CONF="$conf" timeout 5 sinfo -h -N -o %T 2>/dev/null | head -n 1; }

wait_for_idle_node() {
  local deadline=$((SECONDS + 60)) state=""
  while ((SECONDS < deadline)); do
    state="$(node_state)" || true
    [[ "$state" == idle ]] && return 0
    all_running || break
    sleep 0.2
  done
  die "the node never became idle (state '${state:-unknown}'); logs in $dir/log"
}

# Two consecutive free TCP ports (slurmctld's and slurmd's), so a second cluster (another
# FILMCOMP_SLURM_DIR, e.g. a test's) does not collide with a running one.
free_port_pair() {
  local p
  for ((p = 6817; p < 6999; p += 2)); do
    if [[ -z "$(ss -Htln "( sport = :$p or sport = :$((p + 1)) )")" ]]; then
      echo "$p"
      return 0
    fi
  done
  die "no free port pair between 6817 and 6999"
}

write_config() {
  local port cpus
  port="$(free_port_pair)"
  cpus="$(nproc)"
  cat >"$conf" <<EOF
# Written by scripts/slurm_local.sh: a one-node cluster under $dir.
ClusterName=filmcomp
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$(pid_file slurmctld)
SlurmdPidFile=$(pid_file slurmd)
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups and no systemd here.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
# No accounting database, so sacct is useless: finished jobs stay in squeue/scontrol for 5 min.
MinJobAge=300
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.log
# Else an afterok job whose dependency was cancelled waits forever.
DependencyParameters=kill_invalid_depend
MailProg=/bin/true
NodeName=$host CPUs=$cpus RealMemory=1024 State=UNKNOWN
PartitionName=farm Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  echo "export SLURM_CONF=$conf" >"$dir/env"
}

start() {
  if all_running && [[ -n "$(node_state)" ]]; then
    say "already running in $dir"
    cat "$dir/env"
    return 0
  fi
  # Half a cluster (a daemon died, a crash left pid files): stop what is left, start again. The
  # state folder is kept, so job ids go on from the last one and task logs named by job id are
  # never overwritten by a later cluster's.
  cancel_jobs
  stop_daemons
  local program
  for program in slurmctld slurmd munged mungekey sbatch; do
    command -v "$program" >/dev/null || die "Slurm is not installed (no $program): apt-get install slurmctld slurmd slurm-client munge"
  done
  [[ $(id -u) -eq 0 ]] || die "must run as root (slurmd starts jobs as their users)"
  # A start that fails half way leaves no daemon behind.
  trap stop_daemons EXIT
  rm -rf "$dir/run" "$dir/munge"
  mkdir -p "$dir/state" "$dir/spool" "$dir/run" "$dir/log" "$dir/munge"
  # munged refuses a socket folder others cannot enter, and a key others can read.
  chmod 0755 "$dir" "$dir/munge"
  chown munge:munge "$dir/munge"
  runuser -u munge -- test -w "$dir/munge" ||
    die "the munge user cannot reach $dir/munge: the folders above it must be searchable by others (chmod o+x)"
  runuser -u munge -- mungekey --create --keyfile="$dir/munge/munge.key"
  chmod 0400 "$dir/munge/munge.key"
  write_config
  export SLURM_CONF="$conf"
  runuser -u munge -- munged --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$(pid_file munged)" --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" ||
    die "munged did not start: $(tail -n 1 "$dir/munge/munged.log" 2>/dev/null)"
  slurmctld -f "$conf" || die "slurmctld did not start; see $dir/log/slurmctld.log"
  slurmd -f "$conf" -N "$host" || die "slurmd did not start; see $dir/log/slurmd.log"
  wait_for_idle_node
  trap - EXIT
  say "running in $dir (node $host, $(nproc) CPUs, partition farm)"
  cat "$dir/env"
}

# SIGTERM each daemon, then SIGKILL what is left after a few seconds.
stop_daemons() {
  local d pid deadline
  for d in slurmd slurmctld munged; do
    pid="$(live_pid "$d")"
    [[ -n "$pid" ]] || continue
    kill -TERM "$pid" 2>/dev/null || true
    deadline=$((SECONDS + 10))
    while [[ -n "$(live_pid "$d")" ]] && ((SECONDS < deadline)); do sleep 0.1; done
    if [[ -n "$(live_pid "$d")" ]]; then
      say "$d ($pid) ignored SIGTERM; killing it"
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
  rm -f "$dir"/run/*.pid "$(pid_file munged)"
}

# Jobs first: stopping slurmd alone leaves slurmstepd and the job's processes running.
cancel_jobs() {
  [[ -n "$(live_pid slurmctld)" ]] || return 0
  local deadline=$((SECONDS + 15)) jobs
  SLURM_CONF="$conf" timeout 5 scancel --full --quiet --partition=farm 2>/dev/null || true
  while ((SECONDS < deadline)); do
    jobs="$(SLURM_CONF="$conf" timeout 5 squeue -h -t running,completing,configuring -o %i 2>/dev/null)" || break
    [[ -z "$jobs" ]] && return 0
    sleep 0.2
  done
  say "jobs still running at stop: ${jobs//$'\n'/ }"
}

stop() {
  [[ -d "$dir" ]] || { say "nothing to stop in $dir"; return 0; }
  cancel_jobs
  stop_daemons
  say "stopped (logs kept in $dir/log)"
}

status() {
  local d pid ok=0
  for d in "${daemons[@]}"; do
    pid="$(live_pid "$d")"
    if [[ -n "$pid" ]]; then echo "$d: running (pid $pid)"; else echo "$d: stopped"; ok=1; fi
  done
  if ((ok == 0)); then
    echo "node $host: $(node_state)"
    echo "export SLURM_CONF=$conf"
  fi
  return "$ok"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: scripts/slurm_local.sh start|stop|status  (state in \$FILMCOMP_SLURM_DIR, default /tmp/filmcomp-slurm)" >&2
     exit 2 ;;
esac
