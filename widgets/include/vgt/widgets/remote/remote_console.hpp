#pragma once
// The console's third ConsoleBackend: a vgt-runtime in another process or on another machine,
// over DDS (console_wire.hpp; docs/distributed.md). The views read and command it exactly as
// they do the in-process RuntimeConsole.
//
// What it adds: the control authority (takeControl(): until this console holds control, the
// runtime refuses its commands, E-stop excepted, and logs them), a heartbeat (sent from
// snapshot(), so a console whose UI thread is frozen is as silent as one that was killed), and
// the link: with no state from the runtime for kLinkTimeout, the state says "link lost" and is
// not connected.
//
// Threads: the UI thread's only, like every ConsoleBackend. Nothing blocks: the DDS takes
// return at once, and the writers keep the last samples (keep-last history).

#include "vgt/dds/participant.hpp"
#include "vgt/manipulator.hpp"
#include "vgt/result.hpp"
#include "vgt/widgets/console_model.hpp"
#include "vgt/widgets/remote/console_wire.hpp"

#include <memory>
#include <string>

namespace vgt::remote {

struct RemoteOptions {
  std::string runtime;       // its name on the domain (vgt-runtime --name)
  std::string console;       // this console's id; empty: host, pid and a random number
  std::string operatorName;  // empty: user@host
  dds_domainid_t domain = DDS_DOMAIN_DEFAULT;
  std::string configXml;        // Cyclone's configuration; empty: CYCLONEDDS_URI or defaults
  double connectTimeout = 5.0;  // s, to find the runtime and receive its description
};

class RemoteConsole final : public gui::ConsoleBackend {
 public:
  // Joins the domain and waits (up to connectTimeout) for the runtime's description. Fails
  // with why: no runtime of that name answered, or its description does not load.
  static Result<std::unique_ptr<RemoteConsole>> connect(const RemoteOptions& options);
  ~RemoteConsole() override;
  RemoteConsole(const RemoteConsole&) = delete;
  RemoteConsole& operator=(const RemoteConsole&) = delete;

  // The manipulator the runtime runs, from its description.
  std::shared_ptr<const Manipulator> manipulator() const;
  const std::string& consoleId() const;
  const std::string& runtimeName() const;
  // Who holds control, as the last state said, and whether it is this console.
  AuthorityView authority() const;
  bool holdsControl() const;
  bool linkLost() const;

  void takeControl() override;
  void releaseControl() override;
  void setExternalInput(bool on) override;

  bool snapshot(gui::ConsoleState& out) override;
  void enable(bool on) override;
  void estop() override;
  void acknowledge(std::uint64_t eventId) override;
  void reset() override;
  void permitRecovery(int realJoint) override;
  void setSpeedOverride(double fraction) override;
  void setJogFrame(const ControlFrame& frame, const std::string& name) override;
  void setLimitMode(LimitMode mode) override;
  void setNullSpace(gui::NullSpaceObjective objective, double gain) override;
  void setCell(ObstacleSet cell, const std::string& source) override;
  void setClearance(double inches) override;
  void jogCartesian(const Twist& unitRate) override;
  void jogVirtual(int joint, double unitRate) override;
  void jogReal(int joint, double unitRate) override;
  void stepCartesian(int component, double delta) override;
  void stepVirtual(int joint, double delta) override;
  void stepReal(int joint, double delta) override;
  void moveTo(const MoveTarget& target) override;
  void playProgram(std::shared_ptr<const Program> program, int fromIndex, bool singleStep) override;
  void refreshHold() override;
  void stopMotion() override;
  void holdLost(const std::string& why) override;
  void noteWarning(const std::string& text) override;

 private:
  struct Impl;
  explicit RemoteConsole(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> d_;
};

}  // namespace vgt::remote
