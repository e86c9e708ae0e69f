#pragma once
// An independent listener and an attacker on the tests' virtualcan bus: two QCanBusDevices of
// their own, on a thread of their own. The listener records every frame it sees on the bus
// (the master's, the drives', the attacker's); the attacker sends what a test tells it to,
// at once or as a reaction to a frame the listener has just seen (e.g. right after each SYNC).

#include <QByteArray>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

class QCanBusDevice;

namespace vgt::can {
class BusThread;
struct AxisConfig;
struct CanConfig;
}  // namespace vgt::can

namespace vgt::can::test {

struct TapFrame {
  std::uint32_t id = 0;
  QByteArray payload;
  std::chrono::steady_clock::time_point time;
};

class BusTap {
 public:
  // Frames to send in reaction to `seen`; called on the tap's thread for every frame.
  using Reaction = std::function<void(const TapFrame& seen, std::vector<TapFrame>& send)>;

  explicit BusTap(const std::string& interface);
  ~BusTap();
  BusTap(const BusTap&) = delete;
  BusTap& operator=(const BusTap&) = delete;

  bool start(std::string* error);
  std::vector<TapFrame> frames() const;
  void setReaction(Reaction r);
  void clearReaction() { setReaction({}); }
  void send(std::vector<TapFrame> frames);
  // The number of frames the attacker has sent.
  std::uint64_t sent() const;

 private:
  std::string interface_;
  std::unique_ptr<BusThread> thread_;
  QCanBusDevice* listener_ = nullptr;
  QCanBusDevice* attacker_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<TapFrame> frames_;
  Reaction reaction_;
  std::uint64_t sent_ = 0;
};

// A position as the drive's encoder reports it: offset + direction * counts / counts_per_unit.
std::int32_t countsOf(const AxisConfig& axis, double position);
TapFrame tpdo1(int node, std::uint16_t statusword, std::int32_t counts);
TapFrame heartbeat(int node, std::uint8_t state);

// Every RPDO1 target of the configured nodes among `frames`, decoded with the axis's scaling
// (offset + direction * counts / counts_per_unit), checked against the joint's limits. Empty if
// every target is inside; else the first violation, described.
std::string firstTargetOutsideLimits(const std::vector<TapFrame>& frames, const CanConfig& config);
// RPDO1 targets of `node`, in core units, in bus order.
std::vector<double> targetsOf(const std::vector<TapFrame>& frames, const CanConfig& config,
                              int node);

}  // namespace vgt::can::test
