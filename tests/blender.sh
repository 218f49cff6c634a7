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
# 3. The same both ways for the BVH files of tests/data/bvh, in other
#    conventions than amcik writes (start offsets, joints with six channels,
#    every rotation order, CRLF, tabs; a Mixamo rig with Spine1/Spine2 and
#    *_End joints, a LAFAN1-style clip with six channels on every joint and
#    a rest pose that is no T-pose): BVH from other sources than amcik.
# 4. An armature built and animated in Blender (tests/blender/armature.py:
#    rolls, unconnected bones, two roots, every Euler order), exported by
#    Blender: amcik's FK of that file equals Blender's import of it within
#    1e-6 of the height, and Blender's own pose within 1e-5 (its exporter's
#    float32 and 6 decimals).  Every fixture is also read directly: `amcik
#    fk -m FILE.bvh` equals the FK of its ASF/AMC conversion.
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

jobs="$jobs armature: armature"

# shellcheck disable=SC2086
if ! "$BLENDER" -b --factory-startup --python-exit-code 1 --python tests/blender/positions.py -- "$T" $jobs >"$T/blender.log" 2>&1; then
    bad "blender failed:"
    tail -n 20 "$T/blender.log" >&2
fi
grep '^positions.py:' "$T/blender.log"

# The armature built in Blender: amcik reads Blender's export of it.
name=armature
if "$AMCIK" convert -m "$T/$name.export.bvh" -o "$T/$name.x.amc" --skeleton-out "$T/$name.x.asf" \
    --precision 17 2>"$T/err" &&
    "$AMCIK" fk -s "$T/$name.x.asf" -m "$T/$name.x.amc" --precision 17 >"$T/$name.x.fk.csv" 2>>"$T/err" &&
    python3 tests/blender/compare.py "$T/$name.export.blender.csv" "$T/$name.x.asf" "$T/$name.x.fk.csv" zup 1e-6 \
        "$name: amcik reading Blender's export, against Blender reading it" &&
    python3 tests/blender/compare.py "$T/$name.blender.csv" "$T/$name.x.asf" "$T/$name.x.fk.csv" zup 1e-5 \
        "$name: amcik reading Blender's export, against Blender's own pose"; then
    pass=$((pass + 1))
else
    bad "$name: amcik's reading of Blender's export of its own armature $(head -n 1 "$T/err")"
fi
# amcik's direct FK of a BVH file is that of its conversion.
for bvh in tests/data/bvh/*.bvh "$T/armature.export.bvh"; do
    n=direct-$(basename "$bvh" .bvh)
    if "$AMCIK" fk -m "$bvh" --precision 17 >"$T/$n.fk.csv" 2>"$T/err" &&
        "$AMCIK" convert -m "$bvh" -o "$T/$n.amc" --skeleton-out "$T/$n.asf" --precision 17 2>>"$T/err" &&
        "$AMCIK" fk -s "$T/$n.asf" -m "$T/$n.amc" --precision 17 >"$T/$n.asf.fk.csv" 2>>"$T/err" &&
        awk -F, 'NR == FNR { if (FNR > 1) p[$1 "," $2] = $3 " " $4 " " $5; next }
                 FNR > 1 && ($1 "," $2) in p { split(p[$1 "," $2], a, " ")
                     for (i = 1; i <= 3; i++) { d = a[i] - $(i + 2); if (d < 0) d = -d; if (d > w) w = d }; m++ }
                 END { exit !(m > 0 && w <= 1e-9) }' "$T/$n.fk.csv" "$T/$n.asf.fk.csv"; then
        pass=$((pass + 1))
    else
        bad "$n: amcik fk of the BVH differs from its conversion's $(head -n 1 "$T/err")"
    fi
done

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
