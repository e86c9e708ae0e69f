#include "vgt/can/can_backend.hpp"
#include "vgt/runtime/backend_registry.hpp"

namespace vgt::can {

void registerCanBackend() {
  registerBackend("can",
                  [](const Manipulator& m, const Clock&, const BackendOptions& o,
                     std::string* error) -> std::unique_ptr<Backend> {
                    if (o.configDescription.empty()) {
                      if (error)
                        *error =
                            "can backend: no manipulator description to read hardware.can from";
                      return nullptr;
                    }
                    CanOverrides c;
                    c.plugin = o.canPlugin;
                    c.interface = o.canInterface;
                    c.bitrate = o.canBitrate;
                    c.controlRateHz = o.period > 0.0 ? 1.0 / o.period : 0.0;
                    return makeCanBackend(m, o.configDescription, c, error);
                  });
}

}  // namespace vgt::can
