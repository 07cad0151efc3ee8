#!/bin/sh
# One shard of a database build per task of a Slurm job array. Submit with deploy/slurm/submit.sh,
# which also queues the merge after every task succeeded. Environment (set by submit.sh):
#   SHARDS  the number of shards N (the array is 0..N-1)
#   GRID    the grid file; WORK the shared directory for the parts
#   SETTINGS an optional build-db settings file (empty: the defaults)
#SBATCH --job-name=rov-oc-shard
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=rov-oc-shard-%A_%a.log
set -eu
exec "$DEPLOY/shard.sh" "$SLURM_ARRAY_TASK_ID" "$SHARDS" "$WORK/parts" \
    --grid "$GRID" --jobs "$SLURM_CPUS_PER_TASK" ${SETTINGS:+--settings "$SETTINGS"}
