// One RosTopicPublisher::publish (the four topics: JointState of L and of Phi, PoseStamped of
// {P}, the status) of a sers-8dof snapshot on a loopback domain, without a reader and with a
// best-effort reader on a second participant of the same process (the samples then cross the
// loopback interface). docs/distributed.md, "Cost", has the figures.
#include "geometry_msgs.h"
#include "sensor_msgs.h"
#include "vgt_msgs.h"

#include "vgt/config.hpp"
#include "vgt/dds/participant.hpp"
#include "vgt/dds/ros_topics.hpp"
#include "vgt/hardware/sim_backend.hpp"
#include "vgt/runtime/resolved_rate_law.hpp"
#include "vgt/runtime/runtime.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include <unistd.h>

namespace {

using namespace vgt;

void publishBench(benchmark::State& state, bool withReader) {
  setenv("CYCLONEDDS_URI", dds::loopbackConfig().c_str(), 1);
  const auto m = loadManipulator("sers-8dof");
  VirtualClock clock;
  SimBackend sim(*m, clock);
  ResolvedRateLaw law(*m);
  Runtime runtime(*m, sim, law, clock);
  if (!runtime.connect()) {
    state.SkipWithError("runtime connect failed");
    return;
  }
  runtime.step(10);
  const RuntimeSnapshot s = runtime.snapshot();

  const auto domain = static_cast<dds_domainid_t>(1 + getpid() % 200);
  auto participant = dds::Participant::create(domain);
  auto other = dds::Participant::create(domain);
  if (!participant || !other) {
    state.SkipWithError("no DDS participant");
    return;
  }
  auto publisher = dds::RosTopicPublisher::create(*participant, *m, {"bench"});
  if (!publisher) {
    state.SkipWithError(publisher.error().c_str());
    return;
  }
  // Readers of the four topics, from the generated types, that take what arrives.
  dds::Entity topics[4], readers[4];
  const dds_topic_descriptor_t* descs[4] = {
      &sensor_msgs_msg_dds__JointState__desc, &sensor_msgs_msg_dds__JointState__desc,
      &geometry_msgs_msg_dds__PoseStamped__desc, &vgt_msg_dds__Status__desc};
  const char* names[4] = {dds::kRealJointsTopic, dds::kVirtualJointsTopic, dds::kPoseTopic,
                          dds::kStatusTopic};
  if (withReader) {
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    for (int i = 0; i < 4; ++i) {
      const std::string name = (*publisher)->topicName(names[i]);
      topics[i] =
          dds::Entity(dds_create_topic(other->handle(), descs[i], name.c_str(), nullptr, nullptr));
      readers[i] = dds::Entity(dds_create_reader(other->handle(), topics[i].get(), qos, nullptr));
    }
    dds_delete_qos(qos);
    // Discovery over loopback: wait until the first writer has matched its reader.
    dds_publication_matched_status_t st{};
    for (int i = 0; i < 500 && st.current_count == 0; ++i) {
      dds_get_publication_matched_status((*publisher)->writer(names[0]), &st);
      dds_sleepfor(DDS_MSECS(10));
    }
    if (st.current_count == 0) {
      state.SkipWithError("the reader did not match");
      return;
    }
  }
  for (auto _ : state) {
    const Result<> r = (*publisher)->publish(s);
    if (!r) state.SkipWithError(r.error().c_str());
  }
}

void BM_PublishNoReader(benchmark::State& state) {
  publishBench(state, false);
}
void BM_PublishToAReader(benchmark::State& state) {
  publishBench(state, true);
}
BENCHMARK(BM_PublishNoReader);
BENCHMARK(BM_PublishToAReader);

}  // namespace

BENCHMARK_MAIN();
