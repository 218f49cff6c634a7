#!/bin/sh
# real.sh - the real-data tier through the command line: every ASF and AMC
# of ../shared/mocap read, written back byte for byte by `amcik cat`, and
# posed by `amcik fk` on every frame; then the configs solved on a real walk.
# The unit tests hold the numeric checks (FK against an independent
# implementation, the Jacobian, the solve criterion); this tier checks the
# binary on the same data.  Skips, saying so, when ../shared/mocap is absent.
set -u
AMCIK=${AMCIK:-./amcik}
DATA=../shared/mocap/cmu
if [ ! -d "$DATA" ]; then
    echo "real: real-data tier skipped: ../shared/mocap is absent"
    exit 0
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/amcik-real.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }

for dir in "$DATA"/*/; do
    asf=$(ls "$dir"*.asf | head -n 1)
    if "$AMCIK" info "$asf" >"$T/info" 2>"$T/err" && grep -q '^bones: 31 ' "$T/info"; then
        pass=$((pass + 1))
    else
        bad "info $asf"
    fi
    for amc in "$dir"*.amc; do
        if "$AMCIK" cat -s "$asf" -m "$amc" -o "$T/copy.amc" 2>"$T/err" && cmp -s "$amc" "$T/copy.amc"; then
            pass=$((pass + 1))
        else
            bad "round trip of $amc"
        fi
        frames=$("$AMCIK" info "$asf" "$amc" 2>/dev/null | sed -n 's/^frames: \([0-9]*\).*/\1/p')
        rows=$("$AMCIK" fk -s "$asf" -m "$amc" 2>/dev/null | wc -l)
        if [ -n "$frames" ] && [ "$rows" -eq $((frames * 31 + 1)) ]; then
            pass=$((pass + 1))
        else
            bad "fk of $amc: $rows rows for $frames frames"
        fi
    done
done

A="$DATA/subject-a"
for c in configs/*.yaml; do
    case "$c" in *retarget* | */demo-*) continue ;; esac
    if "$AMCIK" solve -s "$A/skeleton.asf" -m "$A/walk.amc" -c "$c" -o "$T/out.amc" \
        --summary "$T/sum.json" --quiet 2>"$T/err"; then
        pass=$((pass + 1))
    else
        bad "solve $c on subject-a walk: $(head -n 1 "$T/err")"
    fi
done

echo "real: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
