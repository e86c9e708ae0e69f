#include "vgt/widgets/event_log_panel.hpp"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QMessageBox>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

namespace vgt::gui {

namespace {
// Where a row keeps its event's id and time (exact, unlike the rounded text).
constexpr int kIdRole = Qt::UserRole;
constexpr int kTimeRole = Qt::UserRole + 1;
}  // namespace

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
  connect(table_, &QTableWidget::cellClicked, this, [this](int r, int) {
    const QTableWidgetItem* it = table_->item(r, 0);
    if (!it) return;
    emit eventActivated(it->data(kIdRole).toULongLong(), it->data(kTimeRole).toDouble());
  });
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
  // A console that observes a shared runtime commands nothing (control authority).
  reset_->setEnabled(s.inControl && s.mode == Mode::Fault && unacked == 0);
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
  ack_->setEnabled(s.inControl && unacked > 0);
  recover_->setEnabled(s.inControl);
  // A replay scrubbed back shows fewer events, with a note that keeps the last id.
  if (last == lastId_ && unacked == lastUnacked_ && s.events.size() == lastCount_) return;
  lastId_ = last;
  lastUnacked_ = unacked;
  lastCount_ = s.events.size();
  table_->setRowCount(static_cast<int>(s.events.size()));
  // Newest first.
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const ConsoleEvent& e = s.events[s.events.size() - 1 - i];
    const int r = static_cast<int>(i);
    auto set = [&](int c, const QString& t) {
      auto* it = table_->item(r, c);
      if (!it) table_->setItem(r, c, it = new QTableWidgetItem);
      it->setText(t);
      QColor bg = e.severity == Severity::Error
                      ? (e.acknowledged ? QColor(255, 210, 210) : QColor(235, 60, 60))
                  : e.severity == Severity::Warning ? QColor(255, 235, 180)
                                                    : QColor(Qt::transparent);
      it->setBackground(bg);
    };
    set(0, QString::number(e.time, 'f', 2));
    table_->item(r, 0)->setData(kIdRole, QVariant::fromValue<qulonglong>(e.id));
    table_->item(r, 0)->setData(kTimeRole, e.time);
    set(1, QString(severityLabel(e.severity)) +
               (e.severity == Severity::Error && !e.acknowledged ? " (unacknowledged)" : ""));
    set(2, QString::fromStdString(e.text));
  }
}

}  // namespace vgt::gui
