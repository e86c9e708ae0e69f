#pragma once
// The double-octahedral VGT module (paper Fig. 7) and its virtual extensible gimbal
// (alpha, beta, r). Geometry as fixed by the SERS kinematic conventions (docs/kinematics.md):
// base nodes B_k at radius L0/sqrt(3), mid nodes M_k joined to B_k and B_{k+1} by lower
// longerons and to T_k, T_{k+1} by upper ones, battens L_k joining M_{k-1} and M_k in the
// mid-plane, node offset S, and a top triangle that mirrors the base through the mid-plane.

#include "vgt/element.hpp"

#include <array>

namespace vgt {

struct DoubleOctahedralParams {
  double L0 = 0.0;    // base and top triangle side
  double S = 0.0;     // mid-plane joint offset of the mid nodes
  double L = 0.0;     // longeron length
  double Lmin = 0.0;  // batten limits
  double Lmax = 0.0;
};

// Every node of one module, in the module's base frame.
struct DoubleOctahedralNodes {
  std::array<Eigen::Vector3d, 3> base;   // B_k
  std::array<Eigen::Vector3d, 3> lower;  // where the lower longerons of mid node k meet
  std::array<Eigen::Vector3d, 3> mid;    // M_k, in the mid-plane, where the battens meet
  std::array<Eigen::Vector3d, 3> upper;  // where the upper longerons of mid node k meet
  std::array<Eigen::Vector3d, 3> top;    // T_k
};

class DoubleOctahedralModule final : public ChainElement {
 public:
  DoubleOctahedralModule(std::string name, int moduleNumber, DoubleOctahedralParams params);

  std::string_view type() const override { return "double_octahedral"; }
  int virtualCount() const override { return 3; }
  int realCount() const override { return 3; }
  std::vector<std::string> virtualNames() const override;
  std::vector<std::string> realNames() const override;
  bool realIsAngle(int) const override { return false; }
  bool virtualIsAngle(int k) const override { return k < 2; }
  JointLimits realLimits(int) const override { return {params_.Lmin, params_.Lmax}; }

  void appendSteps(VirtualModel model, int phiOffset, std::vector<ChainStep>& steps) const override;
  KinematicsStatus inverseKinematics(const double* phi, double* real,
                                     double* dRealdPhi) const override;
  KinematicsStatus forwardKinematics(const double* real, double* phi,
                                     const double* guess) const override;
  void neutralVirtual(double* phi) const override;
  bool truss(const double* phi, const Pose& base, const Pose& end, int realOffset,
             ElementTruss& out) const override;

  const DoubleOctahedralParams& params() const { return params_; }
  int moduleNumber() const { return moduleNumber_; }

  // All nodes for a virtual configuration (alpha, beta, r); false if it cannot be assembled.
  bool nodes(const double* phi, DoubleOctahedralNodes& out) const;
  // Extension r of a straight module with all three battens equal to `batten`.
  double straightExtension(double batten) const;
  // The base nodes, which depend on L0 only.
  const std::array<Eigen::Vector3d, 3>& baseNodes() const { return base_; }

 private:
  // The lower joint points and the mid-plane normal for Phi = (alpha, beta, r); false when the
  // module cannot assemble. inverseKinematics() repeats this algebra with its derivatives.
  bool solveLower(double alpha, double beta, double r, std::array<Eigen::Vector3d, 3>& lower,
                  Eigen::Vector3d& normal) const;

  int moduleNumber_;
  DoubleOctahedralParams params_;
  std::array<Eigen::Vector3d, 3> base_;
  // Per mid node j (between B_j and B_{j+1}): chord midpoint, chord direction and the outward
  // radial direction, which picks the assembly mode.
  std::array<Eigen::Vector3d, 3> chordMid_;
  std::array<Eigen::Vector3d, 3> chordDir_;
  std::array<Eigen::Vector3d, 3> outward_;
  double rho2_;  // squared distance from a chord midpoint to a lower joint point
};

// Pose of a module's top plate in its base frame, computed from the real node positions only:
// origin at the top triangle's centroid, x along the top triangle's normal (away from the
// base), z towards T_1. It is the reference the virtual models are checked against.
Pose topPlateFromNodes(const std::array<Eigen::Vector3d, 3>& top);

// Real-truss forward kinematics by solving all 18 member-length constraints of the module for
// the mid and top nodes (Newton's method), without assuming the mirror symmetry the closed
// form uses. It is the paper's "traditional" route, kept as an independent reference and as a
// benchmark baseline. Returns false when it does not converge.
bool solveTrussNodes(const DoubleOctahedralModule& module, const double* battens,
                     DoubleOctahedralNodes& out, int maxIterations = 50);

}  // namespace vgt
