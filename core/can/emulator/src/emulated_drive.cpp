#include "emulated_drive.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace vgt::can::emulator {

namespace {

std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
  return (static_cast<std::uint32_t>(index) << 8) | sub;
}

}  // namespace

EmulatedDrive::EmulatedDrive(const AxisConfig& axis, double position, Send send)
    : axis_(&axis), id_(axis.nodeId), send_(std::move(send)) {
  // The actuator powers up on a whole count: what the encoder reads is where it is.
  ServoParameters sp;
  sp.rateLimit = axis.maxVelocity;
  sp.timeConstant = std::max(axis.timeConstant, 1e-4);
  // No quantization in the servo: the drive's encoder is the conversion to whole counts.
  servo_ = ActuatorServo(sp, axis.fromCounts(axis.measuredCounts(position)));
  resetApplication();
  resetCommunication();
}

// --- object dictionary ---------------------------------------------------------------------------

void EmulatedDrive::def(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size,
                        bool w, bool rx, bool tx) {
  od_[key(index, sub)] = OdEntry{v, size, w, rx, tx};
}

std::uint32_t EmulatedDrive::get(std::uint16_t index, std::uint8_t sub) const {
  auto it = od_.find(key(index, sub));
  return it == od_.end() ? 0 : it->second.value;
}

void EmulatedDrive::set(std::uint16_t index, std::uint8_t sub, std::uint32_t v) {
  auto it = od_.find(key(index, sub));
  if (it != od_.end()) it->second.value = v;
}

// CiA 301 "reset application": the manufacturer and device profile areas to defaults.
void EmulatedDrive::resetApplication() {
  const auto counts = static_cast<std::uint32_t>(axis_->measuredCounts(servo_.position()));
  def(od::kErrorCode, 0, 0, 2, false);
  def(od::kControlword, 0, 0, 2, true, true, false);
  def(od::kStatusword, 0, 0, 2, false, false, true);
  def(od::kQuickStopOption, 0, 2, 2, true);
  def(od::kModesOfOperation, 0, 0, 1, true, true, false);
  def(od::kModesDisplay, 0, 0, 1, false, false, true);
  def(od::kPositionActual, 0, counts, 4, false, false, true);
  def(od::kFollowingErrorWindow, 0,
      static_cast<std::uint32_t>(std::lround(axis_->followingError * axis_->countsPerUnit)), 4,
      true);
  def(od::kTargetPosition, 0, counts, 4, true, true, false);
  def(od::kInterpolationPeriod, 0, 2, 1, false);
  def(od::kInterpolationPeriod, 1, 4, 1, true);
  def(od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-3), 1, true);
  state_ = DriveState::SwitchOnDisabled;
  prevResetBit_ = false;
  updateStatusword();
}

// CiA 301 "reset communication": the communication area (0x1000-0x1FFF) to defaults.
void EmulatedDrive::resetCommunication() {
  def(od::kDeviceType, 0, od::kDeviceTypeServo402, 4, false);
  def(od::kErrorRegister, 0, 0, 1, false);
  def(od::kProducerHeartbeat, 0, 100, 2, true);
  def(od::kIdentity, 0, 1, 1, false);
  def(od::kIdentity, 1, 0x00000ABC, 4, false);
  def(od::kRpdo1Comm, 0, 2, 1, false);
  def(od::kRpdo1Comm, 1, cobRpdo1(id_), 4, true);
  def(od::kRpdo1Comm, 2, 255, 1, true);
  def(od::kRpdo1Map, 0, 2, 1, true);
  def(od::kRpdo1Map, 1, od::mapEntry(od::kControlword, 0, 16), 4, true);
  def(od::kRpdo1Map, 2, od::mapEntry(od::kTargetPosition, 0, 32), 4, true);
  def(od::kRpdo1Map, 3, 0, 4, true);
  def(od::kRpdo1Map, 4, 0, 4, true);
  def(od::kTpdo1Comm, 0, 2, 1, false);
  def(od::kTpdo1Comm, 1, cobTpdo1(id_), 4, true);
  def(od::kTpdo1Comm, 2, 1, 1, true);
  def(od::kTpdo1Map, 0, 2, 1, true);
  def(od::kTpdo1Map, 1, od::mapEntry(od::kStatusword, 0, 16), 4, true);
  def(od::kTpdo1Map, 2, od::mapEntry(od::kPositionActual, 0, 32), 4, true);
  def(od::kTpdo1Map, 3, 0, 4, true);
  def(od::kTpdo1Map, 4, 0, 4, true);
  haveLastSync_ = false;
  rpdoPending_ = false;
}

// --- NMT, heartbeat ------------------------------------------------------------------------------

void EmulatedDrive::boot(Clock::time_point now) {
  const std::uint8_t b = 0x00;
  send_(cobHeartbeat(id_), &b, 1);  // boot-up message
  nmt_ = NmtState::PreOperational;
  const auto hb = get(od::kProducerHeartbeat, 0);
  nextHeartbeat_ = hb ? now + std::chrono::milliseconds(hb) : kNever;
}

bool EmulatedDrive::heartbeatDue(Clock::time_point now) {
  if (nextHeartbeat_ > now) return false;
  const auto hb = get(od::kProducerHeartbeat, 0);
  nextHeartbeat_ = hb ? std::max(nextHeartbeat_ + std::chrono::milliseconds(hb), now) : kNever;
  return true;
}

void EmulatedDrive::onNmt(NmtCommand command, Clock::time_point now) {
  const NmtState before = nmt_;
  switch (command) {
    case NmtCommand::Start:
      nmt_ = NmtState::Operational;
      break;
    case NmtCommand::Stop:
      nmt_ = NmtState::Stopped;
      break;
    case NmtCommand::EnterPreOperational:
      nmt_ = NmtState::PreOperational;
      break;
    case NmtCommand::ResetNode:
      resetApplication();
      resetCommunication();
      boot(now);
      break;
    case NmtCommand::ResetCommunication:
      resetCommunication();
      boot(now);
      break;
  }
  // Losing NMT operational while enabled means losing the master: stop (CiA 402 0x6007).
  if (before == NmtState::Operational && nmt_ != NmtState::Operational && enabled()) loseMaster();
}

void EmulatedDrive::loseMaster() {
  state_ = DriveState::QuickStopActive;
  // An RPDO that waits for a SYNC from before the loss is stale: its "enable operation" would
  // take the drive straight back out of the quick stop (transition 16) towards an old target
  // when the bus returns.
  rpdoPending_ = false;
  updateStatusword();
}

void EmulatedDrive::superviseSync(Clock::time_point now) {
  // How long an enabled drive waits for the next SYNC before it stops by itself (CiA 402
  // 0x6007 abort connection option, "quick stop"), rather than hold a stale target.
  constexpr auto kSyncLossTimeout = std::chrono::milliseconds(100);
  if (enabled() && haveLastSync_ && now - lastSync_ > kSyncLossTimeout) loseMaster();
}

// --- SDO server ----------------------------------------------------------------------------------

void EmulatedDrive::onSdo(const std::uint8_t* d, int len) {
  const auto m = sdo::decode(d, len, false);
  if (!m) return;
  sdo::Frame reply{};
  switch (m->kind) {
    case sdo::Message::Kind::Abort:
      return;  // the client gave up; nothing is pending here
    case sdo::Message::Kind::UploadRequest: {
      const std::uint32_t code = check(m->index, m->sub);
      if (code) {
        reply = sdo::abort(m->index, m->sub, code);
      } else {
        const OdEntry& e = od_.at(key(m->index, m->sub));
        reply = sdo::uploadResponse(m->index, m->sub, e.value, e.size);
      }
      break;
    }
    case sdo::Message::Kind::DownloadRequest: {
      const std::uint32_t code = download(*m);
      reply = code ? sdo::abort(m->index, m->sub, code) : sdo::downloadResponse(m->index, m->sub);
      break;
    }
    default:
      reply = sdo::abort(m->index, m->sub, sdo::kAbortCommandSpecifier);  // segmented/block
      break;
  }
  send_(cobSdoTx(id_), reply.data(), 8);
}

std::uint32_t EmulatedDrive::check(std::uint16_t index, std::uint8_t sub) const {
  if (od_.count(key(index, sub))) return 0;
  for (const auto& [k, e] : od_)
    if ((k >> 8) == index) return sdo::kAbortNoSubindex;
  return sdo::kAbortNoObject;
}

std::uint32_t EmulatedDrive::download(const sdo::Message& m) {
  if (const std::uint32_t code = check(m.index, m.sub)) return code;
  OdEntry& e = od_.at(key(m.index, m.sub));
  if (!e.writable) return sdo::kAbortReadOnly;
  if (m.size != 0 && m.size != e.size) return sdo::kAbortLength;
  const std::uint32_t v = e.size == 4 ? m.value : (m.value & ((1u << (8 * e.size)) - 1));
  if (m.index == od::kModesOfOperation &&
      static_cast<std::int8_t>(v) != od::kModeCyclicSyncPosition && v != 0) {
    return sdo::kAbortValueRange;  // this drive does cyclic synchronous position only
  }
  const bool mapping = m.index == od::kRpdo1Map || m.index == od::kTpdo1Map;
  if (mapping && m.sub == 0) {
    if (const std::uint32_t code = checkMapping(m.index, v)) return code;
  } else if (mapping && get(m.index, 0) != 0) {
    return sdo::kAbortDeviceState;  // CiA 301: disable the mapping (sub 0 = 0) before changing it
  }
  e.value = v;
  if (m.index == od::kProducerHeartbeat)
    nextHeartbeat_ = v ? Clock::now() + std::chrono::milliseconds(v) : kNever;
  if (m.index == od::kControlword) onControlword();
  updateStatusword();
  return 0;
}

std::uint32_t EmulatedDrive::checkMapping(std::uint16_t mapIndex, std::uint32_t count) const {
  if (count > 4) return sdo::kAbortValueRange;
  const bool rx = mapIndex == od::kRpdo1Map;
  int bits = 0;
  for (std::uint32_t i = 1; i <= count; ++i) {
    const std::uint32_t e = get(mapIndex, static_cast<std::uint8_t>(i));
    auto it = od_.find(key(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8)));
    if (it == od_.end() || (rx ? !it->second.rxMappable : !it->second.txMappable))
      return sdo::kAbortCannotMap;
    if (static_cast<int>(e & 0xFF) != 8 * it->second.size) return sdo::kAbortCannotMap;
    bits += static_cast<int>(e & 0xFF);
  }
  return bits > 64 ? sdo::kAbortPdoLength : 0;
}

// --- PDOs ----------------------------------------------------------------------------------------

bool EmulatedDrive::onRpdo(std::uint32_t id, const std::uint8_t* d, int len) {
  const auto comm = get(od::kRpdo1Comm, 1);
  if (nmt_ != NmtState::Operational || (comm & od::kCobIdInvalid) || id != (comm & 0x7FF))
    return false;
  ++rpdos_;
  // A mapping holds at most 64 bits: bytes beyond the eighth are never read.
  rpdoLength_ = std::clamp(len, 0, 8);
  std::memcpy(rpdo_.data(), d, static_cast<std::size_t>(rpdoLength_));
  rpdoPending_ = true;
  if (get(od::kRpdo1Comm, 2) >= 254) applyRpdo();  // event-driven: applied at once
  return true;
}

void EmulatedDrive::applyRpdo() {
  rpdoPending_ = false;
  const auto count = get(od::kRpdo1Map, 0);
  int offset = 0;
  for (std::uint32_t i = 1; i <= count; ++i) {
    const std::uint32_t e = get(od::kRpdo1Map, static_cast<std::uint8_t>(i));
    const int bytes = static_cast<int>(e & 0xFF) / 8;
    if (offset + bytes > rpdoLength_) return;  // too short: not processed (CiA 301)
    set(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8),
        readLe(rpdo_.data() + offset, bytes));
    offset += bytes;
  }
  onControlword();
}

std::optional<EmulatedDrive::Tpdo> EmulatedDrive::onSync(Clock::time_point now) {
  ++syncs_;
  // 1. The servo moves over the interval that has just ended, towards the target it had.
  const std::int64_t nominalNs =
      static_cast<std::int64_t>(get(od::kInterpolationPeriod, 1)) * 1000000;
  std::int64_t dtNs =
      haveLastSync_ ? std::chrono::duration_cast<std::chrono::nanoseconds>(now - lastSync_).count()
                    : nominalNs;
  dtNs = std::clamp<std::int64_t>(dtNs, 0, 100000000);  // a long gap is not a reason to leap
  lastSync_ = now;
  haveLastSync_ = true;
  servo(dtNs, now);
  if (nmt_ != NmtState::Operational) return std::nullopt;
  // 2. The RPDO received since the last SYNC takes effect now (synchronous RPDO).
  if (rpdoPending_) applyRpdo();
  if (enabled()) {
    const double t = axis_->fromCounts(static_cast<std::int32_t>(get(od::kTargetPosition, 0)));
    if (!anyTarget_) minTarget_ = maxTarget_ = t;
    anyTarget_ = true;
    minTarget_ = std::min(minTarget_, t);
    maxTarget_ = std::max(maxTarget_, t);
  }
  updateStatusword();
  // 3. TPDO1 with the state after this SYNC.
  const auto cob = get(od::kTpdo1Comm, 1);
  const auto type = get(od::kTpdo1Comm, 2);
  ++syncCount_;
  if ((cob & od::kCobIdInvalid) || type == 0 || type > 240 || (syncCount_ % type) != 0)
    return std::nullopt;
  Tpdo t;
  t.cob = cob & 0x7FF;
  const auto count = get(od::kTpdo1Map, 0);
  for (std::uint32_t i = 1; i <= count; ++i) {
    const std::uint32_t e = get(od::kTpdo1Map, static_cast<std::uint8_t>(i));
    const int bytes = static_cast<int>(e & 0xFF) / 8;
    writeLe(t.data.data() + t.length,
            get(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8)), bytes);
    t.length += bytes;
  }
  return t;
}

// --- CiA 402 -------------------------------------------------------------------------------------

void EmulatedDrive::servo(std::int64_t dtNs, Clock::time_point now) {
  const bool following = enabled() && static_cast<std::int8_t>(get(od::kModesOfOperation, 0)) ==
                                          od::kModeCyclicSyncPosition;
  // Anywhere but Operation enabled the drive holds (quick stop modelled as an instant stop).
  if (following) {
    servo_.setTarget(axis_->fromCounts(static_cast<std::int32_t>(get(od::kTargetPosition, 0))));
  } else {
    servo_.hold();
  }
  servo_.setStuck(now < conditions_.stuckUntil);
  servo_.advanceNs(dtNs);
  set(od::kPositionActual, 0, static_cast<std::uint32_t>(axis_->measuredCounts(servo_.position())));
}

// The actuator's position in counts, not rounded: what the drive's own loop compares.
double EmulatedDrive::countsOf() const {
  return (servo_.position() - axis_->offset) * axis_->countsPerUnit * axis_->direction;
}

void EmulatedDrive::updateStatusword() {
  std::uint16_t s = statusBits(state_) | sw::kRemote;
  const bool powered = state_ == DriveState::ReadyToSwitchOn || state_ == DriveState::SwitchedOn ||
                       enabled() || state_ == DriveState::QuickStopActive;
  if (powered) s |= sw::kVoltageEnabled;
  if (enabled()) {
    const double target = static_cast<std::int32_t>(get(od::kTargetPosition, 0));
    const double err = std::abs(target - countsOf());
    s |= sw::kTargetFollowed;
    if (err > get(od::kFollowingErrorWindow, 0)) s |= sw::kFollowingError;
    if (err < 1.0) s |= sw::kTargetReached;
  }
  set(od::kStatusword, 0, s);
  set(od::kModesDisplay, 0, get(od::kModesOfOperation, 0));
}

void EmulatedDrive::askEnabled() {
  const auto now = Clock::now();
  if (enableAskedAt_ == kNever) enableAskedAt_ = now;
  if (now - enableAskedAt_ >= enableDelay_) enterEnabled();
}

void EmulatedDrive::enterEnabled() {
  enableAskedAt_ = kNever;
  state_ = DriveState::OperationEnabled;
  ++enables_;
  const double jump =
      std::abs(static_cast<double>(static_cast<std::int32_t>(get(od::kTargetPosition, 0))) -
               countsOf()) /
      axis_->countsPerUnit;
  maxEnableJump_ = std::max(maxEnableJump_, jump);
}

// CiA 402 device control: the transitions of the state machine (figure 8 of the profile).
void EmulatedDrive::onControlword() {
  const auto c = static_cast<std::uint16_t>(get(od::kControlword, 0));
  const bool resetEdge = (c & cw::kFaultReset) && !prevResetBit_;
  prevResetBit_ = c & cw::kFaultReset;
  const DriveCommand cmd = decodeControlword(c);
  if (cmd != DriveCommand::EnableOperation) enableAskedAt_ = kNever;
  switch (state_) {
    case DriveState::Fault:
      if (resetEdge) {
        state_ = DriveState::SwitchOnDisabled;  // transition 15
        set(od::kErrorCode, 0, 0);
        set(od::kErrorRegister, 0, 0);
        const std::uint8_t e[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        send_(cobEmcy(id_), e, 8);  // "error reset": the drive is healthy again
      }
      break;
    case DriveState::NotReadyToSwitchOn:
    case DriveState::FaultReactionActive:
      break;
    case DriveState::SwitchOnDisabled:
      if (cmd == DriveCommand::Shutdown) state_ = DriveState::ReadyToSwitchOn;
      break;
    case DriveState::ReadyToSwitchOn:
      if (cmd == DriveCommand::SwitchOn)
        state_ = DriveState::SwitchedOn;
      else if (cmd == DriveCommand::EnableOperation)
        askEnabled();
      else if (cmd == DriveCommand::DisableVoltage || cmd == DriveCommand::QuickStop)
        state_ = DriveState::SwitchOnDisabled;
      break;
    case DriveState::SwitchedOn:
      if (cmd == DriveCommand::EnableOperation)
        askEnabled();
      else if (cmd == DriveCommand::Shutdown)
        state_ = DriveState::ReadyToSwitchOn;
      else if (cmd == DriveCommand::DisableVoltage || cmd == DriveCommand::QuickStop)
        state_ = DriveState::SwitchOnDisabled;
      break;
    case DriveState::OperationEnabled:
      if (cmd == DriveCommand::SwitchOn)
        state_ = DriveState::SwitchedOn;
      else if (cmd == DriveCommand::Shutdown)
        state_ = DriveState::ReadyToSwitchOn;
      else if (cmd == DriveCommand::DisableVoltage)
        state_ = DriveState::SwitchOnDisabled;
      else if (cmd == DriveCommand::QuickStop)
        state_ = DriveState::QuickStopActive;
      break;
    case DriveState::QuickStopActive:
      if (cmd == DriveCommand::DisableVoltage)
        state_ = DriveState::SwitchOnDisabled;
      else if (cmd == DriveCommand::EnableOperation)
        enterEnabled();  // transition 16
      break;
  }
  updateStatusword();
}

// --- injected faults, records --------------------------------------------------------------------

void EmulatedDrive::sendEmcy(std::uint16_t code, std::uint8_t reg) {
  std::uint8_t e[8] = {};
  writeLe(e, code, 2);
  e[2] = reg;
  send_(cobEmcy(id_), e, 8);
}

void EmulatedDrive::fault(std::uint16_t code, bool emcy) {
  if (emcy) sendEmcy(code, 0x03);
  set(od::kErrorCode, 0, code);
  set(od::kErrorRegister, 0, 0x03);
  state_ = DriveState::Fault;
  updateStatusword();
}

DriveEmulator::NodeSnapshot EmulatedDrive::snapshot() const {
  DriveEmulator::NodeSnapshot s;
  s.nodeId = id_;
  s.nmt = nmt_;
  s.state = state_;
  s.mode = static_cast<std::int8_t>(get(od::kModesOfOperation, 0));
  s.actual = static_cast<std::int32_t>(get(od::kPositionActual, 0));
  s.target = static_cast<std::int32_t>(get(od::kTargetPosition, 0));
  s.position = axis_->fromCounts(s.actual);
  s.anyTarget = anyTarget_;
  s.minTarget = minTarget_;
  s.maxTarget = maxTarget_;
  s.maxEnableJump = maxEnableJump_;
  s.syncs = syncs_;
  s.rpdos = rpdos_;
  s.tpdos = tpdos_;
  s.enables = enables_;
  return s;
}

}  // namespace vgt::can::emulator
