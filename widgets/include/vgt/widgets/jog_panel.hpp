#pragma once
// The jog dock, a thin view: hold-to-run jog buttons and keys that become ConsoleCommands
// jogs while the input is live; it keeps no machine state beyond the hold in progress.

#include "vgt/manipulator.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/hold_guard.hpp"
#include "vgt/widgets/jog_increment.hpp"

#include <QTimer>
#include <QWidget>

#include <functional>
#include <memory>

class QLabel;
class QTabWidget;
class QToolButton;

namespace vgt::gui {

// The jog dock: Cartesian, virtual-joint and real-actuator tabs of hold-to-move buttons, and
// keyboard jogging while the deadman key is held. A held jog is re-sent only while its
// HoldGuard finds the input live; when it is not, the jog stops and the event log says why.
class JogPanel : public QWidget {
  Q_OBJECT
 public:
  JogPanel(std::shared_ptr<const Manipulator> manipulator, ConsoleCommands* commands,
           QWidget* parent = nullptr);
  ~JogPanel() override;

  void setState(const ConsoleState& state);
  void setIncrement(JogIncrement inc) { increment_ = inc; }
  JogIncrement increment() const { return increment_; }
  // Re-send the held command if its input is still live, else stop it (the timer calls it
  // HoldGuard::refreshIntervalMs; tests call it in virtual time).
  void tick();
  bool holding() const { return static_cast<bool>(held_); }
  bool deadmanDown() const { return deadmanDown_; }
  HoldGuard& holdGuard() { return guard_; }
  // Key that must be held for keyboard jogging (the deadman).
  static constexpr int kDeadmanKey = Qt::Key_Space;
  QToolButton* cartesianButton(int component, int sign) const;

 protected:
  bool eventFilter(QObject* o, QEvent* e) override;

 private:
  void begin(std::function<void()> send, QWidget* source, HoldGuard::Input input);
  void end();
  // The input stopped being live: stop, and Space must be pressed again.
  void lose(const QString& why);
  void beginCartesian(int component, int sign, QWidget* source, HoldGuard::Input input);
  QWidget* buildCartesianTab();
  QWidget* buildJointTab(bool real);

  std::shared_ptr<const Manipulator> manip_;
  ConsoleCommands* commands_;
  JogIncrement increment_;
  std::function<void()> held_;
  QTimer refresh_;
  HoldGuard guard_;
  bool deadmanDown_ = false;  // Space pressed in this window and not released or lost since
  int keyComponent_ = -1;     // the Cartesian component the keys jog, -1 if none
  int keySign_ = 0;
  QToolButton* cart_[6][2] = {};
  QLabel* unfollowed_ = nullptr;
  QLabel* hint_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  unsigned taskMask_ = 0x3F;
  ControlFrame::Kind frameKind_ = ControlFrame::Kind::Base;
};

}  // namespace vgt::gui
