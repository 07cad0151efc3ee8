#!/bin/sh
# Build GRID in SHARDS shards on a Slurm cluster and merge them into WORK/OUT.
#
#   deploy/slurm/submit.sh GRID SHARDS WORK [OUT [SETTINGS]]
#   e.g. deploy/slurm/submit.sh big-grid.toml 64 /scratch/me/db big.rovdb settings.toml
#
# Each array task runs deploy/shard.sh for its index; the merge job runs deploy/merge.sh once
# all tasks succeeded. SETTINGS is an optional `build-db --settings` file. WORK must be on a
# file system every node sees. rov-oc must be on the PATH of the compute nodes (or set ROV_OC).
set -eu
if [ $# -lt 3 ] || [ $# -gt 5 ]; then
    echo "usage: $0 GRID SHARDS WORK [OUT [SETTINGS]]" >&2
    exit 2
fi
absolute() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }
DEPLOY=$(cd "$(dirname "$0")/.." && pwd)
GRID=$(absolute "$1")
SHARDS=$2
WORK=$(mkdir -p "$3" && cd "$3" && pwd)
OUT=${4:-database.rovdb}
SETTINGS=${5:+$(absolute "$5")}
case $SHARDS in
    '' | *[!0-9]* | 0)
        echo "$0: SHARDS must be a positive integer, not '$SHARDS'" >&2
        exit 2
        ;;
esac
mkdir -p "$WORK/parts"
export DEPLOY GRID SHARDS WORK OUT SETTINGS
array=$(sbatch --parsable --export=ALL --array="0-$((SHARDS - 1))" "$DEPLOY/slurm/build-db.sbatch")
sbatch --export=ALL --dependency="afterok:$array" "$DEPLOY/slurm/merge.sbatch"
