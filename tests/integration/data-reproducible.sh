#!/usr/bin/env bash
# The synthetic gesture database is reproducible: regenerating it with
# data/tools/gen-gestures (`make data`) gives files byte-identical to the ones
# committed in data/gestures/. Prints one ok / not ok line per check.
set -u
cd "$(dirname "$0")/../.."

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
failed=0

check() { # NAME STATUS
    if [ "$2" -eq 0 ]; then echo "ok $1"; else echo "not ok $1"; failed=1; fi
}

make -s --no-print-directory data DATA_OUT="$out" >"$out/.log" 2>&1
check "the generator runs" $?

shipped=$(cd data/gestures && ls index.tsv *.bvh 2>/dev/null | sort)
fresh=$(cd "$out" && ls index.tsv *.bvh 2>/dev/null | sort)
[ -n "$shipped" ] && [ "$shipped" = "$fresh" ]
check "the generator writes the same set of files as data/gestures" $?

bvh_count=$(cd "$out" && ls *.bvh 2>/dev/null | wc -l)
[ "$bvh_count" -eq 108 ]
check "the generator writes 108 BVH units" $?

roll_count=$(cd "$out" && ls ./*-roll-*.bvh 2>/dev/null | wc -l)
[ "$roll_count" -eq 18 ]
check "a roll unit for every performer, grip and location" $?

cmp -s data/gestures/index.tsv "$out/index.tsv"
check "index.tsv is byte-identical" $?

differing=0
for f in $shipped; do
    [ "$f" = index.tsv ] && continue
    cmp -s "data/gestures/$f" "$out/$f" || { echo "# differs: $f"; differing=$((differing + 1)); }
done
[ "$differing" -eq 0 ]
check "every BVH unit is byte-identical" $?

exit $failed
