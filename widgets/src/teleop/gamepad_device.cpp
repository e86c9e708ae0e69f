#include "vgt/widgets/teleop/gamepad_device.hpp"

#include "sdl_api.hpp"

#include <algorithm>

namespace vgt::gui {

const int GamepadDevice::kDefaultEnablingButton = SDL_CONTROLLER_BUTTON_RIGHTSHOULDER;

namespace {

double axis(const SdlApi& sdl, SDL_GameController* pad, SDL_GameControllerAxis a) {
  return std::clamp(sdl.gameControllerGetAxis(pad, a) / 32767.0, -1.0, 1.0);
}

bool button(const SdlApi& sdl, SDL_GameController* pad, SDL_GameControllerButton b) {
  return sdl.gameControllerGetButton(pad, b) != 0;
}

}  // namespace

struct GamepadDevice::Pad {
  Pad(const SdlApi& s, SDL_GameController* c) : sdl(s), pad(c) {}
  ~Pad() { sdl.gameControllerClose(pad); }
  Pad(const Pad&) = delete;
  Pad& operator=(const Pad&) = delete;
  const SdlApi& sdl;
  SDL_GameController* pad;
};

GamepadDevice::GamepadDevice(QObject* parent) : InputDevice(parent) {
  QString why;
  auto api = std::make_unique<SdlApi>();
  if (loadSdlApi(*api, why)) sdl_ = std::move(api);
  if (!sdl_) {
    status_ = tr("gamepad input unavailable: SDL2 not loaded (%1)").arg(why);
    return;
  }
  // SDL must not take SIGINT/SIGTERM from the console, and it runs no video here.
  sdl_->setHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  sdl_->setHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  started_ = sdl_->initSubSystem(SDL_INIT_GAMECONTROLLER) == 0;
  if (!started_) {
    status_ = tr("gamepad input unavailable: %1").arg(QString::fromUtf8(sdl_->getError()));
    return;
  }
  // The state is read by polling; queued events would only pile up unread.
  sdl_->gameControllerEventState(SDL_IGNORE);
  sdl_->joystickEventState(SDL_IGNORE);
  status_ = tr("no gamepad connected");
}

GamepadDevice::~GamepadDevice() {
  pad_.reset();
  if (started_) sdl_->quitSubSystem(SDL_INIT_GAMECONTROLLER);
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
  const SdlApi& sdl = *sdl_;
  sdl.gameControllerUpdate();
  if (pad_ && !sdl.gameControllerGetAttached(pad_->pad)) close(tr("gamepad disconnected"));
  if (!pad_) {
    for (int i = 0; i < sdl.numJoysticks() && !pad_; ++i)
      if (sdl.isGameController(i))
        if (SDL_GameController* c = sdl.gameControllerOpen(i)) pad_ = std::make_unique<Pad>(sdl, c);
    if (!pad_) {
      r.status = status_;
      return r;
    }
    status_ = QString::fromUtf8(sdl.gameControllerName(pad_->pad));
    emit statusChanged(status_);
  }
  SDL_GameController* pad = pad_->pad;
  Twist& d = r.deflection;
  d[0] = axis(sdl, pad, SDL_CONTROLLER_AXIS_LEFTX);
  d[1] = -axis(sdl, pad, SDL_CONTROLLER_AXIS_LEFTY);  // SDL's y grows downwards
  d[2] = axis(sdl, pad, SDL_CONTROLLER_AXIS_TRIGGERRIGHT) -
         axis(sdl, pad, SDL_CONTROLLER_AXIS_TRIGGERLEFT);
  d[3] = -axis(sdl, pad, SDL_CONTROLLER_AXIS_RIGHTY);
  d[4] = axis(sdl, pad, SDL_CONTROLLER_AXIS_RIGHTX);
  d[5] = (button(sdl, pad, SDL_CONTROLLER_BUTTON_DPAD_RIGHT) ? 1.0 : 0.0) -
         (button(sdl, pad, SDL_CONTROLLER_BUTTON_DPAD_LEFT) ? 1.0 : 0.0);
  for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX; ++b)
    if (button(sdl, pad, static_cast<SDL_GameControllerButton>(b))) r.buttons |= 1U << b;
  r.live = true;
  r.status = status_;
  return r;
}

}  // namespace vgt::gui
