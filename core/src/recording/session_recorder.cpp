// The session recorder (session_recorder.hpp): the loop's side of the hand-off, and the
// writer thread that turns the records into an MCAP file, rotated at its size cap.
#include "vgt/recording/session_recorder.hpp"

#include "enum_names.hpp"
#include "session_codec.hpp"
#include "session_writer.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace vgt {

namespace {

constexpr std::array<std::string_view, 13> kCommandNames{
    "jog_cartesian",  "jog_virtual", "jog_real", "move_to", "play_program",
    "enable",         "disable",     "reset",    "stop",    "estop",
    "speed_override", "recover",     "cell"};
static_assert(kCommandNames.size() == detail::countUpTo(CommandRecord::Kind::Cell));

}  // namespace

std::string_view toString(CommandRecord::Kind k) {
  return detail::nameOf(k, kCommandNames);
}

std::string defaultRecordingDirectory() {
  const char* state = std::getenv("XDG_STATE_HOME");
  if (state && state[0] == '/') return std::string(state) + "/vgt/recordings";
  const char* home = std::getenv("HOME");
  return std::string(home && home[0] ? home : ".") + "/.local/state/vgt/recordings";
}

std::string recordingFileName(const std::string& manipulator, std::time_t startUtc, int part) {
  std::string name = manipulator.empty() ? "session" : manipulator;
  for (char& c : name) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '.' || c == '_' || c == '-';
    if (!plain) c = '-';
  }
  std::string file = recording::utcText(startUtc, true) + "_" + name;
  if (part > 1) file += "_" + std::to_string(part);
  return file + ".mcap";
}

std::string recordingPartPath(const std::string& path, int part) {
  if (part <= 1) return path;
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  const bool hasExtension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string stem = hasExtension ? path.substr(0, dot) : path;
  const std::string extension = hasExtension ? path.substr(dot) : std::string();
  return stem + "_" + std::to_string(part) + extension;
}

SessionRecorder::SessionRecorder(Context context)
    : context_(std::move(context)),
      cycles_(std::make_unique<SpscRing<CycleRecord, kCycles>>()),
      events_(std::make_unique<SpscRing<EventRecord, kEvents>>()),
      commands_(std::make_unique<SpscRing<CommandRecord, kCommands>>()) {}

SessionRecorder::~SessionRecorder() {
  (void)stop();
}

Result<std::string> SessionRecorder::start(const RecordingOptions& options) {
  (void)stop();
  auto w = std::make_unique<Writer>();
  w->options = options;
  w->part = 1;
  w->startUtc = std::time(nullptr);
  if (options.path.empty()) {
    const std::string dir =
        options.directory.empty() ? defaultRecordingDirectory() : options.directory;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return fail(dir + ": cannot create the recordings directory: " + ec.message());
    w->firstPath = dir + "/" + recordingFileName(context_.manipulator->name(), w->startUtc);
  } else {
    w->firstPath = options.path;
  }
  if (Result<> r = w->openPart(w->firstPath, context_); !r) return fail(r.error());
  {
    std::lock_guard lock(notesMutex_);
    files_ = {w->firstPath};
    notes_.clear();
    stopError_.clear();
  }
  publishPath(w->firstPath);
  writer_ = std::move(w);
  failureText_[0] = '\0';
  failed_.store(false, std::memory_order_relaxed);
  abandoned_.store(false, std::memory_order_relaxed);
  dropped_.store(0, std::memory_order_relaxed);
  quit_.store(false, std::memory_order_relaxed);
  writerDone_.store(false, std::memory_order_relaxed);
  const std::uint32_t s = session_.load(std::memory_order_relaxed) + 1;
  session_.store(s, std::memory_order_relaxed);
  thread_ = std::thread([this, s] { run(s); });
  // The loop hands records over only once the writer knows the session.
  active_.store(s, std::memory_order_release);
  return writer_->firstPath;
}

Result<> SessionRecorder::stop() {
  active_.store(0, std::memory_order_release);
  if (!thread_.joinable()) return {};
  quit_.store(true, std::memory_order_release);
  thread_.join();
  writer_.reset();
  std::lock_guard lock(notesMutex_);
  if (!stopError_.empty()) return fail(stopError_);
  return {};
}

bool SessionRecorder::recording() const {
  return active_.load(std::memory_order_acquire) != 0 && !stopped();
}

bool SessionRecorder::stopped() const {
  return failed_.load(std::memory_order_acquire) || abandoned_.load(std::memory_order_acquire);
}

std::string SessionRecorder::path() const {
  std::lock_guard lock(notesMutex_);
  return files_.empty() ? std::string() : files_.back();
}

std::vector<std::string> SessionRecorder::files() const {
  std::lock_guard lock(notesMutex_);
  return files_;
}

// ---- the loop's side --------------------------------------------------------------------------

CycleRecord* SessionRecorder::beginCycle() {
  const std::uint32_t s = active_.load(std::memory_order_acquire);
  if (s == 0 || stopped()) return nullptr;
  CycleRecord* slot = cycles_->claim();
  // Virtual time may wait for the writer (while it runs): nobody depends on its wall speed.
  while (!slot && context_.waitWhenFull && !writerDone_.load(std::memory_order_acquire)) {
    std::this_thread::yield();
    slot = cycles_->claim();
  }
  if (!slot) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  slot->session = s;
  slot_ = slot;
  return slot;
}

void SessionRecorder::commitCycle() {
  lastCycle_.store(slot_->state.cycle, std::memory_order_relaxed);
  cycles_->commit();
}

void SessionRecorder::pushEvent(const Event& e) {
  const std::uint32_t s = active_.load(std::memory_order_acquire);
  if (s == 0 || stopped()) return;
  EventRecord* slot = events_->claim();
  while (!slot && context_.waitWhenFull && !writerDone_.load(std::memory_order_acquire)) {
    std::this_thread::yield();
    slot = events_->claim();
  }
  if (!slot) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  slot->event = e;
  slot->session = s;
  events_->commit();
}

void SessionRecorder::pushCommand(CommandRecord& c) {
  const std::uint32_t s = active_.load(std::memory_order_acquire);
  if (s == 0 || stopped()) return;
  CommandRecord* slot = commands_->claim();
  while (!slot && context_.waitWhenFull && !writerDone_.load(std::memory_order_acquire)) {
    std::this_thread::yield();
    slot = commands_->claim();
  }
  if (!slot) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  c.session = s;
  *slot = c;
  commands_->commit();
}

const char* SessionRecorder::failure() const {
  return failed_.load(std::memory_order_acquire) ? failureText_ : nullptr;
}

void SessionRecorder::abandon() {
  abandoned_.store(true, std::memory_order_release);
}

const char* SessionRecorder::currentFile() const {
  return paths_[pathIndex_.load(std::memory_order_acquire)];
}

void SessionRecorder::publishPath(const std::string& path) {
  const int next = 1 - pathIndex_.load(std::memory_order_relaxed);
  std::snprintf(paths_[next], sizeof paths_[next], "%s", path.c_str());
  pathIndex_.store(next, std::memory_order_release);
}

void SessionRecorder::noteOperator(std::int64_t timeNs, std::string kind, std::string json) {
  if (active_.load(std::memory_order_acquire) == 0) return;
  std::lock_guard lock(notesMutex_);
  notes_.push_back(
      {timeNs, lastCycle_.load(std::memory_order_relaxed), std::move(kind), std::move(json)});
}

}  // namespace vgt
