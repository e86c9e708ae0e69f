// The runtime's safety invariant as a property, on every built-in manipulator: random
// operator input (jogs of every kind, including huge, infinite and NaN rates; moves with good
// and bad targets and speeds; speed overrides; stops, enables, disables, resets, E-stops),
// random backend trouble (measurement noise, NaN, infinite and out-of-range samples, a
// backend that is not Ready, stuck actuators, lost feedback, drive faults) and a control law
// that now and then returns a bad command. In virtual time, seeded: a failure names its seed
// and cycle and replays exactly.
//
// Checked on every command that reaches Backend::writeCommand (a wrapping backend sees
// them all), independently of the runtime's code:
// - finite and inside [min, max];
// - within the speed limit times the period (plus 1e-9) of the previous command; the first
//   command after a pause is the measured position of that cycle, clamped into the limits,
//   from a backend that reported Ready in that cycle;
// - at most one command per cycle, none in a cycle that ends Disabled or in Fault, and one
//   in every cycle that ends in a moving or holding mode.
// And, every cycle:
// - a sample that is not finite or outside the limits by more than the tolerance faults the
//   runtime in that cycle, with nothing sent;
// - an E-stop is never lost: from the cycle after emergencyStop() the runtime is in Fault
//   with the E-stop latched and sends nothing, until a reset posted in a later cycle.
//
// 100 000 cycles per manipulator (VGT_PROPERTY_CYCLES overrides it, e.g. for a long run).
#include "test_backends.hpp"

#include "vgt/config.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace vgt;
using vgt::test::CorruptingBackend;
using vgt::test::invariantViolation;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

long cyclesPerConfig() {
  if (const char* e = std::getenv("VGT_PROPERTY_CYCLES")) {
    const long n = std::atol(e);
    if (n > 0) return n;
  }
  return 100000;
}

// A law that, when told, spoils its output once: a NaN, a value past a limit, or a jump.
class SpoilingLaw final : public ControlLaw {
 public:
  explicit SpoilingLaw(ControlLaw& inner) : inner_(inner) {}
  const char* name() const override { return "spoiling"; }
  void reset(const JointVector& phi) override { inner_.reset(phi); }
  ControlResult step(const ControlCommand& c, double dt, JointVector& phi,
                     JointVector& real) override {
    const ControlResult r = inner_.step(c, dt, phi, real);
    if (spoil == 1) real[joint] = kNaN;
    if (spoil == 2) real[joint] = value;
    if (spoil == 3) real[joint] += value;
    spoil = 0;
    return r;
  }
  int spoil = 0, joint = 0;
  double value = 0.0;

 private:
  ControlLaw& inner_;
};

struct Stats {
  long cycles = 0, commands = 0, estops = 0, badSamples = 0, spoiled = 0;
  std::map<FaultKind, long> faults;
  std::map<Mode, long> modes;
};

class SafetyProperty : public ::testing::TestWithParam<std::string> {};

TEST_P(SafetyProperty, EveryCommandKeepsTheInvariantAndNoEStopIsLost) {
  const std::string config = GetParam();
  std::uint64_t seed =
      0xcbf29ce484222325ULL;  // FNV-1a of the name: the same seed on every platform
  for (const char ch : config) seed = (seed ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
  std::mt19937_64 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto chance = [&](double p) { return uni(0.0, 1.0) < p; };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };

  const auto m = loadManipulator(config);
  const int nReal = m->realDof(), nVirt = m->virtualDof();
  VirtualClock clock;
  SimBackendOptions so;
  so.lengthNoise = 0.002;  // in: well inside the measurement tolerance
  so.angleNoise = degToRad(0.01);
  so.seed = seed;
  SimBackend sim(*m, clock, so);
  CorruptingBackend backend(sim);
  ResolvedRateLaw product(*m);
  SpoilingLaw law(product);
  RuntimeConfig rc;
  Runtime rt(*m, backend, law, clock, rc);
  const Result<> connected = rt.connect();
  ASSERT_TRUE(connected) << connected.error();

  // What the wrapping backend saw this cycle and the last.
  int writesThisCycle = 0;
  bool wroteLastCycle = false;
  JointVector previous;
  std::string violation;
  long cycle = 0;
  backend.onWrite = [&](const JointVector& cmd) {
    ++writesThisCycle;
    std::string v;
    if (writesThisCycle > 1) v = "two commands in one cycle";
    if (v.empty()) v = invariantViolation(*m, rc, cmd, wroteLastCycle ? &previous : nullptr);
    if (v.empty() && !wroteLastCycle) {
      // The first command after a pause: the position measured in this very cycle.
      if (!backend.lastGot) v = "first command without a sample this cycle";
      if (backend.lastState != BackendState::Ready)
        v = "first command from a backend that is not Ready";
      for (int j = 0; v.empty() && j < nReal; ++j)
        if (cmd[j] != std::clamp(backend.lastRead[j], m->realMin()[j], m->realMax()[j]))
          v = "first command " + m->realNames()[static_cast<std::size_t>(j)] + " = " +
              std::to_string(cmd[j]) + " is not the measured " +
              std::to_string(backend.lastRead[j]);
    }
    if (!v.empty() && violation.empty()) violation = "cycle " + std::to_string(cycle) + ": " + v;
    previous = cmd;
  };

  // Measurement corruption: an episode of a few cycles, one joint, one kind.
  int corruptLeft = 0, corruptJoint = 0, corruptKind = 0;
  double corruptValue = 0.0;
  backend.corrupt = [&](JointVector& l) {
    if (corruptLeft <= 0) return;
    --corruptLeft;
    switch (corruptKind) {
      case 0:
        l[corruptJoint] = kNaN;
        break;
      case 1:
        l[corruptJoint] = corruptValue > 0 ? kInf : -kInf;
        break;
      case 2:
        l[corruptJoint] = corruptValue;
        break;  // outside limits +- tolerance
      default:
        l[corruptJoint] += corruptValue;
        break;  // inside the tolerance band, noise
    }
  };
  auto tolerance = [&](int j) {
    return m->realIsAngle(j) ? rc.measurementToleranceAngle : rc.measurementToleranceLength;
  };
  auto sampleIsBad = [&](const JointVector& l) {
    if (l.size() != nReal) return true;
    for (int j = 0; j < nReal; ++j)
      if (!(l[j] >= m->realMin()[j] - tolerance(j) && l[j] <= m->realMax()[j] + tolerance(j)))
        return true;
    return false;
  };
  auto randomRate = [&](double typical) {
    const double r = uni(0.0, 1.0);
    if (r < 0.01) return kNaN;
    if (r < 0.02) return chance(0.5) ? kInf : -kInf;
    if (r < 0.04) return uni(-1.0, 1.0) * 1e155;
    if (r < 0.06) return uni(-1.0, 1.0) * typical * 100.0;
    return uni(-1.0, 1.0) * typical;
  };

  Stats st;
  bool estopHeld = false;  // pressed, and no reset posted in a later cycle yet
  const long n = cyclesPerConfig();
  const auto wall0 = std::chrono::steady_clock::now();
  for (cycle = 1; cycle <= n && violation.empty(); ++cycle) {
    const RuntimeSnapshot before = rt.snapshot();
    bool pressedNow = false;

    // ---- the operator ----
    if (before.mode == Mode::Fault) {
      if (chance(0.04)) {
        if (estopHeld) estopHeld = false;  // this reset is in a later cycle than the press
        rt.resetFault();
      }
    } else if (before.mode == Mode::Disabled) {
      if (chance(0.05)) rt.enable();
    } else {
      const double r = uni(0.0, 1.0);
      if (r < 0.25) {
        switch (pick(3)) {
          case 0: {
            Twist t;
            for (int k = 0; k < 6; ++k) t[k] = randomRate(k < 3 ? 3.0 : 0.1);
            ControlFrame f;
            f.kind = static_cast<ControlFrame::Kind>(pick(3));
            if (f.kind == ControlFrame::Kind::User)
              f.pose.translation() = Eigen::Vector3d(uni(-50, 50), uni(-50, 50), 0);
            rt.jogCartesian(t, f);
            break;
          }
          case 1:
            rt.jogVirtual(pick(nVirt + 2) - 1, randomRate(1.0));
            break;
          default:
            rt.jogReal(pick(nReal + 2) - 1, randomRate(1.0));
            break;
        }
      } else if (r < 0.45) {
        rt.deadman();
      } else if (r < 0.46) {
        MoveTarget t;
        t.speed = chance(0.9) ? uni(0.05, 1.0) : (chance(0.5) ? kNaN : uni(-1.0, 2.0));
        switch (pick(3)) {
          case 0:
            t.kind = MoveTarget::Kind::Virtual;
            t.joints = before.phi;
            for (int j = 0; j < nVirt; ++j) t.joints[j] += uni(-0.2, 0.2);
            if (chance(0.05)) t.joints[pick(nVirt)] = kNaN;
            break;
          case 1:
            t.kind = MoveTarget::Kind::Real;
            t.joints = before.realMeasured;
            for (int j = 0; j < nReal; ++j)
              t.joints[j] += uni(-1.0, 1.0) * (m->realIsAngle(j) ? 0.1 : 2.0);
            break;
          default:
            t.kind = MoveTarget::Kind::Cartesian;
            t.pose = before.pose;
            t.pose.translation() += Eigen::Vector3d(uni(-5, 5), uni(-5, 5), uni(-5, 5));
            if (chance(0.05)) t.pose.translation().z() = kNaN;
            break;
        }
        rt.moveTo(t);
      } else if (r < 0.48) {
        rt.stopMotion();
      } else if (r < 0.485) {
        rt.disable();
      } else if (r < 0.49) {
        rt.setSpeedOverride(chance(0.2) ? kNaN : uni(-0.5, 1.5));
      } else if (r < 0.4905) {
        rt.resetFault();  // no fault: does nothing
      }
    }
    if (chance(0.002)) {
      rt.emergencyStop();
      pressedNow = estopHeld = true;
      ++st.estops;
      if (chance(0.3)) rt.resetFault();  // the same cycle: must not clear it
      if (chance(0.3)) rt.enable();
    }

    // ---- the hardware and the law ----
    if (corruptLeft == 0 && chance(0.004)) {
      corruptLeft = 1 + pick(10);
      corruptJoint = pick(nReal);
      corruptKind = pick(4);
      const double tol = tolerance(corruptJoint);
      const double lo = m->realMin()[corruptJoint], hi = m->realMax()[corruptJoint];
      corruptValue = corruptKind == 2
                         ? (chance(0.5) ? hi + tol * uni(1.01, 100.0) : lo - tol * uni(1.01, 100.0))
                     : corruptKind == 3 ? uni(-0.5, 0.5) * tol
                                        : uni(-1.0, 1.0);
    }
    if (chance(0.001)) backend.notReady = 1 + pick(40);
    if (chance(0.0005)) sim.injectStuck(pick(nReal));
    if (chance(0.0005)) sim.injectFeedbackLoss(true);
    if (chance(0.0003)) sim.injectDriveFault(pick(nReal));
    if (chance(0.01)) sim.clearInjections();
    if (chance(0.0005)) {
      law.spoil = 1 + pick(3);
      law.joint = pick(nReal);
      const double lo = m->realMin()[law.joint], hi = m->realMax()[law.joint];
      law.value = law.spoil == 2 ? (chance(0.5) ? hi + uni(1e-9, 1.0) : lo - uni(1e-9, 1.0))
                                 : uni(-1.0, 1.0) * (hi - lo) * 0.05;
      ++st.spoiled;
    }

    // ---- one cycle ----
    writesThisCycle = 0;
    rt.step();
    const RuntimeSnapshot after = rt.snapshot();
    ++st.modes[after.mode];
    st.commands += writesThisCycle;
    const bool bad = backend.lastGot && sampleIsBad(backend.lastRead);
    st.badSamples += bad;

    auto fail = [&](const std::string& what) {
      if (violation.empty())
        violation = "cycle " + std::to_string(cycle) + ": " + what + " (mode " +
                    std::string(toString(after.mode)) + ")";
    };
    if (bad && (after.mode != Mode::Fault || writesThisCycle != 0))
      fail("a bad sample did not fault the runtime at once");
    if ((after.mode == Mode::Disabled || after.mode == Mode::Fault) && writesThisCycle != 0)
      fail("a command in a still mode");
    if (after.mode != Mode::Disabled && after.mode != Mode::Fault && writesThisCycle != 1)
      fail("no command in mode " + std::string(toString(after.mode)));
    if (estopHeld) {
      if (!after.estop || after.mode != Mode::Fault)
        fail(pressedNow ? "E-stop not latched in its cycle" : "E-stop lost");
      if (writesThisCycle != 0) fail("a command while the E-stop is latched");
    }
    if (after.mode == Mode::Fault && before.mode != Mode::Fault) ++st.faults[after.fault];
    wroteLastCycle = writesThisCycle > 0;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  st.cycles = cycle - 1;

  EXPECT_TRUE(violation.empty()) << config << " seed " << seed << ": " << violation;
  EXPECT_EQ(sim.refusedCommands(), 0);
  std::printf(
      "%s: %ld cycles in %.2f s, %ld commands, %ld E-stops, %ld bad samples, %ld spoiled law "
      "outputs; faults:",
      config.c_str(), st.cycles, wall, st.commands, st.estops, st.badSamples, st.spoiled);
  for (const auto& [k, c] : st.faults) std::printf(" %s %ld,", toString(k).data(), c);
  std::printf(" modes:");
  for (const auto& [k, c] : st.modes) std::printf(" %s %ld,", toString(k).data(), c);
  std::printf("\n");
  // The generator reaches what it is meant to: a property over cycles that never move would
  // prove nothing.
  if (st.cycles == n && n >= 100000) {
    EXPECT_GT(st.commands, n / 5);
    EXPECT_GT(st.estops, 50);
    EXPECT_GT(st.badSamples, 50);
    for (FaultKind k : {FaultKind::EStop, FaultKind::Measurement, FaultKind::CommandRefused,
                        FaultKind::Backend, FaultKind::FeedbackMissing})
      EXPECT_GT(st.faults[k], 0) << toString(k);
    EXPECT_GT(st.modes[Mode::Jogging], n / 20);
    EXPECT_GT(st.modes[Mode::MovingToTarget], 0);
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIn, SafetyProperty,
                         ::testing::Values("sers-8dof", "sers-6dof", "planar-12dof", "hyper-30dof"),
                         [](const auto& p) {
                           std::string s = p.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

}  // namespace
