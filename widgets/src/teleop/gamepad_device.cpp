#include "vgt/widgets/teleop/gamepad_device.hpp"

#include <SDL.h>

#include <algorithm>

namespace vgt::gui {

const int GamepadDevice::kDefaultEnablingButton = SDL_CONTROLLER_BUTTON_RIGHTSHOULDER;

namespace {

double axis(SDL_GameController* pad, SDL_GameControllerAxis a) {
  return std::clamp(SDL_GameControllerGetAxis(pad, a) / 32767.0, -1.0, 1.0);
}

bool button(SDL_GameController* pad, SDL_GameControllerButton b) {
  return SDL_GameControllerGetButton(pad, b) != 0;
}

}  // namespace

struct GamepadDevice::Pad {
  explicit Pad(SDL_GameController* c) : pad(c) {}
  ~Pad() { SDL_GameControllerClose(pad); }
  Pad(const Pad&) = delete;
  Pad& operator=(const Pad&) = delete;
  SDL_GameController* pad;
};

GamepadDevice::GamepadDevice(QObject* parent) : InputDevice(parent) {
  // SDL must not take SIGINT/SIGTERM from the console, and it runs no video here.
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  started_ = SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) == 0;
  if (!started_) {
    status_ = tr("gamepad input unavailable: %1").arg(QString::fromUtf8(SDL_GetError()));
    return;
  }
  // The state is read by polling; queued events would only pile up unread.
  SDL_GameControllerEventState(SDL_IGNORE);
  SDL_JoystickEventState(SDL_IGNORE);
  status_ = tr("no gamepad connected");
}

GamepadDevice::~GamepadDevice() {
  pad_.reset();
  if (started_) SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
}

void GamepadDevice::close(const QString& why) {
  pad_.reset();
  status_ = why;
  emit statusChanged(status_);
}

DeviceReading GamepadDevice::read() {
  DeviceReading r;
  if (!started_) {
    r.status = status_;
    return r;
  }
  // SDL offers no file descriptor to wait on for joystick input (it reads evdev and udev
  // internally), so it is polled here, on the UI thread's jog refresh timer, which has to run
  // anyway to refresh the deadman: no extra thread, and a frozen UI stops the jog.
  SDL_GameControllerUpdate();
  if (pad_ && !SDL_GameControllerGetAttached(pad_->pad)) close(tr("gamepad disconnected"));
  if (!pad_) {
    for (int i = 0; i < SDL_NumJoysticks() && !pad_; ++i)
      if (SDL_IsGameController(i))
        if (SDL_GameController* c = SDL_GameControllerOpen(i)) pad_ = std::make_unique<Pad>(c);
    if (!pad_) {
      r.status = status_;
      return r;
    }
    status_ = QString::fromUtf8(SDL_GameControllerName(pad_->pad));
    emit statusChanged(status_);
  }
  SDL_GameController* pad = pad_->pad;
  Twist& d = r.deflection;
  d[0] = axis(pad, SDL_CONTROLLER_AXIS_LEFTX);
  d[1] = -axis(pad, SDL_CONTROLLER_AXIS_LEFTY);  // SDL's y grows downwards
  d[2] = axis(pad, SDL_CONTROLLER_AXIS_TRIGGERRIGHT) - axis(pad, SDL_CONTROLLER_AXIS_TRIGGERLEFT);
  d[3] = -axis(pad, SDL_CONTROLLER_AXIS_RIGHTY);
  d[4] = axis(pad, SDL_CONTROLLER_AXIS_RIGHTX);
  d[5] = (button(pad, SDL_CONTROLLER_BUTTON_DPAD_RIGHT) ? 1.0 : 0.0) -
         (button(pad, SDL_CONTROLLER_BUTTON_DPAD_LEFT) ? 1.0 : 0.0);
  for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX; ++b)
    if (button(pad, static_cast<SDL_GameControllerButton>(b))) r.buttons |= 1U << b;
  r.live = true;
  r.status = status_;
  return r;
}

}  // namespace vgt::gui
