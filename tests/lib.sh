#!/bin/sh
# lib.sh - what every CLI test script shares (tests/cli.sh, tests/cli-*.sh):
# the scratch folder, the pass/fail counters and the assertions, in the
# style of jq's shtest.  Sourced with `. tests/lib.sh`; a script ends with
# `finish NAME`, which prints its tally and fails when anything failed.
set -u
AMCIK=${AMCIK:-./amcik}
T=$(mktemp -d "${TMPDIR:-/tmp}/amcik-test.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0
fail=0

ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }

# expect CODE CMD...: runs CMD, stdout to $T/out, stderr to $T/err.
expect() {
    e_want=$1
    shift
    "$@" >"$T/out" 2>"$T/err"
    e_got=$?
    if [ "$e_got" -eq "$e_want" ]; then ok; else bad "exit $e_got, expected $e_want: $*"; sed 's/^/    /' "$T/err" >&2; fi
}
# same_text FILE "TEXT": FILE holds exactly TEXT (plus a final newline).
same_text() {
    printf '%s\n' "$2" >"$T/want"
    if cmp -s "$1" "$T/want"; then ok; else bad "$1 differs from the expected text:"; diff "$T/want" "$1" | head -5 >&2; fi
}
same_file() {
    if cmp -s "$1" "$2"; then ok; else bad "$1 and $2 differ"; fi
}
has() {
    if grep -q -- "$2" "$1"; then ok; else bad "$1 lacks '$2'"; head -3 "$1" | sed 's/^/    /' >&2; fi
}
empty() {
    if [ ! -s "$1" ]; then ok; else bad "$1 is not empty"; head -3 "$1" | sed 's/^/    /' >&2; fi
}
absent() {
    if [ ! -e "$1" ]; then ok; else bad "$1 exists"; fi
}

# not_has FILE PATTERN: FILE has no line matching PATTERN.
not_has() {
    if grep -q -- "$2" "$1"; then bad "$1 has '$2'"; grep -- "$2" "$1" | head -3 | sed 's/^/    /' >&2; else ok; fi
}

# wait_for PID TEST [ARG...]: polls `TEST ARG... PID` every 5 ms, for up
# to 30 s, until it holds; fails (1) if PID ends first or the time runs out.
wait_for() {
    w_pid=$1
    shift
    w_i=0
    while [ $w_i -lt 6000 ]; do
        kill -0 "$w_pid" 2>/dev/null || return 1
        "$@" "$w_pid" && return 0
        sleep 0.005
        w_i=$((w_i + 1))
    done
    return 1
}
# writes_staged DIR PID: PID holds a staged output of DIR (an O_TMPFILE
# file, which /proc shows as "DIR/#INODE (deleted)") with bytes in it.
writes_staged() {
    for w_fd in /proc/"$2"/fd/*; do
        case $(readlink "$w_fd" 2>/dev/null) in
        "$1/#"*)
            w_pos=$(sed -n 's/^pos:[[:space:]]*//p' "/proc/$2/fdinfo/${w_fd##*/}" 2>/dev/null)
            [ "${w_pos:-0}" -gt 0 ] && return 0 ;;
        esac
    done
    return 1
}

TINY=tests/data/tiny.asf
TINYM=tests/data/tiny.amc
SAMPLE=motions/sample.asf
WALK=motions/walk.amc
DATA=../shared/mocap/cmu

finish() {
    echo "$1: $pass passed, $fail failed"
    [ "$fail" -eq 0 ]
}
