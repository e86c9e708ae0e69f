// The console protocol's encoding (console_wire.hpp) and the control authority's rules, in one
// process. Commands: every ConsoleCommands call made on a RemoteConsole crosses DDS, is
// carried out on a FakeConsole, and must arrive as the same calls made directly on another
// FakeConsole, argument for argument. State: a ConsoleState of the real runtime, through its
// message and back, field for field; messages that do not fit are refused, naming the field.
#include "../gui/fake_console.hpp"

#include "vgt/config.hpp"
#include "vgt/controller/obstacle_file.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/runtime/program.hpp"
#include "vgt/widgets/remote/console_wire.hpp"
#include "vgt/widgets/remote/control_authority.hpp"
#include "vgt/widgets/remote/remote_console.hpp"
#include "vgt/widgets/runtime_console.hpp"

#include "vgt_console.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>
#include <thread>

namespace vgt::test {
namespace {

using gui::ConsoleState;
using gui::test::FakeConsole;
using gui::test::SentCommand;

std::string cellText(const ObstacleSet& c) {
  return c.obstacles.empty() ? std::string() : writeObstacleSet(c);
}

void expectNear(const Obstacle& a, const Obstacle& b) {
  ASSERT_EQ(a.index(), b.index());
  if (const auto* s = std::get_if<SphereObstacle>(&a)) {
    EXPECT_TRUE(s->centre.isApprox(std::get<SphereObstacle>(b).centre, 1e-12));
    EXPECT_DOUBLE_EQ(s->radius, std::get<SphereObstacle>(b).radius);
  } else if (const auto* x = std::get_if<BoxObstacle>(&a)) {
    EXPECT_TRUE(x->pose.isApprox(std::get<BoxObstacle>(b).pose, 1e-12));
    EXPECT_TRUE(x->halfExtents.isApprox(std::get<BoxObstacle>(b).halfExtents, 1e-12));
  }
}

void expectSame(const SentCommand& a, const SentCommand& b, const Manipulator& m) {
  SCOPED_TRACE(gui::test::toString(a.kind));
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.on, b.on);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.eventId, b.eventId);
  EXPECT_EQ(a.twist, b.twist);
  EXPECT_EQ(a.frame.kind, b.frame.kind);
  EXPECT_TRUE(a.frame.pose.isApprox(b.frame.pose, 1e-12));
  EXPECT_EQ(a.text, b.text);
  EXPECT_EQ(a.limitMode, b.limitMode);
  EXPECT_EQ(a.nullSpace, b.nullSpace);
  // The cell and the program travel as their documents (vgt-obstacles, vgt-program), whose
  // angles are degrees of roll, pitch and yaw: equal to within rounding.
  ASSERT_EQ(a.cell.names, b.cell.names);
  ASSERT_EQ(a.cell.obstacles.size(), b.cell.obstacles.size());
  for (std::size_t i = 0; i < a.cell.obstacles.size(); ++i)
    expectNear(a.cell.obstacles[i], b.cell.obstacles[i]);
  EXPECT_EQ(a.target.kind, b.target.kind);
  EXPECT_EQ(a.target.joints, b.target.joints);
  EXPECT_TRUE(a.target.pose.isApprox(b.target.pose, 1e-12));
  EXPECT_EQ(a.target.frame.kind, b.target.frame.kind);
  EXPECT_TRUE(a.target.frame.pose.isApprox(b.target.frame.pose, 1e-12));
  EXPECT_EQ(a.target.speed, b.target.speed);
  ASSERT_EQ(a.program == nullptr, b.program == nullptr);
  if (a.program) {
    EXPECT_EQ(a.program->name, b.program->name);
    ASSERT_EQ(a.program->waypoints.size(), b.program->waypoints.size());
    for (std::size_t i = 0; i < a.program->waypoints.size(); ++i) {
      const Waypoint &wa = a.program->waypoints[i], &wb = b.program->waypoints[i];
      EXPECT_EQ(wa.name, wb.name);
      EXPECT_EQ(wa.target, wb.target);
      EXPECT_EQ(wa.speed, wb.speed);
      EXPECT_EQ(wa.dwell, wb.dwell);
      EXPECT_TRUE(wa.virtualJoints->isApprox(*wb.virtualJoints, 1e-12));
      EXPECT_TRUE(wa.realJoints->isApprox(*wb.realJoints, 1e-12));
      EXPECT_TRUE(wa.pose->isApprox(*wb.pose, 1e-12));
    }
  }
  (void)m;
  EXPECT_EQ(a.singleStep, b.singleStep);
}

// The same calls, with arguments no default would give, on any ConsoleCommands.
void callEverything(gui::ConsoleCommands& c, const Manipulator& m) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(12.5, -3.25, 40.0);
  p.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  ObstacleSet cell;
  cell.obstacles.push_back(SphereObstacle{Eigen::Vector3d(100, 5, -2), 7.5});
  cell.obstacles.push_back(BoxObstacle{p, Eigen::Vector3d(3, 4, 5)});
  cell.names = {"pipe", "tank"};
  // A configuration inside every limit: the description's start, Phi from it by module FK.
  const JointVector real = *m.startReal;
  JointVector phi;
  m.realToVirtual(real, phi);
  auto program = std::make_shared<Program>();
  program->name = "wire";
  program->manipulator = m.name();
  program->waypoints.push_back(teachWaypoint("w1", m, phi, real));
  program->waypoints.back().dwell = 1.5;
  MoveTarget target;
  target.kind = MoveTarget::Kind::Cartesian;
  target.pose = p;
  target.frame = ControlFrame::user(p.inverse());
  target.speed = 0.4;
  MoveTarget joints;
  joints.kind = MoveTarget::Kind::Real;
  joints.joints = real;
  c.enable(true);
  c.enable(false);
  c.estop();
  c.acknowledge(42);
  c.reset();
  c.permitRecovery(3);
  c.setSpeedOverride(0.37);
  c.setJogFrame(ControlFrame::user(p), "user1");
  c.setJogFrame(ControlFrame::tool(), "tool");
  c.setLimitMode(LimitMode::Sns);
  c.setNullSpace(gui::NullSpaceObjective::Manipulability, 0.15);
  c.setCell(cell, "cells/site.json");
  c.setCell(ObstacleSet{}, "");
  c.setClearance(2.75);
  Twist t;
  t << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6;
  c.jogCartesian(t);
  c.jogVirtual(4, -0.8);
  c.jogReal(6, 0.9);
  c.stepCartesian(2, -0.1);
  c.stepVirtual(1, 0.0174);
  c.stepReal(7, 1.0);
  c.moveTo(target);
  c.moveTo(joints);
  c.playProgram(program, 0, true);
  c.refreshHold();
  c.stopMotion();
  c.holdLost("the window lost the focus");
  c.noteWarning("a cell file that cannot be read");
}

class ConsoleWire : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1), 0);
    manipulator = loadManipulator("sers-8dof");
  }
  std::unique_ptr<Manipulator> manipulator;
};

TEST_F(ConsoleWire, EveryCommandArrivesAsTheViewSentIt) {
  const auto domain = static_cast<dds_domainid_t>(1 + getpid() % 200);
  Result<dds::Participant> p = dds::Participant::create(domain);
  ASSERT_TRUE(p) << p.error();
  const std::string name = "wire_" + std::to_string(getpid());
  // The runtime's side, by hand: its description, and a reader of the commands.
  auto dt = remote::makeTopic(p->handle(), remote::Stream::Description,
                              remote::topicName(name, remote::kDescriptionTopic));
  ASSERT_TRUE(dt);
  auto dw = remote::makeWriter(p->handle(), dt->get(), remote::Stream::Description, 0.15);
  ASSERT_TRUE(dw);
  std::string json = builtinConfigText("sers-8dof"), n = name, backend = "sim";
  vgt_console_Description d{n.data(), json.data(), backend.data()};
  ASSERT_GE(dds_write(dw->get(), &d), 0);
  auto ct = remote::makeTopic(p->handle(), remote::Stream::Commands,
                              remote::topicName(name, remote::kCommandsTopic));
  ASSERT_TRUE(ct);
  auto cr = remote::makeReader(p->handle(), ct->get(), remote::Stream::Commands, 0.15);
  ASSERT_TRUE(cr);

  remote::RemoteOptions o;
  o.runtime = name;
  o.domain = domain;
  auto console = remote::RemoteConsole::connect(o);
  ASSERT_TRUE(console) << console.error();
  // Commands are sent once the reader has matched the console's writer (reliable from then).
  for (int i = 0; i < 500; ++i) {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(cr->get(), &st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  FakeConsole direct, wire;
  callEverything(direct, *manipulator);
  callEverything(**console, *manipulator);
  for (int i = 0; i < 500 && wire.sent.size() < direct.sent.size(); ++i) {
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    const dds_return_t got = dds_take(cr->get(), samples, infos, 64, 64);
    for (dds_return_t k = 0; k < got; ++k) {
      if (!infos[k].valid_data) continue;
      const auto& c = *static_cast<const vgt_console_Command*>(samples[k]);
      if (c.kind == vgt_console_HEARTBEAT) continue;
      const Result<> r = remote::dispatch(c, *manipulator, wire);
      EXPECT_TRUE(r) << remote::commandName(c.kind) << ": " << (r ? "" : r.error());
    }
    if (got > 0) dds_return_loan(cr->get(), samples, got);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(wire.sequence(), direct.sequence());
  for (std::size_t i = 0; i < direct.sent.size(); ++i)
    expectSame(wire.sent[i], direct.sent[i], *manipulator);
}

TEST_F(ConsoleWire, TheRuntimesStateArrivesFieldForField) {
  gui::RuntimeConsole::Options ro;
  ro.virtualTime = true;
  ro.backendOptions.configDescription = "sers-8dof";
  std::shared_ptr<const Manipulator> m = loadManipulator("sers-8dof");
  auto rc = gui::RuntimeConsole::create(m, ro);
  ASSERT_TRUE(rc) << rc.error();
  ObstacleSet cell;
  cell.obstacles.push_back(SphereObstacle{Eigen::Vector3d(150, 30, 0), 6.0});
  cell.names = {"drum"};
  (*rc)->setCell(cell, "drum.json");
  (*rc)->connect();
  (*rc)->advance(0.2);
  (*rc)->enable(true);
  (*rc)->advance(0.2);
  Twist t = Twist::Zero();
  t[0] = 0.5;
  for (int i = 0; i < 20; ++i) {
    (*rc)->jogCartesian(t);
    (*rc)->advance(0.02);
  }
  (*rc)->estop();
  (*rc)->advance(0.05);
  ConsoleState s;
  ASSERT_TRUE((*rc)->snapshot(s));
  ASSERT_EQ(s.mode, Mode::Fault);
  ASSERT_FALSE(s.events.empty());
  remote::StateMessage msg;
  remote::AuthorityView a{"console-1", "alice@room", true};
  ConsoleState back;
  back.events = s.events;  // the events travel on their own topic
  for (gui::ConsoleEvent& e : back.events) e.acknowledged = true;
  remote::AuthorityView aBack;
  std::uint64_t rev = 0;
  const Result<> r = remote::readState(msg.fill(s, a), *m, back, aBack, rev);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(back.sequence, s.sequence);
  EXPECT_EQ(back.time, s.time);
  EXPECT_EQ(back.manipulator, s.manipulator);
  EXPECT_EQ(back.backendState, s.backendState);
  EXPECT_EQ(back.connected, s.connected);
  EXPECT_EQ(back.mode, s.mode);
  EXPECT_EQ(back.estopLatched, s.estopLatched);
  EXPECT_EQ(back.faultReason, s.faultReason);
  EXPECT_EQ(back.stopReason, s.stopReason);
  EXPECT_EQ(back.phi, s.phi);
  EXPECT_EQ(back.phiMin, s.phiMin);
  EXPECT_EQ(back.phiMax, s.phiMax);
  EXPECT_EQ(back.realCommanded, s.realCommanded);
  EXPECT_EQ(back.realMeasured, s.realMeasured);
  EXPECT_EQ(back.realMin, s.realMin);
  EXPECT_EQ(back.realMax, s.realMax);
  EXPECT_TRUE(back.toolInBase.isApprox(s.toolInBase, 1e-12));
  EXPECT_TRUE(back.frameInBase.isApprox(s.frameInBase, 1e-12));
  EXPECT_EQ(back.frameName, s.frameName);
  EXPECT_EQ(back.sigmaMin, s.sigmaMin);
  EXPECT_EQ(back.conditionNumber, s.conditionNumber);
  EXPECT_EQ(back.unfollowed, s.unfollowed);
  EXPECT_EQ(back.taskMask, s.taskMask);
  EXPECT_EQ(back.speedOverride, s.speedOverride);
  EXPECT_EQ(back.loop.cycles, s.loop.cycles);
  EXPECT_EQ(back.deadmanTimeout, s.deadmanTimeout);
  EXPECT_EQ(cellText(back.cell), cellText(s.cell));
  EXPECT_EQ(back.cellSource, "drum.json");
  EXPECT_EQ(back.clearance, s.clearance);
  EXPECT_EQ(back.nearest.distance, s.nearest.distance);
  EXPECT_EQ(back.nearestObstacle, s.nearestObstacle);
  EXPECT_EQ(aBack.holder, "console-1");
  EXPECT_EQ(aBack.holderName, "alice@room");
  EXPECT_TRUE(aBack.externalInput);
  // The E-stop's fault is not acknowledged yet: the flag comes back as the runtime keeps it.
  for (std::size_t i = 0; i < s.events.size(); ++i)
    EXPECT_EQ(back.events[i].acknowledged, s.events[i].acknowledged) << s.events[i].text;
}

TEST_F(ConsoleWire, AStateThatDoesNotFitIsRefusedNamingTheField) {
  std::shared_ptr<const Manipulator> m = loadManipulator("sers-8dof");
  ConsoleState s;
  s.phi = JointVector::Zero(m->virtualDof());
  s.phiMin = s.phiMax = s.phi;
  s.realCommanded = s.realMeasured = s.realMin = s.realMax = JointVector::Zero(m->realDof());
  remote::StateMessage msg;
  ConsoleState out;
  remote::AuthorityView a;
  std::uint64_t rev = 0;
  ASSERT_TRUE(remote::readState(msg.fill(s, {}), *m, out, a, rev));
  // Phi of another manipulator.
  s.phi = JointVector::Zero(m->virtualDof() + 1);
  Result<> r = remote::readState(msg.fill(s, {}), *m, out, a, rev);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("phi: 9 values, the manipulator has 8"), std::string::npos) << r.error();
  // A pose whose rotation is not one.
  s.phi = JointVector::Zero(m->virtualDof());
  vgt_console_State bad = msg.fill(s, {});
  bad.tool_in_base[3] = 2.0;
  r = remote::readState(bad, *m, out, a, rev);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("tool_in_base"), std::string::npos) << r.error();
  // A mode past the last.
  bad = msg.fill(s, {});
  bad.mode = 77;
  r = remote::readState(bad, *m, out, a, rev);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("mode: 77"), std::string::npos) << r.error();
}

TEST(ConsoleWireQos, EachStreamHasTheQosOfWhatItIs) {
  struct Expected {
    remote::Stream stream;
    dds_reliability_kind_t reliability;
    dds_durability_kind_t durability;
    std::int32_t depth;
    dds_duration_t deadline;
  };
  const double deadman = 0.15;
  for (const Expected& e :
       {Expected{remote::Stream::Commands, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 64,
                 DDS_MSECS(150)},
        Expected{remote::Stream::State, DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, 1,
                 DDS_INFINITY},
        Expected{remote::Stream::Events, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL,
                 remote::kEventHistory, DDS_INFINITY},
        Expected{remote::Stream::Description, DDS_RELIABILITY_RELIABLE,
                 DDS_DURABILITY_TRANSIENT_LOCAL, 1, DDS_INFINITY}}) {
    dds_qos_t* q = remote::makeQos(e.stream, deadman);
    dds_reliability_kind_t rel{};
    dds_duration_t blocking = 0;
    ASSERT_TRUE(dds_qget_reliability(q, &rel, &blocking));
    EXPECT_EQ(rel, e.reliability);
    dds_durability_kind_t dur{};
    ASSERT_TRUE(dds_qget_durability(q, &dur));
    EXPECT_EQ(dur, e.durability);
    dds_history_kind_t hist{};
    std::int32_t depth = 0;
    ASSERT_TRUE(dds_qget_history(q, &hist, &depth));
    EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(depth, e.depth);
    dds_duration_t deadline = DDS_INFINITY;
    dds_qget_deadline(q, &deadline);  // unset: infinite
    EXPECT_EQ(deadline, e.deadline);
    dds_delete_qos(q);
  }
}

TEST(ControlAuthority, OneHolderAtATimeAndNoTakeWhileAMotionRuns) {
  remote::ControlAuthority a;
  EXPECT_FALSE(a.holds("A"));
  auto d = a.take("A", "alice", false);
  EXPECT_TRUE(d.granted);
  EXPECT_EQ(d.why, "alice takes control");
  EXPECT_TRUE(a.holds("A"));
  // Refused while a motion runs, whoever asks.
  d = a.take("B", "bob", true);
  EXPECT_FALSE(d.granted);
  EXPECT_EQ(d.why, "a motion runs (control: alice)");
  EXPECT_TRUE(a.holds("A"));
  EXPECT_FALSE(a.holds("B"));
  // External input is the holder's to switch, and a hand-over switches it off.
  EXPECT_FALSE(a.setExternalInput("B", true));
  EXPECT_TRUE(a.setExternalInput("A", true));
  EXPECT_TRUE(a.view().externalInput);
  d = a.take("B", "bob", false);
  EXPECT_TRUE(d.granted);
  EXPECT_EQ(d.why, "bob takes control from alice");
  EXPECT_TRUE(a.holds("B"));
  EXPECT_FALSE(a.holds("A"));
  EXPECT_FALSE(a.view().externalInput);
  EXPECT_EQ(a.view().holderName, "bob");
  // Only the holder releases.
  a.release("A");
  EXPECT_TRUE(a.holds("B"));
  a.release("B");
  EXPECT_FALSE(a.holds("B"));
  EXPECT_TRUE(a.view().holder.empty());
}

TEST(ControlAuthority, AHolderThatGoesSilentIsReportedOnce) {
  remote::ControlAuthority a;
  a.heard("A", 10.0);
  ASSERT_TRUE(a.take("A", "alice", false).granted);
  EXPECT_FALSE(a.lostHolder(10.1, 0.15));
  EXPECT_TRUE(a.lostHolder(10.2, 0.15));
  EXPECT_FALSE(a.lostHolder(10.3, 0.15));  // once per silence
  a.heard("B", 10.4);                      // another console's life changes nothing
  EXPECT_FALSE(a.lostHolder(10.5, 0.15));
  a.heard("A", 11.0);  // back
  EXPECT_FALSE(a.lostHolder(11.1, 0.15));
  EXPECT_TRUE(a.lostHolder(11.2, 0.15));
}

}  // namespace
}  // namespace vgt::test
