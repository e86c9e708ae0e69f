#pragma once
// A gamepad through SDL2's GameController API, which maps any known pad to the same sticks,
// triggers and buttons. The default mapping (docs/user-guide.md, "Teleoperation input"):
//
//   x  left stick, right = +x        rx  right stick, up = +rx
//   y  left stick, up = +y           ry  right stick, right = +ry
//   z  right trigger − left trigger  rz  D-pad, right = +rz, left = −rz
//
// Buttons are reported by their SDL_GameControllerButton number; the default enabling
// control is the right shoulder button (kDefaultEnablingButton).

#include "vgt/widgets/teleop/input_device.hpp"

#include <memory>

namespace vgt::gui {

struct SdlApi;  // widgets/src/teleop/sdl_api.hpp

class GamepadDevice final : public InputDevice {
  Q_OBJECT
 public:
  static const int kDefaultEnablingButton;  // SDL_CONTROLLER_BUTTON_RIGHTSHOULDER

  explicit GamepadDevice(QObject* parent = nullptr);
  ~GamepadDevice() override;
  GamepadDevice(const GamepadDevice&) = delete;
  GamepadDevice& operator=(const GamepadDevice&) = delete;

  DeviceReading read() override;
  QString kind() const override { return QStringLiteral("gamepad"); }
  // SDL's game controller subsystem started (else read() says why, and is never live).
  bool started() const { return started_; }

 private:
  struct Pad;  // the open SDL_GameController, kept out of this header
  void close(const QString& why);

  std::unique_ptr<SdlApi> sdl_;  // empty: SDL2 could not be loaded
  bool started_ = false;
  std::unique_ptr<Pad> pad_;
  QString status_;
};

}  // namespace vgt::gui
