#include "vgt/can/bus_load.hpp"

#include <algorithm>

namespace vgt::can {

int frameBits(int n) {
  return 8 * n + 47 + (34 + 8 * n - 1) / 4;
}

BusLoad busLoad(int nodes, double rate, int bitrate, int heartbeatMs) {
  BusLoad b;
  constexpr int kPdoBytes = 6;  // statusword/controlword (2) + position (4)
  b.bitsPerCycle = frameBits(0) + nodes * 2.0 * frameBits(kPdoBytes);
  const double heartbeatBits = heartbeatMs > 0 ? nodes * frameBits(1) * 1000.0 / heartbeatMs : 0.0;
  b.bitsPerSecond = b.bitsPerCycle * rate + heartbeatBits;
  b.load = b.bitsPerSecond / bitrate;
  // Heartbeats alone may fill the bus of a large network: no cyclic rate fits then.
  b.maxRateHz = std::max(0.0, (bitrate - heartbeatBits) / b.bitsPerCycle);
  b.maxRateHzAt70 = std::max(0.0, (0.7 * bitrate - heartbeatBits) / b.bitsPerCycle);
  return b;
}

}  // namespace vgt::can
