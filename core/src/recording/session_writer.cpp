// The session recorder's writer thread: drains the rings the loop fills, encodes each record
// as JSON and writes it through McapWriter, flushes the open chunk on a timer, rotates the
// file at its size cap, and stops on the first write error with the reason and the file.
#include "session_writer.hpp"

#include "session_codec.hpp"
#include "vgt/version.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>

namespace vgt {

namespace recording {

std::string utcText(std::time_t t, bool forFileName) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[64];
  // ':' is awkward in file names (and not allowed on some file systems).
  if (forFileName)
    std::strftime(text, sizeof text, "%Y-%m-%dT%H-%M-%SZ", &tm);
  else
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

}  // namespace recording

namespace {

std::atomic<detail::RecorderWriterHook> gWriterHook{nullptr};

std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

}  // namespace

Result<> SessionRecorder::Writer::openPart(const std::string& target, const Context& c) {
  mcap::McapWriter::Options wo;
  wo.library = std::string("vgt ") + kVersion;
  wo.chunkSize = options.chunkSize;
  wo.syncChunks = options.syncChunks;
  if (Result<> r = file->open(target, wo); !r) return r;
  path = target;
  const Manipulator& m = *c.manipulator;
  const recording::ChannelSpec* specs[6] = {
      &recording::kJointsChannel,   &recording::kPoseChannel,   &recording::kStatusChannel,
      &recording::kCommandsChannel, &recording::kEventsChannel, &recording::kLoopChannel};
  std::uint16_t* ids[6] = {&joints, &pose, &status, &commands, &events, &loop};
  for (int i = 0; i < 6; ++i) {
    const Result<std::uint16_t> schema =
        file->addSchema(specs[i]->schemaName, "jsonschema", specs[i]->schema);
    if (!schema) return fail(schema.error());
    std::map<std::string, std::string> meta;
    if (i == 0) {
      meta["virtual_names"] = joinNames(m.virtualNames());
      meta["real_names"] = joinNames(m.realNames());
    }
    const Result<std::uint16_t> channel = file->addChannel(*schema, specs[i]->topic, "json", meta);
    if (!channel) return fail(channel.error());
    *ids[i] = *channel;
  }
  const auto now =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  nlohmann::json settings = nlohmann::json::object();
  settings["runtime"] = nlohmann::json::parse(recording::encodeRuntimeConfig(c.config));
  settings["law"] = c.law;
  if (!options.settings.empty()) {
    nlohmann::json caller = nlohmann::json::parse(options.settings, nullptr, false);
    settings["session"] = caller.is_discarded() ? nlohmann::json(options.settings) : caller;
  }
  const mcap::Attachment attachments[3] = {
      {0, now, recording::kManipulatorAttachment, "application/json", m.source},
      {0, now, recording::kCellAttachment, "application/json", options.cell},
      {0, now, recording::kSettingsAttachment, "application/json", settings.dump(2)}};
  for (const auto& a : attachments) {
    if (a.data.empty()) continue;
    if (Result<> r = file->attach(a); !r) return r;
  }
  char period[32];
  std::snprintf(period, sizeof period, "%.9g", c.config.period);
  mcap::Metadata meta;
  meta.name = recording::kMetadataName;
  meta.entries = {{"manipulator", m.name()},
                  {"backend", c.backend},
                  {"law", c.law},
                  {"period", period},
                  {"version", kVersion},
                  {"start_time", recording::utcText(startUtc, false)},
                  {"part", std::to_string(part)}};
  return file->addMetadata(meta);
}

void detail::setRecorderWriterHook(RecorderWriterHook hook) {
  gWriterHook.store(hook, std::memory_order_release);
}

void SessionRecorder::setFailure(const std::string& reason) {
  if (failed_.load(std::memory_order_relaxed)) return;
  // The warning names the file even where the reason does not.
  const std::string& path = writer_->path;
  const std::string text = reason.find(path) == std::string::npos ? path + ": " + reason : reason;
  std::snprintf(failureText_, sizeof failureText_, "%s", text.c_str());
  {
    std::lock_guard lock(notesMutex_);
    stopError_ = text;
  }
  failed_.store(true, std::memory_order_release);
}

void SessionRecorder::run(std::uint32_t session) {
  using Steady = std::chrono::steady_clock;
  Writer& w = *writer_;
  const Manipulator& m = *context_.manipulator;
  const auto flushEvery = std::chrono::duration_cast<Steady::duration>(
      std::chrono::duration<double>(w.options.flushInterval > 0 ? w.options.flushInterval : 1.0));
  auto lastFlush = Steady::now();
  std::vector<Note> notes;
  bool ok = true;  // the file takes writes
  auto check = [&](const Result<>& r) {
    if (ok && !r) {
      ok = false;
      setFailure(r.error());
    }
  };
  auto put = [&](std::uint16_t channel, std::int64_t timeNs, const std::string& data) {
    if (!ok) return;
    const auto t = static_cast<std::uint64_t>(timeNs < 0 ? 0 : timeNs);
    check(w.file->write(channel, t, t, data));
  };
  auto rotate = [&] {
    if (!ok || w.options.sizeCap == 0 || w.file->bytes() < w.options.sizeCap) return;
    const Result<> closed = w.file->close();
    if (!closed) {
      check(closed);
      return;
    }
    ++w.part;
    const std::string next = recordingPartPath(w.firstPath, w.part);
    w.file = std::make_unique<mcap::McapWriter>();
    if (Result<> r = w.openPart(next, context_); !r) {
      check(r);
      return;
    }
    {
      std::lock_guard lock(notesMutex_);
      files_.push_back(next);
    }
    publishPath(next);
  };
  const auto idle = std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(
      std::clamp(static_cast<double>(kCycles) / 4.0 * context_.config.period, 0.002, 0.5)));
  auto flushIfDue = [&] {
    if (ok && Steady::now() - lastFlush >= flushEvery) {
      check(w.file->flush());
      lastFlush = Steady::now();
    }
  };
  for (;;) {
    if (const auto hook = gWriterHook.load(std::memory_order_acquire)) hook();
    // Read before draining: whatever the loop handed over before stop() is in the rings now.
    const bool quitting = quit_.load(std::memory_order_acquire);
    // Abandoned by the loop: it hands over nothing more, and what it handed over before is
    // written; then the file ends (below).
    const bool abandoned = abandoned_.load(std::memory_order_acquire);
    const bool taking = ok;
    bool any = false;
    // Events and commands up to a cycle go before it: the loop hands a cycle over at its end,
    // after its events, so the file stays in time order (and its chunks' ranges apart).
    auto drainUpTo = [&](std::uint64_t cycle) {
      while (const EventRecord* r = events_->front()) {
        if (r->event.cycle > cycle) break;
        any = true;
        if (r->session == session && taking)
          put(w.events, std::llround(r->event.time * 1e9), recording::encodeEvent(r->event));
        events_->release();
      }
      while (const CommandRecord* r = commands_->front()) {
        if (r->cycle > cycle) break;
        any = true;
        if (r->session == session && taking)
          put(w.commands, r->timeNs, recording::encodeCommand(*r, m));
        commands_->release();
      }
      {
        std::lock_guard lock(notesMutex_);
        while (!notes_.empty() && notes_.front().cycle <= cycle) {
          notes.push_back(std::move(notes_.front()));
          notes_.pop_front();
        }
      }
      for (const Note& n : notes) {
        any = true;
        if (taking)
          put(w.commands, n.timeNs, recording::encodeNote(n.timeNs, n.cycle, n.kind, n.json));
      }
      notes.clear();
    };
    while (const CycleRecord* r = cycles_->front()) {
      any = true;
      drainUpTo(r->state.cycle);
      if (r->session == session && taking) {
        put(w.joints, r->timeNs, recording::encodeJoints(*r));
        put(w.pose, r->timeNs, recording::encodePose(*r));
        put(w.status, r->timeNs, recording::encodeStatus(*r));
        if (r->timeNs >= w.nextLoopNs && context_.statistics) {
          put(w.loop, r->timeNs,
              recording::encodeLoop(context_.statistics(), r->timeNs, r->state.cycle));
          w.nextLoopNs = r->timeNs + 1000000000;
        }
        rotate();
      }
      cycles_->release();
      flushIfDue();
    }
    // The rest (a cycle not handed over yet, or dropped) may go now: nothing older follows.
    drainUpTo(UINT64_MAX);
    flushIfDue();
    if (abandoned && ok && w.file->isOpen()) {
      const Result<> closed = w.file->close();
      check(closed);
      if (ok) {
        std::lock_guard lock(notesMutex_);
        stopError_ = w.path + ": recording stopped early: the writer fell behind the loop";
      }
      ok = false;  // nothing more goes in
    }
    if (quitting) break;
    // Idle: the writer works in batches, a quarter of the ring's room apart (at most half a
    // second), so that its bursts, and what they do to the caches the loop shares, meet few
    // of the loop's cycles (docs/performance.md, "Recording").
    if (!any) std::this_thread::sleep_for(idle);
  }
  if (w.file->isOpen()) {
    const Result<> closed = w.file->close();
    if (ok) check(closed);
  }

  writerDone_.store(true, std::memory_order_release);
}

}  // namespace vgt
