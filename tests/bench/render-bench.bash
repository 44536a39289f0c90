# render-bench.bash — the start of a benchmark that renders with the daemon
# (sourced by tests/bench/bench-roll-sweep.sh and bench-roll-hairpins.sh, not
# run).
#
# render_bench_start NAME: goes to the top of the tree and sets daemon (the
# built daemon, or $TIMPANISTD) and out (tests/out/NAME, emptied); exits 0
# with "skip" when the daemon is not built.
render_bench_start() {
    cd "$(dirname "${BASH_SOURCE[0]}")/../.." || exit 1
    daemon=${TIMPANISTD:-server/timpanistd}
    if [ ! -x "$daemon" ]; then
        echo "skip $daemon is not built"
        exit 0
    fi
    out=tests/out/$1
    rm -rf "$out" && mkdir -p "$out"
}
