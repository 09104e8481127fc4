#!/usr/bin/env bash
# A one-node Slurm cluster on localhost, without systemd, to try `vbi sweep
# --slurm` on a laptop or in CI: starts munged (as user munge), slurmctld and
# `slurmd -N localhost` with a config written to a temporary directory, runs a
# shipped sweep as a 4-task job array plus the merge job (`vbi sweep --slurm
# … --submit`), waits for the merge, checks the merged table equals a local
# `--jobs 2` table row for row and bit for bit (every column but the wall
# time), and stops the daemons by the PIDs it started.
#
# Installs nothing: it needs Debian's `slurmctld slurmd slurm-client munge`
# (ci/slurm-check.sh installs them), python3 with pyarrow, and a vbi binary:
#   bash ci/slurm-local.sh [PATH/TO/vbi] [SWEEP.toml]
# Run it as root (the daemons and the job run as root; munged as munge).
set -euo pipefail
cd "$(dirname "$0")/.."

VBI=$(realpath "${1:-${CARGO_TARGET_DIR:-target}/release/vbi}")
SWEEP=$(realpath "${2:-configs/sweeps/quarter-car-speeds.toml}")
TASKS=4
[ -x "$VBI" ] || { echo "slurm-local: no vbi binary at $VBI (cargo build --release first)" >&2; exit 2; }
for tool in munged slurmctld slurmd sbatch scontrol python3; do
    command -v "$tool" >/dev/null || {
        echo "slurm-local: $tool not found: apt-get install slurmctld slurmd slurm-client munge" >&2
        exit 2
    }
done

WORK=$(mktemp -d /tmp/vbi-slurm.XXXXXX)
chmod 755 "$WORK"
PIDS=()
stop() {
    local pid
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
    done
}
trap stop EXIT

# Free TCP ports for slurmctld and slurmd.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

# --- munge: a fresh key, its own socket, run as user munge
M="$WORK/munge"
mkdir -p "$M"
dd if=/dev/urandom of="$M/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$M"
chmod 700 "$M"
chmod 400 "$M/munge.key"
runuser -u munge -- munged --force --key-file="$M/munge.key" --socket="$M/munge.socket" \
    --pid-file="$M/munged.pid" --log-file="$M/munged.log" --seed-file="$M/munged.seed"
for _ in $(seq 100); do [ -s "$M/munged.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$M/munged.pid")")
chmod 755 "$M"

# --- Slurm config
export SLURM_CONF="$WORK/slurm.conf"
mkdir -p "$WORK/state" "$WORK/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=vbi-local
SlurmctldHost=localhost
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$M/munge.socket
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

START=$(date +%s)
slurmctld -D -f "$SLURM_CONF" > "$WORK/slurmctld.out" 2>&1 &
PIDS+=("$!")
slurmd -D -N localhost -f "$SLURM_CONF" > "$WORK/slurmd.out" 2>&1 &
PIDS+=("$!")
up=""
for _ in $(seq 120); do
    if scontrol show node localhost 2>/dev/null | grep -qE "State=IDLE"; then up=1; break; fi
    sleep 0.5
done
if [ -z "$up" ]; then
    echo "slurm-local: the node did not come up; logs in $WORK" >&2
    tail -n 20 "$WORK"/slurmctld.log "$WORK"/slurmd.log "$WORK"/*.out >&2 || true
    exit 1
fi
echo "slurm-local: one-node cluster up in $(( $(date +%s) - START )) s ($WORK)"

# --- the sweep as a job array + merge job
JOBS="$WORK/jobs"
"$VBI" sweep "$SWEEP" --slurm "$JOBS" --array "$TASKS" --cpus-per-task 1 --submit | tee "$WORK/submit.txt"
MERGE=$(awk '/^merge job/ {print $3}' "$WORK/submit.txt")
state=""
for _ in $(seq 1200); do
    state=$(scontrol show job "$MERGE" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 || true)
    case "$state" in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY) break ;; esac
    sleep 0.5
done
if [ "$state" != COMPLETED ]; then
    echo "slurm-local: merge job $MERGE ended $state; logs:" >&2
    tail -n 30 "$JOBS"/logs/* "$WORK"/slurmctld.log >&2 || true
    exit 1
fi
echo "slurm-local: array + merge completed; comparing with a local --jobs 2 sweep"

"$VBI" sweep "$SWEEP" --jobs 2 -q -o "$WORK/local"
python3 ci/compare_tables.py "$JOBS/merged/results.parquet" "$WORK/local/results.parquet"
echo "slurm-local: ok"
stop
trap - EXIT
[ -n "${KEEP:-}" ] || rm -rf "$WORK"
