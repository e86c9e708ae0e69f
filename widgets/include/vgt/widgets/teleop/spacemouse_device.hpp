#pragma once
// A SpaceMouse (or any 6-dof device spacenavd drives) through libspnav's AF_UNIX connection
// to the spacenavd daemon. The console follows the daemon's socket with a QSocketNotifier on
// spnav_fd(): events are read as they arrive on the UI thread, with no polling thread.
//
// Deflection is spacenavd's axes (x, y, z, rx, ry, rz) over kFullScale; buttons are the
// daemon's button numbers (the default enabling control is button 0). The daemon socket is
// where libspnav looks for it: $SPNAV_SOCKET, the "socket" line of /etc/spnavrc, else
// /var/run/spnav.sock.
//
// libspnav keeps one connection per process, so there is one SpaceMouseDevice at a time.
// Losing the daemon (its socket closes) or the device (spacenavd reports it removed) makes
// the reading not live, which ends a running jog; the device reconnects by itself, at most
// every kReconnectMs, and then has to be back at neutral before it moves anything.

#include "vgt/widgets/teleop/input_device.hpp"

#include <QElapsedTimer>
#include <QSocketNotifier>

#include <memory>

namespace vgt::gui {

struct SpnavApi;  // widgets/src/teleop/spnav_api.hpp

class SpaceMouseDevice final : public InputDevice {
  Q_OBJECT
 public:
  // Counts at full deflection: the SpaceNavigator and SpaceMouse Compact report about
  // ±350 through spacenavd at its default sensitivity.
  static constexpr double kFullScale = 350.0;
  static constexpr int kReconnectMs = 2000;
  static constexpr int kDefaultEnablingButton = 0;

  explicit SpaceMouseDevice(QObject* parent = nullptr);
  ~SpaceMouseDevice() override;
  SpaceMouseDevice(const SpaceMouseDevice&) = delete;
  SpaceMouseDevice& operator=(const SpaceMouseDevice&) = delete;

  DeviceReading read() override;
  QString kind() const override { return QStringLiteral("spacemouse"); }
  bool connected() const { return connected_; }
  // The protocol spacenavd answered with (0: the old one, 1: the one with requests).
  int protocol() const { return protocol_; }

 private:
  bool open();
  void drain();
  void lose(const QString& why);
  void setStatus(const QString& s);

  std::unique_ptr<QSocketNotifier> notifier_;
  std::unique_ptr<SpnavApi> spnav_;  // empty: libspnav could not be loaded
  bool connected_ = false;
  bool devicePresent_ = false;
  int protocol_ = -1;
  Twist deflection_ = Twist::Zero();
  std::uint32_t buttons_ = 0;
  QString status_;
  QElapsedTimer sinceAttempt_;
};

}  // namespace vgt::gui
