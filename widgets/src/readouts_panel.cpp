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
                     .arg(QString::fromStdString(s.frameName)));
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
                     .arg(s.loop.periodP50 * 1e3, 0, 'f', 3)
                     .arg(s.loop.periodP99 * 1e3, 0, 'f', 3)
                     .arg(s.loop.periodMax * 1e3, 0, 'f', 3)
                     .arg(s.loop.overruns)
                     .arg(s.loop.cycles));
  backend_->setText(QString("%1: %2 %3")
                        .arg(QString::fromStdString(s.backend),
                             QString::fromStdString(s.backendState),
                             QString::fromStdString(s.backendMessage)));
}

}  // namespace vgt::gui
