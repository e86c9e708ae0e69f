// Readouts, waypoints, the event log and the strip charts.
#include "vgt/widgets/panels.hpp"
#include "vgt/widgets/truss_scene.hpp"

#include <QChart>
#include <QChartView>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineSeries>
#include <QListWidget>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QToolButton>
#include <QVBoxLayout>
#include <QValueAxis>

#include <cmath>

namespace vgt::gui {

namespace {

QString fmt(double v, bool angle) {
  return QString::number(angle ? radToDeg(v) : v, 'f', angle ? 2 : 3);
}

QProgressBar* gauge(QWidget* parent) {
  auto* g = new QProgressBar(parent);
  g->setRange(0, 1000);
  g->setTextVisible(false);
  g->setMaximumHeight(14);
  return g;
}

void setGauge(QProgressBar* g, double v, double mn, double mx) {
  const double f = mx > mn ? (v - mn) / (mx - mn) : 0.0;
  g->setValue(static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * 1000)));
  const QColor c = bandColor(marginBand(v, mn, mx));
  const QString css = QString("QProgressBar::chunk { background: %1; }").arg(c.name());
  if (g->styleSheet() != css) g->setStyleSheet(css);
  g->setToolTip(QString("%1 % of the range from the nearest limit")
                    .arg(marginFraction(v, mn, mx) * 100, 0, 'f', 1));
}

QTableWidget* table(QWidget* parent, const QStringList& headers, int rows) {
  auto* t = new QTableWidget(rows, static_cast<int>(headers.size()), parent);
  t->setHorizontalHeaderLabels(headers);
  t->verticalHeader()->setVisible(false);
  t->setEditTriggers(QAbstractItemView::NoEditTriggers);
  t->setSelectionMode(QAbstractItemView::NoSelection);
  t->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  t->horizontalHeader()->setStretchLastSection(true);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < headers.size() - 1; ++c) t->setItem(r, c, new QTableWidgetItem);
  return t;
}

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

ReadoutsPanel::ReadoutsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent)
    : QWidget(parent), manip_(std::move(manipulator)) {
  setObjectName("readoutsPanel");
  auto* lay = new QVBoxLayout(this);
  lay->addWidget(
      new QLabel(tr("<b>Virtual joints</b> (range allowed by the real limits here)"), this));
  virtual_ = table(this, {tr("joint"), tr("value"), tr("min"), tr("max"), tr("margin")},
                   manip_->virtualDof());
  virtual_->setObjectName("virtualTable");
  lay->addWidget(virtual_);
  lay->addWidget(new QLabel(tr("<b>Real joints</b>"), this));
  real_ = table(this,
                {tr("joint"), tr("commanded"), tr("measured"), tr("min"), tr("max"), tr("margin")},
                manip_->realDof());
  real_->setObjectName("realTable");
  lay->addWidget(real_);
  for (int i = 0; i < manip_->virtualDof(); ++i) {
    virtual_->item(i, 0)->setText(
        QString::fromStdString(manip_->virtualNames()[static_cast<std::size_t>(i)]) +
        (manip_->virtualIsAngle(i) ? " (deg)" : " (in)"));
    virtual_->setCellWidget(i, 4, gauge(virtual_));
  }
  for (int i = 0; i < manip_->realDof(); ++i) {
    real_->item(i, 0)->setText(
        QString::fromStdString(manip_->realNames()[static_cast<std::size_t>(i)]) +
        (manip_->realIsAngle(i) ? " (deg)" : " (in)"));
    real_->item(i, 3)->setText(fmt(manip_->realMin()[i], manip_->realIsAngle(i)));
    real_->item(i, 4)->setText(fmt(manip_->realMax()[i], manip_->realIsAngle(i)));
    real_->setCellWidget(i, 5, gauge(real_));
  }
  auto* form = new QFormLayout();
  pose_ = new QLabel(this);
  pose_->setObjectName("poseReadout");
  pose_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  singular_ = new QLabel(this);
  singular_->setObjectName("singularity");
  discrepancy_ = new QLabel(this);
  discrepancy_->setObjectName("discrepancy");
  loop_ = new QLabel(this);
  loop_->setObjectName("loopStats");
  backend_ = new QLabel(this);
  backend_->setObjectName("backendReadout");
  for (QLabel* l : {pose_, singular_, discrepancy_, loop_, backend_})
    l->setWordWrap(true);  // never widen the dock
  form->addRow(tr("{P} in {F}"), pose_);
  form->addRow(tr("Singularity"), singular_);
  form->addRow(tr("Paper vs exact"), discrepancy_);
  form->addRow(tr("Loop"), loop_);
  form->addRow(tr("Backend"), backend_);
  lay->addLayout(form);
}

void ReadoutsPanel::setState(const ConsoleState& s) {
  // Tables at 10 Hz are plenty for people and keep the UI thread cheap.
  if (lastUpdate_ >= 0 && s.time - lastUpdate_ < 0.1 && s.time >= lastUpdate_) return;
  lastUpdate_ = s.time;
  const Manipulator& m = *manip_;
  if (s.phi.size() == m.virtualDof()) {
    for (int i = 0; i < m.virtualDof(); ++i) {
      const bool a = m.virtualIsAngle(i);
      virtual_->item(i, 1)->setText(fmt(s.phi[i], a));
      if (s.phiMin.size() == m.virtualDof()) {
        virtual_->item(i, 2)->setText(fmt(s.phiMin[i], a));
        virtual_->item(i, 3)->setText(fmt(s.phiMax[i], a));
        setGauge(static_cast<QProgressBar*>(virtual_->cellWidget(i, 4)), s.phi[i], s.phiMin[i],
                 s.phiMax[i]);
      }
    }
  }
  if (s.realCommanded.size() == m.realDof() && s.realMeasured.size() == m.realDof()) {
    for (int i = 0; i < m.realDof(); ++i) {
      const bool a = m.realIsAngle(i);
      real_->item(i, 1)->setText(fmt(s.realCommanded[i], a));
      real_->item(i, 2)->setText(fmt(s.realMeasured[i], a));
      setGauge(static_cast<QProgressBar*>(real_->cellWidget(i, 5)), s.realMeasured[i],
               m.realMin()[i], m.realMax()[i]);
    }
  }
  const Pose inF = s.frameInBase.inverse() * s.toolInBase;
  const Eigen::Vector3d p = inF.translation();
  const Eigen::Vector3d rpy = rpyFromRotation(inF.linear());
  pose_->setText(QString("x %1  y %2  z %3 in\nroll %4  pitch %5  yaw %6 deg   (in %7)")
                     .arg(p.x(), 0, 'f', 3)
                     .arg(p.y(), 0, 'f', 3)
                     .arg(p.z(), 0, 'f', 3)
                     .arg(radToDeg(rpy[0]), 0, 'f', 2)
                     .arg(radToDeg(rpy[1]), 0, 'f', 2)
                     .arg(radToDeg(rpy[2]), 0, 'f', 2)
                     .arg(QString::fromStdString(s.frame.name)));
  const QString band =
      s.sigmaMin < sigmaRed ? "#e01e1e" : (s.sigmaMin < sigmaAmber ? "#ffa500" : "#28c83c");
  singular_->setText(
      QString("<span style='background:%1'>&nbsp;&nbsp;&nbsp;</span> sigma_min %2, condition %3 "
              "(amber &lt; %4, red &lt; %5)")
          .arg(band)
          .arg(s.sigmaMin, 0, 'g', 4)
          .arg(s.conditionNumber, 0, 'f', 1)
          .arg(sigmaAmber)
          .arg(sigmaRed));
  discrepancy_->setText(
      QString("%1 in ({P} of Table 1 vs the exact model)").arg(s.paperDiscrepancy, 0, 'f', 4));
  loop_->setText(QString("nominal %1 ms · p50 %2 · p99 %3 · max %4 ms · %5 overruns · %6 cycles")
                     .arg(s.loop.nominalPeriod * 1e3, 0, 'f', 2)
                     .arg(s.loop.p50 * 1e3, 0, 'f', 3)
                     .arg(s.loop.p99 * 1e3, 0, 'f', 3)
                     .arg(s.loop.max * 1e3, 0, 'f', 3)
                     .arg(s.loop.overruns)
                     .arg(s.loop.cycles));
  backend_->setText(QString("%1: %2 %3")
                        .arg(QString::fromStdString(s.backend),
                             QString::fromStdString(s.backendState),
                             QString::fromStdString(s.backendMessage)));
}

// ---------------------------------------------------------------------------------------------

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
  refresh_.setInterval(50);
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
  if (holding_ && s.programIndex >= 0 && s.programIndex != list_->currentRow() &&
      s.mode == ConsoleMode::Playing)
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
  QString err;
  try {
    saveProgramFile(program_, *manip_, path.toStdString());
  } catch (const std::exception& e) {  // ProgramError: the file, the field, the reason
    err = QString::fromStdString(e.what());
  }
  if (!err.isEmpty()) {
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

// ---------------------------------------------------------------------------------------------

EventLogPanel::EventLogPanel(ConsoleCommands* commands, QWidget* parent)
    : QWidget(parent), commands_(commands) {
  setObjectName("eventLogPanel");
  auto* lay = new QVBoxLayout(this);
  table_ = new QTableWidget(0, 3, this);
  table_->setObjectName("eventTable");
  table_->setHorizontalHeaderLabels({tr("time (s)"), tr("severity"), tr("event")});
  table_->verticalHeader()->setVisible(false);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->horizontalHeader()->setStretchLastSection(true);
  lay->addWidget(table_);
  auto* row = new QHBoxLayout();
  ack_ = new QPushButton(tr("Acknowledge all"), this);
  ack_->setObjectName("ackFaults");
  ack_->setToolTip(tr("Acknowledge every fault (Ctrl+K): you have seen them"));
  ack_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_K));
  reset_ = new QPushButton(tr("Reset"), this);
  reset_->setObjectName("resetFaults");
  reset_->setToolTip(
      tr("Clear the fault once every fault is acknowledged (Ctrl+R); enable again to move"));
  reset_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  connect(ack_, &QPushButton::clicked, this, [this] { commands_->acknowledge(0); });
  connect(reset_, &QPushButton::clicked, this, [this] { commands_->reset(); });
  // Only while a joint stands outside its limits; hidden, it takes no room.
  recover_ = new QPushButton(this);
  recover_->setObjectName("recoverJoint");
  recover_->setStyleSheet("QPushButton { background: #ffb000; font-weight: bold; }");
  recover_->setVisible(false);
  confirmRecovery = [this](const QString& joint) {
    return QMessageBox::warning(this, tr("Recover %1").arg(joint),
                                tr("%1 stands outside its limits. The recovery permission "
                                   "overrides them for %1 only: "
                                   "after reset and enable, only a jog of %1 back toward its range "
                                   "moves, slowly, and "
                                   "every other motion is refused until it is back "
                                   "inside.\n\nWatch the joint while you "
                                   "jog it. Give the permission?")
                                    .arg(joint),
                                QMessageBox::Yes | QMessageBox::No,
                                QMessageBox::No) == QMessageBox::Yes;
  };
  connect(recover_, &QPushButton::clicked, this, [this] {
    const int joint = recoverable_;
    if (joint >= 0 && confirmRecovery && confirmRecovery(recover_->property("joint").toString()))
      commands_->permitRecovery(joint);
  });
  row->addWidget(ack_);
  row->addWidget(reset_);
  row->addWidget(recover_);
  row->addStretch(1);
  lay->addLayout(row);
  reset_->setEnabled(false);
}

int EventLogPanel::rowCount() const {
  return table_->rowCount();
}
bool EventLogPanel::resetEnabled() const {
  return reset_->isEnabled();
}

void EventLogPanel::setState(const ConsoleState& s) {
  std::size_t unacked = 0;
  for (const auto& e : s.events) unacked += e.acknowledged ? 0 : 1;
  const std::uint64_t last = s.events.empty() ? 0 : s.events.back().id;
  reset_->setEnabled(s.mode == ConsoleMode::Fault && unacked == 0);
  if (s.recoverableJoint != recoverable_) {
    recoverable_ = s.recoverableJoint;
    const QString joint = QString::fromStdString(s.recoverableName);
    recover_->setProperty("joint", joint);
    recover_->setText(tr("Recover %1 toward its range…").arg(joint));
    recover_->setToolTip(
        tr("%1 is measured outside its limits: allow only a jog of %1 back toward its range")
            .arg(joint));
    recover_->setVisible(recoverable_ >= 0);
  }
  ack_->setEnabled(unacked > 0);
  if (last == lastId_ && unacked == lastUnacked_) return;
  lastId_ = last;
  lastUnacked_ = unacked;
  table_->setRowCount(static_cast<int>(s.events.size()));
  // Newest first.
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const ConsoleEvent& e = s.events[s.events.size() - 1 - i];
    const int r = static_cast<int>(i);
    auto set = [&](int c, const QString& t) {
      auto* it = table_->item(r, c);
      if (!it) table_->setItem(r, c, it = new QTableWidgetItem);
      it->setText(t);
      QColor bg = e.severity == Severity::Fault
                      ? (e.acknowledged ? QColor(255, 210, 210) : QColor(235, 60, 60))
                  : e.severity == Severity::Warning ? QColor(255, 235, 180)
                                                    : QColor(Qt::transparent);
      it->setBackground(bg);
    };
    set(0, QString::number(e.time, 'f', 2));
    set(1, QString(toString(e.severity)) +
               (e.severity == Severity::Fault && !e.acknowledged ? " (unacknowledged)" : ""));
    set(2, QString::fromStdString(e.text));
  }
}

// ---------------------------------------------------------------------------------------------

ChartsPanel::ChartsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent)
    : QWidget(parent), manip_(std::move(manipulator)) {
  setObjectName("chartsPanel");
  auto* lay = new QHBoxLayout(this);
  auto* side = new QVBoxLayout();
  joints_ = new QListWidget(this);
  joints_->setObjectName("chartJoints");
  joints_->setMaximumWidth(130);
  for (int i = 0; i < manip_->realDof(); ++i) {
    auto* it = new QListWidgetItem(
        QString::fromStdString(manip_->realNames()[static_cast<std::size_t>(i)]), joints_);
    it->setFlags(it->flags() | Qt::ItemIsUserCheckable);
    it->setCheckState(!manip_->realIsAngle(i) && i >= manip_->realDof() - 3 ? Qt::Checked
                                                                            : Qt::Unchecked);
  }
  connect(joints_, &QListWidget::itemChanged, this, [this] { rebuildSeries(); });
  side->addWidget(joints_);
  window_ = new QSpinBox(this);
  window_->setRange(5, 600);
  window_->setValue(30);
  window_->setSuffix(" s");
  window_->setToolTip(tr("Time window of the charts"));
  side->addWidget(window_);
  lay->addLayout(side);
  auto* chart = new QChart();
  chart->legend()->setAlignment(Qt::AlignRight);
  chart->setMargins(QMargins(2, 2, 2, 2));
  axisX_ = new QValueAxis();
  axisX_->setTitleText(tr("t (s)"));
  axisY_ = new QValueAxis();
  axisY_->setTitleText(tr("fraction of range (0 = min, 1 = max)"));
  axisY_->setRange(-0.05, 1.05);
  chart->addAxis(axisX_, Qt::AlignBottom);
  chart->addAxis(axisY_, Qt::AlignLeft);
  view_ = new QChartView(chart, this);
  view_->setObjectName("chartView");
  view_->setRenderHint(QPainter::Antialiasing);
  view_->setMinimumHeight(160);
  lay->addWidget(view_, 1);
  rebuildSeries();
}

void ChartsPanel::rebuildSeries() {
  QChart* chart = view_->chart();
  for (auto* s : series_) {
    chart->removeSeries(s);
    delete s;
  }
  series_.clear();
  shown_.clear();
  // Limits as two dashed lines at 0 and 1: every joint is plotted as a fraction of its range,
  // so lengths and angles share one axis and the limits are the same lines for all.
  for (double level : {0.0, 1.0}) {
    auto* lim = new QLineSeries();
    lim->setName(level == 0.0 ? tr("min") : tr("max"));
    QPen pen(QColor(200, 40, 40));
    pen.setStyle(Qt::DashLine);
    lim->setPen(pen);
    chart->addSeries(lim);
    lim->attachAxis(axisX_);
    lim->attachAxis(axisY_);
    series_.push_back(lim);
  }
  for (int i = 0; i < joints_->count(); ++i) {
    if (joints_->item(i)->checkState() != Qt::Checked) continue;
    auto* s = new QLineSeries();
    s->setName(joints_->item(i)->text());
    chart->addSeries(s);
    s->attachAxis(axisX_);
    s->attachAxis(axisY_);
    series_.push_back(s);
    shown_.push_back(i);
  }
}

void ChartsPanel::setState(const ConsoleState& s) {
  if (s.realMeasured.size() != manip_->realDof()) return;
  if (lastSample_ >= 0 && s.time - lastSample_ < 0.05 && s.time >= lastSample_) return;  // 20 Hz
  lastSample_ = s.time;
  const double t0 = s.time - window_->value();
  auto trim = [t0](QLineSeries* ser) {
    int drop = 0;
    while (drop < ser->count() && ser->at(drop).x() < t0) ++drop;
    if (drop) ser->removePoints(0, drop);
  };
  for (std::size_t k = 0; k < shown_.size(); ++k) {
    const int i = shown_[k];
    const double range = manip_->realMax()[i] - manip_->realMin()[i];
    QLineSeries* ser = series_[k + 2];
    ser->append(s.time, range > 0 ? (s.realMeasured[i] - manip_->realMin()[i]) / range : 0.0);
    trim(ser);
  }
  for (int l = 0; l < 2; ++l) {
    series_[static_cast<std::size_t>(l)]->replace(
        QList<QPointF>{{t0, double(l)}, {s.time, double(l)}});
  }
  axisX_->setRange(t0, s.time);
}

}  // namespace vgt::gui
