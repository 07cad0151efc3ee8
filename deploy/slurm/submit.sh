#!/bin/sh
# Build GRID in SHARDS shards on a Slurm cluster and merge them into WORK/OUT.
#
#   deploy/slurm/submit.sh GRID SHARDS WORK [OUT]      e.g. big-grid.toml 64 /scratch/me/db big.rovdb
#
# Each array task runs deploy/shard.sh for its index; the merge job runs deploy/merge.sh once
# all tasks succeeded. rov-oc must be on the PATH of the compute nodes (or set ROV_OC).
set -eu
if [ $# -lt 3 ]; then
    echo "usage: $0 GRID SHARDS WORK [OUT]" >&2
    exit 2
fi
DEPLOY=$(cd "$(dirname "$0")/.." && pwd)
GRID=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
SHARDS=$2
WORK=$3
OUT=${4:-database.rovdb}
mkdir -p "$WORK/parts"
export DEPLOY GRID SHARDS WORK OUT
array=$(sbatch --parsable --export=ALL --array="0-$((SHARDS - 1))" "$DEPLOY/slurm/build-db.sbatch")
sbatch --export=ALL --dependency="afterok:$array" "$DEPLOY/slurm/merge.sbatch"
