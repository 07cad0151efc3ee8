#!/bin/sh
# The merge of a sharded database build, queued by submit.sh after the array (afterok).
#SBATCH --job-name=rov-oc-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=rov-oc-merge-%j.log
set -eu
exec "$DEPLOY/merge.sh" "$SHARDS" "$WORK/parts" "$WORK/$OUT"
