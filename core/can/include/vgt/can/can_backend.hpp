#pragma once
// vgt::Backend over a CANopen bus: one CiA 402 drive per real joint, cyclic synchronous
// position (mode 8) driven by a SYNC at the control rate (docs/can-interface.md).
//
// The bus I/O runs on its own Qt thread and event loop. The control thread only copies data
// in and out of a small buffer under a mutex that is never held across I/O.

#include "vgt/can/can_config.hpp"
#include "vgt/hardware/backend.hpp"
#include "vgt/result.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace vgt::can {

class CanMaster;
class BusThread;
struct SharedIo;

class CanBackend final : public Backend {
 public:
  explicit CanBackend(CanConfig config);
  ~CanBackend() override;

  std::string name() const override { return "can"; }
  // Creates the device and starts connecting; configuration (SDO), NMT start and the CiA 402
  // enable sequence follow on the bus thread. Ready once every drive is Operation enabled.
  Result<> connect() override;
  void disconnect() override;
  bool readMeasured(JointVector& measured, BackendStatus& status) override;
  // Refuses (and latches a fault) on a non-finite value or one outside the joint's limits:
  // the refused command is never sent, the drives hold.
  void writeCommand(const JointVector& commanded) override;
  // Latches a quick stop (reported as a fault with the reason "quick stop requested"): every
  // drive gets the CiA 402 quick stop command and holds until resetFault().
  void quickStop() override;
  // Fault reset of the drives, then the enable sequence again. Until fresh, consistent feedback
  // of that sequence is in, the drives hold the last commanded target; then the target is the
  // measured position if it lies inside the limits. Returns at once; Connecting until Ready.
  Result<> resetFault() override;

  // The recovery permission for real joint `joint`: the next connect or fault reset may enable
  // its drive although it is measured outside the joint's limits. Its targets then start at
  // the measured position and may only move back towards the range (they never move further
  // out, and the range they may take shrinks as they move in); commands outside the limits are
  // accepted for that joint only within that shrinking range. The permission ends by itself
  // once the joint is back inside its limits. Refused while Ready (docs/can-interface.md).
  Result<> permitRecovery(int joint) override;

  // --- Beyond vgt::Backend: tools, tests, diagnostics. Not for the control loop. ---
  const CanConfig& config() const { return config_; }

  struct SdoResult {
    bool ok = false;
    std::uint32_t value = 0;
    std::uint32_t abortCode = 0;  // the server's abort code, or 0x05040000 on a timeout
    std::string error;
  };
  // Expedited SDO from any thread but the bus thread; waits for the answer or the timeout.
  SdoResult sdoUpload(int node, std::uint16_t index, std::uint8_t sub);
  SdoResult sdoDownload(int node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                        int size);

  // Waits until Ready, or fails with the fault's message or the timeout.
  Result<> waitReady(int timeoutMs);
  // When the latched fault was detected (steady clock), for measuring detection latency.
  std::chrono::steady_clock::time_point faultTime() const;

  struct Stats {
    std::uint64_t syncs = 0, rpdos = 0, tpdos = 0, emcys = 0;
    std::uint64_t lateTicks = 0;  // SYNC ticks more than two periods after the previous one
    double maxSyncGapMs = 0.0;    // longest time between two SYNCs
  };
  Stats stats() const;

 private:
  CanConfig config_;
  std::unique_ptr<SharedIo> io_;
  std::unique_ptr<BusThread> thread_;
  CanMaster* master_ = nullptr;  // lives on thread_
  // Guards thread_ and master_ against connect/disconnect from another thread. Held only to
  // post work to the bus thread or to start and end it, never while waiting for an answer.
  std::mutex lifecycle_;
};

// What a command line may change in the hardware.can section; empty or 0 keeps the section's.
struct CanOverrides {
  std::string plugin, interface;
  int bitrate = 0;             // bit/s, for the bus-load check (not written to the device)
  double controlRateHz = 0.0;  // the SYNC rate: the runtime's control rate
};

// For `--backend can`: the CAN configuration of `description` (a built-in name or a file, as
// given to vgt::loadManipulator, whose result is `m`), with the overrides of the command line.
// Fails, with the reason, on a bad hardware.can section.
Result<std::unique_ptr<CanBackend>> makeCanBackend(const Manipulator& m,
                                                   const std::string& description,
                                                   const CanOverrides& overrides);
// The same with only the plugin and the interface overridden.
Result<std::unique_ptr<CanBackend>> makeCanBackend(const Manipulator& m,
                                                   const std::string& description,
                                                   const std::string& plugin,
                                                   const std::string& interface);

// Registers "can" with vgt::registerBackend (vgt/runtime/backend_registry.hpp). The core
// cannot do it itself, because it does not depend on Qt; programs that offer `--backend can`
// call this once at startup. Uses BackendOptions::configDescription, the parameters "plugin",
// "interface" and "bitrate" (absent keeps the config's), and period: the SYNC runs at the runtime's
// control rate, whatever the section's control_rate_hz says, since a SYNC slower or faster
// than the loop would drop or repeat set-points.
void registerCanBackend();

}  // namespace vgt::can
