#include "gui_test_support.hpp"

#include "vgt/config.hpp"
#include "vgt/controller/resolved_rate_controller.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include <gtest/gtest.h>

#include <QDir>
#include <QFileInfo>
#include <QTcpServer>

#include <cmath>
#include <cstdlib>

namespace vgt::gui::test {

std::shared_ptr<const Manipulator> sers() {
  static std::shared_ptr<const Manipulator> m(loadManipulator("sers-8dof"));
  return m;
}

ImageDiff compareImages(const QImage& a0, const QImage& b0, int threshold) {
  ImageDiff d;
  if (a0.size() != b0.size() || a0.isNull()) return d;
  d.sameSize = true;
  const QImage a = a0.convertToFormat(QImage::Format_RGB32),
               b = b0.convertToFormat(QImage::Format_RGB32);
  double sum = 0.0;
  long over = 0;
  for (int y = 0; y < a.height(); ++y) {
    const QRgb* pa = reinterpret_cast<const QRgb*>(a.constScanLine(y));
    const QRgb* pb = reinterpret_cast<const QRgb*>(b.constScanLine(y));
    for (int x = 0; x < a.width(); ++x) {
      const int dr = std::abs(qRed(pa[x]) - qRed(pb[x])),
                dg = std::abs(qGreen(pa[x]) - qGreen(pb[x])),
                db = std::abs(qBlue(pa[x]) - qBlue(pb[x]));
      sum += (dr + dg + db) / 3.0;
      if (std::max({dr, dg, db}) > threshold) ++over;
    }
  }
  const double n = static_cast<double>(a.width()) * a.height();
  d.meanAbs = sum / n;
  d.fractionOver = static_cast<double>(over) / n;
  return d;
}

QString artifactPath(const QString& name) {
  QDir().mkpath(VGT_GUI_ARTIFACTS);
  return QString(VGT_GUI_ARTIFACTS) + "/" + name + ".png";
}

std::string checkGolden(const QImage& image, const QString& name, double maxFractionOver,
                        double maxMeanAbs) {
  if (image.isNull()) return "no image";
  image.save(artifactPath(name));
  const QString golden = QString(VGT_GUI_GOLDENS) + "/" + name + ".png";
  if (qEnvironmentVariableIntValue("VGT_UPDATE_GOLDENS") == 1) {
    QDir().mkpath(VGT_GUI_GOLDENS);
    image.save(golden);
    return {};
  }
  const QImage g(golden);
  if (g.isNull())
    return ("golden " + golden + " is missing; run once with VGT_UPDATE_GOLDENS=1 and review it")
        .toStdString();
  const ImageDiff d = compareImages(image, g);
  if (!d.sameSize)
    return QString("size %1x%2 differs from the golden's %3x%4")
        .arg(image.width())
        .arg(image.height())
        .arg(g.width())
        .arg(g.height())
        .toStdString();
  if (d.fractionOver > maxFractionOver || d.meanAbs > maxMeanAbs) {
    // Keep the difference image next to the run's PNG for the reviewer.
    QImage diff(image.size(), QImage::Format_RGB32);
    const QImage a = image.convertToFormat(QImage::Format_RGB32),
                 b = g.convertToFormat(QImage::Format_RGB32);
    for (int y = 0; y < diff.height(); ++y)
      for (int x = 0; x < diff.width(); ++x) {
        const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
        diff.setPixel(x, y,
                      qRgb(std::abs(qRed(p) - qRed(q)), std::abs(qGreen(p) - qGreen(q)),
                           std::abs(qBlue(p) - qBlue(q))));
      }
    diff.save(artifactPath(name + "-diff"));
    return QString("differs from the golden: %1 % of the pixels off, mean %2 (limits %3 %, %4)")
        .arg(d.fractionOver * 100, 0, 'f', 2)
        .arg(d.meanAbs, 0, 'f', 2)
        .arg(maxFractionOver * 100)
        .arg(maxMeanAbs)
        .toStdString();
  }
  return {};
}

int countColor(const QImage& img, const QColor& c, int tol) {
  int n = 0;
  const QImage a = img.convertToFormat(QImage::Format_RGB32);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const QRgb p = a.pixel(x, y);
      if (std::abs(qRed(p) - c.red()) <= tol && std::abs(qGreen(p) - c.green()) <= tol &&
          std::abs(qBlue(p) - c.blue()) <= tol)
        ++n;
    }
  return n;
}

std::optional<QPointF> centroidOf(const QImage& img, const QColor& c, int tol) {
  double sx = 0, sy = 0;
  int n = 0;
  const QImage a = img.convertToFormat(QImage::Format_RGB32);
  const int targetHue = c.hsvHue();
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const QColor p = QColor::fromRgb(a.pixel(x, y));
      const int dh = std::abs(p.hsvHue() - targetHue);
      if (p.hsvHue() >= 0 && std::min(dh, 360 - dh) <= tol / 4 && p.hsvSaturation() > 150 &&
          p.value() > 60) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  if (n == 0) return std::nullopt;
  return QPointF(sx / n, sy / n);
}

int countHue(const QImage& img, const QColor& c, int hueTol, int minSat, int minVal) {
  int n = 0;
  const QImage a = img.convertToFormat(QImage::Format_RGB32);
  const int target = c.hsvHue();
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const QColor p = QColor::fromRgb(a.pixel(x, y));
      if (p.hsvHue() < 0 || p.hsvSaturation() < minSat || p.value() < minVal) continue;
      const int dh = std::abs(p.hsvHue() - target);
      if (std::min(dh, 360 - dh) <= hueTol) ++n;
    }
  return n;
}

std::unique_ptr<RuntimeConsole> virtualConsole(std::shared_ptr<const Manipulator> m) {
  RuntimeConsole::Options o;
  o.virtualTime = true;
  // These tests are about what the console does, not about the loop's timing (the runtime's
  // tests fault on overruns): under the sanitizers a cycle of sns with a cell takes longer than
  // the 4 ms period, and 25 of them in a row must not end the test's jog with a fault.
  o.runtime.overrunFaultCycles = 0;  // 0: off
  auto made = RuntimeConsole::create(std::move(m), o);
  if (!made) {
    ADD_FAILURE() << "console: " << made.error();
    return nullptr;
  }
  auto rc = std::move(made).value();
  rc->connect();
  ConsoleState s;
  for (int i = 0; i < 10 && !s.connected; ++i) {
    rc->advance(rc->options().runtime.period);
    rc->snapshot(s);
  }
  if (!s.connected) {
    ADD_FAILURE() << "the simulated backend did not connect: " << s.connectError;
    return nullptr;
  }
  return rc;
}

ConsoleState restingState(const Manipulator& m, const JointVector& phi, const JointVector& real) {
  ConsoleState s;
  s.manipulator = m.name();
  s.connected = true;
  s.phi = phi;
  s.realCommanded = s.realMeasured = real;
  s.realMin = m.realMin();
  s.realMax = m.realMax();
  s.toolInBase = m.chain(VirtualModel::Exact).forward(phi);
  s.taskMask = m.task().mask;
  s.sequence = 1;
  return s;
}

ConsoleState startState() {
  auto rc = virtualConsole();
  ConsoleState s;
  if (rc) rc->snapshot(s);
  return s;
}

ConsoleState fig9EndState(std::vector<Eigen::Vector3d>* path, double* tEnd,
                          std::string* stopLabel) {
  const Manipulator& m = *sers();
  ResolvedRateController c(m, ControllerSettings::paper());
  if (c.resetFromReal(*m.startReal) != KinematicsStatus::Ok)
    ADD_FAILURE() << "the Sec. 4.1 start does not assemble";
  const Twist up = (Twist() << 0, 0, 6.5, 0, 0, 0).finished();
  const double dt = 0.01;
  double t = 0.0;
  // The path of {P} on the exact chain, like every pose a view shows.
  // (Returns a vector, not translation()'s view into the temporary pose.)
  auto exactP = [&m](const JointVector& phi) -> Eigen::Vector3d {
    return m.chain(VirtualModel::Exact).forward(phi).translation();
  };
  if (path) path->push_back(exactP(c.state().phi));
  for (int i = 0; i < 20000; ++i) {
    const StepResult& r = c.stepCartesian(up, ControlFrame::base(), dt);
    if (r.status.code != StepCode::Ok) {
      if (stopLabel)
        *stopLabel =
            r.status.code == StepCode::JointLimit ? c.limitLabel(r) : toString(r.status.code);
      break;
    }
    t += dt;
    if (path) path->push_back(exactP(r.phi));
  }
  if (tEnd) *tEnd = t;
  return restingState(m, c.state().phi, c.state().real);
}

int freePort() {
  QTcpServer probe;  // port 0: the kernel picks one nobody uses; closed again on return
  return probe.listen(QHostAddress::LocalHost, 0) ? probe.serverPort() : 0;
}

}  // namespace vgt::gui::test

namespace vgt::gui::test {

TranslucencyCase translucencyCase(int width, int height) {
  TranslucencyCase c;
  c.rig.setPreset(ViewPreset::Top);
  c.rig.target = QVector3D(0, 0, 0);
  c.rig.distance = 120.0f;
  c.rig.aspect = static_cast<float>(width) / static_cast<float>(height);
  SceneCylinder member;
  member.a = QVector3D(-40, 0, 0);
  member.b = QVector3D(40, 0, 0);
  member.radius = 2.5f;
  member.color = palette::actuatorGreen;
  member.role = SceneRole::Actuator;
  SceneSphere sphere;
  sphere.center = QVector3D(0, 0, 12);
  sphere.radius = 9.0f;
  sphere.color = palette::obstacle;
  sphere.alpha = c.alpha;
  sphere.role = SceneRole::Obstacle;
  c.memberOnly.cylinders = {member};
  c.glass = c.memberOnly;
  c.glass.spheres = {sphere};
  c.opaque = c.glass;
  c.opaque.spheres[0].alpha = 1.0f;
  const auto px = [&](const QVector3D& p) {
    const auto q = c.rig.project(p, width, height);
    return q ? q->toPoint() : QPoint(-1, -1);
  };
  c.overMember = px(QVector3D(0, 0, 0));
  c.overBackground = px(QVector3D(0, 5.5f, 12));
  return c;
}

void expectBlended(const TranslucencyCase& c, const QImage& glass, const QImage& opaque,
                   const QImage& memberOnly, int tolerance) {
  const auto check = [&](QPoint p, const QColor& under, const char* what) {
    ASSERT_TRUE(glass.rect().contains(p)) << what << " is outside the image";
    const QColor g = glass.pixelColor(p), o = opaque.pixelColor(p);
    const auto mix = [&](int top, int below) {
      return c.alpha * static_cast<float>(top) + (1.0f - c.alpha) * static_cast<float>(below);
    };
    EXPECT_NEAR(g.red(), mix(o.red(), under.red()), tolerance) << what;
    EXPECT_NEAR(g.green(), mix(o.green(), under.green()), tolerance) << what;
    EXPECT_NEAR(g.blue(), mix(o.blue(), under.blue()), tolerance) << what;
    // Not simply the opaque sphere or what is under it.
    EXPECT_GT(std::abs(g.red() - o.red()) + std::abs(g.green() - o.green()) +
                  std::abs(g.blue() - o.blue()),
              3 * tolerance)
        << what << ": drawn opaque";
  };
  check(c.overBackground, palette::background, "over the background");
  check(c.overMember, memberOnly.pixelColor(c.overMember), "over the member");
  // The probes are where the test means them: the member is there, and only there.
  EXPECT_GT(memberOnly.pixelColor(c.overMember).green(), 120);
  EXPECT_EQ(memberOnly.pixelColor(c.overBackground).rgb(), palette::background.rgb());
}

}  // namespace vgt::gui::test
