#include "vgt/widgets/charts_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QLineSeries>
#include <QListWidget>
#include <QPixmap>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QVBoxLayout>
#include <QValueAxis>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace vgt::gui {

namespace {

constexpr double kSampleInterval = 0.05;  // s: the charts sample at 20 Hz

// The limits are dashed, blue for min and red for max (low and high); the channels take
// solid colours that are neither, distinct from one another.
const QColor kMinColor{40, 90, 220};
const QColor kMaxColor{215, 40, 40};
const QColor kClearanceColor{140, 60, 200};
const std::array<QColor, 8> kChannelColors{{{30, 160, 60},
                                            {240, 140, 0},
                                            {0, 160, 170},
                                            {120, 80, 40},
                                            {230, 80, 170},
                                            {120, 130, 20},
                                            {90, 90, 90},
                                            {0, 110, 110}}};

// The channel's colour as a square before its name: the list is the chart's legend.
void swatch(QListWidgetItem* item, const QColor& color) {
  QPixmap square(10, 10);
  square.fill(color);
  item->setIcon(QIcon(square));
}

// A tick step of 1, 2 or 5 times a power of ten giving about six intervals over `span`.
double niceStep(double span) {
  const double raw = span / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

}  // namespace

ChartsPanel::ChartsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent)
    : QWidget(parent), manip_(std::move(manipulator)) {
  setObjectName("chartsPanel");
  // The channels above the chart, wrapped in rows, and the chart below: the dock is a
  // narrow column beside the 3D view, tall rather than wide.
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(4, 4, 4, 4);
  channels_ = new QListWidget(this);
  channels_->setObjectName("chartJoints");
  channels_->setFlow(QListView::LeftToRight);
  channels_->setWrapping(true);
  channels_->setResizeMode(QListView::Adjust);
  channels_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
  for (int i = 0; i < manip_->realDof(); ++i) {
    auto* it = new QListWidgetItem(
        QString::fromStdString(manip_->realNames()[static_cast<std::size_t>(i)]), channels_);
    it->setFlags(it->flags() | Qt::ItemIsUserCheckable);
    it->setCheckState(!manip_->realIsAngle(i) && i >= manip_->realDof() - 3 ? Qt::Checked
                                                                            : Qt::Unchecked);
  }
  auto* clearance = new QListWidgetItem(tr("clearance"), channels_);
  clearance->setFlags(clearance->flags() | Qt::ItemIsUserCheckable);
  clearance->setCheckState(Qt::Checked);
  clearance->setToolTip(tr("The smallest member-obstacle distance, in inches (right axis)"));
  // Room for every channel in rows of two (more where the dock is wider).
  const int rowHeight = channels_->sizeHintForRow(0);
  channels_->setFixedHeight(rowHeight * ((channels_->count() + 1) / 2) +
                            2 * channels_->frameWidth() + 4);
  connect(channels_, &QListWidget::itemChanged, this, [this] { rebuildSeries(); });
  auto* top = new QHBoxLayout();
  top->addWidget(channels_, 1);
  window_ = new QSpinBox(this);
  window_->setRange(5, 600);
  window_->setValue(30);
  window_->setSuffix(" s");
  window_->setToolTip(tr("Time window of the charts"));
  top->addWidget(window_, 0, Qt::AlignTop);
  lay->addLayout(top);
  auto* note = new QLabel(
      tr("<span style='color:%1'>- - min</span> &nbsp; <span style='color:%2'>- - max</span> "
         "&nbsp; <span style='color:%3'>··· min clearance</span>")
          .arg(kMinColor.name(), kMaxColor.name(), kClearanceColor.name()),
      this);
  note->setObjectName("chartLimits");
  note->setWordWrap(true);
  lay->addWidget(note);
  auto* chart = new QChart();
  // The channel list is the legend (each shown channel with its colour), and a note names
  // the limit lines: a legend inside the chart would take the narrow dock's width.
  chart->legend()->setVisible(false);
  chart->setMargins(QMargins(2, 2, 2, 2));
  // The chart squeezes into a narrow dock (its legend and axes would ask for more; the view
  // takes the chart's minimum as its own).
  chart->setMinimumSize(100, 150);
  axisX_ = new QValueAxis();
  axisX_->setTitleText(tr("t − now (s)"));
  axisX_->setTickType(QValueAxis::TicksDynamic);
  axisX_->setTickAnchor(0.0);
  axisX_->setLabelFormat("%.0f");
  axisY_ = new QValueAxis();
  axisY_->setTitleText(tr("fraction of range"));
  axisY_->setRange(-0.05, 1.05);
  axisY_->setTickType(QValueAxis::TicksDynamic);
  axisY_->setTickAnchor(0.0);
  axisY_->setTickInterval(0.5);
  axisY_->setLabelFormat("%.1f");
  axisClearance_ = new QValueAxis();
  axisClearance_->setTitleText(tr("clearance (in)"));
  axisClearance_->setLabelFormat("%.1f");
  chart->addAxis(axisX_, Qt::AlignBottom);
  chart->addAxis(axisY_, Qt::AlignLeft);
  chart->addAxis(axisClearance_, Qt::AlignRight);
  view_ = new QChartView(chart, this);
  view_->setObjectName("chartView");
  view_->setRenderHint(QPainter::Antialiasing);
  view_->setMinimumSize(100, 160);
  lay->addWidget(view_, 1);
  rebuildSeries();
}

int ChartsPanel::clearanceRow() const {
  return manip_->realDof();
}

QLineSeries* ChartsPanel::addLine(const QString& name, const QColor& color, Qt::PenStyle style,
                                  int width, QValueAxis* axis) {
  auto* s = new QLineSeries();
  s->setName(name);
  QPen pen(color);
  pen.setStyle(style);
  pen.setWidth(width);
  s->setPen(pen);
  view_->chart()->addSeries(s);
  s->attachAxis(axisX_);
  s->attachAxis(axis);
  return s;
}

void ChartsPanel::rebuildSeries() {
  QChart* chart = view_->chart();
  for (QAbstractSeries* s : chart->series()) {
    chart->removeSeries(s);
    delete s;
  }
  std::vector<Channel> old = std::move(shown_);
  shown_.clear();
  clearanceLine_ = nullptr;
  // Limits as two dashed lines at 0 and 1: every joint is plotted as a fraction of its range,
  // so lengths and angles share one axis and the limits are the same lines for all.
  minLine_ = addLine(tr("min"), kMinColor, Qt::DashLine, 1, axisY_);
  maxLine_ = addLine(tr("max"), kMaxColor, Qt::DashLine, 1, axisY_);
  std::size_t colour = 0;
  const QSignalBlocker quiet(channels_);  // the swatches are no change of the checks
  for (int i = 0; i < channels_->count(); ++i) {
    if (channels_->item(i)->checkState() != Qt::Checked) {
      channels_->item(i)->setIcon(QIcon());
      continue;
    }
    Channel c;
    c.row = i;
    const bool isClearance = i == clearanceRow();
    c.series =
        isClearance
            ? addLine(tr("clearance"), kClearanceColor, Qt::SolidLine, 2, axisClearance_)
            : addLine(channels_->item(i)->text(), kChannelColors[colour++ % kChannelColors.size()],
                      Qt::SolidLine, 2, axisY_);
    for (const Channel& o : old)
      if (o.row == i) c.samples = o.samples;  // a channel shown before keeps its history
    swatch(channels_->item(i), c.series->pen().color());
    shown_.push_back(c);
    if (isClearance)
      clearanceLine_ =
          addLine(tr("min clearance"), kClearanceColor, Qt::DotLine, 1, axisClearance_);
  }
  axisClearance_->setVisible(clearanceLine_ != nullptr);
  if (lastSample_ >= 0) redraw(lastSample_);
}

void ChartsPanel::setHistory(History history) {
  history_ = std::move(history);
}

void ChartsPanel::setState(const ConsoleState& s) {
  if (s.realMeasured.size() != manip_->realDof()) return;
  if (lastSample_ >= 0 && s.time - lastSample_ < kSampleInterval && s.time >= lastSample_) return;
  const bool jumped = lastSample_ >= 0 && (s.time < lastSample_ || s.time - lastSample_ > 1.0);
  if (jumped && history_) {
    refill(s.time);
  } else {
    if (s.time < lastSample_)
      for (Channel& c : shown_) c.samples.clear();  // a new backend: its clock starts again
    append(s);
  }
  lastSample_ = s.time;
  clearance_ = s.clearance;
  redraw(s.time);
}

void ChartsPanel::refill(double now) {
  for (Channel& c : shown_) c.samples.clear();
  ConsoleState past;
  // Oldest first, on the same 20 Hz grid as live samples, ending at `now` itself.
  const double span = window_->value();
  const int n = static_cast<int>(std::floor(span / kSampleInterval));
  for (int k = n; k >= 0; --k) {
    const double t = now - k * kSampleInterval;
    if (history_(t, past) && past.realMeasured.size() == manip_->realDof()) {
      past.time = t;
      append(past);
    }
  }
}

void ChartsPanel::append(const ConsoleState& s) {
  for (Channel& c : shown_) {
    if (c.row == clearanceRow()) {
      if (s.nearest.valid()) c.samples.append({s.time, s.nearest.distance});
      continue;
    }
    const int i = c.row;
    const double range = manip_->realMax()[i] - manip_->realMin()[i];
    c.samples.append(
        {s.time, range > 0 ? (s.realMeasured[i] - manip_->realMin()[i]) / range : 0.0});
  }
}

void ChartsPanel::redraw(double now) {
  const double span = window_->value();
  const double t0 = now - span;
  double most = 0.0;  // the largest clearance in the window
  for (Channel& c : shown_) {
    int drop = 0;
    while (drop < c.samples.size() && c.samples[drop].x() < t0) ++drop;
    if (drop) c.samples.remove(0, drop);
    QList<QPointF> points;
    points.reserve(c.samples.size());
    for (const QPointF& p : c.samples) points.append({p.x() - now, p.y()});
    if (c.row == clearanceRow())
      for (const QPointF& p : c.samples) most = std::max(most, p.y());
    c.series->replace(points);
  }
  minLine_->replace(QList<QPointF>{{-span, 0.0}, {0.0, 0.0}});
  maxLine_->replace(QList<QPointF>{{-span, 1.0}, {0.0, 1.0}});
  if (clearanceLine_) {
    clearanceLine_->replace(QList<QPointF>{{-span, clearance_}, {0.0, clearance_}});
    // The minimum clearance low on the axis, and room for the largest distance shown.
    axisClearance_->setRange(0.0, std::max({4.0 * clearance_, 1.1 * most, 1.0}));
  }
  axisX_->setRange(-span, 0.0);
  axisX_->setTickInterval(niceStep(span));
}

}  // namespace vgt::gui
