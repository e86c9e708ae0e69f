#include "vgt/can/can_backend.hpp"
#include "vgt/runtime/backend_registry.hpp"

#include <exception>

namespace vgt::can {

void registerCanBackend() {
  registerBackend("can", [](const Manipulator& m, const Clock&, const BackendOptions& o,
                            std::string* error) -> std::unique_ptr<Backend> {
    if (o.configDescription.empty()) {
      if (error) *error = "can backend: no manipulator description to read hardware.can from";
      return nullptr;
    }
    try {
      CanConfig c = loadCanConfig(o.configDescription, m);
      if (!o.canPlugin.empty()) c.plugin = o.canPlugin;
      if (!o.canInterface.empty()) c.interface = o.canInterface;
      if (o.canBitrate > 0) c.bitrate = o.canBitrate;
      return std::make_unique<CanBackend>(std::move(c));
    } catch (const std::exception& e) {
      if (error) *error = e.what();
      return nullptr;
    }
  });
}

}  // namespace vgt::can
