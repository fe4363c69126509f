#!/usr/bin/env bash
# The installed package, tried as a user would (ctest label `package`, tests/package/CMakeLists.txt):
#   package_test.sh install    BUILD PREFIX           cmake --install BUILD into a fresh PREFIX
#   package_test.sh consumer   PREFIX WORK COMPONENT  tests/consumer against PREFIX, COMPONENTS <c> only
#   package_test.sh readme     PREFIX WORK FILE       the first ```cpp block after the marker
#                                                     `<!-- readme-example: cpp -->` in FILE, built and run
#   package_test.sh binary     PREFIX WORK            the installed `hexapose`, run outside the source tree
#   package_test.sh pkgconfig  PREFIX WORK            the consumers built with pkg-config flags only
# Every consumer configure runs with Ceres and SUNDIALS disabled and with a CMake trace that must
# show no find_package of them (nor of yaml-cpp/CLI11; for kinematics not of GeographicLib either).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
consumer_src="$here/../consumer"
mode=$1; shift
absolute() { mkdir -p "$1" && (cd "$1" && pwd); }

fail() { echo "package_test $mode: FAIL: $*" >&2; exit 1; }

# configure_and_run WORK COMPONENT SOURCE: configure, check the trace, build, run.
configure_and_run() {
  local work=$1 component=$2 source=$3
  rm -rf "$work"; mkdir -p "$work"
  cmake -S "$consumer_src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$prefix" -DHEXAPOSE_COMPONENT="$component" -DCONSUMER_SOURCE="$source" \
    -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_DISABLE_FIND_PACKAGE_SUNDIALS=ON \
    --trace-expand --trace-redirect="$work/trace.txt" >"$work/configure.log" 2>&1 ||
    { cat "$work/configure.log" >&2; fail "configure with COMPONENTS $component"; }
  local forbidden='Ceres|SUNDIALS|yaml-cpp|CLI11|GTest|benchmark'
  [ "$component" = kinematics ] && forbidden="$forbidden|GeographicLib"
  # find_package calls made by hexaposeConfig.cmake (or anything it includes)
  # (an expanded trace prints a list argument with ';': find_package(Ceres;2.1 ))
  if grep -E "find_package\((${forbidden})[ ;)]" "$work/trace.txt" >"$work/forbidden.txt"; then
    cat "$work/forbidden.txt" >&2
    fail "COMPONENTS $component looked for a package it does not need"
  fi
  [ "$component" != kinematics ] || ! grep -q "hexapose-find-geographiclib" "$work/trace.txt" ||
    fail "COMPONENTS kinematics looked for GeographicLib"
  grep -q "find_package(Eigen3" "$work/trace.txt" || fail "the trace shows no find_package(Eigen3): trace broken?"
  # CMake lists a CMAKE_DISABLE_FIND_PACKAGE_<P> as "not used" exactly when nothing called find_package(<P>).
  for p in Ceres SUNDIALS; do
    grep -qx "    CMAKE_DISABLE_FIND_PACKAGE_$p" "$work/configure.log" || fail "COMPONENTS $component: CMake reports find_package($p) was called"
  done
  cmake --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log" >&2; fail "build with COMPONENTS $component"; }
  "$work/build/consumer" || fail "the consumer program (COMPONENTS $component) exited $?"
  echo "package_test $mode: COMPONENTS $component configured (no Ceres/SUNDIALS looked for), built and ran"
}

case "$mode" in
  install)
    build=$1 prefix=$2
    rm -rf "$prefix"
    cmake --install "$build" --prefix "$prefix" >/dev/null
    for f in lib/cmake/hexapose/hexaposeConfig.cmake lib/cmake/hexapose/hexaposeConfigVersion.cmake \
      bin/hexapose share/hexapose/config/hexapods/machine-tool.yaml share/hexapose/plots/paper_plots.py \
      include/hexapose/kinematics/forward.hpp include/hexapose/fusion/pose_corrector.hpp; do
      [ -e "$prefix/$f" ] || fail "not installed: $f"
    done
    [ -e "$prefix/bin/hexapose-source-dir.txt" ] && fail "the build-tree marker was installed"
    echo "package_test install: $(find "$prefix" -type f | wc -l) files in $prefix"
    ;;
  consumer)
    prefix=$(absolute "$1") work=$2 component=$3
    configure_and_run "$work" "$component" "$consumer_src/${component}_consumer.cpp"
    ;;
  readme)
    prefix=$(absolute "$1") work=$2 file=$3
    [ -f "$file" ] || fail "no file $file"
    grep -q '^<!-- readme-example: cpp -->' "$file" || fail "$file has no line '<!-- readme-example: cpp -->'"
    mkdir -p "$work"
    awk 'found && /^```cpp/ {inside = 1; next}
         inside && /^```/ {exit}
         inside {print}
         /^<!-- readme-example: cpp -->/ {found = 1}' "$file" >"$work/example.cpp"
    [ -s "$work/example.cpp" ] || fail "no \`\`\`cpp block after the marker in $file"
    configure_and_run "$work/consumer" fusion "$work/example.cpp"
    ;;
  binary)
    prefix=$(absolute "$1") work=$2
    # A copy of the prefix somewhere else: the binary must find its data relative to itself.
    rm -rf "$work"; mkdir -p "$work"
    moved=$(mktemp -d /tmp/hexapose-moved-prefix.XXXXXX)
    outside=$(mktemp -d /tmp/hexapose-cwd.XXXXXX)
    trap 'rm -rf "$moved" "$outside"' EXIT
    cp -a "$prefix/." "$moved/"
    cd "$outside"
    version=$("$moved/bin/hexapose" --version)
    [ "$version" = "hexapose 0.2.0" ] || fail "--version printed '$version'"
    # default geometry (no --geometry) found under the prefix; the example poses shipped there
    "$moved/bin/hexapose" ik --poses "$moved/share/hexapose/config/examples/move-100mm-poses.csv" --out lengths.csv ||
      fail "hexapose ik exited $?"
    rows=$(($(wc -l <lengths.csv) - 1))
    [ "$rows" -gt 10 ] || fail "lengths.csv has $rows rows"
    "$moved/bin/hexapose" fk --lengths lengths.csv --out poses.csv || fail "hexapose fk exited $?"
    # the default it found is the shipped machine-tool.yaml under the (moved) prefix
    "$moved/bin/hexapose" ik --poses "$moved/share/hexapose/config/examples/move-100mm-poses.csv" \
      --geometry "$moved/share/hexapose/config/hexapods/machine-tool.yaml" --out ref.csv
    cmp -s lengths.csv ref.csv || fail "the default geometry is not the installed machine-tool.yaml"
    echo "package_test binary: $version from $moved, cwd $outside: ik $rows rows, fk back"
    ;;
  pkgconfig)
    prefix=$(absolute "$1") work=$2
    rm -rf "$work"; mkdir -p "$work"
    export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
    for c in kinematics fusion; do
      flags=$(pkg-config --cflags --libs "hexapose-$c") || fail "pkg-config hexapose-$c"
      # shellcheck disable=SC2086
      c++ -O1 "$consumer_src/${c}_consumer.cpp" -o "$work/$c" $flags || fail "c++ with pkg-config hexapose-$c: $flags"
      # (a BUILD_SHARED_LIBS prefix: pkg-config gives no rpath, as usual)
      LD_LIBRARY_PATH="$prefix/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$work/$c" ||
        fail "the pkg-config $c consumer exited $?"
    done
    echo "package_test pkgconfig: hexapose-kinematics and hexapose-fusion build and run"
    ;;
  *) fail "unknown mode" ;;
esac
