// Integrator check: the installed vgt::core reproduces the paper's Sec. 4.1 start, where
// L = {45, 45, 45} gives r1 = 26.64 in and L = {34.62} x 3 gives r2 = 20.72 in.
#include <vgt/config.hpp>
#include <vgt/version.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

int main() {
  try {
    auto m = vgt::loadManipulator("sers-8dof");
    if (m->realDof() != 8) {
      std::fprintf(stderr, "sers-8dof has %d real joints, expected 8\n", m->realDof());
      return 1;
    }
    // Real joints in the core's units: theta1, theta2 in radians, battens in inches.
    vgt::JointVector real(8);
    real << 0.0, vgt::degToRad(1.0), 45.0, 45.0, 45.0, 34.62, 34.62, 34.62;
    vgt::JointVector phi;
    const vgt::KinematicsStatus status = m->realToVirtual(real, phi).status;
    if (status != vgt::KinematicsStatus::Ok) {
      std::fprintf(stderr, "module forward kinematics failed\n");
      return 1;
    }
    const int i1 = m->virtualIndex("r1");
    const int i2 = m->virtualIndex("r2");
    if (i1 < 0 || i2 < 0) {
      std::fprintf(stderr, "sers-8dof has no virtual joints r1 and r2\n");
      return 1;
    }
    const double r1 = phi[i1];
    const double r2 = phi[i2];
    std::printf("vgt %s: r1 = %.2f in, r2 = %.2f in\n", vgt::kVersion, r1, r2);
    const bool ok = std::fabs(r1 - 26.64) <= 0.01 && std::fabs(r2 - 20.72) <= 0.01;
    if (!ok) std::fprintf(stderr, "expected r1 = 26.64 and r2 = 20.72 (paper, Sec. 4.1)\n");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
