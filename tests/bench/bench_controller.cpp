// One control step of the resolved-rate controller against its baselines:
//  - Step/<config>: FK, Jacobian, DLS, the joint-limit objective, module IK and the limit check
//    (LimitMode::Scale), on sers-8dof, hyper-30dof and a 100-dof chain built here;
//  - Sns/<config>: the same with LimitMode::Sns;
//  - KdlPinv/KdlPinvNso/<config>: Orocos KDL's JntToJac + ChainIkSolverVel_pinv(_nso) on the
//    same virtual chain (a KDL chain of its fixed frames and elementary joints; the coupling of
//    the r and tau columns applied to the joint values);
//  - ObstacleCap/<config>: Step/<config> with the obstacle objective on and kMaxObstacles
//    obstacles, one of them within the influence distance (the worst case: every obstacle is
//    measured 2n + 1 times for the central differences);
//  - Cell/sers-8dof, CellNoClearance/sers-8dof: Sns/sers-8dof from the description's start
//    with the example cell (resources/configs/obstacles/sers-cell.json), with the hard
//    minimum clearance of 2 in, and with the clearance at minus infinity (the per-member
//    distances are still measured for StepResult::clearance, no constraint rows are built);
//    NoCell/sers-8dof is the same motion without a cell; CellEngaged/sers-8dof with a
//    clearance of 5.7 in, which the motion (5.52 in from the valve at its nearest without it)
//    runs into: rows, gradients and saturation in the null space (held_steps: the fraction
//    of steps with a member held at the clearance);
//  - Traditional/sers-8dof: the paper's Eq. 2, a Jacobian of the real truss by central
//    differences of the real-truss FK (solveTrussNodes for every module).
// The ratios are printed after the run, from the medians of this same run.
#include "controller/task_spectrum.hpp"
#include "vgt/config.hpp"
#include "vgt/controller/controller.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/elements/double_octahedral_module.hpp"
#include "vgt/elements/serial_joint.hpp"

#include <benchmark/benchmark.h>
#include <kdl/chain.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainiksolvervel_pinv_nso.hpp>

#include <Eigen/SVD>

#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <type_traits>

using namespace vgt;

namespace {

// 33 double-octahedral modules (the SERS tip module) after a revolute joint: 100 virtual dof.
std::unique_ptr<Manipulator> chain100() {
  std::vector<std::unique_ptr<ChainElement>> el;
  el.push_back(std::make_unique<SerialJoint>("theta1", SerialJoint::Kind::Revolute, DhRow{},
                                             JointLimits{-3.1, 3.1}));
  for (int k = 1; k <= 33; ++k)
    el.push_back(std::make_unique<DoubleOctahedralModule>(
        "module" + std::to_string(k), k, DoubleOctahedralParams{27.7, 3.7, 26.3, 29.5, 39.3}));
  auto m = std::make_unique<Manipulator>("chain-100dof", std::move(el), Pose::Identity(),
                                         TaskSelection{0x37});
  JointVector real(m->realDof());
  real[0] = 0.0;
  for (int i = 1; i < real.size(); ++i) real[i] = 34.0 + 0.3 * std::sin(1.7 * i);
  m->startReal = real;
  return m;
}

std::unique_ptr<Manipulator> load(const std::string& name) {
  return name == "chain-100dof" ? chain100() : loadManipulator(name);
}

struct Fixture {
  std::unique_ptr<Manipulator> m;
  std::unique_ptr<ResolvedRateController> c;
};

Fixture makeFixture(const std::string& name, LimitMode mode) {
  Fixture f;
  f.m = load(name);
  ControllerSettings s;
  s.limits.mode = mode;
  s.nullspace.limits = 1.0;
  f.c = std::make_unique<ResolvedRateController>(*f.m, s);
  // Away from SERS's nearly singular start.
  JointVector real = *f.m->startReal;
  for (int i = 0; i < real.size(); ++i)
    if (!f.m->realIsAngle(i)) real[i] += 0.8 * std::sin(2.3 * i + 0.5);
  if (f.m->realIsAngle(1)) real[1] = degToRad(30.0);
  f.c->resetFromReal(real);
  return f;
}

void stepBench(benchmark::State& state, const std::string& name, LimitMode mode) {
  Fixture f = makeFixture(name, mode);
  const JointVector start = f.c->state().phi;
  const Twist up = (Twist() << 0.5, -0.3, 2.0, 0, 0.01, 0).finished();
  long k = 0;
  for (auto _ : state) {
    // Back and forth, so that the benchmark never runs into a limit and stops.
    const double sign = ((k++ / 100) % 2) ? -1.0 : 1.0;
    const StepResult& r = f.c->stepCartesian(sign * up, ControlFrame::base(), 0.004);
    benchmark::DoNotOptimize(r.phi.data());
  }
  f.c->reset(start);
}

// The step at the obstacle cap. Thirds of spheres, boxes and capsules, all far away but one
// sphere next to the tip module, so that the objective's differences run every cycle.
void obstacleCapBench(benchmark::State& state, const std::string& name) {
  Fixture f = makeFixture(name, LimitMode::Scale);
  ControllerSettings s = f.c->settings();
  s.nullspace.obstacles = 1.0;
  const Eigen::Vector3d tip =
      f.m->chain(VirtualModel::Exact).forward(f.c->state().phi).translation();
  s.obstacles.push_back(
      SphereObstacle{tip + Eigen::Vector3d(0, 0, s.nullspace.obstacleInfluence), 2.0});
  for (std::size_t k = 1; k < kMaxObstacles; ++k) {
    const Eigen::Vector3d c(1000.0 + 10.0 * static_cast<double>(k % 32),
                            10.0 * static_cast<double>((k / 32) % 32), -500.0);
    switch (k % 3) {
      case 0:
        s.obstacles.push_back(SphereObstacle{c, 3.0});
        break;
      case 1: {
        BoxObstacle b;
        b.pose.translation() = c;
        b.halfExtents = Eigen::Vector3d(2.0, 3.0, 4.0);
        s.obstacles.push_back(b);
        break;
      }
      default:
        s.obstacles.push_back(CapsuleObstacle{c, c + Eigen::Vector3d(5.0, 0, 0), 1.5});
        break;
    }
  }
  if (!f.c->setSettings(s)) {
    state.SkipWithError("the controller refused kMaxObstacles obstacles");
    return;
  }
  if (!(f.c->obstacleDistance() < s.nullspace.obstacleInfluence)) {
    state.SkipWithError(
        "no obstacle within the influence distance: the worst case is not measured");
    return;
  }
  const JointVector start = f.c->state().phi;
  const Twist up = (Twist() << 0.5, -0.3, 2.0, 0, 0.01, 0).finished();
  long k = 0;
  for (auto _ : state) {
    const double sign = ((k++ / 100) % 2) ? -1.0 : 1.0;
    const StepResult& r = f.c->stepCartesian(sign * up, ControlFrame::base(), 0.004);
    benchmark::DoNotOptimize(r.phi.data());
  }
  state.counters["obstacles"] = static_cast<double>(s.obstacles.size());
  f.c->reset(start);
}

// Sns from the description's start (the Sec. 4.1 start the example cell is drawn around),
// back and forth along {P}'s y and z: the tip module passes the valve.
void cellBench(benchmark::State& state, bool withCell, double clearance) {
  const auto m = loadManipulator("sers-8dof");
  ControllerSettings s;
  s.limits.mode = LimitMode::Sns;
  s.nullspace.limits = 1.0;
  if (withCell)
    s.obstacles =
        loadObstacles(std::string(VGT_SOURCE_DIR) + "/resources/configs/obstacles/sers-cell.json");
  s.clearance = clearance;
  ResolvedRateController c(*m, s);
  const JointVector start = c.state().phi;
  const Twist move = (Twist() << 0, 3.0, 2.0, 0, 0, 0).finished();
  long k = 0, held = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (auto _ : state) {
    const double sign = ((k++ / 200) % 2) ? -1.0 : 1.0;
    const StepResult& r = c.stepCartesian(sign * move, ControlFrame::base(), 0.004);
    nearest = std::min(nearest, r.clearance.distance);
    held += r.status.member >= 0 ? 1 : 0;
    benchmark::DoNotOptimize(r.phi.data());
  }
  if (withCell) {
    state.counters["nearest_in"] = nearest;
    state.counters["held_steps"] = static_cast<double>(held) / static_cast<double>(k);
  }
  c.reset(start);
}

// The parts of a step on their own, along the same back-and-forth motion: where the time of
// Step/<config> goes.
std::vector<JointVector> motionSamples(const std::string& name) {
  Fixture f = makeFixture(name, LimitMode::Scale);
  const Twist up = (Twist() << 0.5, -0.3, 2.0, 0, 0.01, 0).finished();
  std::vector<JointVector> out;
  for (int k = 0; k < 200; ++k) {
    const double sign = ((k / 100) % 2) ? -1.0 : 1.0;
    out.push_back(f.c->stepCartesian(sign * up, ControlFrame::base(), 0.004).phi);
  }
  return out;
}

void chainPartBench(benchmark::State& state, const std::string& name) {
  const auto m = load(name);
  const auto samples = motionSamples(name);
  const VirtualChain& ch = m->chain(VirtualModel::Exact);
  Pose pose;
  Jacobian j;
  std::size_t k = 0;
  for (auto _ : state) {
    ch.evaluate(samples[k++ % samples.size()], pose, j);
    benchmark::DoNotOptimize(j.data());
  }
}

void moduleIkPartBench(benchmark::State& state, const std::string& name) {
  const auto m = load(name);
  const auto samples = motionSamples(name);
  double real[3 * kMaxJoints], dRealdPhi[9 * kMaxJoints];
  std::size_t k = 0;
  for (auto _ : state) {
    const JointVector& phi = samples[k++ % samples.size()];
    for (std::size_t e = 0; e < m->elements().size(); ++e) {
      const ElementSlice& sl = m->slice(static_cast<int>(e));
      m->elements()[e]->inverseKinematics(phi.data() + sl.virtualOffset, real + sl.realOffset,
                                          dRealdPhi + 9 * e);
    }
    benchmark::DoNotOptimize(real);
    benchmark::DoNotOptimize(dRealdPhi);
  }
}

void spectrumPartBench(benchmark::State& state, const std::string& name) {
  const auto m = load(name);
  const auto samples = motionSamples(name);
  const VirtualChain& ch = m->chain(VirtualModel::Exact);
  std::vector<detail::SmallMatrix> grams;
  for (const auto& phi : samples) {
    Pose pose;
    Jacobian j;
    ch.evaluate(phi, pose, j);
    TaskJacobian rows;
    selectTaskRows(j, m->task(), rows);
    detail::SmallMatrix a;
    detail::gram(rows, a);
    grams.push_back(a);
  }
  detail::SmallCholesky chol;
  detail::ExtremeEigenvalues spectrum;
  std::size_t k = 0;
  long its = 0, calls = 0;
  for (auto _ : state) {
    const detail::SmallMatrix& a = grams[k++ % grams.size()];
    chol.compute(a);
    spectrum.update(a);
    benchmark::DoNotOptimize(spectrum.lambdaMin());
    its += spectrum.lastIterations();
    ++calls;
  }
  // Inverse-iteration solves per update, both extremes together (-1 counts a Jacobi fallback).
  state.counters["iterations"] = static_cast<double>(its) / static_cast<double>(calls);
}

// KDL chain from the virtual chain's steps: a segment for each non-identity fixed frame, one
// for each elementary joint. Returns, per KDL joint, the step index (for the coupling).
KDL::Chain kdlChain(const VirtualChain& ch, std::vector<int>& jointStep) {
  KDL::Chain chain;
  auto frame = [](const Pose& p) {
    const Eigen::Matrix3d& r = p.linear();
    return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                    r(2, 1), r(2, 2)),
                      KDL::Vector(p.translation().x(), p.translation().y(), p.translation().z()));
  };
  for (int s = 0; s < ch.stepCount(); ++s) {
    const ChainStep& st = ch.steps()[static_cast<std::size_t>(s)];
    if (!st.fixed.isApprox(Pose::Identity(), 0.0))
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), frame(st.fixed)));
    KDL::Joint::JointType t = KDL::Joint::None;
    switch (st.motion) {
      case StepMotion::RotX:
        t = KDL::Joint::RotX;
        break;
      case StepMotion::RotY:
        t = KDL::Joint::RotY;
        break;
      case StepMotion::RotZ:
        t = KDL::Joint::RotZ;
        break;
      case StepMotion::TransX:
        t = KDL::Joint::TransX;
        break;
      case StepMotion::TransY:
        t = KDL::Joint::TransY;
        break;
      case StepMotion::TransZ:
        t = KDL::Joint::TransZ;
        break;
      case StepMotion::None:
        break;
    }
    if (t == KDL::Joint::None) continue;
    chain.addSegment(KDL::Segment(KDL::Joint(t), KDL::Frame::Identity()));
    jointStep.push_back(s);
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), frame(ch.tool())));
  return chain;
}

// pinv_nso needs the joint-centring target and weights sized to the chain, or CartToJnt
// returns a size error at once (and the benchmark would time nothing).
template <class Solver>
std::unique_ptr<Solver> makeSolver(const KDL::Chain& chain) {
  if constexpr (std::is_same_v<Solver, KDL::ChainIkSolverVel_pinv_nso>) {
    KDL::JntArray opt(chain.getNrOfJoints()), w(chain.getNrOfJoints());
    for (unsigned i = 0; i < chain.getNrOfJoints(); ++i) w(i) = 1.0;
    return std::make_unique<Solver>(chain, opt, w);
  } else {
    return std::make_unique<Solver>(chain);
  }
}

template <class Solver>
void kdlBench(benchmark::State& state, const std::string& name) {
  Fixture f = makeFixture(name, LimitMode::Scale);
  const VirtualChain& ch = f.m->chain(VirtualModel::Exact);
  std::vector<int> jointStep;
  const KDL::Chain chain = kdlChain(ch, jointStep);
  const auto solver = makeSolver<Solver>(chain);
  const int nj = static_cast<int>(chain.getNrOfJoints());
  KDL::JntArray q(static_cast<unsigned>(nj)), qdot(static_cast<unsigned>(nj));
  const JointVector phi = f.c->state().phi;
  const KDL::Twist v(KDL::Vector(0.5, -0.3, 2.0), KDL::Vector(0, 0.01, 0));
  for (auto _ : state) {
    // The coupling: every KDL joint takes its step's value from Phi (r twice, tau(alpha, beta)).
    for (int j = 0; j < nj; ++j)
      q(static_cast<unsigned>(j)) = ch.stepValue(jointStep[static_cast<std::size_t>(j)], phi);
    const int rc = solver->CartToJnt(q, v, qdot);
    if (rc < 0) {
      state.SkipWithError("KDL CartToJnt failed");
      break;
    }
    benchmark::DoNotOptimize(qdot.data.data());
  }
}

// The paper's Eq. 2: the real-truss FK (module by module, from the actuator lengths) and its
// Jacobian by central differences, then the pseudoinverse with the joint-limit objective.
class TraditionalController {
 public:
  explicit TraditionalController(const Manipulator& m) : manipulator_(m) {
    for (const auto& e : m.elements()) {
      std::vector<ChainStep> steps;
      e->appendSteps(VirtualModel::Exact, 0, steps);
      local_.emplace_back(std::move(steps), Pose::Identity(), e->virtualCount());
    }
  }
  bool forward(const JointVector& real, Pose& out) const {
    Pose t = Pose::Identity();
    for (std::size_t e = 0; e < manipulator_.elements().size(); ++e) {
      const ChainElement& el = *manipulator_.elements()[e];
      const int ro = manipulator_.slice(static_cast<int>(e)).realOffset;
      if (const auto* dom = dynamic_cast<const DoubleOctahedralModule*>(&el)) {
        DoubleOctahedralNodes nd;
        if (!solveTrussNodes(*dom, real.data() + ro, nd)) return false;
        t = t * topPlateFromNodes(nd.top);
      } else {
        JointVector q(el.virtualCount());
        for (int k = 0; k < el.virtualCount(); ++k) q[k] = real[ro + k];
        t = t * local_[e].forward(q);
      }
    }
    out = t * manipulator_.tool();
    return true;
  }
  // One step: dL = J+ dX + (z - J+ J z), J = dX/dL by central differences (6 x nReal).
  void step(JointVector& real, const Twist& xdot, double dt) const {
    const int n = manipulator_.realDof();
    Pose p0;
    forward(real, p0);
    Eigen::MatrixXd j(6, n);
    constexpr double h = 1e-6;
    for (int i = 0; i < n; ++i) {
      JointVector a = real, b = real;
      a[i] += h;
      b[i] -= h;
      Pose pa, pb;
      forward(a, pa);
      forward(b, pb);
      j.block<3, 1>(0, i) = (pa.translation() - pb.translation()) / (2 * h);
      const Eigen::AngleAxisd w(pa.linear() * pb.linear().transpose());
      j.block<3, 1>(3, i) = w.axis() * w.angle() / (2 * h);
    }
    const Eigen::Matrix3d rt = p0.linear().transpose();
    Eigen::MatrixXd jp(5, n);
    const Eigen::MatrixXd jv = rt * j.topRows(3), jw = rt * j.bottomRows(3);
    jp << jv, jw.bottomRows(2);
    Eigen::VectorXd x(5);
    const Eigen::Vector3d v = rt * xdot.head<3>(), w = rt * xdot.tail<3>();
    x << v, w.tail<2>();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jp, Eigen::ComputeThinU | Eigen::ComputeThinV);
    Eigen::VectorXd z(n);
    for (int i = 0; i < n; ++i)
      z[i] = -(real[i] - 0.5 * (manipulator_.realMin()[i] + manipulator_.realMax()[i]));
    const Eigen::VectorXd dl = svd.solve(x) + z - svd.solve(jp * z);
    for (int i = 0; i < n; ++i)
      real[i] =
          std::clamp(real[i] + dt * dl[i], manipulator_.realMin()[i], manipulator_.realMax()[i]);
  }

 private:
  const Manipulator& manipulator_;
  std::vector<VirtualChain> local_;
};

void traditionalBench(benchmark::State& state, const std::string& name) {
  Fixture f = makeFixture(name, LimitMode::Scale);
  TraditionalController t(*f.m);
  JointVector real = f.c->state().real;
  const Twist up = (Twist() << 0.5, -0.3, 2.0, 0, 0.01, 0).finished();
  long k = 0;
  for (auto _ : state) {
    const double sign = ((k++ / 100) % 2) ? -1.0 : 1.0;
    t.step(real, sign * up, 0.004);
    benchmark::DoNotOptimize(real.data());
  }
}

// Collects the medians (or the plain times without repetitions) to print the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const std::string n = r.benchmark_name();
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      std::string base = n.substr(0, n.find("_median"));
      // CPU time, as the figures in docs/performance.md: wall time counts the preemptions of a
      // loaded host against whichever benchmark they hit.
      times_[base] = r.GetAdjustedCPUTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void printRatios() const {
    std::printf("\nRatios (from this run; median when repeated):\n");
    for (const char* cfg : {"sers-8dof", "hyper-30dof", "chain-100dof"}) {
      const auto step = times_.find(std::string("Step/") + cfg);
      if (step == times_.end()) continue;
      for (const char* other :
           {"Sns/", "KdlPinv/", "KdlPinvNso/", "Traditional/", "ObstacleCap/"}) {
        const auto o = times_.find(std::string(other) + cfg);
        if (o != times_.end())
          std::printf("  %s%s / Step/%s = %.2f\n", other, cfg, cfg, o->second / step->second);
      }
    }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  for (const char* cfg : {"sers-8dof", "hyper-30dof", "chain-100dof"}) {
    const std::string c = cfg;
    benchmark::RegisterBenchmark(("Step/" + c).c_str(), [c](benchmark::State& s) {
      stepBench(s, c, LimitMode::Scale);
    })->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Sns/" + c).c_str(), [c](benchmark::State& s) {
      stepBench(s, c, LimitMode::Sns);
    })->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("KdlPinv/" + c).c_str(), [c](benchmark::State& s) {
      kdlBench<KDL::ChainIkSolverVel_pinv>(s, c);
    })->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("KdlPinvNso/" + c).c_str(), [c](benchmark::State& s) {
      kdlBench<KDL::ChainIkSolverVel_pinv_nso>(s, c);
    })->Unit(benchmark::kMicrosecond);
  }
  for (const char* cfg : {"sers-8dof", "hyper-30dof"}) {
    const std::string c = cfg;
    benchmark::RegisterBenchmark(("ObstacleCap/" + c).c_str(), [c](benchmark::State& s) {
      obstacleCapBench(s, c);
    })->Unit(benchmark::kMicrosecond);
  }
  benchmark::RegisterBenchmark("NoCell/sers-8dof", [](benchmark::State& s) {
    cellBench(s, false, kDefaultClearance);
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Cell/sers-8dof", [](benchmark::State& s) {
    cellBench(s, true, kDefaultClearance);
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("CellEngaged/sers-8dof", [](benchmark::State& s) {
    cellBench(s, true, 5.7);
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("CellNoClearance/sers-8dof", [](benchmark::State& s) {
    cellBench(s, true, -std::numeric_limits<double>::infinity());
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Part/Chain/sers-8dof", [](benchmark::State& s) {
    chainPartBench(s, "sers-8dof");
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Part/ModuleIK/sers-8dof", [](benchmark::State& s) {
    moduleIkPartBench(s, "sers-8dof");
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Part/Spectrum/sers-8dof", [](benchmark::State& s) {
    spectrumPartBench(s, "sers-8dof");
  })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Traditional/sers-8dof", [](benchmark::State& s) {
    traditionalBench(s, "sers-8dof");
  })->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.printRatios();
  benchmark::Shutdown();
  return 0;
}
