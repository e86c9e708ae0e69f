#!/usr/bin/env bash
# Refresh the screenshots of README.md and docs/user-guide.md from the GUI tests' own output:
# runs the two Xvfb tests (gui.self_test: the whole console window after a short jog on the
# simulated SERS; gui.render3d: the Qt3D view at the Sec. 4.1 start and at the end of the
# Fig. 9 jog) and copies the PNGs they wrote into docs/images/. Review the diff before
# committing: `git diff --stat docs/images`, and look at the pictures.
#
#   tests/gui/update-doc-images.sh [BUILD_DIR]     (default build/dev)
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build/dev}"
ctest --test-dir "$build" -R '^gui\.(self_test|render3d)$' --output-on-failure
# The teleoperation input display (offscreen, a virtual gamepad).
ctest --test-dir "$build" -R 'TeleopPanelView\.DisplayShows' --output-on-failure
art="$build/gui-artifacts"
cp "$art/console-selftest-window.png" docs/images/console-window.png
cp "$art/console-view3d-start.png" docs/images/console-view3d-start.png
cp "$art/console-view3d-fig9-end.png" docs/images/console-view3d-fig9-end.png
cp "$art/teleop-input.png" docs/images/teleop-input.png
echo "docs/images updated from $art"
