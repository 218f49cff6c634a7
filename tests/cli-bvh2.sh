#!/bin/sh
# cli-bvh2.sh - every command on a BVH clip (the bundled sample converted
# with `amcik convert`, and every real clip when ../shared/mocap is
# present): info, fk, cat, check, contacts, edit, convert, report, plot and
# solve, which writes BVH whose untouched frames are byte for byte the
# input's and whose `amcik fk` is the statistics' achieved values; truncated
# BVH clips and --allow-truncated; retargeting AMC -> BVH rig, BVH -> ASF,
# BVH -> BVH onto a Mixamo-named copy (by renaming) and onto a Mixamo rig of
# another topology (tests/data/bvh/mixamo.bvh), matched with --map auto or
# the script's retarget: map.
. tests/lib.sh
MIX=tests/data/bvh/mixamo.bvh

# fk_close A.csv B.csv TOL [SED]: the rows of A (bone names through the sed
# script SED) are those of B, positions within TOL.
fk_close() {
    sed "${4:-}" "$1" >"$T/fkc.a"
    if awk -F, -v tol="$3" '
        FNR == 1 { next }
        NR == FNR { p[$1 "," $2] = $3 " " $4 " " $5; n++; next }
        { k = $1 "," $2; if (!(k in p)) { bad = "no " k; exit 1 }
          split(p[k], a, " "); for (i = 1; i <= 3; i++) { d = a[i] - $(i + 2); if (d < 0) d = -d; if (d > w) w = d }
          m++ }
        END { if (bad != "") { print bad; exit 1 } if (m != n || m == 0) { print m " rows, expected " n; exit 1 }
              if (w > tol) { print "worst " w; exit 1 } }' "$T/fkc.a" "$2" >"$T/fkc" 2>&1; then
        ok
    else
        bad "$1 and $2 differ: $(cat "$T/fkc")"
    fi
}

# achieved_is_fk STATS.csv CONSTRAINT BONE FK_ARGS...: every row of the
# constraint in the statistics has achieved_x,y,z equal, digit for digit,
# to `amcik fk` of the written file at the effector bone's end.
achieved_is_fk() {
    a_stats=$1 a_con=$2 a_bone=$3
    shift 3
    "$AMCIK" fk "$@" --bones "$a_bone" -q >"$T/afk.csv"
    if awk -F, -v con="$a_con" '
        NR == FNR { if (FNR > 1) p[$1] = $3 "," $4 "," $5; next }
        FNR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $2 == con { n++; got = $(c["achieved_x"]) "," $(c["achieved_y"]) "," $(c["achieved_z"])
                    if (p[$1] != got) { print "frame " $1 ": achieved " got ", fk " p[$1]; exit 1 } }
        END { if (n == 0) { print "no rows"; exit 1 } }' "$T/afk.csv" "$a_stats" >"$T/ach" 2>&1; then
        ok
    else
        bad "$a_stats: $a_con is not fk of the written file: $(cat "$T/ach")"
    fi
}

# frames_kept IN.bvh OUT.bvh FIRST LAST: every frame line outside
# FIRST..LAST is the same bytes in both files, and the hierarchy too.
frames_kept() {
    if cmp -s "$1" "$2"; then bad "$2 is $1: nothing was solved"; return; fi
    if awk -v first="$3" -v last="$4" '
        FNR == 1 { file++ }
        file == 1 { a[FNR] = $0; n = FNR; if (h == 0 && $0 ~ /^Frame Time:/) h = FNR; next }
        { b[FNR] = $0; m = FNR }
        END { if (m != n) { print "lines " m " vs " n; exit 1 }
              for (i = 1; i <= n; i++) { f = i - h
                  if (i <= h || f < first || f > last) { if (a[i] != b[i]) { print "line " i " (frame " f ") changed"; exit 1 } }
                  else if (a[i] != b[i]) changed++ }
              if (changed == 0) { print "no frame in " first "-" last " changed"; exit 1 } }' \
        "$1" "$2" >"$T/kept" 2>&1; then
        ok
    else
        bad "$2: $(cat "$T/kept")"
    fi
}

# The bundled sample as BVH, at the default precision and at 17 digits.
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/walk.bvh"
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/walk17.bvh" --precision 17
W="$T/walk.bvh"

# The left hand lifted on frames 100-150, its chain from the clavicle.
cat >"$T/lift.yaml" <<'EOF'
version: 1
constraints:
  - name: lift
    effector: lhand
    chain: lclavicle
    frames: "100-150"
    offset: [0, 1.5, 0]
EOF

# --- info ------------------------------------------------------------------
expect 0 "$AMCIK" info "$W"
has "$T/out" "^skeleton: $W (BVH hierarchy)$"
has "$T/out" "^bones: 31 (with the root), channels: 96$"
has "$T/out" "^frames: 360 (1 to 360), angles in degrees$"
has "$T/out" "^frame rate: 120 per second (Frame Time)$"
has "$T/out" "^limits: none (BVH has none)$"
cp "$T/out" "$T/info1"
expect 0 "$AMCIK" info -m "$W"
same_file "$T/out" "$T/info1"
expect 0 sh -c "'$AMCIK' info - <'$W'"
has "$T/out" "^frames: 360 (1 to 360)"
expect 2 "$AMCIK" info -s $SAMPLE -m "$W"
same_text "$T/err" "amcik: $W: a BVH file carries its skeleton: no ASF skeleton goes with it"

# --- fk: the BVH's joints, the same positions as the AMC's bones ------------
expect 0 "$AMCIK" fk -m "$T/walk17.bvh" --precision 17
cp "$T/out" "$T/fk-bvh.csv"
"$AMCIK" fk -s $SAMPLE -m $WALK --precision 17 >"$T/fk-amc.csv"
fk_close "$T/fk-bvh.csv" "$T/fk-amc.csv" 1e-9
[ "$(wc -l <"$T/fk-bvh.csv")" -eq 11161 ] && ok || bad "fk of the BVH: $(wc -l <"$T/fk-bvh.csv") lines"
expect 0 "$AMCIK" fk -m "$W" --bones lhand,rtoes --frames 10-12 --format json
has "$T/out" '"bones": \["rtoes", "lhand"\]'
expect 2 "$AMCIK" fk -m "$W" --units m
has "$T/err" "^amcik fk: --units m needs the ASF's length unit; a BVH file does not say its own"
expect 2 "$AMCIK" fk -m $WALK
same_text "$T/err" "amcik: $WALK: an AMC motion needs its ASF skeleton"
expect 2 "$AMCIK" fk -s $SAMPLE
has "$T/err" "^amcik fk: needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH clip)"

# --- cat: BVH in, BVH out, byte for byte -------------------------------------
expect 0 "$AMCIK" cat -m "$W" -o "$T/cat.bvh"
same_file "$T/cat.bvh" "$W"
expect 0 sh -c "'$AMCIK' cat -m - <'$W' >'$T/pipe.bvh'"
same_file "$T/pipe.bvh" "$W"
for f in tests/data/bvh/*.bvh; do
    "$AMCIK" cat -m "$f" >"$T/c.bvh" 2>"$T/err" && cmp -s "$T/c.bvh" "$f" && ok || bad "cat of $f is not its bytes"
done
expect 0 "$AMCIK" cat -m "$W" --precision 3 -o "$T/p3.bvh"
has "$T/p3.bvh" "^	OFFSET 0 0 0$"
has "$T/p3.bvh" "^Frames: 360$"
expect 0 "$AMCIK" info "$T/p3.bvh"
expect 2 "$AMCIK" cat -m "$W" -o "$T/x.amc"
has "$T/err" "^amcik cat: -o '$T/x.amc': cat writes the clip in its own format (BVH); amcik convert changes it"
absent "$T/x.amc"

# --- a truncated BVH clip: named, refused, or read with --allow-truncated ---
head -c $(($(wc -c <"$W") - 300)) "$W" >"$T/cut.bvh"
cut_line=$(wc -l <"$T/cut.bvh")
expect 3 "$AMCIK" info "$T/cut.bvh"
has "$T/err" "^amcik: $T/cut.bvh:$((cut_line + 1)):[0-9]*: file ends inside frame 360: truncated? (frame 360 has [0-9]* values but the hierarchy has 96 channels)$"
has "$T/err" "^amcik: hint: --allow-truncated reads the complete frames before it$"
for cmd in "info" "fk -m" "cat -m" "contacts -m" "convert -o $T/t.amc --skeleton-out $T/t.asf -m" \
    "edit --frames 1-10 -o $T/t.bvh -m" "check -c $T/lift.yaml -m" \
    "solve -c $T/lift.yaml -o $T/t.bvh -m" "report -o $T/t.html -m" "plot -o $T/plot -m"; do
    # shellcheck disable=SC2086
    "$AMCIK" $cmd "$T/cut.bvh" >"$T/out" 2>"$T/err"
    rc=$?
    if [ $rc -eq 3 ] && grep -q "file ends inside frame 360: truncated?" "$T/err"; then ok; else bad "$cmd on a cut BVH: exit $rc: $(head -n 1 "$T/err")"; fi
    # shellcheck disable=SC2086
    "$AMCIK" $cmd "$T/cut.bvh" --allow-truncated >"$T/out" 2>"$T/err"
    rc=$?
    if [ $rc -eq 0 ] && grep -q "warning: .*file ends inside frame 360: truncated; reading the 359 complete frames before it" "$T/err"; then
        ok
    else
        bad "$cmd --allow-truncated on a cut BVH: exit $rc: $(head -n 1 "$T/err")"
    fi
done
expect 0 "$AMCIK" cat -m "$T/cut.bvh" --allow-truncated -q -o "$T/uncut.bvh"
empty "$T/err"
has "$T/uncut.bvh" "^Frames: 359$"
expect 0 "$AMCIK" info "$T/uncut.bvh"
has "$T/out" "^frames: 359 (1 to 359)"
# A clean cut at a line end: the next frame is missing.
head -n -1 "$W" >"$T/cut2.bvh"
expect 3 "$AMCIK" fk -m "$T/cut2.bvh"
has "$T/err" "file ends inside frame 360: truncated? (file ends after 359 frames but 'Frames:' says 360)$"
expect 0 "$AMCIK" fk -m "$T/cut2.bvh" --allow-truncated -q --frames 359

# --- check, contacts, edit, convert, report, plot ---------------------------
expect 0 "$AMCIK" check -m "$W" -c configs/demo-walk.yaml
same_text "$T/out" "configs/demo-walk.yaml: ok, 6 constraints, frames within the motion"
expect 2 "$AMCIK" check -c configs/demo-walk.yaml
has "$T/err" "needs -s SKEL.asf (or -m CLIP.bvh) and -c SCRIPT.yaml"
expect 0 "$AMCIK" contacts -m "$T/walk17.bvh"
cut -d, -f1-4 "$T/out" >"$T/c-bvh"
"$AMCIK" contacts -s $SAMPLE -m $WALK | cut -d, -f1-4 >"$T/c-amc"
same_file "$T/c-bvh" "$T/c-amc"
[ "$(wc -l <"$T/c-bvh")" -gt 3 ] && ok || bad "contacts of the BVH: $(cat "$T/c-bvh")"
expect 0 "$AMCIK" edit -m "$W" --frames 101-200 -o "$T/e.bvh" -q
has "$T/e.bvh" "^Frames: 100$"
expect 0 "$AMCIK" fk -m "$T/e.bvh" --frames 1 --bones root
has "$T/out" "^1,root,"
expect 0 "$AMCIK" convert -m "$W" -o "$T/back.amc" --skeleton-out "$T/back.asf"
expect 0 "$AMCIK" report -m "$W" -o "$T/r.html"
has "$T/r.html" "<html"
expect 0 "$AMCIK" plot -m "$W" -o "$T/plot"
[ -s "$T/plot/feet-height.svg" ] && ok || bad "plot of the BVH drew no feet-height.svg"

# --- solve: BVH in, BVH out ---------------------------------------------------
expect 0 "$AMCIK" solve -m "$W" -c "$T/lift.yaml" -o "$T/s.bvh" --stats "$T/s.csv" -q
frames_kept "$W" "$T/s.bvh" 100 150
achieved_is_fk "$T/s.csv" lift lhand -m "$T/s.bvh"
expect 0 "$AMCIK" info "$T/s.bvh"
# Fewer digits: the settle step gives some lines more, and the BVH says so.
expect 0 "$AMCIK" solve -m "$W" -c "$T/lift.yaml" -o "$T/s3.bvh" --stats "$T/s3.csv" --precision 3 -q
frames_kept "$W" "$T/s3.bvh" 100 150
achieved_is_fk "$T/s3.csv" lift lhand -m "$T/s3.bvh"
awk -F, 'NR > 1 && $2 == "lift" && $12 == "converged" && $10 > 1e-4 { bad = 1 } END { exit bad }' "$T/s3.csv" &&
    ok || bad "a converged row of the --precision 3 solve is beyond the tolerance"
# The same bytes for the same input, with any thread count.
expect 0 "$AMCIK" solve -m "$W" -c "$T/lift.yaml" -o "$T/s1.bvh" -j 1 -q
same_file "$T/s1.bvh" "$T/s.bvh"
# AMC for a BVH clip is refused: the figures describe the file written.
expect 2 "$AMCIK" solve -m "$W" -c "$T/lift.yaml" -o "$T/s.amc"
has "$T/err" "^amcik solve: -o '$T/s.amc': the result is on the clip's skeleton, so it is written as BVH"
absent "$T/s.amc"
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/lift.yaml" -o "$T/s2.bvh"
has "$T/err" "so it is written as AMC"
absent "$T/s2.bvh"
expect 2 "$AMCIK" solve -m "$W" -c "$T/lift.yaml" --map auto
has "$T/err" "^amcik solve: --map needs a retarget"
expect 2 "$AMCIK" solve -m "$W" --to $SAMPLE --map parts
has "$T/err" "^amcik solve: --map must be auto or names, not 'parts'"
expect 0 "$AMCIK" solve -m "$W" -c "$T/lift.yaml" --report "$T/s.html" -o "$T/s4.bvh" -q
has "$T/s.html" "<html"

# --- retargeting across the formats -------------------------------------------
# A Mixamo-named copy of the sample's BVH skeleton (the same bones, renamed).
sed -e 's/ROOT root/ROOT mixamorig:Hips/' \
    -e 's/JOINT \([lr]\)hipjoint/JOINT mixamorig:\1HipJoint/' \
    -e 's/JOINT \([lr]\)femur/JOINT mixamorig:\1UpLeg/; s/JOINT \([lr]\)tibia/JOINT mixamorig:\1Leg/' \
    -e 's/JOINT \([lr]\)foot/JOINT mixamorig:\1Foot/; s/JOINT \([lr]\)toes/JOINT mixamorig:\1ToeBase/' \
    -e 's/JOINT lowerback/JOINT mixamorig:Spine/; s/JOINT upperback/JOINT mixamorig:Spine1/' \
    -e 's/JOINT thorax/JOINT mixamorig:Spine2/; s/JOINT lowerneck/JOINT mixamorig:Neck/' \
    -e 's/JOINT upperneck/JOINT mixamorig:Neck1/; s/JOINT head/JOINT mixamorig:Head/' \
    -e 's/JOINT \([lr]\)clavicle/JOINT mixamorig:\1Shoulder/; s/JOINT \([lr]\)humerus/JOINT mixamorig:\1Arm/' \
    -e 's/JOINT \([lr]\)radius/JOINT mixamorig:\1ForeArm/; s/JOINT \([lr]\)wrist/JOINT mixamorig:\1Wrist/' \
    -e 's/JOINT \([lr]\)hand/JOINT mixamorig:\1Hand/; s/JOINT \([lr]\)fingers/JOINT mixamorig:\1HandIndex1/' \
    -e 's/JOINT \([lr]\)thumb/JOINT mixamorig:\1HandThumb1/' \
    -e 's/mixamorig:l/mixamorig:Left/; s/mixamorig:r/mixamorig:Right/' "$T/walk17.bvh" >"$T/mixnames.bvh"
[ "$(grep -c 'mixamorig:' "$T/mixnames.bvh")" -eq 31 ] && ok || bad "the renamed skeleton has $(grep -c mixamorig: "$T/mixnames.bvh") Mixamo names"
expect 3 "$AMCIK" solve -m "$T/walk17.bvh" --to "$T/mixnames.bvh" -o "$T/x.bvh"
same_text "$T/err" "amcik: $T/mixnames.bvh: source bone 'lhipjoint' is not in the target skeleton (map it under retarget: map, or match the bones by body part with map: auto)"
absent "$T/x.bvh"
# BVH -> BVH by body part: the same bodies, so the hands land where the
# source's are, and the result is the rig's file with new frames.
expect 0 "$AMCIK" solve -m "$T/walk17.bvh" --to "$T/mixnames.bvh" --map auto -o "$T/bb.bvh" --stats "$T/bb.csv" -q
awk '/^MOTION/ { exit } { print }' "$T/mixnames.bvh" >"$T/h1"
awk '/^MOTION/ { exit } { print }' "$T/bb.bvh" >"$T/h2"
same_file "$T/h2" "$T/h1"
has "$T/bb.bvh" "^Frames: 360$"
achieved_is_fk "$T/bb.csv" follow-mixamorig:LeftHand mixamorig:LeftHand -m "$T/bb.bvh"
achieved_is_fk "$T/bb.csv" pin-mixamorig:RightToeBase mixamorig:RightToeBase -m "$T/bb.bvh"
"$AMCIK" fk -m "$T/bb.bvh" --bones mixamorig:LeftHand,mixamorig:RightHand >"$T/bbh.csv"
"$AMCIK" fk -m "$T/walk17.bvh" --bones lhand,rhand >"$T/wh.csv"
fk_close "$T/bbh.csv" "$T/wh.csv" 1e-4 's/mixamorig:LeftHand/lhand/; s/mixamorig:RightHand/rhand/'
# AMC -> the BVH rig: in the rig's layout, the figures the file's.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/mixnames.bvh" --map auto -o "$T/ab.bvh" --stats "$T/ab.csv" -q
awk '/^MOTION/ { exit } { print }' "$T/ab.bvh" >"$T/h3"
same_file "$T/h3" "$T/h1"
achieved_is_fk "$T/ab.csv" follow-mixamorig:RightFoot mixamorig:RightFoot -m "$T/ab.bvh"
# BVH -> ASF by names (the sample's own skeleton) and from the Mixamo names by body part.
expect 0 "$AMCIK" solve -m "$W" --to $SAMPLE -o "$T/ba.amc" --stats "$T/ba.csv" -q
head -n 1 "$T/ba.amc" >"$T/first"
same_text "$T/first" "# retargeted by amcik 0.1.0"
has "$T/ba.amc" "^:SAMPLES-PER-SECOND 120$"
achieved_is_fk "$T/ba.csv" follow-lhand lhand -s $SAMPLE -m "$T/ba.amc"
"$AMCIK" fk -s $SAMPLE -m "$T/ba.amc" --bones lhand,rhand >"$T/bah.csv"
fk_close "$T/bah.csv" "$T/wh.csv" 2e-4
expect 0 "$AMCIK" solve -m "$T/bb.bvh" --to $SAMPLE --map auto -o "$T/ma.amc" --stats "$T/ma.csv" -q
achieved_is_fk "$T/ma.csv" follow-rhand rhand -s $SAMPLE -m "$T/ma.amc"
# Onto a Mixamo rig of another topology (no hip joints, one neck bone, no
# wrists, three-bone fingers): the bones both have, the rest said.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to $MIX --map auto -o "$T/am.bvh" --stats "$T/am.csv"
has "$T/err" "^amcik: warning: $MIX: 3 source bones with channels match nothing in the target (their motion reaches it through their children's): 'upperneck', 'lwrist', 'rwrist'$"
has "$T/err" "^amcik: warning: $MIX: 8 target bones with channels match nothing in the source and keep their rest pose: 'mixamorig:LeftHandThumb2', 'mixamorig:LeftHandThumb3', 'mixamorig:LeftHandIndex2', 'mixamorig:LeftHandIndex3' and 4 more$"
has "$T/err" "^retarget onto $MIX, root scale 5.5"
awk '/^MOTION/ { exit } { print }' $MIX >"$T/h4"
awk '/^MOTION/ { exit } { print }' "$T/am.bvh" >"$T/h5"
same_file "$T/h5" "$T/h4"
has "$T/am.bvh" "^Frame Time: 0.008333333333333333$"
achieved_is_fk "$T/am.csv" pin-mixamorig:LeftToeBase mixamorig:LeftToeBase -m "$T/am.bvh"
achieved_is_fk "$T/am.csv" follow-mixamorig:RightHand mixamorig:RightHand -m "$T/am.bvh"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to $MIX --map auto -o "$T/am-q.bvh" -q
empty "$T/err"
same_file "$T/am-q.bvh" "$T/am.bvh"
# The same from a script's retarget: section, its paths relative to it.
cp $MIX "$T/rig.bvh"
printf 'version: 1\nretarget:\n  to: rig.bvh\n  map: auto\n' >"$T/rt.yaml"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/rt.yaml" -o "$T/am2.bvh" -q
same_file "$T/am2.bvh" "$T/am.bvh"
# A script's map entries before the matching by part, and an order turned round.
printf 'version: 1\nretarget:\n  to: rig.bvh\n  map: [auto, {lowerback: "mixamorig:Spine2"}]\n' >"$T/rt2.yaml"
expect 3 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/rt2.yaml" -o "$T/x.bvh"
same_text "$T/err" "amcik: $T/rt2.yaml:4:27: retarget map sends 'lowerback' to 'mixamorig:Spine2' and 'upperback' to 'mixamorig:Spine', which is above it in the target skeleton '$T/rig.bvh'"
absent "$T/x.bvh"
# And back: the Mixamo rig's clip onto the sample's ASF.
expect 0 "$AMCIK" solve -m $MIX --to $SAMPLE --map auto -o "$T/ma2.amc" --stats "$T/ma2.csv" -q
achieved_is_fk "$T/ma2.csv" follow-lfoot lfoot -s $SAMPLE -m "$T/ma2.amc"
expect 2 "$AMCIK" solve -m $MIX --to $SAMPLE --map auto -o "$T/x.bvh"
has "$T/err" "the result is on the target's skeleton, so it is written as AMC"
# A report of a retarget onto the rig reads the BVH result on its own skeleton.
expect 0 "$AMCIK" report -s $SAMPLE -m $WALK --compare "$T/am.bvh" --stats "$T/am.csv" -o "$T/am.html" -q
has "$T/am.html" "<html"

# --- real clips --------------------------------------------------------------
if [ -d "$DATA" ]; then
    n=0
    for dir in "$DATA"/*/; do
        asf=$(ls "$dir"*.asf | head -n 1)
        for amc in "$dir"*.amc; do
            name=$(basename "$amc" .amc)
            frames=$(grep -c '^[0-9][0-9]*[[:space:]]*$' "$amc")
            [ "$frames" -lt 20 ] && continue
            n=$((n + 1))
            b="$T/real-$name.bvh"
            "$AMCIK" convert -s "$asf" -m "$amc" -o "$b" --precision 17 2>"$T/err" || { bad "convert $amc"; continue; }
            expect 0 "$AMCIK" info "$b"
            has "$T/out" "^frames: $frames "
            "$AMCIK" fk -m "$b" --precision 17 >"$T/rb.csv"
            "$AMCIK" fk -s "$asf" -m "$amc" --precision 17 >"$T/ra.csv"
            fk_close "$T/rb.csv" "$T/ra.csv" 1e-9
            "$AMCIK" cat -m "$b" | cmp -s - "$b" && ok || bad "cat of $b is not its bytes"
            expect 0 "$AMCIK" contacts -m "$b" -o "$T/rc.csv"
            printf 'version: 1\nconstraints:\n  - name: lift\n    effector: lhand\n    chain: lclavicle\n    frames: "5-15"\n    offset: [0, 1, 0]\n' >"$T/rl.yaml"
            expect 0 "$AMCIK" solve -m "$b" -c "$T/rl.yaml" -o "$T/rs.bvh" --stats "$T/rs.csv" -q
            frames_kept "$b" "$T/rs.bvh" 5 15
            achieved_is_fk "$T/rs.csv" lift lhand -m "$T/rs.bvh"
        done
    done
    [ "$n" -ge 10 ] && ok || bad "only $n real clips"
else
    echo "cli-bvh2: real clips skipped: ../shared/mocap is absent"
fi

finish cli-bvh2
