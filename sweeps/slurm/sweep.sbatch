#!/usr/bin/env bash
# A sweep sharded over a Slurm job array: task I of N evaluates the batches b with
# b mod N == I and writes their part files into one results directory on a shared
# filesystem. Shards need no coordination; `silentblock summarize DIR` reads them all.
#
#   SWEEP_FILE=sweeps/global.toml SWEEP_OUT=/shared/results/global \
#       sbatch --array=0-15 sweeps/slurm/sweep.sbatch
#   silentblock summarize /shared/results/global
#
# Environment: SWEEP_FILE (required), SWEEP_OUT (required), SWEEP_BACKEND (default auto:
# a hardware GPU where the node has one, else the CPU; mixing f32 GPU and f64 CPU shards in
# one directory is refused), SILENTBLOCK_BIN (default: silentblock on PATH).
# A requeued or resubmitted task resumes: parts already written are kept.
#SBATCH --job-name=silentblock-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${SWEEP_FILE:?set SWEEP_FILE to the sweep file}"
: "${SWEEP_OUT:?set SWEEP_OUT to the results directory (on a shared filesystem)}"
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(N-1)}"
bin=${SILENTBLOCK_BIN:-silentblock}
# One rayon thread per CPU that Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$bin" sweep "$SWEEP_FILE" --out "$SWEEP_OUT" \
    --backend "${SWEEP_BACKEND:-auto}" --resume \
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
