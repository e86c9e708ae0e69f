#include "vgt/widgets/truss_view.hpp"

#include <QAction>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QToolButton>
#include <QVBoxLayout>

namespace vgt::gui {

bool qt3dUsable() {
  const QString p = QGuiApplication::platformName();
  return p != "offscreen" && p != "minimal" && qEnvironmentVariableIsEmpty("VGT_NO_QT3D");
}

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
  addToggle("Cell (obstacles)", &SceneOptions::obstacles);
  addToggle("Floor grid", &SceneOptions::grid);
  menu->addSeparator();
  connect(menu->addAction("Clear path"), &QAction::triggered, this, [this] { clearPath(); });
  overlays->setMenu(menu);
  bar->addWidget(overlays);
  bar->addStretch(1);
  lay->addLayout(bar);

  const bool want3d = renderer == Renderer::Qt3D || (renderer == Renderer::Auto && qt3dUsable());
  if (want3d) {
    auto qt3d = makeQt3DRenderer(this, *this);
    if (qt3d) {
      renderer_ = std::move(*qt3d);
    } else {
      // Visibly: the info line names the fallback and its reason, and the log has it too.
      fallbackReason_ = QString::fromStdString(qt3d.error());
      qWarning("TrussView: Qt3D renderer unavailable, drawing with the painter: %s",
               qPrintable(fallbackReason_));
    }
  }
  if (!renderer_) renderer_ = makePainterRenderer(this, *this);
  drawArea_ = renderer_->widget();
  lay->addWidget(drawArea_, 1);
  // The drawing area gets its size after this widget's resizeEvent (layouts run later), and
  // the camera's aspect and fit must follow the drawing area, not this widget.
  drawArea_->installEventFilter(this);
  info_ = new QLabel(this);
  info_->setObjectName("trussViewInfo");
  lay->addWidget(info_);

  rig_.setPreset(ViewPreset::Iso);
  renderer_->setCamera(rig_);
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
  renderer_->setScene(content_);
  info_->setText(
      QString("%1 · grid %2 in · floor z = %3 in · %4%5")
          .arg(QString::fromStdString(manip_->name()))
          .arg(scene_.gridSpacing())
          .arg(scene_.floorZ())
          .arg(fallbackReason_.isEmpty() ? renderer_->name()
                                         : renderer_->name() + " (Qt3D: " + fallbackReason_ + ")")
          .arg(content_.fromMeasured ? "" : " · drawn from Phi (measured lengths unavailable)"));
}

void TrussView::applyCamera() {
  const QSize s = viewportSize();
  rig_.aspect =
      s.height() > 0 ? static_cast<float>(s.width()) / static_cast<float>(s.height()) : 1.0f;
  renderer_->setCamera(rig_);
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
  renderer_->capture(std::move(done));
}

double TrussView::framesPerSecond() const {
  return renderer_->framesPerSecond();
}

}  // namespace vgt::gui
