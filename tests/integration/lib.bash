# lib.bash — helpers shared by the integration test scripts (sourced, not run):
# the check reporter, where the test programs are, and waits on the daemon.

# check NAME COMMAND...: prints "ok NAME" when the command succeeds, else
# "not ok NAME" and counts the failure in $failures.
check() {
    local name=$1
    shift
    if "$@"; then echo "ok $name"; else echo "not ok $name"; failures=$((failures + 1)); fi
}

# The test programs of tests/integration/client/, built by `make test`
# (make test-programs) into build/bin/.
TEST_BIN=${TEST_BIN:-build/bin}

# require_program PATH: "not ok" and the script's end when PATH is not built.
require_program() {
    [ -x "$1" ] || { echo "not ok $1 is built (make test-programs)"; exit 1; }
}

# listening_port LOG PID [TRIES] [PAUSE_S]: waits until the daemon PID writes
# "listening on ADDR:PORT" to LOG and prints PORT; fails when the daemon ends
# or after TRIES pauses (default 600 of 0.05 s: a sanitized daemon on a busy
# machine measures its live strokes for several seconds before it listens).
listening_port() {
    local log=$1 pid=$2 tries=${3:-600} pause=${4:-0.05} port
    for _ in $(seq "$tries"); do
        port=$(sed -n 's/.*listening on [0-9.]*:\([0-9]*\).*/\1/p' "$log")
        [ -n "$port" ] && { echo "$port"; return 0; }
        kill -0 "$pid" 2>/dev/null || return 1
        sleep "$pause"
    done
    return 1
}

# check_errors ENTRY...: each ENTRY is "ADDRESS TYPES ARGS|TEXT": sends the
# message with the script's client() and checks that the /error answering it
# contains TEXT (one check per entry, in order).
check_errors() {
    local script="" out entry index=0 line
    for entry in "$@"; do script+="send ${entry%%|*}"$'\n'"expect /error 1000"$'\n'; done
    out=$(client <<<"$script")
    for entry in "$@"; do
        index=$((index + 1))
        line=$(grep -E '^recv /error|^timeout' <<<"$out" | sed -n "${index}p")
        check "/error for ${entry%%|*}" grep -qF "${entry##*|}" <<<"$line"
    done
}

# stop_daemon: SIGTERM to $DPID; sets stop_status to its exit status and
# stop_ms to how long it took to end.
stop_daemon() {
    local before
    before=$(date +%s%N)
    kill -TERM "$DPID"
    wait "$DPID"
    stop_status=$?
    stop_ms=$((($(date +%s%N) - before) / 1000000))
}

# pypi_python VENV MODULE REQUIREMENT: prints a Python interpreter of the
# virtual environment VENV that can import MODULE, installing REQUIREMENT
# from PyPI there the first time; prints nothing when that cannot be done
# (the caller then skips). The install's log goes to $OUT (or /tmp).
pypi_python() {
    local venv=$1 module=$2 requirement=$3
    if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import $module" 2>/dev/null; then
        rm -rf "$venv"
        { /usr/bin/python3 -m venv "$venv" &&
            "$venv/bin/pip" install --quiet --disable-pip-version-check \
                "$requirement"; } >"${OUT:-/tmp}/$module-install.log" 2>&1 ||
            { rm -rf "$venv"; return 0; }
    fi
    echo "$venv/bin/python"
}

# python_osc: pypi_python with python-osc (an OSC implementation nobody here
# wrote, for the checks that want an independent client) in build/python-osc/.
PYTHON_OSC_VERSION=1.10.2
python_osc() {
    pypi_python build/python-osc pythonosc "python-osc==$PYTHON_OSC_VERSION"
}

# use_python_osc: sets PYTHON (python_osc's interpreter) and PYTHONPATH (the
# client module tposc.py), or prints "skip ..." and ends the script.
use_python_osc() {
    PYTHON=$(python_osc)
    [ -n "$PYTHON" ] || { echo "skip python-osc cannot be installed from PyPI (see ${OUT:-/tmp}/pythonosc-install.log)"; exit 0; }
    export PYTHONPATH=tests/integration/client
}

# mido_python: pypi_python with mido (a MIDI file library nobody here wrote,
# for the MIDI parts of tests/integration/midi*.sh) in build/venv-mido/.
MIDO_VERSION=1.3.3
mido_python() {
    pypi_python build/venv-mido mido "mido==$MIDO_VERSION"
}

# relay_checks FILE [NAME]: the "ok ..." and "not ok ..." lines of FILE (a
# helper program's checks) as this script's, each named "NAME: ..." when NAME
# is given, counting the failures.
relay_checks() {
    local line prefix=${2:+$2: }
    while read -r line; do
        case $line in
        "ok "*) echo "ok $prefix${line#ok }" ;;
        "not ok "*) echo "not ok $prefix${line#not ok }"; failures=$((failures + 1)) ;;
        esac
    done <"$1"
}
