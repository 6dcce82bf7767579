#!/usr/bin/env bash
# Runs the README's test command RUNS times in a row (default 3) on a clean
# clone of HEAD while another build keeps both cores busy: a second clone
# built from scratch (`cargo clean` + `cargo build --release`) in a loop.
# Shows that no test hinges on having the machine to itself.
# Usage: scripts/suite_under_load.sh [RUNS] [LOG]   (LOG default: a temp file)
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-3}"
work="$(mktemp -d)"
log="${2:-$work/suite-under-load.log}"
git clone --quiet . "$work/suite"
git clone --quiet . "$work/load"
commit="$(git -C "$work/suite" rev-parse --short HEAD)"

# The load: clean release builds of the same crate, one after another.
# In its own session, so that stopping it stops the compilers too.
setsid bash -c 'cd "$1" && while true; do
        cargo clean --quiet 2>/dev/null || true
        cargo build --release --quiet >/dev/null 2>&1 || true
    done' load "$work/load" &
load_pid=$!
trap 'kill -- -$load_pid 2>/dev/null || true' EXIT
# Let the load build get going before the first run.
sleep 20

echo "suite under load: commit $commit, $runs runs, $(nproc) cores" | tee "$log"
cd "$work/suite"
for i in $(seq 1 "$runs"); do
    start=$(date +%s)
    if cargo test --workspace --release >"$work/run-$i.out" 2>&1; then
        verdict=passed
    else
        verdict=FAILED
    fi
    end=$(date +%s)
    passed=$(grep -o '[0-9]* passed' "$work/run-$i.out" | awk '{s+=$1} END {print s+0}')
    failed=$(grep -o '[0-9]* failed' "$work/run-$i.out" | awk '{s+=$1} END {print s+0}')
    echo "run $i: $verdict in $((end - start)) s; $passed tests passed, $failed failed;" \
        "load average $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$log"
    if [ "$verdict" = FAILED ]; then
        grep -E "^test .* FAILED|panicked" "$work/run-$i.out" | head -20 | tee -a "$log"
        exit 1
    fi
done
echo "all $runs runs passed (log: $log)"
