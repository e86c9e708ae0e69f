#include "vgt/can/can_backend.hpp"
#include "vgt/runtime/backend_registry.hpp"

#include <charconv>

namespace vgt::can {

void registerCanBackend() {
  registerBackend(
      "can",
      [](const Manipulator& m, const Clock&,
         const BackendOptions& o) -> Result<std::unique_ptr<Backend>> {
        if (o.configDescription.empty())
          return fail("can backend: no manipulator description to read hardware.can from");
        CanOverrides c;
        if (auto it = o.parameters.find("plugin"); it != o.parameters.end()) c.plugin = it->second;
        if (auto it = o.parameters.find("interface"); it != o.parameters.end())
          c.interface = it->second;
        if (auto it = o.parameters.find("bitrate"); it != o.parameters.end()) {
          const std::string& v = it->second;
          const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), c.bitrate);
          if (ec != std::errc() || end != v.data() + v.size() || c.bitrate <= 0)
            return fail("can backend: bitrate \"" + v + "\" is not a positive number of bit/s");
        }
        c.controlRateHz = o.period > 0.0 ? 1.0 / o.period : 0.0;
        auto made = makeCanBackend(m, o.configDescription, c);
        if (!made) return fail(made.error());
        return std::unique_ptr<Backend>(std::move(made).value());
      });
}

}  // namespace vgt::can
