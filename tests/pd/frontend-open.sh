#!/usr/bin/env bash
# frontend-open.sh — every patch and help patch of the Pd front end (patches/)
# opens in a headless Pd (-nogui -nrt -nosound -noprefs) with no object that
# cannot be created and no error or warning (the 3-D view's patches load Gem;
# frontend-gem.sh checks what they draw).
# Prints "ok NAME" / "not ok NAME" per patch; exits 1 if any failed.
set -u
cd "$(dirname "$0")/../.."
. tests/pd/frontend/lib.bash
out=tests/out/frontend-open
mkdir -p "$out"

frontend_ports "$out" frontend-open

failed=0
for patch in patches/*.pd; do
    name=$(basename "$patch" .pd)
    log=$out/$name.log
    timeout 20 "$PD" "${PD_FLAGS[@]}" -nogui -nrt -nosound -noprefs -stderr \
        -open "$out/ports.pd" -open "$patch" -send "pd quit" >"$log" 2>&1
    status=$?
    if [ "$status" -eq 0 ] && ! frontend_problems "$log" >/dev/null; then
        echo "ok $name opens with no error"
    else
        echo "not ok $name opens with no error (exit $status)"
        frontend_problems "$log" | head -n 5
        failed=1
    fi
done
exit "$failed"
