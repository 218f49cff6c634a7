#!/bin/sh
# cli-pipe.sh - the streamed solve (stream.h) against the whole-clip one:
# a plain solve streams, a solve with --report goes through
# amcik_solve_run(); both must write the same AMC, statistics and summary
# bytes (the clock's two figures aside) and print the same table, for any
# thread count, on the sample and on real clips; exact figures of a real
# clip; all or nothing when a streamed solve fails halfway.
. tests/lib.sh

# The summary and the table without the two figures that are the clock's.
unclock() {
    grep -v '"wall_seconds"\|"frames_per_second"' "$1" >"$2"
}
untime() {
    sed 's/ solved in [0-9.]* s;/ solved;/' "$1" >"$2"
}

# run NAME SKEL MOTION SCRIPT [ARGS...]: a solve into $T/NAME.*
run() {
    r_name=$1 r_skel=$2 r_motion=$3 r_script=$4
    shift 4
    expect 0 "$AMCIK" solve -s "$r_skel" -m "$r_motion" -c "$r_script" -o "$T/$r_name.amc" \
        --stats "$T/$r_name.csv" --summary "$T/$r_name.json" "$@"
    untime "$T/err" "$T/$r_name.err"
    unclock "$T/$r_name.json" "$T/$r_name.sum"
}

# compare SKEL MOTION SCRIPT [ARGS...]: the stream on 1, 2 and 3 threads and
# the whole-clip path (--report) give the same bytes.
compare() {
    c_skel=$1 c_motion=$2 c_script=$3
    shift 3
    run whole "$c_skel" "$c_motion" "$c_script" -j 1 --report "$T/whole.html" "$@"
    for j in 1 2 3; do
        run "s$j" "$c_skel" "$c_motion" "$c_script" -j $j "$@"
        same_file "$T/whole.amc" "$T/s$j.amc"
        same_file "$T/whole.csv" "$T/s$j.csv"
        same_file "$T/whole.sum" "$T/s$j.sum"
        same_file "$T/whole.err" "$T/s$j.err"
    done
}

for s in demo-walk floor-above head-path-keys pin-feet plant-feet-lift-hands lift-offset; do
    compare $SAMPLE $WALK configs/$s.yaml
done
compare $SAMPLE $WALK configs/demo-walk.yaml --frames 20-300 --precision 4
compare $SAMPLE $WALK configs/floor-above.yaml --precision 17

# The bench's four effectors.
cat >"$T/four.yaml" <<'EOF'
version: 1
constraints:
  - {name: lfoot-up, effector: lfoot, chain: lfemur, offset: [0, 0.5, 0.2]}
  - {name: rfoot-up, effector: rfoot, chain: rfemur, offset: [0, 0.5, 0.2]}
  - {name: lhand-lift, effector: lhand, chain: lowerback, offset: [0, 2, 0]}
  - {name: rhand-lift, effector: rhand, chain: lowerback, offset: [0, 2, 0]}
EOF
compare $SAMPLE $WALK "$T/four.yaml"

# To stdout, streamed: the same bytes as to a file.
run dw $SAMPLE $WALK configs/demo-walk.yaml -j 1
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c configs/demo-walk.yaml -j 2 --quiet
same_file "$T/out" "$T/dw.amc"

# A target past DBL_MAX late in the clip (blocks before it formatted and
# written into the staged outputs): the error, and no output committed; an
# existing file is left as it was.
cat >"$T/inf.yaml" <<'EOF'
version: 1
constraints:
  - {name: ok, effector: rhand, chain: rclavicle, offset: [0, 1, 0]}
  - {name: keys, effector: lhand, chain: lclavicle, frames: "300-330", interpolation: smooth,
     keys: [{frame: 300, position: [0, -1.7e308, 0]}, {frame: 310, position: [0, 1.7e308, 0]},
            {frame: 320, position: [0, -1.7e308, 0]}]}
EOF
printf 'keep\n' >"$T/keep.amc"
for j in 1 2; do
    expect 3 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/inf.yaml" -o "$T/keep.amc" \
        --stats "$T/inf.csv" -j $j --quiet
    same_text "$T/err" "amcik: $T/inf.yaml:4:5: constraint 'keys': its target in frame 301 is not a finite point (the numbers carry it past 1.8e308)"
    same_text "$T/keep.amc" "keep"
    absent "$T/inf.csv"
done

# The staged outputs of a streamed solve: nothing left in the folder.
expect 4 "$AMCIK" solve -s $SAMPLE -m $WALK -c configs/demo-walk.yaml -o "$T/d/x.amc" --quiet
mkdir "$T/d"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c configs/demo-walk.yaml -o "$T/d/x.amc" \
    --stats "$T/d/x.csv" --quiet
ls -a "$T/d" >"$T/ls"
same_text "$T/ls" ".
..
x.amc
x.csv"
same_file "$T/d/x.amc" "$T/dw.amc"

# A signal while a streamed solve writes its blocks: 128 + N, nothing
# committed, the existing files as they were, no temporary file left.
D=$T/sig
BIG=$T/big.amc
awk '/^[0-9]+\r?$/ { in_frames = 1 }
     !in_frames { print; next }
     { line[++n] = $0 }
     END { f = 0; for (k = 0; k < 100; k++) for (i = 1; i <= n; i++)
               if (line[i] ~ /^[0-9]+\r?$/) print ++f; else print line[i] }' $WALK >"$BIG"
if ! env --default-signal=INT true 2>/dev/null; then
    echo "cli-pipe: signal tests skipped: env has no --default-signal (coreutils >= 8.31)"
elif [ ! -d /proc/self/fd ]; then
    echo "cli-pipe: signal tests skipped: no /proc"
else
    for sig in INT TERM; do
        case $sig in INT) n=2 ;; TERM) n=15 ;; esac
        rm -rf "$D"
        mkdir "$D"
        echo keep >"$D/keep.amc"
        echo keep >"$D/keep.csv"
        env --default-signal=INT "$AMCIK" solve -s $SAMPLE -m "$BIG" -c configs/demo-walk.yaml -j 2 -q \
            -o "$D/keep.amc" --stats "$D/keep.csv" --summary "$D/s.json" 2>"$T/err" &
        pid=$!
        # The staged AMC has bytes: the stream writes while it solves.
        if wait_for $pid writes_staged "$D"; then
            kill -$sig $pid
        else
            bad "SIG$sig: the solve ended before it was seen writing"
        fi
        wait $pid 2>/dev/null
        code=$?
        [ "$code" -eq $((128 + n)) ] && ok || bad "SIG$sig while streaming: exit $code, expected $((128 + n))"
        empty "$T/err"
        ls -A "$D" >"$T/ls"
        same_text "$T/ls" "keep.amc
keep.csv"
        same_text "$D/keep.amc" keep
        same_text "$D/keep.csv" keep
    done
fi

if [ -d "$DATA" ]; then
    A=$DATA/subject-a
    compare $A/skeleton.asf $A/acrobatics.amc "$T/four.yaml"
    compare $A/skeleton.asf $A/jump.amc configs/floor-above.yaml
    compare $DATA/subject-131/131.asf $DATA/subject-131/131_01.amc "$T/four.yaml" --frames 10-200
    # The figures of the bench's solve of acrobatics, exactly.
    run fig $A/skeleton.asf $A/acrobatics.amc "$T/four.yaml" -j 2
    has "$T/fig.err" "^2422 frames, 2422 solved; max extra jump 1.25 deg, max extra acceleration 3.67 deg$"
    has "$T/fig.err" "^lfoot-up  *2422  *2422  *0  *0  *0  *1.79e-05  *6.63e-05  *8.67e-05  *1.89  *383$"
    has "$T/fig.err" "^rhand-lift  *2422  *2422  *0  *0  *0  *2.37e-05  *5.73e-05  *9.57e-05  *2.25  *2146$"
    if [ "$(wc -l <"$T/fig.csv")" -eq 9689 ]; then ok; else bad "acrobatics: $(wc -l <"$T/fig.csv") CSV lines, not 9689"; fi
else
    echo "cli-pipe: skipped: real-data comparisons (no $DATA)"
fi

finish cli-pipe
