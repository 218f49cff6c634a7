#!/bin/sh
# run.sh - runs the libFuzzer harnesses: tests/fuzz/run.sh BUILD SECONDS [NAME...]
# (make fuzz FUZZ_SECONDS=N).  Each harness BUILD/fuzz_NAME gets the corpus
# BUILD/corpus/NAME, kept between runs and seeded from the files its
# source's "fuzz-seeds:" line names, and runs for SECONDS with a 1 s limit
# per input and 2 GB of memory, so that a hang or an out-of-memory counts as
# a failure like a crash.  A failing input is left in BUILD/artifacts/NAME/;
# it belongs in tests/data/bad/ (with its message in EXPECTED) once fixed.
# Run from the top of the tree (the harnesses read their fixtures there).
set -u
build=$1
seconds=$2
shift 2
names=${*:-$(ls tests/fuzz/fuzz_*.c | sed 's|tests/fuzz/fuzz_||; s|\.c$||')}
# ASan's return of freed memory to the system is what a loaded machine
# stalls in (a "timeout" inside madvise that replays in 5 ms): kept off.
ASAN_OPTIONS=${ASAN_OPTIONS:-allocator_release_to_os_interval_ms=-1}
export ASAN_OPTIONS
status=0
for name in $names; do
    bin=$build/fuzz_$name
    corpus=$build/corpus/$name
    artifacts=$build/artifacts/$name
    mkdir -p "$corpus" "$artifacts"
    seeds=$(sed -n '1s|.*fuzz-seeds:||p' "tests/fuzz/fuzz_$name.c")
    for f in $seeds; do
        [ -f "$f" ] && cp "$f" "$corpus/seed-$(echo "$f" | tr '/' '_')"
    done
    log=$build/fuzz_$name.log
    echo "fuzz $name: ${seconds}s, corpus $(ls "$corpus" | wc -l) files"
    "$bin" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 -max_len=32768 \
        -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" >"$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -E '^#[0-9]+' "$log" | tail -n 1 | sed -n 's/.*\(cov: [0-9]*\).*\(ft: [0-9]*\).*/\1 \2/p')
    if [ "$rc" -eq 0 ]; then
        echo "fuzz $name: ok, ${execs:-?} executions, ${cov:-no coverage line}"
    else
        echo "fuzz $name: FAILED (exit $rc), see $log; the input is in $artifacts/"
        grep -E 'ERROR|contract broken|SUMMARY|timeout|out-of-memory' "$log" | head -n 5
        status=1
    fi
done
exit $status
