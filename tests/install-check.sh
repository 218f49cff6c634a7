#!/bin/sh
# install-check.sh PREFIX OUTDIR "CC FLAGS" AMCIK - the library as installed
# (make install-check): examples/fk_print.c compiled against PREFIX only,
# through pkg-config (PKG_CONFIG_PATH points into PREFIX), linked with the
# shared library and with the static one, each run and compared byte for
# byte with `amcik fk --bones` on the bundled sample and, when present, a
# real clip.
set -u
prefix=$1 out=$2 cc=$3 amcik=$4
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
mkdir -p "$out"
libdir=$(pkg-config --variable=libdir amcik) || { echo "install-check: pkg-config finds no amcik" >&2; exit 1; }
[ "$libdir" = "$prefix/lib" ] && ok || bad "libdir is '$libdir'"
[ "$(pkg-config --modversion amcik)" = "$("$amcik" --version | cut -d' ' -f2)" ] && ok || bad "amcik.pc has another version"
for f in libamcik.a libamcik.so libamcik.so.0 include/amcik/clip.h include/amcik/resample.h; do
    case $f in include/*) p="$prefix/$f" ;; *) p="$libdir/$f" ;; esac
    [ -e "$p" ] && ok || bad "$p is not installed"
done
# Compiled in OUTDIR from a copy, so that no header of the source tree is near.
cp examples/fk_print.c "$out/fk_print.c"
if $cc -o "$out/fk_shared" "$out/fk_print.c" $(pkg-config --cflags --libs amcik) 2>"$out/cc.err"; then ok; else bad "shared link: $(head -n 3 "$out/cc.err")"; fi
if $cc -o "$out/fk_static" "$out/fk_print.c" $(pkg-config --cflags amcik) -L"$libdir" \
    -Wl,-Bstatic -lamcik -Wl,-Bdynamic -Wl,--as-needed $(pkg-config --static --libs amcik) 2>"$out/cc.err"; then
    ok
else
    bad "static link: $(head -n 3 "$out/cc.err")"
fi
if command -v readelf >/dev/null 2>&1; then
    readelf -d "$out/fk_shared" | grep -q 'NEEDED.*libamcik\.so\.0' && ok || bad "fk_shared does not load libamcik.so.0"
    readelf -d "$out/fk_static" | grep -q 'NEEDED.*libamcik' && bad "fk_static loads libamcik" || ok
    readelf -d "$libdir/libamcik.so.0" | grep -q 'SONAME.*libamcik\.so\.0\]' && ok || bad "no soname libamcik.so.0"
else
    echo "install-check: library checks skipped: readelf not installed"
fi
compare() {
    "$amcik" fk -s "$1" -m "$2" --bones "$3" >"$out/want.csv" 2>"$out/err" || { bad "amcik fk on $2"; return; }
    LD_LIBRARY_PATH="$libdir" "$out/fk_shared" "$1" "$2" "$3" >"$out/shared.csv" 2>>"$out/err"
    "$out/fk_static" "$1" "$2" "$3" >"$out/static.csv" 2>>"$out/err"
    cmp -s "$out/want.csv" "$out/shared.csv" && ok || bad "fk_shared on $2 differs from amcik fk"
    cmp -s "$out/want.csv" "$out/static.csv" && ok || bad "fk_static on $2 differs from amcik fk"
}
compare motions/sample.asf motions/walk.amc ltoes
if [ -d ../shared/mocap/cmu ]; then
    compare ../shared/mocap/cmu/subject-a/skeleton.asf ../shared/mocap/cmu/subject-a/jump.amc rhand
else
    echo "install-check: real clip skipped: ../shared/mocap is absent"
fi
# A BVH clip through the same call: its joint ends are the AMC clip's.
"$amcik" convert -s motions/sample.asf -m motions/walk.amc -o "$out/walk.bvh" --precision 17 2>/dev/null
"$out/fk_static" "$out/walk.bvh" ltoes >"$out/bvh.csv" 2>>"$out/err" && ok || bad "fk_static on a BVH clip"
"$amcik" fk -s motions/sample.asf -m motions/walk.amc --bones ltoes >"$out/want.csv"
awk -F, 'NR == FNR { p[$1] = $3 " " $4 " " $5; n++; next }
    FNR > 1 { split(p[$1], a, " "); for (i = 1; i <= 3; i++) { d = a[i] - $(i + 2); if (d > 1e-6 || d < -1e-6) exit 1 } m++ }
    END { exit m != n - 1 }' "$out/want.csv" "$out/bvh.csv" && ok || bad "fk_static on the BVH clip differs from amcik fk on the AMC clip"
echo "install-check: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
