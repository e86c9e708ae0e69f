// vgt-drive-sim: the drives of a manipulator, emulated on a CAN bus (docs/can-interface.md).
//
//   vgt-drive-sim --config sers-8dof --can-plugin virtualcan --can-interface can0
//   vgt-drive-sim --heartbeat-loss 3@5 --drive-fault 2@10:0x2310 ...

#include "vgt/can/bus_load.hpp"
#include "vgt/can/can_config.hpp"
#include "vgt/can/drive_emulator.hpp"
#include "vgt/config.hpp"
#include "vgt/version.hpp"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QTimer>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

using namespace vgt;
using namespace vgt::can;

namespace {

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "vgt-drive-sim: %s\n", msg.c_str());
  std::exit(2);
}

// "N@T[+D]" or "N@T[:CODE]": node, seconds after it is enabled, and a duration or a code.
struct Spec {
  int node = 0;
  double at = 0.0, duration = -1.0;
  std::uint16_t code = 0;
  bool hasCode = false;
};

// Every number on this command line is read whole: "abc", "5x", "nan" and "inf" are errors,
// never a zero or a NaN that slips past a range check.
double parseNumber(const std::string& s, const std::string& opt, const std::string& what) {
  try {
    std::size_t used = 0;
    const double d = std::stod(s, &used);
    if (used == s.size() && std::isfinite(d)) return d;
  } catch (...) {
  }
  die("--" + opt + ": '" + s + "' is not " + what);
}

// A whole number in [lo, hi].
long parseInteger(const std::string& s, const std::string& opt, long lo, long hi, int base = 10) {
  try {
    std::size_t used = 0;
    const long n = std::stol(s, &used, base);
    if (used == s.size() && n >= lo && n <= hi) return n;
  } catch (...) {
  }
  die("--" + opt + ": '" + s + "' is not a whole number in [" + std::to_string(lo) + ", " +
      std::to_string(hi) + "]");
}

// The longest time any option may name: a day, well inside QTimer's 24.8-day int range.
constexpr double kMaxSeconds = 86400.0;

int parseNode(const std::string& s, const std::string& opt) {
  if (s == "all") return 0;
  return static_cast<int>(parseInteger(s, opt, 0, 127));
}

double parseSeconds(const std::string& s, const std::string& opt) {
  const double d = parseNumber(s, opt, "a time in seconds");
  if (d < 0.0 || d > kMaxSeconds) die("--" + opt + ": " + s + " s is outside [0, 86400] s");
  return d;
}

Spec parseSpec(const std::string& text, const std::string& opt, bool withNode) {
  Spec sp;
  std::string rest = text;
  if (withNode) {
    const auto at = rest.find('@');
    if (at == std::string::npos) die("--" + opt + ": expected NODE@SECONDS, found '" + text + "'");
    sp.node = parseNode(rest.substr(0, at), opt);
    rest = rest.substr(at + 1);
  }
  const auto plus = rest.find('+'), colon = rest.find(':');
  if (plus != std::string::npos) {
    sp.duration = parseSeconds(rest.substr(plus + 1), opt);
    rest = rest.substr(0, plus);
  } else if (colon != std::string::npos) {
    sp.code = static_cast<std::uint16_t>(parseInteger(rest.substr(colon + 1), opt, 0, 0xFFFF, 0));
    sp.hasCode = true;
    rest = rest.substr(0, colon);
  }
  sp.at = parseSeconds(rest, opt);
  return sp;
}

// "NODE:VALUE", the value in [0, hi] (`unit` names it in errors).
std::pair<int, double> parsePair(const std::string& text, const std::string& opt, double hi,
                                 const std::string& unit) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) die("--" + opt + ": expected NODE:VALUE, found '" + text + "'");
  const std::string value = text.substr(colon + 1);
  const double v = parseNumber(value, opt, "a number");
  if (!(v >= 0.0 && v <= hi))
    die("--" + opt + ": " + value + " is outside [0, " + QString::number(hi).toStdString() + "]" +
        unit);
  return {parseNode(text.substr(0, colon), opt), v};
}

void printBusLoad(const CanConfig& cfg, const std::string& name) {
  const int nodes = static_cast<int>(cfg.axes.size());
  std::printf(
      "Bus load of %s: %d drives, SYNC + RPDO1 (6 bytes) + TPDO1 (6 bytes) per node per cycle,\n"
      "heartbeat every %d ms; classic CAN, 11-bit ids, worst-case bit stuffing.\n\n",
      name.c_str(), nodes, cfg.heartbeatProducerMs);
  std::printf("%-10s", "rate \\ bit/s");
  const int rates[] = {100, 250, 500, 1000};
  const int bitrates[] = {125000, 250000, 500000, 1000000};
  for (int b : bitrates) std::printf("%10d", b);
  std::printf("\n");
  for (int r : rates) {
    std::printf("%6d Hz   ", r);
    for (int b : bitrates)
      std::printf("%9.1f%%", 100.0 * busLoad(nodes, r, b, cfg.heartbeatProducerMs).load);
    std::printf("\n");
  }
  std::printf("%-12s", "max rate");
  for (int b : bitrates)
    std::printf("%8.0f Hz", busLoad(nodes, 100, b, cfg.heartbeatProducerMs).maxRateHz);
  std::printf("\n%-12s", "at 70 %");
  for (int b : bitrates)
    std::printf("%8.0f Hz", busLoad(nodes, 100, b, cfg.heartbeatProducerMs).maxRateHzAt70);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  QCoreApplication::setApplicationName("vgt-drive-sim");
  QCoreApplication::setApplicationVersion(kVersion);

  QCommandLineParser p;
  p.setApplicationDescription(
      "Emulated CiA 402 drives, one CANopen node per actuator of a manipulator, for the CAN "
      "backend\n"
      "without hardware. Node ids, counts per unit and directions come from the description's\n"
      "hardware.can section (or the defaults: nodes 1..n in real-joint order). Fault times count\n"
      "from the moment the node is Operation enabled. See docs/can-interface.md.");
  p.addHelpOption();
  p.addVersionOption();
  // The same default as vgt-sim and vgt-console, so that the drives and the master agree on
  // the node layout when neither is given --config.
  const QCommandLineOption config(
      {"c", "config"}, "Manipulator description: a built-in name or a file (default sers-8dof).",
      "name|file", "sers-8dof");
  // --can-plugin / --can-interface as in vgt-sim and vgt-console; the short forms also work.
  const QCommandLineOption plugin(QStringList{"can-plugin", "plugin"},
                                  "QCanBus plugin (default virtualcan).", "plugin", "virtualcan");
  const QCommandLineOption interface(
      QStringList{"can-interface", "interface"},
      "CAN interface, e.g. can0 or tcp://127.0.0.1:35468/can0 (default can0).", "name", "can0");
  const QCommandLineOption bitrate(
      "bitrate", "Set this bitrate on the device (socketcan; needs privileges).", "bit/s");
  const QCommandLineOption start("start",
                                 "Start positions, comma separated, in the description's units "
                                 "(default: its start, else mid-range).",
                                 "L1,L2,...");
  const QCommandLineOption hbLoss(
      "heartbeat-loss", "Node N stops its heartbeat T s after enable, for D s (default: for good).",
      "N@T[+D]");
  const QCommandLineOption driveFault(
      "drive-fault", "Node N enters Fault with an EMCY (code, default 0x2310) T s after enable.",
      "N@T[:CODE]");
  const QCommandLineOption silentFault("drive-fault-silent",
                                       "Like --drive-fault but without the EMCY.", "N@T");
  const QCommandLineOption emcy(
      "emcy", "Node N sends an EMCY (default 0x4210) T s after enable, and stays enabled.",
      "N@T[:CODE]");
  const QCommandLineOption stuck(
      "stuck", "Node N's actuator stops moving T s after enable, for D s.", "N@T[+D]");
  const QCommandLineOption drop("drop", "Drop this fraction of node N's TPDOs (N may be 'all').",
                                "N:FRACTION");
  const QCommandLineOption late("late", "Delay node N's TPDOs by MS milliseconds (N may be 'all').",
                                "N:MS");
  const QCommandLineOption silence(
      "bus-silence", "Nothing is sent or received from T s after all drives are enabled, for D s.",
      "T[+D]");
  const QCommandLineOption realtime(
      "realtime", "Run the bus thread SCHED_FIFO at this priority (best effort).", "priority");
  const QCommandLineOption duration("duration", "Exit after this many seconds.", "seconds");
  const QCommandLineOption status("status", "Print every node's state every this many seconds.",
                                  "seconds");
  const QCommandLineOption load(
      "bus-load",
      "Print the bus load of this manipulator at each control rate and bitrate, and exit.");
  for (const auto* o :
       {&config, &plugin, &interface, &bitrate, &start, &hbLoss, &driveFault, &silentFault, &emcy,
        &stuck, &drop, &late, &silence, &realtime, &duration, &status, &load})
    p.addOption(*o);
  p.process(app);

  const std::string configName = p.value(config).toStdString();
  std::unique_ptr<Manipulator> m;
  CanConfig cfg;
  try {
    m = loadManipulator(configName);
    cfg = loadCanConfig(configName, *m);
  } catch (const std::exception& e) {
    die(e.what());
  }
  // Every option is checked before anything starts (even --bus-load, which exits at once).
  cfg.plugin = p.value(plugin).toStdString();
  cfg.interface = p.value(interface).toStdString();
  if (p.isSet(bitrate)) {
    cfg.bitrate =
        static_cast<int>(parseInteger(p.value(bitrate).toStdString(), "bitrate", 10000, 1000000));
    cfg.setBitrate = true;
  }
  if (p.isSet(realtime))
    cfg.realtimePriority =
        static_cast<int>(parseInteger(p.value(realtime).toStdString(), "realtime", 0, 99));
  double runFor = 0.0;
  if (p.isSet(duration)) {
    runFor = parseNumber(p.value(duration).toStdString(), "duration", "a time in seconds");
    if (!(runFor > 0.0 && runFor <= kMaxSeconds))
      die("--duration: must be in (0, 86400] s, found " + p.value(duration).toStdString());
  }
  double statusEvery = 0.0;
  if (p.isSet(status)) {
    statusEvery = parseNumber(p.value(status).toStdString(), "status", "a time in seconds");
    if (!(statusEvery >= 0.05 && statusEvery <= 3600.0))
      die("--status: must be in [0.05, 3600] s, found " + p.value(status).toStdString());
  }

  JointVector startPos(m->realDof());
  if (m->startReal)
    startPos = *m->startReal;
  else
    startPos = 0.5 * (m->realMin() + m->realMax());
  if (p.isSet(start)) {
    const QStringList parts = p.value(start).split(',');
    if (parts.size() != m->realDof())
      die("--start: expected " + std::to_string(m->realDof()) + " values");
    for (int k = 0; k < m->realDof(); ++k) {
      const double shown = parseNumber(parts[k].toStdString(), "start", "a number");
      const double v = m->realIsAngle(k) ? degToRad(shown) : shown;
      if (!(v >= m->realMin()[k] && v <= m->realMax()[k])) {
        const bool a = m->realIsAngle(k);
        const double lo = a ? radToDeg(m->realMin()[k]) : m->realMin()[k],
                     hi = a ? radToDeg(m->realMax()[k]) : m->realMax()[k];
        die("--start: " + m->realNames()[static_cast<std::size_t>(k)] + " = " +
            parts[k].toStdString() + " is outside its limits [" +
            QString::number(lo).toStdString() + ", " + QString::number(hi).toStdString() + "]");
      }
      startPos[k] = v;
    }
  }
  // The fault options, all read before the drives start.
  const auto values = [&](const QCommandLineOption& o) {
    std::vector<std::string> out;
    for (const auto& v : p.values(o)) out.push_back(v.toStdString());
    return out;
  };
  std::vector<Spec> hbSpecs, faultSpecs, silentSpecs, emcySpecs, stuckSpecs;
  for (const auto& v : values(hbLoss)) hbSpecs.push_back(parseSpec(v, "heartbeat-loss", true));
  for (const auto& v : values(driveFault)) faultSpecs.push_back(parseSpec(v, "drive-fault", true));
  for (const auto& v : values(silentFault))
    silentSpecs.push_back(parseSpec(v, "drive-fault-silent", true));
  for (const auto& v : values(emcy)) emcySpecs.push_back(parseSpec(v, "emcy", true));
  for (const auto& v : values(stuck)) stuckSpecs.push_back(parseSpec(v, "stuck", true));
  std::vector<std::pair<int, double>> drops, lates;
  for (const auto& v : values(drop)) {
    drops.push_back(parsePair(v, "drop", 1.0, " (a fraction)"));
  }
  for (const auto& v : values(late)) {
    lates.push_back(parsePair(v, "late", 10000.0, " ms"));
  }
  std::optional<Spec> silenceSpec;
  if (p.isSet(silence))
    silenceSpec = parseSpec(p.value(silence).toStdString(), "bus-silence", false);
  if (p.isSet(load)) {
    printBusLoad(cfg, m->name());
    return 0;
  }

  DriveEmulator drives(cfg, startPos);
  if (const auto started = drives.start(); !started) die(started.error());

  for (const Spec& s : hbSpecs) drives.injectHeartbeatLoss(s.node, s.at, s.duration);
  for (const Spec& s : faultSpecs)
    drives.injectDriveFault(s.node, s.at, s.hasCode ? s.code : 0x2310, true);
  for (const Spec& s : silentSpecs)
    drives.injectDriveFault(s.node, s.at, s.hasCode ? s.code : 0x2310, false);
  for (const Spec& s : emcySpecs) drives.injectEmcy(s.node, s.at, s.hasCode ? s.code : 0x4210);
  for (const Spec& s : stuckSpecs) drives.injectStuck(s.node, s.at, s.duration);
  for (const auto& [n, f] : drops) drives.setDropTpdo(n, f);
  for (const auto& [n, d] : lates) drives.setLateTpdo(n, static_cast<int>(d));
  if (silenceSpec) drives.injectBusSilence(silenceSpec->at, silenceSpec->duration);

  std::string ids;
  for (const auto& a : cfg.axes)
    ids += (ids.empty() ? "" : ", ") + std::to_string(a.nodeId) + "=" + a.joint;
  std::printf("vgt-drive-sim %s: %s, %zu drives (nodes %s) on %s %s; waiting for the master\n",
              kVersion, m->name().c_str(), cfg.axes.size(), ids.c_str(), cfg.plugin.c_str(),
              cfg.interface.c_str());
  std::fflush(stdout);

  // Announce state changes (and, with --status, the whole picture) for the operator.
  QTimer watch;
  bool wasEnabled = false;
  double sinceStatus = 0.0;
  QObject::connect(&watch, &QTimer::timeout, [&] {
    const bool en = drives.allEnabled();
    if (en != wasEnabled) {
      std::printf(en ? "all drives Operation enabled\n"
                     : "not every drive is Operation enabled any more\n");
      std::fflush(stdout);
      wasEnabled = en;
    }
    sinceStatus += 0.05;
    if (statusEvery > 0.0 && sinceStatus >= statusEvery) {
      sinceStatus = 0.0;
      for (const auto& n : drives.snapshot()) {
        const AxisConfig* a = cfg.axisOfNode(n.nodeId);
        const double shown = a && a->angle ? radToDeg(n.position) : n.position;
        std::printf("node %3d %-6s %-16s %-22s %10.4f\n", n.nodeId, a ? a->joint.c_str() : "",
                    nmtStateName(n.nmt), driveStateName(n.state), shown);
      }
      std::fflush(stdout);
    }
  });
  watch.start(50);
  if (p.isSet(duration))
    QTimer::singleShot(static_cast<int>(std::lround(runFor * 1000.0)), &app,
                       &QCoreApplication::quit);
  const int rc = app.exec();
  drives.stop();
  return rc;
}
