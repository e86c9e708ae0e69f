#include "vgt/widgets/console_state_from_snapshot.hpp"

#include "vgt/controller/clearance.hpp"

#include <string>

namespace vgt::gui {

Pose frameInBase(const ControlFrame& frame, const Pose& tool) {
  switch (frame.kind) {
    case ControlFrame::Kind::Base:
      return Pose::Identity();
    case ControlFrame::Kind::Tool:
      return tool;
    case ControlFrame::Kind::User:
      return frame.pose;
  }
  return Pose::Identity();
}

void fillFromSnapshot(const Manipulator& m, const RuntimeSnapshot& r, const ObstacleSet& cell,
                      double clearance, const ControlFrame& frame, ConsoleState& s) {
  s.connected = r.connected;
  s.time = r.time;
  s.manipulator = m.name();
  s.mode = r.mode;
  s.estopLatched = r.estop;
  s.faultReason = r.mode == Mode::Fault ? std::string(r.faultText) : std::string();
  auto realName = [&m](int j) {
    return j >= 0 && j < m.realDof() ? m.realNames()[static_cast<std::size_t>(j)] : std::string();
  };
  s.recoverableJoint = r.recoverableJoint;
  s.recoveryJoint = r.recoveryJoint;
  s.recoverableName = realName(r.recoverableJoint);
  s.recoveryName = realName(r.recoveryJoint);
  s.phi = r.phi;
  s.realCommanded = r.realCommanded;
  s.realMeasured = r.realMeasured;
  s.realMin = m.realMin();
  s.realMax = m.realMax();
  s.toolInBase = r.pose;
  s.frame = frame;
  s.frameInBase = frameInBase(frame, r.pose);
  s.sigmaMin = r.sigmaMin;
  s.conditionNumber = r.conditionNumber;
  const bool havePhi = r.phi.size() == m.virtualDof();
  s.paperDiscrepancy =
      havePhi ? (m.chain(VirtualModel::Paper).forward(r.phi).translation() - r.pose.translation())
                    .norm()
              : 0.0;
  s.unfollowed = r.unfollowable;
  s.taskMask = m.task().mask;
  s.speedOverride = r.speedOverride;
  s.programIndex = r.programIndex;
  s.cell = cell;
  s.clearance = clearance;
  // The readout's nearest pair, on the configuration the truss is in (display rate, UI
  // thread: the loop keeps its own allocation-free measure).
  s.nearest = Clearance{};
  s.nearestMember.clear();
  s.nearestObstacle.clear();
  if (!cell.obstacles.empty() && havePhi) {
    const TrussGeometry g = m.geometry(r.phi);
    s.nearest = trussClearance(g, cell.obstacles);
    s.nearestMember = memberName(m, g, s.nearest.member);
    s.nearestObstacle = s.nearest.valid() && s.nearest.obstacle >= 0 &&
                                static_cast<std::size_t>(s.nearest.obstacle) < cell.names.size()
                            ? cell.names[static_cast<std::size_t>(s.nearest.obstacle)]
                            : std::string();
  }
}

}  // namespace vgt::gui
