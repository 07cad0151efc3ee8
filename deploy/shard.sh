#!/bin/sh
# Build shard K of N of a database grid into DIR/part-K.rovdb.
#
#   deploy/shard.sh K N DIR [build-db options...]     e.g. --grid big-grid.toml --jobs 8
#
# A shard depends on nothing but the grid, the settings and its index, so a failed task can
# be run again alone. ROV_OC names the rov-oc binary (default: rov-oc on the PATH).
set -eu
if [ $# -lt 3 ]; then
    echo "usage: $0 K N DIR [build-db options...]" >&2
    exit 2
fi
K=$1
N=$2
DIR=$3
shift 3
ROV_OC=${ROV_OC:-rov-oc}
mkdir -p "$DIR"
exec "$ROV_OC" build-db --shard "$K/$N" --out "$DIR/part-$K.rovdb" --quiet "$@"
