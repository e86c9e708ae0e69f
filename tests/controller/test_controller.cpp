// Resolved-rate controller. Every expectation is checked against an independent
// computation (the chain's own FK and Jacobian, finite differences, module IK through the
// Manipulator, JacobiSVD), never against numbers copied from the controller.
#include "vgt/config.hpp"
#include "vgt/controller/controller.hpp"

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include <cmath>
#include <functional>
#include <iostream>
#include <memory>

using namespace vgt;

namespace {

struct Rig {
  std::unique_ptr<Manipulator> m;
  std::unique_ptr<ResolvedRateController> c;
};

Rig makeRig(const std::string& config, ControllerSettings s = {}) {
  Rig r;
  r.m = loadManipulator(config);
  r.c = std::make_unique<ResolvedRateController>(*r.m, s);
  return r;
}

// The task rows of ^P J at phi, from the chain directly.
Eigen::MatrixXd taskJacobian(const Manipulator& m, VirtualModel model, const JointVector& phi) {
  Pose pose;
  Jacobian jb;
  m.chain(model).evaluate(phi, pose, jb);
  Eigen::MatrixXd jp(6, m.virtualDof());
  const Eigen::Matrix3d rt = pose.linear().transpose();
  jp.topRows(3) = rt * jb.topRows(3);
  jp.bottomRows(3) = rt * jb.bottomRows(3);
  Eigen::MatrixXd out(m.task().count(), m.virtualDof());
  int r = 0;
  for (int c = 0; c < 6; ++c)
    if ((m.task().mask >> c) & 1U) out.row(r++) = jp.row(c);
  return out;
}

double limitMeasure(const Manipulator& m, const JointVector& real) {
  double h = 0.0;
  for (int i = 0; i < m.realDof(); ++i) {
    const double mid = 0.5 * (m.realMin()[i] + m.realMax()[i]),
                 half = 0.5 * (m.realMax()[i] - m.realMin()[i]);
    h += std::pow((real[i] - mid) / half, 2);
  }
  return h;
}

double manipulabilitySvd(const Manipulator& m, VirtualModel model, const JointVector& phi) {
  const Eigen::MatrixXd j = taskJacobian(m, model, phi);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j);
  return svd.singularValues().prod();
}

// Distance of the real truss (from Manipulator::geometry) to a sphere, by dense sampling of
// every member: independent of the controller's closed forms.
double sampledSphereDistance(const Manipulator& m, const JointVector& phi, const Eigen::Vector3d& c,
                             double radius) {
  const TrussGeometry g = m.geometry(phi);
  double d = 1e300;
  for (const auto& mem : g.members) {
    for (int k = 0; k <= 200; ++k) {
      const Eigen::Vector3d p = g.nodes[static_cast<std::size_t>(mem.a)] +
                                (k / 200.0) * (g.nodes[static_cast<std::size_t>(mem.b)] -
                                               g.nodes[static_cast<std::size_t>(mem.a)]);
      d = std::min(d, (p - c).norm() - radius);
    }
  }
  return d;
}

// A configuration away from the paper's start, where SERS is well conditioned.
JointVector sersWorkPose(const Manipulator& m) {
  JointVector real = *m.startReal;
  real[1] = degToRad(30.0);
  real[2] = 47.0;
  real[3] = 43.0;
  real[5] = 36.0;
  real[7] = 33.0;
  JointVector phi;
  EXPECT_EQ(m.realToVirtual(real, phi), KinematicsStatus::Ok);
  return phi;
}

}  // namespace

TEST(Controller, NullSpaceMotionKeepsToolStill) {
  for (const char* config : {"sers-8dof", "sers-6dof", "planar-12dof", "hyper-30dof"}) {
    SCOPED_TRACE(config);
    ControllerSettings s;
    s.driftGain = 0.0;  // only the homogeneous solution moves
    s.limits.mode = LimitMode::Stop;
    s.nullspace.ones = 0.05;
    s.nullspace.limits =
        5.0;  // combined: sers-6dof's one redundant direction is nearly orthogonal to 1
    Rig r = makeRig(config, s);
    // Away from the built-in starts: SERS's is nearly singular, and at the straight starts the
    // objectives' gradients lie in the row space of J by symmetry (no null-space motion at all).
    JointVector real = *r.m->startReal;
    for (int i = 0; i < real.size(); ++i)
      if (!r.m->realIsAngle(i)) real[i] += 0.8 * std::sin(2.3 * i + 0.5);
    if (r.m->realIsAngle(1)) real[1] = degToRad(30.0);
    ASSERT_EQ(r.c->resetFromReal(real), KinematicsStatus::Ok);
    for (int k = 0; k < 20; ++k) {
      const JointVector phi0 = r.c->state().phi;
      const StepResult& res = r.c->stepHold(0.01);
      ASSERT_EQ(res.status.code, StepCode::Ok);
      const JointVector dPhi = res.phiRate;
      const Eigen::VectorXd jd =
          taskJacobian(*r.m, VirtualModel::Exact, phi0) * Eigen::VectorXd(dPhi);
      EXPECT_LT(jd.norm(), 1e-9);
      EXPECT_GT(dPhi.norm(), 1e-4);  // it does move
    }
  }
}

TEST(Controller, SnsStepsFollowTheScaledTaskExactly) {
  // The paper's run with sns and a null-space objective: J dPhi = s * x in every step
  // (undamped, no drift correction), although actuators are being held at their limits and
  // the objective runs: neither the held actuators' rates nor the objective leak into {P}.
  ControllerSettings s = ControllerSettings::paper();
  s.limits.mode = LimitMode::Sns;
  s.nullspace.ones = 0.1;
  Rig r = makeRig("sers-8dof", s);
  const Twist rate = (Twist() << 0, 0, 6.5, 0, 0, 0).finished();
  int saturatedSteps = 0;
  for (int k = 0; k < 2000; ++k) {
    const JointVector phi0 = r.c->state().phi;
    const Pose p0 = r.c->state().pose;
    const StepResult& res = r.c->stepCartesian(rate, ControlFrame::base(), 0.01);
    if (!res.moved) break;
    bool clamped = false;  // a step that ended exactly on a limit was corrected in real space
    for (int i = 0; i < r.m->realDof(); ++i)
      clamped |= res.real[i] == r.m->realMin()[i] || res.real[i] == r.m->realMax()[i];
    if (clamped) continue;
    saturatedSteps += res.saturatedCount > 0;
    Twist xp;
    xp << p0.linear().transpose() * rate.head<3>(), p0.linear().transpose() * rate.tail<3>();
    Eigen::VectorXd x(5);
    x << xp[0], xp[1], xp[2], xp[4], xp[5];
    const Eigen::VectorXd jd =
        taskJacobian(*r.m, VirtualModel::Paper, phi0) * Eigen::VectorXd(res.phiRate);
    ASSERT_LT((jd - res.taskScale * x).norm(), 1e-8)
        << "step " << k << " saturated " << res.saturatedCount;
  }
  EXPECT_GT(saturatedSteps, 10);
}

TEST(Controller, SingularValuesMatchSvd) {
  Rig r = makeRig("sers-8dof");
  r.c->reset(sersWorkPose(*r.m));
  for (int k = 0; k < 50; ++k) {
    const StepResult& res = r.c->stepCartesian((Twist() << 1, 0.5, -1, 0, 0.02, 0.01).finished(),
                                               ControlFrame::base(), 0.01);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(taskJacobian(*r.m, VirtualModel::Exact, res.phi));
    const auto& sv = svd.singularValues();
    EXPECT_NEAR(res.sigmaMin, sv.minCoeff(), 1e-9 * sv.maxCoeff());
    EXPECT_NEAR(res.sigmaMax, sv.maxCoeff(), 1e-9 * sv.maxCoeff());
    EXPECT_NEAR(res.manipulability, sv.prod(), 1e-8 * sv.prod());
    EXPECT_NEAR(res.conditionNumber, sv.maxCoeff() / sv.minCoeff(),
                1e-6 * sv.maxCoeff() / sv.minCoeff());
  }
}

TEST(Controller, DampingRisesOnlyNearSingularity) {
  // A two-link planar arm (10 in links) controlling x and y of its tip: stretched out
  // (theta2 = 0) it is exactly singular.
  const std::string text = R"({
    "format": "vgt-manipulator", "version": 1, "name": "two-link",
    "units": {"length": "in", "angle": "deg"},
    "chain": [
      {"type": "revolute", "name": "q1", "dh": {"alpha": 0, "a": 0, "d": 0}, "limits": {"min": -170, "max": 170}},
      {"type": "revolute", "name": "q2", "dh": {"alpha": 0, "a": 10, "d": 0}, "limits": {"min": -170, "max": 170}},
      {"type": "static", "name": "link2", "xyz": [10, 0, 0]}
    ],
    "tool": {"xyz": [0, 0, 0], "rpy": [0, 0, 0], "controlled": ["vx", "vy"]}
  })";
  const auto m = parseManipulator(text, "two-link");
  const Twist outward = (Twist() << 1, 0, 0, 0, 0, 0).finished();
  for (double q2deg : {0.0, 0.5, 2.0, 60.0}) {
    SCOPED_TRACE(q2deg);
    ControllerSettings s;
    s.damping.sigmaThreshold = 1.0;  // in/rad: sigma_min = 10 sin(q2) here, roughly
    s.damping.maxDamping = 0.5;
    s.driftGain = 0.0;
    ResolvedRateController c(*m, s);
    JointVector phi(2);
    phi << 0.3, degToRad(q2deg);
    ASSERT_EQ(c.reset(phi), KinematicsStatus::Ok);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(taskJacobian(*m, VirtualModel::Exact, phi));
    EXPECT_NEAR(c.state().sigmaMin, svd.singularValues().minCoeff(), 1e-9);
    const StepResult& r = c.stepCartesian(outward, ControlFrame::tool(), 0.001);
    if (c.state().sigmaMin >= 1.0 || q2deg == 60.0) {
      EXPECT_EQ(r.damping, 0.0);
    } else {
      EXPECT_GT(r.damping, 0.0);
    }
    // Bounded: at most |x| / (2 lambda_max) from the DLS bound sigma / (sigma^2 + lambda^2).
    EXPECT_LE(r.phiRate.norm(), 1.0 / (2 * 0.5) * 1.0001 + (q2deg == 60.0 ? 1.0 : 0.0));
  }
  // The paper's undamped pseudoinverse refuses the exactly singular J.
  ResolvedRateController paper(*m, ControllerSettings::paper());
  JointVector phi(2);
  phi << 0.3, 0.0;
  ASSERT_EQ(paper.reset(phi), KinematicsStatus::Ok);
  EXPECT_EQ(paper.stepCartesian(outward, ControlFrame::tool(), 0.01).status.code,
            StepCode::Singular);
}

TEST(Controller, ObjectivesImproveTheirMeasures) {
  // (a) ones: H = sum Phi grows; (b) limits: the quadratic limit measure falls; (c) manip:
  // sqrt(det J J^T) grows; (d) obstacles: the truss moves away from a sphere. {P} holds.
  const auto run = [](ControllerSettings s, const std::function<double(const Rig&)>& measure,
                      bool increase, const std::vector<Obstacle>& obstacles = {}) {
    s.limits.mode = LimitMode::Sns;
    s.obstacles = obstacles;
    Rig r = makeRig("sers-8dof", s);
    r.c->reset(sersWorkPose(*r.m));
    const Pose p0 = r.c->state().pose;
    const double before = measure(r);
    for (int k = 0; k < 300; ++k) r.c->stepHold(0.01);
    const double after = measure(r);
    EXPECT_LT((r.c->state().pose.translation() - p0.translation()).norm(), 1e-3);
    if (increase) {
      EXPECT_GT(after, before + 1e-6) << before << " -> " << after;
    } else {
      EXPECT_LT(after, before - 1e-6) << before << " -> " << after;
    }
    return std::pair{before, after};
  };
  ControllerSettings s;
  s.nullspace.ones = 0.1;
  run(
      s, [](const Rig& r) { return r.c->state().phi.sum(); }, true);
  s = {};
  s.nullspace.limits = 5.0;
  run(
      s, [](const Rig& r) { return limitMeasure(*r.m, r.c->state().real); }, false);
  s = {};
  s.nullspace.manipulability = 0.5;
  run(
      s,
      [](const Rig& r) { return manipulabilitySvd(*r.m, VirtualModel::Exact, r.c->state().phi); },
      true);
  // A sphere just beside module 2, inside the influence distance.
  Rig probe = makeRig("sers-8dof");
  probe.c->reset(sersWorkPose(*probe.m));
  const TrussGeometry g = probe.m->geometry(probe.c->state().phi);
  const Eigen::Vector3d node = g.nodes[g.nodes.size() - 5];
  const Eigen::Vector3d centre = node + Eigen::Vector3d(0, 0, 4.0);
  s = {};
  s.nullspace.obstacles = 2.0;
  s.nullspace.obstacleInfluence = 6.0;
  run(s, [&](const Rig& r) { return sampledSphereDistance(*r.m, r.c->state().phi, centre, 2.0); },
      true, {SphereObstacle{centre, 2.0}});
}

TEST(Controller, ObstacleDistanceMatchesSampling) {
  Rig r = makeRig("sers-8dof");
  const Eigen::Vector3d c(150, 10, 20);
  ControllerSettings s;
  s.obstacles = {SphereObstacle{c, 3.0}};
  r.c->setSettings(s);
  EXPECT_NEAR(r.c->obstacleDistance(), sampledSphereDistance(*r.m, r.c->state().phi, c, 3.0), 0.05);
  // Box and capsule against the point-distance definitions.
  BoxObstacle box;
  box.pose = Pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  box.pose.translation() = Eigen::Vector3d(1, 2, 3);
  box.halfExtents = Eigen::Vector3d(1, 2, 0.5);
  const Obstacle ob = box;
  const Eigen::Vector3d p(5, -3, 4), q(-4, 6, 2);
  double sampled = 1e300;
  for (int k = 0; k <= 20000; ++k)
    sampled =
        std::min(sampled, distanceToObstacle(ob, Eigen::Vector3d(p + (k / 20000.0) * (q - p))));
  EXPECT_NEAR(distanceToObstacle(ob, p, q), sampled, 1e-3);
  const Obstacle cap = CapsuleObstacle{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 10), 1.0};
  EXPECT_NEAR(distanceToObstacle(cap, Eigen::Vector3d(5, -1, 3), Eigen::Vector3d(5, 1, 3)), 4.0,
              1e-12);
  EXPECT_NEAR(distanceToObstacle(cap, Eigen::Vector3d(3, 0, 12), Eigen::Vector3d(3, 0, 20)),
              std::sqrt(13.0) - 1.0, 1e-12);
}

TEST(Controller, JoggingOneAxisHoldsTheOthers) {
  // +z in {B} for 2 s: x, y and the controlled orientation stay put; without drift correction
  // the open-loop integration error is visibly larger (so the correction is what holds them).
  const auto drift = [](double gain) {
    ControllerSettings s;
    s.driftGain = gain;
    Rig r = makeRig("sers-8dof", s);
    r.c->reset(sersWorkPose(*r.m));
    const Pose p0 = r.c->state().pose;
    for (int k = 0; k < 200; ++k)
      r.c->stepCartesian((Twist() << 0, 0, 3.0, 0, 0, 0).finished(), ControlFrame::base(), 0.01);
    const Pose p1 = r.c->state().pose;
    if (gain > 0.0) {
      EXPECT_NEAR(p1.translation().z() - p0.translation().z(), 6.0, 1e-3);
    }
    const double lateral = (p1.translation() - p0.translation()).head<2>().norm();
    // Controlled orientation: the direction of x_P (rotation about x_P is free).
    const double tilt =
        std::acos(std::clamp(p1.linear().col(0).dot(p0.linear().col(0)), -1.0, 1.0));
    return std::pair{lateral, tilt};
  };
  const auto [lateral, tilt] = drift(5.0);
  EXPECT_LT(lateral, 1e-4);
  EXPECT_LT(tilt, 1e-5);
  const auto [lateralOpen, tiltOpen] = drift(0.0);
  std::cout << "drift after 6 in along z: closed loop " << lateral << " in, " << tilt
            << " rad; open loop " << lateralOpen << " in, " << tiltOpen << " rad\n";
  EXPECT_GT(lateralOpen, 10 * lateral);  // the correction is what holds them
}

TEST(Controller, UnfollowablePartIsRotationAboutToolX) {
  Rig r = makeRig("sers-8dof");
  r.c->reset(sersWorkPose(*r.m));
  EXPECT_FALSE(r.c->followable(TaskComponent::Wx, ControlFrame::tool()));
  EXPECT_TRUE(r.c->followable(TaskComponent::Wy, ControlFrame::tool()));
  EXPECT_TRUE(r.c->followable(TaskComponent::Vx, ControlFrame::base()));
  const Twist w = (Twist() << 0, 0, 0, 0.1, 0.2, 0.3).finished();
  const Eigen::Vector3d xp = r.c->state().pose.linear().col(0);
  const StepResult& res = r.c->stepCartesian(w, ControlFrame::base(), 0.01);
  Twist expected = Twist::Zero();
  expected.tail<3>() = w.tail<3>().dot(xp) * xp;
  EXPECT_LT((res.unfollowable - expected).norm(), 1e-12);
  // And the arm's rotation about x_P is not what was asked: only the followable part is.
}

TEST(Controller, RealJointJogHoldsTheOtherActuators) {
  ControllerSettings s;
  Rig r = makeRig("sers-8dof", s);
  r.c->reset(sersWorkPose(*r.m));
  const int j = r.m->realIndex("L21");
  ASSERT_GE(j, 0);
  const JointVector before = r.c->state().real;
  for (int k = 0; k < 10; ++k) r.c->stepRealJoint(j, 0.5, 0.01);
  const JointVector after = r.c->state().real;
  JointVector check;
  ASSERT_EQ(r.m->virtualToReal(r.c->state().phi, check), KinematicsStatus::Ok);
  for (int i = 0; i < r.m->realDof(); ++i) {
    EXPECT_NEAR(check[i], after[i], 1e-9);
    if (i == j) {
      EXPECT_NEAR(after[i] - before[i], 0.05, 1e-12);
    } else {
      EXPECT_NEAR(after[i], before[i], 1e-9);
    }
  }
  // A virtual joint jog holds the other virtual joints.
  const JointVector phi0 = r.c->state().phi;
  r.c->stepVirtualJoint(3, 0.1, 0.01);
  for (int i = 0; i < r.m->virtualDof(); ++i)
    EXPECT_NEAR(r.c->state().phi[i] - phi0[i], i == 3 ? 0.001 : 0.0, 1e-12);
}

TEST(Controller, RealJogStopsAtLimit) {
  for (LimitMode mode : {LimitMode::Stop, LimitMode::Scale, LimitMode::Sns}) {
    ControllerSettings s;
    s.limits.mode = mode;
    Rig r = makeRig("sers-8dof", s);
    const int j = r.m->realIndex("L32");
    StepResult last;
    for (int k = 0; k < 2000; ++k) {
      last = r.c->stepRealJoint(j, -3.0, 0.01);
      if (last.status.code == StepCode::JointLimit) break;
    }
    EXPECT_EQ(last.status.code, StepCode::JointLimit);
    EXPECT_EQ(r.c->limitLabel(last), "L32 min");
    EXPECT_GE(r.c->state().real[j], r.m->realMin()[j]);
    if (mode != LimitMode::Stop) {
      EXPECT_NEAR(r.c->state().real[j], r.m->realMin()[j], 1e-12);
    }
  }
}

TEST(Controller, ScaleModeSlowsDownAndStopsAtTheLimit) {
  ControllerSettings s;
  s.limits.mode = LimitMode::Scale;
  Rig r = makeRig("sers-8dof", s);
  const int v = r.m->virtualIndex("r2");
  double firstRate = 0.0, lastRate = 0.0;
  StepResult res;
  for (int k = 0; k < 5000; ++k) {
    res = r.c->stepVirtualJoint(v, -2.0, 0.01);
    if (k == 0) firstRate = std::abs(res.phiRate[v]);
    if (res.moved) lastRate = std::abs(res.phiRate[v]);
    if (res.status.code == StepCode::JointLimit && !res.moved) break;
  }
  ASSERT_EQ(res.status.code, StepCode::JointLimit);
  EXPECT_LT(lastRate, 0.5 * firstRate);  // it slowed down on the way in
  const int j = res.status.joint;
  ASSERT_GE(j, 0);
  const double bound = res.status.atMax ? r.m->realMax()[j] : r.m->realMin()[j];
  EXPECT_NEAR(r.c->state().real[j], bound, 1e-9);
}

TEST(Controller, SnsGoesFartherThanStop) {
  // The paper's run (Sec. 4.1): +z at 6.5 in/s in {B} from the paper's start.
  const auto travel = [](LimitMode mode) {
    ControllerSettings s = ControllerSettings::paper();
    s.limits.mode = mode;
    Rig r = makeRig("sers-8dof", s);
    double path = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d p = r.c->state().pose.translation();
      const StepResult& res = r.c->stepCartesian((Twist() << 0, 0, 6.5, 0, 0, 0).finished(),
                                                 ControlFrame::base(), 0.01);
      for (int i = 0; i < r.m->realDof(); ++i) {
        EXPECT_GE(res.real[i], r.m->realMin()[i]);
        EXPECT_LE(res.real[i], r.m->realMax()[i]);
      }
      path += (res.pose.translation() - p).norm();
      if (res.status.code != StepCode::Ok) break;
    }
    return path;
  };
  const double stop = travel(LimitMode::Stop), sns = travel(LimitMode::Sns);
  EXPECT_GT(stop, 1.0);
  EXPECT_GT(sns, stop + 5.0) << "stop " << stop << " sns " << sns;
}

TEST(Controller, PositionControlArrivesWithinAccelerationLimits) {
  ControllerSettings s;
  s.motion.linearSpeed = 4.0;
  s.motion.linearAccel = 8.0;
  s.motion.angularSpeed = degToRad(10);
  s.motion.angularAccel = degToRad(20);
  Rig r = makeRig("sers-8dof", s);
  r.c->reset(sersWorkPose(*r.m));
  const Pose start = r.c->state().pose;
  // 6 in along y of {P} and 5 deg about z of {P}: a target in the tool frame.
  Pose delta = Pose::Identity();
  delta.translation() = Eigen::Vector3d(0, 6, 0);
  delta.linear() = Eigen::AngleAxisd(degToRad(5), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ASSERT_TRUE(r.c->setTarget(delta, ControlFrame::tool()));
  const Pose goal = start * delta;
  const double dt = 0.01;
  Twist previous = Twist::Zero();
  bool reached = false;
  double peak = 0.0;
  for (int k = 0; k < 2000 && !reached; ++k) {
    const StepResult& res = r.c->stepToTarget(dt);
    ASSERT_NE(res.status.code, StepCode::JointLimit);
    const Twist d = res.commanded - previous;
    EXPECT_LE(d.head<3>().norm(), s.motion.linearAccel * dt * (1 + 1e-9) + 1e-12) << k;
    EXPECT_LE(d.tail<3>().norm(), s.motion.angularAccel * dt * (1 + 1e-9) + 1e-12) << k;
    EXPECT_LE(res.commanded.head<3>().norm(), s.motion.linearSpeed * (1 + 1e-9));
    peak = std::max(peak, res.commanded.head<3>().norm());
    previous = res.commanded;
    reached = res.status.code == StepCode::TargetReached;
  }
  ASSERT_TRUE(reached);
  EXPECT_LT(previous.norm(), 1e-12);  // at rest
  EXPECT_GT(peak, 0.9 * s.motion.linearSpeed);
  const Pose end = r.c->state().pose;
  EXPECT_LT((end.translation() - goal.translation()).norm(), 1e-3);
  // The controlled orientation: x_P's direction.
  EXPECT_LT((end.linear().col(0) - goal.linear().col(0)).norm(), 1e-4);

  // A joint-vector target.
  JointVector phiGoal = r.c->state().phi;
  phiGoal[0] += 0.1;
  phiGoal[4] -= 1.0;
  ASSERT_TRUE(r.c->setTarget(phiGoal));
  reached = false;
  JointVector prevRate = JointVector::Zero(r.m->virtualDof());
  for (int k = 0; k < 3000 && !reached; ++k) {
    const StepResult& res = r.c->stepToTarget(dt);
    reached = res.status.code == StepCode::TargetReached;
    (void)prevRate;
  }
  ASSERT_TRUE(reached);
  EXPECT_LT((r.c->state().phi - phiGoal).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Controller, AJointTargetOnALimitIsReachedNotStoppedShort) {
  // The SERS starts with theta2 on its minimum (1 deg), so every waypoint taught there has a
  // target on that limit. Going back to it arrives, in stop mode too, and never goes below.
  ControllerSettings s;
  s.limits.mode = LimitMode::Stop;
  Rig r = makeRig("sers-8dof", s);
  ASSERT_EQ(r.c->resetFromReal(*r.m->startReal), KinematicsStatus::Ok);
  const int theta2 = r.m->realIndex("theta2");
  ASSERT_GE(theta2, 0);
  const JointVector home = r.c->state().phi;
  ASSERT_NEAR(r.c->state().real[theta2], r.m->realMin()[theta2], 1e-12);
  for (int k = 0; k < 250; ++k)
    r.c->stepCartesian((Twist() << 0, 0, 6.5, 0, 0, 0).finished(), ControlFrame::base(), 0.004);
  ASSERT_GT(r.c->state().real[theta2], r.m->realMin()[theta2] + degToRad(1.0));
  ASSERT_TRUE(r.c->setTarget(home));
  StepCode last = StepCode::Ok;
  for (int k = 0; k < 5000 && last == StepCode::Ok; ++k) {
    last = r.c->stepToTarget(0.004).status.code;
    ASSERT_GE(r.c->state().real[theta2], r.m->realMin()[theta2]);
  }
  EXPECT_EQ(last, StepCode::TargetReached) << toString(last) << " " << r.c->limitLabel();
  EXPECT_LT((r.c->state().phi - home).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Controller, ToolFrameRatesAreRotatedByEq4) {
  // A tool-frame rate equals the base-frame rate R v: both give the same first step.
  Rig a = makeRig("sers-8dof"), b = makeRig("sers-8dof");
  a.c->reset(sersWorkPose(*a.m));
  b.c->reset(sersWorkPose(*b.m));
  const Twist vTool = (Twist() << 1, 2, -1, 0, 0.01, 0.02).finished();
  const Eigen::Matrix3d r = a.c->state().pose.linear();
  const Twist vBase = rotateTwist(r, vTool);
  const StepResult& ra = a.c->stepCartesian(vTool, ControlFrame::tool(), 0.01);
  const StepResult& rb = b.c->stepCartesian(vBase, ControlFrame::base(), 0.01);
  EXPECT_LT((ra.phi - rb.phi).norm(), 1e-12);
  // User frame with the same orientation as {P}.
  Rig c = makeRig("sers-8dof");
  c.c->reset(sersWorkPose(*c.m));
  Pose user = Pose::Identity();
  user.linear() = r;
  user.translation() = Eigen::Vector3d(10, 20, 30);
  EXPECT_LT((c.c->stepCartesian(vTool, ControlFrame::user(user), 0.01).phi - rb.phi).norm(), 1e-12);
  // And the motion is as commanded: J dPhi = ^P x for the controlled rows (finite difference
  // of the chain's FK over the step).
  Rig d = makeRig("sers-8dof");
  ControllerSettings s;
  s.driftGain = 0.0;
  d.c->setSettings(s);
  d.c->reset(sersWorkPose(*d.m));
  const Pose p0 = d.c->state().pose;
  const StepResult& rd = d.c->stepCartesian(vBase, ControlFrame::base(), 1e-5);
  const Eigen::Vector3d v = (rd.pose.translation() - p0.translation()) / 1e-5;
  EXPECT_LT((v - vBase.head<3>()).norm(), 1e-4);
}

namespace {

// The obstacle objective measures the members the geometry draws: its distance is the nearest
// of them, computed here member by member from Manipulator::geometry.
TEST(Controller, ObstacleDistanceIsThatOfTheNearestGeometryMember) {
  for (const char* config : {"sers-8dof", "hyper-30dof"}) {
    Rig r = makeRig(config);
    const JointVector phi = r.c->state().phi;
    const Eigen::Vector3d tip = r.m->chain(VirtualModel::Exact).forward(phi).translation();
    BoxObstacle box;
    box.pose.translation() = tip + Eigen::Vector3d(3, -4, 5);
    box.halfExtents = Eigen::Vector3d(1, 2, 1.5);
    ControllerSettings s;
    s.obstacles = {SphereObstacle{tip + Eigen::Vector3d(0, 8, 0), 2.0}, box,
                   CapsuleObstacle{Eigen::Vector3d(0, 0, -30), Eigen::Vector3d(40, 0, -30), 1.0}};
    ASSERT_TRUE(r.c->setSettings(s));
    const TrussGeometry g = r.m->geometry(phi);
    double nearest = 1e300;
    for (const auto& ob : s.obstacles)
      for (const auto& mem : g.members)
        nearest = std::min(nearest, distanceToObstacle(ob, g.nodes[static_cast<std::size_t>(mem.a)],
                                                       g.nodes[static_cast<std::size_t>(mem.b)]));
    EXPECT_NEAR(r.c->obstacleDistance(), nearest, 1e-12) << config;
  }
}

}  // namespace
