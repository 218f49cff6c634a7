#!/bin/sh
# cli-quality.sh - the hard-frames issue through the binary: frames that
# follow their predecessor in blocks, still the same bytes for 1, 2, 3 and
# 5 threads (a solve and a retarget); the orientation columns appended to
# the statistics and the summary's orientation figures; the new solver
# keys, their messages, and the old coherence keys still taken.
. tests/lib.sh
SAMPLE=motions/sample.asf
WALK=motions/walk.amc

# ---- Threads: the same bytes ------------------------------------------------
cat >"$T/lift.yaml" <<'EOF'
version: 1
constraints:
  - {name: lift, effector: rhand, chain: rclavicle, offset: [0, 1.7717, 0]}
  - {name: reach, effector: lhand, chain: lowerback, offset: [0, 2, 0]}
  - {name: plant, effector: ltoes, chain: lfemur, frames: "20-60", pin: first, blend: 4}
  - {name: sole, effector: rfoot, chain: rfemur, offset: [0, 0.2, 0], orientation: source}
EOF
for j in 1 2 3 5; do
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/lift.yaml" -o "$T/j$j.amc" --stats "$T/j$j.csv" \
        --threads $j --quiet
done
for j in 2 3 5; do
    same_file "$T/j1.amc" "$T/j$j.amc"
    same_file "$T/j1.csv" "$T/j$j.csv"
done
"$AMCIK" asf -s $SAMPLE --scale-legs 0.8 -o "$T/short.asf" --quiet
for j in 1 3 5; do
    expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/short.asf" -o "$T/r$j.amc" --stats "$T/r$j.csv" \
        --threads $j --quiet
done
same_file "$T/r1.amc" "$T/r3.amc"
same_file "$T/r1.amc" "$T/r5.amc"
same_file "$T/r1.csv" "$T/r5.csv"

# ---- Orientation in its own units ------------------------------------------
head -n 1 "$T/j1.csv" >"$T/header"
same_text "$T/header" "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,error_before,error_after,iterations,status,at_limits,max_delta_deg,orientation_error_before_deg,orientation_error_after_deg"
# No orientation: both columns empty; orientation: both numbers.
has "$T/j1.csv" '^1,lift,.*,[0-9.e-]*,,$'
has "$T/j1.csv" '^1,sole,.*,[0-9.e-]*,[0-9.e-]*,[0-9.e-]*$'
not_has "$T/j1.csv" '^[0-9]*,sole,.*,,$'
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/lift.yaml" -o "$T/s.amc" --summary "$T/s.json" --quiet
has "$T/s.json" '"name": "sole".*"orientation_error_max_deg": [0-9]'
has "$T/s.json" '"name": "lift".*"orientation_error_max_deg": null'
# Converged rows hold the orientation tolerance, in degrees: a loose one
# lets more frames stop earlier, and the errors it leaves are below it
# (each frame from its own source, so the start does not meet it already).
printf 'version: 1\nsolver: {orientation_tolerance: 0.5, velocity_prior: 0}\nconstraints:\n  - {name: sole, effector: rfoot, chain: rfemur, offset: [0, 0.2, 0], orientation: source}\n' >"$T/loose.yaml"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/loose.yaml" -o "$T/l.amc" --stats "$T/l.csv" --quiet
awk -F, 'NR > 1 && $12 == "converged" && $16 > 0.5 { bad = 1 } END { exit bad }' "$T/l.csv" && ok ||
    bad "a converged row beyond 0.5 degrees of orientation"
awk -F, 'NR > 1 && $16 > 0.01 { n++ } END { exit !(n > 0) }' "$T/l.csv" && ok ||
    bad "orientation_tolerance 0.5 stopped no row beyond the default 0.01 degrees"

# ---- The keys --------------------------------------------------------------
printf 'version: 1\nsolver: {velocity_prior: 1}\n' >"$T/bad.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/bad.yaml"
has "$T/err" "^amcik: $T/bad.yaml:2:26: 'velocity_prior' must be below 1, found '1'$"
printf 'version: 1\nsolver:\n  stiffness: {rwrist: 0.9, rhnad: 0.5}\n' >"$T/bad.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/bad.yaml"
has "$T/err" "^amcik: $T/bad.yaml:3:28: bone 'rhnad' is not in the skeleton (did you mean 'rhand'?)$"
printf 'version: 1\nsolver: {max_jump: -2}\n' >"$T/bad.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/bad.yaml"
has "$T/err" "'max_jump' must be at least 0, found '-2'"
# Scripts of before the velocity prior keep working: coherence passes run
# when they are asked for.
printf 'version: 1\nsolver: {coherence: 8, coherence_passes: 3, stay_close: 0.01, stiffness: none}\nconstraints:\n  - {name: lift, effector: rhand, chain: rclavicle, offset: [0, 1, 0]}\n' >"$T/old.yaml"
expect 0 "$AMCIK" check -s $SAMPLE -c "$T/old.yaml"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/old.yaml" -o "$T/old.amc" --quiet
# The independent solve of before: no prior, no rate limit, uniform weights.
printf 'version: 1\nsolver: {velocity_prior: 0, max_jump: 0, stiffness: none}\nconstraints:\n  - {name: lift, effector: rhand, chain: rclavicle, offset: [0, 1, 0]}\n' >"$T/indep.yaml"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/indep.yaml" -o "$T/i1.amc" --threads 1 --quiet
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/indep.yaml" -o "$T/i2.amc" --threads 2 --quiet
same_file "$T/i1.amc" "$T/i2.amc"

finish cli-quality
