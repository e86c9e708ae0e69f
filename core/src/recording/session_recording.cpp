// A recorded session, read back (session_recording.hpp): the attachments, the metadata, the
// events and the commands at open(); the per-cycle state on demand, a chunk's worth at a time.
#include "vgt/recording/session_recording.hpp"

#include "session_codec.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <stdexcept>

namespace vgt {

namespace {

// The cycles decoded from one chunk's time range (a cycle whose three messages straddle two
// chunks is read whole: the range takes both).
struct Block {
  std::size_t chunk = 0;
  std::vector<std::uint64_t> times;  // log times, ns, ascending
  std::vector<RuntimeSnapshot> states;
};

constexpr std::size_t kCachedBlocks = 2;

}  // namespace

struct SessionRecording::Impl {
  std::string path;
  mcap::McapReader file;
  std::string manipulatorName, description, cell, settings, backend;
  double period = 0.0, start = 0.0, end = 0.0;
  std::uint64_t cycles = 0;
  std::uint16_t joints = 0, pose = 0, status = 0;
  std::vector<Event> events;
  std::vector<RecordedCommand> commands;
  std::vector<double> loopTimes;
  std::vector<LoopStatistics> loops;
  std::vector<mcap::ChunkInfo> chunks;  // by start time

  mutable std::mutex cacheMutex;
  mutable std::deque<Block> cache;

  Result<Block> decode(std::size_t chunk) const;
  Result<RuntimeSnapshot> at(std::uint64_t timeNs) const;
  const Block* cached(std::size_t chunk) const {
    for (const Block& b : cache)
      if (b.chunk == chunk) return &b;
    return nullptr;
  }
};

namespace {

std::string where(const std::string& path, const char* topic, const mcap::Message& m) {
  return path + ": " + topic + " message " + std::to_string(m.sequence) + " at log time " +
         std::to_string(m.logTime) + " ns: ";
}

}  // namespace

Result<Block> SessionRecording::Impl::decode(std::size_t chunk) const {
  struct Parts {
    RuntimeSnapshot state;
    std::uint64_t time = 0;
    int have = 0;
  };
  std::vector<Parts> parts;
  std::string error;
  const mcap::ChunkInfo& c = chunks[chunk];
  auto partFor = [&](std::uint64_t cycle, std::uint64_t time) -> Parts& {
    for (auto it = parts.rbegin(); it != parts.rend(); ++it)
      if (it->state.cycle == cycle) return *it;
    parts.emplace_back();
    parts.back().state.cycle = cycle;
    parts.back().time = time;
    return parts.back();
  };
  const Result<> read =
      file.readMessages(c.startTime, c.endTime == UINT64_MAX ? UINT64_MAX : c.endTime + 1,
                        {joints, pose, status}, [&](const mcap::Message& m) {
                          const char* topic = m.channelId == joints ? topics::kJoints
                                              : m.channelId == pose ? topics::kPose
                                                                    : topics::kStatus;
                          try {
                            const recording::json j = recording::json::parse(m.data);
                            const auto cycle = j.at("cycle").get<std::uint64_t>();
                            Parts& p = partFor(cycle, m.logTime);
                            if (m.channelId == joints) {
                              recording::decodeJoints(j, p.state);
                              p.have |= 1;
                            } else if (m.channelId == pose) {
                              recording::decodePose(j, p.state);
                              p.have |= 2;
                            } else {
                              recording::decodeStatus(j, p.state);
                              p.have |= 4;
                            }
                          } catch (const std::exception& e) {
                            error = where(path, topic, m) + e.what();
                            return false;
                          }
                          return true;
                        });
  if (!read) return fail(read.error());
  if (!error.empty()) return fail(error);
  Block b;
  b.chunk = chunk;
  for (Parts& p : parts) {
    if (p.have != 7) continue;  // a cycle cut by the end of a truncated file
    b.times.push_back(p.time);
    b.states.push_back(std::move(p.state));
  }
  // Messages come in log-time order; equal times keep the file's (the cycles') order.
  return b;
}

Result<RuntimeSnapshot> SessionRecording::Impl::at(std::uint64_t t) const {
  if (chunks.empty()) return fail(path + ": no cycles recorded");
  // Chunks may overlap in time (a command noted late). Among the chunks that start at or
  // before t, the one reaching furthest holds the last cycle at or before t in its range
  // (decode() reads the range from every chunk that overlaps it).
  auto pick = [&](std::uint64_t before) {
    std::size_t best = chunks.size();
    for (std::size_t i = 0; i < chunks.size(); ++i) {
      if (chunks[i].startTime > before) continue;
      if (best == chunks.size() || chunks[i].endTime > chunks[best].endTime) best = i;
    }
    return best;
  };
  std::size_t k = pick(t);
  std::lock_guard lock(cacheMutex);
  auto block = [&](std::size_t i) -> Result<const Block*> {
    if (const Block* b = cached(i)) return b;
    Result<Block> decoded = decode(i);
    if (!decoded) return fail(decoded.error());
    cache.push_front(std::move(*decoded));
    if (cache.size() > kCachedBlocks) cache.pop_back();
    return &cache.front();
  };
  while (k < chunks.size()) {
    const Result<const Block*> b = block(k);
    if (!b) return fail(b.error());
    const auto& times = (*b)->times;
    const auto after = std::upper_bound(times.begin(), times.end(), t);
    if (after != times.begin())
      return (*b)->states[static_cast<std::size_t>(after - times.begin()) - 1];
    // No whole cycle at or before t in this range: the ranges that end before it.
    if (chunks[k].startTime == 0) break;
    k = pick(chunks[k].startTime - 1);
  }
  // Before the first cycle: the first cycle, from the chunks in start order.
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    const Result<const Block*> b = block(i);
    if (!b) return fail(b.error());
    if (!(*b)->states.empty()) return (*b)->states.front();
  }
  return fail(path + ": no whole cycle recorded");
}

SessionRecording::SessionRecording() : d_(std::make_unique<Impl>()) {}
SessionRecording::SessionRecording(SessionRecording&&) noexcept = default;
SessionRecording& SessionRecording::operator=(SessionRecording&&) noexcept = default;
SessionRecording::~SessionRecording() = default;

Result<SessionRecording> SessionRecording::open(const std::string& path) {
  SessionRecording r;
  Impl& d = *r.d_;
  d.path = path;
  if (Result<> o = d.file.open(path); !o) return fail(o.error());
  const mcap::Metadata* meta = nullptr;
  for (const auto& m : d.file.metadata())
    if (m.name == recording::kMetadataName) meta = &m;
  if (!meta) return fail(path + ": not a vgt recording (no \"vgt\" metadata record)");
  auto entry = [&](const char* key) {
    const auto it = meta->entries.find(key);
    return it == meta->entries.end() ? std::string() : it->second;
  };
  d.manipulatorName = entry("manipulator");
  d.backend = entry("backend");
  try {
    d.period = std::stod(entry("period"));
  } catch (const std::exception&) {
    return fail(path + ": metadata \"vgt\": period \"" + entry("period") + "\" is not a number");
  }
  if (const auto* a = d.file.attachment(recording::kManipulatorAttachment)) d.description = a->data;
  if (const auto* a = d.file.attachment(recording::kCellAttachment)) d.cell = a->data;
  if (const auto* a = d.file.attachment(recording::kSettingsAttachment)) d.settings = a->data;

  const mcap::Channel* joints = d.file.channel(topics::kJoints);
  const mcap::Channel* pose = d.file.channel(topics::kPose);
  const mcap::Channel* status = d.file.channel(topics::kStatus);
  if (!joints || !pose || !status)
    return fail(path + ": not a vgt recording (the channels " + topics::kJoints + ", " +
                topics::kPose + " and " + topics::kStatus + " are missing)");
  d.joints = joints->id;
  d.pose = pose->id;
  d.status = status->id;
  const mcap::Channel* events = d.file.channel(topics::kEvents);
  const mcap::Channel* commands = d.file.channel(topics::kCommands);
  const mcap::Channel* loop = d.file.channel(topics::kLoop);
  std::vector<std::uint16_t> small;
  for (const auto* c : {events, commands, loop})
    if (c) small.push_back(c->id);
  std::string error;
  if (!small.empty()) {
    const Result<> read = d.file.readMessages(0, UINT64_MAX, small, [&](const mcap::Message& m) {
      const char* topic = events && m.channelId == events->id       ? topics::kEvents
                          : commands && m.channelId == commands->id ? topics::kCommands
                                                                    : topics::kLoop;
      try {
        const recording::json j = recording::json::parse(m.data);
        if (events && m.channelId == events->id) {
          d.events.push_back(recording::decodeEvent(j));
        } else if (commands && m.channelId == commands->id) {
          d.commands.push_back(recording::decodeCommand(j, m.data));
        } else {
          d.loopTimes.push_back(static_cast<double>(m.logTime) * 1e-9);
          d.loops.push_back(recording::decodeLoop(j));
        }
      } catch (const std::exception& e) {
        error = where(path, topic, m) + e.what();
        return false;
      }
      return true;
    });
    if (!read) return fail(read.error());
    if (!error.empty()) return fail(error);
  }
  d.chunks = d.file.chunks();
  std::stable_sort(
      d.chunks.begin(), d.chunks.end(),
      [](const mcap::ChunkInfo& a, const mcap::ChunkInfo& b) { return a.startTime < b.startTime; });
  const auto& counts = d.file.statistics().channelMessageCounts;
  const auto n = counts.find(d.joints);
  const auto s = counts.find(d.status);
  d.cycles = n == counts.end() ? 0 : n->second;
  if (s != counts.end()) d.cycles = std::min(d.cycles, s->second);
  // The span: the first and the last whole cycle.
  if (!d.chunks.empty()) {
    if (Result<RuntimeSnapshot> first = d.at(0); first) d.start = first->time;
    if (Result<RuntimeSnapshot> last = d.at(UINT64_MAX - 1); last) d.end = last->time;
  }
  return r;
}

const std::string& SessionRecording::path() const {
  return d_->path;
}
bool SessionRecording::truncated() const {
  return d_->file.truncated();
}
const std::string& SessionRecording::manipulatorName() const {
  return d_->manipulatorName;
}
const std::string& SessionRecording::manipulatorDescription() const {
  return d_->description;
}
const std::string& SessionRecording::cellDescription() const {
  return d_->cell;
}
const std::string& SessionRecording::settings() const {
  return d_->settings;
}
const std::string& SessionRecording::backend() const {
  return d_->backend;
}
double SessionRecording::startTime() const {
  return d_->start;
}
double SessionRecording::endTime() const {
  return d_->end;
}
double SessionRecording::period() const {
  return d_->period;
}
std::uint64_t SessionRecording::cycleCount() const {
  return d_->cycles;
}

Result<RuntimeSnapshot> SessionRecording::stateAt(double time) const {
  const double ns = std::floor(time * 1e9 + 0.5);
  const std::uint64_t t = !(ns > 0.0)    ? 0
                          : ns >= 1.8e19 ? UINT64_MAX - 1
                                         : static_cast<std::uint64_t>(ns);
  return d_->at(t);
}

LoopStatistics SessionRecording::loopAt(double time) const {
  const auto it = std::upper_bound(d_->loopTimes.begin(), d_->loopTimes.end(), time + 1e-12);
  if (it == d_->loopTimes.begin()) return d_->loops.empty() ? LoopStatistics{} : d_->loops.front();
  return d_->loops[static_cast<std::size_t>(it - d_->loopTimes.begin()) - 1];
}

const std::vector<Event>& SessionRecording::events() const {
  return d_->events;
}
const std::vector<RecordedCommand>& SessionRecording::commands() const {
  return d_->commands;
}
const mcap::McapReader& SessionRecording::file() const {
  return d_->file;
}

}  // namespace vgt
