// Integrator check, built against the installed package only:
// 1. the model reproduces the paper's Sec. 4.1 start, where L = {45, 45, 45} gives
//    r1 = 26.64 in and L = {34.62} x 3 gives r2 = 20.72 in;
// 2. a jog through vgt::Runtime, the resolved-rate law and the simulated backend, in virtual
//    time: {P} moves along the commanded axis by rate x time, and no command ever leaves the
//    real joints' limits.
#include <vgt/config.hpp>
#include <vgt/frame.hpp>
#include <vgt/hardware/sim_backend.hpp>
#include <vgt/runtime/clock.hpp>
#include <vgt/runtime/resolved_rate_law.hpp>
#include <vgt/runtime/runtime.hpp>
#include <vgt/version.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

namespace {

bool paperStart(const vgt::Manipulator& m) {
  if (m.realDof() != 8) {
    std::fprintf(stderr, "sers-8dof has %d real joints, expected 8\n", m.realDof());
    return false;
  }
  // Real joints in the core's units: theta1, theta2 in radians, battens in inches.
  vgt::JointVector real(8);
  real << 0.0, vgt::degToRad(1.0), 45.0, 45.0, 45.0, 34.62, 34.62, 34.62;
  vgt::JointVector phi;
  if (m.realToVirtual(real, phi) != vgt::KinematicsStatus::Ok) {
    std::fprintf(stderr, "module forward kinematics failed\n");
    return false;
  }
  const int i1 = m.virtualIndex("r1");
  const int i2 = m.virtualIndex("r2");
  if (i1 < 0 || i2 < 0) {
    std::fprintf(stderr, "sers-8dof has no virtual joints r1 and r2\n");
    return false;
  }
  std::printf("vgt %s: r1 = %.2f in, r2 = %.2f in\n", vgt::kVersion, phi[i1], phi[i2]);
  if (std::fabs(phi[i1] - 26.64) > 0.01 || std::fabs(phi[i2] - 20.72) > 0.01) {
    std::fprintf(stderr, "expected r1 = 26.64 and r2 = 20.72 (paper, Sec. 4.1)\n");
    return false;
  }
  return true;
}

// Runs cycles until `done` holds, at most `cycles` of them.
template <typename Done>
bool stepUntil(vgt::Runtime& rt, int cycles, Done done) {
  vgt::RuntimeSnapshot s;
  for (int k = 0; k < cycles; ++k) {
    rt.snapshot(s);
    if (done(s)) return true;
    rt.step();
  }
  rt.snapshot(s);
  return done(s);
}

bool withinLimits(const vgt::Manipulator& m, const vgt::JointVector& real) {
  if (real.size() != m.realDof()) return false;
  for (int k = 0; k < m.realDof(); ++k)
    if (!(real[k] >= m.realMin()[k] && real[k] <= m.realMax()[k])) return false;
  return true;
}

bool jogThroughTheRuntime(const vgt::Manipulator& m) {
  constexpr double kPeriod = 0.004;   // s
  constexpr double kRate = 2.0;       // in/s along z of {B}
  constexpr int kSteadyCycles = 250;  // 1 s measured, after a first second of jog
  vgt::VirtualClock clock;
  vgt::SimBackend backend(m, clock);
  vgt::ResolvedRateLaw law(m);
  vgt::RuntimeConfig config;
  config.period = kPeriod;
  vgt::Runtime rt(m, backend, law, clock, config);

  if (const vgt::Result<> connected = rt.connect(); !connected) {
    std::fprintf(stderr, "Runtime::connect: %s\n", connected.error().c_str());
    return false;
  }
  if (!stepUntil(rt, 500, [](const vgt::RuntimeSnapshot& s) { return s.connected; })) {
    std::fprintf(stderr, "no feedback from the simulated backend\n");
    return false;
  }
  rt.enable();
  if (!stepUntil(rt, 500,
                 [](const vgt::RuntimeSnapshot& s) { return s.mode == vgt::Mode::Enabled; })) {
    std::fprintf(stderr, "the runtime did not enable\n");
    return false;
  }

  vgt::Twist twist = vgt::Twist::Zero();
  twist[2] = kRate;
  vgt::RuntimeSnapshot s;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  bool limitsKept = true;
  for (int k = 0; k < 2 * kSteadyCycles; ++k) {
    // A held button: refreshed well inside the deadman.
    if (k % 10 == 0) rt.jogCartesian(twist, vgt::ControlFrame::base());
    rt.step();
    rt.snapshot(s);
    if (k == kSteadyCycles - 1) from = s.pose.translation();
    if (s.mode != vgt::Mode::Jogging) {
      std::fprintf(stderr, "cycle %d: the jog ended (mode %d, %s)\n", k, static_cast<int>(s.mode),
                   s.faultText);
      return false;
    }
    limitsKept = limitsKept && withinLimits(m, s.realCommanded);
  }
  rt.stopMotion();
  stepUntil(rt, 100, [](const vgt::RuntimeSnapshot& x) { return x.mode == vgt::Mode::Enabled; });

  const Eigen::Vector3d moved = s.pose.translation() - from;
  const double expected = kRate * kSteadyCycles * kPeriod;
  std::printf("jog through the runtime: {P} moved (%.4f, %.4f, %.4f) in, expected (0, 0, %.4f)\n",
              moved.x(), moved.y(), moved.z(), expected);
  bool ok = true;
  if (std::fabs(moved.z() - expected) > 0.01 * expected ||
      std::hypot(moved.x(), moved.y()) > 1e-3) {
    std::fprintf(stderr, "{P} did not move by rate x time along z of {B}\n");
    ok = false;
  }
  if (!limitsKept || backend.refusedCommands() != 0) {
    std::fprintf(stderr, "a command left the real joints' limits (%d refused by the backend)\n",
                 backend.refusedCommands());
    ok = false;
  }
  if (!withinLimits(m, backend.truePositions())) {
    std::fprintf(stderr, "a real joint stands outside its limits\n");
    ok = false;
  }
  return ok;
}

}  // namespace

int main() {
  try {
    const auto m = vgt::loadManipulator("sers-8dof");
    const bool start = paperStart(*m);
    const bool jog = jogThroughTheRuntime(*m);
    return start && jog ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
