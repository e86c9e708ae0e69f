// libFuzzer harness of the CAN section parser (vgt::can::parseCanConfig) of a description,
// against the six-dof SERS (the joints of resources/configs/hardware/sers-6dof-can.json).
// can_config.cpp reads JSON through the core's reader and needs no Qt, so this harness builds
// it from source without the Qt-based CAN library.
#include "fuzz_support.hpp"

#include "vgt/can/can_config.hpp"
#include "vgt/config.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vgt;
  static const std::unique_ptr<Manipulator> m = loadManipulator("sers-6dof");
  const std::string text(reinterpret_cast<const char*>(data), size);
  can::CanConfig c;
  try {
    c = can::parseCanConfig(text, fuzz::kSource, *m);
  } catch (const ConfigError& e) {
    fuzz::checkRefusal(e);
    return 0;
  } catch (const std::exception& e) {
    fuzz::finding("undocumented exception", e.what());
  }
  fuzz::check(static_cast<int>(c.axes.size()) == m->realDof(), "not one axis per real joint");
  for (const can::AxisConfig& a : c.axes) {
    fuzz::check(a.nodeId >= 1 && a.nodeId <= 127, "node id out of range");
    fuzz::check(std::isfinite(a.countsPerUnit) && a.countsPerUnit > 0.0,
                "counts per unit not positive");
    fuzz::check(std::isfinite(a.offset), "offset not finite");
    fuzz::check(a.jointIndex >= 0 && a.jointIndex < m->realDof(), "axis of no real joint");
  }
  return 0;
}
