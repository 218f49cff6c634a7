#!/bin/sh
# cli-report.sh - amcik report, amcik plot and solve --report through the
# command line: usage and input errors with exact messages, the statistics
# CSV read strictly, all-or-nothing outputs, the SVG pictures well formed
# (xmllint) and drawn where their numbers say (rsvg-convert, cairo PNG),
# and the HTML report opened in headless Chromium: no console error, the
# figure where FK and the player's camera put it, another frame elsewhere.
# Tools that are absent skip visibly; tests/pixels.py reads the PNGs.
. tests/lib.sh

PIX="python3 tests/pixels.py"
have() { command -v "$1" >/dev/null 2>&1; }
skip() { echo "cli-report: skipped: $*"; }

# The demo's solve of the bundled walk: the inputs of most tests below.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c configs/demo-walk.yaml -o "$T/walk.amc" \
    --stats "$T/walk.csv" --summary "$T/walk.json" -q

# --- usage ----------------------------------------------------------------
expect 0 "$AMCIK" --help
has "$T/out" '^  report '
has "$T/out" '^  plot '
expect 2 "$AMCIK" report -s $SAMPLE
same_text "$T/err" "amcik report: needs -m MOTION (an AMC motion with -s SKEL.asf, or a BVH clip)
Try 'amcik help report' for more information."
expect 2 "$AMCIK" report -s $SAMPLE -m $WALK --to $SAMPLE
has "$T/err" "^amcik report: --to needs --compare RESULT.amc"
expect 2 "$AMCIK" report -s $SAMPLE -m $WALK --channels 0
has "$T/err" "option '--channels' needs an integer from 1 to 10000, not '0'"
expect 2 "$AMCIK" report -s $SAMPLE -m $WALK --feet ltoe
has "$T/err" "^amcik report: --feet: no bone 'ltoe' (did you mean 'ltoes'?)"
expect 2 "$AMCIK" report -s $SAMPLE -m $WALK --speed 0
has "$T/err" "option '--speed' needs 'auto' or a number > 0, not '0'"
expect 2 "$AMCIK" plot -s $SAMPLE -m $WALK
same_text "$T/err" "amcik plot: needs -o DIR, the folder for the pictures
Try 'amcik help plot' for more information."
expect 2 "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/p" --format bmp
has "$T/err" "^amcik plot: --format must be svg or png, not 'bmp'"
expect 2 "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/p" --scale 2
has "$T/err" "^amcik plot: --scale is for --format png"
absent "$T/p"
expect 0 "$AMCIK" help report
has "$T/out" '^Usage: amcik report'
expect 0 "$AMCIK" help solve
has "$T/out" '--report FILE'

# --- the statistics CSV, read strictly -------------------------------------
H='frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,error_before,error_after,iterations,status,at_limits,max_delta_deg'
bad_stats() {  # bad_stats BODY MESSAGE: the report refuses the CSV with MESSAGE
    printf '%s\n' "$1" >"$T/bad.csv"
    expect 3 "$AMCIK" report -s $SAMPLE -m $WALK --compare "$T/walk.amc" --stats "$T/bad.csv" -q -o "$T/bad.html"
    same_text "$T/err" "amcik: $T/bad.csv:$2"
    absent "$T/bad.html"
}
bad_stats 'frame,constraint' "1:17: header ends after 'constraint'; expected ',target_x'"
bad_stats 'frame,name,target_x' "1:7: header field 2 is 'name', expected 'constraint'"
bad_stats "$H
1,lfoot,1,2,3,1,2,3,0.5,0.1,3,converged,0" "2:42: row has 13 fields, expected 14 (max_delta_deg missing)"
bad_stats "$H
1,lfoot,1,2,x3,1,2,3,0.5,0.1,3,converged,0,2" "2:13: target_z 'x3' is not a number"
bad_stats "$H
1,lfoot,1,2,3,1,2,3,0.5,-0.1,3,converged,0,2" "2:25: error_after -0.1 is negative"
bad_stats "$H
1,lfoot,1,2,3,1,2,3,0.5,0.1,3,done,0,2" "2:31: status 'done' is not converged, unreachable, max_iterations or singular"
bad_stats "$H
1,lfoot,1,2,3,1,2,3,0.5,0.1,3.5,converged,0,2" "2:29: iterations '3.5' is not a whole number >= 0"
bad_stats "$H
2,lfoot,1,2,3,1,2,3,0.5,0.1,3,converged,0,2
1,lfoot,1,2,3,1,2,3,0.5,0.1,3,converged,0,2" "3:1: frame 1 after frame 2: rows must be in frame order"
bad_stats "$H
1,lfoot,1,2,3,1,2,3,0.5,0.1,3,converged,0,2
1,\"lfoot\",1,2,3,1,2,3,0.5,0.1,3,converged,0,2" "3:3: constraint 'lfoot' appears twice in frame 1 (first at line 2)"
bad_stats "$H
1,lf\"oot,1,2,3,1,2,3,0.5,0.1,3,converged,0,2" "2:5: '\"' inside an unquoted field"
bad_stats "$H
1,\"lfoot,1,2" "2:3: quoted field has no closing '\"'"
bad_stats "$H

1,lfoot,1,2,3,1,2,3,0.5,0.1,3,converged,0,2" "2:1: blank line"
bad_stats "$H
999,lfoot,1,2,3,1,2,3,0.5,0.1,3,converged,0,2" "2:1: frame 999 is not a frame of '$T/walk.amc'"
# RFC 4180 quoting: a quoted name with a comma and a doubled quote, CRLF ends.
printf '%s\r\n1,"left, ""foot""",1,2,3,1,2,3,0.5,0.1,3,converged,0,2\r\n' "$H" >"$T/quoted.csv"
expect 0 "$AMCIK" plot -s $SAMPLE -m $WALK --compare "$T/walk.amc" --stats "$T/quoted.csv" -o "$T/quoted"
has "$T/quoted/errors.svg" 'left, &quot;foot&quot;: error'

# --- other inputs ---------------------------------------------------------
printf '{"frames": 3,}\n' >"$T/bad.json"
expect 3 "$AMCIK" report -s $SAMPLE -m $WALK --summary "$T/bad.json" -q
same_text "$T/err" "amcik: $T/bad.json:1:14: trailing comma, found '}'"
printf '{"a": 1, "a": 2}' >"$T/dup.json"
expect 3 "$AMCIK" report -s $SAMPLE -m $WALK --summary "$T/dup.json" -q
same_text "$T/err" "amcik: $T/dup.json:1:10: member 'a' appears twice in one object"
expect 3 "$AMCIK" report -s $SAMPLE -m $WALK --compare motions/jump.amc -q -o "$T/x.html"
same_text "$T/err" "amcik: motions/jump.amc: the result has 240 frames (1-240) but the source 360 (1-360): not its result"
absent "$T/x.html"
expect 2 "$AMCIK" report -s $SAMPLE -m $WALK -o $WALK
has "$T/err" "^amcik report: -o: refusing to write over the input -m 'motions/walk.amc'$"
expect 0 "$AMCIK" report -s $TINY -m $TINYM -o "$T/tiny.html"
has "$T/err" "^amcik: note: the skeleton has no toes or feet by any name amcik knows (ltoes, LeftToeBase, ...): no feet pictures"

# --- the report's page: self-contained, deterministic ------------------------
expect 0 "$AMCIK" report -s $SAMPLE -m $WALK --compare "$T/walk.amc" --stats "$T/walk.csv" \
    --summary "$T/walk.json" -o "$T/walk.html"
empty "$T/err"
has "$T/walk.html" '^<!DOCTYPE html>'
has "$T/walk.html" '<svg xmlns="http://www.w3.org/2000/svg"'
not_has "$T/walk.html" '<link\|<img\|@import\|url(\| src=\|https:'
if grep -o 'http://[^"]*' "$T/walk.html" | grep -v '^http://www.w3.org/2000/svg$' >"$T/urls"; then
    bad "the report names a URL: $(head -n 1 "$T/urls")"
else ok; fi
has "$T/walk.html" '<th>max_extra_jump_deg</th>'
expect 0 "$AMCIK" report -s $SAMPLE -m $WALK --compare "$T/walk.amc" --stats "$T/walk.csv" \
    --summary "$T/walk.json" -o "$T/again.html"
same_file "$T/walk.html" "$T/again.html"
# solve --report writes the report that amcik report writes from its files.
expect 0 "$AMCIK" solve -s $SAMPLE -m $WALK -c configs/demo-walk.yaml -o "$T/walk.amc" \
    --stats "$T/walk.csv" --summary "$T/walk2.json" --report "$T/solve.html" -q
expect 0 "$AMCIK" report -s $SAMPLE -m $WALK --compare "$T/walk.amc" --stats "$T/walk.csv" \
    --summary "$T/walk2.json" -o "$T/files.html"
same_file "$T/solve.html" "$T/files.html"

# --- plot: the fixed file names, all or nothing --------------------------------
expect 0 "$AMCIK" plot -s $SAMPLE -m $WALK --compare "$T/walk.amc" --stats "$T/walk.csv" -o "$T/plots"
same_text "$T/out" "$T/plots/feet-height.svg
$T/plots/feet-speed.svg
$T/plots/errors.svg
$T/plots/iterations.svg
$T/plots/channels.svg
$T/plots/sheet.svg"
expect 0 "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/src" -q
empty "$T/out"
if [ "$(ls "$T/src" | tr '\n' ' ')" = "feet-height.svg feet-speed.svg sheet.svg " ]; then ok; else bad "source-only plots: $(ls "$T/src")"; fi
: >"$T/file"
expect 4 "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/file"
same_text "$T/err" "amcik: $T/file: not a folder"
mkdir "$T/ro"
if [ "$(id -u)" -ne 0 ]; then
    chmod 555 "$T/ro"
    expect 4 "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/ro"
    if [ -z "$(ls -A "$T/ro")" ]; then ok; else bad "a failed plot left files"; fi
fi

# --- SVG: well formed, and drawn where the numbers say ------------------------
if have xmllint; then
    for f in "$T"/plots/*.svg; do
        if xmllint --noout "$f" 2>"$T/xerr"; then ok; else bad "xmllint $f: $(head -n 1 "$T/xerr")"; fi
    done
else
    skip "xmllint not installed (libxml2-utils)"
fi
# Known points: the ltoes height of frames 1, 60, 150, 300 (FK), on the
# source-only picture (one curve, the source's colour); the iterations of
# the first constraint from the CSV; the result curve of the first moved
# channel from the result AMC.
"$AMCIK" fk -s $SAMPLE -m $WALK --bones ltoes --frames 1,60,150,300 | tail -n +2 | cut -d, -f1,4 >"$T/toes"
$PIX svgmap "$T/src/feet-height.svg" 0 <"$T/toes" >"$T/toes.px"
first=$(sed -n 2p "$T/walk.csv" | cut -d, -f2)
grep ",$first," "$T/walk.csv" | awk -F, 'NR % 37 == 1 { print $1 "," $11 }' >"$T/iters"
$PIX svgmap "$T/plots/iterations.svg" "$first: iterations" <"$T/iters" >"$T/iters.px"
chan=$(grep -o 'lradius rx' "$T/plots/channels.svg" | head -n 1)
if [ "$chan" = "lradius rx" ] && grep -q '>lradius rx (degrees)' "$T/plots/channels.svg"; then ok; else bad "channels.svg: the first panel is not 'lradius rx'"; fi
awk '$1 ~ /^[0-9]+$/ { f = $1 } $1 == "lradius" && f % 45 == 10 { print f "," $2 }' "$T/walk.amc" >"$T/radius"
$PIX svgmap "$T/plots/channels.svg" 0 <"$T/radius" >"$T/radius.px"
if have rsvg-convert; then
    rsvg-convert "$T/src/feet-height.svg" -o "$T/feet.png" && ok || bad "rsvg-convert feet-height.svg"
    rsvg-convert "$T/plots/iterations.svg" -o "$T/iters.png" && ok || bad "rsvg-convert iterations.svg"
    rsvg-convert "$T/plots/channels.svg" -o "$T/channels.png" && ok || bad "rsvg-convert channels.svg"
    for f in "$T"/plots/*.svg; do
        rsvg-convert "$f" -o "$T/r.png" && $PIX blank "$T/r.png" && ok || bad "$f renders blank"
    done
    if $PIX near "$T/feet.png" 1f77b4 1.6 60 $(cat "$T/toes.px"); then ok; else bad "feet-height: the curve misses the toes' heights"; fi
    if $PIX near "$T/iters.png" 9467bd 1.6 60 $(cat "$T/iters.px"); then ok; else bad "iterations: the curve misses the CSV's values"; fi
    if $PIX near "$T/channels.png" d62728 1.6 60 $(cat "$T/radius.px"); then ok; else bad "channels: the result curve misses the AMC's values"; fi
    # A point off the curve must miss (the test can fail).
    echo "60,5" | $PIX svgmap "$T/src/feet-height.svg" 0 >"$T/off.px"
    if $PIX near "$T/feet.png" 1f77b4 1.6 60 $(cat "$T/off.px") >/dev/null; then bad "an off-curve point matched"; else ok; fi
else
    skip "rsvg-convert not installed (librsvg2-bin)"
fi
# PNG through cairo: the same picture, the same mapping at --scale 1.
expect 0 "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/png" --format png --scale 1 -q
if [ "$(ls "$T/png" | tr '\n' ' ')" = "feet-height.png feet-speed.png sheet.png " ]; then ok; else bad "png plots: $(ls "$T/png")"; fi
if $PIX near "$T/png/feet-height.png" 1f77b4 1.6 60 $(cat "$T/toes.px"); then ok; else bad "cairo feet-height: the curve misses the toes' heights"; fi
$PIX blank "$T/png/sheet.png" && ok || bad "cairo sheet.png is blank"
# cairo is opened on demand (canvas.c): no command maps it at start-up, and
# where it cannot be loaded a PNG picture fails with the reason (exit 4,
# nothing written) while SVG goes on.  The library is hidden by binding
# /dev/null over it in a mount namespace of this test's own (needs root).
case "$(ldd "$AMCIK" 2>/dev/null)" in *libcairo*) bad "amcik links cairo at start-up" ;; *) ok ;; esac
CAIRO_SO=$(ldconfig -p 2>/dev/null | awk '/libcairo\.so\.2 /{print $NF; exit}')
if [ -n "$CAIRO_SO" ] && unshare --mount true 2>/dev/null; then
    hide_cairo() { unshare --mount sh -c 'mount --bind /dev/null "$0" && exec "$@"' "$CAIRO_SO" "$@"; }
    expect 4 hide_cairo "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/nocairo" --format png -q
    has "$T/err" "^amcik: PNG pictures need the cairo library: $CAIRO_SO: "
    [ ! -e "$T/nocairo" ] && ok || bad "a failed PNG plot left $T/nocairo"
    expect 0 hide_cairo "$AMCIK" plot -s $SAMPLE -m $WALK -o "$T/nocairo" --format svg -q
    [ -s "$T/nocairo/sheet.svg" ] && ok || bad "an SVG plot without cairo wrote no sheet.svg"
else
    skip "cairo missing at run time: needs libcairo.so.2 and unshare --mount (root)"
fi

# --- the player in headless Chromium ------------------------------------------
CHROME=
for c in chromium chromium-browser; do have $c && CHROME=$c && break; done
chrome() {
    $CHROME --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --user-data-dir="$T/chrome" --virtual-time-budget=3000 "$@"
}
if [ -n "$CHROME" ]; then
    expect 0 "$AMCIK" report -s $SAMPLE -m $WALK -o "$T/src.html"
    # No console message, and the page says it drew frame 60.
    chrome --enable-logging=stderr --v=0 --dump-dom "file://$T/walk.html#frame=60&view=front" >"$T/dom" 2>"$T/chrome.err"
    if grep CONSOLE "$T/chrome.err" >"$T/console"; then bad "console: $(head -n 2 "$T/console")"; else ok; fi
    has "$T/dom" '<div id="amcik-status" hidden="" data-frame="60" data-state="ready">'
    # The figure where FK and the documented front camera put its joints.
    for frame in 60 150; do
        "$AMCIK" fk -s $SAMPLE -m $WALK --frames $frame --bones root,head,lhand,rhand,ltoes,rtoes,lradius,rtibia |
            tail -n +2 | cut -d, -f3-5 >"$T/joints$frame"
        [ $frame = 60 ] && target=$(head -n 1 "$T/joints60")
        $PIX project 640 480 40 "$target" 100 0 0 <"$T/joints$frame" >"$T/joints$frame.px"
        chrome --window-size=640,480 --screenshot="$T/shot$frame.png" \
            "file://$T/src.html#frame=$frame&view=front&target=$target&dist=100&player" >/dev/null 2>&1
        if $PIX near "$T/shot$frame.png" 1f77b4 2 40 $(cat "$T/joints$frame.px"); then ok; else bad "frame $frame: joints not where FK puts them"; fi
    done
    # Seeking moved the figure: frame 150's joints are not frame 60's picture.
    if cmp -s "$T/shot60.png" "$T/shot150.png"; then bad "frames 60 and 150 look the same"; else ok; fi
    if $PIX near "$T/shot60.png" 1f77b4 2 40 $(sed -n 4p "$T/joints150.px") >/dev/null; then bad "frame 150's hand is drawn at frame 60"; else ok; fi
    # With the result: its joints in the result's colour (drawn over the source).
    "$AMCIK" fk -s $SAMPLE -m "$T/walk.amc" --frames 60 --bones head,lhand,rhand | tail -n +2 | cut -d, -f3-5 |
        $PIX project 640 480 40 "$target" 100 0 0 >"$T/res.px"
    chrome --window-size=640,480 --screenshot="$T/res.png" \
        "file://$T/walk.html#frame=60&view=front&target=$target&dist=100&player" >/dev/null 2>&1
    if $PIX near "$T/res.png" d62728 2 40 $(cat "$T/res.px"); then ok; else bad "the result's joints are not where FK puts them"; fi
else
    skip "chromium not installed"
fi

# --- the README's pictures are amcik's current output -----------------------
sh tools/docs.sh "$AMCIK" "$T/docs" >/dev/null 2>"$T/docs.err" || bad "tools/docs.sh: $(head -n 1 "$T/docs.err")"
for f in docs/*.svg; do same_file "$f" "$T/docs/${f#docs/}"; done

# --- the largest real clip: at most 2 MB with everything shown ----------------
A=$DATA/subject-a
if [ -f "$A/acrobatics.amc" ] && [ -f "$DATA/subject-md/md.asf" ]; then
    expect 0 "$AMCIK" solve -s "$A/skeleton.asf" -m "$A/acrobatics.amc" --to "$DATA/subject-md/md.asf" \
        -o "$T/acro.amc" --stats "$T/acro.csv" --summary "$T/acro.json" --report "$T/acro.html" -q
    size=$(wc -c <"$T/acro.html")
    if [ "$size" -le 2000000 ]; then ok; else bad "acrobatics report is $size bytes (more than 2 MB)"; fi
    if [ -n "$CHROME" ]; then
        chrome --enable-logging=stderr --v=0 --dump-dom "file://$T/acro.html#frame=1000" >"$T/dom" 2>"$T/chrome.err"
        if grep CONSOLE "$T/chrome.err" >"$T/console"; then bad "acrobatics console: $(head -n 2 "$T/console")"; else ok; fi
        has "$T/dom" 'data-frame="1000" data-state="ready"'
    fi
else
    skip "acrobatics size test: ../shared/mocap is absent"
fi

finish cli-report
