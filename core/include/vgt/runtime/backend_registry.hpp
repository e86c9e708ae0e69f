#pragma once
// Backends chosen by name at startup (`--backend sim`, the default, or `--backend can`). The
// core knows only "sim"; a backend that lives in a library of its own (the Qt-based CAN
// backend, core/can) registers itself, so that vgt::core depends on none of them and knows
// none of their settings. Registration and creation happen at startup, before any runtime
// runs; they are thread-safe all the same.

#include "vgt/hardware/backend.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/runtime/clock.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vgt {

// What every backend is made with, plus its own settings by name.
struct BackendOptions {
  // The manipulator description as given at startup (a built-in name or a file path): a bus
  // backend reads its hardware section from it.
  std::string configDescription;
  double period = 1.0 / 250.0;  // the control period, s (the SYNC period of a bus backend)
  // The backend's own settings, by name, interpreted (and checked) by its factory. "sim":
  // "seed", "noise"; the others document theirs where they register.
  std::map<std::string, std::string> parameters;
};

// A factory fails with a message that names the backend and the setting at fault.
using BackendFactory = std::function<Result<std::unique_ptr<Backend>>(
    const Manipulator&, const Clock&, const BackendOptions&)>;

// Replaces any factory of the same name.
void registerBackend(const std::string& name, BackendFactory factory);
// Fails for an unknown name (listing the names available) or a factory that fails.
Result<std::unique_ptr<Backend>> createBackend(const std::string& name,
                                               const Manipulator& manipulator, const Clock& clock,
                                               const BackendOptions& options);
std::vector<std::string> backendNames();

}  // namespace vgt
