#include "vgt/widgets/waypoint_table.hpp"

#include <QHeaderView>

#include <cmath>

namespace vgt::gui {

Pose waypointPose(const Manipulator& m, const Waypoint& w) {
  if (w.pose) return *w.pose;
  JointVector phi;
  if (w.virtualJoints) return m.chain(VirtualModel::Exact).forward(*w.virtualJoints);
  if (w.realJoints && m.realToVirtual(*w.realJoints, phi) == KinematicsStatus::Ok)
    return m.chain(VirtualModel::Exact).forward(phi);
  return Pose::Identity();
}

namespace {

QString kindText(MoveTarget::Kind k) {
  switch (k) {
    case MoveTarget::Kind::Virtual:
      return QStringLiteral("joints Phi");
    case MoveTarget::Kind::Real:
      return QStringLiteral("joints L");
    case MoveTarget::Kind::Cartesian:
      return QStringLiteral("pose");
  }
  return {};
}

QString speedText(double fraction) {
  return QString::number(fraction * 100.0, 'g', 4);
}
QString dwellText(double seconds) {
  return QString::number(seconds, 'g', 6);
}

}  // namespace

WaypointTable::WaypointTable(QWidget* parent) : QTableWidget(0, ColumnCount, parent) {
  setObjectName("waypointTable");
  setHorizontalHeaderLabels({tr("name"), tr("target"), tr("{P} x y z (in)"),
                             tr("roll pitch yaw (deg)"), tr("speed %"), tr("dwell s")});
  horizontalHeaderItem(Position)->setToolTip(tr("Position of {P} in {B}"));
  horizontalHeaderItem(Rotation)->setToolTip(tr("Orientation of {P} in {B}"));
  horizontalHeaderItem(Speed)->setToolTip(
      tr("Fraction of the maximum speed, %1 to 100 %").arg(kMinWaypointSpeed * 100.0));
  horizontalHeaderItem(Dwell)->setToolTip(tr("Held at the waypoint, 0 to %1 s").arg(kMaxDwell));
  verticalHeader()->setVisible(false);
  verticalHeader()->setDefaultSectionSize(fontMetrics().height() + 6);
  horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  horizontalHeader()->setStretchLastSection(true);
  setSelectionBehavior(QAbstractItemView::SelectRows);
  setSelectionMode(QAbstractItemView::SingleSelection);
  setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed);
  setWordWrap(false);
  connect(this, &QTableWidget::itemChanged, this, &WaypointTable::edited);
}

void WaypointTable::put(int row, int column, const QString& text) {
  QTableWidgetItem* it = item(row, column);
  if (!it) {  // made once per cell: an edit's own item is never replaced under it
    it = new QTableWidgetItem;
    const bool editable = column == Name || column == Speed || column == Dwell;
    if (!editable) it->setFlags(it->flags() & ~Qt::ItemIsEditable);
    if (column == Speed || column == Dwell) {
      it->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      it->setToolTip(tr("Double-click to edit"));
    }
    setItem(row, column, it);
  }
  if (it->text() != text) it->setText(text);
}

void WaypointTable::setProgram(const Program& program, const std::vector<Pose>& poses) {
  filling_ = true;
  shown_ = program;
  setRowCount(static_cast<int>(program.waypoints.size()));
  for (int r = 0; r < rowCount(); ++r) {
    const Waypoint& w = program.waypoints[static_cast<std::size_t>(r)];
    const Pose& pose = poses[static_cast<std::size_t>(r)];
    const Eigen::Vector3d p = pose.translation();
    const Eigen::Vector3d rpy = rpyFromRotation(pose.linear());
    put(r, Name, QString::fromStdString(w.name));
    put(r, Kind, kindText(w.target));
    put(r, Position,
        QString("%1 %2 %3").arg(p.x(), 0, 'f', 2).arg(p.y(), 0, 'f', 2).arg(p.z(), 0, 'f', 2));
    put(r, Rotation,
        QString("%1 %2 %3")
            .arg(radToDeg(rpy[0]), 0, 'f', 1)
            .arg(radToDeg(rpy[1]), 0, 'f', 1)
            .arg(radToDeg(rpy[2]), 0, 'f', 1));
    put(r, Speed, speedText(w.speed));
    put(r, Dwell, dwellText(w.dwell));
  }
  filling_ = false;
}

void WaypointTable::edited(QTableWidgetItem* item) {
  if (filling_) return;
  const int r = item->row();
  if (r < 0 || r >= static_cast<int>(shown_.waypoints.size())) return;
  const Waypoint& w = shown_.waypoints[static_cast<std::size_t>(r)];
  const auto putBack = [this, item](const QString& text, const QString& why) {
    filling_ = true;
    item->setText(text);
    filling_ = false;
    emit refused(why);
  };
  const QString text = item->text().trimmed();
  bool ok = false;
  double value = QLocale().toDouble(text, &ok);  // as the operator's locale writes numbers
  if (!ok) value = text.toDouble(&ok);
  switch (item->column()) {
    case Name:
      emit renamed(r, item->text());
      return;
    case Speed:
      if (!ok || !std::isfinite(value) || value < kMinWaypointSpeed * 100.0 || value > 100.0) {
        putBack(speedText(w.speed), tr("%1: speed \"%2\" refused: it must be %3 to 100 %")
                                        .arg(QString::fromStdString(w.name), text)
                                        .arg(kMinWaypointSpeed * 100.0));
        return;
      }
      emit speedEdited(r, value / 100.0);
      return;
    case Dwell:
      if (!ok || !std::isfinite(value) || value < 0.0 || value > kMaxDwell) {
        putBack(dwellText(w.dwell), tr("%1: dwell \"%2\" refused: it must be 0 to %3 s")
                                        .arg(QString::fromStdString(w.name), text)
                                        .arg(kMaxDwell));
        return;
      }
      emit dwellEdited(r, value);
      return;
    default:
      return;
  }
}

}  // namespace vgt::gui
