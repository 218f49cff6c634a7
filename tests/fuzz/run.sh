#!/bin/sh
# run.sh - runs the libFuzzer harnesses: tests/fuzz/run.sh BUILD SECONDS [NAME...]
# (make fuzz FUZZ_SECONDS=N).  Each harness BUILD/fuzz_NAME gets the corpus
# BUILD/corpus/NAME, kept between runs and seeded from the files its
# source's "fuzz-seeds:" line names, and runs for SECONDS with a 1 s limit
# per input and 2 GB of memory, so that a hang or an out-of-memory counts as
# a failure like a crash.  A failing input is left in BUILD/artifacts/NAME/;
# it belongs in tests/data/bad/ (with its message in EXPECTED) once fixed.
#
# libFuzzer's limit is wall-clock time, so on a loaded machine a process
# that was simply not scheduled "times out".  A timeout is therefore run
# again on its own, three times: when the fastest of them uses less
# processor time than the limit it is counted (and kept in
# BUILD/artifacts/NAME/stalls/) as a stall of the machine, the campaign goes
# on for the rest of its time, and the summary says how many there were.  Run from the top of the tree (the harnesses read their
# fixtures there).
set -u
build=$1
seconds=$2
shift 2
names=${*:-$(ls tests/fuzz/fuzz_*.c | sed 's|tests/fuzz/fuzz_||; s|\.c$||')}
# ASan's return of freed memory to the system is where a loaded machine
# stalls most (inside madvise): kept off.
ASAN_OPTIONS=${ASAN_OPTIONS:-allocator_release_to_os_interval_ms=-1}
export ASAN_OPTIONS
status=0
for name in $names; do
    bin=$build/fuzz_$name
    corpus=$build/corpus/$name
    artifacts=$build/artifacts/$name
    mkdir -p "$corpus" "$artifacts/stalls"
    seeds=$(sed -n '1s|.*fuzz-seeds:||p' "tests/fuzz/fuzz_$name.c")
    for f in $seeds; do
        [ -f "$f" ] && cp "$f" "$corpus/seed-$(echo "$f" | tr '/' '_')"
    done
    log=$build/fuzz_$name.log
    : >"$log"
    echo "fuzz $name: ${seconds}s, corpus $(ls "$corpus" | wc -l) files"
    start=$(date +%s)
    left=$seconds
    execs=0
    stalls=0
    rc=0
    while [ "$left" -gt 0 ]; do
        "$bin" -max_total_time="$left" -timeout=1 -rss_limit_mb=2048 -max_len=32768 \
            -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" >"$log.run" 2>&1
        rc=$?
        cat "$log.run" >>"$log"
        n=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log.run" | tail -n 1)
        execs=$((execs + ${n:-0}))
        [ "$rc" -eq 0 ] && break
        unit=$(sed -n 's/.*Test unit written to \(.*timeout-[0-9a-f]*\).*/\1/p' "$log.run" | tail -n 1)
        [ -n "$unit" ] || break
        # The processor time of the fastest of three runs (user + system,
        # from the shell's times): what a hang burns, and what a process
        # waiting for a core does not.
        ms=
        for _ in 1 2 3; do
            t=$( ("$bin" -runs=1 "$unit" >/dev/null 2>&1; times) | sed -n 2p |
                awk '{ s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); s += a[1] * 60 + a[2] }
                       printf "%d", s * 1000 }')
            if [ -n "$t" ] && { [ -z "$ms" ] || [ "$t" -lt "$ms" ]; }; then ms=$t; fi
        done
        if [ -z "$ms" ] || [ "$ms" -ge 1000 ]; then
            echo "fuzz $name: $unit takes ${ms:-more than 1000} ms of processor time on its own: a hang"
            break
        fi
        stalls=$((stalls + 1))
        mv "$unit" "$artifacts/stalls/"
        rc=0
        left=$((seconds - ($(date +%s) - start)))
    done
    rm -f "$log.run"
    cov=$(grep -E '^#[0-9]+' "$log" | tail -n 1 | sed -n 's/.*\(cov: [0-9]*\).*\(ft: [0-9]*\).*/\1 \2/p')
    if [ "$rc" -eq 0 ]; then
        echo "fuzz $name: ok, $execs executions, ${cov:-no coverage line}, $stalls stall(s) of the machine"
    else
        echo "fuzz $name: FAILED (exit $rc), see $log; the input is in $artifacts/"
        grep -E 'ERROR|contract broken|SUMMARY|out-of-memory' "$log" | tail -n 5
        status=1
    fi
done
exit $status
