#pragma once
// Inside the core only (core/src/recording): the session recorder's writer thread's own state,
// the open MCAP file and its channels.
#include "vgt/recording/mcap.hpp"
#include "vgt/recording/session_recorder.hpp"

#include <ctime>
#include <memory>
#include <string>

namespace vgt {

namespace recording {
// A UTC time: 2026-12-23T14:30:05Z, or 2026-12-23T14-30-05Z for a file name.
std::string utcText(std::time_t t, bool forFileName);
}  // namespace recording

struct SessionRecorder::Writer {
  RecordingOptions options;
  std::string firstPath, path;
  int part = 1;
  std::time_t startUtc = 0;
  std::unique_ptr<mcap::McapWriter> file = std::make_unique<mcap::McapWriter>();
  std::uint16_t joints = 0, pose = 0, status = 0, commands = 0, events = 0, loop = 0;
  std::int64_t nextLoopNs = INT64_MIN;

  // Opens the part at `path`: the header, the schemas and channels, the attachments and the
  // metadata, so that each part replays on its own.
  Result<> openPart(const std::string& path, const Context& context);
};

}  // namespace vgt
