#!/usr/bin/env bash
# Set-up for a fresh Debian 12 machine: installs the Debian packages the project needs, builds
# it, and then runs the console (`run`) or the whole test suite (`test`).
#
#   bash installer/setup.sh deps    only install the packages
#   bash installer/setup.sh run     packages, release build, then start the console on the simulated SERS
#   bash installer/setup.sh test    packages, then the whole suite: check, release, ASan+UBSan, TSan, and the fuzzers
#   bash installer/setup.sh check   packages, then only the check stage: clang-format and clang-tidy
#
# Works as root or as a user with sudo. Every package comes from Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."

JOBS=${JOBS:-$(nproc)}
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git file dpkg-dev
  # libraries
  libeigen3-dev nlohmann-json3-dev
  qt6-base-dev qt6-3d-dev qt6-serialbus-dev libqt6serialbus6 qt6-charts-dev libqt6opengl6-dev qt6-svg-dev qt6-qpa-plugins
  # teleoperation input: gamepads (SDL2 GameController) and the SpaceMouse (libspnav, spacenavd)
  libsdl2-dev libspnav-dev
  # DDS (core/dds: the ROS 2-compatible topics): Eclipse Cyclone DDS and its IDL compiler idlc
  cyclonedds-dev cyclonedds-tools
  # tests, benchmarks and their baselines
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev
  # fuzzing (libFuzzer) and the compiler cache of the test builds
  clang-14 libfuzzer-14-dev libclang-rt-14-dev ccache
  # llvm-symbolizer on the PATH (package llvm): the sanitizers' reports name functions, and the
  # leak suppressions that name one (tests/gui/lsan.supp) match only then
  llvm
  # the check stage: formatting (.clang-format) and static analysis (.clang-tidy)
  clang-format-14 clang-tidy-14
  # the MCAP project's reference reader (@mcap/core) that the recording tests check files with
  nodejs npm
  # the URDF export's tests: liburdfdom's C++ reader and its check_urdf (tests only, not the product)
  liburdfdom-dev liburdfdom-tools
  # the DDS Security tests: the openssl command line makes their CAs, identities and signed documents
  openssl
  # offscreen and Xvfb rendering for the GUI and screenshot tests (Mesa llvmpipe)
  xvfb xauth libgl1-mesa-dri libglx-mesa0 fonts-dejavu-core
  # packaging checks
  lintian appstream desktop-file-utils
)

deps() {
  local wanted=("${PACKAGES[@]}")
  # A Node.js that brings its own npm (such a nodejs package conflicts with Debian's npm) serves
  # the reference reader as well: then neither is asked of apt.
  if command -v node >/dev/null && command -v npm >/dev/null; then
    wanted=()
    for p in "${PACKAGES[@]}"; do
      case $p in nodejs | npm) ;; *) wanted+=("$p") ;; esac
    done
  fi
  # Read whole before counting: a `grep -q` that stops at its first match can cut the pipe
  # before dpkg-query ends, and pipefail then reads the pipeline as "nothing missing".
  local statuses
  statuses=$(dpkg-query -W -f='${Status}\n' "${wanted[@]}" 2>/dev/null || true)
  if [ "$(grep -c 'install ok installed' <<<"$statuses")" -ne "${#wanted[@]}" ]; then
    $SUDO apt-get update
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${wanted[@]}"
  fi
}

configure() {  # configure PRESET
  local preset=$1
  # A machine that built this tree before reuses its objects; paths are taken relative to the
  # checkout, so another clone of the same commit hits the same cache entries.
  local launcher=()
  if command -v ccache >/dev/null; then
    export CCACHE_BASEDIR="$PWD"
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake --preset "$preset" "${launcher[@]}" >/dev/null
}

build() {  # build PRESET [targets...]
  local preset=$1; shift
  configure "$preset"
  if [ $# -gt 0 ]; then
    cmake --build "build/$preset" -j "$JOBS" --target "$@"
  else
    cmake --build "build/$preset" -j "$JOBS"
  fi
}

run() {
  deps
  build release
  if [ -x build/release/app/vgt-console/vgt-console ]; then
    exec build/release/app/vgt-console/vgt-console --config sers-8dof --backend sim "$@"
  fi
  # Until the console exists: the paper's Sec. 4.1 start, real joints to virtual joints.
  exec build/release/app/vgt-sim/vgt-sim real-to-virtual --real 0,1,45,45,45,34.62,34.62,34.62
}

# The C++ files under version control (all of them, tests included), or with no git checkout
# every C++ file outside build/.
cxx_files() {
  if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git ls-files -- '*.cpp' '*.hpp' '*.h' '*.cc'
  else
    find . -path ./build -prune -o -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) -print
  fi
}

check() {  # formatting of every C++ file, and clang-tidy over the product sources
  local status=0
  echo "== formatting (clang-format-14 --dry-run, .clang-format) =="
  cxx_files | xargs -r -d '\n' clang-format-14 --dry-run -Werror || status=1
  echo "== static analysis (clang-tidy-14, .clang-tidy; core, widgets and app, not tests) =="
  # The ci preset's compile database; configuring also writes the generated headers
  # (vgt/version.hpp) that the sources include.
  configure ci
  # The DDS types' headers are idlc's output at build time (core/dds): generated here when the
  # DDS layer is configured, so that its sources can be read.
  # (grep -c reads to the end, where -q could cut the pipe and fail the test under pipefail)
  if cmake --build build/ci --target help | grep -c '^vgt_dds_idl_generate:' >/dev/null; then
    cmake --build build/ci --target vgt_dds_idl_generate >/dev/null || status=1
  fi
  # Only clang-tidy's own checks: the compilers' warnings are the builds' own (warnings are
  # errors in the ci preset), and clang reads some of its flags differently (or not at all).
  # Every finding is an error (WarningsAsErrors in .clang-tidy). Sources generated into build/
  # are not ours to lint.
  local root log echoed
  root=$(printf '%s' "$PWD" | sed 's/[][\\.*^$+?(){}|]/\\&/g')
  log=$(mktemp)
  run-clang-tidy-14 -p build/ci -j "$JOBS" -quiet -extra-arg=-Wno-everything \
    "^$root/(core|widgets|app)/" >"$log" 2>&1 || status=1
  # Its findings, and any file it could not finish; not the command line it echoes per file.
  echoed='^clang-tidy-14 .* -p=build/ci '
  grep -v -e ' warnings\? generated\.$' -e "$echoed" "$log" || true
  echo "clang-tidy-14: $(grep -c "$echoed" "$log") files"
  rm -f "$log"
  return $status
}

# How long each stage took, printed as it ends and summed up at the end (the README
# quotes these figures for a fresh Debian 12 root).
STAGE_LOG=()
FAILED_STAGES=()
STAGE_OUTPUT=""  # a directory of each stage's output, made by run_tests
stage() {  # stage NAME COMMAND...: run it, note its duration; the suite goes on if it fails
  local name=$1 start=$SECONDS rc=0 out
  shift
  out="$STAGE_OUTPUT/${#STAGE_LOG[@]}.log"
  echo "== $name =="
  # errexit is off inside the command, as it is for any command whose status is tested
  set +e
  "$@" 2>&1 | tee "$out"
  rc=${PIPESTATUS[0]}
  set -e
  STAGE_LOG+=("$(printf '%-55s %4d s%s' "$name" $((SECONDS - start)) "$([ $rc -ne 0 ] && echo '  FAILED')")")
  if [ $rc -ne 0 ]; then FAILED_STAGES+=("$name|$out"); fi
  return $rc
}

# A failed stage's findings, repeated at the end: a CI log is often read from its tail, and
# the stages after the failed one push its output out of sight.
failure_digest() {
  local entry name out found
  local pattern='error:|: Failure$|\[  FAILED  \]|\*\*\*Failed|\(Failed\)|\*\*\*Timeout|Subprocess|Error [0-9]|Error while|terminated by signal|Killed|Stack dump|WARNING: ThreadSanitizer|ERROR: AddressSanitizer|runtime error:|No such file'
  for entry in "${FAILED_STAGES[@]}"; do
    name=${entry%%|*} out=${entry#*|}
    echo "== why \"$name\" failed =="
    # each finding with the two lines after it (the source line, the expectation); not the
    # progress lines of tests that passed, whose names may hold words like "Timeout"
    found=$(grep -v -E '   Passed  |^ +Start +[0-9]+: ' "$out" | grep -E -A2 "$pattern" | head -80 || true)
    if [ -n "$found" ]; then printf '%s\n' "$found"; else tail -40 "$out"; fi
  done
  return 0
}

release_stage() { build ci && ctest --preset ci -j "$JOBS"; }
# The sanitizer builds use -O1 -g1 (the presets): half the compile time of -O2 -g, and the
# reports keep file and line. ASan + UBSan is clang-14's: it builds the tree in about 60 % of
# GCC 12's time with the same sanitizers (a GCC release build keeps GCC's warnings in CI).
asan_stage() { build asan && ctest --preset asan -j "$JOBS"; }
tsan_stage() {
  build tsan vgt_runtime_tests vgt_can_tests vgt_console_thread_tests vgt_session_recording_tests &&
    ctest --preset tsan -j "$JOBS"
}
fuzz_stage() { build fuzz vgt_fuzzers && ctest --preset fuzz -j "$JOBS"; }

run_tests() {
  local status=0 start=$SECONDS
  STAGE_OUTPUT=$(mktemp -d)
  trap 'rm -rf "$STAGE_OUTPUT"' EXIT
  stage "packages" deps || return 1
  stage "check: clang-format-14 and clang-tidy-14" check || status=1
  stage "release build (warnings are errors) and tests" release_stage || status=1
  stage "AddressSanitizer + UndefinedBehaviorSanitizer build and tests" asan_stage || status=1
  stage "ThreadSanitizer build (runtime, CAN, console adapter, recorder) and tests" tsan_stage || status=1
  stage "libFuzzer harnesses (clang-14), a short fixed budget each" fuzz_stage || status=1
  failure_digest
  echo "== stages =="
  printf '%s\n' "${STAGE_LOG[@]}"
  printf '%-55s %4d s\n' "total" $((SECONDS - start))
  return $status
}

case "${1:-}" in
  deps) deps ;;
  run) shift; run "$@" ;;
  test) run_tests ;;
  check) deps; check ;;
  *) echo "usage: bash installer/setup.sh deps|run|test|check" >&2; exit 2 ;;
esac
