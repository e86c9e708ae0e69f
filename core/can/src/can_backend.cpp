#include "vgt/can/can_backend.hpp"

#include "can_master_driver.hpp"
#include "master_text.hpp"
#include "vgt/can/bus_load.hpp"
#include "vgt/can/bus_thread.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/can/master_io.hpp"

#include <cmath>
#include <future>
#include <limits>
#include <mutex>
#include <thread>

namespace vgt::can {

using Clock = std::chrono::steady_clock;

using detail::fixed;

CanBackend::CanBackend(CanConfig config)
    : config_(std::move(config)), io_(std::make_unique<SharedIo>()) {
  io_->measured = JointVector::Zero(static_cast<Eigen::Index>(config_.axes.size()));
  int joints = 0;
  for (const auto& a : config_.axes) joints = std::max(joints, a.jointIndex + 1);
  io_->recoveryPermitted.assign(static_cast<std::size_t>(joints), 0);
  io_->recoveryLo.assign(static_cast<std::size_t>(joints), 0.0);
  io_->recoveryHi.assign(static_cast<std::size_t>(joints), 0.0);
  for (const auto& a : config_.axes) {
    io_->recoveryLo[static_cast<std::size_t>(a.jointIndex)] = a.minPosition;
    io_->recoveryHi[static_cast<std::size_t>(a.jointIndex)] = a.maxPosition;
  }
}

CanBackend::~CanBackend() {
  disconnect();
}

Result<> CanBackend::connect() {
  std::lock_guard life(lifecycle_);
  if (thread_) {
    return fail("already connected");
  }
  if (config_.axes.empty()) {
    return fail("the CAN configuration has no drives");
  }
  // A command line may override the section's rate: the same range as the section's.
  if (!(config_.controlRateHz >= 10.0 && config_.controlRateHz <= 1000.0)) {
    return fail("control rate " + fixed(config_.controlRateHz, 1) + " Hz is outside [10, 1000] Hz");
  }
  const BusLoad load = busLoad(static_cast<int>(config_.axes.size()), config_.controlRateHz,
                               config_.bitrate, config_.heartbeatProducerMs);
  // virtualcan has no bitrate; on a real bus a load over 100 % cannot work at all.
  if (config_.plugin != "virtualcan" && load.load > 1.0) {
    return fail("bus load " + fixed(100.0 * load.load, 0) + " % at " +
                fixed(config_.controlRateHz, 0) + " Hz and " + std::to_string(config_.bitrate) +
                " bit/s; this bitrate allows at most " + fixed(load.maxRateHz, 0) + " Hz");
  }
  thread_ = std::make_unique<BusThread>("vgt-can-bus");
  // Best effort: without the privilege the bus still runs, with ordinary scheduling.
  if (config_.realtimePriority > 0) thread_->setRealtimePriority(config_.realtimePriority);
  master_ = new CanMaster(config_, *thread_, *io_);
  Result<> opened;
  thread_->call([&] { opened = master_->open(); });
  if (!opened) {
    CanMaster* m = master_;
    thread_->call([m] { delete m; });
    master_ = nullptr;
    thread_.reset();
    return fail(opened.error());
  }
  return {};
}

void CanBackend::disconnect() {
  std::lock_guard life(lifecycle_);
  if (!thread_) return;
  CanMaster* m = master_;
  thread_->call([m] {
    m->close();
    delete m;
  });
  master_ = nullptr;
  thread_.reset();
}

bool CanBackend::readMeasured(JointVector& measured, BackendStatus& status) {
  std::lock_guard lock(io_->m);
  status = io_->status;
  if (!io_->haveMeasured) return false;
  measured = io_->measured;
  return true;
}

void CanBackend::writeCommand(const JointVector& commanded) {
  // Checked here, on the control thread, so that a bad value never reaches the bus thread.
  // The bus thread checks again (the target guard) before anything is sent.
  std::string why;
  int joint = -1;
  std::lock_guard lock(io_->m);
  if (commanded.size() != static_cast<Eigen::Index>(config_.axes.size())) {
    why = "command has " + std::to_string(commanded.size()) + " joints, the bus has " +
          std::to_string(config_.axes.size()) + " drives; refused";
  } else {
    for (const auto& a : config_.axes) {
      const double v = commanded[a.jointIndex];
      const double eps = 1e-9;
      // Under a recovery permission the master publishes the wider, shrinking range.
      const auto j = static_cast<std::size_t>(a.jointIndex);
      const double lo = std::min(a.minPosition, io_->recoveryLo[j]),
                   hi = std::max(a.maxPosition, io_->recoveryHi[j]);
      if (!std::isfinite(v) || v < lo - eps || v > hi + eps) {
        const auto show = [&](double x) {
          return fixed(a.angle ? radToDeg(x) : x, 3) + (a.angle ? " deg" : " in");
        };
        why = "command " + a.joint + " = " +
              (std::isfinite(v) ? show(v) : std::string("not a number")) +
              " is outside its limits [" + show(lo) + ", " + show(hi) +
              "]; refused, every axis holds";
        joint = a.jointIndex;
        break;
      }
    }
  }
  if (!why.empty()) {
    if (!io_->refused) {
      io_->refused = true;
      io_->refusedJoint = joint;
      io_->refusedMessage = why;
    }
    io_->commandNew = false;
    return;
  }
  io_->command = commanded;
  io_->commandNew = true;
}

void CanBackend::quickStop() {
  // An atomic flag in the shared buffer: no master pointer to race with connect/disconnect.
  io_->quickStopRequested = true;
}

Result<> CanBackend::permitRecovery(int joint) {
  const AxisConfig* axis = nullptr;
  for (const auto& a : config_.axes)
    if (a.jointIndex == joint) axis = &a;
  if (!axis) {
    return fail("no drive moves real joint " + std::to_string(joint));
  }
  std::lock_guard lock(io_->m);
  if (io_->status.state == BackendState::Ready) {
    return fail(
        "a recovery is permitted only before the drives are enabled (connect or fault reset)");
  }
  io_->recoveryPermitted[static_cast<std::size_t>(joint)] = 1;
  return {};
}

Result<> CanBackend::resetFault() {
  std::lock_guard life(lifecycle_);
  if (!master_) {
    return fail("not connected");
  }
  {
    std::lock_guard lock(io_->m);
    if (io_->status.state == BackendState::Disconnected) {
      return fail("not connected");
    }
  }
  {
    // Seen at once by the caller; the bus thread takes over within microseconds and latches
    // again if the cause persists.
    std::lock_guard lock(io_->m);
    if (io_->status.state != BackendState::Fault) return {};  // nothing to reset
    // A quick stop asked for this fault is done: the latch holds every axis. Left pending (a
    // fault while configuring, before any SYNC tick took it), it would fault the new sequence.
    io_->quickStopRequested = false;
    io_->status.state = BackendState::Connecting;
    io_->status.fault = BackendFault::None;
    io_->status.faultJoint = -1;
    io_->status.faultPosition = std::numeric_limits<double>::quiet_NaN();
    io_->status.message.clear();
  }
  CanMaster* m = master_;
  thread_->post([m] { m->reset(); });
  return {};
}

CanBackend::SdoResult CanBackend::sdoUpload(int node, std::uint16_t index, std::uint8_t sub) {
  return sdoDownload(node, index, sub, 0, -1);
}

CanBackend::SdoResult CanBackend::sdoDownload(int node, std::uint16_t index, std::uint8_t sub,
                                              std::uint32_t value, int size) {
  SdoResult r;
  const bool upload = size < 0;
  auto promise = std::make_shared<std::promise<SdoResult>>();
  auto future = promise->get_future();
  std::unique_lock life(lifecycle_);
  if (!master_) {
    r.error = "not connected";
    return r;
  }
  CanMaster* m = master_;
  thread_->post([m, promise, node, index, sub, value, size, upload] {
    m->sdo(node, upload, index, sub, value, upload ? 0 : size,
           [promise, index, sub, upload](bool ok, std::uint32_t v, std::uint32_t code) {
             SdoResult res;
             res.ok = ok;
             res.value = v;
             res.abortCode = code;
             if (!ok) {
               res.error = std::string(upload ? "SDO read of " : "SDO write of ") + hex(index, 4) +
                           ":" + hex(sub, 2).substr(2) +
                           (code == sdo::kAbortTimeout ? ": timed out"
                                                       : ": aborted " + sdo::abortText(code));
             }
             promise->set_value(res);
           });
  });
  life.unlock();  // waits below without the lock: no lock is held across bus I/O
  if (future.wait_for(std::chrono::milliseconds(config_.sdoTimeoutMs * 20 + 1000)) !=
      std::future_status::ready) {
    r.error = "SDO: no answer from the bus thread";
    return r;
  }
  try {
    return future.get();
  } catch (const std::future_error&) {
    r.error = "SDO: disconnected before the answer";
    return r;
  }
}

Result<> CanBackend::waitReady(int timeoutMs) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
  while (Clock::now() < deadline) {
    {
      std::lock_guard lock(io_->m);
      if (io_->status.state == BackendState::Ready) return {};
      if (io_->status.state == BackendState::Fault) return fail(io_->status.message);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return fail("not Ready within " + std::to_string(timeoutMs) + " ms");
}

std::chrono::steady_clock::time_point CanBackend::faultTime() const {
  std::lock_guard lock(io_->m);
  return io_->faultTime;
}

CanBackend::Stats CanBackend::stats() const {
  std::lock_guard lock(io_->m);
  return io_->stats;
}

}  // namespace vgt::can
