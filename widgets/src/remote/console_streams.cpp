// The console protocol's streams (console_wire.hpp): their topic names, the QoS of what each
// one is, and the topics, writers and readers made from them. The messages on them are
// console_wire.cpp's.
#include "vgt/widgets/remote/console_wire.hpp"

#include "vgt_console.h"

#include <string>

namespace vgt::remote {

std::string topicName(const std::string& runtime, const char* topic) {
  return "vgt/" + runtime + "/" + topic;
}

dds_qos_t* makeQos(Stream stream, double deadman) {
  dds_qos_t* q = dds_create_qos();
  switch (stream) {
    case Stream::Commands:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
      // Per console (the key): enough for a burst of settings and a jog between two takes.
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_deadline(q, DDS_SECS(deadman));
      break;
    case Stream::State:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
    case Stream::Events:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kEventHistory);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, kEventHistory, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      break;
    case Stream::Description:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
  }
  return q;
}

Result<dds::Entity> makeTopic(dds_entity_t participant, Stream stream, const std::string& name) {
  const dds_topic_descriptor_t* desc = nullptr;
  switch (stream) {
    case Stream::Commands:
      desc = &vgt_console_Command_desc;
      break;
    case Stream::State:
      desc = &vgt_console_State_desc;
      break;
    case Stream::Events:
      desc = &vgt_console_Event_desc;
      break;
    case Stream::Description:
      desc = &vgt_console_Description_desc;
      break;
  }
  dds::Entity t(dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr));
  if (!t) return fail("DDS topic " + name + ": " + dds::errorText(t.get()));
  return t;
}

Result<dds::Entity> makeWriter(dds_entity_t participant, dds_entity_t topic, Stream stream,
                               double deadman) {
  dds_qos_t* q = makeQos(stream, deadman);
  dds::Entity w(dds_create_writer(participant, topic, q, nullptr));
  dds_delete_qos(q);
  if (!w) return fail("DDS writer: " + dds::errorText(w.get()));
  return w;
}

Result<dds::Entity> makeReader(dds_entity_t participant, dds_entity_t topic, Stream stream,
                               double deadman) {
  dds_qos_t* q = makeQos(stream, deadman);
  dds::Entity r(dds_create_reader(participant, topic, q, nullptr));
  dds_delete_qos(q);
  if (!r) return fail("DDS reader: " + dds::errorText(r.get()));
  return r;
}

Result<> makeEndpoints(dds_entity_t participant, const std::string& runtime, double deadman,
                       Side side, ConsoleEndpoints& out) {
  struct Endpoint {
    Stream stream;
    const char* topic;
    dds::Entity* topicEntity;
    dds::Entity* endpoint;
  };
  const Endpoint endpoints[] = {
      {Stream::Commands, kCommandsTopic, &out.commandsTopic, &out.commands},
      {Stream::State, kStateTopic, &out.stateTopic, &out.state},
      {Stream::Events, kEventsTopic, &out.eventsTopic, &out.events},
      {Stream::Description, kDescriptionTopic, &out.descriptionTopic, &out.description}};
  for (const Endpoint& m : endpoints) {
    const std::string name = topicName(runtime, m.topic);
    Result<dds::Entity> t = makeTopic(participant, m.stream, name);
    if (!t) return fail(t.error());
    *m.topicEntity = std::move(*t);
    const bool writes = (m.stream == Stream::Commands) == (side == Side::Console);
    Result<dds::Entity> e = writes
                                ? makeWriter(participant, m.topicEntity->get(), m.stream, deadman)
                                : makeReader(participant, m.topicEntity->get(), m.stream, deadman);
    if (!e) return fail(name + ": " + e.error());
    *m.endpoint = std::move(*e);
  }
  return {};
}

}  // namespace vgt::remote
