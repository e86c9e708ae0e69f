// The Qt3D truss view, rendered for real (xvfb-run + Mesa llvmpipe): the Sec. 4.1 start pose and
// the end of the Fig. 9 +z jog, compared with goldens, and checked for content: actuator colours
// are present, and {P} projected by CameraRig lands on the tool marker in the image.
#include "gui_test_support.hpp"

#include "vgt/widgets/truss_renderer.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QElapsedTimer>
#include <QEventLoop>
#include <QGuiApplication>
#include <QTimer>

#include <limits>

using namespace vgt;
using namespace vgt::gui;

namespace {

QImage captureAfter(TrussView& view, int settleMs) {
  QElapsedTimer t;
  t.start();
  while (t.elapsed() < settleMs) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  QImage out;
  bool done = false;
  view.capture([&](const QImage& img) {
    out = img;
    done = true;
  });
  t.restart();
  while (!done && t.elapsed() < 30000) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  return out;
}

// Renders `state`, checks its content and its golden; returns the full image (or null).
QImage checkView(const ConsoleState& state, const QString& name, bool expectRed) {
  if (QGuiApplication::platformName() == "offscreen") {
    ADD_FAILURE() << "run under xvfb-run";
    return {};
  }
  TrussView view(test::sers(), TrussView::Renderer::Qt3D);
  if (!view.uses3D()) {
    ADD_FAILURE() << "Qt3D does not render here";
    return {};
  }
  view.resize(960, 640);
  view.show();
  view.setState(state);
  view.setPreset(ViewPreset::Iso);

  // First the truss alone (the frame triads and the ghost would mix their red and blue into
  // the colour checks), then everything for the golden.
  view.scene().options = SceneOptions{false, false, false, false, false, true};
  view.setState(state);
  view.clearPath();
  QImage img = captureAfter(view, 2000);
  if (img.isNull()) {
    ADD_FAILURE() << "no frame captured";
    return {};
  }
  img.save(test::artifactPath(name + "-truss"));
  EXPECT_EQ(img.size(), view.viewportSize());

  // The truss is really drawn: green actuators (and red at the Fig. 9 end, where L32 sits at
  // its limit), and the magenta {P} marker exactly where CameraRig projects {P}.
  const int green = test::countHue(img, palette::actuatorGreen);
  const int red = test::countHue(img, palette::actuatorRed, 8, 150, 80);
  EXPECT_GT(green, 100) << "no green actuators in the image";
  if (expectRed) {
    EXPECT_GT(red, 30) << "the batten at its limit is not drawn red";
  } else {
    EXPECT_LT(red, 5);
  }
  const auto projected = view.projectedTool();
  const auto seen = test::centroidOf(img, palette::tool);
  EXPECT_TRUE(projected);
  EXPECT_TRUE(seen) << "the tool marker is not in the image";
  if (projected && seen) {
    EXPECT_LT(std::hypot(projected->x() - seen->x(), projected->y() - seen->y()), 6.0)
        << "{P} projected at (" << projected->x() << ", " << projected->y() << "), marker seen at ("
        << seen->x() << ", " << seen->y() << ")";
  }

  view.scene().options = SceneOptions{};
  view.setState(state);
  view.clearPath();
  const QImage full = captureAfter(view, 1000);
  const std::string why = test::checkGolden(full, name, 0.02, 6.0);
  EXPECT_TRUE(why.empty()) << why;
  return full;
}

// The path of {P} (drawn as one line list, not as cylinders, by the shaders of the resources)
// appears once {P} has moved.
void checkPathDrawn(const ConsoleState& end, const std::vector<Eigen::Vector3d>& path) {
  TrussView view(test::sers(), TrussView::Renderer::Qt3D);
  ASSERT_TRUE(view.uses3D()) << view.fallbackReason().toStdString();
  EXPECT_EQ(view.renderer().name(), "Qt3D");
  EXPECT_TRUE(view.fallbackReason().isEmpty());
  view.resize(960, 640);
  view.show();
  view.scene().options = SceneOptions{false, false, true, false, false, false};
  view.setState(end);
  view.setPreset(ViewPreset::Side);
  view.clearPath();
  const QImage before = captureAfter(view, 1000);
  ConsoleState s = end;
  for (const auto& p : path) {
    ++s.sequence;
    s.toolInBase.translation() = p;
    view.setState(s);
  }
  const QImage after = captureAfter(view, 1000);
  after.save(test::artifactPath("console-view3d-fig9-path"));
  const int yellowBefore = test::countHue(before, palette::path, 4);
  const int yellowAfter = test::countHue(after, palette::path, 4);
  // Seen from the side, the 35 in climb is a vertical line some 100 px long.
  EXPECT_GT(yellowAfter - yellowBefore, 60)
      << "path pixels: " << yellowBefore << " before, " << yellowAfter << " after";
  // It runs straight up: the yellow pixels span far more rows than columns.
  int x0 = after.width(), x1 = -1, y0 = after.height(), y1 = -1;
  for (int y = 0; y < after.height(); ++y)
    for (int x = 0; x < after.width(); ++x) {
      const QColor c = after.pixelColor(x, y);
      if (c.saturation() < 120 || c.value() < 60 || std::abs(c.hue() - palette::path.hue()) > 4)
        continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  EXPECT_GT(y1 - y0, 3 * (x1 - x0))
      << "path pixels span x " << x0 << ".." << x1 << ", y " << y0 << ".." << y1;
}

struct NoInput final : TrussInput {
  void handleMousePress(QPoint, Qt::MouseButtons) override {}
  void handleMouseMove(QPoint, Qt::MouseButtons, Qt::KeyboardModifiers) override {}
  void handleWheel(double) override {}
};

QImage renderAlone(TrussRenderer& r, const SceneContent& scene, const CameraRig& rig) {
  r.setScene(scene);
  r.setCamera(rig);
  QElapsedTimer t;
  t.start();
  while (t.elapsed() < 800) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  QImage out;
  bool done = false;
  r.capture([&](const QImage& img) {
    out = img;
    done = true;
  });
  t.restart();
  while (!done && t.elapsed() < 30000) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  return out;
}

// The start pose in a cell: a sphere 1 in beside a rigid member of module 1 (under the 2 in
// minimum clearance) and the example cell's vessel floor under the truss.
ConsoleState startInACell(SphereObstacle* near) {
  ConsoleState s = test::startState();
  const TrussGeometry g = test::sers()->geometry(s.phi);
  // A member across the view, halfway along the truss, so that the sphere beside it hides
  // neither it nor is hidden by the pedestal.
  double best = std::numeric_limits<double>::infinity();
  for (const auto& mem : g.members) {
    if (mem.kind != MemberKind::Rigid) continue;
    const Eigen::Vector3d a = g.nodes[static_cast<std::size_t>(mem.a)];
    const Eigen::Vector3d b = g.nodes[static_cast<std::size_t>(mem.b)];
    const Eigen::Vector3d mid = 0.5 * (a + b);
    if (std::abs((b - a).normalized().z()) > 0.5 || std::abs(mid.x() - 110.0) > best) continue;
    best = std::abs(mid.x() - 110.0);
    const Eigen::Vector3d out = (b - a).cross(Eigen::Vector3d::UnitZ()).normalized();
    *near = SphereObstacle{mid + out * 7.0, 6.0};
  }
  Pose floor = Pose::Identity();
  floor.translation() = Eigen::Vector3d(120, 0, -40);
  s.cell.obstacles = {*near, BoxObstacle{floor, Eigen::Vector3d(120, 80, 2)}};
  s.cell.names = {"valve", "vessel floor"};
  s.clearance = 2.0;
  ++s.sequence;
  return s;
}

}  // namespace

// Both layers of the Qt3D view: the opaque member first, then the translucent sphere blended
// over it once, without hiding it.
TEST(Render3D, TranslucentShapesBlendOverTheTrussBehindThem) {
  QWidget host;
  host.resize(400, 300);
  NoInput input;
  auto r = makeQt3DRenderer(&host, input);
  ASSERT_TRUE(r) << r.error();
  (*r)->widget()->resize(400, 300);
  host.show();
  const test::TranslucencyCase c = test::translucencyCase(400, 300);
  const QImage glass = renderAlone(**r, c.glass, c.rig);
  const QImage opaque = renderAlone(**r, c.opaque, c.rig);
  const QImage member = renderAlone(**r, c.memberOnly, c.rig);
  ASSERT_FALSE(glass.isNull());
  ASSERT_EQ(glass.size(), QSize(400, 300));
  glass.save(test::artifactPath("view3d-translucency"));
  test::expectBlended(c, glass, opaque, member, 6);
}

// The cell is drawn, translucent, and the member beside the valve is red.
TEST(Render3D, TheCellAndTheProximityColours) {
  SphereObstacle valve;
  ConsoleState s = startInACell(&valve);
  TrussView view(test::sers(), TrussView::Renderer::Qt3D);
  ASSERT_TRUE(view.uses3D());
  view.resize(960, 640);
  view.show();
  view.setState(s);
  view.setPreset(ViewPreset::Iso);
  view.scene().options = SceneOptions{false, false, false, false, true, true};
  ++s.sequence;  // a new snapshot: the view rebuilds its scene
  view.setState(s);
  const QImage img = captureAfter(view, 2000);
  ASSERT_FALSE(img.isNull());
  img.save(test::artifactPath("console-view3d-cell-truss"));
  // Red members: at the start pose none is red by its margin (StartPoseOfSection41), so these
  // are the proximity colour.
  const int red = test::countHue(img, palette::actuatorRed, 8, 150, 80);
  EXPECT_GT(red, 30) << "the member beside the valve is not drawn red";
  // Where the valve's centre projects: the valve's violet over the dark background, neither the
  // background nor the opaque violet.
  const QSize vs = view.viewportSize();
  const auto centre = view.camera().project(toQt(valve.centre), vs.width(), vs.height());
  ASSERT_TRUE(centre);
  const QColor seen = img.pixelColor(centre->toPoint());
  EXPECT_NE(seen.rgb(), palette::background.rgb());
  EXPECT_NEAR(seen.hueF(), palette::obstacle.hueF(), 0.06) << seen.name().toStdString();
  EXPECT_LT(seen.value(), palette::obstacle.value() - 40) << "drawn opaque";
  EXPECT_GT(seen.value(), palette::background.value() + 10) << "not drawn";
  // And with the Cell overlay off, no violet at all, while the member stays red.
  view.scene().options.obstacles = false;
  ++s.sequence;
  view.setState(s);
  const QImage off = captureAfter(view, 1000);
  EXPECT_LT(test::countHue(off, palette::obstacle, 10, 80, 60), 20);
  EXPECT_GT(test::countHue(off, palette::actuatorRed, 8, 150, 80), 30);
  // The whole view, for the golden and the user guide.
  view.scene().options = SceneOptions{};
  ++s.sequence;
  view.setState(s);
  const QImage full = captureAfter(view, 1000);
  const std::string why = test::checkGolden(full, "console-view3d-cell", 0.02, 6.0);
  EXPECT_TRUE(why.empty()) << why;
}

TEST(Render3D, StartPoseOfSection41) {
  const ConsoleState s = test::startState();
  // The start really is Sec. 4.1: Phi = (0, 1 deg, 0, 0, 26.64, 0, 0, 20.72).
  EXPECT_NEAR(s.phi[4], 26.64, 0.01);
  EXPECT_NEAR(s.phi[7], 20.72, 0.01);
  checkView(s, "console-view3d-start", false);
}

TEST(Render3D, EndOfFigure9Jog) {
  std::vector<Eigen::Vector3d> path;
  double tEnd = 0;
  std::string stop;
  const ConsoleState s = test::fig9EndState(&path, &tEnd, &stop);
  std::printf("Fig. 9 jog: stopped at t = %.2f s by \"%s\", {P} = (%.3f, %.3f, %.3f)\n", tEnd,
              stop.c_str(), s.toolInBase.translation().x(), s.toolInBase.translation().y(),
              s.toolInBase.translation().z());
  // The paper's run (docs/paper-run.md): L32 reaches its minimum after about 5.5 s, {P} having
  // gone straight up by some 35 in.
  EXPECT_EQ(stop, "L32 min");
  EXPECT_NEAR(tEnd, 5.46, 0.05);
  EXPECT_GT(s.toolInBase.translation().z() - path.front().z(), 30.0);
  const QImage end = checkView(s, "console-view3d-fig9-end", true);
  checkPathDrawn(s, path);
  // The comparison can tell the two states apart: a view stuck at the start pose would pass
  // the golden of the start, and must fail this one by far more than its tolerance.
  const QImage start(QString(VGT_GUI_GOLDENS) + "/console-view3d-start.png");
  ASSERT_FALSE(start.isNull());
  const test::ImageDiff d = test::compareImages(end, start);
  EXPECT_TRUE(d.sameSize);
  std::printf("Fig. 9 end against the start's golden: %.1f %% of the pixels off\n",
              d.fractionOver * 100);
  EXPECT_GT(d.fractionOver, 0.02 * 3) << "the Fig. 9 end looks like the start";
}
