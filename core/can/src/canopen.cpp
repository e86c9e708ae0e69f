#include "vgt/can/canopen.hpp"

#include <array>
#include <cstddef>
#include <cstdio>

namespace vgt::can {

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, static_cast<unsigned>(v));
  return buf;
}

const char* nmtStateName(NmtState s) {
  switch (s) {
    case NmtState::BootUp:
      return "boot-up";
    case NmtState::Stopped:
      return "stopped";
    case NmtState::Operational:
      return "operational";
    case NmtState::PreOperational:
      return "pre-operational";
  }
  return "unknown";
}

namespace sdo {

std::string abortText(std::uint32_t code) {
  const char* t = nullptr;
  switch (code) {
    case kAbortTimeout:
      t = "SDO protocol timed out";
      break;
    case kAbortCommandSpecifier:
      t = "command specifier not valid or unknown";
      break;
    case kAbortWriteOnly:
      t = "attempt to read a write-only object";
      break;
    case kAbortReadOnly:
      t = "attempt to write a read-only object";
      break;
    case kAbortNoObject:
      t = "object does not exist in the object dictionary";
      break;
    case kAbortCannotMap:
      t = "object cannot be mapped to the PDO";
      break;
    case kAbortPdoLength:
      t = "mapped objects would exceed the PDO length";
      break;
    case kAbortLength:
      t = "data type length does not match";
      break;
    case kAbortNoSubindex:
      t = "sub-index does not exist";
      break;
    case kAbortValueRange:
      t = "value range of parameter exceeded";
      break;
    case kAbortGeneral:
      t = "general error";
      break;
    case kAbortDeviceState:
      t = "data cannot be transferred in the present device state";
      break;
    default:
      break;
  }
  return hex(code, 8) + (t ? std::string(" (") + t + ")" : std::string());
}

namespace {
Frame header(std::uint8_t cs, std::uint16_t index, std::uint8_t sub) {
  Frame f{};
  f[0] = cs;
  f[1] = static_cast<std::uint8_t>(index & 0xFF);
  f[2] = static_cast<std::uint8_t>(index >> 8);
  f[3] = sub;
  return f;
}
std::uint8_t sizeBits(int size) {
  return static_cast<std::uint8_t>(((4 - size) & 3) << 2);
}
}  // namespace

// Command specifiers: client ccs 1 = initiate download, 2 = initiate upload; server scs 3 =
// download response, 2 = upload response; 4 = abort either way. Bits e (expedited) and s
// (size indicated) are 1 and 0; n = 4 - size in bits 2-3.
Frame uploadRequest(std::uint16_t index, std::uint8_t sub) {
  return header(0x40, index, sub);
}

Frame downloadRequest(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
  Frame f = header(static_cast<std::uint8_t>(0x23 | sizeBits(size)), index, sub);
  writeLe(&f[4], value, size);
  return f;
}

Frame uploadResponse(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
  Frame f = header(static_cast<std::uint8_t>(0x43 | sizeBits(size)), index, sub);
  writeLe(&f[4], value, size);
  return f;
}

Frame downloadResponse(std::uint16_t index, std::uint8_t sub) {
  return header(0x60, index, sub);
}

Frame abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  Frame f = header(0x80, index, sub);
  writeLe(&f[4], code, 4);
  return f;
}

std::optional<Message> decode(const std::uint8_t* data, int length, bool fromServer) {
  // CiA 301 requires all eight bytes; a shorter frame is not an SDO.
  if (length != 8) return std::nullopt;
  Message m;
  m.index = static_cast<std::uint16_t>(data[1] | (data[2] << 8));
  m.sub = data[3];
  const std::uint8_t cs = data[0] >> 5;
  const bool expedited = data[0] & 0x02;
  const bool sized = data[0] & 0x01;
  const int size = sized ? 4 - ((data[0] >> 2) & 3) : 0;
  if (cs == 4) {
    m.kind = Message::Kind::Abort;
    m.value = readLe(data + 4, 4);
    return m;
  }
  if (fromServer) {
    if (cs == 3) {
      m.kind = Message::Kind::DownloadResponse;
    } else if (cs == 2 && expedited) {
      m.kind = Message::Kind::UploadResponse;
      m.size = size;
      m.value = readLe(data + 4, size == 0 ? 4 : size);
    }
  } else {
    if (cs == 2) {
      m.kind = Message::Kind::UploadRequest;
    } else if (cs == 1 && expedited) {
      m.kind = Message::Kind::DownloadRequest;
      m.size = size;
      m.value = readLe(data + 4, size == 0 ? 4 : size);
    }
  }
  return m;
}

}  // namespace sdo

namespace {
// In DriveState's order; the static_assert keeps a new state from going without a name.
constexpr std::array<const char*, 8> kDriveStateNames{
    "Not ready to switch on", "Switch on disabled", "Ready to switch on",    "Switched on",
    "Operation enabled",      "Quick stop active",  "Fault reaction active", "Fault"};
static_assert(kDriveStateNames.size() == static_cast<std::size_t>(DriveState::Fault) + 1);
}  // namespace

const char* driveStateName(DriveState s) {
  const auto i = static_cast<std::size_t>(s);
  return i < kDriveStateNames.size() ? kDriveStateNames[i] : "unknown";
}

// CiA 402 table 30: the state is coded in bits 0-3, 5 and 6.
DriveState decodeStatusword(std::uint16_t s) {
  if ((s & 0x4F) == 0x00) return DriveState::NotReadyToSwitchOn;
  if ((s & 0x4F) == 0x40) return DriveState::SwitchOnDisabled;
  if ((s & 0x6F) == 0x21) return DriveState::ReadyToSwitchOn;
  if ((s & 0x6F) == 0x23) return DriveState::SwitchedOn;
  if ((s & 0x6F) == 0x27) return DriveState::OperationEnabled;
  if ((s & 0x6F) == 0x07) return DriveState::QuickStopActive;
  if ((s & 0x4F) == 0x0F) return DriveState::FaultReactionActive;
  if ((s & 0x4F) == 0x08) return DriveState::Fault;
  // Any other pattern is not a valid state; treat it as a fault so that nothing moves.
  return DriveState::Fault;
}

std::uint16_t statusBits(DriveState s) {
  switch (s) {
    case DriveState::NotReadyToSwitchOn:
      return 0x00;
    case DriveState::SwitchOnDisabled:
      return 0x40;
    case DriveState::ReadyToSwitchOn:
      return 0x21;
    case DriveState::SwitchedOn:
      return 0x23;
    case DriveState::OperationEnabled:
      return 0x27;
    case DriveState::QuickStopActive:
      return 0x07;
    case DriveState::FaultReactionActive:
      return 0x0F;
    case DriveState::Fault:
      return 0x08;
  }
  return 0x08;
}

// CiA 402 table 2: the command is coded in bits 0-3 (bit 7 is the fault reset edge).
DriveCommand decodeControlword(std::uint16_t c) {
  if (!(c & 0x02)) return DriveCommand::DisableVoltage;
  if (!(c & 0x04)) return DriveCommand::QuickStop;
  if (!(c & 0x01)) return DriveCommand::Shutdown;
  if (!(c & 0x08)) return DriveCommand::SwitchOn;
  return DriveCommand::EnableOperation;
}

std::string emcyText(std::uint16_t code) {
  const char* t = "error";
  switch (code & 0xFF00) {
    case 0x0000:
      t = "error reset or no error";
      break;
    case 0x1000:
      t = "generic error";
      break;
    case 0x2300:
      t = "output current (motor overcurrent)";
      break;
    case 0x3200:
      t = "DC link voltage";
      break;
    case 0x4200:
      t = "device temperature";
      break;
    case 0x5400:
      t = "power section";
      break;
    case 0x7300:
      t = "position sensor";
      break;
    case 0x8100:
      t = "communication";
      break;
    case 0x8600:
      t = "positioning controller";
      break;
    case 0x8A00:
      t = "position controller (following error)";
      break;
    default:
      switch (code & 0xF000) {
        case 0x2000:
          t = "current";
          break;
        case 0x3000:
          t = "voltage";
          break;
        case 0x4000:
          t = "temperature";
          break;
        case 0x5000:
          t = "device hardware";
          break;
        case 0x6000:
          t = "device software";
          break;
        case 0x7000:
          t = "additional modules";
          break;
        case 0x8000:
          t = "monitoring";
          break;
        case 0xF000:
          t = "additional functions";
          break;
        default:
          break;
      }
  }
  return hex(code, 4) + " " + t;
}

}  // namespace vgt::can
