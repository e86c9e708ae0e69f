#include "vgt/widgets/teleop/spacemouse_device.hpp"

#include "spnav_api.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

namespace vgt::gui {

SpaceMouseDevice::SpaceMouseDevice(QObject* parent) : InputDevice(parent) {
  QString why;
  auto api = std::make_unique<SpnavApi>();
  if (loadSpnavApi(*api, why)) spnav_ = std::move(api);
  if (!spnav_) {
    setStatus(tr("SpaceMouse input unavailable: libspnav not loaded (%1)").arg(why));
    return;
  }
  open();
}

SpaceMouseDevice::~SpaceMouseDevice() {
  notifier_.reset();
  if (connected_) spnav_->close();
}

void SpaceMouseDevice::setStatus(const QString& s) {
  if (s == status_) return;
  status_ = s;
  emit statusChanged(status_);
}

bool SpaceMouseDevice::open() {
  sinceAttempt_.start();
  if (spnav_->open() == -1) {
    setStatus(tr("spacenavd is not running (no SpaceMouse input)"));
    return false;
  }
  connected_ = true;
  devicePresent_ = true;  // spacenavd says so with a removal event when it is not
  protocol_ = spnav_->protocol();
  deflection_.setZero();
  buttons_ = 0;
  notifier_ = std::make_unique<QSocketNotifier>(spnav_->fd(), QSocketNotifier::Read);
  connect(notifier_.get(), &QSocketNotifier::activated, this, &SpaceMouseDevice::drain);
  setStatus(tr("SpaceMouse (spacenavd)"));
  return true;
}

void SpaceMouseDevice::lose(const QString& why) {
  notifier_.reset();
  spnav_->close();
  connected_ = false;
  deflection_.setZero();
  buttons_ = 0;
  sinceAttempt_.start();
  setStatus(why);
}

void SpaceMouseDevice::drain() {
  spnav_event ev{};
  while (connected_ && spnav_->pollEvent(&ev) != 0) {
    switch (ev.type) {
      case SPNAV_EVENT_MOTION: {
        const int v[6] = {ev.motion.x,  ev.motion.y,  ev.motion.z,
                          ev.motion.rx, ev.motion.ry, ev.motion.rz};
        for (int i = 0; i < 6; ++i) deflection_[i] = std::clamp(v[i] / kFullScale, -1.0, 1.0);
        break;
      }
      case SPNAV_EVENT_BUTTON:
        if (ev.button.bnum >= 0 && ev.button.bnum < 32) {
          const std::uint32_t bit = 1U << ev.button.bnum;
          buttons_ = ev.button.press ? (buttons_ | bit) : (buttons_ & ~bit);
        }
        break;
      // spacenavd sends device events to protocol-1 clients by default; one of protocol 0
      // does not, and then only the daemon's exit is seen.
      case SPNAV_EVENT_DEV:
        devicePresent_ = ev.dev.op == SPNAV_DEV_ADD;
        deflection_.setZero();
        buttons_ = 0;
        setStatus(devicePresent_ ? tr("SpaceMouse (spacenavd)")
                                 : tr("SpaceMouse removed (spacenavd reports no device)"));
        break;
      default:
        break;
    }
  }
  if (!connected_) return;
  // libspnav reports a closed connection as "no event"; a readable socket with nothing to
  // read is the daemon gone.
  char c = 0;
  const ssize_t n = ::recv(spnav_->fd(), &c, 1, MSG_PEEK | MSG_DONTWAIT);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR))
    lose(tr("spacenavd went away (no SpaceMouse input)"));
}

DeviceReading SpaceMouseDevice::read() {
  // Reconnecting from the refresh timer, not a thread: a connect to an AF_UNIX socket does
  // not wait, and libspnav's protocol handshake waits for at most 300 ms, once per attempt.
  if (spnav_ && !connected_ && sinceAttempt_.elapsed() >= kReconnectMs) open();
  DeviceReading r;
  r.live = connected_ && devicePresent_;
  r.deflection = r.live ? deflection_ : Twist::Zero();
  r.buttons = r.live ? buttons_ : 0;
  r.status = status_;
  return r;
}

}  // namespace vgt::gui
