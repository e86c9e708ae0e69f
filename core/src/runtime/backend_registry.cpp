#include "vgt/runtime/backend_registry.hpp"

#include "vgt/hardware/sim_backend.hpp"

#include <mutex>

namespace vgt {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, BackendFactory> factories;
  Registry() {
    factories["sim"] = [](const Manipulator& m, const Clock& clock, const BackendOptions& o,
                          std::string* error) -> std::unique_ptr<Backend> {
      SimBackendOptions so;
      try {
        if (auto it = o.extra.find("seed"); it != o.extra.end()) so.seed = std::stoull(it->second);
        if (auto it = o.extra.find("noise"); it != o.extra.end())
          so.lengthNoise = std::stod(it->second);
      } catch (const std::exception&) {
        if (error) *error = "sim backend: seed and noise must be numbers";
        return nullptr;
      }
      return std::make_unique<SimBackend>(m, clock, so);
    };
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void registerBackend(const std::string& name, BackendFactory factory) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::unique_ptr<Backend> createBackend(const std::string& name, const Manipulator& manipulator,
                                       const Clock& clock, const BackendOptions& options,
                                       std::string* error) {
  BackendFactory f;
  {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    auto it = r.factories.find(name);
    if (it == r.factories.end()) {
      if (error) {
        *error = "unknown backend \"" + name + "\"; available:";
        for (const auto& [n, unused] : r.factories) *error += " " + n;
      }
      return nullptr;
    }
    f = it->second;
  }
  return f(manipulator, clock, options, error);
}

std::vector<std::string> backendNames() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, unused] : r.factories) names.push_back(n);
  return names;
}

}  // namespace vgt
