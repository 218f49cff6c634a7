#!/bin/sh
# cli-bvh.sh - amcik convert and the BVH reader through the binary: usage
# errors, the malformed-BVH corpus (exit 3, the exact first stderr line, no
# output left behind), byte-exact BVH copies, AMC -> BVH -> AMC keeping FK
# (--precision 17) on the bundled sample and every real clip (skipped,
# visibly, without ../shared/mocap), every rotation order, units.
. tests/lib.sh
B=tests/data/bvh/branches.bvh

# fk_close A.csv B.csv TOL: same rows by frame and bone, positions within TOL.
fk_close() {
    if awk -F, -v tol="$3" '
        FNR == 1 { next }
        NR == FNR { p[$1 "," $2] = $3 " " $4 " " $5; n++; next }
        { k = $1 "," $2; if (!(k in p)) { bad = "no " k; exit 1 }
          split(p[k], a, " "); for (i = 1; i <= 3; i++) { d = a[i] - $(i + 2); if (d < 0) d = -d; if (d > w) w = d }
          m++ }
        END { if (bad != "") { print bad; exit 1 } if (m != n || m == 0) { print m " rows, expected " n; exit 1 }
              if (w > tol) { print "worst " w; exit 1 } }' "$1" "$2" >"$T/fkc" 2>&1; then
        ok
    else
        bad "$1 and $2 differ: $(cat "$T/fkc")"
    fi
}

# Usage.
expect 2 "$AMCIK" convert -s $SAMPLE -o "$T/x.bvh"
has "$T/err" "needs -m MOTION"
expect 2 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/x.txt"
has "$T/err" "cannot tell the output format of '$T/x.txt'"
expect 2 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/x.bvh" --order XXY
same_text "$T/err" "amcik convert: --order must be one of XYZ, XZY, YXZ, YZX, ZXY, ZYX, not 'XXY'
Try 'amcik help convert' for more information."
expect 2 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/x.amc" --order XYZ
has "$T/err" "--order applies to BVH output only"
expect 2 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/x.bvh" --units ft
expect 2 "$AMCIK" convert -m $B -o "$T/x.amc"
has "$T/err" "needs --skeleton-out OUT.asf"
absent "$T/x.amc"
expect 2 "$AMCIK" convert -s $SAMPLE -m $B -o "$T/x.amc" --skeleton-out "$T/x.asf"
same_text "$T/err" "amcik: $B: a BVH file carries its skeleton: no ASF skeleton goes with it"
absent "$T/x.asf"
expect 2 "$AMCIK" convert -m $WALK -o "$T/x.bvh"
has "$T/err" "an AMC motion needs its ASF skeleton"
expect 2 "$AMCIK" convert -m $B -o "$T/x.bvh" --units m
has "$T/err" "a BVH file does not say its own"
expect 2 "$AMCIK" convert -m $B -o "$T/x.bvh" --skeleton-out "$T/x.asf"
expect 0 "$AMCIK" help convert
has "$T/out" "Usage: amcik convert"

# The malformed corpus through the binary.
grep -v '^#' tests/data/bad-bvh/EXPECTED | while IFS='	' read -r file msg; do
    "$AMCIK" convert -m "tests/data/bad-bvh/$file" -o "$T/bad.bvh" >"$T/out" 2>"$T/err"
    echo "$? $(head -n 1 "$T/err")" >"$T/got"
    printf '3 amcik: %s\n' "$msg" >"$T/want"
    if cmp -s "$T/got" "$T/want" && [ ! -e "$T/bad.bvh" ] && [ ! -s "$T/out" ]; then
        echo ok >>"$T/corpus"
    else
        echo "FAIL: $file: $(cat "$T/got")" >>"$T/corpus"
    fi
done
if grep -q FAIL "$T/corpus"; then bad "$(grep FAIL "$T/corpus" | head -3)"; else ok; fi
if [ "$(grep -c ok "$T/corpus")" -ge 40 ]; then ok; else bad "corpus: $(grep -c ok "$T/corpus") rows"; fi
ls -a "$T" | grep -q '^\.bad' && bad "a temporary output was left behind"

# A BVH copied with no option: byte for byte, CRLF and tabs included; the
# same through stdin and stdout.
expect 0 "$AMCIK" convert -m $B -o "$T/copy.bvh"
same_file "$T/copy.bvh" $B
expect 0 sh -c "'$AMCIK' convert -m - --format bvh <$B >'$T/pipe.bvh'"
same_file "$T/pipe.bvh" $B
# --precision re-formats every value but keeps the hierarchy as written.
expect 0 "$AMCIK" convert -m $B -o "$T/p3.bvh" --precision 3
has "$T/p3.bvh" "OFFSET 2.5 3.5 -0.5"
not_has "$T/p3.bvh" "12.3456"

# BVH -> ASF/AMC -> BVH -> ASF/AMC keeps FK.
expect 0 "$AMCIK" convert -m $B -o "$T/b.amc" --skeleton-out "$T/b.asf" --precision 17
has "$T/b.asf" "name Jaw_offset"
has "$T/b.amc" ":SAMPLES-PER-SECOND 30"
expect 0 "$AMCIK" convert -s "$T/b.asf" -m "$T/b.amc" -o "$T/b2.bvh" --precision 17
expect 0 "$AMCIK" convert -m "$T/b2.bvh" -o "$T/b2.amc" --skeleton-out "$T/b2.asf" --precision 17
"$AMCIK" fk -s "$T/b.asf" -m "$T/b.amc" --precision 17 >"$T/fk1.csv"
"$AMCIK" fk -s "$T/b2.asf" -m "$T/b2.amc" --precision 17 >"$T/fk2.csv"
grep -v '_offset' "$T/fk1.csv" >"$T/fk1n.csv"
grep -v '_offset' "$T/fk2.csv" >"$T/fk2n.csv"
fk_close "$T/fk1n.csv" "$T/fk2n.csv" 1e-9

# AMC -> BVH -> AMC keeps FK on every frame, every rotation order.
round_trip() {
    "$AMCIK" convert -s "$1" -m "$2" -o "$T/rt.bvh" --precision 17 ${3:+--order "$3"} 2>"$T/err" &&
        "$AMCIK" convert -m "$T/rt.bvh" -o "$T/rt.amc" --skeleton-out "$T/rt.asf" --precision 17 2>>"$T/err" &&
        "$AMCIK" fk -s "$1" -m "$2" --precision 17 >"$T/rt1.csv" 2>>"$T/err" &&
        "$AMCIK" fk -s "$T/rt.asf" -m "$T/rt.amc" --precision 17 >"$T/rt2.csv" 2>>"$T/err"
    if [ $? -eq 0 ]; then fk_close "$T/rt1.csv" "$T/rt2.csv" 1e-9; else bad "round trip of $2: $(head -n 1 "$T/err")"; fi
}
for order in XYZ XZY YXZ YZX ZXY ZYX; do
    round_trip $SAMPLE $WALK $order
    has "$T/rt.bvh" "CHANNELS 3 $(echo $order | sed 's/\(.\)/\1rotation /g; s/ $//')"
done
if [ -d "$DATA" ]; then
    for dir in "$DATA"/*/; do
        asf=$(ls "$dir"*.asf | head -n 1)
        for amc in "$dir"*.amc; do
            round_trip "$asf" "$amc"
        done
    done
else
    echo "cli-bvh: real-clip round trips skipped: ../shared/mocap is absent"
fi

# Frame Time from the clip's rate; a BVH converted back keeps its rate.
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/w.bvh"
has "$T/w.bvh" "^Frame Time: 0.008333333333333333"
has "$T/w.bvh" "^Frames: $(grep -c '^[0-9][0-9]*$' $WALK)"

# Units: metres and centimetres through the ASF's :units length.
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/cm.bvh" --units cm --precision 17
expect 0 "$AMCIK" convert -m "$T/cm.bvh" -o "$T/cm.amc" --skeleton-out "$T/cm.asf" --precision 17
"$AMCIK" fk -s $SAMPLE -m $WALK --units cm --precision 17 >"$T/u1.csv"
"$AMCIK" fk -s "$T/cm.asf" -m "$T/cm.amc" --precision 17 >"$T/u2.csv"
fk_close "$T/u1.csv" "$T/u2.csv" 1e-8

# AMC to AMC with --skeleton-out: a canonical ASF beside a copy.
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/copy.amc" --skeleton-out "$T/copy.asf"
same_file "$T/copy.amc" $WALK
has "$T/copy.asf" ":hierarchy"

# An output that equals an input is refused and nothing is written.
cp $B "$T/in.bvh"
expect 2 "$AMCIK" convert -m "$T/in.bvh" -o "$T/in.bvh"
same_file "$T/in.bvh" $B

finish cli-bvh
