#include "start_options.hpp"

#include "vgt/widgets/console_toolbar.hpp"
#include "vgt/widgets/teleop/teleop_panel.hpp"

#include <QCommandLineParser>

namespace vgt::gui {

bool parseStartOptions(const QStringList& args, StartOptions& o, QString* error) {
  QCommandLineParser p;
  p.setApplicationDescription("VGT operator console");
  p.addHelpOption();
  const QCommandLineOption version("version", "Print the version and exit.");
  const QCommandLineOption config("config", "Manipulator: a built-in name or a description file.",
                                  "name|file");
  const QCommandLineOption backend("backend", "Backend: sim (default) or can.", "sim|can");
  const QCommandLineOption plugin("can-plugin", "Qt SerialBus plugin (socketcan, virtualcan).",
                                  "plugin");
  const QCommandLineOption iface("can-interface",
                                 "CAN interface (can0, tcp://127.0.0.1:35468/can0).", "interface");
  const QCommandLineOption bitrate("can-bitrate", "CAN bitrate in bit/s.", "bitrate");
  const QCommandLineOption selfTest(
      "self-test", "Start, render the 3D view, save it as PNG to <path>, exit 0.", "path");
  const QCommandLineOption size("size", "Window size for --self-test, e.g. 1280x720.", "WxH");
  const QCommandLineOption measure(
      "measure",
      "With --self-test: jog for <s> seconds and report the 3D frame rate "
      "and the control loop period statistics as JSON.",
      "s");
  const QCommandLineOption realtime(
      "realtime-priority",
      "Run the control loop SCHED_FIFO at this priority (1-99, default 20; "
      "0: ordinary scheduling). Needs CAP_SYS_NICE or an rtprio limit, "
      "else a warning and ordinary scheduling.",
      "priority");
  const QCommandLineOption obstacles(
      "obstacles",
      "Work cell: a vgt-obstacles file (default: the cell the description "
      "names, if any).",
      "file");
  const QCommandLineOption clearance(
      "clearance", "Hard minimum clearance between truss and cell, in inches (default 2).", "in");
  p.addOptions({version, config, backend, plugin, iface, bitrate, selfTest, size, measure, realtime,
                obstacles, clearance});
  const QCommandLineOption input(
      "input", "Teleoperation device: spacemouse, gamepad or none (default: buttons and keys).",
      "spacemouse|gamepad|none");
  p.addOption(input);
  const QCommandLineOption noRecord(
      "no-record", "Do not record the session (default: every session is recorded).");
  const QCommandLineOption recordDir(
      "record-dir",
      "Where recordings go (default: $XDG_STATE_HOME/vgt/recordings, else "
      "~/.local/state/vgt/recordings).",
      "dir");
  p.addOptions({noRecord, recordDir});
  const QCommandLineOption replay(
      "replay", "Replay a session recording (.mcap) instead of starting a session.", "file");
  p.addOption(replay);
  const QCommandLineOption connectTo(
      "connect",
      "Drive the vgt-runtime of this name on the DDS domain (another process or machine) "
      "instead of a runtime of this console's own.",
      "name");
  const QCommandLineOption domain("domain", "DDS domain id for --connect (default: 0).", "id");
  p.addOptions({connectTo, domain});
  if (!p.parse(args)) {
    if (error) *error = p.errorText();
    return false;
  }
  if (p.isSet("help")) {
    if (error) *error = p.helpText();
    return false;
  }
  o.version = p.isSet(version);
  if (p.isSet(connectTo)) {
    o.connect = p.value(connectTo);
    if (o.connect.isEmpty()) {
      if (error) *error = "--connect: expected the runtime's name";
      return false;
    }
  }
  if (p.isSet(domain)) {
    bool ok = false;
    o.domain = p.value(domain).toInt(&ok);
    if (!ok || o.domain < 0 || o.domain > 232) {
      if (error) *error = "--domain: expected a DDS domain id from 0 to 232";
      return false;
    }
  }
  if (p.isSet(replay)) o.replay = p.value(replay);
  if (p.isSet(config)) o.config = p.value(config);
  if (p.isSet(backend)) o.backend = p.value(backend);
  if (p.isSet(plugin)) o.canPlugin = p.value(plugin);
  if (p.isSet(iface)) o.canInterface = p.value(iface);
  if (p.isSet(bitrate)) {
    bool ok = false;
    o.canBitrate = p.value(bitrate).toInt(&ok);
    if (!ok || o.canBitrate <= 0) {
      if (error) *error = "--can-bitrate: expected a positive integer";
      return false;
    }
  }
  if (o.backend != "sim" && o.backend != "can") {
    if (error) *error = QString("--backend: \"%1\" is not sim or can").arg(o.backend);
    return false;
  }
  if (p.isSet(input)) o.input = p.value(input);
  if (!teleopInputKinds().contains(o.input)) {
    if (error) *error = QString("--input: \"%1\" is not spacemouse, gamepad or none").arg(o.input);
    return false;
  }
  o.skipDialog = p.isSet(config) || p.isSet(backend) || p.isSet(plugin) || p.isSet(iface) ||
                 p.isSet(connectTo);
  o.selfTest = p.value(selfTest);
  // The self-test measures a runtime of this process (its loop statistics, its jog).
  if (!o.selfTest.isEmpty() && !o.connect.isEmpty()) {
    if (error)
      *error = "--self-test: runs a runtime of its own; it cannot be combined with --connect";
    return false;
  }
  if (p.isSet(size)) {
    const QStringList wh = p.value(size).split('x');
    if (wh.size() != 2 || wh[0].toInt() < 320 || wh[1].toInt() < 240) {
      if (error) *error = "--size: expected WxH, at least 320x240";
      return false;
    }
    o.size = QSize(wh[0].toInt(), wh[1].toInt());
  }
  if (p.isSet(obstacles)) o.obstacles = p.value(obstacles);
  o.record = !p.isSet(noRecord);
  if (p.isSet(recordDir)) {
    o.recordDir = p.value(recordDir);
    if (o.recordDir.isEmpty()) {
      if (error) *error = "--record-dir: expected a directory";
      return false;
    }
  }
  if (p.isSet(clearance)) {
    bool ok = false;
    o.clearance = p.value(clearance).toDouble(&ok);
    if (!ok || !(o.clearance >= 0.0) || o.clearance > kMaxClearanceSetting) {
      if (error)
        *error =
            QString("--clearance: expected a distance from 0 to %1 in").arg(kMaxClearanceSetting);
      return false;
    }
  }
  if (p.isSet(measure)) o.measureSeconds = p.value(measure).toDouble();
  if (p.isSet(realtime)) {
    bool ok = false;
    o.realtimePriority = p.value(realtime).toInt(&ok);
    if (!ok || o.realtimePriority < 0 || o.realtimePriority > 99) {
      if (error) *error = "--realtime-priority: expected an integer from 0 (off) to 99";
      return false;
    }
  }
  return true;
}

}  // namespace vgt::gui
