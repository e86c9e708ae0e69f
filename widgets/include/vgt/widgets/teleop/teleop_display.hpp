#pragma once
// The live display of a teleoperation device: per component, the raw deflection (grey), the
// unit rate commanded (green), and the part of the jog the task does not follow
// (ConsoleState::unfollowed, red, in in/s and deg/s), with the device's status and the
// enabling rule's state above. The operator sees why the tool does not move as the hand says:
// inside the deadband, locked out, waiting for neutral, or not followed by the task.

#include "vgt/widgets/teleop/teleop_jog.hpp"

#include <QWidget>

namespace vgt::gui {

class TeleopDisplay : public QWidget {
  Q_OBJECT
 public:
  explicit TeleopDisplay(QWidget* parent = nullptr);
  QSize sizeHint() const override { return {300, 230}; }
  const TeleopSample& sample() const { return sample_; }
  // One line for the operator: the device's status and the enabling rule's state.
  static QString headline(const TeleopSample& s);

 public slots:
  void setSample(const vgt::gui::TeleopSample& s);

 protected:
  void paintEvent(QPaintEvent* e) override;

 private:
  TeleopSample sample_;
};

}  // namespace vgt::gui
