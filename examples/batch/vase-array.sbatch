#!/bin/bash
# The 100 vase variants as a Slurm job array of 4 tasks: each task runs every 4th variant.
#
#   sbatch examples/batch/vase-array.sbatch             # from the repository's folder
#   sbatch --dependency=afterany:JOBID --wrap "tessera batch merge examples/out/batch-slurm"
#
# `tessera batch` reads its shard from SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and
# SLURM_ARRAY_TASK_COUNT (any --array=MIN-MAX range works, also 1-4), so the script passes no
# --shard. Every task appends to its own manifest-shard-I-of-4.jsonl in OUTDIR, which must be on
# a file system all nodes share. A task that is killed (preempted, time limit) can simply be
# submitted again: variants whose files match the manifest are skipped.
#SBATCH --job-name=tessera-vase
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=tessera-vase-%A_%a.log
set -euo pipefail
TESSERA=${TESSERA:-tessera}
OUT=${OUT:-examples/out/batch-slurm}
exec "$TESSERA" batch examples/batch/vase.toml examples/batch/variants.csv -o "$OUT" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
