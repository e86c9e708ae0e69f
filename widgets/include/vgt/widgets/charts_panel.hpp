#pragma once
// The strip charts dock: chosen real joints over time against their limits, and the clearance
// of the truss to the cell. It sends nothing.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"

#include <QList>
#include <QPointF>
#include <QWidget>

#include <functional>
#include <memory>
#include <vector>

class QChartView;
class QLineSeries;
class QListWidget;
class QSpinBox;
class QValueAxis;

namespace vgt::gui {

// Strip charts of the last N seconds, the time axis ending at now (0 s, the latest sample):
// chosen real joints as fractions of their ranges against their limits (left axis), and the
// clearance to the cell against the minimum clearance, in inches (right axis).
class ChartsPanel : public QWidget {
  Q_OBJECT
 public:
  ChartsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);
  // Where the charts read the stretch before a jump from (a replay's recorded states): after a
  // jump back, or forward by more than a second, they are drawn again over the whole window
  // from it. Without one (a live backend, whose clock only jumps back when it starts again)
  // they start again empty.
  using History = std::function<bool(double time, ConsoleState& out)>;
  void setHistory(History history);
  // The row of the clearance channel in the channel list (after the real joints).
  int clearanceRow() const;

 private:
  struct Channel {
    int row = -1;  // in the channel list: a real joint, or clearanceRow()
    QLineSeries* series = nullptr;
    QList<QPointF> samples;  // (time since the backend started, value)
  };
  void rebuildSeries();
  void append(const ConsoleState& s);
  void refill(double now);
  void redraw(double now);
  QLineSeries* addLine(const QString& name, const QColor& color, Qt::PenStyle style, int width,
                       QValueAxis* axis);
  std::shared_ptr<const Manipulator> manip_;
  QListWidget* channels_ = nullptr;
  QSpinBox* window_ = nullptr;
  QChartView* view_ = nullptr;
  QLineSeries* minLine_ = nullptr;
  QLineSeries* maxLine_ = nullptr;
  QLineSeries* clearanceLine_ = nullptr;  // the minimum clearance, when the channel is shown
  std::vector<Channel> shown_;
  QValueAxis* axisX_ = nullptr;
  QValueAxis* axisY_ = nullptr;
  QValueAxis* axisClearance_ = nullptr;
  double lastSample_ = -1.0;
  History history_;
  double clearance_ = kDefaultClearance;
};

}  // namespace vgt::gui
