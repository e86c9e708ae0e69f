#pragma once
// The benchmarks' view of a command leaving the control loop: a backend that hands everything
// to another one, and calls `tap` with each command just before that backend takes it.
#include "vgt/hardware/backend.hpp"

#include <functional>
#include <memory>
#include <string>
#include <utility>

namespace vgt::bench {

class CommandTapBackend final : public Backend {
 public:
  using Tap = std::function<void(const JointVector& commanded)>;
  CommandTapBackend(Backend& inner, Tap tap) : inner_(inner), tap_(std::move(tap)) {}
  // Owning the backend it hands to.
  CommandTapBackend(std::unique_ptr<Backend> inner, Tap tap)
      : owned_(std::move(inner)), inner_(*owned_), tap_(std::move(tap)) {}

  std::string name() const override { return inner_.name(); }
  Result<> connect() override { return inner_.connect(); }
  void disconnect() override { inner_.disconnect(); }
  bool readMeasured(JointVector& measured, BackendStatus& status) override {
    return inner_.readMeasured(measured, status);
  }
  void writeCommand(const JointVector& commanded) override {
    tap_(commanded);
    inner_.writeCommand(commanded);
  }
  void quickStop() override { inner_.quickStop(); }
  Result<> resetFault() override { return inner_.resetFault(); }
  Result<> permitRecovery(int joint) override { return inner_.permitRecovery(joint); }

 private:
  std::unique_ptr<Backend> owned_;
  Backend& inner_;
  Tap tap_;
};

}  // namespace vgt::bench
