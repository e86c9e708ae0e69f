#include "vgt/widgets/waypoints_panel.hpp"

#include "vgt/widgets/waypoint_table.hpp"

#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QVBoxLayout>

#include <algorithm>
#include <exception>

namespace vgt::gui {

namespace {
constexpr int kButtonWidth = 56;  // px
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
  table_ = new WaypointTable(this);
  connect(table_, &WaypointTable::renamed, this, &WaypointsPanel::rename);
  connect(table_, &WaypointTable::speedEdited, this, [this](int r, double fraction) {
    program_.waypoints[static_cast<std::size_t>(r)].speed = fraction;
    refreshList();
    setDirty(true);
  });
  connect(table_, &WaypointTable::dwellEdited, this, [this](int r, double seconds) {
    program_.waypoints[static_cast<std::size_t>(r)].dwell = seconds;
    refreshList();
    setDirty(true);
  });
  connect(table_, &WaypointTable::refused, this,
          [this](const QString& why) { status_->setText(why); });
  lay->addWidget(table_, 1);

  // Buttons in a grid of three columns: the dock stays narrow beside the 3D view.
  auto* grid = new QGridLayout();
  grid->setSpacing(3);
  int cell = 0;
  auto button = [this, grid, &cell](const QString& text, const QString& name, const QString& tip) {
    auto* b = new QPushButton(text, this);
    b->setObjectName(name);
    b->setToolTip(tip);
    b->setMinimumWidth(kButtonWidth);  // narrower than its text's margins want, still legible
    grid->addWidget(b, cell / 3, cell % 3);
    ++cell;
    return b;
  };
  connect(button(tr("Teach"), "wpTeach", tr("Record the current state as a new waypoint (Ctrl+T)")),
          &QPushButton::clicked, this, [this] { teach(); });
  connect(button(tr("Touch up"), "wpTouchUp",
                 tr("Replace the selected waypoint with the current state")),
          &QPushButton::clicked, this, [this] { touchUp(currentRow()); });
  connect(button(tr("Delete"), "wpDelete", tr("Delete the selected waypoint")),
          &QPushButton::clicked, this, [this] { remove(currentRow()); });
  connect(button(tr("Up"), "wpUp", tr("Move up")), &QPushButton::clicked, this,
          [this] { moveRow(currentRow(), -1); });
  connect(button(tr("Down"), "wpDown", tr("Move down")), &QPushButton::clicked, this,
          [this] { moveRow(currentRow(), +1); });
  ++cell;
  auto* go =
      button(tr("Go to ▶"), "wpGoTo", tr("Hold to move to the selected waypoint; release to stop"));
  connect(go, &QPushButton::pressed, this, [this, go] { beginGoTo(currentRow(), go); });
  connect(go, &QPushButton::released, this, &WaypointsPanel::endHold);
  auto* play = button(tr("Play ▶"), "wpPlay",
                      tr("Hold to play the program from the selected waypoint; release to pause"));
  connect(play, &QPushButton::pressed, this, [this, play] { beginPlay(false, play); });
  connect(play, &QPushButton::released, this, &WaypointsPanel::endHold);
  auto* step = button(tr("Step ▶"), "wpStep",
                      tr("Hold to go to the selected waypoint, then select the next"));
  connect(step, &QPushButton::pressed, this, [this, step] { beginPlay(true, step); });
  connect(step, &QPushButton::released, this, &WaypointsPanel::endHold);
  for (QPushButton* b : {go, play, step}) b->setFocusPolicy(Qt::NoFocus);
  auto* holdNote = new QLabel(tr("▶: hold to run, release to stop"), this);
  holdNote->setEnabled(false);  // greyed: a note, not a control
  holdNote->setWordWrap(true);
  grid->addWidget(holdNote, 3, 0, 1, 3);
  lay->addLayout(grid);

  // What newly taught waypoints get; each waypoint's own are edited in the table.
  auto* defaults = new QHBoxLayout();
  defaults->addWidget(new QLabel(tr("New:"), this));
  speed_ = new QDoubleSpinBox(this);
  speed_->setObjectName("wpNewSpeed");
  speed_->setRange(kMinWaypointSpeed * 100.0, 100);
  speed_->setSuffix(" %");
  speed_->setValue(50);
  speed_->setToolTip(tr("Speed of newly taught waypoints"));
  dwell_ = new QDoubleSpinBox(this);
  dwell_->setObjectName("wpNewDwell");
  dwell_->setRange(0, kMaxDwell);
  dwell_->setSuffix(" s");
  dwell_->setToolTip(tr("Dwell of newly taught waypoints"));
  for (QDoubleSpinBox* b : {speed_, dwell_}) {
    b->setDecimals(1);
    b->setMinimumWidth(kButtonWidth);
  }
  defaults->addWidget(speed_, 1);
  defaults->addWidget(dwell_, 1);
  lay->addLayout(defaults);

  cell = 12;  // the fifth row
  connect(button(tr("Save…"), "wpSave", tr("Save the program as JSON (Ctrl+S)")),
          &QPushButton::clicked, this, [this] {
            QString path = file_.isEmpty()
                               ? QFileDialog::getSaveFileName(this, tr("Save program"), {},
                                                              tr("Programs (*.json)"))
                               : file_;
            if (path.isEmpty()) return;
            QString err;
            if (!save(path, &err)) QMessageBox::critical(this, tr("Save failed"), err);
          });
  connect(button(tr("Load…"), "wpLoad", tr("Load a program (Ctrl+O)")), &QPushButton::clicked, this,
          [this] {
            if (!maybeKeepChanges()) return;
            const QString path =
                QFileDialog::getOpenFileName(this, tr("Load program"), {}, tr("Programs (*.json)"));
            if (path.isEmpty()) return;
            QString err;
            if (!load(path, &err)) QMessageBox::critical(this, tr("Load failed"), err);
          });
  status_ = new QLabel(this);
  status_->setObjectName("wpStatus");
  status_->setWordWrap(true);  // a long file name or reason must not widen the dock
  lay->addWidget(status_);
  refresh_.setInterval(HoldGuard::refreshIntervalMs(kDefaultDeadmanTimeout));
  connect(&refresh_, &QTimer::timeout, this, &WaypointsPanel::tick);
  connect(&guard_, &HoldGuard::lost, this, &WaypointsPanel::loseHold);
  refreshList();
}

int WaypointsPanel::currentRow() const {
  return table_->currentRow();
}
void WaypointsPanel::setCurrentRow(int r) {
  table_->setCurrentCell(r, 0);
}

void WaypointsPanel::setState(const ConsoleState& s) {
  state_ = s;
  if (isEnabled() != s.inControl) setEnabled(s.inControl);  // observers play nothing
  if (const int ms = HoldGuard::refreshIntervalMs(s.deadmanTimeout); ms != refresh_.interval())
    refresh_.setInterval(ms);
  if (holding_ && s.programIndex >= 0 && s.programIndex != currentRow() &&
      s.mode == Mode::PlayingProgram)
    setCurrentRow(s.programIndex);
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
  setCurrentRow(at);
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
  setCurrentRow(std::min(r, static_cast<int>(program_.waypoints.size()) - 1));
  setDirty(true);
}

void WaypointsPanel::moveRow(int r, int d) {
  const int to = r + d;
  if (r < 0 || to < 0 || to >= static_cast<int>(program_.waypoints.size())) return;
  std::swap(program_.waypoints[static_cast<std::size_t>(r)],
            program_.waypoints[static_cast<std::size_t>(to)]);
  refreshList();
  setCurrentRow(to);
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
    setCurrentRow(currentRow() + 1);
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
  std::vector<Pose> poses;
  poses.reserve(program_.waypoints.size());
  for (const auto& w : program_.waypoints) poses.push_back(waypointPose(*manip_, w));
  table_->setProgram(program_, poses);
  emit waypointsChanged(poses);
}

void WaypointsPanel::setDirty(bool d) {
  if (dirty_ == d) return;
  dirty_ = d;
  emit dirtyChanged(d);
}

}  // namespace vgt::gui
