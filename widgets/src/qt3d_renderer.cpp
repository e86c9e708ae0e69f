#include "qt3d_line_batch.hpp"
#include "qt3d_mesh_batch.hpp"
#include "vgt/widgets/truss_renderer.hpp"

#include <Qt3DCore/QEntity>
#include <Qt3DExtras/Qt3DWindow>
#include <Qt3DLogic/QFrameAction>
#include <Qt3DRender/QCamera>
#include <Qt3DRender/QCameraSelector>
#include <Qt3DRender/QClearBuffers>
#include <Qt3DRender/QLayer>
#include <Qt3DRender/QLayerFilter>
#include <Qt3DRender/QNoDraw>
#include <Qt3DRender/QRenderCapture>
#include <Qt3DRender/QRenderSurfaceSelector>
#include <Qt3DRender/QViewport>

#include <QElapsedTimer>
#include <QFile>
#include <QMouseEvent>
#include <QSurfaceFormat>
#include <QWheelEvent>
#include <QWidget>

#include <algorithm>
#include <deque>
#include <utility>
#include <vector>

namespace vgt::gui {

Result<QByteArray> loadShader(const QString& file) {
  const QString path = QStringLiteral(":/vgt/shaders/") + file;
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly))
    return fail("shader " + path.toStdString() + ": cannot be read (" +
                f.errorString().toStdString() + ")");
  QByteArray source = f.readAll();
  if (source.isEmpty()) return fail("shader " + path.toStdString() + ": empty");
  return source;
}

namespace {

// Members the 3D view draws as lines: thinner than a pixel at any usual zoom.
bool drawnAsLine(const SceneCylinder& cy) {
  return cy.role == SceneRole::Grid || cy.role == SceneRole::Path;
}

struct Shaders {
  QByteArray lineVertex, lineFragment, litVertex, litFragment;
};

// Three batches, each one entity, one buffer and one draw call: the lines, the opaque shapes
// and the translucent ones. The frame graph draws the opaque layer first and the translucent
// layer after it, sorted back to front and without depth writes, so the cell shows the truss
// inside and behind it. One entity per shape, as before, cost Qt3D per-entity work each frame
// that held llvmpipe far under 60 fps.
class Qt3DRenderer final : public QObject, public TrussRenderer {
 public:
  Qt3DRenderer(QWidget* parent, TrussInput& input, const Shaders& shaders) : input_(input) {
    // Qt 6.4's default Qt3D renderer (RHI) draws on the GUI thread. With a software GL
    // (llvmpipe) a frame takes tens of milliseconds, and frames back to back held the 50 ms
    // hold-to-run refreshes past the runtime's 150 ms deadman: jogs stopped by themselves.
    // The OpenGL renderer draws on a thread of its own. QT3D_RENDERER, when set, still wins.
    if (!qEnvironmentVariableIsSet("QT3D_RENDERER")) qputenv("QT3D_RENDERER", "opengl");
    window_ = new Qt3DExtras::Qt3DWindow();
    // No multisampling: Qt3DWindow asks for 4 samples, and llvmpipe then spent three times as
    // long on a frame (63 against 21 ms of CPU at 1280x585); the lines are two pixels wide
    // instead. Qt3DWindow also makes its format the default one, which the renderer's context
    // follows, so both are set.
    QSurfaceFormat format = window_->format();
    format.setSamples(0);
    window_->setFormat(format);
    QSurfaceFormat::setDefaultFormat(format);
    root_ = new Qt3DCore::QEntity();
    opaqueLayer_ = new Qt3DRender::QLayer(root_);
    translucentLayer_ = new Qt3DRender::QLayer(root_);
    buildFrameGraph();

    auto* frames = new Qt3DLogic::QFrameAction(root_);
    root_->addComponent(frames);
    QObject::connect(frames, &Qt3DLogic::QFrameAction::triggered, this, [this](float) {
      const qint64 now = clock_.elapsed();
      frameTimes_.push_back(now);
      while (!frameTimes_.empty() && now - frameTimes_.front() > 1000) frameTimes_.pop_front();
    });
    clock_.start();
    lines_ = std::make_unique<LineBatch>(root_, shaders.lineVertex, shaders.lineFragment);
    lines_->entity()->addComponent(opaqueLayer_);
    opaque_ = std::make_unique<MeshBatch>(
        root_, litVertexColorMaterial(root_, shaders.litVertex, shaders.litFragment, false),
        opaqueLayer_);
    translucent_ = std::make_unique<MeshBatch>(
        root_, litVertexColorMaterial(root_, shaders.litVertex, shaders.litFragment, true),
        translucentLayer_);
    window_->setRootEntity(root_);
    window_->installEventFilter(this);
    container_ = QWidget::createWindowContainer(window_, parent);
    container_->setMinimumSize(200, 150);
    container_->setFocusPolicy(Qt::NoFocus);
  }

  QString name() const override { return QStringLiteral("Qt3D"); }
  bool is3D() const override { return true; }
  QWidget* widget() const override { return container_; }

  double framesPerSecond() const override {
    return frameTimes_.size() < 2
               ? 0.0
               : 1000.0 * static_cast<double>(frameTimes_.size() - 1) /
                     std::max<qint64>(1, frameTimes_.back() - frameTimes_.front());
  }

  void setCamera(const CameraRig& rig) override {
    Qt3DRender::QCamera* cam = window_->camera();
    cam->lens()->setPerspectiveProjection(rig.fovY, rig.aspect, rig.nearPlane(), rig.farPlane());
    cam->setPosition(rig.position());
    cam->setUpVector(rig.up());
    cam->setViewCenter(rig.target);
    // Back to front depends on where the eye is.
    if (eye_ != rig.position()) {
      eye_ = rig.position();
      drawTranslucent();
    }
  }

  void setScene(const SceneContent& c) override {
    lines_->begin();
    opaque_->begin();
    // The translucent shapes are kept, to be sorted again when the camera moves.
    glassContent_.cylinders.clear();
    glassContent_.spheres.clear();
    glassContent_.boxes.clear();
    for (const auto& cy : c.cylinders) {
      if (drawnAsLine(cy)) {
        // Unlit, the grey grid would sink into the background; lit, it looked this bright.
        lines_->add(cy.a, cy.b, cy.role == SceneRole::Grid ? cy.color.lighter(160) : cy.color);
      } else if (cy.alpha < 1.0f) {
        glassContent_.cylinders.push_back(cy);
      } else {
        opaque_->addCylinder(cy.a, cy.b, cy.radius, cy.color, 1.0f);
      }
    }
    for (const auto& s : c.spheres) {
      if (s.alpha < 1.0f)
        glassContent_.spheres.push_back(s);
      else
        opaque_->addSphere(s.center, s.radius, s.color, 1.0f);
    }
    for (const auto& b : c.boxes) {
      if (b.alpha < 1.0f)
        glassContent_.boxes.push_back(b);
      else
        opaque_->addBox(b.center, b.size, b.rotation, b.color, 1.0f);
    }
    lines_->end();
    opaque_->end();
    drawTranslucent();
  }

  void capture(std::function<void(const QImage&)> done) override {
    Qt3DRender::QRenderCaptureReply* reply = capture_->requestCapture();
    QObject::connect(reply, &Qt3DRender::QRenderCaptureReply::completed, this,
                     [reply, done = std::move(done)] {
                       // Qt 6.4's RHI renderer (the default) reads the OpenGL framebuffer back
                       // bottom-up and does not flip it; the OpenGL renderer (QT3D_RENDERER=opengl)
                       // does. The screenshot tests check the orientation ({P} must land where
                       // CameraRig projects it).
                       const bool rhi = qgetenv("QT3D_RENDERER") != "opengl";
                       done(rhi ? reply->image().mirrored(false, true) : reply->image());
                       reply->deleteLater();
                     });
  }

 protected:
  bool eventFilter(QObject* o, QEvent* e) override {
    if (o == window_) {
      switch (e->type()) {
        case QEvent::MouseButtonPress: {
          auto* m = static_cast<QMouseEvent*>(e);
          input_.handleMousePress(m->position().toPoint(), m->buttons());
          return true;
        }
        case QEvent::MouseMove: {
          auto* m = static_cast<QMouseEvent*>(e);
          input_.handleMouseMove(m->position().toPoint(), m->buttons(), m->modifiers());
          return true;
        }
        case QEvent::Wheel:
          input_.handleWheel(static_cast<QWheelEvent*>(e)->angleDelta().y() / 120.0);
          return true;
        default:
          break;
      }
    }
    return QObject::eventFilter(o, e);
  }

 private:
  struct Glass {
    const SceneCylinder* cylinder;
    const SceneSphere* sphere;
    const SceneBox* box;
    QVector3D centre;
  };

  // One viewport and camera: clear, the opaque layer, the translucent layer, in this order (a
  // frame graph's branches run in the order of its children). The capture sits on the last
  // branch: on the root it read the framebuffer after the first, which only clears.
  void buildFrameGraph() {
    auto* surface = new Qt3DRender::QRenderSurfaceSelector();
    surface->setSurface(window_);
    auto* viewport = new Qt3DRender::QViewport(surface);
    viewport->setNormalizedRect(QRectF(0, 0, 1, 1));
    auto* camera = new Qt3DRender::QCameraSelector(viewport);
    // Qt3DWindow parents its camera to its own frame graph, which is no longer drawn: into
    // the scene with it, or it never reaches the renderer.
    window_->camera()->setParent(root_);
    camera->setCamera(window_->camera());
    auto* clear = new Qt3DRender::QClearBuffers(camera);
    clear->setBuffers(Qt3DRender::QClearBuffers::ColorDepthBuffer);
    clear->setClearColor(palette::background);
    new Qt3DRender::QNoDraw(clear);
    auto* opaque = new Qt3DRender::QLayerFilter(camera);
    opaque->addLayer(opaqueLayer_);
    auto* translucent = new Qt3DRender::QLayerFilter(camera);
    translucent->addLayer(translucentLayer_);
    capture_ = new Qt3DRender::QRenderCapture(translucent);
    window_->setActiveFrameGraph(surface);
  }

  // The translucent shapes, farthest from the eye first.
  void drawTranslucent() {
    glass_.clear();
    for (const auto& cy : glassContent_.cylinders)
      glass_.push_back({&cy, nullptr, nullptr, 0.5f * (cy.a + cy.b)});
    for (const auto& s : glassContent_.spheres) glass_.push_back({nullptr, &s, nullptr, s.center});
    for (const auto& b : glassContent_.boxes) glass_.push_back({nullptr, nullptr, &b, b.center});
    std::sort(glass_.begin(), glass_.end(), [this](const Glass& a, const Glass& b) {
      return (a.centre - eye_).lengthSquared() > (b.centre - eye_).lengthSquared();
    });
    translucent_->begin();
    for (const Glass& g : glass_) {
      if (g.cylinder)
        translucent_->addCylinder(g.cylinder->a, g.cylinder->b, g.cylinder->radius,
                                  g.cylinder->color, g.cylinder->alpha);
      else if (g.sphere)
        translucent_->addSphere(g.sphere->center, g.sphere->radius, g.sphere->color,
                                g.sphere->alpha);
      else
        translucent_->addBox(g.box->center, g.box->size, g.box->rotation, g.box->color,
                             g.box->alpha);
    }
    translucent_->end();
  }

  TrussInput& input_;
  Qt3DExtras::Qt3DWindow* window_ = nullptr;
  QWidget* container_ = nullptr;
  Qt3DRender::QRenderCapture* capture_ = nullptr;
  Qt3DCore::QEntity* root_ = nullptr;
  Qt3DRender::QLayer* opaqueLayer_ = nullptr;
  Qt3DRender::QLayer* translucentLayer_ = nullptr;
  std::unique_ptr<LineBatch> lines_;
  std::unique_ptr<MeshBatch> opaque_, translucent_;
  std::vector<Glass> glass_;
  SceneContent glassContent_;
  QVector3D eye_;
  QElapsedTimer clock_;
  std::deque<qint64> frameTimes_;
};

}  // namespace

Result<std::unique_ptr<TrussRenderer>> makeQt3DRenderer(QWidget* parent, TrussInput& input) {
  Shaders shaders;
  const std::pair<const char*, QByteArray*> files[] = {
      {"unlit_vertex_color.vert", &shaders.lineVertex},
      {"unlit_vertex_color.frag", &shaders.lineFragment},
      {"lit_vertex_color.vert", &shaders.litVertex},
      {"lit_vertex_color.frag", &shaders.litFragment}};
  for (const auto& [file, source] : files) {
    Result<QByteArray> loaded = loadShader(QString::fromLatin1(file));
    if (!loaded) return fail(loaded.error());
    *source = std::move(*loaded);
  }
  return std::unique_ptr<TrussRenderer>(std::make_unique<Qt3DRenderer>(parent, input, shaders));
}

}  // namespace vgt::gui
