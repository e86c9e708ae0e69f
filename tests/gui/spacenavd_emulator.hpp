#pragma once
// A stand-in for spacenavd on an AF_UNIX socket of the test's own, speaking the daemon's side
// of the protocol that libspnav 1.0 talks (spacenavd's proto_unix.c; libspnav's proto.h):
//  - the client connects and sends one int, REQ_TAG | REQ_CHANGE_PROTO | its highest protocol
//    version; a daemon of protocol 1 answers with REQ_TAG | REQ_CHANGE_PROTO | 1, an old one
//    answers nothing (libspnav waits 300 ms, then sends a float sensitivity and uses 0);
//  - events are packets of 8 int32: type (0 motion, 1 press, 2 release, 3 device), then for
//    motion x y z rx ry rz and the period in ms, for buttons the button number, for a device
//    event the operation (0 added, 1 removed), id, type and USB ids.
// libspnav finds the socket through $SPNAV_SOCKET, so the library under test is the real one,
// unmodified: only the path it connects to is the test's.

#include <QDir>
#include <QTemporaryDir>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <thread>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace vgt::gui::test {

class SpacenavdEmulator {
 public:
  static constexpr std::int32_t kReqTag = 0x7faa0000;
  static constexpr std::int32_t kReqChangeProto = 0x5500;

  // `protocol` 1: answer the handshake; 0: behave like a daemon that predates it.
  explicit SpacenavdEmulator(int protocol = 1) : protocol_(protocol) {
    path_ = dir_.filePath("spnav.sock").toStdString();
    listener_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    ok_ = listener_ >= 0 &&
          ::bind(listener_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
          ::listen(listener_, 1) == 0;
    // Accept and answer on a thread: libspnav's spnav_open() blocks the test's thread
    // waiting for the answer.
    if (ok_) server_ = std::thread([this] { serve(); });
  }
  ~SpacenavdEmulator() {
    if (listener_ >= 0) ::shutdown(listener_, SHUT_RDWR);  // wakes an accept nobody answered
    if (server_.joinable()) server_.join();
    closeClient();
    if (listener_ >= 0) ::close(listener_);
  }
  SpacenavdEmulator(const SpacenavdEmulator&) = delete;
  SpacenavdEmulator& operator=(const SpacenavdEmulator&) = delete;

  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  // After the client connected: wait for the handshake to be over; what the client asked.
  std::int32_t waitHandshake() {
    if (server_.joinable()) server_.join();
    return request_;
  }
  bool motion(int x, int y, int z, int rx, int ry, int rz) {
    return send({0, x, y, z, rx, ry, rz, 16});
  }
  bool button(int n, bool press) { return send({press ? 1 : 2, n, 0, 0, 0, 0, 0, 0}); }
  bool deviceRemoved() { return send({3, 1, 0, 0x200, 0x46d, 0xc626, 0, 0}); }
  // The daemon exits: its end of the connection closes.
  void closeClient() {
    if (client_ >= 0) ::close(client_);
    client_ = -1;
  }

 private:
  void serve() {
    client_ = ::accept(listener_, nullptr, nullptr);
    if (client_ < 0) return;
    std::int32_t req = 0;
    if (::read(client_, &req, sizeof req) != sizeof req) return;
    request_ = req;
    if (protocol_ >= 1) {
      const std::int32_t answer = kReqTag | kReqChangeProto | protocol_;
      (void)::write(client_, &answer, sizeof answer);
    } else {
      float sensitivity = 0;  // what libspnav sends after the 300 ms without an answer
      (void)::read(client_, &sensitivity, sizeof sensitivity);
    }
  }
  bool send(const std::array<std::int32_t, 8>& packet) {
    return client_ >= 0 && ::write(client_, packet.data(), sizeof packet) == sizeof packet;
  }

  int protocol_;
  QTemporaryDir dir_;
  std::string path_;
  int listener_ = -1;
  int client_ = -1;
  bool ok_ = false;
  std::int32_t request_ = 0;
  std::thread server_;
};

}  // namespace vgt::gui::test
