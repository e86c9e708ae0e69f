// The safety property of the controller: in every limit mode and with every objective, no
// real actuator is ever commanded outside its limits. Seeded random jogs, 1e5 steps per
// built-in config. Each step is checked against the limits and against the Manipulator's own
// module inverse kinematics (the commanded L must be L(Phi)).
#include "vgt/config.hpp"
#include "vgt/controller/controller.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace vgt;

namespace {

class NeverOutsideLimits : public ::testing::TestWithParam<const char*> {};

TEST_P(NeverOutsideLimits, RandomJogs) {
  const auto m = loadManipulator(GetParam());
  ResolvedRateController c(*m);
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const int n = m->virtualDof(), nr = m->realDof();
  const JointVector& lo = m->realMin();
  const JointVector& hi = m->realMax();
  constexpr long kSteps = 100000;
  constexpr int kSegment = 100;  // steps per random command
  long limitStops = 0, saturations = 0, checked = 0;
  JointVector check;
  // An obstacle near the start pose so that the obstacle objective acts.
  const Eigen::Vector3d tip = c.state().pose.translation();
  for (long seg = 0; seg < kSteps / kSegment; ++seg) {
    ControllerSettings s;
    s.model = u01(rng) < 0.5 ? VirtualModel::Exact : VirtualModel::Paper;
    s.damping.mode = u01(rng) < 0.8 ? DampingMode::Adaptive : DampingMode::Paper;
    const double pick = u01(rng);
    s.limits.mode = pick < 0.25 ? LimitMode::Stop : pick < 0.5 ? LimitMode::Scale : LimitMode::Sns;
    // Objectives: cheap ones often, the finite-difference ones now and then.
    if (u01(rng) < 0.4) s.nullspace.ones = 0.5 * u(rng);
    if (u01(rng) < 0.4) s.nullspace.limits = 5.0 * u01(rng);
    if (u01(rng) < 0.08) s.nullspace.manipulability = u01(rng);
    if (u01(rng) < 0.08) {
      s.nullspace.obstacles = 5.0 * u01(rng);
      s.obstacles = {SphereObstacle{tip + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 20.0, 5.0}};
    }
    s.driftGain = u01(rng) < 0.2 ? 0.0 : 10.0 * u01(rng);
    s.motion.rampJogs = u01(rng) < 0.3;
    c.setSettings(s);
    // Faster than the speed limits on purpose: the clamps are part of what is tested.
    Twist rate;
    for (int k = 0; k < 6; ++k) rate[k] = (k < 3 ? 30.0 : 1.0) * u(rng);
    const double kind = u01(rng);
    const int vj = static_cast<int>(u01(rng) * n) % n, rj = static_cast<int>(u01(rng) * nr) % nr;
    const double jointRate = 5.0 * u(rng);
    const double dt = 0.004 + 0.02 * u01(rng);
    if (kind > 0.9) {
      JointVector goal = c.state().phi;
      for (int i = 0; i < n; ++i) goal[i] += 0.3 * u(rng);
      c.setTarget(goal);
    } else if (kind > 0.85) {
      Pose d = Pose::Identity();
      d.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10.0;
      c.setTarget(d, ControlFrame::tool());
    }
    for (int k = 0; k < kSegment; ++k) {
      const StepResult* r;
      if (kind < 0.45)
        r = &c.stepCartesian(rate, ControlFrame::base(), dt);
      else if (kind < 0.6)
        r = &c.stepCartesian(rate, ControlFrame::tool(), dt);
      else if (kind < 0.7)
        r = &c.stepVirtualJoint(vj, jointRate, dt);
      else if (kind < 0.8)
        r = &c.stepRealJoint(rj, jointRate, dt);
      else if (kind < 0.85)
        r = &c.stepHold(dt);
      else
        r = &c.stepToTarget(dt);
      limitStops += r->status.code == StepCode::JointLimit;
      saturations += r->saturatedCount > 0;
      for (int i = 0; i < nr; ++i) {
        ASSERT_GE(r->real[i], lo[i])
            << m->realNames()[static_cast<std::size_t>(i)] << " segment " << seg;
        ASSERT_LE(r->real[i], hi[i])
            << m->realNames()[static_cast<std::size_t>(i)] << " segment " << seg;
      }
      ++checked;
    }
    // The commanded L is what module IK gives for Phi (checked once per segment: it is the
    // costlier check and the state only changes through the same commit path).
    ASSERT_EQ(m->virtualToReal(c.state().phi, check), KinematicsStatus::Ok);
    ASSERT_LT((check - c.state().real).cwiseAbs().maxCoeff(), 1e-8) << "segment " << seg;
  }
  EXPECT_EQ(checked, kSteps);
  // The test must have pushed against the limits, or it proves nothing.
  EXPECT_GT(limitStops, 100);
  EXPECT_GT(saturations, 100);
  std::cout << GetParam() << ": " << checked << " steps, " << limitStops << " limit stops, "
            << saturations << " steps with saturated actuators\n";
}

INSTANTIATE_TEST_SUITE_P(BuiltIn, NeverOutsideLimits,
                         ::testing::Values("sers-8dof", "sers-6dof", "planar-12dof", "hyper-30dof"),
                         [](const auto& p) {
                           std::string s = p.param;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

}  // namespace
