// The runtime's ROS 2 topics over loopback: a Runtime in virtual time publishes, and a
// subscriber in another process (vgt_dds_echo, built from the IDL alone) reads. What it prints is
// checked against the Runtime's own snapshot, against FK computed here from Phi, and against
// ROS 2's names for the types, written out from ROS 2's message definitions.
#include "run_command.hpp"

#include "vgt/config.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/dds/ros_topics.hpp"
#include "vgt/hardware/sim_backend.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <sstream>
#include <thread>

namespace vgt::test {
namespace {

// A domain of its own per test process, so that tests running in parallel never match.
dds_domainid_t testDomain() {
  return static_cast<dds_domainid_t>(1 + getpid() % 200);
}

class RosTopicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The child inherits it: both ends discover each other on lo only.
    ASSERT_EQ(setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1), 0);
    manipulator = loadManipulator("sers-8dof");
    sim = std::make_unique<SimBackend>(*manipulator, clock);
    law = std::make_unique<ResolvedRateLaw>(*manipulator);
    runtime = std::make_unique<Runtime>(*manipulator, *sim, *law, clock);
    const Result<> connected = runtime->connect();
    ASSERT_TRUE(connected) << connected.error();
    // Away from the start configuration, so that no joint reads a default.
    runtime->enable();
    for (int i = 0; i < 200 && runtime->snapshot().mode != Mode::Enabled; ++i) runtime->step();
    ASSERT_EQ(runtime->snapshot().mode, Mode::Enabled);
    for (int i = 0; i < 100; ++i) {
      runtime->jogVirtual(0, 0.2);
      if (manipulator->virtualDof() > 3) runtime->jogVirtual(3, -0.1);
      runtime->step();
    }
    runtime->stopMotion();
    runtime->step(50);
    auto participantOr = dds::Participant::create(testDomain());
    ASSERT_TRUE(participantOr) << participantOr.error();
    participant = std::make_unique<dds::Participant>(std::move(*participantOr));
  }
  void TearDown() override {
    publisher.reset();
    participant.reset();
    runtime.reset();
  }

  std::unique_ptr<dds::RosTopicPublisher> makePublisher(const dds::RosTopicOptions& o = {}) {
    auto p = dds::RosTopicPublisher::create(*participant, *manipulator, o);
    EXPECT_TRUE(p) << p.error();
    return p ? std::move(*p) : nullptr;
  }

  // Runs the subscriber while publishing `s` at 50 Hz, as a display thread would.
  CommandResult echoWhilePublishing(const RuntimeSnapshot& s, const std::string& ns,
                                    std::int64_t stampNs) {
    std::atomic<bool> done{false};
    CommandResult result{-1, {}};
    std::thread child([&] {
      result = runCommand(std::string(VGT_DDS_ECHO) + " " + std::to_string(testDomain()) + " " +
                          ns + " 20");
      done = true;
    });
    while (!done) {
      const Result<> r = publisher->publish(s, stampNs);
      EXPECT_TRUE(r) << r.error();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    child.join();
    return result;
  }

  VirtualClock clock;
  std::unique_ptr<Manipulator> manipulator;
  std::unique_ptr<SimBackend> sim;
  std::unique_ptr<ResolvedRateLaw> law;
  std::unique_ptr<Runtime> runtime;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::RosTopicPublisher> publisher;
};

// The echo's lines, by their first two words ("real joint", "pose position", ...): the rest.
std::multimap<std::string, std::string> parse(const std::string& out) {
  std::multimap<std::string, std::string> m;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string a, b, rest;
    l >> a >> b;
    std::getline(l >> std::ws, rest);
    m.emplace(a + " " + b, rest);
  }
  return m;
}

std::vector<std::string> all(const std::multimap<std::string, std::string>& m,
                             const std::string& key) {
  std::vector<std::string> v;
  for (auto [it, end] = m.equal_range(key); it != end; ++it) v.push_back(it->second);
  return v;
}

void expectJoints(const std::vector<std::string>& lines, const std::vector<std::string>& names,
                  const JointVector& values, const std::vector<double>& toSi) {
  ASSERT_EQ(lines.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::istringstream l(lines[i]);
    std::string name;
    double position = 0.0;
    l >> name >> position;
    EXPECT_EQ(name, names[i]);
    // Printed with 17 digits: the double that was sent, exactly.
    EXPECT_EQ(position, values[static_cast<Eigen::Index>(i)] * toSi[i]) << name;
  }
}

TEST_F(RosTopicsTest, SubscriberInAnotherProcessReadsTheRuntimeState) {
  publisher = makePublisher({"vgt"});
  ASSERT_TRUE(publisher);
  const RuntimeSnapshot s = runtime->snapshot();
  const std::int64_t stamp = 1700000000LL * 1000000000LL + 123456789;
  const CommandResult r = echoWhilePublishing(s, "vgt", stamp);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  const auto m = parse(r.out);

  // REP 103: metres and radians; the model is in inches.
  std::vector<double> realSi, virtualSi;
  for (int i = 0; i < manipulator->realDof(); ++i)
    realSi.push_back(manipulator->realIsAngle(i) ? 1.0 : 0.0254);
  for (int i = 0; i < manipulator->virtualDof(); ++i)
    virtualSi.push_back(manipulator->virtualIsAngle(i) ? 1.0 : 0.0254);
  expectJoints(all(m, "real joint"), manipulator->realNames(), s.realMeasured, realSi);
  expectJoints(all(m, "virtual joint"), manipulator->virtualNames(), s.phi, virtualSi);
  EXPECT_EQ(all(m, "real frame"), std::vector<std::string>{"B"});
  EXPECT_EQ(all(m, "real stamp"), std::vector<std::string>{"1700000000 123456789"});
  // No velocity nor effort: ROS 2 allows empty arrays.
  const std::string n = std::to_string(manipulator->realDof());
  EXPECT_EQ(all(m, "real sizes"), std::vector<std::string>{n + " " + n + " 0 0"});

  // The pose against FK of the published Phi, computed here.
  const Pose fk = manipulator->chain(runtime->config().model).forward(s.phi);
  std::istringstream pos(all(m, "pose position").at(0));
  Eigen::Vector3d p;
  pos >> p.x() >> p.y() >> p.z();
  EXPECT_LT((p - fk.translation() * 0.0254).norm(), 1e-12) << p.transpose();
  std::istringstream ori(all(m, "pose orientation").at(0));
  double qx = 0, qy = 0, qz = 0, qw = 0;
  ori >> qx >> qy >> qz >> qw;
  const Eigen::Quaterniond q(qw, qx, qy, qz);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  EXPECT_LT(Eigen::AngleAxisd(q.toRotationMatrix().transpose() * fk.rotation()).angle(), 1e-9);
  EXPECT_GT(fk.translation().norm(), 1.0);  // a pose that can be told from a default one
  EXPECT_EQ(all(m, "pose frame"), std::vector<std::string>{"B"});

  EXPECT_EQ(all(m, "status mode"), std::vector<std::string>{std::string(toString(s.mode))});
  EXPECT_EQ(all(m, "status cycle"), std::vector<std::string>{std::to_string(s.cycle)});
  EXPECT_EQ(all(m, "status connected"), std::vector<std::string>{"1"});

  // What discovery told the reader of each writer it matched: ROS 2's topic and type names.
  const auto matches = all(m, "match rt/vgt/joint_states");
  ASSERT_EQ(matches.size(), 1U) << r.out;
  EXPECT_EQ(matches[0], "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(all(m, "match rt/vgt/virtual_joint_states"),
            std::vector<std::string>{"sensor_msgs::msg::dds_::JointState_"});
  EXPECT_EQ(all(m, "match rt/vgt/pose"),
            std::vector<std::string>{"geometry_msgs::msg::dds_::PoseStamped_"});
  EXPECT_EQ(all(m, "match rt/vgt/status"), std::vector<std::string>{"vgt::msg::dds_::Status_"});
}

std::string typeName(dds_entity_t writer) {
  char name[256] = {};
  EXPECT_GT(dds_get_type_name(dds_get_topic(writer), name, sizeof name), 0);  // its length
  return name;
}

std::string topicName(dds_entity_t writer) {
  char name[256] = {};
  EXPECT_GT(dds_get_name(dds_get_topic(writer), name, sizeof name), 0);
  return name;
}

TEST_F(RosTopicsTest, TypeAndTopicNamesAreRos2s) {
  publisher = makePublisher();
  ASSERT_TRUE(publisher);
  using dds::kPoseTopic, dds::kRealJointsTopic, dds::kStatusTopic, dds::kVirtualJointsTopic;
  EXPECT_EQ(typeName(publisher->writer(kRealJointsTopic)), "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(typeName(publisher->writer(kVirtualJointsTopic)),
            "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(typeName(publisher->writer(kPoseTopic)), "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_EQ(typeName(publisher->writer(kStatusTopic)), "vgt::msg::dds_::Status_");
  // The namespace from the manipulator's name "sers-8dof", made a ROS 2 name.
  EXPECT_EQ(topicName(publisher->writer(kRealJointsTopic)), "rt/sers_8dof/joint_states");
  EXPECT_EQ(topicName(publisher->writer(kVirtualJointsTopic)), "rt/sers_8dof/virtual_joint_states");
  EXPECT_EQ(topicName(publisher->writer(kPoseTopic)), "rt/sers_8dof/pose");
  EXPECT_EQ(topicName(publisher->writer(kStatusTopic)), "rt/sers_8dof/status");
  EXPECT_EQ(publisher->topicName(kPoseTopic), "rt/sers_8dof/pose");
  EXPECT_EQ(publisher->writer("no_such_topic"), 0);
}

TEST_F(RosTopicsTest, StateWritersAreBestEffortKeepLastOneVolatile) {
  publisher = makePublisher();
  ASSERT_TRUE(publisher);
  for (const char* t :
       {dds::kRealJointsTopic, dds::kVirtualJointsTopic, dds::kPoseTopic, dds::kStatusTopic}) {
    dds_qos_t* qos = dds_create_qos();
    ASSERT_EQ(dds_get_qos(publisher->writer(t), qos), DDS_RETCODE_OK) << t;
    dds_reliability_kind_t reliability{};
    dds_duration_t blocking = 0;
    ASSERT_TRUE(dds_qget_reliability(qos, &reliability, &blocking)) << t;
    EXPECT_EQ(reliability, DDS_RELIABILITY_BEST_EFFORT) << t;
    dds_history_kind_t history{};
    std::int32_t depth = 0;
    ASSERT_TRUE(dds_qget_history(qos, &history, &depth)) << t;
    EXPECT_EQ(history, DDS_HISTORY_KEEP_LAST) << t;
    EXPECT_EQ(depth, 1) << t;
    dds_durability_kind_t durability{};
    ASSERT_TRUE(dds_qget_durability(qos, &durability)) << t;
    EXPECT_EQ(durability, DDS_DURABILITY_VOLATILE) << t;
    dds_delete_qos(qos);
  }
}

TEST_F(RosTopicsTest, ASnapshotOfAnotherManipulatorIsRefused) {
  publisher = makePublisher();
  ASSERT_TRUE(publisher);
  RuntimeSnapshot s = runtime->snapshot();
  s.realMeasured.resize(s.realMeasured.size() - 1);
  const Result<> r = publisher->publish(s);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("sers-8dof"), std::string::npos) << r.error();
  EXPECT_TRUE(publisher->publish(runtime->snapshot()));
}

TEST(Participant, TakesItsDomainsConfigurationAsText) {
  // A domain id no other test process takes (theirs are 1..200).
  auto p = dds::Participant::create(230 - getpid() % 20, dds::loopbackConfig());
  ASSERT_TRUE(p) << p.error();
  EXPECT_GT(p->handle(), 0);
  EXPECT_EQ(p->domain(), static_cast<dds_domainid_t>(230 - getpid() % 20));
}

TEST(Participant, ARejectedConfigurationNamesTheDomain) {
  auto p =
      dds::Participant::create(229 - getpid() % 20, "<CycloneDDS><NoSuchElement/></CycloneDDS>");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().find("DDS domain " + std::to_string(229 - getpid() % 20)), std::string::npos)
      << p.error();
}

TEST(RosName, MakesAManipulatorNameARos2Name) {
  EXPECT_EQ(dds::rosName("sers-8dof"), "sers_8dof");
  EXPECT_EQ(dds::rosName("Planar Truss"), "planar_truss");
  EXPECT_EQ(dds::rosName("8dof"), "_8dof");
  EXPECT_EQ(dds::rosName(""), "");
}

}  // namespace
}  // namespace vgt::test
