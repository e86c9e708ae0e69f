#pragma once
// The planar 3-dof truss module of the paper's Fig. 3, in its base frame's x-y plane. The base
// member A-B and the moving member C-D are rigid, of length L0, centred on the module axis;
// the actuators are L1 = |A C|, L2 = |B D| and the diagonal L3 = |A D|. Its virtual serial
// model (Fig. 3b) is d1 along x, d2 along y and theta about z, which place and turn the
// moving member's centre.

#include "vgt/element.hpp"

#include <array>

namespace vgt {

struct PlanarTrussParams {
  double L0 = 0.0;
  double Lmin = 0.0;
  double Lmax = 0.0;
};

class PlanarTrussModule final : public ChainElement {
 public:
  PlanarTrussModule(std::string name, int moduleNumber, PlanarTrussParams params);

  std::string_view type() const override { return "planar_truss"; }
  int virtualCount() const override { return 3; }
  int realCount() const override { return 3; }
  std::vector<std::string> virtualNames() const override;
  std::vector<std::string> realNames() const override;
  bool realIsAngle(int) const override { return false; }
  bool virtualIsAngle(int k) const override { return k == 2; }
  JointLimits realLimits(int) const override { return {params_.Lmin, params_.Lmax}; }

  void appendSteps(VirtualModel model, int phiOffset, std::vector<ChainStep>& steps) const override;
  KinematicsStatus inverseKinematics(const double* phi, double* real,
                                     double* dRealdPhi) const override;
  KinematicsStatus forwardKinematics(const double* real, double* phi,
                                     const double* guess) const override;
  void neutralVirtual(double* phi) const override;
  bool truss(const double* phi, const Pose& base, const Pose& end, int realOffset,
             ElementTruss& out) const override;

  const PlanarTrussParams& params() const { return params_; }
  // Nodes A, B, C, D in the module frame.
  std::array<Eigen::Vector3d, 4> nodes(const double* phi) const;

 private:
  int moduleNumber_;
  PlanarTrussParams params_;
};

}  // namespace vgt
