// A ROS 2-style subscriber written from the IDL alone (the generated types, no vgt code): it
// reads one sample of each of the runtime's topics in namespace NS on domain DOMAIN and prints
// it, one line a field, together with what discovery reports of the writer it matched (its topic
// and type name). Cyclone reads its configuration from CYCLONEDDS_URI, as any process does.
//   vgt_dds_echo DOMAIN NS [TIMEOUT_S]
// Exit code 0 when every topic delivered a sample, 1 on a timeout (naming the topic), 2 on
// bad arguments or a DDS error.
#include "geometry_msgs.h"
#include "sensor_msgs.h"
#include "vgt_msgs.h"

#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

struct Reader {
  std::string topic;
  dds_entity_t reader = 0;
};

Reader makeReader(dds_entity_t participant, const dds_topic_descriptor_t* desc,
                  const std::string& name) {
  const dds_entity_t topic = dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr);
  if (topic < 0) {
    std::fprintf(stderr, "topic %s: %s\n", name.c_str(), dds_strretcode(topic));
    std::exit(2);
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t r = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (r < 0) {
    std::fprintf(stderr, "reader %s: %s\n", name.c_str(), dds_strretcode(r));
    std::exit(2);
  }
  return {name, r};
}

// Takes one sample into `sample`, waiting up to the deadline; prints the matched writer.
bool takeOne(const Reader& r, void* sample, std::chrono::steady_clock::time_point deadline) {
  void* samples[1] = {sample};
  dds_sample_info_t info;
  while (std::chrono::steady_clock::now() < deadline) {
    const dds_return_t n = dds_take(r.reader, samples, &info, 1, 1);
    if (n > 0 && info.valid_data) {
      dds_instance_handle_t handles[4];
      const dds_return_t m = dds_get_matched_publications(r.reader, handles, 4);
      for (dds_return_t i = 0; i < m && i < 4; ++i) {
        dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(r.reader, handles[i]);
        if (!e) continue;
        std::printf("match %s %s\n", e->topic_name, e->type_name);
        dds_builtintopic_free_endpoint(e);
      }
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::fprintf(stderr, "no sample on %s\n", r.topic.c_str());
  return false;
}

void printJoints(const char* label, const sensor_msgs_msg_dds__JointState_& js) {
  std::printf("%s frame %s\n", label, js.header.frame_id);
  std::printf("%s stamp %d %u\n", label, js.header.stamp.sec, js.header.stamp.nanosec);
  for (std::uint32_t i = 0; i < js.name._length; ++i)
    std::printf("%s joint %s %.17g\n", label, js.name._buffer[i],
                i < js.position._length ? js.position._buffer[i] : 0.0);
  std::printf("%s sizes %u %u %u %u\n", label, js.name._length, js.position._length,
              js.velocity._length, js.effort._length);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: vgt_dds_echo DOMAIN NS [TIMEOUT_S]\n");
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::strtoul(argv[1], nullptr, 10));
  const std::string prefix = std::string("rt/") + argv[2] + "/";
  const double timeout = argc > 3 ? std::strtod(argv[3], nullptr) : 10.0;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout));

  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) {
    std::fprintf(stderr, "participant: %s\n", dds_strretcode(participant));
    return 2;
  }
  const Reader real =
      makeReader(participant, &sensor_msgs_msg_dds__JointState__desc, prefix + "joint_states");
  const Reader virt = makeReader(participant, &sensor_msgs_msg_dds__JointState__desc,
                                 prefix + "virtual_joint_states");
  const Reader pose =
      makeReader(participant, &geometry_msgs_msg_dds__PoseStamped__desc, prefix + "pose");
  const Reader status = makeReader(participant, &vgt_msg_dds__Status__desc, prefix + "status");

  int rc = 0;
  sensor_msgs_msg_dds__JointState_* js = sensor_msgs_msg_dds__JointState___alloc();
  if (takeOne(real, js, deadline))
    printJoints("real", *js);
  else
    rc = 1;
  sensor_msgs_msg_dds__JointState__free(js, DDS_FREE_ALL);
  js = sensor_msgs_msg_dds__JointState___alloc();
  if (takeOne(virt, js, deadline))
    printJoints("virtual", *js);
  else
    rc = 1;
  sensor_msgs_msg_dds__JointState__free(js, DDS_FREE_ALL);

  geometry_msgs_msg_dds__PoseStamped_* ps = geometry_msgs_msg_dds__PoseStamped___alloc();
  if (takeOne(pose, ps, deadline)) {
    std::printf("pose frame %s\n", ps->header.frame_id);
    std::printf("pose position %.17g %.17g %.17g\n", ps->pose.position.x, ps->pose.position.y,
                ps->pose.position.z);
    std::printf("pose orientation %.17g %.17g %.17g %.17g\n", ps->pose.orientation.x,
                ps->pose.orientation.y, ps->pose.orientation.z, ps->pose.orientation.w);
  } else {
    rc = 1;
  }
  geometry_msgs_msg_dds__PoseStamped__free(ps, DDS_FREE_ALL);

  vgt_msg_dds__Status_* st = vgt_msg_dds__Status___alloc();
  if (takeOne(status, st, deadline)) {
    std::printf("status mode %s\n", st->mode);
    std::printf("status cycle %llu\n", static_cast<unsigned long long>(st->cycle));
    std::printf("status connected %d\n", st->connected ? 1 : 0);
    std::printf("status backend %s\n", st->backend_state);
  } else {
    rc = 1;
  }
  vgt_msg_dds__Status__free(st, DDS_FREE_ALL);
  std::fflush(stdout);
  dds_delete(participant);
  return rc;
}
