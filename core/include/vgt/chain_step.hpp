#pragma once
// One elementary step of a virtual serial chain: a fixed transform followed by a motion about
// or along one local axis. The motion's value is a function of the virtual joints Phi, either
// linear (most joints, and the doubled r_i of a double-octahedral module) or the dependent
// twist tau(alpha, beta) of the exact module model.

#include "vgt/types.hpp"

namespace vgt {

enum class StepMotion { None, RotX, RotY, RotZ, TransX, TransY, TransZ };

enum class StepSource {
  Linear,          // q = offset + weight * Phi[index[0]]
  DependentTwist,  // q = 2 atan(tan(Phi[index[0]]/2) tan(Phi[index[1]]/2))
};

struct ChainStep {
  Pose fixed = Pose::Identity();
  StepMotion motion = StepMotion::None;
  StepSource source = StepSource::Linear;
  int index[2] = {-1, -1};
  double weight = 1.0;
  double offset = 0.0;

  bool revolute() const {
    return motion == StepMotion::RotX || motion == StepMotion::RotY || motion == StepMotion::RotZ;
  }
  bool moves() const { return motion != StepMotion::None; }
};

// The step's local axis as a unit vector (x, y or z).
inline Eigen::Vector3d stepAxis(StepMotion m) {
  switch (m) {
    case StepMotion::RotX:
    case StepMotion::TransX:
      return Eigen::Vector3d::UnitX();
    case StepMotion::RotY:
    case StepMotion::TransY:
      return Eigen::Vector3d::UnitY();
    case StepMotion::RotZ:
    case StepMotion::TransZ:
      return Eigen::Vector3d::UnitZ();
    case StepMotion::None:
      break;
  }
  return Eigen::Vector3d::Zero();
}

// The dependent twist of a double-octahedral module (see docs/kinematics.md) and its partial
// derivatives with respect to alpha and beta.
struct TwistValue {
  double tau;
  double dAlpha;
  double dBeta;
};

inline TwistValue twistOf(double alpha, double beta) {
  const double ta = std::tan(alpha / 2.0);
  const double tb = std::tan(beta / 2.0);
  const double u = ta * tb;
  const double k = 1.0 / (1.0 + u * u);
  // d/dx tan(x/2) = (1 + tan^2(x/2)) / 2, and d atan(u) = du / (1 + u^2); the factor 2 cancels.
  return {2.0 * std::atan(u), k * tb * (1.0 + ta * ta), k * ta * (1.0 + tb * tb)};
}

}  // namespace vgt
