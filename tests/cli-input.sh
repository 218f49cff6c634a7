#!/bin/sh
# cli-input.sh - what amcik does with input that is not what it expects:
# binary and endless streams, compressed files, truncated clips
# (--allow-truncated), files from other ASF/AMC writers (limits spellings,
# comments after values, byte order marks, :SAMPLES-PER-SECOND, a unit that
# disagrees), warnings for every line kept without being understood, the
# script's retarget: errors at LINE:COL, and very large skeletons and scripts.
. tests/lib.sh

# A memory bound for the binary-input runs, when the binary starts under one
# (an ASan build reserves terabytes of address space and does not).
if (ulimit -v 1048576 && "$AMCIK" --version) >/dev/null 2>&1; then
    limit="ulimit -v 1048576;"
else
    limit=""
    echo "cli-input: no ulimit -v for this binary (sanitizer build): exit codes and messages only"
fi
bounded() { sh -c "$limit exec \"\$@\"" bounded "$@"; }

# --- binary, endless and compressed input ---------------------------------
expect 3 bounded "$AMCIK" cat -s $SAMPLE -m /dev/zero
same_text "$T/err" "amcik: /dev/zero:1:1: unexpected NUL byte: not a text file"
expect 3 bounded "$AMCIK" cat -s /dev/zero -m $WALK
same_text "$T/err" "amcik: /dev/zero:1:1: unexpected NUL byte: not a text file"
bounded "$AMCIK" cat -s $SAMPLE -m - </dev/zero >"$T/out" 2>"$T/err"
[ $? -eq 3 ] && ok || bad "stdin from /dev/zero: not exit 3"
same_text "$T/err" "amcik: -:1:1: unexpected NUL byte: not a text file"
expect 3 bounded "$AMCIK" info $SAMPLE /dev/urandom
has "$T/err" "^amcik: /dev/urandom:"
gzip -c $WALK >"$T/walk.amc.gz"
expect 3 bounded "$AMCIK" cat -s $SAMPLE -m "$T/walk.amc.gz"
same_text "$T/err" "amcik: $T/walk.amc.gz: looks gzip-compressed, not text (decompress it first: gunzip -c $T/walk.amc.gz | amcik ... -)"
gunzip -c "$T/walk.amc.gz" | "$AMCIK" cat -s $SAMPLE -m - >"$T/out" 2>"$T/err"
same_file "$T/out" $WALK
gzip -c $SAMPLE >"$T/sample.asf.gz"
expect 3 "$AMCIK" info "$T/sample.asf.gz"
has "$T/err" "looks gzip-compressed, not text"
if command -v bzip2 >/dev/null 2>&1; then
    bzip2 -c $WALK >"$T/walk.amc.bz2"
    expect 3 "$AMCIK" cat -s $SAMPLE -m "$T/walk.amc.bz2"
    has "$T/err" "looks bzip2-compressed, not text (decompress it first: bunzip2 -c "
fi

# --- a truncated clip -----------------------------------------------------
# The first 3000 bytes of the walk: frames 1-5 whole, frame 6 cut in its
# root line.
head -c 3000 $WALK >"$T/cut.amc"
head -c "$(grep -b '^6$' $WALK | cut -d: -f1)" $WALK >"$T/cut-5.amc"
cut_err="amcik: $T/cut.amc:156:44: file ends inside frame 6: truncated? (bone 'root' has 5 values but its dof lists 6)
amcik: hint: --allow-truncated reads the complete frames before it"
cut_warn="amcik: warning: $T/cut.amc:156:44: file ends inside frame 6: truncated; reading the 5 complete frames before it"
printf 'version: 1\nconstraints:\n  - {name: r, effector: rhand, chain: rclavicle, offset: [0, 0.5, 0]}\n' >"$T/short.yaml"
for cmd in "cat -s $SAMPLE -m" "fk -s $SAMPLE -m" "check -s $SAMPLE -c $T/short.yaml -m" \
    "contacts -s $SAMPLE -m" "solve -s $SAMPLE -c $T/short.yaml -m" "info $SAMPLE"; do
    expect 3 "$AMCIK" $cmd "$T/cut.amc"
    same_text "$T/err" "$cut_err"
    expect 0 "$AMCIK" $cmd "$T/cut.amc" --allow-truncated
    grep '^amcik: warning: ' "$T/err" >"$T/err2"
    same_text "$T/err2" "$cut_warn"
done
expect 0 "$AMCIK" cat -s $SAMPLE -m "$T/cut.amc" --allow-truncated
same_file "$T/out" "$T/cut-5.amc"
expect 0 "$AMCIK" info $SAMPLE "$T/cut.amc" --allow-truncated
has "$T/out" '^frames: 5 (1 to 5), angles in degrees$'
expect 3 "$AMCIK" diff "$T/cut.amc" "$T/cut-5.amc" -s $SAMPLE
same_text "$T/err" "$cut_err"
expect 0 "$AMCIK" diff "$T/cut.amc" "$T/cut-5.amc" -s $SAMPLE --allow-truncated
has "$T/out" '^motions agree'
# A file cut exactly after a line: the last frame lacks bones.
head -n 160 $WALK >"$T/cut-line.amc"
expect 3 "$AMCIK" cat -s $SAMPLE -m "$T/cut-line.amc"
has "$T/err" "^amcik: $T/cut-line.amc:161:1: file ends inside frame 6: truncated? (no line for bone '"
expect 0 "$AMCIK" help cat
has "$T/out" '--allow-truncated  a motion cut inside a frame: read its complete frames'

# --- files from other writers ---------------------------------------------
# Limits glued to the keyword and to each other, comments after values, a
# byte order mark, a vendor keyword in a bone.
{
    printf '\357\273\277# hand-written\n:version 1.10 # the spec\n:name hand\n:namespace HAND\n:units\n'
    printf '  mass 1\n  length 1\n  angle deg # degrees\n:root\n  order TX TY TZ RX RY RZ\n'
    printf '  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    id 1\n'
    printf '    name thigh\n    direction 0 -1 0 # down\n    length 4 # cm\n    axis 0 0 0 XYZ\n'
    printf '    dof rx rz\n    limits(-160,20)(-70,70)\n    colour red\n  end\n'
    printf ':hierarchy\n  begin\n    root thigh\n  end\n'
} >"$T/hand.asf"
expect 0 "$AMCIK" info "$T/hand.asf"
has "$T/out" '^    thigh  dof rx rz  limits (-160 20) (-70 70)  length 4$'
same_text "$T/err" "amcik: warning: $T/hand.asf:23:5: unknown bone keyword 'colour' kept as it is"
expect 0 "$AMCIK" asf -s "$T/hand.asf" -o "$T/hand-out.asf" -q
has "$T/hand-out.asf" '^:namespace HAND$'
has "$T/hand-out.asf" '^            (-70 70)$'
# :namespace, in every CMU skeleton, is read in silence.
printf ':name n\n:namespace WALK\n:root\n:bonedata\n:hierarchy\n begin\n end\n' >"$T/ns.asf"
expect 0 "$AMCIK" info "$T/ns.asf"
empty "$T/err"
# An AMC with a byte order mark, comments after values and a frame rate.
{
    printf '\357\273\277#!OML:ASF hand.asf\n:FULLY-SPECIFIED\n:SAMPLES-PER-SECOND 60\n:DEGREES\n'
    printf '1 # first\nroot 0 1 2 3 4 5 # the root\nthigh 10 20\n2\nroot 0 1 2 3 4 5\nthigh 11 21 # end\n'
} >"$T/hand.amc"
expect 0 "$AMCIK" cat -s "$T/hand.asf" -m "$T/hand.amc"
same_file "$T/out" "$T/hand.amc"
grep -v "unknown bone keyword" "$T/err" >"$T/err2"
empty "$T/err2"
expect 0 "$AMCIK" info "$T/hand.asf" "$T/hand.amc"
has "$T/out" '^frame rate: 60 per second (:SAMPLES-PER-SECOND)$'
expect 0 "$AMCIK" info $SAMPLE $WALK
has "$T/out" "^frame rate: 120 per second (none given: CMU's)$"
# A unit that disagrees with the skeleton's.
sed 's/^:DEGREES$/:RADIANS/' "$T/hand.amc" >"$T/rad.amc"
expect 0 "$AMCIK" info "$T/hand.asf" "$T/rad.amc"
has "$T/err" "^amcik: warning: $T/rad.amc:4:1: ':RADIANS' disagrees with the skeleton's ':units angle deg': the motion's values are read as radians$"
has "$T/out" '^frames: 2 (1 to 2), angles in radians$'
# An unknown header keyword.
sed 's/^:FULLY-SPECIFIED$/:EXPORTED-BY vicon/' "$T/hand.amc" >"$T/vendor.amc"
expect 0 "$AMCIK" cat -s "$T/hand.asf" -m "$T/vendor.amc"
has "$T/err" "^amcik: warning: $T/vendor.amc:2:1: unknown keyword ':EXPORTED-BY' kept in the header$"

# --- the script's retarget: section, at LINE:COL -------------------------
R=tests/data/retarget
printf 'version: 1\nretarget:\n  to: %s/%s/biped.asf\n  map: {lfoot: nosuch}\n' "$PWD" $R >"$T/map.yaml"
expect 3 "$AMCIK" solve -s $R/biped.asf -m $R/walk-skate.amc -c "$T/map.yaml" -o "$T/r.amc"
same_text "$T/err" "amcik: $T/map.yaml:4:16: retarget map sends bone 'lfoot' to 'nosuch', which is not in the target skeleton '$PWD/$R/biped.asf'"
absent "$T/r.amc"
printf 'version: 1\nretarget:\n  to: %s/%s/biped.asf\n  follow: [lfoot, lfot]\n' "$PWD" $R >"$T/follow.yaml"
expect 3 "$AMCIK" solve -s $R/biped.asf -m $R/walk-skate.amc -c "$T/follow.yaml" -o "$T/r.amc"
same_text "$T/err" "amcik: $T/follow.yaml:4:19: bone 'lfot' is not in the skeleton (did you mean 'lfoot'?)"

# --- large inputs ---------------------------------------------------------
# A 65,535-bone chain: asf and info finish (each bone's work is once, not
# once per ancestor) and info's tree stays a line per bone.
awk 'BEGIN {
    print ":root\n   order TX TY TZ RX RY RZ\n:bonedata"
    for (i = 1; i <= 65534; i++)
        printf "  begin\n     name b%d\n     direction 0 -1 0\n     length 1\n     dof rx\n  end\n", i
    print ":hierarchy\n  begin\n    root b1"
    for (i = 1; i < 65534; i++) printf "    b%d b%d\n", i, i + 1
    print "  end"
}' >"$T/chain.asf"
expect 0 "$AMCIK" asf -s "$T/chain.asf" -o "$T/chain2.asf" --scale-legs 2
same_text "$T/err" "amcik asf: hip height 65534 -> 131068"
expect 0 "$AMCIK" info "$T/chain.asf"
size=$(wc -c <"$T/out")
[ "$size" -lt 8000000 ] && ok || bad "info of the chain wrote $size bytes"
has "$T/out" '^                                                                  \[depth 65534\] b65534  dof rx  length 1$'
# 80,000 keys with a repeat at the end.
awk 'BEGIN { print "version: 1"; for (i = 0; i < 80000; i++) printf "k%d: %d\n", i, i; print "k4711: 0" }' >"$T/keys.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/keys.yaml"
same_text "$T/err" "amcik: $T/keys.yaml:80002:1: duplicate key 'k4711' (first at line 4713)"

finish cli-input
