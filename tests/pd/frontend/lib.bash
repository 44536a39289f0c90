# lib.bash — helpers shared by the Pd front-end tests (sourced by tests/pd/frontend*.sh and tests/integration/frontend*.sh):
# free UDP ports, a patch that sets tp-client's ports before the patch under
# test loads, a headless Pd bounded in time, and the check reporter.

PD=${PD:-pd}
# extra options for every Pd started by these tests (e.g. -path DIR)
read -r -a PD_FLAGS <<<"${FRONTEND_PD_FLAGS:-}"

# A UDP port nobody is bound to, from a range the system does not hand out.
frontend_free_udp_port() {
    local port
    for _ in $(seq 50); do
        port=$((20000 + RANDOM % 20000))
        if ! ss -Hlun "sport = :$port" | grep -q .; then
            echo "$port"
            return 0
        fi
    done
    return 1
}

# The first of N consecutive UDP ports nobody is bound to (for patches whose
# clients listen on tp-listen-port + k).
frontend_free_udp_ports() {
    local count=$1 port k taken
    for _ in $(seq 50); do
        port=$((20000 + RANDOM % 20000))
        taken=0
        for ((k = 0; k < count; k++)); do
            ss -Hlun "sport = :$((port + k))" | grep -q . && taken=1
        done
        if [ "$taken" -eq 0 ]; then
            echo "$port"
            return 0
        fi
    done
    return 1
}

# frontend_ports_patch FILE DAEMON_PORT LISTEN_PORT: writes a patch that sets
# [value tp-daemon-port] and [value tp-listen-port] when it loads, so that a
# patch opened after it talks on those ports (tp-client reads them first; a
# client whose own port is 9001 + k listens on LISTEN_PORT + k).
frontend_ports_patch() {
    cat >"$1" <<PATCH
#N canvas 0 0 300 120 10;
#X obj 10 10 loadbang;
#X msg 10 35 $2;
#X obj 10 60 v tp-daemon-port;
#X msg 80 35 $3;
#X obj 80 60 v tp-listen-port;
#X connect 0 0 1 0;
#X connect 0 0 3 0;
#X connect 1 0 2 0;
#X connect 3 0 4 0;
PATCH
}

# frontend_ports OUT_DIR NAME: two free UDP ports in $daemon_port and
# $listen_port, and OUT_DIR/ports.pd setting them (frontend_ports_patch);
# "not ok NAME: no free UDP port" and the script's end when there are none.
frontend_ports() {
    daemon_port=$(frontend_free_udp_port) && listen_port=$(frontend_free_udp_port) || {
        echo "not ok $2: no free UDP port"
        exit 1
    }
    frontend_ports_patch "$1/ports.pd" "$daemon_port" "$listen_port"
}

# The lines of a Pd log that show a problem: objects that could not be
# created, errors, warnings, and connections that failed.
frontend_problems() {
    grep -E "couldn't create|error|warning|connection failed|bad arguments" "$1"
}

# check NAME COMMAND...: prints "ok NAME" when COMMAND succeeds, else
# "not ok NAME" and sets failed=1.
check() {
    local name=$1; shift
    if "$@" >/dev/null 2>&1; then echo "ok $name"; else echo "not ok $name"; failed=1; fi
}
