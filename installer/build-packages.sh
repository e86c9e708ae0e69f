#!/usr/bin/env bash
# Release packages with Debian's hardening build flags (docs/packaging.md):
#
#   bash installer/build-packages.sh [BUILD_DIR]      default build/package
#
# Configures a Release build with the flags of dpkg-buildflags (hardening=+all: fortify,
# stack protector, relro and bindnow), builds it, makes the .deb and .tar.gz packages with
# cpack into BUILD_DIR/dist and runs installer/smoke-test.sh on them (which ends with lintian).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build/package}
JOBS=${JOBS:-$(nproc)}

eval "$(DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags --export=sh)"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DVGT_BUILD_TESTS=OFF -DVGT_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="$CPPFLAGS $CXXFLAGS" \
  -DCMAKE_EXE_LINKER_FLAGS="$LDFLAGS" -DCMAKE_SHARED_LINKER_FLAGS="$LDFLAGS"
cmake --build "$BUILD_DIR" -j "$JOBS"
bash installer/smoke-test.sh --build-dir "$BUILD_DIR" --work-dir "$BUILD_DIR/smoke" \
  --consumer "$PWD/tests/consumer/project"
mkdir -p "$BUILD_DIR/dist"
cp "$BUILD_DIR"/smoke/packages/*.deb "$BUILD_DIR"/smoke/packages/*.tar.gz "$BUILD_DIR/dist/"
echo "packages in $BUILD_DIR/dist:"
ls -l "$BUILD_DIR/dist"
