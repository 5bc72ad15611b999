#!/bin/bash
# Submits a sweep as a Slurm job array of N shards and, after all of them succeeded, one job
# that merges them into $OUT/merged (trials.csv, summary.json, figures: the bytes one machine
# would have written).
#
#   SPEC=mission N=16 OUT=/scratch/$USER/sweep-mission bash deploy/slurm/submit.sh
set -euo pipefail

SPEC=${SPEC:-mission}
N=${N:-16}
OUT=${OUT:-$PWD/sweep-$(basename "$SPEC" .toml)}
CELL=${CELL:-cell}
export SPEC OUT CELL
here=$(cd "$(dirname "$0")" && pwd)

array=$(sbatch --parsable --array="0-$((N - 1))" "$here/sweep.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=cell-sweep-merge \
    --cpus-per-task=1 --mem=2G --time=00:20:00 --output=cell-sweep-merge-%j.log \
    --wrap "\"$CELL\" sweep merge \"$OUT\"/shard-* --out \"$OUT/merged\"")
echo "array job $array ($N shards of $SPEC into $OUT/shard-*), merge job $merge ($OUT/merged)"
