// vgt-runtime: the controller runtime as a headless service next to the bus, served to consoles
// anywhere on the network over DDS (docs/distributed.md). It runs vgt::Runtime (SCHED_FIFO) with
// the backend, description and cell chosen at start, records the session, and publishes the
// console protocol and the ROS 2 topics until SIGTERM or SIGINT.
#include "vgt/can/can_backend.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/dds/ros_topics.hpp"
#include "vgt/recording/session_recorder.hpp"
#include "vgt/version.hpp"
#include "vgt/widgets/remote/console_service.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <QCommandLineParser>
#include <QCoreApplication>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace {

std::atomic<bool> gStop{false};
extern "C" void onSignal(int) {
  gStop.store(true);
}

struct Options {
  std::string config = "sers-8dof", backend = "sim", name, obstacles, recordDir;
  std::map<std::string, std::string> can;  // the CAN backend's parameters
  double clearance = -1.0;
  int realtimePriority = 20;
  int domain = -1;  // -1: Cyclone's default (CYCLONEDDS_URI, else 0)
  bool record = true, ros = true;
};

int usage(const QString& text, int code) {
  std::fprintf(code ? stderr : stdout, "%s\n", text.toLocal8Bit().constData());
  return code;
}

bool parse(const QStringList& args, Options& o, QString* error) {
  QCommandLineParser p;
  p.setApplicationDescription(
      "VGT runtime service: the control loop next to the bus, served over DDS to vgt-console "
      "--connect NAME.");
  p.addHelpOption();
  p.addVersionOption();
  const QCommandLineOption config("config", "Manipulator: a built-in name or a description file.",
                                  "name|file", "sers-8dof");
  const QCommandLineOption backend("backend", "Backend: sim (default) or can.", "sim|can", "sim");
  const QCommandLineOption plugin("can-plugin", "Qt SerialBus plugin (socketcan, virtualcan).",
                                  "plugin");
  const QCommandLineOption iface("can-interface", "CAN interface (can0).", "interface");
  const QCommandLineOption bitrate("can-bitrate", "CAN bitrate in bit/s.", "bitrate");
  const QCommandLineOption name("name",
                                "The runtime's name on the DDS domain (default: the manipulator's "
                                "name as a ROS 2 name, sers_8dof).",
                                "name");
  const QCommandLineOption domain("domain", "DDS domain id (default: CYCLONEDDS_URI's, else 0).",
                                  "id");
  const QCommandLineOption obstacles("obstacles", "Work cell: a vgt-obstacles file.", "file");
  const QCommandLineOption clearance("clearance", "Hard minimum clearance to the cell, in.", "in");
  const QCommandLineOption realtime("realtime-priority",
                                    "SCHED_FIFO priority of the loop (0: ordinary; default 20).",
                                    "priority", "20");
  const QCommandLineOption noRecord("no-record", "Do not record the session.");
  const QCommandLineOption recordDir("record-dir", "Where recordings go.", "dir");
  const QCommandLineOption noRos("no-ros-topics", "Do not publish the ROS 2 topics.");
  p.addOptions({config, backend, plugin, iface, bitrate, name, domain, obstacles, clearance,
                realtime, noRecord, recordDir, noRos});
  if (!p.parse(args)) {
    *error = p.errorText();
    return false;
  }
  if (p.isSet("help")) {
    *error = p.helpText();
    return false;
  }
  o.config = p.value(config).toStdString();
  o.backend = p.value(backend).toStdString();
  if (o.backend != "sim" && o.backend != "can") {
    *error = "--backend: \"" + p.value(backend) + "\" is not sim or can";
    return false;
  }
  if (p.isSet(plugin)) o.can["plugin"] = p.value(plugin).toStdString();
  if (p.isSet(iface)) o.can["interface"] = p.value(iface).toStdString();
  if (p.isSet(bitrate)) o.can["bitrate"] = p.value(bitrate).toStdString();
  o.name = p.value(name).toStdString();
  bool ok = true;
  if (p.isSet(domain)) {
    o.domain = p.value(domain).toInt(&ok);
    if (!ok || o.domain < 0 || o.domain > 232) {
      *error = "--domain: expected a DDS domain id from 0 to 232";
      return false;
    }
  }
  o.obstacles = p.value(obstacles).toStdString();
  if (p.isSet(clearance)) {
    o.clearance = p.value(clearance).toDouble(&ok);
    if (!ok || !(o.clearance >= 0.0) || o.clearance > 100.0) {
      *error = "--clearance: expected a distance from 0 to 100 in";
      return false;
    }
  }
  o.realtimePriority = p.value(realtime).toInt(&ok);
  if (!ok || o.realtimePriority < 0 || o.realtimePriority > 99) {
    *error = "--realtime-priority: expected an integer from 0 (off) to 99";
    return false;
  }
  o.record = !p.isSet(noRecord);
  o.recordDir = p.value(recordDir).toStdString();
  o.ros = !p.isSet(noRos);
  return true;
}

// The description's text, as the consoles will load it.
std::string descriptionText(const std::string& nameOrPath) {
  std::string text = vgt::builtinConfigText(nameOrPath);
  if (!text.empty()) return text;
  std::ifstream in(nameOrPath, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const Options& o) {
  using namespace vgt;
  std::shared_ptr<const Manipulator> manipulator;
  try {
    manipulator = loadManipulator(o.config);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "vgt-runtime: %s: %s: %s\n", e.file().c_str(),
                 e.path().empty() ? "(whole file)" : e.path().c_str(), e.reason().c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vgt-runtime: %s: %s\n", o.config.c_str(), e.what());
    return 2;
  }
  if (o.backend == "can") can::registerCanBackend();
  gui::RuntimeConsole::Options ro;
  ro.backend = o.backend;
  ro.backendOptions.configDescription = o.config;
  ro.backendOptions.parameters = o.can;
  if (o.backend == "can") ro.runtime.connectTimeout = 10.0;  // as the console (session.cpp)
  ro.runtime.realtimePriority = o.realtimePriority;
  auto made = gui::RuntimeConsole::create(manipulator, ro);
  if (!made) {
    std::fprintf(stderr, "vgt-runtime: the %s backend cannot be opened: %s\n", o.backend.c_str(),
                 made.error().c_str());
    return 2;
  }
  gui::RuntimeConsole& console = **made;
  std::string cellText;
  try {
    std::optional<ObstacleSet> cell;
    std::string source = o.obstacles;
    if (!o.obstacles.empty())
      cell = loadObstacleSet(o.obstacles);
    else if ((cell = loadManipulatorCell(*manipulator)))
      source = manipulator->cell;
    if (cell) {
      cellText = writeObstacleSet(*cell);
      console.setCell(std::move(*cell), source);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vgt-runtime: the cell cannot be used: %s\n", e.what());
    return 2;
  }
  if (o.clearance >= 0.0) console.setClearance(o.clearance);
  // Reduced speed until an operator chooses otherwise, as a console of its own starts.
  console.setSpeedOverride(kStartSpeedOverride);
  if (o.record) {
    RecordingOptions rec;
    rec.directory = o.recordDir;
    rec.cell = cellText;
    rec.settings = R"({"program": "vgt-runtime", "backend": ")" + o.backend + "\"}";
    const Result<std::string> started = console.runtime().startRecording(rec);
    if (started)
      console.noteInfo("recording to " + *started);
    else
      console.noteWarning("recording off: " + started.error());
  } else {
    console.noteInfo("recording off (--no-record)");
  }
  Result<dds::Participant> participant = dds::Participant::create(
      o.domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(o.domain));
  if (!participant) {
    std::fprintf(stderr, "vgt-runtime: DDS: %s\n", participant.error().c_str());
    return 2;
  }
  remote::ServiceOptions so;
  so.name = o.name.empty() ? dds::rosName(manipulator->name()) : o.name;
  so.descriptionJson = descriptionText(o.config);
  so.rosTopics = o.ros;
  auto service = remote::ConsoleService::create(*participant, console, so);
  if (!service) {
    std::fprintf(stderr, "vgt-runtime: %s\n", service.error().c_str());
    return 2;
  }
  console.connect();
  std::printf("vgt-runtime %s: %s on the %s backend, serving \"%s\" on DDS domain %u\n", kVersion,
              manipulator->name().c_str(), o.backend.c_str(), so.name.c_str(),
              static_cast<unsigned>(participant->domain()));
  std::fflush(stdout);
  // The service's thread is this one; the CAN backend's Qt objects live on threads of their own.
  std::thread serve([&] { (*service)->run(gStop); });
  while (!gStop.load()) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 50);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  serve.join();
  const remote::ServiceStatistics st = (*service)->statistics();
  std::printf("vgt-runtime: stopped; %llu commands, %llu refused, %llu states, %llu events\n",
              static_cast<unsigned long long>(st.commands),
              static_cast<unsigned long long>(st.refused),
              static_cast<unsigned long long>(st.statesPublished),
              static_cast<unsigned long long>(st.eventsPublished));
  (void)console.runtime().stopRecording();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  QCoreApplication::setOrganizationName("vgt");
  QCoreApplication::setApplicationName("vgt-runtime");
  QCoreApplication::setApplicationVersion(vgt::kVersion);
  Options o;
  QString error;
  if (!parse(QCoreApplication::arguments(), o, &error))
    return usage(error, error.startsWith("Usage") ? 0 : 2);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  return run(o);
}
