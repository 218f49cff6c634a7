#!/bin/sh
# cli-truth.sh - what amcik writes is what it reports (issue 8, sections 1
# and 2): the statistics, the summary and the retarget figures checked from
# the written files by an outside program (tests/truth-check.py, its own
# parser and forward kinematics), a change below the precision leaving its
# line alone, only finite numbers and valid JSON and CSV in any output,
# values near DBL_MAX written so that amcik reads them, any number of
# constraints, every status said on stderr, and the progress line.
. tests/lib.sh

if command -v python3 >/dev/null 2>&1; then PY=python3; else PY=; fi
if [ -z "$PY" ]; then
    echo "cli-truth: outside checks skipped: python3 is not installed"
fi

# ---- The figures are the written file's -----------------------------------
cat >"$T/mix.yaml" <<'EOF'
version: 1
root: {translate: [y]}
constraints:
  - {name: lift, effector: rfoot, chain: rfemur, offset: [0, 0.7, 0.3], orientation: source}
  - {name: plant, effector: ltoes, chain: lfemur, frames: "30-40", pin: mean, blend: 3}
  - {name: floor, effector: rtoes, chain: rfemur, above: 0.6}
  - {name: reach, effector: rhand, chain: rclavicle, frames: "100-120", offset: [0.3, 0.8, 0.2]}
EOF
for prec in 6 3 10; do
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/mix.yaml" -o "$T/mix.amc" --stats "$T/mix.csv" \
        --summary "$T/mix.json" --precision $prec --quiet
    if [ -n "$PY" ]; then
        expect 0 $PY tests/truth-check.py stats $SAMPLE "$T/mix.amc" "$T/mix.csv" 1e-4 \
            lift=rfoot plant=ltoes floor=rtoes reach=rhand
        has "$T/out" "agree with the written file"
        expect 0 $PY -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(d['precision'] != $prec)" "$T/mix.json"
    fi
done

# The retarget: rows, skate and penetration of the written target motion.
expect 0 "$AMCIK" asf -s $SAMPLE --scale-legs 0.9 -o "$T/short.asf" --quiet
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/short.asf" -o "$T/rt.amc" --stats "$T/rt.csv" \
    --summary "$T/rt.json" --contacts "$T/rt-contacts.csv" --quiet
if [ -n "$PY" ]; then
    expect 0 $PY tests/truth-check.py stats "$T/short.asf" "$T/rt.amc" "$T/rt.csv" 1e-4 \
        follow-lfoot=lfoot follow-rfoot=rfoot follow-lhand=lhand follow-rhand=rhand \
        pin-ltoes=ltoes pin-rtoes=rtoes floor-ltoes=ltoes floor-rtoes=rtoes
    expect 0 $PY tests/truth-check.py skate "$T/short.asf" "$T/rt.amc" "$T/rt-contacts.csv" "$T/rt.json"
    has "$T/out" "agree with the written file"
fi
# On real clips, when ../shared/mocap is there.
if [ -d "$DATA" ] && [ -n "$PY" ]; then
    A=$DATA/subject-a
    cat >"$T/four.yaml" <<'EOF'
version: 1
constraints:
  - {name: lfoot-up, effector: lfoot, chain: lfemur, offset: [0, 0.5, 0.2]}
  - {name: rfoot-up, effector: rfoot, chain: rfemur, offset: [0, 0.5, 0.2]}
  - {name: lhand-lift, effector: lhand, chain: lowerback, offset: [0, 2, 0]}
  - {name: rhand-lift, effector: rhand, chain: lowerback, offset: [0, 2, 0]}
EOF
    for clip in running; do
        expect 0 "$AMCIK" solve -s $A/skeleton.asf -m $A/$clip.amc -c "$T/four.yaml" -o "$T/real.amc" \
            --stats "$T/real.csv" --quiet
        expect 0 $PY tests/truth-check.py stats $A/skeleton.asf "$T/real.amc" "$T/real.csv" 1e-4 \
            lfoot-up=lfoot rfoot-up=rfoot lhand-lift=lhand rhand-lift=rhand
    done
    expect 0 "$AMCIK" solve -s $A/skeleton.asf -m $A/walk.amc --to $DATA/subject-md/md.asf -o "$T/real-rt.amc" \
        --summary "$T/real-rt.json" --contacts "$T/real-rt.csv" --quiet
    expect 0 $PY tests/truth-check.py skate $DATA/subject-md/md.asf "$T/real-rt.amc" "$T/real-rt.csv" "$T/real-rt.json"
else
    echo "cli-truth: real-data checks skipped: ../shared/mocap or python3 is absent"
fi

# ---- A change the digits cannot show keeps its line -----------------------
# The twist's axis runs through the effector: the IK turns it by one ulp
# (radians and back), which 6 digits do not show.
cat >"$T/arm.asf" <<'EOF'
:version 1.10
:name arm
:units
  mass 1
  length 1
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 1 0 0
     length 2
     axis 0 0 0  XYZ
    dof rz
  end
  begin
     id 2
     name twist
     direction 1 0 0
     length 1
     axis 0 0 0  XYZ
    dof rx
  end
:hierarchy
  begin
    root upper
    upper twist
  end
EOF
printf ':FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nupper 10.1\ntwist -6.93727e-015\n' >"$T/arm.amc"
cat >"$T/arm.yaml" <<'EOF'
version: 1
constraints:
  - {name: up, effector: twist, chain: upper, position: [2.948806047448663, 0.5518540518381605, 0]}
EOF
expect 0 "$AMCIK" solve -s "$T/arm.asf" -m "$T/arm.amc" -c "$T/arm.yaml" -o "$T/arm-out.amc" --quiet
same_text "$T/arm-out.amc" ':FULLY-SPECIFIED
:DEGREES
1
root 0 0 0 0 0 0
upper 10.6
twist -6.93727e-015'
expect 0 "$AMCIK" solve -s "$T/arm.asf" -m "$T/arm.amc" -c "$T/arm.yaml" -o "$T/arm-17.amc" --quiet --precision 17
has "$T/arm-17.amc" '^twist -6.9372700000000008e-15$'

# ---- Only finite numbers, valid JSON and CSV ------------------------------
cat >"$T/huge.yaml" <<'EOF'
version: 1
constraints:
  - {name: huge, effector: rhand, chain: rclavicle, frames: "1-5", offset: [0, 1e308, 0]}
  - {name: far, effector: lhand, chain: lclavicle, frames: "1-5", position: [1e154, 1e154, -1e154]}
EOF
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/huge.yaml" -o "$T/huge.amc" --stats "$T/huge.csv" \
    --summary "$T/huge.json" --quiet
not_has "$T/huge.json" 'inf\|nan'
not_has "$T/huge.csv" 'inf\|nan'
if [ -n "$PY" ]; then
    expect 0 $PY -c '
import json, math, sys
d = json.load(open(sys.argv[1]))
for c in d["constraints"]:
    for k in ("error_mean", "error_rms", "error_p95", "error_max"):
        assert c[k] is None or math.isfinite(c[k]), (c["name"], k, c[k])
assert abs(d["constraints"][0]["error_mean"] - 1e308) < 1e302
assert abs(d["constraints"][1]["error_rms"] - 3 ** 0.5 * 1e154) < 1e148
' "$T/huge.json"
fi
# Targets past DBL_MAX are refused with the constraint's place.
cat >"$T/inf.yaml" <<'EOF'
version: 1
constraints:
  - {name: keys, effector: lhand, chain: lclavicle, frames: "1-30", interpolation: smooth,
     keys: [{frame: 1, position: [0, -1.7e308, 0]}, {frame: 10, position: [0, 1.7e308, 0]},
            {frame: 20, position: [0, -1.7e308, 0]}]}
EOF
expect 3 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/inf.yaml" -o "$T/inf.amc" --quiet
same_text "$T/err" "amcik: $T/inf.yaml:3:5: constraint 'keys': its target in frame 2 is not a finite point (the numbers carry it past 1.8e308)"
absent "$T/inf.amc"

# RFC 4180: names with a comma, a quote, a line break; the header exactly.
cat >"$T/names.yaml" <<'EOF'
version: 1
constraints:
  - {name: "left, hand", effector: lhand, chain: lclavicle, frames: "1-5", offset: [0, 0.3, 0]}
  - {name: "say \"hi\"", effector: rhand, chain: rclavicle, frames: "3-6", offset: [0, 0.3, 0]}
  - {name: "two\nlines", effector: lfoot, chain: lfemur, frames: "2-4", offset: [0, 0.3, 0]}
EOF
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/names.yaml" -o "$T/names.amc" --stats "$T/names.csv" \
    --summary "$T/names.json"
head -n 1 "$T/names.csv" >"$T/header"
same_text "$T/header" "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,error_before,error_after,iterations,status,at_limits,max_delta_deg,orientation_error_before_deg,orientation_error_after_deg"
has "$T/names.csv" '^1,"left, hand",'
has "$T/names.csv" '^3,"say ""hi""",'
has "$T/err" '^two?lines '
if [ -n "$PY" ]; then
    expect 0 $PY -c '
import csv, json, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
assert all(len(r) == 16 for r in rows), [len(r) for r in rows]
names = [r[1] for r in rows[1:]]
assert names.count("left, hand") == 5 and names.count("say \"hi\"") == 4 and names.count("two\nlines") == 3, names
assert all(float(r[9]) < 1e-4 and r[11] == "converged" for r in rows[1:])
assert [c["name"] for c in json.load(open(sys.argv[2]))["constraints"]] == ["left, hand", "say \"hi\"", "two\nlines"]
' "$T/names.csv" "$T/names.json"
fi

# asf --scale past DBL_MAX: refused, nothing written.
expect 2 "$AMCIK" asf -s $SAMPLE --scale 1e308 -o "$T/big.asf"
has "$T/err" "^amcik: scaling bone 'lhipjoint' (length 2.45) by 1e+308 gives a length past the largest double$"
absent "$T/big.asf"
expect 2 "$AMCIK" asf -s $SAMPLE --scale 1e306 --scale-legs 10 -o "$T/big.asf"
has "$T/err" "would reach past the largest double"
absent "$T/big.asf"

# cat --precision 3 of the largest double writes what amcik reads back.
printf ':FULLY-SPECIFIED\n:DEGREES\n1\nroot 1.7976931348623157e308 2 3 4 5 6\nleg -1.7976931348623157e308 1.75e308 0.5\nfoot 1 2\n' >"$T/max.amc"
expect 0 "$AMCIK" cat -s $TINY -m "$T/max.amc" -o "$T/max3.amc" --precision 3
has "$T/max3.amc" '^root 1.79769e+308 2 3 4 5 6$'
has "$T/max3.amc" '^leg -1.79769e+308 1.75e+308 0.5$'
expect 0 "$AMCIK" cat -s $TINY -m "$T/max3.amc" -o "$T/max3b.amc"
same_file "$T/max3.amc" "$T/max3b.amc"

# ---- Any number of constraints; check and solve agree ---------------------
for n in 65 100; do
    {
        echo "version: 1"
        echo "constraints:"
        i=0
        while [ $i -lt $n ]; do
            case $((i % 4)) in
            0) e=lhand c=lclavicle ;; 1) e=rhand c=rclavicle ;; 2) e=lfoot c=lfemur ;; *) e=rfoot c=rfemur ;;
            esac
            echo "  - {name: c$i, effector: $e, chain: $c, frames: \"$((3 * i + 1))-$((3 * i + 3))\", offset: [0, 0.$((1 + i % 3)), 0]}"
            i=$((i + 1))
        done
    } >"$T/many.yaml"
    expect 0 "$AMCIK" check -s $SAMPLE -c "$T/many.yaml"
    same_text "$T/out" "$T/many.yaml: ok, $n constraints"
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/many.yaml" -o "$T/many.amc" --stats "$T/many.csv" --quiet
    rows=$(grep -c ',converged,' "$T/many.csv")
    [ "$rows" -eq $((3 * n)) ] && ok || bad "$n constraints: $rows converged rows, expected $((3 * n))"
done

# A coherence radius beyond the script's bound is refused at its key (it
# used to loop 4e9 times a frame); the largest allowed costs nothing more
# than the clip (the rough-frame window is clamped to the motion).
printf 'version: 1\nsolver: {coherence: 2147483647}\nconstraints:\n  - {name: lift, effector: lhand, chain: lclavicle, frames: "50-150", offset: [0, 1.5, 1.0]}\n' >"$T/coh.yaml"
expect 3 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/coh.yaml" -o "$T/coh.amc" --quiet
same_text "$T/err" "amcik: $T/coh.yaml:2:21: 'coherence' must be at most 120, found '2147483647'"
sed 's/2147483647/120/' "$T/coh.yaml" >"$T/coh120.yaml"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/coh120.yaml" -o "$T/coh.amc" --quiet

# ---- Every status on stderr; exit 0 unless --strict -----------------------
# "far" lies beyond its chain's reach: unreachable at once (it used to
# crawl, a few frames into max_iterations); one iteration is too few for
# "lift" to converge but where a join starts it from a solved pose.
cat >"$T/far.yaml" <<'EOF'
version: 1
solver: {max_iterations: 1}
constraints:
  - {name: far, effector: rhand, chain: rclavicle, frames: "1-20", offset: [0, 30, 0]}
  - {name: lift, effector: lhand, chain: lclavicle, offset: [0, 0.5, 0]}
EOF
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/far.yaml" -o "$T/far.amc"
has "$T/err" '^constraint  *frames  *conv  *unreach  *maxiter  *singul  *err_mean  *err_p95  *err_max  *iters  *worst$'
has "$T/err" '^far  *20  *0  *20  *0  *0 '
has "$T/err" '^lift  *360  *16  *0  *344  *0 '
tail -n 1 "$T/err" >"$T/notice"
same_text "$T/notice" "amcik: 344 of 360 solved frames did not converge: 20 unreachable, 324 max_iterations"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/far.yaml" -o "$T/far.amc" --quiet
empty "$T/err"
expect 5 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/far.yaml" -o "$T/far.amc" --quiet --strict
same_text "$T/err" "amcik: 344 of 360 solved frames did not converge (--strict): 20 unreachable, 324 max_iterations"

# ---- The progress line ------------------------------------------------------
# Not on a file: no line at all.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/mix.yaml" -o "$T/mix.amc"
not_has "$T/err" "$(printf '\r')"
if command -v script >/dev/null 2>&1 && script -qec true /dev/null >/dev/null 2>&1; then
    script -qec "$AMCIK solve -s $SAMPLE -m $WALK -c $T/mix.yaml -o $T/mix.amc" /dev/null >"$T/tty" 2>&1
    # Frames, not frames x passes: 360 frames have a target (4 coherence
    # passes would have made it 1440); the line is erased before the table.
    tr '\r' '\n' <"$T/tty" | grep 'frames$\|frames,' | grep -v 'solved in' >"$T/lines"
    not_has "$T/lines" '/1440'
    has "$T/lines" '^.\[Kamcik: [0-9]*/360 frames'
    has "$T/tty" "$(printf '\r\033\\[K')360 frames, 360 solved in"
    script -qec "$AMCIK solve -s $SAMPLE -m $WALK -c $T/mix.yaml -o $T/mix.amc -q" /dev/null >"$T/tty" 2>&1
    empty "$T/tty"
else
    echo "cli-truth: progress-line checks skipped: script (util-linux) is not installed"
fi

finish cli-truth
