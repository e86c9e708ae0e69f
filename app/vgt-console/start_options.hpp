#pragma once
// What vgt-console starts with: the manipulator, the backend and the self-test's settings, from
// the command line (or, for the first two, the start dialog).

#include <QSize>
#include <QString>
#include <QStringList>

namespace vgt::gui {

struct StartOptions {
  QString config = "sers-8dof";  // built-in name or file path
  QString backend = "sim";       // sim | can
  // Empty (0): what the description's hardware.can section says (docs/can-interface.md).
  QString canPlugin;
  QString canInterface;
  int canBitrate = 0;
  bool skipDialog = false;  // --config or --backend given
  // --obstacles: the work cell, a vgt-obstacles file; empty: the one the description names,
  // if any. --clearance: the hard minimum clearance in inches; negative: the default.
  QString obstacles;
  double clearance = -1.0;
  QString selfTest;  // path of the screenshot, or empty
  QSize size{1280, 800};
  double measureSeconds = 0.0;  // --measure: report fps and loop statistics
  // SCHED_FIFO priority of the control loop; 0: ordinary. On by default, as in ros2_control:
  // the console's own software-rendered 3D view shares the cores with the loop
  // (docs/performance.md, Console).
  int realtimePriority = 20;
  bool version = false;
  QString input = "none";  // --input: the teleoperation device (spacemouse | gamepad | none)
  // The session recording (docs/recording.md): on unless --no-record; --record-dir: where
  // (empty: the default, $XDG_STATE_HOME/vgt/recordings). A self-test, or a session in virtual
  // time (tests), records only into a --record-dir given.
  bool record = true;
  QString recordDir;
  // --replay: a session recording (MCAP) to replay instead of starting a session.
  QString replay;
  // --connect: the name of a vgt-runtime on the DDS domain to drive instead of a runtime of
  // this process (docs/distributed.md); --domain: its DDS domain id (-1: CYCLONEDDS_URI's, else 0).
  QString connect;
  int domain = -1;
};

// Parse the command line; false and a message on a bad flag (the help text for --help).
bool parseStartOptions(const QStringList& args, StartOptions& out, QString* error);

}  // namespace vgt::gui
