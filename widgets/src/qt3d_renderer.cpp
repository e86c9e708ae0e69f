#include "qt3d_line_batch.hpp"
#include "vgt/widgets/truss_renderer.hpp"

#include <Qt3DCore/QEntity>
#include <Qt3DCore/QTransform>
#include <Qt3DExtras/QCuboidMesh>
#include <Qt3DExtras/QCylinderMesh>
#include <Qt3DExtras/QForwardRenderer>
#include <Qt3DExtras/QPhongAlphaMaterial>
#include <Qt3DExtras/QPhongMaterial>
#include <Qt3DExtras/QSphereMesh>
#include <Qt3DExtras/Qt3DWindow>
#include <Qt3DLogic/QFrameAction>
#include <Qt3DRender/QCamera>
#include <Qt3DRender/QDirectionalLight>
#include <Qt3DRender/QPointLight>
#include <Qt3DRender/QRenderCapture>

#include <QElapsedTimer>
#include <QFile>
#include <QMouseEvent>
#include <QWheelEvent>
#include <QWidget>

#include <algorithm>
#include <deque>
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

// Pools of entities (one shared unit mesh per shape, a transform and a material each), updated
// in place, so a new snapshot costs transform writes, not allocations.
class Qt3DRenderer final : public QObject, public TrussRenderer {
 public:
  struct Item {
    Qt3DCore::QEntity* entity = nullptr;
    Qt3DCore::QTransform* transform = nullptr;
    Qt3DExtras::QPhongMaterial* opaque = nullptr;
    Qt3DExtras::QPhongAlphaMaterial* translucent = nullptr;
  };
  enum Shape { Cylinder, Sphere, Box, ShapeCount };

  Qt3DRenderer(QWidget* parent, TrussInput& input, const QByteArray& lineVertexShader,
               const QByteArray& lineFragmentShader)
      : input_(input) {
    // Qt 6.4's default Qt3D renderer (RHI) draws on the GUI thread. With a software GL
    // (llvmpipe) a frame takes tens of milliseconds, and frames back to back held the 50 ms
    // hold-to-run refreshes past the runtime's 150 ms deadman: jogs stopped by themselves.
    // The OpenGL renderer draws on a thread of its own. QT3D_RENDERER, when set, still wins.
    if (!qEnvironmentVariableIsSet("QT3D_RENDERER")) qputenv("QT3D_RENDERER", "opengl");
    window_ = new Qt3DExtras::Qt3DWindow();
    window_->defaultFrameGraph()->setClearColor(palette::background);
    capture_ = new Qt3DRender::QRenderCapture();
    window_->activeFrameGraph()->setParent(capture_);
    window_->setActiveFrameGraph(capture_);
    root_ = new Qt3DCore::QEntity();
    auto* cyl = new Qt3DExtras::QCylinderMesh(root_);
    cyl->setRadius(1.0f);
    cyl->setLength(1.0f);
    cyl->setSlices(14);
    cyl->setRings(2);
    auto* sph = new Qt3DExtras::QSphereMesh(root_);
    sph->setRadius(1.0f);
    sph->setSlices(18);
    sph->setRings(12);
    auto* box = new Qt3DExtras::QCuboidMesh(root_);
    meshes_[Cylinder] = cyl;
    meshes_[Sphere] = sph;
    meshes_[Box] = box;

    auto* lightEntity = new Qt3DCore::QEntity(root_);
    auto* sun = new Qt3DRender::QDirectionalLight(lightEntity);
    sun->setWorldDirection(QVector3D(-0.3f, 0.4f, -1.0f));
    sun->setIntensity(0.7f);
    lightEntity->addComponent(sun);
    headEntity_ = new Qt3DCore::QEntity(root_);
    auto* head = new Qt3DRender::QPointLight(headEntity_);
    head->setIntensity(0.6f);
    headTransform_ = new Qt3DCore::QTransform(headEntity_);
    headEntity_->addComponent(head);
    headEntity_->addComponent(headTransform_);

    auto* frames = new Qt3DLogic::QFrameAction(root_);
    root_->addComponent(frames);
    QObject::connect(frames, &Qt3DLogic::QFrameAction::triggered, this, [this](float) {
      const qint64 now = clock_.elapsed();
      frameTimes_.push_back(now);
      while (!frameTimes_.empty() && now - frameTimes_.front() > 1000) frameTimes_.pop_front();
    });
    clock_.start();
    lines_ = std::make_unique<LineBatch>(root_, lineVertexShader, lineFragmentShader);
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
    headTransform_->setTranslation(rig.position());
  }

  void setScene(const SceneContent& c) override {
    lines_->begin();
    for (const auto& cy : c.cylinders) {
      if (drawnAsLine(cy)) {
        // Unlit, the grey grid would sink into the background; lit, it looked this bright.
        lines_->add(cy.a, cy.b, cy.role == SceneRole::Grid ? cy.color.lighter(160) : cy.color);
        continue;
      }
      const QVector3D d = cy.b - cy.a;
      const float len = d.length();
      if (len < 1e-6f) continue;
      Item& it = take(Cylinder, cy.alpha < 1.0f);
      it.transform->setTranslation(0.5f * (cy.a + cy.b));
      it.transform->setRotation(QQuaternion::rotationTo(QVector3D(0, 1, 0), d / len));
      it.transform->setScale3D(QVector3D(cy.radius, len, cy.radius));
      paint(it, cy.color, cy.alpha);
    }
    for (const auto& s : c.spheres) {
      Item& it = take(Sphere, s.alpha < 1.0f);
      it.transform->setTranslation(s.center);
      it.transform->setRotation(QQuaternion());
      it.transform->setScale(s.radius);
      paint(it, s.color, s.alpha);
    }
    for (const auto& b : c.boxes) {
      Item& it = take(Box, b.alpha < 1.0f);
      it.transform->setTranslation(b.center);
      it.transform->setRotation(b.rotation);
      it.transform->setScale3D(b.size);
      paint(it, b.color, b.alpha);
    }
    for (int s = 0; s < ShapeCount; ++s)
      for (int t = 0; t < 2; ++t) {
        auto& pool = pools_[s][t];
        const std::size_t n = usedNow_[s][t];
        for (std::size_t i = n; i < pool.size(); ++i) pool[i].entity->setEnabled(false);
        usedNow_[s][t] = 0;
      }
    lines_->end();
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
  // The i-th item of a shape, from the opaque or the translucent pool (materials differ in
  // type in Qt3D, so the pools are separate).
  Item& take(Shape s, bool translucent) {
    auto& pool = pools_[s][translucent ? 1 : 0];
    std::size_t& n = usedNow_[s][translucent ? 1 : 0];
    if (n == pool.size()) {
      Item it;
      it.entity = new Qt3DCore::QEntity(root_);
      it.transform = new Qt3DCore::QTransform(it.entity);
      it.entity->addComponent(meshes_[s]);
      it.entity->addComponent(it.transform);
      if (translucent) {
        it.translucent = new Qt3DExtras::QPhongAlphaMaterial(it.entity);
        it.entity->addComponent(it.translucent);
      } else {
        it.opaque = new Qt3DExtras::QPhongMaterial(it.entity);
        it.opaque->setShininess(30.0f);
        it.entity->addComponent(it.opaque);
      }
      pool.push_back(it);
    }
    Item& it = pool[n++];
    it.entity->setEnabled(true);
    return it;
  }

  static void paint(Item& it, const QColor& c, float alpha) {
    const QColor ambient =
        QColor::fromRgbF(c.redF() * 0.45f, c.greenF() * 0.45f, c.blueF() * 0.45f);
    if (it.opaque) {
      if (it.opaque->diffuse() != c) {
        it.opaque->setDiffuse(c);
        it.opaque->setAmbient(ambient);
        it.opaque->setSpecular(QColor(40, 40, 40));
      }
    } else if (it.translucent) {
      it.translucent->setDiffuse(c);
      it.translucent->setAmbient(ambient);
      it.translucent->setAlpha(alpha);
    }
  }

  TrussInput& input_;
  Qt3DExtras::Qt3DWindow* window_ = nullptr;
  QWidget* container_ = nullptr;
  Qt3DRender::QRenderCapture* capture_ = nullptr;
  Qt3DCore::QEntity* root_ = nullptr;
  Qt3DCore::QEntity* headEntity_ = nullptr;
  Qt3DCore::QTransform* headTransform_ = nullptr;
  Qt3DCore::QComponent* meshes_[ShapeCount] = {};
  std::vector<Item> pools_[ShapeCount][2];
  std::size_t usedNow_[ShapeCount][2] = {};
  std::unique_ptr<LineBatch> lines_;
  QElapsedTimer clock_;
  std::deque<qint64> frameTimes_;
};

}  // namespace

Result<std::unique_ptr<TrussRenderer>> makeQt3DRenderer(QWidget* parent, TrussInput& input) {
  const Result<QByteArray> vertex = loadShader(QStringLiteral("unlit_vertex_color.vert"));
  if (!vertex) return fail(vertex.error());
  const Result<QByteArray> fragment = loadShader(QStringLiteral("unlit_vertex_color.frag"));
  if (!fragment) return fail(fragment.error());
  return std::unique_ptr<TrussRenderer>(
      std::make_unique<Qt3DRenderer>(parent, input, *vertex, *fragment));
}

}  // namespace vgt::gui
