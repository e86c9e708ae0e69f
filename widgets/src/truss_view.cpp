#include "vgt/widgets/truss_view.hpp"

#include <Qt3DCore/QAttribute>
#include <Qt3DCore/QBuffer>
#include <Qt3DCore/QEntity>
#include <Qt3DCore/QGeometry>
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
#include <Qt3DRender/QEffect>
#include <Qt3DRender/QFilterKey>
#include <Qt3DRender/QGeometryRenderer>
#include <Qt3DRender/QGraphicsApiFilter>
#include <Qt3DRender/QLineWidth>
#include <Qt3DRender/QMaterial>
#include <Qt3DRender/QPointLight>
#include <Qt3DRender/QRenderCapture>
#include <Qt3DRender/QRenderPass>
#include <Qt3DRender/QShaderProgram>
#include <Qt3DRender/QTechnique>

#include <QElapsedTimer>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtMath>

#include <algorithm>
#include <deque>

namespace vgt::gui {

bool qt3dUsable() {
  const QString p = QGuiApplication::platformName();
  return p != "offscreen" && p != "minimal" && qEnvironmentVariableIsEmpty("VGT_NO_QT3D");
}

// ---------------------------------------------------------------------------------------------
// The 2D fallback: the same scene projected with the same camera, drawn back to front.
class TrussCanvas final : public QWidget {
 public:
  explicit TrussCanvas(TrussView* owner) : QWidget(owner), owner_(owner) {
    setMinimumSize(200, 150);
    setAttribute(Qt::WA_OpaquePaintEvent);
  }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette::background);
    const CameraRig& rig = owner_->camera();
    const SceneContent& c = owner_->content();
    const QMatrix4x4 view = rig.view();
    const float focal =
        static_cast<float>(height()) / (2.0f * std::tan(qDegreesToRadians(rig.fovY) * 0.5f));
    struct Item {
      float depth;
      std::function<void()> draw;
    };
    std::vector<Item> items;
    auto depthOf = [&](const QVector3D& v) { return -(view.map(v)).z(); };
    auto colorOf = [](QColor col, float alpha) {
      col.setAlphaF(alpha);
      return col;
    };
    for (const auto& cy : c.cylinders) {
      const auto a = rig.project(cy.a, width(), height()), b = rig.project(cy.b, width(), height());
      if (!a || !b) continue;
      const float d = depthOf(0.5f * (cy.a + cy.b));
      if (d <= 0) continue;
      const float w = std::max(1.0f, 2.0f * cy.radius * focal / d);
      const QColor col = colorOf(cy.color, cy.alpha);
      const QPointF pa = *a, pb = *b;
      items.push_back({d, [&p, pa, pb, w, col] {
                         p.setPen(QPen(col, w, Qt::SolidLine, Qt::RoundCap));
                         p.drawLine(pa, pb);
                       }});
    }
    for (const auto& s : c.spheres) {
      const auto q = rig.project(s.center, width(), height());
      const float d = depthOf(s.center);
      if (!q || d <= 0) continue;
      const float r = std::max(1.5f, s.radius * focal / d);
      const QColor col = colorOf(s.color, s.alpha);
      const QPointF pc = *q;
      items.push_back({d - s.radius, [&p, pc, r, col] {
                         p.setPen(Qt::NoPen);
                         p.setBrush(col);
                         p.drawEllipse(pc, r, r);
                       }});
    }
    for (const auto& bx : c.boxes) {
      std::vector<QPointF> pts;
      for (int k = 0; k < 8; ++k) {
        const QVector3D corner = bx.center + 0.5f * QVector3D(k & 1 ? bx.size.x() : -bx.size.x(),
                                                              k & 2 ? bx.size.y() : -bx.size.y(),
                                                              k & 4 ? bx.size.z() : -bx.size.z());
        if (auto q = rig.project(corner, width(), height())) pts.push_back(*q);
      }
      if (pts.size() < 3) continue;
      // Convex hull (gift wrapping) of the projected corners.
      QPolygonF hull;
      std::size_t start = 0;
      for (std::size_t i = 1; i < pts.size(); ++i)
        if (pts[i].x() < pts[start].x()) start = i;
      std::size_t cur = start;
      do {
        hull << pts[cur];
        std::size_t next = (cur + 1) % pts.size();
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const QPointF a = pts[next] - pts[cur], b = pts[i] - pts[cur];
          if (a.x() * b.y() - a.y() * b.x() < 0) next = i;
        }
        cur = next;
      } while (cur != start && hull.size() <= 8);
      const QColor col = colorOf(bx.color, bx.alpha);
      items.push_back({depthOf(bx.center) + bx.size.length() * 0.5f, [&p, hull, col] {
                         p.setPen(QPen(col.darker(130), 1));
                         p.setBrush(col);
                         p.drawPolygon(hull);
                       }});
    }
    std::stable_sort(items.begin(), items.end(),
                     [](const Item& a, const Item& b) { return a.depth > b.depth; });
    for (auto& it : items) it.draw();
  }
  void mousePressEvent(QMouseEvent* e) override {
    owner_->handleMousePress(e->pos(), e->buttons());
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    owner_->handleMouseMove(e->pos(), e->buttons(), e->modifiers());
  }
  void wheelEvent(QWheelEvent* e) override { owner_->handleWheel(e->angleDelta().y() / 120.0); }

 private:
  TrussView* owner_;
};

// ---------------------------------------------------------------------------------------------
// Hair-thin members (the floor grid, the path of {P}) as one line list in one vertex buffer.
// As entities of their own they cost a transform, a material and a draw call each: a 30 s
// jog lays down some 400 path segments, and Qt3D's per-entity work halved the frame rate under
// llvmpipe (21 fps against 43 without them). One buffer upload a frame is a few tens of kB.
class LineBatch {
 public:
  explicit LineBatch(Qt3DCore::QEntity* parent) {
    entity_ = new Qt3DCore::QEntity(parent);
    auto* geometry = new Qt3DCore::QGeometry(entity_);
    buffer_ = new Qt3DCore::QBuffer(geometry);
    const uint stride = sizeof(float) * 6;
    position_ =
        new Qt3DCore::QAttribute(buffer_, Qt3DCore::QAttribute::defaultPositionAttributeName(),
                                 Qt3DCore::QAttribute::Float, 3, 0, 0, stride, geometry);
    color_ = new Qt3DCore::QAttribute(buffer_, Qt3DCore::QAttribute::defaultColorAttributeName(),
                                      Qt3DCore::QAttribute::Float, 3, 0, sizeof(float) * 3, stride,
                                      geometry);
    geometry->addAttribute(position_);
    geometry->addAttribute(color_);
    renderer_ = new Qt3DRender::QGeometryRenderer(entity_);
    renderer_->setGeometry(geometry);
    renderer_->setPrimitiveType(Qt3DRender::QGeometryRenderer::Lines);
    entity_->addComponent(renderer_);
    entity_->addComponent(unlitVertexColorMaterial(entity_));
  }

  // Qt3DExtras' per-vertex-colour material lights its colours with the vertex normals, and
  // lines have none: they came out dark. Lines take their colour as it is, two pixels wide
  // (one pixel, blended by multisampling, fades to a dim thread).
  static Qt3DRender::QMaterial* unlitVertexColorMaterial(Qt3DCore::QNode* parent) {
    auto* material = new Qt3DRender::QMaterial(parent);
    auto* effect = new Qt3DRender::QEffect(material);
    auto* technique = new Qt3DRender::QTechnique(effect);
    technique->graphicsApiFilter()->setApi(Qt3DRender::QGraphicsApiFilter::OpenGL);
    technique->graphicsApiFilter()->setProfile(Qt3DRender::QGraphicsApiFilter::CoreProfile);
    technique->graphicsApiFilter()->setMajorVersion(3);
    technique->graphicsApiFilter()->setMinorVersion(2);
    auto* forward = new Qt3DRender::QFilterKey(technique);
    forward->setName(QStringLiteral("renderingStyle"));
    forward->setValue(QStringLiteral("forward"));  // what Qt3DExtras::QForwardRenderer selects
    technique->addFilterKey(forward);
    auto* pass = new Qt3DRender::QRenderPass(technique);
    auto* program = new Qt3DRender::QShaderProgram(pass);
    program->setVertexShaderCode(QByteArrayLiteral(R"(#version 150 core
in vec3 vertexPosition;
in vec3 vertexColor;
out vec3 color;
uniform mat4 modelViewProjection;
void main() {
  color = vertexColor;
  gl_Position = modelViewProjection * vec4(vertexPosition, 1.0);
})"));
    program->setFragmentShaderCode(QByteArrayLiteral(R"(#version 150 core
in vec3 color;
out vec4 fragColor;
void main() { fragColor = vec4(color, 1.0); })"));
    pass->setShaderProgram(program);
    auto* width = new Qt3DRender::QLineWidth(pass);
    width->setValue(2.0f);
    pass->addRenderState(width);
    technique->addRenderPass(pass);
    effect->addTechnique(technique);
    material->setEffect(effect);
    return material;
  }

  void begin() { data_.resize(0); }
  void add(const QVector3D& a, const QVector3D& b, const QColor& c) {
    const float r = c.redF(), g = c.greenF(), bl = c.blueF();
    for (const QVector3D& p : {a, b}) {
      const float v[6] = {p.x(), p.y(), p.z(), r, g, bl};
      data_.append(reinterpret_cast<const char*>(v), sizeof v);
    }
  }
  void end() {
    const auto vertices =
        static_cast<uint>(data_.size() / static_cast<qsizetype>(sizeof(float) * 6));
    entity_->setEnabled(vertices > 0);
    if (data_ == uploaded_) return;  // an unchanged grid and a path at rest cost no upload
    uploaded_ = data_;
    buffer_->setData(uploaded_);
    position_->setCount(vertices);
    color_->setCount(vertices);
    renderer_->setVertexCount(static_cast<int>(vertices));
  }

 private:
  Qt3DCore::QEntity* entity_ = nullptr;
  Qt3DCore::QBuffer* buffer_ = nullptr;
  Qt3DCore::QAttribute* position_ = nullptr;
  Qt3DCore::QAttribute* color_ = nullptr;
  Qt3DRender::QGeometryRenderer* renderer_ = nullptr;
  QByteArray data_, uploaded_;
};

// Members the 3D view draws as lines: thinner than a pixel at any usual zoom.
bool drawnAsLine(const SceneCylinder& cy) {
  return cy.role == SceneRole::Grid || cy.role == SceneRole::Path;
}

// ---------------------------------------------------------------------------------------------
// The Qt3D renderer: pools of entities (one shared unit mesh per shape, a transform and a
// material each), updated in place, so a new snapshot costs transform writes, not allocations.
class TrussView3D final : public QObject {
 public:
  struct Item {
    Qt3DCore::QEntity* entity = nullptr;
    Qt3DCore::QTransform* transform = nullptr;
    Qt3DExtras::QPhongMaterial* opaque = nullptr;
    Qt3DExtras::QPhongAlphaMaterial* translucent = nullptr;
  };
  enum Shape { Cylinder, Sphere, Box, ShapeCount };

  explicit TrussView3D(TrussView* owner) : owner_(owner) {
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
    lines_ = std::make_unique<LineBatch>(root_);
    window_->setRootEntity(root_);
    window_->installEventFilter(this);
    container_ = QWidget::createWindowContainer(window_, owner);
    container_->setMinimumSize(200, 150);
    container_->setFocusPolicy(Qt::NoFocus);
  }

  QWidget* container() const { return container_; }
  Qt3DExtras::Qt3DWindow* window() const { return window_; }

  double fps() const {
    return frameTimes_.size() < 2
               ? 0.0
               : 1000.0 * static_cast<double>(frameTimes_.size() - 1) /
                     std::max<qint64>(1, frameTimes_.back() - frameTimes_.front());
  }

  void setCamera(const CameraRig& rig) {
    Qt3DRender::QCamera* cam = window_->camera();
    cam->lens()->setPerspectiveProjection(rig.fovY, rig.aspect, rig.nearPlane(), rig.farPlane());
    cam->setPosition(rig.position());
    cam->setUpVector(rig.up());
    cam->setViewCenter(rig.target);
    headTransform_->setTranslation(rig.position());
  }

  void setContent(const SceneContent& c) {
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
      it.transform->setRotation(QQuaternion());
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

  void capture(std::function<void(const QImage&)> done) {
    Qt3DRender::QRenderCaptureReply* reply = capture_->requestCapture();
    QObject::connect(reply, &Qt3DRender::QRenderCaptureReply::completed, this, [reply, done] {
      // Qt 6.4's RHI renderer (the default) reads the OpenGL framebuffer back bottom-up and
      // does not flip it; the OpenGL renderer (QT3D_RENDERER=opengl) does. The screenshot
      // tests check the orientation ({P} must land where CameraRig projects it).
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
          owner_->handleMousePress(m->position().toPoint(), m->buttons());
          return true;
        }
        case QEvent::MouseMove: {
          auto* m = static_cast<QMouseEvent*>(e);
          owner_->handleMouseMove(m->position().toPoint(), m->buttons(), m->modifiers());
          return true;
        }
        case QEvent::Wheel:
          owner_->handleWheel(static_cast<QWheelEvent*>(e)->angleDelta().y() / 120.0);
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

  TrussView* owner_;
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

// ---------------------------------------------------------------------------------------------

TrussView::TrussView(std::shared_ptr<const Manipulator> manipulator, Renderer renderer,
                     QWidget* parent)
    : QWidget(parent),
      manip_(std::move(manipulator)),
      scene_(manip_),
      path_(scene_.extent() * 0.002) {
  setObjectName("trussView");
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(0, 0, 0, 0);
  lay->setSpacing(2);

  auto* bar = new QHBoxLayout();
  bar->setContentsMargins(4, 2, 4, 0);
  auto addButton = [&](const QString& text, const QString& tip, auto fn) {
    auto* b = new QToolButton(this);
    b->setText(text);
    b->setToolTip(tip);
    b->setObjectName("view" + text);
    connect(b, &QToolButton::clicked, this, fn);
    bar->addWidget(b);
    return b;
  };
  addButton("Iso", "Isometric view (F5)", [this] { setPreset(ViewPreset::Iso); });
  addButton("Top", "Top view, looking down -z of {B} (F6)", [this] { setPreset(ViewPreset::Top); });
  addButton("Side", "Side view, looking along +y of {B} (F7)",
            [this] { setPreset(ViewPreset::Side); });
  addButton("Fit", "Fit the truss into the view (F8)", [this] { fit(); });
  auto* overlays = new QToolButton(this);
  overlays->setText("Overlays");
  overlays->setPopupMode(QToolButton::InstantPopup);
  auto* menu = new QMenu(overlays);
  auto addToggle = [&](const QString& text, bool SceneOptions::*flag) {
    QAction* a = menu->addAction(text);
    a->setCheckable(true);
    a->setChecked(scene_.options.*flag);
    connect(a, &QAction::toggled, this, [this, flag](bool on) {
      scene_.options.*flag = on;
      rebuild();
    });
  };
  addToggle("Virtual serial model (ghost)", &SceneOptions::ghost);
  addToggle("Frames {B}, {P}, {F}", &SceneOptions::frames);
  addToggle("Path of {P}", &SceneOptions::path);
  addToggle("Waypoints", &SceneOptions::waypoints);
  addToggle("Obstacles", &SceneOptions::obstacles);
  addToggle("Floor grid", &SceneOptions::grid);
  menu->addSeparator();
  connect(menu->addAction("Clear path"), &QAction::triggered, this, [this] { clearPath(); });
  overlays->setMenu(menu);
  bar->addWidget(overlays);
  bar->addStretch(1);
  lay->addLayout(bar);

  const bool want3d = renderer == Renderer::Qt3D || (renderer == Renderer::Auto && qt3dUsable());
  if (want3d) {
    view3d_ = new TrussView3D(this);
    drawArea_ = view3d_->container();
  } else {
    canvas_ = new TrussCanvas(this);
    drawArea_ = canvas_;
  }
  lay->addWidget(drawArea_, 1);
  // The drawing area gets its size after this widget's resizeEvent (layouts run later), and
  // the camera's aspect and fit must follow the drawing area, not this widget.
  drawArea_->installEventFilter(this);
  info_ = new QLabel(this);
  info_->setObjectName("trussViewInfo");
  lay->addWidget(info_);

  rig_.setPreset(ViewPreset::Iso);
  rebuild();  // an empty scene until the first snapshot arrives
}

TrussView::~TrussView() = default;

QSize TrussView::viewportSize() const {
  return drawArea_->size();
}

void TrussView::setState(const ConsoleState& state) {
  // Snapshots arrive at display rate; an unchanged one costs nothing.
  if (state.sequence == lastSequence_) return;
  lastSequence_ = state.sequence;
  state_ = state;
  if (state.phi.size() == manip_->virtualDof()) path_.add(state.toolInBase.translation());
  rebuild();
  if (!fitted_ && state.phi.size() == manip_->virtualDof()) {
    fitted_ = true;
    fit();
  }
}

void TrussView::setWaypoints(std::vector<Pose> waypoints) {
  waypoints_ = std::move(waypoints);
  rebuild();
}

void TrussView::setPreset(ViewPreset p) {
  rig_.setPreset(p);
  fit();
}

void TrussView::fit() {
  autoFit_ = true;
  rig_.fit(content_.boundsMin, content_.boundsMax);
  applyCamera();
}

std::optional<QPointF> TrussView::projectedTool() const {
  const QSize s = viewportSize();
  return rig_.project(content_.tool, s.width(), s.height());
}

void TrussView::rebuild() {
  content_ = scene_.build(state_, path_.points(), waypoints_);
  if (view3d_) view3d_->setContent(content_);
  if (canvas_) canvas_->update();
  info_->setText(
      QString("%1 · grid %2 in · floor z = %3 in · %4%5")
          .arg(QString::fromStdString(manip_->name()))
          .arg(scene_.gridSpacing())
          .arg(scene_.floorZ())
          .arg(view3d_ ? "Qt3D" : "2D fallback renderer")
          .arg(content_.fromMeasured ? "" : " · drawn from Phi (measured lengths unavailable)"));
}

void TrussView::applyCamera() {
  const QSize s = viewportSize();
  rig_.aspect =
      s.height() > 0 ? static_cast<float>(s.width()) / static_cast<float>(s.height()) : 1.0f;
  if (view3d_) view3d_->setCamera(rig_);
  if (canvas_) canvas_->update();
  emit cameraChanged();
}

bool TrussView::eventFilter(QObject* o, QEvent* e) {
  if (o == drawArea_ && e->type() == QEvent::Resize) {
    if (autoFit_ && fitted_) rig_.fit(content_.boundsMin, content_.boundsMax);
    applyCamera();
  }
  return QWidget::eventFilter(o, e);
}

void TrussView::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  // Until the operator moves the camera, keep the truss fitted to whatever size the layout
  // gives the view (the first snapshot usually arrives before the window is laid out).
  if (autoFit_ && fitted_) rig_.fit(content_.boundsMin, content_.boundsMax);
  applyCamera();
}

void TrussView::handleMousePress(QPoint pos, Qt::MouseButtons) {
  lastMouse_ = pos;
  autoFit_ = false;
}

void TrussView::handleMouseMove(QPoint pos, Qt::MouseButtons buttons, Qt::KeyboardModifiers mods) {
  const QPoint d = pos - lastMouse_;
  lastMouse_ = pos;
  if ((buttons & Qt::LeftButton) && !(mods & Qt::ShiftModifier))
    rig_.orbit(static_cast<float>(d.x()), static_cast<float>(d.y()));
  else if (buttons & (Qt::RightButton | Qt::MiddleButton | Qt::LeftButton))
    rig_.pan(static_cast<float>(d.x()), static_cast<float>(d.y()),
             static_cast<float>(viewportSize().height()));
  else
    return;
  applyCamera();
}

void TrussView::handleWheel(double steps) {
  autoFit_ = false;
  rig_.zoom(static_cast<float>(steps));
  applyCamera();
}

void TrussView::capture(std::function<void(const QImage&)> done) {
  if (view3d_) {
    view3d_->capture(std::move(done));
    return;
  }
  done(canvas_->grab().toImage());
}

double TrussView::framesPerSecond() const {
  return view3d_ ? view3d_->fps() : 0.0;
}

}  // namespace vgt::gui
