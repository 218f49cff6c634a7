#!/bin/sh
# docs.sh - `make docs`: the README's pictures, drawn by amcik itself from
# the bundled sample: the demo's solve of the walk (configs/demo-walk.yaml)
# shown by amcik plot.  Deterministic, so the committed files only change
# when amcik's drawing or solving does (tests/cli-report.sh checks them).
set -eu
AMCIK=${1:-./amcik}
OUT=${2:-docs}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/amcik-docs.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
"$AMCIK" solve -s motions/sample.asf -m motions/walk.amc -c configs/demo-walk.yaml \
    -o "$TMP/walk.amc" --stats "$TMP/walk.csv" -q -j 1
"$AMCIK" plot -s motions/sample.asf -m motions/walk.amc --compare "$TMP/walk.amc" \
    --stats "$TMP/walk.csv" --channels 4 --sheet-frames 6 -o "$TMP/plots" -q
mkdir -p "$OUT"
for f in sheet feet-height channels; do
    cp "$TMP/plots/$f.svg" "$OUT/report-$f.svg"
done
echo "amcik: wrote $OUT/report-sheet.svg, $OUT/report-feet-height.svg and $OUT/report-channels.svg"
