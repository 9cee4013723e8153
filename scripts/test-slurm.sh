#!/usr/bin/env bash
# A real Slurm run of a sweep and of a comparison: installs Debian's slurm-wlm and munge if they
# are missing, starts a one-node cluster on this machine (its own munged, slurmctld and slurmd, a
# generated slurm.conf), submits the batch scripts `aiauv sweep slurm` and `aiauv compare slurm`
# write, waits for each job array and its dependent merge, and compares the merged tables with
# unsharded runs of the same study and comparison. The daemons are stopped by their PIDs on every exit. It fails, never skips,
# if anything of this cannot be done.
#
# What it does to the machine (run it as root, on a machine or container you may change):
#   - installs the apt packages slurm-wlm and munge when they are missing (they stay);
#   - creates /etc/munge/munge.key when the machine has none (it stays; an existing key is used
#     as it is), and runs its own munged on a socket in a temporary directory;
#   - runs slurmctld and slurmd on TCP ports 6817 and 6818 (it stops first if either is taken);
#   - everything else (configuration, state, spool, logs) lives in a temporary directory that is
#     removed on exit, with the daemons.
#
# Usage: scripts/test-slurm.sh [path/to/aiauv]   (default: target/debug/aiauv, built if missing)
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/python-env.sh
started=$(date +%s)
echo "test-slurm: installs slurm-wlm and munge if missing, creates /etc/munge/munge.key if missing, binds ports 6817 and 6818 while it runs"
for port in 6817 6818; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    echo "test-slurm: port $port is taken (a Slurm already running here?); stop it or run this test elsewhere" >&2
    exit 1
  fi
done
BIN=${1:-target/debug/aiauv}
if [ ! -x "$BIN" ]; then
  cargo build -q -p aiauv-cli --profile test
fi
BIN=$(realpath "$BIN")

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 || {
    apt-get update -q >/dev/null
    apt-get install -y -q slurm-wlm munge >/dev/null
  }
fi

WORK=$(mktemp -d /tmp/aiauv-slurm-XXXXXX)
chmod 755 "$WORK"
PIDFILES=("$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid")
cleanup() {
  local rc=$?
  for f in "${PIDFILES[@]}"; do
    if [ -s "$f" ]; then
      pid=$(cat "$f")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
  if [ "$rc" -ne 0 ]; then
    echo "test-slurm: FAILED (exit $rc); logs:" >&2
    tail -n 30 "$WORK"/log/*.log "$WORK"/cluster/slurm/*.out 2>/dev/null >&2 || true
  fi
  rm -rf "$WORK"
  exit "$rc"
}
trap cleanup EXIT

# munge on its own socket, so that a munged already running on the machine is left alone.
mkdir -p "$WORK/munge" "$WORK/state" "$WORK/spool" "$WORK/log"
chown munge:munge "$WORK/munge"
chmod 755 "$WORK/munge"
if [ ! -s /etc/munge/munge.key ]; then
  mungekey --create --keyfile /etc/munge/munge.key
  chown munge:munge /etc/munge/munge.key
  chmod 400 /etc/munge/munge.key
fi
runuser -u munge -- /usr/sbin/munged --socket="$WORK/munge/munge.socket" \
  --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" \
  --seed-file="$WORK/munge/munged.seed"

HOST=$(hostname -s)
NODE=$(slurmd -C | head -n 1)
cat > "$WORK/slurm.conf" <<CONF
ClusterName=aiauvtest
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$WORK/munge/munge.socket
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MinJobAge=600
$NODE State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$WORK/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || { echo "test-slurm: the node did not come up (state: ${state:-none})" >&2; exit 1; }

# A small study: case 2 for 2 s, 12 runs over four distributions (a grid of two values).
cat > "$WORK/study.toml" <<'STUDY'
name = "slurm-test"
base = "paper-case2"
samples = 6
seed = 17
[set]
"simulation.t_end" = 2.0
"simulation.rtol" = 1e-7
"simulation.atol" = 1e-7
[[param]]
path = "plant.inertia_estimate"
uniform = [0.3, 1.7]
[[param]]
path = "plant.drag_estimate"
normal = { mean = 0.5, std = 0.2, low = 0.2, high = 1.0 }
[[param]]
path = "barriers.link_shape"
choice = ["sphere", "capsule"]
[[param]]
path = "weights.beta_c"
grid = [0.01, 0.03]
STUDY

# Submits batch script $1 (a job array of $2 tasks that submits its merge), waits until the
# queue is empty, and checks that $3 jobs in all (the earlier arrays' included) completed.
submit_and_wait() {
  local job deadline
  grep -q "^#SBATCH --array=0-$(( $2 - 1 ))\$" "$1"
  job=$(sbatch --parsable "$1")
  echo "test-slurm: submitted job array ${job%%;*} ($2 shards, merge after them)"
  # Task 0 submits the merge before it runs its shard, so the queue is empty only once the
  # array and the merge are both done.
  deadline=$(( $(date +%s) + 600 ))
  until [ -z "$(squeue -h -o %i)" ]; do
    [ "$(date +%s)" -lt "$deadline" ] || { echo "test-slurm: timed out" >&2; squeue >&2; exit 1; }
    sleep 0.5
  done
  states=$(scontrol show job | grep -o 'JobState=[A-Z_]*' | sort | uniq -c)
  echo "test-slurm: job states: $(echo $states)"
  [ "$(scontrol show job | grep -c 'JobState=COMPLETED')" -eq "$3" ] || { echo "test-slurm: not every job completed" >&2; exit 1; }
}

# The merged runs.csv in $2 equals the unsharded one in $1 in every column but the wall time
# ($3 runs), and the files named after them are byte-identical.
same_as_unsharded() {
  "$PY" - "$@" <<'PY'
import csv, sys
a, b, runs, files = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
def rows(d):
    with open(f"{d}/runs.csv", newline="") as f:
        r = list(csv.reader(f))
    wall = r[0].index("wall_time_s")
    return [row[:wall] + row[wall + 1:] for row in r]
ra, rb = rows(a), rows(b)
assert len(ra) == runs + 1, f"{len(ra) - 1} runs, expected {runs}"
assert ra == rb, f"the merge in {b} differs from the unsharded run"
for name in files:
    assert open(f"{a}/{name}", "rb").read() == open(f"{b}/{name}", "rb").read(), f"{name} differs"
print(f"test-slurm: merged = unsharded ({len(ra) - 1} runs, {len(ra[0])} columns, {len(files)} files compared)")
PY
}

"$BIN" sweep "$WORK/study.toml" --out "$WORK/single" >/dev/null
"$BIN" sweep slurm "$WORK/study.toml" --shards 3 --out "$WORK/cluster" >/dev/null
# Three array tasks and the merge.
submit_and_wait "$WORK/cluster/sweep.sbatch" 3 4
for i in 0 1 2; do [ -s "$WORK/cluster/shard-$i-of-3.parquet" ]; done
# The aggregate and the figures are byte-identical too.
same_as_unsharded "$WORK/single" "$WORK/cluster" 12 \
  aggregate.json aggregate.md figures/settle-time.png figures/min-clearance.png

# A comparison as a job array: 3 shards of 6 scenes and two methods, merged by the dependent
# job; the figure is byte-identical too.
CMP=(--scenes 6 --seed 11 --methods baseline,robust-thrusters)
"$BIN" compare "${CMP[@]}" --out "$WORK/cmp-single" -q >/dev/null
"$BIN" compare slurm "${CMP[@]}" --shards 3 --out "$WORK/cmp-cluster" >/dev/null
# Its four jobs beside the sweep's four.
submit_and_wait "$WORK/cmp-cluster/compare.sbatch" 3 8
for i in 0 1 2; do [ -s "$WORK/cmp-cluster/shard-$i-of-3.csv" ]; done
same_as_unsharded "$WORK/cmp-single" "$WORK/cmp-cluster" 12 clearances.png
echo "test-slurm: passed in $(( $(date +%s) - started )) s"
