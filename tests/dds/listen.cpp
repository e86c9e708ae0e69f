// A reader of one std_msgs Header_ topic, reliable, configured by CYCLONEDDS_URI alone (the
// secure or the plain configuration, as any process would take it): the DDS Security tests'
// participant in another process.
//   vgt_dds_listen DOMAIN TOPIC TIMEOUT_S
// It prints "ready" once its reader exists, "data FRAME_ID" for the first sample it takes, and
// at the end "matched N", the writers its reader ever matched. Exit code 0 with a sample, 1
// when none came within the timeout, 2 on bad arguments or a DDS error (the participant of a
// configuration whose security files Cyclone refuses).
#include "std_msgs.h"

#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: vgt_dds_listen DOMAIN TOPIC TIMEOUT_S\n");
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::strtoul(argv[1], nullptr, 10));
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(std::strtod(argv[3], nullptr)));

  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) {
    std::fprintf(stderr, "participant: %s\n", dds_strretcode(participant));
    return 2;
  }
  const dds_entity_t topic =
      dds_create_topic(participant, &std_msgs_msg_dds__Header__desc, argv[2], nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t reader =
      topic < 0 ? topic : dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0) {
    std::fprintf(stderr, "reader %s: %s\n", argv[2], dds_strretcode(reader));
    dds_delete(participant);
    return 2;
  }
  std::printf("ready\n");
  std::fflush(stdout);

  int rc = 1;
  std_msgs_msg_dds__Header_* sample = std_msgs_msg_dds__Header___alloc();
  void* samples[1] = {sample};
  dds_sample_info_t info;
  while (std::chrono::steady_clock::now() < deadline) {
    if (dds_take(reader, samples, &info, 1, 1) > 0 && info.valid_data) {
      std::printf("data %s\n", sample->frame_id);
      rc = 0;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std_msgs_msg_dds__Header__free(sample, DDS_FREE_ALL);
  dds_subscription_matched_status_t matched{};
  if (dds_get_subscription_matched_status(reader, &matched) == DDS_RETCODE_OK)
    std::printf("matched %u\n", matched.total_count);
  std::fflush(stdout);
  dds_delete(participant);
  return rc;
}
