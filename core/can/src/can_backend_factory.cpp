// The CAN backend of a manipulator description: its hardware.can section, with what the
// command line overrides.

#include "vgt/can/can_backend.hpp"

namespace vgt::can {

Result<std::unique_ptr<CanBackend>> makeCanBackend(const Manipulator& m,
                                                   const std::string& description,
                                                   const CanOverrides& o) {
  try {
    CanConfig c = loadCanConfig(description, m);
    if (!o.plugin.empty()) c.plugin = o.plugin;
    if (!o.interface.empty()) c.interface = o.interface;
    if (o.bitrate > 0) c.bitrate = o.bitrate;
    if (o.controlRateHz > 0.0) c.controlRateHz = o.controlRateHz;
    return std::make_unique<CanBackend>(std::move(c));
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

Result<std::unique_ptr<CanBackend>> makeCanBackend(const Manipulator& m,
                                                   const std::string& description,
                                                   const std::string& plugin,
                                                   const std::string& interface) {
  CanOverrides o;
  o.plugin = plugin;
  o.interface = interface;
  return makeCanBackend(m, description, o);
}

}  // namespace vgt::can
