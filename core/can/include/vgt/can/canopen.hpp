#pragma once
// CANopen protocol pieces shared by the master (CanBackend) and the drive emulator: COB-IDs
// of the predefined connection set (CiA 301), expedited SDO frames, and the CiA 402 device
// state machine (statusword decoding, controlword commands). Pure functions on bytes, no Qt,
// so both ends and the tests speak exactly the same dialect.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace vgt::can {

// --- CiA 301 predefined connection set (11-bit identifiers) --------------------------------
inline constexpr std::uint32_t kCobNmt = 0x000;
inline constexpr std::uint32_t kCobSync = 0x080;
inline constexpr std::uint32_t cobEmcy(int node) {
  return 0x080u + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t cobTpdo1(int node) {
  return 0x180u + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t cobRpdo1(int node) {
  return 0x200u + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t cobSdoTx(int node) {
  return 0x580u + static_cast<std::uint32_t>(node);
}  // server -> client
inline constexpr std::uint32_t cobSdoRx(int node) {
  return 0x600u + static_cast<std::uint32_t>(node);
}  // client -> server
inline constexpr std::uint32_t cobHeartbeat(int node) {
  return 0x700u + static_cast<std::uint32_t>(node);
}

// NMT command specifiers (first byte of a COB-ID 0 frame).
enum class NmtCommand : std::uint8_t {
  Start = 0x01,
  Stop = 0x02,
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

// NMT states as a heartbeat carries them.
enum class NmtState : std::uint8_t {
  BootUp = 0x00,
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
};
const char* nmtStateName(NmtState s);

// --- Object dictionary indices used (see docs/can-interface.md) -----------------------------
namespace od {
inline constexpr std::uint16_t kDeviceType = 0x1000;         // u32, 0x00020192: CiA 402 servo drive
inline constexpr std::uint16_t kErrorRegister = 0x1001;      // u8
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;  // u16, ms
inline constexpr std::uint16_t kIdentity = 0x1018;           // sub 1 vendor id (u32)
inline constexpr std::uint16_t kRpdo1Comm = 0x1400;  // sub 1 COB-ID, sub 2 transmission type
inline constexpr std::uint16_t kRpdo1Map = 0x1600;   // sub 0 count, sub 1..n mapping
inline constexpr std::uint16_t kTpdo1Comm = 0x1800;
inline constexpr std::uint16_t kTpdo1Map = 0x1A00;
inline constexpr std::uint16_t kErrorCode = 0x603F;             // u16, last error code
inline constexpr std::uint16_t kControlword = 0x6040;           // u16
inline constexpr std::uint16_t kStatusword = 0x6041;            // u16
inline constexpr std::uint16_t kQuickStopOption = 0x605A;       // i16
inline constexpr std::uint16_t kModesOfOperation = 0x6060;      // i8
inline constexpr std::uint16_t kModesDisplay = 0x6061;          // i8
inline constexpr std::uint16_t kPositionActual = 0x6064;        // i32, counts
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;  // u32, counts
inline constexpr std::uint16_t kTargetPosition = 0x607A;        // i32, counts
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;   // sub 1 u8 value, sub 2 i8 exponent
inline constexpr std::uint32_t kDeviceTypeServo402 = 0x00020192;
inline constexpr std::int8_t kModeCyclicSyncPosition = 8;
// A PDO mapping entry: index << 16 | sub << 8 | bit length.
inline constexpr std::uint32_t mapEntry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
inline constexpr std::uint32_t kCobIdInvalid = 0x80000000u;  // bit 31 of a PDO COB-ID: PDO disabled
}  // namespace od

// --- Expedited SDO --------------------------------------------------------------------------
namespace sdo {
// Abort codes (CiA 301 table 22) used here.
inline constexpr std::uint32_t kAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kAbortCommandSpecifier = 0x05040001;
inline constexpr std::uint32_t kAbortWriteOnly = 0x06010001;
inline constexpr std::uint32_t kAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kAbortCannotMap = 0x06040041;
inline constexpr std::uint32_t kAbortPdoLength = 0x06040042;
inline constexpr std::uint32_t kAbortLength = 0x06070010;
inline constexpr std::uint32_t kAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kAbortValueRange = 0x06090030;
inline constexpr std::uint32_t kAbortGeneral = 0x08000000;
inline constexpr std::uint32_t kAbortDeviceState = 0x08000022;
std::string abortText(std::uint32_t code);

using Frame = std::array<std::uint8_t, 8>;

Frame uploadRequest(std::uint16_t index, std::uint8_t sub);
// size 1..4 bytes of `value` (little endian).
Frame downloadRequest(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size);
Frame uploadResponse(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size);
Frame downloadResponse(std::uint16_t index, std::uint8_t sub);
Frame abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code);

// A decoded SDO frame, in either direction.
struct Message {
  enum class Kind {
    UploadRequest,
    DownloadRequest,
    UploadResponse,
    DownloadResponse,
    Abort,
    Unsupported,  // segmented or block transfer: not used here, answered with an abort
  };
  Kind kind = Kind::Unsupported;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;  // data, or the abort code
  int size = 0;             // data bytes 1..4; 0 if the size was not indicated
};
// `fromServer` tells apart the two directions, whose command specifiers overlap.
std::optional<Message> decode(const std::uint8_t* data, int length, bool fromServer);
}  // namespace sdo

// --- CiA 402 ---------------------------------------------------------------------------------
enum class DriveState {
  NotReadyToSwitchOn,
  SwitchOnDisabled,
  ReadyToSwitchOn,
  SwitchedOn,
  OperationEnabled,
  QuickStopActive,
  FaultReactionActive,
  Fault,
};
const char* driveStateName(DriveState s);

// Statusword bits beyond the state bits.
namespace sw {
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  // 0 while a quick stop is active
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
inline constexpr std::uint16_t kTargetFollowed = 1u << 12;  // CSP: the drive follows 0x607A
inline constexpr std::uint16_t kFollowingError = 1u << 13;  // CSP: following error
}  // namespace sw

DriveState decodeStatusword(std::uint16_t statusword);
// The state bits (0-3, 5, 6) a drive in state `s` shows; the emulator ORs in the others.
std::uint16_t statusBits(DriveState s);

// Controlword commands (CiA 402 table 2).
namespace cw {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;  // also "disable operation"
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kFaultReset = 0x0080;  // acts on the rising edge of bit 7
}  // namespace cw

enum class DriveCommand { DisableVoltage, QuickStop, Shutdown, SwitchOn, EnableOperation };
DriveCommand decodeControlword(std::uint16_t controlword);

// A short description of an EMCY error code (CiA 301 table 21 and CiA 402 classes).
std::string emcyText(std::uint16_t code);

// Little-endian helpers.
inline std::uint32_t readLe(const std::uint8_t* p, int size) {
  std::uint32_t v = 0;
  for (int i = size - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline void writeLe(std::uint8_t* p, std::uint32_t v, int size) {
  for (int i = 0; i < size; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::string hex(std::uint32_t v, int digits);

}  // namespace vgt::can
