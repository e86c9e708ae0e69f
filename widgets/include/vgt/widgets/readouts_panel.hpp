#pragma once
// The readouts dock: the joints, {P}, singularity, clearance, loop and backend of each snapshot,
// shown in the operator's units (degrees, inches). It sends nothing.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"

#include <QWidget>

#include <memory>

class QLabel;
class QResizeEvent;
class QTableWidget;

namespace vgt::gui {

// Virtual and real joints in compact rows with margin bars, pose, singularity, clearance to
// the cell, discrepancy, loop and backend.
class ReadoutsPanel : public QWidget {
  Q_OBJECT
 public:
  ReadoutsPanel(std::shared_ptr<const Manipulator> manipulator, QWidget* parent = nullptr);
  void setState(const ConsoleState& state);
  // Whether the real joints show their commanded values (a column shown when the dock is
  // wide enough).
  bool showsCommanded() const;
  // Thresholds of the singularity indicator on sigma_min (amber below, red below).
  double sigmaAmber = 0.05, sigmaRed = 0.01;

 protected:
  void resizeEvent(QResizeEvent* e) override;

 private:
  std::shared_ptr<const Manipulator> manip_;
  QTableWidget* virtual_ = nullptr;
  QTableWidget* real_ = nullptr;
  QLabel* pose_ = nullptr;
  QLabel* singular_ = nullptr;
  QLabel* clearance_ = nullptr;
  QLabel* discrepancy_ = nullptr;
  QLabel* loop_ = nullptr;
  double lastUpdate_ = -1.0;
  int commandedWidth_ = 0;
};

}  // namespace vgt::gui
