# lib.bash — helpers shared by the integration test scripts (sourced, not run):
# the check reporter and the build of the OSC test client.

# check NAME COMMAND...: prints "ok NAME" when the command succeeds, else
# "not ok NAME" and counts the failure in $failures.
check() {
    local name=$1
    shift
    if "$@"; then echo "ok $name"; else echo "not ok $name"; failures=$((failures + 1)); fi
}

# build_test_client OUTPUT: the OSC test client of tests/integration/client/
# (liblo), or "not ok" and the script's end when it does not build.
build_test_client() {
    cc -std=c11 -Wall -Wextra -D_DEFAULT_SOURCE -O2 -o "$1" \
        tests/integration/client/tp-osc-client.c -llo || { echo "not ok test client builds"; exit 1; }
}
