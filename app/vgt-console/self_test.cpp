#include "self_test.hpp"

#include "main_window.hpp"
#include "self_test_report.hpp"
#include "session.hpp"
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <QApplication>
#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QRegularExpression>
#include <QScreen>
#include <QTimer>

#include <sched.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace vgt::gui {

namespace {

// The machine's load while measuring, for the record (the figures mean little without it).
std::string loadAverage() {
  QFile f("/proc/loadavg");
  if (!f.open(QIODevice::ReadOnly)) return "unknown";
  const QStringList parts = QString::fromLatin1(f.readLine()).split(' ');
  return parts.size() >= 3 ? QStringList(parts.mid(0, 3)).join(' ').toStdString() : "unknown";
}

// Whether the control loop got its real-time priority, read from the scheduler itself: "on"
// when a thread of this process runs SCHED_FIFO, "refused" when none does although a priority
// was asked for, "off" when none was.
const char* realtimeState(int requestedPriority) {
  if (requestedPriority <= 0) return "off";
  for (const QString& tid : QDir("/proc/self/task").entryList(QDir::Dirs | QDir::NoDotAndDotDot))
    if (sched_getscheduler(static_cast<pid_t>(tid.toInt())) == SCHED_FIFO) return "on";
  return "refused";
}

// The jog of --measure: {P} up and down between 1 and 7 in above the start (the SERS starts
// with theta2 on its limit, so going below the start would stop at it), reversing by position,
// not by time, so that a refresh the UI thread delivers late only shortens one stroke. It also
// measures how late the UI thread runs the 50 ms refresh: the deadman stops a jog after 150 ms.
struct MeasuredJog {
  Eigen::Vector3d start, last;
  bool up = true;
  double travel = 0.0;  // inches {P} moved
  QElapsedTimer sinceTick;
  qint64 worstGapMs = 0;
  int lateTicks = 0;

  explicit MeasuredJog(const Eigen::Vector3d& p) : start(p), last(p) {}

  void tick(const ConsoleState& s, ConsoleCommands& commands, bool warmedUp) {
    if (sinceTick.isValid() && warmedUp) {
      worstGapMs = std::max(worstGapMs, sinceTick.elapsed());
      lateTicks += sinceTick.elapsed() > 100;
    }
    sinceTick.start();
    const Eigen::Vector3d p = s.toolInBase.translation();
    travel += (p - last).norm();
    last = p;
    // A jog sent before the enable has landed would be refused (and stay refused while held).
    if (s.mode != Mode::Enabled && s.mode != Mode::Jogging) return;
    if (p.z() > start.z() + 7.0) up = false;
    if (p.z() < start.z() + 1.0) up = true;
    Twist t = Twist::Zero();
    t[2] = up ? 0.5 : -0.5;
    commands.jogCartesian(t);
  }
};

// The CPU time of the whole process (every thread: the UI, Qt3D's renderer and llvmpipe's
// rasterisers, the control loop), in ms. Per frame it tells what a frame costs however busy
// the machine is with other work, which the frame rate alone does not.
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto ms = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) * 1e-3;
  };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

}  // namespace

int deadmanStops(const ConsoleState& s) {
  return static_cast<int>(
      std::count_if(s.events.begin(), s.events.end(),
                    [](const ConsoleEvent& e) { return e.kind == EventKind::Deadman; }));
}

int runSelfTest(const StartOptions& o) {
  QString err;
  auto session = startSession(o, &err);
  if (!session) {
    std::fprintf(stderr, "vgt-console --self-test: %s\n", err.toLocal8Bit().constData());
    return 2;
  }
  MainWindow w(*session);
  w.show();
  // Sized once shown, after the window has placed itself: the layout's minimum is right then.
  QCoreApplication::processEvents();
  w.resize(o.size);
  w.hub()->start();
  QElapsedTimer clock;
  clock.start();
  // Let the view render a few frames; with --measure, jog for S seconds while sampling the
  // frame rate once a second, then capture.
  const int warmUpMs = 1500;
  QTimer jogTimer, sample;
  std::vector<double> fps;
  double cpuAtWarmUp = -1.0;
  MeasuredJog jog(w.hub()->state().toolInBase.translation());
  if (o.measureSeconds > 0) {
    session->backend->enable(true);
    session->backend->setSpeedOverride(1.0);
    QObject::connect(&jogTimer, &QTimer::timeout, [&] {
      jog.tick(w.hub()->state(), *session->backend, clock.elapsed() > warmUpMs);
    });
    jogTimer.start(50);
    QObject::connect(&sample, &QTimer::timeout, [&] {
      if (clock.elapsed() <= warmUpMs) return;
      if (cpuAtWarmUp < 0) {
        cpuAtWarmUp = processCpuMs();
        return;
      }
      fps.push_back(w.trussView()->framesPerSecond());
    });
    sample.start(1000);
  }
  const int waitMs = warmUpMs + static_cast<int>(o.measureSeconds * 1000);
  int stops = 0;
  double cpuMsPerFrame = 0.0;
  QTimer::singleShot(waitMs, &w, [&] {
    // Each sample is the rate over the second before it, so their sum counts the frames since
    // the CPU time was first read.
    double frames = 0.0;
    for (double f : fps) frames += f;
    if (cpuAtWarmUp >= 0 && frames > 0) cpuMsPerFrame = (processCpuMs() - cpuAtWarmUp) / frames;
    jogTimer.stop();
    sample.stop();
    // Counted now: releasing the jog to end the measurement stops it 150 ms later, and that
    // stop is not one of the UI thread's late refreshes.
    stops = deadmanStops(w.hub()->state());
    // The whole window as the X server shows it (with the GL content), next to the 3D view's
    // own capture: <path>-window.png.
    if (QScreen* scr = w.screen()) {
      QString wp = o.selfTest;
      wp.replace(QRegularExpression("\\.png$"), "");
      scr->grabWindow(w.winId()).save(wp + "-window.png");
    }
    w.trussView()->capture([&](const QImage& img) {
      int rc = 1;
      if (img.isNull() || !img.save(o.selfTest)) {
        std::fprintf(stderr, "vgt-console --self-test: no image captured or cannot write %s\n",
                     o.selfTest.toLocal8Bit().constData());
      } else {
        if (fps.empty()) fps.push_back(w.trussView()->framesPerSecond());
        SelfTestFigures f;
        f.screenshot = o.selfTest;
        f.image = img.size();
        f.view = w.trussView()->viewportSize();
        f.window = w.size();
        f.renderer = w.trussView()->uses3D() ? "qt3d" : "painter";
        f.fps = fps;
        f.cpuMsPerFrame = cpuMsPerFrame;
        f.joggedInches = jog.travel;
        f.deadmanStops = stops;
        f.uiGapMaxMs = jog.worstGapMs;
        f.uiGapsOver100ms = jog.lateTicks;
        f.loadAverage = loadAverage();
        f.realtime = realtimeState(o.realtimePriority);
        f.loop = session->backend->runtime().statistics();
        std::printf("%s\n", selfTestReport(f).c_str());
        std::fflush(stdout);
        rc = 0;
      }
      qApp->exit(rc);
    });
  });
  QTimer::singleShot(waitMs + 20000, &w, [&] {
    std::fprintf(stderr,
                 "vgt-console --self-test: the 3D view did not deliver a frame within 20 s\n");
    qApp->exit(3);
  });
  const int code = qApp->exec();
  session->backend->stopMotion();
  return code;
}

}  // namespace vgt::gui
