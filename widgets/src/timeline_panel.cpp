#include "vgt/widgets/timeline_panel.hpp"

#include "vgt/widgets/replay_console.hpp"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QStyle>
#include <QToolButton>

#include <algorithm>
#include <cmath>
#include <utility>

namespace vgt::gui {

QColor TimelineTrack::markerColor(Severity s) {
  switch (s) {
    case Severity::Error:
      return {208, 16, 16};
    case Severity::Warning:
      return {255, 176, 0};
    case Severity::Info:
      break;
  }
  return {144, 144, 144};
}

TimelineTrack::TimelineTrack(QWidget* parent) : QWidget(parent) {
  setObjectName("timelineTrack");
  setMouseTracking(false);
  setCursor(Qt::PointingHandCursor);
  setToolTip(tr("Click or drag to go to a time; marks: faults red, warnings amber, events grey"));
}

void TimelineTrack::setSpan(double start, double end) {
  start_ = start;
  end_ = std::max(end, start);
  update();
}

void TimelineTrack::setMarkers(std::vector<Marker> markers) {
  // Faults last, so that they are drawn over the events near them.
  std::stable_sort(markers.begin(), markers.end(), [](const Marker& a, const Marker& b) {
    return static_cast<int>(a.severity) < static_cast<int>(b.severity);
  });
  markers_ = std::move(markers);
  update();
}

void TimelineTrack::setPosition(double time) {
  if (time == position_) return;
  position_ = time;
  update();
}

double TimelineTrack::xOf(double time) const {
  const double span = end_ - start_;
  const double f = span > 0.0 ? std::clamp((time - start_) / span, 0.0, 1.0) : 0.0;
  return kMargin + f * (width() - 2 * kMargin);
}

double TimelineTrack::timeAt(double x) const {
  const double usable = std::max(1, width() - 2 * kMargin);
  return start_ + std::clamp((x - kMargin) / usable, 0.0, 1.0) * (end_ - start_);
}

void TimelineTrack::paintEvent(QPaintEvent*) {
  QPainter p(this);
  const int h = height();
  p.fillRect(QRectF(kMargin, h * 0.35, width() - 2 * kMargin, h * 0.3), QColor(216, 216, 216));
  p.setPen(Qt::NoPen);
  for (const Marker& m : markers_) {
    p.setBrush(markerColor(m.severity));
    const double x = std::round(xOf(m.time));
    p.drawRect(QRectF(x - (kMarkerWidth - 1) / 2.0 - 0.5, 2, kMarkerWidth, h - 4));
  }
  p.setBrush(positionColor());
  const double x = std::round(xOf(position_));
  p.drawRect(QRectF(x - 1.5, 0, 2, h));
  p.drawPolygon(QPolygonF({QPointF(x - 5, 0), QPointF(x + 5, 0), QPointF(x, 6)}));
}

void TimelineTrack::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) emit seekRequested(timeAt(e->position().x()));
}

void TimelineTrack::mouseMoveEvent(QMouseEvent* e) {
  if (e->buttons() & Qt::LeftButton) emit seekRequested(timeAt(e->position().x()));
}

// ---------------------------------------------------------------------------------------------

TimelinePanel::TimelinePanel(ReplayConsole* replay, QWidget* parent)
    : QWidget(parent), replay_(replay) {
  setObjectName("timelinePanel");
  auto* lay = new QHBoxLayout(this);
  lay->setContentsMargins(4, 2, 4, 2);
  auto button = [this, lay](const char* name, QStyle::StandardPixmap icon, const QString& tip) {
    auto* b = new QToolButton(this);
    b->setObjectName(name);
    b->setIcon(style()->standardIcon(icon));
    b->setToolTip(tip);
    lay->addWidget(b);
    return b;
  };
  ReplayClock& clock = replay_->clock();
  back_ = button("timelineStepBack", QStyle::SP_MediaSkipBackward, tr("One cycle back"));
  reverse_ = button("timelineReverse", QStyle::SP_MediaSeekBackward, tr("Play backwards"));
  reverse_->setCheckable(true);
  play_ = button("timelinePlay", QStyle::SP_MediaPlay, tr("Play or pause"));
  play_->setCheckable(true);
  forward_ = button("timelineStepForward", QStyle::SP_MediaSkipForward, tr("One cycle forward"));
  speed_ = new QComboBox(this);
  speed_->setObjectName("timelineSpeed");
  speed_->setToolTip(tr("Playback speed, times real time"));
  for (double f : ReplayClock::kSpeeds) speed_->addItem(QString("%1×").arg(f), f);
  speed_->setCurrentIndex(speed_->findData(1.0));
  lay->addWidget(speed_);
  track_ = new TimelineTrack(this);
  track_->setSpan(clock.start(), clock.end());
  std::vector<TimelineTrack::Marker> marks;
  for (const Event& e : replay_->source().events()) marks.push_back({e.time, e.severity});
  track_->setMarkers(std::move(marks));
  lay->addWidget(track_, 1);
  readout_ = new QLabel(this);
  readout_->setObjectName("timelineReadout");
  readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  lay->addWidget(readout_);

  connect(back_, &QToolButton::clicked, this, [this] {
    replay_->clock().stepBack();
    refresh();
  });
  connect(forward_, &QToolButton::clicked, this, [this] {
    replay_->clock().stepForward();
    refresh();
  });
  connect(reverse_, &QToolButton::toggled, this, [this](bool on) {
    replay_->clock().setReverse(on);
    refresh();
  });
  connect(play_, &QToolButton::clicked, this, [this] {
    replay_->clock().togglePlay();
    refresh();
  });
  connect(speed_, &QComboBox::currentIndexChanged, this,
          [this] { replay_->clock().setSpeed(speed_->currentData().toDouble()); });
  connect(track_, &TimelineTrack::seekRequested, this, &TimelinePanel::jumpTo);
  connect(&timer_, &QTimer::timeout, this, [this] {
    const double dt = static_cast<double>(wall_.restart()) / 1000.0;
    tick(dt);
  });
  refresh();
}

void TimelinePanel::tick(double wallSeconds) {
  replay_->clock().advance(wallSeconds);
  refresh();
}

void TimelinePanel::jumpTo(double time) {
  replay_->clock().seek(time);
  refresh();
}

void TimelinePanel::setState(const ConsoleState&) {
  refresh();
}

QString TimelinePanel::readout() const {
  return readout_->text();
}

void TimelinePanel::refresh() {
  const ReplayClock& c = replay_->clock();
  track_->setPosition(c.position());
  // The runtime's clock, as in the event log; the cycle is the recorded one shown now.
  readout_->setText(QString("%1 s / %2 s · cycle %3")
                        .arg(c.position(), 0, 'f', 3)
                        .arg(c.end(), 0, 'f', 3)
                        .arg(replay_->cycle()));
  if (play_->isChecked() != c.playing()) play_->setChecked(c.playing());
  if (play_->property("shownPlaying").toBool() != c.playing() || play_->icon().isNull()) {
    play_->setProperty("shownPlaying", c.playing());
    play_->setIcon(
        style()->standardIcon(c.playing() ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  }
  if (c.playing() && !timer_.isActive()) {
    wall_.start();
    timer_.start(16);
  } else if (!c.playing() && timer_.isActive()) {
    timer_.stop();
  }
}

}  // namespace vgt::gui
