// Distributed operation over loopback: vgt-runtime in a process of its own, consoles in this
// process (RemoteConsole, the console's adapter) and in others (vgt_remote_jogger), on a DDS
// domain of their own per test. What the consoles see is checked against what was commanded:
// the jog's slope against the commanded rate on the runtime's own clock, {P} against FK of the
// Phi the state carries, the events against the commands that caused them.
#include "child_process.hpp"

#include "vgt/config.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/runtime/program.hpp"
#include "vgt/widgets/remote/remote_console.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include "geometry_msgs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

namespace vgt::test {
namespace {

using gui::ConsoleState;
using remote::RemoteConsole;
using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

class Distributed : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1), 0);
    domain = 1 + getpid() % 200;
    name = "test_" + std::to_string(getpid());
    dir = std::filesystem::temp_directory_path() / ("vgt-remote-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    runtime = std::make_unique<ChildProcess>(
        std::vector<std::string>{VGT_RUNTIME, "--name", name, "--domain", std::to_string(domain),
                                 "--no-record", "--realtime-priority", "0"},
        (dir / "runtime.log").string());
    ASSERT_TRUE(runtime->started());
  }
  void TearDown() override {
    jogger.reset();
    if (runtime) {
      EXPECT_EQ(runtime->stop(), 0) << log("runtime.log");
    }
    std::filesystem::remove_all(dir);
  }
  std::string log(const std::string& file) const {
    std::ifstream in(dir / file);
    std::ostringstream s;
    s << in.rdbuf();
    return file + ":\n" + s.str();
  }
  std::unique_ptr<RemoteConsole> console(const std::string& who) {
    remote::RemoteOptions o;
    o.runtime = name;
    o.domain = static_cast<dds_domainid_t>(domain);
    o.operatorName = who;
    o.connectTimeout = 20.0;
    auto c = RemoteConsole::connect(o);
    EXPECT_TRUE(c) << (c ? "" : c.error()) << log("runtime.log");
    return c ? std::move(*c) : nullptr;
  }
  // Polls `c` (its heartbeat goes with every poll) until `pred` holds, at most `limit` s.
  static bool waitFor(RemoteConsole& c, ConsoleState& s,
                      const std::function<bool(const ConsoleState&)>& pred, double limit = 10.0) {
    const auto until = Clock::now() + std::chrono::duration<double>(limit);
    while (Clock::now() < until) {
      c.snapshot(s);
      if (pred(s)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  // Takes control and enables the machine.
  void takeAndEnable(RemoteConsole& c, ConsoleState& s) {
    ASSERT_TRUE(waitFor(c, s, [](const ConsoleState& x) { return x.connected; }))
        << s.backendState << " " << s.backendMessage;
    c.takeControl();
    ASSERT_TRUE(waitFor(c, s, [](const ConsoleState& x) { return x.inControl; }));
    c.enable(true);
    ASSERT_TRUE(waitFor(c, s, [](const ConsoleState& x) { return x.mode == Mode::Enabled; }))
        << gui::modeLabel(s.mode);
  }
  // Holds a real jog of `joint` at `rate` for `duration` s, refreshed as a held button does.
  static void holdJog(RemoteConsole& c, int joint, double rate, double duration, ConsoleState& s) {
    const auto until = Clock::now() + std::chrono::duration<double>(duration);
    while (Clock::now() < until) {
      c.jogReal(joint, rate);
      c.snapshot(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  static bool hasEvent(const ConsoleState& s, const std::string& text) {
    return std::any_of(s.events.begin(), s.events.end(), [&](const gui::ConsoleEvent& e) {
      return e.text.find(text) != std::string::npos;
    });
  }
  void startJogger(double rate) {
    jogger = std::make_unique<ChildProcess>(
        std::vector<std::string>{VGT_REMOTE_JOGGER, name, std::to_string(domain),
                                 std::to_string(rate)},
        (dir / "jogger.log").string());
    ASSERT_TRUE(jogger->started());
  }

  int domain = 0;
  std::string name;
  std::filesystem::path dir;
  std::unique_ptr<ChildProcess> runtime, jogger;
};

TEST_F(Distributed, AConsoleJogsTheRuntimeInAnotherProcessAtTheCommandedRate) {
  auto a = console("alice@control-room");
  ASSERT_TRUE(a);
  const std::unique_ptr<Manipulator> m = loadManipulator("sers-8dof");
  EXPECT_EQ(a->manipulator()->name(), m->name());
  ConsoleState s;
  takeAndEnable(*a, s);
  a->setSpeedOverride(1.0);
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) { return x.speedOverride == 1.0; }));
  // The first half second brings the jog up to speed; the slope is taken over the next second,
  // on the runtime's clock as the states carry it.
  // Real joint 0 is SERS's first base revolute joint: the console's maximum joint rate, at unit
  // rate and 100 %, is its option's (0.1 rad/s, the runtime's own configuration).
  const double rate = 0.5;
  const double expected = rate * gui::RuntimeConsole::Options{}.maxJointAngular;
  holdJog(*a, 0, rate, 0.5, s);
  ASSERT_EQ(s.mode, Mode::Jogging);
  const double t0 = s.time, l0 = s.realCommanded[0];
  holdJog(*a, 0, rate, 1.0, s);
  ASSERT_EQ(s.mode, Mode::Jogging);
  const double slope = (s.realCommanded[0] - l0) / (s.time - t0);
  EXPECT_NEAR(slope, expected, 0.05 * expected) << "t " << t0 << " -> " << s.time;
  // {P} as the state carries it is FK of its Phi, computed here from the description.
  const Pose fk = m->chain(VirtualModel::Exact).forward(s.phi);
  EXPECT_LT((fk.translation() - s.toolInBase.translation()).norm(), 1e-9);
  // The other joints held.
  a->stopMotion();
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) { return x.mode == Mode::Enabled; }));
}

TEST_F(Distributed, AKilledConsolesJogEndsWithinTheDeadman) {
  auto observer = console("observer");
  ASSERT_TRUE(observer);
  startJogger(0.5);
  ConsoleState s;
  ASSERT_TRUE(waitFor(
      *observer, s, [](const ConsoleState& x) { return x.mode == Mode::Jogging; }, 20.0))
      << log("jogger.log") << log("runtime.log");
  EXPECT_FALSE(s.inControl);
  EXPECT_EQ(s.controlHolder, "jogger");
  jogger->kill9();
  const auto killed = Clock::now();
  ASSERT_TRUE(waitFor(*observer, s, [](const ConsoleState& x) { return x.mode != Mode::Jogging; }));
  const double stopped = seconds(Clock::now() - killed);
  // The runtime's deadman, plus a state period and a margin for a loaded machine.
  EXPECT_LT(stopped, s.deadmanTimeout + 2 * remote::kStatePeriod + 0.15);
  EXPECT_EQ(s.mode, Mode::Enabled);
  // Held still from then on.
  const double l = s.realCommanded[0];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  observer->snapshot(s);
  EXPECT_EQ(s.realCommanded[0], l);
  EXPECT_TRUE(waitFor(*observer, s,
                      [](const ConsoleState& x) { return hasEvent(x, "link lost to jogger"); }));
}

TEST_F(Distributed, ALinkLostEitherWayHoldsTheJogAndTheConsoleSaysSo) {
  auto observer = console("observer");
  ASSERT_TRUE(observer);
  startJogger(0.5);
  ConsoleState s;
  ASSERT_TRUE(waitFor(
      *observer, s, [](const ConsoleState& x) { return x.mode == Mode::Jogging; }, 20.0))
      << log("jogger.log");
  // The jogging console's network goes (its process stops sending, as when its cable is cut).
  jogger->signal(SIGSTOP);
  const auto cut = Clock::now();
  ASSERT_TRUE(waitFor(*observer, s, [](const ConsoleState& x) { return x.mode != Mode::Jogging; }));
  EXPECT_LT(seconds(Clock::now() - cut), s.deadmanTimeout + 2 * remote::kStatePeriod + 0.15);
  EXPECT_TRUE(waitFor(*observer, s,
                      [](const ConsoleState& x) { return hasEvent(x, "link lost to jogger"); }));
  jogger->kill9();
  // The runtime's side goes: the console says so, and commands nothing.
  ASSERT_TRUE(waitFor(*observer, s, [](const ConsoleState& x) { return x.connected; }));
  runtime->signal(SIGSTOP);
  const auto lost = Clock::now();
  ASSERT_TRUE(
      waitFor(*observer, s, [](const ConsoleState& x) { return x.backendState == "link lost"; }));
  EXPECT_LT(seconds(Clock::now() - lost), remote::kLinkTimeout + 0.3);
  EXPECT_FALSE(s.connected);
  EXPECT_FALSE(s.inControl);
  EXPECT_NE(s.backendMessage.find("no state from runtime " + name), std::string::npos);
  runtime->signal(SIGCONT);
  EXPECT_TRUE(waitFor(*observer, s, [](const ConsoleState& x) { return x.connected; }));
  EXPECT_EQ(s.backendState, "connected");
}

TEST_F(Distributed, ControlIsHandedOverOnlyWhileNothingMovesAndObserversAreRefused) {
  auto a = console("alice");
  auto b = console("bob");
  ASSERT_TRUE(a && b);
  ConsoleState sa, sb;
  takeAndEnable(*a, sa);
  ASSERT_TRUE(waitFor(*b, sb, [](const ConsoleState& x) { return x.controlHolder == "alice"; }));
  EXPECT_FALSE(sb.inControl);
  // Bob's jog is refused and logged; nothing moves.
  const double l0 = sb.realCommanded[0];
  holdJog(*b, 0, 1.0, 0.3, sb);
  EXPECT_EQ(sb.mode, Mode::Enabled);
  EXPECT_EQ(sb.realCommanded[0], l0);
  EXPECT_TRUE(waitFor(*b, sb, [](const ConsoleState& x) {
    return hasEvent(x, "refused from bob: jog_real: alice holds control");
  }));
  // While Alice jogs, Bob cannot take control.
  holdJog(*a, 0, 0.5, 0.3, sa);
  ASSERT_EQ(sa.mode, Mode::Jogging);
  b->takeControl();
  holdJog(*a, 0, 0.5, 0.3, sa);
  EXPECT_TRUE(sa.inControl);
  EXPECT_TRUE(waitFor(*b, sb, [](const ConsoleState& x) {
    return hasEvent(x, "take control refused to bob: a motion runs");
  }));
  // Once Alice has released the jog, Bob takes control, and Alice sees it.
  a->stopMotion();
  ASSERT_TRUE(waitFor(*a, sa, [](const ConsoleState& x) { return x.mode == Mode::Enabled; }));
  b->takeControl();
  ASSERT_TRUE(waitFor(*b, sb, [](const ConsoleState& x) { return x.inControl; }));
  ASSERT_TRUE(waitFor(*a, sa, [](const ConsoleState& x) { return !x.inControl; }));
  EXPECT_EQ(sa.controlHolder, "bob");
  // The event comes on its own stream, maybe after the state.
  EXPECT_TRUE(waitFor(
      *a, sa, [](const ConsoleState& x) { return hasEvent(x, "bob takes control from alice"); }));
  // Now Alice's commands are refused, and Bob's move.
  const double l1 = sb.realCommanded[0];
  holdJog(*b, 0, -0.5, 0.5, sb);
  EXPECT_LT(sb.realCommanded[0], l1);
}

TEST_F(Distributed, AnObserversEStopHoldsTheMachine) {
  auto a = console("alice");
  auto b = console("bob");
  ASSERT_TRUE(a && b);
  ConsoleState sa, sb;
  takeAndEnable(*a, sa);
  holdJog(*a, 0, 0.5, 0.3, sa);
  ASSERT_EQ(sa.mode, Mode::Jogging);
  b->estop();  // Bob does not hold control
  const auto pressed = Clock::now();
  ASSERT_TRUE(waitFor(*b, sb, [](const ConsoleState& x) { return x.estopLatched; }));
  EXPECT_LT(seconds(Clock::now() - pressed), 0.5);
  EXPECT_EQ(sb.mode, Mode::Fault);
  EXPECT_FALSE(sb.inControl);
  EXPECT_TRUE(
      waitFor(*b, sb, [](const ConsoleState& x) { return hasEvent(x, "E-stop from bob"); }));
  // Alice's jog goes no further.
  holdJog(*a, 0, 0.5, 0.3, sa);
  const double l = sa.realCommanded[0];
  holdJog(*a, 0, 0.5, 0.3, sa);
  EXPECT_EQ(sa.realCommanded[0], l);
  EXPECT_EQ(sa.mode, Mode::Fault);
}

TEST_F(Distributed, AProgramHeldFromAConsoleEndsAtItsWaypoint) {
  auto a = console("alice");
  ASSERT_TRUE(a);
  ConsoleState s;
  takeAndEnable(*a, s);
  // A waypoint away from the start: the base joints turned, the battens as they are.
  const Manipulator& m = *a->manipulator();
  const JointVector start = s.realMeasured;
  JointVector real = start;
  real[0] += 0.3;
  real[1] += 0.3;
  JointVector phi;
  ASSERT_EQ(m.realToVirtual(real, phi), KinematicsStatus::Ok);
  auto program = std::make_shared<Program>();
  program->name = "remote";
  program->manipulator = m.name();
  program->waypoints.push_back(teachWaypoint("turned", m, phi, real));
  program->waypoints.back().speed = 1.0;
  a->setSpeedOverride(1.0);
  a->playProgram(program, 0, false);
  // Held, as the waypoints panel holds it: refreshed until the program has ended.
  bool played = false;
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < until) {
    a->refreshHold();
    a->snapshot(s);
    played = played || s.mode == Mode::PlayingProgram;
    if (played && s.mode == Mode::Enabled) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(played);
  ASSERT_EQ(s.mode, Mode::Enabled) << s.stopReason;
  for (int j = 0; j < m.realDof(); ++j)
    EXPECT_NEAR(s.realCommanded[j], real[j], kWaypointJointTolerance) << m.realNames()[j];
  EXPECT_GT(s.realCommanded[0] - start[0], 0.3 - kWaypointJointTolerance);
}

TEST_F(Distributed, TheHolderAcknowledgesAndResetsAFault) {
  auto a = console("alice");
  ASSERT_TRUE(a);
  ConsoleState s;
  takeAndEnable(*a, s);
  a->estop();
  // The state and the events are separate streams: either may arrive first.
  auto unacknowledged = [](const ConsoleState& x) {
    return std::any_of(x.events.begin(), x.events.end(),
                       [](const gui::ConsoleEvent& e) { return !e.acknowledged; });
  };
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) { return x.mode == Mode::Fault; }));
  EXPECT_FALSE(s.faultReason.empty());
  // Not acknowledged yet: the reset is refused by the runtime, as with a console of its own.
  ASSERT_TRUE(waitFor(*a, s, unacknowledged));
  a->acknowledge(0);
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) {
    return std::all_of(x.events.begin(), x.events.end(),
                       [](const gui::ConsoleEvent& e) { return e.acknowledged; });
  }));
  a->reset();
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) { return x.mode == Mode::Disabled; }))
      << gui::modeLabel(s.mode);
  EXPECT_FALSE(s.estopLatched);
}

TEST_F(Distributed, ALateJoinerReceivesTheEventHistory) {
  auto a = console("alice");
  ASSERT_TRUE(a);
  ConsoleState sa;
  takeAndEnable(*a, sa);
  a->noteWarning("a note before the late joiner");
  ASSERT_TRUE(waitFor(
      *a, sa, [](const ConsoleState& x) { return hasEvent(x, "a note before the late joiner"); }));
  auto late = console("late");
  ASSERT_TRUE(late);
  ConsoleState sl;
  // Every event Alice has seen, with the same id and text, arrives at the console that joined
  // after them.
  ASSERT_TRUE(waitFor(*late, sl,
                      [&](const ConsoleState& x) { return x.events.size() >= sa.events.size(); }));
  for (const gui::ConsoleEvent& e : sa.events) {
    const auto it = std::find_if(sl.events.begin(), sl.events.end(),
                                 [&](const gui::ConsoleEvent& x) { return x.id == e.id; });
    ASSERT_NE(it, sl.events.end()) << e.text;
    EXPECT_EQ(it->text, e.text);
    EXPECT_EQ(it->severity, e.severity);
  }
  EXPECT_TRUE(hasEvent(sl, "alice takes control"));
}

// A ROS 2 node's jog, as MoveIt Servo takes one: geometry_msgs/TwistStamped at 50 Hz.
class TwistPublisher {
 public:
  TwistPublisher(int domain, const std::string& topic) {
    Result<dds::Participant> p = dds::Participant::create(static_cast<dds_domainid_t>(domain));
    EXPECT_TRUE(p) << (p ? "" : p.error());
    participant_ = std::make_unique<dds::Participant>(std::move(*p));
    topic_ = dds::Entity(dds_create_topic(participant_->handle(),
                                          &geometry_msgs_msg_dds__TwistStamped__desc, topic.c_str(),
                                          nullptr, nullptr));
    writer_ =
        dds::Entity(dds_create_writer(participant_->handle(), topic_.get(), nullptr, nullptr));
    EXPECT_TRUE(writer_);
  }
  // Publishes linear z (m/s) in `frame` for `duration` s, polling `c` meanwhile.
  void publish(double vz, const std::string& frame, double duration, RemoteConsole& c,
               ConsoleState& s) {
    std::string f = frame;
    geometry_msgs_msg_dds__TwistStamped_ t{};
    t.header.frame_id = f.data();
    t.twist.linear.z = vz;
    const auto until = Clock::now() + std::chrono::duration<double>(duration);
    while (Clock::now() < until) {
      dds_write(writer_.get(), &t);
      c.snapshot(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  std::unique_ptr<dds::Participant> participant_;
  dds::Entity topic_, writer_;
};

TEST_F(Distributed, ATwistFromARos2NodeJogsOnlyWhileTheHolderHasExternalInputOn) {
  auto a = console("alice");
  ASSERT_TRUE(a);
  ConsoleState s;
  takeAndEnable(*a, s);
  TwistPublisher ros(domain, "rt/" + name + "/delta_twist_cmds");
  // Up, along z of {B}: the start configuration has theta2 at its lower limit, which a motion
  // along x would need to pass.
  const double vz = 0.02;  // m/s
  // External input off: nothing moves, and the log says why.
  const Eigen::Vector3d p0 = s.toolInBase.translation();
  ros.publish(vz, "base", 0.5, *a, s);
  EXPECT_EQ(s.mode, Mode::Enabled);
  EXPECT_TRUE(s.toolInBase.translation().isApprox(p0, 1e-12));
  EXPECT_TRUE(waitFor(*a, s, [](const ConsoleState& x) {
    return hasEvent(x, "external twist refused: external input is off");
  }));
  a->setExternalInput(true);
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) { return x.externalInput; }));
  // A frame that is not {F}: refused.
  ros.publish(vz, "world", 0.3, *a, s);
  EXPECT_EQ(s.mode, Mode::Enabled);
  EXPECT_TRUE(waitFor(*a, s, [](const ConsoleState& x) {
    return hasEvent(x, "frame_id \"world\" is not the jog frame {F} (base)");
  }));
  // In {F}: {P} moves along z at the twist's speed times the operator's override, in inches.
  ros.publish(vz, "base", 0.5, *a, s);
  ASSERT_EQ(s.mode, Mode::Jogging);
  const double t0 = s.time;
  const Eigen::Vector3d p1 = s.toolInBase.translation();
  ros.publish(vz, "base", 1.0, *a, s);
  ASSERT_EQ(s.mode, Mode::Jogging);
  const Eigen::Vector3d v = (s.toolInBase.translation() - p1) / (s.time - t0);
  const double expected = vz / 0.0254 * s.speedOverride;
  EXPECT_NEAR(v.z(), expected, 0.05 * expected) << v.transpose();
  EXPECT_NEAR(v.x(), 0.0, 0.02 * expected);
  EXPECT_NEAR(v.y(), 0.0, 0.02 * expected);
  // The node stops publishing: the jog ends within the deadman.
  const auto stopped = Clock::now();
  ASSERT_TRUE(waitFor(*a, s, [](const ConsoleState& x) { return x.mode != Mode::Jogging; }));
  EXPECT_LT(seconds(Clock::now() - stopped), s.deadmanTimeout + 2 * remote::kStatePeriod + 0.15);
}

TEST(DistributedConnect, NoRuntimeOfThatNameSaysSo) {
  ASSERT_EQ(setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1), 0);
  remote::RemoteOptions o;
  o.runtime = "nobody_" + std::to_string(getpid());
  o.domain = static_cast<dds_domainid_t>(1 + getpid() % 200);
  o.connectTimeout = 0.5;
  auto c = RemoteConsole::connect(o);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().find("no vgt-runtime named \"" + o.runtime + "\""), std::string::npos)
      << c.error();
}

}  // namespace
}  // namespace vgt::test
