#!/bin/sh
# blender.sh - amcik's BVH against Blender's own BVH importer and exporter.
#
# 1. Every clip of ../shared/mocap converted to BVH by amcik (--precision 10)
#    and imported into Blender: every joint's world position on every frame
#    equals `amcik fk` of the AMC within 1e-6 of the skeleton's height.
# 2. Blender exports each imported clip with its own exporter; amcik reads
#    that BVH (convert to ASF/AMC, then fk) and finds the positions Blender
#    finds in it, to the same bound, and the positions of the clip it was
#    exported from within 1e-5 (Blender's exporter computes in float32 and
#    writes 6 decimals: that is its own precision, not amcik's).
# 3. The same both ways for the hand-made BVH files of tests/data/bvh (start
#    offsets, joints with six channels, every rotation order, CRLF, tabs):
#    BVH from another source than amcik.
# One Blender process imports everything (its start-up is the slow part).
# Skips, saying so, without Blender (.ci/run installs Debian's blender) or
# without ../shared/mocap.
set -u
AMCIK=${AMCIK:-./amcik}
BLENDER=${BLENDER:-blender}
DATA=../shared/mocap/cmu
if ! command -v "$BLENDER" >/dev/null 2>&1; then
    echo "blender: skipped: blender not installed"
    exit 0
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/amcik-blender.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
jobs=""
names=""

if [ -d "$DATA" ]; then
    for dir in "$DATA"/*/; do
        asf=$(ls "$dir"*.asf | head -n 1)
        for amc in "$dir"*.amc; do
            name=$(basename "$dir")-$(basename "$amc" .amc)
            if "$AMCIK" convert -s "$asf" -m "$amc" -o "$T/$name.bvh" --precision 10 2>"$T/err" &&
                "$AMCIK" fk -s "$asf" -m "$amc" --precision 17 >"$T/$name.fk.csv" 2>>"$T/err"; then
                cp "$asf" "$T/$name.asf"
                jobs="$jobs $T/$name.bvh $name"
                names="$names $name"
            else
                bad "convert $amc: $(head -n 1 "$T/err")"
            fi
        done
    done
else
    echo "blender: real clips skipped: ../shared/mocap is absent"
fi
for bvh in tests/data/bvh/*.bvh; do
    name=fixture-$(basename "$bvh" .bvh)
    if "$AMCIK" convert -m "$bvh" -o "$T/$name.amc" --skeleton-out "$T/$name.asf" --precision 17 2>"$T/err" &&
        "$AMCIK" fk -s "$T/$name.asf" -m "$T/$name.amc" --precision 17 >"$T/$name.fk.csv" 2>>"$T/err"; then
        jobs="$jobs $bvh $name"
        names="$names $name"
    else
        bad "convert $bvh: $(head -n 1 "$T/err")"
    fi
done

# shellcheck disable=SC2086
if ! "$BLENDER" -b --factory-startup --python-exit-code 1 --python tests/blender/positions.py -- "$T" $jobs >"$T/blender.log" 2>&1; then
    bad "blender failed:"
    tail -n 20 "$T/blender.log" >&2
fi
grep '^positions.py:' "$T/blender.log"

for name in $names; do
    if [ ! -s "$T/$name.blender.csv" ]; then
        bad "$name: Blender wrote no positions"
        continue
    fi
    # amcik's BVH in Blender.
    if python3 tests/blender/compare.py "$T/$name.blender.csv" "$T/$name.asf" "$T/$name.fk.csv" bvh 1e-6 \
        "$name: Blender reading amcik's BVH"; then
        pass=$((pass + 1))
    else
        bad "$name: Blender's import of amcik's BVH"
    fi
    # Blender's BVH in amcik: against Blender's reading of the same file,
    # and against the clip it was exported from (looser: Blender's exporter
    # works in float32 and writes 6 decimals).
    if "$AMCIK" convert -m "$T/$name.export.bvh" -o "$T/$name.x.amc" --skeleton-out "$T/$name.x.asf" \
        --precision 17 2>"$T/err" &&
        "$AMCIK" fk -s "$T/$name.x.asf" -m "$T/$name.x.amc" --precision 17 >"$T/$name.x.fk.csv" 2>>"$T/err" &&
        python3 tests/blender/compare.py "$T/$name.export.blender.csv" "$T/$name.x.asf" "$T/$name.x.fk.csv" zup 1e-6 \
            "$name: amcik reading Blender's export, against Blender reading it" &&
        python3 tests/blender/compare.py "$T/$name.blender.csv" "$T/$name.x.asf" "$T/$name.x.fk.csv" blender 1e-5 \
            "$name: amcik reading Blender's export, against the clip Blender exported"; then
        pass=$((pass + 1))
    else
        bad "$name: amcik's reading of Blender's export $(head -n 1 "$T/err")"
    fi
done

echo "blender: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
