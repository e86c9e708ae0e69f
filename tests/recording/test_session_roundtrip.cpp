// A session recorded in virtual time reads back as the runtime published it: every cycle's
// state (checked against the snapshots the test took after each cycle), every event (against
// pollEvents), every command the test sent, the attachments; and a file cut at any of many
// byte offsets opens with a prefix of the cycles.
#include "session_fixture.hpp"

#include "vgt/controller/obstacle_file.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>

namespace vgt::test {
namespace {

using nlohmann::json;

class SessionRoundTrip : public SessionFixture {
 protected:
  // connect, enable, two Cartesian jogs, a real-joint jog, a move, an override, a console
  // note, E-stop, reset, enable.
  void runSession() {
    for (int i = 0; i < 10 && !runtime->snapshot().connected; ++i) step();
    runtime->enable();
    step(2);
    for (int i = 0; i < 50; ++i) {  // a held button repeats its jog every cycle
      runtime->jogCartesian((Twist() << 0, 0, 0.5, 0, 0, 0).finished(), ControlFrame::base());
      step();
    }
    for (int i = 0; i < 50; ++i) {
      runtime->jogCartesian((Twist() << 0.3, 0, 0, 0, 0, 0).finished(), ControlFrame::tool());
      step();
    }
    runtime->stopMotion();
    step(5);
    for (int i = 0; i < 30; ++i) {
      runtime->jogReal(2, 1.0);
      step();
    }
    step(60);  // the deadman runs out
    MoveTarget t;
    t.joints = runtime->snapshot().phi;
    t.joints[0] += 0.05;
    runtime->moveTo(t);
    for (int i = 0; i < 200; ++i) {
      runtime->deadman();
      step();
    }
    runtime->setSpeedOverride(0.5);
    step(3);
    runtime->noteOperator("acknowledge", R"({"events": 3})");
    runtime->emergencyStop();
    step(3);
    runtime->resetFault();
    step(3);
    runtime->enable();
    step(3);
  }
};

TEST_F(SessionRoundTrip, EveryChannelReadsBackAsTheRuntimePublishedIt) {
  RecordingOptions o;
  o.path = file("session.mcap");
  o.chunkSize = 32 * 1024;
  const ObstacleSet cell = parseObstacleSet(builtinCellText("obstacles/sers-cell.json"), "cell");
  o.cell = writeObstacleSet(cell);
  o.settings = R"({"limit_mode": "sns"})";
  const Result<std::string> started = runtime->startRecording(o);
  ASSERT_TRUE(started) << started.error();
  EXPECT_EQ(*started, o.path);
  runSession();
  const Result<> stopped = runtime->stopRecording();
  ASSERT_TRUE(stopped) << stopped.error();
  step(10);  // after the end: not recorded

  const Result<SessionRecording> opened = SessionRecording::open(o.path);
  ASSERT_TRUE(opened) << opened.error();
  const SessionRecording& r = *opened;
  const std::size_t recorded = states.size() - 10;
  EXPECT_FALSE(r.truncated());
  EXPECT_EQ(r.cycleCount(), recorded);
  EXPECT_EQ(r.startTime(), states.front().time);
  EXPECT_EQ(r.endTime(), states[recorded - 1].time);
  EXPECT_EQ(r.period(), config.period);
  EXPECT_EQ(r.manipulatorName(), "sers-8dof");
  EXPECT_EQ(r.backend(), sim->name());
  EXPECT_EQ(r.manipulatorDescription(), builtinConfigText("sers-8dof"));
  EXPECT_EQ(parseObstacleSet(r.cellDescription(), "recorded").obstacles.size(),
            cell.obstacles.size());
  const json settings = json::parse(r.settings());
  EXPECT_EQ(settings["session"]["limit_mode"], "sns");
  EXPECT_EQ(settings["runtime"]["period"], config.period);

  // Per cycle: the state at its time, and half a period later (still that cycle).
  for (std::size_t i = 0; i < recorded; ++i) {
    const Result<RuntimeSnapshot> at = r.stateAt(states[i].time);
    ASSERT_TRUE(at) << at.error();
    expectSameState(states[i], *at);
    EXPECT_EQ(r.stateAt(states[i].time + config.period / 2)->cycle, states[i].cycle);
  }
  EXPECT_EQ(r.stateAt(states.front().time - 10.0)->cycle, states.front().cycle);
  EXPECT_EQ(r.stateAt(states.back().time + 10.0)->cycle, states[recorded - 1].cycle);

  // One message per cycle on each per-cycle channel.
  const auto& counts = r.file().statistics().channelMessageCounts;
  for (const char* topic : {topics::kJoints, topics::kPose, topics::kStatus}) {
    const mcap::Channel* c = r.file().channel(topic);
    ASSERT_NE(c, nullptr) << topic;
    EXPECT_EQ(counts.at(c->id), recorded) << topic;
  }
  // Loop statistics once a second of the runtime's clock.
  const double span = r.endTime() - r.startTime();
  const mcap::Channel* loop = r.file().channel(topics::kLoop);
  ASSERT_NE(loop, nullptr);
  EXPECT_EQ(counts.at(loop->id), static_cast<std::uint64_t>(std::floor(span)) + 1);
  EXPECT_GT(r.loopAt(r.endTime()).cycles, 0U);

  // The events, as pollEvents gave them (those after the end excluded).
  std::vector<Event> expected;
  for (const Event& e : events)
    if (e.cycle <= states[recorded - 1].cycle) expected.push_back(e);
  ASSERT_EQ(r.events().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(r.events()[i].time, expected[i].time);
    EXPECT_EQ(r.events()[i].cycle, expected[i].cycle);
    EXPECT_EQ(r.events()[i].severity, expected[i].severity);
    EXPECT_EQ(r.events()[i].kind, expected[i].kind);
    EXPECT_EQ(r.events()[i].message(), expected[i].message());
  }

  // The commands the test sent, once each: a held jog is one command, a changed one another.
  std::vector<std::string> kinds;
  for (const RecordedCommand& c : r.commands()) kinds.push_back(c.kind);
  EXPECT_EQ(kinds, (std::vector<std::string>{"enable", "jog_cartesian", "jog_cartesian", "stop",
                                             "jog_real", "move_to", "speed_override", "acknowledge",
                                             "estop", "reset", "enable"}));
  ASSERT_EQ(r.commands().size(), kinds.size());
  const json first = json::parse(r.commands()[1].json);
  EXPECT_EQ(first["frame"], "base");
  EXPECT_EQ(first["twist"], json({0.0, 0.0, 0.5, 0.0, 0.0, 0.0}));
  const json second = json::parse(r.commands()[2].json);
  EXPECT_EQ(second["frame"], "tool");
  EXPECT_EQ(second["twist"][0], 0.3);
  EXPECT_NE(r.commands()[2].summary.find("vx 0.3"), std::string::npos) << r.commands()[2].summary;
  const json real = json::parse(r.commands()[4].json);
  EXPECT_EQ(real["joint"], 2);
  EXPECT_EQ(real["rate"], 1.0);
  EXPECT_EQ(json::parse(r.commands()[6].json)["fraction"], 0.5);
  EXPECT_EQ(json::parse(r.commands()[7].json)["events"], 3);
  // Each command lies in the cycle that picked it up: the E-stop in the cycle that latched it.
  for (const RecordedCommand& c : r.commands()) EXPECT_LE(c.time, r.endTime());
  const RecordedCommand& estop = r.commands()[8];
  const RuntimeSnapshot latched = *r.stateAt(estop.time);
  EXPECT_EQ(latched.cycle, estop.cycle);
  EXPECT_TRUE(latched.estop);
  EXPECT_EQ(latched.mode, Mode::Fault);
}

TEST_F(SessionRoundTrip, AFileCutAtAnyOfManyOffsetsOpensWithAPrefixOfTheCycles) {
  RecordingOptions o;
  o.path = file("whole.mcap");
  o.chunkSize = 8 * 1024;  // many chunks
  ASSERT_TRUE(runtime->startRecording(o));
  runSession();
  ASSERT_TRUE(runtime->stopRecording());
  std::ifstream in(o.path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  mcap::McapReader whole;
  ASSERT_TRUE(whole.open(o.path));
  ASSERT_GT(whole.chunks().size(), 10U);
  const std::uint64_t firstChunkEnd = whole.chunks().front().offset + whole.chunks().front().length;

  std::vector<std::size_t> offsets;
  for (std::size_t k = 0; k < 60; ++k) offsets.push_back(bytes.size() * k / 60);
  for (std::size_t k = 1; k < 40; ++k) offsets.push_back(bytes.size() - k);  // the summary
  std::uint64_t before = 0;
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    const std::size_t cut = offsets[k];
    SCOPED_TRACE("cut at byte " + std::to_string(cut) + " of " + std::to_string(bytes.size()));
    const std::string path = file("cut.mcap");
    std::filesystem::remove(path);
    {
      std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    }
    const Result<SessionRecording> r = SessionRecording::open(path);
    if (!r) {
      // Only a file cut before its first chunk ends may hold nothing to replay.
      EXPECT_LT(cut, firstChunkEnd) << r.error();
      EXPECT_NE(r.error().find(path), std::string::npos) << r.error();
      continue;
    }
    EXPECT_TRUE(r->truncated());
    const std::uint64_t n = r->cycleCount();
    EXPECT_LE(n, states.size());
    if (k < 60) {  // ascending offsets: never fewer cycles from a longer file
      EXPECT_GE(n, before);
      before = n;
    }
    if (n == 0) continue;
    // A prefix: the first n cycles, each as published, and nothing after them.
    ASSERT_EQ(r->stateAt(r->startTime())->cycle, states.front().cycle);
    const RuntimeSnapshot last = *r->stateAt(r->endTime());
    EXPECT_EQ(last.cycle, states[n - 1].cycle);
    for (std::size_t i = 0; i < n; i += 97) expectSameState(states[i], *r->stateAt(states[i].time));
    expectSameState(states[n - 1], last);
    EXPECT_EQ(r->stateAt(states.back().time)->cycle, states[n - 1].cycle);
  }
}

}  // namespace
}  // namespace vgt::test
