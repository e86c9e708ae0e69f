#pragma once
// Inside the core only (core/src/recording): the JSON messages of a session recording, written
// by the recorder's writer thread and read back by SessionRecording, in one place so that the
// two cannot drift apart. The schemas (session_schemas.cpp) describe these same fields;
// docs/recording.md lists them with their units.
#include "vgt/recording/session_recorder.hpp"
#include "vgt/recording/session_recording.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace vgt::recording {

using nlohmann::json;

// Schema names and texts (JSON Schema, encoding "jsonschema"), one per channel.
struct ChannelSpec {
  const char* topic;
  const char* schemaName;
  const char* schema;
};
extern const ChannelSpec kJointsChannel, kPoseChannel, kStatusChannel, kCommandsChannel,
    kEventsChannel, kLoopChannel;

// The recorder's metadata record's name, and the attachments' names.
inline constexpr const char* kMetadataName = "vgt";
inline constexpr const char* kManipulatorAttachment = "manipulator.json";
inline constexpr const char* kCellAttachment = "cell.json";
inline constexpr const char* kSettingsAttachment = "settings.json";

std::string encodeJoints(const CycleRecord& r);
std::string encodePose(const CycleRecord& r);
std::string encodeStatus(const CycleRecord& r);
std::string encodeEvent(const Event& e);
std::string encodeCommand(const CommandRecord& c, const Manipulator& m);
// An operator's note from the console: its fields merged with time, cycle, kind, summary.
std::string encodeNote(std::int64_t timeNs, std::uint64_t cycle, const std::string& kind,
                       const std::string& fields);
std::string encodeLoop(const LoopStatistics& s, std::int64_t timeNs, std::uint64_t cycle);
std::string encodeRuntimeConfig(const RuntimeConfig& c);

// Decoding: each throws std::runtime_error naming the field on a message that does not fit
// its schema; the caller adds the file, the channel and the offset.
void decodeJoints(const json& j, RuntimeSnapshot& s);
void decodePose(const json& j, RuntimeSnapshot& s);
void decodeStatus(const json& j, RuntimeSnapshot& s);
Event decodeEvent(const json& j);
RecordedCommand decodeCommand(const json& j, const std::string& text);
LoopStatistics decodeLoop(const json& j);

std::string_view backendStateName(BackendState s);

}  // namespace vgt::recording
