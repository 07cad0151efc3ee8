#!/bin/sh
# Join the N shards DIR/part-0.rovdb .. DIR/part-(N-1).rovdb into OUT and verify it; the
# result is byte-identical to an unsharded build of the same grid and settings.
#
#   deploy/merge.sh N DIR OUT
#
# Refuses a missing shard (naming it), shards of different builds and overlapping cases.
set -eu
if [ $# -ne 3 ]; then
    echo "usage: $0 N DIR OUT" >&2
    exit 2
fi
N=$1
DIR=$2
OUT=$3
ROV_OC=${ROV_OC:-rov-oc}
set --
k=0
while [ "$k" -lt "$N" ]; do
    part="$DIR/part-$k.rovdb"
    if [ ! -f "$part" ]; then
        echo "$0: shard $k of $N is missing: $part" >&2
        exit 1
    fi
    set -- "$@" "$part"
    k=$((k + 1))
done
"$ROV_OC" db merge --out "$OUT" "$@"
"$ROV_OC" db verify "$OUT"
