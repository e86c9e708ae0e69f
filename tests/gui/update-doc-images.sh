#!/usr/bin/env bash
# Refresh the screenshots of README.md and docs/user-guide.md from the GUI tests' own output:
# runs the two Xvfb tests (gui.self_test: the whole console window after a short jog on the
# simulated SERS; gui.render3d: the Qt3D view at the Sec. 4.1 start, at the end of the
# Fig. 9 jog, and at the start in a cell with a member nearer than the minimum clearance), and
# the widget test of the obstacles objective (the console window during a
# jog past the example cell's pipe, without and with the objective), and copies the PNGs they
# wrote into docs/images/. Review the diff before
# committing: `git diff --stat docs/images`, and look at the pictures.
#
#   tests/gui/update-doc-images.sh [BUILD_DIR]     (default build/dev)
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build/dev}"
ctest --test-dir "$build" -R '^gui\.(self_test|render3d)$' --output-on-failure
ctest --test-dir "$build" -R '^CellObjective\.' --output-on-failure
# The teleoperation input display (offscreen, a virtual gamepad).
ctest --test-dir "$build" -R 'TeleopPanelView\.DisplayShows' --output-on-failure
# The replay window with its timeline (offscreen, a run of the simulated SERS recorded into an MCAP file).
ctest --test-dir "$build" -R '^ReplayWindow\.Screenshot$' --output-on-failure
# The console over vgt-runtime in another process, holding control (offscreen).
ctest --test-dir "$build" -R '^RemoteWindow\.TakingControl' --output-on-failure
art="$build/gui-artifacts"
cp "$art/console-selftest-window.png" docs/images/console-window.png
cp "$art/console-view3d-start.png" docs/images/console-view3d-start.png
cp "$art/console-view3d-fig9-end.png" docs/images/console-view3d-fig9-end.png
cp "$art/console-view3d-cell.png" docs/images/console-view3d-cell.png
cp "$art/console-cell-jog-without.png" docs/images/console-cell-jog-without.png
cp "$art/console-cell-jog-with.png" docs/images/console-cell-jog-with.png
cp "$art/teleop-input.png" docs/images/teleop-input.png
cp "$art/console-replay.png" docs/images/console-replay.png
cp "$art/console-remote.png" docs/images/console-remote.png
echo "docs/images updated from $art"
