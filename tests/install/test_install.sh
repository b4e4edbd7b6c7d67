#!/bin/sh
# test_install.sh BUILD_DIR SOURCE_DIR SCRATCH: install gvbox into a temporary prefix and use it
# as a user would.
#   1. cmake --install BUILD_DIR --prefix SCRATCH/prefix; the libraries carry their SONAME
#      (libgvbox_X.so.MAJOR), export only the public interface (haff, md: gvbox_* symbols;
#      nothing else of theirs), and the headers, programs, pkg-config files and CMake package
#      are where install.cmake says.
#   2. tests/install/example/example.c built with pkg-config (gvbox-haff gvbox-md) and with
#      find_package(gvbox) (its CMakeLists.txt), each run on the stored md run of md's default
#      bed: both print the same numbers, and the same as the installed programs give
#      (haff solve --json's T_wall and y_exp, the run's summary.json y_exp).
#   3. the example refuses a directory without a run with exit 2 and the library's message.
set -eu
BUILD=$1
SRC=$2
SCR=$3
rm -rf "$SCR"
mkdir -p "$SCR"
P=$SCR/prefix
fail() { echo "test_install: FAIL: $*" >&2; exit 1; }

cmake --install "$BUILD" --prefix "$P" >"$SCR/install.log" || fail "cmake --install (see $SCR/install.log)"
LIBDIR=$(cd "$P" && find . -name 'libgvbox_haff.so.0' | sed 's|^\./||; s|/libgvbox_haff.so.0$||')
[ -n "$LIBDIR" ] || fail "no libgvbox_haff.so.0 under $P"
for f in bin/haff bin/md include/gvbox/gvbox.h include/gvbox/gvbox_haff.h include/gvbox/gvbox_md.h \
         "$LIBDIR/libgvbox_common.a" "$LIBDIR/libgvbox_haff.a" "$LIBDIR/libgvbox_md.a" \
         "$LIBDIR/pkgconfig/gvbox-haff.pc" "$LIBDIR/pkgconfig/gvbox.pc" \
         "$LIBDIR/cmake/gvbox/gvboxConfig.cmake" "$LIBDIR/cmake/gvbox/gvboxConfigVersion.cmake"; do
    [ -e "$P/$f" ] || fail "$f not installed"
done
for l in common haff md; do
    so=$(readelf -d "$P/$LIBDIR/libgvbox_$l.so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
    [ "$so" = "libgvbox_$l.so.0" ] || fail "libgvbox_$l.so: SONAME '$so', expected libgvbox_$l.so.0"
done
for l in haff md; do
    other=$(nm -D --defined-only "$P/$LIBDIR/libgvbox_$l.so" | awk '$2 ~ /[TDBR]/ && $3 !~ /^gvbox_/ && $3 !~ /^_/ {print $3}')
    [ -z "$other" ] || fail "libgvbox_$l.so exports more than its interface: $(echo $other | head -c 300)"
    nm -D --defined-only "$P/$LIBDIR/libgvbox_$l.so" | grep -q " T gvbox_${l}_" || fail "libgvbox_$l.so exports no gvbox_${l}_ function"
done

RUN=$SRC/data/md/runs/default/md_default
EX=$SRC/tests/install/example
export LD_LIBRARY_PATH="$P/$LIBDIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

# pkg-config
export PKG_CONFIG_PATH="$P/$LIBDIR/pkgconfig"
[ "$(pkg-config --modversion gvbox)" = "$(sed -n 's/^#define GVBOX_VERSION_STRING "\(.*\)"/\1/p' "$SRC/common/gvbox.h")" ] \
    || fail "pkg-config --modversion gvbox: $(pkg-config --modversion gvbox)"
# shellcheck disable=SC2046
cc -std=c11 -Wall -Wextra -Wpedantic -Werror -o "$SCR/example_pc" "$EX/example.c" \
    $(pkg-config --cflags --libs gvbox-haff gvbox-md) || fail "build with pkg-config"
"$SCR/example_pc" "$RUN" >"$SCR/pc.out" || fail "example (pkg-config) failed"

# find_package
cmake -S "$EX" -B "$SCR/cmake-build" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
    >"$SCR/cmake.log" 2>&1 || fail "configure with find_package(gvbox) (see $SCR/cmake.log)"
cmake --build "$SCR/cmake-build" >>"$SCR/cmake.log" 2>&1 || fail "build with find_package (see $SCR/cmake.log)"
"$SCR/cmake-build/example" "$RUN" >"$SCR/cmake.out" || fail "example (find_package) failed"
cmp -s "$SCR/pc.out" "$SCR/cmake.out" || fail "pkg-config and find_package builds differ: $(diff "$SCR/pc.out" "$SCR/cmake.out")"
grep -q '^version ' "$SCR/pc.out" || fail "no version line"

# the same numbers as the installed programs
"$P/bin/haff" solve --closure kinetic --json >"$SCR/solve.json" || fail "installed haff solve"
for k in T_wall y_exp; do
    lib=$(sed -n "s/^$k //p" "$SCR/pc.out")
    cli=$(sed -n "s/^[[:space:]]*\"$k\":[[:space:]]*\([^,]*\),*/\1/p" "$SCR/solve.json" | head -1)
    [ -n "$lib" ] && [ -n "$cli" ] || fail "$k missing (library '$lib', haff solve '$cli')"
    awk -v a="$lib" -v b="$cli" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-9 * (b < 0 ? -b : b)) }' \
        || fail "$k: library $lib, haff solve $cli"
done
md_y=$(sed -n 's/^md_y_exp //p' "$SCR/pc.out")
js_y=$(tr -d ' \t\n' <"$RUN/summary.json" | sed -n 's/.*"y_exp":{"mean":\([^,}]*\).*/\1/p')
awk -v a="$md_y" -v b="$js_y" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a != "" && d <= 1e-12 + 1e-9 * b) }' \
    || fail "md_y_exp: library '$md_y', summary.json '$js_y'"

# the installed Python module finds the installed libraries by itself (no GVBOX_LIBDIR, no
# LD_LIBRARY_PATH) and gives the example's numbers
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
PYDIR=$(cd "$P" && find . -path '*/gvbox/__init__.py' | sed 's|^\./||; s|/gvbox/__init__.py$||')
[ -n "$PYDIR" ] || fail "the Python module gvbox not installed"
pyT=$(env -u LD_LIBRARY_PATH -u GVBOX_LIBDIR PYTHONPATH="$P/$PYDIR" PYTHONDONTWRITEBYTECODE=1 "$PY" -c \
    "import gvbox; print('%.10g' % gvbox.solve(closure='kinetic').T_wall)") || fail "installed Python module"
[ "$pyT" = "$(sed -n 's/^T_wall //p' "$SCR/pc.out")" ] || fail "Python T_wall $pyT, C $(sed -n 's/^T_wall //p' "$SCR/pc.out")"

# bad input: exit 2 and the library's message
set +e
"$SCR/example_pc" "$SCR" >/dev/null 2>"$SCR/bad.err"
st=$?
set -e
[ "$st" = 2 ] || fail "a directory without a run: exit $st, expected 2"
grep -q "invalid input" "$SCR/bad.err" || fail "no message for a directory without a run: $(cat "$SCR/bad.err")"
echo "test_install: ok ($(cat "$SCR/pc.out" | tr '\n' ' '))"
