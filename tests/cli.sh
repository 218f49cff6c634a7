#!/bin/sh
# cli.sh - end-to-end tests of the amcik command line, in the style of jq's
# shtest: exit statuses, exact messages on stderr, exact output bytes,
# atomic outputs, stdin/stdout, and the malformed-input corpus through the
# binary.  Run from the top of the tree with AMCIK=path/to/amcik.
. tests/lib.sh

# --- global options -----------------------------------------------------
expect 0 "$AMCIK" --version
has "$T/out" '^amcik [0-9]'
expect 0 "$AMCIK" --help
has "$T/out" '^Commands:'
for c in info fk cat check solve diff; do has "$T/out" "^  $c "; done
expect 2 "$AMCIK"
has "$T/err" 'Usage: amcik'
expect 2 "$AMCIK" frobnicate
same_text "$T/err" "amcik: unknown command 'frobnicate'; see 'amcik --help'"
expect 0 "$AMCIK" help fk
has "$T/out" '^Usage: amcik fk'
expect 0 "$AMCIK" fk --help
has "$T/out" 'frame,bone,x,y,z'
expect 2 "$AMCIK" help nosuch

# --- usage errors -------------------------------------------------------
expect 2 "$AMCIK" fk -s $TINY
same_text "$T/err" "amcik fk: needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH clip)
Try 'amcik help fk' for more information."
expect 2 "$AMCIK" fk -s $TINY -m $TINYM --bogus
has "$T/err" "^amcik fk: unknown option '--bogus'"
expect 2 "$AMCIK" fk -s $TINY -m $TINYM --precision 0
has "$T/err" "option '--precision' needs an integer from 1 to 17, not '0'"
expect 2 "$AMCIK" fk -s $TINY -m $TINYM --format xml
has "$T/err" "--format must be csv or json, not 'xml'"
expect 2 "$AMCIK" fk -s $TINY -m $TINYM --bones lag
same_text "$T/err" "amcik fk: --bones: no bone 'lag' (did you mean 'leg'?)
Try 'amcik help fk' for more information."
expect 2 "$AMCIK" fk -s $TINY -m $TINYM --frames 5-1
has "$T/err" "^amcik fk: --frames: "
expect 2 "$AMCIK" cat -s $TINY -m $TINYM extra
has "$T/err" "unexpected argument 'extra'"
expect 2 "$AMCIK" solve -s $TINY -m $TINYM
has "$T/err" "needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH clip) and -c SCRIPT.yaml"
expect 2 "$AMCIK" diff $TINYM
has "$T/err" "needs two motions"

# --- info ------------------------------------------------------------------
expect 0 "$AMCIK" info $TINY $TINYM
has "$T/out" '^bones: 4 (with the root), channels: 11$'
has "$T/out" '^        foot  dof rx rz  limits (-45 90) (-70 20)  length 2.25$'
has "$T/out" '^frames: 3 (1 to 3), angles in degrees$'
has "$T/out" '^outside the ASF limits: none$'
expect 0 "$AMCIK" info $SAMPLE $WALK
has "$T/out" '^bones: 31 (with the root), channels: 62$'

# --- cat: byte-exact identity, stdin/stdout, atomic outputs ----------------
expect 0 "$AMCIK" cat -s $TINY -m $TINYM
same_file "$T/out" $TINYM
expect 0 sh -c "cat $TINYM | '$AMCIK' cat -s $TINY -m - > '$T/piped'"
same_file "$T/piped" $TINYM
expect 0 "$AMCIK" cat -s $TINY -m $TINYM -o "$T/copy.amc"
same_file "$T/copy.amc" $TINYM
empty "$T/out"
# A failing run leaves an existing output as it was and no temporary file.
echo "keep me" >"$T/keep.amc"
expect 3 "$AMCIK" cat -s $TINY -m tests/data/bad/amc-frame-order.amc -o "$T/keep.amc"
same_text "$T/keep.amc" "keep me"
absent "$T/.keep.amc."*
# Writing over an input is refused.
cp $TINYM "$T/in.amc"
expect 2 "$AMCIK" cat -s $TINY -m "$T/in.amc" -o "$T/in.amc"
has "$T/err" "refusing to write over the input"
same_file "$T/in.amc" $TINYM
# Devices are written in place, never renamed over.
expect 0 "$AMCIK" cat -s $TINY -m $TINYM -o /dev/null
if [ -c /dev/null ]; then ok; else bad "/dev/null is no longer a character device"; fi
# I/O errors: exit 4.
expect 4 "$AMCIK" cat -s $TINY -m "$T/no-such.amc"
has "$T/err" "^amcik: $T/no-such.amc: cannot open: No such file or directory$"
expect 4 "$AMCIK" cat -s $TINY -m $TINYM -o "$T/no/such/dir/out.amc"
has "$T/err" '^amcik: .*cannot create output'
if [ "$(id -u)" -ne 0 ]; then
    mkdir "$T/ro" && chmod 555 "$T/ro"
    expect 4 "$AMCIK" cat -s $TINY -m $TINYM -o "$T/ro/out.amc"
fi
if [ -w /dev/full ]; then
    expect 4 "$AMCIK" cat -s $TINY -m $TINYM -o /dev/full
fi
# --precision re-formats every line (source order and line ends kept).
expect 0 "$AMCIK" cat -s $TINY -m $TINYM --precision 3
same_text "$T/out" "#!OML:ASF tiny.asf
:FULLY-SPECIFIED
:DEGREES
1
root 1 2 3 4 5 6
leg 10 20 30
foot -6.12e-15 5
2
foot 7 8
root 1.5 2.5 3.5 4.5 5.5 6.5
leg 11 21 -31
3
root 0 0.25 100 -4 5.5 6
leg 12 22.5 32
foot 9 10"

# --- fk --------------------------------------------------------------------
expect 0 "$AMCIK" fk -s $TINY -m $TINYM --frames 1 --bones root,hip
same_text "$T/out" "frame,bone,x,y,z
1,root,1,2,3
1,hip,2.486106159,2.156196051,2.869266386"
expect 0 "$AMCIK" fk -s $TINY -m $TINYM --frames 2-3 --bones root --format json
same_text "$T/out" '{"units": "file", "bones": ["root"], "frames": [
  {"frame": 2, "positions": [[1.5, 2.5, 3.5]]},
  {"frame": 3, "positions": [[0, 0.25, 100]]}
]}'
expect 0 "$AMCIK" fk -s $TINY -m $TINYM --frames 1 --bones root --units cm
same_text "$T/out" "frame,bone,x,y,z
1,root,5.644444444,11.28888889,16.93333333"
expect 2 "$AMCIK" fk -s $TINY -m $TINYM --frames 2-5
same_text "$T/err" "amcik fk: --frames: frames 2-5 are outside the motion (frames 1-3)
Try 'amcik help fk' for more information."
expect 0 "$AMCIK" fk -s $TINY -m $TINYM
rows=$(wc -l <"$T/out")
[ "$rows" -eq 13 ] && ok || bad "fk printed $rows lines, expected 13"

# --- the malformed-input corpus through the binary -------------------------
# Every broken file: exit 3, the exact message, nothing written.
tab=$(printf '\t')
grep -v '^#' tests/data/bad/EXPECTED | while IFS="$tab" read -r file skel msg; do
    out="$T/corpus-out"
    rm -f "$out"
    case "$file" in
    *.asf) "$AMCIK" info "tests/data/bad/$file" >/dev/null 2>"$T/err"; code=$? ;;
    *) "$AMCIK" cat -s "$skel" -m "tests/data/bad/$file" -o "$out" >/dev/null 2>"$T/err"; code=$? ;;
    esac
    first=$(grep -v '^amcik: warning' "$T/err" | head -n 1)
    if [ "$code" -ne 3 ]; then echo "FAIL: $file exit $code" >&2; echo x >>"$T/corpus-fail"
    elif [ "$first" != "amcik: $msg" ]; then echo "FAIL: $file: '$first' != 'amcik: $msg'" >&2; echo x >>"$T/corpus-fail"
    elif [ -e "$out" ]; then echo "FAIL: $file left an output" >&2; echo x >>"$T/corpus-fail"
    else echo x >>"$T/corpus-pass"; fi
done
n_ok=$(cat "$T/corpus-pass" 2>/dev/null | wc -l)
n_bad=$(cat "$T/corpus-fail" 2>/dev/null | wc -l)
pass=$((pass + n_ok))
fail=$((fail + n_bad))
[ "$n_ok" -ge 30 ] && ok || bad "only $n_ok corpus files passed"

# --- check, solve and diff on the bundled sample -----------------------------
if [ -f $SAMPLE ] && [ -f $WALK ]; then
    for f in tests/data/scripts/bad-*.yaml; do
        want=$(sed -n '1s/^# error: //p' "$f")
        [ -n "$want" ] || continue
        expect 3 "$AMCIK" check -s $SAMPLE -c "$f"
        same_text "$T/err" "amcik: $f:$want"
    done
    for f in configs/*.yaml; do
        case "$f" in *retarget*) continue ;; esac
        expect 0 "$AMCIK" check -s $SAMPLE -c "$f" -m $WALK
        has "$T/out" ': ok, '
    done
    # An empty constraints list reproduces the input exactly.
    printf 'version: 1\nconstraints: []\n' >"$T/empty.yaml"
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/empty.yaml" -o "$T/same.amc" --quiet
    same_file "$T/same.amc" $WALK
    empty "$T/err"
    # A real solve: outputs, statistics header, summary, thread independence.
    C=configs/plant-feet-lift-hands.yaml
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o "$T/s1.amc" --stats "$T/s1.csv" \
        --summary "$T/s1.json" --threads 1
    has "$T/err" 'frames,* *[0-9]* solved'
    head -n 1 "$T/s1.csv" >"$T/header"
    same_text "$T/header" "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,error_before,error_after,iterations,status,at_limits,max_delta_deg,orientation_error_before_deg,orientation_error_after_deg"
    for key in frames frames_solved wall_seconds frames_per_second max_extra_jump_deg constraints \
        error_mean error_rms error_p95 error_max iterations_mean iterations_max worst_frame converged unreachable; do
        has "$T/s1.json" "\"$key\""
    done
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o "$T/s2.amc" --stats "$T/s2.csv" --threads 2 --quiet
    same_file "$T/s1.amc" "$T/s2.amc"
    same_file "$T/s1.csv" "$T/s2.csv"
    empty "$T/err"
    expect 0 sh -c "cat $WALK | '$AMCIK' solve -s $SAMPLE -m - -c $C --threads 3 --quiet > '$T/s3.amc'"
    same_file "$T/s1.amc" "$T/s3.amc"
    expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C --stats - --summary -
    same_text "$T/err" "amcik solve: '-' (standard output) is given for both -o (default) and --stats
Try 'amcik help solve' for more information."
    # --strict: an unreachable target fails with 5.
    printf 'version: 1\nconstraints:\n  - {name: far, effector: lhand, chain: lclavicle, position: [0, 500, 0], frames: "1-3"}\n' >"$T/far.yaml"
    expect 5 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/far.yaml" -o "$T/far.amc" --strict --quiet
    has "$T/err" 'did not converge (--strict)'
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/far.yaml" -o "$T/far.amc" --quiet
    # Frames without an active constraint are unchanged byte for byte.
    expect 1 "$AMCIK" diff $WALK "$T/far.amc" -s $SAMPLE
    [ "$(grep -c '^frame [0-9]*:' "$T/out")" -eq 3 ] && ok || bad "far.amc changed other frames than 1-3"
    has "$T/out" ' differ in 3 of '
    # diff: exit 0 within tolerance, 1 beyond, 3 on bad input.
    expect 0 "$AMCIK" diff $WALK $WALK
    has "$T/out" 'motions agree within 1e-06'
    expect 1 "$AMCIK" diff $WALK "$T/s1.amc" -s $SAMPLE --positions
    has "$T/out" 'values* differ in'
    has "$T/out" '^positions: '
    expect 0 "$AMCIK" diff $WALK "$T/s1.amc" --tol 1000
    expect 3 "$AMCIK" diff $WALK tests/data/bad/amc-frame-order.amc -s $TINY
    expect 2 "$AMCIK" diff $WALK $WALK --positions
    has "$T/err" -- '--positions needs -s SKEL.asf'
    # Batch: GNU parallel gives the same bytes as sequential runs.
    if command -v parallel >/dev/null 2>&1; then
        for m in motions/*.amc; do
            "$AMCIK" solve -s $SAMPLE -m "$m" -c $C -o "$T/seq-$(basename "$m")" --quiet -j 1 || bad "sequential $m"
        done
        ls motions/*.amc | parallel --will-cite -j 2 "$AMCIK solve -s $SAMPLE -m {} -c $C -o $T/par-{/} --quiet -j 1"
        for m in motions/*.amc; do same_file "$T/seq-$(basename "$m")" "$T/par-$(basename "$m")"; done
    else
        echo "cli: batch test skipped: GNU parallel is not installed"
    fi
    # contacts: the sample walk's six stance phases, CSV and JSON.
    expect 0 "$AMCIK" contacts -s $SAMPLE -m $WALK
    head -n 1 "$T/out" >"$T/header"
    same_text "$T/header" "foot,first,last,frames,x,y,z,skate"
    [ "$(grep -c '^ltoes,' "$T/out")" -eq 3 ] && [ "$(grep -c '^rtoes,' "$T/out")" -eq 3 ] && ok ||
        bad "contacts: expected 3 contacts per foot"
    has "$T/out" '^ltoes,1,41,41,'
    expect 0 "$AMCIK" contacts -s $SAMPLE -m $WALK --format json --feet ltoes
    has "$T/out" '"ltoes"'
    expect 2 "$AMCIK" contacts -s $SAMPLE -m $WALK --feet lotes
    has "$T/err" "lotes"
    expect 2 "$AMCIK" contacts -s $SAMPLE -m $WALK --min-frames 0
    # asf: a skeleton with legs 20% shorter, read back by amcik.
    expect 0 "$AMCIK" asf -s $SAMPLE --scale-legs 0.8 -o "$T/short.asf" --quiet
    expect 0 "$AMCIK" info "$T/short.asf"
    has "$T/out" '^bones: 31 (with the root), channels: 62$'
    has "$T/out" '  lfemur  dof rx ry rz  limits (-160 20) (-70 70) (-60 70)  length 5.92$'
    expect 0 "$AMCIK" asf -s $SAMPLE -o "$T/same.asf" --quiet
    expect 0 "$AMCIK" info "$T/same.asf"
    grep -v '^skeleton:' "$T/out" >"$T/info-same"
    "$AMCIK" info $SAMPLE | grep -v '^skeleton:' >"$T/info-orig"
    same_file "$T/info-same" "$T/info-orig"
    expect 2 "$AMCIK" asf -s $SAMPLE --scale -1
    # solve --to: the walk onto the shorter legs; the AMC reads back on the target.
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/short.asf" -o "$T/rt.amc" \
        --summary "$T/rt.json" --contacts "$T/rt-contacts.csv" --quiet
    has "$T/rt.json" '"retarget"'
    has "$T/rt-contacts.csv" '^foot,first,last,frames,pin_x,pin_y,pin_z,skate_naive,skate_result$'
    expect 0 "$AMCIK" info "$T/short.asf" "$T/rt.amc"
    has "$T/out" '^frames: 360 (1 to 360)'
    expect 3 "$AMCIK" solve -s $SAMPLE -m $WALK --to tests/data/retarget/biped.asf -o "$T/bad.amc" --quiet
    absent "$T/bad.amc"
else
    echo "cli: sample tests skipped: motions/sample.asf or motions/walk.amc missing"
fi

finish cli
