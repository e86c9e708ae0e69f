#include "vgt/elements/planar_truss_module.hpp"

#include <cmath>

namespace vgt {

PlanarTrussModule::PlanarTrussModule(std::string name, int moduleNumber, PlanarTrussParams params)
    : ChainElement(std::move(name)), moduleNumber_(moduleNumber), params_(params) {}

std::vector<std::string> PlanarTrussModule::virtualNames() const {
  const std::string n = std::to_string(moduleNumber_);
  return {"d1_" + n, "d2_" + n, "theta_" + n};
}

std::vector<std::string> PlanarTrussModule::realNames() const {
  const std::string n = std::to_string(moduleNumber_);
  return {"L1" + n, "L2" + n, "L3" + n};
}

void PlanarTrussModule::appendSteps(VirtualModel, int phiOffset,
                                    std::vector<ChainStep>& steps) const {
  const StepMotion motions[3] = {StepMotion::TransX, StepMotion::TransY, StepMotion::RotZ};
  for (int k = 0; k < 3; ++k) {
    ChainStep s;
    s.motion = motions[k];
    s.index[0] = phiOffset + k;
    steps.push_back(s);
  }
}

std::array<Eigen::Vector3d, 4> PlanarTrussModule::nodes(const double* phi) const {
  const double h = params_.L0 / 2.0, s = std::sin(phi[2]), c = std::cos(phi[2]);
  return {Eigen::Vector3d(0.0, -h, 0.0), Eigen::Vector3d(0.0, h, 0.0),
          Eigen::Vector3d(phi[0] + h * s, phi[1] - h * c, 0.0),
          Eigen::Vector3d(phi[0] - h * s, phi[1] + h * c, 0.0)};
}

KinematicsStatus PlanarTrussModule::inverseKinematics(const double* phi, double* real,
                                                      double* dRealdPhi) const {
  // NaN fails every comparison below, so it would otherwise come back as Ok.
  if (!std::isfinite(phi[0]) || !std::isfinite(phi[1]) || !std::isfinite(phi[2]))
    return KinematicsStatus::Unassemblable;
  const auto n = nodes(phi);
  const double h = params_.L0 / 2.0, s = std::sin(phi[2]), c = std::cos(phi[2]);
  const Eigen::Vector3d e[3] = {n[2] - n[0], n[3] - n[1], n[3] - n[0]};
  // d(node)/d(theta) for C (L1) and D (L2, L3).
  const Eigen::Vector3d dTheta[3] = {
      {h * c, h * s, 0.0}, {-h * c, -h * s, 0.0}, {-h * c, -h * s, 0.0}};
  for (int k = 0; k < 3; ++k) {
    real[k] = e[k].norm();
    if (real[k] < 1e-9) return KinematicsStatus::Unassemblable;
    if (dRealdPhi) {
      dRealdPhi[0 * 3 + k] = e[k].x() / real[k];
      dRealdPhi[1 * 3 + k] = e[k].y() / real[k];
      dRealdPhi[2 * 3 + k] = e[k].dot(dTheta[k]) / real[k];
    }
  }
  // The moving member must stay on the far side of the base member.
  if (n[2].x() <= 0.0 || n[3].x() <= 0.0) return KinematicsStatus::Unassemblable;
  return KinematicsStatus::Ok;
}

KinematicsStatus PlanarTrussModule::forwardKinematics(const double* real, double* phi,
                                                      const double*) const {
  const double L0 = params_.L0, h = L0 / 2.0;
  const double L1 = real[0], L2 = real[1], L3 = real[2];
  if (!(L1 > 0.0 && L2 > 0.0 && L3 > 0.0)) return KinematicsStatus::Unassemblable;
  // An infinite length turns the triangle solutions below into NaN, which passes the
  // "<= 0" checks and would come back as Ok.
  if (!std::isfinite(L1) || !std::isfinite(L2) || !std::isfinite(L3))
    return KinematicsStatus::Unassemblable;
  // D from A (distance L3) and B (distance L2), on the +x side.
  const double alongAB = (L3 * L3 - L2 * L2 + L0 * L0) / (2.0 * L0);
  const double dx2 = L3 * L3 - alongAB * alongAB;
  if (dx2 <= 0.0) return KinematicsStatus::Unassemblable;
  const Eigen::Vector2d A(0.0, -h), B(0.0, h);
  const Eigen::Vector2d D(std::sqrt(dx2), -h + alongAB);
  // C from A (distance L1) and D (distance L0), on the side of A-D away from B.
  const Eigen::Vector2d w = (D - A) / L3;
  const double along = (L1 * L1 - L0 * L0 + L3 * L3) / (2.0 * L3);
  const double q2 = L1 * L1 - along * along;
  if (q2 <= 0.0) return KinematicsStatus::Unassemblable;
  Eigen::Vector2d perp(w.y(), -w.x());
  if (perp.dot(B - A) > 0.0) perp = -perp;
  const Eigen::Vector2d C = A + along * w + std::sqrt(q2) * perp;
  if (C.x() <= 0.0) return KinematicsStatus::Unassemblable;
  const Eigen::Vector2d centre = 0.5 * (C + D), cd = D - C;
  phi[0] = centre.x();
  phi[1] = centre.y();
  phi[2] = std::atan2(-cd.x(), cd.y());
  return KinematicsStatus::Ok;
}

void PlanarTrussModule::neutralVirtual(double* phi) const {
  phi[0] = 0.5 * (params_.Lmin + params_.Lmax);
  phi[1] = 0.0;
  phi[2] = 0.0;
}

bool PlanarTrussModule::truss(const double* phi, const Pose& base, const Pose&, int realOffset,
                              ElementTruss& out) const {
  out.clear();
  const auto n = nodes(phi);
  int id[4];
  for (int k = 0; k < 4; ++k) id[k] = out.addNode(base * n[k]);
  out.addMember(id[0], id[1], MemberKind::Rigid);
  out.addMember(id[2], id[3], MemberKind::Rigid);
  out.addMember(id[0], id[2], MemberKind::Actuator, realOffset + 0);
  out.addMember(id[1], id[3], MemberKind::Actuator, realOffset + 1);
  out.addMember(id[0], id[3], MemberKind::Actuator, realOffset + 2);
  return true;
}

}  // namespace vgt
