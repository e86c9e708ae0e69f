#!/usr/bin/env bash
# Installed smoke test of the packages (docs/packaging.md).
#
#   installer/smoke-test.sh --build-dir BUILD [--work-dir DIR] [--cpack CPACK] [--cmake CMAKE]
#                           [--consumer tests/consumer/project]
#
# 1. Builds the packages from the (already built) tree BUILD with cpack, into DIR/packages.
# 2. Extracts every .deb with dpkg -x into the scratch root DIR/root and checks its contents.
# 3. Runs the installed programs from DIR/root:
#      vgt-sim real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62  -> r1 = 26.64, r2 = 20.72
#      xvfb-run vgt-console --self-test DIR/self-test.png              -> exit 0 and a PNG
#      vgt-drive-sim --help                                            -> exit 0 and a usage text
#      vgt-runtime --help, and vgt-runtime on loopback with the packaged cyclonedds.xml
#      (its interface set to lo)                                      -> serves, stops on SIGTERM
#    and checks vgt-runtime's systemd unit with systemd-analyze verify.
#    A program that this build does not make (vgt-console and vgt-drive-sim need Qt) is skipped
#    with a message; vgt-sim is required.
# 4. Checks that the -dev package holds the public headers and none of the core's own, and
#    builds the consumer project against it (every installed header alone, and a jog).
# 5. Runs lintian on every .deb; any error or warning fails (overrides, each with its reason,
#    are in installer/lintian-overrides/).
# Exit status: 0 when every check passed or was skipped, 1 when one failed.
set -u -o pipefail

BUILD_DIR=""
WORK_DIR=""
CPACK=cpack
CMAKE=cmake
CONSUMER=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) BUILD_DIR=$2; shift 2 ;;
    --work-dir) WORK_DIR=$2; shift 2 ;;
    --cpack) CPACK=$2; shift 2 ;;
    --cmake) CMAKE=$2; shift 2 ;;
    --consumer) CONSUMER=$2; shift 2 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "smoke-test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [[ -z "$BUILD_DIR" || ! -f "$BUILD_DIR/CPackConfig.cmake" ]]; then
  echo "smoke-test: --build-dir must name a configured build tree (with CPackConfig.cmake)" >&2
  exit 2
fi
BUILD_DIR=$(cd "$BUILD_DIR" && pwd)
WORK_DIR=${WORK_DIR:-$BUILD_DIR/installer/smoke}
rm -rf "$WORK_DIR"
mkdir -p "$WORK_DIR"
WORK_DIR=$(cd "$WORK_DIR" && pwd)
ROOT=$WORK_DIR/root
PKG=$WORK_DIR/packages

passed=0
failed=0
skipped=0
pass() { echo "PASS: $*"; passed=$((passed + 1)); }
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
skip() { echo "SKIP: $*"; skipped=$((skipped + 1)); }
finish() {
  echo
  echo "smoke-test: $passed passed, $failed failed, $skipped skipped"
  [[ $failed -eq 0 ]]
  exit $?
}

# Width x height of a PNG, from its IHDR (big-endian 32-bit numbers at bytes 16..23).
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{print $1*16777216+$2*65536+$3*256+$4 "x" $5*16777216+$6*65536+$7*256+$8}'; }

# ---------------------------------------------------------------- 1. packages
echo "== cpack (DEB and TGZ) into $PKG"
if ! "$CPACK" --config "$BUILD_DIR/CPackConfig.cmake" -B "$PKG" > "$WORK_DIR/cpack.log" 2>&1; then
  cat "$WORK_DIR/cpack.log"
  fail "cpack"
  finish
fi
shopt -s nullglob
debs=("$PKG"/*.deb)
tgzs=("$PKG"/*.tar.gz)
shopt -u nullglob
if [[ ${#debs[@]} -eq 2 ]]; then pass "cpack made ${#debs[@]} .deb: $(cd "$PKG" && echo *.deb)"; else fail "expected 2 .deb files, found ${#debs[@]}"; fi
if [[ ${#tgzs[@]} -eq 1 ]]; then pass "cpack made $(basename "${tgzs[0]}")"; else fail "expected 1 .tar.gz, found ${#tgzs[@]}"; fi
[[ ${#debs[@]} -gt 0 ]] || finish

# ---------------------------------------------------------------- 2. contents
mkdir -p "$ROOT"
for deb in "${debs[@]}"; do
  echo "== $(basename "$deb")"
  dpkg-deb --field "$deb" Package Version Architecture Section Depends Recommends Homepage Maintainer
  dpkg -x "$deb" "$ROOT" || fail "dpkg -x $(basename "$deb")"
done
deb_named() { local d; for d in "${debs[@]}"; do [[ $(dpkg-deb --field "$d" Package) == "$1" ]] && echo "$d"; done; }
console_deb=$(deb_named vgt-console)
dev_deb=$(deb_named libvgt-dev)
[[ -n "$console_deb" ]] && pass "package vgt-console" || fail "no vgt-console .deb"
[[ -n "$dev_deb" ]] && pass "package libvgt-dev" || fail "no libvgt-dev .deb"

version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$BUILD_DIR/CPackConfig.cmake")
if [[ -n "$console_deb" ]]; then
  depends=$(dpkg-deb --field "$console_deb" Depends)
  [[ $(dpkg-deb --field "$console_deb" Version) == "$version"-* ]] \
    && pass "vgt-console version $version is PROJECT_VERSION" || fail "vgt-console version is not $version"
  # Every shared library an installed program needs must come from a package in Depends
  # (dpkg-shlibdeps), and the Qt plugin packages must be there for a Qt program.
  dep_names=" $(tr ',|' '\n\n' <<< "$depends" | sed 's/(.*//;s/ //g' | tr '\n' ' ') "
  tmp_x=$WORK_DIR/console-x
  mkdir -p "$tmp_x" && dpkg -x "$console_deb" "$tmp_x"
  multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
  for exe in "$tmp_x"/usr/bin/*; do
    for lib in $(readelf -d "$exe" 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
      owner=$(dpkg -S "*/$lib" 2>/dev/null | awk -v l="$lib" -v ma="$multiarch" \
        '$NF == "/lib/" ma "/" l || $NF == "/usr/lib/" ma "/" l || $NF == "/usr/lib/" l { sub(/:.*/, "", $1); print $1; exit }')
      if [[ -z "$owner" ]]; then
        fail "$(basename "$exe") needs $lib, which no Debian package provides"
      elif [[ "$dep_names" == *" $owner "* ]]; then
        pass "$(basename "$exe") needs $lib: $owner is in Depends"
      else
        fail "$(basename "$exe") needs $lib from $owner, which is not in Depends ($depends)"
      fi
    done
  done
  if [[ -x "$tmp_x/usr/bin/vgt-console" ]]; then
    # Qt's plugin packages, and the input libraries the console opens at run time.
    for pkg in libqt6gui6 libqt63drender6 libqt6serialbus6 libsdl2-2.0-0 libspnav0; do
      [[ "$dep_names" == *" $pkg "* ]] && pass "Depends has $pkg, which the console loads at run time" || fail "Depends lacks $pkg"
    done
  fi
fi

expect_file() { [[ -f "$ROOT/$1" ]] && pass "installed /$1" || fail "not installed: /$1"; }
for f in usr/bin/vgt-sim \
         usr/share/vgt/configs/sers-8dof.json usr/share/vgt/configs/sers-6dof.json \
         usr/share/vgt/configs/planar-12dof.json usr/share/vgt/configs/hyper-30dof.json \
         usr/share/icons/hicolor/scalable/apps/vgt-console.svg \
         usr/share/man/man1/vgt-sim.1.gz \
         usr/share/doc/vgt-console/copyright usr/share/doc/vgt-console/changelog.Debian.gz \
         usr/share/doc/libvgt-dev/copyright usr/share/doc/libvgt-dev/changelog.Debian.gz \
         usr/include/vgt/version.hpp usr/include/vgt/config.hpp; do
  expect_file "$f"
done
# The console's desktop integration and the other programs' man pages come with the programs.
METAINFO=usr/share/metainfo/invalid.example.vgt_console.metainfo.xml
if [[ -x "$ROOT/usr/bin/vgt-console" ]]; then
  expect_file usr/share/applications/vgt-console.desktop
  expect_file $METAINFO
  expect_file usr/share/man/man1/vgt-console.1.gz
else
  skip "desktop entry, metainfo and man page of vgt-console: the program is not in this build"
fi
if [[ -x "$ROOT/usr/bin/vgt-drive-sim" ]]; then
  expect_file usr/share/man/man1/vgt-drive-sim.1.gz
else
  skip "man page of vgt-drive-sim: the program is not in this build"
fi
# vgt-runtime's service: the unit where Debian keeps units, its settings as conffiles (dpkg
# keeps an administrator's edits), and the DDS library it links in Depends.
RUNTIME_CONFFILES="/etc/default/vgt-runtime /etc/vgt/cyclonedds.xml"
if [[ -x "$ROOT/usr/bin/vgt-runtime" ]]; then
  for f in usr/share/man/man1/vgt-runtime.1.gz lib/systemd/system/vgt-runtime.service $RUNTIME_CONFFILES; do
    expect_file "${f#/}"
  done
  if [[ -n "$console_deb" ]]; then
    conffiles=$(dpkg-deb --info "$console_deb" conffiles 2>/dev/null)
    for f in $RUNTIME_CONFFILES; do
      grep -qx "$f" <<< "$conffiles" && pass "conffile $f" || fail "$f is not a conffile (conffiles: $conffiles)"
    done
    [[ "$dep_names" == *" libddsc0debian "* ]] && pass "Depends has libddsc0debian (Cyclone DDS, vgt-runtime)" \
      || fail "Depends lacks libddsc0debian: $depends"
  fi
else
  skip "vgt-runtime's unit, settings and man page: the program is not in this build"
fi
command -v man > /dev/null || skip "man pages not checked: man (Debian package man-db) is not installed"
command -v man > /dev/null && for page in "$ROOT"/usr/share/man/man1/*.1.gz; do
  warnings=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -E UTF-8 -l -Tutf8 -Z "$page" 2>&1 > /dev/null)
  [[ -z "$warnings" ]] && pass "man page $(basename "$page") formats without warnings" \
    || fail "man page $(basename "$page"): $warnings"
done
for size in 16 22 24 32 48 64 128 256; do
  png=$ROOT/usr/share/icons/hicolor/${size}x${size}/apps/vgt-console.png
  if [[ -f "$png" ]]; then
    dims=$(png_size "$png")
    [[ "$dims" == "${size}x${size}" ]] && pass "icon ${size}x${size}" || fail "icon ${size}x${size} is $dims"
  else
    fail "no ${size}x${size} PNG icon"
  fi
done
if [[ -n $(find "$ROOT/usr/lib" -path '*/cmake/vgt/vgtConfig.cmake' 2>/dev/null) ]]; then
  pass "CMake package vgtConfig.cmake"
else
  fail "no vgtConfig.cmake in the -dev package"
fi
if [[ -f "$ROOT/$METAINFO" ]]; then
  grep -q "<release version=\"$version\"" "$ROOT/$METAINFO" \
    && pass "AppStream release is $version" || fail "AppStream release is not $version"
  if command -v appstreamcli > /dev/null; then
    if appstreamcli validate --no-net "$ROOT/$METAINFO"; then
      pass "appstreamcli validate"
    else
      fail "appstreamcli validate"
    fi
  else
    skip "appstreamcli not installed (Debian package appstream)"
  fi
fi
if [[ -f "$ROOT/usr/share/applications/vgt-console.desktop" ]] && command -v desktop-file-validate > /dev/null; then
  desktop-file-validate "$ROOT/usr/share/applications/vgt-console.desktop" \
    && pass "desktop-file-validate" || fail "desktop-file-validate"
fi
if [[ ${#tgzs[@]} -ge 1 ]]; then
  list=$(tar -tzf "${tgzs[0]}")
  for f in bin/vgt-sim share/vgt/configs/sers-8dof.json include/vgt/version.hpp share/man/man1/vgt-sim.1.gz; do
    grep -q "/$f\$" <<< "$list" && pass "tarball has $f" || fail "tarball lacks $f"
  done
fi

# ---------------------------------------------------------------- 3. the installed programs
# The programs are linked statically against vgt::core; the library path only matters if the
# core is ever built as a shared library.
export LD_LIBRARY_PATH="$ROOT/usr/lib:$ROOT/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
BIN=$ROOT/usr/bin

echo "== vgt-sim"
if [[ -x "$BIN/vgt-sim" ]]; then
  help=$("$BIN/vgt-sim" --help 2>&1)
  grep -q "real-to-virtual" <<< "$help" && pass "vgt-sim --help names real-to-virtual" \
    || fail "vgt-sim --help does not name real-to-virtual"
  out=$("$BIN/vgt-sim" real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62 2> "$WORK_DIR/vgt-sim.err")
  rc=$?
  # "virtual": [theta1, theta2, alpha1, beta1, r1, alpha2, beta2, r2]
  virtual=$(tr -d ' \n\t' <<< "$out" | grep -o '"virtual":\[[^]]*\]' | head -n1 | sed 's/.*\[//;s/\]//')
  echo "virtual: [$virtual]"
  if [[ $rc -ne 0 ]]; then
    cat "$WORK_DIR/vgt-sim.err"
    fail "vgt-sim real-to-virtual exited $rc"
  elif [[ -z "$virtual" ]]; then
    fail "vgt-sim real-to-virtual printed no \"virtual\" array"
  elif awk -F, '{ d1 = $5 - 26.64; d2 = $8 - 20.72; if (NF != 8 || d1 > 0.01 || d1 < -0.01 || d2 > 0.01 || d2 < -0.01) exit 1 }' <<< "$virtual"; then
    pass "vgt-sim real-to-virtual: r1 = $(cut -d, -f5 <<< "$virtual"), r2 = $(cut -d, -f8 <<< "$virtual") (paper: 26.64, 20.72)"
  else
    fail "vgt-sim real-to-virtual: virtual = [$virtual], expected r1 = 26.64 and r2 = 20.72 (5th and 8th)"
  fi
  v=$("$BIN/vgt-sim" --version 2>&1)
  grep -qF "$version" <<< "$v" && pass "vgt-sim --version shows $version" || fail "vgt-sim --version: '$v' lacks $version"
else
  fail "vgt-sim is not in the package"
fi

echo "== vgt-console"
if [[ -x "$BIN/vgt-console" ]]; then
  if command -v xvfb-run > /dev/null; then
    shot=$WORK_DIR/self-test.png
    xvfb-run -a -s "-screen 0 1280x800x24" timeout 120 "$BIN/vgt-console" --self-test "$shot" > "$WORK_DIR/console.log" 2>&1
    rc=$?
    tail -n 20 "$WORK_DIR/console.log"
    if [[ $rc -ne 0 ]]; then
      fail "vgt-console --self-test exited $rc"
    elif [[ ! -s "$shot" || $(head -c 8 "$shot" | od -An -tx1 | tr -d ' \n') != "89504e470d0a1a0a" ]]; then
      fail "vgt-console --self-test wrote no PNG to $shot"
    else
      dims=$(png_size "$shot")
      if awk -F x '{ exit !($1 >= 320 && $2 >= 240) }' <<< "$dims"; then
        pass "vgt-console --self-test under Xvfb: a $dims PNG of $(stat -c %s "$shot") bytes"
      else
        fail "vgt-console --self-test: the screenshot is only $dims"
      fi
    fi
  else
    fail "xvfb-run is not installed (Debian package xvfb), vgt-console cannot be tested"
  fi
else
  skip "vgt-console: not in this build (it needs Qt, VGT_BUILD_GUI=ON)"
fi

echo "== vgt-drive-sim"
if [[ -x "$BIN/vgt-drive-sim" ]]; then
  out=$(timeout 30 "$BIN/vgt-drive-sim" --help 2>&1)
  rc=$?
  echo "$out" | head -n 5
  if [[ $rc -eq 0 && -n "$out" ]]; then pass "vgt-drive-sim --help"; else fail "vgt-drive-sim --help exited $rc"; fi
else
  skip "vgt-drive-sim: not in this build (it needs Qt, VGT_BUILD_GUI=ON)"
fi

echo "== vgt-runtime"
if [[ -x "$BIN/vgt-runtime" ]]; then
  out=$(timeout 30 "$BIN/vgt-runtime" --help 2>&1)
  rc=$?
  if [[ $rc -eq 0 ]] && grep -q -- "--record-dir" <<< "$out"; then
    pass "vgt-runtime --help"
  else
    fail "vgt-runtime --help exited $rc: $(head -n 3 <<< "$out")"
  fi
  # The packaged DDS template, with its interface set to loopback (the only one a test may
  # use): it must parse, and the runtime must serve with it and stop cleanly on SIGTERM.
  xml=$WORK_DIR/cyclonedds-lo.xml
  sed 's/<NetworkInterface name="[^"]*"/<NetworkInterface name="lo"/' "$ROOT/etc/vgt/cyclonedds.xml" > "$xml"
  log=$WORK_DIR/vgt-runtime.log
  CYCLONEDDS_URI="file://$xml" "$BIN/vgt-runtime" --no-record --realtime-priority 0 \
    --domain $((1 + $$ % 200)) --name "smoke_$$" > "$log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do grep -q "serving" "$log" && break; kill -0 $pid 2> /dev/null || break; sleep 0.1; done
  if grep -q "serving" "$log"; then
    kill -TERM $pid
    wait $pid
    rc=$?
    [[ $rc -eq 0 ]] && pass "vgt-runtime served with the packaged cyclonedds.xml and stopped on SIGTERM" \
      || { cat "$log"; fail "vgt-runtime exited $rc on SIGTERM"; }
  else
    kill -KILL $pid 2> /dev/null
    wait $pid 2> /dev/null
    cat "$log"
    fail "vgt-runtime did not serve with the packaged cyclonedds.xml"
  fi
  # systemd-analyze verify reads unit files without a running systemd. In a root of its own:
  # the packaged unit and program, and the host's targets and slices, which the unit's
  # dependencies (multi-user.target, network-online.target, system.slice) resolve to. It exits
  # 0 on mere warnings (unknown keys, bad values), so any output fails too. The man page is
  # looked up on the host's man path, not the root's: that check is off (the page is checked
  # above).
  if command -v systemd-analyze > /dev/null; then
    vroot=$WORK_DIR/systemd-root
    mkdir -p "$vroot/usr/bin" "$vroot/lib/systemd/system"
    cp "$BIN/vgt-runtime" "$vroot/usr/bin/"
    cp "$ROOT/lib/systemd/system/vgt-runtime.service" "$vroot/lib/systemd/system/"
    for u in /lib/systemd/system/*.target /lib/systemd/system/*.slice; do cp -P "$u" "$vroot/lib/systemd/system/"; done
    out=$(systemd-analyze verify --man=no --root="$vroot" vgt-runtime.service 2>&1)
    rc=$?
    if [[ $rc -eq 0 && -z "$out" ]]; then
      pass "systemd-analyze verify vgt-runtime.service"
    else
      fail "systemd-analyze verify vgt-runtime.service (exit $rc): $out"
    fi
  else
    skip "systemd-analyze not installed (Debian package systemd): the unit is not verified"
  fi
else
  skip "vgt-runtime: not in this build (it needs Cyclone DDS and Qt Core)"
fi

# ---------------------------------------------------------------- 4. the -dev package
# The public API (a sample; the list is in core/CMakeLists.txt) and headers that are the
# core's own.
if [[ -n "$dev_deb" ]]; then
  for f in vgt/manipulator.hpp vgt/result.hpp vgt/step_status.hpp vgt/frame.hpp \
           vgt/controller/resolved_rate_controller.hpp vgt/runtime/runtime.hpp \
           vgt/runtime/resolved_rate_law.hpp vgt/hardware/sim_backend.hpp; do
    expect_file "usr/include/$f"
  done
  for f in vgt/sincos.hpp vgt/runtime/simple_rate_law.hpp vgt/atomic_file.hpp vgt/input_file.hpp \
           vgt/json_reader.hpp json_reader.hpp vgt/controller/task_spectrum.hpp; do
    [[ -e "$ROOT/usr/include/$f" ]] && fail "private header installed: /usr/include/$f" \
      || pass "not installed: /usr/include/$f (private)"
  done
fi
if [[ -n "$CONSUMER" && -n "$dev_deb" ]]; then
  echo "== consumer against the extracted libvgt-dev"
  cbuild=$WORK_DIR/consumer
  cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$BUILD_DIR/CMakeCache.txt")
  if "$CMAKE" -S "$CONSUMER" -B "$cbuild" -DCMAKE_PREFIX_PATH="$ROOT/usr" -DCMAKE_BUILD_TYPE=Release \
       ${cxx:+-DCMAKE_CXX_COMPILER="$cxx"} -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON > "$WORK_DIR/consumer.log" 2>&1 \
     && "$CMAKE" --build "$cbuild" >> "$WORK_DIR/consumer.log" 2>&1 \
     && "$cbuild/vgt_consumer" >> "$WORK_DIR/consumer.log" 2>&1; then
    pass "consumer built against the .deb: $(tail -n1 "$WORK_DIR/consumer.log")"
  else
    tail -n 30 "$WORK_DIR/consumer.log"
    fail "consumer against the extracted libvgt-dev"
  fi
fi

# ---------------------------------------------------------------- 5. lintian
echo "== lintian"
if command -v lintian > /dev/null; then
  for deb in "${debs[@]}"; do
    # Every tag is shown, the overridden ones (O:) with their reasons too; an error (E:) or a
    # warning (W:) fails the test, info (I:), pedantic (P:) and overridden ones do not.
    # (lintian's own --fail-on counts shown overrides as failures, so the lines are read here.)
    log=$WORK_DIR/lintian-$(basename "$deb" .deb).log
    lintian --fail-on none --display-info --pedantic --show-overrides --tag-display-limit 0 "$deb" > "$log" 2>&1
    rc=$?
    grep -v "^running with root privileges" "$log"
    bad=$(grep -c '^[EW]: ' "$log")
    if [[ $rc -ne 0 ]]; then
      fail "lintian $(basename "$deb") did not run (exit $rc)"
    elif [[ $bad -ne 0 ]]; then
      fail "lintian $(basename "$deb"): $bad errors or warnings"
    else
      pass "lintian $(basename "$deb"): no errors or warnings ($(grep -c '^[IP]: ' "$log") info or pedantic, $(grep -c '^O: ' "$log") overridden)"
    fi
  done
else
  skip "lintian not installed (Debian package lintian)"
fi

finish
