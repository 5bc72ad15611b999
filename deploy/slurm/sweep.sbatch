#!/bin/bash
# One shard of a `cell sweep` per Slurm array task: task K of an array 0..N-1 runs
# `cell sweep SPEC --shard K/N` into $OUT/shard-K. Submit with deploy/slurm/submit.sh, which
# queues the merge after the whole array has succeeded.
#
# Environment (all optional): SPEC (a spec file or a bundled spec's name; default mission),
# OUT (default ./sweep-$SPEC), CELL (the cell binary; default `cell` on the PATH), TRIALS,
# SEED (default: the spec's).
#SBATCH --job-name=cell-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=cell-sweep-%A_%a.log
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(N-1)}"
SPEC=${SPEC:-mission}
OUT=${OUT:-$PWD/sweep-$(basename "$SPEC" .toml)}
CELL=${CELL:-cell}
# --array=0-(N-1): task ids are the shard indices, the task count is N
N=${SLURM_ARRAY_TASK_COUNT}
K=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))

args=(sweep "$SPEC" --shard "$K/$N" --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT/shard-$K" -q)
[[ -n ${TRIALS:-} ]] && args+=(--trials "$TRIALS")
[[ -n ${SEED:-} ]] && args+=(--seed "$SEED")
exec "$CELL" "${args[@]}"
