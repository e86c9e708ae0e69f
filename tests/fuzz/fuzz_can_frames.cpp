// libFuzzer harness: the CAN master's protocol logic (CanMasterCore) fed arbitrary frames from
// arbitrary ids, SDO answers, drive feedback, commands, resets and quick stops, in virtual
// time (no Qt event loop, no device, no sleeping). Every frame the master sends is checked
// independently of the master's own guard; a violation aborts:
//   - every RPDO1 target (0x607A), converted back with the axis's scaling, is inside the
//     joint's [min, max];
//   - after an RPDO whose controlword was "enable operation", the next target of that node
//     differs by at most maxVelocity * SYNC period + 1 count;
//   - every SDO write of 0x607A is inside [min, max].
//
// The input is a little program: one opcode byte, then its operands (see run()).

#include "vgt/can/can_config.hpp"
#include "vgt/can/can_master_core.hpp"
#include "vgt/can/canopen.hpp"
#include "vgt/config.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

using namespace vgt;
using namespace vgt::can;

namespace {

using Time = CanMasterCore::Time;

[[noreturn]] void violation(const char* what, int node, double value, double bound) {
  std::fprintf(stderr, "INVARIANT VIOLATED: %s (node %d, value %.9g, bound %.9g)\n", what, node,
               value, bound);
  std::abort();
}

struct Setup {
  std::unique_ptr<Manipulator> m;
  CanConfig config;
  JointVector start;
  Setup() {
    m = loadManipulator("sers-6dof");
    config = defaultCanConfig(*m);
    // One axis with a reversed, offset and coarser encoder, as a description may give it.
    AxisConfig& a = config.axes[0];
    a.direction = -1;
    a.offset = 30.0;
    a.countsPerUnit = 2000.0;
    a.minPosition = m->realMin()[a.jointIndex];
    a.maxPosition = m->realMax()[a.jointIndex];
    config.feedbackMissingCycles = 3;
    start = m->startReal ? *m->startReal : JointVector((m->realMin() + m->realMax()) / 2.0);
  }
};
const Setup& setup() {
  static const Setup s;
  return s;
}

// The checker and a minimal drive model behind the sink.
struct Bus final : FrameSink {
  const CanConfig& cfg;
  struct Drive {
    const AxisConfig* axis = nullptr;
    std::array<std::uint8_t, 8> lastSdo{};
    bool sdoPending = false;
    DriveState state = DriveState::SwitchOnDisabled;
    std::int32_t position = 0;
    bool haveRpdo = false;
    std::uint16_t lastControlword = 0;
    std::int32_t lastTarget = 0;
  };
  std::vector<Drive> drives;  // by axis index
  std::uint64_t rpdos = 0;

  explicit Bus(const CanConfig& c, const JointVector& start) : cfg(c) {
    for (const auto& a : c.axes) {
      Drive d;
      d.axis = &a;
      d.position = a.measuredCounts(start[a.jointIndex]);
      drives.push_back(d);
    }
  }
  Drive* drive(int node) {
    for (auto& d : drives)
      if (d.axis->nodeId == node) return &d;
    return nullptr;
  }

  // Independent of AxisConfig::toCounts and of the guard: the documented scaling.
  static double positionOf(const AxisConfig& a, std::int32_t c) {
    return a.offset + static_cast<double>(a.direction) * static_cast<double>(c) / a.countsPerUnit;
  }
  static void checkInside(const AxisConfig& a, std::int32_t c, const char* what) {
    const double p = positionOf(a, c);
    const double tol = 1e-9;
    if (!(p >= a.minPosition - tol)) violation(what, a.nodeId, p, a.minPosition);
    if (!(p <= a.maxPosition + tol)) violation(what, a.nodeId, p, a.maxPosition);
  }

  Result<> sendFrame(std::uint32_t id, const std::uint8_t* d, int len) override {
    if (len < 0 || len > 8) violation("frame length", static_cast<int>(id), len, 8);
    const int node = static_cast<int>(id & 0x7F);
    const std::uint32_t fn = id & 0x780;
    Drive* dr = drive(node);
    if (fn == 0x200 && id != 0x200) {
      if (!dr) violation("RPDO to a node that is not configured", node, 0, 0);
      if (len != 6) violation("RPDO length", node, len, 6);
      const auto controlword = static_cast<std::uint16_t>(readLe(d, 2));
      const auto target = static_cast<std::int32_t>(readLe(d + 2, 4));
      const AxisConfig& a = *dr->axis;
      checkInside(a, target, "RPDO target outside the limits");
      if (dr->haveRpdo && dr->lastControlword == cw::kEnableOperation) {
        const double bound = a.maxVelocity * cfg.periodSeconds() * a.countsPerUnit + 1.0;
        const double step =
            std::abs(static_cast<double>(target) - static_cast<double>(dr->lastTarget));
        if (step > bound)
          violation("RPDO target step beyond speed * period + 1 count", node, step, bound);
      }
      dr->haveRpdo = true;
      dr->lastControlword = controlword;
      dr->lastTarget = target;
      ++rpdos;
      // The drive model: CiA 402 transitions as commanded; enabled, it follows the target.
      switch (decodeControlword(controlword)) {
        case DriveCommand::DisableVoltage:
        case DriveCommand::QuickStop:
          dr->state = DriveState::SwitchOnDisabled;
          break;
        case DriveCommand::Shutdown:
          dr->state = DriveState::ReadyToSwitchOn;
          break;
        case DriveCommand::SwitchOn:
          dr->state = DriveState::SwitchedOn;
          break;
        case DriveCommand::EnableOperation:
          if (dr->state == DriveState::SwitchedOn || dr->state == DriveState::OperationEnabled)
            dr->state = DriveState::OperationEnabled;
          break;
      }
      if (controlword & cw::kFaultReset && dr->state == DriveState::Fault)
        dr->state = DriveState::SwitchOnDisabled;
      if (dr->state == DriveState::OperationEnabled) dr->position = target;
    } else if (fn == 0x600 && dr && len == 8) {
      std::memcpy(dr->lastSdo.data(), d, 8);
      dr->sdoPending = (d[0] & 0xE0) != 0x80;  // not an abort
      // An SDO write of the target: the same limits.
      if ((d[0] & 0xE0) == 0x20 && readLe(d + 1, 2) == od::kTargetPosition) {
        checkInside(*dr->axis, static_cast<std::int32_t>(readLe(d + 4, 4)),
                    "SDO target outside the limits");
      }
    }
    return {};
  }
};

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool empty() const { return n == 0; }
  std::uint8_t u8() {
    if (!n) return 0;
    --n;
    return *p++;
  }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() {
    return static_cast<std::uint32_t>(u16()) | (static_cast<std::uint32_t>(u16()) << 16);
  }
};

std::uint16_t statuswordOf(DriveState s) {
  std::uint16_t w = statusBits(s) | sw::kRemote;
  if (s != DriveState::SwitchOnDisabled && s != DriveState::NotReadyToSwitchOn &&
      s != DriveState::Fault)
    w |= sw::kVoltageEnabled;
  return w;
}

void answerSdo(CanMasterCore& core, Bus& bus, Bus::Drive& d, Time now, bool fuzzValue,
               std::uint32_t value) {
  if (!d.sdoPending) return;
  d.sdoPending = false;
  const auto& q = d.lastSdo;
  const auto index = static_cast<std::uint16_t>(readLe(q.data() + 1, 2));
  const std::uint8_t sub = q[3];
  sdo::Frame f;
  if ((q[0] & 0xE0) == 0x40) {
    std::uint32_t v = 0;
    if (index == od::kDeviceType)
      v = od::kDeviceTypeServo402;
    else if (index == od::kStatusword)
      v = statuswordOf(d.state);
    else if (index == od::kPositionActual)
      v = static_cast<std::uint32_t>(d.position);
    if (fuzzValue) v = value;
    f = sdo::uploadResponse(index, sub, v, 4);
  } else {
    f = fuzzValue ? sdo::abort(index, sub, value) : sdo::downloadResponse(index, sub);
  }
  (void)bus;
  core.onFrame(cobSdoTx(d.axis->nodeId), f.data(), 8, now);
}

void run(const std::uint8_t* data, std::size_t size) {
  const Setup& s = setup();
  SharedIo io;
  const auto joints = static_cast<std::size_t>(s.config.axes.size());
  io.recoveryPermitted.assign(joints, 0);
  io.recoveryLo.assign(joints, 0.0);
  io.recoveryHi.assign(joints, 0.0);
  Bus bus(s.config, s.start);
  CanMasterCore core(s.config, io, bus);
  Time now = Time{} + std::chrono::seconds(1000);
  core.onConnected(now);
  Reader r{data, size};
  const auto pick = [&](std::uint8_t b) -> Bus::Drive& {
    return bus.drives[b % bus.drives.size()];
  };
  int steps = 0;
  while (!r.empty() && ++steps < 4000) {
    const std::uint8_t op = r.u8();
    switch (op % 12) {
      case 0: {  // an arbitrary frame from an arbitrary id
        const std::uint32_t id = r.u16() & 0x7FF;
        const int len = r.u8() % 9;
        std::uint8_t b[8] = {};
        for (int i = 0; i < len; ++i) b[i] = r.u8();
        core.onFrame(id, b, len, now);
        break;
      }
      case 1:  // every pending SDO answered as a healthy drive would
        for (auto& d : bus.drives) answerSdo(core, bus, d, now, false, 0);
        break;
      case 2: {  // one SDO answered with a fuzzed value or abort code
        auto& d = pick(r.u8());
        answerSdo(core, bus, d, now, true, r.u32());
        break;
      }
      case 3:
      case 4: {  // a TPDO1 from a drive: its state, its position plus a fuzzed offset
        auto& d = pick(r.u8());
        const std::uint8_t mode = r.u8();
        std::uint16_t w = statuswordOf(d.state);
        std::int32_t pos = d.position + static_cast<std::int8_t>(r.u8());
        if (mode & 1) w = r.u16();
        if (mode & 2) pos = static_cast<std::int32_t>(r.u32());
        std::uint8_t b[6];
        writeLe(b, w, 2);
        writeLe(b + 2, static_cast<std::uint32_t>(pos), 4);
        core.onFrame(cobTpdo1(d.axis->nodeId), b, 6, now);
        break;
      }
      case 5: {  // heartbeats
        const std::uint8_t st = r.u8();
        for (auto& d : bus.drives) {
          const std::uint8_t b =
              (st & 0x80) ? st : static_cast<std::uint8_t>(NmtState::Operational);
          core.onFrame(cobHeartbeat(d.axis->nodeId), &b, 1, now);
        }
        break;
      }
      case 6:
      case 7: {  // a SYNC period (or a late one), then the tick
        const std::uint8_t dt = r.u8();
        now += std::chrono::microseconds(dt < 200 ? 4000 : static_cast<int>(dt) * 100);
        if (core.nextTimerDue() <= now) core.onTimers(now);
        core.tick(now);
        break;
      }
      case 8: {  // time passes without a tick (SDO timeouts)
        now += std::chrono::microseconds(static_cast<int>(r.u16()) * 10);
        if (core.nextTimerDue() <= now) core.onTimers(now);
        break;
      }
      case 9: {  // a command from the control thread: near the targets, or anything at all
        const std::uint8_t mode = r.u8();
        JointVector c(static_cast<Eigen::Index>(joints));
        for (const auto& d : bus.drives) {
          double v = Bus::positionOf(*d.axis, d.position) + static_cast<std::int8_t>(r.u8()) * 1e-4;
          if (mode & 1) {
            std::uint64_t raw = static_cast<std::uint64_t>(r.u32()) << 32 | r.u32();
            std::memcpy(&v, &raw, sizeof v);
          }
          c[d.axis->jointIndex] = v;
        }
        std::lock_guard lock(io.m);
        io.command = c;
        io.commandNew = true;
        break;
      }
      case 10:
        core.reset(now);
        break;
      case 11:
        if (r.u8() & 1)
          io.quickStopRequested = true;
        else {
          auto& d = pick(r.u8());
          d.state = DriveState::Fault;
        }
        break;
    }
  }
  if (std::getenv("VGT_FUZZ_VERBOSE")) {
    // For maintaining the seed corpus: how far an input gets.
    std::lock_guard lock(io.m);
    std::fprintf(stderr, "state %d, %llu RPDOs, %llu SYNCs, fault: %s\n",
                 static_cast<int>(io.status.state), static_cast<unsigned long long>(bus.rpdos),
                 static_cast<unsigned long long>(core.stats().syncs), io.status.message.c_str());
  }
  core.close();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  run(data, size);
  return 0;
}
