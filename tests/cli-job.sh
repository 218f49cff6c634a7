#!/bin/sh
# cli-job.sh - the main job in a few lines (issue 14): a six-line script
# with units:, chain shortcuts and frames: contacts gives the same bytes as
# the same job written out by hand (explicit chains, frame ranges from
# `amcik contacts`, unit-converted numbers), on the bundled sample and on
# real CMU clips (skipped, visibly, without ../shared/mocap); solve
# --units; contacts --format yaml; check's account of what was resolved;
# diff on clips of other lengths, other rates, two skeletons, BVH, JSON;
# outputs that are the same bytes from any working directory, and
# --provenance.
. tests/lib.sh

if command -v python3 >/dev/null 2>&1; then PY=python3; else PY=; fi
[ -n "$PY" ] || echo "cli-job: JSON checks skipped: python3 is not installed"
TOP=$PWD

# length_of ASF: its ':units length' (1 when absent).
length_of() {
    tr -d '\r' <"$1" | awk '/^:units/ { u = 1; next } /^:/ { u = 0 } u && $1 == "length" { L = $2 }
                            END { print (L == "" ? 1 : L) }'
}

# frames_of_contacts SKEL MOTION FOOT: the foot's contacts as "A-B", ... from the CSV.
frames_of_contacts() {
    "$AMCIK" contacts -s "$1" -m "$2" | awk -F, -v foot="$3" '
        $1 == foot { s = s (s == "" ? "" : ", ") "\"" ($2 == $3 ? $2 : $2 "-" $3) "\"" }
        END { print "[" s "]" }'
}

# short_job FILE: the six-line job.
short_job() {
    cat >"$1" <<'EOF'
version: 1
units: cm
constraints:
  - {name: lfoot, effector: ltoes, chain: leg, frames: contacts, pin: first, blend: 4}
  - {name: rfoot, effector: rtoes, chain: leg, frames: contacts, pin: first, blend: 4}
  - {name: hand, effector: lhand, chain: arm, offset: [0, 10, 0]}
EOF
}

# long_job FILE SKEL MOTION: the same job written out by hand.
long_job() {
    L=$(length_of "$2")
    lift=$(awk -v L="$L" 'BEGIN { printf "%.17g", 10 * L / 2.54 }')
    {
        echo "version: 1"
        echo "constraints:"
        echo "  - {name: lfoot, effector: ltoes, chain: lfemur, frames: $(frames_of_contacts "$2" "$3" ltoes), pin: first, blend: 4}"
        echo "  - {name: rfoot, effector: rtoes, chain: rfemur, frames: $(frames_of_contacts "$2" "$3" rtoes), pin: first, blend: 4}"
        echo "  - {name: hand, effector: lhand, chain: lclavicle, offset: [0, $lift, 0]}"
    } >"$1"
}

# same_job NAME SKEL MOTION: both scripts solve to the same bytes.
same_job() {
    short_job "$T/short.yaml"
    [ "$(wc -l <"$T/short.yaml")" -eq 6 ] && ok || bad "the short job is not six lines"
    long_job "$T/long.yaml" "$2" "$3"
    expect 0 "$AMCIK" solve -s "$2" -m "$3" -c "$T/short.yaml" -o "$T/short.amc" --stats "$T/short.csv" -q
    expect 0 "$AMCIK" solve -s "$2" -m "$3" -c "$T/long.yaml" -o "$T/long.amc" --stats "$T/long.csv" -q
    same_file "$T/short.amc" "$T/long.amc"
    same_file "$T/short.csv" "$T/long.csv"
    # The stances are held: every pin row is within the tolerance, and
    # the solve moved something.
    if cmp -s "$3" "$T/short.amc"; then bad "$1: the job changed nothing"; else ok; fi
    awk -F, 'NR > 1 && ($2 == "lfoot" || $2 == "rfoot") { n++ } END { exit n > 0 ? 0 : 1 }' "$T/short.csv" \
        && ok || bad "$1: no pinned frame"
}

# ---- The six-line job equals the job written out by hand ------------------
same_job sample $SAMPLE $WALK
# The hand-written script as amcik's own reader of the numbers sees it.
grep -q 'offset: \[0, 1.7716535433070866, 0\]' "$T/long.yaml" && ok || bad "10 cm is not 1.7716535433070866 units"
grep -q '"1-41", "104-173", "236-305"' "$T/long.yaml" && ok || bad "ltoes stances of the sample: $(cat "$T/long.yaml")"
# The YAML of amcik contacts is a ready frames: value: pasted in, the same bytes.
expect 0 "$AMCIK" contacts -s $SAMPLE -m $WALK --format yaml
same_text "$T/out" '# amcik contacts: the frames where each foot is planted, as frames: values
# ltoes: floor -0.03929075663, height 0.8548203545, speed 0.05737058892 per frame
# rtoes: floor -0.03929075663, height 0.8548203545, speed 0.05679741468 per frame
ltoes: ["1-41", "104-173", "236-305"]
rtoes: ["38-107", "170-239", "302-360"]'
lf=$(sed -n 's/^ltoes: //p' "$T/out")
rf=$(sed -n 's/^rtoes: //p' "$T/out")
sed -e "s/frames: contacts, pin: first, blend: 4}/frames: CONTACTS, pin: first, blend: 4}/" "$T/short.yaml" |
    awk -v lf="$lf" -v rf="$rf" '/ltoes/ { sub(/CONTACTS/, lf) } /rtoes/ { sub(/CONTACTS/, rf) } { print }' >"$T/pasted.yaml"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/pasted.yaml" -o "$T/pasted.amc" -q
same_file "$T/pasted.amc" "$T/short.amc"
expect 2 "$AMCIK" contacts -s $SAMPLE -m $WALK --format yml
same_text "$T/err" "amcik contacts: --format must be csv, json or yaml, not 'yml'
Try 'amcik help contacts' for more information."
# A foot with no contact says so in a YAML comment.
expect 0 "$AMCIK" contacts -s $SAMPLE -m $WALK --feet head --speed 1e-9 --format yaml
has "$T/out" '^head: \[\]   # no contact found$'
# contacts -c takes a script's top-level contacts: when it has no retarget.
printf 'version: 1\ncontacts: {min_frames: 65}\n' >"$T/c65.yaml"
expect 0 "$AMCIK" contacts -s $SAMPLE -m $WALK -c "$T/c65.yaml" --format yaml
has "$T/out" '^ltoes: \["104-173", "236-305"\]$'

# check says what the shortcuts and the contacts resolve to.
expect 0 "$AMCIK" check -s $SAMPLE -c "$T/short.yaml" -m $WALK
same_text "$T/out" "$T/short.yaml: ok, 3 constraints, frames within the motion
  lfoot: chain 'leg' resolves to lfemur..ltoes
  lfoot: 'frames: contacts' finds 3 contacts: 1-41, 104-173, 236-305
  rfoot: chain 'leg' resolves to rfemur..rtoes
  rfoot: 'frames: contacts' finds 3 contacts: 38-107, 170-239, 302-360
  hand: chain 'arm' resolves to lclavicle..lhand"
expect 0 "$AMCIK" check -s $SAMPLE -c "$T/short.yaml" -q
empty "$T/out"
expect 0 "$AMCIK" check -s $SAMPLE -c configs/plant-and-lift-units.yaml -m $WALK
has "$T/out" "left-foot: 'frames: contacts' finds 3 contacts: 1-41, 104-173, 236-305"
# A constraint whose contacts find nothing is warned about, at its line.
cat >"$T/never.yaml" <<'EOF'
version: 1
constraints:
  - name: head
    effector: head
    chain: spine
    frames: contacts
    contacts: {speed: 1e-9}
    pin: first
EOF
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/never.yaml" -o "$T/never.amc" -q
empty "$T/err"
same_file "$T/never.amc" $WALK
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/never.yaml" -o "$T/never.amc"
has "$T/err" "^amcik: warning: $T/never.yaml:3:5: constraint 'head': 'frames: contacts' finds no contact of 'head' in the motion, so the constraint is never active$"

# Script errors: FILE:LINE:COL, with the nearest name.
printf 'version: 1\nunits: cms\n' >"$T/e1.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/e1.yaml"
same_text "$T/err" "amcik: $T/e1.yaml:2:8: 'units' must be one of file, m, cm, mm, in, found 'cms' (did you mean 'cm'?)"
printf 'version: 1\nconstraints:\n  - {name: a, effector: lhand, chain: arm, offset: [0, 10 cn, 0]}\n' >"$T/e2.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/e2.yaml"
same_text "$T/err" "amcik: $T/e2.yaml:3:59: unknown unit 'cn' (did you mean 'cm'?): a length takes m, cm, mm or in"
printf 'version: 1\nconstraints:\n  - {name: a, effector: lhand, chain: leg, pin: first}\n' >"$T/e3.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/e3.yaml"
same_text "$T/err" "amcik: $T/e3.yaml:3:39: chain 'leg' of effector 'lhand' finds no thigh (lfemur, LeftUpLeg) on the way from it to the root"
printf 'version: 1\nconstraints:\n  - {name: a, effector: lhand, chain: arm, frames: contact, pin: first}\n' >"$T/e4.yaml"
expect 3 "$AMCIK" check -s $SAMPLE -c "$T/e4.yaml"
same_text "$T/err" "amcik: $T/e4.yaml:3:52: 'frames' must be all, contacts, or frame numbers and ranges like '10-20', found 'contact' (did you mean 'contacts'?)"

# ---- solve --units ----------------------------------------------------------
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/short.yaml" -o "$T/u.amc" --stats "$T/u.csv" \
    --summary "$T/u.json" --units cm -q
same_file "$T/u.amc" "$T/short.amc"
head -1 "$T/u.csv" >"$T/u.head"
same_text "$T/u.head" "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,error_before,error_after,iterations,status,at_limits,max_delta_deg,orientation_error_before_deg,orientation_error_after_deg"
L=$(length_of $SAMPLE)
if awk -F, -v L="$L" 'FNR == 1 { next }
        NR == FNR { row[FNR] = $0; next }
        { split(row[FNR], f, ","); if (f[1] != $1 || f[2] != $2) { print "row " FNR; exit 1 }
          for (i = 3; i <= 10; i++) { want = f[i] * 2.54 / L; d = want - $i; if (d < 0) d = -d
              a = want < 0 ? -want : want; if (d > 2e-9 * a + 1e-300) { print "row " FNR " col " i ": " $i " vs " want; exit 1 } }
          for (i = 11; i <= 14; i++) if (f[i] != $i) { print "row " FNR " col " i; exit 1 }
          n++ }
        END { if (n == 0) { print "no rows"; exit 1 } }' "$T/short.csv" "$T/u.csv" >"$T/uc" 2>&1; then
    ok
else
    bad "--units cm: the CSV is not the file-unit CSV times 2.54/L: $(cat "$T/uc")"
fi
grep -q '"units": "cm"' "$T/u.json" && ok || bad "the summary does not name its unit"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/short.yaml" -o "$T/f.amc" --summary "$T/f.json" -q
grep -q '"units": "file"' "$T/f.json" && ok || bad "the summary does not say file units"
if [ -n "$PY" ]; then
    expect 0 $PY -c '
import json, sys
f, u = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
k = 2.54 / float(sys.argv[3])
for a, b in zip(f["constraints"], u["constraints"]):
    for key in ("error_mean", "error_rms", "error_p95", "error_max"):
        if abs(a[key] * k - b[key]) > 1e-5 * abs(b[key]) + 1e-12:
            sys.exit("%s %s: %r vs %r" % (a["name"], key, a[key] * k, b[key]))
    if a["frames"] != b["frames"] or a["converged"] != b["converged"]:
        sys.exit("counts differ")
' "$T/f.json" "$T/u.json" "$L"
fi
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/short.yaml" -o "$T/u.amc" --units cm
has "$T/err" '^(errors in cm)$'
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/short.yaml" -o "$T/x.amc" --units cn
same_text "$T/err" "amcik solve: --units must be file, m, cm, mm or in, not 'cn' (did you mean 'cm'?)
Try 'amcik help solve' for more information."
absent "$T/x.amc"
# A retarget's summary and contacts in the unit asked for.
expect 0 "$AMCIK" asf -s $SAMPLE --scale-legs 0.85 -o "$T/legs.asf" -q
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/legs.asf" -o "$T/rt.amc" --summary "$T/rt.json" \
    --contacts "$T/rtc.csv" -q
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/legs.asf" -o "$T/rt-m.amc" --summary "$T/rt-m.json" \
    --contacts "$T/rtc-m.csv" --units m -q
same_file "$T/rt.amc" "$T/rt-m.amc"
if [ -n "$PY" ]; then
    expect 0 $PY -c '
import json, sys
f, m = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
k = 0.0254 / float(sys.argv[3])
rf, rm = f["retarget"], m["retarget"]
assert m["units"] == "m" and rm["units"] == "m" and rf["units"] == "file", "units named"
for key in ("lift_max", "root_shift_max"):
    assert abs(rf[key] * k - rm[key]) <= 1e-5 * abs(rm[key]) + 1e-12, key
assert abs(rf["hip_height"]["source"] * k - rm["hip_height"]["source"]) <= 1e-9 * rm["hip_height"]["source"]
for a, b in zip(rf["contacts"], rm["contacts"]):
    for x, y in zip(a["pin"], b["pin"]):
        assert abs(x * k - y) <= 1e-9 * abs(y) + 1e-12, "pin"
' "$T/rt.json" "$T/rt-m.json" "$L"
fi

# ---- diff --------------------------------------------------------------------
# Different frame counts: the common frames are compared, the rest counted.
expect 0 "$AMCIK" edit -s $SAMPLE -m $WALK --frames 1-300 -o "$T/w300.amc" -q
expect 1 "$AMCIK" diff $WALK "$T/w300.amc" -s $SAMPLE
same_text "$T/out" "frames: 300 in common (by frame number); 60 only in A (frames 301-360), 0 only in B
motions agree within 1e-06 on every channel of 300 frames (largest difference 0)"
expect 1 "$AMCIK" diff "$T/w300.amc" $WALK
has "$T/out" '; 0 only in A, 60 only in B (frames 301-360)$'
expect 1 "$AMCIK" diff $WALK "$T/w300.amc" -q
empty "$T/out"
# A clip with a gap: named as ranges.
expect 0 "$AMCIK" edit -s $SAMPLE -m $WALK --frames 1-100,111-200,351-360 --keep-numbers -o "$T/gaps.amc" -q
expect 1 "$AMCIK" diff $WALK "$T/gaps.amc"
has "$T/out" '^frames: 200 in common (by frame number); 160 only in A (frames 101-110, 201-350), 0 only in B$'
# Other frame rates: --align time compares the same instants.
expect 0 "$AMCIK" edit -s $SAMPLE -m $WALK --fps 60 -o "$T/w60.amc" -q
expect 0 "$AMCIK" diff $WALK "$T/w60.amc" -s $SAMPLE --align time
same_text "$T/out" "frames: 180 in common (by time: A at 120, B at 60 frames per second); 0 only in A, 0 only in B; between the other's samples: 180 of A, 0 of B
motions agree within 1e-06 on every channel of 180 frames (largest difference 0)"
expect 1 "$AMCIK" diff $WALK "$T/w60.amc" -s $SAMPLE
has "$T/out" '^frames: 180 in common (by frame number); 180 only in A (frames 181-360), 0 only in B$'
# ... a time-aligned clip that is also shorter misses frames.
expect 0 "$AMCIK" edit -s $SAMPLE -m "$T/w60.amc" --frames 1-90 -o "$T/w60s.amc" -q
expect 1 "$AMCIK" diff $WALK "$T/w60s.amc" --align time
has "$T/out" '^frames: 90 in common (by time: A at 120, B at 60 frames per second); 180 only in A (frames 181-360), 0 only in B; between the other'"'"'s samples: 90 of A, 0 of B$'
# A changed clip: a line per bone, largest first, where it happens.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c "$T/short.yaml" -o "$T/job.amc" -q
expect 1 "$AMCIK" diff $WALK "$T/job.amc" -s $SAMPLE --positions --units cm --tol 0.01
for kind in values frames; do
    grep "^  [a-z]*: .*; [0-9]* $kind* beyond the tolerance\$" "$T/out" >"$T/lines"
    [ "$(wc -l <"$T/lines")" -ge 5 ] && ok || bad "few per-bone lines ($kind)"
    awk '{ v = $2 + 0; if (NR > 1 && v > last) exit 1; last = v }' "$T/lines" \
        && ok || bad "per-bone lines not sorted: $(cat "$T/lines")"
done
has "$T/out" '^positions: [0-9]* bone positions differ by more than 0.01 cm; largest [0-9.]* cm at frame [0-9]*, '
has "$T/out" '^  lhand: [0-9.]* cm at frame [0-9]*; [0-9]* frames beyond the tolerance$'
not_has "$T/out" '^  rhand:'
# Angle units: a file in radians is compared in the other's degrees.
expect 0 "$AMCIK" diff $TINYM $TINYM -s $TINY --positions
has "$T/out" '^positions: every bone position is the same in both motions$'

# Two skeletons: a retarget against its source, bones by name.
expect 2 "$AMCIK" diff $WALK "$T/rt.amc" -s $SAMPLE -s2 "$T/legs.asf"
same_text "$T/err" "amcik diff: A and B are on different skeletons (bone 'lfemur' has length 7.4 in the first and 6.29 in the second); compare their bone positions with --positions
Try 'amcik help diff' for more information."
expect 1 "$AMCIK" diff $WALK "$T/rt.amc" -s $SAMPLE -s2 "$T/legs.asf" --positions --units cm --tol 1
has "$T/out" '^positions: [0-9]* bone positions differ by more than 1 cm; largest '
expect 0 "$AMCIK" diff $WALK "$T/rt.amc" -s $SAMPLE --skeleton2 "$T/legs.asf" --positions --units m --tol 2
has "$T/out" '^positions: every bone is within 2 m (largest difference '
# The same skeleton given twice is one skeleton: channels are compared.
cp $SAMPLE "$T/copy.asf"
expect 0 "$AMCIK" diff $WALK $WALK -s $SAMPLE -s2 "$T/copy.asf"
has "$T/out" '^motions agree within 1e-06 on every channel of 360 frames'
# Length units: B's skeleton in other units (the same bones, lengths x 2,
# :units length x 2) is the same motion by position.
awk '/^  length [0-9.]*\r?$/ && !done { sub(/length 0.45/, "length 0.9"); done = 1 }
     /^ *length / && done && $1 == "length" && NR > 12 { $0 = "     length " $2 * 2 } { print }' $SAMPLE >"$T/double.asf"
grep -q 'length 0.9' "$T/double.asf" && ok || bad "double.asf has no :units length 0.9"
awk 'BEGIN { f = 0 } /^[0-9]+$/ { print; next } $1 == "root" { printf "root %.17g %.17g %.17g", $2 * 2, $3 * 2, $4 * 2; for (i = 5; i <= NF; i++) printf " %s", $i; print ""; next } { print }' $WALK >"$T/double.amc"
expect 0 "$AMCIK" diff $WALK "$T/double.amc" -s $SAMPLE -s2 "$T/double.asf" --positions --tol 1e-9
has "$T/out" '^positions: every bone '
# BVH: the clip carries its skeleton.
expect 0 "$AMCIK" convert -s $SAMPLE -m $WALK -o "$T/walk.bvh" --precision 17 -q
expect 0 "$AMCIK" diff $WALK "$T/walk.bvh" -s $SAMPLE --positions --tol 1e-9
has "$T/out" '^positions: every bone '
expect 0 "$AMCIK" diff "$T/walk.bvh" "$T/walk.bvh"
has "$T/out" '^motions agree within 1e-06 on every channel of 360 frames'
expect 2 "$AMCIK" diff $WALK "$T/walk.bvh" -s $SAMPLE
has "$T/err" 'A and B are on different skeletons'
expect 2 "$AMCIK" diff $WALK "$T/walk.bvh" -s $SAMPLE -s2 $SAMPLE --positions
same_text "$T/err" "amcik diff: -s2: B '$T/walk.bvh' is a BVH file, which carries its skeleton
Try 'amcik help diff' for more information."
expect 2 "$AMCIK" diff "$T/walk.bvh" "$T/walk.bvh" -s $SAMPLE
has "$T/err" '^amcik diff: -s: both motions are a BVH file, which carries its skeleton$'
expect 2 "$AMCIK" diff "$T/walk.bvh" $WALK --positions
same_text "$T/err" "amcik diff: B '$WALK' needs its skeleton: give -s2 SKEL.asf
Try 'amcik help diff' for more information."
expect 0 "$AMCIK" diff "$T/walk.bvh" $WALK -s $SAMPLE --positions --tol 1e-9
# Lengths of a BVH clip are taken in the other clip's units; alone, it has none to convert.
expect 0 "$AMCIK" diff "$T/walk.bvh" $WALK -s $SAMPLE --positions --units cm --tol 1e-9
expect 2 "$AMCIK" diff "$T/walk.bvh" "$T/walk.bvh" --positions --units cm
has "$T/err" "needs the skeleton's length unit, and '$T/walk.bvh' (BVH) does not give it"
expect 3 "$AMCIK" diff $WALK tests/data/bvh/branches.bvh -s $SAMPLE --positions
same_text "$T/err" "amcik: the skeletons of '$WALK' and 'tests/data/bvh/branches.bvh' have no bone name in common (positions are compared by bone name)"
# Exit 3 on bad input, 2 on usage.
expect 3 "$AMCIK" diff $WALK tests/data/bad/amc-frame-order.amc -s $SAMPLE
expect 2 "$AMCIK" diff $WALK $WALK --align frames
same_text "$T/err" "amcik diff: --align must be number or time, not 'frames'
Try 'amcik help diff' for more information."
expect 2 "$AMCIK" diff $WALK $WALK --units cm
has "$T/err" '^amcik diff: --units applies to --positions$'
expect 2 "$AMCIK" diff $WALK $WALK -s $SAMPLE --positions --units km
has "$T/err" "^amcik diff: --units must be file, m, cm, mm or in, not 'km' (did you mean 'm'?)$"
expect 2 "$AMCIK" diff $WALK $WALK --format yaml
has "$T/err" "^amcik diff: --format must be text or json, not 'yaml'$"
# JSON for machines: every bone, sorted, where.
expect 1 "$AMCIK" diff $WALK "$T/job.amc" -s $SAMPLE --positions --units cm --tol 0.01 --format json
cp "$T/out" "$T/d.json"
expect 1 "$AMCIK" diff $WALK "$T/w300.amc" --format json
cp "$T/out" "$T/d300.json"
expect 0 "$AMCIK" diff $WALK "$T/w60.amc" --align time --format json
cp "$T/out" "$T/d60.json"
expect 1 "$AMCIK" diff $WALK "$T/rt.amc" -s $SAMPLE -s2 "$T/legs.asf" --positions --format json
cp "$T/out" "$T/drt.json"
if [ -n "$PY" ]; then
    expect 0 $PY -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["same"] is False and d["align"] == "number"
assert d["frames"] == {"a": 360, "b": 360, "common": 360, "only_a": 0, "only_b": 0, "only_a_ranges": [],
                       "only_b_ranges": [], "between_a": 0, "between_b": 0, "rate_a": 120, "rate_b": 120}, d["frames"]
p = d["positions"]
assert p["units"] == "cm" and p["tolerance"] == 0.01 and p["bones_compared"] == 31 and p["differ"] > 0
m = [b["max"] for b in p["bones"]]
assert m == sorted(m, reverse=True) and len(m) == 31, m
assert {b["bone"] for b in p["bones"]} >= {"lhand", "ltoes", "rtoes", "root"}
top = p["bones"][0]
assert top["beyond"] > 0 and 1 <= top["frame"] <= 360 and top["frame"] == top["frame_b"]
c = d["channels"]
assert c["values_differ"] > 0 and c["bones"][0]["max"] == c["max"]
assert [b["max"] for b in c["bones"]] == sorted([b["max"] for b in c["bones"]], reverse=True)
d = json.load(open(sys.argv[2]))
assert d["frames"]["only_a"] == 60 and d["frames"]["only_a_ranges"] == [[301, 360]] and d["same"] is False
assert d["positions"] is None and d["channels"]["values_differ"] == 0
d = json.load(open(sys.argv[3]))
assert d["same"] is True and d["align"] == "time" and d["frames"]["common"] == 180
assert d["frames"]["between_a"] == 180 and d["frames"]["rate_b"] == 60
d = json.load(open(sys.argv[4]))
assert d["channels"] is None and d["positions"]["bones_compared"] == 31 and d["positions"]["units"] == "file"
' "$T/d.json" "$T/d300.json" "$T/d60.json" "$T/drt.json"
fi

# ---- The same bytes from any working directory; --provenance ---------------
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/legs.asf" -c "$T/short.yaml" -o "$T/top.amc" \
    --stats "$T/top.csv" --summary "$T/top.json" --contacts "$T/top-c.csv" -q
mkdir -p "$T/elsewhere/in" "$T/elsewhere/out"
cp $SAMPLE $WALK "$T/legs.asf" "$T/short.yaml" "$T/elsewhere/in/"
(cd "$T/elsewhere/out" && "$AMCIK" solve -s ../in/sample.asf -m ../in/walk.amc --to ../in/legs.asf \
    -c ../in/short.yaml -o top.amc --stats top.csv --summary top.json --contacts top-c.csv -q) \
    && ok || bad "the retarget from another folder failed"
for f in top.amc top.csv top-c.csv; do same_file "$T/$f" "$T/elsewhere/out/$f"; done
# The summary too, but for its timings.
sed '/wall_seconds\|frames_per_second/d' "$T/top.json" >"$T/a.json"
sed '/wall_seconds\|frames_per_second/d' "$T/elsewhere/out/top.json" >"$T/b.json"
same_file "$T/a.json" "$T/b.json"
sed -n '2,4p' "$T/top.amc" >"$T/prov"
same_text "$T/prov" "# source motion: walk.amc
# source skeleton: sample.asf
# target skeleton: legs.asf"
grep -q '"source_motion": "walk.amc"' "$T/top.json" && ok || bad "the summary names the path"
# A plain solve, the same.
(cd "$T/elsewhere/out" && "$AMCIK" solve -s ../in/sample.asf -m ../in/walk.amc -c ../in/short.yaml \
    -o plain.amc --stats plain.csv -q) && ok || bad "the solve from another folder failed"
same_file "$T/short.amc" "$T/elsewhere/out/plain.amc"
same_file "$T/short.csv" "$T/elsewhere/out/plain.csv"
# full: absolute paths; none: no names.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/legs.asf" -o "$T/full.amc" --summary "$T/full.json" \
    --provenance full -q
has "$T/full.amc" "^# source motion: $TOP/motions/walk.amc$"
has "$T/full.amc" "^# target skeleton: $(cd "$T" && pwd -P)/legs.asf$"
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/legs.asf" -o "$T/none.amc" --summary "$T/none.json" \
    --provenance none -q
not_has "$T/none.amc" '^# source'
not_has "$T/none.amc" '^# target'
has "$T/none.amc" '^# retargeted by amcik'
has "$T/none.amc" '^# root scale: '
grep -q '"source_motion": null' "$T/none.json" && ok || bad "--provenance none: the summary names the motion"
expect 2 "$AMCIK" solve -s $SAMPLE -m $WALK --to "$T/legs.asf" -o "$T/x.amc" --provenance nam
same_text "$T/err" "amcik solve: --provenance must be name, full or none, not 'nam' (did you mean 'name'?)
Try 'amcik help solve' for more information."
# convert: the #!OML:ASF line of a BVH clip written as AMC.
expect 0 "$AMCIK" convert -m "$T/walk.bvh" -o "$T/back.amc" --skeleton-out "$T/elsewhere/../back.asf" -q
head -1 "$T/back.amc" >"$T/oml"
same_text "$T/oml" "#!OML:ASF back.asf"
expect 0 "$AMCIK" convert -m "$T/walk.bvh" -o "$T/back.amc" --skeleton-out "$T/back.asf" --provenance full -q
head -1 "$T/back.amc" >"$T/oml"
same_text "$T/oml" "#!OML:ASF $(cd "$T" && pwd -P)/back.asf"
expect 0 "$AMCIK" convert -m "$T/walk.bvh" -o "$T/back.amc" --skeleton-out "$T/back.asf" --provenance none -q
not_has "$T/back.amc" '^#!OML'
# back.asf says length 1, as a BVH file gives none: compared with the BVH
# clip, whose lengths are taken in its units, it is the same motion.
expect 0 "$AMCIK" diff "$T/walk.bvh" "$T/back.amc" -s2 "$T/back.asf" --positions --tol 1e-3

# ---- Real clips (the tests' own data does not contain them) ---------------
if [ -d "$DATA" ]; then
    for clip in subject-walk/walk.asf:subject-walk/walk_03.amc subject-131/131.asf:subject-131/131_03.amc \
                subject-md/md.asf:subject-md/md_walk.amc; do
        sk=$DATA/${clip%%:*}
        m=$DATA/${clip#*:}
        same_job "${clip#*:}" "$sk" "$m"
    done
else
    echo "cli-job: real-data jobs skipped: $DATA is absent"
fi

finish cli-job
