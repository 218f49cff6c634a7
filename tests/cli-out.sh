#!/bin/sh
# cli-out.sh - a run's outputs as one set, and faults (issue 8, sections 2
# and 4): /dev/full in every output position, FIFOs, the same path twice and
# '-' twice, signals during the solve, while writing and while committing,
# SIGPIPE, write errors in the same words everywhere, -q on every command,
# info -s/-m, diff -q, and the "did you mean" messages.  Every fault ends
# with the exact status and message, the folder of the outputs holding only
# what it held before, byte for byte.
. tests/lib.sh

C=configs/plant-feet-lift-hands.yaml
D=$(cd "$T" && pwd -P)/outputs
FULL="amcik: /dev/full: write error: No space left on device"
STDOUT_FULL="amcik: standard output: write error: No space left on device"
# A script that solves frames 1-3 only: a quick solve of any clip.
printf 'version: 1\nconstraints:\n  - {name: far, effector: lhand, chain: lclavicle, position: [0, 500, 0], frames: "1-3"}\n' >"$T/three.yaml"

# fresh: an output folder holding keep.amc and keep.csv ("keep").
fresh() {
    rm -rf "$D"
    mkdir -p "$D"
    echo keep >"$D/keep.amc"
    echo keep >"$D/keep.csv"
}
# holds DIR NAME...: DIR holds exactly these names (hidden ones included).
holds() {
    h_dir=$1
    shift
    h_got=$(ls -A "$h_dir" | sort | tr '\n' ' ' | sed 's/ $//')
    if [ "$h_got" = "$*" ]; then ok; else bad "$h_dir holds '$h_got', expected '$*'"; fi
}
# kept: the folder of fresh, untouched.
kept() {
    holds "$D" keep.amc keep.csv
    same_text "$D/keep.amc" keep
    same_text "$D/keep.csv" keep
}

# A clip of 36000 frames: the sample walk 100 times over, renumbered.
BIG=$T/big.amc
awk '/^[0-9]+\r?$/ { in_frames = 1 }
     !in_frames { print; next }
     { line[++n] = $0 }
     END { f = 0; for (k = 0; k < 100; k++) for (i = 1; i <= n; i++)
               if (line[i] ~ /^[0-9]+\r?$/) print ++f; else print line[i] }' $WALK >"$BIG"

# --- help and version on a full disk -----------------------------------------
if [ -w /dev/full ]; then
    for args in "--help" "--version" "help fk" "fk --help" "help"; do
        # shellcheck disable=SC2086
        "$AMCIK" $args >/dev/full 2>"$T/err"
        code=$?
        [ "$code" -eq 4 ] && ok || bad "amcik $args >/dev/full: exit $code, expected 4"
        same_text "$T/err" "$STDOUT_FULL"
    done
else
    echo "cli-out: /dev/full tests skipped: /dev/full is not writable"
fi

# --- /dev/full in every output position: exit 4, said once, nothing written --
if [ -w /dev/full ] && [ -f $SAMPLE ]; then
    "$AMCIK" asf -s $SAMPLE --scale-legs 0.8 -q -o "$T/short.asf"
    for pos in 1 2 3; do
        fresh
        case $pos in
        1) set -- -o /dev/full --stats "$D/keep.csv" --summary "$D/s.json" ;;
        2) set -- -o "$D/keep.amc" --stats /dev/full --summary "$D/s.json" ;;
        3) set -- -o "$D/keep.amc" --stats "$D/keep.csv" --summary /dev/full ;;
        esac
        expect 4 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -q "$@"
        same_text "$T/err" "$FULL"
        kept
    done
    fresh
    expect 4 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/short.asf" -q -o "$D/keep.amc" \
        --summary "$D/s.json" --contacts /dev/full
    same_text "$T/err" "$FULL"
    kept
    # stdout full, the files given: neither appears.
    fresh
    "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -q --stats "$D/keep.csv" --summary "$D/s.json" \
        >/dev/full 2>"$T/err"
    code=$?
    [ "$code" -eq 4 ] && ok || bad "solve >/dev/full: exit $code, expected 4"
    same_text "$T/err" "$STDOUT_FULL"
    kept
    # Every other command, in the same words.
    for cmd in "fk -s $SAMPLE -m $WALK" "cat -s $SAMPLE -m $WALK" "contacts -s $SAMPLE -m $WALK" \
        "asf -s $SAMPLE -q"; do
        # shellcheck disable=SC2086
        expect 4 "$AMCIK" $cmd -o /dev/full
        same_text "$T/err" "$FULL"
    done
    for cmd in "info $SAMPLE $WALK" "check -s $SAMPLE -c $C" "diff $WALK $WALK" \
        "fk -s $SAMPLE -m $WALK"; do
        # shellcheck disable=SC2086
        "$AMCIK" $cmd >/dev/full 2>"$T/err"
        code=$?
        [ "$code" -eq 4 ] && ok || bad "amcik $cmd >/dev/full: exit $code, expected 4"
        same_text "$T/err" "$STDOUT_FULL"
    done
fi

# --- standard output is staged: a failing run writes nothing to it -------------
expect 3 "$AMCIK" cat -s $TINY -m tests/data/bad/amc-frame-order.amc
empty "$T/out"
TMPDIR=$T/no-such-dir "$AMCIK" cat -s $TINY -m $TINYM >"$T/out" 2>"$T/err"
code=$?
[ "$code" -eq 4 ] && ok || bad "cat with a missing TMPDIR: exit $code, expected 4"
same_text "$T/err" "amcik: standard output: cannot stage output in $T/no-such-dir: No such file or directory"
empty "$T/out"
TMPDIR=$T expect 0 "$AMCIK" cat -s $TINY -m $TINYM
same_file "$T/out" $TINYM

# --- a write error on a regular file, and on the staged copy of stdout ------
# A file size limit makes writes fail with EFBIG once SIGXFSZ is ignored;
# left at its default, SIGXFSZ ends the run like any other signal.
fresh
(
    trap '' XFSZ
    ulimit -f 200
    "$AMCIK" cat -s $SAMPLE -m $BIG -o "$D/keep.amc" 2>"$T/err"
    echo $? >"$T/rc"
)
same_text "$T/rc" 4
same_text "$T/err" "amcik: $D/keep.amc: write error: File too large"
kept
(
    trap '' XFSZ
    ulimit -f 200
    TMPDIR=$T "$AMCIK" solve -s $SAMPLE -m $BIG -c "$T/three.yaml" -q --stats "$D/keep.csv" \
        >/dev/null 2>"$T/err"
    echo $? >"$T/rc"
)
same_text "$T/rc" 4
same_text "$T/err" "amcik: standard output: write error: File too large (staging in $T)"
kept
(
    ulimit -f 200
    "$AMCIK" cat -s $SAMPLE -m $BIG -o "$D/keep.amc" 2>"$T/err"
    echo $? >"$T/rc"
)
same_text "$T/rc" 153
not_has "$T/err" '^amcik'
kept

# --- a FIFO output -------------------------------------------------------------
if mkfifo "$T/fifo" 2>/dev/null; then
    cat "$T/fifo" >"$T/from-fifo" &
    reader=$!
    expect 0 "$AMCIK" cat -s $TINY -m $TINYM -o "$T/fifo"
    wait $reader
    same_file "$T/from-fifo" $TINYM
    [ -p "$T/fifo" ] && ok || bad "the FIFO is no longer a FIFO"
    # A FIFO and a file: both written.
    fresh
    cat "$T/fifo" >"$T/from-fifo" &
    reader=$!
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -q -o "$T/fifo" --stats "$D/keep.csv"
    wait $reader
    "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -q -o "$T/direct.amc" --stats "$T/direct.csv"
    same_file "$T/from-fifo" "$T/direct.amc"
    same_file "$D/keep.csv" "$T/direct.csv"
    rm -f "$T/fifo"
else
    echo "cli-out: FIFO tests skipped: mkfifo failed"
fi

# --- the same path twice, '-' twice, an output over an input: exit 2 ------------
fresh
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o "$D/x.amc" --stats "$D/x.amc"
same_text "$T/err" "amcik solve: '$D/x.amc' is given for both -o and --stats
Try 'amcik help solve' for more information."
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o "$D/x.amc" --summary "$D/../outputs/x.amc"
same_text "$T/err" "amcik solve: -o '$D/x.amc' and --summary '$D/../outputs/x.amc' are the same file
Try 'amcik help solve' for more information."
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o "$D/keep.amc" --stats "$D/keep.csv" \
    --summary "$D/keep.amc"
has "$T/err" "^amcik solve: '$D/keep.amc' is given for both -o and --summary$"
ln "$D/keep.csv" "$D/hard.csv"
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o "$D/keep.amc" --stats "$D/keep.csv" \
    --summary "$D/hard.csv"
has "$T/err" "^amcik solve: --stats '$D/keep.csv' and --summary '$D/hard.csv' are the same file$"
rm "$D/hard.csv"
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -o - --contacts -
has "$T/err" "^amcik solve: '-' (standard output) is given for both -o and --contacts$"
kept
# An output over an input, on every command that writes.
cp $TINYM "$D/in.amc"
cp $TINY "$D/in.asf"
cp $C "$D/in.yaml"
expect 2 "$AMCIK" cat -s $TINY -m "$D/in.amc" -o "$D/in.amc"
same_text "$T/err" "amcik cat: -o: refusing to write over the input -m '$D/in.amc'
Try 'amcik help cat' for more information."
expect 2 "$AMCIK" fk -s "$D/in.asf" -m $TINYM -o "$D/in.asf"
has "$T/err" "^amcik fk: -o: refusing to write over the input -s '$D/in.asf'$"
expect 2 "$AMCIK" asf -s "$D/in.asf" -o "$D/./in.asf"
has "$T/err" "^amcik asf: -o: refusing to write over the input -s '$D/in.asf'$"
expect 2 "$AMCIK" contacts -s $SAMPLE -m $WALK -c "$D/in.yaml" -o "$D/in.yaml"
has "$T/err" "^amcik contacts: -o: refusing to write over the input -c '$D/in.yaml'$"
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$D/in.yaml" -o "$D/out.amc" --stats "$D/in.yaml"
has "$T/err" "^amcik solve: --stats: refusing to write over the input -c '$D/in.yaml'$"
same_file "$D/in.amc" $TINYM
same_file "$D/in.asf" $TINY
same_file "$D/in.yaml" $C
holds "$D" in.amc in.asf in.yaml keep.amc keep.csv
# Standard input read twice, on every command that reads two files.
for cmd in "cat -s - -m -" "fk -s - -m -" "info - -" "info -s - -m -" "check -s - -c -" \
    "solve -s - -m - -c $C" "solve -s $SAMPLE -m - -c -" "contacts -s - -m -" "diff - -" \
    "diff $WALK - -s -"; do
    # shellcheck disable=SC2086
    "$AMCIK" $cmd <$WALK >"$T/out" 2>"$T/err"
    code=$?
    [ "$code" -eq 2 ] && ok || bad "amcik $cmd: exit $code, expected 2"
    has "$T/err" "'-' (standard input) is given for both .* and .*; it can be read only once$"
    empty "$T/out"
done
expect 2 "$AMCIK" diff - - <$WALK
same_text "$T/err" "amcik diff: '-' (standard input) is given for both A and B; it can be read only once
Try 'amcik help diff' for more information."

# --- SIGPIPE and EPIPE: 141, quietly, nothing left ------------------------------
(
    "$AMCIK" fk -s $SAMPLE -m $WALK 2>"$T/err"
    echo $? >"$T/rc"
) | head -n 1 >"$T/head"
same_text "$T/rc" 141
same_text "$T/head" "frame,bone,x,y,z"
empty "$T/err"
(
    trap '' PIPE
    "$AMCIK" fk -s $SAMPLE -m $WALK 2>"$T/err"
    echo $? >"$T/rc"
) | head -n 1 >"$T/head"
same_text "$T/rc" 141
empty "$T/err"
fresh
(
    "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -q --stats "$D/keep.csv" --summary "$D/s.json" 2>"$T/err"
    echo $? >"$T/rc"
) | head -n 1 >/dev/null
same_text "$T/rc" 141
empty "$T/err"
kept

# --- signals: 128 + N, no temporary file, existing outputs untouched -----------
# Background jobs of a script ignore SIGINT; env gives it back its default.
if ! env --default-signal=INT true 2>/dev/null; then
    echo "cli-out: signal tests skipped: env has no --default-signal (coreutils >= 8.31)"
elif [ ! -d /proc/self/fd ]; then
    echo "cli-out: signal tests skipped: no /proc"
else
    solving() { [ "$(sed -n 's/^Threads:[[:space:]]*//p' "/proc/$1/status" 2>/dev/null)" -gt 1 ] 2>/dev/null; }
    HUGE=$T/huge.amc
    awk '/^[0-9]+\r?$/ { in_frames = 1 }
         !in_frames { print; next }
         { line[++n] = $0 }
         END { f = 0; for (k = 0; k < 400; k++) for (i = 1; i <= n; i++)
                   if (line[i] ~ /^[0-9]+\r?$/) print ++f; else print line[i] }' $WALK >"$HUGE"
    for sig in INT TERM HUP PIPE; do
        case $sig in INT) n=2 ;; TERM) n=15 ;; HUP) n=1 ;; PIPE) n=13 ;; esac
        # During the solve: a retarget solves every frame, on two threads.
        fresh
        env --default-signal=INT "$AMCIK" solve -s $SAMPLE -m "$BIG" --to "$T/short.asf" -j 2 -q \
            -o "$D/keep.amc" --stats "$D/keep.csv" --summary "$D/s.json" 2>"$T/err" &
        pid=$!
        if wait_for $pid solving; then
            holds "$D" keep.amc keep.csv   # nothing appears before the commit
            kill -$sig $pid
        else
            bad "SIG$sig: solve ended before its threads were seen"
        fi
        wait $pid 2>/dev/null
        code=$?
        [ "$code" -eq $((128 + n)) ] && ok || bad "SIG$sig during the solve: exit $code, expected $((128 + n))"
        empty "$T/err"
        kept
        # While writing the AMC: every line re-formatted, 116 MB (the writer
        # does 400 MB/s: a smaller file is written before it is seen).
        fresh
        env --default-signal=INT "$AMCIK" cat -s $SAMPLE -m "$HUGE" --precision 17 -o "$D/keep.amc" \
            2>"$T/err" &
        pid=$!
        if wait_for $pid writes_staged "$D"; then
            kill -$sig $pid
        else
            bad "SIG$sig: cat ended before it was seen writing"
        fi
        wait $pid 2>/dev/null
        code=$?
        [ "$code" -eq $((128 + n)) ] && ok || bad "SIG$sig while writing: exit $code, expected $((128 + n))"
        empty "$T/err"
        kept
    done
    # While committing: stdout is a pipe whose reader took one byte and
    # stopped; the files are still staged.
    if mkfifo "$T/pipe" 2>/dev/null; then
        fresh
        (
            dd bs=1 count=1 of="$T/first" 2>/dev/null
            exec sleep 60
        ) <"$T/pipe" &
        reader=$!
        env --default-signal=INT "$AMCIK" solve -s $SAMPLE -m "$BIG" -c "$T/three.yaml" -q \
            --stats "$D/keep.csv" --summary "$D/s.json" >"$T/pipe" 2>"$T/err" &
        pid=$!
        got_byte() { [ -s "$T/first" ]; }
        if wait_for $pid got_byte; then
            kill -TERM $pid
        else
            bad "solve ended before it wrote to the pipe"
        fi
        wait $pid 2>/dev/null
        code=$?
        [ "$code" -eq 143 ] && ok || bad "SIGTERM while committing: exit $code, expected 143"
        kill $reader 2>/dev/null
        wait $reader 2>/dev/null
        empty "$T/err"
        kept
    fi
fi

# --- -q silences warnings, on every command -----------------------------------
sed '3a :frobnicate 1' $TINY >"$T/warn.asf"
sed '3a :frobnicate 1' $SAMPLE >"$T/warn-sample.asf"
WARN="amcik: warning: $T/warn.asf:4:1: unknown keyword ':frobnicate' skipped with its section"
expect 0 "$AMCIK" info "$T/warn.asf"
same_text "$T/err" "$WARN"
expect 0 "$AMCIK" info -q "$T/warn.asf"
empty "$T/err"
has "$T/out" '^bones: 4 (with the root), channels: 11$'
expect 0 "$AMCIK" check -s "$T/warn-sample.asf" -c configs/lift-offset.yaml
has "$T/err" "unknown keyword ':frobnicate' skipped with its section"
has "$T/out" ': ok, 1 constraint$'
expect 0 "$AMCIK" check -q -s "$T/warn-sample.asf" -c configs/lift-offset.yaml
empty "$T/err"
empty "$T/out"
for cmd in "cat -s $T/warn.asf -m $TINYM" "fk -s $T/warn.asf -m $TINYM" \
    "diff -s $T/warn.asf $TINYM $TINYM" "asf -s $T/warn.asf" \
    "contacts -s $T/warn-sample.asf -m $WALK" \
    "solve -s $T/warn-sample.asf -m $WALK -c configs/lift-offset.yaml"; do
    # shellcheck disable=SC2086
    expect 0 "$AMCIK" $cmd -q
    empty "$T/err"
    # shellcheck disable=SC2086
    expect 0 "$AMCIK" $cmd --quiet
    empty "$T/err"
done
expect 0 "$AMCIK" cat -s "$T/warn.asf" -m $TINYM
same_text "$T/err" "$WARN"

# --- info -s/-m, diff -q ---------------------------------------------------------
expect 0 "$AMCIK" info $TINY $TINYM
cp "$T/out" "$T/info-pos"
for args in "-s $TINY -m $TINYM" "-m $TINYM -s $TINY" "-s $TINY $TINYM" "-m $TINYM $TINY" \
    "--skeleton $TINY --motion $TINYM"; do
    # shellcheck disable=SC2086
    expect 0 "$AMCIK" info $args
    same_file "$T/out" "$T/info-pos"
done
expect 0 "$AMCIK" info -s $TINY
has "$T/out" '^bones: 4 (with the root), channels: 11$'
expect 2 "$AMCIK" info -s $TINY -m $TINYM $TINYM
same_text "$T/err" "amcik info: unexpected argument '$TINYM' (the skeleton and the motion are given already)
Try 'amcik help info' for more information."
expect 2 "$AMCIK" info -m $TINYM
same_text "$T/err" "amcik info: missing the skeleton file
Try 'amcik help info' for more information."
"$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/three.yaml" -q -o "$T/three.amc"
expect 1 "$AMCIK" diff $WALK "$T/three.amc"
has "$T/out" ' differ in 3 of 360 frames'
expect 1 "$AMCIK" diff -q $WALK "$T/three.amc"
empty "$T/out"
empty "$T/err"
expect 1 "$AMCIK" diff --quiet -s $SAMPLE --positions $WALK "$T/three.amc"
empty "$T/out"
expect 0 "$AMCIK" diff -q $WALK $WALK
empty "$T/out"
expect 3 "$AMCIK" diff -q $WALK tests/data/bad/amc-frame-order.amc -s $TINY
has "$T/err" '^amcik: tests/data/bad/amc-frame-order.amc:'

# --- did you mean ------------------------------------------------------------------
expect 2 "$AMCIK" slove
same_text "$T/err" "amcik: unknown command 'slove' (did you mean 'solve'?); see 'amcik --help'"
expect 2 "$AMCIK" help slove
same_text "$T/err" "amcik: unknown command 'slove' (did you mean 'solve'?); see 'amcik --help'"
expect 2 "$AMCIK" Info
same_text "$T/err" "amcik: unknown command 'Info' (did you mean 'info'?); see 'amcik --help'"
expect 2 "$AMCIK" frobnicate
same_text "$T/err" "amcik: unknown command 'frobnicate'; see 'amcik --help'"
expect 2 "$AMCIK" --hlep
same_text "$T/err" "amcik: unknown option '--hlep' (did you mean '--help'?)
Try 'amcik --help' for more information."
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C --thread 2
same_text "$T/err" "amcik solve: unknown option '--thread' (did you mean '--threads'?)
Try 'amcik help solve' for more information."
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C --thread=2
has "$T/err" "^amcik solve: unknown option '--thread' (did you mean '--threads'?)$"
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c $C -threads 2
has "$T/err" "^amcik solve: unknown option '-threads' (did you mean '--threads'?)$"
expect 2 "$AMCIK" fk -s $SAMPLE -m $WALK --bone ltoes
has "$T/err" "^amcik fk: unknown option '--bone' (did you mean '--bones'?)$"
expect 2 "$AMCIK" cat -s $TINY -m $TINYM --Quiet
has "$T/err" "^amcik cat: unknown option '--Quiet' (did you mean '--quiet'?)$"
expect 2 "$AMCIK" cat -s $TINY -m $TINYM --verbose
same_text "$T/err" "amcik cat: unknown option '--verbose'
Try 'amcik help cat' for more information."
expect 2 "$AMCIK" fk -s $SAMPLE -m $WALK --bones rhnad
same_text "$T/err" "amcik fk: --bones: no bone 'rhnad' (did you mean 'rhand'?)
Try 'amcik help fk' for more information."
expect 2 "$AMCIK" fk -s $SAMPLE -m $WALK --bones ltoes,LThumb
same_text "$T/err" "amcik fk: --bones: no bone 'LThumb' (did you mean 'lthumb'?)
Try 'amcik help fk' for more information."
expect 2 "$AMCIK" contacts -s $SAMPLE -m $WALK --feet rtoes,ltose
has "$T/err" "^amcik contacts: --feet: no bone 'ltose' (did you mean 'ltoes'?)$"
expect 2 "$AMCIK" asf -s $SAMPLE --scale-bones Lradius=0.8
has "$T/err" "^amcik asf: --scale-bones: no bone 'Lradius' (did you mean 'lradius'?)$"
printf 'version: 1\nconstraints:\n  - {name: c, effector: rhnad, chain: rclavicle, offset: [0, 1, 0]}\n' >"$T/typo.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/typo.yaml"
same_text "$T/err" "amcik: $T/typo.yaml:3:25: bone 'rhnad' is not in the skeleton (did you mean 'rhand'?)"

finish cli-out
