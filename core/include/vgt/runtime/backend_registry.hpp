#pragma once
// Backends chosen by name at startup (`--backend sim`, the default, or `--backend can`). The
// core knows only "sim"; the Qt-based CAN backend (core/can) registers "can" itself, so that
// vgt::core never depends on Qt. Registration and creation happen at startup, before any
// runtime runs; they are thread-safe all the same.

#include "vgt/hardware/backend.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/runtime/clock.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vgt {

struct BackendOptions {
  // The manipulator description as given at startup (a built-in name or a file path): a bus
  // backend reads its hardware section (e.g. `hardware.can`) from it.
  std::string configDescription;
  // CAN: plugin ("socketcan", "virtualcan"), interface ("can0"), bitrate (bit/s). Empty or 0
  // keeps the value of the config's hardware.can section.
  std::string canPlugin;
  std::string canInterface;
  int canBitrate = 0;
  double period = 1.0 / 250.0;  // the control period, s (the SYNC period of a bus backend)
  // Anything else, by name (e.g. "seed", "noise" for sim).
  std::map<std::string, std::string> extra;
};

using BackendFactory = std::function<std::unique_ptr<Backend>(
    const Manipulator&, const Clock&, const BackendOptions&, std::string* error)>;

// Replaces any factory of the same name.
void registerBackend(const std::string& name, BackendFactory factory);
// Null (with the reason in *error) for an unknown name or a factory that fails.
std::unique_ptr<Backend> createBackend(const std::string& name, const Manipulator& manipulator,
                                       const Clock& clock, const BackendOptions& options,
                                       std::string* error);
std::vector<std::string> backendNames();

}  // namespace vgt
