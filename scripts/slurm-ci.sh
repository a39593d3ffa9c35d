#!/usr/bin/env bash
# A single-node Slurm cluster from Debian's packages (munged, slurmctld, slurmd, all under a
# temporary folder), the example batch (examples/batch) submitted as a 4-task job array, and the
# check that the union of the shards' outputs equals an unsharded run byte for byte.
#
#   scripts/slurm-ci.sh                 # target/release/tessera, or target/debug/tessera, or a build
#   TESSERA=/path/to/tessera ROWS=40 scripts/slurm-ci.sh
#
# Needs root (the daemons run as root here, and apt-get installs slurm-wlm and munge when they
# are missing). Exit 0 when the outputs match, 1 when they differ or the job fails, 77 when a
# daemon cannot start on this machine (the reason is printed). Only the daemons it started are
# stopped (by their pids).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
# The binary: $TESSERA, else target/release/tessera, else target/debug/tessera (what
# `cargo test` builds), else a release build.
if [ -z "${TESSERA:-}" ]; then
    TESSERA=$ROOT/target/release/tessera
    [ -x "$TESSERA" ] || [ ! -x "$ROOT/target/debug/tessera" ] || TESSERA=$ROOT/target/debug/tessera
fi
# The jobs run in the cluster's own folder: a relative path must be made absolute here.
case "$TESSERA" in
    /*) ;;
    *) TESSERA=$PWD/$TESSERA ;;
esac
ROWS=${ROWS:-100}          # the first ROWS variants of examples/batch/variants.csv
TASKS=${TASKS:-4}          # array tasks
PORT=${PORT:-16817}        # slurmctld's port; slurmd uses PORT+1
WORK=$(mktemp -d /tmp/tessera-slurm.XXXXXX)
HOST=$(hostname -s)
log() { echo "slurm-ci: $*" >&2; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge (Debian packages)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge >"$WORK/apt.log" 2>&1 || {
        apt-get update >>"$WORK/apt.log" 2>&1
        DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge >>"$WORK/apt.log" 2>&1
    }
fi
if [ ! -x "$TESSERA" ]; then
    log "building tessera"
    (cd "$ROOT" && cargo build --release -p tessera-cli)
fi

PIDS=()
cleanup() {
    for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
    for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
    if [ "${KEEP:-0}" != 1 ]; then rm -rf "$WORK"; else log "kept $WORK"; fi
}
trap cleanup EXIT
cannot_run() {
    log "cannot run a Slurm daemon here: $1"
    for f in "$WORK"/*.log; do [ -f "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }; done
    exit 77
}

# munge: its own key, socket and files.
mkdir -p "$WORK/munge" "$WORK/state" "$WORK/spool"
chmod 700 "$WORK/munge"
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
SOCK="$WORK/munge/munge.socket"
munged --force --foreground --socket="$SOCK" --key-file="$WORK/munge/munge.key" \
    --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munged.log" \
    --seed-file="$WORK/munge/munged.seed" >"$WORK/munged.out.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.1; done
[ -S "$SOCK" ] || cannot_run "munged did not create its socket"
munge --socket="$SOCK" -n | unmunge --socket="$SOCK" >/dev/null || cannot_run "munge/unmunge round trip failed"

CPUS=$(nproc)
MEM=$(awk '/MemTotal/ {print int($2/1024/2)}' /proc/meminfo)
cat >"$WORK/slurm.conf" <<EOF
ClusterName=tessera-ci
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
PlugStackConfig=$WORK/plugstack.conf
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=ci Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
: >"$WORK/plugstack.conf"
export SLURM_CONF="$WORK/slurm.conf"

slurmctld -D -f "$SLURM_CONF" >"$WORK/slurmctld.out.log" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$HOST" >"$WORK/slurmd.out.log" 2>&1 &
PIDS+=($!)
ready=0
for _ in $(seq 60); do
    for p in "${PIDS[@]}"; do kill -0 "$p" 2>/dev/null || cannot_run "a daemon exited at start"; done
    if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then ready=1; break; fi
    sleep 1
done
[ "$ready" = 1 ] || cannot_run "the node did not become idle within 60 s ($(sinfo -h -o '%T %E' 2>&1 | head -1))"
log "cluster up: $(sinfo -h -o '%P %D %T %c CPUs')"

# The example, as an array job: each task takes its shard from SLURM_ARRAY_TASK_*.
head -n $((ROWS + 1)) "$ROOT/examples/batch/variants.csv" >"$WORK/variants.csv"
cp "$ROOT/examples/batch/vase.toml" "$WORK/vase.toml"
cat >"$WORK/task.sh" <<EOF
#!/bin/bash
set -euo pipefail
exec "$TESSERA" batch "$WORK/vase.toml" "$WORK/variants.csv" -o "$WORK/sharded" --jobs 1 --quiet
EOF
chmod +x "$WORK/task.sh"
t0=$(date +%s.%N)
sbatch --wait --array=1-"$TASKS" --chdir="$WORK" --output="$WORK/task-%A_%a.log" \
    --job-name=tessera-vase "$WORK/task.sh" >"$WORK/sbatch.out" || {
    cat "$WORK"/task-*.log >&2 || true
    log "the array job failed"
    exit 1
}
t1=$(date +%s.%N)
log "array job done: $(cat "$WORK/sbatch.out") in $(awk "BEGIN {printf \"%.1f\", $t1 - $t0}") s"
ls "$WORK/sharded"/manifest-shard-*-of-"$TASKS".jsonl >/dev/null || { log "no shard manifests"; exit 1; }
"$TESSERA" batch merge "$WORK/sharded" || { log "merge found missing or failed variants"; exit 1; }

# The same table unsharded, then the comparison (variant folders only).
"$TESSERA" batch "$WORK/vase.toml" "$WORK/variants.csv" -o "$WORK/whole" --quiet
if diff -r --exclude='manifest*.jsonl' --exclude=batch.json --exclude=merged.jsonl \
    "$WORK/whole" "$WORK/sharded" >"$WORK/diff.txt"; then
    n=$(find "$WORK/sharded" -mindepth 2 -type f | wc -l)
    log "OK: the $TASKS shards' $n files equal the unsharded run's byte for byte"
else
    head -n 20 "$WORK/diff.txt" >&2
    log "FAIL: the sharded outputs differ from the unsharded run"
    exit 1
fi
