#pragma once
// Bus load of the cyclic CANopen traffic, from the frame sizes with worst-case bit stuffing
// (classic CAN, 11-bit identifiers). Used by docs/can-interface.md and `vgt-drive-sim
// --bus-load`, and checked by the backend at startup.

namespace vgt::can {

// Bits on the wire of one classic CAN frame with an 11-bit identifier and `dataBytes` of data,
// including worst-case stuff bits and the 3-bit interframe space:
//   8n + 47 + floor((34 + 8n - 1) / 4)
// (34 + 8n bits from SOF to the CRC are subject to stuffing; one stuff bit per 4 after the first).
int frameBits(int dataBytes);

struct BusLoad {
  double bitsPerCycle = 0.0;   // SYNC + every node's RPDO and TPDO
  double bitsPerSecond = 0.0;  // cyclic traffic plus heartbeats
  double load = 0.0;           // fraction of the bitrate
  double maxRateHz = 0.0;      // highest control rate at 100 % load
  double maxRateHzAt70 = 0.0;  // highest control rate at 70 % load (a usual design margin)
};

// `nodes` drives, each with one 6-byte RPDO and one 6-byte TPDO per SYNC, a 0-byte SYNC per
// cycle and a 1-byte heartbeat every `heartbeatMs`.
BusLoad busLoad(int nodes, double controlRateHz, int bitrate, int heartbeatMs);

}  // namespace vgt::can
