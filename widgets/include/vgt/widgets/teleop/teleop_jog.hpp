#pragma once
// Cartesian jogs from a 6-axis input device, hold-to-run like the jog buttons: on each
// refresh (three times within the runtime's deadman timeout, HoldGuard::refreshIntervalMs)
// it reads the device, the enabling control and the window's focus, lets the enabling rule
// (vgt::teleop::EnablingGate) decide, and sends the shaped unit twist through
// ConsoleCommands::jogCartesian, in the jog frame {F} the console has chosen. The runtime
// scales it by the maximum rates and the speed override, and stops on its own when the
// re-sends stop.

#include "vgt/teleop/enabling_gate.hpp"
#include "vgt/teleop/shaping.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/teleop/input_device.hpp"

#include <QObject>
#include <QPointer>
#include <QTimer>
#include <QWidget>

namespace vgt::gui {

enum class EnablingControl {
  DeviceButton,  // TeleopSettings::enablingButton of the device
  SpaceKey,      // Space, held in the console's window
};

struct TeleopSettings {
  teleop::ShapingSettings shaping;
  EnablingControl enabling = EnablingControl::DeviceButton;
  int enablingButton = 0;  // bit of DeviceReading::buttons
};

// What the live display shows: the hand, what was sent, what the task does not follow.
struct TeleopSample {
  Twist raw = Twist::Zero();         // the device's deflection
  Twist commanded = Twist::Zero();   // the unit twist sent (zero when nothing is sent)
  Twist unfollowed = Twist::Zero();  // ConsoleState::unfollowed
  bool enabling = false;
  bool live = false;
  teleop::GateState gate = teleop::GateState::Idle;
  QString status;
};

class TeleopJog : public QObject {
  Q_OBJECT
 public:
  // `window`: the console's window, whose focus the jog needs. The device stays owned by
  // the caller (or by its QObject parent).
  TeleopJog(InputDevice* device, ConsoleCommands* commands, QWidget* window,
            QObject* parent = nullptr);
  ~TeleopJog() override;

  void setSettings(const TeleopSettings& s);
  const TeleopSettings& settings() const { return settings_; }
  InputDevice* device() const { return device_; }
  // Refresh on the timer (the console); tests call tick() in virtual time instead.
  void start();
  void tick();
  const TeleopSample& sample() const { return sample_; }

 public slots:
  // The console's state: its deadman timeout, and the changes of mode after which the device
  // must be back at neutral before it moves anything (enabled, reset, fault, disabled).
  void setState(const vgt::gui::ConsoleState& s);

 signals:
  void sampled(const vgt::gui::TeleopSample& s);

 protected:
  bool eventFilter(QObject* o, QEvent* e) override;

 private:
  void send(const teleop::GateAction& a);
  bool focused() const;

  QPointer<InputDevice> device_;
  ConsoleCommands* commands_;
  QPointer<QWidget> window_;
  TeleopSettings settings_;
  teleop::EnablingGate gate_;
  TeleopSample sample_;
  QTimer timer_;
  bool spaceDown_ = false;
  bool movable_ = false;  // the console's mode lets it move (sendsCommands)
  bool haveState_ = false;
};

}  // namespace vgt::gui
