#include "vgt/runtime/backend_registry.hpp"

#include "vgt/hardware/sim_backend.hpp"

#include <mutex>

namespace vgt {
namespace {

Result<std::unique_ptr<Backend>> makeSim(const Manipulator& m, const Clock& clock,
                                         const BackendOptions& o) {
  SimBackendOptions so;
  try {
    if (auto it = o.parameters.find("seed"); it != o.parameters.end())
      so.seed = std::stoull(it->second);
    if (auto it = o.parameters.find("noise"); it != o.parameters.end())
      so.lengthNoise = std::stod(it->second);
  } catch (const std::exception&) {
    return fail("sim backend: seed and noise must be numbers");
  }
  return std::unique_ptr<Backend>(std::make_unique<SimBackend>(m, clock, so));
}

struct Registry {
  std::mutex mutex;
  std::map<std::string, BackendFactory> factories;
  Registry() { factories["sim"] = makeSim; }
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

Result<std::unique_ptr<Backend>> createBackend(const std::string& name,
                                               const Manipulator& manipulator, const Clock& clock,
                                               const BackendOptions& options) {
  BackendFactory f;
  {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    auto it = r.factories.find(name);
    if (it == r.factories.end()) {
      std::string error = "unknown backend \"" + name + "\"; available:";
      for (const auto& [n, unused] : r.factories) error += " " + n;
      return fail(error);
    }
    f = it->second;
  }
  return f(manipulator, clock, options);
}

std::vector<std::string> backendNames() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, unused] : r.factories) names.push_back(n);
  return names;
}

}  // namespace vgt
