#include "vgt/widgets/waypoints_panel.hpp"

#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QVBoxLayout>

#include <algorithm>
#include <exception>

namespace vgt::gui {

namespace {

// Where {P} is at a waypoint, for its marker and tooltip: the taught pose, else the forward
// kinematics of what the file gives (a hand-written program may give only Phi or L).
Pose waypointPose(const Manipulator& m, const Waypoint& w) {
  if (w.pose) return *w.pose;
  JointVector phi;
  if (w.virtualJoints) return m.chain(VirtualModel::Exact).forward(*w.virtualJoints);
  if (w.realJoints && m.realToVirtual(*w.realJoints, phi) == KinematicsStatus::Ok)
    return m.chain(VirtualModel::Exact).forward(phi);
  return Pose::Identity();
}

}  // namespace

WaypointsPanel::WaypointsPanel(std::shared_ptr<const Manipulator> manipulator,
                               ConsoleCommands* commands, QWidget* parent)
    : QWidget(parent), manip_(std::move(manipulator)), commands_(commands) {
  setObjectName("waypointsPanel");
  program_.manipulator = manip_->name();
  confirm = [this] {
    const auto r = QMessageBox::question(
        this, tr("Unsaved waypoints"), tr("The program has unsaved changes. Save them?"),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    return r == QMessageBox::Save ? Choice::Save
                                  : (r == QMessageBox::Discard ? Choice::Discard : Choice::Cancel);
  };
  auto* lay = new QVBoxLayout(this);
  list_ = new QListWidget(this);
  list_->setObjectName("waypointList");
  list_->setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed);
  connect(list_, &QListWidget::itemChanged, this, [this](QListWidgetItem* it) {
    if (!updatingList_) rename(list_->row(it), it->text());
  });
  connect(list_, &QListWidget::currentRowChanged, this, [this](int r) {
    if (r < 0 || r >= static_cast<int>(program_.waypoints.size())) return;
    const QSignalBlocker b1(speed_), b2(dwell_);
    speed_->setValue(program_.waypoints[static_cast<std::size_t>(r)].speed * 100);
    dwell_->setValue(program_.waypoints[static_cast<std::size_t>(r)].dwell);
  });
  lay->addWidget(list_);

  auto* row1 = new QHBoxLayout();
  auto button = [this](QLayout* l, const QString& text, const QString& name, const QString& tip) {
    auto* b = new QPushButton(text, this);
    b->setObjectName(name);
    b->setToolTip(tip);
    l->addWidget(b);
    return b;
  };
  connect(button(row1, tr("Teach"), "wpTeach",
                 tr("Record the current state as a new waypoint (Ctrl+T)")),
          &QPushButton::clicked, this, [this] { teach(); });
  connect(button(row1, tr("Touch up"), "wpTouchUp",
                 tr("Replace the selected waypoint with the current state")),
          &QPushButton::clicked, this, [this] { touchUp(currentRow()); });
  connect(button(row1, tr("Delete"), "wpDelete", tr("Delete the selected waypoint")),
          &QPushButton::clicked, this, [this] { remove(currentRow()); });
  connect(button(row1, tr("Up"), "wpUp", tr("Move up")), &QPushButton::clicked, this,
          [this] { moveRow(currentRow(), -1); });
  connect(button(row1, tr("Down"), "wpDown", tr("Move down")), &QPushButton::clicked, this,
          [this] { moveRow(currentRow(), +1); });
  lay->addLayout(row1);

  auto* row2 = new QHBoxLayout();
  auto* go = button(row2, tr("Go to (hold)"), "wpGoTo",
                    tr("Hold to move to the selected waypoint; release to stop"));
  connect(go, &QPushButton::pressed, this, [this, go] { beginGoTo(currentRow(), go); });
  connect(go, &QPushButton::released, this, &WaypointsPanel::endHold);
  auto* play = button(row2, tr("Play (hold)"), "wpPlay",
                      tr("Hold to play the program from the selected waypoint; release to pause"));
  connect(play, &QPushButton::pressed, this, [this, play] { beginPlay(false, play); });
  connect(play, &QPushButton::released, this, &WaypointsPanel::endHold);
  auto* step = button(row2, tr("Step (hold)"), "wpStep",
                      tr("Hold to go to the selected waypoint, then select the next"));
  connect(step, &QPushButton::pressed, this, [this, step] { beginPlay(true, step); });
  connect(step, &QPushButton::released, this, &WaypointsPanel::endHold);
  for (QPushButton* b : {go, play, step}) b->setFocusPolicy(Qt::NoFocus);
  lay->addLayout(row2);

  auto* form = new QFormLayout();
  speed_ = new QDoubleSpinBox(this);
  speed_->setRange(1, 100);
  speed_->setSuffix(" %");
  speed_->setValue(50);
  dwell_ = new QDoubleSpinBox(this);
  dwell_->setRange(0, 600);
  dwell_->setSuffix(" s");
  auto setParam = [this] {
    const int r = currentRow();
    if (r < 0) return;
    auto& w = program_.waypoints[static_cast<std::size_t>(r)];
    w.speed = speed_->value() / 100.0;
    w.dwell = dwell_->value();
    setDirty(true);
  };
  connect(speed_, &QDoubleSpinBox::valueChanged, this, setParam);
  connect(dwell_, &QDoubleSpinBox::valueChanged, this, setParam);
  form->addRow(tr("Speed"), speed_);
  form->addRow(tr("Dwell"), dwell_);
  lay->addLayout(form);

  auto* row3 = new QHBoxLayout();
  connect(button(row3, tr("Save…"), "wpSave", tr("Save the program as JSON (Ctrl+S)")),
          &QPushButton::clicked, this, [this] {
            QString path = file_.isEmpty()
                               ? QFileDialog::getSaveFileName(this, tr("Save program"), {},
                                                              tr("Programs (*.json)"))
                               : file_;
            if (path.isEmpty()) return;
            QString err;
            if (!save(path, &err)) QMessageBox::critical(this, tr("Save failed"), err);
          });
  connect(button(row3, tr("Load…"), "wpLoad", tr("Load a program (Ctrl+O)")), &QPushButton::clicked,
          this, [this] {
            if (!maybeKeepChanges()) return;
            const QString path =
                QFileDialog::getOpenFileName(this, tr("Load program"), {}, tr("Programs (*.json)"));
            if (path.isEmpty()) return;
            QString err;
            if (!load(path, &err)) QMessageBox::critical(this, tr("Load failed"), err);
          });
  lay->addLayout(row3);
  status_ = new QLabel(this);
  status_->setObjectName("wpStatus");
  lay->addWidget(status_);
  refresh_.setInterval(HoldGuard::refreshIntervalMs(kDefaultDeadmanTimeout));
  connect(&refresh_, &QTimer::timeout, this, &WaypointsPanel::tick);
  connect(&guard_, &HoldGuard::lost, this, &WaypointsPanel::loseHold);
  refreshList();
}

int WaypointsPanel::currentRow() const {
  return list_->currentRow();
}
void WaypointsPanel::setCurrentRow(int r) {
  list_->setCurrentRow(r);
}

void WaypointsPanel::setState(const ConsoleState& s) {
  state_ = s;
  if (const int ms = HoldGuard::refreshIntervalMs(s.deadmanTimeout); ms != refresh_.interval())
    refresh_.setInterval(ms);
  if (holding_ && s.programIndex >= 0 && s.programIndex != list_->currentRow() &&
      s.mode == Mode::PlayingProgram)
    list_->setCurrentRow(s.programIndex);
}

void WaypointsPanel::teach(const QString& name) {
  if (state_.phi.size() != manip_->virtualDof()) return;
  // Through QString: GCC 12 at -O3 reports a false -Wrestrict on "P" + std::to_string(...).
  const QString shown =
      name.isEmpty() ? QStringLiteral("P%1").arg(program_.waypoints.size() + 1) : name;
  const std::string n = shown.toStdString();
  Waypoint w = teachWaypoint(n, *manip_, state_.phi, state_.realCommanded);
  w.speed = speed_->value() / 100.0;
  w.dwell = dwell_->value();
  const int at = currentRow() < 0 ? static_cast<int>(program_.waypoints.size()) : currentRow() + 1;
  program_.waypoints.insert(program_.waypoints.begin() + at, w);
  refreshList();
  list_->setCurrentRow(at);
  setDirty(true);
}

void WaypointsPanel::touchUp(int r) {
  if (r < 0 || r >= static_cast<int>(program_.waypoints.size()) ||
      state_.phi.size() != manip_->virtualDof())
    return;
  auto& w = program_.waypoints[static_cast<std::size_t>(r)];
  const Waypoint now = teachWaypoint(w.name, *manip_, state_.phi, state_.realCommanded);
  w.virtualJoints = now.virtualJoints;
  w.realJoints = now.realJoints;
  w.pose = now.pose;
  w.target = now.target;
  refreshList();
  setDirty(true);
}

void WaypointsPanel::remove(int r) {
  if (r < 0 || r >= static_cast<int>(program_.waypoints.size())) return;
  program_.waypoints.erase(program_.waypoints.begin() + r);
  refreshList();
  list_->setCurrentRow(std::min(r, static_cast<int>(program_.waypoints.size()) - 1));
  setDirty(true);
}

void WaypointsPanel::moveRow(int r, int d) {
  const int to = r + d;
  if (r < 0 || to < 0 || to >= static_cast<int>(program_.waypoints.size())) return;
  std::swap(program_.waypoints[static_cast<std::size_t>(r)],
            program_.waypoints[static_cast<std::size_t>(to)]);
  refreshList();
  list_->setCurrentRow(to);
  setDirty(true);
}

void WaypointsPanel::rename(int r, const QString& name) {
  if (r < 0 || r >= static_cast<int>(program_.waypoints.size())) return;
  auto& w = program_.waypoints[static_cast<std::size_t>(r)];
  const std::string n = name.trimmed().toStdString();
  if (n.empty() || n == w.name) {
    refreshList();
    return;
  }
  w.name = n;
  refreshList();
  setDirty(true);
}

bool WaypointsPanel::save(const QString& path, QString* error) {
  const Result<> saved = saveProgramFile(program_, *manip_, path.toStdString());
  if (!saved) {  // the file, the field, the reason
    const QString err = QString::fromStdString(saved.error());
    if (error) *error = err;
    status_->setText(tr("Save failed: %1").arg(err));
    return false;
  }
  file_ = path;
  setDirty(false);
  status_->setText(tr("Saved %1").arg(path));
  return true;
}

bool WaypointsPanel::load(const QString& path, QString* error) {
  Program p;
  QString err;
  try {
    p = loadProgramFile(path.toStdString(), *manip_);
  } catch (const std::exception& e) {  // ProgramError: the file, the field, the reason
    err = QString::fromStdString(e.what());
  }
  if (!err.isEmpty()) {  // the current program stays as it was
    if (error) *error = err;
    status_->setText(tr("Load failed: %1").arg(err));
    return false;
  }
  program_ = std::move(p);
  file_ = path;
  refreshList();
  setDirty(false);
  status_->setText(tr("Loaded %1 (%2 waypoints)").arg(path).arg(program_.waypoints.size()));
  return true;
}

bool WaypointsPanel::maybeKeepChanges() {
  if (!dirty_) return true;
  switch (confirm ? confirm() : Choice::Cancel) {
    case Choice::Discard:
      return true;
    case Choice::Cancel:
      return false;
    case Choice::Save: {
      QString path = file_.isEmpty() ? QFileDialog::getSaveFileName(this, tr("Save program"), {},
                                                                    tr("Programs (*.json)"))
                                     : file_;
      if (path.isEmpty()) return false;
      QString err;
      if (save(path, &err)) return true;
      QMessageBox::critical(this, tr("Save failed"), err);
      return false;
    }
  }
  return false;
}

void WaypointsPanel::beginGoTo(int r, QWidget* by) {
  if (r < 0 || r >= static_cast<int>(program_.waypoints.size())) return;
  commands_->moveTo(program_.target(static_cast<std::size_t>(r)));
  holding_ = true;
  playing_ = false;
  guard_.arm(by ? by : this, HoldGuard::Input::Pointer);
  refresh_.start();
}

void WaypointsPanel::beginPlay(bool single, QWidget* by) {
  if (program_.waypoints.empty()) return;
  // The runtime plays its own copy: editing the list meanwhile cannot change what moves.
  commands_->playProgram(std::make_shared<const Program>(program_), std::max(0, currentRow()),
                         single);
  holding_ = true;
  playing_ = true;
  guard_.arm(by ? by : this, HoldGuard::Input::Pointer);
  refresh_.start();
}

void WaypointsPanel::loseHold(const QString& why) {
  if (!holding_) return;
  holding_ = false;
  refresh_.stop();
  guard_.disarm();
  commands_->holdLost(
      (playing_ ? tr("program stopped: %1") : tr("go to stopped: %1")).arg(why).toStdString());
}

void WaypointsPanel::endHold() {
  if (!holding_) return;
  holding_ = false;
  refresh_.stop();
  guard_.disarm();
  commands_->stopMotion();
  // After a single step, select the next waypoint so the next press goes on.
  if (state_.stopReason == "step done" &&
      currentRow() + 1 < static_cast<int>(program_.waypoints.size()))
    list_->setCurrentRow(currentRow() + 1);
}

void WaypointsPanel::tick() {
  if (!holding_) return;
  if (const QString why = guard_.check(); !why.isEmpty()) {
    loseHold(why);
    return;
  }
  commands_->refreshHold();
}

void WaypointsPanel::refreshList() {
  updatingList_ = true;
  const int cur = list_->currentRow();
  list_->clear();
  std::vector<Pose> poses;
  for (const auto& w : program_.waypoints) {
    auto* it = new QListWidgetItem(QString::fromStdString(w.name), list_);
    it->setFlags(it->flags() | Qt::ItemIsEditable);
    const Pose pose = waypointPose(*manip_, w);
    const Eigen::Vector3d p = pose.translation();
    it->setToolTip(QString("{P} at (%1, %2, %3) in {B}, speed %4 %, dwell %5 s")
                       .arg(p.x(), 0, 'f', 2)
                       .arg(p.y(), 0, 'f', 2)
                       .arg(p.z(), 0, 'f', 2)
                       .arg(w.speed * 100, 0, 'f', 0)
                       .arg(w.dwell));
    poses.push_back(pose);
  }
  list_->setCurrentRow(std::min(cur, list_->count() - 1));
  updatingList_ = false;
  emit waypointsChanged(poses);
}

void WaypointsPanel::setDirty(bool d) {
  if (dirty_ == d) return;
  dirty_ = d;
  emit dirtyChanged(d);
}

}  // namespace vgt::gui
