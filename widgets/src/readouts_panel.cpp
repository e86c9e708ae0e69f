#include "vgt/widgets/readouts_panel.hpp"

#include "vgt/widgets/truss_scene.hpp"

#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QProgressBar>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace vgt::gui {

namespace {

QString fmt(double v, bool angle) {
  return QString::number(angle ? radToDeg(v) : v, 'f', angle ? 2 : 3);
}

// Limits to a hundredth of an inch or degree: enough to see how far away they are, and
// narrow enough for every column to fit a side dock.
QString fmtLimit(double v, bool angle) {
  return QString::number(angle ? radToDeg(v) : v, 'f', 2);
}

constexpr int kGaugeWidth = 36;  // px: the margin bar's least width

QProgressBar* gauge(QWidget* parent) {
  auto* g = new QProgressBar(parent);
  g->setRange(0, 1000);
  g->setTextVisible(false);
  g->setMaximumHeight(12);
  g->setMinimumWidth(kGaugeWidth);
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
  t->setFocusPolicy(Qt::NoFocus);
  t->setWordWrap(false);
  QFont small = t->font();
  small.setPointSizeF(small.pointSizeF() * 0.9);
  t->setFont(small);
  t->horizontalHeader()->setFont(small);
  // Compact rows, every joint at once: the table is as tall as its rows and never scrolls,
  // and its numbers keep their width (the dock cannot become narrower than they are).
  const int rowHeight = t->fontMetrics().height() + 4;
  t->verticalHeader()->setMinimumSectionSize(rowHeight);
  t->verticalHeader()->setDefaultSectionSize(rowHeight);
  t->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  t->horizontalHeader()->setSectionResizeMode(static_cast<int>(headers.size()) - 1,
                                              QHeaderView::Stretch);
  t->horizontalHeader()->setMinimumSectionSize(kGaugeWidth);
  t->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  t->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  t->setSizeAdjustPolicy(QAbstractScrollArea::AdjustToContents);
  t->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < headers.size() - 1; ++c) {
      auto* it = new QTableWidgetItem;
      if (c > 0) it->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      t->setItem(r, c, it);
    }
  return t;
}

// After the texts changed: the table's width is that of its columns, its height that of all
// its rows.
void fitTable(QTableWidget* t) {
  t->resizeColumnsToContents();
  int w = 2 * t->frameWidth();
  for (int c = 0; c < t->columnCount() - 1; ++c) w += t->horizontalHeader()->sectionSize(c);
  t->setMinimumWidth(w + kGaugeWidth);
  const int h =
      2 * t->frameWidth() + t->horizontalHeader()->height() + t->verticalHeader()->length();
  t->setFixedHeight(h);
}

QString swatch(const QColor& c) {
  return QString("<span style='background:%1'>&nbsp;&nbsp;&nbsp;</span> ").arg(c.name());
}

}  // namespace

ReadoutsPanel::ReadoutsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent)
    : QWidget(parent), manip_(std::move(manipulator)) {
  setObjectName("readoutsPanel");
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(4, 4, 4, 4);
  lay->setSpacing(3);
  auto* virtualTitle = new QLabel(tr("<b>Virtual joints</b> Phi"), this);
  virtualTitle->setToolTip(
      tr("min and max: the range of each virtual joint that the real limits allow here, the "
         "other joints held"));
  lay->addWidget(virtualTitle);
  virtual_ = table(this, {tr("joint"), tr("value"), tr("min"), tr("max"), tr("margin")},
                   manip_->virtualDof());
  virtual_->setObjectName("virtualTable");
  lay->addWidget(virtual_);
  lay->addWidget(new QLabel(tr("<b>Real joints</b> L"), this));
  real_ = table(this, {tr("joint"), tr("cmd"), tr("meas"), tr("min"), tr("max"), tr("margin")},
                manip_->realDof());
  real_->setObjectName("realTable");
  real_->horizontalHeaderItem(1)->setToolTip(tr("commanded"));
  real_->horizontalHeaderItem(2)->setToolTip(tr("measured"));
  lay->addWidget(real_);
  const auto unit = [](bool angle) { return angle ? QStringLiteral(" °") : QStringLiteral(" in"); };
  for (int i = 0; i < manip_->virtualDof(); ++i) {
    virtual_->item(i, 0)->setText(
        QString::fromStdString(manip_->virtualNames()[static_cast<std::size_t>(i)]) +
        unit(manip_->virtualIsAngle(i)));
    virtual_->setCellWidget(i, 4, gauge(virtual_));
  }
  for (int i = 0; i < manip_->realDof(); ++i) {
    real_->item(i, 0)->setText(
        QString::fromStdString(manip_->realNames()[static_cast<std::size_t>(i)]) +
        unit(manip_->realIsAngle(i)));
    real_->item(i, 3)->setText(fmtLimit(manip_->realMin()[i], manip_->realIsAngle(i)));
    real_->item(i, 4)->setText(fmtLimit(manip_->realMax()[i], manip_->realIsAngle(i)));
    real_->setCellWidget(i, 5, gauge(real_));
  }
  // Widths for the widest numbers the joints can show, so the columns never grow later.
  for (int i = 0; i < manip_->virtualDof(); ++i)
    for (int c = 1; c <= 3; ++c)
      virtual_->item(i, c)->setText(manip_->virtualIsAngle(i) ? "-180.00"
                                                              : (c == 1 ? "888.888" : "888.88"));
  for (int i = 0; i < manip_->realDof(); ++i) {
    const bool a = manip_->realIsAngle(i);
    const QString lo = fmt(manip_->realMin()[i], a), hi = fmt(manip_->realMax()[i], a);
    for (int c = 1; c <= 2; ++c) real_->item(i, c)->setText(lo.size() > hi.size() ? lo : hi);
  }
  fitTable(virtual_);
  fitTable(real_);
  // The commanded column only where there is room for it: the measured value, the limits
  // and the margin always fit (the commanded value is also in the measured one's tooltip).
  commandedWidth_ = real_->horizontalHeader()->sectionSize(1);
  real_->setMinimumWidth(real_->minimumWidth() - commandedWidth_);
  for (int i = 0; i < manip_->virtualDof(); ++i)
    for (int c = 1; c <= 3; ++c) virtual_->item(i, c)->setText(QStringLiteral("—"));
  for (int i = 0; i < manip_->realDof(); ++i)
    for (int c = 1; c <= 2; ++c) real_->item(i, c)->setText(QStringLiteral("—"));

  auto* form = new QFormLayout();
  form->setContentsMargins(0, 2, 0, 0);
  form->setVerticalSpacing(3);
  pose_ = new QLabel(this);
  pose_->setObjectName("poseReadout");
  pose_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  singular_ = new QLabel(this);
  singular_->setObjectName("singularity");
  singular_->setToolTip(tr("sigma_min of the task Jacobian: amber below %1, red below %2")
                            .arg(sigmaAmber)
                            .arg(sigmaRed));
  clearance_ = new QLabel(this);
  clearance_->setObjectName("clearanceReadout");
  clearance_->setToolTip(
      tr("The smallest distance between a truss member and an obstacle of the cell: amber "
         "under twice the minimum clearance, red under it"));
  discrepancy_ = new QLabel(this);
  discrepancy_->setObjectName("discrepancy");
  discrepancy_->setToolTip(tr("{P} of Table 1 of the paper vs the exact model"));
  loop_ = new QLabel(this);
  loop_->setObjectName("loopStats");
  for (QLabel* l : {pose_, singular_, clearance_, discrepancy_, loop_})
    l->setWordWrap(true);  // never widen the dock
  form->addRow(tr("{P} in {F}"), pose_);
  form->addRow(tr("Singularity"), singular_);
  form->addRow(tr("Clearance"), clearance_);
  form->addRow(tr("Paper/exact"), discrepancy_);
  form->addRow(tr("Loop"), loop_);
  lay->addLayout(form);
  lay->addStretch(1);
}

bool ReadoutsPanel::showsCommanded() const {
  return !real_->isColumnHidden(1);
}

void ReadoutsPanel::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  const bool room = real_->width() >= real_->minimumWidth() + commandedWidth_;
  if (real_->isColumnHidden(1) == room) real_->setColumnHidden(1, !room);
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
        virtual_->item(i, 2)->setText(fmtLimit(s.phiMin[i], a));
        virtual_->item(i, 3)->setText(fmtLimit(s.phiMax[i], a));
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
      real_->item(i, 2)->setToolTip(tr("commanded %1").arg(fmt(s.realCommanded[i], a)));
      setGauge(static_cast<QProgressBar*>(real_->cellWidget(i, 5)), s.realMeasured[i],
               m.realMin()[i], m.realMax()[i]);
    }
  }
  const Pose inF = s.frameInBase.inverse() * s.toolInBase;
  const Eigen::Vector3d p = inF.translation();
  const Eigen::Vector3d rpy = rpyFromRotation(inF.linear());
  pose_->setText(QString("x %1  y %2  z %3 in\nroll %4  pitch %5  yaw %6 deg (in %7)")
                     .arg(p.x(), 0, 'f', 3)
                     .arg(p.y(), 0, 'f', 3)
                     .arg(p.z(), 0, 'f', 3)
                     .arg(radToDeg(rpy[0]), 0, 'f', 2)
                     .arg(radToDeg(rpy[1]), 0, 'f', 2)
                     .arg(radToDeg(rpy[2]), 0, 'f', 2)
                     .arg(QString::fromStdString(s.frameName)));
  if (!s.connected || !std::isfinite(s.sigmaMin)) {
    // Before feedback there is no configuration, hence no Jacobian: nothing to colour.
    singular_->setText(QStringLiteral("—"));
  } else {
    const QColor band = s.sigmaMin < sigmaRed     ? palette::actuatorRed
                        : s.sigmaMin < sigmaAmber ? palette::actuatorAmber
                                                  : palette::actuatorGreen;
    singular_->setText(swatch(band) + QString("sigma_min %1, condition %2")
                                          .arg(s.sigmaMin, 0, 'g', 4)
                                          .arg(s.conditionNumber, 0, 'f', 1));
  }
  if (s.cell.obstacles.empty()) {
    clearance_->setText(tr("no cell"));
  } else if (!s.connected || !s.nearest.valid()) {
    clearance_->setText(QStringLiteral("—"));
  } else {
    clearance_->setText(swatch(bandColor(clearanceBand(s.nearest.distance, s.clearance))) +
                        QString("%1 in — %2 to %3")
                            .arg(s.nearest.distance, 0, 'f', 1)
                            .arg(QString::fromStdString(s.nearestMember).toHtmlEscaped(),
                                 QString::fromStdString(s.nearestObstacle).toHtmlEscaped()));
  }
  discrepancy_->setText(QString("%1 in").arg(s.paperDiscrepancy, 0, 'f', 4));
  // One line in the narrow column (what tells of a late loop: p99 against the period, and
  // overruns); the whole statistics in the tooltip. The backend is in the status bar.
  loop_->setText(QString("p99 %1 of %2 ms · %3 overruns")
                     .arg(s.loop.periodP99 * 1e3, 0, 'f', 3)
                     .arg(s.loop.nominalPeriod * 1e3, 0, 'f', 2)
                     .arg(s.loop.overruns));
  loop_->setToolTip(QString("nominal %1 ms · p50 %2 · p99 %3 · max %4 ms · %5 overruns · %6 cycles")
                        .arg(s.loop.nominalPeriod * 1e3, 0, 'f', 2)
                        .arg(s.loop.periodP50 * 1e3, 0, 'f', 3)
                        .arg(s.loop.periodP99 * 1e3, 0, 'f', 3)
                        .arg(s.loop.periodMax * 1e3, 0, 'f', 3)
                        .arg(s.loop.overruns)
                        .arg(s.loop.cycles));
}

}  // namespace vgt::gui
