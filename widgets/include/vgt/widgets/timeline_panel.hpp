#pragma once
// The replay's timeline: play and pause, reverse, the speed, one cycle back or forward, and a
// track to scrub with the recorded events marked on it (faults red, warnings amber, the rest
// grey), with the position as "12.348 s / 61.000 s · cycle 3087". A thin view over the
// ReplayConsole's clock: it moves the position; what the console shows there comes, as for
// every view, through the ConsoleHub's snapshots.

#include "vgt/runtime/runtime.hpp"
#include "vgt/widgets/console_model.hpp"

#include <QColor>
#include <QElapsedTimer>
#include <QTimer>
#include <QWidget>

#include <vector>

class QComboBox;
class QLabel;
class QToolButton;

namespace vgt::gui {

class ReplayConsole;

// The colour of the window's REPLAY banner (apart from the fault red and the recovery amber).
inline QColor replayBannerColor() {
  return {0, 105, 140};
}

// The track: the span from left to right, kMargin px in from either side, a marker per event
// and the position as a blue line. A press or a drag on it seeks.
class TimelineTrack : public QWidget {
  Q_OBJECT
 public:
  static constexpr int kMargin = 8;  // px from each side to the span's ends
  static constexpr int kMarkerWidth = 3;
  static QColor markerColor(Severity s);
  static QColor positionColor() { return {20, 70, 200}; }

  struct Marker {
    double time = 0.0;
    Severity severity = Severity::Info;
  };
  explicit TimelineTrack(QWidget* parent = nullptr);
  void setSpan(double start, double end);
  void setMarkers(std::vector<Marker> markers);
  void setPosition(double time);
  double position() const { return position_; }
  QSize sizeHint() const override { return {400, 28}; }
  QSize minimumSizeHint() const override { return {120, 24}; }

 signals:
  void seekRequested(double time);

 protected:
  void paintEvent(QPaintEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;

 private:
  double xOf(double time) const;
  double timeAt(double x) const;
  double start_ = 0.0, end_ = 1.0, position_ = 0.0;
  std::vector<Marker> markers_;
};

class TimelinePanel : public QWidget {
  Q_OBJECT
 public:
  TimelinePanel(ReplayConsole* replay, QWidget* parent = nullptr);
  // Every snapshot: the position, the readout, the play button.
  void setState(const ConsoleState& state);
  // Move the clock by `wallSeconds` of real time while playing (the timer calls it with the
  // time since its last call; tests call it in virtual time).
  void tick(double wallSeconds);
  // To `time` (a clicked event, the track).
  void jumpTo(double time);
  QString readout() const;
  TimelineTrack* track() const { return track_; }

 private:
  void refresh();
  ReplayConsole* replay_;
  QToolButton* play_ = nullptr;
  QToolButton* reverse_ = nullptr;
  QToolButton* back_ = nullptr;
  QToolButton* forward_ = nullptr;
  QComboBox* speed_ = nullptr;
  TimelineTrack* track_ = nullptr;
  QLabel* readout_ = nullptr;
  QTimer timer_;
  QElapsedTimer wall_;
};

}  // namespace vgt::gui
