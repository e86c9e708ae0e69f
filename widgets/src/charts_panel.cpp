#include "vgt/widgets/charts_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QHBoxLayout>
#include <QLineSeries>
#include <QListWidget>
#include <QSpinBox>
#include <QVBoxLayout>
#include <QValueAxis>

namespace vgt::gui {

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
