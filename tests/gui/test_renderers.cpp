// The truss view's renderers alone, on the `offscreen` platform: the shader resources of the
// Qt3D renderer are compiled in and readable; without them the view falls back to the painter
// and says why; the painter renderer draws a scene through a camera and hands the mouse to its
// input.
#include "gui_test_support.hpp"

#include "vgt/widgets/truss_renderer.hpp"
#include "vgt/widgets/truss_view.hpp"

#include <gtest/gtest.h>

#include <QLabel>
#include <QTest>
#include <QWidget>

#include <cmath>

// The resource's registration, by the name qt_add_resources gave it (widgets/CMakeLists.txt).
// At global scope: Q_INIT_RESOURCE declares the functions where it is used.
static void unregisterShaders() {
  Q_CLEANUP_RESOURCE(vgt_widgets_shaders);
}
static void registerShaders() {
  Q_INIT_RESOURCE(vgt_widgets_shaders);
}

using namespace vgt;
using namespace vgt::gui;

namespace {

struct RecordingInput final : TrussInput {
  int presses = 0, moves = 0;
  QPoint lastPos;
  Qt::MouseButtons lastButtons;
  double wheel = 0.0;
  void handleMousePress(QPoint pos, Qt::MouseButtons buttons) override {
    ++presses;
    lastPos = pos;
    lastButtons = buttons;
  }
  void handleMouseMove(QPoint pos, Qt::MouseButtons buttons, Qt::KeyboardModifiers) override {
    ++moves;
    lastPos = pos;
    lastButtons = buttons;
  }
  void handleWheel(double steps) override { wheel += steps; }
};

}  // namespace

TEST(ShaderResources, TheLineShadersAreCompiledIn) {
  const Result<QByteArray> vertex = loadShader("unlit_vertex_color.vert");
  const Result<QByteArray> fragment = loadShader("unlit_vertex_color.frag");
  ASSERT_TRUE(vertex) << vertex.error();
  ASSERT_TRUE(fragment) << fragment.error();
  // GLSL 1.50 core, what the technique's OpenGL 3.2 core filter asks for, with Qt3D's default
  // attribute names and its model-view-projection uniform.
  EXPECT_TRUE(vertex->startsWith("#version 150 core\n"));
  EXPECT_TRUE(fragment->startsWith("#version 150 core\n"));
  EXPECT_TRUE(vertex->contains("in vec3 vertexPosition;"));
  EXPECT_TRUE(vertex->contains("in vec3 vertexColor;"));
  EXPECT_TRUE(vertex->contains("uniform mat4 modelViewProjection;"));
  EXPECT_TRUE(vertex->contains("gl_Position"));
  EXPECT_TRUE(fragment->contains("in vec3 color;"));  // the vertex stage's output
  EXPECT_TRUE(fragment->contains("out vec4 fragColor;"));
}

TEST(ShaderResources, TheMeshShadersAreCompiledIn) {
  const Result<QByteArray> vertex = loadShader("lit_vertex_color.vert");
  const Result<QByteArray> fragment = loadShader("lit_vertex_color.frag");
  ASSERT_TRUE(vertex) << vertex.error();
  ASSERT_TRUE(fragment) << fragment.error();
  EXPECT_TRUE(vertex->startsWith("#version 150 core\n"));
  EXPECT_TRUE(fragment->startsWith("#version 150 core\n"));
  // What MeshBatch's buffer holds (Qt3D's default names) and the uniforms Qt3D sets.
  for (const char* decl :
       {"in vec3 vertexPosition;", "in vec3 vertexNormal;", "in vec4 vertexColor;",
        "uniform mat4 modelViewProjection;", "uniform vec3 eyePosition;", "out vec4 color;"})
    EXPECT_TRUE(vertex->contains(decl)) << decl;
  EXPECT_TRUE(fragment->contains("in vec4 color;"));
  EXPECT_TRUE(fragment->contains("out vec4 fragColor;"));
}

TEST(ShaderResources, AMissingShaderIsAnErrorNamingIt) {
  const Result<QByteArray> missing = loadShader("no_such_shader.frag");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find(":/vgt/shaders/no_such_shader.frag"), std::string::npos)
      << missing.error();
}

TEST(ShaderResources, WithoutThemTheViewFallsBackToThePainterAndSaysWhy) {
  unregisterShaders();
  const bool gone = !loadShader("unlit_vertex_color.vert");
  std::unique_ptr<TrussView> view;
  if (gone) view = std::make_unique<TrussView>(test::sers(), TrussView::Renderer::Qt3D);
  registerShaders();
  ASSERT_TRUE(gone) << "the shader resource did not unregister";
  EXPECT_FALSE(view->uses3D());
  EXPECT_EQ(view->renderer().name(), "2D fallback renderer");
  EXPECT_TRUE(view->fallbackReason().contains(":/vgt/shaders/unlit_vertex_color.vert"))
      << view->fallbackReason().toStdString();
  const auto* info = view->findChild<QLabel*>("trussViewInfo");
  ASSERT_NE(info, nullptr);
  EXPECT_TRUE(info->text().contains("2D fallback renderer (Qt3D: shader"))
      << info->text().toStdString();
  // Registered again, they load as before.
  EXPECT_TRUE(loadShader("unlit_vertex_color.vert"));
}

TEST(PainterRenderer, DrawsTheSceneThroughTheCamera) {
  QWidget parent;
  RecordingInput input;
  const std::unique_ptr<TrussRenderer> r = makePainterRenderer(&parent, input);
  EXPECT_FALSE(r->is3D());
  EXPECT_EQ(r->widget()->parentWidget(), &parent);
  r->widget()->resize(400, 300);

  // A {P} marker at the camera's target lands in the middle of the image.
  SceneContent scene;
  SceneSphere tool;
  tool.center = QVector3D(10, -20, 5);
  tool.radius = 4.0f;
  tool.color = palette::tool;
  scene.spheres.push_back(tool);
  CameraRig rig;
  rig.target = tool.center;
  rig.distance = 100.0f;
  rig.aspect = 400.0f / 300.0f;
  r->setScene(scene);
  r->setCamera(rig);
  QImage img;
  r->capture([&](const QImage& i) { img = i; });
  ASSERT_FALSE(img.isNull());
  EXPECT_EQ(img.size(), QSize(400, 300));
  const auto seen = test::centroidOf(img, palette::tool);
  ASSERT_TRUE(seen) << "the marker is not drawn";
  EXPECT_NEAR(seen->x(), 200.0, 1.5);
  EXPECT_NEAR(seen->y(), 150.0, 1.5);
  // Its radius on screen: 4 in at 100 in under a 40 deg vertical field of view.
  const double focal = 150.0 / std::tan(20.0 * M_PI / 180.0);
  const double expectedArea = M_PI * std::pow(4.0 * focal / 100.0, 2);
  EXPECT_NEAR(test::countColor(img, palette::tool), expectedArea, 0.2 * expectedArea);
  const QColor corner = img.pixelColor(2, 2);
  EXPECT_EQ(corner.rgb(), palette::background.rgb());

  // Turned away from the marker, the camera no longer shows it.
  rig.azimuth += 180.0f;
  rig.target = tool.center + QVector3D(0, 0, 200);
  r->setCamera(rig);
  r->capture([&](const QImage& i) { img = i; });
  EXPECT_EQ(test::countColor(img, palette::tool), 0);
}

TEST(PainterRenderer, HandsTheMouseToItsInput) {
  QWidget parent;
  RecordingInput input;
  const std::unique_ptr<TrussRenderer> r = makePainterRenderer(&parent, input);
  r->widget()->resize(400, 300);
  parent.show();
  QTest::mousePress(r->widget(), Qt::LeftButton, {}, QPoint(30, 40));
  EXPECT_EQ(input.presses, 1);
  EXPECT_EQ(input.lastPos, QPoint(30, 40));
  EXPECT_TRUE(input.lastButtons & Qt::LeftButton);
  QMouseEvent move(QEvent::MouseMove, QPointF(50, 60), r->widget()->mapToGlobal(QPointF(50, 60)),
                   Qt::NoButton, Qt::RightButton, Qt::NoModifier);
  QCoreApplication::sendEvent(r->widget(), &move);
  EXPECT_EQ(input.moves, 1);
  EXPECT_EQ(input.lastPos, QPoint(50, 60));
  EXPECT_TRUE(input.lastButtons & Qt::RightButton);
  QWheelEvent wheel(QPointF(50, 60), r->widget()->mapToGlobal(QPointF(50, 60)), QPoint(),
                    QPoint(0, 240), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QCoreApplication::sendEvent(r->widget(), &wheel);
  EXPECT_DOUBLE_EQ(input.wheel, 2.0);
}

TEST(PainterRenderer, BlendsTranslucentShapesOverWhatIsBehindThem) {
  QWidget parent;
  RecordingInput input;
  const std::unique_ptr<TrussRenderer> r = makePainterRenderer(&parent, input);
  r->widget()->resize(400, 300);
  const test::TranslucencyCase c = test::translucencyCase(400, 300);
  r->setCamera(c.rig);
  auto render = [&](const SceneContent& scene) {
    r->setScene(scene);
    QImage img;
    r->capture([&](const QImage& i) { img = i; });
    return img;
  };
  const QImage glass = render(c.glass), opaque = render(c.opaque), member = render(c.memberOnly);
  ASSERT_FALSE(glass.isNull());
  test::expectBlended(c, glass, opaque, member, 3);
}
