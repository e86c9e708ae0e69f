#pragma once
// The strip charts dock: chosen real joints over time against their limits. It sends nothing.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"

#include <QWidget>

#include <memory>
#include <vector>

class QChartView;
class QLineSeries;
class QListWidget;
class QSpinBox;
class QValueAxis;

namespace vgt::gui {

// Strip charts of chosen real joints against their limits over the last N seconds.
class ChartsPanel : public QWidget {
  Q_OBJECT
 public:
  ChartsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);

 private:
  void rebuildSeries();
  std::shared_ptr<const Manipulator> manip_;
  QListWidget* joints_ = nullptr;
  QSpinBox* window_ = nullptr;
  QChartView* view_ = nullptr;
  std::vector<QLineSeries*> series_;
  std::vector<int> shown_;
  QValueAxis* axisX_ = nullptr;
  QValueAxis* axisY_ = nullptr;
  double lastSample_ = -1.0;
};

}  // namespace vgt::gui
