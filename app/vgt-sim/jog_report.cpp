#include "jog_report.hpp"

#include "cli.hpp"

#include <algorithm>
#include <cmath>

namespace vgt::cli {

nlohmann::json poseJson(const Pose& pose) {
  // Roll-pitch-yaw as in the config format: R = RotZ(yaw) RotY(pitch) RotX(roll).
  const Eigen::Matrix3d r = pose.linear();
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const Eigen::Vector3d p = pose.translation();
  return {{"x", p.x()},
          {"y", p.y()},
          {"z", p.z()},
          {"roll", radToDeg(roll)},
          {"pitch", radToDeg(pitch)},
          {"yaw", radToDeg(yaw)}};
}

void addClearanceReport(nlohmann::json& out, const Manipulator& m, const JointVector& phi,
                        const ObstacleSet& cell, double clearance, const Clearance& smallest,
                        const StepStatus& clearanceStop) {
  const TrussGeometry truss = m.geometry(phi);
  auto obstacleName = [&](int k) -> nlohmann::json {
    if (k < 0 || static_cast<std::size_t>(k) >= cell.names.size()) return nullptr;
    return cell.names[static_cast<std::size_t>(k)];
  };
  out["clearance"] = clearance;
  out["smallest_clearance"] =
      smallest.valid() ? nlohmann::json{{"distance", smallest.distance},
                                        {"member", memberName(m, truss, smallest.member)},
                                        {"obstacle", obstacleName(smallest.obstacle)}}
                       : nlohmann::json(nullptr);
  out["clearance_stop"] =
      clearanceStop.code == StepCode::Clearance
          ? nlohmann::json{{"member", memberName(m, truss, clearanceStop.member)},
                           {"member_index", clearanceStop.member},
                           {"obstacle", obstacleName(clearanceStop.obstacle)},
                           {"obstacle_index", clearanceStop.obstacle}}
          : nlohmann::json(nullptr);
}

nlohmann::json jogReport(const JogOptions& o, const Manipulator& m, const JogOutcome& outcome,
                         const StepResult& last) {
  nlohmann::json out;
  out["config"] = m.name();
  out["model"] = o.model;
  out["limits"] = o.limits;
  out["frame"] = o.frame;
  out["dt"] = o.dt;
  out["t_end"] = static_cast<double>(outcome.movedSteps) * o.dt;
  out["stop_reason"] = outcome.stopReason;
  out["limit"] = outcome.limit.empty() ? nlohmann::json(nullptr) : nlohmann::json(outcome.limit);
  out["travel"] = outcome.travel;
  out["virtual"] = virtualByName(m, last.phi);
  out["real"] = realByName(m, last.real);
  out["pose"] = poseJson(last.pose);
  out["sigma_min"] = last.sigmaMin;
  return out;
}

}  // namespace vgt::cli
