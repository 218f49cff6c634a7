#!/bin/sh
# demo.sh - `make demo`: the main job on the bundled sample.  Solves the walk
# with feet planted over their stance phases, toes above the floor and hands lifted, writes out/ (the edited AMC, the
# statistics, the summary and the HTML report out/report.html) and prints the
# summary.
set -eu
AMCIK=${1:-./amcik}
mkdir -p out
echo "amcik: solving motions/walk.amc with configs/demo-walk.yaml"
"$AMCIK" solve -s motions/sample.asf -m motions/walk.amc -c configs/demo-walk.yaml \
    -o out/walk-solved.amc --stats out/walk-stats.csv --summary out/walk-summary.json \
    --report out/report.html
echo
echo "amcik: wrote out/walk-solved.amc, out/walk-stats.csv and out/walk-summary.json"
echo "amcik: the report of the run: out/report.html (open it in a browser: $(pwd)/out/report.html)"
echo "amcik: what changed against the source:"
"$AMCIK" diff motions/walk.amc out/walk-solved.amc -s motions/sample.asf --positions | tail -n 2 || true
echo
cat out/walk-summary.json
echo
echo "amcik: report of the run: out/report.html"
