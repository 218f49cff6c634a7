#!/bin/sh
# cli-edit.sh - amcik edit through the binary: usage errors and their exact
# messages (frames outside the clip, a non-positive rate, an asymmetric
# skeleton, clips on different skeletons), untouched lines byte for byte,
# the summaries on stderr, 120 -> 60 -> 120 exact at the kept instants on
# every real clip (skipped, visibly, without ../shared/mocap), mirror twice
# and the mirrored toe path on a symmetric skeleton, a clip split and joined
# again, BVH in and out.
. tests/lib.sh
ED="$AMCIK edit"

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
frames_of() { grep -c '^[0-9][0-9]*[[:space:]]*$' "$1"; }

# ---- Usage ------------------------------------------------------------
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc"
same_text "$T/err" "amcik edit: nothing to do: give --frames, --fps, --mirror or --concat
Try 'amcik help edit' for more information."
expect 2 $ED -s $SAMPLE -o "$T/x.amc" --mirror
has "$T/err" "needs -m MOTION"
for v in 0 -30 abc 1e7 nan; do
    expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --fps $v
    same_text "$T/err" "amcik edit: --fps needs a number of frames per second greater than 0 and at most 1e+06, not '$v'
Try 'amcik help edit' for more information."
done
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --blend 5 --concat $WALK
same_text "$T/err" "amcik edit: --blend applies to the --concat before it
Try 'amcik help edit' for more information."
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --concat $WALK --blend 5 --blend 6
has "$T/err" "amcik edit: --blend is given twice for --concat 'motions/walk.amc'"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --concat $WALK --blend -1
has "$T/err" "amcik edit: --blend needs a number of frames from 0 to 999999999, not '-1'"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --fps 30 --keep-numbers
has "$T/err" "amcik edit: --keep-numbers applies to --frames"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --fps 30 --asymmetric
has "$T/err" "amcik edit: --asymmetric applies to --mirror"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --mirror --up w
has "$T/err" "amcik edit: --up must be x, y or z, not 'w'"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --frames 1-2 --fps 30 --from-fps 0
has "$T/err" "amcik edit: --from-fps needs a number of frames per second greater than 0"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --mirror --map lfemur=rfemr
same_text "$T/err" "amcik edit: --map: no bone 'rfemr' (did you mean 'rfemur'?)
Try 'amcik help edit' for more information."
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --mirrror
has "$T/err" "unknown option '--mirrror' (did you mean '--mirror'?)"
expect 0 "$AMCIK" help edit
has "$T/out" "Usage: amcik edit"

# Frame selections outside the clip (exit 2, nothing written).
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --frames 1-5000
same_text "$T/err" "amcik edit: --frames: frames 1-5000 are outside the motion (frames 1-360)
Try 'amcik help edit' for more information."
absent "$T/x.amc"
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --frames 0
has "$T/err" "amcik edit: --frames: frame 0 is outside the motion (frames 1-360)"
# ... also after an earlier operation renumbered the clip.
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --frames 101-200 --frames 101
has "$T/err" "amcik edit: --frames: frame 101 is outside the motion (frames 1-100)"
absent "$T/x.amc"

# ---- --frames: lines byte for byte ---------------------------------------
expect 0 $ED -s $TINY -m $TINYM -o "$T/t.amc" --frames 2-3 --keep-numbers
same_text "$T/err" "amcik edit: --frames 2-3: kept 2 of 3 frames, numbered 2-3"
{ sed -n '1,/^1$/p' $TINYM | sed '$d'; sed -n '/^2$/,$p' $TINYM; } >"$T/want.amc"
same_file "$T/t.amc" "$T/want.amc"
# Renumbered: only the number lines differ.
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/w.amc" --frames 101-200 -q
empty "$T/err"
sed -n '/^101$/,/^201$/p' $WALK | sed '$d' | grep -v '^[0-9]*$' >"$T/want"
grep -v '^[0-9]*$' "$T/w.amc" | sed '1,/^:DEGREES/d' >"$T/got"
same_file "$T/got" "$T/want"
[ "$(frames_of "$T/w.amc")" = 100 ] && ok || bad "w.amc has $(frames_of "$T/w.amc") frames"
has "$T/w.amc" "^1$"
has "$T/w.amc" "^100$"
not_has "$T/w.amc" "^101$"
# A selection written in any order keeps the clip's order, each frame once.
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/o.amc" --frames 5,1-3,2 --keep-numbers -q
{ grep '^[0-9]*$' "$T/o.amc" | tr '\n' ' '; echo; } >"$T/o.nums"
same_text "$T/o.nums" "1 2 3 5 "
# stdin and stdout.
expect 0 sh -c "$ED -s $TINY -m - --frames 2-3 --keep-numbers -q <$TINYM >'$T/pipe.amc'"
same_file "$T/pipe.amc" "$T/want.amc"

# ---- --fps ----------------------------------------------------------------
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/w30.amc" --fps 30
same_text "$T/err" "amcik edit: --fps 30: 360 frames at 120 fps -> 90 at 30 fps (90 at source instants, 0 interpolated)"
has "$T/w30.amc" "^:SAMPLES-PER-SECOND 30$"
[ "$(frames_of "$T/w30.amc")" = 90 ] && ok || bad "w30.amc has $(frames_of "$T/w30.amc") frames"
# Its stated rate wins; --from-fps may only agree with it.
expect 0 $ED -s $SAMPLE -m "$T/w30.amc" -o "$T/w120.amc" --fps 120 --from-fps 30
has "$T/err" "amcik edit: --fps 120: 90 frames at 30 fps -> 357 at 120 fps (90 at source instants, 267 interpolated); largest residual of the bones with fewer than three rotation channels"
has "$T/w120.amc" "^:SAMPLES-PER-SECOND 120$"
not_has "$T/w120.amc" "SAMPLES-PER-SECOND 30"
expect 2 $ED -s $SAMPLE -m "$T/w30.amc" -o "$T/x.amc" --fps 120 --from-fps 60
same_text "$T/err" "amcik edit: --from-fps 60 contradicts the clip's own rate of 30 frames per second
Try 'amcik help edit' for more information."
# Without a stated rate, --from-fps says it.
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/f.amc" --fps 30 --from-fps 60 -q
[ "$(frames_of "$T/f.amc")" = 180 ] && ok || bad "f.amc has $(frames_of "$T/f.amc") frames"
# Every fourth frame of the 120 fps clip comes back byte for byte.
sed -n '/^1$/,$p' $WALK | awk '/^[0-9]+$/ { f = $1; keep = (f - 1) % 4 == 0; if (keep) print (f - 1) / 4 + 1; next } keep' >"$T/want"
sed -n '/^1$/,$p' "$T/w30.amc" >"$T/got"
same_file "$T/got" "$T/want"
# A malformed rate in the header is an error of the file.
{ echo ':FULLY-SPECIFIED'; echo ':SAMPLES-PER-SECOND fast'; sed -n '/^1$/,$p' $TINYM; } >"$T/bad.amc"
expect 3 $ED -s $TINY -m "$T/bad.amc" -o "$T/x.amc" --fps 30
same_text "$T/err" "amcik: $T/bad.amc:2:21: expected a positive frame rate, found 'fast'"

# 120 -> 60 -> 120: every other frame exactly, on the sample and every real clip.
exact_60() {
    $ED -s "$1" -m "$2" -o "$T/h.amc" --fps 60 --precision 17 -q 2>"$T/err" &&
        $ED -s "$1" -m "$T/h.amc" -o "$T/h2.amc" --fps 120 --precision 17 -q 2>>"$T/err" &&
        "$AMCIK" fk -s "$1" -m "$2" --precision 17 >"$T/a.csv" 2>>"$T/err" &&
        "$AMCIK" fk -s "$1" -m "$T/h2.amc" --precision 17 >"$T/b.csv" 2>>"$T/err"
    if [ $? -ne 0 ]; then bad "120 -> 60 -> 120 of $2: $(head -n 1 "$T/err")"; return; fi
    last=$(tail -n 1 "$T/b.csv" | cut -d, -f1)
    awk -F, -v last="$last" 'NR > 1 && $1 % 2 == 1 && $1 <= last' "$T/a.csv" >"$T/a1"
    awk -F, 'NR > 1 && $1 % 2 == 1' "$T/b.csv" >"$T/b1"
    if [ -s "$T/a1" ] && cmp -s "$T/a1" "$T/b1"; then ok; else bad "120 -> 60 -> 120 of $2: kept frames differ"; fi
}
exact_60 $SAMPLE $WALK
if [ -d "$DATA" ]; then
    for dir in "$DATA"/*/; do
        asf=$(ls "$dir"*.asf | head -n 1)
        for amc in "$dir"*.amc; do
            exact_60 "$asf" "$amc"
        done
    done
else
    echo "cli-edit: real-clip resampling skipped: ../shared/mocap is absent"
fi

# ---- --mirror ----------------------------------------------------------------
# The sample's limits are CMU's, which do not mirror: refused (exit 3), or
# mirrored with --asymmetric, saying what was accepted.
expect 3 $ED -s $SAMPLE -m $WALK -o "$T/m.amc" --mirror
same_text "$T/err" "amcik: motions/sample.asf: skeleton is not symmetric: the limits of 'lhumerus' rx (-60 90) and 'rhumerus' rx (-90 60) are not mirror images: mirrored, 'lhumerus' rx is (-60 90)"
absent "$T/m.amc"
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/m.amc" --mirror --asymmetric
same_text "$T/err" "amcik edit: --mirror: 12 pairs swapped across the plane x = 0; asymmetry accepted: limits 180 ('lwrist'/'rwrist')"
# Made symmetric (the right humerus and wrist limits mirrored), it mirrors as is.
awk '/name rhumerus/ { b = 1 } /name rwrist/ { b = 2 } /^ *end/ { b = 0 }
     b == 1 && /limits/ { sub(/\(-90.0 60.0\)/, "(-60.0 90.0)") }
     b == 2 && /limits/ { sub(/\(-180.0 0.0\)/, "(0.0 180.0)") } { print }' $SAMPLE >"$T/sym.asf"
expect 0 $ED -s "$T/sym.asf" -m $WALK -o "$T/m1.amc" --mirror --precision 17
same_text "$T/err" "amcik edit: --mirror: 12 pairs swapped across the plane x = 0"
expect 0 $ED -s "$T/sym.asf" -m "$T/m1.amc" -o "$T/m2.amc" --mirror --precision 17 -q
# Twice: the input again, in FK to 1e-9 (here exactly).
"$AMCIK" fk -s "$T/sym.asf" -m $WALK --precision 17 >"$T/fa.csv"
"$AMCIK" fk -s "$T/sym.asf" -m "$T/m2.amc" --precision 17 >"$T/fb.csv"
fk_close "$T/fa.csv" "$T/fb.csv" 1e-9
# Twice in one run is the same file.
expect 0 $ED -s "$T/sym.asf" -m $WALK -o "$T/m3.amc" --mirror --mirror --precision 17 -q
same_file "$T/m3.amc" "$T/m2.amc"
# The mirrored left toe walks the source's right toe path reflected (x -> -x).
"$AMCIK" fk -s "$T/sym.asf" -m "$T/m1.amc" --bones ltoes --precision 17 | sed 's/,ltoes,/,toes,/' >"$T/lt.csv"
"$AMCIK" fk -s "$T/sym.asf" -m $WALK --bones rtoes --precision 17 |
    awk -F, -v OFS=, 'NR == 1 { print; next } { $2 = "toes"; $3 = substr($3, 1, 1) == "-" ? substr($3, 2) : "-" $3; print }' >"$T/rt.csv"
fk_close "$T/lt.csv" "$T/rt.csv" 1e-9
# Lines that come out the same are kept byte for byte: the sample's jump is
# symmetric but for its wrists (ry -10 on both sides, which mirror to 10).
expect 0 $ED -s "$T/sym.asf" -m motions/jump.amc -o "$T/jm.amc" --mirror -q
diff motions/jump.amc "$T/jm.amc" | grep '^[<>]' | grep -v '^[<>] [lr]wrist ' >"$T/jd"
empty "$T/jd"
has "$T/jm.amc" "^rwrist 10$"
# --map: pairs by hand, inline or from a file.
printf '# pairs\nlfemur rfemur\n\nltibia=rtibia\n' >"$T/map.txt"
expect 0 $ED -s "$T/sym.asf" -m $WALK -o "$T/m4.amc" --mirror --map "$T/map.txt" --precision 17 -q
same_file "$T/m4.amc" "$T/m1.amc"
expect 2 $ED -s "$T/sym.asf" -m $WALK -o "$T/x.amc" --mirror --map lfemur=rfemur,rfemur=ltibia
has "$T/err" "amcik edit: --map: 'rfemur' is paired twice"
printf 'lfemur rfemur\n\n# a comment\nlfemur rfemur extra\n' >"$T/map2.txt"
expect 2 $ED -s "$T/sym.asf" -m $WALK -o "$T/x.amc" --mirror --map "$T/map2.txt"
has "$T/err" "amcik edit: --map: $T/map2.txt:4: expected a pair 'left=right', found 'lfemur rfemur extra'"
# Pairing bones that are not images is an asymmetry like any other.
expect 3 $ED -s "$T/sym.asf" -m $WALK -o "$T/x.amc" --mirror --map lfemur=rtibia
same_text "$T/err" "amcik: $T/sym.asf: skeleton is not symmetric: 'lfemur' and 'rtibia' hang from 'lhipjoint' and 'rfemur', which are not mirror images"
if [ -d "$DATA" ]; then
    expect 3 $ED -s "$DATA/subject-a/skeleton.asf" -m "$DATA/subject-a/walk.amc" -o "$T/x.amc" --mirror
    same_text "$T/err" "amcik: $DATA/subject-a/skeleton.asf: skeleton is not symmetric: 'lhipjoint' and 'rhipjoint' differ in length by 0.0504 (2.47672 and 2.42632)"
    expect 0 $ED -s "$DATA/subject-a/skeleton.asf" -m "$DATA/subject-a/walk.amc" -o "$T/x.amc" --mirror --asymmetric
    has "$T/err" "asymmetry accepted: .*lengths 29.2% ('lfingers'/'rfingers')"
else
    echo "cli-edit: real-skeleton mirror skipped: ../shared/mocap is absent"
fi

# ---- --concat ----------------------------------------------------------------
# Split with an overlap of 10 frames and joined with a blend of 10: the clip.
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/a.amc" --frames 1-190 -q
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/b.amc" --frames 181-360 -q
expect 0 $ED -s $SAMPLE -m "$T/a.amc" -o "$T/j.amc" --concat "$T/b.amc" --blend 10 --precision 17
has "$T/err" "^amcik edit: --concat $T/b.amc: 190 + 180 frames, 10 blended -> 360; its frame 11 turned "
# (the residual is rounding, 1e-14 deg: which blended frame holds the
# largest is noise, that it is one of them is not)
has "$T/err" "; largest residual of the blended bones with fewer than three rotation channels .* deg ('ltibia', frame 18[1-9])$"
"$AMCIK" fk -s $SAMPLE -m $WALK --precision 17 >"$T/fa.csv"
"$AMCIK" fk -s $SAMPLE -m "$T/j.amc" --precision 17 >"$T/fb.csv"
fk_close "$T/fa.csv" "$T/fb.csv" 1e-9
# Lines below the root of the second clip are its own, byte for byte.
sed -n '/^200$/,/^201$/p' $WALK | grep -v '^root\|^[0-9]*$' >"$T/want"
sed -n '/^200$/,/^201$/p' "$T/j.amc" | grep -v '^root\|^[0-9]*$' >"$T/got"
same_file "$T/got" "$T/want"
# Without a blend the second clip's first frame stands where the first
# clip's last frame stands on the floor (x and z), at its own height.
expect 0 $ED -s $SAMPLE -m "$T/a.amc" -o "$T/j0.amc" --concat "$T/b.amc" --precision 17
has "$T/err" "^amcik edit: --concat $T/b.amc: 190 + 180 frames -> 370; its frame 1 turned .* deg about y, its root moved by (.*)$"
"$AMCIK" fk -s $SAMPLE -m "$T/j0.amc" --bones root --frames 190-191 --precision 17 >"$T/j0.csv"
"$AMCIK" fk -s $SAMPLE -m $WALK --bones root --frames 181 --precision 17 >"$T/w181.csv"
awk -F, 'NR == 2 { x = $3; z = $5 } NR == 3 { d = (x - $3) ^ 2 + (z - $5) ^ 2; exit d > 1e-18 }' "$T/j0.csv" && ok || bad "the join moved on the floor: $(cat "$T/j0.csv")"
[ "$(sed -n 3p "$T/j0.csv" | cut -d, -f4)" = "$(sed -n 2p "$T/w181.csv" | cut -d, -f4)" ] && ok || bad "the join changed the height"
# Clips on different skeletons (exit 3).
sed 's/^     length 7.4$/     length 7.5/' $SAMPLE >"$T/other.asf"
expect 3 $ED -s $SAMPLE -m $WALK -o "$T/ds.amc" --concat $WALK --concat-skeleton "$T/other.asf"
same_text "$T/err" "amcik: $T/other.asf: 'motions/walk.amc' is on another skeleton than 'motions/walk.amc': bone 'lfemur' has length 7.4 in the first and 7.5 in the second"
absent "$T/ds.amc"
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/x.amc" --concat $WALK --concat-skeleton $SAMPLE -q
[ "$(frames_of "$T/x.amc")" = 720 ] && ok || bad "x.amc has $(frames_of "$T/x.amc") frames"
expect 3 $ED -s $SAMPLE -m $WALK -o "$T/y.amc" --concat $TINYM
same_text "$T/err" "amcik: tests/data/tiny.amc:6:1: bone 'leg' is not in the skeleton"
absent "$T/y.amc"
expect 2 $ED -s $SAMPLE -m "$T/a.amc" -o "$T/y.amc" --concat "$T/b.amc" --blend 200
same_text "$T/err" "amcik edit: --concat '$T/b.amc': a blend of 200 frames is longer than the clips (190 and 180 frames)
Try 'amcik help edit' for more information."
# Clips at different rates are refused until one is resampled.
expect 2 $ED -s $SAMPLE -m $WALK -o "$T/y.amc" --concat "$T/w30.amc"
has "$T/err" "amcik edit: --concat '$T/w30.amc' is at 30 frames per second and the clip at 120: resample one of them first"
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/y.amc" --fps 30 --concat "$T/w30.amc" -q
[ "$(frames_of "$T/y.amc")" = 180 ] && ok || bad "y.amc has $(frames_of "$T/y.amc") frames"

# ---- BVH in, BVH out --------------------------------------------------------
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/w.bvh"
expect 0 $ED -m "$T/w.bvh" -o "$T/w50.bvh" --frames 1-50 -q
has "$T/w50.bvh" "^Frames: 50$"
sed -n '/^Frame Time/,$p' "$T/w.bvh" | sed -n '2,51p' >"$T/want"
sed -n '/^Frame Time/,$p' "$T/w50.bvh" | sed '1d' >"$T/got"
same_file "$T/got" "$T/want"
sed -n '1,/^Frames:/p' "$T/w.bvh" | sed '$d' >"$T/want"
sed -n '1,/^Frames:/p' "$T/w50.bvh" | sed '$d' >"$T/got"
same_file "$T/got" "$T/want"
expect 0 $ED -m "$T/w.bvh" -o "$T/w30.bvh" --fps 30 -q
has "$T/w30.bvh" "^Frame Time: 0.03333333333333333"
has "$T/w30.bvh" "^Frames: 90$"
expect 2 $ED -m "$T/w.bvh" -o "$T/x.bvh" --frames 1-50 --keep-numbers
has "$T/err" "amcik edit: --keep-numbers has no effect on BVH output"
expect 2 $ED -m "$T/w.bvh" -o "$T/x.amc" --frames 1-50
has "$T/err" "amcik edit: an AMC output of a BVH clip needs an ASF skeleton"
# BVH has no limits: the sample's BVH is symmetric; mirrored twice it is itself.
expect 0 $ED -m "$T/w.bvh" -o "$T/wm.bvh" --mirror --mirror --precision 17
has "$T/err" "amcik edit: --mirror: 12 pairs swapped across the plane x = 0"
expect 0 "$AMCIK" convert -m "$T/w.bvh" -o "$T/c1.amc" --skeleton-out "$T/c1.asf" --precision 17
expect 0 "$AMCIK" convert -m "$T/wm.bvh" -o "$T/c2.amc" --skeleton-out "$T/c2.asf" --precision 17
"$AMCIK" fk -s "$T/c1.asf" -m "$T/c1.amc" --precision 17 >"$T/fa.csv"
"$AMCIK" fk -s "$T/c2.asf" -m "$T/c2.amc" --precision 17 >"$T/fb.csv"
fk_close "$T/fa.csv" "$T/fb.csv" 1e-9
# An AMC clip written as BVH after editing, at the rate its header states.
expect 0 $ED -s $SAMPLE -m $WALK -o "$T/e.bvh" --frames 1-20 -q
has "$T/e.bvh" "^Frames: 20$"
has "$T/e.bvh" "^Frame Time: 0.008333333333333333$"
expect 0 $ED -s $SAMPLE -m "$T/w30.amc" -o "$T/e30.bvh" --frames 1-20 -q
has "$T/e30.bvh" "^Frame Time: 0.03333333333333333$"
# Concatenated BVH clips on different skeletons.
expect 0 "$AMCIK" convert -s "$T/other.asf" -m $WALK -o "$T/o.bvh"
expect 3 $ED -m "$T/w.bvh" -o "$T/x.bvh" --concat "$T/o.bvh"
has "$T/err" "amcik: $T/o.bvh: '$T/o.bvh' is on another skeleton than '$T/w.bvh': bone 'lfemur' has"
expect 0 $ED -m "$T/w.bvh" -o "$T/x.bvh" --concat "$T/w.bvh" -q
has "$T/x.bvh" "^Frames: 720$"
ls -a "$T" | grep -q '^\.x\.' && bad "a temporary output was left behind"

finish cli-edit
